/* hpfc-replay: re-runs hpfc_step over a recorded CSV log (time, q, qd, wrench,
 * reference) with any parameters and commutation options, and writes qdd_c and the
 * step diagnostics per row, so a log from a real robot can be studied offline.
 * Columns, options, the parameters file and the exit codes: docs/replay.md. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "hpfc/hpfc.h"

#include "csv.h"
#include "output.h"
#include "params_file.h"

#define PROG "hpfc-replay"

/* Exit codes (docs/replay.md). */
#define EXIT_ALL_OK 0
#define EXIT_ROW_ERROR 1   /* some hpfc_step returned an error: information, not a failure
                              of the tool, so it is told apart from bad input */
#define EXIT_INPUT 2       /* usage, input or output error */

/* ---------------------------------------------------------------- options */

typedef enum {
    OPT_POSITIONAL, OPT_ROBOT, OPT_EQ, OPT_IN, OPT_PARAMS, OPT_SET, OPT_OUTPUT, OPT_HELP
} opt_id;

typedef struct {
    const char *name;
    opt_id id;
    int takes_value;
} opt_desc;

static const opt_desc opt_table[] = {
    {"--robot", OPT_ROBOT, 1}, {"--eq", OPT_EQ, 1}, {"--in", OPT_IN, 1},
    {"--params", OPT_PARAMS, 1}, {"--set", OPT_SET, 1}, {"--output", OPT_OUTPUT, 1},
    {"-o", OPT_OUTPUT, 1}, {"--help", OPT_HELP, 0}, {"-h", OPT_HELP, 0},
};

typedef struct {
    int i;              /* next argv index */
    int positional;     /* 1 after "--": everything is an operand */
} opt_iter;

static void usage(FILE *f)
{
    hpfc_params d;
    hpfc_params_default(&d);
    fprintf(f,
            "usage: " PROG " [options] LOG.csv\n"
            "Re-runs hpfc_step over a recorded CSV log and writes, per row, qdd_c and the\n"
            "step diagnostics as CSV. LOG.csv '-' reads standard input.\n"
            "  --robot NAME       sawyer (default), panda, iiwa14\n"
            "  --eq MODE          sign, tanh, quasi-continuous, twisting, super-twisting"
            " (default %s)\n"
            "  --in MODE          pos, tanhp (default %s)\n"
            "  --params FILE      parameters file of 'key = value' lines (repeatable)\n"
            "  --set KEY=VALUE    one parameter, keys as in the file (repeatable)\n"
            "  -o, --output FILE  output CSV ('-' or default: standard output)\n"
            "  -h, --help         this text\n"
            "Parameters start from hpfc_params_default(); --params, --set, --eq and --in\n"
            "are applied in command-line order, so a later one wins.\n"
            "Exit status: 0 every row HPFC_OK, 1 some row returned a controller error,\n"
            "2 usage, input or output error. Formats: docs/replay.md.\n",
            hpfc_eq_mode_name(d.eq_mode), hpfc_in_mode_name(d.in_mode));
}

/* Next argument: 1 with *id and *val, 0 at the end, -1 on a usage error (printed). */
static int next_arg(int argc, char **argv, opt_iter *it, opt_id *id, const char **val)
{
    const char *a, *eq;
    size_t nlen, k;
    for (;;) {
        if (it->i >= argc) return 0;
        a = argv[it->i++];
        if (!it->positional && strcmp(a, "--") == 0) {
            it->positional = 1;
            continue;
        }
        break;
    }
    if (it->positional || a[0] != '-' || a[1] == '\0') {
        *id = OPT_POSITIONAL;
        *val = a;
        return 1;
    }
    /* --name=value is accepted for long options; short ones take the next argument. */
    eq = (a[1] == '-') ? strchr(a, '=') : NULL;
    nlen = eq ? (size_t)(eq - a) : strlen(a);
    for (k = 0; k < sizeof opt_table / sizeof opt_table[0]; ++k) {
        if (strlen(opt_table[k].name) == nlen && strncmp(opt_table[k].name, a, nlen) == 0) {
            break;
        }
    }
    if (k == sizeof opt_table / sizeof opt_table[0]) {
        fprintf(stderr, PROG ": unknown option '%s'\n", a);
        return -1;
    }
    *id = opt_table[k].id;
    *val = NULL;
    if (!opt_table[k].takes_value) {
        if (eq != NULL) {
            fprintf(stderr, PROG ": option %s takes no value\n", opt_table[k].name);
            return -1;
        }
        return 1;
    }
    if (eq != NULL) {
        *val = eq + 1;
    } else if (it->i < argc) {
        *val = argv[it->i++];
    } else {
        fprintf(stderr, PROG ": option %s needs a value\n", opt_table[k].name);
        return -1;
    }
    if ((*val)[0] == '\0') {
        fprintf(stderr, PROG ": option %s: empty value\n", opt_table[k].name);
        return -1;
    }
    return 1;
}

typedef struct {
    const char *robot;
    const char *in_path;
    const char *out_path;       /* NULL: stdout */
    int help;
} cmdline;

/* First pass: what must be known before any parameter is applied (the arm fixes the
 * length of q0) and the syntax of every argument. */
static int parse_cmdline(int argc, char **argv, cmdline *cl)
{
    opt_iter it = {1, 0};
    opt_id id;
    const char *val;
    int r;
    cl->robot = "sawyer";
    cl->in_path = NULL;
    cl->out_path = NULL;
    cl->help = 0;
    while ((r = next_arg(argc, argv, &it, &id, &val)) == 1) {
        switch (id) {
        case OPT_POSITIONAL:
            if (cl->in_path != NULL) {
                fprintf(stderr, PROG ": more than one input file ('%s', '%s')\n",
                        cl->in_path, val);
                return -1;
            }
            cl->in_path = val;
            break;
        case OPT_ROBOT: cl->robot = val; break;
        case OPT_OUTPUT: cl->out_path = strcmp(val, "-") == 0 ? NULL : val; break;
        case OPT_HELP: cl->help = 1; break;
        case OPT_EQ: case OPT_IN: case OPT_PARAMS: case OPT_SET: break;
        }
    }
    if (r < 0) return -1;
    if (!cl->help && cl->in_path == NULL) {
        fprintf(stderr, PROG ": no input file\n");
        return -1;
    }
    return 0;
}

/* Second pass: the parameter sources in command-line order. */
static int apply_params(int argc, char **argv, hpfc_params *p, int n)
{
    opt_iter it = {1, 0};
    opt_id id;
    const char *val;
    char err[600];
    while (next_arg(argc, argv, &it, &id, &val) == 1) {
        switch (id) {
        case OPT_EQ:
            if (hpfc_eq_mode_parse(val, &p->eq_mode) != HPFC_OK) {
                fprintf(stderr, PROG ": --eq: unknown mode '%s' (sign, tanh, "
                        "quasi-continuous, twisting, super-twisting)\n", val);
                return -1;
            }
            break;
        case OPT_IN:
            if (hpfc_in_mode_parse(val, &p->in_mode) != HPFC_OK) {
                fprintf(stderr, PROG ": --in: unknown mode '%s' (pos, tanhp)\n", val);
                return -1;
            }
            break;
        case OPT_PARAMS:
            if (hpfc_params_file_load(val, p, n, err, sizeof err) != 0) {
                fprintf(stderr, PROG ": %s\n", err);
                return -1;
            }
            break;
        case OPT_SET:
            if (hpfc_params_set_assignment(p, n, val, err, sizeof err) != 0) {
                fprintf(stderr, PROG ": --set '%s': %s\n", val, err);
                return -1;
            }
            break;
        case OPT_POSITIONAL: case OPT_ROBOT: case OPT_OUTPUT: case OPT_HELP: break;
        }
    }
    return 0;
}

/* ---------------------------------------------------------------- input columns */

static const char *const F_names[6] = {"Fx", "Fy", "Fz", "Ta", "Tb", "Tc"};
static const char *const rp_names[3] = {"ref_x", "ref_y", "ref_z"};
static const char *const rq_names[4] = {"ref_qw", "ref_qx", "ref_qy", "ref_qz"};
static const char *const rr_names[3] = {"ref_rx", "ref_ry", "ref_rz"};
static const char *const tw_names[6] = {"ref_vx", "ref_vy", "ref_vz",
                                        "ref_wx", "ref_wy", "ref_wz"};
static const char *const ac_names[6] = {"ref_ax", "ref_ay", "ref_az",
                                        "ref_dwx", "ref_dwy", "ref_dwz"};

/* Column index of every input, -1 when absent. */
typedef struct {
    int ncols;
    int n;
    int t;
    int q[HPFC_MAX_DOF], qd[HPFC_MAX_DOF];
    char qname[HPFC_MAX_DOF][16], qdname[HPFC_MAX_DOF][16];  /* room for any int */
    int F[6], rp[3], rq[4], rr[3], tw[6], ac[6];
    int use_quat;                   /* orientation from ref_q*, else from ref_r* */
    int has_tw, has_ac;
} colmap;

/* Index of the cell named name in the header, -1 if absent, -2 (reported) if it is
 * there twice: which of the two is meant cannot be guessed. */
static int find_col(const csv_reader *rd, const char *path, const char *name)
{
    int i, found = -1;
    for (i = 0; i < rd->n; ++i) {
        if (strcmp(rd->cell[i], name) != 0) continue;
        if (found >= 0) {
            fprintf(stderr, PROG ": %s:%ld: column '%s' appears twice (columns %d and %d)\n",
                    path, rd->line, name, found + 1, i + 1);
            return -2;
        }
        found = i;
    }
    return found;
}

/* Finds a group of columns that are all required (need) or all-or-none: returns the
 * number found (0 or cnt), or -1 after reporting a missing or duplicated one. */
static int find_group(const csv_reader *rd, const char *path, const char *const *names,
                      int cnt, int *idx, int need, const char *what)
{
    int i, found = 0;
    for (i = 0; i < cnt; ++i) {
        idx[i] = find_col(rd, path, names[i]);
        if (idx[i] == -2) return -1;
        if (idx[i] >= 0) ++found;
    }
    if (found == cnt || (found == 0 && !need)) return found;
    for (i = 0; i < cnt; ++i) {
        if (idx[i] < 0) {
            fprintf(stderr, PROG ": %s:%ld: missing column '%s' (%s%s)\n", path, rd->line,
                    names[i], what, need ? ", required" : ": all or none");
            return -1;
        }
    }
    return -1;
}

static int map_header(const csv_reader *rd, const char *path, int n, colmap *m)
{
    const char *tname[1] = {"t"};
    const char *qn[HPFC_MAX_DOF], *qdn[HPFC_MAX_DOF];
    double dummy;
    int i, nq, nr;
    char extra[16];
    memset(m, 0, sizeof *m);
    m->ncols = rd->n;
    m->n = n;
    /* A first line of numbers is data: the columns cannot be found by name then. */
    if (csv_parse_double(rd->cell[0], &dummy) == CSV_NUM_OK) {
        fprintf(stderr, PROG ": %s:1: a header line naming the columns is required "
                "(cell 1 is the number '%.40s')\n", path, rd->cell[0]);
        return -1;
    }
    for (i = 0; i < n; ++i) {
        snprintf(m->qname[i], sizeof m->qname[i], "q%d", i);
        snprintf(m->qdname[i], sizeof m->qdname[i], "qd%d", i);
        qn[i] = m->qname[i];
        qdn[i] = m->qdname[i];
    }
    if (find_group(rd, path, tname, 1, &m->t, 1, "time, s") < 0) return -1;
    if (find_group(rd, path, qn, n, m->q, 1, "joint positions, rad") < 0) return -1;
    if (find_group(rd, path, qdn, n, m->qd, 1, "joint velocities, rad/s") < 0) return -1;
    if (find_group(rd, path, F_names, 6, m->F, 1, "TCP wrench, N and N m") < 0) return -1;
    if (find_group(rd, path, rp_names, 3, m->rp, 1, "reference position, m") < 0) return -1;
    nq = find_group(rd, path, rq_names, 4, m->rq, 0, "reference quaternion");
    if (nq < 0) return -1;
    nr = find_group(rd, path, rr_names, 3, m->rr, 0, "reference rotation vector");
    if (nr < 0) return -1;
    if (nq > 0 && nr > 0) {
        /* Two orientations that may disagree: refuse rather than pick one silently. */
        fprintf(stderr, PROG ": %s:1: both ref_qw..ref_qz and ref_rx..ref_rz are present; "
                "keep one reference orientation\n", path);
        return -1;
    }
    if (nq == 0 && nr == 0) {
        fprintf(stderr, PROG ": %s:1: missing reference orientation: columns "
                "ref_qw,ref_qx,ref_qy,ref_qz (quaternion) or ref_rx,ref_ry,ref_rz "
                "(rotation vector)\n", path);
        return -1;
    }
    m->use_quat = nq > 0;
    i = find_group(rd, path, tw_names, 6, m->tw, 0, "reference twist");
    if (i < 0) return -1;
    m->has_tw = i > 0;
    i = find_group(rd, path, ac_names, 6, m->ac, 0, "reference acceleration");
    if (i < 0) return -1;
    m->has_ac = i > 0;
    /* Extra columns are ignored by design, but one more joint than the arm has is
     * almost certainly the wrong --robot: say so. */
    snprintf(extra, sizeof extra, "q%d", n);
    if (find_col(rd, path, extra) >= 0) {
        fprintf(stderr, PROG ": %s: warning: column '%s' ignored: the arm has %d joints "
                "(check --robot)\n", path, extra, n);
    }
    return 0;
}

static int cell_value(const csv_reader *rd, const char *path, int col, const char *name,
                      double *v)
{
    csv_num_result r = csv_parse_double(rd->cell[col], v);
    if (r == CSV_NUM_OK) return 0;
    fprintf(stderr, PROG ": %s:%ld: column %d (%s): '%.40s%s': %s\n", path, rd->line,
            col + 1, name, rd->cell[col], strlen(rd->cell[col]) > 40 ? "..." : "",
            csv_num_result_str(r));
    return -1;
}

static int cells(const csv_reader *rd, const char *path, const int *idx,
                 const char *const *names, int cnt, double *out)
{
    int i;
    for (i = 0; i < cnt; ++i) {
        if (cell_value(rd, path, idx[i], names[i], &out[i]) != 0) return -1;
    }
    return 0;
}

/* R of the unit quaternion w + xi + yj + zk. Logs round the four numbers, so a norm
 * within 1e-3 of one is renormalised; anything further is not a rotation. */
static int quat_to_R(const double qv[4], double R[3][3], double *norm)
{
    double w = qv[0], x = qv[1], y = qv[2], z = qv[3];
    double nn = sqrt(w * w + x * x + y * y + z * z);
    *norm = nn;
    if (!(fabs(nn - 1.0) <= 1e-3)) return -1;
    w /= nn; x /= nn; y /= nn; z /= nn;
    R[0][0] = 1.0 - 2.0 * (y * y + z * z);
    R[0][1] = 2.0 * (x * y - w * z);
    R[0][2] = 2.0 * (x * z + w * y);
    R[1][0] = 2.0 * (x * y + w * z);
    R[1][1] = 1.0 - 2.0 * (x * x + z * z);
    R[1][2] = 2.0 * (y * z - w * x);
    R[2][0] = 2.0 * (x * z - w * y);
    R[2][1] = 2.0 * (y * z + w * x);
    R[2][2] = 1.0 - 2.0 * (x * x + y * y);
    return 0;
}

/* Fills in (all but dt) and *t from the current row. */
static int read_row(const csv_reader *rd, const char *path, const colmap *m,
                    hpfc_input *in, double *t)
{
    const char *qn[HPFC_MAX_DOF], *qdn[HPFC_MAX_DOF];
    int i;
    memset(in, 0, sizeof *in);
    for (i = 0; i < m->n; ++i) {
        qn[i] = m->qname[i];
        qdn[i] = m->qdname[i];
    }
    if (cell_value(rd, path, m->t, "t", t) != 0) return -1;
    if (cells(rd, path, m->q, qn, m->n, in->q) != 0) return -1;
    if (cells(rd, path, m->qd, qdn, m->n, in->qd) != 0) return -1;
    if (cells(rd, path, m->F, F_names, 6, in->wrench) != 0) return -1;
    if (cells(rd, path, m->rp, rp_names, 3, in->ref.pose.p) != 0) return -1;
    if (m->use_quat) {
        double qv[4], norm = 0.0;
        if (cells(rd, path, m->rq, rq_names, 4, qv) != 0) return -1;
        if (quat_to_R(qv, in->ref.pose.R, &norm) != 0) {
            fprintf(stderr, PROG ": %s:%ld: columns ref_qw..ref_qz: not a unit quaternion "
                    "(norm %.17g)\n", path, rd->line, norm);
            return -1;
        }
    } else {
        double w[3];
        if (cells(rd, path, m->rr, rr_names, 3, w) != 0) return -1;
        hpfc_rot_exp(w, in->ref.pose.R);
    }
    if (m->has_tw) {
        if (cells(rd, path, m->tw, tw_names, 6, in->ref.twist) != 0) return -1;
        in->ref.flags |= HPFC_REF_HAS_TWIST;
    }
    if (m->has_ac) {
        if (cells(rd, path, m->ac, ac_names, 6, in->ref.accel) != 0) return -1;
        in->ref.flags |= HPFC_REF_HAS_ACCEL;
    }
    return 0;
}

/* ---------------------------------------------------------------- output */

/* The enum's own names: short, stable and free of commas, unlike hpfc_status_str. No
 * default case, so a new status is a compile error (-Wswitch) until it is named here. */
static const char *status_name(hpfc_status s)
{
    switch (s) {
    case HPFC_OK: return "HPFC_OK";
    case HPFC_E_NULL: return "HPFC_E_NULL";
    case HPFC_E_DIM: return "HPFC_E_DIM";
    case HPFC_E_NONFINITE: return "HPFC_E_NONFINITE";
    case HPFC_E_RANGE: return "HPFC_E_RANGE";
    case HPFC_E_PARAM: return "HPFC_E_PARAM";
    case HPFC_E_CHAIN: return "HPFC_E_CHAIN";
    case HPFC_E_RANK_LOSS: return "HPFC_E_RANK_LOSS";
    case HPFC_E_NO_CONVERGENCE: return "HPFC_E_NO_CONVERGENCE";
    case HPFC_E_NOT_INIT: return "HPFC_E_NOT_INIT";
    case HPFC_E_NOT_FOUND: return "HPFC_E_NOT_FOUND";
    case HPFC_E_LIMIT: return "HPFC_E_LIMIT";
    case HPFC_E_OSCILLATION: return "HPFC_E_OSCILLATION";
    case HPFC_STATUS_COUNT: break;
    }
    return "HPFC_E_UNKNOWN";
}

static void put_names(FILE *f, const char *prefix, const char *const *suffix, int cnt)
{
    int i;
    for (i = 0; i < cnt; ++i) fprintf(f, ",%s%s", prefix, suffix[i]);
}

static void put_indexed(FILE *f, const char *prefix, int cnt)
{
    int i;
    for (i = 0; i < cnt; ++i) fprintf(f, ",%s%d", prefix, i);
}

static const char *const zab[3] = {"z", "a", "b"};
static const char *const xyz[3] = {"x", "y", "z"};
static const char *const err6[6] = {"x", "y", "z", "rx", "ry", "rz"};
static const char *const wf6[6] = {"Fx_f", "Fy_f", "Fz_f", "Ta_f", "Tb_f", "Tc_f"};
static const char *const rot3[3] = {"rx", "ry", "rz"};

static void write_header(FILE *f, int n)
{
    fputs("t,status,status_name", f);
    put_indexed(f, "qdd", n);
    put_names(f, "sigma_", zab, 3);
    put_names(f, "dsigma_", zab, 3);
    put_names(f, "phi_", zab, 3);
    fputs(",sigma_in,phi_in,in_active", f);
    put_names(f, "s_", zab, 3);
    fputs(",s_in,rows1,rank1", f);
    put_indexed(f, "sv1_", 4);
    fputs(",rank2", f);
    put_indexed(f, "sv2_", 6);
    fputs(",rank3,res1,res2,res3", f);
    put_names(f, "err_", err6, 6);
    put_names(f, "", wf6, 6);
    put_names(f, "tcp_", xyz, 3);
    put_names(f, "tcp_", rot3, 3);
    fputc('\n', f);
}

/* %.17g: every double printed reads back as the same double. */
static void put_d(FILE *f, const double *v, int cnt)
{
    int i;
    for (i = 0; i < cnt; ++i) fprintf(f, ",%.17g", v[i]);
}

static void write_row(FILE *f, double t, int n, const hpfc_output *o, const double tcp_r[3])
{
    double sv[HPFC_MAT_MAX];
    fprintf(f, "%.17g,%d,%s", t, (int)o->status, status_name(o->status));
    put_d(f, o->qdd_c, n);
    put_d(f, o->sigma_eq, 3);
    put_d(f, o->dsigma_eq, 3);
    put_d(f, o->phi_eq, 3);
    fprintf(f, ",%.17g,%.17g,%d", o->sigma_in, o->phi_in, o->in_active);
    put_d(f, o->s_eq, 3);
    fprintf(f, ",%.17g,%d,%d", o->s_in, o->rows1, o->rank1);
    (void)hpfc_output_sv(o, 1, sv);
    put_d(f, sv, 4);
    fprintf(f, ",%d", o->rank2);
    (void)hpfc_output_sv(o, 2, sv);
    put_d(f, sv, 6);
    fprintf(f, ",%d", o->rank3);
    put_d(f, o->res, 3);
    put_d(f, o->err, 6);
    put_d(f, o->wrench_f, 6);
    put_d(f, o->tcp.p, 3);
    put_d(f, tcp_r, 3);
    fputc('\n', f);
}

/* ---------------------------------------------------------------- main */

typedef struct {
    hpfc_chain chain;
    hpfc_params params;
    hpfc_ctrl ctrl;
    csv_reader rd;
    colmap cols;
    unsigned long counts[HPFC_STATUS_COUNT + 1];   /* last: out-of-range codes */
    unsigned long rows;
} replay;

/* Why the replay stopped early, for the summary line. */
typedef enum { STOP_NONE, STOP_INPUT, STOP_OUTPUT } stop_reason;

static void summary(const replay *r, stop_reason stopped)
{
    unsigned long bad = r->rows - r->counts[HPFC_OK];
    int s;
    fprintf(stderr, PROG ": rows=%lu ok=%lu errors=%lu", r->rows, r->counts[HPFC_OK], bad);
    for (s = 1; s <= (int)HPFC_STATUS_COUNT; ++s) {
        if (r->counts[s] == 0) continue;
        fprintf(stderr, " %s=%lu",
                s < (int)HPFC_STATUS_COUNT ? status_name((hpfc_status)s) : "other",
                r->counts[s]);
    }
    fputs(stopped == STOP_INPUT ? " (stopped at an input error)\n"
          : stopped == STOP_OUTPUT ? " (stopped: the output could not be written)\n" : "\n", stderr);
}

/* 1 when a and b name the same existing file: writing the output over the log being
 * read would destroy the recording. */
static int same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    if (stat(a, &sa) != 0 || stat(b, &sb) != 0) return 0;
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

static int run(replay *r, const cmdline *cl)
{
    FILE *in = stdin, *out = stdout;
    const char *in_name = cl->in_path;
    double t_prev = 0.0;
    int rc = EXIT_ALL_OK;
    stop_reason stop = STOP_NONE;
    csv_result cr;

    if (strcmp(cl->in_path, "-") == 0) {
        in_name = "(stdin)";
    } else {
        in = fopen(cl->in_path, "r");
        if (in == NULL) {
            fprintf(stderr, PROG ": %s: %s\n", cl->in_path, strerror(errno));
            return EXIT_INPUT;
        }
    }
    csv_reader_init(&r->rd, in);
    cr = csv_next(&r->rd);
    if (cr != CSV_OK) {
        if (cr == CSV_EOF) {
            fprintf(stderr, PROG ": %s: empty file: a header line is required\n", in_name);
        } else {
            fprintf(stderr, PROG ": %s:%ld: %s\n", in_name, r->rd.line, csv_result_str(cr));
        }
        rc = EXIT_INPUT;
        goto done;
    }
    if (map_header(&r->rd, in_name, r->chain.n, &r->cols) != 0) {
        rc = EXIT_INPUT;
        goto done;
    }
    /* The output is opened only once the header is known good, so a bad log never
     * truncates an existing output file. */
    if (cl->out_path != NULL) {
        if (in != stdin && same_file(cl->in_path, cl->out_path)) {
            fprintf(stderr, PROG ": output %s is the input file\n", cl->out_path);
            rc = EXIT_INPUT;
            goto done;
        }
        out = fopen(cl->out_path, "w");
        if (out == NULL) {
            fprintf(stderr, PROG ": %s: %s\n", cl->out_path, strerror(errno));
            out = stdout;
            rc = EXIT_INPUT;
            goto done;
        }
    }
    write_header(out, r->chain.n);

    for (;;) {
        hpfc_input inp;
        hpfc_output o;
        hpfc_status st;
        double t = 0.0, tcp_r[3] = {0.0, 0.0, 0.0};
        cr = csv_next(&r->rd);
        if (cr == CSV_EOF) break;
        if (cr != CSV_OK) {
            fprintf(stderr, PROG ": %s:%ld: %s\n", in_name, r->rd.line, csv_result_str(cr));
            rc = EXIT_INPUT;
            break;
        }
        if (r->rd.n == 1 && r->rd.cell[0][0] == '\0') {
            fprintf(stderr, PROG ": %s:%ld: empty line\n", in_name, r->rd.line);
            rc = EXIT_INPUT;
            break;
        }
        if (r->rd.n != r->cols.ncols) {
            fprintf(stderr, PROG ": %s:%ld: %d cells, the header has %d\n", in_name,
                    r->rd.line, r->rd.n, r->cols.ncols);
            rc = EXIT_INPUT;
            break;
        }
        if (read_row(&r->rd, in_name, &r->cols, &inp, &t) != 0) {
            rc = EXIT_INPUT;
            break;
        }
        if (r->rows > 0 && !(t > t_prev)) {
            fprintf(stderr, PROG ": %s:%ld: column %d (t): time %.17g is not after the "
                    "previous row's %.17g\n", in_name, r->rd.line, r->cols.t + 1, t, t_prev);
            rc = EXIT_INPUT;
            break;
        }
        inp.dt = r->rows == 0 ? r->params.Ts : t - t_prev;
        t_prev = t;

        memset(&o, 0, sizeof o);
        st = hpfc_step(&r->ctrl, &inp, &o);
        if (st == HPFC_OK || st == HPFC_E_RANK_LOSS) {
            hpfc_rot_log((const double(*)[3])o.tcp.R, tcp_r);
        } else {
            /* Only qdd_c and the status are defined after other errors: print zeros for
             * the rest rather than whatever the step left half-written. */
            hpfc_output z;
            memset(&z, 0, sizeof z);
            memcpy(z.qdd_c, o.qdd_c, sizeof z.qdd_c);
            o = z;
        }
        o.status = st;
        write_row(out, t, r->chain.n, &o, tcp_r);
        /* A log can be long: stop at the first failed write, not at the end. */
        if (ferror(out)) break;
        ++r->rows;
        if ((int)st >= 0 && st < HPFC_STATUS_COUNT) {
            ++r->counts[st];
        } else {
            ++r->counts[HPFC_STATUS_COUNT];
        }
        if (st != HPFC_OK && rc == EXIT_ALL_OK) rc = EXIT_ROW_ERROR;
    }
    if (rc != EXIT_INPUT && r->rows == 0) {
        fprintf(stderr, PROG ": %s: warning: no data rows after the header\n", in_name);
    }

done:
    if (rc == EXIT_INPUT) stop = STOP_INPUT;
    if (output_close(out, PROG, out == stdout ? "standard output" : cl->out_path) != 0) {
        rc = EXIT_INPUT;
        stop = STOP_OUTPUT;
    }
    if (in != stdin) fclose(in);
    summary(r, stop);
    return rc;
}

int main(int argc, char **argv)
{
    /* static: the context holds the controller and a 16 kB line buffer; this keeps it
     * off the stack, and main runs once. */
    static replay r;
    cmdline cl;
    const char *bad = NULL;
    char err[600];
    hpfc_status st;

    if (parse_cmdline(argc, argv, &cl) != 0) {
        usage(stderr);
        return EXIT_INPUT;
    }
    if (cl.help) {
        usage(stdout);
        return output_close(stdout, PROG, "standard output") == 0 ? EXIT_ALL_OK : EXIT_INPUT;
    }
    st = hpfc_robot_by_name(cl.robot, &r.chain);
    if (st != HPFC_OK) {
        if (st == HPFC_E_NOT_FOUND) {
            fprintf(stderr, PROG ": --robot: unknown arm '%s' (sawyer, panda, iiwa14)\n",
                    cl.robot);
        } else {
            fprintf(stderr, PROG ": --robot %s: %s\n", cl.robot, hpfc_status_str(st));
        }
        usage(stderr);
        return EXIT_INPUT;
    }
    hpfc_params_default(&r.params);
    /* the arm's own home unless the parameters name another: Table 2's is the Sawyer's */
    (void)hpfc_robot_home_by_name(cl.robot, r.params.q0);
    if (apply_params(argc, argv, &r.params, r.chain.n) != 0) return EXIT_INPUT;
    if (hpfc_params_file_check(&r.params, r.chain.n, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        return EXIT_INPUT;
    }
    st = hpfc_init(&r.ctrl, &r.chain, &r.params, &bad);
    if (st != HPFC_OK) {
        fprintf(stderr, PROG ": hpfc_init: %s%s%s\n", hpfc_status_str(st),
                bad ? ": field " : "", bad ? bad : "");
        return EXIT_INPUT;
    }
    return run(&r, &cl);
}
