/* The sim loop: runs a scenario with hpfc_step at Ts and the plant and sensor at the
 * finer plant step, integrating qdd_c into the joint velocity command as the paper did,
 * logging every period and computing the metrics. Deterministic for a given seed. */
#ifndef HPFC_SIM_SIMLOOP_H
#define HPFC_SIM_SIMLOOP_H

#include <stdio.h>

#include "metrics.h"
#include "scenario.h"

typedef enum {
    SIM_END_OK = 0,          /**< ran the whole duration */
    SIM_END_CONTROLLER = 1,  /**< hpfc_step returned an error (see ctrl_status) */
    SIM_END_SAFETY = 2,      /**< a force beyond the safety stop (Fz_stop, Fxy_stop) */
    SIM_END_PLANT = 3        /**< the plant failed */
} sim_end;

typedef struct {
    sim_end end;
    hpfc_status ctrl_status;
    double t_end;                /**< s of simulated time run */
    double wall_seconds;
    metrics_result m;
    int contact_losses;          /**< target contact lost after the first contact */
    double mean_normal_angle;    /**< tool axis against the part's true normal under the
                                      TCP while in contact, mean and max, deg (NaN: never
                                      measured) */
    double max_normal_angle;
    int vel_clamps;              /**< periods a joint velocity command hit its limit */
    double max_F_xy_true;        /**< from the plant's true contact force, N */
    double max_F_lat_true;       /**< the same force's component across the true tool
                                      axis (on a curved part the lateral force, where
                                      base xy holds part of the normal force), N */
    double max_abs_Tab_after;    /**< max |Ta|,|Tb| after the first second, N mm */
    double t_settle;             /**< first |Fz - Fz_ref| < 1.5 N, s; -1 never */
    double max_dFz_after;        /**< max |Fz - Fz_ref| from t_settle + 1 s, N */
    double max_abs_qd_cmd;       /**< rad/s */
    double max_err_after_mm;     /**< max xy tracking error outside the obstacle areas
                                      after the start transient (t >= 2 s), mm */
    int nonfinite;               /**< non-finite commands (must be 0) */
    /* contact mode machine and joint limits (docs/contact.md, docs/joint-limits.md) */
    int ev_contact, ev_lost, ev_no_surface, ev_retracted; /**< HPFC_EV_* counts */
    double t_first_contact;      /**< s; -1 never */
    double max_Fz_touch;         /**< max measured Fz within 3 s of each touch, N */
    double max_v_approach;       /**< max tool speed towards the part while approaching, m/s */
    double max_abs_qdd;          /**< max |qdd_c| of any joint, rad/s^2 */
    double max_limit_excess;     /**< max over joints of how far q went past the controller
                                      chain's limits (negative: stayed inside), rad */
    int jl_periods;              /**< periods with a joint-limit row */
    int scaled_periods;          /**< periods with a level scaled to the joint limits */
    hpfc_mode final_mode;
    /* the contact supervisor (docs/supervisor.md); when it is off: 0, 0, 1, 1, 0, -1 */
    int sup_lowered, sup_raised;  /**< its decisions */
    double sup_min_scale;         /**< lowest u_plus scale */
    double sup_final_scale;       /**< u_plus scale at the end */
    double sup_max_index;         /**< largest index in contact, N */
    double sup_t_last_over;       /**< last judged period with the index above
                                       sup_threshold, s; -1 never */
    char why[320];
} sim_result;

/** Runs sc. log (may be NULL) receives the CSV log; progress != 0 prints a progress
 *  line on stderr. Returns 0 when the run could be set up (whatever its end), -1 with
 *  err otherwise. */
int sim_run(const sim_scenario *sc, FILE *log, int progress, sim_result *r, char *err,
            size_t errlen);

/** One JSON object with the metrics and the run's facts, on one line: valid JSON for
 *  any run (a non-finite metric is null, the scenario's name escaped). */
void sim_result_json(FILE *out, const sim_scenario *sc, const sim_result *r);

#endif
