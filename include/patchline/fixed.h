/* Fixed-point arithmetic.
**
** Formats (all two's complement in int32_t):
**   pl_q16  Q16.16  coordinates in working space, screen positions in pixels;
**                   range [-32768, 32768), resolution 1/65536.
**   pl_q30  Q2.30   unit vectors, cosines, patch parameters s and t;
**                   range [-2, 2), resolution 2^-30.
** Products and quotients are formed in 64 bits. Every function below states its
** rounding; results that do not fit saturate to the format's range and, where the
** function takes an `int *ovf`, set *ovf = 1 (ovf may be NULL). Nothing here is
** undefined for any input: right shifts of negative values go through pl_asr64(),
** and no negative value is ever shifted left.
*/
#ifndef PATCHLINE_FIXED_H
#define PATCHLINE_FIXED_H

#include <stdint.h>

typedef int32_t pl_q16;
typedef int32_t pl_q30;

#define PL_Q16_ONE 65536
#define PL_Q30_ONE 1073741824
#define PL_Q16_MAX INT32_MAX
#define PL_Q16_MIN INT32_MIN

/* Integer to Q16.16 (exact for |i| < 32768; saturates beyond). */
#define PL_Q16(i) ((pl_q16)((i) * PL_Q16_ONE))

/* Arithmetic shift right of a signed 64-bit value, rounding towards -inf
** (the one place the core shifts negative numbers right). n in [0, 63]. */
static inline int64_t pl_asr64(int64_t v, unsigned n)
{
	return v >= 0 ? (int64_t)((uint64_t)v >> n)
	              : -(int64_t)((((uint64_t)(-(v + 1))) >> n) + 1);
}

/* v / 2^n rounded to nearest (halves away from zero). n in [1, 62]. */
static inline int64_t pl_rshr64(int64_t v, unsigned n)
{
	int64_t h = (int64_t)1 << (n - 1);
	return v >= 0 ? (int64_t)(((uint64_t)v + (uint64_t)h) >> n)
	              : -(int64_t)(((uint64_t)(-v) + (uint64_t)h) >> n);
}

/* Saturates a 64-bit value to int32_t; sets *ovf when it clipped. */
static inline int32_t pl_sat32(int64_t v, int *ovf)
{
	if (v > INT32_MAX) { if (ovf) *ovf = 1; return INT32_MAX; }
	if (v < INT32_MIN) { if (ovf) *ovf = 1; return INT32_MIN; }
	return (int32_t)v;
}

/* a + b, saturating. */
static inline int32_t pl_add_sat(int32_t a, int32_t b, int *ovf)
{
	return pl_sat32((int64_t)a + b, ovf);
}

/* a * b for Q16.16, rounded to nearest, saturating. */
static inline pl_q16 pl_q16_mul(pl_q16 a, pl_q16 b, int *ovf)
{
	return pl_sat32(pl_rshr64((int64_t)a * b, 16), ovf);
}

/* a * b where b is Q2.30 (a scale in [-2, 2)); result in a's format, rounded. */
static inline int32_t pl_mul_q30(int32_t a, pl_q30 b)
{
	/* |a*b| < 2^31 * 2^31 / 2^30 = 2^32 could exceed int32 only when |b| > 1. */
	return pl_sat32(pl_rshr64((int64_t)a * b, 30), 0);
}

/* a * b for Q2.30, rounded to nearest, saturating. */
static inline pl_q30 pl_q30_mul(pl_q30 a, pl_q30 b)
{
	return pl_sat32(pl_rshr64((int64_t)a * b, 30), 0);
}

/* a / b for Q16.16, rounded to nearest. b == 0 or a result out of range
** saturates (sign of a*b) and sets *ovf. */
pl_q16 pl_q16_div(pl_q16 a, pl_q16 b, int *ovf);

/* a / b as Q2.30 (the quotient of any two same-format values), rounded to nearest,
** saturating with *ovf set when |a/b| >= 2 or b == 0. */
pl_q30 pl_q30_div(int32_t a, int32_t b, int *ovf);

/* floor(sqrt(v)) for any 64-bit unsigned v (exact). */
uint32_t pl_isqrt64(uint64_t v);

/* sqrt(a) for Q16.16, a >= 0, rounded to nearest (negative a gives 0, *ovf set). */
pl_q16 pl_q16_sqrt(pl_q16 a, int *ovf);

/* Normalises (x, y, z) (any common fixed format, not all zero) into a Q2.30 unit
** vector, error at most 2 LSB per component. Returns 0, or -1 when the vector is
** zero (the output is then (0, 0, 0)). */
int pl_normalize_q30(int32_t x, int32_t y, int32_t z, pl_q30 out[3]);

/* The same for 64-bit components (|c| < 2^62), e.g. cross products of Q16 vectors. */
int pl_normalize64_q30(int64_t x, int64_t y, int64_t z, pl_q30 out[3]);

/* 1/sqrt(x) for x in Q2.30, x in [2^-2, 2): result Q2.30, error at most 2 LSB
** (renormalising interpolated normals, whose squared length is near 1). x outside
** that range saturates: x <= 2^-2 gives the largest value (~2). */
pl_q30 pl_q30_rsqrt(pl_q30 x);

/* sin and cos of an angle in Q16.16 degrees (any value; reduced exactly modulo 360),
** as Q2.30, error < 4e-9 (about 4 LSB). */
void pl_sincos_deg(pl_q16 deg, pl_q30 *s, pl_q30 *c);

/* tan of an angle in Q16.16 degrees in (-90, 90) as Q16.16, rounded; saturates
** near +-90 and sets *ovf. */
pl_q16 pl_tan_deg(pl_q16 deg, int *ovf);

/* x^n for x in Q2.30 with |x| <= 1, n >= 0 (specular exponents), by repeated
** squaring with rounding at each step; error below n * 2^-30 relative ... in
** practice < 8 LSB for n <= 1024. x^0 = 1. */
pl_q30 pl_q30_pow(pl_q30 x, unsigned n);

#endif
