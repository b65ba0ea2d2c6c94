/* The arena: all working memory of a render comes from one caller-given buffer.
**
** Allocation is a bump of `top`; pl_arena_mark()/pl_arena_release() free in stack
** order. `peak` records the most bytes held at once since init (or the last
** pl_arena_reset_peak()), which is what --stats reports as arena_peak. The core
** never calls malloc: size the buffer with pl_render_arena_bytes() at run time or
** the PL_*_ARENA_BYTES macros of render.h at compile time.
*/
#ifndef PATCHLINE_ARENA_H
#define PATCHLINE_ARENA_H

#include <stddef.h>

typedef struct pl_arena {
	unsigned char *base;  /* caller's buffer (may be NULL with size 0) */
	size_t size;          /* bytes in the buffer */
	size_t top;           /* bytes in use */
	size_t peak;          /* most bytes in use at once */
	size_t short_by;      /* after a failed allocation: bytes that were missing */
} pl_arena;

/* Starts an empty arena on buf[0..size). The buffer is not touched. */
void pl_arena_init(pl_arena *a, void *buf, size_t size);

/* Returns n bytes aligned to PL_ARENA_ALIGN, or NULL (and records short_by) when
** the arena is short. n == 0 returns a valid, unique-enough pointer to 0 bytes. */
void *pl_arena_alloc(pl_arena *a, size_t n);

/* pl_arena_alloc() for count elements of size bytes; NULL also on overflow. */
void *pl_arena_array(pl_arena *a, size_t count, size_t size);

/* The current top, to give back everything allocated after it later. */
size_t pl_arena_mark(const pl_arena *a);

/* Frees every allocation made after `mark` was taken. */
void pl_arena_release(pl_arena *a, size_t mark);

/* Starts peak counting again from the current top. */
void pl_arena_reset_peak(pl_arena *a);

#endif
