/* HPJ v1, the joint-streaming protocol over UDP (docs/joint-udp-protocol.md), without
 * sockets or clocks: CRC-32, strict encode/decode of both messages, the controller's
 * cycle tracker, the robot side's session (its controller, acceptance, limits, misses). */
#ifndef HPFC_JPROTO_H
#define HPFC_JPROTO_H

#include <stddef.h>
#include <stdint.h>

#define HPFC_JPROTO_MAGIC        0x314A5048u   /* "HPJ1" in memory order (little-endian) */
#define HPFC_JPROTO_VERSION      1u
#define HPFC_JPROTO_TYPE_STATE   1u
#define HPFC_JPROTO_TYPE_CMD     2u
#define HPFC_JPROTO_MAX_N        7
#define HPFC_JPROTO_STATE_LEN(n) (40u + 16u * (unsigned)(n))
#define HPFC_JPROTO_CMD_LEN(n)   (20u + 8u * (unsigned)(n))
#define HPFC_JPROTO_STATE_MAX_LEN HPFC_JPROTO_STATE_LEN(HPFC_JPROTO_MAX_N)   /* 152 */
#define HPFC_JPROTO_CMD_MAX_LEN   HPFC_JPROTO_CMD_LEN(HPFC_JPROTO_MAX_N)     /* 76 */

#define HPFC_JPROTO_DEFAULT_PORT       49200u
#define HPFC_JPROTO_DEFAULT_MAX_AGE    2u
#define HPFC_JPROTO_DEFAULT_MAX_MISSED 20u
/** Consecutive successive "old" states after which the controller takes them as a
 *  restarted robot counter (doc, Rules). */
#define HPFC_JPROTO_RESYNC_RUN         3

/* State flags (byte 7). Undefined bits must be 0. */
#define HPFC_JPROTO_SF_STOPPED   0x01u
#define HPFC_JPROTO_SF_DEFINED   0x01u
/* Command flags (byte 7). Undefined bits must be 0. */
#define HPFC_JPROTO_CF_POSITION  0x01u
#define HPFC_JPROTO_CF_STOP      0x02u
#define HPFC_JPROTO_CF_DEFINED   0x03u

/** Result codes. 0 is success; every failure has its own negative code. */
typedef enum {
    HPFC_JPROTO_OK = 0,
    HPFC_JPROTO_E_ARG = -1,        /**< NULL pointer, bad n or config, buffer too small */
    /* decode failures, in the order they are checked */
    HPFC_JPROTO_E_SHORT = -2,      /**< under the 8 header bytes (an empty datagram too) */
    HPFC_JPROTO_E_MAGIC = -3,      /**< bytes 0..3 are not 0x314A5048 */
    HPFC_JPROTO_E_VERSION = -4,    /**< byte 4 is not 1 */
    HPFC_JPROTO_E_TYPE = -5,       /**< byte 5 is not the expected message type */
    HPFC_JPROTO_E_N_RANGE = -6,    /**< byte 6 is not in 1..7 */
    HPFC_JPROTO_E_LENGTH = -7,     /**< length is not exactly the one n implies */
    HPFC_JPROTO_E_N_MISMATCH = -8, /**< n differs from the n the receiver expects */
    HPFC_JPROTO_E_CRC = -9,        /**< CRC-32 does not match */
    HPFC_JPROTO_E_FLAGS = -10,     /**< an undefined flag bit is set */
    HPFC_JPROTO_E_RESERVED = -11,  /**< the state's reserved word is not 0 */
    HPFC_JPROTO_E_NONFINITE = -12, /**< a double is NaN or infinite (refused on encode too) */
    /* robot-side acceptance of a well-formed command */
    HPFC_JPROTO_R_FUTURE = -20,    /**< echo_cycle is a cycle not sent yet */
    HPFC_JPROTO_R_STALE = -21,     /**< echo_cycle is older than the last max_age cycles */
    HPFC_JPROTO_R_REORDERED = -22, /**< echo_cycle older than the last accepted one's */
    HPFC_JPROTO_R_DUPLICATE = -23, /**< same echo_cycle as the last accepted, seq not newer */
    HPFC_JPROTO_R_FOREIGN = -24,   /**< not from the pinned controller: dropped undecoded */
    HPFC_JPROTO_R_LIMIT = -25      /**< fresh and in order but beyond the arm's limits:
                                        refused, and the robot side stops */
} hpfc_jproto_rc;

/** A short constant description of any hpfc_jproto_rc ("ok", "bad crc", ...); "?" if
 *  unknown. */
const char *hpfc_jproto_rc_str(int rc);

/** CRC-32 (IEEE 802.3, reflected, poly 0xEDB88320, init and final XOR 0xFFFFFFFF). */
uint32_t hpfc_jproto_crc32(const void *data, size_t len);

/** a - b as a signed 32-bit difference (well defined for every input, wraps). */
int32_t hpfc_jproto_seq_diff(uint32_t a, uint32_t b);

/** Robot -> controller, every robot cycle. */
typedef struct {
    uint8_t n;                      /**< joints, 1..7 */
    uint8_t flags;                  /**< HPFC_JPROTO_SF_* */
    uint32_t cycle;                 /**< +1 every robot cycle, wraps */
    uint32_t missed;                /**< the robot side's current miss count */
    uint64_t t_ns;                  /**< robot time, its own monotonic clock */
    double q[HPFC_JPROTO_MAX_N];    /**< rad */
    double qd[HPFC_JPROTO_MAX_N];   /**< rad/s */
    uint32_t enabled_mask, fault_mask;
} hpfc_jproto_state;

/** Controller -> robot, one per state answered. */
typedef struct {
    uint8_t n;                      /**< joints, must equal the robot's */
    uint8_t flags;                  /**< HPFC_JPROTO_CF_* */
    uint32_t echo_cycle;            /**< cycle of the state this answers */
    uint32_t seq;                   /**< the controller's command counter */
    double v[HPFC_JPROTO_MAX_N];    /**< rad/s (velocity) or rad (position) */
} hpfc_jproto_cmd;

/** Encode into buf (cap bytes); *len gets the message length. HPFC_JPROTO_OK;
 *  HPFC_JPROTO_E_ARG for a NULL, n outside 1..7, an undefined flag bit or cap too small;
 *  HPFC_JPROTO_E_NONFINITE for a NaN or an infinity among the n values used. */
int hpfc_jproto_encode_state(const hpfc_jproto_state *s, uint8_t *buf, size_t cap,
                             size_t *len);
int hpfc_jproto_encode_cmd(const hpfc_jproto_cmd *c, uint8_t *buf, size_t cap, size_t *len);

/** Strict decode of one datagram. expect_n: the receiver's n (1..7), or 0 for any.
 *  Returns HPFC_JPROTO_OK and fills *out (joints past n read 0), or the first failing
 *  check's code (order as in hpfc_jproto_rc) and leaves *out untouched: a message is
 *  never half-used. HPFC_JPROTO_E_ARG for out NULL or expect_n outside 0..7. */
int hpfc_jproto_decode_state(const uint8_t *buf, size_t len, int expect_n,
                             hpfc_jproto_state *out);
int hpfc_jproto_decode_cmd(const uint8_t *buf, size_t len, int expect_n, hpfc_jproto_cmd *out);

/* ---- controller side: which states to use ---- */

/** What the controller does with a valid state, from its cycle (signed difference d to
 *  the last state used). */
typedef enum {
    HPFC_JPROTO_TRK_FIRST = 1,  /**< first state seen: use it */
    HPFC_JPROTO_TRK_NEXT = 2,   /**< d = 1: use it */
    HPFC_JPROTO_TRK_GAP = 3,    /**< d > 1: use it, *lost = d - 1 cycles skipped */
    HPFC_JPROTO_TRK_DUP = 4,    /**< d = 0: drop */
    HPFC_JPROTO_TRK_OLD = 5,    /**< d < 0: drop */
    HPFC_JPROTO_TRK_RESYNC = 6  /**< the HPFC_JPROTO_RESYNC_RUN-th successive old cycle in a
                                     row: the robot's counter restarted; use it and
                                     follow the new count */
} hpfc_jproto_trk;

typedef struct {
    int have;               /**< a state has been used */
    uint32_t last;          /**< cycle of the last state used */
    uint32_t run_last;      /**< last dropped cycle of a run of successive old ones */
    int run;                /**< length of that run */
} hpfc_jproto_tracker;

void hpfc_jproto_tracker_init(hpfc_jproto_tracker *t);
/** Classifies a received (valid) state's cycle. *lost (may be NULL) is set to the
 *  number of cycles skipped (0 unless HPFC_JPROTO_TRK_GAP). Use the state iff the result
 *  is FIRST, NEXT, GAP or RESYNC. */
hpfc_jproto_trk hpfc_jproto_tracker_update(hpfc_jproto_tracker *t, uint32_t cycle,
                                           uint32_t *lost);
/** 1 if the result means the state is used. */
int hpfc_jproto_trk_used(hpfc_jproto_trk r);

/* ---- robot side: which commands to follow, when to stop ---- */

typedef enum {
    HPFC_JPROTO_STOP_NONE = 0,
    HPFC_JPROTO_STOP_MISSED = 1,    /**< missed reached max_missed */
    HPFC_JPROTO_STOP_REQUEST = 2,   /**< a command carried the stop bit */
    HPFC_JPROTO_STOP_FAULT = 3,     /**< the robot side stopped itself (drive fault, ...) */
    HPFC_JPROTO_STOP_LIMIT = 4      /**< a command beyond the arm's limits (R_LIMIT) */
} hpfc_jproto_stop_reason;

/** A datagram's source, or the controller the robot side is pinned to: an IPv4 address
 *  and a UDP port, compared field by field as the caller gives them (the server keeps
 *  both in network byte order). */
typedef struct {
    uint32_t addr;
    uint16_t port;
} hpfc_jproto_endpoint;

/** Relative tolerance of the velocity and position-step limits, and the absolute one
 *  (rad) of the position range: the controller's own guard clamps to exactly the limit,
 *  and the round-off of a conversion must not stop the arm. */
#define HPFC_JPROTO_LIMIT_TOL 1e-6

/** The arm's limits as the robot side enforces them on the commands it accepts. A joint
 *  is checked only where its numbers say so: v_max > 0, q_min < q_max, cycle_s > 0. */
typedef struct {
    double v_max[HPFC_JPROTO_MAX_N];    /**< rad/s: |velocity command| <= v_max (1 + tol);
                                             with cycle_s, a position command at most
                                             v_max cycle_s max_age (1 + tol) from the last
                                             state's position */
    double q_min[HPFC_JPROTO_MAX_N];    /**< rad: position commands within */
    double q_max[HPFC_JPROTO_MAX_N];    /**<   [q_min - tol, q_max + tol] */
    double cycle_s;                     /**< the robot cycle, s */
} hpfc_jproto_limits;

typedef struct {
    uint8_t n;
    uint32_t max_age, max_missed;
    int sent;                   /**< a state has been sent: cycle is meaningful */
    uint32_t cycle;             /**< cycle of the last state sent */
    uint32_t first_cycle;       /**< cycle of the first state */
    int armed;                  /**< a command accepted since init/restart: misses count */
    int accepted_now;           /**< a command accepted during the current cycle */
    uint32_t missed;            /**< consecutive cycles without an accepted command */
    int stopped;
    hpfc_jproto_stop_reason reason;
    int have_last;              /**< last_echo/last_seq hold the last accepted command */
    uint32_t last_echo, last_seq;
    int pinned;                 /**< peer is the controller of this session */
    int pin_fixed;              /**< peer was configured: a session end keeps it */
    hpfc_jproto_endpoint peer;
    int limited;                /**< lim is enforced */
    hpfc_jproto_limits lim;
    int have_q;                 /**< q holds the positions of the last state sent */
    double q[HPFC_JPROTO_MAX_N];
} hpfc_jproto_robot;

/** n 1..7, max_age 1..2^31-1 (0: the default 2), max_missed >= 1 (0: the default 20);
 *  first_cycle is the cycle the first state will carry. HPFC_JPROTO_E_ARG otherwise. */
int hpfc_jproto_robot_init(hpfc_jproto_robot *r, int n, uint32_t max_age,
                           uint32_t max_missed, uint32_t first_cycle);
/** Ends the current cycle (counts a miss if armed and nothing was accepted in it, stops
 *  at max_missed) and starts the next; returns the cycle its state must carry. */
uint32_t hpfc_jproto_robot_begin_cycle(hpfc_jproto_robot *r);
/** The rules without side effects: HPFC_JPROTO_OK (fresh and in order),
 *  HPFC_JPROTO_E_N_MISMATCH, HPFC_JPROTO_R_FUTURE, HPFC_JPROTO_R_STALE,
 *  HPFC_JPROTO_R_REORDERED, HPFC_JPROTO_R_DUPLICATE. */
int hpfc_jproto_robot_check(const hpfc_jproto_robot *r, const hpfc_jproto_cmd *c);
/** Checks a decoded command and applies it: on HPFC_JPROTO_OK it resets missed, arms
 *  the counter and becomes the last accepted command. The stop bit stops the robot side at
 *  once whatever the result, n mismatch excepted (stopping is always safe). A command
 *  that passes the rules but not hpfc_jproto_robot_within counts for the rules as one
 *  accepted (the link is alive), is not followed, stops the robot side
 *  (HPFC_JPROTO_STOP_LIMIT) and returns HPFC_JPROTO_R_LIMIT. */
int hpfc_jproto_robot_accept(hpfc_jproto_robot *r, const hpfc_jproto_cmd *c);
/** The limits without side effects: HPFC_JPROTO_OK, or HPFC_JPROTO_R_LIMIT and *joint
 *  (may be NULL) the first joint beyond them. Without limits set, always OK; a position
 *  command before any hpfc_jproto_robot_note_q is beyond a step limit. */
int hpfc_jproto_robot_within(const hpfc_jproto_robot *r, const hpfc_jproto_cmd *c, int *joint);
/** Sets the limits commands are checked against (NULL: none). HPFC_JPROTO_E_ARG for a
 *  negative or non-finite number, or q_min > q_max. */
int hpfc_jproto_robot_set_limits(hpfc_jproto_robot *r, const hpfc_jproto_limits *lim);
/** The positions (n of them) of the state just sent, for the position-step limit. */
void hpfc_jproto_robot_note_q(hpfc_jproto_robot *r, const double *q);

/** Pins the session to a configured controller: from then on only its datagrams are
 *  looked at, and a session end keeps it. NULL: learn it (the default). */
void hpfc_jproto_robot_set_peer(hpfc_jproto_robot *r, const hpfc_jproto_endpoint *peer);
/** HPFC_JPROTO_OK when a datagram from src is to be decoded: no controller pinned yet,
 *  or src is it; HPFC_JPROTO_R_FOREIGN otherwise. No side effect. */
int hpfc_jproto_robot_source(const hpfc_jproto_robot *r, const hpfc_jproto_endpoint *src);
/** One received datagram, as the robot side takes it: from another source than the
 *  pinned controller, HPFC_JPROTO_R_FOREIGN before anything is decoded or changed; else
 *  decoded for our n (a failure's code, nothing changed); a well-formed command pins its
 *  source when none is pinned, then goes through hpfc_jproto_robot_accept, whose result
 *  is returned. *out (may be NULL) gets the command whenever it decoded. */
int hpfc_jproto_robot_rx(hpfc_jproto_robot *r, const hpfc_jproto_endpoint *src,
                         const uint8_t *buf, size_t len, hpfc_jproto_cmd *out);
/** Ends the session (a robot-side action, never a datagram's): a restart that also
 *  releases a learned pin, so that the next well-formed command pins a new controller. */
void hpfc_jproto_robot_end_session(hpfc_jproto_robot *r);
/** 1 when commands are followed: armed and not stopped. */
int hpfc_jproto_robot_following(const hpfc_jproto_robot *r);
/** Stops with a reason of the robot side's own (a fault); keeps the first reason. */
void hpfc_jproto_robot_stop(hpfc_jproto_robot *r, hpfc_jproto_stop_reason reason);
/** Clears stopped, reason and missed, disarms until the next accepted command; the
 *  pinned controller stays. */
void hpfc_jproto_robot_restart(hpfc_jproto_robot *r);

#endif
