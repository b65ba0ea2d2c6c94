/* 4x4 Q16.16 matrices, and the gluLookAt / gluPerspective matrices.
**
** Sources: the GLU 1.3 man pages for the formulas, the SGI GLU reference
** implementation (libutil/project.c) for the normalisation of the side vector.
*/
#include "../core.h"

void pl_mat4_identity(pl_mat4 *m)
{
	int i, j;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			m->m[i][j] = i == j ? PL_Q16_ONE : 0;
}

int pl_mat4_mul(pl_mat4 *r, const pl_mat4 *a, const pl_mat4 *b)
{
	pl_mat4 t;   /* r may alias a or b */
	int i, j, k, ovf = 0;
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++) {
			int64_t p[4];
			for (k = 0; k < 4; k++)
				p[k] = (int64_t)a->m[i][k] * b->m[k][j];
			t.m[i][j] = pl_sumshr_sat(p, 4, 16, &ovf);
		}
	*r = t;
	return ovf ? PL_ERR_RANGE : 0;
}

int pl_mat4_apply(const pl_mat4 *m, pl_vec3 p, pl_q16 out[4])
{
	int i, ovf = 0;
	for (i = 0; i < 4; i++) {
		int64_t q[4];
		q[0] = (int64_t)m->m[i][0] * p.x;
		q[1] = (int64_t)m->m[i][1] * p.y;
		q[2] = (int64_t)m->m[i][2] * p.z;
		q[3] = (int64_t)m->m[i][3] * PL_Q16_ONE;
		out[i] = pl_sumshr_sat(q, 4, 16, &ovf);
	}
	return ovf ? PL_ERR_RANGE : 0;
}

/* v / 2^k rounded, for a 64-bit value of either sign (k >= 1). */
static int64_t shr_round(int64_t v, unsigned k)
{
	return pl_rshr64(v, k);
}

int pl_mat3_look_at(pl_q30 rot[3][3], pl_vec3 eye, pl_vec3 at, pl_vec3 up)
{
	int64_t d[3], s[3], c[3], mx = 0;
	pl_q30 f[3], u[3], sn[3], un[3];
	uint64_t sq = 0;
	unsigned k = 0;
	int i;
	d[0] = (int64_t)at.x - eye.x;            /* |d| < 2^32 */
	d[1] = (int64_t)at.y - eye.y;
	d[2] = (int64_t)at.z - eye.z;
	if (pl_normalize64_q30(d[0], d[1], d[2], f))
		return PL_ERR_GEOM;                  /* eye == at */
	if (pl_normalize_q30(up.x, up.y, up.z, u))
		return PL_ERR_GEOM;                  /* up == 0 */
	/* Parallel test on the unit vectors: |f x u| = sin(angle), with errors
	** ~2^-29, far below the 2^-20 tolerance. c in Q60, compared in Q30. */
	c[0] = (int64_t)f[1] * u[2] - (int64_t)f[2] * u[1];
	c[1] = (int64_t)f[2] * u[0] - (int64_t)f[0] * u[2];
	c[2] = (int64_t)f[0] * u[1] - (int64_t)f[1] * u[0];
	for (i = 0; i < 3; i++) {
		int64_t v = shr_round(c[i], 30);     /* |v| <= 2^31 */
		sq += (uint64_t)(v * v);
	}
	if (sq < ((uint64_t)1 << 20))            /* |sin| < 2^-20 (in Q30: 2^10) */
		return PL_ERR_GEOM;
	/* The side vector from the exact integers: d (rounded to 30 bits only when
	** larger) x up, |products| <= 2^61, so exact in int64. */
	for (i = 0; i < 3; i++) {
		int64_t a = d[i] < 0 ? -d[i] : d[i];
		if (a > mx) mx = a;
	}
	while ((mx >> k) >= ((int64_t)1 << 30))
		k++;
	if (k)
		for (i = 0; i < 3; i++)
			d[i] = shr_round(d[i], k);
	s[0] = d[1] * up.z - d[2] * up.y;
	s[1] = d[2] * up.x - d[0] * up.z;
	s[2] = d[0] * up.y - d[1] * up.x;
	if (pl_normalize64_q30(s[0], s[1], s[2], sn))
		return PL_ERR_GEOM;                  /* cannot happen after the test above */
	/* u = s x f, Q60, |products| <= 2^60 */
	c[0] = (int64_t)sn[1] * f[2] - (int64_t)sn[2] * f[1];
	c[1] = (int64_t)sn[2] * f[0] - (int64_t)sn[0] * f[2];
	c[2] = (int64_t)sn[0] * f[1] - (int64_t)sn[1] * f[0];
	if (pl_normalize64_q30(c[0], c[1], c[2], un))
		return PL_ERR_GEOM;
	for (i = 0; i < 3; i++) {
		rot[0][i] = sn[i];
		rot[1][i] = un[i];
		rot[2][i] = -f[i];
	}
	return 0;
}

int pl_mat4_look_at(pl_mat4 *m, pl_vec3 eye, pl_vec3 at, pl_vec3 up)
{
	pl_q30 rot[3][3];
	int i, j, ovf = 0, err = pl_mat3_look_at(rot, eye, at, up);
	if (err)
		return err;
	for (i = 0; i < 3; i++) {
		int64_t p[3];
		for (j = 0; j < 3; j++)
			m->m[i][j] = (pl_q16)shr_round(rot[i][j], 14);
		/* translation -R eye, from the Q2.30 rows (Q46 products) */
		p[0] = -((int64_t)rot[i][0] * eye.x);
		p[1] = -((int64_t)rot[i][1] * eye.y);
		p[2] = -((int64_t)rot[i][2] * eye.z);
		m->m[i][3] = pl_sumshr_sat(p, 3, 30, &ovf);
	}
	m->m[3][0] = m->m[3][1] = m->m[3][2] = 0;
	m->m[3][3] = PL_Q16_ONE;
	return ovf ? PL_ERR_RANGE : 0;
}

int pl_mat4_perspective(pl_mat4 *m, pl_q16 fovy_deg, pl_q16 aspect, pl_q16 znear, pl_q16 zfar)
{
	int64_t cot;
	int i, j, ovf = 0;
	if (fovy_deg <= 0 || fovy_deg >= 180 * PL_Q16_ONE || aspect <= 0 || znear <= 0 ||
	    zfar <= znear)
		return PL_ERR_GEOM;
	/* f = cot(fovy / 2) = tan((180 - fovy) / 2), Q32.32, < 2^55 */
	cot = pl_tan_half_deg_q32(180 * PL_Q16_ONE - fovy_deg, NULL);
	for (i = 0; i < 4; i++)
		for (j = 0; j < 4; j++)
			m->m[i][j] = 0;
	m->m[0][0] = pl_sat32(pl_div64_round(cot, aspect, NULL), &ovf);      /* Q32 / Q16 */
	m->m[1][1] = pl_sat32(pl_rshr64(cot, 16), &ovf);
	m->m[2][2] = pl_sat32(pl_div64_round(((int64_t)zfar + znear) * PL_Q16_ONE,
	                                     (int64_t)znear - zfar, NULL), &ovf);
	m->m[2][3] = pl_sat32(pl_div64_round(2 * ((int64_t)zfar * znear),       /* < 2^63 */
	                                     (int64_t)znear - zfar, NULL), &ovf);
	m->m[3][2] = -PL_Q16_ONE;
	return ovf ? PL_ERR_RANGE : 0;
}
