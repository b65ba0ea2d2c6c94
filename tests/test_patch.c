/* Tests of include/patchline/patch.h against double precision.
**
** The references are written here from first principles: Bernstein sums (eq. A.2,
** B.2) with derivatives of the basis polynomials (checked by finite differences),
** the Hermite / Coons form {FC(s)} [P] {FC(t)}^T (eq. A.1, B.1), and the matrices
** of Appendix C derived and checked numerically (including the OCR slip in the
** printed Bezier matrix M, eq. C.4). Patches: seeded random ones, the 32 teapot
** patches (tests/data/teapot.bpt, scaled by 2 into working units), degenerate
** ones (the teapot's lid knob and bottom, and synthetic variants), and extreme
** int32 inputs for the sanitizers.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <stdint.h>
#include "patchline.h"
#include "pltest.h"

#define ONE30 1073741824.0
#define ONE16 65536.0

/* ---- helpers ---------------------------------------------------------------- */

static uint64_t rng_state = 0x9e3779b97f4a7c15ull;
static uint64_t rng(void)
{
	rng_state ^= rng_state << 13;
	rng_state ^= rng_state >> 7;
	rng_state ^= rng_state << 17;
	return rng_state;
}
static double urand(void) { return (double)(rng() >> 11) / 9007199254740992.0; }
static int32_t irand(int32_t lo, int32_t hi) /* inclusive */
{
	return (int32_t)(lo + (int64_t)(rng() % (uint64_t)((int64_t)hi - lo + 1)));
}
static int32_t any32(void) { return (int32_t)(uint32_t)rng(); }

static double q30d(int32_t v) { return v / ONE30; }
static pl_q30 toq30(double s) { return (pl_q30)llround(s * ONE30); }

static double vget(pl_vec3 v, int c) { return c == 0 ? v.x : c == 1 ? v.y : v.z; }

static void cross3(const double a[3], const double b[3], double r[3])
{
	r[0] = a[1] * b[2] - a[2] * b[1];
	r[1] = a[2] * b[0] - a[0] * b[2];
	r[2] = a[0] * b[1] - a[1] * b[0];
}
static double norm3(const double a[3]) { return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }
static void unit3(double a[3])
{
	double l = norm3(a);
	if (l > 0) { a[0] /= l; a[1] /= l; a[2] /= l; }
}
/* |n_fixed - n_ref| (chord, ~ angle in radians) */
static double nerr(pl_nvec3 n, const double r[3])
{
	double d[3] = { q30d(n.x) - r[0], q30d(n.y) - r[1], q30d(n.z) - r[2] };
	return norm3(d);
}

/* ---- the matrices of Appendix C, derived and checked ------------------------ */

/* Monomial coefficients {s^3 s^2 s 1} [X] = basis. N from eq. A.1 (Hermite), M from
** eq. A.2 (Bezier): the columns are the coefficients of F1..F4. */
static double matN[4][4] = {
	{ 2, -2, 1, 1 }, { -3, 3, -2, -1 }, { 0, 0, 1, 0 }, { 1, 0, 0, 0 } };
static double matM[4][4] = {
	{ -1, 3, -3, 1 }, { 3, -6, 3, 0 }, { -3, 3, 0, 0 }, { 1, 0, 0, 0 } };
static double matM_printed[4][4] = {   /* eq. C.4 as printed */
	{ -1, 3, -3, 1 }, { 3, -6, 3, 0 }, { -3, 0, 0, 0 }, { 1, 0, 0, 0 } };
static double matA_printed[4][4] = {   /* eq. C.7 */
	{ 1, 0, 0, 0 }, { 1, 0, 1.0 / 3, 0 }, { 0, 1, 0, -1.0 / 3 }, { 0, 1, 0, 0 } };

static void mono_basis(double x[4][4], double s, double out[4])
{
	double m[4] = { s * s * s, s * s, s, 1 };
	int a, k;
	for (a = 0; a < 4; a++) {
		out[a] = 0;
		for (k = 0; k < 4; k++)
			out[a] += m[k] * x[k][a];
	}
}

static void hermite_basis(double s, double f[4])   /* eq. A.1 */
{
	f[0] = 2 * s * s * s - 3 * s * s + 1;
	f[1] = -2 * s * s * s + 3 * s * s;
	f[2] = s * s * s - 2 * s * s + s;
	f[3] = s * s * s - s * s;
}

static void bezier_basis(double s, double f[4])    /* eq. A.2 (Bernstein) */
{
	double u = 1 - s;
	f[0] = u * u * u;
	f[1] = 3 * s * u * u;
	f[2] = 3 * s * s * u;
	f[3] = s * s * s;
}

/* k-th derivative of the Bernstein basis, from M by differentiating the monomials. */
static void dbern(double s, int k, double out[4])
{
	double m[4];
	int a, p;
	/* d^k/ds^k s^n = n!/(n-k)! s^(n-k) for n = 3, 2, 1, 0 */
	for (p = 0; p < 4; p++) {
		int n = 3 - p, i;
		double c = 1;
		if (k > n) { m[p] = 0; continue; }
		for (i = 0; i < k; i++)
			c *= n - i;
		m[p] = c * pow(s, n - k);
	}
	for (a = 0; a < 4; a++) {
		out[a] = 0;
		for (p = 0; p < 4; p++)
			out[a] += m[p] * matM[p][a];
	}
}

static void matinv4(double in[4][4], double out[4][4])
{
	double a[4][8];
	int i, j, k;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 8; j++)
			a[i][j] = j < 4 ? in[i][j] : (j - 4 == i);
	for (i = 0; i < 4; i++) {
		int piv = i;
		double d;
		for (k = i + 1; k < 4; k++)
			if (fabs(a[k][i]) > fabs(a[piv][i])) piv = k;
		for (j = 0; j < 8; j++) { double x = a[i][j]; a[i][j] = a[piv][j]; a[piv][j] = x; }
		d = a[i][i];
		for (j = 0; j < 8; j++) a[i][j] /= d;
		for (k = 0; k < 4; k++)
			if (k != i) {
				double f = a[k][i];
				for (j = 0; j < 8; j++) a[k][j] -= f * a[i][j];
			}
	}
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			out[i][j] = a[i][j + 4];
}

static void matmul4(double a[4][4], double b[4][4], double r[4][4])
{
	int i, j, k;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			r[i][j] = 0;
			for (k = 0; k < 4; k++) r[i][j] += a[i][k] * b[k][j];
		}
}

static void test_matrices(void)
{
	double ainv[4][4], mi[4][4], a[4][4], prod[4][4];
	double e_n = 0, e_m = 0, e_mp = 0, e_a = 0, e_i = 0;
	int i, j, k;
	for (k = 0; k <= 100; k++) {
		double s = k / 100.0, f[4], g[4], h[4];
		hermite_basis(s, f);
		mono_basis(matN, s, g);
		for (i = 0; i < 4; i++) e_n = fmax(e_n, fabs(f[i] - g[i]));
		bezier_basis(s, f);
		mono_basis(matM, s, g);
		mono_basis(matM_printed, s, h);
		for (i = 0; i < 4; i++) {
			e_m = fmax(e_m, fabs(f[i] - g[i]));
			e_mp = fmax(e_mp, fabs(f[i] - h[i]));
		}
	}
	CHECK_MSG(e_n < 1e-15, "N (eq. C.1) reproduces eq. A.1: %g", e_n);
	CHECK_MSG(e_m < 1e-15, "M with third row (-3, 3, 0, 0) reproduces eq. A.2: %g", e_m);
	CHECK_MSG(e_mp > 0.1, "the printed M (third row -3 0 0 0) is wrong: %g", e_mp);
	/* M symmetric (eq. C.3's note) */
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			CHECK(matM[i][j] == matM[j][i]);
	/* A = M^-1 N (eq. C.7) */
	matinv4(matM, mi);
	matmul4(mi, matN, a);
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			e_a = fmax(e_a, fabs(a[i][j] - matA_printed[i][j]));
	CHECK_MSG(e_a < 1e-12, "M^-1 N equals the printed A: %g", e_a);
	/* A^-1 (eq. C.8) is the integer matrix the library uses */
	matinv4(matA_printed, ainv);
	{
		static const double expect[4][4] = {
			{ 1, 0, 0, 0 }, { 0, 0, 0, 1 }, { -3, 3, 0, 0 }, { 0, 0, -3, 3 } };
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++)
				e_i = fmax(e_i, fabs(ainv[i][j] - expect[i][j]));
	}
	CHECK_MSG(e_i < 1e-12, "A^-1 = [1 0 0 0; 0 0 0 1; -3 3 0 0; 0 0 -3 3]: %g", e_i);
	matmul4(matA_printed, ainv, prod);
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			CHECK(fabs(prod[i][j] - (i == j)) < 1e-12);
	/* the derivative basis used by the reference agrees with finite differences */
	{
		double fd = 0;
		int d;
		for (k = 1; k < 20; k++) {
			double s = k / 20.0, h = 1e-5, lo[4], hi[4], dd[4];
			for (d = 1; d <= 3; d++) {
				dbern(s - h, d - 1, lo);
				dbern(s + h, d - 1, hi);
				dbern(s, d, dd);
				for (i = 0; i < 4; i++)
					fd = fmax(fd, fabs((hi[i] - lo[i]) / (2 * h) - dd[i]));
			}
		}
		CHECK_MSG(fd < 1e-6, "basis derivatives vs finite differences: %g", fd);
	}
}

/* ---- double reference of a fixed-point patch -------------------------------- */

/* d^(i+j)/ds^i dt^j of the patch with the given (integer Q16) control points, in
** working units (not LSB). */
static void ref_eval(const pl_patch *p, double s, double t, int i, int j, double out[3])
{
	double bs[4], bt[4];
	int a, b, c;
	dbern(s, i, bs);
	dbern(t, j, bt);
	for (c = 0; c < 3; c++) {
		double v = 0;
		for (a = 0; a < 4; a++)
			for (b = 0; b < 4; b++)
				v += bs[a] * bt[b] * vget(p->b[a][b], c);
		out[c] = v / ONE16;
	}
}

/* dQ/ds and dQ/dt in the difference form 3 sum B^2 (b[a+1] - b[a]) x B^3: the
** differences of integer control points are exact and the weights positive, so
** tiny tangents (next to a collapsed edge) keep full relative precision, which
** the derivative-basis form above loses to cancellation. */
static void ref_tangents(const pl_patch *p, double s, double t, double ds[3], double dt[3])
{
	double b3s[4], b3t[4], b2s[3], b2t[3];
	int a, b, c;
	bezier_basis(s, b3s);
	bezier_basis(t, b3t);
	b2s[0] = (1 - s) * (1 - s); b2s[1] = 2 * s * (1 - s); b2s[2] = s * s;
	b2t[0] = (1 - t) * (1 - t); b2t[1] = 2 * t * (1 - t); b2t[2] = t * t;
	for (c = 0; c < 3; c++) {
		double vs = 0, vt = 0;
		for (a = 0; a < 4; a++)
			for (b = 0; b < 4; b++) {
				if (a < 3)
					vs += b2s[a] * b3t[b] * (vget(p->b[a + 1][b], c) - vget(p->b[a][b], c));
				if (b < 3)
					vt += b3s[a] * b2t[b] * (vget(p->b[a][b + 1], c) - vget(p->b[a][b], c));
			}
		ds[c] = 3 * vs / ONE16;
		dt[c] = 3 * vt / ONE16;
	}
}

static void ref_normal(const pl_patch *p, double s, double t, double n[3])
{
	double ds[3], dt[3];
	ref_tangents(p, s, t, ds, dt);
	cross3(ds, dt, n);
	unit3(n);
}

static void random_patch(pl_patch *p, int32_t range)
{
	int i, j;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			p->b[i][j] = pl_vec3_make(irand(-range, range), irand(-range, range), irand(-range, range));
}

/* A smooth random patch: a bumpy height field over a random frame. */
static void smooth_patch(pl_patch *p, double size)
{
	double o[3], u[3], v[3], w[3];
	int i, j, c;
	for (c = 0; c < 3; c++) {
		o[c] = (urand() - 0.5) * 8;
		u[c] = urand() - 0.5;
		v[c] = urand() - 0.5;
	}
	cross3(u, v, w);
	unit3(u); unit3(w); cross3(w, u, v);
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			double x = (i / 3.0 - 0.5) * size, y = (j / 3.0 - 0.5) * size;
			double h = (urand() - 0.5) * size * 0.5, q[3];
			for (c = 0; c < 3; c++)
				q[c] = o[c] + x * u[c] + y * v[c] + h * w[c];
			p->b[i][j] = pl_vec3_make((int32_t)lround(q[0] * ONE16), (int32_t)lround(q[1] * ONE16),
			                          (int32_t)lround(q[2] * ONE16));
		}
}

/* ---- the teapot ---------------------------------------------------------------- */

static pl_patch teapot[32];
static int nteapot;

static int load_bpt(const char *path, pl_patch *out, int max, double scale)
{
	FILE *f = fopen(path, "r");
	int n, k, i, j;
	if (!f)
		return -1;
	if (fscanf(f, "%d", &n) != 1 || n < 0 || n > max) { fclose(f); return -1; }
	for (k = 0; k < n; k++) {
		int du, dv;
		if (fscanf(f, "%d %d", &du, &dv) != 2 || du != 3 || dv != 3) { fclose(f); return -1; }
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++) {
				double x, y, z;
				if (fscanf(f, "%lf %lf %lf", &x, &y, &z) != 3) { fclose(f); return -1; }
				out[k].b[i][j] = pl_vec3_make((int32_t)lround(x * scale * ONE16),
				                              (int32_t)lround(y * scale * ONE16),
				                              (int32_t)lround(z * scale * ONE16));
			}
	}
	fclose(f);
	return n;
}

static int same(pl_vec3 a, pl_vec3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

static int row_collapsed(const pl_patch *p, int i)
{
	return same(p->b[i][0], p->b[i][1]) && same(p->b[i][0], p->b[i][2]) && same(p->b[i][0], p->b[i][3]);
}

static void test_load_teapot(void)
{
	int k, deg = 0;
	nteapot = load_bpt("tests/data/teapot.bpt", teapot, 32, 2.0);
	CHECK_EQ(nteapot, 32);
	if (nteapot < 0)
		nteapot = 0;
	for (k = 0; k < nteapot; k++) {
		int d = row_collapsed(&teapot[k], 0);
		CHECK(!row_collapsed(&teapot[k], 3));
		if (d) deg++;
		/* the degenerate ones are the lid knob (20-23) and the bottom (28-31) */
		CHECK_EQ(d, (k >= 20 && k <= 23) || (k >= 28 && k <= 31));
	}
	CHECK_EQ(deg, 8);
}

/* ---- cubic curves ------------------------------------------------------------- */

static void test_cubic(void)
{
	double emax[4] = { 0, 0, 0, 0 };
	int it, k, c;
	for (it = 0; it < 20000; it++) {
		pl_vec3 b[4], out[4];
		int32_t r = it % 2 ? (1 << 20) : (1 << 22);
		pl_q30 s = it < 8 ? (pl_q30)(it % 2 ? PL_Q30_ONE : 0) : irand(0, PL_Q30_ONE);
		for (k = 0; k < 4; k++)
			b[k] = pl_vec3_make(irand(-r, r), irand(-r, r), irand(-r, r));
		pl_cubic_eval(b, s, 3, out);
		for (k = 0; k < 4; k++) {
			double w[4];
			dbern(q30d(s), k, w);
			for (c = 0; c < 3; c++) {
				double ref = 0, e;
				int a;
				for (a = 0; a < 4; a++)
					ref += w[a] * vget(b[a], c);
				e = fabs(vget(out[k], c) - ref);
				if (e > emax[k]) emax[k] = e;
			}
		}
	}
	printf("  cubic eval max error (LSB): value %.3f, d1 %.3f, d2 %.3f, d3 %.3f\n",
	       emax[0], emax[1], emax[2], emax[3]);
	CHECK_MSG(emax[0] <= 0.53, "%g", emax[0]);
	CHECK_MSG(emax[1] <= 0.6, "%g", emax[1]);
	CHECK_MSG(emax[2] <= 0.6, "%g", emax[2]);
	CHECK_MSG(emax[3] <= 1e-9, "%g", emax[3]);
	/* lower orders leave the rest untouched */
	{
		pl_vec3 b[4], out[4];
		for (k = 0; k < 4; k++)
			b[k] = pl_vec3_make(k, 2 * k, 3 * k);
		out[1] = out[2] = out[3] = pl_vec3_make(77, 77, 77);
		pl_cubic_eval(b, PL_Q30_ONE / 3, 0, out);
		CHECK(out[1].x == 77 && out[3].z == 77);
		pl_cubic_eval(b, PL_Q30_ONE / 3, 1, out);
		CHECK(out[2].x == 77 && out[1].x == 3);  /* a line: derivative 3 * (1 LSB) */
	}
}

static void test_hermite(void)
{
	int it, k;
	for (it = 0; it < 2000; it++) {
		pl_vec3 p0, p1, d0, d1, b[4], q0, q1, e0, e1, b2[4];
		int32_t r = 1 << 21;
		p0 = pl_vec3_make(irand(-r, r), irand(-r, r), irand(-r, r));
		p1 = pl_vec3_make(irand(-r, r), irand(-r, r), irand(-r, r));
		d0 = pl_vec3_make(irand(-r, r), irand(-r, r), irand(-r, r));
		d1 = pl_vec3_make(irand(-r, r), irand(-r, r), irand(-r, r));
		pl_hermite_to_bezier(p0, p1, d0, d1, b);
		CHECK(same(b[0], p0) && same(b[3], p1));
		/* b1 = p0 + d0/3 rounded to nearest */
		CHECK(fabs(b[1].x - (p0.x + d0.x / 3.0)) <= 0.5 && fabs(b[2].y - (p1.y - d1.y / 3.0)) <= 0.5);
		/* the Hermite curve (eq. A.1) and the Bezier curve agree */
		for (k = 0; k <= 8; k++) {
			double s = k / 8.0, f[4], g[4], h = 0, z = 0;
			int a;
			hermite_basis(s, f);
			bezier_basis(s, g);
			h = f[0] * p0.z + f[1] * p1.z + f[2] * d0.z + f[3] * d1.z;
			for (a = 0; a < 4; a++)
				z += g[a] * b[a].z;
			CHECK_MSG(fabs(h - z) <= 0.51, "%g", h - z);
		}
		/* back: exact for Bezier -> Hermite -> Bezier */
		pl_bezier_to_hermite(b, &q0, &q1, &e0, &e1);
		CHECK(same(q0, p0) && same(q1, p1));
		CHECK(abs(e0.x - d0.x) <= 1 && abs(e1.z - d1.z) <= 1);
		pl_hermite_to_bezier(q0, q1, e0, e1, b2);
		for (k = 0; k < 4; k++)
			CHECK(same(b2[k], b[k]));
	}
}

static void test_cubic_split(void)
{
	double emax = 0;
	int it, k, c;
	for (it = 0; it < 3000; it++) {
		pl_vec3 b[4], l[4], r[4];
		int32_t rg = 1 << 21;
		pl_q30 s0 = it == 0 ? 0 : it == 1 ? PL_Q30_ONE : irand(0, PL_Q30_ONE);
		for (k = 0; k < 4; k++)
			b[k] = pl_vec3_make(irand(-rg, rg), irand(-rg, rg), irand(-rg, rg));
		pl_cubic_split(b, s0, l, r);
		CHECK(same(l[3], r[0]) && same(l[0], b[0]) && same(r[3], b[3]));
		for (k = 0; k <= 10; k++) {
			double sg = k / 10.0, w[4], wl[4], wr[4];
			double sl = sg * q30d(s0), sr = q30d(s0) + sg * (1 - q30d(s0));
			bezier_basis(sg, w);
			bezier_basis(sl, wl);
			bezier_basis(sr, wr);
			for (c = 0; c < 3; c++) {
				double vl = 0, vr = 0, pl = 0, pr = 0;
				int a;
				for (a = 0; a < 4; a++) {
					vl += w[a] * vget(l[a], c);
					vr += w[a] * vget(r[a], c);
					pl += wl[a] * vget(b[a], c);
					pr += wr[a] * vget(b[a], c);
				}
				emax = fmax(emax, fmax(fabs(vl - pl), fabs(vr - pr)));
			}
		}
	}
	/* in place */
	{
		pl_vec3 b[4], l[4], r[4], cp[4];
		for (k = 0; k < 4; k++)
			cp[k] = b[k] = pl_vec3_make(irand(-1000, 1000), k * 1000, 5);
		pl_cubic_split(cp, PL_Q30_ONE / 3, l, r);
		pl_cubic_split(b, PL_Q30_ONE / 3, b, r);
		for (k = 0; k < 4; k++)
			CHECK(same(b[k], l[k]));
	}
	printf("  cubic split: pieces vs parent max error %.3f LSB\n", emax);
	CHECK_MSG(emax <= 0.6, "%g", emax);
}

/* ---- patch evaluation ------------------------------------------------------------ */

typedef struct errstat { double max[4][4], rel[4][4]; } errstat;

static void eval_compare(const pl_patch *p, pl_q30 s, pl_q30 t, unsigned order, errstat *st)
{
	pl_patch_point pt;
	int i, j, c;
	pl_patch_eval(p, s, t, order, &pt);
	for (i = 0; i <= 3; i++)
		for (j = 0; i + j <= (int)order; j++) {
			double ref[3], mag = 0;
			ref_eval(p, q30d(s), q30d(t), i, j, ref);
			for (c = 0; c < 3; c++)
				mag = fmax(mag, fabs(ref[c]) * ONE16);
			for (c = 0; c < 3; c++) {
				double e = fabs(vget(pt.d[i][j], c) - ref[c] * ONE16);
				if (e > st->max[i][j]) st->max[i][j] = e;
				if (mag > 0 && e / mag > st->rel[i][j]) st->rel[i][j] = e / mag;
			}
		}
}

static void print_stats(const char *what, const errstat *st)
{
	int i, j;
	printf("  %s max error (LSB):", what);
	for (i = 0; i <= 3; i++)
		for (j = 0; i + j <= 3; j++)
			printf(" d%d%d %.3f", i, j, st->max[i][j]);
	printf("\n");
}

static void check_stats(const errstat *st, double tol_value, double tol_deriv)
{
	int i, j;
	CHECK_MSG(st->max[0][0] <= tol_value, "value error %g", st->max[0][0]);
	for (i = 0; i <= 3; i++)
		for (j = 0; i + j <= 3; j++)
			if (i + j)
				CHECK_MSG(st->max[i][j] <= tol_deriv, "d%d%d error %g", i, j, st->max[i][j]);
}

static pl_q30 rand_param(int it)
{
	switch (it % 8) {
	case 0: return 0;
	case 1: return PL_Q30_ONE;
	case 2: return irand(0, 2000);
	case 3: return PL_Q30_ONE - irand(0, 2000);
	default: return irand(0, PL_Q30_ONE);
	}
}

static void test_eval_random(void)
{
	errstat st16, st64, sts;
	int it;
	memset(&st16, 0, sizeof st16);
	memset(&st64, 0, sizeof st64);
	memset(&sts, 0, sizeof sts);
	for (it = 0; it < 4000; it++) {
		pl_patch p;
		random_patch(&p, 16 << 16);
		eval_compare(&p, rand_param(it), rand_param(it / 8 + it), 3, &st16);
		random_patch(&p, 64 << 16);
		eval_compare(&p, rand_param(it), rand_param(it / 8 + it), 3, &st64);
		smooth_patch(&p, 4);
		eval_compare(&p, rand_param(it), rand_param(it / 8 + it), 3, &sts);
	}
	print_stats("random +-16 units", &st16);
	print_stats("random +-64 units", &st64);
	print_stats("smooth patches   ", &sts);
	check_stats(&st16, 0.6, 1.0);
	check_stats(&st64, 0.6, 1.5);
	check_stats(&sts, 0.6, 1.0);
}

static void test_eval_teapot(void)
{
	errstat st;
	int k, a, b;
	memset(&st, 0, sizeof st);
	for (k = 0; k < nteapot; k++)
		for (a = 0; a <= 16; a++)
			for (b = 0; b <= 16; b++)
				eval_compare(&teapot[k], toq30(a / 16.0), toq30(b / 16.0), 3, &st);
	for (k = 0; k < 2000 && nteapot; k++)
		eval_compare(&teapot[k % nteapot], irand(0, PL_Q30_ONE), irand(0, PL_Q30_ONE), 3, &st);
	print_stats("teapot           ", &st);
	check_stats(&st, 0.6, 1.0);
}

/* Orders below 3 compute exactly the entries with i + j <= order, the same values as
** order 3 (the fast path uses one scaling for all orders), and leave the rest. */
static void test_eval_orders(void)
{
	int it, o, i, j;
	for (it = 0; it < 500; it++) {
		pl_patch p;
		pl_patch_point full, pt;
		pl_q30 s = irand(0, PL_Q30_ONE), t = irand(0, PL_Q30_ONE);
		random_patch(&p, 16 << 16);
		pl_patch_eval(&p, s, t, 3, &full);
		CHECK(full.s == s && full.t == t && full.order == 3);
		for (o = 0; o <= 3; o++) {
			memset(&pt, 0x5a, sizeof pt);
			pl_patch_eval(&p, s, t, (unsigned)o, &pt);
			CHECK_EQ(pt.order, (unsigned)o);
			for (i = 0; i < 4; i++)
				for (j = 0; j < 4; j++) {
					if (i + j <= o)
						CHECK(same(pt.d[i][j], full.d[i][j]));
					else
						CHECK(pt.d[i][j].x == 0x5a5a5a5a && pt.d[i][j].z == 0x5a5a5a5a);
				}
		}
		pl_patch_eval(&p, s, t, 9, &pt);   /* > 3 is 3 */
		CHECK(same(pt.d[3][0], full.d[3][0]) && same(pt.d[0][3], full.d[0][3]));
	}
}

/* x == -y, where saturation maps the exact -2^31 .. 2^31 - 1 onto each other */
static int negated(int32_t x, int32_t y)
{
	return (int64_t)x == -(int64_t)y || (x == INT32_MAX && y == INT32_MIN) || (x == INT32_MIN && y == INT32_MAX);
}

/* Exact invariants: a constant patch; mirror symmetry; clamping of s, t. */
static void test_eval_exact(void)
{
	static const int32_t vals[] = { 0, 1, -1, 123456789, INT32_MAX, INT32_MIN };
	int k, i, j, it;
	for (k = 0; k < 6; k++) {
		pl_patch p;
		pl_patch_point pt;
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++)
				p.b[i][j] = pl_vec3_make(vals[k], vals[5 - k], vals[k]);
		for (it = 0; it < 50; it++) {
			pl_patch_eval(&p, rand_param(it), rand_param(it * 7), 3, &pt);
			/* exact within +-2^27 LSB; beyond, the headroom shift (shared by x, y, z)
			** costs up to 2^(sh - 8) LSB, sh <= 11 */
			if (k == 2 || k == 3)
				CHECK(same(pt.d[0][0], p.b[0][0]));
			else
				CHECK(fabs((double)pt.d[0][0].x - p.b[0][0].x) <= 8 && fabs((double)pt.d[0][0].y - p.b[0][0].y) <= 8);
			for (i = 0; i < 4; i++)
				for (j = 0; i + j <= 3; j++)
					if (i + j)
						CHECK(pt.d[i][j].x == 0 && pt.d[i][j].y == 0 && pt.d[i][j].z == 0);
		}
	}
	for (it = 0; it < 500; it++) {
		pl_patch p, m;
		pl_patch_point a, b;
		pl_q30 s = rand_param(it), t = irand(0, PL_Q30_ONE);
		random_patch(&p, it % 2 ? (16 << 16) : INT32_MAX);
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++)
				m.b[i][j] = p.b[3 - i][j];
		pl_patch_eval(&p, s, t, 3, &a);
		pl_patch_eval(&m, PL_Q30_ONE - s, t, 3, &b);
		for (i = 0; i <= 3; i++)
			for (j = 0; i + j <= 3; j++) {
				pl_vec3 x = a.d[i][j], y = b.d[i][j];
				if (i % 2) {   /* d/ds changes sign */
					CHECK(negated(x.x, y.x) && negated(x.y, y.y) && negated(x.z, y.z));
				} else {
					CHECK(same(x, y));
				}
			}
		pl_patch_eval(&p, -irand(1, INT32_MAX), t, 2, &a);
		pl_patch_eval(&p, 0, t, 2, &b);
		CHECK(same(a.d[0][0], b.d[0][0]) && same(a.d[1][1], b.d[1][1]) && a.s == 0);
		pl_patch_eval(&p, s, PL_Q30_ONE + irand(1, 1 << 30), 2, &a);
		pl_patch_eval(&p, s, PL_Q30_ONE, 2, &b);
		CHECK(same(a.d[0][0], b.d[0][0]) && same(a.d[0][2], b.d[0][2]) && a.t == PL_Q30_ONE);
	}
}

/* Any int32 input: no undefined behaviour (the sanitizers watch), and the results
** are the exact ones saturated, up to the precision lost to the headroom shift. */
static void test_eval_extreme(void)
{
	double worst = 0;
	int it, i, j, c;
	for (it = 0; it < 3000; it++) {
		pl_patch p;
		pl_patch_point pt;
		pl_q30 s = it % 3 ? irand(0, PL_Q30_ONE) : any32(), t = it % 5 ? irand(0, PL_Q30_ONE) : any32();
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++) {
				int32_t v = it % 4 == 0 ? (rng() & 1 ? INT32_MAX : INT32_MIN) : any32();
				p.b[i][j] = pl_vec3_make(v, any32(), it % 7 ? any32() : INT32_MIN);
			}
		pl_patch_eval(&p, s, t, 3, &pt);
		s = pt.s; t = pt.t;
		for (i = 0; i <= 3; i++)
			for (j = 0; i + j <= 3; j++) {
				double ref[3];
				ref_eval(&p, q30d(s), q30d(t), i, j, ref);
				for (c = 0; c < 3; c++) {
					double r = ref[c] * ONE16, got = vget(pt.d[i][j], c);
					double cl = r > INT32_MAX ? INT32_MAX : r < INT32_MIN ? INT32_MIN : r;
					/* 2^-20 of the full scale times the derivative factor */
					double e = fabs(got - cl) / (4294967296.0 * 48);
					if (e > worst) worst = e;
				}
			}
	}
	printf("  full-range int32 control points: max error %.2e of 48 * 2^32\n", worst);
	CHECK_MSG(worst < 1e-6, "%g", worst);
}

/* ---- Coons <-> Bezier ---------------------------------------------------------- */

/* {FC(s)} [P] {FC(t)}^T (eq. B.1) in double, P in Q16 integers. */
static double coons_eval(const pl_coons *cp, double s, double t, int c)
{
	double fs[4], ft[4], v = 0;
	int a, b;
	hermite_basis(s, fs);
	hermite_basis(t, ft);
	for (a = 0; a < 4; a++)
		for (b = 0; b < 4; b++)
			v += fs[a] * ft[b] * vget(cp->p[a][b], c);
	return v;
}

static void test_coons(void)
{
	double e_tea = 0, e_rand = 0;
	int k, a, b, c, it, i, j;
	/* teapot: to_coons is exact, and the Coons form of its [P] is the same
	** surface as the Bezier form (verifies A^-1 of eq. C.8 numerically) */
	for (k = 0; k < nteapot; k++) {
		pl_coons cp;
		pl_patch back;
		pl_patch_point pt;
		pl_patch_to_coons(&teapot[k], &cp);
		for (a = 0; a <= 10; a++)
			for (b = 0; b <= 10; b++) {
				double ref[3];
				ref_eval(&teapot[k], a / 10.0, b / 10.0, 0, 0, ref);
				for (c = 0; c < 3; c++)
					e_tea = fmax(e_tea, fabs(coons_eval(&cp, a / 10.0, b / 10.0, c) - ref[c] * ONE16));
			}
		/* the layout of [P] (eq. B.1): corners, t-tangents, s-tangents, twists */
		pl_patch_eval(&teapot[k], 0, 0, 2, &pt);
		CHECK(same(cp.p[0][0], pt.d[0][0]) && same(cp.p[0][2], pt.d[0][1]) &&
		      same(cp.p[2][0], pt.d[1][0]) && same(cp.p[2][2], pt.d[1][1]));
		pl_patch_eval(&teapot[k], PL_Q30_ONE, PL_Q30_ONE, 2, &pt);
		CHECK(same(cp.p[1][1], pt.d[0][0]) && same(cp.p[1][3], pt.d[0][1]) &&
		      same(cp.p[3][1], pt.d[1][0]) && same(cp.p[3][3], pt.d[1][1]));
		pl_patch_eval(&teapot[k], PL_Q30_ONE, 0, 2, &pt);
		CHECK(same(cp.p[1][0], pt.d[0][0]) && same(cp.p[1][2], pt.d[0][1]) &&
		      same(cp.p[3][0], pt.d[1][0]) && same(cp.p[3][2], pt.d[1][1]));
		/* Bezier -> Coons -> Bezier is exact */
		pl_patch_from_coons(&cp, &back);
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++)
				CHECK(same(back.b[i][j], teapot[k].b[i][j]));
	}
	printf("  Coons form of the teapot's [P] vs its Bezier form: max %.2e LSB\n", e_tea);
	CHECK_MSG(e_tea < 1e-6, "%g", e_tea);

	/* random Coons data: from_coons then the Bezier evaluator matches eq. B.1 */
	for (it = 0; it < 2000; it++) {
		pl_coons cp, cp2;
		pl_patch bz;
		int exact = it % 2;
		int32_t r = 8 << 16;
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++) {
				int32_t m = (i < 2 && j < 2) ? 1 : (i < 2 || j < 2) ? (exact ? 3 : 1) : (exact ? 9 : 1);
				int32_t lim = (i < 2 && j < 2) ? r : (i < 2 || j < 2) ? 3 * r : 9 * r;
				cp.p[i][j] = pl_vec3_make(irand(-lim / m, lim / m) * m, irand(-lim / m, lim / m) * m,
				                          irand(-lim / m, lim / m) * m);
			}
		pl_patch_from_coons(&cp, &bz);
		for (a = 0; a < 6; a++) {
			pl_q30 s = rand_param(a + it), t = rand_param(a * 3 + it);
			pl_patch_point pt;
			pl_patch_eval(&bz, s, t, 0, &pt);
			for (c = 0; c < 3; c++)
				e_rand = fmax(e_rand, fabs(vget(pt.d[0][0], c) - coons_eval(&cp, q30d(s), q30d(t), c)));
		}
		pl_patch_to_coons(&bz, &cp2);
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++)
				for (c = 0; c < 3; c++) {
					double d = fabs(vget(cp2.p[i][j], c) - vget(cp.p[i][j], c));
					double tol = exact ? 0 : (i < 2 && j < 2) ? 0 : (i < 2 || j < 2) ? 1 : 13;
					CHECK_MSG(d <= tol, "round trip [%d][%d] off by %g", i, j, d);
				}
	}
	printf("  Coons -> Bezier, evaluated vs eq. B.1: max %.3f LSB\n", e_rand);
	CHECK_MSG(e_rand <= 1.2, "%g", e_rand);
	/* aliasing and saturation */
	{
		pl_coons cp;
		pl_patch bz;
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++)
				cp.p[i][j] = pl_vec3_make(INT32_MAX, INT32_MIN, any32());
		pl_patch_from_coons(&cp, &bz);
		pl_patch_to_coons(&bz, &cp);
		CHECK(cp.p[0][0].x == INT32_MAX && cp.p[0][0].y == INT32_MIN);
	}
}

/* ---- subdivision and bounds -------------------------------------------------------- */

static double dpoint(const pl_patch *p, double s, double t, int c)
{
	double r[3];
	ref_eval(p, s, t, 0, 0, r);
	return r[c] * ONE16;
}

static void test_split(void)
{
	double e_s = 0, e_t = 0, e_4 = 0, e_4x = 0;
	int it, i, j, a, b, c, k;
	for (it = 0; it < 600; it++) {
		pl_patch p, lo, hi, q[4];
		pl_q30 s0 = it == 0 ? 0 : it == 1 ? PL_Q30_ONE : it == 2 ? PL_Q30_ONE / 2 : irand(0, PL_Q30_ONE);
		double f = q30d(s0);
		if (it % 3 == 0 && nteapot)
			p = teapot[it % nteapot];
		else
			random_patch(&p, 16 << 16);
		pl_patch_split_s(&p, s0, &lo, &hi);
		for (j = 0; j < 4; j++)
			CHECK(same(lo.b[3][j], hi.b[0][j]) && same(lo.b[0][j], p.b[0][j]) && same(hi.b[3][j], p.b[3][j]));
		for (a = 0; a <= 6; a++)
			for (b = 0; b <= 6; b++) {
				double sg = a / 6.0, tg = b / 6.0;
				for (c = 0; c < 3; c++) {
					e_s = fmax(e_s, fabs(dpoint(&lo, sg, tg, c) - dpoint(&p, sg * f, tg, c)));
					e_s = fmax(e_s, fabs(dpoint(&hi, sg, tg, c) - dpoint(&p, f + sg * (1 - f), tg, c)));
				}
			}
		pl_patch_split_t(&p, s0, &lo, &hi);
		for (i = 0; i < 4; i++)
			CHECK(same(lo.b[i][3], hi.b[i][0]));
		for (a = 0; a <= 6; a++)
			for (b = 0; b <= 6; b++) {
				double sg = a / 6.0, tg = b / 6.0;
				for (c = 0; c < 3; c++) {
					e_t = fmax(e_t, fabs(dpoint(&lo, sg, tg, c) - dpoint(&p, sg, tg * f, c)));
					e_t = fmax(e_t, fabs(dpoint(&hi, sg, tg, c) - dpoint(&p, sg, f + tg * (1 - f), c)));
				}
			}
		pl_patch_split4(&p, q);
		for (k = 0; k < 4; k++) {
			double so = (k & 1) * 0.5, to = (k >> 1) * 0.5;
			for (a = 0; a <= 4; a++)
				for (b = 0; b <= 4; b++)
					for (c = 0; c < 3; c++)
						e_4 = fmax(e_4, fabs(dpoint(&q[k], a / 4.0, b / 4.0, c) -
						                     dpoint(&p, so + a / 8.0, to + b / 8.0, c)));
		}
		/* exact halving: the control points are the exact ones rounded once */
		for (k = 0; k < 4; k++) {
			static const double h[2][4][4] = {
				{ { 8, 0, 0, 0 }, { 4, 4, 0, 0 }, { 2, 4, 2, 0 }, { 1, 3, 3, 1 } },
				{ { 1, 3, 3, 1 }, { 0, 2, 4, 2 }, { 0, 0, 4, 4 }, { 0, 0, 0, 8 } } };
			for (i = 0; i < 4; i++)
				for (j = 0; j < 4; j++)
					for (c = 0; c < 3; c++) {
						double v = 0;
						for (a = 0; a < 4; a++)
							for (b = 0; b < 4; b++)
								v += h[k & 1][i][a] * h[k >> 1][j][b] * vget(p.b[a][b], c);
						e_4x = fmax(e_4x, fabs(v / 64 - vget(q[k].b[i][j], c)));
					}
		}
		for (i = 0; i < 4; i++) {
			CHECK(same(q[0].b[3][i], q[1].b[0][i]) && same(q[2].b[3][i], q[3].b[0][i]));
			CHECK(same(q[0].b[i][3], q[2].b[i][0]) && same(q[1].b[i][3], q[3].b[i][0]));
		}
		/* split at 1/2 agrees with split4 (both single rounding of the same values
		** for the first split) */
		pl_patch_split_s(&p, PL_Q30_ONE / 2, &lo, &hi);
		for (j = 0; j < 4; j++)
			CHECK(abs(lo.b[2][j].x - (int32_t)lround(0.25 * (p.b[0][j].x + 2.0 * p.b[1][j].x + p.b[2][j].x))) <= 1);
		/* in place */
		lo = p;
		pl_patch_split_t(&lo, s0, &lo, &hi);
		{
			pl_patch l2, h2;
			pl_patch_split_t(&p, s0, &l2, &h2);
			CHECK(!memcmp(&lo, &l2, sizeof lo) && !memcmp(&hi, &h2, sizeof hi));
			hi = p;
			pl_patch_split_s(&hi, s0, &l2, &hi);
			pl_patch_split_s(&p, s0, &lo, &h2);
			CHECK(!memcmp(&hi, &h2, sizeof hi));
		}
	}
	printf("  split: pieces vs parent max error s %.3f, t %.3f, split4 %.3f LSB; "
	       "split4 control points vs exact %.3f LSB\n", e_s, e_t, e_4, e_4x);
	CHECK_MSG(e_s <= 0.75 && e_t <= 0.75 && e_4 <= 0.75, "%g %g %g", e_s, e_t, e_4);
	CHECK_MSG(e_4x <= 0.5, "%g", e_4x);
}

static void test_bounds(void)
{
	int it, a, b, c;
	for (it = 0; it < 500; it++) {
		pl_patch p;
		pl_vec3 lo, hi;
		if (it % 2 && nteapot)
			p = teapot[it % nteapot];
		else
			random_patch(&p, it % 5 ? (16 << 16) : INT32_MAX);
		pl_patch_bounds(&p, &lo, &hi);
		for (a = 0; a <= 8; a++)
			for (b = 0; b <= 8; b++) {
				pl_patch_point pt;
				pl_q30 s = a < 8 ? irand(0, PL_Q30_ONE) : PL_Q30_ONE, t = toq30(b / 8.0);
				pl_patch_eval(&p, s, t, 0, &pt);
				for (c = 0; c < 3; c++) {
					double v = vget(pt.d[0][0], c), r = dpoint(&p, q30d(s), q30d(t), c);
					CHECK(v >= vget(lo, c) && v <= vget(hi, c));
					CHECK(r >= vget(lo, c) - 1e-6 && r <= vget(hi, c) + 1e-6);
				}
			}
	}
}

/* ---- normals -------------------------------------------------------------------- */

/* The two double references agree: derivative-basis form (via M) and difference
** form (no M). */
static void test_references(void)
{
	double worst = 0;
	int it, c;
	for (it = 0; it < 2000; it++) {
		pl_patch p;
		double s = urand(), t = urand(), ds[3], dt[3], es[3], et[3];
		random_patch(&p, 16 << 16);
		ref_eval(&p, s, t, 1, 0, ds);
		ref_eval(&p, s, t, 0, 1, dt);
		ref_tangents(&p, s, t, es, et);
		for (c = 0; c < 3; c++)
			worst = fmax(worst, fmax(fabs(ds[c] - es[c]), fabs(dt[c] - et[c])));
	}
	CHECK_MSG(worst * ONE16 < 1e-6, "%g LSB", worst * ONE16);
}

static void test_normal_random(void)
{
	double e_n = 0, e_p = 0, e_t = 0, lenerr = 0;
	int it, k, a, b;
	for (it = 0; it < 4000; it++) {
		pl_patch p;
		pl_nvec3 n, m;
		pl_patch_point pt;
		double ref[3], l;
		pl_q30 s = irand(0, PL_Q30_ONE), t = irand(0, PL_Q30_ONE);
		if (it % 2)
			smooth_patch(&p, 0.5 + 4 * urand());
		else
			random_patch(&p, 16 << 16);
		ref_normal(&p, q30d(s), q30d(t), ref);
		{
			/* skip points where the reference itself is ill-conditioned */
			double ds[3], dt[3], cr[3];
			ref_eval(&p, q30d(s), q30d(t), 1, 0, ds);
			ref_eval(&p, q30d(s), q30d(t), 0, 1, dt);
			cross3(ds, dt, cr);
			if (norm3(cr) < 1e-3 * norm3(ds) * norm3(dt))
				continue;
		}
		CHECK(pl_patch_normal(&p, s, t, &n) == 0);
		e_n = fmax(e_n, nerr(n, ref));
		l = sqrt(q30d(n.x) * q30d(n.x) + q30d(n.y) * q30d(n.y) + q30d(n.z) * q30d(n.z));
		lenerr = fmax(lenerr, fabs(l - 1));
		pl_patch_eval(&p, s, t, 1, &pt);
		CHECK(pl_patch_point_normal(&pt, &m) == 0);
		e_p = fmax(e_p, nerr(m, ref));
	}
	for (k = 0; k < nteapot; k++)
		for (a = 0; a <= 12; a++)
			for (b = 0; b <= 12; b++) {
				pl_nvec3 n;
				double ref[3];
				pl_q30 s = toq30(a / 12.0), t = toq30(b / 12.0);
				if (a == 0 && row_collapsed(&teapot[k], 0))
					continue;
				ref_normal(&teapot[k], q30d(s), q30d(t), ref);
				CHECK(pl_patch_normal(&teapot[k], s, t, &n) == 0);
				e_t = fmax(e_t, nerr(n, ref));
			}
	printf("  normals: random patches max error %.2e (pl_patch_normal), %.2e (point_normal, "
	       "order 1); teapot %.2e; |n| - 1 max %.1e\n", e_n, e_p, e_t, lenerr);
	CHECK_MSG(e_n < 1e-6, "%g", e_n);
	CHECK_MSG(e_p < 1e-3, "%g", e_p);
	CHECK_MSG(e_t < 1e-6, "%g", e_t);
	CHECK_MSG(lenerr < 1e-8, "%g", lenerr);
}

/* Tiny patches (0.01 units, ~650 LSB across): pl_patch_normal keeps full precision;
** point_normal is limited by its Q16 tangents but must not mistake them for a
** degenerate place. */
static void test_normal_tiny(void)
{
	double e_n = 0, e_p = 0;
	int it;
	for (it = 0; it < 2000; it++) {
		pl_patch p;
		pl_nvec3 n, m;
		pl_patch_point pt;
		double ref[3], ds[3], dt[3], cr[3];
		pl_q30 s = irand(0, PL_Q30_ONE), t = irand(0, PL_Q30_ONE);
		smooth_patch(&p, 0.01);
		ref_tangents(&p, q30d(s), q30d(t), ds, dt);
		cross3(ds, dt, cr);
		if (norm3(cr) < 0.1 * norm3(ds) * norm3(dt))
			continue;
		ref_normal(&p, q30d(s), q30d(t), ref);
		CHECK(pl_patch_normal(&p, s, t, &n) == 0);
		e_n = fmax(e_n, nerr(n, ref));
		pl_patch_eval(&p, s, t, 2, &pt);
		CHECK(pl_patch_point_normal(&pt, &m) == 0);
		e_p = fmax(e_p, nerr(m, ref));
	}
	printf("  tiny patches (0.01 units): pl_patch_normal max error %.2e, point_normal %.2e\n", e_n, e_p);
	CHECK_MSG(e_n < 1e-6, "%g", e_n);
	CHECK_MSG(e_p < 0.05, "%g", e_p);
}

/* Normals at and near the degenerate edges: the limit at the edge against the
** double normal just inside (1e-6), and points near the edge against double at
** the same point. */
static void degenerate_case(const char *what, const pl_patch *p, int coll_s /* 0: s=0, 1: s=1, 2: t=0, 3: t=1 */,
                            double *e_lim, double *e_near, double *e_pt, unsigned pt_order)
{
	int b, k;
	for (b = 0; b <= 16; b++) {
		double x = b / 16.0, ref[3], in[3];
		pl_nvec3 n, m;
		pl_patch_point pt;
		double s, t, si, ti;
		pl_q30 qs, qt;
		s = coll_s == 0 ? 0 : coll_s == 1 ? 1 : x;
		t = coll_s == 2 ? 0 : coll_s == 3 ? 1 : x;
		si = coll_s == 0 ? 1e-6 : coll_s == 1 ? 1 - 1e-6 : s;
		ti = coll_s == 2 ? 1e-6 : coll_s == 3 ? 1 - 1e-6 : t;
		qs = toq30(s);
		qt = toq30(t);
		ref_normal(p, si, ti, ref);
		CHECK_MSG(pl_patch_normal(p, qs, qt, &n) == 0, "%s", what);
		*e_lim = fmax(*e_lim, nerr(n, ref));
		pl_patch_eval(p, qs, qt, pt_order, &pt);
		CHECK_MSG(pl_patch_point_normal(&pt, &m) == 0, "%s", what);
		*e_pt = fmax(*e_pt, nerr(m, ref));
		/* orientation agrees with the normal well inside */
		ref_normal(p, coll_s == 0 ? 0.02 : coll_s == 1 ? 0.98 : s, coll_s == 2 ? 0.02 : coll_s == 3 ? 0.98 : t, in);
		CHECK_MSG(q30d(n.x) * in[0] + q30d(n.y) * in[1] + q30d(n.z) * in[2] > 0.5, "%s orientation", what);
		/* near the edge, exact point: 2^-30 .. 2^-6 in from it */
		for (k = 0; k <= 24; k += 3) {
			pl_q30 d = (pl_q30)1 << k;
			pl_q30 ns = coll_s == 0 ? d : coll_s == 1 ? PL_Q30_ONE - d : qs;
			pl_q30 nt = coll_s == 2 ? d : coll_s == 3 ? PL_Q30_ONE - d : qt;
			ref_normal(p, q30d(ns), q30d(nt), ref);
			CHECK(pl_patch_normal(p, ns, nt, &n) == 0);
			*e_near = fmax(*e_near, nerr(n, ref));
		}
	}
}

static void transpose(const pl_patch *p, pl_patch *q)
{
	int i, j;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			q->b[i][j] = p->b[j][i];
}

static void test_normal_degenerate(void)
{
	double e_lim = 0, e_near = 0, e_pt = 0, e_syn = 0, e_syn_near = 0, e_pt2 = 0;
	int k, i, j;
	for (k = 0; k < nteapot; k++)
		if (row_collapsed(&teapot[k], 0))
			degenerate_case("teapot", &teapot[k], 0, &e_lim, &e_near, &e_pt, 2);
	printf("  degenerate teapot patches (lid knob, bottom): limit at s=0 vs double at s=1e-6 "
	       "%.2e; near (s=2^-30..2^-6) %.2e; point_normal at s=0 %.2e\n", e_lim, e_near, e_pt);
	CHECK_MSG(e_lim < 1e-5, "%g", e_lim);
	CHECK_MSG(e_near < 1e-6, "%g", e_near);
	CHECK_MSG(e_pt < 1e-5, "%g", e_pt);

	/* synthetic variants of a knob patch: collapsed at s=1, t=0, t=1, and a cone
	** tip (sharp apex: the limit depends on t) */
	for (k = 0; k < nteapot; k++) {
		pl_patch p = teapot[k], q, r;
		if (!row_collapsed(&p, 0))
			continue;
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++)
				q.b[i][j] = p.b[3 - i][j];
		degenerate_case("row 3", &q, 1, &e_syn, &e_syn_near, &e_pt2, 2);
		transpose(&p, &r);
		degenerate_case("column 0", &r, 2, &e_syn, &e_syn_near, &e_pt2, 2);
		transpose(&q, &r);
		degenerate_case("column 3", &r, 3, &e_syn, &e_syn_near, &e_pt2, 2);
		/* cone: lift the apex */
		for (j = 0; j < 4; j++)
			q.b[0][j].z = p.b[0][j].z + (1 << 16);
		degenerate_case("cone", &q, 0, &e_syn, &e_syn_near, &e_pt2, 2);
		/* both ends collapsed (a spindle). The knob patches (20-23) also have
		** their interior row 2 collapsed, so there the end s = 1 is a second-order
		** singular point (dQ/ds x d2Q/dsdt = 0 too): point_normal needs order 3 */
		q = p;
		for (j = 0; j < 4; j++)
			q.b[3][j] = pl_vec3_make(0, 0, p.b[0][0].z + (p.b[0][0].z ? -(3 << 16) : (3 << 16)));
		degenerate_case("spindle s=0", &q, 0, &e_syn, &e_syn_near, &e_pt2, 2);
		degenerate_case("spindle s=1", &q, 1, &e_syn, &e_syn_near, &e_pt2, row_collapsed(&p, 2) ? 3 : 2);
	}
	printf("  synthetic collapsed edges (s=1, t=0, t=1, cone, spindle): limit %.2e, near %.2e, "
	       "point_normal %.2e\n", e_syn, e_syn_near, e_pt2);
	CHECK_MSG(e_syn < 1e-5, "%g", e_syn);
	CHECK_MSG(e_syn_near < 1e-6, "%g", e_syn_near);
	CHECK_MSG(e_pt2 < 1e-5, "%g", e_pt2);

	/* Other singular kinds, through the Taylor limit:
	** (a) rows 0 and 1 equal: dQ/ds = 0 along s = 0, N ~ s (Qss x Qt);
	** (b) rows 0 and 1 both collapsed into the apex: N ~ s^3 (higher order);
	** (c) a cusp-free fold: none; (d) a point patch: -1. */
	{
		double ea = 0, eb = 0, epa = 0;
		for (k = 0; k < 40; k++) {
			pl_patch p, q;
			int b;
			smooth_patch(&p, 3);
			q = p;
			for (j = 0; j < 4; j++)
				q.b[1][j] = q.b[0][j];
			for (b = 1; b < 16; b++) {
				double ref[3];
				pl_nvec3 n, m;
				pl_patch_point pt;
				ref_normal(&q, 1e-6, b / 16.0, ref);
				CHECK(pl_patch_normal(&q, 0, toq30(b / 16.0), &n) == 0);
				ea = fmax(ea, nerr(n, ref));
				pl_patch_eval(&q, 0, toq30(b / 16.0), 2, &pt);
				CHECK(pl_patch_point_normal(&pt, &m) == 0);
				epa = fmax(epa, nerr(m, ref));
			}
			q = p;
			for (i = 0; i < 2; i++)
				for (j = 0; j < 4; j++)
					q.b[i][j] = p.b[0][0];
			for (b = 0; b <= 16; b++) {
				double ref[3];
				pl_nvec3 n;
				ref_normal(&q, 1e-4, b / 16.0, ref);
				CHECK(pl_patch_normal(&q, 0, toq30(b / 16.0), &n) == 0);
				eb = fmax(eb, nerr(n, ref));
			}
		}
		printf("  rows 0 = 1 (Qs = 0 on the edge): limit vs double at 1e-6 %.2e (point_normal %.2e); "
		       "rows 0, 1 collapsed (order 3 apex) vs double at 1e-4 %.2e\n", ea, epa, eb);
		CHECK_MSG(ea < 1e-5, "%g", ea);
		CHECK_MSG(epa < 1e-5, "%g", epa);
		CHECK_MSG(eb < 2e-3, "%g", eb);
	}
	{
		pl_patch p;
		pl_nvec3 n;
		pl_patch_point pt;
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++)
				p.b[i][j] = pl_vec3_make(1000, -2000, 3000);
		CHECK(pl_patch_normal(&p, PL_Q30_ONE / 3, PL_Q30_ONE / 2, &n) == -1);
		CHECK(n.x == 0 && n.y == 0 && n.z == 0);
		pl_patch_eval(&p, 0, 0, 3, &pt);
		CHECK(pl_patch_point_normal(&pt, &n) == -1);
		/* a curve (all rows equal): degenerate everywhere */
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++)
				p.b[i][j] = pl_vec3_make(j * 100000, j * j * 50000, 7);
		CHECK(pl_patch_normal(&p, PL_Q30_ONE / 3, PL_Q30_ONE / 2, &n) == -1);
	}
}

/* point_normal near a collapsed edge, where its Q16 tangents are tiny: measured. */
static void test_point_normal_band(void)
{
	double worst = 0, worst_at = 0;
	int k, b, e;
	for (k = 0; k < nteapot; k++) {
		if (!row_collapsed(&teapot[k], 0))
			continue;
		for (e = 4; e <= 30; e++)
			for (b = 0; b <= 8; b++) {
				pl_patch_point pt;
				pl_nvec3 m;
				double ref[3], er;
				pl_q30 s = (pl_q30)(PL_Q30_ONE >> e), t = toq30(b / 8.0);
				ref_normal(&teapot[k], q30d(s), q30d(t), ref);
				pl_patch_eval(&teapot[k], s, t, 2, &pt);
				CHECK(pl_patch_point_normal(&pt, &m) == 0);
				er = nerr(m, ref);
				if (er > worst) { worst = er; worst_at = q30d(s); }
			}
	}
	printf("  point_normal (Q16 tangents) near the collapsed edges: max error %.2e at s = %.1e\n",
	       worst, worst_at);
	CHECK_MSG(worst < 3e-3, "%g", worst);
}

static void test_normal_extreme(void)
{
	int it, i, j;
	for (it = 0; it < 3000; it++) {
		pl_patch p;
		pl_nvec3 n;
		pl_patch_point pt;
		pl_q30 s = it % 2 ? any32() : irand(0, PL_Q30_ONE), t = it % 3 ? any32() : irand(0, PL_Q30_ONE);
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++)
				p.b[i][j] = it % 4 == 0 ? pl_vec3_make(rng() & 1 ? INT32_MAX : INT32_MIN, any32(), INT32_MIN)
				                        : pl_vec3_make(any32(), any32(), any32());
		if (it % 5 == 0)
			for (j = 0; j < 4; j++)
				p.b[it % 2 ? 3 : 0][j] = p.b[0][0];
		if (pl_patch_normal(&p, s, t, &n) == 0) {
			double l = sqrt(q30d(n.x) * q30d(n.x) + q30d(n.y) * q30d(n.y) + q30d(n.z) * q30d(n.z));
			CHECK_MSG(fabs(l - 1) < 1e-8, "%g", l);
		}
		pl_patch_eval(&p, s, t, (unsigned)(it % 4), &pt);
		if (pl_patch_point_normal(&pt, &n) == 0) {
			double l = sqrt(q30d(n.x) * q30d(n.x) + q30d(n.y) * q30d(n.y) + q30d(n.z) * q30d(n.z));
			CHECK_MSG(fabs(l - 1) < 1e-8, "%g", l);
		}
	}
}

int main(void)
{
	RUN(test_matrices);
	RUN(test_load_teapot);
	RUN(test_cubic);
	RUN(test_hermite);
	RUN(test_cubic_split);
	RUN(test_eval_random);
	RUN(test_eval_teapot);
	RUN(test_eval_orders);
	RUN(test_eval_exact);
	RUN(test_eval_extreme);
	RUN(test_coons);
	RUN(test_split);
	RUN(test_bounds);
	RUN(test_references);
	RUN(test_normal_random);
	RUN(test_normal_tiny);
	RUN(test_normal_degenerate);
	RUN(test_point_normal_band);
	RUN(test_normal_extreme);
	return pl_test_report();
}
