/* The online index (hpfc/chatter.h) against the offline CCF of host/metrics.c on the
 * same samples: every window of a recorded phi_z (tests/data/phi_z_e1_100k.csv, E1 on
 * a 100 kN/m part, ODE plant) and of PRNG noise with tones. Bound: the two agree within
 * 1e-9 relative at every window of 25 and 50 samples (1 s and 0.5 s at 20 ms).
 * Run from the repository root. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "hpfc/chatter.h"
#include "metrics.h"
#include "prng.h"

#define TS 0.02
#define NREC 100

static int read_record(double *x, int cap)
{
    char line[256];
    int n = 0;
    FILE *f = fopen("tests/data/phi_z_e1_100k.csv", "r");
    if (!f) return -1;
    while (n < cap && fgets(line, sizeof line, f)) {
        double v;
        if (line[0] == '#' || strncmp(line, "phi_z", 5) == 0) continue;
        if (sscanf(line, "%lf", &v) != 1) break;
        x[n++] = v;
    }
    fclose(f);
    return n;
}

/* Every window of w samples of x[0..n): the sliding index against metrics' Goertzel. */
static int compare_all(const double *x, int n, int w, double *worst)
{
    hpfc_chatter o;
    int i, compared = 0;
    *worst = 0.0;
    if (hpfc_chatter_init(&o, w, TS, 5.0, 25.0) != HPFC_OK) return -1;
    for (i = 0; i < n; ++i) {
        const double idx = hpfc_chatter_push(&o, x[i]);
        if (i + 1 >= w) {
            const double ref = metrics_band_amplitude(x + i + 1 - w, (size_t)w, 1, TS, 5.0, 25.0);
            const double e = fabs(idx - ref) / fmax(ref, 1e-300);
            if (e > *worst) *worst = e;
            compared++;
        }
    }
    return compared;
}

static void test_recorded_phi_z(void **st)
{
    double x[NREC], worst;
    (void)st;
    assert_int_equal(read_record(x, NREC), NREC);
    assert_int_equal(compare_all(x, NREC, 50, &worst), NREC - 50 + 1);
    assert_true(worst < 1e-9);
    assert_int_equal(compare_all(x, NREC, 25, &worst), NREC - 25 + 1);
    assert_true(worst < 1e-9);
}

static void test_noise_and_tones(void **st)
{
    static double x[3000];
    unsigned long long s = 7u;
    double worst;
    int i;
    (void)st;
    for (i = 0; i < 3000; ++i)
        x[i] = 15.0 * hpfc_prng_normal(&s) + 4.0 * sin(6.283185307179586 * 7.7 * TS * i) +
               2.0 * cos(6.283185307179586 * 24.9 * TS * i) - 15.0;
    assert_int_equal(compare_all(x, 3000, 50, &worst), 3000 - 50 + 1);
    assert_true(worst < 1e-9);
    assert_int_equal(compare_all(x, 3000, 25, &worst), 3000 - 25 + 1);
    assert_true(worst < 1e-9);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_recorded_phi_z),
        cmocka_unit_test(test_noise_and_tones),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
