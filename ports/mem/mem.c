/* The memory port (see include/patchline/mem.h). */
#include "patchline.h"
#if defined(__STDC_HOSTED__) && __STDC_HOSTED__
#include <string.h>
#else
void *memcpy(void *restrict d, const void *restrict s, size_t n);  /* no libc headers */
#endif
#include "patchline/mem.h"

static int mem_frame_begin(void *ctx, const pl_frame_info *fi)
{
	pl_mem *m = ctx;
	if (fi->width != m->width || fi->height != m->height ||
	    fi->line_bytes > m->stride)
		return PL_ERR_ARG;
	m->lines = 0;
	return 0;
}

static int mem_line(void *ctx, int32_t y, const uint8_t *px, size_t nbytes)
{
	pl_mem *m = ctx;
	if (y < 0 || y >= m->height || nbytes > m->stride)
		return PL_ERR_ARG;
	memcpy(m->buf + (size_t)y * m->stride, px, nbytes);
	m->lines++;
	return 0;
}

static int mem_frame_end(void *ctx)
{
	pl_mem *m = ctx;
	m->frames++;
	return 0;
}

static const pl_port_ops mem_ops = {
	mem_frame_begin, mem_line, NULL, NULL, mem_frame_end
};

int pl_mem_init(pl_mem *m, void *buf, size_t stride, int32_t width, int32_t height,
                pl_format format, pl_order order, pl_port *port)
{
	if (!m || !buf || !port || width < 1 || height < 1 || width > PL_MAX_WIDTH ||
	    height > PL_MAX_HEIGHT || (unsigned)format >= PL_FMT_COUNT ||
	    stride < pl_format_line_bytes(format, width))
		return PL_ERR_ARG;
	m->buf = buf;
	m->stride = stride;
	m->width = width;
	m->height = height;
	m->lines = 0;
	m->frames = 0;
	port->ops = &mem_ops;
	port->ctx = m;
	port->format = format;
	port->order = order;
	port->line_buffers = 1;
	return 0;
}
