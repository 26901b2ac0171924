/* The port contract: how the real-time loop reaches a robot's joints and its force/
 * torque sensor, whatever the transport. One table of functions per transport (sim,
 * udp, socketcan, and a fault-injecting wrapper); the core never sees any of it. */
#ifndef HPFC_PORT_H
#define HPFC_PORT_H

#include <stddef.h>
#include <stdint.h>

#include "hpfc/config.h"

/** Results of port calls. 0 is success; negative values are errors. */
typedef enum {
    HPFC_PORT_OK = 0,
    HPFC_PORT_NO_DATA = 1,        /**< nothing new arrived (not an error by itself) */
    HPFC_PORT_E_ARG = -1,         /**< bad argument or configuration */
    HPFC_PORT_E_IO = -2,          /**< the OS refused (socket, bind, send): see err */
    HPFC_PORT_E_PROTO = -3,       /**< a malformed or unexpected message was received */
    HPFC_PORT_E_TIMEOUT = -4,     /**< a handshake or start command got no answer, or a
                                       stream fell silent for longer than its timeout */
    HPFC_PORT_E_DEVICE = -5,      /**< the device reports a fault (drive fault, sensor status) */
    HPFC_PORT_E_STATE = -6        /**< called in the wrong state (not open, not enabled) */
} hpfc_port_result;

const char *hpfc_port_result_str(int r);

/** Joint state as the drives reported it. */
typedef struct {
    uint64_t t_ns;                 /**< monotonic time of reception (port clock) */
    uint32_t seq;                  /**< the robot's cycle counter (echoed in commands) */
    uint32_t robot_flags;          /**< HPFC_PORT_ROBOT_STOPPED: the robot side stopped on
                                        its own (miss counter, stop request, fault) */
    uint32_t robot_missed;         /**< the robot side's miss count, 0 if not reported */
    int n;
    double q[HPFC_MAX_DOF];        /**< rad */
    double qd[HPFC_MAX_DOF];       /**< rad/s */
    uint32_t enabled_mask;         /**< bit i: joint i is enabled and follows commands */
    uint32_t fault_mask;           /**< bit i: joint i reports a fault */
} hpfc_port_joints;

#define HPFC_PORT_ROBOT_STOPPED 0x1u

/** One force/torque sample in the sensor's own frame and sign (the load on the sensor). */
typedef struct {
    uint64_t t_ns;                 /**< monotonic time of reception */
    uint32_t seq;                  /**< the sensor's record sequence number */
    double w[6];                   /**< N, N m */
    uint32_t status;               /**< device status word (0 = healthy for ATI RDT) */
    int healthy;                   /**< 1 when status says the reading is valid */
} hpfc_port_wrench;

/** Counters every port keeps (monotonic since open). */
typedef struct {
    uint64_t joint_msgs, wrench_msgs, cmds_sent;
    uint64_t wrench_lost, wrench_dup_or_old, joint_lost, joint_dup_or_old;
    uint64_t rejected;             /**< malformed or foreign messages dropped */
    uint64_t device_faults;
    uint64_t unrequested_bias;     /**< the sensor re-zeroed without being asked (another
                                        host's bias command): reported as a device fault */
} hpfc_port_stats;

typedef enum { HPFC_CMD_VELOCITY = 0, HPFC_CMD_POSITION = 1 } hpfc_cmd_kind;

/** A command to the joints: velocities (rad/s) or positions (rad). */
typedef struct {
    hpfc_cmd_kind kind;
    int n;
    double v[HPFC_MAX_DOF];
    uint32_t echo_seq;             /**< seq of the joint state this command answers (a
                                        transport may echo its last state read instead:
                                        the same in a read-then-write loop) */
    int stop;                      /**< 1: the controller stops; the robot side must halt */
} hpfc_port_cmd;

typedef struct hpfc_port hpfc_port;

/** The table a transport fills. Every function returns a hpfc_port_result and writes a
 *  reason into port->err on an error. None blocks longer than its timeout (within
 *  poll()'s 1 ms resolution). */
typedef struct {
    const char *name;
    /** Latest joint state, waiting up to timeout_ns for one newer than the last read. */
    int (*read_joints)(hpfc_port *p, hpfc_port_joints *out, uint64_t timeout_ns);
    /** Latest sensor sample (non-blocking: drains what arrived, keeps the newest). */
    int (*read_wrench)(hpfc_port *p, hpfc_port_wrench *out);
    /** Sends a command. The caller has already checked it (finite, within limits). */
    int (*write_cmd)(hpfc_port *p, const hpfc_port_cmd *cmd);
    /** Asks the sensor to re-zero (software bias) where it can; HPFC_PORT_E_STATE if not. */
    int (*bias_sensor)(hpfc_port *p);
    /** Releases sockets and state; safe to call twice. */
    void (*close)(hpfc_port *p);
} hpfc_port_ops;

struct hpfc_port {
    const hpfc_port_ops *ops;
    void *impl;                    /**< the transport's own state (caller-provided storage
                                        or owned by the transport; see each *_open) */
    hpfc_port_stats stats;
    uint64_t (*now_ns)(void);      /**< the port's monotonic clock (tests inject one) */
    char err[256];
};

/** CLOCK_MONOTONIC in ns. */
uint64_t hpfc_port_clock_ns(void);

#endif
