/* Scenes: polygon meshes and patch sets with materials, in working space.
**
** All scene data is read-only to the core and may live in flash. The caller owns
** it; nothing here is copied into the arena unless a method needs a per-frame
** table (see each method's arena figure).
**
** Working space: a loader brings world coordinates into the fixed-point range by
** translating the bounding-box centre to the origin and scaling by a power of two
** so the largest half-extent is at most PL_WORKING_RADIUS (the same transform must
** then be applied to the camera and the lights; ports/file does this).
**
** Primitive ids: 1 + the index of a primitive over all objects in order (a mesh's
** faces, a patch set's patches), 0 = background. At most PL_MAX_PRIMS primitives.
*/
#ifndef PATCHLINE_SCENE_H
#define PATCHLINE_SCENE_H

#include <stdint.h>
#include "geom.h"
#include "patch.h"

#define PL_WORKING_RADIUS 8      /* working units (Q16.16 keeps 4096x headroom) */
#define PL_MAX_PRIMS 65535

/* A surface's optical properties (thesis eq. 3.4, per colour channel). */
typedef struct pl_material {
	pl_q30 r[3];        /* diffuse reflectance per channel, [0, 1] */
	pl_q30 ks;          /* specular reflectance P(theta), taken constant, [0, 1] */
	uint16_t n;         /* specular exponent n of cos(beta)^n */
	pl_q30 transmit;    /* transmission coefficient, 0 = opaque, [0, 1] */
	pl_q30 reflect;     /* mirror reflection coefficient (ray tracing), [0, 1] */
	pl_q16 ior;         /* index of refraction (ray tracing), >= 1 */
} pl_material;

/* An indexed mesh of convex polygons (vertex order either way: normals are
** oriented towards the viewer when shading). */
typedef struct pl_mesh {
	const pl_vec3 *pos;            /* vertex positions */
	uint32_t npos;
	const pl_nvec3 *nrm;           /* optional vertex normals (unit), or NULL */
	uint32_t nnrm;
	const uint32_t *face_start;    /* nface + 1 offsets into vidx / nidx */
	const uint32_t *vidx;          /* position index per face corner */
	const uint32_t *nidx;          /* normal index per face corner, or NULL */
	const uint16_t *face_mat;      /* material per face, or NULL for material `mat` */
	uint16_t mat;
	uint32_t nface;
} pl_mesh;

/* A set of Bezier patches. */
typedef struct pl_patchset {
	const pl_patch *patch;
	uint32_t n;
	const uint16_t *patch_mat;     /* material per patch, or NULL for `mat` */
	uint16_t mat;
} pl_patchset;

/* One object: exactly one of mesh / patches is non-NULL. */
typedef struct pl_object {
	const pl_mesh *mesh;
	const pl_patchset *patches;
	uint32_t id_base;              /* ids of this object are id_base + 1 + index */
} pl_object;

typedef struct pl_scene {
	const pl_object *obj;
	uint32_t nobj;
	const pl_material *mat;
	uint32_t nmat;                 /* at least 1 */
	pl_vec3 lo, hi;                /* bounds of all geometry, working space */
} pl_scene;

/* Checks a scene a caller built: indices in range, faces of >= 3 corners,
** materials present, ids consecutive and <= PL_MAX_PRIMS, coordinates inside
** +-2 * PL_WORKING_RADIUS ... Returns 0 or PL_ERR_ARG / PL_ERR_RANGE / PL_ERR_GEOM. */
int pl_scene_check(const pl_scene *s);

/* Computes s->lo/hi from the geometry (patches by their control hulls). */
void pl_scene_bounds(const pl_scene *s, pl_vec3 *lo, pl_vec3 *hi);

/* Total primitive count. */
uint32_t pl_scene_prims(const pl_scene *s);

/* The material of primitive `id` (1-based); material 0 for an unknown id. */
const pl_material *pl_scene_material(const pl_scene *s, uint32_t id);

/* A default material: 0.8 grey, ks 0.3, n 20, opaque. */
void pl_material_default(pl_material *m);

#endif
