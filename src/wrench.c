/* Sensor reading -> controller wrench convention (docs/method.md sec. 1), and the
 * first-order low-pass the port applies at the sensor rate when the sensor does not
 * filter. */
#include "hpfc/wrench.h"

#include "finite.h"

#include <math.h>
#include <stddef.h>

hpfc_status hpfc_sensor_mount_from_chain(const hpfc_chain *c, hpfc_sensor_mount *m)
{
    int i, j;
    if (c == NULL || m == NULL) return HPFC_E_NULL;
    if (!c->ready) return HPFC_E_NOT_INIT;
    /* chain->tcp places the TCP in the sensor frame: its R has the TCP axes in sensor
     * coordinates, so the sensor axes in TCP coordinates are its transpose. */
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) m->R_ts[i][j] = c->tcp.R[j][i];
        m->r_s[i] = c->tcp.p[i];
    }
    for (i = 0; i < 6; ++i) m->bias[i] = 0.0;
    m->sign = -1.0;
    return HPFC_OK;
}

hpfc_status hpfc_wrench_to_tcp(const hpfc_sensor_mount *m, const double raw[6],
                               double out[6])
{
    double F[3], T[3], z;
    int i;
    if (m == NULL || raw == NULL || out == NULL) return HPFC_E_NULL;
    /* Every error return leaves out all zero: clear it before the first check. */
    for (i = 0; i < 6; ++i) out[i] = 0.0;
    z = hpfc_finite_acc(hpfc_finite_acc(0.0, raw, 6), m->bias, 6);
    z = hpfc_finite_acc(z, m->r_s, 3);
    for (i = 0; i < 3; ++i) z = hpfc_finite_acc(z, m->R_ts[i], 3);
    if (!(z == 0.0)) return HPFC_E_NONFINITE;
    if (!(m->sign == 1.0 || m->sign == -1.0)) return HPFC_E_RANGE;
    /* A mirrored or sheared R_ts would turn a push into a pull on some axis. */
    if (!hpfc_rot_is_proper((const double(*)[3])m->R_ts, HPFC_ROT_TOL)) return HPFC_E_RANGE;
    for (i = 0; i < 3; ++i) {
        F[i] = m->sign * (raw[i] - m->bias[i]);
        T[i] = m->sign * (raw[3 + i] - m->bias[3 + i]);
    }
    /* Moment about the TCP: T_tcp = T_s - r x F. */
    T[0] -= m->r_s[1] * F[2] - m->r_s[2] * F[1];
    T[1] -= m->r_s[2] * F[0] - m->r_s[0] * F[2];
    T[2] -= m->r_s[0] * F[1] - m->r_s[1] * F[0];
    for (i = 0; i < 3; ++i) {
        out[i] = m->R_ts[i][0] * F[0] + m->R_ts[i][1] * F[1] + m->R_ts[i][2] * F[2];
        out[3 + i] = m->R_ts[i][0] * T[0] + m->R_ts[i][1] * T[1] + m->R_ts[i][2] * T[2];
    }
    /* Finite inputs can still overflow (a reading near DBL_MAX minus a negative bias,
     * a huge lever): an infinite wrench is no measurement. */
    if (!hpfc_all_finite(out, 6)) {
        for (i = 0; i < 6; ++i) out[i] = 0.0;
        return HPFC_E_RANGE;
    }
    return HPFC_OK;
}

void hpfc_lowpass6(double y[6], const double x[6], double fc_hz, double dt)
{
    int i;
    double a = 1.0;
    if (fc_hz > 0.0 && dt > 0.0) a = 1.0 - exp(-2.0 * 3.14159265358979323846 * fc_hz * dt);
    for (i = 0; i < 6; ++i) y[i] += a * (x[i] - y[i]);
}
