/* The memory port: a frame buffer in caller memory, in any pixel format, with any
** stride, filled in raster or interlaced order. The port every host test uses,
** and the simplest model of a display.
**
**   static uint8_t fb[240][320 * 3];
**   pl_mem m; pl_port port;
**   pl_mem_init(&m, fb, sizeof fb[0], 320, 240, PL_FMT_RGB888, PL_ORDER_RASTER, &port);
**   pl_render(&scene, &view, &opts, &port, &arena, NULL);
*/
#ifndef PATCHLINE_MEM_H
#define PATCHLINE_MEM_H

#include <stddef.h>
#include <stdint.h>
#include "port.h"

typedef struct pl_mem {
	uint8_t *buf;             /* row y starts at buf + y * stride */
	size_t stride;            /* bytes per row, >= pl_format_line_bytes(format, width) */
	int32_t width, height;
	uint32_t lines;           /* lines received in the last frame */
	uint32_t frames;          /* frames completed */
} pl_mem;

/* Sets up the memory frame buffer and the port that writes into it. Returns 0, or
** PL_ERR_ARG when buf is NULL, a size is out of range, or stride is too small. */
int pl_mem_init(pl_mem *m, void *buf, size_t stride, int32_t width, int32_t height,
                pl_format format, pl_order order, pl_port *port);

#endif
