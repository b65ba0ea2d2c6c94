/* The frame of the patch scan-line methods (psurf.h): the shared Y scan of vis.h
** over all primitives (patches and, in mixed scenes, polygon faces), the active
** pieces in the pool, one scan line at a time, opaque fragments into the line
** depth buffer, then the transparent ones back to front. */
#include "psurf.h"

/* A transparent span waiting for the back-to-front pass. */
typedef struct ps_tspan {
	ps_span sp;
	uint16_t piece;              /* or the triangle, for a face */
	uint8_t face;
	int64_t key;                 /* depth at the span's middle (farthest first) */
} ps_tspan;

#define PS_MAX_TSPANS 96

static void prim_locate(const psurf *ps, uint32_t k, uint32_t *o, uint32_t *i)
{
	uint32_t lo = 0, hi = ps->fr->scene->nobj;
	while (hi - lo > 1) {
		uint32_t mid = (lo + hi) / 2;
		if (ps->obj_first[mid] <= k)
			lo = mid;
		else
			hi = mid;
	}
	*o = lo;
	*i = k - ps->obj_first[lo];
}

static int prim_rows(void *ctx, uint32_t k, int32_t *y0, int32_t *y1)
{
	psurf *ps = ctx;
	uint32_t o, i;
	const pl_object *ob;
	prim_locate(ps, k, &o, &i);
	ob = &ps->fr->scene->obj[o];
	if (ob->mesh)
		return ps_face_rows(ps, ob, i, y0, y1);
	return ps_patch_rows(ps, &ob->patches->patch[i], y0, y1);
}

/* The fragment chunk: depths and normals, (s, t) when the frame keeps them,
** colours when fragments may carry them (Gouraud patches, polygons). */
static size_t chunk_bytes(const pl_frame *fr)
{
	size_t per = sizeof(pl_depth) + 3 * sizeof(pl_q30);
	if (PL_WITH_ST && fr->keep_st)
		per += 2 * sizeof(pl_q30);
	if (pl_fragline_fields(fr) & PL_FL_RGB)
		per += 3 * sizeof(pl_c15);
	return PS_CHUNK * per + 4 * PL_ARENA_ALIGN;
}

static int has_transparent(const pl_scene *s)
{
	uint32_t k;
	for (k = 0; k < s->nmat; k++)
		if (s->mat[k].transmit > 0)
			return 1;
	return 0;
}

/* Sub-rows per row: opts->aa, at most what keeps (sub-)row numbers in 16 bits. */
static int32_t aa_rows(const pl_frame *fr)
{
	int32_t n = fr->opts->aa > 1 ? (int32_t)fr->opts->aa : 1;
	if (n > 1 && (int64_t)n * fr->height > 32000)
		n = (int32_t)(32000 / fr->height);
	return n < 1 ? 1 : n;
}

size_t ps_arena_bytes(const pl_frame *fr)
{
	const pl_scene *s = fr->scene;
	size_t n = pl_yscan_bytes(fr, pl_scene_prims(s)) + ((size_t)s->nobj + 1) * sizeof(uint32_t);
	size_t sc = ps_scratch_bytes(), ch = chunk_bytes(fr) + PS_XSCRATCH;
	size_t per = sizeof(ps_piece) + sizeof(ps_sil) + PS_MAX_SAMP * sizeof(ps_samp) + PS_MAX_SILP * sizeof(ps_silp) + 64;
	n += (sc > ch ? sc : ch) + 4 * PL_ARENA_ALIGN;
	if (has_transparent(s))
		n += PS_MAX_TSPANS * sizeof(ps_tspan) + PL_ARENA_ALIGN;
	/* the active set: every piece of every patch at once in the worst case (a
	** conservative bound; the peak is the largest active set) */
	n += (size_t)pl_scene_prims(s) * per + 64 * 1024 + ps_faces_bytes(fr);
	if (aa_rows(fr) > 1)
		n += pl_fragline_bytes(fr->width, pl_fragline_fields(fr) | PL_FL_RGB) + (size_t)fr->width * (3 * sizeof(pl_c15) + 4) +
		     4 * PL_ARENA_ALIGN;
	return n;
}

/* ---- fragments ------------------------------------------------------------------------- */

/* Antialiasing sub-rows: the chunk into the sub-row's own fragment line (opaque,
** nearest wins), or composited over the sub-row's colours (transparent, back to
** front, where in front of the opaque fragment). */
static void aa_flush(psurf *ps)
{
	pl_fragline *fl = &ps->afl;
	const pl_material *m = &ps->fr->scene->mat[ps->cmat];
	int32_t i, n = ps->cn;
	for (i = 0; i < n; i++) {
		int32_t x = ps->cx0 + i;
		int k;
		if (ps->cz[i] >= fl->depth[x])
			continue;
		if (ps->cmode == PL_PUT_RESOLVE) {
			fl->depth[x] = ps->cz[i];
			fl->id[x] = (uint16_t)ps->cid;
			for (k = 0; k < 3; k++) {
				int64_t r = pl_rshr64(ps->cnrm[3 * i + k], 15);
				fl->nrm[3 * x + k] = (int16_t)(r > 32767 ? 32767 : r < -32767 ? -32767 : r);
			}
			fl->lit[x] = (uint8_t)(ps->crgb_on != 0);
			if (ps->crgb_on)
				for (k = 0; k < 3; k++)
					fl->rgb[3 * x + k] = ps->crgb[3 * i + k];
			if (fl->st)
				for (k = 0; k < 2; k++)
					fl->st[2 * x + k] = (PL_WITH_ST && ps->need_st) ? ps->cst[2 * i + k] : 0;
		} else {
			/* alpha = 1 - transmission (Q15) */
			pl_c15 t[3];
			uint32_t a = (uint32_t)(PL_C_ONE - ((uint32_t)m->transmit >> 15));
			if (ps->crgb_on) {
				t[0] = ps->crgb[3 * i];
				t[1] = ps->crgb[3 * i + 1];
				t[2] = ps->crgb[3 * i + 2];
			} else {
				ps_shade_at(ps, m, ps->cnrm + 3 * i, x, ps->cz[i], t);
			}
			for (k = 0; k < 3; k++)
				ps->acol[3 * x + k] = (pl_c15)((ps->acol[3 * x + k] * (PL_C_ONE - a) + t[k] * a) >> 15);
			ps->acov[x] = (uint16_t)((ps->acov[x] * (PL_C_ONE - a) >> 15) + a);
		}
	}
}

void ps_flush(psurf *ps)
{
	pl_span sp;
	int32_t n = ps->cn, i;
	if (!n)
		return;
	if (ps->cdir < 0) {
		/* a run from right to left: reverse it */
		for (i = 0; i < n / 2; i++) {
			int32_t j = n - 1 - i, k;
			pl_depth z = ps->cz[i];
			ps->cz[i] = ps->cz[j];
			ps->cz[j] = z;
			for (k = 0; k < 3; k++) {
				pl_q30 t = ps->cnrm[3 * i + k];
				ps->cnrm[3 * i + k] = ps->cnrm[3 * j + k];
				ps->cnrm[3 * j + k] = t;
			}
			for (k = 0; k < 2 && (PL_WITH_ST && ps->need_st); k++) {
				pl_q30 t = ps->cst[2 * i + k];
				ps->cst[2 * i + k] = ps->cst[2 * j + k];
				ps->cst[2 * j + k] = t;
			}
			for (k = 0; k < 3 && ps->crgb_on; k++) {
				pl_c15 t = ps->crgb[3 * i + k];
				ps->crgb[3 * i + k] = ps->crgb[3 * j + k];
				ps->crgb[3 * j + k] = t;
			}
		}
		ps->cx0 -= n - 1;
	}
	if (PL_WITH_AA && ps->aa_on) {
		aa_flush(ps);
		ps->cn = 0;
		return;
	}
	memset(&sp, 0, sizeof sp);
	sp.y = ps->y;
	sp.x0 = ps->cx0;
	sp.x1 = ps->cx0 + n;
	sp.id = ps->cid;
	sp.mat = &ps->fr->scene->mat[ps->cmat];
	sp.array = PL_SPAN_Z | PL_SPAN_NRM | ((PL_WITH_ST && ps->need_st) ? PL_SPAN_ST : 0u) | (ps->crgb_on ? PL_SPAN_RGB : 0u);
	sp.za = ps->cz;
	sp.na = ps->cnrm;
	sp.sta = ps->cst;
	sp.rgba = ps->crgb;
	pl_line_put(ps->fr, &sp, (unsigned)ps->cmode);
	ps->cn = 0;
}

/* One fragment into the chunk: of piece pc, or (pc NULL) of polygon id with
** material mat. */
static void frag(psurf *ps, const ps_piece *pc, uint32_t id, uint16_t mat, int32_t x, pl_depth z,
                 const pl_q30 n[3], const pl_c15 *rgb, pl_q30 u, pl_q30 v)
{
	int32_t i;
	if (x < 0 || x >= ps->fr->width)
		return;
	if (!ps->crgb)
		rgb = NULL;   /* cannot happen: colours come only with PL_FL_RGB */
	if (ps->cn && ps->crgb_on != (rgb != NULL))
		ps_flush(ps);
	ps->crgb_on = rgb != NULL;
	if (ps->cn) {
		int next = ps->cdir > 0 ? ps->cx0 + ps->cn : ps->cx0 - ps->cn;
		if (pc != ps->cpc || id != ps->cid || ps->cn == PS_CHUNK ||
		    (x != next && !(ps->cn == 1 && x == ps->cx0 - 1)))
			ps_flush(ps);
		else if (ps->cn == 1 && x == ps->cx0 - 1)
			ps->cdir = -1;
	}
	if (!ps->cn) {
		ps->cpc = pc;
		ps->cid = id;
		ps->cmat = mat;
		ps->cx0 = x;
		ps->cdir = 1;
	}
	i = ps->cn++;
	ps->cz[i] = z;
	ps->cnrm[3 * i] = n[0];
	ps->cnrm[3 * i + 1] = n[1];
	ps->cnrm[3 * i + 2] = n[2];
	if (PL_WITH_ST && ps->need_st) {
		if (pc) {
			ps_patch_st(pc, u, v, &ps->cst[2 * i], &ps->cst[2 * i + 1]);
		} else {
			ps->cst[2 * i] = 0;
			ps->cst[2 * i + 1] = 0;
		}
	}
	if (rgb) {
		ps->crgb[3 * i] = rgb[0];
		ps->crgb[3 * i + 1] = rgb[1];
		ps->crgb[3 * i + 2] = rgb[2];
	}
}

void ps_frag(psurf *ps, const ps_piece *pc, int32_t x, pl_depth z, const pl_q30 n[3],
             pl_q30 u, pl_q30 v)
{
	frag(ps, pc, pc->id, pc->mat, x, z, n, NULL, u, v);
}

void ps_frag_rgb(psurf *ps, const ps_piece *pc, int32_t x, pl_depth z, const pl_q30 n[3],
                 const pl_c15 rgb[3], pl_q30 u, pl_q30 v)
{
	frag(ps, pc, pc->id, pc->mat, x, z, n, rgb, u, v);
}

void ps_frag_face(psurf *ps, uint32_t id, uint16_t mat, int32_t x, pl_depth z, const pl_q30 n[3],
                  const pl_c15 *rgb)
{
	frag(ps, NULL, id, mat, x, z, n, rgb, 0, 0);
}

/* ---- the frame --------------------------------------------------------------------------- */

static void retire(psurf *ps, int32_t next_row)
{
	uint16_t *link = &ps->active;
	while (*link) {
		ps_piece *pc = pl_pool_ptr(&ps->pool, *link);
		if (pc->r1 < next_row) {
			uint16_t h = *link;
			*link = pc->next;
			ps_free_piece(ps, h);
		} else {
			link = &pc->next;
		}
	}
	ps_retire_faces(ps);
}

static int cmp_key(const ps_tspan *a, const ps_tspan *b)
{
	return a->key > b->key ? -1 : a->key < b->key ? 1 : 0;
}

/* Pieces of the row: the opaque ones into the depth buffer, transparent spans
** collected (their X scan runs later, back to front). */
static void row_pieces(psurf *ps, int transparent)
{
	uint16_t h;
	for (h = ps->active; h;) {
		const ps_piece *pc = pl_pool_ptr(&ps->pool, h);
		int tr = ps->fr->scene->mat[pc->mat].transmit > 0;
		if (ps->row >= pc->r0 && ps->row <= pc->r1 && tr == transparent)
			ps_row_piece(ps, pc);
		h = pc->next;
	}
	ps_flush(ps);
}

/* The X scan of transparent spans, recorded instead of drawn. */
static void collect_span(psurf *ps, const ps_piece *pc, const ps_span *sp)
{
	ps_tspan *t;
	pl_fpoint f;
	if (ps->ntsp >= ps->ctsp)
		return;
	t = &ps->tsp[ps->ntsp++];
	t->sp = *sp;
	t->face = 0;
	t->piece = (uint16_t)((const unsigned char *)pc - ps->pool.base) / PL_POOL_UNIT + 1;
	pl_fpatch_eval(&pc->fp, sp->ul + (sp->ur - sp->ul) / 2, sp->vl + (sp->vr - sp->vl) / 2, 1, &f);
	/* the depth at the middle (monotonic in w: farthest first) */
	t->key = ps_depth(ps, pc, &f);
}

/* A transparent face's row, recorded for the back-to-front pass. */
static void collect_face(psurf *ps, uint16_t h, int64_t key)
{
	ps_tspan *t;
	if (ps->ntsp >= ps->ctsp)
		return;
	t = &ps->tsp[ps->ntsp++];
	memset(&t->sp, 0, sizeof t->sp);
	t->piece = h;
	t->face = 1;
	t->key = pl_camera_depth(&ps->fr->cam, (pl_q16)(key > INT32_MAX ? INT32_MAX : key < 1 ? 1 : key));
}

/* The transparent spans of the row (sub-row), collected, sorted farthest first
** and drawn with ps->cmode = PL_PUT_OVER. */
static void transparent_row(psurf *ps)
{
	if (PL_WITH_TRANSPARENCY && ps->tsp) {
		/* transparent surfaces: spans first, then drawn farthest first */
		const ps_xmethod *xm = ps->xm;
		ps_xmethod collect;
		uint32_t i, j;
		collect = *xm;
		collect.span = collect_span;
		ps->xm = &collect;
		ps->ntsp = 0;
		row_pieces(ps, 1);
		ps->xm = xm;
		ps_collect_faces(ps, collect_face);
		for (i = 1; i < ps->ntsp; i++) {
			ps_tspan t = ps->tsp[i];
			j = i;
			while (j > 0 && cmp_key(&ps->tsp[j - 1], &t) > 0) {
				ps->tsp[j] = ps->tsp[j - 1];
				j--;
			}
			ps->tsp[j] = t;
		}
		ps->cmode = PL_PUT_OVER;
		ps->transparent_pass = 1;
		for (i = 0; i < ps->ntsp; i++) {
			const ps_piece *pc;
			if (ps->tsp[i].face) {
				ps_draw_face_row(ps, ps->tsp[i].piece);
				continue;
			}
			pc = pl_pool_ptr(&ps->pool, ps->tsp[i].piece);
			xm->span(ps, pc, &ps->tsp[i].sp);
			ps_flush(ps);
		}
		ps->transparent_pass = 0;
		ps->cmode = PL_PUT_RESOLVE;
	}
}

static int run_row(psurf *ps)
{
	pl_frame *fr = ps->fr;
	pl_line_begin(fr, ps->y);
	ps->cmode = PL_PUT_RESOLVE;
	/* polygons first: cheap, and the patch spans behind them are passed over */
	ps_row_faces(ps);
	row_pieces(ps, 0);
	ps_shade_line(fr);
	transparent_row(ps);
	return pl_line_end(fr);
}

/* The x offsets of the sub-rows: an N-rooks pattern, sub-row k sampling at
** ((k m mod N) + 1/2) / N of the pixel, m the integer nearest 0.618 N prime to N
** (so that neither near-horizontal nor near-vertical nor diagonal edges see
** the samples lined up). */
static int32_t aa_offset(int32_t naa, int32_t k)
{
	int32_t m = (naa * 618 + 500) / 1000, a, b, j;
	if (m < 1)
		m = 1;
	for (;; m++) {
		a = m;
		b = naa;
		while (b) {
			int32_t t = a % b;
			a = b;
			b = t;
		}
		if (a == 1)
			break;
	}
	j = (int32_t)(((int64_t)k * m) % naa);
	return (int32_t)(((2 * (int64_t)j + 1) * PL_Q16_ONE) / (2 * naa)) - PL_Q16_ONE / 2;
}

/* A row antialiased: naa sub-rows, each resolved, shaded and composited on its
** own and added with coverage 1 / naa; the ids, depths and normals of the last
** sub-row go to the pipeline's fragment line for aux (marked as already in the
** colour, so the line end does not add them again). */
static int run_row_aa(psurf *ps)
{
	pl_frame *fr = ps->fr;
	pl_fragline *own = fr->pipe.own.depth ? &fr->pipe.own : NULL;
	int32_t k, x, w = fr->width, N = ps->naa;
	pl_line_begin(fr, ps->y);
	for (k = 0; k < N; k++) {
		uint16_t h;
		int32_t x0;
		ps->row = ps->y * N + k;
		ps->yc = (((int64_t)2 * ps->row + 1) * (PL_Q16_ONE / 2)) / N;
		ps->xoff = aa_offset(N, k);
		for (h = ps->active; h;) {
			ps_piece *pc = pl_pool_ptr(&ps->pool, h);
			pc->oxs = ps->xoff;
			h = pc->next;
		}
		pl_fragline_clear(&ps->afl, w);
		ps->aa_on = 1;
		ps->cmode = PL_PUT_RESOLVE;
		ps_row_faces(ps);
		row_pieces(ps, 0);
		ps_shade_fl(fr, &ps->afl, ps->y, 1);
		for (x = 0; x < w; x++) {
			int c;
			for (c = 0; c < 3; c++)
				ps->acol[3 * x + c] = ps->afl.id[x] ? ps->afl.rgb[3 * x + c] : 0;
			ps->acov[x] = ps->afl.id[x] ? (uint16_t)PL_C_ONE : 0;
		}
		transparent_row(ps);
		ps->aa_on = 0;
		/* the sub-row's colours, unpremultiplied, added with coverage alpha / N */
		for (x0 = 0; x0 < w;) {
			int32_t x1;
			pl_span sp;
			if (!ps->acov[x0]) {
				x0++;
				continue;
			}
			for (x1 = x0; x1 < w && ps->acov[x1]; x1++) {
				uint32_t a = ps->acov[x1];
				int c;
				if (a < PL_C_ONE)
					for (c = 0; c < 3; c++) {
						uint32_t v = ((uint32_t)ps->acol[3 * x1 + c] << 15) / a;
						ps->acol[3 * x1 + c] = (pl_c15)(v > PL_C_ONE ? PL_C_ONE : v);
					}
				ps->acv2[x1] = (uint16_t)((a + (uint32_t)N / 2) / (uint32_t)N);
			}
			memset(&sp, 0, sizeof sp);
			sp.y = ps->y;
			sp.x0 = x0;
			sp.x1 = x1;
			sp.id = 1;
			sp.mat = &fr->scene->mat[0];
			sp.array = PL_SPAN_RGB | PL_SPAN_COVER;
			sp.rgba = ps->acol + 3 * x0;
			sp.cova = ps->acv2 + x0;
			pl_line_put(fr, &sp, PL_PUT_ADD);
			x0 = x1;
		}
	}
	if (own)
		for (x = 0; x < w; x++) {
			own->depth[x] = ps->afl.depth[x];
			own->id[x] = ps->afl.id[x];
			memcpy(own->nrm + 3 * x, ps->afl.nrm + 3 * x, 3 * sizeof *own->nrm);
			if (own->st && ps->afl.st)
				memcpy(own->st + 2 * x, ps->afl.st + 2 * x, 2 * sizeof *own->st);
			if (own->lit)    /* else the pipeline's coverage says the same */
				own->lit[x] = 2;     /* "put DIRECT": its colour is in the accumulator */
		}
	return pl_line_end(fr);
}

int ps_render(pl_frame *fr, const ps_xmethod *xm, void *mctx)
{
	psurf ps;
	const pl_scene *s = fr->scene;
	uint32_t k, n = 0;
	int err, p;
	size_t sb, idle_bytes;
	unsigned char *sc;
	void *idle;
	/* left out of this build (config.h): refused, never drawn wrongly */
	if ((!PL_WITH_AA && fr->opts->aa > 1) || (!PL_WITH_TRANSPARENCY && has_transparent(s)))
		return PL_ERR_UNSUPPORTED;
	memset(&ps, 0, sizeof ps);
	ps.fr = fr;
	ps.xm = xm;
	ps.mctx = mctx;
	ps.need_st = PL_WITH_ST && fr->keep_st;
	ps.naa = aa_rows(fr);
	ps.row = 0;
	ps.near_q32 = (int64_t)fr->cam.znear * PL_Q16_ONE;
	ps.obj_first = pl_arena_array(fr->arena, (size_t)s->nobj + 1, sizeof(uint32_t));
	if (!ps.obj_first)
		return PL_ERR_NOMEM;
	for (k = 0; k < s->nobj; k++) {
		ps.obj_first[k] = n;
		n += s->obj[k].mesh ? s->obj[k].mesh->nface : s->obj[k].patches->n;
	}
	ps.obj_first[s->nobj] = n;
	ps.nprim = n;
	if ((err = ps_faces_init(&ps)))
		return err;
	if ((err = pl_yscan_init(&ps.ys, fr, n, prim_rows, &ps)))
		return err;
	/* pieces are prepared only between rows: in the pipeline's idle fragment
	** line when it is large enough, else in the scratch the chunk and the X
	** scans use during rows */
	idle = pl_line_idle(fr, &idle_bytes);
	if (idle_bytes < ps_scratch_bytes())
		idle = NULL;
	sb = chunk_bytes(fr) + PS_XSCRATCH;
	if (!idle && sb < ps_scratch_bytes())
		sb = ps_scratch_bytes();
	sc = pl_arena_alloc(fr->arena, sb);
	if (!sc)
		return PL_ERR_NOMEM;
	ps.scratch = idle ? idle : sc;
	ps.scratch_bytes = idle ? idle_bytes : sb;
	ps.cz = (pl_depth *)(void *)sc;
	ps.cnrm = (pl_q30 *)(void *)(sc + PS_CHUNK * sizeof(pl_depth));
	ps.cst = ps.need_st ? ps.cnrm + 3 * PS_CHUNK : NULL;
	ps.crgb = pl_fragline_fields(fr) & PL_FL_RGB
	              ? (pl_c15 *)(void *)(ps.cnrm + (ps.need_st ? 5 : 3) * PS_CHUNK) : NULL;
	ps.xscr = sc + chunk_bytes(fr);
	ps.xscr_bytes = sb - chunk_bytes(fr);
	if (has_transparent(s)) {
		ps.tsp = pl_arena_array(fr->arena, PS_MAX_TSPANS, sizeof(ps_tspan));
		if (!ps.tsp)
			return PL_ERR_NOMEM;
		ps.ctsp = PS_MAX_TSPANS;
	}
	if (ps.naa > 1) {
		size_t w = (size_t)fr->width;
		/* the sub-rows' line keeps its colours (shaded before they are added) */
		if (pl_fragline_alloc(fr->arena, fr->width, pl_fragline_fields(fr) | PL_FL_RGB, &ps.afl) ||
		    !(ps.acol = pl_arena_array(fr->arena, 3 * w, sizeof(pl_c15))) ||
		    !(ps.acov = pl_arena_array(fr->arena, w, sizeof(uint16_t))) ||
		    !(ps.acv2 = pl_arena_array(fr->arena, w, sizeof(uint16_t))))
			return PL_ERR_NOMEM;
	}
	pl_pool_init(&ps.pool, fr->arena);
	for (p = 0; p < ps.ys.npasses; p++) {
		int32_t y;
		pl_yscan_pass(&ps.ys, p);
		pl_pool_reset(&ps.pool);
		ps.active = 0;
		ps.faces = 0;
		for (y = ps.ys.first; y < fr->height; y += ps.ys.step) {
			uint32_t a, b, q;
			pl_yscan_entering(&ps.ys, y, &a, &b);
			ps.y = y;
			ps.row = y * ps.naa;
			ps.yc = (int64_t)y * PL_Q16_ONE + PL_Q16_ONE / 2;
			ps.xoff = 0;
			for (q = a; q < b; q++) {
				uint32_t o, i;
				const pl_object *ob;
				prim_locate(&ps, ps.ys.order[q], &o, &i);
				ob = &s->obj[o];
				err = ob->mesh ? ps_enter_face(&ps, ob, i) : ps_enter_patch(&ps, ob, i);
				if (err)
					return err;
			}
			if ((err = PL_WITH_AA && ps.naa > 1 ? run_row_aa(&ps) : run_row(&ps)))
				return err;
			retire(&ps, (y + ps.ys.step) * ps.naa);
		}
	}
	return 0;
}
