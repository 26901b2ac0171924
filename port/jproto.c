/* HPJ v1 without sockets or clocks: the byte layout of docs/joint-udp-protocol.md, the
 * strict checks before any field is used, both sides' rules, the robot side's pinned
 * controller and limits. Pure functions of their arguments: the tests and fuzzer drive them. */
#include "jproto.h"

#include <string.h>

/* Doubles travel as their IEEE 754 bit pattern; this holds on every target we build. */
typedef char hpfc_jproto_assert_double_is_64[(sizeof(double) == 8) ? 1 : -1];

const char *hpfc_jproto_rc_str(int rc)
{
    switch (rc) {
    case HPFC_JPROTO_OK: return "ok";
    case HPFC_JPROTO_E_ARG: return "bad argument";
    case HPFC_JPROTO_E_SHORT: return "shorter than a header";
    case HPFC_JPROTO_E_MAGIC: return "bad magic";
    case HPFC_JPROTO_E_VERSION: return "bad version";
    case HPFC_JPROTO_E_TYPE: return "bad type";
    case HPFC_JPROTO_E_N_RANGE: return "n out of 1..7";
    case HPFC_JPROTO_E_LENGTH: return "length does not match n";
    case HPFC_JPROTO_E_N_MISMATCH: return "n differs from ours";
    case HPFC_JPROTO_E_CRC: return "bad crc";
    case HPFC_JPROTO_E_FLAGS: return "undefined flag bit";
    case HPFC_JPROTO_E_RESERVED: return "reserved word not 0";
    case HPFC_JPROTO_E_NONFINITE: return "non-finite double";
    case HPFC_JPROTO_R_FUTURE: return "echo of a future cycle";
    case HPFC_JPROTO_R_STALE: return "echo too old";
    case HPFC_JPROTO_R_REORDERED: return "older than the last accepted";
    case HPFC_JPROTO_R_DUPLICATE: return "duplicate of the last accepted";
    case HPFC_JPROTO_R_FOREIGN: return "not from the pinned controller";
    case HPFC_JPROTO_R_LIMIT: return "beyond the arm's limits";
    default: return "?";
    }
}

/* Bitwise, table-free: at most 152 bytes per message, so 8 shifts a byte cost less
 * than a cache miss on a 1 KiB table would. */
uint32_t hpfc_jproto_crc32(const void *data, size_t len)
{
    const uint8_t *p = (const uint8_t *)data;
    uint32_t crc = 0xFFFFFFFFu;
    size_t i;
    int k;
    for (i = 0; i < len; ++i) {
        crc ^= p[i];
        for (k = 0; k < 8; ++k)
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return crc ^ 0xFFFFFFFFu;
}

/* Converting a uint32_t above INT32_MAX to int32_t is implementation-defined in C99;
 * build the negative value arithmetically instead. */
int32_t hpfc_jproto_seq_diff(uint32_t a, uint32_t b)
{
    uint32_t u = a - b;
    if (u <= 0x7FFFFFFFu) return (int32_t)u;
    return -(int32_t)(~u) - 1;
}

/* ---- little-endian field access ---- */

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static void put_u64(uint8_t *p, uint64_t v)
{
    put_u32(p, (uint32_t)v);
    put_u32(p + 4, (uint32_t)(v >> 32));
}

static uint32_t get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) |
           ((uint32_t)p[3] << 24);
}

static uint64_t get_u64(const uint8_t *p)
{
    return (uint64_t)get_u32(p) | ((uint64_t)get_u32(p + 4) << 32);
}

static uint64_t dbits(double d)
{
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    return u;
}

static double bitsd(uint64_t u)
{
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

/* On the bit pattern, not isfinite(): independent of the FP mode and of -ffast-math. */
static int bits_finite(uint64_t u)
{
    return ((u >> 52) & 0x7FFu) != 0x7FFu;
}

static int all_finite(const double *v, int n)
{
    int i;
    for (i = 0; i < n; ++i)
        if (!bits_finite(dbits(v[i]))) return 0;
    return 1;
}

static void put_header(uint8_t *b, unsigned type, uint8_t n, uint8_t flags)
{
    put_u32(b, HPFC_JPROTO_MAGIC);
    b[4] = (uint8_t)HPFC_JPROTO_VERSION;
    b[5] = (uint8_t)type;
    b[6] = n;
    b[7] = flags;
}

int hpfc_jproto_encode_state(const hpfc_jproto_state *s, uint8_t *buf, size_t cap, size_t *len)
{
    size_t L, off;
    int i, n;
    if (!s || !buf || !len) return HPFC_JPROTO_E_ARG;
    n = s->n;
    if (n < 1 || n > HPFC_JPROTO_MAX_N || (s->flags & ~HPFC_JPROTO_SF_DEFINED) != 0)
        return HPFC_JPROTO_E_ARG;
    L = HPFC_JPROTO_STATE_LEN(n);
    if (cap < L) return HPFC_JPROTO_E_ARG;
    if (!all_finite(s->q, n) || !all_finite(s->qd, n)) return HPFC_JPROTO_E_NONFINITE;
    put_header(buf, HPFC_JPROTO_TYPE_STATE, s->n, s->flags);
    put_u32(buf + 8, s->cycle);
    put_u32(buf + 12, s->missed);
    put_u64(buf + 16, s->t_ns);
    off = 24;
    for (i = 0; i < n; ++i, off += 8) put_u64(buf + off, dbits(s->q[i]));
    for (i = 0; i < n; ++i, off += 8) put_u64(buf + off, dbits(s->qd[i]));
    put_u32(buf + off, s->enabled_mask);
    put_u32(buf + off + 4, s->fault_mask);
    put_u32(buf + off + 8, 0u);
    put_u32(buf + off + 12, hpfc_jproto_crc32(buf, L - 4));
    *len = L;
    return HPFC_JPROTO_OK;
}

int hpfc_jproto_encode_cmd(const hpfc_jproto_cmd *c, uint8_t *buf, size_t cap, size_t *len)
{
    size_t L, off;
    int i, n;
    if (!c || !buf || !len) return HPFC_JPROTO_E_ARG;
    n = c->n;
    if (n < 1 || n > HPFC_JPROTO_MAX_N || (c->flags & ~HPFC_JPROTO_CF_DEFINED) != 0)
        return HPFC_JPROTO_E_ARG;
    L = HPFC_JPROTO_CMD_LEN(n);
    if (cap < L) return HPFC_JPROTO_E_ARG;
    if (!all_finite(c->v, n)) return HPFC_JPROTO_E_NONFINITE;
    put_header(buf, HPFC_JPROTO_TYPE_CMD, c->n, c->flags);
    put_u32(buf + 8, c->echo_cycle);
    put_u32(buf + 12, c->seq);
    off = 16;
    for (i = 0; i < n; ++i, off += 8) put_u64(buf + off, dbits(c->v[i]));
    put_u32(buf + off, hpfc_jproto_crc32(buf, L - 4));
    *len = L;
    return HPFC_JPROTO_OK;
}

/* The checks both messages share, in the documented order; *n_out gets n. The length
 * is checked against n before the CRC so that the CRC is read from where n says. */
static int check_frame(const uint8_t *buf, size_t len, unsigned type, int expect_n,
                       int *n_out)
{
    int n;
    size_t L;
    if (!buf && len > 0) return HPFC_JPROTO_E_ARG;
    if (len < 8) return HPFC_JPROTO_E_SHORT;
    if (get_u32(buf) != HPFC_JPROTO_MAGIC) return HPFC_JPROTO_E_MAGIC;
    if (buf[4] != HPFC_JPROTO_VERSION) return HPFC_JPROTO_E_VERSION;
    if (buf[5] != type) return HPFC_JPROTO_E_TYPE;
    n = buf[6];
    if (n < 1 || n > HPFC_JPROTO_MAX_N) return HPFC_JPROTO_E_N_RANGE;
    L = (type == HPFC_JPROTO_TYPE_STATE) ? HPFC_JPROTO_STATE_LEN(n) : HPFC_JPROTO_CMD_LEN(n);
    if (len != L) return HPFC_JPROTO_E_LENGTH;
    if (expect_n != 0 && n != expect_n) return HPFC_JPROTO_E_N_MISMATCH;
    if (get_u32(buf + L - 4) != hpfc_jproto_crc32(buf, L - 4)) return HPFC_JPROTO_E_CRC;
    *n_out = n;
    return HPFC_JPROTO_OK;
}

static int get_doubles(const uint8_t *p, int n, double *v)
{
    int i;
    for (i = 0; i < n; ++i) {
        uint64_t u = get_u64(p + 8 * (size_t)i);
        if (!bits_finite(u)) return HPFC_JPROTO_E_NONFINITE;
        v[i] = bitsd(u);
    }
    return HPFC_JPROTO_OK;
}

int hpfc_jproto_decode_state(const uint8_t *buf, size_t len, int expect_n,
                             hpfc_jproto_state *out)
{
    hpfc_jproto_state s;
    int n = 0, rc;
    size_t off;
    if (!out || expect_n < 0 || expect_n > HPFC_JPROTO_MAX_N) return HPFC_JPROTO_E_ARG;
    rc = check_frame(buf, len, HPFC_JPROTO_TYPE_STATE, expect_n, &n);
    if (rc != HPFC_JPROTO_OK) return rc;
    if ((buf[7] & ~HPFC_JPROTO_SF_DEFINED) != 0) return HPFC_JPROTO_E_FLAGS;
    off = 24 + 16 * (size_t)n;
    if (get_u32(buf + off + 8) != 0u) return HPFC_JPROTO_E_RESERVED;
    memset(&s, 0, sizeof s);       /* unused joints read as 0, never stale bytes */
    s.n = (uint8_t)n;
    s.flags = buf[7];
    s.cycle = get_u32(buf + 8);
    s.missed = get_u32(buf + 12);
    s.t_ns = get_u64(buf + 16);
    if (get_doubles(buf + 24, n, s.q) != HPFC_JPROTO_OK ||
        get_doubles(buf + 24 + 8 * (size_t)n, n, s.qd) != HPFC_JPROTO_OK)
        return HPFC_JPROTO_E_NONFINITE;
    s.enabled_mask = get_u32(buf + off);
    s.fault_mask = get_u32(buf + off + 4);
    *out = s;
    return HPFC_JPROTO_OK;
}

int hpfc_jproto_decode_cmd(const uint8_t *buf, size_t len, int expect_n, hpfc_jproto_cmd *out)
{
    hpfc_jproto_cmd c;
    int n = 0, rc;
    if (!out || expect_n < 0 || expect_n > HPFC_JPROTO_MAX_N) return HPFC_JPROTO_E_ARG;
    rc = check_frame(buf, len, HPFC_JPROTO_TYPE_CMD, expect_n, &n);
    if (rc != HPFC_JPROTO_OK) return rc;
    if ((buf[7] & ~HPFC_JPROTO_CF_DEFINED) != 0) return HPFC_JPROTO_E_FLAGS;
    memset(&c, 0, sizeof c);       /* unused joints read as 0 */
    c.n = (uint8_t)n;
    c.flags = buf[7];
    c.echo_cycle = get_u32(buf + 8);
    c.seq = get_u32(buf + 12);
    if (get_doubles(buf + 16, n, c.v) != HPFC_JPROTO_OK) return HPFC_JPROTO_E_NONFINITE;
    *out = c;
    return HPFC_JPROTO_OK;
}

/* ---- controller side ---- */

void hpfc_jproto_tracker_init(hpfc_jproto_tracker *t)
{
    if (!t) return;
    t->have = 0;
    t->last = 0;
    t->run_last = 0;
    t->run = 0;
}

hpfc_jproto_trk hpfc_jproto_tracker_update(hpfc_jproto_tracker *t, uint32_t cycle,
                                           uint32_t *lost)
{
    int32_t d;
    if (lost) *lost = 0;
    if (!t->have) {
        t->have = 1;
        t->last = cycle;
        t->run = 0;
        return HPFC_JPROTO_TRK_FIRST;
    }
    d = hpfc_jproto_seq_diff(cycle, t->last);
    if (d >= 1) {
        if (lost) *lost = (uint32_t)(d - 1);
        t->last = cycle;
        t->run = 0;
        return d == 1 ? HPFC_JPROTO_TRK_NEXT : HPFC_JPROTO_TRK_GAP;
    }
    /* Dropped. A robot whose counter restarted (a new process) sends cycles that look
     * old forever; a run of successive ones, which reordering or duplication does not
     * produce, means a new count to follow. */
    if (t->run > 0 && cycle == t->run_last + 1u) ++t->run;
    else t->run = 1;
    t->run_last = cycle;
    if (t->run >= HPFC_JPROTO_RESYNC_RUN) {
        t->last = cycle;
        t->run = 0;
        return HPFC_JPROTO_TRK_RESYNC;
    }
    return d == 0 ? HPFC_JPROTO_TRK_DUP : HPFC_JPROTO_TRK_OLD;
}

int hpfc_jproto_trk_used(hpfc_jproto_trk r)
{
    return r == HPFC_JPROTO_TRK_FIRST || r == HPFC_JPROTO_TRK_NEXT ||
           r == HPFC_JPROTO_TRK_GAP || r == HPFC_JPROTO_TRK_RESYNC;
}

/* ---- robot side ---- */

int hpfc_jproto_robot_init(hpfc_jproto_robot *r, int n, uint32_t max_age, uint32_t max_missed,
                      uint32_t first_cycle)
{
    if (!r || n < 1 || n > HPFC_JPROTO_MAX_N) return HPFC_JPROTO_E_ARG;
    if (max_age == 0) max_age = HPFC_JPROTO_DEFAULT_MAX_AGE;
    if (max_missed == 0) max_missed = HPFC_JPROTO_DEFAULT_MAX_MISSED;
    if (max_age > 0x7FFFFFFFu) return HPFC_JPROTO_E_ARG;   /* signed differences must hold it */
    memset(r, 0, sizeof *r);
    r->n = (uint8_t)n;
    r->max_age = max_age;
    r->max_missed = max_missed;
    r->first_cycle = first_cycle;
    r->cycle = first_cycle;
    r->reason = HPFC_JPROTO_STOP_NONE;
    return HPFC_JPROTO_OK;
}

uint32_t hpfc_jproto_robot_begin_cycle(hpfc_jproto_robot *r)
{
    if (!r->sent) {                 /* no cycle before the first: nothing to count */
        r->sent = 1;
        r->cycle = r->first_cycle;
        r->accepted_now = 0;
        return r->cycle;
    }
    if (r->armed && !r->accepted_now) {
        if (r->missed < 0xFFFFFFFFu) ++r->missed;
        if (r->missed >= r->max_missed) hpfc_jproto_robot_stop(r, HPFC_JPROTO_STOP_MISSED);
    }
    r->accepted_now = 0;
    r->cycle += 1u;
    return r->cycle;
}

int hpfc_jproto_robot_check(const hpfc_jproto_robot *r, const hpfc_jproto_cmd *c)
{
    int32_t d;
    if (!r || !c) return HPFC_JPROTO_E_ARG;
    if (c->n != r->n) return HPFC_JPROTO_E_N_MISMATCH;
    if (!r->sent) return HPFC_JPROTO_R_FUTURE;
    d = hpfc_jproto_seq_diff(r->cycle, c->echo_cycle);
    if (d < 0) return HPFC_JPROTO_R_FUTURE;
    if ((uint32_t)d >= r->max_age) return HPFC_JPROTO_R_STALE;
    if (r->have_last) {
        int32_t e = hpfc_jproto_seq_diff(c->echo_cycle, r->last_echo);
        if (e < 0) return HPFC_JPROTO_R_REORDERED;
        if (e == 0 && hpfc_jproto_seq_diff(c->seq, r->last_seq) <= 0)
            return HPFC_JPROTO_R_DUPLICATE;
    }
    return HPFC_JPROTO_OK;
}

int hpfc_jproto_robot_accept(hpfc_jproto_robot *r, const hpfc_jproto_cmd *c)
{
    int rc = hpfc_jproto_robot_check(r, c);
    if (rc == HPFC_JPROTO_E_ARG || rc == HPFC_JPROTO_E_N_MISMATCH) return rc;
    if (c->flags & HPFC_JPROTO_CF_STOP) hpfc_jproto_robot_stop(r, HPFC_JPROTO_STOP_REQUEST);
    if (rc != HPFC_JPROTO_OK) return rc;
    r->missed = 0;
    r->armed = 1;
    r->accepted_now = 1;
    r->have_last = 1;
    r->last_echo = c->echo_cycle;
    r->last_seq = c->seq;
    /* As KUKA RSI and Franka do on a limit violation: refuse and stop, never clamp a
     * command whose sender has lost track of the arm. */
    if (hpfc_jproto_robot_within(r, c, NULL) != HPFC_JPROTO_OK) {
        hpfc_jproto_robot_stop(r, HPFC_JPROTO_STOP_LIMIT);
        return HPFC_JPROTO_R_LIMIT;
    }
    return HPFC_JPROTO_OK;
}

static double absd(double x)
{
    return x < 0.0 ? -x : x;
}

/* Written as !(x <= bound): a NaN is beyond every limit. */
int hpfc_jproto_robot_within(const hpfc_jproto_robot *r, const hpfc_jproto_cmd *c, int *joint)
{
    const hpfc_jproto_limits *L = &r->lim;
    const double slack = 1.0 + HPFC_JPROTO_LIMIT_TOL;
    int i, pos = (c->flags & HPFC_JPROTO_CF_POSITION) != 0;
    if (joint) *joint = -1;
    if (!r->limited) return HPFC_JPROTO_OK;
    for (i = 0; i < c->n && i < HPFC_JPROTO_MAX_N; ++i) {
        double v = c->v[i];
        int bad;
        if (!pos) {
            bad = L->v_max[i] > 0.0 && !(absd(v) <= L->v_max[i] * slack);
        } else {
            bad = L->q_min[i] < L->q_max[i] && !(v >= L->q_min[i] - HPFC_JPROTO_LIMIT_TOL &&
                                                 v <= L->q_max[i] + HPFC_JPROTO_LIMIT_TOL);
            if (!bad && L->v_max[i] > 0.0 && L->cycle_s > 0.0)
                bad = !r->have_q || !(absd(v - r->q[i]) <= L->v_max[i] * L->cycle_s *
                                                              (double)r->max_age * slack);
        }
        if (bad) {
            if (joint) *joint = i;
            return HPFC_JPROTO_R_LIMIT;
        }
    }
    return HPFC_JPROTO_OK;
}

int hpfc_jproto_robot_set_limits(hpfc_jproto_robot *r, const hpfc_jproto_limits *lim)
{
    int i;
    if (!r) return HPFC_JPROTO_E_ARG;
    if (!lim) {
        r->limited = 0;
        memset(&r->lim, 0, sizeof r->lim);
        return HPFC_JPROTO_OK;
    }
    if (!all_finite(&lim->cycle_s, 1) || lim->cycle_s < 0.0 ||
        !all_finite(lim->v_max, HPFC_JPROTO_MAX_N) || !all_finite(lim->q_min, HPFC_JPROTO_MAX_N) ||
        !all_finite(lim->q_max, HPFC_JPROTO_MAX_N))
        return HPFC_JPROTO_E_ARG;
    for (i = 0; i < HPFC_JPROTO_MAX_N; ++i)
        if (lim->v_max[i] < 0.0 || lim->q_min[i] > lim->q_max[i]) return HPFC_JPROTO_E_ARG;
    r->lim = *lim;
    r->limited = 1;
    return HPFC_JPROTO_OK;
}

void hpfc_jproto_robot_note_q(hpfc_jproto_robot *r, const double *q)
{
    int i;
    if (!r || !q) return;
    for (i = 0; i < r->n; ++i) r->q[i] = q[i];
    r->have_q = 1;
}

void hpfc_jproto_robot_set_peer(hpfc_jproto_robot *r, const hpfc_jproto_endpoint *peer)
{
    if (!r) return;
    memset(&r->peer, 0, sizeof r->peer);
    r->pinned = r->pin_fixed = peer != NULL;
    if (peer) {
        r->peer.addr = peer->addr;
        r->peer.port = peer->port;
    }
}

int hpfc_jproto_robot_source(const hpfc_jproto_robot *r, const hpfc_jproto_endpoint *src)
{
    if (!r || !src) return HPFC_JPROTO_E_ARG;
    if (!r->pinned) return HPFC_JPROTO_OK;
    return src->addr == r->peer.addr && src->port == r->peer.port ? HPFC_JPROTO_OK
                                                                  : HPFC_JPROTO_R_FOREIGN;
}

int hpfc_jproto_robot_rx(hpfc_jproto_robot *r, const hpfc_jproto_endpoint *src,
                         const uint8_t *buf, size_t len, hpfc_jproto_cmd *out)
{
    hpfc_jproto_cmd c;
    int rc = hpfc_jproto_robot_source(r, src);
    if (rc != HPFC_JPROTO_OK) return rc;
    rc = hpfc_jproto_decode_cmd(buf, len, r->n, &c);
    if (rc != HPFC_JPROTO_OK) return rc;
    if (out) *out = c;
    /* The first well-formed command, fresh or not (the handshake is neither), names
     * the controller of the session; nothing from the network changes it after. */
    if (!r->pinned) {
        r->pinned = 1;
        r->peer.addr = src->addr;
        r->peer.port = src->port;
    }
    return hpfc_jproto_robot_accept(r, &c);
}

void hpfc_jproto_robot_end_session(hpfc_jproto_robot *r)
{
    hpfc_jproto_robot_restart(r);
    if (!r->pin_fixed) {
        r->pinned = 0;
        memset(&r->peer, 0, sizeof r->peer);
    }
}

int hpfc_jproto_robot_following(const hpfc_jproto_robot *r)
{
    return r->armed && !r->stopped;
}

void hpfc_jproto_robot_stop(hpfc_jproto_robot *r, hpfc_jproto_stop_reason reason)
{
    if (r->stopped) return;
    r->stopped = 1;
    r->reason = reason == HPFC_JPROTO_STOP_NONE ? HPFC_JPROTO_STOP_FAULT : reason;
}

void hpfc_jproto_robot_restart(hpfc_jproto_robot *r)
{
    /* last_echo/last_seq are kept: a command delayed from before the stop stays old. */
    r->stopped = 0;
    r->reason = HPFC_JPROTO_STOP_NONE;
    r->missed = 0;
    r->armed = 0;
    r->accepted_now = 0;
}
