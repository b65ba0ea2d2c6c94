/* The polygon hidden-surface methods (Watkins, Warnock, Newell-Newell-Sancha, the
** z-buffer) measured against the exact ray cast (tests/common/raycast.h) and
** against each other, on scenes that stress each of them:
**
**   cyclic     three sticks in cyclic overlap (no priority order exists)
**   penetrate  two triangles passing through one another, and a fan through both
**   large      a floor and a wall far larger than the view, a few small faces
**   near       a wall crossing the near plane
**   many       3,000 small random triangles overlapping in depth
**   teapot     the teapot diced 8 x 8 (ids are the patches')
**   edgeon     faces whose plane contains the eye, among ordinary ones
**   grid       a jittered grid of coplanar triangles (shared edges)
**
** Asserted for every method that draws meshes: ids equal the ray cast on >= 99.9%
** of the pixels away from id borders (3x3 of one id in the exact image); any two
** methods agree on >= 99.9% of them; raster, interlaced and bottom-first
** interlaced output are byte-identical (frame and ids); on the grid each pixel is
** drawn by exactly one face (stats.fragments == stats.covered, for the methods
** that count fragments). The figures are printed so they can be quoted.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "pltest.h"
#include "patchline.h"
#include "patchline/mem.h"
#include "patchline/file.h"
#include "common/raycast.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define W 160
#define H 120

/* ---- scene building ---------------------------------------------------------- */

typedef struct mscene {
	pl_vec3 *pos;
	uint32_t *start, *idx;
	uint32_t npos, nface, nidx, cap_pos, cap_face, cap_idx;
	uint16_t *fmat;
	pl_mesh mesh;
	pl_object obj;
	pl_material mat[3];
	pl_scene scene;
} mscene;

static pl_q16 q16(double v)
{
	return (pl_q16)lround(v * 65536.0);
}

static void ms_init(mscene *m)
{
	memset(m, 0, sizeof *m);
	m->cap_pos = m->cap_face = m->cap_idx = 16;
	m->pos = malloc(m->cap_pos * sizeof *m->pos);
	m->start = malloc((m->cap_face + 1) * sizeof *m->start);
	m->fmat = malloc(m->cap_face * sizeof *m->fmat);
	m->idx = malloc(m->cap_idx * sizeof *m->idx);
	m->start[0] = 0;
}

static void ms_free(mscene *m)
{
	free(m->pos);
	free(m->start);
	free(m->idx);
	free(m->fmat);
}

/* Adds a polygon of n corners (x, y, z triples) with material k. */
static void ms_poly(mscene *m, int n, const double *v, uint16_t k)
{
	int i;
	while (m->npos + (uint32_t)n > m->cap_pos)
		m->pos = realloc(m->pos, (m->cap_pos *= 2) * sizeof *m->pos);
	while (m->nidx + (uint32_t)n > m->cap_idx)
		m->idx = realloc(m->idx, (m->cap_idx *= 2) * sizeof *m->idx);
	if (m->nface + 1 > m->cap_face) {
		m->cap_face *= 2;
		m->start = realloc(m->start, (m->cap_face + 1) * sizeof *m->start);
		m->fmat = realloc(m->fmat, m->cap_face * sizeof *m->fmat);
	}
	for (i = 0; i < n; i++) {
		m->pos[m->npos] = pl_vec3_make(q16(v[3 * i]), q16(v[3 * i + 1]), q16(v[3 * i + 2]));
		m->idx[m->nidx++] = m->npos++;
	}
	m->fmat[m->nface] = k;
	m->start[++m->nface] = m->nidx;
}

static void ms_tri(mscene *m, double ax, double ay, double az, double bx, double by, double bz,
                   double cx, double cy, double cz)
{
	double v[9] = { ax, ay, az, bx, by, bz, cx, cy, cz };
	ms_poly(m, 3, v, 0);
}

static void ms_finish(mscene *m)
{
	int k;
	for (k = 0; k < 3; k++)
		pl_material_default(&m->mat[k]);
	m->mat[1].r[0] = PL_Q30_ONE / 4;
	m->mat[2].r[2] = PL_Q30_ONE / 4;
	m->mesh.pos = m->pos;
	m->mesh.npos = m->npos;
	m->mesh.face_start = m->start;
	m->mesh.vidx = m->idx;
	m->mesh.nface = m->nface;
	m->mesh.face_mat = m->fmat;
	m->obj.mesh = &m->mesh;
	m->scene.obj = &m->obj;
	m->scene.nobj = 1;
	m->scene.mat = m->mat;
	m->scene.nmat = 3;
	pl_scene_bounds(&m->scene, &m->scene.lo, &m->scene.hi);
}

/* eye on +z looking at the origin, y up */
static void view_z(pl_view *v, double dist, double fov, double zn, double zf)
{
	memset(v, 0, sizeof *v);
	v->eye = pl_vec3_make(0, q16(0.3), q16(dist));
	v->at = pl_vec3_make(0, 0, 0);
	v->up = pl_vec3_make(0, PL_Q16_ONE, 0);
	v->fovy_deg = q16(fov);
	v->width = W;
	v->height = H;
	v->znear = q16(zn);
	v->zfar = q16(zf);
}

static unsigned rnd_state = 12345;
static double rnd(void)
{
	rnd_state = rnd_state * 1103515245u + 12345u;
	return ((rnd_state >> 8) & 0xFFFFFF) / 16777216.0;
}

/* three sticks, each above the next one and below the previous: cyclic overlap */
static void scene_cyclic(mscene *m)
{
	int k;
	ms_init(m);
	for (k = 0; k < 3; k++) {
		double a = k * 2.0 * M_PI / 3, c = cos(a), s = sin(a);
		/* a stick from (-3, -0.5) to (3, 0.5) rotated by a, rising along its length */
		double px[4] = { -3, 3, 3, -3 }, py[4] = { -0.45, -0.45, 0.45, 0.45 }, v[12];
		int i;
		for (i = 0; i < 4; i++) {
			double x = px[i], y = py[i] - 1.0;
			v[3 * i] = c * x - s * y;
			v[3 * i + 1] = s * x + c * y;
			v[3 * i + 2] = 0.25 * x;
		}
		ms_poly(m, 4, v, (uint16_t)k);
	}
	ms_finish(m);
}

static void scene_penetrate(mscene *m)
{
	double fan[15] = { 0, 0, 1.5, 2.5, -1, -1, 2.5, 1, 1, 0.5, 2.5, 0.2, -0.5, 2, -0.5 };
	ms_init(m);
	ms_tri(m, -3, -2, -1, 3, -1.5, 1.2, 0, 2.5, 0);
	ms_tri(m, -3, 1.5, 1, 3, 2, -1.3, 0.5, -2.5, 0.2);
	ms_poly(m, 5, fan, 2);
	ms_finish(m);
}

static void scene_large(mscene *m)
{
	double floor_[12] = { -15, -15, -1, 15, -15, -1, 15, 15, -1, -15, 15, -1 };
	double wall[12] = { -14, 3, -14, 14, 3, -14, 14, 3, 14, -14, 3, 14 };
	int k;
	ms_init(m);
	ms_poly(m, 4, floor_, 0);
	ms_poly(m, 4, wall, 2);
	for (k = 0; k < 6; k++) {
		double x = -2.5 + k, y = -1 + 0.3 * k;
		ms_tri(m, x, y, -0.5 + 0.1 * k, x + 0.8, y + 0.2, -0.9, x + 0.3, y + 0.9, -0.2);
	}
	ms_finish(m);
}

/* a floor seen from low down, reaching from behind the eye to far away */
static void scene_near(mscene *m)
{
	double floor_[12] = { -6, -1, 10, 6, -1, 10, 6, -1, -15, -6, -1, -15 };
	double wall[12] = { -1, -2, 6.5, 1.5, -2, 6.5, 1.5, 2, 6.0, -1, 2, 6.0 };
	ms_init(m);
	ms_poly(m, 4, floor_, 0);
	ms_poly(m, 4, wall, 1);
	ms_tri(m, -2, -1, 2, 2, -1, 1, 0, 1.5, 1.5);
	ms_finish(m);
}

static void scene_many(mscene *m, int n)
{
	int k;
	ms_init(m);
	rnd_state = 777;
	for (k = 0; k < n; k++) {
		double cx = rnd() * 7 - 3.5, cy = rnd() * 5 - 2.5, cz = rnd() * 4 - 2, r = 0.15 + rnd() * 0.3;
		double a = rnd() * 6.283;
		ms_tri(m, cx + r * cos(a), cy + r * sin(a), cz + (rnd() - 0.5) * 0.4,
		       cx + r * cos(a + 2.1), cy + r * sin(a + 2.1), cz + (rnd() - 0.5) * 0.4,
		       cx + r * cos(a + 4.2), cy + r * sin(a + 4.2), cz + (rnd() - 0.5) * 0.4);
	}
	ms_finish(m);
}

/* faces whose plane passes through the eye (0, 0.3, 10): edge-on, zero area */
static void scene_edgeon(mscene *m)
{
	ms_init(m);
	ms_tri(m, -2, -2, 0, 2, -1.5, 0.5, 0, 2, -0.2);
	/* the plane x = 0 contains the eye: seen edge-on */
	ms_tri(m, 0, -2, -1, 0, 2, 1, 0, 0.5, -2);
	/* the plane y = 0.3 contains the eye too */
	ms_tri(m, -2, 0.3, 1, 2, 0.3, 1.2, 0.5, 0.3, -1.5);
	ms_tri(m, -1, -1.5, 0.8, 1.5, -1.2, 0.9, 0.2, 1.2, 1.1);
	ms_finish(m);
}

#define GN 11
static void scene_grid(mscene *m, unsigned seed)
{
	double p[GN + 1][GN + 1][2];
	int i, j;
	ms_init(m);
	rnd_state = seed;
	for (i = 0; i <= GN; i++)
		for (j = 0; j <= GN; j++) {
			p[i][j][0] = -4 + 8.0 * i / GN;
			p[i][j][1] = -3 + 6.0 * j / GN;
			if (i > 0 && i < GN && j > 0 && j < GN) {
				p[i][j][0] += (rnd() - 0.5) * 0.4;
				p[i][j][1] += (rnd() - 0.5) * 0.3;
			}
		}
	for (i = 0; i < GN; i++)
		for (j = 0; j < GN; j++) {
			ms_tri(m, p[i][j][0], p[i][j][1], 0, p[i + 1][j][0], p[i + 1][j][1], 0,
			       p[i + 1][j + 1][0], p[i + 1][j + 1][1], 0);
			ms_tri(m, p[i][j][0], p[i][j][1], 0, p[i + 1][j + 1][0], p[i + 1][j + 1][1], 0,
			       p[i][j + 1][0], p[i][j + 1][1], 0);
		}
	ms_finish(m);
}

/* ---- rendering ------------------------------------------------------------------ */

typedef struct shot {
	uint16_t id[W * H];
	uint8_t px[W * H * 3];
	pl_stats st;
	int err;
} shot;

static void cap_line(void *ctx, int32_t y, const pl_aux_line *l)
{
	shot *s = ctx;
	if (y >= 0 && y < H && l->width == W)
		memcpy(s->id + y * W, l->id, W * sizeof *s->id);
}

static unsigned char arena_buf[48 << 20];

static void shoot(const pl_scene *sc, const pl_view *v, const pl_method *m, pl_order order,
                  uint32_t aa, shot *s)
{
	pl_render_opts o;
	pl_mem mem;
	pl_port port;
	pl_arena arena;
	memset(s, 0, sizeof *s);
	pl_mem_init(&mem, s->px, W * 3, W, H, PL_FMT_RGB888, order, &port);
	pl_render_opts_default(&o);
	o.method = m;
	o.aa = aa;
	o.aux = cap_line;
	o.aux_ctx = s;
	pl_arena_init(&arena, arena_buf, sizeof arena_buf);
	s->err = pl_render(sc, v, &o, &port, &arena, &s->st);
}

/* the methods under test: every one in the table that draws meshes */
static const pl_method *meth[8];
static int nmeth;

static void find_methods(void)
{
	unsigned i;
	const pl_method *m;
	static const char *names[] = { "watkins", "zbuffer", "warnock", "nns" };
	for (i = 0; i < sizeof names / sizeof names[0]; i++)
		if ((m = pl_method_find(names[i])) != NULL)
			meth[nmeth++] = m;
	(void)pl_method_at;
}

typedef struct ref {
	rc_image im;
	unsigned char *away;
	long naway;
} ref;

static int make_ref(const pl_scene *sc, const pl_view *v, ref *r)
{
	rc_scene rs;
	rc_camera cam;
	int x;
	rc_scene_init(&rs);
	if (rc_scene_from_pl(&rs, sc) || rc_camera_from_view(&cam, v) || rc_render(&rs, &cam, &r->im))
		return -1;
	rc_scene_free(&rs);
	r->away = malloc(W * H);
	rc_border_mask(&r->im, r->away);
	r->naway = 0;
	for (x = 0; x < W * H; x++)
		r->naway += r->away[x];
	return 0;
}

static void free_ref(ref *r)
{
	rc_image_free(&r->im);
	free(r->away);
}

static double agree_ref(const ref *r, const shot *s)
{
	long ok = 0;
	int k;
	for (k = 0; k < W * H; k++)
		if (r->away[k] && r->im.px[k].id == s->id[k])
			ok++;
	return r->naway ? 100.0 * ok / r->naway : 100.0;
}

static double agree_pair(const ref *r, const shot *a, const shot *b)
{
	long ok = 0;
	int k;
	for (k = 0; k < W * H; k++)
		if (r->away[k] && a->id[k] == b->id[k])
			ok++;
	return r->naway ? 100.0 * ok / r->naway : 100.0;
}

static shot shots[8], tmp;

/* Renders the scene with every method, checks agreement and orders. */
static void check_scene(const char *name, const pl_scene *sc, const pl_view *v, int want_frags)
{
	ref r;
	int i, j;
	if (make_ref(sc, v, &r)) {
		CHECK_MSG(0, "%s: reference failed", name);
		return;
	}
	for (i = 0; i < nmeth; i++) {
		double a;
		static const pl_order orders[2] = { PL_ORDER_INTERLACED, PL_ORDER_INTERLACED_BOTTOM };
		int k;
		shoot(sc, v, meth[i], PL_ORDER_RASTER, 1, &shots[i]);
		CHECK_MSG(shots[i].err == 0, "%s %s: error %d", name, pl_method_name(meth[i]), shots[i].err);
		a = agree_ref(&r, &shots[i]);
		printf("  %-9s %-8s agreement %8.4f %% of %ld px away from borders; covered %u, arena %zu",
		       name, pl_method_name(meth[i]), a, r.naway, shots[i].st.covered, shots[i].st.arena_peak);
		if (shots[i].st.coherent_lines)
			printf(", coherent_lines %u", shots[i].st.coherent_lines);
		printf("\n");
		CHECK_MSG(a >= 99.9, "%s %s: %.4f %%", name, pl_method_name(meth[i]), a);
		if (getenv("PL_DUMP")) {
			/* PL_DUMP=dir writes each picture as dir/NAME-METHOD.ppm */
			char fn[512];
			FILE *f;
			snprintf(fn, sizeof fn, "%s/%s-%s.ppm", getenv("PL_DUMP"), name, pl_method_name(meth[i]));
			if ((f = fopen(fn, "wb")) != NULL) {
				fprintf(f, "P6\n%d %d\n255\n", W, H);
				fwrite(shots[i].px, 1, sizeof shots[i].px, f);
				fclose(f);
			}
		}
		for (k = 0; k < 2; k++) {
			shoot(sc, v, meth[i], orders[k], 1, &tmp);
			CHECK_MSG(tmp.err == 0 && memcmp(tmp.px, shots[i].px, sizeof tmp.px) == 0 &&
			          memcmp(tmp.id, shots[i].id, sizeof tmp.id) == 0,
			          "%s %s: order %d differs from raster", name, pl_method_name(meth[i]), (int)orders[k]);
		}
		if (want_frags && shots[i].st.fragments)
			CHECK_MSG(shots[i].st.fragments == shots[i].st.covered, "%s %s: %u fragments, %u covered",
			          name, pl_method_name(meth[i]), shots[i].st.fragments, shots[i].st.covered);
	}
	for (i = 0; i < nmeth; i++)
		for (j = i + 1; j < nmeth; j++) {
			double a = agree_pair(&r, &shots[i], &shots[j]);
			CHECK_MSG(a >= 99.9, "%s: %s vs %s %.4f %%", name, pl_method_name(meth[i]),
			          pl_method_name(meth[j]), a);
		}
	free_ref(&r);
}

static void test_cyclic(void)
{
	mscene m;
	pl_view v;
	scene_cyclic(&m);
	view_z(&v, 12, 40, 1, 40);
	check_scene("cyclic", &m.scene, &v, 0);
	ms_free(&m);
}

static void test_penetrate(void)
{
	mscene m;
	pl_view v;
	scene_penetrate(&m);
	view_z(&v, 10, 45, 1, 40);
	check_scene("penetrate", &m.scene, &v, 0);
	ms_free(&m);
}

static void test_large(void)
{
	mscene m;
	pl_view v;
	scene_large(&m);
	view_z(&v, 5, 50, 0.5, 60);
	check_scene("large", &m.scene, &v, 0);
	ms_free(&m);
}

static void test_near(void)
{
	mscene m;
	pl_view v;
	scene_near(&m);
	view_z(&v, 8, 60, 0.5, 60);
	v.eye = pl_vec3_make(0, 0, q16(8));
	v.at = pl_vec3_make(0, q16(-0.5), 0);
	check_scene("near", &m.scene, &v, 0);
	ms_free(&m);
}

static void test_many(void)
{
	mscene m;
	pl_view v;
	scene_many(&m, 3000);
	view_z(&v, 10, 45, 1, 40);
	check_scene("many", &m.scene, &v, 0);
	ms_free(&m);
}

static void test_edgeon(void)
{
	mscene m;
	pl_view v;
	scene_edgeon(&m);
	view_z(&v, 10, 40, 1, 40);
	check_scene("edgeon", &m.scene, &v, 0);
	ms_free(&m);
}

static void test_grid(void)
{
	unsigned seed;
	for (seed = 1; seed <= 6; seed++) {
		mscene m;
		pl_view v;
		scene_grid(&m, seed);
		view_z(&v, 7 + 0.4 * seed, 60, 1, 40);
		check_scene("grid", &m.scene, &v, 1);
		ms_free(&m);
	}
}

static void test_teapot(void)
{
	pl_file_scene fs;
	pl_file_msg msg;
	const char *paths[1] = { "tests/data/teapot.bpt" };
	pl_view v;
	pl_file_scene_init(&fs);
	if (pl_file_load(&fs, paths, 1, &msg)) {
		CHECK_MSG(0, "teapot: %s", msg.text);
		return;
	}
	pl_view_fit(&v, &fs.scene, W, H);
	check_scene("teapot", &fs.scene, &v, 0);
	pl_file_scene_free(&fs);
}

/* ---- antialiasing: coverage against the exact area --------------------------- */

/* Fraction of pixel (px, py) inside the projected convex polygon q[n][2], by
** 64 x 64 samples (error < 1/64 along an edge, far less on average). */
static double area_cov(const double (*q)[2], int n, int px, int py)
{
	int a, b, k, in = 0;
	for (a = 0; a < 64; a++)
		for (b = 0; b < 64; b++) {
			double x = px + (a + 0.5) / 64, y = py + (b + 0.5) / 64;
			int pos = 0, neg = 0;
			for (k = 0; k < n; k++) {
				const double *u = q[k], *v = q[(k + 1) % n];
				double c = (v[0] - u[0]) * (y - u[1]) - (v[1] - u[1]) * (x - u[0]);
				pos |= c > 0;
				neg |= c < 0;
			}
			in += !(pos && neg);
		}
	return in / 4096.0;
}

/* A white face (r = 1, lit head-on, no ambient, no highlight) on black: each
** pixel's grey level is its coverage. */
static double aa_error(const pl_method *m, const double *v, int n, uint32_t aa, double *mean)
{
	mscene ms;
	pl_view view;
	pl_render_opts o;
	pl_mem mem;
	pl_port port;
	pl_arena arena;
	static uint8_t px[W * H * 3];
	rc_camera cam;
	double q[8][2], worst = 0, sum = 0;
	long cnt = 0;
	int i, x, y;
	ms_init(&ms);
	ms_poly(&ms, n, v, 0);
	ms_finish(&ms);
	ms.mat[0].r[0] = ms.mat[0].r[1] = ms.mat[0].r[2] = PL_Q30_ONE;
	ms.mat[0].ks = 0;
	view_z(&view, 10, 40, 1, 40);
	view.eye = pl_vec3_make(0, 0, q16(10));
	rc_camera_from_view(&cam, &view);
	for (i = 0; i < n; i++) {
		double p3[3] = { ms.pos[i].x / 65536.0, ms.pos[i].y / 65536.0, ms.pos[i].z / 65536.0 };
		rc_camera_project(&cam, p3, &q[i][0], &q[i][1], NULL);
	}
	pl_mem_init(&mem, px, W * 3, W, H, PL_FMT_RGB888, PL_ORDER_RASTER, &port);
	pl_render_opts_default(&o);
	o.method = m;
	o.aa = aa;
	o.shading = PL_SHADE_FLAT;
	o.lighting.n = 1;
	o.lighting.ambient = 0;
	o.lighting.light[0].kind = PL_LIGHT_DIR;
	o.lighting.light[0].v = pl_vec3_make(0, 0, PL_Q16_ONE);
	o.lighting.light[0].rgb[0] = o.lighting.light[0].rgb[1] = o.lighting.light[0].rgb[2] = PL_Q30_ONE;
	o.lighting.light[0].s = PL_Q16_ONE;
	pl_arena_init(&arena, arena_buf, sizeof arena_buf);
	if (pl_render(&ms.scene, &view, &o, &port, &arena, NULL)) {
		ms_free(&ms);
		return 1;
	}
	for (y = 0; y < H; y++)
		for (x = 0; x < W; x++) {
			double c = area_cov((const double (*)[2])q, n, x, y), g = px[(y * W + x) * 3 + 1] / 255.0;
			if (c == 0 && g == 0)
				continue;
			if (fabs(g - c) > worst)
				worst = fabs(g - c);
			sum += fabs(g - c);
			cnt++;
		}
	ms_free(&ms);
	*mean = cnt ? sum / cnt : 0;
	return worst;
}

static void test_antialias(void)
{
	/* a sliver 0.6 pixel wide (nearly vertical), a wedge with near-horizontal
	** edges (slopes 1/40 and 1/25), and a thin diagonal */
	static const double sliver[12] = { 0.013, -3, 0, 0.095, -3, 0, 0.140, 3, 0, 0.058, 3, 0 };
	static const double wedge[9] = { -3.5, -0.3, 0, 3.5, 0.1, 0, -3.5, 0.2, 0 };
	static const double diag[12] = { -3, -2.2, 0, -2.9, -2.3, 0, 3, 2.2, 0, 2.9, 2.3, 0 };
	const double *shapes[3] = { sliver, wedge, diag };
	static const int ns[3] = { 4, 3, 4 };
	static const char *names[3] = { "sliver", "wedge", "diagonal" };
	/* Warnock resolves pixel centres only (no --aa) */
	static const char *mnames[] = { "watkins", "zbuffer", "nns" };
	unsigned k, mi, aa;
	for (mi = 0; mi < sizeof mnames / sizeof mnames[0]; mi++) {
		const pl_method *m = pl_method_find(mnames[mi]);
		if (!m)
			continue;
		for (k = 0; k < 3; k++) {
			double e1, e16, m1, m16;
			aa = 16;
			e1 = aa_error(m, shapes[k], ns[k], 1, &m1);
			e16 = aa_error(m, shapes[k], ns[k], aa, &m16);
			printf("  aa %-8s %-8s coverage error: aa 1 max %.3f mean %.3f; aa %u max %.3f mean %.3f\n",
			       names[k], mnames[mi], e1, m1, aa, e16, m16);
			if (mi == 0) {
				/* exact horizontal coverage: only the vertical sampling errs */
				CHECK_MSG(e16 <= 1.0 / aa + 2.5 / 255 + 1.0 / 64, "%s %s: %.3f", names[k], mnames[mi], e16);
			}
			CHECK_MSG(m16 < m1, "%s %s: aa does not help (%.4f vs %.4f)", names[k], mnames[mi], m16, m1);
		}
	}
}

/* Transparency: a pane in front of an opaque face shows it through; with no
** transmitting material the picture is the same with transparency code on. */
static void test_transparency(void)
{
	mscene m;
	pl_view v;
	static shot a, b;
	double back[12] = { -3, -2, -1, 3, -2, -1, 3, 2, -1, -3, 2, -1 };
	double pane[12] = { -1.5, -1, 1, 2, -1.5, 0.5, 2, 1.5, 0.2, -1.5, 1.2, 1.3 };
	int i, x;
	ms_init(&m);
	ms_poly(&m, 4, back, 1);
	ms_poly(&m, 4, pane, 2);
	ms_finish(&m);
	view_z(&v, 10, 40, 1, 40);
	for (i = 0; i < nmeth; i++) {
		long seen = 0, px;
		if (meth[i] == pl_method_find("warnock"))
			continue;   /* Warnock draws opaque faces only */
		m.mat[2].transmit = 0;
		shoot(&m.scene, &v, meth[i], PL_ORDER_RASTER, 1, &a);
		m.mat[2].transmit = PL_Q30_ONE / 2;
		shoot(&m.scene, &v, meth[i], PL_ORDER_RASTER, 1, &b);
		/* where the pane covers the back face the colour changes, elsewhere not */
		for (px = 0; px < W * H; px++) {
			int same = memcmp(a.px + 3 * px, b.px + 3 * px, 3) == 0;
			if (a.id[px] == 2 && !same)
				seen++;
			if (a.id[px] != 2)
				CHECK_MSG(same, "%s: pixel %ld changed outside the pane", pl_method_name(meth[i]), px);
		}
		CHECK_MSG(seen > 500, "%s: the pane is not transparent (%ld px)", pl_method_name(meth[i]), seen);
		/* half transparent pane over the red-less back face: red channel mixes */
		for (x = 0; x < W * H; x++)
			if (b.id[x] == 2 && a.id[x] == 2) {
				CHECK(b.px[3 * x] != a.px[3 * x] || b.px[3 * x + 2] != a.px[3 * x + 2]);
				break;
			}
		{
			shot *c = &tmp;
			shoot(&m.scene, &v, meth[i], PL_ORDER_INTERLACED, 1, c);
			CHECK_MSG(memcmp(c->px, b.px, sizeof b.px) == 0, "%s: transparent interlaced differs",
			          pl_method_name(meth[i]));
		}
	}
	m.mat[2].transmit = 0;
	ms_free(&m);
}

/* Catmull's modified Newell algorithm on patches: the teapot, and two curved
** patches that cross each other (no priority order exists between them whole). */
static void check_patch_method(const char *name, const pl_scene *sc, const pl_view *v)
{
	const pl_method *m = pl_method_find("catmull-newell");
	ref r;
	double a;
	int k;
	if (!m)
		return;
	if (make_ref(sc, v, &r)) {
		CHECK_MSG(0, "%s: reference failed", name);
		return;
	}
	shoot(sc, v, m, PL_ORDER_RASTER, 1, &shots[0]);
	CHECK_MSG(shots[0].err == 0, "%s: error %d", name, shots[0].err);
	a = agree_ref(&r, &shots[0]);
	printf("  %-9s %-14s agreement %8.4f %% of %ld px away from borders; covered %u, arena %zu\n",
	       name, pl_method_name(m), a, r.naway, shots[0].st.covered, shots[0].st.arena_peak);
	CHECK_MSG(a >= 99.9, "%s catmull-newell: %.4f %%", name, a);
	for (k = 0; k < 2; k++) {
		shoot(sc, v, m, k ? PL_ORDER_INTERLACED_BOTTOM : PL_ORDER_INTERLACED, 1, &tmp);
		CHECK_MSG(memcmp(tmp.px, shots[0].px, sizeof tmp.px) == 0 && memcmp(tmp.id, shots[0].id, sizeof tmp.id) == 0,
		          "%s catmull-newell: interlaced differs", name);
	}
	free_ref(&r);
}

static void test_catmull_newell(void)
{
	pl_file_scene fs;
	pl_file_msg msg;
	const char *paths[1] = { "tests/data/teapot.bpt" };
	pl_view v;
	static pl_patch pp[2];
	pl_patchset ps;
	pl_object ob;
	pl_scene sc;
	pl_material mt;
	int i, j;
	pl_file_scene_init(&fs);
	if (!pl_file_load(&fs, paths, 1, &msg)) {
		pl_view_fit(&v, &fs.scene, W, H);
		check_patch_method("teapot", &fs.scene, &v);
	}
	pl_file_scene_free(&fs);
	/* two saddles crossing each other */
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			double x = -3 + 2.0 * i, y = -2 + 1.3 * j;
			pp[0].b[i][j] = pl_vec3_make(q16(x), q16(y), q16(0.5 * x - (j == 1 || j == 2 ? 1.0 : 0.0)));
			pp[1].b[i][j] = pl_vec3_make(q16(y), q16(x * 0.8), q16(-0.6 * x + (i == 1 || i == 2 ? 0.8 : 0.0)));
		}
	pl_material_default(&mt);
	ps.patch = pp;
	ps.n = 2;
	ps.patch_mat = NULL;
	ps.mat = 0;
	memset(&ob, 0, sizeof ob);
	ob.patches = &ps;
	memset(&sc, 0, sizeof sc);
	sc.obj = &ob;
	sc.nobj = 1;
	sc.mat = &mt;
	sc.nmat = 1;
	pl_scene_bounds(&sc, &sc.lo, &sc.hi);
	view_z(&v, 12, 40, 1, 40);
	check_patch_method("crossing", &sc, &v);
}

int main(void)
{
	find_methods();
	printf("  methods:");
	{
		int i;
		for (i = 0; i < nmeth; i++)
			printf(" %s", pl_method_name(meth[i]));
	}
	printf("\n");
	RUN(test_cyclic);
	RUN(test_penetrate);
	RUN(test_large);
	RUN(test_near);
	RUN(test_many);
	RUN(test_edgeon);
	RUN(test_grid);
	RUN(test_teapot);
	RUN(test_catmull_newell);
	RUN(test_antialias);
	RUN(test_transparency);
	return pl_test_report();
}
