/* scene2c: a scene file -> C source of const pl_scene data, for flash.
**
**   scene2c teapot.bpt -o teapot.c [--header teapot.h] [--name teapot]
**           [--size 320x240 --algo hybrid [--format rgb565] [--dice 8]]
**
** Writes NAME_scene (a const pl_scene, with its bounds) and the tables behind it;
** everything is const, so a firmware image keeps it in flash. The header declares
** the scene and gives NAME_ARENA_BYTES: for --size/--algo/--format/--dice, the
** arena a pl_render() of the scene needs (pl_render_arena_bytes(); 0 without
** --algo), so the image can declare its static arena at compile time.
**
** Input: .bpt (Bezier patches: a count, then per patch "3 3" and 16 points).
** The scene is brought into working space the way scene.h describes: the bounding
** box centre moved to the origin, scaled by a power of two so the largest
** half-extent is at most PL_WORKING_RADIUS.
** (Interim: this reads .bpt itself. It moves to the file port's loader,
** include/patchline/file.h, for .bpt/.cpt/.obj when that lands.)
*/
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "patchline.h"

static const char *prog = "scene2c";

static void die(const char *fmt, ...) __attribute__((format(printf, 1, 2), noreturn));
static void die(const char *fmt, ...)
{
	va_list ap;
	fprintf(stderr, "%s: ", prog);
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fputc('\n', stderr);
	exit(1);
}

/* ---- interim .bpt reader (into doubles, then working space) ---------------- */

typedef struct dpatch { double b[4][4][3]; } dpatch;

static dpatch *read_bpt(const char *path, uint32_t *n)
{
	FILE *f = fopen(path, "r");
	long count;
	dpatch *p;
	uint32_t i;
	int a, b, c, du, dv;

	if (!f) die("cannot open %s", path);
	if (fscanf(f, "%ld", &count) != 1 || count <= 0 || count > PL_MAX_PRIMS)
		die("%s: bad patch count", path);
	p = calloc((size_t)count, sizeof *p);
	if (!p) die("out of memory reading %s", path);
	for (i = 0; i < (uint32_t)count; i++) {
		if (fscanf(f, "%d %d", &du, &dv) != 2 || du != 3 || dv != 3)
			die("%s: only bicubic patches (3 3) are supported", path);
		for (a = 0; a < 4; a++)
			for (b = 0; b < 4; b++)
				for (c = 0; c < 3; c++)
					if (fscanf(f, "%lf", &p[i].b[a][b][c]) != 1)
						die("%s: short patch data", path);
	}
	fclose(f);
	*n = (uint32_t)count;
	return p;
}

static pl_q16 to_q16(double v)
{
	double s = floor(v * 65536.0 + 0.5);
	if (s > 2147483647.0 || s < -2147483648.0) die("%s", "coordinate out of range");
	return (pl_q16)s;
}

/* Working space: centre to the origin, scale 2^k with half-extent <= radius. */
static pl_patch *to_working(const dpatch *d, uint32_t n)
{
	double lo[3], hi[3], half = 0, scale = 1;
	uint32_t i;
	int a, b, c;
	pl_patch *p = calloc(n, sizeof *p);

	if (!p) die("%s", "out of memory");
	for (c = 0; c < 3; c++) { lo[c] = HUGE_VAL; hi[c] = -HUGE_VAL; }
	for (i = 0; i < n; i++)
		for (a = 0; a < 4; a++)
			for (b = 0; b < 4; b++)
				for (c = 0; c < 3; c++) {
					if (d[i].b[a][b][c] < lo[c]) lo[c] = d[i].b[a][b][c];
					if (d[i].b[a][b][c] > hi[c]) hi[c] = d[i].b[a][b][c];
				}
	for (c = 0; c < 3; c++)
		if ((hi[c] - lo[c]) / 2 > half) half = (hi[c] - lo[c]) / 2;
	if (half <= 0) die("%s", "degenerate scene (zero extent)");
	while (half * scale * 2 <= PL_WORKING_RADIUS) scale *= 2;
	while (half * scale > PL_WORKING_RADIUS) scale /= 2;
	for (i = 0; i < n; i++)
		for (a = 0; a < 4; a++)
			for (b = 0; b < 4; b++) {
				p[i].b[a][b].x = to_q16((d[i].b[a][b][0] - (lo[0] + hi[0]) / 2) * scale);
				p[i].b[a][b].y = to_q16((d[i].b[a][b][1] - (lo[1] + hi[1]) / 2) * scale);
				p[i].b[a][b].z = to_q16((d[i].b[a][b][2] - (lo[2] + hi[2]) / 2) * scale);
			}
	return p;
}

/* ---- bounds (patches by their control hulls, as pl_scene_bounds) ----------- */

static void grow(pl_vec3 *lo, pl_vec3 *hi, pl_vec3 v)
{
	if (v.x < lo->x) lo->x = v.x;
	if (v.y < lo->y) lo->y = v.y;
	if (v.z < lo->z) lo->z = v.z;
	if (v.x > hi->x) hi->x = v.x;
	if (v.y > hi->y) hi->y = v.y;
	if (v.z > hi->z) hi->z = v.z;
}

static void bounds(const pl_scene *s, pl_vec3 *lo, pl_vec3 *hi)
{
	uint32_t i, j;
	int a, b;
	*lo = pl_vec3_make(PL_Q16_MAX, PL_Q16_MAX, PL_Q16_MAX);
	*hi = pl_vec3_make(PL_Q16_MIN, PL_Q16_MIN, PL_Q16_MIN);
	for (i = 0; i < s->nobj; i++) {
		const pl_object *o = &s->obj[i];
		if (o->mesh)
			for (j = 0; j < o->mesh->npos; j++) grow(lo, hi, o->mesh->pos[j]);
		if (o->patches)
			for (j = 0; j < o->patches->n; j++)
				for (a = 0; a < 4; a++)
					for (b = 0; b < 4; b++) grow(lo, hi, o->patches->patch[j].b[a][b]);
	}
}

/* ---- emitting C ------------------------------------------------------------ */

static void put_vec(FILE *f, pl_vec3 v)
{
	fprintf(f, "{%ld, %ld, %ld}", (long)v.x, (long)v.y, (long)v.z);
}

static void put_u32s(FILE *f, const char *type, const char *name, const uint32_t *v, uint32_t n)
{
	uint32_t i;
	fprintf(f, "static const %s %s[%lu] = {", type, name, (unsigned long)n);
	for (i = 0; i < n; i++) fprintf(f, "%s%lu,", i % 12 ? " " : "\n\t", (unsigned long)v[i]);
	fprintf(f, "\n};\n");
}

static void emit_mesh(FILE *f, const char *nm, uint32_t k, const pl_mesh *m)
{
	uint32_t i, ncorner = m->face_start[m->nface];
	char buf[64];

	fprintf(f, "static const pl_vec3 %s_pos%lu[%lu] = {\n", nm, (unsigned long)k, (unsigned long)m->npos);
	for (i = 0; i < m->npos; i++) { fputc('\t', f); put_vec(f, m->pos[i]); fputs(",\n", f); }
	fputs("};\n", f);
	if (m->nrm) {
		fprintf(f, "static const pl_nvec3 %s_nrm%lu[%lu] = {\n", nm, (unsigned long)k, (unsigned long)m->nnrm);
		for (i = 0; i < m->nnrm; i++)
			fprintf(f, "\t{%ld, %ld, %ld},\n", (long)m->nrm[i].x, (long)m->nrm[i].y, (long)m->nrm[i].z);
		fputs("};\n", f);
	}
	snprintf(buf, sizeof buf, "%s_fstart%lu", nm, (unsigned long)k);
	put_u32s(f, "uint32_t", buf, m->face_start, m->nface + 1);
	snprintf(buf, sizeof buf, "%s_vidx%lu", nm, (unsigned long)k);
	put_u32s(f, "uint32_t", buf, m->vidx, ncorner);
	if (m->nidx) {
		snprintf(buf, sizeof buf, "%s_nidx%lu", nm, (unsigned long)k);
		put_u32s(f, "uint32_t", buf, m->nidx, ncorner);
	}
	if (m->face_mat) {
		uint32_t *tmp = malloc((size_t)m->nface * sizeof *tmp);
		if (!tmp) die("%s", "out of memory");
		for (i = 0; i < m->nface; i++) tmp[i] = m->face_mat[i];
		snprintf(buf, sizeof buf, "%s_fmat%lu", nm, (unsigned long)k);
		put_u32s(f, "uint16_t", buf, tmp, m->nface);
		free(tmp);
	}
	fprintf(f, "static const pl_mesh %s_mesh%lu = {\n", nm, (unsigned long)k);
	fprintf(f, "\t.pos = %s_pos%lu, .npos = %lu,\n", nm, (unsigned long)k, (unsigned long)m->npos);
	if (m->nrm)
		fprintf(f, "\t.nrm = %s_nrm%lu, .nnrm = %lu,\n", nm, (unsigned long)k, (unsigned long)m->nnrm);
	fprintf(f, "\t.face_start = %s_fstart%lu, .vidx = %s_vidx%lu,\n", nm, (unsigned long)k, nm, (unsigned long)k);
	if (m->nidx) fprintf(f, "\t.nidx = %s_nidx%lu,\n", nm, (unsigned long)k);
	if (m->face_mat) fprintf(f, "\t.face_mat = %s_fmat%lu,\n", nm, (unsigned long)k);
	fprintf(f, "\t.mat = %u, .nface = %lu\n};\n\n", (unsigned)m->mat, (unsigned long)m->nface);
}

static void emit_patches(FILE *f, const char *nm, uint32_t k, const pl_patchset *ps)
{
	uint32_t i;
	int a, b;

	fprintf(f, "static const pl_patch %s_patch%lu[%lu] = {\n", nm, (unsigned long)k, (unsigned long)ps->n);
	for (i = 0; i < ps->n; i++) {
		fprintf(f, "\t{{ /* %lu */\n", (unsigned long)i);
		for (a = 0; a < 4; a++) {
			fputs("\t\t{", f);
			for (b = 0; b < 4; b++) { put_vec(f, ps->patch[i].b[a][b]); fputs(b < 3 ? ", " : "", f); }
			fputs(a < 3 ? "},\n" : "}\n", f);
		}
		fputs("\t}},\n", f);
	}
	fputs("};\n", f);
	if (ps->patch_mat) {
		uint32_t *tmp = malloc((size_t)ps->n * sizeof *tmp);
		char buf[64];
		if (!tmp) die("%s", "out of memory");
		for (i = 0; i < ps->n; i++) tmp[i] = ps->patch_mat[i];
		snprintf(buf, sizeof buf, "%s_pmat%lu", nm, (unsigned long)k);
		put_u32s(f, "uint16_t", buf, tmp, ps->n);
		free(tmp);
	}
	fprintf(f, "static const pl_patchset %s_patches%lu = {\n\t.patch = %s_patch%lu, .n = %lu,\n",
	        nm, (unsigned long)k, nm, (unsigned long)k, (unsigned long)ps->n);
	if (ps->patch_mat) fprintf(f, "\t.patch_mat = %s_pmat%lu,\n", nm, (unsigned long)k);
	fprintf(f, "\t.mat = %u\n};\n\n", (unsigned)ps->mat);
}

static void emit_scene(FILE *f, const char *nm, const char *src, const pl_scene *s)
{
	uint32_t i, prims = 0;

	for (i = 0; i < s->nobj; i++)
		prims += s->obj[i].mesh ? s->obj[i].mesh->nface : s->obj[i].patches->n;
	fprintf(f, "/* Generated by scene2c from %s: %lu object(s), %lu primitive(s).\n"
	           "** Working-space Q16.16 data, all const (flash). Do not edit. */\n"
	           "#include \"patchline.h\"\n\n", src, (unsigned long)s->nobj, (unsigned long)prims);
	for (i = 0; i < s->nobj; i++) {
		if (s->obj[i].mesh) emit_mesh(f, nm, i, s->obj[i].mesh);
		else emit_patches(f, nm, i, s->obj[i].patches);
	}
	fprintf(f, "static const pl_object %s_objects[%lu] = {\n", nm, (unsigned long)s->nobj);
	for (i = 0; i < s->nobj; i++) {
		if (s->obj[i].mesh)
			fprintf(f, "\t{ .mesh = &%s_mesh%lu, .id_base = %lu },\n", nm, (unsigned long)i,
			        (unsigned long)s->obj[i].id_base);
		else
			fprintf(f, "\t{ .patches = &%s_patches%lu, .id_base = %lu },\n", nm, (unsigned long)i,
			        (unsigned long)s->obj[i].id_base);
	}
	fputs("};\n\n", f);
	fprintf(f, "static const pl_material %s_materials[%lu] = {\n", nm, (unsigned long)s->nmat);
	for (i = 0; i < s->nmat; i++) {
		const pl_material *m = &s->mat[i];
		fprintf(f, "\t{ .r = {%ld, %ld, %ld}, .ks = %ld, .n = %u, .transmit = %ld, .reflect = %ld, .ior = %ld },\n",
		        (long)m->r[0], (long)m->r[1], (long)m->r[2], (long)m->ks, (unsigned)m->n,
		        (long)m->transmit, (long)m->reflect, (long)m->ior);
	}
	fputs("};\n\n", f);
	fprintf(f, "const pl_scene %s_scene = {\n\t.obj = %s_objects, .nobj = %lu,\n"
	           "\t.mat = %s_materials, .nmat = %lu,\n\t.lo = ", nm, nm, (unsigned long)s->nobj,
	        nm, (unsigned long)s->nmat);
	put_vec(f, s->lo);
	fputs(", .hi = ", f);
	put_vec(f, s->hi);
	fputs("\n};\n", f);
}

static void emit_header(FILE *f, const char *nm, const char *src, const pl_scene *s,
                        unsigned long arena, const char *how)
{
	char up[64];
	size_t i;
	for (i = 0; nm[i] && i < sizeof up - 1; i++) up[i] = (char)toupper((unsigned char)nm[i]);
	up[i] = 0;
	fprintf(f, "/* Generated by scene2c from %s. Do not edit. */\n"
	           "#ifndef %s_SCENE_H\n#define %s_SCENE_H\n\n#include \"patchline.h\"\n\n"
	           "extern const pl_scene %s_scene;\n\n", src, up, up, nm);
	fprintf(f, "/* Scene bounds in working space, Q16.16. */\n");
	fprintf(f, "#define %s_LO_X (%ld)\n#define %s_LO_Y (%ld)\n#define %s_LO_Z (%ld)\n", up, (long)s->lo.x,
	        up, (long)s->lo.y, up, (long)s->lo.z);
	fprintf(f, "#define %s_HI_X (%ld)\n#define %s_HI_Y (%ld)\n#define %s_HI_Z (%ld)\n\n", up, (long)s->hi.x,
	        up, (long)s->hi.y, up, (long)s->hi.z);
	fprintf(f, "/* Arena bytes pl_render() needs: %s. */\n#define %s_ARENA_BYTES %luu\n\n#endif\n",
	        how, up, arena);
}

static void usage(void)
{
	fprintf(stderr,
	        "usage: %s FILE.bpt [-o OUT.c] [--header OUT.h] [--name NAME]\n"
	        "       [--size WxH --algo METHOD [--format FMT] [--dice N]]\n", prog);
	exit(2);
}

int main(int argc, char **argv)
{
	const char *in = 0, *out = 0, *hdr = 0, *name = "scene", *algo = 0, *fmt = "rgb565";
	long w = 0, h = 0, dice = 0;
	unsigned long arena = 0;
	char how[160] = "not computed (no --algo)";
	dpatch *dp;
	pl_patch *pp;
	pl_patchset ps;
	pl_object obj;
	pl_material mat;
	pl_scene s;
	FILE *f;
	int i;

	for (i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "-o") && i + 1 < argc) out = argv[++i];
		else if (!strcmp(argv[i], "--header") && i + 1 < argc) hdr = argv[++i];
		else if (!strcmp(argv[i], "--name") && i + 1 < argc) name = argv[++i];
		else if (!strcmp(argv[i], "--algo") && i + 1 < argc) algo = argv[++i];
		else if (!strcmp(argv[i], "--format") && i + 1 < argc) fmt = argv[++i];
		else if (!strcmp(argv[i], "--dice") && i + 1 < argc) dice = strtol(argv[++i], 0, 10);
		else if (!strcmp(argv[i], "--size") && i + 1 < argc) {
			if (sscanf(argv[++i], "%ldx%ld", &w, &h) != 2 || w <= 0 || h <= 0) usage();
		} else if (argv[i][0] == '-') usage();
		else if (!in) in = argv[i];
		else usage();
	}
	if (!in) usage();
	(void)dice;
	(void)fmt;

	memset(&ps, 0, sizeof ps);
	memset(&obj, 0, sizeof obj);
	memset(&s, 0, sizeof s);
	dp = read_bpt(in, &ps.n);
	pp = to_working(dp, ps.n);
	ps.patch = pp;
	obj.patches = &ps;
	/* the default material of scene.h: 0.8 grey, ks 0.3, n 20, opaque */
	memset(&mat, 0, sizeof mat);
	mat.r[0] = mat.r[1] = mat.r[2] = (pl_q30)(0.8 * PL_Q30_ONE + 0.5);
	mat.ks = (pl_q30)(0.3 * PL_Q30_ONE + 0.5);
	mat.n = 20;
	mat.ior = PL_Q16_ONE;
	s.obj = &obj;
	s.nobj = 1;
	s.mat = &mat;
	s.nmat = 1;
	bounds(&s, &s.lo, &s.hi);

	if (algo) {
		/* Interim: the core cannot size a render yet. */
		snprintf(how, sizeof how, "--algo %s --size %ldx%ld: not available in this build", algo, w, h);
	}

	f = out ? fopen(out, "w") : stdout;
	if (!f) die("cannot write %s", out);
	emit_scene(f, name, in, &s);
	if (out && fclose(f) != 0) die("error writing %s", out);
	if (hdr) {
		f = fopen(hdr, "w");
		if (!f) die("cannot write %s", hdr);
		emit_header(f, name, in, &s, arena, how);
		if (fclose(f) != 0) die("error writing %s", hdr);
	}
	free(pp);
	free(dp);
	return 0;
}
