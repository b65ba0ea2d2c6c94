/* Cubic curves and bicubic patches (Coviak 1981, Appendices A-C).
**
** A Bezier patch is 16 control points b[i][j] (Q16.16, working space): i runs along
** s, j along t, in the order of a .bpt file (four rows of four points; row i, column
** j), so Q(s,t) = sum_ij B_i(s) B_j(t) b[i][j] = {FB(s)} [B] {FB(t)}^T (eq. B.2).
** A Coons patch is the 4x4 matrix [P] of eq. B.1 per coordinate: rows Q(0,.),
** Q(1,.), dQ/ds(0,.), dQ/ds(1,.); columns the same in t (corner points, t-tangents,
** s-tangents, twists). The scene keeps patches in Bezier form; Coons input is
** converted on load with pl_patch_from_coons().
**
** Parameters s, t are Q2.30 in [0, 1]; values outside are clamped to [0, 1].
** Derivatives are with respect to the parameters, in Q16.16 working units per unit
** parameter. Everything is integer arithmetic with 64-bit intermediates; no input
** gives undefined behaviour (results that do not fit saturate).
**
** Accuracy (measured by tests/test_patch.c against double precision on random and
** teapot patches): values within 0.51 LSB of the exact result, first derivatives
** within 0.6 LSB, second and third within 0.75 LSB for control points within +-16
** units (1.3 LSB within +-64). Beyond about +-32 units (third derivatives) or
** +-128 (first) the evaluator shifts its intermediate values to keep 64-bit
** headroom and the error grows in proportion (any int32 input is still safe).
** Normals: see pl_patch_normal().
*/
#ifndef PATCHLINE_PATCH_H
#define PATCHLINE_PATCH_H

#include "geom.h"

typedef struct pl_patch { pl_vec3 b[4][4]; } pl_patch;  /* Bezier control points */
typedef struct pl_coons { pl_vec3 p[4][4]; } pl_coons;  /* Coons [P] (eq. B.1) */

/* --- cubic curves (Appendix A) --- */

/* Bezier control points of the Hermite cubic with end points p0, p1 and end
** tangents d0, d1 (b0 = p0, b1 = p0 + d0/3, b2 = p1 - d1/3, b3 = p1), each rounded
** to nearest once, saturating. */
void pl_hermite_to_bezier(pl_vec3 p0, pl_vec3 p1, pl_vec3 d0, pl_vec3 d1, pl_vec3 b[4]);
/* The inverse: end points and tangents (d0 = 3(b1 - b0), d1 = 3(b3 - b2)), exact
** (saturating). Bezier -> Hermite -> Bezier is exact; Hermite -> Bezier -> Hermite
** moves tangents by at most 1 LSB. */
void pl_bezier_to_hermite(const pl_vec3 b[4], pl_vec3 *p0, pl_vec3 *p1, pl_vec3 *d0, pl_vec3 *d1);

/* Value and derivatives of the Bezier cubic b at s (clamped to [0, 1]):
** out[k] = d^k Q / ds^k, k = 0..order (order > 3 is taken as 3; the rest of out is
** left untouched). Exact 64-bit sums rounded once to nearest (error <= 0.53 LSB
** measured), saturating; for any int32 input. */
void pl_cubic_eval(const pl_vec3 b[4], pl_q30 s, unsigned order, pl_vec3 *out);

/* Splits the cubic at s (de Casteljau): left covers [0, s], right [s, 1]. Each new
** point is one rounded Bernstein blend of b (<= 0.5 LSB), left[3] == right[0]
** exactly; left or right may be b itself. */
void pl_cubic_split(const pl_vec3 b[4], pl_q30 s, pl_vec3 left[4], pl_vec3 right[4]);

/* --- bicubic patches (Appendices B, C) --- */

/* A surface point with its partial derivatives. d[i][j] = d^(i+j) Q / ds^i dt^j;
** only entries with i + j <= order are computed (the rest are left untouched).
** s, t (clamped) and order record where and how far the point was evaluated;
** pl_patch_point_normal() reads them (set them when filling d by hand). */
typedef struct pl_patch_point {
	pl_vec3 d[4][4];
	pl_q30 s, t;
	unsigned order;
} pl_patch_point;

/* Evaluates the patch at (s, t) up to the given total derivative order (0..3,
** larger is taken as 3; 2 for curvature, 3 for eq. 6.2's fifth-order blending).
** Each output is rounded to nearest and saturated. */
void pl_patch_eval(const pl_patch *p, pl_q30 s, pl_q30 t, unsigned order, pl_patch_point *out);

/* Unit surface normal at (s, t): the direction of dQ/ds x dQ/dt as is (Newell's
** teapot patches make it point inwards; callers turn normals towards the viewer).
** The tangents are formed in 64 bits with about 30 significant bits each, so the
** direction is accurate (~2^-28) even where they are tiny. Where the cross product
** vanishes the continuous limit is returned, with the orientation of dQ/ds x dQ/dt
** just inside the patch:
**  - an edge collapsed to one point (a whole row or column of control points
**    equal, as at the teapot's lid knob and bottom): there dQ/dt = s W (row 0)
**    and the normal is dQ/ds x W, evaluated exactly (the factor s is divided out
**    of the Bernstein sum), so points at and near the edge are equally precise;
**  - any other singular point: the first non-vanishing term of the Taylor
**    expansion of dQ/ds x dQ/dt along the parameter direction towards the patch
**    centre (second, then third derivatives; L'Hopital).
** Returns 0, or -1 only for a patch that is degenerate everywhere around (s, t)
** (a point or a curve); n is then (0, 0, 0). */
int pl_patch_normal(const pl_patch *p, pl_q30 s, pl_q30 t, pl_nvec3 *n);

/* The same from an evaluated point (order >= 1, and >= 2 for the degenerate limit,
** 3 for second-order singular points). Cheaper but only as precise as the Q16.16
** derivatives: where |dQ/ds x dQ/dt| is within 2^10 of its rounding noise (tangents
** of a few LSB, i.e. within ~2^-11 in parameter of a collapsed edge) and the Taylor
** term predicts a degenerate place nearby, it returns that limit; the error in
** that band is up to ~2e-3 rad (1.5e-3 measured on the teapot), exact limit at the
** edge itself. Use pl_patch_normal() where that matters. */
int pl_patch_point_normal(const pl_patch_point *pt, pl_nvec3 *n);

/* Coons [P] to Bezier [B] (eq. C.7, B = [A][P][A]^T) and back (eq. C.8). The first
** is formed exactly (9 B in 64 bits) and rounded once, error <= 0.5 LSB; the second
** is exact (integer [A]^-1), saturating. Bezier -> Coons -> Bezier is exact; Coons ->
** Bezier -> Coons changes tangents by <= 1 LSB and twists by <= 13 LSB (exact when
** tangents are multiples of 3 LSB and twists of 9 LSB). */
void pl_patch_from_coons(const pl_coons *c, pl_patch *b);
void pl_patch_to_coons(const pl_patch *b, pl_coons *c);

/* De Casteljau subdivision along s (at s0) or along t (at t0): lo covers [0, s0],
** hi [s0, 1]. Each new control point is one rounded Bernstein blend of the
** originals (error <= 0.5 LSB + 2^-25 relative); the shared border is computed once
** and is identical in lo and hi. p may alias lo or hi. */
void pl_patch_split_s(const pl_patch *p, pl_q30 s0, pl_patch *lo, pl_patch *hi);
void pl_patch_split_t(const pl_patch *p, pl_q30 t0, pl_patch *lo, pl_patch *hi);
/* Split at 1/2 in both directions: q[0] = [0,.5]x[0,.5], q[1] = [.5,1]x[0,.5],
** q[2] = [0,.5]x[.5,1], q[3] = [.5,1]x[.5,1] (s first). Exact halving: every
** point is an exact integer combination / 64, rounded once (<= 0.5 LSB), so shared
** borders of the pieces are identical. */
void pl_patch_split4(const pl_patch *p, pl_patch q[4]);

/* Axis-aligned bounds of the convex hull of the control points (contains the patch). */
void pl_patch_bounds(const pl_patch *p, pl_vec3 *lo, pl_vec3 *hi);

#endif
