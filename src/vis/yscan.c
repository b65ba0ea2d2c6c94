/* The Y scan shared by the scan-line methods: the y order of primitives, the
** passes (fields), and the pool the active set lives in (see vis.h). */
#include "vis.h"

/* The row range of primitive k clipped to the image; 0 when it misses. */
static int clipped_rows(pl_yscan_rows_fn rows, void *ctx, uint32_t k, int32_t h,
                        int32_t *y0, int32_t *y1, int *err)
{
	int r = rows(ctx, k, y0, y1);
	if (r < 0) {
		*err = r;
		return 0;
	}
	if (r == PL_YSCAN_SKIP || *y1 < *y0 || *y1 < 0 || *y0 >= h)
		return 0;
	if (*y0 < 0)
		*y0 = 0;
	return 1;
}

size_t pl_yscan_bytes(const pl_frame *fr, uint32_t nprim)
{
	/* order, y0 and, while sorting, start */
	return 2 * (size_t)nprim * sizeof(uint16_t) + ((size_t)fr->height + 1) * sizeof(uint16_t) +
	       3 * PL_ARENA_ALIGN;
}

int pl_yscan_init(pl_yscan *ys, pl_frame *fr, uint32_t nprim, pl_yscan_rows_fn rows,
                  void *ctx)
{
	int32_t h = fr->height, r, y0, y1;
	uint32_t k, n = 0;
	int err = 0, compact = nprim < (uint32_t)h + 1;
	size_t mark;
	memset(ys, 0, sizeof *ys);
	if (nprim > 65535)
		return PL_ERR_ARG;
	ys->height = h;
	ys->porder = fr->port->order;
	ys->npasses = ys->porder == PL_ORDER_RASTER || h < 2 ? 1 : 2;
	/* compact: order and y0 below the start table, which goes when sorted */
	if (compact && (!(ys->order = pl_arena_array(fr->arena, nprim ? nprim : 1, sizeof *ys->order)) ||
	                !(ys->y0 = pl_arena_array(fr->arena, nprim ? nprim : 1, sizeof *ys->y0))))
		return PL_ERR_NOMEM;
	mark = pl_arena_mark(fr->arena);
	ys->start = pl_arena_array(fr->arena, (size_t)h + 1, sizeof *ys->start);
	if (!ys->start)
		return PL_ERR_NOMEM;
	memset(ys->start, 0, ((size_t)h + 1) * sizeof *ys->start);
	/* count: start[y0 + 1]++ */
	for (k = 0; k < nprim; k++) {
		if (clipped_rows(rows, ctx, k, h, &y0, &y1, &err)) {
			ys->start[y0 + 1]++;
			n++;
		}
		if (err)
			return err;
	}
	ys->n = n;
	if (!compact && !(ys->order = pl_arena_array(fr->arena, n ? n : 1, sizeof *ys->order)))
		return PL_ERR_NOMEM;
	for (r = 0; r < h; r++)
		ys->start[r + 1] = (uint16_t)(ys->start[r + 1] + ys->start[r]);
	/* place: start[y0] is the next free slot of bucket y0 (bumped while placing,
	** which leaves start[y0] = end of bucket y0 = old start[y0 + 1]) */
	for (k = 0; k < nprim; k++)
		if (clipped_rows(rows, ctx, k, h, &y0, &y1, &err))
			ys->order[ys->start[y0]++] = (uint16_t)k;
	if (err)
		return err;
	/* shift back: start[r] = #primitives with y0 < r */
	for (r = h; r > 0; r--)
		ys->start[r] = ys->start[r - 1];
	ys->start[0] = 0;
	if (compact) {
		/* bucket r is order[start[r] .. start[r + 1]) */
		for (r = 0; r < h; r++)
			for (k = ys->start[r]; k < ys->start[r + 1]; k++)
				ys->y0[k] = (uint16_t)r;
		ys->start = NULL;
		pl_arena_release(fr->arena, mark);
	}
	pl_yscan_pass(ys, 0);
	return 0;
}

void pl_yscan_pass(pl_yscan *ys, int p)
{
	ys->next = 0;
	if (ys->npasses == 1) {
		ys->first = 0;
		ys->step = 1;
	} else {
		/* interlaced: top field (even rows) first, or bottom (odd rows) first */
		int odd_first = ys->porder == PL_ORDER_INTERLACED_BOTTOM;
		ys->first = (p == 0) == odd_first ? 1 : 0;
		ys->step = 2;
	}
}

void pl_yscan_entering(pl_yscan *ys, int32_t y, uint32_t *a, uint32_t *b)
{
	uint32_t end;
	if (y < 0) {
		end = 0;
	} else if (y >= ys->height) {
		end = ys->n;
	} else if (ys->start) {
		end = ys->start[y + 1];
	} else {
		for (end = ys->next; end < ys->n && ys->y0[end] <= y; end++)
			;
	}
	*a = ys->next;
	*b = end > ys->next ? end : ys->next;
	ys->next = *b;
}

/* ---- the pool ----
** Units are PL_POOL_UNIT bytes, a multiple of PL_ARENA_ALIGN, so consecutive
** carves stay contiguous. Free blocks of one size are chained through their
** first uint16. */

void pl_pool_init(pl_pool *p, pl_arena *a)
{
	memset(p, 0, sizeof *p);
	p->arena = a;
	p->mark = pl_arena_mark(a);
}

void pl_pool_reset(pl_pool *p)
{
	pl_arena_release(p->arena, p->mark);
	p->base = NULL;
	p->units = 0;
	p->used = 0;
	p->ncls = 0;
	p->fit = 0;
	memset(p->small, 0, sizeof p->small);
}

/* The free-list link in a free block's first two bytes, byte by byte (any
** type's storage, and no memcpy call on cores where -Os keeps it one). */
static inline uint16_t link_get(const pl_pool *p, uint32_t h)
{
	const unsigned char *b = pl_pool_ptr(p, h);
	return (uint16_t)(b[0] | b[1] << 8);
}

static inline void link_set(const pl_pool *p, uint32_t h, uint32_t nx)
{
	unsigned char *b = pl_pool_ptr(p, h);
	b[0] = (unsigned char)nx;
	b[1] = (unsigned char)(nx >> 8);
}

static uint32_t units_of(size_t bytes)
{
	size_t u = (bytes + PL_POOL_UNIT - 1) / PL_POOL_UNIT;
	return u ? (uint32_t)(u > 65535 ? 65535 : u) : 1u;
}

uint32_t pl_pool_alloc(pl_pool *p, size_t bytes)
{
	uint32_t u = units_of(bytes), h;
	int c;
	if (bytes > (size_t)PL_POOL_MAX_UNITS * PL_POOL_UNIT)
		return 0;
	if (u < PL_POOL_SMALL) {
		if ((h = p->small[u]) != 0) {
			uint16_t nx;
			nx = link_get(p, h);
			p->small[u] = nx;
			p->used += u;
			return h;
		}
	} else {
		for (c = 0; c < p->ncls; c++)
			if (p->cls_size[c] == u && p->cls_head[c]) {
				uint16_t nx;
				h = p->cls_head[c];
				nx = link_get(p, h);
				p->cls_head[c] = nx;
				p->used += u;
				return h;
			}
	}
	return pl_pool_alloc_carve(p, u);
}

uint32_t pl_pool_alloc_carve(pl_pool *p, uint32_t u)
{
	uint32_t h;
	unsigned char *m;
	if (p->units + u > PL_POOL_MAX_UNITS)
		return 0;
	/* PL_ARENA_ALIGN divides PL_POOL_UNIT (both powers of two, align <= 16) or is
	** larger, in which case a carve may be padded: then the pool restarts its
	** contiguity check below and fails cleanly */
	m = pl_arena_alloc(p->arena, (size_t)u * PL_POOL_UNIT);
	if (!m)
		return 0;
	if (!p->base)
		p->base = m;
	else if (m != p->base + (size_t)p->units * PL_POOL_UNIT)
		return 0;   /* something else was carved from the arena meanwhile */
	h = p->units + 1;
	p->units += u;
	p->used += u;
	if (p->used > p->peak)
		p->peak = p->used;
	return h;
}

void pl_pool_free(pl_pool *p, uint32_t h, size_t bytes)
{
	uint32_t u = units_of(bytes);
	uint16_t nx;
	int c;
	if (!h)
		return;
	p->used -= u;
	if (u < PL_POOL_SMALL) {
		nx = p->small[u];
		link_set(p, h, nx);
		p->small[u] = (uint16_t)h;
		return;
	}
	for (c = 0; c < p->ncls; c++)
		if (p->cls_size[c] == u)
			break;
	if (c == p->ncls) {
		if (p->ncls == PL_POOL_CLASSES)
			return;   /* an unusual size: the block stays carved until the reset */
		p->cls_size[c] = (uint16_t)u;
		p->cls_head[c] = 0;
		p->ncls++;
	}
	nx = p->cls_head[c];
	link_set(p, h, nx);
	p->cls_head[c] = (uint16_t)h;
}

/* Blocks of many sizes (pl_pool_alloc_fit): one free list in address order,
** each free block headed by its next handle and its size; best fit, split from
** the block's end, neighbours merged when freed, and a free block at the top
** gives its units back, so blocks of one size reuse what blocks of another left
** (the hybrid teapot frame: 10,320 -> 8,848 bytes of pool at its peak). */
typedef struct fit_hdr {
	uint16_t next, units;
} fit_hdr;

static inline fit_hdr *fit_at(const pl_pool *p, uint32_t h)
{
	return (fit_hdr *)pl_pool_ptr(p, h);
}

uint32_t pl_pool_alloc_fit(pl_pool *p, size_t bytes)
{
	uint32_t u = units_of(bytes), h, best = 0, prev = 0, bprev = 0;
	if (bytes > (size_t)PL_POOL_MAX_UNITS * PL_POOL_UNIT)
		return 0;
	for (h = p->fit; h; prev = h, h = fit_at(p, h)->next) {
		uint32_t n = fit_at(p, h)->units;
		if (n >= u && (!best || n < fit_at(p, best)->units)) {
			best = h;
			bprev = prev;
			if (n == u)
				break;
		}
	}
	if (!best)
		return pl_pool_alloc_carve(p, u);
	p->used += u;
	if (p->used > p->peak)
		p->peak = p->used;
	if (fit_at(p, best)->units == u) {
		if (bprev)
			fit_at(p, bprev)->next = fit_at(p, best)->next;
		else
			p->fit = fit_at(p, best)->next;
		return best;
	}
	fit_at(p, best)->units = (uint16_t)(fit_at(p, best)->units - u);
	return best + fit_at(p, best)->units;
}

void pl_pool_free_fit(pl_pool *p, uint32_t h, size_t bytes)
{
	uint32_t u = units_of(bytes), prev = 0, pp = 0, nx, b, bpred;
	size_t end;
	if (!h)
		return;
	p->used -= u;
	/* into the list (prev < h < nx), merged with its neighbours */
	for (nx = p->fit; nx && nx < h; pp = prev, prev = nx, nx = fit_at(p, nx)->next)
		;
	fit_at(p, h)->units = (uint16_t)u;
	fit_at(p, h)->next = (uint16_t)nx;
	if (nx && h + u == nx) {
		fit_at(p, h)->units = (uint16_t)(u + fit_at(p, nx)->units);
		fit_at(p, h)->next = fit_at(p, nx)->next;
	}
	if (prev && prev + fit_at(p, prev)->units == h) {
		fit_at(p, prev)->units = (uint16_t)(fit_at(p, prev)->units + fit_at(p, h)->units);
		fit_at(p, prev)->next = fit_at(p, h)->next;
		b = prev;
		bpred = pp;
	} else {
		if (prev)
			fit_at(p, prev)->next = (uint16_t)h;
		else
			p->fit = (uint16_t)h;
		b = h;
		bpred = prev;
	}
	/* a free block ending at the top: its units go back to the arena (when the
	** pool is still what the arena carved last) */
	end = (size_t)(p->base - p->arena->base) + (size_t)p->units * PL_POOL_UNIT;
	if (b + fit_at(p, b)->units == p->units + 1 && pl_arena_mark(p->arena) == end) {
		if (bpred)
			fit_at(p, bpred)->next = 0;
		else
			p->fit = 0;
		p->units = b - 1;
		pl_arena_release(p->arena, end - (size_t)fit_at(p, b)->units * PL_POOL_UNIT);
	}
}

void pl_pool_shrink_fit(pl_pool *p, uint32_t h, size_t bytes, size_t keep)
{
	uint32_t u = units_of(bytes), k = units_of(keep);
	if (h && k < u)
		pl_pool_free_fit(p, h + k, (size_t)(u - k) * PL_POOL_UNIT);
}
