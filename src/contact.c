/* The contact mode machine (contact_machine.h): thresholds with a dwell time for loss,
 * bounded travel for an approach, and the bounded kinematic targets level 1 follows out
 * of contact. Not in the paper, which starts and stays in contact: docs/contact.md. */
#include "contact_machine.h"

#include <math.h>
#include <stddef.h>

static void latch(hpfc_contact_state *s, const hpfc_contact_in *in)
{
    int i, j;
    for (i = 0; i < 3; ++i) {
        s->p0[i] = in->tcp->p[i];
        for (j = 0; j < 3; ++j) s->R0[i][j] = in->tcp->R[i][j];
    }
    s->t_low = 0.0;
    s->released = 0;
    s->touch = 0;
}

/* Travel along the latched axis since the move began, m (positive: towards the part). */
static double travel(const hpfc_contact_state *s, const double p[3])
{
    return s->R0[0][2] * (p[0] - s->p0[0]) + s->R0[1][2] * (p[1] - s->p0[1]) +
           s->R0[2][2] * (p[2] - s->p0[2]);
}

static void enter(hpfc_contact_state *s, hpfc_mode m, const hpfc_contact_in *in)
{
    s->mode = m;
    latch(s, in);
}

hpfc_status hpfc_contact_request(hpfc_contact_state *s, hpfc_mode_req r, int started)
{
    if (s == NULL) return HPFC_E_NULL;
    switch (r) {
    case HPFC_REQ_NONE:
        break;
    case HPFC_REQ_APPROACH:
        if (started && (s->mode == HPFC_MODE_CONTACT || s->mode == HPFC_MODE_APPROACH))
            return HPFC_E_RANGE;
        break;
    case HPFC_REQ_RETRACT:
        if (started && (s->mode == HPFC_MODE_FREE || s->mode == HPFC_MODE_RETRACT))
            return HPFC_E_RANGE;
        break;
    case HPFC_REQ_HOLD:
        if (started && (s->mode == HPFC_MODE_CONTACT || s->mode == HPFC_MODE_FREE))
            return HPFC_E_RANGE;
        break;
    default:
        return HPFC_E_RANGE;
    }
    s->pending = r;
    return HPFC_OK;
}

unsigned hpfc_contact_update(hpfc_contact_state *s, const hpfc_params *p,
                             const hpfc_contact_in *in)
{
    unsigned ev = 0;
    if (in->first) enter(s, in->Fz >= p->F_contact_on ? HPFC_MODE_CONTACT : HPFC_MODE_APPROACH, in);
    if (s->pending != HPFC_REQ_NONE) {
        const hpfc_mode_req r = s->pending;
        s->pending = HPFC_REQ_NONE;
        /* A request queued before the first period meets whichever mode that period
         * chose; one that no longer applies is dropped rather than forced. */
        if (r == HPFC_REQ_APPROACH && s->mode != HPFC_MODE_CONTACT) {
            enter(s, HPFC_MODE_APPROACH, in);
            ev |= HPFC_EV_REQUEST;
        } else if (r == HPFC_REQ_RETRACT && s->mode != HPFC_MODE_FREE) {
            enter(s, HPFC_MODE_RETRACT, in);
            ev |= HPFC_EV_REQUEST;
        } else if (r == HPFC_REQ_HOLD && s->mode != HPFC_MODE_CONTACT) {
            enter(s, HPFC_MODE_FREE, in);
            ev |= HPFC_EV_REQUEST;
        }
    }
    switch (s->mode) {
    case HPFC_MODE_APPROACH:
        if (in->Fz >= p->F_contact_on) {
            enter(s, HPFC_MODE_CONTACT, in);
            ev |= HPFC_EV_CONTACT;
        } else if (travel(s, in->tcp->p) > p->approach_max) {
            enter(s, HPFC_MODE_RETRACT, in);
            ev |= HPFC_EV_NO_SURFACE;
        }
        break;
    case HPFC_MODE_CONTACT:
        /* A dwell, so that one noisy sample or a bounce does not count as a loss. */
        if (in->Fz < p->F_contact_off) {
            s->t_low += in->dt;
            if (s->t_low >= p->t_contact_loss) {
                enter(s, HPFC_MODE_APPROACH, in);
                ev |= HPFC_EV_LOST;
            }
        } else {
            s->t_low = 0.0;
        }
        break;
    case HPFC_MODE_RETRACT:
        /* retract_dist counts from the lift-off, not from the request. */
        if (!s->released) {
            if (in->Fz < p->F_contact_off) {
                int i;
                for (i = 0; i < 3; ++i) s->p0[i] = in->tcp->p[i];
                s->released = 1;
            }
        } else if (-travel(s, in->tcp->p) >= p->retract_dist) {
            enter(s, HPFC_MODE_FREE, in);
            ev |= HPFC_EV_RETRACTED;
        }
        break;
    default:
        break;
    }
    return ev;
}

void hpfc_contact_targets(const hpfc_contact_state *s, const hpfc_params *p,
                          const hpfc_contact_in *in, double v_z, const double w_xy[2],
                          double acc[3])
{
    const double(*R)[3] = (const double(*)[3])in->tcp->R;
    double e[3], et[2];
    int i;
    double a_z;
    const double a_rot[2] = {hpfc_tilt_authority(p, HPFC_CEQ_A), hpfc_tilt_authority(p, HPFC_CEQ_B)};

    switch (s->mode) {
    case HPFC_MODE_APPROACH:
        a_z = p->K_Tv * (p->v_approach - v_z);
        break;
    case HPFC_MODE_RETRACT:
        a_z = p->K_Tv * (-p->v_retract - v_z);
        break;
    default:
        a_z = p->K_Tp * (-travel(s, in->tcp->p)) - p->K_Tv * v_z;
        break;
    }
    acc[0] = hpfc_clamp_abs(a_z, p->a_approach);

    /* Orientation error R0 R' as a rotation vector, expressed in the tool frame. An
     * approach with approach_align aims at the reference's orientation instead, so that
     * on a curved part the face arrives square to the surface, not on its rim. */
    if (s->mode == HPFC_MODE_APPROACH && p->approach_align != 0.0 && in->ref != NULL)
        hpfc_rot_err((const double(*)[3])in->ref->R, R, e);
    else
        hpfc_rot_err((const double(*)[3])s->R0, R, e);
    for (i = 0; i < 2; ++i) {
        et[i] = R[0][i] * e[0] + R[1][i] * e[1] + R[2][i] * e[2];
        acc[1 + i] = hpfc_clamp_abs(p->K_Tp * et[i] - p->K_Tv * w_xy[i], a_rot[i]);
    }
}

const char *hpfc_mode_name(hpfc_mode m)
{
    static const char *const names[HPFC_MODE_COUNT] = {"free", "approach", "contact",
                                                        "retract"};
    if ((unsigned)m >= (unsigned)HPFC_MODE_COUNT) return "unknown";
    return names[m];
}
