/* bn_fresnel.h: Fresnel reflectance of metals (Thesis I), every model in C.
 *
 * mu = cos(theta) of the angle between the incident direction and the normal
 * (the half vector in microfacet use). n + i k is the complex refractive index
 * of the metal relative to the outside medium.
 *
 * Exact (the truth):
 *   bn_fresnel_conductor_*     real-arithmetic form (docs/methods.md §1.1;
 *                              Lagarde's "Memo on Fresnel equations"), with a
 *                              cancellation-free branch for k >> n
 *   bn_fresnel_conductor_complex_d   complex form (pbrt-v4 FrComplex); the two
 *                              agree within 1e-12 (tests/unit/unit_fresnel.c checks it)
 * Approximations, each fitted from the spectral truth (bn_fresnel_fit.h):
 *   schlick   F0 + (1-F0)(1-mu)^5                               (Schlick 1994)
 *   lazanyi   F0 + (1-F0)(1-mu)^5 - a mu (1-mu)^alpha           (Lazanyi & Szirmay-Kalos 2005)
 *             (float: bn_fastmath.h's log2/exp2, and an RGB form that
 *             shares log2(1 - mu) across the channels)
 *   f82tint   OpenPBR's F82-tint: lazanyi with alpha = 6 and
 *             a = F_S(1/7)(1 - tint) / ((1/7)(6/7)^6), clamped to [0, 1]  (Hoffman 2019)
 *   rational  the project's fitted rational form (bn_fresnel_rational_*)
 *   lut       F(mu) tabulated at nodes uniform in sqrt(mu) (bn_fresnel_lut_*)
 *
 * Input and output ranges (every function):
 *   - mu is clamped to [0, 1]; NaN becomes 0 (grazing, F = 1).
 *   - the exact forms sanitize n, k: NaN n -> 1, NaN k -> 0, n clamped to
 *     [1e-6, 1e8], k to [0, 1e8]; they return a value in [0, 1].
 *   - the approximations clamp their result to [0, max(1, F0)]. F0 itself may
 *     exceed 1 when it was fitted to a spectral truth that leaves the sRGB
 *     gamut (gold's red channel, about 1.04); with F0 <= 1 (every F0 computed
 *     from n, k) the result is in [0, 1]. f82tint clamps to [0, 1] as OpenPBR does.
 */
#ifndef BN_FRESNEL_H
#define BN_FRESNEL_H

#include <math.h>

#include "bn/bn_fastmath.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- exact conductor Fresnel (double: out of line) ---- */
double bn_fresnel_conductor_d(double n, double k, double mu);
double bn_fresnel_conductor_complex_d(double n, double k, double mu);

/* Normal-incidence reflectance F0 = ((n-1)^2 + k^2) / ((n+1)^2 + k^2). */
double bn_fresnel_f0_d(double n, double k);

/* ---- approximations (double) ---- */
double bn_fresnel_schlick_d(double f0, double mu);
double bn_fresnel_lazanyi_d(double f0, double a, double alpha, double mu);
double bn_fresnel_f82tint_d(double f0, double tint, double mu);

/* Rational form (the project's own model): with A1 = 1 + t mu^2, A2 = t + mu^2,
 * n = (1 + t)(1 - f0) / (2 (1 + f0)), B = 2 n mu:
 *   F = (A1 A2 - B^2) / ((A1 + B)(A2 + B)) - a mu (1 - mu)^BN_RATIONAL_DIP_EXP
 * F(0) = 1, F(1) = f0. The dip exponent 3 gives the smallest worst-case error
 * over the 16 measured metals (tests/bench/fresnel_dip_sweep builds every
 * choice 1..6 and prints each one's error; `make bench` runs it). Chosen by
 * measurement: docs/fresnel.md, the fresnel-dip block. */
#ifndef BN_RATIONAL_DIP_EXP
#define BN_RATIONAL_DIP_EXP 3
#endif
#if BN_RATIONAL_DIP_EXP == 1
#define BN_RATIONAL_DIP_POW(x, x2) ((void)(x2), (x))
#elif BN_RATIONAL_DIP_EXP == 2
#define BN_RATIONAL_DIP_POW(x, x2) (x2)
#elif BN_RATIONAL_DIP_EXP == 3
#define BN_RATIONAL_DIP_POW(x, x2) ((x2) * (x))
#elif BN_RATIONAL_DIP_EXP == 4
#define BN_RATIONAL_DIP_POW(x, x2) ((x2) * (x2))
#elif BN_RATIONAL_DIP_EXP == 5
#define BN_RATIONAL_DIP_POW(x, x2) ((x2) * (x2) * (x))
#else
#define BN_RATIONAL_DIP_POW(x, x2) ((x2) * (x2) * (x2))
#endif
double bn_fresnel_rational_d(double f0, double t, double a, double mu);

/* Lookup table: lut[i] = F(mu_i), mu_i = (i / (size - 1))^2, interpolated
 * linearly in sqrt(mu). No output clamp: the table holds the truth. */
double bn_fresnel_lut_d(const double *lut, int size, double mu);

/* Gulbrandsen 2014, "Artist Friendly Metallic Fresnel", JCGT 3(4):
 * reflectivity r (= F0) and edge tint g in [0, 1] <-> n, k.
 *   n(r, g) = g (1-r)/(1+r) + (1-g) (1+sqrt r)/(1-sqrt r)
 *   k(r, n) = sqrt( (r (n+1)^2 - (n-1)^2) / (1-r) )
 * r is clamped to [0, 1 - 1e-6] (a reflectivity of 1 needs k = infinity). */
void bn_gulbrandsen_to_nk(double r, double g, double *n, double *k);
/* The inverse: r = F0(n, k), g from n (clamped to [0, 1]). */
void bn_gulbrandsen_from_nk(double n, double k, double *r, double *g);

/* ---- float forms: static inline, the C twins of shaders/common_fresnel.glsl ----
 * Clamps are comparisons (glibc does not inline fminf/fmaxf): "x > lo ? x : lo"
 * also maps NaN to lo. */
static inline float bn__clamp_mu_f(float mu)
{
    mu = mu > 0.0f ? mu : 0.0f;
    return mu < 1.0f ? mu : 1.0f;
}
static inline float bn__clamp_out_f(float F, float f0)
{
    float hi = f0 > 1.0f ? f0 : 1.0f;
    F = F > 0.0f ? F : 0.0f;
    return F < hi ? F : hi;
}
static inline float bn__sane_n_f(float n)
{
    n = n > 1e-6f ? n : (n != n ? 1.0f : 1e-6f);
    return n < 1e8f ? n : 1e8f;
}
static inline float bn__sane_k_f(float k)
{
    k = k > 0.0f ? k : 0.0f;
    return k < 1e8f ? k : 1e8f;
}

/* Real-arithmetic exact form (shared by the float and double versions). With
 * s^2 = 1 - mu^2:
 *   t0 = n^2 - k^2 - s^2,  A = sqrt(t0^2 + 4 n^2 k^2),  a = sqrt((A + t0)/2)
 *   Rs = (A + mu^2 - 2 a mu) / (A + mu^2 + 2 a mu)
 *   Rp = Rs (mu^2 A + s^4 - 2 a mu s^2) / (mu^2 A + s^4 + 2 a mu s^2)
 *   F  = (Rs + Rp) / 2
 * When t0 < 0 (k >> n, every real metal), A + t0 cancels; since
 * (A + t0)(A - t0) = 4 n^2 k^2, a = sqrt(2) n k / sqrt(A - t0) instead. */
#define BN__CONDUCTOR_BODY(S, SQRT)                                                      \
    S mu2 = mu * mu, s2 = (S)1 - mu2;                                                    \
    S t0 = n * n - k * k - s2;                                                           \
    S A = SQRT(t0 * t0 + (S)4 * n * n * k * k);                                          \
    S a = t0 >= (S)0 ? SQRT((A + t0) * (S)0.5) : (n * k * (S)1.41421356237309504880) / SQRT(A - t0); \
    S rs_num = A + mu2 - (S)2 * a * mu, rs_den = A + mu2 + (S)2 * a * mu;                \
    if (!(rs_den > (S)0))                                                                \
        return (S)1; /* n = 1, k = 0 at grazing: the limit is total reflection */        \
    S Rs = rs_num / rs_den;                                                              \
    S p_num = mu2 * A + s2 * s2 - (S)2 * a * mu * s2;                                    \
    S p_den = mu2 * A + s2 * s2 + (S)2 * a * mu * s2;                                    \
    S Rp = p_den > (S)0 ? Rs * (p_num / p_den) : Rs;                                     \
    S F = (Rs + Rp) * (S)0.5;                                                            \
    F = F > (S)0 ? F : (S)0;                                                             \
    return F < (S)1 ? F : (S)1;

static inline float bn_fresnel_conductor_f(float n, float k, float mu)
{
    n = bn__sane_n_f(n);
    k = bn__sane_k_f(k);
    mu = bn__clamp_mu_f(mu);
    BN__CONDUCTOR_BODY(float, sqrtf)
}

static inline float bn_fresnel_f0_f(float n, float k)
{
    n = bn__sane_n_f(n);
    k = bn__sane_k_f(k);
    float k2 = k * k;
    return ((n - 1.0f) * (n - 1.0f) + k2) / ((n + 1.0f) * (n + 1.0f) + k2);
}

static inline float bn_fresnel_schlick_f(float f0, float mu)
{
    float x = 1.0f - bn__clamp_mu_f(mu), x2 = x * x;
    return bn__clamp_out_f(f0 + (1.0f - f0) * (x2 * x2 * x), f0);
}

/* Lazanyi, float: (1 - mu)^alpha = exp2(alpha log2(1 - mu)) with the table-driven
 * log2/exp2 of bn_fastmath.h (no libm call; the double form keeps pow as the
 * reference). One channel given what depends on mu alone: x5 = (1 - mu)^5,
 * mz = mu except 0 at mu = 1 (there 0^alpha = 0 and log2 0 is not computed)
 * and l64 = 64 log2(1 - mu). The guard is a select without short-circuit
 * evaluation: the correction is 0 unless alpha > 0 and a is finite. */
static inline float bn__lazanyi_chan_f(float f0, float a, float alpha, float x5, float mz, float l64)
{
    float pw = bn__exp2x64_f(alpha * l64);
    float corr = ((alpha > 0.0f) & (a - a == 0.0f)) ? a * mz * pw : 0.0f;
    return bn__clamp_out_f(f0 + (1.0f - f0) * x5 - corr, f0);
}

static inline float bn_fresnel_lazanyi_f(float f0, float a, float alpha, float mu)
{
    mu = bn__clamp_mu_f(mu);
    float x = 1.0f - mu, x2 = x * x;
    return bn__lazanyi_chan_f(f0, a, alpha, x2 * x2 * x, x > 0.0f ? mu : 0.0f, bn__log2x64_f(x));
}

/* All three channels at one mu: log2(1 - mu) is computed once and each channel
 * pays one exp2. F[c] is bit-identical to bn_fresnel_lazanyi_f(f0[c], a[c],
 * alpha[c], mu) (tests/unit/unit_fresnel.c, tests/stress/stress_fresnel.c). */
static inline void bn_fresnel_lazanyi_rgb_f(const float f0[3], const float a[3], const float alpha[3], float mu,
                                            float F[3])
{
    mu = bn__clamp_mu_f(mu);
    float x = 1.0f - mu, x2 = x * x, x5 = x2 * x2 * x, mz = x > 0.0f ? mu : 0.0f;
    float l64 = bn__log2x64_f(x);
    for (int c = 0; c < 3; c++)
        F[c] = bn__lazanyi_chan_f(f0[c], a[c], alpha[c], x5, mz, l64);
}

/* 1 / (mu_bar (1 - mu_bar)^6) = 7^7 / 6^6 for mu_bar = 1/7. */
#define BN_F82_INV_G 17.651384602194787

static inline float bn_fresnel_f82tint_f(float f0, float tint, float mu)
{
    mu = bn__clamp_mu_f(mu);
    const float xb5 = 0.46266436f; /* (6/7)^5 */
    float s_bar = f0 + (1.0f - f0) * xb5;
    float b = s_bar * (1.0f - tint) * (float)BN_F82_INV_G;
    float x = 1.0f - mu, x2 = x * x, x5 = x2 * x2 * x;
    return bn__clamp_out_f(f0 + (1.0f - f0) * x5 - b * mu * x5 * x, 1.0f);
}

static inline float bn_fresnel_rational_f(float f0, float t, float a, float mu)
{
    mu = bn__clamp_mu_f(mu);
    t = t > 0.0f ? t : 0.0f;
    a = a == a ? a : 0.0f;
    float n = (1.0f + t) * (1.0f - f0) / (2.0f * (1.0f + f0));
    float m2 = mu * mu, a1 = 1.0f + t * m2, a2 = t + m2, b = 2.0f * n * mu;
    float den = (a1 + b) * (a2 + b);
    if (!(den > 0.0f))
        return bn__clamp_out_f(1.0f, f0);
    float x = 1.0f - mu, x2 = x * x;
    return bn__clamp_out_f((a1 * a2 - b * b) / den - a * mu * BN_RATIONAL_DIP_POW(x, x2), f0);
}

static inline float bn_fresnel_lut_f(const float *lut, int size, float mu)
{
    if (size < 2)
        return size == 1 ? lut[0] : 1.0f;
    float u = sqrtf(bn__clamp_mu_f(mu)) * (float)(size - 1);
    int i = (int)u;
    i = i < size - 2 ? i : size - 2;
    float t = u - (float)i;
    return lut[i] + (lut[i + 1] - lut[i]) * t;
}

#ifdef __cplusplus
}
#endif
#endif
