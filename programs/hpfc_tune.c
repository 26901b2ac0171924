/* hpfc-tune: from a log of a run (hpfc-sim's CSV), estimates the drift term Lf of eq. 23
 * for each level-1 constraint - phi's rate minus the part the command produced - and
 * prints the smallest switching gain u_plus that the reaching condition asks for.
 * The commanded part needs the real gain of the command on phi, which the controller's
 * stiffness scalings (Ks) only approximate: it is fitted from the log by least squares,
 * dphi/dt over period k+1 = G (A_1 qdd)_k + H (A_1 qd)_k + rest, with A_1's rows from the
 * logged joints; the velocity term keeps the closed loop's correlation out of G. The
 * drift is everything but the commanded part: Lf = dphi/dt - G (A_1 qdd). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "csv.h"
#include "drive_lag.h"
#include "hpfc/hpfc.h"
#include "output.h"
#include "params_file.h"

#define NC 4 /* z, a, b, inequality */
/* Fewest samples a constraint's fit is taken from: two gains fitted and three more to
 * judge the drift by. */
#define TUNE_MIN_SAMPLES 5

static void usage(FILE *f)
{
    fprintf(f, "usage: hpfc-tune [--params FILE] [--set KEY=VAL]... [--margin X] [--wn-max W] LOG.csv\n"
               "       hpfc-tune --drive [--wn-max W] [--params FILE] LOG.csv\n"
               "  LOG.csv     an hpfc-sim --log file (columns t q0..q6 qdd0..qdd6 phi_* fF* in_active)\n"
               "  --params    the controller parameters of that run (default: hpfc_params_default)\n"
               "  --margin X  safety factor on the bound (1.5)\n"
               "  --wn-max W  ceiling of the level-2 natural frequency it proposes (5 rad/s)\n"
               "  --drive     only the drives' fit and the level-2 gains, from any log with t,\n"
               "              qd0.. and qd_cmd0.. (hpfc-sim) or v0.. (hpfc-run --log)\n"
               "Prints one JSON object: per constraint the fitted gain G (for the normal force,\n"
               "the contact stiffness in N/m), the drift's p99 and max, and the switching gain\n"
               "that constraint needs to dominate its drift, p99|Lf| Ks / (G W); u_plus_min =\n"
               "margin * the largest of them, beside the run's u_plus. eq23_literal is eq. 23\n"
               "as written (sum over the equalities / min W_eq, which mixes N and N mm).\n"
               "With the log's qd_cmd columns it also fits the drives' lag and transport delay\n"
               "(\"tracking\") and proposes level-2 gains (zeta 1) that keep 45 deg of phase\n"
               "against that delay, at most wn_max, with bias_accel 1 when they are stiffer\n"
               "than the log's (docs/tracking.md).\n"
               "A constraint with fewer than %d samples, or without a positive fitted gain, has\n"
               "no bound (null) and is listed in \"undetermined\" (the inequality only if it\n"
               "acted); then the verdict is \"undetermined\" and u_plus_min null.\n"
               "Exit status: 0 a verdict, 1 undetermined, 2 bad usage, a log without data\n"
               "rows or an output write error.\n", TUNE_MIN_SAMPLES);
}

static int col(char **cells, int n, const char *name)
{
    int i;
    for (i = 0; i < n; ++i)
        if (!strcmp(cells[i], name)) return i;
    return -1;
}

static void free_samples(double *xs[NC], double *vs[NC], double *ys[NC])
{
    int i;
    for (i = 0; i < NC; ++i) {
        free(xs[i]);
        free(vs[i]);
        free(ys[i]);
    }
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The drives' samples of a log: t, and per row the measured qd and the command sent,
 * n joints packed n to a row (the fit's layout). */
typedef struct {
    double *t, *qd, *cmd;
    size_t rows, cap;
    int n;
} drive_log;

static void drive_free(drive_log *d)
{
    free(d->t);
    free(d->qd);
    free(d->cmd);
    d->t = d->qd = d->cmd = NULL;
}

static int drive_grow(drive_log *d)
{
    size_t nc = d->cap ? 2 * d->cap : 4096;
    double *a = realloc(d->t, nc * sizeof *a), *b, *c;
    if (!a) return -1;
    d->t = a;
    if (!(b = realloc(d->qd, nc * (size_t)d->n * sizeof *b))) return -1;
    d->qd = b;
    if (!(c = realloc(d->cmd, nc * (size_t)d->n * sizeof *c))) return -1;
    d->cmd = c;
    d->cap = nc;
    return 0;
}

/* The level-2 loop's delay and the gains for it (docs/tracking.md, "What hpfc-tune
 * proposes"). With
 * zeta = 1 (K_Tv = 2 wn, K_Tp = wn^2) the loop (K_Tv s + K_Tp) / s^2 crosses over at
 * wc = sqrt(2 + sqrt 5) wn with 76.3 deg of phase; a delay d takes wc d of it. The loop's
 * d is the drives' net delay plus half a period (the controller's picture of the arm is
 * on average that old); wn_delay keeps 45 deg. The recommendation is the smaller of that
 * and wn_max, the ceiling the level-1 tasks set (E1's lateral bound). */
static int tracking_json(json_writer *w, const drive_log *log, const hpfc_params *p, double wn_max)
{
    drive_lag_fit f;
    if (log == NULL || drive_lag_fit_log(log->t, log->qd, log->cmd, log->rows, log->n, &f)) {
        json_number(w, "tracking", (double)NAN, 6); /* null: no command columns, or no excitation */
        return -1;
    }
    {
        const double x = sqrt(2.0 + sqrt(5.0)), pm0 = atan(2.0 * x), pm = 0.7853981633974483;
        const double d = 0.5 * f.Ts + fmax(f.net_delay, 0.0);
        const double wn_delay = (pm0 - pm) / (x * d), wn = fmin(wn_delay, wn_max);
        json_object(w, "tracking");
        json_number(w, "Ts", f.Ts, 6);
        json_number(w, "servo_tau", f.tau, 6);
        json_int(w, "transport_periods", f.delay_periods);
        json_number(w, "net_delay", f.net_delay, 6);
        json_number(w, "fit_rms", f.rms_resid, 4);
        json_number(w, "cmd_change_rms", f.rms_cmd, 4);
        json_uint(w, "samples", f.samples);
        json_number(w, "loop_delay", d, 6);
        json_number(w, "wn_delay", wn_delay, 4);
        json_number(w, "wn_max", wn_max, 4);
        json_number(w, "wn", wn, 4);
        json_string(w, "limited_by", wn_delay < wn_max ? "delay" : "wn_max");
        json_number(w, "K_Tv", 2.0 * wn, 4);
        json_number(w, "K_Tp", wn * wn, 4);
        /* gains above Table 2's need the bias acceleration: an aligning approach
         * otherwise loses its tool-z authority to it (docs/tracking.md) */
        json_int(w, "bias_accel", wn > sqrt(p->K_Tp) ? 1 : (long long)p->bias_accel);
        json_number(w, "K_Tv_now", p->K_Tv, 4);
        json_number(w, "K_Tp_now", p->K_Tp, 4);
        json_close(w);
    }
    return 0;
}

/* The log opened and its header read into rd, or NULL (said on stderr). */
static FILE *open_log(const char *path, csv_reader *rd)
{
    FILE *fp = fopen(path, "r");
    if (!fp) {
        perror(path);
        return NULL;
    }
    csv_reader_init(rd, fp);
    if (csv_next(rd) != CSV_OK) {
        fprintf(stderr, "hpfc-tune: %s: no header\n", path);
        fclose(fp);
        return NULL;
    }
    return fp;
}

static int num_at(const csv_reader *rd, int c, double *dst)
{
    return c >= rd->n || csv_parse_double(rd->cell[c], dst) != CSV_NUM_OK;
}

/* Reads the drives' columns of any log with t, qd0.. and the commands sent (hpfc-sim's
 * qd_cmd0.., hpfc-run's v0..). 0: read; 1: the log lacks those columns (nothing said);
 * 2: an unreadable log or a bad number, 3: out of memory (both said on stderr). */
static int drive_read(const char *path, drive_log *d)
{
    static csv_reader rd;
    int c_t, c_qd[7], c_cmd[7], i, bad;
    FILE *fp = open_log(path, &rd);
    d->t = d->qd = d->cmd = NULL;
    d->rows = d->cap = 0;
    d->n = 0;
    if (!fp) return 2;
    c_t = col(rd.cell, rd.n, "t");
    for (i = 0; i < 7; ++i) {
        char name[24]; /* "qd_cmd" and any int: 18 with the NUL */
        snprintf(name, sizeof name, "qd%d", i);
        c_qd[i] = col(rd.cell, rd.n, name);
        snprintf(name, sizeof name, "qd_cmd%d", i);
        if ((c_cmd[i] = col(rd.cell, rd.n, name)) < 0) {
            snprintf(name, sizeof name, "v%d", i);
            c_cmd[i] = col(rd.cell, rd.n, name);
        }
        if (c_qd[i] < 0 || c_cmd[i] < 0) break;
        d->n = i + 1;
    }
    if (c_t < 0 || d->n == 0) {
        fclose(fp);
        return 1;
    }
    for (;;) {
        const size_t r = d->rows, n = (size_t)d->n;
        csv_result cr = csv_next(&rd);
        if (cr == CSV_EOF) break;
        if (cr != CSV_OK || (r == d->cap && drive_grow(d))) {
            fprintf(stderr, "hpfc-tune: %s:%ld: %s\n", path, rd.line,
                    cr != CSV_OK ? csv_result_str(cr) : "out of memory");
            fclose(fp);
            drive_free(d);
            return cr != CSV_OK ? 2 : 3;
        }
        bad = num_at(&rd, c_t, &d->t[r]) ? c_t : -1;
        for (i = 0; bad < 0 && i < d->n; ++i) {
            if (num_at(&rd, c_qd[i], &d->qd[r * n + (size_t)i])) bad = c_qd[i];
            else if (num_at(&rd, c_cmd[i], &d->cmd[r * n + (size_t)i])) bad = c_cmd[i];
        }
        if (bad >= 0) {
            fprintf(stderr, "hpfc-tune: %s:%ld: bad number in column %d\n", path, rd.line, bad + 1);
            fclose(fp);
            drive_free(d);
            return 2;
        }
        d->rows++;
    }
    fclose(fp);
    return 0;
}

/* --drive: the tracking fit alone (a robot's log has no phi columns). */
static int drive_main(const char *path, const hpfc_params *p, double wn_max)
{
    drive_log d;
    json_writer w;
    int fit, st = drive_read(path, &d);
    if (st == 1)
        fprintf(stderr, "hpfc-tune: %s: --drive needs the columns t, qd0.. and qd_cmd0.. or v0..\n", path);
    if (st) return st == 1 ? 2 : st;
    json_begin(&w, stdout);
    json_string(&w, "log", path);
    json_int(&w, "joints", d.n);
    json_uint(&w, "rows", d.rows);
    fit = tracking_json(&w, &d, p, wn_max);
    json_end(&w);
    drive_free(&d);
    if (output_close(stdout, "hpfc-tune", "standard output")) return 2;
    if (fit) {
        fprintf(stderr, "hpfc-tune: %s: the drives' lag is undetermined (fewer than 20 rows, no "
                        "steady period or commands that never change)\n", path);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    static csv_reader rd;
    hpfc_params p;
    hpfc_chain chain;
    char err[300];
    const char *path = NULL;
    double margin = 1.5, wn_max = 5.0;
    int drive = 0;
    int i, k;
    int c_t, c_q[7], c_qd[7], c_qdd[7], c_phi[NC], c_act, c_F[6];
    /* samples: x = (A_1 qdd)_i, y = dphi_i/dt, used when the row acts */
    double *xs[NC], *vs[NC], *ys[NC];
    size_t cap = 1 << 16, cnt[NC] = {0, 0, 0, 0};
    double prev_phi[NC] = {0}, prev_t = 0.0, prev_x[NC] = {0}, prev_v[NC] = {0};
    int have_prev = 0, prev_act = 0;
    unsigned undetermined = 0;
    size_t rows = 0;
    drive_log drv;
    int drv_st;
    FILE *fp;

    hpfc_params_default(&p);
    for (i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(argv[i], "--params") && i + 1 < argc) {
            if (hpfc_params_file_load(argv[++i], &p, 7, err, sizeof err)) {
                fprintf(stderr, "hpfc-tune: %s\n", err);
                return 2;
            }
        } else if (!strcmp(argv[i], "--set") && i + 1 < argc) {
            if (hpfc_params_set_assignment(&p, 7, argv[++i], err, sizeof err)) {
                fprintf(stderr, "hpfc-tune: %s\n", err);
                return 2;
            }
        } else if (!strcmp(argv[i], "--margin") && i + 1 < argc) {
            if (csv_parse_double(argv[++i], &margin) != CSV_NUM_OK || !(margin >= 1.0 && margin <= 100.0)) {
                fprintf(stderr, "hpfc-tune: --margin wants a number in [1, 100]\n");
                return 2;
            }
        } else if (!strcmp(argv[i], "--drive")) {
            drive = 1;
        } else if (!strcmp(argv[i], "--wn-max") && i + 1 < argc) {
            if (csv_parse_double(argv[++i], &wn_max) != CSV_NUM_OK || !(wn_max > 0.0 && wn_max <= 1e3)) {
                fprintf(stderr, "hpfc-tune: --wn-max wants a natural frequency in (0, 1000] rad/s\n");
                return 2;
            }
        } else if (argv[i][0] == '-' || path) {
            fprintf(stderr, "hpfc-tune: unexpected '%s'\n", argv[i]);
            usage(stderr);
            return 2;
        } else {
            path = argv[i];
        }
    }
    if (!path) {
        usage(stderr);
        return 2;
    }
    if (hpfc_params_file_check(&p, 7, err, sizeof err)) {
        fprintf(stderr, "hpfc-tune: %s\n", err);
        return 2;
    }
    if (drive) return drive_main(path, &p, wn_max);
    if (hpfc_robot_sawyer(&chain) != HPFC_OK) return 3;
    if (!(fp = open_log(path, &rd))) return 2;
    {
        static const char *const phin[NC] = {"phi_z", "phi_a", "phi_b", "phi_in"};
        static const char *const fn[6] = {"fFx", "fFy", "fFz", "fTa", "fTb", "fTc"};
        char name[24]; /* "qd_cmd" and any int: 18 with the NUL */
        c_t = col(rd.cell, rd.n, "t");
        c_act = col(rd.cell, rd.n, "in_active");
        for (i = 0; i < 7; ++i) {
            snprintf(name, sizeof name, "q%d", i);
            c_q[i] = col(rd.cell, rd.n, name);
            snprintf(name, sizeof name, "qd%d", i);
            c_qd[i] = col(rd.cell, rd.n, name);
            snprintf(name, sizeof name, "qdd%d", i);
            c_qdd[i] = col(rd.cell, rd.n, name);
            if (c_q[i] < 0 || c_qd[i] < 0 || c_qdd[i] < 0) c_t = -1;
        }
        for (i = 0; i < NC; ++i)
            if ((c_phi[i] = col(rd.cell, rd.n, phin[i])) < 0) c_t = -1;
        for (i = 0; i < 6; ++i)
            if ((c_F[i] = col(rd.cell, rd.n, fn[i])) < 0) c_t = -1;
        if (c_t < 0 || c_act < 0) {
            fprintf(stderr, "hpfc-tune: %s: not an hpfc-sim log (t, q*, qdd*, phi_*, fF*, in_active)\n", path);
            fclose(fp);
            return 2;
        }
    }
    for (i = 0; i < NC; ++i) {
        xs[i] = malloc(cap * sizeof *xs[i]);
        vs[i] = malloc(cap * sizeof *vs[i]);
        ys[i] = malloc(cap * sizeof *ys[i]);
        if (!xs[i] || !vs[i] || !ys[i]) return 3;
    }
    for (;;) {
        double t, q[7], qd[7], qdd[7], phi[NC], F[6], act, row[NC][7];
        hpfc_kin kin;
        csv_result cr = csv_next(&rd);
        if (cr == CSV_EOF) break;
        if (cr != CSV_OK) {
            fprintf(stderr, "hpfc-tune: %s:%ld: %s\n", path, rd.line, csv_result_str(cr));
            return 2;
        }
#define NUM(c, dst)                                                                        \
    do {                                                                                   \
        if ((c) >= rd.n || csv_parse_double(rd.cell[c], &(dst)) != CSV_NUM_OK) {           \
            fprintf(stderr, "hpfc-tune: %s:%ld: bad number in column %d\n", path, rd.line, (c) + 1); \
            return 2;                                                                      \
        }                                                                                  \
    } while (0)
        NUM(c_t, t);
        NUM(c_act, act);
        for (i = 0; i < 7; ++i) {
            NUM(c_q[i], q[i]);
            NUM(c_qd[i], qd[i]);
            NUM(c_qdd[i], qdd[i]);
        }
        for (i = 0; i < NC; ++i) NUM(c_phi[i], phi[i]);
        for (i = 0; i < 6; ++i) NUM(c_F[i], F[i]);
        ++rows;
        if (hpfc_kin_eval(&chain, q, &kin) != HPFC_OK) continue;
        /* A_1's rows as hpfc_step forms them (docs/method.md sec. 2.6) */
        for (k = 0; k < 7; ++k) {
            double fxy = hypot(F[0], F[1]);
            row[0][k] = p.K_eq[0] * kin.Jn[2][k];
            row[1][k] = p.K_eq[1] * kin.Jn[3][k];
            row[2][k] = p.K_eq[2] * kin.Jn[4][k];
            row[3][k] = fxy > p.Fxy_eps ? p.K_in * (F[0] / fxy * kin.Jn[0][k] + F[1] / fxy * kin.Jn[1][k]) : 0.0;
        }
        /* the command of the previous period against the change of phi it produced */
        if (have_prev && t > prev_t) {
            for (i = 0; i < NC; ++i) {
                if (i == 3 && !prev_act) continue; /* the inequality acts only when active */
                if (cnt[i] == cap) continue;
                xs[i][cnt[i]] = prev_x[i];
                vs[i][cnt[i]] = prev_v[i];
                ys[i][cnt[i]] = (phi[i] - prev_phi[i]) / (t - prev_t);
                cnt[i]++;
            }
        }
        for (i = 0; i < NC; ++i) {
            double x = 0.0, v = 0.0;
            for (k = 0; k < 7; ++k) {
                x += row[i][k] * qdd[k];
                v += row[i][k] * qd[k];
            }
            prev_x[i] = x;
            prev_v[i] = v;
            prev_phi[i] = phi[i];
        }
        prev_act = act > 0.5;
        prev_t = t;
        have_prev = 1;
    }
    fclose(fp);
    if (rows == 0) {
        fprintf(stderr, "hpfc-tune: %s: no data rows after the header: nothing to estimate\n", path);
        free_samples(xs, vs, ys);
        return 2;
    }
    /* the drives' fit reads the log again, as --drive does; one without those columns
     * has "tracking": null */
    drv_st = drive_read(path, &drv);
    if (drv_st >= 2) {
        free_samples(xs, vs, ys);
        return drv_st;
    }
    {
        static const char *const names[NC] = {"z", "a", "b", "in"};
        const double ks[NC] = {p.Ks_eq[0], p.Ks_eq[1], p.Ks_eq[2], p.Ks_xy};
        const double W[NC] = {p.W_eq[0], p.W_eq[1], p.W_eq[2], p.W_in};
        double G[NC], p99[NC], mx[NC], wmin = fmin(p.W_eq[0], fmin(p.W_eq[1], p.W_eq[2]));
        double need = 0.0, literal = 0.0;
        json_writer w;
        json_begin(&w, stdout);
        json_string(&w, "log", path);
        json_number(&w, "u_plus", p.u_plus, 6);
        json_number(&w, "margin", margin, 3);
        json_object(&w, "constraints");
        for (i = 0; i < NC; ++i) {
            /* 2x2 least squares for [G H] */
            double sxx = 0.0, sxv = 0.0, svv = 0.0, sxy = 0.0, svy = 0.0, det, *lf, needed = NAN;
            size_t j, n = cnt[i];
            for (j = 0; j < n; ++j) {
                sxx += xs[i][j] * xs[i][j];
                sxv += xs[i][j] * vs[i][j];
                svv += vs[i][j] * vs[i][j];
                sxy += xs[i][j] * ys[i][j];
                svy += vs[i][j] * ys[i][j];
            }
            det = sxx * svv - sxv * sxv;
            G[i] = det > 1e-12 * (sxx * svv + 1e-300) ? (sxy * svv - svy * sxv) / det
                                                     : (sxx > 0.0 ? sxy / sxx : 0.0);
            lf = malloc((n ? n : 1) * sizeof *lf);
            if (!lf) return 3;
            for (j = 0; j < n; ++j) {
                double d = ys[i][j] - G[i] * xs[i][j];
                lf[j] = i == 3 ? fmax(d, 0.0) : fabs(d); /* an inequality only needs the push */
            }
            qsort(lf, n, sizeof *lf, cmp_d);
            p99[i] = n ? lf[(size_t)(0.99 * (double)(n - 1))] : (double)NAN;
            mx[i] = n ? lf[n - 1] : (double)NAN;
            free(lf);
            if (n < TUNE_MIN_SAMPLES) G[i] = NAN;
            /* reaching: |Lf| < G (W / Ks) u_plus, per constraint, in phi's units. Without
             * enough samples or a positive gain there is no bound: never "suffices" from
             * nothing. An inequality that never acted needs no gain. */
            if (G[i] > 0.0) {
                needed = p99[i] * ks[i] / (G[i] * W[i]);
                if (needed > need) need = needed;
                literal += p99[i] * ks[i] / G[i] / (i == 3 ? p.W_in : wmin);
            } else if (n > 0 || i < 3) {
                undetermined |= 1u << i;
            }
            json_object(&w, names[i]);
            json_uint(&w, "samples", n);
            json_number(&w, "gain_G", G[i], 6);
            json_number(&w, "drift_p99", p99[i], 6);
            json_number(&w, "drift_max", mx[i], 6);
            json_number(&w, "u_plus_needed", needed, 6);
            json_close(&w);
        }
        json_close(&w);
        json_array(&w, "undetermined");
        for (i = 0; i < NC; ++i)
            if (undetermined & (1u << i)) json_string(&w, NULL, names[i]);
        json_close(&w);
        json_number(&w, "u_plus_min", undetermined ? (double)NAN : margin * need, 6);
        json_number(&w, "eq23_literal", undetermined ? (double)NAN : margin * literal, 6);
        json_string(&w, "verdict", undetermined ? "undetermined"
                                   : margin * need <= p.u_plus ? "u_plus suffices"
                                                               : "u_plus below the reaching bound");
        (void)tracking_json(&w, drv_st == 0 ? &drv : NULL, &p, wn_max);
        json_end(&w);
    }
    free_samples(xs, vs, ys);
    if (drv_st == 0) drive_free(&drv);
    if (output_close(stdout, "hpfc-tune", "standard output")) return 2;
    if (undetermined) {
        fprintf(stderr, "hpfc-tune: %s: no bound for every constraint that acted (fewer than %d "
                        "samples, or no positive fitted gain): see \"undetermined\"\n", path,
                TUNE_MIN_SAMPLES);
        return 1;
    }
    return 0;
}
