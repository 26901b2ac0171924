/* Fuzz harness: HPJ v1, the joint UDP protocol (port/jproto.c,
 * docs/joint-udp-protocol.md). Input: [ctl] [rest...].
 * ctl bits 4..5 choose what the rest is:
 *   0, 3  one datagram, decoded as a state and as a command with expect_n = ctl bits 0..2
 *         (bit 3: the harness first writes the right CRC where n says it is, so that the
 *         checks after the CRC are reached too). Checked: the exact result code of the
 *         documented check order (an oracle written from the document), the output
 *         untouched on a rejection, finite values and zeroed unused joints on acceptance,
 *         and encode(decode(x)) == x byte for byte.
 *   1     a robot-side session: begin_cycle, commands (built from the input, or raw
 *         datagrams), stop, restart, check; every result and the miss counter against a
 *         model of the document's rules. ctl bit 7: the server's whole intake, after a
 *         set-up byte (bit 0 a configured controller, bit 1 the arm's limits from the
 *         input, bit 2 limits that must be refused): every datagram goes through
 *         hpfc_jproto_robot_rx from one of three sources, against the model of the pin
 *         (a foreign datagram changes nothing at all) and of the limits; op 1 notes
 *         the state's positions, op 6 with bits 6 and 7 ends the session.
 *   2     the controller's cycle tracker on a stream of cycles, against the rules. */
#include "fuzz.h"

#include <math.h>

#include "jproto.h"

#define SENTINEL 0x5Au

static uint32_t le32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) |
           ((uint32_t)p[3] << 24);
}

static uint64_t le64(const uint8_t *p)
{
    return (uint64_t)le32(p) | ((uint64_t)le32(p + 4) << 32);
}

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static int bits_nonfinite(uint64_t u)
{
    return ((u >> 52) & 0x7FFu) == 0x7FFu;
}

/* Independent CRC-32 (IEEE, reflected), byte-table free. */
static uint32_t ref_crc(const uint8_t *b, size_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    size_t i;
    for (i = 0; i < n; ++i) {
        int k;
        c ^= b[i];
        for (k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
    }
    return ~c;
}

static size_t msg_len(unsigned type, unsigned n)
{
    return type == 1u ? 40u + 16u * n : 20u + 8u * n;
}

/* The result the document's check order gives for this datagram. */
static int oracle(const uint8_t *b, size_t len, unsigned type, int expect_n)
{
    unsigned n;
    size_t L, i, nd, off;
    if (len < 8) return HPFC_JPROTO_E_SHORT;
    if (le32(b) != 0x314A5048u) return HPFC_JPROTO_E_MAGIC;
    if (b[4] != 1u) return HPFC_JPROTO_E_VERSION;
    if (b[5] != type) return HPFC_JPROTO_E_TYPE;
    n = b[6];
    if (n < 1u || n > 7u) return HPFC_JPROTO_E_N_RANGE;
    L = msg_len(type, n);
    if (len != L) return HPFC_JPROTO_E_LENGTH;
    if (expect_n != 0 && (int)n != expect_n) return HPFC_JPROTO_E_N_MISMATCH;
    if (le32(b + L - 4) != ref_crc(b, L - 4)) return HPFC_JPROTO_E_CRC;
    if ((b[7] & (type == 1u ? ~0x01u : ~0x03u)) != 0u) return HPFC_JPROTO_E_FLAGS;
    if (type == 1u && le32(b + 24 + 16 * n + 8) != 0u) return HPFC_JPROTO_E_RESERVED;
    nd = type == 1u ? 2u * n : n;
    off = type == 1u ? 24u : 16u;
    for (i = 0; i < nd; ++i)
        if (bits_nonfinite(le64(b + off + 8 * i))) return HPFC_JPROTO_E_NONFINITE;
    return HPFC_JPROTO_OK;
}

static int is_filled(const void *p, size_t n)
{
    const uint8_t *b = (const uint8_t *)p;
    size_t i;
    for (i = 0; i < n; ++i)
        if (b[i] != SENTINEL) return 0;
    return 1;
}

static void check_state(const uint8_t *b, size_t len, int expect_n)
{
    hpfc_jproto_state s;
    uint8_t again[HPFC_JPROTO_STATE_MAX_LEN];
    size_t alen = 0;
    int rc, i;
    memset(&s, (int)SENTINEL, sizeof s);
    rc = hpfc_jproto_decode_state(b, len, expect_n, &s);
    FUZZ_CHECK(rc == oracle(b, len, 1u, expect_n));
    FUZZ_CHECK(hpfc_jproto_rc_str(rc)[0] != '?');
    if (rc != HPFC_JPROTO_OK) {
        FUZZ_CHECK(is_filled(&s, sizeof s)); /* never half-used */
        return;
    }
    FUZZ_CHECK(s.n >= 1 && s.n <= 7 && (expect_n == 0 || s.n == expect_n));
    FUZZ_CHECK(len == HPFC_JPROTO_STATE_LEN(s.n));
    FUZZ_CHECK((s.flags & ~HPFC_JPROTO_SF_DEFINED) == 0u);
    for (i = 0; i < HPFC_JPROTO_MAX_N; ++i) {
        if (i < s.n) {
            FUZZ_CHECK(isfinite(s.q[i]) && isfinite(s.qd[i]));
        } else {
            FUZZ_CHECK(fuzz_dbits(s.q[i]) == 0u && fuzz_dbits(s.qd[i]) == 0u);
        }
    }
    FUZZ_CHECK(hpfc_jproto_encode_state(&s, again, sizeof again, &alen) == HPFC_JPROTO_OK);
    FUZZ_CHECK(alen == len && memcmp(again, b, len) == 0);
    /* A buffer one byte short is refused, not overrun. */
    FUZZ_CHECK(hpfc_jproto_encode_state(&s, again, len - 1, &alen) == HPFC_JPROTO_E_ARG);
}

static void check_cmd(const uint8_t *b, size_t len, int expect_n)
{
    hpfc_jproto_cmd c;
    uint8_t again[HPFC_JPROTO_CMD_MAX_LEN];
    size_t alen = 0;
    int rc, i;
    memset(&c, (int)SENTINEL, sizeof c);
    rc = hpfc_jproto_decode_cmd(b, len, expect_n, &c);
    FUZZ_CHECK(rc == oracle(b, len, 2u, expect_n));
    FUZZ_CHECK(hpfc_jproto_rc_str(rc)[0] != '?');
    if (rc != HPFC_JPROTO_OK) {
        FUZZ_CHECK(is_filled(&c, sizeof c));
        return;
    }
    FUZZ_CHECK(c.n >= 1 && c.n <= 7 && (expect_n == 0 || c.n == expect_n));
    FUZZ_CHECK(len == HPFC_JPROTO_CMD_LEN(c.n));
    FUZZ_CHECK((c.flags & ~HPFC_JPROTO_CF_DEFINED) == 0u);
    for (i = 0; i < HPFC_JPROTO_MAX_N; ++i) {
        if (i < c.n) FUZZ_CHECK(isfinite(c.v[i]));
        else FUZZ_CHECK(fuzz_dbits(c.v[i]) == 0u);
    }
    FUZZ_CHECK(hpfc_jproto_encode_cmd(&c, again, sizeof again, &alen) == HPFC_JPROTO_OK);
    FUZZ_CHECK(alen == len && memcmp(again, b, len) == 0);
    /* An undefined flag or n out of range is refused by the encoder too. */
    c.flags = (uint8_t)(c.flags | 0x80u);
    FUZZ_CHECK(hpfc_jproto_encode_cmd(&c, again, sizeof again, &alen) == HPFC_JPROTO_E_ARG);
    c.flags = 0;
    c.n = 8;
    FUZZ_CHECK(hpfc_jproto_encode_cmd(&c, again, sizeof again, &alen) == HPFC_JPROTO_E_ARG);
}

/* Writes the right CRC where the header's type and n put it, if the length fits. */
static void fix_crc(uint8_t *b, size_t len)
{
    size_t L;
    if (len < 8 || (b[5] != 1u && b[5] != 2u) || b[6] < 1u || b[6] > 7u) return;
    L = msg_len(b[5], b[6]);
    if (len != L) return;
    put32(b + L - 4, ref_crc(b, L - 4));
}

static void run_datagram(uint8_t ctl, const uint8_t *data, size_t size)
{
    uint8_t *b = (uint8_t *)malloc(size ? size : 1);
    int expect_n = ctl & 7u;
    hpfc_jproto_state s;
    FUZZ_CHECK(b != NULL);
    if (size) memcpy(b, data, size);
    if (ctl & 8u) fix_crc(b, size);
    check_state(b, size, expect_n);
    check_cmd(b, size, expect_n);
    FUZZ_CHECK(hpfc_jproto_crc32(b, size) == ref_crc(b, size));
    memset(&s, (int)SENTINEL, sizeof s);
    FUZZ_CHECK(hpfc_jproto_decode_state(b, size, 8, &s) == HPFC_JPROTO_E_ARG);
    FUZZ_CHECK(hpfc_jproto_decode_state(b, size, -1, &s) == HPFC_JPROTO_E_ARG);
    FUZZ_CHECK(is_filled(&s, sizeof s));
    free(b);
}

/* ---- robot side ---- */

static int32_t sdiff(uint32_t a, uint32_t b)
{
    int64_t d = (int64_t)(a - b);
    if (d > 2147483647) d -= 4294967296LL;
    return (int32_t)d;
}

/* The document's robot rules, kept beside the library's state. */
typedef struct {
    int n;
    uint32_t max_age, max_missed;
    int sent;
    uint32_t cycle, first;
    int armed, accepted_now, stopped, reason;
    uint32_t missed;
    int have_last;
    uint32_t last_echo, last_seq;
    int pinned, pin_fixed, peer;      /* peer: index into SOURCES */
    int limited, have_q;
    double v_max[7], q_min[7], q_max[7], cycle_s, q[7];
} robot_model;

/* Where datagrams come from: the controller-to-be, the same address from another port,
 * another address from the same port. */
static const hpfc_jproto_endpoint SOURCES[3] = {
    {0x0100007Fu, 4000u}, {0x0100007Fu, 4001u}, {0x0200007Fu, 4000u}};

static double absd(double x)
{
    return x < 0.0 ? -x : x;
}

/* The document's limits, as written there. */
static int model_within(const robot_model *m, const hpfc_jproto_cmd *c)
{
    int i;
    if (!m->limited) return 1;
    for (i = 0; i < c->n; ++i) {
        double v = c->v[i];
        if (c->flags & HPFC_JPROTO_CF_POSITION) {
            if (m->q_min[i] < m->q_max[i] && (v < m->q_min[i] - 1e-6 || v > m->q_max[i] + 1e-6))
                return 0;
            if (m->v_max[i] > 0.0 && m->cycle_s > 0.0 &&
                (!m->have_q ||
                 absd(v - m->q[i]) > m->v_max[i] * m->cycle_s * (double)m->max_age * (1.0 + 1e-6)))
                return 0;
        } else if (m->v_max[i] > 0.0 && absd(v) > m->v_max[i] * (1.0 + 1e-6)) {
            return 0;
        }
    }
    return 1;
}

static int model_check(const robot_model *m, const hpfc_jproto_cmd *c)
{
    int32_t d;
    if (c->n != m->n) return HPFC_JPROTO_E_N_MISMATCH;
    if (!m->sent) return HPFC_JPROTO_R_FUTURE;
    d = sdiff(m->cycle, c->echo_cycle);
    if (d < 0) return HPFC_JPROTO_R_FUTURE;
    if ((uint32_t)d >= m->max_age) return HPFC_JPROTO_R_STALE;
    if (m->have_last) {
        int32_t e = sdiff(c->echo_cycle, m->last_echo);
        if (e < 0) return HPFC_JPROTO_R_REORDERED;
        if (e == 0 && sdiff(c->seq, m->last_seq) <= 0) return HPFC_JPROTO_R_DUPLICATE;
    }
    return HPFC_JPROTO_OK;
}

static void model_stop(robot_model *m, int reason)
{
    if (m->stopped) return;
    m->stopped = 1;
    m->reason = reason == HPFC_JPROTO_STOP_NONE ? HPFC_JPROTO_STOP_FAULT : reason;
}

static void model_same(const robot_model *m, const hpfc_jproto_robot *r)
{
    FUZZ_CHECK(r->sent == m->sent);
    FUZZ_CHECK(!m->sent || r->cycle == m->cycle);
    FUZZ_CHECK(r->armed == m->armed && r->stopped == m->stopped);
    FUZZ_CHECK((int)r->reason == m->reason && r->missed == m->missed);
    FUZZ_CHECK(r->have_last == m->have_last);
    FUZZ_CHECK(!m->have_last || (r->last_echo == m->last_echo && r->last_seq == m->last_seq));
    FUZZ_CHECK(hpfc_jproto_robot_following(r) == (m->armed && !m->stopped));
    FUZZ_CHECK(!m->stopped || m->reason != HPFC_JPROTO_STOP_NONE);
    FUZZ_CHECK(r->pinned == m->pinned && r->pin_fixed == m->pin_fixed);
    FUZZ_CHECK(!m->pinned || (r->peer.addr == SOURCES[m->peer].addr &&
                              r->peer.port == SOURCES[m->peer].port));
    FUZZ_CHECK(r->limited == m->limited && r->have_q == m->have_q);
}

static void model_accept(robot_model *m, const hpfc_jproto_cmd *c, int rc)
{
    int want = model_check(m, c);
    if (want == HPFC_JPROTO_OK && !model_within(m, c)) want = HPFC_JPROTO_R_LIMIT;
    FUZZ_CHECK(rc == want);
    if (want == HPFC_JPROTO_E_N_MISMATCH) return;
    if (c->flags & HPFC_JPROTO_CF_STOP) model_stop(m, HPFC_JPROTO_STOP_REQUEST);
    if (want != HPFC_JPROTO_OK && want != HPFC_JPROTO_R_LIMIT) return;
    m->missed = 0;
    m->armed = 1;
    m->accepted_now = 1;
    m->have_last = 1;
    m->last_echo = c->echo_cycle;
    m->last_seq = c->seq;
    if (want == HPFC_JPROTO_R_LIMIT) model_stop(m, HPFC_JPROTO_STOP_LIMIT);
}

/* One datagram from SOURCES[src] through the server's intake, against the model: from
 * another source than the pinned one nothing changes, not one byte of the state; what
 * does not decode changes nothing either; the first well-formed command pins. */
static void model_rx(robot_model *m, hpfc_jproto_robot *r, int src, const uint8_t *buf,
                     size_t len)
{
    hpfc_jproto_robot before;
    hpfc_jproto_cmd d;
    int rc, want;
    memcpy(&before, r, sizeof before);
    rc = hpfc_jproto_robot_rx(r, &SOURCES[src], buf, len, &d);
    if (m->pinned && src != m->peer) {
        FUZZ_CHECK(rc == HPFC_JPROTO_R_FOREIGN);
        FUZZ_CHECK(memcmp(&before, r, sizeof before) == 0);
        return;
    }
    want = oracle(buf, len, 2u, m->n);
    if (want != HPFC_JPROTO_OK) {
        FUZZ_CHECK(rc == want);
        FUZZ_CHECK(memcmp(&before, r, sizeof before) == 0);
        return;
    }
    if (!m->pinned) {
        m->pinned = 1;
        m->peer = src;
    }
    model_accept(m, &d, rc);
}

/* The set-up byte of a session run: a configured controller, the arm's limits. */
static void session_setup(fuzz_in *in, hpfc_jproto_robot *r, robot_model *m)
{
    uint8_t cfg = fuzz_u8(in);
    if (cfg & 1u) {
        hpfc_jproto_robot_set_peer(r, &SOURCES[0]);
        m->pinned = m->pin_fixed = 1;
        m->peer = 0;
    }
    if (cfg & 2u) {
        hpfc_jproto_limits L;
        int i;
        memset(&L, 0, sizeof L);
        for (i = 0; i < 7; ++i) {
            L.v_max[i] = (double)fuzz_u8(in) / 16.0;
            L.q_min[i] = -(double)fuzz_u8(in) / 32.0;
            L.q_max[i] = (double)fuzz_u8(in) / 32.0;
        }
        L.cycle_s = (double)fuzz_u8(in) / 1000.0;
        if (cfg & 4u) {
            L.q_min[fuzz_u8(in) % 7u] = (double)NAN;
            FUZZ_CHECK(hpfc_jproto_robot_set_limits(r, &L) == HPFC_JPROTO_E_ARG);
            return;
        }
        FUZZ_CHECK(hpfc_jproto_robot_set_limits(r, &L) == HPFC_JPROTO_OK);
        m->limited = 1;
        memcpy(m->v_max, L.v_max, sizeof m->v_max);
        memcpy(m->q_min, L.q_min, sizeof m->q_min);
        memcpy(m->q_max, L.q_max, sizeof m->q_max);
        m->cycle_s = L.cycle_s;
    }
}

static void run_robot(fuzz_in *in, int session)
{
    hpfc_jproto_robot r;
    robot_model m;
    int n = 1 + fuzz_u8(in) % 7;
    uint32_t age = fuzz_u8(in), missed = fuzz_u8(in), first = fuzz_u32(in), seq = 0;
    int k, rc;
    if (age == 255u) age = 0x80000000u; /* out of range: refused */
    rc = hpfc_jproto_robot_init(&r, n, age, missed, first);
    if (age > 0x7FFFFFFFu) {
        FUZZ_CHECK(rc == HPFC_JPROTO_E_ARG);
        return;
    }
    FUZZ_CHECK(rc == HPFC_JPROTO_OK);
    FUZZ_CHECK(hpfc_jproto_robot_init(&r, 0, 0, 0, 0) == HPFC_JPROTO_E_ARG);
    FUZZ_CHECK(hpfc_jproto_robot_init(&r, n, age, missed, first) == HPFC_JPROTO_OK);
    memset(&m, 0, sizeof m);
    m.n = n;
    m.max_age = age ? age : HPFC_JPROTO_DEFAULT_MAX_AGE;
    m.max_missed = missed ? missed : HPFC_JPROTO_DEFAULT_MAX_MISSED;
    m.first = first;
    m.cycle = first;
    FUZZ_CHECK(r.max_age == m.max_age && r.max_missed == m.max_missed);
    if (session) session_setup(in, &r, &m);
    model_same(&m, &r);
    for (k = 0; k < 512 && in->left > 0; ++k) {
        uint8_t op = fuzz_u8(in);
        if (session && op % 8u == 1u) { /* the positions of the state just sent */
            double q[7];
            int i;
            for (i = 0; i < 7; ++i) q[i] = (double)(int8_t)fuzz_u8(in) / 32.0;
            hpfc_jproto_robot_note_q(&r, q);
            for (i = 0; i < n; ++i) m.q[i] = q[i];
            m.have_q = 1;
            model_same(&m, &r);
            continue;
        }
        switch (op % 8u) {
        case 0: case 1: { /* a cycle ends, the next begins */
            uint32_t c = hpfc_jproto_robot_begin_cycle(&r);
            if (!m.sent) {
                m.sent = 1;
                m.cycle = m.first;
            } else {
                if (m.armed && !m.accepted_now) {
                    if (m.missed < 0xFFFFFFFFu) ++m.missed;
                    if (m.missed >= m.max_missed) model_stop(&m, HPFC_JPROTO_STOP_MISSED);
                }
                m.cycle += 1u;
            }
            m.accepted_now = 0;
            FUZZ_CHECK(c == m.cycle);
            break;
        }
        case 2: case 3: case 4: { /* a well-formed command, through encode and decode */
            hpfc_jproto_cmd c, d;
            uint8_t buf[HPFC_JPROTO_CMD_MAX_LEN];
            size_t len = 0;
            int i;
            memset(&c, 0, sizeof c);
            c.n = (uint8_t)((op & 0x80u) ? 1 + fuzz_u8(in) % 7 : n);
            c.flags = (uint8_t)(fuzz_u8(in) & HPFC_JPROTO_CF_DEFINED);
            c.echo_cycle = m.cycle - (uint32_t)(fuzz_u8(in) % 8u) + ((op & 0x40u) ? 1u : 0u);
            seq += (uint32_t)fuzz_u8(in) % 4u - 1u;  /* -1, 0, +1, +2 */
            c.seq = (op & 0x20u) ? fuzz_u32(in) : seq;
            for (i = 0; i < c.n; ++i) {
                double v = fuzz_double(in);
                c.v[i] = isfinite(v) ? v : 0.0;
            }
            FUZZ_CHECK(hpfc_jproto_encode_cmd(&c, buf, sizeof buf, &len) == HPFC_JPROTO_OK);
            FUZZ_CHECK(hpfc_jproto_decode_cmd(buf, len, 0, &d) == HPFC_JPROTO_OK);
            FUZZ_CHECK(d.n == c.n && d.flags == c.flags && d.echo_cycle == c.echo_cycle &&
                       d.seq == c.seq);
            for (i = 0; i < HPFC_JPROTO_MAX_N; ++i) FUZZ_CHECK(fuzz_same_double(d.v[i], c.v[i]));
            rc = hpfc_jproto_robot_check(&r, &d);
            FUZZ_CHECK(rc == model_check(&m, &d));
            if (session) model_rx(&m, &r, fuzz_u8(in) % 3, buf, len);
            else model_accept(&m, &d, hpfc_jproto_robot_accept(&r, &d));
            break;
        }
        case 5: { /* a raw datagram, as the server takes it */
            uint8_t buf[HPFC_JPROTO_CMD_MAX_LEN];
            size_t len = fuzz_bytes(in, buf, (size_t)(fuzz_u8(in) % (sizeof buf + 1)));
            hpfc_jproto_cmd d;
            if (op & 0x80u) fix_crc(buf, len);
            if (session) {
                model_rx(&m, &r, fuzz_u8(in) % 3, buf, len);
                break;
            }
            rc = hpfc_jproto_decode_cmd(buf, len, n, &d);
            FUZZ_CHECK(rc == oracle(buf, len, 2u, n));
            if (rc == HPFC_JPROTO_OK) model_accept(&m, &d, hpfc_jproto_robot_accept(&r, &d));
            break;
        }
        case 6: { /* the robot side stops on its own, or restarts */
            if (op & 0x80u) {
                if (session && (op & 0x40u)) hpfc_jproto_robot_end_session(&r);
                else hpfc_jproto_robot_restart(&r);
                m.stopped = 0;
                m.reason = HPFC_JPROTO_STOP_NONE;
                m.missed = 0;
                m.armed = 0;
                m.accepted_now = 0;
                if (session && (op & 0x40u) && !m.pin_fixed) m.pinned = 0;
            } else {
                int reason = (op >> 4) & 3;
                hpfc_jproto_robot_stop(&r, (hpfc_jproto_stop_reason)reason);
                model_stop(&m, reason);
            }
            break;
        }
        default: { /* check has no side effect */
            hpfc_jproto_robot before;
            hpfc_jproto_cmd c;
            memcpy(&before, &r, sizeof before);
            memset(&c, 0, sizeof c);
            c.n = (uint8_t)n;
            c.flags = (uint8_t)(fuzz_u8(in) & HPFC_JPROTO_CF_DEFINED);
            c.echo_cycle = fuzz_u32(in);
            c.seq = fuzz_u32(in);
            FUZZ_CHECK(hpfc_jproto_robot_check(&r, &c) == model_check(&m, &c));
            FUZZ_CHECK(hpfc_jproto_robot_within(&r, &c, NULL) ==
                       (model_within(&m, &c) ? HPFC_JPROTO_OK : HPFC_JPROTO_R_LIMIT));
            if (session) {
                int src = fuzz_u8(in) % 3;
                FUZZ_CHECK(hpfc_jproto_robot_source(&r, &SOURCES[src]) ==
                           (m.pinned && src != m.peer ? HPFC_JPROTO_R_FOREIGN : HPFC_JPROTO_OK));
            }
            FUZZ_CHECK(memcmp(&before, &r, sizeof r) == 0);
            break;
        }
        }
        model_same(&m, &r);
    }
}

/* ---- controller side ---- */

static void run_tracker(fuzz_in *in)
{
    hpfc_jproto_tracker t;
    int have = 0, run = 0, k;
    uint32_t last = 0, run_last = 0, cyc = fuzz_u32(in);
    hpfc_jproto_tracker_init(&t);
    for (k = 0; k < 512 && in->left > 0; ++k) {
        uint8_t op = fuzz_u8(in);
        uint32_t lost = 99u, want_lost = 0u;
        hpfc_jproto_trk got, want;
        int32_t d;
        if (op & 0x80u) cyc = fuzz_u32(in);
        else cyc += (uint32_t)(op & 0x0Fu) - 4u; /* -4 .. +11 */
        got = hpfc_jproto_tracker_update(&t, cyc, &lost);
        d = sdiff(cyc, last);
        FUZZ_CHECK(hpfc_jproto_seq_diff(cyc, last) == d);
        if (!have) {
            have = 1;
            last = cyc;
            run = 0;
            want = HPFC_JPROTO_TRK_FIRST;
        } else if (d >= 1) {
            want_lost = (uint32_t)d - 1u;
            last = cyc;
            run = 0;
            want = d == 1 ? HPFC_JPROTO_TRK_NEXT : HPFC_JPROTO_TRK_GAP;
        } else {
            run = (run > 0 && cyc == run_last + 1u) ? run + 1 : 1;
            run_last = cyc;
            if (run >= HPFC_JPROTO_RESYNC_RUN) {
                last = cyc;
                run = 0;
                want = HPFC_JPROTO_TRK_RESYNC;
            } else {
                want = d == 0 ? HPFC_JPROTO_TRK_DUP : HPFC_JPROTO_TRK_OLD;
            }
        }
        FUZZ_CHECK(got == want && lost == want_lost);
        FUZZ_CHECK(hpfc_jproto_trk_used(got) ==
                   (want == HPFC_JPROTO_TRK_FIRST || want == HPFC_JPROTO_TRK_NEXT ||
                    want == HPFC_JPROTO_TRK_GAP || want == HPFC_JPROTO_TRK_RESYNC));
        FUZZ_CHECK(t.last == last && t.have == 1);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_in in;
    uint8_t ctl;
    if (size == 0) {
        run_datagram(0u, data, 0);
        return 0;
    }
    ctl = data[0];
    fuzz_in_init(&in, data + 1, size - 1);
    switch ((ctl >> 4) & 3u) {
    case 1: run_robot(&in, (ctl & 0x80u) != 0); break;
    case 2: run_tracker(&in); break;
    default: run_datagram(ctl, data + 1, size - 1); break;
    }
    return 0;
}
