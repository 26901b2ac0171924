/* Writes the generated seeds of tests/fuzz/corpus/ (make fuzz-corpus): protocol
 * messages made by the library's own encoders, wrapped in each harness's input layout
 * (see the comment at the top of each fuzz_*.c), and small edge-case text files. The
 * real files (sim/scenarios/, tests/data/) are seeds by themselves and are not copied.
 * Deterministic: the same files every run. Usage: gen_corpus OUTDIR */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cia402.h"
#include "jproto.h"
#include "rdt.h"

static const char *outdir;
static int n_written;

/* ---- a byte buffer ---- */

typedef struct {
    uint8_t b[8192];
    size_t n;
} buf;

static void b_u8(buf *o, unsigned v)
{
    if (o->n < sizeof o->b) o->b[o->n++] = (uint8_t)v;
}

static void b_u16(buf *o, unsigned v)
{
    b_u8(o, v & 0xFFu);
    b_u8(o, (v >> 8) & 0xFFu);
}

static void b_u32(buf *o, uint32_t v)
{
    b_u16(o, v & 0xFFFFu);
    b_u16(o, v >> 16);
}

static void b_f64(buf *o, double d)
{
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    b_u32(o, (uint32_t)u);
    b_u32(o, (uint32_t)(u >> 32));
}

static void b_mem(buf *o, const void *p, size_t n)
{
    const uint8_t *s = (const uint8_t *)p;
    size_t i;
    for (i = 0; i < n; ++i) b_u8(o, s[i]);
}

static void save(const char *harness, const char *name, const void *data, size_t n)
{
    char path[512];
    FILE *fp;
    snprintf(path, sizeof path, "%s/%s/gen-%s", outdir, harness, name);
    fp = fopen(path, "wb");
    if (!fp || (n && fwrite(data, 1, n, fp) != n) || fclose(fp) != 0) {
        fprintf(stderr, "gen_corpus: cannot write %s\n", path);
        exit(1);
    }
    n_written++;
}

static void save_buf(const char *harness, const char *name, const buf *o)
{
    save(harness, name, o->b, o->n);
}

static void save_text(const char *harness, const char *name, const char *text)
{
    save(harness, name, text, strlen(text));
}

/* ---- RDT: [ctl][datagram] ---- */

static void gen_rdt(void)
{
    static const uint16_t cmds[6] = {0x0000, 0x0002, 0x0003, 0x0004, 0x0041, 0x0042};
    static const char *const names[6] = {"req-stop", "req-realtime", "req-buffered",
                                         "req-multiunit", "req-reset-latch", "req-bias"};
    hpfc_rdt_record r;
    uint8_t rec[HPFC_RDT_RECORD_LEN], req[HPFC_RDT_REQUEST_LEN];
    buf o;
    int i, k;
    for (i = 0; i < 6; ++i) {
        memset(&o, 0, sizeof o);
        b_u8(&o, 0);
        (void)hpfc_rdt_encode_request(cmds[i], i == 2 ? 10u : 0u, req);
        b_mem(&o, req, sizeof req);
        save_buf("rdt", names[i], &o);
    }
    memset(&o, 0, sizeof o);
    b_u8(&o, 0);
    (void)hpfc_rdt_encode_request(0x0002, 0, req);
    req[0] = 0x43;                               /* header 0x4334 */
    b_mem(&o, req, sizeof req);
    save_buf("rdt", "req-bad-header", &o);
    /* Records: a healthy one, a faulted one with extreme counts. */
    memset(&r, 0, sizeof r);
    r.rdt_sequence = 1000;
    r.ft_sequence = 5000;
    for (k = 0; k < 6; ++k) r.counts[k] = (k - 3) * 1000000;
    hpfc_rdt_encode_record(&r, rec);
    memset(&o, 0, sizeof o);
    b_u8(&o, 1);
    b_mem(&o, rec, sizeof rec);
    save_buf("rdt", "record-healthy", &o);
    r.status = 0x80000000u;
    r.counts[0] = INT32_MIN;
    r.counts[5] = INT32_MAX;
    r.rdt_sequence = 0xFFFFFFFFu;
    hpfc_rdt_encode_record(&r, rec);
    memset(&o, 0, sizeof o);
    b_u8(&o, 1);
    b_mem(&o, rec, sizeof rec);
    save_buf("rdt", "record-fault-extremes", &o);
    memset(&o, 0, sizeof o);
    b_u8(&o, 1);
    b_mem(&o, rec, 35);
    save_buf("rdt", "record-short", &o);
    /* Buffered: 3 records with max 3 (fits) and max 2 (too long); 40 with max 40. */
    for (i = 0; i < 3; ++i) {
        int nrec = i == 2 ? 40 : 3;
        memset(&o, 0, sizeof o);
        b_u8(&o, i == 0 ? 3u : i == 1 ? 2u : 40u);
        for (k = 0; k < nrec; ++k) {
            r.rdt_sequence = 7u + (uint32_t)k;
            r.status = 0;
            hpfc_rdt_encode_record(&r, rec);
            b_mem(&o, rec, sizeof rec);
        }
        save_buf("rdt", i == 0 ? "buffered-3" : i == 1 ? "buffered-3-max-2" : "buffered-40", &o);
    }
    /* Scale and counts: Nano25-like counts per unit, then counts, index, a wrench. */
    memset(&o, 0, sizeof o);
    b_u8(&o, 0);
    b_f64(&o, 1000000.0);
    b_f64(&o, 1000000000.0 / 1000.0);
    for (k = 0; k < 6; ++k) b_u32(&o, ((uint32_t)k * 123457u) ^ (k & 1 ? 0x80000000u : 0u));
    b_u8(&o, 2);
    for (k = 0; k < 6; ++k) b_f64(&o, (double)(k - 2) * 12.5);
    save_buf("rdt", "scale-nano25", &o);
    memset(&o, 0, sizeof o);
    b_u8(&o, 0);
    b_f64(&o, 1e-300);
    b_f64(&o, 1e300);
    save_buf("rdt", "scale-extreme", &o);
    /* Tracker streams: deltas (+1 mostly, a gap, duplicates, a restart), and raw. */
    memset(&o, 0, sizeof o);
    b_u8(&o, 0xC0);
    b_u32(&o, 65536);
    b_u8(&o, 8);
    b_u32(&o, 0xFFFFFFF0u);                        /* wraps during the stream */
    for (k = 0; k < 40; ++k) {
        unsigned d = 129;                          /* +1 */
        if (k == 10) d = 128 + 5;                  /* gap of 4 */
        if (k == 15 || k == 16) d = 128;           /* duplicate */
        if (k == 20) d = 128 - 100;                /* back: old */
        b_u8(&o, d);
        b_u8(&o, 1);                               /* no reset */
    }
    save_buf("rdt", "seq-deltas", &o);
    memset(&o, 0, sizeof o);
    b_u8(&o, 0x80);
    b_u32(&o, 10);
    b_u8(&o, 3);
    b_u32(&o, 100);
    {
        static const uint32_t s[] = {100, 101, 5, 6, 7, 8, 200, 0x80000064u, 102, 103};
        for (k = 0; k < (int)(sizeof s / sizeof s[0]); ++k) {
            b_u32(&o, s[k]);
            b_u8(&o, k == 6 ? 0 : 1);              /* one reset */
        }
    }
    save_buf("rdt", "seq-raw-restart", &o);
    save("rdt", "empty", "", 0);
    save("rdt", "ctl-only", "\x00", 1);
}

/* ---- HPJ: [ctl][...] ---- */

static void jp_state(hpfc_jproto_state *s, int n)
{
    int i;
    memset(s, 0, sizeof *s);
    s->n = (uint8_t)n;
    s->cycle = 41;
    s->missed = 2;
    s->t_ns = 123456789012ull;
    for (i = 0; i < n; ++i) {
        s->q[i] = 0.1 * (i + 1) - 0.35;
        s->qd[i] = -0.01 * i;
    }
    s->enabled_mask = (1u << n) - 1u;
}

/* The head of a robot session (ctl, then run_robot's n - 1, max_age, max_missed, first
 * cycle), into an emptied o. */
static void jp_session(buf *o, unsigned ctl, unsigned n, unsigned age, unsigned missed,
                       uint32_t first)
{
    memset(o, 0, sizeof *o);
    b_u8(o, ctl);
    b_u8(o, n - 1u);
    b_u8(o, age);
    b_u8(o, missed);
    b_u32(o, first);
}

/* Op 2 of a robot session: a command built from the input, echoing the current cycle
 * minus back (op bit 6: plus one), seq + 1, n velocities; src for the server's intake. */
static void jp_cmd_op(buf *o, unsigned op, unsigned flags, unsigned back, const double *v, int n,
                      unsigned src)
{
    int i;
    b_u8(o, op);
    b_u8(o, flags);
    b_u8(o, back);
    b_u8(o, 2);
    for (i = 0; i < n; ++i) b_f64(o, v[i]);
    b_u8(o, src);
}

static void gen_jproto(void)
{
    hpfc_jproto_state s;
    hpfc_jproto_cmd c;
    uint8_t m[HPFC_JPROTO_STATE_MAX_LEN];
    size_t len = 0;
    buf o;
    int i, k;
    static const int ns[3] = {1, 6, 7};
    for (k = 0; k < 3; ++k) {
        jp_state(&s, ns[k]);
        if (k == 2) s.flags = HPFC_JPROTO_SF_STOPPED;
        (void)hpfc_jproto_encode_state(&s, m, sizeof m, &len);
        memset(&o, 0, sizeof o);
        b_u8(&o, (unsigned)ns[k]);             /* expect_n = n */
        b_mem(&o, m, len);
        save_buf("jproto", k == 0 ? "state-n1" : k == 1 ? "state-n6" : "state-n7-stopped", &o);
    }
    /* The n = 7 state with defects behind a recomputed CRC (ctl bit 3). */
    jp_state(&s, 7);
    for (k = 0; k < 5; ++k) {
        static const char *const names[5] = {"state-bad-flags", "state-reserved",
                                             "state-nan", "state-bad-crc", "state-n-mismatch"};
        (void)hpfc_jproto_encode_state(&s, m, sizeof m, &len);
        if (k == 0) m[7] = 0x81;
        if (k == 1) m[24 + 16 * 7 + 8] = 1;
        if (k == 2) {
            double nan = (double)NAN;
            memcpy(m + 24 + 8 * 3, &nan, 8);
        }
        if (k == 3) m[len - 1] ^= 0x40;
        memset(&o, 0, sizeof o);
        b_u8(&o, k == 4 ? 6u : k == 3 ? 7u : 0x08u | 7u);
        b_mem(&o, m, len);
        save_buf("jproto", names[k], &o);
    }
    memset(&c, 0, sizeof c);
    c.n = 7;
    c.flags = HPFC_JPROTO_CF_POSITION;
    c.echo_cycle = 41;
    c.seq = 9;
    for (i = 0; i < 7; ++i) c.v[i] = 0.5 - 0.1 * i;
    (void)hpfc_jproto_encode_cmd(&c, m, sizeof m, &len);
    memset(&o, 0, sizeof o);
    b_u8(&o, 0);
    b_mem(&o, m, len);
    save_buf("jproto", "cmd-n7-position", &o);
    c.n = 2;
    c.flags = HPFC_JPROTO_CF_STOP;
    (void)hpfc_jproto_encode_cmd(&c, m, sizeof m, &len);
    memset(&o, 0, sizeof o);
    b_u8(&o, 2);
    b_mem(&o, m, len);
    save_buf("jproto", "cmd-n2-stop", &o);
    memset(&o, 0, sizeof o);
    b_u8(&o, 0);
    b_mem(&o, m, 7);
    save_buf("jproto", "short", &o);
    memset(&o, 0, sizeof o);
    b_u8(&o, 0);
    b_mem(&o, "HPJ2\x01\x01\x01\x00", 8);
    save_buf("jproto", "bad-magic", &o);
    /* A robot session: n 6, max_age 2, max_missed 3, first cycle near the wrap; cycles,
     * fresh commands, a duplicate, a stale one, misses up to the stop, a restart. */
    jp_session(&o, 0x10, 6, 2, 3, 0xFFFFFFFEu);
    for (k = 0; k < 6; ++k) {
        b_u8(&o, 0);                              /* begin cycle */
        b_u8(&o, 2);                              /* command: op 2 */
        b_u8(&o, 0);                              /* flags */
        b_u8(&o, 0);                              /* echo = cycle */
        b_u8(&o, 2);                              /* seq + 1 */
        for (i = 0; i < 6; ++i) b_f64(&o, 0.01 * i);
    }
    b_u8(&o, 2); b_u8(&o, 0); b_u8(&o, 0); b_u8(&o, 1);        /* duplicate (seq + 0) */
    for (i = 0; i < 6; ++i) b_f64(&o, 0.0);
    b_u8(&o, 0);
    b_u8(&o, 2); b_u8(&o, 0); b_u8(&o, 5); b_u8(&o, 2);        /* stale echo */
    for (i = 0; i < 6; ++i) b_f64(&o, 0.0);
    for (k = 0; k < 5; ++k) b_u8(&o, 0);                      /* misses: stop */
    b_u8(&o, 7); b_u8(&o, 0); b_u32(&o, 0); b_u32(&o, 0);      /* check */
    b_u8(&o, 0x86);                                           /* restart */
    b_u8(&o, 0);
    b_u8(&o, 2); b_u8(&o, 2); b_u8(&o, 0); b_u8(&o, 2);        /* command with stop bit */
    for (i = 0; i < 6; ++i) b_f64(&o, 0.0);
    save_buf("jproto", "robot-session", &o);
    /* Raw datagrams into the robot (op 5 with CRC fixing, bit 7). */
    jp_session(&o, 0x10, 7, 0, 0, 41);
    b_u8(&o, 0);
    c.n = 7;
    c.flags = 0;
    c.echo_cycle = 41;
    c.seq = 1;
    (void)hpfc_jproto_encode_cmd(&c, m, sizeof m, &len);
    b_u8(&o, 0x85);
    b_u8(&o, (unsigned)len);
    b_mem(&o, m, len);
    save_buf("jproto", "robot-raw-cmd", &o);
    /* The server's intake (ctl bit 7): the first command pins source 0; sources 1 and
     * 2 (a stop request among them) are foreign; a session end lets source 1 in. */
    jp_session(&o, 0x90, 6, 2, 3, 0);
    b_u8(&o, 0);             /* set-up: learn the controller, no limits */
    {
        static const double z[6] = {0, 0, 0, 0, 0, 0};
        jp_cmd_op(&o, 0x42, 0, 0, z, 6, 0);   /* a handshake (future echo): pins 0 */
        b_u8(&o, 0);
        jp_cmd_op(&o, 2, 0, 0, z, 6, 1);      /* fresh, from 1: foreign */
        jp_cmd_op(&o, 2, HPFC_JPROTO_CF_STOP, 0, z, 6, 2);
        jp_cmd_op(&o, 2, 0, 0, z, 6, 0);      /* the controller's */
        b_u8(&o, 7); b_u8(&o, 0); b_u32(&o, 0); b_u32(&o, 0); b_u8(&o, 1);   /* check */
        b_u8(&o, 0xC6);                       /* session end */
        jp_cmd_op(&o, 0x42, 0, 0, z, 6, 1);   /* pins 1 */
        jp_cmd_op(&o, 2, 0, 0, z, 6, 0);      /* foreign now */
    }
    save_buf("jproto", "robot-pin", &o);
    /* The limits: a configured controller (0), v_max 1 rad/s, range +-1 rad, 4 ms;
     * within, beyond (a stop), a position step within and one beyond, a foreign one. */
    for (k = 0; k < 2; ++k) {
        static const double ok[2] = {0.5, -1.0}, fast[2] = {2.0, 0.0}, near[2] = {0.004, 0.0},
                            far[2] = {0.5, 0.0};
        jp_session(&o, 0x90, 2, 2, 20, 100);
        b_u8(&o, k == 0 ? 3u : 6u);   /* 6: limits with a NaN, refused */
        for (i = 0; i < 7; ++i) {
            b_u8(&o, 16);
            b_u8(&o, 32);
            b_u8(&o, 32);
        }
        b_u8(&o, 4);
        if (k == 1) b_u8(&o, 3);
        b_u8(&o, 0);
        b_u8(&o, 1);                  /* the state's positions: 0 */
        for (i = 0; i < 7; ++i) b_u8(&o, 0);
        jp_cmd_op(&o, 2, 0, 0, ok, 2, 0);
        jp_cmd_op(&o, 2, 0, 0, fast, 2, 0);
        b_u8(&o, 0x86);                                  /* restart */
        jp_cmd_op(&o, 2, HPFC_JPROTO_CF_POSITION, 0, near, 2, 0);
        jp_cmd_op(&o, 2, HPFC_JPROTO_CF_POSITION, 0, far, 2, 0);
        jp_cmd_op(&o, 2, 0, 0, ok, 2, 1);
        b_u8(&o, 0xC6);
        save_buf("jproto", k == 0 ? "robot-limits" : "robot-limits-refused", &o);
    }
    /* The controller's tracker: next, gap, duplicate, old, then a restarted counter. */
    memset(&o, 0, sizeof o);
    b_u8(&o, 0x20);
    b_u32(&o, 1000);
    {
        static const uint8_t d[] = {5, 5, 5, 8, 4, 0, 5, 5, 5, 5};
        for (k = 0; k < (int)sizeof d; ++k) b_u8(&o, d[k]);
        b_u8(&o, 0x80);
        b_u32(&o, 3);                              /* restarted: 3, 4, 5, 6 */
        for (k = 0; k < 4; ++k) b_u8(&o, 5);
    }
    save_buf("jproto", "tracker", &o);
}

/* ---- CiA 402: [set-up][ops] (fuzz_cia402.c: setup() and the op switch) ---- */

static void cia_setup(buf *o, int n, const uint8_t *drive_o, const uint8_t *emu_o,
                      const uint8_t *emu_t)
{
    int i;
    b_u8(o, (unsigned)(n - 1));
    b_u8(o, 0);
    for (i = 0; i < n; ++i) {
        b_u8(o, drive_o ? drive_o[i] : 0u);
        b_u8(o, 0);
    }
    for (i = 0; i < n; ++i) {
        b_u8(o, emu_o ? emu_o[i] : 0u);
        b_u8(o, emu_t ? emu_t[i] : 0u);
    }
}

static void cia_periods(buf *o, int k, unsigned mangle_op)
{
    int i;
    for (i = 0; i < k; ++i) {
        b_u8(o, 0x00);            /* a period */
        b_u8(o, mangle_op);       /* dt 1 ms, maybe damage */
        if (mangle_op & 0x80u) b_u8(o, (unsigned)(i * 37 + 1) & 0xFFu);
    }
}

static void gen_cia402(void)
{
    buf o;
    int i;
    /* 1 drive, CSV: enable, walk up, run with targets, quick stop, disable. */
    memset(&o, 0, sizeof o);
    cia_setup(&o, 1, NULL, NULL, NULL);
    b_u8(&o, 0x06);
    cia_periods(&o, 12, 0);
    for (i = 0; i < 5; ++i) {
        b_u8(&o, 0x88);
        b_u16(&o, 32768u + (unsigned)(i * 25));
        cia_periods(&o, 2, 0);
    }
    b_u8(&o, 0x07);
    cia_periods(&o, 4, 0);
    b_u8(&o, 0x87);
    cia_periods(&o, 4, 0);
    b_u8(&o, 0x06);
    cia_periods(&o, 12, 0);
    save_buf("cia402", "csv-enable-run-stop", &o);
    /* CSP with the 0x6060 SDO write, the drive commissioned in the other mode. */
    {
        const uint8_t d_o[1] = {0x03}, e_o[1] = {0x01};
        memset(&o, 0, sizeof o);
        cia_setup(&o, 1, d_o, e_o, NULL);
        b_u8(&o, 0x06);
        cia_periods(&o, 14, 0);
        b_u8(&o, 0x88);
        b_u16(&o, 32868u);
        cia_periods(&o, 6, 0);
        save_buf("cia402", "csp-sdo-mode", &o);
    }
    /* Three drives, group enable, port commands, a NaN in a command. */
    memset(&o, 0, sizeof o);
    cia_setup(&o, 3, NULL, NULL, NULL);
    b_u8(&o, 0x86);
    cia_periods(&o, 14, 0);
    b_u8(&o, 0x09);
    b_u8(&o, 0x00);                   /* velocity, n, finite */
    cia_periods(&o, 3, 0);
    b_u8(&o, 0x09);
    b_u8(&o, 0x08);                   /* values from the input */
    for (i = 0; i < HPFC_MAX_DOF; ++i) b_f64(&o, i == 1 ? (double)NAN : 0.25 * i);
    cia_periods(&o, 3, 0);
    b_u8(&o, 0x09);
    b_u8(&o, 0x04);                   /* stop */
    cia_periods(&o, 6, 0);
    save_buf("cia402", "group3-commands", &o);
    /* A drive fault while enabled, then a new enable request resets it. */
    memset(&o, 0, sizeof o);
    cia_setup(&o, 1, NULL, NULL, NULL);
    b_u8(&o, 0x06);
    cia_periods(&o, 12, 0);
    b_u8(&o, 0x0C);
    b_u16(&o, 0x2310);
    b_u8(&o, 0x01);
    cia_periods(&o, 6, 0);
    b_u8(&o, 0x06);
    cia_periods(&o, 16, 0);
    save_buf("cia402", "fault-and-reset", &o);
    /* A persistent fault at start: resets fail until the cause is cleared. */
    memset(&o, 0, sizeof o);
    cia_setup(&o, 1, NULL, NULL, NULL);
    b_u8(&o, 0x4C);
    b_u16(&o, 0x3210);
    b_u8(&o, 0x04);
    b_u8(&o, 0x06);
    cia_periods(&o, 8, 0);
    b_u8(&o, 0x8C);
    b_u16(&o, 0);
    cia_periods(&o, 14, 0);
    save_buf("cia402", "persistent-fault", &o);
    /* Enabled by someone else before this master: disable, then walk up. */
    memset(&o, 0, sizeof o);
    cia_setup(&o, 1, NULL, NULL, NULL);
    b_u8(&o, 0x0D);
    b_u8(&o, 4);                      /* 1 + 4 = operation enabled */
    b_u8(&o, 0x06);
    cia_periods(&o, 16, 0);
    save_buf("cia402", "enabled-by-someone-else", &o);
    /* A lossy, reordering bus and a quick-stop-hold drive. */
    {
        const uint8_t e_o[2] = {0x02, 0x02};
        memset(&o, 0, sizeof o);
        cia_setup(&o, 2, NULL, e_o, NULL);
        b_u8(&o, 0x86);
        cia_periods(&o, 30, 0x80);
        b_u8(&o, 0x07);
        cia_periods(&o, 8, 0xA0);
        save_buf("cia402", "lossy-bus", &o);
    }
    /* Silence: heartbeat and TPDO timeouts, big time jumps, a step back in time. */
    memset(&o, 0, sizeof o);
    cia_setup(&o, 1, NULL, NULL, NULL);
    b_u8(&o, 0x06);
    cia_periods(&o, 12, 0);
    b_u8(&o, 0x0E);
    b_u8(&o, 0x03);                   /* silent */
    for (i = 0; i < 4; ++i) {
        b_u8(&o, 0x00);
        b_u8(&o, 0x05);               /* 150 ms */
    }
    b_u8(&o, 0x0E);
    b_u8(&o, 0x01);                   /* talks again */
    b_u8(&o, 0x06);
    cia_periods(&o, 4, 0);
    b_u8(&o, 0x00);
    b_u8(&o, 0x87);                   /* back 5 ms */
    b_u8(&o, 0x01);
    b_u8(&o, 0x00);
    b_u8(&o, 0x06);                   /* 1.2 s */
    save_buf("cia402", "silence-and-time", &o);
    /* Frames injected straight into the master and the drive, failing sends. */
    memset(&o, 0, sizeof o);
    cia_setup(&o, 1, NULL, NULL, NULL);
    b_u8(&o, 0x06);
    cia_periods(&o, 3, 0);
    {
        /* input_frame(): the kind byte (k % 10 picks the service, 0x20: a length
         * byte follows), then 8 data bytes. */
        static const uint8_t frames[][10] = {
            {0x02, 0x33, 0x02, 0, 0, 0, 0, 0, 0},          /* TPDO1: switched on */
            {0x03, 0, 0, 0, 0, 0x09, 0, 0, 0},             /* TPDO2: mode 9 */
            {0x01, 0x10, 0x23, 0x01, 0, 0, 0, 0, 0},       /* EMCY 0x2310 */
            {0x08, 0x00, 0, 0, 0, 0, 0, 0, 0},             /* boot-up */
            {0x06, 0x80, 0x60, 0x60, 0x00, 0x30, 0, 9, 6}, /* SDO abort of 0x6060 */
            {0x20, 0x07, 0x33, 0x02, 0, 0, 0, 0, 0, 0},    /* TPDO1 of length 7 */
        };
        for (i = 0; i < (int)(sizeof frames / sizeof frames[0]); ++i) {
            b_u8(&o, 0x0A);
            b_mem(&o, frames[i], (size_t)((frames[i][0] & 0x20u) ? 10 : 9));
        }
        b_u8(&o, 0x0B);
        b_mem(&o, "\x00\x81\x00\x00\x00\x00\x00\x00\x00", 9); /* NMT reset, all nodes */
    }
    b_u8(&o, 0x0F);
    b_u8(&o, 0x01);                   /* sends fail */
    cia_periods(&o, 3, 0);
    b_u8(&o, 0x0F);
    b_u8(&o, 0x10);                   /* sends work, 80 us per frame */
    cia_periods(&o, 12, 0x20);
    save_buf("cia402", "injected-frames", &o);
}

/* ---- text seeds ---- */

static void gen_text(void)
{
    save_text("csv", "bom-crlf", "\xEF\xBB\xBFt,Fz,\"q0\"\r\n0.01, 1.5 ,-0\r\n0.02,\t2e3,+.5\r\n");
    save_text("csv", "numbers",
              "a,b,c,d,e,f,g,h\n1.,.5,4.9406564584124654e-324,1e308,1e309,-1e-400,0x1p3,nan\n"
              "inf,-Infinity,1e,1e+,+,-,.,1 2\n");
    save_text("csv", "quotes", "\"a\",\"\",\"x\"y\",\"\n");
    save_text("csv", "empty-cells", ",,\n\n,\n");
    save_text("csv", "nul", "t,Fz\n0.1,2\0\n");
    save_text("csv", "no-final-newline", "t\n1");
    save_text("params", "docs-example", "# test\neq_mode = sign   # standard SMC\n\nin_mode = pos\n");
    save_text("params", "vectors",
              "K_eq = 0.15, 0.15 0.15\nW_eq.z = 0.5\nq0 = 0 0.1 0.2 0.3 0.4 0.5 0.6\nq0.6 = 3.1\n"
              "track_mask = x|y| rz\nTs=0.02\n");
    save_text("params", "masks", "track_mask = 0x3f\n");
    save_text("params", "errors",
              "K_eq = 1 2\nq0.9 = 1\nTs = 0.02\nTs = 0.03\nnot a line\nwc_hz = nan\n");
    save_text("params", "modes", "eq_mode = super-twisting\nin_mode = tanhp\ntrack_mask = none\n");
    save_text("scenario", "raster-yaw",
              "[reference]\ntype = raster\nwidth = 0.2\nheight = 0.09\nspacing = 0.01\n"
              "yaw = initial\n[run]\nTs = 0.01\n[controller]\nTs = 0.02\neq = twisting\n");
    save_text("scenario", "waypoints",
              "[reference]\ntype = waypoints\npoint = 0.01 0\npoint = 0.02, 0.01\nspeed = 0.05\n"
              "[metrics]\nobstacle_area = 0.1 0.1 -0.1 -0.1\n[target]\nkey = 1 0 0 0.01 0 0 0\n"
              "key = 0.5 0 0 0 0 0 0\n");
    save_text("scenario", "obstacles",
              "[run]\nname = two obstacles\n[obstacle]\ncenter = 0.1 0 0\nsize = 0.05 0.05 0.05\n"
              "[obstacle]\nt_on = 2\nt_off = 3\nmu = 0.3\n");
    save_text("scenario", "errors", "key = 1\n[run]\nduration = -1\n");
    {
        /* Capacities: one waypoint, keyframe, obstacle past the limit; --set lines. */
        static char t[4096];
        size_t n = 0;
        int k;
        n += (size_t)snprintf(t + n, sizeof t - n, "[reference]\ntype=waypoints\n");
        for (k = 0; k < 257; ++k) n += (size_t)snprintf(t + n, sizeof t - n, "point=0 %d\n", k % 10);
        save_text("scenario", "too-many-points", t);
        n = (size_t)snprintf(t, sizeof t, "[target]\n");
        for (k = 0; k < 33; ++k) n += (size_t)snprintf(t + n, sizeof t - n, "key=%d 0 0 0 0 0 0\n", 33 - k);
        save_text("scenario", "too-many-keys", t);
        n = 0;
        for (k = 0; k < 9; ++k) n += (size_t)snprintf(t + n, sizeof t - n, "[obstacle]\nk=%d\n", 1000 + k);
        save_text("scenario", "too-many-obstacles", t);
    }
    save_text("scenario", "set-lines",
              "obstacle2.k = 5000\nobstacle.mu=0.1\nobstacle0.k=1\nrun.seed=4294967296\n"
              "noequals.x\nrun.seed=1.5\ncontroller.K_eq.z=0.2\nreference.yaw=11\n");
    save_text("scenario", "sensor-payload",
              "[sensor]\nnoise_F = 0.01\nresolution_T = 0.0001\nbias = 0 0 0 0 0 0\n"
              "range = 125 125 500 3 3 3\n[payload]\ncompensate = 1\nmass = 0.2\n"
              "com = 0 0 0.02\n[safety]\nFz_stop = 80\n");
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: gen_corpus OUTDIR (with OUTDIR/<harness>/ present)\n");
        return 2;
    }
    outdir = argv[1];
    gen_rdt();
    gen_jproto();
    gen_cia402();
    gen_text();
    printf("gen_corpus: %d files in %s\n", n_written, outdir);
    return 0;
}
