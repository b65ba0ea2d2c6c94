/* Scene queries and validation (include/patchline/scene.h). */
#include "../core.h"

/* Coordinates a scene may hold: twice the working radius leaves room for the
** camera and for sums of a few coordinates in Q16.16 without overflow. */
#define COORD_LIMIT ((pl_q16)(2 * PL_WORKING_RADIUS * PL_Q16_ONE))

static uint32_t object_prims(const pl_object *o)
{
	if (o->mesh)
		return o->mesh->nface;
	if (o->patches)
		return o->patches->n;
	return 0;
}

uint32_t pl_scene_prims(const pl_scene *s)
{
	uint32_t i, n = 0;
	for (i = 0; i < s->nobj; i++)
		n += object_prims(&s->obj[i]);
	return n;
}

static int coord_ok(pl_vec3 p)
{
	return p.x > -COORD_LIMIT && p.x < COORD_LIMIT && p.y > -COORD_LIMIT &&
	       p.y < COORD_LIMIT && p.z > -COORD_LIMIT && p.z < COORD_LIMIT;
}

static int unit_ok(pl_nvec3 n)
{
	/* a unit normal: length within 1% of one */
	int64_t l2 = ((int64_t)n.x * n.x + (int64_t)n.y * n.y + (int64_t)n.z * n.z) >> 30;
	return l2 > PL_Q30_ONE - PL_Q30_ONE / 50 && l2 < PL_Q30_ONE + PL_Q30_ONE / 50;
}

static int check_mesh(const pl_mesh *m, uint32_t nmat)
{
	uint32_t f, i;
	if (!m->pos || !m->face_start || !m->vidx || (m->nidx && !m->nrm))
		return PL_ERR_ARG;
	for (i = 0; i < m->npos; i++)
		if (!coord_ok(m->pos[i]))
			return PL_ERR_RANGE;
	for (i = 0; m->nrm && i < m->nnrm; i++)
		if (!unit_ok(m->nrm[i]))
			return PL_ERR_ARG;
	if (m->face_start[0] != 0)
		return PL_ERR_ARG;
	for (f = 0; f < m->nface; f++) {
		uint32_t a = m->face_start[f], b = m->face_start[f + 1];
		if (b < a || b - a < 3)
			return PL_ERR_GEOM;
		if (b - a > PL_MAX_POLY_VERTS - 6)
			return PL_ERR_ARG;
		for (i = a; i < b; i++) {
			if (m->vidx[i] >= m->npos)
				return PL_ERR_ARG;
			if (m->nidx && m->nidx[i] >= m->nnrm)
				return PL_ERR_ARG;
		}
		if (m->face_mat && m->face_mat[f] >= nmat)
			return PL_ERR_ARG;
	}
	if (m->mat >= nmat)
		return PL_ERR_ARG;
	return 0;
}

static int check_patches(const pl_patchset *ps, uint32_t nmat)
{
	uint32_t k;
	int i, j;
	if (!ps->patch && ps->n)
		return PL_ERR_ARG;
	for (k = 0; k < ps->n; k++) {
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++)
				if (!coord_ok(ps->patch[k].b[i][j]))
					return PL_ERR_RANGE;
		if (ps->patch_mat && ps->patch_mat[k] >= nmat)
			return PL_ERR_ARG;
	}
	return ps->mat < nmat ? 0 : PL_ERR_ARG;
}

int pl_scene_check(const pl_scene *s)
{
	uint32_t i, next = 0;
	int err;
	if (!s || (!s->obj && s->nobj) || !s->mat || s->nmat < 1)
		return PL_ERR_ARG;
	for (i = 0; i < s->nobj; i++) {
		const pl_object *o = &s->obj[i];
		if (!o->mesh == !o->patches)
			return PL_ERR_ARG;
		if (o->id_base != next)
			return PL_ERR_ARG;
		err = o->mesh ? check_mesh(o->mesh, s->nmat) : check_patches(o->patches, s->nmat);
		if (err)
			return err;
		next += object_prims(o);
		if (next > PL_MAX_PRIMS)
			return PL_ERR_RANGE;
	}
	for (i = 0; i < s->nmat; i++) {
		const pl_material *m = &s->mat[i];
		if (m->r[0] < 0 || m->r[1] < 0 || m->r[2] < 0 || m->r[0] > PL_Q30_ONE ||
		    m->r[1] > PL_Q30_ONE || m->r[2] > PL_Q30_ONE || m->ks < 0 ||
		    m->ks > PL_Q30_ONE || m->transmit < 0 || m->transmit > PL_Q30_ONE ||
		    m->reflect < 0 || m->reflect > PL_Q30_ONE)
			return PL_ERR_ARG;
	}
	return 0;
}

static void grow(pl_vec3 *lo, pl_vec3 *hi, pl_vec3 p)
{
	if (p.x < lo->x) lo->x = p.x;
	if (p.y < lo->y) lo->y = p.y;
	if (p.z < lo->z) lo->z = p.z;
	if (p.x > hi->x) hi->x = p.x;
	if (p.y > hi->y) hi->y = p.y;
	if (p.z > hi->z) hi->z = p.z;
}

void pl_scene_bounds(const pl_scene *s, pl_vec3 *lo, pl_vec3 *hi)
{
	uint32_t i, k;
	int a, b, any = 0;
	*lo = pl_vec3_make(PL_Q16_MAX, PL_Q16_MAX, PL_Q16_MAX);
	*hi = pl_vec3_make(PL_Q16_MIN, PL_Q16_MIN, PL_Q16_MIN);
	for (i = 0; i < s->nobj; i++) {
		const pl_object *o = &s->obj[i];
		if (o->mesh) {
			for (k = 0; k < o->mesh->npos; k++, any = 1)
				grow(lo, hi, o->mesh->pos[k]);
		} else {
			for (k = 0; k < o->patches->n; k++, any = 1)
				for (a = 0; a < 4; a++)
					for (b = 0; b < 4; b++)
						grow(lo, hi, o->patches->patch[k].b[a][b]);
		}
	}
	if (!any)
		*lo = *hi = pl_vec3_make(0, 0, 0);
}

const pl_material *pl_scene_material(const pl_scene *s, uint32_t id)
{
	uint32_t i;
	for (i = 0; id && i < s->nobj; i++) {
		const pl_object *o = &s->obj[i];
		uint32_t k = id - 1 - o->id_base;
		if (id - 1 < o->id_base || k >= object_prims(o))
			continue;
		if (o->mesh)
			return &s->mat[o->mesh->face_mat ? o->mesh->face_mat[k] : o->mesh->mat];
		return &s->mat[o->patches->patch_mat ? o->patches->patch_mat[k] : o->patches->mat];
	}
	return &s->mat[0];
}

void pl_material_default(pl_material *m)
{
	m->r[0] = m->r[1] = m->r[2] = PL_Q30_ONE / 10 * 8;
	m->ks = PL_Q30_ONE / 10 * 3;
	m->n = 20;
	m->transmit = 0;
	m->reflect = 0;
	m->ior = PL_Q16_ONE;
}
