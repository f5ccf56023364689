/* fresnel_study.c: fit every Fresnel model to every measured metal. */
#include "bn/bn_bench.h"

#include <stdio.h>
#include <string.h>

#include "bn/bn_fresnel.h"

bn_result bn_fresnel_study_run(bn_fresnel_study *st, const char *data_dir, int samples, double budget,
                               bn_error *err)
{
    memset(st, 0, sizeof *st);
    st->samples = samples;
    st->budget = budget;
    bn_result r = bn_spectral_rgb_load_dir(data_dir, &st->rgb, err);
    if (r != BN_OK)
        return r;
    r = bn_metals_load_all(data_dir, st->metals, err);
    if (r != BN_OK) {
        bn_spectral_rgb_free(&st->rgb);
        return r;
    }
    for (int i = 0; i < BN_METAL_COUNT; i++) {
        bn_metal_study *m = &st->s[i];
        r = bn_fresnel_truth_spectral(&st->metals[i], &st->rgb, samples, &m->truth, err);
        if (r != BN_OK) {
            bn_fresnel_study_free(st);
            return r;
        }
        for (int f = 0; f < BN_FIT_METHOD_COUNT; f++) {
            bn_fresnel_fit(&m->truth, (bn_fresnel_fit_method)f, &m->model[f]);
            bn_fresnel_model_error(&m->model[f], &m->truth, &m->error[f]);
        }
        bn_fresnel_fit_budget(&m->truth, budget, &m->budget, &m->budget_error, &m->budget_met);
        const bn_fresnel_model *c = &m->model[BN_FIT_CONDUCTOR];
        for (int ch = 0; ch < 3; ch++) {
            double rr;
            bn_gulbrandsen_from_nk(c->n[ch], c->k[ch], &rr, &m->edge_tint[ch]);
        }
    }
    return BN_OK;
}

void bn_fresnel_study_free(bn_fresnel_study *st)
{
    for (int i = 0; i < BN_METAL_COUNT; i++)
        bn_fresnel_truth_free(&st->s[i].truth);
    bn_metals_free_all(st->metals);
    bn_spectral_rgb_free(&st->rgb);
}

void bn_fresnel_model_params_str(const bn_fresnel_model *m, char *buf, size_t cap)
{
    switch (m->kind) {
    case BN_FRESNEL_SCHLICK:
        snprintf(buf, cap, "-");
        break;
    case BN_FRESNEL_F82_TINT:
        snprintf(buf, cap, "tint=(%.4f,%.4f,%.4f)", m->tint[0], m->tint[1], m->tint[2]);
        break;
    case BN_FRESNEL_LAZANYI:
        snprintf(buf, cap, "a=(%.4f,%.4f,%.4f) alpha=(%.3f,%.3f,%.3f)", m->a[0], m->a[1], m->a[2], m->alpha[0],
                 m->alpha[1], m->alpha[2]);
        break;
    case BN_FRESNEL_RATIONAL:
        snprintf(buf, cap, "t=(%.4g,%.4g,%.4g) a=(%.4f,%.4f,%.4f)", m->t[0], m->t[1], m->t[2], m->a[0], m->a[1],
                 m->a[2]);
        break;
    case BN_FRESNEL_LUT:
        snprintf(buf, cap, "%d entries", m->lut_size);
        break;
    case BN_FRESNEL_CONDUCTOR:
        snprintf(buf, cap, "n=(%.4f,%.4f,%.4f) k=(%.4f,%.4f,%.4f)", m->n[0], m->n[1], m->n[2], m->k[0], m->k[1],
                 m->k[2]);
        break;
    default:
        snprintf(buf, cap, "?");
    }
}
