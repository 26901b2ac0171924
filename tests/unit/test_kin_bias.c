/* hpfc_kin_bias against central finite differences of the Jacobians along the motion,
 * d/dt (J(q + t qd) qd) at t = 0 with a step of 1e-5 s (truncation error ~1e-10 of the
 * values here): the base-frame and the TCP-frame bias, on the Sawyer, the Panda and the iiwa 14 (7 joints, axes turned by the
 * URDFs' rotations) and the two 6-joint arms (tests/support/arms6.c),
 * at 20 seeded random states each. Bound: 1e-7 m/s^2 (rad/s^2) absolute plus 1e-6 of
 * the largest component, for biases of about 0.01 to 5. Printed: the worst error. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>

#include "arms6.h"
#include "hpfc/hpfc.h"
#include "rng.h"

static double worst_abs = 0.0;

static void fd_bias(const hpfc_chain *c, const double *q, const double *qd, double base[6],
                    double tool[6])
{
    const double h = 1e-5;
    double qp[HPFC_MAX_DOF], qm[HPFC_MAX_DOF];
    hpfc_kin kp, km;
    int i, r;
    for (i = 0; i < c->n; ++i) {
        qp[i] = q[i] + h * qd[i];
        qm[i] = q[i] - h * qd[i];
    }
    assert_int_equal(hpfc_kin_eval(c, qp, &kp), HPFC_OK);
    assert_int_equal(hpfc_kin_eval(c, qm, &km), HPFC_OK);
    for (r = 0; r < 6; ++r) {
        double b = 0.0, t = 0.0;
        for (i = 0; i < c->n; ++i) {
            b += (kp.J[r][i] - km.J[r][i]) * qd[i];
            t += (kp.Jn[r][i] - km.Jn[r][i]) * qd[i];
        }
        base[r] = b / (2.0 * h);
        tool[r] = t / (2.0 * h);
    }
}

static void check_chain(const hpfc_chain *c, const double *home, uint64_t seed)
{
    rng_state s;
    int k, i, r;
    rng_seed(&s, seed);
    for (k = 0; k < 20; ++k) {
        double q[HPFC_MAX_DOF] = {0}, qd[HPFC_MAX_DOF] = {0}, b[6], t[6], fb[6], ft[6], big = 0.0;
        hpfc_kin kin;
        for (i = 0; i < c->n; ++i) {
            q[i] = home[i] + 0.8 * (rng_uniform(&s) - 0.5);
            qd[i] = 2.0 * (rng_uniform(&s) - 0.5); /* up to 1 rad/s a joint */
        }
        assert_int_equal(hpfc_kin_eval(c, q, &kin), HPFC_OK);
        hpfc_kin_bias(&kin, qd, b, t);
        fd_bias(c, q, qd, fb, ft);
        for (r = 0; r < 6; ++r) big = fmax(big, fmax(fabs(fb[r]), fabs(ft[r])));
        for (r = 0; r < 6; ++r) {
            const double eb = fabs(b[r] - fb[r]), et = fabs(t[r] - ft[r]);
            worst_abs = fmax(worst_abs, fmax(eb, et));
            assert_true(eb <= 1e-7 + 1e-6 * big);
            assert_true(et <= 1e-7 + 1e-6 * big);
        }
        assert_true(big > 1e-3); /* the motion has a bias worth checking */
    }
}

static void test_sawyer_panda(void **st)
{
    static const char *const names[] = {"sawyer", "panda", "iiwa14"};
    hpfc_chain c;
    double home[HPFC_MAX_DOF];
    int m;
    (void)st;
    for (m = 0; m < 3; ++m) {
        assert_int_equal(hpfc_robot_by_name(names[m], &c), HPFC_OK);
        assert_int_equal(hpfc_robot_home_by_name(names[m], home), HPFC_OK);
        check_chain(&c, home, 11u + (uint64_t)m);
    }
}

static void test_six_joint_arms(void **st)
{
    hpfc_chain c;
    double home[HPFC_MAX_DOF];
    int a;
    (void)st;
    for (a = 0; a < ARMS6_COUNT; ++a) {
        assert_int_equal(arms6_chain(a, &c), HPFC_OK);
        assert_int_equal(arms6_home(a, home), HPFC_OK);
        check_chain(&c, home, 21u + (uint64_t)a);
    }
}

static void test_at_rest(void **st)
{
    /* no motion, no bias: exactly 0 */
    hpfc_chain c;
    hpfc_kin kin;
    double q[HPFC_MAX_DOF], qd[HPFC_MAX_DOF] = {0}, b[6], t[6];
    int r;
    (void)st;
    assert_int_equal(hpfc_robot_by_name("sawyer", &c), HPFC_OK);
    assert_int_equal(hpfc_robot_home_by_name("sawyer", q), HPFC_OK);
    assert_int_equal(hpfc_kin_eval(&c, q, &kin), HPFC_OK);
    hpfc_kin_bias(&kin, qd, b, t);
    for (r = 0; r < 6; ++r) {
        assert_true(b[r] == 0.0);
        assert_true(t[r] == 0.0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sawyer_panda),
        cmocka_unit_test(test_six_joint_arms),
        cmocka_unit_test(test_at_rest),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    printf("kin bias: worst |analytic - finite difference| %.1e over 100 states\n", worst_abs);
    return rc;
}
