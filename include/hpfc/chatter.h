/* The online chattering index: the paper's CCF (docs/method.md sec. 9) of one signal
 * over a sliding window of the last w periods, in fixed storage and bounded work per
 * period (a sliding DFT at the band's bins). docs/supervisor.md. */
#ifndef HPFC_CHATTER_H
#define HPFC_CHATTER_H

#include "hpfc/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Most samples a window holds (a compile-time bound: 1.28 s at Ts = 20 ms). */
#define HPFC_CHATTER_W_MAX 64
/** Most DFT bins a window of HPFC_CHATTER_W_MAX samples has in any band (0 .. w/2). */
#define HPFC_CHATTER_BINS_MAX (HPFC_CHATTER_W_MAX / 2 + 1)

/** One sliding window. Caller-owned; fill with hpfc_chatter_init. */
typedef struct {
    int w;                               /**< samples in the window */
    int k0, nbins;                       /**< the band's bins: k0 .. k0 + nbins - 1 */
    int pos;                             /**< the next sample's index modulo w */
    int filled;                          /**< samples pushed, saturating at w */
    double gain;                         /**< (2 / w) df / (f1 - f0): bin sum -> index */
    double ring[HPFC_CHATTER_W_MAX];     /**< the last w samples */
    double c[HPFC_CHATTER_W_MAX];        /**< cos(2 pi m / w) */
    double s[HPFC_CHATTER_W_MAX];        /**< sin(2 pi m / w) */
    double re[HPFC_CHATTER_BINS_MAX];    /**< sum over the window of x_m e^{-2 pi i k m / w} */
    double im[HPFC_CHATTER_BINS_MAX];
} hpfc_chatter;

/** A window of w samples at period Ts over the band [f0, f1] Hz, with the bins that
 *  host/metrics.c's metrics_band_amplitude takes for a run of w samples: k from
 *  ceil(f0 w Ts) (at least 1) to floor(f1 w Ts) (at most w / 2). HPFC_E_RANGE when w is
 *  outside 4 .. HPFC_CHATTER_W_MAX, Ts, f0, f1 not finite with 0 <= f0 < f1 and
 *  Ts > 0, or the band holds no bin at this w and Ts; HPFC_E_NULL on a NULL o. */
hpfc_status hpfc_chatter_init(hpfc_chatter *o, int w, double Ts, double f0, double f1);

/** Bins of the band a window of w samples at Ts would have (0 when none or w invalid). */
int hpfc_chatter_bins(int w, double Ts, double f0, double f1);

/** Pushes one sample (the caller checks it is finite) and returns the index of the
 *  window ending with it: the mean over the band of the single-sided amplitude
 *  spectrum, in the sample's units. The first sample also stands for the w - 1
 *  before it (a constant history), so the index is defined from the first period. */
double hpfc_chatter_push(hpfc_chatter *o, double x);

/** The index of the current window (as hpfc_chatter_push returned it). */
double hpfc_chatter_index(const hpfc_chatter *o);

#ifdef __cplusplus
}
#endif

#endif
