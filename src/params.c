/* Defaults (the paper's Table 2 plus documented choices, docs/params.md) and the
 * validator of hpfc_params, and the option names used by tools and files. */
#include "hpfc/params.h"

#include "hpfc/robots.h"
#include "hpfc/supervisor.h"

#include "finite.h"

#include <math.h>
#include <string.h>

void hpfc_params_default(hpfc_params *p)
{
    int i;
    if (p == NULL) return;
    memset(p, 0, sizeof *p);
    p->Ts = 0.020;
    p->wc_hz = 73.0;
    p->torque_scale = 1000.0;
    p->eq_mode = HPFC_EQ_TANH;
    p->in_mode = HPFC_IN_TANHP;
    p->Fz_ref = 15.0;
    p->Fxy_max = 20.0;
    for (i = 0; i < 3; ++i) p->K_eq[i] = 0.15;
    p->K_in = 0.15;
    p->u_plus = 0.06;
    p->W_eq[HPFC_CEQ_Z] = 0.33;
    p->W_eq[HPFC_CEQ_A] = 16.0;
    p->W_eq[HPFC_CEQ_B] = 16.0;
    p->W_in = 1.0;
    /* Unpublished in the paper; the authors' implementation's gradient scaling. */
    p->Ks_eq[HPFC_CEQ_Z] = 2.0;
    p->Ks_eq[HPFC_CEQ_A] = 15.0;
    p->Ks_eq[HPFC_CEQ_B] = 15.0;
    p->Ks_xy = 0.5;
    p->K_ss[HPFC_CEQ_Z] = 1.0;
    p->K_ss[HPFC_CEQ_A] = 10.0;
    p->K_ss[HPFC_CEQ_B] = 10.0;
    p->K_sp = 1.0;
    p->K_qc[HPFC_CEQ_Z] = 5.0;
    p->K_qc[HPFC_CEQ_A] = 30.0;
    p->K_qc[HPFC_CEQ_B] = 30.0;
    p->K_t = 1.5;
    for (i = 0; i < 3; ++i) p->K_st[i] = 1.0;
    p->st_int_max = 2.0;
    p->st_sat = 3.0;
    p->Fxy_eps = 1e-6;
    /* not in the paper: see docs/params.md (friction reversing at a stop) */
    p->in_rate_floor = 5.0;
    p->ff_tilt = 0.25;
    p->bias_accel = 0.0;
    p->in_brake = 0.0;
    p->in_brake_max = 3.0;
    p->track_mask = HPFC_TRACK_X | HPFC_TRACK_Y | HPFC_TRACK_RZ;
    p->K_Tv = 5.0;
    p->K_Tp = 3.0;
    p->u_plus_T = 0.01;
    p->e_pos_max = 0.02;
    p->e_rot_max = 0.35;
    p->K_3v = 0.5;
    p->K_3p = 1.0;
    /* Table 2's home is the Sawyer's: one copy, in robots.c */
    (void)hpfc_robot_home_by_name("sawyer", p->q0);
    p->pinv_rtol = 0.01;
    p->pinv_atol = 1e-6;
    p->dls_eps = 0.1;
    p->dls_lambda = 0.15;
    p->dt_min_ratio = 0.1;
    p->dt_max_ratio = 10.0;
    p->q_margin = 0.2;
    p->qd_ratio = 2.0;
    /* contact acquisition and joint limits: docs/contact.md, docs/joint-limits.md */
    p->F_contact_on = 3.0;
    p->F_contact_off = 1.0;
    p->t_contact_loss = 0.1;
    p->v_approach = 0.01;
    p->a_approach = 0.05;
    p->approach_max = 0.1;
    p->approach_align = 0.0;
    p->v_retract = 0.02;
    p->retract_dist = 0.02;
    p->jl_margin = 0.1;
    p->K_jl = 0.3;
    p->u_jl = 1.0;
    p->K_sj = 0.02;
    p->vel_ratio = 1.0;
    p->qdd_max = 10.0;
    /* the reduced speed of ISO 10218-1: a runaway is never faster than this */
    p->v_tcp_max = 0.25;
    /* the contact supervisor, off (docs/supervisor.md: the bounds' measurements) */
    p->sup_enable = 0.0;
    p->sup_t_window = 1.0;
    p->sup_f_lo = 5.0;
    p->sup_f_hi = 25.0;
    p->sup_threshold = 1.0;
    p->sup_calm = 0.5;
    p->sup_t_hold = 0.2;
    p->sup_factor = 0.5;
    p->sup_scale_min = 0.25;
    p->sup_t_recover = 10.0;
    p->sup_t_stop = 0.5;
    p->sup_stop_index = 10.0;
}

/* Each check names the field so a configuration error points at its line. */
#define REQUIRE(cond, field)                 \
    do {                                     \
        if (!(cond)) {                       \
            if (bad_field) *bad_field = (field); \
            return HPFC_E_PARAM;             \
        }                                    \
    } while (0)

static int fin(double x) { return hpfc_is_finite(x); }
static int pos_fin(double x) { return fin(x) && x > 0.0; }
static int nonneg_fin(double x) { return fin(x) && x >= 0.0; }
/* A gain, or a gain the step forms as a product of fields, at most HPFC_GAIN_MAX:
 * finite fields alone would let u_plus = 1e308 or Ks_xy = 1e-308 through, and every
 * step would then overflow on valid input. Written so that a NaN fails. */
static int gain_ok(double x) { return x >= 0.0 && x <= HPFC_GAIN_MAX; }
static int pos_gain(double x) { return x > 0.0 && x <= HPFC_GAIN_MAX; }

hpfc_status hpfc_params_validate(const hpfc_params *p, int n, const char **bad_field)
{
    int i;
    if (bad_field) *bad_field = NULL;
    if (p == NULL) return HPFC_E_NULL;
    REQUIRE(n >= 1 && n <= HPFC_MAX_DOF, "n");
    REQUIRE(p->Ts >= HPFC_TS_MIN && p->Ts <= HPFC_TS_MAX, "Ts");
    REQUIRE(nonneg_fin(p->wc_hz), "wc_hz");
    REQUIRE(pos_gain(p->torque_scale), "torque_scale");
    /* Unsigned: a negative value wraps above the count, and an enum's type may be
     * unsigned (arm-none-eabi sizes enums by their values), where "< 0" is never true. */
    REQUIRE((unsigned)p->eq_mode < (unsigned)HPFC_EQ_MODE_COUNT, "eq_mode");
    REQUIRE((unsigned)p->in_mode < (unsigned)HPFC_IN_MODE_COUNT, "in_mode");
    REQUIRE(nonneg_fin(p->Fz_ref), "Fz_ref");
    REQUIRE(pos_fin(p->Fxy_max), "Fxy_max");
    REQUIRE(pos_gain(p->u_plus), "u_plus");
    /* 0 would leave the super-twisting integral unbounded: it winds up under a long
     * saturation until every step fails the limits. */
    REQUIRE(pos_gain(p->st_int_max), "st_int_max");
    REQUIRE(pos_gain(p->st_sat), "st_sat");
    for (i = 0; i < 3; ++i) {
        /* A zero K_eq would make the level-1 row (K_eq H Jn) vanish. */
        REQUIRE(pos_gain(p->K_eq[i]), "K_eq");
        REQUIRE(pos_gain(p->W_eq[i]), "W_eq");
        REQUIRE(pos_fin(p->Ks_eq[i]), "Ks_eq");
        REQUIRE(pos_fin(p->K_ss[i]), "K_ss");
        REQUIRE(gain_ok(p->K_qc[i]), "K_qc");
        REQUIRE(gain_ok(p->K_st[i]), "K_st");
        /* The gains the step forms: level 1's switching gain in contact, and the
         * authority the same row has out of contact (contact.c). */
        REQUIRE(gain_ok(p->W_eq[i] / p->Ks_eq[i] * p->u_plus), "W_eq/Ks_eq*u_plus");
        REQUIRE(gain_ok(p->W_eq[i] / (p->Ks_eq[i] * p->K_eq[i]) * p->u_plus),
                "W_eq/(Ks_eq*K_eq)*u_plus");
        REQUIRE(gain_ok(p->K_st[i] * p->st_int_max), "K_st*st_int_max");
        /* A bound at or below the integral's would let a wound-up integral push the
         * wrong way however large the error. */
        REQUIRE(p->st_sat > p->K_st[i] * p->st_int_max, "st_sat > K_st*st_int_max");
    }
    REQUIRE(pos_gain(p->K_in), "K_in");
    REQUIRE(pos_gain(p->W_in), "W_in");
    REQUIRE(pos_fin(p->Ks_xy), "Ks_xy");
    REQUIRE(gain_ok(p->W_in / p->Ks_xy * p->u_plus), "W_in/Ks_xy*u_plus");
    REQUIRE(pos_fin(p->K_sp), "K_sp");
    REQUIRE(gain_ok(p->K_t), "K_t");
    REQUIRE(pos_fin(p->Fxy_eps) && p->Fxy_eps < p->Fxy_max, "Fxy_eps");
    REQUIRE(nonneg_fin(p->in_rate_floor) && p->in_rate_floor < p->Fxy_max, "in_rate_floor");
    REQUIRE(p->ff_tilt >= 0.0 && p->ff_tilt <= 1.0, "ff_tilt");
    REQUIRE(p->bias_accel == 0.0 || p->bias_accel == 1.0, "bias_accel");
    REQUIRE(nonneg_fin(p->in_brake) && p->in_brake <= 1e3, "in_brake");
    REQUIRE(pos_fin(p->in_brake_max) && p->in_brake_max <= 100.0, "in_brake_max");
    REQUIRE(p->track_mask <= 0x3fu, "track_mask");
    /* K_Tv divides K_Tp in the level-2 switching surface. */
    REQUIRE(pos_gain(p->K_Tv), "K_Tv");
    REQUIRE(gain_ok(p->K_Tp), "K_Tp");
    REQUIRE(gain_ok(p->K_Tp / p->K_Tv), "K_Tp/K_Tv");
    REQUIRE(gain_ok(p->u_plus_T), "u_plus_T");
    REQUIRE(nonneg_fin(p->e_pos_max), "e_pos_max");
    REQUIRE(nonneg_fin(p->e_rot_max), "e_rot_max");
    REQUIRE(gain_ok(p->K_3v), "K_3v");
    REQUIRE(gain_ok(p->K_3p), "K_3p");
    for (i = 0; i < n; ++i) REQUIRE(fin(p->q0[i]), "q0");
    /* A round-off-level cut-off inverts the ~1e-16 singular values that the projected
     * tasks carry in floating point (docs/method.md sec. 5): refuse it. */
    REQUIRE(fin(p->pinv_rtol) && p->pinv_rtol >= 1e-6 && p->pinv_rtol < 1.0, "pinv_rtol");
    REQUIRE(nonneg_fin(p->pinv_atol), "pinv_atol");
    REQUIRE(nonneg_fin(p->dls_eps) && p->dls_eps <= 10.0, "dls_eps");
    REQUIRE(nonneg_fin(p->dls_lambda) && p->dls_lambda <= 10.0, "dls_lambda");
    REQUIRE(pos_fin(p->dt_min_ratio) && p->dt_min_ratio <= 1.0, "dt_min_ratio");
    /* the bound hpfc_step checks again every period */
    REQUIRE(p->dt_max_ratio >= 1.0 && p->dt_max_ratio < HPFC_DT_RATIO_MAX, "dt_max_ratio");
    REQUIRE(nonneg_fin(p->q_margin), "q_margin");
    REQUIRE(fin(p->qd_ratio) && p->qd_ratio >= 1.0, "qd_ratio");
    REQUIRE(pos_fin(p->F_contact_on), "F_contact_on");
    /* Hysteresis: a loss threshold at or above the contact one would chatter. */
    REQUIRE(nonneg_fin(p->F_contact_off) && p->F_contact_off < p->F_contact_on,
            "F_contact_off");
    REQUIRE(nonneg_fin(p->t_contact_loss), "t_contact_loss");
    /* speeds and an acceleration the contact targets multiply by gains */
    REQUIRE(pos_gain(p->v_approach), "v_approach");
    REQUIRE(pos_gain(p->a_approach), "a_approach");
    REQUIRE(pos_fin(p->approach_max), "approach_max");
    REQUIRE(p->approach_align == 0.0 || p->approach_align == 1.0, "approach_align");
    REQUIRE(pos_gain(p->v_retract), "v_retract");
    REQUIRE(nonneg_fin(p->retract_dist), "retract_dist");
    REQUIRE(nonneg_fin(p->jl_margin), "jl_margin");
    REQUIRE(pos_gain(p->K_jl), "K_jl");
    REQUIRE(gain_ok(p->u_jl), "u_jl");
    REQUIRE(pos_fin(p->K_sj), "K_sj");
    REQUIRE(fin(p->vel_ratio) && p->vel_ratio >= 0.0 && p->vel_ratio <= 1.0, "vel_ratio");
    REQUIRE(pos_gain(p->qdd_max), "qdd_max");
    REQUIRE(nonneg_fin(p->v_tcp_max), "v_tcp_max");
    REQUIRE(p->sup_enable == 0.0 || p->sup_enable == 1.0, "sup_enable");
    REQUIRE(pos_fin(p->sup_t_window), "sup_t_window");
    REQUIRE(nonneg_fin(p->sup_f_lo), "sup_f_lo");
    REQUIRE(fin(p->sup_f_hi) && p->sup_f_hi > p->sup_f_lo, "sup_f_hi");
    /* Off, a window without a bin of the band is harmless (a 1 kHz loop keeps the
     * defaults); on, the index would be 0 for ever. */
    REQUIRE(p->sup_enable == 0.0 ||
                hpfc_chatter_bins(hpfc_sup_window(p->sup_t_window, p->Ts), p->Ts, p->sup_f_lo,
                                  p->sup_f_hi) > 0,
            "sup_t_window");
    REQUIRE(pos_fin(p->sup_threshold), "sup_threshold");
    REQUIRE(nonneg_fin(p->sup_calm) && p->sup_calm < p->sup_threshold, "sup_calm");
    REQUIRE(nonneg_fin(p->sup_t_hold), "sup_t_hold");
    REQUIRE(fin(p->sup_factor) && p->sup_factor > 0.0 && p->sup_factor < 1.0, "sup_factor");
    REQUIRE(fin(p->sup_scale_min) && p->sup_scale_min > 0.0 && p->sup_scale_min <= 1.0,
            "sup_scale_min");
    REQUIRE(nonneg_fin(p->sup_t_recover), "sup_t_recover");
    REQUIRE(nonneg_fin(p->sup_t_stop), "sup_t_stop");
    REQUIRE(p->sup_stop_index == 0.0 || (fin(p->sup_stop_index) && p->sup_stop_index > p->sup_threshold),
            "sup_stop_index");
    return HPFC_OK;
}

hpfc_status hpfc_params_validate_chain(const hpfc_params *p, const hpfc_chain *c,
                                       const char **bad_field)
{
    hpfc_status st;
    int i, l3;
    if (bad_field) *bad_field = NULL;
    if (p == NULL || c == NULL) return HPFC_E_NULL;
    if (!c->ready) return HPFC_E_NOT_INIT;
    st = hpfc_params_validate(p, c->n, bad_field);
    if (st != HPFC_OK) return st;
    /* Level 3 can run where the arm has joints beyond level 1's three rows and the tracked
     * components (hpfc_step): every arm of more than 6 joints, and a shorter one tracking
     * fewer components. Elsewhere q0 is never used. */
    {
        int tracked = 0;
        for (i = 0; i < 6; ++i) tracked += (int)((p->track_mask >> i) & 1u);
        l3 = c->n > 6 || 3 + tracked < c->n;
    }
    for (i = 0; i < c->n; ++i) {
        const hpfc_joint *j = &c->joint[i];
        /* Soft limits that meet or cross leave no joint position free of a limit row:
         * every step would then be a rank loss. */
        REQUIRE(2.0 * p->jl_margin < j->upper - j->lower, "jl_margin");
        /* Level 3 pulls towards q0: a home outside the soft limits is one the arm can
         * only reach by fighting its own limit rows (another arm's home, typically). */
        if (l3)
            REQUIRE(p->q0[i] >= j->lower + p->jl_margin && p->q0[i] <= j->upper - p->jl_margin,
                    "q0");
    }
    return HPFC_OK;
}

static const char *const eq_names[HPFC_EQ_MODE_COUNT] = {
    "sign", "tanh", "quasi-continuous", "twisting", "super-twisting"
};
static const char *const in_names[HPFC_IN_MODE_COUNT] = {"pos", "tanhp"};

const char *hpfc_eq_mode_name(hpfc_eq_mode m)
{
    if ((unsigned)m >= (unsigned)HPFC_EQ_MODE_COUNT) return "unknown";
    return eq_names[m];
}

const char *hpfc_in_mode_name(hpfc_in_mode m)
{
    if ((unsigned)m >= (unsigned)HPFC_IN_MODE_COUNT) return "unknown";
    return in_names[m];
}

/* index of s in names[0..count), or -1 */
static int name_index(const char *s, const char *const *names, int count)
{
    int i;
    for (i = 0; i < count; ++i)
        if (strcmp(s, names[i]) == 0) return i;
    return -1;
}

hpfc_status hpfc_eq_mode_parse(const char *s, hpfc_eq_mode *m)
{
    int i;
    if (s == NULL || m == NULL) return HPFC_E_NULL;
    i = name_index(s, eq_names, (int)HPFC_EQ_MODE_COUNT);
    if (i < 0) return HPFC_E_NOT_FOUND;
    *m = (hpfc_eq_mode)i;
    return HPFC_OK;
}

hpfc_status hpfc_in_mode_parse(const char *s, hpfc_in_mode *m)
{
    int i;
    if (s == NULL || m == NULL) return HPFC_E_NULL;
    i = name_index(s, in_names, (int)HPFC_IN_MODE_COUNT);
    if (i < 0) return HPFC_E_NOT_FOUND;
    *m = (hpfc_in_mode)i;
    return HPFC_OK;
}
