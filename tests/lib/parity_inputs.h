/* parity_inputs.h: inputs the parity grids share. */
#ifndef PARITY_INPUTS_H
#define PARITY_INPUTS_H

#include <math.h>

#include "bn/bn_math.h"

/* The non-finite and zero vectors (0 .. 7): NaN, infinity, zero, huge. */
static inline bn_vec3f parity_bad_vec(int i)
{
    const float nan = NAN, inf = INFINITY;
    const bn_vec3f bad[8] = {{nan, 0, 0}, {inf, 0, 0}, {0, 0, 0}, {0, nan, 0},
                             {0, -inf, 0}, {nan, nan, nan}, {1e30f, 1e30f, 0}, {0, 0, 0}};
    return bad[i];
}

/* Case w (0 .. 23) of the non-finite and zero inputs: bad vector w % 8 in x
 * (w < 8), n (w < 16) or v. */
static inline void parity_bad_input(int w, bn_vec3f *x, bn_vec3f *n, bn_vec3f *v)
{
    if (w < 8)
        *x = parity_bad_vec(w);
    else if (w < 16)
        *n = parity_bad_vec(w - 8);
    else
        *v = parity_bad_vec(w - 16);
}

#endif
