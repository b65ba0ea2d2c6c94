/* pl_render_arena_bytes() is a true upper bound: every method named below renders
** a few scenes and views with an arena of exactly that many bytes (malloc'ed to
** the byte, so ASan catches a write past it), succeeds, and reports a peak no
** larger. Scenes: the teapot (patches, diced 4, 8 and 16 for the polygon
** methods), the teapot over the floor polygon (mixed), the cyclic-overlap sticks
** and the 2,000-triangle mesh; views: the fitted default, the bench camera, a
** close one and one with the eye inside the bounding sphere; raster and
** interlaced (catmull-newell not with the eye inside: minutes). Methods: zbuffer, warnock (whole frame and --band 16; the whole
** frame at dice 16 needs the band fallback), nns, catmull-newell, raytrace, and
** zbuffer / watkins with Williams shadows and shadow volumes. The scan-line
** methods' own bounds (watkins, the patch methods) are their tests' business.
** Figures printed: bytes of the bound against the peak.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "pltest.h"
#include "patchline.h"
#include "patchline/mem.h"
#include "patchline/file.h"

#define W 160
#define H 120

typedef struct adesc {
	const char *name;
	const char *paths[2];
	int npaths;
} adesc;

typedef struct aloaded {
	pl_file_scene fs;
	int ok;
} aloaded;

static const adesc scenes[] = {
	{ "teapot", { "tests/data/teapot.bpt", NULL }, 1 },
	{ "teapot+floor", { "tests/data/teapot.bpt", "tests/data/floor.obj" }, 2 },
	{ "cyclic", { "tests/data/cyclic.obj", NULL }, 1 },
	{ "tri2000", { "tests/data/tri2000.obj", NULL }, 1 },
};
#define NSCENES (sizeof scenes / sizeof scenes[0])
static aloaded loaded[NSCENES];

/* View v of scene s: 0 fitted, 1 the bench camera, 2 close, 3 eye inside. */
static int make_view(const aloaded *s, int v, pl_view *view)
{
	static const double up[3] = { 0, 0, 1 };
	static const double eyes[4][3] = { { 0, 0, 0 }, { 0, -8, 4 }, { 1.5, -2.5, 2.2 }, { 0.4, -0.6, 1.0 } };
	static const double ats[4][3] = { { 0, 0, 0 }, { 0, 0, 1.2 }, { 0, 0, 1.2 }, { 0, 0, 1.0 } };
	pl_view_fit(view, &s->fs.scene, W, H);
	if (v == 0)
		return 0;
	if (pl_file_point_to_working(&s->fs, eyes[v], &view->eye) ||
	    pl_file_point_to_working(&s->fs, ats[v], &view->at) ||
	    pl_file_dir_to_working(&s->fs, up, &view->up))
		return -1;
	view->fovy_deg = PL_Q16(v == 3 ? 90 : 35);
	view->znear = view->zfar = 0;
	return 0;
}

typedef struct config {
	const char *label;
	const pl_method *m;
	const pl_shadows *sh;
	uint32_t dice, band, depth;
} config;

/* Renders with exactly the bound; returns 0 or the error. */
static int render_exact(const aloaded *s, const pl_view *view, const config *c, pl_order order,
                        size_t *bound, size_t *peak)
{
	pl_render_opts o;
	pl_mem mem;
	pl_port port;
	pl_arena arena;
	pl_stats st;
	uint8_t *fb = (uint8_t *)calloc(H, pl_format_line_bytes(PL_FMT_RGB888, W));
	void *buf;
	int err;
	if (!fb)
		return PL_ERR_NOMEM;
	pl_render_opts_default(&o);
	o.method = c->m;
	o.shadows = c->sh;
	o.dice = c->dice;
	o.band = c->band;
	o.depth = c->depth;
	if (c->sh) {
		o.shadow_w = o.shadow_h = 128;
		o.lighting.n = 2;           /* the default light and a point light */
		o.lighting.light[1] = o.lighting.light[0];
		o.lighting.light[1].kind = PL_LIGHT_POINT;
		o.lighting.light[1].v = pl_vec3_make(-3 * PL_Q16_ONE, -2 * PL_Q16_ONE, 6 * PL_Q16_ONE);
	}
	err = pl_mem_init(&mem, fb, pl_format_line_bytes(PL_FMT_RGB888, W), W, H, PL_FMT_RGB888, order,
	                  &port);
	if (!err)
		err = pl_render_arena_bytes(&s->fs.scene, view, &o, &port, bound);
	if (err) {
		free(fb);
		return err;
	}
	buf = malloc(*bound ? *bound : 1);
	if (!buf) {
		free(fb);
		return PL_ERR_NOMEM;
	}
	pl_arena_init(&arena, buf, *bound);
	memset(&st, 0, sizeof st);
	err = pl_render(&s->fs.scene, view, &o, &port, &arena, &st);
	*peak = st.arena_peak;
	free(buf);
	free(fb);
	return err;
}

static void test_bounds(void)
{
	static const config cfg[] = {
		{ "zbuffer dice 4", &pl_method_zbuffer, NULL, 4, 0, 0 },
		{ "zbuffer dice 16", &pl_method_zbuffer, NULL, 16, 0, 0 },
		{ "warnock dice 8", &pl_method_warnock, NULL, 8, 0, 0 },
		{ "warnock dice 16", &pl_method_warnock, NULL, 16, 0, 0 },
		{ "warnock dice 16 band 16", &pl_method_warnock, NULL, 16, 16, 0 },
		{ "nns dice 8", &pl_method_nns, NULL, 8, 0, 0 },
		{ "nns dice 16", &pl_method_nns, NULL, 16, 0, 0 },
		{ "catmull-newell", &pl_method_catmull_newell, NULL, 8, 0, 0 },
		{ "raytrace depth 0", &pl_method_raytrace, NULL, 8, 0, 0 },
		{ "raytrace depth 3 shadows", &pl_method_raytrace, &pl_shadows_williams, 8, 0, 3 },
		{ "zbuffer williams", &pl_method_zbuffer, &pl_shadows_williams, 8, 0, 0 },
		{ "zbuffer volume", &pl_method_zbuffer, &pl_shadows_volume, 8, 0, 0 },
		{ "watkins williams", &pl_method_watkins, &pl_shadows_williams, 8, 0, 0 },
		{ "watkins volume", &pl_method_watkins, &pl_shadows_volume, 8, 0, 0 },
		{ "nns volume", &pl_method_nns, &pl_shadows_volume, 8, 0, 0 },
	};
	unsigned si, ci;
	int v, ord;
	for (ci = 0; ci < sizeof cfg / sizeof cfg[0]; ci++) {
		const config *c = &cfg[ci];
		long runs = 0, skipped = 0;
		double worst = 0;
		for (si = 0; si < NSCENES; si++) {
			const aloaded *s = &loaded[si];
			if (!s->ok)
				continue;
			for (v = 0; v < 4; v++)
				for (ord = 0; ord < 2; ord++) {
					pl_view view;
					size_t bound = 0, peak = 0;
					int err;
					/* the big cases once: the sanitizers make them slow */
					if ((c->dice == 16 || c->depth) && (v > 1 || ord))
						continue;
					/* the Catmull methods take every piece that crosses the near
					** plane down to the last level: minutes with the eye inside */
					if (c->m == &pl_method_catmull_newell && v == 3)
						continue;
					CHECK(make_view(s, v, &view) == 0);
					err = render_exact(s, &view, c, ord ? PL_ORDER_INTERLACED : PL_ORDER_RASTER,
					                   &bound, &peak);
					if (err == PL_ERR_UNSUPPORTED) {
						skipped++;   /* catmull-newell draws patches only */
						continue;
					}
					CHECK_MSG(err == 0, "%s, %s, view %d, %s: %s (bound %zu bytes)", c->label,
					          scenes[si].name, v, ord ? "interlaced" : "raster", pl_err_str(err), bound);
					CHECK_MSG(peak <= bound, "%s, %s, view %d: peak %zu > bound %zu", c->label,
					          scenes[si].name, v, peak, bound);
					if (!err && bound && (double)peak / (double)bound > worst)
						worst = (double)peak / (double)bound;
					if (!err && v == 1 && !ord && (si == 0 || si == 1))
						printf("  %-26s %-13s bench view: bound %9zu bytes, peak %9zu (%.0f %%)\n",
						       c->label, scenes[si].name, bound, peak, 100.0 * (double)peak / (double)bound);
					runs++;
				}
		}
		printf("  %-26s %ld renders with exactly the bound, %ld skipped, largest peak/bound %.0f %%\n",
		       c->label, runs, skipped, 100.0 * worst);
		CHECK(runs > 0);
	}
}

int main(void)
{
	unsigned i;
	int all = 1;
	for (i = 0; i < NSCENES; i++) {
		pl_file_msg msg;
		loaded[i].ok = pl_file_load(&loaded[i].fs, scenes[i].paths, scenes[i].npaths, &msg) == 0;
		if (!loaded[i].ok) {
			printf("  cannot load %s: %s\n", scenes[i].name, msg.text);
			all = 0;
		}
	}
	CHECK_MSG(all, "setup failed (run from the repository root)");
	if (all)
		RUN(test_bounds);
	for (i = 0; i < NSCENES; i++)
		if (loaded[i].ok)
			pl_file_scene_free(&loaded[i].fs);
	return pl_test_report();
}
