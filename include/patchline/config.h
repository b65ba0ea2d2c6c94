/* patchline compile-time configuration.
**
** Every knob is `#ifndef` + default + one line of documentation. A board or build
** can override any of them with -D, or collect its overrides in one header named
** by -DPL_USER_CONFIG='"board.h"', which is included first.
*/
#ifndef PATCHLINE_CONFIG_H
#define PATCHLINE_CONFIG_H

#ifdef PL_USER_CONFIG
#include PL_USER_CONFIG
#endif

/* Widest image a render accepts, in pixels (line buffers are sized per frame). */
#ifndef PL_MAX_WIDTH
#define PL_MAX_WIDTH 4096
#endif

/* Tallest image a render accepts, in pixels. */
#ifndef PL_MAX_HEIGHT
#define PL_MAX_HEIGHT 4096
#endif

/* Most lights one render shades with. */
#ifndef PL_MAX_LIGHTS
#define PL_MAX_LIGHTS 8
#endif

/* Alignment of every arena allocation, in bytes (a power of two). */
#ifndef PL_ARENA_ALIGN
#define PL_ARENA_ALIGN 8
#endif

/* Most vertices of one polygon after near-plane / frustum clipping. */
#ifndef PL_MAX_POLY_VERTS
#define PL_MAX_POLY_VERTS 16
#endif

/* Deepest Bezier subdivision the Catmull method recurses to (pieces per axis 2^depth). */
#ifndef PL_CATMULL_MAX_DEPTH
#define PL_CATMULL_MAX_DEPTH 16
#endif

/* Lean builds (firmware): each PL_WITH_ knob is 1 (compiled in) by default; 0 leaves
** the feature out so --gc-sections drops its code, and a render that asks for it
** fails with PL_ERR_UNSUPPORTED instead. */

/* Pixel formats compiled in: bit (1 << PL_FMT_x) per pl_format; a port in a format
** left out makes pl_render() fail (PL_ERR_UNSUPPORTED). */
#ifndef PL_WITH_FORMATS
#define PL_WITH_FORMATS 0xFFFFu
#endif

/* Error-diffusion dithering (PL_DITHER_DIFFUSE). */
#ifndef PL_WITH_DIFFUSION
#define PL_WITH_DIFFUSION 1
#endif

/* Optional features of the scan-line methods (Watkins, Warnock, and the patch
** methods: pixel, blend, hybrid, blinn, whitted) and of
** pl_scene_triangles() (NNS): 0 leaves the code out of the build, for firmware
** that links one method (see `make lean`); asking for the feature then returns
** PL_ERR_UNSUPPORTED. Correctness features (near-plane clipping, penetrating
** faces, degenerate patch normals) have no knob. Defaults: everything on. */
/* AA and transparency left out are refused by pl_render() for every method
** (the pipeline then has no composition code). */
/* Antialiasing by sub-scan-lines with exact coverage (opts->aa > 1). */
#ifndef PL_WITH_AA
#define PL_WITH_AA 1
#endif
/* Transparent materials (transmission > 0), composited back to front per span. */
#ifndef PL_WITH_TRANSPARENCY
#define PL_WITH_TRANSPARENCY 1
#endif
/* Per-pixel shading: Phong (interpolated normals) and exact (the patch's normal
** at each pixel's (s, t)); without it the methods shade flat or Gouraud. */
#ifndef PL_WITH_PHONG
#define PL_WITH_PHONG 1
#endif
/* Polygon meshes (without it: patch scenes only, diced). */
#ifndef PL_WITH_MESHES
#define PL_WITH_MESHES 1
#endif
/* The patch scan-line methods (pixel, blend, hybrid, blinn, whitted) also draw the
** polygon meshes of a mixed scene; 0: patch-only scenes (a mesh: PL_ERR_UNSUPPORTED).
** Default: as PL_WITH_MESHES. */
#ifndef PL_WITH_PATCH_METHOD_MESHES
#define PL_WITH_PATCH_METHOD_MESHES PL_WITH_MESHES
#endif

/* Point lights and shadows (opts->shadows): the shading of a fragment that needs
** its eye-space position; 0: directional lights only (a point light or a shadow
** hook: PL_ERR_UNSUPPORTED), and the patch methods always take their fast
** directional shading, so the position code is left out. */
#ifndef PL_WITH_POINT_LIGHTS
#define PL_WITH_POINT_LIGHTS 1
#endif

/* (s, t) per pixel: opts->need_st (aux) and surface analysis (opts->analysis),
** which shades from it; 0: asking for either is PL_ERR_UNSUPPORTED, and the
** pipeline and the patch methods carry no (s, t). */
#ifndef PL_WITH_ST
#define PL_WITH_ST 1
#endif

/* The opaque flat and Gouraud spans of PL_M_DIRECT methods (Watkins) packed
** straight into the output line, without the colour line; 0: through the colour
** line (the same bytes, 8 more bytes a pixel of arena), for images of other
** methods, which never use it. */
#ifndef PL_WITH_DIRECT
#define PL_WITH_DIRECT 1
#endif

/* Programmer-error assertions; data errors are return codes, never asserts. */
#ifndef PL_ASSERT
#define PL_ASSERT(c) ((void)0)
#endif

#endif
