/* The file port: scene loaders and image writers for hosts (stdio, malloc, double).
**
** Loading (one scene from one or several files):
**
**   pl_file_scene fs; pl_file_msg msg;
**   pl_file_scene_init(&fs);
**   err = pl_file_scene_add(&fs, "teapot.bpt", &msg);      // or .cpt, .obj; repeat
**   if (!err) err = pl_file_scene_finish(&fs, &msg);        // working space, pl_scene
**   if (err) fprintf(stderr, "%s\n", msg.text);             // "teapot.bpt:7: ..."
**   ... pl_render(&fs.scene, ...) ...
**   pl_file_scene_free(&fs);                                 // always; idempotent
**
** or pl_file_load(&fs, paths, n, &msg) for the whole sequence.
**
** Formats
**   .bpt  Bezier patches: a line with the number of patches; per patch a line
**         "3 3" and 16 lines "x y z": four rows (index i along s) of four control
**         points (index j along t), pl_patch.b[i][j].
**   .cpt  Coons patches: the same, with a line "coons" per patch and the 16 rows
**         of the thesis's matrix [P] (eq. B.1) row by row: P[0][*] = Q(0,0),
**         Q(0,1), dQ/dt(0,0), dQ/dt(0,1); P[1][*] the same at s = 1; P[2][*], P[3][*]
**         their s-derivatives (s-tangents, twists). Converted with
**         pl_patch_from_coons() after the move to working space (points are
**         translated and scaled, tangents and twists only scaled).
**   .obj  v (3 numbers; a 4th w or vertex colours are read and ignored), vn, vt
**         (checked, unused), f with v, v/vt, v//vn, v/vt/vn corners,
**         negative (relative) indices, convex polygons of >= 3 corners, o/g/s
**         (accepted, ignored), mtllib / usemtl; comments, blank lines, CRLF.
**         Indices must refer to elements defined earlier in the file.
**   .mtl  newmtl, Kd (1 or 3 values), Ks (ks = the largest of the 3), Ns (n,
**         rounded, clamped to [1, 1024]), d (transmit = 1 - d) or Tr (transmit =
**         Tr), both clamped to [0, 1], "d -halo v" as d; Ni (ior, clamped to
**         [1, 16]); later lines win; other statements (Ka, illum, map_* ...)
**         ignored.
**         A material starts as pl_material_default() (0.8 grey, ks 0.3, n 20).
** In patch files blank lines and lines starting with '#' are skipped too. The
** format is chosen by the extension (case-insensitive).
**
** Ids: 1 + the index of a primitive over all files in the order they were added
** (a patch file's patches, an OBJ file's faces, each in file order).
** Materials: fs.mat[0] is the default material (pl_material_default()), used by
** every patch and by faces without usemtl; the caller may overwrite it (--material)
** at any time before rendering. OBJ materials follow, in file order.
** Normals: an OBJ file without any vn gives a mesh without normals (the core
** averages them). Where some corners have a normal and others do not (or have
** vn 0 0 0), the others get the face's own normal (Newell's method in double;
** (0, 0, 1) for a face of zero area).
**
** Working space (scene.h): the bounding box of all geometry (control points of
** Bezier patches, the Bezier control points of Coons patches, the vertices OBJ
** faces use) is computed in double; its centre moves to the origin and a scale
** 2^k makes the largest half-extent h fall in (4, 8] = (PL_WORKING_RADIUS / 2,
** PL_WORKING_RADIUS]. A power of two keeps the scaling exact, so a model and
** the same model scaled by 2^m load to identical working coordinates; scaled
** by 1000 they agree to the Q16.16 rounding after a factor 1000 / 1024 and give
** the same picture with the fitted camera. Meshes keep only the vertices their
** faces use (unused vertices neither widen the box nor reach the core).
**
** Errors: every function returns 0 or a negative pl_err and, on error, fills
** msg (if not NULL) with one line "FILE:LINE: what" (or "FILE: what" where no
** line applies):
**   PL_ERR_IO           a file is missing or unreadable, or a write failed
**   PL_ERR_PARSE        a non-numeric or malformed token, a truncated file, a
**                       count that does not match the data (missing patches, or
**                       data after the last one), a bad index (0, beyond the
**                       elements so far, or more negative than their count), a
**                       face of fewer than 3 corners, a NUL byte, a scene without
**                       any primitive
**   PL_ERR_UNSUPPORTED  patch degrees other than "3 3", an unknown extension, a
**                       face of more than PL_FILE_MAX_CORNERS corners (ids are
**                       per face, so faces are not split)
**   PL_ERR_RANGE        NaN or infinite numbers; |coordinate| > PL_FILE_MAX_COORD
**                       (1e15, also tangents and twists); more than PL_MAX_PRIMS
**                       primitives or 65535 materials in the scene; a scene whose
**                       coordinates are too large for its own extent: max |c| >
**                       2^32 * h (beyond that the 53-bit doubles the coordinates
**                       went through cannot resolve a Q16.16 step of working
**                       space: 2^-53 * 2^32 * 8 = 2^-18 < 2^-16); a file whose
**                       own extent (largest side of its box) is below 2^-16 of
**                       the scene's (2h): it would keep fewer than 16 Q16.16
**                       steps (files in different units, a stray far point).
**                       Single primitives below the resolution are accepted:
**                       they become degenerate, which is legal.
**   PL_ERR_NOMEM        malloc failed
** Warnings (the load goes on): an .mtl file that cannot be opened (its materials
** are unknown: their faces use material 0), usemtl of an unknown material
** (material 0), an OBJ statement this loader does not know (ignored; once per
** file and keyword). With fs.strict set they are errors instead (PL_ERR_IO for
** the .mtl, PL_ERR_PARSE for the others). Zero-area faces and collapsed patch
** edges are legal.
**
** Image writers: rows top first; `stride` is the byte (or element) distance
** between rows as stated per function. All return 0 or PL_ERR_IO / PL_ERR_ARG /
** PL_ERR_NOMEM with a message.
*/
#ifndef PATCHLINE_FILE_H
#define PATCHLINE_FILE_H

#include <stddef.h>
#include <stdint.h>
#include "scene.h"
#include "pixel.h"

/* Longest message a pl_file_msg holds (longer text is cut). */
#define PL_FILE_MSG_MAX 512
/* Largest |coordinate| (and tangent, twist) a scene file may hold. */
#define PL_FILE_MAX_COORD 1e15
/* Largest |working coordinate| pl_file_point_to_working() gives: eye and lights
** may be up to ~2000 scene radii away and differences still fit Q16.16. */
#define PL_FILE_MAX_WORKING 16383

/* Most corners of an OBJ face: what pl_scene_check() accepts (clipping against
** the six frustum planes may add one vertex each within PL_MAX_POLY_VERTS). */
#define PL_FILE_MAX_CORNERS (PL_MAX_POLY_VERTS - 6)

typedef struct pl_file_msg { char text[PL_FILE_MSG_MAX]; } pl_file_msg;

/* How pl_file_scene_add_text() reads its text. */
typedef enum pl_file_kind {
	PL_FILE_AUTO = 0,   /* from the name's extension */
	PL_FILE_BPT,
	PL_FILE_CPT,
	PL_FILE_OBJ
} pl_file_kind;

/* A Bezier patch in world coordinates: b[i][j][k], i along s, j along t, k = x/y/z. */
typedef struct pl_file_dpatch { double b[4][4][3]; } pl_file_dpatch;

struct pl_file_impl;   /* private */

/* A loaded scene. Fields are read-only to callers except `mat` entries, `strict`,
** `on_warn` and `warn_ctx`. Everything is owned by the struct and freed by
** pl_file_scene_free(). The geometry fields are valid after a successful
** pl_file_scene_finish(). */
typedef struct pl_file_scene {
	pl_scene scene;                /* what pl_render() takes */
	pl_material *mat;              /* == scene.mat; [0] the default material */
	uint32_t nmat;
	uint32_t nprims;               /* primitives (ids 1..nprims) */
	double world_lo[3], world_hi[3]; /* bounding box of the geometry, world units */
	double centre[3];              /* world point that became the origin */
	double scale;                  /* working units per world unit (2^k) */
	const pl_file_dpatch *wpatch;  /* every patch in world space, in id order */
	uint32_t nwpatch;              /* (meshes' faces are not counted here) */
	int strict;                    /* set before adding files: warnings are errors */
	unsigned nwarn;                /* warnings so far */
	pl_file_msg warn;              /* the first warning */
	/* Called with every warning ("FILE:LINE: what"); NULL: only counted. */
	void (*on_warn)(void *ctx, const char *text);
	void *warn_ctx;
	struct pl_file_impl *impl;
} pl_file_scene;

/* Starts an empty scene. mat, scene and the other results appear with
** pl_file_scene_finish(). */
void pl_file_scene_init(pl_file_scene *fs);

/* Parses a scene file (format by extension) into fs, in world coordinates.
** Returns 0 or an error (see the table above); after an error fs can only be
** freed. */
int pl_file_scene_add(pl_file_scene *fs, const char *path, pl_file_msg *msg);

/* The same for text in memory (len bytes, need not be NUL-terminated). `name`
** appears in messages, chooses the format when kind is PL_FILE_AUTO, and is the
** base for an OBJ's mtllib paths. */
int pl_file_scene_add_text(pl_file_scene *fs, const char *name, const char *text,
                           size_t len, pl_file_kind kind, pl_file_msg *msg);

/* Moves everything into working space and builds fs->scene. Returns 0,
** PL_ERR_PARSE (no primitives), PL_ERR_RANGE (see above), PL_ERR_NOMEM. */
int pl_file_scene_finish(pl_file_scene *fs, pl_file_msg *msg);

/* init + add of each path + finish. On error fs is freed (and empty). */
int pl_file_load(pl_file_scene *fs, const char *const *paths, unsigned npaths,
                 pl_file_msg *msg);

/* Frees everything fs owns and leaves it empty (as after init). */
void pl_file_scene_free(pl_file_scene *fs);

/* World point to working space: (p - centre) * scale, rounded to Q16.16.
** Returns 0, or PL_ERR_RANGE for a non-finite p or a result beyond
** +-PL_FILE_MAX_WORKING. */
int pl_file_point_to_working(const pl_file_scene *fs, const double p[3], pl_vec3 *out);

/* World direction to working space: the direction is unchanged by the uniform
** scale; the result is d / |d| in Q16.16 (length 1.0 = 65536, rounded). Returns 0,
** PL_ERR_ARG for a zero vector or PL_ERR_RANGE for a non-finite one. */
int pl_file_dir_to_working(const pl_file_scene *fs, const double d[3], pl_vec3 *out);

/* Working point back to world units (analysis, messages). */
void pl_file_point_to_world(const pl_file_scene *fs, pl_vec3 p, double out[3]);

/* A material from doubles: r, g, b, ks, transmit clamped to [0, 1], n rounded and
** clamped to [1, 1024]; reflect 0, ior 1. Returns 0 or PL_ERR_RANGE when a value
** is not finite (m then untouched). */
int pl_file_material(pl_material *m, double r, double g, double b, double ks,
                     double n, double transmit);

/* --- patch writers (text; 17 significant digits, so doubles read back exactly) */

/* n patches as .bpt. */
int pl_file_write_bpt(const char *path, const pl_file_dpatch *p, uint32_t n, pl_file_msg *msg);
/* n patches as .cpt: each converted to its Coons matrix P = A^-1 B A^-T (eq. C.8)
** in double. */
int pl_file_write_cpt(const char *path, const pl_file_dpatch *p, uint32_t n, pl_file_msg *msg);

/* --- image writers ------------------------------------------------------------ */

/* 8-bit RGB PNG (libpng) from bytes R, G, B; row y at rgb + y * stride bytes. */
int pl_file_write_png(const char *path, int32_t w, int32_t h, const uint8_t *rgb,
                      size_t stride, pl_file_msg *msg);
/* Binary PPM, P6 maxval 255, from bytes R, G, B; row y at rgb + y * stride. */
int pl_file_write_ppm(const char *path, int32_t w, int32_t h, const uint8_t *rgb,
                      size_t stride, pl_file_msg *msg);
/* A frame in any pixel format (row y at px + y * stride bytes), expanded with
** pl_pixel_unpack_line() to 8-bit RGB and written as PNG or PPM by the path's
** extension (.png, .ppm; else PL_ERR_ARG). */
int pl_file_write_image(const char *path, pl_format f, int32_t w, int32_t h,
                        const uint8_t *px, size_t stride, pl_file_msg *msg);
/* 16-bit PGM, P5 maxval 65535, big-endian samples; w * h values, row by row. */
int pl_file_write_pgm16(const char *path, int32_t w, int32_t h, const uint16_t *v,
                        pl_file_msg *msg);
/* 16-bit PPM, P6 maxval 65535, big-endian samples; 3 * w * h values R, G, B. */
int pl_file_write_ppm16(const char *path, int32_t w, int32_t h, const uint16_t *rgb,
                        pl_file_msg *msg);
/* PFM, one channel: "Pf\nW H\n-1.0\n" then little-endian float32 rows from the
** BOTTOM row up. v holds w * h values, row 0 = top of the image (NaN: nothing). */
int pl_file_write_pfm(const char *path, int32_t w, int32_t h, const float *v,
                      pl_file_msg *msg);

/* --- reading images back (tests, comparisons) -------------------------------- */

/* An image read back: 1 channel (P5) or 3 (P6, PNG as 8-bit RGB). */
typedef struct pl_file_image {
	int32_t w, h;
	int channels;       /* 1 or 3 */
	unsigned maxval;    /* 1..65535 (PNG: 255) */
	uint16_t *v;        /* w * h * channels samples, row by row (malloc'd) */
} pl_file_image;

/* Reads a binary P5 or P6 file, maxval 1..65535 (comments in the header
** allowed). Returns 0, PL_ERR_IO, PL_ERR_PARSE (bad header, short data) or
** PL_ERR_NOMEM. */
int pl_file_read_pnm(const char *path, pl_file_image *img, pl_file_msg *msg);
/* Reads any PNG (libpng), converted to 8-bit RGB. Returns 0, PL_ERR_IO (cannot
** open), PL_ERR_PARSE (not a PNG or corrupt) or PL_ERR_NOMEM. */
int pl_file_read_png(const char *path, pl_file_image *img, pl_file_msg *msg);
/* Frees img->v and empties img. */
void pl_file_image_free(pl_file_image *img);

#endif
