/* Closed loop of hpfc_step and the two simulated plants (ODE rigid bodies with contact,
 * CVODE compliant contact), on the shipped scenarios shortened. Each bound is stated
 * with its reason in BOUNDS below; every figure is printed so drift can be seen. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scenario.h"
#include "simloop.h"

/* BOUNDS (measured worst of the two plants in brackets, printed by every run)
 * settle: from resting contact (0 N) the force reaches 15 +- 1.5 N within 2 s: the
 *   reaching phase at the z authority u+ W_z/(K_eq Ks_z) plus the servo lag [0.40 s].
 * dFz: from 1 s after settling |Fz - 15| stays within FZ_BAND = 2 N (13% of Fz_ref),
 *   covering the obstacle encounters, which tip the tool and load friction [0.68 N];
 *   through e3's fast target motion within FZ_BAND_E3 = 3 N [1.53 N].
 * lateral: the lateral force, measured and true, never exceeds Fxy_max by more than
 *   FXY_BAND = 2 N, the discrete-time band: in the 20 ms between two samples the tool
 *   moves up to 0.2 mm (the 17 mm/s approach, less the deceleration) into the 10 kN/m
 *   part before the controller can react [18.7 N true: below Fxy_max].
 * ERT: the mean tracking error away from the obstacle area stays below 2.5 mm (the
 *   paper: 1.2-1.5 mm on the real robot) [1.76 mm], and the tool returns to the path
 *   after each obstacle: the largest error outside the area after the 2 s start
 *   transient stays below ERR_AFTER_MAX = 5 mm [3.81 mm]; in E2, whose corner and
 *   appearing obstacle hold the tool off the path longer, ERR_AFTER_MAX_E2 = 9 mm [8.33
 *   mm on CVODE, 5.77 on ODE: the largest is the first sample out of the obstacle area
 *   at 229.4 s, 0.6 mm past its edge, the tool still returning from the corner; it was
 *   6.65 mm before hpfc-sim ran the robot's loop and a scenario's times one clock, which
 *   changes when that lap's return ends (docs/sim-loop.md)].
 * tilt (e3): |Ta|, |Tb| from 1 s on stay below TAB_MAX = 100 N mm through the fast
 *   tilts: the target turns at up to 0.12 rad/s against the tilt authority of
 *   0.43 rad/s^2 and a rotational stiffness of 1.2 N m/rad [59 N mm]. */
#define FZ_BAND 2.0
#define FZ_BAND_E3 3.0
#define FXY_BAND 2.0
#define ERT_MAX 2.5
#define ERR_AFTER_MAX 5.0
#define ERR_AFTER_MAX_E2 9.0
#define TAB_MAX 100.0

static sim_scenario sc;

static void load(const char *file, sim_plant_kind plant, double duration)
{
    char err[300];
    assert_int_equal(sim_scenario_default(&sc, err, sizeof err), 0);
    if (sim_scenario_load(&sc, file, err, sizeof err)) fail_msg("%s", err);
    sc.plant = plant;
    sc.duration = duration;
    if (sim_scenario_check(&sc, err, sizeof err)) fail_msg("%s", err);
}

static void run(sim_result *r, FILE *log)
{
    char err[300];
    if (sim_run(&sc, log, 0, r, err, sizeof err)) fail_msg("%s", err);
}

static const char *pname(sim_plant_kind k) { return k == SIM_PLANT_CVODE ? "cvode" : "ode"; }

static void e1_bounds(sim_plant_kind plant)
{
    sim_result r;
    load("sim/scenarios/e1_circle_obstacle.ini", plant, 20.0);
    run(&r, NULL);
    print_message("%s e1 20 s: end %d (%s), settle %.2f s, max|dFz| %.2f N, E_eq_z %.2f N, "
                  "E_eq_ab %.1f N mm, max Fxy %.2f N (true %.2f), phases %d, ERT %.2f mm "
                  "(max %.2f, after 2 s %.2f), TEC %.3g, MCA %.3g, CCA %.3g, x%.0f real time\n",
                  pname(plant), (int)r.end, r.why, r.t_settle, r.max_dFz_after, r.m.E_eq_z,
                  r.m.E_eq_ab, r.m.max_F_xy, r.max_F_xy_true, r.m.active_phases, r.m.ERT,
                  r.m.max_ERT, r.max_err_after_mm, r.m.TEC, r.m.MCA, r.m.CCA,
                  r.t_end / r.wall_seconds);
    assert_int_equal((int)r.end, (int)SIM_END_OK);
    assert_int_equal(r.nonfinite, 0);
    assert_true(r.t_settle >= 0.0 && r.t_settle <= 2.0);
    assert_true(r.max_dFz_after <= FZ_BAND);
    assert_int_equal(r.contact_losses, 0);
    assert_true(r.m.active_phases >= 2);                       /* the obstacle was met */
    assert_true(r.m.max_F_xy <= sc.params.Fxy_max + FXY_BAND);
    assert_true(r.max_F_xy_true <= sc.params.Fxy_max + FXY_BAND);
    assert_true(r.m.ERT <= ERT_MAX);
    assert_true(r.max_err_after_mm <= ERR_AFTER_MAX);
}

static void test_e1_ode(void **st) { (void)st; e1_bounds(SIM_PLANT_ODE); }
static void test_e1_cvode(void **st) { (void)st; e1_bounds(SIM_PLANT_CVODE); }

/* E2 whole (250 s): height and tilt changes, an obstacle appearing, the target lifted
 * and put back, a corner skirted. The same lateral and tracking bounds as E1, no
 * contact loss, and the inequality active many times (the paper: 13). */
static void e2_dynamic(sim_plant_kind plant)
{
    sim_result r;
    load("sim/scenarios/e2_dynamic.ini", plant, 250.0);
    run(&r, NULL);
    print_message("%s e2 250 s: end %d, max|dFz| %.2f N, max |Ta|,|Tb| %.1f N mm, max Fxy %.2f N "
                  "(true %.2f), phases %d, ERT %.2f mm (max after 2 s %.2f), losses %d, x%.0f\n",
                  pname(plant), (int)r.end, r.max_dFz_after, r.max_abs_Tab_after, r.m.max_F_xy,
                  r.max_F_xy_true, r.m.active_phases, r.m.ERT, r.max_err_after_mm, r.contact_losses,
                  r.t_end / r.wall_seconds);
    assert_int_equal((int)r.end, (int)SIM_END_OK);
    assert_int_equal(r.nonfinite, 0);
    assert_int_equal(r.contact_losses, 0);
    assert_true(r.m.active_phases >= 10);
    assert_true(r.m.max_F_xy <= sc.params.Fxy_max + FXY_BAND);
    assert_true(r.max_F_xy_true <= sc.params.Fxy_max + FXY_BAND);
    assert_true(r.max_dFz_after <= FZ_BAND_E3);
    assert_true(r.m.ERT <= ERT_MAX);
    assert_true(r.max_err_after_mm <= ERR_AFTER_MAX_E2);
}

static void test_e2_ode(void **st) { (void)st; e2_dynamic(SIM_PLANT_ODE); }
static void test_e2_cvode(void **st) { (void)st; e2_dynamic(SIM_PLANT_CVODE); }

static void e3_tilt(sim_plant_kind plant)
{
    sim_result r;
    load("sim/scenarios/e3_fast_target.ini", plant, 18.0);
    run(&r, NULL);
    print_message("%s e3 18 s: end %d, max |Ta|,|Tb| after 1 s %.1f N mm, E_eq_ab %.1f N mm, "
                  "max|dFz| %.2f N, contact losses %d\n",
                  pname(plant), (int)r.end, r.max_abs_Tab_after, r.m.E_eq_ab, r.max_dFz_after,
                  r.contact_losses);
    assert_int_equal((int)r.end, (int)SIM_END_OK);
    assert_true(r.max_abs_Tab_after <= TAB_MAX);
    assert_true(r.max_dFz_after <= FZ_BAND_E3);
    assert_int_equal(r.contact_losses, 0);
}

static void test_e3_ode(void **st) { (void)st; e3_tilt(SIM_PLANT_ODE); }
static void test_e3_cvode(void **st) { (void)st; e3_tilt(SIM_PLANT_CVODE); }

/* A 1 kg tool through E3's tilts: with the payload model compensated the run is as good
 * as with the light tool (normal-force and tilt-torque errors within 10% of it, the E3
 * force band holds); without, the weight's changing projection shows up. E3 tilts the
 * part by up to about 0.16 rad, so the weight's share along the tool axis changes by
 * m g (1 - cos 0.16) = 0.12 N only, but across it by m g sin 0.16 = 1.6 N, which on the
 * 5 mm lever of the centre of mass is a tilt moment of 8 N mm: the torque error is where
 * it shows (measured on E3's first 18 s: E_eq_ab 12.0-12.1 N mm raw, 7.3-7.5 compensated,
 * 7.5-7.6 with the light tool; docs/payload.md). */
static void heavy_tool(sim_plant_kind plant)
{
    sim_result light, raw, comp;
    char err[300];
    load("sim/scenarios/e3_fast_target.ini", plant, 18.0);
    run(&light, NULL);
    assert_int_equal(sim_scenario_set(&sc, "plant.tool_mass=1.0", err, sizeof err), 0);
    assert_int_equal(sim_scenario_set(&sc, "payload.mass=1.0", err, sizeof err), 0);
    /* the tool's centre: 5 mm from the sensor origin along the tool axis */
    assert_int_equal(sim_scenario_set(&sc, "payload.com=0 0 0.005", err, sizeof err), 0);
    run(&raw, NULL);
    assert_int_equal(sim_scenario_set(&sc, "payload.compensate=1", err, sizeof err), 0);
    run(&comp, NULL);
    print_message("%s e3 1 kg tool: E_eq_z %.3f N compensated, %.3f N raw, %.3f N light tool; "
                  "E_eq_ab %.2f / %.2f / %.2f N mm; max|dFz| %.2f / %.2f / %.2f N\n",
                  pname(plant), comp.m.E_eq_z, raw.m.E_eq_z, light.m.E_eq_z, comp.m.E_eq_ab,
                  raw.m.E_eq_ab, light.m.E_eq_ab, comp.max_dFz_after, raw.max_dFz_after,
                  light.max_dFz_after);
    assert_int_equal((int)comp.end, (int)SIM_END_OK);
    assert_true(comp.m.E_eq_z <= 1.1 * light.m.E_eq_z);
    assert_true(comp.m.E_eq_ab <= 1.1 * light.m.E_eq_ab);
    assert_true(comp.max_dFz_after <= FZ_BAND_E3);
    assert_true(raw.m.E_eq_ab > 1.25 * comp.m.E_eq_ab); /* the test can see it */
}

static void test_heavy_tool_ode(void **st) { (void)st; heavy_tool(SIM_PLANT_ODE); }
static void test_heavy_tool_cvode(void **st) { (void)st; heavy_tool(SIM_PLANT_CVODE); }

/* A raster over a patch (7 lines of 120 mm, 15 mm apart, stopping at every corner):
 * followed within 1 mm the whole way, so the patch is covered, with the force held. With
 * the paper's exact phi_in (in_rate_floor = 0) the friction reversing at the first corner
 * reads as an obstacle and holds the tool there (docs/params.md). */
static void raster(sim_plant_kind plant)
{
    sim_result r, paper;
    load("sim/scenarios/patch_raster.ini", plant, 40.0);
    run(&r, NULL);
    sc.params.in_rate_floor = 0.0;
    run(&paper, NULL);
    print_message("%s raster 40 s: ERT %.3f mm (max after 2 s %.3f), max|dFz| %.2f N, max Fxy %.2f N; "
                  "with the paper's phi_in ERT %.1f mm\n",
                  pname(plant), r.m.ERT, r.max_err_after_mm, r.max_dFz_after, r.m.max_F_xy, paper.m.ERT);
    assert_int_equal((int)r.end, (int)SIM_END_OK);
    assert_int_equal(r.contact_losses, 0);
    assert_true(r.m.ERT <= 1.0);
    assert_true(r.max_err_after_mm <= 1.0);
    assert_true(r.max_dFz_after <= FZ_BAND);
    assert_true(paper.m.ERT > 10.0);
}

static void test_raster_ode(void **st) { (void)st; raster(SIM_PLANT_ODE); }
static void test_raster_cvode(void **st) { (void)st; raster(SIM_PLANT_CVODE); }

static void softened(sim_plant_kind plant)
{
    sim_result hard, soft;
    load("sim/scenarios/e1_circle_obstacle.ini", plant, 20.0);
    sc.params.eq_mode = HPFC_EQ_SIGN;
    sc.params.in_mode = HPFC_IN_POS;
    run(&hard, NULL);
    sc.params.eq_mode = HPFC_EQ_TANH;
    sc.params.in_mode = HPFC_IN_TANHP;
    run(&soft, NULL);
    print_message("%s: sign/pos TEC %.3g MCA %.3g CCA %.3g; tanh/tanhp TEC %.3g MCA %.3g CCA %.3g\n",
                  pname(plant), hard.m.TEC, hard.m.MCA, hard.m.CCA, soft.m.TEC, soft.m.MCA,
                  soft.m.CCA);
    assert_int_equal((int)hard.end, (int)SIM_END_OK);
    assert_int_equal((int)soft.end, (int)SIM_END_OK);
    assert_true(soft.m.TEC < hard.m.TEC);
    assert_true(soft.m.MCA < hard.m.MCA);
    assert_true(soft.m.CCA < hard.m.CCA);
}

static void test_softened_ode(void **st) { (void)st; softened(SIM_PLANT_ODE); }
static void test_softened_cvode(void **st) { (void)st; softened(SIM_PLANT_CVODE); }

static void same_seed_same_log(sim_plant_kind plant)
{
    sim_result r1, r2;
    FILE *a = tmpfile(), *b = tmpfile();
    long la, lb;
    char *ba, *bb;
    assert_non_null(a);
    assert_non_null(b);
    load("sim/scenarios/e1_circle_obstacle.ini", plant, 3.0);
    run(&r1, a);
    run(&r2, b);
    la = ftell(a);
    lb = ftell(b);
    assert_true(la > 1000);
    assert_int_equal(la, lb);
    ba = malloc((size_t)la);
    bb = malloc((size_t)lb);
    rewind(a);
    rewind(b);
    assert_int_equal(fread(ba, 1, (size_t)la, a), (size_t)la);
    assert_int_equal(fread(bb, 1, (size_t)lb, b), (size_t)lb);
    assert_memory_equal(ba, bb, (size_t)la);
    free(ba);
    free(bb);
    fclose(a);
    fclose(b);
}

static void test_deterministic_ode(void **st) { (void)st; same_seed_same_log(SIM_PLANT_ODE); }
static void test_deterministic_cvode(void **st) { (void)st; same_seed_same_log(SIM_PLANT_CVODE); }

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_e1_ode),
        cmocka_unit_test(test_e1_cvode),
        cmocka_unit_test(test_e2_ode),
        cmocka_unit_test(test_e2_cvode),
        cmocka_unit_test(test_e3_ode),
        cmocka_unit_test(test_e3_cvode),
        cmocka_unit_test(test_raster_ode),
        cmocka_unit_test(test_raster_cvode),
        cmocka_unit_test(test_heavy_tool_ode),
        cmocka_unit_test(test_heavy_tool_cvode),
        cmocka_unit_test(test_softened_ode),
        cmocka_unit_test(test_softened_cvode),
        cmocka_unit_test(test_deterministic_ode),
        cmocka_unit_test(test_deterministic_cvode),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
