/* The part of <string.h> the core and the firmware use, for toolchains without a
** C library (Debian's riscv64-unknown-elf-gcc ships none). Put this directory on
** the include path (-Iexamples/firmware/libc) and link libc/string.c. */
#ifndef FW_STRING_H
#define FW_STRING_H

#include <stddef.h>

void *memcpy(void *restrict d, const void *restrict s, size_t n);
void *memmove(void *d, const void *s, size_t n);
void *memset(void *d, int c, size_t n);
int memcmp(const void *a, const void *b, size_t n);
size_t strlen(const char *s);
int strcmp(const char *a, const char *b);

#endif
