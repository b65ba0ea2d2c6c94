/* Wavefront .obj and .mtl, the subset file.h lists. One OBJ file becomes one mesh
** object; its materials are appended to the scene's list and looked up by name
** among the materials this file's mtllib lines loaded (the latest wins). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "file_impl.h"

static int quote_len(const char *s, const char *e)
{
	return e - s > 40 ? 40 : (int)(e - s);
}

static int tok_is(const char *ts, const char *te, const char *word)
{
	size_t n = strlen(word);
	return (size_t)(te - ts) == n && memcmp(ts, word, n) == 0;
}

/* [s, e) without leading and trailing blanks. */
static void trim(const char **s, const char **e)
{
	while (*s < *e && (**s == ' ' || **s == '\t' || **s == '\r'))
		(*s)++;
	while (*e > *s && ((*e)[-1] == ' ' || (*e)[-1] == '\t' || (*e)[-1] == '\r'))
		(*e)--;
}

static char *dup_range(const char *s, const char *e)
{
	size_t n = (size_t)(e - s);
	char *d = malloc(n + 1);
	if (d) {
		memcpy(d, s, n);
		d[n] = '\0';
	}
	return d;
}

/* Reports unknown statements once per keyword and file. */
typedef struct seen {
	char kw[16][12];
	unsigned n;
} seen;

static int unknown(pl_file_scene *fs, pl_text *t, seen *sn, const char *ts, const char *te)
{
	unsigned i;
	size_t len = (size_t)(te - ts);
	if (len < sizeof sn->kw[0]) {
		for (i = 0; i < sn->n; i++)
			if (strlen(sn->kw[i]) == len && memcmp(sn->kw[i], ts, len) == 0)
				return 0;
		if (sn->n < 16) {
			memcpy(sn->kw[sn->n], ts, len);
			sn->kw[sn->n][len] = '\0';
			sn->n++;
		}
	}
	return pl_file_warn(fs, t->msg, PL_ERR_PARSE, "%s:%lu: unsupported statement '%.*s' ignored",
	                    t->name, t->line, quote_len(ts, te), ts);
}

/* --- .mtl --- */

/* Values for one material while it is being read, in double. */
typedef struct dmat {
	double r[3], ks, n, transmit, ior;
} dmat;

static int mat_flush(pl_file_scene *fs, pl_text *t, const dmat *d)
{
	struct pl_file_impl *im = fs->impl;
	pl_material *m = &im->mat[im->nmat - 1];
	if (pl_file_material(m, d->r[0], d->r[1], d->r[2], d->ks, d->n, d->transmit))
		return pl_text_fail(t, PL_ERR_RANGE, "bad material values");
	m->ior = (pl_q16)lround((d->ior < 1.0 ? 1.0 : d->ior > 16.0 ? 16.0 : d->ior) * 65536.0);
	return 0;
}

static int mat_new(pl_file_scene *fs, pl_text *t, const char *s, const char *e)
{
	struct pl_file_impl *im = fs->impl;
	char *name;
	if (im->nmat >= 65535)
		return pl_text_fail(t, PL_ERR_RANGE, "too many materials (at most 65535 in a scene)");
	if (pl_file_grow((void **)&im->mat, &im->capmat, im->nmat + 1, sizeof *im->mat) ||
	    pl_file_grow((void **)&im->matname, &im->capname, im->nmat + 1, sizeof *im->matname))
		return pl_text_fail(t, PL_ERR_NOMEM, "out of memory");
	name = dup_range(s, e);
	if (!name)
		return pl_text_fail(t, PL_ERR_NOMEM, "out of memory");
	im->matname[im->nmat] = name;
	pl_file_material(&im->mat[im->nmat], 0.8, 0.8, 0.8, 0.3, 20, 0);
	im->nmat++;
	return 0;
}

/* Reads up to `max` numbers after the keyword into v; *got gets their count. */
static int numbers(pl_text *t, const char **p, const char *e, const char *what,
                   double *v, unsigned min, unsigned max, unsigned *got)
{
	const char *ts, *te;
	unsigned n = 0;
	int err;
	while (pl_text_token(p, e, &ts, &te)) {
		if (n == max)
			return pl_text_fail(t, PL_ERR_PARSE, "%s: more than %u numbers", what, max);
		err = pl_text_double(t, ts, te, what, &v[n]);
		if (err)
			return err;
		n++;
	}
	if (n < min)
		return pl_text_fail(t, PL_ERR_PARSE, "%s: expected %s%u number%s, got %u", what,
		                    min == max ? "" : "at least ", min, min == 1 ? "" : "s", n);
	*got = n;
	return 0;
}

static int parse_mtl(pl_file_scene *fs, pl_text *t)
{
	const char *s, *e, *p, *ts, *te;
	dmat d;
	int have = 0, err;
	unsigned got = 0;
	double v[3];
	memset(&d, 0, sizeof d);
	while (pl_text_line(t, &s, &e)) {
		p = s;
		if (!pl_text_token(&p, e, &ts, &te) || *ts == '#')
			continue;
		if (tok_is(ts, te, "newmtl")) {
			const char *ns = p, *ne = e;
			trim(&ns, &ne);
			if (ns == ne)
				return pl_text_fail(t, PL_ERR_PARSE, "newmtl without a name");
			if (have && (err = mat_flush(fs, t, &d)) != 0)
				return err;
			if ((err = mat_new(fs, t, ns, ne)) != 0)
				return err;
			d.r[0] = d.r[1] = d.r[2] = 0.8;
			d.ks = 0.3;
			d.n = 20;
			d.transmit = 0;
			d.ior = 1;
			have = 1;
			continue;
		}
		if (tok_is(ts, te, "Kd") || tok_is(ts, te, "Ks") || tok_is(ts, te, "Ns") ||
		    tok_is(ts, te, "d") || tok_is(ts, te, "Tr") || tok_is(ts, te, "Ni")) {
			char kw = *ts, kw2 = ts[1];
			const char *q = p, *qs, *qe;
			if (!have) {
				err = pl_file_warn(fs, t->msg, PL_ERR_PARSE, "%s:%lu: '%.*s' before any newmtl ignored",
				                   t->name, t->line, quote_len(ts, te), ts);
				if (err)
					return err;
				continue;
			}
			/* "Kd spectral file" / "Kd xyz x y z" and "d -halo v" */
			if (pl_text_token(&q, e, &qs, &qe) && (tok_is(qs, qe, "spectral") || tok_is(qs, qe, "xyz"))) {
				err = pl_file_warn(fs, t->msg, PL_ERR_PARSE, "%s:%lu: '%.*s %.*s' colours are not supported (ignored)",
				                   t->name, t->line, quote_len(ts, te), ts, quote_len(qs, qe), qs);
				if (err)
					return err;
				continue;
			}
			q = p;
			if (kw == 'd' && pl_text_token(&q, e, &qs, &qe) && tok_is(qs, qe, "-halo"))
				p = q;
			if (kw == 'K') {
				err = numbers(t, &p, e, kw2 == 'd' ? "Kd" : "Ks", v, 1, 3, &got);
				if (err)
					return err;
				if (got == 2)
					return pl_text_fail(t, PL_ERR_PARSE, "%s: expected 1 or 3 numbers, got 2",
					                    kw2 == 'd' ? "Kd" : "Ks");
				if (got == 1)
					v[1] = v[2] = v[0];
				if (kw2 == 'd') {
					d.r[0] = v[0]; d.r[1] = v[1]; d.r[2] = v[2];
				} else {
					/* The core's ks is one number: the largest channel keeps the
					** highlight of a coloured specular as strong as it was. */
					d.ks = fmax(v[0], fmax(v[1], v[2]));
				}
			} else {
				const char *what = kw == 'N' ? (kw2 == 's' ? "Ns" : "Ni") : kw == 'd' ? "d" : "Tr";
				err = numbers(t, &p, e, what, v, 1, 1, &got);
				if (err)
					return err;
				if (kw == 'N' && kw2 == 's')
					d.n = v[0];
				else if (kw == 'N')
					d.ior = v[0];
				else if (kw == 'd')
					d.transmit = 1.0 - v[0];
				else
					d.transmit = v[0];   /* Tr = 1 - d */
			}
			continue;
		}
		/* Ka, Ke, illum, map_*, bump, refl ... have no counterpart: ignored. */
	}
	if (have)
		return mat_flush(fs, t, &d);
	return 0;
}

/* mtllib FILE...: paths relative to the OBJ file's directory. */
static int load_mtllib(pl_file_scene *fs, pl_text *t, const char *ts, const char *te)
{
	const char *slash = strrchr(t->name, '/');
	size_t dir = slash ? (size_t)(slash - t->name) + 1 : 0, n = (size_t)(te - ts);
	char *path, *buf;
	size_t len;
	pl_text mt;
	pl_file_msg sub;
	int err;
	if (*ts == '/')
		dir = 0;
	path = malloc(dir + n + 1);
	if (!path)
		return pl_text_fail(t, PL_ERR_NOMEM, "out of memory");
	memcpy(path, t->name, dir);
	memcpy(path + dir, ts, n);
	path[dir + n] = '\0';
	err = pl_file_slurp(path, &buf, &len, &sub);
	if (err == PL_ERR_IO) {
		err = pl_file_warn(fs, t->msg, PL_ERR_IO,
		                   "%s:%lu: material library %s (its materials are unknown)",
		                   t->name, t->line, sub.text);
		free(path);
		return err;
	}
	if (err) {
		if (t->msg)
			*t->msg = sub;
		free(path);
		return err;
	}
	pl_text_init(&mt, path, buf, len, t->msg);
	err = parse_mtl(fs, &mt);
	free(buf);
	free(path);
	return err;
}

/* One corner "v", "v/vt", "v//vn" or "v/vt/vn": 0-based indices, *vn = -1 when
** absent. Indices count from 1; negative ones from the end of the list so far. */
static int resolve(pl_text *t, const char *ts, const char *te, long x, size_t count,
                   const char *what, uint32_t *out)
{
	if (x == 0)
		return pl_text_fail(t, PL_ERR_PARSE, "%s index 0 in '%.*s' (indices start at 1)", what,
		                    quote_len(ts, te), ts);
	if (x > 0 && (size_t)x <= count) {
		*out = (uint32_t)(x - 1);
		return 0;
	}
	if (x < 0 && (size_t)(-x) <= count) {
		*out = (uint32_t)(count - (size_t)(-x));
		return 0;
	}
	return pl_text_fail(t, PL_ERR_PARSE, "%s index %ld in '%.*s' out of range (%zu %s%s so far)",
	                    what, x, quote_len(ts, te), ts, count, what, count == 1 ? "" : "s");
}

static int corner(pl_text *t, const pl_fobj *o, const char *ts, const char *te,
                  uint32_t *v, int32_t *vn)
{
	const char *a = ts, *b, *c = NULL;
	long x;
	uint32_t u;
	int err;
	b = memchr(a, '/', (size_t)(te - a));
	if (b) {
		c = memchr(b + 1, '/', (size_t)(te - b - 1));
		if (c && memchr(c + 1, '/', (size_t)(te - c - 1)))
			goto bad;
	}
	if (pl_text_int(a, b ? b : te, &x))
		goto bad;
	if ((err = resolve(t, ts, te, x, o->nv, "vertex", v)) != 0)
		return err;
	*vn = -1;
	if (!b)
		return 0;
	/* vt: present unless "v//vn"; required in "v/vt" */
	if ((c ? c : te) > b + 1) {
		if (pl_text_int(b + 1, c ? c : te, &x))
			goto bad;
		if ((err = resolve(t, ts, te, x, o->nvt, "texture coordinate", &u)) != 0)
			return err;
	} else if (!c) {
		goto bad;
	}
	if (c) {
		if (pl_text_int(c + 1, te, &x))
			goto bad;
		if ((err = resolve(t, ts, te, x, o->nvn, "normal", &u)) != 0)
			return err;
		*vn = (int32_t)u;
	}
	return 0;
bad:
	return pl_text_fail(t, PL_ERR_PARSE, "bad face corner '%.*s' (expected v, v/vt, v//vn or v/vt/vn)",
	                    quote_len(ts, te), ts);
}

static int face(pl_file_scene *fs, pl_text *t, pl_fobj *o, const char *p, const char *e,
                uint16_t mat)
{
	struct pl_file_impl *im = fs->impl;
	const char *ts, *te;
	size_t first = o->ncorner, n = 0;
	int err;
	if ((size_t)im->nprims + o->nface >= PL_MAX_PRIMS)
		return pl_text_fail(t, PL_ERR_RANGE, "too many primitives (at most %d in a scene)", PL_MAX_PRIMS);
	while (pl_text_token(&p, e, &ts, &te)) {
		uint32_t v;
		int32_t vn;
		if ((err = corner(t, o, ts, te, &v, &vn)) != 0)
			return err;
		if (pl_file_grow((void **)&o->cv, &o->capcv, first + n + 1, sizeof *o->cv) ||
		    pl_file_grow((void **)&o->cn, &o->capcn, first + n + 1, sizeof *o->cn))
			return pl_text_fail(t, PL_ERR_NOMEM, "out of memory");
		o->cv[first + n] = v;
		o->cn[first + n] = vn;
		if (vn >= 0)
			o->any_normal = 1;
		n++;
		if (first + n > 0xFFFFFFF0u)
			return pl_text_fail(t, PL_ERR_RANGE, "too many face corners");
	}
	if (n < 3)
		return pl_text_fail(t, PL_ERR_PARSE, "face with %zu corner%s (at least 3 needed)", n,
		                    n == 1 ? "" : "s");
	if (n > PL_FILE_MAX_CORNERS)
		return pl_text_fail(t, PL_ERR_UNSUPPORTED,
		                    "face with %zu corners (this build draws at most %d: PL_MAX_POLY_VERTS - 6)",
		                    n, PL_FILE_MAX_CORNERS);
	if (pl_file_grow((void **)&o->fstart, &o->capfs, o->nface + 2, sizeof *o->fstart) ||
	    pl_file_grow((void **)&o->fmat, &o->capfm, o->nface + 1, sizeof *o->fmat))
		return pl_text_fail(t, PL_ERR_NOMEM, "out of memory");
	o->fstart[o->nface] = (uint32_t)first;
	o->fmat[o->nface] = mat;
	o->nface++;
	o->fstart[o->nface] = (uint32_t)(first + n);
	o->ncorner = first + n;
	return 0;
}

static int vec(pl_text *t, const char *p, const char *e, const char *what, int coord,
               unsigned min, unsigned max, double *out)
{
	static const char *const axis[3] = { "x", "y", "z" };
	const char *ts, *te;
	unsigned n = 0;
	char name[32];
	int err;
	double x;
	while (pl_text_token(&p, e, &ts, &te)) {
		if (n == max)
			return pl_text_fail(t, PL_ERR_PARSE, "%s: more than %u numbers", what, max);
		snprintf(name, sizeof name, "%s %s", what, n < 3 ? axis[n] : "value");
		err = coord && n < 3 ? pl_text_coord(t, ts, te, name, &x) : pl_text_double(t, ts, te, name, &x);
		if (err)
			return err;
		if (n < 3)
			out[n] = x;
		n++;
	}
	if (n < min)
		return pl_text_fail(t, PL_ERR_PARSE, "%s: expected %u numbers, got %u", what, min, n);
	return 0;
}

int pl_file_parse_obj(pl_file_scene *fs, pl_text *t)
{
	struct pl_file_impl *im = fs->impl;
	const char *s, *e, *p, *ts, *te;
	size_t mat_first = im->nmat;   /* this file's materials start here */
	uint16_t cur = 0;
	pl_fobj *o;
	seen sn;
	int err;
	double v[3];

	sn.n = 0;
	o = pl_file_new_obj(fs, t->name, 1);
	if (!o)
		return pl_text_fail(t, PL_ERR_NOMEM, "out of memory");
	while (pl_text_line(t, &s, &e)) {
		p = s;
		if (!pl_text_token(&p, e, &ts, &te) || *ts == '#')
			continue;
		if (tok_is(ts, te, "v")) {
			if ((err = vec(t, p, e, "vertex", 1, 3, 7, v)) != 0)
				return err;
			if (o->nv >= 0x7FFFFFFF)
				return pl_text_fail(t, PL_ERR_RANGE, "too many vertices");
			if (pl_file_grow((void **)&o->v, &o->capv, o->nv + 1, sizeof *o->v))
				return pl_text_fail(t, PL_ERR_NOMEM, "out of memory");
			memcpy(o->v[o->nv++], v, sizeof v);
		} else if (tok_is(ts, te, "vn")) {
			if ((err = vec(t, p, e, "normal", 0, 3, 3, v)) != 0)
				return err;
			if (o->nvn >= 0x7FFFFFFF)
				return pl_text_fail(t, PL_ERR_RANGE, "too many normals");
			if (pl_file_grow((void **)&o->vn, &o->capvn, o->nvn + 1, sizeof *o->vn))
				return pl_text_fail(t, PL_ERR_NOMEM, "out of memory");
			memcpy(o->vn[o->nvn++], v, sizeof v);
		} else if (tok_is(ts, te, "vt")) {
			if ((err = vec(t, p, e, "texture coordinate", 0, 1, 3, v)) != 0)
				return err;
			o->nvt++;
		} else if (tok_is(ts, te, "f")) {
			if ((err = face(fs, t, o, p, e, cur)) != 0)
				return err;
		} else if (tok_is(ts, te, "mtllib")) {
			const char *ms, *me;
			int any = 0;
			while (pl_text_token(&p, e, &ms, &me)) {
				any = 1;
				if ((err = load_mtllib(fs, t, ms, me)) != 0)
					return err;
			}
			if (!any)
				return pl_text_fail(t, PL_ERR_PARSE, "mtllib without a file name");
		} else if (tok_is(ts, te, "usemtl")) {
			const char *ns = p, *ne = e;
			size_t i, len;
			trim(&ns, &ne);
			len = (size_t)(ne - ns);
			if (len == 0)
				return pl_text_fail(t, PL_ERR_PARSE, "usemtl without a name");
			for (i = im->nmat; i > mat_first; i--) {
				const char *nm = im->matname[i - 1];
				if (strlen(nm) == len && memcmp(nm, ns, len) == 0)
					break;
			}
			if (i > mat_first) {
				cur = (uint16_t)(i - 1);
			} else {
				cur = 0;
				err = pl_file_warn(fs, t->msg, PL_ERR_PARSE,
				                   "%s:%lu: unknown material '%.*s' (the default material is used)",
				                   t->name, t->line, quote_len(ns, ne), ns);
				if (err)
					return err;
			}
		} else if (tok_is(ts, te, "o") || tok_is(ts, te, "g") || tok_is(ts, te, "s") ||
		           tok_is(ts, te, "vp")) {
			/* object and group names, smoothing groups: no effect here */
		} else {
			if ((err = unknown(fs, t, &sn, ts, te)) != 0)
				return err;
		}
	}
	im->nprims += (uint32_t)o->nface;
	return 0;
}
