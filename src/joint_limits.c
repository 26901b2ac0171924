/* Joint position limits as level-1 one-sided sliding-mode rows and the priority-
 * preserving scaling of the command to the velocity and acceleration limits
 * (limits_stage.h). Not in the paper, which keeps the arm far from its limits. */
#include "limits_stage.h"

#include "commutation.h"
#include "inline.h"

#include <math.h>
#include <stddef.h>

/* hpfc_jl_rows for n joints, a compile-time constant for the full-size arm (its loop
 * over the joints unrolls) */
HPFC_INLINE int jl_rows_n(const hpfc_chain *ch, const hpfc_params *p, const double *q,
                          const double *qd, int room, hpfc_mat *A, double *b, int row0,
                          unsigned *mask, unsigned *flags, const int n)
{
    double phi[HPFC_MAX_DOF], side[HPFC_MAX_DOF];
    int used[HPFC_MAX_DOF];
    int i, j, r, cand = 0, added = 0;

    *mask = 0;
    if (p->u_jl <= 0.0) return 0;
    /* never read past n; written for the compiler, which cannot bound a runtime n through
     * the unrolled loop (the full-size arm's constant n removes this) */
    if (n != HPFC_MAX_DOF)
        for (i = 0; i < HPFC_MAX_DOF; ++i) {
            phi[i] = side[i] = 0.0;
            used[i] = 1;
        }
    HPFC_UNROLL
    for (i = 0; i < n; ++i) {
        const double up = q[i] - (ch->joint[i].upper - p->jl_margin) + p->K_jl * qd[i];
        const double lo = (ch->joint[i].lower + p->jl_margin) - q[i] - p->K_jl * qd[i];
        used[i] = 0;
        /* Only one side can be the nearer; the margin check keeps lower < upper zones. */
        if (up >= lo) {
            phi[i] = up;
            side[i] = 1.0;
        } else {
            phi[i] = lo;
            side[i] = -1.0;
        }
        if (phi[i] >= 0.0) ++cand;
    }
    for (r = 0; r < room && r < cand; ++r) {
        int best = -1;
        for (i = 0; i < n; ++i)
            if (!used[i] && phi[i] >= 0.0 && (best < 0 || phi[i] > phi[best])) best = i;
        if (best < 0) break;
        used[best] = 1;
        for (j = 0; j < n; ++j) A->a[row0 + added][j] = 0.0;
        /* d(phi)/d(qdd) = side K_jl: the same "gradient times K" row as eq. 25's. */
        A->a[row0 + added][best] = side[best] * p->K_jl;
        b[row0 + added] = -p->u_jl * hpfc_s_in(p->in_mode, phi[best], p->K_sj);
        *mask |= 1u << best;
        ++added;
    }
    if (added < cand) *flags |= HPFC_LIM_ROWS_FULL;
    return added;
}

int hpfc_jl_rows(const hpfc_chain *ch, const hpfc_params *p, const double *q,
                 const double *qd, int room, hpfc_mat *A, double *b, int row0,
                 unsigned *mask, unsigned *flags)
{
    return ch->n == HPFC_MAX_DOF
               ? jl_rows_n(ch, p, q, qd, room, A, b, row0, mask, flags, HPFC_MAX_DOF)
               : jl_rows_n(ch, p, q, qd, room, A, b, row0, mask, flags, ch->n);
}

/* Largest a in [0, 1] with lo <= x + a d <= hi, given lo <= x <= hi; when x is already
 * outside, d may only move it back (a = 0 if it would not). A bound counts as met to
 * FIT_TOL (1 + |bound|), as the final TCP check does: a share whose component along
 * a bound it already sits on is round-off (a few 1e-17) then keeps a = 1 whatever that
 * round-off's sign, instead of flipping between 0 and 1 on the last bit. A joint it
 * leaves past the bound by that much is pulled back onto it afterwards. */
#define FIT_TOL 1e-12

static double fit(double x, double d, double lo, double hi)
{
    const double thi = hi + FIT_TOL * (1.0 + fabs(hi)), tlo = lo - FIT_TOL * (1.0 + fabs(lo));
    double a = 1.0;
    if (d > 0.0) {
        if (x > thi) return 0.0;
        if (x + d > thi) a = (hi - x) / d;
    } else if (d < 0.0) {
        if (x < tlo) return 0.0;
        if (x + d < tlo) a = (lo - x) / d;
    }
    return a < 0.0 ? 0.0 : (a > 1.0 ? 1.0 : a);
}

/* *x into [lo, hi]; 1 if it had to be moved */
static int clamp(double *x, double lo, double hi)
{
    if (*x > hi) {
        *x = hi;
        return 1;
    }
    if (*x < lo) {
        *x = lo;
        return 1;
    }
    return 0;
}

HPFC_INLINE double dot(const double *a, const double *b, const int n)
{
    double s = 0.0;
    int i;
    HPFC_UNROLL
    for (i = 0; i < n; ++i) s += a[i] * b[i];
    return s;
}

/* hpfc_limit_scale for n joints, n a compile-time constant for the full-size arm so that
 * its per-joint loops unroll */
HPFC_INLINE void limit_scale_n(const hpfc_chain *ch, const hpfc_params *p, const double *qd,
                               double dt, const double J[6][HPFC_MAX_DOF],
                               const double share[3][HPFC_MAX_DOF], double *qdd,
                               double alpha[3], unsigned *flags, const int n)
{
    /* joint i: lo[i] <= qdd_i <= hi[i]; TCP axis k: tlo[k] <= J_k . qdd <= thi[k] */
    double lo[HPFC_MAX_DOF], hi[HPFC_MAX_DOF], tlo[3], thi[3];
    double x1[HPFC_MAX_DOF];  /* levels 1+2 unscaled; qdd holds 1+2+3 */
    double js[3][3];          /* J_k . share[l] */
    const int tcp = J != NULL && p->v_tcp_max > 0.0;
    int i, k, l, fits = 1;

    alpha[0] = alpha[1] = alpha[2] = 1.0;
    /* A shorter arm's entries past n are never read; set, so that the compiler, which
     * cannot bound a runtime n through the unrolled loops, sees them written (the
     * full-size arm's constant n removes this). */
    if (n != HPFC_MAX_DOF)
        for (i = 0; i < HPFC_MAX_DOF; ++i) lo[i] = hi[i] = x1[i] = 0.0;
    if (p->vel_ratio <= 0.0) {
        HPFC_UNROLL
        for (i = 0; i < n; ++i) qdd[i] = share[0][i] + share[1][i] + share[2][i];
        return;
    }
    HPFC_UNROLL
    for (i = 0; i < n; ++i) {
        const double a = ch->joint[i].acc_max > 0.0 ? ch->joint[i].acc_max : p->qdd_max;
        const double v = p->vel_ratio * ch->joint[i].vel_max;
        const double x0 = share[0][i];
        x1[i] = x0 + share[1][i];
        qdd[i] = x1[i] + share[2][i];
        lo[i] = (-v - qd[i]) / dt;
        hi[i] = (v - qd[i]) / dt;
        if (lo[i] < -a) lo[i] = -a;
        if (hi[i] > a) hi[i] = a;
        /* Already faster than allowed by more than a dt: the most braking there is. */
        if (lo[i] > hi[i]) lo[i] = hi[i] = qd[i] > 0.0 ? -a : a;
        /* Level 1, levels 1+2 and the sum, bit for bit the values the scaling below
         * tests: all inside means every fit() there gives 1 and nothing is clamped.
         * A NaN fails the test and takes the long way. */
        if (!(x0 >= lo[i] && x0 <= hi[i] && x1[i] >= lo[i] && x1[i] <= hi[i] &&
              qdd[i] >= lo[i] && qdd[i] <= hi[i]))
            fits = 0;
    }
    /* The TCP speed along each base axis: whatever the levels ask, a runaway (a
     * singularity, a reference out of reach) moves the tool no faster than this. One
     * pass over each Jacobian row gives the dots of the shares and of the partial sums,
     * each summed in the order of dot() so that the test below sees the bits the
     * scaling would. */
    if (tcp)
        for (k = 0; k < 3; ++k) {
            double v = 0.0, s0 = 0.0, s1 = 0.0, s2 = 0.0, t1 = 0.0, t2 = 0.0, lk, hk;
            HPFC_UNROLL
            for (i = 0; i < n; ++i) {
                const double j = J[k][i];
                v += j * qd[i];
                s0 += j * share[0][i];
                s1 += j * share[1][i];
                s2 += j * share[2][i];
                t1 += j * x1[i];
                t2 += j * qdd[i];
            }
            lk = tlo[k] = (-p->v_tcp_max - v) / dt;
            hk = thi[k] = (p->v_tcp_max - v) / dt;
            js[k][0] = s0;
            js[k][1] = s1;
            js[k][2] = s2;
            /* what fit() tests for levels 2 and 3 (x and x + d) and the final check */
            s1 += s0;
            s2 += t1;
            if (!(s0 >= lk && s0 <= hk && s1 >= lk && s1 <= hk && t1 >= lk && t1 <= hk &&
                  s2 >= lk && s2 <= hk && t2 >= lk && t2 <= hk))
                fits = 0;
        }
    /* The common case: the unscaled sum and its partial sums fit every bound, so the
     * scaling would return the sum unchanged with every factor 1. */
    if (fits) return;
    /* Level 1 first at full size, then the shares of levels 2 and 3 as far as they fit:
     * every share lies in the null space of the levels above, so scaling one never
     * disturbs a higher level. */
    for (i = 0; i < n; ++i) qdd[i] = share[0][i];
    for (l = 1; l < 3; ++l) {
        double a = 1.0;
        /* fit() gives 1 unless x + d leaves the bounds (x + d >= x for d > 0, so an x
         * already outside is caught too): only those joints need the call */
        for (i = 0; i < n; ++i) {
            const double x = qdd[i], d = share[l][i];
            if (d > 0.0 ? x + d > hi[i] : d < 0.0 && x + d < lo[i]) {
                const double ai = fit(x, d, lo[i], hi[i]);
                if (ai < a) a = ai;
            }
        }
        if (tcp)
            for (k = 0; k < 3 && a > 0.0; ++k) {
                const double ai = fit(dot(J[k], qdd, n), js[k][l], tlo[k], thi[k]);
                if (ai < a) a = ai;
            }
        alpha[l] = a;
        if (a < 1.0) *flags |= l == 1 ? HPFC_LIM_SCALED_2 : HPFC_LIM_SCALED_3;
        if (a > 0.0)
            for (i = 0; i < n; ++i) {
                const double x = qdd[i];
                qdd[i] += a * share[l][i];
                /* A joint inside stays inside in exact arithmetic (a <= its fit()), but
                 * x + a d lands up to an ulp past the bound it was scaled to: that
                 * rounding is taken off here, or the clamp below would blame level 1
                 * (and hpfc_step stop) for a level 1 that fits. */
                if (x >= lo[i] && x <= hi[i]) (void)clamp(&qdd[i], lo[i], hi[i]);
            }
    }
    /* Only level 1 itself can still be out of bounds: clamp a joint and say so; a TCP
     * bound level 1 alone breaks is reported (a Cartesian clamp would break its rows). */
    for (i = 0; i < n; ++i)
        if (clamp(&qdd[i], lo[i], hi[i])) *flags |= HPFC_LIM_LEVEL1;
    if (tcp)
        for (k = 0; k < 3; ++k) {
            const double x = dot(J[k], qdd, n);
            if (x > thi[k] + FIT_TOL * (1.0 + fabs(thi[k])) ||
                x < tlo[k] - FIT_TOL * (1.0 + fabs(tlo[k])))
                *flags |= HPFC_LIM_TCP_LEVEL1;
        }
}

void hpfc_limit_scale(const hpfc_chain *ch, const hpfc_params *p, const double *qd,
                      double dt, const double J[6][HPFC_MAX_DOF],
                      const double share[3][HPFC_MAX_DOF], double *qdd, double alpha[3],
                      unsigned *flags)
{
    if (ch->n == HPFC_MAX_DOF)
        limit_scale_n(ch, p, qd, dt, J, share, qdd, alpha, flags, HPFC_MAX_DOF);
    else
        limit_scale_n(ch, p, qd, dt, J, share, qdd, alpha, flags, ch->n);
}
