/* Fixed-point math against exact integer and double references: division,
** square roots, normalisation, rsqrt, sin/cos/tan, powers, and the inline
** helpers, over random values and the extremes (INT32_MIN/MAX, 0, negatives). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "pltest.h"
#include "patchline.h"

/* xorshift64*: deterministic, no libc rand() differences between hosts */
static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static uint64_t rnd64(void)
{
	rng_state ^= rng_state >> 12;
	rng_state ^= rng_state << 25;
	rng_state ^= rng_state >> 27;
	return rng_state * 2685821657736338717ull;
}
static int32_t rnd32(void) { return (int32_t)(uint32_t)(rnd64() >> 32); }
/* a random int32 with a random magnitude (uniform in log scale) */
static int32_t rnd32_mag(void)
{
	int bits = (int)(rnd64() % 32);
	int32_t v = (int32_t)((uint32_t)(rnd64() >> 32) >> (31 - bits));
	return (rnd64() & 1) ? -v : v;
}
/* v >> (random shift below m), the two draws in a fixed order */
static uint64_t rnd_shr(unsigned m)
{
	uint64_t v = rnd64();
	return v >> (rnd64() % m);
}
static int64_t rnd_sshr(unsigned m)
{
	int64_t v = (int64_t)rnd64();
	return pl_asr64(v, (unsigned)(rnd64() % m));
}
static double unif(void) { return (double)(rnd64() >> 11) / 9007199254740992.0; }

static const int32_t extremes[] = {
	0, 1, -1, 2, -2, 3, 65535, 65536, -65536, 65537, 32767, -32768, 1 << 30,
	-(1 << 30), (1 << 30) + 1, INT32_MAX, INT32_MIN, INT32_MAX - 1, INT32_MIN + 1,
	1 << 28, 123456789, -987654321
};
#define NEXT ((int)(sizeof extremes / sizeof extremes[0]))

/* exact reference: round(num / den) halves away from zero, by C's truncating
** division (a different method than the library's) */
static int64_t ref_div_round(int64_t num, int64_t den)
{
	int64_t q = num / den, r = num % den;
	uint64_t ar = r < 0 ? 0 - (uint64_t)r : (uint64_t)r, ad = den < 0 ? 0 - (uint64_t)den : (uint64_t)den;
	if (ar >= ad - ar)
		q += ((num < 0) == (den < 0)) ? 1 : -1;
	return q;
}

static int64_t sat32ref(int64_t v, int *o)
{
	if (v > INT32_MAX) { *o = 1; return INT32_MAX; }
	if (v < INT32_MIN) { *o = 1; return INT32_MIN; }
	return v;
}

static void test_inline_helpers(void)
{
	int o = 0, i;
	CHECK_EQ(pl_asr64(-1, 1), -1);
	CHECK_EQ(pl_asr64(-3, 1), -2);
	CHECK_EQ(pl_asr64(INT64_MIN, 63), -1);
	CHECK_EQ(pl_asr64(INT64_MIN, 1), INT64_MIN / 2);
	CHECK_EQ(pl_asr64(INT64_MAX, 62), 1);
	CHECK_EQ(pl_rshr64(3, 1), 2);
	CHECK_EQ(pl_rshr64(-3, 1), -2);
	CHECK_EQ(pl_rshr64(-1, 1), -1);
	CHECK_EQ(pl_rshr64(1, 1), 1);
	CHECK_EQ(pl_rshr64(-5, 2), -1);
	CHECK_EQ(pl_rshr64(-6, 2), -2);
	CHECK_EQ(pl_rshr64(INT64_MIN, 62), -2);
	CHECK_EQ(pl_rshr64(INT64_MIN, 1), INT64_MIN / 2);
	CHECK_EQ(pl_rshr64(INT64_MAX, 62), 2);
	CHECK_EQ(pl_sat32((int64_t)INT32_MAX + 1, &o), INT32_MAX);
	CHECK(o == 1);
	o = 0;
	CHECK_EQ(pl_sat32(INT32_MIN, &o), INT32_MIN);
	CHECK(o == 0);
	CHECK_EQ(pl_add_sat(INT32_MAX, 1, &o), INT32_MAX);
	CHECK_EQ(pl_add_sat(INT32_MIN, -1, NULL), INT32_MIN);
	CHECK_EQ(pl_q16_mul(INT32_MIN, INT32_MIN, NULL), INT32_MAX);
	CHECK_EQ(pl_q16_mul(3 * 65536, -65536 / 2, NULL), -3 * 32768);
	CHECK_EQ(pl_q30_mul(INT32_MIN, INT32_MIN), INT32_MAX);
	CHECK_EQ(pl_mul_q30(INT32_MIN, INT32_MIN), INT32_MAX);
	CHECK_EQ(PL_Q16(3), 3 * 65536);
	CHECK_EQ(PL_Q16(-32768), INT32_MIN);
	CHECK_EQ(PL_Q16(40000), INT32_MAX);
	CHECK_EQ(PL_Q16(-40000), INT32_MIN);
	/* pl_div64_round */
	o = 0;
	CHECK_EQ(pl_div64_round(7, 2, &o), 4);
	CHECK_EQ(pl_div64_round(-7, 2, &o), -4);
	CHECK_EQ(pl_div64_round(7, -2, &o), -4);
	CHECK_EQ(pl_div64_round(5, 3, &o), 2);
	CHECK_EQ(pl_div64_round(-4, 3, &o), -1);
	CHECK_EQ(pl_div64_round(INT64_MIN, 1, &o), INT64_MIN);
	CHECK(o == 0);
	CHECK_EQ(pl_div64_round(INT64_MIN, -1, &o), INT64_MAX);
	CHECK(o == 1);
	o = 0;
	CHECK_EQ(pl_div64_round(INT64_MIN, 2, &o), INT64_MIN / 2);
	CHECK_EQ(pl_div64_round(INT64_MAX, INT64_MIN, &o), -1);
	CHECK_EQ(pl_div64_round(1, 0, &o), INT64_MAX);
	CHECK(o == 1);
	CHECK_EQ(pl_div64_round(-1, 0, NULL), INT64_MIN);
	CHECK_EQ(pl_div64_round(0, 0, NULL), 0);
	for (i = 0; i < 20000; i++) {
		int64_t n = rnd_sshr(40), d = rnd_sshr(63);
		if (d == 0 || (n == INT64_MIN && d == -1))
			continue;
		o = 0;
		if (pl_div64_round(n, d, &o) != ref_div_round(n, d) || o) {
			CHECK_MSG(0, "div64 %lld / %lld", (long long)n, (long long)d);
			break;
		}
	}
	/* pl_sumshr_sat: exact rounding, compared with long double sums where exact */
	{
		int64_t p[4] = { INT64_MAX, INT64_MAX, INT64_MIN, INT64_MIN };
		CHECK_EQ(pl_sumshr_sat(p, 4, 32, NULL), 0);    /* exact sum is -2: -2/2^32 -> 0 */
		p[0] = INT64_MAX - ((int64_t)1 << 31) + 2;     /* sum -2^31: -0.5 -> -1 */
		CHECK_EQ(pl_sumshr_sat(p, 4, 32, NULL), -1);
		p[0] = INT64_MAX - ((int64_t)1 << 31) + 3;     /* -0.5 + 2^-32 -> 0 */
		CHECK_EQ(pl_sumshr_sat(p, 4, 32, NULL), 0);
		p[0] = (int64_t)3 << 15; p[1] = 0;
		CHECK_EQ(pl_sumshr_sat(p, 2, 16, NULL), 2);      /* 1.5 -> 2 */
		p[0] = -((int64_t)3 << 15);
		CHECK_EQ(pl_sumshr_sat(p, 2, 16, NULL), -2);     /* -1.5 -> -2 */
		p[0] = -((int64_t)1 << 15);
		CHECK_EQ(pl_sumshr_sat(p, 1, 16, NULL), -1);     /* -0.5 -> -1 */
		p[0] = -((int64_t)1 << 15) + 1;
		CHECK_EQ(pl_sumshr_sat(p, 1, 16, NULL), 0);
		p[0] = INT64_MAX; p[1] = INT64_MAX;
		o = 0;
		CHECK_EQ(pl_sumshr_sat(p, 2, 16, &o), INT32_MAX);
		CHECK(o == 1);
		for (i = 0; i < 20000; i++) {
			int64_t q[3], sum = 0;
			int k;
			unsigned s = 4 + (unsigned)(rnd64() % 40);
			for (k = 0; k < 3; k++) {
				q[k] = (int64_t)rnd64() >> 3;   /* |sum| < 2^62: exact in int64 */
				sum += q[k];
			}
			o = 0;
			if (pl_sumshr_sat(q, 3, s, &o) != sat32ref(pl_rshr64(sum, s), &o)) {
				CHECK_MSG(0, "sumshr s=%u", s);
				break;
			}
		}
	}
}

static void test_div(void)
{
	int i, j, bad16 = 0, bad30 = 0, o;
	for (i = 0; i < NEXT; i++)
		for (j = 0; j < NEXT; j++) {
			int32_t a = extremes[i], b = extremes[j];
			int oe = 0;
			int64_t e16, e30;
			if (b == 0)
				continue;
			e16 = sat32ref(ref_div_round((int64_t)a * 65536, b), &oe);
			o = 0;
			if (pl_q16_div(a, b, &o) != e16 || o != oe)
				bad16++;
			oe = 0;
			e30 = sat32ref(ref_div_round((int64_t)a * 1073741824, b), &oe);
			o = 0;
			if (pl_q30_div(a, b, &o) != e30 || o != oe)
				bad30++;
		}
	for (i = 0; i < 200000; i++) {
		int32_t a = i & 1 ? rnd32() : rnd32_mag(), b = i & 2 ? rnd32() : rnd32_mag();
		int oe = 0;
		if (b == 0)
			continue;
		o = 0;
		if (pl_q16_div(a, b, &o) != sat32ref(ref_div_round((int64_t)a * 65536, b), &oe) || o != oe)
			bad16++;
		oe = 0;
		o = 0;
		if (pl_q30_div(a, b, &o) != sat32ref(ref_div_round((int64_t)a * 1073741824, b), &oe) ||
		    o != oe)
			bad30++;
	}
	CHECK_EQ(bad16, 0);
	CHECK_EQ(bad30, 0);
	o = 0;
	CHECK_EQ(pl_q16_div(5, 0, &o), INT32_MAX);
	CHECK(o);
	o = 0;
	CHECK_EQ(pl_q16_div(-5, 0, &o), INT32_MIN);
	CHECK(o);
	o = 0;
	CHECK_EQ(pl_q16_div(0, 0, &o), 0);
	CHECK(o);
	CHECK_EQ(pl_q16_div(PL_Q16(1), PL_Q16(3), NULL), 21845);
	CHECK_EQ(pl_q16_div(PL_Q16(2), PL_Q16(3), NULL), 43691);
	CHECK_EQ(pl_q16_div(-PL_Q16(2), PL_Q16(3), NULL), -43691);
	CHECK_EQ(pl_q30_div(1, 3, NULL), 357913941);
	o = 0;
	CHECK_EQ(pl_q30_div(2, 1, &o), INT32_MAX);   /* 2 is outside [-2, 2) */
	CHECK(o);
	o = 0;
	CHECK_EQ(pl_q30_div(-2, 1, &o), INT32_MIN);  /* -2 is representable */
	CHECK(!o);
	CHECK_EQ(pl_q30_div(INT32_MIN, INT32_MIN, NULL), PL_Q30_ONE);
	CHECK_EQ(pl_q30_div(INT32_MIN, INT32_MAX, NULL), -PL_Q30_ONE - 1);  /* -1 - 2^-31 - ... */
	CHECK_EQ(pl_q30_div(INT32_MAX, INT32_MIN, NULL), -PL_Q30_ONE);  /* -1 + 2^-31: a half */
	CHECK_EQ(pl_q30_div(-1, 1 << 30, NULL), -1);
}

static int isqrt_ok(uint64_t v, uint32_t r)
{
	/* r^2 <= v < (r+1)^2, without overflow */
	uint64_t r2 = (uint64_t)r * r;
	return r2 <= v && v - r2 <= 2 * (uint64_t)r;
}

static void test_sqrt(void)
{
	int i, bad = 0;
	uint64_t v;
	static const uint64_t ev[] = { 0, 1, 2, 3, 4, 15, 16, 17, UINT64_MAX, UINT64_MAX - 1,
		(uint64_t)UINT32_MAX * UINT32_MAX, (uint64_t)UINT32_MAX * UINT32_MAX - 1,
		(uint64_t)UINT32_MAX * UINT32_MAX + 1, 1ull << 62, (1ull << 62) - 1, 1ull << 63 };
	for (i = 0; i < (int)(sizeof ev / sizeof ev[0]); i++)
		CHECK_MSG(isqrt_ok(ev[i], pl_isqrt64(ev[i])), "isqrt(%llu) = %u",
		          (unsigned long long)ev[i], pl_isqrt64(ev[i]));
	CHECK_EQ(pl_isqrt64(UINT64_MAX), UINT32_MAX);
	for (i = 0; i < 300000; i++) {
		uint32_t r;
		v = rnd_shr(64);
		if (i % 3 == 0) {                   /* squares and their neighbours */
			uint64_t s = rnd_shr(32) >> 32;
			v = s * s + (uint64_t)(i % 9) / 3 - 1;
		}
		r = pl_isqrt64(v);
		if (!isqrt_ok(v, r))
			bad++;
	}
	CHECK_EQ(bad, 0);
	/* Q16 sqrt: exactly rounded, checked with integers */
	bad = 0;
	for (i = 0; i < 300000 + NEXT; i++) {
		int32_t a = i < NEXT ? extremes[i] : (i & 1 ? rnd32_mag() : rnd32());
		int o = 0;
		pl_q16 r = pl_q16_sqrt(a, &o);
		if (a < 0) {
			if (r != 0 || !o)
				bad++;
			continue;
		}
		{
			/* (r - 1/2)^2 <= a 2^16 <= (r + 1/2)^2, i.e. 4 a 2^16 in [(2r-1)^2, (2r+1)^2] */
			uint64_t v4 = (uint64_t)a << 18, lo = (uint64_t)(2 * (int64_t)r - 1),
			         hi = (uint64_t)(2 * (int64_t)r + 1);
			if (o || (r > 0 && v4 < lo * lo) || v4 > hi * hi)
				bad++;
		}
	}
	CHECK_EQ(bad, 0);
	CHECK_EQ(pl_q16_sqrt(PL_Q16(4), NULL), PL_Q16(2));
	CHECK_EQ(pl_q16_sqrt(PL_Q16(2), NULL), 92682);
	CHECK_EQ(pl_q16_sqrt(INT32_MAX, NULL), 11863283);
}

/* max error in LSB of a normalisation against the double reference */
static double norm_err(double x, double y, double z, const pl_q30 o[3])
{
	double l = sqrt(x * x + y * y + z * z), e = 0, d;
	d = fabs(o[0] - x / l * 1073741824.0); e = d > e ? d : e;
	d = fabs(o[1] - y / l * 1073741824.0); e = d > e ? d : e;
	d = fabs(o[2] - z / l * 1073741824.0); e = d > e ? d : e;
	return e;
}

static void test_normalize(void)
{
	int i, j, k;
	double emax = 0, emax64 = 0, e;
	pl_q30 o[3];
	/* zero */
	o[0] = o[1] = o[2] = 7;
	CHECK_EQ(pl_normalize_q30(0, 0, 0, o), -1);
	CHECK(o[0] == 0 && o[1] == 0 && o[2] == 0);
	CHECK_EQ(pl_normalize64_q30(0, 0, 0, o), -1);
	/* axes, exactly unit */
	CHECK_EQ(pl_normalize_q30(5, 0, 0, o), 0);
	CHECK(o[0] == PL_Q30_ONE && o[1] == 0 && o[2] == 0);
	CHECK_EQ(pl_normalize_q30(0, INT32_MIN, 0, o), 0);
	CHECK(o[0] == 0 && o[1] == -PL_Q30_ONE && o[2] == 0);
	CHECK_EQ(pl_normalize_q30(0, 0, 1, o), 0);
	CHECK(o[2] == PL_Q30_ONE);
	CHECK_EQ(pl_normalize64_q30(0, 0, INT64_MIN, o), 0);
	CHECK(o[2] == -PL_Q30_ONE);
	CHECK_EQ(pl_normalize64_q30(INT64_MAX, INT64_MIN, INT64_MAX, o), 0);
	e = norm_err(1, -1, 1, o);
	CHECK_MSG(e <= 2, "err %g", e);
	/* all combinations of extremes */
	for (i = 0; i < NEXT; i++)
		for (j = 0; j < NEXT; j++)
			for (k = 0; k < NEXT; k++) {
				int32_t x = extremes[i], y = extremes[j], z = extremes[k];
				if (!x && !y && !z)
					continue;
				pl_normalize_q30(x, y, z, o);
				e = norm_err(x, y, z, o);
				if (e > emax) emax = e;
			}
	/* random vectors of every magnitude */
	for (i = 0; i < 400000; i++) {
		int32_t x = i & 1 ? rnd32_mag() : rnd32(), y = i & 2 ? rnd32_mag() : rnd32(),
		        z = i & 4 ? rnd32_mag() : rnd32();
		int64_t X, Y, Z;
		if (i % 7 == 0) { y >>= 20; }
		if (!x && !y && !z)
			continue;
		if (pl_normalize_q30(x, y, z, o) != 0) {
			CHECK_MSG(0, "normalize failed");
			break;
		}
		e = norm_err(x, y, z, o);
		if (e > emax) emax = e;
		/* 64-bit: scale by a random power of two and add noise in the low bits */
		k = (int)(rnd64() % 33);
		X = (int64_t)x * ((int64_t)1 << k); Y = (int64_t)y * ((int64_t)1 << k);
		Z = (int64_t)z * ((int64_t)1 << k);
		if (i & 8) { X = rnd_sshr(64); Y = rnd_sshr(64); Z = rnd_sshr(64); }
		if (!X && !Y && !Z)
			continue;
		pl_normalize64_q30(X, Y, Z, o);
		e = norm_err((double)X, (double)Y, (double)Z, o);
		if (e > emax64) emax64 = e;
	}
	printf("normalize_q30: max error %.3f LSB; normalize64_q30: %.3f LSB\n", emax, emax64);
	CHECK_MSG(emax <= 2.0, "normalize max err %.3f", emax);
	CHECK_MSG(emax64 <= 2.0, "normalize64 max err %.3f", emax64);
	/* the result is never longer than 1 by more than rounding */
	pl_normalize_q30(INT32_MIN, INT32_MIN, INT32_MIN, o);
	CHECK(o[0] == o[1] && o[1] == o[2] && o[0] < 0);
}

static void test_rsqrt(void)
{
	int64_t x;
	int i;
	double emax = 0, e;
	for (x = (1 << 28) + 1; x < INT32_MAX; x += 997) {
		pl_q30 r = pl_q30_rsqrt((pl_q30)x);
		e = fabs(r - 1073741824.0 / sqrt((double)x / 1073741824.0));
		if (e > emax) emax = e;
	}
	for (i = 0; i < 200000; i++) {
		pl_q30 xx = (pl_q30)((1 << 28) + 1 + (int32_t)(rnd64() % (uint64_t)(INT32_MAX - (1 << 28))));
		pl_q30 r = pl_q30_rsqrt(xx);
		e = fabs(r - 1073741824.0 / sqrt((double)xx / 1073741824.0));
		if (xx == (1 << 28) + 1)
			e = fabs(r - fmin(2147483647.0, 1073741824.0 / sqrt((double)xx / 1073741824.0)));
		if (e > emax) emax = e;
	}
	e = fabs(pl_q30_rsqrt(INT32_MAX) - 1073741824.0 / sqrt((double)INT32_MAX / 1073741824.0));
	if (e > emax) emax = e;
	printf("q30_rsqrt: max error %.3f LSB\n", emax);
	CHECK_MSG(emax <= 2.0, "rsqrt err %.3f", emax);
	CHECK_EQ(pl_q30_rsqrt(PL_Q30_ONE), PL_Q30_ONE);
	CHECK_EQ(pl_q30_rsqrt(1 << 28), INT32_MAX);
	CHECK_EQ(pl_q30_rsqrt(0), INT32_MAX);
	CHECK_EQ(pl_q30_rsqrt(-5), INT32_MAX);
	CHECK_EQ(pl_q30_rsqrt(INT32_MIN), INT32_MAX);
	CHECK_EQ(pl_q30_rsqrt(1 << 29), 1518500250);      /* 1/sqrt(1/2) */
}

static const double DEG = 3.14159265358979323846 / 180.0;

static void sincos_err(pl_q16 d, double *es, double *ec)
{
	pl_q30 s, c;
	/* reduce the reference exactly too: double holds the Q16 value exactly */
	double a = fmod((double)d, 360.0 * 65536.0) / 65536.0;
	pl_sincos_deg(d, &s, &c);
	*es = fabs(s / 1073741824.0 - sin(a * DEG));
	*ec = fabs(c / 1073741824.0 - cos(a * DEG));
}

static void test_sincos(void)
{
	int64_t d;
	int i;
	double emax = 0, es, ec;
	pl_q30 s, c, s2, c2;
	/* every 1/7 degree or so over a full turn, plus random angles and extremes */
	for (d = -(int64_t)370 * 65536; d <= (int64_t)370 * 65536; d += 9361) {
		sincos_err((pl_q16)d, &es, &ec);
		if (es > emax) emax = es;
		if (ec > emax) emax = ec;
	}
	for (i = 0; i < 300000 + NEXT; i++) {
		pl_q16 a = i < NEXT ? extremes[i] : (i & 1 ? rnd32() : rnd32_mag());
		sincos_err(a, &es, &ec);
		if (es > emax) emax = es;
		if (ec > emax) emax = ec;
	}
	/* the first degree, where the table is not used, finely */
	for (d = 0; d < 2 * 65536; d += 7) {
		sincos_err((pl_q16)d, &es, &ec);
		if (es > emax) emax = es;
		if (ec > emax) emax = ec;
	}
	printf("sincos_deg: max error %.3g (%.2f LSB)\n", emax, emax * 1073741824.0);
	CHECK_MSG(emax < 4e-9, "sincos err %.3g", emax);
	/* exact values */
	pl_sincos_deg(0, &s, &c);
	CHECK(s == 0 && c == PL_Q30_ONE);
	pl_sincos_deg(PL_Q16(90), &s, &c);
	CHECK(s == PL_Q30_ONE && c == 0);
	pl_sincos_deg(PL_Q16(180), &s, &c);
	CHECK(s == 0 && c == -PL_Q30_ONE);
	pl_sincos_deg(PL_Q16(270), &s, &c);
	CHECK(s == -PL_Q30_ONE && c == 0);
	pl_sincos_deg(-PL_Q16(90), &s, &c);
	CHECK(s == -PL_Q30_ONE && c == 0);
	pl_sincos_deg(PL_Q16(30), &s, &c);
	CHECK(s == PL_Q30_ONE / 2);
	pl_sincos_deg(PL_Q16(60), &s, &c);
	CHECK(c == PL_Q30_ONE / 2);
	pl_sincos_deg(PL_Q16(360) * 5 + PL_Q16(30), &s, &c);
	CHECK(s == PL_Q30_ONE / 2);
	/* exact reduction: d and d + 360 k give identical bits; odd / even */
	for (i = 0; i < 20000; i++) {
		pl_q16 a = rnd32() / 4;
		int32_t k = (int32_t)(rnd64() % 20) - 10;
		pl_sincos_deg(a, &s, &c);
		pl_sincos_deg(a + k * 360 * 65536, &s2, &c2);
		if (s != s2 || c != c2) { CHECK_MSG(0, "reduction %d", a); break; }
		pl_sincos_deg(-a, &s2, &c2);
		if (s != -s2 || c != c2) { CHECK_MSG(0, "odd/even %d", a); break; }
	}
	pl_sincos_deg(INT32_MIN, &s, &c);   /* -32768 deg = -8 deg mod 360 */
	CHECK_NEAR(s / 1073741824.0, sin(-32768.0 * DEG), 4e-9);
	CHECK_NEAR(c / 1073741824.0, cos(-32768.0 * DEG), 4e-9);
	pl_sincos_deg(PL_Q16(45), NULL, &c);   /* NULL outputs allowed */
	CHECK_NEAR(c / 1073741824.0, sqrt(0.5), 1e-9);
}

/* tan(a / 2) for a in Q16 degrees, accurate near 90 too: the argument is reduced
** and complemented exactly in integers before it meets double rounding */
static double tan_half_ref(pl_q16 a)
{
	int64_t h = (a < 0 ? -(int64_t)a : a) % (180LL << 17);   /* Q17 degrees */
	double sg = a < 0 ? -1 : 1;
	if (h > (90LL << 17)) { h = (180LL << 17) - h; sg = -sg; }
	if (h > (45LL << 17))
		return sg / tan((double)((90LL << 17) - h) / 131072.0 * DEG);
	return sg * tan((double)h / 131072.0 * DEG);
}

static void test_tan(void)
{
	int64_t d;
	int i, bad = 0, o;
	double emax16 = 0, erel = 0, eabs = 0, eabs1 = 0;
	/* Q16 tan: rounded to nearest within the precision of the reference */
	for (d = -(int64_t)89 * 65536 - 65535; d <= (int64_t)89 * 65536 + 65535; d += 1237) {
		double t = tan((double)d / 65536.0 * DEG) * 65536.0, e;
		pl_q16 r;
		o = 0;
		r = pl_tan_deg((pl_q16)d, &o);
		if (fabs(t) >= 2147483647.0) { if (!o) bad++; continue; }
		e = fabs(r - t);
		if (o) bad++;
		if (e > emax16) emax16 = e;
	}
	/* near +-90 degrees: saturation boundary and accuracy of large values */
	for (d = 90 * 65536 - 400; d < 90 * 65536; d++) {
		double t = tan((double)d / 65536.0 * DEG) * 65536.0;
		pl_q16 r;
		o = 0;
		r = pl_tan_deg((pl_q16)d, &o);
		if (t >= 2147483647.5) {
			if (!o || r != INT32_MAX) bad++;
		} else {
			double e = fabs(r - t);
			if (o) bad++;
			if (e > emax16) emax16 = e;
		}
		r = pl_tan_deg((pl_q16)-d, &o);
		if (t >= 2147483647.5 && r != INT32_MIN) bad++;
	}
	printf("tan_deg (Q16): max error %.3f LSB\n", emax16);
	CHECK_EQ(bad, 0);
	CHECK_MSG(emax16 <= 0.5 + 1e-3, "tan err %.3f LSB", emax16);
	o = 0;
	CHECK_EQ(pl_tan_deg(PL_Q16(90), &o), INT32_MAX);
	CHECK(o);
	o = 0;
	CHECK_EQ(pl_tan_deg(-PL_Q16(90), &o), INT32_MAX);
	CHECK(o);
	CHECK_EQ(pl_tan_deg(PL_Q16(45), NULL), PL_Q16(1));
	CHECK_EQ(pl_tan_deg(-PL_Q16(45), NULL), -PL_Q16(1));
	CHECK_EQ(pl_tan_deg(PL_Q16(135), NULL), -PL_Q16(1));
	CHECK_EQ(pl_tan_deg(PL_Q16(180), NULL), 0);
	CHECK_EQ(pl_tan_deg(0, NULL), 0);
	CHECK_NEAR(pl_tan_deg(PL_Q16(60), NULL) / 65536.0, sqrt(3.0), 0.5 / 65536 + 1e-9);
	/* Q32.32 half-angle tan: relative accuracy everywhere */
	for (i = 0; i < 300000; i++) {
		pl_q16 a = i < 100000 ? (pl_q16)(rnd64() % (uint64_t)(180 * 65536)) :
		           i < 200000 ? (pl_q16)(180 * 65536 - 1 - (int32_t)(rnd64() % 70000)) :
		           (pl_q16)(rnd64() % 70000);
		double t, r;
		if (a == 0)
			continue;
		if (i & 1)
			a = -a;
		o = 0;
		r = (double)pl_tan_half_deg_q32(a, &o) / 4294967296.0;
		t = tan_half_ref(a);
		if (o) { bad++; continue; }
		/* relative error beyond the final rounding to Q32.32 */
		if ((fabs(r - t) - 0.5 / 4294967296.0) / fabs(t) > erel)
			erel = (fabs(r - t) - 0.5 / 4294967296.0) / fabs(t);
		if (fabs(r - t) * 4294967296.0 > eabs) eabs = fabs(r - t) * 4294967296.0;
		if (fabs(t) < 1 && fabs(r - t) * 4294967296.0 > eabs1) eabs1 = fabs(r - t) * 4294967296.0;
	}
	printf("tan_half_deg_q32: max error 0.5 LSB + %.3g relative, max error %.3f LSB "
	       "for |tan| < 1\n", erel, eabs1);
	CHECK_MSG(erel < 1e-11, "tan_half rel err %.3g", erel);
	CHECK_MSG(eabs1 <= 0.5 + 1e-3, "tan_half abs err %.3f LSB", eabs1);
	CHECK_EQ(bad, 0);
	o = 0;
	CHECK_EQ(pl_tan_half_deg_q32(PL_Q16(180), &o), INT64_MAX);
	CHECK(o);
	CHECK_EQ(pl_tan_half_deg_q32(PL_Q16(90), NULL), (int64_t)1 << 32);
	CHECK_EQ(pl_tan_half_deg_q32(PL_Q16(360), NULL), 0);
	CHECK_EQ(pl_tan_half_deg_q32(INT32_MIN, NULL),
	         pl_tan_half_deg_q32((pl_q16)(INT32_MIN + 360 * 65536 * 90), NULL));
}

static void test_pow(void)
{
	int i;
	double emax = 0;
	static const unsigned ns[] = { 0, 1, 2, 3, 5, 8, 10, 17, 20, 32, 50, 64, 100, 128, 255,
		256, 500, 1000, 1024, 4096, 100000, 4000000000u };
	for (i = 0; i < 60000; i++) {
		unsigned n = ns[i % (int)(sizeof ns / sizeof ns[0])];
		pl_q30 x;
		double ref, e;
		switch (i % 4) {
		case 0: x = (pl_q30)(rnd64() % (PL_Q30_ONE + 1u)); break;
		case 1: x = PL_Q30_ONE - (pl_q30)(rnd64() % 100000); break;  /* near 1: the hard case */
		case 2: x = -(pl_q30)(rnd64() % (PL_Q30_ONE + 1u)); break;
		default: x = (pl_q30)(unif() * unif() * PL_Q30_ONE); break;
		}
		ref = pow(x / 1073741824.0, (double)n) * 1073741824.0;
		e = fabs(pl_q30_pow(x, n) - ref);
		if (e > emax) emax = e;
	}
	printf("q30_pow (|x| <= 1, n up to 4e9): max error %.3f LSB\n", emax);
	CHECK_MSG(emax <= 1.0, "pow err %.3f", emax);
	CHECK_EQ(pl_q30_pow(0, 0), PL_Q30_ONE);
	CHECK_EQ(pl_q30_pow(0, 5), 0);
	CHECK_EQ(pl_q30_pow(PL_Q30_ONE, 1000000), PL_Q30_ONE);
	CHECK_EQ(pl_q30_pow(-PL_Q30_ONE, 1001), -PL_Q30_ONE);
	CHECK_EQ(pl_q30_pow(-PL_Q30_ONE, 1000), PL_Q30_ONE);
	CHECK_EQ(pl_q30_pow(PL_Q30_ONE / 2, 2), PL_Q30_ONE / 4);
	CHECK_EQ(pl_q30_pow(PL_Q30_ONE / 2, 30), 1);
	CHECK_EQ(pl_q30_pow(PL_Q30_ONE / 2, 31), 1);   /* 0.5 LSB rounds away from zero */
	CHECK_EQ(pl_q30_pow(PL_Q30_ONE / 2, 32), 0);
	CHECK_EQ(pl_q30_pow(-PL_Q30_ONE / 2, 3), -PL_Q30_ONE / 8);
	/* |x| > 1 saturates */
	CHECK_EQ(pl_q30_pow(INT32_MAX, 2), INT32_MAX);
	CHECK_EQ(pl_q30_pow(INT32_MIN, 3), INT32_MIN);
	CHECK_EQ(pl_q30_pow(INT32_MIN, 2), INT32_MAX);
	CHECK_EQ(pl_q30_pow(PL_Q30_ONE + PL_Q30_ONE / 4, 2), PL_Q30_ONE + PL_Q30_ONE / 2 + PL_Q30_ONE / 16);
	CHECK_EQ(pl_q30_pow(PL_Q30_ONE + 1, 0), PL_Q30_ONE);
	CHECK_EQ(pl_q30_pow(INT32_MIN, 1), INT32_MIN);
}

int main(void)
{
	RUN(test_inline_helpers);
	RUN(test_div);
	RUN(test_sqrt);
	RUN(test_normalize);
	RUN(test_rsqrt);
	RUN(test_sincos);
	RUN(test_tan);
	RUN(test_pow);
	return pl_test_report();
}
