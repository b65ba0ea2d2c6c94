/* The line-sized port: a pl_port whose operations hand each finished line to the
** sink (the seam in fw.h). No frame buffer anywhere: the core's pipeline owns one
** line buffer (or two, if the sink asks for DMA double buffering) in the arena. */
#include "fw.h"

static int op_frame_begin(void *ctx, const pl_frame_info *fi)
{
	fw_port_state *st = ctx;
	st->lines = 0;
	st->last_y = -1;
	return fw_sink_begin(fi, st->tag);
}

static int op_line(void *ctx, int32_t y, const uint8_t *px, size_t nbytes)
{
	fw_port_state *st = ctx;
	st->lines++;
	st->last_y = y;
	return fw_sink_line(y, px, nbytes);
}

static int op_sync(void *ctx)
{
	(void)ctx;
	return fw_sink_sync();
}

static int op_frame_end(void *ctx)
{
	(void)ctx;
	return fw_sink_end();
}

static const pl_port_ops fw_port_ops = {
	op_frame_begin, op_line, op_sync, 0, op_frame_end
};

void fw_port_make(pl_port *p, fw_port_state *st, pl_format f, pl_order o, const char *tag)
{
	st->tag = tag;
	st->lines = 0;
	st->last_y = -1;
	p->ops = &fw_port_ops;
	p->ctx = st;
	p->format = f;
	p->order = o;
	p->line_buffers = fw_sink_line_buffers();
}
