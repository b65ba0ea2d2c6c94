/* The Y scan of one piece on one row (psurf.h, part 2) and the tools every X
** scan shares: Newton on a pixel (eq. 6.1), the first pixel next to a fold, the
** derivatives along the row, exact normals and depths. */
#include "psurf.h"
#define DBG(...) ((void)0)

static inline int sgn64(int64_t v)
{
	return (v > 0) - (v < 0);
}

/* ---- arithmetic ---------------------------------------------------------------- */

PL_FINLINE int64_t ratio(int64_t num, int64_t den, unsigned lim)
{
	/* lim in [30, 60] */
	uint64_t un = ps_abs64(num), ud = ps_abs64(den), qi, r, fr, q, cap = (uint64_t)1 << lim;
	int neg = (num < 0) != (den < 0);
	unsigned db;
	if (!ud)
		return 0;
	qi = un / ud;
	r = un % ud;
	if (qi >= ((uint64_t)1 << (lim - 30)))
		return neg ? -(int64_t)cap : (int64_t)cap;
	db = pl_bitlen64(ud);
	if (db > 33) {
		r >>= db - 33;
		ud >>= db - 33;
	}
	fr = ((r << 30) + ud / 2) / ud;        /* r <= ud < 2^33 */
	q = (qi << 30) + fr;
	if (q > cap)
		q = cap;
	return neg ? -(int64_t)q : (int64_t)q;
}

int64_t ps_ratio(int64_t num, int64_t den, unsigned lim)
{
	return ratio(num, den, lim);
}

/* (inlined: the Newton step's two quotients) */
PL_FINLINE int32_t ratio_q30(int64_t num, int64_t den)
{
	int64_t q = ratio(num, den, 31);
	return (int32_t)(q > INT32_MAX ? INT32_MAX : q < INT32_MIN ? INT32_MIN : q);
}

int32_t ps_ratio_q30(int64_t num, int64_t den)
{
	int64_t q = ps_ratio(num, den, 31);
	return (int32_t)(q > INT32_MAX ? INT32_MAX : q < INT32_MIN ? INT32_MIN : q);
}

int64_t ps_proj_q16(int64_t num, int64_t w)
{
	uint64_t m = ps_abs64(num) | (uint64_t)w;
	unsigned b = pl_bitlen64(m);
	if (w <= 0)
		return 0;
	if (b > 46) {
		num = pl_fsar(num, b - 46);
		w = pl_fsar(w, b - 46);
		if (w <= 0)
			w = 1;
	}
	return (num * PL_Q16_ONE) / w;
}

/* ---- vectors at an evaluated point --------------------------------------------------- */

PL_FINLINE int fit_bits(const int32_t *const *v, int n, int bits)
{
	uint32_t m = 0;
	int i, k;
	for (i = 0; i < n; i++)
		for (k = 0; k < 3; k++)
			m |= (uint32_t)(v[i][k] < 0 ? -(int64_t)v[i][k] : v[i][k]);
	k = (int)pl_bitlen64(m) - bits;
	return k > 0 ? k : 0;
}

PL_FINLINE void shr3(const int32_t *v, int n, int64_t o[3])
{
	int k;
	for (k = 0; k < 3; k++)
		o[k] = n ? pl_fsar(v[k], (unsigned)n) : v[k];
}

PL_FINLINE int64_t det3(const int64_t a[3], const int64_t b[3], const int64_t c[3])
{
	return a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
	       a[2] * (b[0] * c[1] - b[1] * c[0]);
}

static void cross64(const int64_t a[3], const int64_t b[3], int64_t o[3])
{
	o[0] = a[1] * b[2] - a[2] * b[1];
	o[1] = a[2] * b[0] - a[0] * b[2];
	o[2] = a[0] * b[1] - a[1] * b[0];
}

static int64_t dot64(const int64_t a[3], const int64_t b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void ps_sil_grad(const pl_fpoint *f, int64_t *S, int64_t *Su, int64_t *Sv)
{
	/* S = P . (P_s x R), S_s = P . (P_ss x R + P_s x R_s),
	** S_t = P_t . (P_s x R) + P . (P_st x R + P_s x R_t); crosses of 30-bit
	** operands, brought to 30 bits with one common shift, dotted with P and P_t
	** (both in P's scale) */
	const int32_t *p0[1], *dv[6];
	int a, d, k, i;
	int64_t P[3], Pt[3], Ps[3], Pss[3], Pst[3], R[3], Rs[3], Rt[3], c[3][3], t[3];
	uint64_t m = 0;
	p0[0] = f->d[PL_FD_P];
	dv[0] = f->d[PL_FD_S];
	dv[1] = f->d[PL_FD_SS];
	dv[2] = f->d[PL_FD_ST];
	dv[3] = f->r[PL_FR_R];
	dv[4] = f->r[PL_FR_S];
	dv[5] = f->r[PL_FR_T];
	a = fit_bits(p0, 1, 30);
	d = fit_bits(dv, 6, 30);
	shr3(f->d[PL_FD_P], a, P);
	shr3(f->d[PL_FD_T], a, Pt);
	shr3(f->d[PL_FD_S], d, Ps);
	shr3(f->d[PL_FD_SS], d, Pss);
	shr3(f->d[PL_FD_ST], d, Pst);
	shr3(f->r[PL_FR_R], d, R);
	shr3(f->r[PL_FR_S], d, Rs);
	shr3(f->r[PL_FR_T], d, Rt);
	cross64(Ps, R, c[0]);
	cross64(Pss, R, c[1]);
	cross64(Ps, Rs, t);
	for (i = 0; i < 3; i++)
		c[1][i] = pl_fsar(c[1][i], 1) + pl_fsar(t[i], 1);
	cross64(Pst, R, c[2]);
	cross64(Ps, Rt, t);
	for (i = 0; i < 3; i++)
		c[2][i] = pl_fsar(c[2][i], 1) + pl_fsar(t[i], 1);
	/* c[0] is at twice the scale of c[1], c[2]: one more bit for it */
	for (i = 0; i < 3; i++) {
		c[0][i] = pl_fsar(c[0][i], 1);
		m |= ps_abs64(c[0][i]) | ps_abs64(c[1][i]) | ps_abs64(c[2][i]);
	}
	k = (int)pl_bitlen64(m) - 30;
	if (k > 0)
		for (i = 0; i < 3; i++) {
			c[0][i] = pl_fsar(c[0][i], (unsigned)k);
			c[1][i] = pl_fsar(c[1][i], (unsigned)k);
			c[2][i] = pl_fsar(c[2][i], (unsigned)k);
		}
	*S = dot64(P, c[0]);
	*Su = dot64(P, c[1]);
	*Sv = pl_fsar(dot64(Pt, c[0]), 1) + pl_fsar(dot64(P, c[2]), 1);
	*Su = pl_fsar(*Su, 1);
	*S = pl_fsar(*S, 1);
}

PL_FINLINE int sign_s(const pl_fpoint *f)
{
	const int32_t *p0[1], *dv[2];
	int64_t P[3], Ps[3], R[3];
	int a, d;
	p0[0] = f->d[PL_FD_P];
	dv[0] = f->d[PL_FD_S];
	dv[1] = f->r[PL_FR_R];
	a = fit_bits(p0, 1, 20);
	d = fit_bits(dv, 2, 20);
	shr3(f->d[PL_FD_P], a, P);
	shr3(f->d[PL_FD_S], d, Ps);
	shr3(f->r[PL_FR_R], d, R);
	return sgn64(det3(P, Ps, R));
}

int ps_sign_s(const pl_fpoint *f)
{
	return sign_s(f);
}

int64_t ps_x_of(const ps_piece *pc, const pl_fpoint *f)
{
	return ps_ox16(pc) +
	       ps_proj_q16((int64_t)f->d[PL_FD_P][0] * ((int64_t)1 << pc->kw), f->d[PL_FD_P][2]);
}

int64_t ps_y_of(const ps_piece *pc, const pl_fpoint *f)
{
	return (int64_t)pc->oy * PL_Q16_ONE +
	       ps_proj_q16((int64_t)f->d[PL_FD_P][1] * ((int64_t)1 << pc->kw), f->d[PL_FD_P][2]);
}

pl_depth ps_depth(const psurf *ps, const ps_piece *pc, const pl_fpoint *f)
{
	int64_t w = f->d[PL_FD_P][2];
	int sh = pc->fp.sh - 16 - pc->kw;
	if (sh > 0)
		w = w > ((int64_t)INT32_MAX >> sh) ? INT32_MAX : w * ((int64_t)1 << sh);
	else if (sh < 0)
		w = pl_rshr64(w, (unsigned)-sh);
	if (w > INT32_MAX)
		w = INT32_MAX;
	if (w < 1)
		w = 1;
	return pl_camera_depth(&ps->fr->cam, (pl_q16)w);
}

int ps_normal(const psurf *ps, const ps_piece *pc, const pl_fpoint *f, pl_q30 n[3])
{
	const int32_t *a[1], *b[1];
	int64_t u[3], v[3], m[3], e[3];
	int sa, sb, sm;
	const pl_camera *c = &ps->fr->cam;
	a[0] = f->d[PL_FD_S];
	b[0] = f->r[PL_FR_R];
	sa = fit_bits(a, 1, 30);
	sb = fit_bits(b, 1, 30);
	shr3(f->d[PL_FD_S], sa, u);
	shr3(f->r[PL_FR_R], sb, v);
	m[0] = u[1] * v[2] - u[2] * v[1];
	m[1] = u[2] * v[0] - u[0] * v[2];
	m[2] = u[0] * v[1] - u[1] * v[0];
	sm = (int)pl_bitlen64(ps_abs64(m[0]) | ps_abs64(m[1]) | ps_abs64(m[2])) - 30;
	if (sm > 0) {
		m[0] = pl_fsar(m[0], (unsigned)sm);
		m[1] = pl_fsar(m[1], (unsigned)sm);
		m[2] = pl_fsar(m[2], (unsigned)sm);
	}
	/* eye normal = M^T m for P'' = M e, M = D T A: A = [F 0 -cx; 0 -F -cy; 0 0 -1],
	** T = [1 0 -ox; 0 1 -oy; 0 0 1], D = diag(1, 1, 2^kw):
	** (F m_x, -F m_y, (ox - cx) m_x + (oy - cy) m_y - 2^kw m_z) */
	if (pc->kw > 0) {
		m[0] = pl_fsar(m[0], (unsigned)pc->kw);
		m[1] = pl_fsar(m[1], (unsigned)pc->kw);
	}
	e[0] = (int64_t)c->focal * m[0];
	e[1] = -(int64_t)c->focal * m[1];
	e[2] = ((int64_t)pc->ox * PL_Q16_ONE - c->cx) * m[0] + ((int64_t)pc->oy * PL_Q16_ONE - c->cy) * m[1] -
	       m[2] * PL_Q16_ONE;
	if (pl_normalize64_q30(e[0], e[1], e[2], n)) {
		n[0] = n[1] = 0;
		n[2] = PL_Q30_ONE;
		return -1;
	}
	return 0;
}

/* ---- Newton on a pixel ---------------------------------------------------------------- */

/* Residuals and Jacobian of (Xh - x W, Yh - y W) at f, in f's scale. */
typedef struct resid {
	int64_t h, g, hu, hv, gu, gv, w;
} resid;

static inline void residuals(const ps_piece *pc, const pl_fpoint *f, int64_t x, int64_t y, resid *r)
{
	int64_t w = f->d[PL_FD_P][2];
	r->w = w;
	r->h = f->d[PL_FD_P][0] - ps_cwx(pc, x, w);
	r->g = f->d[PL_FD_P][1] - ps_cw(pc, y, pc->oy, w);
	r->hu = f->d[PL_FD_S][0] - ps_cwx(pc, x, f->d[PL_FD_S][2]);
	r->hv = f->d[PL_FD_T][0] - ps_cwx(pc, x, f->d[PL_FD_T][2]);
	r->gu = f->d[PL_FD_S][1] - ps_cw(pc, y, pc->oy, f->d[PL_FD_S][2]);
	r->gv = f->d[PL_FD_T][1] - ps_cw(pc, y, pc->oy, f->d[PL_FD_T][2]);
}

/* The Newton step (du, dv) in Q2.30 for residuals r; 0, or -1 when singular. */
PL_FINLINE int newton_step(const resid *r, int32_t *du, int32_t *dv)
{
	int64_t hu = r->hu, hv = r->hv, gu = r->gu, gv = r->gv, h = r->h, g = r->g, d;
	uint64_t m = ps_abs64(hu) | ps_abs64(hv) | ps_abs64(gu) | ps_abs64(gv);
	int sh = (int)pl_bitlen64(m) - 30;
	if (!m)
		return -1;
	if (sh > 0) {
		hu = pl_fsar(hu, (unsigned)sh);
		hv = pl_fsar(hv, (unsigned)sh);
		gu = pl_fsar(gu, (unsigned)sh);
		gv = pl_fsar(gv, (unsigned)sh);
		h = pl_fsar(h, (unsigned)sh);
		g = pl_fsar(g, (unsigned)sh);
	} else if (sh < 0) {
		int64_t k = (int64_t)1 << -sh;
		hu *= k; hv *= k; gu *= k; gv *= k;
		h = h > (INT64_MAX >> -sh) ? INT64_MAX >> 2 : h < -(INT64_MAX >> -sh) ? -(INT64_MAX >> 2) : h * k;
		g = g > (INT64_MAX >> -sh) ? INT64_MAX >> 2 : g < -(INT64_MAX >> -sh) ? -(INT64_MAX >> 2) : g * k;
	}
	if (h > ((int64_t)1 << 31)) h = (int64_t)1 << 31;
	if (h < -((int64_t)1 << 31)) h = -((int64_t)1 << 31);
	if (g > ((int64_t)1 << 31)) g = (int64_t)1 << 31;
	if (g < -((int64_t)1 << 31)) g = -((int64_t)1 << 31);
	d = hu * gv - hv * gu;
	if (!d)
		return -1;
	*du = ratio_q30(hv * g - gv * h, d);
	*dv = ratio_q30(gu * h - hu * g, d);
	return 0;
}

static inline pl_q30 clamp01(int64_t v)
{
	return (pl_q30)(v < 0 ? 0 : v > PL_Q30_ONE ? PL_Q30_ONE : v);
}

int ps_solve(const psurf *ps, const ps_piece *pc, int64_t x, unsigned order, int side,
             int iters, ps_pt *p)
{
	return ps_solve_bits(ps, pc, x, order, side, iters, 14, 0, p);
}

int ps_solve_bits(const psurf *ps, const ps_piece *pc, int64_t x, unsigned order, int side,
                  int iters, unsigned bits, int evaluated, ps_pt *p)
{
	int it, last = 0;
	pl_q30 pu = p->u, pv = p->v;
	p->order = order;
	p->x = x;
	for (it = 0; it < iters; it++) {
		resid r;
		int32_t du, dv;
		int ok, near;
		if (it > 0 || !evaluated)
			pl_fpatch_eval(&pc->fp, p->u, p->v, order, &p->f);
		if (side && it > 0 && sign_s(&p->f) == -side) {
			/* crossed the fold: back half way */
			p->u = pu + (pl_q30)(((int64_t)p->u - pu) / 2);
			p->v = pv + (pl_q30)(((int64_t)p->v - pv) / 2);
			continue;
		}
		residuals(pc, &p->f, x, ps->yc, &r);
		/* converged: within 2^-14 pixels (the evaluation is then that of the
		** result, to the precision of the normal) */
		ok = ps_small(pc, r.h, r.w, bits) && ps_small(pc, r.g, r.w, bits);
		near = !ok && bits > 10 && ps_small(pc, r.h, r.w, 10) && ps_small(pc, r.g, r.w, 10);
		if (near && last)
			return 0;        /* the evaluation's noise allows no better */
		if (newton_step(&r, &du, &dv))
			return ok || near ? 0 : -1;
		/* trust region: a quarter of the parameter range */
		if (du > PL_Q30_ONE / 4) du = PL_Q30_ONE / 4;
		if (du < -PL_Q30_ONE / 4) du = -PL_Q30_ONE / 4;
		if (dv > PL_Q30_ONE / 4) dv = PL_Q30_ONE / 4;
		if (dv < -PL_Q30_ONE / 4) dv = -PL_Q30_ONE / 4;
		pu = p->u;
		pv = p->v;
		p->u = clamp01((int64_t)p->u + du);
		p->v = clamp01((int64_t)p->v + dv);
		if (ok)
			return 0;
		/* within 2^-10 pixels: one more step, and its evaluation is the result */
		last = near;
	}
	return -1;
}

int ps_newton_once(const psurf *ps, const ps_piece *pc, ps_pt *p, unsigned bits)
{
	resid r;
	int32_t du, dv;
	residuals(pc, &p->f, p->x, ps->yc, &r);
	if (!ps_small(pc, r.h, r.w, bits) || !ps_small(pc, r.g, r.w, bits) || newton_step(&r, &du, &dv))
		return -1;
	p->u = clamp01((int64_t)p->u + du);
	p->v = clamp01((int64_t)p->v + dv);
	return 0;
}

void ps_row_derivs(const psurf *ps, const ps_piece *pc, const ps_pt *p, int second, int64_t d1[2], int64_t d2[2])
{
	const pl_fpoint *f = &p->f;
	resid r;
	int64_t d, hu, hv, gu, gv, w, u1, v1;
	uint64_t m;
	int sh;
	residuals(pc, f, p->x, ps->yc, &r);
	hu = r.hu; hv = r.hv; gu = r.gu; gv = r.gv; w = r.w;
	m = ps_abs64(hu) | ps_abs64(hv) | ps_abs64(gu) | ps_abs64(gv);
	sh = (int)pl_bitlen64(m) - 30;
	if (sh > 0) {
		hu = pl_fsar(hu, (unsigned)sh);
		hv = pl_fsar(hv, (unsigned)sh);
		gu = pl_fsar(gu, (unsigned)sh);
		gv = pl_fsar(gv, (unsigned)sh);
		w = pl_fsar(w, (unsigned)sh);
	}
	d = hu * gv - hv * gu;
	if (!d) {
		d1[0] = d1[1] = d2[0] = d2[1] = 0;
		return;
	}
	/* J (u', v') = (W'' / 2^kw, 0): dH/dx = -W'' / 2^kw at fixed (u, v) */
	u1 = pl_fsar(ratio(w * gv, d, 56), (unsigned)pc->kw);
	v1 = pl_fsar(ratio(-w * gu, d, 56), (unsigned)pc->kw);
	if (u1 > ((int64_t)1 << 50)) u1 = (int64_t)1 << 50;
	if (u1 < -((int64_t)1 << 50)) u1 = -((int64_t)1 << 50);
	if (v1 > ((int64_t)1 << 50)) v1 = (int64_t)1 << 50;
	if (v1 < -((int64_t)1 << 50)) v1 = -((int64_t)1 << 50);
	d1[0] = u1;
	d1[1] = v1;
	if (!second)
		return;
	{
		/* J (u'', v'') = -(H2, G2): H2 = H_uu u'^2 + 2 H_uv u'v' + H_vv v'^2
		** - 2 (W_u u' + W_v v'), G2 = G_uu u'^2 + 2 G_uv u'v' + G_vv v'^2, formed as
		** H2 2^16, G2 2^16 in f's scale (operands reduced by 7 bits each) */
		int64_t x = p->x, y = ps->yc;
		int64_t huu = f->d[PL_FD_SS][0] - ps_cwx(pc, x, f->d[PL_FD_SS][2]);
		int64_t huv = f->d[PL_FD_ST][0] - ps_cwx(pc, x, f->d[PL_FD_ST][2]);
		int64_t hvv = f->d[PL_FD_TT][0] - ps_cwx(pc, x, f->d[PL_FD_TT][2]);
		int64_t guu = f->d[PL_FD_SS][1] - ps_cw(pc, y, pc->oy, f->d[PL_FD_SS][2]);
		int64_t guv = f->d[PL_FD_ST][1] - ps_cw(pc, y, pc->oy, f->d[PL_FD_ST][2]);
		int64_t gvv = f->d[PL_FD_TT][1] - ps_cw(pc, y, pc->oy, f->d[PL_FD_TT][2]);
		int64_t wu = f->d[PL_FD_S][2], wv = f->d[PL_FD_T][2];
		/* u', v' (Q30 per pixel) at most 2^31 (2 per pixel: beyond, a fold), so
		** their products fit 64 bits */
		int64_t a = u1 > ((int64_t)1 << 31) ? (int64_t)1 << 31 : u1 < -((int64_t)1 << 31) ? -((int64_t)1 << 31) : u1;
		int64_t b = v1 > ((int64_t)1 << 31) ? (int64_t)1 << 31 : v1 < -((int64_t)1 << 31) ? -((int64_t)1 << 31) : v1;
		int64_t aa = pl_fsar(a * a, 30 + 7), ab = pl_fsar(a * b, 30 + 7), bb = pl_fsar(b * b, 30 + 7);
		int64_t hh, gg;
		uint64_t mm;
		int k;
		hh = pl_fsar(huu, 7) * aa + 2 * pl_fsar(huv, 7) * ab + pl_fsar(hvv, 7) * bb -
		     2 * pl_fsar(pl_fsar(wu, 7) * pl_fsar(a, 7) + pl_fsar(wv, 7) * pl_fsar(b, 7), (unsigned)pc->kw);
		gg = pl_fsar(guu, 7) * aa + 2 * pl_fsar(guv, 7) * ab + pl_fsar(gvv, 7) * bb;
		if (sh > 0) {
			hh = pl_fsar(hh, (unsigned)sh);
			gg = pl_fsar(gg, (unsigned)sh);
		}
		/* u'' 2^30 = (hv gg - gv hh) / d * 2^30 / 2^16, with (hh, gg) reduced by k */
		mm = ps_abs64(hh) | ps_abs64(gg);
		k = (int)pl_bitlen64(mm) - 31;
		if (k < 0)
			k = 0;
		hh = pl_fsar(hh, (unsigned)k);
		gg = pl_fsar(gg, (unsigned)k);
		d2[0] = ratio(hv * gg - gv * hh, d, 56);
		d2[1] = ratio(gu * hh - hu * gg, d, 56);
		k -= 16;
		if (k < 0) {
			d2[0] = pl_fsar(d2[0], (unsigned)-k);
			d2[1] = pl_fsar(d2[1], (unsigned)-k);
		} else if (k > 0) {
			int64_t lim = (int64_t)1 << (56 - (k > 50 ? 50 : k));
			d2[0] = d2[0] > lim ? (int64_t)1 << 56 : d2[0] < -lim ? -((int64_t)1 << 56) : d2[0] * ((int64_t)1 << k);
			d2[1] = d2[1] > lim ? (int64_t)1 << 56 : d2[1] < -lim ? -((int64_t)1 << 56) : d2[1] * ((int64_t)1 << k);
		}
	}
}

/* ---- the first pixel next to a fold ------------------------------------------------- */

/* Moves (u, v) onto the row's level curve Yh - y W = 0 along its gradient. */
static void onto_level(const psurf *ps, const ps_piece *pc, pl_q30 *u, pl_q30 *v, pl_fpoint *f, int iters)
{
	int it;
	for (it = 0; it < iters; it++) {
		int64_t w, g, gu, gv, den;
		uint64_t m;
		int sh;
		pl_fpatch_eval(&pc->fp, *u, *v, 1, f);
		w = f->d[PL_FD_P][2];
		g = f->d[PL_FD_P][1] - ps_cw(pc, ps->yc, pc->oy, w);
		gu = f->d[PL_FD_S][1] - ps_cw(pc, ps->yc, pc->oy, f->d[PL_FD_S][2]);
		gv = f->d[PL_FD_T][1] - ps_cw(pc, ps->yc, pc->oy, f->d[PL_FD_T][2]);
		m = ps_abs64(gu) | ps_abs64(gv);
		if (!m)
			return;
		sh = (int)pl_bitlen64(m) - 30;
		if (sh > 0) {
			gu = pl_fsar(gu, (unsigned)sh);
			gv = pl_fsar(gv, (unsigned)sh);
			g = pl_fsar(g, (unsigned)sh);
		}
		if (g > ((int64_t)1 << 31)) g = (int64_t)1 << 31;
		if (g < -((int64_t)1 << 31)) g = -((int64_t)1 << 31);
		den = gu * gu + gv * gv;
		*u = clamp01((int64_t)*u + ps_ratio_q30(-g * gu, den));
		*v = clamp01((int64_t)*v + ps_ratio_q30(-g * gv, den));
	}
	/* f is the evaluation before the last step (close enough for the callers) */
}

int ps_from_fold(const psurf *ps, const ps_piece *pc, pl_q30 uf, pl_q30 vf, int64_t xf,
                 int64_t x, int side, unsigned order, ps_pt *p)
{
	pl_fpoint f;
	int64_t S, Su, Sv, gu, gv, ds, dx0, dx = x - xf, sig;
	pl_q30 t[3], du, dv, qu, qv;
	const int64_t s0 = (int64_t)1 << 20;     /* probe: 2^-10 of the parameter range */
	pl_fpatch_eval(&pc->fp, uf, vf, 2, &f);
	ps_sil_grad(&f, &S, &Su, &Sv);
	gu = f.d[PL_FD_S][1] - ps_cw(pc, ps->yc, pc->oy, f.d[PL_FD_S][2]);
	gv = f.d[PL_FD_T][1] - ps_cw(pc, ps->yc, pc->oy, f.d[PL_FD_T][2]);
	if (pl_normalize64_q30(gv, -gu, 0, t)) {
		t[0] = PL_Q30_ONE;
		t[1] = 0;
	}
	/* into the side where S has the sign `side`: S grows along T at grad S . T */
	{
		int b = (int)pl_bitlen64(ps_abs64(Su) | ps_abs64(Sv)) - 30;
		if (b > 0) {
			Su = pl_fsar(Su, (unsigned)b);
			Sv = pl_fsar(Sv, (unsigned)b);
		}
		ds = Su * t[0] + Sv * t[1];
	}
	if ((ds < 0) != (side < 0)) {
		t[0] = -t[0];
		t[1] = -t[1];
	}
	du = t[0];
	dv = t[1];
	qu = clamp01((int64_t)uf + pl_fsar(du * s0, 30));
	qv = clamp01((int64_t)vf + pl_fsar(dv * s0, 30));
	onto_level(ps, pc, &qu, &qv, &f, 2);
	dx0 = ps_x_of(pc, &f) - xf;
	sig = s0 * 4;
	if (dx0 && (dx0 < 0) == (dx < 0)) {
		/* x - xf ~ k sigma^2 near a fold: sigma = s0 sqrt(dx / dx0) */
		uint64_t r = (ps_abs64(dx) << 24) / ps_abs64(dx0);
		uint64_t sq = pl_isqrt64(r);               /* Q12 */
		sig = (int64_t)((sq * (uint64_t)s0) >> 12);
		if (sig > PL_Q30_ONE / 4)
			sig = PL_Q30_ONE / 4;
	}
	p->u = clamp01((int64_t)uf + pl_fsar(du * sig, 30));
	p->v = clamp01((int64_t)vf + pl_fsar(dv * sig, 30));
	return ps_solve(ps, pc, x, order, side, 10, p);
}

/* ---- span ends on one row ----------------------------------------------------------- */

typedef struct rend {
	int64_t x;
	pl_q30 u, v;
	int8_t dir;                /* +1: the span goes right from here (a left end) */
	uint8_t kind, reg;
} rend;

static void edge_uv2(int e, pl_q30 u, pl_q30 *s, pl_q30 *t)
{
	switch (e) {
	case 0: *s = u; *t = 0; break;
	case 1: *s = PL_Q30_ONE; *t = u; break;
	case 2: *s = u; *t = PL_Q30_ONE; break;
	default: *s = 0; *t = u; break;
	}
}

static uint8_t region_of(const ps_sil *sl, int e, pl_q30 u)
{
	ps_beta b = ps_beta_of(e, u);
	unsigned k = 0;
	while (k < sl->nrb && sl->rb[k] <= b)
		k++;
	return sl->rl[k];
}

static inline int64_t edge_g(const ps_piece *pc, const int32_t ec[3][4], pl_q30 u, int64_t yc,
                             int64_t *dg, int64_t *w)
{
	int32_t a, da, b, db;
	pl_fcubic_eval(ec[1], u, &a, &da);
	pl_fcubic_eval(ec[2], u, &b, &db);
	*w = b;
	*dg = da - ps_cw(pc, yc, pc->oy, db);
	return a - ps_cw(pc, yc, pc->oy, b);
}

/* The row's crossing of an edge piece: 0 and the end in *r, or -1. */
static int edge_cross(const psurf *ps, const ps_piece *pc, const ps_sil *sl, const ps_edgep *ep,
                      const int32_t ec[3][4], rend *r)
{
	int64_t yc = ps->yc, ga, gb, g, dg, w, dgb, wb;
	pl_q30 a = (pl_q30)((uint32_t)ep->u0 << 15), b = (pl_q30)((uint32_t)ep->u1 << 15), u;
	int it, sgs, e = ep->e;
	int32_t xh, dxh;
	ga = edge_g(pc, ec, a, yc, &dg, &w);
	gb = edge_g(pc, ec, b, yc, &dgb, &wb);
	if (ga == 0) {
		u = a;
	} else if (gb == 0) {
		u = b;
	} else if ((ga < 0) == (gb < 0)) {
		/* no sign change (a tangency rounded away): accept a near-zero end */
		if (ps_abs64(ga) <= ps_abs64(gb)) {
			if (!ps_small(pc, ga, w, 8))
				return -1;
			u = a;
		} else {
			if (!ps_small(pc, gb, wb, 8))
				return -1;
			u = b;
		}
	} else {
		/* safeguarded Newton (eq. 5.5) in the bracket [a, b] */
		u = a + pl_fmul(b - a, ps_ratio_q30(ga, ga - gb));
		if (u <= a || u >= b)
			u = a + (b - a) / 2;
		for (it = 0; it < 30; it++) {
			pl_q30 un;
			g = edge_g(pc, ec, u, yc, &dg, &w);
			if (ps_small(pc, g, w, 13) || b - a < 4)
				break;
			if ((g < 0) == (ga < 0)) {
				a = u;
				ga = g;
			} else {
				b = u;
			}
			un = dg ? (pl_q30)((int64_t)u - ps_ratio_q30(g, dg)) : a + (b - a) / 2;
			if (un <= a || un >= b)
				un = a + (b - a) / 2;
			u = un;
		}
	}
	g = edge_g(pc, ec, u, yc, &dg, &w);
	if (w <= 0 || dg == 0)
		return -1;
	pl_fcubic_eval(ec[0], u, &xh, &dxh);
	r->x = ps_ox16(pc) + ps_proj_q16((int64_t)xh * ((int64_t)1 << pc->kw), w);
	edge_uv2(e, u, &r->u, &r->v);
	r->kind = PS_END_EDGE;
	r->reg = sl ? region_of(sl, e, u) : 0;
	sgs = ((pc->regsign >> r->reg) & 1) ? 1 : -1;
	/* along T = (G_v, -G_u) x grows at the rate S / W^2: orient T inwards */
	if (e == 0 || e == 1)
		r->dir = (int8_t)(dg > 0 ? -sgs : sgs);
	else
		r->dir = (int8_t)(dg > 0 ? sgs : -sgs);
	return 0;
}

/* Start of the contour piece sp at the row: linear (or, approximate silhouettes,
** cubic Hermite) interpolation of the traced samples in y. */
static void sil_start(const ps_sil *sl, const ps_silp *sp, int64_t yc, int cubic, pl_q30 *u, pl_q30 *v)
{
	int lo = 0, hi = sp->n - 1;
	const ps_samp *s = sl->samp + sp->first;
	int64_t y0, y1, t;
	/* binary search: s[lo].y <= yc <= s[hi].y along the monotonic direction */
	while (hi - lo > 1) {
		int mid = (lo + hi) / 2;
		if ((s[mid].y <= yc) == (sp->inc != 0))
			lo = mid;
		else
			hi = mid;
	}
	y0 = s[lo].y;
	y1 = s[hi].y;
	t = y1 != y0 ? ((yc - y0) * 65536) / (y1 - y0) : 0;
	if (t < 0) t = 0;
	if (t > PL_Q16_ONE) t = PL_Q16_ONE;
	if (!cubic || sp->n < 3) {
		*u = (pl_q30)((int64_t)s[lo].u * 32768 + pl_asr64(((int64_t)s[hi].u - s[lo].u) * t * 32768, 16));
		*v = (pl_q30)((int64_t)s[lo].v * 32768 + pl_asr64(((int64_t)s[hi].v - s[lo].v) * t * 32768, 16));
	} else {
		/* Hermite (Appendix A) with Catmull-Rom tangents in y */
		int a = lo > 0 ? lo - 1 : lo, b = hi < sp->n - 1 ? hi + 1 : hi, c;
		int64_t tt = (t * t) >> 16, ttt = (tt * t) >> 16;
		int64_t h00 = 2 * ttt - 3 * tt + PL_Q16_ONE, h01 = -2 * ttt + 3 * tt;
		int64_t h10 = ttt - 2 * tt + t, h11 = ttt - tt;
		for (c = 0; c < 2; c++) {
			int64_t p0 = c ? s[lo].v : s[lo].u, p1 = c ? s[hi].v : s[hi].u;
			int64_t pa = c ? s[a].v : s[a].u, pb = c ? s[b].v : s[b].u;
			int64_t ya = s[a].y, yb = s[b].y, d0, d1, val;
			/* tangents per unit of the local parameter t (interval y0..y1) */
			d0 = ya != y1 ? (p1 - pa) * (y1 - y0) / (y1 - ya) : 0;
			d1 = yb != y0 ? (pb - p0) * (y1 - y0) / (yb - y0) : 0;
			val = (p0 * h00 + p1 * h01 + d0 * h10 + d1 * h11) >> 1;    /* Q15 * Q16 >> 1 = Q30 */
			if (val < 0) val = 0;
			if (val > PL_Q30_ONE) val = PL_Q30_ONE;
			if (c)
				*v = (pl_q30)val;
			else
				*u = (pl_q30)val;
		}
	}
}

/* The row's crossing of a contour piece (eq. 5.6). Returns 0 or -1. */
static int sil_cross(psurf *ps, const ps_piece *pc, const ps_sil *sl, const ps_silp *sp, rend *r)
{
	pl_q30 u, v;
	pl_fpoint f;
	int64_t S = 0, Su = 0, Sv = 0, gu = 0, gv = 0;
	int it, ok = ps->xm->approx_sil;
	sil_start(sl, sp, ps->yc, ps->xm->approx_sil, &u, &v);
	for (it = 0; it < 12; it++) {
		int64_t w, g, a1, b1, c1, a2, b2, c2, d;
		int s1, s2;
		int32_t du, dv;
		pl_fpatch_eval(&pc->fp, u, v, 2, &f);
		ps_sil_grad(&f, &S, &Su, &Sv);
		w = f.d[PL_FD_P][2];
		g = f.d[PL_FD_P][1] - ps_cw(pc, ps->yc, pc->oy, w);
		gu = f.d[PL_FD_S][1] - ps_cw(pc, ps->yc, pc->oy, f.d[PL_FD_S][2]);
		gv = f.d[PL_FD_T][1] - ps_cw(pc, ps->yc, pc->oy, f.d[PL_FD_T][2]);
		if (ps->xm->approx_sil)
			break;
		/* rows scaled separately to 2^30 */
		s1 = (int)pl_bitlen64(ps_abs64(gu) | ps_abs64(gv)) - 30;
		s2 = (int)pl_bitlen64(ps_abs64(Su) | ps_abs64(Sv)) - 30;
		a1 = gu; b1 = gv; c1 = g; a2 = Su; b2 = Sv; c2 = S;
		if (s1 > 0) {
			a1 = pl_fsar(a1, (unsigned)s1); b1 = pl_fsar(b1, (unsigned)s1); c1 = pl_fsar(c1, (unsigned)s1);
		}
		if (s2 > 0) {
			a2 = pl_fsar(a2, (unsigned)s2); b2 = pl_fsar(b2, (unsigned)s2); c2 = pl_fsar(c2, (unsigned)s2);
		}
		if (c1 > ((int64_t)1 << 31)) c1 = (int64_t)1 << 31;
		if (c1 < -((int64_t)1 << 31)) c1 = -((int64_t)1 << 31);
		if (c2 > ((int64_t)1 << 31)) c2 = (int64_t)1 << 31;
		if (c2 < -((int64_t)1 << 31)) c2 = -((int64_t)1 << 31);
		d = a1 * b2 - b1 * a2;
		if (!d)
			break;
		du = ps_ratio_q30(b1 * c2 - b2 * c1, d);
		dv = ps_ratio_q30(a2 * c1 - a1 * c2, d);
		if (du > PL_Q30_ONE / 16) du = PL_Q30_ONE / 16;
		if (du < -PL_Q30_ONE / 16) du = -PL_Q30_ONE / 16;
		if (dv > PL_Q30_ONE / 16) dv = PL_Q30_ONE / 16;
		if (dv < -PL_Q30_ONE / 16) dv = -PL_Q30_ONE / 16;
		u = clamp01((int64_t)u + du);
		v = clamp01((int64_t)v + dv);
		/* converged: within 2^-12 pixel, or at the resolution of the piece's
		** coefficients (|g| of a unit or two, or 2^-6 pixel after a few steps:
		** Newton then only dithers around the root) */
		if ((ps_small(pc, g, w, 12) || ps_abs64(g) <= 2 || (it >= 3 && ps_small(pc, g, w, 6))) &&
		    du < (1 << 15) && du > -(1 << 15) &&
		    dv < (1 << 15) && dv > -(1 << 15)) {
			ok = 1;
			break;
		}
	}
	if (!ok) {
		ps->n_newton_fail++;
		return -1;
	}
	r->x = ps_x_of(pc, &f);
	r->u = u;
	r->v = v;
	r->kind = PS_END_FOLD;
	{
		/* x ~ xf + (grad S . T) sigma^2 / (2 W^2) along T = (G_v, -G_u) */
		int a = (int)pl_bitlen64(ps_abs64(Su) | ps_abs64(Sv)), b = (int)pl_bitlen64(ps_abs64(gu) | ps_abs64(gv));
		int64_t su = a > 30 ? pl_fsar(Su, (unsigned)(a - 30)) : Su, sv = a > 30 ? pl_fsar(Sv, (unsigned)(a - 30)) : Sv;
		int64_t tu = b > 30 ? pl_fsar(gv, (unsigned)(b - 30)) : gv, tv = b > 30 ? pl_fsar(-gu, (unsigned)(b - 30)) : -gu;
		int64_t dd = su * tu + sv * tv;
		r->dir = (int8_t)(dd > 0 ? 1 : dd < 0 ? -1 : 0);
	}
	return r->dir ? 0 : -1;
}

/* Whether every pixel of the span is behind a fragment already resolved
** (nearer than anything the piece's control hull holds). */
static int hidden(const psurf *ps, const ps_piece *pc, const ps_span *sp)
{
	return ps_hidden_px(ps, pc, pl_px_ceil(sp->xl), pl_px_ceil(sp->xr));
}

int ps_hidden_px(const psurf *ps, const ps_piece *pc, int32_t x0, int32_t x1)
{
	const pl_fragline *fl = ps->aa_on ? &ps->afl : ps->fr->pipe.frags;
	int32_t x;
	if (!fl)
		return 0;
	if (x0 < 0)
		x0 = 0;
	if (x1 > ps->fr->width)
		x1 = ps->fr->width;
	for (x = x0; x < x1; x++)
		if (fl->depth[x] >= pc->zmin)
			return 0;
	return 1;
}

/* Follows the row's level curve Yh - y W = 0 from the left end a in the
** direction of rising x (S / W^2 > 0 along side * (G_v, -G_u)) until it comes
** within two steps of an unused right end of ends[idx[0..n)]. Returns that
** position in idx, or -1. */
static int trace_pair(psurf *ps, const ps_piece *pc, int side, const rend *a, const rend *ends,
                      const uint8_t *idx, int n, const uint8_t *used)
{
	pl_q30 u = a->u, v = a->v, h = PL_Q30_ONE / 48, pu = 0, pv = 0;
	int64_t xmax = INT64_MIN;
	int step, k;
	pl_fpoint f;
	for (k = 0; k < n; k++)
		if (ends[idx[k]].dir == -1 && ends[idx[k]].x > xmax)
			xmax = ends[idx[k]].x;
	for (step = 0; step < 600; step++) {
		int64_t gu, gv, best = INT64_MAX;
		pl_q30 t[3];
		int bk = -1;
		pl_fpatch_eval(&pc->fp, u, v, 1, &f);
		gu = f.d[PL_FD_S][1] - ps_cw(pc, ps->yc, pc->oy, f.d[PL_FD_S][2]);
		gv = f.d[PL_FD_T][1] - ps_cw(pc, ps->yc, pc->oy, f.d[PL_FD_T][2]);
		if (pl_normalize64_q30(gv, -gu, 0, t))
			return -1;
		if (side < 0) {
			t[0] = -t[0];
			t[1] = -t[1];
		}
		/* keep going the same way through folds of x */
		if (step && (int64_t)t[0] * pu + (int64_t)t[1] * pv < 0) {
			t[0] = -t[0];
			t[1] = -t[1];
		}
		for (k = 0; k < n; k++) {
			const rend *r = &ends[idx[k]];
			int64_t d;
			if (used[k] || r->dir != -1 || r->x < a->x)
				continue;
			d = (int64_t)ps_abs64((int64_t)r->u - u) + (int64_t)ps_abs64((int64_t)r->v - v);
			if (d < best) {
				best = d;
				bk = k;
			}
		}
		if (bk >= 0 && best <= 2 * (int64_t)h)
			return bk;
		if (ps_x_of(pc, &f) > xmax + PL_Q16_ONE)
			return -1;
		pu = t[0];
		pv = t[1];
		u = clamp01((int64_t)u + pl_fmul(t[0], h));
		v = clamp01((int64_t)v + pl_fmul(t[1], h));
		onto_level(ps, pc, &u, &v, &f, 2);
		if (step > 2 && (u == 0 || u == PL_Q30_ONE || v == 0 || v == PL_Q30_ONE) && bk < 0)
			return -1;
	}
	return -1;
}

void ps_row_piece(psurf *ps, const ps_piece *pc)
{
	rend ends[PS_MAX_ENDS];
	int32_t ec[4][3][4];
	unsigned have = 0;
	int ne = 0, k, nreg = 1, reg;
	int32_t y = ps->row;
	const ps_sil *sl = pc->sil ? pl_pool_ptr(&ps->pool, pc->sil) : NULL;
	for (k = 0; k < pc->nedge; k++) {
		const ps_edgep *ep = &pc->edge[k];
		if (y < ep->r0 || y > ep->r1 || ne >= PS_MAX_ENDS)
			continue;
		if (!(have & (1u << ep->e))) {
			pl_fpatch_edge(&pc->fp, ep->e, ec[ep->e]);
			have |= 1u << ep->e;
		}
		if (edge_cross(ps, pc, sl, ep, (const int32_t (*)[4])ec[ep->e], &ends[ne]) == 0)
			ne++;
	}
	if (sl) {
		nreg = sl->narc + 1;
		for (k = 0; k < sl->nsilp; k++) {
			const ps_silp *sp = &ps_sil_pieces(sl)[k];
			rend r;
			if (y < sp->r0 || y > sp->r1 || ne + 2 > PS_MAX_ENDS)
				continue;
			if (sil_cross(ps, pc, sl, sp, &r)) {
				continue;
			}
			r.reg = sl->arc[sp->arc].reg[0];
			ends[ne++] = r;
			r.reg = sl->arc[sp->arc].reg[1];
			ends[ne++] = r;
		}
	}
	/* per region: ends by x, left ends (dir +1) followed by right ends */
	for (reg = 0; reg < nreg; reg++) {
		uint8_t idx[PS_MAX_ENDS];   /* < PS_MAX_ENDS: bytes keep the frame small */
		int n = 0, i, j, ok;
		uint8_t used[PS_MAX_ENDS];
		int8_t side = ((pc->regsign >> reg) & 1) ? 1 : -1;
		for (i = 0; i < ne; i++)
			if (ends[i].reg == reg) {
				j = n++;
				while (j > 0 && ends[idx[j - 1]].x > ends[i].x) {
					idx[j] = idx[j - 1];
					j--;
				}
				idx[j] = (uint8_t)i;
			}
		/* ends within 1/64 pixel of each other (a contour meeting an edge, a
		** tangency): the order by x says nothing there, so the pairs are found
		** by following the level curve */
		ok = !(n & 1);
		for (i = 0; ok && i + 1 < n; i++)
			if (ends[idx[i + 1]].x - ends[idx[i]].x <= PL_Q16_ONE / 64 &&
			    ends[idx[i]].dir != ends[idx[i + 1]].dir)
				ok = 0;
		for (i = 0; ok && i < n; i++)
			if (ends[idx[i]].dir != ((i & 1) ? -1 : 1))
				ok = 0;
		memset(used, 0, sizeof used);
		for (i = 0; i < n; i++) {
			const rend *a = &ends[idx[i]], *b;
			ps_span sp;
			if (ok) {
				b = &ends[idx[i + 1]];
				i++;
			} else {
				/* the region's image overlaps itself on this row (or an end was
				** lost): follow the level curve from each left end to the right
				** end it reaches */
				int q;
				if (a->dir != 1)
					continue;
				q = trace_pair(ps, pc, side, a, ends, idx, n, used);
				if (q < 0) {
					ps->n_pair_bad++;
					continue;
				}
				used[q] = 1;
				b = &ends[idx[q]];
			}
			if (pl_px_ceil(a->x) >= pl_px_ceil(b->x) || b->x < 0 ||
			    a->x >= (int64_t)ps->fr->width * PL_Q16_ONE)
				continue;
			sp.xl = a->x;
			sp.xr = b->x;
			sp.ul = a->u;
			sp.vl = a->v;
			sp.ur = b->u;
			sp.vr = b->v;
			sp.kl = a->kind;
			sp.kr = b->kind;
			sp.side = side;
			if (hidden(ps, pc, &sp))
				continue;
			ps->xm->span(ps, pc, &sp);
		}
	}
}

/* ---- the pixel-by-pixel X scan (6.1), shared with the other methods' short spans ---- */

/* Solves pixel px (image x of its centre xc) from p (solved at p->x): direct
** Newton from the first-order prediction, falling back to halving the distance
** when Newton does not converge (a start far away, e.g. a span clipped by the
** image border). */
int ps_walk_to(psurf *ps, const ps_piece *pc, ps_pt *p, int64_t xc, int side, unsigned order)
{
	return ps_walk_to_bits(ps, pc, p, xc, side, order, 14);
}

int ps_walk_to_bits(psurf *ps, const ps_piece *pc, ps_pt *p, int64_t xc, int side, unsigned order,
                    unsigned bits)
{
	int64_t maxstep = 16 * PL_Q16_ONE;
	int guard;
	for (guard = 0; guard < 200; guard++) {
		int64_t d1[2], d2[2], dx = xc - p->x, tx = xc, du, dv;
		ps_pt q;
		if (dx > maxstep)
			tx = p->x + maxstep;
		else if (dx < -maxstep)
			tx = p->x - maxstep;
		ps_row_derivs(ps, pc, p, 0, d1, d2);
		/* first-order prediction, d1 clamped to 256 per pixel */
		du = d1[0] > ((int64_t)1 << 38) ? (int64_t)1 << 38 : d1[0] < -((int64_t)1 << 38) ? -((int64_t)1 << 38) : d1[0];
		dv = d1[1] > ((int64_t)1 << 38) ? (int64_t)1 << 38 : d1[1] < -((int64_t)1 << 38) ? -((int64_t)1 << 38) : d1[1];
		q = *p;
		du = (int64_t)p->u + pl_fsar(du * (tx - p->x), 16);
		dv = (int64_t)p->v + pl_fsar(dv * (tx - p->x), 16);
		q.u = (pl_q30)(du < 0 ? 0 : du > PL_Q30_ONE ? PL_Q30_ONE : du);
		q.v = (pl_q30)(dv < 0 ? 0 : dv > PL_Q30_ONE ? PL_Q30_ONE : dv);
		if (ps_solve_bits(ps, pc, tx, tx == xc ? order : 1, side, 8, tx == xc ? bits : 14, 0, &q) == 0) {
			*p = q;
			if (tx == xc)
				return 0;
			if (maxstep < 64 * PL_Q16_ONE)
				maxstep *= 2;
			continue;
		}
		/* near a fold the prediction may overshoot far (x varies as a square
		** root there): Newton from p itself */
		q = *p;
		if (ps_solve_bits(ps, pc, tx, tx == xc ? order : 1, side, 8, tx == xc ? bits : 14, 0, &q) == 0) {
			*p = q;
			if (tx == xc)
				return 0;
			continue;
		}
		if (maxstep <= PL_Q16_ONE / 4)
			return -1;
		maxstep /= 2;
	}
	return -1;
}

void ps_pixels(psurf *ps, const ps_piece *pc, const ps_span *sp)
{
	int32_t p0 = pl_px_ceil(sp->xl), p1 = pl_px_ceil(sp->xr) - 1, x, step, xs, xe;
	int ltr, kind, fkind;
	ps_pt p;
	int64_t xend, xfar;
	pl_q30 ufar, vfar, hu[3] = { 0, 0, 0 }, hv[3] = { 0, 0, 0 };
	int nh = 0;                       /* solved pixels so far (hu, hv: the last three) */
	unsigned bits = ps->xm->px_bits ? ps->xm->px_bits : 14;
	if (p0 < 0)
		p0 = 0;
	if (p1 > ps->fr->width - 1)
		p1 = ps->fr->width - 1;
	if (p0 > p1)
		return;
	/* start at an edge end (regular), walk towards the other end */
	ltr = sp->kl == PS_END_EDGE || sp->kr != PS_END_EDGE;
	step = ltr ? 1 : -1;
	xs = ltr ? p0 : p1;
	xe = ltr ? p1 : p0;
	kind = ltr ? sp->kl : sp->kr;
	fkind = ltr ? sp->kr : sp->kl;
	xend = ltr ? sp->xl : sp->xr;
	xfar = ltr ? sp->xr : sp->xl;
	ufar = ltr ? sp->ur : sp->ul;
	vfar = ltr ? sp->vr : sp->vl;
	p.u = ltr ? sp->ul : sp->ur;
	p.v = ltr ? sp->vl : sp->vr;
	p.x = xend;
	{
		int64_t xc = (int64_t)xs * PL_Q16_ONE + PL_Q16_ONE / 2;
		int err;
		if (kind == PS_END_FOLD && ps_abs64(xc - xend) < 4 * PL_Q16_ONE)
			err = ps_from_fold(ps, pc, p.u, p.v, xend, xc, sp->side, 1, &p);
		else {
			pl_fpatch_eval(&pc->fp, p.u, p.v, 1, &p.f);
			p.order = 1;
			err = ps_walk_to_bits(ps, pc, &p, xc, sp->side, 1, bits);
		}
		if (err) {
			ps->n_newton_fail++;
			return;
		}
	}
	for (x = xs;; x += step) {
		pl_q30 n[3];
		int64_t xc = (int64_t)x * PL_Q16_ONE + PL_Q16_ONE / 2;
		if (x != xs) {
			/* the last pixels before a fold: from the fold (x ~ sqrt there) */
			int err = -1;
			int nearfold = fkind == PS_END_FOLD && ps_abs64(xc - xfar) < 2 * PL_Q16_ONE;
			if (nh >= 2) {
				/* scan-line coherence along the row: the previous pixels' (u, v)
				** extrapolated (quadratically from three, linearly from two) land
				** within far less than the first-order prediction's u'' / 2, so
				** Newton usually converges from the first evaluation */
				ps_pt q = p;
				int64_t pu, pv;
				if (nh >= 3) {
					pu = 3 * ((int64_t)hu[0] - hu[1]) + hu[2];
					pv = 3 * ((int64_t)hv[0] - hv[1]) + hv[2];
				} else {
					pu = 2 * (int64_t)hu[0] - hu[1];
					pv = 2 * (int64_t)hv[0] - hv[1];
				}
				q.u = (pl_q30)(pu < 0 ? 0 : pu > PL_Q30_ONE ? PL_Q30_ONE : pu);
				q.v = (pl_q30)(pv < 0 ? 0 : pv > PL_Q30_ONE ? PL_Q30_ONE : pv);
				err = ps_solve_bits(ps, pc, xc, 1, sp->side, 4, bits, 0, &q);
				if (!err)
					p = q;
			}
			if (err && nearfold) {
				ps_pt q = p;
				err = ps_from_fold(ps, pc, ufar, vfar, xfar, xc, sp->side, 1, &q);
				if (!err)
					p = q;
			}
			if (err && ps_walk_to_bits(ps, pc, &p, xc, sp->side, 1, bits)) {
				ps->n_newton_fail++;
				break;
			}
		}
		hu[2] = hu[1];
		hv[2] = hv[1];
		hu[1] = hu[0];
		hv[1] = hv[0];
		hu[0] = p.u;
		hv[0] = p.v;
		nh++;
		ps_normal(ps, pc, &p.f, n);
		ps_frag_next(ps, pc, x, ps_depth(ps, pc, &p.f), n, p.u, p.v);
		if (x == xe)
			break;
	}
}

int ps_exact_point(psurf *ps, const ps_piece *pc, int64_t x, int side, ps_pt *p, pl_q30 n[3],
                   pl_depth *z)
{
	if (ps_walk_to(ps, pc, p, x, side, 1))
		return -1;
	ps_normal(ps, pc, &p->f, n);
	*z = ps_depth(ps, pc, &p->f);
	return 0;
}

int ps_span_first(psurf *ps, const ps_piece *pc, int kind, pl_q30 u, pl_q30 v, int64_t xend, int64_t x,
                  int side, ps_pt *p)
{
	p->u = u;
	p->v = v;
	p->x = xend;
	if (kind == PS_END_FOLD && ps_abs64(x - xend) < 4 * PL_Q16_ONE)
		return ps_from_fold(ps, pc, u, v, xend, x, side, 1, p);
	pl_fpatch_eval(&pc->fp, u, v, 1, &p->f);
	p->order = 1;
	return ps_walk_to(ps, pc, p, x, side, 1);
}
