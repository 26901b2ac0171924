/* The sliding chattering index (hpfc/chatter.h). The sums run over the absolute sample
 * index m modulo w, so a sample enters and later leaves with the same twiddle: each
 * period adds (x_new - x_old) e^{-2 pi i k m / w} to every bin, w lookups and no
 * rotation of the sums, so rounding errors add up instead of compounding. */
#include "hpfc/chatter.h"

#include <math.h>
#include <stddef.h>

#include "finite.h"

/* The bins metrics_band_amplitude (host/metrics.c) takes for a run of w samples: the
 * same expressions, so that the two agree bin for bin. */
static int band_bins(int w, double Ts, double f0, double f1, int *k0)
{
    const int half = w / 2; /* the highest bin, Nyquist for an even w */
    double df, a, b;
    if (w < 4 || w > HPFC_CHATTER_W_MAX) return 0;
    if (!hpfc_is_finite(Ts) || !hpfc_is_finite(f0) || !hpfc_is_finite(f1)) return 0;
    if (!(Ts > 0.0) || !(f0 >= 0.0) || !(f1 > f0)) return 0;
    /* b is at most half (<= 32) and a <= b below: both convert to int safely */
    df = 1.0 / ((double)w * Ts);
    a = ceil(f0 / df);
    b = floor(f1 / df);
    if (a < 1.0) a = 1.0;
    if (b > (double)half) b = (double)half;
    if (b < a) return 0;
    *k0 = (int)a;
    return (int)b - (int)a + 1;
}

int hpfc_chatter_bins(int w, double Ts, double f0, double f1)
{
    int k0 = 0;
    return band_bins(w, Ts, f0, f1, &k0);
}

hpfc_status hpfc_chatter_init(hpfc_chatter *o, int w, double Ts, double f0, double f1)
{
    int m, k0 = 0, nb;
    if (o == NULL) return HPFC_E_NULL;
    nb = band_bins(w, Ts, f0, f1, &k0);
    if (nb < 1) return HPFC_E_RANGE;
    o->w = w;
    o->k0 = k0;
    o->nbins = nb;
    o->pos = 0;
    o->filled = 0;
    o->gain = (2.0 / (double)w) * (1.0 / ((double)w * Ts)) / (f1 - f0);
    for (m = 0; m < w; ++m) {
        const double a = 6.283185307179586 * (double)m / (double)w;
        o->ring[m] = 0.0;
        o->c[m] = cos(a);
        o->s[m] = sin(a);
    }
    for (m = 0; m < nb; ++m) o->re[m] = o->im[m] = 0.0;
    return HPFC_OK;
}

double hpfc_chatter_push(hpfc_chatter *o, double x)
{
    double d;
    int j, idx;
    if (o->filled == 0) {
        /* The window starts as if x had held for w periods: a constant has nothing in
         * bins k >= 1, so the sums stay 0, and the first samples read no step from an
         * imagined zero (a 15 N step reads 0.45 N over a 1 s window). */
        for (j = 0; j < o->w; ++j) o->ring[j] = x;
    }
    d = x - o->ring[o->pos];
    idx = (o->k0 * o->pos) % o->w;
    o->ring[o->pos] = x;
    /* bin k's twiddle at m is entry (k m) mod w; from one bin to the next it moves by m */
    for (j = 0; j < o->nbins; ++j) {
        o->re[j] += d * o->c[idx];
        o->im[j] -= d * o->s[idx];
        idx += o->pos;
        if (idx >= o->w) idx -= o->w;
    }
    o->pos = o->pos + 1 < o->w ? o->pos + 1 : 0;
    if (o->filled < o->w) o->filled++;
    return hpfc_chatter_index(o);
}

double hpfc_chatter_index(const hpfc_chatter *o)
{
    double sum = 0.0;
    int j;
    for (j = 0; j < o->nbins; ++j) sum += sqrt(o->re[j] * o->re[j] + o->im[j] * o->im[j]);
    return sum * o->gain;
}
