/* Whitted ray tracing (Coviak 1981, 3.2.1) measured against the exact reference
** (tests/common/raycast.h).
**
**   ids       depth 0, no shadows: the primary hit's id (--id-out) agrees with the
**             exact ray cast on >= 99.9 % of the pixels away from id borders, for
**             the teapot alone (patches) and over the checkered floor (polygons);
**   mirror    the teapot (red, lit by ambient 1 so it is red wherever seen) over a
**             mirror floor (no colour of its own, reflect 1): a floor pixel is red
**             exactly where the exact reflected ray (reflected about the floor's
**             plane, cast with the reference) meets the teapot, black where it
**             meets nothing; >= 99 % agreement away from the reflection's edges;
**   prism     a 45-45-90 glass prism seen through its long face: inside, rays meet
**             the short faces at 45 degrees, beyond the critical angle for
**             ior 1.5 (41.8 degrees), so they are reflected twice (total internal
**             reflection) and leave backwards, onto a green panel behind the eye;
**             with ior 1 they pass straight through onto a red panel behind it;
**   order     interlaced output equals raster output, byte for byte (depth 3,
**             shadow rays).
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <time.h>
#include <sys/wait.h>
#include "pltest.h"
#include "patchline.h"
#include "patchline/mem.h"
#include "patchline/file.h"
#include "common/raycast.h"

#define W 320
#define PI 3.14159265358979323846
#define H 240

typedef struct frame {
	uint8_t *rgb;
	uint16_t *id;
	int16_t *nrm;
	int w, h;
} frame;

static void cap_line(void *ctx, int32_t y, const pl_aux_line *l)
{
	frame *f = (frame *)ctx;
	int32_t x;
	for (x = 0; x < l->width && x < f->w; x++) {
		size_t i = (size_t)y * (size_t)f->w + (size_t)x;
		f->id[i] = l->id[x];
		f->nrm[3 * i] = l->nrm[3 * x];
		f->nrm[3 * i + 1] = l->nrm[3 * x + 1];
		f->nrm[3 * i + 2] = l->nrm[3 * x + 2];
	}
}

static int render(const pl_scene *sc, const pl_view *v, const pl_render_opts *base,
                  pl_order order, frame *f, pl_stats *st)
{
	pl_render_opts o = *base;
	pl_mem mem;
	pl_port port;
	pl_arena arena;
	size_t bytes = 0;
	void *abuf;
	int err;
	f->w = v->width;
	f->h = v->height;
	f->rgb = (uint8_t *)calloc((size_t)f->w * (size_t)f->h, 3);
	f->id = (uint16_t *)calloc((size_t)f->w * (size_t)f->h, sizeof *f->id);
	f->nrm = (int16_t *)calloc((size_t)f->w * (size_t)f->h * 3, sizeof *f->nrm);
	if (!f->rgb || !f->id || !f->nrm)
		return PL_ERR_NOMEM;
	o.aux = cap_line;
	o.aux_ctx = f;
	err = pl_mem_init(&mem, f->rgb, (size_t)f->w * 3, f->w, f->h, PL_FMT_RGB888, order, &port);
	if (!err)
		err = pl_render_arena_bytes(sc, v, &o, &port, &bytes);
	if (err)
		return err;
	if (!(abuf = malloc(bytes)))
		return PL_ERR_NOMEM;
	pl_arena_init(&arena, abuf, bytes);
	err = pl_render(sc, v, &o, &port, &arena, st);
	free(abuf);
	return err;
}

static void frame_free(frame *f)
{
	free(f->rgb);
	free(f->id);
	free(f->nrm);
	memset(f, 0, sizeof *f);
}

static int load(pl_file_scene *fs, const char *a, const char *b)
{
	const char *paths[2];
	pl_file_msg msg;
	paths[0] = a;
	paths[1] = b;
	if (pl_file_load(fs, paths, b ? 2 : 1, &msg)) {
		printf("  cannot load: %s\n", msg.text);
		return -1;
	}
	return 0;
}

static int world_view(const pl_file_scene *fs, const double eye[3], const double at[3],
                      double fov, int w, int h, double zn, double zf, pl_view *v)
{
	static const double up[3] = { 0, 0, 1 };
	memset(v, 0, sizeof *v);
	if (pl_file_point_to_working(fs, eye, &v->eye) || pl_file_point_to_working(fs, at, &v->at) ||
	    pl_file_dir_to_working(fs, up, &v->up))
		return -1;
	v->fovy_deg = (pl_q16)lround(fov * 65536);
	v->width = w;
	v->height = h;
	v->znear = (pl_q16)lround(zn * fs->scale * 65536.0);
	v->zfar = (pl_q16)lround(zf * fs->scale * 65536.0);
	return 0;
}

/* ---- ids against the exact ray cast ---- */

static void ids_vs_reference(const char *name, const char *a, const char *b)
{
	static const double eye[3] = { 6, -9, 6 }, at[3] = { 0, 0, 1 };
	pl_file_scene fs;
	pl_view v;
	rc_camera rc;
	rc_scene rs;
	rc_image ri;
	unsigned char *away = (unsigned char *)malloc((size_t)W * H);
	pl_render_opts o;
	frame f;
	pl_stats st;
	long n = 0, agree = 0, all = 0;
	int i, err;
	clock_t t0;
	memset(&f, 0, sizeof f);
	rc_scene_init(&rs);
	memset(&ri, 0, sizeof ri);
	if (!away || load(&fs, a, b)) {
		CHECK(0);
		free(away);
		return;
	}
	CHECK(world_view(&fs, eye, at, 40, W, H, 1, 60, &v) == 0);
	CHECK(rc_camera_from_view(&rc, &v) == 0 && rc_scene_from_pl(&rs, &fs.scene) == 0 &&
	      rc_render(&rs, &rc, &ri) == 0);
	rc_border_mask(&ri, away);
	pl_render_opts_default(&o);
	o.method = &pl_method_raytrace;
	t0 = clock();
	err = render(&fs.scene, &v, &o, PL_ORDER_RASTER, &f, &st);
	CHECK_MSG(err == 0, "%s: %s", name, pl_err_str(err));
	if (!err) {
		for (i = 0; i < W * H; i++) {
			all += f.id[i] != ri.px[i].id;
			if (!away[i])
				continue;
			n++;
			agree += f.id[i] == ri.px[i].id;
		}
		printf("  ids %-8s depth 0: agree on %.3f %% of %ld px away from borders (%ld px "
		       "differ over all %d), %lu rays, %lu covered, arena %zu bytes, %.2f s\n", name,
		       100.0 * (double)agree / (double)n, n, all, W * H, (unsigned long)st.fragments,
		       (unsigned long)st.covered, st.arena_peak, (double)(clock() - t0) / CLOCKS_PER_SEC);
		CHECK_MSG(n > 50000 && agree >= n * 0.999, "%s: %ld of %ld agree", name, agree, n);
		CHECK(st.framebuffer == 0);
	}
	frame_free(&f);
	rc_image_free(&ri);
	rc_scene_free(&rs);
	pl_file_scene_free(&fs);
	free(away);
}

static void test_ids(void)
{
	ids_vs_reference("teapot", "tests/data/teapot.bpt", NULL);
	ids_vs_reference("+floor", "tests/data/teapot.bpt", "tests/data/checker.obj");
}

/* ---- polygon normals: as the other methods interpolate them ---- */

/* A sphere of 12 x 24 quads (no vertex normals: averaged by the core). */
static int sphere_scene(pl_file_scene *fs)
{
	char *t = (char *)malloc(65536);
	size_t len = 0;
	pl_file_msg msg;
	int i, j, n = 12, err;
	if (!t)
		return -1;
	for (i = 0; i <= n; i++)
		for (j = 0; j < 2 * n; j++) {
			double th = PI * i / n, ph = PI * j / n;
			len += (size_t)snprintf(t + len, 65536 - len, "v %.9f %.9f %.9f\n",
			                        sin(th) * cos(ph), sin(th) * sin(ph), cos(th));
		}
	for (i = 0; i < n; i++)
		for (j = 0; j < 2 * n; j++) {
			int a = i * 2 * n + j + 1, b = i * 2 * n + (j + 1) % (2 * n) + 1;
			if (i == 0)
				len += (size_t)snprintf(t + len, 65536 - len, "f %d %d %d\n", a, b + 2 * n, a + 2 * n);
			else if (i == n - 1)
				len += (size_t)snprintf(t + len, 65536 - len, "f %d %d %d\n", a, b, a + 2 * n);
			else
				len += (size_t)snprintf(t + len, 65536 - len, "f %d %d %d %d\n", a, b, b + 2 * n,
				                        a + 2 * n);
		}
	pl_file_scene_init(fs);
	err = pl_file_scene_add_text(fs, "sphere.obj", t, len, PL_FILE_OBJ, &msg);
	if (!err)
		err = pl_file_scene_finish(fs, &msg);
	free(t);
	return err;
}

static void test_mesh_normals(void)
{
	static const double eye[3] = { 1.5, -2.2, 1.2 }, at[3] = { 0, 0, 0 };
	static const pl_shading modes[2] = { PL_SHADE_PHONG, PL_SHADE_FLAT };
	pl_file_scene fs;
	pl_view v;
	int mi;
	if (sphere_scene(&fs)) {
		CHECK(0);
		return;
	}
	CHECK(world_view(&fs, eye, at, 40, 160, 120, 1, 20, &v) == 0);
	for (mi = 0; mi < 2; mi++) {
		pl_render_opts o;
		frame a, b;
		long n = 0;
		double sum = 0, mx = 0;
		int i;
		memset(&a, 0, sizeof a);
		memset(&b, 0, sizeof b);
		pl_render_opts_default(&o);
		o.shading = modes[mi];
		o.method = &pl_method_raytrace;
		CHECK(render(&fs.scene, &v, &o, PL_ORDER_RASTER, &a, NULL) == 0);
		o.method = &pl_method_zbuffer;
		CHECK(render(&fs.scene, &v, &o, PL_ORDER_RASTER, &b, NULL) == 0);
		for (i = 0; a.id && b.id && i < 160 * 120; i++) {
			double dot = 0, la = 0, lb = 0, ang;
			int c;
			if (!a.id[i] || a.id[i] != b.id[i])
				continue;
			for (c = 0; c < 3; c++) {
				dot += (double)a.nrm[3 * i + c] * b.nrm[3 * i + c];
				la += (double)a.nrm[3 * i + c] * a.nrm[3 * i + c];
				lb += (double)b.nrm[3 * i + c] * b.nrm[3 * i + c];
			}
			dot /= sqrt(la * lb);
			ang = acos(dot > 1 ? 1 : dot < -1 ? -1 : dot) * 180 / PI;
			sum += ang;
			n++;
			if (ang > mx)
				mx = ang;
		}
		printf("  mesh normals (%s): ray tracer vs z-buffer over %ld px: mean %.3f, max %.3f deg\n",
		       mi ? "flat" : "phong", n, n ? sum / n : 0, mx);
		CHECK(n > 5000);
		CHECK_MSG(n && sum / n < (mi ? 0.01 : 0.5), "mean normal difference %.3f deg", n ? sum / n : 0);
		frame_free(&a);
		frame_free(&b);
	}
	pl_file_scene_free(&fs);
}

/* ---- a mirror sees the object ---- */

static void test_mirror(void)
{
	static const double eye[3] = { 7, -9, 5 }, at[3] = { 0, 0, 0.5 };
	pl_file_scene fs;
	pl_view v;
	rc_camera rc;
	rc_scene rs, rteapot;
	rc_image ri;
	pl_render_opts o;
	frame f;
	signed char *want = (signed char *)malloc((size_t)W * H);
	long n = 0, agree = 0, red = 0;
	uint32_t k;
	int i, x, y, err;
	memset(&f, 0, sizeof f);
	rc_scene_init(&rs);
	rc_scene_init(&rteapot);
	if (!want || load(&fs, "tests/data/teapot.bpt", "tests/data/checker.obj")) {
		CHECK(0);
		free(want);
		return;
	}
	/* the teapot red (ambient 1), the floor's two materials mirrors */
	pl_file_material(&fs.mat[0], 1, 0, 0, 0, 1, 0);
	for (k = 1; k < fs.nmat; k++) {
		pl_file_material(&fs.mat[k], 0, 0, 0, 0, 1, 0);
		fs.mat[k].reflect = PL_Q30_ONE;
	}
	CHECK(world_view(&fs, eye, at, 40, W, H, 1, 60, &v) == 0);
	CHECK(rc_camera_from_view(&rc, &v) == 0 && rc_scene_from_pl(&rs, &fs.scene) == 0 &&
	      rc_render(&rs, &rc, &ri) == 0);
	/* the teapot alone (ids 1..32) for the reflected rays */
	for (i = 0; i < rs.n; i++)
		if (rs.prim[i].kind == RC_PATCH)
			rc_scene_add_patch(&rteapot, rs.prim[i].id, &rs.prim[i].v[0][0]);
	for (i = 0; i < W * H; i++) {
		const rc_hit *h = &ri.px[i];
		want[i] = -1;
		if (h->kind == RC_POLY) {
			/* reflect the eye ray about the floor (z = const, normal +z) */
			double d[3], e[3], len = 0;
			rc_camera sc;
			rc_hit rh;
			double at2[3], up[3] = { 1, 0, 0 };
			int c;
			for (c = 0; c < 3; c++) {
				e[c] = h->p[c] - rc.eye[c];
				len += e[c] * e[c];
			}
			len = sqrt(len);
			for (c = 0; c < 3; c++)
				d[c] = e[c] / len;
			d[2] = -d[2];
			for (c = 0; c < 3; c++)
				at2[c] = h->p[c] + d[c];
			rc_camera_init(&sc, h->p, at2, up, 40, 1, 1, 1e-4, 0);
			want[i] = (signed char)rc_cast_ray(&rteapot, &sc, h->p, d, &rh);
		}
	}
	pl_render_opts_default(&o);
	o.method = &pl_method_raytrace;
	o.depth = 1;
	o.lighting.n = 0;
	o.lighting.ambient = PL_Q30_ONE;
	err = render(&fs.scene, &v, &o, PL_ORDER_RASTER, &f, NULL);
	CHECK_MSG(err == 0, "mirror: %s", pl_err_str(err));
	if (!err) {
		for (y = 1; y < H - 1; y++)
			for (x = 1; x < W - 1; x++) {
				int ok = 1, dx, dy, got;
				i = y * W + x;
				if (want[i] < 0)
					continue;
				for (dy = -1; dy <= 1; dy++)
					for (dx = -1; dx <= 1; dx++)
						ok &= want[i + dy * W + dx] == want[i];
				if (!ok)
					continue;
				got = f.rgb[3 * i] > 128 && f.rgb[3 * i + 1] < 64 && f.rgb[3 * i + 2] < 64;
				n++;
				red += want[i];
				agree += got == want[i];
			}
		printf("  mirror: floor pixels show the teapot where the exact reflected ray "
		       "meets it: %.3f %% of %ld px (%ld reflect the teapot)\n",
		       100.0 * (double)agree / (double)n, n, red);
		CHECK_MSG(n > 10000 && red > 1000 && agree >= n * 0.99, "mirror: %ld of %ld (red %ld)",
		          agree, n, red);
	}
	frame_free(&f);
	rc_image_free(&ri);
	rc_scene_free(&rs);
	rc_scene_free(&rteapot);
	pl_file_scene_free(&fs);
	free(want);
}

/* ---- total internal reflection ---- */

/* The prism, two panels, as OBJ text: world units, z up. The prism's long face
** (x = 0, the hypotenuse) faces -x; its right angle is at x = 1; it is 2 high
** in z. The eye at x = -6 looks along +x. */
static const char prism_obj[] =
	"v 0 -1 -1\nv 0 1 -1\nv 1 0 -1\nv 0 -1 1\nv 0 1 1\nv 1 0 1\n"
	"usemtl glass\n"
	"f 1 2 5 4\nf 2 3 6 5\nf 3 1 4 6\nf 1 3 2\nf 4 5 6\n"
	/* red panel behind the prism (x = 4), green panel behind the eye (x = -8) */
	"v 4 -5 -5\nv 4 5 -5\nv 4 5 5\nv 4 -5 5\n"
	"v -8 -5 -5\nv -8 5 -5\nv -8 5 5\nv -8 -5 5\n"
	"usemtl red\nf 7 8 9 10\nusemtl green\nf 11 12 13 14\n";
static const char prism_mtl[] =
	"newmtl glass\nKd 0 0 0\nKs 0\nd 0\nNi 1.5\n"
	"newmtl red\nKd 1 0 0\nKs 0\n"
	"newmtl green\nKd 0 1 0\nKs 0\n";

static void prism_centre(double ior, uint8_t out[3])
{
	char dir[] = "/tmp/pl_rt_XXXXXX", obj[64], mtl[64];
	pl_file_scene fs;
	pl_view v;
	pl_render_opts o;
	frame f;
	FILE *fp;
	uint32_t k;
	int err;
	static const double eye[3] = { -6, 0, 0 }, at[3] = { 0, 0, 0 };
	memset(&f, 0, sizeof f);
	out[0] = out[1] = out[2] = 0;
	if (!mkdtemp(dir)) {
		CHECK(0);
		return;
	}
	snprintf(obj, sizeof obj, "%s/prism.obj", dir);
	snprintf(mtl, sizeof mtl, "%s/prism.mtl", dir);
	fp = fopen(mtl, "w");
	if (fp) {
		fputs(prism_mtl, fp);
		fclose(fp);
	}
	fp = fopen(obj, "w");
	if (fp) {
		fputs("mtllib prism.mtl\n", fp);
		fputs(prism_obj, fp);
		fclose(fp);
	}
	err = load(&fs, obj, NULL);
	remove(obj);
	remove(mtl);
	remove(dir);
	CHECK(err == 0);
	if (err)
		return;
	for (k = 0; k < fs.nmat; k++)
		if (fs.mat[k].transmit > 0) {
			fs.mat[k].transmit = PL_Q30_ONE;
			fs.mat[k].ior = (pl_q16)lround(ior * 65536);
		}
	CHECK(world_view(&fs, eye, at, 20, 64, 48, 0.5, 30, &v) == 0);
	pl_render_opts_default(&o);
	o.method = &pl_method_raytrace;
	o.depth = 6;
	o.lighting.n = 0;
	o.lighting.ambient = PL_Q30_ONE;
	err = render(&fs.scene, &v, &o, PL_ORDER_RASTER, &f, NULL);
	CHECK_MSG(err == 0, "prism: %s", pl_err_str(err));
	if (!err)
		memcpy(out, f.rgb + 3 * (24 * 64 + 32), 3);
	frame_free(&f);
	pl_file_scene_free(&fs);
}

static void test_prism(void)
{
	uint8_t a[3], b[3];
	prism_centre(1.5, a);
	prism_centre(1.0, b);
	printf("  prism: centre pixel with ior 1.5 (%d, %d, %d): total internal reflection "
	       "twice, back onto the green panel; with ior 1 (%d, %d, %d): straight through onto "
	       "the red one\n", a[0], a[1], a[2], b[0], b[1], b[2]);
	CHECK_MSG(a[1] > 200 && a[0] < 40 && a[2] < 40, "ior 1.5: (%d, %d, %d)", a[0], a[1], a[2]);
	CHECK_MSG(b[0] > 200 && b[1] < 40 && b[2] < 40, "ior 1: (%d, %d, %d)", b[0], b[1], b[2]);
}

/* ---- interlaced == raster ---- */

static void test_order(void)
{
	static const double eye[3] = { 6, -9, 6 }, at[3] = { 0, 0, 1 };
	pl_file_scene fs;
	pl_view v;
	pl_render_opts o;
	frame a, b;
	memset(&a, 0, sizeof a);
	memset(&b, 0, sizeof b);
	if (load(&fs, "tests/data/teapot.bpt", "tests/data/checker.obj")) {
		CHECK(0);
		return;
	}
	fs.mat[0].reflect = PL_Q30_ONE / 2;
	CHECK(world_view(&fs, eye, at, 40, 96, 72, 1, 60, &v) == 0);
	pl_render_opts_default(&o);
	o.method = &pl_method_raytrace;
	o.depth = 3;
	o.shadows = &pl_shadows_williams;
	CHECK(render(&fs.scene, &v, &o, PL_ORDER_RASTER, &a, NULL) == 0);
	CHECK(render(&fs.scene, &v, &o, PL_ORDER_INTERLACED, &b, NULL) == 0);
	CHECK(a.rgb && b.rgb && memcmp(a.rgb, b.rgb, 96 * 72 * 3) == 0);
	CHECK(a.id && b.id && memcmp(a.id, b.id, 96 * 72 * sizeof *a.id) == 0);
	frame_free(&a);
	frame_free(&b);
	/* the method is found by name, and is never the default */
	CHECK(pl_method_find("raytrace") == &pl_method_raytrace);
	CHECK(pl_method_for_scene(&fs.scene) != &pl_method_raytrace);
	pl_file_scene_free(&fs);
}

/* ---- antialiasing ---- */

static void test_aa(void)
{
	static const double eye[3] = { 6, -9, 6 }, at[3] = { 0, 0, 1 };
	pl_file_scene fs;
	pl_view v;
	pl_render_opts o;
	frame a, b, c;
	long away = 0, same_id = 0, close = 0, mid = 0;
	int x, y;
	memset(&a, 0, sizeof a);
	memset(&b, 0, sizeof b);
	memset(&c, 0, sizeof c);
	if (load(&fs, "tests/data/teapot.bpt", "tests/data/checker.obj")) {
		CHECK(0);
		return;
	}
	CHECK(world_view(&fs, eye, at, 40, 120, 90, 1, 60, &v) == 0);
	pl_render_opts_default(&o);
	o.method = &pl_method_raytrace;
	CHECK(render(&fs.scene, &v, &o, PL_ORDER_RASTER, &a, NULL) == 0);
	o.aa = 4;
	CHECK(render(&fs.scene, &v, &o, PL_ORDER_RASTER, &b, NULL) == 0);
	CHECK(render(&fs.scene, &v, &o, PL_ORDER_INTERLACED, &c, NULL) == 0);
	for (y = 1; a.id && b.id && y < 89; y++)
		for (x = 1; x < 119; x++) {
			int i = y * 120 + x, dx, dy, inner = 1, k, d = 0;
			for (dy = -1; dy <= 1; dy++)
				for (dx = -1; dx <= 1; dx++)
					inner &= a.id[i + dy * 120 + dx] == a.id[i];
			for (k = 0; k < 3; k++) {
				int e = abs((int)a.rgb[3 * i + k] - (int)b.rgb[3 * i + k]);
				if (e > d)
					d = e;
			}
			if (!inner) {
				/* on an id border: some pixel gets a colour strictly between */
				mid += d > 8;
				continue;
			}
			away++;
			same_id += a.id[i] == b.id[i];
			close += d <= 12;
		}
	printf("  aa 4: away from id borders %ld px, ids equal on %ld, colour within 12/255 on "
	       "%ld; %ld border px changed by antialiasing\n", away, same_id, close, mid);
	CHECK(away > 5000 && same_id == away);
	CHECK(close >= away * 0.995);
	CHECK(mid > 100);
	CHECK(b.rgb && c.rgb && memcmp(b.rgb, c.rgb, 120 * 90 * 3) == 0);
	frame_free(&a);
	frame_free(&b);
	frame_free(&c);
	pl_file_scene_free(&fs);
}

/* ---- the command line ---- */

/* Runs $PL_BIN/plrender (default build/bin) with args; its exit status. */
static int plrender(const char *args)
{
	const char *bin = getenv("PL_BIN");
	char cmd[1024];
	int st;
	snprintf(cmd, sizeof cmd, "%s/plrender %s >/dev/null 2>/tmp/pl_rt_cli.txt",
	         bin && *bin ? bin : "build/bin", args);
	st = system(cmd);
	return st != -1 && WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void test_cli(void)
{
	const char *bin = getenv("PL_BIN");
	char path[512];
	FILE *f;
	snprintf(path, sizeof path, "%s/plrender", bin && *bin ? bin : "build/bin");
	f = fopen(path, "rb");
	if (!f) {
		printf("  cli: %s not built, skipped\n", path);
		return;
	}
	fclose(f);
	/* every new option, through to a picture */
	CHECK_EQ(plrender("tests/data/teapot.bpt tests/data/checker.obj --size 48x36 --algo raytrace "
	                  "--depth 2 --shadows volume --material 0.2,0.2,0.2,0.5,40,0.5,0.3,1.4 "
	                  "--reflect 0.1 --ior 1.3 --id-out /tmp/pl_rt_cli.pgm -o /tmp/pl_rt_cli.png"), 0);
	CHECK_EQ(plrender("tests/data/teapot.bpt tests/data/floor.obj --size 48x36 --shadows williams "
	                  "--shadow-map 128x96 --shadow-bias 0.01 --pcf 3 -o /tmp/pl_rt_cli.png"), 0);
	CHECK_EQ(plrender("tests/data/teapot.bpt tests/data/floor.obj --size 48x36 --algo zbuffer "
	                  "--shadows volume --point-light -6,-3,8 -o /tmp/pl_rt_cli.png"), 0);
	CHECK_EQ(plrender("--size 48x36 --shadows none -o /tmp/pl_rt_cli.png"), 0);
	/* bad values are usage errors */
	CHECK_EQ(plrender("--shadows soft"), 2);
	CHECK_EQ(plrender("--shadow-map 0x4"), 2);
	CHECK_EQ(plrender("--shadow-bias -1"), 2);
	CHECK_EQ(plrender("--pcf 16"), 2);
	CHECK_EQ(plrender("--depth 17"), 2);
	CHECK_EQ(plrender("--reflect 1.5"), 2);
	CHECK_EQ(plrender("--ior 0.5"), 2);
	CHECK_EQ(plrender("--material 1,1,1,0,1,0,0,0.5"), 2);
	CHECK_EQ(plrender("--algo nosuch"), 2);
	remove("/tmp/pl_rt_cli.png");
	remove("/tmp/pl_rt_cli.pgm");
	remove("/tmp/pl_rt_cli.txt");
}

int main(void)
{
	RUN(test_ids);
	RUN(test_mesh_normals);
	RUN(test_mirror);
	RUN(test_prism);
	RUN(test_order);
	RUN(test_aa);
	RUN(test_cli);
	return pl_test_report();
}
