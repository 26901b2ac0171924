/* The online chattering index (hpfc/chatter.h) against closed forms and a direct DFT.
 * Bounds: a tone on a bin of the 5-25 Hz band reads amplitude * df / (f1 - f0) within
 * 1e-12 relative (no leakage on an exact bin), a tone outside reads below 1e-12, the
 * Nyquist bin reads twice the amplitude (the convention of host/metrics.c); after 1e5
 * pushes of noise on a 1 kN offset the sliding sums agree with a direct DFT of the last
 * window within 1e-9 relative; init refuses every window or band without a bin. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>

#include "hpfc/chatter.h"
#include "rng.h"

#define PI2 6.283185307179586
#define TS 0.02

/* The index by definition: the direct DFT of the last w samples of x[0..n). */
static double direct_index(const double *x, int n, int w, double Ts, double f0, double f1)
{
    const double df = 1.0 / ((double)w * Ts);
    double sum = 0.0;
    int k, i, k0 = (int)ceil(f0 / df), k1 = (int)floor(f1 / df);
    if (k0 < 1) k0 = 1;
    if (k1 > w / 2) k1 = w / 2;
    for (k = k0; k <= k1; ++k) {
        double re = 0.0, im = 0.0;
        for (i = 0; i < w; ++i) {
            const double a = PI2 * (double)k * (double)i / (double)w;
            re += x[n - w + i] * cos(a);
            im -= x[n - w + i] * sin(a);
        }
        sum += 2.0 * sqrt(re * re + im * im) / (double)w;
    }
    return sum * df / (f1 - f0);
}

static void test_tone_on_bin(void **st)
{
    hpfc_chatter o;
    double idx = 0.0;
    int i;
    (void)st;
    /* w = 50 at 20 ms: bins of 1 Hz, 5 .. 25 (25 Hz is Nyquist) */
    assert_int_equal(hpfc_chatter_init(&o, 50, TS, 5.0, 25.0), HPFC_OK);
    assert_int_equal(o.k0, 5);
    assert_int_equal(o.nbins, 21);
    for (i = 0; i < 200; ++i) idx = hpfc_chatter_push(&o, 3.0 + 0.8 * sin(PI2 * 12.0 * TS * i + 0.3));
    /* amplitude 0.8 in one bin of width 1 Hz over a 20 Hz band; the offset is DC */
    assert_true(fabs(idx - 0.8 * 1.0 / 20.0) < 1e-12 * 0.04 + 1e-14);
    assert_true(fabs(hpfc_chatter_index(&o) - idx) == 0.0);
}

static void test_tone_out_of_band_and_nyquist(void **st)
{
    hpfc_chatter o;
    double idx = 0.0;
    int i;
    (void)st;
    assert_int_equal(hpfc_chatter_init(&o, 50, TS, 5.0, 25.0), HPFC_OK);
    /* 2 Hz: bin 2, outside the band */
    for (i = 0; i < 120; ++i) idx = hpfc_chatter_push(&o, 5.0 * sin(PI2 * 2.0 * TS * i));
    assert_true(idx < 1e-12);
    /* 25 Hz at 20 ms: (-1)^i, the Nyquist bin; 2 |X| / N reads 2 A there */
    assert_int_equal(hpfc_chatter_init(&o, 50, TS, 5.0, 25.0), HPFC_OK);
    for (i = 0; i < 120; ++i) idx = hpfc_chatter_push(&o, (i % 2 ? -0.5 : 0.5));
    assert_true(fabs(idx - 2.0 * 0.5 / 20.0) < 1e-12);
}

static void test_first_sample_is_history(void **st)
{
    hpfc_chatter o;
    (void)st;
    assert_int_equal(hpfc_chatter_init(&o, 50, TS, 5.0, 25.0), HPFC_OK);
    /* a constant from the first sample on: nothing in the band, not a step from 0 */
    assert_true(hpfc_chatter_push(&o, -15.0) == 0.0);
    assert_true(hpfc_chatter_push(&o, -15.0) < 1e-13);
}

static void test_sliding_matches_direct(void **st)
{
    static double x[100000];
    hpfc_chatter o;
    rng_state r;
    const int n = 100000, w = 37;
    double idx = 0.0, ref;
    int i, checked = 0;
    (void)st;
    rng_seed(&r, 12345u);
    assert_int_equal(hpfc_chatter_init(&o, w, TS, 5.0, 25.0), HPFC_OK);
    for (i = 0; i < n; ++i) {
        /* noise of +-2 N on a 1 kN offset, and a tone off every bin */
        x[i] = 1000.0 + rng_range(&r, -2.0, 2.0) + 1.5 * sin(PI2 * 9.3 * TS * i);
        idx = hpfc_chatter_push(&o, x[i]);
        if (i + 1 >= w && (i % 9973 == 0 || i == n - 1)) {
            /* the first sample stood for the w - 1 before it: the direct DFT needs them */
            ref = direct_index(x, i + 1, w, TS, 5.0, 25.0);
            assert_true(fabs(idx - ref) <= 1e-9 * ref);
            checked++;
        }
    }
    assert_true(checked >= 10);
}

static void test_init_refuses(void **st)
{
    hpfc_chatter o;
    (void)st;
    assert_int_equal(hpfc_chatter_init(NULL, 50, TS, 5.0, 25.0), HPFC_E_NULL);
    assert_int_equal(hpfc_chatter_init(&o, 3, TS, 5.0, 25.0), HPFC_E_RANGE);
    assert_int_equal(hpfc_chatter_init(&o, HPFC_CHATTER_W_MAX + 1, TS, 5.0, 25.0), HPFC_E_RANGE);
    assert_int_equal(hpfc_chatter_init(&o, 50, 0.0, 5.0, 25.0), HPFC_E_RANGE);
    assert_int_equal(hpfc_chatter_init(&o, 50, TS, 25.0, 5.0), HPFC_E_RANGE);
    assert_int_equal(hpfc_chatter_init(&o, 50, TS, -1.0, 25.0), HPFC_E_RANGE);
    assert_int_equal(hpfc_chatter_init(&o, 50, TS, NAN, 25.0), HPFC_E_RANGE);
    assert_int_equal(hpfc_chatter_init(&o, 50, TS, 5.0, INFINITY), HPFC_E_RANGE);
    /* at 0.2 s the Nyquist frequency is 2.5 Hz: nothing of 5-25 Hz is sampled */
    assert_int_equal(hpfc_chatter_init(&o, 50, 0.2, 5.0, 25.0), HPFC_E_RANGE);
    assert_int_equal(hpfc_chatter_bins(50, 0.2, 5.0, 25.0), 0);
    /* at 1 ms a 64-sample window has bins of 15.6 Hz: only k = 1 (15.6 Hz) is in band */
    assert_int_equal(hpfc_chatter_bins(64, 0.001, 5.0, 25.0), 1);
    /* at 20 ms and 25 samples: bins of 2 Hz, 6 .. 24 */
    assert_int_equal(hpfc_chatter_bins(25, TS, 5.0, 25.0), 10);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tone_on_bin),
        cmocka_unit_test(test_tone_out_of_band_and_nyquist),
        cmocka_unit_test(test_first_sample_is_history),
        cmocka_unit_test(test_sliding_matches_direct),
        cmocka_unit_test(test_init_refuses),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
