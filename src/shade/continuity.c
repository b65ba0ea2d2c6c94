/* Continuity analysis: the class of every border two patches share (G0 gap, G1
** kink, G2 curvature jump), found once per frame, and the border lines drawn over
** the shaded surface.
**
** Shared borders. Each border of a patch is its row (or column) of four control
** points; a border whose four points coincide within the match distance (an edge
** collapsed to a point) is none. Two borders are taken as shared when their end
** points coincide within the match distance, in the same or the reverse order.
** They are found by sorting the borders by the smaller x of their end points
** (heap sort, in the arena: 8 bytes a border while the frame is set up) and
** comparing each with the following ones whose key is within the match distance;
** for a scene of n patches that is O(n log n) plus the pairs that really are
** close. The result is 4 bytes a primitive (one class per border), kept for the
** frame.
**
** Classes, from 5 samples inside the border (the corners too for the gap):
**   4 gap      the two borders are more than g0 apart somewhere;
**   3 kink     positions agree, normals differ by more than g1 degrees (the normals
**              are oriented consistently across the border: towards the side of
**              T x (tangent leaving the patch), T the border tangent, so a fold
**              back counts as a 180 degree kink);
**   2 G1 only  the normal curvature across the border or the twist term II(T, D)
**              (T, D unit, D across in each side's tangent plane) jumps by more than
**              g2 times the largest curvature involved (at least 1 / the scene's
**              bounding radius);
**   1 G2       otherwise.
** A pixel is on a border line when its parameter distance to a classified border,
** times the screen length of the tangent across it, is below line_px.
*/
#include "ana.h"

typedef struct erec { int32_t key; uint32_t ref; } erec;   /* ref = 4 * (id - 1) + border */

static uint32_t count_patches(const pl_scene *s)
{
	uint32_t i, n = 0;
	for (i = 0; i < s->nobj; i++)
		if (s->obj[i].patches)
			n += s->obj[i].patches->n;
	return n;
}

size_t pl_ana_cont_bytes(const pl_frame *fr)
{
	return 4 * (size_t)pl_scene_prims(fr->scene) + PL_ARENA_ALIGN +
	       4 * (size_t)count_patches(fr->scene) * sizeof(erec) + PL_ARENA_ALIGN;
}

/* Control points of border e in the order of its parameter u:
** 0: t = 0 (u = s), 1: s = 1 (u = t), 2: t = 1 (u = s), 3: s = 0 (u = t). */
static void border_points(const pl_patch *p, int e, pl_vec3 b[4])
{
	int k;
	for (k = 0; k < 4; k++)
		b[k] = e == 0 ? p->b[k][0] : e == 1 ? p->b[3][k] : e == 2 ? p->b[k][3] : p->b[0][k];
}

static void border_st(int e, pl_q30 u, pl_q30 *s, pl_q30 *t)
{
	*s = e == 0 || e == 2 ? u : e == 1 ? PL_Q30_ONE : 0;
	*t = e == 1 || e == 3 ? u : e == 2 ? PL_Q30_ONE : 0;
}

static int64_t cheb(pl_vec3 a, pl_vec3 b)
{
	int64_t dx = (int64_t)a.x - b.x, dy = (int64_t)a.y - b.y, dz = (int64_t)a.z - b.z, m;
	dx = dx < 0 ? -dx : dx;
	dy = dy < 0 ? -dy : dy;
	dz = dz < 0 ? -dz : dz;
	m = dx > dy ? dx : dy;
	return m > dz ? m : dz;
}

static void heap_down(erec *h, size_t n, size_t i)
{
	for (;;) {
		size_t c = 2 * i + 1;
		erec t;
		if (c >= n)
			return;
		if (c + 1 < n && h[c + 1].key > h[c].key)
			c++;
		if (h[c].key <= h[i].key)
			return;
		t = h[i];
		h[i] = h[c];
		h[c] = t;
		i = c;
	}
}

static void sort_recs(erec *h, size_t n)
{
	size_t i;
	for (i = n / 2; i-- > 0;)
		heap_down(h, n, i);
	for (i = n; i-- > 1;) {
		erec t = h[0];
		h[0] = h[i];
		h[i] = t;
		heap_down(h, i, 0);
	}
}

/* The tangent along border e (dQ/du) and the one across it pointing into the patch. */
static void border_tangents(const pl_patch_point *pt, int e, pl_vec3 *along, pl_vec3 *into)
{
	pl_vec3 qs = pt->d[1][0], qt = pt->d[0][1];
	*along = e == 0 || e == 2 ? qs : qt;
	switch (e) {
	case 0: *into = qt; break;
	case 1: *into = pl_vec3_make(-qs.x, -qs.y, -qs.z); break;
	case 2: *into = pl_vec3_make(-qt.x, -qt.y, -qt.z); break;
	default: *into = qs; break;
	}
}

static int64_t dot60(pl_nvec3 a, pl_nvec3 b)
{
	return (int64_t)a.x * b.x + (int64_t)a.y * b.y + (int64_t)a.z * b.z;
}

static pl_nvec3 neg3(pl_nvec3 n)
{
	return (pl_nvec3){ -n.x, -n.y, -n.z };
}

/* sign of n . (a x b): +1 when it cannot be told */
static int orient(pl_nvec3 n, pl_vec3 a, pl_vec3 b)
{
	int64_t c[3];
	pl_q30 u[3];
	pl_vec3_cross64(a, b, c);
	if (pl_normalize64_q30(c[0], c[1], c[2], u))
		return 1;
	return dot60(n, (pl_nvec3){ u[0], u[1], u[2] }) < 0 ? -1 : 1;
}

/* Parameter coordinates (alpha, beta) of the unit vector w in the tangent basis:
** w = alpha Qs + beta Qt (least squares). */
static void param_coords(const pl_patch_point *pt, const ana_ff *f, pl_nvec3 w, xf *al, xf *be)
{
	pl_vec3 qs = pt->d[1][0], qt = pt->d[0][1];
	xf ws = xf_make((int64_t)w.x * qs.x + (int64_t)w.y * qs.y + (int64_t)w.z * qs.z, -46);
	xf wt = xf_make((int64_t)w.x * qt.x + (int64_t)w.y * qt.y + (int64_t)w.z * qt.z, -46);
	*al = xf_div(xf_sub(xf_mul(f->G, ws), xf_mul(f->F, wt)), f->D);
	*be = xf_div(xf_sub(xf_mul(f->E, wt), xf_mul(f->F, ws)), f->D);
}

static xf second_form(const ana_ff *f, xf a1, xf b1, xf a2, xf b2)
{
	return xf_add(xf_add(xf_mul(f->L, xf_mul(a1, a2)),
	                     xf_mul(f->M, xf_add(xf_mul(a1, b2), xf_mul(b1, a2)))),
	              xf_mul(f->N, xf_mul(b1, b2)));
}

/* II(T, T), II(T, D), II(D, D) at one side (n oriented), D = unit(n x T). Returns -1
** where the tangent basis degenerates (EG - F^2 below 2^-20 EG). */
static int side_forms(const pl_patch_point *pt, pl_nvec3 n, pl_nvec3 tu, xf out[3])
{
	ana_ff f;
	pl_q30 u[3];
	pl_nvec3 d;
	xf at, bt, ad, bd;
	pl_ana_forms(pt, n, &f);
	if (!f.D.m || xf_cmp(f.D, xf_ldexp(xf_mul(f.E, f.G), -20)) < 0)
		return -1;
	if (pl_normalize64_q30((int64_t)n.y * tu.z - (int64_t)n.z * tu.y,
	                       (int64_t)n.z * tu.x - (int64_t)n.x * tu.z,
	                       (int64_t)n.x * tu.y - (int64_t)n.y * tu.x, u))
		return -1;
	d = (pl_nvec3){ u[0], u[1], u[2] };
	param_coords(pt, &f, tu, &at, &bt);
	param_coords(pt, &f, d, &ad, &bd);
	out[0] = second_form(&f, at, bt, at, bt);
	out[1] = second_form(&f, at, bt, ad, bd);
	out[2] = second_form(&f, ad, bd, ad, bd);
	return 0;
}

typedef struct tols {
	int64_t g0sq;        /* Q32 working units squared */
	pl_q30 cos_g1;
	xf g2, kfloor;
} tols;

static int classify(const pl_patch *pa, int ea, const pl_patch *pb, int eb, int rev, const tols *tl)
{
	int k, cls = 1;
	for (k = 0; k <= 6; k++) {
		/* k = 0 and 6: the corners (gap only); 1..5: (2k - 1) / 10 */
		pl_q30 u = k == 0 ? 0 : k == 6 ? PL_Q30_ONE : (pl_q30)(((2 * (int64_t)k - 1) * PL_Q30_ONE) / 10);
		pl_q30 sa, ta, sb, tb;
		pl_patch_point A, B;
		pl_vec3 dq, Ta, ia, Tb, ib;
		pl_nvec3 na, nb, tu;
		xf fa[3], fb[3], jump, scale;
		border_st(ea, u, &sa, &ta);
		border_st(eb, rev ? PL_Q30_ONE - u : u, &sb, &tb);
		pl_patch_eval(pa, sa, ta, 2, &A);
		pl_patch_eval(pb, sb, tb, 2, &B);
		dq = pl_vec3_sub(A.d[0][0], B.d[0][0]);
		if (pl_vec3_dot64(dq, dq) > tl->g0sq)
			return 4;
		if (k == 0 || k == 6 || cls >= 3)
			continue;
		if (pl_patch_normal(pa, sa, ta, &na) || pl_patch_normal(pb, sb, tb, &nb))
			continue;
		border_tangents(&A, ea, &Ta, &ia);
		border_tangents(&B, eb, &Tb, &ib);
		(void)Tb;
		if (orient(na, Ta, pl_vec3_make(-ia.x, -ia.y, -ia.z)) < 0)
			na = neg3(na);
		if (orient(nb, Ta, ib) < 0)
			nb = neg3(nb);
		if (pl_rshr64(dot60(na, nb), 30) < tl->cos_g1) {
			cls = 3;
			continue;
		}
		if (cls >= 2 || pl_vec3_unit(Ta, &tu))
			continue;
		if (side_forms(&A, na, tu, fa) || side_forms(&B, nb, tu, fb))
			continue;
		jump = xf_abs(xf_sub(fa[2], fb[2]));
		if (xf_cmp(xf_abs(xf_sub(fa[1], fb[1])), jump) > 0)
			jump = xf_abs(xf_sub(fa[1], fb[1]));
		scale = tl->kfloor;
		if (xf_cmp(xf_abs(fa[0]), scale) > 0) scale = xf_abs(fa[0]);
		if (xf_cmp(xf_abs(fa[2]), scale) > 0) scale = xf_abs(fa[2]);
		if (xf_cmp(xf_abs(fb[2]), scale) > 0) scale = xf_abs(fb[2]);
		if (xf_cmp(jump, xf_mul(tl->g2, scale)) > 0)
			cls = 2;
	}
	return cls;
}

/* Working-space Q16 length of a Q32.32 world length (saturated). */
static int32_t world_to_q16(int64_t v, int32_t k)
{
	int64_t q = xf_fixed(xf_make(v, k - 32), 16);
	return q > INT32_MAX ? INT32_MAX : (int32_t)q;
}

int pl_ana_cont_init(pl_frame *fr, pl_ana *a)
{
	const pl_scene *sc = fr->scene;
	const pl_analysis *p = a->p;
	uint32_t nprims = pl_scene_prims(sc), i, k;
	size_t mark, n = 0, x, y;
	erec *rec;
	pl_vec3 lo = sc->lo, hi = sc->hi, d;
	pl_q16 r, match, g0;
	pl_q30 sn, cs;
	tols tl;
	a->nprims = nprims;
	a->cls = pl_arena_alloc(fr->arena, 4 * (size_t)nprims);
	if (!a->cls)
		return PL_ERR_NOMEM;
	memset(a->cls, 0, 4 * (size_t)nprims);
	a->line_px = p->line_px ? p->line_px : PL_Q16_ONE + PL_Q16_ONE / 4;
	d = pl_vec3_sub(hi, lo);
	r = (pl_q16)(pl_isqrt64((uint64_t)pl_vec3_dot64(d, d)) / 2);
	if (r < 256)
		r = 256;
	match = p->match ? world_to_q16(p->match, a->k) : r / 64;
	g0 = p->g0 ? world_to_q16(p->g0, a->k) : r / 4096;
	if (g0 < 1)
		g0 = 1;
	tl.g0sq = (int64_t)g0 * g0;
	pl_sincos_deg(p->g1_deg ? p->g1_deg : PL_Q16_ONE / 2, &sn, &cs);
	tl.cos_g1 = cs;
	tl.g2 = xf_make(p->g2 ? p->g2 : PL_Q16_ONE / 20, -16);
	tl.kfloor = xf_div(xf_int(1), xf_make(r, -16));
	mark = pl_arena_mark(fr->arena);
	rec = pl_arena_array(fr->arena, 4 * (size_t)count_patches(sc) + 1, sizeof *rec);
	if (!rec)
		return PL_ERR_NOMEM;
	for (i = 0; i < sc->nobj; i++) {
		const pl_patchset *ps = sc->obj[i].patches;
		for (k = 0; ps && k < ps->n; k++) {
			int e;
			for (e = 0; e < 4; e++) {
				pl_vec3 b[4];
				border_points(&ps->patch[k], e, b);
				if (cheb(b[0], b[1]) <= match && cheb(b[0], b[2]) <= match &&
				    cheb(b[0], b[3]) <= match)
					continue;   /* collapsed to a point */
				rec[n].key = b[0].x < b[3].x ? b[0].x : b[3].x;
				rec[n].ref = 4 * (sc->obj[i].id_base + k) + (uint32_t)e;
				n++;
			}
		}
	}
	sort_recs(rec, n);
	for (x = 0; x < n; x++)
		for (y = x + 1; y < n && (int64_t)rec[y].key - rec[x].key <= match; y++) {
			uint32_t ra = rec[x].ref, rb = rec[y].ref;
			const pl_material *m;
			const pl_patch *pa, *pb;
			pl_vec3 ba[4], bb[4];
			int ea = (int)(ra & 3), eb = (int)(rb & 3), rev, c;
			pa = pl_ana_patch(a, sc, ra / 4 + 1, &m);
			pb = pl_ana_patch(a, sc, rb / 4 + 1, &m);
			if (!pa || !pb)
				continue;
			border_points(pa, ea, ba);
			border_points(pb, eb, bb);
			if (cheb(ba[0], bb[0]) <= match && cheb(ba[3], bb[3]) <= match)
				rev = 0;
			else if (cheb(ba[0], bb[3]) <= match && cheb(ba[3], bb[0]) <= match)
				rev = 1;
			else
				continue;
			c = classify(pa, ea, pb, eb, rev, &tl);
			if (c > a->cls[ra])
				a->cls[ra] = (uint8_t)c;
			if (c > a->cls[rb])
				a->cls[rb] = (uint8_t)c;
		}
	pl_arena_release(fr->arena, mark);
	a->last_id = 0xffffffffu;
	return 0;
}

int pl_ana_cont_pixel(const pl_frame *fr, const pl_ana *a, uint32_t id, const pl_patch_point *pt,
                      pl_q16 w_q16)
{
	const uint8_t *c;
	const pl_camera *cam = &fr->cam;
	int e, best = 0;
	int64_t rhs;
	if (!id || id > a->nprims || w_q16 <= 0)
		return 0;
	c = a->cls + 4 * (size_t)(id - 1);
	if (!(c[0] | c[1] | c[2] | c[3]))
		return 0;
	/* on the line when dp |d_xy| focal / w < line_px, d the tangent across the
	** border in eye space (|d_xy| by the octagon max + 3/8 min, within 7 %) */
	rhs = (int64_t)a->line_px * w_q16;                            /* Q32, < 2^53 */
	for (e = 0; e < 4; e++) {
		pl_q30 dp;
		pl_vec3 q;
		int64_t dx, dy, lo, hi, len, m;
		if (c[e] <= best)
			continue;
		dp = e == 0 ? pt->t : e == 1 ? PL_Q30_ONE - pt->s : e == 2 ? PL_Q30_ONE - pt->t : pt->s;
		q = e == 0 || e == 2 ? pt->d[0][1] : pt->d[1][0];
		/* each product < 2^61: the sums fit */
		dx = pl_rshr64((int64_t)cam->rot[0][0] * q.x + (int64_t)cam->rot[0][1] * q.y +
		               (int64_t)cam->rot[0][2] * q.z, 30);
		dy = pl_rshr64((int64_t)cam->rot[1][0] * q.x + (int64_t)cam->rot[1][1] * q.y +
		               (int64_t)cam->rot[1][2] * q.z, 30);
		dx = dx < 0 ? -dx : dx;
		dy = dy < 0 ? -dy : dy;
		hi = dx > dy ? dx : dy;
		lo = dx > dy ? dy : dx;
		len = hi + (3 * lo) / 8;                                    /* Q16, < 2^33 */
		m = ((int64_t)(dp >> 14) * len) >> 16;                      /* dp |d|, Q16 < 2^34 */
		if (m < ((int64_t)1 << 31) ? m * cam->focal < rhs
		                           : xf_cmp(xf_mul(xf_int(m), xf_int(cam->focal)), xf_int(rhs)) < 0)
			best = c[e];
	}
	return best;
}
