/* The arena (include/patchline/arena.h). Invariant: top <= size; every block
** handed out starts at an address aligned to PL_ARENA_ALIGN. */
#include "../core.h"

void pl_arena_init(pl_arena *a, void *buf, size_t size)
{
	a->base = buf;
	a->size = buf ? size : 0;
	a->top = 0;
	a->peak = 0;
	a->short_by = 0;
}

void *pl_arena_alloc(pl_arena *a, size_t n)
{
	size_t pad, need;
	void *p;
	if (!a->base) {
		a->short_by = n + PL_ARENA_ALIGN;
		return NULL;
	}
	pad = (size_t)(0u - (uintptr_t)(a->base + a->top)) & (PL_ARENA_ALIGN - 1);
	need = n + pad;
	if (need < n || need > a->size - a->top) {
		a->short_by = need < n ? (size_t)-1 : need - (a->size - a->top);
		return NULL;
	}
	p = a->base + a->top + pad;
	a->top += need;
	if (a->top > a->peak)
		a->peak = a->top;
	return p;
}

void *pl_arena_array(pl_arena *a, size_t count, size_t size)
{
	if (size && count > (size_t)-1 / size) {
		a->short_by = (size_t)-1;
		return NULL;
	}
	return pl_arena_alloc(a, count * size);
}

size_t pl_arena_mark(const pl_arena *a)
{
	return a->top;
}

void pl_arena_release(pl_arena *a, size_t mark)
{
	if (mark <= a->top)
		a->top = mark;
}

void pl_arena_reset_peak(pl_arena *a)
{
	a->peak = a->top;
}
