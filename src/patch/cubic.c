/* Cubic curves: Hermite and Bezier forms (Coviak 1981, Appendix A).
**
** Bezier basis (eq. A.2): B0 = (1-s)^3, B1 = 3s(1-s)^2, B2 = 3s^2(1-s), B3 = s^3.
** Hermite basis (eq. A.1): F1 = 2s^3 - 3s^2 + 1, F2 = -2s^3 + 3s^2,
** F3 = s^3 - 2s^2 + s, F4 = s^3 - s^2, so Q = F1 p0 + F2 p1 + F3 d0 + F4 d1, and
** matching values and end slopes gives b0 = p0, b1 = p0 + d0/3, b2 = p1 - d1/3,
** b3 = p1 (the rows of [A] in eq. C.7).
**
** Derivatives use the forward-difference form (Farin): the k-th derivative of a
** degree-n Bezier curve is n!/(n-k)! sum_a B^(n-k)_a(s) D^k b_a, so every weight
** is a Bernstein value in [0, 1] and every sum is convex (bounded by its largest
** term). For any int32 control points: |D^k b| <= 2^(31+k); the Q2.30 sums stay
** below 2^63 (k = 2: |D^2 b| < 2^33 with weights summing to exactly 2^30).
*/
#include "bezier.h"

/* (3 a + e) / 3 rounded, saturated: a + e/3 without an intermediate rounding. */
static pl_q16 third_step(pl_q16 a, pl_q16 e)
{
	return pl_sat32(pl_div_round64(3 * (int64_t)a + e, 3), 0);
}

void pl_hermite_to_bezier(pl_vec3 p0, pl_vec3 p1, pl_vec3 d0, pl_vec3 d1, pl_vec3 b[4])
{
	b[0] = p0;
	b[1].x = third_step(p0.x, d0.x);
	b[1].y = third_step(p0.y, d0.y);
	b[1].z = third_step(p0.z, d0.z);
	b[2].x = third_step(p1.x, pl_sat32(-(int64_t)d1.x, 0));
	b[2].y = third_step(p1.y, pl_sat32(-(int64_t)d1.y, 0));
	b[2].z = third_step(p1.z, pl_sat32(-(int64_t)d1.z, 0));
	b[3] = p1;
}

static pl_q16 tangent3(pl_q16 from, pl_q16 to)
{
	return pl_sat32(3 * ((int64_t)to - from), 0);
}

void pl_bezier_to_hermite(const pl_vec3 b[4], pl_vec3 *p0, pl_vec3 *p1, pl_vec3 *d0, pl_vec3 *d1)
{
	pl_vec3 e0, e1;
	e0.x = tangent3(b[0].x, b[1].x);
	e0.y = tangent3(b[0].y, b[1].y);
	e0.z = tangent3(b[0].z, b[1].z);
	e1.x = tangent3(b[2].x, b[3].x);
	e1.y = tangent3(b[2].y, b[3].y);
	e1.z = tangent3(b[2].z, b[3].z);
	*p0 = b[0];
	*p1 = b[3];
	*d0 = e0;
	*d1 = e1;
}

/* k * v / 2^30 rounded (v a Q2.30-weighted sum, |v| < 2^63, k <= 6): rounds to
** Q(16+16) first so the factor cannot overflow, then once more. */
static int32_t scale_q30(int64_t v, int k)
{
	if (k == 1)
		return pl_sat32(pl_rshr64(v, 30), 0);
	return pl_sat32(pl_rshr64(pl_rshr64(v, 14) * k, 16), 0);
}

static pl_vec3 scale_v(pl_v64 v, int k)
{
	pl_vec3 r;
	r.x = scale_q30(v.x, k);
	r.y = scale_q30(v.y, k);
	r.z = scale_q30(v.z, k);
	return r;
}

void pl_cubic_eval(const pl_vec3 b[4], pl_q30 s, unsigned order, pl_vec3 *out)
{
	pl_bern w;
	pl_v64 acc, d2[2], d3;
	int a;
	pl_bern_init(&w, s);
	acc = pl_v64_zero();
	for (a = 0; a < 4; a++)
		pl_v64_mac(&acc, w.b3[a], b[a]);
	out[0] = scale_v(acc, 1);
	if (order < 1)
		return;
	acc = pl_v64_zero();
	for (a = 0; a < 4; a++)
		pl_v64_mac(&acc, w.d1[a], b[a]);
	out[1] = scale_v(acc, 3);
	if (order < 2)
		return;
	for (a = 0; a < 2; a++)
		d2[a] = pl_v64_sub(pl_v64_sub(pl_v64_of(b[a + 2]), pl_v64_of(b[a + 1])),
		                   pl_v64_sub(pl_v64_of(b[a + 1]), pl_v64_of(b[a])));
	acc = pl_v64_zero();
	pl_v64_mac64(&acc, w.b1[0], d2[0]);
	pl_v64_mac64(&acc, w.b1[1], d2[1]);
	out[2] = scale_v(acc, 6);
	if (order < 3)
		return;
	d3 = pl_v64_sub(d2[1], d2[0]);           /* |D^3 b| < 2^34 */
	out[3].x = pl_sat32(6 * d3.x, 0);
	out[3].y = pl_sat32(6 * d3.y, 0);
	out[3].z = pl_sat32(6 * d3.z, 0);
}

/* Rounded convex combination of the points b[0..n) with Q2.30 weights summing
** to 2^30 (exact in 64 bits, then one rounding). */
static pl_vec3 blend(const pl_vec3 *b, const int32_t *wt, int n)
{
	pl_v64 acc = pl_v64_zero();
	int a;
	for (a = 0; a < n; a++)
		pl_v64_mac(&acc, wt[a], b[a]);
	return scale_v(acc, 1);
}

/* De Casteljau at s in closed form: every new control point is one rounded
** Bernstein blend of the originals (no rounding accumulates through the levels),
** and the shared point left[3] == right[0] is computed once. */
void pl_cubic_split(const pl_vec3 b[4], pl_q30 s, pl_vec3 left[4], pl_vec3 right[4])
{
	pl_bern w;
	pl_vec3 in[4], mid;
	int a;
	for (a = 0; a < 4; a++)
		in[a] = b[a];                     /* left or right may alias b */
	pl_bern_init(&w, s);
	mid = blend(in, w.b3, 4);
	left[0] = in[0];
	left[1] = blend(in, w.b1, 2);
	left[2] = blend(in, w.b2, 3);
	right[1] = blend(in + 1, w.b2, 3);
	right[2] = blend(in + 2, w.b1, 2);
	right[3] = in[3];
	left[3] = mid;
	right[0] = mid;
}
