/* Shadows (Coviak 1981, 3.2.2 Williams; 5.1 Catmull's shadow patches) measured
** against exact shadow rays.
**
** The scene: the teapot (tests/data/teapot.bpt) over a floor polygon
** (tests/data/floor.obj, 0.02 below it), 320x240, eye (6, -9, 6) world units
** looking at (0, 0, 1); one light, ambient 0.2, material 0.8 grey without
** specular, so a pixel's colour tells its state: 0.8 * 0.2 where the light is
** not seen, more where it is. The reference (tests/common/raycast.h) gives each
** pixel's exact visible point and normal; from there a double-precision shadow
** ray towards the light decides lit or shadowed. A pixel counts when it is away
** from id borders (3x3 of one id in the exact id image), the light meets its
** surface at cos(theta) >= 0.1 (the terminator is a shadow edge too), and every
** pixel of its 5x5 neighbourhood has the same exact state (away from shadow
** edges). Figures printed: agreement over those pixels, arena bytes.
** Asserted: >= 99.5 % for each shadow method, for a directional and a point
** light; interlaced output == raster output, byte for byte.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <time.h>
#include "pltest.h"
#include "patchline.h"
#include "patchline/mem.h"
#include "patchline/file.h"
#include "common/raycast.h"

#define W 320
#define H 240

typedef struct shscene {
	pl_file_scene fs;
	pl_view view;
	rc_camera rcam;
	rc_scene rs;
	rc_image ri;
	unsigned char *away;
} shscene;

typedef struct tlight {
	int kind;            /* PL_LIGHT_DIR / PL_LIGHT_POINT */
	double v[3];         /* world units: direction towards the light, or position */
	pl_vec3 wv;          /* working space, as the core gets it */
	double wd[3];        /* working space, double (exact from wv) */
} tlight;

static shscene S;

/* The exact states of the last few (light, view) pairs: the shadow rays are what
** takes the time under the sanitizers. */
typedef struct ecache {
	int kind;
	double wd[3];
	int view;
	signed char *st;
	double *cosv;
} ecache;
static ecache cache[4];
static int view_gen, cache_next;

/* The view from eye to at (world units) and its exact reference. */
static int set_view(const double eye[3], const double at[3])
{
	static const double up[3] = { 0, 0, 1 };
	clock_t t0 = clock();
	view_gen++;
	rc_image_free(&S.ri);
	memset(&S.view, 0, sizeof S.view);
	if (pl_file_point_to_working(&S.fs, eye, &S.view.eye) ||
	    pl_file_point_to_working(&S.fs, at, &S.view.at) ||
	    pl_file_dir_to_working(&S.fs, up, &S.view.up))
		return -1;
	S.view.fovy_deg = PL_Q16(40);
	S.view.width = W;
	S.view.height = H;
	S.view.znear = (pl_q16)lround(1.0 * S.fs.scale * 65536.0);
	S.view.zfar = (pl_q16)lround(60.0 * S.fs.scale * 65536.0);
	if (rc_camera_from_view(&S.rcam, &S.view) || rc_render(&S.rs, &S.rcam, &S.ri))
		return -1;
	rc_border_mask(&S.ri, S.away);
	printf("  reference: %dx%d teapot over a floor from (%g, %g, %g), %ld surface px, %.2f s\n",
	       W, H, eye[0], eye[1], eye[2], S.ri.hits, (double)(clock() - t0) / CLOCKS_PER_SEC);
	return 0;
}

static int setup(void)
{
	static const char *const paths[2] = { "tests/data/teapot.bpt", "tests/data/floor.obj" };
	static const double eye[3] = { 6, -9, 6 }, at[3] = { 0, 0, 1 };
	pl_file_msg msg;
	memset(&S, 0, sizeof S);
	if (pl_file_load(&S.fs, paths, 2, &msg)) {
		printf("  cannot load the scene: %s\n", msg.text);
		return -1;
	}
	pl_file_material(&S.fs.mat[0], 0.8, 0.8, 0.8, 0, 1, 0);
	rc_scene_init(&S.rs);
	if (rc_scene_from_pl(&S.rs, &S.fs.scene))
		return -1;
	S.away = (unsigned char *)malloc((size_t)W * H);
	if (!S.away)
		return -1;
	return set_view(eye, at);
}

static void teardown(void)
{
	int i;
	for (i = 0; i < 4; i++) {
		free(cache[i].st);
		free(cache[i].cosv);
	}
	rc_image_free(&S.ri);
	rc_scene_free(&S.rs);
	free(S.away);
	pl_file_scene_free(&S.fs);
}

static int make_light(tlight *l, int kind, double x, double y, double z)
{
	double p[3] = { x, y, z };
	int k;
	l->kind = kind;
	for (k = 0; k < 3; k++)
		l->v[k] = p[k];
	if (kind == PL_LIGHT_DIR ? pl_file_dir_to_working(&S.fs, p, &l->wv)
	                         : pl_file_point_to_working(&S.fs, p, &l->wv))
		return -1;
	l->wd[0] = l->wv.x / 65536.0;
	l->wd[1] = l->wv.y / 65536.0;
	l->wd[2] = l->wv.z / 65536.0;
	if (kind == PL_LIGHT_DIR) {
		double n = sqrt(l->wd[0] * l->wd[0] + l->wd[1] * l->wd[1] + l->wd[2] * l->wd[2]);
		for (k = 0; k < 3; k++)
			l->wd[k] /= n;
	}
	return 0;
}

/* Exact state of each pixel for light l: -1 background, -2 terminator
** (0 < cos theta < 0.1), 0 not lit (facing away or shadowed), 1 lit. */
static void exact_states(const tlight *l, signed char *st, double *cosv)
{
	int i;
	for (i = 0; i < W * H; i++) {
		const rc_hit *h = &S.ri.px[i];
		double n[3], d[3], c, len;
		int k;
		cosv[i] = 0;
		if (!h->id) {
			st[i] = -1;
			continue;
		}
		/* the eye-space normal back to the scene: rot^T n */
		for (k = 0; k < 3; k++)
			n[k] = S.rcam.rot[0][k] * h->n[0] + S.rcam.rot[1][k] * h->n[1] +
			       S.rcam.rot[2][k] * h->n[2];
		for (k = 0; k < 3; k++)
			d[k] = l->kind == PL_LIGHT_DIR ? l->wd[k] : l->wd[k] - h->p[k];
		len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
		for (k = 0; k < 3; k++)
			d[k] /= len;
		c = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
		cosv[i] = c;
		if (c <= 0) {
			st[i] = 0;
		} else if (c < 0.1) {
			st[i] = -2;
		} else {
			/* the shadow ray: a camera at the point looking at the light gives the
			** ray's near limit (1e-4 working units) and far limit (the light) */
			rc_camera sc;
			rc_hit sh;
			double at[3], up[3] = { 0, 0, 1 };
			for (k = 0; k < 3; k++)
				at[k] = h->p[k] + d[k];
			if (fabs(d[2]) > 0.9) {
				up[0] = 1;
				up[2] = 0;
			}
			rc_camera_init(&sc, h->p, at, up, 40, 1, 1, 1e-4,
			               l->kind == PL_LIGHT_DIR ? 0 : len);
			st[i] = rc_cast_ray(&S.rs, &sc, h->p, d, &sh) ? 0 : 1;
		}
	}
}

/* One frame, RGB888, through the memory port. */
static int render(const pl_method *m, const pl_shadows *shadows, const tlight *l,
                  pl_order order, uint32_t pcf, uint8_t *fb, pl_stats *st)
{
	pl_render_opts o;
	pl_mem mem;
	pl_port port;
	pl_arena arena;
	size_t bytes = 0;
	void *abuf;
	int err;
	pl_render_opts_default(&o);
	o.method = m;
	o.shadows = shadows;
	o.pcf = pcf;
	o.lighting.n = 1;
	o.lighting.ambient = PL_Q30_ONE / 5;
	o.lighting.light[0].kind = l->kind;
	o.lighting.light[0].v = l->wv;
	o.lighting.light[0].rgb[0] = o.lighting.light[0].rgb[1] = o.lighting.light[0].rgb[2] = PL_Q30_ONE;
	o.lighting.light[0].s = PL_Q16_ONE;
	err = pl_mem_init(&mem, fb, pl_format_line_bytes(PL_FMT_RGB888, W), W, H, PL_FMT_RGB888,
	                  order, &port);
	if (!err)
		err = pl_render_arena_bytes(&S.fs.scene, &S.view, &o, &port, &bytes);
	if (err)
		return err;
	if (!(abuf = malloc(bytes)))
		return PL_ERR_NOMEM;
	pl_arena_init(&arena, abuf, bytes);
	err = pl_render(&S.fs.scene, &S.view, &o, &port, &arena, st);
	free(abuf);
	return err;
}

/* Agreement of a rendered frame with the exact states (see the top). */
static double agreement(const signed char *st, const uint8_t *fb, long *n_out, long *bad_out,
                        const char *name)
{
	long n = 0, bad = 0, shown = 0;
	int x, y, dx, dy;
	for (y = 0; y < H; y++)
		for (x = 0; x < W; x++) {
			int i = y * W + x, ok = 1, lit;
			if (!S.away[i] || st[i] < 0)
				continue;
			if (st[i] == 0) {
				/* facing away counts only as a shadow when the light reaches the
				** surface side: those pixels were set by the cos test below */
			}
			for (dy = -2; dy <= 2 && ok; dy++)
				for (dx = -2; dx <= 2 && ok; dx++) {
					int xx = x + dx, yy = y + dy;
					if (xx < 0 || yy < 0 || xx >= W || yy >= H || st[yy * W + xx] != st[i])
						ok = 0;
				}
			if (!ok)
				continue;
			lit = fb[3 * i] > 51;   /* shadowed: 0.16 * 255 = 41; lit: >= 0.24 * 255 */
			n++;
			if (lit != st[i]) {
				bad++;
				if (shown++ < 6)
					printf("  %-9s px (%d,%d): exact %s, render %s (R %d)\n", name, x, y,
					       st[i] ? "lit" : "shadow", lit ? "lit" : "shadow", fb[3 * i]);
			}
		}
	*n_out = n;
	*bad_out = bad;
	return n ? 100.0 * (double)(n - bad) / (double)n : 0;
}


static int cached_states(const tlight *l, signed char **st, double **cosv)
{
	int i;
	ecache *c;
	for (i = 0; i < 4; i++) {
		c = &cache[i];
		if (c->st && c->view == view_gen && c->kind == l->kind && c->wd[0] == l->wd[0] &&
		    c->wd[1] == l->wd[1] && c->wd[2] == l->wd[2]) {
			*st = c->st;
			*cosv = c->cosv;
			return 0;
		}
	}
	c = &cache[cache_next++ % 4];
	if (!c->st) {
		c->st = (signed char *)malloc((size_t)W * H);
		c->cosv = (double *)malloc((size_t)W * H * sizeof *c->cosv);
		if (!c->st || !c->cosv)
			return -1;
	}
	exact_states(l, c->st, c->cosv);
	c->kind = l->kind;
	memcpy(c->wd, l->wd, sizeof c->wd);
	c->view = view_gen;
	*st = c->st;
	*cosv = c->cosv;
	return 0;
}

static void check_method(const pl_method *m, const pl_shadows *sh, const tlight *l,
                         const char *lname, uint32_t pcf, double need)
{
	size_t stride = pl_format_line_bytes(PL_FMT_RGB888, W);
	uint8_t *fb = (uint8_t *)calloc(H, stride), *fi = (uint8_t *)calloc(H, stride);
	signed char *st = NULL;
	double *cosv = NULL, pct;
	pl_stats stats;
	long n, bad, shadowed = 0;
	int err, i;
	char name[64];
	clock_t t0;
	if (!fb || !fi || cached_states(l, &st, &cosv)) {
		CHECK(0);
		goto out;
	}
	for (i = 0; i < W * H; i++)
		shadowed += st[i] == 0 && cosv[i] >= 0.1;
	t0 = clock();
	err = render(m, sh, l, PL_ORDER_RASTER, pcf, fb, &stats);
	CHECK_MSG(err == 0, "%s/%s: %s", pl_method_name(m), pl_shadows_name(sh), pl_err_str(err));
	if (err)
		goto out;
	snprintf(name, sizeof name, "%s%s", pl_shadows_name(sh), pcf > 1 ? "+pcf" : "");
	pct = agreement(st, fb, &n, &bad, name);
	printf("  %-9s %-8s %s light: lit/shadow agree on %.3f %% of %ld px away from edges "
	       "(%ld differ; %ld px exactly in cast shadow), arena peak %zu bytes "
	       "(framebuffer %zu), %.2f s\n", pl_shadows_name(sh), pl_method_name(m), lname, pct, n,
	       bad, shadowed, stats.arena_peak, stats.framebuffer,
	       (double)(clock() - t0) / CLOCKS_PER_SEC);
	CHECK_MSG(n > 10000 && shadowed > 3000, "%s: %ld px measured, %ld in shadow", name, n, shadowed);
	CHECK_MSG(pct >= need, "%s/%s %s light: %.3f %% < %.1f %%", pl_shadows_name(sh),
	          pl_method_name(m), lname, pct, need);
	/* interlaced emission gives the same picture */
	err = render(m, sh, l, PL_ORDER_INTERLACED, pcf, fi, NULL);
	CHECK(err == 0);
	CHECK_MSG(memcmp(fb, fi, stride * H) == 0, "%s/%s: interlaced differs from raster",
	          pl_shadows_name(sh), pl_method_name(m));
out:
	free(fb);
	free(fi);
}

static void test_williams(void)
{
	tlight ld, lp;
	CHECK(make_light(&ld, PL_LIGHT_DIR, -2, -1, 1.5) == 0);
	CHECK(make_light(&lp, PL_LIGHT_POINT, -6, -3, 8) == 0);
	check_method(&pl_method_zbuffer, &pl_shadows_williams, &ld, "dir", 1, 99.5);
	check_method(&pl_method_zbuffer, &pl_shadows_williams, &lp, "point", 1, 99.5);
	check_method(&pl_method_watkins, &pl_shadows_williams, &ld, "dir", 1, 99.5);
	check_method(&pl_method_zbuffer, &pl_shadows_williams, &ld, "dir", 3, 99.0);
}

static void test_volume(void)
{
	tlight ld, lp;
	CHECK(make_light(&ld, PL_LIGHT_DIR, -2, -1, 1.5) == 0);
	CHECK(make_light(&lp, PL_LIGHT_POINT, -6, -3, 8) == 0);
	check_method(&pl_method_zbuffer, &pl_shadows_volume, &ld, "dir", 1, 99.5);
	check_method(&pl_method_zbuffer, &pl_shadows_volume, &lp, "point", 1, 99.5);
	check_method(&pl_method_watkins, &pl_shadows_volume, &ld, "dir", 1, 99.5);
	check_method(&pl_method_watkins, &pl_shadows_volume, &lp, "point", 1, 99.5);
}

/* The eye inside the teapot's shadow (its own ray to the light meets the
** teapot): shadow volumes start from a count of 1 there. */
static void test_eye_in_shadow(void)
{
	static const double eye[3] = { 4, 2, 0.3 }, at[3] = { -1, -0.5, 1 };
	static const double eye0[3] = { 6, -9, 6 }, at0[3] = { 0, 0, 1 };
	tlight ld;
	CHECK(make_light(&ld, PL_LIGHT_DIR, -2, -1, 1.5) == 0);
	CHECK(set_view(eye, at) == 0);
	{
		/* the eye's own ray to the light is blocked (exactly) */
		rc_camera sc;
		rc_hit h;
		double e[3], a2[3], up[3] = { 0, 0, 1 };
		int k;
		for (k = 0; k < 3; k++) {
			e[k] = S.rcam.eye[k];
			a2[k] = e[k] + ld.wd[k];
		}
		rc_camera_init(&sc, e, a2, up, 40, 1, 1, 1e-4, 0);
		CHECK_MSG(rc_cast_ray(&S.rs, &sc, e, ld.wd, &h) == 1, "the eye is not in shadow");
	}
	check_method(&pl_method_zbuffer, &pl_shadows_volume, &ld, "dir", 1, 99.5);
	check_method(&pl_method_zbuffer, &pl_shadows_williams, &ld, "dir", 1, 99.5);
	CHECK(set_view(eye0, at0) == 0);
}

/* Extreme lights and eyes: every call returns (0 or an error code) without
** undefined behaviour (the sanitizer builds run this). */
static void test_extremes(void)
{
	const pl_method *ms[3];
	const pl_shadows *ss[2];
	pl_vec3 lights[4];
	int kinds[4] = { PL_LIGHT_POINT, PL_LIGHT_POINT, PL_LIGHT_DIR, PL_LIGHT_POINT };
	int mi, si, li, vi, ok = 0, n = 0;
	ms[0] = &pl_method_zbuffer;
	ms[1] = &pl_method_watkins;
	ms[2] = &pl_method_raytrace;
	ss[0] = &pl_shadows_williams;
	ss[1] = &pl_shadows_volume;
	lights[0] = pl_vec3_make(0, 0, 0);                               /* at the centre */
	lights[1] = pl_vec3_make(PL_Q16(30000), PL_Q16(-30000), PL_Q16(30000));  /* far away */
	lights[2] = pl_vec3_make(0, 0, PL_Q16_ONE);                      /* along up */
	lights[3] = pl_vec3_make(PL_Q16(9), 0, PL_Q16(1));               /* just outside */
	for (vi = 0; vi < 2; vi++) {
		pl_view v = S.view;
		v.width = 24;
		v.height = 18;
		if (vi) {
			/* a far eye with a narrow field (clip planes chosen by the core) */
			v.eye = pl_vec3_make(PL_Q16(20000), PL_Q16(-20000), PL_Q16(9000));
			v.fovy_deg = PL_Q16_ONE / 8;
			v.znear = v.zfar = 0;
		}
		for (mi = 0; mi < 3; mi++)
			for (si = 0; si < 2; si++)
				for (li = 0; li < 4; li++) {
					pl_render_opts o;
					pl_mem mem;
					pl_port port;
					pl_arena arena;
					uint8_t px[24 * 18 * 3];
					size_t bytes = 0;
					void *abuf;
					int err;
					pl_render_opts_default(&o);
					o.method = ms[mi];
					o.shadows = ss[si];
					o.shadow_w = o.shadow_h = 64;
					o.pcf = 2;
					o.depth = 2;
					o.lighting.light[0].kind = kinds[li];
					o.lighting.light[0].v = lights[li];
					o.lighting.light[0].rgb[0] = o.lighting.light[0].rgb[1] =
					    o.lighting.light[0].rgb[2] = PL_Q30_ONE;
					o.lighting.light[0].s = PL_Q16_ONE;
					o.lighting.n = 1;
					pl_mem_init(&mem, px, 24 * 3, 24, 18, PL_FMT_RGB888, PL_ORDER_RASTER, &port);
					err = pl_render_arena_bytes(&S.fs.scene, &v, &o, &port, &bytes);
					n++;
					if (err) {
						ok += err < 0;
						continue;
					}
					abuf = malloc(bytes);
					if (!abuf)
						continue;
					pl_arena_init(&arena, abuf, bytes);
					err = pl_render(&S.fs.scene, &v, &o, &port, &arena, NULL);
					ok += err <= 0;
					free(abuf);
				}
	}
	CHECK_EQ(ok, n);
}

/* A point light inside the scene's bounding sphere, low between the teapot and
** the floor: the scene lies all around it (the floor below and to every side,
** the teapot's shadow thrown across the floor away from it), so no single view
** holds it and Williams needs its cube of six views. The exact states must
** cover floor pixels in several of the six directions for the test to mean
** something: counted and asserted. */
static void test_point_inside(void)
{
	tlight lp;
	double c[3], r2 = 0;
	int i, k, dirs[6] = { 0, 0, 0, 0, 0, 0 }, ndirs = 0;
	signed char *st;
	double *cosv;
	pl_vec3 lo, hi;
	static const double eye[3] = { -7, 6, 6 }, at[3] = { 0, 0, 0.5 };
	static const double eye0[3] = { 6, -9, 6 }, at0[3] = { 0, 0, 1 };
	CHECK(make_light(&lp, PL_LIGHT_POINT, 2.0, -1.0, 0.6) == 0);
	/* seen from behind the teapot, where its shadow falls */
	CHECK(set_view(eye, at) == 0);
	/* inside the sphere the core uses (bounds' half diagonal) */
	pl_scene_bounds(&S.fs.scene, &lo, &hi);
	c[0] = ((double)lo.x + hi.x) / 131072.0;
	c[1] = ((double)lo.y + hi.y) / 131072.0;
	c[2] = ((double)lo.z + hi.z) / 131072.0;
	r2 = ((double)(hi.x - lo.x) * (hi.x - lo.x) + (double)(hi.y - lo.y) * (hi.y - lo.y) +
	      (double)(hi.z - lo.z) * (hi.z - lo.z)) / 4.0 / 65536.0 / 65536.0;
	CHECK(pow(lp.wd[0] - c[0], 2) + pow(lp.wd[1] - c[1], 2) + pow(lp.wd[2] - c[2], 2) < r2);
	if (cached_states(&lp, &st, &cosv) == 0) {
		for (i = 0; i < W * H; i++) {
			const rc_hit *h = &S.ri.px[i];
			double d[3], m = 0;
			int a = 0;
			if (st[i] != 1)
				continue;
			for (k = 0; k < 3; k++) {
				d[k] = h->p[k] - lp.wd[k];
				if (fabs(d[k]) > m) {
					m = fabs(d[k]);
					a = k;
				}
			}
			dirs[2 * a + (d[a] < 0)]++;
		}
		for (k = 0; k < 6; k++)
			ndirs += dirs[k] > 500;
		printf("  lit pixels by cube direction (+x -x +y -y +z -z): %d %d %d %d %d %d\n", dirs[0],
		       dirs[1], dirs[2], dirs[3], dirs[4], dirs[5]);
		CHECK_MSG(ndirs >= 4, "the light sees the scene in %d directions only", ndirs);
	}
	check_method(&pl_method_zbuffer, &pl_shadows_williams, &lp, "point inside", 1, 99.5);
	check_method(&pl_method_watkins, &pl_shadows_williams, &lp, "point inside", 3, 99.5);
	check_method(&pl_method_zbuffer, &pl_shadows_volume, &lp, "point inside", 1, 99.5);
	check_method(&pl_method_nns, &pl_shadows_williams, &lp, "point inside", 1, 99.5);
	CHECK(set_view(eye0, at0) == 0);
	/* inside the teapot's body: the whole floor lies in its shadow, below the
	** light, where a single view towards the scene's centre (above) cannot look */
	CHECK(make_light(&lp, PL_LIGHT_POINT, 0, 0, 1.0) == 0);
	check_method(&pl_method_zbuffer, &pl_shadows_williams, &lp, "in the teapot", 1, 99.5);
	check_method(&pl_method_watkins, &pl_shadows_williams, &lp, "in the teapot", 3, 99.5);
}

/* Every other method of the build (pl_method_at()) that draws this scene: the
** shadow kinds work through the shared shading stage, so each must agree too. */
static void test_every_method(void)
{
	tlight ld;
	const pl_method *m;
	unsigned i;
	double need;
	CHECK(make_light(&ld, PL_LIGHT_DIR, -2, -1, 1.5) == 0);
	for (i = 0; (m = pl_method_at(i)) != NULL; i++) {
		size_t stride = pl_format_line_bytes(PL_FMT_RGB888, W);
		uint8_t *fb;
		int err;
		if (m == &pl_method_zbuffer || m == &pl_method_watkins || m == &pl_method_raytrace)
			continue;
		/* methods that do not draw this scene (patches only) say so */
		fb = (uint8_t *)calloc(H, stride);
		err = fb ? render(m, NULL, &ld, PL_ORDER_RASTER, 1, fb, NULL) : PL_ERR_NOMEM;
		free(fb);
		if (err == PL_ERR_UNSUPPORTED) {
			printf("  %-9s does not draw polygons: skipped\n", pl_method_name(m));
			continue;
		}
		/* nns paints without depth tests: the depth it hands the shading stage
		** is the face plane's at the pixel's ray, so it must agree as well */
		need = 99.5;
		check_method(m, &pl_shadows_williams, &ld, "dir", 1, need);
		check_method(m, &pl_shadows_volume, &ld, "dir", 1, need);
	}
}

/* The ray tracer casts its own shadow rays whichever kind is named. */
static void test_raytrace_shadow_rays(void)
{
	tlight ld, lp;
	CHECK(make_light(&ld, PL_LIGHT_DIR, -2, -1, 1.5) == 0);
	CHECK(make_light(&lp, PL_LIGHT_POINT, -6, -3, 8) == 0);
	check_method(&pl_method_raytrace, &pl_shadows_williams, &ld, "dir", 1, 99.5);
	check_method(&pl_method_raytrace, &pl_shadows_volume, &lp, "point", 1, 99.5);
}

/* The API's names and the options' checks. */
static void test_api(void)
{
	CHECK(pl_shadows_find("williams") == &pl_shadows_williams);
	CHECK(pl_shadows_find("volume") == &pl_shadows_volume);
	CHECK(pl_shadows_find("nope") == NULL);
	CHECK(strcmp(pl_shadows_name(NULL), "none") == 0);
	{
		pl_render_opts o;
		pl_mem mem;
		pl_port port;
		uint8_t px[3 * 4 * 4];
		size_t bytes;
		pl_view v = S.view;
		v.width = v.height = 4;
		pl_render_opts_default(&o);
		o.method = &pl_method_zbuffer;
		o.shadows = &pl_shadows_williams;
		CHECK(pl_mem_init(&mem, px, 12, 4, 4, PL_FMT_RGB888, PL_ORDER_RASTER, &port) == 0);
		o.pcf = 16;
		CHECK(pl_render_arena_bytes(&S.fs.scene, &v, &o, &port, &bytes) == PL_ERR_ARG);
		o.pcf = 0;
		o.shadow_w = -1;
		CHECK(pl_render_arena_bytes(&S.fs.scene, &v, &o, &port, &bytes) == PL_ERR_ARG);
		o.shadow_w = 64;
		o.shadow_h = 32;
		CHECK(pl_render_arena_bytes(&S.fs.scene, &v, &o, &port, &bytes) == 0);
		CHECK(bytes > 64 * 32 * 4);
	}
}

int main(void)
{
	int ok = setup() == 0;
	CHECK_MSG(ok, "setup failed (run from the repository root)");
	if (ok) {
		RUN(test_api);
		RUN(test_williams);
		RUN(test_volume);
		RUN(test_eye_in_shadow);
		RUN(test_extremes);
		RUN(test_point_inside);
		RUN(test_every_method);
		RUN(test_raytrace_shadow_rays);
	}
	teardown();
	return pl_test_report();
}
