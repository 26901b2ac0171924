/* The command guard: velocity and acceleration limits hold for any input, a non-finite
 * or missing qdd starts the stop, the stop ramps every joint to zero within its time,
 * and the position command integrates the velocity command. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>

#include "rng.h"
#include "safety.h"

static hpfc_limits lim7(void)
{
    hpfc_limits l;
    int i;
    l.n = 7;
    for (i = 0; i < 7; ++i) {
        l.v_max[i] = 1.0 + 0.5 * i;
        l.a_max[i] = 5.0;
    }
    l.stop_time_s = 0.3;
    return l;
}

static void test_limits_hold(void **st)
{
    hpfc_limits l = lim7();
    hpfc_guard g;
    hpfc_guard_out o;
    rng_state r;
    double q0[7] = {0}, qdd[7], prev[7] = {0};
    int k, i, clamps = 0;
    (void)st;
    rng_seed(&r, 3);
    assert_int_equal(hpfc_guard_init(&g, &l, q0), 0);
    for (k = 0; k < 20000; ++k) {
        for (i = 0; i < 7; ++i) qdd[i] = rng_normal(&r) * (k % 100 == 0 ? 1e6 : 20.0);
        hpfc_guard_step(&g, qdd, 0.02, &o);
        if (o.flags & (HPFC_GUARD_VEL_CLAMP | HPFC_GUARD_ACC_CLAMP)) clamps++;
        for (i = 0; i < 7; ++i) {
            assert_true(isfinite(o.v[i]));
            assert_true(fabs(o.v[i]) <= l.v_max[i]);
            assert_true(fabs(o.v[i] - prev[i]) <= l.a_max[i] * 0.02 * (1.0 + 1e-12));
            prev[i] = o.v[i];
        }
    }
    assert_true(clamps > 1000);
}

static void test_integration(void **st)
{
    hpfc_limits l = lim7();
    hpfc_guard g;
    hpfc_guard_out o;
    double q0[7] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7}, qdd[7] = {1, -1, 0.5, 0, 0, 0, 2};
    int k;
    (void)st;
    assert_int_equal(hpfc_guard_init(&g, &l, q0), 0);
    for (k = 0; k < 10; ++k) hpfc_guard_step(&g, qdd, 0.01, &o);
    /* v = 10 * 0.01 * qdd; q = q0 + sum_k v_k dt = q0 + 0.01^2 * qdd * (1+...+10) */
    assert_true(fabs(o.v[0] - 0.1) < 1e-12 && fabs(o.v[1] + 0.1) < 1e-12);
    assert_true(fabs(o.q[0] - (0.1 + 1e-4 * 55.0)) < 1e-12);
    assert_true(fabs(o.q[6] - (0.7 + 2e-4 * 55.0)) < 1e-12);
    assert_int_equal(o.flags, 0u);
}

static void stop_ramp(int nonfinite)
{
    hpfc_limits l = lim7();
    hpfc_guard g;
    hpfc_guard_out o;
    double q0[7] = {0}, qdd[7] = {4, 4, 4, 4, 4, 4, 4};
    int k, i, steps = 0;
    assert_int_equal(hpfc_guard_init(&g, &l, q0), 0);
    for (k = 0; k < 10; ++k) hpfc_guard_step(&g, qdd, 0.02, &o); /* v = 0.8 */
    if (nonfinite) {
        qdd[3] = NAN;
        hpfc_guard_step(&g, qdd, 0.02, &o);
        assert_true(o.flags & HPFC_GUARD_NONFINITE);
        steps = 1;
    } else {
        hpfc_guard_stop(&g);
    }
    for (k = 0; k < 100 && !(o.flags & HPFC_GUARD_STOPPED); ++k) {
        double before[7];
        for (i = 0; i < 7; ++i) before[i] = g.v[i];
        hpfc_guard_step(&g, qdd, 0.02, &o); /* qdd ignored while stopping */
        steps++;
        for (i = 0; i < 7; ++i) {
            assert_true(isfinite(o.v[i]));
            assert_true(fabs(o.v[i]) <= fabs(before[i]) + 1e-15); /* monotone to zero */
        }
    }
    assert_true(o.flags & HPFC_GUARD_STOPPED);
    for (i = 0; i < 7; ++i) assert_true(o.v[i] == 0.0);
    /* 0.3 s at 20 ms: 15 periods (the ramp from 0.8 rad/s needs 2.7 rad/s^2 < a_max) */
    assert_true(steps <= 16);
}

static void test_stop(void **st) { (void)st; stop_ramp(0); }
static void test_nonfinite_stops(void **st) { (void)st; stop_ramp(1); }

static void test_null_and_bad_limits(void **st)
{
    hpfc_limits l = lim7();
    hpfc_guard g;
    hpfc_guard_out o;
    (void)st;
    assert_int_equal(hpfc_guard_init(&g, &l, NULL), 0);
    hpfc_guard_step(&g, NULL, 0.02, &o);
    assert_true(o.flags & HPFC_GUARD_NONFINITE);
    l.v_max[2] = 0.0;
    assert_int_equal(hpfc_limits_check(&l), -1);
    l = lim7();
    l.a_max[0] = NAN;
    assert_int_equal(hpfc_limits_check(&l), -1);
    l = lim7();
    l.stop_time_s = 0.0;
    assert_int_equal(hpfc_limits_check(&l), -1);
    l = lim7();
    l.n = 8;
    assert_int_equal(hpfc_guard_init(&g, &l, NULL), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_limits_hold),
        cmocka_unit_test(test_integration),
        cmocka_unit_test(test_stop),
        cmocka_unit_test(test_nonfinite_stops),
        cmocka_unit_test(test_null_and_bad_limits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
