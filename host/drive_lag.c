/* Least-squares fit of the joint drives' lag and transport delay from a log of measured
 * velocities and the velocity commands hpfc sent (docs/tracking.md, "The delays"). One
 * pole shared by the joints: drives of one arm are tuned alike, and one figure is what
 * the level-2 bandwidth rule needs. */
#include "drive_lag.h"

#include <math.h>
#include <stdlib.h>

static int cmp_d(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
}

/* The median step of t, or NAN: a log's period, robust to a late period or two. */
static double median_step(const double *t, size_t rows)
{
    double *d = malloc((rows - 1) * sizeof *d), m;
    size_t k;
    if (!d) return NAN;
    for (k = 0; k + 1 < rows; ++k) d[k] = t[k + 1] - t[k];
    qsort(d, rows - 1, sizeof *d, cmp_d);
    m = d[(rows - 1) / 2];
    free(d);
    return m;
}

/* For transport delay m: qd[k+1] - c = a (qd[k] - c), c = cmd[k - m], pooled over the
 * joints. Returns the residual sum of squares, a through *a, the pairs through *cnt. */
static double fit_delay(const double *qd, const double *cmd, size_t rows, int n, int m,
                        double *a, size_t *cnt)
{
    double sxx = 0.0, sxy = 0.0, syy = 0.0;
    size_t k;
    int j;
    *cnt = 0;
    for (k = (size_t)m; k + 1 < rows; ++k) {
        for (j = 0; j < n; ++j) {
            const double c = cmd[(k - (size_t)m) * (size_t)n + (size_t)j];
            const double x = qd[k * (size_t)n + (size_t)j] - c;
            const double y = qd[(k + 1) * (size_t)n + (size_t)j] - c;
            sxx += x * x;
            sxy += x * y;
            syy += y * y;
            ++*cnt;
        }
    }
    *a = sxx > 0.0 ? sxy / sxx : 0.0;
    return syy - *a * sxy;
}

int drive_lag_fit_log(const double *t, const double *qd, const double *cmd, size_t rows,
                      int n, drive_lag_fit *out)
{
    double best = (double)INFINITY, dc = 0.0;
    size_t k;
    int m, j;
    if (rows < 20 || n < 1) return -1;
    out->Ts = median_step(t, rows);
    if (!(out->Ts > 0.0 && isfinite(out->Ts))) return -1;
    for (k = 0; k + 1 < rows; ++k)
        for (j = 0; j < n; ++j) {
            const double d = cmd[(k + 1) * (size_t)n + (size_t)j] - cmd[k * (size_t)n + (size_t)j];
            dc += d * d;
        }
    out->rms_cmd = sqrt(dc / (double)((rows - 1) * (size_t)n));
    if (!(out->rms_cmd > 0.0 && isfinite(out->rms_cmd))) return -1;
    for (m = 0; m <= DRIVE_LAG_MAX_DELAY; ++m) {
        double a;
        size_t cnt;
        const double ss = fit_delay(qd, cmd, rows, n, m, &a, &cnt);
        const double r = cnt ? ss / (double)cnt : (double)INFINITY; /* per pair: m drops m rows */
        /* a pole outside [0, 1) is no lag: a drive that overshoots its command, or a
         * delay that does not fit */
        if (!(a >= 0.0 && a < 1.0) || !(r < best)) continue;
        best = r;
        out->a = a;
        out->delay_periods = m;
        out->samples = cnt;
    }
    if (!isfinite(best)) return -1;
    out->tau = out->a > 0.0 ? -out->Ts / log(out->a) : 0.0;
    out->net_delay = out->delay_periods * out->Ts + out->tau - 0.5 * out->Ts;
    out->rms_resid = sqrt(fmax(best, 0.0));
    return 0;
}
