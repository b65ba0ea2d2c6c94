/* One frame's settings and the call that renders it: shared, compiled unchanged,
** by the firmware images and by the host reference (tests/firmware/fwref.c), so
** both sides render with exactly the same view, options and method. */
#ifndef FW_FRAME_H
#define FW_FRAME_H

#include "patchline.h"

typedef struct fw_frame_cfg {
	const pl_method *method;   /* ignored by the interim test pattern */
	int32_t width, height;
	pl_format format;
	pl_order order;
	uint32_t dice;             /* 0: the library's default */
	pl_shading shading;        /* PL_SHADE_DEFAULT: the library's default */
	pl_q16 tol_deg;            /* hybrid's tolerance, Q16 degrees; 0: its default */
} fw_frame_cfg;

/* Renders `scene` with cfg through `port`, working memory arena[0..arena_bytes).
** Returns 0 or a pl_err; stats may be NULL. */
int fw_frame_render(const pl_scene *scene, const fw_frame_cfg *cfg, const pl_port *port,
                    void *arena, size_t arena_bytes, pl_stats *stats);

/* The interim test pattern (pattern.c): a frame computed from (x, y) and a checksum
** of the scene's const data, sent through the port exactly like the pipeline does
** (frame_begin, line per row in the port's order, field_end, frame_end). Only
** rgb565 and gray4. Used to prove the chain while pl_render is not available. */
int fw_pattern_render(const pl_scene *scene, const fw_frame_cfg *cfg, const pl_port *port,
                      void *arena, size_t arena_bytes, pl_stats *stats);

#endif
