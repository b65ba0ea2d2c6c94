/* Dicing patches into grids, and mesh normals. */
#include "vis.h"

static int vec_less(pl_vec3 a, pl_vec3 b)
{
	if (a.x != b.x) return a.x < b.x;
	if (a.y != b.y) return a.y < b.y;
	return a.z < b.z;
}

/* Point k of n on the cubic row b, evaluated in the direction its end points
** fix (so the patch on the other side of the border gets the same bits). */
static pl_vec3 border_point(const pl_vec3 b[4], uint32_t k, uint32_t n)
{
	pl_vec3 r[4], out;
	if (k == 0)
		return b[0];
	if (k == n)
		return b[3];
	if (vec_less(b[3], b[0])) {
		r[0] = b[3]; r[1] = b[2]; r[2] = b[1]; r[3] = b[0];
		pl_cubic_eval(r, pl_dice_param(n - k, n), 0, &out);
	} else {
		pl_cubic_eval(b, pl_dice_param(k, n), 0, &out);
	}
	return out;
}

void pl_dice_point(const pl_patch *p, uint32_t n, uint32_t i, uint32_t j, pl_vec3 *pos,
                   pl_nvec3 *nrm, pl_q30 st[2])
{
	pl_patch_point pt;
	pl_vec3 row[4];
	int k;
	st[0] = pl_dice_param(i, n);
	st[1] = pl_dice_param(j, n);
	pl_patch_eval(p, st[0], st[1], 2, &pt);
	if (pl_patch_point_normal(&pt, nrm))
		*nrm = (pl_nvec3){ 0, 0, PL_Q30_ONE };
	if (j == 0 || j == n) {           /* border t = 0 or 1: row along s */
		for (k = 0; k < 4; k++)
			row[k] = p->b[k][j ? 3 : 0];
		*pos = border_point(row, i, n);
	} else if (i == 0 || i == n) {    /* border s = 0 or 1: row along t */
		for (k = 0; k < 4; k++)
			row[k] = p->b[i ? 3 : 0][k];
		*pos = border_point(row, j, n);
	} else {
		*pos = pt.d[0][0];
	}
}

int pl_mesh_face_normal(const pl_mesh *m, uint32_t f, pl_nvec3 *n)
{
	uint32_t a = m->face_start[f], b = m->face_start[f + 1], k;
	int64_t s[3] = { 0, 0, 0 };
	pl_vec3 o = m->pos[m->vidx[a]];
	pl_q30 u[3];
	/* Newell: sum of cross products of consecutive corners relative to the first */
	for (k = a + 1; k + 1 < b; k++) {
		int64_t c[3];
		pl_vec3_cross64(pl_vec3_sub(m->pos[m->vidx[k]], o), pl_vec3_sub(m->pos[m->vidx[k + 1]], o), c);
		s[0] += pl_asr64(c[0], 4);
		s[1] += pl_asr64(c[1], 4);
		s[2] += pl_asr64(c[2], 4);
	}
	if (pl_normalize64_q30(s[0], s[1], s[2], u)) {
		*n = (pl_nvec3){ 0, 0, PL_Q30_ONE };
		return -1;
	}
	*n = (pl_nvec3){ u[0], u[1], u[2] };
	return 0;
}

/* pl_nvec3_dot() inline: unit vectors' products are below 2^60, so their sum
** fits in 64 bits and one rounding gives the same value. */
static inline pl_q30 unit_dot(pl_nvec3 a, pl_nvec3 b)
{
	return pl_sat32(pl_rshr64((int64_t)a.x * b.x + (int64_t)a.y * b.y + (int64_t)a.z * b.z, 30), NULL);
}

int pl_mesh_corner_normals(const pl_mesh *m, pl_q30 crease_cos, pl_arena *a, pl_nvec3 **out)
{
	uint32_t nc = m->face_start[m->nface], f, k, v;
	pl_nvec3 *cn = pl_arena_array(a, nc, sizeof *cn);
	size_t mark = pl_arena_mark(a);    /* the rest is scratch */
	pl_nvec3 *fn = pl_arena_array(a, m->nface, sizeof *fn);
	uint32_t *start = pl_arena_array(a, (size_t)m->npos + 1, sizeof *start);
	uint32_t *faces = pl_arena_array(a, nc, sizeof *faces);
	if (!fn || !start || !faces || !cn)
		return PL_ERR_NOMEM;
	for (f = 0; f < m->nface; f++)
		pl_mesh_face_normal(m, f, &fn[f]);
	/* vertex -> incident faces, compressed rows */
	memset(start, 0, ((size_t)m->npos + 1) * sizeof *start);
	for (k = 0; k < nc; k++)
		start[m->vidx[k] + 1]++;
	for (v = 0; v < m->npos; v++)
		start[v + 1] += start[v];
	for (f = 0; f < m->nface; f++)
		for (k = m->face_start[f]; k < m->face_start[f + 1]; k++)
			faces[start[m->vidx[k]]++] = f;
	for (v = m->npos; v > 0; v--)
		start[v] = start[v - 1];
	start[0] = 0;
	for (f = 0; f < m->nface; f++) {
		for (k = m->face_start[f]; k < m->face_start[f + 1]; k++) {
			uint32_t vi = m->vidx[k], q;
			int64_t s[3] = { 0, 0, 0 };
			pl_q30 u[3];
			for (q = start[vi]; q < start[vi + 1]; q++) {
				pl_nvec3 g = fn[faces[q]];
				if (faces[q] != f && unit_dot(fn[f], g) < crease_cos)
					continue;
				s[0] += g.x;
				s[1] += g.y;
				s[2] += g.z;
			}
			if (pl_normalize64_q30(s[0], s[1], s[2], u))
				cn[k] = fn[f];
			else
				cn[k] = (pl_nvec3){ u[0], u[1], u[2] };
		}
	}
	pl_arena_release(a, mark);
	*out = cn;
	return 0;
}
