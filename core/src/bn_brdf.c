/* bn_brdf.c: GGX NDF, Smith masking-shadowing, NDF and VNDF sampling, and the
 * directional-albedo / split-sum DFG integrals. Formulas and citations are in
 * bn_brdf.h; each function here is the formula, written branch-light so that
 * its GLSL twin can read the same. */
#include "bn/bn_brdf.h"

#include <math.h>
#include <stddef.h>

/* ---- roughness <-> alpha ---- */

double bn_ggx_alpha(double roughness)
{
    double r = bn_clampd(roughness, 0.0, 1.0);
    return fmax(r * r, BN_GGX_MIN_ALPHA);
}

float bn_ggx_alphaf(float roughness)
{
    float r = bn_clampf(roughness, 0.0f, 1.0f);
    return fmaxf(r * r, (float)BN_GGX_MIN_ALPHA);
}

double bn_ggx_roughness(double alpha) { return sqrt(bn_clampd(alpha, BN_GGX_MIN_ALPHA, 1.0)); }

/* ---- D (Walter et al. 2007, eq. 33) ---- */

double bn_ggx_d(double noh, double alpha)
{
    double a2 = alpha * alpha;
    double f = noh * noh * (a2 - 1.0) + 1.0;
    return noh > 0.0 ? a2 / (BN_PI * f * f) : 0.0;
}

float bn_ggx_df(float noh, float alpha)
{
    float a2 = alpha * alpha;
    float f = noh * noh * (a2 - 1.0f) + 1.0f;
    return noh > 0.0f ? a2 / (BN_PIf * f * f) : 0.0f;
}

double bn_ggx_d_cs(double noh, double sin2, double alpha)
{
    double a2 = alpha * alpha;
    double f = a2 * (noh * noh) + sin2;
    return noh > 0.0 ? a2 / (BN_PI * f * f) : 0.0;
}

float bn_ggx_d_csf(float noh, float sin2, float alpha)
{
    float a2 = alpha * alpha;
    float f = a2 * (noh * noh) + sin2;
    return noh > 0.0f ? a2 / (BN_PIf * f * f) : 0.0f;
}

float bn_ggx_sin2f(bn_vec3f n, bn_vec3f h)
{
    bn_vec3f c = bn_cross3f(n, h);
    return bn_dot3f(c, c);
}

/* ---- Smith (Heitz 2014, eqs. 72 and 99) ---- */

/* Lambda(mu) = (-1 + sqrt(1 + alpha^2 tan^2 theta)) / 2, tan^2 = (1 - mu^2) / mu^2.
 * mu is clamped away from 0 so that grazing directions give a large finite
 * Lambda (G -> 0) instead of inf / NaN. */
double bn_ggx_lambda(double mu, double alpha)
{
    double m2 = fmax(mu * mu, 1e-14);
    return 0.5 * (-1.0 + sqrt(1.0 + alpha * alpha * (1.0 - m2) / m2));
}

float bn_ggx_lambdaf(float mu, float alpha)
{
    float m2 = fmaxf(mu * mu, 1e-8f);
    return 0.5f * (-1.0f + sqrtf(1.0f + alpha * alpha * (1.0f - m2) / m2));
}

double bn_ggx_g1(double mu, double alpha) { return mu > 0.0 ? 1.0 / (1.0 + bn_ggx_lambda(mu, alpha)) : 0.0; }
float bn_ggx_g1f(float mu, float alpha) { return mu > 0.0f ? 1.0f / (1.0f + bn_ggx_lambdaf(mu, alpha)) : 0.0f; }

double bn_ggx_g2(double nov, double nol, double alpha)
{
    double g = 1.0 / (1.0 + bn_ggx_lambda(nov, alpha) + bn_ggx_lambda(nol, alpha));
    return (nov > 0.0 && nol > 0.0) ? g : 0.0;
}

float bn_ggx_g2f(float nov, float nol, float alpha)
{
    float g = 1.0f / (1.0f + bn_ggx_lambdaf(nov, alpha) + bn_ggx_lambdaf(nol, alpha));
    return (nov > 0.0f && nol > 0.0f) ? g : 0.0f;
}

/* V = G2 / (4 nov nol): with Lambda(mu) = (sqrt(mu^2 (1 - a2) + a2) / mu - 1) / 2
 * the denominator 4 nov nol (1 + Lambda_v + Lambda_l) becomes
 * 2 (nol sqrt(nov^2 (1 - a2) + a2) + nov sqrt(nol^2 (1 - a2) + a2)). */
double bn_ggx_v(double nov, double nol, double alpha)
{
    double a2 = alpha * alpha;
    double gv = nol * sqrt(nov * nov * (1.0 - a2) + a2);
    double gl = nov * sqrt(nol * nol * (1.0 - a2) + a2);
    return (nov > 0.0 && nol > 0.0) ? 0.5 / (gv + gl) : 0.0;
}

float bn_ggx_vf(float nov, float nol, float alpha)
{
    float a2 = alpha * alpha;
    float gv = nol * sqrtf(nov * nov * (1.0f - a2) + a2);
    float gl = nov * sqrtf(nol * nol * (1.0f - a2) + a2);
    return (nov > 0.0f && nol > 0.0f) ? 0.5f / (gv + gl) : 0.0f;
}

/* ---- NDF sampling (Walter et al. 2007, eqs. 35-36) ---- */

bn_vec3d bn_ggx_sample_ndf(double u1, double u2, double alpha)
{
    double a2 = alpha * alpha;
    double c2 = (1.0 - u1) / (1.0 + (a2 - 1.0) * u1);
    double c = sqrt(bn_clampd(c2, 0.0, 1.0)), s = sqrt(bn_clampd(1.0 - c2, 0.0, 1.0));
    double phi = 2.0 * BN_PI * u2;
    return bn_v3d(s * cos(phi), s * sin(phi), c);
}

bn_vec3f bn_ggx_sample_ndff(float u1, float u2, float alpha)
{
    float a2 = alpha * alpha;
    float c2 = (1.0f - u1) / (1.0f + (a2 - 1.0f) * u1);
    float c = sqrtf(bn_clampf(c2, 0.0f, 1.0f)), s = sqrtf(bn_clampf(1.0f - c2, 0.0f, 1.0f));
    float phi = 2.0f * BN_PIf * u2;
    return bn_v3f(s * cosf(phi), s * sinf(phi), c);
}

double bn_ggx_pdf_ndf_l(double noh, double voh, double alpha)
{
    return voh > 0.0 ? bn_ggx_d(noh, alpha) * noh / (4.0 * voh) : 0.0;
}

/* ---- VNDF sampling (Heitz 2018, JCGT 7(4), listing 1, isotropic) ----
 * 1. stretch v into the hemisphere configuration (alpha = 1);
 * 2. an orthonormal basis (T1, T2, Vh) around it;
 * 3. a uniform point on the unit disk, its t2 warped onto the projected
 *    hemisphere's visible half (s = (1 + Vh.z) / 2);
 * 4. lift it onto the hemisphere; 5. unstretch the normal. */
#define BN__VNDF(V3, S, SQRT, COS, SIN, MK, NORM, PI)                                   \
    {                                                                                  \
        V3 vh = NORM(MK(alpha * v.x, alpha * v.y, v.z));                               \
        S lensq = vh.x * vh.x + vh.y * vh.y;                                           \
        S inv = lensq > (S)0 ? (S)1 / SQRT(lensq) : (S)0;                              \
        V3 t1v = lensq > (S)0 ? MK(-vh.y * inv, vh.x * inv, (S)0) : MK((S)1, (S)0, (S)0); \
        V3 t2v = MK(vh.y * t1v.z - vh.z * t1v.y, vh.z * t1v.x - vh.x * t1v.z, vh.x * t1v.y - vh.y * t1v.x); \
        S r = SQRT(u1), phi = (S)2 * PI * u2;                                          \
        S t1 = r * COS(phi), t2 = r * SIN(phi);                                        \
        S s = (S)0.5 * ((S)1 + vh.z);                                                  \
        t2 = ((S)1 - s) * SQRT((S)1 - t1 * t1) + s * t2;                               \
        S tz2 = (S)1 - t1 * t1 - t2 * t2;                                              \
        S tz = SQRT(tz2 > (S)0 ? tz2 : (S)0);                                          \
        V3 nh = MK(t1 * t1v.x + t2 * t2v.x + tz * vh.x, t1 * t1v.y + t2 * t2v.y + tz * vh.y, \
                   t1 * t1v.z + t2 * t2v.z + tz * vh.z);                               \
        return NORM(MK(alpha * nh.x, alpha * nh.y, nh.z > (S)0 ? nh.z : (S)0));         \
    }

bn_vec3d bn_ggx_sample_vndf(bn_vec3d v, double alpha, double u1, double u2)
BN__VNDF(bn_vec3d, double, sqrt, cos, sin, bn_v3d, bn_norm3d, BN_PI)

bn_vec3f bn_ggx_sample_vndff(bn_vec3f v, float alpha, float u1, float u2)
BN__VNDF(bn_vec3f, float, sqrtf, cosf, sinf, bn_v3f, bn_norm3f, BN_PIf)

#undef BN__VNDF

double bn_ggx_pdf_vndf(bn_vec3d v, bn_vec3d h, double alpha)
{
    double voh = bn_dot3d(v, h);
    return v.z > 0.0 ? bn_ggx_g1(v.z, alpha) * fmax(voh, 0.0) * bn_ggx_d(h.z, alpha) / v.z : 0.0;
}

double bn_ggx_pdf_vndf_l(bn_vec3d v, bn_vec3d h, double alpha)
{
    double voh = bn_dot3d(v, h);
    return (v.z > 0.0 && voh > 0.0) ? bn_ggx_g1(v.z, alpha) * bn_ggx_d(h.z, alpha) / (4.0 * v.z) : 0.0;
}

/* ---- directional albedo and split-sum DFG ----
 * With l = reflect(-v, h) and h VNDF-sampled, f1 (n.l) / pdf_l
 * = [D G2 / (4 nov nol)] nol / [G1(v) D / (4 nov)] = G2 / G1(v): every sample
 * weighs at most 1, which is why VNDF sampling converges fast here. Points:
 * u1 = (i + 0.5) / N, u2 = radical inverse of i (a Hammersley set). */
void bn_ggx_dfg(double mu, double roughness, int samples, double *e, double *scale, double *bias)
{
    double alpha = bn_ggx_alpha(roughness);
    double m = bn_clampd(mu, 1e-6, 1.0);
    bn_vec3d v = bn_v3d(sqrt(fmax(1.0 - m * m, 0.0)), 0.0, m);
    int n = samples > 0 ? samples : 1;
    double g1v = bn_ggx_g1(m, alpha);
    double sa = 0.0, sb = 0.0;
    for (int i = 0; i < n; i++) {
        double u1 = ((double)i + 0.5) / (double)n, u2 = bn_radical_inverse2((unsigned)i);
        bn_vec3d h = bn_ggx_sample_vndf(v, alpha, u1, u2);
        double voh = bn_dot3d(v, h);
        double nol = 2.0 * voh * h.z - v.z; /* l = 2 (v.h) h - v */
        double w = nol > 0.0 ? bn_ggx_g2(m, nol, alpha) / g1v : 0.0;
        double x = 1.0 - bn_clampd(voh, 0.0, 1.0);
        double fc = x * x * x * x * x;
        sa += (1.0 - fc) * w;
        sb += fc * w;
    }
    sa /= (double)n;
    sb /= (double)n;
    if (scale)
        *scale = sa;
    if (bias)
        *bias = sb;
    if (e)
        *e = sa + sb;
}

void bn_ggx_dfg_table(int n, int samples, float *out)
{
    for (int r = 0; r < n; r++)
        for (int m = 0; m < n; m++) {
            double a, b;
            bn_ggx_dfg(((double)m + 0.5) / n, ((double)r + 0.5) / n, samples, NULL, &a, &b);
            out[((size_t)r * n + m) * 2 + 0] = (float)a;
            out[((size_t)r * n + m) * 2 + 1] = (float)b;
        }
}

void bn_ggx_dfg_lookup(const float *table, int n, double mu, double roughness, double *scale, double *bias)
{
    double x = bn_clampd(mu, 0.0, 1.0) * n - 0.5, y = bn_clampd(roughness, 0.0, 1.0) * n - 0.5;
    x = bn_clampd(x, 0.0, n - 1.0);
    y = bn_clampd(y, 0.0, n - 1.0);
    int x0 = (int)floor(x), y0 = (int)floor(y);
    int x1 = x0 + 1 < n ? x0 + 1 : n - 1, y1 = y0 + 1 < n ? y0 + 1 : n - 1;
    double tx = x - x0, ty = y - y0;
    for (int c = 0; c < 2; c++) {
        double a = table[((size_t)y0 * n + x0) * 2 + c], b = table[((size_t)y0 * n + x1) * 2 + c];
        double d = table[((size_t)y1 * n + x0) * 2 + c], f = table[((size_t)y1 * n + x1) * 2 + c];
        double top = a + (b - a) * tx, bot = d + (f - d) * tx;
        double val = top + (bot - top) * ty;
        if (c == 0 && scale)
            *scale = val;
        if (c == 1 && bias)
            *bias = val;
    }
}
