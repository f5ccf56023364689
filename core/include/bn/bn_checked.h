/* bn_checked.h: overflow-checked size arithmetic for untrusted sizes.
 * Every size computed from input (counts, strides, offsets) goes through these.
 */
#ifndef BN_CHECKED_H
#define BN_CHECKED_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

/* *out = a * b; false on overflow (then *out is unspecified). */
static inline bool bn_size_mul(size_t a, size_t b, size_t *out)
{
    return !__builtin_mul_overflow(a, b, out);
}

/* *out = a + b; false on overflow. */
static inline bool bn_size_add(size_t a, size_t b, size_t *out)
{
    return !__builtin_add_overflow(a, b, out);
}

/* *out = a * b + c; false on overflow. */
static inline bool bn_size_mul_add(size_t a, size_t b, size_t c, size_t *out)
{
    size_t t;
    return bn_size_mul(a, b, &t) && bn_size_add(t, c, out);
}

/* calloc with an overflow-checked count * size; NULL on overflow or OOM. */
static inline void *bn_calloc_array(size_t count, size_t size)
{
    size_t total;
    if (!bn_size_mul(count, size, &total))
        return NULL;
    return calloc(total ? count : 1, total ? size : 1);
}

/* realloc with an overflow-checked count * size; NULL on overflow or OOM
 * (the old block is then left untouched). */
static inline void *bn_realloc_array(void *p, size_t count, size_t size)
{
    size_t total;
    if (!bn_size_mul(count, size, &total) || total == 0)
        return NULL;
    return realloc(p, total);
}

#endif
