/* The master side of CiA 402 drives over CANopen: one power state machine per drive,
 * driven by received frames and by time passed in (never read), producing the frames to
 * send; and a group of n drives on one CAN seam that yields hpfc_port_joints. */
#ifndef HPFC_CIA402_H
#define HPFC_CIA402_H

#include <stdint.h>

#include <linux/can.h>

#include "can_io.h"
#include "canopen.h"
#include "port.h"

/* Controlword commands of CiA 402 (docs/cia402.md). */
#define HPFC_CIA402_CW_DISABLE_VOLTAGE 0x0000u
#define HPFC_CIA402_CW_QUICK_STOP      0x0002u
#define HPFC_CIA402_CW_SHUTDOWN        0x0006u
#define HPFC_CIA402_CW_SWITCH_ON       0x0007u
#define HPFC_CIA402_CW_ENABLE_OP       0x000Fu
#define HPFC_CIA402_CW_FAULT_RESET     0x0080u   /**< acts on the 0 -> 1 edge of bit 7 */
#define HPFC_CIA402_CW_HALT            0x0100u

/** Drive power states, decoded from the statusword with CiA 402's masks (cia402.md). */
typedef enum {
    HPFC_CIA402_S_UNKNOWN = 0,       /**< no statusword yet, or one matching no pattern */
    HPFC_CIA402_S_NOT_READY,         /**< 0x4F -> 0x00 */
    HPFC_CIA402_S_SWITCH_ON_DISABLED,/**< 0x4F -> 0x40 */
    HPFC_CIA402_S_READY,             /**< 0x6F -> 0x21 ready to switch on */
    HPFC_CIA402_S_SWITCHED_ON,       /**< 0x6F -> 0x23 */
    HPFC_CIA402_S_OP_ENABLED,        /**< 0x6F -> 0x27 operation enabled */
    HPFC_CIA402_S_QUICK_STOP,        /**< 0x6F -> 0x07 quick stop active */
    HPFC_CIA402_S_FAULT_REACTION,    /**< 0x4F -> 0x0F fault reaction active */
    HPFC_CIA402_S_FAULT              /**< 0x4F -> 0x08 */
} hpfc_cia402_state;

hpfc_cia402_state hpfc_cia402_decode_sw(uint16_t statusword);
const char *hpfc_cia402_state_str(hpfc_cia402_state s);

/** What the master is doing with a drive. */
typedef enum {
    HPFC_CIA402_M_IDLE = 0,   /**< nothing sent yet (no RPDO, no NMT) */
    HPFC_CIA402_M_STARTING,   /**< NMT start sent; waiting for the first TPDO1 */
    HPFC_CIA402_M_SET_MODE,   /**< option: SDO write of 0x6060 sent; waiting for 0x6061 */
    HPFC_CIA402_M_ENABLING,   /**< walking fault -> ... -> operation enabled */
    HPFC_CIA402_M_ENABLED,    /**< operation enabled: targets are sent */
    HPFC_CIA402_M_QUICK_STOP, /**< quick stop requested (0x02) and held */
    HPFC_CIA402_M_DISABLING,  /**< disable voltage (0x00) until switch on disabled */
    HPFC_CIA402_M_DISABLED,   /**< switch on disabled reached; 0x00 held */
    HPFC_CIA402_M_FAULT       /**< latched fault; quick stop (0x02) and zero target held
                                   until the next enable request */
} hpfc_cia402_step;

const char *hpfc_cia402_step_str(hpfc_cia402_step s);

/** Why the master latched a fault. */
typedef enum {
    HPFC_CIA402_F_NONE = 0,
    HPFC_CIA402_F_DRIVE_FAULT,   /**< statusword fault or fault reaction active */
    HPFC_CIA402_F_EMCY,          /**< an EMCY with a non-zero error code */
    HPFC_CIA402_F_TIMEOUT,       /**< a transition got no answer; drive_state = where the
                                      drive was stuck (UNKNOWN: no TPDO1 at all) */
    HPFC_CIA402_F_HEARTBEAT,     /**< heartbeat consumer timeout */
    HPFC_CIA402_F_TPDO_TIMEOUT,  /**< TPDO1 stopped arriving */
    HPFC_CIA402_F_LEFT_ENABLED,  /**< left operation enabled without being told to */
    HPFC_CIA402_F_NMT,           /**< rebooted (boot-up) or left NMT operational */
    HPFC_CIA402_F_MODE,          /**< 0x6061 does not show the configured mode */
    HPFC_CIA402_F_SDO_ABORT      /**< the drive aborted the 0x6060 write */
} hpfc_cia402_fault;

const char *hpfc_cia402_fault_str(hpfc_cia402_fault f);

/** The first fault since the last enable request, with what was known at that moment. */
typedef struct {
    hpfc_cia402_fault reason;
    hpfc_cia402_state drive_state;   /**< for F_TIMEOUT: the state it was stuck in */
    hpfc_cia402_step step;           /**< what the master was doing */
    uint16_t statusword;             /**< last received */
    uint16_t controlword;            /**< last sent */
    uint16_t emcy_code;              /**< last non-zero EMCY code seen (kept) */
    uint8_t emcy_reg;                /**< its error register */
    uint8_t nmt_state;               /**< last heartbeat state */
    int8_t mode_display;             /**< last 0x6061 */
    uint32_t sdo_abort;              /**< for F_SDO_ABORT */
    uint64_t t_ns;                   /**< now_ns when it was latched */
} hpfc_cia402_fault_info;

/** One drive's configuration. Units: the drive's position unit is counts (increments),
 *  its velocity unit is whatever 0x606C / 0x60FF use; both scales come from here. A
 *  negative scale reverses the joint direction. */
typedef struct {
    uint8_t node;                    /**< CANopen node id 1..127 */
    int8_t mode;                     /**< 9 CSV (default) or 8 CSP; set in the drive at
                                          commissioning (or by SDO, sdo_set_mode) */
    int sdo_set_mode;                /**< 1: write 0x6060 by expedited SDO before enabling
                                          (default 0: the drive's stored configuration) */
    double counts_per_rad;           /**< position counts per rad (0x6064, 0x607A) */
    double counts_per_rad_s;         /**< velocity units per rad/s (0x606C, 0x60FF) */
    int32_t zero_counts;             /**< position counts at q = 0 */
    uint64_t transition_timeout_ns;  /**< per state transition (default 1 s) */
    uint64_t hb_timeout_ns;          /**< heartbeat consumer time, from the first
                                          heartbeat on (default 300 ms = 3 x 100 ms
                                          producer); 0 = not monitored */
    uint64_t tpdo_timeout_ns;        /**< TPDO1 silence that is a fault once started
                                          (default 100 ms); 0 = not monitored */
} hpfc_cia402_cfg;

/** Defaults for node: mode 9, no SDO, 2^20 counts per turn for both scales, timeouts as
 *  documented above. */
void hpfc_cia402_cfg_default(hpfc_cia402_cfg *c, uint8_t node);
/** HPFC_PORT_OK, or HPFC_PORT_E_ARG with *bad naming the first bad field. */
int hpfc_cia402_cfg_validate(const hpfc_cia402_cfg *c, const char **bad);

/** Counters of one drive, monotonic since init. */
typedef struct {
    uint64_t tpdo1, tpdo2, emcy, heartbeats, sdo, rpdo_sent, nmt_sent;
    uint64_t rejected;               /**< frames of this node that failed to decode */
    uint64_t saturated;              /**< commands clipped to the i32 range */
    uint64_t faults;                 /**< faults latched */
} hpfc_cia402_stats;

/** One drive, master side. Caller-owned; fields are readable, written only by the
 *  functions below. */
typedef struct {
    hpfc_cia402_cfg cfg;
    hpfc_cia402_step step;
    hpfc_cia402_state state;         /**< decoded from the last statusword */
    uint16_t statusword;
    int32_t pos_counts, vel_counts;  /**< last TPDO1 / TPDO2 values */
    int8_t mode_display;
    int have_sw, have_tpdo2;         /**< since the last enable request */
    int32_t target_counts;           /**< last commanded target, before gating */
    uint16_t last_cw;                /**< controlword of the last RPDO1 built */
    uint8_t nmt_state;               /**< last heartbeat state */
    hpfc_cia402_fault_info fault;
    hpfc_cia402_stats stats;
    /* internal */
    uint64_t t0_ns;                  /**< start of the current step or drive state */
    uint64_t last_tpdo_ns, last_hb_ns;
    int hb_started;
    int nmt_pending, sdo_pending, sdo_done;
    int fr_phase;                    /**< fault reset: 0 idle, 1 send bit 7 clear, 2 set */
    int sent_enable_op;              /**< 0x0F was sent in this enable sequence */
    int left_fault;                  /**< the drive has left fault in this sequence */
    uint16_t emcy_code;              /**< last EMCY code (0 after an error reset) */
    uint8_t emcy_reg;
} hpfc_cia402;

/** Validates cfg and resets d to IDLE. */
int hpfc_cia402_init(hpfc_cia402 *d, const hpfc_cia402_cfg *cfg);

/** Requests operation enabled: clears the latched fault, (re)sends NMT start, restarts
 *  the heartbeat consumer (it starts again at the next heartbeat), optionally writes the
 *  mode, then walks the power state machine, each transition timed out. No-op when
 *  already starting, enabling or enabled. */
void hpfc_cia402_enable(hpfc_cia402 *d, uint64_t now_ns);
/** Quick stop (0x02): operation enabled -> quick stop active; held afterwards. Ignored in
 *  IDLE and FAULT (a faulted drive is already sent 0x02). */
void hpfc_cia402_quick_stop(hpfc_cia402 *d, uint64_t now_ns);
/** Disable voltage (0x00) until switch on disabled. Ignored in IDLE and FAULT. */
void hpfc_cia402_disable(hpfc_cia402 *d, uint64_t now_ns);

/** Feeds one received frame. HPFC_PORT_OK: this drive's frame, consumed; HPFC_PORT_NO_DATA:
 *  not this node's (or a service this master does not use); HPFC_PORT_E_PROTO: this
 *  node's, malformed (counted in stats.rejected, not used). */
int hpfc_cia402_rx(hpfc_cia402 *d, const struct can_frame *f, uint64_t now_ns);
/** Checks the time-based conditions: transition, heartbeat and TPDO timeouts. */
void hpfc_cia402_tick(hpfc_cia402 *d, uint64_t now_ns);
/** Frames to send this cycle, in order: NMT start (once per request), the SDO mode write
 *  (once), RPDO1 (every cycle once started). Returns how many were written (0..3), or
 *  HPFC_PORT_E_ARG (negative) when max < 3. The RPDO1 target is the commanded one only in operation enabled;
 *  otherwise 0 (mode 9) or the actual position (mode 8, so enabling does not jump). */
int hpfc_cia402_tx(hpfc_cia402 *d, uint64_t now_ns, struct can_frame *out, int max);

/** Sets the target: rad/s in mode 9, rad in mode 8. Non-finite values give 0 (mode 9) or
 *  the actual position (mode 8); values beyond the i32 range are clipped (counted). */
void hpfc_cia402_set_target(hpfc_cia402 *d, double value);

/** Unit conversions (round to nearest, clip to i32 and set *clipped when it happens; NaN
 *  gives 0 and sets *clipped). clipped may be NULL. */
int32_t hpfc_cia402_rad_s_to_counts(const hpfc_cia402_cfg *c, double rad_s, int *clipped);
double hpfc_cia402_counts_to_rad_s(const hpfc_cia402_cfg *c, int32_t counts);
int32_t hpfc_cia402_rad_to_counts(const hpfc_cia402_cfg *c, double rad, int *clipped);
double hpfc_cia402_counts_to_rad(const hpfc_cia402_cfg *c, int32_t counts);

/** 1 when the master is in ENABLED and the last statusword says operation enabled. */
int hpfc_cia402_is_enabled(const hpfc_cia402 *d);

/* ------------------------------------------------------------------------ group */

/** n drives on one CAN seam; joint i is drive cfg.drive[i]. */
typedef struct {
    int n;                           /**< 1..HPFC_MAX_DOF */
    hpfc_cia402_cfg drive[HPFC_MAX_DOF];
    uint64_t tx_timeout_ns;          /**< how long one send may wait for room in the TX
                                          queue; 0: never wait (a full queue is a failed
                                          send, counted) */
} hpfc_cia402_group_cfg;

typedef struct {
    uint64_t cycles;                 /**< SYNCs sent */
    uint64_t frames_sent, tx_failed;
    uint64_t rx_frames;              /**< data frames received and dispatched */
    uint64_t rx_foreign;             /**< frames no drive of the group claimed */
    uint64_t rx_rejected;            /**< frames a drive rejected as malformed */
    uint64_t rx_error_frames;        /**< error frames (decoded in io->stats) */
    uint64_t incomplete;             /**< polls that timed out before all TPDOs came */
} hpfc_cia402_group_stats;

typedef struct {
    hpfc_can_io *io;                 /**< may be NULL: frame-level use only (group_rx) */
    uint64_t tx_timeout_ns;
    int n;
    hpfc_cia402 drive[HPFC_MAX_DOF];
    uint32_t sync_seq;               /**< SYNCs sent so far */
    uint32_t got1, got2;             /**< bit i: TPDO1 / TPDO2 of joint i since the SYNC */
    uint64_t t_rx_ns;                /**< when the last poll ended (caller's time) */
    hpfc_cia402_group_stats stats;
} hpfc_cia402_group;

/** Validates every drive (and that node ids are distinct), and sets io's filters to this
 *  group's TPDO1, TPDO2, EMCY, heartbeat and SDO response COB-IDs (standard frames
 *  only) and its error mask to HPFC_CAN_ERR_MASK_ALL. *bad names the first bad field. */
int hpfc_cia402_group_init(hpfc_cia402_group *g, hpfc_can_io *io,
                           const hpfc_cia402_group_cfg *cfg, const char **bad);
void hpfc_cia402_group_enable(hpfc_cia402_group *g, uint64_t now_ns);
void hpfc_cia402_group_quick_stop(hpfc_cia402_group *g, uint64_t now_ns);
void hpfc_cia402_group_disable(hpfc_cia402_group *g, uint64_t now_ns);

/** Sets the targets from a port command: kind must match each drive's mode (velocity:
 *  mode 9, position: mode 8) and n the group's, else HPFC_PORT_E_ARG and nothing is
 *  changed. stop = 1 quick-stops every drive (targets are then ignored until the next
 *  hpfc_cia402_group_enable). */
int hpfc_cia402_group_command(hpfc_cia402_group *g, const hpfc_port_cmd *cmd,
                              uint64_t now_ns);

/** One period: ticks every drive (timeouts), sends every drive's frames (NMT, SDO,
 *  RPDO1), then one SYNC, so synchronous drives apply the RPDOs at that SYNC and answer
 *  with their TPDOs. HPFC_PORT_E_IO if a send failed (the others are still tried). */
int hpfc_cia402_group_cycle(hpfc_cia402_group *g, uint64_t now_ns);

/** Dispatches one received frame to its drive (no I/O). */
int hpfc_cia402_group_rx(hpfc_cia402_group *g, const struct can_frame *f, uint64_t now_ns);

/** Receives and dispatches frames until every started drive's TPDO1 and TPDO2 for the
 *  last SYNC have arrived (HPFC_PORT_OK) or timeout_ns has passed on the seam's clock
 *  (HPFC_PORT_NO_DATA). Frames are stamped now_ns plus the time waited. */
int hpfc_cia402_group_poll(hpfc_cia402_group *g, uint64_t now_ns, uint64_t timeout_ns);

/** The joints as last reported: q, qd in rad, rad/s; enabled_mask, fault_mask; seq is the
 *  SYNC count, t_ns the end of the last poll. */
void hpfc_cia402_group_joints(const hpfc_cia402_group *g, hpfc_port_joints *out);

#endif
