/* The drive-lag fit of host/drive_lag.c against logs made by integrating a first-order
 * lag behind a transport delay in continuous time (explicit Euler, 2000 substeps a
 * period, not the fit's discrete model): the lag, the delay and the net delay come back,
 * noise moves them little, and a log that cannot decide is refused.
 * Bounds: tau within 0.2 % (the Euler's O(h) error is 0.05 %), the delay exact. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>

#include "drive_lag.h"
#include "prng.h"

#define ROWS 600
#define NJ 3

static double t[ROWS], qd[ROWS * NJ], cmd[ROWS * NJ];

/* Commands that step every few periods, as a controller's do; the drive follows
 * cmd[k - m] from period k on, with time constant tau. */
static void make_log(double Ts, double tau, int m, double noise, unsigned long long seed)
{
    unsigned long long s = seed;
    double v[NJ] = {0.0, 0.0, 0.0};
    const int sub = 2000;
    int k, j, i;
    for (k = 0; k < ROWS; ++k) {
        t[k] = k * Ts;
        for (j = 0; j < NJ; ++j) {
            cmd[k * NJ + j] = (k % 7 == 0 || k < 1) ? 0.2 * (hpfc_prng_uniform(&s) - 0.5)
                                                    : cmd[(k - 1) * NJ + j] + 0.01 * (j + 1);
            qd[k * NJ + j] = v[j] + noise * hpfc_prng_normal(&s);
        }
        for (j = 0; j < NJ; ++j) {
            const double c = k >= m ? cmd[(k - m) * NJ + j] : 0.0;
            for (i = 0; i < sub; ++i) v[j] += (Ts / sub) * (c - v[j]) / tau;
        }
    }
}

static void test_paper_period(void **st)
{
    drive_lag_fit f;
    (void)st;
    make_log(0.02, 0.010, 0, 0.0, 1);
    assert_int_equal(drive_lag_fit_log(t, qd, cmd, ROWS, NJ, &f), 0);
    assert_true(fabs(f.Ts - 0.02) < 1e-15);
    assert_int_equal(f.delay_periods, 0);
    assert_true(fabs(f.tau / 0.010 - 1.0) < 2e-3);
    /* the guard's end-of-period command leads by Ts/2 = the 10 ms lag */
    assert_true(fabs(f.net_delay) < 2e-3 * 0.010);
    assert_true(f.samples == (ROWS - 1) * NJ);
}

static void test_delayed_sluggish_drive(void **st)
{
    drive_lag_fit f;
    (void)st;
    make_log(0.004, 0.030, 2, 0.0, 2);
    assert_int_equal(drive_lag_fit_log(t, qd, cmd, ROWS, NJ, &f), 0);
    assert_int_equal(f.delay_periods, 2);
    assert_true(fabs(f.tau / 0.030 - 1.0) < 2e-3);
    assert_true(fabs(f.net_delay - (0.008 + 0.030 - 0.002)) < 1e-4);
}

static void test_noise(void **st)
{
    /* measurement noise of 1e-4 rad/s against commands changing by ~0.05 rad/s */
    drive_lag_fit f;
    (void)st;
    make_log(0.02, 0.015, 1, 1e-4, 3);
    assert_int_equal(drive_lag_fit_log(t, qd, cmd, ROWS, NJ, &f), 0);
    assert_int_equal(f.delay_periods, 1);
    assert_true(fabs(f.tau / 0.015 - 1.0) < 0.05);
    assert_true(f.rms_resid > 0.5e-4 && f.rms_resid < 3e-4);
}

static void test_refusals(void **st)
{
    drive_lag_fit f;
    int k;
    (void)st;
    make_log(0.02, 0.010, 0, 0.0, 4);
    assert_int_equal(drive_lag_fit_log(t, qd, cmd, 19, NJ, &f), -1); /* too short */
    assert_int_equal(drive_lag_fit_log(t, qd, cmd, ROWS, 0, &f), -1);
    for (k = 0; k < ROWS * NJ; ++k) cmd[k] = 0.1; /* never changes: nothing to fit */
    assert_int_equal(drive_lag_fit_log(t, qd, cmd, ROWS, NJ, &f), -1);
    make_log(0.02, 0.010, 0, 0.0, 4);
    for (k = 0; k < ROWS; ++k) t[k] = 1.0; /* a log whose clock stands still */
    assert_int_equal(drive_lag_fit_log(t, qd, cmd, ROWS, NJ, &f), -1);
    make_log(0.02, 0.010, 0, 0.0, 4);
    qd[100] = NAN; /* a NaN in the log fits nothing rather than a NaN lag */
    assert_int_equal(drive_lag_fit_log(t, qd, cmd, ROWS, NJ, &f), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_paper_period),
        cmocka_unit_test(test_delayed_sluggish_drive),
        cmocka_unit_test(test_noise),
        cmocka_unit_test(test_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
