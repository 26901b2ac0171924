/* The sensor model: conversions at its rate with hold between, quantisation to its
 * resolution, saturation at its range, the exact first-order filter, the noise level. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "sensor_model.h"

static void test_rate_quant_sat_filter(void **st)
{
    sim_sensor_cfg c;
    sim_sensor s;
    double w[6] = {1.0, -2.0, 2000.0, 0.001, 0, 0}, out[6];
    int k;
    (void)st;
    sim_sensor_default(&c);
    memset(c.noise, 0, sizeof c.noise);
    c.wc_hz = 0.0;
    c.rate_hz = 500.0;               /* every other 1 ms step */
    sim_sensor_init(&s, &c, 1);
    sim_sensor_sample(&s, w, 0.001, out);
    assert_true(fabs(out[0] - 24.0 / 24.0) < 1e-12);          /* 1 N on the 1/24 N grid */
    assert_true(out[2] == 1000.0);                            /* Fz saturates at 1000 N */
    assert_true(fabs(out[3] - 1.0 / 1320.0) < 1e-12);         /* 1 N mm -> one count */
    assert_int_equal(s.saturated, 1);
    w[0] = 5.0;
    sim_sensor_sample(&s, w, 0.001, out);                     /* not due: held */
    assert_true(fabs(out[0] - 1.0) < 1e-12);
    sim_sensor_sample(&s, w, 0.001, out);                     /* due */
    assert_true(fabs(out[0] - 5.0) < 1e-12);
    /* filter: a step through 73 Hz at 1 kHz reaches 1 - (1-a)^k */
    c.rate_hz = 1000.0;
    c.wc_hz = 73.0;
    memset(c.resolution, 0, sizeof c.resolution);
    sim_sensor_init(&s, &c, 1);
    w[0] = 0.0;
    sim_sensor_sample(&s, w, 0.001, out);
    w[0] = 1.0;
    for (k = 0; k < 5; ++k) sim_sensor_sample(&s, w, 0.001, out);
    {
        double a = 1.0 - exp(-2.0 * 3.141592653589793 * 73.0 * 0.001);
        assert_true(fabs(out[0] - (1.0 - pow(1.0 - a, 5.0))) < 1e-12);
    }
}

static void test_noise_level(void **st)
{
    sim_sensor_cfg c;
    sim_sensor s;
    double w[6] = {0}, out[6], sum = 0.0, sum2 = 0.0;
    int k, n = 200000;
    (void)st;
    sim_sensor_default(&c);
    c.wc_hz = 0.0;
    memset(c.resolution, 0, sizeof c.resolution);
    sim_sensor_init(&s, &c, 5);
    for (k = 0; k < n; ++k) {
        sim_sensor_sample(&s, w, 0.001, out);
        sum += out[1];
        sum2 += out[1] * out[1];
    }
    {
        double mean = sum / n, sd = sqrt(sum2 / n - mean * mean);
        print_message("noise: mean %.2e N, std %.4f N (configured 0.03)\n", mean, sd);
        assert_true(fabs(mean) < 5e-4);
        assert_true(fabs(sd - 0.03) < 0.0005);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rate_quant_sat_filter),
        cmocka_unit_test(test_noise_level),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
