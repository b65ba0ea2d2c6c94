/* The camera: gluLookAt + gluPerspective + viewport in the form the rasterisers
** use. Conventions (geom.h): OpenGL eye space, image y down, pixel centres at
** half-integers; image x = cx + focal x_e / w, image y = cy - focal y_e / w,
** w = -z_e; window depth (2^32 - 1) f / (f - n) (1 - n / w).
*/
#include "../core.h"

#define GUARD_Q16 ((int64_t)PL_GUARD_PIXELS * PL_Q16_ONE)

int pl_camera_init(pl_camera *c, pl_vec3 eye, pl_vec3 at, pl_vec3 up, pl_q16 fovy_deg,
                   int32_t width, int32_t height, pl_q16 znear, pl_q16 zfar)
{
	pl_camera k;
	int64_t cot, focal, dfn, num, q, r, b;
	int err;
	if (!c || width < 1 || width > PL_MAX_WIDTH || height < 1 || height > PL_MAX_HEIGHT ||
	    width >= 2 * PL_GUARD_PIXELS || height >= 2 * PL_GUARD_PIXELS)
		return PL_ERR_ARG;
	if (fovy_deg <= 0 || fovy_deg >= 180 * PL_Q16_ONE || znear <= 0 || zfar <= znear)
		return PL_ERR_GEOM;
	memset(&k, 0, sizeof k);
	err = pl_mat3_look_at(k.rot, eye, at, up);
	if (err)
		return err;
	/* focal = H/2 cot(fovy/2) in Q16: H cot_q32 / 2^17 (cot < 2^55) */
	cot = pl_tan_half_deg_q32(180 * PL_Q16_ONE - fovy_deg, NULL);
	if (cot > INT64_MAX / height)
		return PL_ERR_RANGE;
	focal = pl_rshr64(cot * height, 17);
	if (focal < 1 || focal > INT32_MAX)
		return PL_ERR_RANGE;
	/* depth_a = round(M f / (f - n)), depth_b = round(M f n / (f - n)) with
	** M = 2^32 - 1 and the raw Q16 integers; M f < 2^63. */
	dfn = (int64_t)zfar - znear;                           /* [1, 2^31) */
	num = (int64_t)UINT32_MAX * zfar;
	q = num / dfn;
	r = num % dfn;
	k.depth_a = q + (r >= dfn - r);
	/* M f n / (f - n) = q n + r n / (f - n), r n < 2^62 */
	if (q > (INT64_MAX - znear) / znear)
		return PL_ERR_RANGE;
	b = pl_div64_round(r * znear, dfn, NULL);
	k.depth_b = q * znear + b;
	k.width = width;
	k.height = height;
	k.eye = eye;
	k.znear = znear;
	k.zfar = zfar;
	k.focal = (pl_q16)focal;
	k.cx = width * (PL_Q16_ONE / 2);
	k.cy = height * (PL_Q16_ONE / 2);
	*c = k;
	return 0;
}

int pl_camera_to_eye(const pl_camera *c, pl_vec3 p, pl_vec3 *e)
{
	int64_t d[3], q[3];
	int32_t o[3];
	int i, ovf = 0;
	d[0] = (int64_t)p.x - c->eye.x;          /* |d| < 2^32, |rot d| terms < 2^63 */
	d[1] = (int64_t)p.y - c->eye.y;
	d[2] = (int64_t)p.z - c->eye.z;
	for (i = 0; i < 3; i++) {
		q[0] = c->rot[i][0] * d[0];
		q[1] = c->rot[i][1] * d[1];
		q[2] = c->rot[i][2] * d[2];
		o[i] = pl_sumshr_sat(q, 3, 30, &ovf);
	}
	*e = pl_vec3_make(o[0], o[1], o[2]);
	return ovf ? PL_ERR_RANGE : 0;
}

pl_nvec3 pl_camera_dir_to_eye(const pl_camera *c, pl_nvec3 d)
{
	int64_t q[3];
	pl_q30 o[3];
	pl_nvec3 r;
	int i;
	for (i = 0; i < 3; i++) {
		q[0] = (int64_t)c->rot[i][0] * d.x;
		q[1] = (int64_t)c->rot[i][1] * d.y;
		q[2] = (int64_t)c->rot[i][2] * d.z;
		o[i] = pl_sumshr_sat(q, 3, 30, NULL);
	}
	r.x = o[0];
	r.y = o[1];
	r.z = o[2];
	return r;
}

/* depth for w as int64 (w may be 2^31 when z_e = INT32_MIN) */
static pl_depth depth64(const pl_camera *c, int64_t w)
{
	uint64_t q, r, b = (uint64_t)c->depth_b;
	int64_t d;
	if (w <= c->znear)
		return 0;
	if (w >= c->zfar)
		return PL_DEPTH_FAR;
	q = b / (uint64_t)w;
	r = b % (uint64_t)w;
	q += r >= (uint64_t)w - r;               /* round half up: monotonic in w */
	d = c->depth_a - (int64_t)q;
	return d < 0 ? 0 : d > (int64_t)PL_DEPTH_FAR ? PL_DEPTH_FAR : (pl_depth)d;
}

pl_depth pl_camera_depth(const pl_camera *c, pl_q16 w)
{
	return depth64(c, w);
}

pl_q16 pl_camera_depth_to_w(const pl_camera *c, pl_depth d)
{
	int64_t den, w;
	if (d == 0)
		return c->znear;
	if (d == PL_DEPTH_FAR)
		return c->zfar;
	den = c->depth_a - (int64_t)d;           /* > M n / (f - n) > 0 */
	if (den <= 0)
		return c->zfar;
	w = pl_div64_round(c->depth_b, den, NULL);
	return w < c->znear ? c->znear : w > c->zfar ? c->zfar : (pl_q16)w;
}

int pl_camera_project(const pl_camera *c, pl_vec3 e, pl_q16 *ix, pl_q16 *iy, pl_depth *d)
{
	int64_t w = -(int64_t)e.z, x, y;
	int err = 0;
	if (w < c->znear) {
		*ix = c->cx;
		*iy = c->cy;
		*d = 0;
		return PL_ERR_RANGE;
	}
	/* Q32 / Q16 = Q16, |quotient| <= 2^62 */
	x = c->cx + pl_div64_round((int64_t)c->focal * e.x, w, NULL);
	y = c->cy - pl_div64_round((int64_t)c->focal * e.y, w, NULL);
	if (x < -GUARD_Q16 || x > GUARD_Q16) {
		x = x < 0 ? -GUARD_Q16 : GUARD_Q16;
		err = PL_ERR_RANGE;
	}
	if (y < -GUARD_Q16 || y > GUARD_Q16) {
		y = y < 0 ? -GUARD_Q16 : GUARD_Q16;
		err = PL_ERR_RANGE;
	}
	*ix = (pl_q16)x;
	*iy = (pl_q16)y;
	*d = depth64(c, w);
	return err;
}

pl_vec3 pl_camera_unproject(const pl_camera *c, pl_q16 ix, pl_q16 iy, pl_depth d)
{
	int64_t w = pl_camera_depth_to_w(c, d);
	/* |ix - cx| < 2^31 + 2^28, w < 2^31: products < 2^63 */
	int64_t x = pl_div64_round(((int64_t)ix - c->cx) * w, c->focal, NULL);
	int64_t y = pl_div64_round(((int64_t)c->cy - iy) * w, c->focal, NULL);
	return pl_vec3_make(pl_sat32(x, NULL), pl_sat32(y, NULL), (pl_q16)-w);
}
