/* examples/fbdemo on a real frame buffer:
**   fbdemo TAG DEVICE   (TAG names the screendumps)
** With --spin 0 the screen must show exactly the frame the host's plrender writes
** for the same options (QEMU screendump against plrender's picture); frames per
** second are printed; SIGTERM stops it with the console back in text mode; a
** missing device is a clear error.
**   plrender-fbdev TAG DEVICE   plrender --port fbdev (below) */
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

static int kd_text(void)
{
	int fd = open("/dev/tty0", O_RDWR | O_NOCTTY), m = -1;
	if (fd >= 0) {
		if (ioctl(fd, KDGETMODE, &m) != 0)
			m = -1;
		close(fd);
	}
	return m == KD_TEXT;
}

/* Runs /plvm/fbdemo with args; term_ms > 0: SIGTERM that long after fbdemo said
** which frame buffer it drew on (its signal handlers are in place by then).
** Returns its exit status (or -1), its output in err. */
static int run_fbdemo(const char *const *args, long term_ms, char *err, size_t n)
{
	const char *argv[40];
	int i = 0;
	argv[i++] = "/plvm/fbdemo";
	while (*args && i < 38)
		argv[i++] = *args++;
	argv[i] = NULL;
	return vm_run(argv, " buffer", term_ms, 120000, err, n);
}

int plvm_fbdemo(int argc, char **argv)
{
	static char err[8192];
	pl_fbdev fb;
	pl_fbdev_config c;
	char fmt[16], name[64];
	const char *tag;
	int rc;

	if (argc < 3)
		return 2;
	tag = argv[1];
	argv++;
	pl_fbdev_config_default(&c);
	c.device = argv[1];
	c.console = PL_FBDEV_OFF;
	if (!vm_check(pl_fbdev_open(&fb, &c) == 0, "open %s: %s", argv[1], fb.msg))
		return 0;
	snprintf(fmt, sizeof fmt, "%s", pl_format_name(fb.format));
	pl_fbdev_close(&fb);
	{
		const char *a[] = { "--fb", argv[1], "--frames", "1", "--spin", "0", "--size", "400x300", "teapot", NULL };
		rc = run_fbdemo(a, 0, err, sizeof err);
		vm_check(rc == 0, "fbdemo teapot 400x300, one frame: status %d", rc);
		snprintf(name, sizeof name, "%s-fbdemo-teapot", tag);
		vm_shot(name, fmt, 400, 300, 0, "plrender:teapot");
	}
	{
		const char *a[] = { "--fb", argv[1], "--frames", "2", "--spin", "0", "--size", "300x400", "--rotate", "90",
		                    "--order", "interlaced", "--shade", "phong", "--algo", "zbuffer", NULL };
		rc = run_fbdemo(a, 0, err, sizeof err);
		vm_check(rc == 0, "fbdemo turned 90, interlaced, phong, zbuffer: status %d", rc);
		snprintf(name, sizeof name, "%s-fbdemo-rot90-interlaced-phong", tag);
		vm_shot(name, fmt, 300, 400, 90,
		        "plrender:teapot+--order+interlaced+--shade+phong+--algo+zbuffer");
	}
	/* Options fbdemo takes from plrender's shared setup (scene.c): analysis and
	** shadows give the same frame as plrender's. */
	{
		static const char *const opt[2][3] = { { "--analysis", "gauss", "analysis" },
		                                       { "--shadows", "williams", "shadows" } };
		unsigned k;
		for (k = 0; k < 2; k++) {
			const char *a[] = { "--fb", argv[1], "--frames", "1", "--spin", "0", "--size", "240x180",
			                    "--algo", "watkins", opt[k][0], opt[k][1], NULL };
			char ref[96];
			rc = run_fbdemo(a, 0, err, sizeof err);
			vm_check(rc == 0, "fbdemo %s %s: status %d %s", opt[k][0], opt[k][1], rc, err);
			snprintf(name, sizeof name, "%s-fbdemo-%s", tag, opt[k][2]);
			snprintf(ref, sizeof ref, "plrender:teapot+--algo+watkins+%s+%s", opt[k][0], opt[k][1]);
			vm_shot(name, fmt, 240, 180, 0, ref);
		}
	}
	{
		const char *a[] = { "--fb", argv[1], "--frames", "4", "--spin", "30", "--size", "160x120", NULL };
		rc = run_fbdemo(a, 0, err, sizeof err);
		vm_check(rc == 0 && strstr(err, "fps") != NULL, "fbdemo prints frames per second: %s",
		         strstr(err, "fbdemo: 4 frames") ? strstr(err, "fbdemo: 4 frames") : err);
	}
	{
		const char *a[] = { "--fb", argv[1], "--frames", "0", "--spin", "10", "--size", "200x150", NULL };
		rc = run_fbdemo(a, 1500, err, sizeof err);
		vm_check(rc == 0 && strstr(err, "interrupted") != NULL, "SIGTERM stops fbdemo cleanly (status %d)", rc);
		vm_check(kd_text(), "the console is back in text mode after SIGTERM");
	}
	{
		const char *a[] = { "--fb", "/dev/fb9", "--frames", "1", NULL };
		rc = run_fbdemo(a, 0, err, sizeof err);
		vm_check(rc == 1 && strstr(err, "/dev/fb9"), "a missing frame buffer: status %d, %s", rc, err);
	}
	return 0;
}

/* ---- plrender --port fbdev -------------------------------------------------------- */

/* Runs /plvm/plrender with args (bounded). */
static int run_plrender(const char *const *args, char *out, size_t n)
{
	const char *argv[48];
	int i = 0;
	argv[i++] = "/plvm/plrender";
	while (*args && i < 46)
		argv[i++] = *args++;
	argv[i] = NULL;
	return vm_run(argv, NULL, 0, 180000, out, n);
}

/* Rows 0..h-1, pixels 0..w-1 of the visible page, read back with pread(), against
** the RGB picture rgb. Returns the number of rows that differ, -1 on error. */
static long screen_rows_differ(const char *dev, pl_format f, int32_t w, int32_t h, const unsigned char *rgb)
{
	struct fb_var_screeninfo v;
	struct fb_fix_screeninfo x;
	int fd = open(dev, O_RDONLY);
	size_t len, got = 0, skip;
	uint8_t *page;
	long bad;
	if (fd < 0 || ioctl(fd, FBIOGET_VSCREENINFO, &v) != 0 || ioctl(fd, FBIOGET_FSCREENINFO, &x) != 0 ||
	    v.bits_per_pixel < 8 || (uint32_t)h > v.yres || (uint32_t)w > v.xres) {
		if (fd >= 0)
			close(fd);
		return -1;
	}
	len = (size_t)x.line_length * (size_t)h;
	skip = (size_t)v.xoffset * (v.bits_per_pixel / 8);
	page = malloc(len);
	while (page && got < len) {
		ssize_t k = pread(fd, page + got, len - got, (off_t)v.yoffset * (off_t)x.line_length + (off_t)got);
		if (k <= 0)
			break;
		got += (size_t)k;
	}
	close(fd);
	bad = page && got == len ? vm_rows_differ(f, page + skip, x.line_length, 0, 1, h, rgb, w) : -1;
	free(page);
	return bad;
}

/*   plrender-fbdev TAG DEVICE
** plrender ... --port fbdev:DEVICE: the host compares QEMU's screendump with its
** own plrender's picture for the same options; the -o file written in the same run
** equals what the frame buffer holds; a missing device is a clear error. */
int plvm_plrender_fbdev(int argc, char **argv)
{
	static char out[8192];
	pl_fbdev fb;
	pl_fbdev_config c;
	char fmt[16], name[64], spec[160];
	const char *tag, *dev;
	unsigned char *ppm;
	int rc, pw = 0, ph = 0;
	int32_t w, h;

	if (argc < 3)
		return 2;
	tag = argv[1];
	dev = argv[2];
	pl_fbdev_config_default(&c);
	c.device = dev;
	c.console = PL_FBDEV_OFF;
	if (!vm_check(pl_fbdev_open(&fb, &c) == 0, "open %s: %s", dev, fb.msg))
		return 0;
	snprintf(fmt, sizeof fmt, "%s", pl_format_name(fb.format));
	w = fb.width;
	h = fb.height;
	pl_fbdev_close(&fb);

	/* Without --size the picture takes the screen's size; -o as well. */
	snprintf(spec, sizeof spec, "fbdev:%s", dev);
	{
		const char *a[] = { "teapot", "--algo", "watkins", "--shade", "gouraud", "--port", spec, "--format", fmt,
		                    "-o", "/tmp/cli-fb.ppm", "--no-progress", NULL };
		unlink("/tmp/cli-fb.ppm");
		rc = run_plrender(a, out, sizeof out);
		vm_check(rc == 0, "plrender --port %s -o /tmp/cli-fb.ppm: status %d %s", spec, rc, out);
		snprintf(name, sizeof name, "%s-plrender-port", tag);
		vm_shot(name, fmt, (int)w, (int)h, 0, "plrender:teapot+--algo+watkins+--shade+gouraud");
		ppm = vm_ppm_load("/tmp/cli-fb.ppm", &pw, &ph);
		if (vm_check(ppm && pw == w && ph == h, "-o written next to --port, at the screen's size (%dx%d)", pw, ph)) {
			long bad = screen_rows_differ(dev, fb.format, w, h, ppm);
			vm_check(bad == 0, "the frame buffer holds the -o picture (%ld of %d rows differ)", bad, (int)h);
		}
		free(ppm);
	}
	/* Turned, interlaced, a size of its own, -o PNG. */
	snprintf(spec, sizeof spec, "fbdev:%s,rotate=90,single", dev);
	{
		const char *a[] = { "teapot", "--size", "240x320", "--order", "interlaced", "--shade", "phong", "--algo",
		                    "zbuffer", "--port", spec, "-o", "/tmp/cli-fb.png", "--no-progress", NULL };
		FILE *f;
		unsigned char sig[8] = { 0 };
		unlink("/tmp/cli-fb.png");
		rc = run_plrender(a, out, sizeof out);
		vm_check(rc == 0, "plrender --port %s --size 240x320 --order interlaced: status %d %s", spec, rc, out);
		snprintf(name, sizeof name, "%s-plrender-port-rot90", tag);
		vm_shot(name, fmt, 240, 320, 90, "plrender:teapot+--order+interlaced+--shade+phong+--algo+zbuffer");
		f = fopen("/tmp/cli-fb.png", "rb");
		vm_check(f && fread(sig, 1, 8, f) == 8 && memcmp(sig, "\211PNG\r\n\032\n", 8) == 0,
		         "and -o /tmp/cli-fb.png is written too");
		if (f)
			fclose(f);
	}
	/* Errors: a missing device, a bad item; no -o is written then. */
	{
		const char *a[] = { "teapot", "--port", "fbdev:/dev/fb9", "-o", "/tmp/cli-none.ppm", "--no-progress", NULL };
		rc = run_plrender(a, out, sizeof out);
		vm_check(rc == 1 && strstr(out, "/dev/fb9") && access("/tmp/cli-none.ppm", F_OK) != 0,
		         "--port fbdev:/dev/fb9: status %d, %s", rc, out);
	}
	{
		const char *a[] = { "teapot", "--port", "fbdev:/dev/fb0,rotate=400", "--no-progress", NULL };
		rc = run_plrender(a, out, sizeof out);
		vm_check(rc == 1 && strstr(out, "rotate"), "--port fbdev:...,rotate=400: status %d, %s", rc, out);
	}
	return 0;
}
