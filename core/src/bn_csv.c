/* bn_csv.c: strict numeric CSV reader with line/column diagnostics. */
#include "bn/bn_csv.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_checked.h"
#include "bn/bn_fs.h"
#include "bn/bn_json.h"

bn_result bn_read_file(const char *path, size_t max_bytes, char **data, size_t *len, bn_error *err)
{
    /* a regular file only, its size checked before it is read (bn_fs.h) */
    uint8_t *d = NULL;
    bn_result r = bn_input_slurp(path, NULL, 1, (uint64_t)max_bytes, &d, len, NULL, err);
    *data = (char *)d;
    return r;
}

/* Parse one decimal number (optional sign, digits, fraction, exponent) from
 * [p, end); returns the end of the number or NULL. Finite values only. */
static const char *parse_number(const char *p, const char *end, double *out)
{
    const char *q = p;
    if (q < end && (*q == '+' || *q == '-'))
        q++;
    int digits = 0;
    while (q < end && *q >= '0' && *q <= '9') { q++; digits++; }
    if (q < end && *q == '.') {
        q++;
        while (q < end && *q >= '0' && *q <= '9') { q++; digits++; }
    }
    if (!digits)
        return NULL;
    if (q < end && (*q == 'e' || *q == 'E')) {
        const char *e = q + 1;
        if (e < end && (*e == '+' || *e == '-'))
            e++;
        int ed = 0;
        while (e < end && *e >= '0' && *e <= '9') { e++; ed++; }
        if (!ed)
            return NULL;
        q = e;
    }
    int overflow;
    if (!bn_parse_double_c(p, (size_t)(q - p), out, &overflow) || overflow || !isfinite(*out))
        return NULL;
    return q;
}

static size_t count_header_cols(const char *p, const char *end)
{
    size_t c = 1;
    for (; p < end; p++)
        if (*p == ',')
            c++;
    return c;
}

bn_result bn_csv_parse(const char *text, size_t len, const char *name, const char *header,
                       bn_csv_table *out, bn_error *err)
{
    memset(out, 0, sizeof *out);
    const char *p = text, *end = text + len;
    int line = 0;
    int have_header = 0;
    size_t cap = 0;

    while (p < end) {
        const char *eol = memchr(p, '\n', (size_t)(end - p));
        const char *lend = eol ? eol : end;
        const char *next = eol ? eol + 1 : end;
        line++;
        if (lend > p && lend[-1] == '\r')
            lend--;
        if (lend == p || *p == '#') {
            p = next;
            continue;
        }
        if (!have_header) {
            size_t hl = (size_t)(lend - p);
            if (header && (hl != strlen(header) || memcmp(p, header, hl) != 0)) {
                bn_csv_free(out);
                return bn_error_set(err, BN_ERR_PARSE, "%s:%d:1: expected the header \"%s\"", name, line, header);
            }
            out->cols = count_header_cols(p, lend);
            have_header = 1;
            p = next;
            continue;
        }
        if (out->rows == cap) {
            size_t ncap = cap ? cap * 2 : 64;
            double *nv = bn_realloc_array(out->values, ncap, out->cols * sizeof(double));
            if (!nv) {
                bn_csv_free(out);
                return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", name);
            }
            out->values = nv;
            int *nl = bn_realloc_array(out->lines, ncap, sizeof(int));
            if (!nl) {
                bn_csv_free(out);
                return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", name);
            }
            out->lines = nl;
            cap = ncap;
        }
        double *row = out->values + out->rows * out->cols;
        const char *q = p;
        for (size_t c = 0; c < out->cols; c++) {
            while (q < lend && (*q == ' ' || *q == '\t'))
                q++;
            const char *e = parse_number(q, lend, &row[c]);
            if (!e) {
                bn_csv_free(out);
                return bn_error_set(err, BN_ERR_PARSE, "%s:%d:%d: column %zu: expected a finite number",
                                    name, line, (int)(q - p) + 1, c + 1);
            }
            q = e;
            while (q < lend && (*q == ' ' || *q == '\t'))
                q++;
            if (c + 1 < out->cols) {
                if (q >= lend || *q != ',') {
                    bn_csv_free(out);
                    return bn_error_set(err, BN_ERR_PARSE, "%s:%d:%d: expected ',' after column %zu (a row has %zu columns)",
                                        name, line, (int)(q - p) + 1, c + 1, out->cols);
                }
                q++;
            }
        }
        if (q != lend) {
            bn_csv_free(out);
            return bn_error_set(err, BN_ERR_PARSE, "%s:%d:%d: unexpected text after column %zu",
                                name, line, (int)(q - p) + 1, out->cols);
        }
        out->lines[out->rows] = line;
        out->rows++;
        p = next;
    }
    if (!have_header) {
        bn_csv_free(out);
        return bn_error_set(err, BN_ERR_PARSE, "%s:1:1: empty file, expected the header \"%s\"", name,
                            header ? header : "");
    }
    return BN_OK;
}

bn_result bn_csv_load(const char *path, const char *header, bn_csv_table *out, bn_error *err)
{
    char *data;
    size_t len;
    bn_result r = bn_read_file(path, (size_t)64 << 20, &data, &len, err);
    if (r != BN_OK) {
        memset(out, 0, sizeof *out);
        return r;
    }
    r = bn_csv_parse(data, len, path, header, out, err);
    free(data);
    return r;
}

void bn_csv_free(bn_csv_table *t)
{
    if (!t)
        return;
    free(t->values);
    free(t->lines);
    memset(t, 0, sizeof *t);
}
