/* unit_spectrum.c: CIE 1931 2 deg x D65 -> linear sRGB. */
#include <stdlib.h>

#include "bn/bn_spectrum.h"
#include "bn_test.h"

int main(void)
{
    bn_spectral_rgb s;
    bn_error err;
    if (bn_spectral_rgb_load_dir(BN_TEST_DATA_DIR, &s, &err) != BN_OK) {
        fprintf(stderr, "load: %s\n", err.msg);
        return 1;
    }
    CHECK(s.lambda0 == 360);
    CHECK(s.count == 471);

    double *one = calloc((size_t)s.count, sizeof(double));
    double *zero = calloc((size_t)s.count, sizeof(double));
    for (int i = 0; i < s.count; i++)
        one[i] = 1.0;
    double rgb[3];
    /* A perfect reflector is white: (1, 1, 1) within 1e-4 (the stated bound). */
    bn_spectral_to_rgb(&s, one, rgb);
    for (int c = 0; c < 3; c++)
        CHECK_NEAR(rgb[c], 1.0, 1e-4);
    bn_spectral_to_rgb(&s, zero, rgb);
    for (int c = 0; c < 3; c++)
        CHECK_NEAR(rgb[c], 0.0, 1e-15);

    /* The tables' own D65 white: SOURCES.md gives x = 0.312727, y = 0.329023
     * (plain 1 nm sums); IEC 61966-2-1 rounds to (0.3127, 0.3290). */
    double sum = s.white_xyz[0] + s.white_xyz[1] + s.white_xyz[2];
    CHECK_NEAR(s.white_xyz[1], 1.0, 1e-12);
    CHECK_NEAR(s.white_xyz[0] / sum, 0.312727, 1e-6);
    CHECK_NEAR(s.white_xyz[1] / sum, 0.329023, 1e-6);

    /* The matrix agrees with the IEC 4-decimal XYZ -> sRGB matrix within 1e-3
     * per element (the published decimals differ from the exact inverse by up
     * to 4e-4, and our white differs from the rounded one by 3e-5 in x, y). */
    static const double iec[3][3] = {{3.2406, -1.5372, -0.4986}, {-0.9689, 1.8758, 0.0415}, {0.0557, -0.2040, 1.0570}};
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            CHECK_NEAR(s.xyz_to_rgb[r][c], iec[r][c], 1e-3);

    /* With the rounded IEC white instead, a perfect reflector is off white by
     * about 2e-4: the reason the tables' own white is used. Printed for the docs. */
    static const double xr[2] = {0.64, 0.33}, xg[2] = {0.30, 0.60}, xb[2] = {0.15, 0.06}, xw[2] = {0.3127, 0.3290};
    double m[3][3];
    bn_rgb_matrix_from_primaries(xr, xg, xb, xw, m);
    double w[3];
    for (int r = 0; r < 3; r++)
        w[r] = m[r][0] * s.white_xyz[0] + m[r][1] * s.white_xyz[1] + m[r][2] * s.white_xyz[2];
    printf("perfect reflector with the rounded white (0.3127, 0.3290): (%.5f, %.5f, %.5f)\n", w[0], w[1], w[2]);
    CHECK(fabs(w[0] - 1.0) > 1e-4 || fabs(w[2] - 1.0) > 1e-4);

    /* A bad table is reported with its file and line. */
    bn_spectral_rgb bad;
    bn_result r = bn_spectral_rgb_load(BN_TEST_DATA_DIR "/metals/Ag.csv", BN_TEST_DATA_DIR "/cie/d65.csv", &bad, &err);
    CHECK(r == BN_ERR_PARSE);
    CHECK(strstr(err.msg, "Ag.csv:1:1") != NULL);

    free(one);
    free(zero);
    bn_spectral_rgb_free(&s);
    return bn_test_report("unit_spectrum");
}
