/* bn_test.h: a minimal test harness: CHECK macros that report the file, line
 * and values of a failure, keep going, and make main() return non-zero. */
#ifndef BN_TEST_H
#define BN_TEST_H

#include <math.h>
#include <stdio.h>
#include <string.h>

static int bn_test_failures;
static int bn_test_checks;

#define CHECK(cond)                                                             \
    do {                                                                        \
        bn_test_checks++;                                                       \
        if (!(cond)) {                                                          \
            bn_test_failures++;                                                 \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
        }                                                                       \
    } while (0)

#define CHECK_MSG(cond, ...)                                                    \
    do {                                                                        \
        bn_test_checks++;                                                       \
        if (!(cond)) {                                                          \
            bn_test_failures++;                                                 \
            fprintf(stderr, "%s:%d: CHECK failed: %s: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                       \
            fputc('\n', stderr);                                                \
        }                                                                       \
    } while (0)

/* |a - b| <= tol (NaN fails). */
#define CHECK_NEAR(a, b, tol)                                                   \
    do {                                                                        \
        double bn__a = (double)(a), bn__b = (double)(b), bn__t = (double)(tol); \
        bn_test_checks++;                                                       \
        if (!(fabs(bn__a - bn__b) <= bn__t)) {                                  \
            bn_test_failures++;                                                 \
            fprintf(stderr, "%s:%d: CHECK_NEAR failed: %s = %.12g, %s = %.12g, |diff| %.3g > %.3g\n", \
                    __FILE__, __LINE__, #a, bn__a, #b, bn__b, fabs(bn__a - bn__b), bn__t); \
        }                                                                       \
    } while (0)

static inline int bn_test_report(const char *name)
{
    if (bn_test_failures)
        fprintf(stderr, "%s: %d of %d checks failed\n", name, bn_test_failures, bn_test_checks);
    else
        printf("%s: all %d checks passed\n", name, bn_test_checks);
    return bn_test_failures ? 1 : 0;
}

/* Deterministic PRNG for tests (xorshift64*). */
typedef struct { unsigned long long s; } bn_test_rng;
static inline unsigned long long bn_test_next(bn_test_rng *r)
{
    r->s ^= r->s >> 12;
    r->s ^= r->s << 25;
    r->s ^= r->s >> 27;
    return r->s * 2685821657736338717ULL;
}
/* Uniform in [0, 1). */
static inline double bn_test_uniform(bn_test_rng *r) { return (double)(bn_test_next(r) >> 11) * (1.0 / 9007199254740992.0); }

#endif
