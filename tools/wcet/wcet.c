/* hpfc-wcet: times hpfc_step and its parts per call (clock_gettime, TSC) over the classes
 * of states.c, checks each class is what it claims, and runs one class alone for
 * callgrind. tools/wcet/run_wcet.sh drives it for `make wcet`; docs/timing.md. */
#include "timing_states.h"

#include "priority.h" /* private (src/): the parts of hpfc_step timed alone */

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
#define HAVE_TSC 1
/* No rdtscp on every x86 (not on this VM's CPU model): lfence orders rdtsc instead. */
static inline uint64_t tsc_start(void)
{
    uint64_t t;
    _mm_lfence();
    t = __rdtsc();
    _mm_lfence();
    return t;
}
static inline uint64_t tsc_stop(void)
{
    _mm_lfence();
    return __rdtsc();
}
#else
#define HAVE_TSC 0
static inline uint64_t tsc_start(void) { return 0; }
static inline uint64_t tsc_stop(void) { return 0; }
#endif

#define MAX_CLASSES 32
#define EXIT_BUDGET 3   /* the run's median exceeded --budget-ns */
#define EXIT_CHECK 4    /* a class is not what it claims, or a setup failed */

static int64_t now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (int64_t)t.tv_sec * 1000000000 + (int64_t)t.tv_nsec;
}

/* One timed call: the statement between two clock and two TSC readings. Calls into
 * the library are opaque to the compiler, so they cannot move out of the interval. */
#define TIMED(k, stmt)                                     \
    do {                                                   \
        const int64_t t0_ = now_ns();                      \
        const uint64_t c0_ = tsc_start();                  \
        stmt;                                              \
        {                                                  \
            const uint64_t c1_ = tsc_stop();               \
            const int64_t t1_ = now_ns();                  \
            ns_buf[k] = t1_ - t0_;                         \
            cy_buf[k] = (int64_t)(c1_ - c0_);              \
        }                                                  \
    } while (0)

static int64_t *ns_buf, *cy_buf;
static volatile double sink; /* results land here so no call is optimised away */

typedef struct {
    double min, med, p99, p999, max, mean;
} stats;

static int cmp_i64(const void *a, const void *b)
{
    const int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* Nearest-rank percentile of a sorted array. */
static double pct(const int64_t *x, int n, double p)
{
    int k = (int)ceil(p * (double)n) - 1;
    if (k < 0) k = 0;
    if (k > n - 1) k = n - 1;
    return (double)x[k];
}

static void stats_of(int64_t *x, int n, stats *s)
{
    double sum = 0.0;
    int i;
    for (i = 0; i < n; ++i) sum += (double)x[i];
    qsort(x, (size_t)n, sizeof *x, cmp_i64);
    s->min = (double)x[0];
    s->med = pct(x, n, 0.5);
    s->p99 = pct(x, n, 0.99);
    s->p999 = pct(x, n, 0.999);
    s->max = (double)x[n - 1];
    s->mean = sum / (double)n;
}

static void print_row(const char *name, const char *extra, int n)
{
    stats a, b;
    stats_of(ns_buf, n, &a);
    stats_of(cy_buf, n, &b);
    printf("%-22s %-14s %6.0f %6.0f %6.0f %7.0f %8.0f", name, extra, a.min, a.med, a.p99, a.p999,
           a.max);
    if (HAVE_TSC)
        printf(" | %6.0f %6.0f %6.0f %7.0f %9.0f", b.min, b.med, b.p99, b.p999, b.max);
    printf("\n");
}

static void print_head(const char *what)
{
    printf("%-22s %-14s %6s %6s %6s %7s %8s", what, "", "min", "median", "p99", "p99.9",
           "max ns");
    if (HAVE_TSC) printf(" | %6s %6s %6s %7s %9s", "min", "median", "p99", "p99.9", "max cyc");
    printf("\n");
}

/* ------------------------------------------------------------------ class checks */

static int popcount6(unsigned m)
{
    int c = 0, i;
    for (i = 0; i < 6; ++i) c += (int)((m >> i) & 1u);
    return c;
}

/* 1 when a joint in its limit zone (phi >= 0, joint_limits.c) has no row in the step's
 * output: its row was released (hpfc_step, solve_stage). */
static int released_rows(const hpfc_chain *ch, const hpfc_params *p, const hpfc_input *in,
                         const hpfc_output *o)
{
    int j;
    for (j = 0; j < ch->n; ++j) {
        const double up = in->q[j] - (ch->joint[j].upper - p->jl_margin) + p->K_jl * in->qd[j];
        const double lo = (ch->joint[j].lower + p->jl_margin) - in->q[j] - p->K_jl * in->qd[j];
        if ((up >= 0.0 || lo >= 0.0) && !(o->jl_mask & (1u << j)) &&
            !(o->limit_flags & HPFC_LIM_ROWS_FULL))
            return 1;
    }
    return 0;
}

/* One pass of the class through a fresh controller: the statuses, the level-1 rows,
 * the ranks, the inequality's switching; fails when the class is not what it says. */
static int verify_class(const timing_class *c, int quiet)
{
    static hpfc_ctrl ctrl;
    hpfc_output o;
    int st_count[HPFC_STATUS_COUNT] = {0};
    int rows4 = 0, toggles = 0, prev_act = -1, r1min = 99, r1max = -1, r2min = 99, r2max = -1;
    int r3min = 99, r3max = -1, i, ok = 1, nok = 0, rank2_short = 0, jl_held = 0;
    int jl_released = 0, jl_max = 0;
    hpfc_chain ch;
    const int rows2 = popcount6(c->p.track_mask);
    double ratio_min = 1e300, sv1[HPFC_MAT_MAX];
    char why[160] = "";

    if (timing_ctrl_init(c, &ctrl) != HPFC_OK || timing_chain(c, &ch) != HPFC_OK) {
        fprintf(stderr, "wcet: %s: controller init failed\n", c->name);
        return 0;
    }
    for (i = 0; i < c->count; ++i) {
        const hpfc_status st = hpfc_step(&ctrl, &c->in[i], &o);
        st_count[st]++;
        if (st != HPFC_OK) {
            prev_act = -1;
            continue;
        }
        ++nok;
        if (o.rows1 == 4) rows4++;
        if (prev_act >= 0 && o.in_active != prev_act) toggles++;
        prev_act = o.in_active;
        if (o.rank1 < r1min) r1min = o.rank1;
        if (o.rank1 > r1max) r1max = o.rank1;
        if (o.rank2 < r2min) r2min = o.rank2;
        if (o.rank2 > r2max) r2max = o.rank2;
        if (o.rank3 < r3min) r3min = o.rank3;
        if (o.rank3 > r3max) r3max = o.rank3;
        if (o.rank2 < rows2) rank2_short++;
        if (o.jl_rows > 0) jl_held++;
        if (o.jl_rows > jl_max) jl_max = o.jl_rows;
        if (released_rows(&ch, &c->p, &c->in[i], &o)) jl_released++;
        if (hpfc_output_sv(&o, 1, sv1) > 0 && sv1[0] > 0.0 &&
            sv1[o.rows1 - 1] / sv1[0] < ratio_min)
            ratio_min = sv1[o.rows1 - 1] / sv1[0];
    }
    if (c->expect != TIMING_EXPECT_MIXED && st_count[c->expect] != c->count) {
        ok = 0;
        snprintf(why, sizeof why, "expected %s on every step", hpfc_status_str((hpfc_status)c->expect));
    } else if (strcmp(c->name, "all_active") == 0 && (rows4 != nok || rank2_short != nok)) {
        ok = 0;
        snprintf(why, sizeof why, "inequality row on %d and level 2 short of rank on %d of %d",
                 rows4, rank2_short, nok);
    } else if (strcmp(c->name, "switching") == 0 && toggles != nok - 1) {
        ok = 0;
        snprintf(why, sizeof why, "the inequality switched %d times in %d steps", toggles, nok);
    } else if (strcmp(c->name, "sing_l2") == 0 && rank2_short != nok) {
        ok = 0;
        snprintf(why, sizeof why, "level 2 kept full rank on %d steps", nok - rank2_short);
    } else if (strcmp(c->name, "jl_zone") == 0 && !(jl_held > nok / 4 && jl_released > nok / 8)) {
        ok = 0;
        snprintf(why, sizeof why, "joint-limit rows held on %d and released on %d of %d steps",
                 jl_held, jl_released, nok);
    } else if (strcmp(c->name, "jl_all") == 0 && !(jl_held > nok / 4 && jl_max >= 3)) {
        ok = 0;
        snprintf(why, sizeof why, "joint-limit rows held on %d of %d steps, at most %d at once",
                 jl_held, nok, jl_max);
    } else if (strcmp(c->name, "near_sing") == 0 && (r1min != 3 || !(ratio_min > 0.01))) {
        ok = 0;
        snprintf(why, sizeof why, "level 1 rank %d, min s3/s1 %.4g", r1min, ratio_min);
    }
    if (!quiet || !ok) {
        int s;
        printf("%-22s %5d steps:", c->name, c->count);
        for (s = 0; s < HPFC_STATUS_COUNT; ++s)
            if (st_count[s]) printf(" %s %d", s == HPFC_OK ? "ok" : hpfc_status_str((hpfc_status)s), st_count[s]);
        if (nok > 0)
            printf("; 4-row level 1 %d, ineq switches %d, rank1 %d-%d, rank2 %d-%d of %d, "
                   "rank3 %d-%d, min s_last/s_1(A_1) %.3g, joint-limit rows on %d, released "
                   "on %d",
                   rows4, toggles, r1min, r1max, r2min, r2max, rows2, r3min, r3max, ratio_min,
                   jl_held, jl_released);
        printf("%s%s\n", ok ? "" : "  FAILED: ", why);
    }
    return ok;
}

/* ------------------------------------------------------------------ timing */

/* calls steps of class c, cycling over its inputs; the controller is reset whenever
 * the inputs wrap around, so every pass replays the class exactly as a fresh run. */
static void time_class(const timing_class *c, int calls, int *st_count)
{
    static hpfc_ctrl ctrl;
    hpfc_output o;
    int k, i = 0;
    double acc = 0.0;
    (void)timing_ctrl_init(c, &ctrl);
    /* warm-up pass: caches and branch predictors as in a running loop */
    for (k = 0; k < c->count && k < 2000; ++k) (void)hpfc_step(&ctrl, &c->in[k], &o);
    (void)hpfc_reset(&ctrl);
    for (k = 0; k < calls; ++k) {
        hpfc_status st;
        if (i == c->count) {
            i = 0;
            (void)hpfc_reset(&ctrl);
        }
        TIMED(k, st = hpfc_step(&ctrl, &c->in[i], &o));
        st_count[st]++;
        acc += o.qdd_c[0];
        ++i;
    }
    sink = acc;
}

/* Per-state inputs of the parts, prepared outside the timed intervals. */
typedef struct {
    hpfc_mat A1, A2, M2;
    double b1[4], b2[3], r3[HPFC_MAX_DOF];
    double qdd1[HPFC_MAX_DOF], qdd2[HPFC_MAX_DOF];
    hpfc_nullspace ns1, ns2;
} part_in;

/* The level-1 task as hpfc_step forms it with the inequality row on (4 x 7), the
 * default level-2 task (3 x 7), the level-3 residual, and the projectors between. */
static int prepare_parts(const hpfc_chain *ch, const hpfc_params *p, const hpfc_input *in,
                         part_in *pi)
{
    static const int jr[3] = {2, 3, 4}, j2[3] = {0, 1, 5};
    const hpfc_pinv_tol tol = {p->pinv_rtol, p->pinv_atol};
    hpfc_kin k;
    hpfc_mat M, N;
    hpfc_svd d;
    hpfc_nullspace ns;
    double F, hx = 1.0, hy = 0.0;
    int i, j;
    if (hpfc_kin_eval(ch, in->q, &k) != HPFC_OK) return -1;
    F = sqrt(in->wrench[0] * in->wrench[0] + in->wrench[1] * in->wrench[1]);
    if (F > 1e-3) {
        hx = in->wrench[0] / F;
        hy = in->wrench[1] / F;
    }
    pi->A1.rows = 4;
    pi->A1.cols = ch->n;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < ch->n; ++j) pi->A1.a[i][j] = p->K_eq[i] * k.Jn[jr[i]][j];
        pi->b1[i] = -(p->W_eq[i] / p->Ks_eq[i]) * p->u_plus * tanh(in->wrench[2 + i]);
    }
    for (j = 0; j < ch->n; ++j) pi->A1.a[3][j] = p->K_in * (hx * k.Jn[0][j] + hy * k.Jn[1][j]);
    pi->b1[3] = -(p->W_in / p->Ks_xy) * p->u_plus * 0.5;
    pi->A2.rows = 3;
    pi->A2.cols = ch->n;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < ch->n; ++j) pi->A2.a[i][j] = k.J[j2[i]][j];
        pi->b2[i] = p->K_Tp * (i < 2 ? in->ref.pose.p[i] - k.tcp.p[i] : 0.01);
    }
    (void)hpfc_nullspace_init(&ns, ch->n);
    for (j = 0; j < HPFC_MAX_DOF; ++j) pi->qdd1[j] = 0.0;
    if (hpfc_task_add(&ns, &pi->A1, pi->b1, &tol, pi->qdd1, &M, &d, NULL) != HPFC_OK) return -1;
    pi->ns1 = ns;
    if (hpfc_nullspace_matrix(&ns, &N) != HPFC_OK || hpfc_mat_mul(&pi->A2, &N, &pi->M2) != HPFC_OK)
        return -1;
    for (j = 0; j < HPFC_MAX_DOF; ++j) pi->qdd2[j] = pi->qdd1[j];
    if (hpfc_task_add(&ns, &pi->A2, pi->b2, &tol, pi->qdd2, &M, &d, NULL) != HPFC_OK) return -1;
    pi->ns2 = ns;
    for (j = 0; j < ch->n; ++j)
        pi->r3[j] = -p->K_3v * in->qd[j] + p->K_3p * (p->q0[j] - in->q[j]) - pi->qdd2[j];
    return 0;
}

static int time_parts(const timing_class *run, int calls)
{
    static hpfc_kin kin;
    static hpfc_mat M, X, A;
    static hpfc_svd d;
    hpfc_chain ch;
    hpfc_params p = run->p;
    const hpfc_pinv_tol tol = {p.pinv_rtol, p.pinv_atol};
    part_in *pi, cur;
    hpfc_nullspace ns;
    double qdd[HPFC_MAX_DOF], y[HPFC_MAX_DOF];
    int i, k, rank, part, n;
    hpfc_level_factor fac;
    /* level_add is what hpfc_step runs; task_add the same level with its singular
     * values always computed (hpfc_output_sv's work, when a logger asks for it) */
    const char *names[] = {"timer (empty)",        "kin_eval",
                           "level_add L1 4x7",     "level_add L2 3x7",
                           "task_add L1 4x7 +sv",  "task_add L2 3x7 +sv",
                           "pinv 4x7 (A1)",        "pinv 3x7 (A2 N1)",
                           "svd 4x7 (A1)",         "project L3",
                           "recursion L1-L3"};
    if (hpfc_robot_sawyer(&ch) != HPFC_OK) return -1;
    n = ch.n;
    pi = (part_in *)malloc((size_t)run->count * sizeof *pi);
    if (pi == NULL) return -1;
    for (i = 0; i < run->count; ++i)
        if (prepare_parts(&ch, &p, &run->in[i], &pi[i]) != 0) {
            free(pi);
            return -1;
        }
    printf("\nparts of the step, on the recorded run's states (%d calls each; every figure "
           "includes the timer overhead of the first row)\n", calls);
    print_head("part");
    for (part = 0; part < (int)(sizeof names / sizeof names[0]); ++part) {
        double acc = 0.0;
        for (k = 0, i = 0; k < calls; ++k, ++i) {
            if (i == run->count) i = 0;
            /* a hot copy, as hpfc_step has its matrices in its own workspace */
            cur = pi[i];
            switch (part) {
            case 0:
                TIMED(k, (void)0);
                break;
            case 1:
                TIMED(k, (void)hpfc_kin_eval(&ch, run->in[i].q, &kin));
                acc += kin.J[0][0];
                break;
            case 2:
                TIMED(k, {
                    (void)hpfc_nullspace_init(&ns, n);
                    memset(qdd, 0, sizeof qdd);
                    (void)hpfc_level_add(&ns, &cur.A1, cur.b1, &tol, qdd, &d, &rank, &fac,
                                         HPFC_LEVEL_WHOLE);
                });
                acc += qdd[0];
                break;
            case 3:
                ns = cur.ns1;
                memcpy(qdd, cur.qdd1, sizeof qdd);
                TIMED(k, (void)hpfc_level_add(&ns, &cur.A2, cur.b2, &tol, qdd, &d, &rank, &fac, 0));
                acc += qdd[0];
                break;
            case 4:
                TIMED(k, {
                    (void)hpfc_nullspace_init(&ns, n);
                    memset(qdd, 0, sizeof qdd);
                    (void)hpfc_task_add(&ns, &cur.A1, cur.b1, &tol, qdd, &M, &d, &rank);
                });
                acc += qdd[0];
                break;
            case 5:
                ns = cur.ns1;
                memcpy(qdd, cur.qdd1, sizeof qdd);
                TIMED(k, (void)hpfc_task_add(&ns, &cur.A2, cur.b2, &tol, qdd, &M, &d, &rank));
                acc += qdd[0];
                break;
            case 6:
                TIMED(k, (void)hpfc_pinv(&cur.A1, &tol, &X, &d, &rank));
                acc += X.a[0][0];
                break;
            case 7:
                TIMED(k, (void)hpfc_pinv(&cur.M2, &tol, &X, &d, &rank));
                acc += X.a[0][0];
                break;
            case 8:
                A = cur.A1;
                TIMED(k, (void)hpfc_svd_compute(&A, &d));
                acc += d.s[0];
                break;
            case 9:
                TIMED(k, hpfc_nullspace_project(&cur.ns2, cur.r3, y));
                acc += y[0];
                break;
            default:
                TIMED(k, {
                    int j;
                    double r3[HPFC_MAX_DOF];
                    (void)hpfc_nullspace_init(&ns, n);
                    memset(qdd, 0, sizeof qdd);
                    (void)hpfc_level_add(&ns, &cur.A1, cur.b1, &tol, qdd, &d, &rank, &fac,
                                         HPFC_LEVEL_WHOLE);
                    (void)hpfc_level_add(&ns, &cur.A2, cur.b2, &tol, qdd, &d, &rank, &fac, 0);
                    for (j = 0; j < n; ++j)
                        r3[j] = -p.K_3v * run->in[i].qd[j] +
                                p.K_3p * (p.q0[j] - run->in[i].q[j]) - qdd[j];
                    hpfc_nullspace_project(&ns, r3, r3);
                    for (j = 0; j < n; ++j) qdd[j] += r3[j];
                });
                acc += qdd[0];
                break;
            }
        }
        sink = acc;
        print_row(names[part], "", calls);
    }
    free(pi);
    return 0;
}

/* ------------------------------------------------------------------ modes */

static void usage(void)
{
    fprintf(stderr,
            "usage: hpfc-wcet record FILE [STEPS]      record the E1 toy run's inputs\n"
            "       hpfc-wcet sizes                    static sizes of the structs\n"
            "       hpfc-wcet list FILE                classes: name, states, description\n"
            "       hpfc-wcet verify FILE              check every class, print its profile\n"
            "       hpfc-wcet time FILE [CALLS [BUDGET_NS]]  time every class and the parts\n"
            "       hpfc-wcet class FILE NAME STEPS    run one class only (for callgrind)\n");
}

static int load_classes(const char *path, timing_class *cls, const char *only)
{
    hpfc_input *run;
    int nrun, n;
    if (timing_load(path, &run, &nrun) != 0) return -1;
    n = timing_classes(run, nrun, cls, MAX_CLASSES, only);
    free(run);
    return n;
}

static int mode_time(const char *path, int calls, double budget_ns)
{
    static timing_class cls[MAX_CLASSES];
    int n = load_classes(path, cls, NULL), i, ok = 1, run_ix;
    double run_med = 0.0, tsc_ghz = 0.0;
    if (n < 1) return EXIT_CHECK;
    ns_buf = (int64_t *)malloc((size_t)calls * sizeof *ns_buf);
    cy_buf = (int64_t *)malloc((size_t)calls * sizeof *cy_buf);
    if (ns_buf == NULL || cy_buf == NULL) return EXIT_CHECK;

    printf("classes (one pass each through a fresh controller):\n");
    for (i = 0; i < n; ++i) ok &= verify_class(&cls[i], 0);
    if (!ok) {
        printf("wcet: a class failed its check\n");
        return EXIT_CHECK;
    }
    printf("\nhpfc_step per class: %d calls each, inputs cycled, controller reset at each "
           "wrap-around;\nns by clock_gettime(CLOCK_MONOTONIC), cycles by lfence+rdtsc, "
           "both around each call\n", calls);
    print_head("class");
    run_ix = timing_find(cls, n, "run");
    for (i = 0; i < n; ++i) {
        int st_count[HPFC_STATUS_COUNT] = {0}, s, best = 0;
        char extra[32];
        double sum_ns = 0.0, sum_cy = 0.0;
        int j;
        time_class(&cls[i], calls, st_count);
        for (s = 0; s < HPFC_STATUS_COUNT; ++s)
            if (st_count[s] > st_count[best]) best = s;
        snprintf(extra, sizeof extra, "%s %d%%", best == HPFC_OK ? "ok" :
                 best == HPFC_E_RANK_LOSS ? "rank-loss" :
                 best == HPFC_E_NONFINITE ? "nonfinite" : "other",
                 (int)(100.0 * st_count[best] / calls + 0.5));
        if (i == run_ix) {
            for (j = 0; j < calls; ++j) {
                sum_ns += (double)ns_buf[j];
                sum_cy += (double)cy_buf[j];
            }
            tsc_ghz = sum_cy / sum_ns;
            {
                int64_t *tmp = (int64_t *)malloc((size_t)calls * sizeof *tmp);
                if (tmp == NULL) return EXIT_CHECK;
                memcpy(tmp, ns_buf, (size_t)calls * sizeof *tmp);
                qsort(tmp, (size_t)calls, sizeof *tmp, cmp_i64);
                run_med = pct(tmp, calls, 0.5);
                free(tmp);
            }
        }
        print_row(cls[i].name, extra, calls);
        fflush(stdout);
    }
    if (HAVE_TSC) printf("TSC rate over the run class: %.3f GHz\n", tsc_ghz);
    if (time_parts(&cls[run_ix < 0 ? 0 : run_ix], calls) != 0) {
        fprintf(stderr, "wcet: preparing the parts failed\n");
        return EXIT_CHECK;
    }
    timing_classes_free(cls, n);
    printf("\nmedian of hpfc_step on the recorded run: %.0f ns (budget %.0f ns): %s\n", run_med,
           budget_ns, run_med <= budget_ns ? "ok" : "EXCEEDED");
    free(ns_buf);
    free(cy_buf);
    return run_med <= budget_ns ? 0 : EXIT_BUDGET;
}

/* Runs steps periods of one class; under callgrind --toggle-collect=hpfc_step only the
 * calls below are counted (building the class calls kinematics and SVDs, no step). */
static int mode_class(const char *path, const char *name, int steps)
{
    static timing_class cls[1];
    static hpfc_ctrl ctrl;
    hpfc_output o;
    int st_count[HPFC_STATUS_COUNT] = {0};
    int n = load_classes(path, cls, name), k, i = 0, s;
    if (n != 1) {
        fprintf(stderr, "wcet: no class %s\n", name);
        return EXIT_CHECK;
    }
    if (timing_ctrl_init(&cls[0], &ctrl) != HPFC_OK) return EXIT_CHECK;
    for (k = 0; k < steps; ++k) {
        if (i == cls[0].count) {
            i = 0;
            (void)hpfc_reset(&ctrl);
        }
        st_count[hpfc_step(&ctrl, &cls[0].in[i++], &o)]++;
    }
    printf("class %s: %d steps:", name, steps);
    for (s = 0; s < HPFC_STATUS_COUNT; ++s)
        if (st_count[s]) printf(" %s %d", hpfc_status_str((hpfc_status)s), st_count[s]);
    printf("\n");
    timing_classes_free(cls, n);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc >= 3 && strcmp(argv[1], "record") == 0) {
        const int steps = argc > 3 ? atoi(argv[3]) : 2500;
        return timing_record(argv[2], steps) == 0 ? 0 : EXIT_CHECK;
    }
    if (argc == 2 && strcmp(argv[1], "sizes") == 0) {
        printf("sizeof(hpfc_params)  %6u bytes\n", (unsigned)sizeof(hpfc_params));
        printf("sizeof(hpfc_state)   %6u bytes\n", (unsigned)sizeof(hpfc_state));
        printf("sizeof(hpfc_work)    %6u bytes\n", (unsigned)sizeof(hpfc_work));
        printf("sizeof(hpfc_chain)   %6u bytes\n", (unsigned)sizeof(hpfc_chain));
        printf("sizeof(hpfc_ctrl)    %6u bytes (chain + params + state + work)\n",
               (unsigned)sizeof(hpfc_ctrl));
        printf("sizeof(hpfc_input)   %6u bytes\n", (unsigned)sizeof(hpfc_input));
        printf("sizeof(hpfc_output)  %6u bytes\n", (unsigned)sizeof(hpfc_output));
        return 0;
    }
    if (argc == 3 && (strcmp(argv[1], "list") == 0 || strcmp(argv[1], "verify") == 0)) {
        static timing_class cls[MAX_CLASSES];
        const int verify = strcmp(argv[1], "verify") == 0;
        int n = load_classes(argv[2], cls, NULL), i, ok = 1;
        if (n < 1) return EXIT_CHECK;
        for (i = 0; i < n; ++i) {
            if (verify) ok &= verify_class(&cls[i], 0);
            else printf("%s\t%d\t%s\n", cls[i].name, cls[i].count, cls[i].what);
        }
        timing_classes_free(cls, n);
        return ok ? 0 : EXIT_CHECK;
    }
    if (argc >= 3 && argc <= 5 && strcmp(argv[1], "time") == 0) {
        const int calls = argc > 3 ? atoi(argv[3]) : 1000000;
        const double budget = argc > 4 ? atof(argv[4]) : 2000.0;
        if (calls < 1000) {
            fprintf(stderr, "wcet: at least 1000 calls\n");
            return 2;
        }
        return mode_time(argv[2], calls, budget);
    }
    if (argc == 5 && strcmp(argv[1], "class") == 0) return mode_class(argv[2], argv[3], atoi(argv[4]));
    usage();
    return 2;
}
