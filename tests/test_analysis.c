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
** < 1 %, 95th percentile < 5 %; (b) is asserted for catmull (its (s, t) is the
** centre of a sub-pixel piece) and printed for the z-buffer (dice 8: (s, t)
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
				if (!methods[mt] || (mt == 2 && k > 1))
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

int main(void)
{
	int i;
	if (access("tests/data/teapot.bpt", R_OK) != 0 && chdir("..") != 0)
		return 1;
	setup_models();
	RUN(test_accuracy_own_st);
	RUN(test_draft_isophote);
	RUN(test_accuracy_raycast);
	for (i = 0; i < 3; i++) {
		pl_file_scene_free(&tea[i].fs);
		rc_scene_free(&tea[i].rs);
	}
	return pl_test_report();
}
