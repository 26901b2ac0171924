/* The contact supervisor's policy (hpfc/supervisor.h) on synthetic periods, against the
 * timeline its parameters imply at the defaults (Ts 20 ms, a 50-period window, hold 10
 * periods, stop 25, recover 500): a 10 Hz phi_z tone of 40 N (index 2.0 N) lowers
 * u_plus to 0.03 and, exactly 50 + 10 - 1 periods later, to the floor 0.015, and stops
 * with HPFC_E_OSCILLATION exactly 50 + 25 - 1 periods after that; calm raises it by
 * 1 / sqrt(0.5) after 50 + 500 - 1 periods, and the next raise needs twice the calm;
 * a 400 N tone (index 20 N) stops at any gain; nothing is judged out of contact. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "hpfc/hpfc.h"

static hpfc_ctrl ctrl;
static hpfc_sup sup;

static void start(double stop_index)
{
    hpfc_chain ch;
    hpfc_params p;
    assert_int_equal(hpfc_robot_sawyer(&ch), HPFC_OK);
    hpfc_params_default(&p);
    p.sup_enable = 1.0;
    p.sup_stop_index = stop_index;
    assert_int_equal(hpfc_init(&ctrl, &ch, &p, NULL), HPFC_OK);
    assert_int_equal(hpfc_sup_init(&sup, &ctrl), HPFC_OK);
}

/* One period with phi_z = x in the given mode. */
static hpfc_status period(double x, hpfc_mode mode)
{
    hpfc_output o;
    memset(&o, 0, sizeof o);
    o.mode = mode;
    o.phi_eq[0] = x;
    return hpfc_sup_step(&sup, &ctrl, &o);
}

static double tone(double amp, long k) { return amp * sin(6.283185307179586 * 10.0 * 0.02 * (double)k); }

/* Periods of the tone until an event (or a status other than OK); returns the count. */
static long run_until_event(double amp, long *k, long max, hpfc_status *st)
{
    long i;
    for (i = 1; i <= max; ++i) {
        *st = period(tone(amp, (*k)++), HPFC_MODE_CONTACT);
        if (*st != HPFC_OK || sup.events) return i;
    }
    return -1;
}

static void test_lower_lower_stop(void **st)
{
    hpfc_status s = HPFC_OK;
    long k = 0, n;
    (void)st;
    start(0.0);
    /* the first lowering: the index passes 1 N while the tone fills the window, then
     * 10 periods of hold; before 50 + 10 periods in any case */
    n = run_until_event(40.0, &k, 200, &s);
    assert_int_equal(s, HPFC_OK);
    assert_true(n >= 10 && n <= 60);
    assert_int_equal(sup.events, HPFC_SUP_EV_LOWER);
    assert_true(fabs(ctrl.params.u_plus - 0.03) < 1e-15);
    /* blank for the window (50 periods), then the hold */
    n = run_until_event(40.0, &k, 200, &s);
    assert_int_equal(s, HPFC_OK);
    assert_int_equal(n, 50 + 10 - 1);
    assert_int_equal(sup.events, HPFC_SUP_EV_LOWER);
    assert_true(fabs(ctrl.params.u_plus - 0.015) < 1e-15);
    assert_true(fabs(sup.scale - 0.25) < 1e-15);
    /* at the floor: blank, then sup_t_stop */
    n = run_until_event(40.0, &k, 200, &s);
    assert_int_equal(s, HPFC_E_OSCILLATION);
    assert_int_equal(n, 50 + 25 - 1);
    assert_int_equal(sup.events, HPFC_SUP_EV_STOP);
    assert_int_equal(sup.lowered, 2);
    assert_true(fabs(ctrl.params.u_plus - 0.015) < 1e-15); /* left at the floor */
    assert_true(fabs(sup.index - 2.0) < 1e-9);
}

static void test_recover_and_back_off(void **st)
{
    hpfc_status s = HPFC_OK;
    long k = 0, n, i;
    (void)st;
    start(0.0);
    assert_true(run_until_event(40.0, &k, 200, &s) > 0);
    assert_true(run_until_event(40.0, &k, 200, &s) > 0);
    assert_true(fabs(sup.scale - 0.25) < 1e-15);
    /* calm: a constant; the index is 0 once the tone has left the window */
    for (n = 1; n <= 2000; ++n) {
        assert_int_equal(period(15.0, HPFC_MODE_CONTACT), HPFC_OK);
        if (sup.events) break;
    }
    /* blank 50, then 500 periods below sup_calm (the tone leaves the window meanwhile) */
    assert_int_equal(n, 50 + 500 - 1);
    assert_int_equal(sup.events, HPFC_SUP_EV_RAISE);
    assert_true(fabs(ctrl.params.u_plus - 0.015 / sqrt(0.5)) < 1e-15);
    /* oscillating again: lowered back to the floor, and recovery now takes 20 s */
    assert_true(run_until_event(40.0, &k, 200, &s) > 0);
    assert_int_equal(sup.events, HPFC_SUP_EV_LOWER);
    assert_true(fabs(sup.scale - 0.25) < 1e-15);
    assert_true(sup.recover_mult == 2.0);
    for (i = 1; i <= 3000; ++i) {
        assert_int_equal(period(15.0, HPFC_MODE_CONTACT), HPFC_OK);
        if (sup.events) break;
    }
    assert_int_equal(i, 50 + 1000 - 1);
    assert_int_equal(sup.events, HPFC_SUP_EV_RAISE);
    assert_int_equal(sup.raised, 2);
    assert_true(sup.min_scale == 0.25);
}

static void test_severe_stops_at_any_gain(void **st)
{
    hpfc_status s = HPFC_OK;
    long k = 0, n = 0, lowers = 0;
    (void)st;
    start(10.0);
    while (n < 200) {
        ++n;
        s = period(tone(400.0, k++), HPFC_MODE_CONTACT);
        if (sup.events & HPFC_SUP_EV_LOWER) lowers++;
        if (s != HPFC_OK) break;
    }
    assert_int_equal(s, HPFC_E_OSCILLATION);
    assert_int_equal(sup.events, HPFC_SUP_EV_STOP);
    /* the first lowering's blank does not delay it: long before the floor */
    assert_true(n <= 60);
    assert_true(lowers <= 1);
    assert_true(sup.scale > 0.25);
}

static void test_not_judged_out_of_contact(void **st)
{
    long k;
    (void)st;
    start(10.0);
    for (k = 0; k < 1000; ++k) {
        assert_int_equal(period(tone(400.0, k), HPFC_MODE_APPROACH), HPFC_OK);
        assert_int_equal(sup.judged, 0);
        assert_int_equal(sup.events, 0);
    }
    assert_true(sup.index > 10.0);
    assert_true(ctrl.params.u_plus == 0.06);
}

static void test_errors(void **st)
{
    hpfc_chain ch;
    hpfc_params p;
    hpfc_output o;
    const char *bad = NULL;
    (void)st;
    assert_int_equal(hpfc_sup_init(NULL, &ctrl), HPFC_E_NULL);
    memset(&ctrl, 0, sizeof ctrl);
    assert_int_equal(hpfc_sup_init(&sup, &ctrl), HPFC_E_NOT_INIT);
    assert_int_equal(hpfc_robot_sawyer(&ch), HPFC_OK);
    hpfc_params_default(&p);
    assert_true(p.sup_enable == 0.0); /* off unless asked for: today's behaviour */
    assert_int_equal(hpfc_init(&ctrl, &ch, &p, NULL), HPFC_OK);
    assert_int_equal(hpfc_sup_init(&sup, &ctrl), HPFC_E_PARAM);
    memset(&o, 0, sizeof o);
    assert_int_equal(hpfc_sup_step(&sup, &ctrl, &o), HPFC_E_NOT_INIT);
    start(10.0);
    o.mode = HPFC_MODE_CONTACT;
    o.phi_eq[0] = NAN;
    assert_int_equal(hpfc_sup_step(&sup, &ctrl, &o), HPFC_E_NONFINITE);
    assert_int_equal(hpfc_sup_step(&sup, &ctrl, NULL), HPFC_E_NULL);
    /* the bounds, each refused by name */
    hpfc_params_default(&p);
    p.sup_factor = 1.0;
    assert_int_equal(hpfc_params_validate(&p, 7, &bad), HPFC_E_PARAM);
    assert_string_equal(bad, "sup_factor");
    hpfc_params_default(&p);
    p.sup_scale_min = 0.0;
    assert_int_equal(hpfc_params_validate(&p, 7, &bad), HPFC_E_PARAM);
    assert_string_equal(bad, "sup_scale_min");
    hpfc_params_default(&p);
    p.sup_calm = p.sup_threshold;
    assert_int_equal(hpfc_params_validate(&p, 7, &bad), HPFC_E_PARAM);
    assert_string_equal(bad, "sup_calm");
    hpfc_params_default(&p);
    p.sup_stop_index = p.sup_threshold;
    assert_int_equal(hpfc_params_validate(&p, 7, &bad), HPFC_E_PARAM);
    assert_string_equal(bad, "sup_stop_index");
    hpfc_params_default(&p);
    p.sup_enable = 0.5;
    assert_int_equal(hpfc_params_validate(&p, 7, &bad), HPFC_E_PARAM);
    assert_string_equal(bad, "sup_enable");
    /* at Ts = 0.2 s nothing of 5-25 Hz is sampled: refused on, harmless off */
    hpfc_params_default(&p);
    p.Ts = 0.2;
    assert_int_equal(hpfc_params_validate(&p, 7, &bad), HPFC_OK);
    p.sup_enable = 1.0;
    assert_int_equal(hpfc_params_validate(&p, 7, &bad), HPFC_E_PARAM);
    assert_string_equal(bad, "sup_t_window");
    /* the window is capped at HPFC_CHATTER_W_MAX periods, rounded */
    assert_int_equal(hpfc_sup_window(1.0, 0.02), 50);
    assert_int_equal(hpfc_sup_window(1.0, 0.001), HPFC_CHATTER_W_MAX);
    assert_int_equal(hpfc_sup_window(0.0, 0.02), 0);
    assert_int_equal(hpfc_sup_window(NAN, 0.02), 0);
    assert_string_equal(hpfc_status_str(HPFC_E_OSCILLATION),
                        "contact oscillation the supervisor cannot settle by lowering the switching gain: stop operation");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lower_lower_stop),
        cmocka_unit_test(test_recover_and_back_off),
        cmocka_unit_test(test_severe_stops_at_any_gain),
        cmocka_unit_test(test_not_judged_out_of_contact),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
