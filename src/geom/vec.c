/* Vector helpers: Q16.16 points and vectors, Q2.30 directions. */
#include "../core.h"

pl_vec3 pl_vec3_sub(pl_vec3 a, pl_vec3 b)
{
	return pl_vec3_make(pl_sat32((int64_t)a.x - b.x, NULL), pl_sat32((int64_t)a.y - b.y, NULL),
	                    pl_sat32((int64_t)a.z - b.z, NULL));
}

pl_vec3 pl_vec3_add(pl_vec3 a, pl_vec3 b)
{
	return pl_vec3_make(pl_sat32((int64_t)a.x + b.x, NULL), pl_sat32((int64_t)a.y + b.y, NULL),
	                    pl_sat32((int64_t)a.z + b.z, NULL));
}

int64_t pl_vec3_dot64(pl_vec3 a, pl_vec3 b)
{
	/* Each product is at most 2^62 in magnitude, their sum up to 3 * 2^62: add the
	** high and low 32-bit halves separately, then recombine with saturation. */
	int64_t p[3], hi = 0;
	uint64_t lo = 0;
	int i;
	p[0] = (int64_t)a.x * b.x;
	p[1] = (int64_t)a.y * b.y;
	p[2] = (int64_t)a.z * b.z;
	for (i = 0; i < 3; i++) {
		hi += pl_asr64(p[i], 32);
		lo += (uint64_t)p[i] & 0xFFFFFFFFu;
	}
	hi += (int64_t)(lo >> 32);
	if (hi > INT32_MAX)
		return INT64_MAX;
	if (hi < INT32_MIN)
		return INT64_MIN;
	return hi * ((int64_t)1 << 32) + (int64_t)(lo & 0xFFFFFFFFu);
}

void pl_vec3_cross64(pl_vec3 a, pl_vec3 b, int64_t out[3])
{
	/* |p - q| <= 2^62 + 2^62 - 2^31 < 2^63 for any int32 components */
	out[0] = (int64_t)a.y * b.z - (int64_t)a.z * b.y;
	out[1] = (int64_t)a.z * b.x - (int64_t)a.x * b.z;
	out[2] = (int64_t)a.x * b.y - (int64_t)a.y * b.x;
}

int pl_vec3_unit(pl_vec3 v, pl_nvec3 *u)
{
	pl_q30 o[3];
	int r = pl_normalize_q30(v.x, v.y, v.z, o);
	u->x = o[0];
	u->y = o[1];
	u->z = o[2];
	return r;
}

pl_q30 pl_nvec3_dot(pl_nvec3 a, pl_nvec3 b)
{
	int64_t p[3];
	p[0] = (int64_t)a.x * b.x;
	p[1] = (int64_t)a.y * b.y;
	p[2] = (int64_t)a.z * b.z;
	return pl_sumshr_sat(p, 3, 30, NULL);
}
