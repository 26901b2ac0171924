/* The contact mode machine as a stage of hpfc_step (docs/method.md sec. 2.5): private to
 * the library and its tests; its modes, events and memory are public (hpfc/contact.h),
 * and a user asks for a transition with hpfc_mode_request. */
#ifndef HPFC_SRC_CONTACT_MACHINE_H
#define HPFC_SRC_CONTACT_MACHINE_H

#include "hpfc/contact.h"
#include "hpfc/params.h"
#include "hpfc/pose.h"
#include "hpfc/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** What the machine needs of one period. */
typedef struct {
    double Fz;                 /**< filtered normal force, N */
    const hpfc_pose *tcp;      /**< TCP pose (base frame) at this period's q */
    const hpfc_pose *ref;      /**< level 2's reference pose this period (approach_align) */
    double dt;                 /**< s */
    int first;                 /**< 1 on the controller's first period */
} hpfc_contact_in;

/** The in-contact authority of tilt row r (HPFC_CEQ_A, HPFC_CEQ_B), u+ W / (Ks K),
 *  rad/s^2: the bound of every kinematic target and feed-forward on that row, so that no
 *  mode asks more of the arm than contact itself does. */
static inline double hpfc_tilt_authority(const hpfc_params *p, int r)
{
    return p->u_plus * p->W_eq[r] / (p->Ks_eq[r] * p->K_eq[r]);
}

/** x bounded to [-lim, lim]. */
static inline double hpfc_clamp_abs(double x, double lim)
{
    return x > lim ? lim : (x < -lim ? -lim : x);
}

/** Advances the machine one period and returns the HPFC_EV_* bits of its transitions.
 *  On the first period the mode is CONTACT when Fz >= F_contact_on and APPROACH
 *  otherwise, unless a request chose differently. */
unsigned hpfc_contact_update(hpfc_contact_state *s, const hpfc_params *p,
                             const hpfc_contact_in *in);

/** Level-1 targets out of contact: the tool-z acceleration and the angular accelerations
 *  about tool x and y (rad/s^2) that regulate the speed (APPROACH, RETRACT) or hold the
 *  position (FREE) and hold the latched orientation (APPROACH with approach_align: turn
 *  to the reference's), each bounded by the authority the same row has in contact. v_z
 *  and w_xy are the measured tool-frame rates. */
void hpfc_contact_targets(const hpfc_contact_state *s, const hpfc_params *p,
                          const hpfc_contact_in *in, double v_z, const double w_xy[2],
                          double acc[3]);

/** Queues a request; HPFC_E_RANGE if it does not apply to the mode at hand (e.g. HOLD
 *  while in contact: retract first), HPFC_E_NULL on NULL. */
hpfc_status hpfc_contact_request(hpfc_contact_state *s, hpfc_mode_req r, int started);

#ifdef __cplusplus
}
#endif

#endif
