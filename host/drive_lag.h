/* The joint drives' response to hpfc's velocity commands, fitted from a log: a
 * first-order lag behind a transport delay of whole periods, and the net delay the
 * level-2 loop sees once the guard's end-of-period command is counted (docs/tracking.md). */
#ifndef HPFC_HOST_DRIVE_LAG_H
#define HPFC_HOST_DRIVE_LAG_H

#include <stddef.h>

#define DRIVE_LAG_MAX_DELAY 5 /* the transport delays tried, in periods: 0 .. this */

typedef struct {
    double Ts;          /* the log's period (median of its time steps), s */
    double a;           /* qd[k+1] = a qd[k] + (1 - a) cmd[k - m]: per-period pole */
    double tau;         /* the lag's time constant, -Ts / ln(a); 0 for a <= 0 */
    int delay_periods;  /* m, the transport delay */
    double net_delay;   /* m Ts + tau - Ts / 2, s (may be negative) */
    double rms_resid;   /* of the fit, rad/s */
    double rms_cmd;     /* of the command's change over a period, rad/s: the excitation */
    size_t samples;     /* joint-periods used */
} drive_lag_fit;

/* qd and cmd hold rows x n values, row-major: row k's measured joint velocities (at the
 * period's start) and the command sent in that period, held until the next. t holds the
 * rows' times. Returns 0 and fills *out, or -1 when the log cannot decide: fewer than
 * 20 rows, a period that is not positive and finite, or a command that never changes. */
int drive_lag_fit_log(const double *t, const double *qd, const double *cmd, size_t rows,
                      int n, drive_lag_fit *out);

#endif
