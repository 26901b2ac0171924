/* The basis form of the task-priority recursion against the textbook form of
 * the paper's eqs. 5-7 (docs/method.md sec. 5) computed with explicit n x n matrices:
 *   qdd_i = qdd_{i-1} + pinv(A_i N_{i-1}) (b_i - A_i qdd_{i-1})
 *   N_i   = N_{i-1} (I - pinv(A_i N_{i-1}) A_i N_{i-1})                       */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "hpfc/hpfc.h"
#include "priority.h" /* private: the recursion, src/priority.h */
#include "rng.h"

/* LAPACK, the oracle of the damped level (linked into this test only) */
extern void dgesvd_(const char *jobu, const char *jobvt, const int *m, const int *n,
                    double *a, const int *lda, double *s, double *u, const int *ldu,
                    double *vt, const int *ldvt, double *work, const int *lwork, int *info);

static void random_task(rng_state *r, int m, int n, int rank, hpfc_mat *A, double *b)
{
    hpfc_mat L, R;
    int i, j;
    /* rank-deficient tasks as products of random factors */
    hpfc_mat_zero(&L, m, rank);
    hpfc_mat_zero(&R, rank, n);
    for (i = 0; i < m; ++i)
        for (j = 0; j < rank; ++j) L.a[i][j] = rng_normal(r);
    for (i = 0; i < rank; ++i)
        for (j = 0; j < n; ++j) R.a[i][j] = rng_normal(r);
    assert_int_equal(hpfc_mat_mul(&L, &R, A), HPFC_OK);
    for (i = 0; i < m; ++i) b[i] = rng_normal(r);
}

static double max_diff(const hpfc_mat *A, const hpfc_mat *B)
{
    double d = 0.0;
    int i, j;
    for (i = 0; i < A->rows; ++i)
        for (j = 0; j < A->cols; ++j) d = fmax(d, fabs(A->a[i][j] - B->a[i][j]));
    return d;
}

static void test_against_explicit_recursion(void **st)
{
    rng_state r;
    /* The explicit form multiplies round-off by 1/s_min at every level, so the
     * comparison is only meaningful where the kept singular values are well above
     * the cut-off: trials with a kept s < 1e-4 s_max, or a dropped s within reach of
     * the explicit form's noise, are counted and skipped (the basis form is the one
     * that stays exact there; that is why hpfc uses it). */
    hpfc_pinv_tol tol = {1e-8, 1e-8};
    double worst_q = 0.0, worst_N = 0.0, worst_sym = 0.0;
    int trial, skipped = 0, compared = 0;
    (void)st;
    rng_seed(&r, 7);
    for (trial = 0; trial < 3000; ++trial) {
        int n = rng_int(&r, 2, HPFC_MAX_DOF), levels = rng_int(&r, 1, 3), lv, i, j;
        hpfc_nullspace ns;
        hpfc_mat N, I, Ntmp, M, X, XM, IX, Nb;
        hpfc_svd sv;
        double qdd[HPFC_MAX_DOF] = {0}, qref[HPFC_MAX_DOF] = {0};
        int ambiguous = 0;
        assert_int_equal(hpfc_nullspace_init(&ns, n), HPFC_OK);
        assert_int_equal(hpfc_mat_identity(&N, n), HPFC_OK);
        assert_int_equal(hpfc_mat_identity(&I, n), HPFC_OK);
        for (lv = 0; lv < levels; ++lv) {
            int m = rng_int(&r, 1, n), rk = rng_int(&r, 1, m), kept;
            hpfc_mat A;
            double b[HPFC_MAT_MAX], res[HPFC_MAT_MAX], dq[HPFC_MAX_DOF];
            random_task(&r, m, n, rk, &A, b);
            assert_int_equal(hpfc_task_add(&ns, &A, b, &tol, qdd, &M, &sv, &kept), HPFC_OK);
            for (i = 0; i < sv.k; ++i) {
                if (i < kept && sv.s[i] < 1e-4 * sv.s[0]) ambiguous = 1;
                if (i >= kept && sv.s[i] > 1e-14) ambiguous = 1;
            }
            /* explicit */
            assert_int_equal(hpfc_mat_mul(&A, &N, &M), HPFC_OK);
            assert_int_equal(hpfc_pinv(&M, &tol, &X, NULL, NULL), HPFC_OK);
            assert_int_equal(hpfc_mat_vec(&A, qref, res), HPFC_OK);
            for (i = 0; i < m; ++i) res[i] = b[i] - res[i];
            assert_int_equal(hpfc_mat_vec(&X, res, dq), HPFC_OK);
            for (i = 0; i < n; ++i) qref[i] += dq[i];
            assert_int_equal(hpfc_mat_mul(&X, &M, &XM), HPFC_OK);
            IX = I;
            for (i = 0; i < n; ++i)
                for (j = 0; j < n; ++j) IX.a[i][j] -= XM.a[i][j];
            assert_int_equal(hpfc_mat_mul(&N, &IX, &Ntmp), HPFC_OK);
            N = Ntmp;
        }
        assert_int_equal(hpfc_nullspace_matrix(&ns, &Nb), HPFC_OK);
        if (ambiguous) {
            skipped++;
        } else {
            compared++;
            for (i = 0; i < n; ++i)
                worst_q = fmax(worst_q, fabs(qdd[i] - qref[i]) / (1.0 + fabs(qref[i])));
            worst_N = fmax(worst_N, max_diff(&Nb, &N));
        }
        /* N stays a symmetric idempotent projector */
        assert_int_equal(hpfc_mat_mul(&Nb, &Nb, &Ntmp), HPFC_OK);
        worst_sym = fmax(worst_sym, max_diff(&Ntmp, &Nb));
        for (i = 0; i < n; ++i)
            for (j = 0; j < n; ++j) worst_sym = fmax(worst_sym, fabs(Nb.a[i][j] - Nb.a[j][i]));
    }
    print_message("3000 random recursions, %d compared (%d ill-conditioned skipped): worst "
                  "qdd diff %.2e, worst N diff %.2e, worst |N N - N| or asymmetry %.2e\n",
                  compared, skipped, worst_q, worst_N, worst_sym);
    assert_true(skipped < 300);
    assert_true(worst_q < 1e-8);
    assert_true(worst_N < 1e-10);
    assert_true(worst_sym < 1e-12);
}

/* A level with more rows than free directions (all six twist components under a 4-row
 * level 1) takes the thin path, M = (A Z) Z': it must give the textbook result. */
static void test_more_rows_than_freedom(void **st)
{
    rng_state r;
    /* a cut-off well below the random tasks' conditioning, so both forms keep the
     * same directions and the comparison is exact to round-off */
    hpfc_pinv_tol tol = {1e-8, 1e-10};
    double worst_q = 0.0, worst_N = 0.0;
    int trial;
    (void)st;
    rng_seed(&r, 11);
    for (trial = 0; trial < 2000; ++trial) {
        hpfc_nullspace ns;
        hpfc_mat A1, A2, N, M, X, XM, Nb, tmp;
        hpfc_svd sv;
        double b1[7], b2[7], qdd[7] = {0}, qref[7] = {0}, res[7], dq[7];
        int i, j, kept, m2 = rng_int(&r, 4, 7);
        random_task(&r, 4, 7, 4, &A1, b1);
        random_task(&r, m2, 7, m2 < 6 ? m2 : 6, &A2, b2);
        assert_int_equal(hpfc_nullspace_init(&ns, 7), HPFC_OK);
        assert_int_equal(hpfc_task_add(&ns, &A1, b1, &tol, qdd, &M, &sv, &kept), HPFC_OK);
        assert_int_equal(kept, 4);
        assert_int_equal(hpfc_task_add(&ns, &A2, b2, &tol, qdd, &M, &sv, &kept), HPFC_OK);
        assert_true(kept <= 3);
        /* explicit: qref = pinv(A1) b1 + pinv(A2 N1) (b2 - A2 qref), N1 = I - pinv(A1) A1 */
        assert_int_equal(hpfc_pinv(&A1, &tol, &X, NULL, NULL), HPFC_OK);
        assert_int_equal(hpfc_mat_vec(&X, b1, qref), HPFC_OK);
        assert_int_equal(hpfc_mat_mul(&X, &A1, &XM), HPFC_OK);
        assert_int_equal(hpfc_mat_identity(&N, 7), HPFC_OK);
        for (i = 0; i < 7; ++i)
            for (j = 0; j < 7; ++j) N.a[i][j] -= XM.a[i][j];
        assert_int_equal(hpfc_mat_mul(&A2, &N, &tmp), HPFC_OK);
        assert_int_equal(hpfc_pinv(&tmp, &tol, &X, NULL, NULL), HPFC_OK);
        assert_int_equal(hpfc_mat_vec(&A2, qref, res), HPFC_OK);
        for (i = 0; i < m2; ++i) res[i] = b2[i] - res[i];
        assert_int_equal(hpfc_mat_vec(&X, res, dq), HPFC_OK);
        for (i = 0; i < 7; ++i) worst_q = fmax(worst_q, fabs(qdd[i] - (qref[i] + dq[i])) / (1.0 + fabs(qref[i] + dq[i])));
        assert_int_equal(hpfc_mat_mul(&X, &tmp, &XM), HPFC_OK);
        assert_int_equal(hpfc_mat_mul(&N, &XM, &tmp), HPFC_OK);
        for (i = 0; i < 7; ++i)
            for (j = 0; j < 7; ++j) N.a[i][j] -= tmp.a[i][j];
        assert_int_equal(hpfc_nullspace_matrix(&ns, &Nb), HPFC_OK);
        worst_N = fmax(worst_N, max_diff(&Nb, &N));
    }
    print_message("2000 levels of 4..7 rows over 3 free directions: worst qdd diff %.2e, "
                  "worst N diff %.2e\n", worst_q, worst_N);
    assert_true(worst_q < 1e-9);
    assert_true(worst_N < 1e-10);
}

/* The singular values a level reports (the value-only sweeps stop once a rotation
 * could no longer change them) against svd.c's full SVD of the explicit M = A N, at
 * graded conditionings up to 1e6. The oracle's own round-off (the explicit N product)
 * dominates: 1.6e-13 s_0 at worst, the same with sweeps run to full orthogonality. */
static void test_reported_singular_values(void **st)
{
    rng_state r;
    hpfc_pinv_tol tol = {1e-12, 1e-300};
    double worst = 0.0;
    int trial;
    (void)st;
    rng_seed(&r, 13);
    for (trial = 0; trial < 3000; ++trial) {
        const int n = rng_int(&r, 3, HPFC_MAX_DOF);
        const int m1 = rng_int(&r, 1, n - 1), m2 = rng_int(&r, 1, n);
        hpfc_nullspace ns;
        hpfc_mat A1, A2, N, M;
        hpfc_svd sv, ref;
        double b[HPFC_MAT_MAX], qdd[HPFC_MAX_DOF] = {0};
        int i, j, kept;
        random_task(&r, m1, n, m1, &A1, b);
        random_task(&r, m2, n, m2, &A2, b);
        /* grade the rows of the second level over up to six decades */
        for (i = 0; i < m2; ++i) {
            const double g = pow(10.0, -6.0 * rng_uniform(&r));
            for (j = 0; j < n; ++j) A2.a[i][j] *= g;
        }
        assert_int_equal(hpfc_nullspace_init(&ns, n), HPFC_OK);
        assert_int_equal(hpfc_task_add(&ns, &A1, b, &tol, qdd, &M, &sv, &kept), HPFC_OK);
        assert_int_equal(hpfc_nullspace_matrix(&ns, &N), HPFC_OK);
        assert_int_equal(hpfc_task_add(&ns, &A2, b, &tol, qdd, &M, &sv, &kept), HPFC_OK);
        assert_int_equal(hpfc_mat_mul(&A2, &N, &M), HPFC_OK);
        assert_int_equal(hpfc_svd_compute(&M, &ref), HPFC_OK);
        for (i = 0; i < sv.k; ++i)
            worst = fmax(worst, fabs(sv.s[i] - ref.s[i]) / ref.s[0]);
    }
    print_message("3000 graded levels: worst |s - s_ref| / s_0 = %.2e\n", worst);
    assert_true(worst < 5e-13);
}

/* hpfc_level_add (what hpfc_step runs: no singular values where a condition bound
 * already proves full rank) against hpfc_task_add (always the values): the same rank,
 * the same qdd and basis to the last bit, and hpfc_level_values giving the same values
 * bit for bit. The levels are graded so that the smallest singular value ratio
 * straddles the 0.01 cut-off of the paper's rule. HPFC_LEVEL_WHOLE, whose sweeps stop
 * once Gershgorin's discs prove full rank: the same rank, and when whole the same qdd
 * and basis as the level solved without the flag; the discs must decide some levels
 * that the condition bound and its second chance could not. That second chance (the
 * Frobenius norms of the Gram matrices, at five rows or more) must decide some levels
 * whose ||T||_F ||T^-1||_F, computed here from their values, is above 1 / rtol. */
static void test_level_add_matches_task_add(void **st)
{
    rng_state r;
    const hpfc_pinv_tol tol = {0.01, 1e-6};
    int trial, i, certain = 0, decided = 0, near = 0, whole_refused = 0, discs = 0, second = 0;
    (void)st;
    rng_seed(&r, 17);
    for (trial = 0; trial < 20000; ++trial) {
        const int n = rng_int(&r, 3, HPFC_MAX_DOF);
        const int levels = rng_int(&r, 1, 3);
        hpfc_nullspace na, nb;
        double qa[HPFC_MAX_DOF] = {0}, qb[HPFC_MAX_DOF] = {0};
        int lv, j;
        assert_int_equal(hpfc_nullspace_init(&na, n), HPFC_OK);
        assert_int_equal(hpfc_nullspace_init(&nb, n), HPFC_OK);
        for (lv = 0; lv < levels; ++lv) {
            const int m = rng_int(&r, 1, n);
            hpfc_mat A, M;
            hpfc_svd sa, sb;
            hpfc_level_factor fac;
            double b[HPFC_MAT_MAX], sv[HPFC_MAT_MAX];
            int ka, kb, cnt;
            random_task(&r, m, n, m, &A, b);
            /* one row scaled to sit near the cut-off, or anywhere over four decades */
            {
                const int row = rng_int(&r, 0, m - 1);
                const double g = rng_int(&r, 0, 1) ? rng_range(&r, 0.002, 0.05)
                                                   : pow(10.0, -4.0 * rng_uniform(&r));
                for (j = 0; j < n; ++j) A.a[row][j] *= g;
            }
            assert_int_equal(hpfc_task_add(&na, &A, b, &tol, qa, &M, &sa, &ka), HPFC_OK);
            /* HPFC_LEVEL_WHOLE: the same level, or nothing at all when it loses rank */
            {
                hpfc_nullspace nw = nb, nn = nb;
                hpfc_svd sw, sn;
                double qw[HPFC_MAX_DOF], qn[HPFC_MAX_DOF];
                int kw, kn;
                memcpy(qw, qb, sizeof qw);
                memcpy(qn, qb, sizeof qn);
                assert_int_equal(hpfc_level_add(&nw, &A, b, &tol, qw, &sw, &kw, &fac,
                                                HPFC_LEVEL_WHOLE), HPFC_OK);
                assert_int_equal(kw, ka);
                if (kw < m) {
                    whole_refused++;
                    assert_true(nw.k == nb.k && nw.form == nb.form);
                    if (nb.form == HPFC_NS_BASIS) /* rows beyond n - k are not defined */
                        for (i = 0; i < n - nb.k; ++i)
                            assert_true(memcmp(nw.Z[i], nb.Z[i], sizeof nw.Z[i]) == 0);
                    assert_true(memcmp(qw, qb, sizeof qw) == 0);
                } else {
                    /* whole: what the level gives without the flag, to the last bit */
                    assert_int_equal(hpfc_level_add(&nn, &A, b, &tol, qn, &sn, &kn, NULL, 0),
                                     HPFC_OK);
                    assert_int_equal(kn, kw);
                    assert_true(memcmp(qw, qn, sizeof qw) == 0);
                    assert_true(nw.k == nn.k && nw.form == nn.form);
                    for (i = 0; i < n - nw.k; ++i)
                        assert_true(memcmp(nw.Z[i], nn.Z[i], sizeof nw.Z[i]) == 0);
                    if (sw.k == 0 && sn.k != 0) discs++; /* the discs, not the bound */
                }
            }
            assert_int_equal(hpfc_level_add(&nb, &A, b, &tol, qb, &sb, &kb, &fac, 0), HPFC_OK);
            assert_int_equal(ka, kb);
            cnt = hpfc_level_values(&fac, sv);
            assert_int_equal(cnt, sa.k);
            for (i = 0; i < HPFC_MAT_MAX; ++i) assert_true(sv[i] == sa.s[i]);
            if (sb.k == 0) {
                double s2 = 0.0, w2 = 0.0;
                certain++;
                assert_int_equal(kb, cnt); /* only ever a full-rank answer */
                for (i = 0; i < cnt; ++i) {
                    s2 += sv[i] * sv[i];
                    w2 += 1.0 / (sv[i] * sv[i]);
                }
                if (tol.rtol * sqrt(s2 * w2) > 1.0 + 1e-4) second++;
            } else {
                decided++;
                for (i = 0; i < HPFC_MAT_MAX; ++i) assert_true(sb.s[i] == sa.s[i]);
            }
            if (cnt > 0 && sv[cnt - 1] > 0.5 * tol.rtol * sv[0] && sv[cnt - 1] < 2.0 * tol.rtol * sv[0])
                near++;
            for (i = 0; i < n; ++i) assert_true(qa[i] == qb[i]);
            assert_int_equal(na.k, nb.k);
            assert_int_equal(na.form, nb.form);
            for (i = 0; i < n - na.k; ++i)
                for (j = 0; j < HPFC_MAX_DOF; ++j) assert_true(na.Z[i][j] == nb.Z[i][j]);
        }
    }
    print_message("levels: %d by the condition bound, %d by their singular values, %d within "
                  "a factor 2 of the cut-off; %d refused whole, %d whole by the discs; %d "
                  "by the bound's second chance\n",
                  certain, decided, near, whole_refused, discs, second);
    assert_true(certain > 1000 && decided > 1000 && near > 1000 && whole_refused > 1000);
    assert_true(discs > 100 && second > 50);
    {
        hpfc_level_factor bad;
        double sv[HPFC_MAT_MAX];
        bad.p = HPFC_MAT_MAX + 1;
        assert_int_equal(hpfc_level_values(NULL, sv), -1);
        assert_int_equal(hpfc_level_values(&bad, sv), -1);
        for (i = 0; i < HPFC_MAT_MAX; ++i) assert_true(sv[i] == 0.0);
        bad.p = 0;
        assert_int_equal(hpfc_level_values(&bad, sv), 0);
    }
}

/* The damped level (hpfc_level_add_damped) against LAPACK: with M = A N_1 = U S V' (dgesvd
 * of the explicit product), lambda^2 = lambda_max^2 (1 - (s_min / eps)^2) below eps, the
 * step is sum over kept i of v_i s_i / (s_i^2 + lambda^2) (u_i . r). Above eps, or with
 * lambda_max = 0, it is hpfc_level_add to the last bit; the null space it leaves is
 * always the undamped one; and the step is continuous where the damping starts. */
static void test_damped_level(void **st)
{
    rng_state r;
    const hpfc_pinv_tol tol = {0.01, 1e-6};
    double worst_raw = 0.0, jump = 0.0;
    int trial, damped = 0, undamped = 0;
    (void)st;
    rng_seed(&r, 23);
    for (trial = 0; trial < 4000; ++trial) {
        const int n = rng_int(&r, 3, HPFC_MAX_DOF);
        const int m1 = rng_int(&r, 1, n - 1), m2 = rng_int(&r, 1, n - m1);
        hpfc_nullspace n0, na, nb;
        hpfc_mat A1, A2, N1, M;
        hpfc_svd sa, sb;
        hpfc_level_damping dmp;
        double b1[HPFC_MAT_MAX], b2[HPFC_MAT_MAX], q1[HPFC_MAX_DOF] = {0};
        double qa[HPFC_MAX_DOF], qb[HPFC_MAX_DOF], res[HPFC_MAT_MAX], g;
        int ka, kb, i, j, l;
        random_task(&r, m1, n, m1, &A1, b1);
        random_task(&r, m2, n, m2, &A2, b2);
        /* level 2 scaled so that its smallest singular value spans the damped zone */
        g = pow(10.0, rng_range(&r, -2.5, 0.5));
        for (i = 0; i < m2; ++i)
            for (j = 0; j < n; ++j) A2.a[i][j] *= g;
        assert_int_equal(hpfc_nullspace_init(&n0, n), HPFC_OK);
        assert_int_equal(hpfc_level_add(&n0, &A1, b1, &tol, q1, &sa, &ka, NULL, 0), HPFC_OK);
        if (ka < m1) continue;
        dmp.eps = rng_range(&r, 0.05, 0.5);
        dmp.lambda_max = rng_range(&r, 0.01, 0.3);
        na = nb = n0;
        memcpy(qa, q1, sizeof qa);
        memcpy(qb, q1, sizeof qb);
        assert_int_equal(hpfc_level_add(&na, &A2, b2, &tol, qa, &sa, &ka, NULL, 0), HPFC_OK);
        assert_int_equal(hpfc_level_add_damped(&nb, &A2, b2, &tol, &dmp, qb, &sb, &kb, NULL, 0),
                         HPFC_OK);
        assert_int_equal(ka, kb);
        /* the same null space, to the last bit */
        assert_int_equal(na.k, nb.k);
        for (i = 0; i < n - na.k; ++i)
            for (j = 0; j < HPFC_MAX_DOF; ++j) assert_true(na.Z[i][j] == nb.Z[i][j]);
        /* the oracle */
        assert_int_equal(hpfc_nullspace_matrix(&n0, &N1), HPFC_OK);
        assert_int_equal(hpfc_mat_mul(&A2, &N1, &M), HPFC_OK);
        assert_int_equal(hpfc_mat_vec(&A2, q1, res), HPFC_OK);
        for (i = 0; i < m2; ++i) res[i] = b2[i] - res[i];
        {
            double a[HPFC_MAT_MAX * HPFC_MAX_DOF], s[HPFC_MAT_MAX], u[HPFC_MAT_MAX * HPFC_MAT_MAX];
            double vt[HPFC_MAX_DOF * HPFC_MAX_DOF], work[256], lam2 = 0.0, d;
            double dq[HPFC_MAX_DOF] = {0};
            const int lwork = 256;
            int info, mm = m2, nn = n, kept = 0;
            for (j = 0; j < n; ++j)
                for (i = 0; i < m2; ++i) a[i + j * m2] = M.a[i][j]; /* column-major */
            dgesvd_("A", "A", &mm, &nn, a, &mm, s, u, &mm, vt, &nn, work, &lwork, &info);
            assert_int_equal(info, 0);
            while (kept < m2 && s[kept] > fmax(tol.rtol * s[0], tol.atol)) ++kept;
            if (kept != ka) continue; /* a cut-off decided by round-off: not this test's */
            /* the damping comes from the recursion's own singular values, which agree
             * with LAPACK's to round-off */
            if (kept > 0 && s[kept - 1] < dmp.eps) {
                const double q = s[kept - 1] / dmp.eps;
                lam2 = dmp.lambda_max * dmp.lambda_max * (1.0 - q * q);
            }
            for (l = 0; l < kept; ++l) {
                double c = 0.0;
                for (i = 0; i < m2; ++i) c += u[i + l * m2] * res[i];
                c *= s[l] / (s[l] * s[l] + lam2);
                for (j = 0; j < n; ++j) dq[j] += vt[l + j * n] * c;
            }
            d = 0.0;
            for (j = 0; j < n; ++j) d = fmax(d, fabs(q1[j] + dq[j] - qb[j]) / (1.0 + fabs(qb[j])));
            if (lam2 > 0.0) {
                damped++;
                worst_raw = fmax(worst_raw, d);
            } else {
                undamped++;
                for (j = 0; j < n; ++j) assert_true(qa[j] == qb[j]);
            }
        }
        /* continuity where the damping starts: eps just above and just below s_min */
        if (sb.k > 0 && kb > 0) {
            hpfc_level_damping lo = dmp, hi = dmp;
            hpfc_nullspace nl = n0, nh = n0;
            double ql[HPFC_MAX_DOF], qh[HPFC_MAX_DOF], sm = sb.s[kb - 1];
            int kl, kh;
            lo.eps = sm * (1.0 - 1e-12);
            hi.eps = sm * (1.0 + 1e-12);
            memcpy(ql, q1, sizeof ql);
            memcpy(qh, q1, sizeof qh);
            assert_int_equal(hpfc_level_add_damped(&nl, &A2, b2, &tol, &lo, ql, &sb, &kl, NULL, 0),
                             HPFC_OK);
            assert_int_equal(hpfc_level_add_damped(&nh, &A2, b2, &tol, &hi, qh, &sb, &kh, NULL, 0),
                             HPFC_OK);
            /* lambda^2 there is lambda_max^2 2e-12, which moves a gain by that over s^2:
             * the step changes by at most that fraction of its norm */
            {
                double dd = 0.0, nq = 0.0;
                for (j = 0; j < n; ++j) {
                    dd += (ql[j] - qh[j]) * (ql[j] - qh[j]);
                    nq += (ql[j] - q1[j]) * (ql[j] - q1[j]);
                }
                jump = fmax(jump, sqrt(dd) / (2e-12 * dmp.lambda_max * dmp.lambda_max /
                                              (sm * sm) * sqrt(nq) + 1e-13 * (1.0 + sqrt(nq))));
            }
        }
    }
    print_message("damped levels: %d damped, %d undamped; worst difference from "
                  "LAPACK %.2e; worst jump at the damping's start %.2f of its first-order bound\n", damped, undamped,
                  worst_raw, jump);
    assert_true(damped > 500 && undamped > 500);
    assert_true(worst_raw < 1e-11);
    assert_true(jump < 2.0);
    {
        /* NULL or lambda_max = 0: hpfc_level_add exactly */
        hpfc_nullspace a, b;
        hpfc_mat A;
        double bb[HPFC_MAT_MAX], qa[HPFC_MAX_DOF] = {0}, qb[HPFC_MAX_DOF] = {0};
        const hpfc_level_damping off = {1e3, 0.0};
        hpfc_svd svd_scratch;
        int ka, kb;
        random_task(&r, 3, 7, 3, &A, bb);
        assert_int_equal(hpfc_nullspace_init(&a, 7), HPFC_OK);
        b = a;
        assert_int_equal(hpfc_level_add(&a, &A, bb, &tol, qa, &svd_scratch, &ka, NULL, 0), HPFC_OK);
        assert_int_equal(hpfc_level_add_damped(&b, &A, bb, &tol, &off, qb, &svd_scratch, &kb, NULL, 0),
                         HPFC_OK);
        assert_int_equal(ka, kb);
        assert_true(memcmp(qa, qb, sizeof qa) == 0);
    }
}

static void test_projection_and_errors(void **st)
{
    hpfc_nullspace ns;
    hpfc_mat A, M;
    hpfc_svd sv;
    hpfc_pinv_tol tol = {0.01, 1e-9};
    double b[3] = {1, 2, 3}, qdd[HPFC_MAX_DOF] = {0}, x[7] = {1, 1, 1, 1, 1, 1, 1};
    int kept, i;
    (void)st;
    assert_int_equal(hpfc_nullspace_init(&ns, 0), HPFC_E_DIM);
    assert_int_equal(hpfc_nullspace_init(&ns, HPFC_MAX_DOF + 1), HPFC_E_DIM);
    assert_int_equal(hpfc_nullspace_init(&ns, 7), HPFC_OK);
    /* selecting joints 0..2 leaves joints 3..6 free */
    hpfc_mat_zero(&A, 3, 7);
    for (i = 0; i < 3; ++i) A.a[i][i] = 2.0;
    assert_int_equal(hpfc_task_add(&ns, &A, b, &tol, qdd, &M, &sv, &kept), HPFC_OK);
    assert_int_equal(kept, 3);
    assert_true(fabs(qdd[0] - 0.5) < 1e-15 && fabs(qdd[2] - 1.5) < 1e-15);
    hpfc_nullspace_project(&ns, x, x);
    for (i = 0; i < 3; ++i) assert_true(fabs(x[i]) < 1e-15);
    for (i = 3; i < 7; ++i) assert_true(fabs(x[i] - 1.0) < 1e-15);
    /* the same task again finds nothing left to use: rank 0, qdd unchanged */
    assert_int_equal(hpfc_task_add(&ns, &A, b, &tol, qdd, &M, &sv, &kept), HPFC_OK);
    assert_int_equal(kept, 0);
    assert_true(fabs(qdd[1] - 1.0) < 1e-15);
    /* wrong column count, NULL, non-finite */
    A.cols = 6;
    assert_int_equal(hpfc_task_add(&ns, &A, b, &tol, qdd, &M, &sv, &kept), HPFC_E_DIM);
    A.cols = 7;
    assert_int_equal(hpfc_task_add(&ns, NULL, b, &tol, qdd, &M, &sv, &kept), HPFC_E_NULL);
    A.a[1][5] = NAN;
    assert_int_equal(hpfc_task_add(&ns, &A, b, &tol, qdd, &M, &sv, &kept), HPFC_E_NONFINITE);
    assert_true(fabs(qdd[1] - 1.0) < 1e-15);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_against_explicit_recursion),
        cmocka_unit_test(test_more_rows_than_freedom),
        cmocka_unit_test(test_reported_singular_values),
        cmocka_unit_test(test_level_add_matches_task_add),
        cmocka_unit_test(test_damped_level),
        cmocka_unit_test(test_projection_and_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
