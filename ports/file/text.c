/* Text handling shared by the loaders: messages, reading files, lines, tokens,
** numbers. Every parser works on a NUL-terminated copy of the whole file that
** holds no other NUL byte, so no scan can run past its end. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "file_impl.h"

static void vmsg(pl_file_msg *msg, const char *prefix, const char *fmt, va_list ap) PL_PRINTF(3, 0);
static int vfail_at(pl_text *t, unsigned long line, int err, const char *fmt, va_list ap) PL_PRINTF(4, 0);

static void vmsg(pl_file_msg *msg, const char *prefix, const char *fmt, va_list ap)
{
	size_t n;
	if (!msg)
		return;
	n = (size_t)snprintf(msg->text, sizeof msg->text, "%s", prefix);
	if (n >= sizeof msg->text)
		return;
	vsnprintf(msg->text + n, sizeof msg->text - n, fmt, ap);
}

int pl_file_fail(pl_file_msg *msg, int err, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vmsg(msg, "", fmt, ap);
	va_end(ap);
	return err;
}

static int vfail_at(pl_text *t, unsigned long line, int err, const char *fmt, va_list ap)
{
	char prefix[PL_FILE_MSG_MAX];
	snprintf(prefix, sizeof prefix, "%s:%lu: ", t->name, line);
	vmsg(t->msg, prefix, fmt, ap);
	return err;
}

int pl_text_fail(pl_text *t, int err, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	err = vfail_at(t, t->line, err, fmt, ap);
	va_end(ap);
	return err;
}

int pl_text_fail_at(pl_text *t, unsigned long line, int err, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	err = vfail_at(t, line, err, fmt, ap);
	va_end(ap);
	return err;
}

void pl_text_init(pl_text *t, const char *name, const char *buf, size_t len, pl_file_msg *msg)
{
	t->name = name;
	t->p = buf;
	t->end = buf + len;
	t->line = 0;
	t->ended_nl = 1;
	t->msg = msg;
}

int pl_text_line(pl_text *t, const char **s, const char **e)
{
	const char *p = t->p, *q;
	if (p >= t->end)
		return 0;
	q = memchr(p, '\n', (size_t)(t->end - p));
	*s = p;
	if (q) {
		t->p = q + 1;
		t->ended_nl = 1;
	} else {
		q = t->end;
		t->p = q;
		t->ended_nl = 0;
	}
	if (q > p && q[-1] == '\r')
		q--;
	*e = q;
	t->line++;
	return 1;
}

unsigned long pl_text_eof_line(const pl_text *t)
{
	return t->line + (t->ended_nl ? 1u : 0u);
}

static int is_space(char c)
{
	return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

int pl_text_token(const char **s, const char *e, const char **ts, const char **te)
{
	const char *p = *s;
	while (p < e && is_space(*p))
		p++;
	if (p >= e) {
		*s = e;
		return 0;
	}
	*ts = p;
	while (p < e && !is_space(*p))
		p++;
	*te = p;
	*s = p;
	return 1;
}

unsigned pl_text_count(const char *s, const char *e)
{
	const char *ts, *te;
	unsigned n = 0;
	while (pl_text_token(&s, e, &ts, &te))
		n++;
	return n;
}

/* At most this many characters of a bad token are quoted. */
#define QUOTE 40

static int quote_len(const char *ts, const char *te)
{
	return te - ts > QUOTE ? QUOTE : (int)(te - ts);
}

int pl_text_double(pl_text *t, const char *ts, const char *te, const char *what, double *v)
{
	char *endp;
	double x;
	/* strtod stops at the whitespace (or NUL) that ends every token, so it
	** never reads past te; anything it leaves inside the token is garbage. */
	if (ts >= te || is_space(*ts))
		return pl_text_fail(t, PL_ERR_PARSE, "missing %s", what);
	errno = 0;
	x = strtod(ts, &endp);
	if (endp != te)
		return pl_text_fail(t, PL_ERR_PARSE, "%s '%.*s' is not a number", what,
		                    quote_len(ts, te), ts);
	if (!isfinite(x))
		return pl_text_fail(t, PL_ERR_RANGE, "%s '%.*s' is not a finite number", what,
		                    quote_len(ts, te), ts);
	*v = x;
	return 0;
}

int pl_text_coord(pl_text *t, const char *ts, const char *te, const char *what, double *v)
{
	int err = pl_text_double(t, ts, te, what, v);
	if (err)
		return err;
	if (fabs(*v) > PL_FILE_MAX_COORD)
		return pl_text_fail(t, PL_ERR_RANGE, "%s '%.*s' is too large (|v| > 1e15)", what,
		                    quote_len(ts, te), ts);
	return 0;
}

int pl_text_int(const char *ts, const char *te, long *v)
{
	int neg = 0;
	long x = 0;
	if (ts < te && (*ts == '-' || *ts == '+')) {
		neg = *ts == '-';
		ts++;
	}
	if (ts >= te)
		return -1;
	for (; ts < te; ts++) {
		if (*ts < '0' || *ts > '9')
			return -1;
		x = x * 10 + (*ts - '0');
		if (x > 2147483647L)
			return -1;
	}
	*v = neg ? -x : x;
	return 0;
}

int pl_file_grow(void **p, size_t *cap, size_t need, size_t size)
{
	size_t n;
	void *q;
	if (need <= *cap)
		return 0;
	n = *cap ? *cap : 16;
	while (n < need) {
		if (n > ((size_t)-1) / 2 / size)
			return PL_ERR_NOMEM;
		n *= 2;
	}
	q = realloc(*p, n * size);
	if (!q)
		return PL_ERR_NOMEM;
	*p = q;
	*cap = n;
	return 0;
}

int pl_file_copy_text(const char *name, const char *text, size_t len, char **buf,
                      pl_file_msg *msg)
{
	char *b;
	const char *z = len ? memchr(text, '\0', len) : NULL;
	*buf = NULL;
	if (z) {
		unsigned long line = 1;
		const char *p;
		for (p = text; p < z; p++)
			line += *p == '\n';
		return pl_file_fail(msg, PL_ERR_PARSE, "%s:%lu: NUL byte (binary file?)", name, line);
	}
	b = malloc(len + 1);
	if (!b)
		return pl_file_fail(msg, PL_ERR_NOMEM, "%s: out of memory", name);
	if (len)
		memcpy(b, text, len);
	b[len] = '\0';
	*buf = b;
	return 0;
}

int pl_file_slurp(const char *path, char **buf, size_t *len, pl_file_msg *msg)
{
	FILE *f;
	char *b = NULL, *z;
	size_t n = 0, cap = 0;
	int err;
	*buf = NULL;
	*len = 0;
	f = fopen(path, "rb");
	if (!f)
		return pl_file_fail(msg, PL_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
	for (;;) {
		size_t got;
		if (pl_file_grow((void **)&b, &cap, n + 65536 + 1, 1)) {
			fclose(f);
			free(b);
			return pl_file_fail(msg, PL_ERR_NOMEM, "%s: out of memory", path);
		}
		got = fread(b + n, 1, cap - n - 1, f);
		n += got;
		if (got == 0)
			break;
	}
	if (ferror(f)) {
		err = errno;
		fclose(f);
		free(b);
		return pl_file_fail(msg, PL_ERR_IO, "%s: cannot read: %s", path,
		                    err ? strerror(err) : "read error");
	}
	fclose(f);
	b[n] = '\0';
	z = memchr(b, '\0', n);
	if (z) {
		unsigned long line = 1;
		const char *p;
		for (p = b; p < z; p++)
			line += *p == '\n';
		free(b);
		return pl_file_fail(msg, PL_ERR_PARSE, "%s:%lu: NUL byte (binary file?)", path, line);
	}
	*buf = b;
	*len = n;
	return 0;
}
