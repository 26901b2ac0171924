/* Fixed-size dense matrices with run-time dimensions up to HPFC_MAT_MAX, row-major.
 * Storage is always the full HPFC_MAT_MAX x HPFC_MAT_MAX block, so a matrix lives on
 * the caller's stack or in a caller's struct and no operation ever allocates.
 * Operations write only the used block of their output (hpfc_mat_zero and
 * hpfc_mat_identity clear the whole storage). */
#ifndef HPFC_MAT_H
#define HPFC_MAT_H

#include "hpfc/config.h"
#include "hpfc/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    int rows;                               /**< 0..HPFC_MAT_MAX */
    int cols;                               /**< 0..HPFC_MAT_MAX */
    double a[HPFC_MAT_MAX][HPFC_MAT_MAX];   /**< a[i][j], row i, column j */
} hpfc_mat;

/** Sets dimensions and zeroes the whole storage. HPFC_E_DIM if out of 0..HPFC_MAT_MAX. */
hpfc_status hpfc_mat_zero(hpfc_mat *m, int rows, int cols);
/** n x n identity. */
hpfc_status hpfc_mat_identity(hpfc_mat *m, int n);
/** C = A B. C may not alias A or B: HPFC_E_RANGE if it does. */
hpfc_status hpfc_mat_mul(const hpfc_mat *A, const hpfc_mat *B, hpfc_mat *C);
/** B = A'. B may not alias A: HPFC_E_RANGE if it does. */
hpfc_status hpfc_mat_transpose(const hpfc_mat *A, hpfc_mat *B);
/** y = A x, x has A->cols entries, y has A->rows. y may not alias x: HPFC_E_RANGE if
 *  y == x (a partial overlap cannot be detected and is undefined). */
hpfc_status hpfc_mat_vec(const hpfc_mat *A, const double *x, double *y);
/** 1 when every used entry is finite, 0 otherwise (also for NULL or invalid dims). */
int hpfc_mat_is_finite(const hpfc_mat *A);
/** Largest absolute entry of the used block (0 for an empty matrix). NaN if A is NULL,
 *  has invalid dimensions or holds a NaN, so that a check "max_abs <= limit" fails. */
double hpfc_mat_max_abs(const hpfc_mat *A);

#ifdef __cplusplus
}
#endif

#endif
