/* Writing patch files (.bpt, .cpt) from world-space Bezier patches. Numbers get
** the fewest digits (15 to 17) that read back to the same double. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "file_impl.h"

/* The inverse of eq. C.7's A: Coons rows (p0, p1, d0, d1) from Bezier b0..b3. */
static const double coons_ainv[4][4] = {
	{ 1, 0, 0, 0 },
	{ 0, 0, 0, 1 },
	{ -3, 3, 0, 0 },
	{ 0, 0, -3, 3 }
};

static void num(char *buf, size_t n, double v)
{
	int prec;
	for (prec = 15; prec < 17; prec++) {
		snprintf(buf, n, "%.*g", prec, v);
		if (strtod(buf, NULL) == v)
			return;
	}
	snprintf(buf, n, "%.17g", v);
}

static int write_patches(const char *path, const pl_file_dpatch *p, uint32_t n, int coons,
                         pl_file_msg *msg)
{
	FILE *f;
	uint32_t k;
	int i, j, c, bad;
	if (!path || (n && !p))
		return pl_file_fail(msg, PL_ERR_ARG, "write patches: bad arguments");
	f = fopen(path, "wb");
	if (!f)
		return pl_file_fail(msg, PL_ERR_IO, "%s: cannot create: %s", path, strerror(errno));
	fprintf(f, "%lu\n", (unsigned long)n);
	for (k = 0; k < n; k++) {
		double m[4][4][3];
		if (coons) {
			for (i = 0; i < 4; i++)
				for (j = 0; j < 4; j++)
					for (c = 0; c < 3; c++) {
						double s = 0;
						int a, b;
						for (a = 0; a < 4; a++)
							for (b = 0; b < 4; b++)
								s += coons_ainv[i][a] * p[k].b[a][b][c] * coons_ainv[j][b];
						m[i][j][c] = s;
					}
		} else {
			memcpy(m, p[k].b, sizeof m);
		}
		fputs(coons ? "coons\n" : "3 3\n", f);
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++) {
				char x[40], y[40], z[40];
				num(x, sizeof x, m[i][j][0]);
				num(y, sizeof y, m[i][j][1]);
				num(z, sizeof z, m[i][j][2]);
				fprintf(f, "%s %s %s\n", x, y, z);
			}
	}
	bad = ferror(f);
	if (fclose(f) != 0 || bad)
		return pl_file_fail(msg, PL_ERR_IO, "%s: write failed: %s", path, strerror(errno));
	return 0;
}

int pl_file_write_bpt(const char *path, const pl_file_dpatch *p, uint32_t n, pl_file_msg *msg)
{
	return write_patches(path, p, n, 0, msg);
}

int pl_file_write_cpt(const char *path, const pl_file_dpatch *p, uint32_t n, pl_file_msg *msg)
{
	return write_patches(path, p, n, 1, msg);
}
