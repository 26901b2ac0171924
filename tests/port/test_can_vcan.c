/* The SocketCAN seam on a real kernel bus: a master group over one raw socket on vcan0 and
 * emulated drives over another, kernel filters and error mask in force. Skipped, and says
 * so plainly, where the kernel has no CAN (then only the failure path is checked). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <net/if.h>
#include <unistd.h>

#include "can_io.h"
#include "canopen.h"
#include "cia402.h"
#include "cia402_drive_emu.h"

#define MS 1000000ull
#define IFACE "vcan0"

static int created_vcan;

/* 1 when vcan0 is there and a raw CAN socket opens on it; tries to create it as root. */
static int have_vcan(char *why, size_t n)
{
    hpfc_can_io io;
    if (if_nametoindex(IFACE) == 0u && geteuid() == 0) {
        if (system("ip link add name " IFACE " type vcan 2>/dev/null && "
                   "ip link set dev " IFACE " up 2>/dev/null") == 0)
            created_vcan = 1;
    }
    if (if_nametoindex(IFACE) == 0u) {
        snprintf(why, n, "no " IFACE " (kernel without CAN)");
        return 0;
    }
    if (hpfc_can_socketcan_open(&io, IFACE) != HPFC_PORT_OK) {
        snprintf(why, n, IFACE " exists but: %s", io.err);
        return 0;
    }
    hpfc_can_close(&io);
    return 1;
}

static char skip_reason[160];
static int vcan_ok;

/* Always runs: without kernel CAN the open must fail cleanly, with the reason. */
static void test_socketcan_open_failure(void **st)
{
    hpfc_can_io io;
    struct can_frame f;
    (void)st;
    assert_int_equal(hpfc_can_socketcan_open(&io, "hpfc_nocan9"), HPFC_PORT_E_IO);
    assert_true(strlen(io.err) > 0u);
    print_message("open of a missing interface: %s\n", io.err);
    assert_int_equal(io.fd, -1);
    assert_int_equal(hpfc_can_recv(&io, &f, 0, NULL), HPFC_PORT_E_STATE);
    hpfc_can_close(&io);  /* harmless on a failed open */
}

/* The bus side for the drives: everything on the wire goes to each emulated drive. */
static void drives_serve(hpfc_can_io *bus, hpfc_cia402_emu *emu, int n, uint64_t now)
{
    struct can_frame f;
    int i, got_sync = 0, k;
    /* The master's frames of this period end with its SYNC; wait for it (bounded). */
    for (k = 0; k < 64 && !got_sync; ++k) {
        if (hpfc_can_recv(bus, &f, 20 * MS, NULL) != HPFC_PORT_OK) break;
        if (f.can_id == HPFC_CO_COB_SYNC) got_sync = 1;
        for (i = 0; i < n; ++i) (void)hpfc_cia402_emu_rx(&emu[i], &f, now);
    }
    assert_true(got_sync);
    for (i = 0; i < n; ++i) {
        hpfc_cia402_emu_tick(&emu[i], now);
        while (hpfc_cia402_emu_pop(&emu[i], &f))
            assert_int_equal(hpfc_can_send(bus, &f, 10 * MS), HPFC_PORT_OK);
    }
}

static void test_vcan_master_and_drives(void **st)
{
    const uint8_t node[2] = {21, 22};
    hpfc_can_io mio, dio;
    hpfc_cia402_group g;
    hpfc_cia402_group_cfg gc;
    hpfc_cia402_emu emu[2];
    hpfc_port_cmd c;
    hpfc_port_joints j;
    const char *bad = NULL;
    int i, k, enabled_at = -1;
    uint64_t foreign0;
    (void)st;
    if (!vcan_ok) {
        printf("SKIP: %s\n", skip_reason);
        skip();
    }
    assert_int_equal(hpfc_can_socketcan_open(&mio, IFACE), HPFC_PORT_OK);
    assert_int_equal(hpfc_can_socketcan_open(&dio, IFACE), HPFC_PORT_OK);
    memset(&gc, 0, sizeof gc);
    gc.n = 2;
    gc.tx_timeout_ns = 10 * MS;
    for (i = 0; i < 2; ++i) {
        hpfc_cia402_emu_cfg ec;
        hpfc_cia402_cfg_default(&gc.drive[i], node[i]);
        hpfc_cia402_emu_cfg_default(&ec, node[i]);
        assert_int_equal(hpfc_cia402_emu_init(&emu[i], &ec, hpfc_port_clock_ns()),
                         HPFC_PORT_OK);
    }
    /* Kernel filters (CAN_RAW_FILTER) and error mask (CAN_RAW_ERR_FILTER) on a real
     * socket. */
    assert_int_equal(hpfc_cia402_group_init(&g, &mio, &gc, &bad), HPFC_PORT_OK);
    assert_int_equal(mio.n_filters, 10);
    hpfc_cia402_group_enable(&g, hpfc_port_clock_ns());
    memset(&c, 0, sizeof c);
    c.kind = HPFC_CMD_VELOCITY;
    c.n = 2;
    c.v[0] = 0.5;
    c.v[1] = -0.25;
    for (k = 0; k < 300; ++k) {
        uint64_t now = hpfc_port_clock_ns();
        int rc;
        assert_int_equal(hpfc_cia402_group_cycle(&g, now), HPFC_PORT_OK);
        drives_serve(&dio, emu, 2, now);
        rc = hpfc_cia402_group_poll(&g, hpfc_port_clock_ns(), 20 * MS);
        hpfc_cia402_group_joints(&g, &j);
        assert_int_equal(j.fault_mask & ~3u, 0u);
        for (i = 0; i < 2; ++i) assert_int_not_equal(g.drive[i].step, HPFC_CIA402_M_FAULT);
        if (j.enabled_mask == 3u) {
            if (enabled_at < 0) enabled_at = k;
            assert_int_equal(rc, HPFC_PORT_OK);
            assert_int_equal(hpfc_cia402_group_command(&g, &c, now), HPFC_PORT_OK);
            for (i = 0; i < 2; ++i)  /* what the master reads is what the drive sent */
                assert_true(j.q[i] == hpfc_cia402_counts_to_rad(&g.drive[i].cfg,
                                                               (int32_t)lround(emu[i].pos)));
        }
    }
    print_message("vcan0: enabled after %d periods; q = %.4f, %.4f rad; rx %llu, tx %llu\n",
                  enabled_at, j.q[0], j.q[1], (unsigned long long)mio.stats.rx_frames,
                  (unsigned long long)mio.stats.tx_frames);
    assert_true(enabled_at >= 0 && enabled_at < 20);
    assert_true(fabs(j.qd[0] - 0.5) < 1e-5 && fabs(j.qd[1] + 0.25) < 1e-5);
    assert_true(j.q[0] > 0.0 && j.q[1] < 0.0);
    assert_int_equal(g.stats.rx_rejected, 0);
    /* The kernel drops other nodes' frames before they reach the master's socket. */
    foreign0 = g.stats.rx_foreign;
    {
        struct can_frame f;
        uint64_t rx0 = mio.stats.rx_frames;
        (void)hpfc_co_tpdo1_encode(&f, 9, 0x1237, 1);
        assert_int_equal(hpfc_can_send(&dio, &f, 10 * MS), HPFC_PORT_OK);
        f.can_id = (0x180u + node[0]) | CAN_EFF_FLAG;
        assert_int_equal(hpfc_can_send(&dio, &f, 10 * MS), HPFC_PORT_OK);
        assert_int_equal(hpfc_can_recv(&mio, &f, 20 * MS, NULL), HPFC_PORT_NO_DATA);
        assert_int_equal(mio.stats.rx_frames, rx0);
    }
    assert_int_equal(g.stats.rx_foreign, foreign0);
    hpfc_can_close(&mio);
    hpfc_can_close(&dio);
}

static int teardown_vcan(void **st)
{
    (void)st;
    if (created_vcan) {
        if (system("ip link del dev " IFACE " 2>/dev/null") != 0)
            printf("note: could not delete the " IFACE " this test created\n");
    }
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_socketcan_open_failure),
        cmocka_unit_test(test_vcan_master_and_drives),
    };
    vcan_ok = have_vcan(skip_reason, sizeof skip_reason);
    if (!vcan_ok) printf("SKIP: %s: the vcan0 test is skipped\n", skip_reason);
    return cmocka_run_group_tests(tests, NULL, teardown_vcan);
}
