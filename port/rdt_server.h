/* The sensor side of ATI Net F/T RDT over UDP, for the simulated plant (hpfc-plant) and
 * the tests: answers start/stop/bias commands and streams each sample the plant hands
 * it, with optional drop/duplicate/reorder injection to exercise the client. */
#ifndef HPFC_RDT_SERVER_H
#define HPFC_RDT_SERVER_H

#include <stdint.h>

#include "port.h"
#include "rdt.h"

typedef struct {
    const char *bind_addr;          /**< IPv4 to listen on; default "127.0.0.1" */
    uint16_t port;                  /**< default 49152; 0 = any free port (tests) */
    hpfc_rdt_scale scale;           /**< counts per N and N m; required, no default */
    uint32_t buffer_records;        /**< records per datagram in buffered mode (0x0003);
                                         1..40, default 4 (the simulator's choice) */
    uint32_t first_sequence;        /**< rdt_sequence of a stream's first record; default 1 */
    uint32_t ignore_commands;       /**< the first N valid commands are read and ignored,
                                         as by a sensor that answers late; default 0 */
    /* Fault injection per record, in 1/1000 (simulation only; default 0). */
    uint32_t drop_permille;         /**< never sent */
    uint32_t dup_permille;          /**< sent twice */
    uint32_t reorder_permille;      /**< held back and sent after the next record sent */
    uint64_t seed;                  /**< of the injection's generator */
} hpfc_rdt_server_config;

typedef enum {
    HPFC_RDT_SERVER_IDLE = 0,
    HPFC_RDT_SERVER_REALTIME,
    HPFC_RDT_SERVER_BUFFERED
} hpfc_rdt_server_mode;

/** Caller-owned; no heap. Counters are read-only to the caller. */
typedef struct {
    int fd;
    int open;
    hpfc_rdt_server_config cfg;     /**< copy; bind_addr is not kept */
    hpfc_rdt_server_mode mode;
    uint32_t remaining;             /**< records left when sample_count was > 0 */
    int forever;                    /**< sample_count was 0 */
    int have_client;
    uint32_t client_ip;             /**< network byte order */
    uint16_t client_port;           /**< network byte order */
    uint32_t next_seq;
    int have_load;
    double load[6];                 /**< the newest sample from the plant, N and N m */
    double bias[6];                 /**< subtracted from every record after a bias */
    int have_held;
    hpfc_rdt_record held;           /**< a record held back by reorder injection */
    uint32_t pend_n;                /**< records packed in pend (buffered mode) */
    uint8_t pend[HPFC_RDT_MAX_BUFFERED * HPFC_RDT_RECORD_LEN];
    uint64_t rng;
    /* counters since open */
    uint64_t commands;              /**< valid commands handled */
    uint64_t ignored;               /**< valid commands ignored (ignore_commands) */
    uint64_t rejected;              /**< datagrams that were no valid request */
    uint64_t unsupported;           /**< multi-unit streaming: not simulated, ignored */
    uint64_t takeovers;             /**< commands from a new client address */
    uint64_t biases;
    uint64_t records;               /**< records produced (sequence numbers used) */
    uint64_t datagrams;             /**< datagrams sent */
    uint64_t dropped, duplicated, reordered;   /**< injected */
    uint64_t send_errors;
    char err[128];
} hpfc_rdt_server;

void hpfc_rdt_server_config_default(hpfc_rdt_server_config *cfg);

/** Binds a non-blocking UDP socket. HPFC_PORT_OK, E_ARG (reason in err), E_IO. */
int hpfc_rdt_server_open(hpfc_rdt_server *s, const hpfc_rdt_server_config *cfg);

/** Handles every queued command (at most 64 per call), non-blocking: start realtime or
 *  buffered (sample_count records, 0 = until stopped; rdt_sequence restarts at
 *  first_sequence), stop, bias (the newest sample becomes the bias), reset latch (no-op).
 *  Answers go to the newest command's source: a new client takes over.
 *  HPFC_PORT_OK (one or more commands handled), NO_DATA, E_STATE, E_IO. */
int hpfc_rdt_server_poll(hpfc_rdt_server *s);

/** The plant's new sample (sensor frame, N and N m, load on the sensor) with its status
 *  word and the sensor's internal sample number. Always kept as the current load (for a
 *  later bias). When streaming: one record (w - bias, rdt_sequence + 1), sent at once in
 *  real-time mode, packed buffer_records per datagram in buffered mode.
 *  HPFC_PORT_OK (a record was produced, even if injection dropped or held it),
 *  NO_DATA (not streaming), E_ARG (a component not finite: nothing kept or sent),
 *  E_STATE, E_IO (the send failed: counted in send_errors). */
int hpfc_rdt_server_sample(hpfc_rdt_server *s, const double w[6], uint32_t status,
                           uint32_t ft_sequence);

/** Changes the injection rates (tests turn it off for a final, clean record). */
void hpfc_rdt_server_set_faults(hpfc_rdt_server *s, uint32_t drop_permille,
                                uint32_t dup_permille, uint32_t reorder_permille);

int hpfc_rdt_server_fd(const hpfc_rdt_server *s);
/** The bound port (host order), 0 when closed. */
uint16_t hpfc_rdt_server_port(const hpfc_rdt_server *s);
/** What a bias command (0x0042) does, without one arriving: the current load becomes
 *  zero. For fault injection: a bias from a host that spoofs the client's address, or
 *  from the sensor's own web page, which the sensor cannot tell from the client's. */
void hpfc_rdt_server_bias(hpfc_rdt_server *s);

/** 1 while a stream is running. */
int hpfc_rdt_server_streaming(const hpfc_rdt_server *s);

/** Closes the socket; safe to call twice and on a zeroed struct. */
void hpfc_rdt_server_close(hpfc_rdt_server *s);

#endif
