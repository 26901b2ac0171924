/* The kinematics as step 3 of hpfc_step (docs/method.md sec. 2.3), private to the
 * library: hpfc_kin_eval without the argument checks that hpfc_step has already made
 * (chain initialised and current, q finite), so that they are not paid twice. */
#ifndef HPFC_SRC_KIN_STAGE_H
#define HPFC_SRC_KIN_STAGE_H

#include "hpfc/kin.h"

/* hpfc_kin_eval's results for a chain with hpfc_chain_is_current(c) and finite q. */
void hpfc_kin_stage(const hpfc_chain *c, const double *q, hpfc_kin *out);

#endif
