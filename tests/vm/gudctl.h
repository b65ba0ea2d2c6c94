/* Talking to the gudev test device's control socket, and reading its picture. */
#ifndef VM_GUDCTL_H
#define VM_GUDCTL_H

#include <stddef.h>
#include <stdint.h>
#include "patchline.h"

/* Sends one command line, puts the one-line answer in out. Returns 0 or -1. */
int gudctl(const char *sock, char *out, size_t n, const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 4, 5)))
#endif
	;

/* The core format of a GUD format code (R1 -> mono1 ...); -1 if none. */
int gud_code_format(int code, pl_format *f);

/* Asks gudev for its picture until it equals spec rendered in the device's format
** (or timeout_ms passes). Returns 1 when equal; *frames gets the device's count of
** bulk transfers, info a description. */
int gud_wait_picture(const char *sock, const char *spec, int timeout_ms, unsigned long *frames,
                     char *info, size_t n);

#endif
