/* Tests of pixel formats, dithering, packing/unpacking (pixel.h) and of the
** emission orders (port.h). References are hand-computed bytes or double-precision
** formulas; the level decoder below reads the packed bits directly, so it does
** not depend on pl_pixel_unpack_line(). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "patchline.h"
#include "pltest.h"

#define NFMT ((int)PL_FMT_COUNT)
#define MAXW 64

static const pl_dither all_dithers[4] = {
	PL_DITHER_DEFAULT, PL_DITHER_NONE, PL_DITHER_ORDERED, PL_DITHER_DIFFUSE
};

static uint32_t rng_state = 12345u;
static uint32_t rnd(void)
{
	rng_state = rng_state * 1664525u + 1013904223u;
	return rng_state >> 8;
}

static pl_c15 q15(double v)
{
	return (pl_c15)lround(v * 32768.0);
}

static void set_px(pl_c15 *rgb, int x, double r, double g, double b)
{
	rgb[3 * x] = q15(r);
	rgb[3 * x + 1] = q15(g);
	rgb[3 * x + 2] = q15(b);
}

/* The channel levels of pixel x read straight from the packed bits; returns the
** number of channels (1 for the gray formats, 3 for RGB; 0 for others). */
static int levels(pl_format f, const uint8_t *p, int x, unsigned lv[3], unsigned mx[3])
{
	unsigned v;
	switch (f) {
	case PL_FMT_MONO1: lv[0] = (p[x / 8] >> (7 - x % 8)) & 1u; mx[0] = 1; return 1;
	case PL_FMT_GRAY4: lv[0] = x % 2 ? p[x / 2] & 15u : (unsigned)p[x / 2] >> 4; mx[0] = 15; return 1;
	case PL_FMT_GRAY8: lv[0] = p[x]; mx[0] = 255; return 1;
	case PL_FMT_RGB332:
		lv[0] = (unsigned)p[x] >> 5; lv[1] = ((unsigned)p[x] >> 2) & 7u; lv[2] = p[x] & 3u;
		mx[0] = 7; mx[1] = 7; mx[2] = 3; return 3;
	case PL_FMT_RGB565: case PL_FMT_BGR565: case PL_FMT_RGB565BE:
		v = f == PL_FMT_RGB565BE ? (unsigned)p[2 * x] << 8 | p[2 * x + 1]
		                         : (unsigned)p[2 * x + 1] << 8 | p[2 * x];
		lv[0] = f == PL_FMT_BGR565 ? v & 31u : v >> 11; lv[1] = (v >> 5) & 63u;
		lv[2] = f == PL_FMT_BGR565 ? v >> 11 : v & 31u;
		mx[0] = 31; mx[1] = 63; mx[2] = 31; return 3;
	default: return 0;
	}
}

static int is_low(pl_format f) { return f <= PL_FMT_RGB565BE; }

/* ---- names, sizes, resolve ---------------------------------------------- */

static void test_names(void)
{
	static const char *const names[] = { "mono1", "gray4", "gray8", "rgb332", "rgb565",
		"bgr565", "rgb565be", "rgb888", "bgr888", "xrgb8888", "xbgr8888", "yuyv", "uyvy" };
	static const unsigned bpp[] = { 1, 4, 8, 8, 16, 16, 16, 24, 24, 32, 32, 16, 16 };
	pl_format f;
	int i;

	for (i = 0; i < NFMT; i++) {
		CHECK(pl_format_name((pl_format)i) && strcmp(pl_format_name((pl_format)i), names[i]) == 0);
		f = PL_FMT_COUNT;
		CHECK_EQ(pl_format_parse(names[i], &f), 0);
		CHECK_EQ((int)f, i);
		CHECK_EQ(pl_format_bpp((pl_format)i), bpp[i]);
	}
	f = PL_FMT_RGB888;
	CHECK_EQ(pl_format_parse("RGB565", &f), PL_ERR_ARG);
	CHECK_EQ(pl_format_parse("rgb56", &f), PL_ERR_ARG);
	CHECK_EQ(pl_format_parse("rgb5650", &f), PL_ERR_ARG);
	CHECK_EQ(pl_format_parse("", &f), PL_ERR_ARG);
	CHECK_EQ(pl_format_parse(NULL, &f), PL_ERR_ARG);
	CHECK_EQ(f, PL_FMT_RGB888);
	CHECK(pl_format_name(PL_FMT_COUNT) == NULL);
	CHECK(pl_format_name((pl_format)-1) == NULL);
	CHECK_EQ(pl_format_bpp(PL_FMT_COUNT), 0);
}

static void test_line_bytes(void)
{
	static const int32_t ws[] = { 1, 2, 3, 7, 8, 9, 15, 16, 17, 320, 321 };
	unsigned i;

	for (i = 0; i < sizeof ws / sizeof ws[0]; i++) {
		size_t w = (size_t)ws[i];
		CHECK_EQ(pl_format_line_bytes(PL_FMT_MONO1, ws[i]), (w + 7) / 8);
		CHECK_EQ(pl_format_line_bytes(PL_FMT_GRAY4, ws[i]), (w + 1) / 2);
		CHECK_EQ(pl_format_line_bytes(PL_FMT_GRAY8, ws[i]), w);
		CHECK_EQ(pl_format_line_bytes(PL_FMT_RGB332, ws[i]), w);
		CHECK_EQ(pl_format_line_bytes(PL_FMT_RGB565, ws[i]), 2 * w);
		CHECK_EQ(pl_format_line_bytes(PL_FMT_BGR565, ws[i]), 2 * w);
		CHECK_EQ(pl_format_line_bytes(PL_FMT_RGB565BE, ws[i]), 2 * w);
		CHECK_EQ(pl_format_line_bytes(PL_FMT_RGB888, ws[i]), 3 * w);
		CHECK_EQ(pl_format_line_bytes(PL_FMT_BGR888, ws[i]), 3 * w);
		CHECK_EQ(pl_format_line_bytes(PL_FMT_XRGB8888, ws[i]), 4 * w);
		CHECK_EQ(pl_format_line_bytes(PL_FMT_XBGR8888, ws[i]), 4 * w);
		CHECK_EQ(pl_format_line_bytes(PL_FMT_YUYV, ws[i]), 2 * (w + (w & 1)));
		CHECK_EQ(pl_format_line_bytes(PL_FMT_UYVY, ws[i]), 2 * (w + (w & 1)));
	}
	CHECK_EQ(pl_format_line_bytes(PL_FMT_RGB565, 0), 0);
	CHECK_EQ(pl_format_line_bytes(PL_FMT_RGB565, -5), 0);
	CHECK_EQ(pl_format_line_bytes(PL_FMT_COUNT, 10), 0);
}

static void test_resolve(void)
{
	int i, k;

	for (i = 0; i < NFMT; i++) {
		pl_format f = (pl_format)i;
		int dith = is_low(f);
		CHECK_EQ(pl_dither_resolve(f, PL_DITHER_DEFAULT), dith ? PL_DITHER_ORDERED : PL_DITHER_NONE);
		CHECK_EQ(pl_dither_resolve(f, PL_DITHER_NONE), PL_DITHER_NONE);
		CHECK_EQ(pl_dither_resolve(f, PL_DITHER_ORDERED), dith ? PL_DITHER_ORDERED : PL_DITHER_NONE);
		CHECK_EQ(pl_dither_resolve(f, PL_DITHER_DIFFUSE), dith ? PL_DITHER_DIFFUSE : PL_DITHER_NONE);
		CHECK_EQ(pl_dither_resolve(f, (pl_dither)17), PL_DITHER_NONE);
		for (k = 0; k < 4; k++) {  /* resolving twice changes nothing */
			pl_dither d = pl_dither_resolve(f, all_dithers[k]);
			CHECK_EQ(pl_dither_resolve(f, d), d);
		}
	}
	CHECK_EQ(pl_dither_resolve(PL_FMT_COUNT, PL_DITHER_DEFAULT), PL_DITHER_NONE);
}

/* ---- byte layouts --------------------------------------------------------- */

/* Red, green, blue, white, black, 50% grey. */
static void six_colours(pl_c15 *rgb)
{
	set_px(rgb, 0, 1, 0, 0);
	set_px(rgb, 1, 0, 1, 0);
	set_px(rgb, 2, 0, 0, 1);
	set_px(rgb, 3, 1, 1, 1);
	set_px(rgb, 4, 0, 0, 0);
	set_px(rgb, 5, 0.5, 0.5, 0.5);
}

static void check_bytes(pl_format f, pl_dither d, const pl_c15 *rgb, int w,
                        const uint8_t *want, size_t n)
{
	uint8_t out[MAXW * 4 + 8];
	int16_t err[PL_DIFFUSE_ERR_LEN(MAXW)];
	size_t i;

	memset(err, 0, sizeof err);
	memset(out, 0xAA, sizeof out);
	CHECK_EQ(pl_format_line_bytes(f, w), n);
	pl_pixel_pack_line(f, d, 0, w, rgb, err, out);
	for (i = 0; i < n; i++)
		CHECK_MSG(out[i] == want[i], "%s dither %d byte %u: %02x, want %02x",
		          pl_format_name(f), (int)d, (unsigned)i, out[i], want[i]);
}

static void test_layout(void)
{
	static const uint8_t mono1[] = { 0x54 };  /* luma 0.299 0.587 0.114 1 0 0.5 -> 0 1 0 1 0 1 */
	static const uint8_t gray4[] = { 0x49, 0x2F, 0x08 };  /* 4.485 8.805 1.71 15 0 7.5 */
	static const uint8_t gray8[] = { 76, 150, 29, 255, 0, 128 };
	static const uint8_t rgb332[] = { 0xE0, 0x1C, 0x03, 0xFF, 0x00, 0x92 };
	static const uint8_t rgb565[] = { 0x00, 0xF8, 0xE0, 0x07, 0x1F, 0x00, 0xFF, 0xFF, 0, 0, 0x10, 0x84 };
	static const uint8_t bgr565[] = { 0x1F, 0x00, 0xE0, 0x07, 0x00, 0xF8, 0xFF, 0xFF, 0, 0, 0x10, 0x84 };
	static const uint8_t rgb565be[] = { 0xF8, 0x00, 0x07, 0xE0, 0x00, 0x1F, 0xFF, 0xFF, 0, 0, 0x84, 0x10 };
	static const uint8_t rgb888[] = { 255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255, 0, 0, 0, 128, 128, 128 };
	static const uint8_t bgr888[] = { 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 0, 0, 0, 128, 128, 128 };
	static const uint8_t xrgb[] = { 0, 0, 255, 255, 0, 255, 0, 255, 255, 0, 0, 255, 255, 255, 255, 255,
	                                0, 0, 0, 255, 128, 128, 128, 255 };
	static const uint8_t xbgr[] = { 255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255,
	                                0, 0, 0, 255, 128, 128, 128, 255 };
	static const struct { pl_format f; const uint8_t *b; size_t n; } t[] = {
		{ PL_FMT_MONO1, mono1, sizeof mono1 }, { PL_FMT_GRAY4, gray4, sizeof gray4 },
		{ PL_FMT_GRAY8, gray8, sizeof gray8 }, { PL_FMT_RGB332, rgb332, sizeof rgb332 },
		{ PL_FMT_RGB565, rgb565, sizeof rgb565 }, { PL_FMT_BGR565, bgr565, sizeof bgr565 },
		{ PL_FMT_RGB565BE, rgb565be, sizeof rgb565be }, { PL_FMT_RGB888, rgb888, sizeof rgb888 },
		{ PL_FMT_BGR888, bgr888, sizeof bgr888 }, { PL_FMT_XRGB8888, xrgb, sizeof xrgb },
		{ PL_FMT_XBGR8888, xbgr, sizeof xbgr },
	};
	pl_c15 rgb[6 * 3];
	unsigned i;
	int k;

	six_colours(rgb);
	for (i = 0; i < sizeof t / sizeof t[0]; i++) {
		check_bytes(t[i].f, PL_DITHER_NONE, rgb, 6, t[i].b, t[i].n);
		/* 24/32 bpp are never dithered */
		if (!is_low(t[i].f))
			for (k = 0; k < 4; k++)
				check_bytes(t[i].f, all_dithers[k], rgb, 6, t[i].b, t[i].n);
		/* Exact levels (0 and 1.0 per channel) are not moved by any dither. */
		if (t[i].f >= PL_FMT_RGB332 && is_low(t[i].f))
			for (k = 0; k < 4; k++)
				check_bytes(t[i].f, all_dithers[k], rgb, 5, t[i].b, t[i].n * 5 / 6);
	}
}

/* Values above PL_C_ONE count as 1.0 in every format and dither. */
static void test_saturate(void)
{
	pl_c15 a[MAXW * 3], b[MAXW * 3];
	uint8_t oa[MAXW * 4], ob[MAXW * 4];
	int16_t ea[PL_DIFFUSE_ERR_LEN(MAXW)], eb[PL_DIFFUSE_ERR_LEN(MAXW)];
	int i, k, x, y;

	for (i = 0; i < NFMT; i++)
		for (k = 0; k < 4; k++) {
			memset(ea, 0, sizeof ea);
			memset(eb, 0, sizeof eb);
			for (y = 0; y < 4; y++) {
				size_t n = pl_format_line_bytes((pl_format)i, MAXW);
				for (x = 0; x < MAXW * 3; x++) {
					a[x] = (pl_c15)(rnd() % 32769u);
					b[x] = a[x];
					if (x % 5 == 0) { a[x] = 32768; b[x] = (pl_c15)(32768 + rnd() % 32768u); }
				}
				b[0] = 65535; a[0] = 32768;
				pl_pixel_pack_line((pl_format)i, all_dithers[k], y, MAXW, a, ea, oa);
				pl_pixel_pack_line((pl_format)i, all_dithers[k], y, MAXW, b, eb, ob);
				CHECK_MSG(memcmp(oa, ob, n) == 0, "%s dither %d", pl_format_name((pl_format)i), k);
				CHECK(memcmp(ea, eb, sizeof ea) == 0);
			}
		}
}

/* pack writes exactly line_bytes: every byte in that range is determined by the
** input (two different prefills give the same bytes), nothing after it moves. */
static void test_extent(void)
{
	pl_c15 rgb[MAXW * 3];
	uint8_t o1[MAXW * 4 + 16], o2[MAXW * 4 + 16];
	int16_t e1[PL_DIFFUSE_ERR_LEN(MAXW) + 4], e2[PL_DIFFUSE_ERR_LEN(MAXW) + 4];
	int i, k, w, x;
	size_t j;

	for (x = 0; x < MAXW * 3; x++)
		rgb[x] = (pl_c15)(rnd() % 32769u);
	for (i = 0; i < NFMT; i++)
		for (k = 0; k < 4; k++)
			for (w = 0; w <= 19; w++) {
				size_t n = pl_format_line_bytes((pl_format)i, w);
				size_t ne = PL_DIFFUSE_ERR_LEN(w);
				memset(o1, 0xAA, sizeof o1);
				memset(o2, 0x55, sizeof o2);
				memset(e1, 0, sizeof e1);
				memset(e2, 0, sizeof e2);
				e1[ne] = e2[ne] = 0x1234;
				pl_pixel_pack_line((pl_format)i, all_dithers[k], 3, w, rgb, e1, o1);
				pl_pixel_pack_line((pl_format)i, all_dithers[k], 3, w, rgb, e2, o2);
				CHECK_MSG(memcmp(o1, o2, n) == 0, "%s w=%d", pl_format_name((pl_format)i), w);
				for (j = n; j < sizeof o1; j++)
					if (o1[j] != 0xAA || o2[j] != 0x55)
						break;
				CHECK_MSG(j == sizeof o1, "%s dither %d w=%d wrote byte %u of %u",
				          pl_format_name((pl_format)i), k, w, (unsigned)j, (unsigned)n);
				CHECK(e1[ne] == 0x1234 && e2[ne] == 0x1234);
			}
	/* ORDERED without err, DIFFUSE without err (falls back to ORDERED). */
	pl_pixel_pack_line(PL_FMT_RGB565, PL_DITHER_ORDERED, 5, 17, rgb, NULL, o1);
	pl_pixel_pack_line(PL_FMT_RGB565, PL_DITHER_DIFFUSE, 5, 17, rgb, NULL, o2);
	CHECK(memcmp(o1, o2, 34) == 0);
	/* DEFAULT is resolved by pack as by pl_dither_resolve(). */
	pl_pixel_pack_line(PL_FMT_GRAY4, PL_DITHER_DEFAULT, 5, 17, rgb, NULL, o2);
	pl_pixel_pack_line(PL_FMT_GRAY4, PL_DITHER_ORDERED, 5, 17, rgb, NULL, o1);
	CHECK(memcmp(o1, o2, 9) == 0);
}

/* ---- unpacking and round trips -------------------------------------------- */

static void test_replication(void)
{
	uint8_t in[4], out[6];
	unsigned v;

	for (v = 0; v < 32; v++) {  /* 5-bit R and B, rgb565 */
		unsigned w = v << 11 | v;
		in[0] = (uint8_t)w; in[1] = (uint8_t)(w >> 8);
		pl_pixel_unpack_line(PL_FMT_RGB565, 1, in, out);
		CHECK_EQ(out[0], (v << 3) | (v >> 2));
		CHECK_EQ(out[0], v * 8 + v / 4);
		CHECK_EQ(out[1], 0);
		CHECK_EQ(out[2], (v << 3) | (v >> 2));
	}
	for (v = 0; v < 64; v++) {  /* 6-bit G */
		unsigned w = v << 5;
		in[0] = (uint8_t)(w >> 8); in[1] = (uint8_t)w;
		pl_pixel_unpack_line(PL_FMT_RGB565BE, 1, in, out);
		CHECK_EQ(out[1], (v << 2) | (v >> 4));
		CHECK_EQ(out[0] | out[2], 0);
	}
	{	/* 3-bit, 2-bit: rgb332 */
		static const uint8_t r3[8] = { 0, 36, 73, 109, 146, 182, 219, 255 };
		static const uint8_t b2[4] = { 0, 85, 170, 255 };
		for (v = 0; v < 8; v++) {
			in[0] = (uint8_t)(v << 5 | v << 2 | (v & 3));
			pl_pixel_unpack_line(PL_FMT_RGB332, 1, in, out);
			CHECK_EQ(out[0], r3[v]);
			CHECK_EQ(out[1], r3[v]);
			CHECK_EQ(out[2], b2[v & 3]);
		}
	}
	/* 5-bit 16 -> 132, 6-bit 32 -> 130, bgr565 puts R low */
	in[0] = 0x10; in[1] = 0x84;  /* 0x8410 */
	pl_pixel_unpack_line(PL_FMT_RGB565, 1, in, out);
	CHECK(out[0] == 132 && out[1] == 130 && out[2] == 132);
	in[0] = 0x1F; in[1] = 0x00;
	pl_pixel_unpack_line(PL_FMT_BGR565, 1, in, out);
	CHECK(out[0] == 255 && out[1] == 0 && out[2] == 0);
	/* gray4: v * 17, high nibble first */
	in[0] = 0x8F; in[1] = 0x30;
	{
		uint8_t o[9];
		pl_pixel_unpack_line(PL_FMT_GRAY4, 3, in, o);
		CHECK(o[0] == 136 && o[1] == 136 && o[2] == 136);
		CHECK(o[3] == 255 && o[6] == 51 && o[7] == 51 && o[8] == 51);
	}
	/* mono1: MSB left, 1 = white */
	{
		uint8_t o[10 * 3];
		int x;
		in[0] = 0xA5; in[1] = 0x80;
		pl_pixel_unpack_line(PL_FMT_MONO1, 10, in, o);
		for (x = 0; x < 10; x++) {
			int bit = x < 8 ? (0xA5 >> (7 - x)) & 1 : x == 8;
			CHECK(o[3 * x] == (bit ? 255 : 0) && o[3 * x + 1] == o[3 * x] && o[3 * x + 2] == o[3 * x]);
		}
	}
}

/* Q15 of an 8-bit value: the nearest Q15 to b / 255. */
static pl_c15 from8(unsigned b)
{
	return (pl_c15)((b * 32768u + 127u) / 255u);
}

/* 8-bit formats: bytes -> Q15 -> pack -> unpack gives the bytes back exactly. */
static void test_roundtrip8(void)
{
	static const pl_format fs[] = { PL_FMT_RGB888, PL_FMT_BGR888, PL_FMT_XRGB8888, PL_FMT_XBGR8888,
	                                PL_FMT_GRAY8 };
	pl_c15 rgb[256 * 3];
	uint8_t want[256 * 3], packed[256 * 4], back[256 * 3];
	unsigned i, x, pass;

	for (i = 0; i < sizeof fs / sizeof fs[0]; i++)
		for (pass = 0; pass < 4; pass++) {
			for (x = 0; x < 256 * 3; x++) {
				unsigned b = pass == 0 ? x / 3 : rnd() & 255u;
				if (fs[i] == PL_FMT_GRAY8 && x % 3)
					b = want[x - x % 3];
				want[x] = (uint8_t)b;
				rgb[x] = from8(b);
			}
			pl_pixel_pack_line(fs[i], PL_DITHER_NONE, 0, 256, rgb, NULL, packed);
			pl_pixel_unpack_line(fs[i], 256, packed, back);
			CHECK_MSG(memcmp(back, want, sizeof want) == 0, "%s", pl_format_name(fs[i]));
		}
	/* every 8-bit value once, all formats of 8 bits a channel */
	for (x = 0; x < 256; x++) {
		pl_c15 c[3] = { from8(x), from8(255 - x), from8((x * 7) & 255) };
		uint8_t p[4], o[3];
		pl_pixel_pack_line(PL_FMT_RGB888, PL_DITHER_NONE, 0, 1, c, NULL, p);
		pl_pixel_unpack_line(PL_FMT_RGB888, 1, p, o);
		CHECK(o[0] == x && o[1] == 255 - x && o[2] == ((x * 7) & 255));
	}
}

/* Low-bit formats: packed -> unpack (bit replication) -> Q15 -> pack (NONE)
** gives the packed bytes back: replication lands within half a step. */
static void test_roundtrip_low(void)
{
	pl_c15 rgb[MAXW * 3];
	uint8_t packed[MAXW * 2], back[MAXW * 2], u8[MAXW * 3];
	int i, n, x, pass;

	for (i = 0; i <= PL_FMT_RGB565BE; i++) {
		pl_format f = (pl_format)i;
		for (pass = 0; pass < 64; pass++) {
			int w = pass % 2 ? MAXW : MAXW - 3;  /* partial last byte too */
			size_t nb = pl_format_line_bytes(f, w);
			for (n = 0; n < (int)nb; n++)
				packed[n] = (uint8_t)rnd();
			if (f == PL_FMT_MONO1 && w % 8)
				packed[nb - 1] &= (uint8_t)(0xFF << (8 - w % 8));
			if (f == PL_FMT_GRAY4 && w % 2)
				packed[nb - 1] &= 0xF0;
			pl_pixel_unpack_line(f, w, packed, u8);
			for (x = 0; x < 3 * w; x++)
				rgb[x] = from8(u8[x]);
			pl_pixel_pack_line(f, PL_DITHER_NONE, pass, w, rgb, NULL, back);
			CHECK_MSG(memcmp(back, packed, nb) == 0, "%s", pl_format_name(f));
		}
	}
	/* all 65536 rgb565 words */
	for (x = 0; x < 65536; x++) {
		uint8_t p[2] = { (uint8_t)x, (uint8_t)(x >> 8) }, o[3], q[2];
		pl_c15 c[3];
		pl_pixel_unpack_line(PL_FMT_RGB565, 1, p, o);
		c[0] = from8(o[0]); c[1] = from8(o[1]); c[2] = from8(o[2]);
		pl_pixel_pack_line(PL_FMT_RGB565, PL_DITHER_NONE, 0, 1, c, NULL, q);
		if (q[0] != p[0] || q[1] != p[1]) { CHECK_EQ(q[0] | q[1] << 8, x); break; }
	}
	CHECK(x == 65536);
}

/* Rounding to nearest: the level of every Q15 value is round(v * M / 32768). */
static void test_none_rounding(void)
{
	uint32_t v;
	int bad = 0;

	for (v = 0; v <= 32768; v++) {
		pl_c15 c[3] = { (pl_c15)v, (pl_c15)v, (pl_c15)v };
		uint8_t p[4];
		unsigned lv[3], mx[3];
		pl_pixel_pack_line(PL_FMT_RGB565, PL_DITHER_NONE, 0, 1, c, NULL, p);
		levels(PL_FMT_RGB565, p, 0, lv, mx);
		bad += lv[0] != (unsigned)floor(v * 31.0 / 32768 + 0.5);
		bad += lv[1] != (unsigned)floor(v * 63.0 / 32768 + 0.5);
		pl_pixel_pack_line(PL_FMT_GRAY4, PL_DITHER_NONE, 0, 1, c, NULL, p);
		levels(PL_FMT_GRAY4, p, 0, lv, mx);
		bad += lv[0] != (unsigned)floor(v * 15.0 / 32768 + 0.5);
		pl_pixel_pack_line(PL_FMT_RGB888, PL_DITHER_NONE, 0, 1, c, NULL, p);
		bad += p[0] != (unsigned)floor(v * 255.0 / 32768 + 0.5);
	}
	CHECK_EQ(bad, 0);
}

/* ---- ordered dither -------------------------------------------------------- */

static void test_ordered_average(void)
{
	static const pl_format fs[] = { PL_FMT_MONO1, PL_FMT_GRAY4, PL_FMT_GRAY8, PL_FMT_RGB332,
	                                PL_FMT_RGB565, PL_FMT_BGR565, PL_FMT_RGB565BE };
	pl_c15 rgb[16 * 3];
	uint8_t out[16 * 2];
	unsigned i, v, worst_bad = 0;
	double worst = 0;

	for (i = 0; i < sizeof fs / sizeof fs[0]; i++)
		for (v = 0; v <= 32768; v += (v < 1024 ? 37 : 331)) {
			unsigned c, x0 = v % 8, y0 = v % 13;  /* any 8x8 window of absolute (x, y) */
			double sum[3] = { 0, 0, 0 };
			unsigned mx[3] = { 0, 0, 0 }, lv[3];
			int nch = 0, y, x;
			for (x = 0; x < 16 * 3; x++)
				rgb[x] = (pl_c15)v;
			for (y = 0; y < 8; y++) {
				pl_pixel_pack_line(fs[i], PL_DITHER_ORDERED, (int32_t)(y0 + (unsigned)y), 16, rgb, NULL, out);
				for (x = 0; x < 8; x++) {
					nch = levels(fs[i], out, (int)x0 + x, lv, mx);
					for (c = 0; c < (unsigned)nch; c++)
						sum[c] += lv[c];
				}
			}
			for (c = 0; c < (unsigned)nch; c++) {
				double want = v * (double)mx[c] / 32768, d = fabs(sum[c] / 64 - want);
				if (d > worst) worst = d;
				if (d > 1.0 / 64 + 1e-12) worst_bad++;
			}
		}
	CHECK_MSG(worst_bad == 0, "worst |mean - v*M/32768| = %g", worst);
	CHECK(worst > 0);  /* it is a dither: the mean is not just the rounded level */
}

/* The bytes of a row depend only on (x, y): every emission order gives the same
** image, and y counts modulo 8 (negative rows too). */
static void test_ordered_position(void)
{
	enum { W = 21, H = 13 };
	static pl_c15 img[H][W * 3];
	static uint8_t ref[H][W * 2], out[W * 2];
	static const pl_order orders[] = { PL_ORDER_INTERLACED, PL_ORDER_INTERLACED_BOTTOM };
	static const pl_format fs[] = { PL_FMT_MONO1, PL_FMT_GRAY4, PL_FMT_RGB332, PL_FMT_RGB565 };
	unsigned i, o;
	int x, y, k;

	for (y = 0; y < H; y++)
		for (x = 0; x < W * 3; x++)
			img[y][x] = (pl_c15)(rnd() % 32769u);
	for (i = 0; i < sizeof fs / sizeof fs[0]; i++) {
		size_t n = pl_format_line_bytes(fs[i], W);
		for (y = 0; y < H; y++)
			pl_pixel_pack_line(fs[i], PL_DITHER_ORDERED, y, W, img[y], NULL, ref[y]);
		for (o = 0; o < 2; o++)
			for (k = 0; k < H; k++) {
				y = pl_order_row(orders[o], H, k);
				pl_pixel_pack_line(fs[i], PL_DITHER_ORDERED, y, W, img[y], NULL, out);
				CHECK(memcmp(out, ref[y], n) == 0);
			}
		pl_pixel_pack_line(fs[i], PL_DITHER_ORDERED, 8 + 3, W, img[3], NULL, out);
		CHECK(memcmp(out, ref[3], n) == 0);
		pl_pixel_pack_line(fs[i], PL_DITHER_ORDERED, -8 + 3, W, img[3], NULL, out);
		CHECK(memcmp(out, ref[3], n) == 0);
		pl_pixel_pack_line(fs[i], PL_DITHER_ORDERED, INT32_MIN + 3, W, img[3], NULL, out);
		CHECK(memcmp(out, ref[3], n) == 0);
		/* the rows of one block are not all alike (the matrix depends on y) */
		pl_pixel_pack_line(fs[i], PL_DITHER_ORDERED, 4, W, img[3], NULL, out);
		CHECK(memcmp(out, ref[3], n) != 0);
	}
}

/* ---- error diffusion -------------------------------------------------------- */

static void test_diffuse_flat(void)
{
	static const pl_format fs[] = { PL_FMT_MONO1, PL_FMT_GRAY4, PL_FMT_GRAY8, PL_FMT_RGB332,
	                                PL_FMT_RGB565, PL_FMT_BGR565, PL_FMT_RGB565BE };
	enum { W = 64, H = 64 };
	pl_c15 rgb[W * 3];
	uint8_t out[W * 2];
	int16_t err[PL_DIFFUSE_ERR_LEN(W)];
	unsigned i, v, bad = 0, c;
	double worst = 0;
	int x, y;

	for (i = 0; i < sizeof fs / sizeof fs[0]; i++)
		for (v = 0; v <= 32768; v += 997) {
			double sum[3] = { 0, 0, 0 };
			unsigned mx[3] = { 0, 0, 0 }, lv[3];
			int nch = 0;
			for (x = 0; x < W * 3; x++)
				rgb[x] = (pl_c15)v;
			memset(err, 0, sizeof err);
			for (y = 0; y < H; y++) {
				pl_pixel_pack_line(fs[i], PL_DITHER_DIFFUSE, y, W, rgb, err, out);
				for (x = 0; x < W; x++) {
					nch = levels(fs[i], out, x, lv, mx);
					for (c = 0; c < (unsigned)nch; c++)
						sum[c] += lv[c];
				}
			}
			for (c = 0; c < (unsigned)nch; c++) {
				double d = fabs(sum[c] / (W * H) - v * (double)mx[c] / 32768);
				if (d > worst) worst = d;
				if (d > 1.0 / 64) bad++;
			}
		}
	CHECK_MSG(bad == 0, "worst |mean - v*M/32768| = %g levels", worst);
	printf("diffuse flat 64x64: worst |mean - v*M/32768| = %.5f levels\n", worst);
}

/* Random images: the sum of the output tracks the sum of the input, the error
** left over is bounded (error lost off both edges of each line plus what the
** last line leaves in err), and every err entry stays within +-9216. */
static void test_diffuse_bounded(void)
{
	static const pl_format fs[] = { PL_FMT_MONO1, PL_FMT_GRAY4, PL_FMT_RGB332, PL_FMT_RGB565 };
	enum { W = 37, H = 29 };
	pl_c15 rgb[W * 3];
	uint8_t out[W * 2];
	int16_t err[PL_DIFFUSE_ERR_LEN(W)];
	unsigned i, c, big = 0;
	int x, y, j, trial;
	double worst = 0;

	for (i = 0; i < sizeof fs / sizeof fs[0]; i++)
		for (trial = 0; trial < 20; trial++) {
			double din[3] = { 0, 0, 0 }, dout[3] = { 0, 0, 0 };
			unsigned mx[3] = { 0, 0, 0 }, lv[3];
			int nch = 0;
			memset(err, 0, sizeof err);
			for (y = 0; y < H; y++) {
				for (x = 0; x < W; x++) {
					unsigned r = rnd() % 32769u, g = rnd() % 32769u, b = rnd() % 32769u;
					if (trial % 4 == 0) r = g = b = (unsigned)(x * 32768 / (W - 1));
					if (trial % 4 == 1 && (x + y) % 3 == 0) r = g = b = 32768;
					rgb[3 * x] = (pl_c15)r; rgb[3 * x + 1] = (pl_c15)g; rgb[3 * x + 2] = (pl_c15)b;
				}
				pl_pixel_pack_line(fs[i], PL_DITHER_DIFFUSE, y, W, rgb, err, out);
				for (j = 0; j < (int)PL_DIFFUSE_ERR_LEN(W); j++)
					big += err[j] > 9216 || err[j] < -9216;
				for (x = 0; x < W; x++) {
					nch = levels(fs[i], out, x, lv, mx);
					if (nch == 1) {
						double l = (9798.0 * rgb[3 * x] + 19235.0 * rgb[3 * x + 1] + 3735.0 * rgb[3 * x + 2]) / 32768;
						din[0] += l * mx[0] / 32768;
					} else {
						for (c = 0; c < 3; c++)
							din[c] += rgb[3 * x + c] * (double)mx[c] / 32768;
					}
					for (c = 0; c < (unsigned)nch; c++)
						dout[c] += lv[c];
				}
			}
			for (c = 0; c < (unsigned)nch; c++) {
				double d = fabs(dout[c] - din[c]);
				if (d > worst) worst = d;
				/* each line drops at most 1 step off its edges; err keeps < W steps */
				CHECK_MSG(d <= H + W / 2.0 + 1, "%s ch %u: |sum out - sum in| = %g steps",
				          pl_format_name(fs[i]), c, d);
			}
		}
	CHECK_EQ(big, 0);
	printf("diffuse %dx%d random: worst |sum out - sum in| = %.2f steps\n", W, H, worst);
}

/* Diffusion follows the emission order: what err carries goes to the next
** emitted line. With fields (err zeroed at each field start) a flat image still
** averages right, and arbitrary garbage in err is absorbed without harm. */
static void test_diffuse_state(void)
{
	enum { W = 24, H = 24 };
	pl_c15 rgb[W * 3];
	uint8_t out[W * 2], a[W * 2];
	int16_t err[PL_DIFFUSE_ERR_LEN(W)], err2[PL_DIFFUSE_ERR_LEN(W)];
	unsigned lv[3], mx[3];
	double sum = 0;
	int x, k, j;

	for (x = 0; x < W * 3; x++)
		rgb[x] = 12000;
	for (k = 0; k < H; k++) {
		int y = pl_order_row(PL_ORDER_INTERLACED, H, k);
		if (k == 0 || k == pl_order_first_field_rows(PL_ORDER_INTERLACED, H))
			memset(err, 0, sizeof err);
		pl_pixel_pack_line(PL_FMT_RGB565, PL_DITHER_DIFFUSE, y, W, rgb, err, out);
		for (x = 0; x < W; x++) {
			levels(PL_FMT_RGB565, out, x, lv, mx);
			sum += lv[1];
		}
	}
	CHECK_NEAR(sum / (W * H), 12000.0 * 63 / 32768, 1.0 / 32);
	/* The same lines with the same err give the same bytes (no hidden state). */
	memset(err, 0, sizeof err);
	memset(err2, 0, sizeof err2);
	pl_pixel_pack_line(PL_FMT_RGB565, PL_DITHER_DIFFUSE, 0, W, rgb, err, out);
	pl_pixel_pack_line(PL_FMT_RGB565, PL_DITHER_DIFFUSE, 0, W, rgb, err2, a);
	CHECK(memcmp(out, a, sizeof a) == 0 && memcmp(err, err2, sizeof err) == 0);
	/* with err the y argument does not matter */
	pl_pixel_pack_line(PL_FMT_RGB565, PL_DITHER_DIFFUSE, 0, W, rgb, err, out);
	pl_pixel_pack_line(PL_FMT_RGB565, PL_DITHER_DIFFUSE, 5, W, rgb, err2, a);
	CHECK(memcmp(out, a, sizeof a) == 0);
	/* A carried error changes the next line. */
	memset(err, 0, sizeof err);
	memset(err2, 0, sizeof err2);
	pl_pixel_pack_line(PL_FMT_MONO1, PL_DITHER_DIFFUSE, 0, W, rgb, err, out);
	pl_pixel_pack_line(PL_FMT_MONO1, PL_DITHER_DIFFUSE, 1, W, rgb, err, out);
	pl_pixel_pack_line(PL_FMT_MONO1, PL_DITHER_DIFFUSE, 1, W, rgb, err2, a);
	CHECK(memcmp(out, a, 3) != 0);
	/* garbage in err: bounded again after one line, and no UB (sanitizers) */
	for (k = 0; k < 50; k++) {
		int big = 0;
		for (j = 0; j < (int)PL_DIFFUSE_ERR_LEN(W); j++)
			err[j] = (int16_t)(k % 2 ? (j % 2 ? 32767 : -32768) : (int)(rnd() & 0xFFFF) - 32768);
		for (x = 0; x < W * 3; x++)
			rgb[x] = (pl_c15)(k % 3 == 0 ? 0 : k % 3 == 1 ? 32768 : rnd() % 32769u);
		pl_pixel_pack_line(k % 2 ? PL_FMT_RGB565 : PL_FMT_GRAY4, PL_DITHER_DIFFUSE, 0, W, rgb, err, out);
		for (j = 0; j < (int)PL_DIFFUSE_ERR_LEN(W); j += k % 2 ? 1 : 3)  /* gray: channel 0 only */
			big += err[j] > 9216 || err[j] < -9216;
		CHECK_EQ(big, 0);
	}
}

/* Exact levels stay exact: 0 and 1.0 make no error at all, and a channel within
** a fraction of a Q15 unit of a level keeps that level over a small block. */
static void test_diffuse_exact(void)
{
	enum { W = 16 };
	pl_c15 rgb[W * 3];
	uint8_t out[W * 2];
	int16_t err[PL_DIFFUSE_ERR_LEN(W)];
	int x, y, j;

	for (x = 0; x < W; x++) {
		rgb[3 * x] = 0;
		rgb[3 * x + 1] = (pl_c15)((21 * 32768 + 31) / 63);  /* level 21 of 63, rounded */
		rgb[3 * x + 2] = 32768;
	}
	memset(err, 0, sizeof err);
	for (y = 0; y < 4; y++) {
		pl_pixel_pack_line(PL_FMT_RGB565, PL_DITHER_DIFFUSE, y, W, rgb, err, out);
		for (x = 0; x < W; x++) {
			unsigned lv[3], mx[3];
			levels(PL_FMT_RGB565, out, x, lv, mx);
			CHECK(lv[0] == 0 && lv[1] == 21 && lv[2] == 31);
		}
	}
	for (j = 0; j < (int)PL_DIFFUSE_ERR_LEN(W); j += 3)
		CHECK(err[j] == 0 && err[j + 2] == 0);
}

/* ---- YUV -------------------------------------------------------------------- */

static double ref_y(double r, double g, double b) { return 16 + 219 * (0.299 * r + 0.587 * g + 0.114 * b); }
static double ref_u(double r, double g, double b) { return 128 + 224 * (-0.168736 * r - 0.331264 * g + 0.5 * b); }
static double ref_v(double r, double g, double b) { return 128 + 224 * (0.5 * r - 0.418688 * g - 0.081312 * b); }

static void test_yuv_known(void)
{
	/* pairs of one colour: R, G, B, W, K, 50% grey -> Y, Cb, Cr (hand-computed) */
	static const int want[6][3] = {
		{ 81, 90, 240 }, { 145, 54, 34 }, { 41, 240, 110 }, { 235, 128, 128 }, { 16, 128, 128 },
		{ 126, 128, 128 }
	};
	pl_c15 six[6 * 3], rgb[12 * 3];
	uint8_t out[12 * 2], rgb8[12 * 3];
	int i, x, k;

	six_colours(six);
	for (x = 0; x < 12; x++)
		for (k = 0; k < 3; k++)
			rgb[3 * x + k] = six[3 * (x / 2) + k];
	pl_pixel_pack_line(PL_FMT_YUYV, PL_DITHER_NONE, 0, 12, rgb, NULL, out);
	for (i = 0; i < 6; i++) {
		CHECK_NEAR(out[4 * i + 0], want[i][0], 1);
		CHECK_NEAR(out[4 * i + 1], want[i][1], 1);
		CHECK_NEAR(out[4 * i + 2], want[i][0], 1);
		CHECK_NEAR(out[4 * i + 3], want[i][2], 1);
	}
	CHECK(out[12] == 235 && out[13] == 128 && out[15] == 128);  /* white exact */
	CHECK(out[16] == 16 && out[17] == 128 && out[19] == 128);   /* black exact */
	CHECK(out[0] == 81 && out[1] == 90 && out[3] == 240);       /* red */
	pl_pixel_pack_line(PL_FMT_UYVY, PL_DITHER_NONE, 0, 12, rgb, NULL, out + 0);
	for (i = 0; i < 6; i++) {
		CHECK_NEAR(out[4 * i + 1], want[i][0], 1);
		CHECK_NEAR(out[4 * i + 0], want[i][1], 1);
		CHECK_NEAR(out[4 * i + 3], want[i][0], 1);
		CHECK_NEAR(out[4 * i + 2], want[i][2], 1);
	}
	/* chroma from the pair's mean: red + blue */
	set_px(rgb, 0, 1, 0, 0);
	set_px(rgb, 1, 0, 0, 1);
	pl_pixel_pack_line(PL_FMT_YUYV, PL_DITHER_NONE, 0, 2, rgb, NULL, out);
	CHECK(out[0] == 81 && out[2] == 41);
	CHECK_NEAR(out[1], 165, 1);
	CHECK_NEAR(out[3], 175, 1);
	/* odd width: the last pixel pairs with itself */
	set_px(rgb, 2, 0, 1, 0);
	memset(out, 0xAA, sizeof out);
	pl_pixel_pack_line(PL_FMT_YUYV, PL_DITHER_NONE, 0, 3, rgb, NULL, out);
	CHECK_EQ(pl_format_line_bytes(PL_FMT_YUYV, 3), 8);
	CHECK(out[4] == 145 && out[6] == 145 && out[5] == 54 && out[7] == 34);
	CHECK(out[8] == 0xAA);
	pl_pixel_pack_line(PL_FMT_UYVY, PL_DITHER_NONE, 0, 3, rgb, NULL, out);
	CHECK(out[5] == 145 && out[7] == 145 && out[4] == 54 && out[6] == 34);
	/* back to RGB: white, black, the primaries within a few steps */
	for (x = 0; x < 12; x++)
		for (k = 0; k < 3; k++)
			rgb[3 * x + k] = six[3 * (x / 2) + k];
	pl_pixel_pack_line(PL_FMT_YUYV, PL_DITHER_NONE, 0, 12, rgb, NULL, out);
	pl_pixel_unpack_line(PL_FMT_YUYV, 12, out, rgb8);
	for (x = 0; x < 12; x++)
		for (k = 0; k < 3; k++)
			CHECK_NEAR(rgb8[3 * x + k], rgb[3 * x + k] * 255.0 / 32768, 2);
	CHECK(rgb8[18] == 255 && rgb8[19] == 255 && rgb8[20] == 255);  /* white */
	CHECK(rgb8[24] == 0 && rgb8[25] == 0 && rgb8[26] == 0);        /* black */
	{	/* out-of-gamut YUV clamps */
		uint8_t yuv[4] = { 255, 255, 255, 255 }, o[6];
		pl_pixel_unpack_line(PL_FMT_YUYV, 2, yuv, o);
		CHECK(o[0] == 255 && o[2] == 255 && o[1] < 255);
		yuv[0] = yuv[2] = 0; yuv[1] = yuv[3] = 0;
		pl_pixel_unpack_line(PL_FMT_UYVY, 2, yuv, o);
		CHECK(o[0] == 0 && o[2] == 0);
	}
}

/* Random colours against the double formulas: within 1 (ties and the Q15 input
** rounding aside, exact); then back to RGB within the limited range's step. */
static void test_yuv_random(void)
{
	enum { W = 64 };
	pl_c15 rgb[W * 3];
	uint8_t out[W * 2], back[W * 3];
	int x, k, trial, off = 0, maxd = 0;
	double worst = 0;

	for (trial = 0; trial < 200; trial++) {
		for (x = 0; x < W * 3; x++)
			rgb[x] = (pl_c15)(rnd() % 32769u);
		for (x = 0; x < W; x += 2) {  /* same colour in a pair for the round trip */
			for (k = 0; k < 3; k++)
				rgb[3 * (x + 1) + k] = rgb[3 * x + k];
		}
		pl_pixel_pack_line(trial % 2 ? PL_FMT_UYVY : PL_FMT_YUYV, PL_DITHER_NONE, 0, W, rgb, NULL, out);
		for (x = 0; x < W; x += 2) {
			const uint8_t *p = out + 2 * x;
			double r = rgb[3 * x] / 32768.0, g = rgb[3 * x + 1] / 32768.0, b = rgb[3 * x + 2] / 32768.0;
			int y0 = trial % 2 ? p[1] : p[0], u = trial % 2 ? p[0] : p[1], v = trial % 2 ? p[2] : p[3];
			double dy = fabs(y0 - ref_y(r, g, b)), du = fabs(u - ref_u(r, g, b)), dv = fabs(v - ref_v(r, g, b));
			/* the fixed-point weights are within 0.004 of the exact ones */
			off += dy > 0.504 || du > 0.504 || dv > 0.504;
			if (dy > worst) worst = dy;
			if (du > worst) worst = du;
			if (dv > worst) worst = dv;
			CHECK(dy <= 1 && du <= 1 && dv <= 1);
		}
		pl_pixel_unpack_line(trial % 2 ? PL_FMT_UYVY : PL_FMT_YUYV, W, out, back);
		for (x = 0; x < W * 3; x++) {
			int d = abs(back[x] - (int)lround(rgb[x] * 255.0 / 32768));
			if (d > maxd) maxd = d;
		}
	}
	CHECK_EQ(off, 0);  /* rounded to nearest */
	CHECK_MSG(maxd <= 3, "YUV round trip max error %d", maxd);
	printf("yuv: worst |code - exact BT.601| = %.4f, RGB -> YUV -> RGB worst %d\n", worst, maxd);
}

/* ---- emission orders --------------------------------------------------------- */

/* Spans packed into a line (pl_pixel_pack_span over pl_pixel_fill_line) give
** the bytes pl_pixel_pack_line() makes from the colour line they stand for:
** c + dc i per channel (Q30), clamped to [0, 1] after >> 15. Random spans,
** out-of-range colours and huge steps included, several per line (the bits of
** neighbours in a shared byte stay). */
static void test_pack_span(void)
{
	static const pl_dither ds[3] = { PL_DITHER_DEFAULT, PL_DITHER_NONE, PL_DITHER_ORDERED };
	enum { SW = 83 };
	pl_c15 line[3 * SW], bg[3];
	uint8_t ref[4 * SW], got[4 * SW + 1];
	int i, k, t, bad = 0, runs = 0;
	for (i = 0; i < NFMT; i++) {
		pl_format f = (pl_format)i;
		CHECK_EQ(pl_pixel_span_ok(f, PL_DITHER_DIFFUSE), pl_dither_resolve(f, PL_DITHER_DIFFUSE) != PL_DITHER_DIFFUSE && f != PL_FMT_YUYV && f != PL_FMT_UYVY);
		if (f == PL_FMT_YUYV || f == PL_FMT_UYVY) {
			CHECK(!pl_pixel_span_ok(f, PL_DITHER_NONE));
			continue;
		}
		for (k = 0; k < 3; k++)
			for (t = 0; t < 60; t++) {
				int32_t w = 1 + (int32_t)(rnd() % SW), y = (int32_t)(rnd() % 40) - 20, x, s;
				size_t nb = pl_format_line_bytes(f, w);
				CHECK(pl_pixel_span_ok(f, ds[k]));
				for (s = 0; s < 3; s++)
					bg[s] = (pl_c15)(rnd() % 32769);
				for (x = 0; x < w; x++)
					memcpy(line + 3 * x, bg, sizeof bg);
				memset(got, 0xA5, sizeof got);
				pl_pixel_fill_line(f, ds[k], y, w, bg, got);
				for (x = 0; x < w;) {
					int32_t n = 1 + (int32_t)(rnd() % 12), j, dc[3];
					int64_t c[3];
					if (x + n > w)
						n = w - x;
					for (s = 0; s < 3; s++) {
						unsigned kind = rnd() % 4;
						/* in range, slightly out, far out, huge steps */
						c[s] = (int64_t)(rnd() % (1u << 22)) << 8;
						dc[s] = (int32_t)(rnd() % (1u << 22)) - (1 << 21);
						if (kind == 1)
							c[s] += (int64_t)(rnd() % 4096) - 2048 - (rnd() & 1 ? 0 : (1 << 30));
						else if (kind == 2)
							dc[s] = (int32_t)(rnd() % (1u << 31)) - (1 << 30) * (int32_t)(rnd() & 1);
						else if (kind == 3)
							c[s] = -(int64_t)(rnd() % (1u << 24)) * 256 * 3;
					}
					if (rnd() % 3) {
						/* skip some pixels: background between spans */
						for (j = 0; j < n; j++)
							for (s = 0; s < 3; s++) {
								int64_t v = (c[s] + (int64_t)dc[s] * j) >> 15;
								line[3 * (x + j) + s] = (pl_c15)(v < 0 ? 0 : v > 32768 ? 32768 : v);
							}
						pl_pixel_pack_span(f, ds[k], y, x, n, c, dc, got);
						runs++;
					}
					x += n;
				}
				pl_pixel_pack_line(f, ds[k], y, w, line, NULL, ref);
				if (memcmp(ref, got, nb) || got[nb] != 0xA5)
					bad++;
			}
	}
	CHECK_MSG(bad == 0, "%d lines differ", bad);
	CHECK(runs > 1000);
}

static void test_orders(void)
{
	static const int32_t hs[] = { 1, 2, 3, 4, 5, 6, 7, 8, 9, 16, 17, 240, 241, 480, 481 };
	static unsigned char seen[481];
	unsigned i;
	int32_t k;

	for (i = 0; i < sizeof hs / sizeof hs[0]; i++) {
		int32_t h = hs[i], ff;
		int bad = 0;
		/* raster */
		CHECK_EQ(pl_order_first_field_rows(PL_ORDER_RASTER, h), h);
		for (k = 0; k < h; k++)
			bad += pl_order_row(PL_ORDER_RASTER, h, k) != k;
		CHECK_EQ(bad, 0);
		/* top field first */
		ff = pl_order_first_field_rows(PL_ORDER_INTERLACED, h);
		CHECK_EQ(ff, (h + 1) / 2);
		memset(seen, 0, sizeof seen);
		for (k = 0; k < h; k++) {
			int32_t y = pl_order_row(PL_ORDER_INTERLACED, h, k);
			if (y < 0 || y >= h) { bad++; continue; }
			seen[y]++;
			bad += k < ff ? y != 2 * k : y != 2 * (k - ff) + 1;
		}
		for (k = 0; k < h; k++)
			bad += seen[k] != 1;
		CHECK_MSG(bad == 0, "interlaced h=%d", (int)h);
		/* bottom field first */
		ff = pl_order_first_field_rows(PL_ORDER_INTERLACED_BOTTOM, h);
		CHECK_EQ(ff, h / 2);
		memset(seen, 0, sizeof seen);
		for (k = 0; k < h; k++) {
			int32_t y = pl_order_row(PL_ORDER_INTERLACED_BOTTOM, h, k);
			if (y < 0 || y >= h) { bad++; continue; }
			seen[y]++;
			bad += k < ff ? y % 2 != 1 : y % 2 != 0;          /* right field */
			if (k > 0 && k != ff)                               /* ascending by 2 in a field */
				bad += y != pl_order_row(PL_ORDER_INTERLACED_BOTTOM, h, k - 1) + 2;
		}
		for (k = 0; k < h; k++)
			bad += seen[k] != 1;
		CHECK_MSG(bad == 0, "interlaced bottom h=%d", (int)h);
		/* outside [0, h) */
		CHECK_EQ(pl_order_row(PL_ORDER_INTERLACED, h, h), -1);
		CHECK_EQ(pl_order_row(PL_ORDER_INTERLACED_BOTTOM, h, -1), -1);
		CHECK_EQ(pl_order_row(PL_ORDER_RASTER, h, h), -1);
	}
	/* spelled out */
	{
		static const int32_t top5[] = { 0, 2, 4, 1, 3 }, bot5[] = { 1, 3, 0, 2, 4 }, bot4[] = { 1, 3, 0, 2 };
		for (k = 0; k < 5; k++) {
			CHECK_EQ(pl_order_row(PL_ORDER_INTERLACED, 5, k), top5[k]);
			CHECK_EQ(pl_order_row(PL_ORDER_INTERLACED_BOTTOM, 5, k), bot5[k]);
		}
		for (k = 0; k < 4; k++)
			CHECK_EQ(pl_order_row(PL_ORDER_INTERLACED_BOTTOM, 4, k), bot4[k]);
	}
	/* h = 1: row 0 in every order; bottom-first has an empty first field */
	CHECK_EQ(pl_order_row(PL_ORDER_INTERLACED, 1, 0), 0);
	CHECK_EQ(pl_order_row(PL_ORDER_INTERLACED_BOTTOM, 1, 0), 0);
	CHECK_EQ(pl_order_first_field_rows(PL_ORDER_INTERLACED, 1), 1);
	CHECK_EQ(pl_order_first_field_rows(PL_ORDER_INTERLACED_BOTTOM, 1), 0);
	CHECK_EQ(pl_order_first_field_rows(PL_ORDER_INTERLACED, 0), 0);
	CHECK_EQ(pl_order_row(PL_ORDER_RASTER, 0, 0), -1);
}

int main(void)
{
	RUN(test_names);
	RUN(test_line_bytes);
	RUN(test_resolve);
	RUN(test_layout);
	RUN(test_saturate);
	RUN(test_extent);
	RUN(test_replication);
	RUN(test_roundtrip8);
	RUN(test_roundtrip_low);
	RUN(test_none_rounding);
	RUN(test_ordered_average);
	RUN(test_ordered_position);
	RUN(test_diffuse_flat);
	RUN(test_diffuse_bounded);
	RUN(test_diffuse_state);
	RUN(test_diffuse_exact);
	RUN(test_yuv_known);
	RUN(test_yuv_random);
	RUN(test_pack_span);
	RUN(test_orders);
	return pl_test_report();
}
