/* hpfc_step against the definitions of docs/method.md: level 1 solved exactly when its
 * active rows have full rank, the lower levels only in its null space, level 3 leaving
 * levels 1-2 untouched, the inequality using no rank while inactive, rank loss at a
 * singular configuration, every input error answered with zero acceleration, and the
 * tilt feed-forward of a turning reference. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>
#include <stdio.h>
#include <stdlib.h>

#include "hpfc/hpfc.h"
#include "commutation.h" /* private: the level-1 terms, rebuilt by a test */
#include "rng.h"

static const double sawyer_q0[7] = {0.003, -0.577, 0.002, 2.044, 0.104, 0.067, 3.382};

static double norm(const double *x, int n)
{
    double s = 0.0;
    int i;
    for (i = 0; i < n; ++i) s += x[i] * x[i];
    return sqrt(s);
}

/* The paper's three levels alone: no joint-limit rows, no command scaling, so the
 * oracles below (docs/method.md secs. 2.6-2.9) describe the whole command. Both have
 * tests of their own in test_joint_limits.c. */
static void paper_levels(hpfc_params *p)
{
    p->u_jl = 0.0;
    p->vel_ratio = 0.0;
}

/* A random, in-contact looking state of the arm within its limits. */
static void random_input(rng_state *r, const hpfc_chain *c, hpfc_input *in, int lateral)
{
    int i;
    hpfc_pose tcp;
    double w[3];
    memset(in, 0, sizeof *in);
    for (i = 0; i < c->n; ++i) {
        const hpfc_joint *j = &c->joint[i];
        double mid = 0.5 * (j->lower + j->upper), half = 0.4 * (j->upper - j->lower);
        in->q[i] = mid + rng_range(r, -half, half);
        in->qd[i] = rng_range(r, -0.3, 0.3);
    }
    in->wrench[2] = rng_range(r, 5.0, 25.0);
    in->wrench[3] = rng_range(r, -0.2, 0.2);
    in->wrench[4] = rng_range(r, -0.2, 0.2);
    in->wrench[5] = rng_range(r, -0.1, 0.1);
    if (lateral) { /* beyond Fxy_max: the inequality acts */
        double a = rng_range(r, 0.0, 6.283185307179586), m = rng_range(r, 21.0, 40.0);
        in->wrench[0] = m * cos(a);
        in->wrench[1] = m * sin(a);
    } else {
        in->wrench[0] = rng_range(r, -8.0, 8.0);
        in->wrench[1] = rng_range(r, -8.0, 8.0);
    }
    assert_int_equal(hpfc_kin_fk(c, in->q, &tcp), HPFC_OK);
    in->ref.pose = tcp;
    for (i = 0; i < 3; ++i) {
        in->ref.pose.p[i] += rng_range(r, -0.01, 0.01);
        w[i] = rng_range(r, -0.1, 0.1);
    }
    {
        double Rw[3][3], R[3][3];
        int a, b, k;
        hpfc_rot_exp(w, Rw);
        for (a = 0; a < 3; ++a)
            for (b = 0; b < 3; ++b) {
                R[a][b] = 0.0;
                for (k = 0; k < 3; ++k) R[a][b] += Rw[a][k] * tcp.R[k][b];
            }
        memcpy(in->ref.pose.R, R, sizeof R);
    }
    in->dt = 0.02;
}

/* Level 1 rebuilt from docs/method.md sec. 3 and the step's own phi/sigma (first-step
 * values are checked separately), independent of the controller's assembly code. */
static int level1_oracle(const hpfc_params *p, const hpfc_kin *k, const hpfc_output *o,
                         const double F[6], hpfc_mat *A, double *b)
{
    int i, j, rows = 3;
    const int jr[3] = {2, 3, 4};
    hpfc_mat_zero(A, 4, k->n);
    for (i = 0; i < 3; ++i) {
        hpfc_eq_gains g;
        g.K_ss = p->K_ss[i];
        g.K_qc = p->K_qc[i];
        g.K_t = p->K_t;
        g.K_st = p->K_st[i];
        for (j = 0; j < k->n; ++j) A->a[i][j] = p->K_eq[i] * k->Jn[jr[i]][j];
        b[i] = -p->W_eq[i] / p->Ks_eq[i] * p->u_plus *
               hpfc_s_eq(p->eq_mode, &g, o->phi_eq[i], o->sigma_eq[i], o->dsigma_eq[i], 0.0);
    }
    if (o->phi_in >= 0.0) {
        double fxy = hypot(F[0], F[1]);
        for (j = 0; j < k->n; ++j)
            A->a[3][j] = p->K_in * (F[0] / fxy * k->Jn[0][j] + F[1] / fxy * k->Jn[1][j]);
        b[3] = -p->W_in / p->Ks_xy * p->u_plus * hpfc_s_in(p->in_mode, o->phi_in, p->K_sp);
        rows = 4;
    }
    A->rows = rows;
    return rows;
}

static void Ax(const hpfc_mat *A, const double *x, double *y)
{
    assert_int_equal(hpfc_mat_vec(A, x, y), HPFC_OK);
}

static void check_priority(const hpfc_chain *chain, int lateral, int count, uint64_t seed)
{
    hpfc_ctrl c, c0;
    hpfc_params p, p0;
    rng_state r;
    double worst1 = 0.0, worst_ns = 0.0, worst_l3 = 0.0, worst_sv = 0.0;
    int t, m, full = 0;
    hpfc_eq_mode modes[2] = {HPFC_EQ_SIGN, HPFC_EQ_TANH};
    rng_seed(&r, seed);
    for (t = 0; t < count; ++t) {
        hpfc_input in;
        hpfc_output o, o0;
        hpfc_kin k;
        hpfc_mat A1, X;
        double b1[4], y[4], qdd1[HPFC_MAX_DOF], d[HPFC_MAX_DOF], sv1[HPFC_MAT_MAX], sv2[HPFC_MAT_MAX];
        int rows, i, rank;
        hpfc_status st0, st1;
        hpfc_pinv_tol tol;
        hpfc_params_default(&p);
        paper_levels(&p);
        p.eq_mode = modes[t % 2];
        p.in_mode = (t / 2) % 2 ? HPFC_IN_TANHP : HPFC_IN_POS;
        p.wc_hz = 0.0;
        for (i = 0; i < chain->n; ++i) p.q0[i] = 0.5 * (chain->joint[i].lower + chain->joint[i].upper);
        p0 = p;
        p0.K_3v = 0.0;
        p0.K_3p = 0.0;
        assert_int_equal(hpfc_init(&c, chain, &p, NULL), HPFC_OK);
        assert_int_equal(hpfc_init(&c0, chain, &p0, NULL), HPFC_OK);
        random_input(&r, chain, &in, lateral);
        st1 = hpfc_step(&c, &in, &o);
        assert_true(st1 == HPFC_OK || st1 == HPFC_E_RANK_LOSS);
        st0 = hpfc_step(&c0, &in, &o0);
        assert_int_equal(st0, st1);
        /* The second period has non-zero wrench rates and reference differences. */
        for (i = 0; i < 6; ++i) in.wrench[i] += rng_range(&r, -0.5, 0.5);
        for (i = 0; i < chain->n; ++i) in.q[i] += in.qd[i] * in.dt;
        st1 = hpfc_step(&c, &in, &o);
        st0 = hpfc_step(&c0, &in, &o0);
        assert_int_equal(hpfc_kin_eval(chain, in.q, &k), HPFC_OK);
        rows = level1_oracle(&p, &k, &o, in.wrench, &A1, b1);
        assert_int_equal(rows, o.rows1);
        /* the singular values of A_1 the step leaves to hpfc_output_sv, against svd.c's
         * SVD of the oracle's A_1 */
        {
            hpfc_svd ref;
            assert_int_equal(hpfc_output_sv(&o, 1, sv1), rows);
            assert_int_equal(hpfc_svd_compute(&A1, &ref), HPFC_OK);
            for (i = 0; i < rows; ++i) worst_sv = fmax(worst_sv, fabs(sv1[i] - ref.s[i]) / ref.s[0]);
            for (i = rows; i < HPFC_MAT_MAX; ++i) assert_true(sv1[i] == 0.0);
        }
        assert_int_equal(o.in_active, lateral ? (o.phi_in >= 0.0) : 0);
        if (o.rank1 < rows) {
            /* lost rank: reported, and nothing but zero commanded */
            assert_int_equal(st1, HPFC_E_RANK_LOSS);
            assert_int_equal(st0, HPFC_E_RANK_LOSS);
            for (i = 0; i < HPFC_MAX_DOF; ++i) assert_true(o.qdd_c[i] == 0.0);
            continue;
        }
        assert_int_equal(st1, HPFC_OK);
        assert_int_equal(st0, HPFC_OK);
        full++;
        /* A_1 qdd_c = b_1 */
        Ax(&A1, o.qdd_c, y);
        for (i = 0; i < rows; ++i) y[i] -= b1[i];
        worst1 = fmax(worst1, norm(y, rows) / fmax(norm(b1, rows), 1e-300));
        if (getenv("HPFC_DEBUG") && norm(y, rows) / norm(b1, rows) > 1e-11)
            printf("t=%d rel %.3g |b1| %.3g |qdd| %.3g sv1 %.3g %.3g %.3g %.3g rows %d\n", t,
                   norm(y, rows) / norm(b1, rows), norm(b1, rows), norm(o.qdd_c, chain->n),
                   sv1[0], sv1[1], sv1[2], sv1[3], rows);
        /* qdd_c - pinv(A_1) b_1 lies in null(A_1) */
        tol.rtol = p.pinv_rtol;
        tol.atol = p.pinv_atol;
        assert_int_equal(hpfc_pinv(&A1, &tol, &X, NULL, &rank), HPFC_OK);
        assert_int_equal(rank, rows);
        Ax(&X, b1, qdd1);
        for (i = 0; i < chain->n; ++i) d[i] = o.qdd_c[i] - qdd1[i];
        Ax(&A1, d, y);
        worst_ns = fmax(worst_ns, norm(y, rows) / (hpfc_mat_max_abs(&A1) * fmax(norm(d, chain->n), 1e-300)));
        /* level 3 changes neither level 1 nor level 2 */
        for (i = 0; i < chain->n; ++i) d[i] = o.qdd_c[i] - o0.qdd_c[i];
        Ax(&A1, d, y);
        worst_l3 = fmax(worst_l3, norm(y, rows) / (hpfc_mat_max_abs(&A1) * fmax(norm(d, chain->n), 1e-12)));
        {
            hpfc_mat A2;
            double y2[6];
            int rr = 0, jj;
            hpfc_mat_zero(&A2, 3, chain->n);
            for (m = 0; m < 6; ++m) {
                if (!(p.track_mask & (1u << m))) continue;
                for (jj = 0; jj < chain->n; ++jj) A2.a[rr][jj] = k.J[m][jj];
                rr++;
            }
            A2.rows = rr;
            Ax(&A2, d, y2);
            if (o.rank2 == rr && hpfc_output_sv(&o, 2, sv2) == rr && sv2[rr - 1] > 1e-3)
                worst_l3 = fmax(worst_l3, norm(y2, rr) / (hpfc_mat_max_abs(&A2) * fmax(norm(d, chain->n), 1e-12)));
            assert_true(fabs(o.res[1] - o0.res[1]) <= 1e-9 * (1.0 + o0.res[1]));
        }
        if (chain->n <= 6) {
            assert_int_equal(o.rank3, 0);
            assert_true(o.res[2] == 0.0);
            for (i = 0; i < chain->n; ++i) assert_true(o.qdd_c[i] == o0.qdd_c[i]);
        }
        for (i = 0; i < chain->n; ++i) assert_true(isfinite(o.qdd_c[i]));
    }
    print_message("n=%d lateral=%d: %d/%d full-rank states; worst |A1 qdd - b1|/|b1| %.2e, "
                  "worst null-space leak %.2e, worst level-3 leak into levels 1-2 %.2e, "
                  "worst singular value of A_1 %.2e s_0\n",
                  chain->n, lateral, full, count, worst1, worst_ns, worst_l3, worst_sv);
    assert_true(full >= count * 9 / 10);
    assert_true(worst_sv <= 1e-14);
    assert_true(worst1 <= 1e-9);
    assert_true(worst_ns <= 1e-9);
    assert_true(worst_l3 <= 1e-9);
}

static void test_priority_sawyer(void **st)
{
    hpfc_chain c;
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&c), HPFC_OK);
    check_priority(&c, 0, 2000, 1);
    check_priority(&c, 1, 2000, 2);
}

static void test_priority_panda_iiwa(void **st)
{
    hpfc_chain c;
    (void)st;
    assert_int_equal(hpfc_robot_panda(&c), HPFC_OK);
    check_priority(&c, 1, 1000, 3);
    assert_int_equal(hpfc_robot_iiwa14(&c), HPFC_OK);
    check_priority(&c, 0, 1000, 4);
}

/* A 6-joint arm (the iiwa with joint 3 locked at zero, folded into the origins) has
 * no level 3. */
static void make_six_joint(hpfc_chain *c6)
{
    hpfc_chain c7;
    int i, j;
    assert_int_equal(hpfc_robot_iiwa14(&c7), HPFC_OK);
    memset(c6, 0, sizeof *c6);
    *c6 = c7;
    c6->n = 6;
    for (i = 0, j = 0; i < 7; ++i) {
        if (i == 2) continue;
        c6->joint[j] = c7.joint[i];
        if (i == 3) {
            /* origin_3 * origin_4 with q3 = 0, as xyz/rpy */
            hpfc_pose T;
            hpfc_pose_mul(&c7.origin[2], &c7.origin[3], &T);
            c6->joint[j].xyz[0] = T.p[0];
            c6->joint[j].xyz[1] = T.p[1];
            c6->joint[j].xyz[2] = T.p[2];
            /* rpy of T.R: R = Rz(y) Ry(p) Rx(r) */
            c6->joint[j].rpy[1] = asin(-T.R[2][0]);
            c6->joint[j].rpy[0] = atan2(T.R[2][1], T.R[2][2]);
            c6->joint[j].rpy[2] = atan2(T.R[1][0], T.R[0][0]);
        }
        ++j;
    }
    assert_int_equal(hpfc_chain_init(c6), HPFC_OK);
    {
        /* the locked joint must leave the kinematics unchanged */
        double q7[7] = {0.3, -0.4, 0.0, 1.1, -0.2, 0.7, 0.1}, q6[6] = {0.3, -0.4, 1.1, -0.2, 0.7, 0.1};
        hpfc_pose a, b;
        assert_int_equal(hpfc_kin_fk(&c7, q7, &a), HPFC_OK);
        assert_int_equal(hpfc_kin_fk(c6, q6, &b), HPFC_OK);
        for (i = 0; i < 3; ++i) assert_true(fabs(a.p[i] - b.p[i]) < 1e-12);
    }
}

static void test_priority_six_joints(void **st)
{
    hpfc_chain c;
    (void)st;
    make_six_joint(&c);
    check_priority(&c, 0, 1000, 5);
    check_priority(&c, 1, 1000, 6);
}

static void test_inactive_inequality_uses_no_rank(void **st)
{
    hpfc_chain chain;
    hpfc_ctrl c;
    hpfc_params p;
    hpfc_input in;
    hpfc_output o;
    double sv[HPFC_MAT_MAX];
    hpfc_pose tcp;
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&chain), HPFC_OK);
    hpfc_params_default(&p);
    assert_int_equal(hpfc_init(&c, &chain, &p, NULL), HPFC_OK);
    memset(&in, 0, sizeof in);
    memcpy(in.q, sawyer_q0, sizeof sawyer_q0);
    assert_int_equal(hpfc_kin_fk(&chain, in.q, &tcp), HPFC_OK);
    in.ref.pose = tcp;
    in.dt = p.Ts;
    in.wrench[0] = 12.0; in.wrench[1] = -9.0; in.wrench[2] = 15.0; /* Fxy = 15 < 20 */
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
    assert_int_equal(o.in_active, 0);
    assert_true(o.s_in == 0.0);
    assert_int_equal(o.rows1, 3);
    assert_int_equal(o.rank1, 3);
    assert_int_equal(o.rank2, 3);
    assert_int_equal(o.rank3, 1);   /* 7 - 3 - 3: one joint left for level 3 */
    assert_int_equal(hpfc_output_sv(&o, 1, sv), 3);
    assert_true(sv[2] > 0.0 && sv[3] == 0.0);
    assert_int_equal(hpfc_output_sv(&o, 3, sv), -1);
    assert_true(sv[0] == 0.0);
    assert_int_equal(hpfc_output_sv(NULL, 1, sv), -1);
    assert_int_equal(hpfc_output_sv(&o, 1, NULL), -1);
    /* active: one more row, one less for level 3 */
    in.wrench[0] = 18.0; in.wrench[1] = -12.0;   /* Fxy = 21.6 */
    assert_int_equal(hpfc_reset(&c), HPFC_OK);
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
    assert_int_equal(o.in_active, 1);
    assert_int_equal(o.rows1, 4);
    assert_int_equal(o.rank1, 4);
    /* The inequality row takes the tool's lateral motion along the force, which the
     * x-y tracking of level 2 wanted too: level 2 keeps rank 2, one joint is left. */
    assert_int_equal(o.rank2, 2);
    assert_int_equal(o.rank3, 1);
    assert_int_equal(hpfc_output_sv(&o, 1, sv), 4);
    assert_true(sv[3] > 0.0);
    /* exactly at the limit: pos(0) = 1 activates the row */
    in.wrench[0] = 12.0; in.wrench[1] = -16.0;   /* Fxy = 20 */
    assert_int_equal(hpfc_reset(&c), HPFC_OK);
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
    assert_true(fabs(o.phi_in) < 1e-12);
    assert_int_equal(o.rows1, 4);
}

static void test_rank_loss_at_singularity(void **st)
{
    /* Panda at q = 0: joints 1, 3, 5, 7 turn about the vertical and 2, 4, 6 about the
     * base y axis, so no joint can rotate the tool about tool x: the Ta row of A_1 is
     * zero and the force constraints cannot be kept. */
    hpfc_chain chain;
    hpfc_ctrl c;
    hpfc_params p;
    hpfc_input in;
    hpfc_output o;
    double sv[HPFC_MAT_MAX];
    int i;
    (void)st;
    assert_int_equal(hpfc_robot_panda(&chain), HPFC_OK);
    hpfc_params_default(&p);
    /* q = 0 is 0.07 rad from Panda joint 4's upper limit: that limit's own row would
     * hide the force rows' rank loss this test is about. */
    paper_levels(&p);
    /* the home is never reached here (level 1 stops first); any home inside the
     * Panda's soft limits will do */
    for (i = 0; i < 7; ++i) p.q0[i] = 0.5 * (chain.joint[i].lower + chain.joint[i].upper);
    assert_int_equal(hpfc_init(&c, &chain, &p, NULL), HPFC_OK);
    memset(&in, 0, sizeof in);
    assert_int_equal(hpfc_kin_fk(&chain, in.q, &in.ref.pose), HPFC_OK);
    in.dt = p.Ts;
    in.wrench[2] = 10.0;
    in.wrench[3] = 0.1;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_E_RANK_LOSS);
    assert_int_equal(o.status, HPFC_E_RANK_LOSS);
    assert_int_equal(o.rows1, 3);
    assert_true(o.rank1 < 3);
    assert_int_equal(hpfc_output_sv(&o, 1, sv), 3);
    print_message("Panda q=0 singular values of A_1: %.3g %.3g %.3g\n", sv[0], sv[1], sv[2]);
    assert_true(sv[2] < p.pinv_rtol * sv[0]);
    for (i = 0; i < HPFC_MAX_DOF; ++i) assert_true(o.qdd_c[i] == 0.0);
    /* Near (not at) the singularity the pseudoinverse cut-off still declares it. */
    in.q[1] = 0.003; /* s_3 / s_1 = 0.0017, below the 0.01 cut-off */
    assert_int_equal(hpfc_reset(&c), HPFC_OK);
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_E_RANK_LOSS);
    /* Away from it, the same arm works. */
    {
        const double qn[7] = {0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8};
        memcpy(in.q, qn, sizeof qn);
        assert_int_equal(hpfc_kin_fk(&chain, in.q, &in.ref.pose), HPFC_OK);
        assert_int_equal(hpfc_reset(&c), HPFC_OK);
        assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
        assert_int_equal(o.rank1, 3);
    }
}

static void expect_rejected(hpfc_ctrl *c, const hpfc_input *in, hpfc_status want)
{
    hpfc_output o;
    unsigned long before = c->state.steps;
    hpfc_state s0 = c->state;
    int i;
    memset(&o, 0x7f, sizeof o); /* garbage: the step must overwrite it */
    assert_int_equal(hpfc_step(c, in, &o), want);
    assert_int_equal(o.status, want);
    for (i = 0; i < HPFC_MAX_DOF; ++i) assert_true(o.qdd_c[i] == 0.0);
    assert_true(c->state.steps == before);
    assert_memory_equal(&s0, &c->state, sizeof s0); /* state untouched */
}

static void test_input_errors(void **st)
{
    hpfc_chain chain;
    hpfc_ctrl c;
    hpfc_params p;
    hpfc_input in, bad;
    hpfc_output o;
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&chain), HPFC_OK);
    hpfc_params_default(&p);
    memset(&c, 0, sizeof c);
    memset(&in, 0, sizeof in);
    memcpy(in.q, sawyer_q0, sizeof sawyer_q0);
    assert_int_equal(hpfc_kin_fk(&chain, in.q, &in.ref.pose), HPFC_OK);
    in.dt = p.Ts;
    in.wrench[2] = 15.0;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_E_NOT_INIT);
    assert_int_equal(hpfc_step(NULL, &in, &o), HPFC_E_NULL);
    assert_int_equal(hpfc_step(&c, &in, NULL), HPFC_E_NULL);
    assert_int_equal(hpfc_init(&c, &chain, &p, NULL), HPFC_OK);
    assert_int_equal(hpfc_step(&c, NULL, &o), HPFC_E_NULL);
    for (int k = 0; k < HPFC_MAX_DOF; ++k) assert_true(o.qdd_c[k] == 0.0);
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);

    bad = in; bad.q[3] = NAN;            expect_rejected(&c, &bad, HPFC_E_NONFINITE);
    bad = in; bad.qd[6] = INFINITY;      expect_rejected(&c, &bad, HPFC_E_NONFINITE);
    bad = in; bad.wrench[4] = NAN;       expect_rejected(&c, &bad, HPFC_E_NONFINITE);
    bad = in; bad.ref.pose.p[1] = -INFINITY; expect_rejected(&c, &bad, HPFC_E_NONFINITE);
    bad = in; bad.ref.pose.R[2][2] = NAN; expect_rejected(&c, &bad, HPFC_E_NONFINITE);
    bad = in; bad.ref.flags = HPFC_REF_HAS_TWIST; bad.ref.twist[0] = NAN;
    expect_rejected(&c, &bad, HPFC_E_NONFINITE);
    bad = in; bad.ref.flags = HPFC_REF_HAS_ACCEL; bad.ref.accel[5] = INFINITY;
    expect_rejected(&c, &bad, HPFC_E_NONFINITE);
    bad = in; bad.dt = NAN;              expect_rejected(&c, &bad, HPFC_E_NONFINITE);
    bad = in; bad.dt = 0.0;              expect_rejected(&c, &bad, HPFC_E_RANGE);
    bad = in; bad.dt = -0.02;            expect_rejected(&c, &bad, HPFC_E_RANGE);
    bad = in; bad.dt = 20.0;             expect_rejected(&c, &bad, HPFC_E_RANGE); /* ms, not s */
    bad = in; bad.q[0] = 3.0503 + 0.25;  expect_rejected(&c, &bad, HPFC_E_RANGE);
    bad = in; bad.qd[1] = 3.0;           expect_rejected(&c, &bad, HPFC_E_RANGE);
    bad = in; bad.ref.pose.R[0][0] *= 2.0; expect_rejected(&c, &bad, HPFC_E_RANGE);
    /* and the controller still runs normally afterwards */
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
    assert_int_equal((int)c.state.steps, 2);
}

static void test_first_step_and_rates(void **st)
{
    /* First period: dF = 0 so phi = sigma; second: dF = (F - F_prev)/dt exactly
     * (filter off), phi = sigma + K dsigma, torques in N mm. */
    hpfc_chain chain;
    hpfc_ctrl c;
    hpfc_params p;
    hpfc_input in;
    hpfc_output o;
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&chain), HPFC_OK);
    hpfc_params_default(&p);
    p.wc_hz = 0.0;
    assert_int_equal(hpfc_init(&c, &chain, &p, NULL), HPFC_OK);
    memset(&in, 0, sizeof in);
    memcpy(in.q, sawyer_q0, sizeof sawyer_q0);
    assert_int_equal(hpfc_kin_fk(&chain, in.q, &in.ref.pose), HPFC_OK);
    in.dt = 0.02;
    in.wrench[2] = 10.0; in.wrench[3] = 0.05; in.wrench[0] = 3.0; in.wrench[1] = 4.0;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
    assert_true(fabs(o.sigma_eq[0] + 5.0) < 1e-12);
    assert_true(fabs(o.sigma_eq[1] - 50.0) < 1e-9);   /* 0.05 N m = 50 N mm */
    assert_true(o.phi_eq[0] == o.sigma_eq[0]);
    assert_true(fabs(o.sigma_in - (5.0 - 20.0)) < 1e-12);
    in.wrench[2] = 11.0; in.wrench[3] = 0.06; in.wrench[0] = 6.0; in.wrench[1] = 8.0;
    in.dt = 0.025;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
    assert_true(fabs(o.dsigma_eq[0] - 40.0) < 1e-9);        /* 1 N / 0.025 s */
    assert_true(fabs(o.dsigma_eq[1] - 400.0) < 1e-6);       /* 10 N mm / 0.025 s */
    assert_true(fabs(o.phi_eq[0] - (-4.0 + 0.15 * 40.0)) < 1e-9);
    /* d|Fxy|/dt from (Fx dFx + Fy dFy)/|Fxy| = (6*120 + 8*160)/10 = 200 N/s */
    assert_true(fabs(o.phi_in - (10.0 - 20.0 + 0.15 * 200.0)) < 1e-9);
    assert_int_equal(o.in_active, 1);
    /* the filter at 73 Hz and dt = 20 ms passes 1 - exp(-2 pi 73 0.02) of a step */
    p.wc_hz = 73.0;
    assert_int_equal(hpfc_set_params(&c, &p, NULL), HPFC_OK);
    in.wrench[2] = 21.0; in.dt = 0.02;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
    assert_true(fabs(o.wrench_f[2] - (11.0 + 10.0 * (1.0 - exp(-2.0 * 3.141592653589793 * 73.0 * 0.02)))) < 1e-9);
}

static void test_super_twisting_state(void **st)
{
    hpfc_chain chain;
    hpfc_ctrl c;
    hpfc_params p;
    hpfc_input in;
    hpfc_output o;
    int k;
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&chain), HPFC_OK);
    hpfc_params_default(&p);
    p.eq_mode = HPFC_EQ_SUPER_TWISTING;
    p.wc_hz = 0.0;
    assert_int_equal(hpfc_init(&c, &chain, &p, NULL), HPFC_OK);
    memset(&in, 0, sizeof in);
    memcpy(in.q, sawyer_q0, sizeof sawyer_q0);
    assert_int_equal(hpfc_kin_fk(&chain, in.q, &in.ref.pose), HPFC_OK);
    in.dt = 0.02;
    in.wrench[2] = 19.0;            /* sigma_z = +4 N, constant: phi = 4 */
    in.wrench[3] = -0.001;          /* sigma_a = -1 N mm */
    for (k = 0; k < 10; ++k) assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
    assert_true(fabs(c.state.st_int[0] - 0.2) < 1e-12);
    assert_true(fabs(c.state.st_int[1] + 0.2) < 1e-12);
    assert_true(fabs(o.s_eq[0] - (2.0 + p.K_st[0] * 0.2)) < 1e-12);
    for (k = 0; k < 500; ++k) assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
    assert_true(fabs(c.state.st_int[0] - p.st_int_max) < 1e-12);   /* anti-wind-up */
    assert_int_equal(hpfc_reset(&c), HPFC_OK);
    assert_true(c.state.st_int[0] == 0.0);
}

/* A re-bias makes the given wrench jump; announced with hpfc_shift_wrench, the next
 * period sees no rate and commands what it would have without the jump, less only the
 * effect of the force level itself. */
static void test_rebias_without_spike(void **st)
{
    hpfc_chain chain;
    hpfc_ctrl a, b;
    hpfc_params p;
    hpfc_input in;
    hpfc_output oa, ob;
    const double jump[6] = {0.0, 0.0, -0.3, 0.0, 0.0, 0.0};
    int k, i;
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&chain), HPFC_OK);
    hpfc_params_default(&p);
    assert_int_equal(hpfc_init(&a, &chain, &p, NULL), HPFC_OK);
    assert_int_equal(hpfc_init(&b, &chain, &p, NULL), HPFC_OK);
    memset(&in, 0, sizeof in);
    memcpy(in.q, sawyer_q0, sizeof sawyer_q0);
    assert_int_equal(hpfc_kin_fk(&chain, in.q, &in.ref.pose), HPFC_OK);
    in.dt = p.Ts;
    in.wrench[2] = 15.0;
    for (k = 0; k < 5; ++k) {
        assert_int_equal(hpfc_step(&a, &in, &oa), HPFC_OK);
        assert_int_equal(hpfc_step(&b, &in, &ob), HPFC_OK);
    }
    in.wrench[2] += jump[2];
    assert_int_equal(hpfc_shift_wrench(&b, jump), HPFC_OK);
    assert_int_equal(hpfc_step(&a, &in, &oa), HPFC_OK);  /* unannounced: a rate spike */
    assert_int_equal(hpfc_step(&b, &in, &ob), HPFC_OK);
    assert_true(fabs(oa.dsigma_eq[0]) > 10.0);            /* -0.3 N in 20 ms, filtered */
    assert_true(fabs(ob.dsigma_eq[0]) < 1e-9);
    assert_true(fabs(ob.phi_eq[0] - ob.sigma_eq[0]) < 1e-9);
    {
        double na = 0.0, nb = 0.0;
        for (i = 0; i < 7; ++i) {
            na = fmax(na, fabs(oa.qdd_c[i]));
            nb = fmax(nb, fabs(ob.qdd_c[i]));
        }
        print_message("re-bias by 0.3 N: max |qdd| %.3f unannounced, %.3f announced\n", na, nb);
        assert_true(nb < 0.5 * na);
    }
    assert_int_equal(hpfc_shift_wrench(&b, NULL), HPFC_E_NULL);
    {
        double bad[6] = {0, 0, NAN, 0, 0, 0};
        assert_int_equal(hpfc_shift_wrench(&b, bad), HPFC_E_NONFINITE);
    }
}

/* The tilt feed-forward (docs/method.md sec. 2.6): in contact, a reference angular
 * acceleration about the tool's x adds ff_tilt times it to the tool's angular
 * acceleration about x, exactly (level 1 is solved exactly; the lower levels act in its
 * null space), and nothing about y or along z; a reference of constant orientation
 * gives the same command, bit for bit, whatever ff_tilt. */
static void test_tilt_feedforward(void **st)
{
    hpfc_chain ch;
    hpfc_params p;
    static hpfc_ctrl c0, c1;
    static hpfc_kin kin;
    hpfc_input in;
    hpfc_output o0, o1;
    double d[7], dz = 0.0, da = 0.0, db = 0.0;
    int i, k;
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&ch), HPFC_OK);
    hpfc_params_default(&p);
    assert_true(p.ff_tilt == 0.25);
    assert_int_equal(hpfc_init(&c1, &ch, &p, NULL), HPFC_OK);
    p.ff_tilt = 0.0;
    assert_int_equal(hpfc_init(&c0, &ch, &p, NULL), HPFC_OK);
    memset(&in, 0, sizeof in);
    memcpy(in.q, sawyer_q0, sizeof sawyer_q0);
    assert_int_equal(hpfc_kin_fk(&ch, in.q, &in.ref.pose), HPFC_OK);
    in.ref.flags = HPFC_REF_HAS_TWIST | HPFC_REF_HAS_ACCEL;
    in.dt = p.Ts;
    in.wrench[2] = 15.0;
    for (k = 0; k < 3; ++k) {
        assert_int_equal(hpfc_step(&c0, &in, &o0), HPFC_OK);
        assert_int_equal(hpfc_step(&c1, &in, &o1), HPFC_OK);
        assert_int_equal(o1.mode, HPFC_MODE_CONTACT);
        assert_memory_equal(o0.qdd_c, o1.qdd_c, sizeof o0.qdd_c);
    }
    /* 1 rad/s^2 about the tool's x, base frame */
    assert_int_equal(hpfc_kin_eval(&ch, in.q, &kin), HPFC_OK);
    for (i = 0; i < 3; ++i) in.ref.accel[3 + i] = kin.tcp.R[i][0];
    assert_int_equal(hpfc_step(&c0, &in, &o0), HPFC_OK);
    assert_int_equal(hpfc_step(&c1, &in, &o1), HPFC_OK);
    assert_true(o1.res[0] < 1e-9 && o0.res[0] < 1e-9);
    for (i = 0; i < 7; ++i) d[i] = o1.qdd_c[i] - o0.qdd_c[i];
    for (i = 0; i < 7; ++i) {
        dz += kin.Jn[2][i] * d[i];
        da += kin.Jn[3][i] * d[i];
        db += kin.Jn[4][i] * d[i];
    }
    assert_true(fabs(da - 0.25) < 1e-9);
    assert_true(fabs(db) < 1e-9 && fabs(dz) < 1e-9);
    /* 10 rad/s^2: the feed-forward stops at the row's authority u+ W / (Ks K) */
    for (i = 0; i < 3; ++i) in.ref.accel[3 + i] = 10.0 * kin.tcp.R[i][0];
    assert_int_equal(hpfc_step(&c0, &in, &o0), HPFC_OK);
    assert_int_equal(hpfc_step(&c1, &in, &o1), HPFC_OK);
    for (i = 0, da = 0.0; i < 7; ++i) da += kin.Jn[3][i] * (o1.qdd_c[i] - o0.qdd_c[i]);
    assert_true(fabs(da - p.u_plus * p.W_eq[1] / (p.Ks_eq[1] * p.K_eq[1])) < 1e-9);
    /* a turning reference without its acceleration (backward differences): nothing fed */
    in.ref.flags = HPFC_REF_HAS_TWIST;
    for (k = 1; k <= 3; ++k) {
        double wv[3] = {0.0, 0.0, 0.0}, Rw[3][3];
        int a, b2, m;
        wv[0] = 0.01 * k;
        hpfc_rot_exp(wv, Rw);
        for (a = 0; a < 3; ++a)
            for (b2 = 0; b2 < 3; ++b2) {
                double v = 0.0;
                for (m = 0; m < 3; ++m) v += Rw[a][m] * kin.tcp.R[m][b2];
                in.ref.pose.R[a][b2] = v;
            }
        assert_int_equal(hpfc_step(&c0, &in, &o0), HPFC_OK);
        assert_int_equal(hpfc_step(&c1, &in, &o1), HPFC_OK);
        assert_memory_equal(o0.qdd_c, o1.qdd_c, sizeof o0.qdd_c);
    }
    /* only 0 to 1 */
    p.ff_tilt = 1.5;
    assert_int_equal(hpfc_params_validate(&p, 7, NULL), HPFC_E_PARAM);
    p.ff_tilt = -0.1;
    assert_int_equal(hpfc_params_validate(&p, 7, NULL), HPFC_E_PARAM);
}

/* bias_accel: with it, every acceleration target subtracts the TCP's bias acceleration
 * (hpfc_kin_bias, checked against finite differences in test_kin_bias.c): in contact the
 * level-2 rows move by exactly -dJ/dt qd (x, y, rz; the force rows not at all), in the
 * approach the tool-frame rows z, a, b too; at 0 the command is bit-identical to the
 * paper's. Bound: 1e-9 (the levels are solved exactly: 6 rows on 7 joints). */
static void test_bias_accel(void **st)
{
    hpfc_chain ch;
    hpfc_params p;
    static hpfc_ctrl c0, c1, c2;
    static hpfc_kin kin;
    hpfc_input in;
    hpfc_output o0, o1, o2;
    double bias[6], bias_n[6];
    static const double qd[7] = {0.2, -0.15, 0.1, 0.25, -0.2, 0.15, 0.3};
    int i, j, mode;
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&ch), HPFC_OK);
    hpfc_params_default(&p);
    assert_true(p.bias_accel == 0.0);
    assert_int_equal(hpfc_init(&c0, &ch, &p, NULL), HPFC_OK);
    assert_int_equal(hpfc_init(&c2, &ch, &p, NULL), HPFC_OK);
    p.bias_accel = 1.0;
    assert_int_equal(hpfc_init(&c1, &ch, &p, NULL), HPFC_OK);
    for (mode = 0; mode < 2; ++mode) {
        memset(&in, 0, sizeof in);
        memcpy(in.q, sawyer_q0, sizeof sawyer_q0);
        memcpy(in.qd, qd, sizeof qd);
        assert_int_equal(hpfc_kin_fk(&ch, in.q, &in.ref.pose), HPFC_OK);
        in.ref.flags = HPFC_REF_HAS_TWIST | HPFC_REF_HAS_ACCEL;
        in.dt = p.Ts;
        in.wrench[2] = mode == 0 ? 15.0 : 0.0; /* contact, then an approach */
        hpfc_reset(&c0);
        hpfc_reset(&c1);
        hpfc_reset(&c2);
        assert_int_equal(hpfc_step(&c0, &in, &o0), HPFC_OK);
        assert_int_equal(hpfc_step(&c1, &in, &o1), HPFC_OK);
        assert_int_equal(hpfc_step(&c2, &in, &o2), HPFC_OK);
        assert_int_equal(o1.mode, mode == 0 ? HPFC_MODE_CONTACT : HPFC_MODE_APPROACH);
        assert_memory_equal(o0.qdd_c, o2.qdd_c, sizeof o0.qdd_c);
        assert_true(o0.res[0] < 1e-9 && o1.res[0] < 1e-9 && o0.res[1] < 1e-9 && o1.res[1] < 1e-9);
        assert_int_equal(hpfc_kin_eval(&ch, in.q, &kin), HPFC_OK);
        hpfc_kin_bias(&kin, in.qd, bias, bias_n);
        for (i = 0; i < 6; ++i) {
            double dj = 0.0, djn = 0.0;
            for (j = 0; j < 7; ++j) {
                dj += kin.J[i][j] * (o1.qdd_c[j] - o0.qdd_c[j]);
                djn += kin.Jn[i][j] * (o1.qdd_c[j] - o0.qdd_c[j]);
            }
            if (i == 0 || i == 1 || i == 5) assert_true(fabs(dj + bias[i]) < 1e-9);
            if (i >= 2 && i <= 4) assert_true(fabs(djn + (mode == 0 ? 0.0 : bias_n[i])) < 1e-9);
        }
        assert_true(fabs(bias[0]) + fabs(bias[1]) + fabs(bias[5]) > 1e-3); /* it is tested */
    }
    p.bias_accel = 0.5;
    assert_int_equal(hpfc_params_validate(&p, 7, NULL), HPFC_E_PARAM);
}

/* in_brake: on the active inequality row of a tool moving into a rising lateral force,
 * the deceleration along the force is at least v_n dFxy/dt / (2 (Fxy_max + in_brake -
 * Fxy)), at most in_brake_max, never less than the sliding mode's own; with in_brake 0,
 * or the tool moving away from the force, the paper's row exactly. Bound: 1e-9 (level 1
 * is solved exactly: 4 rows on 7 joints). */
static void test_impact_brake(void **st)
{
    hpfc_chain ch;
    hpfc_params p;
    static hpfc_ctrl c0, c1;
    static hpfc_kin kin;
    hpfc_input in;
    hpfc_output o0, o1;
    double vn = 0.0, a0 = 0.0, a1 = 0.0, dF, need, paper;
    int i, k, dir;
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&ch), HPFC_OK);
    hpfc_params_default(&p);
    assert_true(p.in_brake == 0.0 && p.in_brake_max == 3.0);
    for (dir = 1; dir >= -1; dir -= 2) {
        assert_int_equal(hpfc_init(&c0, &ch, &p, NULL), HPFC_OK);
        p.in_brake = 5.0;
        assert_int_equal(hpfc_init(&c1, &ch, &p, NULL), HPFC_OK);
        p.in_brake = 0.0;
        memset(&in, 0, sizeof in);
        memcpy(in.q, sawyer_q0, sizeof sawyer_q0);
        assert_int_equal(hpfc_kin_eval(&ch, in.q, &kin), HPFC_OK);
        assert_int_equal(hpfc_kin_fk(&ch, in.q, &in.ref.pose), HPFC_OK);
        in.dt = p.Ts;
        in.wrench[2] = 15.0;
        /* joint 1 turning: the TCP moves along the tool's x (the force's direction) at v_n */
        in.qd[0] = dir * 0.2;
        for (i = 0; i < 7; ++i) vn += kin.Jn[0][i] * in.qd[i];
        if (vn < 0.0) {
            in.qd[0] = -in.qd[0];
            vn = -vn;
        }
        if (dir < 0) {
            in.qd[0] = -in.qd[0]; /* moving away from the force */
        }
        for (k = 0; k < 4; ++k) {
            in.wrench[0] = 10.0 + 4.0 * k; /* 10, 14, 18, 22 N: rising, active at the end */
            assert_int_equal(hpfc_step(&c0, &in, &o0), HPFC_OK);
            assert_int_equal(hpfc_step(&c1, &in, &o1), HPFC_OK);
        }
        assert_true(o0.in_active && o1.in_active && o0.res[0] < 1e-9 && o1.res[0] < 1e-9);
        for (i = 0, a0 = a1 = 0.0; i < 7; ++i) {
            a0 += kin.Jn[0][i] * o0.qdd_c[i];
            a1 += kin.Jn[0][i] * o1.qdd_c[i];
        }
        /* the force lies along tool x (Fy = 0): h = (1, 0) */
        paper = (p.W_in / p.Ks_xy) * o0.s_in * p.u_plus / p.K_in;
        dF = (o1.phi_in - o1.sigma_in) / p.K_in;
        need = vn * dF / (2.0 * (p.Fxy_max + 5.0 - o1.wrench_f[0]));
        assert_true(fabs(a0 + paper) < 1e-9);
        if (dir > 0) {
            assert_true(need > paper); /* the brake acts here */
            assert_true(fabs(a1 + fmin(need, p.in_brake_max)) < 1e-9);
        } else {
            assert_memory_equal(o0.qdd_c, o1.qdd_c, sizeof o0.qdd_c);
        }
        vn = 0.0;
    }
    p.in_brake = -1.0;
    assert_int_equal(hpfc_params_validate(&p, 7, NULL), HPFC_E_PARAM);
    p.in_brake = 5.0;
    p.in_brake_max = 0.0;
    assert_int_equal(hpfc_params_validate(&p, 7, NULL), HPFC_E_PARAM);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_priority_sawyer),
        cmocka_unit_test(test_priority_panda_iiwa),
        cmocka_unit_test(test_priority_six_joints),
        cmocka_unit_test(test_inactive_inequality_uses_no_rank),
        cmocka_unit_test(test_rank_loss_at_singularity),
        cmocka_unit_test(test_input_errors),
        cmocka_unit_test(test_first_step_and_rates),
        cmocka_unit_test(test_super_twisting_state),
        cmocka_unit_test(test_rebias_without_spike),
        cmocka_unit_test(test_tilt_feedforward),
        cmocka_unit_test(test_bias_accel),
        cmocka_unit_test(test_impact_brake),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
