/* Tool (payload) gravity compensation for the force/torque sensor: the tool's weight seen
 * by the sensor at any orientation, removed from the reading, and the tool's mass, centre
 * of mass and the sensor's bias identified from a few static poses by least squares. */
#ifndef HPFC_PAYLOAD_H
#define HPFC_PAYLOAD_H

#include "hpfc/kin.h"
#include "hpfc/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** What hangs on the sensor, in the sensor frame. */
typedef struct {
    double mass;        /**< kg, >= 0 */
    double com[3];      /**< centre of mass, sensor frame, m */
    double bias[6];     /**< the sensor's reading with no load at all, N and N m */
} hpfc_payload;

/** The load the payload's weight puts on the sensor (its sign: force on the sensor),
 *  for gravity g_s expressed in the sensor frame (m/s^2, e.g. R_bs' [0 0 -9.81]):
 *  F = m g_s, T = com x F. */
void hpfc_payload_weight(const hpfc_payload *p, const double g_s[3], double w[6]);

/** Plausibility bounds of hpfc_payload_compensate: the heaviest tool, kg (a heavy-duty
 *  arm's payload), the farthest centre of mass from the sensor, m, and the largest
 *  component of gravity in the sensor frame, m/s^2 (about 10 g). */
#define HPFC_PAYLOAD_MASS_MAX 2000.0
#define HPFC_PAYLOAD_COM_MAX 10.0
#define HPFC_PAYLOAD_G_MAX 100.0

/** out = raw - bias - weight(g_s): the reading as if the tool were weightless and the
 *  sensor unbiased (out may alias raw). HPFC_E_NONFINITE on NaN/Inf in any input;
 *  HPFC_E_RANGE for a mass outside [0, HPFC_PAYLOAD_MASS_MAX], a centre of mass or a
 *  gravity component beyond its bound, or finite inputs whose result overflows. out is
 *  zeroed on every error. */
hpfc_status hpfc_payload_compensate(const hpfc_payload *p, const double g_s[3],
                                    const double raw[6], double out[6]);

/** Gravity in the sensor frame at joint positions q: g_s = R_bs' g_base, R_bs the
 *  sensor's orientation (base -> flange -> sensor). g_base is e.g. [0 0 -9.81]. */
hpfc_status hpfc_payload_gravity_in_sensor(const hpfc_chain *c, const double *q,
                                           const double g_base[3], double g_s[3]);

/** Standard gravity along -z of the base, m/s^2 (the default of the helpers below). */
#define HPFC_GRAVITY 9.81

/** Compensation at joint positions q: gravity [0 0 -HPFC_GRAVITY] in the base frame taken
 *  into the sensor frame of chain, then hpfc_payload_compensate. out may alias raw; on any
 *  error out is zeroed and the status says why. */
hpfc_status hpfc_payload_compensate_at(const hpfc_payload *p, const hpfc_chain *c,
                                       const double *q, const double raw[6], double out[6]);

/** Least-squares identification from static poses. The model of one reading is linear
 *  in the unknowns: F = b_F + m g_s (unknowns b_F, m) and T = b_T + (m c) x g_s
 *  (unknowns b_T, m c). The normal equations are accumulated pose by pose, so any
 *  number of poses fits in fixed storage. */
typedef struct {
    double AtA_f[4][4], Atb_f[4];   /**< force part:  [b_F; m] */
    double AtA_t[6][6], Atb_t[6];   /**< torque part: [b_T; m c] */
    int poses;
} hpfc_payload_ident;

void hpfc_payload_ident_init(hpfc_payload_ident *id);

/** Adds one static pose: gravity in the sensor frame and the (averaged) raw reading. */
hpfc_status hpfc_payload_ident_add(hpfc_payload_ident *id, const double g_s[3],
                                   const double raw[6]);

/** Solves for the payload. Needs at least 3 poses whose gravity directions span 3-D
 *  space (HPFC_E_RANK_LOSS otherwise: e.g. poses that only turn about gravity);
 *  cond (may be NULL) receives the torque system's condition number, a measure of how
 *  well the poses excite the centre of mass. */
hpfc_status hpfc_payload_ident_solve(const hpfc_payload_ident *id, hpfc_payload *out,
                                     double *cond);

#ifdef __cplusplus
}
#endif

#endif
