/* Williams shadows (Coviak 1981, 3.2.2; Williams 1978): "Two complete views of
** the scene are constructed ... The first of the views is constructed from the
** point of view of the light source. The shading values do not need to be
** calculated ... As each visible point in the second view is generated, it is
** transformed into the space of the first view ... If the point is not visible
** from the light source, it is in a shadow".
**
** The light views: one depth view per light (pl_zbuffer_depth(), the z-buffer's
** rasteriser writing depths only, patches diced as the method dices them),
** opts->shadow_w x shadow_h texels (512 x 512 by default), kept in the arena for
** the frame:
**   - a directional light gets an orthographic view along the light, centred on
**     the scene's bounding sphere (centre C, radius R): the view box is the
**     sphere's, so nothing is clipped and one texel is 2R / min(W, H) wide;
**   - a point light gets a perspective view from the light towards C whose cone
**     just holds the sphere (focal = min(W, H) / 2 * sqrt(d^2 - R^2) / R), near
**     and far planes around it. A point light inside (or within 5 % of) the
**     sphere cannot see the scene in one view: it gets a cube of six views
**     along +-x, +-y, +-z of working space, each W x H (so six times the
**     memory), a little wider than 90 degrees (focal = min(W, H) / 2 minus the
**     filter's half width and 2 texels), and a point is looked up in the view
**     of its largest component from the light: it projects at least N / 2 + 2
**     texels inside that view, so the filter never reads past its edge.
** The visible point of a pixel (pl_camera_unproject() of its centre and depth,
** done by the pipeline) goes into the light's view by one fixed rotation and
** translation (eye space -> light view, composed at init), and is shadowed for
** that light when it lies more than a bias behind the depth the view holds at
** its texel. With opts->pcf = N > 1 the N x N texels nearest to it are tested
** and the light's visibility is the fraction that passes (percentage-closer
** filtering, Reeves et al. 1987): soft edges N texels wide.
**
** The bias (working units along the light's view axis): opts->shadow_bias when
** given; else automatic, slope-scaled: one texel's footprint at the point times
** (1 + (N / 2 + 1) tan(theta)) for the angle theta between the normal and the
** light (tan clamped at 16). The map holds the diced surface at texel centres,
** the point is up to N / 2 + 1/2 texels away from them along a surface whose
** depth changes by tan(theta) per unit across the view. Points facing away from
** a light (n . l <= 0) get visibility 0 for it without a lookup: eq. 3.4 has no
** terms for them anyway.
**
** Cost: one light view per light per frame (rasterising the scene once more), 4
** bytes a texel per light, and per shaded pixel and light one 3x3 transform, one
** division (perspective) and N^2 texel reads.
*/
#include "vis.h"

#define CUBE 6

typedef struct lview {
	int active;              /* 0: the light always lit (no view) */
	int nview;               /* 1, or CUBE: views along +x, -x, +y, -y, +z, -z */
	pl_depthview dv[CUBE];
	pl_q30 m[CUBE][3][3];    /* frame eye space -> light view: q = m e + t */
	pl_vec3 t[CUBE];
	int64_t off[3];          /* cube: eye - light, working space */
} lview;

typedef struct williams {
	lview lv[PL_MAX_LIGHTS];
	unsigned n;
	pl_q16 bias;             /* 0: automatic */
	int32_t pcf;             /* N of the N x N filter, >= 1 */
} williams;

static void map_size(const pl_frame *fr, int32_t *w, int32_t *h)
{
	*w = fr->opts->shadow_w ? fr->opts->shadow_w : 512;
	*h = fr->opts->shadow_h ? fr->opts->shadow_h : 512;
}

/* Centre and radius of a sphere around the scene's geometry (its bounds padded
** by 1/32 and one 1/256 unit, so rounding never puts a point outside). */
void pl_scene_sphere(const pl_scene *s, pl_vec3 *c, pl_q16 *r)
{
	pl_vec3 lo, hi, d;
	int64_t l;
	pl_scene_bounds(s, &lo, &hi);
	c->x = (pl_q16)(((int64_t)lo.x + hi.x) / 2);
	c->y = (pl_q16)(((int64_t)lo.y + hi.y) / 2);
	c->z = (pl_q16)(((int64_t)lo.z + hi.z) / 2);
	d = pl_vec3_sub(hi, *c);
	l = (int64_t)pl_isqrt64((uint64_t)pl_vec3_dot64(d, d)) + 1;
	l += l / 32 + PL_Q16_ONE / 256;
	*r = pl_sat32(l, NULL);
}

/* Eye space of camera c back to working space: eye + rot^T e. */
pl_vec3 pl_camera_from_eye(const pl_camera *c, pl_vec3 e)
{
	int64_t q[3];
	int32_t o[3];
	int i;
	for (i = 0; i < 3; i++) {
		q[0] = (int64_t)c->rot[0][i] * e.x;
		q[1] = (int64_t)c->rot[1][i] * e.y;
		q[2] = (int64_t)c->rot[2][i] * e.z;
		o[i] = pl_sat32((int64_t)pl_sumshr_sat(q, 3, 30, NULL) + (i == 0 ? c->eye.x : i == 1 ? c->eye.y : c->eye.z), NULL);
	}
	return pl_vec3_make(o[0], o[1], o[2]);
}

/* A working-space direction from an eye-space one (rotation only). */
pl_nvec3 pl_camera_dir_from_eye(const pl_camera *c, pl_nvec3 d)
{
	int64_t q[3];
	pl_q30 o[3];
	int i;
	for (i = 0; i < 3; i++) {
		q[0] = (int64_t)c->rot[0][i] * d.x;
		q[1] = (int64_t)c->rot[1][i] * d.y;
		q[2] = (int64_t)c->rot[2][i] * d.z;
		o[i] = pl_sumshr_sat(q, 3, 30, NULL);
	}
	return (pl_nvec3){ o[0], o[1], o[2] };
}

/* An up vector not parallel to unit direction d: the axis d is least along. */
static pl_vec3 up_for(pl_nvec3 d)
{
	int32_t ax = d.x < 0 ? -d.x : d.x, ay = d.y < 0 ? -d.y : d.y, az = d.z < 0 ? -d.z : d.z;
	if (az <= ax && az <= ay)
		return pl_vec3_make(0, 0, PL_Q16_ONE);
	if (ay <= ax)
		return pl_vec3_make(0, PL_Q16_ONE, 0);
	return pl_vec3_make(PL_Q16_ONE, 0, 0);
}

/* Views light i needs: 1, or CUBE for a point light inside (or within 5 % of)
** the scene's sphere (centre c, radius r). */
static int light_views(const pl_frame *fr, unsigned i, pl_vec3 c, pl_q16 r)
{
	pl_vec3 lp, d;
	int64_t dist;
	if (fr->shader.kind[i] == PL_LIGHT_DIR)
		return 1;
	lp = pl_camera_from_eye(&fr->cam, fr->shader.pos[i]);
	d = pl_vec3_sub(c, lp);
	dist = (int64_t)pl_isqrt64((uint64_t)pl_vec3_dot64(d, d));
	return dist * 20 > (int64_t)r * 21 ? 1 : CUBE;
}

/* frame eye space -> view v of lv: m = rot_l rot^T, t = rot_l (eye - eye_l) */
static int compose(const pl_frame *fr, lview *lv, int v)
{
	const pl_depthview *dv = &lv->dv[v];
	int a, b;
	for (a = 0; a < 3; a++)
		for (b = 0; b < 3; b++) {
			int64_t q[3];
			q[0] = (int64_t)dv->cam.rot[a][0] * fr->cam.rot[b][0];
			q[1] = (int64_t)dv->cam.rot[a][1] * fr->cam.rot[b][1];
			q[2] = (int64_t)dv->cam.rot[a][2] * fr->cam.rot[b][2];
			lv->m[v][a][b] = pl_sumshr_sat(q, 3, 30, NULL);
		}
	return pl_camera_to_eye(&dv->cam, fr->cam.eye, &lv->t[v]) ? PL_ERR_RANGE : 0;
}

/* The six views of a point light at lp inside the scene's sphere (see the top). */
static int cube_views(pl_frame *fr, pl_vec3 lp, pl_vec3 c, pl_q16 r, int32_t w, int32_t h,
                      lview *lv)
{
	pl_vec3 d = pl_vec3_sub(c, lp);
	int64_t dist = (int64_t)pl_isqrt64((uint64_t)pl_vec3_dot64(d, d));
	int64_t n = r / 256 > 1 ? r / 256 : 1, f = dist + r + r / 64;
	int32_t mn = w < h ? w : h, margin = (int32_t)(fr->opts->pcf > 1 ? fr->opts->pcf : 1) / 2 + 2;
	int v, err;
	if (f > INT32_MAX)
		return PL_ERR_RANGE;
	if (mn / 2 - margin < 1)
		return PL_ERR_ARG;            /* a map too small for its filter */
	for (v = 0; v < CUBE; v++) {
		pl_depthview *dv = &lv->dv[v];
		int32_t ax[3] = { 0, 0, 0 };
		pl_vec3 at, up;
		ax[v / 2] = v & 1 ? -PL_Q16_ONE : PL_Q16_ONE;
		at = pl_vec3_make(pl_sat32((int64_t)lp.x + ax[0], NULL), pl_sat32((int64_t)lp.y + ax[1], NULL),
		                  pl_sat32((int64_t)lp.z + ax[2], NULL));
		up = v / 2 == 2 ? pl_vec3_make(0, PL_Q16_ONE, 0) : pl_vec3_make(0, 0, PL_Q16_ONE);
		if ((err = pl_camera_init(&dv->cam, lp, at, up, 90 * PL_Q16_ONE, w, h, (pl_q16)n, (pl_q16)f)))
			return err;
		dv->cam.focal = (mn / 2 - margin) * PL_Q16_ONE;
		if ((err = compose(fr, lv, v)))
			return err;
	}
	/* eye - light: the lookup's offset from the light in working space */
	lv->off[0] = (int64_t)fr->cam.eye.x - lp.x;
	lv->off[1] = (int64_t)fr->cam.eye.y - lp.y;
	lv->off[2] = (int64_t)fr->cam.eye.z - lp.z;
	lv->nview = CUBE;
	lv->active = 1;
	return 0;
}

/* The view of light i (shader's eye-space light, turned back into working
** space). Returns 0 or an error; lv->active stays 0 for a light that needs no
** view. */
static int light_view(pl_frame *fr, unsigned i, pl_vec3 c, pl_q16 r, int32_t w, int32_t h,
                      lview *lv)
{
	const pl_shader *sh = &fr->shader;
	pl_depthview *dv = &lv->dv[0];
	int32_t mn = w < h ? w : h;
	int err;
	memset(lv, 0, sizeof *lv);
	lv->nview = 1;
	if (light_views(fr, i, c, r) == CUBE)
		return cube_views(fr, pl_camera_from_eye(&fr->cam, sh->pos[i]), c, r, w, h, lv);
	if (sh->kind[i] == PL_LIGHT_DIR) {
		/* orthographic along the light, eye 2R from the centre: w in [R, 3R] */
		pl_nvec3 l = pl_camera_dir_from_eye(&fr->cam, sh->dir[i]);
		pl_vec3 eye = pl_vec3_make(pl_sat32((int64_t)c.x + pl_rshr64((int64_t)2 * r * l.x, 30), NULL),
		                           pl_sat32((int64_t)c.y + pl_rshr64((int64_t)2 * r * l.y, 30), NULL),
		                           pl_sat32((int64_t)c.z + pl_rshr64((int64_t)2 * r * l.z, 30), NULL));
		if ((err = pl_mat3_look_at(dv->cam.rot, eye, c, up_for(l))))
			return err;
		dv->ortho = 1;
		dv->cam.eye = eye;
		dv->cam.width = w;
		dv->cam.height = h;
		dv->cam.cx = w * (PL_Q16_ONE / 2);
		dv->cam.cy = h * (PL_Q16_ONE / 2);
		dv->cam.focal = pl_sat32(((int64_t)mn << 32) / ((int64_t)2 * r), NULL);  /* Q16 px/unit */
		dv->cam.znear = r - r / 64;
		dv->cam.zfar = pl_sat32((int64_t)3 * r + r / 64, NULL);
	} else {
		pl_vec3 lp = pl_camera_from_eye(&fr->cam, sh->pos[i]), d = pl_vec3_sub(c, lp);
		int64_t dist = (int64_t)pl_isqrt64((uint64_t)pl_vec3_dot64(d, d)), n, f, focal;
		pl_nvec3 dir;
		if (pl_vec3_unit(d, &dir))
			dir = (pl_nvec3){ 0, 0, -PL_Q30_ONE };
		f = dist + r + r / 64;
		if (f > INT32_MAX)
			return PL_ERR_RANGE;      /* (dist < 2^31 from here on) */
		{
			/* outside the sphere: the cone around it, tan(half angle) = R / sqrt(d^2 - R^2) */
			int64_t s = (int64_t)pl_isqrt64((uint64_t)(dist * dist - (int64_t)r * r));
			focal = ((int64_t)mn * s * (PL_Q16_ONE / 2)) / r;
			n = dist - r - r / 64;
		}
		/* keep n f / (f - n) well inside the depth mapping's range */
		if (n > f / 2 && n * f / (f - n) > 16384 * (int64_t)PL_Q16_ONE)
			n = f / 2;
		if (n < 1)
			n = 1;
		if (focal < 1 || focal > INT32_MAX)
			return PL_ERR_RANGE;
		if (dist == 0)
			c.z = pl_sat32((int64_t)c.z - PL_Q16_ONE, NULL);   /* at the centre: look down */
		if ((err = pl_camera_init(&dv->cam, lp, c, up_for(dir), 90 * PL_Q16_ONE, w, h,
		                          (pl_q16)n, (pl_q16)f)))
			return err;
		dv->cam.focal = (pl_q16)focal;
	}
	if ((err = compose(fr, lv, 0)))
		return err;
	lv->active = 1;
	return 0;
}

/* tan of the angle whose cosine is cos_t (Q30, > 0), Q16, at most 16. */
static int64_t tan_from_cos(int32_t cos_t)
{
	int64_t c2 = (int64_t)cos_t * cos_t, s;
	if (c2 >= (int64_t)1 << 60)
		return 0;
	s = (int64_t)pl_isqrt64((uint64_t)(((int64_t)1 << 60) - c2));   /* sin, Q30 */
	if (s >= (int64_t)cos_t * 16)
		return 16 * PL_Q16_ONE;
	return (s << 16) / cos_t;
}

static void williams_vis(const pl_shadow *shw, const pl_frame *fr, int32_t x, int32_t y,
                         pl_depth d, pl_vec3 p, pl_nvec3 n, pl_q30 *vis)
{
	const williams *wl = shw->state;
	const pl_shader *sh = &fr->shader;
	unsigned i;
	(void)x;
	(void)y;
	(void)d;
	for (i = 0; i < sh->n; i++) {
		const lview *lv = &wl->lv[i];
		const pl_depthview *dv;
		pl_nvec3 l;
		int64_t q[3], w, ix, iy, bias, texel;
		int32_t cos_t, k, tx0, ty0, tx, ty, lit = 0, N = wl->pcf, v = 0;
		pl_depth dp;
		vis[i] = PL_Q30_ONE;
		if (!lv->active)
			continue;
		if (sh->kind[i] == PL_LIGHT_DIR)
			l = sh->dir[i];
		else if (pl_vec3_unit(pl_vec3_sub(sh->pos[i], p), &l))
			continue;
		cos_t = (int32_t)pl_asr64((int64_t)n.x * l.x + (int64_t)n.y * l.y + (int64_t)n.z * l.z, 30);
		if (cos_t <= 0) {
			vis[i] = 0;       /* faces away: eq. 3.4 has no terms for this light */
			continue;
		}
		if (lv->nview == CUBE) {
			/* the view of the largest component of p - light (working space) */
			int64_t a[3];
			const pl_camera *c = &fr->cam;
			for (k = 0; k < 3; k++)
				a[k] = pl_rshr64((int64_t)c->rot[0][k] * p.x + (int64_t)c->rot[1][k] * p.y +
				                 (int64_t)c->rot[2][k] * p.z, 30) + lv->off[k];
			for (k = 1; k < 3; k++)
				if ((a[k] < 0 ? -a[k] : a[k]) > (a[v / 2] < 0 ? -a[v / 2] : a[v / 2]))
					v = 2 * k;
			v += a[v / 2] < 0;
		}
		dv = &lv->dv[v];
		for (k = 0; k < 3; k++)
			q[k] = pl_rshr64((int64_t)lv->m[v][k][0] * p.x + (int64_t)lv->m[v][k][1] * p.y +
			                 (int64_t)lv->m[v][k][2] * p.z, 30) +
			       (k == 0 ? lv->t[v].x : k == 1 ? lv->t[v].y : lv->t[v].z);
		w = -q[2];
		if (q[0] <= -((int64_t)1 << 31) || q[0] >= ((int64_t)1 << 31) ||
		    q[1] <= -((int64_t)1 << 31) || q[1] >= ((int64_t)1 << 31))
			continue;         /* far outside any light view: lit */
		if (dv->ortho) {
			ix = dv->cam.cx + pl_rshr64((int64_t)dv->cam.focal * q[0], 16);
			iy = dv->cam.cy - pl_rshr64((int64_t)dv->cam.focal * q[1], 16);
			texel = ((int64_t)PL_Q16_ONE << 16) / dv->cam.focal;
		} else {
			if (w < dv->cam.znear)
				continue;     /* nearer the light than anything of the scene */
			ix = dv->cam.cx + pl_div64_round((int64_t)dv->cam.focal * q[0], w, NULL);
			iy = dv->cam.cy - pl_div64_round((int64_t)dv->cam.focal * q[1], w, NULL);
			texel = (w << 16) / dv->cam.focal;
		}
		bias = wl->bias ? wl->bias
		                : texel + ((texel * (N / 2 + 1) * tan_from_cos(cos_t)) >> 16);
		dp = pl_depthview_depth(dv, w - bias);
		/* the N x N texels whose centres are nearest to (ix, iy) */
		tx0 = (int32_t)pl_asr64(ix - (int64_t)N * (PL_Q16_ONE / 2) + PL_Q16_ONE / 2, 16);
		ty0 = (int32_t)pl_asr64(iy - (int64_t)N * (PL_Q16_ONE / 2) + PL_Q16_ONE / 2, 16);
		for (ty = ty0; ty < ty0 + N; ty++)
			for (tx = tx0; tx < tx0 + N; tx++) {
				if (tx < 0 || ty < 0 || tx >= dv->cam.width || ty >= dv->cam.height ||
				    dp <= dv->depth[(size_t)ty * (size_t)dv->cam.width + (size_t)tx])
					lit++;
			}
		vis[i] = (pl_q30)(((int64_t)lit << 30) / ((int64_t)N * N));
	}
}

static size_t williams_bytes(const pl_frame *fr)
{
	int32_t w, h;
	pl_vec3 c;
	pl_q16 r;
	size_t views = 0;
	unsigned i;
	map_size(fr, &w, &h);
	pl_scene_sphere(fr->scene, &c, &r);
	for (i = 0; i < fr->shader.n; i++)
		views += (size_t)light_views(fr, i, c, r);
	return sizeof(williams) + PL_ARENA_ALIGN +
	       views * ((size_t)w * (size_t)h * sizeof(pl_depth) + PL_ARENA_ALIGN) +
	       pl_zbuffer_depth_bytes(fr);
}

static int williams_init(pl_frame *fr)
{
	williams *wl = pl_arena_alloc(fr->arena, sizeof *wl);
	int32_t w, h;
	pl_vec3 c;
	pl_q16 r;
	unsigned i;
	int err;
	if (!wl)
		return PL_ERR_NOMEM;
	memset(wl, 0, sizeof *wl);
	map_size(fr, &w, &h);
	wl->n = fr->shader.n;
	wl->bias = fr->opts->shadow_bias;
	wl->pcf = fr->opts->pcf > 1 ? (int32_t)fr->opts->pcf : 1;
	pl_scene_sphere(fr->scene, &c, &r);
	for (i = 0; i < wl->n; i++) {
		lview *lv = &wl->lv[i];
		int v;
		if ((err = light_view(fr, i, c, r, w, h, lv)))
			return err;
		for (v = 0; v < lv->nview; v++) {
			pl_depthview *dv = &lv->dv[v];
			if (!(dv->depth = pl_arena_array(fr->arena, (size_t)w * (size_t)h, sizeof(pl_depth))))
				return PL_ERR_NOMEM;
			if ((err = pl_zbuffer_depth(fr, dv)))
				return err;
			if (fr->stats)
				fr->stats->framebuffer += (size_t)w * (size_t)h * sizeof(pl_depth);
		}
	}
	fr->shadow.vis = williams_vis;
	fr->shadow.state = wl;
	return 0;
}

const pl_shadows pl_shadows_williams = { "williams", williams_bytes, williams_init };

const pl_shadows *pl_shadows_find(const char *name)
{
	if (name && strcmp(name, pl_shadows_williams.name) == 0)
		return &pl_shadows_williams;
	if (name && strcmp(name, pl_shadows_volume.name) == 0)
		return &pl_shadows_volume;
	return NULL;
}

const char *pl_shadows_name(const pl_shadows *s)
{
	return s ? s->name : "none";
}
