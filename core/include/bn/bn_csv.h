/* bn_csv.h: strict reader for numeric CSV tables (the measured data files).
 *
 * A table is a header line naming the columns, then rows of decimal numbers
 * separated by commas. Blank lines and lines starting with '#' are skipped.
 * Errors name the file, the 1-based line and column, and what was expected.
 */
#ifndef BN_CSV_H
#define BN_CSV_H

#include <stddef.h>

#include "bn/bn_error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct bn_csv_table {
    size_t cols;      /* number of columns (from the header) */
    size_t rows;      /* number of data rows */
    double *values;   /* rows x cols, row-major */
    int *lines;       /* source line of each row (for later error messages) */
} bn_csv_table;

/* Parse CSV text. `header` is the exact expected header ("wavelength_nm,n,k"),
 * or NULL to accept any header (its column count is then used). `name` is
 * used in messages only. Non-finite numbers are errors. */
bn_result bn_csv_parse(const char *text, size_t len, const char *name, const char *header,
                       bn_csv_table *out, bn_error *err);

/* Read a whole file (at most max_bytes) and parse it as above. */
bn_result bn_csv_load(const char *path, const char *header, bn_csv_table *out, bn_error *err);

void bn_csv_free(bn_csv_table *t);

/* Read a whole file into a NUL-terminated buffer (caller frees).
 * Refuses files larger than max_bytes. */
bn_result bn_read_file(const char *path, size_t max_bytes, char **data, size_t *len, bn_error *err);

#ifdef __cplusplus
}
#endif
#endif
