/* HPJ v1 joint protocol: byte-exact vectors (computed independently with Python's
 * struct and zlib.crc32), every rejection code, both sides' sequence rules, and a
 * client and a server over loopback UDP driven alternately in one process. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <arpa/inet.h>
#include <math.h>
#include <netinet/in.h>
#include <poll.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "jproto.h"
#include "jproto_client.h"
#include "jproto_server.h"
#include "loopback.h"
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

/* ---- robot side: the session's controller and the arm's limits ---- */

static hpfc_jproto_endpoint ep(uint32_t addr, uint16_t port)
{
    hpfc_jproto_endpoint e;
    memset(&e, 0, sizeof e);
    e.addr = addr;
    e.port = port;
    return e;
}

static size_t enc_cmd(const hpfc_jproto_cmd *c, uint8_t *b)
{
    size_t len = 0;
    assert_int_equal(hpfc_jproto_encode_cmd(c, b, HPFC_JPROTO_CMD_MAX_LEN, &len), HPFC_JPROTO_OK);
    return len;
}

/* The handshake: a zero command whose echo is half the counter away. */
static hpfc_jproto_cmd hello_cmd(uint32_t cycle, uint32_t seq)
{
    hpfc_jproto_cmd c = rcmd(cycle + 0x80000000u, seq, 0);
    c.v[0] = c.v[1] = 0.0;
    return c;
}

/* Issue 12: any process could take the session over with one well-formed command. The
 * first well-formed command pins its source (address and port); after that nothing
 * another source sends is decoded or changes anything, stop requests included, until
 * the robot side itself ends the session. */
static void test_robot_pin(void **st)
{
    static const uint32_t lo = 0x0100007Fu, lo2 = 0x0200007Fu;   /* 127.0.0.1, .2 */
    const hpfc_jproto_endpoint a = ep(lo, 4000), same_addr = ep(lo, 4001),
                               same_port = ep(lo2, 4000);
    const hpfc_jproto_endpoint *others[2] = {&same_addr, &same_port};
    hpfc_jproto_robot r, before;
    hpfc_jproto_cmd c, out;
    uint8_t b[HPFC_JPROTO_CMD_MAX_LEN];
    size_t len;
    int k;
    (void)st;
    assert_int_equal(hpfc_jproto_robot_init(&r, 2, 2, 20, 0), HPFC_JPROTO_OK);
    assert_false(r.pinned);
    assert_int_equal(hpfc_jproto_robot_source(&r, &same_addr), HPFC_JPROTO_OK);
    assert_int_equal(hpfc_jproto_robot_source(&r, NULL), HPFC_JPROTO_E_ARG);
    /* what fails a check of the format pins nobody: a bad CRC, another n */
    c = hello_cmd(0, 0);
    len = enc_cmd(&c, b);
    b[len - 1] ^= 1u;
    assert_int_equal(hpfc_jproto_robot_rx(&r, &same_addr, b, len, NULL), HPFC_JPROTO_E_CRC);
    c.n = 3;
    len = enc_cmd(&c, b);
    assert_int_equal(hpfc_jproto_robot_rx(&r, &same_addr, b, len, NULL), HPFC_JPROTO_E_N_MISMATCH);
    assert_false(r.pinned);
    /* the handshake from a: refused as of the future, but a is the session's controller */
    c = hello_cmd(0, 0);
    len = enc_cmd(&c, b);
    assert_int_equal(hpfc_jproto_robot_rx(&r, &a, b, len, &out), HPFC_JPROTO_R_FUTURE);
    assert_cmd_eq(&out, &c);
    assert_true(r.pinned);
    assert_false(r.pin_fixed);
    assert_true(r.peer.addr == lo && r.peer.port == 4000);
    assert_int_equal(hpfc_jproto_robot_begin_cycle(&r), 0);
    /* the same address from another port, another address from the same port: a fresh
     * command, a stop request, 1e300 rad/s, garbage. Not one is looked at. */
    memcpy(&before, &r, sizeof r);
    for (k = 0; k < 2; ++k) {
        c = rcmd(0, 1, 0);
        assert_int_equal(hpfc_jproto_robot_rx(&r, others[k], b, enc_cmd(&c, b), NULL),
                         HPFC_JPROTO_R_FOREIGN);
        c = rcmd(0, 2, HPFC_JPROTO_CF_STOP);
        assert_int_equal(hpfc_jproto_robot_rx(&r, others[k], b, enc_cmd(&c, b), NULL),
                         HPFC_JPROTO_R_FOREIGN);
        c = rcmd(0, 3, 0);
        c.v[0] = 1e300;
        assert_int_equal(hpfc_jproto_robot_rx(&r, others[k], b, enc_cmd(&c, b), NULL),
                         HPFC_JPROTO_R_FOREIGN);
        assert_int_equal(hpfc_jproto_robot_rx(&r, others[k], b, 3, NULL), HPFC_JPROTO_R_FOREIGN);
    }
    assert_memory_equal(&before, &r, sizeof r);
    /* the controller's own command is followed */
    c = rcmd(0, 1, 0);
    assert_int_equal(hpfc_jproto_robot_rx(&r, &a, b, enc_cmd(&c, b), NULL), HPFC_JPROTO_OK);
    assert_true(hpfc_jproto_robot_following(&r));
    /* a restart keeps the controller */
    hpfc_jproto_robot_restart(&r);
    assert_true(r.pinned);
    assert_int_equal(hpfc_jproto_robot_source(&r, &same_addr), HPFC_JPROTO_R_FOREIGN);
    /* ending the session releases it: a new controller's handshake pins it, the old
     * one is foreign from then on */
    c = rcmd(0, 2, HPFC_JPROTO_CF_STOP);
    assert_int_equal(hpfc_jproto_robot_rx(&r, &a, b, enc_cmd(&c, b), NULL), HPFC_JPROTO_OK);
    assert_true(r.stopped);
    hpfc_jproto_robot_end_session(&r);
    assert_false(r.pinned || r.stopped || r.armed);
    c = hello_cmd(0, 0);
    assert_int_equal(hpfc_jproto_robot_rx(&r, &same_addr, b, enc_cmd(&c, b), NULL),
                     HPFC_JPROTO_R_FUTURE);
    assert_true(r.pinned && r.peer.port == 4001);
    c = rcmd(0, 9, 0);
    assert_int_equal(hpfc_jproto_robot_rx(&r, &a, b, enc_cmd(&c, b), NULL), HPFC_JPROTO_R_FOREIGN);
    /* a configured controller: pinned before any datagram, and a session end keeps it */
    assert_int_equal(hpfc_jproto_robot_init(&r, 2, 2, 20, 0), HPFC_JPROTO_OK);
    hpfc_jproto_robot_set_peer(&r, &a);
    assert_true(r.pinned && r.pin_fixed);
    c = hello_cmd(0, 0);
    assert_int_equal(hpfc_jproto_robot_rx(&r, &same_port, b, enc_cmd(&c, b), NULL),
                     HPFC_JPROTO_R_FOREIGN);
    hpfc_jproto_robot_end_session(&r);
    assert_true(r.pinned && r.peer.addr == lo && r.peer.port == 4000);
    hpfc_jproto_robot_set_peer(&r, NULL);
    assert_false(r.pinned || r.pin_fixed);
}

/* Issue 12: hpfc-plant obeyed 1e300 rad/s. With the arm's limits set, a command beyond
 * them is refused and stops the robot side (as KUKA RSI and Franka do), a NaN too; at
 * the limit, within the tolerance, it is followed. */
static void test_robot_limits(void **st)
{
    hpfc_jproto_robot r;
    hpfc_jproto_limits L, bad;
    hpfc_jproto_cmd c;
    const double q[2] = {0.5, -1.9};
    int j = 99;
    (void)st;
    memset(&L, 0, sizeof L);
    L.v_max[0] = 1.0;
    L.v_max[1] = 2.0;
    L.q_min[0] = -1.0;
    L.q_max[0] = 1.0;
    L.q_min[1] = -2.0;
    L.q_max[1] = 2.0;
    L.cycle_s = 0.004;
    assert_int_equal(hpfc_jproto_robot_init(&r, 2, 2, 20, 0), HPFC_JPROTO_OK);
    assert_int_equal(hpfc_jproto_robot_begin_cycle(&r), 0);
    /* no limits set: nothing is checked (a robot side that knows none) */
    c = rcmd(0, 1, 0);
    c.v[0] = 1e300;
    assert_int_equal(hpfc_jproto_robot_within(&r, &c, &j), HPFC_JPROTO_OK);
    assert_int_equal(j, -1);
    /* limits that make no sense are refused */
    bad = L;
    bad.v_max[1] = -1.0;
    assert_int_equal(hpfc_jproto_robot_set_limits(&r, &bad), HPFC_JPROTO_E_ARG);
    bad = L;
    bad.q_min[0] = 2.0;
    assert_int_equal(hpfc_jproto_robot_set_limits(&r, &bad), HPFC_JPROTO_E_ARG);
    bad = L;
    bad.cycle_s = NAN;
    assert_int_equal(hpfc_jproto_robot_set_limits(&r, &bad), HPFC_JPROTO_E_ARG);
    bad = L;
    bad.q_max[6] = INFINITY;
    assert_int_equal(hpfc_jproto_robot_set_limits(&r, &bad), HPFC_JPROTO_E_ARG);
    assert_int_equal(hpfc_jproto_robot_set_limits(NULL, &L), HPFC_JPROTO_E_ARG);
    assert_false(r.limited);
    assert_int_equal(hpfc_jproto_robot_set_limits(&r, &L), HPFC_JPROTO_OK);
    /* at the limit, and past it by less than the tolerance: followed */
    c = rcmd(0, 1, 0);
    c.v[0] = 1.0;
    c.v[1] = -2.0 * (1.0 + 0.5e-6);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_OK);
    assert_true(hpfc_jproto_robot_following(&r));
    /* past it: refused, and the robot side stops; the link is alive (missed 0) */
    c = rcmd(0, 2, 0);
    c.v[1] = 2.0 * (1.0 + 2e-6);
    assert_int_equal(hpfc_jproto_robot_within(&r, &c, &j), HPFC_JPROTO_R_LIMIT);
    assert_int_equal(j, 1);
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_R_LIMIT);
    assert_true(r.stopped);
    assert_int_equal(r.reason, HPFC_JPROTO_STOP_LIMIT);
    assert_int_equal(r.missed, 0);
    assert_false(hpfc_jproto_robot_following(&r));
    /* the 1e300 and a NaN (the decoder refuses NaN first; the check as well) */
    hpfc_jproto_robot_restart(&r);
    c = rcmd(0, 3, 0);
    c.v[0] = 1e300;
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_R_LIMIT);
    assert_int_equal(r.reason, HPFC_JPROTO_STOP_LIMIT);
    c.v[0] = NAN;
    assert_int_equal(hpfc_jproto_robot_within(&r, &c, &j), HPFC_JPROTO_R_LIMIT);
    assert_int_equal(j, 0);
    /* a stop request beyond the limits stops for the request */
    hpfc_jproto_robot_restart(&r);
    c = rcmd(0, 4, HPFC_JPROTO_CF_STOP);
    c.v[0] = -5.0;
    assert_int_equal(hpfc_jproto_robot_accept(&r, &c), HPFC_JPROTO_R_LIMIT);
    assert_int_equal(r.reason, HPFC_JPROTO_STOP_REQUEST);
    /* position commands: not before a state's positions are known; then within the
     * range and within v_max cycle_s max_age (1 + tol) of them */
    c = rcmd(0, 5, HPFC_JPROTO_CF_POSITION);
    c.v[0] = 0.5;
    c.v[1] = -1.9;
    assert_int_equal(hpfc_jproto_robot_within(&r, &c, &j), HPFC_JPROTO_R_LIMIT);
    hpfc_jproto_robot_note_q(&r, q);
    assert_int_equal(hpfc_jproto_robot_within(&r, &c, &j), HPFC_JPROTO_OK);
    c.v[0] = 0.5 + 0.008;                 /* 1 rad/s, 4 ms, 2 cycles */
    c.v[1] = -1.9 - 0.016 * (1.0 + 0.5e-6);
    assert_int_equal(hpfc_jproto_robot_within(&r, &c, &j), HPFC_JPROTO_OK);
    c.v[0] = 0.5 - 0.008 * (1.0 + 2e-6);
    assert_int_equal(hpfc_jproto_robot_within(&r, &c, &j), HPFC_JPROTO_R_LIMIT);
    assert_int_equal(j, 0);
    /* the range alone (no step check without cycle_s) */
    L.cycle_s = 0.0;
    assert_int_equal(hpfc_jproto_robot_set_limits(&r, &L), HPFC_JPROTO_OK);
    c.v[0] = 1.0 + 0.5e-6;
    c.v[1] = -2.0;
    assert_int_equal(hpfc_jproto_robot_within(&r, &c, &j), HPFC_JPROTO_OK);
    c.v[1] = -2.0 - 2e-6;
    assert_int_equal(hpfc_jproto_robot_within(&r, &c, &j), HPFC_JPROTO_R_LIMIT);
    assert_int_equal(j, 1);
    /* a joint whose numbers say "unchecked": v_max 0, q_min == q_max */
    L.v_max[1] = 0.0;
    L.q_min[1] = L.q_max[1] = 0.0;
    assert_int_equal(hpfc_jproto_robot_set_limits(&r, &L), HPFC_JPROTO_OK);
    assert_int_equal(hpfc_jproto_robot_within(&r, &c, &j), HPFC_JPROTO_OK);
    c = rcmd(0, 6, 0);
    c.v[1] = 1e300;
    assert_int_equal(hpfc_jproto_robot_within(&r, &c, &j), HPFC_JPROTO_OK);
    /* NULL clears them */
    assert_int_equal(hpfc_jproto_robot_set_limits(&r, NULL), HPFC_JPROTO_OK);
    c.v[0] = 1e300;
    assert_int_equal(hpfc_jproto_robot_within(&r, &c, &j), HPFC_JPROTO_OK);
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

static uint16_t local_port(int fd)
{
    uint16_t port = loopback_port(fd);
    assert_true(port != 0);
    return port;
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
    int i, k, reason = -1, third;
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
    assert_true(hpfc_jproto_server_peer(&g.srv, NULL));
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

    /* Garbage to the robot side: random bytes, an empty datagram, a command for 3
     * joints, a state. From a third socket all four are foreign (not even decoded),
     * from the controller's own all four rejected; the peer stays the controller. */
    third = socket(AF_INET, SOCK_DGRAM, 0);
    assert_true(third >= 0);
    memset(&to, 0, sizeof to);
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(hpfc_jproto_server_port(&g.srv));
    rej = g.srv.stats.rejected;
    for (i = 0; i < (int)sizeof junk; ++i) junk[i] = (uint8_t)rng_u64(&r);
    for (k = 0; k < 2; ++k) {
        int fd = k == 0 ? third : g.cli.fd;
        hpfc_jproto_cmd c3 = rcmd(hpfc_jproto_server_cycle(&g.srv), 1, 0);
        uint8_t m[HPFC_JPROTO_CMD_MAX_LEN];
        c3.n = 3;
        assert_int_equal(hpfc_jproto_encode_cmd(&c3, m, sizeof m, &len), HPFC_JPROTO_OK);
        assert_true(sendto(fd, junk, 40, 0, (struct sockaddr *)&to, sizeof to) == 40);
        assert_true(sendto(fd, junk, 0, 0, (struct sockaddr *)&to, sizeof to) == 0);
        assert_true(sendto(fd, m, len, 0, (struct sockaddr *)&to, sizeof to) == (ssize_t)len);
        assert_true(sendto(fd, STATE_N2, sizeof STATE_N2, 0, (struct sockaddr *)&to,
                           sizeof to) == (ssize_t)sizeof STATE_N2);
        if (k == 0) {
            server_until(&g, &g.srv.stats.foreign, 4);
            assert_int_equal(g.srv.stats.rejected, rej);
        } else {
            server_until(&g, &g.srv.stats.rejected, rej + 4);
            assert_int_equal(g.srv.last_reject, HPFC_JPROTO_E_TYPE);
        }
    }
    assert_int_equal(g.srv.stats.foreign, 4);
    assert_int_equal(g.srv.stats.accepted, 2000 - dropped);
    assert_int_equal(ntohs(g.srv.peer.sin_port), hpfc_jproto_client_local_port(&g.cli));
    assert_int_equal(ntohs(g.srv.last_foreign.sin_port), local_port(third));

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

/* A server on a free loopback port (sc: its configuration but for port and n, which
 * this sets) and a controller talking to it from 127.0.0.1:cli_port (0: any). */
static void rig_open(loop_rig *g, hpfc_jproto_server_config *sc, uint16_t cli_port)
{
    hpfc_jproto_client_config cc;
    memset(g, 0, sizeof *g);
    sc->port = 0;
    sc->n = LN;
    assert_int_equal(hpfc_jproto_server_open(&g->srv, sc), HPFC_PORT_OK);
    hpfc_jproto_client_config_default(&cc);
    cc.local_addr = "127.0.0.1";
    cc.local_port = cli_port;
    cc.robot_addr = "127.0.0.1";
    cc.robot_port = hpfc_jproto_server_port(&g->srv);
    cc.n = LN;
    cc.now_ns = test_clock;
    cc.stats = &g->ps;
    assert_int_equal(hpfc_jproto_client_open(&g->cli, &cc), HPFC_PORT_OK);
}

static void rig_close(loop_rig *g)
{
    hpfc_jproto_client_close(&g->cli);
    hpfc_jproto_server_close(&g->srv);
}

/* The controller makes itself known; the server pins it. */
static void rig_hello(loop_rig *g)
{
    struct sockaddr_in p;
    assert_int_equal(hpfc_jproto_client_hello(&g->cli), HPFC_PORT_OK);
    assert_true(readable(g->srv.fd, 1000));
    assert_int_equal(hpfc_jproto_server_poll(&g->srv), HPFC_PORT_NO_DATA);
    assert_true(hpfc_jproto_server_peer(&g->srv, &p));
    assert_int_equal(ntohs(p.sin_port), hpfc_jproto_client_local_port(&g->cli));
}

/* A socket of another process on 127.0.0.1, any port. */
static int intruder(void)
{
    int fd = loopback_udp();
    assert_true(fd >= 0);
    return fd;
}

/* Sends a command for LN joints, velocity v on joint 0, to the server. */
static void send_as(int fd, const loop_rig *g, uint32_t echo, uint32_t seq, uint8_t flags,
                    double v)
{
    struct sockaddr_in to;
    hpfc_jproto_cmd c;
    uint8_t b[HPFC_JPROTO_CMD_MAX_LEN];
    size_t len;
    memset(&c, 0, sizeof c);
    c.n = LN;
    c.flags = flags;
    c.echo_cycle = echo;
    c.seq = seq;
    c.v[0] = v;
    len = enc_cmd(&c, b);
    memset(&to, 0, sizeof to);
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(hpfc_jproto_server_port(&g->srv));
    assert_true(sendto(fd, b, len, 0, (struct sockaddr *)&to, sizeof to) == (ssize_t)len);
}

/* Issue 12, the takeover: a second process on the host sends what hpfc-plant obeyed
 * before (a handshake, fresh commands at 1e300 rad/s, a stop request) while the
 * controller runs. None of it is decoded, followed or answered; it is counted and its
 * source remembered. Only a session end on the robot side lets another controller in. */
static void test_server_hijack(void **st)
{
    static loop_rig g;
    hpfc_jproto_server_config sc;
    hpfc_jproto_active_cmd a, b;
    struct sockaddr_in p;
    uint64_t acc;
    uint32_t cyc;
    int evil, i;
    (void)st;
    hpfc_jproto_server_config_default(&sc);
    rig_open(&g, &sc, 0);
    rig_hello(&g);
    for (i = 0; i < 5; ++i) (void)run_cycle(&g, 1, 0);
    hpfc_jproto_server_command(&g.srv, &a);
    acc = g.srv.stats.accepted;

    evil = intruder();
    cyc = hpfc_jproto_server_cycle(&g.srv);
    send_as(evil, &g, cyc + 0x80000000u, 0, 0, 0.0);
    send_as(evil, &g, cyc, 1000, 0, 1e300);
    send_as(evil, &g, cyc, 1001, HPFC_JPROTO_CF_STOP, 0.0);
    server_until(&g, &g.srv.stats.foreign, 3);
    assert_int_equal(g.srv.stats.accepted, acc);
    assert_int_equal(g.srv.stats.rejected + g.srv.stats.stale + g.srv.stats.future, 1);
    assert_false(hpfc_jproto_server_stopped(&g.srv, NULL));
    hpfc_jproto_server_command(&g.srv, &b);
    assert_memory_equal(&a, &b, sizeof a);            /* still the controller's command */
    assert_int_equal(ntohs(g.srv.last_foreign.sin_port), local_port(evil));
    /* the states go on to the controller alone */
    for (i = 0; i < 5; ++i) (void)run_cycle(&g, 1, 0);
    assert_false(readable(evil, 20));
    assert_true(hpfc_jproto_server_peer(&g.srv, &p));
    assert_int_equal(ntohs(p.sin_port), hpfc_jproto_client_local_port(&g.cli));

    /* A restart keeps the controller; a session end releases it: no state goes out
     * until a handshake, and the first one (here the other process's) pins its sender. */
    hpfc_jproto_server_restart(&g.srv);
    assert_true(hpfc_jproto_server_peer(&g.srv, NULL));
    hpfc_jproto_server_end_session(&g.srv);
    assert_false(hpfc_jproto_server_peer(&g.srv, NULL));
    {
        double q[LN], qd[LN];
        fill_q(0, q, qd);
        assert_int_equal(hpfc_jproto_server_send_state(&g.srv, q, qd, 0x3Fu, 0u, 0u),
                         HPFC_PORT_NO_DATA);
        send_as(evil, &g, hpfc_jproto_server_cycle(&g.srv) + 0x80000000u, 2000, 0, 0.0);
        assert_true(readable(g.srv.fd, 1000));
        assert_int_equal(hpfc_jproto_server_poll(&g.srv), HPFC_PORT_NO_DATA);
        assert_true(hpfc_jproto_server_peer(&g.srv, &p));
        assert_int_equal(ntohs(p.sin_port), local_port(evil));
        assert_int_equal(hpfc_jproto_server_send_state(&g.srv, q, qd, 0x3Fu, 0u, 0u),
                         HPFC_PORT_OK);
        assert_true(readable(evil, 1000));
    }
    assert_int_equal(hpfc_jproto_client_hello(&g.cli), HPFC_PORT_OK);
    server_until(&g, &g.srv.stats.foreign, 4);
    close(evil);
    rig_close(&g);
}

/* A configured controller: states go to it before any command, nobody else is
 * listened to, and a session end keeps it. */
static void test_server_configured_peer(void **st)
{
    static loop_rig g;
    hpfc_jproto_server_config sc;
    hpfc_jproto_server bad;
    hpfc_port_joints j;
    struct sockaddr_in p;
    uint16_t port;
    double q[LN], qd[LN];
    int evil;
    (void)st;
    evil = intruder();                  /* a free port for the controller: take it, free it */
    port = local_port(evil);
    close(evil);
    hpfc_jproto_server_config_default(&sc);
    sc.peer_addr = "127.0.0.1";
    sc.peer_port = port;
    rig_open(&g, &sc, port);
    assert_true(hpfc_jproto_server_peer(&g.srv, &p));
    fill_q(1, q, qd);
    assert_int_equal(hpfc_jproto_server_send_state(&g.srv, q, qd, 0x3Fu, 0u, 0u), HPFC_PORT_OK);
    assert_int_equal(hpfc_jproto_client_wait(&g.cli, &j, WAIT_NS), HPFC_PORT_OK);
    evil = intruder();
    send_as(evil, &g, 0x80000000u, 0, 0, 0.0);
    server_until(&g, &g.srv.stats.foreign, 1);
    hpfc_jproto_server_end_session(&g.srv);
    assert_true(hpfc_jproto_server_peer(&g.srv, &p));
    assert_int_equal(ntohs(p.sin_port), port);
    assert_int_equal(hpfc_jproto_server_send_state(&g.srv, q, qd, 0x3Fu, 0u, 0u), HPFC_PORT_OK);
    assert_int_equal(hpfc_jproto_client_wait(&g.cli, &j, WAIT_NS), HPFC_PORT_OK);
    assert_false(readable(evil, 20));
    close(evil);
    rig_close(&g);
    /* a peer without a port, and limits that make no sense, are refused */
    sc.peer_port = 0;
    assert_int_equal(hpfc_jproto_server_open(&bad, &sc), HPFC_PORT_E_ARG);
    hpfc_jproto_server_config_default(&sc);
    sc.n = LN;
    sc.limits.v_max[0] = NAN;
    assert_int_equal(hpfc_jproto_server_open(&bad, &sc), HPFC_PORT_E_ARG);
}

/* Issue 12: after 1e300 rad/s hpfc-plant went mute. With the arm's limits the command
 * is refused and counted, the robot side stops, and its states go on, flagged stopped. */
static void test_server_over_limit(void **st)
{
    static loop_rig g;
    hpfc_jproto_server_config sc;
    hpfc_jproto_active_cmd a;
    hpfc_jproto_state s;
    hpfc_port_cmd c;
    int i, reason = 0;
    (void)st;
    hpfc_jproto_server_config_default(&sc);
    for (i = 0; i < LN; ++i) {
        sc.limits.v_max[i] = 1.0;
        sc.limits.q_min[i] = -3.0;
        sc.limits.q_max[i] = 3.0;
    }
    sc.limits.cycle_s = 0.004;
    rig_open(&g, &sc, 0);
    rig_hello(&g);
    for (i = 0; i < 3; ++i) (void)run_cycle(&g, 1, 0);
    memset(&c, 0, sizeof c);
    c.kind = HPFC_CMD_VELOCITY;
    c.n = LN;
    c.v[2] = 1e300;
    assert_int_equal(hpfc_jproto_client_send(&g.cli, &c), HPFC_PORT_OK);
    server_until(&g, &g.srv.stats.over_limit, 1);
    assert_int_equal(g.srv.stats.accepted, 3);
    assert_int_equal(hpfc_jproto_server_stopped(&g.srv, &reason), 1);
    assert_int_equal(reason, HPFC_JPROTO_STOP_LIMIT);
    assert_int_equal(g.srv.stats.stops, 1);
    assert_int_equal(g.srv.last_reject, HPFC_JPROTO_R_LIMIT);
    assert_int_equal(g.srv.limit_joint, 2);
    assert_true(g.srv.limit_value == 1e300);
    hpfc_jproto_server_command(&g.srv, &a);
    assert_int_equal(a.mode, HPFC_JPROTO_MODE_HOLD);
    for (i = 0; i < 3; ++i) {
        s = run_cycle(&g, 0, 0);
        assert_int_equal(s.flags, HPFC_JPROTO_SF_STOPPED);
    }
    /* a position command beyond one cycle's reach is refused the same way */
    hpfc_jproto_server_restart(&g.srv);
    s = run_cycle(&g, 1, 0);
    c.kind = HPFC_CMD_POSITION;
    for (i = 0; i < LN; ++i) c.v[i] = s.q[i];
    c.v[1] += 0.5;
    assert_int_equal(hpfc_jproto_client_send(&g.cli, &c), HPFC_PORT_OK);
    server_until(&g, &g.srv.stats.over_limit, 2);
    assert_int_equal(g.srv.limit_joint, 1);
    assert_int_equal(hpfc_jproto_server_stopped(&g.srv, &reason), 1);
    rig_close(&g);
}

/* A state the robot side cannot encode (the plant diverged) is a fault: it stops at
 * once, the cycle does not end, and the next finite state goes out flagged stopped. */
static void test_server_nonfinite_state(void **st)
{
    static loop_rig g;
    hpfc_jproto_server_config sc;
    hpfc_port_joints j;
    double q[LN], qd[LN];
    uint32_t cyc;
    int reason = 0;
    (void)st;
    hpfc_jproto_server_config_default(&sc);
    rig_open(&g, &sc, 0);
    rig_hello(&g);
    (void)run_cycle(&g, 1, 0);
    (void)run_cycle(&g, 1, 0);
    cyc = hpfc_jproto_server_cycle(&g.srv);
    fill_q(9, q, qd);
    q[3] = NAN;
    assert_int_equal(hpfc_jproto_server_send_state(&g.srv, q, qd, 0x3Fu, 0u, 0u), HPFC_PORT_E_ARG);
    assert_int_equal(g.srv.stats.bad_states, 1);
    assert_int_equal(hpfc_jproto_server_stopped(&g.srv, &reason), 1);
    assert_int_equal(reason, HPFC_JPROTO_STOP_FAULT);
    assert_int_equal(hpfc_jproto_server_cycle(&g.srv), cyc);
    assert_false(readable(g.cli.fd, 20));
    q[3] = 0.0;
    qd[0] = INFINITY;
    assert_int_equal(hpfc_jproto_server_send_state(&g.srv, q, qd, 0x3Fu, 0u, 0u), HPFC_PORT_E_ARG);
    qd[0] = 0.0;
    assert_int_equal(hpfc_jproto_server_send_state(&g.srv, q, qd, 0x3Fu, 0x3Fu, 0u), HPFC_PORT_OK);
    assert_int_equal(hpfc_jproto_client_wait(&g.cli, &j, WAIT_NS), HPFC_PORT_OK);
    assert_int_equal(j.seq, cyc + 1u);
    assert_int_equal(j.fault_mask, 0x3Fu);
    assert_int_equal(hpfc_jproto_client_state(&g.cli)->flags, HPFC_JPROTO_SF_STOPPED);
    assert_int_equal(g.srv.stats.bad_states, 2);
    assert_int_equal(g.srv.stats.stops, 1);
    rig_close(&g);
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
        cmocka_unit_test(test_robot_pin),
        cmocka_unit_test(test_robot_limits),
        cmocka_unit_test(test_loopback),
        cmocka_unit_test(test_server_hijack),
        cmocka_unit_test(test_server_configured_peer),
        cmocka_unit_test(test_server_over_limit),
        cmocka_unit_test(test_server_nonfinite_state),
        cmocka_unit_test(test_client_wait_timeout),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
