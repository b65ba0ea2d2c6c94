/* Polygon clipping in eye space: Sutherland-Hodgman (Sutherland and Hodgman
** 1974, "Reentrant polygon clipping") against the near and far planes and the
** four side planes of the guard band. See pl_clip_polygon() in geom.h.
**
** Invariant: every vertex a call returns satisfies all six plane inequalities
** exactly (as plane_dist() evaluates them), which is what pl_camera_project()
** needs to succeed: w >= n, and focal x / w within [-(G + cx), G - cx] etc.
*/
#include "../core.h"

#define GUARD_Q16 ((int64_t)PL_GUARD_PIXELS * PL_Q16_ONE)
#define NPLANES 6

/* Signed distance of e from plane k, >= 0 inside, exact. With w = -z_e in
** [-2^31 + 1, 2^31], |focal x| <= 2^62 and (G + cx) w < 2^62 (cx < G since
** width < 2G), so no sum overflows. Units: Q16 for near / far, Q32 for the sides. */
static int64_t plane_dist(const pl_camera *c, int k, const pl_vec3 *e)
{
	int64_t w = -(int64_t)e->z;
	switch (k) {
	case 0: return w - c->znear;
	case 1: return c->zfar - w;
	case 2: return (int64_t)c->focal * e->x + (GUARD_Q16 + c->cx) * w;
	case 3: return (GUARD_Q16 - c->cx) * w - (int64_t)c->focal * e->x;
	case 4: return (GUARD_Q16 + c->cy) * w - (int64_t)c->focal * e->y;
	default: return (int64_t)c->focal * e->y + (GUARD_Q16 - c->cy) * w;
	}
}

/* floor(n * 2^k / d) for n < d < 2^64 (restoring division; r never overflows
** because 2r >= d is tested as r >= d - r). */
static uint64_t frac_div(uint64_t n, uint64_t d, unsigned k)
{
	uint64_t q = 0, r = n;
	while (k--) {
		q <<= 1;
		if (r >= d - r) {
			r -= d - r;
			q |= 1;
		} else {
			r <<= 1;
		}
	}
	return q;
}

/* v_in + (v_out - v_in) t / 2^31, rounded; t in [0, 2^31], |difference| < 2^32. */
static int32_t lerp31(int32_t a, int32_t b, uint64_t t)
{
	return (int32_t)(a + pl_rshr64(((int64_t)b - a) * (int64_t)t, 31));
}

/* The point where edge (a inside, distance da > 0) - (b outside, db < 0) meets
** plane k. */
static void cut(int k, const pl_camera *c, const pl_clip_vert *a, const pl_clip_vert *b,
                int64_t da, int64_t db, int nattr, pl_clip_vert *o)
{
	uint64_t ua = (uint64_t)da, ub = (uint64_t)0 - (uint64_t)db;   /* each < 2^63 */
	uint64_t t = (frac_div(ua, ua + ub, 32) + 1) >> 1;            /* Q1.31, rounded */
	int j;
	o->e.x = lerp31(a->e.x, b->e.x, t);
	o->e.y = lerp31(a->e.y, b->e.y, t);
	o->e.z = k == 0 ? -c->znear : k == 1 ? -c->zfar : lerp31(a->e.z, b->e.z, t);
	for (j = 0; j < nattr; j++)
		o->a[j] = lerp31(a->a[j], b->a[j], t);
	for (; j < PL_CLIP_ATTRS; j++)
		o->a[j] = 0;
}

/* One plane: in[0..n) with distances d[] to out; returns the count, or -1 when
** the output would not fit (only possible for a non-convex input). */
static int clip_plane(const pl_camera *c, int k, const pl_clip_vert *in, const int64_t *d,
                      int n, int nattr, pl_clip_vert *out)
{
	int i, m = 0, ip = n - 1;
	for (i = 0; i < n; i++) {
		int64_t dp = d[ip], dq = d[i];
		if ((dp >= 0) != (dq >= 0)) {
			/* always cut from the inside vertex: shared edges cut identically */
			int pin = dp >= 0;
			int64_t da = pin ? dp : dq, db = pin ? dq : dp;
			if (da > 0) {   /* da == 0: the inside vertex itself is the cut */
				if (m >= PL_MAX_POLY_VERTS)
					return -1;
				cut(k, c, pin ? &in[ip] : &in[i], pin ? &in[i] : &in[ip], da, db, nattr,
				    &out[m++]);
			}
		}
		if (dq >= 0) {
			if (m >= PL_MAX_POLY_VERTS)
				return -1;
			out[m++] = in[i];
		}
		ip = i;
	}
	return m;
}

/* floor(g w / focal) for g, w, focal > 0 (g w < 2^62). */
static int64_t bound(int64_t g, int64_t w, const pl_camera *c)
{
	return (int64_t)((uint64_t)(g * w) / (uint64_t)c->focal);
}

static int32_t clamp32(int64_t v, int64_t lo, int64_t hi)
{
	return (int32_t)(v < lo ? lo : v > hi ? hi : v);
}

/* Moves a vertex that rounding left slightly outside a plane back onto it:
** z first (near / far), then x and y for that w. */
static void fixup(const pl_camera *c, pl_clip_vert *v)
{
	int k;
	int64_t w;
	for (k = 0; k < NPLANES; k++)
		if (plane_dist(c, k, &v->e) < 0)
			break;
	if (k == NPLANES)
		return;
	if (-(int64_t)v->e.z < c->znear)
		v->e.z = -c->znear;
	if (-(int64_t)v->e.z > c->zfar)
		v->e.z = -c->zfar;
	w = -(int64_t)v->e.z;
	v->e.x = clamp32(v->e.x, -bound(GUARD_Q16 + c->cx, w, c), bound(GUARD_Q16 - c->cx, w, c));
	v->e.y = clamp32(v->e.y, -bound(GUARD_Q16 - c->cy, w, c), bound(GUARD_Q16 + c->cy, w, c));
}

int pl_clip_polygon(const pl_camera *c, const pl_clip_vert *in, int n, int nattr,
                    pl_clip_vert *out)
{
	pl_clip_vert tmp[PL_MAX_POLY_VERTS];
	int64_t d[PL_MAX_POLY_VERTS];
	const pl_clip_vert *src = in;
	int k, i, clipped = 0;
	if (!c || !in || !out || n < 3 || n > PL_MAX_POLY_VERTS - NPLANES || nattr < 0 ||
	    nattr > PL_CLIP_ATTRS)
		return 0;
	/* what pl_camera_init() guarantees and the bounds above rely on */
	if (c->focal <= 0 || c->znear <= 0 || c->zfar <= c->znear || c->cx < 0 ||
	    c->cx >= GUARD_Q16 || c->cy < 0 || c->cy >= GUARD_Q16)
		return 0;
	for (k = 0; k < NPLANES; k++) {
		pl_clip_vert *dst;
		int nin = 0;
		for (i = 0; i < n; i++) {
			d[i] = plane_dist(c, k, &src[i].e);
			nin += d[i] >= 0;
		}
		if (nin == n)
			continue;
		if (nin == 0)
			return 0;
		dst = src == tmp ? out : tmp;
		n = clip_plane(c, k, src, d, n, nattr, dst);
		if (n < 3)
			return 0;
		src = dst;
		clipped = 1;
	}
	if (src != out)   /* src is in or tmp here; out may be in itself */
		for (i = 0; i < n; i++)
			out[i] = src[i];
	if (clipped)
		for (i = 0; i < n; i++)
			fixup(c, &out[i]);
	return n;
}
