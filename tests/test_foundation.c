/* Foundation promises not covered elsewhere: a floor running behind the eye
** (near-plane clipping) against the exact ray cast, depth resolution of faces
** 1/1000 of the scene apart, the crease angle of averaged normals, and two
** renderers driving two displays at once (no mutable static state). */
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include "pltest.h"
#include "common/raycast.h"
#include "patchline.h"
#include "patchline/mem.h"

#define W 160
#define H 120

static unsigned char arena_buf[2][8 << 20];
static uint16_t ids[W * H];

static void keep_ids(void *ctx, int32_t y, const pl_aux_line *l)
{
	memcpy((uint16_t *)ctx + (size_t)y * W, l->id, W * sizeof(uint16_t));
}

static pl_q16 q16(double v) { return (pl_q16)llround(v * 65536.0); }

static int render(const pl_scene *s, const pl_view *v, const pl_method *m, pl_shading sh,
                  pl_q30 crease, uint8_t *fb, uint16_t *idout, int slot)
{
	pl_render_opts o;
	pl_port port;
	pl_mem mem;
	pl_arena a;
	pl_render_opts_default(&o);
	o.method = m;
	o.shading = sh;
	o.crease_cos = crease;
	o.aux = idout ? keep_ids : NULL;
	o.aux_ctx = idout;
	pl_mem_init(&mem, fb, W * 3, W, H, PL_FMT_RGB888, PL_ORDER_RASTER, &port);
	pl_arena_init(&a, arena_buf[slot], sizeof arena_buf[slot]);
	return pl_render(s, v, &o, &port, &a, NULL);
}

/* ---- a mesh of quads given in working units ---- */
typedef struct quads {
	pl_vec3 pos[64];
	uint32_t start[17], idx[64];
	pl_mesh mesh;
	pl_object obj;
	pl_material mat;
	pl_scene scene;
	int n;
} quads;

static void quads_add(quads *q, const double (*c)[3])
{
	int k;
	for (k = 0; k < 4; k++) {
		q->pos[4 * q->n + k] = pl_vec3_make(q16(c[k][0]), q16(c[k][1]), q16(c[k][2]));
		q->idx[4 * q->n + k] = (uint32_t)(4 * q->n + k);
	}
	q->n++;
	q->start[q->n] = (uint32_t)(4 * q->n);
}

static void quads_finish(quads *q)
{
	q->start[0] = 0;
	q->mesh.pos = q->pos;
	q->mesh.npos = (uint32_t)(4 * q->n);
	q->mesh.face_start = q->start;
	q->mesh.vidx = q->idx;
	q->mesh.nface = (uint32_t)q->n;
	q->obj.mesh = &q->mesh;
	pl_material_default(&q->mat);
	q->scene.obj = &q->obj;
	q->scene.nobj = 1;
	q->scene.mat = &q->mat;
	q->scene.nmat = 1;
	pl_scene_bounds(&q->scene, &q->scene.lo, &q->scene.hi);
}

static void view_of(pl_view *v, const double eye[3], const double at[3], const double up[3],
                    double fov, double zn, double zf)
{
	memset(v, 0, sizeof *v);
	v->eye = pl_vec3_make(q16(eye[0]), q16(eye[1]), q16(eye[2]));
	v->at = pl_vec3_make(q16(at[0]), q16(at[1]), q16(at[2]));
	v->up = pl_vec3_make(q16(up[0]), q16(up[1]), q16(up[2]));
	v->fovy_deg = q16(fov);
	v->width = W;
	v->height = H;
	v->znear = q16(zn);
	v->zfar = q16(zf);
}

/* ids of the render against the exact ray cast, away from borders */
static double agreement(const pl_scene *s, const pl_view *v, const uint16_t *got)
{
	rc_scene rs;
	rc_camera rc;
	rc_image img;
	static unsigned char away[W * H];
	long n = 0, same = 0;
	int i;
	rc_scene_init(&rs);
	rc_scene_from_pl(&rs, s);
	rc_camera_from_view(&rc, v);
	if (rc_render(&rs, &rc, &img))
		return 0;
	rc_border_mask(&img, away);
	for (i = 0; i < W * H; i++)
		if (away[i]) {
			n++;
			same += img.px[i].id == got[i];
		}
	rc_image_free(&img);
	rc_scene_free(&rs);
	return n ? 100.0 * (double)same / (double)n : 0;
}

static void test_floor_behind_eye(void)
{
	static const double floor_q[4][3] = { { -8, -8, 0 }, { 8, -8, 0 }, { 8, 8, 0 }, { -8, 8, 0 } };
	static const double wall[4][3] = { { -2, 4, 0 }, { 2, 4, 0 }, { 2, 4, 3 }, { -2, 4, 3 } };
	static uint8_t fb[H][W * 3];
	quads q;
	pl_view v;
	double eye[3] = { 0.5, -5, 1.2 }, at[3] = { 0, 6, 0.4 }, up[3] = { 0, 0, 1 }, a;
	int i, floor_px = 0;
	memset(&q, 0, sizeof q);
	quads_add(&q, floor_q);
	quads_add(&q, wall);
	quads_finish(&q);
	view_of(&v, eye, at, up, 70, 0.05, 40);
	CHECK_EQ(render(&q.scene, &v, &pl_method_zbuffer, PL_SHADE_FLAT, PL_Q30_ONE / 2, &fb[0][0], ids, 0), 0);
	for (i = 0; i < W * H; i++)
		floor_px += ids[i] == 1;
	/* the bottom rows see the floor just in front of the eye */
	CHECK(ids[(H - 1) * W + W / 2] == 1);
	CHECK(floor_px > W * H / 3);
	a = agreement(&q.scene, &v, ids);
	printf("floor behind the eye: ids agree with the ray cast on %.3f %% of pixels away from borders\n", a);
	CHECK(a >= 99.9);
}

static void test_depth_resolution(void)
{
	/* two parallel squares 1/1000 of the scene's size (16 units) apart, seen at
	** a slant from far away: the nearer one must win everywhere */
	static const double lo[4][3] = { { -8, -8, 0 }, { 8, -8, 0 }, { 8, 8, 0 }, { -8, 8, 0 } };
	static const double hi[4][3] = { { -6, -6, 0.016 }, { 6, -6, 0.016 }, { 6, 6, 0.016 }, { -6, 6, 0.016 } };
	static uint8_t fb[H][W * 3];
	quads q;
	pl_view v;
	double eye[3] = { 10, -24, 18 }, at[3] = { 0, 0, 0 }, up[3] = { 0, 0, 1 };
	int i, lower = 0, upper = 0;
	memset(&q, 0, sizeof q);
	quads_add(&q, lo);
	quads_add(&q, hi);
	quads_finish(&q);
	view_of(&v, eye, at, up, 45, 0, 0);    /* automatic near/far */
	CHECK_EQ(render(&q.scene, &v, &pl_method_zbuffer, PL_SHADE_FLAT, PL_Q30_ONE / 2, &fb[0][0], ids, 0), 0);
	for (i = 0; i < W * H; i++) {
		lower += ids[i] == 1;
		upper += ids[i] == 2;
	}
	CHECK(upper > 1000 && lower > 100);
	CHECK_MSG(agreement(&q.scene, &v, ids) >= 99.99, "ids against the ray cast");
}

static void test_crease(void)
{
	/* a cube without normals: with a 60 degree crease each face keeps one colour;
	** averaging across every edge (crease 180) shades the faces unevenly */
	static const double f[6][4][3] = {
		{ { -2, -2, -2 }, { 2, -2, -2 }, { 2, 2, -2 }, { -2, 2, -2 } },
		{ { -2, -2, 2 }, { 2, -2, 2 }, { 2, 2, 2 }, { -2, 2, 2 } },
		{ { -2, -2, -2 }, { 2, -2, -2 }, { 2, -2, 2 }, { -2, -2, 2 } },
		{ { -2, 2, -2 }, { 2, 2, -2 }, { 2, 2, 2 }, { -2, 2, 2 } },
		{ { -2, -2, -2 }, { -2, 2, -2 }, { -2, 2, 2 }, { -2, -2, 2 } },
		{ { 2, -2, -2 }, { 2, 2, -2 }, { 2, 2, 2 }, { 2, -2, 2 } } };
	static uint8_t fb[H][W * 3];
	static quads q;
	pl_view v;
	double eye[3] = { 7, -9, 6 }, at[3] = { 0, 0, 0 }, up[3] = { 0, 0, 1 };
	int k, pass, spread[2][7] = { { 0 } };
	/* shared positions so that averaging can find neighbours */
	memset(&q, 0, sizeof q);
	for (k = 0; k < 6; k++)
		quads_add(&q, f[k]);
	quads_finish(&q);
	{
		/* merge equal positions into one vertex each */
		uint32_t i, j;
		for (i = 0; i < q.mesh.npos; i++)
			for (j = 0; j < i; j++)
				if (q.pos[i].x == q.pos[j].x && q.pos[i].y == q.pos[j].y && q.pos[i].z == q.pos[j].z) {
					q.idx[i] = q.idx[j];
					break;
				}
	}
	view_of(&v, eye, at, up, 40, 0, 0);
	for (pass = 0; pass < 2; pass++) {
		int lo[7], hi[7], i;
		for (k = 0; k < 7; k++) {
			lo[k] = 255;
			hi[k] = 0;
		}
		CHECK_EQ(render(&q.scene, &v, &pl_method_zbuffer, PL_SHADE_GOURAUD,
		                pass ? -PL_Q30_ONE : PL_Q30_ONE / 2, &fb[0][0], ids, 0), 0);
		for (i = 0; i < W * H; i++) {
			int c = fb[i / W][(i % W) * 3 + 1];
			if (!ids[i] || ids[i] > 6)
				continue;
			/* skip pixels at face edges */
			if (i % W == 0 || i % W == W - 1 || i < W || i >= W * (H - 1) || ids[i - 1] != ids[i] ||
			    ids[i + 1] != ids[i] || ids[i - W] != ids[i] || ids[i + W] != ids[i])
				continue;
			if (c < lo[ids[i]]) lo[ids[i]] = c;
			if (c > hi[ids[i]]) hi[ids[i]] = c;
		}
		for (k = 1; k <= 6; k++)
			spread[pass][k] = hi[k] >= lo[k] ? hi[k] - lo[k] : 0;
	}
	for (k = 1; k <= 6; k++)
		CHECK_MSG(spread[0][k] <= 2, "face %d spreads %d levels with the crease", k, spread[0][k]);
	CHECK(spread[1][1] + spread[1][2] + spread[1][3] + spread[1][4] + spread[1][5] + spread[1][6] > 30);
}

/* two renderers at once, in two threads, each with its own port and arena */
typedef struct job {
	const pl_scene *s;
	pl_view v;
	const pl_method *m;
	uint8_t fb[H][W * 3];
	int slot, err;
} job;

static void *run_job(void *p)
{
	job *j = p;
	int k;
	for (k = 0; k < 3 && !j->err; k++)
		j->err = render(j->s, &j->v, j->m, PL_SHADE_DEFAULT, PL_Q30_ONE / 2, &j->fb[0][0], NULL, j->slot);
	return NULL;
}

static void test_two_renderers(void)
{
	static const double a4[4][3] = { { -3, -3, 0 }, { 3, -3, 0 }, { 3, 3, 1 }, { -3, 3, 1 } };
	static quads q;
	static pl_patch p;
	static pl_patchset ps;
	static pl_object po;
	static pl_material pm;
	static pl_scene pscene;
	static job j[2], ref[2];
	static uint8_t expect[2][H][W * 3];
	double eye[3] = { 3, -9, 7 }, at[3] = { 0, 0, 0 }, up[3] = { 0, 0, 1 };
	pthread_t t[2];
	int i, k;
	memset(&q, 0, sizeof q);
	quads_add(&q, a4);
	quads_finish(&q);
	for (i = 0; i < 4; i++)
		for (k = 0; k < 4; k++)
			p.b[i][k] = pl_vec3_make(q16(-3 + 2 * i), q16(-3 + 2 * k), q16((i % 3 && k % 3) ? 3 : 0));
	ps.patch = &p;
	ps.n = 1;
	po.patches = &ps;
	pl_material_default(&pm);
	pscene.obj = &po;
	pscene.nobj = 1;
	pscene.mat = &pm;
	pscene.nmat = 1;
	pl_scene_bounds(&pscene, &pscene.lo, &pscene.hi);
	for (i = 0; i < 2; i++) {
		j[i].s = i ? &pscene : &q.scene;
		j[i].m = i ? &pl_method_catmull : &pl_method_zbuffer;
		view_of(&j[i].v, eye, at, up, 40, 0, 0);
		j[i].slot = i;
		ref[i] = j[i];
		run_job(&ref[i]);
		CHECK_EQ(ref[i].err, 0);
		memcpy(expect[i], ref[i].fb, sizeof expect[i]);
	}
	for (i = 0; i < 2; i++)
		CHECK_EQ(pthread_create(&t[i], NULL, run_job, &j[i]), 0);
	for (i = 0; i < 2; i++)
		pthread_join(t[i], NULL);
	for (i = 0; i < 2; i++) {
		CHECK_EQ(j[i].err, 0);
		CHECK(memcmp(j[i].fb, expect[i], sizeof expect[i]) == 0);
	}
}

int main(void)
{
	RUN(test_floor_behind_eye);
	RUN(test_depth_resolution);
	RUN(test_crease);
	RUN(test_two_renderers);
	return pl_test_report();
}
