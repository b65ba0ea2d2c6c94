/* Frames the VM tests draw (see frames.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "frames.h"
#include "patchline/mem.h"

static const char *data_dir = "tests/data";

void vm_frames_data_dir(const char *dir)
{
	data_dir = dir;
}

/* The synthetic frame's colour at (x, y), Q15 per channel. */
static void pattern_px(unsigned v, int32_t w, int32_t h, int32_t x, int32_t y, pl_c15 c[3])
{
	int32_t wx = w > 1 ? w - 1 : 1, hy = h > 1 ? h - 1 : 1;
	int32_t xs = (x + (int32_t)v * 37) % w;
	c[0] = (pl_c15)((int64_t)xs * PL_C_ONE / wx);
	c[1] = (pl_c15)((int64_t)y * PL_C_ONE / hy);
	c[2] = (pl_c15)((((x >> 4) + (y >> 4) + (int32_t)v) & 1) ? PL_C_ONE * 3 / 4 : PL_C_ONE / 8);
	if (x < 24 && y < 16) {               /* white block at the top left */
		c[0] = c[1] = c[2] = PL_C_ONE;
	} else if (x >= w - 32 && y < 8) {    /* red bar at the top right */
		c[0] = PL_C_ONE; c[1] = 0; c[2] = 0;
	} else if (x < 8 && y >= h - 40) {    /* green bar at the bottom left */
		c[0] = 0; c[1] = PL_C_ONE; c[2] = 0;
	} else if (x == y % w) {              /* a diagonal */
		c[0] = c[1] = c[2] = 0;
	}
}

static int pattern_send(unsigned v, const pl_port *port, int32_t w, int32_t h,
                        char *msg, size_t msglen)
{
	pl_frame_info fi;
	pl_c15 *rgb;
	uint8_t *line;
	pl_dither d = pl_dither_resolve(port->format, PL_DITHER_DEFAULT);
	int32_t k, first = pl_order_first_field_rows(port->order, h);
	int err = 0;

	fi.width = w;
	fi.height = h;
	fi.format = port->format;
	fi.order = port->order;
	fi.line_bytes = pl_format_line_bytes(port->format, w);
	rgb = malloc((size_t)w * 3 * sizeof *rgb);
	line = malloc(fi.line_bytes + 16);
	if (!rgb || !line) {
		free(rgb); free(line);
		snprintf(msg, msglen, "out of memory");
		return PL_ERR_NOMEM;
	}
	if (port->ops->frame_begin && (err = port->ops->frame_begin(port->ctx, &fi)) != 0)
		goto out;
	for (k = 0; k < h; k++) {
		int32_t y = pl_order_row(port->order, h, k), x;
		for (x = 0; x < w; x++)
			pattern_px(v, w, h, x, y, rgb + 3 * x);
		pl_pixel_pack_line(port->format, d, y, w, rgb, NULL, line);
		if ((err = port->ops->line(port->ctx, y, line, fi.line_bytes)) != 0)
			goto out;
		if (port->ops->field_end && port->order != PL_ORDER_RASTER && k == first - 1 && first < h)
			if ((err = port->ops->field_end(port->ctx, 0)) != 0)
				goto out;
	}
	if (port->ops->field_end &&
	    (err = port->ops->field_end(port->ctx, port->order == PL_ORDER_RASTER || first == h ? 0 : 1)) != 0)
		goto out;
	if (port->ops->frame_end)
		err = port->ops->frame_end(port->ctx);
out:
	if (err)
		snprintf(msg, msglen, "port error %d", err);
	free(rgb);
	free(line);
	return err;
}

int vm_frame_send(const char *spec, const pl_port *port, int32_t w, int32_t h,
                  char *msg, size_t msglen)
{
	unsigned v = 0;
	if (strncmp(spec, "pattern", 7) == 0) {
		if (spec[7] == ':')
			v = (unsigned)atoi(spec + 8);
		return pattern_send(v, port, w, h, msg, msglen);
	}
	snprintf(msg, msglen, "unknown frame spec '%s'", spec);
	return PL_ERR_ARG;
}

int vm_frame_image(const char *spec, pl_format f, int32_t w, int32_t h,
                   uint8_t *out, size_t stride, char *msg, size_t msglen)
{
	pl_mem m;
	pl_port port;
	int err = pl_mem_init(&m, out, stride, w, h, f, PL_ORDER_RASTER, &port);
	if (err) {
		snprintf(msg, msglen, "pl_mem_init: error %d", err);
		return err;
	}
	(void)data_dir;
	return vm_frame_send(spec, &port, w, h, msg, msglen);
}

unsigned char *vm_ppm_load(const char *path, int *w, int *h)
{
	FILE *f = fopen(path, "rb");
	unsigned char *px;
	int maxv;
	if (!f)
		return NULL;
	if (fscanf(f, "P6 %d %d %d", w, h, &maxv) != 3 || maxv != 255 || *w <= 0 || *h <= 0 ||
	    *w > 8192 || *h > 8192 || fgetc(f) == EOF) {
		fclose(f);
		return NULL;
	}
	px = malloc((size_t)*w * (size_t)*h * 3);
	if (px && fread(px, 3, (size_t)*w * (size_t)*h, f) != (size_t)*w * (size_t)*h) {
		free(px);
		px = NULL;
	}
	fclose(f);
	return px;
}

long vm_rows_differ(pl_format f, const uint8_t *img, size_t stride, int32_t first, int32_t step,
                    int32_t n, const unsigned char *rgb, int32_t w)
{
	unsigned char *row = malloc((size_t)w * 3);
	long bad = 0;
	int32_t r;
	if (!row)
		return -1;
	for (r = 0; r < n; r++) {
		pl_pixel_unpack_line(f, w, img + (size_t)r * stride, row);
		if (memcmp(row, rgb + (size_t)(first + r * step) * (size_t)w * 3, (size_t)w * 3) != 0)
			bad++;
	}
	free(row);
	return bad;
}
