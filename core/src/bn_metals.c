/* bn_metals.c: load and interpolate the measured n, k tables. */
#include "bn/bn_metals.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_csv.h"

static const bn_metal_info catalog[BN_METAL_COUNT] = {
    {"Ag", "silver", "Johnson & Christy 1972"},
    {"Al", "aluminium", "Rakic 1995"},
    {"Au", "gold", "Johnson & Christy 1972"},
    {"Co", "cobalt", "Johnson & Christy 1974"},
    {"Cr", "chromium", "Johnson & Christy 1974"},
    {"Cu", "copper", "Johnson & Christy 1972"},
    {"Fe", "iron", "Johnson & Christy 1974"},
    {"Mo", "molybdenum", "Kirillova et al. 1971"},
    {"Ni", "nickel", "Johnson & Christy 1974"},
    {"Pb", "lead", "Mathewson & Myers 1971"},
    {"Pd", "palladium", "Johnson & Christy 1974"},
    {"Pt", "platinum", "Tselin et al. 2024"},
    {"Ti", "titanium", "Johnson & Christy 1974"},
    {"V", "vanadium", "Johnson & Christy 1974"},
    {"W", "tungsten", "Weaver et al. 1975"},
    {"Zn", "zinc", "Werner et al. 2009"},
};

const bn_metal_info *bn_metal_catalog(void) { return catalog; }

int bn_metal_find(const char *symbol)
{
    for (int i = 0; i < BN_METAL_COUNT; i++)
        if (strcmp(catalog[i].symbol, symbol) == 0)
            return i;
    return -1;
}

bn_result bn_metal_load(const char *path, bn_metal *out, bn_error *err)
{
    memset(out, 0, sizeof *out);
    bn_csv_table t;
    bn_result r = bn_csv_load(path, "wavelength_nm,n,k", &t, err);
    if (r != BN_OK)
        return r;
    if (t.rows < 2) {
        bn_csv_free(&t);
        return bn_error_set(err, BN_ERR_INVALID, "%s: needs at least two rows of data", path);
    }
    for (size_t i = 0; i < t.rows; i++) {
        const double *row = t.values + i * 3;
        if (i > 0 && !(row[0] > row[-3])) {
            r = bn_error_set(err, BN_ERR_INVALID, "%s:%d:1: wavelength %g is not greater than the previous row's %g",
                             path, t.lines[i], row[0], row[-3]);
            break;
        }
        if (!(row[0] > 0.0)) {
            r = bn_error_set(err, BN_ERR_INVALID, "%s:%d: column 1: wavelength must be > 0", path, t.lines[i]);
            break;
        }
        if (!(row[1] > 0.0)) {
            r = bn_error_set(err, BN_ERR_INVALID, "%s:%d: column 2: n must be > 0", path, t.lines[i]);
            break;
        }
        if (!(row[2] >= 0.0)) {
            r = bn_error_set(err, BN_ERR_INVALID, "%s:%d: column 3: k must be >= 0", path, t.lines[i]);
            break;
        }
    }
    if (r != BN_OK) {
        bn_csv_free(&t);
        return r;
    }
    out->count = t.rows;
    out->wavelength_nm = malloc(t.rows * sizeof(double));
    out->n = malloc(t.rows * sizeof(double));
    out->k = malloc(t.rows * sizeof(double));
    if (!out->wavelength_nm || !out->n || !out->k) {
        bn_csv_free(&t);
        bn_metal_free(out);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", path);
    }
    for (size_t i = 0; i < t.rows; i++) {
        out->wavelength_nm[i] = t.values[i * 3];
        out->n[i] = t.values[i * 3 + 1];
        out->k[i] = t.values[i * 3 + 2];
    }
    bn_csv_free(&t);
    return BN_OK;
}

bn_result bn_metals_load_all(const char *data_dir, bn_metal out[BN_METAL_COUNT], bn_error *err)
{
    memset(out, 0, sizeof(bn_metal) * BN_METAL_COUNT);
    for (int i = 0; i < BN_METAL_COUNT; i++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/metals/%s.csv", data_dir, catalog[i].symbol);
        bn_result r = bn_metal_load(path, &out[i], err);
        if (r != BN_OK) {
            bn_metals_free_all(out);
            return r;
        }
        out[i].info = &catalog[i];
    }
    return BN_OK;
}

void bn_metal_free(bn_metal *m)
{
    if (!m)
        return;
    free(m->wavelength_nm);
    free(m->n);
    free(m->k);
    memset(m, 0, sizeof *m);
}

void bn_metals_free_all(bn_metal m[BN_METAL_COUNT])
{
    for (int i = 0; i < BN_METAL_COUNT; i++)
        bn_metal_free(&m[i]);
}

bn_result bn_metal_nk(const bn_metal *m, double wl, double *n, double *k)
{
    if (!(wl >= m->wavelength_nm[0] && wl <= m->wavelength_nm[m->count - 1]))
        return BN_ERR_INVALID;
    size_t lo = 0, hi = m->count - 1;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (m->wavelength_nm[mid] <= wl)
            lo = mid;
        else
            hi = mid;
    }
    double t = (wl - m->wavelength_nm[lo]) / (m->wavelength_nm[hi] - m->wavelength_nm[lo]);
    *n = m->n[lo] + (m->n[hi] - m->n[lo]) * t;
    *k = m->k[lo] + (m->k[hi] - m->k[lo]) * t;
    return BN_OK;
}
