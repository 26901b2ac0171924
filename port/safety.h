/* The last guard before a joint: turns qdd_c into a velocity (and position) command
 * that is finite and within the configured velocity and acceleration limits, and brings
 * every joint to zero once a stop is requested: a linear ramp within a configured time
 * (the controlled stop), or the fast stop, every joint decelerating at its own a_max
 * (the shortest stop the limits allow, for a force beyond its limit). */
#ifndef HPFC_PORT_SAFETY_H
#define HPFC_PORT_SAFETY_H

#include "hpfc/config.h"

typedef struct {
    int n;
    double v_max[HPFC_MAX_DOF];    /**< rad/s, > 0 */
    double a_max[HPFC_MAX_DOF];    /**< rad/s^2, > 0: bounds the change of the command */
    double stop_time_s;            /**< a stop ramps every joint to zero within this, s */
} hpfc_limits;

/** Why the guard clamped or stopped (bits of hpfc_guard_out.flags). */
enum {
    HPFC_GUARD_VEL_CLAMP = 1 << 0,    /**< a velocity command hit v_max */
    HPFC_GUARD_ACC_CLAMP = 1 << 1,    /**< the command's change hit a_max dt */
    HPFC_GUARD_NONFINITE = 1 << 2,    /**< qdd_c was not finite: the guard stopped */
    HPFC_GUARD_STOPPING = 1 << 3,     /**< ramping to zero */
    HPFC_GUARD_STOPPED = 1 << 4,      /**< ramp finished, command is zero */
    HPFC_GUARD_FAST = 1 << 5,         /**< the stop is the fast one (at a_max) */
    HPFC_GUARD_BAD_DT = 1 << 6        /**< dt was negative, not finite or above
                                           HPFC_GUARD_DT_MAX: held, and the stop began */
};

/** The longest period the guard integrates, s: the core's own bound on Ts (params.c).
 *  A longer one means a stalled caller or a broken clock, not a period. */
#define HPFC_GUARD_DT_MAX 1.0

typedef struct {
    hpfc_limits lim;
    double v[HPFC_MAX_DOF];        /**< current velocity command */
    double q[HPFC_MAX_DOF];        /**< current position command (integrated) */
    int stopping;
    int fast;                      /**< 1: the fast stop (each joint at its a_max) */
    double stop_t;                 /**< time since the stop began, s */
    double v_stop0[HPFC_MAX_DOF];  /**< command when the stop began */
    int q_valid;
} hpfc_guard;

typedef struct {
    double v[HPFC_MAX_DOF];        /**< rad/s, always finite and |v| <= v_max */
    double q[HPFC_MAX_DOF];        /**< rad, the integrated position command */
    unsigned flags;
} hpfc_guard_out;

/** 0 when every limit is finite and positive and 1 <= n <= HPFC_MAX_DOF, else -1. */
int hpfc_limits_check(const hpfc_limits *lim);

/** Starts at rest at the measured positions q (n entries). */
int hpfc_guard_init(hpfc_guard *g, const hpfc_limits *lim, const double *q);

/** One period of length dt: v += qdd dt within the limits (or the stop ramp). A NULL or
 *  non-finite qdd starts a stop. dt = 0 holds the command (no time passed); a dt that
 *  is negative, not finite or above HPFC_GUARD_DT_MAX holds it too, sets
 *  HPFC_GUARD_BAD_DT and starts the stop (the ramp, or the fast stop under way), so
 *  that the output stays finite and within the limits whatever the clock says. */
void hpfc_guard_step(hpfc_guard *g, const double *qdd, double dt, hpfc_guard_out *out);

/** Starts the stop ramp (idempotent): every joint ramps linearly from its command at the
 *  stop to zero over stop_time_s, never changing faster than a_max allows. */
void hpfc_guard_stop(hpfc_guard *g);

/** Starts the fast stop (idempotent), or turns a ramp already under way into it: every
 *  joint decelerates at its own a_max until it is at rest, so joint i stops after
 *  |v_i| / a_max_i (in whole periods: ceil(|v_i| / (a_max_i dt))), the shortest stop the
 *  limits allow. Joints with different |v_i| / a_max_i stop at different times, so the
 *  TCP leaves its path during the stop: meant for stops where moving on is itself the
 *  hazard (a contact force beyond its limit). */
void hpfc_guard_stop_fast(hpfc_guard *g);

#endif
