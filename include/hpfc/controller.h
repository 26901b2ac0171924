/* The control period of the paper (Table 1, lines 1-22; docs/method.md): sliding-mode
 * force constraints at level 1, reference tracking at level 2, home configuration at
 * level 3, solved by task priority. The caller owns the context; nothing allocates. */
#ifndef HPFC_CONTROLLER_H
#define HPFC_CONTROLLER_H

#include "hpfc/config.h"
#include "hpfc/contact.h"
#include "hpfc/joint_limits.h"
#include "hpfc/kin.h"
#include "hpfc/params.h"
#include "hpfc/pose.h"
#include "hpfc/priority.h"
#include "hpfc/status.h"
#include "hpfc/svd.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Flags of hpfc_ref.flags. */
enum {
    HPFC_REF_HAS_TWIST = 1 << 0,   /**< twist is given; else backward difference (line 4) */
    HPFC_REF_HAS_ACCEL = 1 << 1    /**< accel is given; else backward difference (line 5) */
};

/** Level-2 reference: base-frame TCP pose and, when known, its derivatives. */
typedef struct {
    hpfc_pose pose;
    double twist[6];               /**< [v; w] in the base frame, m/s, rad/s */
    double accel[6];               /**< its derivative, m/s^2, rad/s^2 */
    unsigned flags;                /**< HPFC_REF_HAS_* */
} hpfc_ref;

/** Everything one period consumes. */
typedef struct {
    double q[HPFC_MAX_DOF];        /**< joint positions, rad */
    double qd[HPFC_MAX_DOF];       /**< joint velocities, rad/s */
    double wrench[6];              /**< [Fx Fy Fz Ta Tb Tc], N and N m: the wrench the tool
                                        exerts on the environment, TCP frame, at the TCP
                                        (hpfc_wrench_to_tcp maps a raw reading to this) */
    hpfc_ref ref;
    double dt;                     /**< time since the previous period, s (nominally Ts) */
} hpfc_input;

/** Everything worth logging about one period. Valid after HPFC_OK and HPFC_E_LIMIT (the
 *  command the limits refused is not in qdd_c); after HPFC_E_RANK_LOSS the wrench, the
 *  level-1 fields and the mode, with levels 2 and 3 zero (not reached); after an input,
 *  parameter or convergence error only qdd_c (zero) and status. */
typedef struct {
    double qdd_c[HPFC_MAX_DOF];    /**< commanded joint accelerations, rad/s^2; all zero
                                        whenever the status is not HPFC_OK */
    hpfc_status status;
    double wrench_f[6];            /**< wrench after the in-step filter, N, N m */
    double sigma_eq[3];            /**< [Fz - Fz_ref (N), Ta, Tb (torque units)] */
    double dsigma_eq[3];           /**< their backward-difference rates, per s */
    double phi_eq[3];
    double sigma_in;               /**< Fxy - Fxy_max, N */
    double phi_in;
    int in_active;                 /**< 1 when phi_in >= 0 (the inequality row acts) */
    double s_eq[3];                /**< commutation terms used in b_1 */
    double s_in;
    int rows1;                     /**< active level-1 rows: 3, the inequality, joint limits */
    int rank1;                     /**< rank kept by the pseudoinverse of A_1 */
    int rank2;                     /**< rank kept at level 2 (of A_2 N_1) */
    hpfc_level_factor factor[2];   /**< levels 1 and 2 as triangles: their singular values
                                        (of A_1, of A_2 N_1) by hpfc_output_sv (of A_1
                                        without the joint-limit rows judged and kept, which
                                        join it as a second stage: docs/method.md sec.
                                        2.7), off the
                                        real-time path; p = 0 for a level not reached */
    int rank3;                     /**< joint directions level 3 acted in: the dimension
                                        of N_2's range (n - rank1 - rank2) when level 3
                                        runs, which is for every n > 6 and for a shorter
                                        arm when rows1 + rows2 < n (docs/method.md
                                        sec. 2.9), else 0. After HPFC_OK, rank3 = 0 says
                                        level 3 got nothing: qdd_c is levels 1-2 alone */
    double err[6];                 /**< level-2 pose error [p_ref - p; rotvec(R_ref R')] */
    double res[3];                 /**< ||A_i qdd - b_i||_2 per level (0 when absent; level 3
                                        is absent where it does not run, see rank3), qdd
                                        before the limit scaling */
    double res3;                   /**< level 3's residual ||qdd - b_3||_2, b_3 = -K_3v qd +
                                        K_3p (q0 - q), for every n once level 2 is solved
                                        (0 when not reached), qdd before the limit
                                        scaling: what level 3 asked and did not get. With
                                        rank3 = 0 it is ||qdd_2 - b_3||, all of it, where
                                        res[2] says 0 (absent); where level 3 runs it
                                        equals res[2] */
    hpfc_pose tcp;                 /**< TCP pose at q */
    hpfc_mode mode;                /**< what level 1 did (contact.h) */
    unsigned events;               /**< HPFC_EV_* transitions of this period */
    unsigned jl_mask;              /**< bit i: joint i's limit row was active */
    int jl_rows;                   /**< how many joint-limit rows level 1 had */
    unsigned limit_flags;          /**< HPFC_LIM_* (joint_limits.h) */
    double alpha[3];               /**< scale of each level's share (1 = unscaled) */
} hpfc_output;

/** Controller memory between periods (Table 1, lines 21-22, and the filter). */
typedef struct {
    int started;                   /**< 0 until the first successful step */
    double F_filt[6];              /**< filter state = previous filtered wrench (F_prev) */
    int ref_hist;                  /**< previous references seen, saturating at 2: the
                                        backward differences of lines 4-5 need them */
    hpfc_pose ref_prev;            /**< p_ref_prev */
    double ref_twist_prev[6];      /**< dp_ref_prev */
    double st_int[3];              /**< super-twisting integrals of sign(phi_eq): they run in
                                        contact only and restart from zero at each touch */
    hpfc_contact_state contact;    /**< the contact mode machine */
    unsigned long steps;           /**< successful steps since init or reset */
} hpfc_state;

/** The parts of hpfc_state a period changes before it knows that it will succeed. */
typedef struct {
    hpfc_contact_state contact;
    double st_int[3];
} hpfc_saved;

/** Scratch of one period; caller-owned so nothing lives on a hidden heap and its size
 *  is visible (sizeof). Contents are meaningful only inside hpfc_step. */
typedef struct {
    hpfc_kin kin;
    hpfc_saved saved;              /**< the contact machine and the integrals as they were
                                        before this period: put back when the period is
                                        refused, so that an input whose products overflow
                                        leaves the controller exactly as it was */
    hpfc_mat A1;                   /**< level 1's rows (force, lateral, joint limits) */
    hpfc_mat Ajl;                  /**< level 1's joint-limit rows judged for release */
    double bjl[HPFC_MAT_MAX];      /**< their right-hand side */
    hpfc_mat A;                    /**< task matrix of level 2 */
    hpfc_nullspace ns;             /**< the levels' null space as they are solved */
    hpfc_nullspace ns1;            /**< level 1's without its judged joint-limit rows, kept
                                        for their second stage (docs/method.md sec. 2.7) */
    double qdd1[HPFC_MAX_DOF];     /**< level 1's command without those rows */
    hpfc_svd svd;                  /**< the current level's singular values, when computed */
    double b[HPFC_MAT_MAX];        /**< level 2's right-hand side */
    double bias[6];                /**< dJ/dt qd in the base frame (bias_accel) */
    double bias_n[6];              /**< the same for Jn qd, in the TCP frame */
} hpfc_work;

/** One controller: arm, parameters, state and scratch, all caller-owned. A chain edited
 *  here after hpfc_init is refused by hpfc_step until hpfc_chain_init(&c->chain) runs
 *  (then hpfc_set_params(c, &c->params, ...) if the joint limits changed, so that the
 *  parameters are checked against them again), or hpfc_init again. */
typedef struct {
    hpfc_chain chain;
    hpfc_params params;
    hpfc_state state;
    hpfc_work work;
    int ready;                     /**< 1 after a successful hpfc_init */
} hpfc_ctrl;

/** Copies chain (initialised, or it is initialised here) and params (validated for
 *  chain->n joints) into c and resets the state. On error c is left not ready and
 *  *bad_field (may be NULL) names the first bad parameter for HPFC_E_PARAM. */
hpfc_status hpfc_init(hpfc_ctrl *c, const hpfc_chain *chain, const hpfc_params *p,
                      const char **bad_field);

/** Replaces the parameters at run time after validating them; the state is kept
 *  (the super-twisting integrals are clamped to the new bound). */
hpfc_status hpfc_set_params(hpfc_ctrl *c, const hpfc_params *p, const char **bad_field);

/** Forgets the previous values, the filter and the integrals: the next step behaves as
 *  the first (backward differences are zero on a first step). */
hpfc_status hpfc_reset(hpfc_ctrl *c);

/** Tells the controller that the wrench it is given jumps by delta (TCP convention, N and
 *  N m) for a reason other than contact, e.g. a sensor re-bias: the filter state moves
 *  with it, so the backward difference of the next period sees no step and the command
 *  no spike. HPFC_E_NONFINITE on NaN/Inf in delta. */
hpfc_status hpfc_shift_wrench(hpfc_ctrl *c, const double delta[6]);

/** Queues a contact-mode request (approach, retract, hold) for the next period.
 *  HPFC_E_RANGE when it does not apply to the current mode (contact.h). */
hpfc_status hpfc_mode_request(hpfc_ctrl *c, hpfc_mode_req r);

/** One control period. Checks every input (finite; dt within its ratio bounds of Ts;
 *  q and qd within the chain's limits; the reference orientation a proper rotation),
 *  advances the contact mode machine, then computes qdd_c = qdd_3 (qdd_2 where level 3
 *  does not run: n <= 6 and rows1 + rows2 >= n, see hpfc_output.rank3), scaled to the
 *  joints' velocity and acceleration limits (joint_limits.h).
 *  Returns HPFC_OK; HPFC_E_NULL, HPFC_E_NOT_INIT, HPFC_E_NONFINITE, HPFC_E_RANGE for bad
 *  input, including finite inputs so extreme that a quantity the step forms from them
 *  (filtered wrench, rates, constraint functions, task right-hand sides) is not finite;
 *  HPFC_E_CHAIN, HPFC_E_PARAM when c's chain or parameters were overwritten after
 *  hpfc_init with values it cannot run on (joint count, Ts, dt bounds), HPFC_E_CHAIN
 *  also when c->chain's description (a joint's origin or axis, base, flange, sensor,
 *  tcp) was edited and hpfc_chain_init(&c->chain) has not taken it since: the step
 *  never runs on the transforms derived from the old one (hpfc_chain_is_current,
 *  kin.h);
 *  HPFC_E_NO_CONVERGENCE when an SVD did not converge: on all of these c->state is
 *  untouched, bit for bit. HPFC_E_RANK_LOSS when the active level-1 rows are
 *  not of full rank, HPFC_E_LIMIT when level 1 alone does not fit the joint or TCP
 *  limits (state advanced in both, since the measurement was valid). On every error
 *  out->qdd_c is all zero: the port must then bring the joints to a controlled stop. */
hpfc_status hpfc_step(hpfc_ctrl *c, const hpfc_input *in, hpfc_output *out);

/** Singular values of level 1 (A_1) or level 2 (A_2 N_1) of the period in out,
 *  descending, into s (zero beyond the count): what the rank rule compares with
 *  pinv_rtol and pinv_atol. hpfc_step only computes them when its rank decision needs
 *  them; a logger calls this, outside the real-time loop if it likes. Returns the
 *  count (0 when the level was not reached), -1 on NULL or a level other than 1, 2. */
int hpfc_output_sv(const hpfc_output *out, int level, double s[HPFC_MAT_MAX]);

#ifdef __cplusplus
}
#endif

#endif
