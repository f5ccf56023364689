/* bn_error.h: result codes and the error record every fallible core call fills.
 *
 * The library never prints. A function that can fail returns a bn_result and,
 * when the caller passes a non-NULL bn_error*, writes a one-line message that
 * names the file, line/column or JSON pointer where that is known. The CLI is
 * the only place that prints it.
 */
#ifndef BN_ERROR_H
#define BN_ERROR_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum bn_result {
    BN_OK = 0,
    BN_ERR_INVALID_ARG,   /* caller passed a bad argument (programmer error or bad option) */
    BN_ERR_OUT_OF_MEMORY,
    BN_ERR_IO,            /* cannot open, read or write a file */
    BN_ERR_PARSE,         /* malformed input: syntax, truncated data */
    BN_ERR_INVALID,       /* well-formed input that breaks a rule (range, reference, spec) */
    BN_ERR_OVERFLOW,      /* a size computation would overflow */
    BN_ERR_UNSUPPORTED,   /* valid input that this build cannot handle */
    BN_ERR_INTERRUPTED,   /* cancelled (SIGINT/SIGTERM) */
    BN_ERR_INTERNAL,
    BN_RESULT_COUNT
} bn_result;

enum { BN_ERROR_MSG_MAX = 512 };

typedef struct bn_error {
    bn_result code;
    char msg[BN_ERROR_MSG_MAX];
} bn_error;

/* Short stable name of a result, e.g. "io" or "parse". */
const char *bn_result_string(bn_result r);

/* Record an error (printf-style message) when err != NULL; returns code. */
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
bn_result bn_error_set(bn_error *err, bn_result code, const char *fmt, ...);

/* Prefix an existing message, e.g. with the file name: "file.csv: " + msg. */
#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
void bn_error_prefix(bn_error *err, const char *fmt, ...);

void bn_error_clear(bn_error *err);

#ifdef __cplusplus
}
#endif
#endif
