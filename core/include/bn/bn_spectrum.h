/* bn_spectrum.h: spectral reflectance -> CIE XYZ -> linear sRGB (Rec. 709).
 *
 * Colorimetry: the CIE 1931 2-degree observer and CIE illuminant D65, both read
 * at run time from the CIE's own tables (data/cie/, CC BY-SA 4.0), summed at
 * their native 1 nm spacing over the wavelengths both tables cover (360-830 nm).
 *
 *   XYZ = sum_l S(l) cmf(l) R(l) / sum_l S(l) ybar(l)      (white has Y = 1)
 *   RGB = M XYZ
 *
 * M is the XYZ -> linear RGB matrix built in double precision from the
 * Rec. 709 / sRGB primaries R (0.64, 0.33), G (0.30, 0.60), B (0.15, 0.06) and
 * the white point of the tabulated D65 itself (x, y = 0.312727, 0.329023 from
 * these tables; IEC 61966-2-1 rounds it to 0.3127, 0.3290). With the rounded
 * white a perfect reflector would map to (1.00016, 0.99998, 0.99976); with the
 * tables' own white it maps to (1, 1, 1), which is what Hoffman's method asks
 * for. M agrees with the standard's 4-decimal matrix to within 1e-3 per
 * element (tests/unit/unit_spectrum.c). Because the product is linear in R(l), it is
 * precomputed as three weight vectors: RGB_c = sum_l w_c(l) R(l).
 */
#ifndef BN_SPECTRUM_H
#define BN_SPECTRUM_H

#include "bn/bn_error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct bn_spectral_rgb {
    int lambda0;             /* first wavelength of the weights, nm */
    int count;               /* number of 1 nm samples */
    double *w[3];            /* w[c][i]: weight of R(lambda0 + i) in channel c */
    double xyz_to_rgb[3][3]; /* row-major: rgb[r] = sum_c m[r][c] xyz[c] */
    double white_xyz[3];     /* XYZ of a perfect reflector under the tables */
} bn_spectral_rgb;

/* Load the observer (header "wavelength_nm,xbar,ybar,zbar") and illuminant
 * (header "wavelength_nm,relative_power") tables, both at integer 1 nm steps. */
bn_result bn_spectral_rgb_load(const char *cmf_csv, const char *illuminant_csv, bn_spectral_rgb *out,
                               bn_error *err);

/* Same, from <data_dir>/cie/cie1931_2deg.csv and <data_dir>/cie/d65.csv. */
bn_result bn_spectral_rgb_load_dir(const char *data_dir, bn_spectral_rgb *out, bn_error *err);

void bn_spectral_rgb_free(bn_spectral_rgb *s);

/* RGB of a reflectance given at the weights' wavelengths (count values). */
void bn_spectral_to_rgb(const bn_spectral_rgb *s, const double *reflectance, double rgb[3]);

/* XYZ -> linear RGB matrix from chromaticities of R, G, B and white (x, y). */
void bn_rgb_matrix_from_primaries(const double xy_r[2], const double xy_g[2], const double xy_b[2],
                                  const double xy_w[2], double xyz_to_rgb[3][3]);

#ifdef __cplusplus
}
#endif
#endif
