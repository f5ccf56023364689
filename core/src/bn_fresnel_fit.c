/* bn_fresnel_fit.c: spectral truth curves and the fits of every Fresnel model.
 *
 * The minimax fits are one- or two-dimensional searches over a convex or
 * well-behaved error: for the Lazanyi family the error is convex in `a` for a
 * fixed alpha (a max of absolute values of functions linear in a), so a is
 * found by bisection on the subgradient and alpha by a grid scan refined by
 * golden-section search. Rational (t, searched in [1, 1e6] where it plays
 * the role of n^2 + k^2; below 1 a second, unphysical minimum of about the same
 * error exists, and excluding it keeps t smooth across channels and metals)
 * and conductor (g) are one-dimensional: a log/linear grid scan refined by
 * golden section, with the dip coefficient a of rational as the convex inner
 * problem.
 */
#include "bn/bn_fresnel_fit.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_checked.h"
#include "bn/bn_fresnel.h"

static const char *kind_names[BN_FRESNEL_KIND_COUNT] = {
    "invalid", "schlick", "f82tint", "lazanyi", "rational", "lut", "conductor",
};

const char *bn_fresnel_kind_name(bn_fresnel_kind k)
{
    return (k > 0 && k < BN_FRESNEL_KIND_COUNT) ? kind_names[k] : "invalid";
}

bn_fresnel_kind bn_fresnel_kind_from_name(const char *name)
{
    for (int k = 1; k < BN_FRESNEL_KIND_COUNT; k++)
        if (strcmp(name, kind_names[k]) == 0)
            return (bn_fresnel_kind)k;
    return BN_FRESNEL_INVALID;
}

static const char *method_names[BN_FIT_METHOD_COUNT] = {
    "schlick", "f82tint", "lazanyi-alpha6", "lazanyi-minimax", "rational", "lut", "conductor",
};

const char *bn_fresnel_fit_method_name(bn_fresnel_fit_method m)
{
    return (m >= 0 && m < BN_FIT_METHOD_COUNT) ? method_names[m] : "invalid";
}

double bn_fresnel_model_eval_d(const bn_fresnel_model *m, int c, double mu)
{
    switch (m->kind) {
    case BN_FRESNEL_SCHLICK: return bn_fresnel_schlick_d(m->f0[c], mu);
    case BN_FRESNEL_F82_TINT: return bn_fresnel_f82tint_d(m->f0[c], m->tint[c], mu);
    case BN_FRESNEL_LAZANYI: return bn_fresnel_lazanyi_d(m->f0[c], m->a[c], m->alpha[c], mu);
    case BN_FRESNEL_RATIONAL: return bn_fresnel_rational_d(m->f0[c], m->t[c], m->a[c], mu);
    case BN_FRESNEL_LUT: return bn_fresnel_lut_d(m->lut[c], m->lut_size, mu);
    case BN_FRESNEL_CONDUCTOR: return bn_fresnel_conductor_d(m->n[c], m->k[c], mu);
    default: return 1.0;
    }
}

float bn_fresnel_model_eval_f(const bn_fresnel_model *m, int c, float mu)
{
    switch (m->kind) {
    case BN_FRESNEL_SCHLICK: return bn_fresnel_schlick_f((float)m->f0[c], mu);
    case BN_FRESNEL_F82_TINT: return bn_fresnel_f82tint_f((float)m->f0[c], (float)m->tint[c], mu);
    case BN_FRESNEL_LAZANYI: return bn_fresnel_lazanyi_f((float)m->f0[c], (float)m->a[c], (float)m->alpha[c], mu);
    case BN_FRESNEL_RATIONAL: return bn_fresnel_rational_f((float)m->f0[c], (float)m->t[c], (float)m->a[c], mu);
    case BN_FRESNEL_LUT: {
        float lut[BN_FRESNEL_LUT_SIZE];
        int n = m->lut_size < BN_FRESNEL_LUT_SIZE ? m->lut_size : BN_FRESNEL_LUT_SIZE;
        for (int i = 0; i < n; i++)
            lut[i] = (float)m->lut[c][i];
        return bn_fresnel_lut_f(lut, n, mu);
    }
    case BN_FRESNEL_CONDUCTOR: return bn_fresnel_conductor_f((float)m->n[c], (float)m->k[c], mu);
    default: return 1.0f;
    }
}

/* ---- truth ---- */

static void truth_point(const bn_fresnel_truth *t, double mu, double rgb[3])
{
    if (!t->spectral) {
        for (int c = 0; c < 3; c++)
            rgb[c] = bn_fresnel_conductor_d(t->n[c], t->k[c], mu);
        return;
    }
    double acc[3] = {0.0, 0.0, 0.0};
    for (int l = 0; l < t->nl; l++) {
        double F = bn_fresnel_conductor_d(t->n[l], t->k[l], mu);
        acc[0] += t->rgb->w[0][l] * F;
        acc[1] += t->rgb->w[1][l] * F;
        acc[2] += t->rgb->w[2][l] * F;
    }
    rgb[0] = acc[0];
    rgb[1] = acc[1];
    rgb[2] = acc[2];
}

void bn_fresnel_truth_eval(const bn_fresnel_truth *t, double mu, double rgb[3])
{
    truth_point(t, mu, rgb);
}

static bn_result truth_sample(bn_fresnel_truth *t, int samples, bn_error *err)
{
    if (samples < 2)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "truth needs at least 2 samples of mu");
    t->samples = samples;
    for (int c = 0; c < 3; c++) {
        t->F[c] = bn_calloc_array((size_t)samples, sizeof(double));
        if (!t->F[c])
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    }
    for (int i = 0; i < samples; i++) {
        double rgb[3];
        truth_point(t, (double)i / (double)(samples - 1), rgb);
        for (int c = 0; c < 3; c++)
            t->F[c][i] = rgb[c];
    }
    for (int c = 0; c < 3; c++)
        t->f0[c] = t->F[c][samples - 1];
    return BN_OK;
}

bn_result bn_fresnel_truth_spectral(const bn_metal *metal, const bn_spectral_rgb *rgb, int samples,
                                    bn_fresnel_truth *out, bn_error *err)
{
    memset(out, 0, sizeof *out);
    out->spectral = 1;
    out->rgb = rgb;
    out->nl = rgb->count;
    out->n = bn_calloc_array((size_t)rgb->count, sizeof(double));
    out->k = bn_calloc_array((size_t)rgb->count, sizeof(double));
    if (!out->n || !out->k) {
        bn_fresnel_truth_free(out);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    }
    for (int l = 0; l < rgb->count; l++) {
        double wl = (double)(rgb->lambda0 + l);
        if (bn_metal_nk(metal, wl, &out->n[l], &out->k[l]) != BN_OK) {
            bn_fresnel_truth_free(out);
            return bn_error_set(err, BN_ERR_INVALID, "%s: the table does not cover %g nm (needed for the colorimetry)",
                                metal->info ? metal->info->symbol : "metal", wl);
        }
    }
    bn_result r = truth_sample(out, samples, err);
    if (r != BN_OK)
        bn_fresnel_truth_free(out);
    return r;
}

bn_result bn_fresnel_truth_nk(const double n[3], const double k[3], int samples, bn_fresnel_truth *out,
                              bn_error *err)
{
    memset(out, 0, sizeof *out);
    out->n = bn_calloc_array(3, sizeof(double));
    out->k = bn_calloc_array(3, sizeof(double));
    if (!out->n || !out->k) {
        bn_fresnel_truth_free(out);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    }
    for (int c = 0; c < 3; c++) {
        if (!(n[c] > 0.0) || !(k[c] >= 0.0) || !isfinite(n[c]) || !isfinite(k[c])) {
            bn_fresnel_truth_free(out);
            return bn_error_set(err, BN_ERR_INVALID, "channel %d: n must be finite and > 0, k finite and >= 0", c);
        }
        out->n[c] = n[c];
        out->k[c] = k[c];
    }
    bn_result r = truth_sample(out, samples, err);
    if (r != BN_OK)
        bn_fresnel_truth_free(out);
    return r;
}

double bn_fresnel_truth_at_wavelength(const bn_metal *metal, double wavelength_nm, double mu)
{
    double n, k;
    if (bn_metal_nk(metal, wavelength_nm, &n, &k) != BN_OK)
        return NAN;
    return bn_fresnel_conductor_d(n, k, mu);
}

void bn_fresnel_truth_free(bn_fresnel_truth *t)
{
    if (!t)
        return;
    for (int c = 0; c < 3; c++)
        free(t->F[c]);
    free(t->n);
    free(t->k);
    memset(t, 0, sizeof *t);
}

/* ---- errors ---- */

static double mu_at(const bn_fresnel_truth *t, int i) { return (double)i / (double)(t->samples - 1); }

void bn_fresnel_model_error(const bn_fresnel_model *m, const bn_fresnel_truth *t, bn_fresnel_error *e)
{
    memset(e, 0, sizeof *e);
    double sum_all = 0.0;
    for (int c = 0; c < 3; c++) {
        double mx = 0.0, sum = 0.0, at = 1.0;
        for (int i = 0; i < t->samples; i++) {
            double mu = mu_at(t, i);
            double d = fabs((double)bn_fresnel_model_eval_f(m, c, (float)mu) - t->F[c][i]);
            if (!(d <= mx)) { /* also catches NaN */
                mx = isnan(d) ? INFINITY : d;
                at = mu;
            }
            sum += d;
        }
        e->max[c] = mx;
        e->mean[c] = sum / t->samples;
        e->argmax_mu[c] = at;
        e->max_all = fmax(e->max_all, mx);
        sum_all += sum;
    }
    e->mean_all = sum_all / (3.0 * t->samples);
}

/* ---- fits ---- */

#define GOLDEN 0.61803398874989484820

/* Golden-section minimum of f on [lo, hi]. */
static double golden_min(double (*f)(double, const void *), const void *ctx, double lo, double hi, int iters,
                         double *fmin_out)
{
    double x1 = hi - GOLDEN * (hi - lo), x2 = lo + GOLDEN * (hi - lo);
    double f1 = f(x1, ctx), f2 = f(x2, ctx);
    for (int it = 0; it < iters; it++) {
        if (f1 < f2) {
            hi = x2; x2 = x1; f2 = f1;
            x1 = hi - GOLDEN * (hi - lo); f1 = f(x1, ctx);
        } else {
            lo = x1; x1 = x2; f1 = f2;
            x2 = lo + GOLDEN * (hi - lo); f2 = f(x2, ctx);
        }
    }
    if (f1 < f2) { *fmin_out = f1; return x1; }
    *fmin_out = f2;
    return x2;
}

/* Grid scan of f at xs[0..n) then golden refinement between the neighbours
 * of the best grid point. */
static double scan_refine(double (*f)(double, const void *), const void *ctx, const double *xs, int n,
                          double *best_f)
{
    int bi = 0;
    double bf = INFINITY;
    for (int i = 0; i < n; i++) {
        double v = f(xs[i], ctx);
        if (v < bf) { bf = v; bi = i; }
    }
    double lo = xs[bi > 0 ? bi - 1 : 0], hi = xs[bi < n - 1 ? bi + 1 : n - 1];
    double fr;
    double x = golden_min(f, ctx, lo, hi, 40, &fr);
    if (fr < bf) {
        *best_f = fr;
        return x;
    }
    *best_f = bf;
    return xs[bi];
}

typedef struct fit_ctx {
    const bn_fresnel_truth *t;
    int c;
    double f0;
    double *g;    /* scratch: the dip basis mu (1 - mu)^alpha at the samples */
    double *r;    /* scratch: the base model minus the truth at the samples */
    double best_a;
} fit_ctx;

/* min over a of max_i |r_i - a g_i|: convex in a (a max of absolute values of
 * functions linear in a). Bisection on the sign of the subgradient at the
 * maximizing sample. */
static double best_dip_a(const fit_ctx *x, double *err_out)
{
    const bn_fresnel_truth *t = x->t;
    double lo = -50.0, hi = 50.0;
    double best = INFINITY, best_a = 0.0;
    for (int it = 0; it < 64; it++) {
        double a = 0.5 * (lo + hi);
        double mx = -1.0, slope = 0.0;
        for (int i = 0; i < t->samples; i++) {
            double d = x->r[i] - a * x->g[i];
            double ad = fabs(d);
            if (ad > mx) {
                mx = ad;
                slope = d > 0.0 ? -x->g[i] : x->g[i];
            }
        }
        if (mx < best) { best = mx; best_a = a; }
        if (slope > 0.0)
            hi = a;
        else if (slope < 0.0)
            lo = a;
        else
            break;
    }
    *err_out = best;
    return best_a;
}

static double lazanyi_err_alpha(double alpha, const void *vctx)
{
    fit_ctx *x = (fit_ctx *)vctx;
    const bn_fresnel_truth *t = x->t;
    for (int i = 0; i < t->samples; i++) {
        double mu = mu_at(t, i), xx = 1.0 - mu, x2 = xx * xx;
        x->g[i] = mu * pow(xx, alpha);
        x->r[i] = x->f0 + (1.0 - x->f0) * x2 * x2 * xx - t->F[x->c][i];
    }
    double e;
    x->best_a = best_dip_a(x, &e);
    return e;
}

/* Rational: for a given log t, the base is R(mu; f0, t) (a = 0) and the dip
 * coefficient a is the convex inner problem. */
static double rational_err_logt(double logt, const void *vctx)
{
    fit_ctx *x = (fit_ctx *)vctx;
    const bn_fresnel_truth *t = x->t;
    double tt = exp(logt);
    for (int i = 0; i < t->samples; i++) {
        double mu = mu_at(t, i), xx = 1.0 - mu, x2 = xx * xx;
        x->g[i] = mu * BN_RATIONAL_DIP_POW(xx, x2);
        x->r[i] = bn_fresnel_rational_d(x->f0, tt, 0.0, mu) - t->F[x->c][i];
    }
    double e;
    x->best_a = best_dip_a(x, &e);
    return e;
}

static double max_err_channel(const bn_fresnel_model *m, const bn_fresnel_truth *t, int c)
{
    double mx = 0.0;
    for (int i = 0; i < t->samples; i++) {
        double d = fabs(bn_fresnel_model_eval_d(m, c, mu_at(t, i)) - t->F[c][i]);
        if (!(d <= mx))
            mx = isnan(d) ? INFINITY : d;
    }
    return mx;
}

typedef struct one_param_ctx {
    const bn_fresnel_truth *t;
    int c;
    bn_fresnel_model *m;
} one_param_ctx;

/* A physical conductor cannot reach F0 >= 1 (an out-of-gamut truth); its
 * reflectivity is capped at 0.999 there (k stays finite, below ~100). */
static double conductor_r(double f0) { return f0 < 0.999 ? f0 : 0.999; }

static double conductor_err_g(double g, const void *vctx)
{
    const one_param_ctx *x = vctx;
    bn_gulbrandsen_to_nk(conductor_r(x->t->f0[x->c]), g, &x->m->n[x->c], &x->m->k[x->c]);
    return max_err_channel(x->m, x->t, x->c);
}

static double schlick_d(double f0, double mu)
{
    double x = 1.0 - mu, x2 = x * x;
    return f0 + (1.0 - f0) * x2 * x2 * x;
}

void bn_fresnel_fit(const bn_fresnel_truth *t, bn_fresnel_fit_method method, bn_fresnel_model *out)
{
    memset(out, 0, sizeof *out);
    for (int c = 0; c < 3; c++)
        out->f0[c] = t->f0[c];
    const double mu_bar = 1.0 / 7.0;
    double T_bar[3];
    bn_fresnel_truth_eval(t, mu_bar, T_bar);

    switch (method) {
    case BN_FIT_SCHLICK:
        out->kind = BN_FRESNEL_SCHLICK;
        break;
    case BN_FIT_F82_TINT:
        out->kind = BN_FRESNEL_F82_TINT;
        for (int c = 0; c < 3; c++)
            out->tint[c] = T_bar[c] / schlick_d(t->f0[c], mu_bar);
        break;
    case BN_FIT_LAZANYI_ALPHA6:
        out->kind = BN_FRESNEL_LAZANYI;
        for (int c = 0; c < 3; c++) {
            out->alpha[c] = 6.0;
            out->a[c] = (schlick_d(t->f0[c], mu_bar) - T_bar[c]) / (mu_bar * pow(1.0 - mu_bar, 6.0));
        }
        break;
    case BN_FIT_LAZANYI_MINIMAX:
    case BN_FIT_RATIONAL: {
        int lz = method == BN_FIT_LAZANYI_MINIMAX;
        double *g = bn_calloc_array((size_t)t->samples, sizeof(double));
        double *r = bn_calloc_array((size_t)t->samples, sizeof(double));
        if (!g || !r) { /* out of memory: the closed-form alpha = 6 construction */
            free(g);
            free(r);
            bn_fresnel_fit(t, BN_FIT_LAZANYI_ALPHA6, out);
            return;
        }
        out->kind = lz ? BN_FRESNEL_LAZANYI : BN_FRESNEL_RATIONAL;
        double grid[81];
        int ng;
        if (lz) {
            ng = 64;
            for (int i = 0; i < ng; i++)
                grid[i] = 0.25 + 0.25 * i; /* alpha in [0.25, 16] */
        } else {
            ng = 81;
            for (int i = 0; i < ng; i++)
                grid[i] = log(1.0) + (log(1e6) - log(1.0)) * i / (ng - 1); /* log t */
        }
        double (*err_fn)(double, const void *) = lz ? lazanyi_err_alpha : rational_err_logt;
        for (int c = 0; c < 3; c++) {
            fit_ctx x = {t, c, t->f0[c], g, r, 0.0};
            double e;
            double p = scan_refine(err_fn, &x, grid, ng, &e);
            err_fn(p, &x); /* recompute a at the chosen outer parameter */
            if (lz)
                out->alpha[c] = p;
            else
                out->t[c] = exp(p);
            out->a[c] = x.best_a;
        }
        free(g);
        free(r);
        break;
    }
    case BN_FIT_LUT:
        out->kind = BN_FRESNEL_LUT;
        out->lut_size = BN_FRESNEL_LUT_SIZE;
        for (int i = 0; i < BN_FRESNEL_LUT_SIZE; i++) {
            double u = (double)i / (BN_FRESNEL_LUT_SIZE - 1), rgb[3];
            bn_fresnel_truth_eval(t, u * u, rgb);
            for (int c = 0; c < 3; c++)
                out->lut[c][i] = rgb[c];
        }
        break;
    case BN_FIT_CONDUCTOR: {
        out->kind = BN_FRESNEL_CONDUCTOR;
        double grid[51];
        for (int i = 0; i < 51; i++)
            grid[i] = i / 50.0;
        for (int c = 0; c < 3; c++) {
            one_param_ctx x = {t, c, out};
            double e;
            double g = scan_refine(conductor_err_g, &x, grid, 51, &e);
            bn_gulbrandsen_to_nk(conductor_r(t->f0[c]), g, &out->n[c], &out->k[c]);
        }
        break;
    }
    default:
        out->kind = BN_FRESNEL_SCHLICK;
        break;
    }
}

void bn_fresnel_fit_budget(const bn_fresnel_truth *t, double budget, bn_fresnel_model *out,
                           bn_fresnel_error *e, int *met)
{
    static const bn_fresnel_fit_method order[] = {
        BN_FIT_SCHLICK, BN_FIT_LAZANYI_ALPHA6, BN_FIT_RATIONAL, BN_FIT_LAZANYI_MINIMAX, BN_FIT_LUT,
    };
    int n = (int)(sizeof order / sizeof order[0]);
    for (int i = 0; i < n; i++) {
        bn_fresnel_fit(t, order[i], out);
        bn_fresnel_model_error(out, t, e);
        if (e->max_all <= budget) {
            *met = 1;
            return;
        }
    }
    *met = 0;
}

void bn_fresnel_nk_from_base_color(const double base_color[3], double edge_tint, double n[3], double k[3])
{
    for (int c = 0; c < 3; c++)
        bn_gulbrandsen_to_nk(base_color[c], edge_tint, &n[c], &k[c]);
}
