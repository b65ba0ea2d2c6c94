/* Pixel formats: quantisation, dithering, packing and unpacking (pixel.h).
**
** pl_pixel_pack_line() runs once per emitted line on the target, so it chooses
** one loop per line (one switch) and each loop does only clamps, multiplies,
** shifts and byte stores per pixel. Multi-byte words are stored byte by byte in
** the order the format defines, never through a host-endian word store.
**
** Channel values are Q15 (0 .. 32768); every quantiser clamps to 32768 first, so
** with M <= 255 all intermediate sums stay below 2^31 in uint32_t.
*/
#include "../core.h"

#define C_ONE 32768u

/* The per-pixel helpers must be inlined into the per-line loops even at -Os
** (arm-none-eabi-gcc -Os otherwise calls load_px() through the stack). */
#if defined(__GNUC__)
#define PX_INLINE static inline __attribute__((always_inline))
#else
#define PX_INLINE static inline
#endif

/* The 8x8 Bayer index matrix b(x, y) in 0..63, stored as the ordered-dither
** threshold 256 + 512 * b, i.e. (b + 1/2) / 64 of a quantisation step in Q15:
** its mean over the matrix is exactly 1/2, the rounding threshold of NONE. */
#define T(b) (256u + 512u * (b))
static const uint16_t bayer_t[8][8] = {
	{ T(0),  T(32), T(8),  T(40), T(2),  T(34), T(10), T(42) },
	{ T(48), T(16), T(56), T(24), T(50), T(18), T(58), T(26) },
	{ T(12), T(44), T(4),  T(36), T(14), T(46), T(6),  T(38) },
	{ T(60), T(28), T(52), T(20), T(62), T(30), T(54), T(22) },
	{ T(3),  T(35), T(11), T(43), T(1),  T(33), T(9),  T(41) },
	{ T(51), T(19), T(59), T(27), T(49), T(17), T(57), T(25) },
	{ T(15), T(47), T(7),  T(39), T(13), T(45), T(5),  T(37) },
	{ T(63), T(31), T(55), T(23), T(61), T(29), T(53), T(21) }
};
#undef T
/* NONE through the same loops: a constant threshold of 1/2 step. */
static const uint16_t none_t[8] = { 16384, 16384, 16384, 16384, 16384, 16384, 16384, 16384 };

static const char *const fmt_name[PL_FMT_COUNT] = {
	"mono1", "gray4", "gray8", "rgb332", "rgb565", "bgr565", "rgb565be",
	"rgb888", "bgr888", "xrgb8888", "xbgr8888", "yuyv", "uyvy"
};
static const uint8_t fmt_bpp[PL_FMT_COUNT] = { 1, 4, 8, 8, 16, 16, 16, 24, 24, 32, 32, 16, 16 };

static int fmt_ok(pl_format f)
{
	return (unsigned)f < (unsigned)PL_FMT_COUNT;
}

unsigned pl_format_bpp(pl_format f)
{
	return fmt_ok(f) ? fmt_bpp[f] : 0u;
}

const char *pl_format_name(pl_format f)
{
	return fmt_ok(f) ? fmt_name[f] : NULL;
}

/* strcmp(a, b) == 0 without libc (the core needs none for this). */
static int same_str(const char *a, const char *b)
{
	while (*a && *a == *b) {
		a++;
		b++;
	}
	return *a == *b;
}

int pl_format_parse(const char *name, pl_format *f)
{
	unsigned i;

	if (!name || !f)
		return PL_ERR_ARG;
	for (i = 0; i < (unsigned)PL_FMT_COUNT; i++) {
		if (same_str(name, fmt_name[i])) {
			*f = (pl_format)i;
			return 0;
		}
	}
	return PL_ERR_ARG;
}

size_t pl_format_line_bytes(pl_format f, int32_t width)
{
	size_t n;

	if (width <= 0 || !fmt_ok(f))
		return 0;
	n = (size_t)width;
	switch (f) {
	case PL_FMT_MONO1: return (n + 7) / 8;
	case PL_FMT_GRAY4: return (n + 1) / 2;
	case PL_FMT_YUYV:
	case PL_FMT_UYVY: return (n + 1) / 2 * 4;
	default: return n * (fmt_bpp[f] / 8u);
	}
}

pl_dither pl_dither_resolve(pl_format f, pl_dither d)
{
	if (!fmt_ok(f) || fmt_bpp[f] >= 24 || f == PL_FMT_YUYV || f == PL_FMT_UYVY)
		return PL_DITHER_NONE;
	switch (d) {
	case PL_DITHER_DEFAULT: return PL_DITHER_ORDERED;
	case PL_DITHER_NONE:
	case PL_DITHER_ORDERED:
	case PL_DITHER_DIFFUSE: return d;
	default: return PL_DITHER_NONE;
	}
}

/* ---- packing ------------------------------------------------------------- */

PX_INLINE uint32_t clampc(uint32_t v)
{
	return v > C_ONE ? C_ONE : v;
}

/* Loads channels ro, 1, bo of pixel p clamped to C_ONE (ro, bo = 0, 2 keeps R, G,
** B; 2, 0 swaps R and B). One test in the common case: r | g | b exceeds C_ONE
** whenever a channel does (and sometimes when none does, e.g. 32768 | 1, where
** clamping changes nothing). */
PX_INLINE void load_px(const pl_c15 *p, unsigned ro, unsigned bo,
                           uint32_t *r, uint32_t *g, uint32_t *b)
{
	uint32_t vr = p[ro], vg = p[1], vb = p[bo];

	if ((vr | vg | vb) > C_ONE) {
		vr = clampc(vr);
		vg = clampc(vg);
		vb = clampc(vb);
	}
	*r = vr;
	*g = vg;
	*b = vb;
}

/* BT.601 luma in Q15 of clamped channels (weights sum to 32768, so a gray
** r = g = b gives exactly r). */
PX_INLINE uint32_t luma15(uint32_t r, uint32_t g, uint32_t b)
{
	return (9798u * r + 19235u * g + 3735u * b + 16384u) >> 15;
}

PX_INLINE uint32_t luma_px(const pl_c15 *p)
{
	uint32_t r, g, b;

	load_px(p, 0, 2, &r, &g, &b);
	return luma15(r, g, b);
}

/* q = floor((v * m + t) / 2^15), v <= 32768, t < 32768: q in [0, m]. */
PX_INLINE uint32_t quant(uint32_t v, uint32_t m, uint32_t t)
{
	return (v * m + t) >> 15;
}

/* mono1 / gray4 / gray8 with threshold row tr (ordered or none): `bits` per
** pixel, MSB first, a partial last byte padded with zero bits. */
static void pack_gray_thr(unsigned bits, const uint16_t *tr, int32_t w,
                          const pl_c15 *rgb, uint8_t *out)
{
	uint32_t m = (1u << bits) - 1u, acc = 0;
	unsigned n = 0;
	int32_t x;

	for (x = 0; x < w; x++, rgb += 3) {
		acc = (acc << bits) | quant(luma_px(rgb), m, tr[x & 7]);
		n += bits;
		if (n == 8) {
			*out++ = (uint8_t)acc;
			acc = 0;
			n = 0;
		}
	}
	if (n)
		*out = (uint8_t)(acc << (8 - n));
}

static void pack_332_thr(const uint16_t *tr, int32_t w, const pl_c15 *rgb, uint8_t *out)
{
	int32_t x;

	for (x = 0; x < w; x++, rgb += 3) {
		uint32_t t = tr[x & 7], r, g, b;
		load_px(rgb, 0, 2, &r, &g, &b);
		out[x] = (uint8_t)(quant(r, 7, t) << 5 | quant(g, 7, t) << 2 | quant(b, 3, t));
	}
}

/* rgb565 family: the word is c0 << 11 | G << 5 | c2 with c0 = channel ro and
** c2 = channel bo (R, B for rgb565; B, R for bgr565); its low byte goes to
** offset lo (0 little-endian, 1 big-endian) of each pixel's 2 bytes. */
static void pack_565_thr(unsigned ro, unsigned bo, unsigned lo, const uint16_t *tr,
                         int32_t w, const pl_c15 *rgb, uint8_t *out)
{
	unsigned hi = lo ^ 1u;
	int32_t x;

	for (x = 0; x < w; x++, rgb += 3, out += 2) {
		uint32_t t = tr[x & 7], c0, g, c2, v;
		load_px(rgb, ro, bo, &c0, &g, &c2);
		v = quant(c0, 31, t) << 11 | quant(g, 63, t) << 5 | quant(c2, 31, t);
		out[lo] = (uint8_t)v;
		out[hi] = (uint8_t)(v >> 8);
	}
}

/* 8 bits a channel (clamped input), rounded to nearest. */
PX_INLINE uint8_t q8(uint32_t v)
{
	return (uint8_t)((v * 255u + 16384u) >> 15);
}

/* rgb888 / bgr888: bytes channel ro, G, channel bo. */
static void pack_888(unsigned ro, unsigned bo, int32_t w, const pl_c15 *rgb, uint8_t *out)
{
	const pl_c15 *end = rgb + 3 * (size_t)w;

	for (; rgb < end; rgb += 3, out += 3) {
		uint32_t c0, g, c2;
		load_px(rgb, ro, bo, &c0, &g, &c2);
		out[0] = q8(c0);
		out[1] = q8(g);
		out[2] = q8(c2);
	}
}

/* xrgb8888 / xbgr8888 (little-endian words): bytes channel ro, G, channel bo,
** X = 0xFF. */
static void pack_8888(unsigned ro, unsigned bo, int32_t w, const pl_c15 *rgb, uint8_t *out)
{
	const pl_c15 *end = rgb + 3 * (size_t)w;

	for (; rgb < end; rgb += 3, out += 4) {
		uint32_t c0, g, c2;
		load_px(rgb, ro, bo, &c0, &g, &c2);
		out[0] = q8(c0);
		out[1] = q8(g);
		out[2] = q8(c2);
		out[3] = 0xFF;
	}
}

/* BT.601 limited range (pixel.h), fixed point with 2^23 denominators: luma
** weights 219 * (0.299, 0.587, 0.114) * 2^8 on Q15 channels; chroma weights
** 224 * (...) * 2^7 on the sum of a pair's Q15 channels. The offsets (16 or 128,
** plus 1/2 for rounding) keep every sum non-negative and below 2^31. */
PX_INLINE uint8_t yuv_y(uint32_t r, uint32_t g, uint32_t b)
{
	return (uint8_t)((16763u * r + 32910u * g + 6391u * b + (16u << 23) + (1u << 22)) >> 23);
}

/* r, g, b: sums of two clamped pixels (0 .. 65536). */
PX_INLINE void yuv_uv(uint32_t r, uint32_t g, uint32_t b, uint8_t *u, uint8_t *v)
{
	const uint32_t off = (128u << 23) + (1u << 22);

	*u = (uint8_t)((off + 14336u * b - 4838u * r - 9498u * g) >> 23);
	*v = (uint8_t)((off + 14336u * r - 12005u * g - 2331u * b) >> 23);
}

/* yuyv / uyvy: per pair, Y0 at byte yo, Y1 at yo + 2, Cb at uo, Cr at vo. An odd
** width pairs the last pixel with itself. */
static void pack_yuv(unsigned yo, unsigned uo, unsigned vo, int32_t w,
                     const pl_c15 *rgb, uint8_t *out)
{
	uint32_t r0, g0, b0, r1, g1, b1;
	int32_t x;

	for (x = 0; x + 1 < w; x += 2, rgb += 6, out += 4) {
		load_px(rgb, 0, 2, &r0, &g0, &b0);
		load_px(rgb + 3, 0, 2, &r1, &g1, &b1);
		out[yo] = yuv_y(r0, g0, b0);
		out[yo + 2] = yuv_y(r1, g1, b1);
		yuv_uv(r0 + r1, g0 + g1, b0 + b1, &out[uo], &out[vo]);
	}
	if (x < w) {
		load_px(rgb, 0, 2, &r0, &g0, &b0);
		out[yo] = out[yo + 2] = yuv_y(r0, g0, b0);
		yuv_uv(2 * r0, 2 * g0, 2 * b0, &out[uo], &out[vo]);
	}
}

/* One Floyd-Steinberg step of one channel; values in units of 2^-15 of one
** quantisation step. vm = v * m (v clamped), in = error carried into this pixel
** (7/16 from the left neighbour plus the err entry). Returns q in [0, m] and the
** error e = vm + in - q * 2^15,
** clamped to [-2^14, 2^14] (it only ever needs clamping where q saturates at 0
** or m with corrupted or extreme carried error), as es = round(e / 16) in
** [-1024, 1024]: the carried weights are then 7, 3, 5, 1 times es, which are
** again in 2^-15 steps, with no division. With zeroed err at the start of a
** field the error stays within [-2^14, 2^14] without the clamp (incoming error
** is a weighted mean of 16 * es), so the clamp changes nothing for valid state. */
PX_INLINE uint32_t fs_step(uint32_t vm, int32_t in, uint32_t m, int32_t *es)
{
	int32_t u = (int32_t)vm + in, e;
	uint32_t q;

	if (u < 0) {
		q = 0;
		e = u < -16384 ? -16384 : u;
	} else {
		q = ((uint32_t)u + 16384u) >> 15;
		if (q > m) {
			q = m;
			e = u - (int32_t)(m << 15);
			if (e > 16384)
				e = 16384;
		} else {
			e = u - (int32_t)(q << 15);
		}
	}
	/* floor((e + 8) / 16) without shifting a negative number. */
	*es = (int32_t)((uint32_t)(e + 16392) >> 4) - 1024;
	return q;
}

/* Writes the error of slot x - 1 (now complete) and moves the running sums on:
** a = partial sum for slot x (1 es[x-1] + 5 es[x] after this), b = for slot x + 1. */
PX_INLINE void fs_spread(int16_t *slot_prev, int32_t es, int32_t *a, int32_t *b, int32_t *carry)
{
	*slot_prev = (int16_t)(*a + 3 * es);
	*a = *b + 5 * es;
	*b = es;
	*carry = 7 * es;
}

/* mono1 / gray4 / gray8 with diffusion of the luma (err channel 0). */
static void pack_gray_diff(unsigned bits, int32_t w, const pl_c15 *rgb, int16_t *err, uint8_t *out)
{
	uint32_t m = (1u << bits) - 1u, acc = 0;
	int32_t carry = 0, a = 0, b = 0, x;
	int16_t *e = err + 3;                  /* entry of pixel x, channel 0 */
	unsigned n = 0;

	for (x = 0; x < w; x++, rgb += 3, e += 3) {
		int32_t es;
		uint32_t q = fs_step(luma_px(rgb) * m, carry + e[0], m, &es);
		fs_spread(e - 3, es, &a, &b, &carry);
		acc = (acc << bits) | q;
		n += bits;
		if (n == 8) {
			*out++ = (uint8_t)acc;
			acc = 0;
			n = 0;
		}
	}
	e[-3] = (int16_t)a;
	e[0] = (int16_t)b;
	if (n)
		*out = (uint8_t)(acc << (8 - n));
}

/* rgb332 and the rgb565 family with diffusion: channel c has m[c] levels at bit
** sh[c]; nb = 1 (rgb332) or 2 bytes a pixel, low byte at offset lo. */
static void pack_rgb_diff(const uint32_t m[3], const unsigned sh[3], unsigned nb, unsigned lo,
                          int32_t w, const pl_c15 *rgb, int16_t *err, uint8_t *out)
{
	int32_t carry[3] = { 0, 0, 0 }, a[3] = { 0, 0, 0 }, b[3] = { 0, 0, 0 }, x;
	int16_t *e = err + 3;                  /* entries of pixel x */
	unsigned c;

	for (x = 0; x < w; x++, rgb += 3, e += 3) {
		uint32_t v = 0, px[3];
		load_px(rgb, 0, 2, &px[0], &px[1], &px[2]);
		for (c = 0; c < 3; c++) {
			int32_t es;
			uint32_t q = fs_step(px[c] * m[c], carry[c] + e[c], m[c], &es);
			fs_spread(e - 3 + c, es, &a[c], &b[c], &carry[c]);
			v |= q << sh[c];
		}
		if (nb == 1) {
			*out++ = (uint8_t)v;
		} else {
			out[lo] = (uint8_t)v;
			out[lo ^ 1u] = (uint8_t)(v >> 8);
			out += 2;
		}
	}
	for (c = 0; c < 3; c++) {
		e[c] = (int16_t)b[c];          /* slot width (margin) */
		(e - 3)[c] = (int16_t)a[c];    /* slot width - 1 */
	}
}

static const uint32_t m332[3] = { 7, 7, 3 }, m565[3] = { 31, 63, 31 };
static const unsigned s332[3] = { 5, 2, 0 }, s565[3] = { 11, 5, 0 }, s565b[3] = { 0, 5, 11 };

/* Formats left out of the build (PL_WITH_FORMATS, config.h) pack nothing, so
** their code goes; pl_render() refuses them before any line is packed. */
#define FMT_IN(f) ((PL_WITH_FORMATS >> (f)) & 1u)

void pl_pixel_pack_line(pl_format f, pl_dither d, int32_t y, int32_t width,
                        const pl_c15 *rgb, int16_t *err, uint8_t *out)
{
	const uint16_t *tr;

	if (width <= 0)
		return;
	PL_ASSERT(rgb && out);
	d = pl_dither_resolve(f, d);
	if (d == PL_DITHER_DIFFUSE && (!err || !PL_WITH_DIFFUSION))
		d = PL_DITHER_ORDERED;
	if (d == PL_DITHER_DIFFUSE) {
		switch (f) {
		case PL_FMT_MONO1: if (FMT_IN(PL_FMT_MONO1)) pack_gray_diff(1, width, rgb, err, out); break;
		case PL_FMT_GRAY4: if (FMT_IN(PL_FMT_GRAY4)) pack_gray_diff(4, width, rgb, err, out); break;
		case PL_FMT_GRAY8: if (FMT_IN(PL_FMT_GRAY8)) pack_gray_diff(8, width, rgb, err, out); break;
		case PL_FMT_RGB332: if (FMT_IN(PL_FMT_RGB332)) pack_rgb_diff(m332, s332, 1, 0, width, rgb, err, out); break;
		case PL_FMT_RGB565: if (FMT_IN(PL_FMT_RGB565)) pack_rgb_diff(m565, s565, 2, 0, width, rgb, err, out); break;
		case PL_FMT_BGR565: if (FMT_IN(PL_FMT_BGR565)) pack_rgb_diff(m565, s565b, 2, 0, width, rgb, err, out); break;
		case PL_FMT_RGB565BE: if (FMT_IN(PL_FMT_RGB565BE)) pack_rgb_diff(m565, s565, 2, 1, width, rgb, err, out); break;
		default: break;  /* resolve() gives DIFFUSE only for the formats above */
		}
		return;
	}
	/* (uint32_t)y & 7: the row's place in the matrix for any y, negative too. */
	tr = d == PL_DITHER_ORDERED ? bayer_t[(uint32_t)y & 7u] : none_t;
	switch (f) {
	case PL_FMT_MONO1: if (FMT_IN(PL_FMT_MONO1)) pack_gray_thr(1, tr, width, rgb, out); break;
	case PL_FMT_GRAY4: if (FMT_IN(PL_FMT_GRAY4)) pack_gray_thr(4, tr, width, rgb, out); break;
	case PL_FMT_GRAY8: if (FMT_IN(PL_FMT_GRAY8)) pack_gray_thr(8, tr, width, rgb, out); break;
	case PL_FMT_RGB332: if (FMT_IN(PL_FMT_RGB332)) pack_332_thr(tr, width, rgb, out); break;
	case PL_FMT_RGB565: if (FMT_IN(PL_FMT_RGB565)) pack_565_thr(0, 2, 0, tr, width, rgb, out); break;
	case PL_FMT_BGR565: if (FMT_IN(PL_FMT_BGR565)) pack_565_thr(2, 0, 0, tr, width, rgb, out); break;
	case PL_FMT_RGB565BE: if (FMT_IN(PL_FMT_RGB565BE)) pack_565_thr(0, 2, 1, tr, width, rgb, out); break;
	case PL_FMT_RGB888: if (FMT_IN(PL_FMT_RGB888)) pack_888(0, 2, width, rgb, out); break;
	case PL_FMT_BGR888: if (FMT_IN(PL_FMT_BGR888)) pack_888(2, 0, width, rgb, out); break;
	case PL_FMT_XRGB8888: if (FMT_IN(PL_FMT_XRGB8888)) pack_8888(2, 0, width, rgb, out); break;
	case PL_FMT_XBGR8888: if (FMT_IN(PL_FMT_XBGR8888)) pack_8888(0, 2, width, rgb, out); break;
	case PL_FMT_YUYV: if (FMT_IN(PL_FMT_YUYV)) pack_yuv(0, 1, 3, width, rgb, out); break;
	case PL_FMT_UYVY: if (FMT_IN(PL_FMT_UYVY)) pack_yuv(1, 0, 2, width, rgb, out); break;
	default: break;
	}
}

/* ---- spans packed into a line (the pipeline's DIRECT path) ----------------
** A span of affine colour packed straight into the output line, at its absolute
** pixel position: the bytes pl_pixel_pack_line() gives for the colour line the
** span would have written (colour c >> 15, Q30 stepped exactly), so a method
** needs no colour line. Each loop steps the channels in 32 bits (unsigned:
** the step after the last pixel may leave the range) and does only the
** quantisation's multiply, add and shift per channel. */

int pl_pixel_span_ok(pl_format f, pl_dither d)
{
	/* yuyv / uyvy pack pixel pairs (chroma from both); diffusion carries error
	** along the line: neither packs a span on its own */
	return fmt_ok(f) && FMT_IN(f) && f != PL_FMT_YUYV && f != PL_FMT_UYVY &&
	       pl_dither_resolve(f, d) != PL_DITHER_DIFFUSE;
}

/* In-range runs (every channel value in [0, 2^30] at every pixel). The
** quantisers' multipliers go through OPAQUE so that x86 compilers emit one
** multiply, not a shift, a subtract and a copy (a multiply is one cycle on the
** Cortex-M too). */
#if defined(__GNUC__)
#define OPAQUE(v) __asm__("" : "+r"(v))
#else
#define OPAQUE(v) ((void)0)
#endif

PX_INLINE void span_565(unsigned ro, unsigned bo, unsigned lo, const uint16_t *tr, int32_t x,
                        int32_t n, const uint32_t c[3], const int32_t dc[3], uint8_t *line)
{
	uint8_t *o = line + 2 * (size_t)x, *end = o + 2 * (size_t)n;
	uint32_t c0 = c[ro], c1 = c[1], c2 = c[bo], m5 = 31, m6 = 63;
	uint32_t d0 = (uint32_t)dc[ro], d1 = (uint32_t)dc[1], d2 = (uint32_t)dc[bo];
	unsigned hi = lo ^ 1u;
	OPAQUE(m5);
	OPAQUE(m6);
	for (; o < end; o += 2, x++) {
		uint32_t t = tr[x & 7];
		uint32_t v = ((c0 >> 15) * m5 + t) >> 15 << 11 | ((c1 >> 15) * m6 + t) >> 15 << 5 |
		             ((c2 >> 15) * m5 + t) >> 15;
		o[lo] = (uint8_t)v;
		o[hi] = (uint8_t)(v >> 8);
		c0 += d0;
		c1 += d1;
		c2 += d2;
	}
}

/* rgb888 / bgr888 (bpp 3) and xrgb8888 / xbgr8888 (bpp 4, X = 0xFF): q8(). */
PX_INLINE void span_888(unsigned ro, unsigned bo, unsigned bpp, int32_t x, int32_t n,
                        const uint32_t c[3], const int32_t dc[3], uint8_t *line)
{
	uint8_t *o = line + bpp * (size_t)x, *end = o + bpp * (size_t)n;
	uint32_t c0 = c[ro], c1 = c[1], c2 = c[bo], m = 255;
	uint32_t d0 = (uint32_t)dc[ro], d1 = (uint32_t)dc[1], d2 = (uint32_t)dc[bo];
	OPAQUE(m);
	for (; o < end; o += bpp) {
		o[0] = (uint8_t)(((c0 >> 15) * m + 16384u) >> 15);
		o[1] = (uint8_t)(((c1 >> 15) * m + 16384u) >> 15);
		o[2] = (uint8_t)(((c2 >> 15) * m + 16384u) >> 15);
		if (bpp == 4)
			o[3] = 0xFF;
		c0 += d0;
		c1 += d1;
		c2 += d2;
	}
}

PX_INLINE void span_332(const uint16_t *tr, int32_t x, int32_t n, const uint32_t c[3],
                        const int32_t dc[3], uint8_t *line)
{
	uint8_t *o = line + x, *end = o + n;
	uint32_t c0 = c[0], c1 = c[1], c2 = c[2];
	uint32_t d0 = (uint32_t)dc[0], d1 = (uint32_t)dc[1], d2 = (uint32_t)dc[2];
	for (; o < end; o++, x++) {
		uint32_t t = tr[x & 7];
		*o = (uint8_t)(quant(c0 >> 15, 7, t) << 5 | quant(c1 >> 15, 7, t) << 2 |
		               quant(c2 >> 15, 3, t));
		c0 += d0;
		c1 += d1;
		c2 += d2;
	}
}

/* mono1 / gray4 / gray8: `bits` a pixel, MSB first; the bits of other pixels in
** the span's first and last bytes are kept. */
PX_INLINE void span_gray(unsigned bits, const uint16_t *tr, int32_t x, int32_t n,
                         const uint32_t c[3], const int32_t dc[3], uint8_t *line)
{
	uint32_t m = (1u << bits) - 1u, c0 = c[0], c1 = c[1], c2 = c[2];
	uint32_t d0 = (uint32_t)dc[0], d1 = (uint32_t)dc[1], d2 = (uint32_t)dc[2];
	int32_t end = x + n;
	for (; x < end; x++) {
		uint32_t q = quant(luma15(c0 >> 15, c1 >> 15, c2 >> 15), m, tr[x & 7]);
		if (bits == 8) {
			line[x] = (uint8_t)q;
		} else {
			unsigned per = 8u / bits, sh = 8u - bits * (1u + (unsigned)x % per);
			uint8_t *b = line + (uint32_t)x / per;
			*b = (uint8_t)((*b & ~(m << sh)) | q << sh);
		}
		c0 += d0;
		c1 += d1;
		c2 += d2;
	}
}

PX_INLINE void span_run(pl_format f, const uint16_t *tr, int32_t x, int32_t n, const uint32_t c[3],
                        const int32_t dc[3], uint8_t *line)
{
	switch (f) {
	case PL_FMT_RGB565: if (FMT_IN(PL_FMT_RGB565)) span_565(0, 2, 0, tr, x, n, c, dc, line); break;
	case PL_FMT_BGR565: if (FMT_IN(PL_FMT_BGR565)) span_565(2, 0, 0, tr, x, n, c, dc, line); break;
	case PL_FMT_RGB565BE: if (FMT_IN(PL_FMT_RGB565BE)) span_565(0, 2, 1, tr, x, n, c, dc, line); break;
	case PL_FMT_RGB888: if (FMT_IN(PL_FMT_RGB888)) span_888(0, 2, 3, x, n, c, dc, line); break;
	case PL_FMT_BGR888: if (FMT_IN(PL_FMT_BGR888)) span_888(2, 0, 3, x, n, c, dc, line); break;
	case PL_FMT_XRGB8888: if (FMT_IN(PL_FMT_XRGB8888)) span_888(2, 0, 4, x, n, c, dc, line); break;
	case PL_FMT_XBGR8888: if (FMT_IN(PL_FMT_XBGR8888)) span_888(0, 2, 4, x, n, c, dc, line); break;
	case PL_FMT_RGB332: if (FMT_IN(PL_FMT_RGB332)) span_332(tr, x, n, c, dc, line); break;
	case PL_FMT_GRAY8: if (FMT_IN(PL_FMT_GRAY8)) span_gray(8, tr, x, n, c, dc, line); break;
	case PL_FMT_GRAY4: if (FMT_IN(PL_FMT_GRAY4)) span_gray(4, tr, x, n, c, dc, line); break;
	case PL_FMT_MONO1: if (FMT_IN(PL_FMT_MONO1)) span_gray(1, tr, x, n, c, dc, line); break;
	default: break;
	}
}

/* Pixels from i on (of n) for which channel value v + d i stays in the state it
** has at i: below 0, in [0, 2^30] or above (n - i when it never leaves it). */
static int64_t run_len(int64_t v, int64_t d, int64_t left)
{
	const int64_t one = (int64_t)1 << 30;
	int64_t k;
	if (v < 0)
		k = d > 0 ? (-v + d - 1) / d : left;             /* until v + d k >= 0 */
	else if (v > one)
		k = d < 0 ? (v - one + (-d) - 1) / (-d) : left;  /* until v + d k <= 2^30 */
	else if (d > 0)
		k = (one - v) / d + 1;                           /* while v + d k <= 2^30 */
	else if (d < 0)
		k = v / (-d) + 1;                                /* while v + d k >= 0 */
	else
		k = left;
	return k < left ? k : left;
}

void pl_pixel_pack_span(pl_format f, pl_dither d, int32_t y, int32_t x0, int32_t n,
                        const int64_t c[3], const int32_t dc[3], uint8_t *line)
{
	const int64_t one = (int64_t)1 << 30;
	const uint16_t *tr;
	int64_t v[3], last = (int64_t)n - 1;
	uint32_t u[3];
	int32_t ds[3];
	int k, in;
	if (n <= 0 || !fmt_ok(f))
		return;
	PL_ASSERT(line && x0 >= 0 && pl_pixel_span_ok(f, d));
	/* the threshold row of row y, as pl_dither_resolve() picks it */
	tr = fmt_bpp[f] < 24 && (d == PL_DITHER_ORDERED || d == PL_DITHER_DEFAULT) ?
	     bayer_t[(uint32_t)y & 7u] : none_t;
	/* (unsigned: one compare for both bounds) */
	in = ((uint64_t)c[0] <= (uint64_t)one) & ((uint64_t)c[1] <= (uint64_t)one) &
	     ((uint64_t)c[2] <= (uint64_t)one) &
	     ((uint64_t)(c[0] + (int64_t)dc[0] * last) <= (uint64_t)one) &
	     ((uint64_t)(c[1] + (int64_t)dc[1] * last) <= (uint64_t)one) &
	     ((uint64_t)(c[2] + (int64_t)dc[2] * last) <= (uint64_t)one);
	u[0] = (uint32_t)c[0];
	u[1] = (uint32_t)c[1];
	u[2] = (uint32_t)c[2];
	if (in) {
		/* affine and in range at both ends: in range at every pixel */
		span_run(f, tr, x0, n, u, dc, line);
		return;
	}
	/* a channel leaves [0, 1]: runs where each channel is clamped (constant) or
	** in range, at most 7 (each channel changes state at most twice) */
	for (k = 0; k < 3; k++)
		v[k] = c[k];
	while (n > 0) {
		int64_t len = n;
		for (k = 0; k < 3; k++) {
			int64_t l = run_len(v[k], dc[k], n);
			if (l < len)
				len = l;
		}
		for (k = 0; k < 3; k++) {
			int clamped = v[k] < 0 || v[k] > one;
			u[k] = (uint32_t)(v[k] < 0 ? 0 : v[k] > one ? one : v[k]);
			ds[k] = clamped ? 0 : dc[k];
			v[k] += (int64_t)dc[k] * len;
		}
		span_run(f, tr, x0, (int32_t)len, u, ds, line);
		x0 += (int32_t)len;
		n -= (int32_t)len;
	}
}

void pl_pixel_fill_line(pl_format f, pl_dither d, int32_t y, int32_t width, const pl_c15 c[3],
                        uint8_t *out)
{
	pl_c15 px[3 * 8];
	size_t n = pl_format_line_bytes(f, width), have, period;
	unsigned bits = pl_format_bpp(f), rem;
	int32_t i, w8 = width < 8 ? width : 8;
	if (!n)
		return;
	PL_ASSERT(c && out);
	for (i = 0; i < w8; i++) {
		px[3 * i] = c[0];
		px[3 * i + 1] = c[1];
		px[3 * i + 2] = c[2];
	}
	/* the ordered dither (and yuyv's pairs) repeat every 8 pixels: one
	** period packed, then copied, doubling */
	pl_pixel_pack_line(f, d, y, w8, px, NULL, out);
	period = (size_t)bits;   /* bytes of 8 pixels */
	if (width <= 8)
		return;
	for (have = period; have < n; have *= 2)
		memcpy(out + have, out, have * 2 <= n ? have : n - have);
	/* the padding bits of a partial last byte are zero, as pack_line leaves them */
	rem = (unsigned)(((uint32_t)width * bits) & 7u);
	if (rem)
		out[n - 1] = (uint8_t)(out[n - 1] & (0xFFu << (8u - rem)));
}

/* ---- unpacking ----------------------------------------------------------- */

/* Bit replication of an n-bit level to 8 bits. */
static inline uint8_t rep2(uint32_t v) { return (uint8_t)(v * 85u); }
static inline uint8_t rep3(uint32_t v) { return (uint8_t)(v << 5 | v << 2 | v >> 1); }
static inline uint8_t rep5(uint32_t v) { return (uint8_t)(v << 3 | v >> 2); }
static inline uint8_t rep6(uint32_t v) { return (uint8_t)(v << 2 | v >> 4); }

static inline void put3(uint8_t *o, uint8_t r, uint8_t g, uint8_t b)
{
	o[0] = r;
	o[1] = g;
	o[2] = b;
}

/* BT.601 inverse, Q16 weights (pixel.h); v already includes the 1/2 rounding. */
static inline uint8_t clamp8_q16(int32_t v)
{
	uint32_t u;

	if (v < 0)
		return 0;
	u = (uint32_t)v >> 16;
	return u > 255u ? 255u : (uint8_t)u;
}

static inline void yuv_to_rgb(uint32_t y, uint32_t cb, uint32_t cr, uint8_t *o)
{
	int32_t l = 76309 * ((int32_t)y - 16) + 32768;
	int32_t u = (int32_t)cb - 128, v = (int32_t)cr - 128;

	o[0] = clamp8_q16(l + 104597 * v);
	o[1] = clamp8_q16(l - 25675 * u - 53279 * v);
	o[2] = clamp8_q16(l + 132201 * u);
}

static void unpack_yuv(unsigned yo, unsigned uo, unsigned vo, int32_t w,
                       const uint8_t *in, uint8_t *o)
{
	int32_t x;

	for (x = 0; x < w; x += 2, in += 4, o += 6) {
		yuv_to_rgb(in[yo], in[uo], in[vo], o);
		if (x + 1 < w)
			yuv_to_rgb(in[yo + 2], in[uo], in[vo], o + 3);
	}
}

void pl_pixel_unpack_line(pl_format f, int32_t width, const uint8_t *in, uint8_t *o)
{
	int32_t x;

	if (width <= 0)
		return;
	PL_ASSERT(in && o);
	switch (f) {
	case PL_FMT_MONO1:
		for (x = 0; x < width; x++, o += 3) {
			uint8_t g = (uint8_t)(((in[x >> 3] >> (7 - (x & 7))) & 1) ? 255 : 0);
			put3(o, g, g, g);
		}
		break;
	case PL_FMT_GRAY4:
		for (x = 0; x < width; x++, o += 3) {
			uint32_t v = (x & 1) ? (in[x >> 1] & 15u) : (uint32_t)(in[x >> 1] >> 4);
			uint8_t g = (uint8_t)(v * 17u);
			put3(o, g, g, g);
		}
		break;
	case PL_FMT_GRAY8:
		for (x = 0; x < width; x++, o += 3)
			put3(o, in[x], in[x], in[x]);
		break;
	case PL_FMT_RGB332:
		for (x = 0; x < width; x++, o += 3) {
			uint32_t v = in[x];
			put3(o, rep3(v >> 5), rep3((v >> 2) & 7u), rep2(v & 3u));
		}
		break;
	case PL_FMT_RGB565:
	case PL_FMT_BGR565:
	case PL_FMT_RGB565BE: {
		unsigned lo = f == PL_FMT_RGB565BE, rs = f == PL_FMT_BGR565 ? 0u : 11u, bs = 11u - rs;
		for (x = 0; x < width; x++, o += 3, in += 2) {
			uint32_t v = (uint32_t)in[lo] | (uint32_t)in[lo ^ 1u] << 8;
			put3(o, rep5((v >> rs) & 31u), rep6((v >> 5) & 63u), rep5((v >> bs) & 31u));
		}
		break;
	}
	case PL_FMT_RGB888:
		for (x = 0; x < width; x++, o += 3, in += 3)
			put3(o, in[0], in[1], in[2]);
		break;
	case PL_FMT_BGR888:
		for (x = 0; x < width; x++, o += 3, in += 3)
			put3(o, in[2], in[1], in[0]);
		break;
	case PL_FMT_XRGB8888:
		for (x = 0; x < width; x++, o += 3, in += 4)
			put3(o, in[2], in[1], in[0]);
		break;
	case PL_FMT_XBGR8888:
		for (x = 0; x < width; x++, o += 3, in += 4)
			put3(o, in[0], in[1], in[2]);
		break;
	case PL_FMT_YUYV: unpack_yuv(0, 1, 3, width, in, o); break;
	case PL_FMT_UYVY: unpack_yuv(1, 0, 2, width, in, o); break;
	default: break;
	}
}
