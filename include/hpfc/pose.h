/* Rigid transforms and rotations: URDF xyz/rpy origins, composition, and the
 * rotation-vector (log/exp) maps used for orientation errors. */
#ifndef HPFC_POSE_H
#define HPFC_POSE_H

#include "hpfc/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A rigid transform: x_parent = R x_child + p. */
typedef struct {
    double p[3];
    double R[3][3];
} hpfc_pose;

/** Identity transform. */
void hpfc_pose_identity(hpfc_pose *T);
/** URDF origin: R = Rz(yaw) Ry(pitch) Rx(roll), p = xyz. HPFC_E_NONFINITE on NaN/Inf. */
hpfc_status hpfc_pose_from_xyz_rpy(const double xyz[3], const double rpy[3], hpfc_pose *T);
/** C = A B (C may alias A or B). */
void hpfc_pose_mul(const hpfc_pose *A, const hpfc_pose *B, hpfc_pose *C);
/** B = A^-1 (B may alias A). */
void hpfc_pose_inv(const hpfc_pose *A, hpfc_pose *B);
/** R = exp([w]x), the rotation by |w| about w/|w| (Rodrigues; exact near w = 0). */
void hpfc_rot_exp(const double w[3], double R[3][3]);
/** w = log(R) as a rotation vector, |w| in [0, pi]; robust near 0 and near pi.
 *  R must be a rotation matrix (orthonormal, det +1) to round-off. */
void hpfc_rot_log(const double R[3][3], double w[3]);
/** w = log(Ra Rb'): the rotation vector (base frame) that takes Rb to Ra. */
void hpfc_rot_err(const double Ra[3][3], const double Rb[3][3], double w[3]);
/** Roll, pitch, yaw with R = Rz(yaw) Ry(pitch) Rx(roll). */
void hpfc_rot_rpy(const double rpy[3], double R[3][3]);
/** 1 when every entry of T is finite. */
int hpfc_pose_is_finite(const hpfc_pose *T);
/** 1 when R is finite and a proper rotation: |R'R - I| <= tol entry by entry and
 *  |det R - 1| <= tol. A reflection (det -1) is orthonormal but is not a rotation. */
int hpfc_rot_is_proper(const double R[3][3], double tol);

/** The tolerance the library gives hpfc_rot_is_proper wherever it checks a rotation:
 *  the chain's fixed rotations (hpfc_chain_init), the reference orientation
 *  (hpfc_step) and the sensor mount (hpfc_wrench_to_tcp). A rotation from URDF rpy
 *  angles or from a caller's own products is orthonormal to about 1e-15; 1e-6 still
 *  takes one whose entries were rounded to seven digits, and refuses a shear, a scale
 *  or a reflection that nobody meant as a rotation. */
#define HPFC_ROT_TOL 1e-6

#ifdef __cplusplus
}
#endif

#endif
