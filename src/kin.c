/* Serial-arm kinematics (include/hpfc/kin.h): chain validation, forward kinematics
 * base -> joints -> flange -> sensor -> TCP, and the geometric Jacobian of the TCP in
 * the base frame (J) and in the TCP frame (Jn). One pass over the joints, one sin/cos
 * per joint, 3x4 transforms only. hpfc_chain_init records the exact structure of the
 * fixed transforms (identity or one-axis origin rotations, local-z axes, base * origin[0],
 * a TCP rotation equal to the flange's), and the per-call products skip the exact zeros
 * and ones: the results are those of the full products bit for bit but for the sign of
 * a zero. */
#include "hpfc/kin.h"

#include "finite.h"
#include "inline.h"
#include "kin_stage.h"
#include "vec3.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* The per-joint helpers below are small pieces of one joint step; GCC's -O2 heuristics
 * would leave several out of line (a call, and every pose passed through memory). */
#define KIN_INLINE HPFC_INLINE
/* The 3-row loops: -O2 keeps them rolled, and their control costs as much as the
 * arithmetic (as in priority.c). */
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 8
#define KIN_UNROLL _Pragma("GCC unroll 3")
#else
#define KIN_UNROLL
#endif

/* 1 when T is finite and T.R is a proper rotation to HPFC_ROT_TOL. */
static int pose_is_proper(const hpfc_pose *T)
{
    return hpfc_pose_is_finite(T) && hpfc_rot_is_proper((const double(*)[3])T->R, HPFC_ROT_TOL);
}

/* 1 when row and column k of T.R are exactly e_k (T.R rotates about axis k). */
static int rot_fixes_axis(const hpfc_pose *T, int k)
{
    const double (*R)[3] = T->R;
    int m;
    for (m = 0; m < 3; ++m) {
        const double e = (m == k) ? 1.0 : 0.0;
        if (R[k][m] != e || R[m][k] != e) {
            return 0;
        }
    }
    return 1;
}

/* The exact structure of a fixed rotation (HPFC_ROT_*): only exact zeros and ones, as
 * hpfc_pose_from_xyz_rpy makes them for zero angles, count. */
static int rot_kind(const hpfc_pose *T)
{
    const int fx = rot_fixes_axis(T, 0), fy = rot_fixes_axis(T, 1), fz = rot_fixes_axis(T, 2);
    if (fx && fy && fz) {
        return HPFC_ROT_IDENTITY;
    }
    if (fx) {
        return HPFC_ROT_FIX_X;
    }
    if (fy) {
        return HPFC_ROT_FIX_Y;
    }
    return fz ? HPFC_ROT_FIX_Z : HPFC_ROT_GENERAL;
}

static int rot_equal(const hpfc_pose *A, const hpfc_pose *B)
{
    int i, j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            if (A->R[i][j] != B->R[i][j]) {
                return 0;
            }
        }
    }
    return 1;
}

/* The fingerprint of the description the cache is made from: every joint's xyz, rpy
 * and axis (9 doubles from the joint's start), the four fixed poses (12 doubles each)
 * and n, folded by XOR of their bit patterns into 9 lanes, field f of joint i into lane
 * (f + i) mod 9, entry e of pose k into lane (e + k) mod 9, and the lanes rotated apart
 * at the end. One instruction per double: hpfc_step checks it every period. The lanes
 * make it see exchanges too: two components of one vector or rotation, or two joints,
 * never share a lane, where a plain XOR of all fields would find no swap at all. Joints
 * beyond n count too (a fixed-length fold unrolls completely). */
#define FP_LANES 9
HPFC_STATIC_ASSERT(offsetof(hpfc_joint, rpy) == 3 * sizeof(double), joint_rpy_after_xyz);
HPFC_STATIC_ASSERT(offsetof(hpfc_joint, axis) == 6 * sizeof(double), joint_axis_after_rpy);
HPFC_STATIC_ASSERT(sizeof(hpfc_pose) == 12 * sizeof(double), pose_is_12_doubles);

/* The bit pattern of the k-th double from b (memcpy: no aliasing question; one load). */
static inline uint64_t word_at(const unsigned char *b, int k)
{
    uint64_t u;
    memcpy(&u, b + (size_t)k * sizeof u, sizeof u);
    return u;
}

static inline uint64_t rotl64(uint64_t x, int r)
{
    return (x << r) | (x >> ((64 - r) & 63));
}

static uint64_t chain_fingerprint(const hpfc_chain *c)
{
    const hpfc_pose *fixed[4];
    uint64_t lane[FP_LANES], fp;
    int i, k;
    fixed[0] = &c->base;
    fixed[1] = &c->flange;
    fixed[2] = &c->sensor;
    fixed[3] = &c->tcp;
    for (k = 0; k < FP_LANES; ++k) {
        lane[k] = 0;
    }
    HPFC_UNROLL
    for (i = 0; i < HPFC_MAX_DOF; ++i) {
        HPFC_UNROLL
        for (k = 0; k < 9; ++k) {
            lane[(k + i) % FP_LANES] ^= word_at((const unsigned char *)&c->joint[i], k);
        }
    }
    HPFC_UNROLL
    for (i = 0; i < 4; ++i) {
        HPFC_UNROLL
        for (k = 0; k < 12; ++k) {
            lane[(k + i) % FP_LANES] ^= word_at((const unsigned char *)fixed[i], k);
        }
    }
    fp = (uint64_t)(unsigned)c->n;
    HPFC_UNROLL
    for (k = 0; k < FP_LANES; ++k) {
        fp ^= rotl64(lane[k], 7 * k);
    }
    return fp;
}

int hpfc_chain_is_current(const hpfc_chain *c)
{
    return c != NULL && c->ready == 1 && chain_fingerprint(c) == c->fingerprint;
}

static int joint_is_valid(const hpfc_joint *j)
{
    double n2;
    if (!hpfc_all_finite(j->xyz, 3) || !hpfc_all_finite(j->rpy, 3)
        || !hpfc_all_finite(j->axis, 3)) {
        return 0;
    }
    n2 = j->axis[0] * j->axis[0] + j->axis[1] * j->axis[1] + j->axis[2] * j->axis[2];
    if (!(n2 > 1e-24) || !hpfc_is_finite(n2)) {
        return 0;
    }
    /* Written so that NaN fails every test. */
    if (!(hpfc_is_finite(j->lower) && hpfc_is_finite(j->upper) && j->lower < j->upper)) {
        return 0;
    }
    if (!(hpfc_is_finite(j->vel_max) && j->vel_max > 0.0)) {
        return 0;
    }
    if (!(hpfc_is_finite(j->acc_max) && j->acc_max >= 0.0)) {
        return 0;
    }
    /* 0: unknown, as acc_max's 0. No stage of the controller reads it; a plant that
     * models the torque limit decides what unknown means there. */
    if (!(hpfc_is_finite(j->effort_max) && j->effort_max >= 0.0)) {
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
    /* The structure hpfc_kin_eval exploits. base * origin[0] is formed here by the same
     * arithmetic as the per-call product it replaces. */
    hpfc_pose_mul(&c->base, &c->origin[0], &c->base_origin);
    for (i = 0; i < HPFC_MAX_DOF; ++i) {
        const double *a = c->joint[i].axis;
        c->origin_kind[i] = rot_kind((i == 0) ? &c->base_origin : &c->origin[i]);
        c->axis_is_z[i] = (i < c->n && a[0] == 0.0 && a[1] == 0.0 && a[2] == 1.0) ? 1 : 0;
    }
    c->flange_kind = rot_kind(&c->flange);
    c->tcp_kind = rot_equal(&c->flange_to_tcp, &c->flange) ? HPFC_ROT_SAME
                                                            : rot_kind(&c->flange_to_tcp);
    /* after the normalisation of the axes: the description as it now stands */
    c->fingerprint = chain_fingerprint(c);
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

/* sin and cos of a joint angle together, to within one ulp of the correctly rounded
 * values: Cody-Waite reduction by pi/2 in up to three steps (exact for |q| < 1.6e6,
 * libm beyond) and the minimax kernels of fdlibm on the reduced argument r = y0 + y1,
 * |r| <= pi/4. Inline: one joint costs about a quarter of a libm sincos call, and both
 * come from one reduction. The kernels' coefficients and evaluation order are fdlibm's
 * (k_sin.c, k_cos.c, e_rem_pio2.c), under its notice:
 * ====================================================
 * Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved.
 *
 * Developed at SunPro, a Sun Microsystems, Inc. business.
 * Permission to use, copy, modify, and distribute this
 * software is freely granted, provided that this notice
 * is preserved.
 * ====================================================
 */
KIN_INLINE double k_sin(double x, double y)
{
    const double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                 S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                 S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
    const double z = x * x, w = z * z, v = z * x;
    const double r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    return x - ((z * (0.5 * y - v * r) - y) - v * S1);
}

KIN_INLINE double k_cos(double x, double y)
{
    const double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                 C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                 C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
    const double z = x * x, w = z * z;
    const double r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    const double hz = 0.5 * z, u = 1.0 - hz;
    return u + (((1.0 - u) - hz) + (z * r - x * y));
}

KIN_INLINE void joint_sincos(double x, double *s, double *c)
{
    /* pi/2 in three parts of 33 bits each (and their tails), 2/pi, and 1.5 * 2^52 to
     * round to an integer by addition */
    const double pio2_1 = 1.57079632673412561417e+00, pio2_1t = 6.07710050650619224932e-11;
    const double pio2_2 = 6.07710050630396597660e-11, pio2_2t = 2.02226624879595063154e-21;
    const double pio2_3 = 2.02226624871116645580e-21, pio2_3t = 8.47842766036889956997e-32;
    const double invpio2 = 6.36619772367581382433e-01, toint = 0x1.8p52;
    const double ax = fabs(x);
    double fn, r, w, y0, y1, ks, kc;
    int n;
    if (ax <= 0.785398163397448279) {
        *s = k_sin(x, 0.0);
        *c = k_cos(x, 0.0);
        return;
    }
    if (!(ax < 1.6e6)) {
        *s = sin(x);
        *c = cos(x);
        return;
    }
    fn = x * invpio2 + toint - toint;
    n = (int)fn;
    r = x - fn * pio2_1; /* exact: fn * pio2_1 has at most 54 bits */
    w = fn * pio2_1t;
    y0 = r - w;
    if (fabs(y0) < 0x1p-15 * ax) { /* cancellation: x near a multiple of pi/2 */
        double t = r;
        w = fn * pio2_2;
        r = t - w;
        w = fn * pio2_2t - ((t - r) - w);
        y0 = r - w;
        if (fabs(y0) < 0x1p-48 * ax) {
            t = r;
            w = fn * pio2_3;
            r = t - w;
            w = fn * pio2_3t - ((t - r) - w);
            y0 = r - w;
        }
    }
    y1 = (r - y0) - w;
    ks = k_sin(y0, y1);
    kc = k_cos(y0, y1);
    switch (n & 3) {
    case 0: *s = ks; *c = kc; break;
    case 1: *s = kc; *c = -ks; break;
    case 2: *s = -ks; *c = -kc; break;
    default: *s = -kc; *c = ks; break;
    }
}

/* Products by the exact structure of a fixed rotation B (hpfc_chain_init classifies it
 * once): a term of the full product A B whose factor from B is an exact 0 is dropped,
 * one whose factor is an exact 1 is the entry of A itself, and the remaining terms are
 * summed in the full product's order. For finite A the result is therefore the full
 * product bit for bit, but possibly for the sign of a zero. */

/* C.R = A.R B.R for B.R fixing axis k (row and column k are e_k), i < j the others. */
KIN_INLINE void rot_mul_fix(const hpfc_pose *restrict A, const hpfc_pose *restrict B, int i,
                            int j, int k, hpfc_pose *restrict C)
{
    const double bii = B->R[i][i], bij = B->R[i][j], bji = B->R[j][i], bjj = B->R[j][j];
    int r;
    KIN_UNROLL
    for (r = 0; r < 3; ++r) {
        const double ai = A->R[r][i], aj = A->R[r][j];
        C->R[r][i] = ai * bii + aj * bji;
        C->R[r][j] = ai * bij + aj * bjj;
        C->R[r][k] = A->R[r][k];
    }
}

/* C.R = A.R B.R, B.R of the given kind (HPFC_ROT_*; C.p untouched). */
KIN_INLINE void rot_mul_kind(const hpfc_pose *restrict A, const hpfc_pose *restrict B, int kind,
                             hpfc_pose *restrict C)
{
    int r;
    switch (kind) {
    case HPFC_ROT_IDENTITY:
        KIN_UNROLL
        for (r = 0; r < 3; ++r) {
            C->R[r][0] = A->R[r][0];
            C->R[r][1] = A->R[r][1];
            C->R[r][2] = A->R[r][2];
        }
        break;
    case HPFC_ROT_FIX_X: rot_mul_fix(A, B, 1, 2, 0, C); break;
    case HPFC_ROT_FIX_Y: rot_mul_fix(A, B, 0, 2, 1, C); break;
    case HPFC_ROT_FIX_Z: rot_mul_fix(A, B, 0, 1, 2, C); break;
    default: {
        const double b00 = B->R[0][0], b01 = B->R[0][1], b02 = B->R[0][2];
        const double b10 = B->R[1][0], b11 = B->R[1][1], b12 = B->R[1][2];
        const double b20 = B->R[2][0], b21 = B->R[2][1], b22 = B->R[2][2];
        KIN_UNROLL
        for (r = 0; r < 3; ++r) {
            const double f0 = A->R[r][0], f1 = A->R[r][1], f2 = A->R[r][2];
            C->R[r][0] = f0 * b00 + f1 * b10 + f2 * b20;
            C->R[r][1] = f0 * b01 + f1 * b11 + f2 * b21;
            C->R[r][2] = f0 * b02 + f1 * b12 + f2 * b22;
        }
        break;
    }
    }
}

/* c = A.R b + A.p (a point of A's frame in A's parent). Exact zeros of b are not
 * skipped: at three terms a test costs about what it saves. */
KIN_INLINE void pos_mul(const hpfc_pose *restrict A, const double *restrict b,
                        double *restrict cp)
{
    const double b0 = b[0], b1 = b[1], b2 = b[2];
    int r;
    KIN_UNROLL
    for (r = 0; r < 3; ++r) {
        cp[r] = A->R[r][0] * b0 + A->R[r][1] * b1 + A->R[r][2] * b2 + A->p[r];
    }
}

/* One row t of T.R = A.R B.R Rz(q) (a joint about its local z), a the row of A.R, B.R
 * of kind `kind` (a constant at every call, so the switch folds away). Row by row, the
 * product A.R B.R and the rotation by q share a few registers. */
KIN_INLINE void frame_row_z(const double *restrict a, const hpfc_pose *restrict B, int kind,
                            double cq, double sq, double *restrict t)
{
    const double (*b)[3] = B->R;
    double m0, m1;
    switch (kind) {
    case HPFC_ROT_IDENTITY:
        m0 = a[0];
        m1 = a[1];
        t[2] = a[2];
        break;
    case HPFC_ROT_FIX_X:
        m0 = a[0];
        m1 = a[1] * b[1][1] + a[2] * b[2][1];
        t[2] = a[1] * b[1][2] + a[2] * b[2][2];
        break;
    case HPFC_ROT_FIX_Y:
        m0 = a[0] * b[0][0] + a[2] * b[2][0];
        m1 = a[1];
        t[2] = a[0] * b[0][2] + a[2] * b[2][2];
        break;
    case HPFC_ROT_FIX_Z:
        m0 = a[0] * b[0][0] + a[1] * b[1][0];
        m1 = a[0] * b[0][1] + a[1] * b[1][1];
        t[2] = a[2];
        break;
    default:
        m0 = a[0] * b[0][0] + a[1] * b[1][0] + a[2] * b[2][0];
        m1 = a[0] * b[0][1] + a[1] * b[1][1] + a[2] * b[2][1];
        t[2] = a[0] * b[0][2] + a[1] * b[1][2] + a[2] * b[2][2];
        break;
    }
    t[0] = cq * m0 + sq * m1;
    t[1] = cq * m1 - sq * m0;
}

/* T.R = A.R B.R Rz(q), B.R of kind `kind` (constant at every call). */
KIN_INLINE void frame_rot_z(const hpfc_pose *restrict A, const hpfc_pose *restrict B, int kind,
                            double cq, double sq, hpfc_pose *restrict T)
{
    frame_row_z(A->R[0], B, kind, cq, sq, T->R[0]);
    frame_row_z(A->R[1], B, kind, cq, sq, T->R[1]);
    frame_row_z(A->R[2], B, kind, cq, sq, T->R[2]);
}

/* T.R = A.R B.R Rot(axis, q), any axis: Rodrigues, Rot = c I + s [a]x + (1 - c) a a'. */
KIN_INLINE void frame_rot_axis(const hpfc_pose *restrict A, const hpfc_pose *restrict B,
                               int kind, const double axis[3], double cq, double sq,
                               hpfc_pose *restrict T)
{
    const double x = axis[0], y = axis[1], w = axis[2], v = 1.0 - cq;
    double G[3][3];
    hpfc_pose M;
    int r;
    rot_mul_kind(A, B, kind, &M);
    G[0][0] = cq + v * x * x;
    G[1][1] = cq + v * y * y;
    G[2][2] = cq + v * w * w;
    G[0][1] = v * x * y - sq * w;
    G[1][0] = v * x * y + sq * w;
    G[0][2] = v * x * w + sq * y;
    G[2][0] = v * x * w - sq * y;
    G[1][2] = v * y * w - sq * x;
    G[2][1] = v * y * w + sq * x;
    KIN_UNROLL
    for (r = 0; r < 3; ++r) {
        const double m0 = M.R[r][0], m1 = M.R[r][1], m2 = M.R[r][2];
        T->R[r][0] = m0 * G[0][0] + m1 * G[1][0] + m2 * G[2][0];
        T->R[r][1] = m0 * G[0][1] + m1 * G[1][1] + m2 * G[2][1];
        T->R[r][2] = m0 * G[0][2] + m1 * G[1][2] + m2 * G[2][2];
    }
}

/* The joint frames F[0..n) at q: F[i] = F[i-1] origin[i] Rot(axis_i, q_i), and
 * F[0] = (base origin[0]) Rot(axis_0, q_0) from the product precomputed by
 * hpfc_chain_init. sin/cos first, so that their temporaries are dead before the
 * products. The frames do not overlap each other, c or q (restrict). */
static void chain_frames(const hpfc_chain *restrict c, const double *restrict q,
                         hpfc_pose *restrict F)
{
    int i;
    {
        const hpfc_pose *B0 = &c->base_origin;
        double cq, sq;
        joint_sincos(q[0], &sq, &cq);
        F[0].p[0] = B0->p[0];
        F[0].p[1] = B0->p[1];
        F[0].p[2] = B0->p[2];
        /* B0 is passed as both factors with the identity kind: only A is read, and
         * neither is written, so restrict holds. */
        if (!c->axis_is_z[0]) {
            frame_rot_axis(B0, B0, HPFC_ROT_IDENTITY, c->joint[0].axis, cq, sq, &F[0]);
        } else if (c->origin_kind[0] == HPFC_ROT_IDENTITY) {
            /* Rz(q) itself: the products by B0's zeros and ones dropped (R[2][0] and
             * R[2][1] are +0 where the full product may give -0) */
            F[0].R[0][0] = cq;
            F[0].R[0][1] = -sq;
            F[0].R[0][2] = 0.0;
            F[0].R[1][0] = sq;
            F[0].R[1][1] = cq;
            F[0].R[1][2] = 0.0;
            F[0].R[2][0] = 0.0;
            F[0].R[2][1] = 0.0;
            F[0].R[2][2] = 1.0;
        } else {
            frame_rot_z(B0, B0, HPFC_ROT_IDENTITY, cq, sq, &F[0]);
        }
    }
    for (i = 1; i < c->n; ++i) {
        const hpfc_pose *P = &F[i - 1], *O = &c->origin[i];
        double cq, sq;
        joint_sincos(q[i], &sq, &cq);
        pos_mul(P, O->p, F[i].p);
        if (!c->axis_is_z[i]) {
            frame_rot_axis(P, O, c->origin_kind[i], c->joint[i].axis, cq, sq, &F[i]);
            continue;
        }
        switch (c->origin_kind[i]) {
        case HPFC_ROT_IDENTITY: frame_rot_z(P, O, HPFC_ROT_IDENTITY, cq, sq, &F[i]); break;
        case HPFC_ROT_FIX_X: frame_rot_z(P, O, HPFC_ROT_FIX_X, cq, sq, &F[i]); break;
        case HPFC_ROT_FIX_Y: frame_rot_z(P, O, HPFC_ROT_FIX_Y, cq, sq, &F[i]); break;
        case HPFC_ROT_FIX_Z: frame_rot_z(P, O, HPFC_ROT_FIX_Z, cq, sq, &F[i]); break;
        default: frame_rot_z(P, O, HPFC_ROT_GENERAL, cq, sq, &F[i]); break;
        }
    }
}

static hpfc_status check_args(const hpfc_chain *c, const double *q, const void *out)
{
    if (c == NULL || q == NULL || out == NULL) {
        return HPFC_E_NULL;
    }
    if (c->ready != 1 || c->n < 1 || c->n > HPFC_MAX_DOF) {
        return HPFC_E_NOT_INIT;
    }
    if (!hpfc_chain_is_current(c)) {
        return HPFC_E_CHAIN;
    }
    if (!hpfc_all_finite(q, c->n)) {
        return HPFC_E_NONFINITE;
    }
    return HPFC_OK;
}

hpfc_status hpfc_kin_eval(const hpfc_chain *c, const double *q, hpfc_kin *out)
{
    hpfc_status st = check_args(c, q, out);
    if (st != HPFC_OK) {
        return st;
    }
    hpfc_kin_stage(c, q, out);
    return HPFC_OK;
}

void hpfc_kin_stage(const hpfc_chain *c, const double *q, hpfc_kin *out)
{
    int n, i, r;
    n = c->n;
    out->n = n;
    chain_frames(c, q, out->frame);
    for (i = n; i < HPFC_MAX_DOF; ++i) {
        hpfc_pose_identity(&out->frame[i]);
    }
    {
        const hpfc_pose *L = &out->frame[n - 1];
        rot_mul_kind(L, &c->flange, c->flange_kind, &out->flange);
        pos_mul(L, c->flange.p, out->flange.p);
        if (c->tcp_kind == HPFC_ROT_SAME) {
            /* flange_to_tcp.R == flange.R: the same product, copied */
            KIN_UNROLL
            for (r = 0; r < 3; ++r) {
                out->tcp.R[r][0] = out->flange.R[r][0];
                out->tcp.R[r][1] = out->flange.R[r][1];
                out->tcp.R[r][2] = out->flange.R[r][2];
            }
        } else {
            rot_mul_kind(L, &c->flange_to_tcp, c->tcp_kind, &out->tcp);
        }
        pos_mul(L, c->flange_to_tcp.p, out->tcp.p);
    }

    /* J[:,i] = [z_i x (p_tcp - o_i); z_i], z_i = R_i axis_i, o_i = p_i (frame i);
     * Jn = blockdiag(R', R') J with R = R_tcp. The TCP pose is read into locals: the
     * stores into out->J / out->Jn could otherwise alias it. */
    {
        const double r00 = out->tcp.R[0][0], r01 = out->tcp.R[0][1], r02 = out->tcp.R[0][2];
        const double r10 = out->tcp.R[1][0], r11 = out->tcp.R[1][1], r12 = out->tcp.R[1][2];
        const double r20 = out->tcp.R[2][0], r21 = out->tcp.R[2][1], r22 = out->tcp.R[2][2];
        const double px = out->tcp.p[0], py = out->tcp.p[1], pz = out->tcp.p[2];
        for (i = 0; i < n; ++i) {
            const hpfc_pose *F = &out->frame[i];
            const double *a = c->joint[i].axis;
            double zx = F->R[0][2], zy = F->R[1][2], zz = F->R[2][2]; /* local z axis */
            double vx, vy, vz;
            const double dx = px - F->p[0], dy = py - F->p[1], dz = pz - F->p[2];
            if (!c->axis_is_z[i]) {
                zx = F->R[0][0] * a[0] + F->R[0][1] * a[1] + F->R[0][2] * a[2];
                zy = F->R[1][0] * a[0] + F->R[1][1] * a[1] + F->R[1][2] * a[2];
                zz = F->R[2][0] * a[0] + F->R[2][1] * a[1] + F->R[2][2] * a[2];
            }
            vx = zy * dz - zz * dy;
            vy = zz * dx - zx * dz;
            vz = zx * dy - zy * dx;
            out->J[0][i] = vx;
            out->J[1][i] = vy;
            out->J[2][i] = vz;
            out->J[3][i] = zx;
            out->J[4][i] = zy;
            out->J[5][i] = zz;
            out->Jn[0][i] = r00 * vx + r10 * vy + r20 * vz;
            out->Jn[1][i] = r01 * vx + r11 * vy + r21 * vz;
            out->Jn[2][i] = r02 * vx + r12 * vy + r22 * vz;
            out->Jn[3][i] = r00 * zx + r10 * zy + r20 * zz;
            out->Jn[4][i] = r01 * zx + r11 * zy + r21 * zz;
            out->Jn[5][i] = r02 * zx + r12 * zy + r22 * zz;
        }
    }
    for (i = n; i < HPFC_MAX_DOF; ++i) {
        for (r = 0; r < 6; ++r) {
            out->J[r][i] = 0.0;
            out->Jn[r][i] = 0.0;
        }
    }
}

/* Column i is [z_i x r_i; z_i], r_i = p - o_i. Both turn with the links before joint i
 * (omega_{i-1}): dz_i/dt = omega_{i-1} x z_i, dr_i/dt = v - v(o_i), and the joints
 * before i move o_i at v(o_i) = sum_{j<i} J_v,j qd_j - omega_{i-1} x r_i. One pass. */
void hpfc_kin_bias(const hpfc_kin *k, const double *qd, double base[6], double tool[6])
{
    const int n = k->n;
    double w[3] = {0.0, 0.0, 0.0}, vs[3] = {0.0, 0.0, 0.0}, v[3] = {0.0, 0.0, 0.0};
    double wv[3], al[3] = {0.0, 0.0, 0.0}, aw[3] = {0.0, 0.0, 0.0};
    int i, r;
    for (i = 0; i < n; ++i)
        for (r = 0; r < 3; ++r) v[r] += k->J[r][i] * qd[i];
    for (i = 0; i < n; ++i) {
        const double z[3] = {k->J[3][i], k->J[4][i], k->J[5][i]};
        const double rr[3] = {k->tcp.p[0] - k->frame[i].p[0], k->tcp.p[1] - k->frame[i].p[1],
                              k->tcp.p[2] - k->frame[i].p[2]};
        double zd[3], wr[3], rd[3], t1[3], t2[3];
        hpfc_cross3(w, z, zd);
        hpfc_cross3(w, rr, wr);
        for (r = 0; r < 3; ++r) rd[r] = v[r] - (vs[r] - wr[r]);
        hpfc_cross3(zd, rr, t1);
        hpfc_cross3(z, rd, t2);
        for (r = 0; r < 3; ++r) {
            al[r] += (t1[r] + t2[r]) * qd[i];
            aw[r] += zd[r] * qd[i];
            w[r] += z[r] * qd[i];
            vs[r] += k->J[r][i] * qd[i];
        }
    }
    /* d/dt (R' x) = R' (dx/dt - omega x x); for the angular part omega x omega = 0 */
    hpfc_cross3(w, v, wv);
    for (r = 0; r < 3; ++r) {
        base[r] = al[r];
        base[3 + r] = aw[r];
    }
    for (r = 0; r < 3; ++r) {
        tool[r] = k->tcp.R[0][r] * (al[0] - wv[0]) + k->tcp.R[1][r] * (al[1] - wv[1]) +
                  k->tcp.R[2][r] * (al[2] - wv[2]);
        tool[3 + r] = k->tcp.R[0][r] * aw[0] + k->tcp.R[1][r] * aw[1] + k->tcp.R[2][r] * aw[2];
    }
}

hpfc_status hpfc_kin_fk(const hpfc_chain *c, const double *q, hpfc_pose *tcp)
{
    hpfc_pose F[HPFC_MAX_DOF];
    hpfc_status st = check_args(c, q, tcp);
    if (st != HPFC_OK) {
        return st;
    }
    chain_frames(c, q, F);
    rot_mul_kind(&F[c->n - 1], &c->flange_to_tcp,
                 (c->tcp_kind == HPFC_ROT_SAME) ? c->flange_kind : c->tcp_kind, tcp);
    pos_mul(&F[c->n - 1], c->flange_to_tcp.p, tcp->p);
    return HPFC_OK;
}
