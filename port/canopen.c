/* CiA 301 frame encoding and decoding (see canopen.h): byte-exact, little-endian, and
 * strict about lengths, because a PDO whose length does not match the mapping means the
 * drive is configured differently from what the master believes. */
#include "canopen.h"

#include <string.h>

void hpfc_co_put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

void hpfc_co_put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)((v >> 8) & 0xFFu);
    p[2] = (uint8_t)((v >> 16) & 0xFFu);
    p[3] = (uint8_t)(v >> 24);
}

void hpfc_co_put_i32(uint8_t *p, int32_t v)
{
    hpfc_co_put_u32(p, (uint32_t)v);  /* two's complement: defined for uint32_t */
}

uint16_t hpfc_co_get_u16(const uint8_t *p)
{
    return (uint16_t)((unsigned)p[0] | ((unsigned)p[1] << 8));
}

uint32_t hpfc_co_get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) |
           ((uint32_t)p[3] << 24);
}

int32_t hpfc_co_get_i32(const uint8_t *p)
{
    uint32_t u = hpfc_co_get_u32(p);
    /* Converting an out-of-range unsigned to int32_t is implementation-defined: do the
     * two's complement explicitly. */
    if (u <= 0x7FFFFFFFu) return (int32_t)u;
    return (int32_t)(u - 0x80000000u) - (int32_t)0x40000000 - (int32_t)0x40000000;
}

static int node_ok(uint8_t node)
{
    return node >= 1u && node <= HPFC_CO_NODE_MAX;
}

static void frame_init(struct can_frame *f, uint32_t id, uint8_t len)
{
    memset(f, 0, sizeof *f);
    f->can_id = id;
    f->len = len;
}

/* A standard data frame: no EFF, RTR or ERR flag. */
static int is_sff_data(const struct can_frame *f)
{
    return (f->can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) == 0u &&
           f->can_id <= CAN_SFF_MASK && f->len <= CAN_MAX_DLEN;
}

int hpfc_co_classify(const struct can_frame *f, hpfc_co_id *out)
{
    uint32_t fc, node;
    out->fn = HPFC_CO_FN_UNKNOWN;
    out->node = 0u;
    out->pdo = 0u;
    if (!is_sff_data(f)) return HPFC_PORT_E_PROTO;
    fc = f->can_id & 0x780u;
    node = f->can_id & 0x7Fu;
    if (f->can_id == HPFC_CO_COB_NMT) {
        out->fn = HPFC_CO_FN_NMT;
        return HPFC_PORT_OK;
    }
    if (f->can_id == HPFC_CO_COB_SYNC) {
        out->fn = HPFC_CO_FN_SYNC;
        return HPFC_PORT_OK;
    }
    if (node == 0u) return HPFC_PORT_E_PROTO;  /* per-node services need a node id */
    out->node = (uint8_t)node;
    switch (fc) {
    case 0x080u: out->fn = HPFC_CO_FN_EMCY; break;
    case 0x180u: case 0x280u: case 0x380u: case 0x480u:
        out->fn = HPFC_CO_FN_TPDO;
        out->pdo = (uint8_t)(((fc - 0x180u) >> 8) + 1u);
        break;
    case 0x200u: case 0x300u: case 0x400u: case 0x500u:
        out->fn = HPFC_CO_FN_RPDO;
        out->pdo = (uint8_t)(((fc - 0x200u) >> 8) + 1u);
        break;
    case 0x580u: out->fn = HPFC_CO_FN_SDO_TX; break;
    case 0x600u: out->fn = HPFC_CO_FN_SDO_RX; break;
    case 0x700u: out->fn = HPFC_CO_FN_HB; break;
    default:
        out->node = 0u;
        return HPFC_PORT_E_PROTO;
    }
    return HPFC_PORT_OK;
}

uint32_t hpfc_co_cob_tpdo(int k, uint8_t node)
{
    if (k < 1 || k > 4 || !node_ok(node)) return 0u;
    return HPFC_CO_COB_TPDO1 + 0x100u * (uint32_t)(k - 1) + node;
}

uint32_t hpfc_co_cob_rpdo(int k, uint8_t node)
{
    if (k < 1 || k > 4 || !node_ok(node)) return 0u;
    return HPFC_CO_COB_RPDO1 + 0x100u * (uint32_t)(k - 1) + node;
}

/* A decoder's common gate: this exact COB-ID, standard data frame, this exact length. */
static int expect(const struct can_frame *f, uint32_t id, uint8_t len)
{
    return is_sff_data(f) && f->can_id == id && f->len == len;
}

int hpfc_co_nmt(struct can_frame *f, uint8_t cmd, uint8_t node)
{
    if (node > HPFC_CO_NODE_MAX) return HPFC_PORT_E_ARG;
    frame_init(f, HPFC_CO_COB_NMT, 2u);
    f->data[0] = cmd;
    f->data[1] = node;
    return HPFC_PORT_OK;
}

int hpfc_co_nmt_decode(const struct can_frame *f, uint8_t *cmd, uint8_t *node)
{
    if (!expect(f, HPFC_CO_COB_NMT, 2u) || f->data[1] > HPFC_CO_NODE_MAX)
        return HPFC_PORT_E_PROTO;
    *cmd = f->data[0];
    *node = f->data[1];
    return HPFC_PORT_OK;
}

void hpfc_co_sync(struct can_frame *f)
{
    frame_init(f, HPFC_CO_COB_SYNC, 0u);
}

int hpfc_co_heartbeat(struct can_frame *f, uint8_t node, uint8_t state)
{
    if (!node_ok(node)) return HPFC_PORT_E_ARG;
    frame_init(f, HPFC_CO_COB_HB + node, 1u);
    f->data[0] = state;
    return HPFC_PORT_OK;
}

int hpfc_co_heartbeat_decode(const struct can_frame *f, uint8_t *state)
{
    uint8_t s;
    if (!is_sff_data(f) || (f->can_id & 0x780u) != HPFC_CO_COB_HB ||
        !node_ok((uint8_t)(f->can_id & 0x7Fu)) || f->len != 1u)
        return HPFC_PORT_E_PROTO;
    s = f->data[0];
    if (s != HPFC_CO_HB_BOOTUP && s != HPFC_CO_HB_STOPPED && s != HPFC_CO_HB_OPERATIONAL &&
        s != HPFC_CO_HB_PREOP)
        return HPFC_PORT_E_PROTO;
    *state = s;
    return HPFC_PORT_OK;
}

int hpfc_co_emcy_encode(struct can_frame *f, uint8_t node, uint16_t code, uint8_t reg,
                        const uint8_t vendor[5])
{
    if (!node_ok(node)) return HPFC_PORT_E_ARG;
    frame_init(f, HPFC_CO_COB_EMCY + node, 8u);
    hpfc_co_put_u16(&f->data[0], code);
    f->data[2] = reg;
    if (vendor) memcpy(&f->data[3], vendor, 5u);
    return HPFC_PORT_OK;
}

int hpfc_co_emcy_decode(const struct can_frame *f, hpfc_co_emcy *out)
{
    /* CiA 301 fixes the EMCY at 8 bytes; a shorter one is a different protocol. */
    if (!is_sff_data(f) || (f->can_id & 0x780u) != HPFC_CO_COB_EMCY ||
        !node_ok((uint8_t)(f->can_id & 0x7Fu)) || f->len != 8u)
        return HPFC_PORT_E_PROTO;
    out->code = hpfc_co_get_u16(&f->data[0]);
    out->reg = f->data[2];
    memcpy(out->vendor, &f->data[3], 5u);
    return HPFC_PORT_OK;
}

int hpfc_co_sdo_write(struct can_frame *f, uint8_t node, uint16_t index, uint8_t sub,
                      uint32_t value, int size)
{
    static const uint8_t cmd_for_size[5] = {0u, 0x2Fu, 0x2Bu, 0x27u, 0x23u};
    if (!node_ok(node) || size < 1 || size > 4) return HPFC_PORT_E_ARG;
    frame_init(f, HPFC_CO_COB_SDO_RX + node, 8u);
    f->data[0] = cmd_for_size[size];
    hpfc_co_put_u16(&f->data[1], index);
    f->data[3] = sub;
    hpfc_co_put_u32(&f->data[4], value);
    if (size < 4) /* bytes beyond the size are not part of the value */
        memset(&f->data[4 + size], 0, (size_t)(4 - size));
    return HPFC_PORT_OK;
}

int hpfc_co_sdo_request_decode(const struct can_frame *f, uint8_t *cmd, uint16_t *index,
                               uint8_t *sub, uint32_t *value, int *size)
{
    uint8_t c;
    if (!is_sff_data(f) || (f->can_id & 0x780u) != HPFC_CO_COB_SDO_RX ||
        !node_ok((uint8_t)(f->can_id & 0x7Fu)) || f->len != 8u)
        return HPFC_PORT_E_PROTO;
    c = f->data[0];
    *cmd = c;
    *index = hpfc_co_get_u16(&f->data[1]);
    *sub = f->data[3];
    *value = 0u;
    *size = 0;
    /* Download initiate (ccs = 1) with the expedited bit e = 0x02. */
    if ((c & 0xE0u) == 0x20u && (c & 0x02u)) {
        int n = (c & 0x01u) ? 4 - (int)((c >> 2) & 0x03u) : 4;
        uint32_t v = hpfc_co_get_u32(&f->data[4]);
        if (n < 4) v &= (1u << (8 * n)) - 1u;
        *value = v;
        *size = n;
    }
    return HPFC_PORT_OK;
}

int hpfc_co_sdo_response(struct can_frame *f, uint8_t node, uint16_t index, uint8_t sub,
                         uint32_t abort_code)
{
    if (!node_ok(node)) return HPFC_PORT_E_ARG;
    frame_init(f, HPFC_CO_COB_SDO_TX + node, 8u);
    f->data[0] = abort_code ? 0x80u : 0x60u;
    hpfc_co_put_u16(&f->data[1], index);
    f->data[3] = sub;
    hpfc_co_put_u32(&f->data[4], abort_code);
    return HPFC_PORT_OK;
}

int hpfc_co_sdo_response_decode(const struct can_frame *f, uint16_t *index, uint8_t *sub,
                                uint32_t *abort_code)
{
    if (!is_sff_data(f) || (f->can_id & 0x780u) != HPFC_CO_COB_SDO_TX ||
        !node_ok((uint8_t)(f->can_id & 0x7Fu)) || f->len != 8u)
        return HPFC_PORT_E_PROTO;
    *index = hpfc_co_get_u16(&f->data[1]);
    *sub = f->data[3];
    if (f->data[0] == 0x60u) {
        *abort_code = 0u;
        return HPFC_PORT_OK;
    }
    if (f->data[0] == 0x80u) {
        *abort_code = hpfc_co_get_u32(&f->data[4]);
        /* An abort whose code reads 0 would look like success. */
        if (*abort_code == 0u) return HPFC_PORT_E_PROTO;
        return HPFC_PORT_OK;
    }
    return HPFC_PORT_E_PROTO;
}

int hpfc_co_rpdo1_encode(struct can_frame *f, uint8_t node, uint16_t controlword,
                         int32_t target)
{
    if (!node_ok(node)) return HPFC_PORT_E_ARG;
    frame_init(f, HPFC_CO_COB_RPDO1 + node, (uint8_t)HPFC_CO_RPDO1_LEN);
    hpfc_co_put_u16(&f->data[0], controlword);
    hpfc_co_put_i32(&f->data[2], target);
    return HPFC_PORT_OK;
}

int hpfc_co_rpdo1_decode(const struct can_frame *f, uint16_t *controlword, int32_t *target)
{
    if (!is_sff_data(f) || (f->can_id & 0x780u) != HPFC_CO_COB_RPDO1 ||
        !node_ok((uint8_t)(f->can_id & 0x7Fu)) || f->len != HPFC_CO_RPDO1_LEN)
        return HPFC_PORT_E_PROTO;
    *controlword = hpfc_co_get_u16(&f->data[0]);
    *target = hpfc_co_get_i32(&f->data[2]);
    return HPFC_PORT_OK;
}

int hpfc_co_tpdo1_encode(struct can_frame *f, uint8_t node, uint16_t statusword,
                         int32_t position)
{
    if (!node_ok(node)) return HPFC_PORT_E_ARG;
    frame_init(f, HPFC_CO_COB_TPDO1 + node, (uint8_t)HPFC_CO_TPDO1_LEN);
    hpfc_co_put_u16(&f->data[0], statusword);
    hpfc_co_put_i32(&f->data[2], position);
    return HPFC_PORT_OK;
}

int hpfc_co_tpdo1_decode(const struct can_frame *f, uint16_t *statusword, int32_t *position)
{
    if (!is_sff_data(f) || (f->can_id & 0x780u) != HPFC_CO_COB_TPDO1 ||
        !node_ok((uint8_t)(f->can_id & 0x7Fu)) || f->len != HPFC_CO_TPDO1_LEN)
        return HPFC_PORT_E_PROTO;
    *statusword = hpfc_co_get_u16(&f->data[0]);
    *position = hpfc_co_get_i32(&f->data[2]);
    return HPFC_PORT_OK;
}

int hpfc_co_tpdo2_encode(struct can_frame *f, uint8_t node, int32_t velocity,
                         int8_t mode_display)
{
    if (!node_ok(node)) return HPFC_PORT_E_ARG;
    frame_init(f, HPFC_CO_COB_TPDO1 + 0x100u + node, (uint8_t)HPFC_CO_TPDO2_LEN);
    hpfc_co_put_i32(&f->data[0], velocity);
    f->data[4] = (uint8_t)(mode_display < 0 ? mode_display + 256 : mode_display);
    return HPFC_PORT_OK;
}

int hpfc_co_tpdo2_decode(const struct can_frame *f, int32_t *velocity, int8_t *mode_display)
{
    uint8_t m;
    if (!is_sff_data(f) || (f->can_id & 0x780u) != HPFC_CO_COB_TPDO1 + 0x100u ||
        !node_ok((uint8_t)(f->can_id & 0x7Fu)) || f->len != HPFC_CO_TPDO2_LEN)
        return HPFC_PORT_E_PROTO;
    *velocity = hpfc_co_get_i32(&f->data[0]);
    m = f->data[4];
    *mode_display = (int8_t)(m > 127u ? (int)m - 256 : (int)m);
    return HPFC_PORT_OK;
}
