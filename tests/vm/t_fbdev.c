/* Guest tests of ports/fbdev against the kernel's own drivers:
**   fbdev-screen TAG DEV   a frame buffer with a display behind it (bochs-drm,
**                          vesafb, gud): the host compares QEMU's screendump (or
**                          the USB test device compares what it received)
**   fbdev-vfb DEV          vfb (memory only): 1/8/16/24/32 bpp, panning, read back
*/
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/ioctl.h>
#include <sys/wait.h>
#include <linux/fb.h>
#include <linux/kd.h>
#include "patchline.h"
#include "patchline/fbdev.h"
#include "frames.h"
#include "vmlink.h"
#include "plvm.h"

static int kd_mode(void)
{
	int fd = open("/dev/tty0", O_RDWR | O_NOCTTY), m = -1;
	if (fd < 0)
		return -1;
	if (ioctl(fd, KDGETMODE, &m) != 0)
		m = -1;
	close(fd);
	return m;
}

/* Opens with cfg, draws spec at w x h (0 = the whole screen) in order, asks the
** host (screen) or the caller's check for the picture. Returns 0 when drawn. */
static int draw(const pl_fbdev_config *c, pl_order order, const char *spec, int32_t w, int32_t h,
                pl_fbdev *fb, int keep_open)
{
	pl_port port;
	char msg[256];
	int err = pl_fbdev_open(fb, c);
	if (!vm_check(err == 0, "open %s rot %d: %s", c->device, c->rotate, err ? fb->msg : "ok"))
		return err;
	pl_fbdev_port(fb, order, &port);
	if (w == 0) { w = fb->width; h = fb->height; }
	err = vm_frame_send(spec, &port, w, h, msg, sizeof msg);
	vm_check(err == 0, "%s %dx%d order %d through the port: %s", spec, (int)w, (int)h, (int)order,
	         err ? fb->msg : "ok");
	if (!keep_open)
		pl_fbdev_close(fb);
	return err;
}

static void fault_tests(const char *dev)
{
	pl_fbdev fb;
	pl_fbdev_config c;
	pid_t pid;
	int st, err;

	pl_fbdev_config_default(&c);
	c.device = "/dev/fb9";
	err = pl_fbdev_open(&fb, &c);
	vm_check(err == PL_ERR_NODEV, "missing device gives PL_ERR_NODEV (%d): %s", err, fb.msg);
	vm_check(kd_mode() == KD_TEXT, "console in text mode after the failed open");

	/* No permission: a child without root's rights. */
	pid = fork();
	if (pid == 0) {
		if (setgid(65534) != 0 || setuid(65534) != 0)
			_exit(3);
		c.device = dev;
		err = pl_fbdev_open(&fb, &c);
		_exit(err == PL_ERR_PERM ? 0 : 1);
	}
	st = -1;
	waitpid(pid, &st, 0);
	vm_check(WIFEXITED(st) && WEXITSTATUS(st) == 0, "no permission gives PL_ERR_PERM (child status %d)", st);

	/* SIGTERM while open: the port's handler restores the console, then the
	** signal kills the process as it would have. */
	pid = fork();
	if (pid == 0) {
		c.device = dev;
		c.console = PL_FBDEV_ON;
		if (pl_fbdev_open(&fb, &c) != 0)
			_exit(1);
		if (kd_mode() != KD_GRAPHICS)
			_exit(2);
		raise(SIGTERM);
		_exit(4);
	}
	st = -1;
	waitpid(pid, &st, 0);
	vm_check(WIFSIGNALED(st) && WTERMSIG(st) == SIGTERM, "SIGTERM ends the process (status %d)", st);
	vm_check(kd_mode() == KD_TEXT, "console back in text mode after SIGTERM");

	/* exit() without close: atexit restores the console. */
	pid = fork();
	if (pid == 0) {
		c.device = dev;
		c.console = PL_FBDEV_ON;
		if (pl_fbdev_open(&fb, &c) != 0)
			_exit(1);
		exit(0);
	}
	st = -1;
	waitpid(pid, &st, 0);
	vm_check(WIFEXITED(st) && WEXITSTATUS(st) == 0 && kd_mode() == KD_TEXT,
	         "console back in text mode after exit() without close");

	/* The caller's stop flag (set by its own SIGINT handler): PL_ERR_INTR. */
	{
		static volatile sig_atomic_t stop;
		pl_port port;
		char msg[256];
		pl_fbdev_config_default(&c);
		c.device = dev;
		c.stop = &stop;
		stop = 1;
		if (pl_fbdev_open(&fb, &c) == 0) {
			pl_fbdev_port(&fb, PL_ORDER_RASTER, &port);
			err = vm_frame_send("pattern:0", &port, fb.width, fb.height, msg, sizeof msg);
			vm_check(err == PL_ERR_INTR, "stop flag gives PL_ERR_INTR (%d): %s", err, fb.msg);
			pl_fbdev_close(&fb);
			vm_check(kd_mode() == KD_TEXT, "console back in text mode after the interrupted frame");
		} else {
			vm_check(0, "open for the stop test: %s", fb.msg);
		}
	}
}

int plvm_fbdev_screen(int argc, char **argv)
{
	pl_fbdev fb;
	pl_fbdev_config c;
	const char *tag, *dev;
	char name[64];
	int rots[3] = { 90, 180, 270 }, i, err;

	if (argc < 3) {
		fprintf(stderr, "usage: plvm fbdev-screen TAG DEVICE [expected-format]\n");
		return 2;
	}
	tag = argv[1];
	dev = argv[2];
	pl_fbdev_config_default(&c);
	c.device = dev;

	/* Raster, top-field-first and bottom-field-first emission all reach the screen. */
	if (draw(&c, PL_ORDER_RASTER, "pattern:0", 0, 0, &fb, 1) == 0) {
		vm_log("fbdev %s: %s %ux%u %u bpp %s, line_length %zu, %s buffer%s", dev, fb.id,
		       (unsigned)fb.xres, (unsigned)fb.yres, fb.bpp, pl_format_name(fb.format), fb.stride,
		       fb.double_buffered ? "double" : "single", fb.msg[0] ? "" : "");
		if (argc > 3)
			vm_check(strcmp(pl_format_name(fb.format), argv[3]) == 0, "%s format is %s (expected %s)",
			         tag, pl_format_name(fb.format), argv[3]);
		vm_check(!fb.console || kd_mode() == KD_GRAPHICS, "console in KD_GRAPHICS while open");
		snprintf(name, sizeof name, "%s-raster", tag);
		vm_shot(name, pl_format_name(fb.format), fb.width, fb.height, 0, "pattern:0");
		{
			pl_port port;
			char msg[256];
			pl_fbdev_port(&fb, PL_ORDER_INTERLACED, &port);
			err = vm_frame_send("pattern:1", &port, fb.width, fb.height, msg, sizeof msg);
			vm_check(err == 0, "interlaced (top first) frame: %s", err ? fb.msg : "ok");
			snprintf(name, sizeof name, "%s-interlaced", tag);
			vm_shot(name, pl_format_name(fb.format), fb.width, fb.height, 0, "pattern:1");
			pl_fbdev_port(&fb, PL_ORDER_INTERLACED_BOTTOM, &port);
			err = vm_frame_send("pattern:2", &port, fb.width, fb.height, msg, sizeof msg);
			vm_check(err == 0, "interlaced (bottom first) frame: %s", err ? fb.msg : "ok");
			snprintf(name, sizeof name, "%s-interlaced-bottom", tag);
			vm_shot(name, pl_format_name(fb.format), fb.width, fb.height, 0, "pattern:2");
			/* A smaller image sits at the top left. */
			pl_fbdev_port(&fb, PL_ORDER_RASTER, &port);
			err = vm_frame_send("pattern:4", &port, fb.width / 2 + 1, fb.height / 3, msg, sizeof msg);
			vm_check(err == 0, "small frame: %s", err ? fb.msg : "ok");
			snprintf(name, sizeof name, "%s-small", tag);
			vm_shot(name, pl_format_name(fb.format), fb.width / 2 + 1, fb.height / 3, 0, "pattern:4");
			/* A frame larger than the screen is refused, not clipped silently. */
			err = vm_frame_send("pattern:4", &port, fb.width + 1, fb.height, msg, sizeof msg);
			vm_check(err == PL_ERR_ARG, "a frame wider than the screen is refused: %s", fb.msg);
		}
		err = pl_fbdev_close(&fb);
		vm_check(err == 0 && kd_mode() == KD_TEXT, "close restores the text console");
	}
	for (i = 0; i < 3; i++) {
		char spec[32];
		c.rotate = rots[i];
		snprintf(spec, sizeof spec, "pattern:%d", 5 + i);
		if (draw(&c, PL_ORDER_RASTER, spec, 0, 0, &fb, 1) == 0) {
			snprintf(name, sizeof name, "%s-rot%d", tag, rots[i]);
			vm_shot(name, pl_format_name(fb.format), fb.width, fb.height, rots[i], spec);
			pl_fbdev_close(&fb);
		}
	}
	c.rotate = 0;

	/* Vertical sync: bounded, and a refusing driver turns it off. */
	c.vsync = 1;
	c.vsync_timeout_ms = 200;
	if (draw(&c, PL_ORDER_RASTER, "pattern:8", 0, 0, &fb, 1) == 0) {
		vm_log("fbdev %s: vsync after one frame: %s (%s)", dev, fb.vsync ? "on" : "off",
		       fb.msg[0] ? fb.msg : "no note");
		snprintf(name, sizeof name, "%s-vsync", tag);
		vm_shot(name, pl_format_name(fb.format), fb.width, fb.height, 0, "pattern:8");
		pl_fbdev_close(&fb);
	}
	c.vsync = 0;

	/* Double buffering where the driver pans; a clear error where it is required
	** and the driver cannot. */
	c.double_buffer = PL_FBDEV_ON;
	err = pl_fbdev_open(&fb, &c);
	if (err == 0) {
		vm_log("fbdev %s: pans (yres_virtual %u)", dev, (unsigned)fb.yres_virtual);
		pl_fbdev_close(&fb);
	} else {
		vm_check(err == PL_ERR_UNSUPPORTED, "double buffering refused clearly: %s", fb.msg);
	}
	vm_check(kd_mode() == KD_TEXT, "console in text mode after that");
	c.double_buffer = PL_FBDEV_AUTO;

	fault_tests(dev);
	return 0;
}

/* ---- vfb: read back ---------------------------------------------------------------- */

static unsigned get_px(const uint8_t *row, unsigned bpp, uint32_t x)
{
	switch (bpp) {
	case 1: return (row[x / 8] >> (7 - x % 8)) & 1u;
	case 8: return row[x];
	case 16: return (unsigned)row[2 * x] | (unsigned)row[2 * x + 1] << 8;
	case 24: return (unsigned)row[3 * x] | (unsigned)row[3 * x + 1] << 8 | (unsigned)row[3 * x + 2] << 16;
	default: return (unsigned)row[4 * x] | (unsigned)row[4 * x + 1] << 8 |
	                (unsigned)row[4 * x + 2] << 16 | (unsigned)row[4 * x + 3] << 24;
	}
}

/* Reads the visible page back through read() and compares it with the reference. */
static int read_back(const char *dev, pl_fbdev *fb, const char *spec, int32_t w, int32_t h, int invert)
{
	struct fb_var_screeninfo v;
	struct fb_fix_screeninfo f;
	int fd = open(dev, O_RDONLY), bad = 0, fx = -1, fy = -1;
	size_t lb = pl_format_line_bytes(fb->format, w);
	uint8_t *img = calloc((size_t)h, lb), *row = NULL;
	char msg[256];
	int32_t x, y;

	if (fd < 0 || !img || ioctl(fd, FBIOGET_VSCREENINFO, &v) != 0 || ioctl(fd, FBIOGET_FSCREENINFO, &f) != 0 ||
	    vm_frame_image(spec, fb->format, w, h, img, lb, msg, sizeof msg) != 0) {
		if (fd >= 0) close(fd);
		free(img);
		return vm_check(0, "read back setup failed");
	}
	/* The whole visible page in one read. */
	{
		size_t len = (size_t)f.line_length * v.yres, got = 0;
		row = malloc(len);
		while (row && got < len) {
			ssize_t k = pread(fd, row + got, len - got, (off_t)v.yoffset * (off_t)f.line_length + (off_t)got);
			if (k <= 0) { bad = -1; break; }
			got += (size_t)k;
		}
	}
	for (y = 0; y < h && row && bad >= 0; y++) {
		for (x = 0; x < w; x++) {
			uint32_t px, py;
			unsigned want, got;
			switch (fb->rotate) {
			case 90: px = v.xres - 1u - (uint32_t)y; py = (uint32_t)x; break;
			case 180: px = v.xres - 1u - (uint32_t)x; py = v.yres - 1u - (uint32_t)y; break;
			case 270: px = (uint32_t)y; py = v.yres - 1u - (uint32_t)x; break;
			default: px = (uint32_t)x; py = (uint32_t)y; break;
			}
			want = get_px(img + (size_t)y * lb, v.bits_per_pixel, (uint32_t)x);
			got = get_px(row + (size_t)py * f.line_length, v.bits_per_pixel, px + v.xoffset);
			if (invert)
				want ^= 1u;
			if (v.bits_per_pixel == 32)   /* vfb has 8 transparency bits; X is ours */
				want |= 0xFF000000u, got |= 0xFF000000u;
			if (want != got) { if (!bad) { fx = x; fy = y; } bad++; }
		}
	}
	free(row);
	free(img);
	close(fd);
	return vm_check(bad == 0, "vfb %u bpp rot %d %s read back (page at yoffset %u): %d px differ (first %d,%d)",
	                (unsigned)v.bits_per_pixel, fb->rotate, spec, (unsigned)v.yoffset, bad, fx, fy);
}

int plvm_fbdev_vfb(int argc, char **argv)
{
	static const struct { unsigned bpp; pl_format fmt; int invert; } modes[] = {
		{ 32, PL_FMT_XBGR8888, 0 }, { 24, PL_FMT_RGB888, 0 }, { 16, PL_FMT_BGR565, 0 },
		{ 8, PL_FMT_RGB332, 0 }, { 1, PL_FMT_MONO1, 1 }
	};
	const char *dev;
	pl_fbdev fb;
	pl_fbdev_config c;
	unsigned i;
	int err;

	if (argc < 2) {
		fprintf(stderr, "usage: plvm fbdev-vfb DEVICE\n");
		return 2;
	}
	dev = argv[1];
	pl_fbdev_config_default(&c);
	c.device = dev;
	c.console = PL_FBDEV_OFF;
	for (i = 0; i < sizeof modes / sizeof modes[0]; i++) {
		c.bpp = modes[i].bpp;
		c.rotate = i == 2 ? 90 : i == 3 ? 270 : i == 4 ? 180 : 0;
		err = pl_fbdev_open(&fb, &c);
		if (!vm_check(err == 0, "vfb open at %u bpp: %s", modes[i].bpp, err ? fb.msg : "ok"))
			continue;
		vm_check(fb.format == modes[i].fmt, "vfb %u bpp is %s (expected %s)", modes[i].bpp,
		         pl_format_name(fb.format), pl_format_name(modes[i].fmt));
		vm_check(fb.double_buffered, "vfb %u bpp double buffered (yres_virtual %u)", modes[i].bpp,
		         (unsigned)fb.yres_virtual);
		if (fb.format == modes[i].fmt) {
			pl_port port;
			char msg[256];
			const char *specs[2] = { "pattern:3", "pattern:6" };
			int k;
			pl_fbdev_port(&fb, i % 2 ? PL_ORDER_INTERLACED : PL_ORDER_RASTER, &port);
			for (k = 0; k < 2; k++) {
				err = vm_frame_send(specs[k], &port, fb.width, fb.height, msg, sizeof msg);
				vm_check(err == 0, "vfb frame %d: %s", k, err ? fb.msg : "ok");
				read_back(dev, &fb, specs[k], fb.width, fb.height, modes[i].invert);
			}
			if (modes[i].bpp == 8) {
				struct fb_cmap cm;
				uint16_t r[256], g[256], b[256];
				int fd = open(dev, O_RDONLY), ok = 0;
				memset(&cm, 0, sizeof cm);
				cm.len = 256; cm.red = r; cm.green = g; cm.blue = b;
				if (fd >= 0 && ioctl(fd, FBIOGETCMAP, &cm) == 0)
					ok = r[0xE0] == 0xFFFF && g[0x1C] == 0xFFFF && b[0x03] == 0xFFFF &&
					     r[0x20] == 0x2424 && b[0x01] == 0x5555 && r[0] == 0 && g[0] == 0;
				if (fd >= 0) close(fd);
				vm_check(ok, "vfb 8 bpp has the RGB332 palette loaded");
			}
		}
		pl_fbdev_close(&fb);
	}
	c.bpp = 32;
	c.rotate = 0;
	c.vsync = 1;
	err = pl_fbdev_open(&fb, &c);
	if (vm_check(err == 0, "vfb open with vsync: %s", err ? fb.msg : "ok")) {
		pl_port port;
		char msg[256];
		pl_fbdev_port(&fb, PL_ORDER_RASTER, &port);
		err = vm_frame_send("pattern:1", &port, fb.width, fb.height, msg, sizeof msg);
		vm_check(err == 0 && !fb.vsync, "a driver that refuses vsync: frame drawn, vsync off (%s)", fb.msg);
		pl_fbdev_close(&fb);
	}
	c.vsync = 0;
	/* A layout the port cannot drive: ARGB1555 (vfb gives it for 16 bpp with
	** one transparency bit), set up behind the port's back. */
	{
		struct fb_var_screeninfo v;
		int fd = open(dev, O_RDWR);
		if (fd >= 0 && ioctl(fd, FBIOGET_VSCREENINFO, &v) == 0) {
			v.bits_per_pixel = 16;
			v.transp.length = 1;
			v.activate = FB_ACTIVATE_NOW;
			if (ioctl(fd, FBIOPUT_VSCREENINFO, &v) == 0) {
				c.bpp = 0;
				err = pl_fbdev_open(&fb, &c);
				vm_check(err == PL_ERR_UNSUPPORTED && strstr(fb.msg, "green 5/5"),
				         "ARGB1555 refused with what the driver offered: %s", fb.msg);
				pl_fbdev_close(&fb);
			} else {
				vm_check(0, "vfb refused ARGB1555: %s", strerror(errno));
			}
			v.bits_per_pixel = 32;
			v.transp.length = 0;
			(void)ioctl(fd, FBIOPUT_VSCREENINFO, &v);
		}
		if (fd >= 0)
			close(fd);
	}
	(void)argc;
	return 0;
}
