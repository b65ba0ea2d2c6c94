/* scene2c: scene files -> C source of const pl_scene data, for flash.
**
**   scene2c teapot.bpt [more files] -o teapot.c [--header teapot.h] [--name teapot]
**           [--size 320x240 --algo zbuffer [--format rgb565] [--order raster]
**            [--dice 8] [--shading gouraud] [--tol 0.1]]
**
** Loads .bpt, .cpt or .obj files with the file port (patchline/file.h: the same
** loader and working-space transform as plrender) and writes NAME_scene, a const
** pl_scene with its bounds, and the const tables behind it, so a firmware image
** keeps the whole scene in flash. The header declares the scene, its bounds
** (NAME_LO_X ... NAME_HI_Z, Q16.16 working space) and NAME_ARENA_BYTES: with
** --size and --algo, the arena pl_render() needs for that size, method, pixel
** format, emission order, dice, shading and tolerance (pl_render_arena_bytes(), an upper bound, with
** the default view pl_view_fit() and default options); 0 without --algo. An image
** declares its static arena with it at compile time. NAME_ARENA_PEAK is what a
** render of that frame on this host actually held at most (stats.arena_peak, the
** larger of raster and interlaced order): the bound can be far above it for
** methods whose working set depends on the view; an image that sizes its arena
** by the peak renders exactly this scene, view and settings (a different one may
** fail with PL_ERR_NOMEM). A 32-bit target needs no more than a 64-bit host.
*/
#include <ctype.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "patchline.h"
#include "patchline/file.h"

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
                        unsigned long arena, unsigned long peak, const char *how)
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
	fprintf(f, "/* Arena bytes pl_render() needs (%s):\n"
	           "** the bound of pl_render_arena_bytes() and the peak a render held. */\n"
	           "#define %s_ARENA_BYTES %luu\n#define %s_ARENA_PEAK %luu\n\n#endif\n",
	        how, up, arena, up, peak);
}

static const char *argv_dice(long d)
{
	static char b[24];
	snprintf(b, sizeof b, "%ld", d);
	return b;
}

static void usage(void)
{
	fprintf(stderr,
	        "usage: %s FILE... [-o OUT.c] [--header OUT.h] [--name NAME]\n"
	        "       [--size WxH --algo METHOD [--format FMT] [--order raster|interlaced] [--dice N]\n"
	        "        [--shading default|flat|gouraud|phong|exact] [--tol DEGREES]]\n",
	        prog);
	exit(2);
}

/* pl_render_arena_bytes() checks the port like pl_render() does: it needs a line
** operation, though nothing is sent. */
static int no_line(void *ctx, int32_t y, const uint8_t *px, size_t nbytes)
{
	(void)ctx; (void)y; (void)px; (void)nbytes;
	return PL_ERR_UNSUPPORTED;
}

/* Takes a line and drops it (the measuring render). */
static int null_line(void *ctx, int32_t y, const uint8_t *px, size_t nbytes)
{
	(void)ctx; (void)y; (void)px; (void)nbytes;
	return 0;
}

/* Fills *bytes with what pl_render_arena_bytes() says for the default view and
** options of this size, method, format, order and dice, and *peak (if not NULL)
** with the most arena a render in raster and in interlaced order held. */
static int arena_bytes(const pl_scene *s, const char *algo, long w, long h, pl_format fmt,
                       pl_order order, long dice, pl_shading shading, pl_q16 tol_deg,
                       size_t *bytes, size_t *peak)
{
	pl_view v;
	pl_render_opts o;
	pl_port port;
	static const pl_port_ops no_ops = { 0, no_line, 0, 0, 0 };
	static const pl_port_ops count_ops = { 0, null_line, 0, 0, 0 };
	unsigned char *buf;
	int k, err;

	pl_render_opts_default(&o);
	o.method = pl_method_find(algo);
	if (!o.method) die("no method %s in this build", algo);
	if (dice > 0) o.dice = (uint32_t)dice;
	o.shading = shading;
	if (tol_deg) o.tol_deg = tol_deg;
	if (w <= 0 || h <= 0 || w > PL_MAX_WIDTH || h > PL_MAX_HEIGHT) die("%s", "--size out of range");
	pl_view_fit(&v, s, (int32_t)w, (int32_t)h);
	memset(&port, 0, sizeof port);
	port.ops = &no_ops;   /* only format, order and line_buffers matter */
	port.format = fmt;
	port.order = order;
	port.line_buffers = 1;
	err = pl_render_arena_bytes(s, &v, &o, &port, bytes);
	if (err || !peak) return err;
	*peak = 0;
	buf = malloc(*bytes ? *bytes : 1);
	if (!buf) return PL_ERR_NOMEM;
	for (k = 0; k < 2 && !err; k++) {
		pl_arena a;
		pl_stats st;
		port.ops = &count_ops;
		port.order = k ? PL_ORDER_INTERLACED : PL_ORDER_RASTER;
		pl_arena_init(&a, buf, *bytes);
		err = pl_render(s, &v, &o, &port, &a, &st);
		if (!err && st.arena_peak > *peak) *peak = st.arena_peak;
	}
	free(buf);
	return err;
}

int main(int argc, char **argv)
{
	const char *out = 0, *hdr = 0, *name = "scene", *algo = 0;
	const char *paths[64];
	unsigned npaths = 0;
	long w = 0, h = 0, dice = 0;
	size_t arena = 0, peak = 0;
	char how[200] = "not computed: no --algo";
	pl_format fmt = PL_FMT_RGB565;
	pl_order order = PL_ORDER_RASTER;
	pl_shading shading = PL_SHADE_DEFAULT;
	const char *shading_name = "default", *tol_name = "default";
	pl_q16 tol_deg = 0;
	pl_file_scene fs;
	pl_file_msg msg;
	FILE *f;
	int i, err;

	for (i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "-o") && i + 1 < argc) out = argv[++i];
		else if (!strcmp(argv[i], "--header") && i + 1 < argc) hdr = argv[++i];
		else if (!strcmp(argv[i], "--name") && i + 1 < argc) name = argv[++i];
		else if (!strcmp(argv[i], "--algo") && i + 1 < argc) algo = argv[++i];
		else if (!strcmp(argv[i], "--format") && i + 1 < argc) {
			if (pl_format_parse(argv[++i], &fmt) != 0) die("unknown format %s", argv[i]);
		} else if (!strcmp(argv[i], "--order") && i + 1 < argc) {
			i++;
			if (!strcmp(argv[i], "raster")) order = PL_ORDER_RASTER;
			else if (!strcmp(argv[i], "interlaced")) order = PL_ORDER_INTERLACED;
			else die("unknown order %s", argv[i]);
		} else if (!strcmp(argv[i], "--dice") && i + 1 < argc) dice = strtol(argv[++i], 0, 10);
		else if (!strcmp(argv[i], "--tol") && i + 1 < argc) {
			double t = strtod(argv[++i], 0);
			if (!(t > 0 && t < 90)) die("--tol %s: degrees in (0, 90)", argv[i]);
			tol_deg = (pl_q16)(t * 65536.0 + 0.5);
			tol_name = argv[i];
		} else if (!strcmp(argv[i], "--shading") && i + 1 < argc) {
			static const char *const sn[] = { "default", "flat", "gouraud", "phong", "exact" };
			int k;
			i++;
			for (k = 0; k < 5 && strcmp(argv[i], sn[k]); k++) {}
			if (k == 5) die("unknown shading %s", argv[i]);
			shading = (pl_shading)k;
			shading_name = sn[k];
		}
		else if (!strcmp(argv[i], "--size") && i + 1 < argc) {
			if (sscanf(argv[++i], "%ldx%ld", &w, &h) != 2 || w <= 0 || h <= 0) usage();
		} else if (argv[i][0] == '-') usage();
		else if (npaths < sizeof paths / sizeof paths[0]) paths[npaths++] = argv[i];
		else die("%s", "too many input files");
	}
	if (!npaths || (algo && (w <= 0 || h <= 0))) usage();
	for (i = 0; name[i]; i++)
		if (!(isalnum((unsigned char)name[i]) || name[i] == '_') || (i == 0 && isdigit((unsigned char)name[0])))
			die("--name %s is not a C identifier", name);

	err = pl_file_load(&fs, paths, npaths, &msg);
	if (err) die("%s", msg.text);
	if (algo) {
		err = arena_bytes(&fs.scene, algo, w, h, fmt, order, dice, shading, tol_deg, &arena, &peak);
		if (err) die("sizing the arena failed: %s", pl_err_str(err));
		snprintf(how, sizeof how, "--algo %s --size %ldx%ld --format %s --order %s --dice %s --shading %s --tol %s",
		         algo, w, h, pl_format_name(fmt), order == PL_ORDER_RASTER ? "raster" : "interlaced",
		         dice > 0 ? argv_dice(dice) : "default", shading_name, tol_name);
	}

	f = out ? fopen(out, "w") : stdout;
	if (!f) die("cannot write %s", out);
	emit_scene(f, name, paths[0], &fs.scene);
	if (out && fclose(f) != 0) die("error writing %s", out);
	if (hdr) {
		f = fopen(hdr, "w");
		if (!f) die("cannot write %s", hdr);
		emit_header(f, name, paths[0], &fs.scene, (unsigned long)arena, (unsigned long)peak, how);
		if (fclose(f) != 0) die("error writing %s", hdr);
	}
	pl_file_scene_free(&fs);
	return 0;
}
