/* The pixel-based method (Coviak 1981, 6.1): the Y scan yields each span's ends
** with their (s, t) (psurf.h); the X scan steps one pixel at a time with eq. 6.1,
**   dy = eps = dy/ds ds + dy/dt dt,   dx = delta = dx/ds ds + dx/dt dt,
** delta = one pixel, eps = 0, iterating with the landing point's errors in x and y
** as delta and eps until it is within 2^-10 pixels of the pixel centre (Newton on
** the screen-homogeneous residuals Xh - x W, Yh - y W, so no division), and
** shades each pixel from the exact surface normal at its own (s, t). This is the
** exact reference of the other methods. */
#include "psurf.h"
#ifdef PS_DEBUG
#include <stdio.h>
#define DBG(...) fprintf(stderr, __VA_ARGS__)
#else
#define DBG(...) ((void)0)
#endif

/* Solves pixel px (image x of its centre xc) from p (solved at p->x): direct
** Newton from the first-order prediction, falling back to halving the distance
** when Newton does not converge (a start far away, e.g. a span clipped by the
** image border). */
static int walk_to(psurf *ps, const ps_piece *pc, ps_pt *p, int64_t xc, int side, unsigned order)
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
		if (ps_solve(ps, pc, tx, tx == xc ? order : 1, side, 8, &q) == 0) {
			*p = q;
			if (tx == xc)
				return 0;
			if (maxstep < 64 * PL_Q16_ONE)
				maxstep *= 2;
			continue;
		}
		if (maxstep <= PL_Q16_ONE / 4)
			return -1;
		maxstep /= 2;
	}
	return -1;
}

static void pixel_span(psurf *ps, const ps_piece *pc, const ps_span *sp)
{
	int32_t p0 = pl_px_ceil(sp->xl), p1 = pl_px_ceil(sp->xr) - 1, x, step, xs, xe;
	int ltr, kind, fkind;
	ps_pt p;
	int64_t xend, xfar;
	pl_q30 ufar, vfar;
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
			err = walk_to(ps, pc, &p, xc, sp->side, 1);
		}
		if (err) {
			ps->n_newton_fail++;
			return;
		}
	}
#ifdef PS_DEBUG
	if (pc->id == 6 && ps->y == 80)
		DBG("id6 row80 span xl %lld xr %lld xs %d xe %d\n", (long long)(sp->xl * 1000 / 65536), (long long)(sp->xr * 1000 / 65536), xs, xe);
#endif
	for (x = xs;; x += step) {
		pl_q30 n[3];
		int64_t xc = (int64_t)x * PL_Q16_ONE + PL_Q16_ONE / 2;
		if (x != xs) {
			/* the last pixels before a fold: from the fold (x ~ sqrt there) */
			int err = -1;
			if (fkind == PS_END_FOLD && ps_abs64(xc - xfar) < 2 * PL_Q16_ONE) {
				ps_pt q = p;
				err = ps_from_fold(ps, pc, ufar, vfar, xfar, xc, sp->side, 1, &q);
				if (!err)
					p = q;
			}
			if (err && walk_to(ps, pc, &p, xc, sp->side, 1)) {
				DBG("pixel fail id %u row %d x %d (far %lld kind %d) at uv %lld %lld\n", pc->id, ps->y, x, (long long)(xfar * 1000 / 65536), fkind, (long long)p.u * 1000 / PL_Q30_ONE, (long long)p.v * 1000 / PL_Q30_ONE);
				ps->n_newton_fail++;
				break;
			}
		}
		ps_normal(ps, pc, &p.f, n);
#ifdef PS_DEBUG
		if (pc->id == 6 && ps->y == 80 && x < 92) {
			pl_q30 s1, t1;
			ps_patch_st(pc, p.u, p.v, &s1, &t1);
			DBG("id6 row80 px %d st %lld %lld depth %u x %lld\n", x, (long long)s1 * 10000 / PL_Q30_ONE, (long long)t1 * 10000 / PL_Q30_ONE, (unsigned)ps_depth(ps, pc, &p.f), (long long)(ps_x_of(pc, &p.f) * 1000 / 65536));
		}
#endif
		ps_frag(ps, pc, x, ps_depth(ps, pc, &p.f), n, p.u, p.v);
		if (x == xe)
			break;
	}
}

static const ps_xmethod pixel_x = { pixel_span, 0 };

static int pixel_render(pl_frame *fr)
{
	return ps_render(fr, &pixel_x, NULL);
}

const pl_method pl_method_pixel = {
	"pixel", PL_M_PATCHES | PL_M_MESHES | PL_M_STREAMS | PL_M_RESOLVE, pixel_render, ps_arena_bytes
};
