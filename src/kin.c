/* Serial-arm kinematics (include/hpfc/kin.h): chain validation, forward kinematics
 * base -> joints -> flange -> sensor -> TCP, and the geometric Jacobian of the TCP in
 * the base frame (J) and in the TCP frame (Jn). One pass over the joints, one sin/cos
 * per joint, 3x4 transforms only. */
#include "hpfc/kin.h"

#include <math.h>
#include <stddef.h>

/* Tolerance on R'R = I and det R = 1 for the fixed rotations of a chain. */
#define HPFC_KIN_ORTHO_TOL 1e-9

static int finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

/* 1 when T is finite and T.R is a proper rotation to HPFC_KIN_ORTHO_TOL. */
static int pose_is_proper(const hpfc_pose *T)
{
    const double (*R)[3] = T->R;
    double det;
    int i, j;
    if (!hpfc_pose_is_finite(T)) {
        return 0;
    }
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            const double d = R[0][i] * R[0][j] + R[1][i] * R[1][j] + R[2][i] * R[2][j]
                             - ((i == j) ? 1.0 : 0.0);
            if (!(fabs(d) <= HPFC_KIN_ORTHO_TOL)) {
                return 0;
            }
        }
    }
    det = R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1])
          - R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0])
          + R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0]);
    return fabs(det - 1.0) <= HPFC_KIN_ORTHO_TOL;
}

static int joint_is_valid(const hpfc_joint *j)
{
    double n2;
    if (!finite3(j->xyz) || !finite3(j->rpy) || !finite3(j->axis)) {
        return 0;
    }
    n2 = j->axis[0] * j->axis[0] + j->axis[1] * j->axis[1] + j->axis[2] * j->axis[2];
    if (!(n2 > 1e-24) || !isfinite(n2)) {
        return 0;
    }
    /* Written so that NaN fails every test. */
    if (!(isfinite(j->lower) && isfinite(j->upper) && j->lower < j->upper)) {
        return 0;
    }
    if (!(isfinite(j->vel_max) && j->vel_max > 0.0)) {
        return 0;
    }
    if (!(isfinite(j->acc_max) && j->acc_max >= 0.0)) {
        return 0;
    }
    if (!(isfinite(j->effort_max) && j->effort_max > 0.0)) {
        return 0;
    }
    return 1;
}

hpfc_status hpfc_chain_init(hpfc_chain *c)
{
    int i;
    hpfc_pose t;
    if (c == NULL) {
        return HPFC_E_NULL;
    }
    c->ready = 0;
    if (c->n < 1 || c->n > HPFC_MAX_DOF) {
        return HPFC_E_CHAIN;
    }
    /* Validate everything before writing anything derived. */
    for (i = 0; i < c->n; ++i) {
        if (!joint_is_valid(&c->joint[i])) {
            return HPFC_E_CHAIN;
        }
    }
    if (!pose_is_proper(&c->base) || !pose_is_proper(&c->flange)
        || !pose_is_proper(&c->sensor) || !pose_is_proper(&c->tcp)) {
        return HPFC_E_CHAIN;
    }
    for (i = 0; i < c->n; ++i) {
        hpfc_joint *j = &c->joint[i];
        const double inv = 1.0 / sqrt(j->axis[0] * j->axis[0] + j->axis[1] * j->axis[1]
                                      + j->axis[2] * j->axis[2]);
        j->axis[0] *= inv;
        j->axis[1] *= inv;
        j->axis[2] *= inv;
        if (hpfc_pose_from_xyz_rpy(j->xyz, j->rpy, &c->origin[i]) != HPFC_OK) {
            return HPFC_E_CHAIN; /* not reached: finiteness checked above */
        }
    }
    for (; i < HPFC_MAX_DOF; ++i) {
        hpfc_pose_identity(&c->origin[i]);
    }
    hpfc_pose_mul(&c->flange, &c->sensor, &t);
    hpfc_pose_mul(&t, &c->tcp, &c->flange_to_tcp);
    c->ready = 1;
    return HPFC_OK;
}

hpfc_status hpfc_chain_set_tool(hpfc_chain *c, const double sensor_xyz[3],
                                const double sensor_rpy[3], const double tcp_xyz[3],
                                const double tcp_rpy[3])
{
    hpfc_pose s, t;
    if (c == NULL || sensor_xyz == NULL || sensor_rpy == NULL || tcp_xyz == NULL
        || tcp_rpy == NULL) {
        return HPFC_E_NULL;
    }
    /* Build both first: a bad tool leaves the chain untouched. */
    if (hpfc_pose_from_xyz_rpy(sensor_xyz, sensor_rpy, &s) != HPFC_OK
        || hpfc_pose_from_xyz_rpy(tcp_xyz, tcp_rpy, &t) != HPFC_OK) {
        return HPFC_E_CHAIN;
    }
    c->sensor = s;
    c->tcp = t;
    return hpfc_chain_init(c);
}

/* T = P * origin * Rot(axis, q): one joint step, P the parent joint's frame (or the
 * base). sin/cos once; for the common local-z axis the rotation costs 12 multiplies.
 * The three poses are distinct objects (restrict), so everything stays in registers. */
static void joint_step(const hpfc_pose *restrict P, const hpfc_pose *restrict O,
                       const double axis[3], double q, hpfc_pose *restrict T)
{
    double A[3][3];
    const double cq = cos(q), sq = sin(q);
    int r;
    for (r = 0; r < 3; ++r) {
        const double f0 = P->R[r][0], f1 = P->R[r][1], f2 = P->R[r][2];
        A[r][0] = f0 * O->R[0][0] + f1 * O->R[1][0] + f2 * O->R[2][0];
        A[r][1] = f0 * O->R[0][1] + f1 * O->R[1][1] + f2 * O->R[2][1];
        A[r][2] = f0 * O->R[0][2] + f1 * O->R[1][2] + f2 * O->R[2][2];
        T->p[r] = f0 * O->p[0] + f1 * O->p[1] + f2 * O->p[2] + P->p[r];
    }
    if (axis[0] == 0.0 && axis[1] == 0.0 && axis[2] == 1.0) {
        for (r = 0; r < 3; ++r) {
            T->R[r][0] = cq * A[r][0] + sq * A[r][1];
            T->R[r][1] = cq * A[r][1] - sq * A[r][0];
            T->R[r][2] = A[r][2];
        }
    } else {
        /* Rodrigues: Rot = c I + s [a]x + (1 - c) a a'. */
        const double x = axis[0], y = axis[1], w = axis[2], v = 1.0 - cq;
        double G[3][3];
        G[0][0] = cq + v * x * x;
        G[1][1] = cq + v * y * y;
        G[2][2] = cq + v * w * w;
        G[0][1] = v * x * y - sq * w;
        G[1][0] = v * x * y + sq * w;
        G[0][2] = v * x * w + sq * y;
        G[2][0] = v * x * w - sq * y;
        G[1][2] = v * y * w - sq * x;
        G[2][1] = v * y * w + sq * x;
        for (r = 0; r < 3; ++r) {
            T->R[r][0] = A[r][0] * G[0][0] + A[r][1] * G[1][0] + A[r][2] * G[2][0];
            T->R[r][1] = A[r][0] * G[0][1] + A[r][1] * G[1][1] + A[r][2] * G[2][1];
            T->R[r][2] = A[r][0] * G[0][2] + A[r][1] * G[1][2] + A[r][2] * G[2][2];
        }
    }
}

/* C = A B for distinct A, B, C. */
static void pose_mul_nr(const hpfc_pose *restrict A, const hpfc_pose *restrict B,
                        hpfc_pose *restrict C)
{
    int r;
    for (r = 0; r < 3; ++r) {
        const double f0 = A->R[r][0], f1 = A->R[r][1], f2 = A->R[r][2];
        C->R[r][0] = f0 * B->R[0][0] + f1 * B->R[1][0] + f2 * B->R[2][0];
        C->R[r][1] = f0 * B->R[0][1] + f1 * B->R[1][1] + f2 * B->R[2][1];
        C->R[r][2] = f0 * B->R[0][2] + f1 * B->R[1][2] + f2 * B->R[2][2];
        C->p[r] = f0 * B->p[0] + f1 * B->p[1] + f2 * B->p[2] + A->p[r];
    }
}

static hpfc_status check_args(const hpfc_chain *c, const double *q, const void *out)
{
    int i;
    if (c == NULL || q == NULL || out == NULL) {
        return HPFC_E_NULL;
    }
    if (c->ready != 1 || c->n < 1 || c->n > HPFC_MAX_DOF) {
        return HPFC_E_NOT_INIT;
    }
    for (i = 0; i < c->n; ++i) {
        if (!isfinite(q[i])) {
            return HPFC_E_NONFINITE;
        }
    }
    return HPFC_OK;
}

hpfc_status hpfc_kin_eval(const hpfc_chain *c, const double *q, hpfc_kin *out)
{
    hpfc_status st = check_args(c, q, out);
    int n, i, r;
    if (st != HPFC_OK) {
        return st;
    }
    n = c->n;
    out->n = n;
    joint_step(&c->base, &c->origin[0], c->joint[0].axis, q[0], &out->frame[0]);
    for (i = 1; i < n; ++i) {
        joint_step(&out->frame[i - 1], &c->origin[i], c->joint[i].axis, q[i], &out->frame[i]);
    }
    for (i = n; i < HPFC_MAX_DOF; ++i) {
        hpfc_pose_identity(&out->frame[i]);
    }
    pose_mul_nr(&out->frame[n - 1], &c->flange, &out->flange);
    pose_mul_nr(&out->frame[n - 1], &c->flange_to_tcp, &out->tcp);

    /* J[:,i] = [z_i x (p_tcp - o_i); z_i], z_i = R_i axis_i, o_i = p_i (frame i);
     * Jn = blockdiag(R', R') J with R = R_tcp. The TCP pose is copied to locals: the
     * stores into out->J / out->Jn could otherwise alias it. */
    {
        double Rt[3][3], pt[3];
        for (r = 0; r < 3; ++r) {
            Rt[r][0] = out->tcp.R[r][0];
            Rt[r][1] = out->tcp.R[r][1];
            Rt[r][2] = out->tcp.R[r][2];
            pt[r] = out->tcp.p[r];
        }
        for (i = 0; i < n; ++i) {
            const hpfc_pose *F = &out->frame[i];
            const double *a = c->joint[i].axis;
            double zx = F->R[0][2], zy = F->R[1][2], zz = F->R[2][2]; /* local z axis */
            double dx, dy, dz, vx, vy, vz;
            if (!(a[0] == 0.0 && a[1] == 0.0 && a[2] == 1.0)) {
                zx = F->R[0][0] * a[0] + F->R[0][1] * a[1] + F->R[0][2] * a[2];
                zy = F->R[1][0] * a[0] + F->R[1][1] * a[1] + F->R[1][2] * a[2];
                zz = F->R[2][0] * a[0] + F->R[2][1] * a[1] + F->R[2][2] * a[2];
            }
            dx = pt[0] - F->p[0];
            dy = pt[1] - F->p[1];
            dz = pt[2] - F->p[2];
            vx = zy * dz - zz * dy;
            vy = zz * dx - zx * dz;
            vz = zx * dy - zy * dx;
            out->J[0][i] = vx;
            out->J[1][i] = vy;
            out->J[2][i] = vz;
            out->J[3][i] = zx;
            out->J[4][i] = zy;
            out->J[5][i] = zz;
            for (r = 0; r < 3; ++r) {
                out->Jn[r][i] = Rt[0][r] * vx + Rt[1][r] * vy + Rt[2][r] * vz;
                out->Jn[r + 3][i] = Rt[0][r] * zx + Rt[1][r] * zy + Rt[2][r] * zz;
            }
        }
    }
    for (i = n; i < HPFC_MAX_DOF; ++i) {
        for (r = 0; r < 6; ++r) {
            out->J[r][i] = 0.0;
            out->Jn[r][i] = 0.0;
        }
    }
    return HPFC_OK;
}

hpfc_status hpfc_kin_fk(const hpfc_chain *c, const double *q, hpfc_pose *tcp)
{
    hpfc_pose T[2]; /* ping-pong: parent and child are always distinct */
    hpfc_status st = check_args(c, q, tcp);
    int i;
    if (st != HPFC_OK) {
        return st;
    }
    joint_step(&c->base, &c->origin[0], c->joint[0].axis, q[0], &T[0]);
    for (i = 1; i < c->n; ++i) {
        joint_step(&T[(i - 1) & 1], &c->origin[i], c->joint[i].axis, q[i], &T[i & 1]);
    }
    pose_mul_nr(&T[(c->n - 1) & 1], &c->flange_to_tcp, tcp);
    return HPFC_OK;
}
