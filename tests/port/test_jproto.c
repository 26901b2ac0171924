/* HPJ v1 joint protocol: byte-exact vectors (computed independently with Python's
 * struct and zlib.crc32), every rejection code, both sides' sequence rules, and a
 * client and a server over loopback UDP driven alternately in one process. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "jproto.h"
#include "jproto_client.h"
#include "jproto_server.h"
#include "rng.h"

/* ---- helpers ---- */

/* Recomputes the trailing CRC so that a test reaches the check it aims at. */
static void resign(uint8_t *b, size_t len)
{
    uint32_t c = hpfc_jproto_crc32(b, len - 4);
    b[len - 4] = (uint8_t)c;
    b[len - 3] = (uint8_t)(c >> 8);
    b[len - 2] = (uint8_t)(c >> 16);
    b[len - 1] = (uint8_t)(c >> 24);
}

static void put_bits(uint8_t *p, uint64_t u)
{
    int i;
    for (i = 0; i < 8; ++i) p[i] = (uint8_t)(u >> (8 * i));
}

static uint64_t bits(double d)
{
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    return u;
}

/* The state of the byte vector below. */
static hpfc_jproto_state vec_state(void)
{
    hpfc_jproto_state s;
    memset(&s, 0, sizeof s);
    s.n = 2;
    s.flags = HPFC_JPROTO_SF_STOPPED;
    s.cycle = 0x01020304u;
    s.missed = 3u;
    s.t_ns = 0x0123456789ABCDEFull;
    s.q[0] = 0.5;
    s.q[1] = -1.25;
    s.qd[0] = 0.125;
    s.qd[1] = 3.0;
    s.enabled_mask = 0x3u;
    s.fault_mask = 0x2u;
    return s;
}

/* struct.pack('<IBBBBIIQ2d2dIII', ...) + zlib.crc32 */
static const uint8_t STATE_N2[72] = {
    0x48, 0x50, 0x4a, 0x31, 0x01, 0x01, 0x02, 0x01, 0x04, 0x03, 0x02, 0x01,
    0x03, 0x00, 0x00, 0x00, 0xef, 0xcd, 0xab, 0x89, 0x67, 0x45, 0x23, 0x01,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xe0, 0x3f, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0xf4, 0xbf, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xc0, 0x3f,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x08, 0x40, 0x03, 0x00, 0x00, 0x00,
    0x02, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x10, 0xfe, 0xb1, 0x97,
};

static hpfc_jproto_cmd vec_cmd(void)
{
    hpfc_jproto_cmd c;
    memset(&c, 0, sizeof c);
    c.n = 2;
    c.flags = HPFC_JPROTO_CF_POSITION;
    c.echo_cycle = 0x01020304u;
    c.seq = 0xA0B0C0D0u;
    c.v[0] = 1.5;
    c.v[1] = -0.25;
    return c;
}

/* struct.pack('<IBBBBII2d', ...) + zlib.crc32 */
static const uint8_t CMD_N2[36] = {
    0x48, 0x50, 0x4a, 0x31, 0x01, 0x02, 0x02, 0x01, 0x04, 0x03, 0x02, 0x01,
    0xd0, 0xc0, 0xb0, 0xa0, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf8, 0x3f,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xd0, 0xbf, 0x8f, 0xd8, 0xc3, 0xcf,
};

static void assert_state_eq(const hpfc_jproto_state *a, const hpfc_jproto_state *b)
{
    int i;
    assert_int_equal(a->n, b->n);
    assert_int_equal(a->flags, b->flags);
    assert_int_equal(a->cycle, b->cycle);
    assert_int_equal(a->missed, b->missed);
    assert_true(a->t_ns == b->t_ns);
    for (i = 0; i < a->n; ++i) {
        assert_true(bits(a->q[i]) == bits(b->q[i]));
        assert_true(bits(a->qd[i]) == bits(b->qd[i]));
    }
    assert_int_equal(a->enabled_mask, b->enabled_mask);
    assert_int_equal(a->fault_mask, b->fault_mask);
}

static void assert_cmd_eq(const hpfc_jproto_cmd *a, const hpfc_jproto_cmd *b)
{
    int i;
    assert_int_equal(a->n, b->n);
    assert_int_equal(a->flags, b->flags);
    assert_int_equal(a->echo_cycle, b->echo_cycle);
    assert_int_equal(a->seq, b->seq);
    for (i = 0; i < a->n; ++i) assert_true(bits(a->v[i]) == bits(b->v[i]));
}

/* ---- CRC, vectors, round trips ---- */

static void test_crc_check_value(void **st)
{
    (void)st;
    assert_int_equal(hpfc_jproto_crc32("123456789", 9), 0xCBF43926u);
    assert_int_equal(hpfc_jproto_crc32("", 0), 0x00000000u);
    assert_int_equal(hpfc_jproto_crc32("a", 1), 0xE8B7BE43u);   /* zlib.crc32(b"a") */
}

static void test_state_vector(void **st)
{
    hpfc_jproto_state s = vec_state(), d;
    uint8_t buf[HPFC_JPROTO_STATE_MAX_LEN];
    size_t len = 0, i;
    (void)st;
    assert_int_equal(HPFC_JPROTO_STATE_LEN(2), 72);
    assert_int_equal(hpfc_jproto_encode_state(&s, buf, sizeof buf, &len), HPFC_JPROTO_OK);
    assert_int_equal(len, sizeof STATE_N2);
    for (i = 0; i < len; ++i) assert_int_equal(buf[i], STATE_N2[i]);
    assert_int_equal(hpfc_jproto_decode_state(STATE_N2, sizeof STATE_N2, 2, &d), HPFC_JPROTO_OK);
    assert_state_eq(&d, &s);
    assert_int_equal(hpfc_jproto_decode_state(STATE_N2, sizeof STATE_N2, 0, &d), HPFC_JPROTO_OK);
}

static void test_cmd_vector(void **st)
{
    hpfc_jproto_cmd c = vec_cmd(), d;
    uint8_t buf[HPFC_JPROTO_CMD_MAX_LEN];
    size_t len = 0, i;
    (void)st;
    assert_int_equal(HPFC_JPROTO_CMD_LEN(2), 36);
    assert_int_equal(hpfc_jproto_encode_cmd(&c, buf, sizeof buf, &len), HPFC_JPROTO_OK);
    assert_int_equal(len, sizeof CMD_N2);
    for (i = 0; i < len; ++i) assert_int_equal(buf[i], CMD_N2[i]);
    assert_int_equal(hpfc_jproto_decode_cmd(CMD_N2, sizeof CMD_N2, 2, &d), HPFC_JPROTO_OK);
    assert_cmd_eq(&d, &c);
}

/* Every n, random doubles including -0.0, subnormals and the largest finite value. */
static void test_roundtrip_every_n(void **st)
{
    static const double special[4] = {-0.0, 4.9406564584124654e-324, 1.7976931348623157e308,
                                      -2.2250738585072014e-308};
    rng_state r;
    int n, i, k;
    (void)st;
    rng_seed(&r, 7);
    for (k = 0; k < 50; ++k) {
        for (n = 1; n <= HPFC_JPROTO_MAX_N; ++n) {
            hpfc_jproto_state s, sd;
            hpfc_jproto_cmd c, cd;
            uint8_t b[HPFC_JPROTO_STATE_MAX_LEN];
            size_t len = 0;
            memset(&s, 0, sizeof s);
            memset(&c, 0, sizeof c);
            s.n = c.n = (uint8_t)n;
            s.flags = (uint8_t)(k & 1);
            c.flags = (uint8_t)(k & 3);
            s.cycle = (uint32_t)rng_u64(&r);
            s.missed = (uint32_t)rng_u64(&r);
            s.t_ns = rng_u64(&r);
            s.enabled_mask = (uint32_t)rng_u64(&r);
            s.fault_mask = (uint32_t)rng_u64(&r);
            c.echo_cycle = (uint32_t)rng_u64(&r);
            c.seq = (uint32_t)rng_u64(&r);
            for (i = 0; i < n; ++i) {
                s.q[i] = rng_range(&r, -10.0, 10.0);
                s.qd[i] = (k < 4 && i == 0) ? special[k] : rng_normal(&r);
                c.v[i] = (k < 4 && i == n - 1) ? special[k] : rng_range(&r, -3.0, 3.0);
            }
            assert_int_equal(hpfc_jproto_encode_state(&s, b, sizeof b, &len), HPFC_JPROTO_OK);
            assert_int_equal(len, HPFC_JPROTO_STATE_LEN(n));
            assert_int_equal(hpfc_jproto_decode_state(b, len, n, &sd), HPFC_JPROTO_OK);
            assert_state_eq(&sd, &s);
            assert_int_equal(hpfc_jproto_encode_cmd(&c, b, sizeof b, &len), HPFC_JPROTO_OK);
            assert_int_equal(len, HPFC_JPROTO_CMD_LEN(n));
            assert_int_equal(hpfc_jproto_decode_cmd(b, len, n, &cd), HPFC_JPROTO_OK);
            assert_cmd_eq(&cd, &c);
        }
    }
}

static void test_encode_refuses(void **st)
{
    hpfc_jproto_state s = vec_state();
    hpfc_jproto_cmd c = vec_cmd();
    uint8_t b[HPFC_JPROTO_STATE_MAX_LEN];
    size_t len = 0;
    double nan, inf;
    uint64_t u = 0x7FF8000000000000ull;
    (void)st;
    memcpy(&nan, &u, sizeof nan);
    u = 0x7FF0000000000000ull;
    memcpy(&inf, &u, sizeof inf);
    assert_int_equal(hpfc_jproto_encode_state(&s, b, 71, &len), HPFC_JPROTO_E_ARG);
    assert_int_equal(hpfc_jproto_encode_state(NULL, b, sizeof b, &len), HPFC_JPROTO_E_ARG);
    s.n = 0;
    assert_int_equal(hpfc_jproto_encode_state(&s, b, sizeof b, &len), HPFC_JPROTO_E_ARG);
    s.n = 8;
    assert_int_equal(hpfc_jproto_encode_state(&s, b, sizeof b, &len), HPFC_JPROTO_E_ARG);
    s = vec_state();
    s.flags = 0x02;
    assert_int_equal(hpfc_jproto_encode_state(&s, b, sizeof b, &len), HPFC_JPROTO_E_ARG);
    s = vec_state();
    s.q[1] = nan;
    assert_int_equal(hpfc_jproto_encode_state(&s, b, sizeof b, &len), HPFC_JPROTO_E_NONFINITE);
    s = vec_state();
    s.qd[0] = -inf;
    assert_int_equal(hpfc_jproto_encode_state(&s, b, sizeof b, &len), HPFC_JPROTO_E_NONFINITE);
    c.v[0] = inf;
    assert_int_equal(hpfc_jproto_encode_cmd(&c, b, sizeof b, &len), HPFC_JPROTO_E_NONFINITE);
    c = vec_cmd();
    c.flags = 0x04;
    assert_int_equal(hpfc_jproto_encode_cmd(&c, b, sizeof b, &len), HPFC_JPROTO_E_ARG);
    c = vec_cmd();
    assert_int_equal(hpfc_jproto_encode_cmd(&c, b, 35, &len), HPFC_JPROTO_E_ARG);
}

/* ---- every rejection ---- */

static void test_state_rejections(void **st)
{
    uint8_t b[200];
    hpfc_jproto_state d, keep;
    rng_state r;
    size_t i, len = 0;
    hpfc_jproto_state s3 = vec_state();
    (void)st;
    memset(&keep, 0x5A, sizeof keep);

#define FRESH() memcpy(b, STATE_N2, sizeof STATE_N2)
#define DEC(L, n) (d = keep, hpfc_jproto_decode_state(b, (L), (n), &d))
    FRESH();
    assert_int_equal(DEC(72, 2), HPFC_JPROTO_OK);
    /* truncated by one byte, one byte too long */
    assert_int_equal(DEC(71, 2), HPFC_JPROTO_E_LENGTH);
    b[72] = 0;
    assert_int_equal(DEC(73, 2), HPFC_JPROTO_E_LENGTH);
    assert_true(memcmp(&d, &keep, sizeof d) == 0);          /* never half-used */
    /* magic, version, type, each with a valid CRC */
    FRESH(); b[0] ^= 0x01; resign(b, 72);
    assert_int_equal(DEC(72, 2), HPFC_JPROTO_E_MAGIC);
    FRESH(); b[4] = 2; resign(b, 72);
    assert_int_equal(DEC(72, 2), HPFC_JPROTO_E_VERSION);
    FRESH(); b[5] = HPFC_JPROTO_TYPE_CMD; resign(b, 72);
    assert_int_equal(DEC(72, 2), HPFC_JPROTO_E_TYPE);
    FRESH(); b[5] = 0; resign(b, 72);
    assert_int_equal(DEC(72, 2), HPFC_JPROTO_E_TYPE);
    assert_int_equal(hpfc_jproto_decode_state(CMD_N2, sizeof CMD_N2, 2, &d), HPFC_JPROTO_E_TYPE);
    /* n = 0 and n = 8, also at the length n = 8 would imply */
    FRESH(); b[6] = 0; resign(b, 72);
    assert_int_equal(DEC(72, 0), HPFC_JPROTO_E_N_RANGE);
    FRESH(); b[6] = 8; resign(b, 72);
    assert_int_equal(DEC(72, 0), HPFC_JPROTO_E_N_RANGE);
    memset(b + 72, 0, HPFC_JPROTO_STATE_LEN(8) - 72);
    resign(b, HPFC_JPROTO_STATE_LEN(8));
    assert_int_equal(DEC(HPFC_JPROTO_STATE_LEN(8), 0), HPFC_JPROTO_E_N_RANGE);
    /* n mismatch: a valid n = 3 state to a receiver of n = 2 */
    s3.n = 3;
    s3.q[2] = 1.0;
    s3.qd[2] = -1.0;
    assert_int_equal(hpfc_jproto_encode_state(&s3, b, sizeof b, &len), HPFC_JPROTO_OK);
    assert_int_equal(DEC(len, 3), HPFC_JPROTO_OK);
    assert_int_equal(DEC(len, 2), HPFC_JPROTO_E_N_MISMATCH);
    /* n = 3 in a 72-byte (n = 2) message */
    FRESH(); b[6] = 3; resign(b, 72);
    assert_int_equal(DEC(72, 0), HPFC_JPROTO_E_LENGTH);
    /* CRC: one flipped bit in the CRC, one in the payload */
    FRESH(); b[71] ^= 0x80;
    assert_int_equal(DEC(72, 2), HPFC_JPROTO_E_CRC);
    FRESH(); b[30] ^= 0x01;
    assert_int_equal(DEC(72, 2), HPFC_JPROTO_E_CRC);
    /* undefined flag, reserved word */
    FRESH(); b[7] = 0x03; resign(b, 72);
    assert_int_equal(DEC(72, 2), HPFC_JPROTO_E_FLAGS);
    FRESH(); b[64] = 1; resign(b, 72);
    assert_int_equal(DEC(72, 2), HPFC_JPROTO_E_RESERVED);
    /* NaN in q[1], +Inf and -Inf in qd[0], a signalling NaN in qd[1]; valid CRCs */
    FRESH(); put_bits(b + 32, 0x7FF8000000000000ull); resign(b, 72);
    assert_int_equal(DEC(72, 2), HPFC_JPROTO_E_NONFINITE);
    FRESH(); put_bits(b + 40, 0x7FF0000000000000ull); resign(b, 72);
    assert_int_equal(DEC(72, 2), HPFC_JPROTO_E_NONFINITE);
    FRESH(); put_bits(b + 40, 0xFFF0000000000000ull); resign(b, 72);
    assert_int_equal(DEC(72, 2), HPFC_JPROTO_E_NONFINITE);
    FRESH(); put_bits(b + 48, 0x7FF0000000000001ull); resign(b, 72);
    assert_int_equal(DEC(72, 2), HPFC_JPROTO_E_NONFINITE);
    assert_true(memcmp(&d, &keep, sizeof d) == 0);
    /* empty, shorter than a header, garbage */
    assert_int_equal(DEC(0, 2), HPFC_JPROTO_E_SHORT);
    assert_int_equal(hpfc_jproto_decode_state(NULL, 0, 2, &d), HPFC_JPROTO_E_SHORT);
    assert_int_equal(DEC(7, 2), HPFC_JPROTO_E_SHORT);
    rng_seed(&r, 99);
    for (i = 0; i < 72; ++i) b[i] = (uint8_t)rng_u64(&r);
    assert_int_equal(DEC(72, 2), HPFC_JPROTO_E_MAGIC);
    FRESH();
    for (i = 8; i < 72; ++i) b[i] = (uint8_t)rng_u64(&r);   /* right header, garbage */
    assert_int_equal(DEC(72, 2), HPFC_JPROTO_E_CRC);
    /* bad receiver argument */
    FRESH();
    assert_int_equal(DEC(72, 8), HPFC_JPROTO_E_ARG);
    assert_int_equal(hpfc_jproto_decode_state(b, 72, 2, NULL), HPFC_JPROTO_E_ARG);
#undef FRESH
#undef DEC
}

static void test_cmd_rejections(void **st)
{
    uint8_t b[100];
    hpfc_jproto_cmd d;
    size_t i;
    rng_state r;
    (void)st;
#define FRESH() memcpy(b, CMD_N2, sizeof CMD_N2)
#define DEC(L, n) hpfc_jproto_decode_cmd(b, (L), (n), &d)
    FRESH();
    assert_int_equal(DEC(36, 2), HPFC_JPROTO_OK);
    assert_int_equal(DEC(35, 2), HPFC_JPROTO_E_LENGTH);
    b[36] = 0;
    assert_int_equal(DEC(37, 2), HPFC_JPROTO_E_LENGTH);
    FRESH(); b[3] = 0x32; resign(b, 36);
    assert_int_equal(DEC(36, 2), HPFC_JPROTO_E_MAGIC);
    FRESH(); b[4] = 0; resign(b, 36);
    assert_int_equal(DEC(36, 2), HPFC_JPROTO_E_VERSION);
    assert_int_equal(hpfc_jproto_decode_cmd(STATE_N2, sizeof STATE_N2, 2, &d),
                     HPFC_JPROTO_E_TYPE);
    FRESH(); b[6] = 0; resign(b, 36);
    assert_int_equal(DEC(36, 0), HPFC_JPROTO_E_N_RANGE);
    FRESH(); b[6] = 8; resign(b, 36);
    assert_int_equal(DEC(36, 0), HPFC_JPROTO_E_N_RANGE);
    FRESH();
    assert_int_equal(DEC(36, 6), HPFC_JPROTO_E_N_MISMATCH);
    FRESH(); b[35] ^= 0x01;
    assert_int_equal(DEC(36, 2), HPFC_JPROTO_E_CRC);
    FRESH(); b[12] ^= 0x10;                 /* seq changed, CRC not */
    assert_int_equal(DEC(36, 2), HPFC_JPROTO_E_CRC);
    FRESH(); b[7] = 0x04; resign(b, 36);
    assert_int_equal(DEC(36, 2), HPFC_JPROTO_E_FLAGS);
    FRESH(); put_bits(b + 24, 0x7FF8000000000000ull); resign(b, 36);
    assert_int_equal(DEC(36, 2), HPFC_JPROTO_E_NONFINITE);
    FRESH(); put_bits(b + 16, 0xFFF0000000000000ull); resign(b, 36);
    assert_int_equal(DEC(36, 2), HPFC_JPROTO_E_NONFINITE);
    assert_int_equal(DEC(0, 2), HPFC_JPROTO_E_SHORT);
    rng_seed(&r, 5);
    for (i = 0; i < 36; ++i) b[i] = (uint8_t)rng_u64(&r);
    assert_int_equal(DEC(36, 2), HPFC_JPROTO_E_MAGIC);
#undef FRESH
#undef DEC
}

/* ---- controller side ---- */

static void test_seq_diff(void **st)
{
    (void)st;
    assert_int_equal(hpfc_jproto_seq_diff(5, 3), 2);
    assert_int_equal(hpfc_jproto_seq_diff(3, 5), -2);
    assert_int_equal(hpfc_jproto_seq_diff(0, 0xFFFFFFFFu), 1);
    assert_int_equal(hpfc_jproto_seq_diff(0xFFFFFFFFu, 0), -1);
    assert_int_equal(hpfc_jproto_seq_diff(0x7FFFFFFFu, 0), 0x7FFFFFFF);
    assert_true(hpfc_jproto_seq_diff(0x80000000u, 0) == INT32_MIN);
}

static void test_tracker(void **st)
{
    hpfc_jproto_tracker t;
    uint32_t lost = 99;
    (void)st;
    hpfc_jproto_tracker_init(&t);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 10, &lost), HPFC_JPROTO_TRK_FIRST);
    assert_int_equal(lost, 0);
    /* in order */
    assert_int_equal(hpfc_jproto_tracker_update(&t, 11, &lost), HPFC_JPROTO_TRK_NEXT);
    assert_int_equal(lost, 0);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 12, &lost), HPFC_JPROTO_TRK_NEXT);
    /* gap: 13, 14 lost */
    assert_int_equal(hpfc_jproto_tracker_update(&t, 15, &lost), HPFC_JPROTO_TRK_GAP);
    assert_int_equal(lost, 2);
    /* duplicate, old */
    assert_int_equal(hpfc_jproto_tracker_update(&t, 15, &lost), HPFC_JPROTO_TRK_DUP);
    assert_int_equal(lost, 0);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 13, &lost), HPFC_JPROTO_TRK_OLD);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 14, &lost), HPFC_JPROTO_TRK_OLD);
    assert_int_equal(t.last, 15);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 16, &lost), HPFC_JPROTO_TRK_NEXT);
    assert_false(hpfc_jproto_trk_used(HPFC_JPROTO_TRK_DUP));
    assert_false(hpfc_jproto_trk_used(HPFC_JPROTO_TRK_OLD));
    assert_true(hpfc_jproto_trk_used(HPFC_JPROTO_TRK_GAP));
    /* wrap-around 0xFFFFFFFF -> 0 */
    hpfc_jproto_tracker_init(&t);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 0xFFFFFFFEu, &lost), HPFC_JPROTO_TRK_FIRST);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 0xFFFFFFFFu, &lost), HPFC_JPROTO_TRK_NEXT);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 0u, &lost), HPFC_JPROTO_TRK_NEXT);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 1u, &lost), HPFC_JPROTO_TRK_NEXT);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 0xFFFFFFFFu, &lost), HPFC_JPROTO_TRK_OLD);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 1u, &lost), HPFC_JPROTO_TRK_DUP);
    /* a gap across the wrap: 0xFFFFFFFD -> 2 loses 0xFFFFFFFE, 0xFFFFFFFF, 0, 1 */
    hpfc_jproto_tracker_init(&t);
    hpfc_jproto_tracker_update(&t, 0xFFFFFFFDu, NULL);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 2u, &lost), HPFC_JPROTO_TRK_GAP);
    assert_int_equal(lost, 4);
}

static void test_tracker_resync(void **st)
{
    hpfc_jproto_tracker t;
    (void)st;
    hpfc_jproto_tracker_init(&t);
    hpfc_jproto_tracker_update(&t, 1000, NULL);
    /* the robot restarted its counter: 0, 1 dropped, 2 (third successive) resyncs */
    assert_int_equal(hpfc_jproto_tracker_update(&t, 0, NULL), HPFC_JPROTO_TRK_OLD);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 1, NULL), HPFC_JPROTO_TRK_OLD);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 2, NULL), HPFC_JPROTO_TRK_RESYNC);
    assert_true(hpfc_jproto_trk_used(HPFC_JPROTO_TRK_RESYNC));
    assert_int_equal(hpfc_jproto_tracker_update(&t, 3, NULL), HPFC_JPROTO_TRK_NEXT);
    /* duplicates and scattered old cycles never resync */
    assert_int_equal(hpfc_jproto_tracker_update(&t, 3, NULL), HPFC_JPROTO_TRK_DUP);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 3, NULL), HPFC_JPROTO_TRK_DUP);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 3, NULL), HPFC_JPROTO_TRK_DUP);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 1, NULL), HPFC_JPROTO_TRK_OLD);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 0, NULL), HPFC_JPROTO_TRK_OLD);
    assert_int_equal(hpfc_jproto_tracker_update(&t, 2, NULL), HPFC_JPROTO_TRK_OLD);
    assert_int_equal(t.last, 3);
}

/* ---- robot side ---- */

static hpfc_jproto_cmd rcmd(uint32_t echo, uint32_t seq, uint8_t flags)
{
    hpfc_jproto_cmd c;
    memset(&c, 0, sizeof c);
    c.n = 2;
    c.flags = flags;
    c.echo_cycle = echo;
    c.seq = seq;
    c.v[0] = 0.1;
    c.v[1] = -0.2;
    return c;
}

static void test_robot_acceptance(void **st)
{
    hpfc_jproto_robot r;
    hpfc_jproto_cmd c;
    (void)st;
    assert_int_equal(hpfc_jproto_robot_init(&r, 0, 2, 20, 0), HPFC_JPROTO_E_ARG);
    assert_int_equal(hpfc_jproto_robot_init(&r, 8, 2, 20, 0), HPFC_JPROTO_E_ARG);
    assert_int_equal(hpfc_jproto_robot_init(&r, 2, 0x80000000u, 20, 0), HPFC_JPROTO_E_ARG);
    assert_int_equal(hpfc_jproto_robot_init(&r, 2, 0, 0, 100), HPFC_JPROTO_OK);
    assert_int_equal(r.max_age, 2);
    assert_int_equal(r.max_missed, 20);
    /* nothing sent yet: every echo is of the future */
    c = rcmd(100, 1, 0);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_R_FUTURE);
    assert_int_equal(hpfc_jproto_robot_begin_cycle(&r), 100);
    /* a fresh echo */
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_OK);
    assert_true(hpfc_jproto_robot_following(&r));
    /* the same again; then a newer seq for the same cycle */
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_R_DUPLICATE);
    c = rcmd(100, 2, 0);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_OK);
    /* one cycle late is within max_age = 2 */
    assert_int_equal(hpfc_jproto_robot_begin_cycle(&r), 101);
    c = rcmd(100, 3, 0);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_OK);
    /* two cycles late: too old; a future echo */
    assert_int_equal(hpfc_jproto_robot_begin_cycle(&r), 102);
    c = rcmd(100, 4, 0);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_R_STALE);
    c = rcmd(103, 4, 0);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_R_FUTURE);
    c = rcmd(0xFFFFFFFFu, 4, 0);                 /* far past, by the signed difference */
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_R_STALE);
    c = rcmd(102, 5, 0);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_OK);
    /* fresh but older than the last accepted: reordered */
    c = rcmd(101, 6, 0);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_R_REORDERED);
    /* n must match */
    c = rcmd(102, 7, 0);
    c.n = 3;
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_E_N_MISMATCH);
    assert_int_equal(r.missed, 0);
    assert_false(r.stopped);
    /* max_age = 1: only the current cycle */
    assert_int_equal(hpfc_jproto_robot_init(&r, 2, 1, 20, 7), HPFC_JPROTO_OK);
    hpfc_jproto_robot_begin_cycle(&r);
    hpfc_jproto_robot_begin_cycle(&r);
    c = rcmd(7, 1, 0);
    assert_int_equal(hpfc_jproto_robot_check(&r, &c), HPFC_JPROTO_R_STALE);
    c = rcmd(8, 1, 0);
    assert_int_equal(hpfc_jproto_robot_check(&r, &c), HPFC_JPROTO_OK);
    /* across the wrap */
    assert_int_equal(hpfc_jproto_robot_init(&r, 2, 2, 20, 0xFFFFFFFFu), HPFC_JPROTO_OK);
    assert_int_equal(hpfc_jproto_robot_begin_cycle(&r), 0xFFFFFFFFu);
    assert_int_equal(hpfc_jproto_robot_begin_cycle(&r), 0u);
    c = rcmd(0xFFFFFFFFu, 1, 0);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_OK);
    c = rcmd(0u, 2, 0);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_OK);
    c = rcmd(1u, 3, 0);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_R_FUTURE);
    c = rcmd(0xFFFFFFFEu, 3, 0);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_R_STALE);
}

static void test_robot_misses_and_stop(void **st)
{
    hpfc_jproto_robot r;
    hpfc_jproto_cmd c;
    uint32_t cyc, seq = 1;
    int i;
    (void)st;
    assert_int_equal(hpfc_jproto_robot_init(&r, 2, 2, 20, 0), HPFC_JPROTO_OK);
    /* not armed before the first accepted command: 50 cycles, no count, no stop */
    for (i = 0; i < 50; ++i) hpfc_jproto_robot_begin_cycle(&r);
    assert_int_equal(r.missed, 0);
    assert_false(r.stopped);
    assert_false(hpfc_jproto_robot_following(&r));
    cyc = r.cycle;
    c = rcmd(cyc, seq++, 0);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_OK);
    /* the cycle with a command closes with 0; each empty one adds 1 */
    cyc = hpfc_jproto_robot_begin_cycle(&r);
    assert_int_equal(r.missed, 0);
    cyc = hpfc_jproto_robot_begin_cycle(&r);
    assert_int_equal(r.missed, 1);
    cyc = hpfc_jproto_robot_begin_cycle(&r);
    assert_int_equal(r.missed, 2);
    /* a valid command resets at once */
    c = rcmd(cyc, seq++, 0);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_OK);
    assert_int_equal(r.missed, 0);
    /* invalid ones do not */
    cyc = hpfc_jproto_robot_begin_cycle(&r);
    cyc = hpfc_jproto_robot_begin_cycle(&r);
    assert_int_equal(r.missed, 1);
    c = rcmd(cyc - 2u, seq++, 0);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_R_STALE);
    assert_int_equal(r.missed, 1);
    c = rcmd(cyc, seq++, 0);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_OK);
    /* stop after exactly max_missed = 20 empty cycles */
    hpfc_jproto_robot_begin_cycle(&r);                 /* closes the cycle with the command */
    for (i = 1; i <= 20; ++i) {
        assert_false(r.stopped);
        hpfc_jproto_robot_begin_cycle(&r);
        assert_int_equal(r.missed, (uint32_t)i);
        assert_int_equal(r.stopped, i == 20);
    }
    assert_int_equal(r.reason, HPFC_JPROTO_STOP_MISSED);
    assert_false(hpfc_jproto_robot_following(&r));
    /* stopped: a fresh command is accepted (the link is alive) but not followed */
    c = rcmd(r.cycle, seq++, 0);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_OK);
    assert_int_equal(r.missed, 0);
    assert_true(r.stopped);
    assert_false(hpfc_jproto_robot_following(&r));
    /* restart clears; following again from the next accepted command */
    hpfc_jproto_robot_restart(&r);
    assert_false(r.stopped);
    assert_int_equal(r.reason, HPFC_JPROTO_STOP_NONE);
    assert_int_equal(r.missed, 0);
    assert_false(hpfc_jproto_robot_following(&r));
    for (i = 0; i < 30; ++i) hpfc_jproto_robot_begin_cycle(&r);
    assert_false(r.stopped);
    c = rcmd(r.cycle, seq++, 0);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_OK);
    assert_true(hpfc_jproto_robot_following(&r));
    /* the stop bit stops at once, before any cycle ends */
    c = rcmd(r.cycle, seq++, HPFC_JPROTO_CF_STOP);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_OK);
    assert_true(r.stopped);
    assert_int_equal(r.reason, HPFC_JPROTO_STOP_REQUEST);
    /* the first reason is kept */
    hpfc_jproto_robot_stop(&r, HPFC_JPROTO_STOP_FAULT);
    assert_int_equal(r.reason, HPFC_JPROTO_STOP_REQUEST);
    hpfc_jproto_robot_restart(&r);
    assert_false(r.stopped);
    /* a stale command's stop bit stops too; a wrong n's does not */
    c = rcmd(r.cycle - 5u, seq++, HPFC_JPROTO_CF_STOP);
    c.n = 3;
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_E_N_MISMATCH);
    assert_false(r.stopped);
    c.n = 2;
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_R_STALE);
    assert_true(r.stopped);
    assert_int_equal(r.reason, HPFC_JPROTO_STOP_REQUEST);
    /* a fault stop */
    hpfc_jproto_robot_restart(&r);
    hpfc_jproto_robot_stop(&r, HPFC_JPROTO_STOP_FAULT);
    assert_int_equal(r.reason, HPFC_JPROTO_STOP_FAULT);
}

/* ---- over loopback ---- */

#define LN 6                        /* joints in the loopback test */
#define WAIT_NS 1000000000ull       /* bound of every wait: 1 s, never reached when OK */

static uint64_t test_clock(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static int readable(int fd, int ms)
{
    struct pollfd p;
    p.fd = fd;
    p.events = POLLIN;
    p.revents = 0;
    return poll(&p, 1, ms) > 0;
}

static void fill_q(uint32_t k, double *q, double *qd)
{
    int i;
    for (i = 0; i < LN; ++i) {
        q[i] = 0.001 * (double)(k % 1000u) + 0.1 * (double)i;
        qd[i] = -0.5 + 0.01 * (double)i;
    }
}

typedef struct {
    hpfc_jproto_server srv;
    hpfc_jproto_client cli;
    hpfc_port_stats ps;
    uint32_t k;                     /* cycles run */
} loop_rig;

/* One robot cycle: state out, state in, command out (unless dropped), command in.
 * Returns the state the controller received. */
static hpfc_jproto_state run_cycle(loop_rig *g, int send_cmd, int stop_bit)
{
    double q[LN], qd[LN];
    hpfc_port_joints j;
    hpfc_jproto_state got;
    hpfc_jproto_active_cmd a;
    int i;
    ++g->k;
    fill_q(g->k, q, qd);
    assert_int_equal(hpfc_jproto_server_send_state(&g->srv, q, qd, 0x3Fu, 0u, 1000000ull * g->k),
                     HPFC_PORT_OK);
    assert_int_equal(hpfc_jproto_client_wait(&g->cli, &j, WAIT_NS), HPFC_PORT_OK);
    assert_int_equal(j.seq, hpfc_jproto_server_cycle(&g->srv));
    assert_int_equal(j.n, LN);
    for (i = 0; i < LN; ++i) {
        assert_true(bits(j.q[i]) == bits(q[i]));
        assert_true(bits(j.qd[i]) == bits(qd[i]));
    }
    assert_int_equal(j.enabled_mask, 0x3Fu);
    got = *hpfc_jproto_client_state(&g->cli);
    assert_true(got.t_ns == 1000000ull * g->k);
    if (send_cmd) {
        hpfc_port_cmd c;
        memset(&c, 0, sizeof c);
        c.kind = HPFC_CMD_VELOCITY;
        c.n = LN;
        c.stop = stop_bit;
        for (i = 0; i < LN; ++i) c.v[i] = 0.01 * (double)i - 0.001 * (double)(g->k % 100u);
        assert_int_equal(hpfc_jproto_client_send(&g->cli, &c), HPFC_PORT_OK);
        assert_true(readable(g->srv.fd, 1000));
        assert_int_equal(hpfc_jproto_server_poll(&g->srv), HPFC_PORT_OK);
        hpfc_jproto_server_command(&g->srv, &a);
        if (!stop_bit) {
            assert_int_equal(a.mode, HPFC_JPROTO_MODE_VELOCITY);
            assert_int_equal(a.echo_cycle, j.seq);
            for (i = 0; i < LN; ++i) assert_true(bits(a.v[i]) == bits(c.v[i]));
        }
    } else {
        assert_int_equal(hpfc_jproto_server_poll(&g->srv), HPFC_PORT_NO_DATA);
    }
    return got;
}

/* Polls fd until *counter reaches target (bounded), with pump() draining it. */
static void client_until(loop_rig *g, const uint64_t *counter, uint64_t target)
{
    int i;
    for (i = 0; i < 100 && *counter < target; ++i) {
        (void)readable(g->cli.fd, 10);
        assert_int_equal(hpfc_jproto_client_recv(&g->cli, NULL), HPFC_PORT_NO_DATA);
    }
    assert_int_equal(*counter, target);
}

static void server_until(loop_rig *g, const uint64_t *counter, uint64_t target)
{
    int i;
    for (i = 0; i < 100 && *counter < target; ++i) {
        (void)readable(g->srv.fd, 10);
        assert_int_equal(hpfc_jproto_server_poll(&g->srv), HPFC_PORT_NO_DATA);
    }
    assert_int_equal(*counter, target);
}

static void test_loopback(void **st)
{
    static loop_rig g;              /* large: kept off the test's stack */
    hpfc_jproto_server_config sc;
    hpfc_jproto_client_config cc;
    hpfc_jproto_active_cmd a;
    hpfc_jproto_state s;
    double q[LN], qd[LN];
    rng_state r;
    uint64_t dropped = 0, rej;
    uint32_t run = 0, max_run = 0;
    int i, reason = -1, third;
    struct sockaddr_in to;
    uint8_t junk[HPFC_JPROTO_STATE_MAX_LEN];
    size_t len = 0;
    (void)st;
    memset(&g, 0, sizeof g);

    hpfc_jproto_server_config_default(&sc);
    assert_int_equal(sc.port, 49200);
    sc.port = 0;                    /* a free port: tests never take 49200 */
    sc.n = LN;
    sc.max_missed = 20;
    sc.first_cycle = 0xFFFFFE00u;   /* the counter wraps after 512 cycles */
    assert_int_equal(hpfc_jproto_server_open(&g.srv, &sc), HPFC_PORT_OK);
    hpfc_jproto_client_config_default(&cc);
    assert_int_equal(cc.robot_port, 49200);
    cc.local_addr = "127.0.0.1";
    cc.robot_addr = "127.0.0.1";
    cc.robot_port = hpfc_jproto_server_port(&g.srv);
    cc.n = LN;
    cc.now_ns = test_clock;
    cc.stats = &g.ps;
    assert_int_equal(hpfc_jproto_client_open(&g.cli, &cc), HPFC_PORT_OK);

    /* Start-up: the robot side knows no peer, the controller has no state to answer. */
    fill_q(0, q, qd);
    assert_int_equal(hpfc_jproto_server_send_state(&g.srv, q, qd, 0x3Fu, 0u, 0u),
                     HPFC_PORT_NO_DATA);
    assert_int_equal(hpfc_jproto_client_send(&g.cli, &(hpfc_port_cmd){.n = LN}),
                     HPFC_PORT_E_STATE);
    assert_int_equal(hpfc_jproto_client_hello(&g.cli), HPFC_PORT_OK);
    assert_true(readable(g.srv.fd, 1000));
    assert_int_equal(hpfc_jproto_server_poll(&g.srv), HPFC_PORT_NO_DATA);   /* not followed */
    assert_int_equal(g.srv.stats.stale + g.srv.stats.future, 1);
    assert_int_equal(g.srv.stats.accepted, 0);
    assert_true(g.srv.have_peer);
    hpfc_jproto_server_command(&g.srv, &a);
    assert_int_equal(a.mode, HPFC_JPROTO_MODE_HOLD);

    /* 1000 cycles, nothing lost, through the counter's wrap */
    for (i = 0; i < 1000; ++i) {
        s = run_cycle(&g, 1, 0);
        assert_int_equal(s.missed, 0);
        assert_int_equal(s.flags, 0);
    }
    assert_true(hpfc_jproto_server_cycle(&g.srv) < 1000u);   /* wrapped */
    assert_int_equal(g.srv.stats.accepted, 1000);
    assert_int_equal(g.srv.stats.missed_cycles, 0);
    assert_int_equal(g.srv.stats.rejected, 0);
    assert_int_equal(g.srv.stats.stale + g.srv.stats.future, 1);
    assert_int_equal(g.srv.stats.dup_or_reordered, 0);
    assert_int_equal(g.srv.stats.states_sent, 1000);
    assert_int_equal(g.ps.joint_msgs, 1000);
    assert_int_equal(g.ps.joint_lost, 0);
    assert_int_equal(g.ps.joint_dup_or_old, 0);
    assert_int_equal(g.ps.rejected, 0);
    assert_int_equal(g.ps.cmds_sent, 1001);             /* hello included */

    /* 5 % of the commands not sent: exactly those cycles are misses, each reset by the
     * next command, and the robot side never stops. The last one is always sent. */
    rng_seed(&r, 2024);
    for (i = 0; i < 1000; ++i) {
        int drop = i < 999 && rng_uniform(&r) < 0.05;
        s = run_cycle(&g, !drop, 0);
        assert_int_equal(s.missed, run);                /* the run of drops before */
        assert_int_equal(s.flags, 0);
        if (drop) {
            ++dropped;
            ++run;
            if (run > max_run) max_run = run;
        } else {
            run = 0;
        }
    }
    assert_true(dropped >= 30 && dropped <= 70);
    assert_true(max_run < 20);
    assert_false(hpfc_jproto_server_stopped(&g.srv, NULL));
    assert_int_equal(g.srv.stats.accepted, 2000 - dropped);
    print_message("loopback: 1000 cycles clean, then %u of 1000 commands dropped "
                  "(longest run %u), all counted as misses\n", (unsigned)dropped,
                  (unsigned)max_run);

    /* Silence: the first state closes the last answered cycle (0), the next ones count
     * 1, 2, ...; the 20th empty cycle stops the robot side, and its state says so. */
    for (i = 1; i <= 25; ++i) {
        s = run_cycle(&g, 0, 0);
        assert_int_equal(s.missed, (uint32_t)(i - 1));
        assert_int_equal(s.flags & HPFC_JPROTO_SF_STOPPED,
                         (i - 1 >= 20) ? HPFC_JPROTO_SF_STOPPED : 0);
        assert_int_equal(hpfc_jproto_server_stopped(&g.srv, &reason), i - 1 >= 20);
    }
    assert_int_equal(reason, HPFC_JPROTO_STOP_MISSED);
    assert_int_equal(g.srv.stats.stops, 1);
    assert_int_equal(g.srv.stats.missed_cycles, dropped + 24);
    hpfc_jproto_server_command(&g.srv, &a);
    assert_int_equal(a.mode, HPFC_JPROTO_MODE_HOLD);
    assert_int_equal(g.ps.joint_lost, 0);
    assert_int_equal(g.ps.joint_dup_or_old, 0);

    /* Garbage to the robot side from a third socket: random bytes, an empty datagram,
     * a command for 3 joints, a state. All rejected; the peer stays the controller. */
    third = socket(AF_INET, SOCK_DGRAM, 0);
    assert_true(third >= 0);
    memset(&to, 0, sizeof to);
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(hpfc_jproto_server_port(&g.srv));
    rej = g.srv.stats.rejected;
    for (i = 0; i < (int)sizeof junk; ++i) junk[i] = (uint8_t)rng_u64(&r);
    assert_true(sendto(third, junk, 40, 0, (struct sockaddr *)&to, sizeof to) == 40);
    assert_true(sendto(third, junk, 0, 0, (struct sockaddr *)&to, sizeof to) == 0);
    {
        hpfc_jproto_cmd c3 = rcmd(hpfc_jproto_server_cycle(&g.srv), 1, 0);
        c3.n = 3;
        assert_int_equal(hpfc_jproto_encode_cmd(&c3, junk, sizeof junk, &len), HPFC_JPROTO_OK);
        assert_true(sendto(third, junk, len, 0, (struct sockaddr *)&to, sizeof to) ==
                    (ssize_t)len);
    }
    assert_true(sendto(third, STATE_N2, sizeof STATE_N2, 0, (struct sockaddr *)&to,
                       sizeof to) == (ssize_t)sizeof STATE_N2);
    server_until(&g, &g.srv.stats.rejected, rej + 4);
    assert_int_equal(g.srv.last_reject, HPFC_JPROTO_E_TYPE);
    assert_int_equal(g.srv.stats.accepted, 2000 - dropped);
    assert_int_equal(ntohs(g.srv.peer.sin_port), hpfc_jproto_client_local_port(&g.cli));

    /* Garbage to the controller: a valid state from a foreign address, then from the
     * robot's own socket a truncated state, random bytes and an empty datagram. */
    to.sin_port = htons(hpfc_jproto_client_local_port(&g.cli));
    rej = g.ps.rejected;
    {
        hpfc_jproto_state s6;
        memset(&s6, 0, sizeof s6);
        s6.n = LN;
        s6.cycle = hpfc_jproto_server_cycle(&g.srv) + 1u;
        assert_int_equal(hpfc_jproto_encode_state(&s6, junk, sizeof junk, &len), HPFC_JPROTO_OK);
        assert_true(sendto(third, junk, len, 0, (struct sockaddr *)&to, sizeof to) ==
                    (ssize_t)len);
        client_until(&g, &g.ps.rejected, rej + 1);
        assert_int_equal(g.cli.foreign, 1);
        assert_true(sendto(g.srv.fd, junk, len - 1, 0, (struct sockaddr *)&to, sizeof to) ==
                    (ssize_t)len - 1);
        client_until(&g, &g.ps.rejected, rej + 2);
        assert_int_equal(g.cli.last_reject, HPFC_JPROTO_E_LENGTH);
    }
    for (i = 0; i < 60; ++i) junk[i] = (uint8_t)rng_u64(&r);
    assert_true(sendto(g.srv.fd, junk, 60, 0, (struct sockaddr *)&to, sizeof to) == 60);
    assert_true(sendto(g.srv.fd, junk, 0, 0, (struct sockaddr *)&to, sizeof to) == 0);
    client_until(&g, &g.ps.rejected, rej + 4);
    assert_int_equal(g.cli.last_reject, HPFC_JPROTO_E_SHORT);
    assert_int_equal(g.cli.foreign, 1);
    close(third);
    /* none of it was taken as a state */
    assert_int_equal(hpfc_jproto_client_state(&g.cli)->cycle, hpfc_jproto_server_cycle(&g.srv));

    /* Restart: following again from the next command; the stop bit stops at once. */
    hpfc_jproto_server_restart(&g.srv);
    assert_false(hpfc_jproto_server_stopped(&g.srv, NULL));
    s = run_cycle(&g, 1, 0);
    assert_int_equal(s.flags, 0);
    assert_int_equal(s.missed, 0);
    s = run_cycle(&g, 1, 1);
    assert_int_equal(hpfc_jproto_server_stopped(&g.srv, &reason), 1);
    assert_int_equal(reason, HPFC_JPROTO_STOP_REQUEST);
    hpfc_jproto_server_command(&g.srv, &a);
    assert_int_equal(a.mode, HPFC_JPROTO_MODE_HOLD);
    s = run_cycle(&g, 0, 0);
    assert_int_equal(s.flags, HPFC_JPROTO_SF_STOPPED);
    assert_int_equal(g.srv.stats.stops, 2);
    assert_int_equal(g.ps.joint_lost, 0);
    assert_int_equal(g.ps.joint_dup_or_old, 0);

    hpfc_jproto_client_close(&g.cli);
    hpfc_jproto_client_close(&g.cli);            /* twice is safe */
    hpfc_jproto_server_close(&g.srv);
    hpfc_jproto_server_close(&g.srv);
}

/* The wait gives up: no state comes, and a clock that never advances does not make it
 * spin forever (poll's own timeout ends it). */
static uint64_t frozen_clock(void) { return 42u; }

static void test_client_wait_timeout(void **st)
{
    hpfc_jproto_client c;
    hpfc_jproto_client_config cc;
    hpfc_port_joints j;
    (void)st;
    hpfc_jproto_client_config_default(&cc);
    cc.local_addr = "127.0.0.1";
    cc.robot_addr = "127.0.0.1";
    cc.robot_port = 9;               /* nobody sends from there */
    cc.n = 2;
    cc.now_ns = frozen_clock;
    assert_int_equal(hpfc_jproto_client_open(&c, &cc), HPFC_PORT_OK);
    assert_int_equal(hpfc_jproto_client_recv(&c, &j), HPFC_PORT_NO_DATA);
    assert_int_equal(hpfc_jproto_client_wait(&c, &j, 2000000u), HPFC_PORT_NO_DATA);
    assert_int_equal(hpfc_jproto_client_wait(&c, &j, 0u), HPFC_PORT_NO_DATA);
    hpfc_jproto_client_close(&c);
    assert_int_equal(hpfc_jproto_client_recv(&c, &j), HPFC_PORT_E_STATE);
    /* bad configurations */
    cc.robot_addr = "not-an-address";
    assert_int_equal(hpfc_jproto_client_open(&c, &cc), HPFC_PORT_E_ARG);
    cc.robot_addr = "127.0.0.1";
    cc.n = 8;
    assert_int_equal(hpfc_jproto_client_open(&c, &cc), HPFC_PORT_E_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc_check_value),
        cmocka_unit_test(test_state_vector),
        cmocka_unit_test(test_cmd_vector),
        cmocka_unit_test(test_roundtrip_every_n),
        cmocka_unit_test(test_encode_refuses),
        cmocka_unit_test(test_state_rejections),
        cmocka_unit_test(test_cmd_rejections),
        cmocka_unit_test(test_seq_diff),
        cmocka_unit_test(test_tracker),
        cmocka_unit_test(test_tracker_resync),
        cmocka_unit_test(test_robot_acceptance),
        cmocka_unit_test(test_robot_misses_and_stop),
        cmocka_unit_test(test_loopback),
        cmocka_unit_test(test_client_wait_timeout),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
