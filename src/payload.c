/* Payload gravity compensation and its least-squares identification (see payload.h).
 * The normal equations are solved with the library's pseudoinverse, so an ill-posed
 * set of poses is reported as rank loss instead of producing a wild estimate. */
#include "hpfc/payload.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "hpfc/svd.h"

#include "finite.h"
#include "vec3.h"

void hpfc_payload_weight(const hpfc_payload *p, const double g_s[3], double w[6])
{
    int i;
    for (i = 0; i < 3; ++i) w[i] = p->mass * g_s[i];
    hpfc_cross3(p->com, w, &w[3]);
}

hpfc_status hpfc_payload_compensate(const hpfc_payload *p, const double g_s[3],
                                    const double raw[6], double out[6])
{
    double w[6];
    int i;
    if (!p || !g_s || !raw || !out) return HPFC_E_NULL;
    /* checked before out is written: out may be raw */
    if (!hpfc_all_finite(g_s, 3) || !hpfc_all_finite(raw, 6) || !hpfc_all_finite(p->bias, 6) ||
        !hpfc_all_finite(p->com, 3) || !hpfc_is_finite(p->mass)) {
        for (i = 0; i < 6; ++i) out[i] = 0.0;
        return HPFC_E_NONFINITE;
    }
    /* A negative mass would add the tool's weight instead of removing it; beyond the
     * bounds no tool on a force-controlled arm is meant. */
    if (!(p->mass >= 0.0 && p->mass <= HPFC_PAYLOAD_MASS_MAX) ||
        !(fabs(p->com[0]) <= HPFC_PAYLOAD_COM_MAX && fabs(p->com[1]) <= HPFC_PAYLOAD_COM_MAX &&
          fabs(p->com[2]) <= HPFC_PAYLOAD_COM_MAX) ||
        !(fabs(g_s[0]) <= HPFC_PAYLOAD_G_MAX && fabs(g_s[1]) <= HPFC_PAYLOAD_G_MAX &&
          fabs(g_s[2]) <= HPFC_PAYLOAD_G_MAX)) {
        for (i = 0; i < 6; ++i) out[i] = 0.0;
        return HPFC_E_RANGE;
    }
    hpfc_payload_weight(p, g_s, w);
    for (i = 0; i < 6; ++i) w[i] = raw[i] - p->bias[i] - w[i];
    /* a reading near DBL_MAX minus a negative bias still overflows */
    if (!hpfc_all_finite(w, 6)) {
        for (i = 0; i < 6; ++i) out[i] = 0.0;
        return HPFC_E_RANGE;
    }
    for (i = 0; i < 6; ++i) out[i] = w[i];
    return HPFC_OK;
}

hpfc_status hpfc_payload_gravity_in_sensor(const hpfc_chain *c, const double *q,
                                           const double g_base[3], double g_s[3])
{
    hpfc_kin k;
    hpfc_pose S;
    hpfc_status st;
    int i;
    if (!c || !q || !g_base || !g_s) return HPFC_E_NULL;
    if (!hpfc_all_finite(g_base, 3)) return HPFC_E_NONFINITE;
    st = hpfc_kin_eval(c, q, &k);
    if (st != HPFC_OK) return st;
    hpfc_pose_mul(&k.flange, &c->sensor, &S);
    for (i = 0; i < 3; ++i) g_s[i] = S.R[0][i] * g_base[0] + S.R[1][i] * g_base[1] + S.R[2][i] * g_base[2];
    return HPFC_OK;
}

hpfc_status hpfc_payload_compensate_at(const hpfc_payload *p, const hpfc_chain *c,
                                       const double *q, const double raw[6], double out[6])
{
    static const double g_base[3] = {0.0, 0.0, -HPFC_GRAVITY};
    double g_s[3];
    hpfc_status st;
    if (!out) return HPFC_E_NULL;
    st = hpfc_payload_gravity_in_sensor(c, q, g_base, g_s);
    if (st != HPFC_OK) {
        int i;
        for (i = 0; i < 6; ++i) out[i] = 0.0;
        return st;
    }
    return hpfc_payload_compensate(p, g_s, raw, out);
}

void hpfc_payload_ident_init(hpfc_payload_ident *id)
{
    if (id) memset(id, 0, sizeof *id);
}

hpfc_status hpfc_payload_ident_add(hpfc_payload_ident *id, const double g_s[3],
                                   const double raw[6])
{
    double rf[3][4], rt[3][6];
    int r, i, j;
    if (!id || !g_s || !raw) return HPFC_E_NULL;
    if (!hpfc_all_finite(g_s, 3) || !hpfc_all_finite(raw, 6)) return HPFC_E_NONFINITE;
    /* F_r = b_F,r + g_r m */
    memset(rf, 0, sizeof rf);
    for (r = 0; r < 3; ++r) {
        rf[r][r] = 1.0;
        rf[r][3] = g_s[r];
    }
    /* T = b_T + (m c) x g = b_T - [g]x (m c) */
    memset(rt, 0, sizeof rt);
    for (r = 0; r < 3; ++r) rt[r][r] = 1.0;
    rt[0][4] = g_s[2];  rt[0][5] = -g_s[1];
    rt[1][3] = -g_s[2]; rt[1][5] = g_s[0];
    rt[2][3] = g_s[1];  rt[2][4] = -g_s[0];
    for (r = 0; r < 3; ++r) {
        for (i = 0; i < 4; ++i) {
            id->Atb_f[i] += rf[r][i] * raw[r];
            for (j = 0; j < 4; ++j) id->AtA_f[i][j] += rf[r][i] * rf[r][j];
        }
        for (i = 0; i < 6; ++i) {
            id->Atb_t[i] += rt[r][i] * raw[3 + r];
            for (j = 0; j < 6; ++j) id->AtA_t[i][j] += rt[r][i] * rt[r][j];
        }
    }
    id->poses++;
    return HPFC_OK;
}

/* x = pinv(M) b for a symmetric positive semi-definite M (k x k); fails on rank loss. */
static hpfc_status solve_spd(const double *M, const double *b, int k, double *x, double *cond)
{
    hpfc_mat A, X;
    hpfc_svd d;
    /* relative cut-off: a pose set that leaves a direction nearly unexcited is refused */
    hpfc_pinv_tol tol = {1e-9, 1e-12};
    int i, j, rank;
    hpfc_status st;
    (void)hpfc_mat_zero(&A, k, k);
    for (i = 0; i < k; ++i)
        for (j = 0; j < k; ++j) A.a[i][j] = M[i * k + j];
    st = hpfc_pinv(&A, &tol, &X, &d, &rank);
    if (st != HPFC_OK) return st;
    if (rank < k) return HPFC_E_RANK_LOSS;
    if (cond) *cond = d.s[k - 1] > 0.0 ? sqrt(d.s[0] / d.s[k - 1]) : HUGE_VAL;
    for (i = 0; i < k; ++i) {
        double s = 0.0;
        for (j = 0; j < k; ++j) s += X.a[i][j] * b[j];
        x[i] = s;
    }
    return HPFC_OK;
}

hpfc_status hpfc_payload_ident_solve(const hpfc_payload_ident *id, hpfc_payload *out,
                                     double *cond)
{
    double xf[4], xt[6];
    hpfc_status st;
    int i;
    if (!id || !out) return HPFC_E_NULL;
    if (id->poses < 3) return HPFC_E_RANK_LOSS;
    st = solve_spd(&id->AtA_f[0][0], id->Atb_f, 4, xf, NULL);
    if (st != HPFC_OK) return st;
    st = solve_spd(&id->AtA_t[0][0], id->Atb_t, 6, xt, cond);
    if (st != HPFC_OK) return st;
    memset(out, 0, sizeof *out);
    out->mass = xf[3];
    for (i = 0; i < 3; ++i) {
        out->bias[i] = xf[i];
        out->bias[3 + i] = xt[i];
        out->com[i] = fabs(xf[3]) > 1e-9 ? xt[3 + i] / xf[3] : 0.0;
    }
    return HPFC_OK;
}
