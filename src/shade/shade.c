/* Pointwise shading, eq. 3.4 of Coviak 1981 (see include/patchline/shade.h). */
#include "../core.h"

int pl_shader_init(pl_shader *sh, const pl_lighting *l, const pl_camera *cam)
{
	unsigned i;
	int c;
	if (l->n > PL_MAX_LIGHTS || l->ambient < 0 || l->ambient > PL_Q30_ONE)
		return PL_ERR_ARG;
	sh->n = l->n;
	sh->ambient = l->ambient;
	for (i = 0; i < l->n; i++) {
		const pl_light *li = &l->light[i];
		sh->kind[i] = li->kind;
		if (li->kind == PL_LIGHT_DIR) {
			pl_nvec3 d;
			if (pl_vec3_unit(li->v, &d))
				return PL_ERR_ARG;
			sh->dir[i] = pl_camera_dir_to_eye(cam, d);
		} else if (li->kind == PL_LIGHT_POINT) {
			if (pl_camera_to_eye(cam, li->v, &sh->pos[i]))
				return PL_ERR_RANGE;
		} else {
			return PL_ERR_ARG;
		}
		if (li->s < 0 || li->s > 64 * PL_Q16_ONE)
			return PL_ERR_ARG;
		for (c = 0; c < 3; c++) {
			if (li->rgb[c] < 0 || li->rgb[c] > PL_Q30_ONE)
				return PL_ERR_ARG;
			sh->srgb[i][c] = (int32_t)(((int64_t)li->rgb[c] * li->s) >> 16);
		}
	}
	return 0;
}

void pl_lighting_default(pl_lighting *l, pl_vec3 dir)
{
	memset(l, 0, sizeof *l);
	l->n = 1;
	l->light[0].kind = PL_LIGHT_DIR;
	l->light[0].v = dir;
	l->light[0].rgb[0] = l->light[0].rgb[1] = l->light[0].rgb[2] = PL_Q30_ONE;
	l->light[0].s = PL_Q16_ONE;
	l->ambient = PL_Q30_ONE / 5;
}

static inline int32_t dot30(pl_nvec3 a, pl_nvec3 b)
{
	return (int32_t)pl_asr64((int64_t)a.x * b.x + (int64_t)a.y * b.y + (int64_t)a.z * b.z, 30);
}

void pl_shade_point(const pl_shader *sh, const pl_material *m, pl_nvec3 n, pl_nvec3 v,
                    pl_vec3 p, pl_c15 out[3])
{
	pl_shade_point_lit(sh, m, n, v, p, NULL, out);
}

pl_nvec3 pl_shade_view_dir(pl_vec3 e)
{
	pl_q30 u[3];
	if (pl_normalize_q30(-e.x, -e.y, -e.z, u))
		return (pl_nvec3){ 0, 0, PL_Q30_ONE };
	return (pl_nvec3){ u[0], u[1], u[2] };
}

void pl_shade_facing(const pl_shader *sh, const pl_material *m, pl_nvec3 n, pl_vec3 e, pl_c15 out[3])
{
	pl_nvec3 v = pl_shade_view_dir(e);
	if ((int64_t)n.x * v.x + (int64_t)n.y * v.y + (int64_t)n.z * v.z < 0)
		n = (pl_nvec3){ -n.x, -n.y, -n.z };
	pl_shade_point(sh, m, n, v, e, out);
}

void pl_shade_point_lit(const pl_shader *sh, const pl_material *m, pl_nvec3 n, pl_nvec3 v,
                        pl_vec3 p, const pl_q30 *light_vis, pl_c15 out[3])
{
	/* Sums in Q30 per channel: diffuse and specular weights per light, then
	** I = sum s*colour*(ks cos^n beta + r cos theta) + r d. */
	int64_t acc[3];
	unsigned i;
	int c;
	for (c = 0; c < 3; c++)
		acc[c] = ((int64_t)m->r[c] * sh->ambient) >> 30;
	for (i = 0; i < sh->n; i++) {
		pl_nvec3 l;
		int32_t cos_t, cos_b, spec = 0;
		if (sh->kind[i] == PL_LIGHT_DIR) {
			l = sh->dir[i];
		} else if (!PL_WITH_POINT_LIGHTS || pl_vec3_unit(pl_vec3_sub(sh->pos[i], p), &l)) {
			continue;
		}
		if (light_vis && light_vis[i] <= 0)
			continue;   /* in shadow: only the ambient term stays */
		cos_t = dot30(n, l);
		if (cos_t <= 0)
			continue;
		/* cos(beta) = R . V with R = 2 (N.L) N - L the reflected light ray */
		cos_b = (int32_t)(pl_asr64(2 * (int64_t)cos_t * dot30(n, v), 30) - dot30(l, v));
		if (cos_b > 0 && m->ks > 0) {
			if (cos_b > PL_Q30_ONE)
				cos_b = PL_Q30_ONE;
			spec = (int32_t)(((int64_t)m->ks * pl_q30_pow(cos_b, m->n)) >> 30);
		}
		for (c = 0; c < 3; c++) {
			int64_t w = spec + (((int64_t)m->r[c] * cos_t) >> 30);
			if (light_vis && light_vis[i] < PL_Q30_ONE)
				w = (w * light_vis[i]) >> 30;   /* w >= 0 */
			acc[c] += (w * sh->srgb[i][c]) >> 30;
		}
	}
	for (c = 0; c < 3; c++) {
		int64_t q = acc[c] >> 15;  /* Q30 -> Q15 */
		out[c] = (pl_c15)(q < 0 ? 0 : q > PL_C_ONE ? PL_C_ONE : q);
	}
}
