/* Catmull's "Modified Newell Algorithm" (Coviak 1981, 5.1): patches ordered by
** their Bezier control hulls, a pair whose priority cannot be settled subdivided,
** then the pieces displayed from front to back.
**
** Pieces (sub-patches in eye space, with their parameter square in the parent)
** are kept in a list sorted by the near end of their hull's depth range (w =
** -z_e of the 16 control points; the Bezier patch lies in the convex hull of its
** control points). The nearest piece P is displayed before every Q that starts
** behind its far end; for a Q whose depth range overlaps P's the priority is
** settled when their projected hulls do not overlap (bounding boxes, then the
** separating axes of the two convex hulls of the projected control points).
** Otherwise both are split in four (de Casteljau) and sorted back in; pieces of
** one patch need no order between them. Subdivision stops at pieces of
** PL_CNEWELL_SETTLE_PX pixels (or PL_CATMULL_MAX_DEPTH levels); such a pair keeps
** the order of the near ends.
** Display: each piece is subdivided to pixel size as in Catmull's method and
** covers the pixel centres of its corner quadrilateral, front to back: a pixel
** once written by one patch is not written by another, while pieces of the same
** patch keep the nearest (a patch may fold over itself).
**
** Memory: the frame of fragments (as a z-buffer) and the list of pieces (about
** 360 bytes each), grown at the top of the arena as subdivision needs it.
** Antialiasing: supersampling (pl_ss_render()) of the ordered pieces. Opaque only.
*/
#include "vis.h"

typedef struct cpiece {
	pl_patch e;                 /* eye space */
	pl_q30 s0, t0;              /* parameter origin in the parent */
	uint8_t level, nh;          /* side 2^-level; corners of the hull */
	uint16_t id;
	uint32_t prim;              /* parent: object and patch */
	uint32_t obj;
	uint32_t next;              /* list link, index + 1 */
	uint32_t onext;             /* display order link, index + 1 */
	pl_q16 wmin, wmax;
	int32_t bx0, by0, bx1, by1; /* projected hull bounds, 1/256 pixel */
	int32_t hx[16], hy[16];     /* projected convex hull, 1/256 pixel, counter-clockwise */
	int flat;                   /* hull not projectable (crosses the near plane) */
} cpiece;

typedef struct cnw {
	pl_frame *fr;
	cpiece *pc;
	uint32_t n, cap, limit;      /* limit: the most pieces the arena bound holds */
	uint32_t out_head, out_tail; /* display order */
	pl_fragframe ff;
	cpiece *stack;
} cnw;

/* Grows the piece array at the top of the arena (it is the last allocation). */
static int more(cnw *c)
{
	uint32_t add = c->cap ? c->cap : 256;
	cpiece *m;
	if (add > c->limit - c->cap)
		add = c->limit - c->cap;
	if (!add)
		return PL_ERR_NOMEM;
	m = pl_arena_array(c->fr->arena, add, sizeof *m);
	if (!m)
		return PL_ERR_NOMEM;
	if (!c->pc)
		c->pc = m;
	else if (m != c->pc + c->cap)
		return PL_ERR_NOMEM;
	c->cap += add;
	return 0;
}

/* Bounds, depth range and convex hull (gift wrapping) of the projected control points. */
static void hull(const pl_frame *fr, cpiece *p)
{
	int64_t x[16], y[16];
	int k, start = 0, cur, nh = 0;
	p->wmin = PL_Q16_MAX;
	p->wmax = PL_Q16_MIN;
	p->flat = 0;
	for (k = 0; k < 16; k++) {
		pl_vec3 e = p->e.b[k / 4][k % 4];
		pl_q16 ix, iy;
		pl_depth d;
		pl_q16 w = -e.z;
		p->wmin = w < p->wmin ? w : p->wmin;
		p->wmax = w > p->wmax ? w : p->wmax;
		if (pl_camera_project(&fr->cam, e, &ix, &iy, &d))
			p->flat = 1;
		x[k] = pl_rshr64(ix, 8);
		y[k] = pl_rshr64(iy, 8);
	}
	p->bx0 = p->bx1 = (int32_t)x[0];
	p->by0 = p->by1 = (int32_t)y[0];
	for (k = 1; k < 16; k++) {
		if (x[k] < x[start] || (x[k] == x[start] && y[k] < y[start]))
			start = k;
		p->bx0 = x[k] < p->bx0 ? (int32_t)x[k] : p->bx0;
		p->bx1 = x[k] > p->bx1 ? (int32_t)x[k] : p->bx1;
		p->by0 = y[k] < p->by0 ? (int32_t)y[k] : p->by0;
		p->by1 = y[k] > p->by1 ? (int32_t)y[k] : p->by1;
	}
	cur = start;
	do {
		int nx = cur == 0 ? 1 : 0;
		p->hx[nh] = (int32_t)x[cur];
		p->hy[nh] = (int32_t)y[cur];
		nh++;
		for (k = 0; k < 16; k++) {
			int64_t c = (x[nx] - x[cur]) * (y[k] - y[cur]) - (y[nx] - y[cur]) * (x[k] - x[cur]);
			int64_t dk = (x[k] - x[cur]) * (x[k] - x[cur]) + (y[k] - y[cur]) * (y[k] - y[cur]);
			int64_t dn = (x[nx] - x[cur]) * (x[nx] - x[cur]) + (y[nx] - y[cur]) * (y[nx] - y[cur]);
			if (c < 0 || (c == 0 && dk > dn))
				nx = k;
		}
		cur = nx;
	} while (cur != start && nh < 16);
	p->nh = (uint8_t)nh;
}

/* the projected hulls of a and b are apart (touching counts as apart) */
static int apart(const cpiece *a, const cpiece *b)
{
	int pass;
	if (a->flat || b->flat)
		return 0;
	if (a->bx1 <= b->bx0 || b->bx1 <= a->bx0 || a->by1 <= b->by0 || b->by1 <= a->by0)
		return 1;
	for (pass = 0; pass < 2; pass++) {
		const cpiece *p = pass ? b : a, *q = pass ? a : b;
		int k, m;
		if (p->nh < 3)
			continue;
		for (k = 0; k < p->nh; k++) {
			int j = (k + 1) % p->nh, out = 1;
			int64_t ex = (int64_t)p->hx[j] - p->hx[k], ey = (int64_t)p->hy[j] - p->hy[k];
			for (m = 0; m < q->nh && out; m++) {
				/* the hull winds with the interior on the side c > 0 (image y down) */
				int64_t c = ex * ((int64_t)q->hy[m] - p->hy[k]) - ey * ((int64_t)q->hx[m] - p->hx[k]);
				if (c > 0)
					out = 0;
			}
			if (out)
				return 1;
		}
	}
	return 0;
}

/* Pairs are subdivided while a piece's projected hull spans more than
** SETTLE_PX pixels; below that the near ends decide (hulls of neighbouring
** patches always overlap along their shared border, where either order gives
** the same picture, so subdividing further would only multiply pieces). */
#ifndef PL_CNEWELL_SETTLE_PX
#define PL_CNEWELL_SETTLE_PX 4
#endif

/* Past the limit of pieces (a close view of many patches) pairs keep the order
** of their near ends, as pixel-sized ones do: the arena bound holds. */
static int splittable(const cnw *c, const cpiece *p)
{
	return c->n + 3 <= c->limit && p->level < PL_CATMULL_MAX_DEPTH &&
	       (p->flat || p->bx1 - p->bx0 > 256 * PL_CNEWELL_SETTLE_PX ||
	        p->by1 - p->by0 > 256 * PL_CNEWELL_SETTLE_PX);
}

static void insert_sorted(cnw *c, uint32_t *head, uint32_t i)
{
	uint32_t *link = head;
	while (*link && c->pc[*link - 1].wmin < c->pc[i].wmin)
		link = &c->pc[*link - 1].next;
	c->pc[i].next = *link;
	*link = i + 1;
}

/* Replaces piece i (already unlinked) by its four quarters (i and three new). */
static int split_piece(cnw *c, uint32_t *head, uint32_t i)
{
	pl_patch q[4];
	cpiece base;
	int k, err;
	while (c->n + 3 > c->cap)
		if ((err = more(c)))
			return err;
	base = c->pc[i];
	pl_patch_split4(&base.e, q);
	for (k = 0; k < 4; k++) {
		uint32_t j = k == 0 ? i : c->n++;
		pl_q30 h = (pl_q30)(PL_Q30_ONE >> (base.level + 1));
		cpiece *p = &c->pc[j];
		*p = base;
		p->e = q[k];
		p->s0 = base.s0 + ((k & 1) ? h : 0);
		p->t0 = base.t0 + ((k & 2) ? h : 0);
		p->level = (uint8_t)(base.level + 1);
		hull(c->fr, p);
		insert_sorted(c, head, j);
	}
	return 0;
}

static int order(cnw *c)
{
	uint32_t head = 0, i;
	int err;
	for (i = 0; i < c->n; i++)
		insert_sorted(c, &head, i);
	while (head) {
		uint32_t pi = head - 1, q, prevq;
		cpiece *P = &c->pc[pi];
		int again = 0;
		for (prevq = head, q = P->next; q; prevq = q, q = c->pc[q - 1].next) {
			cpiece *Q = &c->pc[q - 1];
			int sp, sq;
			if (Q->wmin >= P->wmax)
				break;                          /* behind P's far end: the rest too */
			if (Q->id == P->id || apart(P, Q))
				continue;
			sp = splittable(c, P);
			sq = splittable(c, Q);
			if (!sp && !sq)
				continue;                       /* pixel-sized: keep the near-end order */
			if (sp) {
				/* P is the head */
				head = c->pc[pi].next;
				if ((err = split_piece(c, &head, pi)))
					return err;
			}
			if (sq && c->n + 3 <= c->limit) {
				/* Q is near the head: unlink it by walking there */
				uint32_t *link = &head;
				while (*link && *link != q)
					link = &c->pc[*link - 1].next;
				if (*link) {
					*link = c->pc[q - 1].next;
					if ((err = split_piece(c, &head, q - 1)))
						return err;
				}
			}
			(void)prevq;
			again = 1;
			break;
		}
		if (again)
			continue;
		head = P->next;
		P->onext = 0;
		if (c->out_tail)
			c->pc[c->out_tail - 1].onext = pi + 1;
		else
			c->out_head = pi + 1;
		c->out_tail = pi + 1;
	}
	return 0;
}

/* ---- display, front to back ---- */

static inline int64_t orient(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t px, int64_t py)
{
	return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
}

static int in_tri(const int64_t *x, const int64_t *y, int a, int b, int d, int64_t px, int64_t py)
{
	int64_t o1 = orient(x[a], y[a], x[b], y[b], px, py);
	int64_t o2 = orient(x[b], y[b], x[d], y[d], px, py);
	int64_t o3 = orient(x[d], y[d], x[a], y[a], px, py);
	return (o1 >= 0 && o2 >= 0 && o3 >= 0) || (o1 <= 0 && o2 <= 0 && o3 <= 0);
}

#define STACK_MAX (3 * PL_CATMULL_MAX_DEPTH + 4)

static void draw_piece(cnw *c, const cpiece *root)
{
	pl_frame *fr = c->fr;
	const pl_patch *parent = &fr->scene->obj[root->obj].patches->patch[root->prim];
	int sp = 1;
	c->stack[0] = *root;
	while (sp > 0) {
		cpiece pc = c->stack[--sp];
		int64_t x[16], y[16], minx = INT64_MAX, maxx = INT64_MIN, miny = INT64_MAX, maxy = INT64_MIN;
		int k, behind = 0;
		for (k = 0; k < 16; k++) {
			pl_q16 ix, iy;
			pl_depth d;
			if (pl_camera_project(&fr->cam, pc.e.b[k / 4][k % 4], &ix, &iy, &d)) {
				behind = 1;
				continue;
			}
			x[k] = ix;
			y[k] = iy;
			minx = ix < minx ? ix : minx;
			maxx = ix > maxx ? ix : maxx;
			miny = iy < miny ? iy : miny;
			maxy = iy > maxy ? iy : maxy;
		}
		if (!behind && (maxx < 0 || maxy < 0 || minx > (int64_t)fr->width * PL_Q16_ONE ||
		                miny > (int64_t)fr->height * PL_Q16_ONE))
			continue;
		if (!behind && ((maxx - minx < PL_Q16_ONE && maxy - miny < PL_Q16_ONE) ||
		                pc.level >= PL_CATMULL_MAX_DEPTH)) {
			int64_t cx[4] = { x[0], x[12], x[15], x[3] }, cy[4] = { y[0], y[12], y[15], y[3] };
			int64_t px0 = pl_asr64(minx - PL_Q16_ONE / 2 + PL_Q16_ONE - 1, 16);
			int64_t px1 = pl_asr64(maxx - PL_Q16_ONE / 2, 16);
			int64_t py0 = pl_asr64(miny - PL_Q16_ONE / 2 + PL_Q16_ONE - 1, 16);
			int64_t py1 = pl_asr64(maxy - PL_Q16_ONE / 2, 16), px, py;
			pl_q30 half = (pl_q30)(PL_Q30_ONE >> (pc.level + 1));
			pl_q30 s = pc.s0 + half, t = pc.t0 + half;
			int have = 0;
			pl_nvec3 n = { 0, 0, PL_Q30_ONE };
			pl_depth z = 0;
			px0 = px0 < 0 ? 0 : px0;
			py0 = py0 < 0 ? 0 : py0;
			px1 = px1 >= fr->width ? fr->width - 1 : px1;
			py1 = py1 >= fr->height ? fr->height - 1 : py1;
			for (py = py0; py <= py1; py++)
				for (px = px0; px <= px1; px++) {
					int64_t sx = px * PL_Q16_ONE + PL_Q16_ONE / 2, sy = py * PL_Q16_ONE + PL_Q16_ONE / 2;
					pl_fragline *fl = &c->ff.row[py];
					if (!in_tri(cx, cy, 0, 1, 2, sx, sy) && !in_tri(cx, cy, 0, 2, 3, sx, sy))
						continue;
					if (fl->id[px] && fl->id[px] != root->id)
						continue;             /* another patch in front got here first */
					if (!have) {
						pl_patch_point pt;
						pl_vec3 e;
						pl_q16 ix, iy;
						pl_patch_eval(parent, s, t, 2, &pt);
						if (pl_patch_point_normal(&pt, &n))
							n = (pl_nvec3){ 0, 0, PL_Q30_ONE };
						n = pl_camera_dir_to_eye(&fr->cam, n);
						if (pl_camera_to_eye(&fr->cam, pt.d[0][0], &e) ||
						    pl_camera_project(&fr->cam, e, &ix, &iy, &z))
							break;
						have = 1;
					}
					if (fl->id[px] && z >= fl->depth[px])
						continue;
					fl->depth[px] = z;
					fl->id[px] = root->id;
					fl->lit[px] = 0;
					fl->nrm[3 * px] = (int16_t)pl_rshr64(n.x, 15);
					fl->nrm[3 * px + 1] = (int16_t)pl_rshr64(n.y, 15);
					fl->nrm[3 * px + 2] = (int16_t)pl_rshr64(n.z, 15);
					if (fl->st) {
						fl->st[2 * px] = s;
						fl->st[2 * px + 1] = t;
					}
				}
			continue;
		}
		if (pc.level >= PL_CATMULL_MAX_DEPTH || sp + 4 > STACK_MAX)
			continue;
		{
			pl_patch part[4];
			pl_q30 h = (pl_q30)(PL_Q30_ONE >> (pc.level + 1));
			pl_patch_split4(&pc.e, part);
			for (k = 0; k < 4; k++) {
				cpiece *np = &c->stack[sp++];
				*np = pc;
				np->e = part[k];
				np->s0 = pc.s0 + ((k & 1) ? h : 0);
				np->t0 = pc.t0 + ((k & 2) ? h : 0);
				np->level = (uint8_t)(pc.level + 1);
			}
		}
	}
}

static int cn_draw(void *ctx)
{
	cnw *c = ctx;
	uint32_t i;
	int32_t y;
	for (y = 0; y < c->fr->height; y++)
		pl_fragline_clear(&c->ff.row[y], c->fr->width);
	for (i = c->out_head; i; i = c->pc[i - 1].onext)
		draw_piece(c, &c->pc[i - 1]);
	return 0;
}

/* Pieces the arena bound holds: 8 MiB of them, or the patches themselves when
** there are more. */
static uint32_t piece_limit(const pl_frame *fr)
{
	size_t n = ((size_t)1 << 23) / sizeof(cpiece), p = 0;
	uint32_t k;
	for (k = 0; k < fr->scene->nobj; k++)
		if (fr->scene->obj[k].patches)
			p += fr->scene->obj[k].patches->n;
	if (n < p)
		n = p;
	return n > UINT32_MAX / 2 ? UINT32_MAX / 2 : (uint32_t)n;
}

static int cn_render(pl_frame *fr)
{
	cnw c;
	uint32_t k, q;
	int err, a, b;
	memset(&c, 0, sizeof c);
	c.fr = fr;
	c.limit = piece_limit(fr);
	if ((err = pl_fragframe_alloc(fr, &c.ff)))
		return err;
	if (!(c.stack = pl_arena_array(fr->arena, STACK_MAX, sizeof *c.stack)))
		return PL_ERR_NOMEM;
	for (k = 0; k < fr->scene->nobj; k++) {
		const pl_object *o = &fr->scene->obj[k];
		if (!o->patches)
			return PL_ERR_UNSUPPORTED;   /* patches only */
		for (q = 0; q < o->patches->n; q++) {
			cpiece *p;
			if (c.n == c.cap && (err = more(&c)))
				return err;
			p = &c.pc[c.n++];
			memset(p, 0, sizeof *p);
			for (a = 0; a < 4; a++)
				for (b = 0; b < 4; b++)
					if (pl_camera_to_eye(&fr->cam, o->patches->patch[q].b[a][b], &p->e.b[a][b]))
						return PL_ERR_RANGE;
			p->id = (uint16_t)(o->id_base + 1 + q);
			p->obj = k;
			p->prim = q;
			hull(fr, p);
		}
	}
	if ((err = order(&c)))
		return err;
	if (fr->opts->aa > 1)
		return pl_ss_render(fr, &c.ff, NULL, cn_draw, &c);
	cn_draw(&c);
	return pl_fragframe_emit(fr, &c.ff);
}

static size_t cn_arena_bytes(const pl_frame *fr)
{
	/* the pieces, grown in parts as subdivision needs them, up to the limit */
	return pl_fragframe_bytes(fr) + STACK_MAX * sizeof(cpiece) + (fr->opts->aa > 1 ? pl_ss_bytes(fr) : 0) +
	       (size_t)piece_limit(fr) * sizeof(cpiece) + 4 * PL_ARENA_ALIGN;
}

const pl_method pl_method_catmull_newell = {
	"catmull-newell", PL_M_PATCHES, cn_render, cn_arena_bytes
};
