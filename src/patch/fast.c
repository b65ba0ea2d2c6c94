/* Power-basis patches for the scan-line methods (see fast.h). */
#include "fast.h"

/* Bernstein -> power basis: B_k(s) = sum_i MB[i][k] s^i. */
static const int MB[4][4] = {
	{ 1, 0, 0, 0 },
	{ -3, 3, 0, 0 },
	{ 3, -6, 3, 0 },
	{ -1, 3, -3, 1 },
};

static unsigned bitlen64(uint64_t m)
{
	unsigned n = 0;
	while (m) {
		n++;
		m >>= 1;
	}
	return n;
}

void pl_fpatch_from_bezier(pl_fpatch *f, const int64_t b[4][4][3], int collapsed)
{
	int64_t c[3][4][4], t[4][4];
	uint64_t mag = 0;
	int k, i, j, a;
	unsigned n;
	for (k = 0; k < 3; k++) {
		/* t = MB b (along s), then c = t MB^T (along t); |c| <= 64 |b| < 2^62 */
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++) {
				int64_t s = 0;
				for (a = 0; a <= i; a++)
					s += MB[i][a] * b[a][j][k];
				t[i][j] = s;
			}
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++) {
				int64_t s = 0;
				for (a = 0; a <= j; a++)
					s += MB[j][a] * t[i][a];
				c[k][i][j] = s;
				mag |= s < 0 ? (uint64_t)0 - (uint64_t)s : (uint64_t)s;
			}
	}
	n = bitlen64(mag);
	f->sh = (int32_t)n - (PL_FP_CBITS - 1);
	for (k = 0; k < 3; k++)
		for (i = 0; i < 4; i++)
			for (j = 0; j < 4; j++) {
				int64_t v = c[k][i][j];
				if (f->sh > 0)
					v = pl_rshr64(v, (unsigned)f->sh);
				else if (f->sh < 0)
					v *= (int64_t)1 << -f->sh;
				/* |v| < 2^23 (rounding may reach 2^23 exactly: still < 2^24) */
				f->c[k][i][j] = (int32_t)v;
			}
	f->collapsed = collapsed;
	if (collapsed)
		for (k = 0; k < 3; k++)
			for (j = 1; j < 4; j++)
				f->c[k][0][j] = 0;
}

/* Rows a_i(t) and their t-derivatives up to order q, for one component. */
typedef struct rows {
	int32_t v[4][4];   /* [t-derivative order][i] */
} rows;

PL_FINLINE void row_eval(const int32_t c[4][4], pl_q30 t, unsigned q, rows *r)
{
	int i;
	for (i = 0; i < 4; i++) {
		const int32_t *ci = c[i];
		r->v[0][i] = pl_fmul(pl_fmul(pl_fmul(ci[3], t) + ci[2], t) + ci[1], t) + ci[0];
		if (q >= 1)
			r->v[1][i] = pl_fmul(pl_fmul(3 * ci[3], t) + 2 * ci[2], t) + ci[1];
		if (q >= 2)
			r->v[2][i] = pl_fmul(6 * ci[3], t) + 2 * ci[2];
		if (q >= 3)
			r->v[3][i] = 6 * ci[3];
	}
}

/* The s-derivatives 0..p of sum_i w[i] s^i. */
PL_FINLINE void col_eval(const int32_t w[4], pl_q30 s, unsigned p, int32_t out[4])
{
	out[0] = pl_fmul(pl_fmul(pl_fmul(w[3], s) + w[2], s) + w[1], s) + w[0];
	if (p >= 1)
		out[1] = pl_fmul(pl_fmul(3 * w[3], s) + 2 * w[2], s) + w[1];
	if (p >= 2)
		out[2] = pl_fmul(6 * w[3], s) + 2 * w[2];
	if (p >= 3)
		out[3] = 6 * w[3];
}

PL_FINLINE void eval_k(const pl_fpatch *f, pl_q30 s, pl_q30 t, const unsigned order, pl_fpoint *o)
{
	int k;
	for (k = 0; k < 3; k++) {
		rows r;
		int32_t v[4];
		row_eval(f->c[k], t, order, &r);
		col_eval(r.v[0], s, order, v);
		o->d[PL_FD_P][k] = v[0];
		if (order >= 1)
			o->d[PL_FD_S][k] = v[1];
		if (order >= 2)
			o->d[PL_FD_SS][k] = v[2];
		if (order >= 3)
			o->d[PL_FD_SSS][k] = v[3];
		if (order >= 1) {
			col_eval(r.v[1], s, order - 1, v);
			o->d[PL_FD_T][k] = v[0];
			if (order >= 2)
				o->d[PL_FD_ST][k] = v[1];
			if (order >= 3)
				o->d[PL_FD_SST][k] = v[2];
		}
		if (order >= 2) {
			col_eval(r.v[2], s, order - 2, v);
			o->d[PL_FD_TT][k] = v[0];
			if (order >= 3)
				o->d[PL_FD_STT][k] = v[1];
		}
		if (order >= 3) {
			col_eval(r.v[3], s, 0, v);
			o->d[PL_FD_TTT][k] = v[0];
		}
		if (f->collapsed) {
			/* P_t = s R with R = a1' + s a2' + s^2 a3' (a0' == 0): the rows of
			** the t-derivatives shifted down by one power of s */
			int32_t w[4];
			w[0] = r.v[1][1];
			w[1] = r.v[1][2];
			w[2] = r.v[1][3];
			w[3] = 0;
			col_eval(w, s, order - 1, v);
			o->r[PL_FR_R][k] = v[0];
			if (order >= 2)
				o->r[PL_FR_S][k] = v[1];
			if (order >= 3)
				o->r[PL_FR_SS][k] = v[2];
			if (order >= 2) {
				w[0] = r.v[2][1];
				w[1] = r.v[2][2];
				w[2] = r.v[2][3];
				col_eval(w, s, order - 2, v);
				o->r[PL_FR_T][k] = v[0];
				if (order >= 3)
					o->r[PL_FR_ST][k] = v[1];
			}
			if (order >= 3) {
				w[0] = r.v[3][1];
				w[1] = r.v[3][2];
				w[2] = r.v[3][3];
				col_eval(w, s, 0, v);
				o->r[PL_FR_TT][k] = v[0];
			}
		} else {
			o->r[PL_FR_R][k] = o->d[PL_FD_T][k];
			if (order >= 2) {
				o->r[PL_FR_S][k] = o->d[PL_FD_ST][k];
				o->r[PL_FR_T][k] = o->d[PL_FD_TT][k];
			}
			if (order >= 3) {
				o->r[PL_FR_SS][k] = o->d[PL_FD_SST][k];
				o->r[PL_FR_ST][k] = o->d[PL_FD_STT][k];
				o->r[PL_FR_TT][k] = o->d[PL_FD_TTT][k];
			}
		}
	}
}

void pl_fpatch_eval(const pl_fpatch *f, pl_q30 s, pl_q30 t, unsigned order, pl_fpoint *o)
{
	s = s < 0 ? 0 : s > PL_Q30_ONE ? PL_Q30_ONE : s;
	t = t < 0 ? 0 : t > PL_Q30_ONE ? PL_Q30_ONE : t;
	switch (order) {
	case 0:
	case 1: eval_k(f, s, t, 1, o); break;
	case 2: eval_k(f, s, t, 2, o); break;
	default: eval_k(f, s, t, 3, o); break;
	}
}

void pl_fpatch_edge(const pl_fpatch *f, int e, int32_t ec[3][4])
{
	int k, i, j;
	for (k = 0; k < 3; k++)
		for (i = 0; i < 4; i++) {
			int32_t v = 0;
			switch (e) {
			case 0: v = f->c[k][i][0]; break;
			case 1: for (j = 0; j < 4; j++) v += f->c[k][j][i]; break;
			case 2: for (j = 0; j < 4; j++) v += f->c[k][i][j]; break;
			default: v = f->c[k][0][i]; break;
			}
			ec[k][i] = v;
		}
}
