/* plrender: parse the command line, load the scene, set up the view and the
** render options, render into the memory port, write the outputs. Each step is
** one function below; see plrender.h for the files. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "plrender.h"
#include "patchline/mem.h"
#include "open.h"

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

/* Loads the SCENE arguments (the built-in teapot for none or "teapot") and sets
** the default material. Returns 0 or an error (printed). */
static int load_scene(const plr_opts *o, pl_file_scene *fs)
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

/* ---- the view and the render options ---- */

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

/* ---- progress bar ---- */

typedef struct progress {
	int shown;
	int last;
} progress;

static void on_progress(void *ctx, int32_t done, int32_t height)
{
	static const char bar[] = "########################################";
	progress *p = ctx;
	int pct = height > 0 ? (int)((int64_t)done * 100 / height) : 100, n = pct * 40 / 100;
	if (pct == p->last)
		return;
	p->last = pct;
	fprintf(stderr, "\rplrender: [%-40.*s] %3d%%", n, bar, pct);
	p->shown = 1;
	if (done >= height) {
		fprintf(stderr, "\r%60s\r", "");
		p->shown = 0;
		p->last = -1;
	}
	fflush(stderr);
}

/* ---- rendering ---- */

static double now_ms(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec / 1e6;
}

static void render_error(const plr_opts *o, int err, const pl_stats *st)
{
	if (err == PL_ERR_NOMEM && st && st->arena_short)
		plr_error("render: %s (short by %zu bytes)", pl_err_str(err), st->arena_short);
	else if (err == PL_ERR_GEOM && (o->have_eye || o->have_at || o->have_up || o->have_fov))
		plr_error("render: %s (check --eye, --at, --up and --fov: eye == at, or up parallel to the view direction?)",
		          pl_err_str(err));
	else if (err == PL_ERR_RANGE && (o->have_eye || o->have_at))
		plr_error("render: %s (the eye may be too far from or too close to the scene)", pl_err_str(err));
	else
		plr_error("render: %s", pl_err_str(err));
}

/* Renders o->repeat frames through port. Returns 0 or an error (printed). */
static int render(const plr_opts *o, const pl_file_scene *fs, const pl_view *v,
                  pl_render_opts *ro, const pl_port *port_in)
{
	pl_port port = *port_in;
	pl_arena arena;
	pl_stats st;
	progress pg;
	size_t bytes = 0;
	void *abuf;
	unsigned i;
	double t0, ms;
	int err;

	pg.shown = 0;
	pg.last = -1;
	if (o->progress > 0 || (o->progress < 0 && isatty(STDERR_FILENO))) {
		ro->progress = on_progress;
		ro->progress_ctx = &pg;
	}
	memset(&st, 0, sizeof st);
	err = pl_render_arena_bytes(&fs->scene, v, ro, &port, &bytes);
	if (err) {
		render_error(o, err, NULL);
		return err;
	}
	abuf = malloc(bytes ? bytes : 1);
	if (!abuf) {
		plr_error("cannot allocate an arena of %zu bytes", bytes);
		return PL_ERR_NOMEM;
	}
	t0 = now_ms();
	for (i = 0; i < o->repeat && !err; i++) {
		pl_arena_init(&arena, abuf, bytes);
		err = pl_render(&fs->scene, v, ro, &port, &arena, &st);
	}
	ms = (now_ms() - t0) / (i ? i : 1);
	free(abuf);
	if (pg.shown)
		fprintf(stderr, "\r%60s\r", "");
	if (err) {
		render_error(o, err, &st);
		return err;
	}
	if (o->stats) {
		fprintf(stderr, "algo=%s covered=%lu arena_peak=%zu framebuffer=%zu lines=%lu",
		        st.algo ? st.algo : pl_method_name(ro->method), (unsigned long)st.covered,
		        st.arena_peak, st.framebuffer, (unsigned long)st.lines);
		if (st.coherent_lines)
			fprintf(stderr, " coherent_lines=%lu", (unsigned long)st.coherent_lines);
		if (st.fragments)
			fprintf(stderr, " fragments=%lu", (unsigned long)st.fragments);
		fprintf(stderr, " arena=%zu size=%ldx%ld prims=%lu frames=%u ms=%.3f\n", bytes,
		        (long)o->width, (long)o->height, (unsigned long)fs->nprims, o->repeat, ms);
	}
	return 0;
}

int main(int argc, char **argv)
{
	plr_opts o;
	pl_file_scene fs;
	pl_view view;
	pl_render_opts ro;
	plr_aux aux;
	pl_analysis an;
	plr_ana_cap acap;
	uint8_t *frame = NULL;
	pl_port_dev dev;
	size_t stride = 0;
	int rc;

	plr_port_help = pl_port_spec_help();
	rc = plr_parse_args(argc, argv, &o);

	if (rc != PLR_GO) {
		plr_opts_free(&o);
		return rc;
	}
	memset(&dev, 0, sizeof dev);
	if (load_scene(&o, &fs)) {
		plr_opts_free(&o);
		return PLR_EXIT_FAIL;
	}
	memset(&aux, 0, sizeof aux);
	memset(&acap, 0, sizeof acap);
	pl_render_opts_default(&ro);
	ro.method = o.method ? o.method : pl_method_for_scene(&fs.scene);
	ro.shading = o.shading;
	ro.dither = o.dither;
	ro.dice = o.dice;
	ro.aa = o.aa;
	ro.band = o.band;
	ro.tol_deg = (pl_q16)lround(o.tol_deg * PL_Q16_ONE);
	ro.blend_order = o.blend_order;
	ro.curves = o.curves;
	ro.shadows = o.shadows;
	ro.shadow_w = o.shadow_w;
	ro.shadow_h = o.shadow_h;
	{
		double b = o.shadow_bias * fs.scale * PL_Q16_ONE;
		ro.shadow_bias = b <= 0 ? 0 : b >= 1e9 ? 1000000000 : b < 1 ? 1 : (pl_q16)lround(b);
	}
	ro.pcf = o.pcf;
	ro.depth = o.depth;
	rc = PLR_EXIT_USAGE;
	if (!ro.method) {
		plr_error("no visible-surface method of this build draws this scene");
		goto out;
	}
	if (o.port) {
		/* the device first: without --size the picture takes its size */
		if (pl_port_open_spec(&dev, o.port, o.order, NULL)) {
			plr_error("--port %s: %s", o.port, dev.msg);
			rc = PLR_EXIT_FAIL;
			goto out;
		}
		if (!o.have_size) {
			o.width = dev.width;
			o.height = dev.height;
		} else if (dev.exact_size && (o.width != dev.width || o.height != dev.height)) {
			plr_error("--port %s: the device takes %ldx%ld frames, not --size %ldx%ld", o.port,
			          (long)dev.width, (long)dev.height, (long)o.width, (long)o.height);
			rc = PLR_EXIT_FAIL;
			goto out;
		}
	}
	if (setup_view(&o, &fs, &view) || setup_lighting(&o, &fs, &ro.lighting))
		goto out;
	if (plr_analysis_setup(&o, &fs, &an))
		goto out;
	if (o.ana.mode)
		ro.analysis = &an;
	rc = PLR_EXIT_FAIL;
	if (plr_aux_init(&aux, &o)) {
		plr_error("out of memory");
		goto out;
	}
	if (aux.id || aux.nrm) {
		ro.aux = plr_aux_line;
		ro.aux_ctx = &aux;
	}
	if (plr_ana_cap_init(&acap, &o, &ro)) {
		plr_error("out of memory");
		goto out;
	}
	if (o.port && render(&o, &fs, &view, &ro, &dev.port))
		goto out;
	if (!o.port || o.out || aux.id || aux.nrm || o.ana.out) {
		pl_mem mem;
		pl_port port;
		int err;
		stride = pl_format_line_bytes(o.format, o.width);
		frame = calloc((size_t)o.height, stride ? stride : 1);
		if (!frame) {
			plr_error("out of memory");
			goto out;
		}
		err = pl_mem_init(&mem, frame, stride, o.width, o.height, o.format, o.order, &port);
		if (err) {
			plr_error("memory port: %s", pl_err_str(err));
			goto out;
		}
		if (render(&o, &fs, &view, &ro, &port))
			goto out;
	}
	if (plr_write_outputs(&o, &aux, frame, stride) || plr_ana_cap_write(&acap, &o))
		goto out;
	rc = PLR_EXIT_OK;
out:
	if (o.port && pl_port_close_spec(&dev) && rc == PLR_EXIT_OK) {
		plr_error("--port %s: %s", o.port, dev.msg);
		rc = PLR_EXIT_FAIL;
	}
	free(frame);
	plr_aux_free(&aux);
	plr_ana_cap_free(&acap);
	pl_file_scene_free(&fs);
	plr_opts_free(&o);
	return rc;
}
