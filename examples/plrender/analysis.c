/* plrender's surface analysis: the options (--analysis MODE, --range, --pull,
** --draft, --lines, --stripe, --bands, --cont-tol, --border-px, --pct,
** --no-legend, --analysis-out), their conversion from world units to the core's
** pl_analysis, and the capture of the raw values into a PFM. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "plrender.h"

static int parse_doubles(const char *opt, const char *s, double *v, int n, const char *form)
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

int plr_opt_analysis(plr_opts *o, const char *opt, const char *a)
{
	int m = pl_analysis_find(a), i;
	char list[256] = "";
	if (m >= 0) {
		o->ana.mode = m;
		return 0;
	}
	for (i = 0; i < PL_ANALYSIS_COUNT; i++) {
		strncat(list, i ? "|" : "", sizeof list - strlen(list) - 1);
		strncat(list, pl_analysis_name((pl_analysis_mode)i), sizeof list - strlen(list) - 1);
	}
	plr_error("%s: unknown analysis '%s' (expected %s)", opt, a, list);
	return -1;
}

int plr_opt_range(plr_opts *o, const char *opt, const char *a)
{
	if (parse_doubles(opt, a, o->ana.range, 2, "LO,HI"))
		return -1;
	if (!(o->ana.range[0] < o->ana.range[1]) || fabs(o->ana.range[0]) > 1e9 ||
	    fabs(o->ana.range[1]) > 1e9) {
		plr_error("%s: '%s' needs LO < HI, both within +-1e9", opt, a);
		return -1;
	}
	o->ana.have_range = 1;
	return 0;
}

static int nonzero_dir(const char *opt, const char *a, double v[3])
{
	if (parse_doubles(opt, a, v, 3, "X,Y,Z"))
		return -1;
	if (v[0] == 0 && v[1] == 0 && v[2] == 0) {
		plr_error("%s: the direction must not be zero", opt);
		return -1;
	}
	return 0;
}

int plr_opt_pull(plr_opts *o, const char *opt, const char *a)
{
	o->ana.have_pull = 1;
	return nonzero_dir(opt, a, o->ana.pull);
}

int plr_opt_lines(plr_opts *o, const char *opt, const char *a)
{
	o->ana.have_lines = 1;
	return nonzero_dir(opt, a, o->ana.lines);
}

static int positive(const char *opt, const char *a, double lo, double hi, double *v)
{
	if (parse_doubles(opt, a, v, 1, "a number"))
		return -1;
	if (!(*v > lo && *v < hi)) {
		plr_error("%s: %s is outside (%g, %g)", opt, a, lo, hi);
		return -1;
	}
	return 0;
}

int plr_opt_draft(plr_opts *o, const char *opt, const char *a)
{
	return positive(opt, a, 0, 90, &o->ana.draft);
}

int plr_opt_stripe(plr_opts *o, const char *opt, const char *a)
{
	return positive(opt, a, 0, 1e9, &o->ana.stripe);
}

int plr_opt_border_px(plr_opts *o, const char *opt, const char *a)
{
	return positive(opt, a, 0, 64, &o->ana.border_px);
}

int plr_opt_bands(plr_opts *o, const char *opt, const char *a)
{
	double v;
	if (positive(opt, a, 0, 257, &v))
		return -1;
	if (v != floor(v)) {
		plr_error("%s: '%s' is not a whole number", opt, a);
		return -1;
	}
	o->ana.bands = (unsigned)v;
	return 0;
}

int plr_opt_pct(plr_opts *o, const char *opt, const char *a)
{
	double v;
	if (parse_doubles(opt, a, &v, 1, "a whole number") || v != floor(v) || v < 1 || v > 40) {
		plr_error("%s: '%s' must be a whole number of percent in [1, 40]", opt, a);
		return -1;
	}
	o->ana.pct = (unsigned)v;
	o->ana.have_pct = 1;
	return 0;
}

int plr_opt_cont_tol(plr_opts *o, const char *opt, const char *a)
{
	double *t = o->ana.tol;
	if (parse_doubles(opt, a, t, 3, "G0,G1DEG,G2"))
		return -1;
	if (!(t[0] > 0 && t[0] < 1e9 && t[1] > 0 && t[1] < 90 && t[2] > 0 && t[2] < 1000)) {
		plr_error("%s: '%s' needs G0 > 0 (world units), 0 < G1 < 90 (degrees), 0 < G2 < 1000 (relative)",
		          opt, a);
		return -1;
	}
	return 0;
}

int plr_opt_no_legend(plr_opts *o, const char *opt, const char *a)
{
	(void)opt;
	(void)a;
	o->ana.no_legend = 1;
	return 0;
}

int plr_opt_analysis_out(plr_opts *o, const char *opt, const char *a)
{
	size_t n = strlen(a);
	if (n < 5 || (strcmp(a + n - 4, ".pfm") != 0 && strcmp(a + n - 4, ".PFM") != 0)) {
		plr_error("%s: '%s': the raw values are written as a .pfm file", opt, a);
		return -1;
	}
	o->ana.out = a;
	return 0;
}

/* world Q32.32, saturated */
static int64_t q32(double v)
{
	double s = v * 4294967296.0;
	if (s >= 9.2e18) return INT64_MAX;
	if (s <= -9.2e18) return INT64_MIN + 1;
	return (int64_t)llround(s);
}

int plr_analysis_setup(const plr_opts *o, const pl_file_scene *fs, pl_analysis *an)
{
	const plr_analysis *p = &o->ana;
	int k;
	pl_analysis_default(an, (pl_analysis_mode)p->mode);
	if (!p->mode) {
		if (p->out)
			plr_error("warning: --analysis-out without --analysis: nothing to write");
		return 0;
	}
	/* the file port's scale is a power of two: working = world * 2^k */
	frexp(fs->scale, &k);
	an->unit_log2 = k - 1;
	if (p->have_range) {
		an->lo = q32(p->range[0]);
		an->hi = q32(p->range[1]);
	}
	if (p->have_pct)
		an->pct = p->pct;
	if (p->have_lines && pl_file_dir_to_working(fs, p->lines, &an->lines)) {
		plr_error("--lines: bad direction");
		return -1;
	}
	if (p->have_pull && pl_file_dir_to_working(fs, p->pull, &an->pull)) {
		plr_error("--pull: bad direction");
		return -1;
	}
	if (p->draft > 0)
		an->draft_deg = (pl_q16)lround(p->draft * 65536.0);
	if (p->stripe > 0)
		an->stripe = q32(p->stripe);
	an->bands = p->bands;
	if (p->tol[0] > 0) {
		an->g0 = q32(p->tol[0]);
		an->g1_deg = (pl_q16)lround(p->tol[1] * 65536.0);
		an->g2 = (pl_q16)lround(p->tol[2] * 65536.0);
	}
	if (p->border_px > 0)
		an->line_px = (pl_q16)lround(p->border_px * 65536.0);
	an->legend = !p->no_legend;
	if (pl_analysis_check(an)) {
		plr_error("--analysis: a parameter is out of range");
		return -1;
	}
	return 0;
}

/* ---- raw values ---- */

static void cap_line(void *ctx, int32_t y, const pl_aux_line *line)
{
	plr_ana_cap *c = ctx;
	int32_t x, w;
	if (c->next)
		c->next(c->next_ctx, y, line);
	if (!c->value || y < 0 || y >= c->height || !line)
		return;
	w = line->width < c->width ? line->width : c->width;
	for (x = 0; x < w; x++) {
		int64_t v = line->value ? line->value[x] : PL_ANALYSIS_NONE;
		float f = v == PL_ANALYSIS_NONE ? NAN
		        : v == INT64_MAX ? INFINITY
		        : v == INT64_MIN + 1 ? -INFINITY : (float)((double)v / 4294967296.0);
		c->value[(size_t)y * (size_t)c->width + (size_t)x] = f;
	}
}

int plr_ana_cap_init(plr_ana_cap *c, const plr_opts *o, pl_render_opts *ro)
{
	size_t n = (size_t)o->width * (size_t)o->height, i;
	memset(c, 0, sizeof *c);
	if (!o->ana.mode || !o->ana.out)
		return 0;
	c->width = o->width;
	c->height = o->height;
	if (!(c->value = malloc(n * sizeof *c->value)))
		return PL_ERR_NOMEM;
	for (i = 0; i < n; i++)
		c->value[i] = NAN;
	c->next = ro->aux;
	c->next_ctx = ro->aux_ctx;
	ro->aux = cap_line;
	ro->aux_ctx = c;
	return 0;
}

int plr_ana_cap_write(const plr_ana_cap *c, const plr_opts *o)
{
	pl_file_msg msg;
	int err;
	if (!c->value)
		return 0;
	err = pl_file_write_pfm(o->ana.out, c->width, c->height, c->value, &msg);
	if (err)
		plr_error("%s", msg.text);
	return err;
}

void plr_ana_cap_free(plr_ana_cap *c)
{
	free(c->value);
	memset(c, 0, sizeof *c);
}
