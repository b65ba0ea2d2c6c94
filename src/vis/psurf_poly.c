/* Polygons of mixed scenes for the patch scan-line methods (psurf.h).
**
** A face enters the shared Y scan with the rows of its clipped projection. When
** it becomes active it is shaded at its corners as the frame's polygon shading
** asks (flat: one colour; Gouraud: corner colours; Phong and the exact modes:
** corner normals, the mesh's or the crease-angle averages), clipped against the
** near plane and the guard band, projected, and kept as a fan of triangles in
** the pool (one block each). On every row a triangle covers, its pixels (the
** centres inside it, top-left ownership of shared edges as in the z-buffer)
** go into the line depth buffer with the patches' fragments: depth from the
** perspective-correct w (1/w is affine in the image), so that a polygon cutting
** a patch meets it on the true intersection curve; attributes perspective
** correct. Transparent faces are composited back to front with the transparent
** patch spans (psurf.c). Memory: the active triangles only.
** PL_WITH_PATCH_METHOD_MESHES 0 (config.h) compiles the stubs at the end instead:
** a scene with a mesh is refused before the scan. */
#include "psurf.h"

#if PL_WITH_PATCH_METHOD_MESHES

/* attribute slots of a clipped corner */
enum { A_N = 0, A_RGB = 3, NATTR = 6 };

struct ps_tri {
	uint16_t next;
	uint8_t mode;                /* pl_shading */
	uint8_t transparent;
	uint16_t id, mat;
	int32_t r0, r1;              /* rows */
	int32_t x[3], y[3];          /* image position, 1/256 pixel; counter-clockwise in y-down */
	pl_q16 w[3];                 /* -z_e */
	pl_q16 wmin;
	pl_q30 rw[3];                /* wmin / w_i */
	int32_t a[3][NATTR];
	int64_t area;
	uint8_t own[3];              /* edge i (opposite corner i) owns its pixels on it */
	uint8_t sh;                  /* area >> sh < 2^32 */
	pl_c15 flat[3];
	pl_q30 fn[3];                /* flat: the face normal (facing the viewer) */
};

static inline int64_t floor_div(int64_t a, int64_t b)
{
	int64_t q = a / b;
	return (a % b != 0 && (a < 0) != (b < 0)) ? q - 1 : q;
}

static int face_eye(const psurf *ps, const pl_mesh *m, uint32_t f, pl_vec3 *e, int *n)
{
	uint32_t a = m->face_start[f], b = m->face_start[f + 1], k;
	if (b - a < 3 || b - a > PL_MAX_POLY_VERTS - 6)
		return -1;
	for (k = a; k < b; k++)
		if (pl_camera_to_eye(&ps->fr->cam, m->pos[m->vidx[k]], &e[k - a]))
			return -1;
	*n = (int)(b - a);
	return 0;
}

int ps_face_rows(const psurf *ps, const pl_object *o, uint32_t f, int32_t *y0, int32_t *y1)
{
	pl_vec3 e[PL_MAX_POLY_VERTS];
	pl_clip_vert cin[PL_MAX_POLY_VERTS], out[PL_MAX_POLY_VERTS];
	pl_q16 ymin = PL_Q16_MAX, ymax = PL_Q16_MIN;
	int n, m, i;
	if (face_eye(ps, o->mesh, f, e, &n))
		return PL_YSCAN_SKIP;
	memset(cin, 0, sizeof cin[0] * (size_t)n);
	for (i = 0; i < n; i++)
		cin[i].e = e[i];
	m = pl_clip_polygon(&ps->fr->cam, cin, n, 0, out);
	if (m < 3)
		return PL_YSCAN_SKIP;
	for (i = 0; i < m; i++) {
		pl_q16 x, y;
		pl_depth d;
		if (pl_camera_project(&ps->fr->cam, out[i].e, &x, &y, &d))
			return PL_YSCAN_SKIP;
		if (y < ymin) ymin = y;
		if (y > ymax) ymax = y;
	}
	/* pixel centres y + 0.5 inside [ymin, ymax] (one row of margin each way) */
	*y0 = (int32_t)floor_div((int64_t)ymin - PL_Q16_ONE / 2, PL_Q16_ONE);
	*y1 = (int32_t)floor_div((int64_t)ymax - PL_Q16_ONE / 2, PL_Q16_ONE) + 1;
	return 0;
}

static int add_tri(psurf *ps, const struct ps_tri *proto, const pl_clip_vert *cv,
                   const int32_t (*xy)[2], const pl_q16 *w, int i0, int i1, int i2)
{
	const int idx[3] = { i0, i1, i2 };
	struct ps_tri *t;
	int64_t area, miny, maxy, r0, r1;
	uint32_t h;
	int k, c;
	area = ((int64_t)xy[i1][0] - xy[i0][0]) * ((int64_t)xy[i2][1] - xy[i0][1]) -
	       ((int64_t)xy[i1][1] - xy[i0][1]) * ((int64_t)xy[i2][0] - xy[i0][0]);
	if (area == 0)
		return 0;     /* zero-area triangles cover no pixel */
	miny = maxy = xy[i0][1];
	for (k = 1; k < 3; k++) {
		if (xy[idx[k]][1] < miny) miny = xy[idx[k]][1];
		if (xy[idx[k]][1] > maxy) maxy = xy[idx[k]][1];
	}
	/* (sub-)rows whose centres (2 r + 1) 128 / naa lie in [miny, maxy] */
	r0 = -floor_div(-(miny * ps->naa - 128), 256);
	r1 = floor_div(maxy * ps->naa - 128, 256);
	if (r0 < ps->row)
		r0 = ps->row;
	if (r1 > (int64_t)ps->fr->height * ps->naa - 1)
		r1 = (int64_t)ps->fr->height * ps->naa - 1;
	if (r0 > r1)
		return 0;
	h = pl_pool_alloc(&ps->pool, sizeof(struct ps_tri));
	if (!h)
		return PL_ERR_NOMEM;
	t = pl_pool_ptr(&ps->pool, h);
	*t = *proto;
	t->r0 = (int32_t)r0;
	t->r1 = (int32_t)r1;
	for (k = 0; k < 3; k++) {
		/* counter-clockwise: positive area in (x right, y down) */
		int s = area > 0 ? idx[k] : idx[k == 0 ? 0 : 3 - k];
		t->x[k] = xy[s][0];
		t->y[k] = xy[s][1];
		t->w[k] = w[s];
		for (c = 0; c < NATTR; c++)
			t->a[k][c] = cv[s].a[c];
	}
	t->area = area < 0 ? -area : area;
	t->sh = 0;
	while ((t->area >> t->sh) >= ((int64_t)1 << 32))
		t->sh++;
	t->wmin = t->w[0];
	for (k = 1; k < 3; k++)
		if (t->w[k] < t->wmin)
			t->wmin = t->w[k];
	for (k = 0; k < 3; k++) {
		int a = (k + 1) % 3, b = (k + 2) % 3;
		int64_t dx = (int64_t)t->x[b] - t->x[a], dy = (int64_t)t->y[b] - t->y[a];
		t->rw[k] = (pl_q30)(((int64_t)t->wmin << 30) / t->w[k]);
		t->own[k] = (uint8_t)(dy < 0 || (dy == 0 && dx > 0));
	}
	t->next = ps->faces;
	ps->faces = (uint16_t)h;
	return 0;
}

int ps_enter_face(psurf *ps, const pl_object *o, uint32_t f)
{
	pl_frame *fr = ps->fr;
	const pl_mesh *m = o->mesh;
	const pl_nvec3 *cn = ps->corner ? ps->corner[o - fr->scene->obj] : NULL;
	pl_vec3 e[PL_MAX_POLY_VERTS];
	pl_clip_vert cv[PL_MAX_POLY_VERTS], out[PL_MAX_POLY_VERTS];
	int32_t xy[PL_MAX_POLY_VERTS][2];
	pl_q16 w[PL_MAX_POLY_VERTS];
	struct ps_tri proto;
	uint32_t a = m->face_start[f], k;
	int n, nc, i, err;
	int64_t c[3] = { 0, 0, 0 };
	if (face_eye(ps, m, f, e, &n))
		return 0;
	memset(&proto, 0, sizeof proto);
	proto.id = (uint16_t)(o->id_base + 1 + f);
	proto.mat = (uint16_t)(m->face_mat ? m->face_mat[f] : m->mat);
	proto.mode = (uint8_t)fr->shade_mesh;
	proto.transparent = fr->scene->mat[proto.mat].transmit > 0;
	for (i = 0; i < n; i++) {
		pl_nvec3 nw = { 0, 0, PL_Q30_ONE }, ne;
		k = a + (uint32_t)i;
		if (m->nrm && m->nidx)
			nw = m->nrm[m->nidx[k]];
		else if (cn)
			nw = cn[k];
		ne = pl_camera_dir_to_eye(&fr->cam, nw);
		memset(&cv[i], 0, sizeof cv[i]);
		cv[i].e = e[i];
		cv[i].a[A_N] = ne.x;
		cv[i].a[A_N + 1] = ne.y;
		cv[i].a[A_N + 2] = ne.z;
		if (fr->shade_mesh == PL_SHADE_GOURAUD) {
			pl_c15 col[3];
			pl_shade_facing(&fr->shader, &fr->scene->mat[proto.mat], ne, e[i], col);
			cv[i].a[A_RGB] = col[0] << 15;
			cv[i].a[A_RGB + 1] = col[1] << 15;
			cv[i].a[A_RGB + 2] = col[2] << 15;
		}
		c[0] += e[i].x;
		c[1] += e[i].y;
		c[2] += e[i].z;
	}
	{
		/* the face normal (flat shading, and the facing of interpolated normals) */
		pl_nvec3 nf, ne, v;
		pl_vec3 ce = pl_vec3_make((pl_q16)(c[0] / n), (pl_q16)(c[1] / n), (pl_q16)(c[2] / n));
		pl_mesh_face_normal(m, f, &nf);
		ne = pl_camera_dir_to_eye(&fr->cam, nf);
		v = pl_shade_view_dir(ce);
		if ((int64_t)ne.x * v.x + (int64_t)ne.y * v.y + (int64_t)ne.z * v.z < 0)
			ne = (pl_nvec3){ -ne.x, -ne.y, -ne.z };
		proto.fn[0] = ne.x;
		proto.fn[1] = ne.y;
		proto.fn[2] = ne.z;
		if (fr->shade_mesh == PL_SHADE_FLAT)
			pl_shade_point(&fr->shader, &fr->scene->mat[proto.mat], ne, v, ce, proto.flat);
	}
	nc = pl_clip_polygon(&fr->cam, cv, n, NATTR, out);
	for (i = 0; i < nc; i++) {
		pl_q16 ix, iy;
		pl_depth d;
		if (pl_camera_project(&fr->cam, out[i].e, &ix, &iy, &d))
			return 0;     /* clipping keeps this from happening: drop the face */
		xy[i][0] = (int32_t)pl_rshr64(ix, 8);
		xy[i][1] = (int32_t)pl_rshr64(iy, 8);
		w[i] = -out[i].e.z;
		if (w[i] <= 0)
			return 0;
	}
	for (i = 1; i + 1 < nc; i++)
		if ((err = add_tri(ps, &proto, out, (const int32_t (*)[2])xy, w, 0, i, i + 1)))
			return err;
	return 0;
}

/* The pixels of triangle t on the current row: emitted (emit != 0) through the
** chunk in ps->cmode, or only measured: returns the number of pixels and, in
** *key, w (Q16) at the middle one. */
static int32_t tri_row(psurf *ps, const struct ps_tri *t, int emit, int64_t *key)
{
	const pl_frame *fr = ps->fr;
	int64_t cy = ps->yc >> 8, e[3], ex[3], cx, minx, maxx;
	int64_t px0, px1, px, first = -1, last = -1;
	int32_t cnt = 0;
	int i;
	minx = maxx = t->x[0];
	for (i = 1; i < 3; i++) {
		if (t->x[i] < minx) minx = t->x[i];
		if (t->x[i] > maxx) maxx = t->x[i];
	}
	px0 = -floor_div(-(minx - 128 - pl_asr64(ps->xoff, 8)), 256);
	px1 = floor_div(maxx - 128 - pl_asr64(ps->xoff, 8), 256);
	if (px0 < 0) px0 = 0;
	if (px1 > fr->width - 1) px1 = fr->width - 1;
	if (px0 > px1)
		return 0;
	cx = px0 * 256 + 128 + pl_asr64(ps->xoff, 8);     /* the sample: pixel centre + offset */
	for (i = 0; i < 3; i++) {
		int a = (i + 1) % 3, b = (i + 2) % 3;
		e[i] = ((int64_t)t->x[b] - t->x[a]) * (cy - t->y[a]) - ((int64_t)t->y[b] - t->y[a]) * (cx - t->x[a]);
		ex[i] = -((int64_t)t->y[b] - t->y[a]) * 256;
	}
	for (px = px0; px <= px1; px++, e[0] += ex[0], e[1] += ex[1], e[2] += ex[2]) {
		int64_t l[3], mu[3], d, b[3], wq;
		pl_q30 n[3];
		pl_c15 rgb[3];
		pl_depth z;
		int k;
		if (e[0] < 0 || e[1] < 0 || e[2] < 0 || (e[0] == 0 && !t->own[0]) ||
		    (e[1] == 0 && !t->own[1]) || (e[2] == 0 && !t->own[2]))
			continue;
		if (!emit) {
			if (first < 0)
				first = px;
			last = px;
			continue;
		}
		cnt++;
		l[1] = pl_asr64(e[1], t->sh) * ((int64_t)1 << 30) / (t->area >> t->sh);
		l[2] = pl_asr64(e[2], t->sh) * ((int64_t)1 << 30) / (t->area >> t->sh);
		l[0] = PL_Q30_ONE - l[1] - l[2];
		for (k = 0; k < 3; k++)
			mu[k] = (l[k] < 0 ? 0 : l[k]) * t->rw[k] >> 30;
		d = mu[0] + mu[1] + mu[2];
		if (d <= 0)
			d = 1;
		/* 1/w is affine in the image: w = wmin / sum(l_i wmin / w_i) */
		wq = ((int64_t)t->wmin << 30) / d;
		if (wq > INT32_MAX)
			wq = INT32_MAX;
		z = pl_camera_depth(&fr->cam, (pl_q16)wq);
		b[1] = (mu[1] << 30) / d;
		b[2] = (mu[2] << 30) / d;
		b[0] = PL_Q30_ONE - b[1] - b[2];
		if (t->mode == PL_SHADE_FLAT) {
			n[0] = t->fn[0];
			n[1] = t->fn[1];
			n[2] = t->fn[2];
			ps_frag_face(ps, t->id, t->mat, (int32_t)px, z, n, t->flat);
			continue;
		}
		{
			int32_t v[3];
			for (k = 0; k < 3; k++)
				v[k] = pl_sat32(pl_asr64(b[0] * t->a[0][A_N + k] + b[1] * t->a[1][A_N + k] +
				                         b[2] * t->a[2][A_N + k], 30), 0);
			if (pl_normalize_q30(v[0], v[1], v[2], n)) {
				n[0] = t->fn[0];
				n[1] = t->fn[1];
				n[2] = t->fn[2];
			}
		}
		if (t->mode == PL_SHADE_GOURAUD) {
			for (k = 0; k < 3; k++) {
				int64_t c = pl_asr64(pl_asr64(b[0] * t->a[0][A_RGB + k] + b[1] * t->a[1][A_RGB + k] +
				                              b[2] * t->a[2][A_RGB + k], 30), 15);
				rgb[k] = (pl_c15)(c < 0 ? 0 : c > PL_C_ONE ? PL_C_ONE : c);
			}
			ps_frag_face(ps, t->id, t->mat, (int32_t)px, z, n, rgb);
		} else {
			ps_frag_face(ps, t->id, t->mat, (int32_t)px, z, n, NULL);
		}
	}
	if (!emit && first >= 0 && key) {
		/* w at the middle pixel: from the plane of 1/w through the corners */
		int64_t mx = (first + last) / 2 * 256 + 128 + pl_asr64(ps->xoff, 8), ee[3], l[3], mu[3], d;
		int k;
		for (k = 0; k < 3; k++) {
			int a = (k + 1) % 3, bb = (k + 2) % 3;
			ee[k] = ((int64_t)t->x[bb] - t->x[a]) * (cy - t->y[a]) -
			        ((int64_t)t->y[bb] - t->y[a]) * (mx - t->x[a]);
		}
		l[1] = pl_asr64(ee[1], t->sh) * ((int64_t)1 << 30) / (t->area >> t->sh);
		l[2] = pl_asr64(ee[2], t->sh) * ((int64_t)1 << 30) / (t->area >> t->sh);
		l[0] = PL_Q30_ONE - l[1] - l[2];
		for (k = 0; k < 3; k++)
			mu[k] = (l[k] < 0 ? 0 : l[k]) * t->rw[k] >> 30;
		d = mu[0] + mu[1] + mu[2];
		if (d <= 0)
			d = 1;
		*key = ((int64_t)t->wmin << 30) / d;
		cnt = (int32_t)(last - first + 1);
	}
	return cnt;
}

void ps_row_faces(psurf *ps)
{
	uint16_t h;
	for (h = ps->faces; h;) {
		const struct ps_tri *t = pl_pool_ptr(&ps->pool, h);
		if (!t->transparent && ps->row >= t->r0 && ps->row <= t->r1)
			tri_row(ps, t, 1, NULL);
		h = t->next;
	}
	ps_flush(ps);
}

void ps_collect_faces(psurf *ps, void (*add)(psurf *ps, uint16_t h, int64_t key))
{
	uint16_t h;
	for (h = ps->faces; h;) {
		const struct ps_tri *t = pl_pool_ptr(&ps->pool, h);
		int64_t key = 0;
		if (t->transparent && ps->row >= t->r0 && ps->row <= t->r1 && tri_row(ps, t, 0, &key) > 0)
			add(ps, h, key);
		h = t->next;
	}
}

void ps_draw_face_row(psurf *ps, uint16_t h)
{
	tri_row(ps, pl_pool_ptr(&ps->pool, h), 1, NULL);
	ps_flush(ps);
}

void ps_retire_faces(psurf *ps)
{
	uint16_t *link = &ps->faces;
	int32_t next = (ps->y + ps->ys.step) * ps->naa;
	while (*link) {
		struct ps_tri *t = pl_pool_ptr(&ps->pool, *link);
		if (t->r1 < next) {
			uint16_t h = *link;
			*link = t->next;
			pl_pool_free(&ps->pool, h, sizeof(struct ps_tri));
		} else {
			link = &t->next;
		}
	}
}

int ps_faces_init(psurf *ps)
{
	pl_frame *fr = ps->fr;
	const pl_scene *s = fr->scene;
	uint32_t k;
	int err;
	ps->corner = NULL;
	for (k = 0; k < s->nobj; k++)
		if (s->obj[k].mesh && !s->obj[k].mesh->nrm && fr->shade_mesh != PL_SHADE_FLAT)
			break;
	if (k == s->nobj)
		return 0;
	ps->corner = pl_arena_array(fr->arena, s->nobj, sizeof(pl_nvec3 *));
	if (!ps->corner)
		return PL_ERR_NOMEM;
	for (k = 0; k < s->nobj; k++) {
		const pl_mesh *m = s->obj[k].mesh;
		ps->corner[k] = NULL;
		if (m && !m->nrm && fr->shade_mesh != PL_SHADE_FLAT &&
		    (err = pl_mesh_corner_normals(m, fr->opts->crease_cos, fr->arena, &ps->corner[k])))
			return err;
	}
	return 0;
}

size_t ps_faces_bytes(const pl_frame *fr)
{
	const pl_scene *s = fr->scene;
	size_t n = 0, nf = 0;
	uint32_t k;
	for (k = 0; k < s->nobj; k++) {
		const pl_mesh *m = s->obj[k].mesh;
		size_t nc;
		if (!m)
			continue;
		nc = m->face_start[m->nface];
		nf += nc;
		if (!m->nrm && fr->shade_mesh != PL_SHADE_FLAT)
			n += nc * sizeof(pl_nvec3) * 2 + m->nface * sizeof(pl_nvec3) +
			     ((size_t)m->npos + 1) * sizeof(uint32_t) + nc * sizeof(uint32_t) + 4 * PL_ARENA_ALIGN;
	}
	if (n)
		n += (size_t)s->nobj * sizeof(pl_nvec3 *) + PL_ARENA_ALIGN;
	/* every face active at once, fanned (up to 6 more corners from the clip) */
	n += (nf + 6 * (size_t)pl_scene_prims(s)) * ((sizeof(struct ps_tri) + 15) & ~(size_t)15);
	return n;
}

#else /* !PL_WITH_PATCH_METHOD_MESHES: patch-only scenes */

int ps_faces_init(psurf *ps)
{
	uint32_t k;
	ps->corner = NULL;
	for (k = 0; k < ps->fr->scene->nobj; k++)
		if (ps->fr->scene->obj[k].mesh)
			return PL_ERR_UNSUPPORTED;
	return 0;
}

/* never reached: ps_faces_init() refused every scene with a mesh */
int ps_enter_face(psurf *ps, const pl_object *o, uint32_t f)
{
	(void)ps, (void)o, (void)f;
	return PL_ERR_UNSUPPORTED;
}

int ps_face_rows(const psurf *ps, const pl_object *o, uint32_t f, int32_t *y0, int32_t *y1)
{
	(void)ps, (void)o, (void)f, (void)y0, (void)y1;
	return PL_ERR_UNSUPPORTED;
}

void ps_row_faces(psurf *ps) { (void)ps; }
void ps_retire_faces(psurf *ps) { (void)ps; }
void ps_collect_faces(psurf *ps, void (*add)(psurf *ps, uint16_t h, int64_t key)) { (void)ps, (void)add; }
void ps_draw_face_row(psurf *ps, uint16_t h) { (void)ps, (void)h; }
size_t ps_faces_bytes(const pl_frame *fr) { (void)fr; return 0; }

#endif
