/* Program of the freestanding Cortex-M7 test image (make cortex-m7): a Sawyer controller
 * over a fixed input sequence, printing status and qdd_c (1e-12 rad/s^2) by semihosting,
 * or by stdio when built for the host (-DM7_HOST), so both outputs can be compared. */
#include "hpfc/hpfc.h"

#include <string.h>

#ifdef M7_HOST
#include <stdio.h>
#include <stdlib.h>
static void out_str(const char *s) { fputs(s, stdout); }
static void out_exit(int fail) { exit(fail ? 1 : 0); }
#else
/* Semihosting: BKPT 0xAB with the operation in r0 and its argument block in r1. */
static int semihost(int op, const void *arg)
{
    register int r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}
#define SYS_WRITE0 0x04
#define SYS_EXIT 0x18
static void out_str(const char *s) { (void)semihost(SYS_WRITE0, s); }
static void out_exit(int fail)
{
    /* ADP_Stopped_ApplicationExit, or RunTimeErrorUnknown: QEMU then exits with 1 */
    (void)semihost(SYS_EXIT, (const void *)(fail ? 0x20023u : 0x20026u));
    for (;;) {
    }
}
#endif

static hpfc_ctrl ctrl;

/* Decimal of v into buf (no printf: newlib's would pull in its stdio). */
static char *put_ll(char *buf, long long v)
{
    char tmp[24];
    int n = 0;
    unsigned long long u = v < 0 ? 0ull - (unsigned long long)v : (unsigned long long)v;
    if (v < 0) *buf++ = '-';
    do {
        tmp[n++] = (char)('0' + (int)(u % 10u));
        u /= 10u;
    } while (u != 0u);
    while (n > 0) *buf++ = tmp[--n];
    return buf;
}

int main(void)
{
    static const double q0[7] = {0.003, -0.577, 0.002, 2.044, 0.104, 0.067, 3.382};
    hpfc_chain arm;
    hpfc_params p;
    hpfc_input in;
    hpfc_output out;
    int k, j, fail = 0;
    hpfc_robot_sawyer(&arm);
    hpfc_params_default(&p);
    if (hpfc_init(&ctrl, &arm, &p, NULL) != HPFC_OK) out_exit(1);
    memset(&in, 0, sizeof in);
    memcpy(in.q, q0, sizeof q0);
    (void)hpfc_kin_fk(&arm, in.q, &in.ref.pose);
    in.dt = p.Ts;
    for (k = 0; k < 8; ++k) {
        char line[256], *s = line;
        hpfc_status st;
        /* pressing harder each period, tilted, the lateral force past Fxy_max at k = 5 */
        in.wrench[2] = 10.0 + (double)k;
        in.wrench[3] = 0.01 * (double)(k - 3);
        in.wrench[4] = -0.005 * (double)k;
        in.wrench[0] = k == 5 ? 22.0 : 2.0;
        in.ref.pose.p[0] += 0.001;
        for (j = 0; j < 7; ++j) in.qd[j] = 0.01 * (double)(j - k);
        st = hpfc_step(&ctrl, &in, &out);
        if (st != HPFC_OK) fail = 1;
        s = put_ll(s, k);
        *s++ = ' ';
        s = put_ll(s, (long long)st);
        for (j = 0; j < 7; ++j) {
            const double x = out.qdd_c[j] * 1e12;
            *s++ = ' ';
            s = put_ll(s, (long long)(x < 0.0 ? x - 0.5 : x + 0.5));
        }
        *s++ = '\n';
        *s = '\0';
        out_str(line);
    }
    out_exit(fail);
    return fail;
}
