/* Host tests of ports/fbdev's layout rules (no device needed; the VM test drives
** the real drivers): formats from offsets and lengths, refusals, the RGB332
** palette against the core's unpacking, the rotation maps, and the errors of
** open on a missing device. */
#include <string.h>
#include <linux/fb.h>
#include "pltest.h"
#include "patchline.h"
#include "patchline/fbdev.h"
#include "fbdev/fbdev_layout.h"

static int derive(uint32_t bpp, uint32_t visual, uint32_t ro, uint32_t rl, uint32_t go, uint32_t gl,
                  uint32_t bo, uint32_t bl, pl_fbdev_layout *out, char *msg)
{
	pl_fbdev_layout_in in;
	memset(&in, 0, sizeof in);
	in.type = FB_TYPE_PACKED_PIXELS;
	in.visual = visual;
	in.bpp = bpp;
	in.r_off = ro; in.r_len = rl; in.g_off = go; in.g_len = gl; in.b_off = bo; in.b_len = bl;
	return pl_fbdev_layout_derive(&in, out, msg, 200);
}

static void test_formats(void)
{
	static const struct { uint32_t bpp, vis, ro, rl, go, gl, bo, bl; pl_format f; int inv, pal; } ok[] = {
		{ 16, FB_VISUAL_TRUECOLOR, 11, 5, 5, 6, 0, 5, PL_FMT_RGB565, 0, 0 },
		{ 16, FB_VISUAL_TRUECOLOR, 0, 5, 5, 6, 11, 5, PL_FMT_BGR565, 0, 0 },
		{ 24, FB_VISUAL_TRUECOLOR, 16, 8, 8, 8, 0, 8, PL_FMT_BGR888, 0, 0 },
		{ 24, FB_VISUAL_TRUECOLOR, 0, 8, 8, 8, 16, 8, PL_FMT_RGB888, 0, 0 },
		{ 32, FB_VISUAL_TRUECOLOR, 16, 8, 8, 8, 0, 8, PL_FMT_XRGB8888, 0, 0 },
		{ 32, FB_VISUAL_TRUECOLOR, 0, 8, 8, 8, 16, 8, PL_FMT_XBGR8888, 0, 0 },
		{ 8, FB_VISUAL_PSEUDOCOLOR, 0, 8, 0, 8, 0, 8, PL_FMT_RGB332, 0, 1 },
		{ 8, FB_VISUAL_TRUECOLOR, 5, 3, 2, 3, 0, 2, PL_FMT_RGB332, 0, 0 },
		{ 1, FB_VISUAL_MONO10, 0, 1, 0, 1, 0, 1, PL_FMT_MONO1, 0, 0 },
		{ 1, FB_VISUAL_MONO01, 0, 1, 0, 1, 0, 1, PL_FMT_MONO1, 1, 0 },
	};
	pl_fbdev_layout lo;
	char msg[200];
	unsigned i;
	for (i = 0; i < sizeof ok / sizeof ok[0]; i++) {
		int err = derive(ok[i].bpp, ok[i].vis, ok[i].ro, ok[i].rl, ok[i].go, ok[i].gl, ok[i].bo, ok[i].bl, &lo, msg);
		CHECK_MSG(err == 0, "case %u: %s", i, msg);
		CHECK_EQ(lo.format, ok[i].f);
		CHECK_EQ(lo.invert, ok[i].inv);
		CHECK_EQ(lo.palette, ok[i].pal);
	}
	/* Depth alone does not decide: ARGB1555, RGB444 and 10-bit are refused, and the
	** message says what the driver offered. */
	CHECK_EQ(derive(16, FB_VISUAL_TRUECOLOR, 10, 5, 5, 5, 0, 5, &lo, msg), PL_ERR_UNSUPPORTED);
	CHECK(strstr(msg, "red 10/5 green 5/5 blue 0/5") != NULL);
	CHECK_EQ(derive(32, FB_VISUAL_TRUECOLOR, 20, 10, 10, 10, 0, 10, &lo, msg), PL_ERR_UNSUPPORTED);
	CHECK_EQ(derive(12, FB_VISUAL_TRUECOLOR, 8, 4, 4, 4, 0, 4, &lo, msg), PL_ERR_UNSUPPORTED);
	CHECK_EQ(derive(8, FB_VISUAL_STATIC_PSEUDOCOLOR, 0, 8, 0, 8, 0, 8, &lo, msg), PL_ERR_UNSUPPORTED);
	CHECK_EQ(derive(16, FB_VISUAL_DIRECTCOLOR, 11, 5, 5, 6, 0, 5, &lo, msg), PL_ERR_UNSUPPORTED);
	{
		pl_fbdev_layout_in in;
		memset(&in, 0, sizeof in);
		in.type = FB_TYPE_PLANES;
		in.bpp = 4;
		CHECK_EQ(pl_fbdev_layout_derive(&in, &lo, msg, sizeof msg), PL_ERR_UNSUPPORTED);
		CHECK(strstr(msg, "planar") != NULL);
		in.type = FB_TYPE_PACKED_PIXELS;
		in.nonstd = 1;
		CHECK_EQ(pl_fbdev_layout_derive(&in, &lo, msg, sizeof msg), PL_ERR_UNSUPPORTED);
	}
}

static void test_palette(void)
{
	/* The palette shows each RGB332 code as the core's unpacking reads it. */
	unsigned i;
	for (i = 0; i < 256; i++) {
		uint8_t px = (uint8_t)i, rgb[3];
		pl_pixel_unpack_line(PL_FMT_RGB332, 1, &px, rgb);
		CHECK_EQ(pl_fbdev_rgb332_entry(i, 0), rgb[0] * 257u);
		CHECK_EQ(pl_fbdev_rgb332_entry(i, 1), rgb[1] * 257u);
		CHECK_EQ(pl_fbdev_rgb332_entry(i, 2), rgb[2] * 257u);
	}
}

static void test_rotation(void)
{
	/* Every rotation is a bijection of the panel; 90 then 270 is the identity. */
	int rots[4] = { 0, 90, 180, 270 }, r;
	for (r = 0; r < 4; r++) {
		static unsigned char seen[6][10];
		uint32_t x, y, px, py, w = rots[r] % 180 ? 6 : 10, h = rots[r] % 180 ? 10 : 6, bad = 0;
		memset(seen, 0, sizeof seen);
		for (y = 0; y < h; y++)
			for (x = 0; x < w; x++) {
				pl_fbdev_rotate_xy(rots[r], 10, 6, x, y, &px, &py);
				if (px >= 10 || py >= 6 || seen[py][px]++)
					bad++;
			}
		CHECK_EQ(bad, 0);
	}
	{
		uint32_t px, py;
		pl_fbdev_rotate_xy(90, 10, 6, 0, 0, &px, &py);     /* top left goes to the top right */
		CHECK(px == 9 && py == 0);
		pl_fbdev_rotate_xy(270, 10, 6, 0, 0, &px, &py);    /* ... or the bottom left */
		CHECK(px == 0 && py == 5);
	}
}

static void test_open_errors(void)
{
	pl_fbdev fb;
	pl_fbdev_config c;
	pl_fbdev_config_default(&c);
	c.device = "/nonexistent/fb7";
	CHECK_EQ(pl_fbdev_open(&fb, &c), PL_ERR_NODEV);
	CHECK(strstr(fb.msg, "/nonexistent/fb7") != NULL);
	c.device = "/dev/null";      /* not a frame buffer */
	CHECK(pl_fbdev_open(&fb, &c) != 0);
	CHECK(fb.msg[0] != '\0');
	c.rotate = 45;
	CHECK_EQ(pl_fbdev_open(&fb, &c), PL_ERR_ARG);
	memset(&fb, 0, sizeof fb);
	CHECK_EQ(pl_fbdev_close(&fb), 0);   /* a zeroed struct closes */
	CHECK_EQ(pl_fbdev_close(&fb), 0);
}

int main(void)
{
	RUN(test_formats);
	RUN(test_palette);
	RUN(test_rotation);
	RUN(test_open_errors);
	return pl_test_report();
}
