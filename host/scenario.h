/* Scenario files for hpfc-sim: a small INI-like format (sections, key = value, #
 * comments) that sets the plant, the controller parameters, the reference, the target,
 * obstacles, the sensor and the metrics. Format: docs/scenarios.md. */
#ifndef HPFC_SIM_SCENARIO_H
#define HPFC_SIM_SCENARIO_H

#include <stddef.h>

#include "hpfc/hpfc.h"
#include "scene.h"
#include "arm.h"
#include "cell.h"
#include "sensor_cfg.h"

typedef enum { SIM_PLANT_ODE = 0, SIM_PLANT_CVODE = 1 } sim_plant_kind;
typedef enum {
    SIM_REF_CIRCLE = 0,     /**< radius, period, phase, centre */
    SIM_REF_FIXED = 1,      /**< hold the start point */
    SIM_REF_RASTER = 2,     /**< boustrophedon over width x height with line spacing */
    SIM_REF_WAYPOINTS = 3,  /**< a polyline of 'point' keys */
    SIM_REF_SPIRAL = 4      /**< Archimedean spiral, pitch 'spacing', out to 'radius' */
} sim_ref_kind;

#define SIM_MAX_WAYPOINTS 256

typedef struct {
    char name[64];
    char robot[256];            /**< robot.model: a built-in arm's name or a URDF file */
    char file_dir[512];         /**< while a scenario file is read, its directory: a part's
                                     file or a URDF named there is relative to it (""
                                     otherwise: relative to the working directory) */
    char robot_base[HPFC_URDF_NAME_MAX], robot_tip[HPFC_URDF_NAME_MAX]; /**< URDF chain ends, "": default */
    sim_arm arm;                /**< the arm they give, with its tool, inertials, home */
    int home_set;               /**< robot.home given: arm.home is the scenario's */
    sim_plant_kind plant;
    double duration;            /**< s */
    double plant_dt;            /**< plant and sensor step, s */
    unsigned long long seed;
    double q0[HPFC_MAX_DOF];    /**< initial joints (the paper's q0; the arm's home) */
    double bias_time;           /**< software bias: mean sensor reading over this long at
                                     rest before the controller starts, s */
    hpfc_params params;         /**< controller (Ts is the control period) */
    int payload_comp;           /**< 1: remove the payload model's weight from every reading */
    hpfc_payload payload;       /**< the model (mass, com in the sensor frame); its bias
                                     is replaced by the software bias at start */
    /* reference, in the work frame: origin at the TCP at q0, base axes */
    sim_ref_kind ref;
    double ref_radius, ref_period, ref_phase;
    double ref_center[2];
    int ref_center_set;
    double ref_yaw;             /**< rad about base z; NAN: keep the yaw at q0 */
    /* polyline paths (raster, waypoints): each segment is run with a trapezoidal speed
     * profile, from rest to rest, at most ref_speed and ref_accel */
    double ref_width, ref_height, ref_spacing;  /**< raster patch from the start point, m */
    double ref_speed, ref_accel;                /**< m/s, m/s^2 */
    int n_way;
    double way[SIM_MAX_WAYPOINTS][2];           /**< waypoints, work frame, m */
    int ref_on_contact;         /**< 1: the reference's clock starts at the first contact */
    int ref_on_part;            /**< 1: the path's x, y are the target's surface coordinates
                                     and the tool follows its normal (sim_shape_chart) */
    /* contact-mode requests of the run (hpfc_mode_request), s; < 0: none */
    double retract_at, approach_at;
    /* software joint limits of the controller's chain (the plant keeps the real ones) */
    double soft_lower[HPFC_MAX_DOF], soft_upper[HPFC_MAX_DOF]; /**< NAN: the arm's own */
    /* the command guard's limits ([limits]) */
    double v_max[HPFC_MAX_DOF]; /**< rad/s, NAN: the arm's own */
    double a_max[HPFC_MAX_DOF]; /**< rad/s^2, NAN: the arm's own, else controller.qdd_max */
    double stop_time;           /**< a controlled stop ramps every joint to rest within, s */
    /* how a robot is reached and watched ([port], [watchdog]; the simulator's port is
     * in-process and reads the watchdog only) */
    sim_cell_cfg cell;
    int q0_set, ctrl_q0_set;    /**< run.q0, controller.q0 given: a new arm keeps them */
    /* world */
    sim_scene scene;            /**< in the base frame once loaded */
    sim_sensor_cfg sensor;
    /* metrics */
    int n_obst_area;
    double obst_area[SIM_MAX_OBST][4]; /**< x0 y0 x1 y1, base frame: ERT leaves out
                                            reference samples inside any of them */
    /* safety stops of the sim loop, as the authors' implementation */
    double Fz_stop, Fxy_stop;   /**< N */
    double tcp0[3];             /**< TCP at q0, base frame (the work-frame origin) */
    /* The target's, the obstacles' and the obstacle areas' positions above as given, in
     * the work frame: a new q0 or arm puts each at tcp0 + its offset, so they depend on
     * the last q0 only (moved by each difference of two TCPs, they kept the round-off of
     * every q0 before). Code that moves a body in the base frame after loading and then
     * sets run.q0 or robot.* again loses that move. */
    double target_w[3], obst_w[SIM_MAX_OBST][3], obst_area_w[SIM_MAX_OBST][4];
} sim_scenario;

/** Defaults: E1 on the ODE plant, 50 s, Ts 20 ms, plant 1 ms, the paper's q0 and
 *  Table 2, circle r 80 mm T 10 s, flat target, no obstacle, Nano25 sensor. */
int sim_scenario_default(sim_scenario *s, char *err, size_t errlen);

/** Applies a scenario file over s. Returns 0, or -1 with "file:line: message" in err. */
int sim_scenario_load(sim_scenario *s, const char *path, char *err, size_t errlen);

/** Applies one "section.key=value" override (as given to --set). */
int sim_scenario_set(sim_scenario *s, const char *assignment, char *err, size_t errlen);

/** Final checks (controller params valid, positive times, plant_dt divides Ts). */
int sim_scenario_check(const sim_scenario *s, char *err, size_t errlen);

/** robot.model, robot.base and robot.tip at once (base, tip "" for the defaults), the
 *  arm read once: a URDF whose default chain the reader would refuse can still be
 *  given with its ends. 0, or -1 with a message; the scenario keeps its arm then. */
int sim_scenario_set_arm(sim_scenario *s, const char *model, const char *base, const char *tip,
                         char *err, size_t errlen);

/** The scenario's arm (robot.model) as the plants see it (arm) and as the controller is
 *  given it (ctrl: joints.soft_lower and soft_upper applied); either may be NULL.
 *  0, or -1 with a message. */
int sim_scenario_arm(const sim_scenario *s, hpfc_chain *arm, hpfc_chain *ctrl, char *err,
                     size_t errlen);

/** The scene on the plant's clock. A scenario's times (keyframes, t_on / t_off, [mode],
 *  the reference, the log's t) count from the first control period, the end of the bias
 *  window; the plant's clock starts at the window's start. out is s->scene with every
 *  time moved by bias_time. */
void sim_scenario_plant_scene(const sim_scenario *s, sim_scene *out);

#endif
