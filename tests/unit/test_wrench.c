/* Sensor-to-TCP wrench mapping against a physical oracle: a known load applied at a
 * known point of the tool, seen by a sensor mounted with a random rotation and offset,
 * must come back as the same load in the TCP convention. Also bias, sign, NaN, filter. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>

#include "hpfc/robots.h"
#include "hpfc/wrench.h"

static unsigned long long seed = 42u;
static double urand(void)
{
    unsigned long long z = (seed += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return (double)(z >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}

static void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* Random mount; the sensor sees the reaction of a tool-on-environment load (f, t) given
 * in the TCP frame about the TCP. */
static void make_case(hpfc_sensor_mount *m, double f_tcp[3], double t_tcp[3], double raw[6])
{
    double w[3], R_st[3][3], f_s[3], t_s[3], rxf[3];
    int i, j;
    for (i = 0; i < 3; ++i) w[i] = 2.0 * urand();
    hpfc_rot_exp(w, R_st);                 /* TCP axes in sensor coordinates */
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j) m->R_ts[i][j] = R_st[j][i];
    for (i = 0; i < 3; ++i) {
        m->r_s[i] = 0.05 * urand();
        f_tcp[i] = 30.0 * urand();
        t_tcp[i] = 2.0 * urand();
    }
    for (i = 0; i < 6; ++i) m->bias[i] = 0.0;
    m->sign = -1.0;
    /* Load on the environment in sensor coordinates, moment about the sensor origin:
     * T_s = T_tcp + r x F. The sensor reads the reaction: minus that. */
    for (i = 0; i < 3; ++i) {
        f_s[i] = R_st[i][0] * f_tcp[0] + R_st[i][1] * f_tcp[1] + R_st[i][2] * f_tcp[2];
        t_s[i] = R_st[i][0] * t_tcp[0] + R_st[i][1] * t_tcp[1] + R_st[i][2] * t_tcp[2];
    }
    cross(m->r_s, f_s, rxf);
    for (i = 0; i < 3; ++i) {
        raw[i] = -f_s[i];
        raw[3 + i] = -(t_s[i] + rxf[i]);
    }
}

static void test_random_mounts(void **st)
{
    double worst = 0.0;
    int c, i;
    (void)st;
    for (c = 0; c < 1000; ++c) {
        hpfc_sensor_mount m;
        double f[3], t[3], raw[6], out[6];
        make_case(&m, f, t, raw);
        /* bias: added to the raw reading, must be removed first */
        for (i = 0; i < 6; ++i) {
            m.bias[i] = urand();
            raw[i] += m.bias[i];
        }
        assert_int_equal(hpfc_wrench_to_tcp(&m, raw, out), HPFC_OK);
        for (i = 0; i < 3; ++i) {
            worst = fmax(worst, fabs(out[i] - f[i]));
            worst = fmax(worst, fabs(out[3 + i] - t[i]));
        }
    }
    print_message("worst wrench mapping error over 1000 random mounts: %.3g\n", worst);
    assert_true(worst < 1e-12);
}

static void test_pressing_gives_positive_fz(void **st)
{
    /* Sensor z along the tool axis, TCP 31.6 mm out: the surface pushes the tool back
     * towards the flange, the sensor reads Fz < 0, the controller must see Fz > 0 and
     * no torque from the offset. */
    hpfc_chain c;
    hpfc_sensor_mount m;
    double raw[6] = {0, 0, -15.0, 0, 0, 0}, out[6];
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&c), HPFC_OK);
    assert_int_equal(hpfc_sensor_mount_from_chain(&c, &m), HPFC_OK);
    assert_int_equal(hpfc_wrench_to_tcp(&m, raw, out), HPFC_OK);
    assert_true(fabs(out[2] - 15.0) < 1e-12);
    assert_true(fabs(out[3]) < 1e-12 && fabs(out[4]) < 1e-12);
    /* A lateral push of the tool face in +x (tool on environment): the sensor reads -x
     * and a moment about y from the lever arm; the TCP sees a pure force. */
    {
        double lever = c.tcp.p[2];
        double raw2[6] = {-5.0, 0, 0, 0, -(lever * 5.0), 0};
        assert_int_equal(hpfc_wrench_to_tcp(&m, raw2, out), HPFC_OK);
        assert_true(fabs(out[0] - 5.0) < 1e-12);
        assert_true(fabs(out[4]) < 1e-12);
    }
}

static void test_bad_input(void **st)
{
    hpfc_sensor_mount m;
    double f[3], t[3], raw[6], out[6];
    int i;
    (void)st;
    make_case(&m, f, t, raw);
    raw[4] = NAN;
    assert_int_equal(hpfc_wrench_to_tcp(&m, raw, out), HPFC_E_NONFINITE);
    for (i = 0; i < 6; ++i) assert_true(out[i] == 0.0);
    raw[4] = 0.0;
    m.bias[0] = INFINITY;
    assert_int_equal(hpfc_wrench_to_tcp(&m, raw, out), HPFC_E_NONFINITE);
    m.bias[0] = 0.0;
    m.sign = 0.5;
    assert_int_equal(hpfc_wrench_to_tcp(&m, raw, out), HPFC_E_RANGE);
    assert_int_equal(hpfc_wrench_to_tcp(NULL, raw, out), HPFC_E_NULL);
    {
        hpfc_chain c;
        c.ready = 0;
        assert_int_equal(hpfc_sensor_mount_from_chain(&c, &m), HPFC_E_NOT_INIT);
    }
}

/* Finite inputs whose wrench overflows, and mounts whose rotation is not one: refused
 * with a zero output (before: HPFC_OK and an infinite or mirrored wrench). */
static void test_overflow_and_improper_mount(void **st)
{
    hpfc_sensor_mount m;
    double f[3], t[3], raw[6], out[6];
    int i;
    (void)st;
    make_case(&m, f, t, raw);
    raw[0] = 1e308;
    m.bias[0] = -1e308;
    assert_int_equal(hpfc_wrench_to_tcp(&m, raw, out), HPFC_E_RANGE);
    for (i = 0; i < 6; ++i) assert_true(out[i] == 0.0);
    make_case(&m, f, t, raw);
    m.r_s[2] = 1e10; /* the lever overflows the moment */
    raw[1] = 1e299;
    assert_int_equal(hpfc_wrench_to_tcp(&m, raw, out), HPFC_E_RANGE);
    for (i = 0; i < 6; ++i) assert_true(out[i] == 0.0);
    /* a reflection: orthonormal, det -1 */
    make_case(&m, f, t, raw);
    for (i = 0; i < 3; ++i) m.R_ts[i][1] = -m.R_ts[i][1];
    assert_int_equal(hpfc_wrench_to_tcp(&m, raw, out), HPFC_E_RANGE);
    for (i = 0; i < 6; ++i) assert_true(out[i] == 0.0);
    /* a scaled rotation */
    make_case(&m, f, t, raw);
    for (i = 0; i < 3; ++i) m.R_ts[0][i] *= 2.0;
    assert_int_equal(hpfc_wrench_to_tcp(&m, raw, out), HPFC_E_RANGE);
    /* round-off in a rotation read from a file is fine */
    make_case(&m, f, t, raw);
    m.R_ts[0][0] += 1e-9;
    assert_int_equal(hpfc_wrench_to_tcp(&m, raw, out), HPFC_OK);
}

static void test_lowpass(void **st)
{
    double y[6] = {0}, x[6] = {1, 1, 1, 1, 1, 1};
    const double fc = 73.0, dt = 0.001;
    const double a = 1.0 - exp(-2.0 * 3.14159265358979323846 * fc * dt);
    int k;
    (void)st;
    hpfc_lowpass6(y, x, fc, dt);
    assert_true(fabs(y[0] - a) < 1e-15);
    for (k = 1; k < 10; ++k) hpfc_lowpass6(y, x, fc, dt);
    /* Exact discretisation: after k steps of a held unit input, 1 - (1-a)^k. */
    assert_true(fabs(y[5] - (1.0 - pow(1.0 - a, 10.0))) < 1e-14);
    hpfc_lowpass6(y, x, 0.0, dt); /* disabled: passes through */
    assert_true(y[2] == 1.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_random_mounts),
        cmocka_unit_test(test_pressing_gives_positive_fz),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_overflow_and_improper_mount),
        cmocka_unit_test(test_lowpass),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
