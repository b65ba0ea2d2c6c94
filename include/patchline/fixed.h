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

/* Integer to Q16.16 (exact for i in [-32768, 32767]; saturates beyond). A constant
** expression for constant i; i is evaluated more than once. */
#define PL_Q16(i) ((i) > 32767 ? PL_Q16_MAX : (i) < -32768 ? PL_Q16_MIN \
                                  : (pl_q16)((i) * PL_Q16_ONE))

/* Arithmetic shift right of a signed 64-bit value, rounding towards -inf
** (the one place the core shifts negative numbers right). n in [0, 63]. */
static inline int64_t pl_asr64(int64_t v, unsigned n)
{
	return v >= 0 ? (int64_t)((uint64_t)v >> n)
	              : -(int64_t)((((uint64_t)(-(v + 1))) >> n) + 1);
}

/* v / 2^n rounded to nearest (halves away from zero). n in [1, 62]; any v
** (INT64_MIN included). */
static inline int64_t pl_rshr64(int64_t v, unsigned n)
{
	uint64_t h = (uint64_t)1 << (n - 1);
	return v >= 0 ? (int64_t)(((uint64_t)v + h) >> n)
	              : -(int64_t)((((uint64_t)0 - (uint64_t)v) + h) >> n);
}

/* num / den rounded to nearest (halves away from zero), saturating to the int64
** range. den == 0 gives INT64_MAX, INT64_MIN (by the sign of num) or 0 for 0 / 0,
** and sets *ovf; so does INT64_MIN / -1. Any num, den. */
static inline int64_t pl_div64_round(int64_t num, int64_t den, int *ovf)
{
	uint64_t un = num < 0 ? (uint64_t)0 - (uint64_t)num : (uint64_t)num;
	uint64_t ud = den < 0 ? (uint64_t)0 - (uint64_t)den : (uint64_t)den;
	uint64_t q;
	int neg = (num < 0) != (den < 0);
	if (ud == 0) {
		if (ovf) *ovf = 1;
		return num > 0 ? INT64_MAX : num < 0 ? INT64_MIN : 0;
	}
	q = un / ud;
	if (un - q * ud >= ud - (un - q * ud))   /* remainder >= den / 2 */
		q++;
	if (q > (uint64_t)INT64_MAX + (unsigned)neg) {
		if (ovf) *ovf = 1;
		return neg ? INT64_MIN : INT64_MAX;
	}
	if (!neg)
		return (int64_t)q;
	return q > (uint64_t)INT64_MAX ? INT64_MIN : -(int64_t)q;
}

/* Saturates a 64-bit value to int32_t; sets *ovf when it clipped. */
static inline int32_t pl_sat32(int64_t v, int *ovf)
{
	if (v > INT32_MAX) { if (ovf) *ovf = 1; return INT32_MAX; }
	if (v < INT32_MIN) { if (ovf) *ovf = 1; return INT32_MIN; }
	return (int32_t)v;
}

/* round(sum of p[0..n) / 2^s) to nearest (halves away from zero), exact (no
** intermediate overflow or double rounding), saturated to int32 with *ovf set.
** Any p[i]; n in [0, 8]; s in [4, 58]. The dot products of the geometry code. */
static inline int32_t pl_sumshr_sat(const int64_t *p, int n, unsigned s, int *ovf)
{
	uint64_t mask = ((uint64_t)1 << s) - 1, lo = 0, rem;
	int64_t hi = 0;
	int i;
	for (i = 0; i < n; i++) {
		hi += pl_asr64(p[i], s);          /* |hi| <= 8 * 2^(63-s) */
		lo += (uint64_t)p[i] & mask;      /* < 8 * 2^s */
	}
	hi += (int64_t)(lo >> s);
	rem = lo & mask;
	/* the exact value is hi + rem / 2^s with 0 <= rem < 2^s */
	if (rem > (mask >> 1) + (hi < 0 ? 1u : 0u))
		hi++;
	return pl_sat32(hi, ovf);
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

/* a / b for Q16.16, rounded to nearest (halves away from zero), exact. b == 0 or
** a result out of range saturates (by the sign of a / b; 0 / 0 gives 0) and sets
** *ovf. */
pl_q16 pl_q16_div(pl_q16 a, pl_q16 b, int *ovf);

/* a / b as Q2.30 (the quotient of any two same-format values), rounded to nearest
** (halves away from zero), exact; saturates with *ovf set when a / b is outside
** [-2, 2) or b == 0 (0 / 0 gives 0). */
pl_q30 pl_q30_div(int32_t a, int32_t b, int *ovf);

/* floor(sqrt(v)) for any 64-bit unsigned v (exact). */
uint32_t pl_isqrt64(uint64_t v);

/* sqrt(a) for Q16.16, a >= 0, rounded to nearest (exact). Negative a gives 0 and
** sets *ovf. */
pl_q16 pl_q16_sqrt(pl_q16 a, int *ovf);

/* Normalises (x, y, z) (any common fixed format, any values, not all zero) into a
** Q2.30 unit vector, error at most 2 LSB per component (measured: 1.08), each
** component in [-2^30, 2^30]. Multiplies only (a chord-table estimate and two
** Newton steps of the reciprocal square root of the pre-shifted squared length,
** all 32 x 32 -> 64-bit products), no division. Returns 0, or -1 when the vector is zero (the output is then
** (0, 0, 0)). */
int pl_normalize_q30(int32_t x, int32_t y, int32_t z, pl_q30 out[3]);

/* The same for 64-bit components (any values), e.g. cross products of Q16
** vectors or interpolated normals. Components are first rounded to 32 significant
** bits relative to the largest, which adds at most 1/2 LSB. */
int pl_normalize64_q30(int64_t x, int64_t y, int64_t z, pl_q30 out[3]);

/* 1/sqrt(x) for x in Q2.30, x in [2^-2, 2): result Q2.30 in (0.707, 2], error at
** most 2 LSB (measured: 0.82), multiplies only (renormalising interpolated normals,
** whose squared length is near 1). x <= 2^-2 (zero and negative included) gives
** the largest value, PL_Q30 just below 2 (INT32_MAX). */
pl_q30 pl_q30_rsqrt(pl_q30 x);

/* sin and cos of an angle in Q16.16 degrees (any value; reduced exactly modulo
** 360), as Q2.30, error < 4e-9 (measured: 0.5 LSB = 4.7e-10, i.e. correctly
** rounded but for near-ties). Exact at multiples of 90 and at +-30 (sin) / +-60
** (cos); exactly periodic, sin odd and cos even, sin x == cos(90 - x), bit for
** bit. A 91-entry Q0.62 table (one per degree) and the angle-sum formula with
** Taylor series for the remaining fraction of a degree, all in Q0.62. */
void pl_sincos_deg(pl_q16 deg, pl_q30 *s, pl_q30 *c);

/* tan of an angle in Q16.16 degrees as Q16.16, rounded to nearest. Any angle
** (reduced exactly modulo 180); |tan| >= 32768 (within ~0.00175 degrees of
** +-90) saturates and sets *ovf, and so do odd multiples of 90 (to +max). */
pl_q16 pl_tan_deg(pl_q16 deg, int *ovf);

/* tan(deg / 2) as Q32.32: 0.5 LSB plus a relative error below 1e-11 (measured:
** 2e-13) over the whole range, small angles and angles near 90 included, for deg in Q16.16 degrees (any value; the
** half angle is reduced exactly modulo 180). An odd multiple of 180 (tan 90)
** gives INT64_MAX and sets *ovf; otherwise |result| < 2^55. Focal lengths:
** gluPerspective's f = cot(fovy / 2) = pl_tan_half_deg_q32(180 deg - fovy). */
int64_t pl_tan_half_deg_q32(pl_q16 deg, int *ovf);

/* x^n for x in Q2.30, n >= 0 (specular exponents), by repeated squaring. For
** |x| <= 1 the squarings run in Q0.62, so the result is rounded to nearest
** within 1 LSB for any n (no error growth with n). x^0 = 1 (0^0 included).
** For |x| > 1 it squares in Q2.30 and saturates to the Q2.30 range. */
pl_q30 pl_q30_pow(pl_q30 x, unsigned n);

#endif
