/* What the SUNDIALS CVODE compliant-contact plant (cvode_plant.c) offers beyond the
 * plant contract of plant.h: contact onset/loss counts from its root finding, the
 * contact geometry of each body, solver statistics, and the joint disturbance it adds. */
#ifndef HPFC_SIM_CVODE_PLANT_H
#define HPFC_SIM_CVODE_PLANT_H

#include "plant.h"

/** Bodies are numbered 0 = the target, 1 + i = obstacle i. */
#define SIM_CVODE_MAX_BODIES (1 + SIM_MAX_OBST)

/** Event counts and solver work since sim_plant_cvode_create. A body that is already
 *  touching the tool at creation is not an onset; a body that appears (t_on) touching
 *  the tool, or vanishes (t_off) while touching, is one onset / one loss. */
typedef struct {
    int onsets, losses;                      /**< all bodies */
    int body_onsets[SIM_CVODE_MAX_BODIES];
    int body_losses[SIM_CVODE_MAX_BODIES];
    double t_last_onset, t_last_loss;        /**< s; -1e300 before the first */
    long roots;                              /**< CVODE root returns */
    long reinits;                            /**< CVodeReInit calls (command changes, events) */
    long steps;                              /**< CVODE internal steps */
    long rhs_evals;                          /**< right-hand side evaluations */
    long g_evals;                            /**< root-function evaluations */
    long ccd_calls;                          /**< ccdMPRPenetration calls made */
} sim_cvode_info;

/** Contact of the tool with one body at the plant's current state. Base frame, SI. */
typedef struct {
    int present;            /**< the body exists now (t_on <= t < t_off) */
    int touching;           /**< the tool and the body intersect */
    int face_model;         /**< 1: tool face on a surface (target only): elastic bed over
                                 the face disc; 0: point contact at libccd's position */
    double gap;             /**< the root function: -depth when touching, else a positive
                                 separation (a lower bound, exact for face-type gaps), m */
    double depth;           /**< penetration depth: the shortest translation along the
                                 normal that frees the tool (deepest tool point), m */
    double normal[3];       /**< unit contact normal, out of the body towards the tool */
    double point[3];        /**< where the contact force acts (face model: the TCP) */
    int from_ccd;           /**< normal and point are libccd's (an edge or corner contact);
                                 0: the separating-axis check won (face contacts) */
    double depth_c;         /**< face model: depth of the face centre (TCP) along normal, m */
    double tilt[2];         /**< face model: rotation vector from the aligned pose to the
                                 tool's, components on tool x and y, rad */
    double area_frac;       /**< face model: fraction of the face in contact, 0..1 */
    double Fn;              /**< normal force magnitude on the tool (>= 0), N */
    double F[3];            /**< contact force on the tool (normal + friction), N */
    double M_tcp[3];        /**< contact moment on the tool about the TCP, N m */
    double v_t[3];          /**< sliding velocity of the tool relative to the body, m/s */
} sim_cvode_contact;

/** Contact onsets and losses since creation (either pointer may be NULL).
 *  0, or -1 if p is not a CVODE plant. */
int sim_plant_cvode_events(const sim_plant *p, int *onsets, int *losses);

/** Event counts, their last times and solver statistics. 0, or -1 if p is not a CVODE
 *  plant. */
int sim_plant_cvode_info(const sim_plant *p, sim_cvode_info *info);

/** Contact of the tool with body (0 target, 1 + i obstacle i) at the current state,
 *  evaluated afresh. 0, or -1 (p not a CVODE plant, body out of range, kinematics
 *  failure; p->err says which). */
int sim_plant_cvode_contact(sim_plant *p, int body, sim_cvode_contact *c);

/** The joint acceleration disturbance d_c,joint(t) the plant adds, rad/s^2:
 *  s->dist_amp * sin(2 pi s->dist_freq t + sim_plant_cvode_dist_phase(joint)). */
double sim_plant_cvode_disturbance(const sim_scene *s, int joint, double t);

/** Fixed phase of joint's disturbance, rad: joint times the golden angle, so no two
 *  joints are in phase. */
double sim_plant_cvode_dist_phase(int joint);

#endif
