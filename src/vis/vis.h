/* Shared pieces of the visible-surface methods (src/vis/). */
#ifndef PL_VIS_H
#define PL_VIS_H

#include "../core.h"

/* Parameter k / n in Q2.30, rounded: the same k and n give the same value in
** every patch, which keeps shared dicing points identical. */
static inline pl_q30 pl_dice_param(uint32_t k, uint32_t n)
{
	return (pl_q30)((((uint64_t)k << 31) / n + 1) >> 1);
}

/* Grid point (i, j) of a patch diced n x n: position, unit surface normal (the
** parent surface's, ds x dt orientation; degenerate points use the limit) and
** its parameters. Points on the patch border are evaluated from the border's
** control points alone, in a direction fixed by those points, so two patches that
** share a border row compute bit-identical points there (no cracks). */
void pl_dice_point(const pl_patch *p, uint32_t n, uint32_t i, uint32_t j, pl_vec3 *pos,
                   pl_nvec3 *nrm, pl_q30 st[2]);

/* Unit normal per face corner of a mesh without vertex normals, working space:
** the average of the normals of the faces around the corner's vertex whose angle
** to this face's normal is within the crease angle (crease_cos = its cosine), so
** real edges stay sharp. out[k] matches vidx[k]. Takes O(corners + vertices)
** from the arena; returns 0 or PL_ERR_NOMEM. */
int pl_mesh_corner_normals(const pl_mesh *m, pl_q30 crease_cos, pl_arena *a,
                           pl_nvec3 **out);

/* Unit normal of face f (Newell's method in 64 bits), working space; -1 for a
** zero-area face (normal (0, 0, 1)). */
int pl_mesh_face_normal(const pl_mesh *m, uint32_t f, pl_nvec3 *n);

/* A frame of fragment lines, one per row, for buffer methods. */
typedef struct pl_fragframe {
	pl_fragline *row;
	int32_t height;
} pl_fragframe;

size_t pl_fragframe_bytes(const pl_frame *fr);
int pl_fragframe_alloc(pl_frame *fr, pl_fragframe *ff);
/* Streams the frame through the pipeline in the port's order. */
int pl_fragframe_emit(pl_frame *fr, pl_fragframe *ff);

/* ==== Buffer methods: transparency layers and supersampling ====
** Coviak 1981, 4.2: "transparency effects can be simulated ... by partially
** overwriting, using a transmission coefficient, in the depth buffer ... points
** must be written into the buffer from back to front". A buffer method keeps,
** next to its frame of opaque fragments, the PL_TLAYERS nearest transparent
** fragments of each pixel (a bounded list, sorted nearest first; when a pixel
** has more, the farthest are dropped), already shaded. At emission they are
** composited back to front over the opaque surface (PL_PUT_OVER), skipping those
** behind it. */
#ifndef PL_TLAYERS
#define PL_TLAYERS 4
#endif

typedef struct pl_tlayer {
	pl_depth z;              /* PL_DEPTH_FAR: empty */
	uint16_t id;
	pl_c15 rgb[3];
} pl_tlayer;

typedef struct pl_tlayers {
	pl_tlayer *px;           /* PL_TLAYERS per pixel, row-major */
	int32_t width, height;
} pl_tlayers;

/* Whether any material of the scene transmits light. */
int pl_scene_transparent(const pl_scene *s);
size_t pl_tlayers_bytes(const pl_frame *fr);
int pl_tlayers_alloc(pl_frame *fr, pl_tlayers *tl);
void pl_tlayers_clear(pl_tlayers *tl);
/* Keeps fragment (z, id, rgb) at pixel (x, y) if it is among the nearest. */
void pl_tlayers_insert(pl_tlayers *tl, int32_t x, int32_t y, pl_depth z, uint16_t id,
                       const pl_c15 rgb[3]);
/* After pl_line_frags(fr, opaque): puts row y's layers in front of the opaque
** fragments OVER them, back to front. */
void pl_tlayers_emit_row(pl_frame *fr, const pl_tlayers *tl, int32_t y, const pl_fragline *opaque);

/* N-sample supersampling, the antialiasing reference of the buffer methods
** (opts->aa = N > 1): the frame is drawn N times, the image shifted by the
** sub-pixel offsets of an N-rooks pattern (N distinct x and N distinct y
** offsets, so near-horizontal and near-vertical edges get N levels), each
** sample shaded and composited (transparency layers too) and averaged; one more
** pass at the pixel centres gives the ids and depths for aux. draw(ctx) must
** clear and fill ff (and tl, when not NULL) with the camera fr->cam as it is
** when called. Memory: 12 bytes a pixel (colour sums) + 2 (ids) beyond the frame. */
typedef int (*pl_ss_draw_fn)(void *ctx);
size_t pl_ss_bytes(const pl_frame *fr);
int pl_ss_render(pl_frame *fr, pl_fragframe *ff, pl_tlayers *tl, pl_ss_draw_fn draw, void *ctx);

/* ==== The scene as eye-space triangles (object-space methods: NNS) ====
** Every triangle of the scene, clipped against the near plane and the guard band,
** in eye space, with per-vertex attributes for the frame's shading (Gouraud: the
** colour, Q30 per channel; Phong: the eye-space normal, Q30; patches with exact
** shading, and flat: (s, t), Q30), fanned from the clipped polygons; patches
** diced opts->dice x opts->dice exactly as Watkins dices them (two triangles a
** cell). Transient memory only (one patch's grid at a time). */
typedef struct pl_tri_info {
	uint16_t id, mat;
	uint32_t sub;              /* triangle number inside the primitive */
	pl_shading mode;           /* shading of this triangle */
	int nattr;                 /* attributes per vertex (0, 2 or 3) */
	int kind;                  /* 0 none, 1 colour, 2 normal, 3 (s, t) */
	const pl_patch *patch;     /* patches: the parent patch */
	pl_c15 flat[3];            /* FLAT: the triangle's colour */
} pl_tri_info;
typedef int (*pl_tri_sink)(void *ctx, const pl_clip_vert v[3], const pl_tri_info *ti);
int pl_scene_triangles(pl_frame *fr, pl_tri_sink sink, void *ctx);
/* Arena bytes pl_scene_triangles() takes (transiently; an upper bound). */
size_t pl_scene_triangles_bytes(const pl_frame *fr);

/* ==== The Y scan: primitives entered in scan-line order, bounded memory ====
** Shared by every scan-line method (Watkins over polygons and diced cells, and
** the patch scan-line methods over patches). Coviak 1981, 4.3: "a scan line
** screening ... determines which edges begin or end on each scan line"; here the
** screening is done per primitive (a face, a patch), not per edge, so it costs
** 2 bytes per primitive and the edges exist only while their primitive is active.
**
** 1. The y order. pl_yscan_init() asks the method for the row range [y0, y1] of
**    each primitive (a callback; conservative bounds are fine, e.g. a patch's
**    projected Bezier control hull) and counting-sorts the primitives that reach
**    the image by y0 into `order` (uint16 per primitive: at most 65535 of them)
**    plus `start` (height + 1 uint16 entries): start[r] = number of primitives
**    with y0 < r. The callback is called
**    twice per primitive (count, then place), so no per-primitive key array is
**    ever held. Memory: 2 N + 2 (H + 1) bytes, kept for the whole frame.
** 2. Passes. A frame is one pass over the rows (raster order) or one pass per
**    field (interlaced: rows f, f + 2, ... for each field in the port's order),
**    each with step 2, so interlaced output needs no frame store. Every pass
**    enters all primitives again: a method must derive everything it computes for
**    a row from the primitive and the row alone (not from the rows it happened to
**    visit before), which is what makes interlaced output identical to raster.
**    pl_yscan_pass(ys, p) starts pass p (p < ys->npasses; its rows are
**    ys->first, ys->first + ys->step, ... < height), pl_yscan_entering(ys, y, &a,
**    &b) gives the slice order[a..b) of primitives whose y0 <= y that have not
**    entered yet in this pass (call it for each row of the pass in turn; rows
**    increase). Retiring a primitive after its last row is the method's job (it
**    knows y1).
** 3. The active set lives in a pool (pl_pool): fixed 8-byte units carved from
**    the top of the arena on demand, with a free list per block size (or, for
**    blocks of many sizes, one list with best fit and merging), so blocks
**    can be given back in any order (a face after its last row, a patch's grid
**    line once the cells using it are built). The arena peak is then the largest
**    active set, not the scene. pl_pool_reset() frees everything at once (the
**    start of a pass). The pool must be the last thing carved from the arena
**    while it is in use (it grows at the top); handles are 15-bit unit numbers
**    (1 .. 32767; 0 is NULL), so one pool holds at most 256 KiB (PL_POOL_UNIT,
**    8 bytes unless PL_ARENA_ALIGN is larger, can be raised with -D).
**
** A patch method uses it like this (Watkins does the same with faces):
**
**   static int hull_rows(void *ctx, uint32_t k, int32_t *y0, int32_t *y1)
**   {   ... project the 16 control points of patch k, *y0 = first row, *y1 =
**       last row (PL_YSCAN_SKIP when it misses the image) ... }
**   pl_yscan ys;
**   err = pl_yscan_init(&ys, fr, npatches, hull_rows, ctx);
**   pl_pool_init(&pool, fr->arena);
**   for (p = 0; p < ys.npasses; p++) {
**       pl_yscan_pass(&ys, p);
**       pl_pool_reset(&pool);
**       for (y = ys.first; y < fr->height; y += ys.step) {
**           uint32_t a, b, k;
**           pl_yscan_entering(&ys, y, &a, &b);
**           for (k = a; k < b; k++) enter(ys.order[k]);   // dice / set up patch
**           ... scan row y with the active set, emit it (pl_line_begin/put/end),
**           retire what ends at y ...
**       }
**   }
*/

/* The callback's answer for a primitive that never reaches the image. */
#define PL_YSCAN_SKIP 1

/* Row range of primitive k: *y0 <= *y1 (any values; clipped to the image by
** the Y scan). Return 0, PL_YSCAN_SKIP (not drawn), or a negative pl_err. */
typedef int (*pl_yscan_rows_fn)(void *ctx, uint32_t k, int32_t *y0, int32_t *y1);

typedef struct pl_yscan {
	uint32_t n;              /* primitives that reach the image (entries of order) */
	uint16_t *order;         /* primitive numbers sorted by first row */
	uint16_t *start;         /* height + 1 entries: start[r] = #primitives with y0 < r;
	                            NULL when there are fewer primitives than rows: */
	uint16_t *y0;            /* then the first row of each entry of order (rising) */
	int32_t height;
	int npasses;             /* 1 (raster) or 2 (interlaced) */
	int32_t first, step;     /* rows of the current pass: first, first + step, ... */
	uint32_t next;           /* order[next] is the next primitive to enter */
	pl_order porder;
} pl_yscan;

/* Sorts nprim primitives (<= 65535) by their first row. Allocates order and start
** (or, with fewer primitives than rows, order and y0: 4 bytes a primitive instead
** of 2 + 2 a row) from the arena (kept until the arena is released). Returns 0, PL_ERR_NOMEM,
** PL_ERR_ARG (too many primitives) or the callback's error. */
int pl_yscan_init(pl_yscan *ys, pl_frame *fr, uint32_t nprim, pl_yscan_rows_fn rows,
                  void *ctx);
/* Arena bytes pl_yscan_init() keeps for nprim primitives. */
size_t pl_yscan_bytes(const pl_frame *fr, uint32_t nprim);
/* Starts pass p (0 .. npasses - 1): sets first/step, rewinds the entering cursor. */
void pl_yscan_pass(pl_yscan *ys, int p);
/* The primitives order[*a .. *b) enter at row y (all with first row <= y not
** entered yet in this pass). Rows must increase within a pass. */
void pl_yscan_entering(pl_yscan *ys, int32_t y, uint32_t *a, uint32_t *b);

/* The pool of the active set. */
#ifndef PL_POOL_UNIT
#define PL_POOL_UNIT (PL_ARENA_ALIGN > 8 ? (unsigned)PL_ARENA_ALIGN : 8u)
#endif
#define PL_POOL_MAX_UNITS 32767u
#define PL_POOL_CLASSES 12
#define PL_POOL_SMALL 32         /* blocks under 32 units have a free list each */

typedef struct pl_pool {
	pl_arena *arena;
	unsigned char *base;     /* unit 1 is at base; NULL until the first block */
	size_t mark;             /* arena top before the pool's first unit */
	uint32_t units;          /* units carved so far */
	uint32_t used, peak;     /* units in blocks handed out now / at most */
	uint16_t cls_size[PL_POOL_CLASSES];  /* block size (units) of each free list */
	uint16_t cls_head[PL_POOL_CLASSES];  /* first free block of that size, 0 = none */
	int ncls;
	uint16_t small[PL_POOL_SMALL];       /* free lists of blocks of 1..31 units */
	uint16_t fit;                        /* first free block of the _fit calls, 0 = none */
} pl_pool;

/* An empty pool growing at the current top of `a`. */
void pl_pool_init(pl_pool *p, pl_arena *a);
/* Gives everything back (to the arena as well). */
void pl_pool_reset(pl_pool *p);
/* A block of at least `bytes` bytes (16-byte aligned relative to the pool base,
** PL_ARENA_ALIGN aligned in memory): its handle (1 .. 32767), or 0 when the
** arena or the handle space is exhausted (the caller returns PL_ERR_NOMEM). */
uint32_t pl_pool_alloc(pl_pool *p, size_t bytes);
/* Frees a block of `bytes` bytes (the same size it was allocated with). */
void pl_pool_free(pl_pool *p, uint32_t h, size_t bytes);
/* The same for blocks of many sizes (patch pieces, silhouette data): best fit
** among the free blocks of these two calls, split, merged when freed; a block
** from pl_pool_alloc_fit() must be freed with pl_pool_free_fit(). */
uint32_t pl_pool_alloc_fit(pl_pool *p, size_t bytes);
void pl_pool_free_fit(pl_pool *p, uint32_t h, size_t bytes);
/* Gives back the end of fit block h of `bytes` bytes, keeping its first `keep`
** (it is then a block of `keep` bytes). */
void pl_pool_shrink_fit(pl_pool *p, uint32_t h, size_t bytes, size_t keep);
/* u new units at the top (internal to the pool's calls). */
uint32_t pl_pool_alloc_carve(pl_pool *p, uint32_t u);
/* The memory of block h (h != 0). */
static inline void *pl_pool_ptr(const pl_pool *p, uint32_t h)
{
	return p->base + (size_t)(h - 1) * PL_POOL_UNIT;
}

/* ==== Shared scan-line helpers ==== */

/* First pixel whose centre (x + 1/2) is at or right of x (Q16 pixels): the
** pixel-centre rule every scan-line method uses (a span [x_left, x_right)
** covers pixels pl_px_ceil(x_left) .. pl_px_ceil(x_right) - 1). */
static inline int32_t pl_px_ceil(int64_t x_q16)
{
	return (int32_t)pl_asr64(x_q16 - PL_Q16_ONE / 2 + PL_Q16_ONE - 1, 16);
}

/* ==== Depth-only views (Williams shadows, Coviak 1981, 3.2.2) ====
** "The first of the views is constructed from the point of view of the light
** source. The shading values do not need to be calculated": the z-buffer's
** rasteriser (its fill rule, dicing and clipping) writing depths only.
** A view is perspective (a pl_camera from pl_camera_init(); window depth as
** pl_camera_depth()) or orthographic: then cam.rot and cam.eye place the view
** as for a camera, image x = cx + focal x_e, y = cy - focal y_e (focal in
** pixels per working unit, Q16) and the depth is linear in w = -z_e,
** (w - znear) / (zfar - znear) * (2^32 - 1), with nothing clipped (the view box
** must hold the scene). */
typedef struct pl_depthview {
	pl_camera cam;
	int ortho;
	pl_depth *depth;         /* cam.width x cam.height, row-major, row 0 at the top */
} pl_depthview;

/* Depth of view-space distance w (Q16, any value; clamped to [near, far]). */
pl_depth pl_depthview_depth(const pl_depthview *dv, int64_t w);
/* View-space point to image point and depth; 0 or PL_ERR_RANGE (as
** pl_camera_project()). */
int pl_depthview_project(const pl_depthview *dv, pl_vec3 e, pl_q16 *ix, pl_q16 *iy, pl_depth *d);
/* Fills dv->depth with the nearest depth of every primitive of fr->scene (patches
** diced fr->opts->dice as the z-buffer method dices them; PL_DEPTH_FAR where
** nothing is). Takes pl_zbuffer_depth_bytes() of scratch from the arena (given
** back). Returns 0, PL_ERR_NOMEM or PL_ERR_RANGE. */
int pl_zbuffer_depth(pl_frame *fr, const pl_depthview *dv);
size_t pl_zbuffer_depth_bytes(const pl_frame *fr);

/* Helpers of the light views and the ray tracer (src/vis/shadow.c). */
/* A sphere around the scene's geometry (bounds padded by 1/32 + 1/256 unit). */
void pl_scene_sphere(const pl_scene *s, pl_vec3 *c, pl_q16 *r);
/* Eye space of camera c back to working space (eye + rot^T e), rounded, saturating. */
pl_vec3 pl_camera_from_eye(const pl_camera *c, pl_vec3 e);
/* An eye-space direction back to working space (rot^T d). */
pl_nvec3 pl_camera_dir_from_eye(const pl_camera *c, pl_nvec3 d);

#endif
