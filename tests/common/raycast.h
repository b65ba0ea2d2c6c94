/* The exact reference: a double-precision ray caster every render is measured
** against. Test code only (hosted: malloc, libm); linked into every test program.
**
**   rc_scene sc; rc_scene_init(&sc);
**   rc_scene_from_pl(&sc, &scene);          // the very geometry the core sees
**   rc_camera cam; rc_camera_from_view(&cam, &view);
**   rc_image im;  rc_render(&sc, &cam, &im); // im.px[y * W + x]: id, s, t, n, w
**   unsigned char *away = malloc(W * H); rc_border_mask(&im, away);
**   ... rc_image_free(&im); rc_scene_free(&sc);
**
** Camera contract (geom.h): OpenGL gluLookAt(eye, at, up) + gluPerspective(fovy,
** W / H) + glViewport(0, 0, W, H); image row 0 is the top; pixel (x, y) is the
** sample at window point (x + 0.5, H - y - 0.5), i.e. image point (x + 0.5, y + 0.5)
** with image y pointing down. Eye space: x right, y up, looking down -z.
**
** Per pixel the nearest hit with w = -z_e in [znear, zfar] (zfar 0: no far limit)
** over all primitives:
**   - Bezier patches: recursive de Casteljau halving of the patch, projected
**     onto two planes through the ray as (u, v, lambda) per control point. A
**     piece is dropped when the hull's bounds (u and v, the piece's own mean s
**     and t directions and their normals) separate it from the ray, or its
**     lambda range lies beyond the best hit or before the near plane. A piece at
**     most 1/32 wide in s and t whose projection is one-to-one (every s-difference
**     of its net crosses every t-difference with one sign, so it meets the ray at
**     most once) gets Newton on (s, t) from its centre (lambda follows as
**     d . (Q - o): Newton on (s, t, lambda) restricted to the ray). A hit is
**     accepted only when Newton converged (residual < 1e-10 of the patch size) to
**     a root inside the piece and inside [0, 1]^2; else the piece is split on.
**     Pieces with a collapsed side (one point for a whole edge) are split across
**     that edge only. At 2^-22 (parameter width) a piece whose bounds still hold
**     the ray is a hit at its centre (within 2^-22 of the patch size of the
**     surface: grazing rays, singular points), counted in rc_hit.fallback.
**   - Polygons (convex, either winding): Moller-Trumbore on the fan (v0, vi, vi+1).
** Normals: patches dQ/ds x dQ/dt from control-point differences; where that
** vanishes (a collapsed edge: the teapot's lid knob and bottom) the limit
** dQ/ds x d2Q/dsdt + d2Q/dsdt x dQ/dt, then points nudged towards the centre.
** Polygons: the face normal (Newell's method), vertex normals are ignored.
** All normals are eye-space unit vectors turned towards the viewer (the ray's
** origin for rc_cast_ray()):
** n . (eye - p) >= 0.
*/
#ifndef RC_RAYCAST_H
#define RC_RAYCAST_H

#include <stdint.h>
#include "patchline.h"

enum { RC_NONE = 0, RC_PATCH = 1, RC_POLY = 2 };

typedef struct rc_camera {
	double eye[3], at[3], up[3];
	double fovy_deg;
	int width, height;
	double znear, zfar;     /* w range of accepted hits; zfar 0 = unlimited */
	/* derived by rc_camera_init() */
	double rot[3][3];       /* rows: eye x, y, z axes in scene space (gluLookAt) */
	double focal;           /* pixels per unit of x_e / -z_e: H / 2 / tan(fovy / 2) */
} rc_camera;

/* Sets up a camera; returns 0, or -1 for eye == at, up parallel to the view
** direction, fovy outside (0, 180), a size < 1, or not 0 <= znear (< zfar). */
int rc_camera_init(rc_camera *c, const double eye[3], const double at[3],
                   const double up[3], double fovy_deg, int width, int height,
                   double znear, double zfar);

/* The camera of a pl_view, converted exactly from Q16.16. A view with znear = 0
** gets znear 1e-6 (the core chooses its own; keep geometry away from it), zfar 0
** stays unlimited. Returns rc_camera_init()'s result. */
int rc_camera_from_view(rc_camera *c, const pl_view *v);

/* Scene point p to eye space e. */
void rc_camera_to_eye(const rc_camera *c, const double p[3], double e[3]);
/* Scene direction to eye space (rotation only). */
void rc_camera_dir_to_eye(const rc_camera *c, const double d[3], double e[3]);

/* Projects scene point p: image point (*ix, *iy) in pixels (y down; pixel (x, y)'s
** sample is at (x + .5, y + .5)) and *w = -z_e. Returns 0, or -1 when w <= 0
** (then only *w is set). Any pointer may be NULL. */
int rc_camera_project(const rc_camera *c, const double p[3], double *ix, double *iy,
                      double *w);

/* The ray through image point (ix, iy): origin the eye, unit direction d (scene). */
void rc_camera_ray(const rc_camera *c, double ix, double iy, double d[3]);

/* OpenGL window depth (z_ndc + 1) / 2 in [0, 1] of a point at w = -z_e, for the
** clip planes n < f (what pl_depth is, divided by 2^32 - 1). */
double rc_window_depth(double n, double f, double w);
/* Its inverse: w for a window depth z in [0, 1]. */
double rc_window_depth_to_w(double n, double f, double z);

/* One primitive. Patches: v holds b[i][j] at v[i * 4 + j] (i along s, j along t,
** as in a .bpt file and pl_patch). */
typedef struct rc_prim {
	uint32_t id;            /* 1 + primitive index over all objects; never 0 */
	int kind;               /* RC_PATCH or RC_POLY */
	int nv;                 /* 16 for a patch, the corners of a polygon */
	double (*v)[3];
	double lo[3], hi[3];    /* bounds of the control points / corners */
	double size;            /* diagonal of those bounds (tolerances scale by it) */
	double fn[3];           /* polygons: unit face normal (Newell), else 0 */
} rc_prim;

typedef struct rc_scene {
	rc_prim *prim;
	int n, cap;
} rc_scene;

void rc_scene_init(rc_scene *s);
void rc_scene_free(rc_scene *s);
/* Adds a Bezier patch with the given id: b holds 48 doubles, control point
** b[i][j] (i along s, j along t) at b + (i * 4 + j) * 3, so a double [4][4][3]
** is passed as &b[0][0][0]. Returns 0 or -1 (no memory). */
int rc_scene_add_patch(rc_scene *s, uint32_t id, const double *b);
/* Adds a convex polygon of n >= 3 corners, v holding x, y, z of each (3n
** doubles); returns 0 or -1. */
int rc_scene_add_poly(rc_scene *s, uint32_t id, int n, const double *v);
/* Appends every primitive of a core scene, Q16.16 converted exactly to double,
** with the scene's ids (id_base + 1 + index: a mesh's faces, a patch set's
** patches). Returns 0 or -1 (no memory, or a malformed scene). */
int rc_scene_from_pl(rc_scene *s, const pl_scene *ps);

/* What a ray sees. */
typedef struct rc_hit {
	uint32_t id;            /* 0 = nothing */
	int kind;               /* RC_PATCH, RC_POLY or RC_NONE */
	int prim;               /* index into rc_scene.prim, -1 for a miss */
	double s, t;            /* patch parameters in [0, 1] (0 for polygons) */
	double n[3];            /* eye-space unit normal, n . (eye - p) >= 0 */
	double w;               /* -z_e of the hit */
	double dist;            /* distance from the eye (ray parameter) */
	double p[3];            /* hit point, scene space */
	int fallback;           /* 1: accepted at the subdivision limit, not by Newton */
} rc_hit;

/* Casts the ray o + lambda d (d unit; o is normally the camera's eye) through all
** primitives; the camera gives the near/far planes and eye space. Returns 1 for
** a hit, 0 for a miss (*h = id 0). */
int rc_cast_ray(const rc_scene *s, const rc_camera *c, const double o[3],
                const double d[3], rc_hit *h);
/* rc_cast_ray() for the eye ray through image point (ix, iy). */
int rc_cast(const rc_scene *s, const rc_camera *c, double ix, double iy, rc_hit *h);

/* Hit of one primitive only (tests). Returns 1 / 0 like rc_cast_ray(). */
int rc_cast_prim(const rc_scene *s, int prim, const rc_camera *c, const double o[3],
                 const double d[3], rc_hit *h);

typedef struct rc_image {
	int width, height;
	rc_hit *px;             /* row-major, row 0 at the top */
	long fallback;          /* hits accepted at the subdivision limit */
	long hits;              /* pixels with id != 0 */
} rc_image;

/* Renders every pixel of the camera (culling primitives by their projected
** control hulls and nearest depth). Allocates img->px; returns 0 or -1. */
int rc_render(const rc_scene *s, const rc_camera *c, rc_image *img);
void rc_image_free(rc_image *img);

/* away[y * W + x] = 1 when every pixel of the 3x3 neighbourhood (inside the
** image) has the same id as (x, y) in the exact id image, else 0. */
void rc_border_mask(const rc_image *img, unsigned char *away);

/* Patch evaluation (b: 48 doubles as for rc_scene_add_patch(), e.g.
** &prim->v[0][0]): point q, first derivatives qs, qt (each
** may be NULL). Derivatives come from control-point differences, so a collapsed
** row gives exactly zero. */
void rc_patch_eval(const double *b, double s, double t, double q[3], double qs[3],
                   double qt[3]);
/* Unit normal along dQ/ds x dQ/dt (scene space, not oriented), with the limit at
** collapsed edges and corners. Returns 0, or -1 if no direction was found. */
int rc_patch_normal(const double *b, double s, double t, double n[3]);

/* Angle between two vectors in degrees (0 for a zero vector). */
double rc_angle_deg(const double a[3], const double b[3]);

#endif
