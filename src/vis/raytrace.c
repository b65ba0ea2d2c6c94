/* Whitted ray tracing (Coviak 1981, 3.2.1; Whitted 1980): "rays are followed from
** the eye point, through each sample point in the screen, to the objects in the
** scene. The ray does not stop when it hits the first object in the scene. New
** rays are generated in the reflected and refracted directions at each
** intersection, as well as in the direction of each light source."
**
** Per pixel one ray from the eye through the pixel centre (image point
** (x + 1/2, y + 1/2)), hits accepted between the near and far planes (w = -z_e in
** [znear, zfar], as the other methods clip). At a hit:
**   local   eq. 3.4 (pl_shade_point_lit()) with the hit's exact normal, turned
**           towards the ray's origin; with opts->shadows set (any kind: the ray
**           tracer casts its own rays) a shadow ray to each light decides its
**           visibility: an opaque surface in between blocks the light, one that
**           transmits lets `transmit` of it through (up to 8 surfaces);
**   mirror  with opts->depth levels left and reflect > 0, the reflected ray
**           R = D - 2 (N . D) N;
**   glass   with transmit > 0, the refracted ray by Snell's law with eta = n1 / n2
**           (1 / ior entering a surface from outside, ior leaving it):
**           T = eta D + (eta c - sqrt(k)) N, c = -N . D, k = 1 - eta^2 (1 - c^2);
**           k < 0 is total internal reflection: the transmitted share follows the
**           reflected direction instead. Inside / outside is tracked per ray
**           (every refraction toggles it), which suits closed surfaces.
** The colour is I = (1 - transmit) local + reflect I_R + transmit I_T, per
** channel, clamped to 1 (a ray that meets nothing brings the background). Rays
** whose weight falls below 1/256 are not cast. Depth 0 is local shading only
** (what the other methods draw, with exact normals), which is what the id test
** against the exact ray cast measures.
**
** Intersections, all integer:
**   - a bounding-volume hierarchy over mesh faces and patch pieces (each patch
**     split into 4 x 4 pieces once per frame; a piece's bounds are those of its
**     Bezier control hull), median split on the longest axis, built in the
**     arena; traversed nearest box first, each box tested once, slab tests in
**     Q16 by the ray's reciprocal;
**   - polygons: the plane of the face (its Newell normal, kept per face) gives
**     the distance; the ray is inside when its direction has one sign against
**     every edge's plane through the ray origin (d . (A x B), the edge's
**     endpoints taken in a fixed order, so two faces sharing an edge test it
**     identically: no ray slips between them);
**   - patches: the 16 control points are moved into ray coordinates (u, v along
**     two unit vectors across the ray, w along it), pieces split at 1/2 in s and
**     t (pl_patch_split4()) are culled when their hull's u or v range misses 0 or
**     their w range lies outside the nearest hit so far, and a piece that is
**     one-to-one onto (u, v) (every s-difference of its net crosses every
**     t-difference with one sign, so the ray meets it at most once), or at the
**     deepest level, seeds Newton's iteration on (u, v)(s, t) = 0 on the
**     original patch from its centre; a root within the piece (widened by half
**     its size) ends it, otherwise it is split on. At level 12 a piece whose hull
**     still holds the ray is a hit at its centre.
** Normals: patches pl_patch_normal() (exact, degenerate points by their limit);
** polygons their corner normals (the mesh's own, else averaged within the crease
** angle as the other methods average them) interpolated at the hit, or the face
** normal with --shade flat. Intersections always use the face's plane.
**
** Output: each row's colours, ids, depths and primary-hit normals go through the
** pipeline as DIRECT spans (arrays of colour, depth and normal), so --id-out and
** --normal-out see the primary hit. Antialiasing (opts->aa = N > 1): N rays a
** pixel on the buffer methods' N-rooks pattern, colours averaged; the primary hit
** is the centre ray's (or, where it misses, the first sample's that hits).
** Rows are traced in the port's order (each row on its own: interlaced output
** equals raster output).
**
** Memory (arena), per leaf (a mesh face, or one of a patch's 4^PL_RT_PATCH_LEVEL
** pieces): 36 bytes (item) + 200 (the piece's control points) + 64 (two tree
** nodes); per mesh face 12 (its normal) and per corner 12 (averaged normals);
** 32 bytes per pixel of one row, and a subdivision stack of 3 * 12 + 4
** pieces (208 bytes each). No frame buffer: 180 KB for the teapot.
*/
#include "vis.h"

/* Patches are split into 4^PL_RT_PATCH_LEVEL pieces once per frame; the pieces'
** hulls are the hierarchy's leaves (memory: about 300 bytes a piece). */
#ifndef PL_RT_PATCH_LEVEL
#define PL_RT_PATCH_LEVEL 2
#endif
#define RT_MAX_LEVEL 12
#define RT_MIN_LEVEL 1
#define RT_NEWTON_ANY 6               /* from here Newton also on folded pieces */
#define RT_STACK (3 * RT_MAX_LEVEL + 4)
#define RT_EPS 64                     /* offset of secondary ray origins, Q16 (1/1024) */
#define RT_NEWTON_TOL 3               /* residual accepted by Newton, Q16 LSB */
#define RT_MIN_WEIGHT (PL_Q30_ONE >> 8)
#define RT_SHADOW_LAYERS 8

typedef struct ritem {
	pl_vec3 lo, hi;          /* bounds (patch pieces: the control hull's) */
	uint32_t obj, idx;       /* object and primitive within it */
	uint32_t sub;            /* patches: the piece (index into rt.sub) */
} ritem;

typedef struct rsub {
	pl_patch q;              /* the piece, working space */
	pl_q30 s0, t0;           /* its parameter origin in the patch (side 2^-level) */
} rsub;

typedef struct rnode {
	pl_vec3 lo, hi;
	uint32_t a;              /* inner: right child; leaf: first item */
	uint32_t n;              /* leaf: item count; 0: inner (left child = this + 1) */
} rnode;

typedef struct rpiece {
	pl_patch q;              /* ray space (u, v, w) */
	pl_q30 s0, t0;
	uint8_t level;
} rpiece;

typedef struct rray {
	pl_vec3 o;               /* origin, working space */
	pl_nvec3 d, e1, e2;      /* direction and two unit vectors across it */
	int64_t inv[3];          /* 2^46 / d per axis (0: |d| < 2^-15, divide instead) */
	int64_t tmin, tmax;      /* accepted distances, Q16 */
} rray;

typedef struct rhit {
	int64_t t;               /* distance, Q16 */
	uint32_t id;             /* 0: none */
	uint32_t obj, idx;
	pl_q30 s, tt;            /* patch parameters */
} rhit;

typedef struct rt {
	pl_frame *fr;
	ritem *item;
	rnode *node;
	uint32_t nitem, nnode;
	pl_nvec3 **fnrm;         /* per object: face normals (meshes) or NULL */
	pl_nvec3 **cnrm;         /* per mesh: averaged corner normals, or NULL */
	uint8_t *smooth;         /* per mesh: 0 flat, 1 its own vertex normals, 2 cnrm */
	rpiece *stack;
	rsub *sub;
	int shadows;
	int opaque;              /* no material transmits: shadow rays stop at any hit */
	unsigned depth;
	pl_vec3 lpos[PL_MAX_LIGHTS];   /* point lights, working space */
	pl_nvec3 ldir[PL_MAX_LIGHTS];  /* directional lights, working space (towards) */
	uint32_t rays;
} rt;

/* ---- small fixed-point helpers ---- */

static inline int64_t dot_q30(pl_nvec3 a, int64_t x, int64_t y, int64_t z)
{
	/* a Q30 unit vector against a vector of |components| <= 2^31 + 2^22 (scene
	** points, pl_scene_check()'s range, less any origin): each product below
	** 2^61.01, the sum below 2^63 */
	return pl_rshr64(a.x * x + a.y * y + a.z * z, 30);
}

static inline int64_t abs64(int64_t v)
{
	return v < 0 ? -v : v;     /* (never INT64_MIN here) */
}

static unsigned bitlen64(uint64_t v)
{
#if defined(__GNUC__)
	return v ? 64u - (unsigned)__builtin_clzll(v) : 0u;
#else
	unsigned n = 0;
	while (v) {
		n++;
		v >>= 1;
	}
	return n;
#endif
}

/* Midpoint de Casteljau of one cubic (4 points, stride st) into 7 points
** (stride st), halving by truncation: each level adds at most 1/2 LSB, which the
** hull tests' padding covers. */
static void mid_split(const pl_vec3 *b, int st, pl_vec3 *o, int os)
{
	int64_t p[4][3], q[7][3];
	int k, c;
	for (k = 0; k < 4; k++) {
		p[k][0] = b[k * st].x;
		p[k][1] = b[k * st].y;
		p[k][2] = b[k * st].z;
	}
	for (c = 0; c < 3; c++) {
		int64_t a = p[0][c] + p[1][c], m = p[1][c] + p[2][c], z = p[2][c] + p[3][c];
		int64_t l2 = a + m, r2 = m + z;                 /* 4x */
		q[0][c] = 8 * p[0][c];
		q[1][c] = 4 * a;
		q[2][c] = 2 * l2;
		q[3][c] = l2 + r2;                              /* 8x the midpoint */
		q[4][c] = 2 * r2;
		q[5][c] = 4 * z;
		q[6][c] = 8 * p[3][c];
	}
	for (k = 0; k < 7; k++)
		o[k * os] = pl_vec3_make((int32_t)pl_asr64(q[k][0], 3), (int32_t)pl_asr64(q[k][1], 3),
		                         (int32_t)pl_asr64(q[k][2], 3));
}

/* pl_patch_split4()'s pieces in the same order, by midpoints (ray space). */
static void fast_split4(const pl_patch *p, pl_patch q[4])
{
	pl_vec3 g[7][7];
	int i, j, k;
	for (j = 0; j < 4; j++)
		mid_split(&p->b[0][j], 4, &g[0][2 * j], 7);     /* along s: column j */
	for (i = 0; i < 7; i++) {
		pl_vec3 row[4];
		for (j = 0; j < 4; j++)
			row[j] = g[i][2 * j];
		mid_split(row, 1, &g[i][0], 1);                 /* along t */
	}
	for (k = 0; k < 4; k++)
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++)
				q[k].b[i][j] = g[i + ((k & 1) ? 3 : 0)][j + ((k & 2) ? 3 : 0)];
}

/* n / d as Q30, clamped to [-lim, lim] (lim <= 1). d != 0. */
static pl_q30 ratio_q30(int64_t n, int64_t d, pl_q30 lim)
{
	int neg = (n < 0) != (d < 0);
	uint64_t un = n < 0 ? (uint64_t)0 - (uint64_t)n : (uint64_t)n;
	uint64_t ud = d < 0 ? (uint64_t)0 - (uint64_t)d : (uint64_t)d;
	unsigned k = bitlen64(ud);
	uint64_t q;
	if (un >= ud)
		return neg ? -lim : lim;   /* |n / d| >= 1 >= lim */
	if (k > 32) {
		un >>= k - 32;
		ud >>= k - 32;
	}
	if (ud == 0)
		return 0;
	q = (un << 30) / ud;       /* un < ud < 2^32 */
	if (q > (uint64_t)lim)
		q = (uint64_t)lim;
	return neg ? -(pl_q30)q : (pl_q30)q;
}

static int vec_less(pl_vec3 a, pl_vec3 b)
{
	if (a.x != b.x) return a.x < b.x;
	if (a.y != b.y) return a.y < b.y;
	return a.z < b.z;
}

/* unit vector of 64-bit components (0, 0, 1 for zero) */
static pl_nvec3 unit64(int64_t x, int64_t y, int64_t z)
{
	pl_q30 u[3];
	if (pl_normalize64_q30(x, y, z, u))
		return (pl_nvec3){ 0, 0, PL_Q30_ONE };
	return (pl_nvec3){ u[0], u[1], u[2] };
}

static void ray_init(rray *r, pl_vec3 o, pl_nvec3 d, int64_t tmin, int64_t tmax)
{
	int32_t ax = d.x < 0 ? -d.x : d.x, ay = d.y < 0 ? -d.y : d.y, az = d.z < 0 ? -d.z : d.z;
	int64_t a[3] = { 0, 0, 0 }, c[3];
	int k;
	r->o = o;
	r->d = d;
	/* e1 = unit(d x axis least along d), e2 = d x e1 */
	if (ax <= ay && ax <= az)
		a[0] = PL_Q30_ONE;
	else if (ay <= az)
		a[1] = PL_Q30_ONE;
	else
		a[2] = PL_Q30_ONE;
	c[0] = (int64_t)d.y * a[2] - (int64_t)d.z * a[1];
	c[1] = (int64_t)d.z * a[0] - (int64_t)d.x * a[2];
	c[2] = (int64_t)d.x * a[1] - (int64_t)d.y * a[0];
	r->e1 = unit64(c[0], c[1], c[2]);
	c[0] = (int64_t)d.y * r->e1.z - (int64_t)d.z * r->e1.y;
	c[1] = (int64_t)d.z * r->e1.x - (int64_t)d.x * r->e1.z;
	c[2] = (int64_t)d.x * r->e1.y - (int64_t)d.y * r->e1.x;
	r->e2 = unit64(c[0], c[1], c[2]);
	for (k = 0; k < 3; k++) {
		int32_t dk = k == 0 ? d.x : k == 1 ? d.y : d.z;
		r->inv[k] = (dk >= 32768 || dk <= -32768) ? ((int64_t)1 << 46) / dk : 0;
	}
	r->tmin = tmin;
	r->tmax = tmax;
}

/* Entry distance of the ray into box [lo, hi] (padded), or -1 for a miss or one
** beyond `far`. */
static int64_t box_enter(const rray *r, pl_vec3 lo, pl_vec3 hi, int64_t far)
{
	int64_t t0 = r->tmin, t1 = far;
	int k;
	for (k = 0; k < 3; k++) {
		int64_t o = k == 0 ? r->o.x : k == 1 ? r->o.y : r->o.z;
		int64_t l = (k == 0 ? lo.x : k == 1 ? lo.y : lo.z) - (int64_t)16 - o;
		int64_t h = (k == 0 ? hi.x : k == 1 ? hi.y : hi.z) + (int64_t)16 - o;
		int32_t dk = k == 0 ? r->d.x : k == 1 ? r->d.y : r->d.z;
		if (!dk) {
			if (l > 0 || h < 0)
				return -1;
			continue;
		}
		{
			/* distances to the two slab planes, Q16 (|l| < 2^33): by the ray's
			** reciprocal where both factors stay below 2^31, else divided */
			int64_t ta, tb, lo_t, hi_t;
			if (r->inv[k] && l > -((int64_t)1 << 31) && l < ((int64_t)1 << 31) &&
			    h > -((int64_t)1 << 31) && h < ((int64_t)1 << 31)) {
				ta = pl_asr64(l * r->inv[k], 16);
				tb = pl_asr64(h * r->inv[k], 16);
			} else {
				ta = pl_div64_round(l * ((int64_t)1 << 30), dk, NULL);
				tb = pl_div64_round(h * ((int64_t)1 << 30), dk, NULL);
			}
			lo_t = ta < tb ? ta : tb;
			hi_t = ta < tb ? tb : ta;
			lo_t -= 4;
			hi_t += 4;
			if (lo_t > t0)
				t0 = lo_t;
			if (hi_t < t1)
				t1 = hi_t;
			if (t0 > t1)
				return -1;
		}
	}
	return t0;
}

/* ---- polygons ---- */

/* d . (A x B) for the edge from a to b seen from o, endpoints taken in their fixed
** order (the sign flips for the other order), scaled to keep 64 bits. */
static int64_t edge_fn(const rray *r, pl_vec3 a, pl_vec3 b)
{
	int flip = vec_less(b, a);
	pl_vec3 p = flip ? b : a, q = flip ? a : b;
	int64_t A[3], B[3], c[3], m = 0, v;
	unsigned k, s;
	A[0] = (int64_t)p.x - r->o.x; A[1] = (int64_t)p.y - r->o.y; A[2] = (int64_t)p.z - r->o.z;
	B[0] = (int64_t)q.x - r->o.x; B[1] = (int64_t)q.y - r->o.y; B[2] = (int64_t)q.z - r->o.z;
	for (k = 0; k < 3; k++) {
		if (abs64(A[k]) > m) m = abs64(A[k]);
		if (abs64(B[k]) > m) m = abs64(B[k]);
	}
	s = bitlen64((uint64_t)m);
	if (s > 30)
		for (k = 0; k < 3; k++) {
			A[k] = pl_asr64(A[k], s - 30);
			B[k] = pl_asr64(B[k], s - 30);
		}
	c[0] = A[1] * B[2] - A[2] * B[1];
	c[1] = A[2] * B[0] - A[0] * B[2];
	c[2] = A[0] * B[1] - A[1] * B[0];
	m = 0;
	for (k = 0; k < 3; k++)
		if (abs64(c[k]) > m)
			m = abs64(c[k]);
	s = bitlen64((uint64_t)m);
	if (s > 31)
		for (k = 0; k < 3; k++)
			c[k] = pl_asr64(c[k], s - 31);
	v = (int64_t)r->d.x * c[0] + (int64_t)r->d.y * c[1] + (int64_t)r->d.z * c[2];
	/* exactly on the edge: it belongs to the face that runs it in the fixed order */
	if (v == 0)
		v = 1;
	return flip ? -v : v;
}

static void face_hit(const rt *x, const rray *r, uint32_t o, uint32_t f, rhit *best)
{
	const pl_mesh *m = x->fr->scene->obj[o].mesh;
	uint32_t a = m->face_start[f], b = m->face_start[f + 1], k;
	pl_nvec3 n = x->fnrm[o][f];
	pl_vec3 v0 = m->pos[m->vidx[a]];
	int64_t nd = pl_rshr64((int64_t)n.x * r->d.x + (int64_t)n.y * r->d.y + (int64_t)n.z * r->d.z, 30);
	int64_t num, t;
	int sign = 0;
	if (nd == 0 || b - a < 3)
		return;
	num = (int64_t)n.x * ((int64_t)v0.x - r->o.x) + (int64_t)n.y * ((int64_t)v0.y - r->o.y) +
	      (int64_t)n.z * ((int64_t)v0.z - r->o.z);                       /* Q46 */
	t = pl_div64_round(num, nd, NULL);                                     /* Q16 */
	if (t <= r->tmin || t >= best->t)
		return;
	for (k = a; k < b; k++) {
		uint32_t k1 = k + 1 < b ? k + 1 : a;
		int64_t e = edge_fn(r, m->pos[m->vidx[k]], m->pos[m->vidx[k1]]);
		int s = e > 0 ? 1 : -1;
		if (!sign)
			sign = s;
		else if (s != sign)
			return;
	}
	best->t = t;
	best->id = x->fr->scene->obj[o].id_base + 1 + f;
	best->obj = o;
	best->idx = f;
	best->s = best->tt = 0;
}

/* ---- patches ---- */

/* the net of a piece is one-to-one onto (u, v): all s- x t-differences of one sign */
static int one_to_one(const pl_patch *q)
{
	int i, j, k, l, pos = 0, neg = 0;
	for (i = 0; i < 3; i++)
		for (j = 0; j < 4; j++) {
			int64_t su = (int64_t)q->b[i + 1][j].x - q->b[i][j].x;
			int64_t sv = (int64_t)q->b[i + 1][j].y - q->b[i][j].y;
			for (k = 0; k < 4; k++)
				for (l = 0; l < 3; l++) {
					int64_t tu = (int64_t)q->b[k][l + 1].x - q->b[k][l].x;
					int64_t tv = (int64_t)q->b[k][l + 1].y - q->b[k][l].y;
					int64_t c = su * tv - sv * tu;
					pos += c > 0;
					neg += c < 0;
					if (pos && neg)
						return 0;
				}
		}
	return pos + neg > 0;
}

/* Newton on (u, v)(s, t) = 0 from (*s, *t), staying within [lo, hi]^2 (the
** piece widened by its size: a root of this piece is near); the root's distance
** in *th. */
static int newton(const pl_patch *p, const rray *r, pl_q30 *ps, pl_q30 *pt, int64_t *th,
                  pl_q30 slo, pl_q30 shi, pl_q30 tlo, pl_q30 thi)
{
	pl_q30 s = *ps, t = *pt;
	int it;
	for (it = 0; it < 8; it++) {
		pl_patch_point q;
		int64_t dq[3], f0, f1, j00, j01, j10, j11, det, ns, nt;
		pl_patch_eval(p, s, t, 1, &q);
		dq[0] = (int64_t)q.d[0][0].x - r->o.x;
		dq[1] = (int64_t)q.d[0][0].y - r->o.y;
		dq[2] = (int64_t)q.d[0][0].z - r->o.z;
		f0 = dot_q30(r->e1, dq[0], dq[1], dq[2]);
		f1 = dot_q30(r->e2, dq[0], dq[1], dq[2]);
		if (abs64(f0) <= RT_NEWTON_TOL && abs64(f1) <= RT_NEWTON_TOL) {
			*ps = s;
			*pt = t;
			*th = dot_q30(r->d, dq[0], dq[1], dq[2]);
			return 1;
		}
		j00 = dot_q30(r->e1, q.d[1][0].x, q.d[1][0].y, q.d[1][0].z);
		j01 = dot_q30(r->e1, q.d[0][1].x, q.d[0][1].y, q.d[0][1].z);
		j10 = dot_q30(r->e2, q.d[1][0].x, q.d[1][0].y, q.d[1][0].z);
		j11 = dot_q30(r->e2, q.d[0][1].x, q.d[0][1].y, q.d[0][1].z);
		if (abs64(f0) > ((int64_t)1 << 30) || abs64(f1) > ((int64_t)1 << 30) ||
		    abs64(j00) > ((int64_t)1 << 30) || abs64(j01) > ((int64_t)1 << 30) ||
		    abs64(j10) > ((int64_t)1 << 30) || abs64(j11) > ((int64_t)1 << 30))
			return 0;
		det = j00 * j11 - j01 * j10;
		ns = f1 * j01 - f0 * j11;
		nt = f0 * j10 - f1 * j00;
		if (det == 0)
			return 0;
		s += ratio_q30(ns, det, PL_Q30_ONE / 4);
		t += ratio_q30(nt, det, PL_Q30_ONE / 4);
		if (s < slo || s > shi || t < tlo || t > thi)
			return 0;
		s = s < 0 ? 0 : s > PL_Q30_ONE ? PL_Q30_ONE : s;
		t = t < 0 ? 0 : t > PL_Q30_ONE ? PL_Q30_ONE : t;
	}
	return 0;
}

static void patch_hit(const rt *x, const rray *r, uint32_t o, uint32_t idx, uint32_t sub,
                      rhit *best)
{
	const pl_patch *p = &x->fr->scene->obj[o].patches->patch[idx];
	const rsub *sb = &x->sub[sub];
	rpiece *st = x->stack;
	int sp = 1, i, j;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			int64_t dq[3];
			dq[0] = (int64_t)sb->q.b[i][j].x - r->o.x;
			dq[1] = (int64_t)sb->q.b[i][j].y - r->o.y;
			dq[2] = (int64_t)sb->q.b[i][j].z - r->o.z;
			st[0].q.b[i][j] = pl_vec3_make(pl_sat32(dot_q30(r->e1, dq[0], dq[1], dq[2]), NULL),
			                               pl_sat32(dot_q30(r->e2, dq[0], dq[1], dq[2]), NULL),
			                               pl_sat32(dot_q30(r->d, dq[0], dq[1], dq[2]), NULL));
		}
	st[0].s0 = sb->s0;
	st[0].t0 = sb->t0;
	st[0].level = PL_RT_PATCH_LEVEL;
	while (sp > 0) {
		rpiece *pc = &st[--sp];
		int64_t umin = INT64_MAX, umax = INT64_MIN, vmin = INT64_MAX, vmax = INT64_MIN;
		int64_t wmin = INT64_MAX, wmax = INT64_MIN, pad = 8 + 2 * (int64_t)pc->level;
		pl_q30 h = (pl_q30)(PL_Q30_ONE >> pc->level);
		int k, done = 0;
		for (k = 0; k < 16; k++) {
			pl_vec3 c = pc->q.b[k / 4][k % 4];
			if (c.x < umin) umin = c.x;
			if (c.x > umax) umax = c.x;
			if (c.y < vmin) vmin = c.y;
			if (c.y > vmax) vmax = c.y;
			if (c.z < wmin) wmin = c.z;
			if (c.z > wmax) wmax = c.z;
		}
		if (umin > pad || umax < -pad || vmin > pad || vmax < -pad ||
		    wmax < r->tmin - pad || wmin > best->t + pad)
			continue;
		if (pc->level >= RT_NEWTON_ANY || (pc->level >= RT_MIN_LEVEL && one_to_one(&pc->q))) {
			pl_q30 s = pc->s0 + h / 2, t = pc->t0 + h / 2;
			int64_t th;
			if (newton(p, r, &s, &t, &th, pc->s0 - h - PL_Q30_ONE / 64,
			           pc->s0 + 2 * h + PL_Q30_ONE / 64, pc->t0 - h - PL_Q30_ONE / 64,
			           pc->t0 + 2 * h + PL_Q30_ONE / 64)) {
				if (th > r->tmin && th < best->t) {
					best->t = th;
					best->id = x->fr->scene->obj[o].id_base + 1 + idx;
					best->obj = o;
					best->idx = idx;
					best->s = s;
					best->tt = t;
				}
				done = s >= pc->s0 - h / 2 && s <= pc->s0 + h + h / 2 &&
				       t >= pc->t0 - h / 2 && t <= pc->t0 + h + h / 2;
			}
			if (!done && pc->level >= RT_MAX_LEVEL) {
				/* the subdivision limit: the hull still holds the ray */
				int64_t tc = (wmin + wmax) / 2;
				if (tc > r->tmin && tc < best->t) {
					best->t = tc;
					best->id = x->fr->scene->obj[o].id_base + 1 + idx;
					best->obj = o;
					best->idx = idx;
					best->s = pc->s0 + h / 2;
					best->tt = pc->t0 + h / 2;
				}
				done = 1;
			}
			if (done)
				continue;
		}
		{
			rpiece q = *pc;
			pl_patch part[4];
			int64_t wk[4];
			int order[4], a, b;
			pl_q30 hh = h / 2;
			fast_split4(&q.q, part);
			for (k = 0; k < 4; k++) {
				int64_t m = INT64_MAX;
				for (a = 0; a < 16; a++)
					if (part[k].b[a / 4][a % 4].z < m)
						m = part[k].b[a / 4][a % 4].z;
				wk[k] = m;
				order[k] = k;
			}
			/* the nearest piece last on the stack, so it is looked at first */
			for (a = 1; a < 4; a++)
				for (b = a; b > 0 && wk[order[b - 1]] < wk[order[b]]; b--) {
					int tmp = order[b];
					order[b] = order[b - 1];
					order[b - 1] = tmp;
				}
			for (a = 0; a < 4 && sp < RT_STACK; a++) {
				rpiece *np = &st[sp++];
				k = order[a];
				np->q = part[k];
				np->s0 = q.s0 + ((k & 1) ? hh : 0);
				np->t0 = q.t0 + ((k & 2) ? hh : 0);
				np->level = (uint8_t)(q.level + 1);
			}
		}
	}
}

/* ---- the hierarchy ---- */

static void item_hit(const rt *x, const rray *r, const ritem *it, rhit *best)
{
	if (x->fr->scene->obj[it->obj].mesh)
		face_hit(x, r, it->obj, it->idx, best);
	else
		patch_hit(x, r, it->obj, it->idx, it->sub, best);
}

/* Nearest hit of the ray (best->t starts at r->tmax); with `any`, the first
** one found. */
static void search(rt *x, const rray *r, rhit *best, int any)
{
	/* nodes to visit with their entry distance (tested once, when their parent
	** is opened; skipped when a nearer hit has been found since) */
	uint32_t stack[64];
	int64_t enter[64];
	int sp = 0;
	best->t = r->tmax;
	best->id = 0;
	x->rays++;
	if (!x->nnode || box_enter(r, x->node[0].lo, x->node[0].hi, best->t) < 0)
		return;
	stack[sp] = 0;
	enter[sp++] = 0;
	while (sp > 0) {
		const rnode *nd;
		--sp;
		if (enter[sp] > best->t)
			continue;
		nd = &x->node[stack[sp]];
		if (nd->n) {
			uint32_t k;
			for (k = 0; k < nd->n; k++)
				item_hit(x, r, &x->item[nd->a + k], best);
			if (any && best->id)
				return;
		} else {
			uint32_t l = (uint32_t)(nd - x->node) + 1, rr = nd->a;
			int64_t tl = box_enter(r, x->node[l].lo, x->node[l].hi, best->t);
			int64_t tr = box_enter(r, x->node[rr].lo, x->node[rr].hi, best->t);
			if (sp > 61)
				continue;     /* cannot happen: the tree is at most 2 log2(n) + 2 deep */
			if (tl >= 0 && tr >= 0) {
				int near_l = tl <= tr;
				stack[sp] = near_l ? rr : l;   /* the nearer one on top */
				enter[sp++] = near_l ? tr : tl;
				stack[sp] = near_l ? l : rr;
				enter[sp++] = near_l ? tl : tr;
			} else if (tl >= 0) {
				stack[sp] = l;
				enter[sp++] = tl;
			} else if (tr >= 0) {
				stack[sp] = rr;
				enter[sp++] = tr;
			}
		}
	}
}

static void nearest(rt *x, const rray *r, rhit *best)
{
	search(x, r, best, 0);
}

static int64_t item_key(const ritem *it, int axis)
{
	return axis == 0 ? (int64_t)it->lo.x + it->hi.x : axis == 1 ? (int64_t)it->lo.y + it->hi.y
	                                                            : (int64_t)it->lo.z + it->hi.z;
}

/* Puts the k-th smallest (by centre on axis) at item[k] (quickselect). */
static void select_k(ritem *item, uint32_t n, uint32_t k, int axis)
{
	uint32_t lo = 0, hi = n - 1;
	while (lo < hi) {
		int64_t pv = item_key(&item[lo + (hi - lo) / 2], axis);
		uint32_t i = lo, j = hi;
		while (i <= j) {
			while (item_key(&item[i], axis) < pv) i++;
			while (item_key(&item[j], axis) > pv) j--;
			if (i <= j) {
				ritem t = item[i];
				item[i] = item[j];
				item[j] = t;
				i++;
				if (j == 0)
					break;
				j--;
			}
		}
		if (k <= j)
			hi = j;
		else if (k >= i)
			lo = i;
		else
			break;
	}
}

static void grow(pl_vec3 *lo, pl_vec3 *hi, pl_vec3 a, pl_vec3 b)
{
	if (a.x < lo->x) lo->x = a.x;
	if (a.y < lo->y) lo->y = a.y;
	if (a.z < lo->z) lo->z = a.z;
	if (b.x > hi->x) hi->x = b.x;
	if (b.y > hi->y) hi->y = b.y;
	if (b.z > hi->z) hi->z = b.z;
}

/* Builds the tree over item[0 .. n) into node[] (at most 2 n - 1 nodes). */
static void build(rt *x)
{
	struct { uint32_t node, first, n; } todo[64];
	int sp = 0;
	x->nnode = x->nitem ? 2 * x->nitem - 1 : 0;
	if (!x->nitem)
		return;
	todo[sp].node = 0;
	todo[sp].first = 0;
	todo[sp++].n = x->nitem;
	while (sp > 0) {
		uint32_t ni = todo[--sp].node, first = todo[sp].first, n = todo[sp].n, k;
		rnode *nd = &x->node[ni];
		pl_vec3 lo = x->item[first].lo, hi = x->item[first].hi;
		for (k = 1; k < n; k++)
			grow(&lo, &hi, x->item[first + k].lo, x->item[first + k].hi);
		nd->lo = lo;
		nd->hi = hi;
		if (n == 1) {
			nd->a = first;
			nd->n = 1;
			continue;
		}
		{
			int64_t ex = (int64_t)hi.x - lo.x, ey = (int64_t)hi.y - lo.y, ez = (int64_t)hi.z - lo.z;
			int axis = ex >= ey && ex >= ez ? 0 : ey >= ez ? 1 : 2;
			uint32_t h = n / 2;
			select_k(x->item + first, n, h, axis);
			/* one item a leaf: a subtree of m items has 2 m - 1 nodes, so the left
			** child is ni + 1 and the right one follows the left subtree; halving
			** keeps the tree (and this stack) at most 2 log2(n) + 2 deep */
			nd->n = 0;
			nd->a = ni + 1 + (2 * h - 1);
			todo[sp].node = nd->a;
			todo[sp].first = first + h;
			todo[sp++].n = n - h;
			todo[sp].node = ni + 1;
			todo[sp].first = first;
			todo[sp++].n = h;
		}
	}
}

/* ---- shading ---- */

static const pl_material *mat_of(const rt *x, uint32_t o, uint32_t idx)
{
	const pl_object *ob = &x->fr->scene->obj[o];
	uint16_t m;
	if (ob->mesh)
		m = ob->mesh->face_mat ? ob->mesh->face_mat[idx] : ob->mesh->mat;
	else
		m = ob->patches->patch_mat ? ob->patches->patch_mat[idx] : ob->patches->mat;
	return &x->fr->scene->mat[m < x->fr->scene->nmat ? m : 0];
}

/* The corner normal k of mesh object o. */
static pl_nvec3 corner_normal(const rt *x, uint32_t o, uint32_t k)
{
	const pl_mesh *m = x->fr->scene->obj[o].mesh;
	return x->smooth[o] == 1 ? m->nrm[m->nidx[k]] : x->cnrm[o][k];
}

/* The corner normals of face f interpolated at point p (on the face): the
** barycentric weights within the fan triangle (v0, vk, vk+1) p is most inside,
** from areas projected on the face normal nf. */
static pl_nvec3 smooth_normal(const rt *x, uint32_t o, uint32_t f, pl_vec3 p, pl_nvec3 nf)
{
	const pl_mesh *m = x->fr->scene->obj[o].mesh;
	uint32_t a = m->face_start[f], b = m->face_start[f + 1], k, best_k = a + 1;
	int64_t bw[3] = { 1, 0, 0 }, best = INT64_MIN;
	pl_vec3 v0 = m->pos[m->vidx[a]];
	for (k = a + 1; k + 1 < b; k++) {
		pl_vec3 v[3];
		int64_t w[3], mn;
		int i;
		v[0] = v0;
		v[1] = m->pos[m->vidx[k]];
		v[2] = m->pos[m->vidx[k + 1]];
		for (i = 0; i < 3; i++) {
			/* twice the area of (p, v[i+1], v[i+2]) along nf */
			pl_vec3 e1 = pl_vec3_sub(v[(i + 1) % 3], p), e2 = pl_vec3_sub(v[(i + 2) % 3], p);
			int64_t c[3];
			pl_vec3_cross64(e1, e2, c);
			w[i] = pl_rshr64(nf.x * pl_asr64(c[0], 14) + nf.y * pl_asr64(c[1], 14) +
			                 nf.z * pl_asr64(c[2], 14), 30);
		}
		mn = w[0] < w[1] ? (w[0] < w[2] ? w[0] : w[2]) : (w[1] < w[2] ? w[1] : w[2]);
		if (mn > best) {
			best = mn;
			best_k = k;
			bw[0] = w[0];
			bw[1] = w[1];
			bw[2] = w[2];
		}
	}
	{
		pl_nvec3 n[3];
		int64_t s[3] = { 0, 0, 0 }, mx = 0;
		unsigned sh = 0;
		int i;
		n[0] = corner_normal(x, o, a);
		n[1] = corner_normal(x, o, best_k);
		n[2] = corner_normal(x, o, best_k + 1);
		for (i = 0; i < 3; i++) {
			if (bw[i] < 0)
				bw[i] = 0;     /* just outside by rounding: the nearest edge */
			if (bw[i] > mx)
				mx = bw[i];
		}
		while ((mx >> sh) >= ((int64_t)1 << 30))
			sh++;
		for (i = 0; i < 3; i++) {
			int64_t wi = bw[i] >> sh;
			s[0] += wi * n[i].x;
			s[1] += wi * n[i].y;
			s[2] += wi * n[i].z;
		}
		{
			pl_q30 u[3];
			if (pl_normalize64_q30(s[0], s[1], s[2], u))
				return nf;
			return (pl_nvec3){ u[0], u[1], u[2] };
		}
	}
}

/* The hit's point (working space) and unit normal (working space, either side). */
static void hit_geometry(const rt *x, const rray *r, const rhit *h, pl_vec3 *p, pl_nvec3 *n)
{
	const pl_object *ob = &x->fr->scene->obj[h->obj];
	*p = pl_vec3_make(pl_sat32(r->o.x + pl_rshr64(h->t * r->d.x, 30), NULL),
	                  pl_sat32(r->o.y + pl_rshr64(h->t * r->d.y, 30), NULL),
	                  pl_sat32(r->o.z + pl_rshr64(h->t * r->d.z, 30), NULL));
	if (ob->mesh) {
		*n = x->fnrm[h->obj][h->idx];
		if (x->smooth[h->obj])
			*n = smooth_normal(x, h->obj, h->idx, *p, *n);
	} else if (pl_patch_normal(&ob->patches->patch[h->idx], h->s, h->tt, n)) {
		*n = (pl_nvec3){ -r->d.x, -r->d.y, -r->d.z };
	}
}

static pl_vec3 offset(pl_vec3 p, pl_nvec3 n, int32_t eps)
{
	return pl_vec3_make(pl_sat32(p.x + pl_rshr64((int64_t)n.x * eps, 30), NULL),
	                    pl_sat32(p.y + pl_rshr64((int64_t)n.y * eps, 30), NULL),
	                    pl_sat32(p.z + pl_rshr64((int64_t)n.z * eps, 30), NULL));
}

/* Visibility of light i from p (working space) on the side of facing normal n. */
static pl_q30 light_vis(rt *x, unsigned i, pl_vec3 p, pl_nvec3 n)
{
	const pl_shader *sh = &x->fr->shader;
	pl_nvec3 l;
	int64_t dist = INT64_MAX / 4, vis = PL_Q30_ONE;
	pl_vec3 o;
	int layer;
	if (sh->kind[i] == PL_LIGHT_DIR) {
		l = x->ldir[i];
	} else {
		pl_vec3 d = pl_vec3_sub(x->lpos[i], p);
		if (pl_vec3_unit(d, &l))
			return PL_Q30_ONE;
		dist = (int64_t)pl_isqrt64((uint64_t)pl_vec3_dot64(d, d));
	}
	if ((int64_t)n.x * l.x + (int64_t)n.y * l.y + (int64_t)n.z * l.z <= 0)
		return 0;             /* the light is behind the surface: no terms anyway */
	o = offset(p, n, RT_EPS);
	for (layer = 0; layer < RT_SHADOW_LAYERS; layer++) {
		rray r;
		rhit h;
		const pl_material *m;
		ray_init(&r, o, l, 0, dist);
		search(x, &r, &h, x->opaque);
		if (!h.id)
			return (pl_q30)vis;
		m = mat_of(x, h.obj, h.idx);
		vis = (vis * m->transmit) >> 30;
		if (vis < RT_MIN_WEIGHT)
			return 0;
		/* on through the transmitting surface */
		o = offset(pl_vec3_make(pl_sat32(o.x + pl_rshr64(h.t * l.x, 30), NULL),
		                        pl_sat32(o.y + pl_rshr64(h.t * l.y, 30), NULL),
		                        pl_sat32(o.z + pl_rshr64(h.t * l.z, 30), NULL)), l, RT_EPS);
		if (dist != INT64_MAX / 4)
			dist -= h.t + RT_EPS;
		if (dist <= 0)
			return (pl_q30)vis;
	}
	return (pl_q30)vis;
}

/* Traces ray r: its colour (Q15 per channel, may exceed 1 before clamping) into
** out; depth levels of secondary rays remain. The primary hit goes to *first. */
static void trace(rt *x, const rray *r, unsigned depth, int inside, int64_t weight,
                  int64_t out[3], rhit *first)
{
	const pl_frame *fr = x->fr;
	rhit h;
	pl_vec3 p, pe;
	pl_nvec3 n, ne, ve;
	const pl_material *m;
	pl_c15 loc[3];
	pl_q30 vis[PL_MAX_LIGHTS];
	int64_t nd, kt, kr, cosi;
	unsigned i;
	int c;
	nearest(x, r, &h);
	if (first)
		*first = h;
	if (!h.id) {
		for (c = 0; c < 3; c++)
			out[c] = fr->opts->background[c];
		return;
	}
	m = mat_of(x, h.obj, h.idx);
	hit_geometry(x, r, &h, &p, &n);
	/* turn the normal towards the ray's origin */
	nd = (int64_t)n.x * r->d.x + (int64_t)n.y * r->d.y + (int64_t)n.z * r->d.z;
	if (nd > 0) {
		n = (pl_nvec3){ -n.x, -n.y, -n.z };
		nd = -nd;
	}
	cosi = pl_asr64(-nd, 30);                 /* c = -N . D, Q30 */
	for (i = 0; i < fr->shader.n; i++)
		vis[i] = x->shadows ? light_vis(x, i, p, n) : PL_Q30_ONE;
	ne = pl_camera_dir_to_eye(&fr->cam, n);
	ve = pl_camera_dir_to_eye(&fr->cam, (pl_nvec3){ -r->d.x, -r->d.y, -r->d.z });
	if (pl_camera_to_eye(&fr->cam, p, &pe))
		pe = pl_vec3_make(0, 0, 0);
	pl_shade_point_lit(&fr->shader, m, ne, ve, pe, vis, loc);
	kt = m->transmit;
	kr = m->reflect;
	for (c = 0; c < 3; c++)
		out[c] = (loc[c] * (PL_Q30_ONE - kt)) >> 30;
	if (depth == 0)
		return;
	{
		/* R = D - 2 (N . D) N */
		int64_t two = 2 * pl_asr64(nd, 30);
		pl_nvec3 rd = unit64((int64_t)r->d.x - pl_rshr64(two * n.x, 30),
		                     (int64_t)r->d.y - pl_rshr64(two * n.y, 30),
		                     (int64_t)r->d.z - pl_rshr64(two * n.z, 30));
		int64_t wr = kr, wt = 0;
		pl_nvec3 td = rd;
		int tir = 0;
		if (kt > 0) {
			/* Snell: eta = n1 / n2, k = 1 - eta^2 (1 - c^2) */
			int64_t ior = m->ior > PL_Q16_ONE ? m->ior : PL_Q16_ONE;          /* <= 2^20 */
			int64_t eta = inside ? ior * ((int64_t)1 << 14) : ((int64_t)1 << 46) / ior; /* Q30 */
			int64_t e15 = pl_asr64(eta, 15), eta2 = e15 * e15;                 /* Q30, < 2^40 */
			int64_t s2 = PL_Q30_ONE - pl_asr64(cosi * cosi, 30);              /* sin^2 i */
			int64_t k = PL_Q30_ONE - pl_asr64(pl_asr64(eta2, 8) * pl_asr64(s2, 8), 14);
			if (k < 0) {
				tir = 1;              /* total internal reflection */
			} else {
				int64_t sk = (int64_t)pl_isqrt64((uint64_t)k << 30);          /* Q30 */
				int64_t e4 = pl_asr64(eta, 4);                                  /* < 2^31 */
				int64_t f = pl_asr64(e4 * cosi, 26) - sk;
				td = unit64(pl_asr64(e4 * r->d.x, 26) + pl_asr64(f * n.x, 30),
				            pl_asr64(e4 * r->d.y, 26) + pl_asr64(f * n.y, 30),
				            pl_asr64(e4 * r->d.z, 26) + pl_asr64(f * n.z, 30));
			}
			if (tir)
				wr += kt;
			else
				wt = kt;
		}
		if (wr > 0 && ((weight * wr) >> 30) >= RT_MIN_WEIGHT) {
			rray rr;
			int64_t sub[3];
			ray_init(&rr, offset(p, n, RT_EPS), rd, 0, INT64_MAX / 4);
			trace(x, &rr, depth - 1, inside, (weight * wr) >> 30, sub, NULL);
			for (c = 0; c < 3; c++)
				out[c] += (sub[c] * wr) >> 30;
		}
		if (wt > 0 && ((weight * wt) >> 30) >= RT_MIN_WEIGHT) {
			rray rr;
			int64_t sub[3];
			pl_nvec3 back = { -n.x, -n.y, -n.z };
			ray_init(&rr, offset(p, back, RT_EPS), td, 0, INT64_MAX / 4);
			trace(x, &rr, depth - 1, !inside, (weight * wt) >> 30, sub, NULL);
			for (c = 0; c < 3; c++)
				out[c] += (sub[c] * wt) >> 30;
		}
	}
}

/* ---- the method ---- */

/* Leaves of the hierarchy: mesh faces and patch pieces. */
static uint32_t items_of(const pl_scene *sc)
{
	uint32_t k, n = 0;
	for (k = 0; k < sc->nobj; k++)
		n += sc->obj[k].mesh ? sc->obj[k].mesh->nface
		                     : sc->obj[k].patches->n << (2 * PL_RT_PATCH_LEVEL);
	return n;
}

static int rt_setup(rt *x, pl_frame *fr)
{
	const pl_scene *sc = fr->scene;
	uint32_t k, f, n = 0, ns = 0;
	unsigned i;
	memset(x, 0, sizeof *x);
	x->fr = fr;
	x->shadows = fr->opts->shadows != NULL;
	x->depth = fr->opts->depth;
	for (i = 0; i < fr->shader.n; i++) {
		if (fr->shader.kind[i] == PL_LIGHT_DIR)
			x->ldir[i] = pl_camera_dir_from_eye(&fr->cam, fr->shader.dir[i]);
		else
			x->lpos[i] = pl_camera_from_eye(&fr->cam, fr->shader.pos[i]);
	}
	x->nitem = items_of(sc);
	x->opaque = 1;
	x->sub = pl_arena_array(fr->arena, x->nitem ? x->nitem : 1, sizeof *x->sub);
	x->item = pl_arena_array(fr->arena, x->nitem ? x->nitem : 1, sizeof *x->item);
	x->node = pl_arena_array(fr->arena, x->nitem ? 2 * (size_t)x->nitem : 1, sizeof *x->node);
	x->fnrm = pl_arena_array(fr->arena, sc->nobj ? sc->nobj : 1, sizeof *x->fnrm);
	x->cnrm = pl_arena_array(fr->arena, sc->nobj ? sc->nobj : 1, sizeof *x->cnrm);
	x->smooth = pl_arena_array(fr->arena, sc->nobj ? sc->nobj : 1, 1);
	x->stack = pl_arena_array(fr->arena, RT_STACK, sizeof *x->stack);
	if (!x->item || !x->node || !x->fnrm || !x->stack || !x->sub || !x->cnrm || !x->smooth)
		return PL_ERR_NOMEM;
	for (k = 0; k < sc->nobj; k++) {
		const pl_object *o = &sc->obj[k];
		x->fnrm[k] = NULL;
		x->cnrm[k] = NULL;
		x->smooth[k] = 0;
		if (o->mesh) {
			const pl_mesh *m = o->mesh;
			int err;
			/* normals as the other methods have them: the mesh's own, else
			** averaged within the crease angle; flat only when asked for */
			if (fr->shade_mesh != PL_SHADE_FLAT) {
				if (m->nrm && m->nidx) {
					x->smooth[k] = 1;
				} else {
					if ((err = pl_mesh_corner_normals(m, fr->opts->crease_cos, fr->arena,
					                                  &x->cnrm[k])))
						return err;
					x->smooth[k] = 2;
				}
			}
			if (!(x->fnrm[k] = pl_arena_array(fr->arena, m->nface ? m->nface : 1, sizeof(pl_nvec3))))
				return PL_ERR_NOMEM;
			for (f = 0; f < m->nface; f++) {
				ritem *it = &x->item[n++];
				uint32_t c;
				pl_mesh_face_normal(m, f, &x->fnrm[k][f]);
				it->obj = k;
				it->idx = f;
				it->lo = it->hi = m->pos[m->vidx[m->face_start[f]]];
				for (c = m->face_start[f] + 1; c < m->face_start[f + 1]; c++)
					grow(&it->lo, &it->hi, m->pos[m->vidx[c]], m->pos[m->vidx[c]]);
			}
		} else {
			for (f = 0; f < o->patches->n; f++) {
				/* 4^L pieces by repeated halving, each with its parameter origin */
				uint32_t first = ns, c, lev;
				x->sub[ns].q = o->patches->patch[f];
				x->sub[ns].s0 = x->sub[ns].t0 = 0;
				ns++;
				for (lev = 0; lev < PL_RT_PATCH_LEVEL; lev++) {
					uint32_t cnt = ns - first, e;
					pl_q30 hh = (pl_q30)(PL_Q30_ONE >> (lev + 1));
					for (e = cnt; e-- > 0;) {
						rsub par = x->sub[first + e];
						pl_patch part[4];
						int q;
						pl_patch_split4(&par.q, part);
						for (q = 0; q < 4; q++) {
							rsub *d = &x->sub[first + 4 * e + (uint32_t)q];
							d->q = part[q];
							d->s0 = par.s0 + ((q & 1) ? hh : 0);
							d->t0 = par.t0 + ((q & 2) ? hh : 0);
						}
					}
					ns = first + 4 * cnt;
				}
				for (c = first; c < ns; c++) {
					ritem *it = &x->item[n++];
					it->obj = k;
					it->idx = f;
					it->sub = c;
					pl_patch_bounds(&x->sub[c].q, &it->lo, &it->hi);
				}
			}
		}
		for (f = 0; f < (o->mesh ? o->mesh->nface : 0); f++)
			x->opaque &= mat_of(x, k, f)->transmit == 0;
		if (o->patches)
			for (f = 0; f < o->patches->n; f++)
				x->opaque &= mat_of(x, k, f)->transmit == 0;
	}
	x->nitem = n;
	build(x);
	return 0;
}

/* The eye ray through image point (ix, iy) (Q16 pixels): eye space
** ((ix - cx) / F, -(iy - cy) / F, -1), then into working space; *cw is its
** direction's cosine with the view axis (w per unit of distance, Q30). */
static void eye_ray(const pl_camera *cam, pl_q16 ix, pl_q16 iy, rray *r, pl_nvec3 *de,
                    int64_t *cw)
{
	pl_nvec3 d;
	*de = unit64((int64_t)ix - cam->cx, (int64_t)cam->cy - iy, -(int64_t)cam->focal);
	d = pl_camera_dir_from_eye(cam, *de);
	*cw = -(int64_t)de->z;
	if (*cw < 1)
		*cw = 1;   /* (a view axis cosine below 2^-30: absurd focal lengths) */
	d = unit64(d.x, d.y, d.z);
	ray_init(r, cam->eye, d, ((int64_t)cam->znear << 30) / *cw, ((int64_t)cam->zfar << 30) / *cw);
}

static uint32_t gcd32(uint32_t a, uint32_t b)
{
	while (b) {
		uint32_t t = a % b;
		a = b;
		b = t;
	}
	return a;
}

static int raytrace_render(pl_frame *fr)
{
	rt x;
	size_t w = (size_t)fr->width;
	pl_c15 *rgb;
	pl_depth *z;
	pl_q30 *nrm, *st;
	uint16_t *id;
	int32_t k;
	uint32_t N = fr->opts->aa > 1 ? fr->opts->aa : 1, g, smp;
	int err;
	const pl_camera *cam = &fr->cam;
	if ((err = rt_setup(&x, fr)))
		return err;
	rgb = pl_arena_array(fr->arena, 3 * w, sizeof *rgb);
	z = pl_arena_array(fr->arena, w, sizeof *z);
	nrm = pl_arena_array(fr->arena, 3 * w, sizeof *nrm);
	id = pl_arena_array(fr->arena, w, sizeof *id);
	st = pl_arena_array(fr->arena, 2 * w, sizeof *st);
	if (!rgb || !z || !nrm || !id || !st)
		return PL_ERR_NOMEM;
	/* antialiasing: N samples a pixel on the N-rooks pattern the buffer methods
	** use (x offsets (s + 1/2) / N, y offsets ((g s mod N) + 1/2) / N), their
	** colours averaged; ids, normals and depth from the ray through the centre */
	for (g = (N * 618 + 500) / 1000; g > 1 && gcd32(g, N) != 1; g--)
		;
	if (g < 1)
		g = 1;
	for (k = 0; k < fr->height; k++) {
		int32_t y = pl_frame_row(fr, k), xx, x0;
		pl_line_begin(fr, y);
		for (xx = 0; xx < fr->width; xx++) {
			pl_q16 ix = xx * PL_Q16_ONE + PL_Q16_ONE / 2, iy = y * PL_Q16_ONE + PL_Q16_ONE / 2;
			pl_nvec3 de;
			int64_t cw, out[3], sum[3] = { 0, 0, 0 };
			rray r;
			rhit h;
			int c;
			eye_ray(cam, ix, iy, &r, &de, &cw);
			trace(&x, &r, N > 1 ? 0 : x.depth, 0, PL_Q30_ONE, out, &h);
			if (N > 1) {
				/* the centre ray gave the primary hit; the samples give the colour */
				for (smp = 0; smp < N; smp++) {
					pl_q16 ox = (pl_q16)(((2 * (int64_t)smp + 1) * (PL_Q16_ONE / 2)) / N) - PL_Q16_ONE / 2;
					pl_q16 oy = (pl_q16)(((2 * (int64_t)((g * smp) % N) + 1) * (PL_Q16_ONE / 2)) / N) -
					            PL_Q16_ONE / 2;
					rray rs;
					pl_nvec3 ds;
					int64_t cs, o2[3];
					rhit hs;
					eye_ray(cam, ix + ox, iy + oy, &rs, &ds, &cs);
					trace(&x, &rs, x.depth, 0, PL_Q30_ONE, o2, &hs);
					for (c = 0; c < 3; c++)
						sum[c] += o2[c] < 0 ? 0 : o2[c] > PL_C_ONE ? PL_C_ONE : o2[c];
					if (!h.id && hs.id) {
						/* the centre missed: the pixel shows the first sample's hit */
						h = hs;
						r = rs;
						de = ds;
						cw = cs;
					}
				}
				for (c = 0; c < 3; c++)
					out[c] = (sum[c] + N / 2) / N;
			}
			id[xx] = (uint16_t)h.id;
			for (c = 0; c < 3; c++)
				rgb[3 * xx + c] = (pl_c15)(out[c] < 0 ? 0 : out[c] > PL_C_ONE ? PL_C_ONE : out[c]);
			if (h.id) {
				pl_vec3 p;
				pl_nvec3 n;
				hit_geometry(&x, &r, &h, &p, &n);
				n = pl_camera_dir_to_eye(cam, n);
				if ((int64_t)n.x * de.x + (int64_t)n.y * de.y + (int64_t)n.z * de.z > 0)
					n = (pl_nvec3){ -n.x, -n.y, -n.z };
				nrm[3 * xx] = n.x;
				nrm[3 * xx + 1] = n.y;
				nrm[3 * xx + 2] = n.z;
				z[xx] = pl_camera_depth(cam, pl_sat32(pl_rshr64(h.t * cw, 30), NULL));
				st[2 * xx] = h.s;
				st[2 * xx + 1] = h.tt;
			} else {
				z[xx] = PL_DEPTH_FAR;
			}
		}
		/* one DIRECT span per run of one id */
		for (x0 = 0; x0 < fr->width;) {
			int32_t x1 = x0 + 1;
			while (x1 < fr->width && id[x1] == id[x0])
				x1++;
			if (id[x0]) {
				pl_span sp;
				memset(&sp, 0, sizeof sp);
				sp.y = y;
				sp.x0 = x0;
				sp.x1 = x1;
				sp.id = id[x0];
				sp.mat = pl_scene_material(fr->scene, id[x0]);
				sp.array = PL_SPAN_Z | PL_SPAN_RGB | PL_SPAN_NRM | PL_SPAN_ST;
				sp.sta = st + 2 * x0;
				sp.za = z + x0;
				sp.rgba = rgb + 3 * x0;
				sp.na = nrm + 3 * x0;
				pl_line_put(fr, &sp, PL_PUT_DIRECT);
			}
			x0 = x1;
		}
		if ((err = pl_line_end(fr)))
			return err;
	}
	if (fr->stats)
		fr->stats->fragments += x.rays;
	return 0;
}

static size_t raytrace_arena_bytes(const pl_frame *fr)
{
	const pl_scene *sc = fr->scene;
	size_t n = (size_t)items_of(sc) + 1, b, w = (size_t)fr->width, extra = 0;
	uint32_t k;
	b = n * (sizeof(ritem) + sizeof(rsub)) + 2 * n * sizeof(rnode) +
	    (sc->nobj + 1) * sizeof(pl_nvec3 *) +
	    RT_STACK * sizeof(rpiece) + 8 * PL_ARENA_ALIGN;
	for (k = 0; k < sc->nobj; k++)
		if (sc->obj[k].mesh) {
			const pl_mesh *m = sc->obj[k].mesh;
			size_t nc = m->face_start[m->nface], scratch;
			b += ((size_t)m->nface + 1) * sizeof(pl_nvec3) + PL_ARENA_ALIGN;
			/* corner normals kept, and pl_mesh_corner_normals()'s scratch */
			b += nc * sizeof(pl_nvec3) + PL_ARENA_ALIGN;
			scratch = m->nface * sizeof(pl_nvec3) + ((size_t)m->npos + 1) * sizeof(uint32_t) +
			          nc * sizeof(uint32_t) + 3 * PL_ARENA_ALIGN;
			if (scratch > extra)
				extra = scratch;
		}
	b += extra + 2 * (sc->nobj + 1) * sizeof(void *);
	b += w * (3 * sizeof(pl_c15) + sizeof(pl_depth) + 5 * sizeof(pl_q30) + sizeof(uint16_t));
	return b;
}

const pl_method pl_method_raytrace = {
	"raytrace", PL_M_MESHES | PL_M_PATCHES | PL_M_STREAMS | PL_M_SHADES, raytrace_render,
	raytrace_arena_bytes
};
