/* The contact supervisor's policy (hpfc/supervisor.h): one decision per window, each
 * judged on samples taken at the gain it left, inside the configured bounds. */
#include "hpfc/supervisor.h"

#include <math.h>
#include <stddef.h>

#include "finite.h"

int hpfc_sup_window(double t_window, double Ts)
{
    double w;
    if (!hpfc_is_finite(t_window) || !hpfc_is_finite(Ts) || !(Ts > 0.0) || !(t_window > 0.0))
        return 0;
    w = floor(t_window / Ts + 0.5);
    return w > (double)HPFC_CHATTER_W_MAX ? HPFC_CHATTER_W_MAX : (int)w;
}

hpfc_status hpfc_sup_init(hpfc_sup *s, const hpfc_ctrl *c)
{
    const hpfc_params *p;
    hpfc_status st;
    if (s == NULL || c == NULL) return HPFC_E_NULL;
    s->ready = 0;
    if (!c->ready) return HPFC_E_NOT_INIT;
    p = &c->params;
    if (p->sup_enable != 1.0) return HPFC_E_PARAM;
    st = hpfc_chatter_init(&s->win, hpfc_sup_window(p->sup_t_window, p->Ts), p->Ts, p->sup_f_lo,
                           p->sup_f_hi);
    if (st != HPFC_OK) return HPFC_E_PARAM;
    s->Ts = p->Ts;
    s->u_plus_base = p->u_plus;
    s->scale = 1.0;
    s->index = 0.0;
    s->judged = 0;
    s->t_over = s->t_calm = s->t_blank = s->t_severe = 0.0;
    s->recover_mult = 1.0;
    s->events = 0u;
    s->lowered = s->raised = 0;
    s->last_raise = 0;
    s->min_scale = 1.0;
    s->ready = 1;
    return HPFC_OK;
}

/* u_plus = scale u_plus_base. A lower u_plus than a validated one keeps every product
 * bound (they bound from above) and a raise never passes the base, so this cannot fail
 * on parameters hpfc_init accepted; it still goes through the one setter. */
static hpfc_status apply(hpfc_sup *s, hpfc_ctrl *c, double scale)
{
    hpfc_params p = c->params;
    hpfc_status st;
    p.u_plus = s->u_plus_base * scale;
    st = hpfc_set_params(c, &p, NULL);
    if (st != HPFC_OK) return st;
    s->scale = scale;
    if (scale < s->min_scale) s->min_scale = scale;
    /* the window then holds samples of the old gain: judge the new one on its own */
    s->t_blank = c->params.sup_t_window;
    s->t_over = s->t_calm = s->t_severe = 0.0;
    return HPFC_OK;
}

hpfc_status hpfc_sup_step(hpfc_sup *s, hpfc_ctrl *c, const hpfc_output *out)
{
    const hpfc_params *p;
    double x;
    if (s == NULL || c == NULL || out == NULL) return HPFC_E_NULL;
    if (!s->ready || !c->ready) return HPFC_E_NOT_INIT;
    p = &c->params;
    x = out->phi_eq[HPFC_CEQ_Z];
    if (!hpfc_is_finite(x)) return HPFC_E_NONFINITE;
    s->events = 0u;
    s->index = hpfc_chatter_push(&s->win, x);
    s->judged = 0;
    if (s->t_blank > 0.0) s->t_blank -= s->Ts;
    /* Only a contact is judged: phi_z in free air is the constant -Fz_ref, and the
     * touch's step reads below the threshold by the window's length (docs/supervisor.md). */
    if (out->mode != HPFC_MODE_CONTACT) {
        s->t_over = s->t_calm = s->t_severe = 0.0;
        return HPFC_OK;
    }
    /* An oscillation this large is no matter of the gain (docs/supervisor.md: a 1 MN/m
     * part at a quarter of u_plus): stop at once, blanked or not. */
    s->t_severe = p->sup_stop_index > 0.0 && s->index > p->sup_stop_index ? s->t_severe + s->Ts : 0.0;
    if (p->sup_stop_index > 0.0 && s->t_severe >= p->sup_t_hold - 0.5 * s->Ts) {
        s->events |= HPFC_SUP_EV_STOP;
        return HPFC_E_OSCILLATION;
    }
    if (s->t_blank > 0.5 * s->Ts) return HPFC_OK;
    s->judged = 1;
    if (s->index > p->sup_threshold) {
        s->t_over += s->Ts;
        s->t_calm = 0.0;
    } else {
        s->t_over = 0.0;
        s->t_calm = s->index < p->sup_calm ? s->t_calm + s->Ts : 0.0;
    }
    if (s->scale <= p->sup_scale_min) {
        /* at the floor: nothing left to lower */
        if (s->t_over >= p->sup_t_stop - 0.5 * s->Ts) {
            s->events |= HPFC_SUP_EV_STOP;
            return HPFC_E_OSCILLATION;
        }
    } else if (s->t_over >= p->sup_t_hold - 0.5 * s->Ts) {
        const double lower = fmax(s->scale * p->sup_factor, p->sup_scale_min);
        hpfc_status st;
        if (s->last_raise && s->recover_mult < HPFC_SUP_RECOVER_MULT_MAX) s->recover_mult *= 2.0;
        st = apply(s, c, lower);
        if (st != HPFC_OK) return st;
        s->events |= HPFC_SUP_EV_LOWER;
        s->lowered++;
        s->last_raise = 0;
        return HPFC_OK;
    }
    if (s->scale < 1.0 && s->t_calm >= p->sup_t_recover * s->recover_mult - 0.5 * s->Ts) {
        const double higher = fmin(s->scale / sqrt(p->sup_factor), 1.0);
        hpfc_status st = apply(s, c, higher);
        if (st != HPFC_OK) return st;
        s->events |= HPFC_SUP_EV_RAISE;
        s->raised++;
        s->last_raise = 1;
    }
    return HPFC_OK;
}
