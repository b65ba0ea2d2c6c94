/* plrender's command line: one table row per option (name, argument, help,
** handler). To add an option (--aa, --band, --tol, --port ...): a field in
** plr_opts, its default in set_defaults(), a handler and a row in `options`;
** --help lists it from the table. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "plrender.h"

const char *plr_progname = "plrender";

void plr_error(const char *fmt, ...)
{
	va_list ap;
	fprintf(stderr, "%s: ", plr_progname);
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fputc('\n', stderr);
}

/* ---- value parsers: 0, or -1 after printing what was wrong ---- */

static int parse_double(const char *opt, const char *s, double *v)
{
	char *end;
	if (!*s)
		goto bad;
	*v = strtod(s, &end);
	if (*end || !isfinite(*v))
		goto bad;
	return 0;
bad:
	plr_error("%s: bad number '%s'", opt, s);
	return -1;
}

static int parse_uint(const char *opt, const char *s, unsigned long lo, unsigned long hi,
                      unsigned long *v)
{
	char *end;
	if (*s < '0' || *s > '9')
		goto bad;
	*v = strtoul(s, &end, 10);
	if (*end)
		goto bad;
	if (*v < lo || *v > hi) {
		plr_error("%s: %s is out of range (%lu to %lu)", opt, s, lo, hi);
		return -1;
	}
	return 0;
bad:
	plr_error("%s: bad number '%s' (expected a whole number)", opt, s);
	return -1;
}

/* n comma-separated numbers. */
static int parse_list(const char *opt, const char *s, double *v, int n, const char *form)
{
	int i;
	const char *p = s;
	for (i = 0; i < n; i++) {
		char *end;
		if (!*p || *p == ',')
			goto bad;
		v[i] = strtod(p, &end);
		if (end == p || !isfinite(v[i]))
			goto bad;
		if (i < n - 1 ? *end != ',' : *end != '\0')
			goto bad;
		p = end + 1;
	}
	return 0;
bad:
	plr_error("%s: bad value '%s' (expected %s)", opt, s, form);
	return -1;
}

/* One of names[] (NULL-terminated); its index in *v. */
static int parse_name(const char *opt, const char *s, const char *const *names, int *v)
{
	int i;
	char list[256] = "";
	for (i = 0; names[i]; i++)
		if (strcmp(names[i], s) == 0) {
			*v = i;
			return 0;
		}
	for (i = 0; names[i]; i++) {
		strncat(list, i ? "|" : "", sizeof list - strlen(list) - 1);
		strncat(list, names[i], sizeof list - strlen(list) - 1);
	}
	plr_error("%s: unknown value '%s' (expected %s)", opt, s, list);
	return -1;
}

static int has_ext(const char *path, const char *ext)
{
	size_t n = strlen(path), m = strlen(ext), i;
	if (n <= m)
		return 0;
	for (i = 0; i < m; i++) {
		char c = path[n - m + i];
		if (c >= 'A' && c <= 'Z')
			c = (char)(c - 'A' + 'a');
		if (c != ext[i])
			return 0;
	}
	return 1;
}

/* ---- handlers ---- */

static int opt_out(plr_opts *o, const char *opt, const char *a)
{
	if (!has_ext(a, ".png") && !has_ext(a, ".ppm")) {
		plr_error("%s: '%s': the image must be a .png or .ppm file", opt, a);
		return -1;
	}
	o->out = a;
	return 0;
}

static int opt_size(plr_opts *o, const char *opt, const char *a)
{
	char *x, *end;
	unsigned long w, h;
	if (*a < '0' || *a > '9')
		goto bad;
	w = strtoul(a, &x, 10);
	if (*x != 'x' && *x != 'X')
		goto bad;
	if (x[1] < '0' || x[1] > '9')
		goto bad;
	h = strtoul(x + 1, &end, 10);
	if (*end)
		goto bad;
	if (w == 0 || h == 0) {
		plr_error("%s: zero-size image '%s'", opt, a);
		return -1;
	}
	if (w > PL_MAX_WIDTH || h > PL_MAX_HEIGHT) {
		plr_error("%s: '%s' is too large (at most %dx%d)", opt, a, PL_MAX_WIDTH, PL_MAX_HEIGHT);
		return -1;
	}
	o->width = (int32_t)w;
	o->height = (int32_t)h;
	o->have_size = 1;
	return 0;
bad:
	plr_error("%s: bad size '%s' (expected WxH, e.g. 320x240)", opt, a);
	return -1;
}

static int opt_eye(plr_opts *o, const char *opt, const char *a)
{
	o->have_eye = 1;
	return parse_list(opt, a, o->eye, 3, "X,Y,Z");
}

static int opt_at(plr_opts *o, const char *opt, const char *a)
{
	o->have_at = 1;
	return parse_list(opt, a, o->at, 3, "X,Y,Z");
}

static int opt_up(plr_opts *o, const char *opt, const char *a)
{
	if (parse_list(opt, a, o->up, 3, "X,Y,Z"))
		return -1;
	if (o->up[0] == 0 && o->up[1] == 0 && o->up[2] == 0) {
		plr_error("%s: the up vector must not be zero", opt);
		return -1;
	}
	o->have_up = 1;
	return 0;
}

static int opt_fov(plr_opts *o, const char *opt, const char *a)
{
	if (parse_double(opt, a, &o->fov))
		return -1;
	if (!(o->fov > 0 && o->fov < 180)) {
		plr_error("%s: %s degrees is outside (0, 180)", opt, a);
		return -1;
	}
	o->have_fov = 1;
	return 0;
}

static int add_light(plr_opts *o, const char *opt, const char *a, int kind)
{
	double *v;
	if (o->nlights >= PL_MAX_LIGHTS) {
		plr_error("%s: too many lights (at most %d)", opt, PL_MAX_LIGHTS);
		return -1;
	}
	v = o->light[o->nlights];
	if (parse_list(opt, a, v, 3, "X,Y,Z"))
		return -1;
	if (kind == PL_LIGHT_DIR && v[0] == 0 && v[1] == 0 && v[2] == 0) {
		plr_error("%s: the direction must not be zero", opt);
		return -1;
	}
	o->light_kind[o->nlights++] = kind;
	return 0;
}

static int opt_light(plr_opts *o, const char *opt, const char *a)
{
	return add_light(o, opt, a, PL_LIGHT_DIR);
}

static int opt_point_light(plr_opts *o, const char *opt, const char *a)
{
	return add_light(o, opt, a, PL_LIGHT_POINT);
}

static int opt_ambient(plr_opts *o, const char *opt, const char *a)
{
	if (parse_double(opt, a, &o->ambient))
		return -1;
	if (o->ambient < 0 || o->ambient > 1) {
		plr_error("%s: %s is outside [0, 1]", opt, a);
		return -1;
	}
	return 0;
}

static int opt_material(plr_opts *o, const char *opt, const char *a)
{
	double *m = o->material;
	int i, commas = 0;
	for (i = 0; a[i]; i++)
		commas += a[i] == ',';
	m[5] = m[6] = 0;
	m[7] = 1;
	if (parse_list(opt, a, m, commas >= 4 && commas <= 7 ? commas + 1 : 5,
	               "R,G,B,KS,N[,T[,RF[,IOR]]]"))
		return -1;
	for (i = 0; i < 7; i++)
		if (i != 4 && (m[i] < 0 || m[i] > 1)) {
			plr_error("%s: R, G, B, KS, T and RF must be in [0, 1] ('%s')", opt, a);
			return -1;
		}
	if (m[4] < 1 || m[4] > 1024) {
		plr_error("%s: N must be in [1, 1024] ('%s')", opt, a);
		return -1;
	}
	if (m[7] < 1 || m[7] > 16) {
		plr_error("%s: IOR must be in [1, 16] ('%s')", opt, a);
		return -1;
	}
	return 0;
}

static int opt_reflect(plr_opts *o, const char *opt, const char *a)
{
	if (parse_double(opt, a, &o->reflect))
		return -1;
	if (o->reflect < 0 || o->reflect > 1) {
		plr_error("%s: %s is outside [0, 1]", opt, a);
		return -1;
	}
	return 0;
}

static int opt_ior(plr_opts *o, const char *opt, const char *a)
{
	if (parse_double(opt, a, &o->ior))
		return -1;
	if (!(o->ior >= 1 && o->ior <= 16)) {
		plr_error("%s: %s is outside [1, 16]", opt, a);
		return -1;
	}
	return 0;
}

static int opt_shadows(plr_opts *o, const char *opt, const char *a)
{
	if (strcmp(a, "none") == 0) {
		o->shadows = NULL;
		return 0;
	}
	if ((o->shadows = pl_shadows_find(a)) != NULL)
		return 0;
	plr_error("%s: unknown value '%s' (expected williams|volume|none)", opt, a);
	return -1;
}

static int opt_shadow_map(plr_opts *o, const char *opt, const char *a)
{
	unsigned long w, h;
	char *x, *end;
	if (*a < '0' || *a > '9')
		goto bad;
	w = strtoul(a, &x, 10);
	if ((*x != 'x' && *x != 'X') || x[1] < '0' || x[1] > '9')
		goto bad;
	h = strtoul(x + 1, &end, 10);
	if (*end)
		goto bad;
	if (w < 1 || h < 1 || w > PL_MAX_WIDTH || h > PL_MAX_HEIGHT) {
		plr_error("%s: '%s' is out of range (1x1 to %dx%d)", opt, a, PL_MAX_WIDTH, PL_MAX_HEIGHT);
		return -1;
	}
	o->shadow_w = (int32_t)w;
	o->shadow_h = (int32_t)h;
	return 0;
bad:
	plr_error("%s: bad size '%s' (expected WxH, e.g. 512x512)", opt, a);
	return -1;
}

static int opt_shadow_bias(plr_opts *o, const char *opt, const char *a)
{
	if (parse_double(opt, a, &o->shadow_bias))
		return -1;
	if (o->shadow_bias < 0) {
		plr_error("%s: %s is negative", opt, a);
		return -1;
	}
	return 0;
}

static int opt_pcf(plr_opts *o, const char *opt, const char *a)
{
	unsigned long v;
	if (parse_uint(opt, a, 1, 15, &v))
		return -1;
	o->pcf = (uint32_t)v;
	return 0;
}

static int opt_depth(plr_opts *o, const char *opt, const char *a)
{
	unsigned long v;
	if (parse_uint(opt, a, 0, 16, &v))
		return -1;
	o->depth = (uint32_t)v;
	return 0;
}

static int opt_algo(plr_opts *o, const char *opt, const char *a)
{
	char list[256] = "";
	unsigned i;
	const pl_method *m;
	o->method = pl_method_find(a);
	if (o->method)
		return 0;
	for (i = 0; (m = pl_method_at(i)) != NULL; i++) {
		strncat(list, i ? "|" : "", sizeof list - strlen(list) - 1);
		strncat(list, pl_method_name(m), sizeof list - strlen(list) - 1);
	}
	plr_error("%s: unknown method '%s' (this build has %s)", opt, a, list);
	return -1;
}

static int opt_dice(plr_opts *o, const char *opt, const char *a)
{
	unsigned long v;
	if (parse_uint(opt, a, 1, 1024, &v))
		return -1;
	o->dice = (uint32_t)v;
	return 0;
}

static int opt_aa(plr_opts *o, const char *opt, const char *a)
{
	unsigned long v;
	if (parse_uint(opt, a, 1, 64, &v))
		return -1;
	o->aa = (uint32_t)v;
	return 0;
}

static int opt_band(plr_opts *o, const char *opt, const char *a)
{
	unsigned long v;
	if (parse_uint(opt, a, 1, 4096, &v))
		return -1;
	o->band = (uint32_t)v;
	return 0;
}

static int opt_tol(plr_opts *o, const char *opt, const char *a)
{
	if (parse_double(opt, a, &o->tol_deg))
		return -1;
	if (!(o->tol_deg > 0 && o->tol_deg <= 90)) {
		plr_error("%s: %s degrees is outside (0, 90]", opt, a);
		return -1;
	}
	return 0;
}

static int opt_blend_order(plr_opts *o, const char *opt, const char *a)
{
	unsigned long v;
	if (parse_uint(opt, a, 1, 5, &v))
		return -1;
	if (v != 1 && v != 3 && v != 5) {
		plr_error("%s: the order is 1, 3 or 5 (got %s)", opt, a);
		return -1;
	}
	o->blend_order = (uint32_t)v;
	return 0;
}

static int opt_curves(plr_opts *o, const char *opt, const char *a)
{
	unsigned long v;
	if (parse_uint(opt, a, 1, 30, &v))
		return -1;
	o->curves = (uint32_t)v;
	return 0;
}

static const char *const shade_names[] = { "default", "flat", "gouraud", "phong", "exact", NULL };
static const char *const order_names[] = { "raster", "interlaced", "interlaced-bottom", NULL };
static const char *const dither_names[] = { "default", "none", "ordered", "diffuse", NULL };

static int opt_shade(plr_opts *o, const char *opt, const char *a)
{
	int v;
	if (parse_name(opt, a, shade_names, &v))
		return -1;
	o->shading = (pl_shading)v;
	return 0;
}

static int opt_order(plr_opts *o, const char *opt, const char *a)
{
	int v;
	if (parse_name(opt, a, order_names, &v))
		return -1;
	o->order = (pl_order)v;
	return 0;
}

static int opt_format(plr_opts *o, const char *opt, const char *a)
{
	char list[256] = "";
	int i;
	if (pl_format_parse(a, &o->format) == 0)
		return 0;
	for (i = 0; i < PL_FMT_COUNT; i++) {
		strncat(list, i ? "|" : "", sizeof list - strlen(list) - 1);
		strncat(list, pl_format_name((pl_format)i), sizeof list - strlen(list) - 1);
	}
	plr_error("%s: unknown pixel format '%s' (expected %s)", opt, a, list);
	return -1;
}

static int opt_dither(plr_opts *o, const char *opt, const char *a)
{
	int v;
	if (parse_name(opt, a, dither_names, &v))
		return -1;
	o->dither = (pl_dither)v;
	return 0;
}

static int opt_id_out(plr_opts *o, const char *opt, const char *a)
{
	(void)opt;
	o->id_out = a;
	return 0;
}

static int opt_normal_out(plr_opts *o, const char *opt, const char *a)
{
	(void)opt;
	o->normal_out = a;
	return 0;
}

static int opt_repeat(plr_opts *o, const char *opt, const char *a)
{
	unsigned long v;
	if (parse_uint(opt, a, 1, 1000000, &v))
		return -1;
	o->repeat = (unsigned)v;
	return 0;
}

static int opt_stats(plr_opts *o, const char *opt, const char *a)
{
	(void)opt;
	(void)a;
	o->stats = 1;
	return 0;
}

static int opt_progress(plr_opts *o, const char *opt, const char *a)
{
	(void)a;
	o->progress = strcmp(opt, "--progress") == 0;
	return 0;
}

/* Handlers that print and stop: they return 1. */
static int opt_help(plr_opts *o, const char *opt, const char *a);

const char *plr_port_help;

static int opt_port(plr_opts *o, const char *opt, const char *a)
{
	(void)opt;
	o->port = a;
	return 0;
}
static int opt_version(plr_opts *o, const char *opt, const char *a)
{
	(void)o;
	(void)opt;
	(void)a;
	printf("plrender %s\n", PL_VERSION);
	return 1;
}

typedef struct plr_option {
	const char *name;     /* "--size" */
	const char *alias;    /* "-o", or NULL */
	const char *arg;      /* what the argument looks like, NULL for a flag */
	const char *help;
	int (*set)(plr_opts *o, const char *opt, const char *arg);
} plr_option;

static const plr_option options[] = {
	{ "--output", "-o", "FILE", "write the picture (.png or .ppm)", opt_out },
	{ "--size", NULL, "WxH", "image size in pixels (default 320x240)", opt_size },
	{ "--port", NULL, "SPEC", "also send the frame to a device (syntax below)", opt_port },
	{ "--eye", NULL, "X,Y,Z", "eye position (world units; default: fitted)", opt_eye },
	{ "--at", NULL, "X,Y,Z", "point looked at (default: the scene's centre)", opt_at },
	{ "--up", NULL, "X,Y,Z", "up direction (default 0,0,1)", opt_up },
	{ "--fov", NULL, "DEG", "vertical field of view (default 35)", opt_fov },
	{ "--light", NULL, "X,Y,Z", "direction towards a light, repeatable (default 1,-2,2)", opt_light },
	{ "--point-light", NULL, "X,Y,Z", "a point light's position, repeatable", opt_point_light },
	{ "--ambient", NULL, "K", "ambient illumination in [0, 1] (default 0.2)", opt_ambient },
	{ "--material", NULL, "R,G,B,KS,N[,T[,RF[,IOR]]]", "default material: T transmission, RF mirror reflection, IOR index of refraction (0.8,0.8,0.8,0.3,20,0,0,1; OBJ materials win)", opt_material },
	{ "--reflect", NULL, "K", "mirror reflection of every material, OBJ ones too (raytrace)", opt_reflect },
	{ "--ior", NULL, "N", "index of refraction of every material, OBJ ones too (raytrace)", opt_ior },
	{ "--algo", NULL, "NAME", "visible-surface method (default: the best for the scene)", opt_algo },
	{ "--dice", NULL, "N", "patches diced N x N for polygon methods (default 8)", opt_dice },
	{ "--aa", NULL, "N", "antialiasing, N samples' worth of coverage per pixel (default 1 = off)", opt_aa },
	{ "--shadows", NULL, "KIND", "williams|volume|none: shadow maps or per-line shadow volumes (raytrace: shadow rays)", opt_shadows },
	{ "--shadow-map", NULL, "WxH", "williams: depth-view size per light (default 512x512)", opt_shadow_map },
	{ "--shadow-bias", NULL, "B", "world units a point must lie behind the lit surface (default: automatic)", opt_shadow_bias },
	{ "--pcf", NULL, "N", "williams: N x N percentage-closer filtering (default 1 = off)", opt_pcf },
	{ "--depth", NULL, "N", "raytrace: levels of reflected and refracted rays (default 0)", opt_depth },
	{ "--band", NULL, "K", "warnock: subdivide bands of K lines, streamed in order (default: the whole frame, halved while its faces overflow)", opt_band },
	{ "--tol", NULL, "DEG", "hybrid: bound on the normal error blending adds (default 0.1); blinn: angular increment (default 8)", opt_tol },
	{ "--blend-order", NULL, "N", "blend, hybrid: order of the blending functions, 1|3|5 (default 3, hybrid 5)", opt_blend_order },
	{ "--curves", NULL, "N", "whitted: interior curves per patch and direction (default 3)", opt_curves },
	{ "--shade", NULL, "MODE", "flat|gouraud|phong|exact (default exact for patches, gouraud for polygons)", opt_shade },
	{ "--order", NULL, "ORDER", "raster|interlaced|interlaced-bottom line order (default raster)", opt_order },
	{ "--format", NULL, "NAME", "pixel format of the frame (default rgb888)", opt_format },
	{ "--dither", NULL, "MODE", "none|ordered|diffuse (default ordered below 24 bits)", opt_dither },
	{ "--analysis", NULL, "MODE", "gauss|mean|kmin|kmax|radius|zebra|highlight|isophote|draft|continuity: surface analysis in false colour", plr_opt_analysis },
	{ "--range", NULL, "LO,HI", "analysis: colour range in the mode's world units (default: percentiles, see --pct)", plr_opt_range },
	{ "--pct", NULL, "P", "analysis: automatic range from the P-th to the (100-P)-th percentile (default 5)", plr_opt_pct },
	{ "--pull", NULL, "X,Y,Z", "draft: pull direction (default: up in the picture)", plr_opt_pull },
	{ "--draft", NULL, "DEG", "draft: bands split at +-DEG (default 3)", plr_opt_draft },
	{ "--lines", NULL, "X,Y,Z", "zebra, highlight: direction of the light lines (default: horizontal in the picture; z)", plr_opt_lines },
	{ "--stripe", NULL, "V", "zebra: stripe period in degrees (default 15); highlight: line spacing, world units (default: radius / 3)", plr_opt_stripe },
	{ "--bands", NULL, "N", "isophote: bands of n.L over the range (default 20)", plr_opt_bands },
	{ "--cont-tol", NULL, "G0,G1,G2", "continuity: gap (world units), normal jump (degrees), relative curvature jump", plr_opt_cont_tol },
	{ "--border-px", NULL, "PX", "continuity: half width of the border lines in pixels (default 1.25)", plr_opt_border_px },
	{ "--no-legend", NULL, NULL, "analysis: no legend bar in the picture", plr_opt_no_legend },
	{ "--analysis-out", NULL, "FILE", "analysis: raw value per pixel as a one-channel PFM (NaN: nothing)", plr_opt_analysis_out },
	{ "--id-out", NULL, "FILE", "16-bit PGM of 1 + the visible primitive (0 = background)", opt_id_out },
	{ "--normal-out", NULL, "FILE", "16-bit PPM of the eye-space normal, (n + 1) / 2 * 65535", opt_normal_out },
	{ "--repeat", NULL, "N", "render the frame N times (benchmarks)", opt_repeat },
	{ "--stats", NULL, NULL, "print one key=value line about the last frame on stderr", opt_stats },
	{ "--progress", NULL, NULL, "show a progress bar on stderr (default: when it is a terminal)", opt_progress },
	{ "--no-progress", NULL, NULL, "never show the progress bar", opt_progress },
	{ "--help", "-h", NULL, "this text", opt_help },
	{ "--version", "-V", NULL, "print the version", opt_version },
};
#define NOPTIONS (sizeof options / sizeof options[0])

static int opt_help(plr_opts *o, const char *opt, const char *a)
{
	size_t i;
	unsigned k;
	const pl_method *m;
	(void)o;
	(void)opt;
	(void)a;
	printf("usage: plrender [SCENE...] [options]\n"
	       "Renders bicubic patches (.bpt Bezier, .cpt Coons) and polygon meshes (.obj)\n"
	       "in fixed point, scan line by scan line. Several files make one scene; without\n"
	       "a SCENE, or with SCENE 'teapot', the built-in Utah teapot is drawn.\n\noptions:\n");
	for (i = 0; i < NOPTIONS; i++) {
		char left[48];
		snprintf(left, sizeof left, "%s%s%s%s%s", options[i].alias ? options[i].alias : "",
		         options[i].alias ? ", " : "", options[i].name, options[i].arg ? " " : "",
		         options[i].arg ? options[i].arg : "");
		printf("  %-26s %s\n", left, options[i].help);
	}
	printf("\nmethods:");
	for (k = 0; (m = pl_method_at(k)) != NULL; k++)
		printf(" %s", pl_method_name(m));
	printf("\nformats:");
	for (k = 0; k < PL_FMT_COUNT; k++)
		printf(" %s", pl_format_name((pl_format)k));
	if (plr_port_help)
		printf("\n\n--port SPEC (without --size the image takes the device's size):\n%s",
		       plr_port_help);
	printf("\n\nExit status: 0 on success, 1 when a file or the render fails, 2 for a bad\n"
	       "command line. Errors are one line on stderr.\n");
	return 1;
}

static void set_defaults(plr_opts *o)
{
	memset(o, 0, sizeof *o);
	o->width = 320;
	o->height = 240;
	o->ambient = 0.2;
	o->material[0] = o->material[1] = o->material[2] = 0.8;
	o->material[3] = 0.3;
	o->material[4] = 20;
	o->material[7] = 1;
	o->reflect = o->ior = -1;
	o->method = NULL;
	o->dice = 8;
	o->aa = 1;
	o->shading = PL_SHADE_DEFAULT;
	o->order = PL_ORDER_RASTER;
	o->format = PL_FMT_RGB888;
	o->dither = PL_DITHER_DEFAULT;
	o->repeat = 1;
	o->progress = -1;
}

static const plr_option *find(const char *name, size_t len)
{
	size_t i;
	for (i = 0; i < NOPTIONS; i++) {
		const plr_option *p = &options[i];
		if ((strlen(p->name) == len && strncmp(p->name, name, len) == 0) ||
		    (p->alias && strlen(p->alias) == len && strncmp(p->alias, name, len) == 0))
			return p;
	}
	return NULL;
}

int plr_parse_args(int argc, char **argv, plr_opts *o)
{
	int i, only_files = 0;
	set_defaults(o);
	o->scenes = malloc(sizeof *o->scenes * (size_t)(argc > 0 ? argc : 1));
	if (!o->scenes) {
		plr_error("out of memory");
		return PLR_EXIT_FAIL;
	}
	for (i = 1; i < argc; i++) {
		const char *a = argv[i], *eq, *val;
		const plr_option *p;
		size_t len;
		int r;
		if (only_files || a[0] != '-' || a[1] == '\0') {
			o->scenes[o->nscenes++] = a;
			continue;
		}
		if (strcmp(a, "--") == 0) {
			only_files = 1;
			continue;
		}
		/* --name=value or --name value */
		eq = strncmp(a, "--", 2) == 0 ? strchr(a, '=') : NULL;
		len = eq ? (size_t)(eq - a) : strlen(a);
		p = find(a, len);
		if (!p) {
			plr_error("unknown option '%.*s' (see plrender --help)", (int)len, a);
			return PLR_EXIT_USAGE;
		}
		if (p->arg) {
			if (eq) {
				val = eq + 1;
			} else if (i + 1 < argc && strncmp(argv[i + 1], "--", 2) != 0) {
				/* (a value may start with one '-': --eye -3,2,1) */
				val = argv[++i];
			} else {
				plr_error("option %s needs an argument (%s)", p->name, p->arg);
				return PLR_EXIT_USAGE;
			}
		} else {
			if (eq) {
				plr_error("option %s takes no argument", p->name);
				return PLR_EXIT_USAGE;
			}
			val = NULL;
		}
		{
			char typed[64];   /* messages name the option as it was typed */
			snprintf(typed, sizeof typed, "%.*s", (int)len, a);
			r = p->set(o, typed, val);
		}
		if (r < 0)
			return PLR_EXIT_USAGE;
		if (r > 0)
			return PLR_EXIT_OK;
	}
	return PLR_GO;
}

void plr_opts_free(plr_opts *o)
{
	free(o->scenes);
	o->scenes = NULL;
	o->nscenes = 0;
}
