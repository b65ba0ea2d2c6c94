/* lean: the core built as the firmware images build it (examples/firmware/
** fw_config.h), on the host under the sanitizers: what the lean build leaves out
** is refused with PL_ERR_UNSUPPORTED, never drawn wrongly or overrun, and what it
** keeps still renders. Prints "N passed, N failed". */
#include <stdio.h>
#include <string.h>
#include "patchline.h"
#include "patchline/mem.h"
#include "fw_scene.h"

static unsigned char work[2 << 20];
static uint8_t fb[240][320 * 4];
static int passed, failed;

/* The default options with method m. */
static pl_render_opts opts_for(const pl_method *m)
{
	pl_render_opts o;
	pl_render_opts_default(&o);
	o.method = m;
	return o;
}

/* The default light, to change (one slot: PL_MAX_LIGHTS is 1 here). */
static void light_default(pl_render_opts *o)
{
	pl_lighting_default(&o->lighting, pl_vec3_make(PL_Q16(1), PL_Q16(-2), PL_Q16(2)));
}

/* s at 320x240 in format f into the memory port, with options o. */
static int render_with(const pl_scene *s, pl_format f, const pl_render_opts *o)
{
	pl_view v;
	pl_port port;
	pl_mem mem;
	pl_arena a;
	pl_view_fit(&v, s, 320, 240);
	pl_mem_init(&mem, fb, sizeof fb[0], 320, 240, f, PL_ORDER_RASTER, &port);
	pl_arena_init(&a, work, sizeof work);
	return pl_render(s, &v, o, &port, &a, NULL);
}

static int render(const pl_scene *s, pl_format f, pl_dither d, const pl_method *m)
{
	pl_render_opts o = opts_for(m);
	o.dither = d;
	return render_with(s, f, &o);
}

/* n lights asked for (PL_MAX_LIGHTS is 1 here: the lighting has one slot, the
** default light's) */
static int render_lights(const pl_scene *s, unsigned n, const pl_method *m)
{
	pl_render_opts o = opts_for(m);
	light_default(&o);
	o.lighting.n = n;
	return render_with(s, PL_FMT_RGB565, &o);
}

/* the default light made a point light (PL_WITH_POINT_LIGHTS 0 here) */
static int render_point(const pl_scene *s, const pl_method *m)
{
	pl_render_opts o = opts_for(m);
	light_default(&o);
	o.lighting.light[0].kind = PL_LIGHT_POINT;
	o.lighting.light[0].v = pl_vec3_make(PL_Q16(4), PL_Q16(-8), PL_Q16(8));
	return render_with(s, PL_FMT_RGB565, &o);
}

/* (s, t) per pixel asked for (PL_WITH_ST 0 here) */
static int render_st(const pl_scene *s, const pl_method *m)
{
	pl_render_opts o = opts_for(m);
	o.need_st = 1;
	return render_with(s, PL_FMT_RGB565, &o);
}

static int render_aa(const pl_scene *s, uint32_t aa, const pl_method *m)
{
	pl_render_opts o = opts_for(m);
	o.aa = aa;
	return render_with(s, PL_FMT_RGB565, &o);
}

static void expect(const char *what, int got, int want)
{
	int ok = got == want;
	printf("%-44s %d (want %d) %s\n", what, got, want, ok ? "ok" : "FAIL");
	if (ok)
		passed++;
	else
		failed++;
}

int main(void)
{
	static const pl_vec3 pos[3] = { { -65536, 0, 0 }, { 65536, 0, 0 }, { 0, 65536, 0 } };
	static const uint32_t fs[2] = { 0, 3 }, vi[3] = { 0, 1, 2 };
	static const pl_mesh mesh = { pos, 3, NULL, 0, fs, vi, NULL, NULL, 0, 1 };
	pl_object objs[2];
	pl_scene mixed = fw_scene;

	objs[0] = fw_scene.obj[0];
	memset(&objs[1], 0, sizeof objs[1]);
	objs[1].mesh = &mesh;
	objs[1].id_base = fw_scene.obj[0].patches->n;
	mixed.obj = objs;
	mixed.nobj = 2;

	expect("teapot, hybrid, rgb565 (kept)", render(&fw_scene, PL_FMT_RGB565, PL_DITHER_DEFAULT, &pl_method_hybrid), 0);
	expect("teapot, hybrid, gray4 (kept)", render(&fw_scene, PL_FMT_GRAY4, PL_DITHER_DEFAULT, &pl_method_hybrid), 0);
	expect("teapot, hybrid, yuyv (left out)", render(&fw_scene, PL_FMT_YUYV, PL_DITHER_DEFAULT, &pl_method_hybrid),
	       PL_ERR_UNSUPPORTED);
	expect("teapot, hybrid, rgb888 (left out)", render(&fw_scene, PL_FMT_RGB888, PL_DITHER_NONE, &pl_method_hybrid),
	       PL_ERR_UNSUPPORTED);
	expect("teapot, hybrid, diffusion (left out)", render(&fw_scene, PL_FMT_RGB565, PL_DITHER_DIFFUSE, &pl_method_hybrid),
	       PL_ERR_UNSUPPORTED);
	expect("mixed scene, hybrid (meshes left out)", render(&mixed, PL_FMT_RGB565, PL_DITHER_DEFAULT, &pl_method_hybrid),
	       PL_ERR_UNSUPPORTED);
	expect("mixed scene, pixel (meshes left out)", render(&mixed, PL_FMT_RGB565, PL_DITHER_DEFAULT, &pl_method_pixel),
	       PL_ERR_UNSUPPORTED);
	expect("mixed scene, watkins (meshes left out)", render(&mixed, PL_FMT_RGB565, PL_DITHER_DEFAULT, &pl_method_watkins),
	       PL_ERR_UNSUPPORTED);
	expect("mixed scene, zbuffer (kept)", render(&mixed, PL_FMT_RGB565, PL_DITHER_DEFAULT, &pl_method_zbuffer), 0);
	expect("teapot, watkins, aa 4 (left out)", render_aa(&fw_scene, 4, &pl_method_watkins), PL_ERR_UNSUPPORTED);
	expect("teapot, watkins, aa 1 (kept)", render_aa(&fw_scene, 1, &pl_method_watkins), 0);
	expect("teapot, hybrid, aa 4 (left out)", render_aa(&fw_scene, 4, &pl_method_hybrid), PL_ERR_UNSUPPORTED);
	expect("teapot, pixel, aa 2 (left out)", render_aa(&fw_scene, 2, &pl_method_pixel), PL_ERR_UNSUPPORTED);
	expect("teapot, hybrid, aa 1 (kept)", render_aa(&fw_scene, 1, &pl_method_hybrid), 0);
	{
		/* transparency left out: a transmitting material is refused */
		pl_material glass = fw_scene.mat[0];
		pl_scene clear = fw_scene;
		glass.transmit = PL_Q30_ONE / 2;
		clear.mat = &glass;
		clear.nmat = 1;
		expect("transparent teapot, hybrid (left out)",
		       render(&clear, PL_FMT_RGB565, PL_DITHER_DEFAULT, &pl_method_hybrid), PL_ERR_UNSUPPORTED);
		expect("transparent teapot, zbuffer (left out)",
		       render(&clear, PL_FMT_RGB565, PL_DITHER_DEFAULT, &pl_method_zbuffer), PL_ERR_UNSUPPORTED);
	}
	expect("teapot, zbuffer, aa 2 (left out)", render_aa(&fw_scene, 2, &pl_method_zbuffer), PL_ERR_UNSUPPORTED);
	expect("teapot, hybrid, one light (kept)", render_lights(&fw_scene, 1, &pl_method_hybrid), 0);
	expect("teapot, hybrid, two lights (PL_MAX_LIGHTS 1)", render_lights(&fw_scene, 2, &pl_method_hybrid),
	       PL_ERR_ARG);
	expect("teapot, hybrid, point light (left out)", render_point(&fw_scene, &pl_method_hybrid),
	       PL_ERR_UNSUPPORTED);
	expect("teapot, watkins, point light (left out)", render_point(&fw_scene, &pl_method_watkins),
	       PL_ERR_UNSUPPORTED);
	expect("teapot, hybrid, (s, t) per pixel (left out)", render_st(&fw_scene, &pl_method_hybrid),
	       PL_ERR_UNSUPPORTED);
	printf("%d passed, %d failed\n", passed, failed);
	return failed != 0;
}
