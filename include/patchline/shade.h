/* Shading (Coviak 1981, ch. 3.1): the pointwise intensity functions, per colour
** channel, summed over the lights:
**   I = sum_lights s * colour * [ P(theta) cos(beta)^n + r cos(theta) ] + r d
** (eq. 3.4, which contains 3.1 I = r d, 3.2 r cos(theta) s and 3.3 P cos(beta)^n):
** theta between the surface normal and the direction to the light, beta between
** the reflected light ray and the direction to the viewer, r the material's
** reflectance, d the ambient (diffuse) illumination, s a light's intensity.
** Colours are Q15: 0 .. PL_C_ONE (32768 = 1.0); results saturate at 1.0.
*/
#ifndef PATCHLINE_SHADE_H
#define PATCHLINE_SHADE_H

#include <stdint.h>
#include "geom.h"
#include "scene.h"

#define PL_C_ONE 32768
typedef uint16_t pl_c15;           /* one colour channel, 0 .. PL_C_ONE */

typedef enum pl_shading {
	PL_SHADE_DEFAULT = 0,  /* exact for patches, gouraud for polygons */
	PL_SHADE_FLAT,         /* one intensity per face, from the face normal */
	PL_SHADE_GOURAUD,      /* intensities at vertices, interpolated (eq. 3.5, 3.6) */
	PL_SHADE_PHONG,        /* normals interpolated, renormalised per pixel */
	PL_SHADE_EXACT         /* the surface normal at each pixel's (s, t) */
} pl_shading;

enum { PL_LIGHT_DIR = 0, PL_LIGHT_POINT = 1 };

typedef struct pl_light {
	int kind;              /* PL_LIGHT_DIR or PL_LIGHT_POINT */
	pl_vec3 v;             /* DIR: direction towards the light (any length);
	                          POINT: position; working space */
	pl_q30 rgb[3];         /* colour, [0, 1] per channel */
	pl_q16 s;              /* intensity s */
} pl_light;

typedef struct pl_lighting {
	pl_light light[PL_MAX_LIGHTS];
	unsigned n;
	pl_q30 ambient;        /* d, [0, 1] */
} pl_lighting;

/* Lights prepared for one frame, in eye space. */
typedef struct pl_shader {
	unsigned n;
	int kind[PL_MAX_LIGHTS];
	pl_nvec3 dir[PL_MAX_LIGHTS];   /* DIR: unit direction towards the light, eye space */
	pl_vec3 pos[PL_MAX_LIGHTS];    /* POINT: eye-space position */
	int32_t srgb[PL_MAX_LIGHTS][3];/* s * colour, Q2.30 scaled (may exceed 1) */
	pl_q30 ambient;
} pl_shader;

/* Transforms the lights into eye space. Returns 0 or PL_ERR_ARG (too many lights,
** a zero direction) / PL_ERR_RANGE. */
int pl_shader_init(pl_shader *sh, const pl_lighting *l, const pl_camera *cam);

/* Intensity at eye-space point p with unit normal n and unit direction v towards
** the viewer (both eye space; n already turned so that n . v >= 0), for material
** m; out in Q15 per channel, saturated. p is used only by point lights. */
void pl_shade_point(const pl_shader *sh, const pl_material *m, pl_nvec3 n, pl_nvec3 v,
                    pl_vec3 p, pl_c15 out[3]);

/* The unit direction from eye-space point e towards the eye ((0, 0, 1) at the
** eye itself). */
pl_nvec3 pl_shade_view_dir(pl_vec3 e);

/* pl_shade_point() at eye-space point e, seen from the eye, with n turned to
** face the viewer (the polygon methods' colour at a vertex or a pixel). */
void pl_shade_facing(const pl_shader *sh, const pl_material *m, pl_nvec3 n, pl_vec3 e, pl_c15 out[3]);

/* pl_shade_point() with a visibility per light (shadows, Coviak 1981, 3.2.2):
** light i's diffuse and specular terms are scaled by light_vis[i] (Q2.30 in
** [0, 1]; 0 = in shadow, 1 = lit, fractions from filtering), the ambient term
** r d is kept. light_vis NULL (or all 1) gives pl_shade_point()'s bits. */
void pl_shade_point_lit(const pl_shader *sh, const pl_material *m, pl_nvec3 n, pl_nvec3 v,
                        pl_vec3 p, const pl_q30 *light_vis, pl_c15 out[3]);

/* Sets up the lighting used when the caller gives none: one directional light
** from working-space direction `dir` (white, s = 1) and ambient 0.2. */
void pl_lighting_default(pl_lighting *l, pl_vec3 dir);

#endif
