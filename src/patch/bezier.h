/* Internal to src/patch: Bernstein weights in Q2.30 and 64-bit vector helpers.
**
** Invariants of pl_bern (after pl_bern_init):
**   b3[a] = B^3_a(s) >= 0 and b3[0] + .. + b3[3] == 2^30 exactly;
**   b2[a] = B^2_a(s) >= 0 and b2[0] + b2[1] + b2[2] == 2^30 exactly;
**   d1[a] = b2[a-1] - b2[a] (b2[-1] = b2[3] = 0) = B^3_a'(s) / 3, in [-2^30, 2^30],
**           so sum_a d1[a] c[a] == sum_a b2[a] (c[a+1] - c[a]) exactly (integers);
**   b1 = (2^30 - s, s).
** Exact partition of unity makes every evaluation affine-invariant to the rounding
** (a constant patch evaluates to exactly its constant, with exactly zero
** derivatives) and keeps convex sums bounded by their largest input, which is what
** the overflow bounds in cubic.c and patch.c rest on. The weights are computed
** from the smaller of s and 1 - s, so w(1 - s) is exactly w(s) reversed.
*/
#ifndef PL_PATCH_BEZIER_H
#define PL_PATCH_BEZIER_H

#include "../core.h"

/* Forced inlining for the per-pixel paths (order-specialised evaluation); left to
** the compiler when optimising for size (-Os firmware builds: one generic copy). */
#if defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define PL_PATCH_INLINE static inline __attribute__((always_inline))
#else
#define PL_PATCH_INLINE static inline
#endif

typedef struct pl_bern {
	int32_t b3[4];
	int32_t b2[3];
	int32_t d1[4];
	int32_t b1[2];
} pl_bern;

/* A parameter clamped to [0, 1] (Q2.30). */
static inline pl_q30 pl_bern_clamp(pl_q30 s)
{
	return s < 0 ? 0 : s > PL_Q30_ONE ? PL_Q30_ONE : s;
}

/* Q2.30 product of two values in [0, 1], rounded to nearest (no overflow). */
static inline int32_t pl_bern_mul(int32_t a, int32_t b)
{
	return (int32_t)(((uint64_t)(uint32_t)a * (uint32_t)b + (1u << 29)) >> 30);
}

/* Bernstein weights of degrees 1..3 at s (clamped to [0, 1]). Each weight is
** within 5 * 2^-30 of the exact value. */
static inline void pl_bern_init(pl_bern *w, pl_q30 s)
{
	int32_t x, y, xx, xy, c2[3], c3[4];
	int flip;
	s = pl_bern_clamp(s);
	flip = s > PL_Q30_ONE / 2;
	x = flip ? PL_Q30_ONE - s : s;        /* the smaller of s, 1 - s: x <= 1/2 */
	y = PL_Q30_ONE - x;
	xx = pl_bern_mul(x, x);
	xy = pl_bern_mul(x, y);
	/* weights of the polynomial in x; the largest (y^2, y^3 >= 1/8) takes the
	** rounding remainder, so it cannot go negative */
	c2[2] = xx;
	c2[1] = 2 * xy;
	c2[0] = PL_Q30_ONE - c2[1] - c2[2];
	c3[3] = pl_bern_mul(xx, x);
	c3[2] = 3 * pl_bern_mul(xx, y);
	c3[1] = 3 * pl_bern_mul(xy, y);
	c3[0] = PL_Q30_ONE - c3[1] - c3[2] - c3[3];
	if (flip) {
		w->b2[0] = c2[2]; w->b2[1] = c2[1]; w->b2[2] = c2[0];
		w->b3[0] = c3[3]; w->b3[1] = c3[2]; w->b3[2] = c3[1]; w->b3[3] = c3[0];
	} else {
		w->b2[0] = c2[0]; w->b2[1] = c2[1]; w->b2[2] = c2[2];
		w->b3[0] = c3[0]; w->b3[1] = c3[1]; w->b3[2] = c3[2]; w->b3[3] = c3[3];
	}
	w->d1[0] = -w->b2[0];
	w->d1[1] = w->b2[0] - w->b2[1];
	w->d1[2] = w->b2[1] - w->b2[2];
	w->d1[3] = w->b2[2];
	w->b1[0] = PL_Q30_ONE - s;
	w->b1[1] = s;
}

/* A vector with 64-bit components (sums of products of Q16 and Q30 values). */
typedef struct pl_v64 { int64_t x, y, z; } pl_v64;

static inline pl_v64 pl_v64_zero(void)
{
	pl_v64 r; r.x = 0; r.y = 0; r.z = 0; return r;
}

/* acc += w * p (w Q2.30 or any int32 weight). */
static inline void pl_v64_mac(pl_v64 *acc, int32_t w, pl_vec3 p)
{
	acc->x += (int64_t)w * p.x;
	acc->y += (int64_t)w * p.y;
	acc->z += (int64_t)w * p.z;
}

/* acc += w * v (the caller bounds the products). */
static inline void pl_v64_mac64(pl_v64 *acc, int64_t w, pl_v64 v)
{
	acc->x += w * v.x;
	acc->y += w * v.y;
	acc->z += w * v.z;
}

static inline pl_v64 pl_v64_of(pl_vec3 p)
{
	pl_v64 r; r.x = p.x; r.y = p.y; r.z = p.z; return r;
}

static inline pl_v64 pl_v64_sub(pl_v64 a, pl_v64 b)
{
	pl_v64 r; r.x = a.x - b.x; r.y = a.y - b.y; r.z = a.z - b.z; return r;
}

/* |v| as unsigned (v > INT64_MIN). */
static inline uint64_t pl_u64_abs(int64_t v)
{
	return v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
}

/* Bitwise OR of the component magnitudes: < 2^k exactly when every |c| < 2^k. */
static inline uint64_t pl_v64_mag(pl_v64 v)
{
	return pl_u64_abs(v.x) | pl_u64_abs(v.y) | pl_u64_abs(v.z);
}


/* v / 2^n rounded to nearest, componentwise; n = 0 leaves v. */
static inline pl_v64 pl_v64_rshr(pl_v64 v, unsigned n)
{
	if (n) {
		v.x = pl_rshr64(v.x, n);
		v.y = pl_rshr64(v.y, n);
		v.z = pl_rshr64(v.z, n);
	}
	return v;
}

/* Rounded quotient x / d for d > 0, halves away from zero (|x| < 2^62). */
static inline int64_t pl_div_round64(int64_t x, int64_t d)
{
	return x >= 0 ? (x + d / 2) / d : -((-x + d / 2) / d);
}

#endif
