/* The parametric-surface scan-line methods (Coviak 1981, ch. 5 and 6: blinn,
** whitted, pixel, blend, hybrid) measured against the exact double-precision
** ray cast (tests/common/raycast.c), which sees exactly the Q16.16 geometry and
** camera the core sees.
**
** Scenes: the tea set (tests/data/teapot.bpt, teacup.bpt, teaspoon.bpt via the file port) with the
** foundation's camera for the teapot (eye (0, -8, 4), at (0, 0, 1.2), up z,
** fovy 35, 320x240) and fitted views for the teacup and teaspoon; a mixed
** patch + polygon scene; hand-made degenerate, edge-on, behind-the-eye and
** off-screen patches.
**
** Figures (printed, so they can be quoted):
**   agreement  pixels away from borders (3x3 of one id in the exact image) where
**              the render's id equals the reference's, over surface pixels
**   coverage   over the union of covered pixel centres (either image), the
**              share where both agree that the centre is covered or not
**   normals    angle to the exact surface normal where the ids agree away from
**              borders: mean, 99th percentile, max
**   silhouette mean distance (pixels) from a coverage mismatch to the nearest
**              pixel where the reference changes coverage (0 when none)
** Asserted: the targets for pixel and hybrid --tol 0.1 on the teapot at
** 320x240 (agreement >= 99.9 %, mean <= 0.1 deg, p99 <= 0.5 deg, coverage >=
** 99.8 %), hybrid's blending error against pixel's normals below the tolerance,
** blinn and whitted within 2 deg mean, interlaced == raster bytes, the arena.
** Under AddressSanitizer the secondary scenes use smaller images; the teapot
** acceptance figures always run at 320x240.
** PL_DEBUG_DIR=dir writes each comparison's mismatch images there.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <time.h>
#include "pltest.h"
#include "patchline.h"
#include "patchline/mem.h"
#include "patchline/file.h"
#include "common/raycast.h"

#if defined(__SANITIZE_ADDRESS__)
#define SMALL 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SMALL 1
#endif
#endif
#ifndef SMALL
#define SMALL 0
#endif

/* ---- capture ------------------------------------------------------------------ */

typedef struct capture {
	int width, height;
	uint16_t *id;
	int16_t *nrm;
	pl_depth *depth;
	double *st;
	int *seen;
} capture;

static int cap_init(capture *c, int w, int h)
{
	memset(c, 0, sizeof *c);
	c->width = w;
	c->height = h;
	c->id = calloc((size_t)w * (size_t)h, sizeof *c->id);
	c->nrm = calloc((size_t)w * (size_t)h * 3, sizeof *c->nrm);
	c->depth = calloc((size_t)w * (size_t)h, sizeof *c->depth);
	c->st = calloc((size_t)w * (size_t)h * 2, sizeof *c->st);
	c->seen = calloc((size_t)h, sizeof *c->seen);
	return c->id && c->nrm && c->depth && c->st && c->seen ? 0 : -1;
}

static void cap_free(capture *c)
{
	free(c->id);
	free(c->nrm);
	free(c->depth);
	free(c->st);
	free(c->seen);
	memset(c, 0, sizeof *c);
}

static void cap_line(void *ctx, int32_t y, const pl_aux_line *l)
{
	capture *c = ctx;
	int32_t x;
	if (y < 0 || y >= c->height || l->width != c->width)
		return;
	c->seen[y]++;
	for (x = 0; x < l->width; x++) {
		size_t i = (size_t)y * (size_t)c->width + (size_t)x;
		c->id[i] = l->id[x];
		c->depth[i] = l->depth[x];
		c->nrm[3 * i] = l->nrm[3 * x];
		c->nrm[3 * i + 1] = l->nrm[3 * x + 1];
		c->nrm[3 * i + 2] = l->nrm[3 * x + 2];
		c->st[2 * i] = l->st ? l->st[2 * x] / 1073741824.0 : NAN;
		c->st[2 * i + 1] = l->st ? l->st[2 * x + 1] / 1073741824.0 : NAN;
	}
}

/* Options of one render. */
typedef struct ropts {
	const char *algo;
	double tol;             /* hybrid --tol, 0 = default */
	unsigned order;         /* blend/hybrid --blend-order, 0 = default */
	unsigned curves;        /* whitted --curves */
	unsigned aa;
	unsigned dice;          /* polygon methods, 0 = default */
	pl_shading shade;       /* 0 = default */
	pl_order porder;
	pl_format fmt;
	int aux;                /* capture with (s, t) */
} ropts;

static int render(const pl_scene *sc, const pl_view *v, const ropts *ro, capture *cap,
                  uint8_t *frame, pl_stats *st)
{
	pl_render_opts o;
	pl_mem mem;
	pl_port port;
	pl_arena arena;
	pl_format fmt = ro->fmt ? ro->fmt : PL_FMT_RGB888;
	size_t stride = pl_format_line_bytes(fmt, v->width), bytes = 0;
	uint8_t *fb = frame;
	void *abuf;
	int err;
	if (!fb && !(fb = malloc(stride * (size_t)v->height)))
		return PL_ERR_NOMEM;
	err = pl_mem_init(&mem, fb, stride, v->width, v->height, fmt, ro->porder, &port);
	pl_render_opts_default(&o);
	o.method = pl_method_find(ro->algo);
	if (!o.method)
		err = PL_ERR_ARG;
	o.tol_deg = (pl_q16)lround(ro->tol * 65536.0);
	o.blend_order = ro->order;
	o.curves = ro->curves;
	if (ro->aa)
		o.aa = ro->aa;
	if (ro->dice)
		o.dice = ro->dice;
	if (ro->shade)
		o.shading = ro->shade;
	if (cap) {
		o.aux = cap_line;
		o.aux_ctx = cap;
		o.need_st = ro->aux;
	}
	if (!err)
		err = pl_render_arena_bytes(sc, v, &o, &port, &bytes);
	abuf = err ? NULL : malloc(bytes ? bytes : 1);
	if (!err && !abuf)
		err = PL_ERR_NOMEM;
	if (!err) {
		pl_arena_init(&arena, abuf, bytes);
		err = pl_render(sc, v, &o, &port, &arena, st);
	}
	free(abuf);
	if (fb != frame)
		free(fb);
	return err;
}

/* ---- scenes ------------------------------------------------------------------- */

static int load(pl_file_scene *fs, const char *const *paths, unsigned n)
{
	pl_file_msg msg;
	int err;
	pl_file_scene_init(fs);
	err = pl_file_load(fs, paths, n, &msg);
	if (err)
		printf("  cannot load %s: %s\n", paths[0], msg.text);
	return err;
}

/* A view in world units mapped to fs's working space; near / far given so the
** reference uses the same planes. */
static int world_view(const pl_file_scene *fs, const double eye[3], const double at[3],
                      const double up[3], double fov, int w, int h, double zn, double zf,
                      pl_view *v)
{
	int err;
	memset(v, 0, sizeof *v);
	err = pl_file_point_to_working(fs, eye, &v->eye);
	if (!err)
		err = pl_file_point_to_working(fs, at, &v->at);
	if (!err)
		err = pl_file_dir_to_working(fs, up, &v->up);
	v->fovy_deg = (pl_q16)lround(fov * 65536);
	v->width = w;
	v->height = h;
	v->znear = (pl_q16)lround(zn * fs->scale * 65536.0);
	v->zfar = (pl_q16)lround(zf * fs->scale * 65536.0);
	return err;
}

/* ---- comparison ------------------------------------------------------------------ */

typedef struct figures {
	long away_obj, agree_obj, nn, union_px, cover_bad;
	double agree_pct, cover_pct, n_mean, n_p99, n_max, sil_px, sil_max;
	double st_p99, st_max;  /* (s, t) from aux against the ray cast's (max of |ds|, |dt|) */
	long rows_bad, flipped;
} figures;

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y ? 1 : 0;
}

static void write_debug(const char *name, const rc_image *ref, const capture *c,
                        const unsigned char *away)
{
	const char *dir = getenv("PL_DEBUG_DIR");
	char path[512];
	FILE *f;
	int i, n = ref->width * ref->height;
	if (!dir)
		return;
	snprintf(path, sizeof path, "%s/%s.ppm", dir, name);
	f = fopen(path, "wb");
	if (!f)
		return;
	fprintf(f, "P6\n%d %d\n255\n", ref->width, ref->height);
	for (i = 0; i < n; i++) {
		unsigned char px[3];
		int r = ref->px[i].id != 0, g = c->id[i] != 0;
		px[0] = px[1] = px[2] = (unsigned char)(c->id[i] ? 40 + (c->nrm[3 * i + 2] > 0 ? c->nrm[3 * i + 2] / 200 : 0) : 0);
		if (r && !g) { px[0] = 255; px[1] = 0; px[2] = 0; }        /* missing */
		else if (!r && g) { px[0] = 0; px[1] = 255; px[2] = 0; }   /* extra */
		else if (r && ref->px[i].id != c->id[i]) { px[0] = away[i] ? 255 : 128; px[1] = away[i] ? 255 : 128; px[2] = 0; }
		fwrite(px, 1, 3, f);
	}
	fclose(f);
	/* ids: reference and render, 16-bit little-endian raw */
	snprintf(path, sizeof path, "%s/%s.ids", dir, name);
	f = fopen(path, "wb");
	if (f) {
		for (i = 0; i < n; i++) {
			uint16_t a = (uint16_t)ref->px[i].id, b = c->id[i];
			float wr = (float)ref->px[i].w, s1 = (float)c->st[2 * i], t1 = (float)c->st[2 * i + 1];
			float s0 = (float)ref->px[i].s, t0 = (float)ref->px[i].t;
			fwrite(&a, 2, 1, f);
			fwrite(&b, 2, 1, f);
			fwrite(&c->depth[i], 4, 1, f);
			fwrite(&wr, 4, 1, f);
			fwrite(&s0, 4, 1, f);
			fwrite(&t0, 4, 1, f);
			fwrite(&s1, 4, 1, f);
			fwrite(&t1, 4, 1, f);
			{
				float nv[6];
				int k;
				for (k = 0; k < 3; k++) {
					nv[k] = (float)ref->px[i].n[k];
					nv[3 + k] = (float)(c->nrm[3 * i + k] / 32768.0);
				}
				fwrite(nv, 4, 6, f);
			}
		}
		fclose(f);
	}
}

static void compare(const rc_image *ref, const unsigned char *away, const capture *c,
                    const rc_camera *rcam, figures *f, const char *name)
{
	int n = ref->width * ref->height, i, w = ref->width, h = ref->height;
	double *ang = malloc((size_t)n * sizeof *ang), sil = 0;
	double *dst = malloc((size_t)n * sizeof *dst);
	long nsil = 0, nst = 0;
	memset(f, 0, sizeof *f);
	for (i = 0; i < c->height; i++)
		if (c->seen[i] != 1)
			f->rows_bad++;
	for (i = 0; i < n; i++) {
		const rc_hit *hh = &ref->px[i];
		int rc = hh->id != 0, gc = c->id[i] != 0;
		if (rc || gc)
			f->union_px++;
		if (rc != gc) {
			/* distance to the reference's coverage edge */
			int x = i % w, y = i / w, r, best = 99;
			f->cover_bad++;
			for (r = 1; r < 8 && best == 99; r++) {
				int dx, dy;
				for (dy = -r; dy <= r; dy++)
					for (dx = -r; dx <= r; dx++) {
						int xx = x + dx, yy = y + dy;
						if (xx < 0 || yy < 0 || xx >= w || yy >= h)
							continue;
						if ((ref->px[yy * w + xx].id != 0) != rc && r < best)
							best = r;
					}
			}
			sil += best == 99 ? 8 : best - 0.5;
			if ((best == 99 ? 8 : best - 0.5) > f->sil_max)
				f->sil_max = best == 99 ? 8 : best - 0.5;
			nsil++;
		}
		if (!away[i] || !hh->id)
			continue;
		f->away_obj++;
		if (hh->id != c->id[i])
			continue;
		f->agree_obj++;
		{
			double nr[3], pe[3];
			nr[0] = c->nrm[3 * i] / 32768.0;
			nr[1] = c->nrm[3 * i + 1] / 32768.0;
			nr[2] = c->nrm[3 * i + 2] / 32768.0;
			rc_camera_to_eye(rcam, hh->p, pe);
			if (nr[0] * -pe[0] + nr[1] * -pe[1] + nr[2] * -pe[2] < 0) {
				/* facing away: counted (the exact methods' fragments are turned
				** towards the viewer), and measured as a direction (Gouraud's
				** fragments keep their interpolated normals unturned) */
				f->flipped++;
				nr[0] = -nr[0];
				nr[1] = -nr[1];
				nr[2] = -nr[2];
			}
			ang[f->nn++] = rc_angle_deg(nr, hh->n);
			if (hh->kind == RC_PATCH && !isnan(c->st[2 * i])) {
				double ds = fabs(c->st[2 * i] - hh->s), dt = fabs(c->st[2 * i + 1] - hh->t);
				dst[nst++] = ds > dt ? ds : dt;
			}
		}
	}
	if (f->nn) {
		double s = 0;
		long k;
		for (k = 0; k < f->nn; k++)
			s += ang[k];
		qsort(ang, (size_t)f->nn, sizeof *ang, cmp_double);
		f->n_mean = s / f->nn;
		f->n_p99 = ang[(size_t)((f->nn - 1) * 0.99)];
		f->n_max = ang[f->nn - 1];
	}
	if (nst) {
		qsort(dst, (size_t)nst, sizeof *dst, cmp_double);
		f->st_p99 = dst[(size_t)((nst - 1) * 0.99)];
		f->st_max = dst[nst - 1];
	}
	free(dst);
	f->agree_pct = f->away_obj ? 100.0 * f->agree_obj / f->away_obj : 0;
	f->cover_pct = f->union_px ? 100.0 * (1.0 - (double)f->cover_bad / f->union_px) : 100;
	f->sil_px = nsil ? sil / nsil : 0;
	free(ang);
	write_debug(name, ref, c, away);
}

static void print_figures(const char *name, const figures *f, const pl_stats *st)
{
	printf("  %-22s agree %.3f %% of %ld | coverage %.3f %% of %ld (%ld px off, sil %.2f px) | "
	       "normal mean %.4f p99 %.4f max %.3f deg | arena %zu\n",
	       name, f->agree_pct, f->away_obj, f->cover_pct, f->union_px, f->cover_bad, f->sil_px,
	       f->n_mean, f->n_p99, f->n_max, st ? st->arena_peak : (size_t)0);
}

/* ---- the reference per scene ------------------------------------------------------ */

typedef struct refscene {
	const char *name;
	pl_file_scene fs;
	pl_view view;
	rc_camera rcam;
	rc_scene rs;
	rc_image img;
	unsigned char *away;
	int ok;
} refscene;

static int ref_setup(refscene *r, const char *name, const char *const *paths, unsigned n,
                     const double eye[3], const double at[3], const double up[3], double fov,
                     int w, int h, double zn, double zf)
{
	memset(r, 0, sizeof *r);
	r->name = name;
	if (load(&r->fs, paths, n))
		return -1;
	if (world_view(&r->fs, eye, at, up, fov, w, h, zn, zf, &r->view))
		return -1;
	if (rc_camera_from_view(&r->rcam, &r->view))
		return -1;
	rc_scene_init(&r->rs);
	if (rc_scene_from_pl(&r->rs, &r->fs.scene))
		return -1;
	if (rc_render(&r->rs, &r->rcam, &r->img))
		return -1;
	r->away = malloc((size_t)w * (size_t)h);
	if (!r->away)
		return -1;
	rc_border_mask(&r->img, r->away);
	r->ok = 1;
	return 0;
}

/* ref_setup() with the view fitted to the scene (pl_view_fit). */
static int ref_setup_fit(refscene *r, const char *name, const char *const *paths, unsigned n, int w,
                         int h)
{
	memset(r, 0, sizeof *r);
	r->name = name;
	if (load(&r->fs, paths, n))
		return -1;
	pl_view_fit(&r->view, &r->fs.scene, w, h);
	if (rc_camera_from_view(&r->rcam, &r->view))
		return -1;
	rc_scene_init(&r->rs);
	if (rc_scene_from_pl(&r->rs, &r->fs.scene))
		return -1;
	if (rc_render(&r->rs, &r->rcam, &r->img))
		return -1;
	r->away = malloc((size_t)w * (size_t)h);
	if (!r->away)
		return -1;
	rc_border_mask(&r->img, r->away);
	r->ok = 1;
	return 0;
}

static void ref_free(refscene *r)
{
	if (r->away)
		free(r->away);
	rc_image_free(&r->img);
	rc_scene_free(&r->rs);
	pl_file_scene_free(&r->fs);
	memset(r, 0, sizeof *r);
}

/* Renders r with ro and compares; returns 0 when rendered. */
static int measure(refscene *r, const ropts *ro, const char *label, figures *f, pl_stats *st,
                   capture *keep)
{
	capture c;
	ropts o = *ro;
	int err;
	char name[96];
	memset(f, 0, sizeof *f);
	if (!r->ok || cap_init(&c, r->view.width, r->view.height))
		return -1;
	o.aux = 1;
	memset(st, 0, sizeof *st);
	err = render(&r->fs.scene, &r->view, &o, &c, NULL, st);
	CHECK_MSG(err == 0, "%s: %s", label, pl_err_str(err));
	if (!err) {
		snprintf(name, sizeof name, "%s_%s", r->name, label);
		compare(&r->img, r->away, &c, &r->rcam, f, name);
		print_figures(name, f, st);
		CHECK_EQ(f->rows_bad, 0);
		CHECK_EQ(f->flipped, 0);
	}
	if (keep && !err)
		*keep = c;
	else
		cap_free(&c);
	return err;
}

/* ---- tests -------------------------------------------------------------------------- */

static refscene teapot;

static const char *const teapot_path[] = { "tests/data/teapot.bpt" };

static void test_pixel_teapot(void)
{
	ropts o;
	figures f;
	pl_stats st;
	memset(&o, 0, sizeof o);
	o.algo = "pixel";
	if (measure(&teapot, &o, "pixel", &f, &st, NULL))
		return;
	CHECK_MSG(f.agree_pct >= 99.9, "pixel: visible patch agrees on %.3f %%", f.agree_pct);
	CHECK_MSG(f.n_mean <= 0.1, "pixel: mean normal error %.4f deg", f.n_mean);
	CHECK_MSG(f.n_p99 <= 0.5, "pixel: p99 normal error %.4f deg", f.n_p99);
	CHECK_MSG(f.cover_pct >= 99.8, "pixel: coverage matches on %.3f %%", f.cover_pct);
	/* (s, t) per pixel into the fragment line (opts.need_st, pl_aux_line.st) */
	printf("  pixel (s, t) against the ray cast: p99 %.2e max %.2e\n", f.st_p99, f.st_max);
	CHECK_MSG(f.st_p99 < 1e-4, "pixel: (s, t) p99 error %.2e", f.st_p99);
}

/* hybrid: the targets, and the criterion's promise: the blended normals
** differ from the exact method's (pixel) by less than the tolerance */
static void hybrid_vs_pixel(refscene *r, double tol, unsigned order, int check_targets)
{
	ropts o;
	figures f, fp;
	pl_stats st;
	capture ch, cp;
	char label[64];
	memset(&o, 0, sizeof o);
	o.algo = "pixel";
	if (measure(r, &o, "pixel", &fp, &st, &cp))
		return;
	o.algo = "hybrid";
	o.tol = tol;
	o.order = order;
	snprintf(label, sizeof label, "hybrid_tol%g_o%u", tol, order);
	if (measure(r, &o, label, &f, &st, &ch) == 0) {
		long i, n = (long)r->view.width * r->view.height, cmp = 0, over = 0;
		double emax = 0, esum = 0;
		for (i = 0; i < n; i++) {
			double a[3], b[3], e;
			int k;
			if (!ch.id[i] || ch.id[i] != cp.id[i])
				continue;
			for (k = 0; k < 3; k++) {
				a[k] = ch.nrm[3 * i + k] / 32768.0;
				b[k] = cp.nrm[3 * i + k] / 32768.0;
			}
			e = rc_angle_deg(a, b);
			/* the same surface point (not the other sheet of a fold) */
			if (e > 60)
				continue;
			cmp++;
			esum += e;
			if (e > emax)
				emax = e;
			if (e > tol + 0.01) {
				if (over < 6)
					printf("    over: (%ld,%ld) id %u err %.3f deg\n", i % r->view.width, i / r->view.width, ch.id[i], e);
				over++;
			}
		}
		printf("  %-22s blending error vs pixel: mean %.4f max %.4f deg over %ld px, %ld above tol\n",
		       label, cmp ? esum / cmp : 0, emax, cmp, over);
		/* the tolerance plus the Q1.15 rounding of the two normals (0.004 deg) */
		CHECK_MSG(emax <= tol + 0.01, "%s: blending error %.4f deg > tol %.3f", label, emax, tol);
		if (check_targets) {
			CHECK_MSG(f.agree_pct >= 99.9, "%s: visible patch agrees on %.3f %%", label, f.agree_pct);
			printf("  %-22s (s, t) against the ray cast: p99 %.2e max %.2e\n", label, f.st_p99, f.st_max);
			CHECK_MSG(f.st_p99 < 1e-3, "%s: (s, t) p99 error %.2e", label, f.st_p99);
			CHECK_MSG(f.n_mean <= 0.1, "%s: mean normal error %.4f deg", label, f.n_mean);
			CHECK_MSG(f.n_p99 <= 0.5, "%s: p99 normal error %.4f deg", label, f.n_p99);
			CHECK_MSG(f.cover_pct >= 99.8, "%s: coverage matches on %.3f %%", label, f.cover_pct);
		}
		cap_free(&ch);
	}
	cap_free(&cp);
}

static void test_hybrid_teapot(void)
{
	hybrid_vs_pixel(&teapot, 0.1, 0, 1);
	hybrid_vs_pixel(&teapot, 0.1, 3, 1);
	hybrid_vs_pixel(&teapot, 1.0, 0, 0);
}

static void test_blend_teapot(void)
{
	ropts o;
	figures f;
	pl_stats st;
	unsigned k;
	static const unsigned orders[3] = { 1, 3, 5 };
	double mean1 = 0;
	memset(&o, 0, sizeof o);
	o.algo = "blend";
	for (k = 0; k < 3; k++) {
		char label[32];
		o.order = orders[k];
		snprintf(label, sizeof label, "blend_o%u", orders[k]);
		if (measure(&teapot, &o, label, &f, &st, NULL))
			continue;
		CHECK(f.agree_pct > 99);
		/* one blend a span is coarse (spans up to 200 px, a silhouette at either
		** end), but a blended normal never ends up behind the silhouette, where
		** the shading would turn it round (errors near 180 degrees: docs/hybrid.md) */
		CHECK_MSG(f.n_max < 90, "%s: max normal error %.1f deg", label, f.n_max);
		if (k == 0)
			mean1 = f.n_mean;
		else
			CHECK_MSG(f.n_mean <= mean1, "%s: mean %.3f deg above the linear blend's %.3f", label, f.n_mean, mean1);
	}
}

static void test_blinn_whitted_teapot(void)
{
	ropts o;
	figures f;
	pl_stats st;
	memset(&o, 0, sizeof o);
	o.algo = "blinn";
	if (measure(&teapot, &o, "blinn", &f, &st, NULL) == 0) {
		CHECK_MSG(f.n_mean <= 2.0, "blinn: mean normal error %.4f deg", f.n_mean);
		CHECK(f.agree_pct > 99);
	}
	o.algo = "whitted";
	if (measure(&teapot, &o, "whitted", &f, &st, NULL) == 0) {
		CHECK_MSG(f.n_mean <= 2.0, "whitted: mean normal error %.4f deg", f.n_mean);
		CHECK(f.agree_pct > 99);
	}
}

/* Every method, raster and interlaced (both field orders): the same bytes. */
static void test_interlaced(void)
{
	static const char *const algos[] = { "pixel", "hybrid", "blend", "blinn", "whitted" };
	int w = SMALL ? 160 : 320, h = SMALL ? 120 : 240;
	unsigned k;
	pl_view v = teapot.view;
	v.width = w;
	v.height = h;
	for (k = 0; k < sizeof algos / sizeof algos[0]; k++) {
		size_t stride = pl_format_line_bytes(PL_FMT_RGB565, w);
		uint8_t *a = calloc((size_t)h, stride), *b = calloc((size_t)h, stride), *c = calloc((size_t)h, stride);
		ropts o;
		memset(&o, 0, sizeof o);
		o.algo = algos[k];
		o.fmt = PL_FMT_RGB565;
		if (!a || !b || !c) {
			CHECK(0);
		} else {
			o.porder = PL_ORDER_RASTER;
			CHECK(render(&teapot.fs.scene, &v, &o, NULL, a, NULL) == 0);
			o.porder = PL_ORDER_INTERLACED;
			CHECK(render(&teapot.fs.scene, &v, &o, NULL, b, NULL) == 0);
			o.porder = PL_ORDER_INTERLACED_BOTTOM;
			CHECK(render(&teapot.fs.scene, &v, &o, NULL, c, NULL) == 0);
			CHECK_MSG(memcmp(a, b, (size_t)h * stride) == 0, "%s: interlaced differs from raster", algos[k]);
			CHECK_MSG(memcmp(a, c, (size_t)h * stride) == 0, "%s: bottom-first interlaced differs", algos[k]);
		}
		free(a);
		free(b);
		free(c);
	}
}

/* Share of the union of covered pixels where the visible primitive is the
** reference's (borders included: intersection curves must be in place). */
static double id_match_all(const refscene *r, const capture *c, long *bad)
{
	long i, n = (long)r->view.width * r->view.height, u = 0;
	*bad = 0;
	for (i = 0; i < n; i++) {
		if (!r->img.px[i].id && !c->id[i])
			continue;
		u++;
		if ((long)r->img.px[i].id != (long)c->id[i])
			(*bad)++;
	}
	return u ? 100.0 * (1.0 - (double)*bad / (double)u) : 100.0;
}

/* The exact methods' targets on scene r (pixel and hybrid --tol 0.1), the
** others' figures printed and loosely checked. */
static void exact_targets(refscene *r, double agree, double cover, double mean, double p99,
                          double whitted_mean)
{
	static const char *const algos[] = { "pixel", "hybrid", "blend", "blinn", "whitted" };
	unsigned k;
	for (k = 0; k < sizeof algos / sizeof algos[0]; k++) {
		ropts o;
		figures f;
		pl_stats st;
		capture c;
		memset(&o, 0, sizeof o);
		o.algo = algos[k];
		if (k == 1)
			o.tol = 0.1;
		if (measure(r, &o, algos[k], &f, &st, &c))
			continue;
		if (k < 2) {
			long bad;
			double all = id_match_all(r, &c, &bad);
			printf("  %-22s visible primitive matches on %.3f %% of all covered px (%ld off)\n",
			       algos[k], all, bad);
			CHECK_MSG(f.agree_pct >= agree, "%s %s: visible primitive agrees on %.3f %%", r->name,
			          algos[k], f.agree_pct);
			CHECK_MSG(f.cover_pct >= cover, "%s %s: coverage matches on %.3f %%", r->name, algos[k],
			          f.cover_pct);
			CHECK_MSG(f.n_mean <= mean, "%s %s: mean normal error %.4f deg", r->name, algos[k], f.n_mean);
			CHECK_MSG(f.n_p99 <= p99, "%s %s: p99 normal error %.4f deg", r->name, algos[k], f.n_p99);
			CHECK_MSG(all >= cover, "%s %s: visible primitive matches on %.3f %% of all px", r->name,
			          algos[k], all);
		} else {
			CHECK_MSG(f.cover_pct >= 99.0, "%s %s: coverage matches on %.3f %%", r->name, algos[k],
			          f.cover_pct);
			if (k >= 3)
				CHECK_MSG(f.n_mean <= (k == 4 ? whitted_mean : 2.0), "%s %s: mean normal error %.4f deg",
				          r->name, algos[k], f.n_mean);
		}
		cap_free(&c);
	}
}

/* The teacup and the teaspoon (fitted views): the teapot's targets. */
static void test_teacup_teaspoon(void)
{
	static const char *const cup[] = { "tests/data/teacup.bpt" };
	static const char *const spoon[] = { "tests/data/teaspoon.bpt" };
	int w = SMALL ? 160 : 320, h = SMALL ? 120 : 240;
	refscene r;
	if (ref_setup_fit(&r, "teacup", cup, 1, w, h) == 0)
		exact_targets(&r, 99.9, 99.8, 0.1, 0.5, 2.0);
	else
		CHECK(0);
	ref_free(&r);
	if (ref_setup_fit(&r, "teaspoon", spoon, 1, w, h) == 0)
		exact_targets(&r, 99.9, 99.8, 0.1, 0.5, 2.0);
	else
		CHECK(0);
	ref_free(&r);
}

/* A tilted plane through the teapot (build/ holds the file); transparent: d 0.5. */
static int write_plane(const char *obj, const char *mtl, double d)
{
	FILE *f = fopen(mtl, "w");
	if (!f)
		return -1;
	fprintf(f, "newmtl green\nKd 0.2 0.7 0.3\nKs 0.3\nNs 20\nd %g\n", d);
	fclose(f);
	f = fopen(obj, "w");
	if (!f)
		return -1;
	fprintf(f, "mtllib %s\nusemtl green\n", strrchr(mtl, '/') ? strrchr(mtl, '/') + 1 : mtl);
	fprintf(f, "v -3.6 -2.6 0.5\nv 3.6 -2.6 0.5\nv 3.6 2.6 2.3\nv -3.6 2.6 2.3\nf 1 2 3 4\n");
	fclose(f);
	return 0;
}

/* Mixed patch + polygon scenes: visibility per pixel against the ray cast, the
** patch-plane intersection curve in place (ids matched on borders too). */
static void test_mixed(void)
{
	static const double eye[3] = { 0, -8, 4 }, at[3] = { 0, 0, 1.2 }, up[3] = { 0, 0, 1 };
	static const char *const paths[] = { "tests/data/teapot.bpt", "build/test_pm_plane.obj" };
	static const char *const paths2[] = { "tests/data/teapot.bpt", "tests/data/cube.obj" };
	static const double eye2[3] = { 3, -7, 2.5 };
	int w = SMALL ? 160 : 320, h = SMALL ? 120 : 240;
	refscene r;
	if (write_plane("build/test_pm_plane.obj", "build/test_pm_plane.mtl", 1)) {
		CHECK(0);
		return;
	}
	if (ref_setup(&r, "mixed_plane", paths, 2, eye, at, up, 35, w, h, 1, 40) == 0)
		exact_targets(&r, 99.9, 99.8, 0.1, 0.5, 2.0);
	else
		CHECK(0);
	ref_free(&r);
	/* the cube pokes out under the teapot */
	if (ref_setup(&r, "mixed_cube", paths2, 2, eye2, at, up, 35, w, h, 1, 40) == 0)
		exact_targets(&r, 99.9, 99.8, 0.1, 0.5, 2.0);
	else
		CHECK(0);
	ref_free(&r);
}

/* Mean absolute difference of two RGB888 frames, and the share of channels
** more than `lim` apart. */
static double frame_diff(const uint8_t *a, const uint8_t *b, size_t n, int lim, double *over)
{
	size_t i, o = 0;
	double s = 0;
	for (i = 0; i < n; i++) {
		int d = a[i] > b[i] ? a[i] - b[i] : b[i] - a[i];
		s += d;
		if (d > lim)
			o++;
	}
	*over = n ? 100.0 * (double)o / (double)n : 0;
	return n ? s / (double)n : 0;
}

/* Transparency: a transparent plane in front of and behind the teapot, and a
** transparent teapot over the plane, composited back to front within the line;
** compared with the z-buffer's per-pixel layers (dice 16, exact shading) and
** raster == interlaced. */
static void test_transparent(void)
{
	static const double eye[3] = { 0, -8, 4 }, at[3] = { 0, 0, 1.2 }, up[3] = { 0, 0, 1 };
	static const char *const paths[] = { "tests/data/teapot.bpt", "build/test_pm_tplane.obj" };
	static const char *const algos[] = { "pixel", "hybrid", "blend", "blinn", "whitted" };
	int w = SMALL ? 160 : 320, h = SMALL ? 120 : 240, pass;
	size_t n = (size_t)w * (size_t)h * 3;
	pl_file_scene fs;
	pl_view v;
	if (write_plane("build/test_pm_tplane.obj", "build/test_pm_tplane.mtl", 0.5) ||
	    load(&fs, paths, 2)) {
		CHECK(0);
		return;
	}
	world_view(&fs, eye, at, up, 35, w, h, 1, 40, &v);
	for (pass = 0; pass < 2; pass++) {
		uint8_t *ref = malloc(n), *a = malloc(n), *b = malloc(n);
		ropts o;
		unsigned k;
		uint32_t m;
		if (pass == 1)
			/* the teapot transparent as well */
			for (m = 0; m < fs.nmat; m++)
				fs.mat[m].transmit = PL_Q30_ONE / 2;
		memset(&o, 0, sizeof o);
		if (!ref || !a || !b) {
			CHECK(0);
			free(ref); free(a); free(b);
			continue;
		}
		o.algo = "zbuffer";
		{
			/* the z-buffer: dice 16, exact shading of the patches */
			pl_render_opts ro;
			pl_mem mem;
			pl_port port;
			pl_arena arena;
			size_t bytes = 0;
			void *abuf;
			pl_mem_init(&mem, ref, (size_t)w * 3, w, h, PL_FMT_RGB888, PL_ORDER_RASTER, &port);
			pl_render_opts_default(&ro);
			ro.method = pl_method_find("zbuffer");
			ro.dice = 16;
			CHECK(pl_render_arena_bytes(&fs.scene, &v, &ro, &port, &bytes) == 0);
			abuf = malloc(bytes);
			pl_arena_init(&arena, abuf, bytes);
			CHECK(pl_render(&fs.scene, &v, &ro, &port, &arena, NULL) == 0);
			free(abuf);
		}
		for (k = 0; k < sizeof algos / sizeof algos[0]; k++) {
			double over, mean;
			o.algo = algos[k];
			o.porder = PL_ORDER_RASTER;
			CHECK(render(&fs.scene, &v, &o, NULL, a, NULL) == 0);
			o.porder = PL_ORDER_INTERLACED;
			CHECK(render(&fs.scene, &v, &o, NULL, b, NULL) == 0);
			CHECK_MSG(memcmp(a, b, n) == 0, "transparent %s: interlaced differs", algos[k]);
			mean = frame_diff(a, ref, n, 24, &over);
			printf("  transparent%s %-8s vs z-buffer layers: mean |d| %.3f, %.3f %% of channels off by > 24\n",
			       pass ? " teapot+plane" : " plane", algos[k], mean, over);
			/* (the z-buffer's dicing and its (s, t) interpolation differ by a
			** few levels near silhouettes) */
			if (k < 2)
				CHECK_MSG(mean < 1.0 && over < 1.0, "transparent %s: mean %.3f, %.3f %% off", algos[k],
				          mean, over);
		}
		free(ref);
		free(a);
		free(b);
	}
	pl_file_scene_free(&fs);
}

/* A bump (the inner four control points of a flat net raised): seen from
** above its far slope turns away in an island, a contour closed inside the
** patch; from lower, folds that start and end inside the patch (cusps). */
static void test_bump(void)
{
	static const double at[3] = { 0, 0, 0.3 }, up[3] = { 0, 0, 1 };
	static const double eyes[][3] = { { 0, -6, 3 }, { 0, -6, 2.2 }, { 0, -6, 1.2 }, { 0.7, -5, 4 } };
	static const char *const path[] = { "build/test_pm_bump.bpt" };
	static const char *const path4[] = { "build/test_pm_bump4.bpt" };
	static const double eyes4[][3] = { { -4, -4, 6 }, { -4, -4, 6.5 }, { -4, -4, 7 }, { 0, -6, 4 } };
	static const double at4[3] = { 0.5, 0.5, 0.5 };
	int w = SMALL ? 160 : 320, h = SMALL ? 120 : 240, i, j;
	unsigned k;
	FILE *f = fopen(path[0], "w");
	if (!f) {
		CHECK(0);
		return;
	}
	fprintf(f, "1\n3 3\n");
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			fprintf(f, "%g %g %g\n", -1.5 + i, -1.5 + j, (i == 1 || i == 2) && (j == 1 || j == 2) ? 1.6 : 0.0);
	fclose(f);
	for (k = 0; k < sizeof eyes / sizeof eyes[0]; k++) {
		refscene r;
		char name[32];
		snprintf(name, sizeof name, "bump%u", k);
		if (ref_setup(&r, name, path, 1, eyes[k], at, up, 40, w, h, 0.5, 40) == 0)
			exact_targets(&r, 99.9, 99.8, 0.1, 0.5, 4.0);
		else
			CHECK(0);
		ref_free(&r);
	}
	/* a smooth bump over four patches (smoothstep profile, C1 across the
	** borders): the steepest slope of each quarter lies inside it, so seen
	** along the diagonal a little below that slope the far quarter turns away in
	** an island; its contour is closed inside the patch */
	f = fopen(path4[0], "w");
	if (!f) {
		CHECK(0);
		return;
	}
	fprintf(f, "4\n");
	for (i = 0; i < 4; i++) {
		static const double up0[4] = { 0, 0, 1, 1 }, dn[4] = { 1, 1, 0, 0 };
		int qx = i >> 1, qy = i & 1, a, b;
		fprintf(f, "3 3\n");
		for (a = 0; a < 4; a++)
			for (b = 0; b < 4; b++)
				fprintf(f, "%.17g %.17g %.17g\n", -2 + 2 * qx + 2.0 * a / 3, -2 + 2 * qy + 2.0 * b / 3,
				        2.0 * (qx ? dn[a] : up0[a]) * (qy ? dn[b] : up0[b]));
	}
	fclose(f);
	for (k = 0; k < sizeof eyes4 / sizeof eyes4[0]; k++) {
		refscene r;
		char name[32];
		snprintf(name, sizeof name, "bump4_%u", k);
		if (ref_setup(&r, name, path4, 1, eyes4[k], at4, up, 40, w, h, 0.5, 60) == 0)
			exact_targets(&r, 99.9, 99.8, 0.1, 0.5, 4.0);
		else
			CHECK(0);
		ref_free(&r);
	}
}

/* --aa N: sub-rows with N-rooks offsets, still streaming (no frame buffer),
** interlaced == raster, and against the z-buffer's N-sample supersampling of a
** fine dicing (the buffer methods' reference); the transparent plane too. */
static void test_aa(void)
{
	static const double eye[3] = { 0, -8, 4 }, at[3] = { 0, 0, 1.2 }, up[3] = { 0, 0, 1 };
	static const char *const paths[] = { "tests/data/teapot.bpt", "build/test_pm_tplane.obj" };
	static const char *const algos[] = { "pixel", "hybrid", "blend", "blinn", "whitted" };
	int w = SMALL ? 160 : 320, h = SMALL ? 120 : 240, sc;
	size_t n = (size_t)w * (size_t)h * 3;
	for (sc = 0; sc < 2; sc++) {
		pl_file_scene fs;
		pl_view v;
		uint8_t *ref = malloc(n), *a = malloc(n), *b = malloc(n);
		unsigned k;
		if (!ref || !a || !b || (sc == 1 && write_plane("build/test_pm_tplane.obj", "build/test_pm_tplane.mtl", 0.5)) ||
		    load(&fs, paths, sc ? 2u : 1u)) {
			CHECK(0);
			free(ref); free(a); free(b);
			continue;
		}
		world_view(&fs, eye, at, up, 35, w, h, 1, 40, &v);
		{
			/* the reference: the z-buffer's supersampling; with the transparent plane
			** (whose supersampling composites layers over opaque surfaces only, the
			** plane over the background is lost) the exact method without aa */
			ropts o;
			memset(&o, 0, sizeof o);
			o.algo = sc ? "pixel" : "zbuffer";
			o.dice = 16;
			o.aa = sc ? 0 : 4;
			CHECK(render(&fs.scene, &v, &o, NULL, ref, NULL) == 0);
		}
		for (k = 0; k < sizeof algos / sizeof algos[0]; k++) {
			ropts o;
			pl_stats st;
			double over, mean;
			memset(&o, 0, sizeof o);
			o.algo = algos[k];
			o.aa = 4;
			o.porder = PL_ORDER_RASTER;
			memset(&st, 0, sizeof st);
			CHECK(render(&fs.scene, &v, &o, NULL, a, &st) == 0);
			CHECK_EQ(st.framebuffer, 0);
			o.porder = PL_ORDER_INTERLACED;
			CHECK(render(&fs.scene, &v, &o, NULL, b, NULL) == 0);
			CHECK_MSG(memcmp(a, b, n) == 0, "aa %s: interlaced differs", algos[k]);
			mean = frame_diff(a, ref, n, 24, &over);
			printf("  aa 4%s %-8s vs %s: mean |d| %.3f, %.3f %% of channels off by > 24, arena %zu\n",
			       sc ? " (transparent plane)" : "", algos[k], sc ? "pixel without aa" : "z-buffer dice 16 aa 4",
			       mean, over, st.arena_peak);
			if (k < 2)
				CHECK_MSG(mean < 1.0 && over < (sc ? 2.0 : 1.0), "aa %s: mean %.3f, %.3f %% off", algos[k], mean,
				          over);
		}
		free(ref);
		free(a);
		free(b);
		pl_file_scene_free(&fs);
	}
}

/* Hard views: the lid knob and the bottom (collapsed edges) from close by,
** patches edge-on, the eye between the spout and the body (patches behind
** the eye, cut by the near plane), the teapot half off screen. */
static void test_hard_views(void)
{
	static const struct {
		const char *name;
		double eye[3], at[3], zn;
	} views[] = {
		{ "knob", { 0.3, -1.2, 4.0 }, { 0, 0, 3.0 }, 0.1 },
		{ "bottom", { 0.5, -1.0, -4.0 }, { 0, 0, 0.3 }, 0.1 },
		{ "edge_on", { 0, -10, 1.2 }, { 0, 0, 1.2 }, 1 },
		{ "top", { 0.01, 0, 12 }, { 0, 0, 1.2 }, 1 },
		{ "behind_eye", { 2.4, -1.3, 1.4 }, { -2, 1, 1.0 }, 0.05 },
		{ "off_screen", { 0, -5, 2 }, { 2.8, 0, 1.5 }, 0.1 },
	};
	static const double up[3] = { 0, 0, 1 };
	int w = SMALL ? 160 : 320, h = SMALL ? 120 : 240;
	unsigned k;
	for (k = 0; k < sizeof views / sizeof views[0]; k++) {
		refscene r;
		if (ref_setup(&r, views[k].name, teapot_path, 1, views[k].eye, views[k].at, up, 35, w, h,
		              views[k].zn, 40) == 0)
			/* Whitted's net of 3 + 3 curves is coarse for the close views */
			exact_targets(&r, 99.9, 99.8, 0.1, 0.5, 4.0);
		else
			CHECK(0);
		ref_free(&r);
	}
}

/* The arena: streaming, the teapot at 320x240 for the default options (no aux,
** no (s, t)). The target is 16 KiB; the peak is printed and guarded at
** 28 KiB against regressions (the pipeline's own line buffers and fragment line
** take about 9.6 KiB of it; see docs/hybrid.md). */
static void test_arena(void)
{
	static const char *const algos[] = { "hybrid", "pixel", "blend", "blinn", "whitted" };
	unsigned k;
	for (k = 0; k < sizeof algos / sizeof algos[0]; k++) {
		ropts o;
		pl_stats st;
		memset(&o, 0, sizeof o);
		o.algo = algos[k];
		memset(&st, 0, sizeof st);
		CHECK(render(&teapot.fs.scene, &teapot.view, &o, NULL, NULL, &st) == 0);
		printf("  arena peak %-8s %zu bytes (framebuffer %zu)\n", algos[k], st.arena_peak, st.framebuffer);
		CHECK_EQ(st.framebuffer, 0);
		CHECK_MSG(st.arena_peak < 28u * 1024u, "%s: arena peak %zu", algos[k], st.arena_peak);
	}
}

/* --measure SCENE WxH ALGO SHADE [--fit] [--dice N] [--tol DEG] [--blend-order N]
** [--curves N]: the accuracy of one render against the ray cast, one line of
** key=value (tests/bench.sh joins it to the instruction counts). The camera is
** the foundation's (eye (0, -8, 4), at (0, 0, 1.2)) or, with --fit, plrender's
** default (pl_view_fit). */
static int measure_main(int argc, char **argv)
{
	static const double eye[3] = { 0, -8, 4 }, at[3] = { 0, 0, 1.2 }, up[3] = { 0, 0, 1 };
	const char *paths[1];
	refscene r;
	ropts o;
	figures f;
	pl_stats st;
	int w, h, i, fit = 0, err;
	if (argc < 6 || sscanf(argv[3], "%dx%d", &w, &h) != 2) {
		fprintf(stderr, "usage: %s --measure SCENE WxH ALGO SHADE [options]\n", argv[0]);
		return 2;
	}
	memset(&o, 0, sizeof o);
	o.algo = argv[4];
	o.shade = strcmp(argv[5], "flat") == 0 ? PL_SHADE_FLAT : strcmp(argv[5], "gouraud") == 0 ? PL_SHADE_GOURAUD :
	          strcmp(argv[5], "phong") == 0 ? PL_SHADE_PHONG : PL_SHADE_DEFAULT;
	for (i = 6; i < argc; i++) {
		if (strcmp(argv[i], "--fit") == 0)
			fit = 1;
		else if (strcmp(argv[i], "--dice") == 0 && i + 1 < argc)
			o.dice = (unsigned)atoi(argv[++i]);
		else if (strcmp(argv[i], "--tol") == 0 && i + 1 < argc)
			o.tol = atof(argv[++i]);
		else if (strcmp(argv[i], "--blend-order") == 0 && i + 1 < argc)
			o.order = (unsigned)atoi(argv[++i]);
		else if (strcmp(argv[i], "--curves") == 0 && i + 1 < argc)
			o.curves = (unsigned)atoi(argv[++i]);
		else {
			fprintf(stderr, "measure: unknown option %s\n", argv[i]);
			return 2;
		}
	}
	paths[0] = argv[2];
	err = fit ? ref_setup_fit(&r, "measure", paths, 1, w, h)
	          : ref_setup(&r, "measure", paths, 1, eye, at, up, 35, w, h, 1, 40);
	if (err) {
		fprintf(stderr, "measure: cannot set up %s\n", argv[2]);
		return 1;
	}
	{
		capture c;
		if (cap_init(&c, w, h))
			return 1;
		o.aux = 1;
		memset(&st, 0, sizeof st);
		err = render(&r.fs.scene, &r.view, &o, &c, NULL, &st);
		if (err) {
			fprintf(stderr, "measure: %s\n", pl_err_str(err));
			return 1;
		}
		compare(&r.img, r.away, &c, &r.rcam, &f, "measure");
		cap_free(&c);
	}
	printf("agree=%.3f coverage=%.3f cover_bad=%ld union=%ld sil_mean=%.2f sil_max=%.1f "
	       "n_mean=%.4f n_p99=%.4f n_max=%.3f\n", f.agree_pct, f.cover_pct, f.cover_bad, f.union_px,
	       f.sil_px, f.sil_max, f.n_mean, f.n_p99, f.n_max);
	ref_free(&r);
	return 0;
}

int main(int argc, char **argv)
{
	static const double eye[3] = { 0, -8, 4 }, at[3] = { 0, 0, 1.2 }, up[3] = { 0, 0, 1 };
	clock_t t0 = clock();
	if (argc > 1 && strcmp(argv[1], "--measure") == 0)
		return measure_main(argc, argv);
	if (argc > 3 && strcmp(argv[1], "--hybrid") == 0) {
		/* --hybrid TOL ORDER: the teapot's hybrid-against-pixel check alone */
		CHECK(ref_setup(&teapot, "teapot", teapot_path, 1, eye, at, up, 35, 320, 240, 1, 40) == 0);
		hybrid_vs_pixel(&teapot, atof(argv[2]), (unsigned)atoi(argv[3]), 1);
		ref_free(&teapot);
		return pl_test_report();
	}
	CHECK(ref_setup(&teapot, "teapot", teapot_path, 1, eye, at, up, 35, 320, 240, 1, 40) == 0);
	printf("  reference teapot 320x240: %ld surface px, %.2f s\n", teapot.img.hits,
	       (double)(clock() - t0) / CLOCKS_PER_SEC);
	RUN(test_pixel_teapot);
	RUN(test_hybrid_teapot);
	RUN(test_blend_teapot);
	RUN(test_blinn_whitted_teapot);
	RUN(test_interlaced);
	RUN(test_arena);
	RUN(test_teacup_teaspoon);
	RUN(test_mixed);
	RUN(test_transparent);
	RUN(test_aa);
	RUN(test_bump);
	RUN(test_hard_views);
	ref_free(&teapot);
	(void)SMALL;
	return pl_test_report();
}
