/* The interim test pattern: see frame.h. Independent of the core (it runs while
** the core cannot render), so it has its own emission order and packing. */
#include <string.h>
#include "frame.h"

static uint32_t mix(uint32_t h, int32_t v)
{
	return (h ^ (uint32_t)v) * 16777619u;
}

/* FNV-style checksum of the scene's const data: makes the pattern depend on the
** scene, so the scene is linked into flash and read from it. */
static uint32_t scene_sum(const pl_scene *s)
{
	uint32_t h = 2166136261u, i, j;
	int a, b;
	for (i = 0; i < s->nobj; i++) {
		const pl_object *o = &s->obj[i];
		if (o->patches)
			for (j = 0; j < o->patches->n; j++)
				for (a = 0; a < 4; a++)
					for (b = 0; b < 4; b++) {
						const pl_vec3 *p = &o->patches->patch[j].b[a][b];
						h = mix(mix(mix(h, p->x), p->y), p->z);
					}
		if (o->mesh)
			for (j = 0; j < o->mesh->npos; j++)
				h = mix(mix(mix(h, o->mesh->pos[j].x), o->mesh->pos[j].y), o->mesh->pos[j].z);
	}
	return h;
}

static int32_t order_row(pl_order o, int32_t h, int32_t k)
{
	int32_t f;
	if (o == PL_ORDER_INTERLACED) {
		f = (h + 1) / 2;
		return k < f ? 2 * k : 2 * (k - f) + 1;
	}
	if (o == PL_ORDER_INTERLACED_BOTTOM) {
		f = h / 2;
		return k < f ? 2 * k + 1 : 2 * (k - f);
	}
	return k;
}

int fw_pattern_render(const pl_scene *scene, const fw_frame_cfg *cfg, const pl_port *port,
                      void *arena, size_t arena_bytes, pl_stats *stats)
{
	const int32_t w = cfg->width, h = cfg->height;
	uint32_t sum = scene_sum(scene);
	uint8_t *line = arena;
	pl_frame_info fi;
	int32_t k, x, y, first;
	int err;

	if (w <= 0 || h <= 0 || w > 4096 || h > 4096) return PL_ERR_ARG;
	if (cfg->format == PL_FMT_RGB565) fi.line_bytes = (size_t)w * 2;
	else if (cfg->format == PL_FMT_GRAY4) fi.line_bytes = ((size_t)w + 1) / 2;
	else return PL_ERR_UNSUPPORTED;
	if (fi.line_bytes > arena_bytes) return PL_ERR_NOMEM;
	fi.width = w;
	fi.height = h;
	fi.format = cfg->format;
	fi.order = port->order;
	first = port->order == PL_ORDER_RASTER ? h
	      : port->order == PL_ORDER_INTERLACED ? (h + 1) / 2 : h / 2;
	if (stats) memset(stats, 0, sizeof *stats);

	if (port->ops->frame_begin && (err = port->ops->frame_begin(port->ctx, &fi)) != 0)
		return err;
	for (k = 0; k < h; k++) {
		y = order_row(port->order, h, k);
		memset(line, 0, fi.line_bytes);
		for (x = 0; x < w; x++) {
			uint32_t r = (uint32_t)(x * 31 / w) ^ (sum & 7u);
			uint32_t g = (uint32_t)(y * 63 / h);
			uint32_t b = ((uint32_t)(x + y) >> 3 ^ (sum >> 8)) & 31u;
			if (cfg->format == PL_FMT_RGB565) {
				uint32_t v = (r & 31u) << 11 | g << 5 | b;
				line[2 * x] = (uint8_t)(v & 0xFFu);
				line[2 * x + 1] = (uint8_t)(v >> 8);
			} else {
				uint32_t l = ((uint32_t)(x >> 3) + (uint32_t)(y >> 3) + sum) & 15u;
				line[x / 2] = (uint8_t)(line[x / 2] | (x & 1 ? l : l << 4));
			}
		}
		if ((err = port->ops->line(port->ctx, y, line, fi.line_bytes)) != 0) return err;
		if (stats) stats->lines++;
		if (port->ops->field_end && (k == first - 1 || k == h - 1) && first < h
		    && (err = port->ops->field_end(port->ctx, k == h - 1)) != 0)
			return err;
		if (port->ops->field_end && first == h && k == h - 1
		    && (err = port->ops->field_end(port->ctx, 0)) != 0)
			return err;
	}
	if (port->ops->frame_end) return port->ops->frame_end(port->ctx);
	return 0;
}
