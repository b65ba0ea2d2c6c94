/* Tests of the exact reference (tests/common/raycast.c) itself: the camera
** contract against OpenGL's matrices written out independently, patches with
** closed-form ray intersections (plane, bilinear, paraboloid, saddle), polygons
** with known coverage, the near / far planes, degenerate patches' limit normals,
** and the teapot and a sphere-like patch against a brute-force ray cast of a fine
** tessellation. Needs nothing of the core.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "pltest.h"
#include "common/raycast.h"

#define PI 3.14159265358979323846

static double dot(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross(const double a[3], const double b[3], double r[3])
{
	r[0] = a[1] * b[2] - a[2] * b[1];
	r[1] = a[2] * b[0] - a[0] * b[2];
	r[2] = a[0] * b[1] - a[1] * b[0];
}

static void normalize(double a[3])
{
	double l = sqrt(dot(a, a));
	a[0] /= l; a[1] /= l; a[2] /= l;
}

static void set3(double a[3], double x, double y, double z)
{
	a[0] = x; a[1] = y; a[2] = z;
}

/* a deterministic generator in [0, 1) (tests must not depend on rand()) */
static unsigned long long lcg_state = 88172645463325252ULL;
static double urand(void)
{
	lcg_state = lcg_state * 6364136223846793005ULL + 1442695040888963407ULL;
	return (double)(lcg_state >> 11) / 9007199254740992.0;
}

static int make_cam(rc_camera *c, double ex, double ey, double ez, double ax, double ay,
                    double az, double ux, double uy, double uz, double fovy, int w, int h,
                    double zn, double zf)
{
	double e[3], a[3], u[3];
	set3(e, ex, ey, ez);
	set3(a, ax, ay, az);
	set3(u, ux, uy, uz);
	return rc_camera_init(c, e, a, u, fovy, w, h, zn, zf);
}

/* ---- the camera contract ---------------------------------------------------- */

/* gluLookAt and gluPerspective as their manual pages define them, row-major,
** acting on column vectors. */
static void glu_look_at(double m[4][4], const double eye[3], const double at[3],
                        const double up[3])
{
	double f[3], upn[3], s[3], u[3];
	int k;
	for (k = 0; k < 3; k++) {
		f[k] = at[k] - eye[k];
		upn[k] = up[k];
	}
	normalize(f);
	normalize(upn);
	/* the manual: s = f x up', u = s' x f with s' = s / |s| (rows s', u, -f) */
	cross(f, upn, s);
	normalize(s);
	cross(s, f, u);
	memset(m, 0, 16 * sizeof(double));
	for (k = 0; k < 3; k++) {
		m[0][k] = s[k];
		m[1][k] = u[k];
		m[2][k] = -f[k];
	}
	m[3][3] = 1;
	/* times translate(-eye) */
	for (k = 0; k < 3; k++)
		m[k][3] = -(m[k][0] * eye[0] + m[k][1] * eye[1] + m[k][2] * eye[2]);
}

static void glu_perspective(double m[4][4], double fovy, double aspect, double zn,
                            double zf)
{
	double f = 1.0 / tan(fovy * PI / 360.0);
	memset(m, 0, 16 * sizeof(double));
	m[0][0] = f / aspect;
	m[1][1] = f;
	m[2][2] = (zf + zn) / (zn - zf);
	m[2][3] = 2 * zf * zn / (zn - zf);
	m[3][2] = -1;
}

/* GL window coordinates (xw, yw, zw) of p. */
static void gl_window(const rc_camera *c, const double p[3], double zn, double zf,
                      double win[3])
{
	double mv[4][4], pr[4][4], e[4], q[4], v[4] = { p[0], p[1], p[2], 1 };
	int i, k;
	glu_look_at(mv, c->eye, c->at, c->up);
	glu_perspective(pr, c->fovy_deg, (double)c->width / c->height, zn, zf);
	for (i = 0; i < 4; i++) {
		e[i] = 0;
		for (k = 0; k < 4; k++)
			e[i] += mv[i][k] * v[k];
	}
	for (i = 0; i < 4; i++) {
		q[i] = 0;
		for (k = 0; k < 4; k++)
			q[i] += pr[i][k] * e[k];
	}
	/* glViewport(0, 0, W, H), glDepthRange(0, 1) */
	win[0] = (q[0] / q[3] + 1) * c->width / 2.0;
	win[1] = (q[1] / q[3] + 1) * c->height / 2.0;
	win[2] = (q[2] / q[3] + 1) / 2.0;
}

static void test_camera_contract(void)
{
	rc_camera c;
	const double zn = 0.5, zf = 40;
	double maxe = 0, maxz = 0, maxw = 0, maxpix = 0;
	int i, x, y;
	CHECK(make_cam(&c, 1.5, -7, 3.2, 0.2, 0.3, 1.1, 0, 0.1, 1, 40, 64, 48, zn, zf) == 0);
	/* random points in front of the eye against the GL pipeline */
	for (i = 0; i < 500; i++) {
		double p[3], win[3], ix, iy, w;
		int k;
		for (k = 0; k < 3; k++)
			p[k] = c.at[k] + (urand() - 0.5) * 6;
		if (rc_camera_project(&c, p, &ix, &iy, &w) != 0) {
			CHECK(w <= 0);
			continue;
		}
		gl_window(&c, p, zn, zf, win);
		/* image x = window x, image y = H - window y */
		if (fabs(ix - win[0]) > maxe) maxe = fabs(ix - win[0]);
		if (fabs(iy - (c.height - win[1])) > maxe) maxe = fabs(iy - (c.height - win[1]));
		if (fabs(rc_window_depth(zn, zf, w) - win[2]) > maxz)
			maxz = fabs(rc_window_depth(zn, zf, w) - win[2]);
		if (fabs(rc_window_depth_to_w(zn, zf, win[2]) - w) > maxw * w)
			maxw = fabs(rc_window_depth_to_w(zn, zf, win[2]) - w) / w;
	}
	CHECK_MSG(maxe < 1e-9, "projection differs from GL by %g px", maxe);
	CHECK_MSG(maxz < 1e-12, "window depth differs from GL by %g", maxz);
	CHECK_MSG(maxw < 1e-9, "depth inverse relative error %g", maxw);
	/* pixel (x, y) is the sample at window point (x + .5, H - y - .5) */
	for (y = 0; y < c.height; y += 7)
		for (x = 0; x < c.width; x += 5) {
			double d[3], p[3], win[3], l = 2 + urand() * 10;
			int k;
			rc_camera_ray(&c, x + 0.5, y + 0.5, d);
			CHECK_NEAR(dot(d, d), 1, 1e-12);
			for (k = 0; k < 3; k++)
				p[k] = c.eye[k] + l * d[k];
			gl_window(&c, p, zn, zf, win);
			if (fabs(win[0] - (x + 0.5)) > maxpix) maxpix = fabs(win[0] - (x + 0.5));
			if (fabs(win[1] - (c.height - y - 0.5)) > maxpix)
				maxpix = fabs(win[1] - (c.height - y - 0.5));
		}
	CHECK_MSG(maxpix < 1e-9, "pixel ray misses its window sample by %g px", maxpix);
	/* frustum corners and centre by construction */
	{
		double t = tan(20 * PI / 180), asp = 64.0 / 48.0, e[3], p[3], ix, iy;
		int k;
		/* eye-space (-t * asp, t, -1) scaled: the top-left image corner */
		set3(e, -t * asp * 3, t * 3, -3);
		for (k = 0; k < 3; k++)
			p[k] = c.eye[k] + c.rot[0][k] * e[0] + c.rot[1][k] * e[1] + c.rot[2][k] * e[2];
		CHECK(rc_camera_project(&c, p, &ix, &iy, NULL) == 0);
		CHECK_NEAR(ix, 0, 1e-9);
		CHECK_NEAR(iy, 0, 1e-9);
		set3(e, t * asp * 2, -t * 2, -2);   /* bottom-right */
		for (k = 0; k < 3; k++)
			p[k] = c.eye[k] + c.rot[0][k] * e[0] + c.rot[1][k] * e[1] + c.rot[2][k] * e[2];
		CHECK(rc_camera_project(&c, p, &ix, &iy, NULL) == 0);
		CHECK_NEAR(ix, 64, 1e-9);
		CHECK_NEAR(iy, 48, 1e-9);
		/* at projects to the image centre */
		CHECK(rc_camera_project(&c, c.at, &ix, &iy, NULL) == 0);
		CHECK_NEAR(ix, 32, 1e-9);
		CHECK_NEAR(iy, 24, 1e-9);
	}
	/* row 0 is the top: with up = +z, a point above `at` has a smaller image y,
	** and a point to the right (along view x up) a larger image x */
	{
		double p[3], ix, iy, d[3], right[3];
		set3(p, c.at[0], c.at[1], c.at[2] + 0.5);
		rc_camera_project(&c, p, &ix, &iy, NULL);
		CHECK(iy < 24);
		rc_camera_ray(&c, 32, 0.5, d);
		CHECK(d[2] > 0.05);
		set3(d, c.at[0] - c.eye[0], c.at[1] - c.eye[1], c.at[2] - c.eye[2]);
		cross(d, c.up, right);
		set3(p, c.at[0] + right[0] * 0.1, c.at[1] + right[1] * 0.1, c.at[2] + right[2] * 0.1);
		rc_camera_project(&c, p, &ix, &iy, NULL);
		CHECK(ix > 32);
		CHECK(fabs(c.focal - 24 / tan(20 * PI / 180)) < 1e-9);
	}
	/* bad cameras */
	CHECK(make_cam(&c, 0, 0, 0, 0, 0, 0, 0, 0, 1, 40, 64, 48, 0.1, 10) != 0);
	CHECK(make_cam(&c, 0, 0, 0, 0, 0, 1, 0, 0, 1, 40, 64, 48, 0.1, 10) != 0);
	CHECK(make_cam(&c, 0, 0, 0, 0, 1, 0, 0, 0, 1, 180, 64, 48, 0.1, 10) != 0);
	CHECK(make_cam(&c, 0, 0, 0, 0, 1, 0, 0, 0, 1, 40, 0, 48, 0.1, 10) != 0);
	CHECK(make_cam(&c, 0, 0, 0, 0, 1, 0, 0, 0, 1, 40, 64, 48, 1, 0.5) != 0);
	CHECK(make_cam(&c, 0, 0, 0, 0, 1, 0, 0, 0, 1, 40, 64, 48, 0.1, 0) == 0);
}

/* rc_camera_from_view converts Q16.16 exactly */
static void test_camera_from_view(void)
{
	pl_view v;
	rc_camera c;
	memset(&v, 0, sizeof v);
	v.eye = pl_vec3_make(PL_Q16(3), -PL_Q16(5) / 2, 65536 + 1);
	v.at = pl_vec3_make(0, 0, 32768);
	v.up = pl_vec3_make(0, 0, PL_Q16(1));
	v.fovy_deg = PL_Q16(35);
	v.width = 320;
	v.height = 240;
	v.znear = 6554;
	v.zfar = PL_Q16(100);
	CHECK(rc_camera_from_view(&c, &v) == 0);
	CHECK(c.eye[0] == 3 && c.eye[1] == -2.5 && c.eye[2] == 1 + 1 / 65536.0);
	CHECK(c.at[2] == 0.5 && c.fovy_deg == 35 && c.width == 320 && c.height == 240);
	CHECK(c.znear == 6554 / 65536.0 && c.zfar == 100);
	v.znear = v.zfar = 0;
	CHECK(rc_camera_from_view(&c, &v) == 0);
	CHECK(c.znear > 0 && c.znear < 1e-3 && c.zfar == 0);
}

/* ---- patches with closed-form intersections ---------------------------------- */

/* Plane patches: b[i][j] = P + a_i U + c_j V. With a = c = {0, 1/3, 2/3, 1} the
** patch is P + sU + tV exactly; with other increasing a, c it is the same
** parallelogram, parametrised non-uniformly. */
static void plane_patch_case(const double a[4], const double cc[4], int uniform)
{
	double P[3] = { -1, -0.8, 0.3 }, U[3] = { 2, 0.3, 0.1 }, V[3] = { 0.4, 1.7, -0.2 };
	double b[4][4][3], N[3], Ne[3];
	rc_scene sc;
	rc_camera cam;
	rc_image im;
	int i, j, k, x, y, nhit = 0, bad = 0, badst = 0, badn = 0, badw = 0;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			for (k = 0; k < 3; k++)
				b[i][j][k] = P[k] + a[i] * U[k] + cc[j] * V[k];
	cross(U, V, N);
	normalize(N);
	rc_scene_init(&sc);
	CHECK(rc_scene_add_patch(&sc, 7, &b[0][0][0]) == 0);
	CHECK(make_cam(&cam, 0.5, -4, 3, 0.2, 0.1, 0.2, 0, 0, 1, 28, 64, 48, 0.1, 0) == 0);
	CHECK(rc_render(&sc, &cam, &im) == 0);
	rc_camera_dir_to_eye(&cam, N, Ne);
	for (y = 0; y < 48; y++)
		for (x = 0; x < 64; x++) {
			const rc_hit *h = &im.px[y * 64 + x];
			double d[3], r[3], m[3][3], det, sol[3], pe[3];
			/* solve sU + tV - lambda d = O - P by Cramer's rule */
			rc_camera_ray(&cam, x + 0.5, y + 0.5, d);
			for (k = 0; k < 3; k++) {
				r[k] = cam.eye[k] - P[k];
				m[k][0] = U[k]; m[k][1] = V[k]; m[k][2] = -d[k];
			}
			det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
			    - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
			    + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
			for (k = 0; k < 3; k++) {
				double mm[3][3];
				int a2, c2;
				for (a2 = 0; a2 < 3; a2++)
					for (c2 = 0; c2 < 3; c2++)
						mm[a2][c2] = c2 == k ? r[a2] : m[a2][c2];
				sol[k] = (mm[0][0] * (mm[1][1] * mm[2][2] - mm[1][2] * mm[2][1])
				        - mm[0][1] * (mm[1][0] * mm[2][2] - mm[1][2] * mm[2][0])
				        + mm[0][2] * (mm[1][0] * mm[2][1] - mm[1][1] * mm[2][0])) / det;
			}
			if (sol[0] > 1e-7 && sol[0] < 1 - 1e-7 && sol[1] > 1e-7 && sol[1] < 1 - 1e-7) {
				double q[3];
				nhit++;
				if (h->id != 7) { bad++; continue; }
				if (fabs(h->dist - sol[2]) > 1e-9) badw++;
				rc_patch_eval(&b[0][0][0], h->s, h->t, q, NULL, NULL);
				for (k = 0; k < 3; k++)
					if (fabs(q[k] - h->p[k]) > 1e-9) badst++;
				if (uniform && (fabs(h->s - sol[0]) > 1e-9 || fabs(h->t - sol[1]) > 1e-9))
					badst++;
				if (fabs(fabs(dot(h->n, Ne)) - 1) > 1e-12) badn++;
				rc_camera_to_eye(&cam, h->p, pe);
				if (-dot(h->n, pe) < 0) badn++;
				if (fabs(h->w + pe[2]) > 1e-12) badw++;
			} else if (sol[0] < -1e-7 || sol[0] > 1 + 1e-7 || sol[1] < -1e-7
			           || sol[1] > 1 + 1e-7) {
				if (h->id != 0) bad++;
			}
		}
	CHECK_MSG(nhit > 500, "only %d pixels on the plane", nhit);
	CHECK_MSG(bad == 0, "%d pixels with the wrong id", bad);
	CHECK_MSG(badst == 0, "%d wrong (s, t)", badst);
	CHECK_MSG(badn == 0, "%d wrong normals", badn);
	CHECK_MSG(badw == 0, "%d wrong depths", badw);
	CHECK(im.fallback == 0);
	rc_image_free(&im);
	rc_scene_free(&sc);
}

static void test_plane_patch(void)
{
	static const double u[4] = { 0, 1.0 / 3, 2.0 / 3, 1 };
	static const double a[4] = { 0, 0.1, 0.7, 1 }, c[4] = { 0, 0.5, 0.6, 1 };
	plane_patch_case(u, u, 1);
	plane_patch_case(a, c, 0);
}

/* Roots of a x^2 + b x + c = 0 (real, ascending); returns how many. */
static int quad_roots(double a, double b, double c, double r[2])
{
	double disc, q;
	if (fabs(a) < 1e-300) {
		if (fabs(b) < 1e-300)
			return 0;
		r[0] = -c / b;
		return 1;
	}
	disc = b * b - 4 * a * c;
	if (disc < 0)
		return 0;
	q = -0.5 * (b + (b >= 0 ? sqrt(disc) : -sqrt(disc)));
	r[0] = q / a;
	r[1] = fabs(q) > 1e-300 ? c / q : r[0];
	if (r[0] > r[1]) {
		double t = r[0]; r[0] = r[1]; r[1] = t;
	}
	return 2;
}

/* A bilinear patch through four non-coplanar corners, degree-raised (a tensor
** product of linear functions has b[i][j] = Q(i/3, j/3)); the ray's two plane
** equations are bilinear in (s, t) and reduce to a quadratic in s. */
static void test_bilinear_patch(void)
{
	double C[2][2][3] = { { { -1, -1, 0 }, { -1, 1, 0.8 } }, { { 1, -1, 0.9 }, { 1.2, 1.1, -0.3 } } };
	double b[4][4][3];
	rc_scene sc;
	rc_camera cam;
	rc_image im;
	int i, j, k, x, y, nhit = 0, bad = 0, badv = 0, skipped = 0;
	double maxn = 0;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			for (k = 0; k < 3; k++) {
				double s = i / 3.0, t = j / 3.0;
				b[i][j][k] = (1 - s) * (1 - t) * C[0][0][k] + s * (1 - t) * C[1][0][k]
				           + (1 - s) * t * C[0][1][k] + s * t * C[1][1][k];
			}
	rc_scene_init(&sc);
	CHECK(rc_scene_add_patch(&sc, 1, &b[0][0][0]) == 0);
	CHECK(make_cam(&cam, 2.5, -3.5, 1.2, 0, 0, 0.2, 0, 0, 1, 22, 64, 48, 0.1, 0) == 0);
	CHECK(rc_render(&sc, &cam, &im) == 0);
	for (y = 0; y < 48; y++)
		for (x = 0; x < 64; x++) {
			const rc_hit *h = &im.px[y * 64 + x];
			double d[3], n1[3], n2[3], ax[3] = { 0, 0, 1 }, A[2], B[2], Cc[2], D[2];
			double roots[2], best = HUGE_VAL, bs = 0, bt = 0, bn[3] = { 0, 0, 0 };
			int nr, r, near_edge = 0;
			rc_camera_ray(&cam, x + 0.5, y + 0.5, d);
			cross(d, ax, n1);
			normalize(n1);
			cross(d, n1, n2);
			for (k = 0; k < 2; k++) {
				const double *nk = k ? n2 : n1;
				double e00[3], e10[3], e01[3], e11[3];
				int m;
				for (m = 0; m < 3; m++) {
					e00[m] = C[0][0][m] - cam.eye[m];
					e10[m] = C[1][0][m] - cam.eye[m];
					e01[m] = C[0][1][m] - cam.eye[m];
					e11[m] = C[1][1][m] - cam.eye[m];
				}
				/* n . (Q - o) = A + B s + C t + D s t */
				A[k] = dot(nk, e00);
				B[k] = dot(nk, e10) - A[k];
				Cc[k] = dot(nk, e01) - A[k];
				D[k] = dot(nk, e11) - dot(nk, e10) - dot(nk, e01) + A[k];
			}
			nr = quad_roots(B[1] * D[0] - D[1] * B[0],
			                A[1] * D[0] + B[1] * Cc[0] - Cc[1] * B[0] - D[1] * A[0],
			                A[1] * Cc[0] - Cc[1] * A[0], roots);
			for (r = 0; r < nr; r++) {
				double s = roots[r], t, den0 = Cc[0] + D[0] * s, den1 = Cc[1] + D[1] * s;
				double q[3], lam, qs[3], qt[3];
				t = fabs(den0) > fabs(den1) ? -(A[0] + B[0] * s) / den0 : -(A[1] + B[1] * s) / den1;
				if (s < -1e-6 || s > 1 + 1e-6 || t < -1e-6 || t > 1 + 1e-6)
					continue;
				if (s < 1e-6 || s > 1 - 1e-6 || t < 1e-6 || t > 1 - 1e-6)
					near_edge = 1;
				for (k = 0; k < 3; k++) {
					q[k] = (1 - s) * (1 - t) * C[0][0][k] + s * (1 - t) * C[1][0][k]
					     + (1 - s) * t * C[0][1][k] + s * t * C[1][1][k];
					qs[k] = (1 - t) * (C[1][0][k] - C[0][0][k]) + t * (C[1][1][k] - C[0][1][k]);
					qt[k] = (1 - s) * (C[0][1][k] - C[0][0][k]) + s * (C[1][1][k] - C[1][0][k]);
					q[k] -= cam.eye[k];
				}
				lam = dot(q, d);
				if (lam > 0 && lam < best) {
					best = lam; bs = s; bt = t;
					cross(qs, qt, bn);
				}
			}
			if (near_edge || (nr == 2 && fabs(roots[1] - roots[0]) < 1e-5)) {
				skipped++;
				continue;
			}
			if (best < HUGE_VAL) {
				double ne[3];
				nhit++;
				if (h->id != 1 || fabs(h->dist - best) > 1e-9 || fabs(h->s - bs) > 1e-9
				    || fabs(h->t - bt) > 1e-9) {
					if (badv < 5)
						printf("  bilinear px (%d,%d): id %u dist %.12g s %.12g t %.12g, "
						       "expected dist %.12g s %.12g t %.12g\n", x, y, (unsigned)h->id,
						       h->dist, h->s, h->t, best, bs, bt);
					badv++;
					continue;
				}
				rc_camera_dir_to_eye(&cam, bn, ne);
				if (dot(ne, h->n) < 0)
					for (k = 0; k < 3; k++) ne[k] = -ne[k];
				if (rc_angle_deg(ne, h->n) > maxn)
					maxn = rc_angle_deg(ne, h->n);
			} else if (h->id != 0)
				bad++;
		}
	printf("  bilinear: %d hits, %d near edges skipped, max normal error %.3g deg\n",
	       nhit, skipped, maxn);
	CHECK(nhit > 400);
	CHECK_MSG(bad == 0, "%d false hits", bad);
	CHECK_MSG(badv == 0, "%d wrong hits", badv);
	CHECK(maxn < 1e-6);
	rc_image_free(&im);
	rc_scene_free(&sc);
}

/* z = c (x^2 + sy y^2) over [-1, 1]^2: a paraboloid (sy = 1) or saddle (sy = -1),
** exact as a bicubic: x, y linear, z's Bernstein coefficients separate into
** X_i + sy Y_j. The ray gives a quadratic in lambda. Seen from the side, so both
** silhouettes and the rim show. */
#define QX0 (-1.0)
#define QA 2.0
#define QC 0.6

typedef struct quad_fig {
	int nhit, bad, badv, skipped;
	double maxn, maxd;
} quad_fig;

/* Checks the reference's hit h of the ray (o, d) against the closed form; `rel`
** is how close to grazing (relative root separation) or to the rim a ray may be
** and still be judged. */
static void quadric_check(const rc_camera *cam, double sy, const double d[3],
                          const rc_hit *h, double rel, quad_fig *f)
{
	const double *o = cam->eye;
	double roots[2], best = HUGE_VAL, bx = 0, by = 0;
	int nr, r, k, unsure = 0;
	nr = quad_roots(d[0] * d[0] + sy * d[1] * d[1],
	                2 * (o[0] * d[0] + sy * o[1] * d[1]) - d[2] / QC,
	                o[0] * o[0] + sy * o[1] * o[1] - o[2] / QC, roots);
	if (nr == 2 && fabs(roots[1] - roots[0]) < rel * (fabs(roots[0]) + 1))
		unsure = 1;   /* grazing: the silhouette */
	for (r = 0; r < nr; r++) {
		double l = roots[r], px = o[0] + l * d[0], py = o[1] + l * d[1];
		if (l <= 0 || px < -1 - rel || px > 1 + rel || py < -1 - rel || py > 1 + rel)
			continue;
		if (px < -1 + rel || px > 1 - rel || py < -1 + rel || py > 1 - rel)
			unsure = 1;
		if (px < -1 || px > 1 || py < -1 || py > 1)
			continue;
		if (l < best) {
			best = l; bx = px; by = py;
		}
	}
	if (unsure) {
		f->skipped++;
		return;
	}
	if (best < HUGE_VAL) {
		double g[3], ge[3];
		f->nhit++;
		if (h->id != 3 || fabs(h->dist - best) > 1e-9
		    || fabs(h->s - (bx - QX0) / QA) > 1e-9 || fabs(h->t - (by - QX0) / QA) > 1e-9) {
			if (f->badv < 5)
				printf("  quadric: id %u dist %.12g s %.12g t %.12g, expected dist %.12g "
				       "s %.12g t %.12g\n", (unsigned)h->id, h->dist, h->s, h->t, best,
				       (bx - QX0) / QA, (by - QX0) / QA);
			f->badv++;
			return;
		}
		if (fabs(h->dist - best) > f->maxd)
			f->maxd = fabs(h->dist - best);
		set3(g, 2 * QC * bx, 2 * QC * sy * by, -1);
		rc_camera_dir_to_eye(cam, g, ge);
		if (dot(ge, h->n) < 0)
			for (k = 0; k < 3; k++) ge[k] = -ge[k];
		if (rc_angle_deg(ge, h->n) > f->maxn)
			f->maxn = rc_angle_deg(ge, h->n);
	} else if (h->id != 0) {
		if (f->bad < 5)
			printf("  quadric: false hit dist %.12g s %.12g t %.12g\n", h->dist, h->s, h->t);
		f->bad++;
	}
}

static void quadric_case(double sy, double ex, double ey, double ez)
{
	double X[4], b[4][4][3];
	rc_scene sc;
	rc_camera cam;
	rc_image im;
	quad_fig f, g;
	int i, j, x, y;
	long fb = 0;
	{
		double p0 = QX0 * QX0, p1 = 2 * QX0 * QA, p2 = QA * QA;
		X[0] = p0;
		X[1] = p0 + p1 / 3;
		X[2] = p0 + 2 * p1 / 3 + p2 / 3;
		X[3] = p0 + p1 + p2;
	}
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			b[i][j][0] = QX0 + QA * i / 3.0;
			b[i][j][1] = QX0 + QA * j / 3.0;
			b[i][j][2] = QC * (X[i] + sy * X[j]);
		}
	rc_scene_init(&sc);
	CHECK(rc_scene_add_patch(&sc, 3, &b[0][0][0]) == 0);
	CHECK(make_cam(&cam, ex, ey, ez, 0, 0, 0.4, 0, 0, 1, 36, 80, 60, 0.1, 0) == 0);
	CHECK(rc_render(&sc, &cam, &im) == 0);
	memset(&f, 0, sizeof f);
	for (y = 0; y < 60; y++)
		for (x = 0; x < 80; x++) {
			double d[3];
			rc_camera_ray(&cam, x + 0.5, y + 0.5, d);
			quadric_check(&cam, sy, d, &im.px[y * 80 + x], 1e-6, &f);
		}
	/* random rays, judged much closer to the silhouettes and the rim */
	memset(&g, 0, sizeof g);
	for (i = 0; i < 20000; i++) {
		double d[3];
		rc_hit h;
		rc_camera_ray(&cam, urand() * 80, urand() * 60, d);
		rc_cast_ray(&sc, &cam, cam.eye, d, &h);
		fb += h.fallback;
		quadric_check(&cam, sy, d, &h, 1e-8, &g);
	}
	printf("  %s: pixels: %d hits, %d grazing/rim skipped, max depth error %.3g, max "
	       "normal error %.3g deg, fallback hits %ld; random rays: %d hits, %d skipped, "
	       "%d wrong, %d false, fallback %ld\n", sy > 0 ? "paraboloid" : "saddle",
	       f.nhit, f.skipped, f.maxd, f.maxn, im.fallback, g.nhit, g.skipped, g.badv,
	       g.bad, fb);
	CHECK(f.nhit > 800);
	CHECK_MSG(f.bad == 0 && g.bad == 0, "%d + %d false hits", f.bad, g.bad);
	CHECK_MSG(f.badv == 0 && g.badv == 0, "%d + %d wrong hits", f.badv, g.badv);
	CHECK(f.maxn < 1e-6 && g.maxn < 1e-6);
	rc_image_free(&im);
	rc_scene_free(&sc);
}

static void test_quadrics(void)
{
	quadric_case(1, 2.8, -2.0, 0.9);     /* into the bowl and past its side */
	quadric_case(1, 0.3, -3.5, 0.2);     /* low: the outside with a silhouette */
	quadric_case(-1, 2.5, -3.0, 2.0);
}

/* ---- polygons ---------------------------------------------------------------- */

static int in_tri(double px, double py, const double (*v)[3])
{
	int i;
	double sgn = 0;
	for (i = 0; i < 3; i++) {
		const double *a = v[i], *b = v[(i + 1) % 3];
		double cr = (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0]);
		if (fabs(cr) < 1e-9)
			return -1;  /* on an edge: unsure */
		if (sgn == 0)
			sgn = cr;
		else if ((cr > 0) != (sgn > 0))
			return 0;
	}
	return 1;
}

static void test_polygons(void)
{
	/* a square in z = 0 and a triangle in z = 1 in front of it, seen from +z */
	double sq[4][3] = { { -1, -1, 0 }, { 1, -1, 0 }, { 1, 1, 0 }, { -1, 1, 0 } };
	double tri[3][3] = { { -0.5, -0.5, 1 }, { 1.5, -0.5, 1 }, { -0.5, 1.5, 1 } };
	double trirev[3][3];
	int pass, x, y, k;
	for (k = 0; k < 3; k++) {
		trirev[0][k] = tri[2][k]; trirev[1][k] = tri[1][k]; trirev[2][k] = tri[0][k];
	}
	for (pass = 0; pass < 4; pass++) {
		rc_scene sc;
		rc_camera cam;
		rc_image im;
		int bad = 0, nsq = 0, ntri = 0;
		/* pass 0: plain; 1: reversed triangle winding; 2: near plane beyond the
		** triangle (w = 4 < 4.5); 3: far plane before the square (w = 5 > 4.8) */
		double zn = pass == 2 ? 4.5 : 0.1, zf = pass == 3 ? 4.8 : 0;
		rc_scene_init(&sc);
		CHECK(rc_scene_add_poly(&sc, 1, 4, &sq[0][0]) == 0);
		CHECK(rc_scene_add_poly(&sc, 2, 3, pass == 1 ? &trirev[0][0] : &tri[0][0]) == 0);
		CHECK(make_cam(&cam, 0.1, 0.05, 5, 0.1, 0.05, 0, 0, 1, 0, 30, 40, 30, zn, zf) == 0);
		CHECK(rc_render(&sc, &cam, &im) == 0);
		for (y = 0; y < 30; y++)
			for (x = 0; x < 40; x++) {
				const rc_hit *h = &im.px[y * 40 + x];
				double d[3], l0, l1, p0[2], p1[2];
				int in_sq, it;
				uint32_t want;
				double want_w;
				rc_camera_ray(&cam, x + 0.5, y + 0.5, d);
				l0 = -cam.eye[2] / d[2];          /* z = 0 */
				l1 = (1 - cam.eye[2]) / d[2];     /* z = 1 */
				p0[0] = cam.eye[0] + l0 * d[0]; p0[1] = cam.eye[1] + l0 * d[1];
				p1[0] = cam.eye[0] + l1 * d[0]; p1[1] = cam.eye[1] + l1 * d[1];
				if (fabs(fabs(p0[0]) - 1) < 1e-9 || fabs(fabs(p0[1]) - 1) < 1e-9)
					continue;
				in_sq = fabs(p0[0]) < 1 && fabs(p0[1]) < 1;
				it = in_tri(p1[0], p1[1], (const double (*)[3])tri);
				if (it < 0)
					continue;
				if (pass == 2 || pass == 3)
					it = pass == 3 ? it : 0;
				if (pass == 3)
					in_sq = 0;
				want = it ? 2 : in_sq ? 1 : 0;
				want_w = it ? 4 : 5;
				if (h->id != want) { bad++; continue; }
				if (want) {
					want == 2 ? ntri++ : nsq++;
					/* facing the viewer: eye-space normal +z */
					if (fabs(h->n[2] - 1) > 1e-12 || fabs(h->w - want_w) > 1e-12) bad++;
					if (h->s != 0 || h->t != 0 || h->kind != RC_POLY) bad++;
				}
			}
		CHECK_MSG(bad == 0, "pass %d: %d bad pixels", pass, bad);
		printf("  polygons pass %d: %d on the square, %d on the triangle\n", pass, nsq, ntri);
		CHECK(pass == 2 ? ntri == 0 && nsq > 100 : pass == 3 ? nsq == 0 && ntri > 100
		                 : ntri > 100 && nsq > 100);
		rc_image_free(&im);
		rc_scene_free(&sc);
	}
}

/* A tiny triangle around the point seen at pixel (px, py)'s sample: only that
** pixel sees it. Checks rows from the top, columns from the left. */
static void test_known_pixels(void)
{
	static const int pts[][2] = { { 0, 0 }, { 63, 47 }, { 63, 0 }, { 0, 47 }, { 10, 3 }, { 31, 24 } };
	rc_camera cam;
	unsigned i;
	CHECK(make_cam(&cam, 1, -6, 2, 0, 0, 0.5, 0, 0, 1, 40, 64, 48, 0.1, 0) == 0);
	for (i = 0; i < sizeof pts / sizeof pts[0]; i++) {
		rc_scene sc;
		rc_image im;
		double d[3], p[3], v[3][3], ex[3], ey[3];
		double r = 0.2 * 4 / cam.focal;    /* 0.2 px at distance 4 */
		int k, x, y, others = 0;
		rc_camera_ray(&cam, pts[i][0] + 0.5, pts[i][1] + 0.5, d);
		for (k = 0; k < 3; k++) {
			p[k] = cam.eye[k] + 4 * d[k];
			ex[k] = cam.rot[0][k];
			ey[k] = cam.rot[1][k];
		}
		for (k = 0; k < 3; k++) {
			v[0][k] = p[k] + r * ey[k];
			v[1][k] = p[k] - r * (0.87 * ex[k] + 0.5 * ey[k]);
			v[2][k] = p[k] + r * (0.87 * ex[k] - 0.5 * ey[k]);
		}
		rc_scene_init(&sc);
		rc_scene_add_poly(&sc, 5, 3, &v[0][0]);
		CHECK(rc_render(&sc, &cam, &im) == 0);
		for (y = 0; y < 48; y++)
			for (x = 0; x < 64; x++)
				if ((x == pts[i][0] && y == pts[i][1]) != (im.px[y * 64 + x].id == 5))
					others++;
		CHECK_MSG(others == 0, "point at pixel (%d,%d): %d pixels differ", pts[i][0],
		          pts[i][1], others);
		/* and the same point projects onto that pixel's sample */
		{
			double ix, iy;
			rc_camera_project(&cam, p, &ix, &iy, NULL);
			CHECK_NEAR(ix, pts[i][0] + 0.5, 1e-9);
			CHECK_NEAR(iy, pts[i][1] + 0.5, 1e-9);
		}
		rc_image_free(&im);
		rc_scene_free(&sc);
	}
}

/* ---- the teapot and brute force ------------------------------------------------ */

/* A .bpt reader for this test (the file port has its own). */
static int load_bpt(const char *path, rc_scene *sc, double scale)
{
	FILE *f = fopen(path, "r");
	int n, p, i, j;
	if (!f)
		return -1;
	if (fscanf(f, "%d", &n) != 1) { fclose(f); return -1; }
	for (p = 0; p < n; p++) {
		double b[4][4][3];
		int du, dv;
		if (fscanf(f, "%d %d", &du, &dv) != 2 || du != 3 || dv != 3) { fclose(f); return -1; }
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++) {
				if (fscanf(f, "%lf %lf %lf", &b[i][j][0], &b[i][j][1], &b[i][j][2]) != 3) {
					fclose(f);
					return -1;
				}
				b[i][j][0] *= scale; b[i][j][1] *= scale; b[i][j][2] *= scale;
			}
		if (rc_scene_add_patch(sc, (uint32_t)(p + 1), &b[0][0][0])) { fclose(f); return -1; }
	}
	fclose(f);
	return n;
}

static int load_teapot(rc_scene *sc)
{
	int n = load_bpt("tests/data/teapot.bpt", sc, 1);
	if (n < 0)
		n = load_bpt("../shared/data/teapot.bpt", sc, 1);
	return n;
}

/* de Casteljau, written independently of the reference's Bernstein sums */
static void decas(const double *b, double s, double t, double q[3])
{
	double row[4][3], tmp[4][3];
	int i, j, k, l;
	for (i = 0; i < 4; i++) {
		for (j = 0; j < 4; j++)
			for (k = 0; k < 3; k++)
				tmp[j][k] = b[(i * 4 + j) * 3 + k];
		for (l = 3; l > 0; l--)
			for (j = 0; j < l; j++)
				for (k = 0; k < 3; k++)
					tmp[j][k] = (1 - t) * tmp[j][k] + t * tmp[j + 1][k];
		for (k = 0; k < 3; k++)
			row[i][k] = tmp[0][k];
	}
	for (l = 3; l > 0; l--)
		for (j = 0; j < l; j++)
			for (k = 0; k < 3; k++)
				row[j][k] = (1 - s) * row[j][k] + s * row[j + 1][k];
	for (k = 0; k < 3; k++)
		q[k] = row[0][k];
}

typedef struct bf_px {
	uint32_t id;
	double lam, s, t, n[3];
} bf_px;

/* The brute force: every patch tessellated into n x n cells (two triangles
** each), every triangle ray cast (Moller-Trumbore) at the pixel samples inside
** its projected bounds; the nearest wins. Normal: the triangle's (eye space,
** towards the viewer), (s, t) interpolated. */
static void brute_render(const rc_scene *sc, const rc_camera *cam, int n, bf_px *out)
{
	int W = cam->width, H = cam->height, pi, i, j, k, x, y;
	double *g = (double *)malloc((size_t)(n + 1) * (size_t)(n + 1) * 5 * sizeof(double));
	double (*dirs)[3] = (double (*)[3])malloc((size_t)W * (size_t)H * sizeof *dirs);
	if (!g || !dirs) {
		free(g);
		free(dirs);
		return;
	}
	for (y = 0; y < H; y++)
		for (x = 0; x < W; x++) {
			out[y * W + x].id = 0;
			out[y * W + x].lam = HUGE_VAL;
			rc_camera_ray(cam, x + 0.5, y + 0.5, dirs[y * W + x]);
		}
	for (pi = 0; pi < sc->n; pi++) {
		const rc_prim *p = &sc->prim[pi];
		if (p->kind != RC_PATCH)
			continue;
		for (i = 0; i <= n; i++)
			for (j = 0; j <= n; j++) {
				double *q = g + (i * (n + 1) + j) * 5;
				decas(&p->v[0][0], (double)i / n, (double)j / n, q);
				rc_camera_project(cam, q, &q[3], &q[4], NULL);
			}
		for (i = 0; i < n; i++)
			for (j = 0; j < n; j++) {
				int tri;
				for (tri = 0; tri < 2; tri++) {
					/* corners (i, j), (i+1, j), (i+1, j+1) / (i, j), (i+1, j+1), (i, j+1) */
					int ci[3][2] = { { i, j }, { i + 1, j + 1 }, { 0, 0 } };
					const double *v[3];
					double x0 = HUGE_VAL, x1 = -HUGE_VAL, y0 = HUGE_VAL, y1 = -HUGE_VAL;
					double e1[3], e2[3], fn[3];
					int c;
					ci[2][0] = tri ? i : i + 1;
					ci[2][1] = tri ? j + 1 : j;
					for (c = 0; c < 3; c++) {
						v[c] = g + (ci[c][0] * (n + 1) + ci[c][1]) * 5;
						if (v[c][3] < x0) x0 = v[c][3];
						if (v[c][3] > x1) x1 = v[c][3];
						if (v[c][4] < y0) y0 = v[c][4];
						if (v[c][4] > y1) y1 = v[c][4];
					}
					for (k = 0; k < 3; k++) {
						e1[k] = v[1][k] - v[0][k];
						e2[k] = v[2][k] - v[0][k];
					}
					cross(e1, e2, fn);
					if (dot(fn, fn) < 1e-30)
						continue;
					for (y = (int)ceil(y0 - 0.5); y <= (int)floor(y1 - 0.5); y++) {
						if (y < 0 || y >= H)
							continue;
						for (x = (int)ceil(x0 - 0.5); x <= (int)floor(x1 - 0.5); x++) {
							double *d, pv[3], tv[3], qv[3], det, u, w, lam;
							bf_px *o;
							if (x < 0 || x >= W)
								continue;
							d = dirs[y * W + x];
							cross(d, e2, pv);
							det = dot(e1, pv);
							if (fabs(det) < 1e-300)
								continue;
							for (k = 0; k < 3; k++)
								tv[k] = cam->eye[k] - v[0][k];
							u = dot(tv, pv) / det;
							if (u < 0 || u > 1)
								continue;
							cross(tv, e1, qv);
							w = dot(d, qv) / det;
							if (w < 0 || u + w > 1)
								continue;
							lam = dot(e2, qv) / det;
							o = &out[y * W + x];
							if (lam <= 0 || lam >= o->lam)
								continue;
							o->lam = lam;
							o->id = p->id;
							o->s = ((1 - u - w) * ci[0][0] + u * ci[1][0] + w * ci[2][0]) / n;
							o->t = ((1 - u - w) * ci[0][1] + u * ci[1][1] + w * ci[2][1]) / n;
							rc_camera_dir_to_eye(cam, fn, o->n);
							normalize(o->n);
							if (dot(fn, d) > 0)
								for (k = 0; k < 3; k++) o->n[k] = -o->n[k];
						}
					}
				}
			}
	}
	free(g);
	free(dirs);
}

typedef struct cmp_fig {
	long away, away_obj, idbad, cover_bad;
	double maxdw, maxst, meann, maxn;
} cmp_fig;

static void compare_brute(const rc_scene *sc, const rc_camera *cam, int n, cmp_fig *f,
                          const char *name)
{
	int W = cam->width, H = cam->height, i;
	rc_image im;
	bf_px *bf = (bf_px *)malloc((size_t)W * (size_t)H * sizeof *bf);
	unsigned char *away = (unsigned char *)malloc((size_t)W * (size_t)H);
	double sumn = 0;
	long nn = 0;
	memset(f, 0, sizeof *f);
	CHECK(bf && away && rc_render(sc, cam, &im) == 0);
	if (!bf || !away) {
		free(bf);
		free(away);
		return;
	}
	brute_render(sc, cam, n, bf);
	rc_border_mask(&im, away);
	for (i = 0; i < W * H; i++) {
		const rc_hit *h = &im.px[i];
		if (!away[i])
			continue;
		f->away++;
		if (h->id)
			f->away_obj++;
		if ((h->id != 0) != (bf[i].id != 0))
			f->cover_bad++;
		if (h->id != bf[i].id) {
			if (f->idbad < 5)
				printf("  %s px (%d,%d): reference id %u dist %.9g, brute force id %u dist %.9g\n",
				       name, i % W, i / W, (unsigned)h->id, h->dist, (unsigned)bf[i].id, bf[i].lam);
			f->idbad++;
			continue;
		}
		if (!h->id)
			continue;
		if (fabs(h->dist - bf[i].lam) > f->maxdw) f->maxdw = fabs(h->dist - bf[i].lam);
		if (fabs(h->s - bf[i].s) > f->maxst) f->maxst = fabs(h->s - bf[i].s);
		if (fabs(h->t - bf[i].t) > f->maxst) f->maxst = fabs(h->t - bf[i].t);
		{
			double a = rc_angle_deg(h->n, bf[i].n);
			sumn += a;
			nn++;
			if (a > f->maxn) f->maxn = a;
		}
	}
	f->meann = nn ? sumn / nn : 0;
	printf("  %s vs brute force (%d x %d cells/patch) at %dx%d: %ld px away from borders "
	       "(%ld on surfaces), id mismatches %ld, coverage mismatches %ld, max |depth| %.3g, "
	       "max |s,t| %.3g, normal angle mean %.3g max %.3g deg, fallback hits %ld\n",
	       name, n, n, W, H, f->away, f->away_obj, f->idbad, f->cover_bad, f->maxdw, f->maxst,
	       f->meann, f->maxn, im.fallback);
	rc_image_free(&im);
	free(bf);
	free(away);
}

static void test_teapot_brute(void)
{
	rc_scene sc;
	rc_camera cam;
	cmp_fig f;
	rc_scene_init(&sc);
	if (load_teapot(&sc) != 32) {
		CHECK_MSG(0, "tests/data/teapot.bpt not readable (run from the repository root)");
		rc_scene_free(&sc);
		return;
	}
	/* the project's standard view, and one from below (the bottom's degenerate
	** patches) and one from above (the knob's) */
	CHECK(make_cam(&cam, 0, -8, 4, 0, 0, 1.2, 0, 0, 1, 35, 96, 72, 0.1, 0) == 0);
	compare_brute(&sc, &cam, 128, &f, "teapot");
	CHECK(f.away_obj > 1200);
	CHECK_MSG(f.idbad == 0, "%ld id mismatches", f.idbad);
	CHECK(f.maxdw < 5e-4 && f.maxst < 0.03 && f.meann < 0.3 && f.maxn < 2);
	CHECK(make_cam(&cam, 2, -3, -4, 0, 0, 0.5, 0, 0, 1, 40, 64, 48, 0.1, 0) == 0);
	compare_brute(&sc, &cam, 128, &f, "teapot from below");
	CHECK(f.away_obj > 800);
	CHECK_MSG(f.idbad == 0, "%ld id mismatches", f.idbad);
	CHECK(f.maxdw < 5e-4 && f.maxst < 0.03 && f.meann < 0.3 && f.maxn < 2);
	CHECK(make_cam(&cam, 0.3, -0.6, 7, 0, 0, 2.5, 0, 0, 1, 30, 64, 48, 0.1, 0) == 0);
	compare_brute(&sc, &cam, 128, &f, "teapot from above");
	CHECK(f.away_obj > 800);
	CHECK_MSG(f.idbad == 0, "%ld id mismatches", f.idbad);
	CHECK(f.maxdw < 5e-4 && f.maxst < 0.03 && f.meann < 0.3 && f.maxn < 2);
	rc_scene_free(&sc);
}

/* A sphere-like patch (a cube face's grid pushed onto the sphere, strongly curved)
** and a cone-like cap with a collapsed row, against the brute force. */
static void test_sphere_brute(void)
{
	double b[4][4][3], cap[4][4][3];
	rc_scene sc;
	rc_camera cam;
	cmp_fig f;
	int i, j, k;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			double p[3];
			set3(p, -1 + 2 * i / 3.0, -1 + 2 * j / 3.0, 1);
			normalize(p);
			for (k = 0; k < 3; k++)
				b[i][j][k] = 1.3 * p[k];
			/* a quarter cap around (2.2, 0, 0): row 0 the apex */
			{
				double r = i == 0 ? 0 : 0.25 * i, ang = j * PI / 6, h = i == 0 ? 0.9 : 0.9 - 0.28 * i;
				set3(cap[i][j], 2.2 + r * cos(ang), r * sin(ang), h);
			}
		}
	rc_scene_init(&sc);
	rc_scene_add_patch(&sc, 1, &b[0][0][0]);
	rc_scene_add_patch(&sc, 2, &cap[0][0][0]);
	CHECK(make_cam(&cam, 1.6, -4, 3.4, 1.0, 0, 0.6, 0, 0, 1, 24, 96, 72, 0.1, 0) == 0);
	compare_brute(&sc, &cam, 160, &f, "sphere+cap");
	CHECK(f.away_obj > 1000);
	CHECK_MSG(f.idbad == 0, "%ld id mismatches", f.idbad);
	CHECK(f.maxdw < 5e-4 && f.maxst < 0.02 && f.meann < 0.3 && f.maxn < 2);
	rc_scene_free(&sc);
}

/* rc_render's culling changes nothing: every pixel equals an uncalled rc_cast. */
static void test_render_equals_cast(void)
{
	rc_scene sc;
	rc_camera cam;
	rc_image im;
	int x, y, bad = 0;
	rc_scene_init(&sc);
	if (load_teapot(&sc) != 32) {
		CHECK_MSG(0, "tests/data/teapot.bpt not readable (run from the repository root)");
		rc_scene_free(&sc);
		return;
	}
	CHECK(make_cam(&cam, 0, -8, 4, 0, 0, 1.2, 0, 0, 1, 35, 48, 36, 0.1, 0) == 0);
	CHECK(rc_render(&sc, &cam, &im) == 0);
	for (y = 0; y < 36; y++)
		for (x = 0; x < 48; x++) {
			rc_hit h;
			const rc_hit *g = &im.px[y * 48 + x];
			rc_cast(&sc, &cam, x + 0.5, y + 0.5, &h);
			if (h.id != g->id || fabs(h.dist - g->dist) > 1e-12 || fabs(h.s - g->s) > 1e-9
			    || fabs(h.t - g->t) > 1e-9)
				bad++;
		}
	CHECK_MSG(bad == 0, "%d pixels differ", bad);
	rc_image_free(&im);
	rc_scene_free(&sc);
}

/* Properties: transposing a patch's net (s <-> t: collapsed rows become collapsed
** columns), reversing s, and reversing the primitive order change nothing but
** the parameters' names. */
static void test_reparametrise(void)
{
	rc_scene a, b;
	rc_camera cam;
	rc_image ia, ib;
	int p, i, j, k, mode, x, y;
	rc_scene_init(&a);
	if (load_teapot(&a) != 32) {
		CHECK(0);
		rc_scene_free(&a);
		return;
	}
	CHECK(make_cam(&cam, 3, -6, 5, 0, 0, 1.4, 0, 0, 1, 40, 64, 48, 0.1, 0) == 0);
	CHECK(rc_render(&a, &cam, &ia) == 0);
	for (mode = 0; mode < 3; mode++) {
		int bad = 0, n = 0;
		rc_scene_init(&b);
		for (p = 0; p < 32; p++) {
			int q = mode == 2 ? 31 - p : p;
			double net[4][4][3];
			for (i = 0; i < 4; i++)
				for (j = 0; j < 4; j++)
					for (k = 0; k < 3; k++)
						net[i][j][k] = mode == 0 ? a.prim[q].v[j * 4 + i][k] :
						               mode == 1 ? a.prim[q].v[(3 - i) * 4 + j][k] :
						               a.prim[q].v[i * 4 + j][k];
			rc_scene_add_patch(&b, a.prim[q].id, &net[0][0][0]);
		}
		CHECK(rc_render(&b, &cam, &ib) == 0);
		for (y = 0; y < 48; y++)
			for (x = 0; x < 64; x++) {
				const rc_hit *g = &ia.px[y * 64 + x], *h = &ib.px[y * 64 + x];
				double s = mode == 0 ? h->t : mode == 1 ? 1 - h->s : h->s;
				double t = mode == 0 ? h->s : h->t;
				if (!g->id && !h->id)
					continue;
				n++;
				/* a pixel on a seam may see either patch at the same depth */
				if (g->id != h->id) {
					if (fabs(g->dist - h->dist) > 1e-9)
						bad++;
					continue;
				}
				if (fabs(g->dist - h->dist) > 1e-9 || rc_angle_deg(g->n, h->n) > 1e-6
				    || (fabs(s - g->s) > 1e-7 && g->s > 1e-6)  /* s on a collapsed edge: any t */
				    || (fabs(t - g->t) > 1e-7 && g->s > 1e-6)) {
					if (bad < 3)
						printf("  mode %d px (%d,%d): dist %.12g / %.12g s,t %.9f,%.9f / %.9f,%.9f\n",
						       mode, x, y, g->dist, h->dist, g->s, g->t, s, t);
					bad++;
				}
			}
		CHECK_MSG(bad == 0, "mode %d: %d of %d pixels differ", mode, bad, n);
		/* rays ever closer to the knob's apex, now a collapsed column or last row */
		for (i = 0; i < 100; i++) {
			double r = pow(10, -2 - 12 * urand()), an = 2 * PI * urand(), o[3], d[3] = { 0, 0, -1 };
			rc_hit h;
			set3(o, r * cos(an), r * sin(an), 6);
			if (rc_cast_ray(&b, &cam, o, d, &h) != 1 || h.id < 21 || h.id > 24
			    || fabs(h.dist - 2.85) > 1e-4) {
				if (bad < 3)
					printf("  mode %d apex ray r %.3g: id %u dist %.12g\n", mode, r,
					       (unsigned)h.id, h.dist);
				bad++;
			}
		}
		CHECK_MSG(bad == 0, "mode %d: %d rays near the apex wrong", mode, bad);
		rc_image_free(&ib);
		rc_scene_free(&b);
	}
	rc_image_free(&ia);
	rc_scene_free(&a);
}

/* The teapot's degenerate patches (lid knob 20-23: rows 0 and 2 collapsed; bottom
** 28-31: row 0): normals along the collapsed edge are the limit, +-z there. */
static void test_degenerate_normals(void)
{
	rc_scene sc;
	rc_camera cam;
	int p, ti;
	rc_scene_init(&sc);
	if (load_teapot(&sc) != 32) {
		CHECK_MSG(0, "tests/data/teapot.bpt not readable (run from the repository root)");
		rc_scene_free(&sc);
		return;
	}
	for (p = 20; p < 32; p++) {
		if (p >= 24 && p < 28)
			continue;
		for (ti = 0; ti <= 4; ti++) {
			double t = ti / 4.0, n0[3], n1[3];
			CHECK(rc_patch_normal(&sc.prim[p].v[0][0], 0, t, n0) == 0);
			CHECK_NEAR(fabs(n0[2]), 1, 1e-9);
			CHECK(rc_patch_normal(&sc.prim[p].v[0][0], 1e-6, t, n1) == 0);
			CHECK(rc_angle_deg(n0, n1) < 1e-3);
		}
	}
	/* the corner of a patch with two collapsed edges meeting */
	{
		double b[4][4][3];
		int i, j;
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++)
				set3(b[i][j], i * j / 9.0, i * (3 - j) / 9.0 + 0.1 * i * i / 9.0,
				     0.2 * i * j / 9.0 * (i + j) / 6.0);
		{
			double n0[3], n1[3];
			CHECK(rc_patch_normal(&b[0][0][0], 0, 0, n0) == 0);
			CHECK(rc_patch_normal(&b[0][0][0], 1e-5, 1e-5, n1) == 0);
			CHECK_MSG(rc_angle_deg(n0, n1) < 0.1, "corner limit %g deg off", rc_angle_deg(n0, n1));
		}
	}
	/* straight down through the knob's apex and up through the bottom's centre */
	CHECK(make_cam(&cam, 0, 0, 6, 0, 0, 0, 0, 1, 0, 30, 32, 32, 0.1, 0) == 0);
	{
		double o[3] = { 0, 0, 6 }, d[3] = { 0, 0, -1 };
		rc_hit h;
		CHECK(rc_cast_ray(&sc, &cam, o, d, &h) == 1);
		CHECK(h.id >= 21 && h.id <= 24);
		CHECK_NEAR(h.dist, 6 - 3.15, 1e-9);
		CHECK_NEAR(h.s, 0, 1e-6);
		CHECK_NEAR(h.n[2], 1, 1e-9);     /* eye space: towards the viewer */
		o[2] = -3; d[2] = 1;
		CHECK(rc_cast_ray(&sc, &cam, o, d, &h) == 1);
		CHECK(h.id >= 29 && h.id <= 32);
		CHECK_NEAR(h.dist, 3, 1e-9);
		/* towards this ray's origin (below), which the camera sees as -z */
		CHECK_NEAR(h.n[2], -1, 1e-9);
	}
	/* and rays ever closer to the apex, 1e-3 down to 1e-14 off the axis */
	{
		int i, bad = 0;
		long fb = 0;
		for (i = 0; i < 400; i++) {
			double r = pow(10, -3 - 11 * urand()), a = 2 * PI * urand();
			double o[3], d[3] = { 0, 0, -1 };
			rc_hit h;
			set3(o, r * cos(a), r * sin(a), 6);
			if (i & 1) {
				o[2] = -3;
				d[2] = 1;
			}
			if (rc_cast_ray(&sc, &cam, o, d, &h) != 1
			    || !((i & 1) ? h.id >= 29 && h.id <= 32 : h.id >= 21 && h.id <= 24)
			    || fabs(h.dist - ((i & 1) ? 3 : 6 - 3.15)) > 1e-5
			    || fabs(h.n[2] - ((i & 1) ? -1 : 1)) > 1e-4) {
				if (bad < 5)
					printf("  near apex r %.3g: id %u dist %.12g n %.6f %.6f %.6f\n", r,
					       (unsigned)h.id, h.dist, h.n[0], h.n[1], h.n[2]);
				bad++;
			}
			fb += h.fallback;
		}
		CHECK_MSG(bad == 0, "%d rays near the apex wrong", bad);
		printf("  rays near the apices: 400, %d wrong, %ld accepted at the subdivision "
		       "limit\n", bad, fb);
	}
	rc_scene_free(&sc);
}

static void test_border_mask(void)
{
	rc_image im;
	unsigned char away[6 * 5];
	static const uint32_t ids[5][6] = {
		{ 1, 1, 1, 1, 0, 0 },
		{ 1, 1, 1, 1, 0, 0 },
		{ 1, 1, 1, 1, 0, 0 },
		{ 2, 2, 2, 1, 0, 0 },
		{ 2, 2, 2, 2, 0, 0 } };
	static const unsigned char want[5][6] = {
		{ 1, 1, 1, 0, 0, 1 },
		{ 1, 1, 1, 0, 0, 1 },
		{ 0, 0, 0, 0, 0, 1 },
		{ 0, 0, 0, 0, 0, 1 },
		{ 1, 1, 0, 0, 0, 1 } };
	int x, y, bad = 0;
	im.width = 6;
	im.height = 5;
	im.px = (rc_hit *)calloc(30, sizeof *im.px);
	CHECK(im.px != NULL);
	if (!im.px)
		return;
	for (y = 0; y < 5; y++)
		for (x = 0; x < 6; x++)
			im.px[y * 6 + x].id = ids[y][x];
	rc_border_mask(&im, away);
	for (y = 0; y < 5; y++)
		for (x = 0; x < 6; x++)
			if (away[y * 6 + x] != want[y][x])
				bad++;
	CHECK_EQ(bad, 0);
	rc_image_free(&im);
}

/* The reference from a core scene sees the Q16.16 geometry exactly, with the ids
** of scene.h (id_base + 1 + index over objects). */
static void test_from_pl(void)
{
	pl_patch pp[2];
	pl_patchset ps;
	pl_vec3 pos[4];
	uint32_t fs[2] = { 0, 4 }, vi[4] = { 0, 1, 2, 3 };
	pl_mesh m;
	pl_object ob[2];
	pl_scene s;
	rc_scene sc;
	int i, j;
	memset(&ps, 0, sizeof ps);
	memset(&m, 0, sizeof m);
	memset(&s, 0, sizeof s);
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			pp[0].b[i][j] = pl_vec3_make(i * 65536 + 1, j * 65536, 3 * i * j);
			pp[1].b[i][j] = pl_vec3_make(-i * 65536, j * 32768, -7);
		}
	ps.patch = pp;
	ps.n = 2;
	pos[0] = pl_vec3_make(0, 0, 0);
	pos[1] = pl_vec3_make(65536, 0, 0);
	pos[2] = pl_vec3_make(65536, 65536, 5);
	pos[3] = pl_vec3_make(0, 65536, -5);
	m.pos = pos;
	m.npos = 4;
	m.face_start = fs;
	m.vidx = vi;
	m.nface = 1;
	memset(ob, 0, sizeof ob);
	ob[0].mesh = &m;
	ob[0].id_base = 0;
	ob[1].patches = &ps;
	ob[1].id_base = 1;
	s.obj = ob;
	s.nobj = 2;
	rc_scene_init(&sc);
	CHECK(rc_scene_from_pl(&sc, &s) == 0);
	CHECK_EQ(sc.n, 3);
	if (sc.n == 3) {
		CHECK(sc.prim[0].id == 1 && sc.prim[0].kind == RC_POLY && sc.prim[0].nv == 4);
		CHECK(sc.prim[1].id == 2 && sc.prim[1].kind == RC_PATCH);
		CHECK(sc.prim[2].id == 3 && sc.prim[2].kind == RC_PATCH);
		CHECK(sc.prim[0].v[2][2] == 5 / 65536.0 && sc.prim[0].v[3][2] == -5 / 65536.0);
		CHECK(sc.prim[1].v[2 * 4 + 3][0] == 2 + 1 / 65536.0);
		CHECK(sc.prim[1].v[2 * 4 + 3][2] == 18 / 65536.0);
		CHECK(sc.prim[2].v[1 * 4 + 3][1] == 1.5 && sc.prim[2].v[5][2] == -7 / 65536.0);
	}
	rc_scene_free(&sc);
}

int main(void)
{
	RUN(test_camera_contract);
	RUN(test_camera_from_view);
	RUN(test_plane_patch);
	RUN(test_bilinear_patch);
	RUN(test_quadrics);
	RUN(test_polygons);
	RUN(test_known_pixels);
	RUN(test_border_mask);
	RUN(test_from_pl);
	RUN(test_degenerate_normals);
	RUN(test_render_equals_cast);
	RUN(test_reparametrise);
	RUN(test_sphere_brute);
	RUN(test_teapot_brute);
	return pl_test_report();
}
