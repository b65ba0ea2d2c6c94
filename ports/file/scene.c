/* The scene a loader builds: files parsed into world-space doubles, then moved to
** working space (scene.h) and handed to the core as a pl_scene. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "file_impl.h"

/* The change of basis of eq. C.7: Bezier = A * Coons * A^T per coordinate. */
static const double coons_a[4][4] = {
	{ 1, 0, 0, 0 },
	{ 1, 0, 1.0 / 3, 0 },
	{ 0, 1, 0, -1.0 / 3 },
	{ 0, 1, 0, 0 }
};

void pl_file_coons_to_bezier(const double p[4][4][3], double b[4][4][3])
{
	int i, j, k, l, c;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			for (c = 0; c < 3; c++) {
				double s = 0;
				for (k = 0; k < 4; k++)
					for (l = 0; l < 4; l++)
						s += coons_a[i][k] * p[k][l][c] * coons_a[j][l];
				b[i][j][c] = s;
			}
}

void pl_file_scene_init(pl_file_scene *fs)
{
	memset(fs, 0, sizeof *fs);
	fs->scale = 1;
}

static int ensure_impl(pl_file_scene *fs)
{
	struct pl_file_impl *im = fs->impl;
	if (im)
		return 0;
	im = calloc(1, sizeof *im);
	if (!im)
		return PL_ERR_NOMEM;
	fs->impl = im;
	if (pl_file_grow((void **)&im->mat, &im->capmat, 1, sizeof *im->mat) ||
	    pl_file_grow((void **)&im->matname, &im->capname, 1, sizeof *im->matname))
		return PL_ERR_NOMEM;
	pl_file_material(&im->mat[0], 0.8, 0.8, 0.8, 0.3, 20, 0);
	im->matname[0] = NULL;
	im->nmat = 1;
	return 0;
}

pl_fobj *pl_file_new_obj(pl_file_scene *fs, const char *name, int is_mesh)
{
	struct pl_file_impl *im = fs->impl;
	pl_fobj *o;
	size_t n = strlen(name);
	if (pl_file_grow((void **)&im->obj, &im->capobj, im->nobj + 1, sizeof *im->obj))
		return NULL;
	o = &im->obj[im->nobj];
	memset(o, 0, sizeof *o);
	o->name = malloc(n + 1);
	if (!o->name)
		return NULL;
	memcpy(o->name, name, n + 1);
	o->is_mesh = is_mesh;
	im->nobj++;
	return o;
}

int pl_file_warn(pl_file_scene *fs, pl_file_msg *msg, int err, const char *fmt, ...)
{
	pl_file_msg w;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(w.text, sizeof w.text, fmt, ap);
	va_end(ap);
	if (fs->strict) {
		if (msg)
			*msg = w;
		return err;
	}
	if (fs->nwarn++ == 0)
		fs->warn = w;
	if (fs->on_warn)
		fs->on_warn(fs->warn_ctx, w.text);
	return 0;
}

static pl_file_kind kind_of(const char *name)
{
	const char *dot = strrchr(name, '.'), *slash = strrchr(name, '/');
	char ext[4];
	int i;
	if (!dot || (slash && dot < slash) || strlen(dot) != 4)
		return PL_FILE_AUTO;
	for (i = 0; i < 3; i++) {
		char c = dot[1 + i];
		ext[i] = (char)(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
	}
	ext[3] = '\0';
	if (strcmp(ext, "bpt") == 0)
		return PL_FILE_BPT;
	if (strcmp(ext, "cpt") == 0)
		return PL_FILE_CPT;
	if (strcmp(ext, "obj") == 0)
		return PL_FILE_OBJ;
	return PL_FILE_AUTO;
}

/* Parses buf (NUL-terminated, len bytes) as `kind`. */
static int parse(pl_file_scene *fs, const char *name, const char *buf, size_t len,
                 pl_file_kind kind, pl_file_msg *msg)
{
	pl_text t;
	pl_text_init(&t, name, buf, len, msg);
	if (kind == PL_FILE_OBJ)
		return pl_file_parse_obj(fs, &t);
	return pl_file_parse_patches(fs, &t, kind == PL_FILE_CPT);
}

static int check_add(pl_file_scene *fs, const char *name, pl_file_kind *kind, pl_file_msg *msg)
{
	if (!name)
		return pl_file_fail(msg, PL_ERR_ARG, "no file name");
	if (ensure_impl(fs))
		return pl_file_fail(msg, PL_ERR_NOMEM, "%s: out of memory", name);
	if (fs->impl->wpatch || fs->scene.obj)
		return pl_file_fail(msg, PL_ERR_ARG, "%s: the scene is already finished", name);
	if (*kind == PL_FILE_AUTO)
		*kind = kind_of(name);
	if (*kind != PL_FILE_BPT && *kind != PL_FILE_CPT && *kind != PL_FILE_OBJ)
		return pl_file_fail(msg, PL_ERR_UNSUPPORTED,
		                    "%s: unknown scene format (expected a .bpt, .cpt or .obj file)", name);
	return 0;
}

int pl_file_scene_add(pl_file_scene *fs, const char *path, pl_file_msg *msg)
{
	pl_file_kind kind = PL_FILE_AUTO;
	char *buf;
	size_t len;
	int err = check_add(fs, path, &kind, msg);
	if (err)
		return err;
	err = pl_file_slurp(path, &buf, &len, msg);
	if (err)
		return err;
	err = parse(fs, path, buf, len, kind, msg);
	free(buf);
	return err;
}

int pl_file_scene_add_text(pl_file_scene *fs, const char *name, const char *text,
                           size_t len, pl_file_kind kind, pl_file_msg *msg)
{
	char *buf;
	int err = check_add(fs, name, &kind, msg);
	if (err)
		return err;
	if (!text && len)
		return pl_file_fail(msg, PL_ERR_ARG, "%s: no text", name);
	err = pl_file_copy_text(name, text ? text : "", len, &buf, msg);
	if (err)
		return err;
	err = parse(fs, name, buf, len, kind, msg);
	free(buf);
	return err;
}

/* --- working space --- */

static void box_add(double lo[3], double hi[3], const double p[3])
{
	int c;
	for (c = 0; c < 3; c++) {
		if (p[c] < lo[c])
			lo[c] = p[c];
		if (p[c] > hi[c])
			hi[c] = p[c];
	}
}

/* A value already inside the working range (|w| <= ~PL_WORKING_RADIUS * 36 for
** twists) to Q16.16, rounded to nearest. */
static pl_q16 to_q16(double w)
{
	return (pl_q16)lround(w * 65536.0);
}

static pl_vec3 work_point(const pl_file_scene *fs, const double p[3])
{
	pl_vec3 v;
	v.x = to_q16((p[0] - fs->centre[0]) * fs->scale);
	v.y = to_q16((p[1] - fs->centre[1]) * fs->scale);
	v.z = to_q16((p[2] - fs->centre[2]) * fs->scale);
	return v;
}

static pl_vec3 work_vector(const pl_file_scene *fs, const double p[3])
{
	pl_vec3 v;
	v.x = to_q16(p[0] * fs->scale);
	v.y = to_q16(p[1] * fs->scale);
	v.z = to_q16(p[2] * fs->scale);
	return v;
}

/* d / |d| in double; returns 0 for the zero vector (d untouched). */
static int unit(double d[3])
{
	double m = fmax(fabs(d[0]), fmax(fabs(d[1]), fabs(d[2]))), l;
	if (!(m > 0))
		return 0;
	l = sqrt((d[0] / m) * (d[0] / m) + (d[1] / m) * (d[1] / m) + (d[2] / m) * (d[2] / m)) * m;
	d[0] /= l;
	d[1] /= l;
	d[2] /= l;
	return 1;
}

static pl_q30 to_q30(double u)
{
	double x = u * 1073741824.0;
	if (x > 1073741824.0)
		x = 1073741824.0;
	if (x < -1073741824.0)
		x = -1073741824.0;
	return (pl_q30)lround(x);
}

static int build_patches(pl_file_scene *fs, pl_fobj *o, pl_patchset *ps, pl_file_dpatch *wp)
{
	size_t k;
	int i, j;
	o->out_patch = malloc((o->npt ? o->npt : 1) * sizeof *o->out_patch);
	if (!o->out_patch)
		return PL_ERR_NOMEM;
	for (k = 0; k < o->npt; k++) {
		if (o->coons) {
			pl_coons c;
			/* Corner points (rows and columns 0-1) move with the scene;
			** tangents and twists are differences: scaled only. */
			for (i = 0; i < 4; i++)
				for (j = 0; j < 4; j++)
					c.p[i][j] = i < 2 && j < 2 ? work_point(fs, o->pt[k][i][j])
					                           : work_vector(fs, o->pt[k][i][j]);
			pl_patch_from_coons(&c, &o->out_patch[k]);
			pl_file_coons_to_bezier((const double (*)[4][3])o->pt[k], wp[k].b);
		} else {
			for (i = 0; i < 4; i++)
				for (j = 0; j < 4; j++)
					o->out_patch[k].b[i][j] = work_point(fs, o->pt[k][i][j]);
			memcpy(wp[k].b, o->pt[k], sizeof wp[k].b);
		}
	}
	ps->patch = o->out_patch;
	ps->n = (uint32_t)o->npt;
	ps->patch_mat = NULL;
	ps->mat = 0;
	return 0;
}

static int build_mesh(pl_file_scene *fs, pl_fobj *o, pl_mesh *m)
{
	uint32_t *map, nused = 0, nn = 0, extra = 0;
	size_t i, f;
	int any_mat = 0;
	map = malloc((o->nv ? o->nv : 1) * sizeof *map);
	if (!map)
		return PL_ERR_NOMEM;
	for (i = 0; i < o->nv; i++)
		map[i] = UINT32_MAX;
	o->out_vidx = malloc((o->ncorner ? o->ncorner : 1) * sizeof *o->out_vidx);
	o->out_fstart = malloc((o->nface + 1) * sizeof *o->out_fstart);
	if (!o->out_vidx || !o->out_fstart) {
		free(map);
		return PL_ERR_NOMEM;
	}
	/* Only the vertices faces use, in order of first use. */
	for (i = 0; i < o->ncorner; i++) {
		uint32_t v = o->cv[i];
		if (map[v] == UINT32_MAX)
			map[v] = nused++;
		o->out_vidx[i] = map[v];
	}
	o->out_pos = malloc((nused ? nused : 1) * sizeof *o->out_pos);
	if (!o->out_pos) {
		free(map);
		return PL_ERR_NOMEM;
	}
	for (i = 0; i < o->nv; i++)
		if (map[i] != UINT32_MAX)
			o->out_pos[map[i]] = work_point(fs, o->v[i]);
	free(map);
	for (f = 0; f <= o->nface; f++)
		o->out_fstart[f] = o->fstart ? o->fstart[f] : 0;
	m->pos = o->out_pos;
	m->npos = nused;
	m->face_start = o->out_fstart;
	m->vidx = o->out_vidx;
	m->nface = (uint32_t)o->nface;
	m->mat = 0;
	m->nrm = NULL;
	m->nnrm = 0;
	m->nidx = NULL;
	for (f = 0; f < o->nface; f++)
		any_mat |= o->fmat[f] != 0;
	m->face_mat = any_mat ? o->fmat : NULL;
	if (!o->any_normal)
		return 0;

	/* Corners without a usable normal get their face's normal. */
	for (f = 0; f < o->nface; f++)
		for (i = o->fstart[f]; i < o->fstart[f + 1]; i++) {
			int32_t n = o->cn[i];
			if (n < 0 || (o->vn[n][0] == 0 && o->vn[n][1] == 0 && o->vn[n][2] == 0)) {
				extra++;
				break;
			}
		}
	o->out_nrm = malloc((o->nvn + extra) * sizeof *o->out_nrm);
	o->out_nidx = malloc((o->ncorner ? o->ncorner : 1) * sizeof *o->out_nidx);
	if (!o->out_nrm || !o->out_nidx)
		return PL_ERR_NOMEM;
	for (i = 0; i < o->nvn; i++) {
		double d[3];
		memcpy(d, o->vn[i], sizeof d);
		if (!unit(d))
			d[0] = d[1] = 0, d[2] = 1;   /* never used: such corners take the face normal */
		o->out_nrm[i].x = to_q30(d[0]);
		o->out_nrm[i].y = to_q30(d[1]);
		o->out_nrm[i].z = to_q30(d[2]);
	}
	nn = (uint32_t)o->nvn;
	for (f = 0; f < o->nface; f++) {
		size_t a = o->fstart[f], b = o->fstart[f + 1];
		int32_t face_n = -1;
		for (i = a; i < b; i++) {
			int32_t n = o->cn[i];
			if (n >= 0 && !(o->vn[n][0] == 0 && o->vn[n][1] == 0 && o->vn[n][2] == 0)) {
				o->out_nidx[i] = (uint32_t)n;
				continue;
			}
			if (face_n < 0) {
				/* Newell's method: robust for any planar (or nearly) polygon. */
				double d[3] = { 0, 0, 0 };
				size_t k;
				for (k = a; k < b; k++) {
					const double *p = o->v[o->cv[k]];
					const double *q = o->v[o->cv[k + 1 < b ? k + 1 : a]];
					d[0] += (p[1] - q[1]) * (p[2] + q[2]);
					d[1] += (p[2] - q[2]) * (p[0] + q[0]);
					d[2] += (p[0] - q[0]) * (p[1] + q[1]);
				}
				if (!unit(d))
					d[0] = d[1] = 0, d[2] = 1;
				face_n = (int32_t)nn;
				o->out_nrm[nn].x = to_q30(d[0]);
				o->out_nrm[nn].y = to_q30(d[1]);
				o->out_nrm[nn].z = to_q30(d[2]);
				nn++;
			}
			o->out_nidx[i] = (uint32_t)face_n;
		}
	}
	m->nrm = o->out_nrm;
	m->nnrm = nn;
	m->nidx = o->out_nidx;
	return 0;
}

static void vec_box(pl_vec3 *lo, pl_vec3 *hi, pl_vec3 p)
{
	if (p.x < lo->x) lo->x = p.x;
	if (p.y < lo->y) lo->y = p.y;
	if (p.z < lo->z) lo->z = p.z;
	if (p.x > hi->x) hi->x = p.x;
	if (p.y > hi->y) hi->y = p.y;
	if (p.z > hi->z) hi->z = p.z;
}

/* World bounding box of one object (lo > hi when it has no geometry). */
static void object_box(const pl_fobj *o, double lo[3], double hi[3])
{
	size_t q;
	int i, j;
	if (o->is_mesh) {
		for (q = 0; q < o->ncorner; q++)
			box_add(lo, hi, o->v[o->cv[q]]);
		return;
	}
	for (q = 0; q < o->npt; q++) {
		double b[4][4][3];
		if (o->coons)
			pl_file_coons_to_bezier((const double (*)[4][3])o->pt[q], b);
		else
			memcpy(b, o->pt[q], sizeof b);
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++)
				box_add(lo, hi, b[i][j]);
	}
}

int pl_file_scene_finish(pl_file_scene *fs, pl_file_msg *msg)
{
	struct pl_file_impl *im = fs->impl;
	const char *name;
	double lo[3] = { HUGE_VAL, HUGE_VAL, HUGE_VAL }, hi[3] = { -HUGE_VAL, -HUGE_VAL, -HUGE_VAL };
	double h = 0, maxabs = 0;
	size_t k, npatch = 0, wp = 0;
	double *oext;   /* largest side of each object's box */
	uint32_t id = 0;
	int c, i, j, err;
	pl_vec3 qlo, qhi;

	if (!im || im->nobj == 0)
		return pl_file_fail(msg, PL_ERR_PARSE, "no scene files");
	name = im->obj[0].name;
	if (im->wpatch || fs->scene.obj)
		return pl_file_fail(msg, PL_ERR_ARG, "%s: the scene is already finished", name);
	if (im->nprims == 0)
		return pl_file_fail(msg, PL_ERR_PARSE, "%s%s: no primitives in the scene", name,
		                    im->nobj > 1 ? " ..." : "");

	/* World bounding box: Bezier control hulls and the vertices faces use. */
	oext = malloc(im->nobj * sizeof *oext);
	if (!oext)
		return pl_file_fail(msg, PL_ERR_NOMEM, "%s: out of memory", name);
	for (k = 0; k < im->nobj; k++) {
		double olo[3] = { HUGE_VAL, HUGE_VAL, HUGE_VAL }, ohi[3] = { -HUGE_VAL, -HUGE_VAL, -HUGE_VAL };
		npatch += im->obj[k].is_mesh ? 0 : im->obj[k].npt;
		object_box(&im->obj[k], olo, ohi);
		oext[k] = 0;
		for (c = 0; c < 3; c++)
			if (olo[c] <= ohi[c]) {
				oext[k] = fmax(oext[k], ohi[c] - olo[c]);
				lo[c] = fmin(lo[c], olo[c]);
				hi[c] = fmax(hi[c], ohi[c]);
			}
	}
	for (c = 0; c < 3; c++) {
		fs->world_lo[c] = lo[c];
		fs->world_hi[c] = hi[c];
		fs->centre[c] = lo[c] * 0.5 + hi[c] * 0.5;
		h = fmax(h, hi[c] * 0.5 - lo[c] * 0.5);
		maxabs = fmax(maxabs, fmax(fabs(lo[c]), fabs(hi[c])));
	}
	/* A file whose own geometry is below 2^-16 of the scene's extent keeps fewer
	** than 16 Q16.16 steps (its shape is gone): files in different units, or a
	** stray far point. Primitives below the resolution alone are fine (they
	** become degenerate, which is legal). */
	for (k = 0; k < im->nobj; k++)
		if (oext[k] > 0 && oext[k] * 65536.0 < 2 * h) {
			double e = oext[k];
			free(oext);
			return pl_file_fail(msg, PL_ERR_RANGE,
			                    "%s: its geometry (extent %.6g) is lost in a scene of extent %.6g: at most 65536:1 can be represented (files in different units?)",
			                    im->obj[k].name, e, 2 * h);
		}
	free(oext);
	/* The scale 2^k puts h in (4, 8]: h = m 2^e, m in [1/2, 1), so m 2^3 is in
	** [4, 8) and only m = 1/2 needs one more doubling. Coordinates that are too
	** large for the extent lose the Q16.16 step to the doubles' 53 bits. */
	if (h > 0) {
		int e;
		double m = frexp(h, &e);
		if (maxabs > ldexp(h, 32))
			return pl_file_fail(msg, PL_ERR_RANGE,
			                    "%s: coordinates up to %.6g for an extent of only %.6g: the scene cannot be represented (|coordinate| must be <= 2^32 times the largest half-extent)",
			                    name, maxabs, h);
		fs->scale = ldexp(1.0, (m == 0.5 ? 4 : 3) - e);
	} else {
		fs->scale = 1;   /* a single point: everything lands on the origin */
	}

	im->objects = calloc(im->nobj, sizeof *im->objects);
	im->meshes = calloc(im->nobj, sizeof *im->meshes);
	im->psets = calloc(im->nobj, sizeof *im->psets);
	im->wpatch = calloc(npatch ? npatch : 1, sizeof *im->wpatch);
	if (!im->objects || !im->meshes || !im->psets || !im->wpatch)
		return pl_file_fail(msg, PL_ERR_NOMEM, "%s: out of memory", name);
	qlo = pl_vec3_make(PL_Q16_MAX, PL_Q16_MAX, PL_Q16_MAX);
	qhi = pl_vec3_make(PL_Q16_MIN, PL_Q16_MIN, PL_Q16_MIN);
	for (k = 0; k < im->nobj; k++) {
		pl_fobj *o = &im->obj[k];
		pl_object *ob = &im->objects[k];
		size_t q;
		ob->id_base = id;
		if (o->is_mesh) {
			err = build_mesh(fs, o, &im->meshes[k]);
			ob->mesh = &im->meshes[k];
			for (q = 0; !err && q < im->meshes[k].npos; q++)
				vec_box(&qlo, &qhi, im->meshes[k].pos[q]);
			id += (uint32_t)o->nface;
		} else {
			err = build_patches(fs, o, &im->psets[k], im->wpatch + wp);
			ob->patches = &im->psets[k];
			for (q = 0; !err && q < o->npt; q++)
				for (i = 0; i < 4; i++)
					for (j = 0; j < 4; j++)
						vec_box(&qlo, &qhi, o->out_patch[q].b[i][j]);
			wp += o->npt;
			id += (uint32_t)o->npt;
		}
		if (err)
			return pl_file_fail(msg, err, "%s: out of memory", o->name);
	}
	fs->mat = im->mat;
	fs->nmat = (uint32_t)im->nmat;
	fs->nprims = id;
	fs->wpatch = im->wpatch;
	fs->nwpatch = (uint32_t)npatch;
	fs->scene.obj = im->objects;
	fs->scene.nobj = (uint32_t)im->nobj;
	fs->scene.mat = im->mat;
	fs->scene.nmat = (uint32_t)im->nmat;
	fs->scene.lo = qlo;
	fs->scene.hi = qhi;
	return 0;
}

int pl_file_load(pl_file_scene *fs, const char *const *paths, unsigned npaths, pl_file_msg *msg)
{
	unsigned i;
	int err = 0;
	pl_file_scene_init(fs);
	for (i = 0; i < npaths && !err; i++)
		err = pl_file_scene_add(fs, paths[i], msg);
	if (!err)
		err = pl_file_scene_finish(fs, msg);
	if (err)
		pl_file_scene_free(fs);
	return err;
}

void pl_file_scene_free(pl_file_scene *fs)
{
	struct pl_file_impl *im = fs->impl;
	size_t k;
	if (im) {
		for (k = 0; k < im->nobj; k++) {
			pl_fobj *o = &im->obj[k];
			free(o->name);
			free(o->pt);
			free(o->v);
			free(o->vn);
			free(o->fstart);
			free(o->cv);
			free(o->cn);
			free(o->fmat);
			free(o->out_patch);
			free(o->out_pos);
			free(o->out_nrm);
			free(o->out_fstart);
			free(o->out_vidx);
			free(o->out_nidx);
		}
		for (k = 0; k < im->nmat; k++)
			free(im->matname[k]);
		free(im->obj);
		free(im->mat);
		free(im->matname);
		free(im->objects);
		free(im->meshes);
		free(im->psets);
		free(im->wpatch);
		free(im);
	}
	pl_file_scene_init(fs);
}

/* --- mapping the camera and lights --- */

int pl_file_point_to_working(const pl_file_scene *fs, const double p[3], pl_vec3 *out)
{
	double w[3];
	int c;
	for (c = 0; c < 3; c++) {
		if (!isfinite(p[c]))
			return PL_ERR_RANGE;
		w[c] = (p[c] - fs->centre[c]) * fs->scale;
		if (!(fabs(w[c]) <= PL_FILE_MAX_WORKING))
			return PL_ERR_RANGE;
	}
	out->x = to_q16(w[0]);
	out->y = to_q16(w[1]);
	out->z = to_q16(w[2]);
	return 0;
}

int pl_file_dir_to_working(const pl_file_scene *fs, const double d[3], pl_vec3 *out)
{
	double u[3];
	(void)fs;   /* a uniform scale and a translation leave directions alone */
	if (!isfinite(d[0]) || !isfinite(d[1]) || !isfinite(d[2]))
		return PL_ERR_RANGE;
	memcpy(u, d, sizeof u);
	if (!unit(u))
		return PL_ERR_ARG;
	out->x = to_q16(u[0]);
	out->y = to_q16(u[1]);
	out->z = to_q16(u[2]);
	return 0;
}

void pl_file_point_to_world(const pl_file_scene *fs, pl_vec3 p, double out[3])
{
	out[0] = fs->centre[0] + p.x / 65536.0 / fs->scale;
	out[1] = fs->centre[1] + p.y / 65536.0 / fs->scale;
	out[2] = fs->centre[2] + p.z / 65536.0 / fs->scale;
}

static double clamp(double v, double lo, double hi)
{
	return v < lo ? lo : v > hi ? hi : v;
}

int pl_file_material(pl_material *m, double r, double g, double b, double ks,
                     double n, double transmit)
{
	if (!isfinite(r) || !isfinite(g) || !isfinite(b) || !isfinite(ks) || !isfinite(n) ||
	    !isfinite(transmit))
		return PL_ERR_RANGE;
	m->r[0] = to_q30(clamp(r, 0, 1));
	m->r[1] = to_q30(clamp(g, 0, 1));
	m->r[2] = to_q30(clamp(b, 0, 1));
	m->ks = to_q30(clamp(ks, 0, 1));
	m->n = (uint16_t)lround(clamp(n, 1, 1024));
	m->transmit = to_q30(clamp(transmit, 0, 1));
	m->reflect = 0;
	m->ior = PL_Q16_ONE;
	return 0;
}
