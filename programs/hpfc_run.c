/* hpfc-run: the controller in its own process, talking to a robot through a port (udp:
 * HPJ joints and an ATI RDT sensor; socketcan: CiA 402 drives; rsi: a KUKA robot over
 * RSI-Ethernet and the RDT sensor; egm: an ABB robot over EGM and the RDT sensor), in
 * the real-time loop
 * with its watchdog, as on the robot. The scenario file gives the arm, the controller
 * parameters, the reference, the guard's limits, the transports and the watchdog; the
 * options override it. Links no simulator. Prints the loop statistics and the run's
 * metrics as JSON; exit 0 only for a completed run, 2 for a usage error or when the log
 * or the JSON could not be written. */
#include <arpa/inet.h>
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "job.h"
#include "logwriter.h"
#include "metrics.h"
#include "netft_fetch.h"
#include "output.h"
#include "port_egm.h"
#include "port_rsi.h"
#include "port_socketcan.h"
#include "port_udp.h"
#include "rt_setup.h"
#include "rtloop.h"
#include "scenario.h"

static volatile sig_atomic_t stop_flag;
static void on_signal(int sig) { (void)sig; stop_flag = 1; }

static sim_scenario sc;
static metrics mt;
static double max_fxy, max_abs_v, max_dfz_after, t_settle = -1.0;
static long nonfinite_sent;

static sim_job job;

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
    if (ran && o->status == HPFC_OK) (void)sim_job_observe(&job, t - sc.bias_time, o);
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
            "The scenario's [robot], [limits], [port] and [watchdog] sections configure the cell\n"
            "(docs/scenarios.md); each option below overrides its key.\n"
            "  --port udp|socketcan|rsi|egm  joints over HPJ/UDP (default), CiA 402 drives on CAN, a\n"
            "                           KUKA robot over RSI-Ethernet (docs/rsi.md) or an ABB robot over\n"
            "                           EGM (docs/egm.md) (port.kind)\n"
            "  --rsi ADDR[:PORT]        where we listen for the robot's RSI datagrams: its config\n"
            "                           file's IP_NUMBER and PORT (port.rsi: 127.0.0.1:49252)\n"
            "  --rsi-cycle-ms N         the robot's interpolation cycle (port.rsi_cycle_ms: 4)\n"
            "  --rsi-max-delta-deg X    correction change per robot cycle at most (port.rsi_max_delta_deg: 0.1)\n"
            "  --egm ADDR[:PORT]        where we listen for the robot's EgmRobot messages: its UDPUC\n"
            "                           device's remote address and port (port.egm: 127.0.0.1:6510)\n"
            "  --egm-cycle-ms N         EGM's sample time, \\SampleRate (port.egm_cycle_ms: 4)\n"
            "  --egm-max-delta-deg X    planned change per EGM sample at most (port.egm_max_delta_deg: 0.1)\n"
            "  --can IFACE              CAN interface for --port socketcan (port.can: can0)\n"
            "  --counts-per-rad X       drive units per rad and per rad/s (port.counts_per_rad: 100000)\n"
            "  --robot MODEL|FILE.urdf  the arm: sawyer, panda, iiwa14 or a URDF file (robot.model: sawyer)\n"
            "  --robot-base LINK --robot-tip LINK   the URDF chain's ends (robot.base, robot.tip)\n"
            "  --joints ADDR[:PORT]     HPJ robot side (port.joints: 127.0.0.1:49200)\n"
            "  --joint-local-port P     our HPJ source port, for a robot side that serves a configured\n"
            "                           controller (hpfc-plant --controller; port.joints_local_port,\n"
            "                           default: any free port)\n"
            "  --sensor ADDR[:PORT]     ATI Net F/T RDT sensor (port.sensor: 127.0.0.1:49152)\n"
            "  --local ADDR             local address of both sockets (port.local; default 127.0.0.1\n"
            "                           when the robot and the sensor are on loopback, else any interface)\n"
            "  --cpf X --cpt X          the sensor's counts per N and per N m (port.cpf, port.cpt); both or\n"
            "                           neither: without them they are read from the sensor's calibration\n"
            "                           page http://SENSOR/netftapi2.xml at start-up (docs/rdt.md)\n"
            "  --sensor-http P          that page's TCP port (port.sensor_http: 80)\n"
            "  --duration S             control this long after the bias window, then stop with a\n"
            "                           ramp (run.duration)\n"
            "  --max-sensor-age-ms N    watchdog on the newest sensor sample (watchdog.max_sensor_age_ms: 100)\n"
            "  --max-joint-age-ms N     watchdog on the newest joint state (watchdog.max_joint_age_ms: 100)\n"
            "  --max-frozen-ms N        watchdog on a hung sensor: fresh samples whose six values\n"
            "                           stay identical this long; 0 = off (watchdog.max_frozen_ms: 100)\n"
            "  --sensor-range LIST      the sensor's range Fx,Fy,Fz,Tx,Ty,Tz in N and N m, or 0 = no\n"
            "                           range check (sensor.range: 250,250,1000,6,6,3.4)\n"
            "  --sat-frac X             a raw reading at X of its range is a saturated sensor\n"
            "                           (watchdog.sat_frac: 0.98)\n"
            "  --stop-time S            controlled stop: joints ramp to zero within S s (limits.stop_time:\n"
            "                           0.3); a force stop or a sensor fault stops every joint at a_max instead\n"
            "  --overrun-streak N       consecutive overruns that stop the loop (watchdog.overrun_streak: 5)\n"
            "  --fifo PRIO              SCHED_FIFO priority 1..99 (default: normal scheduling)\n"
            "  --cpu N                  pin to CPU N\n"
            "  --lock                   mlockall\n"
            "  --log FILE.csv           per-cycle CSV\n"
            "  --set SECTION.KEY=VAL    any scenario key (robot.model=panda, limits.a_max=5, ...)\n"
            "Prints one JSON object (a non-finite metric is null). Exit status: 0 the run\n"
            "completed, 1 it stopped early, 2 usage error or output write error, 3 port failed.\n");
}

/* What only the command line sets: where this process runs, and its outputs. */
typedef struct {
    const char *logpath;
    double fifo, cpu;
    int lock;
} run_opts;

/* "0" (no range check) or six comma-separated non-negative numbers */
static int range_list(const char *v, double out[6])
{
    char buf[200], *tok, *save = NULL;
    int i = 0;
    if (!strcmp(v, "0")) {
        for (i = 0; i < 6; ++i) out[i] = 0.0;
        return 0;
    }
    if (strlen(v) >= sizeof buf) return -1;
    strcpy(buf, v);
    for (tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if (i >= 6 || cli_num(tok, 0, 1e9, &out[i])) return -1;
        i++;
    }
    return i == 6 ? 0 : -1;
}

/* 1 for an IPv4 address in 127.0.0.0/8 */
static int is_loopback(const char *a)
{
    struct in_addr ia;
    return inet_pton(AF_INET, a, &ia) == 1 && (ntohl(ia.s_addr) >> 24) == 127u;
}

/* The options that are scenario keys, by their key (one checker: the scenario's). */
static const cli_key_flag key_of[] = {
    {"--port", "port.kind"}, {"--rsi", "port.rsi"}, {"--rsi-cycle-ms", "port.rsi_cycle_ms"},
    {"--rsi-max-delta-deg", "port.rsi_max_delta_deg"}, {"--egm", "port.egm"},
    {"--egm-cycle-ms", "port.egm_cycle_ms"}, {"--egm-max-delta-deg", "port.egm_max_delta_deg"}, {"--can", "port.can"}, {"--counts-per-rad", "port.counts_per_rad"},
    {"--joints", "port.joints"}, {"--joint-local-port", "port.joints_local_port"},
    {"--sensor", "port.sensor"}, {"--local", "port.local"}, {"--cpf", "port.cpf"},
    {"--cpt", "port.cpt"}, {"--sensor-http", "port.sensor_http"}, {"--duration", "run.duration"},
    {"--max-sensor-age-ms", "watchdog.max_sensor_age_ms"},
    {"--max-joint-age-ms", "watchdog.max_joint_age_ms"},
    {"--max-frozen-ms", "watchdog.max_frozen_ms"}, {"--sat-frac", "watchdog.sat_frac"},
    {"--stop-time", "limits.stop_time"}, {"--overrun-streak", "watchdog.overrun_streak"},
};

static int on_flag(void *user, const char *a, const char *v, char *err, size_t errlen)
{
    run_opts *o = user;
    int r = cli_key_flag_apply(&sc, key_of, sizeof key_of / sizeof key_of[0], a, v, err, errlen);
    if (r != 1) return r;
    if (!strcmp(a, "--lock")) { o->lock = 1; return 0; }
    if (!strcmp(a, "--log")) { o->logpath = v; return 0; }
    if (!strcmp(a, "--sensor-range")) return range_list(v, sc.sensor.range);
    if (!strcmp(a, "--fifo")) return cli_num(v, 1, 99, &o->fifo);
    if (!strcmp(a, "--cpu")) return cli_num(v, 0, 1023, &o->cpu);
    return 1;
}

/* The sensor's counts per N and per N m: the configuration's when it gives them (both),
 * else its calibration page's, fetched here once, before the loop exists. Says which on
 * stderr. 0, or -1 after a message. */
static int sensor_scale(sim_cell_cfg *c)
{
    hpfc_netft_fetch_cfg fc;
    hpfc_netft_calib cal;
    char e[400];
    if ((c->cpf > 0.0) != (c->cpt > 0.0)) {
        fprintf(stderr, "hpfc-run: give both port.cpf and port.cpt, or neither (then the sensor's page gives both)\n");
        return -1;
    }
    if (c->cpf > 0.0) {
        fprintf(stderr, "hpfc-run: sensor scale from the configuration: %.9g counts per N, %.9g counts per N m\n",
                c->cpf, c->cpt);
        return 0;
    }
    hpfc_netft_fetch_config_default(&fc);
    fc.addr = c->sensor_addr;
    fc.port = c->sensor_http_port;
    if (hpfc_netft_fetch(&fc, &cal, e, sizeof e)) {
        fprintf(stderr, "hpfc-run: sensor scale: %s; give port.cpf and port.cpt (--cpf, --cpt) to run without the page\n", e);
        return -1;
    }
    c->cpf = cal.counts_per_N;
    c->cpt = cal.counts_per_Nm;
    fprintf(stderr, "hpfc-run: sensor scale from the sensor's page http://%s:%u%s: cfgcpf %.9g per %s, cfgcpt %.9g per %s"
                    " = %.9g counts per N, %.9g counts per N m (serial '%s', configuration %d, calibration %d)\n",
            c->sensor_addr, (unsigned)c->sensor_http_port, fc.path, cal.cfgcpf, cal.force_name, cal.cfgcpt,
            cal.torque_name, cal.counts_per_N, cal.counts_per_Nm, cal.serial, cal.cfg_index, cal.cal_index);
    return 0;
}

/* Opens the transports of the scenario's [port]; 0, or the port's error. */
static int open_port(hpfc_port *port, hpfc_port_udp *udp, hpfc_port_socketcan *scan,
                     hpfc_port_rsi *rsi, hpfc_port_egm *egm, const sim_cell_cfg *c, int n, int fifo)
{
    hpfc_port_udp_cfg uc;
    int i, rc;
    /* Bound to loopback when both peers are there: no other host can reach the sockets
     * (and the README's promise holds); a cell network needs the interface's address. */
    const char *local = c->local_addr[0] ? c->local_addr
                        : is_loopback(c->sensor_addr) &&
                                  (c->kind == SIM_PORT_RSI || c->kind == SIM_PORT_EGM || is_loopback(c->joints_addr)) ? "127.0.0.1"
                                                                                           : NULL;
    hpfc_port_udp_config_default(&uc);
    uc.sensor.sensor_addr = c->sensor_addr;
    uc.sensor.local_addr = local;
    uc.joints.local_addr = local;
    uc.sensor.sensor_port = c->sensor_port;
    uc.sensor.scale.counts_per_force = c->cpf;
    uc.sensor.scale.counts_per_torque = c->cpt;
    uc.joints.robot_addr = c->joints_addr;
    uc.joints.robot_port = c->joints_port;
    uc.joints.n = n;
    uc.joints.local_port = c->joints_local_port;
    if (c->kind == SIM_PORT_SOCKETCAN) {
        hpfc_port_socketcan_cfg cc;
        hpfc_port_socketcan_config_default(&cc, n);
        cc.ifname = c->can_if;
        for (i = 0; i < n; ++i) {
            cc.drives.drive[i].counts_per_rad = c->counts_per_rad;
            cc.drives.drive[i].counts_per_rad_s = c->counts_per_rad;
        }
        cc.use_sensor = 1;
        cc.sensor = uc.sensor;
        rc = hpfc_port_socketcan_open(port, scan, &cc, NULL, NULL);
        if (!rc) rc = hpfc_port_socketcan_enable(port, (uint64_t)(sc.params.Ts * 1e9), 5000000000u);
        return rc;
    }
    if (c->kind == SIM_PORT_RSI) {
        hpfc_port_rsi_cfg rcfg;
        hpfc_port_rsi_config_default(&rcfg);
        rcfg.sensor = uc.sensor;
        rcfg.listen_addr = c->rsi_addr;
        rcfg.listen_port = c->rsi_port;
        rcfg.n = n;
        rcfg.cycle_s = c->rsi_cycle_ms * 1e-3;
        rcfg.max_delta_deg = c->rsi_max_delta_deg;
        for (i = 0; i < 6; ++i) rcfg.sign[i] = c->rsi_sign[i];
        rcfg.fifo_prio = fifo;
        return hpfc_port_rsi_open(port, rsi, &rcfg, NULL);
    }
    if (c->kind == SIM_PORT_EGM) {
        hpfc_port_egm_cfg ecfg;
        hpfc_port_egm_config_default(&ecfg);
        ecfg.sensor = uc.sensor;
        ecfg.listen_addr = c->egm_addr;
        ecfg.listen_port = c->egm_port;
        ecfg.n = n;
        ecfg.cycle_s = c->egm_cycle_ms * 1e-3;
        ecfg.max_delta_deg = c->egm_max_delta_deg;
        for (i = 0; i < 7; ++i) ecfg.sign[i] = c->egm_sign[i];
        ecfg.fifo_prio = fifo;
        return hpfc_port_egm_open(port, egm, &ecfg, NULL);
    }
    return hpfc_port_udp_open(port, udp, &uc, NULL);
}

int main(int argc, char **argv)
{
    static hpfc_ctrl ctrl;
    static hpfc_sup sup;
    static hpfc_rt_loop L;
    static hpfc_port port;
    static hpfc_port_udp udp;
    static hpfc_port_socketcan scan;
    static hpfc_port_rsi rsi;
    static hpfc_port_egm egm;
    static hpfc_rt_log_ring ring;
    static hpfc_rt_log_writer logw;
    static const char *const switches[] = {"--lock", NULL};
    hpfc_chain chain, cchain;
    hpfc_sensor_mount mount;
    hpfc_limits lim;
    hpfc_rt_cfg cfg;
    metrics_result mr;
    char err[300];
    run_opts o = {NULL, 0, -1, 0};
    int rc, out_bad = 0;
    FILE *log = NULL;
    hpfc_rt_reason why;
    const char *port_kind;

    rc = cli_parse(argc, argv, "hpfc-run", &sc, switches, on_flag, &o, usage);
    if (rc) return rc == 1 ? 0 : 2;
    if (sim_scenario_arm(&sc, &chain, &cchain, err, sizeof err) || sim_job_init(&job, &sc, &ctrl, &chain)) {
        fprintf(stderr, "hpfc-run: robot.model '%s': %s\n", sc.robot, err);
        return 2;
    }
    {
        const char *bad = NULL;
        hpfc_status st = hpfc_init(&ctrl, &cchain, &sc.params, &bad);
        if (st != HPFC_OK) {
            fprintf(stderr, "hpfc-run: controller parameters: %s%s%s\n", hpfc_status_str(st),
                    bad ? ": " : "", bad ? bad : "");
            return 2;
        }
    }
    (void)hpfc_sensor_mount_from_chain(&chain, &mount);
    /* the loop as hpfc-sim configures it (host/rt_setup.c): --duration is the control
     * time after the bias window, as there */
    if (sim_rt_setup(&sc, &chain, &cfg, &lim, err, sizeof err)) {
        fprintf(stderr, "hpfc-run: %s\n", err);
        return 2;
    }
    port_kind = sc.cell.kind == SIM_PORT_SOCKETCAN ? "socketcan" : sc.cell.kind == SIM_PORT_RSI ? "rsi"
                : sc.cell.kind == SIM_PORT_EGM ? "egm" : "udp";
    if (sc.cell.kind == SIM_PORT_RSI && chain.n > HPFC_RSI_AXES) {
        fprintf(stderr, "hpfc-run: rsi port: A1..A6 carry %d joints, the arm has %d\n", HPFC_RSI_AXES, chain.n);
        return 2;
    }
    if (sc.cell.kind == SIM_PORT_EGM && chain.n != HPFC_EGM_ARM_JOINTS && chain.n != HPFC_EGM_MAX_JOINTS) {
        fprintf(stderr, "hpfc-run: egm port: an ABB arm of 6 joints, or 7 (YuMi), not %d\n", chain.n);
        return 2;
    }
    if (sensor_scale(&sc.cell)) return 3;
    if (open_port(&port, &udp, &scan, &rsi, &egm, &sc.cell, chain.n, (int)o.fifo)) {
        fprintf(stderr, "hpfc-run: %s port: %s\n", port_kind, port.err);
        if (port.ops) port.ops->close(&port);
        return 3;
    }
    cfg.cmd_kind = HPFC_CMD_VELOCITY;
    cfg.sched_fifo_prio = (int)o.fifo;
    cfg.lock_memory = o.lock;
    cfg.cpu = (int)o.cpu;
    if (hpfc_rt_init(&L, &cfg, &port, &ctrl, &mount, &lim, sim_job_ref, &job, err, sizeof err)) {
        fprintf(stderr, "hpfc-run: %s\n", err);
        port.ops->close(&port);
        return 2;
    }
    /* the contact supervisor, when the scenario asks for it (docs/supervisor.md) */
    if (sc.params.sup_enable == 1.0) {
        if (hpfc_sup_init(&sup, &ctrl) != HPFC_OK) {
            fprintf(stderr, "hpfc-run: supervisor: parameter sup_t_window\n");
            port.ops->close(&port);
            return 2;
        }
        L.sup = &sup;
    }
    if (o.logpath && !(log = fopen(o.logpath, "w"))) {
        perror(o.logpath);
        port.ops->close(&port);
        return 2;
    }
    if (log) {
        /* the rows leave the loop's thread through the ring; this thread writes them */
        hpfc_rt_log_init(&ring);
        L.log = &ring;
        if (hpfc_rt_log_writer_start(&logw, &ring, log, chain.n)) {
            fprintf(stderr, "hpfc-run: --log: cannot start the log thread\n");
            port.ops->close(&port);
            return 3;
        }
    }
    L.on_cycle = on_cycle;
    if (metrics_init(&mt, chain.n, sc.params.Ts, (size_t)(sc.duration / sc.params.Ts) + 16)) return 3;
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    why = hpfc_rt_run(&L, &stop_flag, err, sizeof err);
    if (err[0]) fprintf(stderr, "hpfc-run: %s\n", err);
    port.ops->close(&port);
    if (log) {
        hpfc_rt_log_writer_stop(&logw);
        if (ring.dropped || ring.write_errors)
            fprintf(stderr, "hpfc-run: --log: %llu rows dropped (ring full), %llu not written\n",
                    (unsigned long long)ring.dropped, (unsigned long long)ring.write_errors);
        if (ring.write_errors) out_bad = 1;
        if (output_close(log, "hpfc-run", o.logpath)) out_bad = 1;
    }
    metrics_finish(&mt, &mr);
    {
        json_writer w;
        json_begin(&w, stdout);
        if (json_value_next(&w, "loop")) hpfc_rt_stats_json(stdout, &L.stats);
        json_object(&w, "port");
        json_uint(&w, "joint_msgs", (unsigned long long)port.stats.joint_msgs);
        json_uint(&w, "joint_lost", (unsigned long long)port.stats.joint_lost);
        json_uint(&w, "joint_dup_or_old", (unsigned long long)port.stats.joint_dup_or_old);
        json_uint(&w, "wrench_msgs", (unsigned long long)port.stats.wrench_msgs);
        json_uint(&w, "wrench_lost", (unsigned long long)port.stats.wrench_lost);
        json_uint(&w, "wrench_dup_or_old", (unsigned long long)port.stats.wrench_dup_or_old);
        json_uint(&w, "rejected", (unsigned long long)port.stats.rejected);
        json_uint(&w, "cmds_sent", (unsigned long long)port.stats.cmds_sent);
        json_uint(&w, "unrequested_bias", (unsigned long long)port.stats.unrequested_bias);
        json_close(&w);
        if (sc.cell.kind == SIM_PORT_RSI) {
            hpfc_port_rsi_stats rs;
            hpfc_port_rsi_stats_get(&rsi, &rs);
            json_object(&w, "rsi");
            json_uint(&w, "datagrams", (unsigned long long)rs.datagrams);
            json_uint(&w, "answers", (unsigned long long)rs.answers);
            json_uint(&w, "rejected", (unsigned long long)rs.rejected);
            json_uint(&w, "old", (unsigned long long)rs.old);
            json_uint(&w, "clamped", (unsigned long long)rs.clamped);
            json_uint(&w, "held", (unsigned long long)rs.held);
            json_uint(&w, "robot_delay", (unsigned long long)rs.robot_delay);
            json_number(&w, "max_answer_ms", (double)rs.max_answer_ns * 1e-6, 3);
            json_close(&w);
        }
        if (sc.cell.kind == SIM_PORT_EGM) {
            hpfc_port_egm_stats es;
            hpfc_port_egm_stats_get(&egm, &es);
            json_object(&w, "egm");
            json_uint(&w, "messages", (unsigned long long)es.messages);
            json_uint(&w, "answers", (unsigned long long)es.answers);
            json_uint(&w, "rejected", (unsigned long long)es.rejected);
            json_int(&w, "last_reject", es.last_reject);
            json_uint(&w, "seq_lost", (unsigned long long)es.seq.lost);
            json_uint(&w, "seq_duplicates", (unsigned long long)es.seq.duplicates);
            json_uint(&w, "seq_old", (unsigned long long)es.seq.old);
            json_uint(&w, "seq_restarts", (unsigned long long)es.seq.restarts);
            json_uint(&w, "not_ready", (unsigned long long)es.not_ready);
            json_int(&w, "motor_state", es.motor);
            json_int(&w, "mci_state", es.mci);
            json_int(&w, "rapid_state", es.rapid);
            json_uint(&w, "clamped", (unsigned long long)es.clamped);
            json_uint(&w, "held", (unsigned long long)es.held);
            json_number(&w, "max_answer_ms", (double)es.max_answer_ns * 1e-6, 3);
            json_close(&w);
        }
        json_object(&w, "metrics");
        json_number(&w, "TEC", mr.TEC, 6);
        json_number(&w, "MCA", mr.MCA, 6);
        json_number(&w, "CCA", mr.CCA, 6);
        json_number(&w, "E_eq_z", mr.E_eq_z, 6);
        json_number(&w, "E_eq_ab", mr.E_eq_ab, 6);
        json_number(&w, "ERT", mr.ERT, 6);
        json_number(&w, "max_F_xy", max_fxy, 6);
        json_int(&w, "active_phases", mr.active_phases);
        json_number(&w, "t_settle", t_settle, 6);
        json_number(&w, "max_dFz_after", max_dfz_after, 6);
        json_number(&w, "max_abs_cmd", max_abs_v, 6);
        json_int(&w, "nonfinite_cmds", nonfinite_sent);
        json_end(&w);
    }
    metrics_free(&mt);
    if (output_close(stdout, "hpfc-run", "standard output")) out_bad = 1;
    fprintf(stderr, "hpfc-run: stopped: %s at %.2f s (ramp finished at %.2f s)\n", hpfc_rt_reason_str(why),
            L.stats.t_stop_begin, L.stats.t_end);
    if (out_bad) return 2;
    return why == HPFC_RT_DONE ? 0 : 1;
}
