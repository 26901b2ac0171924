/* A thread that drains the loop's log ring (logring.h) into a file every few
 * milliseconds, so that formatting and writing never happen on the real-time thread. */
#ifndef HPFC_PORT_LOGWRITER_H
#define HPFC_PORT_LOGWRITER_H

#include <pthread.h>
#include <stdio.h>

#include "logring.h"

typedef struct {
    hpfc_rt_log_ring *ring;
    FILE *f;
    pthread_t thread;
    int stop;                      /**< set by hpfc_rt_log_writer_stop (atomically) */
    int running;
    long rows;                     /**< rows written */
} hpfc_rt_log_writer;

/** Writes the CSV header for n joints, then starts the draining thread (normal
 *  scheduling: it must not compete with the loop). 0, or -1 when the thread could not
 *  be created (nothing is then written after the header). */
int hpfc_rt_log_writer_start(hpfc_rt_log_writer *w, hpfc_rt_log_ring *ring, FILE *f, int n);

/** Stops the thread after it has drained every row pushed so far. Safe on a writer that
 *  did not start. */
void hpfc_rt_log_writer_stop(hpfc_rt_log_writer *w);

#endif
