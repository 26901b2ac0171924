/* Kinematics of a serial arm of revolute joints (n <= HPFC_MAX_DOF) described in URDF
 * terms, with the fixed chain flange -> force sensor -> tool centre point (TCP).
 * Gives the TCP pose and the geometric Jacobian in the base and the tool frame. */
#ifndef HPFC_KIN_H
#define HPFC_KIN_H

#include "hpfc/config.h"
#include "hpfc/pose.h"
#include "hpfc/status.h"

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** One revolute joint, as a URDF <joint>: its frame placed in the parent's frame by
 *  origin xyz/rpy, rotating about axis (joint frame; normalised by hpfc_chain_init). */
typedef struct {
    double xyz[3];
    double rpy[3];
    double axis[3];
    double lower, upper;    /**< position limits, rad (lower < upper) */
    double vel_max;         /**< rad/s, > 0 */
    double acc_max;         /**< rad/s^2, > 0, or 0 when the maker publishes none */
    double effort_max;      /**< N m, > 0, or 0 when unknown (a URDF that gives none) */
} hpfc_joint;

/** Exact structure of a fixed rotation R, found by hpfc_chain_init (exact zeros and
 *  ones only: an angle of 1.5707963 is not taken for pi/2). */
enum {
    HPFC_ROT_GENERAL = 0,   /**< no structure used */
    HPFC_ROT_IDENTITY = 1,  /**< R = I */
    HPFC_ROT_FIX_X = 2,     /**< row and column 0 of R are e_x: a rotation about x */
    HPFC_ROT_FIX_Y = 3,     /**< row and column 1 are e_y */
    HPFC_ROT_FIX_Z = 4,     /**< row and column 2 are e_z */
    HPFC_ROT_SAME = 5       /**< (tcp_kind only) flange_to_tcp.R == flange.R */
};

/** A serial chain base -> joint 1 .. joint n -> flange -> sensor -> TCP.
 *
 *  The kinematics use what hpfc_chain_init derives from the description (n, every
 *  joint's xyz, rpy and axis, base, flange, sensor, tcp), never the description itself.
 *  hpfc_chain_init therefore also keeps a fingerprint of those fields, and a chain whose
 *  description was edited afterwards (a joint origin, the tool, the base; also through
 *  hpfc_ctrl.chain after hpfc_init) is refused with HPFC_E_CHAIN by hpfc_kin_eval,
 *  hpfc_kin_fk and hpfc_step until hpfc_chain_init runs again: it never runs on the old
 *  transforms unnoticed. The joint limits are not in the fingerprint: nothing is derived
 *  from them, every user reads them as they are. */
typedef struct {
    int n;                              /**< number of joints, 1..HPFC_MAX_DOF */
    hpfc_joint joint[HPFC_MAX_DOF];
    hpfc_pose base;                     /**< world/base -> frame of joint 1's parent */
    hpfc_pose flange;                   /**< last joint frame -> flange (fixed) */
    hpfc_pose sensor;                   /**< flange -> F/T sensor measurement frame */
    hpfc_pose tcp;                      /**< sensor frame -> TCP (tool z = tool axis) */
    /* Filled by hpfc_chain_init from the fields above; read-only afterwards. */
    hpfc_pose origin[HPFC_MAX_DOF];     /**< joint i's origin transform */
    hpfc_pose flange_to_tcp;            /**< flange * sensor * tcp */
    /* Also filled by hpfc_chain_init: exact structure of the fixed transforms, which
     * hpfc_kin_eval and hpfc_kin_fk use to skip products by exact zeros and ones. */
    hpfc_pose base_origin;              /**< base * origin[0] */
    int origin_kind[HPFC_MAX_DOF];      /**< kind (HPFC_ROT_*) of origin[i].R; of
                                             base_origin.R for i = 0 */
    int axis_is_z[HPFC_MAX_DOF];        /**< 1 when joint i's axis is exactly (0, 0, 1) */
    int flange_kind;                    /**< kind of flange.R */
    int tcp_kind;                       /**< kind of flange_to_tcp.R, or HPFC_ROT_SAME
                                             when it equals flange.R exactly */
    int ready;                          /**< 1 after a successful hpfc_chain_init */
    uint64_t fingerprint;               /**< the description fold hpfc_chain_is_current
                                             compares with */
} hpfc_chain;

/** Result of one kinematics evaluation. Twists are [v; w]: v the velocity of the TCP
 *  point, w the angular velocity. */
typedef struct {
    int n;
    hpfc_pose tcp;                      /**< base -> TCP */
    hpfc_pose flange;                   /**< base -> flange */
    hpfc_pose frame[HPFC_MAX_DOF];      /**< base -> joint i frame, at q */
    double J[6][HPFC_MAX_DOF];          /**< base-frame geometric Jacobian of the TCP */
    double Jn[6][HPFC_MAX_DOF];         /**< the same twist expressed in the TCP frame */
} hpfc_kin;

/** Validates the description (finite numbers, non-zero axes, lower < upper, positive
 *  limits, proper rotations), normalises the axes, precomputes the fixed transforms and
 *  takes the fingerprint of the description. HPFC_E_CHAIN on any bad field. */
hpfc_status hpfc_chain_init(hpfc_chain *c);

/** 1 when c is initialised and its description is bit for bit the one hpfc_chain_init
 *  last saw (0 for NULL). A fold of the fields' bit patterns: any change of one field
 *  is found, and so is an exchange of two components of one vector or rotation, or of
 *  two joints; only edits contrived to cancel out are not. About one instruction per
 *  field: some 145 for 7 joints, which hpfc_step pays every period. */
int hpfc_chain_is_current(const hpfc_chain *c);

/** Sets the fixed flange -> sensor and sensor -> TCP transforms (URDF xyz/rpy) and
 *  re-initialises the chain. HPFC_E_CHAIN on NaN/Inf in the tool (chain left unchanged). */
hpfc_status hpfc_chain_set_tool(hpfc_chain *c, const double sensor_xyz[3],
                                const double sensor_rpy[3], const double tcp_xyz[3],
                                const double tcp_rpy[3]);

/** TCP pose, flange pose, joint frames and both Jacobians at q (n entries); columns and
 *  frames beyond n are zero / identity.
 *  HPFC_E_NOT_INIT if the chain is not initialised, HPFC_E_CHAIN if its description was
 *  edited since (hpfc_chain_is_current), HPFC_E_NONFINITE on NaN/Inf in q. */
hpfc_status hpfc_kin_eval(const hpfc_chain *c, const double *q, hpfc_kin *out);

/** The TCP's bias acceleration dJ/dt qd at joint velocities qd (n entries), from a
 *  hpfc_kin_eval result k of the same q: the part of the TCP's acceleration that the
 *  joint accelerations do not make, J qdd + dJ/dt qd. base = [linear; angular] in the
 *  base frame (d/dt of J qd); tool = d/dt of Jn qd, the same in the rotating TCP frame
 *  (the linear part also loses omega x v). No checks: k must be valid, qd finite. */
void hpfc_kin_bias(const hpfc_kin *k, const double *qd, double base[6], double tool[6]);

/** TCP pose only (cheaper: no Jacobian); the same checks. */
hpfc_status hpfc_kin_fk(const hpfc_chain *c, const double *q, hpfc_pose *tcp);

#ifdef __cplusplus
}
#endif

#endif
