/* unit_fresnel.c: the exact conductor Fresnel and the approximations:
 * agreement of the two exact forms, limits, Gulbrandsen's mapping, the error
 * anchors of docs/methods.md §1.5 (pbrt-v4 n, k, monochromatic), and the float
 * log2/exp2 of the Lazanyi float form (bn_fastmath.h) over every float of the
 * domain that form uses, with its RGB form. */
#include <stdint.h>
#include <string.h>

#include "bn/bn_fresnel.h"
#include "bn/bn_fresnel_fit.h"
#include "bn/bn_math.h"
#include "bn_test.h"

static void check_exact_forms_agree(void)
{
    static const double ns[] = {0.01, 0.05, 0.2, 0.5, 0.9, 1.0, 1.1, 1.5, 3.0, 10.0, 50.0};
    static const double ks[] = {0.0, 1e-3, 0.01, 0.5, 1.0, 3.0, 10.0, 100.0};
    double worst = 0.0;
    for (size_t a = 0; a < sizeof ns / sizeof ns[0]; a++)
        for (size_t b = 0; b < sizeof ks / sizeof ks[0]; b++)
            for (int i = 0; i <= 1000; i++) {
                double mu = i / 1000.0;
                double r = bn_fresnel_conductor_d(ns[a], ks[b], mu);
                double c = bn_fresnel_conductor_complex_d(ns[a], ks[b], mu);
                double d = fabs(r - c);
                if (d > worst)
                    worst = d;
                if (!(d <= 1e-12))
                    CHECK_MSG(0, "n=%g k=%g mu=%g: real %.17g complex %.17g", ns[a], ks[b], mu, r, c);
            }
    printf("real vs complex form: max |diff| %.3g over the grid\n", worst);
}

static void check_limits(void)
{
    static const double ns[] = {0.05, 0.5, 1.0, 1.5, 3.0, 20.0};
    static const double ks[] = {0.0, 0.5, 3.0, 50.0};
    for (size_t a = 0; a < 6; a++)
        for (size_t b = 0; b < 4; b++) {
            double n = ns[a], k = ks[b], f0 = bn_fresnel_f0_d(n, k);
            CHECK_NEAR(bn_fresnel_conductor_d(n, k, 1.0), f0, 1e-12);
            CHECK_NEAR(bn_fresnel_conductor_d(n, k, 0.0), 1.0, 1e-15);
            CHECK_NEAR(bn_fresnel_schlick_d(f0, 1.0), f0, 1e-15);
            CHECK_NEAR(bn_fresnel_schlick_d(f0, 0.0), 1.0, 1e-15);
            CHECK_NEAR(bn_fresnel_lazanyi_d(f0, 2.0, 6.0, 1.0), f0, 1e-15);
            CHECK_NEAR(bn_fresnel_lazanyi_d(f0, 2.0, 6.0, 0.0), 1.0, 1e-15);
            CHECK_NEAR(bn_fresnel_rational_d(f0, 20.0, 0.05, 1.0), f0, 1e-12);
            CHECK_NEAR(bn_fresnel_rational_d(f0, 20.0, 0.05, 0.0), 1.0, 1e-12);
            CHECK_NEAR(bn_fresnel_f82tint_d(f0, 0.9, 1.0), f0, 1e-12);
            CHECK_NEAR(bn_fresnel_f82tint_d(f0, 0.9, 0.0), 1.0, 1e-12);
        }
    /* k = 0, n = 1: no interface, F = 0 except at exactly grazing incidence. */
    CHECK_NEAR(bn_fresnel_conductor_d(1.0, 0.0, 0.5), 0.0, 1e-15);
    /* Dielectric from inside (n < 1): total internal reflection past the
     * critical angle, sin(theta_c) = n. */
    CHECK_NEAR(bn_fresnel_conductor_d(0.5, 0.0, cos(asin(0.5) + 0.01)), 1.0, 1e-12);
    /* Glass n = 1.5 at normal incidence: 4 %. */
    CHECK_NEAR(bn_fresnel_conductor_d(1.5, 0.0, 1.0), 0.04, 1e-12);
    /* F82-tint with tint 1 is Schlick; with a physical tint it is Lazanyi's
     * alpha = 6 form (docs/methods.md §1.4). */
    CHECK_NEAR(bn_fresnel_f82tint_d(0.6, 1.0, 0.3), bn_fresnel_schlick_d(0.6, 0.3), 1e-15);
    double mb = 1.0 / 7.0, sb = bn_fresnel_schlick_d(0.6, mb), fb = 0.5;
    double b = (sb - fb) / (mb * pow(1 - mb, 6));
    for (int i = 0; i <= 10; i++)
        CHECK_NEAR(bn_fresnel_f82tint_d(0.6, fb / sb, i / 10.0), bn_fresnel_lazanyi_d(0.6, b, 6.0, i / 10.0), 1e-12);
}

static void check_gulbrandsen(void)
{
    for (int i = 1; i < 99; i++)
        for (int j = 0; j <= 20; j++) {
            double r = i / 100.0, g = j / 20.0, n, k, r2, g2;
            bn_gulbrandsen_to_nk(r, g, &n, &k);
            CHECK(n > 0 && k >= 0);
            bn_gulbrandsen_from_nk(n, k, &r2, &g2);
            CHECK_NEAR(r2, r, 1e-9);
            CHECK_NEAR(g2, g, 1e-7);
            CHECK_NEAR(bn_fresnel_f0_d(n, k), r, 1e-9);
        }
    /* base colour -> n, k keeps F0 */
    double bc[3] = {0.95, 0.64, 0.54}, n[3], k[3];
    bn_fresnel_nk_from_base_color(bc, BN_GULBRANDSEN_DEFAULT_EDGE_TINT, n, k);
    for (int c = 0; c < 3; c++)
        CHECK_NEAR(bn_fresnel_f0_d(n[c], k[c]), bc[c], 1e-9);
}

/* docs/methods.md §1.5: monochromatic curves for pbrt-v4's n, k, errors over theta
 * uniform in [0, 90 deg], 901 samples. An anchor printed with d decimals
 * matches when our value rounds to it at d decimals, either directly or after
 * a first rounding at d + 1 decimals (Cr G: we compute LS6 = 0.02045, which
 * rounds to 0.020 directly but to 0.021 through 0.0205, the printed value).
 * The inputs are printed to 3 decimals, so n and k may also move by half a
 * unit of that digit (5e-4). */
typedef struct anchor_errs { double v[3]; } anchor_errs; /* Schlick max, Schlick mean, LS6 max */

static anchor_errs anchor_errors(double n, double k)
{
    anchor_errs r = {{0, 0, 0}};
    double n3[3] = {n, n, n}, k3[3] = {k, k, k};
    bn_fresnel_truth t;
    bn_error err;
    if (bn_fresnel_truth_nk(n3, k3, 1001, &t, &err) != BN_OK)
        return r;
    bn_fresnel_model m6;
    bn_fresnel_fit(&t, BN_FIT_LAZANYI_ALPHA6, &m6);
    double ssum = 0;
    for (int i = 0; i <= 900; i++) {
        double mu = cos((BN_PI / 2.0) * i / 900.0);
        double F = bn_fresnel_conductor_d(n, k, mu);
        double es = fabs(bn_fresnel_schlick_d(t.f0[0], mu) - F);
        r.v[0] = fmax(r.v[0], es);
        ssum += es;
        r.v[2] = fmax(r.v[2], fabs(bn_fresnel_model_eval_d(&m6, 0, mu) - F));
    }
    r.v[1] = ssum / 901;
    bn_fresnel_truth_free(&t);
    return r;
}

static int rounds_to(double v, double anchor, int d)
{
    double s = pow(10.0, d);
    long a = lround(anchor * s);
    return lround(v * s) == a || lround(round(v * s * 10.0) / 10.0) == a;
}

static void check_methods_anchors(void)
{
    /* anchor < 0: not in the table. dec: decimals printed. */
    struct { const char *what; double n, k, a[3]; int dec[3]; } rows[] = {
        {"Al 630", 1.357, 7.588, {0.117, 0.0237, 0.0179}, {3, 4, 4}},
        {"Al 532", 0.884, 6.470, {0.086, 0.0187, 0.0062}, {3, 4, 4}},
        {"Al 465", 0.660, 5.654, {0.069, 0.0158, 0.0057}, {3, 4, 4}},
        {"Cu 630", 0.246, 3.378, {0.023, 0.0066, 0.0078}, {3, 4, 4}},
        {"Cu 532", 1.072, 2.591, {0.043, 0.0103, 0.0055}, {3, 4, 4}},
        {"Cu 465", 1.157, 2.457, {0.039, 0.0085, 0.0027}, {3, 4, 4}},
        {"Au 630", 0.184, 3.066, {0.015, 0.0045, 0.0065}, {3, 4, 4}},
        {"Au 532", 0.457, 2.408, {0.0077, 0.0023, 0.0052}, {4, 4, 4}},
        {"Au 465", 1.372, 1.825, {0.018, 0.0066, 0.0205}, {3, 4, 4}},
        {"Ag 630", 0.134, 3.963, {0.015, 0.0041, 0.0037}, {3, 4, 4}},
        {"Ag 532", 0.130, 3.194, {0.012, 0.0035, 0.0049}, {3, 4, 4}},
        {"Cr R", 3.118, 3.319, {0.194, -1, 0.022}, {3, 0, 3}},
        {"Cr G", 3.025, 3.332, {0.190, -1, 0.021}, {3, 0, 3}},
        {"Cr B", 2.442, 3.203, {0.154, -1, 0.009}, {3, 0, 3}},
    };
    static const char *names[3] = {"Schlick max", "Schlick mean", "LS6 max"};
    for (size_t r = 0; r < sizeof rows / sizeof rows[0]; r++) {
        anchor_errs e[9];
        for (int i = 0; i < 9; i++)
            e[i] = anchor_errors(rows[r].n + 5e-4 * (i / 3 - 1), rows[r].k + 5e-4 * (i % 3 - 1));
        for (int q = 0; q < 3; q++) {
            if (rows[r].a[q] < 0)
                continue;
            int ok = 0;
            for (int i = 0; i < 9; i++)
                ok |= rounds_to(e[i].v[q], rows[r].a[q], rows[r].dec[q]);
            CHECK_MSG(ok, "%s: %s %.5f, anchor %.*f", rows[r].what, names[q], e[4].v[q], rows[r].dec[q], rows[r].a[q]);
        }
    }
}

/* ---- bn_fastmath.h: the float log2/exp2 of the Lazanyi float form ----
 * ulp(v) = 2^(floor(log2 |v|) - 23), the spacing of floats at v. */
static double ulp_of(double v) { return ldexp(1.0, ilogb(v != 0.0 ? v : 1.0) - 23); }

/* Every float x in [2^-24, 1]: the values of 1 - mu for float mu in [0, 1)
 * (x = 0, mu = 1, is masked by the caller). Bound 3 ulp of the result: the
 * two roundings in s = (m - 1)/(m + 1) (m - 1 is exact) give s, and so
 * log2 m, a relative error up to 2^-23; the Estrin sum rounds twice and the
 * addition of 64 e once (up to 1.5 ulp together), and the minimax error of
 * the float coefficients adds 1.3e-8 relative (0.22 ulp): 2.8 ulp. */
static void check_fast_log2(void)
{
    double worst_ulp = 0.0, worst_rel = 0.0, worst_abs = 0.0;
    float at = 0.0f;
    long bad_sign = 0;
    for (uint32_t b = 0x33800000u; b <= 0x3f800000u; b++) {
        float x = bn__u2f(b);
        double ref = 64.0 * log2((double)x), got = bn__log2x64_f(x), d = fabs(got - ref);
        double u = d / ulp_of(ref);
        if (u > worst_ulp) {
            worst_ulp = u;
            at = x;
        }
        if (ref != 0.0 && d / fabs(ref) > worst_rel)
            worst_rel = d / fabs(ref);
        worst_abs = fmax(worst_abs, d / 64.0);
        bad_sign += x < 1.0f ? !(got < 0.0f) : !(got == 0.0f);
    }
    printf("fast log2 over every float in [2^-24, 1]: max error %.2f ulp (at %a), relative %.3g, absolute %.3g\n",
           worst_ulp, (double)at, worst_rel, worst_abs);
    CHECK_MSG(worst_ulp <= 3.0, "log2 error %.3f ulp at x = %a", worst_ulp, (double)at);
    CHECK_MSG(bad_sign == 0, "%ld values with log2 x of the wrong sign (or log2 1 != 0)", bad_sign);
}

/* y64 in [-8064, 0] (2^(y64/64) down to 2^-126; the Lazanyi form clamps
 * there): every float with |y64| >= 2^-10, every 256th below. Bound 2e-7
 * relative: the table entry's rounding (2^-24), the final addition (2^-24),
 * s (f q) when it is subnormal at the bottom of the range (2^-24 at most) and
 * the minimax error of the float coefficients (6.7e-9): 1.86e-7. */
static void check_fast_exp2(void)
{
    double worst = 0.0;
    float at = 0.0f;
    for (uint32_t b = 0x80000000u; b <= 0xc5fc0000u; b += b < 0xba800000u ? 256u : 1u) {
        float y = bn__u2f(b);
        double ref = exp2((double)y / 64.0), got = bn__exp2x64_f(y), rel = fabs(got - ref) / ref;
        if (rel > worst) {
            worst = rel;
            at = y;
        }
    }
    printf("fast exp2 over y64 in [-8064, 0]: max relative error %.3g (at y64 = %a)\n", worst, (double)at);
    CHECK_MSG(worst <= 2e-7, "exp2 relative error %.3g at y64 = %a", worst, (double)at);
    /* integers are exact table entries; below the range, the clamp */
    CHECK(bn__exp2x64_f(0.0f) == 1.0f);
    CHECK(bn__exp2x64_f(-64.0f) == 0.5f);
    CHECK(bn__exp2x64_f(-8064.0f) == 0x1p-126f);
    CHECK(bn__exp2x64_f(-1e30f) == 0x1p-126f && bn__exp2x64_f(-INFINITY) == 0x1p-126f);
    CHECK(bn__exp2x64_f(NAN) == 0x1p-126f);
}

/* mu (1 - mu)^alpha as the Lazanyi float form computes it, against double,
 * alpha from 0.05 to 20. Bound 5e-7, from the use: Lazanyi's float-vs-double
 * bound is 1e-5 (tests/stress/stress_fresnel.c) with |a| up to 5 there and up to 10
 * in the GPU parity grid, whose absolute floor is 2e-6 (tests/
 * test_parity_gpu.c); 5e-7 keeps a times this error within those. The
 * expected size: the log2 error (3 ulp of 64 log2 x) times alpha ln 2 / 64,
 * plus the exp2 error (2e-7), times mu (1 - mu)^alpha <= 1. */
static void check_fast_pow(void)
{
    double worst = 0.0, wa = 0.0, wm = 0.0;
    for (int ia = 0; ia <= 60; ia++) {
        float alpha = (float)(0.05 * pow(400.0, ia / 60.0));
        for (int i = 0; i <= 100000; i++) {
            float mu = (float)i / 100000.0f, x = 1.0f - mu;
            if (!(x > 0.0f))
                continue;
            double ref = (double)mu * pow((double)x, (double)alpha);
            double got = (double)mu * (double)bn__exp2x64_f(alpha * bn__log2x64_f(x));
            if (fabs(got - ref) > worst) {
                worst = fabs(got - ref);
                wa = alpha;
                wm = mu;
            }
        }
    }
    printf("fast pow: max |mu (1-mu)^alpha error| %.3g (alpha %.4g, mu %.6g)\n", worst, wa, wm);
    CHECK_MSG(worst <= 5e-7, "mu (1-mu)^alpha error %.3g at alpha %g mu %g", worst, wa, wm);
}

/* The RGB form is the per-channel form, bit for bit, also for hazardous
 * parameters and mu. */
static void check_lazanyi_rgb(void)
{
    static const float f0s[] = {0.0f, 0.04f, 0.55f, 0.98f, 1.0376f, -0.1f, 2.0f, NAN, INFINITY};
    static const float as[] = {0.0f, 0.3f, -0.8f, 3.9f, 1e-40f, 1e30f, NAN, INFINITY, -INFINITY};
    static const float alphas[] = {0.0f, 0.05f, 1.0f, 5.84f, 6.48f, 20.0f, 1e-40f, -1.0f, NAN, INFINITY};
    static const float mus[] = {0.0f, 1e-45f, 1e-8f, 1.0f / 7.0f, 0.5f, 0.9f, 0.99999994f, 1.0f, -0.5f, 1.5f, NAN};
    long diff = 0, checks = 0;
    const int nf = (int)(sizeof f0s / sizeof f0s[0]), na = (int)(sizeof as / sizeof as[0]);
    const int nl = (int)(sizeof alphas / sizeof alphas[0]), nm = (int)(sizeof mus / sizeof mus[0]);
    for (int i = 0; i < nf * na * nl; i++) {
        /* channel c takes the combination i shifted by c, so the three differ */
        float f0[3], a[3], al[3], F[3];
        for (int c = 0; c < 3; c++) {
            int j = (i + 37 * c) % (nf * na * nl);
            f0[c] = f0s[j % nf];
            a[c] = as[(j / nf) % na];
            al[c] = alphas[j / (nf * na)];
        }
        for (int m = 0; m < nm; m++) {
            bn_fresnel_lazanyi_rgb_f(f0, a, al, mus[m], F);
            for (int c = 0; c < 3; c++) {
                float one = bn_fresnel_lazanyi_f(f0[c], a[c], al[c], mus[m]);
                checks++;
                if (memcmp(&one, &F[c], sizeof one) != 0 && diff++ < 5)
                    fprintf(stderr, "lazanyi rgb: f0 %g a %g alpha %g mu %g: rgb %a, per channel %a\n", (double)f0[c],
                            (double)a[c], (double)al[c], (double)mus[m], (double)F[c], (double)one);
            }
        }
    }
    CHECK_MSG(diff == 0, "%ld of %ld RGB-form values differ from the per-channel form", diff, checks);
    /* chromium's fit on a grid of mu: the float form against the double
     * reference. Bound: the float rounding of the O(1) terms of Schlick's
     * part (4 ulp of 1, 2.4e-7) plus |a| times check_fast_pow's bound. */
    float f0c[3] = {0.5496f, 0.556f, 0.5542f}, ac[3] = {3.902f, 3.717f, 2.466f}, alc[3] = {6.481f, 6.372f, 5.837f};
    double worst = 0.0;
    for (int i = 0; i <= 1000; i++) {
        float mu = (float)i / 1000.0f, F[3];
        bn_fresnel_lazanyi_rgb_f(f0c, ac, alc, mu, F);
        for (int c = 0; c < 3; c++)
            worst = fmax(worst, fabs(F[c] - bn_fresnel_lazanyi_d(f0c[c], ac[c], alc[c], mu)));
    }
    printf("lazanyi float (RGB form) vs double, chromium's fit: max |diff| %.3g\n", worst);
    CHECK_MSG(worst <= 2.4e-7 + 3.902 * 5e-7, "lazanyi float vs double %.3g", worst);
}

int main(void)
{
    check_fast_log2();
    check_fast_exp2();
    check_fast_pow();
    check_lazanyi_rgb();
    check_exact_forms_agree();
    check_limits();
    check_gulbrandsen();
    check_methods_anchors();
    return bn_test_report("unit_fresnel");
}
