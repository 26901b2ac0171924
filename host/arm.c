/* The arm of a program (arm.h): a built-in model or a URDF chain, its link inertials
 * (published, read, or a stated stand-in), the paper's tool, a home posture. */
#include "arm.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "err_msg.h"
#include "hpfc/robots.h"
#include "hpfc/svd.h"
#include "prng.h"

static void note(sim_arm *a, const char *fmt, ...)
{
    va_list ap;
    if (a->nnotes >= SIM_ARM_NOTES) return;
    va_start(ap, fmt);
    (void)vsnprintf(a->note[a->nnotes++], HPFC_URDF_NOTE_LEN, fmt, ap);
    va_end(ap);
}

/* The Sawyer's inertials (sawyer_base.urdf.xacro, docs/robots.md): mass, COM in the link
 * frame, Ixx Iyy Izz Ixy Ixz Iyz about the COM in the link frame. */
static const sim_link_inertial sawyer_links[7] = {
    {5.3213, {0.024366, 0.010969, 0.14363}, {0.053314, 0.057902, 0.023659, 0.0047093, 0.011734, 0.0080179},
     /* the head hangs on l0 (head_pan origin 0 0 0.2965, pan angle 0), its COM there; its
      * inertia tensor is not published in the form the plant needs: a solid sphere of
      * 50 mm radius stands in (ODE rejects the singular inertia of a point mass) */
     1.5795, 0.05, {0.0053207, -2.6549e-5, 0.2965 + 0.1021}},
    {4.505, {-0.0030849, -0.026811, 0.092521}, {0.022398, 0.014613, 0.017295, -2.3986e-4, -2.9362e-4, -0.0060875}, 0, 0, {0, 0, 0}},
    {1.745, {-1.6044e-4, -0.014967, 0.13582}, {0.025506, 0.0253, 0.0034179, 4.4101e-6, 1.4955e-5, -0.0033204}, 0, 0, {0, 0, 0}},
    {2.5097, {-0.0048135, -0.0281, -0.084154}, {0.01016, 0.0065685, 0.0069078, -9.7452e-6, 2.6624e-4, 0.0030316}, 0, 0, {0, 0, 0}},
    {1.1136, {-0.0018844, 0.0069001, 0.1341}, {0.013557, 0.013555, 0.0013658, 1.8109e-5, 1.3523e-4, 0.0010561}, 0, 0, {0, 0, 0}},
    {1.5625, {0.0061133, -0.023697, 0.076416}, {0.0047328, 0.0029676, 0.0031762, 1.1526e-4, 4.6269e-5, -0.0011557}, 0, 0, {0, 0, 0}},
    {0.3292, {-8.0726e-6, 0.0085838, -0.0049566}, {3.1105e-4, 2.1549e-4, 3.5976e-4, 1.4771e-6, -3.7074e-7, -8.4533e-6}, 0, 0, {0, 0, 0}},
};

/* The stand-in of a link without usable mass properties: a solid cylinder of radius
 * 40 mm and 4 kg per metre (at least 0.5 kg) from the link's origin to the next joint's
 * origin (the flange for the last link): about an aluminium tube of an arm's size. */
#define SA_ROD_R 0.04
#define SA_ROD_KG_PER_M 4.0
#define SA_ROD_MIN_KG 0.5

static void stand_in(const hpfc_chain *c, int i, sim_link_inertial *L)
{
    const double *d = i + 1 < c->n ? c->joint[i + 1].xyz : c->flange.p;
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    double u[3] = {0.0, 0.0, 1.0}, m, ia, ip;
    int k;
    if (len > 1e-9)
        for (k = 0; k < 3; ++k) u[k] = d[k] / len;
    m = fmax(SA_ROD_MIN_KG, SA_ROD_KG_PER_M * len);
    ia = 0.5 * m * SA_ROD_R * SA_ROD_R;
    ip = m * (3.0 * SA_ROD_R * SA_ROD_R + len * len) / 12.0;
    memset(L, 0, sizeof *L);
    L->m = m;
    for (k = 0; k < 3; ++k) L->c[k] = 0.5 * d[k];
    /* I = ip (E - u u') + ia u u' */
    L->I[0] = ip + (ia - ip) * u[0] * u[0];
    L->I[1] = ip + (ia - ip) * u[1] * u[1];
    L->I[2] = ip + (ia - ip) * u[2] * u[2];
    L->I[3] = (ia - ip) * u[0] * u[1];
    L->I[4] = (ia - ip) * u[0] * u[2];
    L->I[5] = (ia - ip) * u[1] * u[2];
}

/* A rigid body's inertia about its COM: positive definite, and its principal moments
 * obey the triangle inequality, i.e. tr(I)/2 E - I is positive semidefinite (a body's
 * moments are sums of squared distances); tested by principal minors, no eigenvalues. */
static int inertia_ok(const double I[6])
{
    const double a = I[0], b = I[1], c = I[2], xy = I[3], xz = I[4], yz = I[5];
    const double h = 0.5 * (a + b + c), p = h - a, q = h - b, r = h - c;
    const double det = a * (b * c - yz * yz) - xy * (xy * c - yz * xz) + xz * (xy * yz - b * xz);
    const double tol = 1e-12 * (a + b + c);
    if (!(a > 0.0 && a * b - xy * xy > 0.0 && det > 0.0)) return 0;
    /* tr/2 E - I = [p -xy -xz; -xy q -yz; -xz -yz r] >= 0: every principal minor */
    return p >= -tol && q >= -tol && r >= -tol && p * q - xy * xy >= -tol * tol &&
           p * r - xz * xz >= -tol * tol && q * r - yz * yz >= -tol * tol &&
           p * (q * r - yz * yz) - xy * (xy * r + yz * xz) - xz * (xy * yz + q * xz) >= -tol * tol * tol;
}

/* A URDF inertial (COM frame rotated by rpy) in the link frame: I_link = R I R'. */
static int from_urdf(const hpfc_urdf_inertial *u, sim_link_inertial *L)
{
    hpfc_pose P;
    const double zero[3] = {0.0, 0.0, 0.0};
    double Ic[3][3], T[3][3], Il[3][3];
    int i, j, k;
    if (hpfc_pose_from_xyz_rpy(zero, u->rpy, &P) != HPFC_OK) return -1;
    Ic[0][0] = u->ixx; Ic[1][1] = u->iyy; Ic[2][2] = u->izz;
    Ic[0][1] = Ic[1][0] = u->ixy;
    Ic[0][2] = Ic[2][0] = u->ixz;
    Ic[1][2] = Ic[2][1] = u->iyz;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j) {
            T[i][j] = 0.0;
            for (k = 0; k < 3; ++k) T[i][j] += P.R[i][k] * Ic[k][j];
        }
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j) {
            Il[i][j] = 0.0;
            for (k = 0; k < 3; ++k) Il[i][j] += T[i][k] * P.R[j][k];
        }
    memset(L, 0, sizeof *L);
    L->m = u->mass;
    for (i = 0; i < 3; ++i) L->c[i] = u->xyz[i];
    L->I[0] = Il[0][0]; L->I[1] = Il[1][1]; L->I[2] = Il[2][2];
    L->I[3] = Il[0][1]; L->I[4] = Il[0][2]; L->I[5] = Il[1][2];
    return 0;
}

/* The paper's tool on the flange: the F/T sensor and the tool of the built-in Sawyer
 * (robots.c, the one home of those numbers), on any arm. */
static int put_tool(hpfc_chain *c)
{
    hpfc_chain s;
    const double zero[3] = {0.0, 0.0, 0.0};
    if (hpfc_robot_sawyer(&s) != HPFC_OK) return -1;
    return hpfc_chain_set_tool(c, s.sensor.p, zero, s.tcp.p, zero) == HPFC_OK ? 0 : -1;
}

int sim_arm_builtin(sim_arm *a, const char *name, char *err, size_t errlen)
{
    int i;
    memset(a, 0, sizeof *a);
    if (strlen(name) >= sizeof a->name || hpfc_robot_by_name(name, &a->chain) != HPFC_OK ||
        hpfc_robot_home_by_name(name, a->home) != HPFC_OK) {
        host_msg(err, errlen, "'%s' is no built-in arm (sawyer, panda, iiwa14) nor a .urdf file",
                 name);
        return -1;
    }
    (void)snprintf(a->name, sizeof a->name, "%s", name);
    if (put_tool(&a->chain)) {
        host_msg(err, errlen, "%s: the tool does not fit the chain", name);
        return -1;
    }
    if (!strcmp(name, "sawyer")) {
        for (i = 0; i < 7; ++i) a->link[i] = sawyer_links[i];
    } else {
        for (i = 0; i < a->chain.n; ++i) stand_in(&a->chain, i, &a->link[i]);
        note(a, "%s: link inertials are stand-ins (a 40 mm rod of 4 kg/m per link, docs/robots.md); "
             "give its URDF with inertials for the rigid-body plant", name);
    }
    return 0;
}

int sim_arm_urdf(sim_arm *a, const char *path, const char *base, const char *tip, char *err,
                 size_t errlen)
{
    static hpfc_urdf_arm u; /* 30 kB: not on the stack */
    char e[400];
    int i, k;
    memset(a, 0, sizeof *a);
    if (hpfc_urdf_load(path, base, tip, &u, err, errlen)) return -1;
    (void)snprintf(a->name, sizeof a->name, "%.63s", u.robot_name[0] ? u.robot_name : "urdf");
    if (strlen(path) >= sizeof a->urdf) {
        host_msg(err, errlen, "%s: path longer than %d bytes", path, (int)sizeof a->urdf - 1);
        return -1;
    }
    (void)snprintf(a->urdf, sizeof a->urdf, "%s", path);
    a->chain = u.chain;
    for (k = 0; k < u.nnotes; ++k) note(a, "%s", u.note[k]);
    if (put_tool(&a->chain)) {
        host_msg(err, errlen, "%s: the tool does not fit the chain", path);
        return -1;
    }
    for (i = 0; i < a->chain.n; ++i) {
        sim_link_inertial L;
        if (from_urdf(&u.inertial[i], &L) == 0 && L.m > 1e-6 && inertia_ok(L.I)) {
            a->link[i] = L;
            continue;
        }
        stand_in(&a->chain, i, &a->link[i]);
        note(a, "link %s: %s; a stand-in (a 40 mm rod of %.2f kg to the next joint)", u.link_name[i],
             u.inertial[i].mass > 1e-6 ? "its inertia is no rigid body's" : "no mass", a->link[i].m);
    }
    if (sim_arm_find_home(&a->chain, a->home, e, sizeof e)) {
        host_msg(err, errlen, "%s: %s; give robot.home", path, e);
        return -1;
    }
    {
        char q[200];
        size_t len = 0;
        for (i = 0; i < a->chain.n && len < sizeof q; ++i)
            len += (size_t)snprintf(q + len, sizeof q - len, "%s%.3f", i ? " " : "", a->home[i]);
        note(a, "home (no robot.home given): found in front of the arm, the tool straight down: %s", q);
    }
    return 0;
}

/* ---- the home posture ---- */

#define SA_ITER 300         /* iterations per start */
#define SA_STARTS 24        /* starts: mid-range, then deterministic spreads */
#define SA_MARGIN 0.35      /* rad inside every limit: room for the path and the joint-limit zone */
#define SA_LAMBDA 0.05      /* damping of the least squares */

/* The task error at q: position (m) and the tool axis against straight down (the
 * rotation about the tool axis is free: its component is dropped). */
static int task_error(const hpfc_chain *c, const double *q, const double target[3], hpfc_kin *k,
                      double e[6])
{
    double z[3];
    int i;
    if (hpfc_kin_eval(c, q, k) != HPFC_OK) return -1;
    for (i = 0; i < 3; ++i) {
        e[i] = target[i] - k->tcp.p[i];
        z[i] = k->tcp.R[i][2];
    }
    /* z x (0, 0, -1): the rotation that turns the tool axis down */
    e[3] = -z[1];
    e[4] = z[0];
    e[5] = 0.0;
    return 0;
}

/* Smallest singular value of the task Jacobian (position rows, the two tilt rows). */
static double task_smin(const hpfc_kin *k, int n)
{
    static hpfc_mat A;
    static hpfc_svd d;
    int i, j;
    (void)hpfc_mat_zero(&A, 5, n);
    for (i = 0; i < 5; ++i)
        for (j = 0; j < n; ++j) A.a[i][j] = k->J[i][j];
    if (hpfc_svd_compute(&A, &d) != HPFC_OK) return 0.0;
    return d.s[n < 5 ? n - 1 : 4];
}

/* Damped least squares from q: 0 when the error is below 1e-9, within the margins. */
static int solve_from(const hpfc_chain *c, double *q, const double target[3])
{
    static hpfc_mat A;
    static hpfc_svd d;
    hpfc_kin k;
    double e[6], dq[HPFC_MAX_DOF];
    int it, i, j, r, n = c->n;
    for (it = 0; it < SA_ITER; ++it) {
        double en = 0.0;
        if (task_error(c, q, target, &k, e)) return -1;
        for (i = 0; i < 5; ++i) en += e[i] * e[i];
        if (en < 1e-18) return 0;
        (void)hpfc_mat_zero(&A, 5, n);
        for (i = 0; i < 5; ++i)
            for (j = 0; j < n; ++j) A.a[i][j] = k.J[i][j];
        if (hpfc_svd_compute(&A, &d) != HPFC_OK) return -1;
        for (j = 0; j < n; ++j) dq[j] = 0.0;
        for (r = 0; r < d.k; ++r) {
            double ue = 0.0, f = d.s[r] / (d.s[r] * d.s[r] + SA_LAMBDA * SA_LAMBDA);
            for (i = 0; i < 5; ++i) ue += d.U.a[i][r] * e[i];
            for (j = 0; j < n; ++j) dq[j] += d.V.a[j][r] * f * ue;
        }
        for (j = 0; j < n; ++j) {
            const hpfc_joint *J = &c->joint[j];
            double step = fmax(-0.2, fmin(0.2, dq[j]));
            q[j] = fmax(J->lower + SA_MARGIN, fmin(J->upper - SA_MARGIN, q[j] + step));
        }
    }
    return -1;
}

/* The best posture over the starts for one target: the task's smallest singular value,
 * weighted by the margin to the limits; -1 when no start reaches it. */
static double best_for(const hpfc_chain *c, const double target[3], double best_q[HPFC_MAX_DOF])
{
    double best = -1.0;
    unsigned long long s = 0x9E3779B97F4A7C15ULL;
    int start, j, n = c->n;
    for (start = 0; start < SA_STARTS; ++start) {
        double qs[HPFC_MAX_DOF], smin, margin = 1e300, e[6];
        hpfc_kin k;
        for (j = 0; j < n; ++j) {
            const double lo = c->joint[j].lower + SA_MARGIN, hi = c->joint[j].upper - SA_MARGIN;
            double u = 0.5;
            if (start > 0) u = 0.25 + 0.5 * hpfc_prng_uniform(&s); /* the same on every host */
            /* spread around the middle of a range, within +-3 rad of 0 for a wide one */
            qs[j] = fmax(fmax(lo, -3.0), fmin(fmin(hi, 3.0), lo + u * (hi - lo)));
        }
        if (solve_from(c, qs, target) || task_error(c, qs, target, &k, e)) continue;
        smin = task_smin(&k, n);
        for (j = 0; j < n; ++j)
            margin = fmin(margin, fmin(qs[j] - c->joint[j].lower, c->joint[j].upper - qs[j]));
        /* far from singular and far from the limits */
        if (smin * fmin(margin, 1.0) > best) {
            best = smin * fmin(margin, 1.0);
            for (j = 0; j < n; ++j) best_q[j] = qs[j];
        }
    }
    return best;
}

int sim_arm_find_home(const hpfc_chain *c, double q[HPFC_MAX_DOF], char *err, size_t errlen)
{
    /* where the tool goes, in fractions of R: below the shoulder first (a table in front
     * of the arm), then higher, then a little farther out */
    static const double dz[] = {-0.25, -0.15, -0.05, 0.05, 0.15, 0.25};
    static const double dx[] = {0.45, 0.55};
    hpfc_kin k0;
    double zero[HPFC_MAX_DOF] = {0}, sh[3], R, best_q[HPFC_MAX_DOF];
    int i, j, a, b, n = c->n;
    if (n < 6) {
        host_msg(err, errlen, "a home is found for arms of 6 or 7 joints, this one has %d", n);
        return -1;
    }
    for (i = 0; i < n; ++i)
        if (!(c->joint[i].upper - c->joint[i].lower > 2.0 * SA_MARGIN)) {
            host_msg(err, errlen, "joint %d: its range is too narrow for a home", i + 1);
            return -1;
        }
    if (hpfc_kin_eval(c, zero, &k0) != HPFC_OK) {
        host_msg(err, errlen, "no kinematics at q = 0");
        return -1;
    }
    for (i = 0; i < 3; ++i) sh[i] = k0.frame[1].p[i];
    R = sqrt((k0.tcp.p[0] - sh[0]) * (k0.tcp.p[0] - sh[0]) + (k0.tcp.p[1] - sh[1]) * (k0.tcp.p[1] - sh[1]) +
             (k0.tcp.p[2] - sh[2]) * (k0.tcp.p[2] - sh[2]));
    for (b = 0; b < 2; ++b)
        for (a = 0; a < 6; ++a) {
            double target[3];
            /* in front of the shoulder along the base's own x axis (c->base) */
            for (i = 0; i < 3; ++i) target[i] = sh[i] + dx[b] * R * c->base.R[i][0] + dz[a] * R * c->base.R[i][2];
            if (best_for(c, target, best_q) < 1e-3) continue;
            for (j = 0; j < HPFC_MAX_DOF; ++j) q[j] = j < n ? best_q[j] : 0.0;
            return 0;
        }
    host_msg(err, errlen, "no posture puts the tool straight down %.2f to %.2f m in front of the shoulder",
             dx[0] * R, dx[1] * R);
    return -1;
}
