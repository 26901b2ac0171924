/* The log ring's consumer thread (logwriter.h): it wakes every 10 ms, drains the ring
 * and sleeps again; stopping it drains what is left, so no pushed row is lost. */
#include "logwriter.h"

#include <string.h>
#include <time.h>

#define DRAIN_PERIOD_NS 10000000L

static void *drain_loop(void *arg)
{
    hpfc_rt_log_writer *w = arg;
    const struct timespec nap = {0, DRAIN_PERIOD_NS};
    while (!__atomic_load_n(&w->stop, __ATOMIC_ACQUIRE)) {
        w->rows += hpfc_rt_log_drain(w->ring, w->f);
        (void)nanosleep(&nap, NULL);
    }
    w->rows += hpfc_rt_log_drain(w->ring, w->f); /* what came after the last pass */
    return NULL;
}

int hpfc_rt_log_writer_start(hpfc_rt_log_writer *w, hpfc_rt_log_ring *ring, FILE *f, int n)
{
    memset(w, 0, sizeof *w);
    w->ring = ring;
    w->f = f;
    hpfc_rt_log_header(f, n);
    if (pthread_create(&w->thread, NULL, drain_loop, w) != 0) return -1;
    w->running = 1;
    return 0;
}

void hpfc_rt_log_writer_stop(hpfc_rt_log_writer *w)
{
    if (!w->running) return;
    __atomic_store_n(&w->stop, 1, __ATOMIC_RELEASE);
    (void)pthread_join(w->thread, NULL);
    w->running = 0;
}
