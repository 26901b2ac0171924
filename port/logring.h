/* The real-time loop's per-cycle log rows, handed from the cycle to another thread
 * through a fixed-size single-producer single-consumer ring: the cycle never formats,
 * writes or waits; a full ring drops the row and counts it. */
#ifndef HPFC_PORT_LOGRING_H
#define HPFC_PORT_LOGRING_H

#include <stdint.h>
#include <stdio.h>

#include "hpfc/config.h"

/** Rows the ring holds (a power of two): 5 s of a 20 ms loop, 0.5 s at 1 kHz. */
#define HPFC_RT_LOG_ROWS 512u

/** One cycle as the loop logs it. */
typedef struct {
    double t;                      /**< s since the loop started */
    int n;
    double q[HPFC_MAX_DOF];        /**< joint positions the controller was given, rad */
    double qd[HPFC_MAX_DOF];       /**< joint velocities it was given, rad/s: against v, the
                                        drives' lag (hpfc-tune --drive, docs/tracking.md) */
    double wrench[6];              /**< TCP-frame wrench the controller was given */
    double qdd[HPFC_MAX_DOF];      /**< its command, rad/s^2 (0 when it did not run) */
    double v[HPFC_MAX_DOF];        /**< the guard's velocity command sent, rad/s */
    int status;                    /**< hpfc_step's status, -1 when it did not run */
    int reason;                    /**< hpfc_rt_reason so far */
    unsigned guard_flags;
    int mode;                      /**< the contact mode (hpfc_mode), -1 when it did not run */
    double sup_index;              /**< the contact supervisor's chattering index, N */
    double sup_scale;              /**< its scale of u_plus (1 without a supervisor) */
    unsigned sup_events;           /**< its decisions this period (HPFC_SUP_EV_*) */
} hpfc_rt_log_row;

/** Caller-owned (about 168 KB: keep it static). Producer: the loop's cycle; consumer: one
 *  other thread calling hpfc_rt_log_drain or hpfc_rt_log_pop. */
typedef struct {
    hpfc_rt_log_row row[HPFC_RT_LOG_ROWS];
    uint32_t head;                 /**< next row to write; written by the producer only */
    uint32_t tail;                 /**< next row to read; written by the consumer only */
    uint64_t pushed;               /**< rows handed over (producer) */
    uint64_t dropped;              /**< rows lost to a full ring (producer) */
    uint64_t write_errors;         /**< rows the consumer could not write (consumer) */
} hpfc_rt_log_ring;

void hpfc_rt_log_init(hpfc_rt_log_ring *r);

/** Producer: copies row into the ring; 0, or -1 when the ring is full (counted in
 *  dropped). Never blocks, no system call. */
int hpfc_rt_log_push(hpfc_rt_log_ring *r, const hpfc_rt_log_row *row);

/** Consumer: the oldest row into out; 1, or 0 when the ring is empty. */
int hpfc_rt_log_pop(hpfc_rt_log_ring *r, hpfc_rt_log_row *out);

/** Consumer: writes every row in the ring to f as CSV lines (hpfc_rt_log_header's
 *  columns) and returns how many; a failed write is counted in write_errors. */
long hpfc_rt_log_drain(hpfc_rt_log_ring *r, FILE *f);

/** The CSV header line for rows of n joints. */
void hpfc_rt_log_header(FILE *f, int n);

#endif
