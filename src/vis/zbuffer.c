/* The z-buffer method: polygons (and patches diced n x n, two triangles a cell)
** rasterised into a frame of fragment lines, then streamed through the pipeline.
**
** Fill rule: vertices snap to 1/256 pixel; a pixel is covered when its centre is
** inside the triangle by exact integer edge functions; a centre exactly on an edge
** belongs to the triangle for which that edge runs "up" (d.y < 0) or, when
** horizontal, "right" (d.x > 0) in image coordinates. The opposite direction
** fails the test, so an edge shared by two triangles gives each pixel to exactly
** one of them. Depth is interpolated linearly (window depth is affine in image
** space); normals, colours and (s, t) perspective-correctly.
**
** Transparency: fragments of transmitting materials go, shaded, into a bounded
** list per pixel (the PL_TLAYERS nearest, vis.h) and are composited back to
** front over the opaque surface when the row is emitted. Antialiasing (--aa N):
** N-sample supersampling (pl_ss_render(), vis.h), the reference for the
** scan-line method's coverage.
*/
#include "vis.h"

/* attribute slots of a vertex */
enum { A_N = 0, A_RGB = 3, A_ST = 6, NATTR = 8 };

typedef struct tvert {
	int64_t x, y;            /* image position, 1/256 pixel */
	pl_depth z;
	pl_q16 w;                /* -z_e */
	int32_t a[NATTR];
} tvert;

typedef struct tri_info {
	uint32_t id;
	const pl_material *mat;
	pl_shading mode;
	const pl_patch *patch;   /* EXACT: the parent patch (working space) */
	pl_c15 rgb[3];           /* FLAT */
	int16_t nrm[3];          /* FLAT */
} tri_info;

typedef struct zbuf {
	pl_frame *fr;
	pl_fragframe ff;
	pl_tlayers tl;              /* transparent fragments (tl.px NULL: none) */
	pl_depth *dmap;             /* depth-only view (pl_zbuffer_depth()): dw x dh depths
	                               written instead of fragments; NULL otherwise */
	int32_t dw, dh;
} zbuf;

size_t pl_fragframe_bytes(const pl_frame *fr)
{
	return (size_t)fr->height * (pl_fragline_bytes(fr->width, pl_fragline_fields(fr)) + sizeof(pl_fragline)) +
	       PL_ARENA_ALIGN;
}

int pl_fragframe_alloc(pl_frame *fr, pl_fragframe *ff)
{
	int32_t y;
	ff->height = fr->height;
	ff->row = pl_arena_array(fr->arena, (size_t)fr->height, sizeof *ff->row);
	if (!ff->row)
		return PL_ERR_NOMEM;
	for (y = 0; y < fr->height; y++)
		if (pl_fragline_alloc(fr->arena, fr->width, pl_fragline_fields(fr), &ff->row[y]))
			return PL_ERR_NOMEM;
	if (fr->stats)
		fr->stats->framebuffer += (size_t)fr->height * pl_fragline_bytes(fr->width, pl_fragline_fields(fr));
	return 0;
}

int pl_fragframe_emit(pl_frame *fr, pl_fragframe *ff)
{
	int32_t k;
	int err;
	for (k = 0; k < fr->height; k++) {
		int32_t y = pl_frame_row(fr, k);
		pl_line_begin(fr, y);
		pl_line_frags(fr, &ff->row[y]);
		if ((err = pl_line_end(fr)))
			return err;
	}
	return 0;
}

static inline int16_t q30_to_q15(int64_t v)
{
	int64_t r = pl_rshr64(v, 15);
	return (int16_t)(r > 32767 ? 32767 : r < -32767 ? -32767 : r);
}

static inline int64_t floor_div(int64_t a, int64_t b)
{
	int64_t q = a / b;
	return (a % b != 0 && ((a < 0) != (b < 0))) ? q - 1 : q;
}

/* whether a pixel centre exactly on edge a->b belongs to this triangle */
static inline int owns_edge(const tvert *a, const tvert *b)
{
	int64_t dx = b->x - a->x, dy = b->y - a->y;
	return dy < 0 || (dy == 0 && dx > 0);
}

/* A transparent fragment: shaded now, kept in the pixel's bounded layer list. */
static void write_transparent(zbuf *zb, const tri_info *ti, int32_t px, int32_t py, pl_depth z,
                              const int32_t *attr)
{
	pl_c15 c[3];
	int k;
	if (ti->mode == PL_SHADE_FLAT) {
		memcpy(c, ti->rgb, sizeof c);
	} else if (ti->mode == PL_SHADE_GOURAUD) {
		for (k = 0; k < 3; k++) {
			int64_t v = pl_asr64(attr[A_RGB + k], 15);
			c[k] = (pl_c15)(v < 0 ? 0 : v > PL_C_ONE ? PL_C_ONE : v);
		}
	} else {
		pl_q30 u[3];
		pl_nvec3 n;
		int16_t n16[3];
		if (ti->mode == PL_SHADE_EXACT && ti->patch) {
			if (pl_patch_normal(ti->patch, attr[A_ST], attr[A_ST + 1], &n) == 0)
				n = pl_camera_dir_to_eye(&zb->fr->cam, n);
			else
				n = (pl_nvec3){ 0, 0, PL_Q30_ONE };
		} else {
			pl_normalize_q30(attr[A_N], attr[A_N + 1], attr[A_N + 2], u);
			n = (pl_nvec3){ u[0], u[1], u[2] };
		}
		n16[0] = q30_to_q15(n.x);
		n16[1] = q30_to_q15(n.y);
		n16[2] = q30_to_q15(n.z);
		pl_shade_fragment(zb->fr, ti->mat, n16, px, py, z, c);
	}
	pl_tlayers_insert(&zb->tl, px, py, z, (uint16_t)ti->id, c);
}

static void write_frag(zbuf *zb, const tri_info *ti, int32_t px, int32_t py, pl_depth z,
                       const int32_t *attr)
{
	pl_fragline *fl = &zb->ff.row[py];
	if (z >= fl->depth[px])
		return;
	if (zb->tl.px && ti->mat->transmit > 0) {
		write_transparent(zb, ti, px, py, z, attr);
		return;
	}
	fl->depth[px] = z;
	fl->id[px] = (uint16_t)ti->id;
	fl->lit[px] = 0;
	if (ti->mode == PL_SHADE_FLAT) {
		memcpy(fl->nrm + 3 * px, ti->nrm, sizeof ti->nrm);
		memcpy(fl->rgb + 3 * px, ti->rgb, sizeof ti->rgb);
		fl->lit[px] = 1;
	} else {
		pl_q30 u[3];
		pl_nvec3 n;
		if (ti->mode == PL_SHADE_EXACT && ti->patch) {
			if (pl_patch_normal(ti->patch, attr[A_ST], attr[A_ST + 1], &n) == 0)
				n = pl_camera_dir_to_eye(&zb->fr->cam, n);
			else
				n = (pl_nvec3){ 0, 0, PL_Q30_ONE };
		} else {
			pl_normalize_q30(attr[A_N], attr[A_N + 1], attr[A_N + 2], u);
			n = (pl_nvec3){ u[0], u[1], u[2] };
		}
		fl->nrm[3 * px] = q30_to_q15(n.x);
		fl->nrm[3 * px + 1] = q30_to_q15(n.y);
		fl->nrm[3 * px + 2] = q30_to_q15(n.z);
		if (ti->mode == PL_SHADE_GOURAUD) {
			int c;
			for (c = 0; c < 3; c++) {
				int64_t v = pl_asr64(attr[A_RGB + c], 15);
				fl->rgb[3 * px + c] = (pl_c15)(v < 0 ? 0 : v > PL_C_ONE ? PL_C_ONE : v);
			}
			fl->lit[px] = 1;
		}
	}
	if (fl->st) {
		fl->st[2 * px] = ti->patch ? attr[A_ST] : 0;
		fl->st[2 * px + 1] = ti->patch ? attr[A_ST + 1] : 0;
	}
}

static void raster_tri(zbuf *zb, const tvert *v0, const tvert *v1, const tvert *v2,
                       const tri_info *ti)
{
	const tvert *v[3];
	int64_t area, minx, maxx, miny, maxy, e[3], ex[3];
	int64_t px0, px1, py0, py1, py, px;
	pl_q30 r[3];
	pl_q16 wmin;
	unsigned sh = 0;
	int i, k, own[3];
	int32_t W = zb->dmap ? zb->dw : zb->fr->width, H = zb->dmap ? zb->dh : zb->fr->height;
	area = (v1->x - v0->x) * (v2->y - v0->y) - (v1->y - v0->y) * (v2->x - v0->x);
	if (area == 0)
		return;   /* zero-area faces cover no pixel */
	v[0] = v0;
	v[1] = area > 0 ? v1 : v2;
	v[2] = area > 0 ? v2 : v1;
	if (area < 0)
		area = -area;
	while ((area >> sh) >= ((int64_t)1 << 32))
		sh++;
	minx = maxx = v[0]->x;
	miny = maxy = v[0]->y;
	for (i = 1; i < 3; i++) {
		if (v[i]->x < minx) minx = v[i]->x;
		if (v[i]->x > maxx) maxx = v[i]->x;
		if (v[i]->y < miny) miny = v[i]->y;
		if (v[i]->y > maxy) maxy = v[i]->y;
	}
	/* pixel px has its centre at 256 px + 128 */
	px0 = -floor_div(-(minx - 128), 256);
	px1 = floor_div(maxx - 128, 256);
	py0 = -floor_div(-(miny - 128), 256);
	py1 = floor_div(maxy - 128, 256);
	if (px0 < 0) px0 = 0;
	if (py0 < 0) py0 = 0;
	if (px1 > W - 1) px1 = W - 1;
	if (py1 > H - 1) py1 = H - 1;
	if (px0 > px1 || py0 > py1)
		return;
	wmin = v[0]->w;
	for (i = 1; i < 3; i++)
		if (v[i]->w < wmin)
			wmin = v[i]->w;
	for (i = 0; i < 3; i++) {
		r[i] = (pl_q30)(((int64_t)wmin << 30) / v[i]->w);   /* wmin / w_i in (0, 1] */
		own[i] = owns_edge(v[(i + 1) % 3], v[(i + 2) % 3]);
		/* e[i] is the edge opposite vertex i: area * barycentric i */
		ex[i] = -(v[(i + 2) % 3]->y - v[(i + 1) % 3]->y) * 256;
	}
	for (py = py0; py <= py1; py++) {
		int64_t cy = py * 256 + 128, cx = px0 * 256 + 128;
		pl_depth *zrow = zb->dmap ? zb->dmap + py * W : zb->ff.row[py].depth;
		for (i = 0; i < 3; i++) {
			const tvert *a = v[(i + 1) % 3], *b = v[(i + 2) % 3];
			e[i] = (b->x - a->x) * (cy - a->y) - (b->y - a->y) * (cx - a->x);
		}
		for (px = px0; px <= px1; px++, e[0] += ex[0], e[1] += ex[1], e[2] += ex[2]) {
			int64_t l[3], mu[3], d, b1, b2, b0;
			int32_t attr[NATTR];
			pl_depth z;
			int64_t zz;
			if (e[0] < 0 || e[1] < 0 || e[2] < 0 || (e[0] == 0 && !own[0]) ||
			    (e[1] == 0 && !own[1]) || (e[2] == 0 && !own[2]))
				continue;
			if (zb->fr->stats && !zb->dmap)
				zb->fr->stats->fragments++;
			l[1] = ((e[1] >> sh) << 30) / (area >> sh);
			l[2] = ((e[2] >> sh) << 30) / (area >> sh);
			l[0] = PL_Q30_ONE - l[1] - l[2];
			zz = (int64_t)v[0]->z + pl_asr64(l[1] * ((int64_t)v[1]->z - v[0]->z), 30) +
			     pl_asr64(l[2] * ((int64_t)v[2]->z - v[0]->z), 30);
			z = (pl_depth)(zz < 0 ? 0 : zz > (int64_t)PL_DEPTH_FAR - 1 ? PL_DEPTH_FAR - 1 : zz);
			if (z >= zrow[px])
				continue;
			if (zb->dmap) {
				zrow[px] = z;     /* depth only: no attributes */
				continue;
			}
			for (i = 0; i < 3; i++)
				mu[i] = (l[i] < 0 ? 0 : l[i]) * r[i] >> 30;
			d = mu[0] + mu[1] + mu[2];
			if (d <= 0)
				d = 1;
			b1 = (mu[1] << 30) / d;
			b2 = (mu[2] << 30) / d;
			b0 = PL_Q30_ONE - b1 - b2;
			for (k = 0; k < NATTR; k++)
				attr[k] = pl_sat32(pl_asr64(b0 * v[0]->a[k] + b1 * v[1]->a[k] + b2 * v[2]->a[k], 30), 0);
			write_frag(zb, ti, (int32_t)px, (int32_t)py, z, attr);
		}
	}
}

/* Clips a polygon in eye space, projects it, and rasterises its fan. */
static int draw_poly(zbuf *zb, const pl_clip_vert *in, int n, const tri_info *ti)
{
	pl_clip_vert out[PL_MAX_POLY_VERTS];
	tvert tv[PL_MAX_POLY_VERTS];
	int m = pl_clip_polygon(&zb->fr->cam, in, n, NATTR, out), i;
	for (i = 0; i < m; i++) {
		pl_q16 ix, iy;
		if (pl_camera_project(&zb->fr->cam, out[i].e, &ix, &iy, &tv[i].z))
			return 0;   /* clipping keeps this from happening; drop the polygon */
		tv[i].x = pl_rshr64(ix, 8);
		tv[i].y = pl_rshr64(iy, 8);
		tv[i].w = -out[i].e.z;
		if (tv[i].w <= 0)
			return 0;
		memcpy(tv[i].a, out[i].a, sizeof tv[i].a);
	}
	for (i = 1; i + 1 < m; i++)
		raster_tri(zb, &tv[0], &tv[i], &tv[i + 1], ti);
	return 0;
}

/* Fills a clip vertex: eye position, eye normal, colour for Gouraud, (s, t). */
static void make_vert(const pl_frame *fr, const tri_info *ti, pl_vec3 pe, pl_nvec3 ne,
                      const pl_q30 *st, pl_clip_vert *cv)
{
	cv->e = pe;
	cv->a[A_N] = ne.x;
	cv->a[A_N + 1] = ne.y;
	cv->a[A_N + 2] = ne.z;
	cv->a[A_RGB] = cv->a[A_RGB + 1] = cv->a[A_RGB + 2] = 0;
	if (ti->mode == PL_SHADE_GOURAUD) {
		pl_c15 c[3];
		pl_shade_facing(&fr->shader, ti->mat, ne, pe, c);
		cv->a[A_RGB] = c[0] << 15;
		cv->a[A_RGB + 1] = c[1] << 15;
		cv->a[A_RGB + 2] = c[2] << 15;
	}
	cv->a[A_ST] = st ? st[0] : 0;
	cv->a[A_ST + 1] = st ? st[1] : 0;
}

static void set_flat(const pl_frame *fr, tri_info *ti, pl_nvec3 nw, pl_vec3 centre_eye)
{
	pl_nvec3 n = pl_camera_dir_to_eye(&fr->cam, nw), v = pl_shade_view_dir(centre_eye);
	if ((int64_t)n.x * v.x + (int64_t)n.y * v.y + (int64_t)n.z * v.z < 0)
		n = (pl_nvec3){ -n.x, -n.y, -n.z };
	pl_shade_point(&fr->shader, ti->mat, n, v, centre_eye, ti->rgb);
	ti->nrm[0] = q30_to_q15(n.x);
	ti->nrm[1] = q30_to_q15(n.y);
	ti->nrm[2] = q30_to_q15(n.z);
}

static int draw_mesh(zbuf *zb, const pl_object *o)
{
	pl_frame *fr = zb->fr;
	const pl_mesh *m = o->mesh;
	pl_nvec3 *cn = NULL;
	size_t mark = pl_arena_mark(fr->arena);
	uint32_t f, k;
	int err;
	if (!m->nrm && fr->shade_mesh != PL_SHADE_FLAT &&
	    (err = pl_mesh_corner_normals(m, fr->opts->crease_cos, fr->arena, &cn)))
		return err;
	for (f = 0; f < m->nface; f++) {
		uint32_t a = m->face_start[f], b = m->face_start[f + 1];
		pl_clip_vert cv[PL_MAX_POLY_VERTS];
		tri_info ti;
		int64_t c[3] = { 0, 0, 0 };
		ti.id = o->id_base + 1 + f;
		ti.mat = &fr->scene->mat[m->face_mat ? m->face_mat[f] : m->mat];
		ti.mode = fr->shade_mesh;
		ti.patch = NULL;
		for (k = a; k < b; k++) {
			pl_vec3 pe;
			pl_nvec3 nw = { 0, 0, PL_Q30_ONE };
			if (pl_camera_to_eye(&fr->cam, m->pos[m->vidx[k]], &pe))
				return PL_ERR_RANGE;
			if (m->nrm && m->nidx)
				nw = m->nrm[m->nidx[k]];
			else if (cn)
				nw = cn[k];
			make_vert(fr, &ti, pe, pl_camera_dir_to_eye(&fr->cam, nw), NULL, &cv[k - a]);
			c[0] += pe.x;
			c[1] += pe.y;
			c[2] += pe.z;
		}
		if (ti.mode == PL_SHADE_FLAT) {
			pl_nvec3 nf;
			int64_t nv = (int64_t)(b - a);
			pl_mesh_face_normal(m, f, &nf);
			set_flat(fr, &ti, nf, pl_vec3_make((pl_q16)(c[0] / nv), (pl_q16)(c[1] / nv),
			                                   (pl_q16)(c[2] / nv)));
		}
		draw_poly(zb, cv, (int)(b - a), &ti);
	}
	pl_arena_release(fr->arena, mark);
	return 0;
}

typedef struct gvert {
	pl_vec3 e;       /* eye position */
	pl_nvec3 n;      /* eye normal */
	pl_q30 st[2];
} gvert;

/* PL_ZBUFFER_ARENA_BYTES and PL_FRAGFRAME_BYTES (render.h) count on these sizes */
typedef char gvert_size_check[sizeof(gvert) <= 32 && sizeof(pl_fragline) <= 64 ? 1 : -1];

static int draw_patches(zbuf *zb, const pl_object *o)
{
	pl_frame *fr = zb->fr;
	const pl_patchset *ps = o->patches;
	uint32_t n = fr->opts->dice, i, j, q;
	size_t mark = pl_arena_mark(fr->arena);
	gvert *g = pl_arena_array(fr->arena, (size_t)(n + 1) * (n + 1), sizeof *g);
	if (!g)
		return PL_ERR_NOMEM;
	for (q = 0; q < ps->n; q++) {
		const pl_patch *p = &ps->patch[q];
		tri_info ti;
		ti.id = o->id_base + 1 + q;
		ti.mat = &fr->scene->mat[ps->patch_mat ? ps->patch_mat[q] : ps->mat];
		ti.mode = fr->shade_patch;
		ti.patch = p;
		for (i = 0; i <= n; i++)
			for (j = 0; j <= n; j++) {
				gvert *gv = &g[i * (n + 1) + j];
				pl_vec3 pw;
				pl_nvec3 nw;
				pl_dice_point(p, n, i, j, &pw, &nw, gv->st);
				if (pl_camera_to_eye(&fr->cam, pw, &gv->e))
					return PL_ERR_RANGE;
				gv->n = pl_camera_dir_to_eye(&fr->cam, nw);
			}
		for (i = 0; i < n; i++)
			for (j = 0; j < n; j++) {
				/* cell corners a (i,j), b (i+1,j), c (i+1,j+1), d (i,j+1) */
				const gvert *c4[4];
				static const int tri[2][3] = { { 0, 1, 2 }, { 0, 2, 3 } };
				int t, k;
				c4[0] = &g[i * (n + 1) + j];
				c4[1] = &g[(i + 1) * (n + 1) + j];
				c4[2] = &g[(i + 1) * (n + 1) + j + 1];
				c4[3] = &g[i * (n + 1) + j + 1];
				for (t = 0; t < 2; t++) {
					pl_clip_vert cv[3];
					for (k = 0; k < 3; k++) {
						const gvert *gv = c4[tri[t][k]];
						make_vert(fr, &ti, gv->e, gv->n, gv->st, &cv[k]);
					}
					if (ti.mode == PL_SHADE_FLAT) {
						/* the surface normal at the triangle's parametric centre */
						pl_q30 s = (pl_q30)(((int64_t)c4[tri[t][0]]->st[0] + c4[tri[t][1]]->st[0] + c4[tri[t][2]]->st[0]) / 3);
						pl_q30 tt = (pl_q30)(((int64_t)c4[tri[t][0]]->st[1] + c4[tri[t][1]]->st[1] + c4[tri[t][2]]->st[1]) / 3);
						pl_patch_point pt;
						pl_nvec3 nw;
						pl_vec3 pe;
						pl_patch_eval(p, s, tt, 2, &pt);
						if (pl_patch_point_normal(&pt, &nw))
							nw = (pl_nvec3){ 0, 0, PL_Q30_ONE };
						if (pl_camera_to_eye(&fr->cam, pt.d[0][0], &pe))
							return PL_ERR_RANGE;
						set_flat(fr, &ti, nw, pe);
					}
					draw_poly(zb, cv, 3, &ti);
				}
			}
	}
	pl_arena_release(fr->arena, mark);
	return 0;
}

/* Clears the frame (and layers) and draws the scene with the camera as it is. */
static int zbuffer_draw(void *ctx)
{
	zbuf *zb = ctx;
	pl_frame *fr = zb->fr;
	uint32_t k;
	int32_t y;
	int err;
	for (y = 0; y < fr->height; y++)
		pl_fragline_clear(&zb->ff.row[y], fr->width);
	if (zb->tl.px)
		pl_tlayers_clear(&zb->tl);
	for (k = 0; k < fr->scene->nobj; k++) {
		const pl_object *o = &fr->scene->obj[k];
		err = o->mesh ? draw_mesh(zb, o) : draw_patches(zb, o);
		if (err)
			return err;
	}
	return 0;
}

static int zbuffer_render(pl_frame *fr)
{
	zbuf zb;
	uint32_t k;
	int32_t i;
	int err;
	zb.fr = fr;
	zb.tl.px = NULL;
	zb.dmap = NULL;
	if ((err = pl_fragframe_alloc(fr, &zb.ff)))
		return err;
	if (pl_scene_transparent(fr->scene) && (err = pl_tlayers_alloc(fr, &zb.tl)))
		return err;
	if (fr->opts->aa > 1)
		return pl_ss_render(fr, &zb.ff, zb.tl.px ? &zb.tl : NULL, zbuffer_draw, &zb);
	for (k = 0; k < fr->scene->nobj; k++) {
		const pl_object *o = &fr->scene->obj[k];
		err = o->mesh ? draw_mesh(&zb, o) : draw_patches(&zb, o);
		if (err)
			return err;
	}
	if (!zb.tl.px)
		return pl_fragframe_emit(fr, &zb.ff);
	for (i = 0; i < fr->height; i++) {
		int32_t y = pl_frame_row(fr, i);
		pl_line_begin(fr, y);
		pl_line_frags(fr, &zb.ff.row[y]);
		pl_tlayers_emit_row(fr, &zb.tl, y, &zb.ff.row[y]);
		if ((err = pl_line_end(fr)))
			return err;
	}
	return 0;
}

static size_t zbuffer_arena_bytes(const pl_frame *fr)
{
	size_t n = pl_fragframe_bytes(fr), extra = 0;
	if (pl_scene_transparent(fr->scene))
		n += pl_tlayers_bytes(fr);
	if (fr->opts->aa > 1)
		n += pl_ss_bytes(fr);
	uint32_t k;
	for (k = 0; k < fr->scene->nobj; k++) {
		const pl_object *o = &fr->scene->obj[k];
		size_t e;
		if (o->mesh) {
			const pl_mesh *m = o->mesh;
			size_t nc = m->face_start[m->nface];
			e = nc * sizeof(pl_nvec3) * 2 + m->nface * sizeof(pl_nvec3) +
			    ((size_t)m->npos + 1) * sizeof(uint32_t) + nc * sizeof(uint32_t) + 4 * PL_ARENA_ALIGN;
		} else {
			size_t d = (size_t)fr->opts->dice + 1;
			e = d * d * sizeof(gvert) + PL_ARENA_ALIGN;
		}
		if (e > extra)
			extra = e;
	}
	return n + extra;
}

/* ---- depth-only views (vis.h): the same rasteriser, no attributes ---- */

pl_depth pl_depthview_depth(const pl_depthview *dv, int64_t w)
{
	int64_t n = dv->cam.znear, f = dv->cam.zfar;
	if (!dv->ortho)
		return w > INT32_MAX ? PL_DEPTH_FAR : pl_camera_depth(&dv->cam, (pl_q16)(w < 0 ? 0 : w));
	if (w <= n)
		return 0;
	if (w >= f)
		return PL_DEPTH_FAR;
	/* (w - n) < f - n < 2^32, times 2^32 - 1 < 2^64: split to stay in int64 */
	return (pl_depth)(((uint64_t)(w - n) * UINT32_MAX) / (uint64_t)(f - n));
}

int pl_depthview_project(const pl_depthview *dv, pl_vec3 e, pl_q16 *ix, pl_q16 *iy, pl_depth *d)
{
	int64_t x, y, g = (int64_t)PL_GUARD_PIXELS * PL_Q16_ONE;
	if (!dv->ortho)
		return pl_camera_project(&dv->cam, e, ix, iy, d);
	x = dv->cam.cx + pl_rshr64((int64_t)dv->cam.focal * e.x, 16);
	y = dv->cam.cy - pl_rshr64((int64_t)dv->cam.focal * e.y, 16);
	*d = pl_depthview_depth(dv, -(int64_t)e.z);
	if (x < -g || x > g || y < -g || y > g) {
		*ix = (pl_q16)(x < -g ? -g : x > g ? g : x);
		*iy = (pl_q16)(y < -g ? -g : y > g ? g : y);
		return PL_ERR_RANGE;
	}
	*ix = (pl_q16)x;
	*iy = (pl_q16)y;
	return 0;
}

/* One convex polygon of view-space points (n <= PL_MAX_POLY_VERTS - 6). */
static void depth_poly(zbuf *zb, const pl_depthview *dv, const pl_vec3 *e, int n)
{
	pl_clip_vert in[PL_MAX_POLY_VERTS], out[PL_MAX_POLY_VERTS];
	tvert tv[PL_MAX_POLY_VERTS];
	int m, i;
	for (i = 0; i < n; i++)
		in[i].e = e[i];
	if (dv->ortho) {
		/* the view box holds the whole scene: nothing to clip */
		memcpy(out, in, (size_t)n * sizeof *in);
		m = n;
	} else {
		m = pl_clip_polygon(&dv->cam, in, n, 0, out);
	}
	for (i = 0; i < m; i++) {
		pl_q16 ix, iy;
		if (pl_depthview_project(dv, out[i].e, &ix, &iy, &tv[i].z))
			return;
		tv[i].x = pl_rshr64(ix, 8);
		tv[i].y = pl_rshr64(iy, 8);
		tv[i].w = dv->ortho ? PL_Q16_ONE : -out[i].e.z;
		if (tv[i].w <= 0)
			return;
		memset(tv[i].a, 0, sizeof tv[i].a);
	}
	for (i = 1; i + 1 < m; i++)
		raster_tri(zb, &tv[0], &tv[i], &tv[i + 1], NULL);
}

size_t pl_zbuffer_depth_bytes(const pl_frame *fr)
{
	size_t d = (size_t)fr->opts->dice + 1;
	return d * d * sizeof(pl_vec3) + PL_ARENA_ALIGN;
}

int pl_zbuffer_depth(pl_frame *fr, const pl_depthview *dv)
{
	zbuf zb;
	uint32_t k, f, q, i, j, n = fr->opts->dice;
	size_t npx = (size_t)dv->cam.width * (size_t)dv->cam.height, mark, x;
	pl_vec3 *g, e[PL_MAX_POLY_VERTS];
	memset(&zb, 0, sizeof zb);
	zb.fr = fr;
	zb.dmap = dv->depth;
	zb.dw = dv->cam.width;
	zb.dh = dv->cam.height;
	for (x = 0; x < npx; x++)
		zb.dmap[x] = PL_DEPTH_FAR;
	mark = pl_arena_mark(fr->arena);
	if (!(g = pl_arena_array(fr->arena, (size_t)(n + 1) * (n + 1), sizeof *g)))
		return PL_ERR_NOMEM;
	for (k = 0; k < fr->scene->nobj; k++) {
		const pl_object *o = &fr->scene->obj[k];
		if (o->mesh) {
			const pl_mesh *m = o->mesh;
			for (f = 0; f < m->nface; f++) {
				uint32_t a = m->face_start[f], b = m->face_start[f + 1], c;
				if (b - a > PL_MAX_POLY_VERTS - 6)
					continue;
				for (c = a; c < b; c++)
					if (pl_camera_to_eye(&dv->cam, m->pos[m->vidx[c]], &e[c - a]))
						return PL_ERR_RANGE;
				depth_poly(&zb, dv, e, (int)(b - a));
			}
			continue;
		}
		for (q = 0; q < o->patches->n; q++) {
			const pl_patch *p = &o->patches->patch[q];
			for (i = 0; i <= n; i++)
				for (j = 0; j <= n; j++) {
					pl_vec3 pw;
					pl_nvec3 nw;
					pl_q30 st[2];
					pl_dice_point(p, n, i, j, &pw, &nw, st);
					if (pl_camera_to_eye(&dv->cam, pw, &g[i * (n + 1) + j]))
						return PL_ERR_RANGE;
				}
			for (i = 0; i < n; i++)
				for (j = 0; j < n; j++) {
					/* the cells' triangles (a, b, c), (a, c, d) as the method draws them */
					e[0] = g[i * (n + 1) + j];
					e[1] = g[(i + 1) * (n + 1) + j];
					e[2] = g[(i + 1) * (n + 1) + j + 1];
					depth_poly(&zb, dv, e, 3);
					e[1] = e[2];
					e[2] = g[i * (n + 1) + j + 1];
					depth_poly(&zb, dv, e, 3);
				}
		}
	}
	pl_arena_release(fr->arena, mark);
	return 0;
}

const pl_method pl_method_zbuffer = {
	"zbuffer", PL_M_MESHES, zbuffer_render, zbuffer_arena_bytes
};
