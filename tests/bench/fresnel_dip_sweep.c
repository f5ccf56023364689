/* fresnel_dip_sweep.c: worst-case error of the rational Fresnel model over the
 * 16 measured metals for one dip exponent (BN_RATIONAL_DIP_EXP, set per
 * build). tests/bench/CMakeLists.txt builds one executable per exponent 1..6;
 * this is how the exponent 3 of bn_fresnel.h was chosen. */
#include <stdio.h>

#include "bn/bn_fresnel.h"
#include "bn/bn_fresnel_fit.h"

int main(void)
{
    bn_spectral_rgb rgb;
    bn_metal m[BN_METAL_COUNT];
    bn_error err;
    if (bn_spectral_rgb_load_dir(BN_TEST_DATA_DIR, &rgb, &err) != BN_OK ||
        bn_metals_load_all(BN_TEST_DATA_DIR, m, &err) != BN_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    double worst = 0.0;
    const char *where = "";
    for (int i = 0; i < BN_METAL_COUNT; i++) {
        bn_fresnel_truth t;
        if (bn_fresnel_truth_spectral(&m[i], &rgb, BN_FRESNEL_DEFAULT_SAMPLES, &t, &err) != BN_OK)
            return 1;
        bn_fresnel_model md;
        bn_fresnel_error e;
        bn_fresnel_fit(&t, BN_FIT_RATIONAL, &md);
        bn_fresnel_model_error(&md, &t, &e);
        if (e.max_all > worst) {
            worst = e.max_all;
            where = m[i].info->symbol;
        }
        bn_fresnel_truth_free(&t);
    }
    printf("rational, dip mu (1-mu)^%d: worst max error over 16 metals %.5f (%s)\n", BN_RATIONAL_DIP_EXP, worst, where);
    bn_metals_free_all(m);
    bn_spectral_rgb_free(&rgb);
    return 0;
}
