/* The double-precision reference ray caster (see raycast.h for the contract).
** Self-contained: it reads the core's scene and view structs but calls nothing
** of the core, so it links (and tests itself) before the core exists.
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "common/raycast.h"

#define RC_PI 3.14159265358979323846

/* Subdivision: Newton is tried on pieces at most RC_LEAF wide in both
** parameters whose projection is one-to-one (the cone test below); other pieces
** are split further, down to RC_MINW. */
#define RC_LEAF (1.0 / 32)
#define RC_MINW (1.0 / 4194304)     /* 2^-22 */
#define RC_NEWTON_ITERS 40

static double dot3(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double r[3])
{
	double x = a[1] * b[2] - a[2] * b[1];
	double y = a[2] * b[0] - a[0] * b[2];
	double z = a[0] * b[1] - a[1] * b[0];
	r[0] = x; r[1] = y; r[2] = z;
}

static void sub3(const double a[3], const double b[3], double r[3])
{
	r[0] = a[0] - b[0]; r[1] = a[1] - b[1]; r[2] = a[2] - b[2];
}

static double len3(const double a[3])
{
	return sqrt(dot3(a, a));
}

static int unit3(double a[3])
{
	double l = len3(a);
	if (!(l > 0) || !isfinite(l))
		return -1;
	a[0] /= l; a[1] /= l; a[2] /= l;
	return 0;
}

double rc_angle_deg(const double a[3], const double b[3])
{
	double c[3], la = len3(a), lb = len3(b);
	if (!(la > 0) || !(lb > 0))
		return 0;
	cross3(a, b, c);
	/* atan2 of |a x b| and a . b: accurate for small angles too */
	return atan2(len3(c), dot3(a, b)) * 180.0 / RC_PI;
}

/* ---- camera ---------------------------------------------------------------- */

int rc_camera_init(rc_camera *c, const double eye[3], const double at[3],
                   const double up[3], double fovy_deg, int width, int height,
                   double znear, double zfar)
{
	double f[3], s[3], u[3];
	int k;
	memset(c, 0, sizeof *c);
	for (k = 0; k < 3; k++) {
		c->eye[k] = eye[k]; c->at[k] = at[k]; c->up[k] = up[k];
	}
	c->fovy_deg = fovy_deg;
	c->width = width;
	c->height = height;
	c->znear = znear;
	c->zfar = zfar;
	if (width < 1 || height < 1 || !(fovy_deg > 0 && fovy_deg < 180))
		return -1;
	if (!(znear >= 0) || (zfar != 0 && !(zfar > znear)))
		return -1;
	/* gluLookAt: f = at - eye, s = f x up, u = s x f; rows s, u, -f */
	sub3(at, eye, f);
	if (unit3(f))
		return -1;
	cross3(f, up, s);
	if (len3(s) <= 1e-12 * len3(up) || unit3(s))
		return -1;
	cross3(s, f, u);
	for (k = 0; k < 3; k++) {
		c->rot[0][k] = s[k];
		c->rot[1][k] = u[k];
		c->rot[2][k] = -f[k];
	}
	c->focal = height / 2.0 / tan(fovy_deg * RC_PI / 360.0);
	return 0;
}

int rc_camera_from_view(rc_camera *c, const pl_view *v)
{
	double eye[3], at[3], up[3], zn, zf;
	eye[0] = v->eye.x / 65536.0; eye[1] = v->eye.y / 65536.0; eye[2] = v->eye.z / 65536.0;
	at[0] = v->at.x / 65536.0; at[1] = v->at.y / 65536.0; at[2] = v->at.z / 65536.0;
	up[0] = v->up.x / 65536.0; up[1] = v->up.y / 65536.0; up[2] = v->up.z / 65536.0;
	zn = v->znear / 65536.0;
	zf = v->zfar / 65536.0;
	if (zn <= 0)
		zn = 1e-6;
	return rc_camera_init(c, eye, at, up, v->fovy_deg / 65536.0, (int)v->width,
	                      (int)v->height, zn, zf);
}

void rc_camera_dir_to_eye(const rc_camera *c, const double d[3], double e[3])
{
	double x = dot3(c->rot[0], d), y = dot3(c->rot[1], d), z = dot3(c->rot[2], d);
	e[0] = x; e[1] = y; e[2] = z;
}

void rc_camera_to_eye(const rc_camera *c, const double p[3], double e[3])
{
	double d[3];
	sub3(p, c->eye, d);
	rc_camera_dir_to_eye(c, d, e);
}

int rc_camera_project(const rc_camera *c, const double p[3], double *ix, double *iy,
                      double *w)
{
	double e[3];
	rc_camera_to_eye(c, p, e);
	if (w)
		*w = -e[2];
	if (!(-e[2] > 0))
		return -1;
	/* x_ndc = (f / aspect) x_e / w, window x = (x_ndc + 1) W / 2: the same as
	** W / 2 + focal * x_e / w; image y = H - window y. */
	if (ix)
		*ix = c->width / 2.0 + c->focal * e[0] / -e[2];
	if (iy)
		*iy = c->height / 2.0 - c->focal * e[1] / -e[2];
	return 0;
}

void rc_camera_ray(const rc_camera *c, double ix, double iy, double d[3])
{
	double ex = (ix - c->width / 2.0) / c->focal;
	double ey = (c->height / 2.0 - iy) / c->focal;
	int k;
	for (k = 0; k < 3; k++)
		d[k] = c->rot[0][k] * ex + c->rot[1][k] * ey - c->rot[2][k];
	unit3(d);
}

double rc_window_depth(double n, double f, double w)
{
	/* z_ndc = (f + n) / (f - n) - 2 f n / ((f - n) w) */
	double zndc = (f + n) / (f - n) - 2.0 * f * n / ((f - n) * w);
	return (zndc + 1.0) / 2.0;
}

double rc_window_depth_to_w(double n, double f, double z)
{
	double zndc = 2.0 * z - 1.0;
	return 2.0 * f * n / ((f + n) - zndc * (f - n));
}

/* ---- scene ----------------------------------------------------------------- */

void rc_scene_init(rc_scene *s)
{
	s->prim = NULL;
	s->n = s->cap = 0;
}

void rc_scene_free(rc_scene *s)
{
	int i;
	for (i = 0; i < s->n; i++)
		free(s->prim[i].v);
	free(s->prim);
	rc_scene_init(s);
}

static rc_prim *new_prim(rc_scene *s, uint32_t id, int kind, int nv)
{
	rc_prim *p;
	if (nv < 3)
		return NULL;
	if (s->n == s->cap) {
		int cap = s->cap ? 2 * s->cap : 64;
		rc_prim *np = (rc_prim *)realloc(s->prim, (size_t)cap * sizeof *np);
		if (!np)
			return NULL;
		s->prim = np;
		s->cap = cap;
	}
	p = &s->prim[s->n];
	memset(p, 0, sizeof *p);
	p->v = (double (*)[3])calloc((size_t)nv, sizeof *p->v);
	if (!p->v)
		return NULL;
	p->id = id;
	p->kind = kind;
	p->nv = nv;
	s->n++;
	return p;
}

static void prim_bounds(rc_prim *p)
{
	int i, k;
	double d[3];
	for (k = 0; k < 3; k++)
		p->lo[k] = p->hi[k] = p->v[0][k];
	for (i = 1; i < p->nv; i++)
		for (k = 0; k < 3; k++) {
			if (p->v[i][k] < p->lo[k]) p->lo[k] = p->v[i][k];
			if (p->v[i][k] > p->hi[k]) p->hi[k] = p->v[i][k];
		}
	sub3(p->hi, p->lo, d);
	p->size = len3(d);
	if (!(p->size > 0))
		p->size = 1e-300;
}

int rc_scene_add_patch(rc_scene *s, uint32_t id, const double *b)
{
	rc_prim *p = new_prim(s, id, RC_PATCH, 16);
	int i, k;
	if (!p)
		return -1;
	for (i = 0; i < 16; i++)
		for (k = 0; k < 3; k++)
			p->v[i][k] = b[i * 3 + k];
	prim_bounds(p);
	return 0;
}

int rc_scene_add_poly(rc_scene *s, uint32_t id, int n, const double *v)
{
	rc_prim *p = new_prim(s, id, RC_POLY, n);
	int i, k;
	if (!p)
		return -1;
	for (i = 0; i < n; i++)
		for (k = 0; k < 3; k++)
			p->v[i][k] = v[i * 3 + k];
	/* Newell's normal: robust for any (near-)planar polygon */
	for (i = 0; i < n; i++) {
		const double *a = p->v[i], *b = p->v[(i + 1) % n];
		p->fn[0] += (a[1] - b[1]) * (a[2] + b[2]);
		p->fn[1] += (a[2] - b[2]) * (a[0] + b[0]);
		p->fn[2] += (a[0] - b[0]) * (a[1] + b[1]);
	}
	if (unit3(p->fn))
		p->fn[0] = p->fn[1] = p->fn[2] = 0;
	prim_bounds(p);
	return 0;
}

int rc_scene_from_pl(rc_scene *s, const pl_scene *ps)
{
	uint32_t o, i, k;
	for (o = 0; o < ps->nobj; o++) {
		const pl_object *ob = &ps->obj[o];
		if (ob->patches) {
			const pl_patchset *pp = ob->patches;
			for (i = 0; i < pp->n; i++) {
				double b[4][4][3];
				int a, c;
				for (a = 0; a < 4; a++)
					for (c = 0; c < 4; c++) {
						pl_vec3 q = pp->patch[i].b[a][c];
						b[a][c][0] = q.x / 65536.0;
						b[a][c][1] = q.y / 65536.0;
						b[a][c][2] = q.z / 65536.0;
					}
				if (rc_scene_add_patch(s, ob->id_base + 1 + i, &b[0][0][0]))
					return -1;
			}
		} else if (ob->mesh) {
			const pl_mesh *m = ob->mesh;
			for (i = 0; i < m->nface; i++) {
				uint32_t f0 = m->face_start[i], f1 = m->face_start[i + 1];
				double *v;
				int r;
				if (f1 < f0 + 3)
					return -1;
				v = (double *)malloc((size_t)(f1 - f0) * 3 * sizeof *v);
				if (!v)
					return -1;
				for (k = f0; k < f1; k++) {
					uint32_t vi = m->vidx[k];
					if (vi >= m->npos) {
						free(v);
						return -1;
					}
					v[(k - f0) * 3 + 0] = m->pos[vi].x / 65536.0;
					v[(k - f0) * 3 + 1] = m->pos[vi].y / 65536.0;
					v[(k - f0) * 3 + 2] = m->pos[vi].z / 65536.0;
				}
				r = rc_scene_add_poly(s, ob->id_base + 1 + i, (int)(f1 - f0), v);
				free(v);
				if (r)
					return -1;
			}
		}
	}
	return 0;
}

/* ---- patch evaluation ------------------------------------------------------ */

/* Control point b[i][j], coordinate k, of a flat 48-double net. */
static double CP(const double *b, int i, int j, int k)
{
	return b[(i * 4 + j) * 3 + k];
}

static void bern3(double s, double B[4])
{
	double r = 1 - s;
	B[0] = r * r * r;
	B[1] = 3 * s * r * r;
	B[2] = 3 * s * s * r;
	B[3] = s * s * s;
}

static void bern2(double s, double B[3])
{
	double r = 1 - s;
	B[0] = r * r;
	B[1] = 2 * s * r;
	B[2] = s * s;
}

void rc_patch_eval(const double *bf, double s, double t, double q[3], double qs[3],
                   double qt[3])
{
	double Bs[4], Bt[4], Ds[3], Dt[3];
	int i, j, k;
	bern3(s, Bs);
	bern3(t, Bt);
	bern2(s, Ds);
	bern2(t, Dt);
	for (k = 0; k < 3; k++) {
		double a = 0, as = 0, at = 0;
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++) {
				double v = CP(bf, i, j, k);
				a += Bs[i] * Bt[j] * v;
				if (i < 3)
					as += Ds[i] * Bt[j] * (CP(bf, i + 1, j, k) - v);
				if (j < 3)
					at += Bs[i] * Dt[j] * (CP(bf, i, j + 1, k) - v);
			}
		if (q) q[k] = a;
		if (qs) qs[k] = 3 * as;
		if (qt) qt[k] = 3 * at;
	}
}

/* d2Q / ds dt from second differences. */
static void patch_twist(const double *bf, double s, double t, double qst[3])
{
	double Ds[3], Dt[3];
	int i, j, k;
	bern2(s, Ds);
	bern2(t, Dt);
	for (k = 0; k < 3; k++) {
		double a = 0;
		for (i = 0; i < 3; i++)
			for (j = 0; j < 3; j++)
				a += Ds[i] * Dt[j] * (CP(bf, i + 1, j + 1, k) - CP(bf, i + 1, j, k)
				                      - CP(bf, i, j + 1, k) + CP(bf, i, j, k));
		qst[k] = 9 * a;
	}
}

/* The cross product counts as vanished below this fraction of |Qs|^2 + |Qt|^2. */
#define RC_DEGEN 1e-10

int rc_patch_normal(const double *b, double s, double t, double n[3])
{
	double qs[3], qt[3], qst[3], a[3], c[3], ref;
	static const double nudge[] = { 1e-7, 1e-5, 1e-3, 1e-1 };
	unsigned k;
	rc_patch_eval(b, s, t, NULL, qs, qt);
	cross3(qs, qt, n);
	ref = dot3(qs, qs) + dot3(qt, qt);
	if (len3(n) > RC_DEGEN * ref && !unit3(n))
		return 0;
	/* A collapsed edge: Qt = 0 along s = const gives Qt ~ ds Qst there, so the
	** normal tends to Qs x Qst; Qs = 0 along t = const gives Qst x Qt. One of the
	** two terms is zero, the sum is the limit with the orientation of Qs x Qt. */
	patch_twist(b, s, t, qst);
	cross3(qs, qst, a);
	cross3(qst, qt, c);
	n[0] = a[0] + c[0]; n[1] = a[1] + c[1]; n[2] = a[2] + c[2];
	ref += dot3(qst, qst);
	if (len3(n) > RC_DEGEN * ref && !unit3(n))
		return 0;
	/* a collapsed corner or worse: the normal a little way towards the centre */
	for (k = 0; k < sizeof nudge / sizeof nudge[0]; k++) {
		double s2 = s + (0.5 - s) * nudge[k], t2 = t + (0.5 - t) * nudge[k];
		rc_patch_eval(b, s2, t2, NULL, qs, qt);
		cross3(qs, qt, n);
		ref = dot3(qs, qs) + dot3(qt, qt);
		if (len3(n) > RC_DEGEN * ref && !unit3(n))
			return 0;
	}
	n[0] = n[1] = n[2] = 0;
	return -1;
}

/* ---- ray casting ------------------------------------------------------------ */

typedef struct rc_ray {
	double o[3], d[3];      /* origin, unit direction */
	double n1[3], n2[3];    /* orthonormal, both orthogonal to d */
	double lnear, lfar;     /* accepted ray parameters (near / far planes) */
} rc_ray;

typedef struct rc_best {
	double lambda;          /* nearest accepted so far (lfar or +inf at start) */
	int prim;
	double s, t;
	int fallback;
} rc_best;

static void ray_setup(rc_ray *r, const rc_camera *c, const double o[3], const double d[3])
{
	double a[3] = { 0, 0, 0 }, cw;
	int k, m = 0;
	for (k = 0; k < 3; k++) {
		r->o[k] = o[k];
		r->d[k] = d[k];
	}
	unit3(r->d);
	for (k = 1; k < 3; k++)
		if (fabs(r->d[k]) < fabs(r->d[m]))
			m = k;
	a[m] = 1;
	cross3(r->d, a, r->n1);
	unit3(r->n1);
	cross3(r->d, r->n1, r->n2);
	unit3(r->n2);
	/* w = -z_e = lambda * cw + w(o) */
	{
		double e[3];
		rc_camera_to_eye(c, o, e);
		cw = -dot3(c->rot[2], r->d);
		if (cw > 1e-300) {
			r->lnear = (c->znear - -e[2]) / cw;
			r->lfar = c->zfar > 0 ? (c->zfar - -e[2]) / cw : HUGE_VAL;
		} else {
			/* parallel to the image plane or looking backwards: no clip bound */
			r->lnear = 0;
			r->lfar = HUGE_VAL;
		}
		if (r->lnear < 0)
			r->lnear = 0;
	}
}

/* Newton on f(s, t) = (n1 . (Q - o), n2 . (Q - o)) = 0 from (*s, *t). Returns 1
** when converged (residual below tol), with the root in *s, *t. */
static int newton(const rc_prim *p, const rc_ray *r, double *ps, double *pt, double tol)
{
	double s = *ps, t = *pt, q[3], qs[3], qt[3], e[3];
	int it;
	for (it = 0; it < RC_NEWTON_ITERS; it++) {
		double f1, f2, a, b, c, d, det, ds, dt;
		rc_patch_eval(&p->v[0][0], s, t, q, qs, qt);
		sub3(q, r->o, e);
		f1 = dot3(r->n1, e);
		f2 = dot3(r->n2, e);
		a = dot3(r->n1, qs); b = dot3(r->n1, qt);
		c = dot3(r->n2, qs); d = dot3(r->n2, qt);
		det = a * d - b * c;
		if (!(fabs(det) > 0))
			return 0;
		ds = (d * f1 - b * f2) / det;
		dt = (a * f2 - c * f1) / det;
		if (!isfinite(ds) || !isfinite(dt))
			return 0;
		s -= ds;
		t -= dt;
		if (s < -0.5 || s > 1.5 || t < -0.5 || t > 1.5)
			return 0;
		if (fabs(ds) + fabs(dt) < 1e-14)
			break;
	}
	{
		double f1, f2;
		rc_patch_eval(&p->v[0][0], s, t, q, NULL, NULL);
		sub3(q, r->o, e);
		f1 = dot3(r->n1, e);
		f2 = dot3(r->n2, e);
		if (!(sqrt(f1 * f1 + f2 * f2) <= tol))
			return 0;
	}
	*ps = s;
	*pt = t;
	return 1;
}

/* Tries to accept the root (s, t) of prim p: inside [0, 1]^2 (tiny slack,
** clamped), in front of the near plane, nearer than the best so far. */
static void offer(const rc_prim *p, int pi, const rc_ray *r, double s, double t,
                  int fallback, rc_best *best)
{
	double q[3], e[3], lam;
	const double slack = 1e-9;
	if (s < -slack || s > 1 + slack || t < -slack || t > 1 + slack)
		return;
	s = s < 0 ? 0 : s > 1 ? 1 : s;
	t = t < 0 ? 0 : t > 1 ? 1 : t;
	rc_patch_eval(&p->v[0][0], s, t, q, NULL, NULL);
	sub3(q, r->o, e);
	lam = dot3(r->d, e);
	if (!(lam >= r->lnear) || !(lam <= r->lfar) || !(lam < best->lambda))
		return;
	best->lambda = lam;
	best->prim = pi;
	best->s = s;
	best->t = t;
	best->fallback = fallback;
}

/* De Casteljau halving of the 4x4 net c (3 values per point) along s (dir 0:
** index i) or t (dir 1: index j). */
static void split_half(const double c[16][3], int dir, double lo[16][3], double hi[16][3])
{
	int a, k, i;
	for (a = 0; a < 4; a++) {
		int idx[4];
		for (i = 0; i < 4; i++)
			idx[i] = dir == 0 ? i * 4 + a : a * 4 + i;
		for (k = 0; k < 3; k++) {
			double p0 = c[idx[0]][k], p1 = c[idx[1]][k], p2 = c[idx[2]][k], p3 = c[idx[3]][k];
			double p01 = 0.5 * (p0 + p1), p12 = 0.5 * (p1 + p2), p23 = 0.5 * (p2 + p3);
			double p012 = 0.5 * (p01 + p12), p123 = 0.5 * (p12 + p23);
			double m = 0.5 * (p012 + p123);
			lo[idx[0]][k] = p0; lo[idx[1]][k] = p01; lo[idx[2]][k] = p012; lo[idx[3]][k] = m;
			hi[idx[0]][k] = m; hi[idx[1]][k] = p123; hi[idx[2]][k] = p23; hi[idx[3]][k] = p3;
		}
	}
}

typedef struct rc_pctx {
	const rc_prim *p;
	int pi;
	const rc_ray *r;
	rc_best *best;
	double eps;             /* slack of the hull tests (rounding of the nets) */
	double tol;             /* Newton residual tolerance */
} rc_pctx;

/* Whether the projected piece (u, v of the net c) is one-to-one, so that it
** meets the ray at most once: every s-difference of the net crosses every
** t-difference with the same strict sign. Then the Jacobian's columns are
** convex combinations from two separated cones, and for any two points of the
** piece Q(p1) - Q(p2) = Qs' ds + Qt' dt with Qs', Qt' averages from those cones,
** which is zero only for ds = dt = 0 (Toth 1985). Without the test, a leaf
** holding the ray's entry and exit near a silhouette gave whichever root
** Newton found first. */
static int one_to_one(const double c[16][3])
{
	double ds[12][2], dt[12][2];
	int i, j, n = 0, pos = 0, neg = 0;
	for (i = 0; i < 3; i++)
		for (j = 0; j < 4; j++, n++) {
			ds[n][0] = c[(i + 1) * 4 + j][0] - c[i * 4 + j][0];
			ds[n][1] = c[(i + 1) * 4 + j][1] - c[i * 4 + j][1];
			dt[n][0] = c[j * 4 + i + 1][0] - c[j * 4 + i][0];
			dt[n][1] = c[j * 4 + i + 1][1] - c[j * 4 + i][1];
		}
	for (i = 0; i < 12; i++)
		for (j = 0; j < 12; j++) {
			double cr = ds[i][0] * dt[j][1] - ds[i][1] * dt[j][0];
			if (cr > 0)
				pos++;
			else if (cr < 0)
				neg++;
			else
				return 0;
		}
	return pos == 144 || neg == 144;
}

/* Whether side `k` (0 or 3) of the net is one point: the row i = k (dir 0, an
** s-side) or the column j = k (dir 1). Exact: halving equal values keeps them
** equal. */
static int collapsed(const double c[16][3], int dir, int k)
{
	int a;
	for (a = 1; a < 4; a++) {
		int i0 = dir == 0 ? k * 4 : k, ia = dir == 0 ? k * 4 + a : a * 4 + k;
		if (c[ia][0] != c[i0][0] || c[ia][1] != c[i0][1])
			return 0;
	}
	return 1;
}

/* More separating axes than u and v: the piece's own mean s and t directions
** and their normals. Thin pieces (near a collapsed edge every piece is a thin
** wedge) have loose axis-aligned bounds, and at the subdivision limit such
** pieces would otherwise pass the test by the thousand. */
static int separated(const double c[16][3], double eps)
{
	double ax[4][2];
	int a, i;
	ax[0][0] = c[12][0] - c[0][0] + c[15][0] - c[3][0];
	ax[0][1] = c[12][1] - c[0][1] + c[15][1] - c[3][1];
	ax[1][0] = c[3][0] - c[0][0] + c[15][0] - c[12][0];
	ax[1][1] = c[3][1] - c[0][1] + c[15][1] - c[12][1];
	ax[2][0] = -ax[0][1]; ax[2][1] = ax[0][0];
	ax[3][0] = -ax[1][1]; ax[3][1] = ax[1][0];
	for (a = 0; a < 4; a++) {
		double l = sqrt(ax[a][0] * ax[a][0] + ax[a][1] * ax[a][1]), lo, hi;
		if (!(l > 0))
			continue;
		lo = hi = (ax[a][0] * c[0][0] + ax[a][1] * c[0][1]) / l;
		for (i = 1; i < 16; i++) {
			double p = (ax[a][0] * c[i][0] + ax[a][1] * c[i][1]) / l;
			if (p < lo) lo = p;
			if (p > hi) hi = p;
		}
		if (lo > eps || hi < -eps)
			return 1;
	}
	return 0;
}

/* c: the piece [s0, s1] x [t0, t1] as (u, v, lambda) per control point, where
** u = n1 . (b - o), v = n2 . (b - o), lambda = d . (b - o). */
static void patch_piece(rc_pctx *x, const double c[16][3], double s0, double s1,
                        double t0, double t1)
{
	double lo[3], hi[3], ws = s1 - s0, wt = t1 - t0, wmax;
	double a[16][3], b[16][3];
	int i, k, cs, ct, dir;
	for (k = 0; k < 3; k++)
		lo[k] = hi[k] = c[0][k];
	for (i = 1; i < 16; i++)
		for (k = 0; k < 3; k++) {
			if (c[i][k] < lo[k]) lo[k] = c[i][k];
			if (c[i][k] > hi[k]) hi[k] = c[i][k];
		}
	/* the convex hull holds the piece: the ray (u = v = 0) must pass through its
	** bounds, between the near plane and the best hit so far */
	if (lo[0] > x->eps || hi[0] < -x->eps || lo[1] > x->eps || hi[1] < -x->eps)
		return;
	if (lo[2] > x->best->lambda + x->eps || hi[2] < x->r->lnear - x->eps)
		return;
	if (separated(c, x->eps))
		return;
	wmax = ws > wt ? ws : wt;
	/* A collapsed side (the teapot's knob and bottom: one point for a whole
	** edge) is in the hull of every piece along it, so a ray through that point
	** would make splits along the edge multiply without end: such pieces are
	** split across the edge only, a chain of at most log2(1 / RC_MINW) pieces. */
	cs = collapsed(c, 0, 0) || collapsed(c, 0, 3);
	ct = collapsed(c, 1, 0) || collapsed(c, 1, 3);
	if (cs)
		dir = ws > RC_MINW ? 0 : -1;
	else if (ct)
		dir = wt > RC_MINW ? 1 : -1;
	else
		dir = wmax > RC_MINW ? (ws >= wt ? 0 : 1) : -1;
	if (dir < 0 || (!cs && !ct && wmax <= RC_LEAF * (1 + 1e-9) && one_to_one(c))) {
		double s = 0.5 * (s0 + s1), t = 0.5 * (t0 + t1), m = 1e-6 * wmax + 1e-12;
		if (newton(x->p, x->r, &s, &t, x->tol) && s >= s0 - m && s <= s1 + m
		    && t >= t0 - m && t <= t1 + m) {
			offer(x->p, x->pi, x->r, s, t, 0, x->best);
			return;
		}
		if (dir < 0) {
			/* the subdivision limit: the piece lies within 2^-22 of the patch size
			** of its collapsed side or of a point, and its hull holds the ray:
			** grazing rays, singular points */
			offer(x->p, x->pi, x->r, s0 + 0.5 * ws, t0 + 0.5 * wt, 1, x->best);
			return;
		}
	}
	if (dir == 0) {
		double sm = 0.5 * (s0 + s1);
		split_half(c, 0, a, b);
		/* the nearer half first: it tightens best->lambda for the other */
		if (a[0][2] + a[15][2] <= b[0][2] + b[15][2]) {
			patch_piece(x, (const double (*)[3])a, s0, sm, t0, t1);
			patch_piece(x, (const double (*)[3])b, sm, s1, t0, t1);
		} else {
			patch_piece(x, (const double (*)[3])b, sm, s1, t0, t1);
			patch_piece(x, (const double (*)[3])a, s0, sm, t0, t1);
		}
	} else {
		double tm = 0.5 * (t0 + t1);
		split_half(c, 1, a, b);
		if (a[0][2] + a[15][2] <= b[0][2] + b[15][2]) {
			patch_piece(x, (const double (*)[3])a, s0, s1, t0, tm);
			patch_piece(x, (const double (*)[3])b, s0, s1, tm, t1);
		} else {
			patch_piece(x, (const double (*)[3])b, s0, s1, tm, t1);
			patch_piece(x, (const double (*)[3])a, s0, s1, t0, tm);
		}
	}
}

static void patch_hit(const rc_scene *sc, int pi, const rc_ray *r, rc_best *best)
{
	const rc_prim *p = &sc->prim[pi];
	double c[16][3], mag = 0;
	rc_pctx x;
	int i;
	for (i = 0; i < 16; i++) {
		double e[3];
		sub3(p->v[i], r->o, e);
		c[i][0] = dot3(r->n1, e);
		c[i][1] = dot3(r->n2, e);
		c[i][2] = dot3(r->d, e);
		if (len3(e) > mag)
			mag = len3(e);
	}
	x.p = p;
	x.pi = pi;
	x.r = r;
	x.best = best;
	x.eps = 1e-12 * (mag + p->size);
	x.tol = 1e-10 * p->size;
	patch_piece(&x, (const double (*)[3])c, 0, 1, 0, 1);
}

/* Moller-Trumbore over the fan (v0, vi, vi+1). */
static void poly_hit(const rc_scene *sc, int pi, const rc_ray *r, rc_best *best)
{
	const rc_prim *p = &sc->prim[pi];
	int i;
	for (i = 1; i + 1 < p->nv; i++) {
		double e1[3], e2[3], pv[3], tv[3], qv[3], det, u, v, lam;
		sub3(p->v[i], p->v[0], e1);
		sub3(p->v[i + 1], p->v[0], e2);
		cross3(r->d, e2, pv);
		det = dot3(e1, pv);
		if (!(fabs(det) > 0))
			continue;
		sub3(r->o, p->v[0], tv);
		u = dot3(tv, pv) / det;
		if (!(u >= 0 && u <= 1))
			continue;
		cross3(tv, e1, qv);
		v = dot3(r->d, qv) / det;
		if (!(v >= 0 && u + v <= 1))
			continue;
		lam = dot3(e2, qv) / det;
		if (lam >= r->lnear && lam <= r->lfar && lam < best->lambda) {
			best->lambda = lam;
			best->prim = pi;
			best->s = best->t = 0;
			best->fallback = 0;
		}
	}
}

static int finish_hit(const rc_scene *sc, const rc_camera *c, const rc_ray *r,
                      const rc_best *best, rc_hit *h)
{
	const rc_prim *p;
	double nw[3], e[3];
	int k;
	memset(h, 0, sizeof *h);
	h->prim = -1;
	if (best->prim < 0)
		return 0;
	p = &sc->prim[best->prim];
	h->id = p->id;
	h->kind = p->kind;
	h->prim = best->prim;
	h->dist = best->lambda;
	h->fallback = best->fallback;
	for (k = 0; k < 3; k++)
		h->p[k] = r->o[k] + best->lambda * r->d[k];
	if (p->kind == RC_PATCH) {
		h->s = best->s;
		h->t = best->t;
		rc_patch_normal(&p->v[0][0], h->s, h->t, nw);
	} else {
		for (k = 0; k < 3; k++)
			nw[k] = p->fn[k];
	}
	rc_camera_to_eye(c, h->p, e);
	h->w = -e[2];
	rc_camera_dir_to_eye(c, nw, h->n);
	/* towards the viewer: n . (eye - p) >= 0, i.e. n . d <= 0 along the ray */
	if (dot3(nw, r->d) > 0)
		for (k = 0; k < 3; k++)
			h->n[k] = -h->n[k];
	return 1;
}

static void prim_hit(const rc_scene *sc, int pi, const rc_ray *r, rc_best *best)
{
	if (sc->prim[pi].kind == RC_PATCH)
		patch_hit(sc, pi, r, best);
	else
		poly_hit(sc, pi, r, best);
}

static void best_init(rc_best *b, const rc_ray *r)
{
	b->lambda = r->lfar < HUGE_VAL ? r->lfar * (1 + 1e-15) + 1e-300 : HUGE_VAL;
	b->prim = -1;
	b->s = b->t = 0;
	b->fallback = 0;
}

int rc_cast_prim(const rc_scene *s, int prim, const rc_camera *c, const double o[3],
                 const double d[3], rc_hit *h)
{
	rc_ray r;
	rc_best b;
	ray_setup(&r, c, o, d);
	best_init(&b, &r);
	if (prim >= 0 && prim < s->n)
		prim_hit(s, prim, &r, &b);
	return finish_hit(s, c, &r, &b, h);
}

int rc_cast_ray(const rc_scene *s, const rc_camera *c, const double o[3],
                const double d[3], rc_hit *h)
{
	rc_ray r;
	rc_best b;
	int i;
	ray_setup(&r, c, o, d);
	best_init(&b, &r);
	for (i = 0; i < s->n; i++)
		prim_hit(s, i, &r, &b);
	return finish_hit(s, c, &r, &b, h);
}

int rc_cast(const rc_scene *s, const rc_camera *c, double ix, double iy, rc_hit *h)
{
	double d[3];
	rc_camera_ray(c, ix, iy, d);
	return rc_cast_ray(s, c, c->eye, d, h);
}

/* Per-primitive culling data for rc_render(). */
typedef struct rc_cull {
	int prim;
	int bounded;            /* all control points in front of the eye */
	double x0, x1, y0, y1;  /* image bounds of the projected control points */
	double wmin;            /* nearest control point's w */
} rc_cull;

static int cull_cmp(const void *a, const void *b)
{
	double x = ((const rc_cull *)a)->wmin, y = ((const rc_cull *)b)->wmin;
	return x < y ? -1 : x > y ? 1 : 0;
}

int rc_render(const rc_scene *s, const rc_camera *c, rc_image *img)
{
	int W = c->width, H = c->height, x, y, i, nrow;
	rc_cull *cu, *row;
	img->width = W;
	img->height = H;
	img->fallback = 0;
	img->hits = 0;
	img->px = (rc_hit *)calloc((size_t)W * (size_t)H, sizeof *img->px);
	cu = (rc_cull *)calloc((size_t)(s->n ? s->n : 1), sizeof *cu);
	row = (rc_cull *)calloc((size_t)(s->n ? s->n : 1), sizeof *row);
	if (!img->px || !cu || !row) {
		free(cu);
		free(row);
		rc_image_free(img);
		return -1;
	}
	for (i = 0; i < s->n; i++) {
		const rc_prim *p = &s->prim[i];
		int k;
		cu[i].prim = i;
		cu[i].bounded = 1;
		cu[i].wmin = HUGE_VAL;
		cu[i].x0 = cu[i].y0 = HUGE_VAL;
		cu[i].x1 = cu[i].y1 = -HUGE_VAL;
		for (k = 0; k < p->nv; k++) {
			double ix, iy, w;
			/* a projection of a convex set in front of the eye is convex: the
			** projected control points bound the projected patch */
			if (rc_camera_project(c, p->v[k], &ix, &iy, &w) || !(w > 1e-9 * p->size))
				cu[i].bounded = 0;
			else {
				if (ix < cu[i].x0) cu[i].x0 = ix;
				if (ix > cu[i].x1) cu[i].x1 = ix;
				if (iy < cu[i].y0) cu[i].y0 = iy;
				if (iy > cu[i].y1) cu[i].y1 = iy;
			}
			if (w < cu[i].wmin)
				cu[i].wmin = w;
		}
		if (!cu[i].bounded)
			cu[i].wmin = -HUGE_VAL;
		/* slack for rounding */
		cu[i].x0 -= 1e-6; cu[i].y0 -= 1e-6;
		cu[i].x1 += 1e-6; cu[i].y1 += 1e-6;
	}
	qsort(cu, (size_t)s->n, sizeof *cu, cull_cmp);
	for (y = 0; y < H; y++) {
		double iy = y + 0.5;
		nrow = 0;
		for (i = 0; i < s->n; i++)
			if (!cu[i].bounded || (iy >= cu[i].y0 && iy <= cu[i].y1))
				row[nrow++] = cu[i];
		for (x = 0; x < W; x++) {
			double ix = x + 0.5, d[3], cw;
			rc_ray r;
			rc_best b;
			rc_hit *h = &img->px[(size_t)y * (size_t)W + (size_t)x];
			rc_camera_ray(c, ix, iy, d);
			ray_setup(&r, c, c->eye, d);
			best_init(&b, &r);
			cw = -dot3(c->rot[2], r.d);
			for (i = 0; i < nrow; i++) {
				if (row[i].bounded && !(ix >= row[i].x0 && ix <= row[i].x1))
					continue;
				/* sorted by wmin: a hit in this hull has lambda >= wmin / cw */
				if (row[i].bounded && row[i].wmin / cw > b.lambda)
					break;
				prim_hit(s, row[i].prim, &r, &b);
			}
			if (finish_hit(s, c, &r, &b, h)) {
				img->hits++;
				img->fallback += h->fallback;
			}
		}
	}
	free(cu);
	free(row);
	return 0;
}

void rc_image_free(rc_image *img)
{
	free(img->px);
	img->px = NULL;
}

void rc_border_mask(const rc_image *img, unsigned char *away)
{
	int W = img->width, H = img->height, x, y, dx, dy;
	for (y = 0; y < H; y++)
		for (x = 0; x < W; x++) {
			uint32_t id = img->px[(size_t)y * (size_t)W + (size_t)x].id;
			int ok = 1;
			for (dy = -1; dy <= 1 && ok; dy++)
				for (dx = -1; dx <= 1; dx++) {
					int xx = x + dx, yy = y + dy;
					if (xx < 0 || yy < 0 || xx >= W || yy >= H)
						continue;
					if (img->px[(size_t)yy * (size_t)W + (size_t)xx].id != id) {
						ok = 0;
						break;
					}
				}
			away[(size_t)y * (size_t)W + (size_t)x] = (unsigned char)ok;
		}
}
