/* Metrics of a run. The chattering indices use an in-place radix-2 FFT of each channel
 * (zero-padded to a power of two; amplitudes scaled by the true sample count). */
#include "metrics.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int metrics_init(metrics *m, int n, double Ts, size_t expected)
{
    memset(m, 0, sizeof *m);
    m->n = n;
    m->Ts = Ts;
    m->cap = expected > 16 ? expected : 16;
    m->u = malloc(m->cap * (size_t)n * sizeof *m->u);
    m->phi = malloc(m->cap * METRICS_PHI * sizeof *m->phi);
    if (!m->u || !m->phi) {
        metrics_free(m);
        return -1;
    }
    return 0;
}

void metrics_free(metrics *m)
{
    free(m->u);
    free(m->phi);
    m->u = m->phi = NULL;
    m->count = m->cap = 0;
}

int metrics_push(metrics *m, const double *u, const double phi[METRICS_PHI], int in_active,
                 double Fxy, double sigma_in, double sigma_z, double Ta_Nmm, double Tb_Nmm,
                 double track_err, int use_for_ert)
{
    double uinf = 0.0;
    int i;
    if (m->count == m->cap) {
        size_t nc = m->cap * 2;
        double *nu = realloc(m->u, nc * (size_t)m->n * sizeof *nu);
        double *np;
        if (!nu) return -1;
        m->u = nu;
        np = realloc(m->phi, nc * METRICS_PHI * sizeof *np);
        if (!np) return -1;
        m->phi = np;
        m->cap = nc;
    }
    for (i = 0; i < m->n; ++i) {
        m->u[m->count * (size_t)m->n + (size_t)i] = u[i];
        m->tec += u[i] * u[i] * m->Ts;
        if (fabs(u[i]) > uinf) uinf = fabs(u[i]);
    }
    for (i = 0; i < METRICS_PHI; ++i) m->phi[m->count * METRICS_PHI + (size_t)i] = phi[i];
    m->count++;
    m->sum_uinf += uinf;
    if (sigma_in > 0.0) {
        m->sum_viol += sigma_in;
        m->n_viol++;
    }
    m->sum_ez += fabs(sigma_z);
    m->sum_eab += 0.5 * (fabs(Ta_Nmm) + fabs(Tb_Nmm));
    m->n_eq++;
    if (use_for_ert) {
        m->sum_ert += track_err;
        m->n_ert++;
        if (track_err > m->max_ert) m->max_ert = track_err;
    }
    if (Fxy > m->max_Fxy) m->max_Fxy = Fxy;
    if (m->count == 1 || sigma_in > m->max_sigma_in) m->max_sigma_in = sigma_in;
    if (in_active && !m->prev_active) m->active_phases++;
    m->prev_active = in_active;
    return 0;
}

static void fft(double *re, double *im, size_t n)
{
    size_t i, j, len;
    for (i = 1, j = 0; i < n; ++i) {
        size_t bit = n >> 1;
        for (; j & bit; bit >>= 1) j ^= bit;
        j ^= bit;
        if (i < j) {
            double t = re[i]; re[i] = re[j]; re[j] = t;
            t = im[i]; im[i] = im[j]; im[j] = t;
        }
    }
    for (len = 2; len <= n; len <<= 1) {
        double ang = -6.283185307179586 / (double)len;
        double wr = cos(ang), wi = sin(ang);
        for (i = 0; i < n; i += len) {
            double cr = 1.0, ci = 0.0;
            size_t k;
            for (k = 0; k < len / 2; ++k) {
                size_t a = i + k, b = i + k + len / 2;
                double xr = re[b] * cr - im[b] * ci, xi = re[b] * ci + im[b] * cr;
                double t;
                re[b] = re[a] - xr; im[b] = im[a] - xi;
                re[a] += xr; im[a] += xi;
                t = cr * wr - ci * wi;
                ci = cr * wi + ci * wr;
                cr = t;
            }
        }
    }
}

double metrics_band_amplitude(const double *x, size_t count, int ch, double Ts, double f0,
                              double f1)
{
    size_t nfft = 1, k, i;
    double *re, *im, *acc, sum = 0.0, df;
    int c, bins = 0;
    if (count < 2) return 0.0;
    while (nfft < count) nfft <<= 1;
    re = malloc(nfft * sizeof *re);
    im = malloc(nfft * sizeof *im);
    acc = calloc(nfft / 2 + 1, sizeof *acc);
    if (!re || !im || !acc) {
        free(re); free(im); free(acc);
        return NAN;
    }
    for (c = 0; c < ch; ++c) {
        for (i = 0; i < nfft; ++i) {
            re[i] = i < count ? x[i * (size_t)ch + (size_t)c] : 0.0;
            im[i] = 0.0;
        }
        fft(re, im, nfft);
        for (k = 1; k <= nfft / 2; ++k) {
            /* single-sided amplitude of a sinusoid: 2 |X| / N */
            double a = 2.0 * sqrt(re[k] * re[k] + im[k] * im[k]) / (double)count;
            acc[k] += a * a;
        }
    }
    df = 1.0 / ((double)nfft * Ts);
    for (k = 1; k <= nfft / 2; ++k) {
        double f = (double)k * df;
        if (f >= f0 && f <= f1) {
            sum += sqrt(acc[k]);
            bins++;
        }
    }
    free(re); free(im); free(acc);
    /* (1/(f1-f0)) * integral ||h(F)|| dF, the integral as a sum over bins of width df */
    return bins ? sum * df / (f1 - f0) : 0.0;
}

void metrics_finish(const metrics *m, metrics_result *r)
{
    memset(r, 0, sizeof *r);
    r->TEC = m->tec;
    r->MCA = m->count ? m->sum_uinf / (double)m->count : 0.0;
    r->CCA = metrics_band_amplitude(m->u, m->count, m->n, m->Ts, 5.0, 25.0);
    r->CCF = metrics_band_amplitude(m->phi, m->count, METRICS_PHI, m->Ts, 5.0, 25.0);
    r->E_in_xy = m->n_viol ? m->sum_viol / (double)m->n_viol : 0.0;
    r->E_eq_z = m->n_eq ? m->sum_ez / (double)m->n_eq : 0.0;
    r->E_eq_ab = m->n_eq ? m->sum_eab / (double)m->n_eq : 0.0;
    r->ERT = m->n_ert ? 1e3 * m->sum_ert / (double)m->n_ert : 0.0;
    r->max_ERT = 1e3 * m->max_ert;
    r->max_F_xy = m->max_Fxy;
    r->max_sigma_in = m->max_sigma_in;
    r->active_phases = m->active_phases;
}
