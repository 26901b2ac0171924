/* The sim loop of hpfc-sim (see simloop.h): the real-time loop's cycle (port/rtloop.c,
 * the one hpfc-run runs on a robot) over the in-process simulated port on a virtual
 * clock. An observer of each cycle writes the log and the metrics; it drives nothing. */
#include "simloop.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "job.h"
#include "output.h"
#include "port_sim.h"
#include "rt_setup.h"
#include "rtloop.h"
#include "shape.h"

/* The ramp of a controlled stop at the end of a run or on a fault, s: hpfc-run's. */

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The virtual clock of the sim port and the loop, ns; advanced one period per cycle. */
static uint64_t vclock;
static uint64_t vnow(void) { return vclock; }
#define VCLOCK_ORIGIN 1000000000u

static void log_header(FILE *f, int n)
{
    int i;
    fprintf(f, "t");
    for (i = 0; i < n; ++i) fprintf(f, ",q%d", i);
    for (i = 0; i < n; ++i) fprintf(f, ",qd%d", i);
    fprintf(f, ",Fx,Fy,Fz,Ta,Tb,Tc");
    fprintf(f, ",ref_x,ref_y,ref_z,ref_rx,ref_ry,ref_rz");
    fprintf(f, ",ref_vx,ref_vy,ref_vz,ref_wx,ref_wy,ref_wz");
    fprintf(f, ",ref_ax,ref_ay,ref_az,ref_dwx,ref_dwy,ref_dwz");
    for (i = 0; i < n; ++i) fprintf(f, ",qdd%d", i);
    for (i = 0; i < n; ++i) fprintf(f, ",qd_cmd%d", i);
    fprintf(f, ",raw_Fx,raw_Fy,raw_Fz,raw_Tx,raw_Ty,raw_Tz");
    fprintf(f, ",fFx,fFy,fFz,fTa,fTb,fTc");
    fprintf(f, ",sigma_z,sigma_a,sigma_b,phi_z,phi_a,phi_b,sigma_in,phi_in,in_active");
    fprintf(f, ",tcp_x,tcp_y,tcp_z,tcp_rx,tcp_ry,tcp_rz,true_Fx,true_Fy,true_Fz");
    fprintf(f, ",target_contact,obstacle_contact,status,mode,events,limit_flags,jl_mask,track_err,normal_angle");
    fprintf(f, ",sup_index,sup_scale,sup_judged,sup_events,rank1,rank2,s1_min,s2_min,alpha2\n");
}

static void put6(FILE *f, const double *x)
{
    int i;
    for (i = 0; i < 6; ++i) fprintf(f, ",%.9g", x[i]);
}

/* What the schedule and the observer share for one run. */
typedef struct {
    const sim_scenario *sc;
    sim_job job;                   /* the reference and the [mode] requests */
    const sim_port *sp;
    const hpfc_chain *cchain;      /* the controller's chain (its soft limits) */
    const hpfc_chain *achain;      /* the simulated arm's own (the truth) */
    FILE *log;
    int progress;
    sim_result *r;
    metrics *mt;
    const hpfc_sup *sup;           /* the supervisor when on, else NULL */
    int oom, had_contact, prev_contact, periods;
    double t_touch, prev_p[3], progress_next;
    double last_Fz, last_Fxy;      /* the measured forces of the last period */
    double sum_angle;              /* tool axis against the true normal, deg, summed */
    int n_angle;
    double err, angle;             /* this period's tracking error (m) and normal angle */
} sim_ctx;

/* Events, touch, approach speed and limits of one period that ran. */
static void observe_modes(sim_ctx *x, double t, const hpfc_input *in, const hpfc_output *out)
{
    sim_result *r = x->r;
    const int n = x->cchain->n;
    int i;
    if (sim_job_observe(&x->job, t, out)) x->t_touch = t;
    r->t_first_contact = x->job.t_first_contact;
    r->ev_contact += (out->events & HPFC_EV_CONTACT) != 0;
    r->ev_lost += (out->events & HPFC_EV_LOST) != 0;
    r->ev_no_surface += (out->events & HPFC_EV_NO_SURFACE) != 0;
    r->ev_retracted += (out->events & HPFC_EV_RETRACTED) != 0;
    if (t - x->t_touch <= 3.0 && out->wrench_f[2] > r->max_Fz_touch) r->max_Fz_touch = out->wrench_f[2];
    if (out->mode == HPFC_MODE_APPROACH && x->periods > 0) {
        double v = 0.0;
        for (i = 0; i < 3; ++i) v += (out->tcp.p[i] - x->prev_p[i]) * out->tcp.R[i][2];
        v /= x->sc->params.Ts;
        if (v > r->max_v_approach) r->max_v_approach = v;
    }
    for (i = 0; i < 3; ++i) x->prev_p[i] = out->tcp.p[i];
    for (i = 0; i < n; ++i) {
        double ex = fmax(in->q[i] - x->cchain->joint[i].upper, x->cchain->joint[i].lower - in->q[i]);
        if (fabs(out->qdd_c[i]) > r->max_abs_qdd) r->max_abs_qdd = fabs(out->qdd_c[i]);
        if (ex > r->max_limit_excess) r->max_limit_excess = ex;
    }
    r->jl_periods += out->jl_rows > 0;
    r->scaled_periods += (out->limit_flags & (HPFC_LIM_SCALED_2 | HPFC_LIM_SCALED_3)) != 0;
    r->final_mode = out->mode;
}

/* The tracking error, m. On a flat part the paper's: the reference point's distance
 * from the TCP in the base frame's xy. With the path on the part (reference.frame =
 * part) the error's component in the tangent plane at the reference point, whose normal
 * is the reference tool axis: the distance along the surface to first order (the chord
 * and the arc differ by e^3/(24 R^2), 2e-8 mm for 1 mm on a 100 mm radius), and, unlike
 * xy, blind to the tool's press into the part and not shrunk where the part is steep. */
static double track_error(const sim_scenario *sc, const hpfc_input *in, const hpfc_output *out)
{
    double e[3], en = 0.0;
    int i;
    for (i = 0; i < 3; ++i) e[i] = in->ref.pose.p[i] - out->tcp.p[i];
    if (!sc->ref_on_part) return hypot(e[0], e[1]);
    for (i = 0; i < 3; ++i) en += e[i] * in->ref.pose.R[i][2];
    for (i = 0; i < 3; ++i) e[i] -= en * in->ref.pose.R[i][2];
    return sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
}

/* The angle, deg, between the true tool axis (the arm's forward kinematics at the
 * plant's joints) and the true inward surface normal of the target under the TCP (for a
 * box, its top face's). -1 when there is no target then or the TCP's foot is off it. */
static double normal_angle(const sim_ctx *x, const hpfc_pose *tcp)
{
    const sim_scene *s = &x->sp->scene;
    const sim_plant_state *ps = &x->sp->ps;
    hpfc_pose T;
    double tw[6], n[3], c = 0.0;
    int i;
    if (!sim_body_present(&s->target, ps->t)) return -1.0;
    sim_body_pose(&s->target, ps->t, &T, tw);
    if (s->target.shape == SIM_SHAPE_BOX) {
        for (i = 0; i < 3; ++i) n[i] = T.R[i][2];
    } else {
        sim_surface f;
        if (!sim_shape_surface(s, &s->target, &T, tcp->p, &f)) return -1.0;
        for (i = 0; i < 3; ++i) n[i] = f.n[i];
    }
    for (i = 0; i < 3; ++i) c -= tcp->R[i][2] * n[i];
    return 57.29577951308232 * acos(fmax(-1.0, fmin(1.0, c)));
}

/* The paper's metrics, the tracking error and the true contact forces of one period. */
static void observe_metrics(sim_ctx *x, double t, const hpfc_input *in, const hpfc_output *out)
{
    const sim_scenario *sc = x->sc;
    const sim_plant_state *ps = &x->sp->ps;
    sim_result *r = x->r;
    const double Fz_ref = sc->params.Fz_ref;
    double Fxy = sqrt(in->wrench[0] * in->wrench[0] + in->wrench[1] * in->wrench[1]);
    double err_xy = track_error(sc, in, out);
    hpfc_pose tcp_true;
    int use_ert = 1, i;
    for (i = 0; i < sc->n_obst_area; ++i) {
        const double *a = sc->obst_area[i];
        if (in->ref.pose.p[0] >= a[0] && in->ref.pose.p[0] <= a[2] && in->ref.pose.p[1] >= a[1] &&
            in->ref.pose.p[1] <= a[3])
            use_ert = 0;
    }
    x->err = err_xy;
    x->angle = -1.0;
    if (hpfc_kin_fk(x->achain, ps->q, &tcp_true) == HPFC_OK) {
        /* the true force on the tool across its true axis: the lateral force on any part */
        double f[3], fa = 0.0, fl;
        x->angle = normal_angle(x, &tcp_true);
        for (i = 0; i < 3; ++i) f[i] = ps->contact_F[i] + ps->obstacle_F[i];
        for (i = 0; i < 3; ++i) fa += f[i] * tcp_true.R[i][2];
        for (i = 0; i < 3; ++i) f[i] -= fa * tcp_true.R[i][2];
        fl = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
        if (fl > r->max_F_lat_true) r->max_F_lat_true = fl;
    }
    x->last_Fz = in->wrench[2];
    x->last_Fxy = Fxy;
    if (use_ert && t >= 2.0 && 1e3 * err_xy > r->max_err_after_mm) r->max_err_after_mm = 1e3 * err_xy;
    /* The paper's metrics describe force regulation: periods in free air, approaching or
     * retracting (the mode machine's, docs/contact.md) are left out. */
    if (out->status == HPFC_OK && out->mode == HPFC_MODE_CONTACT) {
        double phi[METRICS_PHI] = {out->phi_eq[0], out->phi_eq[1], out->phi_eq[2], out->phi_in};
        double Fz = out->wrench_f[2];
        if (metrics_push(x->mt, out->qdd_c, phi, out->in_active, Fxy, out->sigma_in,
                         out->sigma_eq[0], out->sigma_eq[1], out->sigma_eq[2], err_xy, use_ert))
            x->oom = 1;
        if (r->t_settle < 0.0 && fabs(Fz - Fz_ref) < 1.5) r->t_settle = t;
        if (r->t_settle >= 0.0 && t >= r->t_settle + 1.0 && fabs(Fz - Fz_ref) > r->max_dFz_after)
            r->max_dFz_after = fabs(Fz - Fz_ref);
        if (t >= 1.0) {
            double a = fmax(fabs(out->sigma_eq[1]), fabs(out->sigma_eq[2]));
            if (a > r->max_abs_Tab_after) r->max_abs_Tab_after = a;
        }
        if (ps->target_contact && x->angle >= 0.0) {
            x->sum_angle += x->angle;
            x->n_angle++;
            if (x->angle > r->max_normal_angle) r->max_normal_angle = x->angle;
        }
    }
    {
        /* lateral force of the tool on everything it touches, from the plant */
        double fx = ps->contact_F[0] + ps->obstacle_F[0], fy = ps->contact_F[1] + ps->obstacle_F[1];
        double tf = hypot(fx, fy);
        if (tf > r->max_F_xy_true) r->max_F_xy_true = tf;
    }
    if (ps->target_contact) x->had_contact = 1;
    /* a lift-off the controller was asked for is not a loss */
    if (x->had_contact && x->prev_contact && !ps->target_contact && out->mode != HPFC_MODE_RETRACT &&
        out->mode != HPFC_MODE_FREE)
        r->contact_losses++;
    x->prev_contact = ps->target_contact;
}

/* The supervisor's decisions and its index in one period. */
static void observe_sup(sim_ctx *x, double t, hpfc_mode mode)
{
    const hpfc_sup *s = x->sup;
    sim_result *r = x->r;
    r->sup_lowered = s->lowered;
    r->sup_raised = s->raised;
    r->sup_min_scale = s->min_scale;
    r->sup_final_scale = s->scale;
    /* in contact, where its stop index counts, blanked after a decision or not */
    if (mode == HPFC_MODE_CONTACT && s->index > r->sup_max_index) r->sup_max_index = s->index;
    if (s->judged && s->index > x->sc->params.sup_threshold) r->sup_t_last_over = t;
}

/* The smallest singular value a level kept, how near it is to losing rank (0: no level
 * or a failed one). Computed here, in the observer, not by the step. */
static double level_min_sv(const hpfc_output *out, int level)
{
    double s[HPFC_MAT_MAX];
    const int p = hpfc_output_sv(out, level, s);
    const int kept = level == 1 ? out->rank1 : out->rank2;
    if (p <= 0 || kept <= 0) return 0.0;
    return s[(kept < p ? kept : p) - 1];
}

/* One log row: what the controller was given and did, and the plant's truth. */
static void log_period(const sim_ctx *x, double t, const hpfc_input *in, const hpfc_output *out,
                       const double *v)
{
    const sim_plant_state *ps = &x->sp->ps;
    FILE *log = x->log;
    const int n = x->cchain->n;
    double w[3];
    int i;
    fprintf(log, "%.6f", t);
    for (i = 0; i < n; ++i) fprintf(log, ",%.12g", in->q[i]);
    for (i = 0; i < n; ++i) fprintf(log, ",%.12g", in->qd[i]);
    put6(log, in->wrench);
    hpfc_rot_log((const double(*)[3])in->ref.pose.R, w);
    fprintf(log, ",%.12g,%.12g,%.12g,%.12g,%.12g,%.12g", in->ref.pose.p[0], in->ref.pose.p[1],
            in->ref.pose.p[2], w[0], w[1], w[2]);
    put6(log, in->ref.twist);
    put6(log, in->ref.accel);
    for (i = 0; i < n; ++i) fprintf(log, ",%.9g", out->qdd_c[i]);
    for (i = 0; i < n; ++i) fprintf(log, ",%.9g", v[i]);
    put6(log, x->sp->reading);
    put6(log, out->wrench_f);
    fprintf(log, ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d", out->sigma_eq[0], out->sigma_eq[1],
            out->sigma_eq[2], out->phi_eq[0], out->phi_eq[1], out->phi_eq[2], out->sigma_in,
            out->phi_in, out->in_active);
    hpfc_rot_log((const double(*)[3])out->tcp.R, w);
    fprintf(log, ",%.12g,%.12g,%.12g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%d,%d", out->tcp.p[0],
            out->tcp.p[1], out->tcp.p[2], w[0], w[1], w[2], ps->contact_F[0], ps->contact_F[1],
            ps->contact_F[2], ps->target_contact, ps->obstacle_contact, (int)out->status);
    fprintf(log, ",%d,%u,%u,%u,%.9g,%.9g", (int)out->mode, out->events, out->limit_flags,
            out->jl_mask, x->err, x->angle);
    if (x->sup)
        fprintf(log, ",%.9g,%.9g,%d,%u", x->sup->index, x->sup->scale, x->sup->judged,
                x->sup->events);
    else
        fprintf(log, ",0,1,0,0");
    fprintf(log, ",%d,%d,%.9g,%.9g,%.9g\n", out->rank1, out->rank2, level_min_sv(out, 1),
            level_min_sv(out, 2), out->alpha[1]);
}

/* The observer of every cycle: only the periods in which the controller ran are logged
 * and measured (not the bias window, not the stop ramp), at the control time. */
static void observe(void *user, double t_loop, const hpfc_input *in, const hpfc_output *out,
                    int ran, const double *v, unsigned guard_flags)
{
    sim_ctx *x = user;
    sim_result *r = x->r;
    const double t = t_loop - x->sc->bias_time;
    int i;
    for (i = 0; i < x->cchain->n; ++i) {
        if (!isfinite(v[i])) r->nonfinite++;
        if (fabs(v[i]) > r->max_abs_qd_cmd) r->max_abs_qd_cmd = fabs(v[i]);
    }
    if (!ran) return;
    r->vel_clamps += (guard_flags & HPFC_GUARD_VEL_CLAMP) != 0;
    if (out->status == HPFC_OK) observe_modes(x, t, in, out);
    if (x->sup) observe_sup(x, t, out->mode);
    observe_metrics(x, t, in, out);
    if (x->log) log_period(x, t, in, out, v);
    x->periods++;
    if (x->progress && t >= x->progress_next) {
        fprintf(stderr, "\r%s: t = %6.1f / %.0f s", x->sc->name, t, x->sc->duration);
        x->progress_next = t + 1.0;
    }
}

/* How the loop's reason reads as the end of a simulated run. */
static void end_of_run(const hpfc_rt_loop *L, const sim_port *sp, const sim_ctx *x, sim_result *r)
{
    const double t = L->stats.t_stop_begin - x->sc->bias_time;
    switch (L->stats.reason) {
    case HPFC_RT_DONE:
        r->end = SIM_END_OK;
        r->t_end = x->sc->duration;
        snprintf(r->why, sizeof r->why, "completed");
        return;
    case HPFC_RT_CONTROLLER_FAULT:
        r->end = SIM_END_CONTROLLER;
        r->ctrl_status = L->stats.ctrl_status;
        snprintf(r->why, sizeof r->why, "controller at t = %.3f s: %s", t,
                 hpfc_status_str(L->stats.ctrl_status));
        break;
    case HPFC_RT_FORCE_LIMIT:
        r->end = SIM_END_SAFETY;
        snprintf(r->why, sizeof r->why, "safety stop at t = %.3f s: Fz %.1f N, Fxy %.1f N", t,
                 x->last_Fz, x->last_Fxy);
        break;
    default:
        /* the plant failing shows as the port's device error */
        r->end = sp->failed ? SIM_END_PLANT : SIM_END_SAFETY;
        snprintf(r->why, sizeof r->why, "%s at t = %.3f s: %s", sp->failed ? "plant" : "loop stop",
                 t, sp->failed ? sp->plant.err : hpfc_rt_reason_str(L->stats.reason));
        break;
    }
    r->t_end = t > 0.0 ? t : 0.0;
}

int sim_run(const sim_scenario *sc, FILE *log, int progress, sim_result *r, char *err,
            size_t errlen)
{
    static hpfc_ctrl ctrl;
    static hpfc_rt_loop L;
    static hpfc_sup sup;
    static sim_port sp;
    hpfc_port port;
    hpfc_chain chain, cchain;
    hpfc_sensor_mount mount;
    hpfc_rt_cfg cfg;
    hpfc_limits lim;
    metrics mt;
    sim_ctx x;
    const hpfc_params *p = &sc->params;
    const char *bad = NULL;
    double t0 = now_s();
    uint64_t k, max_cycles;
    int n;

    memset(r, 0, sizeof *r);
    memset(&x, 0, sizeof x);
    r->t_settle = -1.0;
    r->t_first_contact = -1.0;
    r->max_limit_excess = -1e300;
    r->sup_min_scale = r->sup_final_scale = 1.0;
    r->sup_t_last_over = -1.0;
    if (sim_scenario_arm(sc, &chain, &cchain, err, errlen)) return -1;
    n = chain.n;
    if (sim_job_init(&x.job, sc, &ctrl, &chain)) {
        snprintf(err, errlen, "q0 is not a valid configuration");
        return -1;
    }
    if (hpfc_init(&ctrl, &cchain, p, &bad) != HPFC_OK) {
        snprintf(err, errlen, "controller init failed (parameter %s)", bad ? bad : "?");
        return -1;
    }
    if (sim_rt_setup(sc, &chain, &cfg, &lim, err, errlen)) return -1;
    (void)hpfc_sensor_mount_from_chain(&chain, &mount);
    vclock = VCLOCK_ORIGIN;
    if (sim_port_open(&port, &sp, sc, vnow) != HPFC_PORT_OK) {
        snprintf(err, errlen, "%s", port.err);
        return -1;
    }
    if (metrics_init(&mt, n, p->Ts, (size_t)(sc->duration / p->Ts + 0.5) + 2)) {
        port.ops->close(&port);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    x.sc = sc;
    x.sp = &sp;
    x.cchain = &cchain;
    x.achain = &chain;
    x.log = log;
    x.progress = progress;
    x.r = r;
    x.mt = &mt;
    x.t_touch = -1e300;
    if (hpfc_rt_init(&L, &cfg, &port, &ctrl, &mount, &lim, sim_job_ref, &x.job, err, errlen)) {
        metrics_free(&mt);
        port.ops->close(&port);
        return -1;
    }
    if (p->sup_enable == 1.0) {
        if (hpfc_sup_init(&sup, &ctrl) != HPFC_OK) {
            metrics_free(&mt);
            port.ops->close(&port);
            snprintf(err, errlen, "supervisor init failed (parameter sup_t_window)");
            return -1;
        }
        L.sup = &sup;
        x.sup = &sup;
    }
    L.on_cycle = observe;
    L.on_cycle_user = &x;
    if (log) log_header(log, n);
    /* the run, its stop ramp, and a bound that no loop reason can outlast */
    max_cycles = cfg.duration_ns / cfg.period_ns + (uint64_t)(10.0 / p->Ts) + 10u;
    for (k = 0; k < max_cycles; ++k) {
        if (hpfc_rt_cycle(&L, vclock, vclock) != HPFC_RT_RUNNING) break;
        vclock += cfg.period_ns;
    }
    if (progress) fprintf(stderr, "\n");
    end_of_run(&L, &sp, &x, r);
    if (x.oom) {
        snprintf(err, errlen, "out of memory");
        metrics_free(&mt);
        port.ops->close(&port);
        return -1;
    }
    r->mean_normal_angle = x.n_angle > 0 ? x.sum_angle / x.n_angle : (double)NAN;
    if (x.n_angle == 0) r->max_normal_angle = (double)NAN;
    metrics_finish(&mt, &r->m);
    metrics_free(&mt);
    port.ops->close(&port);
    r->wall_seconds = now_s() - t0;
    return 0;
}

void sim_result_json(FILE *f, const sim_scenario *sc, const sim_result *r)
{
    static const char *const ends[] = {"ok", "controller_fault", "safety_stop", "plant_fault"};
    const metrics_result *m = &r->m;
    json_writer w;
    json_begin(&w, f);
    json_string(&w, "scenario", sc->name);
    json_string(&w, "plant", sc->plant == SIM_PLANT_CVODE ? "cvode" : "ode");
    json_string(&w, "eq", hpfc_eq_mode_name(sc->params.eq_mode));
    json_string(&w, "in", hpfc_in_mode_name(sc->params.in_mode));
    json_uint(&w, "seed", sc->seed);
    json_number(&w, "TEC", m->TEC, 6);
    json_number(&w, "MCA", m->MCA, 6);
    json_number(&w, "CCA", m->CCA, 6);
    json_number(&w, "CCF", m->CCF, 6);
    json_number(&w, "E_in_xy", m->E_in_xy, 6);
    json_number(&w, "E_eq_z", m->E_eq_z, 6);
    json_number(&w, "E_eq_ab", m->E_eq_ab, 6);
    json_number(&w, "ERT", m->ERT, 6);
    json_number(&w, "max_ERT", m->max_ERT, 6);
    json_number(&w, "max_F_xy", m->max_F_xy, 6);
    json_number(&w, "max_F_xy_true", r->max_F_xy_true, 6);
    json_number(&w, "max_F_lat_true", r->max_F_lat_true, 6);
    json_number(&w, "max_sigma_in", m->max_sigma_in, 6);
    json_int(&w, "active_phases", m->active_phases);
    json_int(&w, "contact_losses", r->contact_losses);
    json_number(&w, "normal_angle_mean", r->mean_normal_angle, 6);
    json_number(&w, "normal_angle_max", r->max_normal_angle, 6);
    json_number(&w, "t_settle", r->t_settle, 6);
    json_number(&w, "max_dFz_after", r->max_dFz_after, 6);
    json_number(&w, "max_abs_Tab_after", r->max_abs_Tab_after, 6);
    json_number(&w, "max_err_after_mm", r->max_err_after_mm, 6);
    json_int(&w, "vel_clamps", r->vel_clamps);
    json_int(&w, "nonfinite", r->nonfinite);
    json_int(&w, "contacts", r->ev_contact);
    json_int(&w, "losses_detected", r->ev_lost);
    json_int(&w, "no_surface", r->ev_no_surface);
    json_int(&w, "retracted", r->ev_retracted);
    json_number(&w, "t_first_contact", r->t_first_contact, 6);
    json_number(&w, "max_Fz_touch", r->max_Fz_touch, 6);
    json_number(&w, "max_v_approach", r->max_v_approach, 6);
    json_number(&w, "max_abs_qdd", r->max_abs_qdd, 6);
    /* the -1e300 start stays when no period ran: nothing was measured */
    json_number(&w, "max_limit_excess", r->max_limit_excess > -1e300 ? r->max_limit_excess : (double)NAN, 6);
    json_int(&w, "jl_periods", r->jl_periods);
    json_int(&w, "scaled_periods", r->scaled_periods);
    json_string(&w, "final_mode", hpfc_mode_name(r->final_mode));
    json_int(&w, "sup_lowered", r->sup_lowered);
    json_int(&w, "sup_raised", r->sup_raised);
    json_number(&w, "sup_min_scale", r->sup_min_scale, 6);
    json_number(&w, "sup_final_scale", r->sup_final_scale, 6);
    json_number(&w, "sup_max_index", r->sup_max_index, 6);
    json_number(&w, "sup_t_last_over", r->sup_t_last_over, 6);
    json_string(&w, "status", ends[r->end]);
    json_string(&w, "controller_status", hpfc_status_str(r->ctrl_status));
    json_string(&w, "why", r->why);
    json_number(&w, "sim_seconds", r->t_end, 6);
    json_number(&w, "wall_seconds", r->wall_seconds, 6);
    json_number(&w, "realtime_factor", r->wall_seconds > 0.0 ? r->t_end / r->wall_seconds : 0.0, 6);
    json_end(&w);
}
