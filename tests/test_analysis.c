/* Surface analysis (include/patchline/analysis.h) against double precision.
**
** Accuracy: the tea set (tests/data/teapot.bpt, teacup.bpt, teaspoon.bpt through
** the file port) at 320x240, each curvature mode rendered with the raw values
** captured through aux (pl_aux_line.value). At every visible patch pixel the value
** is compared with the exact value computed here in double from the same patch
** (the Q16.16 control points the core sees, converted exactly) at
**   (a) the pixel's own (s, t), as the method reported it: the analysis alone;
**   (b) the (s, t) of the exact ray cast (tests/common/raycast.c) through the pixel
**       centre, where the ids agree away from id borders: analysis and method.
** Relative error |v - v_exact| / |v_exact|; pixels within 1/64 in parameter of an
** edge collapsed to a point (the lid knob, the bottoms) are left out (the figures
** there are printed by distance, see docs/analysis.md). Asserted for (a): median
** < 1 %, 95th percentile < 5 %; (b) is asserted for the per-pixel method `pixel`
** (when the build has it: its (s, t) solves for the pixel centre) and printed for
** Catmull (the centre of a sub-pixel piece) and the z-buffer (dice 8: (s, t)
** interpolated over a cell).
**
** Also: draft angle and n.L (absolute errors), zebra angle, the raw values of
** background pixels (NONE), the legend rows (drawn, the same in raster and
** interlaced order), the continuity model tests/data/continuity.bpt (border classes
** and zebra stripes across its borders), PFM output of plrender, argument checks.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <unistd.h>
#include <sys/wait.h>
#include "pltest.h"
#include "patchline.h"
#include "patchline/mem.h"
#include "patchline/file.h"
#include "common/raycast.h"

#define W 320
#define H 240

/* ---- capture ------------------------------------------------------------------- */

typedef struct capture {
	int width, height;
	uint16_t *id;
	double *st;        /* 2 per pixel, NaN without */
	int64_t *val;
	int *seen;
	int have_value;    /* line->value was non-NULL */
} capture;

static int cap_init(capture *c, int w, int h)
{
	memset(c, 0, sizeof *c);
	c->width = w;
	c->height = h;
	c->id = calloc((size_t)w * h, sizeof *c->id);
	c->st = calloc((size_t)w * h * 2, sizeof *c->st);
	c->val = calloc((size_t)w * h, sizeof *c->val);
	c->seen = calloc((size_t)h, sizeof *c->seen);
	return c->id && c->st && c->val && c->seen ? 0 : -1;
}

static void cap_free(capture *c)
{
	free(c->id);
	free(c->st);
	free(c->val);
	free(c->seen);
	memset(c, 0, sizeof *c);
}

static void cap_line(void *ctx, int32_t y, const pl_aux_line *l)
{
	capture *c = ctx;
	int32_t x;
	if (y < 0 || y >= c->height || l->width != c->width)
		return;
	c->seen[y]++;
	if (l->value)
		c->have_value = 1;
	for (x = 0; x < l->width; x++) {
		size_t i = (size_t)y * c->width + x;
		c->id[i] = l->id[x];
		c->st[2 * i] = l->st ? l->st[2 * x] / 1073741824.0 : NAN;
		c->st[2 * i + 1] = l->st ? l->st[2 * x + 1] / 1073741824.0 : NAN;
		c->val[i] = l->value ? l->value[x] : PL_ANALYSIS_NONE;
	}
}

/* One frame; frame (may be NULL) gets rgb888 pixels. */
static int render(const pl_scene *sc, const pl_view *v, const pl_method *m, const pl_analysis *an,
                  pl_order order, capture *cap, uint8_t *frame, pl_stats *st)
{
	pl_render_opts o;
	pl_mem mem;
	pl_port port;
	pl_arena arena;
	size_t stride = (size_t)v->width * 3, bytes = 0;
	uint8_t *fb = frame ? frame : malloc(stride * (size_t)v->height);
	void *abuf = NULL;
	int err;
	if (!fb)
		return PL_ERR_NOMEM;
	err = pl_mem_init(&mem, fb, stride, v->width, v->height, PL_FMT_RGB888, order, &port);
	pl_render_opts_default(&o);
	o.method = m;
	o.analysis = an;
	if (cap) {
		o.aux = cap_line;
		o.aux_ctx = cap;
		o.need_st = 1;
	}
	if (!err)
		err = pl_render_arena_bytes(sc, v, &o, &port, &bytes);
	if (!err && !(abuf = malloc(bytes ? bytes : 1)))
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

/* ---- models and views ------------------------------------------------------------ */

typedef struct model {
	const char *name;
	pl_file_scene fs;
	pl_view view;
	rc_scene rs;
	rc_camera rcam;
	int ok;
	int k;             /* unit_log2 */
} model;

static int load_model(model *md, const char *name, const char *path, const double eye[3],
                      const double at[3], const double up[3])
{
	pl_file_msg msg;
	const char *paths[1];
	int e;
	memset(md, 0, sizeof *md);
	md->name = name;
	paths[0] = path;
	if (pl_file_load(&md->fs, paths, 1, &msg)) {
		printf("  cannot load %s: %s\n", path, msg.text);
		return -1;
	}
	frexp(md->fs.scale, &e);
	md->k = e - 1;
	memset(&md->view, 0, sizeof md->view);
	if (pl_file_point_to_working(&md->fs, eye, &md->view.eye) ||
	    pl_file_point_to_working(&md->fs, at, &md->view.at) ||
	    pl_file_dir_to_working(&md->fs, up, &md->view.up))
		return -1;
	md->view.fovy_deg = PL_Q16(35);
	md->view.width = W;
	md->view.height = H;
	/* near / far given, so the reference uses the very same */
	{
		double dx = eye[0] - at[0], dy = eye[1] - at[1], dz = eye[2] - at[2];
		double d = sqrt(dx * dx + dy * dy + dz * dz);
		md->view.znear = (pl_q16)lround(d * 0.2 * md->fs.scale * 65536.0);
		md->view.zfar = (pl_q16)lround(d * 3.0 * md->fs.scale * 65536.0);
	}
	rc_scene_init(&md->rs);
	if (rc_scene_from_pl(&md->rs, &md->fs.scene) || rc_camera_from_view(&md->rcam, &md->view))
		return -1;
	md->ok = 1;
	return 0;
}

static model tea[3];

static void setup_models(void)
{
	static const double pe[3] = { 0, -8, 4 }, pa[3] = { 0, 0, 1.2 }, pu[3] = { 0, 0, 1 };
	static const double ce[3] = { 1.6, 3.2, 3.0 }, ca[3] = { 0, 0.35, 0 }, cu[3] = { 0, 1, 0 };
	static const double se[3] = { 0.9, 0.8, 1.2 }, sa[3] = { 0, -0.4, 0 }, su[3] = { 0, 1, 0 };
	load_model(&tea[0], "teapot", "tests/data/teapot.bpt", pe, pa, pu);
	load_model(&tea[1], "teacup", "tests/data/teacup.bpt", ce, ca, cu);
	load_model(&tea[2], "teaspoon", "tests/data/teaspoon.bpt", se, sa, su);
}

/* ---- the exact values in double ------------------------------------------------------ */

static void bern(double u, double b[3][4])
{
	double v = 1 - u;
	b[0][0] = v * v * v; b[0][1] = 3 * u * v * v; b[0][2] = 3 * u * u * v; b[0][3] = u * u * u;
	b[1][0] = -3 * v * v; b[1][1] = 3 * v * v - 6 * u * v; b[1][2] = 6 * u * v - 3 * u * u;
	b[1][3] = 3 * u * u;
	b[2][0] = 6 * v; b[2][1] = 18 * u - 12; b[2][2] = 6 - 18 * u; b[2][3] = 6 * u;
}

/* d[a][b] = d^(a+b) Q / ds^a dt^b, a + b <= 2 */
static void eval2(const double (*v)[3], double s, double t, double d[3][3][3])
{
	double bs[3][4], bt[3][4];
	int a, b, i, j, c;
	bern(s, bs);
	bern(t, bt);
	for (a = 0; a < 3; a++)
		for (b = 0; a + b < 3; b++)
			for (c = 0; c < 3; c++) {
				double sum = 0;
				for (i = 0; i < 4; i++)
					for (j = 0; j < 4; j++)
						sum += bs[a][i] * bt[b][j] * v[i * 4 + j][c];
				d[a][b][c] = sum;
			}
}

static double dot(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* The mode's exact value at (s, t) of prim p (world units; scale = working per world). */
static int exact_value(const rc_prim *p, double s, double t, const double eye[3], int mode,
                       double scale, const double pull[3], const double light[3], double *out)
{
	double d[3][3][3], n[3], e[3], E, F, G, L, M, N, D, K, Hm, disc;
	eval2((const double (*)[3])p->v, s, t, d);
	if (rc_patch_normal(&p->v[0][0], s, t, n))
		return -1;
	e[0] = eye[0] - d[0][0][0];
	e[1] = eye[1] - d[0][0][1];
	e[2] = eye[2] - d[0][0][2];
	if (dot(n, e) < 0) {
		n[0] = -n[0];
		n[1] = -n[1];
		n[2] = -n[2];
	}
	if (mode == PL_ANALYSIS_DRAFT) {
		*out = asin(fmax(-1, fmin(1, dot(n, pull)))) * 57.29577951308232;
		return 0;
	}
	if (mode == PL_ANALYSIS_ISOPHOTE) {
		*out = dot(n, light);
		return 0;
	}
	E = dot(d[1][0], d[1][0]);
	F = dot(d[1][0], d[0][1]);
	G = dot(d[0][1], d[0][1]);
	L = dot(n, d[2][0]);
	M = dot(n, d[1][1]);
	N = dot(n, d[0][2]);
	D = E * G - F * F;
	if (D <= 0)
		return -1;
	K = (L * N - M * M) / D;
	Hm = (E * N - 2 * F * M + G * L) / (2 * D);
	disc = Hm * Hm - K;
	disc = disc > 0 ? sqrt(disc) : 0;
	switch (mode) {
	case PL_ANALYSIS_GAUSS: *out = K * scale * scale; break;
	case PL_ANALYSIS_MEAN: *out = Hm * scale; break;
	case PL_ANALYSIS_KMIN: *out = (Hm - disc) * scale; break;
	case PL_ANALYSIS_KMAX: *out = (Hm + disc) * scale; break;
	case PL_ANALYSIS_RADIUS: *out = 1 / (fabs(Hm) + disc) / scale; break;
	default: return -1;
	}
	return 0;
}

/* Parameter distance to the nearest edge of p collapsed to a point (2 if none). */
static double collapsed_dist(const rc_prim *p, double s, double t)
{
	double best = 2;
	int e, k;
	for (e = 0; e < 4; e++) {
		int same = 1;
		for (k = 1; k < 4 && same; k++) {
			const double *a, *b;
			int i0 = e == 0 ? 0 : e == 1 ? 3 * 4 : e == 2 ? 3 : 0;
			int step = e == 0 || e == 2 ? 4 : 1;
			a = p->v[i0];
			b = p->v[i0 + k * step];
			same = fabs(a[0] - b[0]) + fabs(a[1] - b[1]) + fabs(a[2] - b[2]) < 1e-9;
		}
		if (same) {
			double dd = e == 0 ? t : e == 1 ? 1 - s : e == 2 ? 1 - t : s;
			if (dd < best)
				best = dd;
		}
	}
	return best;
}

static int cmpd(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y ? 1 : 0;
}

static double pctl(double *v, size_t n, double q)
{
	if (!n)
		return NAN;
	qsort(v, n, sizeof *v, cmpd);
	return v[(size_t)((double)(n - 1) * q)];
}

/* The view's "up in the picture" (eye y axis) and the default light in working space. */
static void frame_dirs(const model *md, double pull[3], double light[3])
{
	double l = sqrt(1 + 4 + 4);
	pull[0] = md->rcam.rot[1][0];
	pull[1] = md->rcam.rot[1][1];
	pull[2] = md->rcam.rot[1][2];
	light[0] = 1 / l;
	light[1] = -2 / l;
	light[2] = 2 / l;
}

typedef struct errstats {
	long n, none, skipped;
	double med, p95, max;
} errstats;

/* Errors of the captured values against the exact ones. use_ref: at the ray cast's
** (s, t) (ids agreeing, away from id borders), else at the pixel's own. rel: relative
** errors, else absolute. */
static void measure(const model *md, const capture *c, int mode, const rc_image *ref,
                    const unsigned char *away, int rel, errstats *es, double bins[5][2])
{
	size_t npx = (size_t)c->width * c->height, i, m = 0, nb[5] = { 0 };
	double *err = malloc(npx * sizeof *err), *berr[5], eye[3], pull[3], light[3];
	int b;
	memset(es, 0, sizeof *es);
	for (b = 0; b < 5; b++)
		berr[b] = malloc(npx * sizeof *berr[b]);
	eye[0] = md->view.eye.x / 65536.0;
	eye[1] = md->view.eye.y / 65536.0;
	eye[2] = md->view.eye.z / 65536.0;
	frame_dirs(md, pull, light);
	for (i = 0; i < npx; i++) {
		uint32_t id = c->id[i];
		double s, t, v, ex, e, cd;
		const rc_prim *p;
		if (!id || id > (uint32_t)md->rs.n)
			continue;
		if (c->val[i] == PL_ANALYSIS_NONE) {
			es->none++;
			continue;
		}
		p = &md->rs.prim[id - 1];
		if (ref) {
			if (!away[i] || ref->px[i].id != id)
				continue;
			s = ref->px[i].s;
			t = ref->px[i].t;
		} else {
			s = c->st[2 * i];
			t = c->st[2 * i + 1];
		}
		if (exact_value(p, s, t, eye, mode, md->fs.scale, pull, light, &ex))
			continue;
		v = (double)c->val[i] / 4294967296.0;
		e = rel ? fabs(v - ex) / fabs(ex) : fabs(v - ex);
		if (!isfinite(e))
			e = 1e30;
		cd = collapsed_dist(p, c->st[2 * i], c->st[2 * i + 1]);
		b = cd < 1.0 / 1024 ? 0 : cd < 1.0 / 256 ? 1 : cd < 1.0 / 64 ? 2 : cd < 1.0 / 16 ? 3 : 4;
		berr[b][nb[b]++] = e;
		if (cd < 1.0 / 64) {
			es->skipped++;
			continue;
		}
		err[m++] = e;
	}
	es->n = (long)m;
	es->med = pctl(err, m, 0.5);
	es->p95 = pctl(err, m, 0.95);
	es->max = m ? err[m - 1] : NAN;
	for (b = 0; b < 5; b++) {
		if (bins) {
			bins[b][0] = nb[b] ? pctl(berr[b], nb[b], 0.5) : NAN;
			bins[b][1] = (double)nb[b];
		}
		free(berr[b]);
	}
	free(err);
}

/* ---- tests ------------------------------------------------------------------------- */

static const int curv_modes[5] = {
	PL_ANALYSIS_GAUSS, PL_ANALYSIS_MEAN, PL_ANALYSIS_KMIN, PL_ANALYSIS_KMAX, PL_ANALYSIS_RADIUS
};

static void test_accuracy_own_st(void)
{
	int mi, k;
	for (mi = 0; mi < 3; mi++) {
		model *md = &tea[mi];
		if (!md->ok) {
			CHECK(md->ok);
			continue;
		}
		for (k = 0; k < 5; k++) {
			pl_analysis an;
			capture c;
			errstats es;
			double bins[5][2];
			int err;
			pl_analysis_default(&an, (pl_analysis_mode)curv_modes[k]);
			an.unit_log2 = md->k;
			cap_init(&c, W, H);
			err = render(&md->fs.scene, &md->view, &pl_method_zbuffer, &an, PL_ORDER_RASTER, &c,
			             NULL, NULL);
			CHECK_EQ(err, 0);
			CHECK(c.have_value);
			measure(md, &c, curv_modes[k], NULL, NULL, 1, &es, bins);
			printf("  %-8s %-6s own (s,t): %ld px, relative error median %.2e p95 %.2e max %.2e"
			       " (%ld px within 1/64 of a collapsed edge left out, %ld without value)\n",
			       md->name, pl_analysis_name((pl_analysis_mode)curv_modes[k]), es.n, es.med,
			       es.p95, es.max, es.skipped, es.none);
			if (k == 0 || k == 1)
				printf("  %-8s %-6s by distance to a collapsed edge: <2^-10 %.1e (%g px), "
				       "<2^-8 %.1e (%g), <2^-6 %.1e (%g), <2^-4 %.1e (%g), beyond %.1e (%g)\n",
				       md->name, pl_analysis_name((pl_analysis_mode)curv_modes[k]), bins[0][0],
				       bins[0][1], bins[1][0], bins[1][1], bins[2][0], bins[2][1], bins[3][0],
				       bins[3][1], bins[4][0], bins[4][1]);
			CHECK(es.n > 1000);
			CHECK_MSG(es.med < 0.01, "%s %s median %.3g", md->name,
			          pl_analysis_name((pl_analysis_mode)curv_modes[k]), es.med);
			CHECK_MSG(es.p95 < 0.05, "%s %s p95 %.3g", md->name,
			          pl_analysis_name((pl_analysis_mode)curv_modes[k]), es.p95);
			cap_free(&c);
		}
	}
}

static void test_accuracy_raycast(void)
{
	int mi, k, mt;
	/* the per-pixel method (its (s, t) solve for the pixel centre) when the build
	** has it: asserted; Catmull (piece centres) and the z-buffer (interpolated over
	** a diced cell) are printed */
	const pl_method *methods[3] = { pl_method_find("pixel"), &pl_method_catmull, &pl_method_zbuffer };
	for (mi = 0; mi < 3; mi++) {
		model *md = &tea[mi];
		rc_image ref;
		unsigned char *away;
		if (!md->ok)
			continue;
		if (rc_render(&md->rs, &md->rcam, &ref)) {
			CHECK(0);
			continue;
		}
		away = malloc((size_t)W * H);
		rc_border_mask(&ref, away);
		for (mt = 0; mt < 3; mt++)
			for (k = 0; k < 5; k++) {
				pl_analysis an;
				capture c;
				errstats es;
				int err;
				if (!methods[mt] || (mt > 0 && k > 1))
					continue;
				pl_analysis_default(&an, (pl_analysis_mode)curv_modes[k]);
				an.unit_log2 = md->k;
				cap_init(&c, W, H);
				err = render(&md->fs.scene, &md->view, methods[mt], &an, PL_ORDER_RASTER, &c,
				             NULL, NULL);
				CHECK_EQ(err, 0);
				measure(md, &c, curv_modes[k], &ref, away, 1, &es, NULL);
				printf("  %-8s %-6s %-7s vs ray cast (s,t): %ld px, relative error median %.2e"
				       " p95 %.2e\n", md->name, pl_analysis_name((pl_analysis_mode)curv_modes[k]),
				       pl_method_name(methods[mt]), es.n, es.med, es.p95);
				if (mt == 0) {
					CHECK_MSG(es.med < 0.01, "%s %s median %.3g", md->name,
					          pl_analysis_name((pl_analysis_mode)curv_modes[k]), es.med);
					CHECK_MSG(es.p95 < 0.05, "%s %s p95 %.3g", md->name,
					          pl_analysis_name((pl_analysis_mode)curv_modes[k]), es.p95);
				}
				cap_free(&c);
			}
		free(away);
		rc_image_free(&ref);
	}
}

static void test_draft_isophote(void)
{
	int mi, k;
	static const int modes[2] = { PL_ANALYSIS_DRAFT, PL_ANALYSIS_ISOPHOTE };
	for (mi = 0; mi < 3; mi++) {
		model *md = &tea[mi];
		if (!md->ok)
			continue;
		for (k = 0; k < 2; k++) {
			pl_analysis an;
			capture c;
			errstats es;
			pl_analysis_default(&an, (pl_analysis_mode)modes[k]);
			an.unit_log2 = md->k;
			cap_init(&c, W, H);
			CHECK_EQ(render(&md->fs.scene, &md->view, &pl_method_zbuffer, &an, PL_ORDER_RASTER,
			                &c, NULL, NULL), 0);
			measure(md, &c, modes[k], NULL, NULL, 0, &es, NULL);
			printf("  %-8s %-8s own (s,t): %ld px, absolute error median %.2e p95 %.2e max %.2e %s\n",
			       md->name, pl_analysis_name((pl_analysis_mode)modes[k]), es.n, es.med, es.p95,
			       es.max, k == 0 ? "deg" : "");
			CHECK(es.n > 1000);
			/* the normal's own precision (Q16 tangents): ~1e-5 rad typical */
			CHECK_MSG(es.p95 < (k == 0 ? 2e-3 : 2e-5), "%s p95 %.3g", md->name, es.p95);
			CHECK_MSG(es.max < (k == 0 ? 2e-2 : 5e-4), "%s max %.3g", md->name, es.max);
			cap_free(&c);
		}
	}
}

/* Where fixed point stops being enough: the teapot's lid knob from 0.1 units
** above, its four top patches meeting at the apex (an edge of each collapsed to a
** point), errors by parameter distance to the collapsed edge (printed for the
** README). */
static void test_degenerate_knob(void)
{
	static const double e[3] = { 0.02, -0.05, 3.25 }, at[3] = { 0, 0, 3.15 }, u[3] = { 0, 0, 1 };
	model md;
	int k;
	if (load_model(&md, "knob", "tests/data/teapot.bpt", e, at, u)) {
		CHECK(0);
		return;
	}
	for (k = 0; k < 2; k++) {
		pl_analysis an;
		capture c;
		errstats es;
		double bins[5][2];
		pl_analysis_default(&an, (pl_analysis_mode)curv_modes[k]);
		an.unit_log2 = md.k;
		cap_init(&c, W, H);
		CHECK_EQ(render(&md.fs.scene, &md.view, &pl_method_zbuffer, &an, PL_ORDER_RASTER, &c, NULL, NULL), 0);
		measure(&md, &c, curv_modes[k], NULL, NULL, 1, &es, bins);
		printf("  knob     %-6s own (s,t): %ld px beyond 1/64, median %.1e p95 %.1e; by distance to the "
		       "collapsed edge: <2^-10 %.1e (%g px), <2^-8 %.1e (%g), <2^-6 %.1e (%g), <2^-4 %.1e (%g), "
		       "beyond %.1e (%g)\n", pl_analysis_name((pl_analysis_mode)curv_modes[k]), es.n, es.med,
		       es.p95, bins[0][0], bins[0][1], bins[1][0], bins[1][1], bins[2][0], bins[2][1], bins[3][0],
		       bins[3][1], bins[4][0], bins[4][1]);
		CHECK(es.n > 1000);
		CHECK(es.med < 0.01 && es.p95 < 0.05);
		/* within 2^-10 of the apex: the value 2^-9 out (analysis.c) */
		CHECK(bins[0][1] > 10 && bins[0][0] < 0.05);
		cap_free(&c);
	}
	pl_file_scene_free(&md.fs);
	rc_scene_free(&md.rs);
}

/* ---- the continuity model ---------------------------------------------------------- */

#define CW 480
#define CH 300

static int load_cont(model *md)
{
	static const double e[3] = { 2.5, -3.0, 2.4 }, a[3] = { 2.5, 0.75, 0.25 }, u[3] = { 0, 0, 1 };
	if (load_model(md, "continuity", "tests/data/continuity.bpt", e, a, u))
		return -1;
	md->view.width = CW;
	md->view.height = CH;
	return rc_camera_from_view(&md->rcam, &md->view);
}

/* Catmull: patches directly, (s, t) of sub-pixel pieces (the model has 5 patches). */
static const pl_method *st_method(void)
{
	return &pl_method_catmull;
}

/* Border e of patch id nearest to (s, t). */
static int nearest_border(double s, double t)
{
	double d[4];
	int e, b = 0;
	d[0] = t; d[1] = 1 - s; d[2] = 1 - t; d[3] = s;
	for (e = 1; e < 4; e++)
		if (d[e] < d[b])
			b = e;
	return b;
}

static void test_continuity_classes(void)
{
	model md;
	pl_analysis an;
	capture c;
	uint8_t *frame = malloc((size_t)CW * CH * 3);
	long count[6][4][5];
	/* expected class of border e of patch id (1-based): 0 = not shared */
	static const int want[6][4] = {
		{ 0, 0, 0, 0 }, { 0, 1, 0, 0 }, { 0, 2, 0, 1 }, { 0, 3, 0, 2 }, { 0, 4, 0, 3 }, { 0, 0, 0, 4 }
	};
	static const uint8_t rgb[5][3] = {
		{ 0, 0, 0 }, { 0x1a, 0xc8, 0x1a }, { 0xff, 0xd8, 0x00 }, { 0xe8, 0x10, 0x10 }, { 0xe8, 0x10, 0x10 }
	};
	size_t i;
	int id, e, k, colour_bad = 0;
	long stray = 0;
	memset(count, 0, sizeof count);
	CHECK(load_cont(&md) == 0);
	if (!md.ok || !frame)
		return;
	pl_analysis_default(&an, PL_ANALYSIS_CONTINUITY);
	an.unit_log2 = md.k;
	an.legend = 0;
	cap_init(&c, CW, CH);
	CHECK_EQ(render(&md.fs.scene, &md.view, st_method(), &an, PL_ORDER_RASTER, &c, frame, NULL), 0);
	for (i = 0; i < (size_t)CW * CH; i++) {
		int64_t v = c.val[i];
		int cls;
		if (!c.id[i] || c.id[i] > 5 || v == PL_ANALYSIS_NONE)
			continue;
		cls = (int)(v / PL_ANALYSIS_ONE);
		if (cls < 0 || cls > 4) {
			CHECK(cls >= 0 && cls <= 4);
			continue;
		}
		/* the nearest shared border (a line pixel near a corner is also near an
		** unshared one); pixels far from all of them are strays */
		{
			double sv = c.st[2 * i], tv = c.st[2 * i + 1], d[4], best = 2;
			int b;
			d[0] = tv; d[1] = 1 - sv; d[2] = 1 - tv; d[3] = sv;
			e = nearest_border(sv, tv);
			for (b = 0; b < 4; b++)
				if (want[c.id[i]][b] && d[b] < best) {
					best = d[b];
					e = b;
				}
			if (cls && best > 0.1)
				stray++;
		}
		count[c.id[i]][e][cls]++;
		if (cls && memcmp(frame + 3 * i, rgb[cls], 3) != 0)
			colour_bad++;
	}
	for (id = 1; id <= 5; id++)
		for (e = 0; e < 4; e++) {
			long n = 0, right;
			for (k = 1; k <= 4; k++)
				n += count[id][e][k];
			right = want[id][e] ? count[id][e][want[id][e]] : 0;
			printf("  continuity patch %d border %d: %ld line px (class 1..4: %ld %ld %ld %ld), want %d\n",
			       id, e, n, count[id][e][1], count[id][e][2], count[id][e][3], count[id][e][4],
			       want[id][e]);
			if (want[id][e]) {
				CHECK_MSG(n > 20, "patch %d border %d: %ld line pixels", id, e, n);
				CHECK_MSG(right == n, "patch %d border %d: %ld of %ld in class %d", id, e, right, n,
				          want[id][e]);
			} else {
				CHECK_MSG(n == 0, "patch %d border %d (not shared): %ld line pixels", id, e, n);
			}
		}
	CHECK_EQ(colour_bad, 0);
	CHECK_EQ(stray, 0);
	cap_free(&c);
	free(frame);
	pl_file_scene_free(&md.fs);
	rc_scene_free(&md.rs);
}

/* Zebra across the borders of the continuity model: on rows crossing the strip,
** the stripe angle phi (raw value) just left and right of each border,
** extrapolated linearly from 3 pixels on each side to the border: its jump and the
** change of its slope (relative). G2: neither; G1: the slope changes (a kink in
** the stripes); G0: phi jumps. */
static void test_zebra_borders(void)
{
	model md;
	pl_analysis an;
	capture c;
	double jumps[4][64], slopes[4][64], ref[4][64];
	int nb[4] = { 0, 0, 0, 0 }, b, y;
	CHECK(load_cont(&md) == 0);
	if (!md.ok)
		return;
	pl_analysis_default(&an, PL_ANALYSIS_ZEBRA);
	an.unit_log2 = md.k;
	an.legend = 0;
	pl_file_dir_to_working(&md.fs, (const double[3]){ 0, 1, 0 }, &an.lines);
	cap_init(&c, CW, CH);
	CHECK_EQ(render(&md.fs.scene, &md.view, st_method(), &an, PL_ORDER_RASTER, &c, NULL, NULL), 0);
	for (y = CH / 4; y < 3 * CH / 4; y += 4) {
		int x;
		for (x = 4; x + 5 < CW; x++) {
			size_t i = (size_t)y * CW + (size_t)x;
			int id = c.id[i], k;
			double pl[4], pr[4], sl, sr, xb, fl, fr, d;
			if (id < 1 || id > 4 || c.id[i + 1] != id + 1 || nb[id - 1] >= 64)
				continue;
			/* x is the last pixel of patch id, x + 1 the first of id + 1 */
			for (k = 0; k < 4; k++) {
				if (c.id[i - (size_t)k] != id || c.id[i + 1 + (size_t)k] != id + 1)
					break;
				pl[k] = (double)c.val[i - (size_t)k] / 4294967296.0;
				pr[k] = (double)c.val[i + 1 + (size_t)k] / 4294967296.0;
			}
			if (k < 4)
				continue;
			/* unwrap around +-180 */
			for (k = 1; k < 4; k++) {
				while (pl[k] - pl[k - 1] > 180) pl[k] -= 360;
				while (pl[k] - pl[k - 1] < -180) pl[k] += 360;
				while (pr[k] - pr[k - 1] > 180) pr[k] -= 360;
				while (pr[k] - pr[k - 1] < -180) pr[k] += 360;
			}
			sl = (pl[0] - pl[3]) / 3;
			sr = (pr[3] - pr[0]) / 3;
			xb = 0.5;
			fl = pl[0] + sl * xb;
			fr = pr[0] - sr * xb;
			d = fr - fl;
			while (d > 180) d -= 360;
			while (d < -180) d += 360;
			b = id - 1;
			jumps[b][nb[b]] = fabs(d);
			slopes[b][nb[b]] = fabs(sl - sr) / fmax(fabs(sl), fabs(sr));
			ref[b][nb[b]] = fmax(fabs(sl), fabs(sr));
			nb[b]++;
		}
	}
	{
		double j[4], sc[4], r[4];
		for (b = 0; b < 4; b++) {
			j[b] = pctl(jumps[b], (size_t)nb[b], 0.5);
			sc[b] = pctl(slopes[b], (size_t)nb[b], 0.5);
			r[b] = pctl(ref[b], (size_t)nb[b], 0.5);
			printf("  zebra border %d|%d (%s): %d rows, phase jump median %.3f deg (slope %.3f deg/px), "
			       "slope change %.1f %%\n", b + 1, b + 2,
			       b == 0 ? "G2" : b == 1 ? "G1 only" : b == 2 ? "G0 kink" : "gap", nb[b], j[b], r[b],
			       100 * sc[b]);
			if (b < 3)    /* the gap shows background between the patches on most rows */
				CHECK(nb[b] >= 10);
		}
		/* G2: continuous phase (within half a pixel's worth) and slope */
		CHECK_MSG(j[0] < 0.5 * r[0], "G2 jump %.3f", j[0]);
		CHECK_MSG(sc[0] < 0.1, "G2 slope change %.3f", sc[0]);
		/* G1: continuous phase, the slope jumps */
		CHECK_MSG(j[1] < 0.5 * r[1], "G1 jump %.3f", j[1]);
		CHECK_MSG(sc[1] > 0.2, "G1 slope change %.3f", sc[1]);
		/* G0 kink: the phase jumps by many pixels' worth */
		CHECK_MSG(j[2] > 5 * r[2] && j[2] > 5, "kink jump %.3f", j[2]);
	}
	cap_free(&c);
	pl_file_scene_free(&md.fs);
	rc_scene_free(&md.rs);
}

/* ---- pipeline properties ------------------------------------------------------------ */

static int frames_equal_rows(const uint8_t *a, const uint8_t *b, int w, int y0, int y1)
{
	return memcmp(a + (size_t)y0 * w * 3, b + (size_t)y0 * w * 3, (size_t)(y1 - y0) * w * 3) == 0;
}

static void test_legend_and_orders(void)
{
	model *md = &tea[0];
	pl_analysis an;
	uint8_t *f0 = malloc((size_t)W * H * 3), *f1 = malloc((size_t)W * H * 3),
	        *f2 = malloc((size_t)W * H * 3);
	int m, y, first = H, differ = 0;
	if (!md->ok || !f0 || !f1 || !f2)
		return;
	for (m = PL_ANALYSIS_GAUSS; m < PL_ANALYSIS_COUNT; m++) {
		pl_analysis_default(&an, (pl_analysis_mode)m);
		an.unit_log2 = md->k;
		CHECK_EQ(render(&md->fs.scene, &md->view, &pl_method_zbuffer, &an, PL_ORDER_RASTER, NULL, f0, NULL), 0);
		CHECK_EQ(render(&md->fs.scene, &md->view, &pl_method_zbuffer, &an, PL_ORDER_INTERLACED, NULL, f1, NULL), 0);
		CHECK_MSG(memcmp(f0, f1, (size_t)W * H * 3) == 0, "%s: interlaced differs",
		          pl_analysis_name((pl_analysis_mode)m));
		an.legend = 0;
		CHECK_EQ(render(&md->fs.scene, &md->view, &pl_method_zbuffer, &an, PL_ORDER_RASTER, NULL, f2, NULL), 0);
		/* the legend only touches the bottom rows */
		for (y = 0; y < H; y++)
			if (!frames_equal_rows(f0, f2, W, y, y + 1)) {
				if (y < first)
					first = y;
				differ = 1;
			}
		CHECK_MSG(differ, "%s: no legend", pl_analysis_name((pl_analysis_mode)m));
		CHECK_MSG(first >= H - 32, "%s: legend from row %d", pl_analysis_name((pl_analysis_mode)m), first);
		differ = 0;
		first = H;
	}
	free(f0);
	free(f1);
	free(f2);
}

/* Polygons keep their shading, their raw value is NONE, like the background. */
static void test_polygons_and_background(void)
{
	pl_file_scene fs;
	pl_file_msg msg;
	const char *paths[1] = { "tests/data/cube.obj" };
	pl_view v;
	pl_analysis an;
	capture c;
	uint8_t *f0 = malloc((size_t)W * H * 3), *f1 = malloc((size_t)W * H * 3);
	size_t i, none = 0;
	if (!f0 || !f1 || pl_file_load(&fs, paths, 1, &msg)) {
		CHECK(0);
		return;
	}
	pl_view_fit(&v, &fs.scene, W, H);
	pl_analysis_default(&an, PL_ANALYSIS_GAUSS);
	an.legend = 0;
	cap_init(&c, W, H);
	CHECK_EQ(render(&fs.scene, &v, &pl_method_zbuffer, &an, PL_ORDER_RASTER, &c, f0, NULL), 0);
	CHECK_EQ(render(&fs.scene, &v, &pl_method_zbuffer, NULL, PL_ORDER_RASTER, NULL, f1, NULL), 0);
	CHECK(memcmp(f0, f1, (size_t)W * H * 3) == 0);
	for (i = 0; i < (size_t)W * H; i++)
		none += c.val[i] == PL_ANALYSIS_NONE;
	CHECK_EQ(none, (size_t)W * H);
	CHECK(c.have_value);
	cap_free(&c);
	/* background of the teapot: NONE; every patch pixel has a value */
	if (tea[0].ok) {
		size_t bg_bad = 0, fg_none = 0;
		pl_analysis_default(&an, PL_ANALYSIS_MEAN);
		an.unit_log2 = tea[0].k;
		cap_init(&c, W, H);
		CHECK_EQ(render(&tea[0].fs.scene, &tea[0].view, &pl_method_zbuffer, &an, PL_ORDER_INTERLACED, &c,
		                NULL, NULL), 0);
		for (i = 0; i < (size_t)W * H; i++) {
			if (!c.id[i] && c.val[i] != PL_ANALYSIS_NONE)
				bg_bad++;
			if (c.id[i] && c.val[i] == PL_ANALYSIS_NONE)
				fg_none++;
		}
		CHECK_EQ(bg_bad, 0);
		CHECK_EQ(fg_none, 0);
		for (i = 0; i < (size_t)H; i++)
			CHECK_EQ(c.seen[i], 1);
		cap_free(&c);
	}
	free(f0);
	free(f1);
	pl_file_scene_free(&fs);
}

static void test_arguments(void)
{
	model *md = &tea[0];
	pl_analysis an;
	pl_render_opts o;
	pl_mem mem;
	pl_port port;
	pl_arena arena;
	uint8_t fb[64 * 48 * 3];
	size_t bytes;
	void *buf;
	pl_view v;
	if (!md->ok)
		return;
	v = md->view;
	v.width = 64;
	v.height = 48;
	CHECK_EQ(pl_analysis_find("gauss"), PL_ANALYSIS_GAUSS);
	CHECK_EQ(pl_analysis_find("nope"), -1);
	CHECK(strcmp(pl_analysis_name(PL_ANALYSIS_CONTINUITY), "continuity") == 0);
	CHECK(pl_analysis_name(PL_ANALYSIS_COUNT) == NULL);
	pl_mem_init(&mem, fb, 64 * 3, 64, 48, PL_FMT_RGB888, PL_ORDER_RASTER, &port);
	pl_render_opts_default(&o);
	o.method = &pl_method_zbuffer;
	o.analysis = &an;
	pl_analysis_default(&an, (pl_analysis_mode)99);
	CHECK_EQ(pl_render_arena_bytes(&md->fs.scene, &v, &o, &port, &bytes), PL_ERR_ARG);
	pl_analysis_default(&an, PL_ANALYSIS_DRAFT);
	an.draft_deg = 90 * PL_Q16_ONE;
	CHECK_EQ(pl_render_arena_bytes(&md->fs.scene, &v, &o, &port, &bytes), PL_ERR_ARG);
	pl_analysis_default(&an, PL_ANALYSIS_GAUSS);
	an.pct = 41;
	CHECK_EQ(pl_render_arena_bytes(&md->fs.scene, &v, &o, &port, &bytes), PL_ERR_ARG);
	/* the arena figure is enough, a byte less of the analysis' own is not */
	for (an.mode = PL_ANALYSIS_GAUSS; an.mode < PL_ANALYSIS_COUNT; an.mode++) {
		an.pct = 0;
		CHECK_EQ(pl_render_arena_bytes(&md->fs.scene, &v, &o, &port, &bytes), 0);
		buf = malloc(bytes);
		pl_arena_init(&arena, buf, bytes);
		CHECK_EQ(pl_render(&md->fs.scene, &v, &o, &port, &arena, NULL), 0);
		pl_arena_init(&arena, buf, 256);
		CHECK_EQ(pl_render(&md->fs.scene, &v, &o, &port, &arena, NULL), PL_ERR_NOMEM);
		free(buf);
	}
	/* OFF: no values, the plain picture */
	pl_analysis_default(&an, PL_ANALYSIS_OFF);
	CHECK_EQ(pl_render_arena_bytes(&md->fs.scene, &v, &o, &port, &bytes), 0);
}


/* The options through the library: a fixed range changes colours, never the raw
** values; the pull direction and the draft split change the draft picture (the
** pull its values too); the continuity tolerances reclassify borders. */
static void test_api_options(void)
{
	model *md = &tea[0], cm;
	pl_analysis an;
	capture c0, c1;
	uint8_t *f0 = malloc((size_t)W * H * 3), *f1 = malloc((size_t)W * H * 3);
	size_t i, vdiff = 0;
	if (!md->ok || !f0 || !f1 || cap_init(&c0, W, H) || cap_init(&c1, W, H)) {
		CHECK(0);
		return;
	}
	/* --range: colours only */
	pl_analysis_default(&an, PL_ANALYSIS_MEAN);
	an.unit_log2 = md->k;
	CHECK_EQ(render(&md->fs.scene, &md->view, &pl_method_zbuffer, &an, PL_ORDER_RASTER, &c0, f0, NULL), 0);
	an.lo = -2 * PL_ANALYSIS_ONE;
	an.hi = 2 * PL_ANALYSIS_ONE;
	CHECK_EQ(render(&md->fs.scene, &md->view, &pl_method_zbuffer, &an, PL_ORDER_RASTER, &c1, f1, NULL), 0);
	CHECK(memcmp(f0, f1, (size_t)W * H * 3) != 0);
	CHECK(memcmp(c0.val, c1.val, (size_t)W * H * sizeof *c0.val) == 0);
	/* pull direction: other values; draft split: same values, other bands */
	pl_analysis_default(&an, PL_ANALYSIS_DRAFT);
	an.unit_log2 = md->k;
	an.pull = pl_vec3_make(0, 0, PL_Q16_ONE);
	CHECK_EQ(render(&md->fs.scene, &md->view, &pl_method_zbuffer, &an, PL_ORDER_RASTER, &c0, f0, NULL), 0);
	an.pull = pl_vec3_make(PL_Q16_ONE, 0, 0);
	CHECK_EQ(render(&md->fs.scene, &md->view, &pl_method_zbuffer, &an, PL_ORDER_RASTER, &c1, f1, NULL), 0);
	for (i = 0; i < (size_t)W * H; i++)
		vdiff += c0.val[i] != c1.val[i];
	CHECK_MSG(vdiff > 1000, "pull: %zu values differ", vdiff);
	an.draft_deg = 30 * PL_Q16_ONE;
	CHECK_EQ(render(&md->fs.scene, &md->view, &pl_method_zbuffer, &an, PL_ORDER_RASTER, &c0, f0, NULL), 0);
	CHECK(memcmp(c0.val, c1.val, (size_t)W * H * sizeof *c0.val) == 0);
	CHECK(memcmp(f0, f1, (size_t)W * H * 3) != 0);
	cap_free(&c0);
	cap_free(&c1);
	/* continuity: a G1 tolerance of 89 degrees and a G2 tolerance of 20
	** (relative) pass the kink and the G1-only border as G2 (classes 3, 2 -> 1);
	** the gap stays a gap (G0 unchanged) */
	CHECK(load_cont(&cm) == 0);
	if (cm.ok && cap_init(&c0, CW, CH) == 0 && cap_init(&c1, CW, CH) == 0) {
		long cls0[5] = { 0 }, cls1[5] = { 0 };
		pl_analysis_default(&an, PL_ANALYSIS_CONTINUITY);
		an.unit_log2 = cm.k;
		an.legend = 0;
		CHECK_EQ(render(&cm.fs.scene, &cm.view, st_method(), &an, PL_ORDER_RASTER, &c0, NULL, NULL), 0);
		an.g2 = 20 * PL_Q16_ONE;
		an.g1_deg = 89 * PL_Q16_ONE;
		CHECK_EQ(render(&cm.fs.scene, &cm.view, st_method(), &an, PL_ORDER_RASTER, &c1, NULL, NULL), 0);
		for (i = 0; i < (size_t)CW * CH; i++) {
			int64_t a = c0.val[i], b = c1.val[i];
			if (a != PL_ANALYSIS_NONE && a >= 0 && a <= 4 * PL_ANALYSIS_ONE)
				cls0[a / PL_ANALYSIS_ONE]++;
			if (b != PL_ANALYSIS_NONE && b >= 0 && b <= 4 * PL_ANALYSIS_ONE)
				cls1[b / PL_ANALYSIS_ONE]++;
		}
		printf("  continuity line pixels G2/G1/kink/gap: default %ld/%ld/%ld/%ld, "
		       "G1 89 deg and G2 20: %ld/%ld/%ld/%ld\n", cls0[1], cls0[2], cls0[3], cls0[4], cls1[1],
		       cls1[2], cls1[3], cls1[4]);
		CHECK(cls0[2] > 100 && cls0[3] > 100 && cls1[2] == 0 && cls1[3] == 0);
		CHECK(cls1[1] >= cls0[1] + cls0[2] + cls0[3] - 10);
		CHECK(cls1[4] > 100 && labs(cls1[4] - cls0[4]) <= 10);
		cap_free(&c0);
		cap_free(&c1);
	}
	if (cm.ok) {
		pl_file_scene_free(&cm.fs);
		rc_scene_free(&cm.rs);
	}
	free(f0);
	free(f1);
}

/* plrender with args (output to /dev/null): its exit status. */
static int plr(const char *args)
{
	const char *dir = getenv("PL_BIN");
	char cmd[2048];
	int st;
	snprintf(cmd, sizeof cmd, "%s/plrender %s --no-progress >/dev/null 2>/tmp/pl_ana_cli_%d.txt",
	         dir ? dir : "build/bin", args, (int)getpid());
	st = system(cmd);
	return st == -1 ? -1 : WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* Bytes of two files (size, and how many differ; -1 when unreadable). */
static long file_diff(const char *a, const char *b)
{
	FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
	long n = 0;
	int ca, cb;
	if (!fa || !fb) {
		if (fa)
			fclose(fa);
		if (fb)
			fclose(fb);
		return -1;
	}
	do {
		ca = fgetc(fa);
		cb = fgetc(fb);
		n += ca != cb;
	} while (ca != EOF && cb != EOF);
	fclose(fa);
	fclose(fb);
	return n;
}

/* Every analysis option through plrender: each mode renders and differs from
** plain shading; each option changes the picture; bad values are usage errors
** (exit 2). */
static void test_cli_options(void)
{
	static const char *const scene = "tests/data/teapot.bpt --size 96x72 --algo zbuffer";
	static const char *const cont = "tests/data/continuity.bpt --size 96x72 --algo zbuffer";
	static const struct { const char *a, *b; } pairs[] = {
		/* same scene, two settings of one option: the pictures differ */
		{ "--analysis mean", "--analysis mean --range -2,2" },
		{ "--analysis gauss", "--analysis gauss --pct 30" },
		{ "--analysis gauss", "--analysis gauss --no-legend" },
		{ "--analysis draft --pull 0,0,1", "--analysis draft --pull 1,0,0" },
		{ "--analysis draft --draft 2", "--analysis draft --draft 30" },
		{ "--analysis zebra --lines 0,1,0", "--analysis zebra --lines 1,0,1" },
		{ "--analysis zebra --stripe 8", "--analysis zebra --stripe 30" },
		{ "--analysis highlight --stripe 0.5", "--analysis highlight --stripe 2" },
		{ "--analysis isophote --bands 4", "--analysis isophote --bands 40" },
	};
	static const char *const bad[] = {
		"--analysis nope", "--range 2,1", "--range x", "--pct 50", "--pull 0,0,0", "--draft 95",
		"--lines 0,0,0", "--stripe -1", "--bands 0", "--cont-tol 0,0.5,0.05", "--cont-tol 0.001,95,0.05",
		"--border-px -1", "--analysis gauss --analysis-out /tmp/x.png",
	};
	char a[1024], b[1024], fa[128], fb[128];
	const char *dir = getenv("PL_BIN");
	unsigned i;
	int m, pid = (int)getpid();
	snprintf(a, sizeof a, "%s/plrender", dir ? dir : "build/bin");
	if (access(a, X_OK) != 0) {
		printf("  (plrender not found at %s: CLI options skipped)\n", a);
		return;
	}
	snprintf(fa, sizeof fa, "/tmp/pl_ana_cli_a_%d.ppm", pid);
	snprintf(fb, sizeof fb, "/tmp/pl_ana_cli_b_%d.ppm", pid);
	snprintf(a, sizeof a, "%s -o %s", scene, fb);
	CHECK_EQ(plr(a), 0);
	for (m = PL_ANALYSIS_GAUSS; m < PL_ANALYSIS_COUNT; m++) {
		long d;
		snprintf(a, sizeof a, "%s --analysis %s -o %s", scene, pl_analysis_name((pl_analysis_mode)m), fa);
		CHECK_MSG(plr(a) == 0, "%s", a);
		d = file_diff(fa, fb);
		CHECK_MSG(d > 100, "--analysis %s: %ld bytes differ from plain shading",
		          pl_analysis_name((pl_analysis_mode)m), d);
	}
	for (i = 0; i < sizeof pairs / sizeof pairs[0]; i++) {
		long d;
		snprintf(a, sizeof a, "%s %s -o %s", scene, pairs[i].a, fa);
		snprintf(b, sizeof b, "%s %s -o %s", scene, pairs[i].b, fb);
		CHECK_MSG(plr(a) == 0 && plr(b) == 0, "%s / %s", pairs[i].a, pairs[i].b);
		d = file_diff(fa, fb);
		CHECK_MSG(d > 20, "'%s' against '%s': %ld bytes differ", pairs[i].a, pairs[i].b, d);
	}
	/* continuity thresholds and line width on the continuity model */
	snprintf(a, sizeof a, "%s --analysis continuity -o %s", cont, fa);
	snprintf(b, sizeof b, "%s --analysis continuity --cont-tol 0.001,0.5,20 -o %s", cont, fb);
	CHECK(plr(a) == 0 && plr(b) == 0 && file_diff(fa, fb) > 20);
	snprintf(b, sizeof b, "%s --analysis continuity --border-px 3 -o %s", cont, fb);
	CHECK(plr(b) == 0 && file_diff(fa, fb) > 20);
	for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		int st;
		snprintf(a, sizeof a, "%s %s -o %s", scene, bad[i], fa);
		st = plr(a);
		CHECK_MSG(st == 2, "'%s': exit %d, not a usage error", bad[i], st);
	}
	remove(fa);
	remove(fb);
	snprintf(a, sizeof a, "/tmp/pl_ana_cli_%d.txt", pid);
	remove(a);
}

/* plrender --analysis-out: a PFM with the aux values, NaN on the background. */
static void test_cli_pfm(void)
{
	const char *dir = getenv("PL_BIN");
	char cmd[1024], exe[512];
	FILE *f;
	char magic[3] = { 0 };
	int w = 0, h = 0, nan_bg = 1, match = 1;
	double scale = 0;
	float *v;
	capture c;
	pl_analysis an;
	size_t i;
	snprintf(exe, sizeof exe, "%s/plrender", dir ? dir : "build/bin");
	if (access(exe, X_OK) != 0 || !tea[0].ok) {
		printf("  (plrender not found at %s: PFM test skipped)\n", exe);
		return;
	}
	snprintf(cmd, sizeof cmd, "%s tests/data/teapot.bpt --size %dx%d --eye 0,-8,4 --at 0,0,1.2 "
	         "--up 0,0,1 --fov 35 --algo zbuffer --analysis kmax --analysis-out /tmp/pl_ana_%d.pfm "
	         "--no-progress", exe, W, H, (int)getpid());
	CHECK_EQ(system(cmd), 0);
	snprintf(cmd, sizeof cmd, "/tmp/pl_ana_%d.pfm", (int)getpid());
	f = fopen(cmd, "rb");
	CHECK(f != NULL);
	if (!f)
		return;
	CHECK(fscanf(f, "%2s %d %d %lf", magic, &w, &h, &scale) == 4);
	fgetc(f);
	CHECK(strcmp(magic, "Pf") == 0);
	CHECK_EQ(w, W);
	CHECK_EQ(h, H);
	CHECK(scale == -1.0);
	v = malloc((size_t)W * H * sizeof *v);
	CHECK(fread(v, sizeof *v, (size_t)W * H, f) == (size_t)W * H);
	fclose(f);
	remove(cmd);
	/* the same frame through the library; PFM rows run bottom-up */
	pl_analysis_default(&an, PL_ANALYSIS_KMAX);
	an.unit_log2 = tea[0].k;
	cap_init(&c, W, H);
	render(&tea[0].fs.scene, &tea[0].view, &pl_method_zbuffer, &an, PL_ORDER_RASTER, &c, NULL, NULL);
	for (i = 0; i < (size_t)W * H; i++) {
		size_t y = i / W, x = i % W;
		float p = v[(H - 1 - y) * W + x];
		if (c.val[i] == PL_ANALYSIS_NONE) {
			if (!isnan(p))
				nan_bg = 0;
		} else if (fabs(p - (double)c.val[i] / 4294967296.0) > 1e-6 * fabs(p) + 1e-9) {
			match = 0;
		}
	}
	CHECK(nan_bg);
	CHECK(match);
	free(v);
	cap_free(&c);
}

int main(void)
{
	int i;
	if (access("tests/data/teapot.bpt", R_OK) != 0 && chdir("..") != 0)
		return 1;
	setup_models();
	RUN(test_continuity_classes);
	RUN(test_zebra_borders);
	RUN(test_legend_and_orders);
	RUN(test_polygons_and_background);
	RUN(test_arguments);
	RUN(test_cli_pfm);
	RUN(test_api_options);
	RUN(test_cli_options);
	RUN(test_accuracy_own_st);
	RUN(test_degenerate_knob);
	RUN(test_draft_isophote);
	RUN(test_accuracy_raycast);
	for (i = 0; i < 3; i++) {
		pl_file_scene_free(&tea[i].fs);
		rc_scene_free(&tea[i].rs);
	}
	return pl_test_report();
}
