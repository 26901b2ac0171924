/* An emulated CiA 402 drive, the slave side of cia402.h: NMT, the drive's power state
 * machine from the controlword, TPDOs on SYNC, heartbeats, EMCY on faults, and a position
 * integrated from the commanded velocity or set by a plant simulator. Time is passed in. */
#ifndef HPFC_CIA402_DRIVE_EMU_H
#define HPFC_CIA402_DRIVE_EMU_H

#include <stdint.h>

#include <linux/can.h>

#include "canopen.h"
#include "cia402.h"

/** Frames the drive can have waiting to be sent (per SYNC it makes at most 2 TPDOs, an
 *  EMCY, an SDO answer and a heartbeat). */
#define HPFC_CIA402_EMU_OUTBOX 16

typedef struct {
    uint8_t node;                /**< 1..127 */
    int8_t mode;                 /**< 0x6060 as commissioned: 9 (default) or 8 */
    uint64_t hb_period_ns;       /**< 0x1017 heartbeat producer time; 0 = none (default
                                      100 ms) */
    int integrate;               /**< 1 (default): in mode 9 the position integrates the
                                      velocity in force; 0: the caller sets the actuals */
    double pos_per_vel_s;        /**< position counts per second per velocity unit
                                      (default 1: velocity in counts/s) */
    int not_ready_syncs;         /**< SYNCs in not ready to switch on after boot (1) */
    int fault_reaction_syncs;    /**< SYNCs in fault reaction active before fault (1) */
    int quick_stop_hold;         /**< 0 (default): after a quick stop go to switch on
                                      disabled (option code 2); 1: stay in quick stop
                                      active (option code 6) */
} hpfc_cia402_emu_cfg;

void hpfc_cia402_emu_cfg_default(hpfc_cia402_emu_cfg *c, uint8_t node);

typedef struct {
    hpfc_cia402_emu_cfg cfg;
    uint8_t nmt;                 /**< HPFC_CO_HB_* (boot-up is transient: pre-op after) */
    hpfc_cia402_state state;
    uint16_t cw;                 /**< the controlword in force (applied at SYNC) */
    int32_t target;              /**< target velocity (mode 9) or position (mode 8) in force */
    double pos;                  /**< position, counts (reported rounded) */
    double vel;                  /**< velocity actual, drive units */
    int8_t mode_display;
    uint16_t fault_code;         /**< code of the active fault (0: none) */
    int fault_persistent;        /**< 1: the cause is still there; a reset fails */
    /* test hooks */
    int frozen;                  /**< 1: ignore controlwords while in frozen_state */
    hpfc_cia402_state frozen_state;
    int silent;                  /**< 1: send nothing at all (drive unplugged) */
    /* internal */
    int pend_valid;
    uint16_t pend_cw;
    int32_t pend_target;
    int countdown;               /**< SYNCs left in a timed state */
    uint64_t last_sync_ns, hb_next_ns;
    int have_sync;
    struct can_frame out[HPFC_CIA402_EMU_OUTBOX];
    int out_head, out_count;
    /* counters */
    uint64_t syncs, rpdos, rejected, dropped_out;
} hpfc_cia402_emu;

/** Powers the drive on at now_ns: queues its boot-up message, NMT pre-operational, power
 *  state not ready to switch on. */
int hpfc_cia402_emu_init(hpfc_cia402_emu *e, const hpfc_cia402_emu_cfg *cfg, uint64_t now_ns);

/** Feeds a frame from the bus: NMT (this node or all), SYNC, RPDO1 and SDO requests of
 *  this node; others ignored (HPFC_PORT_NO_DATA). A malformed frame of this node is
 *  counted and HPFC_PORT_E_PROTO returned. */
int hpfc_cia402_emu_rx(hpfc_cia402_emu *e, const struct can_frame *f, uint64_t now_ns);
/** Sends heartbeats when due. */
void hpfc_cia402_emu_tick(hpfc_cia402_emu *e, uint64_t now_ns);
/** Takes the next frame to send: 1 if one was written, 0 if none is waiting. */
int hpfc_cia402_emu_pop(hpfc_cia402_emu *e, struct can_frame *f);

/** A fault with this EMCY code (and error register): EMCY sent now, fault reaction
 *  active, then fault. persistent = 1 keeps the cause (resets fail) until
 *  hpfc_cia402_emu_clear_cause. */
void hpfc_cia402_emu_fault(hpfc_cia402_emu *e, uint16_t code, uint8_t reg, int persistent);
void hpfc_cia402_emu_clear_cause(hpfc_cia402_emu *e);
/** Puts the power state machine in s without a controlword (an STO input, a local
 *  panel): how a drive leaves operation enabled unexpectedly. */
void hpfc_cia402_emu_force_state(hpfc_cia402_emu *e, hpfc_cia402_state s);
/** The plant simulator's actuals: position in counts, velocity in drive units. */
void hpfc_cia402_emu_set_actual(hpfc_cia402_emu *e, double pos_counts, double vel);

/** The statusword the drive reports in state s (with the extra bits real drives set:
 *  voltage enabled, remote, and in operation enabled "follows the command"). */
uint16_t hpfc_cia402_emu_statusword(hpfc_cia402_state s);

#endif
