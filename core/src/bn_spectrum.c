/* bn_spectrum.c: CIE 1931 2-degree observer x D65 -> linear sRGB weights. */
#include "bn/bn_spectrum.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_csv.h"

static void invert3(const double a[3][3], double out[3][3])
{
    double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                 a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                 a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    double s = 1.0 / det;
    out[0][0] = (a[1][1] * a[2][2] - a[1][2] * a[2][1]) * s;
    out[0][1] = (a[0][2] * a[2][1] - a[0][1] * a[2][2]) * s;
    out[0][2] = (a[0][1] * a[1][2] - a[0][2] * a[1][1]) * s;
    out[1][0] = (a[1][2] * a[2][0] - a[1][0] * a[2][2]) * s;
    out[1][1] = (a[0][0] * a[2][2] - a[0][2] * a[2][0]) * s;
    out[1][2] = (a[0][2] * a[1][0] - a[0][0] * a[1][2]) * s;
    out[2][0] = (a[1][0] * a[2][1] - a[1][1] * a[2][0]) * s;
    out[2][1] = (a[0][1] * a[2][0] - a[0][0] * a[2][1]) * s;
    out[2][2] = (a[0][0] * a[1][1] - a[0][1] * a[1][0]) * s;
}

void bn_rgb_matrix_from_primaries(const double xy_r[2], const double xy_g[2], const double xy_b[2],
                                  const double xy_w[2], double xyz_to_rgb[3][3])
{
    /* Columns of the RGB -> XYZ matrix are the primaries' XYZ (Y = 1) scaled
     * so that RGB (1,1,1) maps to the white's XYZ (Y = 1). */
    const double *xy[3] = {xy_r, xy_g, xy_b};
    double p[3][3];
    for (int c = 0; c < 3; c++) {
        p[0][c] = xy[c][0] / xy[c][1];
        p[1][c] = 1.0;
        p[2][c] = (1.0 - xy[c][0] - xy[c][1]) / xy[c][1];
    }
    double w[3] = {xy_w[0] / xy_w[1], 1.0, (1.0 - xy_w[0] - xy_w[1]) / xy_w[1]};
    double pinv[3][3];
    invert3(p, pinv);
    double scale[3];
    for (int r = 0; r < 3; r++)
        scale[r] = pinv[r][0] * w[0] + pinv[r][1] * w[1] + pinv[r][2] * w[2];
    double m[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            m[r][c] = p[r][c] * scale[c];
    invert3(m, xyz_to_rgb);
}

/* Index the rows of a table by integer wavelength; checks 1 nm steps. */
static bn_result check_1nm(const bn_csv_table *t, const char *path, bn_error *err)
{
    if (t->rows < 2)
        return bn_error_set(err, BN_ERR_INVALID, "%s: needs at least two rows", path);
    for (size_t i = 0; i < t->rows; i++) {
        double l = t->values[i * t->cols];
        double expect = t->values[0] + (double)i;
        if (l != floor(l) || l != expect)
            return bn_error_set(err, BN_ERR_INVALID, "%s:%d:1: wavelengths must be integers 1 nm apart (expected %g)",
                                path, t->lines[i], expect);
        for (size_t c = 1; c < t->cols; c++)
            if (t->values[i * t->cols + c] < 0.0)
                return bn_error_set(err, BN_ERR_INVALID, "%s:%d: column %zu: negative value", path, t->lines[i], c + 1);
    }
    return BN_OK;
}

bn_result bn_spectral_rgb_load(const char *cmf_csv, const char *illuminant_csv, bn_spectral_rgb *out,
                               bn_error *err)
{
    memset(out, 0, sizeof *out);
    bn_csv_table cmf, ill;
    bn_result r = bn_csv_load(cmf_csv, "wavelength_nm,xbar,ybar,zbar", &cmf, err);
    if (r != BN_OK)
        return r;
    r = bn_csv_load(illuminant_csv, "wavelength_nm,relative_power", &ill, err);
    if (r != BN_OK) {
        bn_csv_free(&cmf);
        return r;
    }
    if ((r = check_1nm(&cmf, cmf_csv, err)) != BN_OK || (r = check_1nm(&ill, illuminant_csv, err)) != BN_OK)
        goto done;

    int c0 = (int)cmf.values[0], c1 = c0 + (int)cmf.rows - 1;
    int i0 = (int)ill.values[0], i1 = i0 + (int)ill.rows - 1;
    int l0 = c0 > i0 ? c0 : i0, l1 = c1 < i1 ? c1 : i1;
    if (l1 - l0 < 100) {
        r = bn_error_set(err, BN_ERR_INVALID, "%s, %s: the tables share fewer than 100 nm", cmf_csv, illuminant_csv);
        goto done;
    }
    out->lambda0 = l0;
    out->count = l1 - l0 + 1;
    for (int c = 0; c < 3; c++) {
        out->w[c] = calloc((size_t)out->count, sizeof(double));
        if (!out->w[c]) {
            r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
            goto done;
        }
    }
    /* XYZ of a perfect reflector (Y = 1) from the tables themselves. */
    double norm = 0.0;
    for (int l = l0; l <= l1; l++)
        norm += ill.values[(size_t)(l - i0) * ill.cols + 1] * cmf.values[(size_t)(l - c0) * cmf.cols + 2];
    double (*xyz)[3] = calloc((size_t)out->count, sizeof *xyz);
    if (!xyz) {
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        goto done;
    }
    for (int c = 0; c < 3; c++)
        out->white_xyz[c] = 0.0;
    for (int l = l0; l <= l1; l++) {
        const double *cr = cmf.values + (size_t)(l - c0) * cmf.cols;
        double s = ill.values[(size_t)(l - i0) * ill.cols + 1] / norm;
        for (int c = 0; c < 3; c++) {
            xyz[l - l0][c] = s * cr[1 + c];
            out->white_xyz[c] += xyz[l - l0][c];
        }
    }
    /* Rec. 709 primaries; the white is the tables' own D65 (x, y), so a
     * perfect reflector maps to RGB (1, 1, 1). */
    static const double xy_r[2] = {0.64, 0.33}, xy_g[2] = {0.30, 0.60}, xy_b[2] = {0.15, 0.06};
    double wsum = out->white_xyz[0] + out->white_xyz[1] + out->white_xyz[2];
    double xy_w[2] = {out->white_xyz[0] / wsum, out->white_xyz[1] / wsum};
    bn_rgb_matrix_from_primaries(xy_r, xy_g, xy_b, xy_w, out->xyz_to_rgb);
    for (int i = 0; i < out->count; i++)
        for (int c = 0; c < 3; c++)
            out->w[c][i] = out->xyz_to_rgb[c][0] * xyz[i][0] + out->xyz_to_rgb[c][1] * xyz[i][1] +
                           out->xyz_to_rgb[c][2] * xyz[i][2];
    free(xyz);
    r = BN_OK;
done:
    bn_csv_free(&cmf);
    bn_csv_free(&ill);
    if (r != BN_OK)
        bn_spectral_rgb_free(out);
    return r;
}

bn_result bn_spectral_rgb_load_dir(const char *data_dir, bn_spectral_rgb *out, bn_error *err)
{
    char a[4096], b[4096];
    snprintf(a, sizeof a, "%s/cie/cie1931_2deg.csv", data_dir);
    snprintf(b, sizeof b, "%s/cie/d65.csv", data_dir);
    return bn_spectral_rgb_load(a, b, out, err);
}

void bn_spectral_rgb_free(bn_spectral_rgb *s)
{
    if (!s)
        return;
    for (int c = 0; c < 3; c++)
        free(s->w[c]);
    memset(s, 0, sizeof *s);
}

void bn_spectral_to_rgb(const bn_spectral_rgb *s, const double *reflectance, double rgb[3])
{
    for (int c = 0; c < 3; c++) {
        double acc = 0.0;
        for (int i = 0; i < s->count; i++)
            acc += s->w[c][i] * reflectance[i];
        rgb[c] = acc;
    }
}
