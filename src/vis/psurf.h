/* The patch scan-line engine shared by the parametric-surface methods of
** Coviak 1981, chapters 5 and 6: blinn (5.2), whitted (5.3), pixel (6.1), blend
** (6.2) and hybrid (6.3). Every method draws bicubic patches directly (no
** polygons), one scan line at a time, with the same three parts:
**
** 1. Preprocessor (psurf_prep.c), when a patch becomes active in the shared Y
**    scan (vis.h): the patch is transformed to screen-homogeneous coordinates
**    P = (Xh, Yh, W) (src/patch/fast.h), split where it straddles the near
**    plane, and each resulting piece gets
**      - its boundary edges cut into pieces on which the image y is monotonic
**        (Blinn's edge and corner maxima, Figs. 5-3, 5-4: the roots of
**        d(Yh / W)/du, a quartic, isolated by Bernstein subdivision);
**      - its silhouette (contour) curves: the zero set of
**        S(s, t) = det[P, P_s, P_t] = W^3 det d(X, Y)/d(s, t), which is eq. 5.2's
**        N . V = 0 in perspective (N_z = 0 after the projective map), traced in
**        parameter space from their ends on the boundary (roots of S on each edge,
**        a degree-8 polynomial) or from inside (closed contours, found by
**        subdividing the Bernstein net of S), and cut at their y extrema, where
**        interior y maxima (dY/ds = dY/dt = 0, eq. 5.1) lie as well;
**      - the regions the contours cut the parameter square into: connected
**        parts on which S has one sign, so that the piece maps one-to-one onto
**        the image there (folds happen only on contours).
** 2. Y scan (psurf_row.c), per row and piece: the row's intersections with the
**    monotonic edge pieces (univariate safeguarded Newton on the cubic
**    Yh(u) - y W(u), eq. 5.5) and with the contour pieces (bivariate Newton on
**    Yh - y W = 0, S = 0, eq. 5.6, started from the traced contour). Each
**    intersection is a span end with its (s, t), its x, the region(s) it bounds
**    and the side the span lies on: along the level curve Yh - y W = 0 the image
**    x changes at the rate S / W^2, so an edge point's span goes right or left
**    as S has one sign or the other, and a contour point is an x extremum (a
**    fold) ending a span in both regions it separates. Within one region the
**    ends sorted by x alternate left, right: pairing them gives the spans, each
**    x-monotonic with its two ends known exactly (the chain of iteration points
**    "kept connected" without tracing).
** 3. X scan: the method's (per span): pixel-by-pixel Newton (eq. 6.1), blending
**    of end normals (eq. 6.2), subspans (6.3), iteration points with Gouraud /
**    Phong (Blinn), curve segments with Phong (Whitted).
**
** Everything a row computes depends on the piece (a function of the patch) and
** the row only, so interlaced passes give the bytes raster order gives.
** Visibility: fragments go into the pipeline's line depth buffer
** (PL_PUT_RESOLVE); transparent surfaces are composited back to front within the
** line (PL_PUT_OVER). Memory: the y order (2 bytes a primitive), the active
** pieces in the pool, a chunk of fragments and the preprocessor's scratch: O(width
** + active patches).
*/
#ifndef PL_VIS_PSURF_H
#define PL_VIS_PSURF_H

#include "vis.h"
#include "../patch/fast.h"

#define PS_MAX_EDGEP 12       /* y-monotonic edge pieces of one piece */
#define PS_MAX_ARCS 6         /* contour curves of one piece */
#define PS_MAX_SILP 16        /* y-monotonic contour pieces */
#define PS_MAX_SAMP 96        /* samples on all contours of one piece */
#define PS_MAX_REG (PS_MAX_ARCS + 1)
#define PS_MAX_SPLIT 3        /* near-plane subdivision depth */
#define PS_MAX_PIECES 64      /* pieces of one patch (4^PS_MAX_SPLIT) */
#define PS_CHUNK 32           /* fragments per pl_line_put */
/* span ends of one piece on one row: at most one per edge piece and two per
** contour piece, so the checks against it never drop an end */
#define PS_MAX_ENDS (PS_MAX_EDGEP + 2 * PS_MAX_SILP)
#define PS_XSCRATCH 1856      /* scratch bytes the X scans may use beside the chunk */

/* Boundary coordinate of the unit square, counter-clockwise: edge e (0: t = 0,
** s rising; 1: s = 1, t rising; 2: t = 1, s falling; 3: s = 0, t falling) times
** 2^29 plus the fraction along it (Q29). */
typedef uint32_t ps_beta;
#define PS_BETA_EDGE (1u << 29)

static inline ps_beta ps_beta_of(int e, pl_q30 u)
{
	uint32_t f = (uint32_t)(u < 0 ? 0 : u > PL_Q30_ONE ? PL_Q30_ONE : u) >> 1;
	if (e >= 2)
		f = PS_BETA_EDGE - f;
	return (uint32_t)e * PS_BETA_EDGE + f;
}

/* A y-monotonic piece of a boundary edge: parameter u in [u0, u1] (Q2.30 >> 14,
** i.e. Q16), rows r0..r1 whose centres it crosses. */
typedef struct ps_edgep {
	uint16_t u0, u1;
	int16_t r0, r1;
	uint8_t e;                /* edge 0..3 */
	uint8_t inc;              /* image y increases with u */
} ps_edgep;

/* A point of a traced contour: local (u, v) in Q16, image y in Q16 pixels. */
typedef struct ps_samp {
	uint16_t u, v;
	int32_t y;
} ps_samp;

/* A y-monotonic piece of a contour: samples first .. first + n - 1 (y monotonic
** along them), rows r0..r1. */
typedef struct ps_silp {
	uint16_t first, n;
	int16_t r0, r1;
	uint8_t arc;
	uint8_t inc;              /* y increases with the sample index */
} ps_silp;

/* A contour curve: the regions on its two sides. */
typedef struct ps_arc {
	uint8_t reg[2];
} ps_arc;

/* Silhouette data of a piece (a separate pool block; absent when S has one sign). */
typedef struct ps_sil {
	uint16_t nsilp, nsamp, narc, nrb;
	ps_beta rb[2 * PS_MAX_ARCS];     /* contour ends on the boundary, sorted */
	uint8_t rl[2 * PS_MAX_ARCS + 1]; /* rl[k]: region of the boundary after rb[k - 1] */
	ps_arc arc[PS_MAX_ARCS];
	ps_samp samp[1];                 /* nsamp entries, then the nsilp contour pieces */
} ps_sil;

/* The y-monotonic contour pieces of a silhouette block (after its samples). */
static inline const ps_silp *ps_sil_pieces(const ps_sil *sl)
{
	return (const ps_silp *)(const void *)(sl->samp + sl->nsamp);
}

/* One piece of an active patch: the whole patch, or a part of it in front of
** the near plane. Local parameters (u, v) in [0, 1]^2 map to the patch's (s, t)
** by (s, t) = (s0, t0) + 2^-lev * O (u, v), O the orientation (swap, flips) that
** puts a collapsed edge at u = 0. */
typedef struct ps_piece {
	uint16_t next;                   /* next active piece, 0: none */
	uint16_t sil;                    /* silhouette data (pool handle), 0: none */
	uint16_t id;                     /* primitive id */
	uint16_t mat;                    /* material index */
	int16_t r0, r1;                  /* rows it may cover */
	uint8_t lev, orient;             /* orient: 1 swap, 2 flip u, 4 flip v */
	uint8_t nedge;
	int8_t sign;                     /* no silhouette: the sign of S (+-1) */
	uint16_t regsign;                /* bit r: S > 0 in region r */
	uint16_t bytes;                  /* size of this block */
	pl_q30 s0, t0;
	/* the piece's homogeneous frame: fp holds P'' = (Xh - ox W, Yh - oy W, 2^kw W),
	** so that image x = ox + 2^kw Xh'' / W'' (ox, oy whole pixels near the piece):
	** the large common offsets leave the coefficients, which keeps precision */
	int32_t ox, oy;                  /* pixels */
	int32_t oxs;                     /* antialiasing: the row's sample offset in x (Q16):
	                                    image x in the X scan is the true x - oxs */
	int32_t kw;
	pl_depth zmin;                   /* nearest depth of the control hull */
	pl_fpatch fp;
	ps_edgep edge[PS_MAX_EDGEP];
} ps_piece;

/* End kinds. */
enum { PS_END_EDGE = 0, PS_END_FOLD = 1 };

/* A span on one row: x-monotonic part of the piece's cross-section from its
** left end (l) to its right end (r), x in Q16 pixels, (u, v) local Q2.30. */
typedef struct ps_span {
	int64_t xl, xr;
	pl_q30 ul, vl, ur, vr;
	uint8_t kl, kr;                  /* PS_END_* */
	int8_t side;                     /* sign of S inside the span */
} ps_span;

typedef struct psurf psurf;

/* A method's X scan. */
typedef struct ps_xmethod {
	/* called once per span of an opaque or transparent piece; emits fragments
	** with ps_frag() */
	void (*span)(psurf *ps, const ps_piece *pc, const ps_span *sp);
	/* silhouettes approximated (Whitted): span ends on contours are not
	** refined by Newton but taken from the traced samples' Hermite cubics */
	int approx_sil;
	/* ps_pixels' Newton converges to 2^-px_bits pixels (0: 14, the pixel
	** method's reference precision) */
	unsigned px_bits;
} ps_xmethod;

/* A solved point on the row: local (u, v), image x, the evaluation there. */
typedef struct ps_pt {
	pl_q30 u, v;
	int64_t x;                       /* Q16 pixels */
	pl_fpoint f;
	unsigned order;                  /* of f */
} ps_pt;

struct psurf {
	pl_frame *fr;
	const ps_xmethod *xm;
	pl_yscan ys;
	pl_pool pool;
	uint32_t nprim;
	uint32_t *obj_first;             /* first primitive of each object, nobj + 1 */
	pl_nvec3 **corner;               /* per object: corner normals of a mesh, or NULL */
	uint16_t active;                 /* first active piece, 0: none */
	uint16_t faces;                  /* first active polygon, 0: none */
	int32_t y;                       /* row being built */
	int64_t yc;                      /* its centre, Q16 pixels */
	int transparent_pass;
	/* antialiasing (opts->aa = naa > 1): naa sub-rows per row, row = y naa + k,
	** sample offsets in x of an N-rooks pattern; each sub-row resolved in afl,
	** shaded, composited and added with coverage 1 / naa (PL_PUT_ADD) */
	int32_t naa;
	int32_t row;                     /* sub-row (= y when naa is 1); rows of pieces count these */
	int32_t xoff;                    /* this sub-row's sample offset in x, Q16 */
	int aa_on;
	pl_fragline afl;
	pl_c15 *acol;                    /* the sub-row's colours, premultiplied by acov */
	uint16_t *acov;                  /* its alpha, Q15 */
	uint16_t *acv2;                  /* coverage of the put, Q15 */
	int need_st;
	int64_t near_q32;                /* the near plane, W in Q32 */
	/* the fragment chunk (from the arena, before the pool) */
	const ps_piece *cpc;             /* piece of the chunk (NULL: a polygon) */
	uint32_t cid;                    /* its fragment id */
	uint16_t cmat;                   /* and material */
	int32_t cx0, cn;                 /* first pixel and count */
	int cdir;                        /* +1: pixels rise from cx0, -1: fall */
	int cmode;                       /* PL_PUT_RESOLVE or PL_PUT_OVER */
	pl_depth *cz;
	pl_q30 *cnrm, *cst;
	pl_c15 *crgb;                    /* final colours (Gouraud), when crgb_on */
	int crgb_on;
	/* transparent spans of the row (from the arena) */
	struct ps_tspan *tsp;
	uint32_t ntsp, ctsp;
	/* preprocessor scratch (from the arena, before the pool) */
	void *scratch;
	size_t scratch_bytes;
	void *xscr;                      /* the part of it X scans may use */
	size_t xscr_bytes;
	/* statistics (debug, tests) */
	uint32_t n_pair_bad, n_newton_fail, n_loops;
	void *mctx;                      /* the method's own state */
};

/* ---- psurf.c: the frame ---- */
/* Renders the frame with the given X scan (the method's render()). */
int ps_render(pl_frame *fr, const ps_xmethod *xm, void *mctx);
size_t ps_arena_bytes(const pl_frame *fr);

/* Emits one fragment of the current span's piece: pixel x, depth, unit eye
** normal (Q2.30, any orientation), local (u, v). Pixels must increase within a
** span (or decrease: the chunk flushes on any gap). */
void ps_frag(psurf *ps, const ps_piece *pc, int32_t x, pl_depth z, const pl_q30 n[3],
             pl_q30 u, pl_q30 v);
/* The same with a final colour (Gouraud shading: the pipeline does not shade). */
void ps_frag_rgb(psurf *ps, const ps_piece *pc, int32_t x, pl_depth z, const pl_q30 n[3],
                 const pl_c15 rgb[3], pl_q30 u, pl_q30 v);
/* Flushes the fragment chunk. */
void ps_flush(psurf *ps);
/* ps_frag for the next pixel of a run already in the chunk (same piece, no
** colour, no (s, t) kept, the pixel after the last one in the chunk's
** direction): appended in place; anything else goes through ps_frag. */
static inline void ps_frag_next(psurf *ps, const ps_piece *pc, int32_t x, pl_depth z, const pl_q30 n[3],
                                pl_q30 u, pl_q30 v)
{
	int32_t i = ps->cn;
	if (i > 1 && i < PS_CHUNK && ps->cpc == pc && !ps->crgb_on && !(PL_WITH_ST && ps->need_st) &&
	    x == ps->cx0 + (ps->cdir > 0 ? i : -i) && (uint32_t)x < (uint32_t)ps->fr->width) {
		ps->cn = i + 1;
		ps->cz[i] = z;
		ps->cnrm[3 * i] = n[0];
		ps->cnrm[3 * i + 1] = n[1];
		ps->cnrm[3 * i + 2] = n[2];
		return;
	}
	ps_frag(ps, pc, x, z, n, u, v);
}

/* ---- psurf_prep.c: the preprocessor ---- */
/* Builds the pieces of patch q of patch set ps of object o (ids from id_base)
** and links them into the active list. Returns 0 or PL_ERR_NOMEM. */
int ps_enter_patch(psurf *ps, const pl_object *o, uint32_t q);
/* Rows of patch p from its control hull (the whole image when part of the hull
** is behind the near plane). Returns 0 or PL_YSCAN_SKIP. */
int ps_patch_rows(const psurf *ps, const pl_patch *p, int32_t *y0, int32_t *y1);
size_t ps_scratch_bytes(void);
/* The roots in [0, 1] of the cubic a[0] + a[1] u + a[2] u^2 + a[3] u^3 (any int64
** coefficients), increasing, to 2^-30. Returns their number. */
int ps_cubic_roots(const int64_t a[4], pl_q30 roots[3]);
void ps_free_piece(psurf *ps, uint16_t h);

/* ---- psurf_row.c: the Y scan of one piece and the shared X-scan tools ---- */
/* Finds the spans of piece pc on the current row and hands each to the
** method. */
void ps_row_piece(psurf *ps, const ps_piece *pc);

/* Newton on (Xh - x W, Yh - y W) = 0 (eq. 6.1 with the residuals as delta,
** epsilon) from (p->u, p->v) for the image point (x, row centre): at most
** `iters` iterations, stopping when the residual is below 2^-10 pixels. The
** evaluation of the last iterate (order `order`) is left in p->f; side != 0
** keeps every iterate on the side of the fold where S has that sign (halving
** steps that cross it). Returns 0 when converged, -1 otherwise. */
int ps_solve(const psurf *ps, const ps_piece *pc, int64_t x, unsigned order, int side,
             int iters, ps_pt *p);
/* The same, converged when the residual before a step is below 2^-bits pixels
** (the step is then taken: the result is within about 2^-2bits of the target;
** ps_solve is bits = 14); evaluated != 0: p->f already holds the evaluation of
** (p->u, p->v) to at least `order`. */
int ps_solve_bits(const psurf *ps, const ps_piece *pc, int64_t x, unsigned order, int side,
                  int iters, unsigned bits, int evaluated, ps_pt *p);

/* Whether every pixel x0 .. x1 - 1 of the current row is behind a fragment
** already resolved (nearer than anything piece pc's control hull holds). */
int ps_hidden_px(const psurf *ps, const ps_piece *pc, int32_t x0, int32_t x1);

/* One Newton step at the evaluated point p (p->f at (p->u, p->v), target
** image x p->x on the current row), taken only when the residual is already
** below 2^-bits pixels. Returns 0 (stepped) or -1 (p unchanged). */
int ps_newton_once(const psurf *ps, const ps_piece *pc, ps_pt *p, unsigned bits);

/* The first point of a span next to a fold end: from the fold (u, v) at image x
** xf, the point of the same region at image x (|x - xf| small), found along the
** level curve. Returns 0 or -1. */
int ps_from_fold(const psurf *ps, const ps_piece *pc, pl_q30 uf, pl_q30 vf, int64_t xf,
                 int64_t x, int side, unsigned order, ps_pt *p);

/* Walks p (solved at p->x) to the pixel centre xc: first-order predictions of at
** most 16 pixels (halved on failure) and Newton. Returns 0 or -1. */
int ps_walk_to(psurf *ps, const ps_piece *pc, ps_pt *p, int64_t xc, int side, unsigned order);
/* The same, the last solve converged to 2^-bits pixels (see ps_solve_bits). */
int ps_walk_to_bits(psurf *ps, const ps_piece *pc, ps_pt *p, int64_t xc, int side, unsigned order,
                    unsigned bits);
/* An exact point of the span at image x: solved from p (its start), with its
** unit normal and depth. Returns 0 or -1. */
int ps_exact_point(psurf *ps, const ps_piece *pc, int64_t x, int side, ps_pt *p, pl_q30 n[3],
                   pl_depth *z);
/* The exact first point of a span at pixel centre x next to its end
** (kind, u, v at image x xend). Returns 0 or -1. */
int ps_span_first(psurf *ps, const ps_piece *pc, int kind, pl_q30 u, pl_q30 v, int64_t xend, int64_t x,
                  int side, ps_pt *p);
/* The eq. 3.4 colour of a fragment (unit normal n, either orientation, at pixel
** x of the current row with depth z) for material m. */
void ps_shade_at(const psurf *ps, const pl_material *m, const pl_q30 n[3], int32_t x, pl_depth z,
                 pl_c15 rgb[3]);

/* The pixel-by-pixel X scan of a span (6.1): every pixel solved by Newton and
** shaded from its exact normal. */
void ps_pixels(psurf *ps, const ps_piece *pc, const ps_span *sp);

/* Derivatives along the row at a solved point (order >= 2 evaluation): ds/dx,
** dt/dx (Q2.30 per pixel, saturated) and, with second = 1, d2s/dx2, d2t/dx2. */
void ps_row_derivs(const psurf *ps, const ps_piece *pc, const ps_pt *p, int second, int64_t d1[2],
                   int64_t d2[2]);

/* Unit eye-space normal at an evaluated point (Q2.30); any orientation.
** Returns 0 or -1 (degenerate: n = (0, 0, 1)). */
int ps_normal(const psurf *ps, const ps_piece *pc, const pl_fpoint *f, pl_q30 n[3]);
/* Window depth of an evaluated point. */
pl_depth ps_depth(const psurf *ps, const ps_piece *pc, const pl_fpoint *f);
/* Image x, y (Q16 pixels) of an evaluated point. */
int64_t ps_x_of(const ps_piece *pc, const pl_fpoint *f);
/* The piece's x origin in the X scan's image coordinates, Q16. */
static inline int64_t ps_ox16(const ps_piece *pc)
{
	return (int64_t)pc->ox * PL_Q16_ONE - pc->oxs;
}
/* Row of the first (sub-)row centre at or below image y (Q16). */
static inline int32_t ps_row_ceil(const psurf *ps, int64_t y)
{
	return pl_px_ceil(y * ps->naa);
}
int64_t ps_y_of(const ps_piece *pc, const pl_fpoint *f);
/* (c - o) W'' / 2^(16 + kw) for an image coordinate c (Q16), the piece's origin o
** (pixels) and a W'' value or derivative: the Xh'' (or Yh'') of c. */
static inline int64_t ps_cw(const ps_piece *pc, int64_t c, int32_t o, int64_t w)
{
	return pl_fsar((c - (int64_t)o * PL_Q16_ONE) * w, 16u + (unsigned)pc->kw);
}
/* ps_cw for image x, from the X scan's origin (ps_ox16). */
static inline int64_t ps_cwx(const ps_piece *pc, int64_t c, int64_t w)
{
	return pl_fsar((c - ps_ox16(pc)) * w, 16u + (unsigned)pc->kw);
}
/* The sign of S at an evaluated point (order >= 1): -1, 0, 1. */
int ps_sign_s(const pl_fpoint *f);
/* Local (u, v) to the patch's (s, t). */
void ps_patch_st(const ps_piece *pc, pl_q30 u, pl_q30 v, pl_q30 *s, pl_q30 *t);

/* Ratio num / den in Q2.30, saturated to [-2, 2); den != 0. */
int32_t ps_ratio_q30(int64_t num, int64_t den);
/* num / den * 2^30 saturated to +-2^lim (lim <= 60); den != 0. */
int64_t ps_ratio(int64_t num, int64_t den, unsigned lim);
/* num / w in Q16 (w > 0), any num, w: image coordinates of P-space values. */
int64_t ps_proj_q16(int64_t num, int64_t w);
/* S~ = det[P, P_s, R] and its gradient at an order-2 evaluation, in a common
** positive scale (|values| < 2^62). */
void ps_sil_grad(const pl_fpoint *f, int64_t *S, int64_t *Su, int64_t *Sv);
static inline uint64_t ps_abs64(int64_t v)
{
	return v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
}

/* Whether a residual r of Xh'' or Yh'' is below 2^-bits pixels at W'' = w:
** |r| 2^(kw + bits) <= w. */
static inline int ps_small(const ps_piece *pc, int64_t r, int64_t w, unsigned bits)
{
	return w > 0 && ps_abs64(r) < ((uint64_t)1 << (62u - bits - (unsigned)pc->kw)) &&
	       (ps_abs64(r) << (bits + (unsigned)pc->kw)) <= (uint64_t)w;
}


/* ---- psurf_shade.c ---- */
/* Shades the unlit fragments of the row's fragment line (fast path for
** directional lights; point lights through pl_shade_fragment), turning their
** normals towards the viewer. */
void ps_shade_line(pl_frame *fr);
/* The same for fragment line fl of row y; with all != 0 every unlit fragment is
** shaded (pl_shade_fragment where the fast path does not apply). */
void ps_shade_fl(pl_frame *fr, pl_fragline *fl, int32_t y, int all);

/* ---- psurf_poly.c: polygons of mixed scenes ---- */
int ps_enter_face(psurf *ps, const pl_object *o, uint32_t f);
int ps_face_rows(const psurf *ps, const pl_object *o, uint32_t f, int32_t *y0, int32_t *y1);
/* Draws the active polygons on the current row (opaque or transparent pass). */
void ps_row_faces(psurf *ps);
void ps_retire_faces(psurf *ps);
/* Transparent polygons on the current row: add(ps, h, key) for each, key = its
** w (Q16) at the middle of its pixels; ps_draw_face_row() draws one (ps->cmode). */
void ps_collect_faces(psurf *ps, void (*add)(psurf *ps, uint16_t h, int64_t key));
void ps_draw_face_row(psurf *ps, uint16_t h);
/* Corner normals of the meshes that need them (before the scan). */
int ps_faces_init(psurf *ps);
/* Arena bytes of the polygons (upper bound). */
size_t ps_faces_bytes(const pl_frame *fr);
/* A polygon's fragment into the chunk (rgb: final colour, or NULL). */
void ps_frag_face(psurf *ps, uint32_t id, uint16_t mat, int32_t x, pl_depth z, const pl_q30 n[3],
                  const pl_c15 *rgb);

#endif
