/* The real-time loop (see rtloop.h). The cycle body takes time as arguments so that
 * tests drive it deterministically; only hpfc_rt_run sleeps and touches the scheduler. */
#define _GNU_SOURCE /* sched_setaffinity, CPU_SET */
#include "rtloop.h"

#include <errno.h>
#include <math.h>
#include <sched.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

const char *hpfc_rt_reason_str(hpfc_rt_reason r)
{
    switch (r) {
    case HPFC_RT_RUNNING: return "running";
    case HPFC_RT_DONE: return "duration elapsed";
    case HPFC_RT_REQUESTED: return "stop requested";
    case HPFC_RT_SENSOR_STALE: return "sensor data stale";
    case HPFC_RT_JOINTS_STALE: return "joint data stale";
    case HPFC_RT_SENSOR_FAULT: return "sensor reports a fault";
    case HPFC_RT_DRIVE_FAULT: return "drive fault or drive left operation";
    case HPFC_RT_CONTROLLER_FAULT: return "controller fault";
    case HPFC_RT_OVERRUN_STREAK: return "overrun streak";
    case HPFC_RT_PORT_ERROR: return "port error";
    case HPFC_RT_FORCE_LIMIT: return "force beyond the stop limit";
    case HPFC_RT_GUARD: return "the guard refused the period or the command";
    }
    return "unknown";
}

static void hist_add(hpfc_rt_hist *h, int64_t ns)
{
    uint64_t v = ns < 0 ? 0u : (uint64_t)ns;
    uint64_t us = v / 1000u;
    if (h->count == 0 || v < h->min_ns) h->min_ns = v;
    if (v > h->max_ns) h->max_ns = v;
    h->count++;
    h->sum_ns += (double)v;
    h->bins[us < HPFC_RT_HIST_US ? us : HPFC_RT_HIST_US]++;
}

double hpfc_rt_hist_percentile(const hpfc_rt_hist *h, double p)
{
    uint64_t want, acc = 0;
    int i;
    if (h->count == 0) return 0.0;
    want = (uint64_t)ceil(p * (double)h->count);
    if (want < 1) want = 1;
    for (i = 0; i <= HPFC_RT_HIST_US; ++i) {
        acc += h->bins[i];
        if (acc >= want) {
            /* the bin's upper edge, but never beyond the true maximum */
            double edge = (i == HPFC_RT_HIST_US) ? (double)h->max_ns : 1000.0 * (i + 1);
            return fmin(edge, (double)h->max_ns);
        }
    }
    return (double)h->max_ns;
}

void hpfc_rt_cfg_default(hpfc_rt_cfg *cfg, uint64_t period_ns)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->period_ns = period_ns;
    cfg->max_sensor_age_ns = 100000000u;
    cfg->max_joint_age_ns = 100000000u;
    cfg->joint_wait_ns = period_ns / 4u;
    cfg->max_overrun_streak = 5;
    cfg->cmd_kind = HPFC_CMD_VELOCITY;
    cfg->cpu = -1;
    cfg->max_frozen_ns = HPFC_RT_DEFAULT_MAX_FROZEN_NS;
    cfg->sat_frac = HPFC_RT_DEFAULT_SAT_FRAC;
}

int hpfc_rt_reason_fast_stop(hpfc_rt_reason r)
{
    return r == HPFC_RT_FORCE_LIMIT || r == HPFC_RT_SENSOR_FAULT;
}

int hpfc_rt_init(hpfc_rt_loop *L, const hpfc_rt_cfg *cfg, hpfc_port *port, hpfc_ctrl *ctrl,
                 const hpfc_sensor_mount *mount, const hpfc_limits *lim, hpfc_rt_ref_fn ref_fn,
                 void *ref_user, char *err, size_t errlen)
{
    int i, any_range = 0;
    if (!L || !cfg || !port || !port->ops || !ctrl || !mount || !lim || !ref_fn) {
        (void)snprintf(err, errlen, "rt: missing argument");
        return -1;
    }
    if (cfg->period_ns == 0 || cfg->max_sensor_age_ns == 0 || cfg->max_joint_age_ns == 0 ||
        cfg->max_overrun_streak < 1) {
        (void)snprintf(err, errlen, "rt: period, data ages and overrun streak must be positive");
        return -1;
    }
    for (i = 0; i < 6; ++i) {
        if (!isfinite(cfg->sensor_range[i]) || cfg->sensor_range[i] < 0.0) {
            (void)snprintf(err, errlen, "rt: sensor range must be finite and >= 0 (0 = off)");
            return -1;
        }
        if (cfg->sensor_range[i] > 0.0) any_range = 1;
    }
    if (any_range && !(cfg->sat_frac > 0.0 && cfg->sat_frac <= 1.0)) {
        (void)snprintf(err, errlen, "rt: sat_frac must be in (0, 1] with a sensor range");
        return -1;
    }
    if (!ctrl->ready) {
        (void)snprintf(err, errlen, "rt: controller not initialised");
        return -1;
    }
    if (hpfc_limits_check(lim) || lim->n != ctrl->chain.n) {
        (void)snprintf(err, errlen, "rt: joint limits invalid or not for %d joints", ctrl->chain.n);
        return -1;
    }
    memset(L, 0, sizeof *L);
    L->cfg = *cfg;
    L->port = port;
    L->ctrl = ctrl;
    L->mount = *mount;
    L->ref_fn = ref_fn;
    L->ref_user = ref_user;
    if (hpfc_guard_init(&L->guard, lim, NULL)) {
        (void)snprintf(err, errlen, "rt: bad limits");
        return -1;
    }
    L->stats.reason = HPFC_RT_RUNNING;
    return 0;
}

/* The first reason is kept; a later one that deserves the fast stop still turns a ramp
 * under way into it. */
static void begin_stop(hpfc_rt_loop *L, hpfc_rt_reason why, double t)
{
    if (!L->stopping) {
        L->stopping = 1;
        L->stats.reason = why;
        L->stats.t_stop_begin = t;
        hpfc_guard_stop(&L->guard);
    }
    if (hpfc_rt_reason_fast_stop(why) && !L->guard.fast) {
        hpfc_guard_stop_fast(&L->guard);
        L->stats.fast_stop = 1;
    }
}

/* A measured force (TCP frame) beyond the stop limits. */
static int force_beyond(const hpfc_rt_cfg *c, const double f[6])
{
    double fxy = sqrt(f[0] * f[0] + f[1] * f[1]);
    return (c->Fz_stop > 0.0 && fabs(f[2]) > c->Fz_stop) || (c->Fxy_stop > 0.0 && fxy > c->Fxy_stop);
}

/* A raw reading at or beyond sat_frac of the sensor's range on any configured axis. */
static int at_range(const hpfc_rt_cfg *c, const double w[6])
{
    int i;
    for (i = 0; i < 6; ++i)
        if (c->sensor_range[i] > 0.0 && fabs(w[i]) >= c->sat_frac * c->sensor_range[i]) return 1;
    return 0;
}

/* What one cycle carries from stage to stage. */
typedef struct {
    uint64_t deadline_ns, now_ns;
    double t, dt;                  /* s since the start; the period, between deadlines */
    hpfc_input in;
    hpfc_output out;
    hpfc_guard_out g;
    const double *qdd;             /* the command for the guard, NULL: none yet */
    int ran;                       /* hpfc_step ran this cycle */
} rt_cycle;

/* The clock: time since the first cycle and the period. The period is the time between
 * deadlines, not between wake-ups: a late wake-up followed by a punctual one would
 * otherwise hand the controller a dt of a few us (measured: a fault after 28 s at 1 ms
 * on this VM). After skipped periods it is a whole number of periods. */
static void stage_clock(hpfc_rt_loop *L, rt_cycle *k)
{
    const hpfc_rt_cfg *c = &L->cfg;
    if (!L->started) {
        L->started = 1;
        L->t0_ns = k->now_ns;
        L->last_ns = k->deadline_ns - c->period_ns;
    }
    k->t = (double)(k->now_ns - L->t0_ns) * 1e-9;
    k->dt = k->deadline_ns > L->last_ns ? (double)(k->deadline_ns - L->last_ns) * 1e-9
                                        : (double)c->period_ns * 1e-9;
    L->last_ns = k->deadline_ns;
    L->stats.cycles++;
    hist_add(&L->stats.wake_latency, (int64_t)(k->now_ns - k->deadline_ns));
}

/* Read: the newest joint state and sensor sample; a non-finite one is invalid data, as
 * a lost one: counted, the last valid one stays, and the age check turns a run of them
 * into a stop. */
static void stage_read(hpfc_rt_loop *L, const rt_cycle *k)
{
    hpfc_port *p = L->port;
    const int n = L->ctrl->chain.n;
    hpfc_port_joints js;
    hpfc_port_wrench ws;
    int r, i, ok;
    r = p->ops->read_joints(p, &js, L->cfg.joint_wait_ns);
    if (r == HPFC_PORT_OK) {
        ok = js.n == n;
        for (i = 0; ok && i < n; ++i)
            if (!isfinite(js.q[i]) || !isfinite(js.qd[i])) ok = 0;
        if (ok) {
            if (!L->have_joints) (void)hpfc_guard_init(&L->guard, &L->guard.lim, js.q);
            L->joints = js;
            L->have_joints = 1;
        } else {
            L->stats.invalid_samples++;
        }
    } else if (r == HPFC_PORT_E_DEVICE) {
        begin_stop(L, HPFC_RT_DRIVE_FAULT, k->t);
    } else if (r < 0 && r != HPFC_PORT_E_TIMEOUT) {
        begin_stop(L, HPFC_RT_PORT_ERROR, k->t);
    }
    r = p->ops->read_wrench(p, &ws);
    if (r == HPFC_PORT_OK) {
        ok = 1;
        for (i = 0; i < 6; ++i)
            if (!isfinite(ws.w[i])) ok = 0;
        if (ok) {
            int same = L->have_wrench;
            for (i = 0; same && i < 6; ++i)
                if (ws.w[i] != L->wrench.w[i]) same = 0;
            if (!same) L->wrench_changed_ns = ws.t_ns;
            L->wrench = ws;
            L->have_wrench = 1;
        } else {
            L->stats.invalid_samples++;
        }
    } else if (r == HPFC_PORT_E_DEVICE) {
        begin_stop(L, HPFC_RT_SENSOR_FAULT, k->t);
    } else if (r < 0 && r != HPFC_PORT_E_TIMEOUT) {
        begin_stop(L, HPFC_RT_PORT_ERROR, k->t);
    }
}

/* Watchdog: the age of the newest data, a frozen sensor, device health, the duration. */
static void stage_watchdog(hpfc_rt_loop *L, const rt_cycle *k)
{
    const hpfc_rt_cfg *c = &L->cfg;
    const int n = L->ctrl->chain.n;
    const double t = k->t;
    uint64_t jt = L->have_joints ? L->joints.t_ns : L->t0_ns;
    uint64_t wt = L->have_wrench ? L->wrench.t_ns : L->t0_ns;
    if (k->now_ns > jt && k->now_ns - jt > c->max_joint_age_ns) {
        L->stats.joint_stale_cycles++;
        begin_stop(L, HPFC_RT_JOINTS_STALE, t);
    }
    if (c->max_frozen_ns && L->have_wrench && L->wrench.t_ns > L->wrench_changed_ns &&
        L->wrench.t_ns - L->wrench_changed_ns > c->max_frozen_ns) {
        L->stats.sensor_stale_cycles++;
        L->stats.sensor_frozen_cycles++;
        begin_stop(L, HPFC_RT_SENSOR_STALE, t);
    }
    if (k->now_ns > wt && k->now_ns - wt > c->max_sensor_age_ns) {
        L->stats.sensor_stale_cycles++;
        begin_stop(L, HPFC_RT_SENSOR_STALE, t);
    }
    if (L->have_wrench && !L->wrench.healthy) begin_stop(L, HPFC_RT_SENSOR_FAULT, t);
    /* second line of defence: a sensor that clips silently still reads at its range */
    if (L->have_wrench && at_range(c, L->wrench.w)) {
        L->stats.sensor_overrange_cycles++;
        begin_stop(L, HPFC_RT_SENSOR_FAULT, t);
    }
    if (L->have_joints) {
        uint32_t all = (n >= 32) ? 0xFFFFFFFFu : ((1u << n) - 1u);
        if (L->joints.fault_mask || (L->joints.enabled_mask & all) != all ||
            (L->joints.robot_flags & HPFC_PORT_ROBOT_STOPPED))
            begin_stop(L, HPFC_RT_DRIVE_FAULT, t);
    }
    if (!L->stopping && c->duration_ns && k->now_ns - L->t0_ns >= c->duration_ns)
        begin_stop(L, HPFC_RT_DONE, t);
}

/* The sensor reading with the modelled tool's weight removed at the current orientation
 * (a copy of the reading when there is no payload model). */
static hpfc_status compensated(const hpfc_rt_loop *L, double w[6])
{
    int i;
    for (i = 0; i < 6; ++i) w[i] = L->wrench.w[i];
    if (!L->cfg.payload) return HPFC_OK;
    return hpfc_payload_compensate_at(L->cfg.payload, &L->ctrl->chain, L->joints.q,
                                      L->wrench.w, w);
}

/* The software bias window at rest: the mean of the samples is the bias (RDT's 0x0042). */
static void bias_sample(hpfc_rt_loop *L, const double w[6])
{
    int i;
    L->bias_count++;
    for (i = 0; i < 6; ++i) {
        L->bias_sum[i] += w[i];
        L->mount.bias[i] = L->bias_sum[i] / (double)L->bias_count;
    }
}

/* Control: one controller period on the compensated, mapped reading. */
static void run_controller(hpfc_rt_loop *L, rt_cycle *k, const double w[6])
{
    const int n = L->ctrl->chain.n;
    hpfc_status st;
    int i;
    for (i = 0; i < n; ++i) {
        k->in.q[i] = L->joints.q[i];
        k->in.qd[i] = L->joints.qd[i];
    }
    st = hpfc_wrench_to_tcp(&L->mount, w, k->in.wrench);
    /* the reference's clock starts with control, after the bias window */
    L->ref_fn(L->ref_user, k->t - L->cfg.bias_time_s, &k->in.ref);
    k->in.dt = k->dt;
    if (st == HPFC_OK) st = hpfc_step(L->ctrl, &k->in, &k->out);
    k->ran = 1;
    /* the supervisor changes the gain for the next period, never this command */
    if (st == HPFC_OK && L->sup) st = hpfc_sup_step(L->sup, L->ctrl, &k->out);
    if (st != HPFC_OK) {
        L->stats.ctrl_status = st;
        begin_stop(L, HPFC_RT_CONTROLLER_FAULT, k->t);
    } else {
        k->qdd = k->out.qdd_c;
        if (force_beyond(&L->cfg, k->in.wrench)) begin_stop(L, HPFC_RT_FORCE_LIMIT, k->t);
    }
}

/* Control stage: the bias window at rest, then the controller; while a ramp runs, the
 * force limits still hold: a force beyond them turns it into the fast stop (the stop's
 * first reason is kept). */
static void stage_control(hpfc_rt_loop *L, rt_cycle *k)
{
    static const double zero[HPFC_MAX_DOF];
    double w[6], f[6];
    if (!L->have_joints || !L->have_wrench) return;
    if (!L->stopping) {
        const hpfc_status pst = compensated(L, w);
        if (pst != HPFC_OK) {
            /* a payload model that cannot be applied must not feed a zero wrench */
            L->stats.ctrl_status = pst;
            begin_stop(L, HPFC_RT_CONTROLLER_FAULT, k->t);
        } else if (k->t < L->cfg.bias_time_s) {
            bias_sample(L, w);
            k->qdd = zero;
        } else {
            run_controller(L, k, w);
        }
    } else if (!L->guard.fast && k->t >= L->cfg.bias_time_s && compensated(L, w) == HPFC_OK &&
               hpfc_wrench_to_tcp(&L->mount, w, f) == HPFC_OK && force_beyond(&L->cfg, f)) {
        begin_stop(L, HPFC_RT_FORCE_LIMIT, k->t);
    }
}

/* Guard and send: nothing leaves here that is not finite and within the limits. Before
 * the first sample of each kind there is nothing to control: the command stays at rest
 * (a NULL qdd would make the guard stop for good). */
static void stage_guard_send(hpfc_rt_loop *L, rt_cycle *k)
{
    static const double rest[HPFC_MAX_DOF];
    const hpfc_rt_cfg *c = &L->cfg;
    const int n = L->ctrl->chain.n;
    hpfc_port_cmd cmd;
    int i;
    if (!L->stopping && k->qdd == NULL) k->qdd = rest;
    hpfc_guard_step(&L->guard, L->stopping ? NULL : k->qdd, k->dt, &k->g);
    if (k->g.flags & (HPFC_GUARD_VEL_CLAMP | HPFC_GUARD_ACC_CLAMP)) L->stats.guard_clamps++;
    /* the guard stopping on its own (a period it cannot integrate, a non-finite command)
     * is a stop of the loop too, with its own reason */
    if (!L->stopping && (k->g.flags & (HPFC_GUARD_BAD_DT | HPFC_GUARD_NONFINITE)))
        begin_stop(L, HPFC_RT_GUARD, k->t);
    if (!L->have_joints) {
        if (L->stopping) k->g.flags |= HPFC_GUARD_STOPPED; /* never commanded: no ramp */
        return;
    }
    memset(&cmd, 0, sizeof cmd);
    cmd.kind = c->cmd_kind;
    cmd.n = n;
    for (i = 0; i < n; ++i) {
        cmd.v[i] = c->cmd_kind == HPFC_CMD_POSITION ? k->g.q[i] : k->g.v[i];
        if (!isfinite(cmd.v[i])) {
            L->stats.nonfinite_cmds++;
            cmd.v[i] = c->cmd_kind == HPFC_CMD_POSITION ? L->joints.q[i] : 0.0;
        }
        if (fabs(k->g.v[i]) > L->stats.max_abs_cmd) L->stats.max_abs_cmd = fabs(k->g.v[i]);
    }
    cmd.echo_seq = L->joints.seq;
    cmd.stop = (k->g.flags & HPFC_GUARD_STOPPED) ? 1 : 0;
    if (L->port->ops->write_cmd(L->port, &cmd) < 0) begin_stop(L, HPFC_RT_PORT_ERROR, k->t);
}

/* The row handed to the log ring (no formatting, no write here). */
static void log_push(hpfc_rt_loop *L, const rt_cycle *k)
{
    hpfc_rt_log_row w;
    int i, n = L->ctrl->chain.n;
    if (!L->log) return;
    w.t = k->t;
    w.n = n;
    for (i = 0; i < n; ++i) {
        w.q[i] = k->in.q[i];
        w.qd[i] = k->in.qd[i];
        w.qdd[i] = k->ran ? k->out.qdd_c[i] : 0.0;
        w.v[i] = k->g.v[i];
    }
    for (i = 0; i < 6; ++i) w.wrench[i] = k->in.wrench[i];
    w.status = k->ran ? (int)k->out.status : -1;
    w.reason = (int)L->stats.reason;
    w.guard_flags = k->g.flags;
    w.mode = k->ran ? (int)k->out.mode : -1;
    w.sup_index = L->sup ? L->sup->index : 0.0;
    w.sup_scale = L->sup ? L->sup->scale : 1.0;
    w.sup_events = L->sup ? L->sup->events : 0u;
    if (hpfc_rt_log_push(L->log, &w)) L->stats.log_dropped++;
}

/* Account: the log row, the observer, the compute time and the overrun streak. */
static void stage_account(hpfc_rt_loop *L, const rt_cycle *k)
{
    const hpfc_rt_cfg *c = &L->cfg;
    uint64_t end;
    log_push(L, k);
    if (L->on_cycle) L->on_cycle(L->on_cycle_user, k->t, &k->in, &k->out, k->ran, k->g.v, k->g.flags);
    /* overrun: this cycle ended after the next deadline */
    end = L->port->now_ns ? L->port->now_ns() : k->now_ns;
    hist_add(&L->stats.compute, (int64_t)(end - k->now_ns));
    if (end > k->deadline_ns + c->period_ns) {
        L->stats.overruns++;
        if (++L->overrun_streak > (int)L->stats.max_overrun_streak)
            L->stats.max_overrun_streak = (uint64_t)L->overrun_streak;
        if (L->overrun_streak >= c->max_overrun_streak) begin_stop(L, HPFC_RT_OVERRUN_STREAK, k->t);
    } else {
        L->overrun_streak = 0;
    }
}

hpfc_rt_reason hpfc_rt_cycle(hpfc_rt_loop *L, uint64_t deadline_ns, uint64_t now_ns)
{
    rt_cycle k;
    memset(&k, 0, sizeof k);
    k.deadline_ns = deadline_ns;
    k.now_ns = now_ns;
    stage_clock(L, &k);
    stage_read(L, &k);
    stage_watchdog(L, &k);
    stage_control(L, &k);
    stage_guard_send(L, &k);
    stage_account(L, &k);
    if (L->stopping && (k.g.flags & HPFC_GUARD_STOPPED)) {
        L->stats.t_end = k.t;
        return L->stats.reason;
    }
    return HPFC_RT_RUNNING;
}

hpfc_rt_reason hpfc_rt_run(hpfc_rt_loop *L, const volatile sig_atomic_t *stop_flag, char *err,
                           size_t errlen)
{
    struct timespec ts;
    uint64_t next;
    hpfc_rt_reason r = HPFC_RT_RUNNING;
    err[0] = 0;
    if (L->cfg.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE))
        (void)snprintf(err, errlen, "mlockall failed: %s (continuing)", strerror(errno));
    if (L->cfg.cpu >= 0) {
        cpu_set_t set;
        CPU_ZERO(&set);
        CPU_SET((size_t)L->cfg.cpu, &set);
        if (sched_setaffinity(0, sizeof set, &set))
            (void)snprintf(err, errlen, "CPU affinity %d failed: %s (continuing)", L->cfg.cpu, strerror(errno));
    }
    if (L->cfg.sched_fifo_prio > 0) {
        struct sched_param sp;
        memset(&sp, 0, sizeof sp);
        sp.sched_priority = L->cfg.sched_fifo_prio;
        if (sched_setscheduler(0, SCHED_FIFO, &sp))
            (void)snprintf(err, errlen, "SCHED_FIFO %d failed: %s (continuing)", L->cfg.sched_fifo_prio,
                           strerror(errno));
    }
    next = hpfc_port_clock_ns() + L->cfg.period_ns;
    for (;;) {
        uint64_t now;
        ts.tv_sec = (time_t)(next / 1000000000u);
        ts.tv_nsec = (long)(next % 1000000000u);
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
            if (stop_flag && *stop_flag) break;
        }
        now = hpfc_port_clock_ns();
        if (stop_flag && *stop_flag)
            begin_stop(L, HPFC_RT_REQUESTED, (double)(now - L->t0_ns) * 1e-9);
        r = hpfc_rt_cycle(L, next, now);
        if (r != HPFC_RT_RUNNING) break;
        next += L->cfg.period_ns;
        now = hpfc_port_clock_ns();
        /* after an overrun, resume on the next deadline still ahead: never burst */
        while (next <= now) {
            next += L->cfg.period_ns;
            L->stats.skipped_periods++;
        }
    }
    return r;
}

/* A JSON number, or null when x is not finite (JSON has no inf or nan). */
static void json_num(FILE *f, const char *name, double x, int prec, int comma)
{
    if (isfinite(x)) (void)fprintf(f, "\"%s\":%.*g%s", name, prec, x, comma ? "," : "");
    else (void)fprintf(f, "\"%s\":null%s", name, comma ? "," : "");
}

static void hist_json(FILE *f, const char *name, const hpfc_rt_hist *h)
{
    (void)fprintf(f, "\"%s\":{\"count\":%llu,", name, (unsigned long long)h->count);
    json_num(f, "min_us", (double)h->min_ns * 1e-3, 6, 1);
    json_num(f, "mean_us", h->count ? h->sum_ns / (double)h->count * 1e-3 : 0.0, 6, 1);
    json_num(f, "p50_us", hpfc_rt_hist_percentile(h, 0.50) * 1e-3, 6, 1);
    json_num(f, "p99_us", hpfc_rt_hist_percentile(h, 0.99) * 1e-3, 6, 1);
    json_num(f, "p999_us", hpfc_rt_hist_percentile(h, 0.999) * 1e-3, 6, 1);
    json_num(f, "max_us", (double)h->max_ns * 1e-3, 6, 0);
    (void)fprintf(f, "}");
}

void hpfc_rt_stats_json(FILE *f, const hpfc_rt_stats *s)
{
    (void)fprintf(f, "{\"reason\":\"%s\",\"controller_status\":\"%s\",\"cycles\":%llu,"
                     "\"overruns\":%llu,\"max_overrun_streak\":%llu,\"skipped_periods\":%llu,"
                     "\"sensor_stale_cycles\":%llu,\"joint_stale_cycles\":%llu,\"nonfinite_cmds\":%llu,"
                     "\"guard_clamps\":%llu,\"invalid_samples\":%llu,\"sensor_frozen_cycles\":%llu,"
                     "\"sensor_overrange_cycles\":%llu,\"log_dropped\":%llu,\"fast_stop\":%d,",
                  hpfc_rt_reason_str(s->reason), hpfc_status_str(s->ctrl_status),
                  (unsigned long long)s->cycles, (unsigned long long)s->overruns,
                  (unsigned long long)s->max_overrun_streak, (unsigned long long)s->skipped_periods,
                  (unsigned long long)s->sensor_stale_cycles, (unsigned long long)s->joint_stale_cycles,
                  (unsigned long long)s->nonfinite_cmds, (unsigned long long)s->guard_clamps,
                  (unsigned long long)s->invalid_samples,
                  (unsigned long long)s->sensor_frozen_cycles,
                  (unsigned long long)s->sensor_overrange_cycles,
                  (unsigned long long)s->log_dropped, s->fast_stop);
    json_num(f, "max_abs_cmd", s->max_abs_cmd, 6, 1);
    json_num(f, "t_stop_begin", s->t_stop_begin, 6, 1);
    json_num(f, "t_end", s->t_end, 6, 1);
    hist_json(f, "wake_latency", &s->wake_latency);
    (void)fprintf(f, ",");
    hist_json(f, "compute", &s->compute);
    (void)fprintf(f, "}");
}
