/* The real-time loop's cycle against the in-process CVODE plant on a virtual clock:
 * a nominal E1 run, sensor loss/duplication/reordering that it rides through, and each
 * watchdog cause ending in a controlled stop: ramp to zero within the stop time (the
 * fast stop at a_max for a force beyond its limit or a sensor fault), every command
 * finite and within the limits. Every run uses the product defaults
 * (hpfc_rt_cfg_default: the frozen-sensor watchdog on), so the nominal runs also show
 * that a noisy simulated sensor never trips it. Deterministic: no sleeping, no wall
 * clock. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "port_fault.h"
#include "port_sim.h"
#include "reference.h"
#include "rtloop.h"

static uint64_t vclock, vextra;
static uint64_t vnow(void) { return vclock + vextra; }

static sim_scenario sc;
static sim_port sp;
static hpfc_port sim_p, fault_p;
static hpfc_fault_port fp;
static hpfc_ctrl ctrl;
static hpfc_rt_loop L;
static hpfc_pose tcp0;

static void ref_fn(void *user, double t, hpfc_ref *ref)
{
    (void)user;
    sim_reference(&sc, &tcp0, t, ref);
}

typedef struct {
    hpfc_rt_reason reason;
    double max_fxy_true, max_dfz_after, t_stop_begin, t_end, max_cmd;
    int overlimit, nonfinite;
} run_out;

#define PERIOD_NS 20000000u
#define STOP_TIME 0.3

static const hpfc_payload *run_payload; /* the loop's tool model for the next run */
static const char *run_tool_mass;       /* "plant.tool_mass=..." for the next run */
static const char *run_scenario = "sim/scenarios/e1_circle_obstacle.ini";
static void (*run_cfg_edit)(hpfc_rt_cfg *cfg); /* changes the next run's configuration */
static uint64_t run_stall_at;  /* ns after the start: the next deadline comes 2 s late */

static void run(const hpfc_fault_cfg *fc, double duration, uint64_t overrun_from_ns, run_out *o)
{
    char err[300];
    hpfc_chain chain;
    hpfc_sensor_mount mount;
    hpfc_limits lim;
    hpfc_rt_cfg cfg;
    uint64_t k;
    int i;
    memset(o, 0, sizeof *o);
    assert_int_equal(sim_scenario_default(&sc, err, sizeof err), 0);
    if (sim_scenario_load(&sc, run_scenario, err, sizeof err)) fail_msg("%s", err);
    sc.plant = SIM_PLANT_CVODE;
    if (run_tool_mass && sim_scenario_set(&sc, run_tool_mass, err, sizeof err)) fail_msg("%s", err);
    vclock = 1000000000u;
    vextra = 0;
    assert_int_equal(sim_port_open(&sim_p, &sp, &sc, vnow), HPFC_PORT_OK);
    assert_int_equal(hpfc_port_fault_open(&fault_p, &fp, &sim_p, fc), HPFC_PORT_OK);
    assert_int_equal(hpfc_robot_sawyer(&chain), HPFC_OK);
    assert_int_equal(hpfc_kin_fk(&chain, sc.q0, &tcp0), HPFC_OK);
    assert_int_equal(hpfc_init(&ctrl, &chain, &sc.params, NULL), HPFC_OK);
    assert_int_equal(hpfc_sensor_mount_from_chain(&chain, &mount), HPFC_OK);
    lim.n = chain.n;
    for (i = 0; i < chain.n; ++i) {
        lim.v_max[i] = chain.joint[i].vel_max;
        lim.a_max[i] = 10.0;
    }
    lim.stop_time_s = STOP_TIME;
    hpfc_rt_cfg_default(&cfg, PERIOD_NS);
    cfg.duration_ns = (uint64_t)(duration * 1e9);
    cfg.Fz_stop = 100.0;
    cfg.Fxy_stop = 50.0;
    cfg.bias_time_s = 0.1;
    cfg.payload = run_payload;
    if (run_cfg_edit) run_cfg_edit(&cfg);
    if (hpfc_rt_init(&L, &cfg, &fault_p, &ctrl, &mount, &lim, ref_fn, NULL, err, sizeof err))
        fail_msg("%s", err);
    for (k = 0; k < 100000; ++k) {
        hpfc_rt_reason r;
        uint64_t deadline;
        if (run_stall_at && vclock - 1000000000u == run_stall_at) vclock += 2000000000u;
        deadline = vclock;
        double t = (double)(vclock - 1000000000u) * 1e-9;
        vextra = (overrun_from_ns && vclock - 1000000000u >= overrun_from_ns) ? 2 * PERIOD_NS : 0;
        r = hpfc_rt_cycle(&L, deadline, vclock);
        for (i = 0; i < chain.n; ++i) {
            double v = sp.qd_cmd[i];
            if (!isfinite(v)) o->nonfinite++;
            if (fabs(v) > lim.v_max[i] + 1e-12) o->overlimit++;
            if (fabs(v) > o->max_cmd) o->max_cmd = fabs(v);
        }
        {
            double fx = sp.ps.contact_F[0] + sp.ps.obstacle_F[0], fy = sp.ps.contact_F[1] + sp.ps.obstacle_F[1];
            o->max_fxy_true = fmax(o->max_fxy_true, hypot(fx, fy));
            if (t > 1.5 && !L.stopping) o->max_dfz_after = fmax(o->max_dfz_after, fabs(-sp.ps.contact_F[2] - 15.0));
        }
        if (r != HPFC_RT_RUNNING) {
            o->reason = r;
            break;
        }
        vclock += PERIOD_NS;
    }
    o->t_stop_begin = L.stats.t_stop_begin;
    o->t_end = L.stats.t_end;
    /* after the end the arm is commanded to rest */
    for (i = 0; i < chain.n; ++i) assert_true(sp.qd_cmd[i] == 0.0);
    sim_p.ops->close(&sim_p);
    print_message("reason '%s' at %.2f s (%s done %.2f s), max true Fxy %.2f N, max|dFz| %.2f N, "
                  "max |cmd| %.3f rad/s, invalid %llu, clamps %llu, overrange %llu; injected drop %llu dup %llu old %llu\n",
                  hpfc_rt_reason_str(o->reason), o->t_stop_begin, L.stats.fast_stop ? "fast stop" : "ramp",
                  o->t_end, o->max_fxy_true,
                  o->max_dfz_after, o->max_cmd, (unsigned long long)L.stats.invalid_samples,
                  (unsigned long long)L.stats.guard_clamps,
                  (unsigned long long)L.stats.sensor_overrange_cycles, (unsigned long long)fp.counts.dropped,
                  (unsigned long long)fp.counts.duplicated, (unsigned long long)fp.counts.reordered);
    assert_int_equal(o->nonfinite, 0);
    assert_int_equal(o->overlimit, 0);
    assert_int_equal((int)L.stats.nonfinite_cmds, 0);
    /* the simulated sensor's noise never looks frozen to the default watchdog */
    assert_int_equal((int)L.stats.sensor_frozen_cycles, 0);
    /* the ramp: from the stop to zero within the stop time plus one period */
    assert_true(o->t_end - o->t_stop_begin <= STOP_TIME + 0.021);
}

static void test_nominal(void **st)
{
    hpfc_fault_cfg fc;
    run_out o;
    (void)st;
    memset(&fc, 0, sizeof fc);
    run(&fc, 10.0, 0, &o);
    assert_int_equal((int)o.reason, (int)HPFC_RT_DONE);
    assert_true(o.t_stop_begin >= 10.0 - 1e-9);
    assert_true(o.max_fxy_true <= 22.0);
    assert_true(o.max_dfz_after <= 2.0);
}

static void test_rides_through_loss(void **st)
{
    hpfc_fault_cfg fc;
    run_out o;
    (void)st;
    memset(&fc, 0, sizeof fc);
    fc.seed = 7;
    fc.sensor_drop_p = 0.05;
    fc.sensor_dup_p = 0.05;
    fc.sensor_old_p = 0.05;
    fc.joint_drop_p = 0.05;
    fc.nan_at = 2000000000u;          /* one NaN sample: dropped as invalid */
    run(&fc, 10.0, 0, &o);
    assert_int_equal((int)o.reason, (int)HPFC_RT_DONE);
    assert_true(fp.counts.dropped > 10 && fp.counts.duplicated > 10 && fp.counts.reordered > 10);
    assert_int_equal((int)L.stats.invalid_samples, 1);
    assert_true(o.max_fxy_true <= 22.0);
    assert_true(o.max_dfz_after <= 2.5);
}

static void test_sensor_dropout_stops(void **st)
{
    hpfc_fault_cfg fc;
    run_out o;
    (void)st;
    memset(&fc, 0, sizeof fc);
    fc.dropout_t0 = 3000000000u;
    fc.dropout_t1 = 3200000000u;      /* 200 ms, twice the allowed age */
    run(&fc, 10.0, 0, &o);
    assert_int_equal((int)o.reason, (int)HPFC_RT_SENSOR_STALE);
    /* the last sample before the dropout is at most one period old at 3.0 s */
    assert_true(o.t_stop_begin > 3.08 && o.t_stop_begin < 3.14);
}

static void test_short_dropout_rides(void **st)
{
    hpfc_fault_cfg fc;
    run_out o;
    (void)st;
    memset(&fc, 0, sizeof fc);
    fc.dropout_t0 = 3000000000u;
    fc.dropout_t1 = 3060000000u;      /* 60 ms: within the 100 ms age limit */
    run(&fc, 6.0, 0, &o);
    assert_int_equal((int)o.reason, (int)HPFC_RT_DONE);
}

static void test_stale_and_joints(void **st)
{
    hpfc_fault_cfg fc;
    run_out o;
    (void)st;
    memset(&fc, 0, sizeof fc);
    fc.stale_t0 = 2000000000u;        /* the interface repeats its last, old sample */
    fc.stale_t1 = 9000000000u;
    run(&fc, 10.0, 0, &o);
    assert_int_equal((int)o.reason, (int)HPFC_RT_SENSOR_STALE);
    memset(&fc, 0, sizeof fc);
    fc.joint_dropout_t0 = 2000000000u; /* the robot side went silent: as a killed plant */
    fc.joint_dropout_t1 = 9000000000u;
    run(&fc, 10.0, 0, &o);
    assert_int_equal((int)o.reason, (int)HPFC_RT_JOINTS_STALE);
}

static void test_device_faults(void **st)
{
    hpfc_fault_cfg fc;
    run_out o;
    (void)st;
    memset(&fc, 0, sizeof fc);
    fc.joint_fault_at = 2000000000u;
    run(&fc, 10.0, 0, &o);
    assert_int_equal((int)o.reason, (int)HPFC_RT_DRIVE_FAULT);
    assert_true(fabs(o.t_stop_begin - 2.0) < 0.021);
    memset(&fc, 0, sizeof fc);
    fc.joint_disable_at = 2500000000u;  /* a drive leaves operation enabled */
    run(&fc, 10.0, 0, &o);
    assert_int_equal((int)o.reason, (int)HPFC_RT_DRIVE_FAULT);
    memset(&fc, 0, sizeof fc);
    fc.sensor_unhealthy_at_set = 1;
    fc.sensor_unhealthy_at = 1500000000u;
    run(&fc, 10.0, 0, &o);
    assert_int_equal((int)o.reason, (int)HPFC_RT_SENSOR_FAULT);
}

/* A 1 kg tool on E3's moving, tilting target through the loop with the payload model:
 * the true normal force stays in E3's band (3 N). (The effect of leaving the model out
 * is pinned on the controller's measured force in test_sim_closed_loop's heavy_tool.) */
static void test_heavy_tool_payload(void **st)
{
    static const hpfc_payload tool = {1.0, {0.0, 0.0, 0.005}, {0, 0, 0, 0, 0, 0}};
    hpfc_fault_cfg fc;
    run_out with;
    (void)st;
    memset(&fc, 0, sizeof fc);
    run_tool_mass = "plant.tool_mass=1.0";
    run_scenario = "sim/scenarios/e3_fast_target.ini";
    run_payload = &tool;
    run(&fc, 16.0, 0, &with);
    run_payload = NULL;
    run_tool_mass = NULL;
    run_scenario = "sim/scenarios/e1_circle_obstacle.ini";
    print_message("1 kg tool through the loop: max|dFz| %.2f N with the payload model\n",
                  with.max_dfz_after);
    assert_int_equal((int)with.reason, (int)HPFC_RT_DONE);
    assert_true(with.max_dfz_after <= 3.0);
}

/* The product defaults, what they leave to the task, and init's checks of the range. */
static void test_cfg_default(void **st)
{
    hpfc_rt_cfg c;
    hpfc_chain chain;
    hpfc_sensor_mount mount;
    hpfc_limits lim;
    char err[200];
    int i;
    (void)st;
    hpfc_rt_cfg_default(&c, PERIOD_NS);
    assert_true(c.period_ns == PERIOD_NS && c.duration_ns == 0u);
    assert_true(c.max_sensor_age_ns == 100000000u && c.max_joint_age_ns == 100000000u);
    assert_true(c.joint_wait_ns == PERIOD_NS / 4u && c.max_overrun_streak == 5);
    assert_true(c.max_frozen_ns == 100000000u); /* the frozen watchdog is on */
    assert_true(c.sat_frac == 0.98 && c.cpu == -1 && c.cmd_kind == HPFC_CMD_VELOCITY);
    assert_true(c.Fz_stop == 0.0 && c.Fxy_stop == 0.0 && c.bias_time_s == 0.0 && !c.payload);
    for (i = 0; i < 6; ++i) assert_true(c.sensor_range[i] == 0.0);
    /* which reasons take the fast stop */
    assert_true(hpfc_rt_reason_fast_stop(HPFC_RT_FORCE_LIMIT));
    assert_true(hpfc_rt_reason_fast_stop(HPFC_RT_SENSOR_FAULT));
    for (i = 0; i <= 9; ++i)
        if (i != HPFC_RT_SENSOR_FAULT) assert_false(hpfc_rt_reason_fast_stop((hpfc_rt_reason)i));
    /* a range needs a sat_frac in (0, 1]; ranges finite and >= 0 */
    assert_int_equal(hpfc_robot_sawyer(&chain), HPFC_OK);
    assert_int_equal(sim_scenario_default(&sc, err, sizeof err), 0);
    assert_int_equal(hpfc_init(&ctrl, &chain, &sc.params, NULL), HPFC_OK);
    assert_int_equal(hpfc_sensor_mount_from_chain(&chain, &mount), HPFC_OK);
    lim.n = chain.n;
    for (i = 0; i < chain.n; ++i) {
        lim.v_max[i] = 1.0;
        lim.a_max[i] = 10.0;
    }
    lim.stop_time_s = STOP_TIME;
    vclock = 1000000000u;
    assert_int_equal(sim_port_open(&sim_p, &sp, &sc, vnow), HPFC_PORT_OK);
    c.sensor_range[2] = 100.0;
    assert_int_equal(hpfc_rt_init(&L, &c, &sim_p, &ctrl, &mount, &lim, ref_fn, NULL, err, sizeof err), 0);
    c.sat_frac = 0.0;
    assert_int_equal(hpfc_rt_init(&L, &c, &sim_p, &ctrl, &mount, &lim, ref_fn, NULL, err, sizeof err), -1);
    c.sat_frac = 1.5;
    assert_int_equal(hpfc_rt_init(&L, &c, &sim_p, &ctrl, &mount, &lim, ref_fn, NULL, err, sizeof err), -1);
    c.sat_frac = 0.98;
    c.sensor_range[3] = -1.0;
    assert_int_equal(hpfc_rt_init(&L, &c, &sim_p, &ctrl, &mount, &lim, ref_fn, NULL, err, sizeof err), -1);
    c.sensor_range[3] = NAN;
    assert_int_equal(hpfc_rt_init(&L, &c, &sim_p, &ctrl, &mount, &lim, ref_fn, NULL, err, sizeof err), -1);
    for (i = 0; i < 6; ++i) c.sensor_range[i] = 0.0;
    c.sat_frac = 0.0; /* no range: sat_frac unused */
    assert_int_equal(hpfc_rt_init(&L, &c, &sim_p, &ctrl, &mount, &lim, ref_fn, NULL, err, sizeof err), 0);
    sim_p.ops->close(&sim_p);
}

/* The range check: Fz's range set to 12 N, the 15 N task reads beyond 0.98 x 12 =
 * 11.76 N while the force builds up: a sensor fault, the fast stop, rest within
 * v/a_max (whole periods) of it. */
static void range_fz_12(hpfc_rt_cfg *cfg) { cfg->sensor_range[2] = 12.0; }
static void test_range_check(void **st)
{
    hpfc_fault_cfg fc;
    run_out o;
    (void)st;
    memset(&fc, 0, sizeof fc);
    run_cfg_edit = range_fz_12;
    run(&fc, 6.0, 0, &o);
    run_cfg_edit = NULL;
    assert_int_equal((int)o.reason, (int)HPFC_RT_SENSOR_FAULT);
    assert_true(L.stats.sensor_overrange_cycles >= 1);
    assert_true(L.stats.fast_stop);
    assert_true(o.t_stop_begin < 1.0);
    /* |v| <= 0.2 rad/s = a_max x one period here: at rest in the stop's own period */
    assert_true(o.t_end - o.t_stop_begin <= 0.02 + 1e-9);
}

/* A force beyond the limit during a ramp (here the duration's ramp at 3 s, and a -150 N
 * bias jump on the sensor's z 40 ms into it) turns the ramp into the fast stop; the
 * stop's reason stays the first one. */
static void test_ramp_turns_fast(void **st)
{
    hpfc_fault_cfg fc;
    run_out o, ref;
    (void)st;
    memset(&fc, 0, sizeof fc);
    run(&fc, 3.0, 0, &ref);
    assert_int_equal((int)ref.reason, (int)HPFC_RT_DONE);
    assert_false(L.stats.fast_stop);
    fc.bias_jump_at = 3040000000u;
    fc.bias_jump[2] = -150.0;
    run(&fc, 3.0, 0, &o);
    assert_int_equal((int)o.reason, (int)HPFC_RT_DONE);
    assert_true(L.stats.fast_stop);
    assert_true(o.t_end < ref.t_end - 0.1); /* the ramp's 0.28 s cut short */
}

/* A loop that did not run for 2 s (a stalled host) hands the guard a period it must not
 * integrate: the guard holds and stops, and the loop stops with it (HPFC_RT_GUARD); the
 * controller is not running yet (a long bias window), so nothing else sees the gap. */
static void long_bias(hpfc_rt_cfg *cfg) { cfg->bias_time_s = 5.0; }

static void test_guard_stop_stops_loop(void **st)
{
    hpfc_fault_cfg fc;
    run_out o;
    (void)st;
    memset(&fc, 0, sizeof fc);
    run_cfg_edit = long_bias;
    run_stall_at = 1000000000u;
    run(&fc, 10.0, 0, &o);
    run_cfg_edit = NULL;
    run_stall_at = 0;
    assert_int_equal((int)o.reason, (int)HPFC_RT_GUARD);
    assert_true(fabs(o.t_stop_begin - 3.0) < 1e-6); /* 1 s, then the 2 s gap */
}

static void test_overrun_streak(void **st)
{
    hpfc_fault_cfg fc;
    run_out o;
    (void)st;
    memset(&fc, 0, sizeof fc);
    run(&fc, 10.0, 3000000000u, &o);   /* from 3 s every cycle takes two periods */
    assert_int_equal((int)o.reason, (int)HPFC_RT_OVERRUN_STREAK);
    assert_true(L.stats.overruns >= 5);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_nominal),
        cmocka_unit_test(test_rides_through_loss),
        cmocka_unit_test(test_sensor_dropout_stops),
        cmocka_unit_test(test_short_dropout_rides),
        cmocka_unit_test(test_stale_and_joints),
        cmocka_unit_test(test_device_faults),
        cmocka_unit_test(test_heavy_tool_payload),
        cmocka_unit_test(test_overrun_streak),
        cmocka_unit_test(test_guard_stop_stops_loop),
        cmocka_unit_test(test_cfg_default),
        cmocka_unit_test(test_range_check),
        cmocka_unit_test(test_ramp_turns_fast),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
