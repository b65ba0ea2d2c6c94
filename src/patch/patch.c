/* Bicubic Bezier and Coons patches (Coviak 1981, Appendices B and C).
**
** Evaluation (pl_patch_eval) is a tensor sum in two passes: along t per row, then
** along s. Derivatives use the forward-difference form, so every weight is a
** Bernstein value in [0, 1] (see bezier.h):
**   d^(i+j)Q/ds^i dt^j = K_i K_j sum_a B^(3-i)_a(s) D_s^i [ sum_b B^(3-j)_b(t) D_t^j b[a][b] ],
** K = 1, 3, 6, 6. Pass 1 is exact in 64 bits for any int32 control points (Q2.30
** weights summing to exactly 2^30; |D_t^2 b| < 2^33). Its results are rounded to
** Q16 + XF bits before pass 2, so that pass 2 (another Q2.30 weight, up to 3 more
** differences, int32 x int32 products) stays below 2^62; the bound is checked on the
** pass-1 results and, for patches whose coordinates are too large for that (beyond
** about +-32 units for third derivatives, +-128 for first derivatives), pass 1 is
** rounded by `sh` more bits and the precision drops by that factor. Every output
** is rounded once more (or twice when K > 1, the first at 2^-16 LSB) and saturated.
**
** Normals (pl_patch_normal) use the same sums without the intermediate rounding to
** a fixed format: each tangent keeps ~30 significant bits however small it is, and
** at an edge collapsed to a point the vanishing factor is divided out of the
** Bernstein sum exactly (see across_weights). Other singular points fall back to
** the Taylor expansion of the cross product (normal_taylor).
*/
#include "bezier.h"

/* Fraction bits beyond Q16 kept between the passes. With |pass-1 result| bounded
** as below, pass 2 stays under 2^62; the rounding at this point costs at most
** K_i K_j 2^i 2^-(XF+1) LSB (0.28 LSB for d[2][1]). */
#define XF 7

/* One output: the pass-2 sum S (Q(46 + XF - sh), |S| <= 2^62) times k, to Q16. */
PL_PATCH_INLINE int32_t finish(int64_t acc, int k, unsigned sh)
{
	if (k == 1)
		return pl_sat32(pl_rshr64(acc, 30 + XF - sh), 0);
	return pl_sat32(pl_rshr64(pl_rshr64(acc, 14) * k, 16 + XF - sh), 0);
}

/* Pass 2 for one coordinate of one column: the s-derivative i of c[0..3]
** (|c| <= 2^(31 - i)), times k = K_i K_j, to Q16. */
PL_PATCH_INLINE int32_t pass2(const pl_bern *ws, const int32_t c[4], unsigned i, int k, unsigned sh)
{
	int64_t acc, d2a, d2b;
	if (i == 0)
		return finish((int64_t)ws->b3[0] * c[0] + (int64_t)ws->b3[1] * c[1] +
		              (int64_t)ws->b3[2] * c[2] + (int64_t)ws->b3[3] * c[3], k, sh);
	if (i == 1)
		return finish((int64_t)ws->d1[0] * c[0] + (int64_t)ws->d1[1] * c[1] +
		              (int64_t)ws->d1[2] * c[2] + (int64_t)ws->d1[3] * c[3], k, sh);
	d2a = (int64_t)c[2] - 2 * (int64_t)c[1] + c[0];
	d2b = (int64_t)c[3] - 2 * (int64_t)c[2] + c[1];
	if (i == 2)
		return finish(ws->b1[0] * d2a + ws->b1[1] * d2b, k, sh);
	/* i = 3 (then j = 0, k = 6): Q(16 + XF - sh), no weight */
	acc = 6 * (d2b - d2a);
	if (sh < XF)
		acc = pl_rshr64(acc, XF - sh);
	else if (sh > XF)
		acc *= (int64_t)1 << (sh - XF);
	return pl_sat32(acc, 0);
}

PL_PATCH_INLINE void out3(const pl_bern *ws, int32_t q[3][4], unsigned i, int k, unsigned sh,
                          pl_vec3 *o)
{
	o->x = pass2(ws, q[0], i, k, sh);
	o->y = pass2(ws, q[1], i, k, sh);
	o->z = pass2(ws, q[2], i, k, sh);
}

/* sum_b w[b] row[b], exact (|w| <= 2^30, sum |w| <= 2^31: |result| <= 2^62). */
PL_PATCH_INLINE pl_v64 dot4(const int32_t w[4], const pl_vec3 row[4])
{
	pl_v64 r;
	r.x = (int64_t)w[0] * row[0].x + (int64_t)w[1] * row[1].x + (int64_t)w[2] * row[2].x + (int64_t)w[3] * row[3].x;
	r.y = (int64_t)w[0] * row[0].y + (int64_t)w[1] * row[1].y + (int64_t)w[2] * row[2].y + (int64_t)w[3] * row[3].y;
	r.z = (int64_t)w[0] * row[0].z + (int64_t)w[1] * row[1].z + (int64_t)w[2] * row[2].z + (int64_t)w[3] * row[3].z;
	return r;
}

PL_PATCH_INLINE void eval_order(const pl_patch *p, const pl_bern *ws, const pl_bern *wt,
                                const unsigned order, pl_patch_point *out)
{
	pl_v64 r[4][4];
	int32_t q[4][3][4];               /* [j][coordinate][row]: pass 1 rounded, Q(16 + XF - sh) */
	uint64_t m[4] = { 0, 0, 0, 0 };
	unsigned sh = 0, a, j;

	/* pass 1, along t: r[a][j] = sum_b B^(3-j)_b(t) D_t^j b[a][b], Q16+30 for
	** j < 3 (|r| < 2^63), Q16 for j = 3 (|r| < 2^34) */
	for (a = 0; a < 4; a++) {
		const pl_vec3 *row = p->b[a];
		r[a][0] = dot4(wt->b3, row);
		m[0] |= pl_v64_mag(r[a][0]);
		if (order >= 1) {
			r[a][1] = dot4(wt->d1, row);
			m[1] |= pl_v64_mag(r[a][1]);
		}
		if (order >= 2) {
			pl_v64 e0 = pl_v64_sub(pl_v64_of(row[1]), pl_v64_of(row[0]));
			pl_v64 e1 = pl_v64_sub(pl_v64_of(row[2]), pl_v64_of(row[1]));
			pl_v64 e2 = pl_v64_sub(pl_v64_of(row[3]), pl_v64_of(row[2]));
			pl_v64 d2a = pl_v64_sub(e1, e0), d2b = pl_v64_sub(e2, e1), acc = pl_v64_zero();
			pl_v64_mac64(&acc, wt->b1[0], d2a);
			pl_v64_mac64(&acc, wt->b1[1], d2b);
			r[a][2] = acc;
			m[2] |= pl_v64_mag(acc);
			if (order >= 3) {
				r[a][3] = pl_v64_sub(d2b, d2a);
				m[3] |= pl_v64_mag(r[a][3]);
			}
		}
	}

	/* headroom: with imax = order - j differences still to take in s, pass 2
	** needs |q| <= 2^(31 - imax) (int32, and |sum| <= 2^62), i.e.
	** |r| < 2^(54 - imax + sh) (Q16+30) or |r| < 2^(24 - imax + sh) (j = 3, Q16) */
	for (j = 0; j <= order; j++) {
		unsigned lim = (j < 3 ? 54u : 24u) - (order - j);
		if (m[j] >> lim) {           /* rare: coordinates beyond about +-32 units */
			unsigned n = pl_bitlen64(m[j]);
			if (n - lim > sh)
				sh = n - lim;
		}
	}
	/* now sh <= 12 */
	for (a = 0; a < 4; a++) {
		for (j = 0; j <= order; j++) {
			pl_v64 v = r[a][j];
			if (j < 3) {
				v = pl_v64_rshr(v, 30 - XF + sh);
			} else if (sh <= XF) {
				int64_t f = (int64_t)1 << (XF - sh);
				v.x *= f; v.y *= f; v.z *= f;
			} else {
				v = pl_v64_rshr(v, sh - XF);
			}
			/* |v| <= 2^31; the saturation only moves a rounded +2^31 (imax = 0)
			** by 2^-XF LSB */
			q[j][0][a] = pl_sat32(v.x, 0);
			q[j][1][a] = pl_sat32(v.y, 0);
			q[j][2][a] = pl_sat32(v.z, 0);
		}
	}

	/* pass 2, along s: d[i][j] from column j, K_i K_j */
	out3(ws, q[0], 0, 1, sh, &out->d[0][0]);
	if (order >= 1) {
		out3(ws, q[0], 1, 3, sh, &out->d[1][0]);
		out3(ws, q[1], 0, 3, sh, &out->d[0][1]);
	}
	if (order >= 2) {
		out3(ws, q[0], 2, 6, sh, &out->d[2][0]);
		out3(ws, q[1], 1, 9, sh, &out->d[1][1]);
		out3(ws, q[2], 0, 6, sh, &out->d[0][2]);
	}
	if (order >= 3) {
		out3(ws, q[0], 3, 6, sh, &out->d[3][0]);
		out3(ws, q[1], 2, 18, sh, &out->d[2][1]);
		out3(ws, q[2], 1, 18, sh, &out->d[1][2]);
		out3(ws, q[3], 0, 6, sh, &out->d[0][3]);
	}
}

void pl_patch_eval(const pl_patch *p, pl_q30 s, pl_q30 t, unsigned order, pl_patch_point *out)
{
	pl_bern ws, wt;
	s = pl_bern_clamp(s);
	t = pl_bern_clamp(t);
	pl_bern_init(&ws, s);
	pl_bern_init(&wt, t);
	out->s = s;
	out->t = t;
	/* one copy per order, so that the loops unroll and the tests fold */
	switch (order) {
	case 0: eval_order(p, &ws, &wt, 0, out); break;
	case 1: eval_order(p, &ws, &wt, 1, out); break;
	case 2: eval_order(p, &ws, &wt, 2, out); break;
	default: order = 3; eval_order(p, &ws, &wt, 3, out); break;
	}
	out->order = order;
}

/* ---- normals ------------------------------------------------------------------ */

static pl_v64 cross64(pl_v64 a, pl_v64 b)
{
	pl_v64 r;
	r.x = a.y * b.z - a.z * b.y;
	r.y = a.z * b.x - a.x * b.z;
	r.z = a.x * b.y - a.y * b.x;
	return r;
}

static pl_v64 add64(pl_v64 a, pl_v64 b)
{
	pl_v64 r; r.x = a.x + b.x; r.y = a.y + b.y; r.z = a.z + b.z; return r;
}

/* Largest component magnitude (v > INT64_MIN componentwise). */
static uint64_t max64(pl_v64 v)
{
	uint64_t a = pl_u64_abs(v.x), b = pl_u64_abs(v.y), c = pl_u64_abs(v.z);
	if (b > a) a = b;
	return c > a ? c : a;
}

/* Rounds v right until every component has at most `bits` bits. */
static pl_v64 fit64(pl_v64 v, unsigned bits)
{
	unsigned n = pl_bitlen64(pl_v64_mag(v));
	return n > bits ? pl_v64_rshr(v, n - bits) : v;
}

static int unit64(pl_v64 v, pl_nvec3 *n)
{
	pl_q30 u[3];
	int rc = pl_normalize64_q30(v.x, v.y, v.z, u);
	n->x = u[0];
	n->y = u[1];
	n->z = u[2];
	return rc ? -1 : 0;
}

static void set_zero(pl_nvec3 *n)
{
	n->x = 0;
	n->y = 0;
	n->z = 0;
}

/* a x b of two vectors of any size, |components| <= 2^61 (inputs fitted to 30 bits). */
static pl_v64 cross_fit(pl_v64 a, pl_v64 b)
{
	return cross64(fit64(a, 30), fit64(b, 30));
}

/* Normal from evaluated derivatives by the Taylor expansion of N = Qs x Qt along
** the parameter direction (du, dv) pointing from (s, t) into the patch (towards its
** centre): with Qs(h) = A0 + h A1 + h^2/2 A2 and Qt(h) = B0 + h B1 + h^2/2 B2,
**   N(h) = A0 x B0 + h (A1 x B0 + A0 x B1)
**        + h^2/2 (2 A1 x B1 + A2 x B0 + A0 x B2) + O(h^3),
** A1 = du Qss + dv Qst, B1 = du Qst + dv Qtt, A2 = du^2 Qsss + 2 du dv Qsst + dv^2 Qstt,
** B2 = du^2 Qsst + 2 du dv Qstt + dv^2 Qttt. Where the leading term vanishes the next
** one gives the direction of the limit (L'Hopital), with the orientation of Qs x Qt
** just inside. force: N0 is known to be degenerate. Returns 0 or -1. */
static int normal_taylor(const pl_patch_point *pt, int force, pl_nvec3 *n)
{
	unsigned order = pt->order > 3 ? 3 : pt->order, c, k;
	pl_v64 a0 = pl_v64_of(pt->d[1][0]), b0 = pl_v64_of(pt->d[0][1]), n0;
	int64_t du, dv;
	uint64_t m;

	if (order < 1) {
		set_zero(n);
		return -1;
	}
	n0 = cross_fit(a0, b0);
	if (!force) {
		/* N0's error is about (|Qs| + |Qt|) LSB^2: usable when 2^10 times that */
		uint64_t noise = (max64(a0) + max64(b0)) << 10;
		if (pl_bitlen64(pl_v64_mag(a0) | pl_v64_mag(b0)) > 30)
			noise = 0;                 /* fitted: the noise is negligible */
		if (max64(n0) > noise)
			return unit64(n0, n);
	}
	if (order < 2)
		return max64(n0) ? unit64(n0, n) : (set_zero(n), -1);

	/* direction into the patch, reduced to |du|, |dv| <= 16 */
	du = (int64_t)(PL_Q30_ONE / 2) - pt->s;
	dv = (int64_t)(PL_Q30_ONE / 2) - pt->t;
	k = pl_bitlen64(pl_u64_abs(du) | pl_u64_abs(dv));
	if (k > 4) {
		du = pl_rshr64(du, k - 4);
		dv = pl_rshr64(dv, k - 4);
	}
	if (du == 0 && dv == 0)
		du = 16;

	{
		/* all derivatives with one common shift c so that |d| < 2^23 */
		pl_v64 d[4][4], a1, b1, n1;
		unsigned i, j;
		uint64_t noise;
		m = 0;
		for (i = 0; i <= order; i++)
			for (j = 0; i + j <= order; j++) {
				d[i][j] = pl_v64_of(pt->d[i][j]);
				if (i + j)
					m |= pl_v64_mag(d[i][j]);
			}
		c = pl_bitlen64(m) > 23 ? pl_bitlen64(m) - 23 : 0;
		for (i = 0; i <= order; i++)
			for (j = 0; i + j <= order; j++)
				d[i][j] = pl_v64_rshr(d[i][j], c);
		a0 = d[1][0];
		b0 = d[0][1];
		a1 = pl_v64_zero(); pl_v64_mac64(&a1, du, d[2][0]); pl_v64_mac64(&a1, dv, d[1][1]);
		b1 = pl_v64_zero(); pl_v64_mac64(&b1, du, d[1][1]); pl_v64_mac64(&b1, dv, d[0][2]);
		n1 = add64(cross64(a1, b0), cross64(a0, b1));          /* |n1| < 2^53 */
		/* n1 from Q16 derivatives: error about 16 LSB * (sum of sizes) */
		noise = ((max64(a0) + max64(a1) + max64(b0) + max64(b1)) << 6) >> c;
		if (!force && max64(n0)) {
			/* N0 is noisy but not zero: prefer the limit only close to the
			** degenerate place, where |N0| < |N1| / 64 per unit parameter */
			unsigned sc = 2 * c;
			uint64_t n0s = sc >= 64 ? 0 : max64(n0) >> sc;
			if (n0s >= (max64(n1) >> 10) || max64(n1) <= noise)
				return unit64(n0, n);
		}
		if (max64(n1) > noise)
			return unit64(n1, n);
		if (order >= 3) {
			pl_v64 a2 = pl_v64_zero(), b2 = pl_v64_zero(), n2;
			int64_t uu = du * du, uv = 2 * du * dv, vv = dv * dv;
			pl_v64_mac64(&a2, uu, d[3][0]); pl_v64_mac64(&a2, uv, d[2][1]); pl_v64_mac64(&a2, vv, d[1][2]);
			pl_v64_mac64(&b2, uu, d[2][1]); pl_v64_mac64(&b2, uv, d[1][2]); pl_v64_mac64(&b2, vv, d[0][3]);
			n2 = cross64(a1, b1);
			n2 = add64(add64(n2, n2), add64(cross64(a2, b0), cross64(a0, b2)));  /* < 2^59 */
			noise = ((max64(a0) + max64(a1) + max64(a2) + max64(b0) + max64(b1) + max64(b2)) << 10) >> c;
			if (max64(n2) > noise)
				return unit64(n2, n);
		}
		if (!force && max64(n1))
			return unit64(n1, n);
	}
	if (!force && max64(n0))
		return unit64(n0, n);
	set_zero(n);
	return -1;
}

int pl_patch_point_normal(const pl_patch_point *pt, pl_nvec3 *n)
{
	return normal_taylor(pt, 0, n);
}

static int same_point(pl_vec3 a, pl_vec3 b)
{
	return a.x == b.x && a.y == b.y && a.z == b.z;
}

/* Edges of the patch collapsed to one point: 1 row 0 (s = 0), 2 row 3 (s = 1),
** 4 column 0 (t = 0), 8 column 3 (t = 1). */
static unsigned collapsed(const pl_patch *p)
{
	unsigned f = 0, k;
	int r0 = 1, r3 = 1, c0 = 1, c3 = 1;
	for (k = 1; k < 4; k++) {
		r0 &= same_point(p->b[0][k], p->b[0][0]);
		r3 &= same_point(p->b[3][k], p->b[3][0]);
		c0 &= same_point(p->b[k][0], p->b[0][0]);
		c3 &= same_point(p->b[k][3], p->b[0][3]);
	}
	if (r0) f |= 1;
	if (r3) f |= 2;
	if (c0) f |= 4;
	if (c3) f |= 8;
	return f;
}

/* The cubic weights across the tangent, divided by x (lo: the end x = 0 is
** collapsed), by 1 - x (hi), or by both, and scaled by 2 or 3: only the direction
** of the result matters. All >= 0, sum <= 6 * 2^30. If a polynomial
** f(x) = sum_a B_a(x) c_a has c_0 = 0 then f(x) / x = sum_{a>=1} (B_a(x) / x) c_a with
** B_1/x = 3(1-x)^2, B_2/x = 3x(1-x), B_3/x = x^2, exact down to x = 0. */
static void across_weights(const pl_bern *w, int lo, int hi, int64_t out[4])
{
	if (lo && hi) {
		out[0] = 0; out[1] = 3 * (int64_t)w->b1[0]; out[2] = 3 * (int64_t)w->b1[1]; out[3] = 0;
	} else if (lo) {
		out[0] = 0; out[1] = 6 * (int64_t)w->b2[0]; out[2] = 3 * (int64_t)w->b2[1]; out[3] = 2 * (int64_t)w->b2[2];
	} else if (hi) {
		out[0] = 2 * (int64_t)w->b2[0]; out[1] = 3 * (int64_t)w->b2[1]; out[2] = 6 * (int64_t)w->b2[2]; out[3] = 0;
	} else {
		int a;
		for (a = 0; a < 4; a++)
			out[a] = w->b3[a];
	}
}

/* A tangent (up to a positive factor) in 64 bits: sum_a across[a] R_a with
** R_a = sum_k along[k] P(a, k), P(a, k) = b[a][k] (dQ/dt) or b[k][a] (dQ/ds,
** transposed). `along` are d1 weights (exact differences, |R| <= 2^62); R is
** rounded to 30 bits before the second sum (< 2^63 with sum(across) <= 6 * 2^30),
** which keeps 30 significant bits of the largest R. */
PL_PATCH_INLINE pl_v64 tangent(const pl_patch *p, const int transposed, const int32_t along[4],
                               const int64_t across[4])
{
	pl_v64 r[4], acc;
	uint64_t m = 0;
	unsigned a, n;
	for (a = 0; a < 4; a++) {
		if (transposed) {
			pl_vec3 col[4];
			col[0] = p->b[0][a]; col[1] = p->b[1][a]; col[2] = p->b[2][a]; col[3] = p->b[3][a];
			r[a] = dot4(along, col);
		} else {
			r[a] = dot4(along, p->b[a]);
		}
		m |= pl_v64_mag(r[a]);
	}
	n = pl_bitlen64(m);
	if (n > 30)
		for (a = 0; a < 4; a++)
			r[a] = pl_v64_rshr(r[a], n - 30);
	acc.x = across[0] * r[0].x + across[1] * r[1].x + across[2] * r[2].x + across[3] * r[3].x;
	acc.y = across[0] * r[0].y + across[1] * r[1].y + across[2] * r[2].y + across[3] * r[3].y;
	acc.z = across[0] * r[0].z + across[1] * r[1].z + across[2] * r[2].z + across[3] * r[3].z;
	return acc;
}

/* The normal from the high-precision tangents (deflated at collapsed edges f).
** Returns -1 where their cross product is zero or rounding noise. */
static int tangent_normal(const pl_patch *p, unsigned f, pl_q30 s, pl_q30 t, pl_nvec3 *n)
{
	pl_bern ws, wt;
	int64_t wa[4];
	pl_v64 qs, qt, nn;
	pl_bern_init(&ws, s);
	pl_bern_init(&wt, t);
	/* dQ/dt = 3 sum_a B_a(s) R_a(t): rows 0 / 3 collapsed give R_0 / R_3 == 0 */
	across_weights(&ws, f & 1, f & 2, wa);
	qt = tangent(p, 0, wt.d1, wa);
	/* dQ/ds likewise with the columns */
	across_weights(&wt, f & 4, f & 8, wa);
	qs = tangent(p, 1, ws.d1, wa);
	qs = fit64(qs, 30);
	qt = fit64(qt, 30);
	nn = cross64(qs, qt);
	/* both factors keep ~30 significant bits: below 2^-26 of |Qs||Qt| the cross
	** product is rounding noise (or zero): a singular point */
	if (max64(nn) > (max64(qs) * max64(qt)) >> 26)
		return unit64(nn, n);
	return -1;
}

int pl_patch_normal(const pl_patch *p, pl_q30 s, pl_q30 t, pl_nvec3 *n)
{
	unsigned f = collapsed(p), k;
	pl_patch_point pt;
	s = pl_bern_clamp(s);
	t = pl_bern_clamp(t);
	if (tangent_normal(p, f, s, t, n) == 0)
		return 0;
	pl_patch_eval(p, s, t, 3, &pt);
	if (normal_taylor(&pt, 1, n) == 0)
		return 0;
	/* a singular point of higher order (e.g. two rows collapsed into one apex):
	** the normal a little way towards the centre (2^-16, 2^-8, 2^-4 of the way) */
	for (k = 16; k >= 4; k /= 2) {
		pl_q30 s1 = s + (pl_q30)pl_rshr64((int64_t)(PL_Q30_ONE / 2) - s, k);
		pl_q30 t1 = t + (pl_q30)pl_rshr64((int64_t)(PL_Q30_ONE / 2) - t, k);
		if (tangent_normal(p, f, s1, t1, n) == 0)
			return 0;
	}
	set_zero(n);
	return -1;
}

/* ---- Coons <-> Bezier (Appendix C) ------------------------------------------------ */

/* 3 [A] of eq. C.7: b0 = p0, b1 = p0 + d0/3, b2 = p1 - d1/3, b3 = p1 for the order
** (Q(0), Q(1), Q'(0), Q'(1)) of [P]'s rows and columns. ([A] = [M]^-1 [N] with the
** Bezier matrix M whose third row is (-3, 3, 0, 0); the printed "-3 0 0 0" is a
** typesetting slip: the columns of M must be the coefficients of eq. A.2.) */
static const int a3[4][4] = {
	{ 3, 0, 0, 0 },
	{ 3, 0, 1, 0 },
	{ 0, 3, 0, -1 },
	{ 0, 3, 0, 0 }
};
/* [A]^-1 (eq. C.8): Q(0) = b0, Q(1) = b3, Q'(0) = 3(b1 - b0), Q'(1) = 3(b3 - b2). */
static const int ainv[4][4] = {
	{ 1, 0, 0, 0 },
	{ 0, 0, 0, 1 },
	{ -3, 3, 0, 0 },
	{ 0, 0, -3, 3 }
};

static int32_t coord(pl_vec3 v, int c)
{
	return c == 0 ? v.x : c == 1 ? v.y : v.z;
}

static void set_coord(pl_vec3 *v, int c, int32_t x)
{
	if (c == 0) v->x = x; else if (c == 1) v->y = x; else v->z = x;
}

/* out = L in L^T (per coordinate) / div, rounded and saturated; |L| row sums <= 6. */
static void congruence(const pl_vec3 in[4][4], const int l[4][4], int64_t div, pl_vec3 out[4][4])
{
	int c, i, j, k, q;
	for (c = 0; c < 3; c++) {
		int64_t h[4][4];                 /* L in, |h| <= 6 * 2^31 */
		for (i = 0; i < 4; i++)
			for (q = 0; q < 4; q++) {
				int64_t v = 0;
				for (k = 0; k < 4; k++)
					v += (int64_t)l[i][k] * coord(in[k][q], c);
				h[i][q] = v;
			}
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++) {
				int64_t v = 0;                   /* |v| <= 36 * 2^31 */
				for (q = 0; q < 4; q++)
					v += (int64_t)l[j][q] * h[i][q];
				if (div > 1)
					v = pl_div_round64(v, div);
				set_coord(&out[i][j], c, pl_sat32(v, 0));
			}
	}
}

void pl_patch_from_coons(const pl_coons *c, pl_patch *b)
{
	pl_coons in = *c;                    /* b may alias c's memory */
	congruence((const pl_vec3 (*)[4])in.p, a3, 9, b->b);
}

void pl_patch_to_coons(const pl_patch *b, pl_coons *c)
{
	pl_patch in = *b;
	congruence((const pl_vec3 (*)[4])in.b, ainv, 1, c->p);
}

/* ---- subdivision and bounds ----------------------------------------------------- */

void pl_patch_split_s(const pl_patch *p, pl_q30 s0, pl_patch *lo, pl_patch *hi)
{
	pl_patch in = *p;
	int i, j;
	for (j = 0; j < 4; j++) {
		pl_vec3 col[4], l[4], h[4];
		for (i = 0; i < 4; i++)
			col[i] = in.b[i][j];
		pl_cubic_split(col, s0, l, h);
		for (i = 0; i < 4; i++) {
			lo->b[i][j] = l[i];
			hi->b[i][j] = h[i];
		}
	}
}

void pl_patch_split_t(const pl_patch *p, pl_q30 t0, pl_patch *lo, pl_patch *hi)
{
	pl_patch in = *p;
	int i;
	for (i = 0; i < 4; i++)
		pl_cubic_split(in.b[i], t0, lo->b[i], hi->b[i]);
}

/* De Casteljau at 1/2 times 8: the halves' control points are these integer
** combinations of the originals divided by 8 (lo) and 8 (hi). */
static const int half8[2][4][4] = {
	{ { 8, 0, 0, 0 }, { 4, 4, 0, 0 }, { 2, 4, 2, 0 }, { 1, 3, 3, 1 } },
	{ { 1, 3, 3, 1 }, { 0, 2, 4, 2 }, { 0, 0, 4, 4 }, { 0, 0, 0, 8 } }
};

void pl_patch_split4(const pl_patch *p, pl_patch q[4])
{
	/* each sub-patch point is H_s B H_t^T / 64 formed exactly in 64 bits and
	** rounded once, so neighbouring pieces share their border points bit for bit */
	pl_v64 ht[2][4][4];                  /* [t half][row a][j] = 8 * (row a split in t) */
	pl_patch in = *p;
	int hs, htl, i, j, a, b;
	for (htl = 0; htl < 2; htl++)
		for (a = 0; a < 4; a++)
			for (j = 0; j < 4; j++) {
				pl_v64 v = pl_v64_zero();
				for (b = 0; b < 4; b++)
					pl_v64_mac(&v, half8[htl][j][b], in.b[a][b]);
				ht[htl][a][j] = v;
			}
	for (hs = 0; hs < 2; hs++)
		for (htl = 0; htl < 2; htl++) {
			pl_patch *o = &q[hs + 2 * htl];
			for (i = 0; i < 4; i++)
				for (j = 0; j < 4; j++) {
					pl_v64 v = pl_v64_zero();
					for (a = 0; a < 4; a++)
						pl_v64_mac64(&v, half8[hs][i][a], ht[htl][a][j]);
					v = pl_v64_rshr(v, 6);
					o->b[i][j].x = pl_sat32(v.x, 0);
					o->b[i][j].y = pl_sat32(v.y, 0);
					o->b[i][j].z = pl_sat32(v.z, 0);
				}
		}
}

void pl_patch_bounds(const pl_patch *p, pl_vec3 *lo, pl_vec3 *hi)
{
	pl_vec3 l = p->b[0][0], h = p->b[0][0];
	int i, j;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			pl_vec3 v = p->b[i][j];
			if (v.x < l.x) l.x = v.x;
			if (v.y < l.y) l.y = v.y;
			if (v.z < l.z) l.z = v.z;
			if (v.x > h.x) h.x = v.x;
			if (v.y > h.y) h.y = v.y;
			if (v.z > h.z) h.z = v.z;
		}
	*lo = l;
	*hi = h;
}
