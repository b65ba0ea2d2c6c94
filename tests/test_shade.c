/* Shading: eq. 3.4 in fixed point against a double evaluation, with several
** directional and point lights, coloured lights and materials. */
#include <stdlib.h>
#include <string.h>
#include "pltest.h"
#include "patchline.h"

static double rnd(double lo, double hi) { return lo + (hi - lo) * (rand() / (double)RAND_MAX); }
static pl_q30 q30(double v) { return (pl_q30)llround(v * 1073741824.0); }
static pl_q16 q16(double v) { return (pl_q16)llround(v * 65536.0); }

static void unit(double v[3])
{
	double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
	v[0] /= l; v[1] /= l; v[2] /= l;
}

static double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void test_eq34(void)
{
	pl_camera cam;
	pl_lighting l;
	pl_shader sh;
	pl_material m;
	double worst = 0;
	int it, c, k;
	/* identity-like camera: eye at origin looking down -z, up +y */
	CHECK_EQ(pl_camera_init(&cam, pl_vec3_make(0, 0, 0), pl_vec3_make(0, 0, -PL_Q16_ONE),
	                        pl_vec3_make(0, PL_Q16_ONE, 0), PL_Q16(40), 64, 48, PL_Q16_ONE / 16,
	                        PL_Q16(100)), 0);
	srand(7);
	for (it = 0; it < 20000; it++) {
		double n[3], v[3], p[3], ld[PL_MAX_LIGHTS][3], lc[PL_MAX_LIGHTS][3], ls[PL_MAX_LIGHTS];
		double r[3], ks, amb, ref[3];
		int kind[PL_MAX_LIGHTS], nl = 1 + rand() % 3, nexp = 1 + rand() % 60;
		pl_nvec3 nn, vv;
		pl_c15 out[3];
		memset(&l, 0, sizeof l);
		for (c = 0; c < 3; c++) {
			n[c] = rnd(-1, 1);
			v[c] = rnd(-1, 1);
			p[c] = rnd(-2, 2);
			r[c] = rnd(0, 1);
		}
		p[2] -= 4;
		unit(n);
		unit(v);
		if (dot(n, v) < 0) { n[0] = -n[0]; n[1] = -n[1]; n[2] = -n[2]; }
		ks = rnd(0, 1);
		amb = rnd(0, 0.5);
		for (k = 0; k < nl; k++) {
			kind[k] = rand() % 2;
			for (c = 0; c < 3; c++) {
				ld[k][c] = rnd(-3, 3);
				lc[k][c] = rnd(0, 1);
			}
			ls[k] = rnd(0, 1.5);
			l.light[k].kind = kind[k] ? PL_LIGHT_POINT : PL_LIGHT_DIR;
			l.light[k].v = pl_vec3_make(q16(ld[k][0]), q16(ld[k][1]), q16(ld[k][2]));
			for (c = 0; c < 3; c++)
				l.light[k].rgb[c] = q30(lc[k][c]);
			l.light[k].s = q16(ls[k]);
		}
		l.n = (unsigned)nl;
		l.ambient = q30(amb);
		CHECK_EQ(pl_shader_init(&sh, &l, &cam), 0);
		pl_material_default(&m);
		for (c = 0; c < 3; c++)
			m.r[c] = q30(r[c]);
		m.ks = q30(ks);
		m.n = (uint16_t)nexp;
		nn = (pl_nvec3){ q30(n[0]), q30(n[1]), q30(n[2]) };
		vv = (pl_nvec3){ q30(v[0]), q30(v[1]), q30(v[2]) };
		pl_shade_point(&sh, &m, nn, vv, pl_vec3_make(q16(p[0]), q16(p[1]), q16(p[2])), out);
		/* the double reference: I = sum s*colour*(ks cos^n beta + r cos theta) + r d */
		for (c = 0; c < 3; c++)
			ref[c] = r[c] * amb;
		for (k = 0; k < nl; k++) {
			double L[3], ct, cb, R[3];
			int q;
			for (q = 0; q < 3; q++)
				L[q] = kind[k] ? ld[k][q] - p[q] : ld[k][q];
			unit(L);
			ct = dot(n, L);
			if (ct <= 0)
				continue;
			for (q = 0; q < 3; q++)
				R[q] = 2 * ct * n[q] - L[q];
			cb = dot(R, v);
			for (c = 0; c < 3; c++)
				ref[c] += ls[k] * lc[k][c] * ((cb > 0 ? ks * pow(cb, nexp) : 0) + r[c] * ct);
		}
		for (c = 0; c < 3; c++) {
			double want = ref[c] > 1 ? 1 : ref[c], got = out[c] / 32768.0;
			if (fabs(got - want) > worst)
				worst = fabs(got - want);
		}
	}
	printf("eq. 3.4: worst error %.2e (1.0 = white) over 20000 random points\n", worst);
	CHECK(worst < 2e-4);   /* under one 8-bit step / 19 */
}

static void test_simple_rules(void)
{
	/* eq. 3.1 alone: no lights, I = r d; eq. 3.2 alone: ks = 0, light along n */
	pl_camera cam;
	pl_lighting l;
	pl_shader sh;
	pl_material m;
	pl_c15 out[3];
	pl_nvec3 n = { 0, 0, PL_Q30_ONE };
	CHECK_EQ(pl_camera_init(&cam, pl_vec3_make(0, 0, 0), pl_vec3_make(0, 0, -PL_Q16_ONE),
	                        pl_vec3_make(0, PL_Q16_ONE, 0), PL_Q16(40), 64, 48, PL_Q16_ONE / 16,
	                        PL_Q16(100)), 0);
	memset(&l, 0, sizeof l);
	l.ambient = PL_Q30_ONE / 4;
	CHECK_EQ(pl_shader_init(&sh, &l, &cam), 0);
	pl_material_default(&m);
	m.r[0] = PL_Q30_ONE / 2;
	pl_shade_point(&sh, &m, n, n, pl_vec3_make(0, 0, -PL_Q16(3)), out);
	CHECK_NEAR(out[0], 32768 / 8, 1);
	pl_lighting_default(&l, pl_vec3_make(0, 0, PL_Q16(5)));
	l.ambient = 0;
	m.ks = 0;
	CHECK_EQ(pl_shader_init(&sh, &l, &cam), 0);
	pl_shade_point(&sh, &m, n, n, pl_vec3_make(0, 0, -PL_Q16(3)), out);
	CHECK_NEAR(out[0], 32768 / 2, 1);
	/* a light behind the surface gives no light */
	pl_lighting_default(&l, pl_vec3_make(0, 0, -PL_Q16(5)));
	l.ambient = 0;
	CHECK_EQ(pl_shader_init(&sh, &l, &cam), 0);
	pl_shade_point(&sh, &m, n, n, pl_vec3_make(0, 0, -PL_Q16(3)), out);
	CHECK_EQ(out[0], 0);
	/* bad lights */
	l.light[0].v = pl_vec3_make(0, 0, 0);
	CHECK_EQ(pl_shader_init(&sh, &l, &cam), PL_ERR_ARG);
	l.n = PL_MAX_LIGHTS + 1;
	CHECK_EQ(pl_shader_init(&sh, &l, &cam), PL_ERR_ARG);
}

int main(void)
{
	RUN(test_eq34);
	RUN(test_simple_rules);
	return pl_test_report();
}
