/* bn_bake_visibility.h: how the static radiance (scn_radiance_eval) tests
 * the visibility of the virtual point lights. Defined here, below the baker
 * and the reference renderer, because both evaluate the same radiance;
 * bn/bn_bake.h includes it. */
#ifndef BN_BAKE_VISIBILITY_H
#define BN_BAKE_VISIBILITY_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum bn_bake_visibility {
    BN_VIS_RUSSIAN_ROULETTE = 0, /* (default) trace VPL j with probability min(1, c_j / (tau C)), weight 1/p (unbiased) */
    BN_VIS_WARD = 1,      /* Ward 1991 adaptive shadow testing: trace the largest unshadowed
                             contributions until the untested rest is below tau x the tested
                             total; scale the rest by the tested visibility ratio (biased, bounded) */
    BN_VIS_FULL = 2       /* a shadow ray for every VPL (the reference) */
} bn_bake_visibility;

#ifdef __cplusplus
}
#endif
#endif
