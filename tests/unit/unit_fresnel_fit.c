/* unit_fresnel_fit.c: spectral truth and the fits on the shipped measured data.
 * These are deterministic properties of the fitters on data/: if a fitter or
 * the colorimetry regresses, a bound below breaks. The bounds are the ones
 * docs/fresnel.md states (and `burnish bench fresnel` measures). */
#include <stdlib.h>

#include "bn/bn_fresnel.h"
#include "bn/bn_fresnel_fit.h"
#include "bn_test.h"

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(void)
{
    bn_spectral_rgb rgb;
    bn_metal metals[BN_METAL_COUNT];
    bn_error err;
    if (bn_spectral_rgb_load_dir(BN_TEST_DATA_DIR, &rgb, &err) != BN_OK ||
        bn_metals_load_all(BN_TEST_DATA_DIR, metals, &err) != BN_OK) {
        fprintf(stderr, "load: %s\n", err.msg);
        return 1;
    }
    double tints[BN_METAL_COUNT * 3];
    for (int i = 0; i < BN_METAL_COUNT; i++) {
        const char *sym = metals[i].info->symbol;
        bn_fresnel_truth t;
        if (bn_fresnel_truth_spectral(&metals[i], &rgb, BN_FRESNEL_DEFAULT_SAMPLES, &t, &err) != BN_OK) {
            CHECK_MSG(0, "%s: %s", sym, err.msg);
            continue;
        }
        /* At grazing incidence every wavelength reflects fully: the truth is
         * the white point, (1, 1, 1) within the colorimetry's 1e-4. */
        for (int c = 0; c < 3; c++)
            CHECK_NEAR(t.F[c][0], 1.0, 1e-4);
        bn_fresnel_model m;
        bn_fresnel_error e;
        /* The error budget 0.005 is met (LUT or better). */
        int met;
        bn_fresnel_fit_budget(&t, 0.005, &m, &e, &met);
        CHECK_MSG(met && e.max_all <= 0.005, "%s: budget 0.005 not met (%s, %.5f)", sym, bn_fresnel_kind_name(m.kind),
                  e.max_all);
        /* LUT: the accuracy ceiling, <= 0.001. */
        bn_fresnel_fit(&t, BN_FIT_LUT, &m);
        bn_fresnel_model_error(&m, &t, &e);
        CHECK_MSG(e.max_all <= 0.001, "%s: lut %.5f", sym, e.max_all);
        /* Lazanyi minimax: <= 0.019 for every metal (a, alpha in range). */
        bn_fresnel_fit(&t, BN_FIT_LAZANYI_MINIMAX, &m);
        bn_fresnel_model_error(&m, &t, &e);
        CHECK_MSG(e.max_all <= 0.019, "%s: lazanyi minimax %.5f", sym, e.max_all);
        for (int c = 0; c < 3; c++)
            CHECK(m.alpha[c] >= 0.25 && m.alpha[c] <= 16.0 && isfinite(m.a[c]));
        /* Rational (the project's model): <= 0.003 for every metal. */
        bn_fresnel_fit(&t, BN_FIT_RATIONAL, &m);
        bn_fresnel_model_error(&m, &t, &e);
        CHECK_MSG(e.max_all <= 0.003, "%s: rational %.5f", sym, e.max_all);
        for (int c = 0; c < 3; c++)
            CHECK(m.t[c] >= 1.0 && m.t[c] <= 1e6 && isfinite(m.a[c]));
        /* The fitted minimax models never do worse than plain Schlick. */
        bn_fresnel_model s;
        bn_fresnel_error es;
        bn_fresnel_fit(&t, BN_FIT_SCHLICK, &s);
        bn_fresnel_model_error(&s, &t, &es);
        CHECK(e.max_all <= es.max_all);
        /* Effective n, k: physical (n > 0, k >= 0); their edge tints. */
        bn_fresnel_fit(&t, BN_FIT_CONDUCTOR, &m);
        for (int c = 0; c < 3; c++) {
            CHECK(m.n[c] > 0 && m.k[c] >= 0 && isfinite(m.n[c]) && isfinite(m.k[c]));
            double r;
            bn_gulbrandsen_from_nk(m.n[c], m.k[c], &r, &tints[3 * i + c]);
        }
        bn_fresnel_truth_free(&t);
    }
    /* The documented default edge tint is the median of the measured ones. */
    qsort(tints, BN_METAL_COUNT * 3, sizeof(double), cmp);
    double median = 0.5 * (tints[BN_METAL_COUNT * 3 / 2 - 1] + tints[BN_METAL_COUNT * 3 / 2]);
    printf("median edge tint of the 48 channels: %.4f\n", median);
    CHECK_NEAR(BN_GULBRANDSEN_DEFAULT_EDGE_TINT, median, 0.05);

    /* Per-channel n, k truths reject non-physical input. */
    bn_fresnel_truth t;
    double n_bad[3] = {1.0, -1.0, 1.0}, k_ok[3] = {1.0, 1.0, 1.0};
    CHECK(bn_fresnel_truth_nk(n_bad, k_ok, 100, &t, &err) == BN_ERR_INVALID);
    double n_nan[3] = {1.0, NAN, 1.0};
    CHECK(bn_fresnel_truth_nk(n_nan, k_ok, 100, &t, &err) == BN_ERR_INVALID);
    CHECK(bn_fresnel_truth_nk(k_ok, k_ok, 1, &t, &err) == BN_ERR_INVALID_ARG);

    bn_metals_free_all(metals);
    bn_spectral_rgb_free(&rgb);
    return bn_test_report("unit_fresnel_fit");
}
