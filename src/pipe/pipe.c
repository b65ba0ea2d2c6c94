/* The one pixel pipeline: spans or fragment lines -> shading -> composition over
** the background -> pixel format and dither -> the port, one line at a time.
**
** Per row the pipeline holds a colour line `acc` (premultiplied Q15 RGB) and its
** coverage `cov` (Q15). DIRECT spans overwrite them; RESOLVE spans go into the
** fragment line (the line depth buffer) and are shaded once per pixel when the row
** ends (or before the first OVER span), so hidden surfaces cost no shading; OVER
** and ADD spans are shaded at once and composited. The final colour is
** acc + (1 - cov) * background.
*/
#include "../core.h"

#define ALIGN_PAD ((size_t)PL_ARENA_ALIGN)

/* fragline.lit: 0 = shade from nrm, 1 = rgb is final, LIT_DIRECT = put with
** PL_PUT_DIRECT, the colour is already in acc (the fragment is kept for aux) */
#define LIT_DIRECT 2

size_t pl_fragline_bytes(int32_t width, unsigned fields)
{
	size_t w = (size_t)width;
	size_t n = w * (sizeof(pl_depth) + sizeof(uint16_t) + 3 * sizeof(int16_t)) + 3 * ALIGN_PAD;
	if (fields & PL_FL_RGB)
		n += w * (3 * sizeof(pl_c15) + 1) + 2 * ALIGN_PAD;
	if (fields & PL_FL_ST)
		n += w * 2 * sizeof(pl_q30) + ALIGN_PAD;
	return n;
}

int pl_fragline_alloc(pl_arena *a, int32_t width, unsigned fields, pl_fragline *fl)
{
	size_t w = (size_t)width;
	int rgb = (fields & PL_FL_RGB) != 0, st = (fields & PL_FL_ST) != 0;
	/* depth, id and nrm in one block (pl_line_idle hands it out between rows) */
	unsigned char *m = pl_arena_array(a, w, sizeof(pl_depth) + sizeof(uint16_t) + 3 * sizeof(int16_t));
	fl->depth = (pl_depth *)(void *)m;
	fl->id = m ? (uint16_t *)(void *)(m + w * sizeof(pl_depth)) : NULL;
	fl->nrm = m ? (int16_t *)(void *)(m + w * (sizeof(pl_depth) + sizeof(uint16_t))) : NULL;
	fl->rgb = rgb ? pl_arena_array(a, 3 * w, sizeof *fl->rgb) : NULL;
	fl->lit = rgb ? pl_arena_array(a, w, sizeof *fl->lit) : NULL;
	fl->st = st ? pl_arena_array(a, 2 * w, sizeof *fl->st) : NULL;
	if (!fl->depth || !fl->id || !fl->nrm || (rgb && (!fl->rgb || !fl->lit)) || (st && !fl->st))
		return PL_ERR_NOMEM;
	if (fl->st)   /* defined (s, t) = (0, 0) where a method writes none */
		memset(fl->st, 0, 2 * w * sizeof *fl->st);
	pl_fragline_clear(fl, width);
	return 0;
}

void *pl_line_idle(pl_frame *fr, size_t *bytes)
{
	*bytes = 0;
	if (!fr->pipe.own.depth || fr->pipe.y >= 0)
		return NULL;
	*bytes = (size_t)fr->width * (sizeof(pl_depth) + sizeof(uint16_t) + 3 * sizeof(int16_t));
	return fr->pipe.own.depth;
}

void pl_fragline_clear(pl_fragline *fl, int32_t width)
{
	size_t w = (size_t)width, i;
	for (i = 0; i < w; i++)
		fl->depth[i] = PL_DEPTH_FAR;
	memset(fl->id, 0, w * sizeof *fl->id);
	memset(fl->nrm, 0, 3 * w * sizeof *fl->nrm);
	if (fl->lit)
		memset(fl->lit, 0, w);
}

unsigned pl_fragline_fields(const pl_frame *fr)
{
	unsigned f = (PL_WITH_ST && fr->keep_st) ? PL_FL_ST : 0u;
	const pl_scene *sc = fr->scene;
	uint32_t k;
	if (!fr->method || !(fr->method->flags & PL_M_NORMALS) || !sc ||
	    fr->shade_patch == PL_SHADE_FLAT || fr->shade_patch == PL_SHADE_GOURAUD)
		return f | PL_FL_RGB;
	for (k = 0; k < sc->nobj; k++)
		if (sc->obj[k].mesh)
			return f | PL_FL_RGB;   /* polygons of a mixed scene: Gouraud colours */
	return f;
}

static int wants_frags(const pl_frame *fr, int want)
{
	return want || fr->opts->aux != NULL;
}

/* Whether the colour line may live in the pipeline's fragment line's normals:
** a line without colour arrays (pl_fragline_fields) holds only normals, and
** each pixel's normal is dead once its colour is made, in the same 3 x 16 bits.
** Not when the normals must survive the line (aux), when surface analysis reads
** them beside its colour, or when antialiasing sub-rows copy normals into the
** line after composing (psurf). Saves 6 bytes a pixel, and with one line
** buffer 2 more (the packed line goes into the depths, pl_pipe_init). */
static int acc_in_nrm(const pl_frame *fr, int want_frags)
{
	const pl_render_opts *o = fr->opts;
	return want_frags && !o->aux && o->aa == 1 && !(pl_fragline_fields(fr) & PL_FL_RGB) &&
	       !(o->analysis && o->analysis->mode != PL_ANALYSIS_OFF);
}

/* Whether the line needs no coverage array either: with acc_nrm and no
** transmitting material every fragment is opaque and put RESOLVE, so a pixel is
** covered exactly when it has a fragment (id != 0), and the only "colour
** already made" case is a whole line the method shaded itself (frags_lit). */
static int no_cov(const pl_frame *fr, int want_frags)
{
	uint32_t k;
	if (!acc_in_nrm(fr, want_frags))
		return 0;
	for (k = 0; k < fr->scene->nmat; k++)
		if (fr->scene->mat[k].transmit > 0)
			return 0;
	return 1;
}

size_t pl_pipe_arena_bytes(const pl_frame *fr, int want_frags)
{
	size_t w = (size_t)fr->width;
	size_t n = (acc_in_nrm(fr, want_frags) ? 0 : 3 * w * sizeof(pl_c15)) +
	           (no_cov(fr, want_frags) ? 0 : w * sizeof(uint16_t)) + 2 * ALIGN_PAD;
	unsigned nout = fr->port->line_buffers == 2 ? 2 : 1;
	if (!(acc_in_nrm(fr, want_frags) && nout == 1))   /* else the line is packed into depth */
		n += nout * (pl_format_line_bytes(fr->port->format, fr->width) + ALIGN_PAD);
	if (fr->dither == PL_DITHER_DIFFUSE)
		n += PL_DIFFUSE_ERR_LEN(w) * sizeof(int16_t) + ALIGN_PAD;
	if (wants_frags(fr, want_frags))
		n += pl_fragline_bytes(fr->width, pl_fragline_fields(fr));
	return n;
}

/* Whether the frame's method may have its spans packed straight into the output
** line (PL_M_DIRECT): pixels that pack independently (no pairs, no error
** diffusion; the ordered dither is a function of (x, y), so the bytes are those
** the colour line would give), nothing composited (no coverage, no
** transmission), colours only (flat, Gouraud), no fragment line, no analysis and
** no shadows. */
static int can_direct(const pl_frame *fr, int want_frags)
{
	const pl_render_opts *o = fr->opts;
	const pl_scene *sc = fr->scene;
	uint32_t k;
	if (!pl_pixel_span_ok(fr->port->format, fr->dither) || !fr->method ||
	    !(fr->method->flags & PL_M_DIRECT) || !o || !sc ||
	    wants_frags(fr, want_frags) || o->aa != 1 || o->shadows ||
	    (o->analysis && o->analysis->mode != PL_ANALYSIS_OFF) ||
	    (fr->shade_mesh != PL_SHADE_FLAT && fr->shade_mesh != PL_SHADE_GOURAUD) ||
	    (fr->shade_patch != PL_SHADE_FLAT && fr->shade_patch != PL_SHADE_GOURAUD))
		return 0;
	for (k = 0; k < sc->nmat; k++)
		if (sc->mat[k].transmit > 0)
			return 0;
	return 1;
}

/* Direct: the buffer row y is packed into (the port may still be sending it
** when it asked for two), filled with the background. */
static void direct_begin(pl_frame *fr)
{
	const pl_port *port = fr->port;
	uint8_t *out = fr->pipe.out[fr->pipe.out_i];
	int err;
	if (fr->pipe.nout == 2) {
		if (fr->pipe.emitted >= 2 && port->ops->sync && (err = port->ops->sync(port->ctx)) &&
		    !fr->pipe.pending)
			fr->pipe.pending = err;
		fr->pipe.out_i ^= 1;
	}
	pl_pixel_fill_line(port->format, fr->dither, fr->pipe.y, fr->width, fr->opts->background, out);
	fr->pipe.line = out;
	fr->pipe.covered = 0;
}

/* Direct: pixels [x0, x1) packed from colour r, g, b (Q30 at x0) stepped by
** drgb, clamped as the colour line would hold them. */
static inline void direct_rgb(pl_frame *fr, int32_t x0, int32_t x1, int64_t r, int64_t g, int64_t b,
                              const int32_t drgb[3])
{
	int64_t c[3];
	c[0] = r;
	c[1] = g;
	c[2] = b;
	fr->pipe.covered += (uint32_t)(x1 - x0);
	pl_pixel_pack_span(fr->port->format, fr->dither, fr->pipe.y, x0, x1 - x0, c, drgb,
	                   fr->pipe.line);
}

int pl_pipe_init(pl_frame *fr, int want_frags)
{
	size_t w = (size_t)fr->width;
	unsigned i;
	memset(&fr->pipe, 0, sizeof fr->pipe);
	fr->pipe.y = -1;
	fr->pipe.line_bytes = pl_format_line_bytes(fr->port->format, fr->width);
	fr->pipe.nout = fr->port->line_buffers == 2 ? 2 : 1;
	fr->pipe.fast_bg = pl_dither_resolve(fr->port->format, fr->dither) == PL_DITHER_NONE &&
	                   pl_format_bpp(fr->port->format) >= 8 &&
	                   fr->port->format != PL_FMT_YUYV && fr->port->format != PL_FMT_UYVY;
	fr->pipe.direct = PL_WITH_DIRECT && can_direct(fr, want_frags);
	if (PL_WITH_DIRECT && fr->pipe.direct) {
		/* no colour line: spans are packed into the output line as they come */
		for (i = 0; i < fr->pipe.nout; i++)
			if (!(fr->pipe.out[i] = pl_arena_alloc(fr->arena, fr->pipe.line_bytes)))
				return PL_ERR_NOMEM;
		return 0;
	}
	fr->pipe.acc_nrm = acc_in_nrm(fr, want_frags);
	if (!fr->pipe.acc_nrm)
		fr->pipe.acc = pl_arena_array(fr->arena, 3 * w, sizeof(pl_c15));
	if (!no_cov(fr, want_frags) && !(fr->pipe.cov = pl_arena_array(fr->arena, w, sizeof(uint16_t))))
		return PL_ERR_NOMEM;
	if (!fr->pipe.acc_nrm && !fr->pipe.acc)
		return PL_ERR_NOMEM;
	/* acc_nrm with one line buffer: the packed line goes into the fragment
	** line's depths, dead too once the colours are made (at most 4 bytes a
	** pixel, as a depth); the port has sent it before the next row begins */
	for (i = 0; i < fr->pipe.nout && !(fr->pipe.acc_nrm && fr->pipe.nout == 1); i++)
		if (!(fr->pipe.out[i] = pl_arena_alloc(fr->arena, fr->pipe.line_bytes)))
			return PL_ERR_NOMEM;
	if (fr->dither == PL_DITHER_DIFFUSE &&
	    !(fr->pipe.err = pl_arena_array(fr->arena, PL_DIFFUSE_ERR_LEN(w), sizeof(int16_t))))
		return PL_ERR_NOMEM;
	if (wants_frags(fr, want_frags) &&
	    pl_fragline_alloc(fr->arena, fr->width, pl_fragline_fields(fr), &fr->pipe.own))
		return PL_ERR_NOMEM;
	if (fr->pipe.acc_nrm)
		fr->pipe.acc = (pl_c15 *)(void *)fr->pipe.own.nrm;
	if (fr->pipe.acc_nrm && fr->pipe.nout == 1) {
		PL_ASSERT(fr->pipe.line_bytes <= w * sizeof(pl_depth));
		fr->pipe.out[0] = (uint8_t *)(void *)fr->pipe.own.depth;
	}
	/* acc and cov start empty for the whole line; later rows clear only what the
	** row before them wrote */
	memset(fr->pipe.acc, 0, 3 * w * sizeof(pl_c15));
	if (fr->pipe.cov)
		memset(fr->pipe.cov, 0, w * sizeof(uint16_t));
	fr->pipe.px0 = fr->pipe.px1 = 0;
	return 0;
}

void pl_line_begin(pl_frame *fr, int32_t y)
{
	size_t w = (size_t)fr->width;
	size_t a = (size_t)fr->pipe.px0, n = (size_t)(fr->pipe.px1 - fr->pipe.px0);
	fr->pipe.y = y;
	fr->pipe.resolved_shaded = 0;
	if (PL_WITH_DIRECT && fr->pipe.direct) {
		fr->pipe.frags = NULL;
		direct_begin(fr);
		return;
	}
	/* only the pixels the last row wrote are not empty */
	memset(fr->pipe.acc + 3 * a, 0, 3 * n * sizeof(pl_c15));
	if (fr->pipe.cov)
		memset(fr->pipe.cov + a, 0, n * sizeof(uint16_t));
	fr->pipe.frags_lit = 0;
	fr->pipe.x0 = fr->width;
	fr->pipe.x1 = 0;
	if (fr->pipe.own.depth) {
		pl_fragline_clear(&fr->pipe.own, fr->width);
		fr->pipe.frags = &fr->pipe.own;
	} else {
		fr->pipe.frags = NULL;
	}
	/* error diffusion restarts with each field: its error flows along the
	** emission order, which jumps between fields */
	if (fr->pipe.err && (fr->pipe.emitted == 0 ||
	    fr->pipe.emitted == pl_order_first_field_rows(fr->port->order, fr->height)))
		memset(fr->pipe.err, 0, PL_DIFFUSE_ERR_LEN(w) * sizeof(int16_t));
}

void pl_line_frags(pl_frame *fr, pl_fragline *fl)
{
	fr->pipe.frags = fl;
	fr->pipe.resolved_shaded = 0;
	fr->pipe.x0 = 0;
	fr->pipe.x1 = fr->width;
}

/* The row's written extent grows to [x0, x1). */
static inline void touch(pl_frame *fr, int32_t x0, int32_t x1)
{
	if (x0 < fr->pipe.x0)
		fr->pipe.x0 = x0;
	if (x1 > fr->pipe.x1)
		fr->pipe.x1 = x1;
}

pl_nvec3 pl_frame_view_dir(const pl_frame *fr, pl_q16 ix, pl_q16 iy)
{
	/* -p / |p| for the eye-space point p seen at (ix, iy): p is proportional to
	** ((ix - cx) / F, -(iy - cy) / F, -1), so no depth is needed. */
	pl_q30 u[3];
	pl_normalize64_q30((int64_t)fr->cam.cx - ix, (int64_t)iy - fr->cam.cy, fr->cam.focal, u);
	return (pl_nvec3){ u[0], u[1], u[2] };
}

static pl_vec3 frag_pos(const pl_frame *fr, int32_t x, int32_t y, pl_depth d)
{
	return pl_camera_unproject(&fr->cam, x * PL_Q16_ONE + PL_Q16_ONE / 2,
	                           y * PL_Q16_ONE + PL_Q16_ONE / 2, d);
}

static int has_point_light(const pl_shader *sh)
{
	unsigned i;
	for (i = 0; i < sh->n; i++)
		if (sh->kind[i] == PL_LIGHT_POINT)
			return 1;
	return 0;
}

/* Shades with a Q2.30 unit normal, turning it towards the viewer; writes the
** turned normal back. */
static void shade30(const pl_frame *fr, const pl_material *m, pl_nvec3 *n, int32_t x,
                    int32_t y, pl_depth d, pl_c15 out[3])
{
	pl_nvec3 v = pl_frame_view_dir(fr, x * PL_Q16_ONE + PL_Q16_ONE / 2,
	                               y * PL_Q16_ONE + PL_Q16_ONE / 2);
	pl_vec3 p = { 0, 0, 0 };
	if ((int64_t)n->x * v.x + (int64_t)n->y * v.y + (int64_t)n->z * v.z < 0) {
		n->x = -n->x;
		n->y = -n->y;
		n->z = -n->z;
	}
	if (PL_WITH_POINT_LIGHTS && fr->shadow.vis) {
		/* shadows: the visible point, and which lights it sees */
		pl_q30 vis[PL_MAX_LIGHTS];
		p = frag_pos(fr, x, y, d);
		fr->shadow.vis(&fr->shadow, fr, x, y, d, p, *n, vis);
		pl_shade_point_lit(&fr->shader, m, *n, v, p, vis, out);
		return;
	}
	if (PL_WITH_POINT_LIGHTS && has_point_light(&fr->shader))
		p = frag_pos(fr, x, y, d);
	pl_shade_point(&fr->shader, m, *n, v, p, out);
}

static inline int16_t to_q15(pl_q30 v)
{
	int64_t r = pl_rshr64(v, 15);
	return (int16_t)(r > 32767 ? 32767 : r < -32767 ? -32767 : r);
}

void pl_shade_fragment(const pl_frame *fr, const pl_material *m, int16_t n[3], int32_t x,
                       int32_t y, pl_depth d, pl_c15 out[3])
{
	pl_nvec3 n30 = { n[0] * 32768, n[1] * 32768, n[2] * 32768 };
	shade30(fr, m, &n30, x, y, d, out);
	n[0] = to_q15(n30.x);
	n[1] = to_q15(n30.y);
	n[2] = to_q15(n30.z);
}

/* Shades the resolved fragments of the row into acc/cov. */
static void shade_resolved(pl_frame *fr)
{
	pl_fragline *fl = fr->pipe.frags;
	const pl_material *m = NULL;
	uint32_t mid = 0;
	int32_t x;
	fr->pipe.resolved_shaded = 1;
	if (!fl)
		return;
	touch(fr, 0, fr->width);
	for (x = 0; x < fr->width; x++) {
		pl_c15 *c = fr->pipe.acc + 3 * x;
		uint32_t id = fl->id[x];
		if (!id || (fl->lit ? fl->lit[x] == LIT_DIRECT : fr->pipe.cov ? fr->pipe.cov[x] != 0 :
		                                                            fr->pipe.frags_lit))
			continue;   /* empty, or put DIRECT: its colour is in acc already (a
			               line without lit: what is covered before the shading) */
		if ((PL_WITH_ST && fr->ana) && fl->st &&
		    pl_ana_shade(fr, id, fl->st + 2 * x, x, fl->depth[x], fl->nrm + 3 * x, NULL, c)) {
			if (fr->pipe.cov)
				fr->pipe.cov[x] = PL_C_ONE;
			continue;   /* a patch under surface analysis */
		}
		if (fl->lit && fl->lit[x]) {
			c[0] = fl->rgb[3 * x];
			c[1] = fl->rgb[3 * x + 1];
			c[2] = fl->rgb[3 * x + 2];
		} else {
			int16_t *nq = fl->nrm + 3 * x, n[3];
			if (id != mid) {
				m = pl_scene_material(fr->scene, id);
				mid = id;
			}
			/* a copy: c may be nq (acc_nrm), the turned normal is kept otherwise */
			n[0] = nq[0];
			n[1] = nq[1];
			n[2] = nq[2];
			pl_shade_fragment(fr, m, n, x, fr->pipe.y, fl->depth[x], c);
			if (!fr->pipe.acc_nrm) {
				nq[0] = n[0];
				nq[1] = n[1];
				nq[2] = n[2];
			}
		}
		if (fr->pipe.cov)
			fr->pipe.cov[x] = PL_C_ONE;
	}
}

/* The span's attributes at pixel offset i from x0. */
static inline pl_depth span_z(const pl_span *sp, int32_t i)
{
	int64_t z;
	if (sp->array & PL_SPAN_Z)
		return sp->za[i];
	if (!(sp->interp & PL_SPAN_Z))
		return 0;
	z = pl_asr64(sp->z + sp->dz * i, 16);
	return (pl_depth)(z < 0 ? 0 : z > (int64_t)PL_DEPTH_FAR ? PL_DEPTH_FAR : z);
}

static inline void span_nrm(const pl_span *sp, int32_t i, pl_nvec3 *n)
{
	if (sp->array & PL_SPAN_NRM) {
		n->x = sp->na[3 * i];
		n->y = sp->na[3 * i + 1];
		n->z = sp->na[3 * i + 2];
	} else {
		pl_q30 u[3];
		pl_normalize64_q30(sp->n[0] + (int64_t)sp->dn[0] * i, sp->n[1] + (int64_t)sp->dn[1] * i,
		                   sp->n[2] + (int64_t)sp->dn[2] * i, u);
		n->x = u[0];
		n->y = u[1];
		n->z = u[2];
	}
}

static inline void span_rgb(const pl_span *sp, int32_t i, pl_c15 out[3])
{
	int c;
	for (c = 0; c < 3; c++) {
		int64_t v;
		if (sp->array & PL_SPAN_RGB)
			v = sp->rgba[3 * i + c];
		else
			v = pl_asr64((int64_t)sp->rgb[c] + (int64_t)sp->drgb[c] * i, 15);
		out[c] = (pl_c15)(v < 0 ? 0 : v > PL_C_ONE ? PL_C_ONE : v);
	}
}

static inline pl_q30 span_cover(const pl_span *sp, int32_t i)
{
	if (sp->array & PL_SPAN_COVER)
		return (pl_q30)sp->cova[i] << 15;
	if (sp->interp & PL_SPAN_COVER)
		return sp->cover;
	return PL_Q30_ONE;
}

static inline void span_st(const pl_span *sp, int32_t i, pl_q30 st[2])
{
	if (sp->array & PL_SPAN_ST) {
		st[0] = sp->sta[2 * i];
		st[1] = sp->sta[2 * i + 1];
	} else if (sp->interp & PL_SPAN_ST) {
		st[0] = pl_sat32(sp->st[0] + (int64_t)sp->dst[0] * i, 0);
		st[1] = pl_sat32(sp->st[1] + (int64_t)sp->dst[1] * i, 0);
	} else {
		st[0] = st[1] = 0;
	}
}

/* Records a fragment in the fragment line (aux and depth). */
static inline void put_frag(const pl_frame *fr, pl_fragline *fl, const pl_span *sp,
                            int32_t x, int32_t i, pl_depth z, const pl_nvec3 *n)
{
	fl->depth[x] = z;
	fl->id[x] = (uint16_t)sp->id;
	if (n) {
		fl->nrm[3 * x] = to_q15(n->x);
		fl->nrm[3 * x + 1] = to_q15(n->y);
		fl->nrm[3 * x + 2] = to_q15(n->z);
	}
	if (fl->st && (PL_WITH_ST && fr->keep_st))
		span_st(sp, i, fl->st + 2 * x);
}

/* Shaded colour of pixel x (offset i) of a span; n receives the facing normal
** when the span has one. Returns 1 when n was set. */
static int span_colour(const pl_frame *fr, const pl_span *sp, int32_t x, int32_t i,
                       pl_depth z, pl_nvec3 *n, pl_c15 c[3])
{
	int has_n = ((sp->interp | sp->array) & PL_SPAN_NRM) != 0;
	if ((PL_WITH_ST && fr->ana) && ((sp->interp | sp->array) & PL_SPAN_ST)) {
		/* a patch under surface analysis: the span's normal only for aux */
		pl_q30 st[2];
		int keep_n = has_n && fr->pipe.frags;
		if (keep_n)
			span_nrm(sp, i, n);
		span_st(sp, i, st);
		if (pl_ana_shade(fr, sp->id, st, x, z, NULL, keep_n ? n : NULL, c))
			return keep_n;
	}
	if (has_n)
		span_nrm(sp, i, n);
	if ((sp->interp | sp->array) & PL_SPAN_RGB) {
		span_rgb(sp, i, c);
		if (has_n) {
			pl_nvec3 v = pl_frame_view_dir(fr, x * PL_Q16_ONE + PL_Q16_ONE / 2,
			                               fr->pipe.y * PL_Q16_ONE + PL_Q16_ONE / 2);
			if ((int64_t)n->x * v.x + (int64_t)n->y * v.y + (int64_t)n->z * v.z < 0) {
				n->x = -n->x;
				n->y = -n->y;
				n->z = -n->z;
			}
		}
	} else if (has_n) {
		shade30(fr, sp->mat, n, x, fr->pipe.y, z, c);
	} else {
		c[0] = c[1] = c[2] = 0;
	}
	return has_n;
}

/* rgb + drgb * i stepped exactly in 64 bits (the same values as span_rgb()). */
static inline void rgb_run(pl_frame *fr, int32_t x0, int32_t x1, int64_t r, int64_t g, int64_t b,
                           const int32_t drgb[3])
{
	pl_c15 *a = fr->pipe.acc + 3 * x0, *end = fr->pipe.acc + 3 * x1;
	uint16_t *cv = fr->pipe.cov + x0;
	int64_t dr = drgb[0], dg = drgb[1], db = drgb[2];
	for (; a < end; a += 3, cv++) {
		int64_t v;
		v = pl_asr64(r, 15); a[0] = (pl_c15)(v < 0 ? 0 : v > PL_C_ONE ? PL_C_ONE : v);
		v = pl_asr64(g, 15); a[1] = (pl_c15)(v < 0 ? 0 : v > PL_C_ONE ? PL_C_ONE : v);
		v = pl_asr64(b, 15); a[2] = (pl_c15)(v < 0 ? 0 : v > PL_C_ONE ? PL_C_ONE : v);
		*cv = PL_C_ONE;
		r += dr;
		g += dg;
		b += db;
	}
}

void pl_line_rgb_acc(pl_frame *fr, int32_t x0, int32_t x1, const int32_t rgb[3],
                     const int32_t drgb[3])
{
	int64_t n = (int64_t)x1 - x0 - 1;
	int k;
	if (PL_WITH_DIRECT && fr->pipe.direct) {
		direct_rgb(fr, x0, x1, rgb[0], rgb[1], rgb[2], drgb);
		return;
	}
	touch(fr, x0, x1);
	/* the colour is affine along the span: when both ends are inside [0, 1]
	** every pixel is, and the clamps go (the values are the same) */
	for (k = 0; k < 3; k++) {
		int64_t e = (int64_t)rgb[k] + (int64_t)drgb[k] * n;
		if (rgb[k] < 0 || rgb[k] > PL_Q30_ONE || e < 0 || e > PL_Q30_ONE)
			break;
	}
	if (k == 3) {
		pl_c15 *a = fr->pipe.acc + 3 * x0, *end = fr->pipe.acc + 3 * x1;
		uint16_t *cv = fr->pipe.cov + x0;
		int32_t r = rgb[0], g = rgb[1], b = rgb[2];
		int32_t dr = drgb[0], dg = drgb[1], db = drgb[2];
		for (; a < end; a += 3, cv++) {
			a[0] = (pl_c15)(r >> 15);
			a[1] = (pl_c15)(g >> 15);
			a[2] = (pl_c15)(b >> 15);
			*cv = PL_C_ONE;
			r += dr;
			g += dg;
			b += db;
		}
		return;
	}
	rgb_run(fr, x0, x1, rgb[0], rgb[1], rgb[2], drgb);
}

void pl_line_put(pl_frame *fr, const pl_span *sp, unsigned mode)
{
	int32_t x0 = sp->x0 < 0 ? 0 : sp->x0;
	int32_t x1 = sp->x1 > fr->width ? fr->width : sp->x1;
	pl_fragline *fl = fr->pipe.frags;
	int32_t x;
	unsigned attrs = sp->interp | sp->array;
	if (x0 >= x1 || !sp->id)
		return;
	/* without antialiasing and transparency (config.h; pl_render refuses
	** both) nothing is composited: the OVER and ADD code is left out */
	PL_ASSERT(PL_WITH_AA || PL_WITH_TRANSPARENCY || (mode != PL_PUT_OVER && mode != PL_PUT_ADD));
	if (!PL_WITH_AA && !PL_WITH_TRANSPARENCY && mode != PL_PUT_DIRECT && mode != PL_PUT_RESOLVE)
		return;
	/* no coverage line (no_cov): only RESOLVE spans come */
	PL_ASSERT(fr->pipe.cov || fr->pipe.direct || mode == PL_PUT_RESOLVE);
	if (!fr->pipe.cov && !fr->pipe.direct && mode != PL_PUT_RESOLVE)
		return;
	if (PL_WITH_DIRECT && fr->pipe.direct) {
		/* only opaque DIRECT colour spans come (PL_M_DIRECT) */
		int32_t i0 = x0 - sp->x0;
		PL_ASSERT(mode == PL_PUT_DIRECT && attrs == (PL_SPAN_Z | PL_SPAN_RGB) && !sp->array);
		if (mode == PL_PUT_DIRECT && (attrs & PL_SPAN_RGB) && !sp->array)
			direct_rgb(fr, x0, x1, (int64_t)sp->rgb[0] + (int64_t)sp->drgb[0] * i0,
			           (int64_t)sp->rgb[1] + (int64_t)sp->drgb[1] * i0,
			           (int64_t)sp->rgb[2] + (int64_t)sp->drgb[2] * i0, sp->drgb);
		return;
	}
	if ((mode == PL_PUT_OVER || mode == PL_PUT_ADD) && !fr->pipe.resolved_shaded)
		shade_resolved(fr);
	if (mode != PL_PUT_RESOLVE)
		touch(fr, x0, x1);
	if (mode == PL_PUT_DIRECT && !fl && attrs == (PL_SPAN_Z | PL_SPAN_RGB) && !sp->array) {
		/* flat / Gouraud colour written straight: the common scan-line case */
		int32_t i0 = x0 - sp->x0;
		rgb_run(fr, x0, x1, (int64_t)sp->rgb[0] + (int64_t)sp->drgb[0] * i0,
		        (int64_t)sp->rgb[1] + (int64_t)sp->drgb[1] * i0,
		        (int64_t)sp->rgb[2] + (int64_t)sp->drgb[2] * i0, sp->drgb);
		return;
	}
	for (x = x0; x < x1; x++) {
		int32_t i = x - sp->x0;
		pl_depth z = span_z(sp, i);
		pl_c15 c[3], *a = fr->pipe.acc + 3 * x;
		pl_nvec3 n;
		int has_n;
		if (mode == PL_PUT_RESOLVE) {
			if (!fl || z >= fl->depth[x])
				continue;
			has_n = 0;
			if (fl->lit) {
				fl->lit[x] = 0;
				if (attrs & PL_SPAN_RGB) {
					span_rgb(sp, i, fl->rgb + 3 * x);
					fl->lit[x] = 1;
				}
			} else {
				/* no colour arrays (pl_fragline_fields): only normals come */
				PL_ASSERT(!(attrs & PL_SPAN_RGB));
				if (fr->pipe.cov)
					fr->pipe.cov[x] = 0;
			}
			if (attrs & PL_SPAN_NRM) {
				span_nrm(sp, i, &n);
				has_n = 1;
			}
			put_frag(fr, fl, sp, x, i, z, has_n ? &n : NULL);
			continue;
		}
		if (mode != PL_PUT_DIRECT && fl && fr->pipe.resolved_shaded && fl->id[x] &&
		    z >= fl->depth[x] && mode == PL_PUT_OVER)
			continue;   /* behind an opaque surface */
		has_n = span_colour(fr, sp, x, i, z, &n, c);
		if (mode == PL_PUT_DIRECT) {
			a[0] = c[0];
			a[1] = c[1];
			a[2] = c[2];
			fr->pipe.cov[x] = PL_C_ONE;
			if (fl) {
				/* acc_nrm: the normal's slot holds the colour just written */
				put_frag(fr, fl, sp, x, i, z, has_n && !fr->pipe.acc_nrm ? &n : NULL);
				if (fl->lit)
					fl->lit[x] = LIT_DIRECT;
			}
		} else {
			/* alpha in Q15: coverage times opacity (OVER), or coverage (ADD) */
			int64_t al = span_cover(sp, i) >> 15;
			int k;
			if (mode == PL_PUT_OVER)
				al = (al * (PL_Q30_ONE - sp->mat->transmit)) >> 30;
			for (k = 0; k < 3; k++) {
				int64_t v = mode == PL_PUT_OVER
				                ? (((int64_t)a[k] * (PL_C_ONE - al) + c[k] * al) >> 15)
				                : a[k] + ((c[k] * al) >> 15);
				a[k] = (pl_c15)(v > PL_C_ONE ? PL_C_ONE : v);
			}
			{
				int64_t cv = mode == PL_PUT_OVER
				                 ? fr->pipe.cov[x] + ((al * (PL_C_ONE - fr->pipe.cov[x])) >> 15)
				                 : fr->pipe.cov[x] + al;
				fr->pipe.cov[x] = (uint16_t)(cv > PL_C_ONE ? PL_C_ONE : cv);
			}
			/* the fragment line keeps the nearest surface for aux; OVER leaves the
			** opaque depth in place so later (nearer) OVER spans still test
			** against the opaque surface */
			if (fl && (z < fl->depth[x] || !fl->id[x])) {
				pl_depth keep = fl->depth[x];
				put_frag(fr, fl, sp, x, i, z, has_n && !fr->pipe.acc_nrm ? &n : NULL);
				if (mode == PL_PUT_OVER && fl->id[x] && keep != PL_DEPTH_FAR)
					fl->depth[x] = keep;
			}
		}
	}
}

int pl_line_end(pl_frame *fr)
{
	const pl_port *port = fr->port;
	int32_t x, w = fr->width, y = fr->pipe.y;
	pl_c15 *acc = fr->pipe.acc;
	const pl_c15 *bg = fr->opts->background;
	uint8_t *out;
	uint32_t covered = 0;
	int err;
	int32_t first;
	if (PL_WITH_DIRECT && fr->pipe.direct) {
		if ((err = fr->pipe.pending)) {
			fr->pipe.pending = 0;
			return err;
		}
		if (fr->stats)
			fr->stats->covered += fr->pipe.covered;
		out = fr->pipe.line;
		goto send;
	}
	if (!fr->pipe.resolved_shaded)
		shade_resolved(fr);
	if (fr->pipe.x1 < fr->pipe.x0)
		fr->pipe.x0 = fr->pipe.x1 = 0;
	for (x = fr->pipe.x0; x < fr->pipe.x1; x++) {
		uint32_t cv = fr->pipe.cov ? fr->pipe.cov[x] : fr->pipe.frags->id[x] ? PL_C_ONE : 0;
		if (cv) {
			covered++;
			if (cv < PL_C_ONE) {
				int k;
				for (k = 0; k < 3; k++) {
					uint32_t v = acc[3 * x + k] + (((PL_C_ONE - cv) * bg[k]) >> 15);
					acc[3 * x + k] = (pl_c15)(v > PL_C_ONE ? PL_C_ONE : v);
				}
			}
		} else {
			acc[3 * x] = bg[0];
			acc[3 * x + 1] = bg[1];
			acc[3 * x + 2] = bg[2];
		}
	}
	if (fr->stats)
		fr->stats->covered += covered;
	if (PL_WITH_ST && fr->ana)
		pl_ana_line_end(fr);    /* the analysis legend, over the composed row */
	out = fr->pipe.out[fr->pipe.out_i];
	if (fr->pipe.nout == 2) {
		/* the other buffer may still be in flight: wait before reusing this one */
		if (fr->pipe.emitted >= 2 && port->ops->sync && (err = port->ops->sync(port->ctx)))
			return err;
		fr->pipe.out_i ^= 1;
	}
	if (fr->pipe.fast_bg) {
		/* background: packed once and replicated, then the written extent */
		size_t bpp = pl_format_bpp(port->format) / 8;
		int32_t e0 = fr->pipe.x0, e1 = fr->pipe.x1;
		pl_pixel_fill_line(port->format, fr->dither, y, w, bg, out);
		if (e1 > e0)
			pl_pixel_pack_line(port->format, fr->dither, y, e1 - e0, acc + 3 * e0, NULL,
			                   out + (size_t)e0 * bpp);
	} else {
		for (x = 0; x < w; x++)
			if (x < fr->pipe.x0 || x >= fr->pipe.x1) {
				acc[3 * x] = bg[0];
				acc[3 * x + 1] = bg[1];
				acc[3 * x + 2] = bg[2];
			}
		pl_pixel_pack_line(port->format, fr->dither, y, w, acc, fr->pipe.err, out);
		fr->pipe.x0 = 0;      /* acc holds background everywhere now */
		fr->pipe.x1 = w;
	}
	fr->pipe.px0 = fr->pipe.x0;
	fr->pipe.px1 = fr->pipe.x1;
send:
	if ((err = port->ops->line(port->ctx, y, out, fr->pipe.line_bytes)))
		return err;
	if (fr->opts->aux && fr->pipe.frags) {
		pl_fragline *fl = fr->pipe.frags;
		pl_aux_line al;
		al.width = w;
		al.id = fl->id;
		al.nrm = fl->nrm;
		al.depth = fl->depth;
		al.st = (PL_WITH_ST && fr->keep_st) ? fl->st : NULL;
		al.value = (PL_WITH_ST && fr->ana) ? pl_ana_values(fr) : NULL;
		fr->opts->aux(fr->opts->aux_ctx, y, &al);
	}
	fr->pipe.emitted++;
	fr->pipe.y = -1;
	if (fr->stats)
		fr->stats->lines++;
	first = pl_order_first_field_rows(port->order, fr->height);
	if (port->ops->field_end && (fr->pipe.emitted == first || fr->pipe.emitted == fr->height) &&
	    (err = port->ops->field_end(port->ctx, fr->pipe.emitted == first ? 0 : 1)))
		return err;
	if (fr->opts->progress)
		fr->opts->progress(fr->opts->progress_ctx, fr->pipe.emitted, fr->height);
	return 0;
}
