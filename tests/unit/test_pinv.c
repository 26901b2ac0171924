/* Tests of hpfc_svd_compute, hpfc_svd_rank and hpfc_pinv on more than 10^4 seeded
 * random matrices of every shape up to 7 x 7: Penrose conditions, singular values
 * against LAPACK dgesvd (the oracle), orthonormality, reconstruction, truncation. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "hpfc/svd.h"
#include "rng.h"

extern void dgesvd_(const char *jobu, const char *jobvt, const int *m, const int *n,
                    double *a, const int *lda, double *s, double *u, const int *ldu,
                    double *vt, const int *ldvt, double *work, const int *lwork,
                    int *info);

#define NMAX HPFC_MAT_MAX
#define PEN_TOL 1e-10  /* Penrose residuals, relative */
#define SV_TOL 1e-12   /* singular values vs LAPACK, relative to s_max */
#define ORTH_TOL 1e-12 /* |U'U - I|, |V'V - I| entrywise */
#define REC_TOL 1e-12  /* ||U S V' - A||_F / ||A||_F */

/* Worst figures of one class of matrices, printed at the end of its test. */
typedef struct {
    const char *name;
    long count;
    double pen[4];  /* relative residuals of the four Penrose conditions */
    double trunc;   /* | ||AXA - A||_F - ||discarded part||_F | / ||A||_F */
    double sv;      /* max |s - s_lapack| / s_max */
    double orth;
    double rec;
    int max_sweeps;
    long sum_sweeps;
    int cuts;             /* rtol discards a genuine singular value: AXA != A by design */
    int with_lapack;      /* also evaluate a LAPACK-based pseudoinverse, for scale */
    double lapack_pen[4]; /* its Penrose residuals */
} class_stats;

static class_stats stats_new(const char *name)
{
    class_stats cs;
    memset(&cs, 0, sizeof cs);
    cs.name = name;
    return cs;
}

static void stats_print(const class_stats *cs)
{
    print_message("%-22s %6ld matrices | Penrose AXA=A %.1e XAX=X %.1e (AX)'=AX %.1e "
                  "(XA)'=XA %.1e | trunc %.1e | sv-LAPACK %.1e | orth %.1e rec %.1e | "
                  "sweeps max %d mean %.2f\n",
                  cs->name, cs->count, cs->pen[0], cs->pen[1], cs->pen[2], cs->pen[3],
                  cs->trunc, cs->sv, cs->orth, cs->rec, cs->max_sweeps,
                  cs->count > 0 ? (double)cs->sum_sweeps / (double)cs->count : 0.0);
    if (cs->with_lapack)
        print_message("%-22s LAPACK dgesvd pinv, same truncation: Penrose %.1e %.1e %.1e %.1e\n",
                      cs->name, cs->lapack_pen[0], cs->lapack_pen[1], cs->lapack_pen[2],
                      cs->lapack_pen[3]);
}

/* ---- small dense helpers, products accumulated in long double so that the test's
 * own round-off stays below what it measures ---- */

static void set_dims(hpfc_mat *M, int rows, int cols)
{
    assert_int_equal(hpfc_mat_zero(M, rows, cols), HPFC_OK);
}

/* Frobenius norm, scaled so that entries near the overflow threshold are fine */
static double fro(const hpfc_mat *M)
{
    long double s = 0.0L, mx = 0.0L;
    int i, j;
    for (i = 0; i < M->rows; ++i)
        for (j = 0; j < M->cols; ++j)
            if (fabsl((long double)M->a[i][j]) > mx) mx = fabsl((long double)M->a[i][j]);
    if (mx == 0.0L) return 0.0;
    for (i = 0; i < M->rows; ++i)
        for (j = 0; j < M->cols; ++j) {
            long double x = (long double)M->a[i][j] / mx;
            s += x * x;
        }
    return (double)(mx * sqrtl(s));
}

/* C = A B, or C = A B - D when D is not NULL (subtraction inside the accumulator) */
static void mul_sub(const hpfc_mat *A, const hpfc_mat *B, const hpfc_mat *D, hpfc_mat *C)
{
    int i, j, l;
    assert_int_equal(A->cols, B->rows);
    set_dims(C, A->rows, B->cols);
    for (i = 0; i < A->rows; ++i)
        for (j = 0; j < B->cols; ++j) {
            long double s = D != NULL ? -(long double)D->a[i][j] : 0.0L;
            for (l = 0; l < A->cols; ++l) s += (long double)A->a[i][l] * (long double)B->a[l][j];
            C->a[i][j] = (double)s;
        }
}

/* ||M - M'||_F for square M */
static double asym(const hpfc_mat *M)
{
    long double s = 0.0L;
    int i, j;
    for (i = 0; i < M->rows; ++i)
        for (j = 0; j < M->cols; ++j) {
            long double d = (long double)M->a[i][j] - (long double)M->a[j][i];
            s += d * d;
        }
    return (double)sqrtl(s);
}

static double ratio(double num, double den)
{
    if (num == 0.0) return 0.0;
    return den > 0.0 ? num / den : (double)INFINITY;
}

static void random_gauss(rng_state *r, hpfc_mat *M, int rows, int cols)
{
    int i, j;
    set_dims(M, rows, cols);
    for (i = 0; i < rows; ++i)
        for (j = 0; j < cols; ++j) M->a[i][j] = rng_normal(r);
}

/* n x n orthogonal: Gram-Schmidt, twice, on Gaussian columns */
static void random_orthogonal(rng_state *r, hpfc_mat *Q, int n)
{
    int i, j, l, pass;
    random_gauss(r, Q, n, n);
    for (j = 0; j < n; ++j) {
        double nr = 0.0;
        for (pass = 0; pass < 2; ++pass)
            for (l = 0; l < j; ++l) {
                double d = 0.0;
                for (i = 0; i < n; ++i) d += Q->a[i][l] * Q->a[i][j];
                for (i = 0; i < n; ++i) Q->a[i][j] -= d * Q->a[i][l];
            }
        for (i = 0; i < n; ++i) nr += Q->a[i][j] * Q->a[i][j];
        nr = sqrt(nr);
        for (i = 0; i < n; ++i) Q->a[i][j] /= nr;
    }
}

/* A = U0(:,1:k) diag(s) V0(:,1:k)' for random orthogonal U0, V0 */
static void with_singular_values(rng_state *r, hpfc_mat *A, int m, int n, const double *s)
{
    hpfc_mat U0, V0;
    int i, j, l, k = m < n ? m : n;
    random_orthogonal(r, &U0, m);
    random_orthogonal(r, &V0, n);
    set_dims(A, m, n);
    for (i = 0; i < m; ++i)
        for (j = 0; j < n; ++j) {
            long double t = 0.0L;
            for (l = 0; l < k; ++l)
                t += (long double)U0.a[i][l] * (long double)s[l] * (long double)V0.a[j][l];
            A->a[i][j] = (double)t;
        }
}

/* singular values by LAPACK dgesvd, descending; returns its info */
static int lapack_sv(const hpfc_mat *A, double *s)
{
    double a[NMAX * NMAX], work[512], du[1], dvt[1];
    int m = A->rows, n = A->cols, lda = m, one = 1, lwork = 512, info = 0, i, j;
    for (j = 0; j < n; ++j)
        for (i = 0; i < m; ++i) a[j * m + i] = A->a[i][j];
    dgesvd_("N", "N", &m, &n, a, &lda, s, du, &one, dvt, &one, work, &lwork, &info);
    return info;
}

/* X = pinv(A) by LAPACK dgesvd keeping the leading r singular triplets */
static int lapack_pinv(const hpfc_mat *A, int r, hpfc_mat *X)
{
    double a[NMAX * NMAX], s[NMAX], u[NMAX * NMAX], vt[NMAX * NMAX], work[512];
    int m = A->rows, n = A->cols, lda = m, ldu = m, k = m < n ? m : n, ldvt = k;
    int lwork = 512, info = 0, i, j, q;
    for (j = 0; j < n; ++j)
        for (i = 0; i < m; ++i) a[j * m + i] = A->a[i][j];
    dgesvd_("S", "S", &m, &n, a, &lda, s, u, &ldu, vt, &ldvt, work, &lwork, &info);
    set_dims(X, n, m);
    for (i = 0; i < n; ++i)
        for (j = 0; j < m; ++j) {
            long double t = 0.0L;
            for (q = 0; q < r; ++q)
                t += (long double)vt[i * ldvt + q] * (long double)u[q * ldu + j] /
                     (long double)s[q];
            X->a[i][j] = (double)t;
        }
    return info;
}

/* Relative residuals of the four Penrose conditions, res[0..3] for AXA = A, XAX = X,
 * (AX)' = AX, (XA)' = XA; *axa_abs = ||AXA - A||_F. */
static void penrose(const hpfc_mat *A, const hpfc_mat *X, double *res, double *axa_abs)
{
    hpfc_mat T, R;
    mul_sub(A, X, NULL, &T); /* T = A X */
    mul_sub(&T, A, A, &R);   /* R = A X A - A */
    *axa_abs = fro(&R);
    res[0] = ratio(*axa_abs, fro(A));
    res[2] = ratio(asym(&T), fro(&T));
    mul_sub(X, A, NULL, &T); /* T = X A */
    res[3] = ratio(asym(&T), fro(&T));
    mul_sub(&T, X, X, &R); /* R = X A X - X */
    res[1] = ratio(fro(&R), fro(X));
}

static double max_abs_dev_identity(const hpfc_mat *Q)
{
    /* max |Q'Q - I| over the k x k Gram matrix of Q's columns */
    double worst = 0.0;
    int i, j, l;
    for (i = 0; i < Q->cols; ++i)
        for (j = 0; j < Q->cols; ++j) {
            long double s = i == j ? -1.0L : 0.0L;
            double d;
            for (l = 0; l < Q->rows; ++l) s += (long double)Q->a[l][i] * (long double)Q->a[l][j];
            d = fabs((double)s);
            if (d > worst) worst = d;
        }
    return worst;
}

static void upd(double *worst, double v)
{
    if (v > *worst || isnan(v)) *worst = v;
}

/* ---- the per-matrix check shared by every class ----
 * expect_rank < 0: not checked. pen_tol: bound for the relative Penrose residuals of
 * conditions 2-4, and for condition 1 after the intentionally discarded part (whose
 * size LAPACK gives) has been accounted for: by Eckart-Young ||AXA - A||_F must equal
 * the Frobenius norm of the singular values that were cut. */
static void check_matrix(const hpfc_mat *A, double rtol, double atol, int expect_rank,
                         double pen_tol, class_stats *cs)
{
    hpfc_pinv_tol tol;
    hpfc_svd d;
    hpfc_mat X, T, R, US;
    double sl[NMAX], pen[4], na, axa, cut2 = 0.0, smax, res;
    int i, j, l, rank = -1, k;
    hpfc_status st;

    tol.rtol = rtol;
    tol.atol = atol;
    st = hpfc_pinv(A, &tol, &X, &d, &rank);
    assert_int_equal(st, HPFC_OK);
    k = A->rows < A->cols ? A->rows : A->cols;
    assert_int_equal(d.m, A->rows);
    assert_int_equal(d.n, A->cols);
    assert_int_equal(d.k, k);
    assert_int_equal(X.rows, A->cols);
    assert_int_equal(X.cols, A->rows);
    assert_true(d.sweeps >= 1 && d.sweeps <= HPFC_SVD_MAX_SWEEPS);
    assert_int_equal(rank, hpfc_svd_rank(&d, &tol));
    if (expect_rank >= 0) {
        if (rank != expect_rank)
            print_message("%s: %dx%d rank %d expected %d (s0 %g s_last %g)\n", cs->name,
                          A->rows, A->cols, rank, expect_rank, d.s[0], d.s[k - 1]);
        assert_int_equal(rank, expect_rank);
    }
    cs->count++;
    cs->sum_sweeps += d.sweeps;
    if (d.sweeps > cs->max_sweeps) cs->max_sweeps = d.sweeps;

    /* singular values: sorted, non-negative, equal to LAPACK's */
    assert_int_equal(lapack_sv(A, sl), 0);
    smax = sl[0];
    for (i = 0; i < k; ++i) {
        double dev;
        assert_true(d.s[i] >= 0.0);
        if (i > 0) assert_true(d.s[i] <= d.s[i - 1]);
        dev = fabs(d.s[i] - sl[i]);
        if (smax > 0.0) dev /= smax;
        upd(&cs->sv, dev);
        assert_true(dev <= SV_TOL);
        if (i >= rank && smax > 0.0) cut2 += (sl[i] / smax) * (sl[i] / smax);
    }

    /* orthonormal singular vectors, also for zero singular values */
    assert_int_equal(d.U.rows, A->rows);
    assert_int_equal(d.U.cols, k);
    assert_int_equal(d.V.rows, A->cols);
    assert_int_equal(d.V.cols, k);
    res = max_abs_dev_identity(&d.U);
    if (max_abs_dev_identity(&d.V) > res) res = max_abs_dev_identity(&d.V);
    upd(&cs->orth, res);
    assert_true(res <= ORTH_TOL);

    /* U diag(s) V' = A */
    na = fro(A);
    set_dims(&US, A->rows, k);
    for (i = 0; i < A->rows; ++i)
        for (l = 0; l < k; ++l) US.a[i][l] = d.U.a[i][l] * d.s[l];
    set_dims(&R, A->rows, A->cols);
    for (i = 0; i < A->rows; ++i)
        for (j = 0; j < A->cols; ++j) {
            long double s = -(long double)A->a[i][j];
            for (l = 0; l < k; ++l) s += (long double)US.a[i][l] * (long double)d.V.a[j][l];
            R.a[i][j] = (double)s;
        }
    res = ratio(fro(&R), na);
    upd(&cs->rec, res);
    assert_true(res <= REC_TOL);

    /* Penrose conditions (pen_tol <= 0: recorded, not asserted) */
    penrose(A, &X, pen, &axa);
    for (i = 0; i < 4; ++i) upd(&cs->pen[i], pen[i]);
    res = ratio(fabs(axa - sqrt(cut2) * smax), na);
    upd(&cs->trunc, res);
    if (pen_tol > 0.0) {
        assert_true(res <= pen_tol);
        for (i = cs->cuts ? 1 : 0; i < 4; ++i) assert_true(pen[i] <= pen_tol);
    }
    if (cs->with_lapack) {
        /* the same truncation done with LAPACK's SVD, for scale */
        double lp[4], la;
        assert_int_equal(lapack_pinv(A, rank, &T), 0);
        penrose(A, &T, lp, &la);
        for (i = 0; i < 4; ++i) upd(&cs->lapack_pen[i], lp[i]);
    }
    if (rank == 0)
        for (i = 0; i < X.rows; ++i)
            for (j = 0; j < X.cols; ++j) assert_true(X.a[i][j] == 0.0);
}

/* ---- classes of random matrices ---- */

static void test_generic(void **state)
{
    class_stats cs = stats_new("generic (rtol 1e-12)");
    rng_state r;
    hpfc_mat A;
    int m, n, t;
    (void)state;
    rng_seed(&r, 1);
    for (m = 1; m <= NMAX; ++m)
        for (n = 1; n <= NMAX; ++n)
            for (t = 0; t < 70; ++t) {
                random_gauss(&r, &A, m, n);
                check_matrix(&A, 1e-12, 0.0, m < n ? m : n, PEN_TOL, &cs);
            }
    stats_print(&cs);
}

static void test_rank_deficient(void **state)
{
    class_stats cs = stats_new("rank-def. (rtol 1e-10)");
    rng_state r;
    hpfc_mat A, F, G;
    int m, n, t, k, rk;
    (void)state;
    rng_seed(&r, 2);
    for (m = 1; m <= NMAX; ++m)
        for (n = 1; n <= NMAX; ++n) {
            k = m < n ? m : n;
            if (k < 2) continue; /* rank 0 of a 1 x n is the all-zero class */
            for (t = 0; t < 60; ++t) {
                rk = rng_int(&r, 1, k - 1);
                random_gauss(&r, &F, m, rk);
                random_gauss(&r, &G, rk, n);
                mul_sub(&F, &G, NULL, &A);
                /* rtol 1e-10 cuts the round-off singular values, ~1e-16 s_max */
                check_matrix(&A, 1e-10, 0.0, rk, PEN_TOL, &cs);
            }
        }
    stats_print(&cs);
}

static void test_zero_rows_cols(void **state)
{
    class_stats cs = stats_new("zero rows/cols (1e-10)");
    rng_state r;
    hpfc_mat A;
    int m, n, t, i, j, zr[NMAX], zc[NMAX], nzr, nzc;
    (void)state;
    rng_seed(&r, 3);
    for (m = 1; m <= NMAX; ++m)
        for (n = 1; n <= NMAX; ++n)
            for (t = 0; t < 50; ++t) {
                do {
                    nzr = m;
                    nzc = n;
                    for (i = 0; i < m; ++i) nzr -= (zr[i] = rng_uniform(&r) < 0.3);
                    for (j = 0; j < n; ++j) nzc -= (zc[j] = rng_uniform(&r) < 0.3);
                } while (nzr == m && nzc == n);
                random_gauss(&r, &A, m, n);
                for (i = 0; i < m; ++i)
                    for (j = 0; j < n; ++j)
                        if (zr[i] || zc[j]) A.a[i][j] = 0.0;
                check_matrix(&A, 1e-10, 0.0, nzr < nzc ? nzr : nzc, PEN_TOL, &cs);
            }
    stats_print(&cs);
}

static void test_near_singular(void **state)
{
    class_stats cut = stats_new("near-sing. cut (1e-6)");
    class_stats kept = stats_new("near-sing. kept (1e-12)");
    rng_state r;
    hpfc_mat A;
    double s[NMAX];
    int m, n, t, i, k;
    (void)state;
    cut.cuts = 1;
    kept.with_lapack = 1;
    rng_seed(&r, 4);
    for (m = 1; m <= NMAX; ++m)
        for (n = 1; n <= NMAX; ++n) {
            k = m < n ? m : n;
            if (k < 2) continue; /* one singular value cannot be small relative to itself */
            for (t = 0; t < 40; ++t) {
                s[0] = 1.0;
                for (i = 1; i < k - 1; ++i) s[i] = rng_range(&r, 0.1, 1.0);
                s[k - 1] = 1e-8;
                with_singular_values(&r, &A, m, n, s);
                /* rtol 1e-6 discards the 1e-8 value: conditions 2-4 hold to 1e-10, and
                 * condition 1 misses A by exactly that singular value */
                check_matrix(&A, 1e-6, 0.0, k - 1, PEN_TOL, &cut);
                /* rtol 1e-12 keeps it: cond(A_r) = 1e8, and a double-precision
                 * pseudoinverse, LAPACK's included, meets the conditions only to about
                 * eps * cond ~ 1e-8..1e-7, so 1e-6 is asserted here; the LAPACK line
                 * printed with this class shows the same order */
                check_matrix(&A, 1e-12, 0.0, k, 1e-6, &kept);
            }
        }
    stats_print(&cut);
    stats_print(&kept);
}

static void test_badly_scaled(void **state)
{
    class_stats cs = stats_new("badly scaled (1e-6)");
    rng_state r;
    hpfc_mat A;
    double dr[NMAX], dc[NMAX];
    int m, n, t, i, j, a, b, expect;
    (void)state;
    rng_seed(&r, 5);
    for (m = 1; m <= NMAX; ++m)
        for (n = 1; n <= NMAX; ++n)
            for (t = 0; t < 50; ++t) {
                /* rows and columns scaled by 1e6 or 1e-6 each: the entries span 1e24 and
                 * the singular values fall in clusters 1e12 apart */
                a = 0;
                b = 0;
                for (i = 0; i < m; ++i) {
                    int big = rng_uniform(&r) < 0.5;
                    a += big;
                    dr[i] = big ? 1e6 : 1e-6;
                }
                for (j = 0; j < n; ++j) {
                    int big = rng_uniform(&r) < 0.5;
                    b += big;
                    dc[j] = big ? 1e6 : 1e-6;
                }
                random_gauss(&r, &A, m, n);
                for (i = 0; i < m; ++i)
                    for (j = 0; j < n; ++j) A.a[i][j] *= dr[i] * dc[j];
                /* size of the top cluster, the part rtol 1e-6 keeps */
                if (a > 0 && b > 0) expect = a < b ? a : b;
                else if (a == 0 && b == 0) expect = m < n ? m : n;
                else if (a == 0) expect = m < b ? m : b;
                else expect = a < n ? a : n;
                check_matrix(&A, 1e-6, 0.0, expect, PEN_TOL, &cs);
            }
    stats_print(&cs);
}

static void test_all_zero(void **state)
{
    class_stats cs = stats_new("all-zero (1e-12, 0)");
    hpfc_mat A;
    hpfc_svd d;
    int m, n, i;
    (void)state;
    for (m = 1; m <= NMAX; ++m)
        for (n = 1; n <= NMAX; ++n) {
            set_dims(&A, m, n);
            check_matrix(&A, 1e-12, 0.0, 0, PEN_TOL, &cs);
            check_matrix(&A, 0.0, 0.0, 0, PEN_TOL, &cs); /* s > 0 fails for s = 0 */
            assert_int_equal(hpfc_svd_compute(&A, &d), HPFC_OK);
            for (i = 0; i < d.k; ++i) assert_true(d.s[i] == 0.0);
        }
    stats_print(&cs);
}

/* Matrices chosen to break a careless Jacobi: repeated and opposite rows, exact
 * orthogonality, equal singular values, graded rows and columns over 1e+-150, entries
 * whose squares underflow, single huge or tiny entries. cond(A) reaches 1e300; with
 * rtol 1e-12 every check of the random classes still applies. */
static void test_structured(void **state)
{
    class_stats cs = stats_new("structured (1e-12)");
    rng_state r;
    hpfc_mat A;
    int m, n, v, i, j, t;
    (void)state;
    rng_seed(&r, 12);
    for (m = 1; m <= NMAX; ++m)
        for (n = 1; n <= NMAX; ++n)
            for (v = 0; v < 9; ++v)
                for (t = 0; t < 4; ++t) {
                    random_gauss(&r, &A, m, n);
                    for (i = 0; i < m; ++i)
                        for (j = 0; j < n; ++j) switch (v) {
                            case 0: A.a[i][j] = 1.0; break;                   /* rank 1 */
                            case 1: A.a[i][j] = (i & 1) ? -A.a[0][j] : A.a[0][j]; break;
                            case 2: A.a[i][j] = i == j ? 3.0 : 0.0; break;    /* equal s */
                            case 3: A.a[i][j] = i == j ? (double)(i + 1) : 0.0; break;
                            case 4: A.a[i][j] *= pow(10.0, 50.0 * (double)(i - j)); break;
                            case 5: A.a[i][j] *= pow(10.0, 150.0 * (double)((i + j) % 3 - 1));
                                    break;
                            case 6: if (i == 0 && j == 0) A.a[i][j] = 1e300; break;
                            case 7: A.a[i][j] *= 1e-305; break; /* squares underflow */
                            default: if (i == m - 1 && j == n - 1) A.a[i][j] = 1e-300; break;
                            }
                    check_matrix(&A, 1e-12, 0.0, -1, PEN_TOL, &cs);
                }
    stats_print(&cs);
}

/* ---- truncation ---- */

static double norm2(const hpfc_mat *M)
{
    double s[NMAX];
    assert_int_equal(lapack_sv(M, s), 0);
    return s[0];
}

static void test_truncation_relative(void **state)
{
    static const int shapes[][2] = {{3, 3}, {3, 7}, {7, 3}, {5, 4}, {4, 6}, {7, 7}};
    rng_state r;
    hpfc_mat A, X;
    hpfc_pinv_tol tol;
    double s[NMAX] = {1.0, 0.5, 0.005, 0, 0, 0, 0};
    int q, t, rank;
    (void)state;
    rng_seed(&r, 6);
    for (q = 0; q < (int)(sizeof shapes / sizeof shapes[0]); ++q)
        for (t = 0; t < 20; ++t) {
            with_singular_values(&r, &A, shapes[q][0], shapes[q][1], s);
            tol.rtol = 0.01;
            tol.atol = 0.0;
            assert_int_equal(hpfc_pinv(&A, &tol, &X, NULL, &rank), HPFC_OK);
            assert_int_equal(rank, 2);
            assert_true(fabs(norm2(&X) - 2.0) <= 1e-12);
            tol.rtol = 0.001; /* now 0.005 is kept and dominates the pseudoinverse */
            assert_int_equal(hpfc_pinv(&A, &tol, &X, NULL, &rank), HPFC_OK);
            assert_int_equal(rank, 3);
            assert_true(fabs(norm2(&X) - 200.0) <= 1e-9);
            tol.rtol = 0.0; /* the absolute floor also applies alone */
            tol.atol = 0.6;
            assert_int_equal(hpfc_pinv(&A, &tol, &X, NULL, &rank), HPFC_OK);
            assert_int_equal(rank, 1);
            assert_true(fabs(norm2(&X) - 1.0) <= 1e-12);
        }
}

static void test_truncation_absolute(void **state)
{
    rng_state r;
    hpfc_mat A, X;
    hpfc_pinv_tol tol;
    hpfc_svd d;
    int m, n, i, j, rank;
    (void)state;
    rng_seed(&r, 7);
    for (m = 1; m <= NMAX; ++m)
        for (n = 1; n <= NMAX; ++n) {
            set_dims(&A, m, n);
            for (i = 0; i < m; ++i)
                for (j = 0; j < n; ++j) A.a[i][j] = rng_range(&r, -1.5e-16, 1.5e-16);
            tol.rtol = 0.01;
            tol.atol = 1e-9;
            assert_int_equal(hpfc_pinv(&A, &tol, &X, &d, &rank), HPFC_OK);
            assert_int_equal(rank, 0);
            assert_int_equal(X.rows, n);
            assert_int_equal(X.cols, m);
            for (i = 0; i < n; ++i)
                for (j = 0; j < m; ++j) assert_true(X.a[i][j] == 0.0);
            /* without the floor the relative rule alone would invert this noise */
            tol.atol = 0.0;
            assert_true(hpfc_svd_rank(&d, &tol) >= 1);
        }
}

/* ---- the danger case of the task hierarchy: products with a projector have
 * singular values that are zero in theory and round-off in practice ---- */

static void projector_from(const hpfc_svd *d, int kept, hpfc_mat *N)
{
    int i, j, l, n = d->n;
    assert_int_equal(hpfc_mat_identity(N, n), HPFC_OK);
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j)
            for (l = 0; l < kept; ++l) N->a[i][j] -= d->V.a[i][l] * d->V.a[j][l];
}

static void test_projected_tasks(void **state)
{
    static const int rows_b[] = {3, 4, 6};
    rng_state r;
    hpfc_mat A1, B, N1, N2, M, X;
    hpfc_svd d1, d2, d3;
    hpfc_pinv_tol tol;
    int t, q, r1, r2, r3, i, j, l, max_sweeps = 0;
    double worst = 0.0;
    (void)state;
    rng_seed(&r, 8);
    tol.rtol = 0.01;
    tol.atol = 0.0;
    for (t = 0; t < 300; ++t) {
        random_gauss(&r, &A1, 4, 7);
        assert_int_equal(hpfc_pinv(&A1, &tol, &X, &d1, &r1), HPFC_OK);
        projector_from(&d1, r1, &N1); /* rank 7 - r1 */
        for (q = 0; q < 3; ++q) {
            double x2;
            random_gauss(&r, &B, rows_b[q], 7);
            mul_sub(&B, &N1, NULL, &M);
            tol.atol = 0.0;
            assert_int_equal(hpfc_pinv(&M, &tol, &X, &d2, &r2), HPFC_OK);
            if (d2.sweeps > max_sweeps) max_sweeps = d2.sweeps;
            /* rows of M lie in range(N1), 7 - r1 = 3 dimensions: a 4th or higher
             * singular value is round-off and must not be inverted */
            assert_true(r2 >= 1 && r2 <= 7 - r1);
            assert_true(r2 <= 3);
            x2 = norm2(&X);
            /* the truncation guarantees ||X|| = 1/s_r <= 1/(rtol s_0) */
            assert_true(x2 <= (1.0 + 1e-12) / (tol.rtol * d2.s[0]));
            assert_true(x2 < 1e6);
            if (x2 * d2.s[0] > worst) worst = x2 * d2.s[0];

            /* next level: N2 = N1 - V_r V_r' is zero in theory for r2 = 3; with an
             * absolute floor pinv(I N2) has rank 0, no round-off is inverted */
            if (r2 == 7 - r1) {
                assert_int_equal(hpfc_mat_identity(&N2, 7), HPFC_OK);
                for (i = 0; i < 7; ++i)
                    for (j = 0; j < 7; ++j) {
                        N2.a[i][j] = N1.a[i][j];
                        for (l = 0; l < r2; ++l) N2.a[i][j] -= d2.V.a[i][l] * d2.V.a[j][l];
                    }
                tol.atol = 1e-9;
                assert_int_equal(hpfc_pinv(&N2, &tol, &X, &d3, &r3), HPFC_OK);
                assert_int_equal(r3, 0);
                assert_true(d3.s[0] < 1e-13);
            }
        }
    }
    print_message("projected tasks: 900 B N, max ||pinv(B N)|| * s_max(B N) = %.3g (bound "
                  "1/rtol = 100), max sweeps %d\n", worst, max_sweeps);
}

/* ---- exceptional inputs ---- */

static void assert_zero_block(const hpfc_mat *X, int rows, int cols)
{
    int i, j;
    assert_int_equal(X->rows, rows);
    assert_int_equal(X->cols, cols);
    for (i = 0; i < rows; ++i)
        for (j = 0; j < cols; ++j) assert_true(X->a[i][j] == 0.0);
}

static void test_nonfinite(void **state)
{
    const double bad[3] = {(double)NAN, (double)INFINITY, -(double)INFINITY};
    rng_state r;
    hpfc_mat A, X;
    hpfc_svd d;
    hpfc_pinv_tol tol = {0.01, 0.0};
    int m, n, q, rank;
    (void)state;
    rng_seed(&r, 9);
    for (m = 1; m <= NMAX; ++m)
        for (n = 1; n <= NMAX; ++n)
            for (q = 0; q < 3; ++q) {
                random_gauss(&r, &A, m, n);
                A.a[rng_int(&r, 0, m - 1)][rng_int(&r, 0, n - 1)] = bad[q];
                rank = 5;
                X.a[0][0] = 3.0;
                assert_int_equal(hpfc_pinv(&A, &tol, &X, &d, &rank), HPFC_E_NONFINITE);
                assert_int_equal(rank, 0);
                assert_zero_block(&X, n, m);
                assert_int_equal(hpfc_svd_rank(&d, &tol), 0);
                assert_int_equal(hpfc_svd_compute(&A, &d), HPFC_E_NONFINITE);
                assert_int_equal(hpfc_svd_rank(&d, &tol), 0);
                assert_int_equal(d.k, m < n ? m : n);
                assert_true(d.s[0] == 0.0);
            }
}

static void test_bad_dims(void **state)
{
    static const int dims[][2] = {{0, 3}, {3, 0}, {0, 0}, {-1, 2}, {2, -1},
                                  {NMAX + 1, 2}, {2, NMAX + 1}};
    hpfc_mat A, X;
    hpfc_svd d;
    hpfc_pinv_tol tol = {0.01, 0.0};
    int q, rank;
    (void)state;
    for (q = 0; q < (int)(sizeof dims / sizeof dims[0]); ++q) {
        set_dims(&A, 2, 2);
        A.a[0][0] = 1.0;
        A.rows = dims[q][0];
        A.cols = dims[q][1];
        rank = 5;
        assert_int_equal(hpfc_pinv(&A, &tol, &X, &d, &rank), HPFC_E_DIM);
        assert_int_equal(rank, 0);
        assert_zero_block(&X, 0, 0);
        assert_int_equal(hpfc_svd_compute(&A, &d), HPFC_E_DIM);
        assert_int_equal(d.k, 0);
        assert_int_equal(hpfc_svd_rank(&d, &tol), 0);
    }
}

static void test_null_and_tol(void **state)
{
    const double badv[5] = {-1.0, -1e-300, (double)NAN, (double)INFINITY, -(double)INFINITY};
    rng_state r;
    hpfc_mat A, X;
    hpfc_svd d;
    hpfc_pinv_tol tol = {0.01, 0.0};
    int rank, q;
    (void)state;
    rng_seed(&r, 10);
    random_gauss(&r, &A, 3, 5);
    assert_int_equal(hpfc_pinv(NULL, &tol, &X, &d, &rank), HPFC_E_NULL);
    assert_int_equal(hpfc_pinv(&A, &tol, NULL, &d, &rank), HPFC_E_NULL);
    assert_int_equal(hpfc_pinv(&A, NULL, &X, &d, &rank), HPFC_E_NULL);
    assert_zero_block(&X, 5, 3);
    assert_int_equal(hpfc_svd_compute(NULL, &d), HPFC_E_NULL);
    assert_int_equal(hpfc_svd_compute(&A, NULL), HPFC_E_NULL);
    assert_int_equal(hpfc_svd_compute(&A, &d), HPFC_OK);
    assert_int_equal(hpfc_svd_rank(NULL, &tol), 0);
    assert_int_equal(hpfc_svd_rank(&d, NULL), 0);
    assert_int_equal(hpfc_svd_rank(&d, &tol), 3);
    /* d and rank are optional */
    assert_int_equal(hpfc_pinv(&A, &tol, &X, NULL, NULL), HPFC_OK);

    for (q = 0; q < 5; ++q) {
        tol.rtol = badv[q];
        tol.atol = 0.0;
        assert_int_equal(hpfc_pinv(&A, &tol, &X, &d, &rank), HPFC_E_RANGE);
        assert_zero_block(&X, 5, 3);
        assert_int_equal(rank, 0);
        assert_int_equal(hpfc_svd_compute(&A, &d), HPFC_OK);
        assert_int_equal(hpfc_svd_rank(&d, &tol), 0);
        tol.rtol = 0.01;
        tol.atol = badv[q];
        assert_int_equal(hpfc_pinv(&A, &tol, &X, &d, &rank), HPFC_E_RANGE);
        assert_zero_block(&X, 5, 3);
        assert_int_equal(hpfc_svd_rank(&d, &tol), 0);
    }
}

/* s(c A) = c s(A) far outside the range where squares of entries are representable */
static void test_extreme_scale(void **state)
{
    static const double scales[] = {1e300, 1e-300, 1e-150, 1e150, 0x1p-1000};
    rng_state r;
    hpfc_mat A, B;
    hpfc_svd d0, d1;
    int m, n, q, i, j, t;
    (void)state;
    rng_seed(&r, 11);
    for (t = 0; t < 5; ++t)
        for (m = 1; m <= NMAX; ++m)
            for (n = 1; n <= NMAX; ++n) {
                random_gauss(&r, &A, m, n);
                assert_int_equal(hpfc_svd_compute(&A, &d0), HPFC_OK);
                for (q = 0; q < (int)(sizeof scales / sizeof scales[0]); ++q) {
                    set_dims(&B, m, n);
                    for (i = 0; i < m; ++i)
                        for (j = 0; j < n; ++j) B.a[i][j] = A.a[i][j] * scales[q];
                    assert_int_equal(hpfc_svd_compute(&B, &d1), HPFC_OK);
                    for (i = 0; i < d1.k; ++i)
                        assert_true(fabs(d1.s[i] / scales[q] - d0.s[i]) <= 1e-12 * d0.s[0]);
                    assert_true(max_abs_dev_identity(&d1.U) <= ORTH_TOL);
                    assert_true(max_abs_dev_identity(&d1.V) <= ORTH_TOL);
                }
            }
}

/* Subnormal input carries only a few significant bits: the SVD must still return
 * orthonormal vectors and singular values equal to LAPACK's to that resolution. */
static void test_subnormal(void **state)
{
    rng_state r;
    hpfc_mat A;
    hpfc_svd d;
    double sl[NMAX];
    int m, n, i, j;
    (void)state;
    rng_seed(&r, 13);
    for (m = 1; m <= NMAX; ++m)
        for (n = 1; n <= NMAX; ++n) {
            random_gauss(&r, &A, m, n);
            for (i = 0; i < m; ++i)
                for (j = 0; j < n; ++j) A.a[i][j] *= 0x1p-1060; /* ~2^14 ulps of 2^-1074 */
            assert_int_equal(hpfc_svd_compute(&A, &d), HPFC_OK);
            assert_int_equal(lapack_sv(&A, sl), 0);
            assert_true(max_abs_dev_identity(&d.U) <= ORTH_TOL);
            assert_true(max_abs_dev_identity(&d.V) <= ORTH_TOL);
            for (i = 0; i < d.k; ++i)
                assert_true(fabs(d.s[i] - sl[i]) <= 1e-3 * sl[0] + 0x1p-1070);
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_generic),
        cmocka_unit_test(test_rank_deficient),
        cmocka_unit_test(test_zero_rows_cols),
        cmocka_unit_test(test_near_singular),
        cmocka_unit_test(test_badly_scaled),
        cmocka_unit_test(test_all_zero),
        cmocka_unit_test(test_structured),
        cmocka_unit_test(test_truncation_relative),
        cmocka_unit_test(test_truncation_absolute),
        cmocka_unit_test(test_projected_tasks),
        cmocka_unit_test(test_nonfinite),
        cmocka_unit_test(test_bad_dims),
        cmocka_unit_test(test_null_and_tol),
        cmocka_unit_test(test_extreme_scale),
        cmocka_unit_test(test_subnormal),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
