/* bn_timer.h: monotonic clock for benchmarks and bake statistics. */
#ifndef BN_TIMER_H
#define BN_TIMER_H

#ifdef __cplusplus
extern "C" {
#endif

/* Seconds from an arbitrary origin, monotonic (CLOCK_MONOTONIC). */
double bn_time_now(void);

/* Median of n values (sorts a copy of at most 1024 values; n >= 1). */
double bn_median(const double *v, int n);

#ifdef __cplusplus
}
#endif
#endif
