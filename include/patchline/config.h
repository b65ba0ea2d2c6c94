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

/* The patch scan-line methods (pixel, blend, hybrid, blinn, whitted) also draw the
** polygon meshes of a mixed scene; 0: patch-only scenes (a mesh: PL_ERR_UNSUPPORTED). */
#ifndef PL_WITH_PATCH_METHOD_MESHES
#define PL_WITH_PATCH_METHOD_MESHES 1
#endif

/* Programmer-error assertions; data errors are return codes, never asserts. */
#ifndef PL_ASSERT
#define PL_ASSERT(c) ((void)0)
#endif

#endif
