/* Renders measured against the exact reference (tests/common/raycast.c).
**
** The teapot (tests/data/teapot.bpt through the file port; id = 1 + patch index)
** seen from eye (0, -8, 4), at (0, 0, 1.2), up (0, 0, 1), fovy 35, 320x240 (world
** units, mapped to working units by the file port), rendered by pl_render through
** the memory port with the aux callback capturing each line's id / normal /
** depth, for the z-buffer (patches diced 8 x 8) and Catmull's subdivision. The
** reference sees exactly the Q16.16 geometry and camera the core sees.
**
** Figures (printed, so they can be quoted):
**   agreement  pixels away from borders (3x3 of one id in the exact id image)
**              where the render's id equals the reference's: over surface pixels
**              (reference id != 0) and over all such pixels
**   coverage   pixels away from borders where exactly one of the two is background
**   normals    angle between the render's normal and the exact surface normal where
**              the ids agree, away from borders: mean, 99th percentile, max
**   depth      |w - w_ref| (w = -z_e, working units) there, from the window depth
**   (s, t)     max(|s - s_ref|, |t - t_ref|) where the method reports (s, t)
** Asserted: agreement >= 99.5 % for both methods; Catmull's mean normal error
** < 0.5 degrees.
**
** Also: the core's camera against the reference's (the contract of geom.h), the
** Coons form of the teapot (written as .cpt by the file port, loaded back) giving
** the same ids, and golden FNV-1a hashes of a few frames (determinism across
** compilers and -O levels; see "golden hashes" below for how to regenerate them).
** The reference takes about 0.2 s at -O2 and 0.6 s under ASan+UBSan -O1, so the
** acceptance figures are always measured at 320x240.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <time.h>
#include <unistd.h>
#include "pltest.h"
#include "patchline.h"
#include "patchline/mem.h"
#include "patchline/file.h"
#include "common/raycast.h"

#define W 320
#define H 240

/* ---- capture of the aux lines ---------------------------------------------- */

typedef struct capture {
	int width, height;
	uint16_t *id;
	int16_t *nrm;
	pl_depth *depth;
	double *st;         /* 2 per pixel when the method gave (s, t), else NaN */
	int *seen;          /* times each row was delivered */
} capture;

static int cap_init(capture *c, int w, int h)
{
	c->width = w;
	c->height = h;
	c->id = (uint16_t *)calloc((size_t)w * (size_t)h, sizeof *c->id);
	c->nrm = (int16_t *)calloc((size_t)w * (size_t)h * 3, sizeof *c->nrm);
	c->depth = (pl_depth *)calloc((size_t)w * (size_t)h, sizeof *c->depth);
	c->st = (double *)calloc((size_t)w * (size_t)h * 2, sizeof *c->st);
	c->seen = (int *)calloc((size_t)h, sizeof *c->seen);
	return c->id && c->nrm && c->depth && c->st && c->seen ? 0 : -1;
}

static void cap_free(capture *c)
{
	free(c->id);
	free(c->nrm);
	free(c->depth);
	free(c->st);
	free(c->seen);
	memset(c, 0, sizeof *c);
}

static void cap_line(void *ctx, int32_t y, const pl_aux_line *l)
{
	capture *c = (capture *)ctx;
	int32_t x;
	if (y < 0 || y >= c->height || !l || l->width != c->width)
		return;
	c->seen[y]++;
	for (x = 0; x < l->width; x++) {
		size_t i = (size_t)y * (size_t)c->width + (size_t)x;
		c->id[i] = l->id ? l->id[x] : 0;
		c->depth[i] = l->depth ? l->depth[x] : PL_DEPTH_FAR;
		c->st[2 * i] = l->st ? l->st[2 * x] / 1073741824.0 : NAN;
		c->st[2 * i + 1] = l->st ? l->st[2 * x + 1] / 1073741824.0 : NAN;
		if (l->nrm) {
			c->nrm[3 * i] = l->nrm[3 * x];
			c->nrm[3 * i + 1] = l->nrm[3 * x + 1];
			c->nrm[3 * i + 2] = l->nrm[3 * x + 2];
		}
	}
}

/* One frame through the memory port. frame (may be NULL) receives the packed
** pixels, stride = pl_format_line_bytes(). Returns pl_render's result. */
static int render_frame_ex(const pl_scene *sc, const pl_view *v, const pl_method *m,
                           pl_format fmt, pl_order order, pl_dither dither, uint32_t dice,
                           pl_shading shading, capture *cap, uint8_t *frame, pl_stats *st)
{
	pl_render_opts o;
	pl_mem mem;
	pl_port port;
	pl_arena arena;
	size_t stride = pl_format_line_bytes(fmt, v->width), bytes = 0;
	uint8_t *fb = frame;
	void *abuf;
	int err;
	if (!fb && !(fb = (uint8_t *)malloc(stride * (size_t)v->height)))
		return PL_ERR_NOMEM;
	err = pl_mem_init(&mem, fb, stride, v->width, v->height, fmt, order, &port);
	pl_render_opts_default(&o);
	o.method = m;
	o.dither = dither;
	o.dice = dice;
	o.shading = shading;
	if (cap) {
		o.aux = cap_line;
		o.aux_ctx = cap;
		o.need_st = 1;
	}
	if (!err)
		err = pl_render_arena_bytes(sc, v, &o, &port, &bytes);
	abuf = err ? NULL : malloc(bytes ? bytes : 1);
	if (!err && !abuf)
		err = PL_ERR_NOMEM;
	if (!err) {
		pl_arena_init(&arena, abuf, bytes);
		err = pl_render(sc, v, &o, &port, &arena, st);
	}
	free(abuf);
	if (fb != frame)
		free(fb);
	return err;
}

static int render_frame(const pl_scene *sc, const pl_view *v, const pl_method *m,
                        pl_format fmt, pl_order order, pl_dither dither, capture *cap,
                        uint8_t *frame, pl_stats *st)
{
	return render_frame_ex(sc, v, m, fmt, order, dither, 8, PL_SHADE_DEFAULT, cap, frame, st);
}

/* ---- the scene and the view --------------------------------------------------- */

static int load(pl_file_scene *fs, const char *path)
{
	pl_file_msg msg;
	const char *paths[1];
	int err;
	paths[0] = path;
	err = pl_file_load(fs, paths, 1, &msg);
	if (err)
		printf("  cannot load %s: %s\n", path, msg.text);
	return err;
}

/* The standard view in world units, mapped into fs's working space, with near
** and far planes given (1 and 40 world units) so the reference uses the same. */
static int teapot_view(const pl_file_scene *fs, int w, int h, pl_view *v)
{
	static const double eye[3] = { 0, -8, 4 }, at[3] = { 0, 0, 1.2 }, up[3] = { 0, 0, 1 };
	int err;
	memset(v, 0, sizeof *v);
	err = pl_file_point_to_working(fs, eye, &v->eye);
	if (!err)
		err = pl_file_point_to_working(fs, at, &v->at);
	if (!err)
		err = pl_file_dir_to_working(fs, up, &v->up);
	v->fovy_deg = PL_Q16(35);
	v->width = w;
	v->height = h;
	v->znear = (pl_q16)lround(1.0 * fs->scale * 65536.0);
	v->zfar = (pl_q16)lround(40.0 * fs->scale * 65536.0);
	return err;
}

/* ---- comparison with the reference ----------------------------------------------- */

typedef struct figures {
	long away, away_obj, agree, agree_obj, cover_bad, nn;
	double agree_pct, agree_obj_pct, cover_pct;
	double n_mean, n_p99, n_max;
	double w_mean, w_max;
	long nst;           /* pixels with (s, t) from the method */
	double st_mean, st_max;
	long all_diff;      /* pixels (borders included) whose ids differ */
	long flipped;       /* normals not turned towards the viewer */
	long rows_bad;      /* rows not delivered exactly once to aux */
} figures;

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y ? 1 : 0;
}

static void compare(const rc_image *ref, const unsigned char *away, const capture *c,
                    const rc_camera *rcam, figures *f, const char *name, int verbose)
{
	int n = ref->width * ref->height, i, shown = 0;
	double *ang = (double *)malloc((size_t)n * sizeof *ang), wsum = 0;
	memset(f, 0, sizeof *f);
	for (i = 0; i < c->height; i++)
		if (c->seen[i] != 1)
			f->rows_bad++;
	for (i = 0; i < n; i++) {
		const rc_hit *h = &ref->px[i];
		uint32_t id = c->id[i];
		double nr[3], a, w, pe[3];
		if (h->id != id)
			f->all_diff++;
		if (!away[i])
			continue;
		f->away++;
		if (h->id)
			f->away_obj++;
		if ((h->id != 0) != (id != 0))
			f->cover_bad++;
		if (h->id != id) {
			if (verbose && shown < 8) {
				printf("  %s px (%d,%d): reference id %u (s %.4f t %.4f w %.5f), render id %u\n",
				       name, i % ref->width, i / ref->width, (unsigned)h->id, h->s, h->t, h->w,
				       (unsigned)id);
				shown++;
			}
			continue;
		}
		f->agree++;
		if (!h->id)
			continue;
		f->agree_obj++;
		nr[0] = c->nrm[3 * i] / 32768.0;
		nr[1] = c->nrm[3 * i + 1] / 32768.0;
		nr[2] = c->nrm[3 * i + 2] / 32768.0;
		a = rc_angle_deg(nr, h->n);
		ang[f->nn++] = a;
		/* towards the viewer: n . (eye - p) >= 0 with eye space p = w * ray dir */
		rc_camera_to_eye(rcam, h->p, pe);
		if (nr[0] * -pe[0] + nr[1] * -pe[1] + nr[2] * -pe[2] < 0)
			f->flipped++;
		w = rc_window_depth_to_w(rcam->znear, rcam->zfar, c->depth[i] / 4294967295.0);
		wsum += fabs(w - h->w);
		if (fabs(w - h->w) > f->w_max)
			f->w_max = fabs(w - h->w);
		if (!isnan(c->st[2 * i])) {
			double e = fabs(c->st[2 * i] - h->s) > fabs(c->st[2 * i + 1] - h->t)
			         ? fabs(c->st[2 * i] - h->s) : fabs(c->st[2 * i + 1] - h->t);
			f->nst++;
			f->st_mean += e;
			if (e > f->st_max)
				f->st_max = e;
		}
	}
	if (f->nst)
		f->st_mean /= f->nst;
	if (f->nn) {
		double s = 0;
		long k;
		for (k = 0; k < f->nn; k++)
			s += ang[k];
		qsort(ang, (size_t)f->nn, sizeof *ang, cmp_double);
		f->n_mean = s / f->nn;
		f->n_p99 = ang[(size_t)((f->nn - 1) * 0.99)];
		f->n_max = ang[f->nn - 1];
		f->w_mean = wsum / f->nn;
	}
	f->agree_pct = f->away ? 100.0 * f->agree / f->away : 0;
	f->agree_obj_pct = f->away_obj ? 100.0 * f->agree_obj / f->away_obj : 0;
	f->cover_pct = f->away ? 100.0 * f->cover_bad / f->away : 0;
	free(ang);
}

static void print_figures(const char *name, const figures *f)
{
	printf("  %-8s agreement %.3f %% of %ld surface px (%.3f %% of %ld px) away from borders; "
	       "coverage mismatch %.3f %% (%ld px); normal error mean %.4f p99 %.4f max %.4f deg "
	       "(%ld px, %ld facing away); |w - w_ref| mean %.2e max %.2e\n",
	       name, f->agree_obj_pct, f->away_obj, f->agree_pct, f->away, f->cover_pct,
	       f->cover_bad, f->n_mean, f->n_p99, f->n_max, f->nn, f->flipped, f->w_mean, f->w_max);
	printf("  %-8s all pixels, borders included: ids differ at %ld of %d (%.3f %%)\n", name,
	       f->all_diff, W * H, 100.0 * f->all_diff / (W * H));
	if (f->nst)
		printf("  %-8s (s, t) from the method at %ld px: max(|ds|, |dt|) mean %.2e max %.2e\n",
		       name, f->nst, f->st_mean, f->st_max);
}

/* ---- shared state: the teapot, its reference at 320x240 ---------------------------- */

static pl_file_scene teapot;
static int teapot_ok;
static pl_view view;
static rc_camera rcam;
static rc_scene rscene;
static rc_image rimg;
static unsigned char *raway;

static int setup(void)
{
	clock_t t0;
	pl_file_scene_init(&teapot);
	if (load(&teapot, "tests/data/teapot.bpt"))
		return -1;
	if (teapot_view(&teapot, W, H, &view))
		return -1;
	if (rc_camera_from_view(&rcam, &view))
		return -1;
	rc_scene_init(&rscene);
	if (rc_scene_from_pl(&rscene, &teapot.scene))
		return -1;
	t0 = clock();
	if (rc_render(&rscene, &rcam, &rimg))
		return -1;
	raway = (unsigned char *)malloc((size_t)W * H);
	if (!raway)
		return -1;
	rc_border_mask(&rimg, raway);
	printf("  reference: %dx%d teapot, %ld surface px, %ld accepted at the subdivision "
	       "limit, %.2f s (scale %g working units per world unit)\n", W, H, rimg.hits,
	       rimg.fallback, (double)(clock() - t0) / CLOCKS_PER_SEC, teapot.scale);
	return 0;
}

static void teardown(void)
{
	rc_image_free(&rimg);
	rc_scene_free(&rscene);
	free(raway);
	pl_file_scene_free(&teapot);
}

/* ---- tests -------------------------------------------------------------------------- */

/* The core's camera keeps the contract the reference implements. */
static void test_camera_vs_reference(void)
{
	pl_camera cam;
	double maxe = 0, maxd = 0;
	unsigned long long st = 12345;
	int i, n = 0;
	CHECK(pl_camera_init(&cam, view.eye, view.at, view.up, view.fovy_deg, view.width,
	                     view.height, view.znear, view.zfar) == 0);
	for (i = 0; i < 2000; i++) {
		double p[3], ix, iy, w;
		pl_vec3 q, e;
		pl_q16 qx, qy;
		pl_depth d;
		int k;
		for (k = 0; k < 3; k++) {
			st = st * 6364136223846793005ULL + 1442695040888963407ULL;
			p[k] = ((double)(st >> 11) / 9007199254740992.0 - 0.5) * 12;
		}
		q = pl_vec3_make((pl_q16)lround(p[0] * 65536), (pl_q16)lround(p[1] * 65536),
		                 (pl_q16)lround(p[2] * 65536));
		p[0] = q.x / 65536.0; p[1] = q.y / 65536.0; p[2] = q.z / 65536.0;
		if (rc_camera_project(&rcam, p, &ix, &iy, &w) || w < rcam.znear || w > rcam.zfar
		    || ix < -W || ix > 2 * W || iy < -H || iy > 2 * H)
			continue;
		if (pl_camera_to_eye(&cam, q, &e) || pl_camera_project(&cam, e, &qx, &qy, &d))
			continue;
		n++;
		if (fabs(qx / 65536.0 - ix) > maxe) maxe = fabs(qx / 65536.0 - ix);
		if (fabs(qy / 65536.0 - iy) > maxe) maxe = fabs(qy / 65536.0 - iy);
		if (fabs(d / 4294967295.0 - rc_window_depth(rcam.znear, rcam.zfar, w)) > maxd)
			maxd = fabs(d / 4294967295.0 - rc_window_depth(rcam.znear, rcam.zfar, w));
	}
	printf("  camera: %d points, core vs reference image position max %.2e px, window "
	       "depth max %.2e\n", n, maxe, maxd);
	CHECK(n > 500);
	CHECK_MSG(maxe < 1.0 / 256, "core projection %g px off the contract", maxe);
	CHECK_MSG(maxd < 1e-6, "core window depth %g off", maxd);
}

static void method_vs_reference(const pl_method *m, const char *name, figures *f)
{
	capture c;
	pl_stats st;
	int err;
	clock_t t0 = clock();
	memset(f, 0, sizeof *f);
	CHECK(m != NULL);
	if (!m || cap_init(&c, W, H)) {
		CHECK(0);
		return;
	}
	memset(&st, 0, sizeof st);
	err = render_frame(&teapot.scene, &view, m, PL_FMT_RGB888, PL_ORDER_RASTER,
	                   PL_DITHER_DEFAULT, &c, NULL, &st);
	CHECK_MSG(err == 0, "%s: pl_render: %s", name, pl_err_str(err));
	if (!err) {
		compare(&rimg, raway, &c, &rcam, f, name, 1);
		print_figures(name, f);
		printf("  %-8s render %.2f s, covered %lu\n", name,
		       (double)(clock() - t0) / CLOCKS_PER_SEC, (unsigned long)st.covered);
		CHECK_EQ(f->rows_bad, 0);
		CHECK_MSG(f->agree_obj_pct >= 99.5, "%s: visible patch agrees on %.3f %%", name,
		          f->agree_obj_pct);
		CHECK_MSG(f->agree_pct >= 99.5, "%s: ids agree on %.3f %%", name, f->agree_pct);
		CHECK_EQ(f->flipped, 0);
	}
	cap_free(&c);
}

static void test_zbuffer_vs_reference(void)
{
	figures f;
	method_vs_reference(&pl_method_zbuffer, "zbuffer", &f);
}

static void test_catmull_vs_reference(void)
{
	figures f;
	method_vs_reference(&pl_method_catmull, "catmull", &f);
	CHECK_MSG(f.nn > 10000 && f.n_mean < 0.5, "catmull: mean normal error %.4f deg", f.n_mean);
}

/* Every other method the build has (pl_method_at()), measured the same way: the
** figures are printed, and the visible patch must agree as for the z-buffer. */
static void test_other_methods(void)
{
	unsigned i;
	const pl_method *m;
	for (i = 0; (m = pl_method_at(i)) != NULL; i++) {
		figures f;
		if (m == &pl_method_zbuffer || m == &pl_method_catmull)
			continue;
		method_vs_reference(m, pl_method_name(m), &f);
	}
}

/* The z-buffer's figures for other dicing (printed; errors shrink as dice grows). */
static void test_zbuffer_dice(void)
{
	static const uint32_t dice[] = { 4, 8, 16, 32 };
	double last = HUGE_VAL;
	unsigned k;
	for (k = 0; k < sizeof dice / sizeof dice[0]; k++) {
		capture c;
		figures f;
		char name[32];
		if (cap_init(&c, W, H)) {
			CHECK(0);
			return;
		}
		CHECK(render_frame_ex(&teapot.scene, &view, &pl_method_zbuffer, PL_FMT_RGB888,
		                      PL_ORDER_RASTER, PL_DITHER_DEFAULT, dice[k], PL_SHADE_DEFAULT, &c,
		                      NULL, NULL) == 0);
		snprintf(name, sizeof name, "dice %u", (unsigned)dice[k]);
		compare(&rimg, raway, &c, &rcam, &f, name, 0);
		print_figures(name, &f);
		CHECK_MSG(f.n_mean < last, "%s: mean normal error %.4f not below %.4f", name,
		          f.n_mean, last);
		last = f.n_mean;
		cap_free(&c);
	}
}

/* A triangle mesh (the teapot evaluated on a 4 x 4 grid per patch, as OBJ text):
** polygons are exact for the z-buffer, so ids and depths must match the
** reference's polygons, and with flat shading the normal is the face's. */
static void test_mesh_vs_reference(void)
{
	const int N = 4;
	size_t cap = 1 << 20, len = 0;
	char *text = (char *)malloc(cap);
	pl_file_scene ms;
	pl_file_msg msg;
	pl_view mv;
	rc_camera mc;
	rc_scene mr;
	rc_image mi;
	unsigned char *away = (unsigned char *)malloc((size_t)W * H);
	capture c;
	figures f;
	uint32_t p;
	int i, j, err;
	pl_file_scene_init(&ms);
	rc_scene_init(&mr);
	if (!text || !away || cap_init(&c, W, H)) {
		CHECK(0);
		free(text);
		free(away);
		return;
	}
	for (p = 0; p < teapot.nwpatch; p++) {
		for (i = 0; i <= N; i++)
			for (j = 0; j <= N; j++) {
				double q[3];
				rc_patch_eval(&teapot.wpatch[p].b[0][0][0], (double)i / N, (double)j / N, q,
				              NULL, NULL);
				len += (size_t)snprintf(text + len, cap - len, "v %.17g %.17g %.17g\n", q[0],
				                        q[1], q[2]);
			}
		for (i = 0; i < N; i++)
			for (j = 0; j < N; j++) {
				int a = (int)p * (N + 1) * (N + 1) + i * (N + 1) + j + 1;
				len += (size_t)snprintf(text + len, cap - len, "f %d %d %d\nf %d %d %d\n", a,
				                        a + N + 1, a + N + 2, a, a + N + 2, a + 1);
			}
	}
	CHECK(len < cap);
	err = pl_file_scene_add_text(&ms, "teapot_mesh.obj", text, len, PL_FILE_OBJ, &msg);
	if (!err)
		err = pl_file_scene_finish(&ms, &msg);
	CHECK_MSG(err == 0, "mesh: %s", msg.text);
	free(text);
	if (!err)
		err = teapot_view(&ms, W, H, &mv);
	if (!err)
		err = rc_camera_from_view(&mc, &mv) || rc_scene_from_pl(&mr, &ms.scene)
		      || rc_render(&mr, &mc, &mi);
	CHECK(err == 0);
	if (!err) {
		rc_border_mask(&mi, away);
		err = render_frame_ex(&ms.scene, &mv, &pl_method_zbuffer, PL_FMT_RGB888,
		                      PL_ORDER_RASTER, PL_DITHER_DEFAULT, 8, PL_SHADE_FLAT, &c, NULL,
		                      NULL);
		CHECK_MSG(err == 0, "mesh render: %s", pl_err_str(err));
		if (!err) {
			compare(&mi, away, &c, &mc, &f, "mesh", 1);
			print_figures("mesh", &f);
			CHECK_MSG(f.agree_obj_pct >= 99.9, "mesh: ids agree on %.3f %%", f.agree_obj_pct);
			CHECK_EQ(f.cover_bad, 0);
			CHECK_EQ(f.flipped, 0);
		}
		rc_image_free(&mi);
	}
	rc_scene_free(&mr);
	pl_file_scene_free(&ms);
	cap_free(&c);
	free(away);
}

/* The Coons form of the teapot, written by the file port and loaded back, gives
** the picture the Bezier form gives. */
static void test_coons_same_ids(void)
{
	char dir[] = "/tmp/pl_render_ref_XXXXXX", path[64];
	pl_file_msg msg;
	pl_file_scene cs;
	pl_view cv;
	capture a, b;
	int k, err;
	const pl_method *ms[2];
	const char *names[2] = { "zbuffer", "catmull" };
	ms[0] = &pl_method_zbuffer;
	ms[1] = &pl_method_catmull;
	pl_file_scene_init(&cs);
	if (!mkdtemp(dir)) {
		CHECK_MSG(0, "mkdtemp failed");
		return;
	}
	snprintf(path, sizeof path, "%s/teapot.cpt", dir);
	err = pl_file_write_cpt(path, teapot.wpatch, teapot.nwpatch, &msg);
	CHECK_MSG(err == 0, "write_cpt: %s", msg.text);
	if (!err)
		err = load(&cs, path);
	CHECK(err == 0);
	remove(path);
	rmdir(dir);
	if (err) {
		pl_file_scene_free(&cs);
		return;
	}
	CHECK_EQ(cs.nprims, 32);
	CHECK(cs.scale == teapot.scale);
	/* the working control points agree to the rounding of the conversions */
	{
		uint32_t p;
		int i, j;
		long maxd = 0;
		const pl_patch *pa = teapot.scene.obj[0].patches->patch;
		const pl_patch *pb = cs.scene.obj[0].patches->patch;
		for (p = 0; p < 32; p++)
			for (i = 0; i < 4; i++)
				for (j = 0; j < 4; j++) {
					long d[3];
					d[0] = labs((long)pa[p].b[i][j].x - pb[p].b[i][j].x);
					d[1] = labs((long)pa[p].b[i][j].y - pb[p].b[i][j].y);
					d[2] = labs((long)pa[p].b[i][j].z - pb[p].b[i][j].z);
					for (k = 0; k < 3; k++)
						if (d[k] > maxd) maxd = d[k];
				}
		printf("  coons: control points differ from the .bpt by at most %ld LSB\n", maxd);
		CHECK(maxd <= 2);
	}
	CHECK(teapot_view(&cs, W, H, &cv) == 0);
	for (k = 0; k < 2; k++) {
		long diff = 0, diff_away = 0;
		int i;
		if (cap_init(&a, W, H) || cap_init(&b, W, H)) {
			CHECK(0);
			break;
		}
		CHECK(render_frame(&teapot.scene, &view, ms[k], PL_FMT_RGB888, PL_ORDER_RASTER,
		                   PL_DITHER_DEFAULT, &a, NULL, NULL) == 0);
		CHECK(render_frame(&cs.scene, &cv, ms[k], PL_FMT_RGB888, PL_ORDER_RASTER,
		                   PL_DITHER_DEFAULT, &b, NULL, NULL) == 0);
		for (i = 0; i < W * H; i++)
			if (a.id[i] != b.id[i]) {
				diff++;
				if (raway[i])
					diff_away++;
			}
		printf("  coons %-8s ids differ from the .bpt's at %ld px (%ld away from borders)\n",
		       names[k], diff, diff_away);
		CHECK_EQ(diff_away, 0);
		CHECK(diff <= W * H / 1000);
		cap_free(&a);
		cap_free(&b);
	}
	pl_file_scene_free(&cs);
}

/* ---- golden hashes -------------------------------------------------------------------
** FNV-1a (64 bit) of the packed frame bytes. The constants are the frames of the
** core as it was when the renders above agreed with the reference. To regenerate
** after an intended change to the output: run
**     PL_GOLDEN_PRINT=1 build/tests/test_render_ref
** check that the accuracy tests still pass, and paste the printed values here.
** They were generated with gcc 12 -O2 and agree with -O0, clang 14 and the
** ASan+UBSan build (the core is integer-only, so they must). */
typedef struct golden {
	const char *name;
	int method;           /* 0 zbuffer, 1 catmull */
	pl_format fmt;
	pl_order order;
	pl_dither dither;
	uint64_t hash;
} golden;

static const golden goldens[] = {
	{ "zbuffer rgb565 ordered raster", 0, PL_FMT_RGB565, PL_ORDER_RASTER, PL_DITHER_ORDERED,
	  0x17ae4e777d730155ULL },
	{ "catmull rgb565 ordered raster", 1, PL_FMT_RGB565, PL_ORDER_RASTER, PL_DITHER_ORDERED,
	  0x0210157b010fc2ecULL },
	{ "zbuffer rgb565 ordered interlaced", 0, PL_FMT_RGB565, PL_ORDER_INTERLACED,
	  PL_DITHER_ORDERED, 0x17ae4e777d730155ULL },
	{ "catmull rgb565 ordered interlaced", 1, PL_FMT_RGB565, PL_ORDER_INTERLACED,
	  PL_DITHER_ORDERED, 0x0210157b010fc2ecULL },
	{ "catmull rgb888 raster", 1, PL_FMT_RGB888, PL_ORDER_RASTER, PL_DITHER_DEFAULT,
	  0x3cca3991ee35fc2bULL },
	{ "zbuffer rgb565 diffuse interlaced", 0, PL_FMT_RGB565, PL_ORDER_INTERLACED,
	  PL_DITHER_DIFFUSE, 0x716403d89b9797c6ULL },
};

static uint64_t fnv1a(const uint8_t *p, size_t n)
{
	uint64_t h = 14695981039346656037ULL;
	size_t i;
	for (i = 0; i < n; i++) {
		h ^= p[i];
		h *= 1099511628211ULL;
	}
	return h;
}

static void test_golden(void)
{
	const char *pr = getenv("PL_GOLDEN_PRINT");
	int print = pr && *pr && *pr != '0';
	uint64_t got[sizeof goldens / sizeof goldens[0]];
	unsigned i;
	for (i = 0; i < sizeof goldens / sizeof goldens[0]; i++) {
		const golden *g = &goldens[i];
		size_t stride = pl_format_line_bytes(g->fmt, W);
		uint8_t *fb = (uint8_t *)calloc((size_t)H, stride);
		int err;
		got[i] = 0;
		if (!fb) {
			CHECK(0);
			continue;
		}
		err = render_frame(&teapot.scene, &view, g->method ? &pl_method_catmull :
		                   &pl_method_zbuffer, g->fmt, g->order, g->dither, NULL, fb, NULL);
		CHECK_MSG(err == 0, "%s: %s", g->name, pl_err_str(err));
		got[i] = fnv1a(fb, stride * H);
		free(fb);
		if (print)
			printf("  golden \"%s\": 0x%016llxULL\n", g->name, (unsigned long long)got[i]);
		else
			CHECK_MSG(got[i] == g->hash, "%s: hash 0x%016llx, golden 0x%016llx "
			          "(PL_GOLDEN_PRINT=1 prints the current ones)", g->name,
			          (unsigned long long)got[i], (unsigned long long)g->hash);
	}
	/* ordered dither depends on (x, y) only: interlaced emission gives the same bytes */
	CHECK(got[0] == got[2]);
	CHECK(got[1] == got[3]);
}

int main(void)
{
	teapot_ok = setup() == 0;
	CHECK_MSG(teapot_ok, "setup failed (run from the repository root)");
	if (teapot_ok) {
		RUN(test_camera_vs_reference);
		RUN(test_zbuffer_vs_reference);
		RUN(test_catmull_vs_reference);
		RUN(test_other_methods);
		RUN(test_zbuffer_dice);
		RUN(test_mesh_vs_reference);
		RUN(test_coons_same_ids);
		RUN(test_golden);
	}
	teardown();
	return pl_test_report();
}
