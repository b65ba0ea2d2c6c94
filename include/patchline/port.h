/* The port interface: where finished pixels leave the core.
**
** A port is a const table of operations plus its state (owned by the caller). The
** pipeline calls it per line, never per pixel, with the line's y, in the order the
** port asks for; so raster and interlaced emission need nothing special from a
** port. Every operation returns 0 or a negative pl_err; an error aborts the frame
** and pl_render() returns it. Optional operations may be NULL.
*/
#ifndef PATCHLINE_PORT_H
#define PATCHLINE_PORT_H

#include <stddef.h>
#include <stdint.h>
#include "pixel.h"

typedef enum pl_order {
	PL_ORDER_RASTER = 0,          /* 0, 1, 2, ... */
	PL_ORDER_INTERLACED,          /* top field first: 0, 2, 4, ... then 1, 3, 5, ... */
	PL_ORDER_INTERLACED_BOTTOM    /* bottom field first (NTSC): 1, 3, 5, ... then 0, 2, ... */
} pl_order;

typedef struct pl_frame_info {
	int32_t width, height;
	pl_format format;
	pl_order order;
	size_t line_bytes;            /* bytes handed to line() each time */
} pl_frame_info;

typedef struct pl_port_ops {
	/* Optional: a frame starts (USB frame header, V4L2 buffer dequeue ...). */
	int (*frame_begin)(void *ctx, const pl_frame_info *fi);
	/* Required: one finished line of packed pixels for row y. The port must be
	** done with `px` when it returns, unless it asked for two line buffers. */
	int (*line)(void *ctx, int32_t y, const uint8_t *px, size_t nbytes);
	/* Optional: with line_buffers == 2 the pipeline alternates two buffers and
	** calls sync() before it reuses one (a DMA transfer still reading it). */
	int (*sync)(void *ctx);
	/* Optional: the last line of field `field` (0 = first emitted) was sent; in
	** raster order called once, with field 0. */
	int (*field_end)(void *ctx, int field);
	/* Optional: the frame is complete (page flip, buffer queue ...). Called only
	** after every line was sent without error. */
	int (*frame_end)(void *ctx);
} pl_port_ops;

typedef struct pl_port {
	const pl_port_ops *ops;
	void *ctx;
	pl_format format;             /* what the port takes */
	pl_order order;               /* the emission order it wants */
	unsigned line_buffers;        /* 1 (default, 0 also means 1) or 2 */
} pl_port;

/* The k-th emitted row (k in [0, height)) of `order`; -1 for k outside that
** range; an unknown order counts as raster. */
int32_t pl_order_row(pl_order order, int32_t height, int32_t k);
/* How many rows the first field of `order` has (height for raster; 0 for a
** bottom-first frame one row high, whose only row is in the second field). */
int32_t pl_order_first_field_rows(pl_order order, int32_t height);

#endif
