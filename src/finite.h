/* The core's one test for NaN and infinity, private to the library: a branch-free
 * accumulator that hot paths fold many arrays into before one comparison, and the
 * all-finite and single-value forms everything else uses. */
#ifndef HPFC_SRC_FINITE_H
#define HPFC_SRC_FINITE_H

#include "inline.h"

/* z + 0 x_0 + .. + 0 x_{n-1}: NaN as soon as one x_i is NaN or infinite (0 Inf is NaN),
 * z itself otherwise (0 x is +-0 for a finite x). Summed without a branch per entry, the
 * input checks of hpfc_step cost a third of an isfinite() loop's. It relies on IEEE 754
 * arithmetic: the library must not be built with -ffast-math (-ffinite-math-only), which
 * would let a compiler fold 0 x to 0 (as it would fold isfinite() to 1). */
static inline double hpfc_finite_acc(double z, const double *x, int n)
{
    int i;
    HPFC_UNROLL
    for (i = 0; i < n; ++i) z += 0.0 * x[i];
    return z;
}

/* 1 when x[0..n) are all finite */
static inline int hpfc_all_finite(const double *x, int n)
{
    return hpfc_finite_acc(0.0, x, n) == 0.0;
}

/* 1 when x is finite */
static inline int hpfc_is_finite(double x)
{
    return 0.0 * x == 0.0;
}

#endif
