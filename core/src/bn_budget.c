/* bn_budget.c: parsing and printing of memory budgets (bn_budget.h). */
#include "bn/bn_budget.h"

#include <ctype.h>
#include <stdio.h>
#include <string.h>

int bn_budget_parse(const char *s, uint64_t *out)
{
    if (!s || !isdigit((unsigned char)s[0]))
        return 0;
    uint64_t v = 0;
    const char *p = s;
    while (isdigit((unsigned char)*p)) {
        if (__builtin_mul_overflow(v, 10u, &v) || __builtin_add_overflow(v, (uint64_t)(*p - '0'), &v))
            return 0;
        p++;
    }
    unsigned shift = 0;
    switch (tolower((unsigned char)*p)) {
    case '\0': break;
    case 'b': shift = 0; p++; break;
    case 'k': shift = 10; p++; break;
    case 'm': shift = 20; p++; break;
    case 'g': shift = 30; p++; break;
    case 't': shift = 40; p++; break;
    default: return 0;
    }
    if (shift && (*p == 'i' || *p == 'I'))
        p++;
    if (shift && (*p == 'b' || *p == 'B'))
        p++;
    if (*p)
        return 0;
    if (shift && v > (UINT64_MAX >> shift))
        return 0;
    *out = v << shift;
    return 1;
}

const char *bn_budget_format(uint64_t n, char *buf, size_t cap)
{
    static const char *unit[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    if (n < 1024) {
        snprintf(buf, cap, "%llu bytes", (unsigned long long)n);
        return buf;
    }
    double v = (double)n;
    int u = 0;
    while (v >= 1024.0 && u < 6) {
        v /= 1024.0;
        u++;
    }
    snprintf(buf, cap, "%llu bytes (%.1f %s)", (unsigned long long)n, v, unit[u]);
    return buf;
}

void bn_budget_message(char *buf, size_t cap, const char *where, const char *what, uint64_t declared,
                       uint64_t total, uint64_t limit)
{
    char d[64], t[64], l[64];
    if (declared == UINT64_MAX)
        snprintf(d, sizeof d, "more than 2^64 bytes");
    else
        bn_budget_format(declared, d, sizeof d);
    bn_budget_format(limit, l, sizeof l);
    if (total != declared && total != UINT64_MAX) {
        bn_budget_format(total, t, sizeof t);
        snprintf(buf, cap, "%s: declares %s for %s, %s in all with what came before, over the memory budget "
                           "of %s (raise it with --max-memory)", where, d, what, t, l);
    } else {
        snprintf(buf, cap, "%s: declares %s for %s, over the memory budget of %s (raise it with --max-memory)",
                 where, d, what, l);
    }
}
