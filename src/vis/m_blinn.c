/* Blinn's method and Whitted's (Coviak 1981, 5.2 and 5.3) on the shared
** preprocessor and Y scan (psurf.h), with the X scans that characterise them:
**
** blinn: the iteration points of a span are its ends (edge intersections found by
** univariate Newton, eq. 5.5, silhouette intersections by bivariate Newton, eq.
** 5.6) and key visual points between them at constant angular increments of the
** normal (Fig. 5-5b): a segment is cut at its middle while the normals at its
** ends differ by more than the increment (--tol DEG, default 8). Between iteration
** points: Phong (normals interpolated and renormalised) or Gouraud (--shade
** gouraud: intensities), (s, t) linear, depth a cubic Hermite of the depths and
** their slopes along the row at the iteration points (so patches meeting each
** other meet on curves close to the true ones, not on the straight chords of
** Fig. 5-6).
**
** whitted: every patch is a net of cubic curves (eq. 5.7 edges, eq. 5.8 interior
** curves Q(s, k), Q(k, t), --curves N of each per patch, default 3) and its
** silhouettes, approximated by piecewise Hermite cubics through the traced
** contour (Appendix A: the span ends on silhouettes come from those cubics, not
** from Newton). The Y scan solves y(.) = Yscan for each cubic (eq. 5.9: a cubic
** equation, several roots where the curve is not monotonic); the intersections
** cut each span into segments with exact normals at their ends, Phong between,
** (s, t) linear, depth as for Blinn.
*/
#include "psurf.h"

typedef struct ipt {
	int64_t x;                  /* Q16 pixels */
	pl_q30 u, v;
	pl_q30 n[3];
	pl_depth z;
	int64_t zx;                 /* depth per pixel along the row; PS_NO_SLOPE near a fold */
	pl_c15 rgb[3];
} ipt;

#define PS_NO_SLOPE INT64_MIN

typedef struct bw {
	int mode;                   /* PL_SHADE_PHONG, _GOURAUD or _FLAT */
	pl_q30 cosmax;              /* blinn: cosine of the angular increment */
	pl_q30 coshalf;             /* and of half of it */
	uint32_t curves;            /* whitted */
	int whitted;
} bw;

/* The depth's slope along the row at the solved point q (central difference
** one pixel each way along the row's tangent), or PS_NO_SLOPE where the
** parameters move fast (next to a fold, where depth goes as a square root). */
static int64_t depth_slope(psurf *ps, const ps_piece *pc, const ps_pt *q, pl_depth z)
{
	int64_t d1[2], d2[2], u, v;
	pl_fpoint f;
	pl_depth zp, zm;
	int one = 0;
	ps_row_derivs(ps, pc, q, 0, d1, d2);
	if (ps_abs64(d1[0]) > ((int64_t)1 << 27) || ps_abs64(d1[1]) > ((int64_t)1 << 27) ||
	    (d1[0] == 0 && d1[1] == 0))
		return PS_NO_SLOPE;
	u = (int64_t)q->u + d1[0];
	v = (int64_t)q->v + d1[1];
	if (u < 0 || v < 0 || u > PL_Q30_ONE || v > PL_Q30_ONE) {
		zp = z;
		one = 1;
	} else {
		pl_fpatch_eval(&pc->fp, (pl_q30)u, (pl_q30)v, 0, &f);
		zp = ps_depth(ps, pc, &f);
	}
	u = (int64_t)q->u - d1[0];
	v = (int64_t)q->v - d1[1];
	if (u < 0 || v < 0 || u > PL_Q30_ONE || v > PL_Q30_ONE) {
		if (one)
			return PS_NO_SLOPE;
		zm = z;
		one = 1;
	} else {
		pl_fpatch_eval(&pc->fp, (pl_q30)u, (pl_q30)v, 0, &f);
		zm = ps_depth(ps, pc, &f);
	}
	return one ? (int64_t)zp - (int64_t)zm : ((int64_t)zp - (int64_t)zm) / 2;
}

/* An iteration point at the span's crossing (u, v), image x; kind: PS_END_*. */
static void at_uv(psurf *ps, const ps_piece *pc, pl_q30 u, pl_q30 v, int64_t x, int kind, ipt *p)
{
	ps_pt q;
	q.u = u;
	q.v = v;
	q.x = x;
	pl_fpatch_eval(&pc->fp, u, v, 1, &q.f);
	q.order = 1;
	p->x = x;
	p->u = u;
	p->v = v;
	ps_normal(ps, pc, &q.f, p->n);
	p->z = ps_depth(ps, pc, &q.f);
	p->zx = kind == PS_END_FOLD ? PS_NO_SLOPE : depth_slope(ps, pc, &q, p->z);
}

/* Depth between a and c at t (Q30): the cubic Hermite of the ends' depths and
** slopes (the chord's slope where one is missing), so that surfaces meeting
** each other meet on a curve, not on the chords of Fig. 5-6. */
static pl_depth depth_at(const ipt *a, const ipt *c, int64_t t)
{
	int64_t L = c->x - a->x, D = (int64_t)c->z - a->z, m0, m1, t1 = t >> 6, t2, t3, z;
	const int64_t lim = (int64_t)1 << 32;
	m0 = a->zx == PS_NO_SLOPE ? D : pl_fsar(a->zx * L, 16);
	m1 = c->zx == PS_NO_SLOPE ? D : pl_fsar(c->zx * L, 16);
	if (m0 > lim) m0 = lim;
	if (m0 < -lim) m0 = -lim;
	if (m1 > lim) m1 = lim;
	if (m1 < -lim) m1 = -lim;
	t2 = (t1 * t1) >> 24;
	t3 = (t2 * t1) >> 24;
	z = (int64_t)a->z + pl_fsar(m0 * t1, 24) + pl_fsar((3 * D - 2 * m0 - m1) * t2, 24) +
	    pl_fsar((m0 + m1 - 2 * D) * t3, 24);
	if (z < 0)
		z = 0;
	if (z > (int64_t)PL_DEPTH_FAR - 1)
		z = (int64_t)PL_DEPTH_FAR - 1;
	return (pl_depth)z;
}

static void shade_pt(psurf *ps, const ps_piece *pc, const bw *b, ipt *p)
{
	if (b->mode == PL_SHADE_GOURAUD) {
		int32_t px = (int32_t)pl_fsar(p->x, 16);
		if (px < 0)
			px = 0;
		if (px >= ps->fr->width)
			px = ps->fr->width - 1;
		ps_shade_at(ps, &ps->fr->scene->mat[pc->mat], p->n, px, p->z, p->rgb);
	}
}

static int64_t lerp64(int64_t a, int64_t b, int64_t t)
{
	return a + pl_fsar((b - a) * t, 30);
}

/* The pixels whose centres lie in [a.x, b.x) (within [x0, x1] of the span),
** interpolated between the iteration points a and b. */
static void segment(psurf *ps, const ps_piece *pc, const bw *b, const ipt *a, const ipt *c, int32_t x0,
                    int32_t x1)
{
	int32_t p0 = pl_px_ceil(a->x), p1 = pl_px_ceil(c->x) - 1, x;
	int64_t dx = c->x - a->x;
	if (p0 < x0)
		p0 = x0;
	if (p1 > x1)
		p1 = x1;
	for (x = p0; x <= p1; x++) {
		int64_t xc = (int64_t)x * PL_Q16_ONE + PL_Q16_ONE / 2;
		int64_t t = dx > 0 ? ((xc - a->x) << 30) / dx : 0;
		pl_q30 n[3], u, v;
		pl_depth z;
		int k;
		if (t < 0) t = 0;
		if (t > PL_Q30_ONE) t = PL_Q30_ONE;
		if (b->mode == PL_SHADE_FLAT) {
			n[0] = a->n[0];
			n[1] = a->n[1];
			n[2] = a->n[2];
		} else {
			int64_t m[3];
			/* the two normals turned to one side before interpolating */
			int flip = (int64_t)a->n[0] * c->n[0] + (int64_t)a->n[1] * c->n[1] + (int64_t)a->n[2] * c->n[2] < 0;
			for (k = 0; k < 3; k++)
				m[k] = lerp64(a->n[k], flip ? -c->n[k] : c->n[k], t);
			if (pl_normalize64_q30(m[0], m[1], m[2], n)) {
				n[0] = a->n[0];
				n[1] = a->n[1];
				n[2] = a->n[2];
			}
		}
		z = depth_at(a, c, t);
		u = (pl_q30)lerp64(a->u, c->u, t);
		v = (pl_q30)lerp64(a->v, c->v, t);
		if (b->mode == PL_SHADE_GOURAUD) {
			pl_c15 rgb[3];
			for (k = 0; k < 3; k++)
				rgb[k] = (pl_c15)lerp64(a->rgb[k], c->rgb[k], t);
			ps_frag_rgb(ps, pc, x, z, n, rgb, u, v);
		} else {
			ps_frag(ps, pc, x, z, n, u, v);
		}
	}
}

/* ---- Blinn ------------------------------------------------------------------------ */

#define BSTK 24

static void blinn_span(psurf *ps, const ps_piece *pc, const ps_span *sp)
{
	const bw *b = ps->mctx;
	int32_t x0 = pl_px_ceil(sp->xl), x1 = pl_px_ceil(sp->xr) - 1;
	ipt stk[BSTK], cur;
	int n = 0;
	if (x0 < 0)
		x0 = 0;
	if (x1 > ps->fr->width - 1)
		x1 = ps->fr->width - 1;
	if (x0 > x1)
		return;
	at_uv(ps, pc, sp->ul, sp->vl, sp->xl, sp->kl, &cur);
	at_uv(ps, pc, sp->ur, sp->vr, sp->xr, sp->kr, &stk[0]);
	shade_pt(ps, pc, b, &cur);
	shade_pt(ps, pc, b, &stk[0]);
	n = 1;
	while (n > 0) {
		ipt *top = &stk[n - 1];
		int64_t c = pl_fsar((int64_t)cur.n[0] * top->n[0] + (int64_t)cur.n[1] * top->n[1] +
		                    (int64_t)cur.n[2] * top->n[2], 30);
		int64_t xm = (cur.x + top->x) / 2;
		int32_t pm = pl_px_ceil(cur.x), pt = pl_px_ceil(top->x);
		if (c < 0)
			c = -c;
		/* a key visual point in the middle while the normal turns by more than the
		** increment and a pixel centre lies between; on a long segment whose ends
		** agree, also where the normal in the middle leaves the interpolated one
		** by more than half the increment (a bump or a dip between the ends) */
		if ((c < b->cosmax || pt - pm >= 16 || cur.zx == PS_NO_SLOPE || top->zx == PS_NO_SLOPE) &&
		    n < BSTK && pt - pm >= 2) {
			ps_pt q;
			ipt *mid = &stk[n];
			q.u = cur.u + (pl_q30)(((int64_t)top->u - cur.u) / 2);
			q.v = cur.v + (pl_q30)(((int64_t)top->v - cur.v) / 2);
			q.x = cur.x;
			if (ps_solve(ps, pc, xm, 1, sp->side, 12, &q) == 0 ||
			    /* Newton from the middle of the parameters missed: walk from an end */
			    ps_span_first(ps, pc, cur.zx == PS_NO_SLOPE ? PS_END_FOLD : PS_END_EDGE, cur.u, cur.v,
			                  cur.x, xm, sp->side, &q) == 0 ||
			    ps_span_first(ps, pc, top->zx == PS_NO_SLOPE ? PS_END_FOLD : PS_END_EDGE, top->u, top->v,
			                  top->x, xm, sp->side, &q) == 0) {
				mid->x = xm;
				mid->u = q.u;
				mid->v = q.v;
				ps_normal(ps, pc, &q.f, mid->n);
				mid->z = ps_depth(ps, pc, &q.f);
				mid->zx = depth_slope(ps, pc, &q, mid->z);
				if (c >= b->cosmax) {
					/* the ends agree: keep the middle only if it departs from the
					** interpolation, in normal (half the increment) or in depth
					** (2^-14 of the distance term, as hybrid's criterion) */
					int64_t dz = (int64_t)mid->z - depth_at(&cur, top, PL_Q30_ONE / 2);
					int64_t ztol = ((int64_t)PL_DEPTH_FAR - mid->z) >> 14;
					pl_q30 avg[3];
					int64_t cm;
					int flip = (int64_t)cur.n[0] * top->n[0] + (int64_t)cur.n[1] * top->n[1] +
					           (int64_t)cur.n[2] * top->n[2] < 0;
					if (pl_normalize64_q30((int64_t)cur.n[0] + (flip ? -top->n[0] : top->n[0]),
					                       (int64_t)cur.n[1] + (flip ? -top->n[1] : top->n[1]),
					                       (int64_t)cur.n[2] + (flip ? -top->n[2] : top->n[2]), avg) == 0) {
						cm = pl_fsar((int64_t)avg[0] * mid->n[0] + (int64_t)avg[1] * mid->n[1] +
						             (int64_t)avg[2] * mid->n[2], 30);
						if (cm < 0)
							cm = -cm;
						if (cm >= b->coshalf && dz <= ztol && dz >= -ztol) {
							segment(ps, pc, b, &cur, top, x0, x1);
							cur = *top;
							n--;
							continue;
						}
					}
				}
				shade_pt(ps, pc, b, mid);
				n++;
				continue;
			}
		}
		segment(ps, pc, b, &cur, top, x0, x1);
		cur = *top;
		n--;
	}
	/* a pixel centre exactly at the right end belongs to the span's right neighbour */
}

/* ---- Whitted ------------------------------------------------------------------------ */

#define WMAX 64

/* The intersections of the row with the interior curves u = k / (N + 1) (dir 0)
** or v = k / (N + 1) (dir 1) that lie on the span, appended to p[*n]. */
static void curve_points(psurf *ps, const ps_piece *pc, const ps_span *sp, const bw *b, int dir,
                         ipt *p, int *n)
{
	uint32_t k, N = b->curves;
	const pl_fpatch *fp = &pc->fp;
	for (k = 1; k <= N && *n < WMAX; k++) {
		pl_q30 c = (pl_q30)(((int64_t)k << 30) / (N + 1)), roots[3];
		int64_t g[4];
		int j, i, nr;
		/* the cubic along the curve: components' coefficients by Horner in c */
		int64_t yh[4], w[4];
		for (j = 0; j < 4; j++) {
			int64_t ay = 0, aw = 0;
			for (i = 3; i >= 0; i--) {
				int32_t cy = dir ? fp->c[1][j][i] : fp->c[1][i][j];
				int32_t cw = dir ? fp->c[2][j][i] : fp->c[2][i][j];
				ay = pl_fsar(ay * c, 30) + cy;
				aw = pl_fsar(aw * c, 30) + cw;
			}
			yh[j] = ay;
			w[j] = aw;
		}
		/* y(.) = Yscan (eq. 5.9): Yh - y W = 0 */
		for (j = 0; j < 4; j++)
			g[j] = yh[j] - ps_cw(pc, ps->yc, pc->oy, w[j]);
		nr = ps_cubic_roots(g, roots);
		for (i = 0; i < nr && *n < WMAX; i++) {
			pl_q30 u = dir ? roots[i] : c, v = dir ? c : roots[i];
			pl_fpoint f;
			int64_t x;
			pl_fpatch_eval(fp, u, v, 1, &f);
			x = ps_x_of(pc, &f);
			/* on this span: inside its x range, on its side of the folds */
			if (x <= sp->xl || x >= sp->xr || ps_sign_s(&f) != sp->side)
				continue;
			p[*n].x = x;
			p[*n].u = u;
			p[*n].v = v;
			ps_normal(ps, pc, &f, p[*n].n);
			p[*n].z = ps_depth(ps, pc, &f);
			{
				ps_pt q;
				q.u = u;
				q.v = v;
				q.x = x;
				q.f = f;
				q.order = 1;
				p[*n].zx = depth_slope(ps, pc, &q, p[*n].z);
			}
			shade_pt(ps, pc, b, &p[*n]);
			(*n)++;
		}
	}
}

static void whitted_span(psurf *ps, const ps_piece *pc, const ps_span *sp)
{
	const bw *b = ps->mctx;
	int32_t x0 = pl_px_ceil(sp->xl), x1 = pl_px_ceil(sp->xr) - 1;
	ipt p[WMAX + 2];
	int n = 0, i;
	if (x0 < 0)
		x0 = 0;
	if (x1 > ps->fr->width - 1)
		x1 = ps->fr->width - 1;
	if (x0 > x1)
		return;
	at_uv(ps, pc, sp->ul, sp->vl, sp->xl, sp->kl, &p[n]);
	shade_pt(ps, pc, b, &p[n++]);
	curve_points(ps, pc, sp, b, 0, p, &n);
	curve_points(ps, pc, sp, b, 1, p, &n);
	at_uv(ps, pc, sp->ur, sp->vr, sp->xr, sp->kr, &p[n]);
	shade_pt(ps, pc, b, &p[n++]);
	/* the segments in x order (the curve points were found by curve) */
	for (i = 2; i < n - 1; i++) {
		ipt t = p[i];
		int j = i;
		while (j > 1 && p[j - 1].x > t.x) {
			p[j] = p[j - 1];
			j--;
		}
		p[j] = t;
	}
	for (i = 0; i + 1 < n; i++)
		segment(ps, pc, b, &p[i], &p[i + 1], x0, x1);
}

/* ---- the methods ------------------------------------------------------------------------ */

static const ps_xmethod blinn_x = { blinn_span, 0, 0 };
static const ps_xmethod whitted_x = { whitted_span, 1, 0 };

static int mode_of(const pl_frame *fr)
{
	pl_shading s = fr->shade_patch;
	return s == PL_SHADE_GOURAUD ? PL_SHADE_GOURAUD : s == PL_SHADE_FLAT ? PL_SHADE_FLAT : PL_SHADE_PHONG;
}

static int blinn_render(pl_frame *fr)
{
	bw b;
	pl_q30 sn;
	pl_q16 deg = fr->opts->tol_deg ? fr->opts->tol_deg : PL_Q16(8);
	memset(&b, 0, sizeof b);
	b.mode = mode_of(fr);
	if (deg < PL_Q16_ONE / 100)
		deg = PL_Q16_ONE / 100;
	pl_sincos_deg(deg, &sn, &b.cosmax);
	pl_sincos_deg(deg / 2, &sn, &b.coshalf);
	return ps_render(fr, &blinn_x, &b);
}

static int whitted_render(pl_frame *fr)
{
	bw b;
	memset(&b, 0, sizeof b);
	b.mode = mode_of(fr);
	b.curves = fr->opts->curves ? fr->opts->curves : 3;
	b.whitted = 1;
	if (b.curves > 30)
		return PL_ERR_ARG;
	return ps_render(fr, &whitted_x, &b);
}

const pl_method pl_method_blinn = {
	"blinn", PL_M_MESHES | PL_M_PATCHES | PL_M_STREAMS | PL_M_RESOLVE | PL_M_NORMALS, blinn_render, ps_arena_bytes
};

const pl_method pl_method_whitted = {
	"whitted", PL_M_MESHES | PL_M_PATCHES | PL_M_STREAMS | PL_M_RESOLVE | PL_M_NORMALS, whitted_render, ps_arena_bytes
};
