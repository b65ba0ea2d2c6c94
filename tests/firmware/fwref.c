/* fwref: the host's frame for a firmware image, for the byte-for-byte comparison.
**
**   fwref --method zbuffer --size 320x240 --format rgb565 --order raster -o ref.raw
**   fwref --method zbuffer --size 128x64 --format gray4 --oled-ppm ref.ppm -o ref.raw
**   fwref --list --size 320x240 --format rgb565
**
** Renders the same const scene (the scene2c output the images are built from,
** compiled for the host) through examples/firmware/frame.c, the very code the
** images run, into the memory port (ports/mem), and writes the frame buffer (rows
** in order, pl_format_line_bytes() each). --oled-ppm also writes what QEMU's
** SSD0323 screendump shows for a gray4 128x64 frame (P6 512x256, each pixel 4x4,
** grey = level * 17). --list prints, per method of this build: name, arena bytes
** for the size/format, frame-buffer bytes a render allocated, and 1 when the
** method streams (no frame buffer). Built with -DFW_PATTERN, --method pattern
** renders the interim test pattern instead.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "patchline.h"
#include "patchline/mem.h"
#include "frame.h"
#include "fw_scene.h"

static void usage(void)
{
	fprintf(stderr, "usage: fwref [--list] --method M --size WxH --format F "
	                "[--order raster|interlaced] [--dice N] [--shading S] [--tol DEG] [-o OUT.raw] [--oled-ppm OUT.ppm]\n");
	exit(2);
}

static int parse_shading(const char *s, pl_shading *out)
{
	static const char *const names[] = { "default", "flat", "gouraud", "phong", "exact" };
	int k;
	for (k = 0; k < 5; k++)
		if (!strcmp(s, names[k])) { *out = (pl_shading)k; return 0; }
	return -1;
}

static int write_file(const char *path, const void *p, size_t n)
{
	FILE *f = fopen(path, "wb");
	if (!f || fwrite(p, 1, n, f) != n || fclose(f) != 0) {
		fprintf(stderr, "fwref: cannot write %s\n", path);
		return -1;
	}
	return 0;
}

/* What QEMU's ssd0323 screendump holds for a 128x64 gray4 frame. */
static int write_oled_ppm(const char *path, const uint8_t *fb, int32_t w, int32_t h)
{
	const int mag = 4;
	size_t W = (size_t)w * mag, H = (size_t)h * mag, x, y;
	uint8_t *img = malloc(W * H * 3);
	FILE *f;
	if (!img) return -1;
	for (y = 0; y < H; y++)
		for (x = 0; x < W; x++) {
			size_t px = x / mag, py = y / mag;
			uint8_t b = fb[py * (size_t)((w + 1) / 2) + px / 2];
			uint8_t lvl = (uint8_t)(px & 1 ? b & 15 : b >> 4);
			memset(img + (y * W + x) * 3, lvl * 17, 3);
		}
	f = fopen(path, "wb");
	if (!f || fprintf(f, "P6\n%zu %zu\n255\n", W, H) < 0 || fwrite(img, 1, W * H * 3, f) != W * H * 3
	    || fclose(f) != 0) {
		fprintf(stderr, "fwref: cannot write %s\n", path);
		free(img);
		return -1;
	}
	free(img);
	return 0;
}

static int render(const fw_frame_cfg *cfg, uint8_t **fb_out, size_t *fb_bytes, pl_stats *st)
{
	size_t lb = pl_format_line_bytes(cfg->format, cfg->width), abytes = 0;
	uint8_t *fb = calloc((size_t)cfg->height, lb);
	void *arena;
	pl_mem mem;
	pl_port port;
	int err;

	if (!fb) return PL_ERR_NOMEM;
	err = pl_mem_init(&mem, fb, lb, cfg->width, cfg->height, cfg->format, cfg->order, &port);
	if (err) { free(fb); return err; }
#ifdef FW_PATTERN
	abytes = (size_t)cfg->width * 4;
#else
	{
		pl_view v;
		pl_render_opts o;
		pl_view_fit(&v, &fw_scene, cfg->width, cfg->height);
		pl_render_opts_default(&o);
		o.method = cfg->method;
		if (cfg->dice) o.dice = cfg->dice;
		o.shading = cfg->shading;
		if (cfg->tol_deg) o.tol_deg = cfg->tol_deg;
		err = pl_render_arena_bytes(&fw_scene, &v, &o, &port, &abytes);
		if (err) { free(fb); return err; }
	}
#endif
	arena = malloc(abytes ? abytes : 1);
	if (!arena) { free(fb); return PL_ERR_NOMEM; }
	err = fw_frame_render(&fw_scene, cfg, &port, arena, abytes, st);
	free(arena);
	if (err) { free(fb); return err; }
	*fb_out = fb;
	*fb_bytes = lb * (size_t)cfg->height;
	return 0;
}

int main(int argc, char **argv)
{
	fw_frame_cfg cfg;
	const char *method = 0, *out = 0, *ppm = 0;
	int list = 0, i, err;
	long w = 0, h = 0;
	uint8_t *fb;
	size_t n;
	pl_stats st;

	memset(&cfg, 0, sizeof cfg);
	cfg.format = PL_FMT_RGB565;
	cfg.order = PL_ORDER_RASTER;
	for (i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "--list")) list = 1;
		else if (!strcmp(argv[i], "--method") && i + 1 < argc) method = argv[++i];
		else if (!strcmp(argv[i], "-o") && i + 1 < argc) out = argv[++i];
		else if (!strcmp(argv[i], "--oled-ppm") && i + 1 < argc) ppm = argv[++i];
		else if (!strcmp(argv[i], "--dice") && i + 1 < argc) cfg.dice = (uint32_t)strtoul(argv[++i], 0, 10);
		else if (!strcmp(argv[i], "--tol") && i + 1 < argc)
			cfg.tol_deg = (pl_q16)(strtod(argv[++i], 0) * 65536.0 + 0.5);
		else if (!strcmp(argv[i], "--shading") && i + 1 < argc) {
			if (parse_shading(argv[++i], &cfg.shading) != 0) usage();
		}
		else if (!strcmp(argv[i], "--size") && i + 1 < argc) {
			if (sscanf(argv[++i], "%ldx%ld", &w, &h) != 2) usage();
		} else if (!strcmp(argv[i], "--format") && i + 1 < argc) {
			if (pl_format_parse(argv[++i], &cfg.format) != 0) usage();
		} else if (!strcmp(argv[i], "--order") && i + 1 < argc) {
			i++;
			if (!strcmp(argv[i], "raster")) cfg.order = PL_ORDER_RASTER;
			else if (!strcmp(argv[i], "interlaced")) cfg.order = PL_ORDER_INTERLACED;
			else usage();
		} else usage();
	}
	if (w <= 0 || h <= 0 || w > PL_MAX_WIDTH || h > PL_MAX_HEIGHT) usage();
	cfg.width = (int32_t)w;
	cfg.height = (int32_t)h;

	if (list) {
#ifdef FW_PATTERN
		printf("pattern %ld 0 1\n", w * 4);
#else
		unsigned k;
		const pl_method *m;
		for (k = 0; (m = pl_method_at(k)) != 0; k++) {
			pl_view v;
			pl_render_opts o;
			pl_mem mem;
			pl_port port;
			uint8_t dummy[1];
			size_t ab = 0;
			cfg.method = m;
			pl_view_fit(&v, &fw_scene, cfg.width, cfg.height);
			pl_render_opts_default(&o);
			o.method = m;
			if (cfg.dice) o.dice = cfg.dice;
			o.shading = cfg.shading;
			if (cfg.tol_deg) o.tol_deg = cfg.tol_deg;
			/* the port is only consulted for its format and order */
			pl_mem_init(&mem, dummy, pl_format_line_bytes(cfg.format, cfg.width), cfg.width,
			            cfg.height, cfg.format, cfg.order, &port);
			err = pl_render_arena_bytes(&fw_scene, &v, &o, &port, &ab);
			if (err) { printf("%s error %d\n", pl_method_name(m), err); continue; }
			memset(&st, 0, sizeof st);
			err = render(&cfg, &fb, &n, &st);
			if (err) { printf("%s error %d\n", pl_method_name(m), err); continue; }
			free(fb);
			printf("%s %zu %zu %d\n", pl_method_name(m), ab, st.framebuffer, st.framebuffer == 0);
		}
#endif
		return 0;
	}

	if (!method) usage();
#ifdef FW_PATTERN
	if (strcmp(method, "pattern") != 0) {
		fprintf(stderr, "fwref: built for the test pattern only\n");
		return 1;
	}
#else
	cfg.method = pl_method_find(method);
	if (!cfg.method) {
		fprintf(stderr, "fwref: no method %s in this build\n", method);
		return 1;
	}
#endif
	memset(&st, 0, sizeof st);
	err = render(&cfg, &fb, &n, &st);
	if (err) {
		fprintf(stderr, "fwref: render failed: pl_err %d\n", err);
		return 1;
	}
	if (out && write_file(out, fb, n) != 0) return 1;
	if (ppm && (cfg.format != PL_FMT_GRAY4 || write_oled_ppm(ppm, fb, cfg.width, cfg.height) != 0)) {
		fprintf(stderr, "fwref: --oled-ppm needs gray4\n");
		return 1;
	}
	free(fb);
	return 0;
}
