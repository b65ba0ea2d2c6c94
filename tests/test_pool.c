/* The active-set pool (src/vis/yscan.c): blocks of many sizes through
** pl_pool_alloc_fit / pl_pool_free_fit (best fit, split, merged, the top given
** back) never overlap, keep their bytes, reuse what was freed, and give the
** arena back when all are freed; mixed with the exact-size calls. */
#include <stdlib.h>
#include <string.h>
#include "pltest.h"
#include "../src/vis/vis.h"

#define NB 64

static unsigned char buf[64 * 1024];

/* A deterministic generator (tests must not depend on the C library's rand). */
static uint32_t rng = 12345;
static uint32_t next_rand(void)
{
	rng = rng * 1103515245u + 12345u;
	return rng >> 8;
}

static void fill(const pl_pool *p, uint32_t h, size_t n, unsigned char v)
{
	memset(pl_pool_ptr(p, h), v, n);
}

static int intact(const pl_pool *p, uint32_t h, size_t n, unsigned char v)
{
	const unsigned char *m = pl_pool_ptr(p, h);
	size_t i;
	for (i = 0; i < n; i++)
		if (m[i] != v)
			return 0;
	return 1;
}

static void test_fit_random(void)
{
	pl_arena a;
	pl_pool p;
	uint32_t h[NB];
	size_t sz[NB];
	int fit[NB], k, bad = 0;
	size_t mark;
	pl_arena_init(&a, buf, sizeof buf);
	(void)pl_arena_alloc(&a, 40);        /* the pool starts above other data */
	mark = pl_arena_mark(&a);
	pl_pool_init(&p, &a);
	memset(h, 0, sizeof h);
	for (k = 0; k < 20000; k++) {
		int i = (int)(next_rand() % NB);
		if (h[i]) {
			if (!intact(&p, h[i], sz[i], (unsigned char)(i + 1)))
				bad++;
			if (fit[i])
				pl_pool_free_fit(&p, h[i], sz[i]);
			else
				pl_pool_free(&p, h[i], sz[i]);
			h[i] = 0;
		} else {
			fit[i] = i % 4 != 0;            /* a quarter through the exact-size calls */
			sz[i] = fit[i] ? 8 + next_rand() % 500 : 32;
			h[i] = fit[i] ? pl_pool_alloc_fit(&p, sz[i]) : pl_pool_alloc(&p, sz[i]);
			if (!h[i]) {
				bad++;
				continue;
			}
			fill(&p, h[i], sz[i], (unsigned char)(i + 1));
		}
	}
	CHECK_EQ(bad, 0);
	/* the pool holds at most what NB blocks of the largest size need */
	CHECK(a.peak - mark <= (size_t)NB * 512 + 16);
	for (k = 0; k < NB; k++)
		if (h[k]) {
			CHECK(intact(&p, h[k], sz[k], (unsigned char)(k + 1)));
			if (fit[k])
				pl_pool_free_fit(&p, h[k], sz[k]);
			else
				pl_pool_free(&p, h[k], sz[k]);
		}
	CHECK_EQ(p.used, 0);
	pl_pool_reset(&p);
	CHECK_EQ(pl_arena_mark(&a), mark);
}

static void test_fit_reuse(void)
{
	pl_arena a;
	pl_pool p;
	uint32_t x, y, z, w;
	size_t top;
	pl_arena_init(&a, buf, sizeof buf);
	pl_pool_init(&p, &a);
	x = pl_pool_alloc_fit(&p, 368);
	y = pl_pool_alloc_fit(&p, 192);
	z = pl_pool_alloc_fit(&p, 368);
	CHECK(x && y && z);
	top = pl_arena_mark(&a);
	/* a freed 368-byte block takes a 192- and a 128-byte one (split) */
	pl_pool_free_fit(&p, x, 368);
	w = pl_pool_alloc_fit(&p, 192);
	CHECK(w != 0 && pl_pool_alloc_fit(&p, 128) != 0);
	CHECK_EQ(pl_arena_mark(&a), top);
	/* y freed between two free neighbours: merged into one block of 192 + 192
	** + ... that a 368-byte block fits in again */
	pl_pool_free_fit(&p, w, 192);
	pl_pool_free_fit(&p, y, 192);
	CHECK(pl_pool_alloc_fit(&p, 368) != 0);
	CHECK_EQ(pl_arena_mark(&a), top);
	/* the top block freed: its bytes go back to the arena */
	pl_pool_free_fit(&p, z, 368);
	CHECK(pl_arena_mark(&a) < top);
	/* something else carved above the pool: nothing is given back */
	z = pl_pool_alloc_fit(&p, 368);
	CHECK(z != 0);
	top = pl_arena_mark(&a);
	(void)pl_arena_alloc(&a, 16);
	pl_pool_free_fit(&p, z, 368);
	CHECK_EQ(pl_arena_mark(&a), top + 16);
}

static void test_fit_shrink(void)
{
	pl_arena a;
	pl_pool p;
	uint32_t x, y, z;
	size_t top;
	pl_arena_init(&a, buf, sizeof buf);
	pl_pool_init(&p, &a);
	x = pl_pool_alloc_fit(&p, 368);
	y = pl_pool_alloc_fit(&p, 64);
	CHECK(x && y);
	fill(&p, x, 200, 7);
	top = pl_arena_mark(&a);
	/* the end of x back to the pool: a 168-byte block fits there, no growth */
	pl_pool_shrink_fit(&p, x, 368, 200);
	z = pl_pool_alloc_fit(&p, 168);
	CHECK(z > x && z < y);
	CHECK_EQ(pl_arena_mark(&a), top);
	CHECK(intact(&p, x, 200, 7));
	/* x freed as the 200-byte block it now is, z too: one block again */
	pl_pool_free_fit(&p, x, 200);
	pl_pool_free_fit(&p, z, 168);
	CHECK(pl_pool_alloc_fit(&p, 368) == x);
	CHECK_EQ(p.used, (368 + 64) / PL_POOL_UNIT);
}

int main(void)
{
	RUN(test_fit_random);
	RUN(test_fit_reuse);
	RUN(test_fit_shrink);
	return pl_test_report();
}
