/* Robot side of HPJ v1 over UDP: the socket half around hpfc_jproto_robot. Only the
 * session's controller is listened to, each of its datagrams checked in full before
 * use; no heap in the receive path. */
#include "jproto_server.h"

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

/* At most this many datagrams per poll: a flood cannot hold the robot's cycle. */
#define HPFC_JPS_DRAIN_MAX 64

static void set_err(hpfc_jproto_server *s, const char *what, int e)
{
    (void)snprintf(s->err, sizeof s->err, "jproto server: %s: %s", what, strerror(e));
}

static void hold(hpfc_jproto_active_cmd *c, int n)
{
    memset(c, 0, sizeof *c);
    c->mode = HPFC_JPROTO_MODE_HOLD;
    c->n = n;
}

void hpfc_jproto_server_config_default(hpfc_jproto_server_config *cfg)
{
    if (!cfg) return;
    memset(cfg, 0, sizeof *cfg);
    cfg->bind_addr = "127.0.0.1";
    cfg->port = (uint16_t)HPFC_JPROTO_DEFAULT_PORT;
    cfg->peer_addr = NULL;
    cfg->peer_port = 0;
    cfg->n = 0;
    cfg->max_age = HPFC_JPROTO_DEFAULT_MAX_AGE;
    cfg->max_missed = HPFC_JPROTO_DEFAULT_MAX_MISSED;
    cfg->first_cycle = 0;
}

static int parse_addr(const char *a, uint16_t port, struct sockaddr_in *out)
{
    memset(out, 0, sizeof *out);
    out->sin_family = AF_INET;
    out->sin_port = htons(port);
    return inet_pton(AF_INET, a, &out->sin_addr) == 1 ? 0 : -1;
}

static hpfc_jproto_endpoint endpoint(const struct sockaddr_in *a)
{
    hpfc_jproto_endpoint e;
    e.addr = a->sin_addr.s_addr;
    e.port = a->sin_port;
    return e;
}

int hpfc_jproto_server_open(hpfc_jproto_server *s, const hpfc_jproto_server_config *cfg)
{
    struct sockaddr_in local;
    int fd, fl;
    if (!s) return HPFC_PORT_E_ARG;
    memset(s, 0, sizeof *s);
    s->fd = -1;
    s->limit_joint = -1;
    if (!cfg || hpfc_jproto_robot_init(&s->robot, cfg->n, cfg->max_age, cfg->max_missed,
                                  cfg->first_cycle) != HPFC_JPROTO_OK ||
        hpfc_jproto_robot_set_limits(&s->robot, &cfg->limits) != HPFC_JPROTO_OK) {
        (void)snprintf(s->err, sizeof s->err,
                       "jproto server: n 1..7, max_age < 2^31, finite limits >= 0 needed");
        return HPFC_PORT_E_ARG;
    }
    if (parse_addr(cfg->bind_addr ? cfg->bind_addr : "127.0.0.1", cfg->port, &local) != 0 ||
        (cfg->peer_addr && (cfg->peer_port == 0 ||
                            parse_addr(cfg->peer_addr, cfg->peer_port, &s->peer) != 0))) {
        (void)snprintf(s->err, sizeof s->err, "jproto server: bad address or peer port");
        return HPFC_PORT_E_ARG;
    }
    if (cfg->peer_addr) {
        hpfc_jproto_endpoint e = endpoint(&s->peer);
        hpfc_jproto_robot_set_peer(&s->robot, &e);
    }
    hold(&s->cmd, cfg->n);

    fd = socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0) {
        set_err(s, "socket", errno);
        return HPFC_PORT_E_IO;
    }
    fl = fcntl(fd, F_GETFL);
    if (fl < 0 || fcntl(fd, F_SETFL, fl | O_NONBLOCK) < 0 ||
        fcntl(fd, F_SETFD, FD_CLOEXEC) < 0) {
        set_err(s, "fcntl", errno);
        close(fd);
        return HPFC_PORT_E_IO;
    }
    if (bind(fd, (const struct sockaddr *)&local, sizeof local) != 0) {
        set_err(s, "bind", errno);
        close(fd);
        return HPFC_PORT_E_IO;
    }
    s->fd = fd;
    return HPFC_PORT_OK;
}

/* Keeps cmd in step with the rules: it is followed only while following() holds. */
static void note_stop(hpfc_jproto_server *s, int was_stopped)
{
    if (!was_stopped && s->robot.stopped) {
        ++s->stats.stops;
        hold(&s->cmd, s->robot.n);
    }
}

static void take(hpfc_jproto_server *s, const hpfc_jproto_cmd *m)
{
    int i;
    if (!hpfc_jproto_robot_following(&s->robot)) return;   /* stopped: checked, not followed */
    memset(&s->cmd, 0, sizeof s->cmd);
    s->cmd.mode = (m->flags & HPFC_JPROTO_CF_POSITION) ? HPFC_JPROTO_MODE_POSITION
                                                  : HPFC_JPROTO_MODE_VELOCITY;
    s->cmd.n = m->n;
    for (i = 0; i < m->n; ++i) s->cmd.v[i] = m->v[i];
    s->cmd.echo_cycle = m->echo_cycle;
    s->cmd.seq = m->seq;
}

int hpfc_jproto_server_poll(hpfc_jproto_server *s)
{
    int k, any = 0;
    if (!s || s->fd < 0) return HPFC_PORT_E_STATE;
    for (k = 0; k < HPFC_JPS_DRAIN_MAX; ++k) {
        struct sockaddr_in src;
        socklen_t sl = (socklen_t)sizeof src;
        hpfc_jproto_cmd m;
        hpfc_jproto_endpoint e;
        int rc, was, pinned;
        ssize_t r = recvfrom(s->fd, s->rx, sizeof s->rx, 0, (struct sockaddr *)&src, &sl);
        if (r < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK) break;
            if (errno == EINTR || errno == ECONNREFUSED) continue;
            set_err(s, "recvfrom", errno);
            return HPFC_PORT_E_IO;
        }
        ++s->stats.rx;
        if (sl < (socklen_t)sizeof src || src.sin_family != AF_INET) {
            ++s->stats.rejected;      /* no IPv4 source to pin or to compare */
            continue;
        }
        e = endpoint(&src);
        pinned = s->robot.pinned;
        was = s->robot.stopped;
        rc = hpfc_jproto_robot_rx(&s->robot, &e, s->rx, (size_t)r, &m);
        if (rc == HPFC_JPROTO_R_FOREIGN) {
            /* another process: nothing of it is read, and the session is not its */
            ++s->stats.foreign;
            s->last_foreign = src;
            continue;
        }
        if (!pinned && s->robot.pinned) s->peer = src;
        note_stop(s, was);
        switch (rc) {
        case HPFC_JPROTO_OK:
            ++s->stats.accepted;
            any = 1;
            take(s, &m);
            break;
        case HPFC_JPROTO_R_FUTURE: ++s->stats.future; break;
        case HPFC_JPROTO_R_STALE: ++s->stats.stale; break;
        case HPFC_JPROTO_R_REORDERED: case HPFC_JPROTO_R_DUPLICATE:
            ++s->stats.dup_or_reordered;
            break;
        case HPFC_JPROTO_R_LIMIT:
            ++s->stats.over_limit;
            (void)hpfc_jproto_robot_within(&s->robot, &m, &s->limit_joint);
            s->limit_value = s->limit_joint >= 0 ? m.v[s->limit_joint] : 0.0;
            break;
        default: ++s->stats.rejected; break;   /* failed to decode */
        }
        if (rc != HPFC_JPROTO_OK) s->last_reject = rc;
    }
    return any ? HPFC_PORT_OK : HPFC_PORT_NO_DATA;
}

int hpfc_jproto_server_send_state(hpfc_jproto_server *s, const double *q, const double *qd,
                             uint32_t enabled_mask, uint32_t fault_mask, uint64_t t_ns)
{
    hpfc_jproto_state st;
    size_t len = 0;
    ssize_t w;
    int i, rc, was, miss;
    if (!s || s->fd < 0) return HPFC_PORT_E_STATE;
    if (!q || !qd) return HPFC_PORT_E_ARG;
    for (i = 0; i < s->robot.n; ++i)
        if (!isfinite(q[i]) || !isfinite(qd[i])) {
            /* a robot side that cannot say where the arm is must not move it */
            ++s->stats.bad_states;
            hpfc_jproto_server_stop(s, HPFC_JPROTO_STOP_FAULT);
            (void)snprintf(s->err, sizeof s->err, "jproto server: joint %d not finite", i + 1);
            return HPFC_PORT_E_ARG;
        }
    memset(&st, 0, sizeof st);
    st.n = s->robot.n;
    for (i = 0; i < st.n; ++i) {
        st.q[i] = q[i];
        st.qd[i] = qd[i];
    }
    st.enabled_mask = enabled_mask;
    st.fault_mask = fault_mask;
    st.t_ns = t_ns;

    /* the cycle ending now is a miss exactly when begin_cycle will count one */
    miss = s->robot.sent && s->robot.armed && !s->robot.accepted_now;
    was = s->robot.stopped;
    st.cycle = hpfc_jproto_robot_begin_cycle(&s->robot);
    hpfc_jproto_robot_note_q(&s->robot, q);
    if (miss) ++s->stats.missed_cycles;
    note_stop(s, was);
    st.missed = s->robot.missed;
    st.flags = (uint8_t)(s->robot.stopped ? HPFC_JPROTO_SF_STOPPED : 0u);

    rc = hpfc_jproto_encode_state(&st, s->tx, sizeof s->tx, &len);
    if (rc != HPFC_JPROTO_OK) {
        (void)snprintf(s->err, sizeof s->err, "jproto server: state: %s", hpfc_jproto_rc_str(rc));
        return HPFC_PORT_E_ARG;
    }
    if (!s->robot.pinned) return HPFC_PORT_NO_DATA;
    w = sendto(s->fd, s->tx, len, 0, (const struct sockaddr *)&s->peer, sizeof s->peer);
    if (w < 0 || (size_t)w != len) {
        ++s->stats.send_errors;
        set_err(s, "sendto", w < 0 ? errno : EMSGSIZE);
        return HPFC_PORT_E_IO;
    }
    ++s->stats.states_sent;
    return HPFC_PORT_OK;
}

void hpfc_jproto_server_command(const hpfc_jproto_server *s, hpfc_jproto_active_cmd *out)
{
    if (!s || !out) return;
    *out = s->cmd;
    if (!hpfc_jproto_robot_following(&s->robot)) hold(out, s->robot.n);
}

int hpfc_jproto_server_stopped(const hpfc_jproto_server *s, int *reason)
{
    if (reason) *reason = s ? (int)s->robot.reason : (int)HPFC_JPROTO_STOP_NONE;
    return s ? s->robot.stopped : 0;
}

void hpfc_jproto_server_stop(hpfc_jproto_server *s, hpfc_jproto_stop_reason reason)
{
    int was;
    if (!s) return;
    was = s->robot.stopped;
    hpfc_jproto_robot_stop(&s->robot, reason);
    note_stop(s, was);
}

void hpfc_jproto_server_restart(hpfc_jproto_server *s)
{
    if (!s) return;
    hpfc_jproto_robot_restart(&s->robot);
    hold(&s->cmd, s->robot.n);
}

void hpfc_jproto_server_end_session(hpfc_jproto_server *s)
{
    if (!s) return;
    hpfc_jproto_robot_end_session(&s->robot);
    hold(&s->cmd, s->robot.n);
}

int hpfc_jproto_server_peer(const hpfc_jproto_server *s, struct sockaddr_in *out)
{
    if (!s || !s->robot.pinned) return 0;
    if (out) *out = s->peer;
    return 1;
}

uint32_t hpfc_jproto_server_missed(const hpfc_jproto_server *s)
{
    return s ? s->robot.missed : 0u;
}

uint32_t hpfc_jproto_server_cycle(const hpfc_jproto_server *s)
{
    return s ? s->robot.cycle : 0u;
}

uint16_t hpfc_jproto_server_port(const hpfc_jproto_server *s)
{
    struct sockaddr_in a;
    socklen_t sl = (socklen_t)sizeof a;
    if (!s || s->fd < 0) return 0;
    if (getsockname(s->fd, (struct sockaddr *)&a, &sl) != 0) return 0;
    return ntohs(a.sin_port);
}

void hpfc_jproto_server_close(hpfc_jproto_server *s)
{
    if (!s) return;
    if (s->fd >= 0) close(s->fd);
    s->fd = -1;
}
