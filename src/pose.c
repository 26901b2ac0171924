/* Rigid transforms and rotations (include/hpfc/pose.h): URDF xyz/rpy origins,
 * composition and inversion of 3x4 transforms, and the rotation-vector maps exp/log
 * used for orientation errors. No allocation, no loops beyond fixed 3x3 sizes. */
#include "hpfc/pose.h"

#include "finite.h"

#include <math.h>
#include <stddef.h>

#define HPFC_POSE_PI 3.14159265358979323846
/* Largest angle hpfc_rot_log returns: pi (1 - 8 eps), so |w| <= pi survives round-off. */
#define HPFC_LOG_T_MAX (HPFC_POSE_PI * (1.0 - 8.0 * 2.220446049250313e-16))

void hpfc_pose_identity(hpfc_pose *T)
{
    int i, j;
    if (T == NULL) {
        return;
    }
    for (i = 0; i < 3; ++i) {
        T->p[i] = 0.0;
        for (j = 0; j < 3; ++j) {
            T->R[i][j] = (i == j) ? 1.0 : 0.0;
        }
    }
}

void hpfc_rot_rpy(const double rpy[3], double R[3][3])
{
    const double cr = cos(rpy[0]), sr = sin(rpy[0]);
    const double cp = cos(rpy[1]), sp = sin(rpy[1]);
    const double cy = cos(rpy[2]), sy = sin(rpy[2]);
    /* Rz(yaw) Ry(pitch) Rx(roll), written out. */
    R[0][0] = cy * cp;
    R[0][1] = cy * sp * sr - sy * cr;
    R[0][2] = cy * sp * cr + sy * sr;
    R[1][0] = sy * cp;
    R[1][1] = sy * sp * sr + cy * cr;
    R[1][2] = sy * sp * cr - cy * sr;
    R[2][0] = -sp;
    R[2][1] = cp * sr;
    R[2][2] = cp * cr;
}

hpfc_status hpfc_pose_from_xyz_rpy(const double xyz[3], const double rpy[3], hpfc_pose *T)
{
    int i;
    if (xyz == NULL || rpy == NULL || T == NULL) {
        return HPFC_E_NULL;
    }
    if (!hpfc_all_finite(xyz, 3) || !hpfc_all_finite(rpy, 3)) {
        return HPFC_E_NONFINITE;
    }
    hpfc_rot_rpy(rpy, T->R);
    for (i = 0; i < 3; ++i) {
        T->p[i] = xyz[i];
    }
    return HPFC_OK;
}

void hpfc_pose_mul(const hpfc_pose *A, const hpfc_pose *B, hpfc_pose *C)
{
    hpfc_pose t; /* result built here so C may alias A or B */
    int i, j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            t.R[i][j] = A->R[i][0] * B->R[0][j] + A->R[i][1] * B->R[1][j]
                        + A->R[i][2] * B->R[2][j];
        }
        t.p[i] = A->R[i][0] * B->p[0] + A->R[i][1] * B->p[1] + A->R[i][2] * B->p[2]
                 + A->p[i];
    }
    *C = t;
}

void hpfc_pose_inv(const hpfc_pose *A, hpfc_pose *B)
{
    hpfc_pose t;
    int i, j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            t.R[i][j] = A->R[j][i];
        }
    }
    for (i = 0; i < 3; ++i) {
        t.p[i] = -(t.R[i][0] * A->p[0] + t.R[i][1] * A->p[1] + t.R[i][2] * A->p[2]);
    }
    *B = t;
}

void hpfc_rot_exp(const double w[3], double R[3][3])
{
    const double t2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    double a, b; /* R = I + a [w]x + b [w]x^2, a = sin t / t, b = (1 - cos t) / t^2 */
    if (t2 < 1e-8) {
        /* Taylor series; the first omitted terms are below 1e-24 relative. */
        a = 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0);
        b = 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0);
    } else {
        const double t = sqrt(t2);
        const double s = sin(t);
        const double h = sin(0.5 * t); /* 1 - cos t = 2 sin^2(t/2), no cancellation */
        a = s / t;
        b = 2.0 * h * h / t2;
    }
    R[0][0] = 1.0 - b * (w[1] * w[1] + w[2] * w[2]);
    R[1][1] = 1.0 - b * (w[0] * w[0] + w[2] * w[2]);
    R[2][2] = 1.0 - b * (w[0] * w[0] + w[1] * w[1]);
    R[0][1] = b * w[0] * w[1] - a * w[2];
    R[1][0] = b * w[0] * w[1] + a * w[2];
    R[0][2] = b * w[0] * w[2] + a * w[1];
    R[2][0] = b * w[0] * w[2] - a * w[1];
    R[1][2] = b * w[1] * w[2] - a * w[0];
    R[2][1] = b * w[1] * w[2] + a * w[0];
}

void hpfc_rot_err(const double Ra[3][3], const double Rb[3][3], double w[3])
{
    double D[3][3];
    int i, j, k;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j) {
            double sum = 0.0;
            for (k = 0; k < 3; ++k) sum += Ra[i][k] * Rb[j][k];
            D[i][j] = sum;
        }
    hpfc_rot_log((const double(*)[3])D, w);
}

void hpfc_rot_log(const double R[3][3], double w[3])
{
    /* s = sin(t) * axis from the skew part, c = cos(t) from the trace. atan2 gives t in
     * [0, pi] accurately everywhere; the axis comes from s while cos t >= 0 and from the
     * symmetric part (R + R')/2 - c I = (1 - c) a a' near pi, where s is tiny. */
    const double s0 = 0.5 * (R[2][1] - R[1][2]);
    const double s1 = 0.5 * (R[0][2] - R[2][0]);
    const double s2 = 0.5 * (R[1][0] - R[0][1]);
    const double sn = sqrt(s0 * s0 + s1 * s1 + s2 * s2);
    double c = 0.5 * (R[0][0] + R[1][1] + R[2][2] - 1.0);
    double t;
    if (c > 1.0) {
        c = 1.0;
    } else if (c < -1.0) {
        c = -1.0;
    }
    t = atan2(sn, c);
    if (c >= 0.0) {
        double k; /* t / sin t */
        if (t < 1e-4) {
            const double t2 = t * t;
            k = 1.0 + t2 / 6.0 * (1.0 + 7.0 * t2 / 60.0);
        } else {
            k = t / sn;
        }
        w[0] = k * s0;
        w[1] = k * s1;
        w[2] = k * s2;
    } else {
        double B[3][3];
        double a[3], an, dot;
        int i, j, m = 0;
        for (i = 0; i < 3; ++i) {
            for (j = 0; j < 3; ++j) {
                B[i][j] = 0.5 * (R[i][j] + R[j][i]);
            }
            B[i][i] -= c;
        }
        /* Column of the largest diagonal entry: B[m][m] = (1 - c) a_m^2 >= (1 - c) / 3. */
        if (B[1][1] > B[m][m]) {
            m = 1;
        }
        if (B[2][2] > B[m][m]) {
            m = 2;
        }
        for (i = 0; i < 3; ++i) {
            a[i] = B[i][m];
        }
        an = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        dot = a[0] * s0 + a[1] * s1 + a[2] * s2;
        if (dot < 0.0) {
            an = -an;
        }
        /* Keep |w| <= pi after the rounding of t * a / |a| (costs < 6e-15 rad). */
        if (t > HPFC_LOG_T_MAX) {
            t = HPFC_LOG_T_MAX;
        }
        an = t / an;
        for (i = 0; i < 3; ++i) {
            w[i] = an * a[i];
        }
    }
}

int hpfc_pose_is_finite(const hpfc_pose *T)
{
    double z;
    int i;
    if (T == NULL) {
        return 0;
    }
    z = hpfc_finite_acc(0.0, T->p, 3);
    for (i = 0; i < 3; ++i) {
        z = hpfc_finite_acc(z, T->R[i], 3);
    }
    return z == 0.0;
}

/* |x| <= tol, false for a NaN */
static int within(double x, double tol)
{
    return fabs(x) <= tol;
}

int hpfc_rot_is_proper(const double R[3][3], double tol)
{
    double c[3][3], det;
    int i;
    if (R == NULL) {
        return 0;
    }
    for (i = 0; i < 3; ++i) {
        c[0][i] = R[i][0];
        c[1][i] = R[i][1];
        c[2][i] = R[i][2];
    }
    /* Written out (it runs on every hpfc_step). A NaN or an infinity in R makes a dot
     * product or the determinant NaN or infinite and fails within(), so no separate
     * finite check is needed. */
    det = c[0][0] * (c[1][1] * c[2][2] - c[1][2] * c[2][1])
          - c[0][1] * (c[1][0] * c[2][2] - c[1][2] * c[2][0])
          + c[0][2] * (c[1][0] * c[2][1] - c[1][1] * c[2][0]);
    return within(c[0][0] * c[0][0] + c[0][1] * c[0][1] + c[0][2] * c[0][2] - 1.0, tol) &
           within(c[1][0] * c[1][0] + c[1][1] * c[1][1] + c[1][2] * c[1][2] - 1.0, tol) &
           within(c[2][0] * c[2][0] + c[2][1] * c[2][1] + c[2][2] * c[2][2] - 1.0, tol) &
           within(c[0][0] * c[1][0] + c[0][1] * c[1][1] + c[0][2] * c[1][2], tol) &
           within(c[0][0] * c[2][0] + c[0][1] * c[2][1] + c[0][2] * c[2][2], tol) &
           within(c[1][0] * c[2][0] + c[1][1] * c[2][1] + c[1][2] * c[2][2], tol) &
           within(det - 1.0, tol);
}
