/* bn_metals.h: the measured complex refractive indices (n, k) of 16 metals.
 *
 * Tables are read at run time from <data_dir>/metals/<Symbol>.csv (header
 * "wavelength_nm,n,k", as published by refractiveindex.info; sources in
 * data/metals/SOURCES.md). Values between rows are linearly interpolated in
 * wavelength, n and k independently (as data/metals/rgb.csv was made).
 */
#ifndef BN_METALS_H
#define BN_METALS_H

#include <stddef.h>

#include "bn/bn_error.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { BN_METAL_COUNT = 16 };

typedef struct bn_metal_info {
    const char *symbol; /* "Au" */
    const char *name;   /* "gold" */
    const char *dataset;/* "Johnson & Christy 1972" */
} bn_metal_info;

/* The 16 metals in the order the tools list them (alphabetical by symbol). */
const bn_metal_info *bn_metal_catalog(void);

/* Index of a symbol in the catalog (case-sensitive, "Au"), or -1. */
int bn_metal_find(const char *symbol);

typedef struct bn_metal {
    const bn_metal_info *info;
    size_t count;
    double *wavelength_nm; /* strictly increasing */
    double *n;             /* > 0 */
    double *k;             /* >= 0 */
} bn_metal;

/* Load one table. Checks: header, finite numbers, strictly increasing
 * wavelengths, n > 0, k >= 0, at least two rows. */
bn_result bn_metal_load(const char *path, bn_metal *out, bn_error *err);

/* Load every metal of the catalog from <data_dir>/metals/. */
bn_result bn_metals_load_all(const char *data_dir, bn_metal out[BN_METAL_COUNT], bn_error *err);

void bn_metal_free(bn_metal *m);
void bn_metals_free_all(bn_metal m[BN_METAL_COUNT]);

/* n, k at a wavelength (linear interpolation); BN_ERR_INVALID outside the table. */
bn_result bn_metal_nk(const bn_metal *m, double wavelength_nm, double *n, double *k);

#ifdef __cplusplus
}
#endif
#endif
