/* Geometry and camera: vector helpers, the gluLookAt / gluPerspective matrices
** against the double formulas of the GLU man pages (with the SGI reference
** implementation's normalised side vector), the camera contract (known points to
** known pixels, a double gluLookAt + gluPerspective + viewport pipeline, depth,
** unproject), and guard-band clipping. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "pltest.h"
#include "patchline.h"

static uint64_t rng_state = 0x2545F4914F6CDD1Dull;
static uint64_t rnd64(void)
{
	rng_state ^= rng_state >> 12;
	rng_state ^= rng_state << 25;
	rng_state ^= rng_state >> 27;
	return rng_state * 2685821657736338717ull;
}
static int32_t rnd32(void) { return (int32_t)(uint32_t)(rnd64() >> 32); }
static double unif(void) { return (double)(rnd64() >> 11) / 9007199254740992.0; }
static double urange(double a, double b) { return a + (b - a) * unif(); }
/* random vectors, components drawn in a fixed order (x, y, z) */
static pl_vec3 rvec32(void)
{
	pl_vec3 v;
	v.x = rnd32(); v.y = rnd32(); v.z = rnd32();
	return v;
}

static const double DEG = 3.14159265358979323846 / 180.0;
static const double Q16 = 65536.0;

static pl_q16 q16(double v) { return (pl_q16)llround(v * Q16); }
static double dq(pl_q16 v) { return v / Q16; }
static pl_vec3 v3(double x, double y, double z) { return pl_vec3_make(q16(x), q16(y), q16(z)); }
/* a random Q16 point in a box, drawn in a fixed order (x, y, z) */
static double urange(double a, double b);
static pl_vec3 rbox(double x0, double x1, double y0, double y1, double z0, double z1)
{
	double x = urange(x0, x1), y = urange(y0, y1);
	return v3(x, y, urange(z0, z1));
}

/* ---- the double reference: gluLookAt, gluPerspective, glViewport ---------- */

typedef struct dcam {
	double look[4][4], proj[4][4];
	double s[3], u[3], f[3];
	int W, H;
	double n, far;
} dcam;

static void norm3(double v[3])
{
	double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
	v[0] /= l; v[1] /= l; v[2] /= l;
}
static void cross3(const double a[3], const double b[3], double o[3])
{
	o[0] = a[1] * b[2] - a[2] * b[1];
	o[1] = a[2] * b[0] - a[0] * b[2];
	o[2] = a[0] * b[1] - a[1] * b[0];
}

/* gluLookAt (man page; s normalised as in the SGI source) */
static void d_look_at(double m[4][4], double sv[3], double uv[3], double fv[3],
                      const double eye[3], const double at[3], const double up[3])
{
	double f[3], upn[3], s[3], u[3];
	int i;
	for (i = 0; i < 3; i++) { f[i] = at[i] - eye[i]; upn[i] = up[i]; }
	norm3(f);
	norm3(upn);
	cross3(f, upn, s);
	norm3(s);
	cross3(s, f, u);
	memset(m, 0, 16 * sizeof(double));
	for (i = 0; i < 3; i++) {
		m[0][i] = s[i]; m[1][i] = u[i]; m[2][i] = -f[i];
	}
	for (i = 0; i < 3; i++)
		m[i][3] = -(m[i][0] * eye[0] + m[i][1] * eye[1] + m[i][2] * eye[2]);
	m[3][3] = 1;
	if (sv) for (i = 0; i < 3; i++) { sv[i] = s[i]; uv[i] = u[i]; fv[i] = f[i]; }
}

/* gluPerspective (man page) */
static void d_perspective(double m[4][4], double fovy, double aspect, double n, double f)
{
	double c = 1.0 / tan(fovy / 2 * DEG);
	memset(m, 0, 16 * sizeof(double));
	m[0][0] = c / aspect;
	m[1][1] = c;
	m[2][2] = (f + n) / (n - f);
	m[2][3] = 2 * f * n / (n - f);
	m[3][2] = -1;
}

static void dcam_init(dcam *d, const double eye[3], const double at[3], const double up[3],
                      double fovy, int W, int H, double n, double f)
{
	d_look_at(d->look, d->s, d->u, d->f, eye, at, up);
	d_perspective(d->proj, fovy, (double)W / H, n, f);
	d->W = W; d->H = H; d->n = n; d->far = f;
}

static void mat_vec(double m[4][4], const double v[4], double o[4])
{
	int i;
	for (i = 0; i < 4; i++)
		o[i] = m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2] + m[i][3] * v[3];
}

/* world point -> image (x right, y down) and window depth in [0, 1]; eye-space w */
static void dcam_project(dcam *d, const double p[3], double *ix, double *iy, double *dep,
                         double *w)
{
	double a[4] = { p[0], p[1], p[2], 1 }, e[4], c[4];
	mat_vec(d->look, a, e);
	mat_vec(d->proj, e, c);
	*ix = (c[0] / c[3] + 1) * d->W / 2;                /* glViewport(0, 0, W, H) */
	*iy = d->H - (c[1] / c[3] + 1) * d->H / 2;         /* image y down */
	*dep = (c[2] / c[3] + 1) / 2;                      /* glDepthRange(0, 1) */
	if (w) *w = -e[2];
}

/* the world point seen at image (ix, iy) at eye distance w */
static void dcam_point(dcam *d, const double eye[3], double ix, double iy, double w, double o[3])
{
	double focal = d->H / 2.0 * d->proj[1][1];
	double xe = (ix - d->W / 2.0) * w / focal, ye = -(iy - d->H / 2.0) * w / focal;
	int i;
	for (i = 0; i < 3; i++)
		o[i] = eye[i] + xe * d->s[i] + ye * d->u[i] + w * d->f[i];
}

/* ---- vectors ---------------------------------------------------------------- */

#ifdef __SIZEOF_INT128__
__extension__ typedef __int128 i128;   /* exact references where the host has it */
#endif

static void test_vec(void)
{
	pl_vec3 a = pl_vec3_make(INT32_MAX, INT32_MIN, 5), b = pl_vec3_make(-1, 1, 7), r;
	int64_t cr[3];
	pl_nvec3 u;
	int i;
	r = pl_vec3_add(a, pl_vec3_make(1, -1, 2));
	CHECK(r.x == INT32_MAX && r.y == INT32_MIN && r.z == 7);
	r = pl_vec3_sub(a, b);
	CHECK(r.x == INT32_MAX && r.y == INT32_MIN && r.z == -2);
	r = pl_vec3_sub(pl_vec3_make(INT32_MIN, 0, 0), pl_vec3_make(INT32_MIN, 0, 0));
	CHECK(r.x == 0);
	/* dot: exact, saturating only beyond int64 */
	CHECK_EQ(pl_vec3_dot64(v3(1, 2, 3), v3(4, -5, 6)), (int64_t)12 << 32);
	a = pl_vec3_make(INT32_MIN, INT32_MIN, INT32_MIN);
	CHECK_EQ(pl_vec3_dot64(a, a), INT64_MAX);
	CHECK_EQ(pl_vec3_dot64(a, pl_vec3_make(INT32_MAX, INT32_MAX, INT32_MAX)), INT64_MIN);
	CHECK_EQ(pl_vec3_dot64(a, pl_vec3_make(INT32_MIN, INT32_MAX, 0)), (int64_t)1 << 31);
	/* 2^62 + 2^62 - 2^31 = 2^63 - 2^31 still fits */
	CHECK_EQ(pl_vec3_dot64(a, pl_vec3_make(INT32_MIN, INT32_MIN, 1)), INT64_MAX - ((int64_t)1 << 31) + 1);
	for (i = 0; i < 100000; i++) {
		pl_vec3 p = rvec32(), q = rvec32();
		long double ref = (long double)p.x * q.x + (long double)p.y * q.y + (long double)p.z * q.z;
		int64_t got = pl_vec3_dot64(p, q);
		long double lim = 9223372036854775807.0L;
		if (ref >= lim || ref <= -lim) {
			if (got != (ref > 0 ? INT64_MAX : INT64_MIN)) { CHECK_MSG(0, "dot sat"); break; }
		} else if (fabsl((long double)got - ref) > 1.0L) {   /* long double: 64-bit mantissa */
			CHECK_MSG(0, "dot %lld vs %Lg", (long long)got, ref);
			break;
		}
	}
#ifdef __SIZEOF_INT128__
	for (i = 0; i < 100000; i++) {
		pl_vec3 p = rvec32(), q = rvec32();
		i128 e0 = (i128)p.y * q.z - (i128)p.z * q.y;
		i128 s = (i128)p.x * q.x + (i128)p.y * q.y + (i128)p.z * q.z;
		i128 lim = (i128)INT64_MAX;
		int64_t got = pl_vec3_dot64(p, q);
		pl_vec3_cross64(p, q, cr);
		if ((i128)cr[0] != e0) { CHECK_MSG(0, "cross exact"); break; }
		if (s > lim ? got != INT64_MAX : s < -lim - 1 ? got != INT64_MIN : (i128)got != s) {
			CHECK_MSG(0, "dot exact");
			break;
		}
	}
#endif
	pl_vec3_cross64(pl_vec3_make(INT32_MIN, INT32_MIN, 0), pl_vec3_make(INT32_MAX, INT32_MIN, 0), cr);
	CHECK(cr[0] == 0 && cr[1] == 0 && cr[2] == INT64_MAX - ((int64_t)1 << 31) + 1);
	pl_vec3_cross64(v3(1, 0, 0), v3(0, 1, 0), cr);
	CHECK(cr[0] == 0 && cr[1] == 0 && cr[2] == (int64_t)1 << 32);
	CHECK_EQ(pl_vec3_unit(v3(3, 4, 0), &u), 0);
	CHECK(abs(u.x - 644245094) <= 1 && abs(u.y - 858993459) <= 1 && u.z == 0);
	CHECK_EQ(pl_vec3_unit(pl_vec3_make(0, 0, 0), &u), -1);
	CHECK(u.x == 0 && u.y == 0 && u.z == 0);
	{
		pl_nvec3 n1 = { PL_Q30_ONE, 0, 0 }, n2 = { PL_Q30_ONE / 2, PL_Q30_ONE, 0 };
		pl_nvec3 big = { INT32_MIN, INT32_MIN, INT32_MIN };
		CHECK_EQ(pl_nvec3_dot(n1, n2), PL_Q30_ONE / 2);
		CHECK_EQ(pl_nvec3_dot(big, big), INT32_MAX);   /* 12: saturates */
		n2.x = 3;                                        /* 3 * 2^-30 * 1: exact */
		CHECK_EQ(pl_nvec3_dot(n1, n2), 3);
		n1.x = PL_Q30_ONE / 2; n2.x = 1;                 /* 0.5 LSB rounds away from 0 */
		CHECK_EQ(pl_nvec3_dot(n1, n2), 1);
		n2.x = -1;
		CHECK_EQ(pl_nvec3_dot(n1, n2), -1);
	}
}

/* ---- matrices ---------------------------------------------------------------- */

static void test_mat4(void)
{
	pl_mat4 m, p, r;
	pl_q16 o[4];
	int i, j, t;
	double emax_rot = 0, emax_tr = 0, emax_p = 0;
	pl_mat4_identity(&m);
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			CHECK_EQ(m.m[i][j], i == j ? PL_Q16_ONE : 0);
	CHECK_EQ(pl_mat4_apply(&m, v3(1.5, -2, 3), o), 0);
	CHECK(o[0] == q16(1.5) && o[1] == q16(-2) && o[2] == q16(3) && o[3] == PL_Q16_ONE);
	/* look_at against the double formula */
	for (t = 0; t < 3000; t++) {
		double eye[3], at[3], up[3], dm[4][4], sc = t % 3 == 0 ? 20000 : t % 3 == 1 ? 100 : 1;
		pl_vec3 qe, qa, qu;
		for (i = 0; i < 3; i++) {
			eye[i] = dq(q16(urange(-sc, sc)));
			at[i] = dq(q16(urange(-sc, sc)));
			up[i] = dq(q16(urange(-1, 1)));
		}
		qe = v3(eye[0], eye[1], eye[2]); qa = v3(at[0], at[1], at[2]); qu = v3(up[0], up[1], up[2]);
		d_look_at(dm, NULL, NULL, NULL, eye, at, up);
		if (pl_mat4_look_at(&m, qe, qa, qu) != 0) {
			CHECK_MSG(0, "look_at failed");
			continue;
		}
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++) {
				double e = fabs(m.m[i][j] - dm[i][j] * Q16);
				if (j < 3 || i == 3) { if (e > emax_rot) emax_rot = e; }
				/* translation: rounding, plus |eye| times the rotation's 2^-29 */
				else {
					e = e / (0.5 + sc * 1.8 * 4e-9 * Q16);
					if (e > emax_tr) emax_tr = e;
				}
			}
	}
	printf("look_at: rotation entries max error %.3f LSB; translation within %.2f of its bound\n",
	       emax_rot, emax_tr);
	CHECK_MSG(emax_rot <= 0.51, "look_at rot %.3f", emax_rot);
	CHECK_MSG(emax_tr <= 1.0, "look_at translation %.3f", emax_tr);
	/* errors */
	CHECK_EQ(pl_mat4_look_at(&m, v3(1, 2, 3), v3(1, 2, 3), v3(0, 1, 0)), PL_ERR_GEOM);
	CHECK_EQ(pl_mat4_look_at(&m, v3(0, 0, 0), v3(0, 5, 0), v3(0, 1, 0)), PL_ERR_GEOM);
	CHECK_EQ(pl_mat4_look_at(&m, v3(0, 0, 0), v3(0, 5, 0), v3(0, -3, 0)), PL_ERR_GEOM);
	CHECK_EQ(pl_mat4_look_at(&m, v3(0, 0, 0), v3(0, 0, -5), v3(0, 0, 0)), PL_ERR_GEOM);
	CHECK_EQ(pl_mat4_look_at(&m, v3(30000, 30000, 30000), v3(-30000, -30000, -30000.5), v3(0, 1, 0)),
	         PL_ERR_RANGE);   /* translation ~ 52000 does not fit */
	/* perspective against the double formula */
	for (t = 0; t < 3000; t++) {
		double fovy = dq(q16(urange(1, 179))), asp = dq(q16(urange(0.2, 4))), n = dq(q16(urange(0.01, 10)));
		double f = dq(q16(n * urange(2, 1000))), dm[4][4];
		int err;
		if (f > 32000) f = 32000;
		err = pl_mat4_perspective(&p, q16(fovy), q16(asp), q16(n), q16(f));
		d_perspective(dm, fovy, asp, n, f);
		if (err) { CHECK_MSG(0, "perspective %d fovy %g", err, fovy); continue; }
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++) {
				double e = fabs(p.m[i][j] - dm[i][j] * Q16);
				if (e > emax_p) emax_p = e;
			}
	}
	printf("perspective: max entry error %.4f LSB\n", emax_p);
	CHECK_MSG(emax_p <= 0.5 + 1e-3, "perspective %.4f", emax_p);
	CHECK_EQ(pl_mat4_perspective(&p, 0, PL_Q16_ONE, q16(1), q16(10)), PL_ERR_GEOM);
	CHECK_EQ(pl_mat4_perspective(&p, PL_Q16(180), PL_Q16_ONE, q16(1), q16(10)), PL_ERR_GEOM);
	CHECK_EQ(pl_mat4_perspective(&p, -PL_Q16(60), PL_Q16_ONE, q16(1), q16(10)), PL_ERR_GEOM);
	CHECK_EQ(pl_mat4_perspective(&p, PL_Q16(60), 0, q16(1), q16(10)), PL_ERR_GEOM);
	CHECK_EQ(pl_mat4_perspective(&p, PL_Q16(60), PL_Q16_ONE, 0, q16(10)), PL_ERR_GEOM);
	CHECK_EQ(pl_mat4_perspective(&p, PL_Q16(60), PL_Q16_ONE, q16(10), q16(10)), PL_ERR_GEOM);
	CHECK_EQ(pl_mat4_perspective(&p, PL_Q16(60), PL_Q16_ONE, q16(10), q16(5)), PL_ERR_GEOM);
	CHECK_EQ(pl_mat4_perspective(&p, 1, PL_Q16_ONE, q16(1), q16(10)), PL_ERR_RANGE);   /* cot huge */
	CHECK_EQ(pl_mat4_perspective(&p, PL_Q16(60), PL_Q16_ONE, q16(1000), q16(1000) + 1), PL_ERR_RANGE);
	CHECK_EQ(pl_mat4_perspective(&p, 179 * 65536 + 65535, INT32_MAX, 1, INT32_MAX), 0);
	/* mul and apply against double */
	for (t = 0; t < 2000; t++) {
		pl_mat4 a, b;
		double da[4][4], db[4][4], e, emax = 0;
		int k;
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++) {
				a.m[i][j] = q16(urange(-50, 50)); b.m[i][j] = q16(urange(-50, 50));
				da[i][j] = dq(a.m[i][j]); db[i][j] = dq(b.m[i][j]);
			}
		CHECK_EQ(pl_mat4_mul(&r, &a, &b), 0);
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++) {
				double s = 0;
				for (k = 0; k < 4; k++) s += da[i][k] * db[k][j];
				e = fabs(r.m[i][j] - s * Q16);
				if (e > emax) emax = e;
			}
		if (emax > 0.5) { CHECK_MSG(0, "mul err %.3f", emax); break; }
		/* aliasing */
		r = a;
		pl_mat4_mul(&r, &r, &b);
		pl_mat4_mul(&m, &a, &b);
		if (memcmp(&r, &m, sizeof r)) { CHECK_MSG(0, "mul alias"); break; }
		{
			pl_vec3 pv = rbox(-100, 100, -100, 100, -100, 100);
			double dv[4] = { dq(pv.x), dq(pv.y), dq(pv.z), 1 }, dr[4];
			pl_mat4_apply(&a, pv, o);
			mat_vec(da, dv, dr);
			for (i = 0; i < 4; i++)
				if (fabs(o[i] - dr[i] * Q16) > 0.5) { CHECK_MSG(0, "apply"); break; }
		}
	}
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) m.m[i][j] = INT32_MAX;
	CHECK_EQ(pl_mat4_mul(&r, &m, &m), PL_ERR_RANGE);
	CHECK_EQ(r.m[2][1], INT32_MAX);
	CHECK_EQ(pl_mat4_apply(&m, pl_vec3_make(INT32_MAX, 0, 0), o), PL_ERR_RANGE);
}

/* ---- camera ------------------------------------------------------------------ */

static void test_camera_errors(void)
{
	pl_camera c, z;
	pl_vec3 e = v3(0, 0, 10), a = v3(0, 0, 0), up = v3(0, 1, 0);
	memset(&c, 0x5A, sizeof c);
	z = c;
	CHECK_EQ(pl_camera_init(NULL, e, a, up, PL_Q16(60), 64, 48, q16(0.1), q16(100)), PL_ERR_ARG);
	CHECK_EQ(pl_camera_init(&c, e, a, up, PL_Q16(60), 0, 48, q16(0.1), q16(100)), PL_ERR_ARG);
	CHECK_EQ(pl_camera_init(&c, e, a, up, PL_Q16(60), 64, 0, q16(0.1), q16(100)), PL_ERR_ARG);
	CHECK_EQ(pl_camera_init(&c, e, a, up, PL_Q16(60), -5, 48, q16(0.1), q16(100)), PL_ERR_ARG);
	CHECK_EQ(pl_camera_init(&c, e, a, up, PL_Q16(60), PL_MAX_WIDTH + 1, 48, q16(0.1), q16(100)), PL_ERR_ARG);
	CHECK_EQ(pl_camera_init(&c, e, a, up, PL_Q16(60), 64, PL_MAX_HEIGHT + 1, q16(0.1), q16(100)), PL_ERR_ARG);
	CHECK_EQ(pl_camera_init(&c, e, e, up, PL_Q16(60), 64, 48, q16(0.1), q16(100)), PL_ERR_GEOM);
	CHECK_EQ(pl_camera_init(&c, e, a, v3(0, 0, 1), PL_Q16(60), 64, 48, q16(0.1), q16(100)), PL_ERR_GEOM);
	CHECK_EQ(pl_camera_init(&c, e, a, v3(0, 0, -7), PL_Q16(60), 64, 48, q16(0.1), q16(100)), PL_ERR_GEOM);
	CHECK_EQ(pl_camera_init(&c, e, a, v3(0, 0, 0), PL_Q16(60), 64, 48, q16(0.1), q16(100)), PL_ERR_GEOM);
	/* relative tolerance: 1e-7 rad off the view axis is parallel, 1e-4 is not */
	CHECK_EQ(pl_camera_init(&c, v3(0, 0, 10000), a, pl_vec3_make(1, 0, -10000 * 65536), PL_Q16(60), 64, 48,
	                        q16(0.1), q16(100)), PL_ERR_GEOM);
	CHECK_EQ(pl_camera_init(&c, e, a, pl_vec3_make(6554, 0, 65536 * 1000), PL_Q16(60), 64, 48, q16(0.1),
	                        q16(100)), 0);
	c = z;
	CHECK_EQ(pl_camera_init(&c, e, a, up, 0, 64, 48, q16(0.1), q16(100)), PL_ERR_GEOM);
	CHECK_EQ(pl_camera_init(&c, e, a, up, PL_Q16(180), 64, 48, q16(0.1), q16(100)), PL_ERR_GEOM);
	CHECK_EQ(pl_camera_init(&c, e, a, up, -PL_Q16(10), 64, 48, q16(0.1), q16(100)), PL_ERR_GEOM);
	CHECK_EQ(pl_camera_init(&c, e, a, up, PL_Q16(60), 64, 48, 0, q16(100)), PL_ERR_GEOM);
	CHECK_EQ(pl_camera_init(&c, e, a, up, PL_Q16(60), 64, 48, -q16(1), q16(100)), PL_ERR_GEOM);
	CHECK_EQ(pl_camera_init(&c, e, a, up, PL_Q16(60), 64, 48, q16(10), q16(10)), PL_ERR_GEOM);
	CHECK_EQ(pl_camera_init(&c, e, a, up, PL_Q16(60), 64, 48, q16(10), q16(1)), PL_ERR_GEOM);
	/* range: a focal length beyond 32768 pixels, near almost at far */
	CHECK_EQ(pl_camera_init(&c, e, a, up, q16(0.01), 64, 480, q16(0.1), q16(100)), PL_ERR_RANGE);
	CHECK_EQ(pl_camera_init(&c, e, a, up, PL_Q16(60), 64, 48, q16(20000), q16(20001)), PL_ERR_RANGE);
	CHECK(memcmp(&c, &z, sizeof c) == 0);   /* untouched on error */
	/* extremes that are fine */
	CHECK_EQ(pl_camera_init(&c, e, a, up, 1, 1, 1, q16(0.1), q16(100)), PL_ERR_RANGE);
	CHECK_EQ(pl_camera_init(&c, e, a, up, 180 * 65536 - 1, PL_MAX_WIDTH, PL_MAX_HEIGHT, 1, INT32_MAX), 0);
	CHECK_EQ(pl_camera_init(&c, pl_vec3_make(INT32_MIN, INT32_MIN, INT32_MIN),
	                        pl_vec3_make(INT32_MAX, INT32_MAX, INT32_MAX), pl_vec3_make(INT32_MIN, 0, 0),
	                        PL_Q16(60), 1, 1, 1, INT32_MAX), 0);
}

/* The contract: known points land on known pixels. */
static void test_camera_contract(void)
{
	static const int sizes[][2] = { { 640, 480 }, { 320, 240 }, { 1, 1 }, { 101, 37 }, { 4096, 4096 },
	                                { 17, 600 } };
	int si;
	for (si = 0; si < (int)(sizeof sizes / sizeof sizes[0]); si++) {
		int W = sizes[si][0], H = sizes[si][1], k;
		pl_camera c;
		double fov = si == 4 ? 90 : 35 + 10 * si, tanh = tan(fov / 2 * DEG), asp = (double)W / H;
		pl_vec3 e, eye = v3(3, -4, 5), at = v3(-1, 2, 0.5);
		pl_q16 ix, iy;
		pl_depth d;
		CHECK_EQ(pl_camera_init(&c, eye, at, v3(0.1, 0.2, 1), q16(fov), W, H, q16(0.25), q16(500)), 0);
		CHECK_EQ(c.cx, W * 32768);
		CHECK_EQ(c.cy, H * 32768);
		CHECK_NEAR(dq(c.focal), H / 2.0 / tanh, 1e-4 + 1e-9 * H / tanh);
		/* at -> image centre */
		CHECK_EQ(pl_camera_to_eye(&c, at, &e), 0);
		CHECK(abs(e.x) <= 1 && abs(e.y) <= 1);
		CHECK_EQ(pl_camera_project(&c, e, &ix, &iy, &d), 0);
		CHECK_MSG(abs(ix - W * 32768) <= 1 && abs(iy - H * 32768) <= 1, "centre %d %d", ix, iy);
		/* the view axis is -z */
		{
			pl_q30 f[3];
			pl_nvec3 fd, fe;
			pl_normalize_q30(at.x - eye.x, at.y - eye.y, at.z - eye.z, f);
			fd.x = f[0]; fd.y = f[1]; fd.z = f[2];
			fe = pl_camera_dir_to_eye(&c, fd);
			CHECK(abs(fe.x) <= 3 && abs(fe.y) <= 3 && abs(fe.z + PL_Q30_ONE) <= 3);
		}
		/* frustum edges: top y = 0, bottom y = H, left x = 0, right x = W */
		for (k = 0; k < 50; k++) {
			double w = urange(1, 400), t = urange(-1, 1), focal = dq(c.focal);
			pl_q16 wq = q16(w);
			/* 1/256 pixel, plus what rounding the eye point to Q16 moves it by */
			double tol = 1.0 / 256 + focal / w / 131072 * (1 + tanh * (asp > 1 ? asp : 1));
			/* top and bottom planes: y_e = +-w tan(fovy/2), x anywhere */
			e = pl_vec3_make(q16(t * w * tanh * asp), q16(w * tanh), -wq);
			pl_camera_project(&c, e, &ix, &iy, &d);
			CHECK_MSG(fabs(dq(iy)) <= tol, "top %g", dq(iy));
			e.y = -e.y;
			pl_camera_project(&c, e, &ix, &iy, &d);
			CHECK_MSG(fabs(dq(iy) - H) <= tol, "bottom %g", dq(iy));
			e = pl_vec3_make(q16(-w * tanh * asp), q16(t * w * tanh), -wq);
			pl_camera_project(&c, e, &ix, &iy, &d);
			CHECK_MSG(fabs(dq(ix)) <= tol, "left %g", dq(ix));
			e.x = -e.x;
			pl_camera_project(&c, e, &ix, &iy, &d);
			CHECK_MSG(fabs(dq(ix) - W) <= tol, "right %g", dq(ix));
		}
		/* a pixel's centre: eye ray through (x + 0.5, y + 0.5) */
		{
			double w = 10, px = W > 2 ? 2 : 0, py = H > 1 ? 1 : 0;
			double xe = (px + 0.5 - W / 2.0) * w / (H / 2.0 / tanh);
			double ye = -(py + 0.5 - H / 2.0) * w / (H / 2.0 / tanh);
			pl_camera_project(&c, v3(xe, ye, -w), &ix, &iy, &d);
			CHECK_MSG(fabs(dq(ix) - px - 0.5) < 1e-3 && fabs(dq(iy) - py - 0.5) < 1e-3,
			          "pixel centre %g %g", dq(ix), dq(iy));
		}
	}
	/* image y grows downwards: a point above the axis has a smaller image y */
	{
		pl_camera c;
		pl_q16 ix, iy0, iy1;
		pl_depth d;
		pl_camera_init(&c, v3(0, 0, 0), v3(0, 0, -1), v3(0, 1, 0), PL_Q16(90), 200, 100, q16(0.5), q16(50));
		pl_camera_project(&c, v3(0, 1, -10), &ix, &iy0, &d);
		pl_camera_project(&c, v3(0, -1, -10), &ix, &iy1, &d);
		CHECK(iy0 < c.cy && iy1 > c.cy);
		pl_camera_project(&c, v3(1, 0, -10), &ix, &iy0, &d);
		CHECK(ix > c.cx);
		/* 90 degrees, H = 100: focal = 50, the point (1, 1, -10) lands on (105, 45) */
		CHECK_EQ(c.focal, PL_Q16(50));
		pl_camera_project(&c, v3(1, 1, -10), &ix, &iy0, &d);
		CHECK_EQ(ix, PL_Q16(105));
		CHECK_EQ(iy0, PL_Q16(45));
	}
}

/* pl_camera_to_eye + pl_camera_project against the double pipeline. */
static void test_camera_vs_glu(void)
{
	int t, k, n_near = 0, n_fine = 0;
	double emax = 0, emax_raw = 0, emax_rel = 0, emax_proj = 0, edepth = 0;
	for (t = 0; t < 60; t++) {
		double eye[3], at[3], up[3], fov = urange(20, 120);
		int W = 1 + (int)(rnd64() % 1280), H = 1 + (int)(rnd64() % 1024);
		double n = urange(0.05, 1), f = urange(50, 1000);
		pl_camera c;
		dcam d;
		pl_vec3 qe, qa, qu;
		for (k = 0; k < 3; k++) {
			eye[k] = dq(q16(urange(-50, 50)));
			at[k] = dq(q16(urange(-50, 50)));
			up[k] = dq(q16(urange(-1, 1)));
		}
		n = dq(q16(n)); f = dq(q16(f)); fov = dq(q16(fov));
		qe = v3(eye[0], eye[1], eye[2]); qa = v3(at[0], at[1], at[2]); qu = v3(up[0], up[1], up[2]);
		if (pl_camera_init(&c, qe, qa, qu, q16(fov), W, H, q16(n), q16(f))) {
			CHECK_MSG(0, "init");
			continue;
		}
		dcam_init(&d, eye, at, up, fov, W, H, n, f);
		for (k = 0; k < 1000; k++) {
			double w = k % 10 == 0 ? urange(n, 2) : urange(2, f), p[3], rx, ry, rd, rw, e;
			pl_vec3 pe;
			pl_q16 ix, iy;
			pl_depth dd;
			double px = urange(-0.2, 1.2) * W, py = urange(-0.2, 1.2) * H;
			dcam_point(&d, eye, px, py, w, p);
			p[0] = dq(q16(p[0])); p[1] = dq(q16(p[1])); p[2] = dq(q16(p[2]));
			dcam_project(&d, p, &rx, &ry, &rd, &rw);
			if (rw < n)
				continue;
			if (pl_camera_to_eye(&c, v3(p[0], p[1], p[2]), &pe) ||
			    pl_camera_project(&c, pe, &ix, &iy, &dd)) {
				CHECK_MSG(0, "project failed");
				continue;
			}
			e = fmax(fabs(dq(ix) - rx), fabs(dq(iy) - ry));
			if (e > emax_raw) emax_raw = e;
			/* beyond 1/256 pixel, the eye point's Q16 rounding (2^-17 per
			** coordinate, plus the rotation's 2^-29 |p - eye|) moves it by
			** focal / w (|dx| + |x/w| |dw|) */
			{
				double focal = dq(c.focal), dlt = 1.0 / 131072 + 4e-9 * 100;
				double q = focal / rw * dlt * (1 + (fabs(rx - W / 2.0) + fabs(ry - H / 2.0)) / focal);
				if (q < 1.0 / 512 && e > emax) emax = e;
				if (q < 1.0 / 512) n_fine++;
				e = (e - q) * 256;
				if (e > emax_rel) emax_rel = e;
			}
			/* pl_camera_project alone, on the same Q16 eye point in double */
			{
				double focal = d.H / 2.0 * d.proj[1][1], we = -dq(pe.z);
				double x2 = W / 2.0 + focal * dq(pe.x) / we, y2 = H / 2.0 - focal * dq(pe.y) / we;
				e = fmax(fabs(dq(ix) - x2), fabs(dq(iy) - y2));
				if (e > emax_proj) emax_proj = e;
			}
			if (rw < 2) n_near++;
			if (rw < f) {
				e = fabs(dd - rd * 4294967295.0);
				/* the depth of the fixed-point eye z: plus dD/dw times its rounding */
				e /= 1.01 + 4294967295.0 * f * n / (f - n) / (rw * rw) * (2.0 / Q16);
				if (e > edepth) edepth = e;
			}
		}
	}
	printf("to_eye+project vs double gluLookAt+gluPerspective+viewport: %.5f px where the Q16 eye\n"
	       "  point is finer than 1/512 px (%d points), %.5f px overall (%d of them w < 2), at most\n"
	       "  1/256 px + that quantisation x %.3f; project alone %.6f px; depth within %.3f of its bound\n",
	       emax, n_fine, emax_raw, n_near, emax_rel, emax_proj, edepth);
	CHECK_MSG(emax <= 1.0 / 256, "project err %.5f px", emax);
	CHECK_MSG(emax_rel <= 1.0, "project err beyond quantisation %.3f", emax_rel);
	CHECK_MSG(emax_proj <= 1.0 / 4096, "project alone %.6f px", emax_proj);
	CHECK(n_fine > 10000);
	CHECK_MSG(edepth <= 1.0, "depth err %.3f", edepth);
}

static void test_depth(void)
{
	static const double nf[][2] = { { 0.1, 100 }, { 1, 2 }, { 0.001, 30000 }, { 100, 30000 }, { 3, 3.5 },
	                                { 1.0 / 65536, 32767 }, { 5000, 30000 } };
	int i, k;
	double emax = 0;
	for (i = 0; i < (int)(sizeof nf / sizeof nf[0]); i++) {
		pl_camera c;
		pl_q16 n = q16(nf[i][0]), f = q16(nf[i][1]), w, prevw = 0;
		double dn = dq(n), df = dq(f);
		pl_depth prev = 0, d;
		int64_t step;
		CHECK_EQ(pl_camera_init(&c, v3(0, 0, 0), v3(0, 0, -1), v3(0, 1, 0), PL_Q16(50), 64, 64, n, f), 0);
		CHECK_EQ(pl_camera_depth(&c, n), 0);
		CHECK_EQ(pl_camera_depth(&c, f), PL_DEPTH_FAR);
		CHECK_EQ(pl_camera_depth(&c, n - 1), 0);
		CHECK_EQ(pl_camera_depth(&c, 0), 0);
		CHECK_EQ(pl_camera_depth(&c, INT32_MIN), 0);
		CHECK_EQ(pl_camera_depth(&c, INT32_MAX), PL_DEPTH_FAR);
		CHECK_EQ(pl_camera_depth_to_w(&c, 0), n);
		CHECK_EQ(pl_camera_depth_to_w(&c, PL_DEPTH_FAR), f);
		/* monotonic over a sweep, every w near both ends, and the double formula */
		step = ((int64_t)f - n) / 200000 + 1;
		for (k = 0; k < 400000; k++) {
			int64_t ww = k < 100000 ? n + k : k < 200000 ? (int64_t)f - 200000 + k : n + (k - 200000) * step;
			double ref;
			if (ww < n || ww > f) continue;
			w = (pl_q16)ww;
			if (k == 100000 || k == 200000) { prev = 0; prevw = 0; }
			d = pl_camera_depth(&c, w);
			if (w > prevw && d < prev) { CHECK_MSG(0, "not monotonic at w %d", w); break; }
			prev = d; prevw = w;
			ref = 4294967295.0 * df / (df - dn) * (1 - dn / dq(w));
			if (fabs(d - ref) > emax) emax = fabs(d - ref);
		}
		/* depth_to_w: monotonic, inverts depth up to one depth unit */
		{
			pl_depth dd;
			pl_q16 wp = 0;
			int bad = 0;
			for (k = 0; k < 100000; k++) {
				dd = (pl_depth)((uint64_t)k * 42949u);
				w = pl_camera_depth_to_w(&c, dd);
				if (w < wp) bad++;
				wp = w;
				/* w's own depth is within 1 of dd unless several w share a depth */
				if (w > n && w < f) {
					pl_depth d0 = pl_camera_depth(&c, w - 1), d1 = pl_camera_depth(&c, w + 1);
					if (!(d0 <= (int64_t)dd + 1 && dd <= (int64_t)d1 + 1)) {
						if (!bad) printf("nf %g %g: d %u -> w %d, depth(w-1) %u depth(w) %u depth(w+1) %u\n",
						                 nf[i][0], nf[i][1], dd, w, d0, pl_camera_depth(&c, w), d1);
						bad++;
					}
				}
			}
			CHECK_EQ(bad, 0);
		}
	}
	printf("depth vs (2^32-1) f/(f-n) (1 - n/w): max error %.3f\n", emax);
	CHECK_MSG(emax <= 1.01, "depth err %.3f", emax);
}

/* Window depth is affine in image space across a plane: the depths of three
** projected vertices, interpolated linearly, give the depth of any point of the
** triangle seen at that image position. */
static void test_depth_affine(void)
{
	pl_camera c;
	int t, k;
	double emax = 0;
	pl_camera_init(&c, v3(0, 0, 0), v3(0, 0, -1), v3(0, 1, 0), PL_Q16(60), 640, 480, q16(0.5), q16(200));
	for (t = 0; t < 300; t++) {
		double P[3][3], X[3], Y[3], D[3], focal = dq(c.focal);
		for (k = 0; k < 3; k++) {
			pl_q16 ix, iy;
			pl_depth d;
			double w = urange(1, 150);
			P[k][0] = dq(q16(urange(-0.6, 0.6) * w));
			P[k][1] = dq(q16(urange(-0.45, 0.45) * w));
			P[k][2] = dq(q16(-w));
			pl_camera_project(&c, v3(P[k][0], P[k][1], P[k][2]), &ix, &iy, &d);
			X[k] = 320 + focal * P[k][0] / -P[k][2];   /* exact image positions */
			Y[k] = 240 - focal * P[k][1] / -P[k][2];
			D[k] = d;
		}
		for (k = 0; k < 20; k++) {
			double b0 = unif(), b1 = unif() * (1 - b0), b2 = 1 - b0 - b1;
			double x = b0 * X[0] + b1 * X[1] + b2 * X[2], y = b0 * Y[0] + b1 * Y[1] + b2 * Y[2];
			double dint = b0 * D[0] + b1 * D[1] + b2 * D[2];
			/* the plane point on the ray through (x, y): solve for w */
			double r[3] = { (x - 320) / focal, -(y - 240) / focal, -1 }, nrm[3], e1[3], e2[3], w;
			int j;
			for (j = 0; j < 3; j++) { e1[j] = P[1][j] - P[0][j]; e2[j] = P[2][j] - P[0][j]; }
			cross3(e1, e2, nrm);
			w = (nrm[0] * P[0][0] + nrm[1] * P[0][1] + nrm[2] * P[0][2]) /
			    (nrm[0] * r[0] + nrm[1] * r[1] + nrm[2] * r[2]);
			if (!(w > 0.5 && w < 200))
				continue;
			{
				/* compare with the exact formula at that w (pl_camera_depth rounds w) */
				double ref = 4294967295.0 * 200 / 199.5 * (1 - 0.5 / w);
				if (fabs(dint - ref) > emax) emax = fabs(dint - ref);
			}
		}
	}
	printf("depth interpolated across a plane vs exact: max %.3f units\n", emax);
	CHECK_MSG(emax <= 1.01, "affine depth err %.3f", emax);
}

static void test_unproject(void)
{
	int t, k;
	double ex = 0, ez = 0;
	for (t = 0; t < 20; t++) {
		pl_camera c;
		double n = urange(0.05, 2), f = urange(20, 2000);
		int W = 64 + (int)(rnd64() % 1000), H = 64 + (int)(rnd64() % 1000);
		pl_vec3 eye = rbox(-9, 9, -9, 9, -9, 9);
		pl_q16 fov = q16(urange(20, 100));
		CHECK_EQ(pl_camera_init(&c, eye, v3(1, 2, 3), v3(0, 0, 1), fov, W, H, q16(n), q16(f)), 0);
		n = dq(c.znear); f = dq(c.zfar);
		for (k = 0; k < 2000; k++) {
			double w = urange(n, f), focal = dq(c.focal);
			pl_vec3 e = rbox(-0.7 * W / focal * w, 0.7 * W / focal * w, -0.7 * H / focal * w,
			                 0.7 * H / focal * w, -w, -w), u;
			pl_q16 ix, iy;
			pl_depth d;
			double ww = -dq(e.z), dwdD, tw, tx, ty;
			if (pl_camera_project(&c, e, &ix, &iy, &d)) continue;
			u = pl_camera_unproject(&c, ix, iy, d);
			/* one depth unit in w, Q16 LSB: w^2 (f - n) / (f n (2^32 - 1)) */
			dwdD = ww * ww * (f - n) / (f * n * 4294967295.0) * Q16;
			tw = 1 + 1.5 * dwdD;
			tx = 1 + fabs(dq(e.x) / ww) * tw + 0.5 * ww / focal + 0.5;
			ty = 1 + fabs(dq(e.y) / ww) * tw + 0.5 * ww / focal + 0.5;
			if (fabs((double)u.z - e.z) / tw > ez) ez = fabs((double)u.z - e.z) / tw;
			if (fabs((double)u.x - e.x) / tx > ex) ex = fabs((double)u.x - e.x) / tx;
			if (fabs((double)u.y - e.y) / ty > ex) ex = fabs((double)u.y - e.y) / ty;
		}
	}
	printf("unproject(project(p)): within %.3f (z) and %.3f (x, y) of the quantisation bound\n", ez, ex);
	CHECK_MSG(ez <= 1 && ex <= 1, "unproject %.3f %.3f", ez, ex);
	/* the pixel centre ray of pipe.c: unproject at depth d lies on the ray */
	{
		pl_camera c;
		pl_vec3 u;
		pl_camera_init(&c, v3(0, 0, 0), v3(0, 0, -1), v3(0, 1, 0), PL_Q16(90), 100, 100, q16(1), q16(100));
		u = pl_camera_unproject(&c, PL_Q16(75), PL_Q16(25), pl_camera_depth(&c, PL_Q16(10)));
		CHECK(abs(u.z + PL_Q16(10)) <= 1 && abs(u.x - PL_Q16(5)) <= 2 && abs(u.y - PL_Q16(5)) <= 2);
	}
}

/* ---- clipping ---------------------------------------------------------------- */

static pl_clip_vert cvert(double x, double y, double z, int32_t a0, int32_t a1)
{
	pl_clip_vert v;
	memset(&v, 0, sizeof v);
	v.e = v3(x, y, z);
	v.a[0] = a0;
	v.a[1] = a1;
	return v;
}

/* every output vertex passes pl_camera_project and lies within [n, f] */
static int all_project(const pl_camera *c, const pl_clip_vert *v, int n)
{
	int i;
	for (i = 0; i < n; i++) {
		pl_q16 ix, iy;
		pl_depth d;
		if (pl_camera_project(c, v[i].e, &ix, &iy, &d))
			return 0;
		if (-(int64_t)v[i].e.z < c->znear || -(int64_t)v[i].e.z > c->zfar)
			return 0;
	}
	return 1;
}

static void test_clip_basic(void)
{
	pl_camera c;
	pl_clip_vert in[PL_MAX_POLY_VERTS], out[PL_MAX_POLY_VERTS];
	int n, i;
	pl_camera_init(&c, v3(0, 0, 0), v3(0, 0, -1), v3(0, 1, 0), PL_Q16(90), 320, 240, q16(1), q16(100));
	/* fully inside: unchanged */
	in[0] = cvert(0, 0, -5, 1, 2);
	in[1] = cvert(1, 0, -5, 3, 4);
	in[2] = cvert(0, 1, -6, 5, 6);
	n = pl_clip_polygon(&c, in, 3, 2, out);
	CHECK_EQ(n, 3);
	CHECK(memcmp(in, out, 3 * sizeof *in) == 0);
	/* fully behind the eye, fully behind the near plane, beyond far */
	in[0] = cvert(0, 0, 5, 0, 0); in[1] = cvert(1, 0, 5, 0, 0); in[2] = cvert(0, 1, 6, 0, 0);
	CHECK_EQ(pl_clip_polygon(&c, in, 3, 2, out), 0);
	in[0].e.z = in[1].e.z = in[2].e.z = -q16(0.5);
	CHECK_EQ(pl_clip_polygon(&c, in, 3, 2, out), 0);
	in[0].e.z = in[1].e.z = in[2].e.z = -q16(101);
	CHECK_EQ(pl_clip_polygon(&c, in, 3, 2, out), 0);
	/* straddling the near plane: exact expected vertices.
	** A (0,-1,-5) inside, B (1,-1,1) and C (-1,-1,1) behind; near = 1.
	** A-B meets z = -1 at t = 4/6: x = 2/3; C-A at x = -2/3. */
	in[0] = cvert(0, -1, -5, 0, 600);
	in[1] = cvert(1, -1, 1, 6000, 0);
	in[2] = cvert(-1, -1, 1, -6000, 0);
	n = pl_clip_polygon(&c, in, 3, 2, out);
	CHECK_EQ(n, 3);
	if (n == 3) {   /* edge C-A first (cut from A), then A, then the cut of A-B */
		CHECK_EQ(out[0].e.x, -43691);       /* round(-2/3 * 65536) */
		CHECK_EQ(out[0].e.y, -PL_Q16_ONE);
		CHECK_EQ(out[0].e.z, -PL_Q16_ONE);  /* exactly on the near plane */
		CHECK_EQ(out[0].a[0], -4000);
		CHECK_EQ(out[0].a[1], 200);
		CHECK(memcmp(&out[1], &in[0], sizeof in[0]) == 0);
		CHECK_EQ(out[2].e.x, 43691);
		CHECK_EQ(out[2].e.y, -PL_Q16_ONE);
		CHECK_EQ(out[2].e.z, -PL_Q16_ONE);
		CHECK_EQ(out[2].a[0], 4000);
		CHECK_EQ(out[2].a[1], 200);
		CHECK_EQ(out[2].a[2], 0);           /* attributes past nattr are zeroed */
	}
	/* one vertex in front: the quad keeps two cut points and two inside vertices */
	in[0] = cvert(-1, -1, -3, 100, 0);
	in[1] = cvert(1, -1, -3, 200, 0);
	in[2] = cvert(1, -1, 1, 300, 0);
	in[3] = cvert(-1, -1, 1, 400, 0);
	n = pl_clip_polygon(&c, in, 4, 1, out);
	CHECK_EQ(n, 4);
	if (n == 4) {   /* cut of D-A, A, B, cut of B-C */
		CHECK_EQ(out[0].e.z, -PL_Q16_ONE);
		CHECK_EQ(out[0].e.x, -PL_Q16_ONE);
		CHECK_EQ(out[0].a[0], 250);         /* 100 + (400 - 100) * 2/4 */
		CHECK(memcmp(&out[1], &in[0], sizeof in[0]) == 0);
		CHECK(memcmp(&out[2], &in[1], sizeof in[1]) == 0);
		CHECK_EQ(out[3].e.z, -PL_Q16_ONE);
		CHECK_EQ(out[3].e.x, PL_Q16_ONE);
		CHECK_EQ(out[3].a[0], 250);         /* 200 + (300 - 200) * 2/4 */
	}
	/* a vertex exactly on the near plane: no duplicate */
	in[0] = cvert(0, 1, -1, 0, 0);
	in[1] = cvert(1, 0, -5, 0, 0);
	in[2] = cvert(-1, 0, 3, 0, 0);
	n = pl_clip_polygon(&c, in, 3, 0, out);
	for (i = 0; i < n; i++)
		CHECK(memcmp(&out[i].e, &out[(i + 1) % n].e, sizeof out[i].e) != 0);
	CHECK(all_project(&c, out, n));
	/* arguments */
	CHECK_EQ(pl_clip_polygon(&c, in, 2, 0, out), 0);
	CHECK_EQ(pl_clip_polygon(&c, in, PL_MAX_POLY_VERTS - 5, 0, out), 0);
	CHECK_EQ(pl_clip_polygon(&c, in, 3, -1, out), 0);
	CHECK_EQ(pl_clip_polygon(&c, in, 3, PL_CLIP_ATTRS + 1, out), 0);
	CHECK_EQ(pl_clip_polygon(NULL, in, 3, 0, out), 0);
	/* in == out works */
	in[0] = cvert(0, -1, -5, 0, 600);
	in[1] = cvert(1, -1, 1, 6000, 0);
	in[2] = cvert(-1, -1, 1, -6000, 0);
	n = pl_clip_polygon(&c, in, 3, 2, in);
	CHECK(n == 3 && in[2].e.x == 43691 && in[2].a[0] == 4000);
}

static void test_clip_floor(void)
{
	/* a floor running far behind the eye and far out to the sides */
	pl_camera c;
	pl_clip_vert in[4], out[PL_MAX_POLY_VERTS];
	int n, i, far_cut = 0;
	pl_q16 guard_max = 0;
	pl_camera_init(&c, v3(0, 1.7, 0), v3(0, 1.5, -10), v3(0, 1, 0), PL_Q16(60), 640, 480, q16(0.1), q16(300));
	in[0] = cvert(-20000, 0, -20000, 0, 0);
	in[1] = cvert(20000, 0, -20000, 1 << 20, 0);
	in[2] = cvert(20000, 0, 20000, 1 << 20, 1 << 20);
	in[3] = cvert(-20000, 0, 20000, 0, 1 << 20);
	for (i = 0; i < 4; i++)
		CHECK_EQ(pl_camera_to_eye(&c, in[i].e, &in[i].e), 0);
	n = pl_clip_polygon(&c, in, 4, 2, out);
	CHECK_MSG(n >= 3 && n <= PL_MAX_POLY_VERTS, "floor n = %d", n);
	CHECK(all_project(&c, out, n));
	for (i = 0; i < n; i++) {
		pl_q16 ix, iy;
		pl_depth d;
		pl_camera_project(&c, out[i].e, &ix, &iy, &d);
		if (abs(ix) > guard_max) guard_max = abs(ix);
		if (abs(iy) > guard_max) guard_max = abs(iy);
		if (out[i].e.z == -c.zfar) far_cut++;
		/* the floor is below the horizon: never above the centre line - a bit */
		CHECK_MSG(iy >= c.cy - PL_Q16(20), "floor vertex above horizon %g", dq(iy));
		/* the attribute ramps stay in range */
		CHECK(out[i].a[0] >= 0 && out[i].a[0] <= 1 << 20);
	}
	CHECK(far_cut >= 2);
	/* cut at the guard band itself, not inside it */
	CHECK_MSG(guard_max >= PL_Q16(PL_GUARD_PIXELS) - PL_Q16(2), "guard max %g", dq(guard_max));
}

static void test_clip_shared_and_degenerate(void)
{
	pl_camera c;
	pl_clip_vert a[3], b[3], oa[PL_MAX_POLY_VERTS], ob[PL_MAX_POLY_VERTS];
	int na, nb, i, j, shared = 0;
	pl_camera_init(&c, v3(0, 0, 0), v3(0, 0, -1), v3(0, 1, 0), PL_Q16(70), 400, 300, q16(0.3), q16(50));
	/* two triangles sharing the edge P-Q, which crosses the near plane and a side */
	{
		pl_clip_vert P = cvert(-0.7, 0.3, -4.1, 7, 0), Q = cvert(900, -0.2, 2.3, 99, 0);
		a[0] = P; a[1] = Q; a[2] = cvert(0.4, 3, -7, 1, 0);
		b[0] = Q; b[1] = P; b[2] = cvert(0.2, -3, -6, 5, 0);
	}
	na = pl_clip_polygon(&c, a, 3, 1, oa);
	nb = pl_clip_polygon(&c, b, 3, 1, ob);
	for (i = 0; i < na; i++)
		for (j = 0; j < nb; j++)
			if (memcmp(&oa[i], &ob[j], sizeof oa[i]) == 0)
				shared++;
	/* P itself and the (side-plane) cut of P-Q, bit for bit */
	CHECK_MSG(shared >= 2, "shared edge cut differently (%d %d, %d shared)", na, nb, shared);
	CHECK(all_project(&c, oa, na) && all_project(&c, ob, nb));
	/* degenerate: a point, a line, a zero-area triangle through the near plane */
	a[0] = a[1] = a[2] = cvert(0, 0, -1, 0, 0);
	CHECK_EQ(pl_clip_polygon(&c, a, 3, 0, oa), 3);
	a[0] = cvert(0, 0, 1, 0, 0); a[1] = cvert(0, 0, -5, 0, 0); a[2] = cvert(0, 0, -2, 0, 0);
	na = pl_clip_polygon(&c, a, 3, 0, oa);
	CHECK(na == 0 || na >= 3);
	CHECK(all_project(&c, oa, na));
	a[2] = cvert(0, 0, 1, 0, 0);
	na = pl_clip_polygon(&c, a, 3, 0, oa);
	CHECK(all_project(&c, oa, na));
	a[0] = cvert(0, 0, 0, 0, 0); a[1] = a[0]; a[2] = a[0];   /* at the eye */
	CHECK_EQ(pl_clip_polygon(&c, a, 3, 0, oa), 0);
}

/* A double Sutherland-Hodgman against the near plane only, for triangles that
** stay well inside the sides: same vertices to within a LSB or two. */
static void test_clip_vs_double(void)
{
	pl_camera c;
	int t, bad = 0, cmp = 0;
	double emax = 0;
	pl_camera_init(&c, v3(0, 0, 0), v3(0, 0, -1), v3(0, 1, 0), PL_Q16(90), 256, 256, q16(1), q16(1000));
	for (t = 0; t < 20000; t++) {
		pl_clip_vert in[3], out[PL_MAX_POLY_VERTS];
		double P[3][4], R[8][4], dn[3];
		int i, m = 0, n;
		for (i = 0; i < 3; i++) {
			double z = urange(-20, 5);
			double x = urange(-0.5, 0.5), y = urange(-0.5, 0.5);
			in[i] = cvert(x, y, z, (int32_t)(rnd64() % 100000), 0);
			P[i][0] = dq(in[i].e.x); P[i][1] = dq(in[i].e.y); P[i][2] = dq(in[i].e.z);
			P[i][3] = in[i].a[0];
			dn[i] = -P[i][2] - 1;
			if (fabs(dn[i]) < 1e-3) dn[i] = 0;   /* avoid the ambiguous cases */
		}
		if (dn[0] == 0 || dn[1] == 0 || dn[2] == 0)
			continue;
		for (i = 0; i < 3; i++) {
			int j = (i + 2) % 3, k;   /* previous */
			if ((dn[j] >= 0) != (dn[i] >= 0)) {
				const double *pa = dn[j] >= 0 ? P[j] : P[i], *pb = dn[j] >= 0 ? P[i] : P[j];
				double da = dn[j] >= 0 ? dn[j] : dn[i], db = dn[j] >= 0 ? dn[i] : dn[j];
				double tt = da / (da - db);
				for (k = 0; k < 4; k++) R[m][k] = pa[k] + (pb[k] - pa[k]) * tt;
				R[m][2] = -1;
				m++;
			}
			if (dn[i] >= 0) { memcpy(R[m], P[i], sizeof R[m]); m++; }
		}
		n = pl_clip_polygon(&c, in, 3, 1, out);
		if (m < 3) m = 0;
		if (n != m) { bad++; continue; }
		for (i = 0; i < n; i++) {
			double e = fmax(fmax(fabs(out[i].e.x - R[i][0] * Q16), fabs(out[i].e.y - R[i][1] * Q16)),
			                fabs(out[i].e.z - R[i][2] * Q16));
			e = fmax(e, fabs(out[i].a[0] - R[i][3]));
			if (e > emax) emax = e;
		}
		cmp++;
	}
	printf("clip vs double Sutherland-Hodgman: %d polygons, max error %.3f LSB\n", cmp, emax);
	CHECK_EQ(bad, 0);
	CHECK_MSG(emax <= 1.0, "clip err %.3f", emax);
}

/* Random polygons of every size and position, extremes included: every output
** vertex projects, counts stay in range, nothing is undefined (sanitizers). */
static void test_clip_fuzz(void)
{
	int t, bad = 0, nonempty = 0;
	for (t = 0; t < 30000; t++) {
		pl_camera c;
		pl_clip_vert in[PL_MAX_POLY_VERTS], out[PL_MAX_POLY_VERTS];
		int i, n = 3 + (int)(rnd64() % 2), m, W = 1 + (int)(rnd64() % 2000), H = 1 + (int)(rnd64() % 2000);
		double sc = t % 4 == 0 ? 32767 : t % 4 == 1 ? 100 : t % 4 == 2 ? 5 : 0.01;
		pl_vec3 at = rbox(-1, 1, -1, 1, -1, -1);
		pl_q16 fov = q16(urange(1, 179)), zn = t % 3 ? q16(urange(0.001, 1)) : 1;
		pl_q16 zf = t % 5 ? q16(urange(2, 30000)) : INT32_MAX;
		if (pl_camera_init(&c, v3(0, 0, 0), at, v3(0, 1, 0), fov, W, H, zn, zf))
			continue;
		for (i = 0; i < n; i++) {
			int j;
			if (t % 7 == 0)
				in[i].e = rvec32();
			else
				in[i].e = rbox(-sc, sc, -sc, sc, -sc, sc * 0.3);
			for (j = 0; j < PL_CLIP_ATTRS; j++)
				in[i].a[j] = rnd32();
		}
		if (n == 4) {   /* make the quad convex and planar-ish: a parallelogram */
			in[3].e.x = pl_sat32((int64_t)in[0].e.x + in[2].e.x - in[1].e.x, NULL);
			in[3].e.y = pl_sat32((int64_t)in[0].e.y + in[2].e.y - in[1].e.y, NULL);
			in[3].e.z = pl_sat32((int64_t)in[0].e.z + in[2].e.z - in[1].e.z, NULL);
		}
		m = pl_clip_polygon(&c, in, n, PL_CLIP_ATTRS, out);
		if (m < 0 || m > PL_MAX_POLY_VERTS || (m > 0 && m < 3)) { bad++; continue; }
		if (m) nonempty++;
		if (!all_project(&c, out, m)) bad++;
	}
	printf("clip fuzz: %d non-empty results\n", nonempty);
	CHECK_EQ(bad, 0);
	CHECK(nonempty > 1000);
}

int main(void)
{
	RUN(test_vec);
	RUN(test_mat4);
	RUN(test_camera_errors);
	RUN(test_camera_contract);
	RUN(test_camera_vs_glu);
	RUN(test_depth);
	RUN(test_depth_affine);
	RUN(test_unproject);
	RUN(test_clip_basic);
	RUN(test_clip_floor);
	RUN(test_clip_shared_and_degenerate);
	RUN(test_clip_vs_double);
	RUN(test_clip_fuzz);
	return pl_test_report();
}
