/* test_parity_gpu.c: CPU <-> GPU parity of the common_*.glsl twins (docs/conventions.md
 * §1). For each function, shaders/test_parity.frag evaluates the GLSL
 * twin on a grid of input tuples (one per pixel, read with texelFetch from
 * RGBA32F textures, so both sides see the same float bits) into an RGBA32F
 * target; the C twin evaluates the same tuples; the results must agree
 * within the function's tolerance:
 *
 *   |gpu - c| <= max(rel |c|, abs_floor)
 *
 * rel is the project's default 1e-4. abs_floor is for results near zero that
 * are differences of O(1) terms (F0 + (1 - F0) x^5 - corr, s = (sc/ma + 1)/2,
 * ...): their rounding error is a few ulp of the O(1) terms, not of the
 * result; each case states its floor and why.
 *
 * Input classes:
 *   - finite normal values, including adversarial ones (mu 0, 1, one ulp
 *     beyond, slightly outside [0, 1], far outside, extreme n and k): must
 *     agree;
 *   - denormals: GLSL allows flushing them to zero (GLSL 4.50, 4.1.4), so the
 *     GPU must agree with the C twin on the tuple as given or on the tuple
 *     with its denormals flushed to zero;
 *   - NaN and infinities: GLSL leaves their behaviour undefined (4.7.1). They
 *     are evaluated and reported (how many agree with C), never failed;
 *   - ill-conditioned corners of three GGX formulas, where the float formula
 *     itself carries rounding noise far above 1e-4 (the C float misses the
 *     double reference by as much): a stated first-order rounding bound is
 *     added to the tolerance, and the points are counted ("conditioned");
 *   - inputs where the C twin is double (cube texel addressing) and the
 *     direction lies within float rounding of a texel edge or face tie, and
 *     rational's t = 0 with denormal intermediates: skipped and counted.
 * Each case also reports both sides' worst error against the double
 * reference where core has one, for scale.
 *
 * With --glfw: the same on a hidden GLFW window (tests/lib/xvfb_run.sh provides
 * a display), for one case.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_cubemap.h"
#include "bn/bn_fresnel.h"
#include "gpu_test.h"

/* bn_brdf.h (the GGX core) is being written in parallel with this test; its
 * twins (shaders/common_brdf.glsl) are tested whenever it is present. Drop
 * the guard once it is committed. */
#if defined(__has_include)
#if __has_include("bn/bn_brdf.h")
#include "bn/bn_brdf.h"
#define HAVE_BRDF 1
#endif
#endif
#ifndef HAVE_BRDF
#define HAVE_BRDF 0
#endif

#define STR2(x) #x
#define STR(x) STR2(x)

enum { NIN = 8, NOUT = 4 };

typedef struct grid {
    int w, h;
    float *in; /* w * h * NIN: pixel (x, y) at ((y * w) + x) * NIN */
} grid;

static int is_subnormal(float x) { return fpclassify(x) == FP_SUBNORMAL; }

static float *at(grid *g, int x, int y) { return g->in + ((size_t)y * (size_t)g->w + (size_t)x) * NIN; }

static void grid_init(grid *g, int w, int h)
{
    g->w = w;
    g->h = h;
    g->in = calloc((size_t)w * (size_t)h * NIN, sizeof(float));
}

/* ---- the input axes ---- */

/* mu: uniform, sqrt-spaced, and adversarial values; finite only. */
static int mu_axis(float *v)
{
    static const float special[] = {
        0.0f, -0.0f, 1.4e-45f, 1e-40f, -1e-40f, 1.17549435e-38f, 1e-30f, 1e-12f, 1e-7f, 1e-4f, 1e-3f, 0.01f,
        1.0f / 7.0f, 0.5f, 0.9f, 0.99f, 0.999f, 0.9999f, 0.99999f, 0.99999994f, 1.0f, 1.00000012f, 1.0001f, 1.01f,
        2.0f, 1e30f, FLT_MAX, -1e-7f, -0.01f, -0.5f, -1.0f, -1e30f, -FLT_MAX,
    };
    int n = 0;
    for (size_t i = 0; i < sizeof special / sizeof special[0]; i++)
        v[n++] = special[i];
    for (int i = 0; i < 64; i++)
        v[n++] = (float)i / 63.0f;
    for (int i = 1; i < 32; i++)
        v[n++] = ((float)i / 32.0f) * ((float)i / 32.0f);
    return n;
}

#if HAVE_BRDF
/* Cosines for the GGX functions: the mu axis without |x| > 2 (they do not
 * clamp, and far outside [-1, 1] their intermediates overflow). */
static int cos_axis(float *v)
{
    float all[256];
    int n = mu_axis(all), m = 0;
    for (int i = 0; i < n; i++)
        if (fabsf(all[i]) <= 2.0f)
            v[m++] = all[i];
    return m;
}
#endif

/* Non-finite values, appended as extra columns or rows (reported only). */
static const float nonfinite[] = {NAN, -NAN, INFINITY, -INFINITY};
enum { NNONFINITE = 4 };

/* Effective n, k of real metals at one wavelength band (data/metals/
 * f0_reference.csv), and extreme, clamped and adversarial pairs. */
static const float nk_pairs[][2] = {
    {0.0627f, 3.628f}, {0.382f, 3.801f}, {0.352f, 2.081f}, {1.859f, 1.496f}, {1.057f, 2.631f}, {0.588f, 5.196f},
    {4.086f, 0.973f},  {4.363f, 0.0f},   {2.942f, 3.149f}, {0.0412f, 1.564f}, {1.0f, 0.0f},     {1.0001f, 0.0f},
    {1.5f, 0.0f},      {0.01f, 0.0f},    {0.2f, 3.0f},     {3.0f, 4.0f},     {0.05f, 10.0f},   {1e-7f, 0.0f},
    {1e-6f, 1e-6f},    {1e8f, 0.0f},     {1e9f, 1e9f},     {1e4f, 1e4f},     {0.5f, 1e-30f},   {-1.0f, 2.0f},
    {2.0f, -1.0f},     {1e-3f, 1e3f},    {1e3f, 1e-3f},    {1e8f, 1e8f},     {1.4e-45f, 1.0f}, {1.0f, 1e-40f},
    {0.999f, 1e-4f},   {1.0f, 1e-3f},
};
enum { NNK = sizeof nk_pairs / sizeof nk_pairs[0] };

/* f0 values: dielectric to metal, gold's out-of-gamut red, outside [0, 1]. */
static const float f0_values[] = {0.0f, 0.02f, 0.04f, 0.5f, 0.9f, 0.9778f, 1.0f, 1.0376f, 1.2f, -0.1f, 1e-40f, 3.0f};
enum { NF0 = sizeof f0_values / sizeof f0_values[0] };

#if HAVE_BRDF
static const float alpha_values[] = {0.002f, 0.0025f, 0.005f, 0.01f, 0.02f, 0.05f, 0.1f,
                                     0.2f,   0.3f,    0.5f,   0.7f,  0.9f,  1.0f,  1.5f};
enum { NALPHA = sizeof alpha_values / sizeof alpha_values[0] };
#endif

/* A grid of the mu axis (x) times `rows` parameter tuples (y); column x
 * writes mu into slot mu_slot. Non-finite mu columns are appended. */
static int (*axis_fn)(float *v) = mu_axis;
static void grid_mu_rows(grid *g, int rows, int mu_slot, void (*row)(float *in, int y))
{
    float mu[256];
    int n = axis_fn(mu);
    grid_init(g, n + NNONFINITE, rows);
    for (int y = 0; y < rows; y++)
        for (int x = 0; x < g->w; x++) {
            float *in = at(g, x, y);
            row(in, y);
            in[mu_slot] = x < n ? mu[x] : nonfinite[x - n];
        }
}

/* ---- the cases: generators, C twins, double references ---- */

/* fresnel_conductor(n, k, mu): rows = n, k pairs (and NaN/Inf n or k) */
static void row_nk(float *in, int y)
{
    if (y < NNK) {
        in[0] = nk_pairs[y][0];
        in[1] = nk_pairs[y][1];
    } else { /* non-finite n, then k */
        int i = y - NNK;
        in[0] = i < NNONFINITE ? nonfinite[i] : 1.5f;
        in[1] = i < NNONFINITE ? 2.0f : nonfinite[i - NNONFINITE];
    }
}
static void gen_conductor(grid *g, int pass) { (void)pass; grid_mu_rows(g, NNK + 2 * NNONFINITE, 2, row_nk); }
static void c_conductor(const float *in, float *out) { out[0] = bn_fresnel_conductor_f(in[0], in[1], in[2]); }
static void d_conductor(const float *in, double *out) { out[0] = bn_fresnel_conductor_d(in[0], in[1], in[2]); }

/* fresnel_f0(n, k): n over x (log-spaced + the pairs' n), k over y */
static void gen_f0(grid *g, int pass)
{
    (void)pass;
    grid_init(g, 64 + NNK, NNK + 16);
    for (int y = 0; y < g->h; y++)
        for (int x = 0; x < g->w; x++) {
            float *in = at(g, x, y);
            in[0] = x < 64 ? powf(10.0f, -7.0f + 16.0f * (float)x / 63.0f) : nk_pairs[x - 64][0];
            in[1] = y < NNK ? nk_pairs[y][1] : (y < NNK + 12 ? powf(10.0f, -8.0f + 17.0f * (float)(y - NNK) / 11.0f)
                                                              : nonfinite[y - NNK - 12]);
        }
}
static void c_f0(const float *in, float *out) { out[0] = bn_fresnel_f0_f(in[0], in[1]); }
static void d_f0(const float *in, double *out) { out[0] = bn_fresnel_f0_d(in[0], in[1]); }

/* fresnel_schlick(f0, mu) */
static void row_f0(float *in, int y) { in[0] = y < NF0 ? f0_values[y] : nonfinite[y - NF0]; }
static void gen_schlick(grid *g, int pass) { (void)pass; grid_mu_rows(g, NF0 + NNONFINITE, 1, row_f0); }
static void c_schlick(const float *in, float *out) { out[0] = bn_fresnel_schlick_f(in[0], in[1]); }
static void d_schlick(const float *in, double *out) { out[0] = bn_fresnel_schlick_d(in[0], in[1]); }

/* fresnel_lazanyi(f0, a, alpha, mu): f0 x a x alpha rows */
static const float laz_a[] = {0.0f, 0.1f, 1.0f, -0.5f, 10.0f, 1e-40f};
static const float laz_alpha[] = {0.0f, 0.5f, 1.0f, 6.0f, 20.0f, -1.0f, 1e-3f};
enum { NLAZ_A = sizeof laz_a / sizeof laz_a[0], NLAZ_ALPHA = sizeof laz_alpha / sizeof laz_alpha[0] };
static void row_lazanyi(float *in, int y)
{
    static const float f0s[] = {0.04f, 0.5f, 0.9778f, 1.0376f};
    int nfin = 4 * NLAZ_A * NLAZ_ALPHA;
    if (y < nfin) {
        in[0] = f0s[y % 4];
        in[1] = laz_a[(y / 4) % NLAZ_A];
        in[2] = laz_alpha[y / (4 * NLAZ_A)];
    } else { /* non-finite a, then alpha */
        int i = y - nfin;
        in[0] = 0.5f;
        in[1] = i < NNONFINITE ? nonfinite[i] : 0.3f;
        in[2] = i < NNONFINITE ? 5.0f : nonfinite[i - NNONFINITE];
    }
}
static void gen_lazanyi(grid *g, int pass)
{
    (void)pass;
    grid_mu_rows(g, 4 * NLAZ_A * NLAZ_ALPHA + 2 * NNONFINITE, 3, row_lazanyi);
}
static void c_lazanyi(const float *in, float *out) { out[0] = bn_fresnel_lazanyi_f(in[0], in[1], in[2], in[3]); }
static void d_lazanyi(const float *in, double *out) { out[0] = bn_fresnel_lazanyi_d(in[0], in[1], in[2], in[3]); }

/* fresnel_f82tint(f0, tint, mu) */
static void row_f82(float *in, int y)
{
    static const float tints[] = {0.0f, 0.5f, 0.9f, 1.0f, 1.5f, -0.5f};
    in[0] = f0_values[y % NF0];
    in[1] = y < 6 * NF0 ? tints[y / NF0] : nonfinite[y % NNONFINITE];
}
static void gen_f82(grid *g, int pass) { (void)pass; grid_mu_rows(g, 7 * NF0, 2, row_f82); }
static void c_f82(const float *in, float *out) { out[0] = bn_fresnel_f82tint_f(in[0], in[1], in[2]); }
static void d_f82(const float *in, double *out) { out[0] = bn_fresnel_f82tint_d(in[0], in[1], in[2]); }

/* fresnel_rational(f0, t, a, mu) */
static const float rat_t[] = {0.0f, 1e-6f, 0.05f, 0.5f, 1.0f, 10.0f, 1e4f, -1.0f};
static const float rat_a[] = {0.0f, 0.05f, -0.05f, 1.0f};
static const float rat_f0[] = {0.0f, 0.04f, 0.5f, 0.95f, 1.0f, 1.0376f, -0.5f};
enum { NRT = sizeof rat_t / sizeof rat_t[0], NRA = sizeof rat_a / sizeof rat_a[0], NRF = sizeof rat_f0 / sizeof rat_f0[0] };
static void row_rational(float *in, int y)
{
    int nfin = NRT * NRA * NRF;
    if (y < nfin) {
        in[0] = rat_f0[y % NRF];
        in[1] = rat_t[(y / NRF) % NRT];
        in[2] = rat_a[y / (NRF * NRT)];
    } else {
        int i = y - nfin;
        in[0] = 0.5f;
        in[1] = i < NNONFINITE ? nonfinite[i] : 2.0f;
        in[2] = i < NNONFINITE ? 0.05f : nonfinite[i - NNONFINITE];
    }
}
static void gen_rational(grid *g, int pass)
{
    (void)pass;
    grid_mu_rows(g, NRT * NRA * NRF + 2 * NNONFINITE, 3, row_rational);
}
static void c_rational(const float *in, float *out) { out[0] = bn_fresnel_rational_f(in[0], in[1], in[2], in[3]); }
static void d_rational(const float *in, double *out) { out[0] = bn_fresnel_rational_d(in[0], in[1], in[2], in[3]); }

/* fresnel_lut(lut, size, mu): one pass per table size; channel r = a metal's
 * conductor Fresnel at the nodes, g = a non-monotonic table in [0, 1.04],
 * b = a step. */
static const int lut_sizes[] = {1, 2, 3, 17, 64, 256};
enum { NLUT = sizeof lut_sizes / sizeof lut_sizes[0] };
static float lut_table[3][256];
static int lut_size;
static void lut_fill(int size)
{
    lut_size = size;
    for (int i = 0; i < size; i++) {
        double u = size > 1 ? (double)i / (size - 1) : 1.0, mu = u * u;
        lut_table[0][i] = (float)bn_fresnel_conductor_d(0.352, 2.081, mu);
        lut_table[1][i] = (float)(0.52 + 0.52 * sin(i * 2.3));
        lut_table[2][i] = i < size / 2 ? 1.0f : 0.25f;
    }
}
static void row_one(float *in, int y) { (void)in; (void)y; }
static void gen_lut(grid *g, int pass)
{
    lut_fill(lut_sizes[pass]);
    grid_mu_rows(g, 1, 0, row_one);
}
static void c_lut(const float *in, float *out)
{
    for (int c = 0; c < 3; c++)
        out[c] = bn_fresnel_lut_f(lut_table[c], lut_size, in[0]);
}
static void d_lut(const float *in, double *out)
{
    double t[256];
    for (int c = 0; c < 3; c++) {
        for (int i = 0; i < lut_size; i++)
            t[i] = lut_table[c][i];
        out[c] = lut_size >= 2 ? bn_fresnel_lut_d(t, lut_size, in[0]) : (lut_size == 1 ? t[0] : 1.0);
    }
}

#if HAVE_BRDF
/* ggx_alpha(roughness) */
static void gen_alpha(grid *g, int pass)
{
    (void)pass;
    grid_mu_rows(g, 1, 0, row_one);
}
static void c_alpha(const float *in, float *out) { out[0] = bn_ggx_alphaf(in[0]); }
static void d_alpha(const float *in, double *out) { out[0] = bn_ggx_alpha(in[0]); }

/* ggx_d(noh, alpha), ggx_lambda(mu, alpha), ggx_g1(mu, alpha): alpha rows */
static void row_alpha(float *in, int y) { in[1] = alpha_values[y]; }
static void gen_mu_alpha(grid *g, int pass)
{
    (void)pass;
    axis_fn = cos_axis;
    grid_mu_rows(g, NALPHA, 0, row_alpha);
    axis_fn = mu_axis;
}
static void c_d(const float *in, float *out) { out[0] = bn_ggx_df(in[0], in[1]); }
static void d_d(const float *in, double *out) { out[0] = bn_ggx_d(in[0], in[1]); }

/* ggx_d_cs(noh, sin2, alpha): half-vector angles theta (cos, sin^2 rounded
 * from double) in alpha rows: multiples of the row's alpha around the peak,
 * uniform over [0, pi/2], and beyond (n.h <= 0 gives 0). */
static void gen_d_cs(grid *g, int pass)
{
    (void)pass;
    static const double peak[] = {0.0, 1e-3, 0.1, 0.3, 0.577, 1.0, 1.5, 2.0, 4.0, 10.0, 30.0};
    enum { NPEAK = sizeof peak / sizeof peak[0], NUNI = 64, NBEYOND = 3 };
    grid_init(g, NPEAK + NUNI + NBEYOND, NALPHA);
    for (int y = 0; y < NALPHA; y++)
        for (int x = 0; x < g->w; x++) {
            double a = alpha_values[y], th;
            if (x < NPEAK)
                th = peak[x] * a;
            else if (x < NPEAK + NUNI)
                th = (x - NPEAK) * (0.5 * BN_PI / (NUNI - 1));
            else
                th = (0.6 + 0.2 * (x - NPEAK - NUNI)) * BN_PI;
            float *in = at(g, x, y);
            in[0] = (float)cos(th);
            in[1] = (float)(sin(th) * sin(th));
            in[2] = (float)a;
        }
}
static void c_d_cs(const float *in, float *out) { out[0] = bn_ggx_d_csf(in[0], in[1], in[2]); }
static void d_d_cs(const float *in, double *out) { out[0] = bn_ggx_d_cs(in[0], in[1], in[2]); }
static void c_lambda(const float *in, float *out) { out[0] = bn_ggx_lambdaf(in[0], in[1]); }
static void d_lambda(const float *in, double *out) { out[0] = bn_ggx_lambda(in[0], in[1]); }
static void c_g1(const float *in, float *out) { out[0] = bn_ggx_g1f(in[0], in[1]); }
static void d_g1(const float *in, double *out) { out[0] = bn_ggx_g1(in[0], in[1]); }

/* ggx_g2(nov, nol, alpha), ggx_v(nov, nol, alpha): nov over x, (nol, alpha) rows */
static const float nol_values[] = {1e-4f, 0.01f, 0.1f, 0.5f, 0.9f, 1.0f, 0.0f, -0.1f, 1e-40f};
enum { NNOL = sizeof nol_values / sizeof nol_values[0] };
static void row_nol_alpha(float *in, int y)
{
    in[1] = nol_values[y % NNOL];
    in[2] = alpha_values[y / NNOL];
}
static void gen_g2(grid *g, int pass)
{
    (void)pass;
    axis_fn = cos_axis;
    grid_mu_rows(g, NNOL * NALPHA, 0, row_nol_alpha);
    axis_fn = mu_axis;
}
static void c_g2(const float *in, float *out) { out[0] = bn_ggx_g2f(in[0], in[1], in[2]); }
static void d_g2(const float *in, double *out) { out[0] = bn_ggx_g2(in[0], in[1], in[2]); }
static void c_v(const float *in, float *out) { out[0] = bn_ggx_vf(in[0], in[1], in[2]); }
static void d_v(const float *in, double *out) { out[0] = bn_ggx_v(in[0], in[1], in[2]); }

/* ggx_sample_ndf(u1, u2, alpha): u1 over x, (u2, alpha) rows */
static float unit_value(int i, int n)
{
    /* [0, 1) including 0, tiny values and the last float below 1 */
    if (i == 0)
        return 0.0f;
    if (i == 1)
        return 1e-7f;
    if (i == n - 1)
        return 0.99999994f;
    return (float)(i - 1) / (float)(n - 2);
}
static void gen_ndf(grid *g, int pass)
{
    (void)pass;
    grid_init(g, 64, 8 * NALPHA);
    for (int y = 0; y < g->h; y++)
        for (int x = 0; x < g->w; x++) {
            float *in = at(g, x, y);
            in[0] = unit_value(x, 64);
            in[1] = unit_value(y % 8, 8);
            in[2] = alpha_values[y / 8];
        }
}
static void c_ndf(const float *in, float *out)
{
    bn_vec3f h = bn_ggx_sample_ndff(in[0], in[1], in[2]);
    out[0] = h.x, out[1] = h.y, out[2] = h.z;
}
static void d_ndf(const float *in, double *out)
{
    bn_vec3d h = bn_ggx_sample_ndf(in[0], in[1], in[2]);
    out[0] = h.x, out[1] = h.y, out[2] = h.z;
}

/* ggx_sample_vndf(v, alpha, u1, u2): (u1, u2) over x, (v, alpha) rows */
static void gen_vndf(grid *g, int pass)
{
    (void)pass;
    static const float vz[] = {1.0f, 0.99999994f, 0.9999f, 0.9f, 0.5f, 0.1f, 1e-3f, 1e-4f};
    grid_init(g, 16 * 8, 8 * 4);
    for (int y = 0; y < g->h; y++)
        for (int x = 0; x < g->w; x++) {
            float *in = at(g, x, y);
            float z = vz[y % 8], s = sqrtf(fmaxf(0.0f, 1.0f - z * z));
            in[0] = s * cosf(0.7f);
            in[1] = s * sinf(0.7f);
            in[2] = z;
            if (y % 8 == 0)
                in[0] = in[1] = 0.0f; /* exactly the normal: the lensq = 0 branch */
            in[3] = (float[]){0.002f, 0.1f, 0.5f, 1.0f}[y / 8];
            in[4] = unit_value(x % 16, 16);
            in[5] = unit_value(x / 16, 8);
        }
}
static void c_vndf(const float *in, float *out)
{
    bn_vec3f h = bn_ggx_sample_vndff(bn_v3f(in[0], in[1], in[2]), in[3], in[4], in[5]);
    out[0] = h.x, out[1] = h.y, out[2] = h.z;
}
static void d_vndf(const float *in, double *out)
{
    bn_vec3d v = bn_norm3d(bn_v3d(in[0], in[1], in[2]));
    bn_vec3d h = bn_ggx_sample_vndf(v, in[3], in[4], in[5]);
    out[0] = h.x, out[1] = h.y, out[2] = h.z;
}

/* radical_inverse2(i): i = lo + 65536 hi, both halves exact in float */
static void gen_radical(grid *g, int pass)
{
    (void)pass;
    grid_init(g, 256, 64);
    for (int y = 0; y < g->h; y++)
        for (int x = 0; x < g->w; x++) {
            uint32_t i = y < 8 ? (uint32_t)(y * 256 + x) : (uint32_t)(y * 256 + x) * 2654435761u;
            if (y == g->h - 1)
                i = 0xffffffffu - (uint32_t)x;
            float *in = at(g, x, y);
            in[0] = (float)(i & 0xffffu);
            in[1] = (float)(i >> 16);
        }
}
static uint32_t radical_index(const float *in) { return (uint32_t)in[0] | ((uint32_t)in[1] << 16); }
static void c_radical(const float *in, float *out) { out[0] = (float)bn_radical_inverse2(radical_index(in)); }
static void d_radical(const float *in, double *out) { out[0] = bn_radical_inverse2(radical_index(in)); }

#endif /* HAVE_BRDF */

/* Deterministic directions: random on the sphere, random scaled, axes,
 * face edges and corners (ties), zero, signed zeros, denormals. */
static void direction(int k, float *d)
{
    static const float fixed[][3] = {
        {1, 0, 0},  {-1, 0, 0}, {0, 1, 0},  {0, -1, 0}, {0, 0, 1},   {0, 0, -1},  {1, 1, 0},  {1, -1, 0},
        {-1, 1, 0}, {1, 0, 1},  {0, 1, -1}, {1, 1, 1},  {-1, -1, -1}, {1, -1, 1},  {-0.0f, 0, 1}, {0, -0.0f, -1},
        {-0.0f, 1, 0}, {0, 0, 0}, {1e-40f, 0, 0}, {0, 1e-40f, -1e-41f}, {1e-20f, 2e-20f, -3e-20f},
        {1e30f, -1e30f, 5e29f}, {0.5f, 0.49999997f, 0.1f}, {0.3f, 0.3f, -0.3f},
    };
    enum { NFIXED = sizeof fixed / sizeof fixed[0] };
    if (k < NFIXED) {
        d[0] = fixed[k][0], d[1] = fixed[k][1], d[2] = fixed[k][2];
        return;
    }
    bn_test_rng r = {0x9e3779b97f4a7c15ull ^ (unsigned long long)k * 0xbf58476d1ce4e5b9ull};
    double z = 2.0 * bn_test_uniform(&r) - 1.0, phi = 2.0 * BN_PI * bn_test_uniform(&r);
    double s = sqrt(fmax(0.0, 1.0 - z * z)), scale = k % 3 == 0 ? 1.0 : (k % 3 == 1 ? 1e-3 : 1e3);
    d[0] = (float)(s * cos(phi) * scale), d[1] = (float)(s * sin(phi) * scale), d[2] = (float)(z * scale);
}

/* cube_face_st_from_dir(dir) -> (face, s, t) */
static void gen_face_st(grid *g, int pass)
{
    (void)pass;
    grid_init(g, 128, 32);
    for (int y = 0; y < g->h; y++)
        for (int x = 0; x < g->w; x++)
            direction(y * 128 + x, at(g, x, y));
    /* the last row: non-finite components */
    for (int x = 0; x < g->w; x++) {
        float *in = at(g, x, g->h - 1);
        in[x % 3] = nonfinite[x % NNONFINITE];
    }
}
static void c_face_st(const float *in, float *out)
{
    float s, t;
    out[0] = (float)bn_cube_face_st_from_dirf(bn_v3f(in[0], in[1], in[2]), &s, &t);
    out[1] = s, out[2] = t;
}
static void d_face_st(const float *in, double *out)
{
    double s, t;
    out[0] = (double)bn_cube_face_st_from_dir(bn_v3d(in[0], in[1], in[2]), &s, &t);
    out[1] = s, out[2] = t;
}

/* cube_dir_from_face_st(face, s, t): faces -1..6 (out of range: +X default) */
static void gen_dir_st(grid *g, int pass)
{
    (void)pass;
    grid_init(g, 66, 8 * 12);
    for (int y = 0; y < g->h; y++)
        for (int x = 0; x < g->w; x++) {
            float *in = at(g, x, y);
            in[0] = (float)(y % 8 - 1);
            in[1] = x < 64 ? (float)x / 63.0f : (x == 64 ? -0.25f : 1.5f);
            in[2] = (float)(y / 8) / 11.0f;
        }
}
static void c_dir_st(const float *in, float *out)
{
    bn_vec3f d = bn_cube_dir_from_face_stf((bn_cube_face)(int)in[0], in[1], in[2]);
    out[0] = d.x, out[1] = d.y, out[2] = d.z;
}
static void d_dir_st(const float *in, double *out)
{
    bn_vec3d d = bn_cube_dir_from_face_st((bn_cube_face)(int)in[0], in[1], in[2]);
    out[0] = d.x, out[1] = d.y, out[2] = d.z;
}

/* cube_dir_from_texel(face, i, j, n): every texel of sizes 1..16, and a
 * sample of 256 and 8192 (C twin: bn_cube_dir_from_texel, double) */
static void gen_dir_texel(grid *g, int pass)
{
    (void)pass;
    grid_init(g, 256, 64);
    int k = 0;
    for (int y = 0; y < g->h; y++)
        for (int x = 0; x < g->w; x++, k++) {
            float *in = at(g, x, y);
            int n, f, i, j;
            if (k < 6 * (1 + 4 + 16 + 64 + 256)) { /* sizes 1, 2, 4, 8, 16: every texel */
                int r = k, size = 1;
                while (r >= 6 * size * size) {
                    r -= 6 * size * size;
                    size *= 2;
                }
                n = size, f = r / (size * size), j = (r / size) % size, i = r % size;
            } else {
                n = k % 2 ? 256 : 8192;
                f = k % 6;
                i = (int)(((unsigned)k * 2654435761u) % (unsigned)n);
                j = (int)(((unsigned)k * 40503u + 7u) % (unsigned)n);
            }
            in[0] = (float)f, in[1] = (float)i, in[2] = (float)j, in[3] = (float)n;
        }
}
static void d_dir_texel(const float *in, double *out)
{
    bn_vec3d d = bn_cube_dir_from_texel((bn_cube_face)(int)in[0], (int)in[1], (int)in[2], (int)in[3]);
    out[0] = d.x, out[1] = d.y, out[2] = d.z;
}
static void c_dir_texel(const float *in, float *out)
{
    double d[3];
    d_dir_texel(in, d);
    out[0] = (float)d[0], out[1] = (float)d[1], out[2] = (float)d[2];
}

/* cube_texel_from_dir(dir, n) -> (face, i, j) (C twin: double) */
static void gen_texel_dir(grid *g, int pass)
{
    (void)pass;
    static const int sizes[] = {1, 2, 4, 8, 16, 256, 8192, 3};
    grid_init(g, 128, 32);
    for (int y = 0; y < g->h; y++)
        for (int x = 0; x < g->w; x++) {
            float *in = at(g, x, y);
            int k = y * 128 + x, n = sizes[k % 8];
            if (y < 16) {
                direction(k, in);
            } else { /* texel centres, cast to float */
                bn_vec3d d = bn_cube_dir_from_texel((bn_cube_face)(k % 6), (k / 6) % n, (k / 7) % n, n);
                in[0] = (float)d.x, in[1] = (float)d.y, in[2] = (float)d.z;
            }
            in[3] = (float)n;
        }
}
static void d_texel_dir(const float *in, double *out)
{
    int i, j;
    out[0] = (double)bn_cube_texel_from_dir(bn_v3d(in[0], in[1], in[2]), (int)in[3], &i, &j);
    out[1] = i, out[2] = j;
}
static void c_texel_dir(const float *in, float *out)
{
    double d[3];
    d_texel_dir(in, d);
    out[0] = (float)d[0], out[1] = (float)d[1], out[2] = (float)d[2];
}
/* Float and double addressing may differ within float rounding of a texel
 * edge or of a face tie: those inputs are not compared. */
static int ambiguous_texel_dir(const float *in)
{
    double ax = fabs(in[0]), ay = fabs(in[1]), az = fabs(in[2]), m = fmax(ax, fmax(ay, az));
    double second = ax == m ? fmax(ay, az) : (ay == m ? fmax(ax, az) : fmax(ax, ay));
    if (m - second <= 4e-7 * m) /* a tie of the major axis: an edge or a corner */
        return 1;
    double s, t;
    bn_cube_face_st_from_dir(bn_v3d(in[0], in[1], in[2]), &s, &t);
    double n = in[3], es = s * n - floor(s * n + 0.5), et = t * n - floor(t * n + 0.5);
    return fabs(es) <= 4e-7 * n || fabs(et) <= 4e-7 * n;
}

/* ---- conditioning: where the float formula itself is ill-conditioned ----
 * A few formulas lose most of their float precision in corners of their
 * domain (cancellation of O(1) terms into a tiny result). There the C float
 * twin and the GPU both carry rounding noise far above rel 1e-4 (the C float
 * misses the double reference by as much), and they need not carry the same
 * noise: a compiler may fuse, reassociate or lower (Mesa lowers
 * x (a2 - 1) + 1 as a lerp and gets it exact). Each function below is a
 * first-order bound of that noise, an extra absolute tolerance for output k:
 * U_F = 2^-24 (float unit roundoff) per rounding, TRIG_ERR for GLSL's sin and
 * cos (not bounded by GLSL 4.50; the probe checks this value on the running
 * implementation). The points where the extra term was needed are counted
 * ("conditioned"). */
#define U_F 5.9604644775390625e-08
#define TRIG_ERR 9.5367431640625e-07 /* 2^-20 */

#if HAVE_BRDF
/* D = a2 / (pi f^2), f = noh^2 (a2 - 1) + 1: f's rounding error is about
 * 4 U_F (noh^2 |a2 - 1| + 1), and D's relative error twice f's. Large only
 * near n.h = 1 for small alpha (f -> a2). */
static double cond_d(const float *in, const float *c, int k)
{
    double noh = in[0], a2 = (double)in[1] * in[1], f = noh * noh * (a2 - 1.0) + 1.0;
    if (!(noh > 0.0) || f == 0.0)
        return 0.0;
    return fabs((double)c[k]) * 2.0 * 4.0 * U_F * (noh * noh * fabs(a2 - 1.0) + 1.0) / fabs(f);
}

/* A square root of a difference d of O(1) terms with absolute error e. */
static double sqrt_err(double d, double e) { return fmin(sqrt(e), e / (2.0 * sqrt(fmax(d, 0.0)) + 1e-300)); }

/* NDF sample: c2 = (1 - u1) / den, den = 1 + (a2 - 1) u1, which cancels
 * for small alpha as u1 -> 1 (den -> a2): c2 carries 8 U_F plus
 * c2 4 U_F (1 + |a2 - 1| u1) / den; s = sqrt(1 - c2) and c = sqrt(c2) carry
 * sqrt_err of that (s near 0 for small alpha); x, y add s TRIG_ERR. */
static double cond_ndf(const float *in, const float *c, int k)
{
    (void)c;
    double u1 = in[0], a2 = (double)in[2] * in[2], den = 1.0 + (a2 - 1.0) * u1, c2 = (1.0 - u1) / den;
    double e = 8.0 * U_F + fabs(c2) * 4.0 * U_F * (1.0 + fabs(a2 - 1.0) * u1) / fabs(den);
    double s = sqrt(fmax(0.0, 1.0 - c2));
    return k < 2 ? sqrt_err(1.0 - c2, e) + s * TRIG_ERR : sqrt_err(c2, e);
}

/* VNDF sample: tz = sqrt(1 - t1^2 - t2^2) and sqrt(1 - t1^2) cancel as
 * u1 -> 1 (grazing microfacets), and unstretching divides the error by
 * |m| = |(alpha nh.x, alpha nh.y, nh.z)|, small when alpha and nh.z are. */
static double cond_vndf(const float *in, const float *c, int k)
{
    (void)c;
    (void)k;
    bn_vec3d v = bn_v3d(in[0], in[1], in[2]);
    double alpha = in[3], u1 = in[4], u2 = in[5];
    bn_vec3d vh = bn_norm3d(bn_v3d(alpha * v.x, alpha * v.y, v.z));
    double lensq = vh.x * vh.x + vh.y * vh.y, r = sqrt(u1), phi = 2.0 * BN_PI * u2;
    double t1 = r * cos(phi), t2 = r * sin(phi), sh = 0.5 * (1.0 + vh.z);
    double q = 1.0 - t1 * t1;
    t2 = (1.0 - sh) * sqrt(fmax(q, 0.0)) + sh * t2;
    double tz2 = 1.0 - t1 * t1 - t2 * t2, tz = sqrt(fmax(tz2, 0.0));
    double nz = fmax(t2 * sqrt(lensq) + tz * vh.z, 0.0); /* T1.z = 0, T2.z = sqrt(lensq) */
    double lm = sqrt(alpha * alpha * fmax(1.0 - nz * nz, 0.0) + nz * nz);
    double dt = TRIG_ERR + 4.0 * U_F;
    double dq = sqrt_err(q, 2.0 * dt + 4.0 * U_F), dtz = sqrt_err(tz2, 4.0 * dt + 2.0 * dq + 8.0 * U_F);
    double dnh = 2.0 * dt + dq + dtz + 8.0 * U_F;
    return fmin(2.0, 2.0 * fmax(alpha, 1.0) * dnh / fmax(lm, 1e-30));
}

#endif /* HAVE_BRDF */

/* rational: t = 0 with mu near FLT_MIN makes b = 2 n mu (or mu^2) a denormal
 * intermediate; GLSL may flush it (then den = 0 and F = 1 where C has 0).
 * The limit mu -> 0 of the t = 0 form is 0 while F(0) = 1: a discontinuity
 * that flushing moves. */
static int skip_rational(const float *in)
{
    float f0 = in[0], t = in[1] > 0.0f ? in[1] : 0.0f, mu = in[3] > 0.0f ? (in[3] < 1.0f ? in[3] : 1.0f) : 0.0f;
    float n = (1.0f + t) * (1.0f - f0) / (2.0f * (1.0f + f0));
    float m2 = mu * mu, a2 = t + m2, b = 2.0f * n * mu;
    if (t > 0.0f) /* den >= t > 0 whatever b is: no branch to move */
        return 0;
    return is_subnormal(m2) || is_subnormal(n * mu) || is_subnormal(b) || is_subnormal(a2 + b) ||
           is_subnormal((1.0f + t * m2 + b) * (a2 + b));
}

/* ---- the table ---- */

typedef struct pcase {
    const char *glsl, *c_twin, *define;
    int inputs, outputs, passes;
    unsigned exact; /* bit k: output k is an integer (face, texel index) or exact, compared with == */
    double rel, abs_floor;
    const char *floor_why;
    void (*gen)(grid *g, int pass);
    void (*eval)(const float *in, float *out);
    void (*ref)(const float *in, double *out);
    int (*skip)(const float *in); /* inputs where float and the C twin's double or denormal path may differ */
    double (*cond)(const float *in, const float *c, int k); /* extra tolerance where ill-conditioned */
} pcase;

#define REL 1e-4
static const pcase cases[] = {
    {"fresnel_conductor", "bn_fresnel_conductor_f", "BN_PARITY_FRESNEL_CONDUCTOR", 3, 1, 1, 0, REL, 2e-6,
     "F = (Rs + Rp)/2 of ratios near 1: a few ulp of 1 (1.2e-7) per term", gen_conductor, c_conductor, d_conductor, NULL, NULL},
    {"fresnel_f0", "bn_fresnel_f0_f", "BN_PARITY_FRESNEL_F0", 2, 1, 1, 0, REL, 1e-7,
     "(n-1)^2 for n near 1: the ulp of n^2 terms", gen_f0, c_f0, d_f0, NULL, NULL},
    {"fresnel_schlick", "bn_fresnel_schlick_f", "BN_PARITY_FRESNEL_SCHLICK", 2, 1, 1, 0, REL, 1e-6,
     "F0 + (1-F0) x^5: ulp of the O(1) terms", gen_schlick, c_schlick, d_schlick, NULL, NULL},
    {"fresnel_lazanyi", "bn_fresnel_lazanyi_f", "BN_PARITY_FRESNEL_LAZANYI", 4, 1, 1, 0, REL, 2e-6,
     "Schlick minus a mu x^alpha: ulp of the O(1) terms; pow() as exp2(alpha log2 x)", gen_lazanyi, c_lazanyi,
     d_lazanyi, NULL, NULL},
    {"fresnel_f82tint", "bn_fresnel_f82tint_f", "BN_PARITY_FRESNEL_F82TINT", 3, 1, 1, 0, REL, 2e-6,
     "Schlick minus b mu x^6 with b up to 50: ulp of the O(1..10) terms", gen_f82, c_f82, d_f82, NULL, NULL},
    {"fresnel_rational", "bn_fresnel_rational_f", "BN_PARITY_FRESNEL_RATIONAL", 4, 1, 1, 0, REL, 2e-6,
     "(A1 A2 - B^2)/((A1+B)(A2+B)): a difference of O(1) products", gen_rational, c_rational, d_rational,
     skip_rational, NULL},
    {"fresnel_lut", "bn_fresnel_lut_f (per channel)", "BN_PARITY_FRESNEL_LUT", 1, 3, NLUT, 0, REL, 1e-6,
     "lut[i] + (lut[i+1] - lut[i]) t: ulp of the O(1) entries", gen_lut, c_lut, d_lut, NULL, NULL},
#if HAVE_BRDF
    {"ggx_alpha", "bn_ggx_alphaf", "BN_PARITY_GGX_ALPHA", 1, 1, 1, 0, REL, 0.0, "exact: a clamp and a product",
     gen_alpha, c_alpha, d_alpha, NULL, NULL},
    {"ggx_d", "bn_ggx_df", "BN_PARITY_GGX_D", 2, 1, 1, 0, REL, 1e-6, "D near n.h = 0: a2 / pi, tiny; ulp of 1 in f",
     gen_mu_alpha, c_d, d_d, NULL, cond_d},
    {"ggx_d_cs", "bn_ggx_d_csf", "BN_PARITY_GGX_D_CS", 3, 1, 1, 0, REL, 1e-6,
     "D near n.h = 0: a2 / pi, tiny; no cancellation (a sum of two terms >= 0)", gen_d_cs, c_d_cs, d_d_cs, NULL,
     NULL},
    {"ggx_lambda", "bn_ggx_lambdaf", "BN_PARITY_GGX_LAMBDA", 2, 1, 1, 0, REL, 1e-6,
     "(-1 + sqrt(1 + x))/2 for small x: ulp of 1 under the sqrt", gen_mu_alpha, c_lambda, d_lambda, NULL, NULL},
    {"ggx_g1", "bn_ggx_g1f", "BN_PARITY_GGX_G1", 2, 1, 1, 0, REL, 1e-7, "1/(1 + Lambda): no cancellation",
     gen_mu_alpha, c_g1, d_g1, NULL, NULL},
    {"ggx_g2", "bn_ggx_g2f", "BN_PARITY_GGX_G2", 3, 1, 1, 0, REL, 1e-7, "1/(1 + L + L): no cancellation", gen_g2,
     c_g2, d_g2, NULL, NULL},
    {"ggx_v", "bn_ggx_vf", "BN_PARITY_GGX_V", 3, 1, 1, 0, REL, 1e-7, "0.5/(sum of products): no cancellation",
     gen_g2, c_v, d_v, NULL, NULL},
    {"ggx_sample_ndf", "bn_ggx_sample_ndff", "BN_PARITY_GGX_SAMPLE_NDF", 3, 3, 1, 0, REL, 2e-6,
     "s cos(phi), s sin(phi) near their zeros: the sin/cos absolute error", gen_ndf, c_ndf, d_ndf, NULL, cond_ndf},
    {"ggx_sample_vndf", "bn_ggx_sample_vndff", "BN_PARITY_GGX_SAMPLE_VNDF", 6, 3, 1, 0, REL, 2e-6,
     "components of a unit vector near 0: sin/cos absolute error, ulp of 1", gen_vndf, c_vndf, d_vndf, NULL,
     cond_vndf},
    {"radical_inverse2", "bn_radical_inverse2 (double, rounded)", "BN_PARITY_RADICAL_INVERSE2", 2, 1, 1, 1u, 0.0, 0.0,
     "exact: bit reversal and a power of 2", gen_radical, c_radical, d_radical, NULL, NULL},
#endif
    {"cube_face_st_from_dir", "bn_cube_face_st_from_dirf", "BN_PARITY_CUBE_FACE_ST_FROM_DIR", 3, 3, 1, 1u, REL,
     1e-7, "s = (sc/ma + 1)/2 near 0: ulp of 1", gen_face_st, c_face_st, d_face_st, NULL, NULL},
    {"cube_dir_from_face_st", "bn_cube_dir_from_face_stf", "BN_PARITY_CUBE_DIR_FROM_FACE_ST", 3, 3, 1, 0, REL, 1e-7,
     "2s - 1 near 0: ulp of 1", gen_dir_st, c_dir_st, d_dir_st, NULL, NULL},
    {"cube_dir_from_texel", "bn_cube_dir_from_texel (double)", "BN_PARITY_CUBE_DIR_FROM_TEXEL", 4, 3, 1, 0, REL,
     4e-7, "float texel centre and normalization vs double: a few ulp of 1", gen_dir_texel, c_dir_texel,
     d_dir_texel, NULL, NULL},
    {"cube_texel_from_dir", "bn_cube_texel_from_dir (double)", "BN_PARITY_CUBE_TEXEL_FROM_DIR", 4, 3, 1, 7u, 0.0,
     0.0, "exact (integers); inputs within float rounding of an edge are skipped", gen_texel_dir, c_texel_dir,
     d_texel_dir, ambiguous_texel_dir, NULL},
};
enum { NCASES = sizeof cases / sizeof cases[0] };

/* ---- running and comparing ---- */

typedef struct stats {
    long points, compared, denormal_inputs, denormal_ftz, skipped, nonfinite, nonfinite_agree, failures, conditioned;
    double worst_abs, worst_rel, c_vs_ref, gpu_vs_ref, cond_abs, cond_rel; /* cond_*: the conditioned points */
    float c_ref_in[NIN];
    float worst_in[NIN];
    int worst_out;
    float worst_gpu, worst_c;
} stats;

static int same_bits_or_value(float a, float b)
{
    return (isnan(a) && isnan(b)) || a == b;
}

/* 0: outside; 1: within the tolerance; 2: within only with the conditioning term. */
static int within(const pcase *pc, const float *in, const float *cv, int k, float g)
{
    float c = cv[k];
    if ((pc->exact & (1u << k)) || !isfinite(c))
        return same_bits_or_value(g, c);
    double d = fabs((double)g - (double)c), tol = fmax(pc->rel * fabs((double)c), pc->abs_floor);
    if (d <= tol)
        return 1;
    return pc->cond && d <= tol + pc->cond(in, cv, k) ? 2 : 0;
}

static void print_tuple(const pcase *pc, const float *in)
{
    fprintf(stderr, "(");
    for (int i = 0; i < pc->inputs; i++)
        fprintf(stderr, "%s%.9g", i ? ", " : "", in[i]);
    fprintf(stderr, ")");
}

static void compare_point(const pcase *pc, const float *in, const float *gpu, stats *st)
{
    st->points++;
    int nonfin = 0, denorm = 0;
    for (int i = 0; i < pc->inputs; i++) {
        nonfin |= !isfinite(in[i]);
        denorm |= is_subnormal(in[i]);
    }
    float c[NOUT] = {0}, cz[NOUT] = {0};
    pc->eval(in, c);
    if (nonfin) {
        st->nonfinite++;
        int agree = 1;
        for (int k = 0; k < pc->outputs; k++)
            agree &= same_bits_or_value(gpu[k], c[k]) || within(pc, in, c, k, gpu[k]) == 1;
        st->nonfinite_agree += agree;
        return;
    }
    if (pc->skip && pc->skip(in)) {
        st->skipped++;
        return;
    }
    st->compared++;
    int ok_raw = 1, ok_ftz = 0, cond_raw = 0, cond_ftz = 0;
    for (int k = 0; k < pc->outputs; k++) {
        int w = within(pc, in, c, k, gpu[k]);
        ok_raw &= w != 0;
        cond_raw |= w == 2;
    }
    if (denorm) {
        float z[NIN];
        for (int i = 0; i < NIN; i++)
            z[i] = is_subnormal(in[i]) ? copysignf(0.0f, in[i]) : in[i];
        pc->eval(z, cz);
        ok_ftz = 1;
        for (int k = 0; k < pc->outputs; k++) {
            int w = within(pc, z, cz, k, gpu[k]);
            ok_ftz &= w != 0;
            cond_ftz |= w == 2;
        }
        st->denormal_inputs++;
        st->denormal_ftz += ok_ftz && !ok_raw;
    }
    const float *cmp = (!ok_raw && ok_ftz) ? cz : c;
    int conditioned = ok_raw ? cond_raw : (ok_ftz ? cond_ftz : 0);
    st->conditioned += conditioned;
    for (int k = 0; k < pc->outputs; k++) {
        double d = fabs((double)gpu[k] - (double)cmp[k]);
        if (conditioned) {
            st->cond_abs = fmax(st->cond_abs, d);
            if (cmp[k] != 0.0f)
                st->cond_rel = fmax(st->cond_rel, d / fabs((double)cmp[k]));
            continue;
        }
        if (!(d <= st->worst_abs)) {
            st->worst_abs = d;
            memcpy(st->worst_in, in, sizeof st->worst_in);
            st->worst_out = k;
            st->worst_gpu = gpu[k];
            st->worst_c = cmp[k];
        }
        if (pc->rel > 0 && fabs((double)cmp[k]) * pc->rel >= pc->abs_floor && cmp[k] != 0.0f)
            st->worst_rel = fmax(st->worst_rel, d / fabs((double)cmp[k]));
    }
    if (!(ok_raw || ok_ftz)) {
        if (st->failures++ < 8) {
            fprintf(stderr, "  %s mismatch at ", pc->glsl);
            print_tuple(pc, in);
            fprintf(stderr, ": GPU");
            for (int k = 0; k < pc->outputs; k++)
                fprintf(stderr, " %.9g", gpu[k]);
            fprintf(stderr, ", C");
            for (int k = 0; k < pc->outputs; k++)
                fprintf(stderr, " %.9g", c[k]);
            fprintf(stderr, "\n");
        }
    }
    if (pc->ref && !denorm) {
        double r[NOUT] = {0};
        pc->ref(in, r);
        for (int k = 0; k < pc->outputs; k++) {
            if (!isfinite(r[k]))
                continue;
            if (fabs((double)c[k] - r[k]) > st->c_vs_ref)
                memcpy(st->c_ref_in, in, sizeof st->c_ref_in);
            st->c_vs_ref = fmax(st->c_vs_ref, fabs((double)c[k] - r[k]));
            st->gpu_vs_ref = fmax(st->gpu_vs_ref, fabs((double)gpu[k] - r[k]));
        }
    }
}

/* Evaluate one case on the GPU and compare; returns its failures. */
static long run_case(bn_rt_context *ctx, const pcase *pc)
{
    const bn_gl *gl = bn_rt_gl(ctx);
    const char *defs[] = {pc->define, "BN_RATIONAL_DIP_EXP=" STR(BN_RATIONAL_DIP_EXP)};
    GLuint prog = gpu_test_program(ctx, "test_parity.frag", defs, 2);
    if (!prog)
        return 1;
    stats st = {0};
    for (int pass = 0; pass < pc->passes; pass++) {
        grid g = {0};
        pc->gen(&g, pass);
        size_t n = (size_t)g.w * (size_t)g.h;
        float *in0 = malloc(n * 4 * sizeof(float)), *in1 = malloc(n * 4 * sizeof(float));
        float *out = malloc(n * 4 * sizeof(float));
        for (size_t p = 0; p < n; p++) {
            memcpy(in0 + 4 * p, g.in + NIN * p, 4 * sizeof(float));
            memcpy(in1 + 4 * p, g.in + NIN * p + 4, 4 * sizeof(float));
        }
        GLuint tex[2] = {gpu_test_texture_rgba32f(gl, g.w, g.h, in0), gpu_test_texture_rgba32f(gl, g.w, g.h, in1)};
        GLuint lut = 0, target = 0;
        if (pc->eval == c_lut) {
            float texels[256 * 4];
            for (int i = 0; i < lut_size; i++)
                for (int c = 0; c < 4; c++)
                    texels[4 * i + c] = c < 3 ? lut_table[c][i] : 1.0f;
            gl->CreateTextures(GL_TEXTURE_1D, 1, &lut);
            gl->TextureStorage1D(lut, 1, GL_RGBA32F, lut_size);
            gl->TextureSubImage1D(lut, 0, 0, lut_size, GL_RGBA, GL_FLOAT, texels);
            gl->BindTextureUnit(2, lut);
            gl->UseProgram(prog);
            gl->Uniform1i(gl->GetUniformLocation(prog, "u_lut_size"), lut_size);
            gl->UseProgram(0);
        }
        gl->BindTextureUnit(0, tex[0]);
        gl->BindTextureUnit(1, tex[1]);
        GLuint fbo = gpu_test_target(gl, g.w, g.h, 1, &target);
        if (gpu_test_draw_read(ctx, prog, fbo, g.w, g.h, 0, out))
            for (size_t p = 0; p < n; p++)
                compare_point(pc, g.in + NIN * p, out + 4 * p, &st);
        bn_error e = {0};
        CHECK_MSG(rt_gl_check(gl, pc->glsl, &e) == BN_OK, "%s", e.msg);
        gl->DeleteFramebuffers(1, &fbo);
        gl->DeleteTextures(1, &target);
        gl->DeleteTextures(2, tex);
        if (lut)
            gl->DeleteTextures(1, &lut);
        free(in0);
        free(in1);
        free(out);
        free(g.in);
    }
    gl->DeleteProgram(prog);

    printf("%-22s vs %-36s %5ld pts: worst |d| %.3g (out %d: GPU %.9g C %.9g at", pc->glsl, pc->c_twin, st.compared,
           st.worst_abs, st.worst_out, st.worst_gpu, st.worst_c);
    for (int i = 0; i < pc->inputs; i++)
        printf("%s%.9g", i ? ", " : " ", st.worst_in[i]);
    printf("), worst rel %.3g; tol rel %g abs %g (%s)\n", st.worst_rel, pc->rel, pc->abs_floor, pc->floor_why);
    printf("%-22s    conditioned %ld (worst |d| %.3g, rel %.3g), denormal inputs %ld (%ld matched only flushed to 0), "
           "skipped %ld, non-finite %ld (%ld equal to C); vs double: C float %.3g, GPU %.3g (C worst at",
           "", st.conditioned, st.cond_abs, st.cond_rel, st.denormal_inputs, st.denormal_ftz, st.skipped, st.nonfinite,
           st.nonfinite_agree, st.c_vs_ref, st.gpu_vs_ref);
    for (int i = 0; i < pc->inputs; i++)
        printf("%s%.9g", i ? ", " : " ", st.c_ref_in[i]);
    printf(")\n");
    CHECK_MSG(st.failures == 0, "%s: %ld of %ld points outside tolerance", pc->glsl, st.failures, st.compared);
    CHECK(st.compared > 0);
    return st.failures;
}

/* ---- what the implementation does with NaN and denormals ---- */

static void probe(bn_rt_context *ctx)
{
    const bn_gl *gl = bn_rt_gl(ctx);
    static const float xs[] = {NAN, -NAN, INFINITY, -INFINITY, 1e-40f, -1e-40f, 1.4e-45f, 0.0f, -0.0f, 0.5f, 2.0f};
    static const char *names[] = {"NaN", "-NaN", "+Inf", "-Inf", "1e-40", "-1e-40", "1.4e-45", "0", "-0", "0.5", "2"};
    enum { N = sizeof xs / sizeof xs[0] };
    float in0[N * 4] = {0}, in1[N * 4] = {0}, out[3][N * 4];
    for (int i = 0; i < N; i++) {
        in0[4 * i] = xs[i];
        in1[4 * i] = 1.0f;
    }
    GLuint tex[2] = {gpu_test_texture_rgba32f(gl, N, 1, in0), gpu_test_texture_rgba32f(gl, N, 1, in1)}, target = 0;
    gl->BindTextureUnit(0, tex[0]);
    gl->BindTextureUnit(1, tex[1]);
    GLuint fbo = gpu_test_target(gl, N, 1, 1, &target);
    const char *which[3] = {"BN_PARITY_IDENTITY", "BN_PARITY_PROBE_A", "BN_PARITY_PROBE_B"};
    for (int p = 0; p < 3; p++) {
        GLuint prog = gpu_test_program(ctx, "test_parity.frag", &which[p], 1);
        if (prog)
            gpu_test_draw_read(ctx, prog, fbo, N, 1, 0, out[p]);
        gl->DeleteProgram(prog);
    }
    printf("probe: x | texelFetch bits kept | x*1 | x>0 | isnan(x) | clamp(x,0,1) | max(x,0) | x>0?x:0 | min(x,1) | x==x\n");
    for (int i = 0; i < N; i++) {
        uint32_t a, b;
        memcpy(&a, &xs[i], 4);
        memcpy(&b, &out[0][4 * i], 4);
        printf("probe: %-7s | %s | %g | %g | %g | %g | %g | %g | %g | %g\n", names[i], a == b ? "yes" : "no ",
               out[1][4 * i], out[1][4 * i + 1], out[1][4 * i + 2], out[1][4 * i + 3], out[2][4 * i],
               out[2][4 * i + 1], out[2][4 * i + 2], out[2][4 * i + 3]);
    }
    /* built-in accuracy against libm in double */
    enum { NB = 64 * 64 };
    float *bin = calloc(NB * 4, sizeof(float)), *bzero = calloc(NB * 4, sizeof(float)), *bout = calloc(NB * 4, sizeof(float));
    static const float expo[] = {0.5f, 1.0f, 2.5f, 5.0f, 6.0f, 20.0f, 1e-3f, 3.0f};
    for (int i = 0; i < NB; i++) {
        bin[4 * i] = (float)(2.0 * BN_PI * i / (NB - 1));
        bin[4 * i + 1] = i % 512 == 0 ? 1.0f : (float)((i % 512) / 511.0);
        bin[4 * i + 2] = expo[i / 512];
    }
    GLuint btex[2] = {gpu_test_texture_rgba32f(gl, 64, 64, bin), gpu_test_texture_rgba32f(gl, 64, 64, bzero)}, btarget = 0;
    gl->BindTextureUnit(0, btex[0]);
    gl->BindTextureUnit(1, btex[1]);
    GLuint bfbo = gpu_test_target(gl, 64, 64, 1, &btarget);
    const char *bdef = "BN_PARITY_PROBE_C";
    GLuint bprog = gpu_test_program(ctx, "test_parity.frag", &bdef, 1);
    double e_trig = 0.0, e_sqrt = 0.0, e_pow = 0.0, e_pow_abs = 0.0;
    if (bprog && gpu_test_draw_read(ctx, bprog, bfbo, 64, 64, 0, bout))
        for (int i = 0; i < NB; i++) {
            double x = bin[4 * i], y = bin[4 * i + 1], z = bin[4 * i + 2];
            e_trig = fmax(e_trig, fmax(fabs(bout[4 * i] - sin(x)), fabs(bout[4 * i + 1] - cos(x))));
            if (y > 0.0) {
                e_sqrt = fmax(e_sqrt, fabs(bout[4 * i + 2] - sqrt(y)) / sqrt(y));
                double p = pow(y, z);
                e_pow_abs = fmax(e_pow_abs, fabs(bout[4 * i + 3] - p));
                if (p > 1e-30)
                    e_pow = fmax(e_pow, fabs(bout[4 * i + 3] - p) / p);
            }
        }
    printf("probe: built-ins vs double libm: sin/cos on [0, 2 pi] abs %.3g; sqrt rel %.3g; pow(y in (0, 1], e) rel %.3g "
           "(abs %.3g)\n", e_trig, e_sqrt, e_pow, e_pow_abs);
    CHECK_MSG(e_trig <= TRIG_ERR, "sin/cos error %.3g above the %.3g the conditioning bounds assume", e_trig, TRIG_ERR);
    gl->DeleteProgram(bprog);
    gl->DeleteFramebuffers(1, &bfbo);
    gl->DeleteTextures(1, &btarget);
    gl->DeleteTextures(2, btex);
    free(bin);
    free(bzero);
    free(bout);

    /* Denormal inputs survive the texture path bit for bit (the flush, if
     * any, happens in arithmetic): the FTZ rule above relies on that. */
    uint32_t a, b;
    memcpy(&a, &xs[4], 4);
    memcpy(&b, &out[0][16], 4);
    CHECK_MSG(a == b || out[0][16] == 0.0f, "texelFetch changed a denormal into %g", out[0][16]);
    gl->DeleteFramebuffers(1, &fbo);
    gl->DeleteTextures(1, &target);
    gl->DeleteTextures(2, tex);
}

int main(int argc, char **argv)
{
    int glfw = argc > 1 && strcmp(argv[1], "--glfw") == 0;
    const char *name = glfw ? "test_parity_glfw" : "test_parity_gpu";
    bn_rt_context *ctx = gpu_test_context(glfw ? BN_RT_BACKEND_GLFW : BN_RT_BACKEND_OSMESA, name);
    if (glfw) {
        /* one case, to show the GLFW path computes what OSMesa does */
        run_case(ctx, &cases[0]);
    } else {
        probe(ctx);
        for (int i = 0; i < NCASES; i++)
            run_case(ctx, &cases[i]);
    }
    bn_rt_context_destroy(ctx);
    return bn_test_report(name);
}
