/* The input sets of the WCET tool and the Eigen bench: the recorded toy-plant run and
 * adversarial classes built from it or from searched configurations. Deterministic
 * (own splitmix64 generator), so every report is reproducible on any host. */
#include "timing_states.h"

#include "toy_plant.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846
#define FILE_MAGIC "HPFCIN01"

/* States per synthetic class: enough distinct configurations that the class is a
 * family, not one point, and cheap to search (tens of SVDs each). */
#define SYNTH_COUNT 256

static const double sawyer_q0[7] = {0.003, -0.577, 0.002, 2.044, 0.104, 0.067, 3.382};

/* ------------------------------------------------------------------ random numbers */

static double rnd_u(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

static double rnd_range(uint64_t *s, double lo, double hi)
{
    return lo + (hi - lo) * rnd_u(s);
}

/* ------------------------------------------------------------------ recorded run */

int timing_record(const char *path, int steps)
{
    /* The loop of sim/toy/toy_run.c (E1: circle r = 80 mm, T = 10 s, wall 10 mm into
     * the path), kept here because toy_run does not hand out its inputs. */
    static toy_plant plant;
    static hpfc_ctrl ctrl;
    hpfc_chain chain;
    hpfc_params p;
    hpfc_input in;
    hpfc_output out;
    hpfc_pose tcp0;
    const double radius = 0.080, period = 10.0;
    double cx, cy, w;
    hpfc_input *rec;
    FILE *f;
    int k, i;
    uint32_t hdr[2];

    if (steps < 1) return -1;
    rec = (hpfc_input *)calloc((size_t)steps, sizeof *rec);
    if (rec == NULL) return -1;
    hpfc_params_default(&p);
    if (hpfc_robot_sawyer(&chain) != HPFC_OK || toy_plant_init(&plant, &chain, sawyer_q0) != 0 ||
        hpfc_init(&ctrl, &chain, &p, NULL) != HPFC_OK ||
        hpfc_kin_fk(&chain, sawyer_q0, &tcp0) != HPFC_OK) {
        fprintf(stderr, "timing states: recording setup failed\n");
        free(rec);
        return -1;
    }
    /* Nano25-class noise, as the noisy closed-loop test. */
    plant.noise_F = 0.03;
    plant.noise_T = 0.0015;
    plant.rng = 7;
    cx = tcp0.p[0] + radius;
    cy = tcp0.p[1];
    w = 2.0 * PI / period;
    plant.wall_on = 1;
    plant.wall_x = cx + radius + plant.tool_radius - 0.010;
    memset(&in, 0, sizeof in);
    in.ref.pose = tcp0;
    in.ref.flags = HPFC_REF_HAS_TWIST | HPFC_REF_HAS_ACCEL;
    for (k = 0; k < steps; ++k) {
        const double a = w * k * p.Ts + PI;
        hpfc_status st;
        in.ref.pose.p[0] = cx + radius * cos(a);
        in.ref.pose.p[1] = cy + radius * sin(a);
        in.ref.twist[0] = -radius * w * sin(a);
        in.ref.twist[1] = radius * w * cos(a);
        in.ref.accel[0] = -radius * w * w * cos(a);
        in.ref.accel[1] = -radius * w * w * sin(a);
        for (i = 0; i < chain.n; ++i) {
            in.q[i] = plant.q[i];
            in.qd[i] = plant.qd[i];
        }
        toy_plant_wrench(&plant, in.wrench);
        in.dt = p.Ts;
        rec[k] = in;
        st = hpfc_step(&ctrl, &in, &out);
        if (st != HPFC_OK) {
            fprintf(stderr, "timing states: the recorded run faulted at step %d: %s\n", k,
                    hpfc_status_str(st));
            free(rec);
            return -1;
        }
        toy_plant_step(&plant, out.qdd_c, p.Ts);
    }
    f = fopen(path, "wb");
    if (f == NULL) {
        perror(path);
        free(rec);
        return -1;
    }
    hdr[0] = (uint32_t)sizeof(hpfc_input);
    hdr[1] = (uint32_t)steps;
    if (fwrite(FILE_MAGIC, 1, 8, f) != 8 || fwrite(hdr, sizeof hdr, 1, f) != 1 ||
        fwrite(rec, sizeof *rec, (size_t)steps, f) != (size_t)steps) {
        perror(path);
        fclose(f);
        free(rec);
        return -1;
    }
    free(rec);
    return fclose(f) == 0 ? 0 : -1;
}

int timing_load(const char *path, hpfc_input **in, int *count)
{
    char magic[8];
    uint32_t hdr[2];
    FILE *f = fopen(path, "rb");
    *in = NULL;
    *count = 0;
    if (f == NULL) {
        perror(path);
        return -1;
    }
    if (fread(magic, 1, 8, f) != 8 || memcmp(magic, FILE_MAGIC, 8) != 0 ||
        fread(hdr, sizeof hdr, 1, f) != 1 || hdr[0] != (uint32_t)sizeof(hpfc_input) ||
        hdr[1] < 1 || hdr[1] > 10000000u) {
        /* raw structs: a file from another build or ABI is refused, not misread */
        fprintf(stderr, "%s: not a state file of this build (re-record it)\n", path);
        fclose(f);
        return -1;
    }
    *in = (hpfc_input *)malloc((size_t)hdr[1] * sizeof **in);
    if (*in == NULL || fread(*in, sizeof **in, hdr[1], f) != hdr[1]) {
        fprintf(stderr, "%s: truncated\n", path);
        free(*in);
        *in = NULL;
        fclose(f);
        return -1;
    }
    *count = (int)hdr[1];
    fclose(f);
    return 0;
}

/* ------------------------------------------------------------------ helpers */

/* s_min / s_max of the level-1 equality rows K_eq Jn[2..4] at q. */
static double l1_ratio(const hpfc_chain *ch, const hpfc_params *p, const double *q)
{
    static const int jr[3] = {2, 3, 4};
    hpfc_kin k;
    hpfc_mat A;
    hpfc_svd d;
    int i, j;
    if (hpfc_kin_eval(ch, q, &k) != HPFC_OK) return -1.0;
    A.rows = 3;
    A.cols = ch->n;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < ch->n; ++j) A.a[i][j] = p->K_eq[i] * k.Jn[jr[i]][j];
    if (hpfc_svd_compute(&A, &d) != HPFC_OK || d.s[0] <= 0.0) return 0.0;
    return d.s[2] / d.s[0];
}

/* s_min / s_max of level 1 and level 2 stacked (Jn[2..4]; J[0], J[1], J[5]): zero when
 * the default level-2 task is singular in level 1's null space. */
static double l12_ratio(const hpfc_chain *ch, const double *q)
{
    static const int jr[6] = {2, 3, 4, 0, 1, 5};
    hpfc_kin k;
    hpfc_mat A;
    hpfc_svd d;
    int i, j;
    if (hpfc_kin_eval(ch, q, &k) != HPFC_OK) return -1.0;
    A.rows = 6;
    A.cols = ch->n;
    for (i = 0; i < 6; ++i)
        for (j = 0; j < ch->n; ++j) A.a[i][j] = i < 3 ? k.Jn[jr[i]][j] : k.J[jr[i]][j];
    if (hpfc_svd_compute(&A, &d) != HPFC_OK || d.s[0] <= 0.0) return 0.0;
    return d.s[5] / d.s[0];
}

/* An in-contact input at q: about 15 N pressing, small tilt torques, lateral force
 * fxy in direction ang (tool frame), reference at the TCP moved by up to 5 mm and
 * 0.05 rad. Consecutive synthetic states are unrelated configurations, so the lateral
 * force must change smoothly: a jump would give a large backward difference dFxy and
 * switch the inequality on through its rate term K_in dFxy. */
static void contact_input(uint64_t *rs, const hpfc_chain *ch, const hpfc_params *p,
                          const double *q, double fxy, double ang, hpfc_input *in)
{
    hpfc_pose tcp;
    double wv[3], Rw[3][3];
    int i, a, b, c;
    memset(in, 0, sizeof *in);
    for (i = 0; i < ch->n; ++i) {
        in->q[i] = q[i];
        in->qd[i] = rnd_range(rs, -0.05, 0.05);
    }
    in->wrench[0] = fxy * cos(ang);
    in->wrench[1] = fxy * sin(ang);
    in->wrench[2] = p->Fz_ref + rnd_range(rs, -1.0, 1.0);
    in->wrench[3] = rnd_range(rs, -0.05, 0.05);
    in->wrench[4] = rnd_range(rs, -0.05, 0.05);
    in->wrench[5] = rnd_range(rs, -0.02, 0.02);
    (void)hpfc_kin_fk(ch, q, &tcp);
    in->ref.pose = tcp;
    for (i = 0; i < 3; ++i) {
        in->ref.pose.p[i] += rnd_range(rs, -0.005, 0.005);
        wv[i] = rnd_range(rs, -0.03, 0.03);
    }
    hpfc_rot_exp(wv, Rw);
    for (a = 0; a < 3; ++a)
        for (b = 0; b < 3; ++b) {
            double s = 0.0;
            for (c = 0; c < 3; ++c) s += Rw[a][c] * tcp.R[c][b];
            in->ref.pose.R[a][b] = s;
        }
    /* no derivatives given: the backward differences of lines 4-5 are exercised */
    in->ref.flags = 0;
    in->dt = p->Ts;
}

/* Finds t in (0, tmax] along q0 + t d where the level-1 ratio crosses target (it is
 * below at t = 0, a singular point), by bisection; returns the point just below
 * (below = 1) or just above the crossing in q. 0 on success, -1 if no crossing. */
static int cross_ratio(const hpfc_chain *ch, const hpfc_params *p, const double *q0,
                       const double *d, double tmax, double target, int below, double *q)
{
    double lo = 0.0, hi = tmax;
    int it, i;
    for (i = 0; i < ch->n; ++i) q[i] = q0[i] + hi * d[i];
    if (!(l1_ratio(ch, p, q) > target)) return -1;
    for (it = 0; it < 50; ++it) {
        const double mid = 0.5 * (lo + hi);
        for (i = 0; i < ch->n; ++i) q[i] = q0[i] + mid * d[i];
        if (l1_ratio(ch, p, q) > target) hi = mid;
        else lo = mid;
    }
    for (i = 0; i < ch->n; ++i) q[i] = q0[i] + (below ? lo : hi) * d[i];
    return 0;
}

static void random_dir(uint64_t *rs, int n, double *d)
{
    double s = 0.0;
    int i;
    for (i = 0; i < n; ++i) {
        d[i] = rnd_range(rs, -1.0, 1.0);
        s += d[i] * d[i];
    }
    s = sqrt(s);
    for (i = 0; i < n; ++i) d[i] /= s;
}

static timing_class *new_class(timing_class *cls, int *n, int max, const char *name,
                             const char *what, int count)
{
    timing_class *c;
    if (*n >= max) return NULL;
    c = &cls[*n];
    memset(c, 0, sizeof *c);
    snprintf(c->name, sizeof c->name, "%s", name);
    snprintf(c->what, sizeof c->what, "%s", what);
    hpfc_params_default(&c->p);
    c->expect = HPFC_OK;
    c->count = count;
    c->in = (hpfc_input *)calloc((size_t)count, sizeof *c->in);
    if (c->in == NULL) return NULL;
    ++*n;
    return c;
}

/* Sets the lateral force of in to magnitude m in a direction turning slowly with the
 * step index i (one turn per 500 periods): the recorded force's own direction is noise
 * at the start of the run, and its jumps would feed dFxy (see contact_input). */
static void set_lateral(hpfc_input *in, int i, double m)
{
    const double ang = 2.0 * PI * (double)i / 500.0;
    in->wrench[0] = m * cos(ang);
    in->wrench[1] = m * sin(ang);
}

/* Direction of the synthetic lateral force at step i: smooth, as set_lateral. */
static double lat_angle(int i)
{
    return 2.0 * PI * (double)i / 500.0;
}

/* ------------------------------------------------------------------ the classes */

/* Every class draws from its own stream, seeded from its name, so building one class
 * alone (the callgrind runs) gives the same states as building all of them. */
static uint64_t seed_of(const char *name)
{
    uint64_t h = 1469598103934665603ULL; /* FNV-1a */
    for (; *name; ++name) h = (h ^ (uint64_t)(unsigned char)*name) * 1099511628211ULL;
    return h;
}

/* States near home with the limits of the joints in mask moved to 0.05 rad past their
 * soft zones (the others the arm's own): some are beyond what level 1 can hold with
 * those joints held (rank loss, HPFC_E_LIMIT), and they are timed as they come. */
static void in_limit_zones(timing_class *c, uint64_t rs, const hpfc_chain *sawyer,
                           const hpfc_params *p, unsigned mask)
{
    int i, j;
    c->expect = TIMING_EXPECT_MIXED;
    c->tight = 1;
    for (j = 0; j < sawyer->n; ++j) {
        c->lower[j] = sawyer->joint[j].lower;
        c->upper[j] = sawyer->joint[j].upper;
        if (mask & (1u << j)) {
            c->lower[j] = p->q0[j] - p->jl_margin - 0.05;
            c->upper[j] = p->q0[j] + p->jl_margin + 0.05;
        }
    }
    for (i = 0; i < c->count; ++i) {
        double q[HPFC_MAX_DOF];
        for (j = 0; j < sawyer->n; ++j) q[j] = p->q0[j] + rnd_range(&rs, -0.09, 0.09);
        contact_input(&rs, sawyer, p, q, 3.0, lat_angle(i), &c->in[i]);
    }
}

#define WANT(nm) (only == NULL || strcmp(only, (nm)) == 0)

int timing_classes(const hpfc_input *run, int nrun, timing_class *cls, int max, const char *only)
{
    static const double zero[HPFC_MAX_DOF];
    hpfc_chain sawyer, panda;
    hpfc_params p;
    timing_class *c;
    uint64_t rs;
    int n = 0, e, m, i, j, tries;
    char name[32], what[112];

    if (run == NULL || nrun < 1) return -1;
    if (hpfc_robot_sawyer(&sawyer) != HPFC_OK || hpfc_robot_panda(&panda) != HPFC_OK) return -1;
    hpfc_params_default(&p);

    if (WANT("run")) {
        c = new_class(cls, &n, max, "run",
                      "recorded E1 toy run, Sawyer in contact, noise, tanh/tanhp (typical)",
                      nrun);
        if (c == NULL) goto fail;
        memcpy(c->in, run, (size_t)nrun * sizeof *run);
        c->typical = 1;
    }

    for (e = 0; e < HPFC_EQ_MODE_COUNT; ++e)
        for (m = 0; m < HPFC_IN_MODE_COUNT; ++m) {
            snprintf(name, sizeof name, "%s/%s", hpfc_eq_mode_name((hpfc_eq_mode)e),
                     hpfc_in_mode_name((hpfc_in_mode)m));
            if (!WANT(name)) continue;
            snprintf(what, sizeof what, "recorded run replayed with the %s commutation", name);
            c = new_class(cls, &n, max, name, what, nrun);
            if (c == NULL) goto fail;
            memcpy(c->in, run, (size_t)nrun * sizeof *run);
            c->p.eq_mode = (hpfc_eq_mode)e;
            c->p.in_mode = (hpfc_in_mode)m;
        }

    /* The tracking profile hpfc-tune proposes for this loop (docs/tracking.md): the
     * recorded run with stiffer level-2 gains and the bias acceleration formed. */
    if (WANT("profile")) {
        c = new_class(cls, &n, max, "profile",
                      "recorded run with K_Tv 10, K_Tp 25, bias_accel 1 (docs/tracking.md)", nrun);
        if (c == NULL) goto fail;
        memcpy(c->in, run, (size_t)nrun * sizeof *run);
        c->p.K_Tv = 10.0;
        c->p.K_Tp = 25.0;
        c->p.bias_accel = 1.0;
    }

    /* Every constraint active: the inequality row present (|Fxy| about 26 N > Fxy_max),
     * level 2 tracking all six components (rank-deficient in level 1's null space),
     * both error saturations acting (reference 5.4 cm and 0.52 rad away). */
    if (WANT("all_active")) {
        static const double wv[3] = {0.3, -0.3, 0.3};
        double Rw[3][3];
        rs = seed_of("all_active");
        c = new_class(cls, &n, max, "all_active",
                      "inequality row on, track_mask 0x3f (level 2 rank-deficient), errors "
                      "saturated", nrun);
        if (c == NULL) goto fail;
        c->p.track_mask = 0x3fu;
        hpfc_rot_exp(wv, Rw);
        for (i = 0; i < nrun; ++i) {
            int a, b, k;
            hpfc_input *in = &c->in[i];
            *in = run[i];
            set_lateral(in, i, 26.0 + 0.5 * sin(0.05 * i));
            in->ref.pose.p[0] += 0.04;
            in->ref.pose.p[1] -= 0.03;
            in->ref.pose.p[2] += 0.02;
            for (a = 0; a < 3; ++a)
                for (b = 0; b < 3; ++b) {
                    double s = 0.0;
                    for (k = 0; k < 3; ++k) s += Rw[a][k] * run[i].ref.pose.R[k][b];
                    in->ref.pose.R[a][b] = s;
                }
        }
    }

    /* The inequality switching every period: |Fxy| alternating 22 N / 18 N around
     * Fxy_max = 20 N; the rate term K_in dFxy (+-30 N) makes phi_in change sign. */
    if (WANT("switching")) {
        c = new_class(cls, &n, max, "switching",
                      "lateral force alternating 22/18 N: the inequality row on, off, on, ...",
                      nrun);
        if (c == NULL) goto fail;
        for (i = 0; i < nrun; ++i) {
            c->in[i] = run[i];
            set_lateral(&c->in[i], i, (i & 1) ? 18.0 : 22.0);
        }
    }

    /* Singular at level 1: Sawyer stretched (q = 0: s3/s1 of A_1 is 2.5e-6), moved
     * along random directions to s3/s1 = 0.004, below the 0.01 cut-off. */
    if (WANT("sing_l1")) {
        rs = seed_of("sing_l1");
        c = new_class(cls, &n, max, "sing_l1",
                      "Sawyer near q = 0 (stretched), s3/s1(A_1) = 0.004 < rtol: rank loss",
                      SYNTH_COUNT);
        if (c == NULL) goto fail;
        c->expect = HPFC_E_RANK_LOSS;
        for (i = 0, tries = 0; i < SYNTH_COUNT && tries < 100 * SYNTH_COUNT; ++tries) {
            double q[HPFC_MAX_DOF], d[HPFC_MAX_DOF];
            random_dir(&rs, 7, d);
            if (cross_ratio(&sawyer, &p, zero, d, 0.5, 0.004, 1, q) != 0) continue;
            contact_input(&rs, &sawyer, &p, q, 3.0, lat_angle(i), &c->in[i]);
            ++i;
        }
        if (i < SYNTH_COUNT) goto fail;
    }

    /* Singular at level 1 by geometry: Panda at q = 0 has no joint that turns the tool
     * about tool x (the Ta row of A_1 is zero); turning joints 1 and 7, which keep that,
     * and joint 2 by at most 2 mrad (s3/s1 <= 0.0017). */
    if (WANT("sing_panda")) {
        rs = seed_of("sing_panda");
        c = new_class(cls, &n, max, "sing_panda",
                      "Panda at q = 0 (+ joints 1, 7 turned): zero Ta row, rank loss",
                      SYNTH_COUNT);
        if (c == NULL) goto fail;
        c->panda = 1;
        c->expect = HPFC_E_RANK_LOSS;
        /* level 1 stops every step, so the home is never used: any inside the Panda's
         * soft limits (hpfc_init checks it) */
        for (j = 0; j < panda.n; ++j)
            c->p.q0[j] = 0.5 * (panda.joint[j].lower + panda.joint[j].upper);
        for (i = 0; i < SYNTH_COUNT; ++i) {
            double q[HPFC_MAX_DOF] = {0};
            q[0] = rnd_range(&rs, -1.0, 1.0);
            q[1] = rnd_range(&rs, -0.002, 0.002);
            q[6] = rnd_range(&rs, -1.0, 1.0);
            contact_input(&rs, &panda, &c->p, q, 3.0, lat_angle(i), &c->in[i]);
        }
    }

    /* Near-singular: the same directions, stopped just past the cut-off, so the rank is
     * kept with s3/s1 in (0.0105, 0.012): the smallest singular value inverted is the
     * smallest the rule allows (largest gain). */
    if (WANT("near_sing")) {
        rs = seed_of("near_sing");
        c = new_class(cls, &n, max, "near_sing",
                      "Sawyer near q = 0, s3/s1(A_1) just above 0.01: rank kept, smallest s "
                      "inverted", SYNTH_COUNT);
        if (c == NULL) goto fail;
        for (i = 0, tries = 0; i < SYNTH_COUNT && tries < 100 * SYNTH_COUNT; ++tries) {
            double q[HPFC_MAX_DOF], d[HPFC_MAX_DOF], r;
            random_dir(&rs, 7, d);
            if (cross_ratio(&sawyer, &p, zero, d, 0.5, 0.0105, 0, q) != 0) continue;
            r = l1_ratio(&sawyer, &p, q);
            if (!(r > 0.0105 && r < 0.012)) continue;
            contact_input(&rs, &sawyer, &p, q, 3.0, lat_angle(i), &c->in[i]);
            ++i;
        }
        if (i < SYNTH_COUNT) goto fail;
    }

    /* Singular at level 2: arm stretched (joints 3, 4, 5 at zero; the shoulder, base and
     * flange joints turned, which keeps it stretched), wrist bent so that level 1 keeps
     * full rank while level 1 and the default level-2 rows together lose rank. */
    if (WANT("sing_l2")) {
        rs = seed_of("sing_l2");
        c = new_class(cls, &n, max, "sing_l2",
                      "Sawyer stretched, wrist bent: level 1 full rank, level 2 singular",
                      SYNTH_COUNT);
        if (c == NULL) goto fail;
        for (i = 0, tries = 0; i < SYNTH_COUNT && tries < 100 * SYNTH_COUNT; ++tries) {
            double q[HPFC_MAX_DOF] = {0};
            q[0] = rnd_range(&rs, -1.0, 1.0);
            q[1] = rnd_range(&rs, -0.8, 0.8);
            q[5] = rnd_range(&rs, 0.4, 1.2);
            q[6] = rnd_range(&rs, -1.0, 1.0);
            if (!(l1_ratio(&sawyer, &p, q) > 0.05) || !(l12_ratio(&sawyer, q) < 1e-6)) continue;
            contact_input(&rs, &sawyer, &p, q, 3.0, lat_angle(i), &c->in[i]);
            ++i;
        }
        if (i < SYNTH_COUNT) goto fail;
    }

    /* Anywhere in the workspace: random joints in 80 % of their ranges, lateral force
     * up to 40 N in any direction, jumping from step to step (the inequality is on most
     * of the time); some steps lose rank. */
    if (WANT("random")) {
        rs = seed_of("random");
        c = new_class(cls, &n, max, "random",
                      "random joints and wrench over the workspace (rank loss and limit stops possible)",
                      4 * SYNTH_COUNT);
        if (c == NULL) goto fail;
        c->expect = TIMING_EXPECT_MIXED;
        for (i = 0; i < c->count; ++i) {
            double q[HPFC_MAX_DOF];
            for (j = 0; j < sawyer.n; ++j) {
                const hpfc_joint *jt = &sawyer.joint[j];
                const double mid = 0.5 * (jt->lower + jt->upper);
                const double half = 0.4 * (jt->upper - jt->lower);
                q[j] = mid + rnd_range(&rs, -half, half);
            }
            contact_input(&rs, &sawyer, &p, q, rnd_range(&rs, 0.0, 40.0),
                          rnd_range(&rs, 0.0, 2.0 * PI), &c->in[i]);
            for (j = 0; j < sawyer.n; ++j) c->in[i].qd[j] = rnd_range(&rs, -0.5, 0.5);
        }
    }

    /* Joints that the others cannot replace on their limits (docs/joint-limits.md): the
     * elbow (joint 4) and the wrist (joint 6) with limits 0.05 rad past their soft zones
     * around home, states up to 0.09 rad from home moving at up to 0.05 rad/s, so that
     * most steps have one or both in their zones, at rest (rows judged for release:
     * two solves) or braking (rows kept). */
    if (WANT("jl_zone")) {
        c = new_class(cls, &n, max, "jl_zone",
                      "Sawyer near home, joints 4 and 6 in their limit zones: rows held and "
                      "released", SYNTH_COUNT);
        if (c == NULL) goto fail;
        in_limit_zones(c, seed_of("jl_zone"), &sawyer, &p, (1u << 3) | (1u << 5));
    }

    /* Every joint in its limit zone: up to four joint-limit rows, level 1 square (7 x 7),
     * rows judged, held and released together: the costliest level 1 there is. */
    if (WANT("jl_all")) {
        c = new_class(cls, &n, max, "jl_all",
                      "Sawyer near home, every joint in its limit zone: level 1 up to square",
                      SYNTH_COUNT);
        if (c == NULL) goto fail;
        in_limit_zones(c, seed_of("jl_all"), &sawyer, &p, 0x7fu);
    }

    /* Non-finite input: NaN in one joint position or one wrench component. */
    if (WANT("nonfinite")) {
        c = new_class(cls, &n, max, "nonfinite",
                      "recorded run with a NaN in q or in the wrench: refused", nrun);
        if (c == NULL) goto fail;
        c->expect = HPFC_E_NONFINITE;
        for (i = 0; i < nrun; ++i) {
            c->in[i] = run[i];
            if (i & 1) c->in[i].wrench[i % 6] = (double)NAN;
            else c->in[i].q[i % 7] = (double)NAN;
        }
    }
    return n;

fail:
    fprintf(stderr, "timing states: building class %d failed\n", n);
    timing_classes_free(cls, n);
    return -1;
}

void timing_classes_free(timing_class *cls, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        free(cls[i].in);
        cls[i].in = NULL;
    }
}

int timing_find(const timing_class *cls, int n, const char *name)
{
    int i;
    for (i = 0; i < n; ++i)
        if (strcmp(cls[i].name, name) == 0) return i;
    return -1;
}

hpfc_status timing_chain(const timing_class *c, hpfc_chain *ch)
{
    int j;
    const hpfc_status st = c->panda ? hpfc_robot_panda(ch) : hpfc_robot_sawyer(ch);
    if (st != HPFC_OK || !c->tight) return st;
    for (j = 0; j < ch->n; ++j) {
        ch->joint[j].lower = c->lower[j];
        ch->joint[j].upper = c->upper[j];
    }
    return hpfc_chain_init(ch);
}

hpfc_status timing_ctrl_init(const timing_class *c, hpfc_ctrl *ctrl)
{
    hpfc_chain ch;
    const hpfc_status st = timing_chain(c, &ch);
    if (st != HPFC_OK) return st;
    return hpfc_init(ctrl, &ch, &c->p, NULL);
}
