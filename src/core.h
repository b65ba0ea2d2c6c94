/* Internal header of the core: the frame, the span, the line pipeline, methods.
**
** Everything in src/ includes this. It poisons float and double, so the compiler
** enforces that the core is fixed point only. No OS headers, no malloc, no mutable
** statics: all state lives in a pl_frame on the caller's stack and in the arena.
*/
#ifndef PL_CORE_H
#define PL_CORE_H

#include <stddef.h>
#include <stdint.h>
#include "patchline.h"

#if defined(__STDC_HOSTED__) && __STDC_HOSTED__
#include <string.h>
#else
/* Freestanding builds (the RV32 toolchain has no libc headers): the core uses
** only these four, and a firmware image supplies them (compilers emit memset and
** memcpy calls for struct copies anyway). */
void *memset(void *s, int c, size_t n);
void *memcpy(void *restrict d, const void *restrict s, size_t n);
void *memmove(void *d, const void *s, size_t n);
int strcmp(const char *a, const char *b);
#endif

#if defined(__GNUC__)
#pragma GCC poison float double
#endif

/* --- the fragment line: what is visible at each pixel of one scan line ---
** Struct of arrays, `width` entries each. The pipeline owns one (the line depth
** buffer of scan-line methods); a buffer method (z-buffer, Catmull) keeps one per
** row as its frame and hands them to the pipeline in emission order. */
typedef struct pl_fragline {
	pl_depth *depth;     /* PL_DEPTH_FAR where empty */
	uint16_t *id;        /* 1 + primitive, 0 = empty */
	int16_t *nrm;        /* 3 per pixel: eye-space unit normal, Q1.15 */
	pl_c15 *rgb;         /* 3 per pixel: final colour where lit[x] (flat, Gouraud),
	                        or NULL (PL_FL_RGB not asked) */
	uint8_t *lit;        /* 1 = rgb is final, 0 = shade from nrm, 2 = put DIRECT (in acc);
	                        NULL with rgb: the pipeline's coverage says "in acc" */
	pl_q30 *st;          /* 2 per pixel (s, t), or NULL when the frame keeps none */
} pl_fragline;

/* The optional arrays of a fragment line (pl_fragline_fields() gives a frame's):
** a frame whose fragments all carry normals only (the patch methods shading per
** pixel, no polygons) needs no colour arrays, 7 of the 23 bytes a pixel. */
enum {
	PL_FL_ST = 1u << 0,         /* st: (s, t), 8 bytes a pixel */
	PL_FL_RGB = 1u << 1         /* rgb and lit: final colours, 7 bytes a pixel */
};

/* Bytes of one fragment line of `width` pixels with the PL_FL_* arrays `fields`. */
size_t pl_fragline_bytes(int32_t width, unsigned fields);
/* Carves a fragment line out of the arena; returns 0 or PL_ERR_NOMEM. */
int pl_fragline_alloc(pl_arena *a, int32_t width, unsigned fields, pl_fragline *fl);
/* Empties x in [0, width). */
void pl_fragline_clear(pl_fragline *fl, int32_t width);

/* --- the span: a run of pixels on one scan line from one primitive ---
** Each attribute comes either as an interpolant (value at x0 and step per pixel;
** its bit in `interp`) or as a per-pixel array indexed from x0 (bit in `array`).
** An attribute in neither mask is absent. */
enum {
	PL_SPAN_Z = 1u << 0,        /* window depth */
	PL_SPAN_RGB = 1u << 1,      /* final colour (flat, Gouraud): no shading */
	PL_SPAN_NRM = 1u << 2,      /* eye-space normal: shaded per pixel */
	PL_SPAN_ST = 1u << 3,       /* patch parameters */
	PL_SPAN_COVER = 1u << 4     /* coverage (antialiasing); absent = full */
};

typedef struct pl_span {
	int32_t y, x0, x1;          /* pixels x0 <= x < x1 of row y (clipped by the put) */
	uint32_t id;                /* 1 + primitive */
	const pl_material *mat;
	unsigned interp, array;     /* PL_SPAN_* */
	/* interpolants */
	int64_t z, dz;              /* depth * 2^16 */
	int32_t rgb[3], drgb[3];    /* colour Q30 (1.0 = 2^30) */
	pl_q30 n[3], dn[3];         /* normal (renormalised per pixel) */
	pl_q30 st[2], dst[2];
	pl_q30 cover;               /* constant coverage Q30 when not an array */
	/* arrays, entry 0 = pixel x0 */
	const pl_depth *za;
	const pl_c15 *rgba;         /* 3 per pixel */
	const pl_q30 *na;           /* 3 per pixel, unit */
	const pl_q30 *sta;          /* 2 per pixel */
	const uint16_t *cova;       /* coverage Q15 (32768 = full) */
} pl_span;

/* How pl_line_put() writes a span. */
enum {
	PL_PUT_DIRECT = 0,   /* opaque, visibility already resolved: shade and write */
	PL_PUT_RESOLVE,      /* opaque, keep the nearest per pixel (line depth buffer);
	                        shading deferred to the end of the line */
	PL_PUT_OVER,         /* shade now, composite over what is there (back to front),
	                        alpha = coverage * (1 - transmission); hidden behind
	                        resolved fragments where the depth says so */
	PL_PUT_ADD           /* shade now, add colour * coverage (exact-coverage AA) */
};

/* --- methods --- */
typedef struct pl_frame pl_frame;

enum {
	PL_M_MESHES = 1u << 0,      /* draws polygon meshes */
	PL_M_PATCHES = 1u << 1,     /* draws patches directly (else dices them) */
	PL_M_STREAMS = 1u << 2,     /* no frame buffer: O(width) line memory */
	PL_M_RESOLVE = 1u << 3,     /* uses PL_PUT_RESOLVE (needs the pipeline's fragment line) */
	PL_M_SHADES = 1u << 4,      /* computes final colours itself, shadows included (ray
	                               tracing): the frame gets no shadow resolver */
	PL_M_DIRECT = 1u << 5,      /* with aa 1, no transmitting material and flat or
	                               Gouraud shading, every span is opaque, DIRECT,
	                               colour only (Z | RGB) and the spans of a row are
	                               disjoint: the pipeline may pack them straight into
	                               the output line (pl_pipe_init decides) */
	PL_M_NORMALS = 1u << 6      /* with patch shading other than flat or Gouraud, its
	                               patch fragments carry normals, never final colours
	                               (the fragment line needs no rgb, pl_fragline_fields) */
};

struct pl_method {
	const char *name;
	unsigned flags;
	/* Renders the frame: for k in [0, height) row y = pl_frame_row(fr, k), emits
	** it with pl_line_begin/put/end. Returns 0 or an error (pl_line_end's). */
	int (*render)(pl_frame *fr);
	/* Arena bytes render() takes beyond the pipeline's own (an upper bound). */
	size_t (*arena_bytes)(const pl_frame *fr);
};

/* --- shadows (src/vis/shadow.c) ---
** A shadow method builds, before the frame's method runs, a resolver the
** pipeline asks for every point it shades: vis[i] (Q2.30, 0 .. 1) is how much of
** light i reaches eye-space point p, seen at pixel (x, y) with window depth d and
** facing unit normal n. Rows are asked in emission order; a resolver may keep
** per-row state (its `state` is the caller's arena memory). */
typedef struct pl_shadow {
	void (*vis)(const struct pl_shadow *sh, const pl_frame *fr, int32_t x, int32_t y,
	            pl_depth d, pl_vec3 p, pl_nvec3 n, pl_q30 *vis);
	void *state;
} pl_shadow;

struct pl_shadows {
	const char *name;
	/* Arena bytes init() keeps for the frame (an upper bound). */
	size_t (*arena_bytes)(const pl_frame *fr);
	/* Builds fr->shadow from fr->scene, fr->cam, fr->shader (the arena's memory
	** stays until the frame ends). Returns 0 or an error. */
	int (*init)(pl_frame *fr);
};

/* --- the frame: everything one render needs, on the caller's stack --- */
struct pl_frame {
	const pl_scene *scene;
	const pl_render_opts *opts;
	const pl_port *port;
	pl_arena *arena;
	pl_stats *stats;
	const pl_method *method;
	pl_camera cam;
	pl_shader shader;
	pl_shading shade_mesh;      /* resolved shading for polygons */
	pl_shading shade_patch;     /* resolved shading for patches */
	pl_dither dither;           /* resolved */
	int32_t width, height;
	int keep_st;                /* the fragment lines carry (s, t) */
	struct pl_ana *ana;         /* surface analysis (src/shade/analysis.c), NULL when off */
	pl_shadow shadow;           /* shadow resolver; vis == NULL: no shadows */
	/* pipeline state (src/pipe/pipe.c) */
	struct {
		int32_t y;              /* row being built, -1 between lines */
		int32_t emitted;        /* rows sent so far */
		int resolved_shaded;    /* the fragment line of this row has been shaded */
		pl_fragline own;        /* the pipeline's fragment line (when allocated) */
		pl_fragline *frags;     /* the fragment line of this row (own or a method's) */
		pl_c15 *acc;            /* 3 per pixel: premultiplied colour */
		int acc_nrm;            /* acc is own.nrm (pipe.c, acc_in_nrm) */
		uint16_t *cov;          /* coverage so far, Q15; NULL (pipe.c, no_cov): a
		                           pixel is covered when its fragment's id is set */
		int frags_lit;          /* no_cov: the method made every colour of the row
		                           (psurf_shade), none is left to shade */
		uint8_t *out[2];        /* packed line buffers */
		unsigned out_i, nout;
		int16_t *err;           /* error-diffusion line, or NULL */
		size_t line_bytes;
		int field;              /* current field index */
		int32_t x0, x1;         /* pixels [x0, x1) of the row were written (acc, cov);
		                           the rest is background */
		int32_t px0, px1;       /* the same for the previous row (cleared at begin) */
		int fast_bg;            /* pixels pack independently (no dither, >= 8 bpp,
		                           not YUV): background is packed once per line run */
		int direct;             /* PL_M_DIRECT granted: no acc / cov, spans are packed
		                           into `line` as they come (pl_pixel_span_ok formats) */
		uint8_t *line;          /* direct: the output line of this row */
		uint32_t covered;       /* direct: pixels written this row */
		int pending;            /* direct: the port's sync error, for pl_line_end */
	} pipe;
};

/* The PL_FL_* arrays the frame's fragment lines need: PL_FL_ST when it keeps
** (s, t); PL_FL_RGB unless the method is PL_M_NORMALS, the scene has no polygon
** mesh and patches are not shaded flat or Gouraud. */
unsigned pl_fragline_fields(const pl_frame *fr);

/* Number of significant bits of v (0 for 0): one instruction where the target
** has a count-leading-zeros (a libgcc call would be slower than the search on
** RV32IMAC). */
static inline unsigned pl_bitlen64(uint64_t v)
{
#if defined(__GNUC__) && (defined(__ARM_FEATURE_CLZ) || defined(__x86_64__) || defined(__aarch64__))
	return v ? 64u - (unsigned)__builtin_clzll(v) : 0u;
#else
	unsigned n = 0;
	if (v >> 32) { n += 32; v >>= 32; }
	if (v >> 16) { n += 16; v >>= 16; }
	if (v >> 8) { n += 8; v >>= 8; }
	if (v >> 4) { n += 4; v >>= 4; }
	if (v >> 2) { n += 2; v >>= 2; }
	if (v >> 1) { n += 1; v >>= 1; }
	return n + (unsigned)v;
#endif
}

/* The k-th row to emit. */
static inline int32_t pl_frame_row(const pl_frame *fr, int32_t k)
{
	return pl_order_row(fr->port->order, fr->height, k);
}

/* Sets up the pipeline's buffers in the arena (called by pl_render before the
** method). Returns 0 or PL_ERR_NOMEM. */
int pl_pipe_init(pl_frame *fr, int want_frags);
/* Arena bytes pl_pipe_init() takes. */
size_t pl_pipe_arena_bytes(const pl_frame *fr, int want_frags);

/* Starts row y: empties the colour line (and the pipeline's fragment line). */
void pl_line_begin(pl_frame *fr, int32_t y);
/* Writes a span into the current row (clipped to [0, width)). */
void pl_line_put(pl_frame *fr, const pl_span *sp, unsigned mode);
/* The DIRECT put of an opaque span with interpolated final colour (flat,
** Gouraud) and no fragment line to keep: pixels [x0, x1) (already clipped to
** [0, width), x0 < x1) get colour rgb + drgb * (x - x0) (Q30, clamped to
** [0, 1] after >> 15), exactly as pl_line_put() writes such a span. Callable only
** when pl_line_rgb_ok(fr); a scan-line method calls it per span, saving the span
** record and the dispatch. */
void pl_line_rgb_acc(pl_frame *fr, int32_t x0, int32_t x1, const int32_t rgb[3],
                     const int32_t drgb[3]);
static inline void pl_line_rgb(pl_frame *fr, int32_t x0, int32_t x1, const int32_t rgb[3],
                               const int32_t drgb[3])
{
	if (PL_WITH_DIRECT && fr->pipe.direct) {
		/* PL_M_DIRECT: packed into the output line at once */
		int64_t c[3];
		c[0] = rgb[0];
		c[1] = rgb[1];
		c[2] = rgb[2];
		fr->pipe.covered += (uint32_t)(x1 - x0);
		pl_pixel_pack_span(fr->port->format, fr->dither, fr->pipe.y, x0, x1 - x0, c, drgb,
		                   fr->pipe.line);
		return;
	}
	pl_line_rgb_acc(fr, x0, x1, rgb, drgb);
}
static inline int pl_line_rgb_ok(const pl_frame *fr)
{
	return fr->pipe.frags == NULL;
}
/* Between rows (after pl_line_end(), before the next pl_line_begin(), which
** clears it) the pipeline's own fragment line holds nothing: its depth, id and
** normal arrays (12 bytes a pixel, one block aligned to PL_ARENA_ALIGN) may serve
** a method as scratch there. Returns them and their size in *bytes, or NULL
** (no own fragment line, or inside a row). */
void *pl_line_idle(pl_frame *fr, size_t *bytes);
/* Uses `fl` as this row's fragment line (buffer methods): its fragments are
** shaded as if they had been put with PL_PUT_RESOLVE. fl stays the caller's; the
** pipeline may turn its normals towards the viewer in place. */
void pl_line_frags(pl_frame *fr, pl_fragline *fl);
/* Finishes the row: shades resolved fragments, composes over the background,
** converts to the port's format, dithers, hands it to the port, calls aux and
** progress. Returns 0 or the port's error (the method must stop and return it). */
int pl_line_end(pl_frame *fr);

/* Shades one fragment: material of `id`, facing unit normal n (Q1.15 in, turned
** towards the viewer in place), at pixel (x, y) with depth d. */
void pl_shade_fragment(const pl_frame *fr, const pl_material *m, int16_t n[3],
                       int32_t x, int32_t y, pl_depth d, pl_c15 out[3]);

/* The unit direction towards the viewer at image point (ix, iy) (Q16.16 pixels). */
pl_nvec3 pl_frame_view_dir(const pl_frame *fr, pl_q16 ix, pl_q16 iy);

/* --- surface analysis (opts->analysis, src/shade/analysis.c) ---
** Reached only through opts->analysis->impl (pl_analysis_default() sets it), so
** a program that never asks for analysis links none of it. init() (after
** pl_pipe_init) sets fr->ana; arena_bytes() is what it takes. The pipeline calls
** pl_ana_shade() for a fragment with (s, t) instead of shading it: it returns 0
** for polygons (shade them as usual), else writes the analysis colour, records
** the raw value and turns n15 / n30 (either may be NULL) towards the viewer.
** pl_ana_line_end() draws the legend into the composed row; pl_ana_values()
** hands out the row's raw values for aux (and starts the next). */
typedef struct pl_ana pl_ana;
struct pl_analysis_impl {
	int (*check)(const pl_analysis *a);
	size_t (*arena_bytes)(const pl_frame *fr);
	int (*init)(pl_frame *fr);
	int (*shade)(const pl_frame *fr, uint32_t id, const pl_q30 st[2], int32_t x, pl_depth d,
	             int16_t n15[3], pl_nvec3 *n30, pl_c15 out[3]);
	void (*line_end)(pl_frame *fr);
	const int64_t *(*values)(pl_frame *fr);
};
static inline int pl_ana_shade(const pl_frame *fr, uint32_t id, const pl_q30 st[2], int32_t x,
                               pl_depth d, int16_t n15[3], pl_nvec3 *n30, pl_c15 out[3])
{
	return fr->opts->analysis->impl->shade(fr, id, st, x, d, n15, n30, out);
}
static inline void pl_ana_line_end(pl_frame *fr)
{
	fr->opts->analysis->impl->line_end(fr);
}
static inline const int64_t *pl_ana_values(pl_frame *fr)
{
	return fr->opts->analysis->impl->values(fr);
}

#endif
