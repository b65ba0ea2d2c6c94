/* The in-house test runner: needs only printf, so tests can also run on a target.
**
**   static void test_x(void) { CHECK(1 + 1 == 2); CHECK_NEAR(a, b, 1e-9); }
**   int main(void) { RUN(test_x); return pl_test_report(); }
**
** Each CHECK counts as one assertion; a test program prints "N passed, N failed"
** and exits non-zero on any failure.
*/
#ifndef PLTEST_H
#define PLTEST_H

#include <stdio.h>
#include <math.h>

static int pl_test_pass, pl_test_fail;
static const char *pl_test_name = "";

#define CHECK(c) do { if (c) pl_test_pass++; else { pl_test_fail++; \
	printf("FAIL %s:%d (%s): %s\n", __FILE__, __LINE__, pl_test_name, #c); } } while (0)
#define CHECK_MSG(c, ...) do { if (c) pl_test_pass++; else { pl_test_fail++; \
	printf("FAIL %s:%d (%s): %s: ", __FILE__, __LINE__, pl_test_name, #c); \
	printf(__VA_ARGS__); printf("\n"); } } while (0)
#define CHECK_EQ(a, b) CHECK_MSG((a) == (b), "%lld != %lld", (long long)(a), (long long)(b))
#define CHECK_NEAR(a, b, tol) CHECK_MSG(fabs((double)(a) - (double)(b)) <= (tol), \
	"%.9g vs %.9g (tol %.3g)", (double)(a), (double)(b), (double)(tol))
#define RUN(fn) do { pl_test_name = #fn; fn(); } while (0)

static inline int pl_test_report(void)
{
	printf("%d passed, %d failed\n", pl_test_pass, pl_test_fail);
	return pl_test_fail != 0;
}

#endif
