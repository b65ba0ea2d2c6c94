/* The guest end of the handshake serial port (/dev/ttyS1) and the small check
** helpers every guest test uses. Outside the VM (no ttyS1) lines go to stdout and
** questions are answered "OK PASS" at once, so the tests can be run by hand. */
#ifndef VM_LINK_H
#define VM_LINK_H

#include <stddef.h>

#if defined(__GNUC__)
#define VM_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define VM_PRINTF(a, b)
#endif

/* Opens the link (idempotent). */
void vm_link_open(void);
/* Sends one line to the host. */
void vm_say(const char *fmt, ...) VM_PRINTF(1, 2);
/* Sends a line and waits (at most timeout_ms) for the host's answer line. Returns
** 0 with the answer in reply, or -1 on timeout. */
int vm_ask(char *reply, size_t n, int timeout_ms, const char *fmt, ...) VM_PRINTF(4, 5);
/* Prints "plvm: ..." on the console and sends it to the host as LOG. */
void vm_log(const char *fmt, ...) VM_PRINTF(1, 2);

/* Check bookkeeping for one port: vm_check() logs failures; vm_result() sends
** "RESULT port PASS|FAIL" and returns the number of failed checks. */
void vm_check_begin(const char *port);
int vm_check(int ok, const char *fmt, ...) VM_PRINTF(2, 3);
int vm_result(void);

/* Asks the host to compare the screen with a frame; counts as a check. */
int vm_shot(const char *name, const char *format, int w, int h, int rot, const char *spec);

/* Milliseconds since an arbitrary start (monotonic); a sleep. */
long vm_ms(void);
void vm_sleep_ms(long ms);

/* Child programs (fbdemo, plrender): stdout and stderr go to one pipe, read
** into out (n bytes, NUL-terminated). vm_child_wait() sends SIGTERM term_ms
** (> 0) after `after` appeared in the output (NULL: after the start) and SIGKILL
** limit_ms (> 0) after the start, so a hung child cannot hang the test. Both
** return the exit status, -1 if it did not exit normally or did not start. */
typedef struct vm_child { int pid, fd, termed; size_t got; long t0, seen; } vm_child;
int vm_spawn(vm_child *c, const char *const *argv);
/* The same as user and group uid (>= 0), e.g. 65534 (nobody): no permission. */
int vm_spawn_as(vm_child *c, const char *const *argv, int uid);
/* plrender (/plvm/plrender) as nobody with --port spec: a check that it fails
** with status 1 and says the permission is missing. */
void vm_port_no_permission(const char *spec);
int vm_child_wait(vm_child *c, const char *after, long term_ms, long limit_ms, char *out, size_t n);
int vm_run(const char *const *argv, const char *after, long term_ms, long limit_ms, char *out, size_t n);

#endif
