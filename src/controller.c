/* One control period of the paper (its Table 1; docs/method.md sec. 2): input checks,
 * kinematics, the level-1 sliding-mode constraints, level-2 tracking, level-3 home,
 * solved in priority order. Every failure leaves qdd_c at zero and says why. */
#include "hpfc/controller.h"

#include "hpfc/wrench.h"

#include "commutation.h"
#include "contact_machine.h"
#include "finite.h"
#include "inline.h"
#include "kin_stage.h"
#include "limits_stage.h"
#include "priority.h"

#include <math.h>
#include <stddef.h>
#include <string.h>


/* Everything but the storage of the two triangles, which is read only within p (0 here)
 * and written by the levels that run: 850 of the struct's bytes need no clearing in
 * every period. */
static void zero_output(hpfc_output *out, hpfc_status st)
{
    char *const after = (char *)out->factor + sizeof out->factor;
    int i;
    memset(out, 0, offsetof(hpfc_output, factor));
    memset(after, 0, sizeof *out - (size_t)(after - (char *)out));
    for (i = 0; i < 2; ++i) {
        out->factor[i].p = 0;
        out->factor[i].fc = 0.0;
        out->factor[i].unscale = 0.0;
        out->factor[i].acc = 0;
    }
    hpfc_pose_identity(&out->tcp);
    out->status = st;
}

static hpfc_status finish(hpfc_output *out, hpfc_status st)
{
    int i;
    for (i = 0; i < HPFC_MAX_DOF; ++i) out->qdd_c[i] = 0.0;
    out->status = st;
    return st;
}

hpfc_status hpfc_reset(hpfc_ctrl *c)
{
    if (c == NULL) return HPFC_E_NULL;
    memset(&c->state, 0, sizeof c->state);
    hpfc_pose_identity(&c->state.ref_prev);
    return HPFC_OK;
}

hpfc_status hpfc_mode_request(hpfc_ctrl *c, hpfc_mode_req r)
{
    if (c == NULL) return HPFC_E_NULL;
    if (!c->ready) return HPFC_E_NOT_INIT;
    return hpfc_contact_request(&c->state.contact, r, c->state.started);
}

hpfc_status hpfc_set_params(hpfc_ctrl *c, const hpfc_params *p, const char **bad_field)
{
    hpfc_status st;
    int i;
    if (bad_field) *bad_field = NULL;
    if (c == NULL || p == NULL) return HPFC_E_NULL;
    if (!c->ready) return HPFC_E_NOT_INIT;
    st = hpfc_params_validate_chain(p, &c->chain, bad_field);
    if (st != HPFC_OK) return st;
    c->params = *p;
    for (i = 0; i < 3; ++i)
        c->state.st_int[i] = hpfc_st_integrate(c->state.st_int[i], 0.0, 0.0, p->st_int_max);
    return HPFC_OK;
}

hpfc_status hpfc_init(hpfc_ctrl *c, const hpfc_chain *chain, const hpfc_params *p,
                      const char **bad_field)
{
    hpfc_status st;
    if (bad_field) *bad_field = NULL;
    if (c == NULL || chain == NULL || p == NULL) return HPFC_E_NULL;
    memset(c, 0, sizeof *c);
    c->chain = *chain;
    st = hpfc_chain_init(&c->chain);
    if (st != HPFC_OK) return st;
    st = hpfc_params_validate_chain(p, &c->chain, bad_field);
    if (st != HPFC_OK) return st;
    c->params = *p;
    (void)hpfc_reset(c);
    c->ready = 1;
    return HPFC_OK;
}

hpfc_status hpfc_shift_wrench(hpfc_ctrl *c, const double delta[6])
{
    if (c == NULL || delta == NULL) return HPFC_E_NULL;
    if (!c->ready) return HPFC_E_NOT_INIT;
    if (!hpfc_all_finite(delta, 6)) return HPFC_E_NONFINITE;
    if (c->state.started) {
        int i;
        for (i = 0; i < 6; ++i) c->state.F_filt[i] += delta[i];
    }
    return HPFC_OK;
}

/* What a caller could have overwritten in c since hpfc_init and that indexes arrays,
 * bounds the input checks or feeds the kinematics (the chain's description, whose
 * derived transforms would otherwise be used stale): cheap enough for every period.
 * Comparisons are written so that a NaN fails them. */
static hpfc_status check_ctx(const hpfc_ctrl *c)
{
    const hpfc_params *p = &c->params;
    if (c->chain.n < 1 || c->chain.n > HPFC_MAX_DOF || !hpfc_chain_is_current(&c->chain))
        return HPFC_E_CHAIN;
    if (!(p->Ts >= HPFC_TS_MIN && p->Ts <= HPFC_TS_MAX) ||
        !(p->dt_min_ratio > 0.0 && p->dt_min_ratio <= 1.0) ||
        !(p->dt_max_ratio >= 1.0 && p->dt_max_ratio < HPFC_DT_RATIO_MAX))
        return HPFC_E_PARAM;
    return HPFC_OK;
}

HPFC_INLINE hpfc_status check_input(const hpfc_ctrl *c, const hpfc_input *in, const int n)
{
    const hpfc_params *p = &c->params;
    int i;
    double z = 0.0 * in->dt;
    z = hpfc_finite_acc(z, in->q, n);
    z = hpfc_finite_acc(z, in->qd, n);
    z = hpfc_finite_acc(z, in->wrench, 6);
    z = hpfc_finite_acc(z, in->ref.pose.p, 3);
    for (i = 0; i < 3; ++i) z = hpfc_finite_acc(z, in->ref.pose.R[i], 3);
    if (in->ref.flags & HPFC_REF_HAS_TWIST) z = hpfc_finite_acc(z, in->ref.twist, 6);
    if (in->ref.flags & HPFC_REF_HAS_ACCEL) z = hpfc_finite_acc(z, in->ref.accel, 6);
    if (!(z == 0.0)) return HPFC_E_NONFINITE;
    /* Negated comparisons: a NaN written into the limits or the margins fails them. */
    if (!(in->dt >= p->dt_min_ratio * p->Ts && in->dt <= p->dt_max_ratio * p->Ts))
        return HPFC_E_RANGE;
    HPFC_UNROLL
    for (i = 0; i < n; ++i) {
        const hpfc_joint *jt = &c->chain.joint[i];
        if (!(in->q[i] >= jt->lower - p->q_margin && in->q[i] <= jt->upper + p->q_margin))
            return HPFC_E_RANGE;
        if (!(fabs(in->qd[i]) <= p->qd_ratio * jt->vel_max)) return HPFC_E_RANGE;
    }
    /* A reference orientation that is not a rotation (a reflection is orthonormal too)
     * would make the orientation error meaningless. */
    if (!hpfc_rot_is_proper((const double(*)[3])in->ref.pose.R, HPFC_ROT_TOL))
        return HPFC_E_RANGE;
    return HPFC_OK;
}

/* Beyond this magnitude a square could overflow: the norms below scale first. */
#define NORM_SAFE_MAX 1e150

/* Largest |v_i|, and the Euclidean norm of v divided by it (in [1, sqrt(len)]; 0 for
 * v = 0): |v| = m u, with no intermediate overflow for any finite v. */
static double unit_norm(const double *v, int len, double *m)
{
    double u = 0.0, mx = 0.0;
    int i;
    for (i = 0; i < len; ++i)
        if (fabs(v[i]) > mx) mx = fabs(v[i]);
    *m = mx;
    if (mx == 0.0) return 0.0;
    for (i = 0; i < len; ++i) u += (v[i] / mx) * (v[i] / mx);
    return sqrt(u);
}

/* sqrt(x^2 + y^2) for any finite x, y: the plain form while the squares cannot
 * overflow, as hypot beyond (Fx = 1e308 once read as an infinite, directionless
 * lateral force and switched the inequality's row off). */
static double norm2_safe(double x, double y)
{
    double v[2], m, u;
    if (fabs(x) < NORM_SAFE_MAX && fabs(y) < NORM_SAFE_MAX) return sqrt(x * x + y * y);
    v[0] = x;
    v[1] = y;
    u = unit_norm(v, 2, &m);
    return m * u;
}

/* Scales v (len entries) down to Euclidean norm vmax when vmax > 0, keeping its
 * direction for any finite v (an overflowing square would have scaled it to zero). */
static void saturate(double *v, int len, double vmax)
{
    double s = 0.0, m, u;
    int i;
    if (vmax <= 0.0) return;
    for (i = 0; i < len; ++i) s += v[i] * v[i];
    if (s < NORM_SAFE_MAX * NORM_SAFE_MAX) {
        s = sqrt(s);
        if (s > vmax)
            for (i = 0; i < len; ++i) v[i] *= vmax / s;
        return;
    }
    u = unit_norm(v, len, &m);
    if (u * m > vmax)
        for (i = 0; i < len; ++i) v[i] = (v[i] / m) * (vmax / u);
}

/* Lines 4-5: the reference's velocity and acceleration, given or by backward
 * difference. A difference needs a previous value, so the first period uses zero
 * velocity and the first two use zero acceleration rather than a spike. */
static void ref_derivatives(const hpfc_state *s, const hpfc_ref *ref, double dt,
                            double dref[6], double ddref[6])
{
    int i;
    if (ref->flags & HPFC_REF_HAS_TWIST) {
        for (i = 0; i < 6; ++i) dref[i] = ref->twist[i];
    } else if (s->ref_hist >= 1) {
        for (i = 0; i < 3; ++i) dref[i] = (ref->pose.p[i] - s->ref_prev.p[i]) / dt;
        hpfc_rot_err(ref->pose.R, s->ref_prev.R, &dref[3]);
        for (i = 3; i < 6; ++i) dref[i] /= dt;
    } else {
        for (i = 0; i < 6; ++i) dref[i] = 0.0;
    }
    if (ref->flags & HPFC_REF_HAS_ACCEL) {
        for (i = 0; i < 6; ++i) ddref[i] = ref->accel[i];
    } else if (s->ref_hist >= 2 || (s->ref_hist >= 1 && (ref->flags & HPFC_REF_HAS_TWIST))) {
        for (i = 0; i < 6; ++i) ddref[i] = (dref[i] - s->ref_twist_prev[i]) / dt;
    } else {
        for (i = 0; i < 6; ++i) ddref[i] = 0.0;
    }
}

/* The variants that act on sigma and its rate or grow without bound in phi. */
static int second_order(hpfc_eq_mode m)
{
    return m == HPFC_EQ_QUASI_CONTINUOUS || m == HPFC_EQ_TWISTING ||
           m == HPFC_EQ_SUPER_TWISTING;
}

/* The deceleration that stops a tool moving into a lateral force at Fxy_max + in_brake:
 * with the contact's stiffness k = dFxy/dt / v_n, stopping from v_n within the force
 * left, (F_lim - Fxy) / k, takes v_n^2 k / (2 (F_lim - Fxy)) = v_n dFxy/dt / (2 (F_lim -
 * Fxy)); no stiffness estimate is needed. The sliding mode's own authority (0.8 m/s^2
 * with the defaults) stops a 10 kN/m impact at 50 mm/s only 15 N late (docs/lateral.md).
 * 0 when the tool is not moving into the force or the force is not rising. */
static double impact_brake(const hpfc_params *p, const hpfc_kin *k, const double *qd, int n,
                           double hx, double hy, double Fxy, double dFxy)
{
    double vn = 0.0, left;
    int j;
    for (j = 0; j < n; ++j) vn += (hx * k->Jn[0][j] + hy * k->Jn[1][j]) * qd[j];
    if (!(vn > 0.0 && dFxy > 0.0)) return 0.0;
    left = p->Fxy_max + p->in_brake - Fxy;
    if (!(left > 0.0)) return p->in_brake_max;
    return fmin(vn * dFxy / (2.0 * left), p->in_brake_max);
}

/* Lines 6-10: constraint functions, commutation terms and the level-1 task. */
HPFC_INLINE int level1_task(const hpfc_ctrl *c, hpfc_state *s, const hpfc_input *in,
                            const double F[6], const double dF[6], const hpfc_contact_in *ci,
                            hpfc_output *out, hpfc_mat *A, double *b, const int n)
{
    const double dt = in->dt;
    const int contact = s->contact.mode == HPFC_MODE_CONTACT;
    const hpfc_params *p = &c->params;
    const hpfc_kin *k = &c->work.kin;
    const double ts = p->torque_scale;
    /* Jn rows selected by H_eq: tool-z velocity and the angular rates about tool x, y. */
    static const int jn_row[3] = {2, 3, 4};
    double Fxy, hx = 0.0, hy = 0.0, dFxy = 0.0;
    int i, j, rows = 3;

    out->sigma_eq[0] = F[2] - p->Fz_ref;
    out->sigma_eq[1] = ts * F[3];
    out->sigma_eq[2] = ts * F[4];
    out->dsigma_eq[0] = dF[2];
    out->dsigma_eq[1] = ts * dF[3];
    out->dsigma_eq[2] = ts * dF[4];
    for (i = 0; i < 3; ++i) out->phi_eq[i] = out->sigma_eq[i] + p->K_eq[i] * out->dsigma_eq[i];
    /* Every mode change clears the flag (contact.c); here the force reaching its target does. */
    if (s->contact.touch && out->sigma_eq[0] >= -p->K_ss[0]) s->contact.touch = 0;
    for (i = 0; i < 3; ++i) {
        hpfc_eq_gains g;
        if (!contact) continue;
        /* From the touch until the force is within K_ss of its reference a second-order
         * variant meets a braking transient it was not designed for (twisting overshot to
         * 22 N, super-twisting's sqrt spiked to 6.5 rad/s^2): the bounded first-order law
         * brakes, and the variant takes over near the surface (docs/contact.md). */
        if (s->contact.touch) {
            out->s_eq[i] = tanh(out->phi_eq[i] / p->K_ss[i]);
            continue;
        }
        if (p->eq_mode == HPFC_EQ_SUPER_TWISTING)
            s->st_int[i] = hpfc_st_integrate(s->st_int[i], out->phi_eq[i], dt, p->st_int_max);
        g.K_ss = p->K_ss[i];
        g.K_qc = p->K_qc[i];
        g.K_t = p->K_t;
        g.K_st = p->K_st[i];
        g.st_sat = p->st_sat;
        out->s_eq[i] = hpfc_s_eq(p->eq_mode, &g, out->phi_eq[i], out->sigma_eq[i],
                                 out->dsigma_eq[i], s->st_int[i]);
    }

    Fxy = norm2_safe(F[0], F[1]);
    if (Fxy > p->Fxy_eps) {
        hx = F[0] / Fxy;
        hy = F[1] / Fxy;
        /* Below in_rate_floor the rate term is left out: friction that reverses when the
         * tool stops rebuilds in one period, and that rate alone would read as an
         * obstacle and hold the tool (docs/params.md). */
        if (Fxy >= p->in_rate_floor) dFxy = hx * dF[0] + hy * dF[1];
    }
    out->sigma_in = Fxy - p->Fxy_max;
    out->phi_in = out->sigma_in + p->K_in * dFxy;
    out->in_active = hpfc_pos(out->phi_in) > 0.0;
    out->s_in = out->in_active ? hpfc_s_in(p->in_mode, out->phi_in, p->K_sp) : 0.0;

    A->cols = n;
    /* Out of contact the rows stay the same, so the rank and the null space seen by
     * levels 2 and 3 do not jump at a touch or a lift-off; only their targets change. */
    if (!contact) {
        double v_z = 0.0, w_xy[2] = {0.0, 0.0}, acc[3];
        for (j = 0; j < n; ++j) {
            v_z += k->Jn[2][j] * in->qd[j];
            w_xy[0] += k->Jn[3][j] * in->qd[j];
            w_xy[1] += k->Jn[4][j] * in->qd[j];
        }
        hpfc_contact_targets(&s->contact, p, ci, v_z, w_xy, acc);
        /* the targets are the rows' accelerations, Jn qdd + dJn/dt qd (bias_n: zero
         * unless bias_accel) */
        for (i = 0; i < 3; ++i) b[i] = p->K_eq[i] * (acc[i] - c->work.bias_n[jn_row[i]]);
    }
    for (i = 0; i < 3; ++i) {
        HPFC_UNROLL
        for (j = 0; j < n; ++j) A->a[i][j] = p->K_eq[i] * k->Jn[jn_row[i]][j];
        if (contact) b[i] = -(p->W_eq[i] / p->Ks_eq[i]) * out->s_eq[i] * p->u_plus;
    }
    /* pos(phi_in) multiplies the row: while inactive it would be a zero row, which
     * contributes nothing to the pseudoinverse, so it is left out altogether. */
    if (out->in_active) {
        for (j = 0; j < n; ++j) A->a[3][j] = p->K_in * (hx * k->Jn[0][j] + hy * k->Jn[1][j]);
        b[3] = -(p->W_in / p->Ks_xy) * out->s_in * p->u_plus;
        if (p->in_brake > 0.0) b[3] = fmin(b[3], -p->K_in * impact_brake(p, k, in->qd, n, hx, hy, Fxy, dFxy));
        rows = 4;
    }
    {
        const int cap = n < HPFC_MAT_MAX ? n : HPFC_MAT_MAX;
        out->jl_rows = hpfc_jl_rows(&c->chain, p, in->q, in->qd, cap - rows, A, b, rows,
                                    &out->jl_mask, &out->limit_flags);
        rows += out->jl_rows;
    }
    A->rows = rows;
    return rows;
}

/* The TCP's bias acceleration, dJ/dt qd: the acceleration the joint velocities make
 * without any joint acceleration. The paper leaves it to the switching terms (after
 * eq. 44); with bias_accel the acceleration targets subtract it, so that a fast or
 * turning arm still gets the acceleration it asked for (docs/method.md sec. 2.8). */
static void bias_stage(const hpfc_params *p, const double *qd, hpfc_work *w)
{
    int i;
    if (p->bias_accel != 0.0) {
        hpfc_kin_bias(&w->kin, qd, w->bias, w->bias_n);
        return;
    }
    for (i = 0; i < 6; ++i) w->bias[i] = w->bias_n[i] = 0.0;
}

/* Lines 11-12: the level-2 task on the selected base-frame components. */
HPFC_INLINE int level2_task(const hpfc_ctrl *c, const hpfc_input *in, const double dref[6],
                            const double ddref[6], hpfc_output *out, hpfc_mat *A, double *b,
                            const int n)
{
    const hpfc_params *p = &c->params;
    const hpfc_kin *k = &c->work.kin;
    double e[6];
    int i, j, rows = 0;

    for (i = 0; i < 3; ++i) e[i] = in->ref.pose.p[i] - k->tcp.p[i];
    hpfc_rot_err(in->ref.pose.R, k->tcp.R, &e[3]);
    saturate(e, 3, p->e_pos_max);
    saturate(&e[3], 3, p->e_rot_max);
    for (i = 0; i < 6; ++i) out->err[i] = e[i];
    A->cols = n;
    for (i = 0; i < 6; ++i) {
        double v = 0.0, de;
        if (!(p->track_mask & (1u << i))) continue;
        HPFC_UNROLL
        for (j = 0; j < n; ++j) {
            A->a[rows][j] = k->J[i][j];
            v += k->J[i][j] * in->qd[j];
        }
        de = dref[i] - v;
        b[rows] = ddref[i] - c->work.bias[i] + p->K_Tv * de + p->K_Tp * e[i] +
                  p->u_plus_T * hpfc_sign(de + (p->K_Tp / p->K_Tv) * e[i]);
        ++rows;
    }
    A->rows = rows;
    return rows;
}

/* In contact the tilt rows regulate torques, which appear only once the face has tilted
 * against the surface: on a curved part the tool turns late, by the lag of that loop.
 * The reference's angular acceleration about tool x and y is how fast the surface turns
 * under a path that follows its normal (reference.frame = part); added to the tilt rows'
 * demand, scaled by ff_tilt, the face turns with the surface and the sliding mode
 * corrects the rest. Only a reference that gives its acceleration is planned enough to
 * be followed (a backward difference of a jittery orientation is noise times 1/dt^2),
 * and never beyond the row's own authority in contact, the bound of the out-of-contact
 * targets. A reference of fixed orientation adds nothing (docs/method.md sec. 2.6). */
static void tilt_feedforward(const hpfc_ctrl *c, const hpfc_input *in, const double ddref[6],
                             double *b1)
{
    const hpfc_params *p = &c->params;
    const double(*R)[3] = (const double(*)[3])c->work.kin.tcp.R;
    int i;
    if (!(in->ref.flags & HPFC_REF_HAS_ACCEL)) return;
    for (i = 0; i < 2; ++i) {
        const int r = HPFC_CEQ_A + i;
        const double a = p->ff_tilt * (R[0][i] * ddref[3] + R[1][i] * ddref[4] + R[2][i] * ddref[5]);
        b1[r] += p->K_eq[r] * hpfc_clamp_abs(a, hpfc_tilt_authority(p, r));
    }
}

/* ||A x - b||, A with n columns */
HPFC_INLINE double residual(const hpfc_mat *A, const double *b, const double *x, const int n)
{
    double s2 = 0.0;
    int i, j;
    for (i = 0; i < A->rows; ++i) {
        double r = -b[i];
        HPFC_UNROLL
        for (j = 0; j < n; ++j) r += A->a[i][j] * x[j];
        s2 += r * r;
    }
    return sqrt(s2);
}

/* Line 13: level 3's request for joint i, b_3 = -K_3v qd + K_3p (q0 - q). */
static inline double level3_b(const hpfc_params *p, const hpfc_input *in, int i)
{
    return -p->K_3v * in->qd[i] + p->K_3p * (p->q0[i] - in->q[i]);
}

/* ||qdd - b_3|| for a period whose level 3 does not run: all that level asked is missed.
 * Kept out of line (GCC): it is never on a redundant arm's path, whose code and timing
 * (docs/timing.md) it must not change. */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static double level3_missed(const hpfc_params *p, const hpfc_input *in, const double *qdd,
                            int n)
{
    double s2 = 0.0;
    int i;
    for (i = 0; i < n; ++i) {
        const double d = qdd[i] - level3_b(p, in, i);
        s2 += d * d;
    }
    return sqrt(s2);
}

/* The quantities the step forms from its inputs before it solves: any of them non-finite
 * means an input, finite but extreme, lies outside the range the method is defined on. */
static int level1_finite(const hpfc_output *o, const double F[6], const double dF[6],
                         const double dref[6], const double ddref[6], const double *b, int rows)
{
    double z = hpfc_finite_acc(0.0, F, 6);
    z = hpfc_finite_acc(z, dF, 6);
    z = hpfc_finite_acc(z, dref, 6);
    z = hpfc_finite_acc(z, ddref, 6);
    z = hpfc_finite_acc(z, o->sigma_eq, 3);
    z = hpfc_finite_acc(z, o->dsigma_eq, 3);
    z = hpfc_finite_acc(z, o->phi_eq, 3);
    z = hpfc_finite_acc(z, o->s_eq, 3);
    z += 0.0 * o->sigma_in + 0.0 * o->phi_in;
    z = hpfc_finite_acc(z, b, rows);
    return z == 0.0;
}

/* Line 1 and 6: filtered wrench and its backward difference. */
static void filter_wrench(const hpfc_state *s, const hpfc_params *p, const hpfc_input *in,
                          double F[6], double dF[6])
{
    int i;
    for (i = 0; i < 6; ++i) F[i] = in->wrench[i];
    if (s->started) {
        for (i = 0; i < 6; ++i) F[i] = s->F_filt[i];
        hpfc_lowpass6(F, in->wrench, p->wc_hz, in->dt);
        for (i = 0; i < 6; ++i) dF[i] = (F[i] - s->F_filt[i]) / in->dt;
    } else {
        for (i = 0; i < 6; ++i) dF[i] = 0.0;
    }
}

/* A period refused after the contact machine and the integrals advanced: they go back
 * to what they were, and nothing else of the state was written yet. */
static hpfc_status refuse(hpfc_ctrl *c, hpfc_output *out, hpfc_status st)
{
    int i;
    c->state.contact = c->work.saved.contact;
    for (i = 0; i < 3; ++i) c->state.st_int[i] = c->work.saved.st_int[i];
    return finish(out, st);
}

/* The commit of a period known good, line 21: the values the next period differentiates
 * against. */
static void commit(hpfc_state *s, const hpfc_input *in, const double F[6],
                   const double dref[6])
{
    int i;
    for (i = 0; i < 6; ++i) s->F_filt[i] = F[i];
    s->ref_prev = in->ref.pose;
    for (i = 0; i < 6; ++i) s->ref_twist_prev[i] = dref[i];
    if (s->ref_hist < 2) s->ref_hist++;
    s->started = 1;
}

static void level_tol(const hpfc_params *p, hpfc_pinv_tol *tol)
{
    tol->rtol = p->pinv_rtol;
    tol->atol = p->pinv_atol;
}

/* Lines 15-16: the first rows rows of level 1 (w->A1, b1) as one level, from N_0 = I.
 * Sec. 4.6.3: without full row rank the force constraints cannot be guaranteed and the
 * step stops (HPFC_E_RANK_LOSS), so a partial level 1 is not worth computing. */
HPFC_INLINE hpfc_status level1_solve(hpfc_ctrl *c, const double *b1, int rows,
                                     hpfc_nullspace *ns, double *qdd, hpfc_output *out,
                                     const int n)
{
    hpfc_work *w = &c->work;
    hpfc_pinv_tol tol;
    hpfc_status st;
    int i;
    level_tol(&c->params, &tol);
    HPFC_UNROLL
    for (i = 0; i < n; ++i) qdd[i] = 0.0;
    (void)hpfc_nullspace_init(ns, n);
    w->A1.rows = rows;
    st = hpfc_level_add(ns, &w->A1, b1, &tol, qdd, &w->svd, &out->rank1, &out->factor[0],
                        HPFC_LEVEL_WHOLE);
    if (st != HPFC_OK) return st;
    return out->rank1 < rows ? HPFC_E_RANK_LOSS : HPFC_OK;
}

/* Rows from..to of level 1, the joint-limit rows judged for release, added to it in the
 * null space of the others: the same qdd and N_1 as one level of them all, which are
 * solved only when the rows are kept (docs/method.md sec. 2.7). */
static hpfc_status level1_judged(hpfc_ctrl *c, const double *b1, int from, int to,
                                 hpfc_nullspace *ns, double *qdd, hpfc_output *out)
{
    hpfc_work *w = &c->work;
    hpfc_pinv_tol tol;
    hpfc_status st;
    int r, j, rank;
    level_tol(&c->params, &tol);
    w->Ajl.rows = to - from;
    w->Ajl.cols = c->chain.n;
    for (r = from; r < to; ++r) {
        for (j = 0; j < c->chain.n; ++j) w->Ajl.a[r - from][j] = w->A1.a[r][j];
        w->bjl[r - from] = b1[r];
    }
    st = hpfc_level_add(ns, &w->Ajl, w->bjl, &tol, qdd, &w->svd, &rank, NULL, HPFC_LEVEL_WHOLE);
    if (st != HPFC_OK) return st;
    out->rank1 += rank;
    return rank < to - from ? HPFC_E_RANK_LOSS : HPFC_OK;
}

/* Lines 17-19 after level 1 (qdd, ns; w->A, w->b hold level 2): the three levels'
 * shares of the command, before the limits. */
HPFC_INLINE hpfc_status levels23(hpfc_ctrl *c, const hpfc_input *in, hpfc_nullspace *ns,
                                 double *qdd, double share[3][HPFC_MAX_DOF], hpfc_output *out,
                                 const int n)
{
    hpfc_work *w = &c->work;
    const hpfc_params *p = &c->params;
    hpfc_pinv_tol tol;
    double r3[HPFC_MAX_DOF];
    int i;

    level_tol(p, &tol);
    HPFC_UNROLL
    for (i = 0; i < n; ++i) {
        share[0][i] = qdd[i];
        share[1][i] = share[2][i] = 0.0;
    }
    if (w->A.rows > 0) {
        const hpfc_level_damping damp = {p->dls_eps, p->dls_lambda};
        const hpfc_status st = hpfc_level_add_damped(ns, &w->A, w->b, &tol, &damp, qdd, &w->svd,
                                                     &out->rank2, &out->factor[1], 0);
        if (st != HPFC_OK) return st;
        out->res[1] = residual(&w->A, w->b, qdd, n);
        HPFC_UNROLL
        for (i = 0; i < n; ++i) share[1][i] = qdd[i] - share[0][i];
    }

    /* Lines 13-14 and 19: level 3, A_3 = I, so pinv(A_3 N_2) = N_2 (a projector). It acts
     * where the arm has joints beyond the components the levels above ask for: always on
     * a redundant arm (n > 6, the paper), and on a shorter one only when rows1 + rows2 < n
     * (level 2 tracks fewer components). Otherwise whatever N_2 leaves is a direction the
     * rank rule dropped from a near-singular level 2, which still moves the components
     * level 2 tracks: a home pull there would drag them where level 2 no longer corrects
     * (docs/method.md sec. 2.9). Either way res3 says what level 3 missed. The row counts
     * are read back from where levels 1 and 2 left them (w->A holds level 2): held in
     * registers across level 2 they cost the redundant arm's path instructions. */
    if (n > 6 || out->rows1 + w->A.rows < n) {
        double b3[HPFC_MAX_DOF], s2 = 0.0;
        /* never read past n; written for the compiler, which cannot bound a runtime n
         * through the unrolled loops (the full-size arm's constant n removes this) */
        if (n != HPFC_MAX_DOF)
            for (i = 0; i < HPFC_MAX_DOF; ++i) b3[i] = 0.0;
        HPFC_UNROLL
        for (i = 0; i < n; ++i) {
            b3[i] = level3_b(p, in, i);
            r3[i] = b3[i] - qdd[i];
        }
        hpfc_nullspace_project(ns, r3, r3);
        HPFC_UNROLL
        for (i = 0; i < n; ++i) {
            qdd[i] += r3[i];
            share[2][i] = r3[i];
            s2 += (qdd[i] - b3[i]) * (qdd[i] - b3[i]);
        }
        out->rank3 = n - ns->k;
        out->res[2] = out->res3 = sqrt(s2);
    } else {
        /* Level 3 gets nothing: qdd_c is levels 1-2 alone (res[2] stays 0: the level is
         * absent, as before). */
        out->res3 = level3_missed(p, in, qdd, n);
    }
    return HPFC_OK;
}

/* A_r x for row r of level 1 */
static double row_dot(const hpfc_mat *A1, int r, const double *x, int n)
{
    double a = 0.0;
    int j;
    for (j = 0; j < n; ++j) a += A1->a[r][j] * x[j];
    return a;
}

/* The joint-limit rows of joints at rest in their zones to the end of level 1; returns
 * where they start. A row is K_jl side e_i', so A_r qd <= rest = K_jl K_sj is a joint
 * moving towards its limit slower than K_sj per second (0.02 rad/s). */
static int jl_candidates(hpfc_mat *A1, double *b1, int base, int rows1, const double *qd,
                         double rest, int n)
{
    int r, j, keep = rows1;
    for (r = rows1 - 1; r >= base; --r) {
        if (!(row_dot(A1, r, qd, n) <= rest)) continue;
        if (r != --keep) {
            double t;
            for (j = 0; j < n; ++j) {
                t = A1->a[r][j];
                A1->a[r][j] = A1->a[keep][j];
                A1->a[keep][j] = t;
            }
            t = b1[r];
            b1[r] = b1[keep];
            b1[keep] = t;
        }
    }
    return keep;
}

/* Lines 7-19: levels 1-3. A joint-limit row stays only while the tasks push its joint
 * into the limit: with the row of every joint whose phi >= 0 a joint could never leave a
 * limit it rests on (phi = 0 asks for qdd = 0), and the arm, one joint short, contorts
 * itself to follow a path that the joint, free, reaches again. The rows of joints at rest
 * in their zones are judged: levels 2 and 3 are solved first without them, and if that
 * command moves every one of those joints off its limit at least as fast as its row asks
 * (A_r qdd <= b_r) they are released; otherwise they join level 1 (in the null space of
 * its other rows, from the same factorisation) and levels 2 and 3 are solved again. A
 * joint still braking towards its limit keeps its row unjudged. So every joint in its
 * zone follows its row or moves off faster (docs/joint-limits.md). HPFC_E_RANK_LOSS when
 * level 1 loses rank (the caller still commits); any other error refuses the period. */
HPFC_INLINE hpfc_status solve_stage(hpfc_ctrl *c, const hpfc_input *in, double *b1, int rows1,
                                    const double dref[6], const double ddref[6],
                                    hpfc_output *out, double *qdd,
                                    double share[3][HPFC_MAX_DOF], const int n)
{
    hpfc_work *w = &c->work;
    hpfc_status st;
    int r, j, rows2, keep, met = 1;

    keep = out->jl_rows == 0 ? rows1
                             : jl_candidates(&w->A1, b1, rows1 - out->jl_rows, rows1, in->qd,
                                             c->params.K_jl * c->params.K_sj, n);
    out->rows1 = keep;
    st = level1_solve(c, b1, keep, &w->ns, qdd, out, n);
    if (st == HPFC_E_RANK_LOSS) out->rows1 = rows1; /* the level as it was asked */
    if (st != HPFC_OK) return st;

    /* Lines 11-12: level 2's rows, the same with or without the judged rows */
    rows2 = level2_task(c, in, dref, ddref, out, &w->A, w->b, n);
    if (!(hpfc_finite_acc(hpfc_finite_acc(0.0, out->err, 6), w->b, rows2) == 0.0))
        return HPFC_E_RANGE;
    if (keep == rows1) {
        out->res[0] = residual(&w->A1, b1, qdd, n);
        return levels23(c, in, &w->ns, qdd, share, out, n);
    }

    w->ns1 = w->ns;
    for (j = 0; j < n; ++j) w->qdd1[j] = qdd[j];
    st = levels23(c, in, &w->ns, qdd, share, out, n);
    if (st != HPFC_OK) return st;
    for (r = keep; r < rows1; ++r) met &= row_dot(&w->A1, r, qdd, n) <= b1[r];
    if (met) {
        /* level 1's residual without the released rows (A1.rows = keep), from its own
         * command: only now is it known to be the period's */
        out->res[0] = residual(&w->A1, b1, w->qdd1, n);
        for (r = keep; r < rows1; ++r)
            for (j = 0; j < n; ++j)
                if (w->A1.a[r][j] != 0.0) out->jl_mask &= ~(1u << j);
        out->jl_rows -= rows1 - keep;
        return HPFC_OK;
    }
    for (j = 0; j < n; ++j) qdd[j] = w->qdd1[j];
    st = level1_judged(c, b1, keep, rows1, &w->ns1, qdd, out);
    if (st != HPFC_OK) return st;
    out->rows1 = rows1;
    w->A1.rows = rows1;
    out->res[0] = residual(&w->A1, b1, qdd, n);
    return levels23(c, in, &w->ns1, qdd, share, out, n);
}

/* The period for an arm of n joints (checked by check_ctx), n a compile-time constant for
 * the full-size arm, so that the per-joint loops of the stages inlined here unroll. */
HPFC_INLINE hpfc_status step_n(hpfc_ctrl *c, const hpfc_input *in, hpfc_output *out,
                               const int n)
{
    hpfc_work *w;
    hpfc_state *s;
    const hpfc_params *p;
    double F[6], dF[6], dref[6], ddref[6], qdd[HPFC_MAX_DOF];
    double b1[HPFC_MAT_MAX], share[3][HPFC_MAX_DOF];
    hpfc_contact_in ci;
    hpfc_status st;
    int i, rows1;

    st = check_input(c, in, n);
    if (st != HPFC_OK) return finish(out, st);

    w = &c->work;
    p = &c->params;
    /* Until the commit only the contact machine and the integrals change, and a refusal
     * puts them back. */
    s = &c->state;
    w->saved.contact = s->contact;
    for (i = 0; i < 3; ++i) w->saved.st_int[i] = s->st_int[i];

    filter_wrench(s, p, in, F, dF);
    for (i = 0; i < 6; ++i) out->wrench_f[i] = F[i];

    /* Lines 2-3: the chain is current and q finite (checked above). */
    hpfc_kin_stage(&c->chain, in->q, &w->kin);
    out->tcp = w->kin.tcp;
    bias_stage(p, in->qd, w);

    /* Lines 4-5. */
    ref_derivatives(s, &in->ref, in->dt, dref, ddref);

    /* The mode decides what level 1 regulates; a touch restarts the integrals. */
    ci.Fz = F[2];
    ci.tcp = &w->kin.tcp;
    ci.ref = &in->ref.pose;
    ci.dt = in->dt;
    ci.first = !s->started;
    out->events = hpfc_contact_update(&s->contact, p, &ci);
    out->mode = s->contact.mode;
    if (out->events & HPFC_EV_CONTACT) {
        for (i = 0; i < 3; ++i) s->st_int[i] = 0.0;
        s->contact.touch = second_order(p->eq_mode);
    }

    /* Lines 7-10 and 15-16: level 1. */
    rows1 = level1_task(c, s, in, F, dF, &ci, out, &w->A1, b1, n);
    if (s->contact.mode == HPFC_MODE_CONTACT) tilt_feedforward(c, in, ddref, b1);
    out->rows1 = rows1;
    if (!level1_finite(out, F, dF, dref, ddref, b1, rows1)) return refuse(c, out, HPFC_E_RANGE);
    st = solve_stage(c, in, b1, rows1, dref, ddref, out, qdd, share, n);
    /* A rank loss, whose measurement was valid, still commits, so the next period's
     * differences are consistent. */
    if (st == HPFC_E_RANK_LOSS) {
        commit(s, in, F, dref);
        return finish(out, HPFC_E_RANK_LOSS);
    }
    if (st != HPFC_OK) return refuse(c, out, st);

    /* Velocity and acceleration limits: the lowest level gives way first. When level 1
     * alone does not fit, its constraints cannot be held: stop, as for a rank loss,
     * rather than send a clamped command that no longer keeps them. */
    hpfc_limit_scale(&c->chain, p, in->qd, in->dt, (const double(*)[HPFC_MAX_DOF])w->kin.J,
                     (const double(*)[HPFC_MAX_DOF])share, qdd, out->alpha, &out->limit_flags);
    /* Validated parameters and checked inputs keep this finite; should anything still
     * overflow, the joints see zero and the state stays as it was. */
    if (!hpfc_all_finite(qdd, n)) return refuse(c, out, HPFC_E_RANGE);
    commit(s, in, F, dref);
    if (out->limit_flags & (HPFC_LIM_LEVEL1 | HPFC_LIM_TCP_LEVEL1)) return finish(out, HPFC_E_LIMIT);
    for (i = 0; i < n; ++i) out->qdd_c[i] = qdd[i];
    c->state.steps++;
    return HPFC_OK;
}

hpfc_status hpfc_step(hpfc_ctrl *c, const hpfc_input *in, hpfc_output *out)
{
    hpfc_status st;
    if (out == NULL) return HPFC_E_NULL;
    zero_output(out, HPFC_OK);
    if (c == NULL || in == NULL) return finish(out, HPFC_E_NULL);
    if (!c->ready) return finish(out, HPFC_E_NOT_INIT);
    st = check_ctx(c);
    if (st != HPFC_OK) return finish(out, st);
    return c->chain.n == HPFC_MAX_DOF ? step_n(c, in, out, HPFC_MAX_DOF)
                                      : step_n(c, in, out, c->chain.n);
}

int hpfc_output_sv(const hpfc_output *out, int level, double s[HPFC_MAT_MAX])
{
    if (s == NULL) return -1;
    if (out == NULL || (level != 1 && level != 2)) return hpfc_level_values(NULL, s); /* zeroes s */
    return hpfc_level_values(&out->factor[level - 1], s);
}
