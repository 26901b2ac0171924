/* Controller side of HPJ v1 over a UDP socket (IPv4): receives the robot's joint state,
 * keeps the newest valid one, answers it with a command. The joint half of the udp
 * port; caller-owned storage, no heap, time from the caller's clock. */
#ifndef HPFC_JPROTO_CLIENT_H
#define HPFC_JPROTO_CLIENT_H

#include <stdint.h>
#include <netinet/in.h>

#include "jproto.h"
#include "port.h"

/** Client configuration; hpfc_jproto_client_config_default() fills all but robot_addr
 *  and n, which have no safe default. */
typedef struct {
    const char *local_addr;     /**< dotted IPv4 to bind; NULL: "0.0.0.0" */
    uint16_t local_port;        /**< 0: any free port */
    const char *robot_addr;     /**< dotted IPv4 of the robot side; required */
    uint16_t robot_port;        /**< 0: HPFC_JPROTO_DEFAULT_PORT (49200) */
    int n;                      /**< the robot's joints, 1..7 */
    uint64_t (*now_ns)(void);   /**< monotonic clock; NULL: CLOCK_MONOTONIC */
    hpfc_port_stats *stats;     /**< counters to update (joint_msgs, joint_lost,
                                     joint_dup_or_old, rejected, cmds_sent); NULL: the
                                     client's own */
} hpfc_jproto_client_config;

/** Caller-owned; no heap. Fields are read-only to the caller. */
typedef struct {
    int fd;                     /**< -1 when closed */
    int n;
    struct sockaddr_in robot;
    uint64_t (*now_ns)(void);
    hpfc_port_stats *stats;
    hpfc_port_stats own_stats;
    hpfc_jproto_tracker trk;
    int have_state;             /**< last holds a valid state */
    int fresh;                  /**< last has not been returned by recv/wait yet */
    hpfc_jproto_state last;
    uint64_t last_rx_ns;        /**< our clock when last was received */
    uint32_t seq;               /**< next command's seq */
    int last_reject;            /**< hpfc_jproto_rc of the last datagram failing decode */
    uint64_t foreign;           /**< datagrams not from the robot address (in rejected) */
    uint8_t rx[256];            /**< bigger than any message: one byte too long shows */
    uint8_t tx[HPFC_JPROTO_CMD_MAX_LEN];
    char err[160];              /**< reason of the last HPFC_PORT_E_* */
} hpfc_jproto_client;

/** Fills the defaults: local 0.0.0.0:any, robot port 49200; robot_addr and n unset. */
void hpfc_jproto_client_config_default(hpfc_jproto_client_config *cfg);

/** Opens a non-blocking UDP socket bound to the local address. HPFC_PORT_OK,
 *  HPFC_PORT_E_ARG (bad address, n), HPFC_PORT_E_IO (socket, bind: see c->err). */
int hpfc_jproto_client_open(hpfc_jproto_client *c, const hpfc_jproto_client_config *cfg);

/** Drains what arrived without blocking. Datagrams not from the robot address, or
 *  failing any check, count in stats->rejected; duplicate or old states in
 *  joint_dup_or_old; skipped cycles in joint_lost; used states in joint_msgs.
 *  HPFC_PORT_OK and *out (may be NULL) filled when a state newer than the last one
 *  returned is there; HPFC_PORT_NO_DATA if not; HPFC_PORT_E_IO. */
int hpfc_jproto_client_recv(hpfc_jproto_client *c, hpfc_port_joints *out);

/** As recv, waiting up to timeout_ns for a new state (poll(), whose timeout is in ms:
 *  rounded up, so it may wait up to 1 ms longer but never gives up early).
 *  HPFC_PORT_NO_DATA when nothing new came in time; bounded in wall time even if the
 *  clock does not advance. */
int hpfc_jproto_client_wait(hpfc_jproto_client *c, hpfc_port_joints *out,
                            uint64_t timeout_ns);

/** Sends cmd as the answer to the last state received (its cycle as echo_cycle, not
 *  cmd->echo_seq) with the next seq. HPFC_PORT_E_STATE before any state or when
 *  closed; HPFC_PORT_E_ARG for n != the robot's, a bad kind or a non-finite value;
 *  HPFC_PORT_E_IO. */
int hpfc_jproto_client_send(hpfc_jproto_client *c, const hpfc_port_cmd *cmd);

/** Makes the controller known to a robot side that learns its peer from commands: a
 *  well-formed zero-velocity command echoing the last state's cycle + 2^31 (2^31 before
 *  any state: half the counter away from a robot starting at 0), which the robot side
 *  rejects as future or stale but answers with its states. Were its counter within
 *  max_age of that echo, it would follow a zero velocity: harmless. HPFC_PORT_OK,
 *  HPFC_PORT_E_STATE (closed), HPFC_PORT_E_IO. */
int hpfc_jproto_client_hello(hpfc_jproto_client *c);

/** The last valid state (flags, missed, robot time included); NULL before any. */
const hpfc_jproto_state *hpfc_jproto_client_state(const hpfc_jproto_client *c);

/** The bound local port (host order), 0 if unknown. */
uint16_t hpfc_jproto_client_local_port(const hpfc_jproto_client *c);

/** Closes the socket; safe to call twice. */
void hpfc_jproto_client_close(hpfc_jproto_client *c);

#endif
