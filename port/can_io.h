/* The CAN seam: send and receive struct can_frame with a timeout, set acceptance filters
 * and the error-frame mask, close. Two implementations share it: raw SocketCAN, and a
 * socket pair carrying the same 16 bytes so the CANopen code is tested without CAN. */
#ifndef HPFC_CAN_IO_H
#define HPFC_CAN_IO_H

#include <stddef.h>
#include <stdint.h>

#include <linux/can.h>

#include "port.h"

/** Most acceptance filters one endpoint keeps (the kernel accepts up to 512; a group of
 *  HPFC_MAX_DOF drives needs 5 per drive). */
#define HPFC_CAN_MAX_FILTERS 64

/** Error-frame classes worth counting on a drive bus (linux/can/error.h): everything but
 *  the CAN_ERR_CNT pseudo-class, which only says data[6..7] carry the error counters. */
#define HPFC_CAN_ERR_MASK_ALL 0x000001FFu

/** Counters of one endpoint, monotonic since open. Error frames are decoded into the
 *  err_* counters (one per class bit and per controller-status bit seen). */
typedef struct {
    uint64_t rx_frames;          /**< data frames delivered to the caller */
    uint64_t tx_frames;          /**< frames written */
    uint64_t rx_filtered;        /**< dropped by the user-space filter (pair only: the
                                      kernel drops silently, without counting) */
    uint64_t rx_malformed;       /**< a record that is not 16 bytes, or len > 8 */
    uint64_t tx_failed;          /**< write refused or timed out (ENOBUFS: TX queue full) */
    uint64_t err_frames;         /**< error frames received (CAN_ERR_FLAG) */
    uint64_t err_tx_timeout;     /**< CAN_ERR_TX_TIMEOUT */
    uint64_t err_lost_arb;       /**< CAN_ERR_LOSTARB */
    uint64_t err_ctrl;           /**< CAN_ERR_CRTL (details below) */
    uint64_t err_prot;           /**< CAN_ERR_PROT: bit, form, stuff errors */
    uint64_t err_trx;            /**< CAN_ERR_TRX: wiring */
    uint64_t err_no_ack;         /**< CAN_ERR_ACK: nobody acknowledged (no drive powered) */
    uint64_t err_bus_off;        /**< CAN_ERR_BUSOFF */
    uint64_t err_bus_error;      /**< CAN_ERR_BUSERROR */
    uint64_t err_restarted;      /**< CAN_ERR_RESTARTED */
    uint64_t err_warning;        /**< controller: RX or TX warning level reached */
    uint64_t err_passive;        /**< controller: RX or TX error-passive reached */
    uint64_t err_rx_overflow;    /**< controller: RX buffer overflow (frames lost) */
    uint64_t err_tx_overflow;    /**< controller: TX buffer overflow */
    uint8_t tx_err_counter;      /**< last TEC reported (data[6]) */
    uint8_t rx_err_counter;      /**< last REC reported (data[7]) */
    uint8_t bus_off;             /**< 1 from a bus-off until a restart or error-active */
    uint8_t error_passive;       /**< 1 from error-passive until error-active or restart */
} hpfc_can_stats;

typedef struct hpfc_can_io hpfc_can_io;

/** One table per implementation. Every call returns a hpfc_port_result and writes a
 *  reason into io->err on an error. None blocks longer than its timeout. */
typedef struct {
    const char *name;
    /** Writes one frame, waiting up to timeout_ns for room. */
    int (*send)(hpfc_can_io *io, const struct can_frame *f, uint64_t timeout_ns);
    /** Waits up to timeout_ns in total for one frame the filters accept. Error frames are
     *  counted into io->stats and returned too (can_id has CAN_ERR_FLAG): the caller skips
     *  them or reacts. HPFC_PORT_NO_DATA when nothing came. *waited_ns (may be NULL)
     *  receives the time spent, measured on the seam's own monotonic clock. */
    int (*recv)(hpfc_can_io *io, struct can_frame *f, uint64_t timeout_ns,
                uint64_t *waited_ns);
    /** Replaces the acceptance filters, CAN_RAW_FILTER semantics: a data frame is taken
     *  when (id & mask) == (filter id & mask) for any filter (CAN_INV_FILTER in the filter
     *  id inverts it). n = 0 takes no data frame at all. At most HPFC_CAN_MAX_FILTERS. */
    int (*set_filters)(hpfc_can_io *io, const struct can_filter *flt, int n);
    /** CAN_RAW_ERR_FILTER: error frames whose class bits meet err_mask are delivered;
     *  0 (the default) delivers none. */
    int (*set_err_mask)(hpfc_can_io *io, uint32_t err_mask);
    /** Releases the socket; safe to call twice. */
    void (*close)(hpfc_can_io *io);
} hpfc_can_io_ops;

/** One endpoint. The caller owns the storage; *_open fills it. */
struct hpfc_can_io {
    const hpfc_can_io_ops *ops;
    int fd;                                      /**< -1 when closed */
    struct can_filter filters[HPFC_CAN_MAX_FILTERS];
    int n_filters;                               /**< the filters in force (default: one
                                                      {0, 0}, everything) */
    uint32_t err_mask;                           /**< error classes delivered (default 0) */
    hpfc_can_stats stats;
    char err[128];
};

/* Calls through the table (NULL-safe: HPFC_PORT_E_STATE when io is not open). */
int hpfc_can_send(hpfc_can_io *io, const struct can_frame *f, uint64_t timeout_ns);
int hpfc_can_recv(hpfc_can_io *io, struct can_frame *f, uint64_t timeout_ns,
                  uint64_t *waited_ns);
int hpfc_can_set_filters(hpfc_can_io *io, const struct can_filter *flt, int n);
int hpfc_can_set_err_mask(hpfc_can_io *io, uint32_t err_mask);
void hpfc_can_close(hpfc_can_io *io);

/** Raw SocketCAN on interface ifname ("can0", "vcan0"): socket(PF_CAN, SOCK_RAW, CAN_RAW),
 *  SIOCGIFINDEX, bind. Classic frames only (CAN FD off). HPFC_PORT_E_IO with the errno
 *  text in io->err when the kernel has no CAN or the interface does not exist. */
int hpfc_can_socketcan_open(hpfc_can_io *io, const char *ifname);

/** Two connected endpoints over socketpair(AF_UNIX, SOCK_SEQPACKET): each record is
 *  exactly the 16 bytes of a struct can_frame; filters and the error mask are applied on
 *  reception in user space, with the kernel's semantics. Anything may be sent (error
 *  frames, len > 8) so tests can inject what a bus would deliver. */
int hpfc_can_pair_open(hpfc_can_io *a, hpfc_can_io *b);

/** Tests only: writes a record of n arbitrary bytes on a pair endpoint (a short or long
 *  record must be rejected and counted by the receiver). */
int hpfc_can_pair_send_raw(hpfc_can_io *io, const void *bytes, size_t n);

/* Semantics shared by the two implementations (also useful to tests). */

/** 1 when a frame with this can_id passes the filters and the error mask. */
int hpfc_can_accepts(const struct can_filter *flt, int n, uint32_t err_mask, canid_t id);

/** Counts an error frame's classes and controller details into s. */
void hpfc_can_count_error(hpfc_can_stats *s, const struct can_frame *f);

/** The fd-level loops both implementations use: poll + read/write of 16-byte records,
 *  malformed records dropped and counted, error frames decoded; user_filter = 1 applies
 *  io->filters and io->err_mask in user space (the pair), 0 trusts the kernel. */
int hpfc_can_fd_recv(hpfc_can_io *io, struct can_frame *f, uint64_t timeout_ns,
                     uint64_t *waited_ns, int user_filter);
int hpfc_can_fd_send(hpfc_can_io *io, const struct can_frame *f, uint64_t timeout_ns);

#endif
