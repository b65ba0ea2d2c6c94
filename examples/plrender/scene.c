/* The scene, the camera and the render options from plrender's command line;
** shared by plrender and fbdemo so that fbdemo --spin 0 draws exactly the frame
** plrender writes for the same options. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "scene.h"

/* ---- the scene ---- */

static void on_warn(void *ctx, const char *text)
{
	(void)ctx;
	plr_error("warning: %s", text);
}

static int add_teapot(pl_file_scene *fs, pl_file_msg *msg)
{
	size_t len = 0, k = 0;
	unsigned i;
	char *buf;
	int err;
	for (i = 0; i < plr_teapot_bpt_lines; i++)
		len += strlen(plr_teapot_bpt[i]) + 1;
	buf = malloc(len + 1);
	if (!buf) {
		snprintf(msg->text, sizeof msg->text, "teapot: out of memory");
		return PL_ERR_NOMEM;
	}
	for (i = 0; i < plr_teapot_bpt_lines; i++) {
		size_t n = strlen(plr_teapot_bpt[i]);
		memcpy(buf + k, plr_teapot_bpt[i], n);
		k += n;
		buf[k++] = '\n';
	}
	err = pl_file_scene_add_text(fs, "teapot", buf, len, PL_FILE_BPT, msg);
	free(buf);
	return err;
}

int plr_load_scene(const plr_opts *o, pl_file_scene *fs)
{
	pl_file_msg msg;
	unsigned i;
	int err = 0;
	pl_file_scene_init(fs);
	fs->on_warn = on_warn;
	if (o->nscenes == 0)
		err = add_teapot(fs, &msg);
	for (i = 0; i < o->nscenes && !err; i++)
		err = strcmp(o->scenes[i], "teapot") == 0 ? add_teapot(fs, &msg)
		                                          : pl_file_scene_add(fs, o->scenes[i], &msg);
	if (!err)
		err = pl_file_scene_finish(fs, &msg);
	if (err) {
		plr_error("%s", msg.text);
		pl_file_scene_free(fs);
		return err;
	}
	/* the default material: every patch, and faces without usemtl */
	pl_file_material(&fs->mat[0], o->material[0], o->material[1], o->material[2],
	                 o->material[3], o->material[4], o->material[5]);
	fs->mat[0].reflect = (pl_q30)lround(o->material[6] * PL_Q30_ONE);
	fs->mat[0].ior = (pl_q16)lround(o->material[7] * PL_Q16_ONE);
	for (i = 0; i < fs->nmat; i++) {
		if (o->reflect >= 0)
			fs->mat[i].reflect = (pl_q30)lround(o->reflect * PL_Q30_ONE);
		if (o->ior >= 1)
			fs->mat[i].ior = (pl_q16)lround(o->ior * PL_Q16_ONE);
	}
	return 0;
}

/* ---- the view and the lights ---- */

static int map_point(const pl_file_scene *fs, const char *opt, const double p[3], pl_vec3 *w)
{
	if (pl_file_point_to_working(fs, p, w) == 0)
		return 0;
	plr_error("%s %g,%g,%g is too far from the scene (at most %.4g world units from its centre)",
	          opt, p[0], p[1], p[2], PL_FILE_MAX_WORKING / fs->scale);
	return -1;
}

/* pl_view_fit(), then whatever the command line gives. */
static int setup_view(const plr_opts *o, const pl_file_scene *fs, pl_view *v)
{
	pl_view_fit(v, &fs->scene, o->width, o->height);
	if (o->have_eye && map_point(fs, "--eye", o->eye, &v->eye))
		return -1;
	if (o->have_at && map_point(fs, "--at", o->at, &v->at))
		return -1;
	if (o->have_up && pl_file_dir_to_working(fs, o->up, &v->up)) {
		plr_error("--up: bad direction");
		return -1;
	}
	if (o->have_fov)
		v->fovy_deg = (pl_q16)lround(o->fov * 65536.0);
	/* near and far follow the (possibly moved) eye */
	v->znear = v->zfar = 0;
	return 0;
}

static int setup_lighting(const plr_opts *o, const pl_file_scene *fs, pl_lighting *l)
{
	unsigned i;
	memset(l, 0, sizeof *l);
	if (o->nlights == 0) {
		static const double def[3] = { 1, -2, 2 };
		pl_vec3 d;
		pl_file_dir_to_working(fs, def, &d);
		pl_lighting_default(l, d);
	} else {
		for (i = 0; i < o->nlights; i++) {
			pl_light *li = &l->light[i];
			li->kind = o->light_kind[i];
			if (li->kind == PL_LIGHT_POINT) {
				if (map_point(fs, "--point-light", o->light[i], &li->v))
					return -1;
			} else if (pl_file_dir_to_working(fs, o->light[i], &li->v)) {
				plr_error("--light: bad direction");
				return -1;
			}
			li->rgb[0] = li->rgb[1] = li->rgb[2] = PL_Q30_ONE;
			li->s = PL_Q16_ONE;
		}
		l->n = o->nlights;
	}
	l->ambient = (pl_q30)lround(o->ambient * PL_Q30_ONE);
	return 0;
}

/* ---- everything together ---- */

int plr_setup(const plr_opts *o, const pl_file_scene *fs, pl_view *v, pl_render_opts *ro,
              pl_analysis *an)
{
	double b = o->shadow_bias * fs->scale * PL_Q16_ONE;
	pl_render_opts_default(ro);
	ro->method = o->method ? o->method : pl_method_for_scene(&fs->scene);
	ro->shading = o->shading;
	ro->dither = o->dither;
	ro->dice = o->dice;
	ro->aa = o->aa;
	ro->band = o->band;
	ro->tol_deg = (pl_q16)lround(o->tol_deg * PL_Q16_ONE);
	ro->blend_order = o->blend_order;
	ro->curves = o->curves;
	ro->shadows = o->shadows;
	ro->shadow_w = o->shadow_w;
	ro->shadow_h = o->shadow_h;
	/* world units to working, clamped to what a Q16.16 bias can hold */
	ro->shadow_bias = b <= 0 ? 0 : b >= 1e9 ? 1000000000 : b < 1 ? 1 : (pl_q16)lround(b);
	ro->pcf = o->pcf;
	ro->depth = o->depth;
	if (!ro->method) {
		plr_error("no visible-surface method of this build draws this scene");
		return -1;
	}
	if (setup_view(o, fs, v) || setup_lighting(o, fs, &ro->lighting) || plr_analysis_setup(o, fs, an))
		return -1;
	if (o->ana.mode)
		ro->analysis = an;
	return 0;
}
