/* The guest end of the handshake link (see vmlink.h). */
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdarg.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>
#include <sys/wait.h>
#include "vmlink.h"

static int link_fd = -2;       /* -2 not tried, -1 none (stdout) */
static char rbuf[1024];
static size_t rlen;

void vm_link_open(void)
{
	struct termios t;
	if (link_fd != -2)
		return;
	link_fd = open("/dev/ttyS1", O_RDWR | O_NOCTTY | O_CLOEXEC);
	if (link_fd < 0) {
		link_fd = -1;
		return;
	}
	if (tcgetattr(link_fd, &t) == 0) {
		t.c_iflag &= ~(tcflag_t)(IGNBRK | BRKINT | PARMRK | ISTRIP | INLCR | IGNCR | ICRNL | IXON);
		t.c_oflag &= ~(tcflag_t)OPOST;
		t.c_lflag &= ~(tcflag_t)(ECHO | ECHONL | ICANON | ISIG | IEXTEN);
		t.c_cflag &= ~(tcflag_t)(CSIZE | PARENB);
		t.c_cflag |= CS8;
		t.c_cc[VMIN] = 1;
		t.c_cc[VTIME] = 0;
		cfsetispeed(&t, B115200);
		cfsetospeed(&t, B115200);
		tcsetattr(link_fd, TCSANOW, &t);
	}
}

static void send_line(const char *s)
{
	size_t n = strlen(s), off = 0;
	vm_link_open();
	if (link_fd < 0) {
		printf("%s\n", s);
		fflush(stdout);
		return;
	}
	while (off < n) {
		ssize_t k = write(link_fd, s + off, n - off);
		if (k < 0 && errno == EINTR)
			continue;
		if (k <= 0)
			return;
		off += (size_t)k;
	}
	while (write(link_fd, "\n", 1) < 0 && errno == EINTR)
		;
}

void vm_say(const char *fmt, ...)
{
	char b[900];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(b, sizeof b, fmt, ap);
	va_end(ap);
	send_line(b);
}

void vm_log(const char *fmt, ...)
{
	char b[880];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(b, sizeof b, fmt, ap);
	va_end(ap);
	fprintf(stderr, "plvm %6ld.%02ld: %s\n", vm_ms() / 1000, (vm_ms() % 1000) / 10, b);
	vm_link_open();
	if (link_fd >= 0)
		vm_say("LOG %s", b);
}

long vm_ms(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (long)t.tv_sec * 1000L + t.tv_nsec / 1000000L;
}

void vm_sleep_ms(long ms)
{
	struct timespec t;
	t.tv_sec = ms / 1000;
	t.tv_nsec = (ms % 1000) * 1000000L;
	while (nanosleep(&t, &t) != 0 && errno == EINTR)
		;
}

int vm_ask(char *reply, size_t n, int timeout_ms, const char *fmt, ...)
{
	char b[900];
	long end;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(b, sizeof b, fmt, ap);
	va_end(ap);
	send_line(b);
	if (link_fd < 0) {
		snprintf(reply, n, "OK PASS");
		return 0;
	}
	end = vm_ms() + timeout_ms;
	for (;;) {
		char *nl = memchr(rbuf, '\n', rlen);
		struct pollfd p;
		long left;
		ssize_t k;
		if (nl) {
			size_t len = (size_t)(nl - rbuf), c = len < n - 1 ? len : n - 1;
			memcpy(reply, rbuf, c);
			reply[c] = '\0';
			if (c && reply[c - 1] == '\r')
				reply[c - 1] = '\0';
			memmove(rbuf, nl + 1, rlen - len - 1);
			rlen -= len + 1;
			return 0;
		}
		if (rlen == sizeof rbuf)
			rlen = 0;
		left = end - vm_ms();
		if (left <= 0)
			return -1;
		p.fd = link_fd;
		p.events = POLLIN;
		p.revents = 0;
		if (poll(&p, 1, (int)left) <= 0)
			continue;
		k = read(link_fd, rbuf + rlen, sizeof rbuf - rlen);
		if (k > 0)
			rlen += (size_t)k;
	}
}

static const char *cur_port = "?";
static int n_pass, n_fail;

void vm_check_begin(const char *port)
{
	cur_port = port;
	n_pass = n_fail = 0;
}

int vm_check(int ok, const char *fmt, ...)
{
	char b[700];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(b, sizeof b, fmt, ap);
	va_end(ap);
	if (ok) {
		n_pass++;
		vm_log("%s: ok   %s", cur_port, b);
	} else {
		n_fail++;
		vm_log("%s: FAIL %s", cur_port, b);
	}
	return ok;
}

int vm_result(void)
{
	vm_say("RESULT %s %s %d passed, %d failed", cur_port, n_fail || !n_pass ? "FAIL" : "PASS",
	       n_pass, n_fail);
	fprintf(stderr, "plvm: %s: %d passed, %d failed\n", cur_port, n_pass, n_fail);
	return n_fail;
}

int vm_shot(const char *name, const char *format, int w, int h, int rot, const char *spec)
{
	char reply[128];
	int ok;
	if (vm_ask(reply, sizeof reply, 60000, "SHOT %s %s %s %d %d %d %s", cur_port, name, format,
	           w, h, rot, spec) != 0)
		return vm_check(0, "screen %s: no answer from the host", name);
	ok = strncmp(reply, "OK PASS", 7) == 0;
	/* The host counts the comparison itself; here it only gates what follows. */
	if (!ok)
		vm_log("%s: screen %s differs from the memory render (%s)", cur_port, name, reply);
	else
		vm_log("%s: screen %s equals the memory render", cur_port, name);
	return ok;
}

/* ---- child programs ---- */

int vm_spawn(vm_child *c, const char *const *argv)
{
	return vm_spawn_as(c, argv, -1);
}

int vm_spawn_as(vm_child *c, const char *const *argv, int uid)
{
	int p[2];
	c->pid = -1;
	c->fd = -1;
	c->got = 0;
	c->termed = 0;
	c->t0 = vm_ms();
	c->seen = -1;
	if (pipe(p) != 0)
		return -1;
	c->pid = fork();
	if (c->pid == 0) {
		dup2(p[1], 1);
		dup2(p[1], 2);
		close(p[0]);
		if (uid >= 0 && (setgid((gid_t)uid) != 0 || setuid((uid_t)uid) != 0))
			_exit(126);
		execv(argv[0], (char *const *)(uintptr_t)argv);
		_exit(127);
	}
	close(p[1]);
	if (c->pid < 0) {
		close(p[0]);
		return -1;
	}
	fcntl(p[0], F_SETFL, O_NONBLOCK);
	c->fd = p[0];
	return 0;
}

int vm_child_wait(vm_child *c, const char *after, long term_ms, long limit_ms, char *out, size_t n)
{
	int st = -1;
	if (c->pid < 0) {
		if (n)
			out[0] = '\0';
		return -1;
	}
	for (;;) {
		char spill[512];
		/* Once out is full the rest is read and dropped: a child blocked on a
		** full pipe would never exit. */
		ssize_t k = c->got + 1 < n ? read(c->fd, out + c->got, n - 1 - c->got) : read(c->fd, spill, sizeof spill);
		long now = vm_ms();
		if (k > 0 && c->got + 1 < n) {
			c->got += (size_t)k;
			out[c->got] = '\0';
		} else if (k == 0) {
			break;
		}
		out[c->got] = '\0';
		if (c->seen < 0 && (!after || strstr(out, after)))
			c->seen = now;
		/* SIGTERM a given time after the child said it was ready, not after its
		** start: a loaded machine may take long to get there. */
		if (term_ms > 0 && !c->termed && c->seen >= 0 && now - c->seen >= term_ms) {
			kill(c->pid, SIGTERM);
			c->termed = 1;
		}
		if (limit_ms > 0 && now - c->t0 >= limit_ms) {
			vm_log("%s: still running after %ld ms: killed", "child", limit_ms);
			kill(c->pid, SIGKILL);
			limit_ms = 0;
		}
		if (k <= 0)
			vm_sleep_ms(20);
	}
	out[c->got] = '\0';
	close(c->fd);
	waitpid(c->pid, &st, 0);
	c->pid = -1;
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int vm_run(const char *const *argv, const char *after, long term_ms, long limit_ms, char *out, size_t n)
{
	vm_child c;
	if (vm_spawn(&c, argv) != 0) {
		out[0] = '\0';
		return -1;
	}
	return vm_child_wait(&c, after, term_ms, limit_ms, out, n);
}

void vm_port_no_permission(const char *spec)
{
	static char out[4096];
	const char *a[] = { "/plvm/plrender", "teapot", "--size", "64x48", "--port", spec, "--no-progress", NULL };
	vm_child c;
	int rc = vm_spawn_as(&c, a, 65534) == 0 ? vm_child_wait(&c, NULL, 0, 60000, out, sizeof out) : -1;
	vm_check(rc == 1 && (strstr(out, "ermission") || strstr(out, "not permitted")),
	         "--port %s as nobody (no permission): status %d, %s", spec, rc, out);
}
