/* The smallest firmware that renders with Watkins + Gouraud: what it links from
** libpatchline.a is the core's share of such an image (issue 6: under 8 KiB of
** text on Cortex-M4 -Os). Built by `make lean` against the Cortex-M4 library
** with --gc-sections; never run. The scene is one patch of placeholder data
** (a real image holds its patches in flash as rodata, not text); the port is a
** line callback a board port would replace with its SPI/DMA code. */
#include <patchline.h>

static const pl_patch patch = { { { { 0 } } } };
static const pl_patchset set = { &patch, 1, NULL, 0 };
static const pl_object obj = { NULL, &set, 0 };

static int line(void *ctx, int32_t y, const uint8_t *px, size_t n)
{
	volatile const uint8_t *sink = px;
	(void)ctx;
	(void)y;
	return n ? (int)sink[0] & 0 : 0;
}

static const pl_port_ops ops = { NULL, line, NULL, NULL, NULL };

int lean_main(unsigned char *work, size_t bytes);
int lean_main(unsigned char *work, size_t bytes)
{
	pl_material mat;
	pl_scene scene = { &obj, 1, &mat, 1, { 0, 0, 0 }, { 0, 0, 0 } };
	pl_view view;
	pl_render_opts opts;
	pl_port port = { &ops, NULL, PL_FMT_RGB565, PL_ORDER_RASTER, 1 };
	pl_arena arena;
	pl_material_default(&mat);
	pl_scene_bounds(&scene, &scene.lo, &scene.hi);
	pl_view_fit(&view, &scene, 320, 240);
	pl_render_opts_default(&opts);
	opts.method = &pl_method_watkins;
	opts.shading = PL_SHADE_GOURAUD;
	pl_arena_init(&arena, work, bytes);
	return pl_render(&scene, &view, &opts, &port, &arena, NULL);
}

/* The entry point of the image (-nostartfiles): a static arena would be bss. */
void _start(void);
void _start(void)
{
	static unsigned char work[24 * 1024];
	(void)lean_main(work, sizeof work);
	for (;;)
		;
}
