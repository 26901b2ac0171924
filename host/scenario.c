/* Scenario file reader: every key is typed and checked against the range where its
 * value means something; an unknown section or key, a bad number, a wrong count or a
 * value out of range is an error naming the file, the line and the key. Positions in
 * files are in the work frame (origin at the TCP at q0, base axes) and stored in base
 * frame. */
#include "scenario.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "csv.h"
#include "err_msg.h"
#include "input_file.h"
#include "params_file.h"
#include "shape.h"
#include "shape_file.h"

/* The scenario's arm, as its maker publishes it (the plants'), with the tool. */
static int arm_chain(const sim_scenario *s, hpfc_chain *c)
{
    *c = s->arm.chain;
    return c->n > 0 ? 0 : -1;
}

/* The arm's number of joints: how many values a joint list of the scenario has. */
static int arm_n(const sim_scenario *s)
{
    return s->arm.chain.n;
}

int sim_scenario_default(sim_scenario *s, char *err, size_t errlen)
{
    hpfc_chain c;
    hpfc_pose tcp;
    int i;
    memset(s, 0, sizeof *s);
    snprintf(s->name, sizeof s->name, "default");
    snprintf(s->robot, sizeof s->robot, "sawyer");
    if (sim_arm_builtin(&s->arm, "sawyer", err, errlen)) return -1;
    s->plant = SIM_PLANT_ODE;
    s->duration = 50.0;
    s->plant_dt = 0.001;
    s->seed = 1;
    (void)hpfc_robot_home_by_name("sawyer", s->q0); /* the paper's q0: one copy, robots.c */
    s->bias_time = 0.1;
    hpfc_params_default(&s->params);
    s->ref = SIM_REF_CIRCLE;
    s->ref_radius = 0.080;
    s->ref_period = 10.0;
    s->ref_phase = 3.14159265358979323846; /* start at the circle's -x point */
    s->ref_yaw = NAN;
    s->ref_width = 0.12;
    s->ref_height = 0.06;
    s->ref_spacing = 0.015;
    s->ref_speed = 0.03;
    s->ref_accel = 0.1;
    s->retract_at = -1.0;
    s->approach_at = -1.0;
    {
        int j;
        for (j = 0; j < HPFC_MAX_DOF; ++j)
            s->soft_lower[j] = s->soft_upper[j] = s->v_max[j] = s->a_max[j] = NAN;
    }
    s->stop_time = 0.3;
    sim_cell_default(&s->cell);
    if (arm_chain(s, &c) || hpfc_kin_fk(&c, s->q0, &tcp) != HPFC_OK) {
        host_msg(err, errlen, "internal: arm model '%s' failed", s->robot);
        return -1;
    }
    for (i = 0; i < 3; ++i) s->tcp0[i] = tcp.p[i];
    /* The plate's offset from the TCP exactly as scene.c writes it (its centre for a TCP
     * at the origin), not a difference of two rounded positions: a file giving the same
     * offset, or a new q0, then puts it where the default does. */
    {
        hpfc_pose origin = tcp;
        for (i = 0; i < 3; ++i) origin.p[i] = 0.0;
        sim_scene_default(&s->scene, &origin);
        for (i = 0; i < 3; ++i) s->target_w[i] = s->scene.target.center[i];
    }
    sim_scene_default(&s->scene, &tcp);
    sim_sensor_default(&s->sensor);
    s->Fz_stop = 100.0;
    s->Fxy_stop = 50.0;
    return 0;
}

/* ---- value parsers ---- */

/* The ranges of docs/scenarios.md. Every position of a file is in the work frame, whose
 * origin is the TCP at q0: the Sawyer's TCP never gets farther than 1.41 m (the sum of
 * its link offsets) from the base, so nothing it can touch lies farther than 2.8 m from
 * there. A box (the target, an obstacle) is at most 2 m a side, about the arm's whole
 * workspace: a bigger one can only bury the tool. */
#define SC_REACH 3.0            /* m, any coordinate of a position or an offset */
#define SC_SIZE_MAX 2.0         /* m, a box's full extent */
#define SC_TURN 6.283185307179586 /* rad, an orientation or a keyframe rotation */
#define SC_TIME_MAX 1e6         /* s, the longest run */
#define SC_BIAS_MAX 1e4         /* N or N m, a sensor offset */
#define SC_RANGE_MAX 1e5        /* N or N m, a sensor channel's range */
#define SC_COM_MAX 1.0          /* m, the tool's centre of mass from the sensor */

/* The list syntax of the params files (hpfc_params_parse_list): exactly want decimal
 * numbers, separated by a comma and/or blanks. */
static int parse_numbers(const char *v, double *out, int want, char *err, size_t errlen)
{
    return hpfc_params_parse_list(v, out, want, err, errlen);
}

/* want numbers, each in [lo, hi]. */
static int nums_in(const char *v, double *x, int want, double lo, double hi, char *err,
                   size_t errlen)
{
    int i;
    if (parse_numbers(v, x, want, err, errlen)) return -1;
    for (i = 0; i < want; ++i)
        if (x[i] < lo || x[i] > hi) {
            if (want == 1) host_msg(err, errlen, "value %g outside [%g, %g]", x[i], lo, hi);
            else host_msg(err, errlen, "item %d, %g, outside [%g, %g]", i + 1, x[i], lo, hi);
            return -1;
        }
    return 0;
}

static int num1(const char *v, double *x, double lo, double hi, char *err, size_t errlen)
{
    return nums_in(v, x, 1, lo, hi, err, errlen);
}

/* One number in (0, hi]. */
static int num_pos(const char *v, double *x, double hi, char *err, size_t errlen)
{
    double y;
    if (parse_numbers(v, &y, 1, err, errlen)) return -1;
    if (!(y > 0.0 && y <= hi)) {
        host_msg(err, errlen, "value %g outside (0, %g]", y, hi);
        return -1;
    }
    *x = y;
    return 0;
}

/* The arm's own joint limits: the plant's, which a soft limit and q0 must lie within. */
static int arm_limits(const sim_scenario *s, int j, double *lo, double *hi)
{
    hpfc_chain c;
    if (arm_chain(s, &c) || j < 0 || j >= c.n) return -1;
    *lo = c.joint[j].lower;
    *hi = c.joint[j].upper;
    return 0;
}

/* ---- sections ---- */

/* A file named v: beside the scenario file being read (s->file_dir) when v is relative,
 * in path[cap]; as given otherwise (absolute, or from --set: the working directory's). A
 * sweep's job runs in its own directory, so a file's neighbour must stay its neighbour.
 * NULL, with err, when the name is too long. */
static const char *beside_file(const sim_scenario *s, const char *v, char *path, size_t cap,
                               char *err, size_t errlen)
{
    if (v[0] == '/' || !s->file_dir[0]) return v;
    if (snprintf(path, cap, "%s/%s", s->file_dir, v) >= (int)cap) {
        host_msg(err, errlen, "'%s' beside the scenario file: the path is longer than %d bytes", v,
                 (int)cap - 1);
        return NULL;
    }
    return path;
}

static int set_body(sim_scenario *s, sim_body *b, const char *key, const char *v, char *err,
                    size_t errlen)
{
    double x[7];
    int i;
    if (!strcmp(key, "center")) {
        if (nums_in(v, x, 3, -SC_REACH, SC_REACH, err, errlen)) return -1;
        double *w = b == &s->scene.target ? s->target_w : s->obst_w[b - s->scene.obst];
        for (i = 0; i < 3; ++i) {
            w[i] = x[i];
            b->center[i] = s->tcp0[i] + x[i];
        }
        return 0;
    }
    if (!strcmp(key, "rpy")) {
        if (nums_in(v, x, 3, -SC_TURN, SC_TURN, err, errlen)) return -1;
        memcpy(b->rpy, x, sizeof b->rpy);
        return 0;
    }
    if (!strcmp(key, "size")) {
        if (parse_numbers(v, x, 3, err, errlen)) return -1;
        for (i = 0; i < 3; ++i)
            if (!(x[i] > 0.0 && x[i] <= SC_SIZE_MAX)) {
                host_msg(err, errlen, "item %d, %g, outside (0, %g] m", i + 1, x[i], SC_SIZE_MAX);
                return -1;
            }
        memcpy(b->size, x, sizeof b->size);
        return 0;
    }
    if (!strcmp(key, "shape")) {
        sim_shape_kind k;
        if (sim_shape_parse(v, &k)) {
            host_msg(err, errlen, "'%s': box, cylinder, sphere, cylinder_inside, heightfield or mesh", v);
            return -1;
        }
        b->shape = k;
        b->hf_nx = b->hf_ny = b->mesh_n = 0; /* a file read for another shape is not this one's */
        return 0;
    }
    if (!strcmp(key, "radius")) return num_pos(v, &b->radius, SC_SIZE_MAX, err, errlen);
    if (!strcmp(key, "length")) return num_pos(v, &b->length, SC_SIZE_MAX, err, errlen);
    if (!strcmp(key, "thickness")) return num_pos(v, &b->thickness, SC_SIZE_MAX, err, errlen);
    if (!strcmp(key, "scale")) return num_pos(v, &b->mesh_scale, 1e3, err, errlen);
    if (!strcmp(key, "file")) {
        /* read now, so that its errors carry this line; the shape says which reader */
        char path[1024];
        if ((v = beside_file(s, v, path, sizeof path, err, errlen)) == NULL) return -1;
        if (b->shape == SIM_SHAPE_HEIGHTFIELD)
            return sim_shape_load_heightfield(&s->scene, b, v, err, errlen);
        if (b->shape == SIM_SHAPE_MESH)
            return sim_shape_load_stl(&s->scene, b, v, b->mesh_scale > 0.0 ? b->mesh_scale : 1.0,
                                      err, errlen);
        host_msg(err, errlen, "a file is read for shape heightfield or mesh: give the shape first");
        return -1;
    }
    if (!strcmp(key, "k")) return num1(v, &b->k, 1.0, 1e8, err, errlen);
    if (!strcmp(key, "d")) return num1(v, &b->d, 0.0, 1e6, err, errlen);
    if (!strcmp(key, "k_rot")) return num1(v, &b->k_rot, 0.0, 1e6, err, errlen);
    if (!strcmp(key, "d_rot")) return num1(v, &b->d_rot, 0.0, 1e4, err, errlen);
    if (!strcmp(key, "mu")) return num1(v, &b->mu, 0.0, 5.0, err, errlen);
    if (!strcmp(key, "t_on")) return num1(v, &b->t_on, -1e300, 1e300, err, errlen);
    if (!strcmp(key, "t_off")) return num1(v, &b->t_off, -1e300, 1e300, err, errlen);
    if (!strcmp(key, "key")) {
        /* t dx dy dz rx ry rz */
        if (parse_numbers(v, x, 7, err, errlen)) return -1;
        if (x[0] < 0.0 || x[0] > SC_TIME_MAX) {
            host_msg(err, errlen, "keyframe time must be in [0, %g] s", SC_TIME_MAX);
            return -1;
        }
        for (i = 1; i < 7; ++i) {
            double lim = i < 4 ? SC_REACH : SC_TURN;
            if (fabs(x[i]) > lim) {
                host_msg(err, errlen, "item %d, %g, outside [%g, %g]", i + 1, x[i], -lim, lim);
                return -1;
            }
        }
        if (sim_motion_add(&b->motion, x[0], &x[1])) {
            host_msg(err, errlen, "too many keyframes (max %d)", SIM_MAX_KEYS);
            return -1;
        }
        return 0;
    }
    host_msg(err, errlen, "unknown key '%s'", key);
    return -1;
}

static sim_body *new_obstacle(sim_scenario *s, char *err, size_t errlen)
{
    sim_body *b;
    double *w;
    if (s->scene.nobst >= SIM_MAX_OBST) {
        host_msg(err, errlen, "too many obstacles (max %d)", SIM_MAX_OBST);
        return NULL;
    }
    w = s->obst_w[s->scene.nobst];
    b = &s->scene.obst[s->scene.nobst++];
    memset(b, 0, sizeof *b);
    /* a rigid part: stiffness of the same order as the target's */
    b->size[0] = b->size[1] = 0.05;
    b->size[2] = 0.06;
    w[0] = w[1] = 0.0;
    w[2] = 0.5 * b->size[2];
    b->center[0] = s->tcp0[0] + w[0];
    b->center[1] = s->tcp0[1] + w[1];
    b->center[2] = s->tcp0[2] + w[2];
    b->k = 10000.0;
    b->d = 50.0;
    b->mu = 0.2;
    b->t_on = -1e300;
    b->t_off = 1e300;
    return b;
}

/* run.q0: the work frame's origin is the TCP at q0, so a new q0 moves it, and with it
 * every position already read (the target, the obstacles, the metrics' obstacle areas,
 * all stored in the base frame); later keys and the paths (relative to tcp0 at run time)
 * follow by themselves, so the order of the keys in a file does not matter. Each is put
 * at the new origin plus its work-frame offset, as when it was read: the result is the
 * same whatever q0s came before (a key holds what its last assignment makes of it). */
static int move_work_frame(sim_scenario *s, const double *q, char *err, size_t errlen)
{
    hpfc_chain c;
    hpfc_pose tcp;
    int i, k;
    if (arm_chain(s, &c) || hpfc_kin_fk(&c, q, &tcp) != HPFC_OK) {
        host_msg(err, errlen, "q0: no TCP pose for these joint angles");
        return -1;
    }
    for (i = 0; i < 3; ++i) {
        s->tcp0[i] = tcp.p[i];
        s->scene.target.center[i] = s->tcp0[i] + s->target_w[i];
        for (k = 0; k < s->scene.nobst; ++k)
            s->scene.obst[k].center[i] = s->tcp0[i] + s->obst_w[k][i];
    }
    for (k = 0; k < s->n_obst_area; ++k)
        for (i = 0; i < 4; ++i) s->obst_area[k][i] = s->tcp0[i % 2] + s->obst_area_w[k][i];
    for (i = 0; i < HPFC_MAX_DOF; ++i) s->q0[i] = i < c.n ? q[i] : 0.0;
    return 0;
}

/* A new arm (robot.model, base, tip) or home (robot.home): its home becomes run.q0 and
 * controller.q0 unless the scenario gives them (in any order: a q0 read before or after
 * keeps its value, and must then fit the new arm), and the work frame moves with q0.
 * On a refusal the scenario keeps its old arm. */
static int take_arm(sim_scenario *s, const sim_arm *a, char *err, size_t errlen)
{
    static sim_arm old;
    const hpfc_chain *c = &a->chain;
    int i;
    if (s->q0_set || s->ctrl_q0_set) {
        if (c->n != arm_n(s)) {
            host_msg(err, errlen, "the arm has %d joints, the scenario's q0 %d: give [robot] before run.q0 "
                     "and controller.q0", c->n, arm_n(s));
            return -1;
        }
    }
    if (s->q0_set)
        for (i = 0; i < c->n; ++i)
            if (s->q0[i] < c->joint[i].lower || s->q0[i] > c->joint[i].upper) {
                host_msg(err, errlen, "run.q0: joint %d, %g rad, outside the %s's limits [%g, %g]", i + 1,
                         s->q0[i], a->name, c->joint[i].lower, c->joint[i].upper);
                return -1;
            }
    old = s->arm;
    s->arm = *a;
    if (move_work_frame(s, s->q0_set ? s->q0 : a->home, err, errlen)) {
        s->arm = old;
        return -1;
    }
    if (!s->ctrl_q0_set)
        for (i = 0; i < HPFC_MAX_DOF; ++i) s->params.q0[i] = i < c->n ? a->home[i] : 0.0;
    for (i = c->n; i < HPFC_MAX_DOF; ++i) s->soft_lower[i] = s->soft_upper[i] = NAN;
    return 0;
}

/* robot.model, base, tip: (re)reads the arm they name. */
static int load_arm(sim_scenario *s, char *err, size_t errlen)
{
    static sim_arm a;
    const size_t L = strlen(s->robot);
    int r;
    if (L > 5 && !strcmp(s->robot + L - 5, ".urdf"))
        r = sim_arm_urdf(&a, s->robot, s->robot_base[0] ? s->robot_base : NULL,
                         s->robot_tip[0] ? s->robot_tip : NULL, err, errlen);
    else if (s->robot_base[0] || s->robot_tip[0]) {
        host_msg(err, errlen, "robot.base and robot.tip name the links of a URDF file, not of '%s'", s->robot);
        return -1;
    } else
        r = sim_arm_builtin(&a, s->robot, err, errlen);
    if (r) return -1;
    if (a.chain.n < 6) {
        host_msg(err, errlen, "%s: %d moving joints; the controller's tasks need 6 or 7", s->robot, a.chain.n);
        return -1;
    }
    if (s->home_set) {
        int i;
        if (a.chain.n != arm_n(s)) {
            host_msg(err, errlen, "the arm has %d joints, robot.home %d: give robot.model before robot.home",
                     a.chain.n, arm_n(s));
            return -1;
        }
        for (i = 0; i < HPFC_MAX_DOF; ++i) a.home[i] = s->arm.home[i];
    }
    return take_arm(s, &a, err, errlen);
}

int sim_scenario_set_arm(sim_scenario *s, const char *model, const char *base, const char *tip,
                         char *err, size_t errlen)
{
    static char keep[3][256];
    if (strlen(model) >= sizeof s->robot || strlen(base) >= sizeof s->robot_base ||
        strlen(tip) >= sizeof s->robot_tip || !model[0]) {
        host_msg(err, errlen, "an empty or too long model, base or tip");
        return -1;
    }
    memcpy(keep[0], s->robot, sizeof keep[0]);
    snprintf(keep[1], sizeof keep[1], "%s", s->robot_base);
    snprintf(keep[2], sizeof keep[2], "%s", s->robot_tip);
    snprintf(s->robot, sizeof s->robot, "%s", model);
    snprintf(s->robot_base, sizeof s->robot_base, "%s", base);
    snprintf(s->robot_tip, sizeof s->robot_tip, "%s", tip);
    if (load_arm(s, err, errlen)) {
        memcpy(s->robot, keep[0], sizeof s->robot);
        memcpy(s->robot_base, keep[1], sizeof s->robot_base);
        memcpy(s->robot_tip, keep[2], sizeof s->robot_tip);
        return -1;
    }
    return 0;
}

static int set_robot(sim_scenario *s, const char *key, const char *v, char *err, size_t errlen)
{
    char *dst;
    size_t cap, L = strlen(v);
    char keep[256], path[256];
    if (!strcmp(key, "model") && L > 5 && !strcmp(v + L - 5, ".urdf") &&
        (v = beside_file(s, v, path, sizeof path, err, errlen)) == NULL)
        return -1;
    if (!strcmp(key, "model")) { dst = s->robot; cap = sizeof s->robot; }
    else if (!strcmp(key, "base")) { dst = s->robot_base; cap = sizeof s->robot_base; }
    else if (!strcmp(key, "tip")) { dst = s->robot_tip; cap = sizeof s->robot_tip; }
    else if (!strcmp(key, "home")) {
        static sim_arm a;
        double q[HPFC_MAX_DOF];
        const hpfc_chain *c = &s->arm.chain;
        int i;
        if (nums_in(v, q, c->n, -SC_TURN * 2.0, SC_TURN * 2.0, err, errlen)) return -1;
        for (i = 0; i < c->n; ++i)
            if (q[i] < c->joint[i].lower || q[i] > c->joint[i].upper) {
                host_msg(err, errlen, "joint %d, %g rad, outside the %s's limits [%g, %g]", i + 1,
                         q[i], s->arm.name, c->joint[i].lower, c->joint[i].upper);
                return -1;
            }
        a = s->arm;
        for (i = 0; i < HPFC_MAX_DOF; ++i) a.home[i] = i < c->n ? q[i] : 0.0;
        if (take_arm(s, &a, err, errlen)) return -1;
        s->home_set = 1;
        return 0;
    } else {
        host_msg(err, errlen, "unknown key '%s' in [robot]", key);
        return -1;
    }
    if (strlen(v) >= cap || strlen(dst) >= sizeof keep) {
        host_msg(err, errlen, "longer than %d bytes", (int)cap - 1);
        return -1;
    }
    memcpy(keep, dst, strlen(dst) + 1);
    memcpy(dst, v, strlen(v) + 1);
    /* a base named before the file is read with it */
    if (strcmp(key, "model") && !s->robot[0]) return 0;
    if (load_arm(s, err, errlen)) {
        memcpy(dst, keep, strlen(keep) + 1);
        return -1;
    }
    return 0;
}

/* One value for every joint, or one per joint; each in [lo, hi]. */
static int joint_values(const char *v, int n, double *out, double lo, double hi, char *err,
                        size_t errlen)
{
    double x[HPFC_MAX_DOF];
    int i;
    if (!nums_in(v, x, n, lo, hi, err, errlen)) {
        for (i = 0; i < n; ++i) out[i] = x[i];
        return 0;
    }
    if (nums_in(v, x, 1, lo, hi, err, errlen)) {
        host_msg(err, errlen, "one number for every joint or %d, each in [%g, %g], not '%s'", n, lo, hi, v);
        return -1;
    }
    for (i = 0; i < n; ++i) out[i] = x[0];
    return 0;
}

static int set_key(sim_scenario *s, const char *sec, int obst_index, const char *key,
                   const char *v, char *err, size_t errlen)
{
    double x[6];
    int i;
    if (!strcmp(sec, "run")) {
        if (!strcmp(key, "name")) {
            /* cut, it would be another name (and possibly half a UTF-8 character) */
            if (strlen(v) >= sizeof s->name) {
                host_msg(err, errlen, "longer than %d bytes", (int)sizeof s->name - 1);
                return -1;
            }
            snprintf(s->name, sizeof s->name, "%s", v);
            return 0;
        }
        if (!strcmp(key, "plant")) {
            if (!strcmp(v, "ode")) s->plant = SIM_PLANT_ODE;
            else if (!strcmp(v, "cvode")) s->plant = SIM_PLANT_CVODE;
            else {
                host_msg(err, errlen, "plant must be ode or cvode, not '%s'", v);
                return -1;
            }
            return 0;
        }
        if (!strcmp(key, "duration")) return num1(v, &s->duration, 1e-3, 1e6, err, errlen);
        if (!strcmp(key, "Ts")) return num1(v, &s->params.Ts, 1e-4, 1.0, err, errlen);
        if (!strcmp(key, "plant_dt")) return num1(v, &s->plant_dt, 1e-5, 0.1, err, errlen);
        if (!strcmp(key, "bias_time")) return num1(v, &s->bias_time, 0.0, 10.0, err, errlen);
        if (!strcmp(key, "seed")) {
            double d;
            if (num1(v, &d, 0.0, 4294967295.0, err, errlen)) return -1;
            if (d != floor(d)) {
                host_msg(err, errlen, "seed must be a whole number");
                return -1;
            }
            s->seed = (unsigned long long)d;
            return 0;
        }
        if (!strcmp(key, "q0")) {
            double q[HPFC_MAX_DOF], lo, hi;
            if (parse_numbers(v, q, arm_n(s), err, errlen)) return -1;
            /* the plant starts there: outside the arm's limits it cannot */
            for (i = 0; i < arm_n(s); ++i)
                if (arm_limits(s, i, &lo, &hi) || q[i] < lo || q[i] > hi) {
                    host_msg(err, errlen, "joint %d, %g rad, outside the arm's limits [%g, %g]",
                             i + 1, q[i], lo, hi);
                    return -1;
                }
            if (move_work_frame(s, q, err, errlen)) return -1;
            s->q0_set = 1;
            return 0;
        }
    } else if (!strcmp(sec, "robot")) {
        return set_robot(s, key, v, err, errlen);
    } else if (!strcmp(sec, "limits")) {
        if (!strcmp(key, "v_max")) return joint_values(v, arm_n(s), s->v_max, 1e-3, 100.0, err, errlen);
        if (!strcmp(key, "a_max")) return joint_values(v, arm_n(s), s->a_max, 1e-3, 1000.0, err, errlen);
        if (!strcmp(key, "stop_time")) return num1(v, &s->stop_time, 0.01, 60.0, err, errlen);
    } else if (!strcmp(sec, "port") || !strcmp(sec, "watchdog")) {
        return sim_cell_set_key(&s->cell, sec, key, v, err, errlen);
    } else if (!strcmp(sec, "controller")) {
        const char *k = key;
        if (!strcmp(key, "eq")) k = "eq_mode";
        if (!strcmp(key, "in")) k = "in_mode";
        if (hpfc_params_set_kv(&s->params, arm_n(s), k, v, err, errlen)) return -1;
        if (!strcmp(k, "q0")) s->ctrl_q0_set = 1;
        return 0;
    } else if (!strcmp(sec, "reference")) {
        if (!strcmp(key, "type")) {
            if (!strcmp(v, "circle")) s->ref = SIM_REF_CIRCLE;
            else if (!strcmp(v, "fixed")) s->ref = SIM_REF_FIXED;
            else if (!strcmp(v, "raster")) s->ref = SIM_REF_RASTER;
            else if (!strcmp(v, "waypoints")) s->ref = SIM_REF_WAYPOINTS;
            else if (!strcmp(v, "spiral")) s->ref = SIM_REF_SPIRAL;
            else {
                host_msg(err, errlen, "reference type must be circle, fixed, raster, waypoints or spiral, not '%s'", v);
                return -1;
            }
            return 0;
        }
        if (!strcmp(key, "radius")) return num1(v, &s->ref_radius, 0.0, 1.0, err, errlen);
        if (!strcmp(key, "width")) return num1(v, &s->ref_width, 1e-4, 2.0, err, errlen);
        if (!strcmp(key, "height")) return num1(v, &s->ref_height, 0.0, 2.0, err, errlen);
        if (!strcmp(key, "spacing")) return num1(v, &s->ref_spacing, 1e-4, 1.0, err, errlen);
        if (!strcmp(key, "speed")) return num1(v, &s->ref_speed, 1e-4, 1.0, err, errlen);
        if (!strcmp(key, "accel")) return num1(v, &s->ref_accel, 1e-4, 10.0, err, errlen);
        if (!strcmp(key, "point")) {
            if (s->n_way >= SIM_MAX_WAYPOINTS) {
                host_msg(err, errlen, "too many points (max %d)", SIM_MAX_WAYPOINTS);
                return -1;
            }
            if (nums_in(v, s->way[s->n_way], 2, -SC_REACH, SC_REACH, err, errlen)) return -1;
            s->n_way++;
            return 0;
        }
        if (!strcmp(key, "frame")) {
            if (!strcmp(v, "part")) s->ref_on_part = 1;
            else if (!strcmp(v, "work")) s->ref_on_part = 0;
            else {
                host_msg(err, errlen, "reference frame must be work or part, not '%s'", v);
                return -1;
            }
            return 0;
        }
        if (!strcmp(key, "start")) {
            if (!strcmp(v, "contact")) s->ref_on_contact = 1;
            else if (!strcmp(v, "0")) s->ref_on_contact = 0;
            else {
                host_msg(err, errlen, "reference start must be 0 or contact, not '%s'", v);
                return -1;
            }
            return 0;
        }
        if (!strcmp(key, "period")) return num1(v, &s->ref_period, 0.1, 1e6, err, errlen);
        if (!strcmp(key, "phase")) return num1(v, &s->ref_phase, -100.0, 100.0, err, errlen);
        if (!strcmp(key, "center")) {
            if (nums_in(v, x, 2, -SC_REACH, SC_REACH, err, errlen)) return -1;
            s->ref_center[0] = x[0];
            s->ref_center[1] = x[1];
            s->ref_center_set = 1;
            return 0;
        }
        if (!strcmp(key, "yaw")) {
            if (!strcmp(v, "initial")) {
                s->ref_yaw = NAN;
                return 0;
            }
            return num1(v, &s->ref_yaw, -10.0, 10.0, err, errlen);
        }
    } else if (!strcmp(sec, "target")) {
        return set_body(s, &s->scene.target, key, v, err, errlen);
    } else if (!strcmp(sec, "obstacle")) {
        if (obst_index < 0 || obst_index >= s->scene.nobst) {
            host_msg(err, errlen, "no obstacle %d", obst_index + 1);
            return -1;
        }
        return set_body(s, &s->scene.obst[obst_index], key, v, err, errlen);
    } else if (!strcmp(sec, "plant")) {
        if (!strcmp(key, "tool_mass")) return num1(v, &s->scene.tool_mass, 1e-3, 20.0, err, errlen);
        if (!strcmp(key, "tool_radius")) return num1(v, &s->scene.tool_radius, 1e-3, 0.5, err, errlen);
        if (!strcmp(key, "tool_length")) return num1(v, &s->scene.tool_length, 1e-3, 0.5, err, errlen);
        if (!strcmp(key, "gravity")) return num1(v, &s->scene.gravity, 0.0, 20.0, err, errlen);
        if (!strcmp(key, "servo_tau")) return num1(v, &s->scene.servo_tau, 1e-4, 1.0, err, errlen);
        if (!strcmp(key, "dist_amp")) return num1(v, &s->scene.dist_amp, 0.0, 100.0, err, errlen);
        if (!strcmp(key, "dist_freq")) return num1(v, &s->scene.dist_freq, 0.0, 100.0, err, errlen);
        if (!strcmp(key, "v_slip")) return num1(v, &s->scene.v_slip, 1e-6, 1.0, err, errlen);
    } else if (!strcmp(sec, "sensor")) {
        if (!strcmp(key, "noise_F") || !strcmp(key, "noise_T") || !strcmp(key, "resolution_F") ||
            !strcmp(key, "resolution_T")) {
            double d;
            double *arr = key[0] == 'n' ? s->sensor.noise : s->sensor.resolution;
            int off = key[strlen(key) - 1] == 'F' ? 0 : 3;
            if (num1(v, &d, 0.0, 100.0, err, errlen)) return -1;
            for (i = 0; i < 3; ++i) arr[off + i] = d;
            return 0;
        }
        if (!strcmp(key, "bias")) {
            if (nums_in(v, x, 6, -SC_BIAS_MAX, SC_BIAS_MAX, err, errlen)) return -1;
            for (i = 0; i < 6; ++i) s->sensor.bias[i] = x[i];
            return 0;
        }
        if (!strcmp(key, "range")) {
            if (nums_in(v, x, 6, 0.0, SC_RANGE_MAX, err, errlen)) return -1;
            for (i = 0; i < 6; ++i) s->sensor.range[i] = x[i];
            return 0;
        }
        if (!strcmp(key, "wc_hz")) return num1(v, &s->sensor.wc_hz, 0.0, 1e5, err, errlen);
        if (!strcmp(key, "rate_hz")) return num1(v, &s->sensor.rate_hz, 1.0, 1e5, err, errlen);
    } else if (!strcmp(sec, "metrics")) {
        if (!strcmp(key, "obstacle_area")) {
            double *a, *w;
            if (nums_in(v, x, 4, -SC_REACH, SC_REACH, err, errlen)) return -1;
            if (s->n_obst_area >= SIM_MAX_OBST) {
                host_msg(err, errlen, "too many obstacle areas (max %d)", SIM_MAX_OBST);
                return -1;
            }
            w = s->obst_area_w[s->n_obst_area];
            a = s->obst_area[s->n_obst_area++];
            w[0] = fmin(x[0], x[2]);
            w[1] = fmin(x[1], x[3]);
            w[2] = fmax(x[0], x[2]);
            w[3] = fmax(x[1], x[3]);
            for (i = 0; i < 4; ++i) a[i] = s->tcp0[i % 2] + w[i];
            return 0;
        }
    } else if (!strcmp(sec, "payload")) {
        if (!strcmp(key, "compensate")) {
            double d;
            if (parse_numbers(v, &d, 1, err, errlen)) return -1;
            if (d != 0.0 && d != 1.0) {
                host_msg(err, errlen, "must be 0 or 1, not %g", d);
                return -1;
            }
            s->payload_comp = d != 0.0;
            return 0;
        }
        if (!strcmp(key, "mass")) return num1(v, &s->payload.mass, 0.0, 50.0, err, errlen);
        if (!strcmp(key, "com")) {
            if (nums_in(v, x, 3, -SC_COM_MAX, SC_COM_MAX, err, errlen)) return -1;
            memcpy(s->payload.com, x, sizeof s->payload.com);
            return 0;
        }
    } else if (!strcmp(sec, "mode")) {
        if (!strcmp(key, "retract_at")) return num1(v, &s->retract_at, 0.0, 1e6, err, errlen);
        if (!strcmp(key, "approach_at")) return num1(v, &s->approach_at, 0.0, 1e6, err, errlen);
    } else if (!strcmp(sec, "joints")) {
        /* "J VALUE": joint J (1-based) of the controller's chain gets this limit */
        if (!strcmp(key, "soft_lower") || !strcmp(key, "soft_upper")) {
            int j;
            double lo, hi;
            if (parse_numbers(v, x, 2, err, errlen)) return -1;
            if (!(x[0] >= 1.0 && x[0] <= (double)arm_n(s)) || x[0] != floor(x[0])) {
                host_msg(err, errlen, "joint must be 1..%d, not %g", arm_n(s), x[0]);
                return -1;
            }
            j = (int)x[0];
            /* tighter limits for the controller: the arm's own are the outer bound */
            if (arm_limits(s, j - 1, &lo, &hi) || x[1] < lo || x[1] > hi) {
                host_msg(err, errlen, "joint %d, %g rad, outside the arm's limits [%g, %g]", j, x[1], lo, hi);
                return -1;
            }
            if (!strcmp(key, "soft_lower")) s->soft_lower[j - 1] = x[1];
            else s->soft_upper[j - 1] = x[1];
            return 0;
        }
    } else if (!strcmp(sec, "safety")) {
        if (!strcmp(key, "Fz_stop")) return num1(v, &s->Fz_stop, 1.0, 1e4, err, errlen);
        if (!strcmp(key, "Fxy_stop")) return num1(v, &s->Fxy_stop, 1.0, 1e4, err, errlen);
    } else {
        host_msg(err, errlen, "unknown section '%s'", sec);
        return -1;
    }
    host_msg(err, errlen, "unknown key '%s' in [%s]", key, sec);
    return -1;
}

/* "section.key: message" for a file's line (a --set quotes its whole assignment). The
 * params reader's messages already start with the key's name: those of [controller]
 * get the section only. "unknown key/section" messages name what they refuse. */
static void key_msg(char *out, size_t n, const char *sec, const char *key, const char *e)
{
    size_t kl = strlen(key);
    if (!strncmp(e, "unknown ", 8)) host_msg(out, n, "%s", e);
    else if (!strcmp(sec, "controller") && !strncmp(e, key, kl) && e[kl] == ':') host_msg(out, n, "%s.%s", sec, e);
    else host_msg(out, n, "%s.%s: %s", sec, key, e);
}

static char *trim(char *p)
{
    char *e;
    while (*p == ' ' || *p == '\t') ++p;
    e = p + strlen(p);
    while (e > p && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r' || e[-1] == '\n')) *--e = 0;
    return p;
}

/* The directory of a scenario file's path, for the files it names ("." for a bare name). */
static int set_file_dir(sim_scenario *s, const char *path)
{
    const char *slash = strrchr(path, '/');
    size_t len = slash == NULL ? 1 : slash == path ? 1 : (size_t)(slash - path);
    if (len >= sizeof s->file_dir) return -1;
    if (slash == NULL)
        memcpy(s->file_dir, ".", 2);
    else if (slash == path)
        memcpy(s->file_dir, "/", 2);
    else {
        memcpy(s->file_dir, path, len);
        s->file_dir[len] = 0;
    }
    return 0;
}

static int load_file(sim_scenario *s, const char *path, char *err, size_t errlen);

int sim_scenario_load(sim_scenario *s, const char *path, char *err, size_t errlen)
{
    int rc = load_file(s, path, err, errlen);
    /* what --set names later is the working directory's; all of it, so that a scenario
     * read from a file compares equal to the same keys given by --set */
    memset(s->file_dir, 0, sizeof s->file_dir);
    return rc;
}

static int load_file(sim_scenario *s, const char *path, char *err, size_t errlen)
{
    FILE *fp = input_file_open(path, "r", err, errlen);
    char line[1024], sec[32] = "";
    int lineno = 0, obst = -1;
    char e[256];
    if (!fp) return -1;
    if (set_file_dir(s, path)) {
        host_msg(err, errlen, "%s: the directory's name is too long", path);
        fclose(fp);
        return -1;
    }
    for (;;) {
        /* Not fgets: a NUL byte would silently cut the line short (csv.h refuses it). */
        csv_result lr = csv_read_line(fp, line, sizeof line, NULL);
        char *p, *eq, *hash;
        if (lr == CSV_EOF) break;
        ++lineno;
        if (lr != CSV_OK) {
            host_msg(err, errlen, "%s:%d: %s", path, lineno,
                     lr == CSV_E_LONG ? "line too long" : csv_result_str(lr));
            fclose(fp);
            return -1;
        }
        /* an editor's byte order mark, as the CSV and params readers take it */
        p = lineno == 1 ? csv_skip_bom(line) : line;
        hash = strchr(p, '#');
        if (hash) *hash = 0;
        p = trim(p);
        if (!*p) continue;
        if (*p == '[') {
            char *close = strchr(p, ']');
            if (!close || close[1] != 0 || close - p - 1 <= 0 || close - p - 1 >= (long)sizeof sec) {
                host_msg(err, errlen, "%s:%d: bad section header", path, lineno);
                fclose(fp);
                return -1;
            }
            *close = 0;
            snprintf(sec, sizeof sec, "%s", trim(p + 1));
            if (!strcmp(sec, "obstacle")) {
                if (!new_obstacle(s, e, sizeof e)) {
                    host_msg(err, errlen, "%s:%d: %s", path, lineno, e);
                    fclose(fp);
                    return -1;
                }
                obst = s->scene.nobst - 1;
            } else if (strcmp(sec, "run") && strcmp(sec, "controller") && strcmp(sec, "reference") &&
                       strcmp(sec, "target") && strcmp(sec, "plant") && strcmp(sec, "sensor") &&
                       strcmp(sec, "metrics") && strcmp(sec, "safety") && strcmp(sec, "payload") &&
                       strcmp(sec, "mode") && strcmp(sec, "joints") && strcmp(sec, "robot") &&
                       strcmp(sec, "limits") && strcmp(sec, "port") && strcmp(sec, "watchdog")) {
                host_msg(err, errlen, "%s:%d: unknown section [%s]", path, lineno, sec);
                fclose(fp);
                return -1;
            }
            continue;
        }
        eq = strchr(p, '=');
        if (!eq) {
            host_msg(err, errlen, "%s:%d: expected 'key = value'", path, lineno);
            fclose(fp);
            return -1;
        }
        if (!sec[0]) {
            host_msg(err, errlen, "%s:%d: key before any [section]", path, lineno);
            fclose(fp);
            return -1;
        }
        *eq = 0;
        p = trim(p);
        if (set_key(s, sec, obst, p, trim(eq + 1), e, sizeof e)) {
            char ke[320];
            key_msg(ke, sizeof ke, sec, p, e);
            host_msg(err, errlen, "%s:%d: %s", path, lineno, ke);
            fclose(fp);
            return -1;
        }
    }
    if (ferror(fp)) {
        host_msg(err, errlen, "%s: read error", path);
        fclose(fp);
        return -1;
    }
    fclose(fp);
    return 0;
}

int sim_scenario_set(sim_scenario *s, const char *assignment, char *err, size_t errlen)
{
    char buf[512], *dot, *eq, *sec, *key;
    int idx = -1;
    char e[256];
    if (strlen(assignment) >= sizeof buf) {
        host_msg(err, errlen, "--set value too long");
        return -1;
    }
    snprintf(buf, sizeof buf, "%s", assignment);
    eq = strchr(buf, '=');
    dot = strchr(buf, '.');
    if (!eq || !dot || dot > eq) {
        host_msg(err, errlen, "--set wants section.key=value, got '%s'", assignment);
        return -1;
    }
    *eq = 0;
    *dot = 0;
    sec = trim(buf);
    key = trim(dot + 1);
    if (!strncmp(sec, "obstacle", 8) && sec[8]) {
        char *end;
        long k = strtol(sec + 8, &end, 10);
        if (*end || k < 1) {
            host_msg(err, errlen, "--set: obstacle index must be 1.., got '%s'", sec);
            return -1;
        }
        idx = (int)k - 1;
        sec[8] = 0;
    } else if (!strcmp(sec, "obstacle")) {
        idx = 0;
    }
    if (set_key(s, sec, idx, key, trim(eq + 1), e, sizeof e)) {
        host_msg(err, errlen, "--set %s: %s", assignment, e);
        return -1;
    }
    return 0;
}

int sim_scenario_check(const sim_scenario *s, char *err, size_t errlen)
{
    double ratio;
    const char *bad = NULL;
    if (hpfc_params_validate(&s->params, arm_n(s), &bad) != HPFC_OK) {
        host_msg(err, errlen, "controller parameter '%s' is invalid", bad ? bad : "?");
        return -1;
    }
    ratio = s->params.Ts / s->plant_dt;
    if (fabs(ratio - floor(ratio + 0.5)) > 1e-9 || ratio < 1.0) {
        host_msg(err, errlen, "plant_dt (%g s) must divide Ts (%g s)", s->plant_dt, s->params.Ts);
        return -1;
    }
    {
        /* The controller's limits: a soft one where given, the arm's elsewhere. They must
         * leave a range, and q0 must lie within them as far as hpfc_step accepts
         * (q_margin), or the first period is refused as a controller fault. */
        int j;
        for (j = 0; j < arm_n(s); ++j) {
            double lo, hi;
            if (arm_limits(s, j, &lo, &hi)) {
                host_msg(err, errlen, "internal: arm model '%s' failed", s->robot);
                return -1;
            }
            if (!isnan(s->soft_lower[j])) lo = s->soft_lower[j];
            if (!isnan(s->soft_upper[j])) hi = s->soft_upper[j];
            if (!(lo < hi)) {
                host_msg(err, errlen, "joint %d: the lower limit (%g rad) must be below the upper (%g rad) "
                         "(joints.soft_lower, soft_upper, the arm's limits)", j + 1, lo, hi);
                return -1;
            }
            if (s->q0[j] < lo - s->params.q_margin || s->q0[j] > hi + s->params.q_margin) {
                host_msg(err, errlen,
                         "run.q0: joint %d at %g rad is outside the controller's limits "
                         "[%g, %g] (joints.soft_lower, soft_upper) by more than q_margin %g", j + 1,
                         s->q0[j], lo, hi, s->params.q_margin);
                return -1;
            }
        }
    }
    {
        /* The parameters that must agree with the arm the controller is given (its soft
         * limits): hpfc_init would refuse them after the run had been set up. */
        hpfc_chain a, c;
        int j;
        if (sim_scenario_arm(s, &a, &c, err, errlen)) return -1;
        for (j = 0; j < a.n; ++j)
            if (s->v_max[j] > a.joint[j].vel_max) {
                /* the guard is the last bound before the drives: never above the maker's */
                host_msg(err, errlen, "limits.v_max: joint %d, %g rad/s, above the arm's %g rad/s", j + 1,
                         s->v_max[j], a.joint[j].vel_max);
                return -1;
            }
        if (hpfc_params_validate_chain(&s->params, &c, &bad) != HPFC_OK) {
            host_msg(err, errlen, "controller parameter '%s' does not fit the arm's limits (joints.soft_lower, "
                     "soft_upper; controller.q0 must lie jl_margin inside them)", bad ? bad : "?");
            return -1;
        }
    }
    if (s->ref == SIM_REF_SPIRAL && !(s->ref_radius > s->ref_spacing)) {
        host_msg(err, errlen, "spiral radius (%g m) must exceed its spacing (%g m)", s->ref_radius,
                 s->ref_spacing);
        return -1;
    }
    if (s->ref == SIM_REF_WAYPOINTS && s->n_way < 1) {
        host_msg(err, errlen, "reference type waypoints needs at least one 'point = x y'");
        return -1;
    }
    if (s->ref == SIM_REF_RASTER && s->ref_height / s->ref_spacing > SIM_MAX_WAYPOINTS / 2 - 2) {
        host_msg(err, errlen, "raster has more than %d lines", SIM_MAX_WAYPOINTS / 2 - 2);
        return -1;
    }
    {
        /* a curved or freeform part needs its dimensions or its file */
        int j;
        for (j = 0; j <= s->scene.nobst; ++j) {
            const sim_body *b = j == 0 ? &s->scene.target : &s->scene.obst[j - 1];
            if (!sim_shape_valid(&s->scene, b)) {
                char who[32];
                if (j == 0) snprintf(who, sizeof who, "target");
                else snprintf(who, sizeof who, "obstacle %d", j);
                host_msg(err, errlen, "%s: shape %s needs %s", who, sim_shape_name(b->shape),
                         b->shape == SIM_SHAPE_HEIGHTFIELD || b->shape == SIM_SHAPE_MESH
                             ? "its file"
                             : b->shape == SIM_SHAPE_SPHERE ? "a radius"
                             : b->shape == SIM_SHAPE_CYLINDER ? "a radius and a length"
                                                              : "a radius, a length and a thickness");
                return -1;
            }
        }
    }
    if (s->duration < s->params.Ts) {
        host_msg(err, errlen, "duration shorter than one period");
        return -1;
    }
    return 0;
}

int sim_scenario_arm(const sim_scenario *s, hpfc_chain *arm, hpfc_chain *ctrl, char *err,
                     size_t errlen)
{
    hpfc_chain c;
    int j;
    if (arm_chain(s, &c)) {
        host_msg(err, errlen, "robot.model '%s': no arm", s->robot);
        return -1;
    }
    if (arm) *arm = c;
    if (ctrl) {
        /* the controller may be given tighter (software) joint limits than the arm has */
        for (j = 0; j < c.n; ++j) {
            if (!isnan(s->soft_lower[j])) c.joint[j].lower = s->soft_lower[j];
            if (!isnan(s->soft_upper[j])) c.joint[j].upper = s->soft_upper[j];
        }
        *ctrl = c;
    }
    return 0;
}

/* A time of the scenario's clock on the plant's (the infinities of "always" stay). */
static double plant_time(double t, double offset)
{
    return fabs(t) >= 1e299 ? t : t + offset;
}

static void shift_body(sim_body *b, double offset)
{
    int k;
    b->t_on = plant_time(b->t_on, offset);
    b->t_off = plant_time(b->t_off, offset);
    for (k = 0; k < b->motion.nkeys; ++k) b->motion.key[k].t += offset;
}

void sim_scenario_plant_scene(const sim_scenario *s, sim_scene *out)
{
    int i;
    *out = s->scene;
    shift_body(&out->target, s->bias_time);
    for (i = 0; i < out->nobst; ++i) shift_body(&out->obst[i], s->bias_time);
}
