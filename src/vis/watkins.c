/* Watkins' scan-line method (Coviak 1981, 4.3; Watkins 1970), streaming.
**
** Preprocessor: the primitives (mesh faces, patches) are screened once for the
** row where they start (the Y scan of vis.h: 2 bytes each). A primitive enters
** the active set when the scan reaches it: a mesh face is clipped, projected,
** shaded at its corners and split into a fan of triangles; a patch is diced
** as the scan reaches its cells (below). Each triangle becomes a face record
** (plane equations of depth and of the shading attribute) and up to three edge
** records; edges wait in the bucket of the first row the pass reaches them in,
** then live in the active edge list (AEL) ordered in x, updated incrementally
** each row (x += dx) and kept sorted by insertion as the walk writes the next
** row's AEL, which costs one compare per edge when the order did not change
** (coherence).
**
** Y scan: walking the AEL from left to right, each edge crossing turns the faces
** on its sides on or off; between two crossings the set of faces present is
** constant, and the span is given to the face nearest there by the plane
** equations. Depth is affine along a row, so a face nearest at both ends of a
** span is nearest throughout (one or two faces, the usual case, are resolved in
** the walk itself); otherwise the span splits at the exact pixel where the two
** planes cross (penetrating faces need nothing upstream). Flat and Gouraud
** pieces go to the pipeline as a colour and its step (pl_line_rgb), packed
** straight into the output line when the pipeline grants PL_M_DIRECT.
**
** Scan-line coherence: when no edge entered or left the AEL and the x order did
** not change since the last row of the pass, each span keeps last row's face as
** its candidate; it is checked at the span's ends against the other faces present
** (a few multiply-adds) instead of being searched for, and the row is counted in
** stats->coherent_lines when every span kept its face. The check keeps the reuse
** exact when a penetration line enters a span between two rows.
**
** Exactness and orders: a pixel belongs to a triangle when its centre is inside
** by the pixel-centre rule (rows whose centre y is in [y_top, y_bot), pixels whose
** centre x is in [x_left, x_right)); edge x at a row is x_first + (row - r0) * dx,
** a function of the edge and the row only; depths are exact integer affine
** functions of the pixel. So every row is a function of the scene and the row,
** and interlaced output (each field its own pass, step 2) is identical to raster.
** Neighbouring cells of a patch share one record per common edge (the first
** cell leaves the handle with the grid line, the second adds its face); two
** records of one geometric edge elsewhere (patch borders, mesh faces) compute
** the same x, so each pixel of a shared edge is drawn exactly once.
**
** Dicing as the scan goes (bounded memory): when a patch enters, a positions-only
** pass over its (n + 1)^2 grid gives each cell its first row; the cells are
** sorted by it and enter one by one. Grid points are evaluated in whole lines
** (s = const or t = const, whichever keeps lines alive for fewer rows) when the
** first cell using the line enters, and the line is freed as soon as every cell
** using it has been built. Points on patch borders come from the border's
** control points alone with mirror-exact weights and one rounding, so patches
** sharing a border compute the same bits (no cracks).
**
** Memory (all from the arena): the y order (2 bytes per primitive + 2 per row),
** the pending edges' buckets (2 bytes per sub-row),
** corner normals for meshes without normals (12 bytes a corner), and the active
** set in a pool: 32 bytes a face, 16 an edge, a patch's cell list (2 bytes a
** cell, 4 when its rows spread; room for all n^2) and its live grid lines (16 bytes a point and 4 for
** the waiting shared edges). No frame or depth buffer.
*/
#include "vis.h"

/* ---- records ----------------------------------------------------------- */

/* A projected vertex: image position (Q16 pixels), window depth, attributes. */
typedef struct wvert {
	pl_q16 x, y;
	pl_depth z;
	int32_t a[3];
} wvert;

/* A grid vertex as a line keeps it: 16 bytes, the attributes packed in 32 bits
** (colour 3 x 10 bits, normal 3 x 10 bits signed, (s, t) 2 x 16 bits). */
typedef struct lvert {
	pl_q16 x, y;
	pl_depth z;
	uint32_t pk;
} lvert;

/* A vertex before clipping (eye space). Grid lines of patches that need
** clipping hold these instead. */
typedef struct cvert {
	pl_vec3 e;
	int32_t a[3];
} cvert;

/* A triangle. Depth plane D(px, py) = zr + (za (px - xr) + zb (py - yr)) 2^zsh in
** window depth * 2^8 at pixel centres; attribute k (Q30) at a pixel centre is
** av[k] 2^16 + (aa[k] (px - xr) + ab[k] (py - yr)) 2^ash. */
typedef struct wface {       /* 32 bytes; the material follows from the id */
	uint32_t zr;            /* depth at the reference pixel (window depth units) */
	int32_t za, zb;
	uint16_t id;            /* primitive id */
	int16_t xr, yr;         /* reference pixel */
	int16_t av[3];          /* Q14 */
	int8_t aa[3], ab[3];    /* slopes, 7 bits and a shared exponent */
	uint8_t sh;             /* zsh (low 4 bits), ash - 8 (high 4 bits) */
	uint8_t rc;             /* edge slots referring to the face (low 3 bits),
	                           inside count + 4 while a row is walked (high) */
} wface;

#define ZSH(f) ((unsigned)((f)->sh & 15u))
#define ASH(f) (8u + ((unsigned)(f)->sh >> 4))
static inline unsigned frefs(const wface *f) { return f->rc & 7u; }
static inline void frefs_add(wface *f, int d) { f->rc = (uint8_t)((f->rc & ~7u) | ((f->rc + (unsigned)d) & 7u)); }
static inline int fcnt(const wface *f) { return (int)(f->rc >> 3) - 4; }
static inline int fcnt_add(wface *f, int d)
{
	int c = fcnt(f) + d;
	f->rc = (uint8_t)((f->rc & 7u) | ((unsigned)(c + 4) << 3));
	return c;
}

/* An edge: x at the current row and its step per row (Q16 pixels), its last
** row, and the faces on its sides. A face slot holds the face's handle, with
** FACE_OUT set when the face lies left of the edge (the walk leaves it there). */
typedef struct wedge {
	int32_t x, dx;
	uint16_t last;
	uint16_t f[2];
	uint16_t aux;           /* pending: first row; active: last row's span face */
} wedge;

#define FACE_OUT 0x8000u
#define FACE_H(s) ((uint32_t)((s) & 0x7FFFu))

/* An active patch: header, then the line handles, the line reference counts and
** the sorted cell list (cell number, first row). */
typedef struct wpatch {
	const pl_patch *p;
	uint16_t next;          /* next active patch */
	uint16_t id, mat;
	uint8_t dir;            /* lines are s = const (0) or t = const (1) */
	uint8_t clip;           /* grid points are eye space: cells are clipped */
	uint8_t compact;        /* cells are (uint8 cell, uint8 row - cbase) */
	uint8_t pad;
	int16_t cbase;
	uint32_t ncell, cur;    /* cells that enter; next to enter */
	uint32_t bytes;         /* size of this block */
} wpatch;

typedef struct wcell { uint16_t cell, y0; } wcell;

enum { AT_NONE = 0, AT_RGB, AT_NRM, AT_ST };

typedef struct finfo {
	uint16_t id, mat;
	uint32_t sub;
	pl_shading mode;
	const pl_patch *patch;  /* patches: flat normals, exact shading */
	int have_flat;          /* meshes, FLAT: colour below */
	pl_c15 flat[3];
} finfo;

typedef struct wk {
	pl_frame *fr;
	const pl_scene *sc;
	pl_yscan ys;
	pl_pool pool;
	uint32_t n;                 /* dice */
	int32_t *bw;                /* 8 weights per dice parameter: B_k, B_k' / 3 */
	pl_vec3 (*eye)[4];          /* eye-space control points of patch eye_of */
	const pl_patch *eye_of;     /* (one patch's cells enter in a run: they hit) */
	uint32_t *obj_first;        /* first primitive of each object, nobj + 1 */
	pl_nvec3 **cn;              /* per object: corner normals, or NULL */
	/* arrays in the pool */
	uint32_t ael_h, pres_h, new_h, eo_h;
	uint16_t *ael, *pres, *fresh;   /* AEL, present faces, entering edges */
	uint16_t *eo;               /* faces left before they entered (see face_on) */
	uint32_t nael, cael, npres, cpres, nnew, cnew, neo, ceo;
	uint16_t *bucket;           /* per sub-row: the pending edges that enter there */
	int fast_rgb;               /* emission from the colour planes: 1 Gouraud, 2 flat */
	int kind;                   /* attribute kind of every face, or -1 (mixed) */
	int transp;                 /* some material transmits light */
	uint32_t ord_h, cord;       /* the present faces in depth order (transparency) */
	uint16_t *ord;
	int mode;                   /* and its shading mode */
	uint32_t patches;           /* active patch list */
	int warnock;                /* Warnock: triangles instead of edges */
	pl_tri_sink sink;           /* pl_scene_triangles(): eye-space triangles go here */
	void *sink_ctx;
	uint32_t tris;              /* Warnock: the band's triangles (list) */
	int32_t band_lo;            /* Warnock: first row of the band */
	int emitted;                /* Warnock: a line has gone out */
	int32_t row;                /* sub-row being scanned (aa per row; = the row when aa is 1) */
	int32_t prow;               /* the row (of the image) it belongs to */
	int32_t naa;                /* sub-rows per row: opts->aa */
	int32_t vrows;              /* height * naa */
	pl_c15 *aa_rgb;             /* aa with transparency: colours of a piece, 3 per pixel */
	uint16_t *aa_cov;           /* and their coverage */
	int32_t last_row;           /* previous row of this pass, -1 at its start */
	uint32_t changed;           /* edges entered / left / reordered this row */
	int err;
	pl_stats *st;
} wk;

static inline wface *FACE(const wk *w, uint32_t h) { return pl_pool_ptr(&w->pool, h); }

/* Object o of the scene is a mesh (always false in a build without meshes, so
** the compiler drops the mesh code; setup() refuses such scenes there). */
#define IS_MESH(w, o) (PL_WITH_MESHES && (w)->sc->obj[o].mesh != NULL)
static inline wedge *EDGE(const wk *w, uint32_t h) { return pl_pool_ptr(&w->pool, h); }

/* ---- small helpers ----------------------------------------------------- */

static pl_vec3 fast_eye(const pl_camera *c, pl_vec3 p);
static void eye16(const wk *w, const pl_patch *p, pl_vec3 e[4][4]);
static int fast_y(const pl_camera *c, pl_vec3 e, pl_q16 *y);

/* floor(v / 2^n), and v / 2^n rounded to nearest with ties up (n >= 1). GCC
** and clang define >> of a negative value as the arithmetic shift (as fast.h's
** pl_fsar): one instruction; other compilers get pl_asr64(). */
static inline int64_t sar64(int64_t v, unsigned n)
{
#if defined(__GNUC__)
	return v >> n;
#else
	return pl_asr64(v, n);
#endif
}

static inline int64_t rnd64(int64_t v, unsigned n)
{
	return sar64(v + ((int64_t)1 << (n - 1)), n);
}

static inline int64_t clamp64(int64_t v, int64_t lo, int64_t hi)
{
	return v < lo ? lo : v > hi ? hi : v;
}

static inline int32_t sat32(int64_t v)
{
	return (int32_t)clamp64(v, INT32_MIN, INT32_MAX);
}

static inline int64_t pow2(unsigned s)
{
	return (int64_t)1 << s;
}

/* An int32 value held in the machine's natural width: 64-bit hosts keep 64-bit
** operands (no sign extensions), 32-bit cores get one 32 x 32 -> 64-bit
** product per multiplication. The values are the same, so are the results.
** W_NARROW (1 or 0) overrides. */
#ifndef W_NARROW
#if defined(UINTPTR_MAX) && UINTPTR_MAX > 0xFFFFFFFFu
#define W_NARROW 0
#else
#define W_NARROW 1
#endif
#endif
#if W_NARROW
typedef int32_t wnat;
#else
typedef int64_t wnat;
#endif

static inline int64_t floor_div(int64_t a, int64_t d)
{
	int64_t q = a / d;
	return (a % d != 0 && (a < 0) != (d < 0)) ? q - 1 : q;
}

/* Sub-rows: row r has naa of them, sub-row v = r naa + k with its centre at
** y = (2 v + 1) / (2 naa) pixels; with naa = 1 they are the rows and their pixel
** centres. The first sub-row whose centre is at or below y (Q16 pixels): */
static inline int32_t sub_first(const wk *w, int64_t y)
{
	int64_t num = y * 2 * w->naa - PL_Q16_ONE;
	return (int32_t)clamp64(sar64(num + 2 * PL_Q16_ONE - 1, 17), -(INT32_MAX / 2), INT32_MAX / 2);
}

/* The first and last row with a sub-row centre in [y, ...) or (..., y). */
static inline int32_t row_first(const wk *w, int64_t y)
{
	return (int32_t)floor_div(sub_first(w, y), w->naa);
}

static inline int32_t row_last(const wk *w, int64_t y)
{
	return (int32_t)floor_div((int64_t)sub_first(w, y) - 1, w->naa);
}

/* The smallest s such that every |v[i]| >> s < 2^30. */
static inline unsigned shift30(const int64_t v[3])
{
	uint64_t m = (uint64_t)(v[0] < 0 ? -v[0] : v[0]) | (uint64_t)(v[1] < 0 ? -v[1] : v[1]) |
	             (uint64_t)(v[2] < 0 ? -v[2] : v[2]);
	return m < (uint64_t)1 << 30 ? 0u : 34u - (unsigned)__builtin_clzll(m);
}

static int grow_slow(wk *w, uint32_t *h, uint16_t **ptr, uint32_t *cap, uint32_t need)
{
	uint32_t nc, nh;
	if (need <= *cap)
		return 0;
	nc = *cap ? *cap * 2 : 64;
	while (nc < need)
		nc *= 2;
	nh = pl_pool_alloc(&w->pool, (size_t)nc * sizeof(uint16_t));
	if (!nh)
		return PL_ERR_NOMEM;
	if (*h) {
		/* the old block (64 * 2^k entries: a multiple of a face record) goes
		** back as face-sized blocks, which the active set keeps asking for,
		** rather than in a size only this array would ever ask for again */
		uint32_t k, fu = (uint32_t)((sizeof(wface) + PL_POOL_UNIT - 1) / PL_POOL_UNIT);
		size_t ob = (size_t)*cap * sizeof(uint16_t);
		memcpy(pl_pool_ptr(&w->pool, nh), *ptr, ob);
		if (ob % (fu * PL_POOL_UNIT) == 0) {
			for (k = 0; k < ob / (fu * PL_POOL_UNIT); k++)
				pl_pool_free(&w->pool, *h + k * fu, sizeof(wface));
		} else {
			pl_pool_free(&w->pool, *h, ob);
		}
	}
	*h = nh;
	*ptr = pl_pool_ptr(&w->pool, nh);
	*cap = nc;
	return 0;
}

/* Room for `need` entries in the array *ptr (capacity *cap, pool block *h),
** doubling; the usual case (room already) without a call. */
static inline int grow(wk *w, uint32_t *h, uint16_t **ptr, uint32_t *cap, uint32_t need)
{
	return need <= *cap ? 0 : grow_slow(w, h, ptr, cap, need);
}

static int attr_kind(pl_shading mode, int patch)
{
	switch (mode) {
	case PL_SHADE_GOURAUD: return AT_RGB;
	case PL_SHADE_PHONG: return AT_NRM;
	case PL_SHADE_EXACT: return AT_ST;
	default: return patch ? AT_ST : AT_NONE;   /* FLAT: patches keep (s, t) */
	}
}

static int nattr_of(int kind)
{
	return kind == AT_NONE ? 0 : kind == AT_ST ? 2 : 3;
}

static uint32_t pack_attrs(int kind, const int32_t a[3])
{
	int k;
	uint32_t v = 0;
	if (kind == AT_RGB) {
		for (k = 0; k < 3; k++) {
			int64_t c = rnd64(a[k], 20);               /* Q30 -> 10 bits */
			v |= (uint32_t)(c < 0 ? 0 : c > 1023 ? 1023 : c) << (10 * k);
		}
	} else if (kind == AT_NRM) {
		for (k = 0; k < 3; k++) {
			int64_t c = pl_rshr64((int64_t)a[k] * 511, 30);   /* [-1, 1] -> +-511 */
			v |= ((uint32_t)(c < -511 ? -511 : c > 511 ? 511 : c) & 1023u) << (10 * k);
		}
	} else if (kind == AT_ST) {
		for (k = 0; k < 2; k++) {
			int64_t c = pl_rshr64(a[k], 14);           /* Q30 [0, 1] -> 16 bits */
			v |= (uint32_t)(c < 0 ? 0 : c > 65535 ? 65535 : c) << (16 * k);
		}
	}
	return v;
}

static void unpack_attrs(int kind, uint32_t v, int32_t a[3])
{
	int k;
	a[0] = a[1] = a[2] = 0;
	if (kind == AT_RGB) {
		for (k = 0; k < 3; k++) {
			int32_t c = (int32_t)((v >> (10 * k)) & 1023u);
			a[k] = c * 1049601;                         /* c / 1023 in Q30 */
		}
	} else if (kind == AT_NRM) {
		for (k = 0; k < 3; k++) {
			int32_t c = (int32_t)((v >> (10 * k)) & 1023u);
			if (c > 511)
				c -= 1024;
			a[k] = c * 2101253;                         /* c / 511 in Q30 */
		}
	} else if (kind == AT_ST) {
		for (k = 0; k < 2; k++) {
			int32_t c = (int32_t)((v >> (16 * k)) & 65535u);
			a[k] = c == 65535 ? PL_Q30_ONE : c * 16384;
		}
	}
}

/* ---- faces and edges ----------------------------------------------------- */

static void free_face_ref(wk *w, uint32_t fh)
{
	wface *f = FACE(w, fh);
	frefs_add(f, -1);
	if (frefs(f) == 0)
		pl_pool_free(&w->pool, fh, sizeof(wface));
}

static void free_edge(wk *w, uint32_t eh)
{
	wedge *e = EDGE(w, eh);
	if (e->f[0])
		free_face_ref(w, FACE_H(e->f[0]));
	if (e->f[1])
		free_face_ref(w, FACE_H(e->f[1]));
	pl_pool_free(&w->pool, eh, sizeof(wedge));
}

/* x of edge e at row r (its first row r0, x there x0). */
static inline int32_t edge_x_at(int32_t x0, int32_t dx, int32_t r0, int32_t r)
{
	return sat32((int64_t)x0 + (int64_t)(r - r0) * dx);
}

/* The first sub-row of this pass at or after sub-row r (fields skip rows). */
static inline int32_t pass_row(const wk *w, int32_t r)
{
	int32_t y = r / w->naa;
	if (w->ys.step == 1 || ((y - w->ys.first) & 1) == 0)
		return r;
	return (y + 1) * w->naa;
}

/* Pending edges wait in the bucket of the sub-row where this pass reaches them
** (a list through aux), x already stepped there: entering costs nothing per
** row. An edge the pass never reaches stays carved until the pool's reset (a
** neighbouring cell may still add its face to it meanwhile). */
static int pend_push(wk *w, uint32_t eh)
{
	wedge *e = EDGE(w, eh);
	int32_t r = pass_row(w, e->aux);
	if (r >= w->vrows)
		return 0;
	e->x = edge_x_at(e->x, e->dx, e->aux, r);
	e->aux = w->bucket[r];
	w->bucket[r] = (uint16_t)eh;
	return 0;
}

/* An array of `el`-byte entries in the pool, grown by doubling from `first` to
** hold `need`: the (moved) array, or NULL when the pool is exhausted. */
static void *grow_any(wk *w, uint32_t *h, void *old, uint32_t *cap, uint32_t need, size_t el,
                      uint32_t first)
{
	uint32_t nc, nh;
	for (nc = *cap ? 2 * *cap : first; nc < need; nc *= 2)
		;
	if (!(nh = pl_pool_alloc(&w->pool, (size_t)nc * el)))
		return NULL;
	if (*h) {
		memcpy(pl_pool_ptr(&w->pool, nh), old, (size_t)*cap * el);
		pl_pool_free(&w->pool, *h, (size_t)*cap * el);
	}
	*h = nh;
	*cap = nc;
	return pl_pool_ptr(&w->pool, nh);
}

/* The pixel where edge x (Q16) starts to count, clamped to [0, width]. */
static inline uint32_t edge_px(const wk *w, int32_t x)
{
	int32_t p = pl_px_ceil(x);
	return (uint32_t)(p < 0 ? 0 : p > w->fr->width ? w->fr->width : p);
}

/* Puts an edge whose first row has come into the AEL at the current row, or drops
** it when its last row has passed too. */
static int edge_activate(wk *w, uint32_t eh)
{
	wedge *e = EDGE(w, eh);
	int err;
	if ((int32_t)e->last < w->row) {
		free_edge(w, eh);
		return 0;
	}
	e->x = edge_x_at(e->x, e->dx, e->aux, w->row);
	/* new edges are sorted among themselves by pixel (kept in aux until the
	** walk), then merged into the AEL */
	e->aux = (uint16_t)edge_px(w, e->x);
	if ((err = grow(w, &w->new_h, &w->fresh, &w->cnew, w->nnew + 1)))
		return err;
	w->fresh[w->nnew++] = (uint16_t)eh;
	w->changed++;
	return 0;
}

/* The edges of this sub-row's bucket enter (or go, when already past). */
static int ael_enter(wk *w)
{
	uint32_t eh = w->bucket[w->row];
	int err;
	w->bucket[w->row] = 0;
	while (eh) {
		wedge *e = EDGE(w, eh);
		uint32_t nx = e->aux;
		e->aux = (uint16_t)w->row;   /* x is this row's already */
		if ((err = edge_activate(w, eh)))
			return err;
		eh = nx;
	}
	return 0;
}

/* Creates the edge a-b (any order) with up to two face slots; *out (if not NULL)
** gets its handle, or 0 when no row crosses it. */
static int add_edge_h(wk *w, const wvert *a, const wvert *b, uint32_t s0, uint32_t s1,
                      uint32_t *out)
{
	const wvert *t = a, *u = b;
	int32_t r0, r1;
	int64_t dy, dxt;
	uint32_t eh;
	wedge *e;
	if (a->y == b->y)
		return 0;                        /* horizontal: no row crosses it */
	if (a->y > b->y) {
		t = b;
		u = a;
	}
	r0 = sub_first(w, t->y);
	r1 = sub_first(w, u->y) - 1;
	if (r0 < 0)
		r0 = 0;
	if (r1 >= w->vrows)
		r1 = w->vrows - 1;
	if (r1 < r0 || r1 < w->row)
		return 0;
	if (!(eh = pl_pool_alloc(&w->pool, sizeof(wedge))))
		return PL_ERR_NOMEM;
	if (out)
		*out = eh;
	e = EDGE(w, eh);
	dy = (int64_t)u->y - t->y;
	dxt = (int64_t)u->x - t->x;
	/* x at the centre of row r0, and per row */
	{
		/* x at the centre of sub-row r0: x_top + (yc - y_top) dxt / dy with
		** naa (yc - y_top) = dn exactly; dy > 0, |dn / naa * dxt| < 2^62 */
		int64_t dn = (2 * (int64_t)r0 + 1) * (PL_Q16_ONE / 2) - (int64_t)w->naa * t->y;
		if (w->naa == 1) {
			/* the same quotients without the sub-row split (q = dn, r = 0) */
			e->x = sat32((int64_t)t->x + dn * dxt / dy);
			e->dx = sat32(dxt * PL_Q16_ONE / dy);
		} else {
			int64_t q = dn / w->naa, r = dn % w->naa;
			e->x = sat32((int64_t)t->x + (q * dxt + r * dxt / w->naa) / dy);
			e->dx = sat32(dxt * PL_Q16_ONE / (dy * w->naa));
		}
	}
	e->last = (uint16_t)r1;
	e->f[0] = (uint16_t)s0;
	e->f[1] = (uint16_t)s1;
	e->aux = (uint16_t)r0;
	if (s0)
		frefs_add(FACE(w, FACE_H(s0)), 1);
	if (s1)
		frefs_add(FACE(w, FACE_H(s1)), 1);
	if (r0 <= w->row)
		return edge_activate(w, eh);
	return pend_push(w, eh);
}

static int add_edge(wk *w, const wvert *a, const wvert *b, uint32_t s0, uint32_t s1)
{
	return add_edge_h(w, a, b, s0, s1, NULL);
}

/* Slot of face fh for edge a-b when the face's third vertex is c: FACE_OUT when
** the face lies left of the edge (directed downwards in the image). */
static uint32_t face_slot(uint32_t fh, const wvert *a, const wvert *b, const wvert *c)
{
	const wvert *t = a, *u = b;
	int64_t ux, uy, cx, cy, cr;
	if (!fh)
		return 0;
	if (a->y > b->y) {
		t = b;
		u = a;
	}
	ux = pl_rshr64((int64_t)u->x - t->x, 8);
	uy = pl_rshr64((int64_t)u->y - t->y, 8);
	cx = pl_rshr64((int64_t)c->x - t->x, 8);
	cy = pl_rshr64((int64_t)c->y - t->y, 8);
	cr = ux * cy - uy * cx;
	/* cr < 0: c is right of the downward edge, the face starts here */
	return cr < 0 ? fh : (fh | FACE_OUT);
}

/* Twice the signed area of triangle a, b, c (Q32 pixels^2), exact: the
** vertices are in the guard band (|x|, |y| < 2^30), so each product < 2^62. */
static inline int64_t tri_area(const wvert *a, const wvert *b, const wvert *c)
{
	return ((int64_t)b->x - a->x) * ((int64_t)c->y - a->y) -
	       ((int64_t)b->y - a->y) * ((int64_t)c->x - a->x);
}

/* face_slot() for edge a-b of a face whose corners a, b, c (in this order)
** have twice the area `area`, exact: face_slot's cross product is the area
** when a is the upper end and minus it otherwise. */
static inline uint32_t face_slot_a(uint32_t fh, const wvert *a, const wvert *b, int64_t area)
{
	if (!fh)
		return 0;
	return (a->y > b->y ? area > 0 : area < 0) ? fh : (fh | FACE_OUT);
}

/* q * 2^k / d as trunc(a / d) 2^k + trunc((a % d) 2^k / d): |a % d| < |d|, so
** (a % d) 2^k fits when |d| 2^k < 2^63. Saturated to +-lim. */
static inline int64_t scaled_div(int64_t a, int64_t d, unsigned k, int64_t lim)
{
	int64_t q = a / d, r = a % d;
	if (q > (lim >> k) || q < -(lim >> k))
		return q > 0 ? lim : -lim;
	return clamp64(q * pow2(k) + r * pow2(k) / d, -lim, lim);
}


/* 2^30 / sqrt(x) at the middles x = (i + 1/2) / 64 of [1/4, 1), i = 16..63. */
static const uint32_t rsq_tab[48] = {
	2114695713u, 2053387115u, 1997119227u, 1945237133u, 1897199172u, 1852552937u,
	1810917218u, 1771968208u, 1735428857u, 1701060526u, 1668656406u, 1638036256u,
	1609042172u, 1581535151u, 1555392273u, 1530504391u, 1506774204u, 1484114654u,
	1462447584u, 1441702596u, 1421816090u, 1402730445u, 1384393311u, 1366757007u,
	1349778000u, 1333416450u, 1317635818u, 1302402522u, 1287685637u, 1273456629u,
	1259689126u, 1246358707u, 1233442724u, 1220920139u, 1208771378u, 1196978204u,
	1185523604u, 1174391680u, 1163567563u, 1153037323u, 1142787899u, 1132807028u,
	1123083182u, 1113605518u, 1104363818u, 1095348453u, 1086550331u, 1077960865u,
};

/* c / |c| in Q30 for the grid's normals and view directions, which end up in
** 10-bit colours or normals (pack_attrs): the components are first cut to 15
** bits relative to the largest (component error <= 2^-14), then 1 / sqrt of their
** square sum (in [2^28, 3 2^30)) comes from the table and two Newton steps
** (relative error < 2^-20), all in 32 x 32 -> 64-bit products. Returns 0, or -1
** for the zero vector. */
static inline pl_q30 unit_comp(uint32_t b, uint32_t r, unsigned k, int64_t sgn)
{
	uint32_t v = (uint32_t)(((uint64_t)b * r + ((uint64_t)1 << (k - 1))) >> k);
	v = v > (uint32_t)PL_Q30_ONE ? (uint32_t)PL_Q30_ONE : v;
	return sgn < 0 ? -(pl_q30)v : (pl_q30)v;
}

static int unit_fast(int64_t x, int64_t y, int64_t z, pl_nvec3 *out)
{
	uint64_t ax = x < 0 ? (uint64_t)0 - (uint64_t)x : (uint64_t)x;
	uint64_t ay = y < 0 ? (uint64_t)0 - (uint64_t)y : (uint64_t)y;
	uint64_t az = z < 0 ? (uint64_t)0 - (uint64_t)z : (uint64_t)z;
	uint32_t bx, by, bz, sq, sn, r, r2, xr2;
	unsigned bits, rs, ls, e, k;
	if ((ax | ay | az) == 0)
		return -1;
	bits = 64u - (unsigned)__builtin_clzll(ax | ay | az);
	rs = bits > 15 ? bits - 15 : 0;
	ls = bits > 15 ? 0 : 15 - bits;
	bx = (uint32_t)(ax >> rs) << ls;
	by = (uint32_t)(ay >> rs) << ls;
	bz = (uint32_t)(az >> rs) << ls;
	sq = bx * bx + by * by + bz * bz;                       /* [2^28, 3 2^30) */
	e = (unsigned)__builtin_clz(sq) & ~1u;                  /* 0 or 2 */
	sn = sq << e;                                           /* x = sn / 2^32 in [1/4, 1) */
	r = rsq_tab[(sn >> 26) - 16];                           /* 2^30 / sqrt(x), Q30 */
	/* twice r (3 - x r^2) / 2: r^2 in Q29 (< 2^32), x r^2 in Q30, near 2^30 */
	r2 = (uint32_t)(((uint64_t)r * r) >> 31);
	xr2 = (uint32_t)(((uint64_t)sn * r2) >> 31);
	r = (uint32_t)(((uint64_t)r * (3u * (1u << 30) - xr2)) >> 31);
	r2 = (uint32_t)(((uint64_t)r * r) >> 31);
	xr2 = (uint32_t)(((uint64_t)sn * r2) >> 31);
	r = (uint32_t)(((uint64_t)r * (3u * (1u << 30) - xr2)) >> 31);
	/* c_i / |c| = b_i r 2^(e/2 - 46) in Q30: b_i r 2^(e/2 - 16) */
	k = 16u - e / 2u;
	out->x = unit_comp(bx, r, k, x);
	out->y = unit_comp(by, r, k, y);
	out->z = unit_comp(bz, r, k, z);
	return 0;
}

/* Fills the planes of face f from three vertices; returns 0, or 1 when the
** triangle has no area at 1/16 pixel (it covers no pixel centre then). Slopes
** come from Cramer's rule at 1/16 pixel (y in sub-rows): |dx| < 2^20, |dy| < 2^26
** in the guard band, so det < 2^47, depth terms < 2^59 and attribute terms < 2^58. */
#if defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define W_INLINE static inline __attribute__((always_inline))
#else
#define W_INLINE static inline
#endif

W_INLINE int planes_n(wface *f, const wvert *v0, const wvert *v1, const wvert *v2, int na,
                      int32_t naa)
{
	/* y in sub-rows (naa per row): the plane's y unit is one sub-row. The
	** operands are 32-bit where the guard band bounds them (|ex| < 2^20,
	** |ey| < 2^26, |dxq| <= 2^16, |dyq| <= 2^22), so a 32-bit core multiplies
	** them with one 32 x 32 -> 64-bit product each. */
	wnat ex1 = (wnat)rnd64((int64_t)v1->x - v0->x, 12);
	wnat ey1 = (wnat)rnd64(((int64_t)v1->y - v0->y) * naa, 12);
	wnat ex2 = (wnat)rnd64((int64_t)v2->x - v0->x, 12);
	wnat ey2 = (wnat)rnd64(((int64_t)v2->y - v0->y) * naa, 12);
	int64_t det = (int64_t)ex1 * ey2 - (int64_t)ex2 * ey1, g0, g1;
	int32_t xr, yr, ga[6];
	wnat dxq, dyq;
	uint32_t m;
	unsigned s;
	int k;
	if (det == 0)
		return 1;
	/* v0 is in the guard band: its pixel fits 16 bits */
	xr = (int32_t)sar64(v0->x, 16);
	yr = (int32_t)sar64(v0->y, 16);
	f->xr = (int16_t)xr;
	f->yr = (int16_t)yr;
	/* reference pixel centre - v0, Q16 (within a pixel) */
	dxq = (wnat)((int64_t)xr * PL_Q16_ONE + PL_Q16_ONE / 2 - v0->x);
	dyq = (wnat)(((int64_t)yr * PL_Q16_ONE - v0->y) * naa + PL_Q16_ONE / 2);
	{
		/* depth * 2^8 per pixel = (cross term / det) * 16 * 2^8 */
		int64_t dz1 = (int64_t)v1->z - v0->z, dz2 = (int64_t)v2->z - v0->z;
		uint64_t mz;
		g0 = scaled_div(dz1 * ey2 - dz2 * ey1, det, 12, (int64_t)1 << 40);
		g1 = scaled_div(dz2 * ex1 - dz1 * ex2, det, 12, (int64_t)1 << 40);
		/* the shift that brings both into int32 (s <= 9) */
		mz = (uint64_t)(g0 < 0 ? -g0 : g0) | (uint64_t)(g1 < 0 ? -g1 : g1);
		s = mz <= (uint64_t)INT32_MAX ? 0u : 33u - (unsigned)__builtin_clzll(mz);
		f->sh = (uint8_t)s;
		f->za = (int32_t)(s ? rnd64(g0, s) : g0);
		f->zb = (int32_t)(s ? rnd64(g1, s) : g1);
		/* |g| <= 2^40, |dxq| <= 2^16, |dyq| <= 2^22 */
		f->zr = (uint32_t)clamp64((int64_t)v0->z + sar64(g0 * dxq + g1 * dyq + ((int64_t)1 << 23), 24),
		                          0, UINT32_MAX);
	}
	m = 0;
	for (k = 0; k < na; k++) {
		/* Q30 per pixel = (cross term / det) * 16: |a| < 2^58, so a * 16 fits */
		int64_t d1 = (int64_t)v1->a[k] - v0->a[k], d2 = (int64_t)v2->a[k] - v0->a[k];
		int32_t a = (int32_t)clamp64((d1 * ey2 - d2 * ey1) * 16 / det, -INT32_MAX, INT32_MAX);
		int32_t b = (int32_t)clamp64((d2 * ex1 - d1 * ex2) * 16 / det, -INT32_MAX, INT32_MAX);
		ga[2 * k] = a;
		ga[2 * k + 1] = b;
		m |= (uint32_t)(a < 0 ? -a : a) | (uint32_t)(b < 0 ? -b : b);
	}
	/* the shared exponent: the smallest s >= 8 with every |slope| >> s <= 127
	** (slopes under 2^-15 per pixel are lost, < 1e-4 a frame); s <= 24 */
	s = m < 1u << 15 ? 8u : 25u - (unsigned)__builtin_clz(m);
	f->sh = (uint8_t)(f->sh | ((s - 8) << 4));
	for (k = 0; k < na; k++) {
		int64_t v = (int64_t)v0->a[k] + sar64((int64_t)ga[2 * k] * dxq + (int64_t)ga[2 * k + 1] * dyq, 16);
		f->av[k] = (int16_t)clamp64(rnd64(v, 16), -32767, 32767);
		f->aa[k] = (int8_t)clamp64(rnd64(ga[2 * k], s), -127, 127);
		f->ab[k] = (int8_t)clamp64(rnd64(ga[2 * k + 1], s), -127, 127);
	}
	for (; k < 3; k++)
		f->av[k] = f->aa[k] = f->ab[k] = 0;
	return 0;
}

/* The usual case (three attributes, one sub-row a row) with constant loop
** bounds, so the compiler unrolls it. */
static int face_planes(wface *f, const wvert *v0, const wvert *v1, const wvert *v2, int na,
                       int32_t naa)
{
#if !defined(__OPTIMIZE_SIZE__)
	if (na == 3 && naa == 1)
		return planes_n(f, v0, v1, v2, 3, 1);
#endif
	return planes_n(f, v0, v1, v2, na, naa);
}

/* A constant colour for a FLAT face (attributes hold it, slopes 0). */
static void face_const(wface *f, const pl_c15 c[3])
{
	int k;
	f->sh = (uint8_t)(f->sh & 15u);
	for (k = 0; k < 3; k++) {
		f->av[k] = (int16_t)(c[k] >> 1);
		f->aa[k] = f->ab[k] = 0;
	}
}

/* Flat colour of a patch triangle: the surface normal at its parametric centre. */
static void patch_flat_colour(wk *w, const finfo *fi, const wvert *v0, const wvert *v1,
                              const wvert *v2, pl_c15 out[3])
{
	pl_frame *fr = w->fr;
	pl_q30 s = (pl_q30)(((int64_t)v0->a[0] + v1->a[0] + v2->a[0]) / 3);
	pl_q30 t = (pl_q30)(((int64_t)v0->a[1] + v1->a[1] + v2->a[1]) / 3);
	pl_patch_point pt;
	pl_nvec3 nw;
	pl_vec3 pe;
	pl_patch_eval(fi->patch, s, t, 2, &pt);
	if (pl_patch_point_normal(&pt, &nw))
		nw = (pl_nvec3){ 0, 0, PL_Q30_ONE };
	if (pl_camera_to_eye(&fr->cam, pt.d[0][0], &pe))
		pe = pl_vec3_make(0, 0, -PL_Q16_ONE);
	pl_shade_facing(&fr->shader, &fr->scene->mat[fi->mat], pl_camera_dir_to_eye(&fr->cam, nw), pe, out);
}

/* Adds the fan v[0], v[i], v[i + 1] of a convex polygon (m >= 3 projected
** vertices): one face per triangle with area, boundary edges with one face, the
** diagonals v[0]-v[i] shared by their two triangles. */
/* Warnock's triangles: the face and the projected corners. */
typedef struct wtri {
	uint16_t face, next;
	int16_t last, pad;
	pl_q16 x[3], y[3];
} wtri;

static int add_tri(wk *w, uint32_t fh, const wvert *a, const wvert *b, const wvert *c)
{
	pl_q16 ylo = a->y, yhi = a->y;
	int32_t r0, r1;
	uint32_t h;
	wtri *t;
	ylo = b->y < ylo ? b->y : ylo;
	ylo = c->y < ylo ? c->y : ylo;
	yhi = b->y > yhi ? b->y : yhi;
	yhi = c->y > yhi ? c->y : yhi;
	r0 = sub_first(w, ylo);
	r1 = sub_first(w, yhi) - 1;
	if (r1 < r0 || r1 < w->band_lo || r0 >= w->fr->height)
		return 0;
	if (!(h = pl_pool_alloc(&w->pool, sizeof(wtri))))
		return PL_ERR_NOMEM;
	t = pl_pool_ptr(&w->pool, h);
	t->face = (uint16_t)fh;
	t->last = (int16_t)(r1 >= w->fr->height ? w->fr->height - 1 : r1);
	t->x[0] = a->x; t->x[1] = b->x; t->x[2] = c->x;
	t->y[0] = a->y; t->y[1] = b->y; t->y[2] = c->y;
	t->next = (uint16_t)w->tris;
	w->tris = h;
	frefs_add(FACE(w, fh), 1);
	return 0;
}

static int add_fan(wk *w, const wvert *v, int m, const finfo *fi)
{
	uint32_t fh[PL_MAX_POLY_VERTS];
	int i, err, na = nattr_of(attr_kind(fi->mode, fi->patch != NULL));
	if (m < 3)
		return 0;
	for (i = 1; i + 1 < m; i++) {
		wface *f;
		uint32_t h = pl_pool_alloc(&w->pool, sizeof(wface));
		fh[i] = 0;
		if (!h)
			return PL_ERR_NOMEM;
		f = FACE(w, h);
		if (face_planes(f, &v[0], &v[i], &v[i + 1], fi->mode == PL_SHADE_FLAT ? 0 : na, w->naa)) {
			pl_pool_free(&w->pool, h, sizeof(wface));
			continue;
		}
		f->id = fi->id;
		f->rc = 4u << 3;   /* no edges yet, count 0 */
		if (fi->mode == PL_SHADE_FLAT) {
			pl_c15 c[3];
			if (fi->patch)
				patch_flat_colour(w, fi, &v[0], &v[i], &v[i + 1], c);
			else
				memcpy(c, fi->flat, sizeof c);
			face_const(f, c);
		}
		fh[i] = h;
	}
	if (w->warnock) {
		for (i = 1; i + 1 < m; i++)
			if (fh[i] && (err = add_tri(w, fh[i], &v[0], &v[i], &v[i + 1])))
				return err;
		for (i = 1; i + 1 < m; i++)
			if (fh[i] && frefs(FACE(w, fh[i])) == 0)
				pl_pool_free(&w->pool, fh[i], sizeof(wface));
		return 0;
	}
	/* boundary edges: (v0, v1) of triangle 1, (v[i], v[i+1]) of triangle i,
	** (v[m-1], v0) of triangle m-2 */
	for (i = 0; i < m; i++) {
		int t = i == 0 ? 1 : i == m - 1 ? m - 2 : i;
		const wvert *a = &v[i], *b = &v[(i + 1) % m];
		const wvert *c = i == 0 ? &v[2] : i == m - 1 ? &v[m - 2] : &v[0];
		uint32_t s = face_slot(fh[t], a, b, c);
		if (s && (err = add_edge(w, a, b, s, 0)))
			return err;
	}
	for (i = 2; i + 1 < m; i++) {
		uint32_t s0 = face_slot(fh[i - 1], &v[0], &v[i], &v[i - 1]);
		uint32_t s1 = face_slot(fh[i], &v[0], &v[i], &v[i + 1]);
		if ((s0 || s1) && (err = add_edge(w, &v[0], &v[i], s0 ? s0 : s1, s0 ? s1 : 0)))
			return err;
	}
	/* faces no edge refers to (all their edges horizontal or past) */
	for (i = 1; i + 1 < m; i++)
		if (fh[i] && frefs(FACE(w, fh[i])) == 0)
			pl_pool_free(&w->pool, fh[i], sizeof(wface));
	return 0;
}

/* A cell's quad v[0..3] (a, b, c, d) as add_fan() makes it, with its four
** boundary edges shared with the neighbouring cells of the patch: seg[k] is the
** waiting-edge slot of segment v[k]-v[k+1]. The first cell of a segment creates
** the edge and leaves its handle there; the second adds its face to that record
** (both would compute the same x from the same vertices) and clears the slot.
** The edge is still alive then: a cell enters at or before the first row of
** each of its segments, and an edge lives until past its last row. */
static int add_cell(wk *w, const wvert *v, const finfo *fi, uint16_t *const seg[4])
{
	uint32_t fh[3];
	int64_t ar[3];
	int i, err, na = nattr_of(attr_kind(fi->mode, 1));
	for (i = 1; i <= 2; i++) {
		wface *f;
		uint32_t h = pl_pool_alloc(&w->pool, sizeof(wface));
		fh[i] = 0;
		if (!h)
			return PL_ERR_NOMEM;
		f = FACE(w, h);
		if (face_planes(f, &v[0], &v[i], &v[i + 1], fi->mode == PL_SHADE_FLAT ? 0 : na, w->naa)) {
			pl_pool_free(&w->pool, h, sizeof(wface));
			continue;
		}
		f->id = fi->id;
		f->rc = 4u << 3;
		if (fi->mode == PL_SHADE_FLAT) {
			pl_c15 c[3];
			patch_flat_colour(w, fi, &v[0], &v[i], &v[i + 1], c);
			face_const(f, c);
		}
		fh[i] = h;
	}
	/* the orientation of each triangle once, exact: its three edges' slots */
	ar[1] = fh[1] ? tri_area(&v[0], &v[1], &v[2]) : 0;
	ar[2] = fh[2] ? tri_area(&v[0], &v[2], &v[3]) : 0;
	for (i = 0; i < 4; i++) {
		int t = i < 2 ? 1 : 2;
		const wvert *a = &v[i], *b = &v[(i + 1) & 3];
		/* a, b and the third corner are in the triangle's order */
		uint32_t s = face_slot_a(fh[t], a, b, ar[t]), eh = 0;
		if (!s)
			continue;
		if (*seg[i]) {
			/* the record's last row is the segment's; it is freed only once the
			** scan is past it, so it is alive (the handle not reused) while the
			** current row is not past it (fields skip rows: it may be) */
			int32_t r1 = sub_first(w, a->y > b->y ? a->y : b->y) - 1;
			wedge *e = EDGE(w, *seg[i]);
			if (r1 > w->vrows - 1)
				r1 = w->vrows - 1;
			if (r1 < w->row) {
				*seg[i] = 0;
				continue;            /* no row left for it: no edge either */
			}
			if (e->f[1] == 0) {
				e->f[1] = (uint16_t)s;
				frefs_add(FACE(w, FACE_H(s)), 1);
				*seg[i] = 0;
				continue;
			}
		}
		if ((err = add_edge_h(w, a, b, s, 0, &eh)))
			return err;
		*seg[i] = (uint16_t)eh;
	}
	{
		uint32_t s0 = face_slot_a(fh[1], &v[0], &v[2], -ar[1]);   /* v0, v2, v1 */
		uint32_t s1 = face_slot_a(fh[2], &v[0], &v[2], ar[2]);
		if ((s0 || s1) && (err = add_edge(w, &v[0], &v[2], s0 ? s0 : s1, s0 ? s1 : 0)))
			return err;
	}
	for (i = 1; i <= 2; i++)
		if (fh[i] && frefs(FACE(w, fh[i])) == 0)
			pl_pool_free(&w->pool, fh[i], sizeof(wface));
	return 0;
}

/* Clips eye-space vertices, projects them and adds the fan. */
static int add_clipped(wk *w, const cvert *in, int n, const finfo *fi)
{
	pl_clip_vert cin[PL_MAX_POLY_VERTS], out[PL_MAX_POLY_VERTS];
	wvert pv[PL_MAX_POLY_VERTS];
	int na = nattr_of(attr_kind(fi->mode, fi->patch != NULL)), i, m, k;
	for (i = 0; i < n; i++) {
		cin[i].e = in[i].e;
		for (k = 0; k < na; k++)
			cin[i].a[k] = in[i].a[k];
	}
	m = pl_clip_polygon(&w->fr->cam, cin, n, na, out);
	if (w->sink) {
		/* the fan of the clipped polygon, in eye space */
		for (i = 1; i + 1 < m; i++) {
			pl_clip_vert t[3];
			pl_tri_info ti;
			int err;
			t[0] = out[0];
			t[1] = out[i];
			t[2] = out[i + 1];
			memset(&ti, 0, sizeof ti);
			ti.id = fi->id;
			ti.mat = fi->mat;
			ti.sub = fi->sub + (uint32_t)i - 1;
			ti.mode = fi->mode;
			ti.patch = fi->patch;
			ti.kind = attr_kind(fi->mode, fi->patch != NULL);
			ti.nattr = na;
			if (fi->mode == PL_SHADE_FLAT) {
				if (fi->patch) {
					wvert a, b, c;
					a.a[0] = t[0].a[0]; a.a[1] = t[0].a[1];
					b.a[0] = t[1].a[0]; b.a[1] = t[1].a[1];
					c.a[0] = t[2].a[0]; c.a[1] = t[2].a[1];
					patch_flat_colour(w, fi, &a, &b, &c, ti.flat);
				} else {
					memcpy(ti.flat, fi->flat, sizeof ti.flat);
				}
			}
			if ((err = w->sink(w->sink_ctx, t, &ti)))
				return err;
		}
		return 0;
	}
	for (i = 0; i < m; i++) {
		if (pl_camera_project(&w->fr->cam, out[i].e, &pv[i].x, &pv[i].y, &pv[i].z))
			return 0;   /* clipping keeps this from happening */
		for (k = 0; k < 3; k++)
			pv[i].a[k] = k < na ? out[i].a[k] : 0;
	}
	return add_fan(w, pv, m, fi);
}

/* Attributes of an eye-space vertex with eye normal n and parameters st. */
static void vert_attrs(const wk *w, const finfo *fi, pl_vec3 e, pl_nvec3 n, const pl_q30 *st,
                       int32_t a[3])
{
	switch (attr_kind(fi->mode, fi->patch != NULL)) {
	case AT_RGB: {
		/* pl_shade_facing() with the view direction from unit_fast() */
		pl_c15 c[3];
		pl_nvec3 v;
		if (unit_fast(-(int64_t)e.x, -(int64_t)e.y, -(int64_t)e.z, &v))
			v = (pl_nvec3){ 0, 0, PL_Q30_ONE };
		if ((int64_t)n.x * v.x + (int64_t)n.y * v.y + (int64_t)n.z * v.z < 0)
			n = (pl_nvec3){ -n.x, -n.y, -n.z };
		pl_shade_point(&w->fr->shader, &w->sc->mat[fi->mat], n, v, e, c);
		a[0] = c[0] * 32768;
		a[1] = c[1] * 32768;
		a[2] = c[2] * 32768;
		break;
	}
	case AT_NRM:
		a[0] = n.x;
		a[1] = n.y;
		a[2] = n.z;
		break;
	case AT_ST:
		a[0] = st ? st[0] : 0;
		a[1] = st ? st[1] : 0;
		a[2] = 0;
		break;
	default:
		a[0] = a[1] = a[2] = 0;
		break;
	}
}

/* ---- primitives: numbering and row ranges -------------------------------- */

static void prim_locate(const wk *w, uint32_t k, uint32_t *o, uint32_t *i)
{
	uint32_t lo = 0, hi = w->sc->nobj;
	while (hi - lo > 1) {
		uint32_t mid = (lo + hi) / 2;
		if (w->obj_first[mid] <= k)
			lo = mid;
		else
			hi = mid;
	}
	*o = lo;
	*i = k - w->obj_first[lo];
}

/* The material of face f (from its primitive id). */
static const pl_material *face_mat(const wk *w, const wface *f)
{
	uint32_t o, i;
	const pl_object *ob;
	prim_locate(w, (uint32_t)f->id - 1, &o, &i);
	ob = &w->sc->obj[o];
	if (ob->mesh)
		return &w->sc->mat[ob->mesh->face_mat ? ob->mesh->face_mat[i] : ob->mesh->mat];
	return &w->sc->mat[ob->patches->patch_mat ? ob->patches->patch_mat[i] : ob->patches->mat];
}

/* Eye-space corners of mesh face f; 0 or PL_ERR_RANGE. */
static int face_eye(const wk *w, const pl_mesh *m, uint32_t f, pl_vec3 *e, int *n)
{
	uint32_t a = m->face_start[f], b = m->face_start[f + 1], k;
	const pl_camera *c = &w->fr->cam;
	for (k = a; k < b; k++) {
		pl_vec3 p = m->pos[m->vidx[k]];
		int64_t d0 = (int64_t)p.x - c->eye.x, d1 = (int64_t)p.y - c->eye.y, d2 = (int64_t)p.z - c->eye.z;
		/* pl_camera_to_eye() without its wide sum: with |d| < 2^31 and |rot| <=
		** 2^30 the three products sum below 2^63, and one rounding of the exact
		** sum is what it computes */
		if (d0 > -((int64_t)1 << 31) && d0 < ((int64_t)1 << 31) && d1 > -((int64_t)1 << 31) &&
		    d1 < ((int64_t)1 << 31) && d2 > -((int64_t)1 << 31) && d2 < ((int64_t)1 << 31)) {
			int64_t q[3];
			int i;
			for (i = 0; i < 3; i++) {
				q[i] = pl_rshr64(c->rot[i][0] * d0 + c->rot[i][1] * d1 + c->rot[i][2] * d2, 30);
				if (q[i] < INT32_MIN || q[i] > INT32_MAX)
					return PL_ERR_RANGE;
			}
			e[k - a] = pl_vec3_make((int32_t)q[0], (int32_t)q[1], (int32_t)q[2]);
		} else if (pl_camera_to_eye(c, p, &e[k - a])) {
			return PL_ERR_RANGE;
		}
	}
	*n = (int)(b - a);
	return 0;
}

/* Rows of a polygon in eye space: exact when every corner projects, else from
** the clipped polygon. Returns 0 or PL_YSCAN_SKIP. */
static int poly_rows(const wk *w, const pl_vec3 *e, int n, int32_t *y0, int32_t *y1)
{
	pl_q16 ymin = PL_Q16_MAX, ymax = PL_Q16_MIN;
	int i;
	for (i = 0; i < n; i++) {
		pl_q16 x, y;
		pl_depth d;
		if (pl_camera_project(&w->fr->cam, e[i], &x, &y, &d))
			break;
		if (y < ymin) ymin = y;
		if (y > ymax) ymax = y;
	}
	if (i < n) {
		pl_clip_vert cin[PL_MAX_POLY_VERTS], out[PL_MAX_POLY_VERTS];
		int m;
		for (i = 0; i < n; i++)
			cin[i].e = e[i];
		m = pl_clip_polygon(&w->fr->cam, cin, n, 0, out);
		if (m < 3)
			return PL_YSCAN_SKIP;
		ymin = PL_Q16_MAX;
		ymax = PL_Q16_MIN;
		for (i = 0; i < m; i++) {
			pl_q16 x, y;
			pl_depth d;
			pl_camera_project(&w->fr->cam, out[i].e, &x, &y, &d);
			if (y < ymin) ymin = y;
			if (y > ymax) ymax = y;
		}
	}
	*y0 = row_first(w, ymin);
	*y1 = row_last(w, ymax);
	return 0;
}

/* Rows of a patch from its eye-space control hull (one row of margin for the
** rounding of grid points); the whole image when the hull leaves the
** projectable region. */
static void hull_rows(const wk *w, const pl_vec3 e[4][4], int32_t *y0, int32_t *y1, int *clip)
{
	pl_q16 ymin = PL_Q16_MAX, ymax = PL_Q16_MIN;
	int i, j;
	*clip = 0;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			pl_q16 y;
			if (fast_y(&w->fr->cam, e[i][j], &y)) {
				*clip = 1;
				continue;
			}
			if (y < ymin) ymin = y;
			if (y > ymax) ymax = y;
		}
	if (*clip) {
		*y0 = 0;
		*y1 = w->fr->height - 1;
		return;
	}
	*y0 = row_first(w, ymin) - 1;
	*y1 = row_last(w, ymax) + 1;
}

static int prim_rows(void *ctx, uint32_t k, int32_t *y0, int32_t *y1)
{
	const wk *w = ctx;
	uint32_t o, i;
	const pl_object *ob;
	prim_locate(w, k, &o, &i);
	ob = &w->sc->obj[o];
	if (IS_MESH(w, o)) {
		pl_vec3 e[PL_MAX_POLY_VERTS];
		int n, err = face_eye(w, ob->mesh, i, e, &n);
		if (err)
			return err;
		return poly_rows(w, e, n, y0, y1);
	} else {
		pl_vec3 e[4][4];
		int clip;
		eye16(w, &ob->patches->patch[i], e);
		hull_rows(w, (const pl_vec3 (*)[4])e, y0, y1, &clip);
		return 0;
	}
}

/* ---- mesh faces ---------------------------------------------------------- */

static int enter_face(wk *w, uint32_t o, uint32_t f)
{
	pl_frame *fr = w->fr;
	const pl_object *ob = &w->sc->obj[o];
	const pl_mesh *m = ob->mesh;
	pl_vec3 e[PL_MAX_POLY_VERTS];
	cvert cv[PL_MAX_POLY_VERTS];
	wvert pv[PL_MAX_POLY_VERTS];
	finfo fi;
	uint32_t a = m->face_start[f], k;
	int n, i, err, all = 1;
	if ((err = face_eye(w, m, f, e, &n)))
		return err;
	memset(&fi, 0, sizeof fi);
	fi.id = (uint16_t)(ob->id_base + 1 + f);
	fi.mat = m->face_mat ? m->face_mat[f] : m->mat;
	fi.mode = fr->shade_mesh;
	fi.sub = 0;
	if (fi.mode == PL_SHADE_FLAT) {
		pl_nvec3 nf;
		int64_t c[3] = { 0, 0, 0 };
		for (i = 0; i < n; i++) {
			c[0] += e[i].x;
			c[1] += e[i].y;
			c[2] += e[i].z;
		}
		pl_mesh_face_normal(m, f, &nf);
		pl_shade_facing(&fr->shader, &w->sc->mat[fi.mat], pl_camera_dir_to_eye(&fr->cam, nf),
		         pl_vec3_make((pl_q16)(c[0] / n), (pl_q16)(c[1] / n), (pl_q16)(c[2] / n)), fi.flat);
		fi.have_flat = 1;
	}
	for (i = 0; i < n; i++) {
		pl_nvec3 nw = { 0, 0, PL_Q30_ONE };
		k = a + (uint32_t)i;
		if (fi.mode != PL_SHADE_FLAT) {
			if (m->nrm && m->nidx)
				nw = m->nrm[m->nidx[k]];
			else if (w->cn[o])
				nw = w->cn[o][k];
		}
		cv[i].e = e[i];
		vert_attrs(w, &fi, e[i], pl_camera_dir_to_eye(&fr->cam, nw), NULL, cv[i].a);
		if (all && pl_camera_project(&fr->cam, e[i], &pv[i].x, &pv[i].y, &pv[i].z))
			all = 0;
		memcpy(pv[i].a, cv[i].a, sizeof pv[i].a);
	}
	return all && !w->sink ? add_fan(w, pv, n, &fi) : add_clipped(w, cv, n, &fi);
}

/* ---- patches, diced as the scan reaches their cells ---------------------- */

/* Bernstein weights of degree 3 at t (Q30) and their derivatives / 3, computed
** from min(t, 1 - t) so that w(1 - t) is exactly w(t) reversed, and summing to
** exactly 2^30 (the largest weight takes the rounding remainder). */
static inline int32_t mul30(int32_t a, int32_t b)
{
	return (int32_t)(((uint64_t)(uint32_t)a * (uint32_t)b + (1u << 29)) >> 30);
}

static void bern_weights(pl_q30 t, int32_t out[8])
{
	int flip = t > PL_Q30_ONE / 2;
	int32_t x = flip ? PL_Q30_ONE - t : t, y = PL_Q30_ONE - x;
	int32_t xx = mul30(x, x), xy = mul30(x, y), yy = mul30(y, y);
	int32_t c[4], d[4];
	int k;
	c[3] = mul30(xx, x);
	c[2] = 3 * mul30(xx, y);
	c[1] = 3 * mul30(xy, y);
	c[0] = PL_Q30_ONE - c[1] - c[2] - c[3];
	d[0] = -yy;
	d[1] = yy - 2 * xy;
	d[2] = 2 * xy - xx;
	d[3] = xx;
	for (k = 0; k < 4; k++) {
		out[k] = flip ? c[3 - k] : c[k];
		out[4 + k] = flip ? -d[3 - k] : d[k];
	}
}

/* Working space to eye space: the camera rotation with one rounding (|p - eye|
** < 2^31 and |rot| <= 2^30, so the three products sum below 2^63). Every grid
** point of every patch goes through this one function, so shared control points
** give shared eye-space points. */
static pl_vec3 fast_eye(const pl_camera *c, pl_vec3 p)
{
	int64_t d0 = (int64_t)p.x - c->eye.x, d1 = (int64_t)p.y - c->eye.y, d2 = (int64_t)p.z - c->eye.z;
	pl_vec3 e;
	e.x = sat32(pl_rshr64(c->rot[0][0] * d0 + c->rot[0][1] * d1 + c->rot[0][2] * d2, 30));
	e.y = sat32(pl_rshr64(c->rot[1][0] * d0 + c->rot[1][1] * d1 + c->rot[1][2] * d2, 30));
	e.z = sat32(pl_rshr64(c->rot[2][0] * d0 + c->rot[2][1] * d1 + c->rot[2][2] * d2, 30));
	return e;
}

/* Image y of an eye-space point (Q16); 1 when it is not projectable. */
static int fast_y(const pl_camera *c, pl_vec3 e, pl_q16 *y)
{
	int64_t w = -(int64_t)e.z, v;
	if (w < c->znear)
		return 1;
	v = c->cy - pl_div64_round((int64_t)c->focal * e.y, w, NULL);
	if (v < -(int64_t)PL_GUARD_PIXELS * PL_Q16_ONE || v > (int64_t)PL_GUARD_PIXELS * PL_Q16_ONE)
		return 1;
	*y = (pl_q16)v;
	return 0;
}

/* Evaluates grid line k of patch ps (n + 1 points) into out: projected vertices,
** or eye-space ones when the patch is clipped. Line k is s = s_k (dir 0; points
** j = 0..n) or t = t_k (dir 1; points i = 0..n). Everything is computed in eye
** space from the patch's eye-space control points. Positions: round(sum_b w_b
** round(sum_a w_a P_ab)) along the line, which is one rounding of an exact sum on
** every patch border (where the inner weights are exactly 0 and 1). With
** positions_only, only the image y of each point is computed (into ys). Returns
** 0, or 1 when a point cannot be projected (the patch must be clipped). */
static void eye16(const wk *w, const pl_patch *p, pl_vec3 e[4][4])
{
	int i, j;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			e[i][j] = fast_eye(&w->fr->cam, p->b[i][j]);
}

/* The eye-space control points of patch p, from the one-patch cache. */
static const pl_vec3 (*patch_eye(wk *w, const pl_patch *p))[4]
{
	if (w->eye_of != p) {
		eye16(w, p, w->eye);
		w->eye_of = p;
	}
	return (const pl_vec3 (*)[4])w->eye;
}

/* As described above, from the patch's eye-space control points (patch_eye):
** P(a across, b along) is e[a][b] for dir 0, e[b][a] for dir 1. */
static int eval_line_p(wk *w, const wpatch *ps, uint32_t k, void *out, int positions_only,
                       pl_q16 *ys)
{
	pl_frame *fr = w->fr;
	const pl_camera *cam = &fr->cam;
	const pl_vec3 *P = &patch_eye(w, ps->p)[0][0];
	unsigned sa = ps->dir ? 1u : 4u, sb = ps->dir ? 4u : 1u;
	/* the line's control points (each a convex combination of control points:
	** 32 bits) and their derivative across (up to twice as large: 64 bits) */
	wnat C[4][3];
	int64_t E[4][3];
	uint32_t n = w->n, m;
	const int32_t *wi = w->bw + 8 * k;
	int b, c;
	finfo fi;
	for (b = 0; b < 4; b++) {
		const pl_vec3 *p0 = P + (unsigned)b * sb, *p1 = p0 + sa, *p2 = p1 + sa, *p3 = p2 + sa;
		C[b][0] = (wnat)rnd64((int64_t)wi[0] * p0->x + (int64_t)wi[1] * p1->x + (int64_t)wi[2] * p2->x +
		                (int64_t)wi[3] * p3->x, 30);
		C[b][1] = (wnat)rnd64((int64_t)wi[0] * p0->y + (int64_t)wi[1] * p1->y + (int64_t)wi[2] * p2->y +
		                (int64_t)wi[3] * p3->y, 30);
		C[b][2] = (wnat)rnd64((int64_t)wi[0] * p0->z + (int64_t)wi[1] * p1->z + (int64_t)wi[2] * p2->z +
		                (int64_t)wi[3] * p3->z, 30);
		if (!positions_only) {
			E[b][0] = rnd64((int64_t)wi[4] * p0->x + (int64_t)wi[5] * p1->x + (int64_t)wi[6] * p2->x +
			                (int64_t)wi[7] * p3->x, 30);
			E[b][1] = rnd64((int64_t)wi[4] * p0->y + (int64_t)wi[5] * p1->y + (int64_t)wi[6] * p2->y +
			                (int64_t)wi[7] * p3->y, 30);
			E[b][2] = rnd64((int64_t)wi[4] * p0->z + (int64_t)wi[5] * p1->z + (int64_t)wi[6] * p2->z +
			                (int64_t)wi[7] * p3->z, 30);
		}
	}
	if (positions_only) {
		for (m = 0; m <= n; m++) {
			const int32_t *wm = w->bw + 8 * m;
			pl_vec3 e;
			e.x = 0;
			e.y = sat32(rnd64((int64_t)wm[0] * C[0][1] + (int64_t)wm[1] * C[1][1] +
			                  (int64_t)wm[2] * C[2][1] + (int64_t)wm[3] * C[3][1], 30));
			e.z = sat32(rnd64((int64_t)wm[0] * C[0][2] + (int64_t)wm[1] * C[1][2] +
			                  (int64_t)wm[2] * C[2][2] + (int64_t)wm[3] * C[3][2], 30));
			if (fast_y(cam, e, &ys[m]))
				return 1;
		}
		return 0;
	}
	memset(&fi, 0, sizeof fi);
	fi.mode = fr->shade_patch;
	fi.mat = ps->mat;
	fi.patch = ps->p;
	for (m = 0; m <= n; m++) {
		const int32_t *wm = w->bw + 8 * m;
		int64_t da[3], db[3];
		pl_vec3 e;
		pl_nvec3 nrm;
		pl_q30 st[2];
		int32_t pos[3];
		for (c = 0; c < 3; c++) {
			pos[c] = sat32(rnd64((int64_t)wm[0] * C[0][c] + (int64_t)wm[1] * C[1][c] +
			                     (int64_t)wm[2] * C[2][c] + (int64_t)wm[3] * C[3][c], 30));
			da[c] = rnd64(wm[0] * E[0][c] + wm[1] * E[1][c] + wm[2] * E[2][c] + wm[3] * E[3][c], 14);
			db[c] = rnd64((int64_t)wm[4] * C[0][c] + (int64_t)wm[5] * C[1][c] +
			              (int64_t)wm[6] * C[2][c] + (int64_t)wm[7] * C[3][c], 14);
		}
		e = pl_vec3_make(pos[0], pos[1], pos[2]);
		/* (s, t) only where a vertex carries them */
		if (attr_kind(fi.mode, 1) == AT_ST) {
			st[0] = pl_dice_param(ps->dir ? m : k, n);
			st[1] = pl_dice_param(ps->dir ? k : m, n);
		} else {
			st[0] = st[1] = 0;
		}
		{
			/* normal = dQ/ds x dQ/dt; dir 0: across = s, along = t */
			const int64_t *ds = ps->dir ? db : da, *dt = ps->dir ? da : db;
			int64_t cr[3];
			int32_t s3[3], t3[3];
			unsigned sh = shift30(ds), th = shift30(dt);
			for (c = 0; c < 3; c++) {
				s3[c] = (int32_t)(sh ? rnd64(ds[c], sh) : ds[c]);
				t3[c] = (int32_t)(th ? rnd64(dt[c], th) : dt[c]);
			}
			cr[0] = (int64_t)s3[1] * t3[2] - (int64_t)s3[2] * t3[1];
			cr[1] = (int64_t)s3[2] * t3[0] - (int64_t)s3[0] * t3[2];
			cr[2] = (int64_t)s3[0] * t3[1] - (int64_t)s3[1] * t3[0];
			if (unit_fast(cr[0], cr[1], cr[2], &nrm) != 0) {
				/* a collapsed edge or corner: the limit normal */
				pl_vec3 dp;
				pl_q30 dst[2];
				pl_dice_point(ps->p, n, ps->dir ? m : k, ps->dir ? k : m, &dp, &nrm, dst);
				nrm = pl_camera_dir_to_eye(cam, nrm);
			}
		}
		if (ps->clip) {
			cvert *cv = (cvert *)out + m;
			cv->e = e;
			vert_attrs(w, &fi, e, nrm, st, cv->a);
		} else {
			lvert *v = (lvert *)out + m;
			int32_t at[3];
			if (pl_camera_project(cam, e, &v->x, &v->y, &v->z))
				return 1;
			vert_attrs(w, &fi, e, nrm, st, at);
			v->pk = pack_attrs(attr_kind(fi.mode, 1), at);
		}
	}
	return 0;
}

static inline uint16_t *patch_lines(wpatch *ps) { return (uint16_t *)(ps + 1); }
static inline uint16_t *patch_lref(wpatch *ps, uint32_t n) { return patch_lines(ps) + n + 1; }
static inline unsigned char *patch_cells(wpatch *ps, uint32_t n)
{
	return (unsigned char *)(patch_lines(ps) + 2 * (n + 1) + ((2 * (n + 1)) & 1));
}

/* Cell k of the patch's sorted list: its number, and its first row in *y0. */
static inline uint32_t cell_at(wpatch *ps, uint32_t n, uint32_t k, int32_t *y0)
{
	const unsigned char *c = patch_cells(ps, n);
	if (ps->compact) {
		*y0 = ps->cbase + c[2 * k + 1];
		return c[2 * k];
	} else {
		wcell w;
		memcpy(&w, c + 4 * (size_t)k, sizeof w);
		*y0 = w.y0;
		return w.cell;
	}
}

/* Entry k of the sorted list: cell `cell` with first row y0; entry a moved to b. */
static inline void cell_put(wpatch *ps, uint32_t n, uint32_t k, uint32_t cell, int32_t y0)
{
	unsigned char *c = patch_cells(ps, n);
	if (ps->compact) {
		c[2 * k] = (unsigned char)cell;
		c[2 * k + 1] = (unsigned char)(y0 - ps->cbase);
	} else {
		wcell w;
		w.cell = (uint16_t)cell;
		w.y0 = (uint16_t)y0;
		memcpy(c + 4 * (size_t)k, &w, sizeof w);
	}
}

static inline void cell_move(wpatch *ps, uint32_t n, uint32_t a, uint32_t b)
{
	unsigned char *c = patch_cells(ps, n);
	if (ps->compact) {
		c[2 * b] = c[2 * a];
		c[2 * b + 1] = c[2 * a + 1];
	} else {
		memcpy(c + 4 * (size_t)b, c + 4 * (size_t)a, 4);   /* distinct entries */
	}
}

static size_t patch_bytes(uint32_t n, uint32_t ncell, int compact)
{
	return sizeof(wpatch) + (2 * ((size_t)n + 1) + 1) * sizeof(uint16_t) +
	       (size_t)ncell * (compact ? 2 : sizeof(wcell));
}

/* A line of projected points is followed by the handles of the edges that wait
** for the second cell of their segment: along[n] (point p to p + 1 on this line,
** shared by the cells on both sides of the line) and across[n + 1] (point p of
** this line to point p of the next, shared by the cells of the strip on both
** sides of p). */
static size_t line_bytes(uint32_t n, int clip)
{
	return clip ? ((size_t)n + 1) * sizeof(cvert)
	            : ((size_t)n + 1) * sizeof(lvert) + (2 * (size_t)n + 1) * sizeof(uint16_t);
}

static inline uint16_t *line_along(void *line, uint32_t n)
{
	return (uint16_t *)(void *)((lvert *)line + n + 1);
}

/* Sets up patch q of object o when the scan reaches its hull: first rows of its
** cells (a positions-only pass), their order, and the line direction. */
static int enter_patch(wk *w, uint32_t o, uint32_t q)
{
	const pl_object *ob = &w->sc->obj[o];
	const pl_patch *p = &ob->patches->patch[q];
	uint32_t n = w->n, i, j, nc = 0, th = 0, nh;
	int32_t H = w->fr->height;
	int clip;
	int32_t hy0, hy1;
	wpatch tmp, *ps;
	int16_t *cy0 = NULL;
	uint32_t tmp_bytes = 0;
	memset(&tmp, 0, sizeof tmp);
	tmp.p = p;
	tmp.id = (uint16_t)(ob->id_base + 1 + q);
	tmp.mat = ob->patches->patch_mat ? ob->patches->patch_mat[q] : ob->patches->mat;
	hull_rows(w, patch_eye(w, p), &hy0, &hy1, &clip);
	tmp.clip = (uint8_t)(clip || w->sink);
	if (!clip) {
		/* first rows of the grid points (two lines at a time), then of the
		** cells; the scratch is one patch block's size for n = 8, so it is
		** reused by patches and grid lines once freed */
		pl_q16 *gy;
		size_t gbytes = 2 * ((size_t)n + 1) * sizeof(pl_q16) + (size_t)n * n * sizeof(int16_t);
		th = pl_pool_alloc(&w->pool, gbytes);
		if (!th)
			return PL_ERR_NOMEM;
		tmp_bytes = (uint32_t)gbytes;
		gy = pl_pool_ptr(&w->pool, th);
		cy0 = (int16_t *)(void *)(gy + 2 * (n + 1));
		tmp.dir = 0;
		for (i = 0; i <= n && !tmp.clip; i++) {
			pl_q16 *g0 = gy + ((i + 1) & 1) * (n + 1), *g1 = gy + (i & 1) * (n + 1);
			int r = eval_line_p(w, &tmp, i, NULL, 1, g1);
			if (r < 0) {
				pl_pool_free(&w->pool, th, gbytes);
				return r;
			}
			if (r) {
				tmp.clip = 1;
				break;
			}
			if (i == 0)
				continue;
			/* the cells of strip i - 1 (lines i - 1 and i); margin: a cell may
			** start 1/256 pixel early (lines are evaluated in either direction
			** later, with different roundings inside) */
			{
				uint32_t ic = i - 1;
				for (j = 0; j < n; j++) {
					pl_q16 a = g0[j], b = g1[j];
					pl_q16 c = g1[j + 1], d = g0[j + 1];
					pl_q16 lo = a, hi = a;
					int32_t r0, r1;
					lo = b < lo ? b : lo;
					hi = b > hi ? b : hi;
					lo = c < lo ? c : lo;
					hi = c > hi ? c : hi;
					lo = d < lo ? d : lo;
					hi = d > hi ? d : hi;
					r0 = row_first(w, (int64_t)lo - 256);
					r1 = row_last(w, (int64_t)hi + 256);
					if (r0 < 0) r0 = 0;
					if (r1 >= H) r1 = H - 1;
					if (r1 < r0 || r1 < w->band_lo) {
						cy0[ic * n + j] = -1;
						continue;
					}
					cy0[ic * n + j] = (int16_t)r0;
					nc++;
				}
			}
		}
	}
	if (tmp.clip) {
		if (th)
			pl_pool_free(&w->pool, th, tmp_bytes);
		th = 0;
		nc = n * n;
	}
	{
		uint16_t *lref;
		uint32_t c = 0;
		if (tmp.clip) {
			tmp.dir = 0;
			tmp.compact = n <= 16;
			tmp.cbase = 0;
			nh = pl_pool_alloc(&w->pool, patch_bytes(n, n * n, tmp.compact));
			if (!nh)
				return PL_ERR_NOMEM;
			ps = pl_pool_ptr(&w->pool, nh);
			*ps = tmp;
			for (i = 0; i < n * n; i++) {
				unsigned char *cc = patch_cells(ps, n);
				if (ps->compact) {
					cc[2 * i] = (unsigned char)i;
					cc[2 * i + 1] = 0;
				} else {
					wcell wc;
					wc.cell = (uint16_t)i;
					wc.y0 = 0;
					memcpy(cc + 4 * (size_t)i, &wc, sizeof wc);
				}
			}
		} else {
			/* direction: the one whose lines stay alive for fewer rows; line l
			** serves strips l - 1 and l, so each strip's row range is found
			** once and joined with the previous strip's */
			int64_t life[2] = { 0, 0 };
			int d;
			for (d = 0; d < 2; d++) {
				int32_t plo = INT32_MAX, phi = -1;    /* strip l - 1 */
				uint32_t l;
				for (l = 0; l <= n; l++) {
					int32_t lo = INT32_MAX, hi = -1, jl, jh;
					if (l < n) {
						uint32_t mm;
						for (mm = 0; mm < n; mm++) {
							int16_t y = d ? cy0[mm * n + l] : cy0[l * n + mm];
							if (y < 0)
								continue;
							if (y < lo) lo = y;
							if (y > hi) hi = y;
						}
					}
					jl = lo < plo ? lo : plo;
					jh = hi > phi ? hi : phi;
					if (jh >= 0)
						life[d] += jh - jl + 1;
					plo = lo;
					phi = hi;
				}
			}
			tmp.dir = life[1] < life[0] ? 1 : 0;
			{
				/* two bytes a cell when numbers and rows fit */
				int32_t ylo = INT32_MAX, yhi = -1;
				for (i = 0; i < n * n; i++)
					if (cy0[i] >= 0) {
						if (cy0[i] < ylo) ylo = cy0[i];
						if (cy0[i] > yhi) yhi = cy0[i];
					}
				tmp.cbase = (int16_t)(nc ? ylo : 0);
				tmp.compact = n <= 16 && (!nc || yhi - ylo <= 255);
			}
			nh = pl_pool_alloc(&w->pool, patch_bytes(n, n * n, tmp.compact));
			if (!nh) {
				pl_pool_free(&w->pool, th, tmp_bytes);
				return PL_ERR_NOMEM;
			}
			ps = pl_pool_ptr(&w->pool, nh);
			*ps = tmp;
			/* the cells in order of first row, stable */
			if (ps->compact) {
				/* keys (row - cbase) 256 + cell are distinct and their order is
				** the stable order by row; built in place over cy0 (key c is
				** written after cy0[i >= c] is read), Shell-sorted, unpacked */
				unsigned char *cc = patch_cells(ps, n);
				uint16_t *key = (uint16_t *)(void *)cy0;
				static const uint8_t gaps[] = { 57, 23, 10, 4, 1 };
				unsigned g;
				for (i = 0; i < n * n; i++)
					if (cy0[i] >= 0)
						key[c++] = (uint16_t)((uint32_t)(cy0[i] - ps->cbase) << 8 | i);
				for (g = 0; g < sizeof gaps; g++) {
					uint32_t gap = gaps[g], a;
					for (a = gap; a < c; a++) {
						uint16_t v = key[a];
						uint32_t at = a;
						while (at >= gap && key[at - gap] > v) {
							key[at] = key[at - gap];
							at -= gap;
						}
						key[at] = v;
					}
				}
				for (i = 0; i < c; i++) {
					cc[2 * i] = (unsigned char)(key[i] & 255u);
					cc[2 * i + 1] = (unsigned char)(key[i] >> 8);
				}
			} else {
				for (i = 0; i < n * n; i++)
					if (cy0[i] >= 0) {
						uint32_t at = c;
						int32_t y0i = cy0[i], ya;
						while (at > 0 && (cell_at(ps, n, at - 1, &ya), ya > y0i)) {
							cell_move(ps, n, at - 1, at);
							at--;
						}
						cell_put(ps, n, at, i, y0i);
						c++;
					}
			}
			pl_pool_free(&w->pool, th, tmp_bytes);
		}
		ps->ncell = nc;
		ps->cur = 0;
		/* the block has room for every cell, so that patch blocks are all of one
		** size (two with the wide cell format) and reuse each other's frees */
		ps->bytes = (uint32_t)patch_bytes(n, n * n, ps->compact);
		memset(patch_lines(ps), 0, 2 * ((size_t)n + 1) * sizeof(uint16_t));
		lref = patch_lref(ps, n);
		for (i = 0; i < nc; i++) {
			int32_t y0;
			uint32_t cn = cell_at(ps, n, i, &y0);
			uint32_t l = ps->dir ? cn % n : cn / n;
			lref[l]++;
			lref[l + 1]++;
		}
	}
	ps->next = (uint16_t)w->patches;
	w->patches = nh;
	return 0;
}

static int patch_line(wk *w, wpatch *ps, uint32_t l, void **out)
{
	uint16_t *lines = patch_lines(ps);
	if (!lines[l]) {
		uint32_t h = pl_pool_alloc(&w->pool, line_bytes(w->n, ps->clip));
		int r;
		if (!h)
			return PL_ERR_NOMEM;
		/* the pool does not move: ps stays valid */
		lines[l] = (uint16_t)h;
		r = eval_line_p(w, ps, l, pl_pool_ptr(&w->pool, h), 0, NULL);
		if (r < 0)
			return r;
		if (r > 0)
			return PL_ERR_RANGE;   /* hull said projectable; rounding said not */
		if (!ps->clip)
			memset(line_along(pl_pool_ptr(&w->pool, h), w->n), 0,
			       (2 * (size_t)w->n + 1) * sizeof(uint16_t));
	}
	*out = pl_pool_ptr(&w->pool, lines[l]);
	return 0;
}

static void patch_line_unref(wk *w, wpatch *ps, uint32_t l)
{
	uint16_t *lref = patch_lref(ps, w->n), *lines = patch_lines(ps);
	if (--lref[l] == 0 && lines[l]) {
		pl_pool_free(&w->pool, lines[l], line_bytes(w->n, ps->clip));
		lines[l] = 0;
	}
}

/* Builds the two triangles of cell c: corners (i,j), (i+1,j), (i+1,j+1), (i,j+1). */
static int enter_cell(wk *w, wpatch *ps, uint32_t c)
{
	uint32_t n = w->n, i = c / n, j = c % n;
	uint32_t la = ps->dir ? j : i;
	void *L0, *L1;
	finfo fi;
	int err;
	/* corner (i + di, j + dj) is point (dir ? i + di : j + dj) of line (dir ? j + dj : i + di) */
	if ((err = patch_line(w, ps, la, &L0)) || (err = patch_line(w, ps, la + 1, &L1)))
		return err;
	memset(&fi, 0, sizeof fi);
	fi.id = ps->id;
	fi.mat = ps->mat;
	fi.mode = w->fr->shade_patch;
	fi.patch = ps->p;
	fi.sub = 2 * c;
	{
		/* corners in the order a (i,j), b (i+1,j), c (i+1,j+1), d (i,j+1) */
		uint32_t pa = ps->dir ? i : j;
		if (ps->clip) {
			const cvert *A = L0, *B = L1;
			cvert q[4];
			if (ps->dir) {   /* L0: t = t_j (points i), L1: t = t_j+1 */
				q[0] = A[pa]; q[1] = A[pa + 1]; q[2] = B[pa + 1]; q[3] = B[pa];
			} else {         /* L0: s = s_i (points j), L1: s = s_i+1 */
				q[0] = A[pa]; q[1] = B[pa]; q[2] = B[pa + 1]; q[3] = A[pa + 1];
			}
			err = add_clipped(w, q, 4, &fi);
		} else {
			const lvert *A = L0, *B = L1, *l[4];
			wvert q[4];
			int k, kind = attr_kind(fi.mode, 1);
			if (ps->dir) {
				l[0] = &A[pa]; l[1] = &A[pa + 1]; l[2] = &B[pa + 1]; l[3] = &B[pa];
			} else {
				l[0] = &A[pa]; l[1] = &B[pa]; l[2] = &B[pa + 1]; l[3] = &A[pa + 1];
			}
			for (k = 0; k < 4; k++) {
				q[k].x = l[k]->x;
				q[k].y = l[k]->y;
				q[k].z = l[k]->z;
				unpack_attrs(kind, l[k]->pk, q[k].a);
			}
			/* a cell wholly left or right of the image covers no pixel (no
			** part of one either, for the coverage of --aa): nothing to build */
			for (k = 0; k < 4 && q[k].x <= 0; k++)
				;
			if (k == 4)
				goto built;
			for (k = 0; k < 4 && q[k].x >= w->fr->width * PL_Q16_ONE; k++)
				;
			if (k == 4)
				goto built;
			if (w->warnock) {
				err = add_fan(w, q, 4, &fi);
			} else {
				/* segments a-b, b-c, c-d, d-a (see line_bytes) */
				uint16_t *ga = line_along(L0, n), *gb = line_along(L1, n), *seg[4];
				if (ps->dir) {
					seg[0] = &ga[pa]; seg[1] = &ga[n + pa + 1];
					seg[2] = &gb[pa]; seg[3] = &ga[n + pa];
				} else {
					seg[0] = &ga[n + pa]; seg[1] = &gb[pa];
					seg[2] = &ga[n + pa + 1]; seg[3] = &ga[pa];
				}
				err = add_cell(w, q, &fi, seg);
			}
		}
	}
	if (err)
		return err;
built:
	patch_line_unref(w, ps, la);
	patch_line_unref(w, ps, la + 1);
	return 0;
}

/* Enters the cells of every active patch that start by the current row; frees
** the patches whose cells are all built. */
static int patches_row(wk *w)
{
	uint32_t prev = 0, h = w->patches;
	while (h) {
		wpatch *ps = pl_pool_ptr(&w->pool, h);
		int err;
		while (ps->cur < ps->ncell) {
			int32_t y0;
			uint32_t cn = cell_at(ps, w->n, ps->cur, &y0);
			if (y0 > w->prow)
				break;
			if ((err = enter_cell(w, ps, cn)))
				return err;
			ps->cur++;
		}
		if (ps->cur == ps->ncell) {
			uint32_t nx = ps->next;
			if (prev)
				((wpatch *)pl_pool_ptr(&w->pool, prev))->next = (uint16_t)nx;
			else
				w->patches = nx;
			pl_pool_free(&w->pool, h, ps->bytes);
			h = nx;
		} else {
			prev = h;
			h = ps->next;
		}
	}
	return 0;
}

/* ---- the row ----------------------------------------------------------- */

/* Ties in depth: by id, then by the plane and shading data, so the winner does
** not depend on the order faces were met (which differs between passes). */
static inline int face_before(const wface *f, const wface *g)
{
	int k;
	if (f->id != g->id)
		return f->id < g->id;
	if (f->za != g->za)
		return f->za < g->za;
	if (f->zb != g->zb)
		return f->zb < g->zb;
	if (f->zr != g->zr)
		return f->zr < g->zr;
	for (k = 0; k < 3; k++) {
		if (f->av[k] != g->av[k])
			return f->av[k] < g->av[k];
		if (f->aa[k] != g->aa[k])
			return f->aa[k] < g->aa[k];
		if (f->ab[k] != g->ab[k])
			return f->ab[k] < g->ab[k];
	}
	if (f->xr != g->xr)
		return f->xr < g->xr;
	return f->yr < g->yr;
}

/* Depth of face f at pixel px of sub-row v, minus its reference sub-row. */
static inline int64_t face_depth(const wface *f, int32_t px, int32_t dv)
{
	return (int64_t)f->zr * 256 + ((int64_t)f->za * (px - f->xr) + (int64_t)f->zb * dv) * pow2(ZSH(f));
}

/* f in front of g at pixel x of sub-row v (ties by key). */
static inline int in_front_v(const wface *f, const wface *g, int32_t x, int32_t v, int32_t naa)
{
	int64_t a = face_depth(f, x, v - f->yr * naa), b = face_depth(g, x, v - g->yr * naa);
	return a < b || (a == b && face_before(f, g));
}

static inline int in_front(const wk *w, const wface *f, const wface *g, int32_t x)
{
	return in_front_v(f, g, x, w->row, w->naa);
}

/* Depth of f at pixel px of the current sub-row. */
static inline int64_t depth_at(const wk *w, const wface *f, int32_t px)
{
	return face_depth(f, px, w->row - f->yr * w->naa);
}

/* Emits pixels [x0, x1) of the current row from face fh. */
static void emit_cov(wk *w, uint32_t fh, int32_t x0, int32_t x1, unsigned pmode, pl_q30 cover)
{
	pl_frame *fr = w->fr;
	const wface *f = FACE(w, fh);
	pl_span sp;
	int32_t y = w->row - f->yr * w->naa, k;   /* sub-rows from the reference */
	int kind;
	int64_t sa = pow2(ASH(f));
	uint32_t o, i;
	pl_shading mode;
	const pl_patch *patch = NULL;
	/* the face's shading: which attribute it carries depends on the primitive */
	if (w->kind >= 0 && w->kind != AT_ST) {
		mode = (pl_shading)w->mode;
	} else {
		prim_locate(w, (uint32_t)f->id - 1, &o, &i);
		if (IS_MESH(w, o)) {
			mode = fr->shade_mesh;
		} else {
			mode = fr->shade_patch;
			patch = &w->sc->obj[o].patches->patch[i];
		}
	}
	kind = attr_kind(mode, patch != NULL);
	if (mode == PL_SHADE_FLAT || kind == AT_RGB) {
		int32_t rgb[3], drgb[3];
		for (k = 0; k < 3; k++) {
			int64_t v = (int64_t)f->av[k] * 65536 +
			            ((int64_t)f->aa[k] * (x0 - f->xr) + (int64_t)f->ab[k] * y) * sa;
			rgb[k] = mode == PL_SHADE_FLAT ? f->av[k] * 65536 : sat32(v);
			drgb[k] = mode == PL_SHADE_FLAT ? 0 : sat32((int64_t)f->aa[k] * sa);
		}
		if (pmode == PL_PUT_DIRECT && !cover && pl_line_rgb_ok(fr)) {
			/* opaque colour spans without aux: no span record */
			pl_line_rgb(fr, x0, x1, rgb, drgb);
			return;
		}
		memset(&sp, 0, sizeof sp);
		sp.interp = PL_SPAN_Z | PL_SPAN_RGB;
		memcpy(sp.rgb, rgb, sizeof rgb);
		memcpy(sp.drgb, drgb, sizeof drgb);
	} else {
		memset(&sp, 0, sizeof sp);
		sp.interp = PL_SPAN_Z;
	}
	sp.y = w->prow;
	sp.x0 = x0;
	sp.x1 = x1;
	sp.id = f->id;
	sp.mat = face_mat(w, f);
	if (cover) {
		sp.interp |= PL_SPAN_COVER;
		sp.cover = cover;
	}
	sp.z = face_depth(f, x0, y) * 256;
	sp.dz = (int64_t)f->za * pow2(ZSH(f)) * 256;
	{
		if (sp.interp & PL_SPAN_RGB) {
			pl_line_put(fr, &sp, pmode);
		} else if (PL_WITH_PHONG && kind == AT_NRM) {
			sp.interp |= PL_SPAN_NRM;
			for (k = 0; k < 3; k++) {
				int64_t v = (int64_t)f->av[k] * 65536 +
				            ((int64_t)f->aa[k] * (x0 - f->xr) + (int64_t)f->ab[k] * y) * sa;
				sp.n[k] = sat32(v);
				sp.dn[k] = sat32((int64_t)f->aa[k] * sa);
			}
			pl_line_put(fr, &sp, pmode);
		} else if (PL_WITH_PHONG) {
			/* exact: the patch's own normal at each pixel's (s, t) */
			int32_t x;
			for (x = x0; x < x1; x++) {
				pl_q30 st[2];
				pl_nvec3 nn;
				for (k = 0; k < 2; k++) {
					int64_t v = (int64_t)f->av[k] * 65536 +
					            ((int64_t)f->aa[k] * (x - f->xr) + (int64_t)f->ab[k] * y) * sa;
					st[k] = (pl_q30)clamp64(v, 0, PL_Q30_ONE);
				}
				if (pl_patch_normal(patch, st[0], st[1], &nn))
					nn = (pl_nvec3){ 0, 0, PL_Q30_ONE };
				nn = pl_camera_dir_to_eye(&fr->cam, nn);
				sp.x0 = x;
				sp.x1 = x + 1;
				sp.z = face_depth(f, x, y) * 256;
				sp.interp = PL_SPAN_Z | PL_SPAN_NRM | PL_SPAN_ST | (cover ? PL_SPAN_COVER : 0u);
				sp.n[0] = nn.x;
				sp.n[1] = nn.y;
				sp.n[2] = nn.z;
				sp.st[0] = st[0];
				sp.st[1] = st[1];
				pl_line_put(fr, &sp, pmode);
			}
		}
	}
}

static void emit_mode(wk *w, uint32_t fh, int32_t x0, int32_t x1, unsigned pmode)
{
	emit_cov(w, fh, x0, x1, pmode, 0);
}

/* An opaque piece: with one colour kind for every face (the usual frame) the
** colour at x0 and its step come straight from the face's planes, as emit_cov()
** computes them, and go to the pipeline without a span record. */
static void emit(wk *w, uint32_t fh, int32_t x0, int32_t x1)
{
	pl_frame *fr = w->fr;
	if (w->fast_rgb && pl_line_rgb_ok(fr)) {
		const wface *f = FACE(w, fh);
		int32_t rgb[3], drgb[3];
		int k;
		if (w->fast_rgb == 2) {
			for (k = 0; k < 3; k++) {
				rgb[k] = f->av[k] * 65536;
				drgb[k] = 0;
			}
		} else {
			int64_t sa = pow2(ASH(f)), xo = x0 - f->xr, dv = w->row - f->yr * w->naa;
			for (k = 0; k < 3; k++) {
				rgb[k] = sat32((int64_t)f->av[k] * 65536 +
				               ((int64_t)f->aa[k] * xo + (int64_t)f->ab[k] * dv) * sa);
				drgb[k] = (int32_t)(f->aa[k] * sa);   /* |aa| < 2^7, ASH <= 23 */
			}
		}
		pl_line_rgb(fr, x0, x1, rgb, drgb);
		return;
	}
	emit_mode(w, fh, x0, x1, PL_PUT_DIRECT);
}

/* Emission with merging of touching pieces of one face. */
typedef struct pend_emit { uint32_t fh; int32_t x0, x1; } pend_emit;

static void put_piece(wk *w, pend_emit *pe, uint32_t fh, int32_t x0, int32_t x1)
{
	if (pe->fh == fh && pe->x1 == x0) {
		pe->x1 = x1;
		return;
	}
	if (pe->fh)
		emit(w, pe->fh, pe->x0, pe->x1);
	pe->fh = fh;
	pe->x0 = x0;
	pe->x1 = x1;
}

/* First pixel in (x0, x1) where f gets in front of g, given g in front at x0 and
** f in front at x1 - 1 (so the depth difference falls). */
static int32_t cross_px(const wk *w, const wface *f, const wface *g, int32_t x0)
{
	int64_t g0 = depth_at(w, f, x0) - depth_at(w, g, x0);   /* >= 0 */
	int64_t s = (int64_t)f->za * pow2(ZSH(f)) - (int64_t)g->za * pow2(ZSH(g));   /* < 0 */
	int64_t k;
	if (s >= 0)
		return x0 + 1;   /* cannot happen for exact affine depths */
	if (face_before(f, g))
		k = (g0 + (-s) - 1) / (-s);   /* g0 + s k <= 0 */
	else
		k = g0 / (-s) + 1;            /* g0 + s k < 0 */
	if (k < 1)
		k = 1;
	return (int32_t)clamp64(x0 + k, x0 + 1, INT32_MAX);
}

static inline int face_opaque(const wk *w, const wface *f)
{
	return face_mat(w, f)->transmit <= 0;
}

/* Transparency (Coviak 1981, 4.2: "points must be written ... from back to
** front"): the faces present are put in depth order at x0 by binary insertion
** (Watkins' logarithmic sort); the order holds until the first pixel where two
** neighbours in it cross (the first change of any order is between neighbours),
** so the span is cut there. The nearest opaque face is written DIRECT, the
** transparent faces in front of it OVER it from back to front; faces behind it
** are hidden. */
static int solve_span_transp(wk *w, pend_emit *pe, int32_t x0, int32_t x1)
{
	uint32_t np = w->npres, i, n;
	int err;
	if ((err = grow(w, &w->ord_h, &w->ord, &w->cord, np)))
		return err;
	if (pe->fh) {
		emit(w, pe->fh, pe->x0, pe->x1);
		pe->fh = 0;
	}
	while (x0 < x1) {
		int32_t end = x1;
		uint32_t op;
		n = 0;
		for (i = 0; i < np; i++) {
			/* binary search for the place of pres[i] among ord[0..n) */
			const wface *f = FACE(w, w->pres[i]);
			uint32_t lo = 0, hi = n;
			while (lo < hi) {
				uint32_t mid = (lo + hi) / 2;
				if (in_front(w, FACE(w, w->ord[mid]), f, x0))
					lo = mid + 1;
				else
					hi = mid;
			}
			{
				uint32_t j;
				for (j = n; j > lo; j--)
					w->ord[j] = w->ord[j - 1];
			}
			w->ord[lo] = w->pres[i];
			n++;
		}
		for (op = 0; op < n && !face_opaque(w, FACE(w, w->ord[op])); op++)
			;
		/* pairs down to the nearest opaque face (and the one behind it) */
		for (i = 0; i + 1 < n && i <= op; i++) {
			const wface *a = FACE(w, w->ord[i]), *b = FACE(w, w->ord[i + 1]);
			if (in_front(w, b, a, x1 - 1)) {
				int32_t c = cross_px(w, b, a, x0);
				if (c < end)
					end = c;
			}
		}
		if (op < n)
			emit_mode(w, w->ord[op], x0, end, PL_PUT_DIRECT);
		for (i = op < n ? op : n; i > 0; i--)
			emit_mode(w, w->ord[i - 1], x0, end, PL_PUT_OVER);
		x0 = end;
	}
	return 0;
}

/* cross_px() from the depth difference g0 >= 0 of f and g at x0 and the
** difference s of their slopes (before: face_before(f, g)). */
static inline int32_t cross_at(int64_t g0, int64_t s, int before, int32_t x0)
{
	int64_t k;
	if (s >= 0)
		return x0 + 1;
	k = before ? (g0 + (-s) - 1) / (-s) : g0 / (-s) + 1;
	if (k < 1)
		k = 1;
	return (int32_t)clamp64(x0 + k, x0 + 1, INT32_MAX);
}

/* solve_span() for a few faces (the usual case: 2 or 3), the same decisions
** from each face's depth at the span's ends computed once: depth is an exact
** integer affine function of the pixel, so stepping it is exact. */
#define SOLVE_FAST 16
static uint32_t solve_span_few(wk *w, pend_emit *pe, int32_t x0, int32_t x1, uint32_t cand,
                               int *kept)
{
	const wface *F[SOLVE_FAST];
	int64_t d0[SOLVE_FAST], d1[SOLVE_FAST], sl[SOLVE_FAST];
	uint32_t np = w->npres, i, c = np, first = 0;
	int whole = 1;
	for (i = 0; i < np; i++) {
		F[i] = FACE(w, w->pres[i]);
		sl[i] = (int64_t)F[i]->za * pow2(ZSH(F[i]));
		d0[i] = depth_at(w, F[i], x0);
		d1[i] = d0[i] + sl[i] * (x1 - 1 - x0);
		if (w->pres[i] == cand)
			c = i;
	}
#define FRONT(a, b, d) ((d)[a] < (d)[b] || ((d)[a] == (d)[b] && face_before(F[a], F[b])))
	if (c < np) {
		/* last row's face, if present: in front of every other at both ends */
		for (i = 0; i < np; i++)
			if (i != c && (!FRONT(c, i, d0) || !FRONT(c, i, d1)))
				break;
		if (i == np) {
			*kept = 1;
			put_piece(w, pe, cand, x0, x1);
			return cand;
		}
	}
	while (x0 < x1) {
		uint32_t wi = 0;
		int32_t end = x1;
		for (i = 1; i < np; i++)
			if (FRONT(i, wi, d0))
				wi = i;
		for (i = 0; i < np; i++)
			if (i != wi && FRONT(i, wi, d1)) {
				int32_t e = cross_at(d0[i] - d0[wi], sl[i] - sl[wi], face_before(F[i], F[wi]), x0);
				if (e < end)
					end = e;
			}
		if (!first)
			first = w->pres[wi];
		else if (w->pres[wi] != first)
			whole = 0;
		put_piece(w, pe, w->pres[wi], x0, end);
		for (i = 0; i < np; i++)
			d0[i] += sl[i] * (end - x0);
		x0 = end;
	}
#undef FRONT
	return whole ? first : 0;
}

/* Resolves pixels [x0, x1) with the faces present; cand is a face to try first
** (last row's), 0 for none. Returns the single face that won the whole span,
** or 0 when it split (or was empty). *kept: cand won without a search. */
static uint32_t solve_span(wk *w, pend_emit *pe, int32_t x0, int32_t x1, uint32_t cand, int *kept)
{
	uint32_t np = w->npres, i, win = 0, first = 0;
	int whole = 1;
	*kept = 0;
	if (np == 1) {
		put_piece(w, pe, w->pres[0], x0, x1);
		return w->pres[0];
	}
	if (np <= SOLVE_FAST)
		return solve_span_few(w, pe, x0, x1, cand, kept);
	if (cand) {
		/* last row's face: it must be present (its handle may have been reused)
		** and in front of every other face at both ends */
		const wface *c = FACE(w, cand);
		int ok = 0;
		for (i = 0; i < np; i++)
			if (w->pres[i] == cand)
				ok = 1;
		for (i = 0; ok && i < np; i++) {
			const wface *f = FACE(w, w->pres[i]);
			if (w->pres[i] == cand)
				continue;
			if (!in_front(w, c, f, x0) || !in_front(w, c, f, x1 - 1))
				ok = 0;
		}
		if (ok) {
			*kept = 1;
			put_piece(w, pe, cand, x0, x1);
			return cand;
		}
	}
	while (x0 < x1) {
		const wface *W;
		int32_t end = x1;
		win = w->pres[0];
		for (i = 1; i < np; i++)
			if (in_front(w, FACE(w, w->pres[i]), FACE(w, win), x0))
				win = w->pres[i];
		W = FACE(w, win);
		for (i = 0; i < np; i++) {
			const wface *f = FACE(w, w->pres[i]);
			if (w->pres[i] != win && in_front(w, f, W, x1 - 1)) {
				int32_t c = cross_px(w, f, W, x0);
				if (c < end)
					end = c;
			}
		}
		if (!first)
			first = win;
		else if (win != first)
			whole = 0;
		put_piece(w, pe, win, x0, end);
		x0 = end;
	}
	return whole ? first : 0;
}

static int all_opaque(const wk *w)
{
	uint32_t i;
	for (i = 0; i < w->npres; i++)
		if (!face_opaque(w, FACE(w, w->pres[i])))
			return 0;
	return 1;
}

static inline int present_add(wk *w, uint32_t fh)
{
	int err;
	if (w->npres >= w->cpres && (err = grow(w, &w->pres_h, &w->pres, &w->cpres, w->npres + 1)))
		return err;
	w->pres[w->npres++] = (uint16_t)fh;
	return 0;
}

/* Removes one copy of v from the n entries of a (order not kept); 0 when it
** was not there. */
static inline int take_u16(uint16_t *a, uint32_t *n, uint32_t v)
{
	uint32_t i;
	for (i = *n; i-- > 0;)
		if (a[i] == v) {
			a[i] = a[--*n];
			return 1;
		}
	return 0;
}

/* Removes one copy of fh from the present faces; 0 when it was not there. */
static inline int present_remove(wk *w, uint32_t fh)
{
	return take_u16(w->pres, &w->npres, fh);
}

/* ---- antialiasing: sub-rows with exact horizontal coverage -------------- */

/* Depth of f at x (Q16 pixels) on the current sub-row: the plane through the
** pixel centres, continued linearly between them. */
static int64_t depth_q16(const wk *w, const wface *f, int64_t x)
{
	int64_t px = pl_asr64(x - PL_Q16_ONE / 2, 16);
	int64_t fr = x - (px * PL_Q16_ONE + PL_Q16_ONE / 2);      /* [0, 2^16) */
	return depth_at(w, f, (int32_t)clamp64(px, -65536, 65536)) +
	       pl_asr64((int64_t)f->za * pow2(ZSH(f)) * fr, 16);
}

static int front_q16(const wk *w, const wface *f, const wface *g, int64_t x)
{
	int64_t a = depth_q16(w, f, x), b = depth_q16(w, g, x);
	return a < b || (a == b && face_before(f, g));
}

/* Where f gets in front of g in (xa, xb) (Q16), given g in front at xa. */
static int64_t cross_q16(const wk *w, const wface *f, const wface *g, int64_t xa)
{
	int64_t g0 = depth_q16(w, f, xa) - depth_q16(w, g, xa);
	int64_t ds = (int64_t)f->za * pow2(ZSH(f)) - (int64_t)g->za * pow2(ZSH(g));
	if (ds >= 0)
		return xa + 1;
	return xa + 1 + scaled_div(g0, -ds, 16, (int64_t)1 << 40);
}

/* Colour of face f at pixel x of the current row (shaded now). */
static void face_colour(wk *w, const wface *f, int32_t x, pl_c15 out[3])
{
	pl_frame *fr = w->fr;
	int32_t dv = w->row - f->yr * w->naa;
	int64_t sa = pow2(ASH(f)), v[3];
	uint32_t o, i;
	pl_shading mode;
	const pl_patch *patch = NULL;
	int k, kind;
	const pl_material *m = face_mat(w, f);
	prim_locate(w, (uint32_t)f->id - 1, &o, &i);
	if (w->sc->obj[o].mesh) {
		mode = fr->shade_mesh;
	} else {
		mode = fr->shade_patch;
		patch = &w->sc->obj[o].patches->patch[i];
	}
	kind = attr_kind(mode, patch != NULL);
	for (k = 0; k < 3; k++)
		v[k] = (int64_t)f->av[k] * 65536 + ((int64_t)f->aa[k] * (x - f->xr) + (int64_t)f->ab[k] * dv) * sa;
	if (mode == PL_SHADE_FLAT || kind == AT_RGB) {
		for (k = 0; k < 3; k++) {
			int64_t c = pl_asr64(mode == PL_SHADE_FLAT ? (int64_t)f->av[k] * 65536 : v[k], 15);
			out[k] = (pl_c15)clamp64(c, 0, PL_C_ONE);
		}
	} else {
		pl_q30 u[3];
		int16_t n16[3];
		pl_nvec3 nn;
		if (kind == AT_NRM) {
			if (pl_normalize64_q30(v[0], v[1], v[2], u))
				u[0] = u[1] = 0, u[2] = PL_Q30_ONE;
			nn = (pl_nvec3){ u[0], u[1], u[2] };
		} else {
			if (pl_patch_normal(patch, (pl_q30)clamp64(v[0], 0, PL_Q30_ONE),
			                    (pl_q30)clamp64(v[1], 0, PL_Q30_ONE), &nn))
				nn = (pl_nvec3){ 0, 0, PL_Q30_ONE };
			nn = pl_camera_dir_to_eye(&fr->cam, nn);
		}
		n16[0] = (int16_t)clamp64(pl_rshr64(nn.x, 15), -32767, 32767);
		n16[1] = (int16_t)clamp64(pl_rshr64(nn.y, 15), -32767, 32767);
		n16[2] = (int16_t)clamp64(pl_rshr64(nn.z, 15), -32767, 32767);
		pl_shade_fragment(fr, m, n16, x, w->prow,
		                  (pl_depth)clamp64(pl_asr64(depth_at(w, f, x), 8), 0, PL_DEPTH_FAR), out);
	}
}

/* Pixels touched by [xa, xb) (Q16) and the coverage of each, in Q30 of a row:
** calls put(x0, x1, cover) for runs of equal coverage. */
typedef struct aa_piece { uint32_t fh; int64_t xa, xb; } aa_piece;

static void emit_aa(wk *w, uint32_t fh, int64_t xa, int64_t xb)
{
	pl_q30 unit = (pl_q30)(PL_Q30_ONE / w->naa);
	int32_t p0 = (int32_t)(xa >> 16), p1 = (int32_t)((xb - 1) >> 16);
	if (xb <= xa)
		return;
	if (p0 == p1) {
		emit_cov(w, fh, p0, p0 + 1, PL_PUT_ADD, (pl_q30)(((xb - xa) * unit) >> 16));
		return;
	}
	emit_cov(w, fh, p0, p0 + 1, PL_PUT_ADD, (pl_q30)((((int64_t)(p0 + 1) * PL_Q16_ONE - xa) * unit) >> 16));
	if (p1 > p0 + 1)
		emit_cov(w, fh, p0 + 1, p1, PL_PUT_ADD, unit);
	emit_cov(w, fh, p1, p1 + 1, PL_PUT_ADD, (pl_q30)(((xb - (int64_t)p1 * PL_Q16_ONE) * unit) >> 16));
}

static void piece_aa(wk *w, aa_piece *pc, uint32_t fh, int64_t xa, int64_t xb)
{
	if (pc->fh == fh && pc->xb == xa) {
		pc->xb = xb;
		return;
	}
	if (pc->fh)
		emit_aa(w, pc->fh, pc->xa, pc->xb);
	pc->fh = fh;
	pc->xa = xa;
	pc->xb = xb;
}

/* A stack of faces (transparency) over [xa, xb): composited per pixel, back to
** front, and added with its coverage. */
static void stack_aa(wk *w, const uint16_t *ord, uint32_t op, uint32_t n, int64_t xa, int64_t xb)
{
	pl_frame *fr = w->fr;
	int32_t p0 = (int32_t)(xa >> 16), p1 = (int32_t)((xb - 1) >> 16), x;
	int64_t unit = PL_C_ONE / w->naa;
	pl_span sp;
	if (xb <= xa)
		return;
	for (x = p0; x <= p1; x++) {
		int64_t lo = xa > (int64_t)x * PL_Q16_ONE ? xa : (int64_t)x * PL_Q16_ONE;
		int64_t hi = xb < (int64_t)(x + 1) * PL_Q16_ONE ? xb : (int64_t)(x + 1) * PL_Q16_ONE;
		int64_t c[3] = { 0, 0, 0 }, A = 0;    /* premultiplied, Q15 */
		uint32_t i;
		int k;
		if (op < n) {
			pl_c15 o[3];
			face_colour(w, FACE(w, ord[op]), x, o);
			c[0] = o[0]; c[1] = o[1]; c[2] = o[2];
			A = PL_C_ONE;
		}
		for (i = op < n ? op : n; i > 0; i--) {
			const wface *f = FACE(w, ord[i - 1]);
			int64_t al = (PL_C_ONE - ((int64_t)face_mat(w, f)->transmit >> 15));
			pl_c15 t[3];
			face_colour(w, f, x, t);
			for (k = 0; k < 3; k++)
				c[k] = (c[k] * (PL_C_ONE - al) + t[k] * al) >> 15;
			A = (A * (PL_C_ONE - al) >> 15) + al;
		}
		if (A <= 0) {
			w->aa_cov[x] = 0;
			continue;
		}
		for (k = 0; k < 3; k++)
			w->aa_rgb[3 * x + k] = (pl_c15)clamp64(c[k] * PL_C_ONE / A, 0, PL_C_ONE);
		w->aa_cov[x] = (uint16_t)clamp64(((hi - lo) * unit >> 16) * A >> 15, 0, PL_C_ONE);
	}
	memset(&sp, 0, sizeof sp);
	sp.y = w->prow;
	sp.x0 = p0;
	sp.x1 = p1 + 1;
	sp.id = FACE(w, ord[0])->id;
	sp.mat = face_mat(w, FACE(w, ord[0]));
	sp.array = PL_SPAN_RGB | PL_SPAN_COVER;
	sp.interp = PL_SPAN_Z;
	sp.z = depth_at(w, FACE(w, ord[0]), p0) * 256;
	sp.dz = (int64_t)FACE(w, ord[0])->za * pow2(ZSH(FACE(w, ord[0]))) * 256;
	sp.rgba = w->aa_rgb + 3 * p0;
	sp.cova = w->aa_cov + p0;
	pl_line_put(fr, &sp, PL_PUT_ADD);
}

/* Resolves (xa, xb) of the current sub-row (Q16) with the faces present. */
static int solve_aa(wk *w, aa_piece *pc, int64_t xa, int64_t xb)
{
	uint32_t np = w->npres, i;
	int err;
	if (np == 1 && face_opaque(w, FACE(w, w->pres[0]))) {
		piece_aa(w, pc, w->pres[0], xa, xb);
		return 0;
	}
	if (!w->transp || all_opaque(w)) {
		while (xa < xb) {
			uint32_t win = w->pres[0];
			const wface *W;
			int64_t end = xb;
			for (i = 1; i < np; i++)
				if (front_q16(w, FACE(w, w->pres[i]), FACE(w, win), xa))
					win = w->pres[i];
			W = FACE(w, win);
			for (i = 0; i < np; i++) {
				const wface *f = FACE(w, w->pres[i]);
				if (w->pres[i] != win && front_q16(w, f, W, xb - 1)) {
					int64_t c = cross_q16(w, f, W, xa);
					if (c < end)
						end = c;
				}
			}
			piece_aa(w, pc, win, xa, end);
			xa = end;
		}
		return 0;
	}
	if ((err = grow(w, &w->ord_h, &w->ord, &w->cord, np)))
		return err;
	if (pc->fh) {
		emit_aa(w, pc->fh, pc->xa, pc->xb);
		pc->fh = 0;
	}
	while (xa < xb) {
		int64_t end = xb;
		uint32_t n = 0, op;
		for (i = 0; i < np; i++) {
			const wface *f = FACE(w, w->pres[i]);
			uint32_t lo = 0, hi = n, j;
			while (lo < hi) {
				uint32_t mid = (lo + hi) / 2;
				if (front_q16(w, FACE(w, w->ord[mid]), f, xa))
					lo = mid + 1;
				else
					hi = mid;
			}
			for (j = n; j > lo; j--)
				w->ord[j] = w->ord[j - 1];
			w->ord[lo] = w->pres[i];
			n++;
		}
		for (op = 0; op < n && !face_opaque(w, FACE(w, w->ord[op])); op++)
			;
		for (i = 0; i + 1 < n && i <= op; i++) {
			const wface *a = FACE(w, w->ord[i]), *b = FACE(w, w->ord[i + 1]);
			if (front_q16(w, b, a, xb - 1)) {
				int64_t c = cross_q16(w, b, a, xa);
				if (c < end)
					end = c;
			}
		}
		stack_aa(w, w->ord, op, n, xa, end);
		xa = end;
	}
	return 0;
}

static int walk_row_aa(wk *w)
{
	int64_t Wq = (int64_t)w->fr->width * PL_Q16_ONE, prev = 0;
	uint32_t i;
	aa_piece pc = { 0, 0, 0 };
	int err;
	w->npres = 0;
	for (i = 0; i < w->nael; i++) {
		wedge *e = EDGE(w, w->ael[i]);
		int64_t x = clamp64(e->x, 0, Wq);
		int s;
		if (x > prev && w->npres > 0 && (err = solve_aa(w, &pc, prev, x)))
			return err;
		for (s = 0; s < 2; s++) {
			uint32_t sl = e->f[s];
			wface *f;
			if (!sl)
				continue;
			f = FACE(w, FACE_H(sl));
			if (sl & FACE_OUT) {
				if (fcnt_add(f, -1) == 0)
					present_remove(w, FACE_H(sl));
			} else if (fcnt_add(f, 1) == 1 && (err = present_add(w, FACE_H(sl)))) {
				return err;
			}
		}
		if (x > prev)
			prev = x;
	}
	for (i = 0; i < w->npres; i++)
		fcnt_add(FACE(w, w->pres[i]), -fcnt(FACE(w, w->pres[i])));
	w->npres = 0;
	if (pc.fh)
		emit_aa(w, pc.fh, pc.xa, pc.xb);
	return 0;
}

/* ---- the active edge list ----------------------------------------------
** The AEL is sorted by x at the current sub-row. One pass per row walks it
** (merging in the edges that enter, sorted among themselves), resolves the
** spans, and writes the next row's AEL into the second array: an edge past its
** last row by then is retired, the others step x by dx and are put in order by
** insertion (coherence: one compare each when the order holds). */

/* Shell sort (Ciura's gaps) of the entering edges by pixel (in aux, see
** edge_activate); aux is the span face's slot again afterwards. */
#define FRESH_KEYS 96
static void fresh_sort(const wk *w, uint16_t *a, uint32_t n)
{
	static const uint8_t gaps[] = { 57, 23, 10, 4, 1 };
	unsigned g;
	uint32_t i;
	if (n <= FRESH_KEYS) {
		/* a row's usual worth: keys (pixel, handle) sorted on the stack */
		uint32_t key[FRESH_KEYS];
		for (i = 0; i < n; i++)
			key[i] = (uint32_t)EDGE(w, a[i])->aux << 16 | a[i];
		for (g = 0; g < sizeof gaps; g++) {
			uint32_t h = gaps[g];
			for (i = h; i < n; i++) {
				uint32_t v = key[i], j = i;
				while (j >= h && key[j - h] > v) {
					key[j] = key[j - h];
					j -= h;
				}
				key[j] = v;
			}
		}
		for (i = 0; i < n; i++)
			a[i] = (uint16_t)key[i];
		return;
	}
	for (g = 0; g < sizeof gaps; g++) {
		uint32_t h = gaps[g];
		for (i = h; i < n; i++) {
			uint16_t v = a[i];
			uint32_t j = i, key = EDGE(w, v)->aux;
			while (j >= h && EDGE(w, a[j - h])->aux > key) {
				a[j] = a[j - h];
				j -= h;
			}
			a[j] = v;
		}
	}
}

/* The entering edges merged into the AEL in x order (for the antialiased walk,
** which needs exact x order, not only pixel order). */
static int ael_merge(wk *w)
{
	uint32_t i, j, k;
	int err;
	if (!w->nnew)
		return 0;
	fresh_sort(w, w->fresh, w->nnew);
	if ((err = grow(w, &w->ael_h, &w->ael, &w->cael, w->nael + w->nnew)))
		return err;
	i = w->nael;
	j = w->nnew;
	k = w->nael + w->nnew;
	while (j > 0) {
		if (i > 0 && edge_px(w, EDGE(w, w->ael[i - 1])->x) > EDGE(w, w->fresh[j - 1])->aux)
			w->ael[--k] = w->ael[--i];
		else
			w->ael[--k] = w->fresh[--j];
	}
	for (i = 0; i < w->nael + w->nnew; i++)
		EDGE(w, w->ael[i])->aux = 0;
	w->nael += w->nnew;
	w->nnew = 0;
	/* in pixel order now: by x within a pixel too */
	for (i = 1; i < w->nael; i++) {
		uint16_t eh = w->ael[i];
		int32_t x = EDGE(w, eh)->x;
		for (j = i; j > 0 && EDGE(w, w->ael[j - 1])->x > x; j--)
			w->ael[j] = w->ael[j - 1];
		w->ael[j] = eh;
	}
	return 0;
}

/* The next row's AEL is written over this row's as the walk consumes it (never
** ahead of what it has read): edge eh (x at the current row, already used) goes
** on to sub-row `next` into out[*k] in x order, or, past its last row, onto the
** list of retired edges (linked through x, freed once the row is done with their
** faces). */
typedef struct wnext {
	uint16_t *out;
	uint32_t k, dead, moved, dead_h;
	int32_t lastx, next;
} wnext;

static inline void ael_keep(const wk *w, wnext *nx, uint32_t eh, wedge *e)
{
	int32_t x;
	uint32_t q;
	if ((int32_t)e->last < nx->next) {
		e->x = (int32_t)nx->dead_h;
		nx->dead_h = eh;
		nx->dead++;
		return;
	}
	if (nx->next - w->row == 1) {
		/* the usual step, in 32 bits (cores without a cheap 64-bit add):
		** saturated exactly as sat32() would */
		uint32_t r = (uint32_t)e->x + (uint32_t)e->dx;
		x = (int32_t)r;
		if ((int32_t)(((uint32_t)e->x ^ r) & ((uint32_t)e->dx ^ r)) < 0)
			x = e->dx < 0 ? INT32_MIN : INT32_MAX;
	} else {
		x = sat32((int64_t)e->x + (int64_t)(nx->next - w->row) * e->dx);
	}
	e->x = x;
	q = nx->k++;
	if (x >= nx->lastx) {
		nx->out[q] = (uint16_t)eh;
		nx->lastx = x;
		return;
	}
	nx->moved++;
	while (q > 0 && EDGE(w, nx->out[q - 1])->x > x) {
		nx->out[q] = nx->out[q - 1];
		q--;
	}
	nx->out[q] = (uint16_t)eh;
}

static void ael_done(wk *w, const wnext *nx)
{
	uint32_t h = nx->dead_h;
	while (h) {
		uint32_t t = (uint32_t)EDGE(w, h)->x;
		free_edge(w, h);
		h = t;
	}
	w->nael = nx->k;
	w->changed = nx->dead + nx->moved;   /* for the next row's coherence */
}

static void ael_next_init(wnext *nx, uint16_t *out, int32_t next)
{
	nx->out = out;
	nx->k = nx->dead = nx->moved = nx->dead_h = 0;
	nx->lastx = INT32_MIN;
	nx->next = next;
}

/* After the antialiased walk: the AEL stepped to sub-row `next`. */
static int ael_step(wk *w, int32_t next)
{
	wnext nx;
	uint32_t i;
	ael_next_init(&nx, w->ael, next);
	for (i = 0; i < w->nael; i++)
		ael_keep(w, &nx, w->ael[i], EDGE(w, w->ael[i]));
	ael_done(w, &nx);
	return 0;
}

/* Face fh on at this crossing. Without antialiasing the walk keeps no counts
** in the faces: the present faces are a multiset (a face toggled on twice is
** there twice), and a face toggled off before it was on (its edges' x rounded
** past each other near a vertex) waits in `eo` to cancel its own toggle on, so
** the set is always that of the counts (present while on - off >= 1). */
static inline int face_on(wk *w, uint32_t fh)
{
	return take_u16(w->eo, &w->neo, fh) ? 0 : present_add(w, fh);
}

static inline int face_off(wk *w, uint32_t fh)
{
	if (present_remove(w, fh))
		return 0;
	if (w->neo >= w->ceo) {
		uint16_t *a = grow_any(w, &w->eo_h, w->eo, &w->ceo, w->neo + 1, sizeof *a, 8);
		if (!a)
			return PL_ERR_NOMEM;
		w->eo = a;
	}
	w->eo[w->neo++] = (uint16_t)fh;
	return 0;
}

#define WALK_FEW 8
/* Walks the AEL (and the entering edges, merged in by pixel) of the current
** sub-row: faces on and off at each crossing, spans resolved between; then every
** edge steps on to the sub-row `next` (see above). Edges need only be in pixel
** order here: the spans between crossings at one pixel are empty. */
static int walk_row(wk *w, int coherent, int32_t next)
{
	uint32_t i = 0, j = 0, n = w->nael, nf = w->nnew;
	uint32_t prev = 0, fp = UINT32_MAX;
	const uint16_t *in, *fr = w->fresh;
	wnext nx;
	wedge *pe_ = NULL;
	pend_emit pe = { 0, 0, 0 };
	int err, all_kept = coherent, general = PL_WITH_TRANSPARENCY && w->transp;
	if ((err = grow(w, &w->ael_h, &w->ael, &w->cael, n + nf)))
		return err;
	/* this row's AEL moves up by the entering edges: the next one is written
	** from the bottom, at most as far as the walk has read */
	if (nf) {
		memmove(w->ael + nf, w->ael, (size_t)n * sizeof *w->ael);
		fresh_sort(w, w->fresh, nf);
		fp = EDGE(w, fr[0])->aux;
	}
	in = w->ael + nf;
	ael_next_init(&nx, w->ael, next);
	w->npres = 0;
	w->neo = 0;
	while (i < n || j < nf) {
		uint32_t eh, s, p, np;
		wedge *e;
		/* the next edge in pixel order: the AEL's first on ties */
		if (i < n) {
			eh = in[i];
			e = EDGE(w, eh);
			p = edge_px(w, e->x);
			if (fp < p) {
				p = fp;
				eh = fr[j];
				e = EDGE(w, eh);
				e->aux = 0;
				fp = ++j < nf ? EDGE(w, fr[j])->aux : UINT32_MAX;
			} else {
				i++;
			}
		} else {
			p = fp;
			eh = fr[j];
			e = EDGE(w, eh);
			e->aux = 0;
			fp = ++j < nf ? EDGE(w, fr[j])->aux : UINT32_MAX;
		}
		if (p > prev && pe_) {
			/* the span [prev, p) right of the last crossing */
			uint32_t win = 0;
			int kept = 0;
			np = w->npres;
			if (np && general && !all_opaque(w)) {
				if ((err = solve_span_transp(w, &pe, (int32_t)prev, (int32_t)p)))
					return err;
			} else if (np) {
				if (w->st)
					w->st->fragments += np * (p - prev);
				if (np == 1) {
					win = w->pres[0];
				} else if (np == 2) {
					/* the usual pair (a surface and the one behind it): nearer at
					** both ends is nearer throughout */
					const wface *a = FACE(w, w->pres[0]), *b = FACE(w, w->pres[1]);
					int64_t as = (int64_t)a->za * pow2(ZSH(a)), bs = (int64_t)b->za * pow2(ZSH(b));
					int64_t a0 = depth_at(w, a, (int32_t)prev), b0 = depth_at(w, b, (int32_t)prev);
					int64_t a1 = a0 + as * (p - 1 - prev), b1 = b0 + bs * (p - 1 - prev);
					win = a0 < b0 && a1 < b1 ? w->pres[0] : b0 < a0 && b1 < a1 ? w->pres[1] : 0;
					kept = win && coherent && win == pe_->aux;
				} else if (np <= WALK_FEW) {
					/* a few layers (silhouettes, the handle before the body): the
					** face nearest at x0, if nearest at p - 1 too */
					int64_t d0[WALK_FEW], d1[WALK_FEW];
					uint32_t q, b = 0;
					for (q = 0; q < np; q++) {
						const wface *f = FACE(w, w->pres[q]);
						d0[q] = depth_at(w, f, (int32_t)prev);
						d1[q] = d0[q] + (int64_t)f->za * pow2(ZSH(f)) * (p - 1 - prev);
						if (d0[q] < d0[b])
							b = q;
					}
					for (q = 0; q < np; q++)
						if (q != b && (d0[q] <= d0[b] || d1[q] <= d1[b]))
							break;
					if (q == np) {
						win = w->pres[b];
						kept = coherent && win == pe_->aux;
					}
				}
				if (win) {
					/* pieces of one face that touch go out as one */
					if (pe.fh == win && pe.x1 == (int32_t)prev) {
						pe.x1 = (int32_t)p;
					} else {
						if (pe.fh)
							emit(w, pe.fh, pe.x0, pe.x1);
						pe.fh = win;
						pe.x0 = (int32_t)prev;
						pe.x1 = (int32_t)p;
					}
				} else {
					/* ties, crossings, more faces: the general solver */
					win = solve_span(w, &pe, (int32_t)prev, (int32_t)p, coherent ? pe_->aux : 0,
					                 &kept);
				}
				if (np > 1 && !kept)
					all_kept = 0;
			}
			pe_->aux = (uint16_t)win;
		}
		if (p > prev)
			prev = p;
		for (s = 0; s < 2; s++) {
			uint32_t sl = e->f[s];
			if (sl && (err = sl & FACE_OUT ? face_off(w, FACE_H(sl)) : face_on(w, FACE_H(sl))))
				return err;
		}
		ael_keep(w, &nx, eh, e);
		pe_ = e;
	}
	w->npres = 0;
	if (pe.fh)
		emit(w, pe.fh, pe.x0, pe.x1);
	if (coherent && all_kept && w->st)
		w->st->coherent_lines++;
	w->nnew = 0;
	ael_done(w, &nx);
	return 0;
}

/* ---- Warnock (Coviak 1981, 4.1) ------------------------------------------
** Window subdivision over a band of K rows (the whole frame when opts->band is
** 0): a window is blank (no face left), homogeneous (a surrounder in front of
** every other face left at the window's four corner pixel centres: depth is
** affine, so it is in front at every pixel centre between them), or split into
** four; a one-pixel window takes the face nearest at its centre. Each sub-window
** is tested only against the faces its parent passed down (those not disjoint
** from it). Faces come from the Y scan: a band enters the primitives that start
** by its last row and frees the triangles that ended before its first, so with
** --band the memory is the band's faces plus a K-row buffer of face handles, and
** rows leave in order through the same pipeline. Interlaced: the bands are made
** of one field's rows. */

/* Inside test of pixel centre (X, Y) (Q16) against triangle t: edge functions at
** 1/256 pixel; a centre on an edge belongs to the triangle for which the edge
** runs up or right (the other triangle of a shared edge sees it run the other
** way), so shared edges give every centre to one triangle. */
static int tri_inside(const wtri *t, int64_t X, int64_t Y)
{
	int64_t x[3], y[3], px = pl_rshr64(X, 8), py = pl_rshr64(Y, 8), area;
	int k, flip;
	for (k = 0; k < 3; k++) {
		x[k] = pl_rshr64(t->x[k], 8);
		y[k] = pl_rshr64(t->y[k], 8);
	}
	area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
	if (area == 0)
		return 0;
	flip = area < 0;
	for (k = 0; k < 3; k++) {
		int a = k, b = (k + 1) % 3;
		int64_t dx = x[b] - x[a], dy = y[b] - y[a], e;
		if (flip) {
			dx = -dx;
			dy = -dy;
		}
		e = dx * (py - y[flip ? b : a]) - dy * (px - x[flip ? b : a]);
		if (e < 0 || (e == 0 && !(dy < 0 || (dy == 0 && dx > 0))))
			return 0;
	}
	return 1;
}

/* 0 disjoint from the window's pixel centres, 1 intersecting, 2 surrounding. */
static int tri_classify(const wtri *t, const int64_t cx[2], const int64_t cy[2])
{
	int64_t xmin = t->x[0], xmax = t->x[0], ymin = t->y[0], ymax = t->y[0];
	int k, in = 0;
	for (k = 1; k < 3; k++) {
		xmin = t->x[k] < xmin ? t->x[k] : xmin;
		xmax = t->x[k] > xmax ? t->x[k] : xmax;
		ymin = t->y[k] < ymin ? t->y[k] : ymin;
		ymax = t->y[k] > ymax ? t->y[k] : ymax;
	}
	if (xmax < cx[0] || xmin > cx[1] || ymax < cy[0] || ymin > cy[1])
		return 0;
	for (k = 0; k < 4; k++)
		in += tri_inside(t, cx[k & 1], cy[k >> 1]);
	if (in == 4)
		return 2;
	if (in == 0) {
		/* a separating edge: all four corners strictly outside one edge line */
		int64_t x[3], y[3], area;
		int e;
		for (k = 0; k < 3; k++) {
			x[k] = pl_rshr64(t->x[k], 8);
			y[k] = pl_rshr64(t->y[k], 8);
		}
		area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
		if (area == 0)
			return 0;
		for (e = 0; e < 3; e++) {
			int a = e, b = (e + 1) % 3, out = 0;
			for (k = 0; k < 4; k++) {
				int64_t px = pl_rshr64(cx[k & 1], 8), py = pl_rshr64(cy[k >> 1], 8);
				int64_t v = (x[b] - x[a]) * (py - y[a]) - (y[b] - y[a]) * (px - x[a]);
				out += area > 0 ? v < 0 : v > 0;
			}
			if (out == 4)
				return 0;
		}
	}
	return 1;
}

typedef struct wband {
	uint16_t *buf;              /* K rows of face handles */
	int32_t rows;               /* rows in this band */
	int32_t first, step, b0;    /* band row i is image row first + step * (b0 + i) */
} wband;

static void band_fill(const wk *w, wband *b, int32_t x0, int32_t i0, int32_t x1, int32_t i1,
                      uint32_t fh)
{
	int32_t i, x;
	for (i = i0; i < i1; i++)
		for (x = x0; x < x1; x++)
			b->buf[(size_t)i * (size_t)w->fr->width + (size_t)x] = (uint16_t)fh;
}

/* depth of face fh at pixel (x, image row y) */
static inline int64_t depth_px(const wk *w, uint32_t fh, int32_t x, int32_t y)
{
	const wface *f = FACE(w, fh);
	return face_depth(f, x, y - f->yr);
}

static int front_px(const wk *w, uint32_t a, uint32_t b, int32_t x, int32_t y)
{
	int64_t da = depth_px(w, a, x, y), db = depth_px(w, b, x, y);
	return da < db || (da == db && face_before(FACE(w, a), FACE(w, b)));
}

static int window(wk *w, wband *b, int32_t x0, int32_t i0, int32_t x1, int32_t i1,
                  const uint16_t *list, uint32_t n)
{
	pl_arena *ar = w->fr->arena;
	size_t mark = pl_arena_mark(ar);
	int32_t ya = b->first + b->step * (b->b0 + i0), yb = b->first + b->step * (b->b0 + i1 - 1);
	int64_t cx[2], cy[2];
	uint16_t *mine;
	uint32_t k, m = 0, nsur = 0, crit = 0;
	int err = 0;
	cx[0] = (int64_t)x0 * PL_Q16_ONE + PL_Q16_ONE / 2;
	cx[1] = (int64_t)(x1 - 1) * PL_Q16_ONE + PL_Q16_ONE / 2;
	cy[0] = (int64_t)ya * PL_Q16_ONE + PL_Q16_ONE / 2;
	cy[1] = (int64_t)yb * PL_Q16_ONE + PL_Q16_ONE / 2;
	if (!(mine = pl_arena_array(ar, n ? n : 1, sizeof *mine)))
		return PL_ERR_NOMEM;
	/* the faces passed down that this window still sees; the nearest surrounder */
	for (k = 0; k < n; k++) {
		const wtri *t = pl_pool_ptr(&w->pool, list[k]);
		int c = tri_classify(t, cx, cy);
		if (!c)
			continue;
		mine[m++] = list[k];
		if (c == 2) {
			nsur++;
			if (!crit || front_px(w, t->face, ((const wtri *)pl_pool_ptr(&w->pool, crit))->face, x0, ya))
				crit = list[k];
		}
	}
	if (m == 0) {
		band_fill(w, b, x0, i0, x1, i1, 0);           /* blank: background */
		goto out;
	}
	if (x1 - x0 == 1 && i1 - i0 == 1) {
		/* a pixel: the nearest face whose triangle holds its centre */
		uint32_t best = 0;
		for (k = 0; k < m; k++) {
			const wtri *t = pl_pool_ptr(&w->pool, mine[k]);
			if (tri_inside(t, cx[0], cy[0]) && (!best || front_px(w, t->face, best, x0, ya)))
				best = t->face;
		}
		band_fill(w, b, x0, i0, x1, i1, best);
		goto out;
	}
	if (nsur) {
		/* the critical surrounder against every other face at the four corners */
		uint32_t cf = ((const wtri *)pl_pool_ptr(&w->pool, crit))->face;
		int ok = 1;
		for (k = 0; k < m && ok; k++) {
			uint32_t f = ((const wtri *)pl_pool_ptr(&w->pool, mine[k]))->face;
			int c;
			if (mine[k] == crit)
				continue;
			for (c = 0; c < 4 && ok; c++)
				ok = front_px(w, cf, f, c & 1 ? x1 - 1 : x0, c >> 1 ? yb : ya);
		}
		if (ok) {
			band_fill(w, b, x0, i0, x1, i1, cf);
			goto out;
		}
	}
	{
		/* four sub-windows (two when one side is a single pixel) */
		int32_t xm = x1 - x0 > 1 ? (x0 + x1) / 2 : x1, im = i1 - i0 > 1 ? (i0 + i1) / 2 : i1;
		if ((err = window(w, b, x0, i0, xm, im, mine, m)))
			goto out;
		if (xm < x1 && (err = window(w, b, xm, i0, x1, im, mine, m)))
			goto out;
		if (im < i1 && (err = window(w, b, x0, im, xm, i1, mine, m)))
			goto out;
		if (xm < x1 && im < i1 && (err = window(w, b, xm, im, x1, i1, mine, m)))
			goto out;
	}
out:
	pl_arena_release(ar, mark);
	return err;
}

/* A band's faces must all fit in the pool at once (15-bit handles: 256 KiB),
** which a finely diced scene in a tall band does not (the teapot at dice 16 in
** one whole-frame window: 16,384 triangles). Nothing of a band goes out before
** its windows are resolved, so when it fails the pass starts over from that
** band with bands of half the rows (*K, kept for the rest of the frame): the
** pool is emptied, and entering again skips every triangle that ended before
** the band. The picture is the same (windows end at pixel centres either way).
** A patch enters all its cells at once, so even one row can fail; then the
** error stands. */
static int warnock_band(wk *w, uint16_t *buf, int32_t b0, int32_t K, int32_t nrows);

static int warnock_pass(wk *w, int pass, uint16_t *buf, int32_t *Kp)
{
	pl_frame *fr = w->fr;
	int32_t nrows, b0, K = *Kp;
	int err = 0;
	pl_yscan_pass(&w->ys, pass);
	pl_pool_reset(&w->pool);
	w->patches = 0;
	w->tris = 0;
	nrows = (fr->height - w->ys.first + w->ys.step - 1) / w->ys.step;
	for (b0 = 0; b0 < nrows; b0 += K) {
		if (err == PL_ERR_NOMEM) {
			if (K <= 1)
				return err;   /* one row does not fit */
			K = (K + 1) / 2;
			*Kp = K;
			pl_yscan_pass(&w->ys, pass);
			pl_pool_reset(&w->pool);
			w->patches = 0;
			w->tris = 0;
		}
		w->emitted = 0;
		err = warnock_band(w, buf, b0, K, nrows);
		if (err == PL_ERR_NOMEM && !w->emitted)
			b0 -= K;        /* the same band again, smaller */
		else if (err)
			return err;
	}
	return err;
}

static int warnock_band(wk *w, uint16_t *buf, int32_t b0, int32_t K, int32_t nrows)
{
	pl_frame *fr = w->fr;
	int32_t W = fr->width;
	int err;
	wband b;
	uint32_t a, e, k, h, prev, n = 0;
	uint16_t *list;
	int32_t i, ylast;
	size_t mark;
	b.buf = buf;
	b.rows = nrows - b0 < K ? nrows - b0 : K;
	b.first = w->ys.first;
	b.step = w->ys.step;
	b.b0 = b0;
	w->band_lo = b.first + b.step * b0;
	ylast = b.first + b.step * (b0 + b.rows - 1);
	/* retire the triangles that ended before the band */
	for (prev = 0, h = w->tris; h;) {
		wtri *t = pl_pool_ptr(&w->pool, h);
		uint32_t nx = t->next;
		if (t->last < w->band_lo) {
			if (prev)
				((wtri *)pl_pool_ptr(&w->pool, prev))->next = (uint16_t)nx;
			else
				w->tris = nx;
			free_face_ref(w, t->face);
			pl_pool_free(&w->pool, h, sizeof(wtri));
		} else {
			prev = h;
		}
		h = nx;
	}
	/* enter what starts by the band's last row */
	w->row = w->prow = ylast;
	pl_yscan_entering(&w->ys, ylast, &a, &e);
	for (k = a; k < e; k++) {
		uint32_t o, i2;
		prim_locate(w, w->ys.order[k], &o, &i2);
		err = IS_MESH(w, o) ? enter_face(w, o, i2) : enter_patch(w, o, i2);
		if (err)
			return err;
	}
	if ((err = patches_row(w)))
		return err;
	mark = pl_arena_mark(fr->arena);
	for (h = w->tris; h; h = ((wtri *)pl_pool_ptr(&w->pool, h))->next)
		n++;
	if (!(list = pl_arena_array(fr->arena, n ? n : 1, sizeof *list)))
		return PL_ERR_NOMEM;
	n = 0;
	for (h = w->tris; h; h = ((wtri *)pl_pool_ptr(&w->pool, h))->next)
		list[n++] = (uint16_t)h;
	err = window(w, &b, 0, 0, W, b.rows, list, n);
	pl_arena_release(fr->arena, mark);
	if (err)
		return err;
	for (i = 0; i < b.rows; i++) {
		int32_t y = b.first + b.step * (b0 + i), x = 0;
		const uint16_t *r = buf + (size_t)i * (size_t)W;
		w->row = w->prow = y;
		w->emitted = 1;
		pl_line_begin(fr, y);
		while (x < W) {
			int32_t x1 = x + 1;
			while (x1 < W && r[x1] == r[x])
				x1++;
			if (r[x])
				emit(w, r[x], x, x1);
			x = x1;
		}
		if ((err = pl_line_end(fr)))
			return err;
	}
	return 0;
}

static int setup(wk *w, pl_frame *fr);

static int warnock_render(pl_frame *fr)
{
	wk w;
	int p, err;
	int32_t K;
	uint16_t *buf;
	pl_render_opts o = *fr->opts;
	const pl_render_opts *saved = fr->opts;
	/* Warnock resolves pixel centres: no sub-rows */
	o.aa = 1;
	fr->opts = &o;
	err = setup(&w, fr);
	fr->opts = saved;
	if (err)
		return err;
	w.warnock = 1;
	K = fr->opts->band ? (int32_t)fr->opts->band : fr->height;
	if (K > fr->height)
		K = fr->height;
	/* the band buffer goes below the pool */
	pl_pool_reset(&w.pool);
	if (!(buf = pl_arena_array(fr->arena, (size_t)K * (size_t)fr->width, sizeof *buf)))
		return PL_ERR_NOMEM;
	if (fr->stats && !fr->opts->band)
		fr->stats->framebuffer += (size_t)K * (size_t)fr->width * sizeof *buf;
	pl_pool_init(&w.pool, fr->arena);
	for (p = 0; p < w.ys.npasses; p++)
		if ((err = warnock_pass(&w, p, buf, &K)))
			return err;
	return 0;
}

int pl_scene_triangles(pl_frame *fr, pl_tri_sink sink, void *ctx)
{
	wk w;
	uint32_t k;
	int err;
	pl_render_opts o = *fr->opts;
	const pl_render_opts *saved = fr->opts;
	size_t mark = pl_arena_mark(fr->arena);
	o.aa = 1;
	fr->opts = &o;
	err = setup(&w, fr);
	fr->opts = saved;
	if (err)
		return err;
	w.sink = sink;
	w.sink_ctx = ctx;
	w.warnock = 1;                  /* no edges */
	w.row = w.prow = fr->height - 1;  /* every cell enters at once */
	w.band_lo = 0;
	/* one primitive at a time: a patch's cells all enter, its lines are freed */
	for (k = 0; k < w.obj_first[w.sc->nobj] && !err; k++) {
		uint32_t o2, i;
		prim_locate(&w, k, &o2, &i);
		if (IS_MESH(&w, o2)) {
			err = enter_face(&w, o2, i);
		} else {
			err = enter_patch(&w, o2, i);
			if (!err)
				err = patches_row(&w);
		}
	}
	pl_pool_reset(&w.pool);
	pl_arena_release(fr->arena, mark);
	return err;
}

/* ---- the frame ----------------------------------------------------------- */

static int setup(wk *w, pl_frame *fr)
{
	const pl_scene *s = fr->scene;
	uint32_t k, total = 0;
	int err;
	memset(w, 0, sizeof *w);
	w->fr = fr;
	w->sc = s;
	w->st = fr->stats;
	w->n = fr->opts->dice;
	w->naa = (int32_t)fr->opts->aa;
	w->vrows = fr->height * w->naa;
	if (w->vrows > 65535)
		return PL_ERR_ARG;   /* sub-rows are 16-bit in the edge records */
	/* features a lean build left out (config.h) */
	if ((!PL_WITH_AA && w->naa > 1) ||
	    (!PL_WITH_PHONG && (fr->shade_mesh == PL_SHADE_PHONG || fr->shade_mesh == PL_SHADE_EXACT ||
	                        fr->shade_patch == PL_SHADE_PHONG || fr->shade_patch == PL_SHADE_EXACT)))
		return PL_ERR_UNSUPPORTED;
	for (k = 0; k < s->nobj; k++)
		if (!PL_WITH_MESHES && s->obj[k].mesh)
			return PL_ERR_UNSUPPORTED;
	for (k = 0; k < s->nmat; k++)
		if (!PL_WITH_TRANSPARENCY && s->mat[k].transmit > 0)
			return PL_ERR_UNSUPPORTED;
	w->obj_first = pl_arena_array(fr->arena, (size_t)s->nobj + 1, sizeof *w->obj_first);
	w->cn = pl_arena_array(fr->arena, s->nobj ? s->nobj : 1, sizeof *w->cn);
	if (!w->obj_first || !w->cn)
		return PL_ERR_NOMEM;
	for (k = 0; k < s->nobj; k++) {
		const pl_object *o = &s->obj[k];
		w->obj_first[k] = total;
		total += o->mesh ? o->mesh->nface : o->patches ? o->patches->n : 0;
		w->cn[k] = NULL;
		if (PL_WITH_MESHES && o->mesh && !o->mesh->nrm && fr->shade_mesh != PL_SHADE_FLAT &&
		    (err = pl_mesh_corner_normals(o->mesh, fr->opts->crease_cos, fr->arena, &w->cn[k])))
			return err;
	}
	w->obj_first[s->nobj] = total;
	for (k = 0; k < s->nmat; k++)
		if (s->mat[k].transmit > 0)
			w->transp = 1;
	{
		/* one shading for every face (the usual case) spares a lookup per span */
		int meshes = 0, patches = 0;
		for (k = 0; k < s->nobj; k++) {
			meshes |= s->obj[k].mesh != NULL;
			patches |= s->obj[k].patches != NULL;
		}
		w->kind = -1;
		if (meshes != patches) {
			w->mode = (int)(meshes ? fr->shade_mesh : fr->shade_patch);
			w->kind = attr_kind((pl_shading)w->mode, patches);
			/* colour planes (Gouraud) or a constant colour (flat) in every face */
			w->fast_rgb = w->mode == PL_SHADE_FLAT ? 2 : w->kind == AT_RGB ? 1 : 0;
		}
	}
	if (w->naa > 1 && w->transp) {
		w->aa_rgb = pl_arena_array(fr->arena, 3 * (size_t)fr->width, sizeof *w->aa_rgb);
		w->aa_cov = pl_arena_array(fr->arena, (size_t)fr->width, sizeof *w->aa_cov);
		if (!w->aa_rgb || !w->aa_cov)
			return PL_ERR_NOMEM;
	}
	w->bw = pl_arena_array(fr->arena, ((size_t)w->n + 1) * 8, sizeof *w->bw);
	if (!w->bw)
		return PL_ERR_NOMEM;
	for (k = 0; k <= w->n; k++)
		bern_weights(pl_dice_param(k, w->n), w->bw + 8 * k);
	w->eye = pl_arena_array(fr->arena, 4, sizeof *w->eye);
	if (!w->eye)
		return PL_ERR_NOMEM;
	if ((err = pl_yscan_init(&w->ys, fr, total, prim_rows, w)))
		return err;
	pl_pool_init(&w->pool, fr->arena);
	return 0;
}

static int run_pass(wk *w, int pass)
{
	pl_frame *fr = w->fr;
	int32_t y, H = fr->height;
	int err;
	pl_yscan_pass(&w->ys, pass);
	pl_pool_reset(&w->pool);
	w->ord_h = w->cord = 0;
	w->ord = NULL;
	w->ael_h = w->pres_h = w->new_h = w->eo_h = 0;
	w->ael = w->pres = w->fresh = w->eo = NULL;
	w->nael = w->cael = w->npres = w->cpres = w->nnew = w->cnew = w->neo = w->ceo = 0;
	w->changed = 0;
	memset(w->bucket, 0, (size_t)w->vrows * sizeof *w->bucket);
	w->patches = 0;
	w->last_row = -1;
	for (y = w->ys.first; y < H; y += w->ys.step) {
		uint32_t a, b, k;
		int32_t sub;
		w->prow = w->band_lo = y;
		pl_line_begin(fr, y);
		for (sub = 0; sub < w->naa; sub++) {
			int coherent;
			int32_t next;
			w->row = y * w->naa + sub;
			/* the next sub-row of this pass (past the image after its last) */
			next = sub + 1 < w->naa ? w->row + 1 : (y + w->ys.step) * w->naa;
			if ((err = ael_enter(w)))
				return err;
			if (sub == 0) {
				pl_yscan_entering(&w->ys, y, &a, &b);
				for (k = a; k < b; k++) {
					uint32_t o, i;
					prim_locate(w, w->ys.order[k], &o, &i);
					err = IS_MESH(w, o) ? enter_face(w, o, i) : enter_patch(w, o, i);
					if (err)
						return err;
				}
				if ((err = patches_row(w)))
					return err;
			}
			if (PL_WITH_AA && w->naa > 1) {
				if (!(err = ael_merge(w)) && !(err = walk_row_aa(w)))
					err = ael_step(w, next);
			} else {
				coherent = w->last_row >= 0 && w->changed == 0 && w->nael + w->nnew > 0;
				err = walk_row(w, coherent, next);
			}
			if (err)
				return err;
			w->last_row = w->row;
		}
		if ((err = pl_line_end(fr)))
			return err;
	}
	return 0;
}

static int watkins_render(pl_frame *fr)
{
	wk w;
	int p, err;
	if ((err = setup(&w, fr)))
		return err;
	/* the pending edges' buckets go below the pool */
	pl_pool_reset(&w.pool);
	if (!(w.bucket = pl_arena_array(fr->arena, (size_t)w.vrows, sizeof *w.bucket)))
		return PL_ERR_NOMEM;
	pl_pool_init(&w.pool, fr->arena);
	for (p = 0; p < w.ys.npasses; p++)
		if ((err = run_pass(&w, p)))
			return err;
	return 0;
}

/* An upper bound: every primitive active at once (the peak is far lower; --stats
** reports it). */
static size_t watkins_arena_bytes(const pl_frame *fr)
{
	const pl_scene *s = fr->scene;
	uint32_t k, total = 0, n = fr->opts->dice;
	size_t b = ((size_t)s->nobj + 1) * (sizeof(uint32_t) + sizeof(void *)) + 4 * PL_ARENA_ALIGN;
	size_t faces = 0, edges = 0, pool = 0, cn = 0;
	for (k = 0; k < s->nobj; k++) {
		const pl_object *o = &s->obj[k];
		if (o->mesh) {
			const pl_mesh *m = o->mesh;
			size_t nc = m->face_start[m->nface];
			total += m->nface;
			faces += (nc - 2 * (size_t)m->nface + 6 * (size_t)m->nface);
			edges += (nc + 12 * (size_t)m->nface);
			if (!m->nrm && fr->shade_mesh != PL_SHADE_FLAT) {
				size_t e = nc * sizeof(pl_nvec3) * 2 + m->nface * sizeof(pl_nvec3) +
				           ((size_t)m->npos + 1) * sizeof(uint32_t) + nc * sizeof(uint32_t) + 4 * PL_ARENA_ALIGN;
				cn += e;
			}
		} else if (o->patches) {
			size_t cells = (size_t)n * n * o->patches->n;
			total += o->patches->n;
			faces += 2 * cells * 7;                  /* clipped cells fan up to 7 */
			edges += cells * 16;
			pool += o->patches->n * (patch_bytes(n, n * n, 0) + PL_POOL_UNIT +
			                         ((size_t)n + 1) * (line_bytes(n, 1) + PL_POOL_UNIT) +
			                         ((size_t)(n + 1) * (n + 1)) * sizeof(pl_q16) + 4 * (size_t)n * n +
			                         PL_POOL_UNIT);
		}
	}
	b += cn + ((size_t)n + 1) * 8 * sizeof(int32_t) + 16 * sizeof(pl_vec3) + PL_ARENA_ALIGN +
	     pl_yscan_bytes(fr, total);
	pool += faces * ((sizeof(wface) + PL_POOL_UNIT - 1) / PL_POOL_UNIT * PL_POOL_UNIT) +
	        edges * ((sizeof(wedge) + PL_POOL_UNIT - 1) / PL_POOL_UNIT * PL_POOL_UNIT);
	/* the AEL, the entering edges, the present set and the faces off early,
	** grown by doubling, and the pending edges' buckets */
	pool += 4 * (4 * (edges + faces) * sizeof(uint16_t) + 64 * sizeof(uint16_t));
	b += (size_t)fr->height * fr->opts->aa * sizeof(uint16_t) + PL_ARENA_ALIGN;
	return b + pool + PL_POOL_UNIT;
}

const pl_method pl_method_watkins = {
	"watkins", PL_M_MESHES | PL_M_STREAMS | PL_M_DIRECT, watkins_render, watkins_arena_bytes
};

size_t pl_scene_triangles_bytes(const pl_frame *fr)
{
	return watkins_arena_bytes(fr);
}

/* Warnock: the bound of Watkins (faces at 80 bytes instead of edges) plus the
** band buffer and the window lists (at most 2 log2(W K) + 2 levels of the band's
** faces). */
static size_t warnock_arena_bytes(const pl_frame *fr)
{
	uint32_t K = fr->opts->band ? fr->opts->band : (uint32_t)fr->height, lv = 2, v;
	size_t b = watkins_arena_bytes(fr);
	if (K > (uint32_t)fr->height)
		K = (uint32_t)fr->height;
	for (v = (uint32_t)fr->width * K; v > 1; v >>= 1)
		lv++;
	return 2 * b + (size_t)K * (size_t)fr->width * sizeof(uint16_t) + lv * (b / 16 + PL_ARENA_ALIGN);
}

const pl_method pl_method_warnock = {
	"warnock", PL_M_MESHES, warnock_render, warnock_arena_bytes
};
