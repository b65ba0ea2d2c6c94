/* Newell, Newell and Sancha (Coviak 1981, 4.2): depth sort, the full test
** sequence, reordering and splitting, then painting back to front.
**
** The scene comes as eye-space triangles (pl_scene_triangles(): clipped, patches
** diced as Watkins dices them). Each polygon (a triangle, or a piece of one after
** splits) is sorted by its farthest point (w = -z_e). The farthest polygon P is
** tested against every Q whose depth extent overlaps P's (the list is sorted by
** the far end, so the scan stops at the first Q entirely nearer than P); P may be
** painted before Q when one test succeeds, in order:
**   1. their x extents do not overlap, 2. nor their y extents (on the screen),
**   3. P lies wholly behind Q's plane (on the side away from the eye),
**   4. Q lies wholly in front of P's plane (on the eye's side),
**   5. their projections do not overlap (separating axis on the screen).
** When all fail, the swapped tests 3 and 4 (Q behind P's plane, P in front of
** Q's plane) decide whether Q must be painted first: Q moves to the front of the
** list and is marked; a marked Q that would move again means cyclic overlap, and
** a pair where neither order works means penetration: then P is split by Q's
** plane (or Q by P's, when P does not straddle Q's plane) and the pieces are
** sorted back in. Marks and a cap on the number of pieces (4 per triangle plus
** 1024) guarantee termination; past the cap a polygon is painted as it is.
**
** Painting: back to front into a frame of fragments, each pixel shaded as it is
** painted (so transparency, Coviak's "partially overwriting, using a
** transmission coefficient", blends into what is there); the pixel-centre rule
** of the scan-line methods decides coverage, so pieces of one face tile it
** exactly. Antialiasing: N-sample supersampling (pl_ss_render()); the order is
** computed once, in eye space, and painted once per sample.
**
** Memory: the frame (as the z-buffer's) plus about 330 bytes per triangle and
** piece; object space needs the whole scene at once.
*/
#include "vis.h"

#define NV 10                        /* most corners of a piece */

typedef struct ntri {                /* an original triangle */
	pl_vec3 e[3];
	int32_t a[3][3];                 /* attributes per corner */
	pl_tri_info ti;
	int64_t n[3];                    /* plane: n . p + d, n Q24 (unit) */
	int64_t d;                       /* Q40 */
	/* screen planes of the current pass: depth * 2^8 and attributes (Q30), at
	** pixel (xr, yr): value + (gx (px - xr) + gy (py - yr)) / 2^16 */
	int64_t pc[4], pgx[4], pgy[4];
	int32_t xr, yr;
	int ok;                          /* projectable with area */
} ntri;

typedef struct npoly {
	pl_vec3 v[NV];
	uint8_t n, mark;
	uint32_t tri;
	uint32_t next;                   /* list: index + 1, 0 = end */
	pl_q16 wmin, wmax;
	pl_q16 bx0, bx1, by0, by1;       /* screen bounds (centre camera) */
} npoly;

typedef struct nns {
	pl_frame *fr;
	ntri *tri;
	uint32_t ntri, captri;
	npoly *poly;
	uint32_t npoly, cappoly;
	uint32_t *paint;                 /* the painting order */
	uint32_t npaint;
	pl_fragframe ff;
	int count_only;
} nns;

static inline int64_t clamp64(int64_t v, int64_t lo, int64_t hi)
{
	return v < lo ? lo : v > hi ? hi : v;
}

/* ---- building the polygons ---- */

static int sink(void *ctx, const pl_clip_vert v[3], const pl_tri_info *ti)
{
	nns *s = ctx;
	ntri *t;
	npoly *p;
	int k, c;
	int64_t ux, uy, uz, vx, vy, vz, cr[3];
	pl_q30 u[3];
	if (s->count_only) {
		s->captri++;
		return 0;
	}
	if (s->ntri >= s->captri)
		return PL_ERR_NOMEM;
	t = &s->tri[s->ntri];
	memset(t, 0, sizeof *t);
	for (k = 0; k < 3; k++) {
		t->e[k] = v[k].e;
		for (c = 0; c < 3; c++)
			t->a[k][c] = c < ti->nattr ? v[k].a[c] : 0;
	}
	t->ti = *ti;
	ux = (int64_t)v[1].e.x - v[0].e.x; uy = (int64_t)v[1].e.y - v[0].e.y; uz = (int64_t)v[1].e.z - v[0].e.z;
	vx = (int64_t)v[2].e.x - v[0].e.x; vy = (int64_t)v[2].e.y - v[0].e.y; vz = (int64_t)v[2].e.z - v[0].e.z;
	/* |u|, |v| < 2^32: reduce to 2^30 before the cross product */
	ux = pl_asr64(ux, 2); uy = pl_asr64(uy, 2); uz = pl_asr64(uz, 2);
	vx = pl_asr64(vx, 2); vy = pl_asr64(vy, 2); vz = pl_asr64(vz, 2);
	cr[0] = uy * vz - uz * vy;
	cr[1] = uz * vx - ux * vz;
	cr[2] = ux * vy - uy * vx;
	if (pl_normalize64_q30(cr[0], cr[1], cr[2], u))
		return 0;                    /* no area in space: it covers nothing */
	for (c = 0; c < 3; c++)
		t->n[c] = pl_asr64(u[c], 6);   /* Q24 */
	t->d = -(t->n[0] * v[0].e.x + t->n[1] * v[0].e.y + t->n[2] * v[0].e.z);
	p = &s->poly[s->npoly];
	memset(p, 0, sizeof *p);
	p->n = 3;
	p->v[0] = v[0].e;
	p->v[1] = v[1].e;
	p->v[2] = v[2].e;
	p->tri = s->ntri;
	s->ntri++;
	s->npoly++;
	return 0;
}

/* side of point q with respect to triangle t's plane: > 0 on the eye's side
** (the eye is at the origin), within eps counts as on the plane (0) */
#define PLANE_EPS ((int64_t)1 << 26)      /* 2^-14 working units in Q40 */

static int side(const ntri *t, pl_vec3 q)
{
	int64_t s = t->n[0] * q.x + t->n[1] * q.y + t->n[2] * q.z + t->d;
	int eye = t->d > 0 ? 1 : -1;          /* the eye (origin) is at t->d */
	if (s > -PLANE_EPS && s < PLANE_EPS)
		return 0;
	return (s > 0 ? 1 : -1) * eye;
}

static void poly_bounds(const pl_frame *fr, npoly *p)
{
	int k;
	p->wmin = PL_Q16_MAX;
	p->wmax = PL_Q16_MIN;
	p->bx0 = p->by0 = PL_Q16_MAX;
	p->bx1 = p->by1 = PL_Q16_MIN;
	for (k = 0; k < p->n; k++) {
		pl_q16 w = -p->v[k].z, x, y;
		pl_depth d;
		pl_camera_project(&fr->cam, p->v[k], &x, &y, &d);
		p->wmin = w < p->wmin ? w : p->wmin;
		p->wmax = w > p->wmax ? w : p->wmax;
		p->bx0 = x < p->bx0 ? x : p->bx0;
		p->bx1 = x > p->bx1 ? x : p->bx1;
		p->by0 = y < p->by0 ? y : p->by0;
		p->by1 = y > p->by1 ? y : p->by1;
	}
}

/* P wholly on the far side of Q's plane (or on it) */
static int behind(const nns *s, const npoly *p, const npoly *q)
{
	const ntri *t = &s->tri[q->tri];
	int k;
	for (k = 0; k < p->n; k++)
		if (side(t, p->v[k]) > 0)
			return 0;
	return 1;
}

/* Q wholly on the eye's side of P's plane (or on it) */
static int in_front(const nns *s, const npoly *q, const npoly *p)
{
	const ntri *t = &s->tri[p->tri];
	int k;
	for (k = 0; k < q->n; k++)
		if (side(t, q->v[k]) < 0)
			return 0;
	return 1;
}

/* the projections of P and Q overlap (separating axes of both outlines, at
** 1/256 pixel; outlines that only touch do not overlap) */
static int proj_overlap(const pl_frame *fr, const npoly *p, const npoly *q)
{
	int64_t px[NV], py[NV], qx[NV], qy[NV];
	int k, pass;
	for (k = 0; k < p->n; k++) {
		pl_q16 x, y;
		pl_depth d;
		pl_camera_project(&fr->cam, p->v[k], &x, &y, &d);
		px[k] = pl_rshr64(x, 8);
		py[k] = pl_rshr64(y, 8);
	}
	for (k = 0; k < q->n; k++) {
		pl_q16 x, y;
		pl_depth d;
		pl_camera_project(&fr->cam, q->v[k], &x, &y, &d);
		qx[k] = pl_rshr64(x, 8);
		qy[k] = pl_rshr64(y, 8);
	}
	for (pass = 0; pass < 2; pass++) {
		const int64_t *ax = pass ? qx : px, *ay = pass ? qy : py, *bx = pass ? px : qx, *by = pass ? py : qy;
		int an = pass ? q->n : p->n, bn = pass ? p->n : q->n;
		int64_t area = 0;
		for (k = 0; k < an; k++) {
			int j = (k + 1) % an;
			area += ax[k] * ay[j] - ax[j] * ay[k];
		}
		if (area == 0)
			return 0;                 /* no area on the screen: hides nothing */
		for (k = 0; k < an; k++) {
			int j = (k + 1) % an, m, out = 1;
			int64_t ex = ax[j] - ax[k], ey = ay[j] - ay[k];
			for (m = 0; m < bn && out; m++) {
				int64_t c = ex * (by[m] - ay[k]) - ey * (bx[m] - ax[k]);
				/* outside when on the other side of the edge from the interior */
				if (area > 0 ? c > 0 : c < 0)
					out = 0;
			}
			if (out)
				return 0;
		}
	}
	return 1;
}

/* Splits polygon p by the plane of triangle t into a (eye side) and b; returns
** 1 when p straddles the plane (both pieces have area), else 0. */
static int split(const ntri *t, const npoly *p, npoly *a, npoly *b)
{
	int64_t s[NV];
	int k, pos = 0, neg = 0;
	int eye = t->d > 0 ? 1 : -1;
	for (k = 0; k < p->n; k++) {
		s[k] = (t->n[0] * p->v[k].x + t->n[1] * p->v[k].y + t->n[2] * p->v[k].z + t->d) * eye;
		if (s[k] >= PLANE_EPS)
			pos++;
		else if (s[k] <= -PLANE_EPS)
			neg++;
	}
	if (!pos || !neg || p->n + 2 > NV)
		return 0;
	*a = *p;
	*b = *p;
	a->n = b->n = 0;
	a->mark = b->mark = 0;
	for (k = 0; k < p->n; k++) {
		int j = (k + 1) % p->n;
		pl_vec3 u = p->v[k], v = p->v[j];
		int su = s[k] >= 0, sv = s[j] >= 0;
		if (su)
			a->v[a->n++] = u;
		else
			b->v[b->n++] = u;
		if (su != sv) {
			/* the crossing: u + (v - u) s_u / (s_u - s_v), one rounding */
			int64_t num = s[k], den = s[k] - s[j];
			pl_vec3 c;
			/* |v - u| < 2^32 and num / den in [0, 1]: scale den below 2^31 */
			while (den > ((int64_t)1 << 30) || den < -((int64_t)1 << 30)) {
				num = pl_asr64(num, 1);
				den = pl_asr64(den, 1);
			}
			if (den == 0)
				den = 1;
			c.x = (pl_q16)(u.x + ((int64_t)v.x - u.x) * num / den);
			c.y = (pl_q16)(u.y + ((int64_t)v.y - u.y) * num / den);
			c.z = (pl_q16)(u.z + ((int64_t)v.z - u.z) * num / den);
			a->v[a->n++] = c;
			b->v[b->n++] = c;
		}
	}
	return a->n >= 3 && b->n >= 3;
}

/* inserts polygon index i (0-based) into the list after `after` (index + 1, 0 =
** the head) keeping the order by far end */
static void insert_sorted(nns *s, uint32_t *head, uint32_t i)
{
	uint32_t *link = head;
	while (*link && s->poly[*link - 1].wmax > s->poly[i].wmax)
		link = &s->poly[*link - 1].next;
	s->poly[i].next = *link;
	*link = i + 1;
}

static int cmp_wmax_desc(const npoly *a, const npoly *b)
{
	return a->wmax > b->wmax ? -1 : a->wmax < b->wmax ? 1 : 0;
}

/* merge sort of the initial list by far end (stable), through the next links */
static uint32_t sort_list(nns *s, uint32_t head, uint32_t n)
{
	uint32_t a, b, *link, mid, k;
	if (n < 2)
		return head;
	mid = n / 2;
	a = head;
	for (k = 1; k < mid; k++)
		head = s->poly[head - 1].next;
	b = s->poly[head - 1].next;
	s->poly[head - 1].next = 0;
	a = sort_list(s, a, mid);
	b = sort_list(s, b, n - mid);
	link = &head;
	while (a && b) {
		if (cmp_wmax_desc(&s->poly[b - 1], &s->poly[a - 1]) < 0) {
			*link = b;
			link = &s->poly[b - 1].next;
			b = *link;
		} else {
			*link = a;
			link = &s->poly[a - 1].next;
			a = *link;
		}
	}
	*link = a ? a : b;
	return head;
}

static int order(nns *s)
{
	pl_frame *fr = s->fr;
	uint32_t head = 0, i, limit = s->cappoly;
	for (i = 0; i < s->npoly; i++) {
		poly_bounds(fr, &s->poly[i]);
		s->poly[i].next = i + 1 < s->npoly ? i + 2 : 0;
	}
	head = s->npoly ? sort_list(s, 1, s->npoly) : 0;
	while (head) {
		uint32_t pi = head - 1, q, prevq;
		npoly *P = &s->poly[pi];
		int restart = 0;
		for (prevq = head, q = P->next; q; prevq = q, q = s->poly[q - 1].next) {
			npoly *Q = &s->poly[q - 1];
			if (Q->wmax <= P->wmin)
				break;                                /* Q wholly nearer: the rest too */
			if (P->bx1 <= Q->bx0 || Q->bx1 <= P->bx0)
				continue;                             /* 1: x extents */
			if (P->by1 <= Q->by0 || Q->by1 <= P->by0)
				continue;                             /* 2: y extents */
			if (behind(s, P, Q))
				continue;                             /* 3: P behind Q's plane */
			if (in_front(s, Q, P))
				continue;                             /* 4: Q in front of P's plane */
			if (!proj_overlap(fr, P, Q))
				continue;                             /* 5: projections apart */
			/* P may hide part of Q */
			if (!Q->mark && (behind(s, Q, P) || in_front(s, P, Q))) {
				/* Q goes first */
				s->poly[prevq - 1].next = Q->next;
				Q->next = head;
				Q->mark = 1;
				head = q;
				restart = 1;
				break;
			}
			/* cyclic overlap or penetration: split */
			if (s->npoly + 2 <= limit) {
				npoly a, b;
				const ntri *by = &s->tri[Q->tri];
				uint32_t xi = pi, *xlink = &head;
				if (!split(by, P, &a, &b)) {
					xi = q - 1;
					xlink = &s->poly[prevq - 1].next;
					by = &s->tri[P->tri];
					if (!split(by, Q, &a, &b))
						continue;                     /* cannot split: accept */
				}
				/* replace X by its pieces */
				*xlink = s->poly[xi].next;
				s->poly[xi] = a;
				poly_bounds(fr, &s->poly[xi]);
				s->poly[s->npoly] = b;
				poly_bounds(fr, &s->poly[s->npoly]);
				insert_sorted(s, &head, xi);
				insert_sorted(s, &head, s->npoly);
				s->npoly++;
				restart = 1;
				break;
			}
		}
		if (restart)
			continue;
		s->paint[s->npaint++] = pi;
		head = P->next;
	}
	return 0;
}

/* ---- painting ---- */

/* A plane through three projected values: value at pixel centre (xr, yr) and
** slopes per pixel * 2^16. Points in Q16, values any int32/uint32. */
static void plane3(const pl_q16 *x, const pl_q16 *y, const int64_t *f, int32_t xr, int32_t yr,
                   int64_t *c, int64_t *gx, int64_t *gy)
{
	int64_t ex1 = pl_rshr64((int64_t)x[1] - x[0], 12), ey1 = pl_rshr64((int64_t)y[1] - y[0], 12);
	int64_t ex2 = pl_rshr64((int64_t)x[2] - x[0], 12), ey2 = pl_rshr64((int64_t)y[2] - y[0], 12);
	int64_t det = ex1 * ey2 - ex2 * ey1, d1 = f[1] - f[0], d2 = f[2] - f[0], A, B, q, r;
	const int64_t lim = (int64_t)1 << 44;
	if (det == 0) {
		*c = f[0];
		*gx = *gy = 0;
		return;
	}
	A = d1 * ey2 - d2 * ey1;      /* < 2^54 */
	B = ex1 * d2 - ex2 * d1;
	q = A / det; r = A % det;     /* slope * 2^16 per pixel = A / det * 16 * 2^16 */
	*gx = clamp64(q > (lim >> 20) ? lim : q < -(lim >> 20) ? -lim : q * ((int64_t)1 << 20) + r * ((int64_t)1 << 20) / det, -lim, lim);
	q = B / det; r = B % det;
	*gy = clamp64(q > (lim >> 20) ? lim : q < -(lim >> 20) ? -lim : q * ((int64_t)1 << 20) + r * ((int64_t)1 << 20) / det, -lim, lim);
	/* the reference centre is within a pixel of corner 0: offsets < 2^13 at Q12 */
	*c = f[0] + pl_asr64(*gx * pl_asr64((int64_t)xr * PL_Q16_ONE + PL_Q16_ONE / 2 - x[0], 4), 28) +
	     pl_asr64(*gy * pl_asr64((int64_t)yr * PL_Q16_ONE + PL_Q16_ONE / 2 - y[0], 4), 28);
}

static void tri_planes(const pl_frame *fr, ntri *t)
{
	pl_q16 x[3], y[3];
	pl_depth z[3];
	int64_t f[3];
	int k, a;
	t->ok = 0;
	for (k = 0; k < 3; k++)
		if (pl_camera_project(&fr->cam, t->e[k], &x[k], &y[k], &z[k]))
			return;
	t->xr = (int32_t)clamp64(pl_asr64(x[0], 16), -32768, 32767);
	t->yr = (int32_t)clamp64(pl_asr64(y[0], 16), -32768, 32767);
	for (k = 0; k < 3; k++)
		f[k] = (int64_t)z[k] * 256;
	plane3(x, y, f, t->xr, t->yr, &t->pc[0], &t->pgx[0], &t->pgy[0]);
	for (a = 0; a < t->ti.nattr; a++) {
		for (k = 0; k < 3; k++)
			f[k] = t->a[k][a];
		plane3(x, y, f, t->xr, t->yr, &t->pc[a + 1], &t->pgx[a + 1], &t->pgy[a + 1]);
	}
	t->ok = 1;
}

static inline int64_t plane_at(const ntri *t, int k, int32_t px, int32_t py)
{
	return t->pc[k] + pl_asr64(t->pgx[k] * (px - t->xr) + t->pgy[k] * (py - t->yr), 16);
}

static inline int16_t q15(int64_t v)
{
	int64_t r = pl_rshr64(v, 15);
	return (int16_t)(r > 32767 ? 32767 : r < -32767 ? -32767 : r);
}

/* Window depth of the face plane where the ray through pixel (x, y)'s centre
** meets it: on the ray e = w ((ix - cx) / f, -(iy - cy) / f, -1), and
** n . e + d = 0 gives w = -d f / (n_x (ix - cx) - n_y (iy - cy) - n_z f), the
** same depth function as the vertices then. Exact to about 2^-30 relative in w;
** a screen-space plane through three projected depths cannot be trusted on large
** faces (its slopes saturate near the near plane, and the depth is so nonlinear
** in w there that small errors misplace the visible point by units). Falls back
** to the screen plane for a ray (numerically) parallel to the face. */
static int64_t face_depth(const pl_frame *fr, const ntri *t, int32_t x, int32_t y)
{
	const pl_camera *c = &fr->cam;
	int64_t ix = (int64_t)x * PL_Q16_ONE + PL_Q16_ONE / 2 - c->cx;
	int64_t iy = (int64_t)y * PL_Q16_ONE + PL_Q16_ONE / 2 - c->cy;
	/* n Q24, offsets < 2^31 (Q16): each product < 2^55, the sum < 2^57 (Q40) */
	int64_t num = t->n[0] * ix - t->n[1] * iy - t->n[2] * c->focal, d = t->d, w;
	unsigned sh = 0;
	while (d >= ((int64_t)1 << 31) || d <= -((int64_t)1 << 31)) {
		d = pl_asr64(d, 1);
		sh++;
	}
	num = pl_rshr64(num, sh);
	if (num == 0)
		return pl_asr64(plane_at(t, 0, x, y), 8);
	w = pl_div64_round(-d * c->focal, num, NULL);    /* |d f| < 2^62 */
	if (w <= 0 || w > INT32_MAX)
		return pl_asr64(plane_at(t, 0, x, y), 8);
	return (int64_t)pl_camera_depth(c, (pl_q16)w);
}

static void paint_pixel(nns *s, const ntri *t, int32_t x, int32_t y)
{
	pl_frame *fr = s->fr;
	pl_fragline *fl = &s->ff.row[y];
	const pl_material *m = &fr->scene->mat[t->ti.mat];
	int64_t z = face_depth(fr, t, x, y);
	pl_c15 c[3];
	int16_t n16[3] = { 0, 0, 0 };
	int k;
	if (t->ti.mode == PL_SHADE_FLAT) {
		memcpy(c, t->ti.flat, sizeof c);
	} else if (t->ti.kind == 1) {
		for (k = 0; k < 3; k++)
			c[k] = (pl_c15)clamp64(pl_asr64(plane_at(t, k + 1, x, y), 15), 0, PL_C_ONE);
	} else {
		pl_nvec3 nn;
		if (t->ti.kind == 2) {
			pl_q30 u[3];
			if (pl_normalize64_q30(plane_at(t, 1, x, y), plane_at(t, 2, x, y), plane_at(t, 3, x, y), u))
				u[0] = u[1] = 0, u[2] = PL_Q30_ONE;
			nn = (pl_nvec3){ u[0], u[1], u[2] };
		} else {
			pl_q30 ss = (pl_q30)clamp64(plane_at(t, 1, x, y), 0, PL_Q30_ONE);
			pl_q30 tt = (pl_q30)clamp64(plane_at(t, 2, x, y), 0, PL_Q30_ONE);
			if (!t->ti.patch || pl_patch_normal(t->ti.patch, ss, tt, &nn))
				nn = (pl_nvec3){ 0, 0, PL_Q30_ONE };
			else
				nn = pl_camera_dir_to_eye(&fr->cam, nn);
		}
		n16[0] = q15(nn.x);
		n16[1] = q15(nn.y);
		n16[2] = q15(nn.z);
		pl_shade_fragment(fr, m, n16, x, y, (pl_depth)clamp64(z, 0, PL_DEPTH_FAR), c);
	}
	if (m->transmit > 0) {
		/* over what is painted (or the background) */
		const pl_c15 *under = fl->id[x] ? fl->rgb + 3 * x : fr->opts->background;
		int64_t al = PL_C_ONE - (m->transmit >> 15);
		pl_c15 u[3];
		memcpy(u, under, sizeof u);
		for (k = 0; k < 3; k++)
			c[k] = (pl_c15)(((int64_t)u[k] * (PL_C_ONE - al) + (int64_t)c[k] * al) >> 15);
	}
	fl->id[x] = t->ti.id;
	fl->depth[x] = (pl_depth)clamp64(z, 0, PL_DEPTH_FAR - 1);
	fl->lit[x] = 1;
	fl->rgb[3 * x] = c[0];
	fl->rgb[3 * x + 1] = c[1];
	fl->rgb[3 * x + 2] = c[2];
	fl->nrm[3 * x] = n16[0];
	fl->nrm[3 * x + 1] = n16[1];
	fl->nrm[3 * x + 2] = n16[2];
	if (fr->stats)
		fr->stats->fragments++;
}

/* Paints polygon p: rows whose centre is in [y_top, y_bot) of its edges, pixels
** whose centre is in [x_left, x_right) (the scan-line methods' rule). */
static void paint_poly(nns *s, const npoly *p)
{
	pl_frame *fr = s->fr;
	const ntri *t = &s->tri[p->tri];
	pl_q16 x[NV], y[NV];
	pl_q16 ymin = PL_Q16_MAX, ymax = PL_Q16_MIN;
	int32_t r, r0, r1;
	int k;
	if (!t->ok)
		return;
	for (k = 0; k < p->n; k++) {
		pl_depth d;
		if (pl_camera_project(&fr->cam, p->v[k], &x[k], &y[k], &d))
			return;
		ymin = y[k] < ymin ? y[k] : ymin;
		ymax = y[k] > ymax ? y[k] : ymax;
	}
	r0 = pl_px_ceil(ymin);
	r1 = pl_px_ceil(ymax) - 1;
	if (r0 < 0)
		r0 = 0;
	if (r1 >= fr->height)
		r1 = fr->height - 1;
	for (r = r0; r <= r1; r++) {
		int64_t yc = (int64_t)r * PL_Q16_ONE + PL_Q16_ONE / 2, xl = INT64_MAX, xr = INT64_MIN;
		int32_t px, p0, p1;
		for (k = 0; k < p->n; k++) {
			int j = (k + 1) % p->n;
			int ti = y[k] <= y[j] ? k : j, bi = y[k] <= y[j] ? j : k;
			int64_t dy = (int64_t)y[bi] - y[ti], xx;
			if (dy == 0 || yc < y[ti] || yc >= y[bi])
				continue;
			xx = x[ti] + (yc - y[ti]) * ((int64_t)x[bi] - x[ti]) / dy;
			xl = xx < xl ? xx : xl;
			xr = xx > xr ? xx : xr;
		}
		if (xl >= xr)
			continue;
		p0 = pl_px_ceil(xl);
		p1 = pl_px_ceil(xr);
		if (p0 < 0)
			p0 = 0;
		if (p1 > fr->width)
			p1 = fr->width;
		for (px = p0; px < p1; px++)
			paint_pixel(s, t, px, r);
	}
}

static int nns_draw(void *ctx)
{
	nns *s = ctx;
	pl_frame *fr = s->fr;
	uint32_t i;
	int32_t y;
	for (y = 0; y < fr->height; y++)
		pl_fragline_clear(&s->ff.row[y], fr->width);
	for (i = 0; i < s->ntri; i++)
		tri_planes(fr, &s->tri[i]);
	for (i = 0; i < s->npaint; i++)
		paint_poly(s, &s->poly[s->paint[i]]);
	return 0;
}

static int nns_render(pl_frame *fr)
{
	nns s;
	int err;
	memset(&s, 0, sizeof s);
	s.fr = fr;
	if ((err = pl_fragframe_alloc(fr, &s.ff)))
		return err;
	s.count_only = 1;
	if ((err = pl_scene_triangles(fr, sink, &s)))
		return err;
	s.count_only = 0;
	s.cappoly = 4 * s.captri + 1024;
	s.tri = pl_arena_array(fr->arena, s.captri ? s.captri : 1, sizeof *s.tri);
	s.poly = pl_arena_array(fr->arena, s.cappoly, sizeof *s.poly);
	s.paint = pl_arena_array(fr->arena, s.cappoly, sizeof *s.paint);
	if (!s.tri || !s.poly || !s.paint)
		return PL_ERR_NOMEM;
	if ((err = pl_scene_triangles(fr, sink, &s)) || (err = order(&s)))
		return err;
	if (fr->opts->aa > 1)
		return pl_ss_render(fr, &s.ff, NULL, nns_draw, &s);
	nns_draw(&s);
	return pl_fragframe_emit(fr, &s.ff);
}

/* An upper bound: the frame, 4 pieces per triangle and the supersampling sums;
** the triangles counted as Watkins would dice them (two a cell, a mesh face's
** corners - 2 plus clipping). */
static size_t nns_arena_bytes(const pl_frame *fr)
{
	const pl_scene *sc = fr->scene;
	size_t tris = 0, b;
	uint32_t k;
	for (k = 0; k < sc->nobj; k++) {
		const pl_object *o = &sc->obj[k];
		if (o->mesh)
			tris += o->mesh->face_start[o->mesh->nface] + 4 * (size_t)o->mesh->nface;
		else if (o->patches)
			tris += 2 * (size_t)fr->opts->dice * fr->opts->dice * o->patches->n * 3;
	}
	b = pl_fragframe_bytes(fr) + tris * sizeof(ntri) + (4 * tris + 1024) * (sizeof(npoly) + 4) +
	    4 * PL_ARENA_ALIGN;
	if (fr->opts->aa > 1)
		b += pl_ss_bytes(fr);
	/* pl_scene_triangles()' transient needs (released before the lists) */
	return b + pl_scene_triangles_bytes(fr);
}

const pl_method pl_method_nns = {
	"nns", PL_M_MESHES, nns_render, nns_arena_bytes
};
