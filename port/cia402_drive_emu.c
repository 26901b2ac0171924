/* The emulated CiA 402 drive (see cia402_drive_emu.h): the drive's view of the power
 * state machine, applied at SYNC as a synchronous RPDO would be, so the master meets the
 * same one-cycle latencies it meets on a real bus. */
#include "cia402_drive_emu.h"

#include <math.h>
#include <string.h>

void hpfc_cia402_emu_cfg_default(hpfc_cia402_emu_cfg *c, uint8_t node)
{
    memset(c, 0, sizeof *c);
    c->node = node;
    c->mode = HPFC_CO_MODE_CSV;
    c->hb_period_ns = 100000000u;
    c->integrate = 1;
    c->pos_per_vel_s = 1.0;
    c->not_ready_syncs = 1;
    c->fault_reaction_syncs = 1;
    c->quick_stop_hold = 0;
}

uint16_t hpfc_cia402_emu_statusword(hpfc_cia402_state s)
{
    /* The pattern bits of CiA 402 (docs/cia402.md) plus bits a master must mask away:
     * 4 voltage enabled, 5 quick stop (where the pattern leaves it free), 9 remote,
     * 12 follows the command value (operation enabled in CSP/CSV). */
    switch (s) {
    case HPFC_CIA402_S_NOT_READY: return 0x0200u;
    case HPFC_CIA402_S_SWITCH_ON_DISABLED: return 0x0250u;
    case HPFC_CIA402_S_READY: return 0x0231u;
    case HPFC_CIA402_S_SWITCHED_ON: return 0x0233u;
    case HPFC_CIA402_S_OP_ENABLED: return 0x1237u;
    case HPFC_CIA402_S_QUICK_STOP: return 0x0217u;
    case HPFC_CIA402_S_FAULT_REACTION: return 0x021Fu;
    case HPFC_CIA402_S_FAULT: return 0x0218u;
    case HPFC_CIA402_S_UNKNOWN: break;
    }
    return 0x0200u;
}

static void queue(hpfc_cia402_emu *e, const struct can_frame *f)
{
    if (e->silent) return;
    if (e->out_count == HPFC_CIA402_EMU_OUTBOX) {
        e->dropped_out++;
        return;
    }
    e->out[(e->out_head + e->out_count) % HPFC_CIA402_EMU_OUTBOX] = *f;
    e->out_count++;
}

int hpfc_cia402_emu_pop(hpfc_cia402_emu *e, struct can_frame *f)
{
    if (e->out_count == 0) return 0;
    *f = e->out[e->out_head];
    e->out_head = (e->out_head + 1) % HPFC_CIA402_EMU_OUTBOX;
    e->out_count--;
    return 1;
}

static void send_emcy(hpfc_cia402_emu *e, uint16_t code, uint8_t reg)
{
    struct can_frame f;
    /* CiA 301: EMCY is produced in pre-operational and operational, not in stopped. */
    if (e->nmt != HPFC_CO_HB_PREOP && e->nmt != HPFC_CO_HB_OPERATIONAL) return;
    (void)hpfc_co_emcy_encode(&f, e->cfg.node, code, reg, NULL);
    queue(e, &f);
}

static void boot(hpfc_cia402_emu *e, int power_too)
{
    struct can_frame f;
    (void)hpfc_co_heartbeat(&f, e->cfg.node, HPFC_CO_HB_BOOTUP);
    queue(e, &f);
    e->nmt = HPFC_CO_HB_PREOP;
    e->pend_valid = 0;
    e->have_sync = 0;
    if (power_too) {
        e->state = HPFC_CIA402_S_NOT_READY;
        e->countdown = e->cfg.not_ready_syncs;
        e->cw = 0u;
        e->target = 0;
        e->fault_code = 0u;
        e->fault_persistent = 0;
        e->mode_display = e->cfg.mode;
        if (e->cfg.integrate) e->vel = 0.0;
    }
}

int hpfc_cia402_emu_init(hpfc_cia402_emu *e, const hpfc_cia402_emu_cfg *cfg, uint64_t now_ns)
{
    if (!e || !cfg || cfg->node < 1u || cfg->node > HPFC_CO_NODE_MAX ||
        (cfg->mode != HPFC_CO_MODE_CSV && cfg->mode != HPFC_CO_MODE_CSP) ||
        !isfinite(cfg->pos_per_vel_s) || cfg->not_ready_syncs < 0 ||
        cfg->fault_reaction_syncs < 0)
        return HPFC_PORT_E_ARG;
    memset(e, 0, sizeof *e);
    e->cfg = *cfg;
    e->hb_next_ns = now_ns + cfg->hb_period_ns;
    boot(e, 1);
    return HPFC_PORT_OK;
}

/* Controlword commands as the drive decodes them (CiA 402 Table "device control"). */
static void apply_cw(hpfc_cia402_emu *e, uint16_t cw, int is_new)
{
    const uint16_t prev = e->cw;
    const int edge = is_new && !(prev & 0x80u) && (cw & 0x80u);
    const int disable_voltage = (cw & 0x02u) == 0u;
    const int quick_stop = (cw & 0x06u) == 0x02u;
    const int shutdown = (cw & 0x07u) == 0x06u;
    const int switch_on = (cw & 0x0Fu) == 0x07u;
    const int enable_op = (cw & 0x0Fu) == 0x0Fu;
    e->cw = cw;
    if (e->frozen && e->state == e->frozen_state) return;  /* a drive that does not answer */
    if (e->state == HPFC_CIA402_S_FAULT) {
        if (edge && !e->fault_persistent) {  /* transition 15 */
            e->state = HPFC_CIA402_S_SWITCH_ON_DISABLED;
            e->fault_code = 0u;
            send_emcy(e, 0x0000u, 0u);       /* error reset */
        }
        return;
    }
    if (cw & 0x80u) return;  /* fault reset bit set outside fault: no other command */
    switch (e->state) {
    case HPFC_CIA402_S_SWITCH_ON_DISABLED:
        if (shutdown) e->state = HPFC_CIA402_S_READY;                       /* 2 */
        break;
    case HPFC_CIA402_S_READY:
        if (switch_on || enable_op) e->state = HPFC_CIA402_S_SWITCHED_ON;   /* 3 */
        else if (disable_voltage || quick_stop)
            e->state = HPFC_CIA402_S_SWITCH_ON_DISABLED;                     /* 7 */
        break;
    case HPFC_CIA402_S_SWITCHED_ON:
        if (enable_op) e->state = HPFC_CIA402_S_OP_ENABLED;                 /* 4 */
        else if (shutdown) e->state = HPFC_CIA402_S_READY;                  /* 6 */
        else if (disable_voltage || quick_stop)
            e->state = HPFC_CIA402_S_SWITCH_ON_DISABLED;                     /* 10 */
        break;
    case HPFC_CIA402_S_OP_ENABLED:
        if (switch_on) e->state = HPFC_CIA402_S_SWITCHED_ON;                /* 5 */
        else if (shutdown) e->state = HPFC_CIA402_S_READY;                  /* 8 */
        else if (disable_voltage) e->state = HPFC_CIA402_S_SWITCH_ON_DISABLED; /* 9 */
        else if (quick_stop) {                                               /* 11 */
            e->state = HPFC_CIA402_S_QUICK_STOP;
            e->countdown = 1;
        }
        break;
    case HPFC_CIA402_S_QUICK_STOP:
        if (disable_voltage) e->state = HPFC_CIA402_S_SWITCH_ON_DISABLED;   /* 12 */
        else if (enable_op && e->cfg.quick_stop_hold)
            e->state = HPFC_CIA402_S_OP_ENABLED;                             /* 16 */
        break;
    default:  /* not ready, fault reaction: automatic transitions only */
        break;
    }
}

/* The transitions a drive makes by itself, counted in SYNCs. */
static void auto_step(hpfc_cia402_emu *e)
{
    hpfc_cia402_state next;
    if (e->frozen && e->state == e->frozen_state) return;
    switch (e->state) {
    case HPFC_CIA402_S_NOT_READY: next = HPFC_CIA402_S_SWITCH_ON_DISABLED; break;  /* 1 */
    case HPFC_CIA402_S_FAULT_REACTION: next = HPFC_CIA402_S_FAULT; break;         /* 14 */
    case HPFC_CIA402_S_QUICK_STOP:
        if (e->cfg.quick_stop_hold) return;
        next = HPFC_CIA402_S_SWITCH_ON_DISABLED;  /* 12, option code 2 */
        break;
    default:
        return;
    }
    if (e->countdown > 0) {
        e->countdown--;
        return;
    }
    e->state = next;
}

static void on_sync(hpfc_cia402_emu *e, uint64_t now_ns)
{
    struct can_frame f;
    const int csp = e->mode_display == HPFC_CO_MODE_CSP;
    double dt = 0.0;
    if (e->have_sync && now_ns > e->last_sync_ns) dt = (double)(now_ns - e->last_sync_ns) * 1e-9;
    e->last_sync_ns = now_ns;
    e->have_sync = 1;
    e->syncs++;
    /* The velocity in force over the interval that just ended moved the joint. */
    if (e->cfg.integrate && !csp) e->pos += e->vel * e->cfg.pos_per_vel_s * dt;
    /* A synchronous RPDO takes effect at the SYNC after its reception. */
    if (e->pend_valid) {
        apply_cw(e, e->pend_cw, 1);
        e->target = e->pend_target;
        e->pend_valid = 0;
    } else {
        apply_cw(e, e->cw, 0);
    }
    auto_step(e);
    if (e->cfg.integrate) {
        if (e->state != HPFC_CIA402_S_OP_ENABLED) {
            e->vel = 0.0;  /* not driven (or stopping in quick stop): at rest */
        } else if (!csp) {
            e->vel = (double)e->target;
        } else {
            double next = (double)e->target;
            e->vel = dt > 0.0 ? (next - e->pos) / dt / e->cfg.pos_per_vel_s : 0.0;
            e->pos = next;
        }
    }
    (void)hpfc_co_tpdo1_encode(&f, e->cfg.node, hpfc_cia402_emu_statusword(e->state),
                               (int32_t)lround(e->pos));
    queue(e, &f);
    (void)hpfc_co_tpdo2_encode(&f, e->cfg.node, (int32_t)lround(e->vel), e->mode_display);
    queue(e, &f);
}

static void on_sdo(hpfc_cia402_emu *e, const struct can_frame *req)
{
    struct can_frame f;
    uint8_t cmd, sub;
    uint16_t index;
    uint32_t value, abort_code = 0u;
    int size;
    (void)hpfc_co_sdo_request_decode(req, &cmd, &index, &sub, &value, &size);
    if (size == 0) {
        abort_code = HPFC_CO_SDO_ABORT_CMD;  /* only expedited downloads here */
    } else if (index == HPFC_CO_OBJ_MODE && sub == 0u) {
        int m = (int)(value & 0xFFu);
        if (m > 127) m -= 256;
        if (m == HPFC_CO_MODE_CSV || m == HPFC_CO_MODE_CSP) e->mode_display = (int8_t)m;
        else abort_code = HPFC_CO_SDO_ABORT_RANGE;
    } else {
        abort_code = HPFC_CO_SDO_ABORT_NO_OBJECT;
    }
    (void)hpfc_co_sdo_response(&f, e->cfg.node, index, sub, abort_code);
    queue(e, &f);
}

int hpfc_cia402_emu_rx(hpfc_cia402_emu *e, const struct can_frame *f, uint64_t now_ns)
{
    hpfc_co_id id;
    if (hpfc_co_classify(f, &id) != HPFC_PORT_OK) return HPFC_PORT_NO_DATA;
    switch (id.fn) {
    case HPFC_CO_FN_NMT: {
        uint8_t cmd, node;
        if (hpfc_co_nmt_decode(f, &cmd, &node) != HPFC_PORT_OK) {
            e->rejected++;
            return HPFC_PORT_E_PROTO;
        }
        if (node != 0u && node != e->cfg.node) return HPFC_PORT_NO_DATA;
        switch (cmd) {
        case HPFC_CO_NMT_START: e->nmt = HPFC_CO_HB_OPERATIONAL; break;
        case HPFC_CO_NMT_STOP: e->nmt = HPFC_CO_HB_STOPPED; break;
        case HPFC_CO_NMT_PREOP: e->nmt = HPFC_CO_HB_PREOP; break;
        case HPFC_CO_NMT_RESET_NODE: boot(e, 1); break;
        case HPFC_CO_NMT_RESET_COMM: boot(e, 0); break;
        default: e->rejected++; return HPFC_PORT_E_PROTO;
        }
        return HPFC_PORT_OK;
    }
    case HPFC_CO_FN_SYNC:
        if (f->len != 0u) {  /* the counter variant is not configured here */
            e->rejected++;
            return HPFC_PORT_E_PROTO;
        }
        if (e->nmt == HPFC_CO_HB_OPERATIONAL) on_sync(e, now_ns);
        return HPFC_PORT_OK;
    case HPFC_CO_FN_RPDO: {
        uint16_t cw;
        int32_t target;
        if (id.node != e->cfg.node) return HPFC_PORT_NO_DATA;
        if (id.pdo != 1u) return HPFC_PORT_NO_DATA;
        if (hpfc_co_rpdo1_decode(f, &cw, &target) != HPFC_PORT_OK) {
            e->rejected++;
            return HPFC_PORT_E_PROTO;
        }
        if (e->nmt != HPFC_CO_HB_OPERATIONAL) return HPFC_PORT_OK;  /* PDOs only when op */
        e->pend_cw = cw;
        e->pend_target = target;
        e->pend_valid = 1;
        e->rpdos++;
        return HPFC_PORT_OK;
    }
    case HPFC_CO_FN_SDO_RX:
        if (id.node != e->cfg.node) return HPFC_PORT_NO_DATA;
        if (f->len != 8u) {
            e->rejected++;
            return HPFC_PORT_E_PROTO;
        }
        if (e->nmt == HPFC_CO_HB_PREOP || e->nmt == HPFC_CO_HB_OPERATIONAL) on_sdo(e, f);
        return HPFC_PORT_OK;
    default:
        return HPFC_PORT_NO_DATA;
    }
}

void hpfc_cia402_emu_tick(hpfc_cia402_emu *e, uint64_t now_ns)
{
    struct can_frame f;
    if (e->cfg.hb_period_ns == 0u || now_ns < e->hb_next_ns) return;
    (void)hpfc_co_heartbeat(&f, e->cfg.node, e->nmt);
    queue(e, &f);
    e->hb_next_ns += e->cfg.hb_period_ns;
    if (e->hb_next_ns <= now_ns) e->hb_next_ns = now_ns + e->cfg.hb_period_ns;
}

void hpfc_cia402_emu_fault(hpfc_cia402_emu *e, uint16_t code, uint8_t reg, int persistent)
{
    e->fault_code = code;
    e->fault_persistent = persistent;
    send_emcy(e, code, reg);
    e->state = HPFC_CIA402_S_FAULT_REACTION;
    e->countdown = e->cfg.fault_reaction_syncs;
    if (e->cfg.integrate) e->vel = 0.0;
}

void hpfc_cia402_emu_clear_cause(hpfc_cia402_emu *e)
{
    e->fault_persistent = 0;
}

void hpfc_cia402_emu_force_state(hpfc_cia402_emu *e, hpfc_cia402_state s)
{
    e->state = s;
    e->countdown = 1;
    if (e->cfg.integrate && s != HPFC_CIA402_S_OP_ENABLED) e->vel = 0.0;
}

void hpfc_cia402_emu_set_actual(hpfc_cia402_emu *e, double pos_counts, double vel)
{
    e->pos = pos_counts;
    e->vel = vel;
}
