/* Level-2 reference of a scenario: the circle (or a fixed point) with its analytic
 * velocity and acceleration. Shared by the sim loop and the programs on the port. */
#include "reference.h"

#include <math.h>
#include <string.h>

/* The reference of level 2 at t: the circle (or a fixed point) in the work frame, with
 * its analytic velocity and acceleration, tool z pointing down. */
void sim_reference(const sim_scenario *sc, const hpfc_pose *tcp0, double t, hpfc_ref *ref)
{
    double cx, cy, w, a, r = sc->ref_radius;
    int i;
    memset(ref, 0, sizeof *ref);
    if (isnan(sc->ref_yaw)) {
        memcpy(ref->pose.R, tcp0->R, sizeof ref->pose.R);
    } else {
        double c = cos(sc->ref_yaw), s = sin(sc->ref_yaw);
        /* Rz(yaw) * diag(1, -1, -1): tool x at yaw, tool z down */
        ref->pose.R[0][0] = c; ref->pose.R[0][1] = s;  ref->pose.R[0][2] = 0.0;
        ref->pose.R[1][0] = s; ref->pose.R[1][1] = -c; ref->pose.R[1][2] = 0.0;
        ref->pose.R[2][0] = 0; ref->pose.R[2][1] = 0;  ref->pose.R[2][2] = -1.0;
    }
    ref->flags = HPFC_REF_HAS_TWIST | HPFC_REF_HAS_ACCEL;
    for (i = 0; i < 3; ++i) ref->pose.p[i] = sc->tcp0[i];
    if (sc->ref == SIM_REF_FIXED || r <= 0.0) return;
    cx = sc->tcp0[0] + (sc->ref_center_set ? sc->ref_center[0] : -r * cos(sc->ref_phase));
    cy = sc->tcp0[1] + (sc->ref_center_set ? sc->ref_center[1] : -r * sin(sc->ref_phase));
    w = 6.283185307179586 / sc->ref_period;
    a = w * t + sc->ref_phase;
    ref->pose.p[0] = cx + r * cos(a);
    ref->pose.p[1] = cy + r * sin(a);
    ref->twist[0] = -r * w * sin(a);
    ref->twist[1] = r * w * cos(a);
    ref->accel[0] = -r * w * w * cos(a);
    ref->accel[1] = -r * w * w * sin(a);
}

