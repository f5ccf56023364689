/* bn_error.c: result names and the error record. */
#include "bn/bn_error.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

const char *bn_result_string(bn_result r)
{
    switch (r) {
    case BN_OK: return "ok";
    case BN_ERR_INVALID_ARG: return "invalid-argument";
    case BN_ERR_OUT_OF_MEMORY: return "out-of-memory";
    case BN_ERR_IO: return "io";
    case BN_ERR_PARSE: return "parse";
    case BN_ERR_INVALID: return "invalid";
    case BN_ERR_OVERFLOW: return "overflow";
    case BN_ERR_UNSUPPORTED: return "unsupported";
    case BN_ERR_INTERRUPTED: return "interrupted";
    case BN_ERR_INTERNAL: return "internal";
    case BN_RESULT_COUNT: break;
    }
    return "unknown";
}

bn_result bn_error_set(bn_error *err, bn_result code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        err->code = code;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
    }
    return code;
}

void bn_error_prefix(bn_error *err, const char *fmt, ...)
{
    if (!err)
        return;
    char pre[BN_ERROR_MSG_MAX];
    char old[BN_ERROR_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(pre, sizeof pre, fmt, ap);
    va_end(ap);
    memcpy(old, err->msg, sizeof old);
    old[sizeof old - 1] = '\0';
    size_t np = strlen(pre), no = strlen(old);
    if (np >= sizeof err->msg)
        np = sizeof err->msg - 1;
    if (np + no >= sizeof err->msg)
        no = sizeof err->msg - 1 - np; /* keep the prefix, truncate the tail */
    memcpy(err->msg, pre, np);
    memcpy(err->msg + np, old, no);
    err->msg[np + no] = '\0';
}

void bn_error_clear(bn_error *err)
{
    if (err) {
        err->code = BN_OK;
        err->msg[0] = '\0';
    }
}
