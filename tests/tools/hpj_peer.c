/* hpj-peer: a second HPJ controller for the shell tests (issue 12): handshakes every
 * --hello-ms, answers each state it gets with --v rad/s on joint --joint, and prints a
 * JSON line of what it sent and received. */
#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "jproto.h"

typedef struct {
    struct sockaddr_in robot;
    double local_port, n, joint, answer, v, duration, hello_ms;
} peer_opts;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int num(const char *s, double lo, double hi, double *out)
{
    char *e;
    double v = strtod(s, &e);
    if (e == s || *e || !(v >= lo && v <= hi)) return -1;
    *out = v;
    return 0;
}

static int robot_addr(const char *v, struct sockaddr_in *a)
{
    char host[64];
    const char *c = strrchr(v, ':');
    double port;
    if (!c || (size_t)(c - v) >= sizeof host || num(c + 1, 1, 65535, &port)) return -1;
    memcpy(host, v, (size_t)(c - v));
    host[c - v] = 0;
    a->sin_family = AF_INET;
    a->sin_port = htons((uint16_t)port);
    return inet_pton(AF_INET, host, &a->sin_addr) == 1 ? 0 : -1;
}

static int parse(int argc, char **argv, peer_opts *o)
{
    int i, bad = 0;
    for (i = 1; i + 1 < argc && !bad; i += 2) {
        const char *a = argv[i], *v = argv[i + 1];
        if (!strcmp(a, "--robot")) bad = robot_addr(v, &o->robot);
        else if (!strcmp(a, "--local-port")) bad = num(v, 0, 65535, &o->local_port);
        else if (!strcmp(a, "--n")) bad = num(v, 1, HPFC_JPROTO_MAX_N, &o->n);
        else if (!strcmp(a, "--joint")) bad = num(v, 1, HPFC_JPROTO_MAX_N, &o->joint);
        else if (!strcmp(a, "--answer")) bad = num(v, 0, 1, &o->answer);
        else if (!strcmp(a, "--v")) bad = num(v, -1e308, 1e308, &o->v);
        else if (!strcmp(a, "--duration")) bad = num(v, 0.01, 3600, &o->duration);
        else if (!strcmp(a, "--hello-ms")) bad = num(v, 1, 1e6, &o->hello_ms);
        else bad = -1;
    }
    return !bad && i == argc && o->robot.sin_family == AF_INET && o->joint <= o->n ? 0 : -1;
}

static int send_cmd(int fd, const peer_opts *o, uint32_t echo, uint32_t seq, double v)
{
    hpfc_jproto_cmd c;
    uint8_t b[HPFC_JPROTO_CMD_MAX_LEN];
    size_t len = 0;
    memset(&c, 0, sizeof c);
    c.n = (uint8_t)o->n;
    c.echo_cycle = echo;
    c.seq = seq;
    c.v[(int)o->joint - 1] = v;
    if (hpfc_jproto_encode_cmd(&c, b, sizeof b, &len) != HPFC_JPROTO_OK) return -1;
    return sendto(fd, b, len, 0, (const struct sockaddr *)&o->robot, sizeof o->robot) == (ssize_t)len
               ? 0 : -1;
}

int main(int argc, char **argv)
{
    peer_opts o;
    struct sockaddr_in local;
    socklen_t sl = (socklen_t)sizeof local;
    unsigned long sent = 0, states = 0, stopped = 0, faulted = 0;
    uint32_t seq = 0, last = 0;
    double t0, next_hello;
    int fd;
    memset(&o, 0, sizeof o);
    o.n = 7;
    o.joint = 1;
    o.duration = 1.0;
    o.hello_ms = 100.0;
    if (parse(argc, argv, &o)) {
        fprintf(stderr, "usage: hpj-peer --robot ADDR:PORT [--local-port P] [--n N] [--joint J] [--v X]\n"
                        "                [--answer 0|1] [--duration S] [--hello-ms N]\n");
        return 2;
    }
    fd = socket(AF_INET, SOCK_DGRAM, 0);
    memset(&local, 0, sizeof local);
    local.sin_family = AF_INET;
    local.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    local.sin_port = htons((uint16_t)o.local_port);
    if (fd < 0 || bind(fd, (struct sockaddr *)&local, sizeof local) != 0 ||
        getsockname(fd, (struct sockaddr *)&local, &sl) != 0) {
        fprintf(stderr, "hpj-peer: socket: %s\n", strerror(errno));
        return 3;
    }
    t0 = now_s();
    next_hello = t0;
    while (now_s() - t0 < o.duration) {
        struct pollfd p;
        uint8_t b[256];
        hpfc_jproto_state s;
        ssize_t r;
        if (now_s() >= next_hello) {
            /* the handshake: a zero command half the counter away from the last state */
            if (send_cmd(fd, &o, last + 0x80000000u, seq++, 0.0) == 0) sent++;
            next_hello += o.hello_ms * 1e-3;
        }
        p.fd = fd;
        p.events = POLLIN;
        p.revents = 0;
        if (poll(&p, 1, 1) <= 0) continue;
        r = recv(fd, b, sizeof b, 0);
        if (r < 0 || hpfc_jproto_decode_state(b, (size_t)r, (int)o.n, &s) != HPFC_JPROTO_OK) continue;
        states++;
        last = s.cycle;
        if (s.flags & HPFC_JPROTO_SF_STOPPED) stopped++;
        if (s.fault_mask) faulted++;
        if (o.answer > 0.0 && send_cmd(fd, &o, s.cycle, seq++, o.v) == 0) sent++;
    }
    printf("{\"local_port\":%u,\"sent\":%lu,\"states\":%lu,\"stopped_states\":%lu,\"fault_states\":%lu}\n",
           (unsigned)ntohs(local.sin_port), sent, states, stopped, faulted);
    close(fd);
    return 0;
}
