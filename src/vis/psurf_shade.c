/* Shading of the patch scan-line methods' fragment lines (psurf.h): eq. 3.4 as
** pl_shade_point() computes it, for the resolved fragments of one row, before the
** pipeline ends the line (which then only copies the colours). What makes it
** cheaper per pixel than shading each fragment on its own:
**   - the direction to the viewer is normalised exactly every 16 pixels and
**     interpolated linearly in between (its error, about (16 / 2F)^2 / 8 of a unit,
**     is below 1e-5 for the focal lengths of real images, i.e. below the Q1.15
**     normals' own rounding), so no square root per pixel;
**   - cos(beta)^n by repeated squaring in Q2.30 (32 x 32 -> 64-bit products):
**     within a few 2^-30 of pl_q30_pow's Q0.62 result, far below the Q15 output.
** Used when every light is directional and there are neither shadows nor surface
** analysis; otherwise the pipeline shades the fragments itself (or, for the
** antialiasing sub-rows, pl_shade_fragment here). */
#include "psurf.h"

#define VSHIFT 4
#define VSTEP (1 << VSHIFT)

static inline int32_t dot30(const int32_t a[3], const int32_t b[3])
{
	return (int32_t)pl_fsar((int64_t)a[0] * b[0] + (int64_t)a[1] * b[1] + (int64_t)a[2] * b[2], 30);
}

/* x^n for x in [0, 1] (Q2.30), n >= 1, Q2.30. */
static inline int32_t pow30(int32_t x, unsigned n)
{
	int64_t r = PL_Q30_ONE, b = x;
	for (;;) {
		if (n & 1u)
			r = (r * b + (1 << 29)) >> 30;
		n >>= 1;
		if (!n || !r)
			return (int32_t)r;
		b = (b * b + (1 << 29)) >> 30;
	}
}

/* The unit direction towards the viewer at pixel x of row y, Q2.30. */
static void view_dir(const pl_frame *fr, int32_t x, int32_t y, int32_t v[3])
{
	pl_nvec3 d = pl_frame_view_dir(fr, x * PL_Q16_ONE + PL_Q16_ONE / 2, y * PL_Q16_ONE + PL_Q16_ONE / 2);
	v[0] = d.x;
	v[1] = d.y;
	v[2] = d.z;
}

/* Whether pixel x of fl has its colour, and where it goes: fl's rgb (lit), or,
** for a fragment line without colour arrays (the pipeline's own, see
** pl_fragline_fields), straight into the pipeline's colour line, covered. */
static inline int is_lit(const pl_frame *fr, const pl_fragline *fl, int32_t x)
{
	return fl->lit ? fl->lit[x] != 0 : fr->pipe.cov ? fr->pipe.cov[x] != 0 : fr->pipe.frags_lit;
}

static inline pl_c15 *lit_rgb(pl_frame *fr, pl_fragline *fl, int32_t x)
{
	if (fl->lit) {
		fl->lit[x] = 1;
		return fl->rgb + 3 * x;
	}
	if (fr->pipe.cov)
		fr->pipe.cov[x] = PL_C_ONE;
	return fr->pipe.acc + 3 * x;
}

/* Every unlit fragment of fl through pl_shade_fragment (point lights, shadows). */
static void shade_slow(pl_frame *fr, pl_fragline *fl, int32_t y)
{
	const pl_material *m = NULL;
	uint32_t mid = 0;
	int32_t x;
	for (x = 0; x < fr->width; x++) {
		if (!fl->id[x] || is_lit(fr, fl, x))
			continue;
		if (fl->id[x] != mid) {
			mid = fl->id[x];
			m = pl_scene_material(fr->scene, mid);
		}
		{
			/* through copies: the colour may go where the normal is (acc_nrm) */
			int16_t *nq = fl->nrm + 3 * x, n[3] = { nq[0], nq[1], nq[2] };
			pl_c15 c[3], *out;
			pl_shade_fragment(fr, m, n, x, y, fl->depth[x], c);
			nq[0] = n[0];
			nq[1] = n[1];
			nq[2] = n[2];
			out = lit_rgb(fr, fl, x);
			out[0] = c[0];
			out[1] = c[1];
			out[2] = c[2];
		}
	}
	if (fl == fr->pipe.frags)
		fr->pipe.frags_lit = 1;
}

void ps_shade_line(pl_frame *fr)
{
	ps_shade_fl(fr, fr->pipe.frags, fr->pipe.y, 0);
}

void ps_shade_fl(pl_frame *fr, pl_fragline *fl, int32_t y, int all)
{
	const pl_shader *sh = &fr->shader;
	const pl_material *m = NULL;
	uint32_t mid = 0, i;
	int32_t x, vx = -1;
	int32_t v0[3], v1[3], l[PL_MAX_LIGHTS][3];
	int64_t amb[3] = { 0, 0, 0 };
	if (!fl)
		return;
	if ((PL_WITH_ST && fr->ana) || (PL_WITH_POINT_LIGHTS && fr->shadow.vis)) {
		if (all)
			shade_slow(fr, fl, y);
		return;
	}
	for (i = 0; i < sh->n; i++) {
		if (PL_WITH_POINT_LIGHTS && sh->kind[i] != PL_LIGHT_DIR) {
			/* point lights: the pipeline's shading */
			if (all)
				shade_slow(fr, fl, y);
			return;
		}
		l[i][0] = sh->dir[i].x;
		l[i][1] = sh->dir[i].y;
		l[i][2] = sh->dir[i].z;
	}
	for (x = 0; x < fr->width; x++) {
		int32_t n[3], v[3], nv, c;
		int64_t acc[3];
		int16_t *nq = fl->nrm + 3 * x;
		int64_t f;
		pl_c15 *out;
		if (!fl->id[x] || is_lit(fr, fl, x))
			continue;
		if (fl->id[x] != mid) {
			mid = fl->id[x];
			m = pl_scene_material(fr->scene, mid);
			for (c = 0; c < 3; c++)
				amb[c] = ((int64_t)m->r[c] * sh->ambient) >> 30;
		}
		/* the view direction, exact at multiples of VSTEP, linear between
		** (VSTEP = 2^VSHIFT: (v1 - v0) (x - vx) / VSTEP, floored) */
		if (vx < 0 || x >= vx + VSTEP) {
			vx = x - x % VSTEP;
			view_dir(fr, vx, y, v0);
			view_dir(fr, vx + VSTEP, y, v1);
		}
		f = x - vx;
		for (c = 0; c < 3; c++)
			v[c] = v0[c] + (int32_t)pl_fsar((int64_t)(v1[c] - v0[c]) * f, VSHIFT);
		n[0] = nq[0] * 32768;
		n[1] = nq[1] * 32768;
		n[2] = nq[2] * 32768;
		nv = dot30(n, v);
		if (nv < 0) {
			/* facing the viewer (the fragment line keeps the turned normal) */
			n[0] = -n[0];
			n[1] = -n[1];
			n[2] = -n[2];
			nq[0] = (int16_t)-nq[0];
			nq[1] = (int16_t)-nq[1];
			nq[2] = (int16_t)-nq[2];
			nv = -nv;
		}
		for (c = 0; c < 3; c++)
			acc[c] = amb[c];
		for (i = 0; i < sh->n; i++) {
			int32_t ct = dot30(n, l[i]), cb, spec = 0;
			if (ct <= 0)
				continue;
			/* cos(beta) = R . V, R = 2 (N . L) N - L */
			cb = (int32_t)(pl_fsar(2 * (int64_t)ct * nv, 30) - dot30(l[i], v));
			if (cb > 0 && m->ks > 0) {
				if (cb > PL_Q30_ONE)
					cb = PL_Q30_ONE;
				spec = (int32_t)(((int64_t)m->ks * (m->n ? pow30(cb, m->n) : PL_Q30_ONE)) >> 30);
			}
			for (c = 0; c < 3; c++) {
				int64_t w = spec + (((int64_t)m->r[c] * ct) >> 30);
				acc[c] += (w * sh->srgb[i][c]) >> 30;
			}
		}
		out = lit_rgb(fr, fl, x);
		for (c = 0; c < 3; c++) {
			int64_t q = acc[c] >> 15;
			out[c] = (pl_c15)(q < 0 ? 0 : q > PL_C_ONE ? PL_C_ONE : q);
		}
	}
	if (fl == fr->pipe.frags)
		fr->pipe.frags_lit = 1;   /* every fragment of the row has its colour */
}

void ps_shade_at(const psurf *ps, const pl_material *m, const pl_q30 n[3], int32_t x, pl_depth z,
                 pl_c15 rgb[3])
{
	const pl_frame *fr = ps->fr;
	int16_t q[3];
	int k;
	for (k = 0; k < 3; k++) {
		int64_t r = pl_rshr64(n[k], 15);
		q[k] = (int16_t)(r > 32767 ? 32767 : r < -32767 ? -32767 : r);
	}
	pl_shade_fragment(fr, m, q, x, ps->y, z, rgb);
}
