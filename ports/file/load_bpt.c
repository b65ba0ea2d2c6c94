/* .bpt (Bezier) and .cpt (Coons) patch files, see file.h. Line oriented: a
** count line, then per patch a header line and 16 lines of exactly three numbers.
** Blank lines and '#' comment lines are skipped anywhere. */
#include <stdlib.h>
#include <string.h>
#include "file_impl.h"

/* Next line with content; comments and blank lines skipped. */
static int next_line(pl_text *t, const char **s, const char **e)
{
	while (pl_text_line(t, s, e)) {
		const char *p = *s, *ts, *te;
		if (!pl_text_token(&p, *e, &ts, &te) || *ts == '#')
			continue;
		return 1;
	}
	return 0;
}

static int quote_len(const char *s, const char *e)
{
	return e - s > 40 ? 40 : (int)(e - s);
}

/* The patch header: "3 3" (Bezier) or "coons". */
static int header(pl_text *t, const char *s, const char *e, int coons, size_t k, size_t n)
{
	const char *p = s, *ts, *te;
	unsigned nt = pl_text_count(s, e);
	long a, b;
	pl_text_token(&p, e, &ts, &te);
	if (coons) {
		if (nt == 1 && te - ts == 5 && memcmp(ts, "coons", 5) == 0)
			return 0;
		return pl_text_fail(t, PL_ERR_PARSE, "patch %zu of %zu: expected the header 'coons', got '%.*s'",
		                    k + 1, n, quote_len(s, e), s);
	}
	if (nt == 2 && pl_text_int(ts, te, &a) == 0) {
		const char *us, *ue;
		pl_text_token(&p, e, &us, &ue);
		if (pl_text_int(us, ue, &b) == 0) {
			if (a == 3 && b == 3)
				return 0;
			return pl_text_fail(t, PL_ERR_UNSUPPORTED,
			                    "patch %zu of %zu: degrees %ld %ld (only bicubic '3 3' is supported)",
			                    k + 1, n, a, b);
		}
	}
	return pl_text_fail(t, PL_ERR_PARSE, "patch %zu of %zu: expected the degrees '3 3', got '%.*s'",
	                    k + 1, n, quote_len(s, e), s);
}

int pl_file_parse_patches(pl_file_scene *fs, pl_text *t, int coons)
{
	static const char *const axis[3] = { "x coordinate", "y coordinate", "z coordinate" };
	struct pl_file_impl *im = fs->impl;
	const char *s, *e, *p, *ts, *te;
	pl_fobj *o;
	long count;
	size_t n, k;
	int err;

	if (!next_line(t, &s, &e))
		return pl_text_fail_at(t, pl_text_eof_line(t), PL_ERR_PARSE,
		                       "empty file: expected the number of patches");
	p = s;
	pl_text_token(&p, e, &ts, &te);
	if (pl_text_count(s, e) != 1 || pl_text_int(ts, te, &count) || count < 0)
		return pl_text_fail(t, PL_ERR_PARSE, "expected the number of patches, got '%.*s'",
		                    quote_len(s, e), s);
	if ((unsigned long)count > (unsigned long)(PL_MAX_PRIMS - im->nprims))
		return pl_text_fail(t, PL_ERR_RANGE,
		                    "%ld patches: too many primitives (at most %d in a scene, %lu before this file)",
		                    count, PL_MAX_PRIMS, (unsigned long)im->nprims);
	n = (size_t)count;
	o = pl_file_new_obj(fs, t->name, 0);
	if (!o)
		return pl_text_fail(t, PL_ERR_NOMEM, "out of memory");
	o->coons = coons;
	for (k = 0; k < n; k++) {
		int i;
		if (!next_line(t, &s, &e))
			return pl_text_fail_at(t, pl_text_eof_line(t), PL_ERR_PARSE,
			                       "unexpected end of file: %zu of %zu patches read (truncated file or wrong patch count)",
			                       k, n);
		err = header(t, s, e, coons, k, n);
		if (err)
			return err;
		if (pl_file_grow((void **)&o->pt, &o->cappt, k + 1, sizeof *o->pt))
			return pl_text_fail(t, PL_ERR_NOMEM, "out of memory");
		for (i = 0; i < 16; i++) {
			double *v = o->pt[k][i / 4][i % 4];
			unsigned nt, c;
			if (!next_line(t, &s, &e))
				return pl_text_fail_at(t, pl_text_eof_line(t), PL_ERR_PARSE,
				                       "unexpected end of file: patch %zu of %zu has %d of 16 points (truncated file)",
				                       k + 1, n, i);
			nt = pl_text_count(s, e);
			if (nt != 3)
				return pl_text_fail(t, PL_ERR_PARSE,
				                    "patch %zu of %zu, point %d: expected 3 numbers 'x y z', got %u",
				                    k + 1, n, i + 1, nt);
			p = s;
			for (c = 0; c < 3; c++) {
				pl_text_token(&p, e, &ts, &te);
				err = pl_text_coord(t, ts, te, axis[c], &v[c]);
				if (err)
					return err;
			}
		}
		o->npt = k + 1;
	}
	if (next_line(t, &s, &e))
		return pl_text_fail(t, PL_ERR_PARSE,
		                    "data after the last of %zu patches (wrong patch count?)", n);
	im->nprims += (uint32_t)n;
	return 0;
}
