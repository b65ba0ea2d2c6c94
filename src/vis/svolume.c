/* Shadow volumes resolved per scan line: Catmull's shadow patches (Coviak 1981,
** 5.1: "finding the silhouette of a surface, from the point of view of a light
** source. One can then create shadow patches which extend out from the
** silhouette, away from the light source. Any object which falls in the path of
** these shadow patches is in the shadow of the surface"), in the counting form
** of Crow 1977, for devices without memory for a shadow map.
**
** Occluders: the scene as triangles, patches diced as the z-buffer dices them
** (pl_dice_point(), cells (a, b, c), (a, c, d)), faces as fans; eye space.
** The shadow volume of one triangle T is the set of points whose segment to the
** light crosses T; its sides are T's edges extruded away from the light. A point
** is in shadow when it lies in the volume of at least one triangle, and
** count(X) = sum over T of [X in vol(T)] = count(eye) + the signed number of
** volume sides the view ray crosses between the eye and X (+1 entering, -1
** leaving; the triangles themselves are never crossed before the visible point).
** Sides of two triangles sharing an edge coincide: with the edge taken in a
** fixed order P < Q, triangle T adds s_T = -f_T * (+1 if it runs P -> Q, -1
** otherwise), f_T = the sign of its normal against the light, and the side's
** weight is the sum. Neighbours facing the light alike cancel (0), so only the
** silhouette seen from the light (|w| = 2) and open borders (|w| = 1) remain:
** the shadow patches. Inside a diced patch the weights are summed in a grid;
** between patches and faces, by sorting the remaining edges (pl_dice_point()
** gives bit-identical border points, so shared borders match exactly).
**
** Each remaining edge PQ becomes a planar face without a far end: the points
** P + b (Q - P) - t L (directional light L, b in [0, 1], t >= 0) or
** Lp + a (P - Lp) + b (Q - Lp), a, b >= 0, a + b >= 1 (point light Lp). Writing
** the pixel's ray direction d = a P + b Q + c L~ (L~ = L or Lp), the ray meets
** the face at a positive distance when a, b >= 0, c <= 0 and the plane is in
** front: three planes through the eye (P x L~, Q x L~, P x Q), each an affine
** function of x along a scan line, and the face's plane. Each plane's normal
** comes from its own points only (P x L~ from P and the light), so neighbouring
** faces test a shared side identically; a ray exactly on a side belongs to the
** face for which the side's function must be positive: no pixel is counted
** twice or lost between neighbours.
**
** Per scan line (bounded memory, no map): on the first point of a row shaded,
** each face's pixel interval on the row (three half-lines) and its plane's
** affine depth function are set up (one record per face that reaches the row);
** a point X of the row, moved towards the eye by the bias, is then in shadow
** when count(eye) + sum of w * sign(crossing) over the row's faces whose
** crossing lies between the eye and X is positive. count(eye) comes from one
** exact segment test of the eye's ray to the light against every triangle. No
** clipping is needed: rays are tested in eye space, faces behind the eye are
** simply not crossed at positive distance.
**
** The bias (along the view ray, so points stay on their own pixel's ray):
** opts->shadow_bias or, automatically, R / (8 dice^2) + 1/256 working units
** (R the scene's radius: about the chord error of the dicing) divided by the
** cosine between the normal and the view direction (at most 8 times).
**
** Memory (arena, per light): 28 bytes per candidate edge while sorting (borders
** of diced patches and faces, and silhouettes inside patches), 64 bytes per
** shadow face and 48 per face for the current row (its record, and its place in
** the row's order and active set); nothing per pixel.
** arena_bytes counts the candidates exactly (one pass over the diced scene per
** light, without memory).
*/
#include "vis.h"

typedef struct sedge {
	pl_vec3 p, q;            /* eye space, p < q in vec_less() order */
	int32_t w;
} sedge;

typedef struct sface {
	pl_q30 np[3], nq[3], npq[3];   /* planes through the eye: P x L~, Q x L~, P x Q */
	pl_q30 nf[3];            /* the face's plane, canonical orientation */
	int64_t c;               /* nf . P, Q16 */
	int32_t sigma;           /* sign of det(P, Q, L~) */
	int32_t w;
} sface;

typedef struct srow {
	int32_t x0, x1;          /* pixels [x0, x1] whose rays meet the face's wedge */
	int64_t g, dg;           /* nf . d(x) = g + dg x, Q38 */
	int64_t cf;              /* c * F8, Q24 */
	int32_t w;
} srow;

typedef struct slight {
	int active;
	int32_t count_eye;
	sface *face;
	uint32_t nface;
	srow *row;
	uint32_t nrow;
	int32_t row_y;
	pl_q16 row_cx, row_cy;
	/* the row's records by first pixel, and those that hold the last pixel asked
	** (queries mostly go left to right: the set is advanced, else restarted) */
	uint32_t *ord, *act;
	uint32_t nact, cursor;
	int32_t last_px;
} slight;

typedef struct svol {
	slight l[PL_MAX_LIGHTS];
	pl_q16 bias;             /* 0: automatic */
	int64_t auto_bias;       /* Q16 */
} svol;

/* Extraction state: one light. */
typedef struct xctx {
	pl_frame *fr;
	int point;
	pl_nvec3 L;              /* directional: unit, eye space */
	pl_vec3 Lp;              /* point: eye space */
	sedge *out;              /* NULL: count only */
	uint32_t n, cap;
	int32_t count_eye;
} xctx;

static int vec_less(pl_vec3 a, pl_vec3 b)
{
	if (a.x != b.x) return a.x < b.x;
	if (a.y != b.y) return a.y < b.y;
	return a.z < b.z;
}

static int vec_eq(pl_vec3 a, pl_vec3 b)
{
	return a.x == b.x && a.y == b.y && a.z == b.z;
}

static int64_t abs64(int64_t v)
{
	return v < 0 ? -v : v;
}

/* Unit direction of a x b (Q16 points, any values); 0 when it vanishes. */
static int cross_unit(const int64_t a[3], const int64_t b[3], pl_q30 out[3])
{
	int64_t A[3], B[3], c[3], m = 0;
	unsigned k, s = 0;
	for (k = 0; k < 3; k++) {
		A[k] = a[k];
		B[k] = b[k];
		if (abs64(A[k]) > m) m = abs64(A[k]);
		if (abs64(B[k]) > m) m = abs64(B[k]);
	}
	while ((m >> s) >= ((int64_t)1 << 30))
		s++;
	for (k = 0; k < 3; k++) {
		A[k] = pl_asr64(A[k], s);
		B[k] = pl_asr64(B[k], s);
	}
	c[0] = A[1] * B[2] - A[2] * B[1];
	c[1] = A[2] * B[0] - A[0] * B[2];
	c[2] = A[0] * B[1] - A[1] * B[0];
	if (pl_normalize64_q30(c[0], c[1], c[2], out))
		return 0;
	return 1;
}

static void vsub(pl_vec3 a, pl_vec3 b, int64_t out[3])
{
	out[0] = (int64_t)a.x - b.x;
	out[1] = (int64_t)a.y - b.y;
	out[2] = (int64_t)a.z - b.z;
}

static void vget(pl_vec3 a, int64_t out[3])
{
	out[0] = a.x;
	out[1] = a.y;
	out[2] = a.z;
}

/* a unit Q30 vector against a Q16 vector (|components| <= 2^32): Q16 */
static int64_t ndot16(const pl_q30 n[3], const int64_t v[3])
{
	return pl_rshr64(n[0] * v[0], 30) + pl_rshr64(n[1] * v[1], 30) + pl_rshr64(n[2] * v[2], 30);
}

/* The light as a homogeneous "point" for the planes through the eye: Q16 vector
** (a point light's position; a directional light's direction, 16 units long). */
static void light_vec(const xctx *x, int64_t out[3])
{
	if (x->point) {
		vget(x->Lp, out);
	} else {
		out[0] = pl_asr64(x->L.x, 10);   /* Q30 -> Q16 * 16 */
		out[1] = pl_asr64(x->L.y, 10);
		out[2] = pl_asr64(x->L.z, 10);
	}
}

/* Facing of triangle (a, b, c) towards the light: +1, -1 or 0 (degenerate). */
static int facing(const xctx *x, pl_vec3 a, pl_vec3 b, pl_vec3 c, pl_q30 n[3])
{
	int64_t u[3], v[3], l[3];
	int64_t s;
	vsub(b, a, u);
	vsub(c, a, v);
	if (!cross_unit(u, v, n))
		return 0;
	if (x->point) {
		vsub(x->Lp, a, l);
		s = ndot16(n, l);
	} else {
		s = pl_rshr64((int64_t)n[0] * x->L.x + (int64_t)n[1] * x->L.y, 30) +
		    pl_rshr64((int64_t)n[2] * x->L.z, 30);
	}
	return s > 0 ? 1 : s < 0 ? -1 : 0;
}

/* Whether the eye's segment to the light crosses triangle (a, b, c) with unit
** normal n (eye at the origin; a point light's segment ends at the light). */
static int eye_crosses(const xctx *x, pl_vec3 a, pl_vec3 b, pl_vec3 c, const pl_q30 n[3])
{
	int64_t l[3], va[3], vb[3], vc[3], e[3];
	pl_q30 m[3];
	int64_t na, nl;
	int k, sg = 0;
	light_vec(x, l);
	vget(a, va);
	vget(b, vb);
	vget(c, vc);
	/* the plane: the eye and the light on opposite sides (point), or the plane in
	** front along the light (directional) */
	na = ndot16(n, va);                        /* n . (a - 0) */
	nl = ndot16(n, l);
	if (na == 0 || nl == 0 || (na > 0) != (nl > 0))
		return 0;
	if (x->point && abs64(nl) <= abs64(na))
		return 0;                              /* the plane is beyond the light */
	/* inside: l against the planes through the eye and each edge, one sign */
	for (k = 0; k < 3; k++) {
		const int64_t *p = k == 0 ? va : k == 1 ? vb : vc, *q = k == 0 ? vb : k == 1 ? vc : va;
		if (!cross_unit(p, q, m))
			return 0;
		e[k] = ndot16(m, l);
		if (e[k] == 0)
			return 0;
		if (!sg)
			sg = e[k] > 0 ? 1 : -1;
		else if ((e[k] > 0 ? 1 : -1) != sg)
			return 0;
	}
	return 1;
}

/* A candidate edge {a, b} (either order) with weight w for its fixed order. */
static void add_edge(xctx *x, pl_vec3 a, pl_vec3 b, int32_t w)
{
	if (!w || vec_eq(a, b))
		return;
	if (x->out && x->n < x->cap) {
		sedge *e = &x->out[x->n];
		int fl = vec_less(b, a);
		e->p = fl ? b : a;
		e->q = fl ? a : b;
		e->w = w;
	}
	x->n++;
}

/* Weight triangle (a, b, c) gives its edge a -> b in the fixed order (p < q). */
static int32_t edge_w(int f, pl_vec3 a, pl_vec3 b)
{
	return vec_less(a, b) ? -f : f;
}

/* One triangle of a mesh face: facing, eye count, its three edges as candidates. */
static void mesh_tri(xctx *x, pl_vec3 a, pl_vec3 b, pl_vec3 c)
{
	pl_q30 n[3];
	int f = facing(x, a, b, c, n);
	if (!f)
		return;
	x->count_eye += eye_crosses(x, a, b, c, n);
	add_edge(x, a, b, edge_w(f, a, b));
	add_edge(x, b, c, edge_w(f, b, c));
	add_edge(x, c, a, edge_w(f, c, a));
}

/* Walks every occluder triangle for the light of x. Scratch from the arena is
** given back. */
static int extract(xctx *x)
{
	pl_frame *fr = x->fr;
	const pl_scene *sc = fr->scene;
	uint32_t n = fr->opts->dice, k, q, i, j, f;
	size_t mark = pl_arena_mark(fr->arena);
	pl_vec3 *g = pl_arena_array(fr->arena, (size_t)(n + 1) * (n + 1), sizeof *g);
	/* canonical weights of the grid's edges: along s (i, j)-(i+1, j), along t
	** (i, j)-(i, j+1), diagonals (i, j)-(i+1, j+1) */
	int8_t *es = pl_arena_array(fr->arena, (size_t)n * (n + 1), 1);
	int8_t *et = pl_arena_array(fr->arena, (size_t)n * (n + 1), 1);
	int8_t *ed = pl_arena_array(fr->arena, (size_t)n * n, 1);
	if (!g || !es || !et || !ed)
		return PL_ERR_NOMEM;
	x->n = 0;
	x->count_eye = 0;
	for (k = 0; k < sc->nobj; k++) {
		const pl_object *o = &sc->obj[k];
		if (o->mesh) {
			const pl_mesh *m = o->mesh;
			for (f = 0; f < m->nface; f++) {
				uint32_t a = m->face_start[f], b = m->face_start[f + 1], c;
				pl_vec3 v0, v1, v2;
				if (b - a < 3)
					continue;
				if (pl_camera_to_eye(&fr->cam, m->pos[m->vidx[a]], &v0))
					return PL_ERR_RANGE;
				if (pl_camera_to_eye(&fr->cam, m->pos[m->vidx[a + 1]], &v1))
					return PL_ERR_RANGE;
				for (c = a + 2; c < b; c++) {
					if (pl_camera_to_eye(&fr->cam, m->pos[m->vidx[c]], &v2))
						return PL_ERR_RANGE;
					mesh_tri(x, v0, v1, v2);
					v1 = v2;
				}
			}
			continue;
		}
		for (q = 0; q < o->patches->n; q++) {
			const pl_patch *p = &o->patches->patch[q];
			for (i = 0; i <= n; i++)
				for (j = 0; j <= n; j++) {
					pl_vec3 pw;
					pl_nvec3 nw;
					pl_q30 st[2];
					pl_dice_point(p, n, i, j, &pw, &nw, st);
					if (pl_camera_to_eye(&fr->cam, pw, &g[i * (n + 1) + j]))
						return PL_ERR_RANGE;
				}
			memset(es, 0, (size_t)n * (n + 1));
			memset(et, 0, (size_t)n * (n + 1));
			memset(ed, 0, (size_t)n * n);
#define G(i, j) g[(i) * (n + 1) + (j)]
			for (i = 0; i < n; i++)
				for (j = 0; j < n; j++) {
					pl_vec3 a = G(i, j), b = G(i + 1, j), c = G(i + 1, j + 1), d = G(i, j + 1);
					pl_q30 nn[3];
					int f1 = facing(x, a, b, c, nn), f2;
					if (f1) {
						x->count_eye += eye_crosses(x, a, b, c, nn);
						/* (a, b, c): a -> b along s, b -> c along t, c -> a diagonal */
						es[i * (n + 1) + j] = (int8_t)(es[i * (n + 1) + j] + edge_w(f1, a, b));
						et[(i + 1) * n + j] = (int8_t)(et[(i + 1) * n + j] + edge_w(f1, b, c));
						ed[i * n + j] = (int8_t)(ed[i * n + j] + edge_w(f1, c, a));
					}
					f2 = facing(x, a, c, d, nn);
					if (f2) {
						x->count_eye += eye_crosses(x, a, c, d, nn);
						/* (a, c, d): a -> c diagonal, c -> d along s (back), d -> a along t (back) */
						ed[i * n + j] = (int8_t)(ed[i * n + j] + edge_w(f2, a, c));
						es[i * (n + 1) + j + 1] = (int8_t)(es[i * (n + 1) + j + 1] + edge_w(f2, c, d));
						et[i * n + j] = (int8_t)(et[i * n + j] + edge_w(f2, d, a));
					}
				}
			/* what did not cancel: the patch's silhouettes and its borders */
			for (i = 0; i < n; i++)
				for (j = 0; j <= n; j++) {
					pl_vec3 a = G(i, j), b = G(i + 1, j);
					int w = es[i * (n + 1) + j];
					add_edge(x, vec_less(a, b) ? a : b, vec_less(a, b) ? b : a, w);
				}
			for (i = 0; i <= n; i++)
				for (j = 0; j < n; j++) {
					pl_vec3 a = G(i, j), b = G(i, j + 1);
					int w = et[i * n + j];
					add_edge(x, vec_less(a, b) ? a : b, vec_less(a, b) ? b : a, w);
				}
			for (i = 0; i < n; i++)
				for (j = 0; j < n; j++) {
					pl_vec3 a = G(i, j), b = G(i + 1, j + 1);
					int w = ed[i * n + j];
					add_edge(x, vec_less(a, b) ? a : b, vec_less(a, b) ? b : a, w);
				}
#undef G
		}
	}
	pl_arena_release(fr->arena, mark);
	return 0;
}

static int edge_cmp(const sedge *a, const sedge *b)
{
	if (!vec_eq(a->p, b->p))
		return vec_less(a->p, b->p) ? -1 : 1;
	if (!vec_eq(a->q, b->q))
		return vec_less(a->q, b->q) ? -1 : 1;
	return 0;
}

static void sift(sedge *e, size_t i, size_t n)
{
	for (;;) {
		size_t c = 2 * i + 1;
		sedge t;
		if (c >= n)
			return;
		if (c + 1 < n && edge_cmp(&e[c], &e[c + 1]) < 0)
			c++;
		if (edge_cmp(&e[i], &e[c]) >= 0)
			return;
		t = e[i];
		e[i] = e[c];
		e[c] = t;
		i = c;
	}
}

/* Sorts the candidates and sums the weights of equal edges; returns how many
** edges with a weight remain (compacted to the front). */
static uint32_t merge(sedge *e, uint32_t n)
{
	size_t i;
	uint32_t m = 0;
	if (n < 2)
		return n && e[0].w ? n : 0;
	for (i = n / 2; i-- > 0;)
		sift(e, i, n);
	for (i = n - 1; i > 0; i--) {
		sedge t = e[0];
		e[0] = e[i];
		e[i] = t;
		sift(e, 0, i);
	}
	for (i = 0; i < n;) {
		size_t j = i + 1;
		int32_t w = e[i].w;
		while (j < n && edge_cmp(&e[i], &e[j]) == 0)
			w += e[j++].w;
		if (w) {
			e[m] = e[i];
			e[m].w = w;
			m++;
		}
		i = j;
	}
	return m;
}

/* The face of edge e (P < Q). Returns 0 when it is degenerate or seen edge-on. */
static int make_face(const xctx *x, const sedge *e, sface *f)
{
	int64_t P[3], Q[3], L[3], a[3], b[3], dd;
	vget(e->p, P);
	vget(e->q, Q);
	light_vec(x, L);
	if (!cross_unit(P, L, f->np) || !cross_unit(Q, L, f->nq) || !cross_unit(P, Q, f->npq))
		return 0;
	if (x->point) {
		vsub(e->p, x->Lp, a);
		vsub(e->q, x->Lp, b);
	} else {
		vsub(e->q, e->p, a);
		b[0] = x->L.x;
		b[1] = x->L.y;
		b[2] = x->L.z;
	}
	if (!cross_unit(a, b, f->nf))
		return 0;
	f->c = ndot16(f->nf, P);
	dd = ndot16(f->npq, L);
	if (abs64(dd) < 2 || f->c == 0)
		return 0;             /* the face's plane passes (almost) through the eye */
	f->sigma = dd > 0 ? 1 : -1;
	f->w = e->w;
	return 1;
}

static size_t light_bytes(size_t ncand)
{
	return ncand * (sizeof(sedge) + sizeof(sface) + sizeof(srow) + 2 * sizeof(uint32_t)) +
	       6 * PL_ARENA_ALIGN;
}

static int setup_x(pl_frame *fr, unsigned i, xctx *x)
{
	memset(x, 0, sizeof *x);
	x->fr = fr;
	x->point = fr->shader.kind[i] == PL_LIGHT_POINT;
	x->L = fr->shader.dir[i];
	x->Lp = fr->shader.pos[i];
	return 0;
}

static size_t scratch_bytes(const pl_frame *fr)
{
	size_t n = (size_t)fr->opts->dice;
	return (n + 1) * (n + 1) * sizeof(pl_vec3) + 3 * (n + 1) * (n + 1) + 4 * PL_ARENA_ALIGN;
}

/* The number of candidates extract() stores for light i, counted without
** memory (pl_render_arena_bytes() has no arena): a patch's cells are visited in
** the same grid, each cell's corners evaluated anew, and each grid edge's weight
** summed from the (at most two) cells it borders -- the same edges, with the
** same weights, as extract()'s grid arrays give. One byte per column of facings
** of the cells above (dice <= 256). */
static size_t count_candidates(const pl_frame *fr, unsigned li)
{
	const pl_scene *sc = fr->scene;
	uint32_t n = fr->opts->dice, k, q, i, j, f;
	int8_t up[256];
	size_t cnt = 0;
	xctx x;
	memset(&x, 0, sizeof x);
	x.fr = (pl_frame *)(uintptr_t)fr;  /* read only: extract()'s context type */
	x.point = fr->shader.kind[li] == PL_LIGHT_POINT;
	x.L = fr->shader.dir[li];
	x.Lp = fr->shader.pos[li];
	if (n > 256)
		return 0;
	for (k = 0; k < sc->nobj; k++) {
		const pl_object *o = &sc->obj[k];
		if (o->mesh) {
			const pl_mesh *m = o->mesh;
			for (f = 0; f < m->nface; f++) {
				uint32_t a = m->face_start[f], b = m->face_start[f + 1], c;
				pl_vec3 v0, v1, v2;
				if (b - a < 3 || pl_camera_to_eye(&fr->cam, m->pos[m->vidx[a]], &v0) ||
				    pl_camera_to_eye(&fr->cam, m->pos[m->vidx[a + 1]], &v1))
					continue;
				for (c = a + 2; c < b; c++) {
					pl_q30 nn[3];
					int fc;
					if (pl_camera_to_eye(&fr->cam, m->pos[m->vidx[c]], &v2))
						break;
					fc = facing(&x, v0, v1, v2, nn);
					if (fc)
						cnt += (size_t)!vec_eq(v0, v1) + !vec_eq(v1, v2) + !vec_eq(v2, v0);
					v1 = v2;
				}
			}
			continue;
		}
		for (q = 0; q < o->patches->n; q++) {
			const pl_patch *p = &o->patches->patch[q];
			memset(up, 0, sizeof up);
			for (i = 0; i < n; i++) {
				int prev_f2 = 0;
				pl_vec3 lc = { 0, 0, 0 }, ld = { 0, 0, 0 };
				for (j = 0; j < n; j++) {
					pl_vec3 g4[4];
					pl_nvec3 nw;
					pl_q30 st[2], nn[3];
					int c, f1, f2, w;
					static const uint8_t ci[4] = { 0, 1, 1, 0 }, cj[4] = { 0, 0, 1, 1 };
					for (c = 0; c < 4; c++) {
						pl_vec3 pw;
						pl_dice_point(p, n, i + ci[c], j + cj[c], &pw, &nw, st);
						if (pl_camera_to_eye(&fr->cam, pw, &g4[c]))
							return 0;
					}
					/* a = g4[0], b = g4[1], c = g4[2], d = g4[3] */
					f1 = facing(&x, g4[0], g4[1], g4[2], nn);
					f2 = facing(&x, g4[0], g4[2], g4[3], nn);
					/* along s, (i, j)-(i+1, j): this cell's a -> b, the left one's c -> d */
					w = edge_w(f1, g4[0], g4[1]) + edge_w(prev_f2, g4[1], g4[0]);
					cnt += w && !vec_eq(g4[0], g4[1]);
					/* along t, (i, j)-(i, j+1): the cell above's b -> c, this d -> a */
					w = edge_w(up[j], g4[0], g4[3]) + edge_w(f2, g4[3], g4[0]);
					cnt += w && !vec_eq(g4[0], g4[3]);
					/* the diagonal */
					w = edge_w(f1, g4[2], g4[0]) + edge_w(f2, g4[0], g4[2]);
					cnt += w && !vec_eq(g4[0], g4[2]);
					/* the last row's t-edges (i = n) have this cell's b -> c alone */
					if (i == n - 1) {
						w = edge_w(f1, g4[1], g4[2]);
						cnt += w && !vec_eq(g4[1], g4[2]);
					}
					up[j] = (int8_t)f1;
					prev_f2 = f2;
					lc = g4[2];
					ld = g4[3];
				}
				/* the last column's s-edge (j = n): the row's last cell's c -> d */
				{
					int w = edge_w(prev_f2, lc, ld);
					cnt += w && !vec_eq(lc, ld);
				}
			}
		}
	}
	return cnt;
}

/* Candidate edges at most: every edge of every triangle (patches: the grid's). */
static size_t max_candidates(const pl_frame *fr)
{
	const pl_scene *sc = fr->scene;
	size_t nc = 0, n = fr->opts->dice;
	uint32_t k, f;
	for (k = 0; k < sc->nobj; k++) {
		const pl_object *o = &sc->obj[k];
		if (!o->mesh) {
			nc += (size_t)o->patches->n * (2 * n * (n + 1) + n * n);
			continue;
		}
		for (f = 0; f < o->mesh->nface; f++) {
			size_t c = o->mesh->face_start[f + 1] - o->mesh->face_start[f];
			if (c >= 3)
				nc += 3 * (c - 2);
		}
	}
	return nc;
}

static size_t volume_bytes(const pl_frame *fr)
{
	size_t b = sizeof(svol) + PL_ARENA_ALIGN + scratch_bytes(fr);
	unsigned i;
	for (i = 0; i < fr->shader.n; i++)
		b += fr->opts->dice <= 256 ? light_bytes(count_candidates(fr, i))
		                           : light_bytes(max_candidates(fr));
	return b;
}

static void volume_vis(const pl_shadow *sh, const pl_frame *fr, int32_t px, int32_t py,
                       pl_depth d, pl_vec3 p, pl_nvec3 n, pl_q30 *vis);

static int volume_init(pl_frame *fr)
{
	svol *sv = pl_arena_alloc(fr->arena, sizeof *sv);
	unsigned i;
	pl_vec3 c;
	pl_q16 r;
	int err;
	if (!sv)
		return PL_ERR_NOMEM;
	memset(sv, 0, sizeof *sv);
	sv->bias = fr->opts->shadow_bias;
	pl_scene_sphere(fr->scene, &c, &r);
	{
		int64_t dn = (int64_t)fr->opts->dice * fr->opts->dice * 8;
		sv->auto_bias = r / (dn ? dn : 1) + PL_Q16_ONE / 256;
	}
	for (i = 0; i < fr->shader.n; i++) {
		slight *sl = &sv->l[i];
		xctx x;
		uint32_t m, k;
		size_t cap;
		setup_x(fr, i, &x);
		/* count, then store */
		if ((err = extract(&x)))
			return err;
		cap = x.n;
		x.out = pl_arena_array(fr->arena, cap ? cap : 1, sizeof(sedge));
		if (!x.out)
			return PL_ERR_NOMEM;
		x.cap = (uint32_t)cap;
		if ((err = extract(&x)))
			return err;
		m = merge(x.out, x.n < x.cap ? x.n : x.cap);
		sl->face = pl_arena_array(fr->arena, m ? m : 1, sizeof(sface));
		sl->row = pl_arena_array(fr->arena, m ? m : 1, sizeof(srow));
		sl->ord = pl_arena_array(fr->arena, m ? m : 1, sizeof(uint32_t));
		sl->act = pl_arena_array(fr->arena, m ? m : 1, sizeof(uint32_t));
		if (!sl->face || !sl->row || !sl->ord || !sl->act)
			return PL_ERR_NOMEM;
		sl->nface = 0;
		for (k = 0; k < m; k++)
			if (make_face(&x, &x.out[k], &sl->face[sl->nface]))
				sl->nface++;
		sl->count_eye = x.count_eye;
		sl->row_y = -1;
		sl->active = 1;
	}
	fr->shadow.vis = volume_vis;
	fr->shadow.state = sv;
	return 0;
}

/* ---- per scan line ---- */

static int64_t floor_div(int64_t a, int64_t b)
{
	int64_t q = a / b;
	return (a % b != 0 && ((a < 0) != (b < 0))) ? q - 1 : q;
}

static int64_t ceil_div(int64_t a, int64_t b)
{
	return -floor_div(-a, b);
}

/* Narrows [*lo, *hi] to the pixels where s (a + b x) > 0, or a + b x == 0 and s > 0. */
static void half(int64_t a, int64_t b, int s, int64_t *lo, int64_t *hi)
{
	if (b == 0) {
		if (s > 0 ? a < 0 : a >= 0)
			*hi = *lo - 1;
		return;
	}
	if (s > 0) {
		if (b > 0) {
			int64_t v = ceil_div(-a, b);
			if (v > *lo) *lo = v;
		} else {
			int64_t v = floor_div(a, -b);
			if (v < *hi) *hi = v;
		}
	} else {
		if (b > 0) {
			int64_t v = ceil_div(-a, b) - 1;
			if (v < *hi) *hi = v;
		} else {
			int64_t v = floor_div(a, -b) + 1;
			if (v > *lo) *lo = v;
		}
	}
}

/* n . d(x) = a + b x for the ray of pixel x on the row: d = (256 x + 128 - cx8,
** yr, -f8) in Q8 pixels. */
static void plane_row(const pl_q30 n[3], int64_t cx8, int64_t yr, int64_t f8, int64_t *a,
                      int64_t *b)
{
	*a = (int64_t)n[0] * (128 - cx8) + (int64_t)n[1] * yr - (int64_t)n[2] * f8;
	*b = (int64_t)n[0] * 256;
}

static void sift_ord(const srow *r, uint32_t *o, uint32_t i, uint32_t n)
{
	for (;;) {
		uint32_t c = 2 * i + 1, t;
		if (c >= n)
			return;
		if (c + 1 < n && r[o[c]].x0 < r[o[c + 1]].x0)
			c++;
		if (r[o[i]].x0 >= r[o[c]].x0)
			return;
		t = o[i];
		o[i] = o[c];
		o[c] = t;
		i = c;
	}
}

static void build_row(slight *sl, const pl_frame *fr, int32_t y)
{
	const pl_camera *cam = &fr->cam;
	int64_t cx8 = pl_rshr64(cam->cx, 8), f8 = pl_rshr64(cam->focal, 8);
	int64_t yr = pl_rshr64(cam->cy, 8) - ((int64_t)y * 256 + 128);
	uint32_t k;
	sl->nrow = 0;
	for (k = 0; k < sl->nface; k++) {
		const sface *f = &sl->face[k];
		int64_t lo = 0, hi = fr->width - 1, a, b;
		srow *r;
		plane_row(f->nq, cx8, yr, f8, &a, &b);
		half(a, b, f->sigma, &lo, &hi);
		plane_row(f->np, cx8, yr, f8, &a, &b);
		half(a, b, -f->sigma, &lo, &hi);
		plane_row(f->npq, cx8, yr, f8, &a, &b);
		half(a, b, -f->sigma, &lo, &hi);
		if (lo > hi)
			continue;
		r = &sl->row[sl->nrow++];
		r->x0 = (int32_t)lo;
		r->x1 = (int32_t)hi;
		plane_row(f->nf, cx8, yr, f8, &r->g, &r->dg);
		r->cf = f->c * f8;
		r->w = f->w;
	}
	sl->row_y = y;
	sl->row_cx = cam->cx;
	sl->row_cy = cam->cy;
	/* heap sort of the records' indices by first pixel */
	for (k = 0; k < sl->nrow; k++)
		sl->ord[k] = k;
	if (sl->nrow > 1) {
		uint32_t n = sl->nrow, i;
		for (i = n / 2; i-- > 0;)
			sift_ord(sl->row, sl->ord, i, n);
		for (i = n - 1; i > 0; i--) {
			uint32_t t = sl->ord[0];
			sl->ord[0] = sl->ord[i];
			sl->ord[i] = t;
			sift_ord(sl->row, sl->ord, 0, i);
		}
	}
	sl->nact = sl->cursor = 0;
	sl->last_px = INT32_MIN;
}

static void volume_vis(const pl_shadow *sh, const pl_frame *fr, int32_t px, int32_t py,
                       pl_depth d, pl_vec3 p, pl_nvec3 n, pl_q30 *vis)
{
	svol *sv = sh->state;
	const pl_shader *sd = &fr->shader;
	int64_t wx = -(int64_t)p.z, bias, nv, plen;
	unsigned i;
	(void)d;
	/* the bias along the view ray: b / cos(normal, view), at most 8 b */
	plen = (int64_t)pl_isqrt64((uint64_t)pl_vec3_dot64(p, p));
	nv = plen ? -(pl_rshr64((int64_t)n.x * p.x + (int64_t)n.y * p.y + (int64_t)n.z * p.z, 14) /
	              plen) : (int64_t)1 << 16;      /* Q16 */
	bias = sv->bias ? sv->bias : sv->auto_bias;
	bias = nv > (PL_Q16_ONE / 8) ? (bias << 16) / nv : bias * 8;
	for (i = 0; i < sd->n; i++) {
		slight *sl = &sv->l[i];
		pl_nvec3 l;
		int64_t cnt, w1;
		uint32_t k;
		vis[i] = PL_Q30_ONE;
		if (!sl->active)
			continue;
		if (sd->kind[i] == PL_LIGHT_DIR)
			l = sd->dir[i];
		else if (pl_vec3_unit(pl_vec3_sub(sd->pos[i], p), &l))
			continue;
		if ((int64_t)n.x * l.x + (int64_t)n.y * l.y + (int64_t)n.z * l.z <= 0) {
			vis[i] = 0;       /* faces away: eq. 3.4 has no terms for this light */
			continue;
		}
		if (sl->row_y != py || sl->row_cx != fr->cam.cx || sl->row_cy != fr->cam.cy)
			build_row(sl, fr, py);
		cnt = sl->count_eye;
		w1 = wx - bias;
		if (px < sl->last_px)
			sl->nact = sl->cursor = 0;     /* went left: start the sweep again */
		sl->last_px = px;
		while (sl->cursor < sl->nrow && sl->row[sl->ord[sl->cursor]].x0 <= px)
			sl->act[sl->nact++] = sl->ord[sl->cursor++];
		for (k = 0; k < sl->nact;) {
			const srow *r = &sl->row[sl->act[k]];
			int64_t nd, cf;
			if (r->x1 < px) {
				sl->act[k] = sl->act[--sl->nact];   /* ended left of here: for good */
				continue;
			}
			k++;
			nd = pl_rshr64(r->g + r->dg * px, 30);       /* Q8 */
			cf = r->cf;
			if (nd == 0)
				continue;
			if (nd < 0) {
				nd = -nd;
				cf = -cf;
				if (cf <= 0 || cf >= w1 * nd)
					continue;     /* behind the eye, or not before the point */
				cnt -= r->w;
			} else {
				if (cf <= 0 || cf >= w1 * nd)
					continue;
				cnt += r->w;
			}
		}
		if (cnt > 0)
			vis[i] = 0;
	}
}

const pl_shadows pl_shadows_volume = { "volume", volume_bytes, volume_init };
