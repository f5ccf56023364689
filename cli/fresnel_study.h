/* fresnel_study.h: every Fresnel model fitted to every measured metal; shared
 * by `burnish metals` and `burnish bench fresnel`. */
#ifndef BN_FRESNEL_STUDY_H
#define BN_FRESNEL_STUDY_H

#include "bn/bn_fresnel_fit.h"
#include "bn/bn_metals.h"
#include "bn/bn_spectrum.h"

typedef struct bn_metal_study {
    bn_fresnel_truth truth;
    bn_fresnel_model model[BN_FIT_METHOD_COUNT];
    bn_fresnel_error error[BN_FIT_METHOD_COUNT];
    bn_fresnel_model budget;     /* bn_fresnel_fit_budget's pick */
    bn_fresnel_error budget_error;
    int budget_met;
    double edge_tint[3];         /* Gulbrandsen g of the effective n, k */
} bn_metal_study;

typedef struct bn_fresnel_study {
    bn_spectral_rgb rgb;
    bn_metal metals[BN_METAL_COUNT];
    bn_metal_study s[BN_METAL_COUNT];
    int samples;
    double budget;
} bn_fresnel_study;

/* Load data from data_dir and fit everything. */
bn_result bn_fresnel_study_run(bn_fresnel_study *st, const char *data_dir, int samples, double budget,
                               bn_error *err);
void bn_fresnel_study_free(bn_fresnel_study *st);

/* Print a model's parameters compactly ("t=(..) a=(..)") into buf. */
void bn_fresnel_model_params_str(const bn_fresnel_model *m, char *buf, size_t cap);

#endif
