/* Robot side of HPJ v1 over a UDP socket (IPv4), for hpfc-plant or a bridge to real
 * drives: serves one controller per session its joint state each cycle, follows the
 * commands the rules and the arm's limits accept, stops the arm otherwise. */
#ifndef HPFC_JPROTO_SERVER_H
#define HPFC_JPROTO_SERVER_H

#include <stdint.h>
#include <netinet/in.h>

#include "jproto.h"
#include "port.h"            /* HPFC_PORT_* result codes */

/** Server configuration; hpfc_jproto_server_config_default() fills all but n. */
typedef struct {
    const char *bind_addr;      /**< dotted IPv4; NULL: "127.0.0.1" */
    uint16_t port;              /**< 0: any free port (tests); the default is 49200 */
    const char *peer_addr;      /**< the controller: states go there and only its
                                     datagrams are looked at; NULL: pinned to the source
                                     of the first well-formed command */
    uint16_t peer_port;         /**< with peer_addr */
    int n;                      /**< joints, 1..7 */
    uint32_t max_age;           /**< 0: 2 */
    uint32_t max_missed;        /**< 0: 20 */
    uint32_t first_cycle;       /**< cycle of the first state */
    hpfc_jproto_limits limits;  /**< the arm's limits commands must keep (all 0: none
                                     checked) */
} hpfc_jproto_server_config;

/** What the robot side does now. */
typedef enum {
    HPFC_JPROTO_MODE_HOLD = 0,      /**< no command to follow (none yet, or stopped):
                                         bring the joints to rest within the configured
                                         deceleration and hold them */
    HPFC_JPROTO_MODE_VELOCITY = 1,  /**< v in rad/s */
    HPFC_JPROTO_MODE_POSITION = 2   /**< v in rad */
} hpfc_jproto_mode;

typedef struct {
    hpfc_jproto_mode mode;
    int n;
    double v[HPFC_JPROTO_MAX_N];    /**< 0 in HOLD */
    uint32_t echo_cycle, seq;       /**< of the command followed (0 in HOLD) */
} hpfc_jproto_active_cmd;

typedef struct {
    uint64_t rx;                /**< datagrams received, foreign ones included */
    uint64_t foreign;           /**< from another source than the pinned controller:
                                     dropped before decoding */
    uint64_t accepted;          /**< commands accepted (fresh, in order, n right, within
                                     the limits) */
    uint64_t over_limit;        /**< fresh and in order but beyond the limits: refused,
                                     and the robot side stopped */
    uint64_t rejected;          /**< malformed or n mismatch (decode failed) */
    uint64_t future, stale;     /**< well formed but echo not in the last max_age */
    uint64_t dup_or_reordered;  /**< well formed, fresh, but not newer than accepted */
    uint64_t missed_cycles;     /**< cycles counted as missed (total, never reset) */
    uint64_t stops;             /**< transitions to stopped */
    uint64_t states_sent, send_errors;
    uint64_t bad_states;        /**< states refused for a non-finite value (a fault) */
} hpfc_jproto_server_stats;

/** Caller-owned; no heap. Fields are read-only to the caller. */
typedef struct {
    int fd;                     /**< -1 when closed */
    hpfc_jproto_robot robot;    /**< the session: robot.pinned says peer is valid */
    struct sockaddr_in peer;    /**< the controller */
    struct sockaddr_in last_foreign;    /**< last foreign source (stats.foreign > 0) */
    hpfc_jproto_active_cmd cmd;
    hpfc_jproto_server_stats stats;
    int last_reject;            /**< hpfc_jproto_rc of the last command rejected */
    int limit_joint;            /**< of the last command beyond the limits: its joint */
    double limit_value;         /**<   and its value there */
    uint8_t rx[256];            /**< bigger than any message: one byte too long shows */
    uint8_t tx[HPFC_JPROTO_STATE_MAX_LEN];
    char err[160];
} hpfc_jproto_server;

/** 127.0.0.1:49200, n unset, max_age 2, max_missed 20, first cycle 0, peer pinned at
 *  the first well-formed command, no limits. */
void hpfc_jproto_server_config_default(hpfc_jproto_server_config *cfg);

/** Binds a non-blocking UDP socket. HPFC_PORT_OK, HPFC_PORT_E_ARG (n, max_age, an
 *  address, a peer without port, bad limits), HPFC_PORT_E_IO (socket, bind: see
 *  s->err). */
int hpfc_jproto_server_open(hpfc_jproto_server *s, const hpfc_jproto_server_config *cfg);

/** Drains received datagrams without blocking (hpfc_jproto_robot_rx on each): those
 *  from another source than the pinned controller are counted in stats.foreign and
 *  dropped undecoded, stop requests included; the first well-formed command pins its
 *  source unless a peer is configured; the stop bit acts at once; a command beyond the
 *  limits stops the robot side. HPFC_PORT_OK if at least one command was accepted,
 *  HPFC_PORT_NO_DATA if none, HPFC_PORT_E_IO. Call it any number of times a cycle. */
int hpfc_jproto_server_poll(hpfc_jproto_server *s);

/** Once per robot cycle: ends the current cycle (counts a miss, stops at max_missed),
 *  starts the next and sends its state to the peer. HPFC_PORT_OK; HPFC_PORT_NO_DATA
 *  when no peer is pinned yet (the cycle still advances); HPFC_PORT_E_IO. A NaN or an
 *  infinity in q or qd is a fault of the robot side: it stops (HPFC_JPROTO_STOP_FAULT),
 *  counts stats.bad_states and returns HPFC_PORT_E_ARG without ending the cycle, so
 *  that the caller can send its last finite state, now flagged stopped, instead. */
int hpfc_jproto_server_send_state(hpfc_jproto_server *s, const double *q,
                                  const double *qd, uint32_t enabled_mask,
                                  uint32_t fault_mask, uint64_t t_ns);

/** The command to follow now (HPFC_JPROTO_MODE_HOLD when none or stopped). */
void hpfc_jproto_server_command(const hpfc_jproto_server *s, hpfc_jproto_active_cmd *out);

/** 1 if stopped; *reason (may be NULL) gets a hpfc_jproto_stop_reason. */
int hpfc_jproto_server_stopped(const hpfc_jproto_server *s, int *reason);
/** The robot side's own stop (drive fault, e-stop): same effect as a miss stop. */
void hpfc_jproto_server_stop(hpfc_jproto_server *s, hpfc_jproto_stop_reason reason);
/** Clears the stop; commands are followed again from the next accepted one. The
 *  pinned controller stays. */
void hpfc_jproto_server_restart(hpfc_jproto_server *s);
/** Ends the session: a restart that also releases a learned pin (a configured peer
 *  stays): no state is sent until the next well-formed command pins a controller. */
void hpfc_jproto_server_end_session(hpfc_jproto_server *s);
/** 1 and *out (may be NULL) the controller when one is pinned, else 0. */
int hpfc_jproto_server_peer(const hpfc_jproto_server *s, struct sockaddr_in *out);

/** The current miss count (what the next state would carry, before its cycle ends). */
uint32_t hpfc_jproto_server_missed(const hpfc_jproto_server *s);
/** Cycle of the last state sent. */
uint32_t hpfc_jproto_server_cycle(const hpfc_jproto_server *s);
/** The bound port (host order), 0 if unknown. */
uint16_t hpfc_jproto_server_port(const hpfc_jproto_server *s);

/** Closes the socket; safe to call twice. */
void hpfc_jproto_server_close(hpfc_jproto_server *s);

#endif
