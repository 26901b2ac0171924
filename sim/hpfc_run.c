/* hpfc-run: the controller in its own process, talking to a robot through a port (udp:
 * HPJ joints and an ATI RDT sensor), in the real-time loop with its watchdog, as on the
 * robot. The scenario file gives the controller parameters and the reference. Prints the
 * loop statistics and the run's metrics as JSON; exit 0 only for a completed run. */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "metrics.h"
#include "port_socketcan.h"
#include "port_udp.h"
#include "reference.h"
#include "rtloop.h"
#include "scenario.h"

static volatile sig_atomic_t stop_flag;
static void on_signal(int sig) { (void)sig; stop_flag = 1; }

static sim_scenario sc;
static hpfc_pose tcp0;
static metrics mt;
static double max_fxy, max_abs_v, max_dfz_after, t_settle = -1.0;
static long nonfinite_sent;

static void ref_fn(void *user, double t, hpfc_ref *ref)
{
    (void)user;
    sim_reference(&sc, &tcp0, t, ref);
}

static void on_cycle(void *user, double t, const hpfc_input *in, const hpfc_output *o, int ran,
                     const double *v, unsigned flags)
{
    int i;
    (void)user;
    (void)flags;
    for (i = 0; i < 7; ++i) {
        if (!isfinite(v[i])) nonfinite_sent++;
        else if (fabs(v[i]) > max_abs_v) max_abs_v = fabs(v[i]);
    }
    if (ran && o->status == HPFC_OK) {
        double phi[METRICS_PHI] = {o->phi_eq[0], o->phi_eq[1], o->phi_eq[2], o->phi_in};
        double fxy = hypot(in->wrench[0], in->wrench[1]);
        double err = hypot(in->ref.pose.p[0] - o->tcp.p[0], in->ref.pose.p[1] - o->tcp.p[1]);
        int use = 1, k;
        for (k = 0; k < sc.n_obst_area; ++k) {
            const double *a = sc.obst_area[k];
            if (in->ref.pose.p[0] >= a[0] && in->ref.pose.p[0] <= a[2] && in->ref.pose.p[1] >= a[1] &&
                in->ref.pose.p[1] <= a[3])
                use = 0;
        }
        (void)metrics_push(&mt, o->qdd_c, phi, o->in_active, fxy, o->sigma_in, o->sigma_eq[0],
                           o->sigma_eq[1], o->sigma_eq[2], err, use);
        if (fxy > max_fxy) max_fxy = fxy;
        if (t_settle < 0.0 && fabs(o->sigma_eq[0]) < 1.5) t_settle = t;
        if (t_settle >= 0.0 && t > t_settle + 1.0 && fabs(o->sigma_eq[0]) > max_dfz_after)
            max_dfz_after = fabs(o->sigma_eq[0]);
    }
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: hpfc-run [options] [SCENARIO.ini]\n"
            "  --port udp|socketcan     joints over HPJ/UDP (default) or CiA 402 drives on CAN\n"
            "  --can IFACE              CAN interface for --port socketcan (can0)\n"
            "  --counts-per-rad X       drive units per rad and per rad/s (100000)\n"
            "  --robot ADDR[:PORT]      HPJ robot side (127.0.0.1:49200)\n"
            "  --sensor ADDR[:PORT]     ATI Net F/T RDT sensor (127.0.0.1:49152)\n"
            "  --cpf X --cpt X          the sensor's counts per N and per N m (1e6)\n"
            "  --duration S             run this long, then stop with a ramp (scenario run.duration)\n"
            "  --max-sensor-age-ms N    watchdog on the newest sensor sample (100)\n"
            "  --max-joint-age-ms N     watchdog on the newest joint state (100)\n"
            "  --stop-time S            controlled stop: joints ramp to zero within S s (0.3)\n"
            "  --overrun-streak N       consecutive overruns that stop the loop (5)\n"
            "  --fifo PRIO              SCHED_FIFO priority 1..99 (default: normal scheduling)\n"
            "  --cpu N                  pin to CPU N\n"
            "  --lock                   mlockall\n"
            "  --log FILE.csv           per-cycle CSV\n"
            "  --set SECTION.KEY=VAL    scenario override (controller.*, reference.*)\n");
}

static int addr_port(const char *s, char *addr, size_t cap, uint16_t *port)
{
    const char *c = strrchr(s, ':');
    size_t n = c ? (size_t)(c - s) : strlen(s);
    if (n == 0 || n >= cap) return -1;
    memcpy(addr, s, n);
    addr[n] = 0;
    if (c) {
        char *e;
        long p = strtol(c + 1, &e, 10);
        if (*e || p < 1 || p > 65535) return -1;
        *port = (uint16_t)p;
    }
    return 0;
}

static int num(const char *s, double lo, double hi, double *out)
{
    char *e;
    double v;
    errno = 0;
    v = strtod(s, &e);
    if (e == s || *e || errno || !isfinite(v) || v < lo || v > hi) return -1;
    *out = v;
    return 0;
}

int main(int argc, char **argv)
{
    static hpfc_ctrl ctrl;
    static hpfc_rt_loop L;
    static hpfc_port port;
    static hpfc_port_udp udp;
    static hpfc_port_socketcan scan;
    const char *port_kind = "udp", *can_if = "can0";
    double cpr = 1e5;
    hpfc_port_udp_cfg uc;
    hpfc_chain chain;
    hpfc_sensor_mount mount;
    hpfc_limits lim;
    hpfc_rt_cfg cfg;
    metrics_result mr;
    char err[300], raddr[64] = "127.0.0.1", saddr[64] = "127.0.0.1";
    uint16_t rport = 49200, sport = 49152;
    const char *scen = NULL, *logpath = NULL;
    double cpf = 1e6, cpt = 1e6, duration = -1.0, sens_age = 100, joint_age = 100, stop_time = 0.3;
    double streak = 5, fifo = 0, cpu = -1;
    int i, lock = 0, pass, rc;
    FILE *log = NULL;
    hpfc_rt_reason why;

    if (sim_scenario_default(&sc, err, sizeof err)) return 2;
    for (pass = 0; pass < 2; ++pass)
        for (i = 1; i < argc; ++i) {
            const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
            int bad = 0;
            if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
                usage(stdout);
                return 0;
            }
            if (!strcmp(a, "--lock")) {
                lock = 1;
                continue;
            }
            if (a[0] != '-') {
                if (pass == 0) {
                    if (scen) {
                        fprintf(stderr, "hpfc-run: more than one scenario\n");
                        return 2;
                    }
                    scen = a;
                    if (sim_scenario_load(&sc, a, err, sizeof err)) {
                        fprintf(stderr, "hpfc-run: %s\n", err);
                        return 2;
                    }
                }
                continue;
            }
            if (!v) {
                fprintf(stderr, "hpfc-run: %s needs a value\n", a);
                usage(stderr);
                return 2;
            }
            ++i;
            if (pass == 0) continue;
            err[0] = 0;
            if (!strcmp(a, "--robot")) bad = addr_port(v, raddr, sizeof raddr, &rport);
            else if (!strcmp(a, "--port")) {
                port_kind = v;
                bad = strcmp(v, "udp") && strcmp(v, "socketcan");
            } else if (!strcmp(a, "--can")) can_if = v;
            else if (!strcmp(a, "--counts-per-rad")) bad = num(v, 1e-3, 1e12, &cpr);
            else if (!strcmp(a, "--sensor")) bad = addr_port(v, saddr, sizeof saddr, &sport);
            else if (!strcmp(a, "--cpf")) bad = num(v, 1e-6, 1e12, &cpf);
            else if (!strcmp(a, "--cpt")) bad = num(v, 1e-6, 1e12, &cpt);
            else if (!strcmp(a, "--duration")) bad = num(v, 0.01, 1e7, &duration);
            else if (!strcmp(a, "--max-sensor-age-ms")) bad = num(v, 1, 10000, &sens_age);
            else if (!strcmp(a, "--max-joint-age-ms")) bad = num(v, 1, 10000, &joint_age);
            else if (!strcmp(a, "--stop-time")) bad = num(v, 0.01, 60, &stop_time);
            else if (!strcmp(a, "--overrun-streak")) bad = num(v, 1, 100000, &streak);
            else if (!strcmp(a, "--fifo")) bad = num(v, 1, 99, &fifo);
            else if (!strcmp(a, "--cpu")) bad = num(v, 0, 1023, &cpu);
            else if (!strcmp(a, "--log")) logpath = v;
            else if (!strcmp(a, "--set")) bad = sim_scenario_set(&sc, v, err, sizeof err);
            else {
                fprintf(stderr, "hpfc-run: unknown option '%s'\n", a);
                usage(stderr);
                return 2;
            }
            if (bad) {
                fprintf(stderr, "hpfc-run: bad value for %s: '%s' %s\n", a, v, err);
                return 2;
            }
        }
    if (sim_scenario_check(&sc, err, sizeof err)) {
        fprintf(stderr, "hpfc-run: %s\n", err);
        return 2;
    }
    if (duration < 0.0) duration = sc.duration;
    if (hpfc_robot_sawyer(&chain) != HPFC_OK || hpfc_kin_fk(&chain, sc.q0, &tcp0) != HPFC_OK) return 3;
    if (hpfc_init(&ctrl, &chain, &sc.params, NULL) != HPFC_OK) return 2;
    (void)hpfc_sensor_mount_from_chain(&chain, &mount);
    lim.n = chain.n;
    for (i = 0; i < chain.n; ++i) {
        lim.v_max[i] = chain.joint[i].vel_max;
        lim.a_max[i] = 10.0;
    }
    lim.stop_time_s = stop_time;

    hpfc_port_udp_config_default(&uc);
    uc.sensor.sensor_addr = saddr;
    uc.sensor.sensor_port = sport;
    uc.sensor.scale.counts_per_force = cpf;
    uc.sensor.scale.counts_per_torque = cpt;
    uc.joints.robot_addr = raddr;
    uc.joints.robot_port = rport;
    uc.joints.n = chain.n;
    if (!strcmp(port_kind, "socketcan")) {
        hpfc_port_socketcan_cfg cc;
        hpfc_port_socketcan_config_default(&cc, chain.n);
        cc.ifname = can_if;
        for (i = 0; i < chain.n; ++i) {
            cc.drives.drive[i].counts_per_rad = cpr;
            cc.drives.drive[i].counts_per_rad_s = cpr;
        }
        cc.use_sensor = 1;
        cc.sensor = uc.sensor;
        rc = hpfc_port_socketcan_open(&port, &scan, &cc, NULL, NULL);
        if (!rc) rc = hpfc_port_socketcan_enable(&port, (uint64_t)(sc.params.Ts * 1e9), 5000000000u);
    } else {
        rc = hpfc_port_udp_open(&port, &udp, &uc, NULL);
    }
    if (rc) {
        fprintf(stderr, "hpfc-run: %s port: %s\n", port_kind, port.err);
        if (port.ops) port.ops->close(&port);
        return 3;
    }
    memset(&cfg, 0, sizeof cfg);
    cfg.period_ns = (uint64_t)(sc.params.Ts * 1e9 + 0.5);
    cfg.duration_ns = (uint64_t)(duration * 1e9);
    cfg.max_sensor_age_ns = (uint64_t)(sens_age * 1e6);
    cfg.max_joint_age_ns = (uint64_t)(joint_age * 1e6);
    cfg.joint_wait_ns = cfg.period_ns / 4;
    cfg.max_overrun_streak = (int)streak;
    cfg.Fz_stop = sc.Fz_stop;
    cfg.Fxy_stop = sc.Fxy_stop;
    cfg.cmd_kind = HPFC_CMD_VELOCITY;
    cfg.sched_fifo_prio = (int)fifo;
    cfg.lock_memory = lock;
    cfg.cpu = (int)cpu;
    cfg.bias_time_s = sc.bias_time;
    if (hpfc_rt_init(&L, &cfg, &port, &ctrl, &mount, &lim, ref_fn, NULL, err, sizeof err)) {
        fprintf(stderr, "hpfc-run: %s\n", err);
        port.ops->close(&port);
        return 2;
    }
    if (logpath && !(log = fopen(logpath, "w"))) {
        perror(logpath);
        port.ops->close(&port);
        return 2;
    }
    L.log = log;
    L.on_cycle = on_cycle;
    if (metrics_init(&mt, chain.n, sc.params.Ts, (size_t)(duration / sc.params.Ts) + 16)) return 3;
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    why = hpfc_rt_run(&L, &stop_flag, err, sizeof err);
    if (err[0]) fprintf(stderr, "hpfc-run: %s\n", err);
    port.ops->close(&port);
    if (log) fclose(log);
    metrics_finish(&mt, &mr);
    printf("{\"loop\":");
    hpfc_rt_stats_json(stdout, &L.stats);
    printf(",\"port\":{\"joint_msgs\":%llu,\"joint_lost\":%llu,\"joint_dup_or_old\":%llu,"
           "\"wrench_msgs\":%llu,\"wrench_lost\":%llu,\"wrench_dup_or_old\":%llu,\"rejected\":%llu,"
           "\"cmds_sent\":%llu},",
           (unsigned long long)port.stats.joint_msgs, (unsigned long long)port.stats.joint_lost,
           (unsigned long long)port.stats.joint_dup_or_old, (unsigned long long)port.stats.wrench_msgs,
           (unsigned long long)port.stats.wrench_lost, (unsigned long long)port.stats.wrench_dup_or_old,
           (unsigned long long)port.stats.rejected, (unsigned long long)port.stats.cmds_sent);
    printf("\"metrics\":{\"TEC\":%.6g,\"MCA\":%.6g,\"CCA\":%.6g,\"E_eq_z\":%.6g,\"E_eq_ab\":%.6g,"
           "\"ERT\":%.6g,\"max_F_xy\":%.6g,\"active_phases\":%d,\"t_settle\":%.6g,"
           "\"max_dFz_after\":%.6g,\"max_abs_cmd\":%.6g,\"nonfinite_cmds\":%ld}}\n",
           mr.TEC, mr.MCA, mr.CCA, mr.E_eq_z, mr.E_eq_ab, mr.ERT, max_fxy, mr.active_phases, t_settle,
           max_dfz_after, max_abs_v, nonfinite_sent);
    metrics_free(&mt);
    fprintf(stderr, "hpfc-run: stopped: %s at %.2f s (ramp finished at %.2f s)\n", hpfc_rt_reason_str(why),
            L.stats.t_stop_begin, L.stats.t_end);
    return why == HPFC_RT_DONE ? 0 : 1;
}
