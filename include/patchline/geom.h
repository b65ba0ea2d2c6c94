/* Vectors, 4x4 matrices, the camera and polygon clipping.
**
** Working space: the scene's world coordinates brought into the fixed-point range
** on load (see scene.h); all geometry in the core is in working units, Q16.16.
** Eye space follows OpenGL: x right, y up, the eye at the origin looking down -z.
** Image space: x right, y DOWN, in pixels; row 0 is the top of the image. Pixel
** (x, y) is the sample at window point (x + 0.5, H - y - 0.5), i.e. at image point
** (x + 0.5, y + 0.5).
*/
#ifndef PATCHLINE_GEOM_H
#define PATCHLINE_GEOM_H

#include <stdint.h>
#include "fixed.h"
#include "config.h"

typedef struct pl_vec3 { pl_q16 x, y, z; } pl_vec3;   /* point or vector, Q16.16 */
typedef struct pl_nvec3 { pl_q30 x, y, z; } pl_nvec3; /* direction, Q2.30 (unit: |n| = 1) */

/* 4x4 matrix in Q16.16, m[row][col], acting on column vectors (p' = M p) as
** OpenGL's documentation writes them. */
typedef struct pl_mat4 { pl_q16 m[4][4]; } pl_mat4;

void pl_mat4_identity(pl_mat4 *m);
/* r = a * b, each entry rounded to nearest and saturated; returns 0 or PL_ERR_RANGE. */
int pl_mat4_mul(pl_mat4 *r, const pl_mat4 *a, const pl_mat4 *b);
/* (x, y, z, w) = m * (p, 1), Q16.16, saturating; returns 0 or PL_ERR_RANGE. */
int pl_mat4_apply(const pl_mat4 *m, pl_vec3 p, pl_q16 out[4]);
/* The matrices of gluLookAt(eye, at, up) and gluPerspective(fovy, aspect, n, f),
** entry for entry (fovy in Q16 degrees, aspect Q16). Return 0 or PL_ERR_GEOM for
** eye == at, up parallel to the view direction, fovy outside (0, 180),
** aspect <= 0, or not 0 < n < f.
** The side vector is normalised before u = s x f, as in the SGI/Mesa GLU source
** (the man page omits that). "Parallel" means the sine of the angle between up
** and the view direction is below 2^-20. Entries that do not fit Q16.16 (the
** translation of a far eye, the projection of a very narrow view or near ~ far)
** saturate and give PL_ERR_RANGE. */
int pl_mat4_look_at(pl_mat4 *m, pl_vec3 eye, pl_vec3 at, pl_vec3 up);
int pl_mat4_perspective(pl_mat4 *m, pl_q16 fovy_deg, pl_q16 aspect, pl_q16 znear, pl_q16 zfar);

/* The rotation of gluLookAt in Q2.30: rows s (eye x), u (eye y), -f (eye z), each
** unit to 2 LSB and orthogonal to a few LSB. at - eye is used exactly (in 64
** bits) when its components are below 2^30, and the side vector is the exact
** integer cross product (at - eye) x up then, so it stays accurate however close
** up is to the view direction. Returns 0 or PL_ERR_GEOM (as pl_mat4_look_at). */
int pl_mat3_look_at(pl_q30 rot[3][3], pl_vec3 eye, pl_vec3 at, pl_vec3 up);

/* Window depth: 0 at the near plane, 2^32-1 at the far plane, the OpenGL
** (z_ndc + 1) / 2 = f / (f - n) * (1 - n / w) scaled to 32 bits. Affine in image
** space over a plane, so it interpolates linearly along a scan line. Smaller is
** nearer. See pl_camera_depth() for the exact integer formula. */
typedef uint32_t pl_depth;
#define PL_DEPTH_FAR UINT32_MAX

/* The camera: gluLookAt + gluPerspective + viewport, kept in the form the
** rasterisers use (a Q2.30 rotation for precision, the focal length in pixels). */
typedef struct pl_camera {
	int32_t width, height;   /* image size in pixels */
	pl_q30 rot[3][3];        /* rows: eye x, y, z axes in working space */
	pl_vec3 eye;             /* eye position, working space */
	pl_q16 znear, zfar;      /* clip distances in working units, 0 < near < far */
	pl_q16 focal;            /* pixels per unit of x_e / -z_e: H / 2 / tan(fovy / 2) */
	pl_q16 cx, cy;           /* image point of the view axis: (W / 2, H / 2) */
	int64_t depth_a, depth_b; /* depth = depth_a - depth_b / w, see pl_camera_depth() */
} pl_camera;
/* Conventions (the contract the tests check): image x = cx + focal * x_e / w,
** image y = cy - focal * y_e / w, w = -z_e; the point `at` lands on (W/2, H/2),
** a point on the top plane of the frustum on image y = 0, the bottom one on
** y = H, left and right on x = 0 and x = W (the aspect is W / H). */

/* Sets up the camera. fovy in Q16 degrees, width/height in [1, PL_MAX_*] (and
** below 2 * PL_GUARD_PIXELS), znear/zfar in working units. Rotation as
** pl_mat3_look_at(); focal rounded to Q16.16 from the Q32.32 cotangent; depth_a,
** depth_b as in pl_camera_depth(). Returns 0, PL_ERR_ARG (NULL c, size), PL_ERR_GEOM
** (eye == at, up zero or parallel to at - eye (sine of the angle < 2^-20), fovy
** outside (0, 180), not 0 < near < far), or PL_ERR_RANGE when the focal length
** (H/2 cot(fovy/2)) does not fit Q16.16 or is below 2^-16, or when
** n f / (f - n) >= 32768 (near too close to far for the depth mapping). *c is
** written only on success. */
int pl_camera_init(pl_camera *c, pl_vec3 eye, pl_vec3 at, pl_vec3 up, pl_q16 fovy_deg,
                   int32_t width, int32_t height, pl_q16 znear, pl_q16 zfar);

/* Working space point to eye space: rot (p - eye), p - eye exact in 64 bits,
** each component rounded to nearest once (exact), saturating; returns 0 or
** PL_ERR_RANGE (saturated). */
int pl_camera_to_eye(const pl_camera *c, pl_vec3 p, pl_vec3 *e);

/* Working space direction to eye space (rotation only), Q2.30 in and out, each
** component rounded to nearest once, saturating. */
pl_nvec3 pl_camera_dir_to_eye(const pl_camera *c, pl_nvec3 d);

/* Eye-space point to image space: *ix, *iy in Q16.16 pixels (image y down) and its
** window depth: ix = cx + round(focal x_e / w), iy = cy - round(focal y_e / w),
** w = -z_e (each quotient rounded once, exactly). Returns 0, or PL_ERR_RANGE when
** the point is in front of the near plane (w < znear; the outputs are then
** (cx, cy) and depth 0) or its image coordinates fall outside
** [-PL_GUARD_PIXELS, PL_GUARD_PIXELS] (they are then clamped to it). Points
** beyond the far plane project with depth PL_DEPTH_FAR. Every vertex pl_clip_polygon()
** returns projects without error. */
int pl_camera_project(const pl_camera *c, pl_vec3 e, pl_q16 *ix, pl_q16 *iy, pl_depth *d);

/* Window depth of an eye-space point at distance w = -z_e (Q16.16): with n, f and
** w the raw Q16.16 integers,
**   depth_a = round((2^32 - 1) f / (f - n)),  depth_b = round((2^32 - 1) f n / (f - n)),
**   depth(w) = depth_a - round(depth_b / w)   clamped to [0, 2^32 - 1],
** and exactly 0 for w <= n, 2^32 - 1 for w >= f. Non-decreasing in w (exactly,
** as the rounded quotient is), within 1 of the real (2^32 - 1) f/(f-n) (1 - n/w),
** and affine in image space over a plane up to that rounding. */
pl_depth pl_camera_depth(const pl_camera *c, pl_q16 w);

/* Inverse of pl_camera_depth(): w = round(depth_b / (depth_a - d)) (Q16.16,
** saturating), exactly near for d = 0 and far for d = 2^32 - 1. Non-decreasing
** in d. The depth's own quantisation limits how well it recovers w: one depth
** unit is w^2 / (n f / (f - n)) / 2^32 working units. */
pl_q16 pl_camera_depth_to_w(const pl_camera *c, pl_depth d);

/* Eye-space point seen at image point (ix, iy) (Q16.16 pixels) with depth d:
** w = pl_camera_depth_to_w(d), x_e = (ix - cx) w / focal, y_e = -(iy - cy) w /
** focal, z_e = -w (rounded, saturating). Inverts pl_camera_project(). */
pl_vec3 pl_camera_unproject(const pl_camera *c, pl_q16 ix, pl_q16 iy, pl_depth d);

/* Image coordinates stay inside +-PL_GUARD_PIXELS (clipping keeps them there). */
#define PL_GUARD_PIXELS 16384

/* A polygon vertex being clipped: eye-space position and up to PL_CLIP_ATTRS
** attributes interpolated linearly along clipped edges. */
#ifndef PL_CLIP_ATTRS
#define PL_CLIP_ATTRS 8
#endif
typedef struct pl_clip_vert {
	pl_vec3 e;                    /* eye space, Q16.16 */
	int32_t a[PL_CLIP_ATTRS];     /* attributes in any fixed format */
} pl_clip_vert;

/* Clips the convex polygon in[0..n) against the view frustum widened by the guard
** band (near plane exact; sides at the guard band so projected coordinates stay in
** range; far plane exact). nattr attributes are interpolated. out must hold
** PL_MAX_POLY_VERTS vertices. Returns the number of output vertices (0 when
** nothing is left, or when n > PL_MAX_POLY_VERTS - 6).
**
** Sutherland-Hodgman in eye space against, in this order, w >= n, w <= f,
** focal x >= -(G + cx) w, focal x <= (G - cx) w, focal y <= (G + cy) w,
** focal y >= -(G - cy) w (w = -z_e, G = PL_GUARD_PIXELS in Q16.16), each tested
** exactly in 64 bits. An edge crossing a plane is cut at t = d_in / (d_in - d_out)
** (Q1.31, exactly rounded, no division by zero), always from its inside vertex,
** so an edge shared by two polygons is cut at the same point in both; vertices
** on the near / far planes get z = -n / -f exactly; positions and attributes are
** interpolated linearly in eye space and rounded. Output vertices are then nudged
** by at most a few LSB where rounding left them outside a plane, so every one of
** them passes pl_camera_project(). Also 0 for n < 3 or nattr outside
** [0, PL_CLIP_ATTRS]. Input entirely inside: copied unchanged. */
int pl_clip_polygon(const pl_camera *c, const pl_clip_vert *in, int n, int nattr,
                    pl_clip_vert *out);

/* Vector helpers (Q16.16 unless stated; rounding to nearest, saturating). */
static inline pl_vec3 pl_vec3_make(pl_q16 x, pl_q16 y, pl_q16 z)
{
	pl_vec3 v; v.x = x; v.y = y; v.z = z; return v;
}
pl_vec3 pl_vec3_sub(pl_vec3 a, pl_vec3 b);
pl_vec3 pl_vec3_add(pl_vec3 a, pl_vec3 b);
/* a . b in Q32.32, exact in 64 bits (saturating only when |a . b| >= 2^63, which
** needs components near +-32768). */
int64_t pl_vec3_dot64(pl_vec3 a, pl_vec3 b);
/* a x b, each component exact in 64 bits (Q32.32) for any input. */
void pl_vec3_cross64(pl_vec3 a, pl_vec3 b, int64_t out[3]);
/* Unit vector along v (Q2.30, pl_normalize_q30); returns 0 or -1 for the zero
** vector (then *u = 0). */
int pl_vec3_unit(pl_vec3 v, pl_nvec3 *u);
/* n . m for Q2.30 vectors, Q2.30 result (rounded exactly, saturating). */
pl_q30 pl_nvec3_dot(pl_nvec3 a, pl_nvec3 b);

#endif
