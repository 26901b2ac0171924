/* CiA 301 frames for the CAN joints: COB-IDs, NMT, SYNC, EMCY, heartbeat, expedited SDO,
 * and the payloads of our default CiA 402 PDO mapping (docs/cia402.md). Pure encoding and
 * decoding into struct can_frame: no I/O, no clock, no state. */
#ifndef HPFC_CANOPEN_H
#define HPFC_CANOPEN_H

#include <stdint.h>

#include <linux/can.h>

#include "port.h"

/* COB-IDs of CiA 301 (docs/cia402.md). The per-node services add the node id 1..127. */
#define HPFC_CO_COB_NMT    0x000u
#define HPFC_CO_COB_SYNC   0x080u
#define HPFC_CO_COB_EMCY   0x080u   /**< + node */
#define HPFC_CO_COB_TPDO1  0x180u   /**< + node; TPDOk = 0x180 + 0x100 (k-1) + node */
#define HPFC_CO_COB_RPDO1  0x200u   /**< + node; RPDOk = 0x200 + 0x100 (k-1) + node */
#define HPFC_CO_COB_SDO_TX 0x580u   /**< + node: drive (server) to master */
#define HPFC_CO_COB_SDO_RX 0x600u   /**< + node: master to drive */
#define HPFC_CO_COB_HB     0x700u   /**< + node: heartbeat and boot-up */

#define HPFC_CO_NODE_MAX 127

/* NMT commands (byte 0 of an NMT frame). */
#define HPFC_CO_NMT_START      0x01u
#define HPFC_CO_NMT_STOP       0x02u
#define HPFC_CO_NMT_PREOP      0x80u
#define HPFC_CO_NMT_RESET_NODE 0x81u
#define HPFC_CO_NMT_RESET_COMM 0x82u

/* NMT states as a heartbeat reports them. */
#define HPFC_CO_HB_BOOTUP 0x00u
#define HPFC_CO_HB_STOPPED 0x04u
#define HPFC_CO_HB_OPERATIONAL 0x05u
#define HPFC_CO_HB_PREOP 0x7Fu

/* CiA 402 objects used by this port. */
#define HPFC_CO_OBJ_CONTROLWORD 0x6040u
#define HPFC_CO_OBJ_STATUSWORD  0x6041u
#define HPFC_CO_OBJ_MODE        0x6060u
#define HPFC_CO_OBJ_MODE_DISPLAY 0x6061u
#define HPFC_CO_OBJ_POS_ACTUAL  0x6064u
#define HPFC_CO_OBJ_VEL_ACTUAL  0x606Cu
#define HPFC_CO_OBJ_TARGET_POS  0x607Au
#define HPFC_CO_OBJ_TARGET_VEL  0x60FFu

#define HPFC_CO_MODE_CSP 8           /**< cyclic synchronous position */
#define HPFC_CO_MODE_CSV 9           /**< cyclic synchronous velocity */

/* SDO abort codes the emulated drive uses (CiA 301). */
#define HPFC_CO_SDO_ABORT_CMD       0x05040001u  /**< command specifier not valid */
#define HPFC_CO_SDO_ABORT_NO_OBJECT 0x06020000u  /**< object does not exist */
#define HPFC_CO_SDO_ABORT_RANGE     0x06090030u  /**< value range exceeded */

/* Our default PDO mapping (configured in the drive at commissioning; docs/cia402.md):
 *   RPDO1: controlword u16 | target velocity 0x60FF i32   (mode 9)
 *          controlword u16 | target position 0x607A i32   (mode 8)
 *   TPDO1: statusword u16  | position actual 0x6064 i32
 *   TPDO2: velocity actual 0x606C i32 | modes of operation display 0x6061 i8
 * A PDO of any other length is rejected: a mapping mismatch must not be half-read. */
#define HPFC_CO_RPDO1_LEN 6
#define HPFC_CO_TPDO1_LEN 6
#define HPFC_CO_TPDO2_LEN 5

/** What a standard data frame is, from its COB-ID alone. */
typedef enum {
    HPFC_CO_FN_UNKNOWN = 0,
    HPFC_CO_FN_NMT,
    HPFC_CO_FN_SYNC,
    HPFC_CO_FN_EMCY,
    HPFC_CO_FN_TPDO,                 /**< pdo = 1..4 */
    HPFC_CO_FN_RPDO,                 /**< pdo = 1..4 */
    HPFC_CO_FN_SDO_TX,
    HPFC_CO_FN_SDO_RX,
    HPFC_CO_FN_HB
} hpfc_co_fn;

typedef struct {
    hpfc_co_fn fn;
    uint8_t node;                    /**< 1..127; 0 for NMT and SYNC */
    uint8_t pdo;                     /**< 1..4 for PDOs, else 0 */
} hpfc_co_id;

/** Classifies a frame by COB-ID. Extended, remote and error frames are not CANopen
 *  traffic here: HPFC_PORT_E_PROTO with fn = UNKNOWN, as for unknown function codes. */
int hpfc_co_classify(const struct can_frame *f, hpfc_co_id *out);

/** COB-ID of TPDO k / RPDO k (k = 1..4) of node (1..127); 0 when out of range. */
uint32_t hpfc_co_cob_tpdo(int k, uint8_t node);
uint32_t hpfc_co_cob_rpdo(int k, uint8_t node);

/* Little-endian payload helpers. */
void hpfc_co_put_u16(uint8_t *p, uint16_t v);
void hpfc_co_put_u32(uint8_t *p, uint32_t v);
void hpfc_co_put_i32(uint8_t *p, int32_t v);
uint16_t hpfc_co_get_u16(const uint8_t *p);
uint32_t hpfc_co_get_u32(const uint8_t *p);
int32_t hpfc_co_get_i32(const uint8_t *p);

/* Encoders fill the whole 16 bytes (unused data and pad bytes zero) and return
 * HPFC_PORT_OK, or HPFC_PORT_E_ARG for a node out of range. Decoders check the COB-ID's
 * function, standard format and the exact length: HPFC_PORT_E_PROTO otherwise. */

/** NMT: id 0x000, data {cmd, node}; node 0 addresses all nodes. */
int hpfc_co_nmt(struct can_frame *f, uint8_t cmd, uint8_t node);
int hpfc_co_nmt_decode(const struct can_frame *f, uint8_t *cmd, uint8_t *node);
/** SYNC: id 0x080, no data (no counter). */
void hpfc_co_sync(struct can_frame *f);
/** Heartbeat or boot-up: id 0x700 + node, data {state}. The decoder rejects state bytes
 *  other than boot-up, stopped, operational, pre-operational. */
int hpfc_co_heartbeat(struct can_frame *f, uint8_t node, uint8_t state);
int hpfc_co_heartbeat_decode(const struct can_frame *f, uint8_t *state);

/** An emergency message: error code (0x0000 = error reset / no error), error register
 *  0x1001, five manufacturer bytes. */
typedef struct {
    uint16_t code;
    uint8_t reg;
    uint8_t vendor[5];
} hpfc_co_emcy;

/** EMCY: id 0x080 + node, 8 bytes. vendor may be NULL (zeros). */
int hpfc_co_emcy_encode(struct can_frame *f, uint8_t node, uint16_t code, uint8_t reg,
                        const uint8_t vendor[5]);
int hpfc_co_emcy_decode(const struct can_frame *f, hpfc_co_emcy *out);

/** Expedited SDO download (write) request to node: id 0x600 + node, command 0x2F / 0x2B /
 *  0x27 / 0x23 for size 1..4 bytes. */
int hpfc_co_sdo_write(struct can_frame *f, uint8_t node, uint16_t index, uint8_t sub,
                      uint32_t value, int size);
/** Decodes a request as the drive sees it. *size: 1..4 for an expedited download with
 *  size, 4 when the size is not indicated, 0 for any other command (upload, segmented),
 *  whose command byte is left in *cmd. */
int hpfc_co_sdo_request_decode(const struct can_frame *f, uint8_t *cmd, uint16_t *index,
                               uint8_t *sub, uint32_t *value, int *size);
/** SDO response from node: abort_code 0 encodes the download confirmation (0x60), any
 *  other value an abort (0x80) carrying it. */
int hpfc_co_sdo_response(struct can_frame *f, uint8_t node, uint16_t index, uint8_t sub,
                         uint32_t abort_code);
/** Decodes a response: *abort_code 0 for a download confirmation, the code for an abort;
 *  HPFC_PORT_E_PROTO for any other command byte. */
int hpfc_co_sdo_response_decode(const struct can_frame *f, uint16_t *index, uint8_t *sub,
                                uint32_t *abort_code);

/** The default mapping's PDOs. In mode 8 RPDO1's i32 is the target position. */
int hpfc_co_rpdo1_encode(struct can_frame *f, uint8_t node, uint16_t controlword,
                         int32_t target);
int hpfc_co_rpdo1_decode(const struct can_frame *f, uint16_t *controlword,
                         int32_t *target);
int hpfc_co_tpdo1_encode(struct can_frame *f, uint8_t node, uint16_t statusword,
                         int32_t position);
int hpfc_co_tpdo1_decode(const struct can_frame *f, uint16_t *statusword,
                         int32_t *position);
int hpfc_co_tpdo2_encode(struct can_frame *f, uint8_t node, int32_t velocity,
                         int8_t mode_display);
int hpfc_co_tpdo2_decode(const struct can_frame *f, int32_t *velocity,
                         int8_t *mode_display);

#endif
