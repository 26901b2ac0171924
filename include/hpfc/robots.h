/* Built-in arm models from the makers' public URDFs and docs (see docs/robots.md):
 * Rethink Sawyer (the paper's robot), Franka Emika Panda, KUKA LBR iiwa 14 R820. */
#ifndef HPFC_ROBOTS_H
#define HPFC_ROBOTS_H

#include "hpfc/kin.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Sawyer base -> right_hand, with the paper's tool: an F/T sensor 21.6 mm thick on the
 *  flange and a 10 mm tool, so the TCP is 31.6 mm along flange z with the flange's axes. */
hpfc_status hpfc_robot_sawyer(hpfc_chain *c);
/** Panda link0 -> flange (link8), identity sensor and TCP transforms. */
hpfc_status hpfc_robot_panda(hpfc_chain *c);
/** iiwa 14 base -> link_ee, identity sensor and TCP transforms. */
hpfc_status hpfc_robot_iiwa14(hpfc_chain *c);
/** By name: "sawyer", "panda", "iiwa14". HPFC_E_NOT_FOUND for any other. */
hpfc_status hpfc_robot_by_name(const char *name, hpfc_chain *c);
/** A built-in arm's home posture, in front of it with the flange pointing straight
 *  down, inside its soft limits (docs/robots.md): the paper's q0 for "sawyer", Franka's
 *  ready pose for "panda", [0 pi/4 0 -pi/2 0 pi/4 0] for "iiwa14". A controller's
 *  level 3 holds it (hpfc_params.q0). HPFC_E_NOT_FOUND for any other name. */
hpfc_status hpfc_robot_home_by_name(const char *name, double q[HPFC_MAX_DOF]);

#ifdef __cplusplus
}
#endif

#endif
