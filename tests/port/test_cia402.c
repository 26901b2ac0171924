/* The CAN joints over the socket-pair seam: byte-exact CiA 301 frames, the CiA 402 power
 * state machine through every transition, fault and timeout, units and saturation, seven
 * emulated drives streaming, filters, malformed and error frames. Fake time, no sleeping. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include <linux/can/error.h>

#include "can_io.h"
#include "canopen.h"
#include "cia402.h"
#include "cia402_drive_emu.h"
#include "rng.h"

#define MS 1000000ull
#define PERIOD_NS MS

/* ---------------------------------------------------------------- the rig */

/* A master group on one end of the pair, emulated drives on the other: each step is one
 * period at fake time r->now. The frames the drives received are kept for checks. */
typedef struct {
    hpfc_can_io m, s;
    hpfc_cia402_group g;
    hpfc_cia402_emu emu[HPFC_MAX_DOF];
    int n;
    uint64_t now;
    struct can_frame seen[64];
    int nseen;
    int poll_rc;
} rig;

static void rig_open(rig *r, int n, const uint8_t *nodes, int8_t master_mode,
                     int8_t drive_mode)
{
    hpfc_cia402_group_cfg gc;
    const char *bad = NULL;
    int i;
    memset(r, 0, sizeof *r);
    r->n = n;
    r->now = 1000 * MS;  /* not 0: a zero time must not be special anywhere */
    assert_int_equal(hpfc_can_pair_open(&r->m, &r->s), HPFC_PORT_OK);
    memset(&gc, 0, sizeof gc);
    gc.n = n;
    for (i = 0; i < n; ++i) {
        hpfc_cia402_emu_cfg ec;
        hpfc_cia402_cfg_default(&gc.drive[i], nodes[i]);
        gc.drive[i].mode = master_mode;
        hpfc_cia402_emu_cfg_default(&ec, nodes[i]);
        ec.mode = drive_mode;
        assert_int_equal(hpfc_cia402_emu_init(&r->emu[i], &ec, r->now), HPFC_PORT_OK);
    }
    assert_int_equal(hpfc_cia402_group_init(&r->g, &r->m, &gc, &bad), HPFC_PORT_OK);
    assert_null(bad);
}

static void rig_close(rig *r)
{
    hpfc_can_close(&r->m);
    hpfc_can_close(&r->s);
    hpfc_can_close(&r->m);  /* twice is safe */
}

/* The bus side: deliver what the master sent to every drive, then send what they made. */
static void rig_bus(rig *r)
{
    struct can_frame f;
    int i;
    r->nseen = 0;
    while (hpfc_can_recv(&r->s, &f, 0, NULL) == HPFC_PORT_OK) {
        if (r->nseen < 64) r->seen[r->nseen++] = f;
        for (i = 0; i < r->n; ++i) (void)hpfc_cia402_emu_rx(&r->emu[i], &f, r->now);
    }
    for (i = 0; i < r->n; ++i) {
        hpfc_cia402_emu_tick(&r->emu[i], r->now);
        while (hpfc_cia402_emu_pop(&r->emu[i], &f))
            assert_int_equal(hpfc_can_send(&r->s, &f, 0), HPFC_PORT_OK);
    }
}

static void rig_step(rig *r)
{
    assert_int_equal(hpfc_cia402_group_cycle(&r->g, r->now), HPFC_PORT_OK);
    rig_bus(r);
    r->poll_rc = hpfc_cia402_group_poll(&r->g, r->now, 0);
    r->now += PERIOD_NS;
}

/* The controlword and target of the RPDO1 the drives got for node in the last step; -1
 * when there was none. */
static int seen_rpdo(const rig *r, uint8_t node, int32_t *target)
{
    int i;
    for (i = 0; i < r->nseen; ++i)
        if (r->seen[i].can_id == HPFC_CO_COB_RPDO1 + node) {
            uint16_t cw;
            int32_t t;
            assert_int_equal(hpfc_co_rpdo1_decode(&r->seen[i], &cw, &t), HPFC_PORT_OK);
            if (target) *target = t;
            return cw;
        }
    return -1;
}

static int seen_count(const rig *r, uint32_t id)
{
    int i, c = 0;
    for (i = 0; i < r->nseen; ++i) c += r->seen[i].can_id == id;
    return c;
}

/* Steps until every drive is enabled; returns the steps taken, -1 if the master latched
 * a fault first (a drive still reporting the fault being reset is not one). */
static int run_until_enabled(rig *r, int max)
{
    int k, i;
    for (k = 0; k < max; ++k) {
        uint32_t all = (1u << r->n) - 1u;
        hpfc_port_joints j;
        rig_step(r);
        hpfc_cia402_group_joints(&r->g, &j);
        if (j.enabled_mask == all) return k + 1;
        for (i = 0; i < r->n; ++i)
            if (r->g.drive[i].step == HPFC_CIA402_M_FAULT) return -1;
    }
    return -1;
}

static void expect_frame(const struct can_frame *f, uint32_t id, const uint8_t *data,
                         uint8_t len)
{
    struct can_frame want;
    memset(&want, 0, sizeof want);
    want.can_id = id;
    want.len = len;
    if (len) memcpy(want.data, data, len);
    assert_int_equal(sizeof *f, 16);
    assert_memory_equal(f, &want, sizeof want);  /* all 16 bytes, pads included */
}

/* ---------------------------------------------------------------- frames */

static void test_frames_byte_exact(void **st)
{
    struct can_frame f, g;
    hpfc_can_io a, b;
    hpfc_co_id id;
    hpfc_co_emcy e;
    uint16_t sw;
    int32_t pos, vel;
    int8_t md;
    uint8_t hs;
    (void)st;
    {
        const uint8_t d[] = {0x01, 0x03};
        assert_int_equal(hpfc_co_nmt(&f, HPFC_CO_NMT_START, 3), HPFC_PORT_OK);
        expect_frame(&f, 0x000, d, 2);
    }
    hpfc_co_sync(&f);
    expect_frame(&f, 0x080, NULL, 0);
    {
        const uint8_t d[] = {0x0F, 0x00, 0xE8, 0x03, 0x00, 0x00};
        assert_int_equal(hpfc_co_rpdo1_encode(&f, 2, 0x000F, 1000), HPFC_PORT_OK);
        expect_frame(&f, 0x202, d, 6);
    }
    /* Through the seam: the other end gets exactly these 16 bytes. */
    assert_int_equal(hpfc_can_pair_open(&a, &b), HPFC_PORT_OK);
    assert_int_equal(hpfc_can_send(&a, &f, 0), HPFC_PORT_OK);
    assert_int_equal(hpfc_can_recv(&b, &g, 0, NULL), HPFC_PORT_OK);
    assert_memory_equal(&f, &g, 16);
    assert_int_equal(hpfc_can_recv(&b, &g, 0, NULL), HPFC_PORT_NO_DATA);
    hpfc_can_close(&a);
    hpfc_can_close(&b);
    {
        /* TPDO1 of node 1: statusword 0x1237 (operation enabled), position -100000 */
        const uint8_t d[] = {0x37, 0x12, 0x60, 0x79, 0xFE, 0xFF};
        memset(&f, 0, sizeof f);
        f.can_id = 0x181;
        f.len = 6;
        memcpy(f.data, d, 6);
        assert_int_equal(hpfc_co_classify(&f, &id), HPFC_PORT_OK);
        assert_int_equal(id.fn, HPFC_CO_FN_TPDO);
        assert_int_equal(id.pdo, 1);
        assert_int_equal(id.node, 1);
        assert_int_equal(hpfc_co_tpdo1_decode(&f, &sw, &pos), HPFC_PORT_OK);
        assert_int_equal(sw, 0x1237);
        assert_int_equal(pos, -100000);
        assert_int_equal(hpfc_cia402_decode_sw(sw), HPFC_CIA402_S_OP_ENABLED);
    }
    {
        const uint8_t d[] = {0x18, 0xFC, 0xFF, 0xFF, 0x09};  /* -1000, mode 9 */
        assert_int_equal(hpfc_co_tpdo2_encode(&f, 1, -1000, 9), HPFC_PORT_OK);
        expect_frame(&f, 0x281, d, 5);
        assert_int_equal(hpfc_co_tpdo2_decode(&f, &vel, &md), HPFC_PORT_OK);
        assert_int_equal(vel, -1000);
        assert_int_equal(md, 9);
    }
    {
        const uint8_t d[] = {0x05};
        assert_int_equal(hpfc_co_heartbeat(&f, 5, HPFC_CO_HB_OPERATIONAL), HPFC_PORT_OK);
        expect_frame(&f, 0x705, d, 1);
        assert_int_equal(hpfc_co_heartbeat_decode(&f, &hs), HPFC_PORT_OK);
        assert_int_equal(hs, 0x05);
    }
    {
        /* EMCY of node 2: 0x2310 continuous over-current, register 0x03 (generic + current) */
        const uint8_t d[] = {0x10, 0x23, 0x03, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE};
        memset(&f, 0, sizeof f);
        f.can_id = 0x082;
        f.len = 8;
        memcpy(f.data, d, 8);
        assert_int_equal(hpfc_co_classify(&f, &id), HPFC_PORT_OK);
        assert_int_equal(id.fn, HPFC_CO_FN_EMCY);
        assert_int_equal(id.node, 2);
        assert_int_equal(hpfc_co_emcy_decode(&f, &e), HPFC_PORT_OK);
        assert_int_equal(e.code, 0x2310);
        assert_int_equal(e.reg, 0x03);
        assert_int_equal(e.vendor[0], 0xAA);
        assert_int_equal(e.vendor[4], 0xEE);
        assert_int_equal(hpfc_co_emcy_encode(&g, 2, 0x2310, 0x03, &d[3]), HPFC_PORT_OK);
        assert_memory_equal(&f, &g, 16);
    }
    {
        const uint8_t d[] = {0x2F, 0x60, 0x60, 0x00, 0x09, 0x00, 0x00, 0x00};
        const uint8_t ok[] = {0x60, 0x60, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00};
        const uint8_t ab[] = {0x80, 0x60, 0x60, 0x00, 0x30, 0x00, 0x09, 0x06};
        uint8_t cmd, sub;
        uint16_t index;
        uint32_t value, abort_code;
        int size;
        assert_int_equal(hpfc_co_sdo_write(&f, 2, 0x6060, 0, 9, 1), HPFC_PORT_OK);
        expect_frame(&f, 0x602, d, 8);
        assert_int_equal(hpfc_co_sdo_request_decode(&f, &cmd, &index, &sub, &value, &size),
                         HPFC_PORT_OK);
        assert_int_equal(index, 0x6060);
        assert_int_equal(value, 9);
        assert_int_equal(size, 1);
        assert_int_equal(hpfc_co_sdo_response(&f, 2, 0x6060, 0, 0), HPFC_PORT_OK);
        expect_frame(&f, 0x582, ok, 8);
        assert_int_equal(hpfc_co_sdo_response(&f, 2, 0x6060, 0, 0x06090030u), HPFC_PORT_OK);
        expect_frame(&f, 0x582, ab, 8);
        assert_int_equal(hpfc_co_sdo_response_decode(&f, &index, &sub, &abort_code),
                         HPFC_PORT_OK);
        assert_int_equal(abort_code, 0x06090030u);
    }
    /* COB-IDs of the four PDOs each way, and the ranges. */
    assert_int_equal(hpfc_co_cob_tpdo(1, 7), 0x187);
    assert_int_equal(hpfc_co_cob_tpdo(4, 7), 0x487);
    assert_int_equal(hpfc_co_cob_rpdo(2, 127), 0x37F);
    assert_int_equal(hpfc_co_cob_rpdo(4, 1), 0x501);
    assert_int_equal(hpfc_co_cob_tpdo(5, 1), 0);
    assert_int_equal(hpfc_co_cob_rpdo(1, 0), 0);
    assert_int_equal(hpfc_co_rpdo1_encode(&f, 128, 0, 0), HPFC_PORT_E_ARG);
    assert_int_equal(hpfc_co_nmt(&f, HPFC_CO_NMT_START, 0), HPFC_PORT_OK);  /* all nodes */
    f.can_id = 0x325;  /* RPDO2 of node 0x25 */
    f.len = 0;
    assert_int_equal(hpfc_co_classify(&f, &id), HPFC_PORT_OK);
    assert_int_equal(id.fn, HPFC_CO_FN_RPDO);
    assert_int_equal(id.pdo, 2);
    assert_int_equal(id.node, 0x25);
    f.can_id = 0x181 | CAN_EFF_FLAG;
    assert_int_equal(hpfc_co_classify(&f, &id), HPFC_PORT_E_PROTO);
    /* CiA 402's statusword patterns (docs/cia402.md), with don't-care bits set. */
    assert_int_equal(hpfc_cia402_decode_sw(0x0000), HPFC_CIA402_S_NOT_READY);
    assert_int_equal(hpfc_cia402_decode_sw(0xFFB0 & ~0x4F), HPFC_CIA402_S_NOT_READY);
    assert_int_equal(hpfc_cia402_decode_sw(0x0270), HPFC_CIA402_S_SWITCH_ON_DISABLED);
    assert_int_equal(hpfc_cia402_decode_sw(0x0231), HPFC_CIA402_S_READY);
    assert_int_equal(hpfc_cia402_decode_sw(0x8233), HPFC_CIA402_S_SWITCHED_ON);
    assert_int_equal(hpfc_cia402_decode_sw(0x0637), HPFC_CIA402_S_OP_ENABLED);
    assert_int_equal(hpfc_cia402_decode_sw(0x0217), HPFC_CIA402_S_QUICK_STOP);
    assert_int_equal(hpfc_cia402_decode_sw(0x023F), HPFC_CIA402_S_FAULT_REACTION);
    assert_int_equal(hpfc_cia402_decode_sw(0x0238), HPFC_CIA402_S_FAULT);
}

/* ------------------------------------------------------- the enable sequence */

static void test_enable_sequence_from_fault(void **st)
{
    /* cycle: controlword the drive got, statusword the master got back */
    static const struct { uint16_t cw, sw; hpfc_cia402_state s; } want[] = {
        {0x0000, 0x021F, HPFC_CIA402_S_FAULT_REACTION},  /* NMT start; fault reaction */
        {0x0000, 0x0218, HPFC_CIA402_S_FAULT},
        {0x0000, 0x0218, HPFC_CIA402_S_FAULT},           /* bit 7 clear first */
        {0x0080, 0x0250, HPFC_CIA402_S_SWITCH_ON_DISABLED}, /* rising edge: reset */
        {0x0006, 0x0231, HPFC_CIA402_S_READY},
        {0x0007, 0x0233, HPFC_CIA402_S_SWITCHED_ON},
        {0x000F, 0x1237, HPFC_CIA402_S_OP_ENABLED},
    };
    const uint8_t node[] = {2};
    rig r;
    hpfc_cia402 *d;
    size_t k;
    (void)st;
    rig_open(&r, 1, node, 9, 9);
    d = &r.g.drive[0];
    /* Idle master: SYNC only, nothing for the drive (its boot-up comes back). */
    rig_step(&r);
    assert_int_equal(seen_rpdo(&r, 2, NULL), -1);
    assert_int_equal(seen_count(&r, 0x080), 1);
    assert_int_equal(d->step, HPFC_CIA402_M_IDLE);
    assert_int_equal(d->nmt_state, HPFC_CO_HB_BOOTUP);
    hpfc_cia402_emu_fault(&r.emu[0], 0x2310, 0x03, 0);  /* faulted before the master starts */
    hpfc_cia402_group_enable(&r.g, r.now);
    for (k = 0; k < sizeof want / sizeof want[0]; ++k) {
        rig_step(&r);
        if (k == 0) {  /* NMT start first, SYNC last */
            const uint8_t d2[] = {0x01, 0x02};
            expect_frame(&r.seen[0], 0x000, d2, 2);
            assert_int_equal(r.seen[r.nseen - 1].can_id, 0x080);
        }
        print_message("cycle %d: cw 0x%04X -> sw 0x%04X (%s), master %s\n", (int)k,
                      (unsigned)seen_rpdo(&r, 2, NULL), d->statusword,
                      hpfc_cia402_state_str(d->state), hpfc_cia402_step_str(d->step));
        assert_int_equal(seen_rpdo(&r, 2, NULL), want[k].cw);
        assert_int_equal(d->statusword, want[k].sw);
        assert_int_equal(d->state, want[k].s);
        assert_int_equal(d->step, k + 1 < sizeof want / sizeof want[0]
                                      ? HPFC_CIA402_M_ENABLING : HPFC_CIA402_M_ENABLED);
        assert_int_equal(d->fault.reason, HPFC_CIA402_F_NONE);
    }
    /* The EMCY of the old fault arrived while it was being reset: kept, not a new fault;
     * the reset's EMCY 0x0000 says it is gone. */
    assert_int_equal(d->stats.emcy, 2);
    assert_int_equal(d->emcy_code, 0x0000);
    assert_int_equal(d->stats.nmt_sent, 1);
    assert_true(hpfc_cia402_is_enabled(d));
    /* Enabled: the command goes out, and the drive moves. */
    {
        hpfc_port_cmd c;
        int32_t t = 0;
        memset(&c, 0, sizeof c);
        c.kind = HPFC_CMD_VELOCITY;
        c.n = 1;
        c.v[0] = 1.0;
        assert_int_equal(hpfc_cia402_group_command(&r.g, &c, r.now), HPFC_PORT_OK);
        rig_step(&r);
        assert_int_equal(seen_rpdo(&r, 2, &t), 0x000F);
        assert_int_equal(t, hpfc_cia402_rad_s_to_counts(&d->cfg, 1.0, NULL));
        assert_int_equal(t, 166886);
        assert_int_equal(r.poll_rc, HPFC_PORT_OK);
        c.kind = HPFC_CMD_POSITION;  /* wrong kind for a mode-9 drive */
        assert_int_equal(hpfc_cia402_group_command(&r.g, &c, r.now), HPFC_PORT_E_ARG);
        c.kind = HPFC_CMD_VELOCITY;
        c.n = 2;
        assert_int_equal(hpfc_cia402_group_command(&r.g, &c, r.now), HPFC_PORT_E_ARG);
    }
    rig_close(&r);
}

/* A drive walked up from switch on disabled (no fault), then disabled and re-enabled
 * from switched on: every controlword checked; a commanded velocity before enabling is
 * never sent. */
static void test_enable_disable_reenable(void **st)
{
    const uint8_t node[] = {4};
    rig r;
    hpfc_cia402 *d;
    int32_t t = -1;
    int k;
    (void)st;
    rig_open(&r, 1, node, 9, 9);
    d = &r.g.drive[0];
    hpfc_cia402_set_target(d, 2.0);  /* must not leak out before enabled */
    hpfc_cia402_group_enable(&r.g, r.now);
    rig_step(&r);   /* not ready */
    assert_int_equal(d->state, HPFC_CIA402_S_NOT_READY);
    assert_int_equal(seen_count(&r, 0x000), 1);
    assert_int_equal(seen_rpdo(&r, 4, &t), 0x0000);
    assert_int_equal(t, 0);
    rig_step(&r);   /* switch on disabled by itself */
    assert_int_equal(d->state, HPFC_CIA402_S_SWITCH_ON_DISABLED);
    assert_int_equal(seen_rpdo(&r, 4, &t), 0x0000);
    /* Its boot-up came after our NMT start (it was just powered): start sent again. */
    assert_int_equal(seen_count(&r, 0x000), 1);
    assert_int_equal(d->stats.nmt_sent, 2);
    rig_step(&r);
    assert_int_equal(seen_rpdo(&r, 4, &t), 0x0006);
    assert_int_equal(d->state, HPFC_CIA402_S_READY);
    rig_step(&r);
    assert_int_equal(seen_rpdo(&r, 4, &t), 0x0007);
    assert_int_equal(d->state, HPFC_CIA402_S_SWITCHED_ON);
    rig_step(&r);
    assert_int_equal(seen_rpdo(&r, 4, &t), 0x000F);
    assert_int_equal(t, 0);
    assert_true(hpfc_cia402_is_enabled(d));
    rig_step(&r);   /* the stale 2 rad/s was dropped on entering enabled */
    assert_int_equal(seen_rpdo(&r, 4, &t), 0x000F);
    assert_int_equal(t, 0);
    /* Disable: 0x0000 until switch on disabled. */
    hpfc_cia402_disable(d, r.now);
    rig_step(&r);
    assert_int_equal(seen_rpdo(&r, 4, &t), 0x0000);
    assert_int_equal(d->state, HPFC_CIA402_S_SWITCH_ON_DISABLED);
    assert_int_equal(d->step, HPFC_CIA402_M_DISABLED);
    for (k = 0; k < 1500; ++k) rig_step(&r);  /* disabled is a resting state: no timeout */
    assert_int_equal(d->step, HPFC_CIA402_M_DISABLED);
    assert_int_equal(d->fault.reason, HPFC_CIA402_F_NONE);
    /* Re-enable: NMT start again (harmless), then 06, 07, 0F. */
    hpfc_cia402_enable(d, r.now);
    rig_step(&r);
    assert_int_equal(seen_count(&r, 0x000), 1);
    assert_int_equal(seen_rpdo(&r, 4, &t), 0x0000);
    rig_step(&r);
    assert_int_equal(seen_rpdo(&r, 4, &t), 0x0006);
    rig_step(&r);
    assert_int_equal(seen_rpdo(&r, 4, &t), 0x0007);
    rig_step(&r);
    assert_int_equal(seen_rpdo(&r, 4, &t), 0x000F);
    assert_true(hpfc_cia402_is_enabled(d));
    rig_close(&r);
}

/* ------------------------------------------------------------- fault reset */

static void test_fault_reset_rising_edge(void **st)
{
    const uint8_t node[] = {3};
    rig r;
    hpfc_cia402 *d;
    hpfc_cia402_emu *e;
    struct can_frame f;
    int k, saw80 = 0, cw_before_80 = -1, prev = -1;
    (void)st;
    rig_open(&r, 1, node, 9, 9);
    d = &r.g.drive[0];
    e = &r.emu[0];
    /* Drive level, frames written by hand on the master end: a fault, 0x80 held (no
     * edge) does nothing, 0x00 then 0x80 resets. */
    hpfc_cia402_emu_fault(e, 0x5441, 0x01, 1);  /* cause persists */
    assert_int_equal(hpfc_co_nmt(&f, HPFC_CO_NMT_START, 3), HPFC_PORT_OK);
    assert_int_equal(hpfc_can_send(&r.m, &f, 0), HPFC_PORT_OK);
    for (k = 0; k < 3; ++k) {  /* 0x80 from the start: the first is an edge from 0 */
        assert_int_equal(hpfc_co_rpdo1_encode(&f, 3, 0x0080, 0), HPFC_PORT_OK);
        assert_int_equal(hpfc_can_send(&r.m, &f, 0), HPFC_PORT_OK);
        hpfc_co_sync(&f);
        assert_int_equal(hpfc_can_send(&r.m, &f, 0), HPFC_PORT_OK);
        rig_bus(&r);
    }
    assert_int_equal(e->state, HPFC_CIA402_S_FAULT);  /* the edge came while the cause was on */
    hpfc_cia402_emu_clear_cause(e);
    for (k = 0; k < 3; ++k) {  /* 0x80 held: no edge, no reset */
        assert_int_equal(hpfc_co_rpdo1_encode(&f, 3, 0x0080, 0), HPFC_PORT_OK);
        assert_int_equal(hpfc_can_send(&r.m, &f, 0), HPFC_PORT_OK);
        hpfc_co_sync(&f);
        assert_int_equal(hpfc_can_send(&r.m, &f, 0), HPFC_PORT_OK);
        rig_bus(&r);
        assert_int_equal(e->state, HPFC_CIA402_S_FAULT);
    }
    assert_int_equal(hpfc_co_rpdo1_encode(&f, 3, 0x0000, 0), HPFC_PORT_OK);
    assert_int_equal(hpfc_can_send(&r.m, &f, 0), HPFC_PORT_OK);
    hpfc_co_sync(&f);
    assert_int_equal(hpfc_can_send(&r.m, &f, 0), HPFC_PORT_OK);
    rig_bus(&r);
    assert_int_equal(e->state, HPFC_CIA402_S_FAULT);
    assert_int_equal(hpfc_co_rpdo1_encode(&f, 3, 0x0080, 0), HPFC_PORT_OK);
    assert_int_equal(hpfc_can_send(&r.m, &f, 0), HPFC_PORT_OK);
    hpfc_co_sync(&f);
    assert_int_equal(hpfc_can_send(&r.m, &f, 0), HPFC_PORT_OK);
    rig_bus(&r);
    assert_int_equal(e->state, HPFC_CIA402_S_SWITCH_ON_DISABLED);
    rig_close(&r);

    /* Master level: a reset that fails (cause still there) times out stuck in fault; a
     * new enable request sends bit 7 clear before setting it again. */
    rig_open(&r, 1, node, 9, 9);
    d = &r.g.drive[0];
    e = &r.emu[0];
    hpfc_cia402_emu_fault(e, 0x5441, 0x01, 1);
    hpfc_cia402_group_enable(&r.g, r.now);
    for (k = 0; k < 1200 && d->step != HPFC_CIA402_M_FAULT; ++k) {
        int cw;
        rig_step(&r);
        cw = seen_rpdo(&r, 3, NULL);
        if (cw == 0x80 && !saw80) {
            saw80 = 1;
            cw_before_80 = prev;
        }
        if (saw80 && d->step == HPFC_CIA402_M_ENABLING) assert_int_equal(cw, 0x0080);
        prev = cw;
    }
    assert_true(saw80);
    assert_int_equal(cw_before_80, 0x0000);
    assert_int_equal(d->fault.reason, HPFC_CIA402_F_TIMEOUT);
    assert_int_equal(d->fault.drive_state, HPFC_CIA402_S_FAULT);
    assert_int_equal(d->fault.emcy_code, 0x5441);  /* the code of the fault is kept */
    rig_step(&r);
    assert_int_equal(seen_rpdo(&r, 3, NULL), 0x0002);  /* a faulted master quick-stops */
    hpfc_cia402_emu_clear_cause(e);
    hpfc_cia402_group_enable(&r.g, r.now);
    assert_int_equal(d->fault.reason, HPFC_CIA402_F_NONE);
    rig_step(&r);
    assert_int_equal(seen_rpdo(&r, 3, NULL), 0x0000);
    rig_step(&r);
    assert_int_equal(seen_rpdo(&r, 3, NULL), 0x0000);  /* bit 7 clear, seen operational */
    rig_step(&r);
    assert_int_equal(seen_rpdo(&r, 3, NULL), 0x0080);
    assert_int_equal(d->state, HPFC_CIA402_S_SWITCH_ON_DISABLED);
    assert_true(run_until_enabled(&r, 10) > 0);
    rig_close(&r);
}

/* --------------------------------------------------------------- timeouts */

/* Enable with the drive frozen in `stuck`: the timeout must name that state, come after
 * the configured time (1 s by default) and within one period of it. */
static void check_timeout(hpfc_cia402_state stuck, int silent, int8_t drive_mode,
                          hpfc_cia402_fault reason, hpfc_cia402_step step)
{
    const uint8_t node[] = {5};
    rig r;
    hpfc_cia402 *d;
    uint64_t t_in = 0;
    int k, saw_0f = 0;
    rig_open(&r, 1, node, 9, drive_mode);
    d = &r.g.drive[0];
    if (stuck == HPFC_CIA402_S_FAULT) hpfc_cia402_emu_fault(&r.emu[0], 0x3210, 0x05, 1);
    else if (stuck != HPFC_CIA402_S_UNKNOWN) {
        r.emu[0].frozen = 1;
        r.emu[0].frozen_state = stuck;
    }
    r.emu[0].silent = silent;
    hpfc_cia402_group_enable(&r.g, r.now);
    if (stuck == HPFC_CIA402_S_UNKNOWN) t_in = r.now;
    for (k = 0; k < 2000 && d->step != HPFC_CIA402_M_FAULT; ++k) {
        uint64_t t = r.now;
        rig_step(&r);
        if (seen_rpdo(&r, 5, NULL) == 0x000F) saw_0f = 1;
        if (!t_in && d->state == stuck && d->step != HPFC_CIA402_M_FAULT) t_in = t;
    }
    print_message("stuck in %-22s: %s after %.3f s, master was %s\n",
                  hpfc_cia402_state_str(stuck), hpfc_cia402_fault_str(d->fault.reason),
                  (double)(d->fault.t_ns - t_in) * 1e-9, hpfc_cia402_step_str(d->fault.step));
    assert_int_equal(d->step, HPFC_CIA402_M_FAULT);
    assert_int_equal(d->fault.reason, reason);
    assert_int_equal(d->fault.drive_state, stuck);
    assert_int_equal(d->fault.step, step);
    assert_true(d->fault.t_ns - t_in > 1000 * MS);
    assert_true(d->fault.t_ns - t_in <= 1000 * MS + PERIOD_NS);
    if (reason == HPFC_CIA402_F_MODE) {
        assert_false(saw_0f);  /* never enabled in the wrong mode */
        assert_int_equal(d->fault.mode_display, 8);
    }
    rig_close(&r);
}

static void test_transition_timeouts(void **st)
{
    (void)st;
    check_timeout(HPFC_CIA402_S_UNKNOWN, 1, 9, HPFC_CIA402_F_TIMEOUT,
                  HPFC_CIA402_M_STARTING);  /* no TPDO1 at all after NMT start */
    check_timeout(HPFC_CIA402_S_NOT_READY, 0, 9, HPFC_CIA402_F_TIMEOUT,
                  HPFC_CIA402_M_ENABLING);
    check_timeout(HPFC_CIA402_S_FAULT, 0, 9, HPFC_CIA402_F_TIMEOUT, HPFC_CIA402_M_ENABLING);
    check_timeout(HPFC_CIA402_S_SWITCH_ON_DISABLED, 0, 9, HPFC_CIA402_F_TIMEOUT,
                  HPFC_CIA402_M_ENABLING);
    check_timeout(HPFC_CIA402_S_READY, 0, 9, HPFC_CIA402_F_TIMEOUT, HPFC_CIA402_M_ENABLING);
    check_timeout(HPFC_CIA402_S_SWITCHED_ON, 0, 9, HPFC_CIA402_F_TIMEOUT,
                  HPFC_CIA402_M_ENABLING);
    /* A drive commissioned in mode 8 for a mode-9 master: stuck in switched on. */
    check_timeout(HPFC_CIA402_S_SWITCHED_ON, 0, 8, HPFC_CIA402_F_MODE,
                  HPFC_CIA402_M_ENABLING);
}

static void test_stop_and_disable_timeouts(void **st)
{
    const uint8_t node[] = {6};
    rig r;
    hpfc_cia402 *d;
    uint64_t t_req;
    int k;
    (void)st;
    /* Quick stop ignored */
    rig_open(&r, 1, node, 9, 9);
    d = &r.g.drive[0];
    hpfc_cia402_group_enable(&r.g, r.now);
    assert_true(run_until_enabled(&r, 10) > 0);
    r.emu[0].frozen = 1;
    r.emu[0].frozen_state = HPFC_CIA402_S_OP_ENABLED;
    t_req = r.now;
    hpfc_cia402_quick_stop(d, r.now);
    for (k = 0; k < 1100 && d->step != HPFC_CIA402_M_FAULT; ++k) rig_step(&r);
    assert_int_equal(d->fault.reason, HPFC_CIA402_F_TIMEOUT);
    assert_int_equal(d->fault.drive_state, HPFC_CIA402_S_OP_ENABLED);
    assert_int_equal(d->fault.step, HPFC_CIA402_M_QUICK_STOP);
    assert_int_equal(d->fault.controlword, 0x0002);
    assert_true(d->fault.t_ns - t_req > 1000 * MS && d->fault.t_ns - t_req <= 1001 * MS);
    rig_close(&r);
    /* Disable ignored */
    rig_open(&r, 1, node, 9, 9);
    d = &r.g.drive[0];
    hpfc_cia402_group_enable(&r.g, r.now);
    assert_true(run_until_enabled(&r, 10) > 0);
    r.emu[0].frozen = 1;
    r.emu[0].frozen_state = HPFC_CIA402_S_OP_ENABLED;
    hpfc_cia402_group_disable(&r.g, r.now);
    for (k = 0; k < 1100 && d->step != HPFC_CIA402_M_FAULT; ++k) rig_step(&r);
    assert_int_equal(d->fault.reason, HPFC_CIA402_F_TIMEOUT);
    assert_int_equal(d->fault.drive_state, HPFC_CIA402_S_OP_ENABLED);
    assert_int_equal(d->fault.step, HPFC_CIA402_M_DISABLING);
    assert_int_equal(d->fault.controlword, 0x0000);
    rig_close(&r);
}

/* ------------------------------------------------------------- quick stop */

static void test_quick_stop(void **st)
{
    const uint8_t node[] = {1};
    rig r;
    hpfc_cia402 *d;
    hpfc_port_cmd c;
    hpfc_port_joints j;
    int32_t t = -1;
    int k;
    (void)st;
    rig_open(&r, 1, node, 9, 9);
    d = &r.g.drive[0];
    hpfc_cia402_group_enable(&r.g, r.now);
    assert_true(run_until_enabled(&r, 10) > 0);
    memset(&c, 0, sizeof c);
    c.kind = HPFC_CMD_VELOCITY;
    c.n = 1;
    c.v[0] = -0.5;
    assert_int_equal(hpfc_cia402_group_command(&r.g, &c, r.now), HPFC_PORT_OK);
    rig_step(&r);
    rig_step(&r);
    hpfc_cia402_group_joints(&r.g, &j);
    assert_true(fabs(j.qd[0] + 0.5) < 1.0 / d->cfg.counts_per_rad_s);
    /* The controller stops: stop = 1 in the command is a quick stop. */
    c.stop = 1;
    assert_int_equal(hpfc_cia402_group_command(&r.g, &c, r.now), HPFC_PORT_OK);
    rig_step(&r);
    assert_int_equal(seen_rpdo(&r, 1, &t), 0x0002);
    assert_int_equal(t, 0);
    assert_int_equal(d->statusword, 0x0217);
    assert_int_equal(d->state, HPFC_CIA402_S_QUICK_STOP);
    hpfc_cia402_group_joints(&r.g, &j);
    assert_true(j.qd[0] == 0.0);
    assert_int_equal(j.enabled_mask, 0);
    assert_int_equal(j.fault_mask, 0);
    rig_step(&r);  /* option code 2: switch on disabled after the stop */
    assert_int_equal(seen_rpdo(&r, 1, &t), 0x0002);
    assert_int_equal(d->state, HPFC_CIA402_S_SWITCH_ON_DISABLED);
    for (k = 0; k < 1500; ++k) rig_step(&r);
    assert_int_equal(d->step, HPFC_CIA402_M_QUICK_STOP);
    assert_int_equal(d->fault.reason, HPFC_CIA402_F_NONE);
    /* From there a new enable walks up again. */
    hpfc_cia402_group_enable(&r.g, r.now);
    assert_true(run_until_enabled(&r, 10) > 0);
    rig_close(&r);

    /* A drive that holds quick stop active (option code 6): no fault while held. */
    rig_open(&r, 1, node, 9, 9);
    d = &r.g.drive[0];
    r.emu[0].cfg.quick_stop_hold = 1;
    hpfc_cia402_group_enable(&r.g, r.now);
    assert_true(run_until_enabled(&r, 10) > 0);
    hpfc_cia402_group_quick_stop(&r.g, r.now);
    for (k = 0; k < 1500; ++k) rig_step(&r);
    assert_int_equal(d->state, HPFC_CIA402_S_QUICK_STOP);
    assert_int_equal(d->step, HPFC_CIA402_M_QUICK_STOP);
    assert_int_equal(d->fault.reason, HPFC_CIA402_F_NONE);
    rig_close(&r);
}

/* --------------------------------------------------- faults while enabled */

static void test_leaves_enabled(void **st)
{
    const uint8_t node[] = {1};
    static const hpfc_cia402_state to[] = {HPFC_CIA402_S_SWITCH_ON_DISABLED,
                                           HPFC_CIA402_S_QUICK_STOP,
                                           HPFC_CIA402_S_SWITCHED_ON};
    size_t i;
    (void)st;
    for (i = 0; i < sizeof to / sizeof to[0]; ++i) {
        rig r;
        hpfc_cia402 *d;
        hpfc_port_joints j;
        int32_t t = -1;
        rig_open(&r, 1, node, 9, 9);
        d = &r.g.drive[0];
        hpfc_cia402_group_enable(&r.g, r.now);
        assert_true(run_until_enabled(&r, 10) > 0);
        hpfc_cia402_set_target(d, 1.0);
        rig_step(&r);
        hpfc_cia402_emu_force_state(&r.emu[0], to[i]);  /* STO, a local panel, ... */
        if (to[i] == HPFC_CIA402_S_SWITCHED_ON) {  /* and it stays there (enable input off) */
            r.emu[0].frozen = 1;
            r.emu[0].frozen_state = to[i];
        }
        rig_step(&r);
        assert_int_equal(d->step, HPFC_CIA402_M_FAULT);
        assert_int_equal(d->fault.reason, HPFC_CIA402_F_LEFT_ENABLED);
        assert_int_equal(d->fault.drive_state, to[i]);
        assert_int_equal(d->fault.step, HPFC_CIA402_M_ENABLED);
        hpfc_cia402_group_joints(&r.g, &j);
        assert_int_equal(j.enabled_mask, 0);
        assert_int_equal(j.fault_mask, 1);
        rig_step(&r);
        assert_int_equal(seen_rpdo(&r, 1, &t), 0x0002);
        assert_int_equal(t, 0);
        rig_close(&r);
    }
}

static void test_emcy_fault(void **st)
{
    const uint8_t node[] = {2};
    rig r;
    hpfc_cia402 *d;
    hpfc_port_joints j;
    (void)st;
    rig_open(&r, 1, node, 9, 9);
    d = &r.g.drive[0];
    hpfc_cia402_group_enable(&r.g, r.now);
    assert_true(run_until_enabled(&r, 10) > 0);
    hpfc_cia402_emu_fault(&r.emu[0], 0x7500, 0x11, 0);  /* communication error */
    rig_step(&r);
    assert_int_equal(d->step, HPFC_CIA402_M_FAULT);
    assert_int_equal(d->fault.reason, HPFC_CIA402_F_EMCY);
    assert_int_equal(d->fault.emcy_code, 0x7500);
    assert_int_equal(d->fault.emcy_reg, 0x11);
    assert_int_equal(d->state, HPFC_CIA402_S_FAULT_REACTION);
    rig_step(&r);
    assert_int_equal(d->state, HPFC_CIA402_S_FAULT);
    assert_int_equal(d->fault.reason, HPFC_CIA402_F_EMCY);  /* the first reason is kept */
    hpfc_cia402_group_joints(&r.g, &j);
    assert_int_equal(j.fault_mask, 1);
    /* Reset and enable again: the EMCY 0x0000 of the reset is no fault. */
    hpfc_cia402_group_enable(&r.g, r.now);
    assert_true(run_until_enabled(&r, 10) > 0);
    assert_int_equal(d->emcy_code, 0x0000);
    assert_int_equal(d->fault.reason, HPFC_CIA402_F_NONE);
    /* A statusword fault without an EMCY is reported as a drive fault. */
    r.emu[0].silent = 1;  /* drop the EMCY */
    hpfc_cia402_emu_fault(&r.emu[0], 0x2310, 0x03, 0);
    r.emu[0].silent = 0;
    rig_step(&r);
    assert_int_equal(d->fault.reason, HPFC_CIA402_F_DRIVE_FAULT);
    assert_int_equal(d->fault.drive_state, HPFC_CIA402_S_FAULT_REACTION);
    rig_close(&r);
}

static void test_heartbeat(void **st)
{
    const uint8_t node[] = {7};
    rig r;
    hpfc_cia402 *d;
    uint64_t t_last_hb = 0;
    int k;
    (void)st;
    rig_open(&r, 1, node, 9, 9);
    d = &r.g.drive[0];
    r.emu[0].cfg.hb_period_ns = 0;  /* producer off: only the boot-up is sent */
    hpfc_cia402_group_enable(&r.g, r.now);
    assert_true(run_until_enabled(&r, 10) > 0);
    for (k = 0; k < 2000; ++k) rig_step(&r);  /* 2 s without any heartbeat: not monitored */
    assert_int_equal(d->step, HPFC_CIA402_M_ENABLED);
    assert_int_equal(d->hb_started, 0);
    assert_int_equal(d->stats.heartbeats, 1);  /* the boot-up, which does not start it */
    r.emu[0].cfg.hb_period_ns = 100 * MS;  /* producer on */
    for (k = 0; k < 500; ++k) {
        uint64_t before = d->stats.heartbeats, t = r.now;
        rig_step(&r);
        if (d->stats.heartbeats != before) t_last_hb = t;
    }
    assert_int_equal(d->hb_started, 1);
    assert_int_equal(d->nmt_state, HPFC_CO_HB_OPERATIONAL);
    assert_int_equal(d->step, HPFC_CIA402_M_ENABLED);
    r.emu[0].cfg.hb_period_ns = 0;  /* the producer dies; TPDOs still flow */
    for (k = 0; k < 1000 && d->step != HPFC_CIA402_M_FAULT; ++k) rig_step(&r);
    assert_int_equal(d->fault.reason, HPFC_CIA402_F_HEARTBEAT);
    print_message("heartbeat timeout reported %.3f s after the last heartbeat\n",
                  (double)(d->fault.t_ns - t_last_hb) * 1e-9);
    assert_true(d->fault.t_ns - t_last_hb > 300 * MS);
    assert_true(d->fault.t_ns - t_last_hb <= 300 * MS + PERIOD_NS);
    rig_close(&r);

    /* A drive that reboots while enabled (boot-up) is an NMT fault. */
    rig_open(&r, 1, node, 9, 9);
    d = &r.g.drive[0];
    hpfc_cia402_group_enable(&r.g, r.now);
    assert_true(run_until_enabled(&r, 10) > 0);
    {
        struct can_frame f;
        (void)hpfc_co_nmt(&f, HPFC_CO_NMT_RESET_NODE, 7);
        (void)hpfc_cia402_emu_rx(&r.emu[0], &f, r.now);
    }
    rig_step(&r);
    assert_int_equal(d->fault.reason, HPFC_CIA402_F_NMT);
    assert_int_equal(d->fault.nmt_state, HPFC_CO_HB_BOOTUP);
    rig_close(&r);

    /* Someone else stops the node (NMT stop): its next heartbeat says so. */
    rig_open(&r, 1, node, 9, 9);
    d = &r.g.drive[0];
    hpfc_cia402_group_enable(&r.g, r.now);
    assert_true(run_until_enabled(&r, 10) > 0);
    {
        struct can_frame f;
        (void)hpfc_co_nmt(&f, HPFC_CO_NMT_STOP, 0);  /* all nodes */
        (void)hpfc_cia402_emu_rx(&r.emu[0], &f, r.now);
    }
    for (k = 0; k < 150 && d->step != HPFC_CIA402_M_FAULT; ++k) rig_step(&r);
    assert_int_equal(d->fault.reason, HPFC_CIA402_F_NMT);
    assert_int_equal(d->fault.nmt_state, HPFC_CO_HB_STOPPED);
    rig_close(&r);
}

static void test_tpdo_timeout(void **st)
{
    const uint8_t node[] = {1, 2};
    rig r;
    uint64_t t_off;
    int k;
    (void)st;
    rig_open(&r, 2, node, 9, 9);
    hpfc_cia402_group_enable(&r.g, r.now);
    assert_true(run_until_enabled(&r, 10) > 0);
    r.emu[1].silent = 1;  /* unplugged */
    t_off = r.now - PERIOD_NS;  /* its last TPDO1 */
    for (k = 0; k < 200 && r.g.drive[1].step != HPFC_CIA402_M_FAULT; ++k) rig_step(&r);
    assert_int_equal(r.g.drive[1].fault.reason, HPFC_CIA402_F_TPDO_TIMEOUT);
    assert_true(r.g.drive[1].fault.t_ns - t_off > 100 * MS);
    assert_true(r.g.drive[1].fault.t_ns - t_off <= 102 * MS);
    assert_int_equal(r.g.drive[0].step, HPFC_CIA402_M_ENABLED);
    rig_step(&r);
    assert_int_equal(r.poll_rc, HPFC_PORT_OK);  /* the dead drive is no longer waited for */
    rig_close(&r);
}

/* ----------------------------------------------------------------- units */

static void test_units_round_trip(void **st)
{
    hpfc_cia402_cfg c;
    rng_state g;
    double worst_v = 0.0, worst_q = 0.0;
    int k, s;
    (void)st;
    rng_seed(&g, 402);
    for (s = 0; s < 3; ++s) {
        hpfc_cia402_cfg_default(&c, 1);
        if (s == 1) {  /* a geared joint, reversed, with an offset: 10 000 lines x 4 x 101 */
            c.counts_per_rad = -40000.0 * 101.0 / 6.283185307179586;
            c.counts_per_rad_s = -40000.0 * 101.0 / 6.283185307179586 / 10.0;  /* 0.1 unit */
            c.zero_counts = 123456;
        } else if (s == 2) {
            c.counts_per_rad = 1000.0;
            c.counts_per_rad_s = 1.0;  /* a coarse unit: one count is a whole rad/s */
        }
        for (k = 0; k < 10000; ++k) {
            double v = 10.0 * rng_normal(&g), q = 3.0 * rng_normal(&g);
            int clipped = 1;
            int32_t cv = hpfc_cia402_rad_s_to_counts(&c, v, &clipped);
            int32_t cq = hpfc_cia402_rad_to_counts(&c, q, &clipped);
            double ev = fabs(hpfc_cia402_counts_to_rad_s(&c, cv) - v) * fabs(c.counts_per_rad_s);
            double eq = fabs(hpfc_cia402_counts_to_rad(&c, cq) - q) * fabs(c.counts_per_rad);
            assert_int_equal(clipped, 0);
            worst_v = fmax(worst_v, ev);
            worst_q = fmax(worst_q, eq);
        }
    }
    print_message("worst round trip: %.6f count (velocity), %.6f count (position)\n",
                  worst_v, worst_q);
    assert_true(worst_v <= 0.5 + 1e-6);  /* within half a count: rounding to nearest */
    assert_true(worst_q <= 0.5 + 1e-6);
    hpfc_cia402_cfg_default(&c, 1);
    assert_int_equal(hpfc_cia402_rad_s_to_counts(&c, 1.0, NULL), 166886);  /* 2^20 / 2 pi */
    assert_int_equal(hpfc_cia402_rad_s_to_counts(&c, -1.0, NULL), -166886);
    assert_int_equal(hpfc_cia402_rad_to_counts(&c, 6.283185307179586, NULL), 1048576);
}

static void test_saturation(void **st)
{
    hpfc_cia402_cfg c;
    hpfc_cia402 d;
    struct can_frame out[3];
    int clipped = 0, n;
    uint16_t cw;
    int32_t t;
    (void)st;
    hpfc_cia402_cfg_default(&c, 9);
    assert_int_equal(hpfc_cia402_rad_s_to_counts(&c, 1e12, &clipped), INT32_MAX);
    assert_int_equal(clipped, 1);
    assert_int_equal(hpfc_cia402_rad_s_to_counts(&c, -1e12, &clipped), INT32_MIN);
    assert_int_equal(clipped, 1);
    assert_int_equal(hpfc_cia402_rad_s_to_counts(&c, INFINITY, &clipped), INT32_MAX);
    assert_int_equal(hpfc_cia402_rad_s_to_counts(&c, NAN, &clipped), 0);
    assert_int_equal(clipped, 1);
    assert_int_equal(hpfc_cia402_rad_to_counts(&c, -INFINITY, &clipped), INT32_MIN);
    /* Just inside the range: no clipping. */
    c.counts_per_rad_s = 1.0;
    assert_int_equal(hpfc_cia402_rad_s_to_counts(&c, 2147483647.0, &clipped), INT32_MAX);
    assert_int_equal(clipped, 0);
    assert_int_equal(hpfc_cia402_rad_s_to_counts(&c, -2147483648.0, &clipped), INT32_MIN);
    assert_int_equal(clipped, 0);
    assert_int_equal(hpfc_cia402_rad_s_to_counts(&c, 2147483647.6, &clipped), INT32_MAX);
    assert_int_equal(clipped, 1);
    /* On the wire: an enabled drive (frames fed by hand) given 1e12 rad/s sends 0x7FFFFFFF. */
    hpfc_cia402_cfg_default(&c, 9);
    assert_int_equal(hpfc_cia402_init(&d, &c), HPFC_PORT_OK);
    hpfc_cia402_enable(&d, 0);
    {
        struct can_frame f;
        int32_t v;
        int8_t m;
        const uint16_t sws[] = {0x0250, 0x0231, 0x0233, 0x1237};
        size_t i;
        for (i = 0; i < 4; ++i) {
            n = hpfc_cia402_tx(&d, i, out, 3);
            assert_true(n >= 1);
            (void)hpfc_co_tpdo2_encode(&f, 9, 0, 9);
            assert_int_equal(hpfc_cia402_rx(&d, &f, i), HPFC_PORT_OK);
            (void)hpfc_co_tpdo1_encode(&f, 9, sws[i], 0);
            assert_int_equal(hpfc_cia402_rx(&d, &f, i), HPFC_PORT_OK);
            (void)v;
            (void)m;
        }
        n = hpfc_cia402_tx(&d, 5, out, 3);  /* the 0x0F that the drive answered above */
    }
    assert_true(hpfc_cia402_is_enabled(&d));
    hpfc_cia402_set_target(&d, 1e12);
    n = hpfc_cia402_tx(&d, 6, out, 3);
    assert_int_equal(n, 1);
    assert_int_equal(hpfc_co_rpdo1_decode(&out[0], &cw, &t), HPFC_PORT_OK);
    assert_int_equal(cw, 0x000F);
    assert_int_equal(t, INT32_MAX);
    {
        const uint8_t dd[] = {0x0F, 0x00, 0xFF, 0xFF, 0xFF, 0x7F};
        expect_frame(&out[0], 0x209, dd, 6);
    }
    hpfc_cia402_set_target(&d, -1e300);
    (void)hpfc_cia402_tx(&d, 7, out, 3);
    assert_int_equal(hpfc_co_rpdo1_decode(&out[0], &cw, &t), HPFC_PORT_OK);
    assert_int_equal(t, INT32_MIN);
    hpfc_cia402_set_target(&d, NAN);
    (void)hpfc_cia402_tx(&d, 8, out, 3);
    assert_int_equal(hpfc_co_rpdo1_decode(&out[0], &cw, &t), HPFC_PORT_OK);
    assert_int_equal(t, 0);
    assert_int_equal(d.stats.saturated, 3);
    assert_int_equal(hpfc_cia402_tx(&d, 9, out, 2), HPFC_PORT_E_ARG);
}

/* Position mode 8: nothing jumps when enabling, positions are followed. */
static void test_position_mode(void **st)
{
    const uint8_t node[] = {8};
    rig r;
    hpfc_cia402 *d;
    hpfc_port_cmd c;
    hpfc_port_joints j;
    int32_t t = 0;
    int k;
    (void)st;
    rig_open(&r, 1, node, 8, 8);
    d = &r.g.drive[0];
    hpfc_cia402_emu_set_actual(&r.emu[0], 54321.0, 0.0);
    hpfc_cia402_group_enable(&r.g, r.now);
    for (k = 0; k < 10 && !hpfc_cia402_is_enabled(d); ++k) {
        rig_step(&r);
        if (k >= 1) {  /* once a TPDO1 came: the target follows the actual position */
            assert_int_not_equal(seen_rpdo(&r, 8, &t), -1);
            assert_int_equal(t, 54321);
        }
    }
    assert_true(hpfc_cia402_is_enabled(d));
    rig_step(&r);
    assert_int_equal(seen_rpdo(&r, 8, &t), 0x000F);
    assert_int_equal(t, 54321);  /* no jump on enabling */
    memset(&c, 0, sizeof c);
    c.kind = HPFC_CMD_POSITION;
    c.n = 1;
    c.v[0] = 0.5;
    assert_int_equal(hpfc_cia402_group_command(&r.g, &c, r.now), HPFC_PORT_OK);
    rig_step(&r);
    rig_step(&r);
    assert_int_equal(seen_rpdo(&r, 8, &t), 0x000F);
    assert_int_equal(t, hpfc_cia402_rad_to_counts(&d->cfg, 0.5, NULL));
    hpfc_cia402_group_joints(&r.g, &j);
    assert_true(fabs(j.q[0] - 0.5) <= 0.5 / d->cfg.counts_per_rad + 1e-12);
    rig_close(&r);
}

/* Mode by SDO: a drive commissioned in mode 8 is switched to 9 before enabling; an abort
 * is a fault with its code. */
static void test_sdo_mode(void **st)
{
    const uint8_t node[] = {3};
    rig r;
    hpfc_cia402 *d;
    int k, saw_sdo = 0;
    (void)st;
    rig_open(&r, 1, node, 9, 8);
    d = &r.g.drive[0];
    d->cfg.sdo_set_mode = 1;
    hpfc_cia402_group_enable(&r.g, r.now);
    for (k = 0; k < 20 && !hpfc_cia402_is_enabled(d); ++k) {
        int i;
        rig_step(&r);
        for (i = 0; i < r.nseen; ++i)
            if (r.seen[i].can_id == 0x603) {
                const uint8_t want[] = {0x2F, 0x60, 0x60, 0x00, 0x09, 0x00, 0x00, 0x00};
                expect_frame(&r.seen[i], 0x603, want, 8);
                saw_sdo++;
            }
    }
    assert_int_equal(saw_sdo, 1);
    assert_true(hpfc_cia402_is_enabled(d));
    assert_int_equal(d->mode_display, 9);
    assert_int_equal(r.emu[0].mode_display, 9);
    rig_close(&r);
    {
        hpfc_cia402_cfg c;
        hpfc_cia402 m;
        struct can_frame f, out[3];
        hpfc_cia402_cfg_default(&c, 3);
        c.sdo_set_mode = 1;
        assert_int_equal(hpfc_cia402_init(&m, &c), HPFC_PORT_OK);
        hpfc_cia402_enable(&m, 0);
        assert_int_equal(hpfc_cia402_tx(&m, 0, out, 3), 2);  /* NMT, RPDO1 */
        (void)hpfc_co_tpdo1_encode(&f, 3, 0x0250, 0);
        assert_int_equal(hpfc_cia402_rx(&m, &f, 1), HPFC_PORT_OK);
        assert_int_equal(m.step, HPFC_CIA402_M_SET_MODE);
        assert_int_equal(hpfc_cia402_tx(&m, 1, out, 3), 2);  /* SDO, RPDO1 */
        assert_int_equal(out[0].can_id, 0x603);
        (void)hpfc_co_sdo_response(&f, 3, 0x6060, 0, HPFC_CO_SDO_ABORT_RANGE);
        assert_int_equal(hpfc_cia402_rx(&m, &f, 2), HPFC_PORT_OK);
        assert_int_equal(m.step, HPFC_CIA402_M_FAULT);
        assert_int_equal(m.fault.reason, HPFC_CIA402_F_SDO_ABORT);
        assert_int_equal(m.fault.sdo_abort, 0x06090030u);
    }
}

/* ------------------------------------------------------------ 7 drives */

static void test_group_seven_drives(void **st)
{
    const uint8_t node[7] = {11, 12, 13, 14, 15, 16, 17};
    rig r;
    hpfc_port_cmd c;
    hpfc_port_joints j;
    double integ_counts[7] = {0}, integ_rad[7] = {0}, cmd_prev[7] = {0};
    int32_t sent_prev[7] = {0};
    double worst_counts = 0.0, worst_rad = 0.0;
    int k, i, steps;
    uint32_t seq0;
    (void)st;
    rig_open(&r, 7, node, 9, 9);
    hpfc_cia402_group_enable(&r.g, r.now);
    steps = run_until_enabled(&r, 20);
    print_message("7 drives enabled after %d periods\n", steps);
    assert_true(steps > 0 && steps <= 8);
    hpfc_cia402_group_joints(&r.g, &j);
    for (i = 0; i < 7; ++i) assert_true(j.q[i] == 0.0);
    seq0 = j.seq;
    memset(&c, 0, sizeof c);
    c.kind = HPFC_CMD_VELOCITY;
    c.n = 7;
    for (k = 0; k < 1000; ++k) {
        for (i = 0; i < 7; ++i)
            c.v[i] = 0.3 * (i + 1) * sin(6.283185307179586 * k / 500.0 + i) - 0.1 * i;
        assert_int_equal(hpfc_cia402_group_command(&r.g, &c, r.now), HPFC_PORT_OK);
        rig_step(&r);
        assert_int_equal(r.poll_rc, HPFC_PORT_OK);
        hpfc_cia402_group_joints(&r.g, &j);
        assert_int_equal(j.enabled_mask, 0x7F);
        assert_int_equal(j.fault_mask, 0);
        assert_int_equal(j.seq, seq0 + (uint32_t)k + 1u);
        for (i = 0; i < 7; ++i) {
            const hpfc_cia402_cfg *cf = &r.g.drive[i].cfg;
            int32_t t = 0;
            /* The RPDO the drive got carries this command, rounded. */
            assert_int_equal(seen_rpdo(&r, node[i], &t), 0x000F);
            assert_int_equal(t, hpfc_cia402_rad_s_to_counts(cf, c.v[i], NULL));
            /* TPDOs answer the SYNC that applied it: position integrates the previous
             * period's command, velocity actual is this one. */
            integ_counts[i] += (double)sent_prev[i] * 1e-3;
            integ_rad[i] += cmd_prev[i] * 1e-3;
            worst_counts = fmax(worst_counts, fabs(j.q[i] * cf->counts_per_rad - integ_counts[i]));
            worst_rad = fmax(worst_rad, fabs(j.q[i] - integ_rad[i]) * cf->counts_per_rad);
            assert_true(fabs(j.qd[i] - c.v[i]) <= 0.5 / cf->counts_per_rad_s + 1e-12);
            sent_prev[i] = t;
            cmd_prev[i] = c.v[i];
        }
    }
    print_message("1000 SYNC cycles x 7 drives: position vs integrated RPDO targets %.3f "
                  "count, vs integrated rad/s commands %.3f count\n", worst_counts, worst_rad);
    assert_true(worst_counts <= 0.5 + 1e-6);  /* TPDO rounding only */
    assert_true(worst_rad <= 1.0);            /* plus the command quantisation */
    assert_true(fabs(integ_rad[6]) > 0.1);    /* it did move */
    assert_int_equal(r.g.stats.cycles, (uint64_t)(1000 + steps));
    assert_int_equal(r.g.stats.rx_rejected, 0);
    assert_int_equal(r.g.stats.rx_foreign, 0);
    assert_int_equal(r.g.stats.incomplete, 0);
    assert_int_equal(r.m.stats.rx_malformed, 0);
    for (i = 0; i < 7; ++i) assert_int_equal(r.emu[i].dropped_out, 0);
    rig_close(&r);
}

/* ------------------------------------------------- filters, malformed, errors */

static void send_id(hpfc_can_io *io, uint32_t id, uint8_t len)
{
    struct can_frame f;
    memset(&f, 0, sizeof f);
    f.can_id = id;
    f.len = len;
    f.data[0] = 0x05;
    assert_int_equal(hpfc_can_send(io, &f, 0), HPFC_PORT_OK);
}

static void test_filters_other_nodes(void **st)
{
    const uint8_t node[] = {1, 2};
    rig r;
    struct can_frame f;
    hpfc_co_id id;
    const struct can_filter all = {0u, 0u};
    (void)st;
    rig_open(&r, 2, node, 9, 9);
    send_id(&r.s, 0x189, 6);                   /* TPDO1 of node 9 */
    send_id(&r.s, 0x089, 8);                   /* EMCY of node 9 */
    send_id(&r.s, 0x709, 1);                   /* heartbeat of node 9 */
    send_id(&r.s, 0x201, 6);                   /* an RPDO to node 1 (another master) */
    send_id(&r.s, 0x181 | CAN_EFF_FLAG, 6);    /* extended frame, same 11 bits */
    send_id(&r.s, 0x181 | CAN_RTR_FLAG, 0);    /* remote request for TPDO1 */
    send_id(&r.s, 0x701, 1);                   /* ours: a heartbeat of node 1 */
    assert_int_equal(hpfc_cia402_group_poll(&r.g, r.now, 0), HPFC_PORT_NO_DATA);
    assert_int_equal(r.m.stats.rx_filtered, 6);
    assert_int_equal(r.m.stats.rx_frames, 1);
    assert_int_equal(r.g.drive[0].stats.heartbeats, 1);
    assert_int_equal(r.g.stats.rx_foreign, 0);
    /* Without the seam's filters the drives themselves ignore other nodes. */
    assert_int_equal(hpfc_can_set_filters(&r.m, &all, 1), HPFC_PORT_OK);
    send_id(&r.s, 0x189, 6);
    send_id(&r.s, 0x709, 1);
    send_id(&r.s, 0x181 | CAN_EFF_FLAG, 6);
    (void)hpfc_cia402_group_poll(&r.g, r.now, 0);
    assert_int_equal(r.g.stats.rx_foreign, 3);
    assert_int_equal(r.g.drive[0].stats.tpdo1, 0);
    assert_int_equal(r.g.drive[1].stats.heartbeats, 0);
    /* Drive level: another node's frame is not its business. */
    (void)hpfc_co_tpdo1_encode(&f, 3, 0x0237, 0);
    assert_int_equal(hpfc_cia402_rx(&r.g.drive[0], &f, r.now), HPFC_PORT_NO_DATA);
    assert_int_equal(hpfc_co_classify(&f, &id), HPFC_PORT_OK);
    /* No filter at all takes nothing; the error mask alone governs error frames. */
    assert_int_equal(hpfc_can_set_filters(&r.m, NULL, 0), HPFC_PORT_OK);
    send_id(&r.s, 0x701, 1);
    assert_int_equal(hpfc_can_recv(&r.m, &f, 0, NULL), HPFC_PORT_NO_DATA);
    /* An inverted filter: everything but node 1's heartbeat. */
    {
        const struct can_filter inv = {0x701u | CAN_INV_FILTER, CAN_SFF_MASK};
        assert_int_equal(hpfc_can_set_filters(&r.m, &inv, 1), HPFC_PORT_OK);
        send_id(&r.s, 0x701, 1);
        send_id(&r.s, 0x702, 1);
        assert_int_equal(hpfc_can_recv(&r.m, &f, 0, NULL), HPFC_PORT_OK);
        assert_int_equal(f.can_id, 0x702);
    }
    assert_int_equal(hpfc_can_set_filters(&r.m, NULL, HPFC_CAN_MAX_FILTERS + 1),
                     HPFC_PORT_E_ARG);
    rig_close(&r);
}

static void test_malformed_frames(void **st)
{
    const uint8_t node[] = {1};
    rig r;
    hpfc_cia402 *d;
    struct can_frame f;
    unsigned char raw[20];
    uint64_t rej0;
    (void)st;
    rig_open(&r, 1, node, 9, 9);
    d = &r.g.drive[0];
    hpfc_cia402_group_enable(&r.g, r.now);
    assert_true(run_until_enabled(&r, 10) > 0);
    rej0 = d->stats.rejected;
    /* Wrong-length PDOs and services: rejected, counted, nothing used. */
    (void)hpfc_co_tpdo1_encode(&f, 1, 0x0218, 777);  /* would be a fault if believed */
    f.len = 4;
    assert_int_equal(hpfc_can_send(&r.s, &f, 0), HPFC_PORT_OK);
    f.len = 8;
    assert_int_equal(hpfc_can_send(&r.s, &f, 0), HPFC_PORT_OK);
    (void)hpfc_co_tpdo2_encode(&f, 1, 99999, 9);
    f.len = 4;
    assert_int_equal(hpfc_can_send(&r.s, &f, 0), HPFC_PORT_OK);
    (void)hpfc_co_emcy_encode(&f, 1, 0x2310, 1, NULL);
    f.len = 3;
    assert_int_equal(hpfc_can_send(&r.s, &f, 0), HPFC_PORT_OK);
    (void)hpfc_co_heartbeat(&f, 1, 0x33);  /* no such NMT state */
    assert_int_equal(hpfc_can_send(&r.s, &f, 0), HPFC_PORT_OK);
    (void)hpfc_co_heartbeat(&f, 1, 0x05);
    f.len = 2;
    assert_int_equal(hpfc_can_send(&r.s, &f, 0), HPFC_PORT_OK);
    /* Seam level: len 9 in a 16-byte record, a 10-byte and a 20-byte record. */
    (void)hpfc_co_tpdo1_encode(&f, 1, 0x1237, 0);
    f.len = 9;
    assert_int_equal(hpfc_can_send(&r.s, &f, 0), HPFC_PORT_OK);
    memset(raw, 0, sizeof raw);
    raw[0] = 0x81;
    raw[1] = 0x01;
    raw[4] = 6;
    assert_int_equal(hpfc_can_pair_send_raw(&r.s, raw, 10), HPFC_PORT_OK);
    assert_int_equal(hpfc_can_pair_send_raw(&r.s, raw, 20), HPFC_PORT_OK);
    assert_int_equal(hpfc_can_pair_send_raw(&r.s, raw, 0), HPFC_PORT_E_ARG);
    (void)hpfc_cia402_group_poll(&r.g, r.now, 0);
    assert_int_equal(d->stats.rejected - rej0, 6);
    assert_int_equal(r.g.stats.rx_rejected, 6);
    assert_int_equal(r.m.stats.rx_malformed, 3);
    assert_int_equal(d->step, HPFC_CIA402_M_ENABLED);
    assert_int_equal(d->state, HPFC_CIA402_S_OP_ENABLED);
    assert_int_not_equal(d->vel_counts, 99999);
    assert_int_not_equal(d->pos_counts, 777);
    rig_step(&r);  /* and the loop goes on */
    assert_int_equal(r.poll_rc, HPFC_PORT_OK);
    assert_true(hpfc_cia402_is_enabled(d));
    rig_close(&r);
}

static void send_err(hpfc_can_io *io, uint32_t cls, uint8_t d1, uint8_t tec, uint8_t rec)
{
    struct can_frame f;
    memset(&f, 0, sizeof f);
    f.can_id = CAN_ERR_FLAG | cls;
    f.len = CAN_ERR_DLC;
    f.data[1] = d1;
    f.data[6] = tec;
    f.data[7] = rec;
    assert_int_equal(hpfc_can_send(io, &f, 0), HPFC_PORT_OK);
}

static void test_error_frames(void **st)
{
    hpfc_can_io a, b;
    hpfc_cia402_group g;
    hpfc_cia402_group_cfg gc;
    struct can_frame f;
    const hpfc_can_stats *s = &a.stats;
    int got = 0;
    (void)st;
    assert_int_equal(hpfc_can_pair_open(&a, &b), HPFC_PORT_OK);
    /* Default error mask 0: error frames are not delivered (as CAN_RAW). */
    send_err(&b, CAN_ERR_BUSOFF, 0, 0, 0);
    assert_int_equal(hpfc_can_recv(&a, &f, 0, NULL), HPFC_PORT_NO_DATA);
    assert_int_equal(s->rx_filtered, 1);
    assert_int_equal(s->err_frames, 0);
    memset(&gc, 0, sizeof gc);
    gc.n = 1;
    hpfc_cia402_cfg_default(&gc.drive[0], 1);
    assert_int_equal(hpfc_cia402_group_init(&g, &a, &gc, NULL), HPFC_PORT_OK);
    assert_int_equal(a.err_mask, HPFC_CAN_ERR_MASK_ALL);
    send_err(&b, CAN_ERR_LOSTARB, 0, 0, 0);
    send_err(&b, CAN_ERR_ACK, 0, 0, 0);
    send_err(&b, CAN_ERR_CRTL, CAN_ERR_CRTL_RX_WARNING, 0, 0);
    send_err(&b, CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_PASSIVE, 130, 7);
    send_err(&b, CAN_ERR_PROT | CAN_ERR_BUSERROR, 0, 0, 0);
    send_err(&b, CAN_ERR_TRX, 0, 0, 0);
    send_err(&b, CAN_ERR_TX_TIMEOUT, 0, 0, 0);
    send_err(&b, CAN_ERR_BUSOFF, 0, 0, 0);
    while (hpfc_can_recv(&a, &f, 0, NULL) == HPFC_PORT_OK) {
        assert_true(f.can_id & CAN_ERR_FLAG);  /* handed to the caller too */
        (void)hpfc_cia402_group_rx(&g, &f, 0);
        got++;
    }
    assert_int_equal(got, 8);
    assert_int_equal(s->err_frames, 8);
    assert_int_equal(s->err_lost_arb, 1);
    assert_int_equal(s->err_no_ack, 1);
    assert_int_equal(s->err_ctrl, 2);
    assert_int_equal(s->err_warning, 1);
    assert_int_equal(s->err_passive, 1);
    assert_int_equal(s->error_passive, 1);
    assert_int_equal(s->tx_err_counter, 130);
    assert_int_equal(s->rx_err_counter, 7);
    assert_int_equal(s->err_prot, 1);
    assert_int_equal(s->err_bus_error, 1);
    assert_int_equal(s->err_trx, 1);
    assert_int_equal(s->err_tx_timeout, 1);
    assert_int_equal(s->err_bus_off, 1);
    assert_int_equal(s->bus_off, 1);
    assert_int_equal(s->rx_frames, 0);  /* error frames are not data */
    assert_int_equal(g.stats.rx_error_frames, 8);
    assert_int_equal(g.drive[0].stats.rejected, 0);
    send_err(&b, CAN_ERR_RESTARTED, 0, 0, 0);
    assert_int_equal(hpfc_can_recv(&a, &f, 0, NULL), HPFC_PORT_OK);
    assert_int_equal(s->err_restarted, 1);
    assert_int_equal(s->bus_off, 0);
    assert_int_equal(s->error_passive, 0);
    /* A mask naming only bus-off drops the rest. */
    assert_int_equal(hpfc_can_set_err_mask(&a, CAN_ERR_BUSOFF), HPFC_PORT_OK);
    send_err(&b, CAN_ERR_ACK, 0, 0, 0);
    send_err(&b, CAN_ERR_BUSOFF, 0, 0, 0);
    assert_int_equal(hpfc_can_recv(&a, &f, 0, NULL), HPFC_PORT_OK);
    assert_int_equal(f.can_id, CAN_ERR_FLAG | CAN_ERR_BUSOFF);
    assert_int_equal(s->err_no_ack, 1);
    assert_int_equal(s->err_bus_off, 2);
    /* A closed peer is an I/O error, not a hang; a closed endpoint is a state error. */
    hpfc_can_close(&b);
    assert_int_equal(hpfc_can_recv(&a, &f, 0, NULL), HPFC_PORT_E_IO);
    hpfc_can_close(&a);
    assert_int_equal(hpfc_can_recv(&a, &f, 0, NULL), HPFC_PORT_E_STATE);
    assert_int_equal(hpfc_can_send(&a, &f, 0), HPFC_PORT_E_STATE);
}

/* The seam's timeout is real time on the seam's clock (the only place a clock is read). */
static void test_seam_timeout(void **st)
{
    hpfc_can_io a, b;
    struct can_frame f;
    uint64_t waited = 0;
    (void)st;
    assert_int_equal(hpfc_can_pair_open(&a, &b), HPFC_PORT_OK);
    assert_int_equal(hpfc_can_recv(&a, &f, 3 * MS, &waited), HPFC_PORT_NO_DATA);
    assert_true(waited >= 3 * MS && waited < 200 * MS);
    hpfc_co_sync(&f);
    assert_int_equal(hpfc_can_send(&b, &f, 0), HPFC_PORT_OK);
    assert_int_equal(hpfc_can_recv(&a, &f, 1000 * MS, &waited), HPFC_PORT_OK);
    assert_true(waited < 100 * MS);
    assert_int_equal(a.stats.rx_frames, 1);
    assert_int_equal(b.stats.tx_frames, 1);
    hpfc_can_close(&a);
    hpfc_can_close(&b);
}

static void test_config_validation(void **st)
{
    hpfc_cia402_cfg c;
    hpfc_cia402_group_cfg gc;
    hpfc_cia402_group g;
    const char *bad = NULL;
    (void)st;
    hpfc_cia402_cfg_default(&c, 0);
    assert_int_equal(hpfc_cia402_cfg_validate(&c, &bad), HPFC_PORT_E_ARG);
    assert_string_equal(bad, "node");
    hpfc_cia402_cfg_default(&c, 1);
    c.mode = 10;
    assert_int_equal(hpfc_cia402_cfg_validate(&c, &bad), HPFC_PORT_E_ARG);
    assert_string_equal(bad, "mode");
    hpfc_cia402_cfg_default(&c, 1);
    c.counts_per_rad_s = 0.0;
    assert_int_equal(hpfc_cia402_cfg_validate(&c, &bad), HPFC_PORT_E_ARG);
    assert_string_equal(bad, "counts_per_rad_s");
    hpfc_cia402_cfg_default(&c, 1);
    c.counts_per_rad = NAN;
    assert_int_equal(hpfc_cia402_cfg_validate(&c, &bad), HPFC_PORT_E_ARG);
    assert_string_equal(bad, "counts_per_rad");
    hpfc_cia402_cfg_default(&c, 1);
    assert_int_equal(hpfc_cia402_cfg_validate(&c, &bad), HPFC_PORT_OK);
    assert_null(bad);
    memset(&gc, 0, sizeof gc);
    gc.n = 2;
    hpfc_cia402_cfg_default(&gc.drive[0], 4);
    hpfc_cia402_cfg_default(&gc.drive[1], 4);
    assert_int_equal(hpfc_cia402_group_init(&g, NULL, &gc, &bad), HPFC_PORT_E_ARG);
    assert_non_null(bad);
    gc.n = 0;
    assert_int_equal(hpfc_cia402_group_init(&g, NULL, &gc, &bad), HPFC_PORT_E_ARG);
    assert_string_equal(bad, "n");
    gc.n = 2;
    gc.drive[1].node = 5;
    assert_int_equal(hpfc_cia402_group_init(&g, NULL, &gc, &bad), HPFC_PORT_OK);
    assert_int_equal(hpfc_cia402_group_cycle(&g, 0), HPFC_PORT_E_STATE);  /* no seam */
    {
        hpfc_can_io io;
        assert_int_equal(hpfc_can_socketcan_open(&io, ""), HPFC_PORT_E_ARG);
        assert_int_equal(hpfc_can_socketcan_open(&io, "a_name_far_too_long_for_ifnamsiz"),
                         HPFC_PORT_E_ARG);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_frames_byte_exact),
        cmocka_unit_test(test_enable_sequence_from_fault),
        cmocka_unit_test(test_enable_disable_reenable),
        cmocka_unit_test(test_fault_reset_rising_edge),
        cmocka_unit_test(test_transition_timeouts),
        cmocka_unit_test(test_stop_and_disable_timeouts),
        cmocka_unit_test(test_quick_stop),
        cmocka_unit_test(test_leaves_enabled),
        cmocka_unit_test(test_emcy_fault),
        cmocka_unit_test(test_heartbeat),
        cmocka_unit_test(test_tpdo_timeout),
        cmocka_unit_test(test_units_round_trip),
        cmocka_unit_test(test_saturation),
        cmocka_unit_test(test_position_mode),
        cmocka_unit_test(test_sdo_mode),
        cmocka_unit_test(test_group_seven_drives),
        cmocka_unit_test(test_filters_other_nodes),
        cmocka_unit_test(test_malformed_frames),
        cmocka_unit_test(test_error_frames),
        cmocka_unit_test(test_seam_timeout),
        cmocka_unit_test(test_config_validation),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
