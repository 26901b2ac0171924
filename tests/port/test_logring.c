/* The loop's log ring: order, a full ring that drops and counts instead of blocking,
 * the index wrap, the CSV the drain writes, and a producer and a consumer on two
 * threads that lose nothing while the ring has room. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "logring.h"
#include "logwriter.h"

static hpfc_rt_log_ring ring;

static void row_of(int k, hpfc_rt_log_row *w)
{
    int i;
    memset(w, 0, sizeof *w);
    w->t = 0.02 * k;
    w->n = 7;
    for (i = 0; i < 7; ++i) {
        w->q[i] = k + 0.1 * i;
        w->qd[i] = 0.5 * k;
        w->v[i] = -k;
    }
    w->wrench[2] = 15.0;
    w->status = k % 3;
    w->reason = 0;
    w->guard_flags = (unsigned)k & 7u;
    w->mode = 2;
    w->sup_index = 0.79;
    w->sup_scale = 0.5;
    w->sup_events = 1u;
}

static void test_order_full_wrap(void **st)
{
    hpfc_rt_log_row w, out;
    int k, round;
    (void)st;
    hpfc_rt_log_init(&ring);
    assert_int_equal(hpfc_rt_log_pop(&ring, &out), 0);
    /* three times round the indices, filling to the brim each time */
    for (round = 0; round < 3; ++round) {
        for (k = 0; k < (int)HPFC_RT_LOG_ROWS; ++k) {
            row_of(round * 10000 + k, &w);
            assert_int_equal(hpfc_rt_log_push(&ring, &w), 0);
        }
        row_of(-1, &w);
        assert_int_equal(hpfc_rt_log_push(&ring, &w), -1); /* full: dropped, not blocked */
        for (k = 0; k < (int)HPFC_RT_LOG_ROWS; ++k) {
            assert_int_equal(hpfc_rt_log_pop(&ring, &out), 1);
            assert_true(out.t == 0.02 * (round * 10000 + k));
        }
        assert_int_equal(hpfc_rt_log_pop(&ring, &out), 0);
    }
    assert_true(ring.dropped == 3);
    assert_true(ring.pushed == 3 * (uint64_t)HPFC_RT_LOG_ROWS);
    /* the indices wrap at 2^32 */
    hpfc_rt_log_init(&ring);
    ring.head = ring.tail = 0xFFFFFFF0u;
    for (k = 0; k < 40; ++k) {
        row_of(k, &w);
        assert_int_equal(hpfc_rt_log_push(&ring, &w), 0);
    }
    for (k = 0; k < 40; ++k) {
        assert_int_equal(hpfc_rt_log_pop(&ring, &out), 1);
        assert_true(out.t == 0.02 * k);
    }
}

static void test_drain_csv(void **st)
{
    hpfc_rt_log_row w;
    char buf[4096];
    FILE *f = tmpfile();
    size_t len;
    (void)st;
    assert_non_null(f);
    hpfc_rt_log_init(&ring);
    row_of(2, &w);
    assert_int_equal(hpfc_rt_log_push(&ring, &w), 0);
    hpfc_rt_log_header(f, 7);
    assert_int_equal(hpfc_rt_log_drain(&ring, f), 1);
    rewind(f);
    len = fread(buf, 1, sizeof buf - 1, f);
    buf[len] = 0;
    fclose(f);
    assert_non_null(strstr(buf, "t,q0,q1,q2,q3,q4,q5,q6,qd0,qd1,qd2,qd3,qd4,qd5,qd6,Fx,Fy,Fz,Ta,Tb,Tc,qdd0,"));
    assert_non_null(strstr(buf, ",v6,status,reason,guard_flags,mode,sup_index,sup_scale,sup_events\n0.040000,2,2.1,"));
    assert_non_null(strstr(buf, ",2.6,1,1,1,1,1,1,1,0,0,15,")); /* q6, then qd, then the wrench */
    assert_non_null(strstr(buf, ",-2,-2,2,0,2,2,0.79,0.5,1\n")); /* ..., the supervisor */
    /* a file that cannot be written is counted, the ring still empties */
    f = fopen("/dev/full", "w");
    if (f) {
        setvbuf(f, NULL, _IONBF, 0);
        assert_int_equal(hpfc_rt_log_push(&ring, &w), 0);
        assert_int_equal(hpfc_rt_log_drain(&ring, f), 1);
        assert_true(ring.write_errors == 1);
        fclose(f);
    }
}

#define THREAD_ROWS 200000

static int producer_done;

static void *producer(void *arg)
{
    hpfc_rt_log_row w;
    int k;
    (void)arg;
    for (k = 0; k < THREAD_ROWS; ++k) {
        row_of(k, &w);
        (void)hpfc_rt_log_push(&ring, &w);
    }
    __atomic_store_n(&producer_done, 1, __ATOMIC_RELEASE);
    return NULL;
}

/* Every row is either received, complete and in order, or counted as dropped. */
static void test_two_threads(void **st)
{
    pthread_t th;
    hpfc_rt_log_row out;
    long got = 0;
    double last = -1.0;
    int done = 0;
    (void)st;
    hpfc_rt_log_init(&ring);
    producer_done = 0;
    assert_int_equal(pthread_create(&th, NULL, producer, NULL), 0);
    while (!done) {
        /* read before the pass: a row pushed before the flag is drained by this pass */
        done = __atomic_load_n(&producer_done, __ATOMIC_ACQUIRE);
        while (hpfc_rt_log_pop(&ring, &out)) {
            int k = (int)(out.t / 0.02 + 0.5), i;
            assert_true(out.t > last);
            last = out.t;
            for (i = 0; i < 7; ++i) assert_true(out.q[i] == k + 0.1 * i && out.v[i] == -k);
            got++;
        }
    }
    assert_int_equal(pthread_join(th, NULL), 0);
    assert_int_equal(hpfc_rt_log_pop(&ring, &out), 0);
    assert_true((uint64_t)got == ring.pushed);
    assert_true(ring.pushed + ring.dropped == THREAD_ROWS);
    print_message("%ld rows received, %llu dropped\n", got, (unsigned long long)ring.dropped);
}

static void test_writer_thread(void **st)
{
    hpfc_rt_log_writer w;
    hpfc_rt_log_row r;
    FILE *f = tmpfile();
    char line[512];
    int k, lines = 0;
    (void)st;
    assert_non_null(f);
    hpfc_rt_log_init(&ring);
    assert_int_equal(hpfc_rt_log_writer_start(&w, &ring, f, 7), 0);
    for (k = 0; k < 300; ++k) {
        row_of(k, &r);
        assert_int_equal(hpfc_rt_log_push(&ring, &r), 0);
    }
    hpfc_rt_log_writer_stop(&w); /* drains what is left */
    hpfc_rt_log_writer_stop(&w); /* twice: harmless */
    assert_int_equal(w.rows, 300);
    rewind(f);
    while (fgets(line, sizeof line, f)) lines++;
    fclose(f);
    assert_int_equal(lines, 301);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_order_full_wrap),
        cmocka_unit_test(test_drain_csv),
        cmocka_unit_test(test_two_threads),
        cmocka_unit_test(test_writer_thread),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
