/* Simulated ATI Net F/T RDT sensor over UDP (docs/rdt.md): one client at a time, the
 * newest command's source being the client; streams the plant's samples as records,
 * applies software bias, and injects drops, duplicates and reordering on request. */
#include "rdt_server.h"

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <netinet/in.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#define POLL_MAX 64u

static void set_err(hpfc_rdt_server *s, const char *what, int e)
{
    if (e) (void)snprintf(s->err, sizeof s->err, "%s: %s", what, strerror(e));
    else (void)snprintf(s->err, sizeof s->err, "%s", what);
}

void hpfc_rdt_server_config_default(hpfc_rdt_server_config *cfg)
{
    if (!cfg) return;
    memset(cfg, 0, sizeof *cfg);
    cfg->bind_addr = "127.0.0.1";
    cfg->port = (uint16_t)HPFC_RDT_PORT;
    cfg->scale.counts_per_force = 0.0;   /* required: the simulated sensor's cfgcpf */
    cfg->scale.counts_per_torque = 0.0;
    cfg->buffer_records = 4u;
    cfg->first_sequence = 1u;
    cfg->ignore_commands = 0u;
    cfg->seed = 1u;
}

int hpfc_rdt_server_open(hpfc_rdt_server *s, const hpfc_rdt_server_config *cfg)
{
    struct sockaddr_in a;
    int fd, fl;
    if (!s) return HPFC_PORT_E_ARG;
    memset(s, 0, sizeof *s);
    s->fd = -1;
    if (!cfg) { set_err(s, "no configuration", 0); return HPFC_PORT_E_ARG; }
    if (hpfc_rdt_scale_check(&cfg->scale) != HPFC_RDT_OK) {
        set_err(s, "counts_per_force and counts_per_torque must be finite and > 0", 0);
        return HPFC_PORT_E_ARG;
    }
    if (cfg->buffer_records < 1u || cfg->buffer_records > HPFC_RDT_MAX_BUFFERED ||
        cfg->drop_permille + cfg->dup_permille + cfg->reorder_permille > 1000u) {
        set_err(s, "buffer_records must be 1..40 and the injection rates sum <= 1000", 0);
        return HPFC_PORT_E_ARG;
    }
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons(cfg->port);
    if (inet_pton(AF_INET, cfg->bind_addr ? cfg->bind_addr : "127.0.0.1", &a.sin_addr) != 1) {
        set_err(s, "bind_addr must be an IPv4 dotted quad", 0);
        return HPFC_PORT_E_ARG;
    }
    fd = socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0) { set_err(s, "socket", errno); return HPFC_PORT_E_IO; }
    fl = fcntl(fd, F_GETFL, 0);
    if (fl < 0 || fcntl(fd, F_SETFL, fl | O_NONBLOCK) < 0 ||
        fcntl(fd, F_SETFD, FD_CLOEXEC) < 0) {
        set_err(s, "fcntl", errno);
        close(fd);
        return HPFC_PORT_E_IO;
    }
    if (bind(fd, (const struct sockaddr *)&a, sizeof a) < 0) {
        set_err(s, "bind", errno);
        close(fd);
        return HPFC_PORT_E_IO;
    }
    s->fd = fd;
    s->open = 1;
    s->cfg = *cfg;
    s->cfg.bind_addr = NULL;
    s->rng = cfg->seed ? cfg->seed : 0x9E3779B97F4A7C15ull;   /* xorshift: never 0 */
    s->mode = HPFC_RDT_SERVER_IDLE;
    return HPFC_PORT_OK;
}

void hpfc_rdt_server_set_faults(hpfc_rdt_server *s, uint32_t drop_permille,
                                uint32_t dup_permille, uint32_t reorder_permille)
{
    if (!s || drop_permille + dup_permille + reorder_permille > 1000u) return;
    s->cfg.drop_permille = drop_permille;
    s->cfg.dup_permille = dup_permille;
    s->cfg.reorder_permille = reorder_permille;
}

static uint32_t roll(hpfc_rdt_server *s)
{
    uint64_t x = s->rng;
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    s->rng = x;
    return (uint32_t)((x >> 11) % 1000u);
}

static int send_bytes(hpfc_rdt_server *s, const uint8_t *b, size_t n)
{
    struct sockaddr_in to;
    ssize_t r;
    int tries;
    memset(&to, 0, sizeof to);
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = s->client_ip;
    to.sin_port = s->client_port;
    for (tries = 0; tries < 3; ++tries) {
        r = sendto(s->fd, b, n, 0, (const struct sockaddr *)&to, sizeof to);
        if (r == (ssize_t)n) {
            s->datagrams++;
            return HPFC_PORT_OK;
        }
        if (r < 0 && errno == EINTR) continue;
        break;
    }
    s->send_errors++;
    set_err(s, "sendto", r < 0 ? errno : EIO);
    return HPFC_PORT_E_IO;
}

static int flush_pending(hpfc_rdt_server *s)
{
    int r = HPFC_PORT_OK;
    if (s->pend_n > 0) r = send_bytes(s, s->pend, (size_t)s->pend_n * HPFC_RDT_RECORD_LEN);
    s->pend_n = 0;
    return r;
}

/* One record onto the wire: its own datagram, or packed with the next ones. */
static int emit(hpfc_rdt_server *s, const hpfc_rdt_record *rec)
{
    if (s->mode != HPFC_RDT_SERVER_BUFFERED) {
        uint8_t b[HPFC_RDT_RECORD_LEN];
        hpfc_rdt_encode_record(rec, b);
        return send_bytes(s, b, sizeof b);
    }
    hpfc_rdt_encode_record(rec, s->pend + (size_t)s->pend_n * HPFC_RDT_RECORD_LEN);
    s->pend_n++;
    return s->pend_n >= s->cfg.buffer_records ? flush_pending(s) : HPFC_PORT_OK;
}

/* A stream ends (stop, a new start, takeover): what injection held back is never sent,
 * so it counts as dropped, not reordered; a partly packed datagram is discarded. */
static void end_stream(hpfc_rdt_server *s)
{
    if (s->have_held) {
        s->have_held = 0;
        s->reordered--;
        s->dropped++;
    }
    s->pend_n = 0;
    s->mode = HPFC_RDT_SERVER_IDLE;
}

static void handle(hpfc_rdt_server *s, const hpfc_rdt_request *req,
                   const struct sockaddr_in *from)
{
    if (s->have_client && (from->sin_addr.s_addr != s->client_ip ||
                           from->sin_port != s->client_port)) {
        s->takeovers++;
        end_stream(s);                   /* the old client gets nothing more */
    }
    s->have_client = 1;
    s->client_ip = from->sin_addr.s_addr;
    s->client_port = from->sin_port;
    s->commands++;
    switch (req->command) {
    case HPFC_RDT_CMD_STOP:
        end_stream(s);
        break;
    case HPFC_RDT_CMD_START_REALTIME:
    case HPFC_RDT_CMD_START_BUFFERED:
        end_stream(s);                   /* a new command overrides the previous one */
        s->mode = req->command == HPFC_RDT_CMD_START_REALTIME ? HPFC_RDT_SERVER_REALTIME
                                                              : HPFC_RDT_SERVER_BUFFERED;
        s->forever = req->sample_count == 0u;
        s->remaining = req->sample_count;
        s->next_seq = s->cfg.first_sequence;
        break;
    case HPFC_RDT_CMD_BIAS:
        hpfc_rdt_server_bias(s);
        break;
    case HPFC_RDT_CMD_RESET_LATCH:
        break;                           /* the simulated sensor latches nothing */
    default:
        s->unsupported++;                /* multi-unit streaming is not simulated */
        break;
    }
}

void hpfc_rdt_server_bias(hpfc_rdt_server *s)
{
    int i;
    if (!s) return;
    /* The current load becomes zero; streaming, if any, goes on (UNCONFIRMED whether
     * the real sensor keeps streaming: docs/rdt.md). */
    for (i = 0; i < 6; ++i) s->bias[i] = s->have_load ? s->load[i] : 0.0;
    s->biases++;
}

int hpfc_rdt_server_poll(hpfc_rdt_server *s)
{
    uint8_t buf[64];
    unsigned i;
    int handled = 0;
    if (!s || !s->open) return HPFC_PORT_E_STATE;
    for (i = 0; i < POLL_MAX; ++i) {
        struct sockaddr_in from;
        socklen_t fl = sizeof from;
        hpfc_rdt_request req;
        ssize_t n;
        memset(&from, 0, sizeof from);
        n = recvfrom(s->fd, buf, sizeof buf, 0, (struct sockaddr *)&from, &fl);
        if (n < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK) break;
            if (errno == EINTR) continue;
            set_err(s, "recvfrom", errno);
            return HPFC_PORT_E_IO;
        }
        if (fl < (socklen_t)sizeof from || from.sin_family != AF_INET ||
            hpfc_rdt_parse_request(buf, (size_t)n, &req) != HPFC_RDT_OK) {
            s->rejected++;
            continue;
        }
        if (s->ignored < s->cfg.ignore_commands) {
            s->ignored++;
            continue;
        }
        handle(s, &req, &from);
        handled = 1;
    }
    return handled ? HPFC_PORT_OK : HPFC_PORT_NO_DATA;
}

int hpfc_rdt_server_sample(hpfc_rdt_server *s, const double w[6], uint32_t status,
                           uint32_t ft_sequence)
{
    hpfc_rdt_record rec;
    double d[6];
    uint32_t r, dup_end, reo_end;
    int i, res = HPFC_PORT_OK, res2 = HPFC_PORT_OK;
    if (!s || !s->open) return HPFC_PORT_E_STATE;
    if (!w) return HPFC_PORT_E_ARG;
    for (i = 0; i < 6; ++i)
        if (!isfinite(w[i])) {
            set_err(s, "sample not finite", 0);
            return HPFC_PORT_E_ARG;
        }
    for (i = 0; i < 6; ++i) s->load[i] = w[i];
    s->have_load = 1;
    if (s->mode == HPFC_RDT_SERVER_IDLE) return HPFC_PORT_NO_DATA;

    for (i = 0; i < 6; ++i) d[i] = w[i] - s->bias[i];
    (void)hpfc_rdt_wrench_to_counts(&s->cfg.scale, d, rec.counts);
    rec.rdt_sequence = s->next_seq++;
    rec.ft_sequence = ft_sequence;
    rec.status = status;
    s->records++;

    r = (s->cfg.drop_permille | s->cfg.dup_permille | s->cfg.reorder_permille) ? roll(s)
                                                                                : 1000u;
    dup_end = s->cfg.drop_permille + s->cfg.dup_permille;
    reo_end = dup_end + s->cfg.reorder_permille;
    if (r < s->cfg.drop_permille) {
        s->dropped++;
    } else if (r < reo_end && r >= dup_end && !s->have_held) {
        s->held = rec;                   /* goes out after the next record sent */
        s->have_held = 1;
        s->reordered++;
    } else {
        res = emit(s, &rec);
        if (r >= s->cfg.drop_permille && r < dup_end) {
            res2 = emit(s, &rec);
            s->duplicated++;
        }
        if (res == HPFC_PORT_OK) res = res2;
        if (s->have_held) {
            s->have_held = 0;
            res2 = emit(s, &s->held);
            if (res == HPFC_PORT_OK) res = res2;
        }
    }

    if (!s->forever && s->remaining > 0u && --s->remaining == 0u) {
        /* sample_count reached: what is packed or held goes out, then the stream ends. */
        if (s->have_held) {
            s->have_held = 0;
            res2 = emit(s, &s->held);
            if (res == HPFC_PORT_OK) res = res2;
        }
        res2 = flush_pending(s);
        if (res == HPFC_PORT_OK) res = res2;
        s->mode = HPFC_RDT_SERVER_IDLE;
    }
    return res;
}

int hpfc_rdt_server_fd(const hpfc_rdt_server *s)
{
    return (s && s->open) ? s->fd : -1;
}

uint16_t hpfc_rdt_server_port(const hpfc_rdt_server *s)
{
    struct sockaddr_in a;
    socklen_t l = sizeof a;
    if (!s || !s->open) return 0;
    memset(&a, 0, sizeof a);
    if (getsockname(s->fd, (struct sockaddr *)&a, &l) < 0) return 0;
    return ntohs(a.sin_port);
}

int hpfc_rdt_server_streaming(const hpfc_rdt_server *s)
{
    return s && s->open && s->mode != HPFC_RDT_SERVER_IDLE;
}

void hpfc_rdt_server_close(hpfc_rdt_server *s)
{
    if (!s || !s->open) return;
    close(s->fd);
    s->fd = -1;
    s->open = 0;
    s->mode = HPFC_RDT_SERVER_IDLE;
}
