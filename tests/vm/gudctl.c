/* gudev control-socket client (see gudctl.h). */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/socket.h>
#include <sys/un.h>
#include "gudctl.h"
#include "gudproto.h"
#include "frames.h"
#include "vmlink.h"

int gudctl(const char *sock, char *out, size_t n, const char *fmt, ...)
{
	struct sockaddr_un a;
	char line[512];
	size_t got = 0;
	va_list ap;
	int fd;

	va_start(ap, fmt);
	vsnprintf(line, sizeof line - 1, fmt, ap);
	va_end(ap);
	strcat(line, "\n");
	out[0] = '\0';
	memset(&a, 0, sizeof a);
	a.sun_family = AF_UNIX;
	snprintf(a.sun_path, sizeof a.sun_path, "%s", sock);
	fd = socket(AF_UNIX, SOCK_STREAM, 0);
	if (fd < 0 || connect(fd, (struct sockaddr *)&a, sizeof a) != 0) {
		snprintf(out, n, "ERR connect %s: %s", sock, strerror(errno));
		if (fd >= 0)
			close(fd);
		return -1;
	}
	if (write(fd, line, strlen(line)) < 0) {
		close(fd);
		return -1;
	}
	while (got + 1 < n) {
		ssize_t k = read(fd, out + got, n - 1 - got);
		if (k <= 0)
			break;
		got += (size_t)k;
	}
	out[got] = '\0';
	if (got && out[got - 1] == '\n')
		out[got - 1] = '\0';
	close(fd);
	return strncmp(out, "OK", 2) == 0 ? 0 : -1;
}

int gud_code_format(int code, pl_format *f)
{
	switch (code) {
	case GUDP_FMT_R1: *f = PL_FMT_MONO1; return 0;
	case GUDP_FMT_R8: *f = PL_FMT_GRAY8; return 0;
	case GUDP_FMT_RGB332: *f = PL_FMT_RGB332; return 0;
	case GUDP_FMT_RGB565: *f = PL_FMT_RGB565; return 0;
	case GUDP_FMT_RGB888: *f = PL_FMT_BGR888; return 0;
	case GUDP_FMT_XRGB8888: *f = PL_FMT_XRGB8888; return 0;
	default: return -1;
	}
}

int gud_wait_picture(const char *sock, const char *spec, int timeout_ms, unsigned long *frames,
                     char *info, size_t n)
{
	long end = vm_ms() + timeout_ms;
	char out[256], msg[256];
	int equal = 0, tries = 0;

	info[0] = '\0';
	do {
		unsigned w, h;
		int code;
		unsigned long fr;
		FILE *f;
		pl_format fmt;
		if (tries++)
			vm_sleep_ms(50);
		if (gudctl(sock, out, sizeof out, "DUMP /tmp/gud.dump") != 0) {
			snprintf(info, n, "%s", out);
			continue;
		}
		f = fopen("/tmp/gud.dump", "rb");
		if (!f)
			continue;
		if (fscanf(f, "GUDFB %u %u %d %lu", &w, &h, &code, &fr) == 4 && fgetc(f) == '\n' &&
		    gud_code_format(code, &fmt) == 0 && w > 0 && h > 0 && w <= 4096 && h <= 4096) {
			size_t lb = pl_format_line_bytes(fmt, (int32_t)w), bad = 0, y;
			uint8_t *got = malloc(lb * h), *ref = calloc(h, lb);
			*frames = fr;
			if (got && ref && fread(got, lb, h, f) == h &&
			    vm_frame_image(spec, fmt, (int32_t)w, (int32_t)h, ref, lb, msg, sizeof msg) == 0) {
				for (y = 0; y < h; y++)
					if (memcmp(got + y * lb, ref + y * lb, lb) != 0)
						bad++;
				equal = bad == 0;
				snprintf(info, n, "%ux%u %s, %lu bulk transfers, %zu of %u rows differ", w, h,
				         pl_format_name(fmt), fr, bad, h);
			}
			free(got);
			free(ref);
		}
		fclose(f);
	} while (!equal && vm_ms() < end);
	return equal;
}
