/* hpfc-ident: identifies the tool on the force/torque sensor (mass, centre of mass, the
 * sensor's bias) by moving the simulated arm, away from any contact, through static
 * wrist poses, averaging the sensor at each and solving the least squares of payload.h.
 * Prints one JSON object; exit 0 when the poses determined the payload. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "hpfc/payload.h"
#include "hpfc/robots.h"
#include "plant.h"
#include "sensor_model.h"

typedef struct {
    double settle, average;
} ident_opts;

static void usage(FILE *f)
{
    fprintf(f, "usage: hpfc-ident [options] [SCENARIO.ini]\n"
               "  --plant ode|cvode     plant (scenario run.plant)\n"
               "  --settle S            wait at each pose after the move (0.3)\n"
               "  --average S           average the sensor this long at each pose (0.5)\n"
               "  --set SECTION.KEY=VAL scenario override, e.g. plant.tool_mass=1.0\n");
}

static sim_scenario sc;

static int on_flag(void *user, const char *a, const char *v, char *err, size_t errlen)
{
    ident_opts *o = user;
    if (!strcmp(a, "--plant")) {
        char b[64];
        snprintf(b, sizeof b, "run.plant=%s", v);
        return sim_scenario_set(&sc, b, err, errlen) ? -1 : 0;
    }
    if (!strcmp(a, "--settle")) return cli_num(v, 0.0, 10.0, &o->settle);
    if (!strcmp(a, "--average")) return cli_num(v, 0.01, 10.0, &o->average);
    return 1;
}

int main(int argc, char **argv)
{
    /* wrist offsets from q0 (joints 4, 5, 6): gravity seen from six well spread directions */
    /* (joint 6 sits at 3.38 rad of its +-4.71: its offsets stay negative or small) */
    static const double pose[6][3] = {{0, 0, 0},       {0.9, 0, 0},      {-0.9, 0.4, 0},
                                      {0, 1.0, -1.2},  {0.6, -0.9, -2.4}, {-0.5, -0.5, 1.0}};
    static const double g_base[3] = {0.0, 0.0, -9.81};
    ident_opts o = {0.3, 0.5};
    sim_plant plant;
    sim_plant_state ps;
    sim_sensor sensor;
    hpfc_chain chain;
    hpfc_payload_ident id;
    hpfc_payload est;
    double qd_cmd[HPFC_MAX_DOF] = {0}, reading[6], cond = 0.0;
    int r, k, i;
    hpfc_status st;

    r = cli_parse(argc, argv, "hpfc-ident", &sc, NULL, on_flag, &o, usage);
    if (r) return r == 1 ? 0 : 2;
    /* in free air: the work surface far below the tool */
    sc.scene.target.center[2] -= 0.5;
    for (i = 0; i < sc.scene.nobst; ++i) sc.scene.obst[i].t_on = 1e300;
    if (hpfc_robot_sawyer(&chain) != HPFC_OK) return 3;
    memset(&plant, 0, sizeof plant);
    if ((sc.plant == SIM_PLANT_CVODE ? sim_plant_cvode_create(&plant, &sc.scene, &chain, sc.q0)
                                     : sim_plant_ode_create(&plant, &sc.scene, &chain, sc.q0))) {
        fprintf(stderr, "hpfc-ident: plant: %s\n", plant.err);
        return 3;
    }
    sim_sensor_init(&sensor, &sc.sensor, sc.seed);
    hpfc_payload_ident_init(&id);
    if (plant.read(&plant, &ps)) return 3;
    for (k = 0; k < 6; ++k) {
        double target[HPFC_MAX_DOF], acc[6] = {0}, g_s[3];
        int step, n_move = (int)(8.0 / sc.plant_dt), n_wait = (int)(o.settle / sc.plant_dt);
        int n_avg = (int)(o.average / sc.plant_dt), moved = 0;
        for (i = 0; i < chain.n; ++i) target[i] = sc.q0[i] + (i >= 4 ? pose[k][i - 4] : 0.0);
        /* move: a joint-space P law with a speed bound, until there and still */
        for (step = 0; step < n_move + n_wait + n_avg; ++step) {
            double emax = 0.0;
            for (i = 0; i < chain.n; ++i) {
                double e = target[i] - ps.q[i];
                qd_cmd[i] = fmax(-0.6, fmin(0.6, 3.0 * e));
                emax = fmax(emax, fabs(e));
            }
            if (!moved && emax < 1e-4) {
                moved = 1;
                step = n_move; /* from here: settle, then average */
            }
            if (plant.step(&plant, qd_cmd, sc.plant_dt) || plant.read(&plant, &ps)) {
                fprintf(stderr, "hpfc-ident: plant: %s\n", plant.err);
                return 3;
            }
            sim_sensor_sample(&sensor, ps.wrench_s, sc.plant_dt, reading);
            if (step >= n_move + n_wait)
                for (i = 0; i < 6; ++i) acc[i] += reading[i] / n_avg;
        }
        if (!moved) {
            fprintf(stderr, "hpfc-ident: pose %d not reached\n", k);
            return 1;
        }
        if (ps.target_contact || ps.obstacle_contact) {
            fprintf(stderr, "hpfc-ident: pose %d touches something: identification needs free air\n", k);
            return 1;
        }
        if (hpfc_payload_gravity_in_sensor(&chain, ps.q, g_base, g_s) != HPFC_OK ||
            hpfc_payload_ident_add(&id, g_s, acc) != HPFC_OK)
            return 3;
    }
    plant.destroy(&plant);
    st = hpfc_payload_ident_solve(&id, &est, &cond);
    printf("{\"status\":\"%s\",\"poses\":%d,\"mass\":%.6g,\"com\":[%.6g,%.6g,%.6g],"
           "\"bias\":[%.6g,%.6g,%.6g,%.6g,%.6g,%.6g],\"condition\":%.4g,\"true_tool_mass\":%.6g}\n",
           st == HPFC_OK ? "ok" : hpfc_status_str(st), id.poses, est.mass, est.com[0], est.com[1],
           est.com[2], est.bias[0], est.bias[1], est.bias[2], est.bias[3], est.bias[4], est.bias[5],
           cond, sc.scene.tool_mass);
    return st == HPFC_OK ? 0 : 1;
}
