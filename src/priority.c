/* Task-priority recursion with the projector kept as an orthonormal basis of the
 * directions used by higher levels: N x = x - Q (Q' x). This costs O(n k) per product
 * instead of O(n^2), and level 3 (A_3 = I) needs no SVD since pinv(N) = N. */
#include "hpfc/priority.h"

#include <math.h>
#include <stddef.h>

hpfc_status hpfc_nullspace_init(hpfc_nullspace *ns, int n)
{
    int i, j;
    if (ns == NULL) return HPFC_E_NULL;
    if (n < 1 || n > HPFC_MAX_DOF) return HPFC_E_DIM;
    ns->n = n;
    ns->k = 0;
    for (i = 0; i < HPFC_MAX_DOF; ++i)
        for (j = 0; j < HPFC_MAX_DOF; ++j) ns->Q[i][j] = 0.0;
    return HPFC_OK;
}

void hpfc_nullspace_project(const hpfc_nullspace *ns, const double *x, double *y)
{
    double c[HPFC_MAX_DOF];
    int i, j;
    const int n = ns->n, k = ns->k;
    for (j = 0; j < k; ++j) {
        double s = 0.0;
        for (i = 0; i < n; ++i) s += ns->Q[i][j] * x[i];
        c[j] = s;
    }
    for (i = 0; i < n; ++i) {
        double s = x[i];
        for (j = 0; j < k; ++j) s -= ns->Q[i][j] * c[j];
        y[i] = s;
    }
}

hpfc_status hpfc_nullspace_matrix(const hpfc_nullspace *ns, hpfc_mat *N)
{
    int i, j, l;
    hpfc_status st;
    if (ns == NULL || N == NULL) return HPFC_E_NULL;
    st = hpfc_mat_identity(N, ns->n);
    if (st != HPFC_OK) return st;
    for (i = 0; i < ns->n; ++i)
        for (j = 0; j < ns->n; ++j)
            for (l = 0; l < ns->k; ++l) N->a[i][j] -= ns->Q[i][l] * ns->Q[j][l];
    return HPFC_OK;
}

/* Z (rows 0..f-1, each a vector of length n): an orthonormal basis of range(N), N =
 * I - Q Q' of rank f, by pivoted Cholesky of N: N = L L' with L of full column rank f
 * forces L'L = I (L (L'L - I) L' = N^2 - N = 0), so L's columns are orthonormal. Each
 * pivot is the largest remaining diagonal, at least f'/n for f' columns still to
 * find, so no step divides by round-off. Only the pivot columns of N are formed. */
static void range_basis(const hpfc_nullspace *ns, double Z[HPFC_MAX_DOF][HPFC_MAX_DOF], int f)
{
    const int n = ns->n, k = ns->k;
    double d[HPFC_MAX_DOF];
    int i, j, z;
    for (i = 0; i < n; ++i) {
        double s = 1.0;
        for (j = 0; j < k; ++j) s -= ns->Q[i][j] * ns->Q[i][j];
        d[i] = s;
    }
    for (z = 0; z < f; ++z) {
        double *c = Z[z], inv;
        int p = 0;
        for (i = 1; i < n; ++i)
            if (d[i] > d[p]) p = i;
        /* c = N e_p minus the columns found so far, times their p-th entries */
        for (i = 0; i < n; ++i) {
            double s = i == p ? 1.0 : 0.0;
            for (j = 0; j < k; ++j) s -= ns->Q[i][j] * ns->Q[p][j];
            c[i] = s;
        }
        for (j = 0; j < z; ++j) {
            const double w = Z[j][p];
            for (i = 0; i < n; ++i) c[i] -= Z[j][i] * w;
        }
        inv = 1.0 / sqrt(d[p]);
        for (i = 0; i < n; ++i) {
            c[i] *= inv;
            d[i] -= c[i] * c[i];
        }
        d[p] = -1.0; /* used up exactly; round-off must not pick it again */
    }
}

/* The decomposition of M = A N when A has more rows than N has free directions f (all
 * six twist components tracked under a 4-row level 1): M = (A Z) Z' has rank <= f, so
 * the m x f matrix C = A Z is decomposed, C = U S W', and M = U S (Z W)'. The m x n
 * SVD of M would spend its sweeps on m - f rows of round-off. M_ws receives C. */
static hpfc_status svd_in_range(const hpfc_nullspace *ns, const hpfc_mat *A, int f,
                                hpfc_mat *M_ws, hpfc_svd *svd_ws)
{
    double Z[HPFC_MAX_DOF][HPFC_MAX_DOF], V[HPFC_MAX_DOF][HPFC_MAX_DOF];
    const int m = A->rows, n = ns->n;
    int i, j, l;
    hpfc_status st;
    range_basis(ns, Z, f);
    M_ws->rows = m;
    M_ws->cols = f;
    for (i = 0; i < m; ++i)
        for (l = 0; l < f; ++l) {
            double s = 0.0;
            for (j = 0; j < n; ++j) s += A->a[i][j] * Z[l][j];
            M_ws->a[i][l] = s;
        }
    st = hpfc_svd_compute(M_ws, svd_ws);
    if (st != HPFC_OK) return st;
    for (j = 0; j < n; ++j)
        for (l = 0; l < svd_ws->k; ++l) {
            double s = 0.0;
            for (i = 0; i < f; ++i) s += Z[i][j] * svd_ws->V.a[i][l];
            V[j][l] = s;
        }
    for (j = 0; j < n; ++j)
        for (l = 0; l < svd_ws->k; ++l) svd_ws->V.a[j][l] = V[j][l];
    svd_ws->V.rows = n;
    svd_ws->n = n;
    return HPFC_OK;
}

hpfc_status hpfc_task_add(hpfc_nullspace *ns, const hpfc_mat *A, const double *b,
                          const hpfc_pinv_tol *tol, double *qdd, hpfc_mat *M_ws,
                          hpfc_svd *svd_ws, int *rank)
{
    double AQ[HPFC_MAT_MAX][HPFC_MAX_DOF];
    double r[HPFC_MAT_MAX];
    double dq[HPFC_MAX_DOF] = {0};
    int i, j, l, m, n, kept;
    hpfc_status st;

    if (rank) *rank = 0;
    if (ns == NULL || A == NULL || b == NULL || tol == NULL || qdd == NULL ||
        M_ws == NULL || svd_ws == NULL)
        return HPFC_E_NULL;
    m = A->rows;
    n = ns->n;
    if (A->cols != n || m < 1 || m > HPFC_MAT_MAX) return HPFC_E_DIM;

    if (m > n - ns->k && ns->k < n) {
        st = svd_in_range(ns, A, n - ns->k, M_ws, svd_ws);
    } else {
        /* M = A N = A - (A Q) Q' */
        for (i = 0; i < m; ++i)
            for (l = 0; l < ns->k; ++l) {
                double s = 0.0;
                for (j = 0; j < n; ++j) s += A->a[i][j] * ns->Q[j][l];
                AQ[i][l] = s;
            }
        M_ws->rows = m;
        M_ws->cols = n;
        for (i = 0; i < m; ++i)
            for (j = 0; j < n; ++j) {
                double s = A->a[i][j];
                for (l = 0; l < ns->k; ++l) s -= AQ[i][l] * ns->Q[j][l];
                M_ws->a[i][j] = s;
            }
        st = hpfc_svd_compute(M_ws, svd_ws);
    }
    if (st != HPFC_OK) return st;
    kept = hpfc_svd_rank(svd_ws, tol);
    /* Rows of M lie in range(N), so no more than n - k directions can be new; a larger
     * count could only come from round-off and would break Q's orthonormality. */
    if (kept > n - ns->k) kept = n - ns->k;

    /* r = b - A qdd;  qdd += V_r diag(1/s_r) U_r' r */
    for (i = 0; i < m; ++i) {
        double s = b[i];
        for (j = 0; j < n; ++j) s -= A->a[i][j] * qdd[j];
        r[i] = s;
    }
    for (j = 0; j < n; ++j) dq[j] = 0.0;
    for (l = 0; l < kept; ++l) {
        double c = 0.0;
        for (i = 0; i < m; ++i) c += svd_ws->U.a[i][l] * r[i];
        c /= svd_ws->s[l];
        for (j = 0; j < n; ++j) dq[j] += svd_ws->V.a[j][l] * c;
    }
    /* dq must lie in range(N_{i-1}). V_r does only up to round-off amplified by
     * ||A|| / s_min, so project again: it costs O(n k) and keeps the higher levels
     * exact to working precision instead of to 1e-9 when M is poorly conditioned. */
    hpfc_nullspace_project(ns, dq, dq);
    for (j = 0; j < n; ++j) qdd[j] += dq[j];

    /* N_i = N_{i-1} - V_r V_r': append the kept right singular vectors to Q, each
     * re-projected and re-normalised (Gram-Schmidt against all previous columns) so
     * that Q stays orthonormal to working precision level after level. */
    for (l = 0; l < kept; ++l) {
        double v[HPFC_MAX_DOF] = {0}, nv = 0.0;
        for (j = 0; j < n; ++j) v[j] = svd_ws->V.a[j][l];
        hpfc_nullspace_project(ns, v, v);
        for (j = 0; j < n; ++j) nv += v[j] * v[j];
        nv = sqrt(nv);
        if (nv < 0.5) break; /* cannot happen for a kept direction; never add noise */
        for (j = 0; j < n; ++j) ns->Q[j][ns->k] = v[j] / nv;
        ns->k++;
    }
    kept = l;
    if (rank) *rank = kept;
    return HPFC_OK;
}
