/* See frame.h. Built with -DFW_PATTERN while the core cannot render yet. */
#include "frame.h"

int fw_frame_render(const pl_scene *scene, const fw_frame_cfg *cfg, const pl_port *port,
                    void *arena, size_t arena_bytes, pl_stats *stats)
{
#ifdef FW_PATTERN
	return fw_pattern_render(scene, cfg, port, arena, arena_bytes, stats);
#else
	pl_view v;
	pl_render_opts o;
	pl_arena a;

	pl_view_fit(&v, scene, cfg->width, cfg->height);
	pl_render_opts_default(&o);
	o.method = cfg->method;
	if (cfg->dice) o.dice = cfg->dice;
	o.shading = cfg->shading;
	if (cfg->tol_deg) o.tol_deg = cfg->tol_deg;
	pl_arena_init(&a, arena, arena_bytes);
	return pl_render(scene, &v, &o, port, &a, stats);
#endif
}
