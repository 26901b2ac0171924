/* The single-producer single-consumer ring of the loop's log rows (logring.h). The two
 * indices are each written by one side only and published with release stores and
 * read with acquire loads (GCC and clang builtins), so a row is complete before the
 * consumer sees it and free before the producer reuses it. */
#include "logring.h"

#include <string.h>

#define MASK (HPFC_RT_LOG_ROWS - 1u)

typedef char logring_rows_power_of_two[(HPFC_RT_LOG_ROWS & MASK) == 0u ? 1 : -1];

void hpfc_rt_log_init(hpfc_rt_log_ring *r)
{
    memset(r, 0, sizeof *r);
}

int hpfc_rt_log_push(hpfc_rt_log_ring *r, const hpfc_rt_log_row *row)
{
    const uint32_t head = r->head; /* ours */
    const uint32_t tail = __atomic_load_n(&r->tail, __ATOMIC_ACQUIRE);
    if (head - tail >= HPFC_RT_LOG_ROWS) {
        r->dropped++;
        return -1;
    }
    r->row[head & MASK] = *row;
    __atomic_store_n(&r->head, head + 1u, __ATOMIC_RELEASE);
    r->pushed++;
    return 0;
}

int hpfc_rt_log_pop(hpfc_rt_log_ring *r, hpfc_rt_log_row *out)
{
    const uint32_t tail = r->tail; /* ours */
    const uint32_t head = __atomic_load_n(&r->head, __ATOMIC_ACQUIRE);
    if (head == tail) return 0;
    *out = r->row[tail & MASK];
    __atomic_store_n(&r->tail, tail + 1u, __ATOMIC_RELEASE);
    return 1;
}

void hpfc_rt_log_header(FILE *f, int n)
{
    int i;
    (void)fprintf(f, "t");
    for (i = 0; i < n; ++i) (void)fprintf(f, ",q%d", i);
    for (i = 0; i < n; ++i) (void)fprintf(f, ",qd%d", i);
    (void)fprintf(f, ",Fx,Fy,Fz,Ta,Tb,Tc");
    for (i = 0; i < n; ++i) (void)fprintf(f, ",qdd%d", i);
    for (i = 0; i < n; ++i) (void)fprintf(f, ",v%d", i);
    (void)fprintf(f, ",status,reason,guard_flags,mode,sup_index,sup_scale,sup_events\n");
}

static int write_row(FILE *f, const hpfc_rt_log_row *w)
{
    int i, bad = fprintf(f, "%.6f", w->t) < 0;
    for (i = 0; i < w->n; ++i) bad |= fprintf(f, ",%.9g", w->q[i]) < 0;
    for (i = 0; i < w->n; ++i) bad |= fprintf(f, ",%.9g", w->qd[i]) < 0;
    for (i = 0; i < 6; ++i) bad |= fprintf(f, ",%.6g", w->wrench[i]) < 0;
    for (i = 0; i < w->n; ++i) bad |= fprintf(f, ",%.6g", w->qdd[i]) < 0;
    for (i = 0; i < w->n; ++i) bad |= fprintf(f, ",%.9g", w->v[i]) < 0;
    bad |= fprintf(f, ",%d,%d,%u,%d,%.6g,%.6g,%u\n", w->status, w->reason, w->guard_flags,
                   w->mode, w->sup_index, w->sup_scale, w->sup_events) < 0;
    return bad ? -1 : 0;
}

long hpfc_rt_log_drain(hpfc_rt_log_ring *r, FILE *f)
{
    hpfc_rt_log_row w;
    long k = 0;
    while (hpfc_rt_log_pop(r, &w)) {
        if (write_row(f, &w)) r->write_errors++;
        k++;
    }
    return k;
}
