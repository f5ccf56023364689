/* bn_fresnel.c: exact conductor Fresnel and its approximations (double forms;
 * the float forms are static inline in bn_fresnel.h).
 *
 * Based on: Lazanyi & Szirmay-Kalos 2005 (WSCG short papers, "Fresnel term
 * approximations for metals"); Schlick 1994; Hoffman 2019 (F82) and OpenPBR
 * (F82-tint); Gulbrandsen 2014; pbrt-v4 FrComplex and Mitsuba 3
 * fresnel_conductor for the exact forms. Formulas: spec/BURNISH_metals/README.md.
 */
#include "bn/bn_fresnel.h"

#include <complex.h>
#include <math.h>

static inline double clamp_mu_d(double mu)
{
    mu = mu > 0.0 ? mu : 0.0;
    return mu < 1.0 ? mu : 1.0;
}
static inline double clamp_out_d(double F, double f0)
{
    double hi = f0 > 1.0 ? f0 : 1.0;
    F = F > 0.0 ? F : 0.0;
    return F < hi ? F : hi;
}
static inline double sane_n_d(double n)
{
    n = n > 1e-6 ? n : (n != n ? 1.0 : 1e-6);
    return n < 1e8 ? n : 1e8;
}
static inline double sane_k_d(double k)
{
    k = k > 0.0 ? k : 0.0;
    return k < 1e8 ? k : 1e8;
}

double bn_fresnel_conductor_d(double n, double k, double mu)
{
    n = sane_n_d(n);
    k = sane_k_d(k);
    mu = clamp_mu_d(mu);
    BN__CONDUCTOR_BODY(double, sqrt)
}

/* Complex form (pbrt-v4 FrComplex):
 *   cos_t = sqrt(1 - s^2 / eta^2)   (principal branch)
 *   r_par  = (eta mu - cos_t) / (eta mu + cos_t)
 *   r_perp = (mu - eta cos_t) / (mu + eta cos_t)
 *   F = (|r_par|^2 + |r_perp|^2) / 2 */
double bn_fresnel_conductor_complex_d(double n, double k, double mu)
{
    n = sane_n_d(n);
    k = sane_k_d(k);
    mu = clamp_mu_d(mu);
    double complex eta = n + k * I;
    double s2 = 1.0 - mu * mu;
    double complex cos_t = csqrt(1.0 - s2 / (eta * eta));
    double complex pd = eta * mu + cos_t, qd = mu + eta * cos_t;
    if (cabs(pd) == 0.0 || cabs(qd) == 0.0)
        return 1.0;
    double complex r_par = (eta * mu - cos_t) / pd;
    double complex r_perp = (mu - eta * cos_t) / qd;
    double F = 0.5 * (creal(r_par * conj(r_par)) + creal(r_perp * conj(r_perp)));
    return clamp_out_d(F, 1.0);
}

double bn_fresnel_f0_d(double n, double k)
{
    n = sane_n_d(n);
    k = sane_k_d(k);
    double k2 = k * k;
    return ((n - 1.0) * (n - 1.0) + k2) / ((n + 1.0) * (n + 1.0) + k2);
}

double bn_fresnel_schlick_d(double f0, double mu)
{
    double x = 1.0 - clamp_mu_d(mu), x2 = x * x;
    return clamp_out_d(f0 + (1.0 - f0) * (x2 * x2 * x), f0);
}

double bn_fresnel_lazanyi_d(double f0, double a, double alpha, double mu)
{
    mu = clamp_mu_d(mu);
    double x = 1.0 - mu, x2 = x * x;
    double corr = (alpha > 0.0 && isfinite(a)) ? a * mu * pow(x, alpha) : 0.0;
    return clamp_out_d(f0 + (1.0 - f0) * (x2 * x2 * x) - corr, f0);
}

double bn_fresnel_f82tint_d(double f0, double tint, double mu)
{
    mu = clamp_mu_d(mu);
    double xb = 6.0 / 7.0, xb2 = xb * xb;
    double s_bar = f0 + (1.0 - f0) * (xb2 * xb2 * xb);
    double b = s_bar * (1.0 - tint) * BN_F82_INV_G;
    double x = 1.0 - mu, x2 = x * x, x5 = x2 * x2 * x;
    return clamp_out_d(f0 + (1.0 - f0) * x5 - b * mu * x5 * x, 1.0);
}

/* The project's rational form. Its structure is that of the conductor Fresnel
 * equations simplified for n^2 + k^2 >> 1 (the formula pbrt-v2 used as
 * "exact"), used here as a fitted family, plus a Lazanyi-style dip term with a
 * fixed exponent. Per channel:
 *   A1 = 1 + t mu^2,  A2 = t + mu^2,  B = 2 n mu
 *   R  = (A1 A2 - B^2) / ((A1 + B)(A2 + B))
 *      = ( (A1 - B)/(A1 + B) + (A2 - B)/(A2 + B) ) / 2
 *   F  = R - a mu (1 - mu)^BN_RATIONAL_DIP_EXP
 * R(0) = 1 and R(1) = (1 + t - 2n)/(1 + t + 2n); imposing F(1) = F0 gives
 *   n = (1 + t)(1 - F0) / (2 (1 + F0)),
 * so t >= 0 and a are the fitted parameters. F0 > 1 (a truth outside the sRGB
 * gamut, gold's red) gives n < 0, which the form admits while the denominator
 * stays positive; the dip term then carries the grazing dip that such a
 * channel still has. */
double bn_fresnel_rational_d(double f0, double t, double a, double mu)
{
    mu = clamp_mu_d(mu);
    t = t > 0.0 ? t : 0.0;
    a = a == a ? a : 0.0;
    double n = (1.0 + t) * (1.0 - f0) / (2.0 * (1.0 + f0));
    double m2 = mu * mu, a1 = 1.0 + t * m2, a2 = t + m2, b = 2.0 * n * mu;
    double den = (a1 + b) * (a2 + b);
    if (!(den > 0.0))
        return clamp_out_d(1.0, f0);
    double x = 1.0 - mu, x2 = x * x;
    return clamp_out_d((a1 * a2 - b * b) / den - a * mu * BN_RATIONAL_DIP_POW(x, x2), f0);
}

/* Table of F at nodes u_i = i / (size - 1), mu = u^2 (nodes dense at grazing,
 * where F bends most); linear interpolation in u = sqrt(mu). */
double bn_fresnel_lut_d(const double *lut, int size, double mu)
{
    if (size < 2)
        return size == 1 ? lut[0] : 1.0;
    double u = sqrt(clamp_mu_d(mu)) * (double)(size - 1);
    int i = (int)u;
    i = i < size - 2 ? i : size - 2;
    double t = u - (double)i;
    return lut[i] + (lut[i + 1] - lut[i]) * t;
}

void bn_gulbrandsen_to_nk(double r, double g, double *n, double *k)
{
    r = r > 0.0 ? (r < 1.0 - 1e-6 ? r : 1.0 - 1e-6) : 0.0;
    g = g > 0.0 ? (g < 1.0 ? g : 1.0) : 0.0;
    double sr = sqrt(r);
    double nv = g * (1.0 - r) / (1.0 + r) + (1.0 - g) * (1.0 + sr) / (1.0 - sr);
    double k2 = (r * (nv + 1.0) * (nv + 1.0) - (nv - 1.0) * (nv - 1.0)) / (1.0 - r);
    *n = nv;
    *k = k2 > 0.0 ? sqrt(k2) : 0.0;
}

void bn_gulbrandsen_from_nk(double n, double k, double *r, double *g)
{
    double rv = bn_fresnel_f0_d(n, k);
    double rc = rv < 1.0 - 1e-6 ? rv : 1.0 - 1e-6, sr = sqrt(rc);
    double n_min = (1.0 - rc) / (1.0 + rc), n_max = (1.0 + sr) / (1.0 - sr);
    double gv = n_max > n_min ? (n_max - sane_n_d(n)) / (n_max - n_min) : 0.0;
    *r = rv;
    *g = gv > 0.0 ? (gv < 1.0 ? gv : 1.0) : 0.0;
}

