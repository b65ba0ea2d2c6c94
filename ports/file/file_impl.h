/* Internal header of the file port: text cursor, messages, the world-space scene
** being built. Host code: stdio, malloc and double are fine here. */
#ifndef PL_FILE_IMPL_H
#define PL_FILE_IMPL_H

#include <stddef.h>
#include <stdint.h>
#include "patchline.h"
#include "patchline/file.h"

#if defined(__GNUC__)
#define PL_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define PL_PRINTF(a, b)
#endif

/* --- messages --- */

/* Formats msg (if not NULL) and returns err. */
int pl_file_fail(pl_file_msg *msg, int err, const char *fmt, ...) PL_PRINTF(3, 4);

/* --- text cursor over a NUL-terminated buffer without other NUL bytes --- */
typedef struct pl_text {
	const char *name;       /* for messages */
	const char *p, *end;    /* what is left; *end == '\0' */
	unsigned long line;     /* number of the line last returned (1-based) */
	int ended_nl;           /* the text so far ended with a newline */
	pl_file_msg *msg;
} pl_text;

void pl_text_init(pl_text *t, const char *name, const char *buf, size_t len, pl_file_msg *msg);
/* Next line without its "\n" / "\r\n": [*s, *e). Returns 0 at the end. */
int pl_text_line(pl_text *t, const char **s, const char **e);
/* Line number to report for the end of the text. */
unsigned long pl_text_eof_line(const pl_text *t);
/* Next whitespace-separated token of [*s, e): [*ts, *te), *s moves past it.
** Returns 0 when there is none. */
int pl_text_token(const char **s, const char *e, const char **ts, const char **te);
/* Number of tokens in [s, e). */
unsigned pl_text_count(const char *s, const char *e);
/* The token [ts, te) as a finite double: PL_ERR_PARSE (not a number) or
** PL_ERR_RANGE (NaN, inf, overflow), with a message at the current line. `what`
** names the value ("x coordinate"). */
int pl_text_double(pl_text *t, const char *ts, const char *te, const char *what, double *v);
/* The same, and |v| <= PL_FILE_MAX_COORD (PL_ERR_RANGE). */
int pl_text_coord(pl_text *t, const char *ts, const char *te, const char *what, double *v);
/* A decimal integer [+-]digits, |v| <= 2^31 - 1 (else PL_ERR_PARSE); the
** whole of [ts, te) must be the number. Returns 0 or -1 (no message). */
int pl_text_int(const char *ts, const char *te, long *v);
/* Error at the current line: "NAME:LINE: ...". */
int pl_text_fail(pl_text *t, int err, const char *fmt, ...) PL_PRINTF(3, 4);
/* Error at a given line. */
int pl_text_fail_at(pl_text *t, unsigned long line, int err, const char *fmt, ...) PL_PRINTF(4, 5);

/* Reads a whole file into a malloc'd, NUL-terminated buffer (*len without the
** NUL). PL_ERR_IO (open/read, message "PATH: cannot open: ..."), PL_ERR_PARSE (a
** NUL byte), PL_ERR_NOMEM. */
int pl_file_slurp(const char *path, char **buf, size_t *len, pl_file_msg *msg);
/* A NUL-terminated copy of text[0..len); PL_ERR_PARSE for NUL bytes. */
int pl_file_copy_text(const char *name, const char *text, size_t len, char **buf,
                      pl_file_msg *msg);

/* Grows *p (of *cap elements of `size` bytes) to hold at least `need`. */
int pl_file_grow(void **p, size_t *cap, size_t need, size_t size);

/* --- the scene being built (world space) --- */
typedef struct pl_fobj {
	char *name;                  /* file name, for messages */
	int is_mesh;
	/* patches (Bezier control points or Coons [P], x/y/z last) */
	double (*pt)[4][4][3];
	size_t npt, cappt;
	int coons;
	/* mesh */
	double (*v)[3];
	size_t nv, capv;
	double (*vn)[3];
	size_t nvn, capvn;
	size_t nvt;
	uint32_t *fstart;            /* nface + 1 entries once finished */
	size_t capfs;
	uint32_t *cv;                /* corner -> vertex (0-based) */
	int32_t *cn;                 /* corner -> normal (0-based) or -1 */
	size_t ncorner, capcv, capcn;
	uint16_t *fmat;              /* face -> material */
	size_t nface, capfm;
	int any_normal;
	/* built in working space (owned) */
	pl_patch *out_patch;
	pl_vec3 *out_pos;
	pl_nvec3 *out_nrm;
	uint32_t *out_fstart, *out_vidx, *out_nidx;
} pl_fobj;

struct pl_file_impl {
	pl_fobj *obj;
	size_t nobj, capobj;
	pl_material *mat;            /* [0] default, then OBJ materials */
	char **matname;              /* NULL for [0] */
	size_t nmat, capmat, capname;
	uint32_t nprims;
	pl_object *objects;
	pl_mesh *meshes;
	pl_patchset *psets;
	pl_file_dpatch *wpatch;
};

/* Adds an empty object to fs; returns it or NULL (no memory). */
pl_fobj *pl_file_new_obj(pl_file_scene *fs, const char *name, int is_mesh);
/* Reports a warning (or, with fs->strict, fails with `err`). Returns 0 or err. */
int pl_file_warn(pl_file_scene *fs, pl_file_msg *msg, int err, const char *fmt, ...) PL_PRINTF(4, 5);

/* Parsers: the text is NUL-terminated (t->end). */
int pl_file_parse_patches(pl_file_scene *fs, pl_text *t, int coons);
int pl_file_parse_obj(pl_file_scene *fs, pl_text *t);

/* Bezier control points of a Coons matrix in double (eq. C.7). */
void pl_file_coons_to_bezier(const double p[4][4][3], double b[4][4][3]);

#endif
