/* The real-time loop: periodic wake-ups on absolute deadlines, one controller period per
 * wake-up, per-cycle statistics kept without allocation, and a watchdog that turns stale
 * data, device faults, controller faults and overrun streaks into a controlled stop. */
#ifndef HPFC_PORT_RTLOOP_H
#define HPFC_PORT_RTLOOP_H

#include <signal.h>
#include <stdint.h>
#include <stdio.h>

#include "hpfc/hpfc.h"
#include "logring.h"
#include "port.h"
#include "safety.h"

/** Why the loop ended (or is stopping). */
typedef enum {
    HPFC_RT_RUNNING = 0,
    HPFC_RT_DONE = 1,              /**< the configured duration elapsed */
    HPFC_RT_REQUESTED = 2,         /**< the caller asked (signal, stop flag) */
    HPFC_RT_SENSOR_STALE = 3,      /**< no sensor sample for longer than max_sensor_age, or
                                        (max_frozen_ns) the same values for longer */
    HPFC_RT_JOINTS_STALE = 4,      /**< no joint state for longer than max_joint_age */
    HPFC_RT_SENSOR_FAULT = 5,      /**< the sensor reports an unhealthy status, or a raw
                                        reading reaches sat_frac of its configured range */
    HPFC_RT_DRIVE_FAULT = 6,       /**< a drive faults or leaves operation enabled */
    HPFC_RT_CONTROLLER_FAULT = 7,  /**< hpfc_step returned an error (see ctrl_status) */
    HPFC_RT_OVERRUN_STREAK = 8,    /**< too many periods in a row missed their deadline */
    HPFC_RT_PORT_ERROR = 9,        /**< the port failed (see the port's err) */
    HPFC_RT_FORCE_LIMIT = 10,      /**< a measured force beyond the configured stop limit */
    HPFC_RT_GUARD = 11             /**< the guard refused the period (dt negative, not
                                        finite or beyond HPFC_GUARD_DT_MAX) or the command
                                        (not finite) and stopped on its own */
} hpfc_rt_reason;

const char *hpfc_rt_reason_str(hpfc_rt_reason r);

/** Reference generator: fills ref for time t (s since control started, i.e. after the
 *  bias window). */
typedef void (*hpfc_rt_ref_fn)(void *user, double t, hpfc_ref *ref);

/** Optional observer, called at the end of every cycle: the controller's input and
 *  output when it ran (ran = 1), the command sent (v), and the guard's flags. */
typedef void (*hpfc_rt_cycle_fn)(void *user, double t, const hpfc_input *in,
                                 const hpfc_output *out, int ran, const double *v,
                                 unsigned guard_flags);

typedef struct {
    uint64_t period_ns;
    uint64_t duration_ns;          /**< 0 = until stopped */
    uint64_t max_sensor_age_ns;    /**< watchdog: newest sensor sample older than this */
    uint64_t max_joint_age_ns;     /**< watchdog: newest joint state older than this */
    uint64_t joint_wait_ns;        /**< how long a cycle waits for fresh joint state */
    int max_overrun_streak;        /**< consecutive overruns that stop the loop */
    double Fz_stop, Fxy_stop;      /**< N, measured-force stop limits (0 = off) */
    hpfc_cmd_kind cmd_kind;
    int sched_fifo_prio;           /**< 0: normal scheduling; 1..99 SCHED_FIFO */
    int lock_memory;               /**< mlockall(MCL_CURRENT | MCL_FUTURE) */
    int cpu;                       /**< pin to this CPU, -1: no affinity */
    double bias_time_s;            /**< software bias window at start, 0 = none */
    const hpfc_payload *payload;   /**< tool model whose weight is removed from every
                                        sample at the current orientation; NULL: none */
    uint64_t max_frozen_ns;        /**< watchdog: fresh sensor samples whose six values
                                        stay bit-identical for longer than this are a hung
                                        sensor (stale data with fresh times): a noisy
                                        transducer never repeats all six; 0 = off
                                        (hpfc_rt_cfg_default: 100 ms) */
    double sensor_range[6];        /**< N, N m: the sensor's measuring range per axis, in
                                        its own frame (Fx Fy Fz Tx Ty Tz), 0 = no check on
                                        that axis: a raw reading with |w_i| >= sat_frac
                                        sensor_range[i] is a saturated sensor, a sensor
                                        fault, whether or not its status says so */
    double sat_frac;               /**< (0, 1], required when a range is set
                                        (hpfc_rt_cfg_default: 0.98) */
} hpfc_rt_cfg;

/** Product defaults for a loop of period period_ns: sensor and joint ages 100 ms, joint
 *  wait a quarter period, overrun streak 5, velocity commands, normal scheduling, no
 *  affinity, the frozen-sensor watchdog on at HPFC_RT_DEFAULT_MAX_FROZEN_NS, sat_frac
 *  0.98. Left off (0): the duration, the force stop limits, the bias window, the payload
 *  and the sensor's range, which belong to the task and the sensor. */
void hpfc_rt_cfg_default(hpfc_rt_cfg *cfg, uint64_t period_ns);

#define HPFC_RT_DEFAULT_MAX_FROZEN_NS 100000000u
#define HPFC_RT_DEFAULT_SAT_FRAC 0.98

/** Latency histogram: 1 us bins up to HPFC_RT_HIST_US, one overflow bin. */
#define HPFC_RT_HIST_US 20000
typedef struct {
    uint64_t count;
    uint64_t min_ns, max_ns;
    double sum_ns;
    uint32_t bins[HPFC_RT_HIST_US + 1];
} hpfc_rt_hist;

typedef struct {
    uint64_t cycles, overruns, max_overrun_streak, skipped_periods;
    uint64_t sensor_stale_cycles, joint_stale_cycles, nonfinite_cmds, guard_clamps;
    uint64_t invalid_samples;      /**< non-finite samples dropped as invalid data */
    uint64_t sensor_frozen_cycles; /**< of the stale cycles, those of the frozen-sensor
                                        watchdog (max_frozen_ns) */
    uint64_t sensor_overrange_cycles; /**< cycles whose newest sample was at or beyond
                                        sat_frac of the configured sensor range */
    uint64_t log_dropped;          /**< log rows lost to a full ring (the drain too slow) */
    int fast_stop;                 /**< 1: the stop was (or became) the guard's fast stop */
    hpfc_rt_hist wake_latency;     /**< actual wake-up minus deadline */
    hpfc_rt_hist compute;          /**< wake-up to command sent */
    hpfc_rt_reason reason;
    hpfc_status ctrl_status;       /**< the controller's status when it caused the stop */
    double t_stop_begin, t_end;    /**< s since start */
    double max_abs_cmd;            /**< largest |velocity command| sent */
} hpfc_rt_stats;

/** Everything one loop holds; caller-owned (it is large: keep it static). */
typedef struct {
    hpfc_rt_cfg cfg;
    hpfc_port *port;
    hpfc_ctrl *ctrl;
    hpfc_sensor_mount mount;
    hpfc_guard guard;
    hpfc_rt_ref_fn ref_fn;
    void *ref_user;
    hpfc_rt_stats stats;
    hpfc_port_joints joints;
    hpfc_port_wrench wrench;
    int have_joints, have_wrench, started, stopping, overrun_streak;
    uint64_t t0_ns, last_ns;       /**< first wake-up; the last cycle's deadline */
    uint64_t wrench_changed_ns;    /**< time of the last sample whose values differed */
    double bias_sum[6];
    long bias_count;
    hpfc_rt_log_ring *log;         /**< optional: a row per cycle into this ring, which
                                        another thread drains (hpfc_rt_log_drain): the
                                        cycle itself never formats or writes */
    hpfc_sup *sup;                 /**< optional: the contact supervisor, run after every
                                        successful hpfc_step (docs/supervisor.md); its
                                        HPFC_E_OSCILLATION stops the loop as a controller
                                        fault with that status. NULL: none */
    hpfc_rt_cycle_fn on_cycle;     /**< optional observer (metrics, plots) */
    void *on_cycle_user;
} hpfc_rt_loop;

int hpfc_rt_init(hpfc_rt_loop *L, const hpfc_rt_cfg *cfg, hpfc_port *port, hpfc_ctrl *ctrl,
                 const hpfc_sensor_mount *mount, const hpfc_limits *lim, hpfc_rt_ref_fn ref_fn,
                 void *ref_user, char *err, size_t errlen);

/** 1 when a stop for this reason takes the guard's fast stop (every joint at its a_max):
 *  HPFC_RT_FORCE_LIMIT and HPFC_RT_SENSOR_FAULT, where moving on pushes further into a
 *  force already beyond its limit (or no longer measured); every other reason ramps over
 *  stop_time_s. A measured force beyond Fz_stop / Fxy_stop during a ramp turns it into
 *  the fast stop (the first reason is kept). */
int hpfc_rt_reason_fast_stop(hpfc_rt_reason r);

/** One cycle at time now_ns (the deadline was deadline_ns): read, check, control, guard,
 *  send. Returns HPFC_RT_RUNNING, or the reason once the stop ramp has finished and the
 *  final zero command was sent. Deterministic: tests drive it with their own clock. */
hpfc_rt_reason hpfc_rt_cycle(hpfc_rt_loop *L, uint64_t deadline_ns, uint64_t now_ns);

/** The loop proper: applies the scheduling options, sleeps on absolute deadlines
 *  (clock_nanosleep, TIMER_ABSTIME) and runs cycles until a reason ends it; stop_flag
 *  (may be NULL) set by a signal handler requests a controlled stop. */
hpfc_rt_reason hpfc_rt_run(hpfc_rt_loop *L, const volatile sig_atomic_t *stop_flag, char *err,
                           size_t errlen);

/** Percentile (0..1) of a histogram, ns. */
double hpfc_rt_hist_percentile(const hpfc_rt_hist *h, double p);

/** Prints the statistics as one JSON object, without a line end (it is embedded in a
 *  caller's object); a non-finite figure is null. */
void hpfc_rt_stats_json(FILE *f, const hpfc_rt_stats *s);

#endif
