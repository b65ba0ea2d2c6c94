/* The V4L2 video-output port: TV encoders, video out of SoCs, loopback devices.
**
**   pl_v4l2 v; pl_v4l2_config c; pl_port port;
**   pl_v4l2_config_default(&c);
**   c.device = "/dev/video1"; c.format = PL_FMT_YUYV;
**   c.field = PL_V4L2_FIELD_ALTERNATE; c.std = PL_V4L2_STD_NTSC;
**   if (pl_v4l2_open(&v, &c) != 0) { fprintf(stderr, "%s\n", v.msg); ... }
**   pl_v4l2_port(&v, &port);      // format, and the order the field layout wants
**   ... pl_render(..., &port, ...) at v.width x v.height, once per frame ...
**   pl_v4l2_close(&v);
**
** Formats (S_FMT): rgb565 -> RGB565 ('RGBP'), xrgb8888 -> XBGR32 ('XR24', bytes
** B,G,R,X), xbgr8888 -> RGBX32 ('XB24'), rgb888 -> RGB24, bgr888 -> BGR24,
** yuyv -> YUYV, uyvy -> UYVY (BT.601 limited range, as the core packs them; TV-out
** hardware wants YUV), rgb332 -> RGB332, gray8 -> GREY.
**
** Field orders and the emission order the port asks of the core:
**   NONE            progressive; raster order; one buffer per frame
**   INTERLACED      both fields interleaved in one buffer, queued when both are
**                   done; the field the standard sends first is emitted first
**                   (NTSC: bottom, PAL and no standard: top)
**   INTERLACED_TB/BT the same with the temporal order stated
**   SEQ_TB / SEQ_BT one buffer, the first field's rows in its top half and the
**                   other's below (see pl_v4l2_buffer_row)
**   ALTERNATE       one buffer per field of height/2 rows, flagged TOP or BOTTOM:
**                   exactly the core's interlaced emission, so each field is
**                   queued as soon as it is rendered (field_end); the field the
**                   standard sends first goes first
** A driver that refuses the format or field order makes open fail with
** PL_ERR_UNSUPPORTED and a message saying what it offered instead (and, for a
** format, the list it enumerates). A size it adjusts is taken (v.width/height).
** Standards: S_STD PAL or NTSC when the output has standards (V4L2_OUT_CAP_STD).
** Streaming is mmap (REQBUFS, QUERYBUF, QBUF with bytesused and field, STREAMON,
** DQBUF): write() is not used. Every wait for a buffer to come back is bounded
** (timeout_ms, PL_ERR_TIMEOUT). The first frame is queued into every buffer, so
** drivers that need several queued buffers before they start do start, and a
** single still frame stays on the output. Single- and multi-planar (one plane)
** output queues are both handled.
*/
#ifndef PATCHLINE_V4L2_H
#define PATCHLINE_V4L2_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>
#include "port.h"

typedef enum pl_v4l2_field {
	PL_V4L2_FIELD_NONE = 0,
	PL_V4L2_FIELD_INTERLACED,
	PL_V4L2_FIELD_INTERLACED_TB,
	PL_V4L2_FIELD_INTERLACED_BT,
	PL_V4L2_FIELD_SEQ_TB,
	PL_V4L2_FIELD_SEQ_BT,
	PL_V4L2_FIELD_ALTERNATE
} pl_v4l2_field;

typedef enum pl_v4l2_std {
	PL_V4L2_STD_KEEP = 0,         /* do not set; use the output's current one */
	PL_V4L2_STD_PAL,
	PL_V4L2_STD_NTSC
} pl_v4l2_std;

#define PL_V4L2_MAX_BUFFERS 8

typedef struct pl_v4l2_config {
	const char *device;           /* required, e.g. "/dev/video1" */
	int output;                   /* output index to select, -1 (default): keep */
	pl_format format;             /* default yuyv */
	int32_t width, height;        /* frame size; 0: the driver's current */
	pl_v4l2_field field;          /* default NONE */
	pl_v4l2_std std;              /* default KEEP */
	unsigned buffers;             /* 2..PL_V4L2_MAX_BUFFERS, default 3 */
	int32_t timeout_ms;           /* bound of every buffer wait, default 1000 */
	volatile sig_atomic_t *stop;  /* when set, a buffer wait a signal interrupts
	                                 fails with PL_ERR_INTR; otherwise (and for
	                                 NULL) the wait goes on to its bound */
} pl_v4l2_config;

typedef struct pl_v4l2 {
	/* Read-only for the caller after a successful open. */
	int32_t width, height;        /* the frame (both fields) */
	pl_format format;
	pl_v4l2_field field;
	pl_order order;               /* emission order the port asks for */
	int bottom_first;             /* the standard sends the bottom field first */
	size_t bytesperline, sizeimage;
	uint32_t fourcc, v4l2_field;  /* as set */
	unsigned nbuf;
	uint32_t frames, fields;      /* frames and buffers queued so far */
	char card[32];
	char msg[320];
	/* Private. */
	int open_, fd_, mplane_, streaming_, cur_;   /* cur_: buffer being filled, -1 none */
	uint32_t buftype_;
	int queued_[PL_V4L2_MAX_BUFFERS];
	uint8_t *map_[PL_V4L2_MAX_BUFFERS];
	size_t len_[PL_V4L2_MAX_BUFFERS];
	int last_;                    /* the buffer queued last, -1 none */
	int32_t timeout_ms_, field_rows_[2];
	int field_i_;                 /* ALTERNATE: fields emitted in this frame */
	volatile sig_atomic_t *stop_;
} pl_v4l2;

/* Defaults: no device, output kept, yuyv, driver's size, field NONE, standard kept,
** 3 buffers, 1000 ms timeout. */
void pl_v4l2_config_default(pl_v4l2_config *c);

/* Opens the output, sets standard, format and field, maps the buffers. Returns 0
** or PL_ERR_NODEV, PL_ERR_PERM, PL_ERR_UNSUPPORTED (not an output device, format,
** field or standard refused: v->msg says what the driver offered), PL_ERR_DEVICE,
** PL_ERR_ARG. Nothing stays open on error. */
int pl_v4l2_open(pl_v4l2 *v, const pl_v4l2_config *c);

/* The port: v->format, v->order. Frames must be v->width x v->height. */
void pl_v4l2_port(pl_v4l2 *v, pl_port *port);

/* Stops streaming, unmaps and closes; safe on a zeroed or closed struct. */
int pl_v4l2_close(pl_v4l2 *v);

/* Row of the buffer that frame row y (of `height`) goes to, for a field layout;
** for ALTERNATE the row inside its field's buffer. */
int32_t pl_v4l2_buffer_row(pl_v4l2_field field, int32_t height, int32_t y);

/* The mapping and bytes of the buffer queued last (for tests that look at what
** went out), or NULL. */
const uint8_t *pl_v4l2_last_buffer(const pl_v4l2 *v, size_t *len);

/* "none", "interlaced", "interlaced-tb", "interlaced-bt", "seq-tb", "seq-bt",
** "alternate" <-> pl_v4l2_field; parse returns 0 or PL_ERR_ARG. */
const char *pl_v4l2_field_name(pl_v4l2_field f);
int pl_v4l2_field_parse(const char *name, pl_v4l2_field *f);

#endif
