/* The sim loop of hpfc-sim (see simloop.h). */
#include "simloop.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "output.h"
#include "plant.h"
#include "reference.h"
#include "sensor_model.h"

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int create_plant(const sim_scenario *sc, const hpfc_chain *chain, sim_plant *p)
{
    memset(p, 0, sizeof *p);
    if (sc->plant == SIM_PLANT_CVODE) return sim_plant_cvode_create(p, &sc->scene, chain, sc->q0);
    return sim_plant_ode_create(p, &sc->scene, chain, sc->q0);
}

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
    fprintf(f, ",target_contact,obstacle_contact,status,mode,events,limit_flags,jl_mask\n");
}

static void put6(FILE *f, const double *x)
{
    int i;
    for (i = 0; i < 6; ++i) fprintf(f, ",%.9g", x[i]);
}

/* The reading the controller's mapping receives: with payload compensation, the model's
 * weight at the current orientation removed (the software bias then sees no tool). */
static hpfc_status compensated(const sim_scenario *sc, const hpfc_chain *chain, const double *q,
                               const double raw[6], double out[6])
{
    int i;
    if (sc->payload_comp) return hpfc_payload_compensate_at(&sc->payload, chain, q, raw, out);
    for (i = 0; i < 6; ++i) out[i] = raw[i];
    return HPFC_OK;
}

int sim_run(const sim_scenario *sc, FILE *log, int progress, sim_result *r, char *err,
            size_t errlen)
{
    hpfc_chain chain, cchain;
    static hpfc_ctrl ctrl;
    sim_plant plant;
    sim_plant_state ps;
    sim_sensor sensor;
    hpfc_sensor_mount mount;
    hpfc_pose tcp0;
    metrics mt;
    double qd_cmd[HPFC_MAX_DOF] = {0}, reading[6] = {0};
    const hpfc_params *p = &sc->params;
    const char *bad = NULL;
    int nsub, k, nsteps, i, n, had_contact = 0, prev_contact = 0, retract_sent = 0,
        approach_sent = 0;
    double t0 = now_s(), t = 0.0, progress_next = 0.0, t_touch = -1e300, prev_p[3] = {0, 0, 0};

    memset(r, 0, sizeof *r);
    r->t_settle = -1.0;
    r->t_first_contact = -1.0;
    r->max_limit_excess = -1e300;
    if (hpfc_robot_sawyer(&chain) != HPFC_OK) {
        snprintf(err, errlen, "Sawyer model failed");
        return -1;
    }
    n = chain.n;
    if (hpfc_kin_fk(&chain, sc->q0, &tcp0) != HPFC_OK) {
        snprintf(err, errlen, "q0 is not a valid configuration");
        return -1;
    }
    /* The controller may be given tighter (software) joint limits than the arm has. */
    cchain = chain;
    for (i = 0; i < n; ++i) {
        if (!isnan(sc->soft_lower[i])) cchain.joint[i].lower = sc->soft_lower[i];
        if (!isnan(sc->soft_upper[i])) cchain.joint[i].upper = sc->soft_upper[i];
    }
    if (hpfc_init(&ctrl, &cchain, p, &bad) != HPFC_OK) {
        snprintf(err, errlen, "controller init failed (parameter %s)", bad ? bad : "?");
        return -1;
    }
    if (create_plant(sc, &chain, &plant) != 0) {
        snprintf(err, errlen, "plant: %s", plant.err);
        return -1;
    }
    nsub = (int)(p->Ts / sc->plant_dt + 0.5);
    nsteps = (int)(sc->duration / p->Ts + 0.5);
    if (metrics_init(&mt, n, p->Ts, (size_t)nsteps + 1)) {
        plant.destroy(&plant);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    sim_sensor_init(&sensor, &sc->sensor, sc->seed);
    (void)hpfc_sensor_mount_from_chain(&chain, &mount);

    /* Software bias at rest, as the RDT "set bias" command: averages out the tool's
     * weight and the sensor's offset before the controller starts. */
    {
        int nb = (int)(sc->bias_time / sc->plant_dt + 0.5), j;
        double acc[6] = {0};
        for (j = 0; j < nb; ++j) {
            if (plant.step(&plant, qd_cmd, sc->plant_dt) || plant.read(&plant, &ps)) break;
            double c6[6];
            sim_sensor_sample(&sensor, ps.wrench_s, sc->plant_dt, reading);
            (void)compensated(sc, &chain, ps.q, reading, c6); /* checked again below */
            for (i = 0; i < 6; ++i) acc[i] += c6[i];
        }
        if (nb > 0)
            for (i = 0; i < 6; ++i) mount.bias[i] = acc[i] / nb;
    }
    if (plant.read(&plant, &ps)) {
        r->end = SIM_END_PLANT;
        snprintf(r->why, sizeof r->why, "plant: %s", plant.err);
        goto done;
    }
    if (sc->bias_time <= 0.0) sim_sensor_sample(&sensor, ps.wrench_s, sc->plant_dt, reading);
    if (log) log_header(log, n);

    for (k = 0; k < nsteps; ++k) {
        hpfc_input in;
        hpfc_output out;
        hpfc_status st;
        double Fxy, err_xy, w[3];
        int use_ert, clamped = 0;
        t = k * p->Ts;
        memset(&in, 0, sizeof in);
        for (i = 0; i < n; ++i) {
            in.q[i] = ps.q[i];
            in.qd[i] = ps.qd[i];
        }
        {
            double c6[6];
            st = compensated(sc, &chain, ps.q, reading, c6);
            if (st == HPFC_OK) st = hpfc_wrench_to_tcp(&mount, c6, in.wrench);
        }
        {
            /* reference.start = contact: the path waits at its start for the touch */
            double t_ref = t;
            if (sc->ref_on_contact) t_ref = r->t_first_contact >= 0.0 ? t - r->t_first_contact : 0.0;
            sim_reference(sc, &tcp0, t_ref, &in.ref);
        }
        in.dt = p->Ts;
        if (sc->retract_at >= 0.0 && t >= sc->retract_at && !retract_sent) {
            retract_sent = 1;
            (void)hpfc_mode_request(&ctrl, HPFC_REQ_RETRACT);
        }
        if (sc->approach_at >= 0.0 && t >= sc->approach_at && !approach_sent) {
            approach_sent = 1;
            (void)hpfc_mode_request(&ctrl, HPFC_REQ_APPROACH);
        }
        if (st == HPFC_OK) st = hpfc_step(&ctrl, &in, &out);
        else memset(&out, 0, sizeof out);
        if (st == HPFC_OK) {
            const int touch = (out.events & HPFC_EV_CONTACT) || (k == 0 && out.mode == HPFC_MODE_CONTACT);
            if (touch) {
                t_touch = t;
                if (r->t_first_contact < 0.0) r->t_first_contact = t;
            }
            r->ev_contact += (out.events & HPFC_EV_CONTACT) != 0;
            r->ev_lost += (out.events & HPFC_EV_LOST) != 0;
            r->ev_no_surface += (out.events & HPFC_EV_NO_SURFACE) != 0;
            r->ev_retracted += (out.events & HPFC_EV_RETRACTED) != 0;
            if (t - t_touch <= 3.0 && out.wrench_f[2] > r->max_Fz_touch) r->max_Fz_touch = out.wrench_f[2];
            if (out.mode == HPFC_MODE_APPROACH && k > 0) {
                double v = 0.0;
                for (i = 0; i < 3; ++i) v += (out.tcp.p[i] - prev_p[i]) * out.tcp.R[i][2];
                v /= p->Ts;
                if (v > r->max_v_approach) r->max_v_approach = v;
            }
            for (i = 0; i < 3; ++i) prev_p[i] = out.tcp.p[i];
            for (i = 0; i < n; ++i) {
                double ex = fmax(in.q[i] - cchain.joint[i].upper, cchain.joint[i].lower - in.q[i]);
                if (fabs(out.qdd_c[i]) > r->max_abs_qdd) r->max_abs_qdd = fabs(out.qdd_c[i]);
                if (ex > r->max_limit_excess) r->max_limit_excess = ex;
            }
            r->jl_periods += out.jl_rows > 0;
            r->scaled_periods += (out.limit_flags & (HPFC_LIM_SCALED_2 | HPFC_LIM_SCALED_3)) != 0;
            r->final_mode = out.mode;
        }
        for (i = 0; i < n; ++i)
            if (!isfinite(out.qdd_c[i])) r->nonfinite++;
        if (st != HPFC_OK) {
            r->end = SIM_END_CONTROLLER;
            r->ctrl_status = st;
            snprintf(r->why, sizeof r->why, "controller at t = %.3f s: %s", t, hpfc_status_str(st));
        }
        /* The port's integration: velocity command, kept within the joints' limits. */
        for (i = 0; i < n && st == HPFC_OK; ++i) {
            double vmax = chain.joint[i].vel_max;
            qd_cmd[i] += out.qdd_c[i] * p->Ts;
            if (qd_cmd[i] > vmax) { qd_cmd[i] = vmax; clamped = 1; }
            if (qd_cmd[i] < -vmax) { qd_cmd[i] = -vmax; clamped = 1; }
            if (fabs(qd_cmd[i]) > r->max_abs_qd_cmd) r->max_abs_qd_cmd = fabs(qd_cmd[i]);
        }
        r->vel_clamps += clamped;

        Fxy = sqrt(in.wrench[0] * in.wrench[0] + in.wrench[1] * in.wrench[1]);
        err_xy = hypot(in.ref.pose.p[0] - out.tcp.p[0], in.ref.pose.p[1] - out.tcp.p[1]);
        use_ert = 1;
        for (i = 0; i < sc->n_obst_area; ++i) {
            const double *a = sc->obst_area[i];
            if (in.ref.pose.p[0] >= a[0] && in.ref.pose.p[0] <= a[2] && in.ref.pose.p[1] >= a[1] &&
                in.ref.pose.p[1] <= a[3])
                use_ert = 0;
        }
        if (use_ert && t >= 2.0 && 1e3 * err_xy > r->max_err_after_mm) r->max_err_after_mm = 1e3 * err_xy;
        /* The paper's metrics describe force regulation: periods in free air, approaching
         * or retracting (the mode machine's, docs/contact.md) are left out. */
        if (st == HPFC_OK && out.mode == HPFC_MODE_CONTACT) {
            double phi[METRICS_PHI] = {out.phi_eq[0], out.phi_eq[1], out.phi_eq[2], out.phi_in};
            double Fz = out.wrench_f[2];
            if (metrics_push(&mt, out.qdd_c, phi, out.in_active, Fxy, out.sigma_in,
                             out.sigma_eq[0], out.sigma_eq[1], out.sigma_eq[2], err_xy, use_ert)) {
                snprintf(err, errlen, "out of memory");
                plant.destroy(&plant);
                metrics_free(&mt);
                return -1;
            }
            if (r->t_settle < 0.0 && fabs(Fz - p->Fz_ref) < 1.5) r->t_settle = t;
            if (r->t_settle >= 0.0 && t >= r->t_settle + 1.0 && fabs(Fz - p->Fz_ref) > r->max_dFz_after)
                r->max_dFz_after = fabs(Fz - p->Fz_ref);
            if (t >= 1.0) {
                double a = fmax(fabs(out.sigma_eq[1]), fabs(out.sigma_eq[2]));
                if (a > r->max_abs_Tab_after) r->max_abs_Tab_after = a;
            }
        }
        {
            /* lateral force of the tool on everything it touches, from the plant */
            double fx = ps.contact_F[0] + ps.obstacle_F[0], fy = ps.contact_F[1] + ps.obstacle_F[1];
            double tf = hypot(fx, fy);
            if (tf > r->max_F_xy_true) r->max_F_xy_true = tf;
        }
        if (ps.target_contact) had_contact = 1;
        /* a lift-off the controller was asked for is not a loss */
        if (had_contact && prev_contact && !ps.target_contact && out.mode != HPFC_MODE_RETRACT &&
            out.mode != HPFC_MODE_FREE)
            r->contact_losses++;
        prev_contact = ps.target_contact;

        if (log) {
            fprintf(log, "%.6f", t);
            for (i = 0; i < n; ++i) fprintf(log, ",%.12g", in.q[i]);
            for (i = 0; i < n; ++i) fprintf(log, ",%.12g", in.qd[i]);
            put6(log, in.wrench);
            hpfc_rot_log((const double(*)[3])in.ref.pose.R, w);
            fprintf(log, ",%.12g,%.12g,%.12g,%.12g,%.12g,%.12g", in.ref.pose.p[0], in.ref.pose.p[1],
                    in.ref.pose.p[2], w[0], w[1], w[2]);
            put6(log, in.ref.twist);
            put6(log, in.ref.accel);
            for (i = 0; i < n; ++i) fprintf(log, ",%.9g", out.qdd_c[i]);
            for (i = 0; i < n; ++i) fprintf(log, ",%.9g", qd_cmd[i]);
            put6(log, reading);
            put6(log, out.wrench_f);
            fprintf(log, ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d", out.sigma_eq[0],
                    out.sigma_eq[1], out.sigma_eq[2], out.phi_eq[0], out.phi_eq[1], out.phi_eq[2],
                    out.sigma_in, out.phi_in, out.in_active);
            hpfc_rot_log((const double(*)[3])out.tcp.R, w);
            fprintf(log, ",%.12g,%.12g,%.12g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%d,%d", out.tcp.p[0],
                    out.tcp.p[1], out.tcp.p[2], w[0], w[1], w[2], ps.contact_F[0],
                    ps.contact_F[1], ps.contact_F[2], ps.target_contact, ps.obstacle_contact, (int)st);
            fprintf(log, ",%d,%u,%u,%u\n", (int)out.mode, out.events, out.limit_flags, out.jl_mask);
        }
        if (st != HPFC_OK) break;
        if (fabs(in.wrench[2]) > sc->Fz_stop || Fxy > sc->Fxy_stop) {
            r->end = SIM_END_SAFETY;
            snprintf(r->why, sizeof r->why, "safety stop at t = %.3f s: Fz %.1f N, Fxy %.1f N", t,
                     in.wrench[2], Fxy);
            break;
        }
        for (i = 0; i < nsub; ++i) {
            if (plant.step(&plant, qd_cmd, sc->plant_dt) || plant.read(&plant, &ps)) {
                r->end = SIM_END_PLANT;
                snprintf(r->why, sizeof r->why, "plant at t = %.3f s: %s", t, plant.err);
                break;
            }
            sim_sensor_sample(&sensor, ps.wrench_s, sc->plant_dt, reading);
        }
        if (r->end == SIM_END_PLANT) break;
        if (progress && t >= progress_next) {
            fprintf(stderr, "\r%s: t = %6.1f / %.0f s", sc->name, t, sc->duration);
            progress_next = t + 1.0;
        }
    }
    if (progress) fprintf(stderr, "\n");
    r->t_end = (k < nsteps ? k : nsteps) * p->Ts;
done:
    metrics_finish(&mt, &r->m);
    metrics_free(&mt);
    plant.destroy(&plant);
    r->wall_seconds = now_s() - t0;
    if (r->end == SIM_END_OK) snprintf(r->why, sizeof r->why, "completed");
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
    json_number(&w, "max_sigma_in", m->max_sigma_in, 6);
    json_int(&w, "active_phases", m->active_phases);
    json_int(&w, "contact_losses", r->contact_losses);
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
    json_string(&w, "status", ends[r->end]);
    json_string(&w, "controller_status", hpfc_status_str(r->ctrl_status));
    json_string(&w, "why", r->why);
    json_number(&w, "sim_seconds", r->t_end, 6);
    json_number(&w, "wall_seconds", r->wall_seconds, 6);
    json_number(&w, "realtime_factor", r->wall_seconds > 0.0 ? r->t_end / r->wall_seconds : 0.0, 6);
    json_end(&w);
}
