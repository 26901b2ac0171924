/* SVD and truncated pseudoinverse of hpfc (see hpfc/svd.h) by one-sided Jacobi
 * (Hestenes) rotations (the kernel of jacobi.h) on the short side of the matrix: a k x n
 * task with k <= n costs rotations of k rows of length n, never an n x n problem. */
#include "hpfc/svd.h"

#include "finite.h"
#include "jacobi.h"

#include <float.h>
#include <math.h>
#include <stddef.h>

static void svd_clear(hpfc_svd *d)
{
    int i;
    d->m = 0;
    d->n = 0;
    d->k = 0;
    d->sweeps = 0;
    for (i = 0; i < HPFC_MAT_MAX; ++i) d->s[i] = 0.0;
    d->U.rows = 0;
    d->U.cols = 0;
    d->V.rows = 0;
    d->V.cols = 0;
}

/* Decomposition of the m x n zero matrix, with canonical singular vectors: what a
 * caller that ignores an error status still gets, so nothing is ever inverted. */
static void svd_set_zero(hpfc_svd *d, int m, int n)
{
    int i, j, k = m < n ? m : n;
    svd_clear(d);
    d->m = m;
    d->n = n;
    d->k = k;
    d->U.rows = m;
    d->U.cols = k;
    d->V.rows = n;
    d->V.cols = k;
    for (i = 0; i < m; ++i)
        for (j = 0; j < k; ++j) d->U.a[i][j] = i == j ? 1.0 : 0.0;
    for (i = 0; i < n; ++i)
        for (j = 0; j < k; ++j) d->V.a[i][j] = i == j ? 1.0 : 0.0;
}

static int tol_ok(const hpfc_pinv_tol *tol)
{
    /* the comparisons are false for NaN, the upper bounds exclude +Inf */
    return tol->rtol >= 0.0 && tol->rtol <= DBL_MAX && tol->atol >= 0.0 &&
           tol->atol <= DBL_MAX;
}

/* Replaces each row flagged in zero[] (first L entries) by a unit vector orthogonal to
 * all unflagged rows, which must be orthonormal: Gram-Schmidt on the canonical vector
 * that keeps the largest residual, at least 1/L in square, twice for full accuracy. */
static void complete_rows(jacobi_row *wr, int *zero, int k, int L)
{
    int z, q, p, pass, best;
    for (z = 0; z < k; ++z) {
        double *wz = wr[z];
        double bestsc = -1.0, s2 = 0.0, inv;
        if (!zero[z]) continue;
        best = 0;
        for (p = 0; p < L; ++p) {
            double sc = 1.0;
            for (q = 0; q < k; ++q)
                if (!zero[q]) sc -= wr[q][p] * wr[q][p];
            if (sc > bestsc) {
                bestsc = sc;
                best = p;
            }
        }
        for (p = 0; p < L; ++p) wz[p] = 0.0;
        wz[best] = 1.0;
        for (pass = 0; pass < 2; ++pass)
            for (q = 0; q < k; ++q) {
                const double *wq = wr[q];
                double dot = 0.0;
                if (zero[q]) continue;
                for (p = 0; p < L; ++p) dot += wz[p] * wq[p];
                for (p = 0; p < L; ++p) wz[p] -= dot * wq[p];
            }
        for (p = 0; p < L; ++p) s2 += wz[p] * wz[p];
        inv = 1.0 / sqrt(s2);
        for (p = 0; p < L; ++p) wz[p] *= inv;
        zero[z] = 0;
    }
}

hpfc_status hpfc_svd_compute(const hpfc_mat *A, hpfc_svd *out)
{
    jacobi_row w[HPFC_MAT_MAX];
    double nrm[HPFC_MAT_MAX], ref[HPFC_MAT_MAX], sv[HPFC_MAT_MAX];
    int zero[HPFC_MAT_MAX], perm[HPFC_MAT_MAX];
    int m, n, k, L, lw, cw, tall, i, j, p, e, sweeps, nzero;
    double amax, scale, unscale, f2, zero2;
    hpfc_mat *P, *D;

    if (out == NULL) return HPFC_E_NULL;
    if (A == NULL) {
        svd_clear(out);
        return HPFC_E_NULL;
    }
    m = A->rows;
    n = A->cols;
    if (m < 1 || m > HPFC_MAT_MAX || n < 1 || n > HPFC_MAT_MAX) {
        svd_clear(out);
        return HPFC_E_DIM;
    }

    /* NaN for a NaN in A, infinite for an infinity */
    amax = hpfc_mat_max_abs(A);
    if (!hpfc_is_finite(amax)) {
        svd_set_zero(out, m, n);
        return HPFC_E_NONFINITE;
    }
    /* An exact power-of-two scaling (no rounding) puts the entries near 1, so squared
     * norms neither overflow nor underflow whatever the units of A (jacobi.h asks for
     * ||A||_F^2 in [2^-110, 2^60]: the clamp of e keeps it above 2^-108). */
    (void)frexp(amax, &e);
    if (e > 1020) e = 1020;
    if (e < -1020) e = -1020;
    scale = ldexp(1.0, -e);
    unscale = ldexp(1.0, e);

    /* Row i: the i-th short-side vector (first lw entries, zero beyond L), then its row
     * of the transposed rotation accumulator (cw entries from lw, e_i to begin with), so
     * that one row operation updates both and the accumulator never needs a transpose. */
    tall = m > n;
    k = tall ? n : m;
    L = tall ? m : n;
    lw = JACOBI_PAD(L);
    cw = JACOBI_PAD(k);
    f2 = 0.0;
    for (i = 0; i < k; ++i) {
        double *wi = w[i], s2 = 0.0;
        for (p = 0; p < 2 * JACOBI_W; ++p) wi[p] = 0.0;
        if (tall)
            for (p = 0; p < L; ++p) wi[p] = A->a[p][i] * scale;
        else
            for (p = 0; p < L; ++p) wi[p] = A->a[i][p] * scale;
        wi[lw + i] = 1.0;
        for (p = 0; p < L; ++p) s2 += wi[p] * wi[p];
        nrm[i] = s2;
        f2 += s2;
    }
    zero2 = jacobi_zero2(f2);
    jacobi_sort(w, nrm, k, lw + cw);
    for (i = 0; i < k; ++i) ref[i] = nrm[i];
    sweeps = jacobi_sweeps(w, nrm, ref, k, zero2, lw, cw);
    jacobi_values(w, nrm, k, zero2, lw, sv, perm);

    /* The rows are now orthogonal: row norms are the singular values and the
     * normalised rows the singular vectors of the long side. A row frozen as
     * negligible was not orthogonalised: it is replaced, whatever its final norm. */
    nzero = 0;
    for (i = 0; i < k; ++i) {
        zero[i] = nrm[i] <= zero2;
        if (zero[i]) {
            ++nzero;
        } else {
            const double inv = 1.0 / sv[i];
            for (p = 0; p < L; ++p) w[i][p] *= inv;
        }
    }
    if (nzero > 0) complete_rows(w, zero, k, L);

    /* m <= n: rows of A were rotated, so the accumulator is U and the rows give V;
     * m > n: the same on A', with the roles of U and V exchanged. */
    P = tall ? &out->V : &out->U;
    D = tall ? &out->U : &out->V;
    P->rows = k;
    P->cols = k;
    D->rows = L;
    D->cols = k;
    for (j = 0; j < k; ++j) {
        const double *row = w[perm[j]];
        out->s[j] = sv[perm[j]] * unscale;
        for (p = 0; p < L; ++p) D->a[p][j] = row[p];
        for (p = 0; p < k; ++p) P->a[p][j] = row[lw + p];
    }
    for (j = k; j < HPFC_MAT_MAX; ++j) out->s[j] = 0.0;
    out->m = m;
    out->n = n;
    out->k = k;
    out->sweeps = sweeps < 0 ? HPFC_SVD_MAX_SWEEPS : sweeps;
    return sweeps < 0 ? HPFC_E_NO_CONVERGENCE : HPFC_OK;
}

int hpfc_svd_rank(const hpfc_svd *d, const hpfc_pinv_tol *tol)
{
    int i, r = 0;
    double thr;
    if (d == NULL || tol == NULL || !tol_ok(tol)) return 0;
    if (d->k < 1 || d->k > HPFC_MAT_MAX) return 0;
    thr = tol->rtol * d->s[0];
    if (thr < tol->atol) thr = tol->atol;
    /* s is sorted, so the kept values are a prefix; a NaN threshold keeps none */
    for (i = 0; i < d->k && d->s[i] > thr; ++i) ++r;
    return r;
}

hpfc_status hpfc_pinv(const hpfc_mat *A, const hpfc_pinv_tol *tol, hpfc_mat *X,
                      hpfc_svd *d, int *rank)
{
    hpfc_svd local;
    /* assigned in two steps: only the address of local is taken here */
    hpfc_svd *sv = &local;
    double xb[HPFC_MAT_MAX][JACOBI_PAD(HPFC_MAT_MAX)], u[JACOBI_PAD(HPFC_MAT_MAX)];
    hpfc_status st;
    int m, n, mp, r, i, j, q;

    if (d != NULL) sv = d;
    if (rank != NULL) *rank = 0;
    if (X == NULL || A == NULL) {
        if (X != NULL) (void)hpfc_mat_zero(X, 0, 0);
        if (d != NULL) svd_clear(d);
        return HPFC_E_NULL;
    }
    m = A->rows;
    n = A->cols;
    if (m < 1 || m > HPFC_MAT_MAX || n < 1 || n > HPFC_MAT_MAX) {
        (void)hpfc_mat_zero(X, 0, 0);
        if (d != NULL) svd_clear(d);
        return HPFC_E_DIM;
    }
    if (tol == NULL || !tol_ok(tol)) {
        (void)hpfc_mat_zero(X, n, m);
        if (d != NULL) svd_clear(d);
        return tol == NULL ? HPFC_E_NULL : HPFC_E_RANGE;
    }
    st = hpfc_svd_compute(A, sv);
    if (st != HPFC_OK) {
        (void)hpfc_mat_zero(X, n, m);
        return st;
    }
    r = hpfc_svd_rank(sv, tol);

    /* X = sum over kept q of v_q (u_q / s_q)', built in rows padded to 4 lanes like the
     * Jacobi rows; A is no longer read, so X may be A */
    mp = JACOBI_PAD(m);
    for (i = 0; i < n; ++i)
        for (j = 0; j < mp; ++j) xb[i][j] = 0.0;
    for (j = m; j < mp; ++j) u[j] = 0.0;
    for (q = 0; q < r; ++q) {
        double inv = 1.0 / sv->s[q];
        for (j = 0; j < m; ++j) u[j] = sv->U.a[j][q] * inv;
        for (i = 0; i < n; ++i) {
            double v = sv->V.a[i][q], *xi = xb[i];
            for (j = 0; j < mp; j += 4) {
                double x0 = xi[j] + v * u[j], x1 = xi[j + 1] + v * u[j + 1];
                double x2 = xi[j + 2] + v * u[j + 2], x3 = xi[j + 3] + v * u[j + 3];
                xi[j] = x0;
                xi[j + 1] = x1;
                xi[j + 2] = x2;
                xi[j + 3] = x3;
            }
        }
    }
    X->rows = n;
    X->cols = m;
    for (i = 0; i < n; ++i)
        for (j = 0; j < m; ++j) X->a[i][j] = xb[i][j];
    if (rank != NULL) *rank = r;
    return HPFC_OK;
}
