/* Singular value decomposition and Moore-Penrose pseudoinverse of small matrices by
 * one-sided Jacobi rotations: no heap, no recursion, sweep count bounded by
 * HPFC_SVD_MAX_SWEEPS. The truncation tolerance is explicit because round-off-level
 * singular values of projected tasks must never be inverted. */
#ifndef HPFC_SVD_H
#define HPFC_SVD_H

#include "hpfc/mat.h"

/** A = U diag(s) V', k = min(m, n) singular triplets, s sorted descending, s >= 0.
 *  U is m x k (orthonormal columns), V is n x k (orthonormal columns). For a singular
 *  value that is exactly zero the matching columns are still orthonormal completions. */
typedef struct {
    int m, n, k;
    double s[HPFC_MAT_MAX];
    hpfc_mat U;
    hpfc_mat V;
    int sweeps;     /**< Jacobi sweeps used (for diagnostics and WCET) */
} hpfc_svd;

/** Truncation rule shared by every pseudoinverse in hpfc. */
typedef struct {
    double rtol;    /**< keep s_i > rtol * s_max (the authors used 0.01) */
    double atol;    /**< and s_i > atol: an absolute floor so an all-noise matrix has rank 0 */
} hpfc_pinv_tol;

/** Decomposes A (1 <= m, n <= HPFC_MAT_MAX). HPFC_E_NONFINITE on NaN/Inf in A,
 *  HPFC_E_NO_CONVERGENCE if the sweep bound was reached (out is still a valid
 *  best-effort factorisation). */
hpfc_status hpfc_svd_compute(const hpfc_mat *A, hpfc_svd *out);

/** Number of singular values kept by tol: s_i > max(rtol*s_0, atol). */
int hpfc_svd_rank(const hpfc_svd *d, const hpfc_pinv_tol *tol);

/** X = pinv(A) (n x m) with the truncation of tol. d (caller's scratch, may be NULL)
 *  receives the decomposition, rank (may be NULL) the kept count. On error X is the
 *  n x m zero matrix. */
hpfc_status hpfc_pinv(const hpfc_mat *A, const hpfc_pinv_tol *tol, hpfc_mat *X,
                      hpfc_svd *d, int *rank);

#endif
