/* Built-in arm models (hpfc/robots.h), numbers exactly as in the sources (docs/robots.md):
 * RethinkRobotics/sawyer_robot @d1ef3d0c : sawyer_description/urdf/sawyer_base.urdf.xacro;
 * frankaemika/franka_ros @c11f000c : franka_description/robots/common/franka_arm.xacro
 * (= Craig DH of frankaemika/docs @1da6bd33 : source/control_parameters.rst);
 * IFL-CAMP/iiwa_stack @44f9d13c : iiwa_description/urdf/iiwa14.xacro. */
#include "hpfc/robots.h"

#include <stddef.h>
#include <string.h>

#define HPFC_ROB_PI 3.14159265358979323846
#define HPFC_ROB_PI_2 (0.5 * HPFC_ROB_PI)
/* Sawyer's URDF writes pi/2 as 1.57079632679 in the joints, 1.570796 in right_hand. */
#define SAWYER_PI_2 1.57079632679

typedef struct {
    double xyz[3];
    double rpy[3];
    double lower, upper, vel, acc, effort;
} robot_row;

/* Fills c from n rows (axes local z), the flange origin, identity base, sensor and TCP. */
static hpfc_status build(hpfc_chain *c, const robot_row *rows, int n,
                         const double flange_xyz[3], const double flange_rpy[3])
{
    int i, k;
    hpfc_status st;
    if (c == NULL) {
        return HPFC_E_NULL;
    }
    memset(c, 0, sizeof *c);
    c->n = n;
    for (i = 0; i < n; ++i) {
        hpfc_joint *j = &c->joint[i];
        for (k = 0; k < 3; ++k) {
            j->xyz[k] = rows[i].xyz[k];
            j->rpy[k] = rows[i].rpy[k];
        }
        j->axis[0] = 0.0;
        j->axis[1] = 0.0;
        j->axis[2] = 1.0;
        j->lower = rows[i].lower;
        j->upper = rows[i].upper;
        j->vel_max = rows[i].vel;
        j->acc_max = rows[i].acc;
        j->effort_max = rows[i].effort;
    }
    hpfc_pose_identity(&c->base);
    st = hpfc_pose_from_xyz_rpy(flange_xyz, flange_rpy, &c->flange);
    if (st != HPFC_OK) {
        return st;
    }
    hpfc_pose_identity(&c->sensor);
    hpfc_pose_identity(&c->tcp);
    return hpfc_chain_init(c);
}

hpfc_status hpfc_robot_sawyer(hpfc_chain *c)
{
    /* base -> right_arm_base_link is the identity (right_arm_mount). acc: unpublished. */
    static const robot_row rows[7] = {
        {{0.0, 0.0, 0.08}, {0.0, 0.0, 0.0}, -3.0503, 3.0503, 1.74, 0.0, 80.0},
        {{0.081, 0.05, 0.237}, {-SAWYER_PI_2, SAWYER_PI_2, 0.0}, -3.8095, 2.2736, 1.328, 0.0, 80.0},
        {{0.0, -0.14, 0.1425}, {SAWYER_PI_2, 0.0, 0.0}, -3.0426, 3.0426, 1.957, 0.0, 40.0},
        {{0.0, -0.042, 0.26}, {-SAWYER_PI_2, 0.0, 0.0}, -3.0439, 3.0439, 1.957, 0.0, 40.0},
        {{0.0, -0.125, -0.1265}, {SAWYER_PI_2, 0.0, 0.0}, -2.9761, 2.9761, 3.485, 0.0, 9.0},
        {{0.0, 0.031, 0.275}, {-SAWYER_PI_2, 0.0, 0.0}, -2.9761, 2.9761, 3.485, 0.0, 9.0},
        {{0.0, -0.11, 0.1053}, {-SAWYER_PI_2, -0.17453, 3.1416}, -4.7124, 4.7124, 4.545, 0.0, 9.0},
    };
    static const double flange_xyz[3] = {0.0, 0.0, 0.0245};
    static const double flange_rpy[3] = {0.0, 0.0, 1.570796};
    /* The paper's tool (derived, see docs/robots.md): ATI Nano25 21.6 mm thick on the
     * flange, a 10 mm tool on the sensor, axes parallel to the flange's. */
    static const double sensor_xyz[3] = {0.0, 0.0, 0.0216};
    static const double tcp_xyz[3] = {0.0, 0.0, 0.010};
    static const double zero[3] = {0.0, 0.0, 0.0};
    hpfc_status st = build(c, rows, 7, flange_xyz, flange_rpy);
    if (st != HPFC_OK) {
        return st;
    }
    return hpfc_chain_set_tool(c, sensor_xyz, zero, tcp_xyz, zero);
}

hpfc_status hpfc_robot_panda(hpfc_chain *c)
{
    /* franka_arm.xacro origins (the Craig DH rows a, d, alpha as URDF xyz/rpy). */
    static const robot_row rows[7] = {
        {{0.0, 0.0, 0.333}, {0.0, 0.0, 0.0}, -2.8973, 2.8973, 2.175, 15.0, 87.0},
        {{0.0, 0.0, 0.0}, {-HPFC_ROB_PI_2, 0.0, 0.0}, -1.7628, 1.7628, 2.175, 7.5, 87.0},
        {{0.0, -0.316, 0.0}, {HPFC_ROB_PI_2, 0.0, 0.0}, -2.8973, 2.8973, 2.175, 10.0, 87.0},
        {{0.0825, 0.0, 0.0}, {HPFC_ROB_PI_2, 0.0, 0.0}, -3.0718, -0.0698, 2.175, 12.5, 87.0},
        {{-0.0825, 0.384, 0.0}, {-HPFC_ROB_PI_2, 0.0, 0.0}, -2.8973, 2.8973, 2.61, 15.0, 12.0},
        {{0.0, 0.0, 0.0}, {HPFC_ROB_PI_2, 0.0, 0.0}, -0.0175, 3.7525, 2.61, 20.0, 12.0},
        {{0.088, 0.0, 0.0}, {HPFC_ROB_PI_2, 0.0, 0.0}, -2.8973, 2.8973, 2.61, 20.0, 12.0},
    };
    static const double flange_xyz[3] = {0.0, 0.0, 0.107};
    static const double flange_rpy[3] = {0.0, 0.0, 0.0};
    return build(c, rows, 7, flange_xyz, flange_rpy);
}

hpfc_status hpfc_robot_iiwa14(hpfc_chain *c)
{
    /* acc: unpublished. */
    static const robot_row rows[7] = {
        {{0.0, 0.0, 0.1575}, {0.0, 0.0, 0.0}, -2.9671, 2.9671, 1.4835, 0.0, 320.0},
        {{0.0, 0.0, 0.2025}, {HPFC_ROB_PI_2, 0.0, HPFC_ROB_PI}, -2.0944, 2.0944, 1.4835, 0.0, 320.0},
        {{0.0, 0.2045, 0.0}, {HPFC_ROB_PI_2, 0.0, HPFC_ROB_PI}, -2.9671, 2.9671, 1.7453, 0.0, 176.0},
        {{0.0, 0.0, 0.2155}, {HPFC_ROB_PI_2, 0.0, 0.0}, -2.0944, 2.0944, 1.3090, 0.0, 176.0},
        {{0.0, 0.1845, 0.0}, {-HPFC_ROB_PI_2, HPFC_ROB_PI, 0.0}, -2.9671, 2.9671, 2.2689, 0.0, 110.0},
        {{0.0, 0.0, 0.2155}, {HPFC_ROB_PI_2, 0.0, 0.0}, -2.0944, 2.0944, 2.3562, 0.0, 40.0},
        {{0.0, 0.081, 0.0}, {-HPFC_ROB_PI_2, HPFC_ROB_PI, 0.0}, -3.0543, 3.0543, 2.3562, 0.0, 40.0},
    };
    static const double flange_xyz[3] = {0.0, 0.0, 0.045};
    static const double flange_rpy[3] = {0.0, 0.0, 0.0};
    return build(c, rows, 7, flange_xyz, flange_rpy);
}

/* Home postures: in front of the arm, flange pointing straight down (docs/robots.md). */
static const double sawyer_home[7] = {0.003, -0.577, 0.002, 2.044, 0.104, 0.067, 3.382};
static const double panda_home[7] = {0.0, -0.785398163397448, 0.0, -2.35619449019234, 0.0,
                                     1.5707963267949, 0.785398163397448};
static const double iiwa14_home[7] = {0.0, 0.785398163397448, 0.0, -1.5707963267949, 0.0,
                                      0.785398163397448, 0.0};

hpfc_status hpfc_robot_home_by_name(const char *name, double q[HPFC_MAX_DOF])
{
    const double *h = NULL;
    if (name == NULL || q == NULL) {
        return HPFC_E_NULL;
    }
    if (strcmp(name, "sawyer") == 0) {
        h = sawyer_home;
    } else if (strcmp(name, "panda") == 0) {
        h = panda_home;
    } else if (strcmp(name, "iiwa14") == 0) {
        h = iiwa14_home;
    } else {
        return HPFC_E_NOT_FOUND;
    }
    /* entries beyond the seven joints (a build with a larger HPFC_MAX_DOF) are zero */
    memset(q, 0, HPFC_MAX_DOF * sizeof *q);
    memcpy(q, h, 7 * sizeof *q);
    return HPFC_OK;
}

hpfc_status hpfc_robot_by_name(const char *name, hpfc_chain *c)
{
    if (name == NULL || c == NULL) {
        return HPFC_E_NULL;
    }
    if (strcmp(name, "sawyer") == 0) {
        return hpfc_robot_sawyer(c);
    }
    if (strcmp(name, "panda") == 0) {
        return hpfc_robot_panda(c);
    }
    if (strcmp(name, "iiwa14") == 0) {
        return hpfc_robot_iiwa14(c);
    }
    return HPFC_E_NOT_FOUND;
}
