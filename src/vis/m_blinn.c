/* Blinn's method and Whitted's (Coviak 1981, 5.2 and 5.3) on the shared
** preprocessor and Y scan (psurf.h), with the X scans that characterise them:
**
** blinn: the iteration points of a span are its ends (edge intersections found by
** univariate Newton, eq. 5.5, silhouette intersections by bivariate Newton, eq.
** 5.6) and key visual points between them at constant angular increments of the
** normal (Fig. 5-5b): a segment is cut at its middle while the normals at its
** ends differ by more than the increment (--tol DEG, default 8). Between iteration
** points: Phong (normals interpolated and renormalised) or Gouraud (--shade
** gouraud: intensities), depth and (s, t) linear, so patches meeting each other
** meet along straight chords between iteration points (Fig. 5-6).
**
** whitted: every patch is a net of cubic curves (eq. 5.7 edges, eq. 5.8 interior
** curves Q(s, k), Q(k, t), --curves N of each per patch, default 3) and its
** silhouettes, approximated by piecewise Hermite cubics through the traced
** contour (Appendix A: the span ends on silhouettes come from those cubics, not
** from Newton). The Y scan solves y(.) = Yscan for each cubic (eq. 5.9: a cubic
** equation, several roots where the curve is not monotonic); the intersections
** cut each span into segments with exact normals at their ends, Phong between,
** depth and (s, t) linear.
*/
#include "psurf.h"

typedef struct ipt {
	int64_t x;                  /* Q16 pixels */
	pl_q30 u, v;
	pl_q30 n[3];
	pl_depth z;
	pl_c15 rgb[3];
} ipt;

typedef struct bw {
	int mode;                   /* PL_SHADE_PHONG, _GOURAUD or _FLAT */
	pl_q30 cosmax;              /* blinn: cosine of the angular increment */
	uint32_t curves;            /* whitted */
	int whitted;
} bw;

/* An iteration point at the span's crossing (u, v), image x. */
static void at_uv(psurf *ps, const ps_piece *pc, pl_q30 u, pl_q30 v, int64_t x, ipt *p)
{
	pl_fpoint f;
	pl_fpatch_eval(&pc->fp, u, v, 1, &f);
	p->x = x;
	p->u = u;
	p->v = v;
	ps_normal(ps, pc, &f, p->n);
	p->z = ps_depth(ps, pc, &f);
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
		z = (pl_depth)lerp64(a->z, c->z, t);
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
	at_uv(ps, pc, sp->ul, sp->vl, sp->xl, &cur);
	at_uv(ps, pc, sp->ur, sp->vr, sp->xr, &stk[0]);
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
		** increment and a pixel centre lies between */
		if (c < b->cosmax && n < BSTK && pt - pm >= 2) {
			ps_pt q;
			ipt *mid = &stk[n];
			q.u = cur.u + (pl_q30)(((int64_t)top->u - cur.u) / 2);
			q.v = cur.v + (pl_q30)(((int64_t)top->v - cur.v) / 2);
			q.x = cur.x;
			if (ps_solve(ps, pc, xm, 1, sp->side, 12, &q) == 0) {
				mid->x = xm;
				mid->u = q.u;
				mid->v = q.v;
				ps_normal(ps, pc, &q.f, mid->n);
				mid->z = ps_depth(ps, pc, &q.f);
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
	at_uv(ps, pc, sp->ul, sp->vl, sp->xl, &p[n]);
	shade_pt(ps, pc, b, &p[n++]);
	curve_points(ps, pc, sp, b, 0, p, &n);
	curve_points(ps, pc, sp, b, 1, p, &n);
	at_uv(ps, pc, sp->ur, sp->vr, sp->xr, &p[n]);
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

static const ps_xmethod blinn_x = { blinn_span, 0 };
static const ps_xmethod whitted_x = { whitted_span, 1 };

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
	"blinn", PL_M_PATCHES | PL_M_STREAMS | PL_M_RESOLVE, blinn_render, ps_arena_bytes
};

const pl_method pl_method_whitted = {
	"whitted", PL_M_PATCHES | PL_M_STREAMS | PL_M_RESOLVE, whitted_render, ps_arena_bytes
};
