/* Catmull's subdivision method (Coviak 1981, 5.1): each Bezier patch is halved
** in s and t until a piece is smaller than a pixel, pieces off screen or behind
** the near plane are dropped, and each small piece is written into a z-buffer.
**
** Termination is tested on the projected control hull, not on the polygon of the
** four corners, so a highly curved or badly oriented piece (the failure of the
** thesis's Fig. 5-2) keeps subdividing until the whole piece is inside one pixel.
** A finished piece covers the pixel centres inside the quadrilateral of its
** projected corners; it is shaded with the exact surface normal of the parent
** patch at the piece's centre (s, t), whatever --shade asks (pieces are smaller
** than a pixel, so every shading rule is the exact one here).
*/
#include "vis.h"

typedef struct piece {
	pl_patch p;               /* eye space */
	pl_q30 s0, t0;            /* parameter origin in the parent */
	uint8_t level;            /* side = 2^-level */
} piece;

#define STACK_MAX (3 * PL_CATMULL_MAX_DEPTH + 4)
/* PL_CATMULL_ARENA_BYTES (render.h) counts 208 bytes a piece */
typedef char piece_size_check[sizeof(piece) <= 208 ? 1 : -1];

typedef struct cat {
	pl_frame *fr;
	pl_fragframe ff;
	piece *stack;
} cat;

/* twice the signed area of (a, b, p) in Q16 pixels, sign only matters */
static inline int64_t orient(pl_q16 ax, pl_q16 ay, pl_q16 bx, pl_q16 by, int64_t px, int64_t py)
{
	return ((int64_t)bx - ax) * (py - ay) - ((int64_t)by - ay) * (px - ax);
}

static int in_tri(const pl_q16 *x, const pl_q16 *y, int a, int b, int c, int64_t px, int64_t py)
{
	int64_t o1 = orient(x[a], y[a], x[b], y[b], px, py);
	int64_t o2 = orient(x[b], y[b], x[c], y[c], px, py);
	int64_t o3 = orient(x[c], y[c], x[a], y[a], px, py);
	return (o1 >= 0 && o2 >= 0 && o3 >= 0) || (o1 <= 0 && o2 <= 0 && o3 <= 0);
}

static void draw_piece(cat *c, const piece *pc, const pl_patch *parent, uint32_t id,
                       const pl_q16 *cx, const pl_q16 *cy, pl_q16 minx, pl_q16 maxx,
                       pl_q16 miny, pl_q16 maxy)
{
	pl_frame *fr = c->fr;
	int64_t px0 = pl_asr64((int64_t)minx - PL_Q16_ONE / 2 + PL_Q16_ONE - 1, 16);
	int64_t px1 = pl_asr64((int64_t)maxx - PL_Q16_ONE / 2, 16);
	int64_t py0 = pl_asr64((int64_t)miny - PL_Q16_ONE / 2 + PL_Q16_ONE - 1, 16);
	int64_t py1 = pl_asr64((int64_t)maxy - PL_Q16_ONE / 2, 16);
	int64_t px, py;
	pl_q30 half = (pl_q30)(PL_Q30_ONE >> (pc->level + 1));
	pl_q30 s = pc->s0 + half, t = pc->t0 + half;
	int have = 0;
	pl_nvec3 n;
	pl_depth z = 0;
	if (px0 < 0) px0 = 0;
	if (py0 < 0) py0 = 0;
	if (px1 >= fr->width) px1 = fr->width - 1;
	if (py1 >= fr->height) py1 = fr->height - 1;
	for (py = py0; py <= py1; py++)
		for (px = px0; px <= px1; px++) {
			int64_t sx = px * PL_Q16_ONE + PL_Q16_ONE / 2, sy = py * PL_Q16_ONE + PL_Q16_ONE / 2;
			pl_fragline *fl = &c->ff.row[py];
			/* corners 0 (0,0), 1 (1,0), 2 (1,1), 3 (0,1) */
			if (!in_tri(cx, cy, 0, 1, 2, sx, sy) && !in_tri(cx, cy, 0, 2, 3, sx, sy))
				continue;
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
					return;
				have = 1;
			}
			if (z >= fl->depth[px])
				continue;
			fl->depth[px] = z;
			fl->id[px] = (uint16_t)id;
			fl->lit[px] = 0;
			fl->nrm[3 * px] = (int16_t)pl_rshr64(n.x, 15);
			fl->nrm[3 * px + 1] = (int16_t)pl_rshr64(n.y, 15);
			fl->nrm[3 * px + 2] = (int16_t)pl_rshr64(n.z, 15);
			if (fl->st) {
				fl->st[2 * px] = s;
				fl->st[2 * px + 1] = t;
			}
		}
}

static int draw_patch(cat *c, const pl_patch *parent, uint32_t id)
{
	pl_frame *fr = c->fr;
	const pl_camera *cam = &fr->cam;
	int sp = 0, i, j;
	piece *root = &c->stack[0];
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			if (pl_camera_to_eye(cam, parent->b[i][j], &root->p.b[i][j]))
				return PL_ERR_RANGE;
	root->s0 = root->t0 = 0;
	root->level = 0;
	sp = 1;
	while (sp > 0) {
		piece *pc = &c->stack[--sp];
		pl_q16 x[16], y[16], minx = PL_Q16_MAX, maxx = PL_Q16_MIN, miny = PL_Q16_MAX, maxy = PL_Q16_MIN;
		int behind = 0, front = 0, k;
		for (k = 0; k < 16; k++) {
			pl_vec3 e = pc->p.b[k / 4][k % 4];
			pl_depth d;
			if (-e.z < cam->znear) {
				behind++;
				continue;
			}
			front++;
			if (pl_camera_project(cam, e, &x[k], &y[k], &d)) {
				behind++;   /* outside the guard band: treat like a straddle */
				continue;
			}
			if (x[k] < minx) minx = x[k];
			if (x[k] > maxx) maxx = x[k];
			if (y[k] < miny) miny = y[k];
			if (y[k] > maxy) maxy = y[k];
		}
		if (!front)
			continue;                          /* wholly behind the near plane */
		if (!behind && (maxx < 0 || maxy < 0 || minx > fr->width * PL_Q16_ONE ||
		                miny > fr->height * PL_Q16_ONE))
			continue;                          /* off screen */
		if (!behind && (pl_asr64((int64_t)minx + PL_Q16_ONE / 2 - 1, 16) ==
		                    pl_asr64((int64_t)maxx - PL_Q16_ONE / 2, 16) + 1 ||
		                pl_asr64((int64_t)miny + PL_Q16_ONE / 2 - 1, 16) ==
		                    pl_asr64((int64_t)maxy - PL_Q16_ONE / 2, 16) + 1))
			continue;  /* the hull holds no pixel centre: the piece covers none */
		if (!behind && ((maxx - minx < PL_Q16_ONE && maxy - miny < PL_Q16_ONE) ||
		                pc->level >= PL_CATMULL_MAX_DEPTH)) {
			pl_q16 cx[4] = { x[0], x[12], x[15], x[3] }, cy[4] = { y[0], y[12], y[15], y[3] };
			draw_piece(c, pc, parent, id, cx, cy, minx, maxx, miny, maxy);
			continue;
		}
		if (pc->level >= PL_CATMULL_MAX_DEPTH)
			continue;                          /* straddles the near plane at the limit */
		{
			piece q = *pc;
			pl_patch part[4];
			pl_q30 h = (pl_q30)(PL_Q30_ONE >> (q.level + 1));
			pl_patch_split4(&q.p, part);
			for (k = 0; k < 4; k++) {
				piece *np = &c->stack[sp++];
				np->p = part[k];
				np->s0 = q.s0 + ((k & 1) ? h : 0);
				np->t0 = q.t0 + ((k & 2) ? h : 0);
				np->level = (uint8_t)(q.level + 1);
			}
		}
	}
	return 0;
}

static int catmull_render(pl_frame *fr)
{
	cat c;
	uint32_t k, q;
	int err;
	c.fr = fr;
	if ((err = pl_fragframe_alloc(fr, &c.ff)))
		return err;
	if (!(c.stack = pl_arena_array(fr->arena, STACK_MAX, sizeof(piece))))
		return PL_ERR_NOMEM;
	for (k = 0; k < fr->scene->nobj; k++) {
		const pl_object *o = &fr->scene->obj[k];
		if (!o->patches)
			return PL_ERR_UNSUPPORTED;    /* Catmull draws patches only */
		for (q = 0; q < o->patches->n; q++)
			if ((err = draw_patch(&c, &o->patches->patch[q], o->id_base + 1 + q)))
				return err;
	}
	return pl_fragframe_emit(fr, &c.ff);
}

static size_t catmull_arena_bytes(const pl_frame *fr)
{
	return pl_fragframe_bytes(fr) + STACK_MAX * sizeof(piece) + PL_ARENA_ALIGN;
}

const pl_method pl_method_catmull = {
	"catmull", PL_M_PATCHES, catmull_render, catmull_arena_bytes
};
