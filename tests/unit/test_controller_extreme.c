/* hpfc_step at the edges of its input domain: finite but extreme wrenches and
 * references, reflections as reference orientations, and a context (parameters, chain
 * description) overwritten after hpfc_init. Each case is answered with an error and leaves the state bit for bit as it
 * was: a twin controller that never saw the bad period must then agree exactly. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <string.h>

#include "hpfc/hpfc.h"

/* A controller on the Sawyer with Table 2, in contact at the paper's home, and the
 * period that the twin tests repeat. */
typedef struct {
    hpfc_chain chain;
    hpfc_params p;
    hpfc_input in;
} rig;

static void rig_init(rig *r)
{
    assert_int_equal(hpfc_robot_sawyer(&r->chain), HPFC_OK);
    hpfc_params_default(&r->p);
    memset(&r->in, 0, sizeof r->in);
    memcpy(r->in.q, r->p.q0, sizeof r->in.q);
    assert_int_equal(hpfc_kin_fk(&r->chain, r->in.q, &r->in.ref.pose), HPFC_OK);
    r->in.dt = r->p.Ts;
    r->in.wrench[0] = 4.0;
    r->in.wrench[1] = -3.0;
    r->in.wrench[2] = 14.0;
    r->in.wrench[3] = 0.002;
}

/* The k-th valid period: a wrench and a reference that move a little each time. */
static void valid_period(const rig *r, int k, hpfc_input *in)
{
    *in = r->in;
    in->wrench[2] += 0.3 * sin(0.7 * k);
    in->wrench[0] += 0.5 * cos(0.3 * k);
    in->ref.pose.p[0] += 1e-4 * k;
    in->qd[1] = 0.01 * sin(0.2 * k);
}

static void ctrl_init(const rig *r, hpfc_ctrl *c)
{
    assert_int_equal(hpfc_init(c, &r->chain, &r->p, NULL), HPFC_OK);
}

/* a and b have seen the same valid periods: their next periods must agree exactly. */
static void assert_twins(const rig *r, hpfc_ctrl *a, hpfc_ctrl *b, int k0, int count)
{
    hpfc_input in;
    hpfc_output oa, ob;
    int k, i;
    for (k = k0; k < k0 + count; ++k) {
        valid_period(r, k, &in);
        assert_int_equal(hpfc_step(a, &in, &oa), HPFC_OK);
        assert_int_equal(hpfc_step(b, &in, &ob), HPFC_OK);
        for (i = 0; i < HPFC_MAX_DOF; ++i) assert_true(oa.qdd_c[i] == ob.qdd_c[i]);
        for (i = 0; i < 6; ++i) assert_true(oa.wrench_f[i] == ob.wrench_f[i]);
    }
    assert_memory_equal(&a->state, &b->state, sizeof a->state);
}

/* Runs `count` valid periods on both, then gives bad to a alone, expecting want, and
 * checks a's state untouched and a and b twins afterwards. */
static void check_rejected_untouched(const hpfc_input *bad, hpfc_status want)
{
    static hpfc_ctrl a, b;
    static hpfc_state before;
    rig r;
    hpfc_input in;
    hpfc_output o;
    int k, i;
    rig_init(&r);
    ctrl_init(&r, &a);
    ctrl_init(&r, &b);
    for (k = 0; k < 5; ++k) {
        valid_period(&r, k, &in);
        assert_int_equal(hpfc_step(&a, &in, &o), HPFC_OK);
        assert_int_equal(hpfc_step(&b, &in, &o), HPFC_OK);
    }
    before = a.state;
    assert_int_equal(hpfc_step(&a, bad, &o), want);
    assert_int_equal(o.status, want);
    for (i = 0; i < HPFC_MAX_DOF; ++i) assert_true(o.qdd_c[i] == 0.0);
    assert_memory_equal(&a.state, &before, sizeof before);
    assert_twins(&r, &a, &b, 5, 10);
}

/* A lateral force at the top of the double range is a force, not an infinity: the
 * inequality acts (its row was a zero row when Fx^2 overflowed). */
static void test_huge_lateral_force_keeps_inequality(void **st)
{
    static hpfc_ctrl c;
    rig r;
    hpfc_output o;
    int j;
    (void)st;
    rig_init(&r);
    ctrl_init(&r, &c);
    r.in.wrench[0] = 1e308;
    r.in.wrench[1] = 0.0;
    assert_int_equal(hpfc_step(&c, &r.in, &o), HPFC_OK);
    assert_int_equal(o.in_active, 1);
    assert_int_equal(o.rows1, 4);
    assert_true(o.s_in == 1.0);
    assert_true(isfinite(o.sigma_in) && o.sigma_in > 1e307);
    assert_int_equal(o.rank1, 4); /* the row was there and of full rank */
    for (j = 0; j < 7; ++j) assert_true(isfinite(o.qdd_c[j]));
}

/* A first extreme sample is filtered into state; the next one would make the filter
 * and its rate overflow. */
static void test_extreme_wrench_leaves_state(void **st)
{
    rig r;
    hpfc_input bad;
    (void)st;
    rig_init(&r);
    valid_period(&r, 5, &bad);
    bad.wrench[0] = 1e308;
    check_rejected_untouched(&bad, HPFC_E_RANGE);
    valid_period(&r, 5, &bad);
    bad.wrench[2] = -DBL_MAX;
    check_rejected_untouched(&bad, HPFC_E_RANGE);
    /* a torque whose N mm constraint (x1000) overflows */
    valid_period(&r, 5, &bad);
    bad.wrench[4] = 1e306;
    check_rejected_untouched(&bad, HPFC_E_RANGE);
}

/* Before: the 1e308 reference was remembered and the two following valid periods
 * failed on its backward differences. */
static void test_extreme_reference_leaves_state(void **st)
{
    rig r;
    hpfc_input bad;
    (void)st;
    rig_init(&r);
    valid_period(&r, 5, &bad);
    bad.ref.pose.p[1] = 1e308;
    check_rejected_untouched(&bad, HPFC_E_RANGE);
    valid_period(&r, 5, &bad);
    bad.ref.flags = HPFC_REF_HAS_TWIST | HPFC_REF_HAS_ACCEL;
    bad.ref.accel[0] = 1e308;
    bad.ref.twist[0] = -1e308;
    check_rejected_untouched(&bad, HPFC_E_RANGE);
}

/* The orientation error saturates along its direction, whatever its size. */
static void test_far_reference_saturates_along_direction(void **st)
{
    static hpfc_ctrl c;
    rig r;
    hpfc_output o;
    (void)st;
    rig_init(&r);
    ctrl_init(&r, &c);
    r.in.ref.pose.p[0] = 1e200; /* far, but its difference from the last one is zero */
    assert_int_equal(hpfc_step(&c, &r.in, &o), HPFC_OK);
    assert_true(fabs(o.err[0] - r.p.e_pos_max) < 1e-15);
    assert_true(o.err[1] == 0.0 && o.err[2] == 0.0);
    r.in.ref.pose.p[0] = -1e308;
    r.in.ref.pose.p[1] = -1e308;
    ctrl_init(&r, &c);
    assert_int_equal(hpfc_step(&c, &r.in, &o), HPFC_OK);
    assert_true(fabs(o.err[0] + r.p.e_pos_max / sqrt(2.0)) < 1e-15);
    assert_true(fabs(o.err[1] + r.p.e_pos_max / sqrt(2.0)) < 1e-15);
}

/* det R = -1: orthonormal, but a mirror image, not an orientation. */
static void test_reflection_refused(void **st)
{
    rig r;
    hpfc_input bad;
    int j;
    (void)st;
    rig_init(&r);
    valid_period(&r, 5, &bad);
    for (j = 0; j < 3; ++j) bad.ref.pose.R[j][2] = -bad.ref.pose.R[j][2];
    check_rejected_untouched(&bad, HPFC_E_RANGE);
    valid_period(&r, 5, &bad);
    for (j = 0; j < 3; ++j) bad.ref.pose.R[0][j] *= 1.01; /* not orthonormal */
    check_rejected_untouched(&bad, HPFC_E_RANGE);
}

/* What a caller wrote into the struct after hpfc_init is checked where it is cheap. */
static void test_overwritten_context(void **st)
{
    static hpfc_ctrl c;
    static hpfc_state before;
    rig r;
    hpfc_output o;
    hpfc_input in;
    (void)st;
    rig_init(&r);
    valid_period(&r, 0, &in);

    ctrl_init(&r, &c);
    c.chain.n = 8; /* one past the arrays */
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_E_CHAIN);
    c.chain.n = 0;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_E_CHAIN);
    c.chain.n = -3;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_E_CHAIN);

    ctrl_init(&r, &c);
    c.params.Ts = NAN;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_E_PARAM);
    c.params.Ts = -0.02;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_E_PARAM);
    ctrl_init(&r, &c);
    c.params.dt_max_ratio = NAN;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_E_PARAM);
    ctrl_init(&r, &c);
    c.params.dt_min_ratio = NAN;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_E_PARAM);

    /* NaN limits and margins: every comparison fails, so the input is out of range */
    ctrl_init(&r, &c);
    c.chain.joint[2].lower = NAN;
    before = c.state;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_E_RANGE);
    assert_memory_equal(&c.state, &before, sizeof before);
    ctrl_init(&r, &c);
    c.chain.joint[4].vel_max = NAN;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_E_RANGE);
    ctrl_init(&r, &c);
    c.params.q_margin = NAN;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_E_RANGE);
    ctrl_init(&r, &c);
    c.params.qd_ratio = NAN;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_E_RANGE);
    /* finite dt far outside its bounds on either side */
    ctrl_init(&r, &c);
    in.dt = 1e-300;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_E_RANGE);
    in.dt = 1e300;
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_E_RANGE);
}

/* A chain description edited after hpfc_init: hpfc_step refuses it (its transforms were
 * derived from the old one) with a zero command and the state untouched, in the middle
 * of a run as on the first period, until hpfc_chain_init takes the new description. */
static void expect_stale(hpfc_ctrl *c, const hpfc_input *in)
{
    static hpfc_state before;
    hpfc_output o;
    int i;
    before = c->state;
    assert_false(hpfc_chain_is_current(&c->chain));
    assert_int_equal(hpfc_step(c, in, &o), HPFC_E_CHAIN);
    assert_int_equal(o.status, HPFC_E_CHAIN);
    for (i = 0; i < HPFC_MAX_DOF; ++i) assert_true(o.qdd_c[i] == 0.0);
    assert_memory_equal(&c->state, &before, sizeof before);
}

static void test_edited_chain_refused(void **st)
{
    static hpfc_ctrl c;
    rig r;
    hpfc_output o;
    hpfc_input in;
    int k;
    (void)st;
    rig_init(&r);
    for (k = 0; k < 6; ++k) {
        ctrl_init(&r, &c);
        valid_period(&r, 0, &in);
        assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
        switch (k) {
        case 0: c.chain.joint[3].xyz[0] += 1e-3; break;     /* a joint origin */
        case 1: c.chain.joint[5].rpy[1] = 0.2; break;
        case 2: c.chain.tcp.p[2] += 0.05; break;            /* the tool */
        case 3: c.chain.sensor.p[2] = 0.0; break;
        case 4: c.chain.base.p[0] = 0.3; break;             /* the base */
        default: c.chain.joint[2] = r.chain.joint[4]; break; /* a whole joint copied */
        }
        valid_period(&r, 1, &in);
        expect_stale(&c, &in);
        expect_stale(&c, &in);
        /* the new description taken: the step runs again */
        assert_int_equal(hpfc_chain_init(&c.chain), HPFC_OK);
        assert_true(hpfc_chain_is_current(&c.chain));
        assert_int_not_equal(hpfc_step(&c, &in, &o), HPFC_E_CHAIN);
    }
    /* edited before the first period */
    ctrl_init(&r, &c);
    c.chain.flange.p[2] += 0.01;
    valid_period(&r, 0, &in);
    expect_stale(&c, &in);
    assert_int_equal(c.state.started, 0);
    /* the limits are read as they are, every period: no fingerprint needed */
    ctrl_init(&r, &c);
    c.chain.joint[1].upper += 0.01;
    assert_true(hpfc_chain_is_current(&c.chain));
    assert_int_equal(hpfc_step(&c, &in, &o), HPFC_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_huge_lateral_force_keeps_inequality),
        cmocka_unit_test(test_extreme_wrench_leaves_state),
        cmocka_unit_test(test_extreme_reference_leaves_state),
        cmocka_unit_test(test_far_reference_saturates_along_direction),
        cmocka_unit_test(test_reflection_refused),
        cmocka_unit_test(test_overwritten_context),
        cmocka_unit_test(test_edited_chain_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
