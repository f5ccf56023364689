/* bn_budget.h: the memory budget of a load: every size an input declares
 * (accessor data, decoded images, EXR faces, meshopt views, the world-space
 * copies of meshes that nodes instance) is added up before anything of that
 * size is allocated, and the load is refused once the sum passes the budget.
 * The model and the default are in docs/conventions.md ("Memory budget"). */
#ifndef BN_BUDGET_H
#define BN_BUDGET_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The default budget: 1 GiB of declared data (docs/conventions.md says why). */
#define BN_MAX_MEMORY_DEFAULT ((uint64_t)1 << 30)
/* The largest budget a user may ask for: 1 TiB. */
#define BN_MAX_MEMORY_CEILING ((uint64_t)1 << 40)
/* The smallest: 1 MiB (below it the smallest levels do not load). */
#define BN_MAX_MEMORY_FLOOR ((uint64_t)1 << 20)

/* What a budget of `v` means (0 = the default). */
static inline uint64_t bn_budget_limit(uint64_t v) { return v ? v : BN_MAX_MEMORY_DEFAULT; }

/* Bytes an accessor declares: count elements of `components` values, each
 * read as a 4-byte float (or 32-bit index), whatever its component type;
 * UINT64_MAX on overflow. */
static inline uint64_t bn_budget_accessor_bytes(uint64_t count, unsigned components)
{
    uint64_t r;
    if (__builtin_mul_overflow(count, (uint64_t)components * 4u, &r))
        return UINT64_MAX;
    return r;
}

/* Bytes a decoded image declares: width x height x channels x bytes per
 * channel; UINT64_MAX on overflow. */
static inline uint64_t bn_budget_image_bytes(uint64_t w, uint64_t h, unsigned channels, unsigned bytes_per_channel)
{
    uint64_t r;
    if (__builtin_mul_overflow(w, h, &r) || __builtin_mul_overflow(r, (uint64_t)channels * bytes_per_channel, &r))
        return UINT64_MAX;
    return r;
}

/* *sum += add, saturating at UINT64_MAX. Returns 1 if *sum is within limit. */
static inline int bn_budget_add(uint64_t *sum, uint64_t add, uint64_t limit)
{
    if (__builtin_add_overflow(*sum, add, sum))
        *sum = UINT64_MAX;
    return *sum <= limit;
}

/* Parse a size: digits with an optional suffix K, M, G, T (powers of 1024;
 * "KiB", "MB", ... also accepted, case-insensitive) or B. Returns 1 and
 * *out on success; 0 on anything else (empty, sign, junk, overflow). */
int bn_budget_parse(const char *s, uint64_t *out);

/* "1.5 GiB" style text of n bytes into buf (always terminated). */
const char *bn_budget_format(uint64_t n, char *buf, size_t cap);

/* The message for a declared size over the budget, e.g.
 * "<where>: declares 2.0 GiB (<what>), over the memory budget of 1.0 GiB
 * (raise it with --max-memory)". `total` is the sum so far with this size. */
void bn_budget_message(char *buf, size_t cap, const char *where, const char *what, uint64_t declared,
                       uint64_t total, uint64_t limit);

#ifdef __cplusplus
}
#endif

#endif
