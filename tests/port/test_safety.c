/* The command guard: velocity and acceleration limits hold for any input, a non-finite
 * or missing qdd starts the stop, the stop ramps every joint to zero within its time,
 * the fast stop decelerates every joint at exactly its a_max (rest after |v|/a_max, the
 * shortest stop the limits allow), the position command integrates the velocity
 * command, and a period that is not one (1e308 s, -1 s, NaN) is refused. */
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

/* Joint i at v0_i = m_i a_i dt (a whole number of steps): the fast stop takes exactly
 * m_i periods, i.e. v0_i / a_i, decelerating by exactly a_i dt per period; the position
 * travels sum_k (v0 - k a dt) dt = v0^2 / (2 a) - v0 dt / 2. */
static void test_fast_stop_exact(void **st)
{
    hpfc_limits l = lim7();
    hpfc_guard g;
    hpfc_guard_out o;
    const double dt = 0.01;
    const int m[7] = {1, 3, 7, 12, 20, 0, 5};
    const double sign[7] = {1, -1, 1, -1, 1, 1, -1};
    double q0[7] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7}, v0[7], qs[7];
    int i, k, stopped_at = -1;
    (void)st;
    for (i = 0; i < 7; ++i) l.a_max[i] = 1.5 + 0.75 * i; /* a different a_max per joint */
    assert_int_equal(hpfc_guard_init(&g, &l, q0), 0);
    for (i = 0; i < 7; ++i) {
        v0[i] = sign[i] * m[i] * l.a_max[i] * dt;
        assert_true(fabs(v0[i]) <= l.v_max[i]);
        g.v[i] = v0[i]; /* the command when the stop arrives */
        qs[i] = g.q[i];
    }
    hpfc_guard_stop_fast(&g);
    for (k = 1; k <= 40; ++k) {
        hpfc_guard_step(&g, NULL, dt, &o);
        assert_true(o.flags & HPFC_GUARD_STOPPING);
        assert_true(o.flags & HPFC_GUARD_FAST);
        for (i = 0; i < 7; ++i) {
            /* exactly a_max: |v_k| = |v0| - k a dt until rest, then 0, sign kept */
            double want = k >= m[i] ? 0.0 : v0[i] - sign[i] * k * l.a_max[i] * dt;
            assert_true(isfinite(o.v[i]));
            assert_true(fabs(o.v[i] - want) <= 1e-12);
            assert_true(o.v[i] * sign[i] >= 0.0);
            if (k == m[i]) assert_true(o.v[i] == 0.0);
        }
        if (o.flags & HPFC_GUARD_STOPPED) {
            stopped_at = k;
            break;
        }
    }
    /* the whole stop: the slowest joint's m = 20 periods = 0.20 s = v0 / a_max exactly */
    assert_int_equal(stopped_at, 20);
    assert_true(fabs(stopped_at * dt - fabs(v0[4]) / l.a_max[4]) <= 1e-12);
    for (i = 0; i < 7; ++i) {
        double travel = sign[i] * (v0[i] * v0[i] / (2.0 * l.a_max[i]) - fabs(v0[i]) * dt / 2.0);
        assert_true(o.v[i] == 0.0);
        assert_true(fabs((o.q[i] - qs[i]) - travel) <= 1e-12);
    }
    /* at rest it stays at rest */
    hpfc_guard_step(&g, NULL, dt, &o);
    assert_true(o.flags & HPFC_GUARD_STOPPED);
}

/* The same state stopped by the ramp and by the fast stop: the ramp takes stop_time_s
 * (0.3 s, 15 periods of 20 ms), the fast stop v/a_max (0.8 rad/s at 5 rad/s^2: 0.16 s,
 * 8 periods), and never changes the command by more than a_max dt. */
static void test_fast_vs_ramp(void **st)
{
    hpfc_limits l = lim7();
    hpfc_guard g;
    hpfc_guard_out o;
    double q0[7] = {0}, qdd[7] = {4, 4, 4, 4, 4, 4, 4};
    int pass, k, i, steps[2];
    (void)st;
    for (pass = 0; pass < 2; ++pass) {
        double prev[7];
        assert_int_equal(hpfc_guard_init(&g, &l, q0), 0);
        for (k = 0; k < 10; ++k) hpfc_guard_step(&g, qdd, 0.02, &o); /* v = 0.8 */
        for (i = 0; i < 7; ++i) prev[i] = o.v[i];
        if (pass) hpfc_guard_stop_fast(&g);
        else hpfc_guard_stop(&g);
        for (k = 1; k <= 100; ++k) {
            hpfc_guard_step(&g, qdd, 0.02, &o); /* qdd ignored while stopping */
            for (i = 0; i < 7; ++i) {
                assert_true(fabs(o.v[i] - prev[i]) <= l.a_max[i] * 0.02 * (1.0 + 1e-12));
                if (pass) assert_true(fabs(fabs(prev[i] - o.v[i]) - fmin(prev[i], l.a_max[i] * 0.02)) <= 1e-12);
                prev[i] = o.v[i];
            }
            if (o.flags & HPFC_GUARD_STOPPED) break;
        }
        steps[pass] = k;
    }
    assert_int_equal(steps[0], 15);
    assert_int_equal(steps[1], 8);
}

/* A ramp under way turned into the fast stop: from then on every joint at a_max; a later
 * hpfc_guard_stop does not turn it back. */
static void test_ramp_to_fast(void **st)
{
    hpfc_limits l = lim7();
    hpfc_guard g;
    hpfc_guard_out o;
    double q0[7] = {0}, qdd[7] = {4, 4, 4, 4, 4, 4, 4}, prev[7];
    int k, i;
    (void)st;
    assert_int_equal(hpfc_guard_init(&g, &l, q0), 0);
    for (k = 0; k < 10; ++k) hpfc_guard_step(&g, qdd, 0.02, &o); /* v = 0.8 */
    hpfc_guard_stop(&g);
    for (k = 0; k < 3; ++k) hpfc_guard_step(&g, NULL, 0.02, &o); /* ramp: 0.8 (1 - k/15) */
    assert_false(o.flags & HPFC_GUARD_FAST);
    assert_true(fabs(o.v[0] - 0.8 * (1.0 - 3.0 / 15.0)) <= 1e-12);
    hpfc_guard_stop_fast(&g);
    hpfc_guard_stop(&g);
    hpfc_guard_stop_fast(&g);
    for (i = 0; i < 7; ++i) prev[i] = o.v[i];
    for (k = 1; k <= 10; ++k) {
        hpfc_guard_step(&g, NULL, 0.02, &o);
        assert_true(o.flags & HPFC_GUARD_FAST);
        for (i = 0; i < 7; ++i) {
            assert_true(fabs((prev[i] - o.v[i]) - fmin(prev[i], 0.1)) <= 1e-12);
            prev[i] = o.v[i];
        }
        if (o.flags & HPFC_GUARD_STOPPED) break;
    }
    /* 0.64 rad/s at 0.1 rad/s per period: 7 periods */
    assert_int_equal(k, 7);
}

/* Random commands, limits and periods: the fast stop never changes a command by more
 * than a_max dt, never overshoots zero, stays finite, and ends after exactly
 * ceil(|v| / (a_max dt)) periods; dt 0, negative or NaN holds the command. */
static void test_fast_stop_random(void **st)
{
    hpfc_guard g;
    hpfc_guard_out o;
    rng_state r;
    int trial, i, k;
    (void)st;
    rng_seed(&r, 11);
    for (trial = 0; trial < 2000; ++trial) {
        hpfc_limits l = lim7();
        double dt = 1e-4 + 0.05 * rng_uniform(&r), v0[7], prev[7];
        int need = 0;
        for (i = 0; i < 7; ++i) {
            l.a_max[i] = 0.1 + 50.0 * rng_uniform(&r);
            v0[i] = (2.0 * rng_uniform(&r) - 1.0) * l.v_max[i];
        }
        assert_int_equal(hpfc_guard_init(&g, &l, NULL), 0);
        for (i = 0; i < 7; ++i) {
            int n_i = (int)ceil(fabs(v0[i]) / (l.a_max[i] * dt) - 1e-9);
            g.v[i] = prev[i] = v0[i];
            if (n_i > need) need = n_i;
        }
        hpfc_guard_stop_fast(&g);
        if (trial % 50 == 0) {
            hpfc_guard_step(&g, NULL, NAN, &o);
            hpfc_guard_step(&g, NULL, -1.0, &o);
            hpfc_guard_step(&g, NULL, 0.0, &o);
            for (i = 0; i < 7; ++i) assert_true(o.v[i] == v0[i]);
        }
        for (k = 1; k <= 100000; ++k) {
            hpfc_guard_step(&g, NULL, dt, &o);
            for (i = 0; i < 7; ++i) {
                assert_true(isfinite(o.v[i]) && isfinite(o.q[i]));
                assert_true(fabs(o.v[i] - prev[i]) <= l.a_max[i] * dt * (1.0 + 1e-9));
                assert_true(o.v[i] * v0[i] >= 0.0 && fabs(o.v[i]) <= fabs(prev[i]));
                prev[i] = o.v[i];
            }
            if (o.flags & HPFC_GUARD_STOPPED) break;
        }
        assert_int_equal(k, need > 0 ? need : 1);
    }
}

/* Issue 12: a period of 1e308 s made the position command infinite. A dt that is not a
 * period (negative, not finite, above HPFC_GUARD_DT_MAX) holds the output, is flagged
 * and starts the stop; the next good periods ramp to rest, everything finite. */
static void test_bad_dt(void **st)
{
    static const double bad[] = {1e308, 1e300, 1.0 + 1e-9, -1.0, -1e-300, INFINITY, -INFINITY, NAN};
    hpfc_limits l = lim7();
    hpfc_guard g;
    hpfc_guard_out o, before;
    double q0[7] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7}, qdd[7] = {4, 4, 4, 4, 4, 4, 4};
    size_t b;
    int k, i;
    (void)st;
    for (b = 0; b < sizeof bad / sizeof bad[0]; ++b) {
        assert_int_equal(hpfc_guard_init(&g, &l, q0), 0);
        for (k = 0; k < 10; ++k) hpfc_guard_step(&g, qdd, 0.02, &before); /* v = 0.8 */
        hpfc_guard_step(&g, qdd, bad[b], &o);
        assert_true(o.flags & HPFC_GUARD_BAD_DT);
        assert_true(o.flags & HPFC_GUARD_STOPPING);
        for (i = 0; i < 7; ++i) {
            assert_true(isfinite(o.q[i]) && isfinite(o.v[i]));
            assert_true(o.v[i] == before.v[i] && o.q[i] == before.q[i]); /* held */
        }
        for (k = 0; k < 100 && !(o.flags & HPFC_GUARD_STOPPED); ++k) {
            hpfc_guard_step(&g, qdd, 0.02, &o);
            assert_false(o.flags & HPFC_GUARD_BAD_DT);
            for (i = 0; i < 7; ++i) assert_true(isfinite(o.q[i]) && fabs(o.v[i]) <= 0.8);
        }
        assert_true(o.flags & HPFC_GUARD_STOPPED);
    }
    /* the longest period is still one; no time passing is no fault */
    assert_int_equal(hpfc_guard_init(&g, &l, q0), 0);
    hpfc_guard_step(&g, qdd, HPFC_GUARD_DT_MAX, &o);
    assert_false(o.flags & (HPFC_GUARD_BAD_DT | HPFC_GUARD_STOPPING));
    assert_true(fabs(o.v[0] - 1.0) < 1e-12);               /* v_max of joint 0 */
    hpfc_guard_step(&g, qdd, 0.0, &o);
    assert_int_equal(o.flags, 0u);
}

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
        cmocka_unit_test(test_fast_stop_exact),
        cmocka_unit_test(test_fast_vs_ramp),
        cmocka_unit_test(test_ramp_to_fast),
        cmocka_unit_test(test_fast_stop_random),
        cmocka_unit_test(test_bad_dt),
        cmocka_unit_test(test_null_and_bad_limits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
