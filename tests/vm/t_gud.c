/* Proving the GUD test device against the kernel's own gud driver:
**   gud-kernel FBDEV SOCKET
** The kernel's gud module (built from Debian's linux-source at test time) is bound
** to gudev over dummy_hcd and gives FBDEV; the project's fbdev port draws into
** it; what gudev received must equal the memory render. */
#include <stdio.h>
#include <string.h>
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
	vm_check(gud_wait_picture(sock, "pattern:2", 10000, &frames, info, sizeof info),
	         "the device received the memory render (kernel driver, raster): %s", info);
	pl_fbdev_port(&fb, PL_ORDER_INTERLACED, &port);
	err = vm_frame_send("pattern:7", &port, fb.width, fb.height, msg, sizeof msg);
	vm_check(err == 0, "interlaced frame into the gud fbdev: %s", err ? fb.msg : "ok");
	vm_check(gud_wait_picture(sock, "pattern:7", 10000, &frames, info, sizeof info),
	         "the device received the memory render (kernel driver, interlaced): %s", info);
	pl_fbdev_close(&fb);
	gudctl(sock, out, sizeof out, "STATS");
	vm_log("gudev: %s", out);
	vm_check(strstr(out, "lz4=0 ") == NULL, "the kernel compressed with LZ4 and the device decompressed it");
	vm_check(strstr(out, "errors=0 ") != NULL, "no protocol errors at the device");
	return 0;
}
