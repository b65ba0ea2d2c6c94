/* Image writers (PNG through libpng, PPM/PGM 8 and 16 bit, PFM) and a PNM reader.
** Every writer pulls its rows through one row function, so frames in any pixel
** format are expanded a line at a time and never copied whole. */
#include <errno.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <png.h>
#include "file_impl.h"

/* Row y (top first) of the image being written, as bytes. */
typedef const uint8_t *(*row_fn)(void *ctx, int32_t y);

static int check_size(const char *path, int32_t w, int32_t h, const void *data, pl_file_msg *msg)
{
	if (!path)
		return pl_file_fail(msg, PL_ERR_ARG, "write image: no path");
	if (w <= 0 || h <= 0 || w > 1 << 20 || h > 1 << 20 || !data)
		return pl_file_fail(msg, PL_ERR_ARG, "%s: bad image size %ldx%ld", path, (long)w, (long)h);
	return 0;
}

static FILE *create(const char *path, pl_file_msg *msg)
{
	FILE *f = fopen(path, "wb");
	if (!f)
		pl_file_fail(msg, PL_ERR_IO, "%s: cannot create: %s", path, strerror(errno));
	return f;
}

static int finish(FILE *f, const char *path, pl_file_msg *msg)
{
	int bad = ferror(f);
	int e = errno;
	if (fclose(f) != 0) {
		e = errno;
		bad = 1;
	}
	if (bad)
		return pl_file_fail(msg, PL_ERR_IO, "%s: write failed: %s", path, e ? strerror(e) : "I/O error");
	return 0;
}

/* Binary PNM: header, then rows of `row_bytes` from rows(). */
static int write_pnm(const char *path, const char *magic, int32_t w, int32_t h, unsigned maxval,
                     size_t row_bytes, row_fn rows, void *ctx, pl_file_msg *msg)
{
	FILE *f = create(path, msg);
	int32_t y;
	if (!f)
		return PL_ERR_IO;
	fprintf(f, "%s\n%ld %ld\n%u\n", magic, (long)w, (long)h, maxval);
	for (y = 0; y < h; y++) {
		const uint8_t *r = rows(ctx, y);
		if (!r) {
			fclose(f);
			return pl_file_fail(msg, PL_ERR_NOMEM, "%s: out of memory", path);
		}
		if (fwrite(r, 1, row_bytes, f) != row_bytes)
			break;
	}
	return finish(f, path, msg);
}

/* --- PNG --- */

typedef struct png_ctx {
	char text[200];
} png_ctx;

static void png_on_error(png_structp png, png_const_charp text)
{
	png_ctx *c = png_get_error_ptr(png);
	snprintf(c->text, sizeof c->text, "%s", text);
	png_longjmp(png, 1);
}

static void png_on_warning(png_structp png, png_const_charp text)
{
	(void)png;
	(void)text;
}

/* Returns 0, or -1 with pc->text set (libpng's error) / empty (rows() failed). */
static int png_body(FILE *f, int32_t w, int32_t h, row_fn rows, void *ctx, png_ctx *pc)
{
	png_structp png;
	png_infop info;
	int32_t y;
	pc->text[0] = '\0';
	png = png_create_write_struct(PNG_LIBPNG_VER_STRING, pc, png_on_error, png_on_warning);
	if (!png) {
		snprintf(pc->text, sizeof pc->text, "out of memory");
		return -1;
	}
	info = png_create_info_struct(png);
	if (!info) {
		png_destroy_write_struct(&png, NULL);
		snprintf(pc->text, sizeof pc->text, "out of memory");
		return -1;
	}
	/* png and info are not changed after this point, so they survive longjmp. */
	if (setjmp(png_jmpbuf(png))) {
		png_destroy_write_struct(&png, &info);
		return -1;
	}
	png_init_io(png, f);
	png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8, PNG_COLOR_TYPE_RGB,
	             PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
	png_write_info(png, info);
	for (y = 0; y < h; y++) {
		const uint8_t *r = rows(ctx, y);
		if (!r)
			png_error(png, "out of memory");
		png_write_row(png, r);
	}
	png_write_end(png, NULL);
	png_destroy_write_struct(&png, &info);
	return 0;
}

static int write_png_rows(const char *path, int32_t w, int32_t h, row_fn rows, void *ctx,
                          pl_file_msg *msg)
{
	png_ctx pc;
	FILE *f = create(path, msg);
	if (!f)
		return PL_ERR_IO;
	if (png_body(f, w, h, rows, ctx, &pc)) {
		fclose(f);
		return pl_file_fail(msg, PL_ERR_IO, "%s: PNG: %s", path, pc.text);
	}
	return finish(f, path, msg);
}

/* --- 8-bit RGB sources --- */

typedef struct rgb_src {
	const uint8_t *px;
	size_t stride;
} rgb_src;

static const uint8_t *rgb_row(void *ctx, int32_t y)
{
	const rgb_src *s = ctx;
	return s->px + (size_t)y * s->stride;
}

int pl_file_write_png(const char *path, int32_t w, int32_t h, const uint8_t *rgb,
                      size_t stride, pl_file_msg *msg)
{
	rgb_src s;
	int err = check_size(path, w, h, rgb, msg);
	if (err)
		return err;
	s.px = rgb;
	s.stride = stride;
	return write_png_rows(path, w, h, rgb_row, &s, msg);
}

int pl_file_write_ppm(const char *path, int32_t w, int32_t h, const uint8_t *rgb,
                      size_t stride, pl_file_msg *msg)
{
	rgb_src s;
	int err = check_size(path, w, h, rgb, msg);
	if (err)
		return err;
	s.px = rgb;
	s.stride = stride;
	return write_pnm(path, "P6", w, h, 255, (size_t)w * 3, rgb_row, &s, msg);
}

typedef struct fmt_src {
	pl_format f;
	int32_t w;
	const uint8_t *px;
	size_t stride;
	uint8_t *line;
} fmt_src;

static const uint8_t *fmt_row(void *ctx, int32_t y)
{
	fmt_src *s = ctx;
	pl_pixel_unpack_line(s->f, s->w, s->px + (size_t)y * s->stride, s->line);
	return s->line;
}

static int has_ext(const char *path, const char *ext)
{
	size_t n = strlen(path), m = strlen(ext), i;
	if (n < m)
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

int pl_file_write_image(const char *path, pl_format f, int32_t w, int32_t h,
                        const uint8_t *px, size_t stride, pl_file_msg *msg)
{
	fmt_src s;
	int err = check_size(path, w, h, px, msg), png;
	if (err)
		return err;
	if ((unsigned)f >= PL_FMT_COUNT)
		return pl_file_fail(msg, PL_ERR_ARG, "%s: unknown pixel format", path);
	png = has_ext(path, ".png");
	if (!png && !has_ext(path, ".ppm"))
		return pl_file_fail(msg, PL_ERR_ARG, "%s: unknown image type (expected .png or .ppm)", path);
	s.f = f;
	s.w = w;
	s.px = px;
	s.stride = stride;
	s.line = malloc((size_t)w * 3);
	if (!s.line)
		return pl_file_fail(msg, PL_ERR_NOMEM, "%s: out of memory", path);
	err = png ? write_png_rows(path, w, h, fmt_row, &s, msg)
	          : write_pnm(path, "P6", w, h, 255, (size_t)w * 3, fmt_row, &s, msg);
	free(s.line);
	return err;
}

/* --- 16-bit PNM, PFM --- */

typedef struct u16_src {
	const uint16_t *v;
	size_t n;          /* samples a row */
	uint8_t *line;
} u16_src;

static const uint8_t *u16_row(void *ctx, int32_t y)
{
	u16_src *s = ctx;
	const uint16_t *v = s->v + (size_t)y * s->n;
	size_t i;
	for (i = 0; i < s->n; i++) {
		s->line[2 * i] = (uint8_t)(v[i] >> 8);
		s->line[2 * i + 1] = (uint8_t)(v[i] & 0xFF);
	}
	return s->line;
}

static int write_u16(const char *path, const char *magic, int32_t w, int32_t h, int ch,
                     const uint16_t *v, pl_file_msg *msg)
{
	u16_src s;
	int err = check_size(path, w, h, v, msg);
	if (err)
		return err;
	s.v = v;
	s.n = (size_t)w * (size_t)ch;
	s.line = malloc(s.n * 2);
	if (!s.line)
		return pl_file_fail(msg, PL_ERR_NOMEM, "%s: out of memory", path);
	err = write_pnm(path, magic, w, h, 65535, s.n * 2, u16_row, &s, msg);
	free(s.line);
	return err;
}

int pl_file_write_pgm16(const char *path, int32_t w, int32_t h, const uint16_t *v,
                        pl_file_msg *msg)
{
	return write_u16(path, "P5", w, h, 1, v, msg);
}

int pl_file_write_ppm16(const char *path, int32_t w, int32_t h, const uint16_t *rgb,
                        pl_file_msg *msg)
{
	return write_u16(path, "P6", w, h, 3, rgb, msg);
}

typedef struct pfm_src {
	const float *v;
	int32_t w, h;
	uint8_t *line;
} pfm_src;

/* PFM stores the bottom row first; each float as its IEEE bits, little-endian. */
static const uint8_t *pfm_row(void *ctx, int32_t y)
{
	pfm_src *s = ctx;
	const float *v = s->v + (size_t)(s->h - 1 - y) * (size_t)s->w;
	int32_t x;
	for (x = 0; x < s->w; x++) {
		uint32_t b;
		memcpy(&b, &v[x], sizeof b);
		s->line[4 * x] = (uint8_t)(b & 0xFF);
		s->line[4 * x + 1] = (uint8_t)((b >> 8) & 0xFF);
		s->line[4 * x + 2] = (uint8_t)((b >> 16) & 0xFF);
		s->line[4 * x + 3] = (uint8_t)(b >> 24);
	}
	return s->line;
}

int pl_file_write_pfm(const char *path, int32_t w, int32_t h, const float *v, pl_file_msg *msg)
{
	pfm_src s;
	FILE *f;
	int32_t y;
	int err = check_size(path, w, h, v, msg);
	if (err)
		return err;
	s.v = v;
	s.w = w;
	s.h = h;
	s.line = malloc((size_t)w * 4);
	if (!s.line)
		return pl_file_fail(msg, PL_ERR_NOMEM, "%s: out of memory", path);
	f = create(path, msg);
	if (!f) {
		free(s.line);
		return PL_ERR_IO;
	}
	fprintf(f, "Pf\n%ld %ld\n-1.0\n", (long)w, (long)h);
	for (y = 0; y < h; y++)
		if (fwrite(pfm_row(&s, y), 1, (size_t)w * 4, f) != (size_t)w * 4)
			break;
	free(s.line);
	return finish(f, path, msg);
}

/* --- reading PNM back --- */

static int read_binary(const char *path, uint8_t **buf, size_t *len, pl_file_msg *msg)
{
	FILE *f = fopen(path, "rb");
	uint8_t *b = NULL;
	size_t n = 0, cap = 0, got;
	if (!f)
		return pl_file_fail(msg, PL_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
	do {
		if (pl_file_grow((void **)&b, &cap, n + 65536, 1)) {
			fclose(f);
			free(b);
			return pl_file_fail(msg, PL_ERR_NOMEM, "%s: out of memory", path);
		}
		got = fread(b + n, 1, cap - n, f);
		n += got;
	} while (got);
	if (ferror(f)) {
		fclose(f);
		free(b);
		return pl_file_fail(msg, PL_ERR_IO, "%s: cannot read", path);
	}
	fclose(f);
	*buf = b;
	*len = n;
	return 0;
}

/* A header number after whitespace and '#' comments; -1 when there is none. */
static long header_num(const uint8_t *b, size_t n, size_t *i)
{
	long v = 0;
	int digits = 0;
	for (;;) {
		while (*i < n && (b[*i] == ' ' || b[*i] == '\t' || b[*i] == '\n' || b[*i] == '\r'))
			(*i)++;
		if (*i < n && b[*i] == '#') {
			while (*i < n && b[*i] != '\n')
				(*i)++;
			continue;
		}
		break;
	}
	while (*i < n && b[*i] >= '0' && b[*i] <= '9' && v < 100000000L) {
		v = v * 10 + (b[*i] - '0');
		(*i)++;
		digits++;
	}
	return digits ? v : -1;
}

int pl_file_read_pnm(const char *path, pl_file_image *img, pl_file_msg *msg)
{
	uint8_t *b = NULL;
	size_t n = 0, i = 2, count, k, bytes;
	long w, h, maxval;
	int err, ch;
	memset(img, 0, sizeof *img);
	err = read_binary(path, &b, &n, msg);
	if (err)
		return err;
	if (n < 2 || b[0] != 'P' || (b[1] != '5' && b[1] != '6')) {
		free(b);
		return pl_file_fail(msg, PL_ERR_PARSE, "%s: not a binary PGM/PPM (P5/P6) file", path);
	}
	ch = b[1] == '5' ? 1 : 3;
	w = header_num(b, n, &i);
	h = header_num(b, n, &i);
	maxval = header_num(b, n, &i);
	if (w <= 0 || h <= 0 || w > 1 << 20 || h > 1 << 20 || maxval <= 0 || maxval > 65535 ||
	    i >= n || !(b[i] == ' ' || b[i] == '\t' || b[i] == '\n' || b[i] == '\r')) {
		free(b);
		return pl_file_fail(msg, PL_ERR_PARSE, "%s: bad PNM header", path);
	}
	i++;
	count = (size_t)w * (size_t)h * (size_t)ch;
	bytes = count * (maxval > 255 ? 2u : 1u);
	if (n - i < bytes) {
		free(b);
		return pl_file_fail(msg, PL_ERR_PARSE, "%s: short PNM data (%zu of %zu bytes)", path,
		                    n - i, bytes);
	}
	img->v = malloc(count * sizeof *img->v);
	if (!img->v) {
		free(b);
		return pl_file_fail(msg, PL_ERR_NOMEM, "%s: out of memory", path);
	}
	for (k = 0; k < count; k++)
		img->v[k] = (uint16_t)(maxval > 255 ? (unsigned)b[i + 2 * k] << 8 | b[i + 2 * k + 1] : b[i + k]);
	img->w = (int32_t)w;
	img->h = (int32_t)h;
	img->channels = ch;
	img->maxval = (unsigned)maxval;
	free(b);
	return 0;
}

int pl_file_read_png(const char *path, pl_file_image *img, pl_file_msg *msg)
{
	png_image im;
	uint8_t *px;
	size_t n, k;
	FILE *f;
	memset(img, 0, sizeof *img);
	f = fopen(path, "rb");   /* tells a missing file from a bad one */
	if (!f)
		return pl_file_fail(msg, PL_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
	fclose(f);
	memset(&im, 0, sizeof im);
	im.version = PNG_IMAGE_VERSION;
	if (!png_image_begin_read_from_file(&im, path))
		return pl_file_fail(msg, PL_ERR_PARSE, "%s: PNG: %s", path, im.message);
	im.format = PNG_FORMAT_RGB;
	if (im.width == 0 || im.height == 0 || im.width > 1u << 20 || im.height > 1u << 20) {
		png_image_free(&im);
		return pl_file_fail(msg, PL_ERR_PARSE, "%s: PNG: bad size", path);
	}
	n = (size_t)im.width * im.height * 3;
	px = malloc(n);
	img->v = malloc(n * sizeof *img->v);
	if (!px || !img->v) {
		free(px);
		png_image_free(&im);
		pl_file_image_free(img);
		return pl_file_fail(msg, PL_ERR_NOMEM, "%s: out of memory", path);
	}
	if (!png_image_finish_read(&im, NULL, px, 0, NULL)) {
		free(px);
		pl_file_image_free(img);
		return pl_file_fail(msg, PL_ERR_PARSE, "%s: PNG: %s", path, im.message);
	}
	for (k = 0; k < n; k++)
		img->v[k] = px[k];
	free(px);
	img->w = (int32_t)im.width;
	img->h = (int32_t)im.height;
	img->channels = 3;
	img->maxval = 255;
	return 0;
}

void pl_file_image_free(pl_file_image *img)
{
	free(img->v);
	memset(img, 0, sizeof *img);
}
