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

#endif
