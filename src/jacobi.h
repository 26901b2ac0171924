/* The one-sided Jacobi (Hestenes) kernel of the library, private: the SVD (svd.c) and
 * the priority levels (priority.c) orthogonalise rows with these functions, one rotation
 * formula and one set of thresholds. Static inline, so that each caller's row widths are
 * compile-time constants and the row loops unroll. */
#ifndef HPFC_SRC_JACOBI_H
#define HPFC_SRC_JACOBI_H

#include "hpfc/config.h"

#include "inline.h"

#include <float.h>
#include <math.h>
#include <stddef.h>

/* Rows are zero-padded to multiples of 4 entries: JACOBI_W holds any row of a matrix the
 * library forms; a row is its JACOBI_W values followed by an accumulator as wide. */
#define JACOBI_PAD(x) (((x) + 3) & ~3)
#define JACOBI_W JACOBI_PAD(HPFC_MAT_MAX)
typedef double jacobi_row[2 * JACOBI_W];

/* Rows i, j count as orthogonal when |<wi,wj>| <= JACOBI_TOL ||wi|| ||wj||: a few ulps,
 * since a tighter test would chase the round-off of the dot product itself. */
#define JACOBI_TOL 2.0e-15
#define JACOBI_TOL2 (JACOBI_TOL * JACOBI_TOL)

/* A row whose norm falls below JACOBI_NEGL ||A||_F is round-off in any double-precision
 * SVD (the backward error is ~eps ||A||): it is no longer rotated, which would only
 * chase noise for sweeps, and it ends as s = 0. */
#define JACOBI_NEGL (8.0 * DBL_EPSILON)

/* Absolute floor of a negligible squared norm, also the Householder steps' test of a
 * zero row (priority.c). Callers scale their matrix by a power of two so that
 * ||A||_F^2 lies in [2^-110, 2^60]: JACOBI_NEGL^2 ||A||_F^2 is then far above the
 * floor, which only a zero matrix reaches, and every product of the rotation test,
 * JACOBI_TOL2 a b with a, b above the floor, is a normal number. */
#define JACOBI_ZERO2 1.0e-100

/* |g| <= JACOBI_SMALL |d|: the rotation angle from truncated series (jacobi_pair) */
#define JACOBI_SMALL 1.0e-4

/* Norms updated by formula (jacobi_pair with ref) are taken again from the entries when
 * one falls below this fraction of its largest value since the last recomputation, so
 * the update's cancellation never costs more than ~1e3 ulps. */
#define JACOBI_REFRESH 1.0e-3

/* Squared norm below which a row is round-off, for a matrix of ||A||_F^2 = f2. */
static inline double jacobi_zero2(double f2)
{
    const double z = JACOBI_NEGL * JACOBI_NEGL * f2;
    return z < JACOBI_ZERO2 ? JACOBI_ZERO2 : z;
}

/* Sorts the p rows of K (wc entries each) by decreasing squared norm nrm[]: the cyclic
 * sweeps then need fewer rotations. Stable: equal norms keep their order. */
static inline void jacobi_sort(jacobi_row *K, double *nrm, int p, const int wc)
{
    int i, j, l;
    for (i = 1; i < p; ++i)
        for (j = i; j > 0 && nrm[j - 1] < nrm[j]; --j) {
            const double x = nrm[j];
            nrm[j] = nrm[j - 1];
            nrm[j - 1] = x;
            HPFC_UNROLL
            for (l = 0; l < wc; ++l) {
                const double y = K[j][l];
                K[j][l] = K[j - 1][l];
                K[j - 1][l] = y;
            }
        }
}

/* Squared norm *n of row x (first w entries) after a rotation that moved it to v by
 * formula: the entries again when the update may have cancelled (JACOBI_REFRESH). */
static inline void jacobi_norm_update(const double *x, double v, double *n, double *ref,
                                      const int w)
{
    if (v < JACOBI_REFRESH * *ref) {
        int l;
        v = 0.0;
        for (l = 0; l < w; ++l) v += x[l] * x[l];
        *ref = v;
    } else if (v > *ref) {
        *ref = v;
    }
    *n = v;
}

/* One Jacobi step on rows a, b of K (see jacobi_sweeps()): 1 if it rotated. ref NULL:
 * the new squared norms are summed from the entries during the rotation (exact, and at
 * the short widths of the priority levels cheaper than guarding the update formula
 * against cancellation); else they follow the formula a - t g, b + t g, with ref[] the
 * references of jacobi_norm_update (the SVD's rows of up to 2 JACOBI_W entries, where
 * the summation would add a third to every rotation). */
HPFC_INLINE int jacobi_pair(jacobi_row *K, double *nrm, double *ref, int a, int b,
                              double zero2, const int w, const int cw)
{
    double *wi = K[a], *wj = K[b];
    const double na = nrm[a], nb = nrm[b];
    double g = 0.0, d, ad, c, s, t, ni = 0.0, nj = 0.0;
    int l;
    if (na <= zero2 || nb <= zero2) return 0;
    HPFC_UNROLL
    for (l = 0; l < w; ++l) g += wi[l] * wj[l];
    if (g * g <= JACOBI_TOL2 * na * nb) return 0;
    /* Values only (no accumulator): the rotation would move the two squared norms by
     * sqrt(d^2/4 + g^2) - |d|/2 <= g^2 / |d|, d = nb - na. Below DBL_EPSILON of the
     * smaller one the norms already are the singular values to the last bits (the
     * remaining pairs add at most p - 1 such terms), and a caller that wants values only
     * needs no orthogonal rows. It saves most of the last, confirming sweep. */
    if (cw == 0 && g * g <= DBL_EPSILON * fabs(nb - na) * (na < nb ? na : nb)) return 0;
    /* Rutishauser's angle, the smaller root t of tan(theta), |theta| <= pi/4:
     * t = sign(z) / (|z| + sqrt(1 + z^2)), z = d / 2g, d = nb - na. */
    d = nb - na;
    ad = fabs(d);
    if (fabs(g) <= JACOBI_SMALL * ad) {
        /* Small angle (about half of all rotations: the later sweeps), x = g / d:
         * t = x - x^3 + 2 x^5 - ..., cos = 1 - t^2/2 + 3 t^4/8 - ..., truncated where
         * the next term is below 1e-24: one division, no square root. */
        const double x = g / d, x2 = x * x;
        double t2;
        t = x * (1.0 - x2 * (1.0 - 2.0 * x2));
        t2 = t * t;
        c = 1.0 - t2 * (0.5 - 0.375 * t2);
        s = c * t;
    } else {
        /* in closed form: with h = sqrt(d^2 + 4 g^2), cos = sqrt((h + |d|) / 2h),
         * sin = sign(d) 2 g / sqrt(2h (h + |d|)) */
        const double h = sqrt(d * d + 4.0 * g * g);
        const double inv = 1.0 / sqrt(2.0 * h * (h + ad));
        c = (h + ad) * inv;
        s = (d >= 0.0 ? 2.0 * g : -2.0 * g) * inv;
        t = ref != NULL ? s / c : 0.0;
    }
    if (ref != NULL) {
        /* whole blocks of 4 (w and cw are multiples of 4 here), all loads before the
         * stores: the compiler need not prove wi and wj apart, and pairs vectorise */
        for (l = 0; l < w + cw; l += 4) {
            const double x0 = wi[l], x1 = wi[l + 1], x2 = wi[l + 2], x3 = wi[l + 3];
            const double y0 = wj[l], y1 = wj[l + 1], y2 = wj[l + 2], y3 = wj[l + 3];
            const double u0 = c * x0 - s * y0, u1 = c * x1 - s * y1;
            const double u2 = c * x2 - s * y2, u3 = c * x3 - s * y3;
            const double v0 = s * x0 + c * y0, v1 = s * x1 + c * y1;
            const double v2 = s * x2 + c * y2, v3 = s * x3 + c * y3;
            wi[l] = u0;
            wi[l + 1] = u1;
            wi[l + 2] = u2;
            wi[l + 3] = u3;
            wj[l] = v0;
            wj[l + 1] = v1;
            wj[l + 2] = v2;
            wj[l + 3] = v3;
        }
        jacobi_norm_update(wi, na - t * g, &nrm[a], &ref[a], w);
        jacobi_norm_update(wj, nb + t * g, &nrm[b], &ref[b], w);
        return 1;
    }
    HPFC_UNROLL
    for (l = 0; l < w + cw; ++l) {
        const double x = wi[l], y = wj[l];
        const double xr = c * x - s * y, yr = s * x + c * y;
        wi[l] = xr;
        wj[l] = yr;
        if (l < w) {
            ni += xr * xr;
            nj += yr * yr;
        }
    }
    nrm[a] = ni;
    nrm[b] = nj;
    return 1;
}

/* One cyclic sweep of jacobi_sweeps() over the p rows of K: 1 if any pair rotated. */
HPFC_INLINE int jacobi_sweep(jacobi_row *K, double *nrm, double *ref, const int p,
                             double zero2, const int w, const int cw)
{
    int rotated = 0;
    if (p == 4 && ref == NULL) {
        /* the round-robin order: two independent rotations at a time (the SVD keeps
         * the cyclic order: one call site, so that its rotation is inlined) */
        rotated |= jacobi_pair(K, nrm, ref, 0, 1, zero2, w, cw);
        rotated |= jacobi_pair(K, nrm, ref, 2, 3, zero2, w, cw);
        rotated |= jacobi_pair(K, nrm, ref, 0, 2, zero2, w, cw);
        rotated |= jacobi_pair(K, nrm, ref, 1, 3, zero2, w, cw);
        rotated |= jacobi_pair(K, nrm, ref, 0, 3, zero2, w, cw);
        rotated |= jacobi_pair(K, nrm, ref, 1, 2, zero2, w, cw);
    } else {
        int i, j;
        for (i = 0; i < p - 1; ++i)
            for (j = i + 1; j < p; ++j)
                rotated |= jacobi_pair(K, nrm, ref, i, j, zero2, w, cw);
    }
    return rotated;
}

/* One-sided Jacobi on the p rows of K: their first w entries (zero beyond the matrix)
 * are orthogonalised, the next cw entries (an accumulator, or none) are rotated along.
 * nrm[i] is the squared norm of row i's first w entries, kept up to date (ref: see
 * jacobi_pair). Cyclic sweeps until every pair is orthogonal; rows with squared norm
 * <= zero2 are frozen. Returns the sweeps used, or -1 if HPFC_SVD_MAX_SWEEPS did not
 * suffice. */
HPFC_INLINE int jacobi_sweeps(jacobi_row *K, double *nrm, double *ref, const int p,
                              double zero2, const int w, const int cw)
{
    int sweep;
    for (sweep = 0; sweep < HPFC_SVD_MAX_SWEEPS; ++sweep)
        if (!jacobi_sweep(K, nrm, ref, p, zero2, w, cw)) return sweep + 1;
    return -1;
}

/* After the sweeps: the singular values sv[i] = ||K_i|| over the first w entries (0 for
 * a frozen row, nrm[i] <= zero2) and perm, the rows by decreasing value (stable). */
static inline void jacobi_values(jacobi_row *K, const double *nrm, int p, double zero2,
                                 const int w, double *sv, int *perm)
{
    int i, j, l;
    for (i = 0; i < p; ++i) {
        double s2 = 0.0;
        if (nrm[i] > zero2) {
            HPFC_UNROLL
            for (l = 0; l < w; ++l) s2 += K[i][l] * K[i][l];
        }
        sv[i] = sqrt(s2);
        for (j = i; j > 0 && sv[perm[j - 1]] < sv[i]; --j) perm[j] = perm[j - 1];
        perm[j] = i;
    }
}

#endif
