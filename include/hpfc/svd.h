/* Singular value decomposition and Moore-Penrose pseudoinverse of small matrices by
 * one-sided Jacobi rotations: no heap, no recursion, sweep count bounded by
 * HPFC_SVD_MAX_SWEEPS. The truncation tolerance is explicit because round-off-level
 * singular values of projected tasks must never be inverted. */
#ifndef HPFC_SVD_H
#define HPFC_SVD_H

#include "hpfc/mat.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A = U diag(s) V', k = min(m, n) singular triplets, s sorted descending, s >= 0.
 *  U is m x k (orthonormal columns), V is n x k (orthonormal columns). For a singular
 *  value that is exactly zero the matching columns are still orthonormal completions.
 *  A singular value below about 8 eps ||A||_F (round-off in any double-precision SVD)
 *  is returned as exactly 0, with completed columns. s[k..HPFC_MAT_MAX-1] are 0. */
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

/** Decomposes A (1 <= m, n <= HPFC_MAT_MAX). HPFC_E_NONFINITE on NaN/Inf in A, and
 *  out then describes the m x n zero matrix (s = 0, canonical U and V);
 *  HPFC_E_NULL / HPFC_E_DIM leave out with k = 0. HPFC_E_NO_CONVERGENCE if the sweep
 *  bound was reached: out is still a best-effort factorisation, U diag(s) V' = A to
 *  round-off, but the columns of V (of U when m > n) are unit, not fully orthogonal. */
hpfc_status hpfc_svd_compute(const hpfc_mat *A, hpfc_svd *out);

/** Number of singular values kept by tol: s_i > max(rtol*s_0, atol). 0 when d or tol
 *  is NULL or tol is invalid (rtol or atol negative, NaN or infinite). */
int hpfc_svd_rank(const hpfc_svd *d, const hpfc_pinv_tol *tol);

/** X = pinv(A) (n x m) with the truncation of tol. d (caller's scratch, may be NULL)
 *  receives the decomposition, rank (may be NULL) the kept count. X may be A.
 *  HPFC_E_RANGE if tol is invalid (see hpfc_svd_rank). On every error, including
 *  HPFC_E_NO_CONVERGENCE, X is the n x m zero matrix (0 x 0 when A is NULL or its
 *  dimensions are invalid) and *rank is 0. */
hpfc_status hpfc_pinv(const hpfc_mat *A, const hpfc_pinv_tol *tol, hpfc_mat *X,
                      hpfc_svd *d, int *rank);

#ifdef __cplusplus
}
#endif

#endif
