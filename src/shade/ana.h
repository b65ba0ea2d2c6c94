/* Internal to the surface analysis (src/shade/analysis.c, legend.c, continuity.c).
**
** xf: a number as an integer mantissa and a binary exponent, value = m * 2^e,
** with m == 0 or 2^29 <= |m| < 2^30 (normalised; 30 significant bits). It is how
** the fundamental forms and their quotients are carried: their values span far
** more than any one fixed Q format (K from 1e-8 to 1e6 on the teapot, radius to
** infinity), while 30 bits of mantissa are far more precise than the Q16.16
** derivatives they come from. Every operation rounds to nearest (division and
** square root truncate: error < 2^-29 relative); products of two mantissas are
** below 2^60 and sums of two aligned values below 2^62, so nothing overflows;
** exponents stay small (inputs are int64 with |e| < 128; a frame does a bounded
** number of operations), and a zero has e = 0.
*/
#ifndef PL_SHADE_ANA_H
#define PL_SHADE_ANA_H

#include "../core.h"

typedef struct xf { int32_t m; int32_t e; } xf;

static inline unsigned ana_bitlen64(uint64_t v)
{
#if defined(__GNUC__) && (defined(__ARM_FEATURE_CLZ) || defined(__x86_64__) || defined(__aarch64__))
	return v ? 64u - (unsigned)__builtin_clzll(v) : 0u;
#else
	unsigned n = 0;
	while (v >> 16) { v >>= 16; n += 16; }
	while (v) { v >>= 1; n++; }
	return n;
#endif
}

/* v * 2^e as an xf, rounded to nearest. Any v. */
static inline xf xf_make(int64_t v, int32_t e)
{
	xf r;
	uint64_t a = v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
	unsigned n = ana_bitlen64(a);
	if (n == 0) {
		r.m = 0;
		r.e = 0;
		return r;
	}
	if (n > 30) {
		int64_t q = pl_rshr64(v, n - 30);
		e += (int32_t)(n - 30);
		if (q >= ((int64_t)1 << 30) || q <= -((int64_t)1 << 30)) {   /* rounded up to 2^30 */
			q /= 2;    /* exact: q = +-2^30 */
			e++;
		}
		r.m = (int32_t)q;
	} else {
		r.m = (int32_t)(v * ((int64_t)1 << (30 - n)));
		e -= (int32_t)(30 - n);
	}
	r.e = e;
	return r;
}

static inline xf xf_int(int64_t v) { return xf_make(v, 0); }

static inline xf xf_mul(xf a, xf b)
{
	if (!a.m || !b.m)
		return xf_make(0, 0);
	return xf_make((int64_t)a.m * b.m, a.e + b.e);
}

static inline xf xf_neg(xf a) { a.m = -a.m; return a; }
static inline xf xf_abs(xf a) { if (a.m < 0) a.m = -a.m; return a; }
static inline int xf_sign(xf a) { return (a.m > 0) - (a.m < 0); }
/* a * 2^k */
static inline xf xf_ldexp(xf a, int32_t k) { if (a.m) a.e += k; return a; }

static inline xf xf_add(xf a, xf b)
{
	int32_t d;
	if (!a.m) return b;
	if (!b.m) return a;
	if (a.e < b.e) { xf t = a; a = b; b = t; }
	d = a.e - b.e;                          /* >= 0 */
	if (d > 32)
		return a;                           /* b is below a's rounding */
	/* a.m * 2^32 + b.m * 2^(32 - d): |sum| < 2^63 */
	return xf_make((int64_t)a.m * ((int64_t)1 << 32) + (int64_t)b.m * ((int64_t)1 << (32 - d)),
	               a.e - 32);
}

static inline xf xf_sub(xf a, xf b) { return xf_add(a, xf_neg(b)); }

/* a / b; b == 0 gives +-2^(1 << 20) (a huge value of a's sign), 0 / 0 gives 0. */
static inline xf xf_div(xf a, xf b)
{
	xf r;
	if (!a.m)
		return a;
	if (!b.m) {
		r.m = a.m > 0 ? (1 << 29) : -(1 << 29);
		r.e = 1 << 20;
		return r;
	}
	/* |a.m| 2^32 / |b.m| in (2^31, 2^33) */
	return xf_make(((int64_t)a.m * ((int64_t)1 << 32)) / b.m, a.e - 32 - b.e);
}

/* Compares: -1, 0, 1 as a < b, ==, >. */
static inline int xf_cmp(xf a, xf b) { return xf_sign(xf_sub(a, b)); }

/* sqrt(a) for a >= 0 (negative: 0), from pl_q30_rsqrt (multiplies only). */
static inline xf xf_sqrt(xf a)
{
	int64_t m = a.m;
	int32_t e = a.e + 30;                   /* a = (m / 2^30) * 2^e, m / 2^30 in [1/2, 1) */
	pl_q30 r;
	if (a.m <= 0)
		return xf_make(0, 0);
	if (e & 1) {                            /* make the exponent even: f in [1, 2) */
		m *= 2;
		e -= 1;
	}
	r = pl_q30_rsqrt((pl_q30)m);
	return xf_make(m * r, e / 2 - 60);      /* f * rsqrt(f) = sqrt(f), Q60 */
}

/* round(a * 2^f) saturated to [INT64_MIN + 1, INT64_MAX] (never PL_ANALYSIS_NONE). */
static inline int64_t xf_fixed(xf a, int32_t f)
{
	int32_t s;
	if (!a.m)
		return 0;
	s = a.e + f;
	if (s >= 33)
		return a.m > 0 ? INT64_MAX : INT64_MIN + 1;
	if (s >= 0)
		return (int64_t)a.m * ((int64_t)1 << s);
	if (s < -40)
		return 0;
	return pl_rshr64(a.m, (unsigned)-s);
}

/* floor(a) as an int64 (saturated like xf_fixed). */
static inline int64_t xf_floor(xf a)
{
	if (!a.m || a.e >= 0)
		return xf_fixed(a, 0);
	if (a.e < -40)
		return a.m < 0 ? -1 : 0;
	return pl_asr64(a.m, (unsigned)-a.e);
}

/* --- the frame's analysis state (in the arena) --- */

/* The last patch evaluated, in power form: Q(s, t) = sum_ij c[k][i][j] s^i t^j per
** coordinate k, the coefficients exact integers (Bezier [M] B [M]^T) scaled by 2^f,
** f chosen so that every Horner step of pl_ana_eval() stays below 2^62. */
typedef struct ana_poly {
	const pl_patch *p;          /* NULL: empty */
	int64_t c[3][4][4];
	unsigned f;
	int ok;                     /* 0: coefficients too large (not a scene-checked
	                               patch): pl_patch_eval() is used instead */
	unsigned collapsed;         /* bit e: border e (continuity.c's numbering) is one point */
} ana_poly;

enum { MAP_NONE = 0, MAP_SEQ, MAP_DIV, MAP_STEP, MAP_DRAFT };
enum { LEG_NONE = 0, LEG_BAR, LEG_SWATCH, LEG_TEXT };

#define ANA_LABEL 16        /* characters of one label, NUL included */
#define ANA_TITLE 28
#define ANA_TICKS 4

typedef struct ana_label {
	char text[ANA_LABEL];
	int32_t x;              /* left pixel of the text */
	int32_t tick;           /* pixel of its tick on the bar, -1 for none */
	pl_c15 rgb[3];          /* swatch colour (LEG_SWATCH) */
} ana_label;

struct pl_ana {
	const pl_analysis *p;
	int mode;
	int32_t k;                  /* unit_log2 */
	int64_t *val[2];            /* value lines (two, swapped row by row for aux) */
	unsigned cur;
	int32_t width;
	/* colour map */
	int map;
	int automatic;
	xf lo, hi;                  /* range, mode units */
	xf inv;                     /* SEQ/STEP: 1 / (hi - lo); DIV: 1 / (2 max(|lo|, |hi|)) */
	uint32_t bands;
	/* mode vectors */
	pl_nvec3 zb, zc;            /* zebra: eye-space basis across the light lines */
	int64_t zstep;              /* zebra: period, Q32.32 degrees */
	pl_nvec3 hm, hf;            /* highlight: plane normal, across-lines direction (working) */
	pl_vec3 ha;                 /* highlight: a point of the light plane (working) */
	xf hinv;                    /* highlight: 1 / period (1 / world length) */
	pl_nvec3 pull;              /* draft: unit pull direction, working space */
	pl_nvec3 light;             /* isophote: the first light's direction (working) */
	pl_vec3 light_pos;          /* isophote: its position when a point light */
	int light_point;
	int64_t draft;              /* draft: band limit, Q32.32 degrees */
	/* continuity */
	uint8_t *cls;               /* 4 per primitive (id - 1): class of each border */
	uint32_t nprims;
	pl_q16 line_px;
	ana_poly poly;              /* evaluation cache */
	/* lookup cache (per line) */
	uint32_t last_id;
	const pl_patch *last_patch;
	const pl_material *last_mat;
	/* legend */
	int legend;
	int32_t sc;                 /* glyph scale */
	int32_t py0, py1;           /* panel rows [py0, py1) */
	int32_t px0, px1;           /* panel columns */
	int32_t bar_y0, bar_y1, bar_x0, bar_x1, lab_y0;
	int32_t title_x;
	char title[ANA_TITLE];
	ana_label lab[ANA_TICKS];
	unsigned nlab;
};

/* The patch of primitive id (NULL for polygons and unknown ids), its material. */
const pl_patch *pl_ana_patch(pl_ana *a, const pl_scene *s, uint32_t id, const pl_material **mat);

/* Colour of map value t in [0, 65536] (Q16): sequential (viridis) or diverging
** (RdBu reversed), linear between the table entries. */
void pl_ana_map_seq(int32_t t, pl_c15 out[3]);
void pl_ana_map_div(int32_t t, pl_c15 out[3]);
/* The colour a value gets in the frame's map (for the pixels and the legend). */
void pl_ana_colour(const pl_ana *a, xf v, pl_c15 out[3]);

/* legend.c: lays out the legend (after the range is known). */
void pl_ana_legend_setup(pl_frame *fr, pl_ana *a);
/* Draws the legend's pixels of the current row into the colour line. */
void pl_ana_legend_row(pl_frame *fr, pl_ana *a);
/* Formats v with 3 significant digits ("-1.23", "0.0456", "1.2e5"). */
void pl_ana_format(xf v, char *buf, size_t n);

/* continuity.c: the border classes of every patch of the scene into a->cls
** (arena: kept 4 bytes a primitive, transiently 8 bytes a patch border). */
size_t pl_ana_cont_bytes(const pl_frame *fr);
int pl_ana_cont_init(pl_frame *fr, pl_ana *a);
/* The class of the border nearest to pixel (s, t) within the line width (0: none),
** from the evaluated point (order >= 1); w_q16 = -z_e of the point. */
int pl_ana_cont_pixel(const pl_frame *fr, const pl_ana *a, uint32_t id, const pl_patch_point *pt,
                      pl_q16 w_q16);

/* The patch at (s, t) (clamped) with its derivatives up to order 1 or 2, as
** pl_patch_eval(p, s, t, order, pt) gives them (Q16.16, rounded to nearest) but
** from the power form cached in a->poly (one conversion per change of patch), each
** output one rounded sum of exact products: half the instructions. */
void pl_ana_eval(pl_ana *a, const pl_patch *p, pl_q30 s, pl_q30 t, unsigned order,
                 pl_patch_point *pt);

/* The fundamental forms at an evaluated point (order >= 2) with unit normal n
** (working space, the sign the caller wants for L, M, N). D = EG - F^2 is formed
** as |Qs x Qt|^2 (no cancellation). */
typedef struct ana_ff { xf E, F, G, D, L, M, N; } ana_ff;
void pl_ana_forms(const pl_patch_point *pt, pl_nvec3 n, ana_ff *f);

/* atan2(y, x) in Q32.32 degrees, (-180, 180] (0 for (0, 0)); CORDIC, error below
** 1e-5 degrees. */
int64_t pl_ana_atan2(int64_t y, int64_t x);

#endif
