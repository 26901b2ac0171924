/* Small dense matrix helpers of hpfc (see hpfc/mat.h). Every function checks its
 * pointers and dimensions first, because a corrupted dimension would otherwise index
 * past the fixed storage; results touch only the used block of the output. */
#include "hpfc/mat.h"

#include "finite.h"

#include <math.h>
#include <stddef.h>

static int dim_ok(int d)
{
    return d >= 0 && d <= HPFC_MAT_MAX;
}

static int mat_ok(const hpfc_mat *m)
{
    return dim_ok(m->rows) && dim_ok(m->cols);
}

hpfc_status hpfc_mat_zero(hpfc_mat *m, int rows, int cols)
{
    int i, j;
    if (m == NULL) return HPFC_E_NULL;
    if (!dim_ok(rows) || !dim_ok(cols)) return HPFC_E_DIM;
    m->rows = rows;
    m->cols = cols;
    for (i = 0; i < HPFC_MAT_MAX; ++i)
        for (j = 0; j < HPFC_MAT_MAX; ++j) m->a[i][j] = 0.0;
    return HPFC_OK;
}

hpfc_status hpfc_mat_identity(hpfc_mat *m, int n)
{
    int i;
    hpfc_status st = hpfc_mat_zero(m, n, n);
    if (st != HPFC_OK) return st;
    for (i = 0; i < n; ++i) m->a[i][i] = 1.0;
    return HPFC_OK;
}

hpfc_status hpfc_mat_mul(const hpfc_mat *A, const hpfc_mat *B, hpfc_mat *C)
{
    int i, j, l, m, n, p;
    if (A == NULL || B == NULL || C == NULL) return HPFC_E_NULL;
    if (!mat_ok(A) || !mat_ok(B) || A->cols != B->rows) return HPFC_E_DIM;
    /* an aliased output would be overwritten while still being read */
    if (C == A || C == B) return HPFC_E_RANGE;
    m = A->rows;
    p = A->cols;
    n = B->cols;
    C->rows = m;
    C->cols = n;
    for (i = 0; i < m; ++i) {
        for (j = 0; j < n; ++j) C->a[i][j] = 0.0;
        /* i-l-j order walks B and C along rows, the storage order */
        for (l = 0; l < p; ++l) {
            double x = A->a[i][l];
            for (j = 0; j < n; ++j) C->a[i][j] += x * B->a[l][j];
        }
    }
    return HPFC_OK;
}

hpfc_status hpfc_mat_transpose(const hpfc_mat *A, hpfc_mat *B)
{
    int i, j;
    if (A == NULL || B == NULL) return HPFC_E_NULL;
    if (!mat_ok(A)) return HPFC_E_DIM;
    if (A == B) return HPFC_E_RANGE;
    B->rows = A->cols;
    B->cols = A->rows;
    for (i = 0; i < A->rows; ++i)
        for (j = 0; j < A->cols; ++j) B->a[j][i] = A->a[i][j];
    return HPFC_OK;
}

hpfc_status hpfc_mat_vec(const hpfc_mat *A, const double *x, double *y)
{
    int i, j;
    if (A == NULL || x == NULL || y == NULL) return HPFC_E_NULL;
    if (!mat_ok(A)) return HPFC_E_DIM;
    if (x == y) return HPFC_E_RANGE;
    for (i = 0; i < A->rows; ++i) {
        double s = 0.0;
        for (j = 0; j < A->cols; ++j) s += A->a[i][j] * x[j];
        y[i] = s;
    }
    return HPFC_OK;
}

int hpfc_mat_is_finite(const hpfc_mat *A)
{
    double z = 0.0;
    int i;
    if (A == NULL || !mat_ok(A)) return 0;
    for (i = 0; i < A->rows; ++i) z = hpfc_finite_acc(z, A->a[i], A->cols);
    return z == 0.0;
}

double hpfc_mat_max_abs(const hpfc_mat *A)
{
    int i, j, nan = 0;
    double mx = 0.0;
    /* NaN rather than 0 for unusable input, so a bound check "max_abs <= limit" fails
     * instead of passing silently */
    if (A == NULL || !mat_ok(A)) return (double)NAN;
    for (i = 0; i < A->rows; ++i)
        for (j = 0; j < A->cols; ++j) {
            double x = fabs(A->a[i][j]);
            if (x > mx) mx = x;
            else if (isnan(x)) nan = 1;
        }
    return nan ? (double)NAN : mx;
}
