/* bn_timer.c: monotonic clock and median. */
#include "bn/bn_timer.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

double bn_time_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double bn_median(const double *v, int n)
{
    double tmp[1024];
    if (n <= 0)
        return 0.0;
    if (n > 1024)
        n = 1024;
    memcpy(tmp, v, (size_t)n * sizeof *tmp);
    qsort(tmp, (size_t)n, sizeof *tmp, cmp_double);
    return (n & 1) ? tmp[n / 2] : 0.5 * (tmp[n / 2 - 1] + tmp[n / 2]);
}
