/* The string.h routines a freestanding image needs: GCC emits calls to memcpy,
** memmove and memset for struct copies and clears even with -ffreestanding, and
** the core uses them and memcmp/strlen/strcmp. Small: memcpy and memset move
** aligned words (4 at a time), the rest goes byte by byte. Built with -fno-builtin
** -fno-tree-loop-distribute-patterns so the compiler does not turn these loops
** back into calls to themselves.
** (Debian's RV32 toolchain has no libc; the ARM image uses these too, so both
** targets run the same code.)
*/
#include <stddef.h>
#include <stdint.h>
#include "string.h"

/* A word that may alias anything (the copy loops move any type). */
typedef uint32_t __attribute__((may_alias)) word;

void *memcpy(void *restrict d, const void *restrict s, size_t n)
{
	unsigned char *dp = d;
	const unsigned char *sp = s;
	if ((((uintptr_t)dp | (uintptr_t)sp) & 3u) == 0) {
		word *dw = (void *)dp;
		const word *sw = (const void *)sp;
		for (; n >= 16; n -= 16, dw += 4, sw += 4) {
			dw[0] = sw[0]; dw[1] = sw[1]; dw[2] = sw[2]; dw[3] = sw[3];
		}
		for (; n >= 4; n -= 4) *dw++ = *sw++;
		dp = (void *)dw;
		sp = (const void *)sw;
	}
	while (n--) *dp++ = *sp++;
	return d;
}

void *memmove(void *d, const void *s, size_t n)
{
	unsigned char *dp = d;
	const unsigned char *sp = s;
	if (dp < sp) {
		while (n--) *dp++ = *sp++;
	} else {
		while (n--) dp[n] = sp[n];
	}
	return d;
}

void *memset(void *d, int c, size_t n)
{
	unsigned char *dp = d;
	unsigned char b = (unsigned char)c;
	while (n && ((uintptr_t)dp & 3u)) { *dp++ = b; n--; }
	if (n >= 4) {
		word v = 0x01010101u * b, *dw = (void *)dp;
		for (; n >= 16; n -= 16, dw += 4) { dw[0] = v; dw[1] = v; dw[2] = v; dw[3] = v; }
		for (; n >= 4; n -= 4) *dw++ = v;
		dp = (void *)dw;
	}
	while (n--) *dp++ = b;
	return d;
}

int memcmp(const void *a, const void *b, size_t n)
{
	const unsigned char *ap = a, *bp = b;
	for (; n; n--, ap++, bp++)
		if (*ap != *bp) return *ap < *bp ? -1 : 1;
	return 0;
}

size_t strlen(const char *s)
{
	size_t n = 0;
	while (s[n]) n++;
	return n;
}

int strcmp(const char *a, const char *b)
{
	while (*a && *a == *b) { a++; b++; }
	return (unsigned char)*a - (unsigned char)*b;
}
