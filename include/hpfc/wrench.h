/* Mapping a force/torque sensor's reading to the controller's wrench convention: the
 * wrench the tool exerts on the environment, in the TCP frame, about the TCP. */
#ifndef HPFC_WRENCH_H
#define HPFC_WRENCH_H

#include "hpfc/kin.h"
#include "hpfc/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** How the sensor sits relative to the TCP. */
typedef struct {
    double R_ts[3][3];   /**< rotation: sensor axes expressed in the TCP frame */
    double r_s[3];       /**< TCP origin relative to the sensor origin, sensor frame, m */
    double bias[6];      /**< sensor-frame reading with no load (subtracted first) */
    double sign;         /**< +1 if the reading is the load on the environment; -1 (ATI
                              and most sensors) if it is the load the tool applies to
                              the sensor, i.e. minus the environment's load */
} hpfc_sensor_mount;

/** Mount from a chain's fixed sensor -> TCP transform; bias zero, sign -1. */
hpfc_status hpfc_sensor_mount_from_chain(const hpfc_chain *c, hpfc_sensor_mount *m);

/** out = TCP-convention wrench from a raw sensor-frame reading [F; T] (N, N m):
 *  F_s = sign (raw_F - bias_F), T_s = sign (raw_T - bias_T), then the moment is carried
 *  to the TCP, T_tcp = T_s - r x F_s, and both are rotated into the TCP frame.
 *  HPFC_E_NONFINITE on NaN/Inf in raw or in the mount; HPFC_E_RANGE when sign is not
 *  +-1, R_ts is not a proper rotation (to HPFC_ROT_TOL), or finite inputs give a
 *  non-finite wrench. out is all zero on every error. */
hpfc_status hpfc_wrench_to_tcp(const hpfc_sensor_mount *m, const double raw[6],
                               double out[6]);

/** First-order low-pass y += a (x - y), a = 1 - exp(-2 pi fc dt), exact for a held
 *  input; for use at the sensor's own rate by the port. fc <= 0 passes x through. */
void hpfc_lowpass6(double y[6], const double x[6], double fc_hz, double dt);

#ifdef __cplusplus
}
#endif

#endif
