/* Payload gravity compensation and identification against a synthetic sensor: a known
 * tool (1 kg, offset centre of mass) and bias seen at random orientations with sensor
 * noise must be identified, and compensated to within the noise at 45 degrees of tilt. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>

#include "hpfc/payload.h"
#include "hpfc/pose.h"
#include "hpfc/robots.h"
#include "rng.h"

static const hpfc_payload truth = {1.0, {0.004, -0.003, 0.045}, {0.8, -1.1, 2.5, 0.02, -0.015, 0.004}};

/* Gravity in the sensor frame when the sensor is rotated by R (sensor axes in base). */
static void gravity_in_sensor(const double R[3][3], double g[3])
{
    int i;
    for (i = 0; i < 3; ++i) g[i] = -9.81 * R[2][i];
}

static void reading(const double g[3], rng_state *r, double sd_f, double sd_t, double raw[6])
{
    double w[6];
    int i;
    hpfc_payload_weight(&truth, g, w);
    for (i = 0; i < 6; ++i)
        raw[i] = truth.bias[i] + w[i] + (i < 3 ? sd_f : sd_t) * rng_normal(r);
}

static void test_identify_and_compensate(void **st)
{
    hpfc_payload_ident id;
    hpfc_payload est;
    rng_state r;
    double cond, worst_f = 0.0, worst_t = 0.0;
    int k, i;
    (void)st;
    rng_seed(&r, 21);
    hpfc_payload_ident_init(&id);
    /* six static poses, each averaged over 100 samples of a 0.03 N / 1.5 N mm sensor */
    for (k = 0; k < 6; ++k) {
        double w[3], R[3][3], g[3], raw[6], avg[6] = {0};
        int s;
        for (i = 0; i < 3; ++i) w[i] = rng_range(&r, -2.0, 2.0);
        hpfc_rot_exp(w, R);
        gravity_in_sensor((const double(*)[3])R, g);
        for (s = 0; s < 100; ++s) {
            reading(g, &r, 0.03, 0.0015, raw);
            for (i = 0; i < 6; ++i) avg[i] += raw[i] / 100.0;
        }
        assert_int_equal(hpfc_payload_ident_add(&id, g, avg), HPFC_OK);
    }
    assert_int_equal(hpfc_payload_ident_solve(&id, &est, &cond), HPFC_OK);
    print_message("identified mass %.4f kg (1), com %.4f %.4f %.4f m, cond %.1f\n", est.mass,
                  est.com[0], est.com[1], est.com[2], cond);
    assert_true(fabs(est.mass - truth.mass) < 0.005);
    for (i = 0; i < 3; ++i) assert_true(fabs(est.com[i] - truth.com[i]) < 0.001);
    for (i = 0; i < 6; ++i) assert_true(fabs(est.bias[i] - truth.bias[i]) < (i < 3 ? 0.02 : 0.001));
    /* compensation at 45 degrees of tilt, many headings: residual within the noise */
    for (k = 0; k < 200; ++k) {
        double ax[3] = {cos(0.0314 * k), sin(0.0314 * k), 0.0}, w[3], R[3][3], g[3], raw[6], out[6];
        for (i = 0; i < 3; ++i) w[i] = 0.7853981633974483 * ax[i];
        hpfc_rot_exp(w, R);
        gravity_in_sensor((const double(*)[3])R, g);
        reading(g, &r, 0.0, 0.0, raw);
        assert_int_equal(hpfc_payload_compensate(&est, g, raw, out), HPFC_OK);
        for (i = 0; i < 3; ++i) worst_f = fmax(worst_f, fabs(out[i]));
        for (i = 3; i < 6; ++i) worst_t = fmax(worst_t, fabs(out[i]));
    }
    print_message("1 kg tool at 45 deg: residual after compensation %.4f N, %.5f N m "
                  "(sensor noise 0.03 N, 0.0015 N m)\n", worst_f, worst_t);
    assert_true(worst_f < 0.03);
    assert_true(worst_t < 0.0015);
}

static void test_ill_posed_and_bad_input(void **st)
{
    hpfc_payload_ident id;
    hpfc_payload est;
    rng_state r;
    double raw[6], g[3] = {0, 0, -9.81};
    int k;
    (void)st;
    rng_seed(&r, 3);
    hpfc_payload_ident_init(&id);
    /* poses that only turn about gravity leave the vertical com component unobservable */
    for (k = 0; k < 5; ++k) {
        reading(g, &r, 0.0, 0.0, raw);
        assert_int_equal(hpfc_payload_ident_add(&id, g, raw), HPFC_OK);
    }
    assert_int_equal(hpfc_payload_ident_solve(&id, &est, NULL), HPFC_E_RANK_LOSS);
    hpfc_payload_ident_init(&id);
    assert_int_equal(hpfc_payload_ident_solve(&id, &est, NULL), HPFC_E_RANK_LOSS);
    raw[2] = NAN;
    assert_int_equal(hpfc_payload_ident_add(&id, g, raw), HPFC_E_NONFINITE);
    assert_int_equal(id.poses, 0);
    assert_int_equal(hpfc_payload_compensate(&truth, g, raw, raw), HPFC_E_NONFINITE);
    assert_int_equal(hpfc_payload_compensate(NULL, g, raw, raw), HPFC_E_NULL);
}

/* Masses and centres of mass no tool has, and results that overflow: refused with a
 * zero output (before: a negative mass added the weight, 1e308 kg gave infinities). */
static void test_implausible_payload(void **st)
{
    hpfc_payload p = truth;
    double raw[6] = {1, 2, 3, 0.1, 0.2, 0.3}, out[6], g[3] = {0, 0, -9.81};
    int i;
    (void)st;
    p.mass = -0.5;
    assert_int_equal(hpfc_payload_compensate(&p, g, raw, out), HPFC_E_RANGE);
    for (i = 0; i < 6; ++i) assert_true(out[i] == 0.0);
    p.mass = 1e308;
    assert_int_equal(hpfc_payload_compensate(&p, g, raw, out), HPFC_E_RANGE);
    p.mass = HPFC_PAYLOAD_MASS_MAX;
    assert_int_equal(hpfc_payload_compensate(&p, g, raw, out), HPFC_OK);
    p = truth;
    p.com[1] = 1e200;
    assert_int_equal(hpfc_payload_compensate(&p, g, raw, out), HPFC_E_RANGE);
    p = truth;
    g[2] = -1e300;
    assert_int_equal(hpfc_payload_compensate(&p, g, raw, out), HPFC_E_RANGE);
    g[2] = -9.81;
    raw[0] = 1e308;
    p.bias[0] = -1e308;
    assert_int_equal(hpfc_payload_compensate(&p, g, raw, raw), HPFC_E_RANGE);
    for (i = 0; i < 6; ++i) assert_true(raw[i] == 0.0); /* aliased output cleared too */
    p = truth;
    p.mass = 0.0; /* no tool is a tool */
    raw[0] = 1.0;
    assert_int_equal(hpfc_payload_compensate(&p, g, raw, out), HPFC_OK);
}

/* compensate_at = gravity from the chain's kinematics + compensate, exactly */
static void test_compensate_at(void **st)
{
    static const double q[7] = {0.003, -0.577, 0.002, 2.044, 0.104, 0.067, 3.382};
    static const double g_base[3] = {0.0, 0.0, -HPFC_GRAVITY};
    hpfc_chain c;
    double g_s[3], raw[6] = {1, 2, 3, 0.1, 0.2, 0.3}, a[6], b[6], badq[7];
    int i;
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&c), HPFC_OK);
    assert_int_equal(hpfc_payload_gravity_in_sensor(&c, q, g_base, g_s), HPFC_OK);
    assert_int_equal(hpfc_payload_compensate(&truth, g_s, raw, a), HPFC_OK);
    assert_int_equal(hpfc_payload_compensate_at(&truth, &c, q, raw, b), HPFC_OK);
    for (i = 0; i < 6; ++i) assert_true(a[i] == b[i]);
    /* at q0 the flange points down: gravity is +z of the sensor */
    assert_true(g_s[2] > 9.8);
    for (i = 0; i < 7; ++i) badq[i] = q[i];
    badq[2] = NAN;
    assert_int_equal(hpfc_payload_compensate_at(&truth, &c, badq, raw, b), HPFC_E_NONFINITE);
    for (i = 0; i < 6; ++i) assert_true(b[i] == 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_identify_and_compensate),
        cmocka_unit_test(test_ill_posed_and_bad_input),
        cmocka_unit_test(test_compensate_at),
        cmocka_unit_test(test_implausible_payload),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
