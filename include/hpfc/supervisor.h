/* The contact supervisor: watches the online chattering index of phi_z while in contact
 * and, within the bounds of hpfc_params' sup_* fields, lowers level 1's switching gain
 * while the contact oscillates, raises it back slowly when calm, and stops with
 * HPFC_E_OSCILLATION when the floor does not settle it. Caller-owned, called after each
 * successful hpfc_step (port/rtloop.c does); docs/supervisor.md. */
#ifndef HPFC_SUPERVISOR_H
#define HPFC_SUPERVISOR_H

#include "hpfc/chatter.h"
#include "hpfc/controller.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Bits of hpfc_sup.events: what the supervisor did in the period. */
enum {
    HPFC_SUP_EV_LOWER = 1 << 0,  /**< oscillating for sup_t_hold: u_plus scaled down */
    HPFC_SUP_EV_RAISE = 1 << 1,  /**< calm for sup_t_recover: u_plus scaled back up by
                                      1 / sqrt(sup_factor), half a lowering's step */
    HPFC_SUP_EV_STOP = 1 << 2    /**< at the floor, oscillating for sup_t_stop, or above
                                      sup_stop_index for sup_t_hold at any gain: stop */
};

/** One supervisor. Every field is readable for logs; only the functions write them. */
typedef struct {
    hpfc_chatter win;          /**< the sliding window of phi_z */
    double Ts;                 /**< the controller's nominal period, s: the timers' tick */
    double u_plus_base;        /**< the controller's u_plus when the supervisor began */
    double scale;              /**< u_plus = scale u_plus_base, in [sup_scale_min, 1] */
    double index;              /**< the window's index after the last period, N */
    int judged;                /**< 1: the last period was judged (in contact, not
                                    blanked after a decision) */
    double t_over;             /**< judged periods in a row above sup_threshold, s */
    double t_calm;             /**< judged periods in a row below sup_calm, s */
    double t_severe;           /**< judged periods in a row above sup_stop_index, s */
    double t_blank;            /**< s left before the index is judged again */
    double recover_mult;       /**< sup_t_recover times this is the calm a raise needs:
                                    doubled by each lowering that follows a raise (at
                                    most HPFC_SUP_RECOVER_MULT_MAX), so the gain does not
                                    hunt between two steps */
    unsigned events;           /**< HPFC_SUP_EV_* of the last period */
    int lowered, raised;       /**< decisions so far */
    int last_raise;            /**< 1: the last decision was a raise */
    double min_scale;          /**< lowest scale reached */
    int ready;                 /**< 1 after a successful hpfc_sup_init */
} hpfc_sup;

#define HPFC_SUP_RECOVER_MULT_MAX 64.0

/** Window length, samples, for a sup_t_window at period Ts: round(t_window / Ts),
 *  at most HPFC_CHATTER_W_MAX. */
int hpfc_sup_window(double t_window, double Ts);

/** Starts a supervisor for c with c's parameters (hpfc_init done; c->params' u_plus is
 *  the base the supervisor scales and sup_* its bounds). HPFC_E_NULL, HPFC_E_NOT_INIT
 *  for a controller not initialised, HPFC_E_PARAM when sup_enable is 0 (nothing to
 *  supervise) or the window holds no bin of the band (hpfc_params_validate says which). */
hpfc_status hpfc_sup_init(hpfc_sup *s, const hpfc_ctrl *c);

/** One period, after hpfc_step returned HPFC_OK with out: pushes out->phi_eq[0], judges
 *  the index in contact and applies a decision to c->params.u_plus through
 *  hpfc_set_params. Returns HPFC_OK, HPFC_E_OSCILLATION when the contact oscillates at
 *  the floor (stop operation: the gain is left at the floor), HPFC_E_NONFINITE for a
 *  non-finite phi_z, HPFC_E_NULL, HPFC_E_NOT_INIT. Bounded: two passes over the band's bins
 *  and, in a decision period, one hpfc_set_params. */
hpfc_status hpfc_sup_step(hpfc_sup *s, hpfc_ctrl *c, const hpfc_output *out);

#ifdef __cplusplus
}
#endif

#endif
