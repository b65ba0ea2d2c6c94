/* Fast evaluation of one bicubic patch per active patch of the scan-line methods
** (src/vis/psurf*.c): the power-basis form of the patch in screen-homogeneous
** coordinates, evaluated by Horner's rule in 32 x 32 -> 64-bit products.
**
** Screen-homogeneous coordinates: with eye-space (x_e, y_e, z_e), w = -z_e and the
** camera's focal length F and image centre (cx, cy) in pixels,
**   P = (Xh, Yh, W) = (F x_e + cx w, -F y_e + cy w, w),
** so the image point is (X, Y) = (Xh / W, Yh / W) and P is a linear image of the
** eye-space point: P = A e with A = [F 0 -cx; 0 -F -cy; 0 0 -1], det A = F^2 > 0.
** Hence the eye-space normal Q_s x Q_t = A^T (P_s x P_t) / F^2, and the image
** Jacobian det d(X, Y)/d(s, t) = det[P, P_s, P_t] / W^3 (the silhouette function).
**
** Invariants of pl_fpatch: |c| < 2^24 for every coefficient, so that every
** Horner intermediate and every derivative up to order 3 stays below 2^30 in
** magnitude (rows: sum |c_ij| j^k < 2^27; columns another factor <= 8); values
** are c * 2^sh in Q32 (pixels * working units for Xh, Yh; working units for W).
** When `collapsed` is set the edge s = 0 is one point: c[k][0][j] == 0 for j >= 1
** exactly, and R = P_t / s (a polynomial) is returned for the normal's exact limit
** (Coviak's patches: the teapot's lid knob and bottom).
*/
#ifndef PL_PATCH_FAST_H
#define PL_PATCH_FAST_H

#include "../core.h"

#define PL_FP_CBITS 24

/* Forced inlining for the per-pixel paths; left to the compiler under -Os. */
#if defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define PL_FINLINE static inline __attribute__((always_inline))
#else
#define PL_FINLINE static inline
#endif

typedef struct pl_fpatch {
	int32_t c[3][4][4];   /* [component Xh, Yh, W][power of s][power of t] */
	int32_t sh;           /* value in Q32 = c * 2^sh */
	int32_t collapsed;    /* 1: edge s = 0 collapsed to a point */
} pl_fpatch;

/* Derivative slots of pl_fpoint.d. */
enum {
	PL_FD_P = 0, PL_FD_S, PL_FD_T, PL_FD_SS, PL_FD_ST, PL_FD_TT,
	PL_FD_SSS, PL_FD_SST, PL_FD_STT, PL_FD_TTT, PL_FD_COUNT
};
/* Slots of pl_fpoint.r: R = P_t (or P_t / s on a collapsed patch) and its
** derivatives, so that P_s x R is the normal direction everywhere. */
enum { PL_FR_R = 0, PL_FR_S, PL_FR_T, PL_FR_SS, PL_FR_ST, PL_FR_TT, PL_FR_COUNT };

typedef struct pl_fpoint {
	int32_t d[PL_FD_COUNT][3];   /* partial derivatives, per unit parameter */
	int32_t r[PL_FR_COUNT][3];
} pl_fpoint;

/* Power-basis coefficients of the Bezier net b (P-space control points in Q32,
** b[i][j] with i along s), exact in 64 bits and rounded once by the shift that
** brings them under 2^24. |b| < 2^56. collapsed: see above (the caller knows). */
void pl_fpatch_from_bezier(pl_fpatch *f, const int64_t b[4][4][3], int collapsed);

/* P and its derivatives at (s, t) (Q2.30 in [0, 1]) up to total order `order`
** (1..3; d[0..3), d[0..6) or all), and R's family up to order - 1. Entries of
** higher order are left untouched. Each output is within a few units of the
** exact polynomial (truncated products). */
void pl_fpatch_eval(const pl_fpatch *f, pl_q30 s, pl_q30 t, unsigned order, pl_fpoint *o);

/* Value and first two derivatives of component k along edge e at u (Q2.30):
** e = 0: t = 0 (u = s), 1: s = 1 (u = t), 2: t = 1 (u = s), 3: s = 0 (u = t). The
** power coefficients of that edge cubic are in ec[k][0..4). */
void pl_fpatch_edge(const pl_fpatch *f, int e, int32_t ec[3][4]);

/* v(u) and v'(u) of a cubic with power coefficients q (|q| < 2^26). */
static inline void pl_fcubic_eval(const int32_t q[4], pl_q30 u, int32_t *v, int32_t *dv);

/* floor(v / 2^n) without branches (the same value as pl_asr64). GCC and clang
** define >> of a negative value as the arithmetic shift (GCC manual,
** "Integers implementation"): one instruction instead of five; other compilers
** get the portable form. */
static inline int64_t pl_fsar(int64_t v, unsigned n)
{
#if defined(__GNUC__)
	return v >> n;
#else
	uint64_t u = (uint64_t)v, m = (uint64_t)0 - (u >> 63);
	uint64_t r = ((u ^ m) >> n) ^ m;
	return r >> 63 ? -(int64_t)(~r) - 1 : (int64_t)r;
#endif
}

/* a * u / 2^30 for u in Q2.30, rounded to nearest (ties up); the caller keeps
** the result in int32 range. The floor is taken of the product biased by 2^62
** in unsigned arithmetic (a * u + 2^29 + 2^62 lies in [0, 2^63 + 2^29] for any
** int32 a, u), so no negative value is shifted: the same value as
** pl_fsar(a * u + 2^29, 30) in three instructions. */
static inline int32_t pl_fmul(int32_t a, int32_t u)
{
#if defined(__GNUC__)
	/* the arithmetic shift (see pl_fsar): the same value */
	return (int32_t)(((int64_t)a * u + ((int64_t)1 << 29)) >> 30);
#else
	uint64_t t = (uint64_t)((int64_t)a * u) + (((uint64_t)1 << 62) + ((uint64_t)1 << 29));
	return (int32_t)((int64_t)(t >> 30) - ((int64_t)1 << 32));
#endif
}

static inline void pl_fcubic_eval(const int32_t q[4], pl_q30 u, int32_t *v, int32_t *dv)
{
	int32_t a = pl_fmul(pl_fmul(pl_fmul(q[3], u) + q[2], u) + q[1], u) + q[0];
	int32_t d = pl_fmul(pl_fmul(3 * q[3], u) + 2 * q[2], u) + q[1];
	*v = a;
	*dv = d;
}

#endif
