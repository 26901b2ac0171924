/* Command guard: limits and the controlled stop. Pure arithmetic, no clock. */
#include "safety.h"

#include <math.h>
#include <string.h>

int hpfc_limits_check(const hpfc_limits *lim)
{
    int i;
    if (!lim || lim->n < 1 || lim->n > HPFC_MAX_DOF) return -1;
    if (!isfinite(lim->stop_time_s) || lim->stop_time_s <= 0.0) return -1;
    for (i = 0; i < lim->n; ++i)
        if (!isfinite(lim->v_max[i]) || lim->v_max[i] <= 0.0 || !isfinite(lim->a_max[i]) ||
            lim->a_max[i] <= 0.0)
            return -1;
    return 0;
}

int hpfc_guard_init(hpfc_guard *g, const hpfc_limits *lim, const double *q)
{
    hpfc_limits l;
    int i;
    if (!g || hpfc_limits_check(lim)) return -1;
    l = *lim; /* lim may point into g (re-initialisation at the first joint state) */
    memset(g, 0, sizeof *g);
    g->lim = l;
    g->q_valid = 1;
    for (i = 0; i < l.n; ++i) {
        g->q[i] = q ? q[i] : 0.0;
        if (!isfinite(g->q[i])) {
            g->q[i] = 0.0;
            g->q_valid = 0;
        }
    }
    return 0;
}

void hpfc_guard_stop(hpfc_guard *g)
{
    int i;
    if (g->stopping) return;
    g->stopping = 1;
    g->stop_t = 0.0;
    for (i = 0; i < g->lim.n; ++i) g->v_stop0[i] = g->v[i];
}

void hpfc_guard_stop_fast(hpfc_guard *g)
{
    hpfc_guard_stop(g); /* keeps stop_t and v_stop0 of a ramp already under way */
    g->fast = 1;
}

static double clamp(double x, double lo, double hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

void hpfc_guard_step(hpfc_guard *g, const double *qdd, double dt, hpfc_guard_out *out)
{
    const int n = g->lim.n;
    int i;
    out->flags = 0;
    /* Integrating over a period of 1e308 s, or -1 s, makes q infinite or runs it
     * backwards: such a clock is a fault, and the output holds while the stop starts. */
    if (dt != 0.0 && !(dt > 0.0 && dt <= HPFC_GUARD_DT_MAX)) {
        out->flags |= HPFC_GUARD_BAD_DT;
        hpfc_guard_stop(g);
        dt = 0.0;
    }
    if (!g->stopping) {
        int ok = qdd != NULL;
        for (i = 0; ok && i < n; ++i)
            if (!isfinite(qdd[i])) ok = 0;
        if (!ok) {
            out->flags |= HPFC_GUARD_NONFINITE;
            hpfc_guard_stop(g);
        }
    }
    if (g->stopping) {
        g->stop_t += dt;
        out->flags |= HPFC_GUARD_STOPPING;
        if (g->fast) out->flags |= HPFC_GUARD_FAST;
        for (i = 0; i < n; ++i) {
            double dv;
            if (g->fast) {
                /* fast stop: towards zero at a_max, the last step only what is left */
                dv = clamp(-g->v[i], -g->lim.a_max[i] * dt, g->lim.a_max[i] * dt);
            } else {
                /* Linear ramp from the command at the stop to zero over stop_time, never
                 * faster than a_max allows (a_max wins: stopping must not jerk the arm
                 * either). */
                double target = g->v_stop0[i] * fmax(0.0, 1.0 - g->stop_t / g->lim.stop_time_s);
                dv = clamp(target - g->v[i], -g->lim.a_max[i] * dt, g->lim.a_max[i] * dt);
            }
            g->v[i] = (fabs(g->v[i] + dv) < 1e-12) ? 0.0 : g->v[i] + dv;
        }
        {
            int all0 = 1;
            for (i = 0; i < n; ++i)
                if (g->v[i] != 0.0) all0 = 0;
            if (all0) out->flags |= HPFC_GUARD_STOPPED;
        }
    } else if (qdd != NULL) { /* always: a NULL qdd has started the stop above */
        for (i = 0; i < n; ++i) {
            double dv = qdd[i] * dt, lim_dv = g->lim.a_max[i] * dt, v;
            if (dv > lim_dv || dv < -lim_dv) {
                dv = clamp(dv, -lim_dv, lim_dv);
                out->flags |= HPFC_GUARD_ACC_CLAMP;
            }
            v = g->v[i] + dv;
            if (v > g->lim.v_max[i] || v < -g->lim.v_max[i]) {
                v = clamp(v, -g->lim.v_max[i], g->lim.v_max[i]);
                out->flags |= HPFC_GUARD_VEL_CLAMP;
            }
            g->v[i] = v;
        }
    }
    for (i = 0; i < n; ++i) {
        g->q[i] += g->v[i] * dt;
        out->v[i] = g->v[i];
        out->q[i] = g->q[i];
    }
    for (i = n; i < HPFC_MAX_DOF; ++i) out->v[i] = out->q[i] = 0.0;
}
