/* Controller parameters: one typed struct, hpfc_params_default() with the paper's
 * Table 2 (plus documented choices for what the paper left unpublished), and a
 * validator that names the first bad field. See docs/params.md for every value. */
#ifndef HPFC_PARAMS_H
#define HPFC_PARAMS_H

#include "hpfc/config.h"
#include "hpfc/kin.h"
#include "hpfc/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Commutation term of the three level-1 equalities (docs/method.md sec. 4). */
typedef enum {
    HPFC_EQ_SIGN = 0,             /**< sign(phi), eq. 22 */
    HPFC_EQ_TANH = 1,             /**< tanh(phi / K_ss), eq. 26 */
    HPFC_EQ_QUASI_CONTINUOUS = 2, /**< sign(dsigma + K_qc sqrt|sigma| sign sigma), eq. 28 */
    HPFC_EQ_TWISTING = 3,         /**< sign(dsigma) + K_t sign(sigma), eq. 29 */
    HPFC_EQ_SUPER_TWISTING = 4,   /**< sqrt|phi| sign(phi) + K_st int sign(phi) dt, eq. 30 */
    HPFC_EQ_MODE_COUNT = 5
} hpfc_eq_mode;

/** Commutation term of the lateral-force inequality. */
typedef enum {
    HPFC_IN_POS = 0,              /**< pos(phi_in), eq. 13 */
    HPFC_IN_TANHP = 1,            /**< tanh(phi_in / K_sp) for phi_in >= 0, else 0, eq. 27 */
    HPFC_IN_MODE_COUNT = 2
} hpfc_in_mode;

/** Bits of hpfc_params.track_mask: components of the base-frame pose tracked at
 *  level 2, in the order of the twist [x y z rx ry rz]. */
enum {
    HPFC_TRACK_X = 1 << 0, HPFC_TRACK_Y = 1 << 1, HPFC_TRACK_Z = 1 << 2,
    HPFC_TRACK_RX = 1 << 3, HPFC_TRACK_RY = 1 << 4, HPFC_TRACK_RZ = 1 << 5
};

/** Index of the three equality constraints in the arrays below. */
enum { HPFC_CEQ_Z = 0, HPFC_CEQ_A = 1, HPFC_CEQ_B = 2 };

/** Every tunable of the controller. Units are SI unless the name says otherwise;
 *  torque constraint quantities are in N mm, the paper's units (torque_scale). */
typedef struct {
    /* general */
    double Ts;              /**< nominal control period, s (Table 2: 0.020) */
    double wc_hz;           /**< first-order wrench low-pass cut-off applied inside
                                 hpfc_step, Hz; 0 disables it (sensor already filters) */
    double torque_scale;    /**< N m -> constraint torque units (1000: N mm, as the paper) */
    /* level 1 */
    hpfc_eq_mode eq_mode;
    hpfc_in_mode in_mode;
    double Fz_ref;          /**< normal force reference, N (15) */
    double Fxy_max;         /**< lateral force limit, N (20) */
    double K_eq[3];         /**< derivative weights of phi_eq [z a b], s (0.15) */
    double K_in;            /**< derivative weight of phi_in, s (0.15) */
    double u_plus;          /**< switching gain of level 1 (0.06) */
    double W_eq[3];         /**< switching weights [z a b] (0.33, 16, 16) */
    double W_in;            /**< switching weight of the inequality (1) */
    double Ks_eq[3];        /**< stiffness estimates dividing W_eq [z a b] (eq. 42) */
    double Ks_xy;           /**< stiffness estimate dividing W_in (eq. 43) */
    double K_ss[3];         /**< tanh softening per equality, constraint units */
    double K_sp;            /**< tanhp softening, N */
    double K_qc[3];         /**< quasi-continuous gain per equality */
    double K_t;             /**< twisting ratio (> 1 for the twisting condition) */
    double K_st[3];         /**< super-twisting integral gain per equality, 1/s */
    double st_int_max;      /**< bound on |super-twisting integral|, s (anti wind-up) */
    double st_sat;          /**< bound on super-twisting's sqrt|phi| term (3): above
                                 K_st st_int_max, so the sign of phi outweighs the
                                 integral at large errors (docs/method.md) */
    double Fxy_eps;         /**< below this lateral force, N, H_in is a zero row */
    double in_rate_floor;   /**< the rate term K_in dFxy of phi_in counts only while
                                 Fxy >= this, N (default 5: above polishing friction); 0 is the
                                 paper's phi_in. docs/params.md: friction reversing */
    double ff_tilt;         /**< in contact, the reference's angular acceleration about
                                 tool x, y fed to the tilt rows, times this, in [0, 1] (0.25;
                                 0 is the paper's level 1): the turn of a curved surface
                                 under a path along its normal. docs/method.md sec. 2.6 */
    double in_brake;        /**< > 0: an impact brake on the inequality row, the overshoot
                                 dF allowed over Fxy_max, N: while the row is active and
                                 the tool moves into the force, it decelerates at least at
                                 v_n dFxy/dt / (2 (Fxy_max + dF - Fxy)), the rate that stops
                                 it at Fxy_max + dF on any stiffness; 0: the paper (0).
                                 docs/lateral.md */
    double in_brake_max;    /**< bound on that deceleration, m/s^2 (3) */
    double bias_accel;      /**< 1: the targets that are accelerations (level 2, and level 1
                                 out of contact) subtract the TCP's bias acceleration
                                 dJ/dt qd; 0: the paper, which leaves it to the switching
                                 terms (0). docs/method.md sec. 2.8 */
    /* level 2 */
    unsigned track_mask;    /**< HPFC_TRACK_* bits; default X|Y|RZ (the paper) */
    double K_Tv;            /**< velocity gain, 1/s (5.0) */
    double K_Tp;            /**< position gain, 1/s^2 (3.0) */
    double u_plus_T;        /**< switching gain of level 2 (0.01) */
    double e_pos_max;       /**< saturation of the position error, m; 0 = none */
    double e_rot_max;       /**< saturation of the orientation error, rad; 0 = none */
    /* level 3: for arms with more than 6 joints, and for shorter arms whose level 2
     * tracks fewer than n - 3 components (docs/method.md sec. 2.9) */
    double K_3v;            /**< 1/s (0.5) */
    double K_3p;            /**< 1/s^2 (1.0) */
    double q0[HPFC_MAX_DOF];/**< home configuration, rad */
    /* pseudoinverse truncation, every level */
    double pinv_rtol;       /**< relative cut-off (0.01, the authors' rcond) */
    double pinv_atol;       /**< absolute floor on kept singular values */
    /* damped least squares at level 2 (docs/method.md sec. 2.8) */
    double dls_eps;         /**< level 2's smallest singular value below which it is
                                 damped, m/rad (0.1) */
    double dls_lambda;      /**< the damping at a singular level 2 (0.15); 0: none */
    /* sanity bounds on inputs (checked every step) */
    double dt_min_ratio;    /**< dt must be >= this * Ts */
    double dt_max_ratio;    /**< dt must be <= this * Ts */
    double q_margin;        /**< q may exceed the chain's limits by at most this, rad:
                                 a reading further out is a sensor fault */
    double qd_ratio;        /**< |qd| may be at most this * vel_max: beyond, a fault */
    /* contact acquisition and loss (not in the paper: docs/contact.md) */
    double F_contact_on;    /**< approach ends when Fz reaches this, N (3) */
    double F_contact_off;   /**< in contact, Fz below this ... N (1) */
    double t_contact_loss;  /**< ... for this long is a contact loss, s (0.1) */
    double v_approach;      /**< approach speed along tool z, m/s (0.01) */
    double a_approach;      /**< bound on tool-z acceleration out of contact, m/s^2 (0.05) */
    double approach_max;    /**< an approach travelling this far finds no surface, m (0.1) */
    double approach_align;  /**< 1: an approach turns the tool to the reference's
                                 orientation (a curved part's normal); 0: it holds the
                                 orientation it began with (0, as before it existed) */
    double v_retract;       /**< retract speed, m/s (0.02) */
    double retract_dist;    /**< retract this far past lift-off, then hold, m (0.02) */
    /* joint limits (not in the paper: docs/joint-limits.md) */
    double jl_margin;       /**< soft limits this far inside the chain's, rad (0.1) */
    double K_jl;            /**< rate weight of the joint-limit phi, s (0.3) */
    double u_jl;            /**< switching gain of a joint-limit row, rad/s (1.0); 0: no rows */
    double K_sj;            /**< tanhp softening of a joint-limit row, rad (0.02) */
    double vel_ratio;       /**< the command keeps |qd| <= this * vel_max (1); 0: no scaling */
    double qdd_max;         /**< acceleration bound for joints without acc_max, rad/s^2 (10) */
    double v_tcp_max;       /**< TCP speed bound per base axis, m/s (0.25); 0: none */
    /* the contact supervisor (not in the paper: docs/supervisor.md); hpfc_step reads
     * none of these, hpfc_sup_step (hpfc/supervisor.h) all of them */
    double sup_enable;      /**< 1: the loop runs the supervisor; 0: not (0, as before) */
    double sup_t_window;    /**< window of the index, s (1.0; at most HPFC_CHATTER_W_MAX
                                 periods: the window is round(sup_t_window / Ts) of them) */
    double sup_f_lo;        /**< the index's band, Hz (5 .. 25: the paper's CCF band) */
    double sup_f_hi;
    double sup_threshold;   /**< index above which the contact oscillates, N (1.0) */
    double sup_calm;        /**< index below which it is calm, N (0.5; < sup_threshold) */
    double sup_t_hold;      /**< above the threshold this long lowers the gain, s (0.2) */
    double sup_factor;      /**< a lowering multiplies u_plus by this, in (0, 1) (0.5) */
    double sup_scale_min;   /**< u_plus never below this times its value, in (0, 1] (0.25) */
    double sup_t_recover;   /**< calm this long raises the gain by 1 / sqrt(sup_factor),
                                 s (10) */
    double sup_t_stop;      /**< at the floor, above the threshold this long: stop, s (0.5) */
    double sup_stop_index;  /**< at any gain, above this index for sup_t_hold: stop, N
                                 (10); 0: no such stop. Above sup_threshold */
} hpfc_params;

/** Fills p with Table 2 of the paper and the documented choices (docs/params.md);
 *  q0 is the paper's Sawyer home. Does nothing if p is NULL. */
void hpfc_params_default(hpfc_params *p);

/** Upper bound on every gain and weight, and on the gains the step forms as products
 *  and quotients of fields (W_eq/Ks_eq*u_plus, W_in/Ks_xy*u_plus, K_Tp/K_Tv, ...): far
 *  above any sensible tuning (Table 2's largest is 30), far below an overflow. */
#define HPFC_GAIN_MAX 1e6

/** Bounds of Ts, s: a period below a microsecond (a subnormal, a unit slip) would make
 *  every backward difference overflow; above a second nothing is being controlled. */
#define HPFC_TS_MIN 1e-6
#define HPFC_TS_MAX 1.0

/** dt_max_ratio must stay below this (a dt of a million periods is no clock). */
#define HPFC_DT_RATIO_MAX 1e6

/** Checks every field for an arm with n joints, and the products the step forms from
 *  them. Returns HPFC_OK, or HPFC_E_PARAM with *bad_field (may be NULL) pointing to the
 *  name of the first bad field, or of a product ("W_in/Ks_xy*u_plus"), HPFC_E_NULL on a
 *  NULL p. */
hpfc_status hpfc_params_validate(const hpfc_params *p, int n, const char **bad_field);

/** hpfc_params_validate for chain c's joint count, then the fields that must agree with
 *  c's joints: soft limits jl_margin inside every joint's range that do not meet, and,
 *  where level 3 can run (more than 6 joints, or 3 plus the components of track_mask
 *  fewer than n), the home q0 within those soft limits. hpfc_init and hpfc_set_params
 *  call it. HPFC_E_NOT_INIT for a chain not initialised. */
hpfc_status hpfc_params_validate_chain(const hpfc_params *p, const hpfc_chain *c,
                                       const char **bad_field);

/** Names for options, as used on command lines and in files:
 *  "sign" "tanh" "quasi-continuous" "twisting" "super-twisting"; "pos" "tanhp". */
const char *hpfc_eq_mode_name(hpfc_eq_mode m);
const char *hpfc_in_mode_name(hpfc_in_mode m);
hpfc_status hpfc_eq_mode_parse(const char *s, hpfc_eq_mode *m);
hpfc_status hpfc_in_mode_parse(const char *s, hpfc_in_mode *m);

#ifdef __cplusplus
}
#endif

#endif
