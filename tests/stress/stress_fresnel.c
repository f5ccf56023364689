/* stress_fresnel.c: randomized and adversarial inputs for every Fresnel
 * function. Seeded (BN_STRESS_SEED, default 20261213) and reproducible; at
 * least 1e6 random cases per model (BN_STRESS_CASES). A failure prints the
 * input that broke it.
 *
 * Checks (tolerances and where they come from):
 *  - outputs finite and in [0, 1] (every F0 here comes from n, k, so <= 1);
 *  - F(mu = 1) = F0 and F(mu = 0) = 1 within 1e-6 (the stated bound);
 *  - float vs double within 1e-5 (the stated bound) plus the function's own
 *    conditioning: the largest change of the double function when n, k and mu
 *    move by 4 float ulps (2^-22 relative). Where the exact Fresnel has an
 *    infinite slope (a dielectric's critical angle, n < 1, k = 0) no float
 *    evaluation can meet 1e-5, and this term is what float input rounding
 *    alone already causes; the count of such cases is printed;
 *  - the real and complex exact forms agree within 1e-9 (plus the same
 *    conditioning term at double precision);
 *  - the Lazanyi RGB form: the same checks per channel, and bit-identical
 *    to the per-channel form.
 */
#include <stdlib.h>
#include <string.h>

#include "bn/bn_fresnel.h"
#include "bn/bn_fresnel_fit.h"
#include "bn_test.h"

static long g_cases = 1000000;
static long g_conditioned; /* float/double cases that needed the conditioning term */

/* mu: uniform most of the time, otherwise one of the hazards. */
static double pick_mu(bn_test_rng *r)
{
    static const double hazards[] = {0.0, 1e-40, 1e-45, 1e-30, 1e-8, 1.0 - 1e-7, 1.0, -1e-7, 1.0 + 1e-7, -0.5, 1.5,
                                     0.5, 1.0 / 7.0};
    if (bn_test_uniform(r) < 0.2)
        return hazards[bn_test_next(r) % (sizeof hazards / sizeof hazards[0])];
    return bn_test_uniform(r);
}

static double log_uniform(bn_test_rng *r, double lo, double hi)
{
    return exp(log(lo) + (log(hi) - log(lo)) * bn_test_uniform(r));
}

#define FAIL_INPUT(model, fmt, ...)                                                         \
    do {                                                                                    \
        bn_test_failures++;                                                                 \
        if (bn_test_failures < 20)                                                          \
            fprintf(stderr, "stress %s: " fmt "\n", model, __VA_ARGS__);                    \
    } while (0)

static int in01(double v) { return v >= 0.0 && v <= 1.0; }

static void stress_exact(bn_test_rng *r)
{
    for (long i = 0; i < g_cases; i++) {
        double n = log_uniform(r, 0.01, 50.0);
        double k = bn_test_uniform(r) < 0.1 ? 0.0 : log_uniform(r, 1e-3, 100.0);
        double mu = pick_mu(r);
        float nf = (float)n, kf = (float)k, muf = (float)mu;
        double nd = nf, kd = kf, mud = muf; /* the double function at the float inputs */
        double Fd = bn_fresnel_conductor_d(nd, kd, mud);
        double Fc = bn_fresnel_conductor_complex_d(nd, kd, mud);
        float Ff = bn_fresnel_conductor_f(nf, kf, muf);
        bn_test_checks += 4;
        if (!in01(Fd) || !in01(Fc) || !in01(Ff))
            FAIL_INPUT("exact", "n=%.9g k=%.9g mu=%.9g: F double %.9g complex %.9g float %.9g out of [0,1]", nd, kd, mud,
                       Fd, Fc, (double)Ff);
        /* conditioning: 4 float ulps of each input */
        double h = 0.0, hd = 0.0, e = 2.384185791015625e-7, ed = 8.881784197001252e-16;
        double mc = mud < 0 ? 0 : (mud > 1 ? 1 : mud);
        for (int s = -1; s <= 1; s += 2) {
            h = fmax(h, fabs(bn_fresnel_conductor_d(nd * (1 + s * e), kd, mc) - Fd));
            h = fmax(h, fabs(bn_fresnel_conductor_d(nd, kd * (1 + s * e), mc) - Fd));
            h = fmax(h, fabs(bn_fresnel_conductor_d(nd, kd, mc + s * e) - Fd));
            hd = fmax(hd, fabs(bn_fresnel_conductor_d(nd * (1 + s * ed), kd, mc) - Fd));
            hd = fmax(hd, fabs(bn_fresnel_conductor_d(nd, kd, mc + s * ed) - Fd));
        }
        double dff = fabs((double)Ff - Fd);
        if (!(dff <= 1e-5 + h))
            FAIL_INPUT("exact", "n=%.9g k=%.9g mu=%.9g: float %.9g vs double %.9g (diff %.3g, conditioning %.3g)", nd, kd,
                       mud, (double)Ff, Fd, dff, h);
        else if (dff > 1e-5)
            g_conditioned++;
        if (!(fabs(Fc - Fd) <= 1e-9 + hd))
            FAIL_INPUT("exact", "n=%.9g k=%.9g mu=%.9g: real %.17g vs complex %.17g", nd, kd, mud, Fd, Fc);
        double f0 = bn_fresnel_f0_d(nd, kd);
        double F1 = bn_fresnel_conductor_d(nd, kd, 1.0), F0g = bn_fresnel_conductor_d(nd, kd, 0.0);
        float F1f = bn_fresnel_conductor_f(nf, kf, 1.0f), F0f = bn_fresnel_conductor_f(nf, kf, 0.0f);
        bn_test_checks += 2;
        if (!(fabs(F1 - f0) <= 1e-6 && fabs(F1f - f0) <= 1e-6 && fabs(F0g - 1.0) <= 1e-6 && fabs(F0f - 1.0f) <= 1e-6))
            FAIL_INPUT("exact", "n=%.9g k=%.9g: F(1) %.9g / %.9g vs F0 %.9g; F(0) %.9g / %.9g", nd, kd, F1, (double)F1f,
                       f0, F0g, (double)F0f);
    }
}

/* One approximation: its double and float forms with parameters p. */
typedef struct approx {
    const char *name;
    double (*d)(const double *p, double mu);
    float (*f)(const float *p, float mu);
    void (*params)(bn_test_rng *r, double f0, double *p); /* p[0] = f0 */
} approx;

static double schlick_d(const double *p, double mu) { return bn_fresnel_schlick_d(p[0], mu); }
static float schlick_f(const float *p, float mu) { return bn_fresnel_schlick_f(p[0], mu); }
static void schlick_p(bn_test_rng *r, double f0, double *p) { (void)r; p[0] = f0; }

static double lazanyi_d(const double *p, double mu) { return bn_fresnel_lazanyi_d(p[0], p[1], p[2], mu); }
static float lazanyi_f(const float *p, float mu) { return bn_fresnel_lazanyi_f(p[0], p[1], p[2], mu); }
static void lazanyi_p(bn_test_rng *r, double f0, double *p)
{
    p[0] = f0;
    p[1] = -5.0 + 10.0 * bn_test_uniform(r);
    p[2] = log_uniform(r, 0.05, 20.0);
}

static double f82_d(const double *p, double mu) { return bn_fresnel_f82tint_d(p[0], p[1], mu); }
static float f82_f(const float *p, float mu) { return bn_fresnel_f82tint_f(p[0], p[1], mu); }
static void f82_p(bn_test_rng *r, double f0, double *p)
{
    p[0] = f0;
    p[1] = 1.5 * bn_test_uniform(r);
}

static double rational_d(const double *p, double mu) { return bn_fresnel_rational_d(p[0], p[1], p[2], mu); }
static float rational_f(const float *p, float mu) { return bn_fresnel_rational_f(p[0], p[1], p[2], mu); }
static void rational_p(bn_test_rng *r, double f0, double *p)
{
    p[0] = f0;
    p[1] = log_uniform(r, 1e-2, 1e6);
    p[2] = -1.0 + 2.0 * bn_test_uniform(r);
}

static void stress_approx(bn_test_rng *r, const approx *a)
{
    for (long i = 0; i < g_cases; i++) {
        double n = log_uniform(r, 0.01, 50.0);
        double k = bn_test_uniform(r) < 0.1 ? 0.0 : log_uniform(r, 1e-3, 100.0);
        double f0 = bn_fresnel_f0_d(n, k), p[4];
        a->params(r, f0, p);
        float pf[4] = {(float)p[0], (float)p[1], (float)p[2], (float)p[3]};
        double pd[4] = {pf[0], pf[1], pf[2], pf[3]};
        double mu = pick_mu(r);
        float muf = (float)mu;
        double Fd = a->d(pd, (double)muf);
        float Ff = a->f(pf, muf);
        bn_test_checks += 3;
        if (!in01(Fd) || !in01(Ff))
            FAIL_INPUT(a->name, "f0=%.9g p=(%.9g, %.9g) mu=%.9g: %.9g / %.9g out of [0,1]", pd[0], pd[1], pd[2],
                       (double)muf, Fd, (double)Ff);
        double h = 0.0, e = 2.384185791015625e-7, mc = muf < 0 ? 0 : (muf > 1 ? 1 : muf);
        for (int s = -1; s <= 1; s += 2)
            h = fmax(h, fabs(a->d(pd, mc + s * e) - Fd));
        if (!(fabs((double)Ff - Fd) <= 1e-5 + h))
            FAIL_INPUT(a->name, "f0=%.9g p=(%.9g, %.9g) mu=%.9g: float %.9g vs double %.9g", pd[0], pd[1], pd[2],
                       (double)muf, (double)Ff, Fd);
        double F1 = a->d(pd, 1.0), F0 = a->d(pd, 0.0);
        float F1f = a->f(pf, 1.0f), F0f = a->f(pf, 0.0f);
        if (!(fabs(F1 - pd[0]) <= 1e-6 && fabs(F1f - pd[0]) <= 1e-6 && fabs(F0 - 1.0) <= 1e-6 && fabs(F0f - 1.0f) <= 1e-6))
            FAIL_INPUT(a->name, "f0=%.9g p=(%.9g, %.9g): F(1) %.9g / %.9g, F(0) %.9g / %.9g", pd[0], pd[1], pd[2], F1,
                       (double)F1f, F0, (double)F0f);
    }
}

/* The Lazanyi RGB form: three channels with their own f0, a, alpha at one mu;
 * each channel checked as stress_approx checks the per-channel form, and
 * bit-identical to it. */
static void stress_lazanyi_rgb(bn_test_rng *r)
{
    for (long i = 0; i < g_cases; i++) {
        float f0[3], a[3], al[3], F[3], F1[3], F0g[3];
        double pd[3][3];
        for (int c = 0; c < 3; c++) {
            double n = log_uniform(r, 0.01, 50.0);
            double k = bn_test_uniform(r) < 0.1 ? 0.0 : log_uniform(r, 1e-3, 100.0);
            double p[4];
            lazanyi_p(r, bn_fresnel_f0_d(n, k), p);
            f0[c] = (float)p[0];
            a[c] = (float)p[1];
            al[c] = (float)p[2];
            pd[c][0] = f0[c];
            pd[c][1] = a[c];
            pd[c][2] = al[c];
        }
        float muf = (float)pick_mu(r);
        bn_fresnel_lazanyi_rgb_f(f0, a, al, muf, F);
        bn_fresnel_lazanyi_rgb_f(f0, a, al, 1.0f, F1);
        bn_fresnel_lazanyi_rgb_f(f0, a, al, 0.0f, F0g);
        double mc = muf < 0 ? 0 : (muf > 1 ? 1 : muf), e = 2.384185791015625e-7;
        for (int c = 0; c < 3; c++) {
            double Fd = bn_fresnel_lazanyi_d(pd[c][0], pd[c][1], pd[c][2], (double)muf);
            float one = bn_fresnel_lazanyi_f(f0[c], a[c], al[c], muf);
            bn_test_checks += 4;
            if (!in01(F[c]))
                FAIL_INPUT("lazanyi-rgb", "channel %d f0=%.9g a=%.9g alpha=%.9g mu=%.9g: %.9g out of [0,1]", c, pd[c][0],
                           pd[c][1], pd[c][2], (double)muf, (double)F[c]);
            double h = 0.0;
            for (int sg = -1; sg <= 1; sg += 2)
                h = fmax(h, fabs(bn_fresnel_lazanyi_d(pd[c][0], pd[c][1], pd[c][2], mc + sg * e) - Fd));
            if (!(fabs((double)F[c] - Fd) <= 1e-5 + h))
                FAIL_INPUT("lazanyi-rgb", "channel %d f0=%.9g a=%.9g alpha=%.9g mu=%.9g: float %.9g vs double %.9g", c,
                           pd[c][0], pd[c][1], pd[c][2], (double)muf, (double)F[c], Fd);
            if (!(fabs(F1[c] - pd[c][0]) <= 1e-6 && fabs(F0g[c] - 1.0f) <= 1e-6))
                FAIL_INPUT("lazanyi-rgb", "channel %d f0=%.9g a=%.9g alpha=%.9g: F(1) %.9g, F(0) %.9g", c, pd[c][0],
                           pd[c][1], pd[c][2], (double)F1[c], (double)F0g[c]);
            if (memcmp(&one, &F[c], sizeof one) != 0)
                FAIL_INPUT("lazanyi-rgb", "channel %d f0=%.9g a=%.9g alpha=%.9g mu=%.9g: RGB %a, per channel %a", c,
                           pd[c][0], pd[c][1], pd[c][2], (double)muf, (double)F[c], (double)one);
        }
    }
}

static void stress_lut(bn_test_rng *r)
{
    long tables = g_cases / 1000;
    for (long i = 0; i < tables; i++) {
        double n = log_uniform(r, 0.01, 50.0), k = log_uniform(r, 1e-3, 100.0);
        double lut_d[BN_FRESNEL_LUT_SIZE];
        float lut_f[BN_FRESNEL_LUT_SIZE];
        for (int j = 0; j < BN_FRESNEL_LUT_SIZE; j++) {
            double u = (double)j / (BN_FRESNEL_LUT_SIZE - 1);
            lut_d[j] = bn_fresnel_conductor_d(n, k, u * u);
            lut_f[j] = (float)lut_d[j];
            lut_d[j] = lut_f[j];
        }
        for (int m = 0; m < 1000; m++) {
            double mu = pick_mu(r);
            float muf = (float)mu;
            double Fd = bn_fresnel_lut_d(lut_d, BN_FRESNEL_LUT_SIZE, muf);
            float Ff = bn_fresnel_lut_f(lut_f, BN_FRESNEL_LUT_SIZE, muf);
            bn_test_checks += 2;
            if (!in01(Fd) || !in01(Ff) || !(fabs(Fd - Ff) <= 1e-5))
                FAIL_INPUT("lut", "n=%.9g k=%.9g mu=%.9g: %.9g / %.9g", n, k, (double)muf, Fd, (double)Ff);
        }
        bn_test_checks++;
        if (!(fabs(bn_fresnel_lut_f(lut_f, BN_FRESNEL_LUT_SIZE, 0.0f) - 1.0f) <= 1e-6 &&
              fabs(bn_fresnel_lut_f(lut_f, BN_FRESNEL_LUT_SIZE, 1.0f) - bn_fresnel_f0_d(n, k)) <= 1e-6))
            FAIL_INPUT("lut", "n=%.9g k=%.9g: endpoints", n, k);
    }
}

static void stress_gulbrandsen(bn_test_rng *r)
{
    for (long i = 0; i < g_cases; i++) {
        double rr = bn_test_uniform(r), g = bn_test_uniform(r), n, k, r2, g2;
        if (i % 97 == 0)
            rr = (i % 2) ? 1.0 : 0.0;
        bn_gulbrandsen_to_nk(rr, g, &n, &k);
        bn_test_checks++;
        if (!(n > 0 && k >= 0 && isfinite(n) && isfinite(k))) {
            FAIL_INPUT("gulbrandsen", "r=%.17g g=%.17g -> n=%.9g k=%.9g", rr, g, n, k);
            continue;
        }
        if (rr > 1e-6 && rr < 0.99) {
            bn_gulbrandsen_from_nk(n, k, &r2, &g2);
            bn_test_checks++;
            if (!(fabs(r2 - rr) <= 1e-9 && fabs(g2 - g) <= 1e-6))
                FAIL_INPUT("gulbrandsen", "r=%.17g g=%.17g -> n=%.9g k=%.9g -> r=%.17g g=%.17g", rr, g, n, k, r2, g2);
        }
    }
}

/* NaN and infinities in every input: finite outputs in [0, 1]. */
static void stress_nonfinite(void)
{
    const double bad[] = {NAN, INFINITY, -INFINITY, -1.0, 0.0, 1e300, -1e300, 1e-320};
    const int nb = (int)(sizeof bad / sizeof bad[0]);
    for (int a = 0; a < nb; a++)
        for (int b = 0; b < nb; b++)
            for (int c = 0; c < nb; c++) {
                double x = bad[a], y = bad[b], z = bad[c];
                double v[] = {
                    bn_fresnel_conductor_d(x, y, z), bn_fresnel_conductor_complex_d(x, y, z),
                    bn_fresnel_conductor_f((float)x, (float)y, (float)z), bn_fresnel_f0_d(x, y),
                    bn_fresnel_f0_f((float)x, (float)y), bn_fresnel_schlick_d(0.5, z), bn_fresnel_schlick_f(0.5f, (float)z),
                    bn_fresnel_lazanyi_d(0.5, x, y, z), bn_fresnel_lazanyi_f(0.5f, (float)x, (float)y, (float)z),
                    bn_fresnel_f82tint_d(0.5, x, z), bn_fresnel_f82tint_f(0.5f, (float)x, (float)z),
                    bn_fresnel_rational_d(0.5, x, y, z), bn_fresnel_rational_f(0.5f, (float)x, (float)y, (float)z),
                    bn_fresnel_schlick_d(x, 0.5), bn_fresnel_lazanyi_d(x, 1.0, 5.0, 0.5), bn_fresnel_rational_d(x, 20.0, 0.0, 0.5),
                };
                for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
                    bn_test_checks++;
                    /* f0 = x itself may be out of range for the last three; then only finiteness is required */
                    int range_ok = i >= 13 ? isfinite(v[i]) : in01(v[i]);
                    if (!range_ok || !isfinite(v[i]))
                        FAIL_INPUT("nonfinite", "function %zu at (%g, %g, %g) gave %g", i, x, y, z, v[i]);
                }
                /* the RGB form with the bad values in every parameter of one channel */
                float bf[3] = {0.5f, 0.5f, 0.5f}, ba[3] = {1.0f, (float)x, 1.0f}, bl[3] = {5.0f, 5.0f, (float)y}, F[3];
                bn_fresnel_lazanyi_rgb_f(bf, ba, bl, (float)z, F);
                for (int ch = 0; ch < 3; ch++) {
                    bn_test_checks++;
                    if (!in01(F[ch]))
                        FAIL_INPUT("nonfinite", "lazanyi rgb channel %d at (%g, %g, %g) gave %g", ch, x, y, z, (double)F[ch]);
                }
                double n, k;
                bn_gulbrandsen_to_nk(x, y, &n, &k);
                bn_test_checks++;
                if (!(isfinite(n) && isfinite(k) && n > 0 && k >= 0))
                    FAIL_INPUT("nonfinite", "gulbrandsen(%g, %g) = %g, %g", x, y, n, k);
            }
}

int main(void)
{
    unsigned long long seed = 20261213ULL;
    const char *s = getenv("BN_STRESS_SEED");
    if (s && *s)
        seed = strtoull(s, NULL, 10);
    const char *c = getenv("BN_STRESS_CASES");
    if (c && *c)
        g_cases = strtol(c, NULL, 10);
    printf("stress_fresnel: seed %llu (BN_STRESS_SEED), %ld cases per model (BN_STRESS_CASES)\n", seed, g_cases);
    bn_test_rng r = {seed ? seed : 1};
    stress_exact(&r);
    static const approx models[] = {
        {"schlick", schlick_d, schlick_f, schlick_p},
        {"lazanyi", lazanyi_d, lazanyi_f, lazanyi_p},
        {"f82tint", f82_d, f82_f, f82_p},
        {"rational", rational_d, rational_f, rational_p},
    };
    for (size_t i = 0; i < sizeof models / sizeof models[0]; i++)
        stress_approx(&r, &models[i]);
    stress_lazanyi_rgb(&r);
    stress_lut(&r);
    stress_gulbrandsen(&r);
    stress_nonfinite();
    printf("exact float vs double: %ld cases beyond 1e-5 were within the conditioning bound\n", g_conditioned);
    return bn_test_report("stress_fresnel");
}
