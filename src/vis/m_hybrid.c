/* The blending and hybrid methods (Coviak 1981, 6.2 and 6.3).
**
** blend (6.2): along each span the normal is eq. 6.2,
**   N(x) = N0 FN1 + N1 FN2 + N0' FN3 + N1' FN4 + N0'' FN5 + N1'' FN6,
** the Hermite blending functions of order 1 (linear: N0, N1), 3 (cubic: plus the
** x-derivatives, Appendix A's F1..F4 in x) or 5 (quintic: plus the second
** derivatives, which need the surface's third derivatives), from the exact normals
** and their x-derivatives at the span's first and last pixel centres, renormalised
** per pixel. Depth and (s, t) are blended the same way.
**
** hybrid (6.3): each span is cut into subspans by eq. 6.1 with a large delta (the
** end of a subspan is found by Newton from the Taylor prediction of the last one),
** and eq. 6.2 is applied inside each. The subspan length and the order answer the
** thesis's open question (ch. 7) with an error criterion derived from the next
** term of the blending error (see README, "The hybrid criterion"):
**
**   Hermite interpolation of order 2m-1 over [0, L] has the error
**   f(x) - p(x) = f^(2m)(xi) / (2m)! x^m (x - L)^m, so the order-m blend's error
**   is, to leading order, its difference to the next blend (order m + 2) built
**   from more end data; the quintic and cubic blends of one subspan differ by
**     p5 - p3 = u^2 (1 - u)^2 [(1 - u) C + u D],
**     C = 2 d0 + d1 + e0 / 2 - 3 (N1 - N0),  D = -d0 - 2 d1 + e1 / 2 + 3 (N1 - N0),
**   (d = L N', e = L^2 N'', u = x / L), at most e3 = (108 / 3125) (|C| + |D|)
**   (max of u^2 (1 - u)^3), and the cubic and linear ones by
**     p3 - p1 = u (1 - u) [(1 - u) A + u B],  A = d0 - (N1 - N0),  B = (N1 - N0) - d1,
**   at most e1 = (4 / 27) (|A| + |B|), per component of the normal.
**   A subspan of the linear blend is accepted when 5/4 e1 <= tol, of the cubic or
**   the quintic when 5/4 e3 <= tol: e3 estimates the cubic's error (measured
**   actual / e3: median 0.73, 99th percentile 1.0) and bounds the quintic's,
**   whose own next term would need N''' (measured actual / e3 for the quintic:
**   median 0.2, 99th percentile 1.1-2.5). Besides, a subspan is no longer than its
**   distance to a fold end of the span (the normal has a square-root branch
**   point at a fold: the blending series converges only inside that radius), and
**   the depth blend's own estimate stays within 2^-14 of B / w. Spans are cut in
**   halves until every piece passes. The default order is the quintic: the end
**   data are the same for every order that is checked (N'' is needed for e3),
**   the subspans the same as the cubic's, the error about five times smaller.
*/
#include "psurf.h"
#ifdef PS_EVIDENCE
/* Developer instrument (never in a normal build): for every accepted subspan, the
** blend's actual maximum error against exact per-pixel normals, handed with the
** estimates to a hook the instrument's build links (tests/tools/ps_evidence.c
** prints them), for the criterion's evidence (README, "The hybrid criterion"). */
void ps_evidence(int64_t tol, unsigned order, int len, const int64_t est[3], int64_t actual);
#endif

/* Exact data at a pixel centre: the point, its normal and their x-derivatives. */
typedef struct endd {
	pl_q30 u, v;                /* local parameters */
	int64_t x;                  /* image x, Q16 pixels (a pixel centre) */
	int64_t u1, v1, u2, v2;     /* du/dx, dv/dx (Q30 / px), second derivatives (Q30 / px^2) */
	int32_t n[3];               /* unit eye normal, Q30 */
	int64_t n1[3], n2[3];       /* dN/dx (Q30 / px), d2N/dx2 (Q30 / px^2) */
	int64_t z, z1, z2;          /* window depth Q16 and its derivatives (Q16 / px, / px^2) */
	int64_t zb;                 /* B / w of the depth A - B / w, Q16 */
	int sing;                   /* derivatives unusable (next to a fold) */
} endd;

typedef struct hyb {
	unsigned order;             /* 1, 3 or 5 */
	int64_t tol;                /* radians, Q30 */
	int adaptive;               /* hybrid (1) or blend (0) */
} hyb;

static inline int64_t clamp64(int64_t v, int64_t lim)
{
	return v > lim ? lim : v < -lim ? -lim : v;
}

PL_FINLINE unsigned bitlen_v(const int64_t *v, int n)
{
	uint64_t m = 0;
	int i;
	for (i = 0; i < n; i++)
		m |= ps_abs64(v[i]);
	return pl_bitlen64(m);
}

PL_FINLINE void cross_add(int64_t o[3], const int64_t a[3], const int64_t b[3], int k)
{
	o[0] += k * (a[1] * b[2] - a[2] * b[1]);
	o[1] += k * (a[2] * b[0] - a[0] * b[2]);
	o[2] += k * (a[0] * b[1] - a[1] * b[0]);
}

/* The eye-space normal family n, n_u, n_v, n_uu, n_uv, n_vv (unnormalised, one
** common scale, |components| <= 2^28) at an order-3 evaluation. */
static void normal_family(const psurf *ps, const ps_piece *pc, const pl_fpoint *f, int64_t nf[6][3])
{
	const pl_camera *c = &ps->fr->cam;
	int64_t S[6][3], R[6][3], m[6][3];
	static const int ds[6] = { PL_FD_S, PL_FD_SS, PL_FD_ST, PL_FD_SSS, PL_FD_SST, PL_FD_STT };
	int i, k, a, b, sh;
	/* s-family: P_s, P_ss, P_st, P_sss, P_sst, P_stt; R-family: R, R_s, R_t, R_ss,
	** R_st, R_tt (each <= 2^30 from the evaluator, taken to <= 2^29) */
	for (i = 0; i < 6; i++)
		for (k = 0; k < 3; k++) {
			S[i][k] = f->d[ds[i]][k];
			R[i][k] = f->r[i][k];
		}
	a = (int)bitlen_v(&S[0][0], 18) - 29;
	b = (int)bitlen_v(&R[0][0], 18) - 29;
	if (a > 0)
		for (i = 0; i < 6; i++)
			for (k = 0; k < 3; k++)
				S[i][k] = pl_fsar(S[i][k], (unsigned)a);
	if (b > 0)
		for (i = 0; i < 6; i++)
			for (k = 0; k < 3; k++)
				R[i][k] = pl_fsar(R[i][k], (unsigned)b);
	memset(m, 0, sizeof m);
	/* m = Ps x R; m_u = Pss x R + Ps x Rs; m_v = Pst x R + Ps x Rt;
	** m_uu = Psss x R + 2 Pss x Rs + Ps x Rss;
	** m_uv = Psst x R + Pss x Rt + Pst x Rs + Ps x Rst;
	** m_vv = Pstt x R + 2 Pst x Rt + Ps x Rtt  (each < 2^61) */
	cross_add(m[0], S[0], R[0], 1);
	cross_add(m[1], S[1], R[0], 1);
	cross_add(m[1], S[0], R[1], 1);
	cross_add(m[2], S[2], R[0], 1);
	cross_add(m[2], S[0], R[2], 1);
	for (i = 3; i < 6; i++)
		for (k = 0; k < 3; k++)
			m[i][k] = 0;
	{
		/* the second-order terms at half scale (four products each) */
		int64_t t[6][3];
		memset(t, 0, sizeof t);
		cross_add(t[3], S[3], R[0], 1);
		cross_add(t[3], S[1], R[1], 2);
		cross_add(t[3], S[0], R[3], 1);
		cross_add(t[4], S[4], R[0], 1);
		cross_add(t[4], S[1], R[2], 1);
		cross_add(t[4], S[2], R[1], 1);
		cross_add(t[4], S[0], R[4], 1);
		cross_add(t[5], S[5], R[0], 1);
		cross_add(t[5], S[2], R[2], 2);
		cross_add(t[5], S[0], R[5], 1);
		for (i = 3; i < 6; i++)
			for (k = 0; k < 3; k++)
				m[i][k] = t[i][k];
	}
	/* (the t sums may reach 2^61.6: fine in int64) */
	sh = (int)bitlen_v(&m[0][0], 18) - 29;
	if (sh > 0)
		for (i = 0; i < 6; i++)
			for (k = 0; k < 3; k++)
				m[i][k] = pl_fsar(m[i][k], (unsigned)sh);
	/* eye space: (F m_x, -F m_y, (ox - cx) m_x + (oy - cy) m_y - 2^kw m_z) / 2^kw */
	for (i = 0; i < 6; i++) {
		int64_t x = m[i][0], y = m[i][1], z = m[i][2];
		if (pc->kw > 0) {
			x = pl_fsar(x, (unsigned)pc->kw);
			y = pl_fsar(y, (unsigned)pc->kw);
		}
		nf[i][0] = (int64_t)c->focal * x;
		nf[i][1] = -(int64_t)c->focal * y;
		nf[i][2] = ((int64_t)pc->ox * PL_Q16_ONE - c->cx) * x + ((int64_t)pc->oy * PL_Q16_ONE - c->cy) * y -
		           z * PL_Q16_ONE;
	}
	sh = (int)bitlen_v(&nf[0][0], 18) - 28;
	if (sh > 0)
		for (i = 0; i < 6; i++)
			for (k = 0; k < 3; k++)
				nf[i][k] = pl_fsar(nf[i][k], (unsigned)sh);
}

/* The end data of a solved point p with an order-3 evaluation. */
static void end_data(const psurf *ps, const ps_piece *pc, const ps_pt *p, endd *e, int32_t du, int32_t dv)
{
	int64_t nf[6][3], n1[3], n2[3], q[3], q2[3], r, aa, bb, qq;
	int64_t d1[2], d2[2], a, b;
	int k;
	e->u = p->u;
	e->v = p->v;
	e->x = p->x;
	ps_row_derivs(ps, pc, p, 1, d1, d2);
	e->u1 = d1[0];
	e->v1 = d1[1];
	e->u2 = d2[0];
	e->v2 = d2[1];
	/* beyond 2 per pixel (per pixel^2) the point is next to a fold: unusable for
	** blending, but still exact */
	e->sing = ps_abs64(d1[0]) > ((uint64_t)1 << 31) || ps_abs64(d1[1]) > ((uint64_t)1 << 31) ||
	          ps_abs64(d2[0]) > ((uint64_t)1 << 31) || ps_abs64(d2[1]) > ((uint64_t)1 << 31);
	a = clamp64(d1[0], (int64_t)1 << 31);
	b = clamp64(d1[1], (int64_t)1 << 31);
	normal_family(ps, pc, &p->f, nf);
	if (du || dv) {
		/* p->f was evaluated before the last Newton step (du, dv): carry the normal
		** and its first derivatives to the step's end, to first order */
		for (k = 0; k < 3; k++) {
			nf[0][k] += pl_fsar(nf[1][k] * du + nf[2][k] * dv, 30);
			nf[1][k] += pl_fsar(nf[3][k] * du + nf[4][k] * dv, 30);
			nf[2][k] += pl_fsar(nf[4][k] * du + nf[5][k] * dv, 30);
		}
	}
	/* n' = n_u u' + n_v v' (scale of nf * 2^30 / px), n'' likewise / px^2 */
	{
		int64_t aa2 = pl_fsar(a * a, 30), ab = pl_fsar(a * b, 30), bb2 = pl_fsar(b * b, 30);
		int64_t a2 = clamp64(d2[0], (int64_t)1 << 31), b2 = clamp64(d2[1], (int64_t)1 << 31);
		for (k = 0; k < 3; k++) {
			n1[k] = nf[1][k] * a + nf[2][k] * b;
			n2[k] = nf[3][k] * aa2 + 2 * nf[4][k] * ab + nf[5][k] * bb2 + nf[1][k] * a2 + nf[2][k] * b2;
		}
	}
	r = (int64_t)pl_isqrt64((uint64_t)(nf[0][0] * nf[0][0] + nf[0][1] * nf[0][1] + nf[0][2] * nf[0][2]));
	if (r <= 0) {
		e->n[0] = e->n[1] = 0;
		e->n[2] = PL_Q30_ONE;
		memset(e->n1, 0, sizeof e->n1);
		memset(e->n2, 0, sizeof e->n2);
		e->sing = 1;
	} else {
		for (k = 0; k < 3; k++) {
			e->n[k] = (int32_t)clamp64(nf[0][k] * PL_Q30_ONE / r, PL_Q30_ONE);
			q[k] = n1[k] / r;                 /* n' / |n|, Q30 / px */
			q2[k] = n2[k] / r;                /* n'' / |n|, Q30 / px^2 */
			/* beyond a radian a pixel the estimate only says "tiny subspans";
			** the bound keeps the products below in 64 bits */
			q[k] = q[k] > PL_Q30_ONE ? PL_Q30_ONE : q[k] < -PL_Q30_ONE ? -PL_Q30_ONE : q[k];
			q2[k] = q2[k] > PL_Q30_ONE ? PL_Q30_ONE : q2[k] < -PL_Q30_ONE ? -PL_Q30_ONE : q2[k];
		}
		/* N' = q - N (N . q); N'' = q2 - 2 N' (N . q) - N (|q|^2 - (N . q)^2 + N . q2) */
		aa = pl_fsar(e->n[0] * q[0] + e->n[1] * q[1] + e->n[2] * q[2], 30);
		bb = pl_fsar(e->n[0] * q2[0] + e->n[1] * q2[1] + e->n[2] * q2[2], 30);
		qq = pl_fsar(q[0] * q[0] + q[1] * q[1] + q[2] * q[2], 30) - pl_fsar(aa * aa, 30) + bb;
		for (k = 0; k < 3; k++) {
			e->n1[k] = q[k] - pl_fsar(e->n[k] * aa, 30);
			e->n2[k] = q2[k] - 2 * pl_fsar(e->n1[k] * aa, 30) - pl_fsar(e->n[k] * qq, 30);
		}
	}
	/* depth = A - B / w: z' = (B / w) (w' / w), z'' = (B / w) (w'' / w - 2 (w' / w)^2) */
	{
		const pl_fpoint *f = &p->f;
		int64_t w = f->d[PL_FD_P][2], g1, g2, t0;
		pl_depth z = ps_depth(ps, pc, f);
		int64_t aa2 = pl_fsar(a * a, 30), ab = pl_fsar(a * b, 30), bb2 = pl_fsar(b * b, 30);
		int64_t a2 = clamp64(d2[0], (int64_t)1 << 31), b2 = clamp64(d2[1], (int64_t)1 << 31);
		e->z = (int64_t)z * PL_Q16_ONE;
		t0 = (ps->fr->cam.depth_a - (int64_t)z) > 0 ? ps->fr->cam.depth_a - (int64_t)z : 0;   /* B / w */
		e->zb = t0 * PL_Q16_ONE;
		if (w <= 0)
			w = 1;
		/* W'' derivatives <= 2^30, a, b <= 2^31 */
		g1 = ((int64_t)f->d[PL_FD_S][2] * a + (int64_t)f->d[PL_FD_T][2] * b) / w;      /* Q30 / px */
		g2 = (pl_fsar((int64_t)f->d[PL_FD_SS][2] * aa2, 1) + (int64_t)f->d[PL_FD_ST][2] * ab +
		      pl_fsar((int64_t)f->d[PL_FD_TT][2] * bb2, 1) + pl_fsar((int64_t)f->d[PL_FD_S][2] * a2, 1) +
		      pl_fsar((int64_t)f->d[PL_FD_T][2] * b2, 1)) / w * 2;                      /* Q30 / px^2 */
		g1 = clamp64(g1, (int64_t)1 << 40);
		g2 = clamp64(g2, (int64_t)1 << 40);
		/* t0 < 2^33, g Q30 (limited to 2^29: half the distance per pixel, beyond
		** only next to a fold): t0 g / 2^14 is Q16 */
		e->z1 = pl_fsar(t0 * clamp64(g1, (int64_t)1 << 29), 14);
		e->z2 = pl_fsar(t0 * clamp64(g2 - 2 * pl_fsar(g1 * g1, 30), (int64_t)1 << 29), 14);
	}
}

/* Solves pixel centre xc exactly from the predicted point p (u, v set). */
static int solve_end(psurf *ps, const ps_piece *pc, int64_t xc, int side, ps_pt *p, endd *e)
{
	/* a good prediction: one order-3 evaluation serves the Newton step and the
	** end's derivatives (the step moves the point by less than 2^-6 pixels, so
	** the normal is that of a point 2^-6 pixels away, about 1e-4 radians off at
	** most; the point itself is exact to the square of that) */
	pl_fpatch_eval(&pc->fp, p->u, p->v, 3, &p->f);
	p->order = 3;
	p->x = xc;
	pl_q30 u0 = p->u, v0 = p->v;
	if (ps_newton_once(ps, pc, p, 6) == 0) {
		end_data(ps, pc, p, e, p->u - u0, p->v - v0);
		return 0;
	}
	/* the prediction was off by more than 2^-6 pixels: order-1 Newton until it is
	** within that, then the order-3 evaluation and its one step as above */
	if (ps_solve_bits(ps, pc, xc, 1, side, 10, 6, 1, p))
		return -1;
	pl_fpatch_eval(&pc->fp, p->u, p->v, 3, &p->f);
	p->order = 3;
	u0 = p->u;
	v0 = p->v;
	if (ps_newton_once(ps, pc, p, 6) == 0) {
		end_data(ps, pc, p, e, p->u - u0, p->v - v0);
		return 0;
	}
	if (ps_solve(ps, pc, xc, 1, side, 10, p))
		return -1;
	pl_fpatch_eval(&pc->fp, p->u, p->v, 3, &p->f);
	p->order = 3;
	end_data(ps, pc, p, e, 0, 0);
	return 0;
}

/* The Taylor prediction of the point at x from end e (u + u' dx + u'' dx^2 / 2). */
static void predict(const endd *e, int64_t x, ps_pt *p)
{
	int64_t dx = x - e->x;                         /* Q16 px */
	int64_t du = pl_fsar(clamp64(e->u1, (int64_t)1 << 36) * dx, 16);
	int64_t dv = pl_fsar(clamp64(e->v1, (int64_t)1 << 36) * dx, 16);
	int64_t dx2 = pl_fsar(dx * dx, 16);            /* Q16 px^2 */
	if (!e->sing && dx2 < ((int64_t)1 << 28)) {
		du += pl_fsar(pl_fsar(clamp64(e->u2, (int64_t)1 << 36), 8) * dx2, 9);
		dv += pl_fsar(pl_fsar(clamp64(e->v2, (int64_t)1 << 36), 8) * dx2, 9);
	}
	du += e->u;
	dv += e->v;
	p->u = (pl_q30)(du < 0 ? 0 : du > PL_Q30_ONE ? PL_Q30_ONE : du);
	p->v = (pl_q30)(dv < 0 ? 0 : dv > PL_Q30_ONE ? PL_Q30_ONE : dv);
}

/* The quintic Hermite of a quantity through both ends of a subspan, at the
** fraction tau (Q30) of its length: f0, f1 its values, d0, d1, e0, e1 its first and
** second derivatives times the length l and l^2 (see blend_setup for the
** coefficients). |values| < 2^33. */
/* r * tau / 2^30 (tau Q30, |tau| <= 1) without a 64-bit overflow for any r */
static int64_t mul_tau(int64_t r, int32_t tau)
{
	int64_t hi, lo;
	r = r > ((int64_t)1 << 62) ? (int64_t)1 << 62 : r < -((int64_t)1 << 62) ? -((int64_t)1 << 62) : r;
	hi = pl_asr64(r, 30);
	lo = r - hi * PL_Q30_ONE;            /* 0 <= lo < 2^30 */
	return hi * tau + pl_asr64(lo * tau, 30);
}

static int64_t clamp40(int64_t v)
{
	const int64_t m = (int64_t)1 << 40;
	return v > m ? m : v < -m ? -m : v;
}

static int64_t herm5(int64_t f0, int64_t f1, int64_t d0, int64_t d1, int64_t e0, int64_t e1, int32_t tau)
{
	int64_t D;
	f0 = clamp40(f0);
	f1 = clamp40(f1);
	d0 = clamp40(d0);
	d1 = clamp40(d1);
	e0 = clamp40(e0);
	e1 = clamp40(e1);
	D = f1 - f0;
	int64_t a5 = (12 * D - 6 * d0 - 6 * d1 - e0 + e1) / 2;
	int64_t a4 = (-30 * D + 16 * d0 + 14 * d1 + 3 * e0 - 2 * e1) / 2;
	int64_t a3 = (20 * D - 12 * d0 - 8 * d1 - 3 * e0 + e1) / 2;
	int64_t r = a5;
	r = mul_tau(r, tau) + a4;
	r = mul_tau(r, tau) + a3;
	r = mul_tau(r, tau) + e0 / 2;
	r = mul_tau(r, tau) + d0;
	return mul_tau(r, tau) + f0;
}

/* The point at pixel offset k of a subspan a..b (L pixels along step) predicted
** by the quintic Hermite of u(x), v(x) through both ends. */
static void predict_mid(const endd *a, const endd *b, int L, int k, int step, ps_pt *p)
{
	int64_t l = (int64_t)L * step, u, v;
	int32_t tau = (int32_t)(((int64_t)k << 30) / L);
	if (a->sing || b->sing || L > 256) {
		predict(a, a->x + (int64_t)k * step * PL_Q16_ONE, p);
		return;
	}
	u = herm5(a->u, b->u, l * clamp64(a->u1, (int64_t)1 << 28), l * clamp64(b->u1, (int64_t)1 << 28),
	          l * l * clamp64(a->u2, (int64_t)1 << 24), l * l * clamp64(b->u2, (int64_t)1 << 24), tau);
	v = herm5(a->v, b->v, l * clamp64(a->v1, (int64_t)1 << 28), l * clamp64(b->v1, (int64_t)1 << 28),
	          l * l * clamp64(a->v2, (int64_t)1 << 24), l * l * clamp64(b->v2, (int64_t)1 << 24), tau);
	p->u = (pl_q30)(u < 0 ? 0 : u > PL_Q30_ONE ? PL_Q30_ONE : u);
	p->v = (pl_q30)(v < 0 ? 0 : v > PL_Q30_ONE ? PL_Q30_ONE : v);
}

/* ---- blending ----------------------------------------------------------------------- */

/* Forward differences of the order-`order` Hermite blend over L pixels of one
** quantity: f0, f1 (|f| < 2^32), f0', f1' (per px), f0'', f1'' (per px^2), all in
** the same fixed format; acc[k] = k-th difference at pixel 0 in that format *
** 2^fb (fb <= 24). The derivative terms are limited to L |f'|, L^2 |f''| < 2^33
** (beyond, the blend is meaningless anyway: the criterion rejects it), which
** keeps every sum below 2^62. */
#define FB 24
#define FBZ 8

static int blend_setup(int64_t f0, int64_t f1, int64_t d0, int64_t d1, int64_t e0, int64_t e1,
                       int L, unsigned order, unsigned fb, int64_t acc[6])
{
	/* coefficients of the polynomial in the pixel index i (b_k = a_k / L^k), times
	** 2^FB; the u-polynomial's coefficients for d = L f', e = L^2 f'' */
	int64_t D = f1 - f0, b[6], l2 = (int64_t)L * L, l3 = l2 * L, l4 = l3 * L, l5 = l4 * L;
	int64_t one = (int64_t)1 << fb, lim1 = ((int64_t)1 << 33) / L, lim2 = ((int64_t)1 << 33) / l2;
	int k;
	f0 = clamp64(f0, (int64_t)1 << 32);   /* the sums below stay inside 64 bits */
	f1 = clamp64(f1, (int64_t)1 << 32);
	D = f1 - f0;
	d0 = clamp64(d0, lim1);
	d1 = clamp64(d1, lim1);
	e0 = clamp64(e0, lim2);
	e1 = clamp64(e1, lim2);
	for (k = 0; k < 6; k++)
		b[k] = 0;
	b[0] = f0 * one;
	if (order <= 1) {
		b[1] = D * one / L;
	} else if (order <= 3) {
		/* a2 = 3 D - 2 d0 - d1, a3 = -2 D + d0 + d1 */
		b[1] = d0 * one;
		b[2] = (3 * D - (2 * d0 + d1) * L) * one / l2;
		b[3] = (-2 * D + (d0 + d1) * L) * one / l3;
	} else {
		/* a2 = e0 / 2, a3 = 10 D - 6 d0 - 4 d1 - 3/2 e0 + 1/2 e1,
		** a4 = -15 D + 8 d0 + 7 d1 + 3/2 e0 - e1, a5 = 6 D - 3 d0 - 3 d1 - 1/2 e0 + 1/2 e1
		** (in units of f times 2^FB / 2 to keep the halves exact) */
		int64_t h = one / 2;
		b[1] = d0 * one;
		b[2] = e0 * h;
		b[3] = ((20 * D - (12 * d0 + 8 * d1) * L) * h - (3 * e0 - e1) * l2 * h) / l3;
		b[4] = ((-30 * D + (16 * d0 + 14 * d1) * L) * h + (3 * e0 - 2 * e1) * l2 * h) / l4;
		b[5] = ((12 * D - (6 * d0 + 6 * d1) * L) * h - (e0 - e1) * l2 * h) / l5;
	}
	for (k = 1; k < 6; k++)
		b[k] = clamp64(b[k], (int64_t)1 << 54);   /* 240 b[5] + 24 b[4] must fit */
	/* forward differences at i = 0 (Stirling numbers of the second kind) */
	acc[0] = b[0];
	acc[1] = b[1] + b[2] + b[3] + b[4] + b[5];
	acc[2] = 2 * b[2] + 6 * b[3] + 14 * b[4] + 30 * b[5];
	acc[3] = 6 * b[3] + 36 * b[4] + 150 * b[5];
	acc[4] = 24 * b[4] + 240 * b[5];
	acc[5] = 120 * b[5];
	{
		/* whether plain additions are safe over the L steps: every difference is
		** at most 2^5 sum_j |b_j| (L + 5)^j (a k-th difference of i^j, i <= L, is
		** at most 2^k (L + k)^j), below 2^63 when each term is below 2^55 */
		unsigned lb = pl_bitlen64((uint64_t)L + 5);
		for (k = 0; k < 6; k++)
			if (b[k] && pl_bitlen64(ps_abs64(b[k])) + (unsigned)k * lb > 55)
				return 0;
	}
	return 1;
}

/* One step of the difference table when blend_setup found it safe. */
static inline void blend_step_fast(int64_t acc[6], unsigned n)
{
	unsigned k;
	for (k = 0; k < n; k++)
		acc[k] += acc[k + 1];
}

static inline void blend_step(int64_t acc[6], unsigned n)
{
	unsigned k;
	for (k = 0; k < n; k++) {
		/* saturating: a runaway difference table stays defined */
		int64_t a = acc[k], b = acc[k + 1];
		acc[k] = (b > 0 && a > INT64_MAX - b) ? INT64_MAX :
		         (b < 0 && a < INT64_MIN - b) ? INT64_MIN : a + b;
	}
}

/* |v| of a 3-vector (Q30), approximately (within 4 %) and cheaply. */
static int64_t vlen(const int64_t v[3])
{
	uint64_t a = ps_abs64(v[0]), b = ps_abs64(v[1]), c = ps_abs64(v[2]), t;
	if (a < b) { t = a; a = b; b = t; }
	if (a < c) { t = a; a = c; c = t; }
	if (b < c) { t = b; b = c; c = t; }
	/* max + (11/32) mid + (1/4) min >= |v| (within 0.92 .. 1.08) */
	return (int64_t)(a + (b * 11) / 32 + c / 4);
}

/* The blending error estimates of a subspan of L pixels (radians, Q30):
** e1 (linear), e3 (cubic) and e5 (quintic). See the file's comment. */
static void estimates(const endd *a, const endd *b, int L, int step, int64_t est[3])
{
	int64_t A[3], B[3], C[3], Dv[3], e1, e3;
	int k;
	for (k = 0; k < 3; k++) {
		int64_t D = (int64_t)b->n[k] - a->n[k];
		/* derivatives along the walking direction (step = +-1 pixel) */
		int64_t d0 = clamp64(a->n1[k], (int64_t)1 << 40) * L * step, d1 = clamp64(b->n1[k], (int64_t)1 << 40) * L * step;
		int64_t e0 = clamp64(a->n2[k], (int64_t)1 << 40) * L * L, e1v = clamp64(b->n2[k], (int64_t)1 << 40) * L * L;
		A[k] = d0 - D;
		B[k] = D - d1;
		C[k] = 2 * d0 + d1 + e0 / 2 - 3 * D;
		Dv[k] = -d0 - 2 * d1 + e1v / 2 + 3 * D;
	}
	e1 = (vlen(A) + vlen(B)) * 4 / 27;
	e3 = (vlen(C) + vlen(Dv)) * 108 / 3125;
	est[0] = e1;
	est[1] = e3;
	/* the quintic: the next factor of the series, e3^2 / e1 (at most e3) */
	est[2] = e1 > 0 && e3 < ((int64_t)1 << 31) && e3 < e1 ? e3 * e3 / e1 : e3;
	if (a->sing || b->sing)
		est[0] = est[1] = est[2] = (int64_t)1 << 40;
}

/* Emits pixels x0 .. x0 + L - 1 (or x0 - L + 1 .. x0 going left, step = -1) of a
** subspan from end a (at x0) to end b (at x0 + step * L) blended with `order`. */
static void emit_blend(psurf *ps, const ps_piece *pc, const endd *a, const endd *b, int32_t x0, int L,
                       int step, unsigned order)
{
	int64_t an[3][6], az[6], as[2][6];
	int i, k;
	unsigned no = order <= 1 ? 1 : order <= 3 ? 3 : 5;
	int64_t sgn = step;
	/* derivatives along the walking direction: d/di = step * d/dx */
	int safe = 1;
	for (k = 0; k < 3; k++)
		safe &= blend_setup(a->n[k], b->n[k], sgn * a->n1[k], sgn * b->n1[k], a->n2[k], b->n2[k], L, order, FB, an[k]);
	safe &= blend_setup(pl_fsar(a->z, 16), pl_fsar(b->z, 16), sgn * pl_fsar(a->z1, 16), sgn * pl_fsar(b->z1, 16),
	            pl_fsar(a->z2, 16), pl_fsar(b->z2, 16), L, order > 3 ? 3 : order, FBZ, az);
	if (PL_WITH_ST && ps->need_st) {
		blend_setup(a->u, b->u, sgn * a->u1, sgn * b->u1, a->u2, b->u2, L, order, FB, as[0]);
		blend_setup(a->v, b->v, sgn * a->v1, sgn * b->v1, a->v2, b->v2, L, order, FB, as[1]);
	}
#ifdef PS_EVIDENCE
	ps_pt ev_p;
	int ev_side, ev_ok = 1;
	int64_t ev_max = 0;
	ev_p.u = a->u;
	ev_p.v = a->v;
	ev_p.x = a->x;
	pl_fpatch_eval(&pc->fp, a->u, a->v, 1, &ev_p.f);
	ev_p.order = 1;
	ev_side = ps_sign_s(&ev_p.f);
#endif
	/* blend (one subspan a span): a long blend next to a silhouette can stray
	** behind it (n . v of the other sign than the exact normals'), and the
	** shading stage, which turns normals towards the viewer, would then flip it
	** to the opposite direction (errors near 180 degrees). Such a normal is put
	** back just in front of the silhouette plane (1/64 rad): the view direction
	** is exact at the ends, linear between, and the facing is that of the end
	** facing more clearly. */
	int32_t va[3], vb[3];
	int face = 0;
	if (!((const hyb *)ps->mctx)->adaptive) {
		pl_q16 yc = ps->y * PL_Q16_ONE + PL_Q16_ONE / 2;
		pl_nvec3 d0 = pl_frame_view_dir(ps->fr, (pl_q16)a->x, yc), d1 = pl_frame_view_dir(ps->fr, (pl_q16)b->x, yc);
		int64_t fa, fb;
		va[0] = d0.x; va[1] = d0.y; va[2] = d0.z;
		vb[0] = d1.x; vb[1] = d1.y; vb[2] = d1.z;
		fa = (int64_t)a->n[0] * va[0] + (int64_t)a->n[1] * va[1] + (int64_t)a->n[2] * va[2];
		fb = (int64_t)b->n[0] * vb[0] + (int64_t)b->n[1] * vb[1] + (int64_t)b->n[2] * vb[2];
		face = ps_abs64(fa) > ps_abs64(fb) ? (fa > 0) - (fa < 0) : (fb > 0) - (fb < 0);
	}
#ifndef PS_EVIDENCE
	if (safe && no == 5 && !face && !(PL_WITH_ST && ps->need_st)) {
		/* the common case, hybrid's quintic: the difference tables stepped by
		** plain additions (blend_setup proved them safe), one Newton step of
		** 1 / sqrt for the length, the fragment appended to the chunk */
		ps_frag(ps, pc, x0, (pl_depth)(a->z >> 16), a->n, a->u, a->v);
		for (i = 1; i < L; i++) {
			pl_q30 n[3];
			int64_t m0, m1, m2, s2, zz;
			for (k = 0; k < 3; k++) {
				int64_t *t = an[k];
				t[0] += t[1];
				t[1] += t[2];
				t[2] += t[3];
				t[3] += t[4];
				t[4] += t[5];
			}
			az[0] += az[1];
			az[1] += az[2];
			az[2] += az[3];
			m0 = clamp64(pl_fsar(an[0][0], FB), (int64_t)3 << 29);
			m1 = clamp64(pl_fsar(an[1][0], FB), (int64_t)3 << 29);
			m2 = clamp64(pl_fsar(an[2][0], FB), (int64_t)3 << 29);
			s2 = pl_fsar(m0 * m0 + m1 * m1 + m2 * m2, 30);
			if (s2 > PL_Q30_ONE / 2 && s2 < 2 * (int64_t)PL_Q30_ONE) {
				int64_t r = (3 * (int64_t)PL_Q30_ONE - s2) / 2;
				n[0] = (pl_q30)clamp64(pl_fsar(m0 * r, 30), PL_Q30_ONE);
				n[1] = (pl_q30)clamp64(pl_fsar(m1 * r, 30), PL_Q30_ONE);
				n[2] = (pl_q30)clamp64(pl_fsar(m2 * r, 30), PL_Q30_ONE);
			} else if (pl_normalize64_q30(m0, m1, m2, n)) {
				n[0] = a->n[0];
				n[1] = a->n[1];
				n[2] = a->n[2];
			}
			zz = pl_fsar(az[0], FBZ);
			ps_frag_next(ps, pc, x0 + step * i,
			             (pl_depth)(zz < 0 ? 0 : zz > (int64_t)PL_DEPTH_FAR ? PL_DEPTH_FAR : zz), n, 0, 0);
		}
		return;
	}
#endif
	for (i = 0; i < L; i++) {
		pl_q30 n[3];
		int64_t s2, r;
		pl_depth z;
		pl_q30 u = 0, v = 0;
		if (i == 0) {
			n[0] = a->n[0];
			n[1] = a->n[1];
			n[2] = a->n[2];
		} else {
			int64_t m[3];
			for (k = 0; k < 3; k++) {
				m[k] = pl_fsar(an[k][0], FB);
				/* a runaway blend stays in range (the squares below fit 64 bits) */
				m[k] = m[k] > ((int64_t)3 << 29) ? (int64_t)3 << 29 :
				       m[k] < -((int64_t)3 << 29) ? -((int64_t)3 << 29) : m[k];
			}
			/* renormalise: one Newton step of 1 / sqrt from 1 (|m| ~ 1) */
			s2 = pl_fsar(m[0] * m[0] + m[1] * m[1] + m[2] * m[2], 30);
			if (s2 > PL_Q30_ONE / 2 && s2 < 2 * (int64_t)PL_Q30_ONE) {
				r = (3 * (int64_t)PL_Q30_ONE - s2) / 2;
				for (k = 0; k < 3; k++)
					n[k] = (pl_q30)clamp64(pl_fsar(m[k] * r, 30), PL_Q30_ONE);
			} else if (pl_normalize64_q30(m[0], m[1], m[2], n)) {
				n[0] = a->n[0];
				n[1] = a->n[1];
				n[2] = a->n[2];
			}
			if (face) {
				int64_t vw[3], d, eps = PL_Q30_ONE / 64, fr = ((int64_t)i << 30) / L;
				for (k = 0; k < 3; k++)
					vw[k] = va[k] + pl_fsar((int64_t)(vb[k] - va[k]) * fr, 30);
				d = pl_fsar(n[0] * vw[0] + n[1] * vw[1] + n[2] * vw[2], 30) * face;
				if (d < 2 * eps) {
					/* close: the exact view direction of this pixel */
					pl_nvec3 e = pl_frame_view_dir(ps->fr, (x0 + step * i) * PL_Q16_ONE + PL_Q16_ONE / 2,
					                               ps->y * PL_Q16_ONE + PL_Q16_ONE / 2);
					vw[0] = e.x;
					vw[1] = e.y;
					vw[2] = e.z;
					d = pl_fsar(n[0] * vw[0] + n[1] * vw[1] + n[2] * vw[2], 30) * face;
				}
				if (d < eps) {
					for (k = 0; k < 3; k++)
						m[k] = n[k] + pl_fsar((eps - d) * face * vw[k], 30);
					if (pl_normalize64_q30(m[0], m[1], m[2], n)) {
						n[0] = a->n[0];
						n[1] = a->n[1];
						n[2] = a->n[2];
					}
				}
			}
		}
		{
			int64_t zz = pl_fsar(az[0], FBZ);
			z = (pl_depth)(zz < 0 ? 0 : zz > (int64_t)PL_DEPTH_FAR ? PL_DEPTH_FAR : zz);
		}
		if (PL_WITH_ST && ps->need_st) {
			int64_t uu = pl_fsar(as[0][0], FB), vv = pl_fsar(as[1][0], FB);
			u = (pl_q30)(uu < 0 ? 0 : uu > PL_Q30_ONE ? PL_Q30_ONE : uu);
			v = (pl_q30)(vv < 0 ? 0 : vv > PL_Q30_ONE ? PL_Q30_ONE : vv);
			blend_step(as[0], no);
			blend_step(as[1], no);
		}
#ifdef PS_EVIDENCE
		if (i > 0 && ev_ok) {
			/* the exact normal at this pixel: the blend's actual error (chord of
			** the angle, Q30 radians) */
			pl_q30 ne[3];
			pl_depth ze;
			if (ps_exact_point(ps, pc, (int64_t)(x0 + step * i) * PL_Q16_ONE + PL_Q16_ONE / 2, ev_side, &ev_p,
			                   ne, &ze) == 0) {
				int64_t d0 = (int64_t)n[0] - ne[0], d1 = (int64_t)n[1] - ne[1], d2 = (int64_t)n[2] - ne[2];
				int64_t e = (int64_t)pl_isqrt64((uint64_t)(d0 * d0 + d1 * d1 + d2 * d2));
				if (e > ev_max)
					ev_max = e;
			} else {
				ev_ok = 0;
			}
		}
#endif
		ps_frag(ps, pc, x0 + step * i, i == 0 ? (pl_depth)(a->z >> 16) : z, n, i == 0 ? a->u : u,
		        i == 0 ? a->v : v);
		if (safe) {
			for (k = 0; k < 3; k++)
				blend_step_fast(an[k], no);
			blend_step_fast(az, 3);
		} else {
			for (k = 0; k < 3; k++)
				blend_step(an[k], no);
			blend_step(az, 3);
		}
	}
#ifdef PS_EVIDENCE
	if (ev_ok && L >= 2) {
		int64_t est[3];
		estimates(a, b, L, step, est);
		ps_evidence(((const hyb *)ps->mctx)->tol, order, L, est, ev_max);
	}
#endif
}

static void emit_exact(psurf *ps, const ps_piece *pc, const endd *e, int32_t x)
{
	ps_frag(ps, pc, x, (pl_depth)(e->z >> 16), e->n, e->u, e->v);
}

/* ---- the X scans --------------------------------------------------------------------- */

/* The exact end at pixel x of a span from one of its crossings (u, v at image
** x = xend, a fold or an edge): the first pixel next to a span end. */
static int end_from(psurf *ps, const ps_piece *pc, const ps_span *sp, int kind, pl_q30 u, pl_q30 v,
                    int64_t xend, int32_t x, endd *e)
{
	int64_t xc = (int64_t)x * PL_Q16_ONE + PL_Q16_ONE / 2;
	ps_pt p;
	p.u = u;
	p.v = v;
	p.x = xend;
	if (kind == PS_END_FOLD && ps_abs64(xc - xend) < 4 * PL_Q16_ONE) {
		if (ps_from_fold(ps, pc, u, v, xend, xc, sp->side, 1, &p))
			return -1;
	} else {
		pl_fpatch_eval(&pc->fp, u, v, 1, &p.f);
		p.order = 1;
		if (ps_walk_to_bits(ps, pc, &p, xc, sp->side, 1, 6))
			return -1;
	}
	/* (from an edge crossing, within about 2^-12 pixels: solve_end's order-3
	** evaluation and its one Newton step finish it; next to a fold the normal
	** turns too fast for that step's first-order carry, so the fold walk
	** converges fully) */
	return solve_end(ps, pc, xc, sp->side, &p, e);
}

/* The depth blend's error estimate (Q16 depth units), as for the normal. */
static int64_t zest(const endd *a, const endd *b, int L, int step, unsigned m)
{
	int64_t D = pl_fsar(b->z - a->z, 4), d0 = pl_fsar(clamp64(a->z1, (int64_t)1 << 50), 4) * L * step;
	int64_t d1 = pl_fsar(clamp64(b->z1, (int64_t)1 << 50), 4) * L * step;
	int64_t e0 = pl_fsar(clamp64(a->z2, (int64_t)1 << 44), 4) * L * L, e1 = pl_fsar(clamp64(b->z2, (int64_t)1 << 44), 4) * L * L;
	int64_t ea = ((int64_t)ps_abs64(d0 - D) + (int64_t)ps_abs64(D - d1)) * 4 / 27;
	int64_t eb = ((int64_t)ps_abs64(2 * d0 + d1 + e0 / 2 - 3 * D) + (int64_t)ps_abs64(-d0 - 2 * d1 + e1 / 2 + 3 * D)) * 108 / 3125;
	(void)m;
	/* depth is blended as a cubic: its error is the cubic's, eb (in 2^-4 units) */
	return (ea < eb ? eb : eb) * 16;
}

/* Whether the subspan a..b (L pixels) passes the criterion: the blending
** estimate of its order below the tolerance, no closer to a fold than its own
** length (the normal has a square-root branch point at a fold, so the series of
** the blending error converges only inside that radius), and the depth blend
** within 2^-14 of the distance term B / w (keeps the order of surfaces where
** they meet: a relative depth error of 6e-5). */
static int accept(const hyb *h, const endd *a, const endd *b, int L, int step, int64_t dfold, int64_t *err)
{
	int64_t est[3], zt;
	unsigned m = h->order <= 1 ? 1 : h->order <= 3 ? 2 : 3;
	estimates(a, b, L, step, est);
	/* the linear blend: its difference to the cubic; the cubic and the quintic:
	** the cubic's difference to the quintic, e3 (the quintic's own next term needs
	** N''', which the end data do not have; the series-ratio extrapolation
	** e3^2 / e1 proved unreliable, README "The hybrid criterion"), with a
	** safety of 5 / 4 */
	*err = (m == 1 ? est[0] : est[1]) + (m == 1 ? est[0] : est[1]) / 4;
	if ((int64_t)L * PL_Q16_ONE > dfold)
		return 0;
	if (*err > h->tol)
		return 0;
	(void)zt;
	return zest(a, b, L, step, m) <= (int64_t)((uint64_t)(a->zb > b->zb ? b->zb : a->zb) >> 14);
}

#define HSTACK 12
#ifndef HYB_SHORT_N
#define HYB_SHORT_N 12
#endif
#ifndef HYB_PIX_L
#define HYB_PIX_L 4
#endif


static void hyb_span(psurf *ps, const ps_piece *pc, const ps_span *sp)
{
	const hyb *h = ps->mctx;
	int32_t p0 = pl_px_ceil(sp->xl), p1 = pl_px_ceil(sp->xr) - 1, xs, xe, step;
	int ltr, n;
	endd *stk = ps->xscr, cur;
	int sp_n = 0;
	if (p0 < 0)
		p0 = 0;
	if (p1 > ps->fr->width - 1)
		p1 = ps->fr->width - 1;
	if (p0 > p1)
		return;
	ltr = sp->kl == PS_END_EDGE || sp->kr != PS_END_EDGE;
	step = ltr ? 1 : -1;
	xs = ltr ? p0 : p1;
	xe = ltr ? p1 : p0;
	n = (xe - xs) * step;
	if (n <= HYB_SHORT_N && h->adaptive) {
		/* a span of at most three pixels: every pixel exactly (cheaper than ends) */
		ps_pixels(ps, pc, sp);
		return;
	}
	/* the two exact ends, each from its own crossing */
	if (end_from(ps, pc, sp, ltr ? sp->kl : sp->kr, ltr ? sp->ul : sp->ur, ltr ? sp->vl : sp->vr,
	             ltr ? sp->xl : sp->xr, xs, &cur)) {
		/* no exact end (a long walk from an end far off screen): pixel by pixel */
		ps->n_newton_fail++;
		ps_pixels(ps, pc, sp);
		return;
	}
	if (n == 0) {
		emit_exact(ps, pc, &cur, xs);
		return;
	}
	if (end_from(ps, pc, sp, ltr ? sp->kr : sp->kl, ltr ? sp->ur : sp->ul, ltr ? sp->vr : sp->vl,
	             ltr ? sp->xr : sp->xl, xe, &stk[0])) {
		ps->n_newton_fail++;
		ps_pixels(ps, pc, sp);
		return;
	}
	sp_n = 1;
	if (!h->adaptive) {
		/* blend: one subspan, the whole span (eq. 6.2 as the thesis states it) */
		emit_blend(ps, pc, &cur, &stk[0], xs, n, step, h->order);
		emit_exact(ps, pc, &stk[0], xe);
		return;
	}
	/* hybrid: binary subdivision of the span until every subspan passes the
	** criterion; every end computed is the end of a subspan drawn */
	while (sp_n > 0) {
		endd *top = &stk[sp_n - 1];
		int32_t xt = (int32_t)pl_fsar(top->x, 16), xc0 = (int32_t)pl_fsar(cur.x, 16);
		int L = (xt - xc0) * step;
		int64_t err, dfold = INT64_MAX;
		/* distance of the subspan from the span's folds */
		if (sp->kl == PS_END_FOLD) {
			int64_t d = (ltr ? cur.x : top->x) - sp->xl;
			if (d < dfold)
				dfold = d;
		}
		if (sp->kr == PS_END_FOLD) {
			int64_t d = sp->xr - (ltr ? top->x : cur.x);
			if (d < dfold)
				dfold = d;
		}
		if (L > 1 && ps_hidden_px(ps, pc, ltr ? xc0 : xt + 1, ltr ? xt : xc0 + 1)) {
			/* every pixel of the subspan is behind what the row already holds */
			cur = *top;
			sp_n--;
			continue;
		}
		if (L <= 1 || accept(h, &cur, top, L, step, dfold, &err)) {
			if (L <= 1)
				emit_exact(ps, pc, &cur, xc0);
			else
				emit_blend(ps, pc, &cur, top, xc0, L, step, h->order);
			cur = *top;
			sp_n--;
			continue;
		}
		if (L <= HYB_PIX_L) {
			/* a short subspan that fails: its pixels exactly, one by one (eq. 6.1
			** with delta = one pixel costs less than the ends a split needs),
			** each from the quintic Hermite of (u, v) through both ends, which
			** lands close enough for Newton to finish in one or two steps */
			ps_span part = *sp;
			int i;
			unsigned bits = ps->xm->px_bits ? ps->xm->px_bits : 14;
			pl_q30 lu = cur.u, lv = cur.v;
			int64_t xi = 0;
			emit_exact(ps, pc, &cur, xc0);
			for (i = 1; i < L; i++) {
				ps_pt q;
				pl_q30 nq[3];
				xi = (int64_t)(xc0 + step * i) * PL_Q16_ONE + PL_Q16_ONE / 2;
				predict_mid(&cur, top, L, i, step, &q);
				if (ps_solve_bits(ps, pc, xi, 1, sp->side, 4, bits, 0, &q))
					break;
				ps_normal(ps, pc, &q.f, nq);
				ps_frag_next(ps, pc, xc0 + step * i, ps_depth(ps, pc, &q.f), nq, q.u, q.v);
				lu = q.u;
				lv = q.v;
			}
			if (i < L) {
				/* pixel i and the rest by ps_pixels' walk, from the last one solved */
				if (ltr) {
					part.xl = xi;
					part.xr = top->x;              /* up to the pixel before top */
					part.ul = lu;
					part.vl = lv;
				} else {
					part.xl = top->x + 1;          /* from the pixel after top */
					part.xr = xi + 1;
					part.ul = top->u;
					part.vl = top->v;
				}
				part.ur = ltr ? top->u : lu;
				part.vr = ltr ? top->v : lv;
				part.kl = part.kr = PS_END_EDGE;
				ps_pixels(ps, pc, &part);
			}
			cur = *top;
			sp_n--;
			continue;
		}
		if (sp_n >= HSTACK || (size_t)(sp_n + 1) * sizeof(endd) > ps->xscr_bytes)
			goto pixels;
		{
			/* the middle pixel, predicted from the nearer end */
			int32_t xm = xc0 + step * (L / 2);
			int64_t xmc = (int64_t)xm * PL_Q16_ONE + PL_Q16_ONE / 2;
			endd *mid = &stk[sp_n];
			ps_pt q;
			predict_mid(&cur, top, L, L / 2, step, &q);
			if (solve_end(ps, pc, xmc, sp->side, &q, mid)) {
				predict(&cur, xmc, &q);
				if (solve_end(ps, pc, xmc, sp->side, &q, mid)) {
					predict(top, xmc, &q);
					if (solve_end(ps, pc, xmc, sp->side, &q, mid))
						goto pixels;
				}
			}
			sp_n++;
		}
	}
	emit_exact(ps, pc, &cur, xe);
	return;
pixels:
	{
		/* fall back to exact pixels from cur to the end */
		ps_span rest = *sp;
		ps->n_newton_fail++;
		if (ltr) {
			rest.xl = cur.x;
			rest.ul = cur.u;
			rest.vl = cur.v;
			rest.kl = PS_END_EDGE;
		} else {
			rest.xr = cur.x + 1;
			rest.ur = cur.u;
			rest.vr = cur.v;
			rest.kr = PS_END_EDGE;
		}
		ps_pixels(ps, pc, &rest);
	}
}

/* tol_deg (Q16 degrees) in radians, Q30. */
static int64_t tol_rad(pl_q16 deg)
{
	/* pi / 180 = 0.017453292519943295 */
	return (int64_t)deg * 18740330 >> 16;     /* 18740330 = pi / 180 * 2^30 */
}

#ifndef HYB_PX_BITS
#define HYB_PX_BITS 12
#endif
static const ps_xmethod hyb_x = { hyb_span, 0, HYB_PX_BITS };

static int blend_render(pl_frame *fr)
{
	hyb h;
	h.order = fr->opts->blend_order ? fr->opts->blend_order : 3;
	h.adaptive = 0;
	h.tol = 0;
	if (h.order != 1 && h.order != 3 && h.order != 5)
		return PL_ERR_ARG;
	return ps_render(fr, &hyb_x, &h);
}

static int hybrid_render(pl_frame *fr)
{
	hyb h;
	h.order = fr->opts->blend_order ? fr->opts->blend_order : 5;
	h.adaptive = 1;
	h.tol = tol_rad(fr->opts->tol_deg ? fr->opts->tol_deg : PL_Q16_ONE / 10);
	if (h.order != 1 && h.order != 3 && h.order != 5)
		return PL_ERR_ARG;
	if (h.tol < 1)
		h.tol = 1;
	return ps_render(fr, &hyb_x, &h);
}

const pl_method pl_method_blend = {
	"blend", PL_M_MESHES | PL_M_PATCHES | PL_M_STREAMS | PL_M_RESOLVE | PL_M_NORMALS, blend_render, ps_arena_bytes
};

const pl_method pl_method_hybrid = {
	"hybrid", PL_M_MESHES | PL_M_PATCHES | PL_M_STREAMS | PL_M_RESOLVE | PL_M_NORMALS, hybrid_render, ps_arena_bytes
};
