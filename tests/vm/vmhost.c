/* The host side of a VM run: answers the guest on the handshake serial port, takes
** QEMU screendumps through QMP when the guest says a picture is drawn, and compares
** them pixel by pixel with the memory port's render of the same frame.
**
**   vmhost HS.sock QMP.sock OUTDIR RESULTS TIMEOUT_S
**
** Guest -> host lines:
**   SHOT PORT NAME FORMAT W H ROT SPEC   screen shows SPEC (W x H in FORMAT, turned
**                                        ROT degrees clockwise) at the top left
**   RESULT PORT PASS|FAIL [why]          the guest's own verdict on a port
**   LOG text                             copied to stdout
**   END                                  the guest is done
** Host -> guest: "OK PASS" or "OK FAIL why" after each SHOT.
** RESULTS gets one line per port: "PORT PASS" or "PORT FAIL", a port failing if
** any of its checks failed (the guest's or a screen comparison).
*/
#include <errno.h>
#include <poll.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include "patchline.h"
#include "frames.h"

#define MAXPORTS 16
static struct { char name[32]; int pass, fail; } ports[MAXPORTS];
static unsigned nports;
static const char *outdir;

static void note(const char *port, int ok)
{
	unsigned i;
	for (i = 0; i < nports; i++)
		if (strcmp(ports[i].name, port) == 0)
			break;
	if (i == nports) {
		if (nports == MAXPORTS)
			return;
		snprintf(ports[nports++].name, sizeof ports[0].name, "%s", port);
	}
	if (ok) ports[i].pass++; else ports[i].fail++;
}

static double now(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

static void msleep(int ms)
{
	struct timespec t = { ms / 1000, (long)(ms % 1000) * 1000000L };
	nanosleep(&t, NULL);
}

static int connect_unix(const char *path, double deadline)
{
	struct sockaddr_un a;
	memset(&a, 0, sizeof a);
	a.sun_family = AF_UNIX;
	snprintf(a.sun_path, sizeof a.sun_path, "%s", path);
	while (now() < deadline) {
		int fd = socket(AF_UNIX, SOCK_STREAM, 0);
		if (fd >= 0 && connect(fd, (struct sockaddr *)&a, sizeof a) == 0)
			return fd;
		if (fd >= 0)
			close(fd);
		msleep(20);
	}
	return -1;
}

/* Line reader over a socket with a deadline. */
typedef struct reader { int fd; char buf[65536]; size_t n; } reader;

static int read_line(reader *r, char *line, size_t max, double deadline)
{
	for (;;) {
		char *nl = memchr(r->buf, '\n', r->n);
		if (nl) {
			size_t len = (size_t)(nl - r->buf);
			size_t c = len < max - 1 ? len : max - 1;
			memcpy(line, r->buf, c);
			line[c] = '\0';
			if (c > 0 && line[c - 1] == '\r')
				line[c - 1] = '\0';
			memmove(r->buf, nl + 1, r->n - len - 1);
			r->n -= len + 1;
			return 0;
		}
		if (r->n == sizeof r->buf)
			r->n = 0;   /* a line longer than the buffer: drop it */
		{
			double left = deadline - now();
			struct pollfd p = { r->fd, POLLIN, 0 };
			ssize_t k;
			if (left <= 0)
				return -1;
			if (poll(&p, 1, (int)(left * 1000) + 1) <= 0)
				continue;
			k = read(r->fd, r->buf + r->n, sizeof r->buf - r->n);
			if (k <= 0)
				return -2;
			r->n += (size_t)k;
		}
	}
}

static reader qmp, hs;

static int qmp_cmd(const char *cmd, double deadline)
{
	char line[4096];
	size_t len = strlen(cmd);
	if (write(qmp.fd, cmd, len) != (ssize_t)len)
		return -1;
	while (read_line(&qmp, line, sizeof line, deadline) == 0) {
		if (strstr(line, "\"return\""))
			return 0;
		if (strstr(line, "\"error\"")) {
			fprintf(stderr, "vmhost: QMP: %s\n", line);
			return -1;
		}
	}
	return -1;
}

#if defined(__GNUC__)
static void say(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
#endif
static void say(const char *fmt, ...)
{
	char b[512];
	va_list ap;
	size_t n;
	va_start(ap, fmt);
	vsnprintf(b, sizeof b - 1, fmt, ap);
	va_end(ap);
	n = strlen(b);
	b[n++] = '\n';
	if (write(hs.fd, b, n) != (ssize_t)n)
		fprintf(stderr, "vmhost: write to guest failed\n");
}

static void save_ppm(const char *path, const unsigned char *rgb, int w, int h)
{
	FILE *f = fopen(path, "wb");
	if (!f)
		return;
	fprintf(f, "P6\n%d %d\n255\n", w, h);
	fwrite(rgb, 3, (size_t)w * (size_t)h, f);
	fclose(f);
}

/* Where logical pixel (x, y) of a w x h image turned rot degrees clockwise lands on
** a screen of sw x sh; written here independently of the port. */
static void place(int rot, int sw, int sh, int x, int y, int *px, int *py)
{
	switch (rot) {
	case 90:  *px = sw - 1 - y; *py = x; break;
	case 180: *px = sw - 1 - x; *py = sh - 1 - y; break;
	case 270: *px = y; *py = sh - 1 - x; break;
	default:  *px = x; *py = y; break;
	}
}

/* "plrender:A+B+C": the host's own plrender writes the reference, at the shot's
** size and format (its PPM is the frame unpacked to 8-bit RGB). */
static int plrender_ref(const char *spec, const char *fmtname, int w, int h, unsigned char *exp,
                        const char *name)
{
	char args[256], size[32], out[512], *argv[48], *tok, *save = NULL;
	const char *bin = getenv("PL_VM_PLRENDER");
	int n = 0, st = -1, pw = 0, ph = 0;
	unsigned char *rgb;
	pid_t pid;

	if (!bin)
		return -1;
	snprintf(args, sizeof args, "%s", spec + 9);
	snprintf(size, sizeof size, "%dx%d", w, h);
	snprintf(out, sizeof out, "%s/%s-plrender.ppm", outdir, name);
	argv[n++] = (char *)(uintptr_t)bin;
	for (tok = strtok_r(args, "+", &save); tok && n < 40; tok = strtok_r(NULL, "+", &save))
		argv[n++] = tok;
	argv[n++] = (char *)(uintptr_t)"--size"; argv[n++] = size;
	argv[n++] = (char *)(uintptr_t)"--format"; argv[n++] = (char *)(uintptr_t)fmtname;
	argv[n++] = (char *)(uintptr_t)"--no-progress";
	argv[n++] = (char *)(uintptr_t)"-o"; argv[n++] = out;
	argv[n] = NULL;
	pid = fork();
	if (pid == 0) {
		execv(bin, argv);
		_exit(127);
	}
	if (pid < 0 || waitpid(pid, &st, 0) < 0 || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
		printf("vmhost: %s: plrender failed (status %d)\n", name, st);
		return -1;
	}
	rgb = vm_ppm_load(out, &pw, &ph);
	if (!rgb || pw != w || ph != h) {
		free(rgb);
		return -1;
	}
	memcpy(exp, rgb, (size_t)w * (size_t)h * 3);
	free(rgb);
	return 0;
}

static void shot(char *args)
{
	char port[32], name[64], fmtname[32], spec[256], path[512], msg[256];
	int w, h, rot, tries, sw = 0, sh = 0, bad = -1, fx = 0, fy = 0;
	pl_format fmt;
	uint8_t *img = NULL, *exp = NULL;
	unsigned char *scr = NULL;
	size_t lb;
	double t0 = now();

	if (sscanf(args, "%31s %63s %31s %d %d %d %255s", port, name, fmtname, &w, &h, &rot, spec) != 7 ||
	    pl_format_parse(fmtname, &fmt) != 0 || w <= 0 || h <= 0 || w > 8192 || h > 8192) {
		say("OK FAIL bad SHOT line");
		note("protocol", 0);
		return;
	}
	lb = pl_format_line_bytes(fmt, w);
	img = calloc((size_t)h, lb);
	exp = malloc((size_t)w * (size_t)h * 3);
	msg[0] = '\0';
	if (img && exp && strncmp(spec, "plrender:", 9) == 0) {
		if (plrender_ref(spec, fmtname, w, h, exp, name) != 0) {
			say("OK FAIL no reference");
			note(port, 0);
			free(img); free(exp);
			return;
		}
	} else if (!img || !exp || vm_frame_image(spec, fmt, w, h, img, lb, msg, sizeof msg) != 0) {
		printf("vmhost: %s: reference render failed: %s\n", name, msg);
		say("OK FAIL no reference");
		note(port, 0);
		free(img); free(exp);
		return;
	}
	if (strncmp(spec, "plrender:", 9) != 0) {
		int y;
		for (y = 0; y < h; y++)
			pl_pixel_unpack_line(fmt, w, img + (size_t)y * lb, exp + (size_t)y * (size_t)w * 3);
	}
	snprintf(path, sizeof path, "%s/%s.ppm", outdir, name);
	/* Deferred-I/O drivers flush a little after the guest's fsync: look again for
	** up to about 5 s before calling it a mismatch. */
	for (tries = 0; tries < 40; tries++) {
		char cmd[700];
		int x, y;
		if (tries)
			msleep(125);
		snprintf(cmd, sizeof cmd,
		         "{\"execute\":\"screendump\",\"arguments\":{\"filename\":\"%s\"}}\n", path);
		free(scr);
		scr = NULL;
		if (qmp_cmd(cmd, now() + 10) != 0 || !(scr = vm_ppm_load(path, &sw, &sh)))
			continue;
		bad = 0;
		for (y = 0; y < h; y++)
			for (x = 0; x < w; x++) {
				int px, py;
				const unsigned char *s, *e = exp + ((size_t)y * (size_t)w + (size_t)x) * 3;
				place(rot, sw, sh, x, y, &px, &py);
				if (px < 0 || py < 0 || px >= sw || py >= sh) { bad++; continue; }
				s = scr + ((size_t)py * (size_t)sw + (size_t)px) * 3;
				if (s[0] != e[0] || s[1] != e[1] || s[2] != e[2]) {
					if (!bad) { fx = x; fy = y; }
					bad++;
				}
			}
		if (bad == 0)
			break;
	}
	if (bad == 0) {
		printf("vmhost: screen %-28s %dx%d %s rot %d: PASS (screendump %dx%d, %d px equal; try %d, %.2f s)\n",
		       name, w, h, fmtname, rot, sw, sh, w * h, tries + 1, now() - t0);
		say("OK PASS");
		note(port, 1);
	} else {
		char ep[520];
		snprintf(ep, sizeof ep, "%s/%s-expected.ppm", outdir, name);
		save_ppm(ep, exp, w, h);
		if (bad < 0)
			printf("vmhost: screen %s: FAIL (no screendump)\n", name);
		else
			printf("vmhost: screen %s: FAIL (%d of %d px differ, first at %d,%d; see %s)\n",
			       name, bad, w * h, fx, fy, ep);
		say("OK FAIL %d", bad);
		note(port, 0);
	}
	free(scr);
	free(img);
	free(exp);
}

int main(int argc, char **argv)
{
	char line[4096];
	double deadline;
	FILE *rf;
	unsigned i;
	int ended = 0;

	if (argc != 6) {
		fprintf(stderr, "usage: vmhost HS.sock QMP.sock OUTDIR RESULTS TIMEOUT_S\n");
		return 2;
	}
	outdir = argv[3];
	vm_frames_data_dir(getenv("PL_VM_DATA") ? getenv("PL_VM_DATA") : "tests/data");
	deadline = now() + atof(argv[5]);
	hs.fd = connect_unix(argv[1], now() + 10);
	qmp.fd = connect_unix(argv[2], now() + 10);
	if (hs.fd < 0 || qmp.fd < 0) {
		fprintf(stderr, "vmhost: cannot connect to QEMU's sockets\n");
		return 1;
	}
	if (read_line(&qmp, line, sizeof line, now() + 10) != 0 ||
	    qmp_cmd("{\"execute\":\"qmp_capabilities\"}\n", now() + 10) != 0) {
		fprintf(stderr, "vmhost: no QMP greeting\n");
		return 1;
	}
	while (!ended) {
		int r = read_line(&hs, line, sizeof line, deadline);
		if (r == -1) { printf("vmhost: timeout waiting for the guest\n"); note("timeout", 0); break; }
		if (r == -2) break;   /* QEMU exited */
		if (strncmp(line, "SHOT ", 5) == 0)
			shot(line + 5);
		else if (strncmp(line, "RESULT ", 7) == 0) {
			char port[32], verdict[16];
			if (sscanf(line + 7, "%31s %15s", port, verdict) == 2)
				note(port, strcmp(verdict, "PASS") == 0);
			printf("vmhost: %s\n", line);
		} else if (strncmp(line, "LOG ", 4) == 0)
			printf("guest: %s\n", line + 4);
		else if (strcmp(line, "END") == 0)
			ended = 1;
	}
	fflush(stdout);
	rf = fopen(argv[4], "a");
	if (!rf)
		return 1;
	for (i = 0; i < nports; i++)
		fprintf(rf, "%s %s %d %d\n", ports[i].name, ports[i].fail || !ports[i].pass ? "FAIL" : "PASS",
		        ports[i].pass, ports[i].fail);
	if (!ended)
		fprintf(rf, "vm-run FAIL 0 1\n");
	fclose(rf);
	return 0;
}
