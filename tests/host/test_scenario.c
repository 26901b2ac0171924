/* Scenario files: the shipped ones load and pass their checks; every kind of bad input
 * (a number outside its grammar or its range, a bad list) is an error that names the
 * file, the line and the key; --set overrides reach every section; a part's file is
 * found beside the scenario file. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "reference.h"
#include "scenario.h"

static sim_scenario sc;
static char err[400];
/* The scratch file lives in a fresh directory of its own under TMPDIR: no dependence on
 * a build/tests/ directory, and no clash between two runs at the same time. */
static char tmp_dir[256];
static char tmp_file[300];

static int make_tmp(void **st)
{
    const char *base = getenv("TMPDIR");
    (void)st;
    snprintf(tmp_dir, sizeof tmp_dir, "%s/hpfc_scenario.XXXXXX", base && *base ? base : "/tmp");
    if (!mkdtemp(tmp_dir)) return -1;
    snprintf(tmp_file, sizeof tmp_file, "%s/scenario_tmp.ini", tmp_dir);
    return 0;
}

static int remove_tmp(void **st)
{
    (void)st;
    remove(tmp_file);
    rmdir(tmp_dir);
    return 0;
}

static int load_text(const char *text)
{
    FILE *f = fopen(tmp_file, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    assert_int_equal(sim_scenario_default(&sc, err, sizeof err), 0);
    return sim_scenario_load(&sc, tmp_file, err, sizeof err);
}

static void test_shipped(void **st)
{
    const char *files[] = {"sim/scenarios/e1_circle_obstacle.ini", "sim/scenarios/e2_dynamic.ini",
                           "sim/scenarios/e3_fast_target.ini", "sim/scenarios/sphere_circle.ini",
                           "sim/scenarios/cylinder_raster.ini", "sim/scenarios/sphere_spiral.ini",
                           "sim/scenarios/fillet_raster.ini", "sim/scenarios/freeform_raster.ini"};
    int i;
    (void)st;
    for (i = 0; i < 8; ++i) {
        assert_int_equal(sim_scenario_default(&sc, err, sizeof err), 0);
        if (sim_scenario_load(&sc, files[i], err, sizeof err)) fail_msg("%s", err);
        if (sim_scenario_check(&sc, err, sizeof err)) fail_msg("%s", err);
    }
    /* e1: one obstacle whose face reaches 10 mm into the tool's path */
    assert_int_equal(sim_scenario_default(&sc, err, sizeof err), 0);
    assert_int_equal(sim_scenario_load(&sc, files[0], err, sizeof err), 0);
    assert_int_equal(sc.scene.nobst, 1);
    {
        double face = sc.scene.obst[0].center[0] - 0.5 * sc.scene.obst[0].size[0] - sc.tcp0[0];
        double rim = 2.0 * sc.ref_radius + sc.scene.tool_radius;
        assert_true(fabs((rim - face) - 0.010) < 1e-9);
    }
    assert_int_equal(sc.n_obst_area, 1);
    assert_int_equal((int)sc.params.eq_mode, HPFC_EQ_TANH);
    assert_true(sc.duration == 50.0 && sc.params.Ts == 0.02);
    /* e2 moves its target */
    assert_int_equal(sim_scenario_default(&sc, err, sizeof err), 0);
    assert_int_equal(sim_scenario_load(&sc, files[1], err, sizeof err), 0);
    assert_true(sc.scene.target.motion.nkeys >= 10);
    assert_true(sc.duration >= 250.0);
}

static void expect_error(const char *text, const char *needle)
{
    assert_int_not_equal(load_text(text), 0);
    if (!strstr(err, needle)) fail_msg("error '%s' does not contain '%s'", err, needle);
}

static void test_errors(void **st)
{
    (void)st;
    expect_error("[run]\nduration = 5\nbogus = 1\n", "scenario_tmp.ini:3: unknown key 'bogus'");
    expect_error("[nosuch]\n", "scenario_tmp.ini:1: unknown section");
    expect_error("[run]\nduration = abc\n", ":2: run.duration: 'abc': not a decimal number");
    expect_error("[run]\nduration = -1\n", ":2: run.duration: value -1 outside");
    expect_error("[run]\nduration = nan\n", ":2: run.duration: 'nan': non-finite");
    expect_error("duration = 5\n", ":1: key before any [section]");
    expect_error("[run]\njust words\n", ":2: expected 'key = value'");
    expect_error("[target]\nsize = 0.1 0.2\n", ":2: target.size: expected 3 numbers, got 2");
    expect_error("[target]\nsize = 0.1 0.2 0.3 0.4\n", ":2: target.size: expected 3 numbers, got 4");
    expect_error("[run]\nplant = gazebo\n", ":2: run.plant: plant must be ode or cvode");
    expect_error("[controller]\neq = fuzzy\n", ":2:");
    expect_error("[controller]\nnot_a_param = 1\n", ":2:");
    expect_error("[run\n", ":1: bad section header");
    expect_error("[target]\nkey = -1 0 0 0 0 0 0\n", ":2: target.key: keyframe time must be in [0,");
    assert_int_equal(sim_scenario_default(&sc, err, sizeof err), 0);
    assert_int_not_equal(sim_scenario_load(&sc, "no/such/file.ini", err, sizeof err), 0);
    assert_non_null(strstr(err, "cannot open"));
    /* plant_dt must divide Ts */
    assert_int_equal(load_text("[run]\nplant_dt = 0.003\n"), 0);
    assert_int_not_equal(sim_scenario_check(&sc, err, sizeof err), 0);
    assert_non_null(strstr(err, "must divide"));
    /* an invalid controller value is caught by the final check with its name */
    assert_int_equal(load_text("[controller]\nFxy_max = 0\n"), 0);
    assert_int_not_equal(sim_scenario_check(&sc, err, sizeof err), 0);
    assert_non_null(strstr(err, "Fxy_max"));
    /* soft limits that leave the controller's home within jl_margin of a limit: the
     * check refuses it (it used to pass, then hpfc_init failed as if the plant had) */
    assert_int_equal(load_text("[joints]\nsoft_lower = 1 -0.05\n"), 0);
    assert_int_not_equal(sim_scenario_check(&sc, err, sizeof err), 0);
    assert_non_null(strstr(err, "controller parameter 'q0' does not fit"));
}

static void test_overrides(void **st)
{
    (void)st;
    assert_int_equal(load_text("[obstacle]\nk = 5000\n[obstacle]\nk = 6000\n"), 0);
    assert_int_equal(sim_scenario_set(&sc, "run.plant=cvode", err, sizeof err), 0);
    assert_int_equal((int)sc.plant, SIM_PLANT_CVODE);
    assert_int_equal(sim_scenario_set(&sc, "controller.Fz_ref=12", err, sizeof err), 0);
    assert_true(sc.params.Fz_ref == 12.0);
    assert_int_equal(sim_scenario_set(&sc, "controller.eq=sign", err, sizeof err), 0);
    assert_int_equal((int)sc.params.eq_mode, HPFC_EQ_SIGN);
    assert_int_equal(sim_scenario_set(&sc, "obstacle2.k=7000", err, sizeof err), 0);
    assert_true(sc.scene.obst[1].k == 7000.0 && sc.scene.obst[0].k == 5000.0);
    assert_int_equal(sim_scenario_set(&sc, "target.mu=0.4", err, sizeof err), 0);
    assert_true(sc.scene.target.mu == 0.4);
    assert_int_not_equal(sim_scenario_set(&sc, "obstacle3.k=1", err, sizeof err), 0);
    assert_int_not_equal(sim_scenario_set(&sc, "run.duration", err, sizeof err), 0);
    assert_int_not_equal(sim_scenario_set(&sc, "duration=3", err, sizeof err), 0);
    /* work-frame positions are stored in the base frame */
    assert_int_equal(sim_scenario_set(&sc, "target.center=0.1 0 -0.02", err, sizeof err), 0);
    assert_true(fabs(sc.scene.target.center[0] - (sc.tcp0[0] + 0.1)) < 1e-12);
}

/* Issue 12, defect 11: every number in the grammar of the CSV and params readers and in
 * the range where it means something, with the key and the line; the list syntax and
 * the byte order mark of the params reader. */
static void test_number_rules(void **st)
{
    (void)st;
    /* the CSV grammar: no hex floats, no inf or nan */
    expect_error("[run]\nduration = 0x1p3\n", ":2: run.duration: '0x1p3': not a decimal number");
    expect_error("[target]\nsize = 0x1p-3 0.3 0.04\n", ":2: target.size: '0x1p-3': not a decimal number");
    expect_error("[target]\ncenter = 0.08 inf 0\n", ":2: target.center: 'inf': non-finite");
    /* empty items, named with the whole list, as in a params file */
    expect_error("[target]\ncenter = 0.08,,0 -0.02\n",
                 ":2: target.center: empty item 2 in the list '0.08,,0 -0.02'");
    expect_error("[controller]\nK_eq = 1,,2,3\n", ":2: controller.K_eq: empty item 2 in the list '1,,2,3'");
    /* sizes the plants can simulate, positions within the arm's reach */
    expect_error("[target]\nsize = 1e3 1e3 1e3\n", ":2: target.size: item 1, 1000, outside (0, 2] m");
    expect_error("[target]\nsize = 0.3 0 0.04\n", ":2: target.size: item 2, 0, outside (0, 2] m");
    expect_error("[obstacle]\nsize = 0.05 0.05 2.5\n", ":2: obstacle.size: item 3, 2.5, outside (0, 2] m");
    expect_error("[target]\ncenter = 0.08 0 -1e300\n", ":2: target.center: item 3, -1e+300, outside [-3, 3]");
    expect_error("[target]\nrpy = 0 0 100\n", ":2: target.rpy: item 3, 100, outside");
    expect_error("[target]\nkey = 1 0 0 5 0 0 0\n", ":2: target.key: item 4, 5, outside [-3, 3]");
    expect_error("[target]\nkey = 1 0 0 0 0 0 9\n", ":2: target.key: item 7, 9, outside");
    expect_error("[reference]\npoint = 5 0\n", ":2: reference.point: item 1, 5, outside [-3, 3]");
    expect_error("[reference]\ncenter = 0 -4\n", ":2: reference.center: item 2, -4, outside");
    expect_error("[metrics]\nobstacle_area = 0 0 9 1\n", ":2: metrics.obstacle_area: item 3, 9, outside");
    expect_error("[sensor]\nbias = 0 0 1e9 0 0 0\n", ":2: sensor.bias: item 3, 1e+09, outside");
    expect_error("[sensor]\nrange = 250 -1 1000 6 6 3.4\n", ":2: sensor.range: item 2, -1, outside [0,");
    expect_error("[payload]\ncom = 0 0 2\n", ":2: payload.com: item 3, 2, outside [-1, 1]");
    expect_error("[payload]\ncompensate = 0.5\n", ":2: payload.compensate: must be 0 or 1, not 0.5");
    expect_error("[obstacle]\nk = 0\n", ":2: obstacle.k: value 0 outside [1, 1e+08]");
    /* the arm's joints: q0 and the soft limits within the arm's own limits */
    expect_error("[run]\nq0 = 0 0 0 4 0 0 0\n", ":2: run.q0: joint 4, 4 rad, outside the arm's limits");
    expect_error("[joints]\nsoft_upper = 1 1e300\n",
                 ":2: joints.soft_upper: joint 1, 1e+300 rad, outside the arm's limits [-3.0503, 3.0503]");
    expect_error("[joints]\nsoft_lower = 2 -4\n", ":2: joints.soft_lower: joint 2, -4 rad, outside");
    expect_error("[joints]\nsoft_lower = 1e300 0\n", ":2: joints.soft_lower: joint must be 1..7");
    /* a name is kept whole or refused, never cut */
    expect_error("[run]\nname = 0123456789012345678901234567890123456789012345678901234567890123\n",
                 ":2: run.name: longer than 63 bytes");
    /* the controller's limits must leave a range and hold q0 */
    assert_int_equal(load_text("[joints]\nsoft_lower = 2 2.2736\n"), 0);
    assert_int_not_equal(sim_scenario_check(&sc, err, sizeof err), 0);
    assert_non_null(strstr(err, "joint 2: the lower limit (2.2736 rad) must be below the upper (2.2736 rad)"));
    assert_int_equal(load_text("[joints]\nsoft_upper = 4 1.5\n"), 0);
    assert_int_not_equal(sim_scenario_check(&sc, err, sizeof err), 0);
    assert_non_null(strstr(err, "run.q0: joint 4 at 2.044 rad is outside the controller's limits"));
    assert_int_equal(load_text("[joints]\nsoft_upper = 4 2.5\nsoft_lower = 4 1.9\n"), 0);
    assert_int_equal(sim_scenario_check(&sc, err, sizeof err), 0);
    /* a byte order mark starts the file as it may start a params file or a CSV log */
    assert_int_equal(load_text("\xEF\xBB\xBF[run]\nduration = 5\n"), 0);
    assert_true(sc.duration == 5.0);
    expect_error("[run]\n\xEF\xBB\xBF" "duration = 5\n", ":2: unknown key");
    /* what stays accepted: the bounds themselves, and blanks and commas as separators */
    assert_int_equal(load_text("[target]\nsize = 2, 2, 0.04\ncenter = 0.08 0 -1.02\n"
                               "rpy = 0, 0, 6.283185307179586\n"), 0);
    assert_int_equal(load_text("[payload]\ncompensate = 1\ncom = 0, 0 , 0.005\n"), 0);
    assert_true(sc.payload_comp == 1 && sc.payload.com[2] == 0.005);
}

/* Waypoints: rest to rest per segment, speed and acceleration bounds, continuous
 * velocity, the analytic arrival time, and rest at the last point. */
static void test_waypoint_path(void **st)
{
    hpfc_pose tcp0;
    hpfc_ref ref;
    double t, vprev[2] = {0, 0}, worst_jump = 0.0, vmax = 0.0;
    int i;
    (void)st;
    assert_int_equal(load_text("[reference]\ntype = waypoints\npoint = 0.05 0\npoint = 0.05 0.005\n"
                               "speed = 0.02\naccel = 0.1\n"), 0);
    assert_int_equal(sim_scenario_check(&sc, err, sizeof err), 0);
    memset(&tcp0, 0, sizeof tcp0);
    for (i = 0; i < 3; ++i) tcp0.R[i][i] = 1.0;
    for (t = 0.0; t < 6.0; t += 0.001) {
        sim_reference(&sc, &tcp0, t, &ref);
        vmax = fmax(vmax, hypot(ref.twist[0], ref.twist[1]));
        worst_jump = fmax(worst_jump, hypot(ref.twist[0] - vprev[0], ref.twist[1] - vprev[1]));
        vprev[0] = ref.twist[0];
        vprev[1] = ref.twist[1];
    }
    assert_true(vmax <= 0.02 + 1e-12);
    assert_true(worst_jump <= 0.1 * 0.001 + 1e-12);   /* |dv| <= a dt: no velocity step */
    /* first segment: 50 mm at 20 mm/s with 0.1 m/s^2 ramps: 0.2 s + 2.3 s + 0.2 s */
    sim_reference(&sc, &tcp0, 2.7, &ref);
    assert_true(fabs(ref.pose.p[0] - (sc.tcp0[0] + 0.05)) < 1e-9);
    assert_true(hypot(ref.twist[0], ref.twist[1]) < 1e-9);
    /* second segment, 5 mm: a triangle of 2 sqrt(0.005 / 0.1) s; then rest at the end */
    sim_reference(&sc, &tcp0, 2.7 + 2.0 * sqrt(0.05) + 0.5, &ref);
    assert_true(fabs(ref.pose.p[1] - (sc.tcp0[1] + 0.005)) < 1e-9);
    assert_true(ref.twist[0] == 0.0 && ref.twist[1] == 0.0 && ref.accel[1] == 0.0);
    /* a waypoints reference needs points */
    assert_int_equal(load_text("[reference]\ntype = waypoints\n"), 0);
    assert_int_not_equal(sim_scenario_check(&sc, err, sizeof err), 0);
}

/* run.q0 moves the work frame: every position follows the TCP at the new q0, whether
 * run.q0 comes before or after the keys that place things. */
static void test_q0_moves_work_frame(void **st)
{
    static const char *before = "[run]\nq0 = 0.1 -0.5 0.0 1.9 0.1 0.2 3.3\n"
                                "[target]\ncenter = 0.08 0 -0.02\n"
                                "[obstacle]\ncenter = 0.05 0.01 0.03\n"
                                "[metrics]\nobstacle_area = 0.02 -0.02 0.06 0.03\n";
    static const char *after = "[target]\ncenter = 0.08 0 -0.02\n"
                               "[obstacle]\ncenter = 0.05 0.01 0.03\n"
                               "[metrics]\nobstacle_area = 0.02 -0.02 0.06 0.03\n"
                               "[run]\nq0 = 0.1 -0.5 0.0 1.9 0.1 0.2 3.3\n";
    const double q[7] = {0.1, -0.5, 0.0, 1.9, 0.1, 0.2, 3.3};
    hpfc_chain c;
    hpfc_pose tcp;
    sim_scenario a;
    int i;
    (void)st;
    assert_int_equal(hpfc_robot_sawyer(&c), HPFC_OK);
    assert_int_equal(hpfc_kin_fk(&c, q, &tcp), HPFC_OK);
    assert_int_equal(load_text(before), 0);
    a = sc;
    assert_int_equal(load_text(after), 0);
    for (i = 0; i < 3; ++i) {
        assert_true(fabs(a.tcp0[i] - tcp.p[i]) < 1e-12 && fabs(sc.tcp0[i] - tcp.p[i]) < 1e-12);
        assert_true(fabs(a.scene.target.center[i] - sc.scene.target.center[i]) < 1e-12);
        assert_true(fabs(a.scene.obst[0].center[i] - sc.scene.obst[0].center[i]) < 1e-12);
    }
    assert_true(fabs(sc.scene.target.center[0] - (tcp.p[0] + 0.08)) < 1e-12);
    assert_true(fabs(sc.scene.target.center[2] - (tcp.p[2] - 0.02)) < 1e-12);
    assert_true(fabs(sc.scene.obst[0].center[1] - (tcp.p[1] + 0.01)) < 1e-12);
    assert_true(fabs(sc.obst_area[0][0] - (tcp.p[0] + 0.02)) < 1e-12);
    assert_true(fabs(sc.obst_area[0][3] - (tcp.p[1] + 0.03)) < 1e-12);
    for (i = 0; i < 4; ++i) assert_true(fabs(a.obst_area[0][i] - sc.obst_area[0][i]) < 1e-12);
    /* the default plate follows too: its top face stays at the TCP */
    assert_int_equal(load_text("[run]\nq0 = 0.1 -0.5 0.0 1.9 0.1 0.2 3.3\n"), 0);
    assert_true(fabs(sc.scene.target.center[2] + 0.5 * sc.scene.target.size[2] - tcp.p[2]) < 1e-12);
    assert_true(fabs(sc.scene.target.center[0] - (tcp.p[0] + 0.08)) < 1e-12);
}

/* Positions depend on the last run.q0 only, exactly (byte for byte, no tolerance): q0
 * given three times (A, B, A) places the target, an obstacle and an obstacle area where
 * q0 = A alone does, and run.q0 before or after the keys that place them gives the same
 * scenario. Moved by each difference of two TCPs, the target was one ulp off
 * (tests/fuzz/corpus/scenario/regress-q0-twice). */
static void test_q0_last_wins(void **st)
{
    static const char *places = "[target]\ncenter = 0.08 0.003 -0.02\n"
                                "[obstacle]\ncenter = 0.05 0.01 0.03\n"
                                "[metrics]\nobstacle_area = 0.02 -0.02 0.06 0.03\n";
    static const char *a_q = "[run]\nq0 = 0 0 0 3 0 0 0\n";
    static const char *b_q = "[run]\nq0 = 0 0 0 3 0 2 0\n";
    static sim_scenario once, thrice;
    char text[600];
    (void)st;
    snprintf(text, sizeof text, "%s%s", places, a_q);
    assert_int_equal(load_text(text), 0);
    once = sc;
    snprintf(text, sizeof text, "%s%s%s%s", a_q, b_q, places, a_q);
    assert_int_equal(load_text(text), 0);
    thrice = sc;
    assert_memory_equal(once.scene.target.center, thrice.scene.target.center, sizeof once.scene.target.center);
    assert_memory_equal(once.scene.obst[0].center, thrice.scene.obst[0].center, sizeof once.scene.obst[0].center);
    assert_memory_equal(once.obst_area[0], thrice.obst_area[0], sizeof once.obst_area[0]);
    assert_memory_equal(once.tcp0, thrice.tcp0, sizeof once.tcp0);
    /* the default plate, with no key placing it */
    assert_int_equal(load_text("[run]\nq0 = 0 0 0 3 0 0 0\nq0 = 0 0 0 3 0 2 0\nq0 = 0 0 0 3 0 0 0\n"), 0);
    thrice = sc;
    assert_int_equal(load_text(a_q), 0);
    assert_memory_equal(&sc, &thrice, sizeof sc);
    /* q0 first, then the keys that place things: the same scenario as q0 last */
    snprintf(text, sizeof text, "%s%s", a_q, places);
    assert_int_equal(load_text(text), 0);
    assert_memory_equal(once.scene.target.center, sc.scene.target.center, sizeof sc.scene.target.center);
    assert_memory_equal(once.scene.obst[0].center, sc.scene.obst[0].center, sizeof sc.scene.obst[0].center);
    assert_memory_equal(once.obst_area[0], sc.obst_area[0], sizeof sc.obst_area[0]);
}

/* A part's file or a URDF named in a scenario file is relative to that file's directory,
 * from any working directory (a sweep's job runs in its own); given by --set, it is
 * relative to the working directory. */
static void test_file_beside_scenario(void **st)
{
    char hf[300], cwd[1024];
    FILE *f;
    (void)st;
    snprintf(hf, sizeof hf, "%s/hf.csv", tmp_dir);
    f = fopen(hf, "w");
    assert_non_null(f);
    fputs("0,0,0\n0,0.001,0\n0,0,0\n", f);
    fclose(f);
    assert_non_null(getcwd(cwd, sizeof cwd));
    assert_int_equal(chdir("/"), 0);
    if (load_text("[target]\nshape = heightfield\nsize = 0.2 0.2 0.02\nfile = hf.csv\n"))
        fail_msg("%s", err);
    assert_int_equal(sc.scene.target.hf_nx, 3);
    assert_int_equal(sc.scene.target.hf_ny, 3);
    assert_true(sc.scene.pool.hf[sc.scene.target.hf_off + 4] == 0.001);
    /* --set: the working directory's (here /, where there is no hf.csv) */
    assert_int_equal(sim_scenario_set(&sc, "target.file=hf.csv", err, sizeof err), -1);
    assert_non_null(strstr(err, "hf.csv"));
    assert_int_equal(chdir(tmp_dir), 0);
    if (sim_scenario_set(&sc, "target.file=hf.csv", err, sizeof err)) fail_msg("%s", err);
    /* a URDF likewise (robot.model): the file read from beside the scenario */
    {
        char urdf[300], buf[4096];
        FILE *in, *out;
        size_t m;
        assert_int_equal(chdir(cwd), 0);
        snprintf(urdf, sizeof urdf, "%s/arm.urdf", tmp_dir);
        in = fopen("tests/data/urdf/kr6_class.urdf", "rb");
        out = fopen(urdf, "wb");
        assert_non_null(in);
        assert_non_null(out);
        while ((m = fread(buf, 1, sizeof buf, in)) > 0) assert_int_equal(fwrite(buf, 1, m, out), m);
        fclose(in);
        fclose(out);
        assert_int_equal(chdir("/"), 0);
        if (load_text("[robot]\nmodel = arm.urdf\n")) fail_msg("%s", err);
        assert_int_equal(sc.arm.chain.n, 6);
        assert_true(strncmp(sc.robot, tmp_dir, strlen(tmp_dir)) == 0);
        assert_int_equal(chdir(cwd), 0);
        remove(urdf);
    }
    remove(hf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shipped),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_overrides),
        cmocka_unit_test(test_number_rules),
        cmocka_unit_test(test_waypoint_path),
        cmocka_unit_test(test_q0_moves_work_frame),
        cmocka_unit_test(test_q0_last_wins),
        cmocka_unit_test(test_file_beside_scenario),
    };
    return cmocka_run_group_tests(tests, make_tmp, remove_tmp);
}
