/* Proving the GUD test device against the kernel's own gud driver:
**   gud-kernel FBDEV SOCKET
** The kernel's gud module (built from Debian's linux-source at test time) is bound
** to gudev over dummy_hcd and gives FBDEV; the project's fbdev port draws into
** it; what gudev received must equal the memory render.
**   plrender-gud SOCKET
** plrender --port gud into the same device (after the libusb host's tests). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "patchline.h"
#include "patchline/fbdev.h"
#include "frames.h"
#include "gudctl.h"
#include "vmlink.h"
#include "plvm.h"

/* Are the request codes of `want` (hex, space separated) a subsequence of log? */
static int in_order(const char *log, const char *want)
{
	char w[256], *tok, *save = NULL;
	const char *p = log;
	snprintf(w, sizeof w, "%s", want);
	for (tok = strtok_r(w, " ", &save); tok; tok = strtok_r(NULL, " ", &save)) {
		const char *q = p;
		size_t len = strlen(tok);
		for (;;) {
			q = strstr(q, tok);
			if (!q)
				return 0;
			if ((q == log || q[-1] == ' ' || q[-1] == '=') && (q[len] == ' ' || q[len] == '\0' || q[len] == '('))
				break;
			q++;
		}
		p = q + len;
	}
	return 1;
}

int plvm_gud_kernel(int argc, char **argv)
{
	const char *dev, *sock;
	char out[4608], info[200], msg[256];
	pl_fbdev fb;
	pl_fbdev_config c;
	pl_port port;
	unsigned long frames = 0;
	const char *log;
	int err;

	if (argc < 3) {
		fprintf(stderr, "usage: plvm usb gud-kernel FBDEV SOCKET\n");
		return 2;
	}
	dev = argv[1];
	sock = argv[2];
	gudctl(sock, out, sizeof out, "STATS");
	log = strstr(out, "log=");
	vm_log("gudev after the kernel's probe: %s", out);
	vm_check(log && in_order(log, "01 40 41 50 51 53 54 56 55"),
	         "the kernel driver probed: descriptor, formats, properties, connectors, connector "
	         "properties, force detect, status, EDID, modes");
	vm_check(log && in_order(log, "61 63 62 64"),
	         "and set the display up: state check, controller enable, state commit, display enable");

	pl_fbdev_config_default(&c);
	c.device = dev;
	c.console = PL_FBDEV_OFF;
	err = pl_fbdev_open(&fb, &c);
	if (!vm_check(err == 0, "open the gud driver's %s: %s", dev, err ? fb.msg : "ok"))
		return 0;
	vm_log("gud fbdev: %s %ux%u %u bpp %s, line_length %zu", fb.id, (unsigned)fb.xres, (unsigned)fb.yres,
	       fb.bpp, pl_format_name(fb.format), fb.stride);
	vm_check(fb.format == PL_FMT_RGB565, "the kernel's gud fbdev is rgb565 (the device offers it): %s",
	         pl_format_name(fb.format));
	pl_fbdev_port(&fb, PL_ORDER_RASTER, &port);
	err = vm_frame_send("pattern:2", &port, fb.width, fb.height, msg, sizeof msg);
	vm_check(err == 0, "raster frame into the gud fbdev: %s", err ? fb.msg : "ok");
	vm_check(gud_wait_picture(sock, "pattern:2", 30000, &frames, info, sizeof info),
	         "the device received the memory render (kernel driver, raster): %s", info);
	pl_fbdev_port(&fb, PL_ORDER_INTERLACED, &port);
	err = vm_frame_send("pattern:7", &port, fb.width, fb.height, msg, sizeof msg);
	vm_check(err == 0, "interlaced frame into the gud fbdev: %s", err ? fb.msg : "ok");
	vm_check(gud_wait_picture(sock, "pattern:7", 30000, &frames, info, sizeof info),
	         "the device received the memory render (kernel driver, interlaced): %s", info);
	pl_fbdev_close(&fb);
	gudctl(sock, out, sizeof out, "STATS");
	vm_log("gudev: %s", out);
	vm_check(strstr(out, "lz4=0 ") == NULL, "the kernel compressed with LZ4 and the device decompressed it");
	vm_check(strstr(out, "errors=0 ") != NULL, "no protocol errors at the device");
	return 0;
}

/* ---- plrender --port gud ----------------------------------------------------------------- */

/* Polls gudev's picture (bounded) until its top-left w x h, unpacked, equals rgb.
** Returns the rows that differ at the last look (0: equal), -1 if none came. */
static long gud_rows_differ(const char *sock, const unsigned char *rgb, int32_t w, int32_t h, long timeout_ms,
                            char *info, size_t n)
{
	long end = vm_ms() + timeout_ms, bad = -1;
	char out[256];
	snprintf(info, n, "no picture");
	do {
		unsigned dw, dh;
		int code;
		unsigned long fr;
		pl_format fmt;
		FILE *f;
		if (bad != -1)
			vm_sleep_ms(100);
		if (gudctl(sock, out, sizeof out, "DUMP /tmp/gud-cli.dump") != 0 || !(f = fopen("/tmp/gud-cli.dump", "rb"))) {
			bad = bad < 0 ? -2 : bad;
			continue;
		}
		if (fscanf(f, "GUDFB %u %u %d %lu", &dw, &dh, &code, &fr) == 4 && fgetc(f) == '\n' &&
		    gud_code_format(code, &fmt) == 0 && dw >= (unsigned)w && dh >= (unsigned)h && dw <= 4096 && dh <= 4096) {
			size_t lb = pl_format_line_bytes(fmt, (int32_t)dw);
			uint8_t *img = malloc(lb * dh);
			if (img && fread(img, lb, dh, f) == dh) {
				bad = vm_rows_differ(fmt, img, lb, 0, 1, h, rgb, w);
				snprintf(info, n, "device %ux%u %s, %lu bulk transfers, %ld of %d rows differ", dw, dh,
				         pl_format_name(fmt), fr, bad, (int)h);
			}
			free(img);
		}
		fclose(f);
	} while (bad != 0 && vm_ms() < end);
	return bad < 0 ? -1 : bad;
}

/* One plrender run with --port SPEC (and -o /tmp/cli-gud.ppm): status 0, and the
** device received the -o picture. */
static void plrender_gud_case(const char *sock, const char *const *args, const char *what)
{
	static char out[8192];
	const char *argv[40];
	char info[200];
	unsigned char *ppm;
	int i = 0, rc, w = 0, h = 0;
	argv[i++] = "/plvm/plrender";
	while (*args && i < 36)
		argv[i++] = *args++;
	argv[i++] = "-o";
	argv[i++] = "/tmp/cli-gud.ppm";
	argv[i++] = "--no-progress";
	argv[i] = NULL;
	unlink("/tmp/cli-gud.ppm");
	rc = vm_run(argv, NULL, 0, 180000, out, sizeof out);
	if (!vm_check(rc == 0, "plrender %s: status %d %s", what, rc, out))
		return;
	ppm = vm_ppm_load("/tmp/cli-gud.ppm", &w, &h);
	if (vm_check(ppm != NULL, "%s: -o written too (%dx%d)", what, w, h))
		vm_check(gud_rows_differ(sock, ppm, w, h, 15000, info, sizeof info) == 0,
		         "%s: the device received plrender's -o picture: %s", what, info);
	free(ppm);
}

/*   plrender-gud SOCKET
** plrender ... --port gud[...] against gudev (the libusb host detaches nothing:
** the kernel's gud module is unloaded by then). */
int plvm_plrender_gud(int argc, char **argv)
{
	static char out[4096];
	const char *sock;
	if (argc < 2)
		return 2;
	sock = argv[1];
	if (gudctl(sock, out, sizeof out, "SET formats=01,30,40,80 lz4=1 maxbuf=0") != 0)
		vm_check(0, "gudev SET: %s", out);
	{
		const char *a[] = { "teapot", "--algo", "watkins", "--shade", "gouraud", "--port", "gud",
		                    "--format", "xrgb8888", NULL };
		plrender_gud_case(sock, a, "--port gud (the device's size, xrgb8888, LZ4)");
	}
	{
		const char *a[] = { "teapot", "--size", "200x150", "--shade", "phong", "--algo", "zbuffer", "--port",
		                    "gud:1d50:614d,format=rgb565,nolz4", "--format", "rgb565", NULL };
		plrender_gud_case(sock, a, "--port gud:1d50:614d,format=rgb565,nolz4 --size 200x150");
	}
	{
		const char *a[] = { "/plvm/plrender", "teapot", "--port", "gud:1234:5678", "--no-progress", NULL };
		int rc = vm_run(a, NULL, 0, 60000, out, sizeof out);
		vm_check(rc == 1 && strstr(out, "gud:1234:5678"), "--port gud:1234:5678 (no such device): status %d, %s",
		         rc, out);
	}
	vm_port_no_permission("gud");
	return 0;
}
