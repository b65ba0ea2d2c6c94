/* The file port: loaders on good files (the tea set, an OBJ with every face
** syntax, a .mtl, a Coons file), working-space scaling, every file of the bad
** corpus (error code and "FILE:LINE"), the writers' exact bytes. Nothing here
** renders, so these tests stand on the loaders alone. */
#include <dirent.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "pltest.h"
#include "patchline.h"
#include "patchline/file.h"

static char tmpdir[64];

/* tests/data/<name>, or $PL_TEST_DATA/<name>. Each call returns a fresh buffer
** (a small ring, enough for the calls of one statement). */
static const char *data(const char *name)
{
	static char ring[8][1024];
	static unsigned k;
	const char *dir = getenv("PL_TEST_DATA");
	char *b = ring[k++ % 8];
	snprintf(b, sizeof ring[0], "%s/%s", dir && *dir ? dir : "tests/data", name);
	return b;
}

static const char *tmp(const char *name)
{
	static char ring[8][512];
	static unsigned k;
	char *b = ring[k++ % 8];
	snprintf(b, sizeof ring[0], "%s/%s", tmpdir, name);
	return b;
}

static char *slurp(const char *path, size_t *len)
{
	FILE *f = fopen(path, "rb");
	char *b = NULL;
	size_t n = 0, cap = 0, got;
	if (!f)
		return NULL;
	do {
		if (n + 4096 > cap) {
			cap = cap ? 2 * cap : 65536;
			b = realloc(b, cap + 1);
		}
		got = fread(b + n, 1, cap - n, f);
		n += got;
	} while (got);
	fclose(f);
	b[n] = '\0';
	if (len)
		*len = n;
	return b;
}

static int load1(pl_file_scene *fs, const char *path, pl_file_msg *msg)
{
	const char *p[1];
	p[0] = path;
	return pl_file_load(fs, p, 1, msg);
}

static int32_t q16(double w)
{
	return (int32_t)lround(w * 65536.0);
}

static double half_extent(const pl_file_scene *fs)
{
	double h = 0;
	int c;
	for (c = 0; c < 3; c++)
		h = fmax(h, (fs->world_hi[c] - fs->world_lo[c]) / 2);
	return h;
}

/* ---- good files ---- */

static void check_patch_file(const char *name, uint32_t n)
{
	pl_file_scene fs;
	pl_file_msg msg;
	int err = load1(&fs, data(name), &msg);
	uint32_t k;
	int i, j, c, exact = 1, inside = 1;
	double h, lo[3] = { 1e300, 1e300, 1e300 }, hi[3] = { -1e300, -1e300, -1e300 };
	CHECK_MSG(err == 0, "%s: %s", name, msg.text);
	if (err)
		return;
	CHECK_EQ(fs.nprims, n);
	CHECK_EQ(fs.nwpatch, n);
	CHECK_EQ(fs.scene.nobj, 1);
	CHECK(fs.scene.obj[0].mesh == NULL && fs.scene.obj[0].patches != NULL);
	CHECK_EQ(fs.scene.obj[0].patches->n, n);
	CHECK_EQ(fs.scene.obj[0].id_base, 0);
	CHECK_EQ(fs.scene.nmat, 1);
	CHECK_EQ(pl_scene_check(&fs.scene), 0);   /* the core accepts what we built */
	CHECK_EQ(fs.nwarn, 0);
	/* the default material */
	CHECK_EQ(fs.mat[0].r[0], (int32_t)lround(0.8 * 1073741824.0));
	CHECK_EQ(fs.mat[0].ks, (int32_t)lround(0.3 * 1073741824.0));
	CHECK_EQ(fs.mat[0].n, 20);
	CHECK_EQ(fs.mat[0].transmit, 0);
	/* the scale is a power of two with the half-extent in (4, 8] */
	h = half_extent(&fs);
	CHECK(h * fs.scale > 4 && h * fs.scale <= 8);
	CHECK(frexp(fs.scale, &i) == 0.5);
	for (k = 0; k < n; k++)
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++) {
				const double *p = fs.wpatch[k].b[i][j];
				pl_vec3 w = fs.scene.obj[0].patches->patch[k].b[i][j];
				for (c = 0; c < 3; c++) {
					lo[c] = fmin(lo[c], p[c]);
					hi[c] = fmax(hi[c], p[c]);
				}
				exact &= w.x == q16((p[0] - fs.centre[0]) * fs.scale) &&
				         w.y == q16((p[1] - fs.centre[1]) * fs.scale) &&
				         w.z == q16((p[2] - fs.centre[2]) * fs.scale);
				inside &= abs(w.x) <= 8 * 65536 && abs(w.y) <= 8 * 65536 && abs(w.z) <= 8 * 65536;
			}
	CHECK(exact);
	CHECK(inside);
	for (c = 0; c < 3; c++) {
		CHECK(lo[c] == fs.world_lo[c] && hi[c] == fs.world_hi[c]);
		CHECK_NEAR(fs.centre[c], (lo[c] + hi[c]) / 2, 1e-12);
	}
	CHECK(fs.scene.lo.x >= -8 * 65536 && fs.scene.hi.x <= 8 * 65536);
	CHECK(fs.scene.lo.z >= -8 * 65536 && fs.scene.hi.z <= 8 * 65536);
	pl_file_scene_free(&fs);
	pl_file_scene_free(&fs);   /* idempotent */
}

static void test_teaset(void)
{
	pl_file_scene fs;
	pl_file_msg msg;
	check_patch_file("teapot.bpt", 32);
	check_patch_file("teacup.bpt", 26);
	check_patch_file("teaspoon.bpt", 16);
	/* the first teapot control point, file line 3 */
	CHECK(load1(&fs, data("teapot.bpt"), &msg) == 0);
	CHECK(fs.wpatch[0].b[0][0][0] == 1.4 && fs.wpatch[0].b[0][0][1] == 0.0 &&
	      fs.wpatch[0].b[0][0][2] == 2.4);
	CHECK(fs.wpatch[0].b[0][1][1] == -0.784);
	CHECK(fs.wpatch[0].b[1][0][0] == 1.3375);   /* row 1 = line 7: i is the s index */
	pl_file_scene_free(&fs);
}

static void test_multi(void)
{
	const char *p[3];
	pl_file_scene fs;
	pl_file_msg msg;
	int err;
	p[0] = data("teapot.bpt");
	p[1] = data("teacup.bpt");
	p[2] = data("cube.obj");
	err = pl_file_load(&fs, p, 3, &msg);
	CHECK_MSG(err == 0, "%s", msg.text);
	if (err)
		return;
	CHECK_EQ(fs.nprims, 32 + 26 + 7);
	CHECK_EQ(pl_scene_check(&fs.scene), 0);
	CHECK_EQ(pl_scene_prims(&fs.scene), 32 + 26 + 7);
	CHECK_EQ(fs.scene.nobj, 3);
	CHECK_EQ(fs.scene.obj[0].id_base, 0);
	CHECK_EQ(fs.scene.obj[1].id_base, 32);
	CHECK_EQ(fs.scene.obj[2].id_base, 58);
	CHECK(fs.scene.obj[2].mesh && fs.scene.obj[2].mesh->nface == 7);
	CHECK_EQ(fs.nwpatch, 58);
	CHECK_EQ(fs.scene.nmat, 5);
	CHECK(half_extent(&fs) * fs.scale > 4 && half_extent(&fs) * fs.scale <= 8);
	pl_file_scene_free(&fs);
}

static int nvec_is(pl_nvec3 n, double x, double y, double z)
{
	return n.x == (int32_t)lround(x * 1073741824.0) && n.y == (int32_t)lround(y * 1073741824.0) &&
	       n.z == (int32_t)lround(z * 1073741824.0);
}

static int vec_is(pl_vec3 v, double x, double y, double z)
{
	return v.x == q16(x) && v.y == q16(y) && v.z == q16(z);
}

static void test_cube_obj(void)
{
	static const uint16_t mats[7] = { 1, 2, 2, 1, 1, 3, 3 };
	static const int corners[7] = { 4, 4, 4, 4, 4, 3, 3 };
	pl_file_scene fs;
	pl_file_msg msg;
	const pl_mesh *m;
	uint32_t f;
	int err = load1(&fs, data("cube.obj"), &msg);
	CHECK_MSG(err == 0, "%s", msg.text);
	if (err)
		return;
	CHECK_EQ(fs.nwarn, 0);
	CHECK_EQ(pl_scene_check(&fs.scene), 0);
	m = fs.scene.obj[0].mesh;
	CHECK(m != NULL && fs.scene.obj[0].patches == NULL);
	CHECK_EQ(m->nface, 7);
	CHECK_EQ(m->npos, 8);   /* the unused vertex is dropped */
	CHECK(fs.scale == 8.0);
	CHECK(fs.centre[0] == 0 && fs.centre[1] == 0 && fs.centre[2] == 0);
	CHECK(fs.world_hi[0] == 1 && fs.world_lo[2] == -1);
	CHECK(m->face_mat != NULL);
	for (f = 0; f < 7; f++) {
		CHECK_EQ((int)(m->face_start[f + 1] - m->face_start[f]), corners[f]);
		CHECK_EQ(m->face_mat[f], mats[f]);
	}
	/* bottom: f 1 4 3 2 */
	CHECK(vec_is(m->pos[m->vidx[0]], -8, -8, -8));
	CHECK(vec_is(m->pos[m->vidx[1]], -8, 8, -8));
	CHECK(vec_is(m->pos[m->vidx[2]], 8, 8, -8));
	/* back, negative indices: v3 v4 v8 v7, all with vn5 = (0, 1, 0) */
	f = m->face_start[4];
	CHECK(vec_is(m->pos[m->vidx[f]], 8, 8, -8));
	CHECK(vec_is(m->pos[m->vidx[f + 1]], -8, 8, -8));
	CHECK(vec_is(m->pos[m->vidx[f + 2]], -8, 8, 8));
	CHECK(vec_is(m->pos[m->vidx[f + 3]], 8, 8, 8));
	/* second left triangle f -8 -1 -5: v1 v8 v4 */
	f = m->face_start[6];
	CHECK(vec_is(m->pos[m->vidx[f]], -8, -8, -8));
	CHECK(vec_is(m->pos[m->vidx[f + 1]], -8, 8, 8));
	CHECK(vec_is(m->pos[m->vidx[f + 2]], -8, 8, -8));
	/* normals: given ones where the file has them, the face's elsewhere */
	CHECK(m->nrm != NULL && m->nidx != NULL);
	if (m->nrm && m->nidx) {
		uint32_t c;
		int ok = 1;
		CHECK_EQ(m->nnrm, 6 + 4);   /* + bottom, top and the two left triangles */
		for (c = m->face_start[4]; c < m->face_start[5]; c++)
			ok &= nvec_is(m->nrm[m->nidx[c]], 0, 1, 0);
		for (c = m->face_start[2]; c < m->face_start[3]; c++)
			ok &= nvec_is(m->nrm[m->nidx[c]], 0, -1, 0);
		for (c = m->face_start[3]; c < m->face_start[4]; c++)
			ok &= nvec_is(m->nrm[m->nidx[c]], 1, 0, 0);
		CHECK(ok);
		/* bottom's Newell normal (vertex order 1 4 3 2 turns clockwise seen from +z) */
		CHECK(nvec_is(m->nrm[m->nidx[0]], 0, 0, -1));
		/* top: 5 6 7 8 counter-clockwise from +z */
		CHECK(nvec_is(m->nrm[m->nidx[m->face_start[1]]], 0, 0, 1));
		/* left triangles: x = -1 plane */
		CHECK(abs(m->nrm[m->nidx[m->face_start[5]]].x) == 1073741824);
	}
	/* materials */
	CHECK_EQ(fs.nmat, 5);
	CHECK(fs.mat[1].r[0] == 1073741824 && fs.mat[1].r[1] == 0 && fs.mat[1].r[2] == 0);
	CHECK_EQ(fs.mat[1].ks, 1073741824 / 2);     /* max of Ks 0.2 0.5 0.1 */
	CHECK_EQ(fs.mat[1].n, 1024);                /* Ns 2000 clamped */
	CHECK_EQ(fs.mat[1].transmit, 0);
	CHECK(fs.mat[2].r[2] == 1073741824 && fs.mat[2].r[0] == 0);
	CHECK_EQ(fs.mat[2].ks, 1073741824 / 4);     /* Ks with one value */
	CHECK_EQ(fs.mat[2].n, 1);                   /* Ns 0.2 clamped */
	CHECK_EQ(fs.mat[2].transmit, 0);            /* d 1 */
	CHECK(fs.mat[3].r[0] == 1073741824 / 2 && fs.mat[3].r[2] == 1073741824 / 2);
	CHECK_EQ(fs.mat[3].transmit, 1073741824 / 4 * 3);   /* d -halo 0.25 */
	CHECK_EQ(fs.mat[3].ior, 65536 * 3 / 2);
	CHECK_EQ(fs.mat[3].ks, (int32_t)lround(0.3 * 1073741824.0));   /* not given: default */
	CHECK_EQ(fs.mat[4].transmit, (int32_t)lround(0.4 * 1073741824.0)); /* Tr 0.4 */
	pl_file_scene_free(&fs);
}

static void test_crlf(void)
{
	pl_file_scene fs;
	pl_file_msg msg;
	const pl_mesh *m;
	int err = load1(&fs, data("crlf.obj"), &msg);
	CHECK_MSG(err == 0, "%s", msg.text);
	if (err)
		return;
	m = fs.scene.obj[0].mesh;
	CHECK_EQ(m->nface, 2);
	CHECK(m->nrm == NULL && m->nidx == NULL && m->face_mat == NULL);
	CHECK(fs.scale == 4.0);
	CHECK(vec_is(m->pos[m->vidx[1]], 8, -4, 0));
	CHECK(vec_is(m->pos[m->vidx[2]], -8, 4, 0));
	pl_file_scene_free(&fs);
}

static void test_tiny_cpt(void)
{
	static const double zb[4] = { 0, 1.0 / 3, 1.0 / 3, 0 };
	pl_file_scene fs;
	pl_file_msg msg;
	int err = load1(&fs, data("tiny.cpt"), &msg), i, j, worst = 0;
	CHECK_MSG(err == 0, "%s", msg.text);
	if (err)
		return;
	CHECK_EQ(fs.nprims, 1);
	/* Bezier x = 2i/3, y = j/3, z = 0 1/3 1/3 0 along s; box [0,2]x[0,1]x[0,1/3] */
	CHECK(fs.scale == 8.0);
	CHECK_NEAR(fs.centre[2], 1.0 / 6, 1e-15);
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			pl_vec3 w = fs.scene.obj[0].patches->patch[0].b[i][j];
			const double *p = fs.wpatch[0].b[i][j];
			int d = abs(w.x - q16((2.0 * i / 3 - 1) * 8));
			d = d > abs(w.y - q16((j / 3.0 - 0.5) * 8)) ? d : abs(w.y - q16((j / 3.0 - 0.5) * 8));
			d = d > abs(w.z - q16((zb[i] - 1.0 / 6) * 8)) ? d : abs(w.z - q16((zb[i] - 1.0 / 6) * 8));
			worst = d > worst ? d : worst;
			CHECK_NEAR(p[0], 2.0 * i / 3, 1e-15);
			CHECK_NEAR(p[1], j / 3.0, 1e-15);
			CHECK_NEAR(p[2], zb[i], 1e-15);
		}
	CHECK_MSG(worst <= 2, "Coons -> Bezier off by %d LSB", worst);
	pl_file_scene_free(&fs);
}

static void test_cpt_roundtrip(void)
{
	pl_file_scene a, b, c;
	pl_file_msg msg;
	uint32_t k;
	int i, j, worst = 0, same = 1, err;
	CHECK(load1(&a, data("teapot.bpt"), &msg) == 0);
	err = pl_file_write_cpt(tmp("teapot.cpt"), a.wpatch, a.nwpatch, &msg);
	CHECK_MSG(err == 0, "%s", msg.text);
	err = pl_file_write_bpt(tmp("teapot2.bpt"), a.wpatch, a.nwpatch, &msg);
	CHECK_MSG(err == 0, "%s", msg.text);
	err = load1(&b, tmp("teapot.cpt"), &msg);
	CHECK_MSG(err == 0, "%s", msg.text);
	if (err)
		return;
	err = load1(&c, tmp("teapot2.bpt"), &msg);
	CHECK_MSG(err == 0, "%s", msg.text);
	if (err)
		return;
	CHECK(b.scale == a.scale);
	CHECK_NEAR(b.centre[0], a.centre[0], 1e-12);
	CHECK_NEAR(b.centre[2], a.centre[2], 1e-12);
	for (k = 0; k < a.nwpatch; k++)
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++) {
				pl_vec3 p = a.scene.obj[0].patches->patch[k].b[i][j];
				pl_vec3 q = b.scene.obj[0].patches->patch[k].b[i][j];
				pl_vec3 r = c.scene.obj[0].patches->patch[k].b[i][j];
				int d = abs(p.x - q.x);
				d = d > abs(p.y - q.y) ? d : abs(p.y - q.y);
				d = d > abs(p.z - q.z) ? d : abs(p.z - q.z);
				worst = d > worst ? d : worst;
				same &= p.x == r.x && p.y == r.y && p.z == r.z;
				same &= memcmp(a.wpatch[k].b[i][j], c.wpatch[k].b[i][j], sizeof(double[3])) == 0;
			}
	CHECK_MSG(worst <= 2, ".cpt round trip off by %d LSB", worst);
	CHECK(same);   /* .bpt round trip: bit for bit */
	pl_file_scene_free(&a);
	pl_file_scene_free(&b);
	pl_file_scene_free(&c);
}

/* The teapot text with every number v replaced by v * k + off. */
static char *scaled_teapot(double k, double off, size_t *len)
{
	char *src = slurp(data("teapot.bpt"), NULL), *out, *line, *save = NULL;
	size_t cap, n = 0;
	if (!src)
		return NULL;
	cap = strlen(src) * 4 + 1024;
	out = malloc(cap);
	for (line = strtok_r(src, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
		double x, y, z;
		if (sscanf(line, "%lf %lf %lf", &x, &y, &z) == 3)
			n += (size_t)snprintf(out + n, cap - n, "%.17g %.17g %.17g\n", x * k + off,
			                      y * k + off, z * k + off);
		else
			n += (size_t)snprintf(out + n, cap - n, "%s\n", line);
	}
	free(src);
	*len = n;
	return out;
}

static void test_scaling(void)
{
	pl_file_scene a, b, c;
	pl_file_msg msg;
	size_t len;
	char *t1024 = scaled_teapot(1024, 0, &len), *t1000;
	uint32_t k;
	int i, j, same = 1, worst = 0, err;
	double r;
	CHECK(load1(&a, data("teapot.bpt"), &msg) == 0);
	pl_file_scene_init(&b);
	err = pl_file_scene_add_text(&b, "teapot_1024.bpt", t1024, len, PL_FILE_AUTO, &msg);
	if (!err)
		err = pl_file_scene_finish(&b, &msg);
	CHECK_MSG(err == 0, "%s", msg.text);
	free(t1024);
	/* millimetres, far from the origin */
	t1000 = scaled_teapot(1000, 1e5, &len);
	pl_file_scene_init(&c);
	err = pl_file_scene_add_text(&c, "teapot_mm.bpt", t1000, len, PL_FILE_BPT, &msg);
	if (!err)
		err = pl_file_scene_finish(&c, &msg);
	CHECK_MSG(err == 0, "%s", msg.text);
	free(t1000);
	CHECK(b.scale == a.scale / 1024);
	r = 1000 * c.scale / a.scale;   /* 1000 / 1024 */
	CHECK_NEAR(r, 1000.0 / 1024, 1e-15);
	for (k = 0; k < 32; k++)
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++) {
				pl_vec3 p = a.scene.obj[0].patches->patch[k].b[i][j];
				pl_vec3 q = b.scene.obj[0].patches->patch[k].b[i][j];
				pl_vec3 s = c.scene.obj[0].patches->patch[k].b[i][j];
				int d;
				same &= p.x == q.x && p.y == q.y && p.z == q.z;
				d = (int)fabs(s.x - p.x * r);
				d = d > (int)fabs(s.y - p.y * r) ? d : (int)fabs(s.y - p.y * r);
				d = d > (int)fabs(s.z - p.z * r) ? d : (int)fabs(s.z - p.z * r);
				worst = d > worst ? d : worst;
			}
	CHECK(same);
	CHECK_MSG(worst <= 1, "mm teapot off by %d LSB", worst);
	pl_file_scene_free(&a);
	pl_file_scene_free(&b);
	pl_file_scene_free(&c);
}

/* ---- the bad corpus ---- */

typedef struct bad_case {
	const char *file;   /* in tests/data/bad/ */
	int err;            /* expected code (0: loads with a warning) */
	int line;           /* line in the message; 0: "FILE:" without a line */
	const char *where;  /* the file the message names, if not `file` */
	int strict_err;     /* with fs.strict (warnings only) */
} bad_case;

static const bad_case bad_cases[] = {
	{ "empty.bpt", PL_ERR_PARSE, 1, NULL, 0 },
	{ "count_word.bpt", PL_ERR_PARSE, 1, NULL, 0 },
	{ "count_negative.bpt", PL_ERR_PARSE, 1, NULL, 0 },
	{ "degrees_22.bpt", PL_ERR_UNSUPPORTED, 2, NULL, 0 },
	{ "degrees_word.bpt", PL_ERR_PARSE, 2, NULL, 0 },
	{ "coons_in_bpt.bpt", PL_ERR_PARSE, 2, NULL, 0 },
	{ "truncated.bpt", PL_ERR_PARSE, 10, NULL, 0 },
	{ "count_high.bpt", PL_ERR_PARSE, 19, NULL, 0 },
	{ "count_low.bpt", PL_ERR_PARSE, 19, NULL, 0 },
	{ "nonnumeric.bpt", PL_ERR_PARSE, 8, NULL, 0 },
	{ "nan.bpt", PL_ERR_RANGE, 6, NULL, 0 },
	{ "inf.bpt", PL_ERR_RANGE, 12, NULL, 0 },
	{ "huge.bpt", PL_ERR_RANGE, 5, NULL, 0 },
	{ "overflow.bpt", PL_ERR_RANGE, 5, NULL, 0 },
	{ "two_coords.bpt", PL_ERR_PARSE, 7, NULL, 0 },
	{ "four_coords.bpt", PL_ERR_PARSE, 7, NULL, 0 },
	{ "too_many.bpt", PL_ERR_RANGE, 1, NULL, 0 },
	{ "ratio.bpt", PL_ERR_RANGE, 0, NULL, 0 },
	{ "nul.bpt", PL_ERR_PARSE, 6, NULL, 0 },
	{ "unknown.xyz", PL_ERR_UNSUPPORTED, 0, NULL, 0 },
	{ "coons_header.cpt", PL_ERR_PARSE, 2, NULL, 0 },
	{ "tangent_huge.cpt", PL_ERR_RANGE, 13, NULL, 0 },
	{ "index_zero.obj", PL_ERR_PARSE, 4, NULL, 0 },
	{ "index_high.obj", PL_ERR_PARSE, 4, NULL, 0 },
	{ "index_negative.obj", PL_ERR_PARSE, 4, NULL, 0 },
	{ "index_float.obj", PL_ERR_PARSE, 4, NULL, 0 },
	{ "two_corners.obj", PL_ERR_PARSE, 4, NULL, 0 },
	{ "no_corners.obj", PL_ERR_PARSE, 4, NULL, 0 },
	{ "corner_slash.obj", PL_ERR_PARSE, 4, NULL, 0 },
	{ "corner_four.obj", PL_ERR_PARSE, 4, NULL, 0 },
	{ "face_corners.obj", PL_ERR_UNSUPPORTED, 14, NULL, 0 },
	{ "normal_index.obj", PL_ERR_PARSE, 5, NULL, 0 },
	{ "texcoord_index.obj", PL_ERR_PARSE, 4, NULL, 0 },
	{ "vertex_word.obj", PL_ERR_PARSE, 2, NULL, 0 },
	{ "vertex_short.obj", PL_ERR_PARSE, 2, NULL, 0 },
	{ "vertex_nan.obj", PL_ERR_RANGE, 3, NULL, 0 },
	{ "vertex_huge.obj", PL_ERR_RANGE, 3, NULL, 0 },
	{ "normal_inf.obj", PL_ERR_RANGE, 4, NULL, 0 },
	{ "no_faces.obj", PL_ERR_PARSE, 0, NULL, 0 },
	{ "mtl_bad.obj", PL_ERR_PARSE, 3, "kd_word.mtl", 0 },
	{ "mtl_missing.obj", 0, 1, NULL, PL_ERR_IO },
	{ "mtl_unknown.obj", 0, 5, NULL, PL_ERR_PARSE },
	{ "unknown_statement.obj", 0, 5, NULL, PL_ERR_PARSE },
};

/* Helpers of the corpus that are not loaded on their own. */
static const char *const bad_helpers[] = { "good.mtl", "kd_word.mtl" };

static int has_where(const char *text, const char *file, int line)
{
	char want[256];
	if (line)
		snprintf(want, sizeof want, "%s:%d: ", file, line);
	else
		snprintf(want, sizeof want, "%s: ", file);
	return strstr(text, want) != NULL;
}

static void warn_count(void *ctx, const char *text)
{
	(void)text;
	(*(int *)ctx)++;
}

static void test_bad_corpus(void)
{
	size_t i;
	DIR *d;
	struct dirent *e;
	char path[256];
	for (i = 0; i < sizeof bad_cases / sizeof bad_cases[0]; i++) {
		const bad_case *bc = &bad_cases[i];
		const char *where = bc->where ? bc->where : bc->file;
		pl_file_scene fs;
		pl_file_msg msg;
		int err, calls = 0;
		snprintf(path, sizeof path, "bad/%s", bc->file);
		memset(&msg, 0, sizeof msg);
		pl_file_scene_init(&fs);
		fs.on_warn = warn_count;
		fs.warn_ctx = &calls;
		err = pl_file_scene_add(&fs, data(path), &msg);
		if (!err)
			err = pl_file_scene_finish(&fs, &msg);
		CHECK_MSG(err == bc->err, "%s: got %d (%s), want %d", bc->file, err, msg.text, bc->err);
		if (bc->err) {
			CHECK_MSG(has_where(msg.text, where, bc->line), "%s: message '%s' lacks %s:%d",
			          bc->file, msg.text, where, bc->line);
			CHECK_MSG(strchr(msg.text, '\n') == NULL, "%s: message has a newline", bc->file);
		} else {
			CHECK_MSG(fs.nwarn == 1 && calls == 1, "%s: %u warnings", bc->file, fs.nwarn);
			CHECK_MSG(has_where(fs.warn.text, where, bc->line), "%s: warning '%s' lacks %s:%d",
			          bc->file, fs.warn.text, where, bc->line);
		}
		pl_file_scene_free(&fs);
		if (bc->strict_err) {
			pl_file_scene_init(&fs);
			fs.strict = 1;
			err = pl_file_scene_add(&fs, data(path), &msg);
			CHECK_MSG(err == bc->strict_err, "%s strict: got %d, want %d", bc->file, err, bc->strict_err);
			CHECK_MSG(err == 0 || has_where(msg.text, where, bc->line), "%s strict: '%s'", bc->file,
			          msg.text);
			CHECK_EQ(fs.nwarn, 0);
			pl_file_scene_free(&fs);
		}
	}
	/* every file of the corpus is in the table */
	d = opendir(data("bad"));
	CHECK(d != NULL);
	while (d && (e = readdir(d)) != NULL) {
		int found = e->d_name[0] == '.';
		for (i = 0; !found && i < sizeof bad_cases / sizeof bad_cases[0]; i++)
			found = strcmp(bad_cases[i].file, e->d_name) == 0;
		for (i = 0; !found && i < sizeof bad_helpers / sizeof bad_helpers[0]; i++)
			found = strcmp(bad_helpers[i], e->d_name) == 0;
		CHECK_MSG(found, "tests/data/bad/%s is not in the test table", e->d_name);
	}
	if (d)
		closedir(d);
}

static void test_missing(void)
{
	pl_file_scene fs;
	pl_file_msg msg;
	int err = load1(&fs, data("no_such_file.bpt"), &msg);
	CHECK_EQ(err, PL_ERR_IO);
	CHECK(strstr(msg.text, "no_such_file.bpt: ") != NULL);
	err = load1(&fs, data("bad/../bad/.."), &msg);   /* a directory */
	CHECK(err == PL_ERR_IO || err == PL_ERR_UNSUPPORTED);
	snprintf(msg.text, sizeof msg.text, "untouched");
	err = pl_file_scene_finish(&fs, &msg);   /* nothing added */
	CHECK_EQ(err, PL_ERR_PARSE);
	pl_file_scene_init(&fs);
	err = pl_file_scene_finish(&fs, &msg);
	CHECK_EQ(err, PL_ERR_PARSE);
	pl_file_scene_free(&fs);
}

/* Text for a 3-vertex OBJ with n faces. */
static char *many_faces(unsigned n, size_t *len)
{
	size_t cap = 64 + (size_t)n * 8, k = 0;
	char *t = malloc(cap);
	unsigned i;
	k += (size_t)snprintf(t, cap, "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
	for (i = 0; i < n; i++)
		k += (size_t)snprintf(t + k, cap - k, "f 1 2 3\n");
	*len = k;
	return t;
}

static void test_too_many(void)
{
	pl_file_scene fs;
	pl_file_msg msg;
	size_t len;
	char *t = many_faces(65536, &len);
	int err;
	pl_file_scene_init(&fs);
	err = pl_file_scene_add_text(&fs, "many.obj", t, len, PL_FILE_AUTO, &msg);
	CHECK_EQ(err, PL_ERR_RANGE);
	CHECK(strstr(msg.text, "many.obj:65539: ") != NULL);
	pl_file_scene_free(&fs);
	free(t);
	/* 32 teapot patches + 65503 faces = PL_MAX_PRIMS: fine; one more is not */
	t = many_faces(65503, &len);
	pl_file_scene_init(&fs);
	err = pl_file_scene_add(&fs, data("teapot.bpt"), &msg);
	if (!err)
		err = pl_file_scene_add_text(&fs, "many.obj", t, len, PL_FILE_AUTO, &msg);
	if (!err)
		err = pl_file_scene_finish(&fs, &msg);
	CHECK_MSG(err == 0, "%s", msg.text);
	CHECK_EQ(fs.nprims, PL_MAX_PRIMS);
	pl_file_scene_free(&fs);
	free(t);
	t = many_faces(65504, &len);
	pl_file_scene_init(&fs);
	err = pl_file_scene_add(&fs, data("teapot.bpt"), &msg);
	if (!err)
		err = pl_file_scene_add_text(&fs, "many.obj", t, len, PL_FILE_AUTO, &msg);
	CHECK_EQ(err, PL_ERR_RANGE);
	CHECK(strstr(msg.text, "many.obj:65507: ") != NULL);
	pl_file_scene_free(&fs);
	free(t);
	/* and a patch count over the limit after an OBJ */
	pl_file_scene_init(&fs);
	t = many_faces(65535, &len);
	err = pl_file_scene_add_text(&fs, "full.obj", t, len, PL_FILE_OBJ, &msg);
	CHECK_EQ(err, 0);
	err = pl_file_scene_add(&fs, data("teapot.bpt"), &msg);
	CHECK_EQ(err, PL_ERR_RANGE);
	CHECK(strstr(msg.text, "teapot.bpt:1: ") != NULL);
	pl_file_scene_free(&fs);
	free(t);
}

/* A file lost next to a far bigger one: the extent/feature rule. */
static void test_feature_ratio(void)
{
	static const char near[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
	static const char big[] = "v 0 0 0\nv 60000 0 0\nv 0 1 0\nf 1 2 3\n";
	static const char huge[] = "v 0 0 0\nv 140000 0 0\nv 0 1 0\nf 1 2 3\n";
	static const char dot[] = "v 5 5 5\nv 5 5 5\nv 5 5 5\nf 1 2 3\n";
	pl_file_scene fs;
	pl_file_msg msg;
	int err;
	/* 1 : 60000: kept */
	pl_file_scene_init(&fs);
	err = pl_file_scene_add_text(&fs, "near.obj", near, sizeof near - 1, PL_FILE_AUTO, &msg);
	if (!err)
		err = pl_file_scene_add_text(&fs, "big.obj", big, sizeof big - 1, PL_FILE_AUTO, &msg);
	if (!err)
		err = pl_file_scene_finish(&fs, &msg);
	CHECK_MSG(err == 0, "%s", msg.text);
	pl_file_scene_free(&fs);
	/* 1 : 140000: lost */
	pl_file_scene_init(&fs);
	err = pl_file_scene_add_text(&fs, "near.obj", near, sizeof near - 1, PL_FILE_AUTO, &msg);
	if (!err)
		err = pl_file_scene_add_text(&fs, "huge.obj", huge, sizeof huge - 1, PL_FILE_AUTO, &msg);
	if (!err)
		err = pl_file_scene_finish(&fs, &msg);
	CHECK_EQ(err, PL_ERR_RANGE);
	CHECK(strstr(msg.text, "near.obj: ") != NULL);
	pl_file_scene_free(&fs);
	/* a file of zero extent (one degenerate face) is legal anywhere */
	pl_file_scene_init(&fs);
	err = pl_file_scene_add_text(&fs, "huge.obj", huge, sizeof huge - 1, PL_FILE_AUTO, &msg);
	if (!err)
		err = pl_file_scene_add_text(&fs, "dot.obj", dot, sizeof dot - 1, PL_FILE_AUTO, &msg);
	if (!err)
		err = pl_file_scene_finish(&fs, &msg);
	CHECK_MSG(err == 0, "%s", msg.text);
	pl_file_scene_free(&fs);
	/* and a scene that is one point */
	pl_file_scene_init(&fs);
	err = pl_file_scene_add_text(&fs, "dot.obj", dot, sizeof dot - 1, PL_FILE_AUTO, &msg);
	if (!err)
		err = pl_file_scene_finish(&fs, &msg);
	CHECK_MSG(err == 0, "%s", msg.text);
	CHECK(fs.scale == 1.0 && fs.scene.obj[0].mesh->pos[0].x == 0);
	pl_file_scene_free(&fs);
}

static void test_add_text(void)
{
	static const char tri[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
	static const char nul[] = "v 0 0 0\nv 1\0 0 0\n";
	pl_file_scene fs;
	pl_file_msg msg;
	pl_file_scene_init(&fs);
	CHECK_EQ(pl_file_scene_add_text(&fs, "tri.txt", tri, sizeof tri - 1, PL_FILE_AUTO, &msg),
	         PL_ERR_UNSUPPORTED);
	CHECK(strstr(msg.text, "tri.txt: ") != NULL);
	CHECK_EQ(pl_file_scene_add_text(&fs, "tri.txt", tri, sizeof tri - 1, PL_FILE_OBJ, &msg), 0);
	CHECK_EQ(pl_file_scene_add_text(&fs, "n.obj", nul, sizeof nul - 1, PL_FILE_OBJ, &msg),
	         PL_ERR_PARSE);
	CHECK(strstr(msg.text, "n.obj:2: ") != NULL);
	pl_file_scene_free(&fs);
	/* not NUL-terminated: only len bytes count */
	pl_file_scene_init(&fs);
	CHECK_EQ(pl_file_scene_add_text(&fs, "tri.obj", tri, sizeof tri - 3, PL_FILE_AUTO, &msg),
	         PL_ERR_PARSE);   /* "f 1 2" */
	pl_file_scene_free(&fs);
	/* adding after finish */
	pl_file_scene_init(&fs);
	CHECK_EQ(pl_file_scene_add_text(&fs, "a.obj", tri, sizeof tri - 1, PL_FILE_AUTO, &msg), 0);
	CHECK_EQ(pl_file_scene_finish(&fs, &msg), 0);
	CHECK_EQ(pl_file_scene_add_text(&fs, "b.obj", tri, sizeof tri - 1, PL_FILE_AUTO, &msg),
	         PL_ERR_ARG);
	CHECK_EQ(pl_file_scene_finish(&fs, &msg), PL_ERR_ARG);
	pl_file_scene_free(&fs);
}

static void test_mapping(void)
{
	pl_file_scene fs;
	pl_file_msg msg;
	pl_vec3 w;
	double p[3], back[3];
	CHECK(load1(&fs, data("crlf.obj"), &msg) == 0);   /* centre (2, 1, 0), scale 4 */
	p[0] = 4; p[1] = 0; p[2] = 1;
	CHECK_EQ(pl_file_point_to_working(&fs, p, &w), 0);
	CHECK(vec_is(w, 8, -4, 4));
	pl_file_point_to_world(&fs, w, back);
	CHECK(back[0] == 4 && back[1] == 0 && back[2] == 1);
	p[0] = 2 + 16383.0 / 4;
	CHECK_EQ(pl_file_point_to_working(&fs, p, &w), 0);
	p[0] = 2 + 16384.0 / 4;
	CHECK_EQ(pl_file_point_to_working(&fs, p, &w), PL_ERR_RANGE);
	p[0] = NAN;
	CHECK_EQ(pl_file_point_to_working(&fs, p, &w), PL_ERR_RANGE);
	p[0] = 0; p[1] = 0; p[2] = -5;
	CHECK_EQ(pl_file_dir_to_working(&fs, p, &w), 0);
	CHECK(vec_is(w, 0, 0, -1));
	p[0] = 1e300; p[1] = 1e300; p[2] = 0;
	CHECK_EQ(pl_file_dir_to_working(&fs, p, &w), 0);
	CHECK(w.x == q16(sqrt(0.5)) && w.y == q16(sqrt(0.5)) && w.z == 0);
	p[0] = p[1] = p[2] = 0;
	CHECK_EQ(pl_file_dir_to_working(&fs, p, &w), PL_ERR_ARG);
	p[1] = INFINITY;
	CHECK_EQ(pl_file_dir_to_working(&fs, p, &w), PL_ERR_RANGE);
	pl_file_scene_free(&fs);
}

static void test_material(void)
{
	pl_material m;
	memset(&m, 0x55, sizeof m);
	CHECK_EQ(pl_file_material(&m, 2, -1, 0.5, 0.3, 0, 1.5), 0);
	CHECK(m.r[0] == 1073741824 && m.r[1] == 0 && m.r[2] == 536870912);
	CHECK_EQ(m.n, 1);
	CHECK_EQ(m.transmit, 1073741824);
	CHECK_EQ(m.reflect, 0);
	CHECK_EQ(m.ior, 65536);
	CHECK_EQ(pl_file_material(&m, 1, 1, 1, 1, 99999, 0), 0);
	CHECK_EQ(m.n, 1024);
	CHECK_EQ(pl_file_material(&m, NAN, 1, 1, 1, 1, 0), PL_ERR_RANGE);
}

/* ---- writers ---- */

static int file_is(const char *path, const void *want, size_t n)
{
	size_t len;
	char *b = slurp(path, &len);
	int ok = b && len == n && memcmp(b, want, n) == 0;
	free(b);
	return ok;
}

static int file_is_prefix(const char *path, const char *want)
{
	size_t len;
	char *b = slurp(path, &len);
	int ok = b && len >= strlen(want) && memcmp(b, want, strlen(want)) == 0;
	free(b);
	return ok;
}

static void test_write_pnm(void)
{
	/* 3x2, stride 10 bytes (one byte of padding a row) */
	static const uint8_t rgb[20] = { 1, 2, 3, 4, 5, 6, 7, 8, 9, 99,
	                                 10, 11, 12, 13, 14, 15, 16, 17, 18, 99 };
	static const uint16_t v16[6] = { 0, 1, 256, 0x1234, 0xFFFF, 7 };
	uint16_t c16[18];
	uint8_t want[64];
	pl_file_msg msg;
	pl_file_image img;
	size_t n;
	int i;
	CHECK_EQ(pl_file_write_ppm(tmp("a.ppm"), 3, 2, rgb, 10, &msg), 0);
	memcpy(want, "P6\n3 2\n255\n", 11);
	memcpy(want + 11, rgb, 9);
	memcpy(want + 20, rgb + 10, 9);
	CHECK(file_is(tmp("a.ppm"), want, 29));
	CHECK_EQ(pl_file_write_pgm16(tmp("a.pgm"), 3, 2, v16, &msg), 0);
	n = 13;
	memcpy(want, "P5\n3 2\n65535\n", n);
	for (i = 0; i < 6; i++) {
		want[n++] = (uint8_t)(v16[i] >> 8);
		want[n++] = (uint8_t)v16[i];
	}
	CHECK(file_is(tmp("a.pgm"), want, n));
	CHECK_EQ(pl_file_read_pnm(tmp("a.pgm"), &img, &msg), 0);
	CHECK(img.w == 3 && img.h == 2 && img.channels == 1 && img.maxval == 65535);
	CHECK(img.v && memcmp(img.v, v16, sizeof v16) == 0);
	pl_file_image_free(&img);
	for (i = 0; i < 18; i++)
		c16[i] = (uint16_t)(i * 3000 + 1);
	CHECK_EQ(pl_file_write_ppm16(tmp("b.ppm"), 3, 2, c16, &msg), 0);
	n = 13;
	memcpy(want, "P6\n3 2\n65535\n", n);
	{
		size_t len;
		char *b = slurp(tmp("b.ppm"), &len);
		CHECK(b && len == 13 + 36 && memcmp(b, want, 13) == 0);
		CHECK(b && (uint8_t)b[13 + 2 * 17] == (uint8_t)(c16[17] >> 8) &&
		      (uint8_t)b[14 + 2 * 17] == (uint8_t)c16[17]);
		free(b);
	}
	CHECK_EQ(pl_file_read_pnm(tmp("b.ppm"), &img, &msg), 0);
	CHECK(img.channels == 3 && img.v && memcmp(img.v, c16, sizeof c16) == 0);
	pl_file_image_free(&img);
	CHECK_EQ(pl_file_read_pnm(tmp("a.ppm"), &img, &msg), 0);
	CHECK(img.maxval == 255 && img.v && img.v[3] == 4 && img.v[9] == 10);
	pl_file_image_free(&img);
	/* reading bad files */
	{
		FILE *f = fopen(tmp("short.pgm"), "wb");
		fputs("P5\n4 4\n255\nabc", f);
		fclose(f);
		CHECK_EQ(pl_file_read_pnm(tmp("short.pgm"), &img, &msg), PL_ERR_PARSE);
		f = fopen(tmp("junk.pgm"), "wb");
		fputs("P3\n1 1\n255\n0 0 0\n", f);
		fclose(f);
		CHECK_EQ(pl_file_read_pnm(tmp("junk.pgm"), &img, &msg), PL_ERR_PARSE);
		CHECK_EQ(pl_file_read_pnm(tmp("nothing.pgm"), &img, &msg), PL_ERR_IO);
	}
	/* bad arguments and I/O failures */
	CHECK_EQ(pl_file_write_ppm(tmp("z.ppm"), 0, 2, rgb, 10, &msg), PL_ERR_ARG);
	CHECK_EQ(pl_file_write_pgm16(tmp("z.pgm"), 3, -1, v16, &msg), PL_ERR_ARG);
	CHECK_EQ(pl_file_write_ppm(tmp("no/such/dir.ppm"), 3, 2, rgb, 10, &msg), PL_ERR_IO);
	CHECK(strstr(msg.text, "no/such/dir.ppm: ") != NULL);
	if (access("/dev/full", W_OK) == 0) {
		CHECK_EQ(pl_file_write_ppm("/dev/full", 3, 2, rgb, 10, &msg), PL_ERR_IO);
		CHECK_EQ(pl_file_write_pgm16("/dev/full", 3, 2, v16, &msg), PL_ERR_IO);
		CHECK_EQ(pl_file_write_png("/dev/full", 3, 2, rgb, 10, &msg), PL_ERR_IO);
		CHECK_EQ(pl_file_write_cpt("/dev/full", NULL, 0, &msg), PL_ERR_IO);
		CHECK(strstr(msg.text, "/dev/full: ") != NULL);
	}
}

static void test_write_pfm(void)
{
	float v[6] = { 1.0f, -2.5f, 0.0f, 3.0f, 4.0f, 0.0f };
	uint8_t want[64];
	pl_file_msg msg;
	size_t n = 12;
	int x, y;
	v[5] = NAN;
	CHECK_EQ(pl_file_write_pfm(tmp("a.pfm"), 3, 2, v, &msg), 0);
	memcpy(want, "Pf\n3 2\n-1.0\n", n);
	for (y = 1; y >= 0; y--)   /* bottom row first */
		for (x = 0; x < 3; x++) {
			uint32_t b;
			memcpy(&b, &v[y * 3 + x], 4);
			want[n++] = (uint8_t)b;
			want[n++] = (uint8_t)(b >> 8);
			want[n++] = (uint8_t)(b >> 16);
			want[n++] = (uint8_t)(b >> 24);
		}
	CHECK(file_is(tmp("a.pfm"), want, n));
	CHECK(want[12] == 0x00 && want[15] == 0x40);   /* 3.0f = 0x40400000, little-endian */
}

static void test_write_png(void)
{
	uint8_t rgb[5 * 4 * 3];
	pl_file_image im;
	pl_file_msg msg;
	int i, same = 1;
	for (i = 0; i < 60; i++)
		rgb[i] = (uint8_t)(i * 17);
	CHECK_EQ(pl_file_write_png(tmp("a.png"), 5, 4, rgb, 15, &msg), 0);
	CHECK(file_is_prefix(tmp("a.png"), "\x89PNG\r\n\x1a\n"));
	CHECK_EQ(pl_file_read_png(tmp("a.png"), &im, &msg), 0);
	CHECK(im.w == 5 && im.h == 4 && im.channels == 3 && im.maxval == 255);
	for (i = 0; im.v && i < 60; i++)
		same &= im.v[i] == rgb[i];
	CHECK(im.v && same);
	pl_file_image_free(&im);
	CHECK_EQ(pl_file_read_png(tmp("a.ppm"), &im, &msg), PL_ERR_PARSE);
	CHECK_EQ(pl_file_read_png(tmp("nothing.png"), &im, &msg), PL_ERR_IO);
	CHECK(im.v == NULL);
}

static void test_write_image(void)
{
	/* rgb565 3x2, little-endian words, stride 8 */
	uint8_t px[16], want[9], row[9];
	pl_file_msg msg;
	pl_file_image img;
	int i, y, ok = 1;
	for (i = 0; i < 16; i++)
		px[i] = (uint8_t)(i * 37 + 5);
	CHECK_EQ(pl_file_write_image(tmp("c.ppm"), PL_FMT_RGB565, 3, 2, px, 8, &msg), 0);
	CHECK_EQ(pl_file_read_pnm(tmp("c.ppm"), &img, &msg), 0);
	CHECK(img.w == 3 && img.h == 2 && img.channels == 3 && img.maxval == 255);
	for (y = 0; y < 2 && img.v; y++) {
		pl_pixel_unpack_line(PL_FMT_RGB565, 3, px + 8 * y, want);
		for (i = 0; i < 9; i++)
			row[i] = (uint8_t)img.v[y * 9 + i];
		ok &= memcmp(row, want, 9) == 0;
	}
	CHECK(ok);
	pl_file_image_free(&img);
	CHECK_EQ(pl_file_write_image(tmp("c.PNG"), PL_FMT_MONO1, 3, 2, px, 1, &msg), 0);
	CHECK_EQ(pl_file_read_png(tmp("c.PNG"), &img, &msg), 0);
	for (y = 0; y < 2 && img.v; y++) {
		pl_pixel_unpack_line(PL_FMT_MONO1, 3, px + y, want);
		for (i = 0; i < 9; i++)
			ok &= img.v[y * 9 + i] == want[i];
	}
	CHECK(img.v && ok);
	pl_file_image_free(&img);
	CHECK_EQ(pl_file_write_image(tmp("c.bmp"), PL_FMT_RGB888, 3, 2, px, 9, &msg), PL_ERR_ARG);
	CHECK(strstr(msg.text, "c.bmp: ") != NULL);
	CHECK_EQ(pl_file_write_image(tmp("c.ppm"), PL_FMT_COUNT, 3, 2, px, 9, &msg), PL_ERR_ARG);
}

static void cleanup(void)
{
	static const char *const names[] = {
		"teapot.cpt", "teapot2.bpt", "a.ppm", "a.pgm", "b.ppm", "short.pgm", "junk.pgm",
		"a.pfm", "a.png", "c.ppm", "c.PNG"
	};
	size_t i;
	for (i = 0; i < sizeof names / sizeof names[0]; i++)
		remove(tmp(names[i]));
	rmdir(tmpdir);
}

int main(void)
{
	snprintf(tmpdir, sizeof tmpdir, "/tmp/pl_test_file.XXXXXX");
	if (!mkdtemp(tmpdir)) {
		printf("cannot make a temporary directory\n");
		return 1;
	}
	RUN(test_teaset);
	RUN(test_multi);
	RUN(test_cube_obj);
	RUN(test_crlf);
	RUN(test_tiny_cpt);
	RUN(test_cpt_roundtrip);
	RUN(test_scaling);
	RUN(test_bad_corpus);
	RUN(test_missing);
	RUN(test_too_many);
	RUN(test_feature_ratio);
	RUN(test_add_text);
	RUN(test_mapping);
	RUN(test_material);
	RUN(test_write_pnm);
	RUN(test_write_pfm);
	RUN(test_write_png);
	RUN(test_write_image);
	cleanup();
	return pl_test_report();
}
