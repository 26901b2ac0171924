/* The two joint-limit stages of hpfc_step (docs/method.md secs. 2.6 and 2.10): the
 * joint-limit rows of level 1 and the scaling of the command to the velocity,
 * acceleration and TCP-speed limits. Private to the library and its tests; the flags they
 * report are public (hpfc/joint_limits.h). */
#ifndef HPFC_SRC_LIMITS_STAGE_H
#define HPFC_SRC_LIMITS_STAGE_H

#include "hpfc/joint_limits.h"
#include "hpfc/kin.h"
#include "hpfc/mat.h"
#include "hpfc/params.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Appends to A (rows row0..) and b the rows of the joints whose limit phi >= 0, where
 *  for the upper limit sigma = q - (upper - jl_margin), phi = sigma + K_jl qd, row
 *  K_jl e_i', b = -u_jl s(phi) (s: in_mode with softening K_sj); mirrored for the lower
 *  limit. At most `room` rows, the largest phi first. Returns the number of rows added;
 *  *mask gets bit i for joint i, *flags HPFC_LIM_ROWS_FULL when joints were left out.
 *  Adds nothing when u_jl is 0. */
int hpfc_jl_rows(const hpfc_chain *ch, const hpfc_params *p, const double *q,
                 const double *qd, int room, hpfc_mat *A, double *b, int row0,
                 unsigned *mask, unsigned *flags);

/** The command is qdd = share[0] + share[1] + share[2], the three levels' parts (each
 *  in the null space of the levels above). Keeps |qdd_i| <= a_i and
 *  |qd_i + dt qdd_i| <= vel_ratio vel_max_i (a_i: the joint's acc_max, or qdd_max when
 *  it has none) and, when J (the base-frame Jacobian, rows v then w) is given and
 *  v_tcp_max > 0, the TCP's next-period speed along each base axis within v_tcp_max:
 *  level 2's share is scaled by the largest factor in [0, 1] that fits
 *  beside level 1, then level 3's by the largest that fits beside both, so a lower level
 *  never takes room from a higher one; level 1 is clamped per joint only when it alone
 *  cannot fit. Writes
 *  qdd (n entries), alpha[0..2] (1 = unscaled) and ORs HPFC_LIM_* into *flags.
 *  Does nothing but sum the shares when vel_ratio is 0. */
void hpfc_limit_scale(const hpfc_chain *ch, const hpfc_params *p, const double *qd,
                      double dt, const double J[6][HPFC_MAX_DOF],
                      const double share[3][HPFC_MAX_DOF], double *qdd, double alpha[3],
                      unsigned *flags);

#ifdef __cplusplus
}
#endif

#endif
