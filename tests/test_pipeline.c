/* The pixel pipeline: emission orders, port call protocol, interlaced == raster,
** the z-buffer fill rule (each pixel of a shared edge exactly once), errors from
** the port, arena sizing. Scenes are built here, so nothing depends on loaders. */
#include <stdlib.h>
#include <string.h>
#include "pltest.h"
#include "patchline.h"
#include "patchline/mem.h"
#include "patchline/file.h"

#define W 64
#define H 48

/* ---- a recording port ---- */
typedef struct rec {
	int32_t rows[H];
	int nrows, begins, ends, fields[4], nfields, fail_at;
	uint8_t frame[H][W * 4];
} rec;

static int rec_begin(void *ctx, const pl_frame_info *fi)
{
	rec *r = ctx;
	r->begins++;
	return fi->width == W && fi->height == H ? 0 : PL_ERR_ARG;
}

static int rec_line(void *ctx, int32_t y, const uint8_t *px, size_t n)
{
	rec *r = ctx;
	if (r->nrows == r->fail_at)
		return PL_ERR_DEVICE;
	if (r->nrows < H)
		r->rows[r->nrows] = y;
	r->nrows++;
	if (y >= 0 && y < H && n <= sizeof r->frame[0])
		memcpy(r->frame[y], px, n);
	return 0;
}

static int rec_field(void *ctx, int field)
{
	rec *r = ctx;
	if (r->nfields < 4)
		r->fields[r->nfields] = field * 1000 + r->nrows;
	r->nfields++;
	return 0;
}

static int rec_end(void *ctx)
{
	((rec *)ctx)->ends++;
	return 0;
}

static const pl_port_ops rec_ops = { rec_begin, rec_line, NULL, rec_field, rec_end };

/* ---- scenes ---- */
static pl_material mat;
static pl_patch bump;
static pl_patchset bump_set;
static pl_object bump_obj;
static pl_scene bump_scene;

static void make_bump(void)
{
	int i, j;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			double x = -3 + 2.0 * i, y = -3 + 2.0 * j;
			double z = (i == 1 || i == 2) && (j == 1 || j == 2) ? 3.0 : 0.0;
			bump.b[i][j] = pl_vec3_make((pl_q16)(x * 65536), (pl_q16)(y * 65536), (pl_q16)(z * 65536));
		}
	pl_material_default(&mat);
	bump_set.patch = &bump;
	bump_set.n = 1;
	bump_obj.patches = &bump_set;
	bump_scene.obj = &bump_obj;
	bump_scene.nobj = 1;
	bump_scene.mat = &mat;
	bump_scene.nmat = 1;
	pl_scene_bounds(&bump_scene, &bump_scene.lo, &bump_scene.hi);
}

/* a square grid of G x G cells, two triangles each, jittered vertices, facing +z */
#define G 9
static pl_vec3 gpos[(G + 1) * (G + 1)];
static uint32_t gidx[G * G * 6], gstart[G * G * 2 + 1];
static pl_mesh gmesh;
static pl_object gobj;
static pl_scene gscene;

static void make_grid(unsigned seed)
{
	int i, j, f = 0;
	srand(seed);
	for (i = 0; i <= G; i++)
		for (j = 0; j <= G; j++) {
			double x = -4 + 8.0 * i / G, y = -4 + 8.0 * j / G;
			if (i > 0 && i < G && j > 0 && j < G) {
				x += (rand() / (double)RAND_MAX - 0.5) * 0.5;
				y += (rand() / (double)RAND_MAX - 0.5) * 0.5;
			}
			gpos[i * (G + 1) + j] = pl_vec3_make((pl_q16)(x * 65536), (pl_q16)(y * 65536), 0);
		}
	for (i = 0; i < G; i++)
		for (j = 0; j < G; j++) {
			uint32_t a = (uint32_t)(i * (G + 1) + j), b = a + G + 1, c = b + 1, d = a + 1;
			uint32_t t[6] = { a, b, c, a, c, d };
			memcpy(&gidx[f * 3], t, sizeof t);
			f += 2;
		}
	for (i = 0; i <= G * G * 2; i++)
		gstart[i] = (uint32_t)(3 * i);
	pl_material_default(&mat);
	gmesh.pos = gpos;
	gmesh.npos = (G + 1) * (G + 1);
	gmesh.face_start = gstart;
	gmesh.vidx = gidx;
	gmesh.nface = G * G * 2;
	gobj.mesh = &gmesh;
	gscene.obj = &gobj;
	gscene.nobj = 1;
	gscene.mat = &mat;
	gscene.nmat = 1;
	pl_scene_bounds(&gscene, &gscene.lo, &gscene.hi);
}

static void front_view(pl_view *v, double dist)
{
	memset(v, 0, sizeof *v);
	v->eye = pl_vec3_make(0, 0, (pl_q16)(dist * 65536));
	v->at = pl_vec3_make(0, 0, 0);
	v->up = pl_vec3_make(0, PL_Q16_ONE, 0);
	v->fovy_deg = PL_Q16(60);
	v->width = W;
	v->height = H;
}

static int render_rec(const pl_scene *s, const pl_view *v, const pl_method *m, pl_format f,
                      pl_order o, pl_dither d, rec *r, pl_stats *st)
{
	static unsigned char buf[4 << 20];
	pl_arena a;
	pl_port port;
	pl_render_opts opts;
	memset(r, 0, sizeof *r);
	r->fail_at = -1;
	port.ops = &rec_ops;
	port.ctx = r;
	port.format = f;
	port.order = o;
	port.line_buffers = 1;
	pl_render_opts_default(&opts);
	opts.method = m;
	opts.dither = d;
	pl_arena_init(&a, buf, sizeof buf);
	return pl_render(s, v, &opts, &port, &a, st);
}

static void test_orders(void)
{
	pl_view v;
	rec r;
	int k;
	front_view(&v, 12);
	CHECK_EQ(render_rec(&bump_scene, &v, &pl_method_catmull, PL_FMT_RGB888, PL_ORDER_RASTER,
	                    PL_DITHER_DEFAULT, &r, NULL), 0);
	CHECK_EQ(r.nrows, H);
	for (k = 0; k < H; k++)
		CHECK_EQ(r.rows[k], k);
	CHECK(r.begins == 1 && r.ends == 1 && r.nfields == 1 && r.fields[0] == H);
	CHECK_EQ(render_rec(&bump_scene, &v, &pl_method_catmull, PL_FMT_RGB888, PL_ORDER_INTERLACED,
	                    PL_DITHER_DEFAULT, &r, NULL), 0);
	for (k = 0; k < H; k++)
		CHECK_EQ(r.rows[k], k < H / 2 ? 2 * k : 2 * (k - H / 2) + 1);
	CHECK(r.nfields == 2 && r.fields[0] == H / 2 && r.fields[1] == 1000 + H);
	CHECK_EQ(render_rec(&bump_scene, &v, &pl_method_catmull, PL_FMT_RGB888,
	                    PL_ORDER_INTERLACED_BOTTOM, PL_DITHER_DEFAULT, &r, NULL), 0);
	for (k = 0; k < H; k++)
		CHECK_EQ(r.rows[k], k < H / 2 ? 2 * k + 1 : 2 * (k - H / 2));
}

/* every order gives the same bytes, for every method and every dither but diffusion */
static void test_interlaced_same(void)
{
	static const pl_format fmts[] = { PL_FMT_RGB888, PL_FMT_RGB565, PL_FMT_MONO1, PL_FMT_GRAY4, PL_FMT_YUYV };
	static rec a, b, c;
	pl_view v;
	unsigned i, m;
	front_view(&v, 12);
	for (m = 0; m < 2; m++) {
		const pl_method *meth = m ? &pl_method_catmull : &pl_method_zbuffer;
		for (i = 0; i < sizeof fmts / sizeof fmts[0]; i++) {
			CHECK_EQ(render_rec(&bump_scene, &v, meth, fmts[i], PL_ORDER_RASTER, PL_DITHER_DEFAULT, &a, NULL), 0);
			CHECK_EQ(render_rec(&bump_scene, &v, meth, fmts[i], PL_ORDER_INTERLACED, PL_DITHER_DEFAULT, &b, NULL), 0);
			CHECK_EQ(render_rec(&bump_scene, &v, meth, fmts[i], PL_ORDER_INTERLACED_BOTTOM, PL_DITHER_DEFAULT, &c, NULL), 0);
			CHECK_MSG(memcmp(a.frame, b.frame, sizeof a.frame) == 0, "%s format %u top", meth == &pl_method_catmull ? "catmull" : "zbuffer", i);
			CHECK_MSG(memcmp(a.frame, c.frame, sizeof a.frame) == 0, "format %u bottom", i);
		}
	}
	/* the image is not blank */
	{
		int y, x, lit = 0;
		for (y = 0; y < H; y++)
			for (x = 0; x < W * 3; x++)
				lit += a.frame[y][x] != 0;
		CHECK(lit > 100);
	}
}

/* shared edges: coplanar triangles tiling a square cover each pixel exactly once */
static void test_fill_rule(void)
{
	unsigned seed;
	for (seed = 1; seed <= 20; seed++) {
		pl_view v;
		pl_stats st;
		rec r;
		make_grid(seed);
		front_view(&v, 5.0 + seed * 0.37);
		CHECK_EQ(render_rec(&gscene, &v, &pl_method_zbuffer, PL_FMT_RGB888, PL_ORDER_RASTER,
		                    PL_DITHER_NONE, &r, &st), 0);
		CHECK_MSG(st.fragments == st.covered, "seed %u: %u fragments for %u covered pixels",
		          seed, st.fragments, st.covered);
		CHECK(st.covered > 500);
	}
}

static void test_port_error_and_arena(void)
{
	pl_view v;
	rec r;
	pl_port port;
	pl_render_opts opts;
	pl_arena a;
	pl_stats st;
	size_t need = 0;
	static unsigned char buf[1 << 20];
	front_view(&v, 12);
	/* an error from the port aborts the frame and is returned; no frame_end */
	memset(&r, 0, sizeof r);
	r.fail_at = 5;
	port.ops = &rec_ops;
	port.ctx = &r;
	port.format = PL_FMT_RGB565;
	port.order = PL_ORDER_RASTER;
	port.line_buffers = 1;
	pl_render_opts_default(&opts);
	opts.method = &pl_method_catmull;
	pl_arena_init(&a, buf, sizeof buf);
	CHECK_EQ(pl_render(&bump_scene, &v, &opts, &port, &a, &st), PL_ERR_DEVICE);
	CHECK_EQ(r.ends, 0);
	CHECK_EQ(a.top, 0);
	/* arena sizing: the computed size works, one short of the peak fails cleanly */
	r.fail_at = -1;
	CHECK_EQ(pl_render_arena_bytes(&bump_scene, &v, &opts, &port, &need), 0);
	CHECK(need > 0 && need <= sizeof buf);
	CHECK(need <= PL_CATMULL_ARENA_BYTES(W, H));
	pl_arena_init(&a, buf, need);
	CHECK_EQ(pl_render(&bump_scene, &v, &opts, &port, &a, &st), 0);
	CHECK(st.arena_peak <= need);
	pl_arena_init(&a, buf, st.arena_peak - 1);
	CHECK_EQ(pl_render(&bump_scene, &v, &opts, &port, &a, &st), PL_ERR_NOMEM);
	CHECK(st.arena_short > 0);
	opts.method = &pl_method_zbuffer;
	opts.aux = NULL;
	CHECK_EQ(pl_render_arena_bytes(&bump_scene, &v, &opts, &port, &need), 0);
	CHECK(need <= PL_ZBUFFER_ARENA_BYTES(W, H, 8));
	opts.method = &pl_method_catmull;
	/* bad arguments */
	pl_arena_init(&a, buf, sizeof buf);
	opts.method = NULL;
	CHECK_EQ(pl_render(&bump_scene, &v, &opts, &port, &a, NULL), PL_ERR_ARG);
	opts.method = &pl_method_zbuffer;
	v.width = 0;
	CHECK_EQ(pl_render(&bump_scene, &v, &opts, &port, &a, NULL), PL_ERR_ARG);
	front_view(&v, 12);
	v.at = v.eye;
	CHECK_EQ(pl_render(&bump_scene, &v, &opts, &port, &a, NULL), PL_ERR_GEOM);
	front_view(&v, 12);
	v.up = pl_vec3_make(0, 0, PL_Q16_ONE);   /* parallel to the view direction */
	CHECK_EQ(pl_render(&bump_scene, &v, &opts, &port, &a, NULL), PL_ERR_GEOM);
}

/* the memory port: stride and formats */
static void test_mem_port(void)
{
	static uint8_t fb[H][W * 4 + 16];
	pl_mem m;
	pl_port port;
	pl_view v;
	pl_render_opts opts;
	pl_arena a;
	static unsigned char buf[1 << 20];
	CHECK_EQ(pl_mem_init(&m, fb, sizeof fb[0], W, H, PL_FMT_XRGB8888, PL_ORDER_INTERLACED, &port), 0);
	CHECK_EQ(pl_mem_init(&m, fb, 10, W, H, PL_FMT_XRGB8888, PL_ORDER_RASTER, &port), PL_ERR_ARG);
	CHECK_EQ(pl_mem_init(&m, fb, sizeof fb[0], W, H, PL_FMT_XRGB8888, PL_ORDER_INTERLACED, &port), 0);
	front_view(&v, 12);
	pl_render_opts_default(&opts);
	opts.method = &pl_method_catmull;
	pl_arena_init(&a, buf, sizeof buf);
	memset(fb, 0x55, sizeof fb);
	CHECK_EQ(pl_render(&bump_scene, &v, &opts, &port, &a, NULL), 0);
	CHECK_EQ(m.lines, H);
	CHECK_EQ(m.frames, 1);
	CHECK_EQ(fb[0][W * 4], 0x55);          /* stride padding untouched */
	CHECK_EQ(fb[0][3], 0xFF);              /* X byte of xrgb8888 */
}

/* no cracks: the diced teapot has no background pixel enclosed by surface */
typedef struct idimg { int w, h; uint16_t *id; } idimg;

static void keep_ids(void *ctx, int32_t y, const pl_aux_line *l)
{
	idimg *im = ctx;
	memcpy(im->id + (size_t)y * (size_t)im->w, l->id, (size_t)im->w * sizeof(uint16_t));
}

static void test_no_cracks(void)
{
	static const char *const path[] = { "tests/data/teapot.bpt" };
	static const unsigned dice[] = { 3, 8, 16 };
	pl_file_scene fs;
	pl_file_msg msg;
	unsigned d;
	pl_file_scene_init(&fs);
	CHECK_EQ(pl_file_load(&fs, path, 1, &msg), 0);
	for (d = 0; d < 4; d++) {
		enum { IW = 480, IH = 360 };
		static uint8_t fb[IH][IW * 3];
		static uint16_t ids[IW * IH];
		static unsigned char buf[16 << 20];
		idimg im = { IW, IH, ids };
		double eye[3] = { 0, -8, 4 }, at[3] = { 0, 0, 1.2 };
		pl_view v;
		pl_render_opts o;
		pl_port port;
		pl_mem m;
		pl_arena a;
		int x, y, holes = 0, covered = 0;
		memset(&v, 0, sizeof v);
		CHECK_EQ(pl_file_point_to_working(&fs, eye, &v.eye), 0);
		CHECK_EQ(pl_file_point_to_working(&fs, at, &v.at), 0);
		v.up = pl_vec3_make(0, 0, PL_Q16_ONE);
		v.fovy_deg = PL_Q16(35);
		v.width = IW;
		v.height = IH;
		pl_render_opts_default(&o);
		o.method = d < 3 ? &pl_method_zbuffer : &pl_method_catmull;
		o.dice = d < 3 ? dice[d] : 8;
		o.aux = keep_ids;
		o.aux_ctx = &im;
		pl_mem_init(&m, fb, sizeof fb[0], IW, IH, PL_FMT_RGB888, PL_ORDER_RASTER, &port);
		pl_arena_init(&a, buf, sizeof buf);
		CHECK_EQ(pl_render(&fs.scene, &v, &o, &port, &a, NULL), 0);
		for (y = 1; y + 1 < IH; y++)
			for (x = 1; x + 1 < IW; x++) {
				const uint16_t *p = ids + y * IW + x;
				covered += *p != 0;
				if (!*p && p[-1] && p[1] && p[-IW] && p[IW])
					holes++;
			}
		CHECK_MSG(holes == 0, "%s dice %u: %d pinholes", d < 3 ? "zbuffer" : "catmull", o.dice, holes);
		CHECK(covered > 50000);
	}
	pl_file_scene_free(&fs);
}


/* Watkins' spans packed straight into the output line (PL_M_DIRECT: no colour
** line) give the bytes and figures of the colour-line path, which a frame with
** aux takes; the double-buffered port gets its sync calls and its error. */
static void aux_nop(void *ctx, int32_t y, const pl_aux_line *al)
{
	(void)ctx;
	(void)y;
	(void)al;
}

static int nsync, sync_fail;
static int rec_sync(void *ctx)
{
	(void)ctx;
	return ++nsync == sync_fail ? PL_ERR_DEVICE : 0;
}

static const pl_port_ops rec_sync_ops = { rec_begin, rec_line, rec_sync, rec_field, rec_end };

static int render_direct_d(const pl_scene *s, pl_format f, pl_dither d, pl_order o, int with_aux,
                           unsigned nbuf, pl_shading sh, rec *r, pl_stats *st)
{
	static unsigned char buf[4 << 20];
	pl_arena a;
	pl_port port;
	pl_render_opts opts;
	pl_view v;
	front_view(&v, 12);
	memset(r, 0, sizeof *r);
	r->fail_at = -1;
	port.ops = nbuf == 2 ? &rec_sync_ops : &rec_ops;
	port.ctx = r;
	port.format = f;
	port.order = o;
	port.line_buffers = nbuf;
	pl_render_opts_default(&opts);
	opts.method = &pl_method_watkins;
	opts.shading = sh;
	opts.dither = d;
	opts.background[0] = 3000;
	opts.background[1] = 20000;
	opts.background[2] = 32768;
	if (with_aux)
		opts.aux = aux_nop;
	pl_arena_init(&a, buf, sizeof buf);
	return pl_render(s, &v, &opts, &port, &a, st);
}

static int render_direct(const pl_scene *s, pl_format f, pl_order o, int with_aux, unsigned nbuf,
                         pl_shading sh, rec *r, pl_stats *st)
{
	return render_direct_d(s, f, PL_DITHER_NONE, o, with_aux, nbuf, sh, r, st);
}

static void test_direct_pack(void)
{
	static rec r0, r1;
	/* the ordered dither is a function of (x, y): its formats pack spans too
	** (sub-byte ones sharing bytes between spans and the background) */
	static const pl_format fmts[] = { PL_FMT_RGB888, PL_FMT_BGR888, PL_FMT_XRGB8888,
	                                  PL_FMT_XBGR8888, PL_FMT_RGB565, PL_FMT_GRAY8,
	                                  PL_FMT_RGB565BE, PL_FMT_GRAY4, PL_FMT_MONO1,
	                                  PL_FMT_RGB332 };
	static const pl_shading shs[] = { PL_SHADE_GOURAUD, PL_SHADE_FLAT };
	static const pl_dither dis[] = { PL_DITHER_NONE, PL_DITHER_ORDERED };
	const pl_scene *scenes[2];
	pl_stats s0, s1;
	unsigned i, k, q, d;
	int y;
	make_grid(7);
	scenes[0] = &gscene;
	scenes[1] = &bump_scene;
	for (q = 0; q < 8; q++)   /* scene, shading, dither */
		for (i = 0; i < sizeof fmts / sizeof fmts[0]; i++) {
			int same = 1;
			k = (q >> 1) & 1;
			d = q & 1;
			CHECK_EQ(render_direct_d(scenes[q >> 2], fmts[i], dis[d], PL_ORDER_RASTER, 1, 1, shs[k],
			                         &r0, &s0), 0);
			CHECK_EQ(render_direct_d(scenes[q >> 2], fmts[i], dis[d],
			                         i & 1 ? PL_ORDER_INTERLACED : PL_ORDER_RASTER, 0, 1 + (i & 1),
			                         shs[k], &r1, &s1), 0);
			for (y = 0; y < H; y++)
				if (memcmp(r0.frame[y], r1.frame[y], sizeof r0.frame[y]))
					same = 0;
			CHECK(same);
			CHECK_EQ(s0.covered, s1.covered);
			CHECK(s0.covered > 100 && s0.covered < W * H);
			CHECK_EQ(r1.nrows, H);
			/* no colour line: 8 bytes a pixel less */
			CHECK(s1.arena_peak + 8 * W <= s0.arena_peak);
		}
	/* two line buffers: sync before a buffer is reused, its error ends the frame */
	nsync = 0;
	sync_fail = 0;
	CHECK_EQ(render_direct(&gscene, PL_FMT_RGB888, PL_ORDER_RASTER, 0, 2, PL_SHADE_GOURAUD, &r1, &s1), 0);
	CHECK_EQ(nsync, H - 2);
	nsync = 0;
	sync_fail = 5;
	CHECK_EQ(render_direct(&gscene, PL_FMT_RGB888, PL_ORDER_RASTER, 0, 2, PL_SHADE_GOURAUD, &r1, &s1),
	         PL_ERR_DEVICE);
	CHECK_EQ(r1.ends, 0);
	CHECK(r1.nrows < H);
}

int main(void)
{
	make_bump();
	RUN(test_orders);
	RUN(test_interlaced_same);
	RUN(test_fill_rule);
	RUN(test_port_error_and_arena);
	RUN(test_mem_port);
	RUN(test_no_cracks);
	RUN(test_direct_pack);
	return pl_test_report();
}
