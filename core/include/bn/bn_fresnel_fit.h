/* bn_fresnel_fit.h: spectral truth curves, fitted Fresnel models, error budgets.
 *
 * Truth (Hoffman's method, "Fresnel Equations Considered Harmful", 2019): for
 * each metal, F_rgb(mu) = sum over 1 nm wavelengths of the exact conductor
 * Fresnel at the measured n(l), k(l), weighted by CIE 1931 x D65 and converted
 * to linear sRGB (bn_spectrum.h). The truth is not clipped: it can leave the
 * sRGB gamut (gold's red F0 is about 1.04).
 *
 * A bn_fresnel_model holds one fitted model for the three channels. Fitting:
 *   schlick          F0 = truth(1)
 *   f82tint          OpenPBR: tint = truth(1/7) / schlick(1/7)
 *   lazanyi_alpha6   alpha = 6, a matched at mu = 1/7 (Hoffman's F82 construction)
 *   lazanyi_minimax  (a, alpha) minimizing the max abs error over mu (a may be < 0)
 *   rational         t minimizing the max abs error (bn_fresnel_rational_*)
 *   lut              truth sampled at BN_FRESNEL_LUT_SIZE nodes mu = (i/(N-1))^2
 *   conductor        exact Fresnel with effective n, k: F0 fixed, Gulbrandsen
 *                    edge tint g minimizing the max abs error
 * Every error is the absolute difference to the truth, over `samples` values
 * of mu uniform in [0, 1], evaluated with the float (runtime) form.
 */
#ifndef BN_FRESNEL_FIT_H
#define BN_FRESNEL_FIT_H

#include "bn/bn_error.h"
#include "bn/bn_metals.h"
#include "bn/bn_spectrum.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { BN_FRESNEL_LUT_SIZE = 64, BN_FRESNEL_DEFAULT_SAMPLES = 2049 };

typedef enum bn_fresnel_kind {
    BN_FRESNEL_INVALID = 0,
    BN_FRESNEL_SCHLICK,
    BN_FRESNEL_F82_TINT,
    BN_FRESNEL_LAZANYI,
    BN_FRESNEL_RATIONAL,
    BN_FRESNEL_LUT,
    BN_FRESNEL_CONDUCTOR,
    BN_FRESNEL_KIND_COUNT
} bn_fresnel_kind;

/* "schlick", "f82tint", "lazanyi", "rational", "lut", "conductor". */
const char *bn_fresnel_kind_name(bn_fresnel_kind k);
bn_fresnel_kind bn_fresnel_kind_from_name(const char *name);

typedef struct bn_fresnel_model {
    bn_fresnel_kind kind;
    double f0[3];                       /* every kind but conductor (which derives it) */
    double a[3], alpha[3];              /* lazanyi */
    double tint[3];                     /* f82tint */
    double t[3];                        /* rational */
    double n[3], k[3];                  /* conductor */
    int lut_size;                       /* lut */
    double lut[3][BN_FRESNEL_LUT_SIZE];
} bn_fresnel_model;

/* Evaluate one channel (double / float forms of bn_fresnel.h). */
double bn_fresnel_model_eval_d(const bn_fresnel_model *m, int channel, double mu);
float bn_fresnel_model_eval_f(const bn_fresnel_model *m, int channel, float mu);

/* ---- truth ---- */
typedef struct bn_fresnel_truth {
    int samples;        /* mu_i = i / (samples - 1) */
    double *F[3];       /* truth at the samples */
    double f0[3];       /* truth at mu = 1 */
    /* what the truth is computed from */
    int spectral;       /* 1: spectral (n, k per wavelength); 0: n, k per channel */
    int nl;             /* wavelengths (spectral) */
    double *n, *k;      /* n, k per wavelength, or per channel (3) */
    const bn_spectral_rgb *rgb; /* weights (spectral only; not owned) */
} bn_fresnel_truth;

/* Spectral truth of a measured metal. The metal's table must cover the
 * weights' wavelengths. `samples` >= 2 (BN_FRESNEL_DEFAULT_SAMPLES). */
bn_result bn_fresnel_truth_spectral(const bn_metal *metal, const bn_spectral_rgb *rgb, int samples,
                                    bn_fresnel_truth *out, bn_error *err);

/* Truth of a material that only knows per-channel n, k (exact Fresnel per channel). */
bn_result bn_fresnel_truth_nk(const double n[3], const double k[3], int samples, bn_fresnel_truth *out,
                              bn_error *err);

/* Truth at any mu (not only the samples). */
void bn_fresnel_truth_eval(const bn_fresnel_truth *t, double mu, double rgb[3]);

/* Truth at one wavelength (spectral truths only): F(mu) at n(l), k(l). */
double bn_fresnel_truth_at_wavelength(const bn_metal *metal, double wavelength_nm, double mu);

void bn_fresnel_truth_free(bn_fresnel_truth *t);

/* ---- fitting ---- */
typedef enum bn_fresnel_fit_method {
    BN_FIT_SCHLICK = 0,
    BN_FIT_F82_TINT,
    BN_FIT_LAZANYI_ALPHA6,
    BN_FIT_LAZANYI_MINIMAX,
    BN_FIT_RATIONAL,
    BN_FIT_LUT,
    BN_FIT_CONDUCTOR,
    BN_FIT_METHOD_COUNT
} bn_fresnel_fit_method;

/* "schlick", "f82tint", "lazanyi-alpha6", "lazanyi-minimax", "rational", "lut", "conductor". */
const char *bn_fresnel_fit_method_name(bn_fresnel_fit_method m);

typedef struct bn_fresnel_error {
    double max[3], mean[3]; /* per channel */
    double max_all;         /* max over channels */
    double mean_all;        /* mean over channels and samples */
    double argmax_mu[3];    /* where each channel's max error is */
} bn_fresnel_error;

void bn_fresnel_fit(const bn_fresnel_truth *t, bn_fresnel_fit_method method, bn_fresnel_model *out);

/* Errors of a model against the truth at the truth's samples (float path). */
void bn_fresnel_model_error(const bn_fresnel_model *m, const bn_fresnel_truth *t, bn_fresnel_error *e);

/* The cheapest model whose max error is <= budget, trying in this order:
 * schlick, lazanyi-alpha6, rational, lazanyi-minimax, lut (the ALU-only
 * forms by their measured cost, the table last because on the GPU it costs
 * a texture fetch and a per-material table). If none meets the budget the lut
 * is returned and *met is 0. */
void bn_fresnel_fit_budget(const bn_fresnel_truth *t, double budget, bn_fresnel_model *out,
                           bn_fresnel_error *e, int *met);

/* The edge tint assumed for a metal that only has a base colour: 0.8, the
 * median (to one decimal) of the Gulbrandsen edge tints of the effective n, k
 * of the 16 measured metals, 48 channels (`burnish metals --json`, edgeTint;
 * tests/unit/unit_fresnel_fit.c recomputes the median and checks it). Chosen by
 * measurement: docs/BENCHMARKS.md#design-edge-tint. */
#define BN_GULBRANDSEN_DEFAULT_EDGE_TINT 0.8

/* n, k from a base colour (F0) and edge tint with Gulbrandsen's mapping, per channel. */
void bn_fresnel_nk_from_base_color(const double base_color[3], double edge_tint, double n[3], double k[3]);

#ifdef __cplusplus
}
#endif
#endif
