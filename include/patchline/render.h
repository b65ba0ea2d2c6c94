/* Rendering a frame: the one entry point every visible-surface method shares.
**
**   pl_arena a; pl_arena_init(&a, buf, sizeof buf);
**   pl_view v;  pl_view_fit(&v, &scene, 320, 240);      // or set eye/at/up/fov
**   pl_render_opts o; pl_render_opts_default(&o);
**   o.method = &pl_method_zbuffer;
**   err = pl_render(&scene, &v, &o, &port, &a, &stats);
**
** Methods are const objects, so a firmware image links only the ones it names;
** pl_method_find() (which names them all) is for tools.
*/
#ifndef PATCHLINE_RENDER_H
#define PATCHLINE_RENDER_H

#include <stddef.h>
#include <stdint.h>
#include "arena.h"
#include "geom.h"
#include "scene.h"
#include "shade.h"
#include "pixel.h"
#include "port.h"

/* The camera as a caller gives it, in working units (gluLookAt + gluPerspective). */
typedef struct pl_view {
	pl_vec3 eye, at, up;
	pl_q16 fovy_deg;              /* vertical field of view, degrees */
	int32_t width, height;
	pl_q16 znear, zfar;           /* both 0: chosen from the scene's bounding sphere */
} pl_view;

/* The default view of a scene: looks at the bounding-box centre from direction
** (1, -2, 1.2), +z up, fov 35 degrees, at a distance where the bounding sphere
** fits the image. */
void pl_view_fit(pl_view *v, const pl_scene *s, int32_t width, int32_t height);

typedef struct pl_method pl_method;         /* a visible-surface method */
extern const pl_method pl_method_zbuffer;   /* z-buffer over polygons (patches diced) */
extern const pl_method pl_method_catmull;   /* Catmull subdivision of patches */
extern const pl_method pl_method_watkins;   /* Watkins scan line over polygons (patches diced), streaming */
extern const pl_method pl_method_warnock;   /* Warnock window subdivision (--band K: streamed bands) */
extern const pl_method pl_method_nns;       /* Newell, Newell and Sancha depth sort with splitting */
extern const pl_method pl_method_catmull_newell; /* Catmull's modified Newell: patches by control hulls */

/* The parametric-surface scan-line methods (Coviak 1981, ch. 5 and 6), streaming:
** patches drawn directly, polygons of mixed scenes in the same line depth buffer. */
extern const pl_method pl_method_hybrid;    /* 6.3: subspans by the error criterion (--tol DEG) */
extern const pl_method pl_method_pixel;     /* 6.1: Newton to every pixel, exact normals */
extern const pl_method pl_method_blend;     /* 6.2: Nth-order blending across spans (--blend-order) */
extern const pl_method pl_method_blinn;     /* 5.2: Newton iteration points, key points, Phong/Gouraud */
extern const pl_method pl_method_whitted;   /* 5.3: cubic curve net (--curves N), Phong between */
extern const pl_method pl_method_raytrace;  /* Whitted ray tracing (3.2.1): --depth N, shadow rays */

/* Shadow methods (Coviak 1981, 3.2.2 and 5.1), const objects like the methods:
** opts.shadows = &pl_shadows_williams or &pl_shadows_volume (NULL: no shadows).
** Either one decides, for every shaded point, which lights it sees; the shade
** stage then drops the diffuse and specular terms of the lights it does not
** (pl_shade_point_lit()). Flat and Gouraud shading are computed per pixel from
** the normal (as Phong) while shadows are on: a shadow edge crosses faces. The
** ray tracer casts its own shadow rays whichever of the two is named. */
typedef struct pl_shadows pl_shadows;
extern const pl_shadows pl_shadows_williams;  /* depth view from each light, bias, PCF */
extern const pl_shadows pl_shadows_volume;    /* shadow volumes resolved per scan line */
/* The shadow method called `name` ("williams", "volume"), or NULL; its name. */
const pl_shadows *pl_shadows_find(const char *name);
const char *pl_shadows_name(const pl_shadows *s);

/* The method called `name` ("zbuffer", "catmull", ...), or NULL. */
const pl_method *pl_method_find(const char *name);
/* The best method this build has for the scene (patches, polygons or both). These
** lookups name every method, so a firmware image that wants only one method names
** it directly (&pl_method_...) instead and links nothing else. */
const pl_method *pl_method_for_scene(const pl_scene *s);
const char *pl_method_name(const pl_method *m);
/* The i-th method this build has (NULL past the end), for --help and benches. */
const pl_method *pl_method_at(unsigned i);

/* One line of the visible-fragment buffer, for callers that want more than colour
** (--id-out, --normal-out, analysis). Arrays hold `width` pixels. */
typedef struct pl_aux_line {
	int32_t width;
	const uint16_t *id;           /* 1 + primitive, 0 = background */
	const int16_t *nrm;           /* 3 per pixel: eye-space unit normal, Q1.15,
	                                 turned towards the viewer; 0 where id is 0 */
	const pl_depth *depth;        /* window depth, PL_DEPTH_FAR where id is 0 */
	const pl_q30 *st;             /* 2 per pixel (s, t) where known, else NULL */
	const int64_t *value;         /* analysis: raw value per pixel, Q32.32 world units,
	                                 PL_ANALYSIS_NONE where none (analysis.h); else NULL */
} pl_aux_line;

typedef void (*pl_aux_fn)(void *ctx, int32_t y, const pl_aux_line *line);

typedef struct pl_render_opts {
	const pl_method *method;      /* required: &pl_method_... or pl_method_for_scene() */
	pl_shading shading;           /* PL_SHADE_DEFAULT: exact for patches, gouraud for polygons */
	pl_dither dither;
	pl_lighting lighting;         /* lighting.n == 0: pl_lighting_default((1, -2, 2)) */
	pl_c15 background[3];
	uint32_t dice;                /* patches diced into dice x dice cells for polygon methods */
	pl_q30 crease_cos;            /* cos of the crease angle for averaged vertex normals */
	uint32_t aa;                  /* samples per pixel for antialiasing, 1 = off */
	/* method knobs: 0 = the method's default */
	/* warnock: lines per band (0 = the whole frame); a band whose faces
	** overflow its pool is redone in bands of half the rows */
	uint32_t band;
	pl_q16 tol_deg;               /* hybrid: bound on the normal error blending adds, degrees */
	uint32_t blend_order;         /* blend/hybrid: order of the blending functions (1, 3, 5) */
	uint32_t curves;              /* whitted: interior curves per patch and direction */
	pl_aux_fn aux;                /* called with each line's fragments, or NULL */
	void *aux_ctx;
	int need_st;                  /* keep (s, t) per pixel for aux (analysis) */
	const struct pl_analysis *analysis; /* surface analysis mode (analysis.h), NULL: off */
	void (*progress)(void *ctx, int32_t lines_done, int32_t height);
	void *progress_ctx;
	/* shadows and ray tracing (0 / NULL = off or the default) */
	const pl_shadows *shadows;    /* NULL: no shadows */
	int32_t shadow_w, shadow_h;   /* williams: depth-view size per light (0: 512 x 512) */
	pl_q16 shadow_bias;           /* working units a point must lie behind the nearest
	                                 surface seen from the light to be shadowed (0:
	                                 automatic, see src/vis/shadow.c) */
	uint32_t pcf;                 /* williams: N x N percentage-closer filter (0, 1: off) */
	uint32_t depth;               /* raytrace: levels of reflected / refracted rays */
} pl_render_opts;

/* Defaults: method NULL (must be set), shading default, dither default, default lighting, black
** background, dice 8, crease 60 degrees, aa 1, no aux, no progress, no shadows
** (512 x 512 maps, automatic bias, no PCF when turned on), ray depth 0. */
void pl_render_opts_default(pl_render_opts *o);

/* Figures of the last frame. */
typedef struct pl_stats {
	const char *algo;
	uint32_t covered;             /* pixels with any primitive's coverage */
	uint32_t lines;               /* lines emitted */
	uint32_t coherent_lines;      /* scan-line methods: lines reusing the last visibility */
	uint32_t fragments;           /* buffer methods: pixels rasterised before the depth test */
	size_t arena_peak;            /* most arena bytes held at once */
	size_t framebuffer;           /* bytes of frame or depth buffers the method allocated */
	size_t arena_short;           /* on PL_ERR_NOMEM: bytes missing */
} pl_stats;

/* Renders one frame of `scene` seen through `view` and sends it, line by line,
** to `port`. All working memory comes from `arena` (released on return). stats
** may be NULL. Returns 0, or PL_ERR_ARG (no method, bad options or sizes), PL_ERR_GEOM (bad
** camera), PL_ERR_RANGE (coordinates too large for the fixed-point range),
** PL_ERR_NOMEM (arena too small: stats->arena_short says by how much), or the
** port's error. */
int pl_render(const pl_scene *scene, const pl_view *view, const pl_render_opts *opts,
              const pl_port *port, pl_arena *arena, pl_stats *stats);

/* Compile-time arena sizes (upper bounds, for static arenas in firmware).
** PL_PIPE_ARENA_BYTES covers the line pipeline for any format (bpp <= 32), two
** line buffers, error diffusion, and the fragment line with (s, t). The method
** macros add the method's own needs (patch scenes; a mesh's z-buffer also needs
** about 40 bytes per face corner for averaged normals). Run-time sizing:
** pl_render_arena_bytes(). */
#define PL_FRAGLINE_BYTES(w) (27u * (size_t)(w) + 6u * PL_ARENA_ALIGN)
#define PL_PIPE_ARENA_BYTES(w) \
	(8u * (size_t)(w) + 2u * (4u * (size_t)(w) + PL_ARENA_ALIGN) + \
	 6u * ((size_t)(w) + 2u) + PL_FRAGLINE_BYTES(w) + 4u * PL_ARENA_ALIGN)
#define PL_FRAGFRAME_BYTES(w, h) \
	((size_t)(h) * (PL_FRAGLINE_BYTES(w) + 64u) + PL_ARENA_ALIGN)
#define PL_ZBUFFER_ARENA_BYTES(w, h, dice) \
	(PL_PIPE_ARENA_BYTES(w) + PL_FRAGFRAME_BYTES(w, h) + \
	 ((size_t)(dice) + 1u) * ((size_t)(dice) + 1u) * 32u + PL_ARENA_ALIGN)
#define PL_CATMULL_ARENA_BYTES(w, h) \
	(PL_PIPE_ARENA_BYTES(w) + PL_FRAGFRAME_BYTES(w, h) + \
	 (3u * PL_CATMULL_MAX_DEPTH + 4u) * 208u + PL_ARENA_ALIGN)

/* Arena bytes pl_render() needs for these arguments (an upper bound). */
int pl_render_arena_bytes(const pl_scene *scene, const pl_view *view,
                          const pl_render_opts *opts, const pl_port *port, size_t *bytes);

#endif
