/* Fixed-point arithmetic: division, square roots, normalisation, sin/cos/tan,
** powers. See include/patchline/fixed.h for formats, ranges and rounding.
**
** Invariants kept throughout: magnitudes are handled as uint64_t and the sign is
** applied last, so no negative value is ever shifted; every intermediate bound
** is stated next to the computation that needs it.
*/
#include "../core.h"

/* |v| as an unsigned 64-bit value (INT64_MIN included). */
static uint64_t mag64(int64_t v)
{
	return v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
}

/* Number of leading zero bits of v (64 for v == 0). */
static unsigned clz64(uint64_t v)
{
	return 64u - pl_bitlen64(v);
}

/* The full 128-bit product a * b as (hi, lo). */
static void mul64x64(uint64_t a, uint64_t b, uint64_t *hi, uint64_t *lo)
{
	uint64_t al = (uint32_t)a, ah = a >> 32, bl = (uint32_t)b, bh = b >> 32;
	uint64_t ll = al * bl, lh = al * bh, hl = ah * bl, hh = ah * bh;
	uint64_t mid = (ll >> 32) + (uint32_t)lh + (uint32_t)hl;   /* < 3 * 2^32 */
	*lo = (mid << 32) | (uint32_t)ll;
	*hi = hh + (lh >> 32) + (hl >> 32) + (mid >> 32);
}

/* round(a * b / 2^62) for a, b <= 2^62 (Q0.62 values in [0, 1]); result <= 2^62. */
static uint64_t mulq62(uint64_t a, uint64_t b)
{
	uint64_t hi, lo, l2;
	mul64x64(a, b, &hi, &lo);
	l2 = lo + ((uint64_t)1 << 61);
	hi += l2 < lo;                          /* carry */
	return (hi << 2) | (l2 >> 62);
}

/* floor(n * 2^k / d) for n < d (so the result is < 2^k), d < 2^64, k <= 63:
** restoring long division, one quotient bit per step. 2r is compared against d
** as r >= d - r, so r never overflows. */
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

/* ---- division ------------------------------------------------------------ */

/* round(num / den) for |num| < 2^62, saturated to int32 with *ovf. */
static int32_t div_sat(int64_t num, int32_t den, int *ovf)
{
	if (den == 0) {
		if (ovf) *ovf = 1;
		return num > 0 ? INT32_MAX : num < 0 ? INT32_MIN : 0;
	}
	return pl_sat32(pl_div64_round(num, den, ovf), ovf);
}

pl_q16 pl_q16_div(pl_q16 a, pl_q16 b, int *ovf)
{
	return div_sat((int64_t)a * PL_Q16_ONE, b, ovf);      /* |num| <= 2^47 */
}

pl_q30 pl_q30_div(int32_t a, int32_t b, int *ovf)
{
	return div_sat((int64_t)a * PL_Q30_ONE, b, ovf);      /* |num| <= 2^61 */
}

/* ---- square roots -------------------------------------------------------- */

/* Digit-by-digit (base 4) square root: exact, 32 steps, no multiplies. */
uint32_t pl_isqrt64(uint64_t v)
{
	uint64_t root = 0, bit = (uint64_t)1 << 62;
	while (bit > v)
		bit >>= 2;
	while (bit) {
		if (v >= root + bit) {
			v -= root + bit;
			root = (root >> 1) + bit;
		} else {
			root >>= 1;
		}
		bit >>= 2;
	}
	return (uint32_t)root;
}

pl_q16 pl_q16_sqrt(pl_q16 a, int *ovf)
{
	uint64_t v;
	uint32_t r;
	if (a < 0) {
		if (ovf) *ovf = 1;
		return 0;
	}
	v = (uint64_t)a << 16;
	r = pl_isqrt64(v);                       /* r < 2^24 */
	/* round: v > (r + 1/2)^2 = r^2 + r + 1/4  <=>  v - r^2 > r (integers) */
	if (v - (uint64_t)r * r > r)
		r++;
	return (pl_q16)r;
}

/* ---- reciprocal square root (the normalisation kernel) --------------------
** For m in [2^62, 2^64) (U = m / 2^64 in [1/4, 1)) returns Y = 1/sqrt(U) in
** Q2.30, i.e. about 2^62 / sqrt(m), in [2^30, 2^31]. A chord (linear
** interpolation) through 25 table points gives ~2^-9.4 relative, then two
** Newton steps y += y (1 - U y^2) / 2 give ~2^-40, below the Q2.30 rounding.
** Products only: no division anywhere. Measured error <= 1 LSB. */
static const uint32_t rsqrt_tab[25] = {   /* round(2^30 / sqrt((8 + i) / 32)) */
	2147483648u, 2024667000u, 1920767767u, 1831380208u, 1753413056u, 1684624773u,
	1623345051u, 1568300315u, 1518500250u, 1473161629u, 1431655765u, 1393471397u,
	1358187913u, 1325455684u, 1294981364u, 1266516759u, 1239850262u, 1214800200u,
	1191209601u, 1168942037u, 1147878294u, 1127913670u, 1108955787u, 1090922784u,
	1073741824u
};

static uint32_t rsqrt_core(uint64_t m)
{
	uint32_t u, y, i, fr;
	int k;
	/* U in Q0.32, rounded (relative error <= 2^-31) */
	u = (uint32_t)(m >> 32);
	if (u != UINT32_MAX)
		u += (uint32_t)(m >> 31) & 1u;
	i = (u >> 27) - 8;                       /* [0, 23] */
	fr = u & ((1u << 27) - 1);
	y = rsqrt_tab[i] -
	    (uint32_t)(((uint64_t)(rsqrt_tab[i] - rsqrt_tab[i + 1]) * fr) >> 27);
	for (k = 0; k < 2; k++) {
		uint64_t y2 = (uint64_t)y * y;                    /* Q4.60, < 2^62.1 */
		uint64_t y2q = (y2 + ((uint64_t)1 << 27)) >> 28;  /* Q4.32 */
		uint64_t t = (((uint64_t)u * (uint32_t)y2q + 0x80000000u) >> 32) +
		             (uint64_t)u * (uint32_t)(y2q >> 32); /* U y^2, Q.32 */
		/* e = 1 - U y^2 in Q.32, |e| < 2^24; y += y e / 2, rounded (32x32 products) */
		int neg = t > ((uint64_t)1 << 32);
		uint32_t ae = (uint32_t)(neg ? t - ((uint64_t)1 << 32) : ((uint64_t)1 << 32) - t);
		uint32_t dy = (uint32_t)(((uint64_t)y * ae + ((uint64_t)1 << 32)) >> 33);
		y = neg ? y - dy : y + dy;
	}
	if (y > 0x80000000u)                     /* Y <= 2 */
		y = 0x80000000u;
	return y;
}

/* out[i] = c[i] / |c| in Q2.30 for magnitudes a[i] <= 2^31 with signs neg[i].
** All products are 32 x 32 -> 64 bits (one UMULL each on a Cortex-M4). */
static int normalize_mag(const uint32_t a[3], const int neg[3], pl_q30 out[3])
{
	uint64_t s = (uint64_t)a[0] * a[0] + (uint64_t)a[1] * a[1] + (uint64_t)a[2] * a[2];  /* <= 3 * 2^62 */
	unsigned sh, k;
	uint32_t y;
	int i;
	if (s == 0) {
		out[0] = out[1] = out[2] = 0;
		return -1;
	}
	sh = clz64(s) & ~1u;                     /* even, <= 62 */
	y = rsqrt_core(s << sh);
	/* 1/|c| = Y 2^(sh/2 - 62), so out = a Y 2^(sh/2 - 32); a Y <= 2^62 */
	k = 32 - sh / 2;                         /* [1, 32] */
	for (i = 0; i < 3; i++) {
		uint64_t v = ((uint64_t)a[i] * y + ((uint64_t)1 << (k - 1))) >> k;
		if (v > PL_Q30_ONE)
			v = PL_Q30_ONE;
		out[i] = neg[i] ? -(pl_q30)v : (pl_q30)v;
	}
	return 0;
}

int pl_normalize_q30(int32_t x, int32_t y, int32_t z, pl_q30 out[3])
{
	uint32_t a[3];
	int neg[3];
	a[0] = (uint32_t)mag64(x); a[1] = (uint32_t)mag64(y); a[2] = (uint32_t)mag64(z);
	neg[0] = x < 0; neg[1] = y < 0; neg[2] = z < 0;
	return normalize_mag(a, neg, out);
}

int pl_normalize64_q30(int64_t x, int64_t y, int64_t z, pl_q30 out[3])
{
	uint64_t a[3], mx;
	uint32_t a32[3];
	int neg[3], i;
	unsigned bits, k = 0;
	a[0] = mag64(x); a[1] = mag64(y); a[2] = mag64(z);
	neg[0] = x < 0; neg[1] = y < 0; neg[2] = z < 0;
	mx = a[0] > a[1] ? a[0] : a[1];
	mx = mx > a[2] ? mx : a[2];
	bits = 64 - clz64(mx);
	if (bits > 31)
		k = bits - 31;
	for (i = 0; i < 3; i++)   /* rounded to 31 bits relative to the largest: <= 2^31 */
		a32[i] = (uint32_t)(k ? (a[i] >> k) + ((a[i] >> (k - 1)) & 1u) : a[i]);
	return normalize_mag(a32, neg, out);
}

pl_q30 pl_q30_rsqrt(pl_q30 x)
{
	uint64_t s;
	unsigned sh;
	uint32_t y;
	if (x <= (1 << 28))
		return INT32_MAX;
	s = (uint64_t)x;                         /* (2^28, 2^31) */
	sh = clz64(s) & ~1u;                     /* 32 or 34 */
	y = rsqrt_core(s << sh);
	/* 1/sqrt(x / 2^30) = 2^15 Y 2^(sh/2 - 62) ... in Q2.30: Y 2^(sh/2 - 17) */
	if (sh == 34)
		return y > (uint32_t)INT32_MAX ? INT32_MAX : (pl_q30)y;
	return (pl_q30)pl_rshr64((int64_t)y, 1);
}

/* ---- sin, cos, tan --------------------------------------------------------
** Angles inside this file are Q17 degrees in int64 (so half angles of Q16 ones are
** exact). Both functions fold the angle exactly into [0, 45] degrees first (by
** the symmetries of sin, cos and tan), so the results are exactly periodic, odd
** or even, and sin x equals cos(90 - x) bit for bit. sincos45() then splits
** r = a + b, a whole degrees from a Q0.62 table and b < 1 degree in radians, and
** uses sin(a + b) = sin a cos b + cos a sin b with Taylor series for b. All in
** Q0.62, so the results are good to a few 2^-62 (and for a = 0 the Taylor values
** of b keep full relative precision, which tan of angles near 90 needs). */
#define DEG_Q17 ((int64_t)1 << 17)
#define D45 (45 * DEG_Q17)
#define D90 (90 * DEG_Q17)
#define D180 (180 * DEG_Q17)
#define D360 (360 * DEG_Q17)

static const uint64_t sin_tab[91] = {   /* round(sin(k degrees) * 2^62) */
	UINT64_C(0), UINT64_C(80485018754732517), UINT64_C(160945520993076459),
	UINT64_C(241356997666611639), UINT64_C(321694954660579832),
	UINT64_C(401934920255029411), UINT64_C(482052452579138307),
	UINT64_C(562023147056444631), UINT64_C(641822643838717085),
	UINT64_C(721426635226200704), UINT64_C(800810873071977681),
	UINT64_C(879951176168187813), UINT64_C(958823437611858663),
	UINT64_C(1037403632148101735), UINT64_C(1115667823488437853),
	UINT64_C(1193592171602022505), UINT64_C(1271152939977550183),
	UINT64_C(1348326502853625666), UINT64_C(1425089352415399811),
	UINT64_C(1501418105955277680), UINT64_C(1577289512995517789),
	UINT64_C(1652680462370552856), UINT64_C(1727567989266874719),
	UINT64_C(1801929282218338997), UINT64_C(1875741690054758654),
	UINT64_C(1948982728801669864), UINT64_C(2021630088529168447),
	UINT64_C(2093661640147730628), UINT64_C(2165055442148948086),
	UINT64_C(2235789747289123960), UINT64_C(2305843009213693952),
	UINT64_C(2375193889020454652), UINT64_C(2443821261759599862),
	UINT64_C(2511704222868584951), UINT64_C(2578822094539859112),
	UINT64_C(2645154432019525852), UINT64_C(2710681029835013083),
	UINT64_C(2775381927949855802), UINT64_C(2839237417843716553),
	UINT64_C(2902228048515791645), UINT64_C(2964334632409774423),
	UINT64_C(3025538251258570793), UINT64_C(3085820261846986643),
	UINT64_C(3145162301690631790), UINT64_C(3203546294629310614),
	UINT64_C(3260954456333195553), UINT64_C(3317369299720106254),
	UINT64_C(3372773640282244204), UINT64_C(3427150601320760278),
	UINT64_C(3480483619086560694), UINT64_C(3532756447825785444),
	UINT64_C(3583953164728422299), UINT64_C(3634058174778548983),
	UINT64_C(3683056215504726095), UINT64_C(3730932361629093763),
	UINT64_C(3777672029613755863), UINT64_C(3823260982103066937),
	UINT64_C(3867685332260468641), UINT64_C(3910931547998554687),
	UINT64_C(3952986456101075755), UINT64_C(3993837246235628775),
	UINT64_C(4033471474855808273), UINT64_C(4071877068991631146),
	UINT64_C(4109042329927080280), UINT64_C(4144955936763646769),
	UINT64_C(4179606949868785275), UINT64_C(4212984814208232069),
	UINT64_C(4245079362561170726), UINT64_C(4275880818617266068),
	UINT64_C(4305379799954623004), UINT64_C(4333567320897763126),
	UINT64_C(4360434795254748507), UINT64_C(4385974038932618941),
	UINT64_C(4410177272430345939), UINT64_C(4433037123208544107),
	UINT64_C(4454546627935218059), UINT64_C(4474699234606860797),
	UINT64_C(4493488804544257456), UINT64_C(4510909614262386453),
	UINT64_C(4526956357213848474), UINT64_C(4541624145405292212),
	UINT64_C(4554908510886344500), UINT64_C(4566805407110591272),
	UINT64_C(4577311210168194799), UINT64_C(4586422719889771737),
	UINT64_C(4594137160821195716), UINT64_C(4600452183069027558),
	UINT64_C(4605365863016315579), UINT64_C(4608876703908547948),
	UINT64_C(4610983636309578612), UINT64_C(4611686018427387904)
};

/* pi / 180 * 2^45 = RAD_HI + RAD_LO / 2^32: radians of one Q17 degree in Q0.62 */
#define RAD_HI UINT64_C(614083138196)
#define RAD_LO UINT64_C(3922243087)
#define INV6_Q62 UINT64_C(768614336404564651)
#define INV24_Q62 UINT64_C(192153584101141163)
#define INV120_Q62 UINT64_C(38430716820228233)
#define INV720_Q62 UINT64_C(6405119470038039)

/* sin and cos of r in [0, 45] degrees (Q17) in Q0.62. */
static void sincos45(uint32_t r, uint64_t *s, uint64_t *c)
{
	uint32_t a = r >> 17;                                   /* [0, 45] */
	uint64_t f = r & (uint32_t)(DEG_Q17 - 1);
	/* b < 1 degree = 0.01746 rad: Q0.62 < 2^56.2 */
	uint64_t b = f * RAD_HI + ((f * RAD_LO + 0x80000000u) >> 32);
	uint64_t b2 = mulq62(b, b), b3 = mulq62(b2, b), b4 = mulq62(b2, b2);
	/* dropped: b^7 / 5040 < 2e-17 relative to sin b, b^8 / 8! < 1e-19 */
	uint64_t sb = b - mulq62(b3, INV6_Q62) + mulq62(mulq62(b4, b), INV120_Q62);
	uint64_t cb = ((uint64_t)1 << 62) - (b2 >> 1) + mulq62(b4, INV24_Q62) -
	              mulq62(mulq62(b4, b2), INV720_Q62);
	uint64_t sa, ca, p, q;
	if (a == 0) {
		*s = sb;
		*c = cb;
		return;
	}
	sa = sin_tab[a];
	ca = sin_tab[90 - a];
	*s = mulq62(sa, cb) + mulq62(ca, sb);
	/* a + b <= 45 degrees: the cosine is at least 0.707 */
	p = mulq62(ca, cb);
	q = mulq62(sa, sb);
	*c = p - q;
}

static pl_q30 q62_to_q30(uint64_t v)
{
	v = (v + ((uint64_t)1 << 31)) >> 32;
	return (pl_q30)(v > PL_Q30_ONE ? PL_Q30_ONE : v);
}

void pl_sincos_deg(pl_q16 deg, pl_q30 *s, pl_q30 *c)
{
	/* reduced modulo 360 in [0, 360) (exact), then folded into [0, 45] */
	int64_t r = ((int64_t)deg * 2) % D360;
	int neg_s = 0, neg_c = 0, swap = 0;
	uint64_t s62, c62;
	pl_q30 ss, cc;
	if (r < 0)
		r += D360;
	if (r > D180) { r = D360 - r; neg_s = 1; }      /* sin(-r) = -sin r */
	if (r > D90) { r = D180 - r; neg_c = 1; }       /* cos(180 - r) = -cos r */
	if (r > D45) { r = D90 - r; swap = 1; }         /* sin(90 - r) = cos r */
	sincos45((uint32_t)r, &s62, &c62);
	ss = q62_to_q30(swap ? c62 : s62);
	cc = q62_to_q30(swap ? s62 : c62);
	if (s) *s = neg_s ? -ss : ss;
	if (c) *c = neg_c ? -cc : cc;
}

/* tan of a Q17-degree angle as Q32.32; saturates (INT64_MAX, *ovf) at odd
** multiples of 90. */
static int64_t tan_q17(int64_t a, int *ovf)
{
	int64_t r = (int64_t)(mag64(a) % (uint64_t)D180);     /* [0, 180) */
	int neg = a < 0;
	uint64_t s, c, n, d, q, t;
	if (r == D90) {
		if (ovf) *ovf = 1;
		return INT64_MAX;
	}
	if (r > D90) {                           /* tan(r) = -tan(180 - r) */
		r = D180 - r;
		neg = !neg;
	}
	if (r <= D45) {
		sincos45((uint32_t)r, &s, &c);
		n = s;
		d = c;                               /* >= 0.707 */
	} else {                                 /* tan r = cot(90 - r) */
		sincos45((uint32_t)(D90 - r), &s, &c);
		n = c;
		d = s;                               /* >= sin(2^-17 deg) 2^62 > 2^39 */
	}
	/* round(n / d * 2^32): integer part, then 33 fraction bits by long division */
	q = n / d;                               /* < 2^23 */
	t = frac_div(n - q * d, d, 33);
	t = (q << 32) + ((t + 1) >> 1);
	return neg ? -(int64_t)t : (int64_t)t;
}

int64_t pl_tan_half_deg_q32(pl_q16 deg, int *ovf)
{
	return tan_q17(deg, ovf);                /* Q16 degrees = Q17 half degrees */
}

pl_q16 pl_tan_deg(pl_q16 deg, int *ovf)
{
	int o = 0;
	int64_t t = tan_q17((int64_t)deg * 2, &o);
	if (o) {
		if (ovf) *ovf = 1;
		return PL_Q16_MAX;
	}
	return pl_sat32(pl_rshr64(t, 16), ovf);
}

/* ---- powers -------------------------------------------------------------- */

pl_q30 pl_q30_pow(pl_q30 x, unsigned n)
{
	uint64_t m, r;
	int neg;
	if (n == 0)
		return PL_Q30_ONE;
	if (x > PL_Q30_ONE || x < -PL_Q30_ONE) {
		/* |x| > 1: Q2.30 squaring, saturating (pl_q30_mul) */
		pl_q30 b = x, p = PL_Q30_ONE;
		for (;;) {
			if (n & 1u)
				p = pl_q30_mul(p, b);
			n >>= 1;
			if (!n)
				return p;
			b = pl_q30_mul(b, b);
		}
	}
	neg = x < 0 && (n & 1u);
	m = mag64(x) << 32;                      /* Q0.62, <= 2^62 */
	r = (uint64_t)1 << 62;
	for (;;) {
		if (n & 1u)
			r = mulq62(r, m);
		n >>= 1;
		if (!n)
			break;
		m = mulq62(m, m);
		if (m == 0) {                        /* underflow: a factor of 0 is left */
			r = 0;
			break;
		}
	}
	return neg ? -q62_to_q30(r) : q62_to_q30(r);
}
