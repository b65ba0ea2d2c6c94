/* The preprocessor of the patch scan-line methods (see psurf.h, part 1):
** screen-homogeneous net, near-plane split, y-monotonic edge pieces, contours,
** regions. Runs when a patch enters the active set; nothing here depends on the
** row, so every pass builds the same pieces. */
#include "psurf.h"
#define DBG(...) ((void)0)

typedef int64_t net[4][4][3];     /* P-space control points, Q32 */

/* ---- small helpers --------------------------------------------------------- */

static int64_t shr_round(int64_t v, int n)
{
	if (n <= 0)
		return n < 0 ? v * ((int64_t)1 << -n) : v;
	return pl_rshr64(v, (unsigned)n);
}

static inline int sgn64(int64_t v)
{
	return (v > 0) - (v < 0);
}

/* ---- the net ----------------------------------------------------------------- */

/* P-space net of a working-space patch: P = (F x_e + cx w, -F y_e + cy w, w) in
** Q32, w = -z_e. Returns 0 or PL_ERR_RANGE (a control point outside the eye
** space range). */
static int make_net(const pl_camera *cam, const pl_patch *p, net b)
{
	int i, j;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			pl_vec3 e;
			int64_t w;
			if (pl_camera_to_eye(cam, p->b[i][j], &e))
				return PL_ERR_RANGE;
			w = -(int64_t)e.z;
			b[i][j][0] = (int64_t)cam->focal * e.x + (int64_t)cam->cx * w;
			b[i][j][1] = -(int64_t)cam->focal * e.y + (int64_t)cam->cy * w;
			b[i][j][2] = w * PL_Q16_ONE;
		}
	return 0;
}

/* Halves the net along s (dir 0) or t (dir 1), keeping the low (hi = 0) or high
** half (de Casteljau at 1/2, rounded once per point). */
static void net_half(net b, int dir, int hi)
{
	int k, l, c;
	for (l = 0; l < 4; l++)
		for (c = 0; c < 3; c++) {
			int64_t q[4], r[4];
			for (k = 0; k < 4; k++)
				q[k] = dir ? b[l][k][c] : b[k][l][c];
			if (!hi) {
				r[0] = q[0];
				r[1] = pl_rshr64(q[0] + q[1], 1);
				r[2] = pl_rshr64(q[0] + 2 * q[1] + q[2], 2);
				r[3] = pl_rshr64(q[0] + 3 * q[1] + 3 * q[2] + q[3], 3);
			} else {
				r[0] = pl_rshr64(q[0] + 3 * q[1] + 3 * q[2] + q[3], 3);
				r[1] = pl_rshr64(q[1] + 2 * q[2] + q[3], 2);
				r[2] = pl_rshr64(q[2] + q[3], 1);
				r[3] = q[3];
			}
			for (k = 0; k < 4; k++) {
				if (dir)
					b[l][k][c] = r[k];
				else
					b[k][l][c] = r[k];
			}
		}
}

static int pt_eq(const int64_t a[3], const int64_t b[3])
{
	return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

/* Whether the net's edge (0: s = 0 row, 1: s = 1, 2: t = 0 column, 3: t = 1) is
** one point. */
static int edge_point(net b, int e)
{
	int k;
	for (k = 1; k < 4; k++) {
		const int64_t *a = e == 0 ? b[0][0] : e == 1 ? b[3][0] : e == 2 ? b[0][0] : b[0][3];
		const int64_t *c = e == 0 ? b[0][k] : e == 1 ? b[3][k] : e == 2 ? b[k][0] : b[k][3];
		if (!pt_eq(a, c))
			return 0;
	}
	return 1;
}

/* Reorients the net so that a collapsed edge (if any) is s = 0. Returns the
** orientation bits (1 swap, 2 flip u, 4 flip v) of local (u, v) -> (s, t). */
static unsigned orient_net(net b, int *collapsed)
{
	net o;
	unsigned orient = 0;
	int i, j, k;
	*collapsed = 1;
	if (edge_point(b, 0))
		return 0;
	if (edge_point(b, 1))
		orient = 2;                  /* u = 1 - s */
	else if (edge_point(b, 2))
		orient = 1;                  /* u = t, v = s */
	else if (edge_point(b, 3))
		orient = 1 | 2;              /* u = 1 - t, v = s */
	else {
		*collapsed = 0;
		return 0;
	}
	/* o[i][j] = b at local (i, j) */
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			int si = i, tj = j;
			if (orient & 1) {
				si = j;
				tj = (orient & 2) ? 3 - i : i;
			} else if (orient & 2) {
				si = 3 - i;
			}
			for (k = 0; k < 3; k++)
				o[i][j][k] = b[si][tj][k];
		}
	memcpy(b, o, sizeof(net));
	return orient;
}

void ps_patch_st(const ps_piece *pc, pl_q30 u, pl_q30 v, pl_q30 *s, pl_q30 *t)
{
	pl_q30 a = u, c = v;
	if (pc->orient & 1) {
		/* local u runs along t (flipped with bit 2), local v along s */
		a = v;
		c = (pc->orient & 2) ? PL_Q30_ONE - u : u;
	} else if (pc->orient & 2) {
		a = PL_Q30_ONE - u;
	}
	if (pc->orient & 4)
		c = PL_Q30_ONE - c;
	*s = pc->s0 + (a >> pc->lev);
	*t = pc->t0 + (c >> pc->lev);
}

/* ---- univariate polynomials: Bernstein root isolation -------------------------- */

static const uint8_t binom[9][9] = {   /* up to 70: bytes (flash) */
	{ 1 }, { 1, 1 }, { 1, 2, 1 }, { 1, 3, 3, 1 }, { 1, 4, 6, 4, 1 },
	{ 1, 5, 10, 10, 5, 1 }, { 1, 6, 15, 20, 15, 6, 1 }, { 1, 7, 21, 35, 35, 21, 7, 1 },
	{ 1, 8, 28, 56, 70, 56, 28, 8, 1 },
};

/* Bernstein coefficients (up to a positive factor) of the power-basis
** polynomial a[0..n], n <= 8. */
static void power_to_bern(const int64_t *a, int n, int64_t *b)
{
	int64_t l = n == 8 ? 280 : n == 7 ? 105 : n == 6 ? 60 : n == 5 ? 10 : n == 4 ? 12 :
	            n == 3 ? 3 : n == 2 ? 2 : 1;
	int64_t s[9];
	uint64_t m = 0;
	int i, k, sh;
	for (i = 0; i <= n; i++)
		m |= ps_abs64(a[i]);
	sh = (int)pl_bitlen64(m) - 44;
	for (i = 0; i <= n; i++)
		s[i] = shr_round(a[i], sh);
	for (k = 0; k <= n; k++) {
		int64_t v = 0;
		for (i = 0; i <= k; i++)
			v += binom[k][i] * (l / binom[n][i]) * s[i];
		b[k] = v;
	}
}


/* A node of the root search: Bernstein coefficients on [lo, lo + 2^-lev]. */
typedef struct bnode {
	int64_t b[9];
	uint32_t lo;                 /* Q2.30 */
	uint32_t lev;
} bnode;

#define BSTACK 8

/* The preprocessor's scratch (from the arena, shared with the fragment chunk). */
typedef struct prep_scratch {
	net b;                       /* the piece's net */
	int64_t raw[9][9];           /* Bernstein net of S times C(8, a) C(8, b) */
	bnode stk[BSTACK];
	ps_samp samp[PS_MAX_SAMP];   /* traced contour samples */
	ps_silp silp[PS_MAX_SILP];
	uint16_t arc_first[PS_MAX_ARCS], arc_n[PS_MAX_ARCS];
	ps_beta end_beta[2 * PS_MAX_ARCS];
	uint8_t end_arc[2 * PS_MAX_ARCS];
	pl_q30 end_u[2 * PS_MAX_ARCS], end_v[2 * PS_MAX_ARCS];
	uint8_t end_used[2 * PS_MAX_ARCS];
	uint8_t arc_closed[PS_MAX_ARCS];
	struct { pl_q30 s0, t0; uint32_t lev; } pend[3 * PS_MAX_SPLIT + 2];
} prep_scratch;

size_t ps_scratch_bytes(void)
{
	return sizeof(prep_scratch);
}

static int sign_changes(const int64_t *b, int n)
{
	int c = 0, last = 0, i;
	for (i = 0; i <= n; i++) {
		int s = sgn64(b[i]);
		if (!s)
			continue;
		if (last && s != last)
			c++;
		last = s;
	}
	return c;
}

/* de Casteljau split at 1/2: l covers the low half, r the high half. |b| < 2^61. */
static void bern_split(const int64_t *b, int n, int64_t *l, int64_t *r)
{
	int64_t q[9] = { 0 };
	int i, k;
	for (i = 0; i <= n; i++)
		q[i] = b[i];
	l[0] = q[0];
	r[n] = q[n];
	for (k = 1; k <= n; k++) {
		for (i = 0; i <= n - k; i++)
			q[i] = pl_rshr64(q[i] + q[i + 1], 1);
		l[k] = q[0];
		r[n - k] = q[n - k];
	}
}

/* Roots in [0, 1] of the Bernstein polynomial b[0..n] (n <= 8, |b| < 2^61), in
** increasing order, to 2^-30; roots closer than 2^-(BSTACK + 2) may merge.
** Returns their number (<= max). */
static int bern_roots(bnode *stk, const int64_t *b, int n, pl_q30 *out, int max)
{
	int sp = 1, nr = 0, i;
	for (i = 0; i <= n; i++)
		stk[0].b[i] = b[i];
	stk[0].lo = 0;
	stk[0].lev = 0;
	while (sp > 0 && nr < max) {
		bnode nd = stk[--sp];
		int c = sign_changes(nd.b, n);
		if (c == 0)
			continue;
		if (c == 1) {
			/* exactly one root: bisect */
			int s0 = sgn64(nd.b[0]);
			uint32_t lo = nd.lo, lev = nd.lev;
			int64_t cur[9], l[9], r[9];
			for (i = 0; i <= n; i++)
				cur[i] = nd.b[i];
			if (s0 == 0) {
				out[nr++] = (pl_q30)lo;
				continue;
			}
			while (lev < 30) {
				int sm;
				bern_split(cur, n, l, r);
				sm = sgn64(l[n]);
				lev++;
				if (sm == 0) {
					lo += (uint32_t)1 << (30 - lev);
					lev = 31;
					break;
				}
				if (sm != s0) {
					memcpy(cur, l, sizeof l);
				} else {
					memcpy(cur, r, sizeof r);
					lo += (uint32_t)1 << (30 - lev);
				}
			}
			out[nr++] = (pl_q30)(lev == 31 ? lo : lo + ((uint32_t)1 << (30 - lev)) / 2);
			continue;
		}
		if (sp + 2 > BSTACK || nd.lev >= 24) {
			/* a cluster of roots (a tangency): one root at its middle */
			out[nr++] = (pl_q30)(nd.lo + ((uint32_t)1 << (30 - nd.lev)) / 2);
			continue;
		}
		{
			bnode *hi = &stk[sp], *lo = &stk[sp + 1];
			bern_split(nd.b, n, lo->b, hi->b);
			lo->lev = hi->lev = nd.lev + 1;
			lo->lo = nd.lo;
			hi->lo = nd.lo + ((uint32_t)1 << (30 - lo->lev));
			if (lo->b[n] == 0 && nr < max) {
				/* a root exactly at the split point */
				out[nr++] = (pl_q30)hi->lo;
				lo->b[n] = hi->b[0] = 0;
			}
			sp += 2;          /* lo on top: roots come out in increasing order */
		}
	}
	/* the exact-split roots may be out of order: insertion sort */
	for (i = 1; i < nr; i++) {
		pl_q30 v = out[i];
		int k = i;
		while (k > 0 && out[k - 1] > v) {
			out[k] = out[k - 1];
			k--;
		}
		out[k] = v;
	}
	return nr;
}

/* ---- edges ------------------------------------------------------------------------ */

/* Image y (Q16 pixels) of cubics yh, w at u. */
static int64_t edge_y(const ps_piece *pc, const int32_t yh[4], const int32_t w[4], pl_q30 u)
{
	int32_t a, b, da, db;
	pl_fcubic_eval(yh, u, &a, &da);
	pl_fcubic_eval(w, u, &b, &db);
	return (int64_t)pc->oy * PL_Q16_ONE + ps_proj_q16((int64_t)a * ((int64_t)1 << pc->kw), b);
}

/* The y-monotonic pieces of the four edges. */
static void prep_edges(psurf *ps, ps_piece *pc, prep_scratch *sc)
{
	int e, h = ps->fr->height * ps->naa;     /* (sub-)rows */
	pc->nedge = 0;
	for (e = 0; e < 4; e++) {
		int32_t ec[3][4];
		int64_t nq[6], nb[9];
		pl_q30 roots[8], cut[10];
		int nr, ncut, i, j, k;
		if (e == 3 && pc->fp.collapsed)
			continue;             /* one point: no crossings */
		pl_fpatch_edge(&pc->fp, e, ec);
		/* d(Yh / W)/du ~ Yh' W - Yh W' = sum_{i+j=k+1} (i - j) y_i w_j u^k, degree 4 */
		for (k = 0; k < 6; k++)
			nq[k] = 0;
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++)
				if (i + j >= 1 && i != j)
					nq[i + j - 1] += (int64_t)(i - j) * ec[1][i] * ec[2][j];
		power_to_bern(nq, 4, nb);
		nr = bern_roots(sc->stk, nb, 4, roots, 8);
		ncut = 0;
		cut[ncut++] = 0;
		for (i = 0; i < nr; i++)
			if (roots[i] > 0 && roots[i] < PL_Q30_ONE)
				cut[ncut++] = roots[i];
		cut[ncut++] = PL_Q30_ONE;
		for (i = 0; i + 1 < ncut; i++) {
			uint32_t a = ((uint32_t)cut[i] + (1u << 14)) >> 15, b = ((uint32_t)cut[i + 1] + (1u << 14)) >> 15;
			int64_t ya, yb, ylo, yhi;
			int32_t r0, r1;
			ps_edgep *ep;
			if (b <= a)
				continue;
			ya = edge_y(pc, ec[1], ec[2], (pl_q30)(a << 15));
			yb = edge_y(pc, ec[1], ec[2], (pl_q30)(b << 15));
			ylo = ya < yb ? ya : yb;
			yhi = ya < yb ? yb : ya;
			r0 = ps_row_ceil(ps, ylo);
			r1 = ps_row_ceil(ps, yhi) - 1;
			if (r0 < 0)
				r0 = 0;
			if (r1 > h - 1)
				r1 = h - 1;
			if (r0 > r1 || pc->nedge >= PS_MAX_EDGEP)
				continue;
			ep = &pc->edge[pc->nedge++];
			ep->u0 = (uint16_t)a;
			ep->u1 = (uint16_t)b;
			ep->r0 = (int16_t)r0;
			ep->r1 = (int16_t)r1;
			ep->e = (uint8_t)e;
			ep->inc = yb > ya;
		}
	}
}

/* ---- the silhouette function ------------------------------------------------------ */

/* The Bernstein net of S (times C(8, a) C(8, b), a positive factor per
** coefficient) from the P net: S = P . (P_s x P_t), with P_s x P_t of degree
** (5, 5) first (exact in 64 bits from the net rounded to 24 bits, then rounded
** to 26 bits with one common shift). */
static void sil_net(net b0, int64_t raw[9][9])
{
	int64_t b[4][4][3], ds[3][4][3], dt[4][3][3];
	uint64_t m = 0;
	int i, j, k, l, c, a, bb, sh, pass;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			for (c = 0; c < 3; c++)
				m |= ps_abs64(b0[i][j][c]);
	sh = (int)pl_bitlen64(m) - 24;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			for (c = 0; c < 3; c++)
				b[i][j][c] = shr_round(b0[i][j][c], sh);
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			for (c = 0; c < 3; c++) {
				if (i < 3)
					ds[i][j][c] = b[i + 1][j][c] - b[i][j][c];
				if (j < 3)
					dt[i][j][c] = b[i][j + 1][c] - b[i][j][c];
			}
	/* |ds|, |dt| < 2^25: each cross < 2^51, weights <= 36, at most 12 pairs; the
	** products are formed twice (for their common scale, then the net) rather
	** than stored */
	m = 0;
	for (pass = 0; pass < 2; pass++)
	for (a = 0; a <= 5; a++)
		for (bb = 0; bb <= 5; bb++) {
			int64_t n[3];
			n[0] = n[1] = n[2] = 0;
			for (i = 0; i <= 2 && i <= a; i++)
				for (j = 0; j <= 3 && j <= bb; j++) {
					int64_t w, *u, *v;
					k = a - i;
					l = bb - j;
					if (k > 3 || l > 2)
						continue;
					w = binom[2][i] * binom[3][j] * binom[3][k] * binom[2][l];
					u = ds[i][j];
					v = dt[k][l];
					n[0] += w * (u[1] * v[2] - u[2] * v[1]);
					n[1] += w * (u[2] * v[0] - u[0] * v[2]);
					n[2] += w * (u[0] * v[1] - u[1] * v[0]);
				}
			if (pass == 0) {
				m |= ps_abs64(n[0]) | ps_abs64(n[1]) | ps_abs64(n[2]);
				if (a == 5 && bb == 5) {
					sh = (int)pl_bitlen64(m) - 26;
					memset(raw, 0, 81 * sizeof(int64_t));
				}
				continue;
			}
			for (c = 0; c < 3; c++)
				n[c] = shr_round(n[c], sh);
			/* |n| <= 2^26, |b| <= 2^24: a term < 2^55.6, times 9, 36 of them */
			for (k = 0; k <= 3; k++)
				for (l = 0; l <= 3; l++) {
					int64_t w = binom[3][k] * binom[3][l];
					raw[a + k][bb + l] += w * (n[0] * b[k][l][0] + n[1] * b[k][l][1] +
					                           n[2] * b[k][l][2]);
				}
		}
}

/* Boundary coordinate of local (u, v) on edge e. */
static ps_beta beta_of(int e, pl_q30 u)
{
	return ps_beta_of(e, u);
}

static void edge_uv(int e, pl_q30 u, pl_q30 *s, pl_q30 *t)
{
	switch (e) {
	case 0: *s = u; *t = 0; break;
	case 1: *s = PL_Q30_ONE; *t = u; break;
	case 2: *s = u; *t = PL_Q30_ONE; break;
	default: *s = 0; *t = u; break;
	}
}

/* The point of the boundary at coordinate b. */
static void beta_uv(ps_beta b, pl_q30 *u, pl_q30 *v)
{
	int e = (int)(b / PS_BETA_EDGE);
	pl_q30 f = (pl_q30)((b % PS_BETA_EDGE) * 2);
	if (e > 3) {
		e = 3;
		f = PL_Q30_ONE;
	}
	if (e >= 2)
		f = PL_Q30_ONE - f;
	edge_uv(e, f, u, v);
}

/* Image x, y (Q16 pixels) of an evaluated point. */
static void xy_of(const ps_piece *pc, const pl_fpoint *f, int64_t *x, int64_t *y)
{
	*x = ps_x_of(pc, f);
	*y = ps_y_of(pc, f);
}

/* Moves (u, v) onto S~ = 0 along the gradient (at most 6 steps of at most 1/16).
** Leaves the evaluation in f and the gradient in g. Returns 0 when converged. */
static int sil_correct(const pl_fpatch *fp, pl_q30 *u, pl_q30 *v, pl_fpoint *f, int64_t g[3])
{
	int it;
	for (it = 0; it < 8; it++) {
		int64_t S, Su, Sv, den;
		uint64_t m;
		int sh;
		int32_t du, dv;
		pl_fpatch_eval(fp, *u, *v, 2, f);
		ps_sil_grad(f, &S, &Su, &Sv);
		g[0] = S;
		g[1] = Su;
		g[2] = Sv;
		m = ps_abs64(Su) | ps_abs64(Sv);
		if (!m)
			return -1;
		sh = (int)pl_bitlen64(m) - 30;
		if (sh > 0) {
			Su = pl_rshr64(Su, (unsigned)sh);
			Sv = pl_rshr64(Sv, (unsigned)sh);
			S = pl_rshr64(S, (unsigned)sh);
		}
		if (S > ((int64_t)1 << 31)) S = (int64_t)1 << 31;
		if (S < -((int64_t)1 << 31)) S = -((int64_t)1 << 31);
		den = Su * Su + Sv * Sv;
		du = ps_ratio_q30(-S * Su, den);
		dv = ps_ratio_q30(-S * Sv, den);
		if (du > PL_Q30_ONE / 16) du = PL_Q30_ONE / 16;
		if (du < -PL_Q30_ONE / 16) du = -PL_Q30_ONE / 16;
		if (dv > PL_Q30_ONE / 16) dv = PL_Q30_ONE / 16;
		if (dv < -PL_Q30_ONE / 16) dv = -PL_Q30_ONE / 16;
		*u += du;
		*v += dv;
		if (*u < 0) *u = 0;
		if (*u > PL_Q30_ONE) *u = PL_Q30_ONE;
		if (*v < 0) *v = 0;
		if (*v > PL_Q30_ONE) *v = PL_Q30_ONE;
		/* the evaluation's noise moves the zero by about 2^-15 */
		if (du < (1 << 15) && du > -(1 << 15) && dv < (1 << 15) && dv > -(1 << 15)) {
			pl_fpatch_eval(fp, *u, *v, 2, f);
			ps_sil_grad(f, &g[0], &g[1], &g[2]);
			return 0;
		}
	}
	return -1;
}

/* Unit tangent (Q2.30) of the contour from its gradient, oriented along (pu, pv)
** when that is not zero. */
static void sil_tangent(const int64_t g[3], int32_t pu, int32_t pv, pl_q30 *tu, pl_q30 *tv)
{
	pl_q30 n[3];
	if (pl_normalize64_q30(g[2], -g[1], 0, n)) {
		n[0] = PL_Q30_ONE;
		n[1] = 0;
	}
	if ((int64_t)n[0] * pu + (int64_t)n[1] * pv < 0) {
		n[0] = -n[0];
		n[1] = -n[1];
	}
	*tu = n[0];
	*tv = n[1];
}

/* Sign of dY/d(sigma) along the contour direction (tu, tv) at f. */
static int dy_sign(const pl_fpoint *f, pl_q30 tu, pl_q30 tv)
{
	/* Y_u ~ Yh_u W - Yh W_u (positive factor 1 / W^2) */
	int64_t w = f->d[PL_FD_P][2], yh = f->d[PL_FD_P][1];
	int64_t yu = (int64_t)f->d[PL_FD_S][1] * w - yh * f->d[PL_FD_S][2];
	int64_t yv = (int64_t)f->d[PL_FD_T][1] * w - yh * f->d[PL_FD_T][2];
	int64_t d = pl_fsar(yu, 30) * tu + pl_fsar(yv, 30) * tv;
	return sgn64(d);
}

static void put_samp(prep_scratch *sc, uint16_t *n, pl_q30 u, pl_q30 v, int64_t y)
{
	ps_samp *s;
	if (*n >= PS_MAX_SAMP)
		return;
	s = &sc->samp[(*n)++];
	s->u = (uint16_t)(((uint32_t)u + (1u << 14)) >> 15);
	s->v = (uint16_t)(((uint32_t)v + (1u << 14)) >> 15);
	s->y = (int32_t)(y > INT32_MAX ? INT32_MAX : y < INT32_MIN ? INT32_MIN : y);
}

/* The y extremum of the contour between two points (dY/dsigma changes sign):
** bisection on the chord, each probe moved onto the contour. */
static void refine_extremum(const ps_piece *pc, pl_q30 ua, pl_q30 va, pl_q30 ub, pl_q30 vb,
                            pl_q30 tu, pl_q30 tv, int sa, pl_q30 *uo, pl_q30 *vo, int64_t *yo)
{
	const pl_fpatch *fp = &pc->fp;
	int it;
	pl_q30 u = ua, v = va;
	pl_fpoint f;
	int64_t g[3], x, y;
	for (it = 0; it < 16; it++) {
		pl_q30 mu = ua + (pl_q30)(((int64_t)ub - ua) / 2), mv = va + (pl_q30)(((int64_t)vb - va) / 2);
		pl_q30 cu = mu, cv = mv, ttu, ttv;
		if (sil_correct(fp, &cu, &cv, &f, g))
			break;
		sil_tangent(g, tu, tv, &ttu, &ttv);
		u = cu;
		v = cv;
		if (dy_sign(&f, ttu, ttv) == sa) {
			ua = mu;
			va = mv;
		} else {
			ub = mu;
			vb = mv;
		}
	}
	pl_fpatch_eval(fp, u, v, 1, &f);
	xy_of(pc, &f, &x, &y);
	*uo = u;
	*vo = v;
	*yo = y;
}

/* Traces the contour from (u, v) in direction (du, dv) until it leaves the
** square or comes back to its start (closed). Samples go to sc->samp from *ns.
** Returns the index of the end it reached (or -1: left at an unknown place,
** -2: closed). */
static int trace_arc(psurf *ps, const ps_piece *pc, prep_scratch *sc, int nend, int from,
                     pl_q30 u, pl_q30 v, pl_q30 du, pl_q30 dv, uint16_t *ns)
{
	const pl_fpatch *fp = &pc->fp;
	pl_q30 h = PL_Q30_ONE / 32, tu = du, tv = dv, u0 = u, v0 = v;
	pl_fpoint f;
	int64_t g[3], x, y, px, py;
	int steps = 0, dys;
	(void)ps;
	pl_fpatch_eval(fp, u, v, 2, &f);
	xy_of(pc, &f, &px, &py);
	put_samp(sc, ns, u, v, py);
	dys = dy_sign(&f, tu, tv);
	while (steps < 400 && *ns < PS_MAX_SAMP) {
		pl_q30 pu = u + pl_fmul(tu, h), pv = v + pl_fmul(tv, h), cu, cv, ntu, ntv;
		int k, best = -1, s2;
		int64_t bd = (int64_t)h * 2;
		steps++;
		if (pu < 0 || pu > PL_Q30_ONE || pv < 0 || pv > PL_Q30_ONE) {
			/* leaving: the nearest unused end within 2 h of the exit */
			for (k = 0; k < nend; k++) {
				int64_t d;
				if (sc->end_used[k] || k == from)
					continue;
				d = (int64_t)ps_abs64((int64_t)sc->end_u[k] - pu) + (int64_t)ps_abs64((int64_t)sc->end_v[k] - pv);
				if (d < bd) {
					bd = d;
					best = k;
				}
			}
			if (best >= 0) {
				pl_fpatch_eval(fp, sc->end_u[best], sc->end_v[best], 1, &f);
				xy_of(pc, &f, &x, &y);
				put_samp(sc, ns, sc->end_u[best], sc->end_v[best], y);
				return best;
			}
			if (h > PL_Q30_ONE / 4096) {
				h /= 2;
				continue;
			}
			DBG("trace: left at (%f %f) no end, h %f\n", pu / 1073741824.0, pv / 1073741824.0, h / 1073741824.0);
			return -1;
		}
		cu = pu;
		cv = pv;
		if (sil_correct(fp, &cu, &cv, &f, g)) {
			if (h > PL_Q30_ONE / 4096) {
				h /= 2;
				continue;
			}
			DBG("trace: correct failed at (%f %f) h %f\n", pu / 1073741824.0, pv / 1073741824.0, h / 1073741824.0);
			return -1;
		}
		sil_tangent(g, tu, tv, &ntu, &ntv);
		xy_of(pc, &f, &x, &y);
		/* small turns (cos > 0.94) and at most 12 pixels a step */
		if (h > PL_Q30_ONE / 4096 &&
		    (pl_fsar((int64_t)ntu * tu + (int64_t)ntv * tv, 30) < (PL_Q30_ONE / 100) * 94 ||
		     ps_abs64(x - px) > 12 * PL_Q16_ONE || ps_abs64(y - py) > 12 * PL_Q16_ONE)) {
			h /= 2;
			continue;
		}
		s2 = dy_sign(&f, ntu, ntv);
		if (s2 && dys && s2 != dys) {
			/* a y extremum between the last sample and this one */
			pl_q30 eu, ev;
			int64_t ey;
			refine_extremum(pc, u, v, cu, cv, tu, tv, dys, &eu, &ev, &ey);
			put_samp(sc, ns, eu, ev, ey);
		}
		if (s2)
			dys = s2;
		u = cu;
		v = cv;
		tu = ntu;
		tv = ntv;
		px = x;
		py = y;
		put_samp(sc, ns, u, v, y);
		/* back at the start of a closed contour */
		if (from < 0 && steps > 4 &&
		    (int64_t)ps_abs64((int64_t)u - u0) + (int64_t)ps_abs64((int64_t)v - v0) < h) {
			pl_fpatch_eval(fp, u0, v0, 1, &f);
			xy_of(pc, &f, &x, &y);
			put_samp(sc, ns, u0, v0, y);
			return -2;
		}
		if (h < PL_Q30_ONE / 8)
			h += h / 2;
	}
	DBG("trace: out of steps/samples %d %d\n", steps, *ns);
	return -1;
}

/* Silhouette blocks come in sizes of 64-byte steps, so that the pool's free
** lists (one per size) can give them to the next pieces. */
static size_t sil_size(unsigned nsamp, unsigned nsilp)
{
	size_t b = sizeof(ps_sil) + (size_t)(nsamp ? nsamp - 1 : 0) * sizeof(ps_samp) + nsilp * sizeof(ps_silp);
	return (b + 63) & ~(size_t)63;
}

/* ---- contours and regions of one piece --------------------------------------------- */

/* Bernstein coefficients of S~ along edge e (increasing u) from the raw net. */
static int edge_coeffs(const int64_t raw[9][9], int e, int collapsed, int64_t *co)
{
	int k;
	if (collapsed && (e == 0 || e == 2)) {
		int B = e == 0 ? 0 : 8;
		for (k = 1; k <= 8; k++)
			co[k - 1] = raw[k][B] / binom[7][k - 1];
		return 7;
	}
	for (k = 0; k <= 8; k++) {
		switch (e) {
		case 0: co[k] = raw[k][0] / binom[8][k]; break;
		case 1: co[k] = raw[8][k] / binom[8][k]; break;
		case 2: co[k] = raw[k][8] / binom[8][k]; break;
		default: co[k] = raw[collapsed ? 1 : 0][k] / binom[8][k]; break;
		}
	}
	return 8;
}

/* S~ sign at local (u, v). */
static int sil_sign_at(const pl_fpatch *fp, pl_q30 u, pl_q30 v)
{
	pl_fpoint f;
	int64_t S, Su, Sv;
	pl_fpatch_eval(fp, u, v, 2, &f);
	ps_sil_grad(&f, &S, &Su, &Sv);
	return sgn64(S);
}

/* Contours, regions and y-monotonic contour pieces of a piece. Returns 0,
** 1 when the piece is too complicated (the caller splits it), or PL_ERR_NOMEM. */
static int prep_sil(psurf *ps, ps_piece *pc, prep_scratch *sc)
{
	const pl_fpatch *fp = &pc->fp;
	int64_t mx = 0, tol;
	int a0 = fp->collapsed ? 1 : 0, A, B, pos = 0, neg = 0, e, nend = 0, i, k, narc = 0;
	uint16_t ns = 0, nsilp = 0;
	ps_sil hdr;
	pc->sil = 0;
	sil_net(sc->b, sc->raw);
	for (A = a0; A <= 8; A++)
		for (B = 0; B <= 8; B++)
			if ((int64_t)ps_abs64(sc->raw[A][B]) > mx)
				mx = (int64_t)ps_abs64(sc->raw[A][B]);
	tol = mx >> 10;
	for (A = a0; A <= 8; A++)
		for (B = 0; B <= 8; B++) {
			if (sc->raw[A][B] > tol)
				pos++;
			else if (sc->raw[A][B] < -tol)
				neg++;
			else
				pos = neg = 1000;    /* near zero: not definite */
		}
	if (mx == 0)
		{ DBG("prep_sil fail line %d\n", __LINE__); return 1; }
	if (!neg || !pos) {
		pc->sign = (int8_t)(neg ? -1 : 1);
		pc->regsign = neg ? 0 : 1;
		return 0;
	}
	/* contour ends on the boundary */
	for (e = 0; e < 4; e++) {
		int64_t co[9];
		pl_q30 r[8];
		int n = edge_coeffs((const int64_t (*)[9])sc->raw, e, fp->collapsed, co), nr;
		nr = bern_roots(sc->stk, co, n, r, 8);
		for (i = 0; i < nr; i++) {
			ps_beta b = beta_of(e, r[i]);
			int dup = 0;
			for (k = 0; k < nend; k++) {
				uint32_t d = sc->end_beta[k] > b ? sc->end_beta[k] - b : b - sc->end_beta[k];
				if (d < (1u << 11) || d > 4u * PS_BETA_EDGE - (1u << 11))
					dup = 1;
			}
			if (dup)
				continue;
			if (nend >= 2 * PS_MAX_ARCS)
				{ DBG("prep_sil fail line %d\n", __LINE__); return 1; }
			sc->end_beta[nend] = b;
			edge_uv(e, r[i], &sc->end_u[nend], &sc->end_v[nend]);
			sc->end_used[nend] = 0;
			nend++;
		}
	}
	/* sort the ends by boundary coordinate */
	for (i = 1; i < nend; i++) {
		k = i;
		while (k > 0 && sc->end_beta[k - 1] > sc->end_beta[k]) {
			ps_beta tb = sc->end_beta[k];
			pl_q30 tu = sc->end_u[k], tv = sc->end_v[k];
			sc->end_beta[k] = sc->end_beta[k - 1];
			sc->end_u[k] = sc->end_u[k - 1];
			sc->end_v[k] = sc->end_v[k - 1];
			sc->end_beta[k - 1] = tb;
			sc->end_u[k - 1] = tu;
			sc->end_v[k - 1] = tv;
			k--;
		}
	}
	if (nend & 1)
		{ DBG("prep_sil fail line %d\n", __LINE__); return 1; }
	if (nend == 0) {
		/* S changes sign in the net but no contour reaches the border: a closed
		** contour inside the piece (a silhouette that starts and ends inside the
		** patch) shows as an interior sample of the other sign than the border;
		** the piece is then split until its contours reach the borders */
		int sb = sil_sign_at(fp, PL_Q30_ONE / 2, 0), gi, gj;
		for (gi = 1; gi < 8; gi++)
			for (gj = 1; gj < 8; gj++) {
				int sg = sil_sign_at(fp, (pl_q30)(gi * (PL_Q30_ONE / 8)), (pl_q30)(gj * (PL_Q30_ONE / 8)));
				if (sg && sb && sg != sb)
					{ DBG("prep_sil: closed contour inside, split\n"); return 1; }
			}
	}
	/* trace each contour from its first end */
	for (i = 0; i < nend; i++) {
		pl_fpoint f;
		int64_t g[3];
		pl_q30 tu, tv, iu = 0, iv = 0;
		int j;
		uint16_t first = ns;
		if (sc->end_used[i])
			continue;
		if (narc >= PS_MAX_ARCS)
			{ DBG("prep_sil fail line %d\n", __LINE__); return 1; }
		e = (int)(sc->end_beta[i] / PS_BETA_EDGE);
		switch (e > 3 ? 3 : e) {
		case 0: iv = PL_Q30_ONE; break;
		case 1: iu = -PL_Q30_ONE; break;
		case 2: iv = -PL_Q30_ONE; break;
		default: iu = PL_Q30_ONE; break;
		}
		pl_fpatch_eval(fp, sc->end_u[i], sc->end_v[i], 2, &f);
		ps_sil_grad(&f, &g[0], &g[1], &g[2]);
		sil_tangent(g, iu, iv, &tu, &tv);
		sc->end_used[i] = 1;
		j = trace_arc(ps, pc, sc, nend, i, sc->end_u[i], sc->end_v[i], tu, tv, &ns);
		if (j < 0 || ns >= PS_MAX_SAMP)
			{ DBG("prep_sil fail line %d j %d ns %d first %d start (%f %f)\n", __LINE__, j, ns, first, sc->end_u[i] / 1073741824.0, sc->end_v[i] / 1073741824.0); return 1; }
		sc->end_used[j] = 1;
		sc->end_arc[i] = sc->end_arc[j] = (uint8_t)narc;
		sc->arc_first[narc] = first;
		sc->arc_n[narc] = (uint16_t)(ns - first);
		narc++;
	}
	/* regions: walk the boundary; a contour's first end opens its inner region,
	** its second end closes it (contours do not cross) */
	memset(&hdr, 0, sizeof hdr);
	{
		uint8_t stack[PS_MAX_ARCS + 1], seen[PS_MAX_ARCS], cur = 0, nreg = 1;
		int sp = 0;
		memset(seen, 0, sizeof seen);
		hdr.nrb = (uint16_t)nend;
		hdr.rl[0] = 0;
		for (k = 0; k < nend; k++) {
			int c = sc->end_arc[k];
			hdr.rb[k] = sc->end_beta[k];
			if (!seen[c]) {
				seen[c] = 1;
				stack[sp++] = cur;
				hdr.arc[c].reg[0] = cur;
				cur = nreg++;
				hdr.arc[c].reg[1] = cur;
			} else {
				if (sp == 0 || hdr.arc[c].reg[1] != cur)
					{ DBG("prep_sil fail line %d\n", __LINE__); return 1; }            /* contours cross: split the piece */
				cur = stack[--sp];
			}
			hdr.rl[k + 1] = cur;
		}
		if (cur != 0)
			{ DBG("prep_sil fail line %d\n", __LINE__); return 1; }
		hdr.narc = (uint16_t)narc;
		/* signs: region 0 from a boundary point in it, the others alternate */
		{
			/* without contour ends on the border the whole border is region 0 */
			uint64_t lo = nend ? sc->end_beta[nend - 1] : 0;
			uint64_t hi = (nend ? (uint64_t)sc->end_beta[0] : 0) + 4u * PS_BETA_EDGE;
			ps_beta mid = (ps_beta)((lo + hi) / 2 % (4u * PS_BETA_EDGE));
			pl_q30 mu, mv;
			int sg;
			beta_uv(mid, &mu, &mv);
			sg = sil_sign_at(fp, mu, mv);
			if (!sg)
				{ DBG("prep_sil fail line %d\n", __LINE__); return 1; }
			pc->regsign = sg > 0 ? 1 : 0;
			for (k = 0; k < narc; k++) {
				int out = hdr.arc[k].reg[0], in = hdr.arc[k].reg[1];
				if (!((pc->regsign >> out) & 1))
					pc->regsign = (uint16_t)(pc->regsign | (1u << in));
			}
			(void)nreg;
		}
	}
	/* y-monotonic pieces of each contour */
	for (k = 0; k < narc; k++) {
		int f0 = sc->arc_first[k], n = sc->arc_n[k], s0 = f0, dir = 0, h = ps->fr->height * ps->naa;
		for (i = f0 + 1; i <= f0 + n; i++) {
			int d = 0;
			if (i < f0 + n)
				d = sc->samp[i].y > sc->samp[i - 1].y ? 1 : sc->samp[i].y < sc->samp[i - 1].y ? -1 : 0;
			if (i == f0 + n || (d && dir && d != dir)) {
				/* piece s0 .. i - 1 */
				int64_t ya = sc->samp[s0].y, yb = sc->samp[i - 1].y;
				int64_t ylo = ya < yb ? ya : yb, yhi = ya < yb ? yb : ya;
				int32_t r0 = ps_row_ceil(ps, ylo), r1 = ps_row_ceil(ps, yhi) - 1;
				if (r0 < 0)
					r0 = 0;
				if (r1 > h - 1)
					r1 = h - 1;
				if (i - 1 > s0 && r0 <= r1) {
					ps_silp *sp2;
					if (nsilp >= PS_MAX_SILP)
						{ DBG("prep_sil fail line %d\n", __LINE__); return 1; }
					sp2 = &sc->silp[nsilp++];
					sp2->first = (uint16_t)s0;
					sp2->n = (uint16_t)(i - s0);
					sp2->r0 = (int16_t)r0;
					sp2->r1 = (int16_t)r1;
					sp2->arc = (uint8_t)k;
					sp2->inc = yb > ya;
				}
				s0 = i - 1;
				dir = d;
			} else if (d) {
				dir = d;
			}
		}
	}
	if (narc == 0) {
		/* an indefinite net but no contour: S has one sign (closed contours are
		** not looked for yet); take it from the middle */
		int sg = sil_sign_at(fp, PL_Q30_ONE / 2, PL_Q30_ONE / 2);
		if (!sg)
			return 1;
		pc->sign = (int8_t)sg;
		pc->regsign = sg > 0 ? 1 : 0;
		return 0;
	}
	/* the block: header, pieces, samples */
	{
		size_t bytes = sil_size(ns, nsilp);
		uint32_t hnd = pl_pool_alloc_fit(&ps->pool, bytes);
		ps_sil *sl;
		if (!hnd)
			return PL_ERR_NOMEM;
		sl = pl_pool_ptr(&ps->pool, hnd);
		*sl = hdr;
		sl->nsilp = nsilp;
		sl->nsamp = ns;
		memcpy(sl->samp, sc->samp, ns * sizeof(ps_samp));
		memcpy((void *)(sl->samp + ns), sc->silp, nsilp * sizeof(ps_silp));
		pc->sil = (uint16_t)hnd;
		pc->sign = 0;
		DBG("sil block: id %u narc %d nsilp %d nsamp %d bytes %zu\n", pc->id, narc, nsilp, ns, bytes);
	}
	return 0;
}

/* ---- pieces ------------------------------------------------------------------------ */

static size_t sil_bytes(const ps_sil *sl)
{
	return sil_size(sl->nsamp, sl->nsilp);
}

void ps_free_piece(psurf *ps, uint16_t h)
{
	ps_piece *pc = pl_pool_ptr(&ps->pool, h);
	if (pc->sil)
		pl_pool_free_fit(&ps->pool, pc->sil, sil_bytes(pl_pool_ptr(&ps->pool, pc->sil)));
	pl_pool_free_fit(&ps->pool, h, pc->bytes);
}

/* Hull of the net: 0 fully in front of the near plane and on screen, 1 fully
** behind or off screen (drop), 2 straddling the near plane. */
static int net_class(const psurf *ps, net b)
{
	int64_t wmin = INT64_MAX, wmax = INT64_MIN, W = ps->fr->width, H = ps->fr->height;
	int i, j, l = 1, r = 1, t = 1, bo = 1;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			int64_t w = b[i][j][2];
			if (w < wmin) wmin = w;
			if (w > wmax) wmax = w;
		}
	if (wmax < ps->near_q32)
		return 1;
	if (wmin < ps->near_q32)
		return 2;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			int64_t w = b[i][j][2], x = b[i][j][0], y = b[i][j][1];
			/* x / w < 0 etc., w > 0; x and w in Q32, W and H integers */
			if (x >= 0) l = 0;
			if (y >= 0) t = 0;
			if (x <= W * w) r = 0;
			if (y <= H * w) bo = 0;
		}
	return l || r || t || bo;
}

/* The piece's homogeneous frame (see ps_piece): origin at the middle of the
** projected hull, W scaled to the size of Xh'', Yh''. Transforms the net. */
static void set_frame(const psurf *ps, ps_piece *pc, net b)
{
	int64_t xmin = INT64_MAX, xmax = INT64_MIN, ymin = INT64_MAX, ymax = INT64_MIN;
	uint64_t mxy = 0, mw = 0;
	int i, j, k;
	(void)ps;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			int64_t x = ps_proj_q16(b[i][j][0], b[i][j][2]), y = ps_proj_q16(b[i][j][1], b[i][j][2]);
			if (x < xmin) xmin = x;
			if (x > xmax) xmax = x;
			if (y < ymin) ymin = y;
			if (y > ymax) ymax = y;
		}
	/* W >= near > 0 on the hull: the projections are bounded */
	pc->ox = (int32_t)pl_fsar(xmin / 2 + xmax / 2, 16);
	pc->oy = (int32_t)pl_fsar(ymin / 2 + ymax / 2, 16);
	if (pc->ox > 1 << 20) pc->ox = 1 << 20;
	if (pc->ox < -(1 << 20)) pc->ox = -(1 << 20);
	if (pc->oy > 1 << 20) pc->oy = 1 << 20;
	if (pc->oy < -(1 << 20)) pc->oy = -(1 << 20);
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			b[i][j][0] -= pc->ox * b[i][j][2];
			b[i][j][1] -= pc->oy * b[i][j][2];
			mxy |= ps_abs64(b[i][j][0]) | ps_abs64(b[i][j][1]);
			mw |= ps_abs64(b[i][j][2]);
		}
	k = (int)pl_bitlen64(mxy) - (int)pl_bitlen64(mw);
	if (k < 0)
		k = 0;
	if (k > 12)
		k = 12;
	pc->kw = k;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			b[i][j][2] *= (int64_t)1 << k;
}

/* Builds one piece from sc->b (local range (s0, t0, lev)); links it. Returns 0,
** 1 (split it), or an error. */
static int build_piece(psurf *ps, prep_scratch *sc, uint32_t id, uint16_t mat, pl_q30 s0,
                       pl_q30 t0, uint32_t lev)
{
	uint32_t h = pl_pool_alloc_fit(&ps->pool, sizeof(ps_piece));
	ps_piece *pc;
	int collapsed, err, k;
	int32_t r0 = INT32_MAX, r1 = INT32_MIN;
	if (!h)
		return PL_ERR_NOMEM;
	pc = pl_pool_ptr(&ps->pool, h);
	memset(pc, 0, sizeof *pc);
	pc->id = (uint16_t)id;
	pc->mat = mat;
	pc->s0 = s0;
	pc->t0 = t0;
	pc->lev = (uint8_t)lev;
	pc->bytes = (uint16_t)sizeof(ps_piece);
	{
		int64_t wmin = INT64_MAX;
		int i, j;
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++)
				if (sc->b[i][j][2] < wmin)
					wmin = sc->b[i][j][2];
		/* W in Q32: to Q16 for the camera's depth */
		pc->zmin = pl_camera_depth(&ps->fr->cam, (pl_q16)pl_fsar(wmin, 16));
	}
	pc->orient = (uint8_t)orient_net(sc->b, &collapsed);
	set_frame(ps, pc, sc->b);
	pl_fpatch_from_bezier(&pc->fp, (const int64_t (*)[4][3])sc->b, collapsed);
	prep_edges(ps, pc, sc);
	{
		/* the block ends after the piece's own edges (the rest goes back to the
		** pool, where its silhouette block may take it next) */
		size_t keep = offsetof(ps_piece, edge) + (size_t)pc->nedge * sizeof(ps_edgep);
		pl_pool_shrink_fit(&ps->pool, h, sizeof(ps_piece), keep);
		pc->bytes = (uint16_t)keep;
	}
	err = prep_sil(ps, pc, sc);
	if (err) {
		pl_pool_free_fit(&ps->pool, h, pc->bytes);
		return err;
	}
	for (k = 0; k < pc->nedge; k++) {
		if (pc->edge[k].r0 < r0) r0 = pc->edge[k].r0;
		if (pc->edge[k].r1 > r1) r1 = pc->edge[k].r1;
	}
	if (pc->sil) {
		const ps_sil *sl = pl_pool_ptr(&ps->pool, pc->sil);
		for (k = 0; k < sl->nsilp; k++) {
			if (ps_sil_pieces(sl)[k].r0 < r0) r0 = ps_sil_pieces(sl)[k].r0;
			if (ps_sil_pieces(sl)[k].r1 > r1) r1 = ps_sil_pieces(sl)[k].r1;
		}
	}
	if (r0 > r1) {
		ps_free_piece(ps, (uint16_t)h);
		return 0;
	}
	pc->r0 = (int16_t)r0;
	pc->r1 = (int16_t)r1;
	{
		/* the active list is kept nearest first, so that pieces behind what is
		** drawn already can be passed over (psurf_row.c) */
		uint16_t *link = &ps->active;
		while (*link && ((const ps_piece *)pl_pool_ptr(&ps->pool, *link))->zmin <= pc->zmin)
			link = &((ps_piece *)pl_pool_ptr(&ps->pool, *link))->next;
		pc->next = *link;
		*link = (uint16_t)h;
	}
	return 0;
}

int ps_enter_patch(psurf *ps, const pl_object *o, uint32_t q)
{
	prep_scratch *sc = ps->scratch;
	const pl_patchset *set = o->patches;
	const pl_patch *p = &set->patch[q];
	uint32_t id = o->id_base + 1 + q;
	uint16_t mat = set->patch_mat ? set->patch_mat[q] : set->mat;
	int np = 1, err;
	sc->pend[0].s0 = sc->pend[0].t0 = 0;
	sc->pend[0].lev = 0;
	while (np > 0) {
		pl_q30 s0 = sc->pend[np - 1].s0, t0 = sc->pend[np - 1].t0;
		uint32_t lev = sc->pend[np - 1].lev, l;
		int cls;
		np--;
		if (make_net(&ps->fr->cam, p, sc->b))
			continue;               /* outside the eye-space range: not drawn */
		for (l = 0; l < lev; l++) {
			uint32_t bit = 29 - l;
			net_half(sc->b, 0, (int)(((uint32_t)s0 >> bit) & 1));
			net_half(sc->b, 1, (int)(((uint32_t)t0 >> bit) & 1));
		}
		cls = net_class(ps, sc->b);
		if (cls == 1)
			continue;
		if (cls == 0) {
			err = build_piece(ps, sc, id, mat, s0, t0, lev);
			if (err < 0)
				return err;
			if (err == 0)
				continue;
			ps->n_pair_bad++;
		}
		if (lev >= PS_MAX_SPLIT + 2 || (cls == 2 && lev >= PS_MAX_SPLIT) ||
		    np + 4 > (int)(sizeof sc->pend / sizeof sc->pend[0]))
			continue;                /* dropped (behind the eye, or too complicated) */
		{
			pl_q30 hs = (pl_q30)((uint32_t)PL_Q30_ONE >> (lev + 1));
			int c;
			for (c = 0; c < 4; c++) {
				sc->pend[np].s0 = s0 + ((c & 1) ? hs : 0);
				sc->pend[np].t0 = t0 + ((c & 2) ? hs : 0);
				sc->pend[np].lev = lev + 1;
				np++;
			}
		}
	}
	return 0;
}

int ps_patch_rows(const psurf *ps, const pl_patch *p, int32_t *y0, int32_t *y1)
{
	net b;
	int64_t ymin = INT64_MAX, ymax = INT64_MIN;
	int i, j, cls;
	if (make_net(&ps->fr->cam, p, b))
		return PL_YSCAN_SKIP;
	cls = net_class(ps, b);
	if (cls == 1)
		return PL_YSCAN_SKIP;
	if (cls == 2) {
		*y0 = 0;
		*y1 = ps->fr->height - 1;
		return 0;
	}
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			int64_t yq = ps_proj_q16(b[i][j][1], b[i][j][2]);
			if (yq < ymin) ymin = yq;
			if (yq > ymax) ymax = yq;
		}
	*y0 = pl_px_ceil(ymin) - 1;
	*y1 = pl_px_ceil(ymax);
	return 0;
}

int ps_cubic_roots(const int64_t a[4], pl_q30 roots[3])
{
	bnode stk[BSTACK];
	int64_t b[9];
	power_to_bern(a, 3, b);
	return bern_roots(stk, b, 3, roots, 3);
}
