/* The socketcan port over the socket-pair seam with seven emulated CiA 402 drives: the
 * enable phase, commanded velocities integrated by the drives and read back through the
 * contract, a drive fault surfacing as fault_mask, and the drives powered off at close. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "cia402_drive_emu.h"
#include "port_socketcan.h"

static uint64_t vclock = 1000000000u;
static uint64_t vnow(void) { return vclock; }

static hpfc_can_io a, b;
static hpfc_cia402_emu emu[7];

/* Everything the master sent reaches its drive; the drives' answers go back. */
static void service_drives(void)
{
    struct can_frame f;
    int i;
    while (hpfc_can_recv(&b, &f, 0, NULL) == HPFC_PORT_OK)
        for (i = 0; i < 7; ++i) (void)hpfc_cia402_emu_rx(&emu[i], &f, vclock);
    for (i = 0; i < 7; ++i) {
        hpfc_cia402_emu_tick(&emu[i], vclock);
        while (hpfc_cia402_emu_pop(&emu[i], &f)) (void)hpfc_can_send(&b, &f, 0);
    }
}

static void setup_port(hpfc_port *p, hpfc_port_socketcan *s)
{
    hpfc_port_socketcan_cfg cfg;
    int i;
    assert_int_equal(hpfc_can_pair_open(&a, &b), HPFC_PORT_OK);
    hpfc_port_socketcan_config_default(&cfg, 7);
    cfg.poll_timeout_ns = 200000u;
    for (i = 0; i < 7; ++i) {
        hpfc_cia402_emu_cfg ec;
        cfg.drives.drive[i].node = (uint8_t)(11 + i);
        cfg.drives.drive[i].counts_per_rad = 1e5;
        cfg.drives.drive[i].counts_per_rad_s = 1e5;
        hpfc_cia402_emu_cfg_default(&ec, (uint8_t)(11 + i));
        assert_int_equal(hpfc_cia402_emu_init(&emu[i], &ec, vclock), 0);
    }
    assert_int_equal(hpfc_port_socketcan_open(p, s, &cfg, &a, vnow), HPFC_PORT_OK);
}

static void test_enable_stream_fault(void **st)
{
    static hpfc_port p;
    static hpfc_port_socketcan s;
    hpfc_port_joints j;
    hpfc_port_cmd cmd;
    double q0[7];
    int k, i, r = HPFC_PORT_NO_DATA, cycles = 0;
    (void)st;
    setup_port(&p, &s);
    for (k = 0; k < 200 && r == HPFC_PORT_NO_DATA; ++k) {
        service_drives();
        r = hpfc_port_socketcan_enable_cycle(&p, vclock);
        vclock += 1000000u;
        cycles++;
    }
    assert_int_equal(r, HPFC_PORT_OK);
    print_message("7 drives enabled after %d periods\n", cycles);
    /* stream: 0.1 rad/s on every joint for 500 periods of 1 ms */
    memset(&cmd, 0, sizeof cmd);
    cmd.kind = HPFC_CMD_VELOCITY;
    cmd.n = 7;
    for (i = 0; i < 7; ++i) cmd.v[i] = 0.1 * (i + 1) * (i % 2 ? -1 : 1);
    service_drives();
    (void)p.ops->read_joints(&p, &j, 0);
    for (i = 0; i < 7; ++i) q0[i] = j.q[i];
    for (k = 0; k < 500; ++k) {
        assert_int_equal(p.ops->write_cmd(&p, &cmd), HPFC_PORT_OK);
        vclock += 1000000u;
        service_drives();
        r = p.ops->read_joints(&p, &j, 0);
        assert_int_equal(r, HPFC_PORT_OK);
        assert_int_equal((int)j.enabled_mask, 0x7f);
        assert_int_equal((int)j.fault_mask, 0);
    }
    {
        double worst = 0.0;
        for (i = 0; i < 7; ++i) {
            /* the drives apply each RPDO at its SYNC: 499 periods of motion read back */
            double want = q0[i] + cmd.v[i] * 0.499;
            worst = fmax(worst, fabs(j.q[i] - want));
            assert_true(fabs(j.qd[i] - cmd.v[i]) < 2e-5);
        }
        print_message("positions after 0.5 s within %.2e rad of the integrated commands\n", worst);
        assert_true(worst < 2e-4);
    }
    /* a drive faults: EMCY and statusword; the port reports it */
    hpfc_cia402_emu_fault(&emu[3], 0x7310, 0x01, 1);
    for (k = 0; k < 5; ++k) {
        (void)p.ops->write_cmd(&p, &cmd);
        vclock += 1000000u;
        service_drives();
        (void)p.ops->read_joints(&p, &j, 0);
    }
    assert_true(j.fault_mask & (1u << 3));
    assert_non_null(strstr(p.err, "joint 3"));
    /* close powers the drives off: disable voltage reaches them */
    p.ops->close(&p);
    service_drives();
    for (k = 0; k < 3; ++k) service_drives();
    assert_true(emu[0].cw == 0x0000);
    hpfc_can_close(&a);
    hpfc_can_close(&b);
}

static void test_bad_config(void **st)
{
    static hpfc_port p;
    static hpfc_port_socketcan s;
    hpfc_port_socketcan_cfg cfg;
    (void)st;
    hpfc_port_socketcan_config_default(&cfg, 2);
    cfg.drives.drive[1].node = cfg.drives.drive[0].node; /* duplicate node id */
    assert_int_equal(hpfc_can_pair_open(&a, &b), HPFC_PORT_OK);
    assert_int_equal(hpfc_port_socketcan_open(&p, &s, &cfg, &a, vnow), HPFC_PORT_E_ARG);
    assert_int_equal(hpfc_port_socketcan_open(&p, &s, &cfg, NULL, vnow), HPFC_PORT_E_ARG);
    cfg.ifname = "nosuchcan0";
    assert_int_not_equal(hpfc_port_socketcan_open(&p, &s, &cfg, NULL, vnow), HPFC_PORT_OK);
    hpfc_can_close(&a);
    hpfc_can_close(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_enable_stream_fault),
        cmocka_unit_test(test_bad_config),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
