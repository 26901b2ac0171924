/* The contact mode machine (contact.h) on its own and inside hpfc_step: thresholds with
 * their hysteresis and dwell, bounded approach travel, retract distance from lift-off,
 * which requests apply when, bounded targets out of contact, the super-twisting
 * integrals frozen outside contact and restarted at each touch, the touch phase of the
 * second-order variants (tanh until the force is within K_ss of its reference), and an
 * approach turning the tool to the reference's orientation (approach_align). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "hpfc/hpfc.h"
#include "contact_machine.h" /* private: src/contact_machine.h */

/* The TCP pose the inputs point at. */
static hpfc_pose tcp;

static void cin(hpfc_contact_in *in, double Fz, double z, int first)
{
    memset(in, 0, sizeof *in);
    memset(&tcp, 0, sizeof tcp);
    in->Fz = Fz;
    in->tcp = &tcp;
    tcp.p[2] = z;
    /* tool z pointing down (-z of the base), as in every scenario */
    tcp.R[0][0] = 1.0;
    tcp.R[1][1] = -1.0;
    tcp.R[2][2] = -1.0;
    in->dt = 0.02;
    in->first = first;
}

static void test_first_period_and_touch(void **st)
{
    hpfc_params p;
    hpfc_contact_state s;
    hpfc_contact_in in;
    unsigned ev;
    (void)st;
    hpfc_params_default(&p);
    memset(&s, 0, sizeof s);
    cin(&in, 0.0, 0.0, 1);
    ev = hpfc_contact_update(&s, &p, &in);
    assert_int_equal(s.mode, HPFC_MODE_APPROACH);
    assert_int_equal(ev, 0);
    cin(&in, p.F_contact_on - 1e-9, -0.01, 0);
    assert_int_equal(hpfc_contact_update(&s, &p, &in), 0);
    cin(&in, p.F_contact_on, -0.011, 0);
    assert_int_equal(hpfc_contact_update(&s, &p, &in), HPFC_EV_CONTACT);
    assert_int_equal(s.mode, HPFC_MODE_CONTACT);
    /* already pressing on the first period: the paper's start */
    memset(&s, 0, sizeof s);
    cin(&in, 15.0, 0.0, 1);
    assert_int_equal(hpfc_contact_update(&s, &p, &in), 0);
    assert_int_equal(s.mode, HPFC_MODE_CONTACT);
}

static void test_loss_needs_dwell(void **st)
{
    hpfc_params p;
    hpfc_contact_state s;
    hpfc_contact_in in;
    int k, lost_at = -1;
    (void)st;
    hpfc_params_default(&p);
    memset(&s, 0, sizeof s);
    cin(&in, 15.0, 0.0, 1);
    (void)hpfc_contact_update(&s, &p, &in);
    /* a short dip below the threshold, shorter than the dwell, is not a loss */
    for (k = 0; k < 4; ++k) {
        cin(&in, 0.5, 0.0, 0);
        assert_int_equal(hpfc_contact_update(&s, &p, &in), 0);
    }
    cin(&in, 2.0, 0.0, 0); /* between off and on: in contact, dwell restarts */
    assert_int_equal(hpfc_contact_update(&s, &p, &in), 0);
    assert_true(s.t_low == 0.0);
    for (k = 0; k < 20; ++k) {
        cin(&in, 0.0, 0.0, 0);
        if (hpfc_contact_update(&s, &p, &in) & HPFC_EV_LOST) {
            lost_at = k;
            break;
        }
    }
    /* t_contact_loss = 0.1 s = 5 periods of 20 ms */
    assert_int_equal(lost_at, 4);
    assert_int_equal(s.mode, HPFC_MODE_APPROACH);
}

static void test_approach_travel_bounded(void **st)
{
    hpfc_params p;
    hpfc_contact_state s;
    hpfc_contact_in in;
    double z = 0.0;
    int k, ev_at = -1;
    (void)st;
    hpfc_params_default(&p);
    memset(&s, 0, sizeof s);
    cin(&in, 0.0, 0.0, 1);
    (void)hpfc_contact_update(&s, &p, &in);
    /* tool z is -z of the base: approaching lowers z */
    for (k = 0; k < 2000; ++k) {
        z -= 0.0002;
        cin(&in, 0.0, z, 0);
        if (hpfc_contact_update(&s, &p, &in) & HPFC_EV_NO_SURFACE) {
            ev_at = k;
            break;
        }
    }
    assert_true(ev_at >= 0);
    assert_true(fabs(-z - p.approach_max) <= 0.0002 + 1e-12);
    assert_int_equal(s.mode, HPFC_MODE_RETRACT);
    /* retract: counted from lift-off (immediately here, the force is zero) */
    cin(&in, 0.0, z, 0);
    assert_int_equal(hpfc_contact_update(&s, &p, &in), 0);
    assert_int_equal(s.released, 1);
    cin(&in, 0.0, z + p.retract_dist - 1e-6, 0);
    assert_int_equal(hpfc_contact_update(&s, &p, &in), 0);
    cin(&in, 0.0, z + p.retract_dist + 1e-6, 0);
    assert_int_equal(hpfc_contact_update(&s, &p, &in), HPFC_EV_RETRACTED);
    assert_int_equal(s.mode, HPFC_MODE_FREE);
}

static void test_requests(void **st)
{
    hpfc_params p;
    hpfc_contact_state s;
    hpfc_contact_in in;
    (void)st;
    hpfc_params_default(&p);
    memset(&s, 0, sizeof s);
    /* before the first period: hold wins over the automatic approach */
    assert_int_equal(hpfc_contact_request(&s, HPFC_REQ_HOLD, 0), HPFC_OK);
    cin(&in, 0.0, 0.0, 1);
    assert_int_equal(hpfc_contact_update(&s, &p, &in), HPFC_EV_REQUEST);
    assert_int_equal(s.mode, HPFC_MODE_FREE);
    /* what does not apply is refused and leaves nothing pending */
    assert_int_equal(hpfc_contact_request(&s, HPFC_REQ_HOLD, 1), HPFC_E_RANGE);
    assert_int_equal(hpfc_contact_request(&s, HPFC_REQ_RETRACT, 1), HPFC_E_RANGE);
    assert_int_equal(hpfc_contact_request(&s, (hpfc_mode_req)9, 1), HPFC_E_RANGE);
    assert_int_equal(hpfc_contact_request(NULL, HPFC_REQ_HOLD, 1), HPFC_E_NULL);
    assert_int_equal(s.pending, HPFC_REQ_NONE);
    assert_int_equal(hpfc_contact_request(&s, HPFC_REQ_APPROACH, 1), HPFC_OK);
    cin(&in, 0.0, 0.0, 0);
    assert_int_equal(hpfc_contact_update(&s, &p, &in), HPFC_EV_REQUEST);
    assert_int_equal(s.mode, HPFC_MODE_APPROACH);
    cin(&in, 10.0, -0.01, 0);
    assert_int_equal(hpfc_contact_update(&s, &p, &in), HPFC_EV_CONTACT);
    assert_int_equal(hpfc_contact_request(&s, HPFC_REQ_APPROACH, 1), HPFC_E_RANGE);
    assert_int_equal(hpfc_contact_request(&s, HPFC_REQ_HOLD, 1), HPFC_E_RANGE);
    assert_int_equal(hpfc_contact_request(&s, HPFC_REQ_RETRACT, 1), HPFC_OK);
    cin(&in, 10.0, -0.01, 0);
    assert_int_equal(hpfc_contact_update(&s, &p, &in), HPFC_EV_REQUEST);
    assert_int_equal(s.mode, HPFC_MODE_RETRACT);
    assert_int_equal(s.released, 0); /* still pressing: lift-off not yet */
    assert_string_equal(hpfc_mode_name(HPFC_MODE_RETRACT), "retract");
    assert_string_equal(hpfc_mode_name((hpfc_mode)7), "unknown");
}

/* Out of contact the targets never exceed the authority level 1 has in contact. */
static void test_targets_bounded(void **st)
{
    hpfc_params p;
    hpfc_contact_state s;
    hpfc_contact_in in;
    double acc[3], w[2], a_rot;
    int m, k;
    (void)st;
    hpfc_params_default(&p);
    a_rot = p.u_plus * p.W_eq[1] / (p.Ks_eq[1] * p.K_eq[1]);
    for (m = 0; m < 4; ++m) {
        if (m == HPFC_MODE_CONTACT) continue;
        memset(&s, 0, sizeof s);
        cin(&in, 0.0, 0.0, 1);
        (void)hpfc_contact_update(&s, &p, &in);
        s.mode = (hpfc_mode)m;
        for (k = 0; k < 200; ++k) {
            double th = 0.05 * k;
            /* orientation off by up to 10 rad-ish rotations, fast rates */
            tcp.R[0][0] = cos(th); tcp.R[0][1] = sin(th); tcp.R[0][2] = 0.0;
            tcp.R[1][0] = sin(th); tcp.R[1][1] = -cos(th); tcp.R[1][2] = 0.0;
            tcp.R[2][0] = 0.0; tcp.R[2][1] = 0.0; tcp.R[2][2] = -1.0;
            tcp.p[2] = 0.01 * sin(th);
            w[0] = 3.0 * cos(th);
            w[1] = -3.0 * sin(th);
            hpfc_contact_targets(&s, &p, &in, 0.5 * sin(th), w, acc);
            assert_true(fabs(acc[0]) <= p.a_approach + 1e-15);
            assert_true(fabs(acc[1]) <= a_rot + 1e-15);
            assert_true(fabs(acc[2]) <= a_rot + 1e-15);
        }
    }
    /* approaching at the set speed asks for nothing more */
    memset(&s, 0, sizeof s);
    cin(&in, 0.0, 0.0, 1);
    (void)hpfc_contact_update(&s, &p, &in);
    w[0] = w[1] = 0.0;
    hpfc_contact_targets(&s, &p, &in, p.v_approach, w, acc);
    assert_true(fabs(acc[0]) < 1e-15 && fabs(acc[1]) < 1e-15 && fabs(acc[2]) < 1e-15);
}

/* An approach with approach_align turns the tool towards the reference's orientation
 * (a curved part's normal) at the PD law's rate, bounded as before; without it, out of
 * APPROACH, or with no reference it holds the latched orientation. The tool is turned
 * by th about its own x from the reference: the error R_ref R' is -th about tool x. */
static void test_approach_align(void **st)
{
    hpfc_params p;
    hpfc_contact_state s;
    hpfc_contact_in in;
    hpfc_pose ref;
    double acc[3], w[2] = {0.0, 0.0}, a_rot, th, c, sn;
    int k;
    (void)st;
    hpfc_params_default(&p);
    assert_true(p.approach_align == 0.0);
    p.approach_align = 1.0;
    a_rot = p.u_plus * p.W_eq[1] / (p.Ks_eq[1] * p.K_eq[1]);
    for (k = -4; k <= 4; ++k) {
        th = 0.05 * k;
        c = cos(th);
        sn = sin(th);
        memset(&s, 0, sizeof s);
        cin(&in, 0.0, 0.0, 1);
        ref = tcp;                      /* tool down */
        /* tcp.R = ref.R Rx(th) */
        tcp.R[0][1] = 0.0; tcp.R[0][2] = 0.0;
        tcp.R[1][1] = -c; tcp.R[1][2] = sn;
        tcp.R[2][1] = -sn; tcp.R[2][2] = -c;
        (void)hpfc_contact_update(&s, &p, &in);
        assert_int_equal(s.mode, HPFC_MODE_APPROACH);
        in.ref = &ref;
        hpfc_contact_targets(&s, &p, &in, p.v_approach, w, acc);
        {
            double want = -p.K_Tp * th;
            if (want > a_rot) want = a_rot;
            if (want < -a_rot) want = -a_rot;
            assert_true(fabs(acc[1] - want) < 1e-12);
            assert_true(fabs(acc[2]) < 1e-12);
        }
        /* the orientation it began with, held: no turn */
        p.approach_align = 0.0;
        hpfc_contact_targets(&s, &p, &in, p.v_approach, w, acc);
        assert_true(fabs(acc[1]) < 1e-12 && fabs(acc[2]) < 1e-12);
        p.approach_align = 1.0;
        in.ref = NULL;
        hpfc_contact_targets(&s, &p, &in, p.v_approach, w, acc);
        assert_true(fabs(acc[1]) < 1e-12 && fabs(acc[2]) < 1e-12);
        in.ref = &ref;
        s.mode = HPFC_MODE_FREE;
        hpfc_contact_targets(&s, &p, &in, 0.0, w, acc);
        assert_true(fabs(acc[1]) < 1e-12 && fabs(acc[2]) < 1e-12);
    }
    /* only 0 and 1 are settings */
    p.approach_align = 0.5;
    assert_int_equal(hpfc_params_validate(&p, 7, NULL), HPFC_E_PARAM);
}

/* In hpfc_step: approach at v_approach from rest, touch, the integrals frozen while
 * approaching and restarted at the touch. */
static void test_step_modes_and_integrals(void **st)
{
    hpfc_chain ch;
    hpfc_params p;
    static hpfc_ctrl c;
    hpfc_input in;
    hpfc_output o;
    int k, i;
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&ch), HPFC_OK);
    hpfc_params_default(&p);
    p.eq_mode = HPFC_EQ_SUPER_TWISTING;
    assert_int_equal(hpfc_init(&c, &ch, &p, NULL), HPFC_OK);
    memset(&in, 0, sizeof in);
    memcpy(in.q, p.q0, sizeof in.q); /* the paper's q0, Table 2 */
    assert_int_equal(hpfc_kin_fk(&ch, in.q, &in.ref.pose), HPFC_OK);
    in.dt = p.Ts;
    for (k = 0; k < 10; ++k) {
        assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
        assert_int_equal(o.mode, HPFC_MODE_APPROACH);
        for (i = 0; i < 3; ++i) assert_true(c.state.st_int[i] == 0.0);
        assert_true(o.s_eq[0] == 0.0);
    }
    /* the first period asks for tool-z acceleration towards the part, bounded */
    in.wrench[2] = 10.0;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
    assert_int_equal(o.mode, HPFC_MODE_CONTACT);
    assert_true((o.events & HPFC_EV_CONTACT) != 0);
    /* integrated once from zero: |int| = dt */
    for (i = 0; i < 3; ++i) assert_true(fabs(c.state.st_int[i]) <= p.Ts + 1e-15);
    assert_int_equal(hpfc_mode_request(&c, HPFC_REQ_RETRACT), HPFC_OK);
    assert_int_equal(hpfc_mode_request(NULL, HPFC_REQ_RETRACT), HPFC_E_NULL);
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
    assert_int_equal(o.mode, HPFC_MODE_RETRACT);
}

/* Touches with each second-order variant: from the touch until Fz is within K_ss[z] of
 * Fz_ref every row's s is tanh(phi / K_ss), the integrals stay at zero; from then on the
 * variant's own law (here twisting: sign(dsigma) + K_t sign(sigma)) and super-twisting's
 * integral runs. A first-order variant never has the phase. */
static void test_touch_phase(void **st)
{
    static const hpfc_eq_mode modes[4] = {HPFC_EQ_TWISTING, HPFC_EQ_SUPER_TWISTING,
                                          HPFC_EQ_QUASI_CONTINUOUS, HPFC_EQ_SIGN};
    hpfc_chain ch;
    hpfc_params p;
    static hpfc_ctrl c;
    hpfc_input in;
    hpfc_output o;
    int m, k, i;
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&ch), HPFC_OK);
    for (m = 0; m < 4; ++m) {
        const int second = modes[m] != HPFC_EQ_SIGN;
        hpfc_params_default(&p);
        p.eq_mode = modes[m];
        p.wc_hz = 0.0; /* the force as given: the thresholds are exact */
        assert_int_equal(hpfc_init(&c, &ch, &p, NULL), HPFC_OK);
        memset(&in, 0, sizeof in);
        memcpy(in.q, p.q0, sizeof in.q);
        assert_int_equal(hpfc_kin_fk(&ch, in.q, &in.ref.pose), HPFC_OK);
        in.dt = p.Ts;
        for (k = 0; k < 3; ++k) assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
        assert_int_equal(o.mode, HPFC_MODE_APPROACH);
        /* the touch, then the force rising through 8 N and 13.9 N, a small tilt torque */
        for (k = 0; k < 3; ++k) {
            static const double Fz[3] = {4.0, 8.0, 13.9};
            in.wrench[2] = Fz[k];
            in.wrench[3] = 0.002 * (k + 1);
            assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
            assert_int_equal(o.mode, HPFC_MODE_CONTACT);
            assert_int_equal(c.state.contact.touch, second);
            for (i = 0; i < 3 && second; ++i) {
                assert_true(o.s_eq[i] == tanh(o.phi_eq[i] / p.K_ss[i]));
                assert_true(c.state.st_int[i] == 0.0);
            }
        }
        assert_true(o.phi_eq[0] != 0.0 && o.phi_eq[1] != 0.0);
        /* within K_ss[z] (1 N) of 15 N: the variant's own law from this period on */
        in.wrench[2] = 14.0;
        assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
        assert_int_equal(c.state.contact.touch, 0);
        if (modes[m] == HPFC_EQ_TWISTING)
            for (i = 0; i < 3; ++i)
                assert_true(o.s_eq[i] == (o.dsigma_eq[i] > 0.0 ? 1.0 : o.dsigma_eq[i] < 0.0 ? -1.0 : 0.0) +
                                             p.K_t * (o.sigma_eq[i] > 0.0 ? 1.0 : o.sigma_eq[i] < 0.0 ? -1.0 : 0.0));
        if (modes[m] == HPFC_EQ_SUPER_TWISTING)
            for (i = 0; i < 3; ++i)
                assert_true(fabs(c.state.st_int[i]) == (o.phi_eq[i] != 0.0 ? p.Ts : 0.0));
        /* and it stays off when the force dips again */
        in.wrench[2] = 9.0;
        assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
        assert_int_equal(c.state.contact.touch, 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_first_period_and_touch),
        cmocka_unit_test(test_loss_needs_dwell),
        cmocka_unit_test(test_approach_travel_bounded),
        cmocka_unit_test(test_requests),
        cmocka_unit_test(test_targets_bounded),
        cmocka_unit_test(test_approach_align),
        cmocka_unit_test(test_step_modes_and_integrals),
        cmocka_unit_test(test_touch_phase),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
