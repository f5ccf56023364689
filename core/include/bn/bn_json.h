/* bn_json.h: a strict JSON (RFC 8259) reader, builder and writer in plain C.
 *
 * The reader keeps every member in order (duplicate names included and
 * flagged: bn_json.duplicate on the later value; a name holding U+0000 is a
 * parse error, since C strings could not tell such names apart), the
 * 1-based line and column of every value, whether a number was written as an
 * integer, and numbers that overflow to infinity (flagged, not rejected: the
 * validator reports them). Input must be UTF-8 without a byte-order mark;
 * nesting is limited (BN_JSON_MAX_DEPTH). Numbers are converted
 * locale-independently.
 *
 * The writer prints numbers locale-independently with 9 significant digits
 * ("%.9g"; integers exactly up to 2^53) and refuses NaN and infinities.
 */
#ifndef BN_JSON_H
#define BN_JSON_H

#include <stddef.h>

#include "bn/bn_error.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { BN_JSON_MAX_DEPTH = 128 };

typedef enum bn_json_type {
    BN_JSON_NULL = 1,
    BN_JSON_BOOL,
    BN_JSON_NUMBER,
    BN_JSON_STRING,
    BN_JSON_ARRAY,
    BN_JSON_OBJECT
} bn_json_type;

typedef struct bn_json bn_json;
struct bn_json {
    bn_json_type type;
    int line, col;          /* where the value starts (0 for built values) */
    int boolean;            /* BOOL */
    double number;          /* NUMBER */
    int is_integer;         /* NUMBER written without fraction or exponent */
    int non_finite;         /* NUMBER that overflowed (|x| > DBL_MAX) */
    int duplicate;          /* an OBJECT member whose name an earlier member has */
    char *string;           /* STRING (NUL-terminated; string_len excludes it) */
    size_t string_len;
    size_t count, cap;      /* ARRAY items / OBJECT members */
    bn_json **items;        /* ARRAY items or OBJECT values */
    char **keys;            /* OBJECT names */
    bn_json *parent;
};

/* Parse text[0..len). `name` is used in error messages ("file.gltf:3:7: ..."). */
bn_result bn_json_parse(const char *text, size_t len, const char *name, bn_json **out, bn_error *err);
void bn_json_free(bn_json *v);

/* Access (NULL-safe: a NULL or wrongly typed v gives NULL / 0). */
const bn_json *bn_json_get(const bn_json *obj, const char *key); /* first member with that name */
const bn_json *bn_json_at(const bn_json *arr, size_t i);
size_t bn_json_count(const bn_json *v);
const char *bn_json_key(const bn_json *obj, size_t i);
int bn_json_is(const bn_json *v, bn_json_type t);
/* NUMBER value, or `def` when v is not a number. */
double bn_json_number_or(const bn_json *v, double def);
/* STRING value or NULL. */
const char *bn_json_string(const bn_json *v);

/* JSON pointer (RFC 6901) of v within its document, into out. */
void bn_json_pointer(const bn_json *v, char *out, size_t cap);

/* Builders. Each returns NULL on out of memory; set/push take ownership of
 * val (freeing it on failure) and return 0 on failure. */
bn_json *bn_json_new(bn_json_type t);
bn_json *bn_json_new_number(double x);
bn_json *bn_json_new_string(const char *s);
bn_json *bn_json_new_bool(int b);
int bn_json_set(bn_json *obj, const char *key, bn_json *val);
int bn_json_push(bn_json *arr, bn_json *val);
/* Convenience: a number array of n values. */
bn_json *bn_json_new_numbers(const double *x, size_t n);
/* Deep copy. */
bn_json *bn_json_clone(const bn_json *v);

/* Serialize (indent 0 = compact). *out is malloc'd and NUL-terminated. */
bn_result bn_json_write(const bn_json *v, int indent, char **out, size_t *len, bn_error *err);

/* Parse a decimal number (JSON/CSV grammar) from s[0..n) in the C locale,
 * whatever the process locale; returns 0 if s is not a number. ERANGE
 * overflow gives +-HUGE_VAL and *overflow = 1 (overflow may be NULL). */
int bn_parse_double_c(const char *s, size_t n, double *out, int *overflow);

#ifdef __cplusplus
}
#endif
#endif
