/* The hook of the hybrid criterion's evidence instrument: build the core with
** -DPS_EVIDENCE and link this file; every accepted subspan prints one line with
** the tolerance, order, length, its estimates e1, e3, e5 and its actual maximum
** error against the exact per-pixel normals (all Q30 radians). docs/hybrid.md. */
#include <stdint.h>
#include <stdio.h>

void ps_evidence(int64_t tol, unsigned order, int len, const int64_t est[3], int64_t actual);

void ps_evidence(int64_t tol, unsigned order, int len, const int64_t est[3], int64_t actual)
{
	fprintf(stderr, "EV tol %lld order %u L %d e1 %lld e3 %lld e5 %lld actual %lld\n", (long long)tol, order, len,
	        (long long)est[0], (long long)est[1], (long long)est[2], (long long)actual);
}
