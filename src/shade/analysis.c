/* Surface analysis per pixel (include/patchline/analysis.h): curvature from the
** fundamental forms, reflection and highlight lines, isophotes, draft angle,
** continuity overlay. The pipeline (src/pipe/pipe.c) calls pl_ana_shade() for each
** visible patch fragment with its (s, t) instead of pl_shade_fragment() when a
** render has opts->analysis set; pl_ana_init() prepares the frame (range, legend,
** border table) before the method runs.
**
** Precision. The derivatives come from pl_patch_eval() in Q16.16 (within 0.75 LSB
** of exact) and the unit normal from pl_patch_point_normal() (Q2.30). E, F, G are
** exact 64-bit dot products of the Q16 tangents (Q32), L, M, N exact dot products of
** the Q30 normal with the Q16 second derivatives (Q46), and EG - F^2 is |Qs x Qt|^2
** from the exact 64-bit cross product, so the only cancellation left is the
** geometry's own (LN - M^2 near parabolic lines, H^2 - K near umbilics). From there
** on everything is xf (30-bit mantissa and exponent, ana.h): the quotients K and H
** range over 14 decades on the tea set and no single Q format holds them. What
** limits the accuracy is then the Q16 rounding of the first derivatives where they
** are small: within ~2^-8 in parameter of an edge collapsed to a point the
** tangent across the edge has only a few hundred LSB (see docs/analysis.md).
*/
#include "ana.h"

/* ---- parameters ---------------------------------------------------------------- */

static const char *const mode_names[PL_ANALYSIS_COUNT] = {
	"off", "gauss", "mean", "kmin", "kmax", "radius", "zebra", "highlight", "isophote",
	"draft", "continuity"
};

const char *pl_analysis_name(pl_analysis_mode m)
{
	return (unsigned)m < PL_ANALYSIS_COUNT ? mode_names[m] : NULL;
}

int pl_analysis_find(const char *name)
{
	int i;
	for (i = 0; name && i < PL_ANALYSIS_COUNT; i++)
		if (strcmp(mode_names[i], name) == 0)
			return i;
	return -1;
}

static const struct pl_analysis_impl impl;

void pl_analysis_default(pl_analysis *a, pl_analysis_mode m)
{
	memset(a, 0, sizeof *a);
	a->mode = m;
	a->legend = 1;
	a->impl = &impl;
}

int pl_analysis_check(const pl_analysis *a)
{
	if ((unsigned)a->mode >= PL_ANALYSIS_COUNT || a->unit_log2 < -60 || a->unit_log2 > 60 ||
	    a->pct > 40 || a->bands > 256 || a->stripe < 0 || a->draft_deg < 0 ||
	    a->draft_deg >= 90 * PL_Q16_ONE || a->g0 < 0 || a->g1_deg < 0 ||
	    a->g1_deg >= 90 * PL_Q16_ONE || a->g2 < 0 || a->match < 0 || a->line_px < 0 ||
	    a->line_px > 64 * PL_Q16_ONE)
		return PL_ERR_ARG;
	return 0;
}

/* ---- lookups ------------------------------------------------------------------- */

const pl_patch *pl_ana_patch(pl_ana *a, const pl_scene *s, uint32_t id, const pl_material **mat)
{
	uint32_t i;
	if (id == a->last_id) {
		*mat = a->last_mat;
		return a->last_patch;
	}
	a->last_id = id;
	a->last_patch = NULL;
	a->last_mat = &s->mat[0];
	for (i = 0; id && i < s->nobj; i++) {
		const pl_object *o = &s->obj[i];
		uint32_t k = id - 1 - o->id_base;
		if (id - 1 < o->id_base)
			continue;
		if (o->patches && k < o->patches->n) {
			const pl_patchset *ps = o->patches;
			a->last_patch = &ps->patch[k];
			a->last_mat = &s->mat[ps->patch_mat ? ps->patch_mat[k] : ps->mat];
			break;
		}
		if (o->mesh && k < o->mesh->nface)
			break;
	}
	*mat = a->last_mat;
	return a->last_patch;
}

/* ---- colour maps ------------------------------------------------------------------
** Sequential: viridis (van der Walt & Smith, matplotlib), its 9 standard key
** colours; diverging: ColorBrewer RdBu (11 classes), reversed so that negative
** values are blue, with its neutral #f7f7f7 at 0. Both are perceptually ordered in
** lightness; the entries are sRGB bytes as Q15 (v * 32768 / 255), interpolated
** linearly. */

#define C8(v) ((pl_c15)(((v) * 32768 + 127) / 255))
#define RGB8(r, g, b) { C8(r), C8(g), C8(b) }

static const pl_c15 viridis[9][3] = {
	RGB8(0x44, 0x01, 0x54), RGB8(0x47, 0x2d, 0x7b), RGB8(0x3b, 0x52, 0x8b),
	RGB8(0x2c, 0x72, 0x8e), RGB8(0x21, 0x91, 0x8c), RGB8(0x28, 0xae, 0x80),
	RGB8(0x5e, 0xc9, 0x62), RGB8(0xad, 0xdc, 0x30), RGB8(0xfd, 0xe7, 0x25)
};

static const pl_c15 rdbu[11][3] = {
	RGB8(0x05, 0x30, 0x61), RGB8(0x21, 0x66, 0xac), RGB8(0x43, 0x93, 0xc3),
	RGB8(0x92, 0xc5, 0xde), RGB8(0xd1, 0xe5, 0xf0), RGB8(0xf7, 0xf7, 0xf7),
	RGB8(0xfd, 0xdb, 0xc7), RGB8(0xf4, 0xa5, 0x82), RGB8(0xd6, 0x60, 0x4d),
	RGB8(0xb2, 0x18, 0x2b), RGB8(0x67, 0x00, 0x1f)
};

static const pl_c15 draft_rgb[3][3] = {
	RGB8(0xd7, 0x30, 0x27),   /* negative draft (undercut) */
	RGB8(0xfe, 0xe0, 0x8b),   /* within +-draft: needs draft */
	RGB8(0x1a, 0x98, 0x50)    /* positive draft */
};

static void lerp_map(const pl_c15 (*tab)[3], int32_t n, int32_t t, pl_c15 out[3])
{
	int64_t pos;
	int32_t i, f;
	int c;
	if (t < 0) t = 0;
	if (t > 65536) t = 65536;
	pos = (int64_t)t * (n - 1);             /* Q16 index */
	i = (int32_t)(pos >> 16);
	f = (int32_t)(pos & 0xffff);
	if (i >= n - 1) {
		i = n - 2;
		f = 65536;
	}
	for (c = 0; c < 3; c++)
		out[c] = (pl_c15)(tab[i][c] + (((int64_t)tab[i + 1][c] - tab[i][c]) * f + 32768) / 65536);
}

void pl_ana_map_seq(int32_t t, pl_c15 out[3]) { lerp_map(viridis, 9, t, out); }
void pl_ana_map_div(int32_t t, pl_c15 out[3]) { lerp_map(rdbu, 11, t, out); }

static int32_t to_q16_clamped(xf t)
{
	int64_t q = xf_fixed(t, 16);
	return (int32_t)(q < 0 ? 0 : q > 65536 ? 65536 : q);
}

void pl_ana_colour(const pl_ana *a, xf v, pl_c15 out[3])
{
	int32_t t, b;
	switch (a->map) {
	case MAP_SEQ:
		pl_ana_map_seq(to_q16_clamped(xf_mul(xf_sub(v, a->lo), a->inv)), out);
		break;
	case MAP_DIV:
		pl_ana_map_div(to_q16_clamped(xf_add(xf_make(1, -1), xf_mul(v, a->inv))), out);
		break;
	case MAP_STEP:
		t = to_q16_clamped(xf_mul(xf_sub(v, a->lo), a->inv));
		b = (int32_t)(((int64_t)t * a->bands) >> 16);
		if (b >= (int32_t)a->bands)
			b = (int32_t)a->bands - 1;
		pl_ana_map_seq((int32_t)((((int64_t)b * 2 + 1) * 65536) / (2 * (int64_t)a->bands)), out);
		break;
	case MAP_DRAFT: {
		int64_t d = xf_fixed(v, 32);
		int k = d >= a->draft ? 2 : d <= -a->draft ? 0 : 1;
		out[0] = draft_rgb[k][0];
		out[1] = draft_rgb[k][1];
		out[2] = draft_rgb[k][2];
		break;
	}
	default:
		out[0] = out[1] = out[2] = PL_C_ONE / 2;
		break;
	}
}

/* ---- atan2 ----------------------------------------------------------------------- */

/* atan(2^-i) in Q32.32 degrees */
static const int64_t atan_tab[30] = {
	193273528320LL, 114096026022LL, 60285206653LL, 30601712202LL, 15360239180LL,
	7687607525LL, 3844741810LL, 1922488225LL, 961258780LL, 480631223LL, 240315841LL,
	120157949LL, 60078978LL, 30039490LL, 15019745LL, 7509872LL, 3754936LL, 1877468LL,
	938734LL, 469367LL, 234684LL, 117342LL, 58671LL, 29335LL, 14668LL, 7334LL, 3667LL,
	1833LL, 917LL, 458LL
};

int64_t pl_ana_atan2(int64_t y, int64_t x)
{
	/* CORDIC vectoring on (|x|, y) scaled to 2^40; x stays >= 0, so only |y| is
	** ever shifted (no right shift of a negative value) */
	uint64_t ax = x < 0 ? (uint64_t)0 - (uint64_t)x : (uint64_t)x;
	uint64_t ay = y < 0 ? (uint64_t)0 - (uint64_t)y : (uint64_t)y;
	uint64_t m = ax | ay;
	int64_t cx, cy, z = 0;
	unsigned n = ana_bitlen64(m), i;
	int neg_x = x < 0;
	if (!m)
		return 0;
	if (n > 40) {
		ax >>= n - 40;
		ay >>= n - 40;
	} else {
		ax <<= 40 - n;
		ay <<= 40 - n;
	}
	cx = (int64_t)ax;
	cy = y < 0 ? -(int64_t)ay : (int64_t)ay;
	for (i = 0; i < 30; i++) {
		int64_t dx = (int64_t)((uint64_t)cx >> i);
		int64_t dy = (int64_t)((cy < 0 ? (uint64_t)0 - (uint64_t)cy : (uint64_t)cy) >> i);
		if (cy > 0) {
			cx += dy;
			cy -= dx;
			z += atan_tab[i];
		} else if (cy < 0) {
			cx += dy;
			cy += dx;
			z -= atan_tab[i];
		} else {
			break;
		}
	}
	/* z = atan(y / |x|); the left half plane mirrors it */
	if (neg_x)
		z = (y < 0 ? -180 * PL_ANALYSIS_ONE : 180 * PL_ANALYSIS_ONE) - z;
	if (z <= -180 * PL_ANALYSIS_ONE)
		z = 180 * PL_ANALYSIS_ONE;
	return z;
}

/* ---- evaluation ------------------------------------------------------------------- */

/* Power coefficients of the Bezier cubic with control values b (exact):
** B(u) = b0 + 3 (b1 - b0) u + 3 (b0 - 2 b1 + b2) u^2 + (b3 - b0 + 3 (b1 - b2)) u^3. */
static inline void to_power(int64_t b0, int64_t b1, int64_t b2, int64_t b3, int64_t c[4])
{
	c[0] = b0;
	c[1] = 3 * (b1 - b0);
	c[2] = 3 * (b0 - 2 * b1 + b2);
	c[3] = b3 - b0 + 3 * (b1 - b2);
}

static void poly_from(ana_poly *q, const pl_patch *p)
{
	int64_t t[4][4], c[4];
	uint64_t m = 0;
	int k, i, j;
	unsigned n;
	q->p = p;
	for (k = 0; k < 3; k++) {
		/* along t per row, then along s per power of t: exact, |c| < 64 * 2^31 */
		for (i = 0; i < 4; i++) {
			const pl_vec3 *b = p->b[i];
			if (k == 0)
				to_power(b[0].x, b[1].x, b[2].x, b[3].x, t[i]);
			else if (k == 1)
				to_power(b[0].y, b[1].y, b[2].y, b[3].y, t[i]);
			else
				to_power(b[0].z, b[1].z, b[2].z, b[3].z, t[i]);
		}
		for (j = 0; j < 4; j++) {
			to_power(t[0][j], t[1][j], t[2][j], t[3][j], c);
			for (i = 0; i < 4; i++) {
				q->c[k][i][j] = c[i];
				m |= c[i] < 0 ? (uint64_t)0 - (uint64_t)c[i] : (uint64_t)c[i];
			}
		}
	}
	/* Horner bounds (parameters Q26): with |c| 2^f < 2^29 every partial sum of
	** pass 1 is below 2^32 (8 |c| for the second derivative), of pass 2 below 2^35,
	** and every product with a parameter below 2^61 */
	/* borders collapsed to a point: 0 t = 0, 1 s = 1, 2 t = 1, 3 s = 0 */
	q->collapsed = 0;
	for (k = 0; k < 4; k++) {
		int same = 1;
		for (i = 1; i < 4; i++) {
			const pl_vec3 *b0 = k == 0 ? &p->b[0][0] : k == 1 ? &p->b[3][0] : k == 2 ? &p->b[0][3] : &p->b[0][0];
			const pl_vec3 *bi = k == 0 ? &p->b[i][0] : k == 1 ? &p->b[3][i] : k == 2 ? &p->b[i][3] : &p->b[0][i];
			same &= b0->x == bi->x && b0->y == bi->y && b0->z == bi->z;
		}
		if (same)
			q->collapsed |= 1u << k;
	}
	n = ana_bitlen64(m);
	q->ok = n <= 28;
	q->f = n <= 28 ? (29 - n > 14 ? 14u : 29u - n) : 0u;
	if (q->ok)
		for (k = 0; k < 3; k++)
			for (i = 0; i < 4; i++)
				for (j = 0; j < 4; j++)
					q->c[k][i][j] *= (int64_t)1 << q->f;
}

/* floor((v + 2^(n-1)) / 2^n) without branches: round half up (|v| < 2^62, n in
** [1, 62]); the sign is folded in with exclusive-ors, so no negative value is
** shifted (the floor of a negative x / 2^n is ~(~x >> n)). */
static inline int64_t rsar(int64_t v, unsigned n)
{
	uint64_t u = (uint64_t)(v + ((int64_t)1 << (n - 1))), m = (uint64_t)0 - (u >> 63);
	uint64_t r = ((u ^ m) >> n) ^ m;
	return r >> 63 ? -(int64_t)(~r) - 1 : (int64_t)r;
}

void pl_ana_eval(pl_ana *a, const pl_patch *p, pl_q30 s, pl_q30 t, unsigned order,
                 pl_patch_point *pt)
{
	ana_poly *q = &a->poly;
	int64_t g[3][3][4];            /* [k][derivative in t][power of s], Q(16 + f) */
	int64_t S1, S2, S3, T1, T2, T3;
	const int64_t one = (int64_t)1 << 26;
	int k, i;
	unsigned f;
	if (q->p != p)
		poly_from(q, p);
	if (!q->ok) {
		pl_patch_eval(p, s, t, order < 2 ? 1 : 2, pt);
		return;
	}
	s = s < 0 ? 0 : s > PL_Q30_ONE ? PL_Q30_ONE : s;
	t = t < 0 ? 0 : t > PL_Q30_ONE ? PL_Q30_ONE : t;
	/* powers of the parameters in Q26; every sum below is one rounding: terms
	** |c| 2^f < 2^29 times powers <= 2^26, partial results as bounded above */
	S1 = (s + 8) >> 4;
	T1 = (t + 8) >> 4;
	S2 = (S1 * S1 + (one >> 1)) >> 26;
	T2 = (T1 * T1 + (one >> 1)) >> 26;
	S3 = (S2 * S1 + (one >> 1)) >> 26;
	T3 = (T2 * T1 + (one >> 1)) >> 26;
	f = q->f;
	pt->s = s;
	pt->t = t;
	if (order < 2) {
		/* position and tangents only */
		for (k = 0; k < 3; k++) {
			int32_t v[3];
			for (i = 0; i < 4; i++) {
				const int64_t *c = q->c[k][i];
				g[k][0][i] = rsar(c[0] * one + c[1] * T1 + c[2] * T2 + c[3] * T3, 26);
				g[k][1][i] = rsar(c[1] * one + 2 * c[2] * T1 + 3 * c[3] * T2, 26);
			}
			v[0] = pl_sat32(rsar(g[k][0][0] * one + g[k][0][1] * S1 + g[k][0][2] * S2 + g[k][0][3] * S3, 26 + f), 0);
			v[1] = pl_sat32(rsar(g[k][0][1] * one + 2 * g[k][0][2] * S1 + 3 * g[k][0][3] * S2, 26 + f), 0);
			v[2] = pl_sat32(rsar(g[k][1][0] * one + g[k][1][1] * S1 + g[k][1][2] * S2 + g[k][1][3] * S3, 26 + f), 0);
			if (k == 0) {
				pt->d[0][0].x = v[0]; pt->d[1][0].x = v[1]; pt->d[0][1].x = v[2];
			} else if (k == 1) {
				pt->d[0][0].y = v[0]; pt->d[1][0].y = v[1]; pt->d[0][1].y = v[2];
			} else {
				pt->d[0][0].z = v[0]; pt->d[1][0].z = v[1]; pt->d[0][1].z = v[2];
			}
		}
		pt->order = 1;
		return;
	}
	for (k = 0; k < 3; k++)
		for (i = 0; i < 4; i++) {
			const int64_t *c = q->c[k][i];
			g[k][0][i] = rsar(c[0] * one + c[1] * T1 + c[2] * T2 + c[3] * T3, 26);
			g[k][1][i] = rsar(c[1] * one + 2 * c[2] * T1 + 3 * c[3] * T2, 26);
			g[k][2][i] = rsar(2 * c[2] * one + 6 * c[3] * T1, 26);
		}
	for (k = 0; k < 3; k++) {
		const int64_t *g0 = g[k][0], *g1 = g[k][1], *g2 = g[k][2];
		unsigned sh = 26 + f;
		int32_t v[6];
		v[0] = pl_sat32(rsar(g0[0] * one + g0[1] * S1 + g0[2] * S2 + g0[3] * S3, sh), 0);
		v[1] = pl_sat32(rsar(g0[1] * one + 2 * g0[2] * S1 + 3 * g0[3] * S2, sh), 0);
		v[2] = pl_sat32(rsar(g1[0] * one + g1[1] * S1 + g1[2] * S2 + g1[3] * S3, sh), 0);
		v[3] = pl_sat32(rsar(2 * g0[2] * one + 6 * g0[3] * S1, sh), 0);
		v[4] = pl_sat32(rsar(g1[1] * one + 2 * g1[2] * S1 + 3 * g1[3] * S2, sh), 0);
		v[5] = pl_sat32(rsar(g2[0] * one + g2[1] * S1 + g2[2] * S2 + g2[3] * S3, sh), 0);
		if (k == 0) {
			pt->d[0][0].x = v[0]; pt->d[1][0].x = v[1]; pt->d[0][1].x = v[2];
			pt->d[2][0].x = v[3]; pt->d[1][1].x = v[4]; pt->d[0][2].x = v[5];
		} else if (k == 1) {
			pt->d[0][0].y = v[0]; pt->d[1][0].y = v[1]; pt->d[0][1].y = v[2];
			pt->d[2][0].y = v[3]; pt->d[1][1].y = v[4]; pt->d[0][2].y = v[5];
		} else {
			pt->d[0][0].z = v[0]; pt->d[1][0].z = v[1]; pt->d[0][1].z = v[2];
			pt->d[2][0].z = v[3]; pt->d[1][1].z = v[4]; pt->d[0][2].z = v[5];
		}
	}
	pt->order = 2;
}

/* ---- fundamental forms and curvature -------------------------------------------- */

static inline uint32_t mag32(int32_t v)
{
	return v < 0 ? (uint32_t)0 - (uint32_t)v : (uint32_t)v;
}

/* a . b of Q16 vectors as an xf; exact while the components are below 2^29 (always
** for scene-checked patches), else shifted by 2 bits first. */
static xf dot16(pl_vec3 a, pl_vec3 b, unsigned sh)
{
	int64_t x = (int64_t)a.x * b.x, y = (int64_t)a.y * b.y, z = (int64_t)a.z * b.z;
	if (sh)
		return xf_make(pl_asr64(x, sh) + pl_asr64(y, sh) + pl_asr64(z, sh), (int32_t)sh - 32);
	return xf_make(x + y + z, -32);
}

/* n . a for a Q30 unit n and a Q16 vector: exact (|sum| < 3 * 2^61), Q46. */
static xf dotn(pl_nvec3 n, pl_vec3 a)
{
	return xf_make((int64_t)n.x * a.x + (int64_t)n.y * a.y + (int64_t)n.z * a.z, -46);
}

void pl_ana_forms(const pl_patch_point *pt, pl_nvec3 n, ana_ff *f)
{
	pl_vec3 a = pt->d[1][0], b = pt->d[0][1];
	uint32_t m = mag32(a.x) | mag32(a.y) | mag32(a.z) | mag32(b.x) | mag32(b.y) | mag32(b.z);
	unsigned sh = m >= (1u << 29) ? 2 : 0;
	/* each product <= 2^62 in magnitude and the two of a component never both at
	** the extreme with opposite signs (int32 has no +2^31): exact in 64 bits */
	xf cx = xf_make((int64_t)a.y * b.z - (int64_t)a.z * b.y, -32);
	xf cy = xf_make((int64_t)a.z * b.x - (int64_t)a.x * b.z, -32);
	xf cz = xf_make((int64_t)a.x * b.y - (int64_t)a.y * b.x, -32);
	f->E = dot16(a, a, sh);
	f->F = dot16(a, b, sh);
	f->G = dot16(b, b, sh);
	f->D = xf_add(xf_add(xf_mul(cx, cx), xf_mul(cy, cy)), xf_mul(cz, cz));
	f->L = dotn(n, pt->d[2][0]);
	f->M = dotn(n, pt->d[1][1]);
	f->N = dotn(n, pt->d[0][2]);
}

/* K and H in working units. */
static void curvatures(const ana_ff *f, xf *K, xf *H)
{
	xf nk = xf_sub(xf_mul(f->L, f->N), xf_mul(f->M, f->M));
	xf nh = xf_add(xf_sub(xf_mul(f->E, f->N), xf_ldexp(xf_mul(f->F, f->M), 1)),
	               xf_mul(f->G, f->L));
	*K = xf_div(nk, f->D);
	*H = xf_div(nh, xf_ldexp(f->D, 1));
}

/* ---- the modes ---------------------------------------------------------------------- */

static int32_t dot30(pl_nvec3 a, pl_nvec3 b)
{
	return pl_sat32(pl_rshr64((int64_t)a.x * b.x + (int64_t)a.y * b.y + (int64_t)a.z * b.z, 30), 0);
}

static int64_t dot60(pl_nvec3 a, pl_nvec3 b)
{
	return (int64_t)a.x * b.x + (int64_t)a.y * b.y + (int64_t)a.z * b.z;
}

/* The curvature value of the mode (world units). */
static inline uint64_t mag64(int64_t v)
{
	return v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
}

/* Right shift that brings magnitude m below 2^bits. */
static inline unsigned fit_shift(uint64_t m, unsigned bits)
{
	unsigned n = ana_bitlen64(m);
	return n > bits ? n - bits : 0;
}

static inline int64_t shr(int64_t v, unsigned n)
{
	return n ? pl_rshr64(v, n) : v;
}

/* K and H (working units) the short way: E, F, G, L, M, N and Qs x Qt exact in 64
** bits, each group brought to 30-bit integers with one common exponent (block
** floating point), the numerators LN - M^2, EN - 2FM + GL and EG - F^2 = |Qs x Qt|^2
** formed exactly from those in 64 bits, two xf quotients. Same precision as
** pl_ana_forms() + curvatures() (30 bits for the largest of each group), a third of
** the instructions. Tangents beyond 2^29 (never for a scene-checked patch) take the
** xf path. */
static void curvatures_fast(const pl_patch_point *pt, pl_nvec3 n, xf *K, xf *H)
{
	pl_vec3 a = pt->d[1][0], b = pt->d[0][1], ss = pt->d[2][0], st = pt->d[1][1], tt = pt->d[0][2];
	int64_t E, F, G, L, M, N, c0, c1, c2, D, nk, nh;
	unsigned se, sl, sc;
	if ((mag32(a.x) | mag32(a.y) | mag32(a.z) | mag32(b.x) | mag32(b.y) | mag32(b.z)) >= (1u << 29)) {
		ana_ff f;
		pl_ana_forms(pt, n, &f);
		curvatures(&f, K, H);
		return;
	}
	E = (int64_t)a.x * a.x + (int64_t)a.y * a.y + (int64_t)a.z * a.z;      /* Q32, < 2^60 */
	F = (int64_t)a.x * b.x + (int64_t)a.y * b.y + (int64_t)a.z * b.z;
	G = (int64_t)b.x * b.x + (int64_t)b.y * b.y + (int64_t)b.z * b.z;
	L = (int64_t)n.x * ss.x + (int64_t)n.y * ss.y + (int64_t)n.z * ss.z;   /* Q46, < 3 * 2^61 */
	M = (int64_t)n.x * st.x + (int64_t)n.y * st.y + (int64_t)n.z * st.z;
	N = (int64_t)n.x * tt.x + (int64_t)n.y * tt.y + (int64_t)n.z * tt.z;
	c0 = (int64_t)a.y * b.z - (int64_t)a.z * b.y;                          /* Q32 */
	c1 = (int64_t)a.z * b.x - (int64_t)a.x * b.z;
	c2 = (int64_t)a.x * b.y - (int64_t)a.y * b.x;
	se = fit_shift(mag64(E) | mag64(F) | mag64(G), 30);
	sl = fit_shift(mag64(L) | mag64(M) | mag64(N), 30);
	sc = fit_shift(mag64(c0) | mag64(c1) | mag64(c2), 30);
	E = shr(E, se); F = shr(F, se); G = shr(G, se);
	L = shr(L, sl); M = shr(M, sl); N = shr(N, sl);
	c0 = shr(c0, sc); c1 = shr(c1, sc); c2 = shr(c2, sc);
	/* all below 2^30 (2^30 itself after rounding up): every sum below is < 2^63 */
	D = c0 * c0 + c1 * c1 + c2 * c2;
	nk = L * N - M * M;
	nh = E * N - 2 * F * M + G * L;
	*K = xf_div(xf_make(nk, 2 * ((int32_t)sl - 46)), xf_make(D, 2 * ((int32_t)sc - 32)));
	*H = xf_div(xf_make(nh, (int32_t)se - 32 + (int32_t)sl - 46),
	            xf_make(D, 2 * ((int32_t)sc - 32) + 1));
}

/* The mode's value from K and H (working units) in world units. */
static xf curvature_from(const pl_ana *a, xf K, xf H)
{
	xf disc, sq;
	if (a->mode == PL_ANALYSIS_GAUSS)
		return xf_ldexp(K, 2 * a->k);
	if (a->mode == PL_ANALYSIS_MEAN)
		return xf_ldexp(H, a->k);
	disc = xf_sub(xf_mul(H, H), K);
	sq = disc.m > 0 ? xf_sqrt(disc) : xf_make(0, 0);
	if (a->mode == PL_ANALYSIS_KMIN)
		return xf_ldexp(xf_sub(H, sq), a->k);
	if (a->mode == PL_ANALYSIS_KMAX)
		return xf_ldexp(xf_add(H, sq), a->k);
	/* radius: 1 / the larger |principal curvature| */
	return xf_ldexp(xf_div(xf_int(1), xf_add(xf_abs(H), sq)), -a->k);
}

/* K and H from the unnormalised normal c = Qs x Qt (|c|^2 = EG - F^2), turned by
** `sign` towards the viewer: with L' = c.Qss = |c| L and so on,
**   K = (L'N' - M'^2) / |c|^4,  H = (EN' - 2FM' + GL') / (2 |c|^3),
** c brought to 30-bit integers first (exponent 2^sc), so L', M', N' (< 3 * 2^55)
** and the numerators are exact in 64 bits after one more common shift. */
static void curvatures_cross(const pl_patch_point *pt, const int64_t c[3], pl_vec3 eye, xf *K, xf *H)
{
	pl_vec3 a = pt->d[1][0], b = pt->d[0][1], ss = pt->d[2][0], st = pt->d[1][1], tt = pt->d[0][2];
	pl_vec3 q = pt->d[0][0];
	unsigned sc = fit_shift(mag64(c[0]) | mag64(c[1]) | mag64(c[2]), 30), se, sl;
	int64_t c0 = shr(c[0], sc), c1 = shr(c[1], sc), c2 = shr(c[2], sc);
	int64_t E, F, G, L, M, N, nk, nh, D;
	xf d, d32;
	/* facing: c . (eye - Q) with |c| < 2^30 and |eye - Q| < 2^31 + 2^20: < 2^63 */
	if (c0 * ((int64_t)eye.x - q.x) + c1 * ((int64_t)eye.y - q.y) + c2 * ((int64_t)eye.z - q.z) < 0) {
		c0 = -c0;
		c1 = -c1;
		c2 = -c2;
	}
	E = (int64_t)a.x * a.x + (int64_t)a.y * a.y + (int64_t)a.z * a.z;      /* Q32, < 2^60 */
	F = (int64_t)a.x * b.x + (int64_t)a.y * b.y + (int64_t)a.z * b.z;
	G = (int64_t)b.x * b.x + (int64_t)b.y * b.y + (int64_t)b.z * b.z;
	L = c0 * ss.x + c1 * ss.y + c2 * ss.z;     /* Q(16 + 32 - sc) */
	M = c0 * st.x + c1 * st.y + c2 * st.z;
	N = c0 * tt.x + c1 * tt.y + c2 * tt.z;
	D = c0 * c0 + c1 * c1 + c2 * c2;           /* Q(64 - 2 sc), < 3 * 2^60 */
	se = fit_shift(mag64(E) | mag64(F) | mag64(G), 30);
	sl = fit_shift(mag64(L) | mag64(M) | mag64(N), 30);
	E = shr(E, se); F = shr(F, se); G = shr(G, se);
	L = shr(L, sl); M = shr(M, sl); N = shr(N, sl);
	nk = L * N - M * M;
	nh = E * N - 2 * F * M + G * L;
	/* exponents: L' = L 2^(sl + sc - 48), E = E 2^(se - 32), |c|^2 = D 2^(2 sc - 64) */
	d = xf_make(D, 2 * (int32_t)sc - 64);
	d32 = xf_mul(d, xf_sqrt(d));
	*K = xf_div(xf_make(nk, 2 * ((int32_t)sl + (int32_t)sc - 48)), xf_mul(d, d));
	*H = xf_div(xf_make(nh, (int32_t)se - 32 + (int32_t)sl + (int32_t)sc - 48), xf_ldexp(d32, 1));
}

/* The curvature value of the mode (world units); -1 without a normal. */
static int curvature_value(const pl_ana *a, const pl_patch_point *pt, pl_vec3 eye, xf *out)
{
	pl_vec3 qs = pt->d[1][0], qt = pt->d[0][1], q = pt->d[0][0];
	uint32_t ma = mag32(qs.x) | mag32(qs.y) | mag32(qs.z), mb = mag32(qt.x) | mag32(qt.y) | mag32(qt.z);
	int64_t c[3];
	xf K, H;
	pl_vec3_cross64(qs, qt, c);
	if ((mag64(c[0]) | mag64(c[1]) | mag64(c[2])) >> 1 > ((uint64_t)ma + mb) << 10 &&
	    (ma | mb) < (1u << 29)) {
		curvatures_cross(pt, c, eye, &K, &H);
	} else {
		/* (nearly) degenerate: the limit normal */
		pl_nvec3 nw;
		if (pl_patch_point_normal(pt, &nw))
			return -1;
		if (((int64_t)eye.x - q.x) * nw.x + ((int64_t)eye.y - q.y) * nw.y +
		    ((int64_t)eye.z - q.z) * nw.z < 0)
			nw = (pl_nvec3){ -nw.x, -nw.y, -nw.z };
		curvatures_fast(pt, nw, &K, &H);
	}
	*out = curvature_from(a, K, H);
	return 0;
}

static const pl_c15 stripe_rgb[2][3] = {
	{ PL_C_ONE / 16, PL_C_ONE / 16, PL_C_ONE / 16 },
	{ PL_C_ONE - PL_C_ONE / 16, PL_C_ONE - PL_C_ONE / 16, PL_C_ONE - PL_C_ONE / 16 }
};

static const pl_c15 cont_rgb[5][3] = {
	{ 0, 0, 0 },
	RGB8(0x1a, 0xc8, 0x1a),   /* G2 */
	RGB8(0xff, 0xd8, 0x00),   /* G1 only */
	RGB8(0xe8, 0x10, 0x10),   /* G0, a kink */
	RGB8(0xe8, 0x10, 0x10)    /* a gap */
};

static void set_rgb(pl_c15 out[3], const pl_c15 c[3])
{
	out[0] = c[0];
	out[1] = c[1];
	out[2] = c[2];
}

/* The mode's value (and colour when out != NULL) at (s, t) of patch p seen along the
** eye-space unit view direction v (towards the viewer). Returns 0 or -1 when
** there is no value (no normal, a normal line missing the light plane). */
/* The unit normal of an evaluated point: Qs x Qt (exact in 64 bits) where it stands
** well above the rounding noise of the Q16 tangents (as pl_patch_point_normal()
** decides), else pl_patch_point_normal()'s limit (after evaluating the second
** derivatives it needs, when pt has only the first). */
static int point_normal(pl_ana *an, const pl_patch *p, pl_patch_point *pt, pl_nvec3 *n)
{
	pl_vec3 a = pt->d[1][0], b = pt->d[0][1];
	int64_t c[3];
	uint32_t ma = mag32(a.x) | mag32(a.y) | mag32(a.z), mb = mag32(b.x) | mag32(b.y) | mag32(b.z);
	uint64_t mc;
	pl_q30 u[3];
	pl_vec3_cross64(a, b, c);
	mc = (c[0] < 0 ? (uint64_t)0 - (uint64_t)c[0] : (uint64_t)c[0]) |
	     (c[1] < 0 ? (uint64_t)0 - (uint64_t)c[1] : (uint64_t)c[1]) |
	     (c[2] < 0 ? (uint64_t)0 - (uint64_t)c[2] : (uint64_t)c[2]);
	if (mc >> 1 <= ((uint64_t)ma + mb) << 10) {
		if (pt->order < 2)
			pl_ana_eval(an, p, pt->s, pt->t, 2, pt);
		return pl_patch_point_normal(pt, n);
	}
	if (pl_normalize64_q30(c[0], c[1], c[2], u))
		return -1;
	*n = (pl_nvec3){ u[0], u[1], u[2] };
	return 0;
}

/* Working-space direction to eye space (the camera's rotation), rounded. */
static pl_nvec3 to_eye(const pl_camera *c, pl_nvec3 n)
{
	pl_nvec3 r;
	r.x = (int32_t)rsar((int64_t)c->rot[0][0] * n.x + (int64_t)c->rot[0][1] * n.y + (int64_t)c->rot[0][2] * n.z, 30);
	r.y = (int32_t)rsar((int64_t)c->rot[1][0] * n.x + (int64_t)c->rot[1][1] * n.y + (int64_t)c->rot[1][2] * n.z, 30);
	r.z = (int32_t)rsar((int64_t)c->rot[2][0] * n.x + (int64_t)c->rot[2][1] * n.y + (int64_t)c->rot[2][2] * n.z, 30);
	return r;
}

static int16_t q15_of(pl_q30 v)
{
	int64_t r = pl_rshr64(v, 15);
	return (int16_t)(r > 32767 ? 32767 : r < -32767 ? -32767 : r);
}

/* -z_e of working-space point q (Q16): the third row of the camera's rotation
** applied to q - eye (each term shifted by 2 first: q - eye may reach 2^32). */
static pl_q16 eye_w(const pl_camera *c, pl_vec3 q)
{
	int64_t z = pl_asr64((int64_t)c->rot[2][0] * ((int64_t)q.x - c->eye.x), 2) +
	            pl_asr64((int64_t)c->rot[2][1] * ((int64_t)q.y - c->eye.y), 2) +
	            pl_asr64((int64_t)c->rot[2][2] * ((int64_t)q.z - c->eye.z), 2);
	return pl_sat32(-pl_rshr64(z, 28), 0);
}

/* The mode's value (and colour when out != NULL) at (s, t) of patch p, seen from
** the camera; (px, py) is the pixel (for the view direction), px < 0 for a point
** that is no pixel's (the automatic range's samples). The normal is turned
** towards the eye: n . (eye - Q) >= 0, exact in 64 bits. Returns 0 or -1 when
** there is no value (no normal, a normal line missing the light plane). */
static int analyse(const pl_frame *fr, pl_ana *a, uint32_t id, const pl_patch *p,
                   const pl_material *mat, pl_q30 s, pl_q30 t, int32_t px, int32_t py, pl_depth d,
                   xf *val, pl_c15 *out)
{
	const pl_camera *cam = &fr->cam;
	pl_patch_point pt;
	pl_nvec3 nw;
	pl_vec3 q;
	int curv = a->mode >= PL_ANALYSIS_GAUSS && a->mode <= PL_ANALYSIS_RADIUS;
	if (curv) {
		/* Within 2^-9 in parameter of a border collapsed to a point the tangent
		** across it has only ~2^11 LSB of Q16 and less (it vanishes like the
		** distance; at 2^-10 its cross product is within 2^10 of the rounding
		** noise): curvature is taken 2^-9 from the edge, where it is good to
		** ~5e-4, which puts the points closer in within ~2 % of their value
		** (measured at the lid knob, docs/analysis.md). */
		const pl_q30 lim = PL_Q30_ONE >> 9;
		unsigned cl;
		if (a->poly.p != p)
			poly_from(&a->poly, p);
		cl = a->poly.collapsed;
		if ((cl & 8u) && s < lim) s = lim;
		if ((cl & 2u) && s > PL_Q30_ONE - lim) s = PL_Q30_ONE - lim;
		if ((cl & 1u) && t < lim) t = lim;
		if ((cl & 4u) && t > PL_Q30_ONE - lim) t = PL_Q30_ONE - lim;
	}
	pl_ana_eval(a, p, s, t, curv ? 2 : 1, &pt);
	if (curv) {
		if (curvature_value(a, &pt, cam->eye, val)) {
			if (out)
				out[0] = out[1] = out[2] = PL_C_ONE / 2;
			return -1;
		}
		if (out)
			pl_ana_colour(a, *val, out);
		return 0;
	}
	if (point_normal(a, p, &pt, &nw)) {
		if (out)
			out[0] = out[1] = out[2] = PL_C_ONE / 2;
		return -1;
	}
	q = pt.d[0][0];
	if (((int64_t)cam->eye.x - q.x) * nw.x + ((int64_t)cam->eye.y - q.y) * nw.y +
	    ((int64_t)cam->eye.z - q.z) * nw.z < 0)
		nw = (pl_nvec3){ -nw.x, -nw.y, -nw.z };
	switch (a->mode) {
	case PL_ANALYSIS_ZEBRA: {
		/* R = 2 (n.v) n - v, the view ray reflected; its angle about the lines. v
		** need not be unit (R scales with it): the pixel's ray (cx - x, y - cy,
		** focal) brought below 2^28, or Q - eye for a sample */
		pl_nvec3 ne = to_eye(cam, nw);
		int64_t v[3], nv, phi, r[3];
		unsigned sh;
		int k;
		if (px >= 0) {
			v[0] = (int64_t)cam->cx - (px * PL_Q16_ONE + PL_Q16_ONE / 2);
			v[1] = (int64_t)(py * PL_Q16_ONE + PL_Q16_ONE / 2) - cam->cy;
			v[2] = cam->focal;
		} else {
			pl_vec3 e;
			pl_camera_to_eye(cam, q, &e);
			v[0] = -(int64_t)e.x;
			v[1] = -(int64_t)e.y;
			v[2] = -(int64_t)e.z;
		}
		sh = fit_shift(mag64(v[0]) | mag64(v[1]) | mag64(v[2]), 28);
		for (k = 0; k < 3; k++)
			v[k] = shr(v[k], sh);
		nv = rsar(ne.x * v[0] + ne.y * v[1] + ne.z * v[2], 30);    /* < 2^29 */
		r[0] = rsar(2 * nv * ne.x, 30) - v[0];
		r[1] = rsar(2 * nv * ne.y, 30) - v[1];
		r[2] = rsar(2 * nv * ne.z, 30) - v[2];
		phi = pl_ana_atan2(r[0] * a->zb.x + r[1] * a->zb.y + r[2] * a->zb.z,
		                   r[0] * a->zc.x + r[1] * a->zc.y + r[2] * a->zc.z);
		*val = xf_make(phi, -32);
		if (out)
			set_rgb(out, stripe_rgb[((uint64_t)(phi + 180 * PL_ANALYSIS_ONE) /
			                         (uint64_t)a->zstep) & 1]);
		return 0;
	}
	case PL_ANALYSIS_CONTINUITY: {
		pl_nvec3 ne, v;
		pl_vec3 e = { 0, 0, 0 };
		pl_q30 u[3];
		int cls = pl_ana_cont_pixel(fr, a, id, &pt, eye_w(cam, q));
		*val = xf_int(cls);
		if (!out)
			return 0;
		if (cls) {
			set_rgb(out, cont_rgb[cls]);
			return 0;
		}
		ne = to_eye(cam, nw);
		if (px >= 0) {
			/* the pipeline's own shading of the exact normal (lights, shadows) */
			int16_t m[3];
			m[0] = q15_of(ne.x);
			m[1] = q15_of(ne.y);
			m[2] = q15_of(ne.z);
			pl_shade_fragment(fr, mat, m, px, py, d, out);
			return 0;
		}
		pl_camera_to_eye(cam, q, &e);
		if (pl_normalize_q30(-e.x, -e.y, -e.z, u))
			v = (pl_nvec3){ 0, 0, PL_Q30_ONE };
		else
			v = (pl_nvec3){ u[0], u[1], u[2] };
		pl_shade_point(&fr->shader, mat, ne, v, e, out);
		return 0;
	}
	case PL_ANALYSIS_HIGHLIGHT: {
		/* Beier & Chen: the normal line P + mu n meets the light plane (point A,
		** normal M) at mu = (A - P).M / n.M; lambda = (P + mu n - A).F */
		int64_t dx = (int64_t)a->ha.x - q.x, dy = (int64_t)a->ha.y - q.y, dz = (int64_t)a->ha.z - q.z;
		xf nm = xf_make(dot60(nw, a->hm), -60), mu, lam;
		if (xf_cmp(xf_abs(nm), xf_make(1, -12)) < 0) {
			if (out)
				set_rgb(out, stripe_rgb[0]);
			return -1;   /* the normal line runs (nearly) parallel to the plane */
		}
		mu = xf_div(xf_make(dx * a->hm.x + dy * a->hm.y + dz * a->hm.z, -46), nm);
		lam = xf_add(xf_neg(xf_make(dx * a->hf.x + dy * a->hf.y + dz * a->hf.z, -46)),
		             xf_mul(mu, xf_make(dot60(nw, a->hf), -60)));
		*val = xf_ldexp(lam, -a->k);
		if (out)
			set_rgb(out, stripe_rgb[xf_floor(xf_mul(lam, a->hinv)) & 1]);
		return 0;
	}
	case PL_ANALYSIS_ISOPHOTE: {
		pl_nvec3 l = a->light;
		if (a->light_point &&
		    pl_vec3_unit(pl_vec3_sub(a->light_pos, q), &l))
			l = (pl_nvec3){ 0, 0, PL_Q30_ONE };
		*val = xf_make(dot30(nw, l), -30);
		break;
	}
	case PL_ANALYSIS_DRAFT: {
		int32_t x = dot30(nw, a->pull);
		int64_t c2 = ((int64_t)1 << 60) - (int64_t)x * x;
		int64_t c = (int64_t)pl_isqrt64(c2 > 0 ? (uint64_t)c2 : 0);
		*val = xf_make(pl_ana_atan2(x, c), -32);
		break;
	}
	default:
		return -1;
	}
	if (out)
		pl_ana_colour(a, *val, out);
	return 0;
}


static int ana_shade(const pl_frame *fr, uint32_t id, const pl_q30 st[2], int32_t x, pl_depth d,
                     int16_t n15[3], pl_nvec3 *n30, pl_c15 out[3])
{
	pl_ana *a = fr->ana;
	const pl_material *mat;
	const pl_patch *p = pl_ana_patch(a, fr->scene, id, &mat);
	int64_t vx, vy, vz;
	xf val;
	if (!p || x < 0 || x >= a->width)
		return 0;
	/* the fragment's own normal, turned towards the viewer for aux: the view
	** direction up to its length (pl_frame_view_dir() before normalising) */
	vx = (int64_t)fr->cam.cx - (x * PL_Q16_ONE + PL_Q16_ONE / 2);
	vy = (int64_t)(fr->pipe.y * PL_Q16_ONE + PL_Q16_ONE / 2) - fr->cam.cy;
	vz = fr->cam.focal;
	if (n15 && n15[0] * vx + n15[1] * vy + n15[2] * vz < 0) {
		n15[0] = (int16_t)-n15[0];
		n15[1] = (int16_t)-n15[1];
		n15[2] = (int16_t)-n15[2];
	}
	if (n30 && pl_asr64(n30->x * vx + n30->y * vy, 1) + pl_asr64(n30->z * vz, 1) < 0)
		*n30 = (pl_nvec3){ -n30->x, -n30->y, -n30->z };
	if (a->mode == PL_ANALYSIS_CONTINUITY && (n15 || n30)) {
		/* the border lines over the fragment's own shading (as without analysis) */
		pl_patch_point pt;
		int cls;
		pl_ana_eval(a, p, st[0], st[1], 1, &pt);
		cls = pl_ana_cont_pixel(fr, a, id, &pt, eye_w(&fr->cam, pt.d[0][0]));
		a->val[a->cur][x] = cls * PL_ANALYSIS_ONE;
		if (cls) {
			set_rgb(out, cont_rgb[cls]);
		} else if (n15) {
			pl_shade_fragment(fr, mat, n15, x, fr->pipe.y, d, out);
		} else {
			int16_t m[3];
			m[0] = q15_of(n30->x);
			m[1] = q15_of(n30->y);
			m[2] = q15_of(n30->z);
			pl_shade_fragment(fr, mat, m, x, fr->pipe.y, d, out);
		}
		return 1;
	}
	a->val[a->cur][x] = analyse(fr, a, id, p, mat, st[0], st[1], x, fr->pipe.y, d, &val, out) == 0
	                        ? xf_fixed(val, 32) : PL_ANALYSIS_NONE;
	return 1;
}

/* ---- the frame ------------------------------------------------------------------------ */

static int is_curvature(int mode)
{
	return mode >= PL_ANALYSIS_GAUSS && mode <= PL_ANALYSIS_RADIUS;
}

#ifndef PL_ANALYSIS_SAMPLES
#define PL_ANALYSIS_SAMPLES 1024   /* automatic range: (s, t) samples over all patches */
#endif

typedef struct sample { xf v, w; } sample;

static uint32_t scene_patches(const pl_scene *s)
{
	uint32_t i, n = 0;
	for (i = 0; i < s->nobj; i++)
		if (s->obj[i].patches)
			n += s->obj[i].patches->n;
	return n;
}

/* samples per side of each patch's grid for the automatic range */
static uint32_t grid_side(const pl_scene *s)
{
	uint32_t np = scene_patches(s), n = 16;
	while (n > 2 && (uint64_t)n * n * np > PL_ANALYSIS_SAMPLES)
		n--;
	return n;
}

static size_t ana_arena_bytes(const pl_frame *fr)
{
	const pl_analysis *p = fr->opts->analysis;
	size_t n = sizeof(pl_ana) + 2 * ((size_t)fr->width * sizeof(int64_t) + PL_ARENA_ALIGN) +
	           PL_ARENA_ALIGN;
	size_t tmp = 0;
	if (!p || p->mode == PL_ANALYSIS_OFF)
		return 0;
	if (is_curvature((int)p->mode) && p->lo >= p->hi) {
		uint32_t g = grid_side(fr->scene);
		tmp = (size_t)g * g * scene_patches(fr->scene) * sizeof(sample) + PL_ARENA_ALIGN;
	}
	if (p->mode == PL_ANALYSIS_CONTINUITY)
		n += pl_ana_cont_bytes(fr);
	return n + tmp;
}

static void heap_down(sample *h, size_t n, size_t i)
{
	for (;;) {
		size_t c = 2 * i + 1;
		sample t;
		if (c >= n)
			return;
		if (c + 1 < n && xf_cmp(h[c + 1].v, h[c].v) > 0)
			c++;
		if (xf_cmp(h[c].v, h[i].v) <= 0)
			return;
		t = h[i];
		h[i] = h[c];
		h[c] = t;
		i = c;
	}
}

static void sort_samples(sample *h, size_t n)
{
	size_t i;
	for (i = n / 2; i-- > 0;)
		heap_down(h, n, i);
	for (i = n; i-- > 1;) {
		sample t = h[0];
		h[0] = h[i];
		h[i] = t;
		heap_down(h, i, 0);
	}
}

/* The value at the weighted fraction q (Q16) of the sorted samples. */
static xf quantile(const sample *h, size_t n, xf total, int32_t q)
{
	xf target = xf_mul(total, xf_make(q, -16)), acc = xf_make(0, 0);
	size_t i;
	for (i = 0; i < n; i++) {
		acc = xf_add(acc, h[i].w);
		if (xf_cmp(acc, target) >= 0)
			return h[i].v;
	}
	return h[n - 1].v;
}

/* Automatic range: the pct and 100 - pct percentiles of the mode's value over an
** n x n grid of (s, t) cell centres on every patch, each sample weighted by the
** image area its cell covers, |(Qs x Qt) . (eye - P)| / |eye - P|^3 (pixels per
** unit parameter area up to the constant focal^2), and kept only when it projects
** into the image in front of the near plane. Hidden samples are counted too: the
** frame's visibility is unknown before its first line is emitted. */
static int auto_range(pl_frame *fr, pl_ana *a)
{
	const pl_scene *sc = fr->scene;
	uint32_t g = grid_side(sc), np = scene_patches(sc), i, k, si, ti;
	size_t mark = pl_arena_mark(fr->arena), n = 0;
	sample *h = pl_arena_array(fr->arena, (size_t)g * g * (np ? np : 1), sizeof *h);
	int32_t pct = (int32_t)(a->p->pct ? a->p->pct : 5);
	xf total = xf_make(0, 0);
	if (!h)
		return PL_ERR_NOMEM;
	for (i = 0; i < sc->nobj; i++) {
		const pl_patchset *ps = sc->obj[i].patches;
		for (k = 0; ps && k < ps->n; k++) {
			const pl_patch *p = &ps->patch[k];
			for (si = 0; si < g; si++)
				for (ti = 0; ti < g; ti++) {
					pl_q30 s = (pl_q30)(((2 * (int64_t)si + 1) * PL_Q30_ONE) / (2 * (int64_t)g));
					pl_q30 t = (pl_q30)(((2 * (int64_t)ti + 1) * PL_Q30_ONE) / (2 * (int64_t)g));
					pl_patch_point pt;
					pl_vec3 e, q, b, d;
					pl_q16 ix, iy;
					pl_depth z;
					int64_t c[3];
					xf w, d2, val;
					pl_ana_eval(a, p, s, t, 1, &pt);
					if (pl_camera_to_eye(&fr->cam, pt.d[0][0], &e) ||
					    pl_camera_project(&fr->cam, e, &ix, &iy, &z) || z == PL_DEPTH_FAR ||
					    ix < 0 || iy < 0 || ix >= fr->width * PL_Q16_ONE ||
					    iy >= fr->height * PL_Q16_ONE)
						continue;
					if (analyse(fr, a, 0, p, NULL, s, t, -1, 0, 0, &val, NULL))
						continue;
					q = pt.d[0][0];
					b = fr->cam.eye;
					d = pl_vec3_sub(b, q);
					pl_vec3_cross64(pt.d[1][0], pt.d[0][1], c);
					/* (Qs x Qt) . d: Q32 * Q16, each term below 2^(51 + 21) -> xf sum */
					w = xf_add(xf_add(xf_mul(xf_make(c[0], -32), xf_make(d.x, -16)),
					                  xf_mul(xf_make(c[1], -32), xf_make(d.y, -16))),
					           xf_mul(xf_make(c[2], -32), xf_make(d.z, -16)));
					d2 = xf_make(pl_vec3_dot64(d, d), -32);
					w = xf_div(xf_abs(w), xf_mul(d2, xf_sqrt(d2)));
					h[n].v = val;
					h[n].w = w;
					total = xf_add(total, w);
					n++;
				}
		}
	}
	if (n == 0 || !total.m) {
		a->lo = xf_int(a->mode == PL_ANALYSIS_RADIUS ? 0 : -1);
		a->hi = xf_int(1);
	} else {
		sort_samples(h, n);
		a->lo = quantile(h, n, total, pct * 65536 / 100);
		a->hi = quantile(h, n, total, (100 - pct) * 65536 / 100);
	}
	pl_arena_release(fr->arena, mark);
	return 0;
}

/* a x b of Q30 vectors, normalised (0 when parallel). */
static int cross_unit(pl_nvec3 a, pl_nvec3 b, pl_nvec3 *r)
{
	pl_q30 u[3];
	int rc = pl_normalize64_q30((int64_t)a.y * b.z - (int64_t)a.z * b.y,
	                            (int64_t)a.z * b.x - (int64_t)a.x * b.z,
	                            (int64_t)a.x * b.y - (int64_t)a.y * b.x, u);
	*r = (pl_nvec3){ u[0], u[1], u[2] };
	return rc;
}

static pl_nvec3 unit_or(pl_vec3 v, pl_nvec3 def)
{
	pl_nvec3 u;
	if ((v.x == 0 && v.y == 0 && v.z == 0) || pl_vec3_unit(v, &u))
		return def;
	return u;
}

/* Centre and radius of the scene's bounding sphere (working units). */
static void scene_sphere(const pl_scene *s, pl_vec3 *c, pl_q16 *r)
{
	pl_vec3 d;
	c->x = (pl_q16)(((int64_t)s->lo.x + s->hi.x) / 2);
	c->y = (pl_q16)(((int64_t)s->lo.y + s->hi.y) / 2);
	c->z = (pl_q16)(((int64_t)s->lo.z + s->hi.z) / 2);
	d = pl_vec3_sub(s->hi, *c);
	*r = (pl_q16)pl_isqrt64((uint64_t)pl_vec3_dot64(d, d));
	if (*r < PL_Q16_ONE / 256)
		*r = PL_Q16_ONE / 256;
}

static void setup_vectors(pl_frame *fr, pl_ana *a)
{
	const pl_analysis *p = a->p;
	const pl_camera *cam = &fr->cam;
	pl_vec3 c;
	pl_q16 r;
	scene_sphere(fr->scene, &c, &r);
	if (a->mode == PL_ANALYSIS_ISOPHOTE) {
		/* the first light in working space (the shader keeps it in eye space) */
		const pl_lighting *l = &fr->opts->lighting;
		if (l->n > 0 && l->light[0].kind == PL_LIGHT_POINT) {
			a->light_point = 1;
			a->light_pos = l->light[0].v;
		}
		a->light = unit_or(l->n > 0 ? l->light[0].v : pl_vec3_make(PL_Q16(1), PL_Q16(-2), PL_Q16(2)),
		                   (pl_nvec3){ 0, 0, PL_Q30_ONE });
	}
	if (a->mode == PL_ANALYSIS_ZEBRA) {
		/* the lines in eye space; the basis across them from the least aligned axis */
		pl_nvec3 d = { PL_Q30_ONE, 0, 0 }, ax;
		int32_t mx, my, mz;
		if (p->lines.x || p->lines.y || p->lines.z)
			d = pl_camera_dir_to_eye(cam, unit_or(p->lines, (pl_nvec3){ PL_Q30_ONE, 0, 0 }));
		mx = d.x < 0 ? -d.x : d.x;
		my = d.y < 0 ? -d.y : d.y;
		mz = d.z < 0 ? -d.z : d.z;
		ax = mx <= my && mx <= mz ? (pl_nvec3){ PL_Q30_ONE, 0, 0 }
		   : my <= mz ? (pl_nvec3){ 0, PL_Q30_ONE, 0 } : (pl_nvec3){ 0, 0, PL_Q30_ONE };
		cross_unit(d, ax, &a->zc);
		cross_unit(d, a->zc, &a->zb);
		a->zstep = p->stripe ? p->stripe : 15 * PL_ANALYSIS_ONE;
	} else if (a->mode == PL_ANALYSIS_HIGHLIGHT) {
		const pl_lighting *l = &fr->opts->lighting;
		pl_vec3 ld = pl_vec3_make(PL_Q16(1), PL_Q16(-2), PL_Q16(2));
		pl_nvec3 e;
		int64_t em;
		if (l->n > 0)
			ld = l->light[0].kind == PL_LIGHT_POINT ? pl_vec3_sub(l->light[0].v, c) : l->light[0].v;
		a->hm = unit_or(ld, (pl_nvec3){ 0, 0, PL_Q30_ONE });
		e = unit_or(p->lines, (pl_nvec3){ 0, 0, PL_Q30_ONE });
		/* the lines lie in the plane: drop their component along M */
		em = pl_rshr64(dot60(e, a->hm), 30);
		e.x = pl_sat32(e.x - pl_rshr64(em * a->hm.x, 30), 0);
		e.y = pl_sat32(e.y - pl_rshr64(em * a->hm.y, 30), 0);
		e.z = pl_sat32(e.z - pl_rshr64(em * a->hm.z, 30), 0);
		if (cross_unit(a->hm, e, &a->hf) ||
		    (a->hf.x / 1024 == 0 && a->hf.y / 1024 == 0 && a->hf.z / 1024 == 0))
			cross_unit(a->hm, (pl_nvec3){ PL_Q30_ONE, 0, 0 }, &a->hf);
		a->ha.x = pl_sat32((int64_t)c.x + pl_rshr64(2 * (int64_t)r * a->hm.x, 30), 0);
		a->ha.y = pl_sat32((int64_t)c.y + pl_rshr64(2 * (int64_t)r * a->hm.y, 30), 0);
		a->ha.z = pl_sat32((int64_t)c.z + pl_rshr64(2 * (int64_t)r * a->hm.z, 30), 0);
		/* 1 / period in working units */
		a->hinv = p->stripe ? xf_div(xf_int(1), xf_make(p->stripe, a->k - 32))
		                    : xf_div(xf_int(3), xf_make(r, -16));
	} else if (a->mode == PL_ANALYSIS_DRAFT) {
		pl_nvec3 up = { cam->rot[1][0], cam->rot[1][1], cam->rot[1][2] };
		a->pull = unit_or(p->pull, up);
		a->draft = (p->draft_deg ? p->draft_deg : 3 * PL_Q16_ONE) * (int64_t)65536;
	}
}

static void set_inv(pl_ana *a)
{
	if (a->map == MAP_DIV) {
		xf m = xf_abs(a->lo), h = xf_abs(a->hi);
		if (xf_cmp(h, m) > 0)
			m = h;
		a->inv = m.m ? xf_div(xf_int(1), xf_ldexp(m, 1)) : xf_int(1);
	} else {
		xf d = xf_sub(a->hi, a->lo);
		a->inv = d.m > 0 ? xf_div(xf_int(1), d) : xf_int(1);
	}
}

static int ana_init(pl_frame *fr)
{
	const pl_analysis *p = fr->opts->analysis;
	pl_ana *a;
	int32_t x;
	int err;
	if (!p || p->mode == PL_ANALYSIS_OFF)
		return 0;
	a = pl_arena_alloc(fr->arena, sizeof *a);
	if (!a)
		return PL_ERR_NOMEM;
	memset(a, 0, sizeof *a);
	a->p = p;
	a->mode = (int)p->mode;
	a->k = p->unit_log2;
	a->width = fr->width;
	a->last_id = 0xffffffffu;
	a->val[0] = pl_arena_array(fr->arena, (size_t)fr->width, sizeof(int64_t));
	a->val[1] = pl_arena_array(fr->arena, (size_t)fr->width, sizeof(int64_t));
	if (!a->val[0] || !a->val[1])
		return PL_ERR_NOMEM;
	for (x = 0; x < fr->width; x++)
		a->val[0][x] = a->val[1][x] = PL_ANALYSIS_NONE;
	setup_vectors(fr, a);
	switch (a->mode) {
	case PL_ANALYSIS_RADIUS:
		a->map = MAP_SEQ;
		break;
	case PL_ANALYSIS_ISOPHOTE:
		a->map = MAP_STEP;
		a->bands = p->bands ? p->bands : 20;
		break;
	case PL_ANALYSIS_DRAFT:
		a->map = MAP_DRAFT;
		break;
	case PL_ANALYSIS_ZEBRA:
	case PL_ANALYSIS_HIGHLIGHT:
	case PL_ANALYSIS_CONTINUITY:
		a->map = MAP_NONE;
		break;
	default:
		a->map = MAP_DIV;
		break;
	}
	if (p->lo < p->hi) {
		a->lo = xf_make(p->lo, -32);
		a->hi = xf_make(p->hi, -32);
	} else if (is_curvature(a->mode)) {
		a->automatic = 1;
		if ((err = auto_range(fr, a)))
			return err;
		if (xf_cmp(a->lo, a->hi) >= 0) {   /* one value everywhere: widen */
			xf m = xf_abs(a->lo);
			m = m.m ? m : xf_int(1);
			a->lo = xf_sub(a->lo, xf_ldexp(m, -3));
			a->hi = xf_add(a->hi, xf_ldexp(m, -3));
		}
	} else if (a->mode == PL_ANALYSIS_DRAFT) {
		a->lo = xf_int(-90);
		a->hi = xf_int(90);
	} else {
		a->lo = xf_int(-1);
		a->hi = xf_int(1);
	}
	set_inv(a);
	if (a->mode == PL_ANALYSIS_CONTINUITY && (err = pl_ana_cont_init(fr, a)))
		return err;
	a->legend = p->legend;
	pl_ana_legend_setup(fr, a);
	fr->ana = a;
	return 0;
}

static const int64_t *ana_values(pl_frame *fr)
{
	pl_ana *a = fr->ana;
	const int64_t *v;
	int32_t x;
	if (!a)
		return NULL;
	/* hand out this line's values and start the next line on the other buffer */
	v = a->val[a->cur];
	a->cur ^= 1;
	for (x = 0; x < a->width; x++)
		a->val[a->cur][x] = PL_ANALYSIS_NONE;
	return v;
}

static void ana_line_end(pl_frame *fr)
{
	if (fr->ana && fr->ana->legend)
		pl_ana_legend_row(fr, fr->ana);
}

static int ana_check(const pl_analysis *a)
{
	return pl_analysis_check(a);
}

static const struct pl_analysis_impl impl = {
	ana_check, ana_arena_bytes, ana_init, ana_shade, ana_line_end, ana_values
};
