/* Joint limits (joint_limits.h): the one-sided sliding-mode rows (which joints, which
 * sign, the commutation value, the row budget), the command scaling against an exact
 * feasibility check with the priority order (level 1 untouched, level 2 scaled against
 * level 1 alone, level 3 against what is left, each factor as large as fits), and the rows
 * inside hpfc_step, held or released. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "hpfc/hpfc.h"
#include "commutation.h"  /* private: src/commutation.h, the rows' s(phi) */
#include "limits_stage.h" /* private: src/limits_stage.h */
#include "rng.h"

static void test_rows(void **st)
{
    hpfc_chain ch;
    hpfc_params p;
    hpfc_mat A;
    double q[7] = {0}, qd[7] = {0}, b[7];
    unsigned mask, flags = 0;
    int rows, j;
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&ch), HPFC_OK);
    hpfc_params_default(&p);
    A.cols = 7;
    /* mid-range, at rest: no row */
    for (j = 0; j < 7; ++j) q[j] = 0.5 * (ch.joint[j].lower + ch.joint[j].upper);
    assert_int_equal(hpfc_jl_rows(&ch, &p, q, qd, 3, &A, b, 0, &mask, &flags), 0);
    assert_int_equal(mask, 0u);
    /* joint 2 (index 1) moving towards its upper soft limit: phi = sigma + K qd >= 0 */
    q[1] = ch.joint[1].upper - p.jl_margin - 0.1;
    qd[1] = 0.5; /* 0.1 rad away, K_jl qd = 0.15: phi = 0.05 */
    rows = hpfc_jl_rows(&ch, &p, q, qd, 3, &A, b, 0, &mask, &flags);
    assert_int_equal(rows, 1);
    assert_int_equal(mask, 1u << 1);
    for (j = 0; j < 7; ++j) assert_true(A.a[0][j] == (j == 1 ? p.K_jl : 0.0));
    assert_true(fabs(b[0] + p.u_jl * tanh(0.05 / p.K_sj)) < 1e-12);
    /* moving away from it at the same distance: no row */
    qd[1] = -0.5;
    assert_int_equal(hpfc_jl_rows(&ch, &p, q, qd, 3, &A, b, 0, &mask, &flags), 0);
    /* lower limit: mirrored sign */
    q[1] = ch.joint[1].lower + p.jl_margin - 0.01;
    qd[1] = 0.0;
    rows = hpfc_jl_rows(&ch, &p, q, qd, 3, &A, b, 2, &mask, &flags);
    assert_int_equal(rows, 1);
    assert_true(A.a[2][1] == -p.K_jl);
    assert_true(b[2] < 0.0);
    /* four joints in their zones, room for two: the two furthest in, flagged */
    for (j = 0; j < 4; ++j) {
        q[j] = ch.joint[j].upper - p.jl_margin + 0.01 * (j + 1);
        qd[j] = 0.0;
    }
    flags = 0;
    rows = hpfc_jl_rows(&ch, &p, q, qd, 2, &A, b, 0, &mask, &flags);
    assert_int_equal(rows, 2);
    assert_int_equal(mask, (1u << 3) | (1u << 2));
    assert_true((flags & HPFC_LIM_ROWS_FULL) != 0);
    /* u_jl = 0 switches them off */
    p.u_jl = 0.0;
    assert_int_equal(hpfc_jl_rows(&ch, &p, q, qd, 3, &A, b, 0, &mask, &flags), 0);
}

/* Feasible: every joint within acceleration and next-period velocity bounds. */
static int feasible(const hpfc_chain *ch, const hpfc_params *p, const double *qd, double dt,
                    const double *x, double tol)
{
    int i;
    for (i = 0; i < ch->n; ++i) {
        const double a = ch->joint[i].acc_max > 0.0 ? ch->joint[i].acc_max : p->qdd_max;
        const double v = p->vel_ratio * ch->joint[i].vel_max;
        if (fabs(x[i]) > a + tol || fabs(qd[i] + dt * x[i]) > v + tol * dt) return 0;
    }
    return 1;
}

static void test_scaling_random(void **st)
{
    hpfc_chain ch;
    hpfc_params p;
    rng_state r;
    int t, i, scaled2 = 0, scaled3 = 0, clamped = 0;
    (void)st;
    assert_int_equal(hpfc_robot_panda(&ch), HPFC_OK); /* has acc_max per joint */
    hpfc_params_default(&p);
    rng_seed(&r, 77);
    for (t = 0; t < 20000; ++t) {
        double share[3][HPFC_MAX_DOF], qd[7], qdd[7], alpha[3], x[7], dt = 0.02;
        unsigned flags = 0;
        const double big = t % 3 == 0 ? 40.0 : 8.0;
        for (i = 0; i < 7; ++i) {
            qd[i] = rng_range(&r, -1.0, 1.0) * ch.joint[i].vel_max;
            share[0][i] = rng_range(&r, -0.3, 0.3) * (t % 5 == 0 ? 30.0 : 1.0);
            share[1][i] = rng_range(&r, -big, big);
            share[2][i] = rng_range(&r, -big, big);
        }
        hpfc_limit_scale(&ch, &p, qd, dt, NULL, (const double(*)[HPFC_MAX_DOF])share, qdd, alpha, &flags);
        assert_true(feasible(&ch, &p, qd, dt, qdd, 1e-9));
        assert_true(alpha[0] == 1.0);
        assert_true(alpha[1] >= 0.0 && alpha[1] <= 1.0 && alpha[2] >= 0.0 && alpha[2] <= 1.0);
        if (flags & HPFC_LIM_LEVEL1) {
            /* only when level 1 alone does not fit: a level scaled onto a bound may
             * round an ulp past it, and that must not be blamed on level 1 */
            assert_false(feasible(&ch, &p, qd, dt, share[0], 0.0));
            clamped++;
            continue;
        }
        /* level 1 kept whole: qdd is exactly its share plus the scaled others */
        for (i = 0; i < 7; ++i)
            assert_true(fabs(qdd[i] - (share[0][i] + alpha[1] * share[1][i] + alpha[2] * share[2][i])) < 1e-12);
        /* the priority order: level 2's factor is decided against level 1 alone, so
         * level 3 can never take room from it; level 3 gets what is left */
        if (alpha[1] < 1.0) scaled2++;
        if (alpha[2] < 1.0) scaled3++;
        /* as large as fits: a little more of the scaled share would not fit */
        if (alpha[1] < 1.0) {
            for (i = 0; i < 7; ++i) x[i] = share[0][i] + fmin(1.0, alpha[1] + 1e-6) * share[1][i];
            assert_false(feasible(&ch, &p, qd, dt, x, 0.0));
        }
        if (alpha[2] < 1.0) {
            for (i = 0; i < 7; ++i)
                x[i] = share[0][i] + alpha[1] * share[1][i] + fmin(1.0, alpha[2] + 1e-6) * share[2][i];
            assert_false(feasible(&ch, &p, qd, dt, x, 0.0));
        }
    }
    print_message("20000 commands: level 2 scaled %d, level 3 scaled %d, level 1 clamped %d\n",
                  scaled2, scaled3, clamped);
    assert_true(scaled2 > 100 && scaled3 > 1000 && clamped > 10);
}

/* A command already on a joint bound and a share whose component along it is round-off:
 * the share keeps its full size whatever the round-off's sign (it used to flip its
 * factor between 0 and 1 on the last bit), and the command stays exactly on the bound. */
static void test_round_off_along_a_bound(void **st)
{
    hpfc_chain ch;
    hpfc_params p;
    int sgn, i;
    (void)st;
    assert_int_equal(hpfc_robot_panda(&ch), HPFC_OK);
    hpfc_params_default(&p);
    for (sgn = -1; sgn <= 1; sgn += 2) {
        double share[3][HPFC_MAX_DOF] = {{0.0}}, qd[HPFC_MAX_DOF] = {0.0}, qdd[HPFC_MAX_DOF];
        double alpha[3];
        unsigned flags = 0;
        const double a0 = ch.joint[0].acc_max, u = nextafter(a0, 2.0 * a0) - a0;
        share[0][0] = a0;             /* level 1 exactly on joint 1's acceleration bound */
        share[1][0] = sgn * 2.0 * u;  /* level 2: two ulps of round-off along it */
        for (i = 1; i < 7; ++i) share[1][i] = 0.1 * (i % 2 ? 1.0 : -1.0);
        share[2][0] = -sgn * 2.0 * u;
        for (i = 1; i < 7; ++i) share[2][i] = 0.05;
        hpfc_limit_scale(&ch, &p, qd, p.Ts, NULL, (const double(*)[HPFC_MAX_DOF])share, qdd,
                         alpha, &flags);
        assert_true(alpha[1] == 1.0 && alpha[2] == 1.0);
        assert_true(qdd[0] <= a0 && qdd[0] >= a0 * (1.0 - 1e-15));
        for (i = 1; i < 7; ++i) assert_true(qdd[i] == share[1][i] + share[2][i]);
        assert_int_equal(flags & (HPFC_LIM_LEVEL1 | HPFC_LIM_SCALED_2 | HPFC_LIM_SCALED_3), 0);
    }
    /* a real excess past the bound is still scaled */
    {
        double share[3][HPFC_MAX_DOF] = {{0.0}}, qd[HPFC_MAX_DOF] = {0.0}, qdd[HPFC_MAX_DOF];
        double alpha[3];
        unsigned flags = 0;
        share[0][0] = ch.joint[0].acc_max;
        share[1][0] = 1e-9;
        hpfc_limit_scale(&ch, &p, qd, p.Ts, NULL, (const double(*)[HPFC_MAX_DOF])share, qdd,
                         alpha, &flags);
        assert_true(alpha[1] == 0.0);
        assert_true(qdd[0] == ch.joint[0].acc_max);
    }
}

static void test_scaling_off_and_overspeed(void **st)
{
    hpfc_chain ch;
    hpfc_params p;
    double share[3][HPFC_MAX_DOF] = {{0}}, qd[7] = {0}, qdd[7], alpha[3];
    unsigned flags = 0;
    int i;
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&ch), HPFC_OK);
    hpfc_params_default(&p);
    for (i = 0; i < 7; ++i) share[1][i] = 100.0;
    p.vel_ratio = 0.0;
    hpfc_limit_scale(&ch, &p, qd, 0.02, NULL, (const double(*)[HPFC_MAX_DOF])share, qdd, alpha, &flags);
    for (i = 0; i < 7; ++i) assert_true(qdd[i] == 100.0);
    assert_int_equal(flags, 0u);
    /* a joint measured above its limit is braked at the full rate, whatever the levels */
    p.vel_ratio = 1.0;
    qd[0] = 1.5 * ch.joint[0].vel_max;
    hpfc_limit_scale(&ch, &p, qd, 0.02, NULL, (const double(*)[HPFC_MAX_DOF])share, qdd, alpha, &flags);
    assert_true(qdd[0] == -p.qdd_max);
    assert_true(alpha[1] == 0.0);
}

/* The TCP speed bound: with the base Jacobian at random Sawyer configurations, the
 * next-period TCP speed along each base axis stays within v_tcp_max whatever levels 2
 * and 3 ask, and the factors are as large as fit. */
static void test_tcp_speed(void **st)
{
    hpfc_chain ch;
    hpfc_params p;
    hpfc_kin k;
    rng_state r;
    int t, i, a, scaled = 0;
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&ch), HPFC_OK);
    hpfc_params_default(&p);
    p.qdd_max = 100.0; /* so that the TCP bound is the one that binds */
    rng_seed(&r, 78);
    for (t = 0; t < 5000; ++t) {
        double q[7], qd[7], share[3][HPFC_MAX_DOF], qdd[7], alpha[3], x[7], dt = 0.02;
        unsigned flags = 0;
        int inside = 1, over = 0;
        for (i = 0; i < 7; ++i) {
            q[i] = rng_range(&r, ch.joint[i].lower, ch.joint[i].upper);
            qd[i] = rng_range(&r, -0.15, 0.15);
            share[0][i] = rng_range(&r, -0.05, 0.05);
            share[1][i] = rng_range(&r, -20.0, 20.0);
            share[2][i] = rng_range(&r, -20.0, 20.0);
        }
        assert_int_equal(hpfc_kin_eval(&ch, q, &k), HPFC_OK);
        for (a = 0; a < 3; ++a) {
            double v = 0.0;
            for (i = 0; i < 7; ++i) v += k.J[a][i] * qd[i];
            if (fabs(v) > p.v_tcp_max) inside = 0;
        }
        hpfc_limit_scale(&ch, &p, qd, dt, (const double(*)[HPFC_MAX_DOF])k.J,
                         (const double(*)[HPFC_MAX_DOF])share, qdd, alpha, &flags);
        if (!inside || (flags & (HPFC_LIM_LEVEL1 | HPFC_LIM_TCP_LEVEL1))) continue;
        for (a = 0; a < 3; ++a) {
            double v = 0.0;
            for (i = 0; i < 7; ++i) v += k.J[a][i] * (qd[i] + dt * qdd[i]);
            assert_true(fabs(v) <= p.v_tcp_max * (1.0 + 1e-9));
        }
        if (alpha[1] < 1.0) {
            scaled++;
            /* a little more of level 2 breaks a joint or a TCP bound */
            for (i = 0; i < 7; ++i) x[i] = share[0][i] + (alpha[1] + 1e-6) * share[1][i];
            for (a = 0; a < 3; ++a) {
                double v = 0.0;
                for (i = 0; i < 7; ++i) v += k.J[a][i] * (qd[i] + dt * x[i]);
                if (fabs(v) > p.v_tcp_max) over = 1;
            }
            for (i = 0; i < 7; ++i)
                if (fabs(x[i]) > p.qdd_max || fabs(qd[i] + dt * x[i]) > ch.joint[i].vel_max) over = 1;
            assert_true(over);
        }
    }
    print_message("5000 commands at random Sawyer configurations: level 2 scaled %d\n", scaled);
    assert_true(scaled > 500);
}

/* Inside hpfc_step: a joint in its zone gets a row, the row holds exactly (the joint
 * brakes at -u_jl s(phi) / K_jl), and the force rows keep their rank. */
static void test_step_row(void **st)
{
    hpfc_chain ch;
    hpfc_params p;
    static hpfc_ctrl c;
    hpfc_input in;
    hpfc_output o;
    double phi, want;
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&ch), HPFC_OK);
    hpfc_params_default(&p);
    ch.joint[6].upper = p.q0[6] + p.jl_margin + 0.02;
    assert_int_equal(hpfc_init(&c, &ch, &p, NULL), HPFC_OK);
    memset(&in, 0, sizeof in);
    memcpy(in.q, p.q0, sizeof in.q); /* the paper's q0, Table 2 */
    in.qd[6] = 0.3;
    in.wrench[2] = 15.0;
    assert_int_equal(hpfc_kin_fk(&ch, in.q, &in.ref.pose), HPFC_OK);
    in.dt = p.Ts;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
    assert_int_equal(o.mode, HPFC_MODE_CONTACT);
    assert_int_equal(o.jl_rows, 1);
    assert_int_equal(o.jl_mask, 1u << 6);
    assert_int_equal(o.rows1, 4);
    assert_int_equal(o.rank1, 4);
    phi = -0.02 + p.K_jl * 0.3;
    want = -p.u_jl * tanh(phi / p.K_sj) / p.K_jl;
    assert_true(fabs(o.qdd_c[6] - want) < 1e-9 * fabs(want));
    assert_true((o.limit_flags & HPFC_LIM_LEVEL1) == 0);
}

/* The release of a joint-limit row (controller.c, jl_release_stage), over random states
 * with one to three joints in their zones: every joint whose phi >= 0 either keeps its
 * row, and its acceleration is the row's exactly, or is released, and the command moves
 * it off its limit at least as fast as the row would (K_jl side qdd <= -u_jl s(phi)).
 * Both happen, and a joint at rest on its limit under a pull away from it is released
 * (the row alone would hold it there forever). The scaling is off (vel_ratio 0), so the
 * command is the levels' sum that the release judged. */
static void test_step_release(void **st)
{
    hpfc_chain ch;
    hpfc_params p;
    static hpfc_ctrl c;
    rng_state r;
    int trial, kept = 0, released = 0, i, j;
    (void)st;
    rng_seed(&r, 41);
    for (trial = 0; trial < 6000; ++trial) {
        hpfc_input in;
        hpfc_output o;
        double phi[7], side[7];
        const int zones = rng_int(&r, 1, 3);
        assert_int_equal(hpfc_robot_sawyer(&ch), HPFC_OK);
        hpfc_params_default(&p);
        p.vel_ratio = 0.0;
        p.K_3p = rng_range(&r, 0.5, 20.0); /* a home pull of any strength, either way */
        memset(&in, 0, sizeof in);
        memcpy(in.q, p.q0, sizeof in.q);
        for (j = 0; j < 7; ++j) {
            in.q[j] += rng_range(&r, -0.3, 0.3);
            in.qd[j] = rng_range(&r, -0.2, 0.2);
        }
        /* the zones: the chain's limit put just beyond (or on) the joint's soft zone */
        for (i = 0; i < zones; ++i) {
            const int jz = rng_int(&r, 0, 6);
            const double into = rng_range(&r, -0.02, 0.05);
            if (rng_int(&r, 0, 1)) ch.joint[jz].upper = in.q[jz] + p.jl_margin - into;
            else ch.joint[jz].lower = in.q[jz] - p.jl_margin + into;
            if (rng_int(&r, 0, 3) == 0) in.qd[jz] = 0.0; /* at rest */
        }
        if (hpfc_init(&c, &ch, &p, NULL) != HPFC_OK) continue; /* q0 outside: not a case */
        in.wrench[2] = 15.0;
        assert_int_equal(hpfc_kin_fk(&ch, in.q, &in.ref.pose), HPFC_OK);
        for (j = 0; j < 3; ++j) in.ref.pose.p[j] += rng_range(&r, -0.01, 0.01);
        in.dt = p.Ts;
        if (hpfc_step(&c, &in, &o) != HPFC_OK) continue;
        for (j = 0; j < 7; ++j) {
            const double up = in.q[j] - (ch.joint[j].upper - p.jl_margin) + p.K_jl * in.qd[j];
            const double lo = (ch.joint[j].lower + p.jl_margin) - in.q[j] - p.K_jl * in.qd[j];
            phi[j] = up >= lo ? up : lo;
            side[j] = up >= lo ? 1.0 : -1.0;
        }
        for (j = 0; j < 7; ++j) {
            double b, a;
            if (phi[j] < 0.0) continue;
            b = -p.u_jl * hpfc_s_in(p.in_mode, phi[j], p.K_sj);
            a = side[j] * p.K_jl * o.qdd_c[j];
            if (o.jl_mask & (1u << j)) {
                kept++;
                assert_true(fabs(a - b) <= 1e-9 * (1.0 + fabs(b)));
            } else {
                released++;
                assert_true(a <= b + 1e-12);
            }
        }
    }
    print_message("joints in their zones: %d kept their rows, %d released\n", kept, released);
    assert_true(kept > 500 && released > 40);

    /* at rest on its soft limit, pulled away by the home pull: released */
    {
        hpfc_input in;
        hpfc_output o;
        assert_int_equal(hpfc_robot_sawyer(&ch), HPFC_OK);
        hpfc_params_default(&p);
        memset(&in, 0, sizeof in);
        memcpy(in.q, p.q0, sizeof in.q);
        in.q[6] = p.q0[6] + 0.3;                        /* home is 0.3 rad below */
        ch.joint[6].upper = in.q[6] + p.jl_margin;      /* on its soft upper limit */
        assert_int_equal(hpfc_init(&c, &ch, &p, NULL), HPFC_OK);
        in.wrench[2] = 15.0;
        assert_int_equal(hpfc_kin_fk(&ch, in.q, &in.ref.pose), HPFC_OK);
        in.dt = p.Ts;
        assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
        assert_int_equal(o.jl_rows, 0);
        assert_int_equal(o.jl_mask, 0u);
        assert_int_equal(o.rows1, 3);
        assert_true(o.qdd_c[6] < 0.0); /* off the limit */
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rows),
        cmocka_unit_test(test_scaling_random),
        cmocka_unit_test(test_round_off_along_a_bound),
        cmocka_unit_test(test_scaling_off_and_overspeed),
        cmocka_unit_test(test_tcp_speed),
        cmocka_unit_test(test_step_row),
        cmocka_unit_test(test_step_release),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
