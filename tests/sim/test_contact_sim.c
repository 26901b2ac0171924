/* Closed loop of the contact mode machine and the joint-limit rows on both simulated
 * plants: approach from 50 mm, a surface pulled away (loss detected, re-approach, no
 * runaway), an approach that finds nothing, the whole demo job, and a path that drives
 * a joint into its limit. Bounds in BOUNDS below, measured worst of both plants in []. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "scenario.h"
#include "simloop.h"

/* BOUNDS
 * approach: the touch comes at 50 mm / v_approach plus the speed ramp, 5.0-5.6 s [5.2];
 *   the speed towards the part never exceeds v_approach by more than 5% [0.1%]; the
 *   force overshoots Fz_ref by at most FZ_OVER = 1 N [0.08 N]: the rate term of phi_z
 *   brakes from the touch on, since K_eq k v_approach = 15 N equals Fz_ref here; no
 *   command beyond QDD_MAX = 1.5 rad/s^2 [0.88], the in-contact chatter level [0.78].
 * pulled away: a loss is detected once, after the dwell; the re-approach stays at
 *   v_approach [0.1% over]; contact is made again and |Fz - Fz_ref| < 1 N at the end.
 * no surface: the approach stops after approach_max (0.1 m) plus at most 2 mm of
 *   braking, then retracts and holds: no runaway.
 * demo: free air -> contact -> spiral patch -> retract with a 1 kg tool: one touch, no
 *   loss, E_eq_z <= 0.3 N [0.14], |Fz - Fz_ref| <= 1 N from 1 s after settling [0.14],
 *   ERT <= 0.5 mm [0.09], ends holding in free air.
 * joint limit: E1's circle asks joint 7 for 3.49 rad; its soft limit is 3.4 (upper 3.5
 *   less jl_margin): the joint stays below 3.4 + 1 mrad [3.4000], the force task holds
 *   (|dFz| <= 2 N [0.90], |Ta|,|Tb| <= 100 N mm [70]) and ERT <= 2.5 mm [1.78]. */
#define FZ_OVER 1.0
#define QDD_MAX 1.5

static sim_scenario sc;

static void load(const char *file, sim_plant_kind plant)
{
    char err[300];
    assert_int_equal(sim_scenario_default(&sc, err, sizeof err), 0);
    if (sim_scenario_load(&sc, file, err, sizeof err)) fail_msg("%s", err);
    sc.plant = plant;
}

static void set(const char *kv)
{
    char err[300];
    if (sim_scenario_set(&sc, kv, err, sizeof err)) fail_msg("%s", err);
}

static void run(sim_result *r, FILE *log)
{
    char err[300];
    if (sim_scenario_check(&sc, err, sizeof err)) fail_msg("%s", err);
    if (sim_run(&sc, log, 0, r, err, sizeof err)) fail_msg("%s", err);
    assert_int_equal(r->nonfinite, 0);
}

static const char *pname(sim_plant_kind k) { return k == SIM_PLANT_CVODE ? "cvode" : "ode"; }

static void approach(sim_plant_kind plant)
{
    sim_result r;
    load("sim/scenarios/approach.ini", plant);
    run(&r, NULL);
    print_message("%s approach 50 mm: touch at %.2f s, max speed %.4f m/s, max Fz %.3f N, "
                  "max |qdd| %.3f, final %s\n", pname(plant), r.t_first_contact,
                  r.max_v_approach, r.max_Fz_touch, r.max_abs_qdd, hpfc_mode_name(r.final_mode));
    assert_int_equal((int)r.end, (int)SIM_END_OK);
    assert_int_equal(r.ev_contact, 1);
    assert_int_equal(r.ev_lost, 0);
    assert_true(r.t_first_contact >= 5.0 && r.t_first_contact <= 5.6);
    assert_true(r.max_v_approach <= 1.05 * sc.params.v_approach);
    assert_true(r.max_Fz_touch <= sc.params.Fz_ref + FZ_OVER);
    assert_true(r.max_abs_qdd <= QDD_MAX);
    assert_true(r.max_dFz_after <= 1.0);
    assert_int_equal((int)r.final_mode, (int)HPFC_MODE_CONTACT);
}

static void test_approach_ode(void **st) { (void)st; approach(SIM_PLANT_ODE); }
static void test_approach_cvode(void **st) { (void)st; approach(SIM_PLANT_CVODE); }

static void pulled_away(sim_plant_kind plant)
{
    sim_result r;
    load("sim/scenarios/approach.ini", plant);
    sc.duration = 15.0;
    /* 30 mm away in 50 ms: far faster than the tool can follow */
    set("target.key=6 0 0 0 0 0 0");
    set("target.key=6.05 0 0 -0.03 0 0 0");
    run(&r, NULL);
    print_message("%s surface pulled 30 mm away: losses detected %d, touches %d, max speed "
                  "%.4f m/s, final %s, max Fz after touches %.2f N\n", pname(plant), r.ev_lost,
                  r.ev_contact, r.max_v_approach, hpfc_mode_name(r.final_mode), r.max_Fz_touch);
    assert_int_equal((int)r.end, (int)SIM_END_OK);
    assert_int_equal(r.ev_lost, 1);
    assert_int_equal(r.ev_contact, 2);
    assert_true(r.max_v_approach <= 1.05 * sc.params.v_approach);
    assert_true(r.max_Fz_touch <= sc.params.Fz_ref + FZ_OVER);
    assert_int_equal((int)r.final_mode, (int)HPFC_MODE_CONTACT);
}

static void test_pulled_away_ode(void **st) { (void)st; pulled_away(SIM_PLANT_ODE); }
static void test_pulled_away_cvode(void **st) { (void)st; pulled_away(SIM_PLANT_CVODE); }

static void no_surface(sim_plant_kind plant)
{
    sim_result r;
    load("sim/scenarios/approach.ini", plant);
    sc.duration = 16.0;
    set("target.t_on=1000");
    run(&r, NULL);
    print_message("%s no surface: no_surface %d, retracted %d, final %s, max speed %.4f m/s\n",
                  pname(plant), r.ev_no_surface, r.ev_retracted, hpfc_mode_name(r.final_mode),
                  r.max_v_approach);
    assert_int_equal((int)r.end, (int)SIM_END_OK);
    assert_int_equal(r.ev_contact, 0);
    assert_int_equal(r.ev_no_surface, 1);
    assert_int_equal(r.ev_retracted, 1);
    assert_int_equal((int)r.final_mode, (int)HPFC_MODE_FREE);
    assert_true(r.max_v_approach <= 1.05 * sc.params.v_approach);
}

static void test_no_surface_ode(void **st) { (void)st; no_surface(SIM_PLANT_ODE); }
static void test_no_surface_cvode(void **st) { (void)st; no_surface(SIM_PLANT_CVODE); }

static void demo(sim_plant_kind plant)
{
    sim_result r;
    load("sim/scenarios/demo_patch.ini", plant);
    run(&r, NULL);
    print_message("%s demo patch, 1 kg tool: touch %.2f s, E_eq_z %.3f N, E_eq_ab %.2f N mm, "
                  "max|dFz| %.3f N, ERT %.3f mm, TEC %.3g, losses %d, retracted %d, final %s\n",
                  pname(plant), r.t_first_contact, r.m.E_eq_z, r.m.E_eq_ab, r.max_dFz_after,
                  r.m.ERT, r.m.TEC, r.contact_losses, r.ev_retracted, hpfc_mode_name(r.final_mode));
    assert_int_equal((int)r.end, (int)SIM_END_OK);
    assert_int_equal(r.ev_contact, 1);
    assert_int_equal(r.ev_lost, 0);
    assert_int_equal(r.contact_losses, 0);
    assert_int_equal(r.ev_retracted, 1);
    assert_true(r.m.E_eq_z <= 0.3);
    assert_true(r.max_dFz_after <= 1.0);
    assert_true(r.m.ERT <= 0.5);
    assert_int_equal((int)r.final_mode, (int)HPFC_MODE_FREE);
}

static void test_demo_ode(void **st) { (void)st; demo(SIM_PLANT_ODE); }
static void test_demo_cvode(void **st) { (void)st; demo(SIM_PLANT_CVODE); }

static void joint_limit(sim_plant_kind plant)
{
    sim_result r;
    load("sim/scenarios/e1_circle_obstacle.ini", plant);
    sc.duration = 20.0;
    set("obstacle.t_on=1000");
    set("joints.soft_upper=7 3.5");
    run(&r, NULL);
    print_message("%s joint 7 limited to 3.4 rad on E1's circle: excess %.4f rad, limit rows "
                  "in %d periods, max|dFz| %.3f N, max |Ta|,|Tb| %.1f N mm, true Fxy %.2f N, "
                  "ERT %.3f mm\n", pname(plant), r.max_limit_excess, r.jl_periods,
                  r.max_dFz_after, r.max_abs_Tab_after, r.max_F_xy_true, r.m.ERT);
    assert_int_equal((int)r.end, (int)SIM_END_OK);
    assert_true(r.jl_periods > 100);
    /* the controller's chain says 3.5; the soft limit jl_margin inside it is 3.4 */
    assert_true(r.max_limit_excess <= -sc.params.jl_margin + 1e-3);
    assert_true(r.max_dFz_after <= 2.0);
    assert_true(r.max_abs_Tab_after <= 100.0);
    assert_true(r.max_F_xy_true <= sc.params.Fxy_max + 2.0);
    assert_true(r.m.ERT <= 2.5);
    assert_int_equal(r.contact_losses, 0);
}

static void test_joint_limit_ode(void **st) { (void)st; joint_limit(SIM_PLANT_ODE); }
static void test_joint_limit_cvode(void **st) { (void)st; joint_limit(SIM_PLANT_CVODE); }

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_approach_ode),      cmocka_unit_test(test_approach_cvode),
        cmocka_unit_test(test_pulled_away_ode),   cmocka_unit_test(test_pulled_away_cvode),
        cmocka_unit_test(test_no_surface_ode),    cmocka_unit_test(test_no_surface_cvode),
        cmocka_unit_test(test_demo_ode),          cmocka_unit_test(test_demo_cvode),
        cmocka_unit_test(test_joint_limit_ode),   cmocka_unit_test(test_joint_limit_cvode),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
