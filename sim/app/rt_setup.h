/* The real-time loop's configuration from a scenario: the one place where hpfc-sim and
 * hpfc-run turn a scenario and an arm into the loop's period, duration, bias window,
 * force stops, sensor range, tool model and the guard's joint limits. */
#ifndef HPFC_SIM_RT_SETUP_H
#define HPFC_SIM_RT_SETUP_H

#include "rtloop.h"
#include "scenario.h"

/** Fills cfg (hpfc_rt_cfg_default for the scenario's Ts, then its duration after the
 *  bias window, bias time, Fz_stop / Fxy_stop, sensor range and payload model) and lim
 *  (each joint's rated speed, its published acceleration or else the controller's
 *  qdd_max, and stop_time_s). 0, or -1 with err for a scenario the loop cannot run. */
int sim_rt_setup(const sim_scenario *sc, const hpfc_chain *chain, double stop_time_s,
                 hpfc_rt_cfg *cfg, hpfc_limits *lim, char *err, size_t errlen);

#endif
