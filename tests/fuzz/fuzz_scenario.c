/* Fuzz harness: scenario files of hpfc-sim (host/scenario.c, docs/scenarios.md). The
 * input is a file's bytes, loaded over the defaults from a real file. Checked:
 * - a refused file gives -1 and "PATH:..." in err; a file with a NUL byte is refused
 *   (a C string would silently cut that line);
 * - an accepted file gives finite numbers everywhere (the reference yaw may be NaN:
 *   "initial"), counts within their arrays, and every number within the range
 *   docs/scenarios.md gives it: positions within 3 m of the work frame, box sizes in
 *   (0, 2] m, angles within 2 pi, q0 and the soft limits within the arm's limits, the
 *   sensor's bias and range, the payload's centre of mass; and every number of an
 *   accepted file is written in the decimal grammar (no hex, inf, nan) in lists without
 *   empty items (a UTF-8 BOM may start the file);
 * - the file and --set agree: applying the file's "key = value" lines one by one as
 *   sim_scenario_set("section.key=value") gives the same scenario, and fails exactly
 *   when the file fails (for files without [obstacle] sections, which --set cannot
 *   create);
 * - a key sets its own fields and nothing else: in an accepted file every key holds
 *   what its last assignment alone makes of the defaults, and neighbouring
 *   assignments to different keys commute (A then B = B then A);
 * - the final check never crashes and says why it refuses. */
#include "fuzz.h"

#include <math.h>
#include <unistd.h>

#include "scenario.h"

#define MAX_ASSIGN 48
#define SET_MAX 511     /* sim_scenario_set takes up to 511 characters */

static sim_scenario def, a, b, t;
static hpfc_chain arm;
static int have_def;
static char path[64];
static int fd = -1;

static void setup(void)
{
    char err[256], tmpl[] = "/dev/shm/hpfc-fuzz-scenario.XXXXXX";
    if (have_def) return;
    FUZZ_CHECK(sim_scenario_default(&def, err, sizeof err) == 0);
    FUZZ_CHECK(hpfc_robot_sawyer(&arm) == HPFC_OK);
    /* An unlinked temporary file, reopened by name through /proc: nothing is left
     * behind whatever ends the process. In memory where there is /dev/shm: on ext4
     * every close of a file truncated to zero starts a write-back. */
    fd = mkstemp(tmpl);
    if (fd < 0) {
        memcpy(tmpl, "/tmp/hpfc-fuzz-scenario.XXXXXX", sizeof "/tmp/hpfc-fuzz-scenario.XXXXXX");
        fd = mkstemp(tmpl);
    }
    FUZZ_CHECK(fd >= 0);
    (void)unlink(tmpl);
    snprintf(path, sizeof path, "/proc/self/fd/%d", fd);
    have_def = 1;
}

static void write_file(const uint8_t *data, size_t size)
{
    size_t off = 0;
    FUZZ_CHECK(ftruncate(fd, 0) == 0);
    while (off < size) {
        ssize_t w = pwrite(fd, data + off, size - off, (off_t)off);
        FUZZ_CHECK(w > 0);
        off += (size_t)w;
    }
}

static int finite_all(const double *v, int n)
{
    int i;
    for (i = 0; i < n; ++i)
        if (!isfinite(v[i])) return 0;
    return 1;
}

/* The ranges of docs/scenarios.md ("Values"); positions are checked relative to the
 * work frame's origin, with room for the round-off of moving them with run.q0. */
#define REACH 3.0
#define SIZE_MAX_M 2.0
#define TURN 6.283185307179586
#define SLACK 1e-9

static int within(const double *v, int n, double lo, double hi)
{
    int i;
    for (i = 0; i < n; ++i)
        if (!(v[i] >= lo && v[i] <= hi)) return 0;
    return 1;
}

/* A point x y z, or an area x0 y0 x1 y1 (n = 4), of the base frame: within the reach
 * of the work frame's origin. */
static int near_origin(const sim_scenario *s, const double *v, int n)
{
    int i;
    for (i = 0; i < n; ++i)
        if (!(fabs(v[i] - s->tcp0[n == 4 ? i % 2 : i]) <= REACH + SLACK)) return 0;
    return 1;
}

static void check_body(const sim_scenario *s, const sim_body *bd)
{
    int k;
    FUZZ_CHECK(finite_all(bd->center, 3) && finite_all(bd->rpy, 3) && finite_all(bd->size, 3));
    FUZZ_CHECK(within(bd->size, 3, 1e-300, SIZE_MAX_M));
    FUZZ_CHECK(near_origin(s, bd->center, 3) && within(bd->rpy, 3, -TURN, TURN));
    FUZZ_CHECK(isfinite(bd->k) && isfinite(bd->d) && isfinite(bd->k_rot) &&
               isfinite(bd->d_rot) && isfinite(bd->mu));
    FUZZ_CHECK(!isnan(bd->t_on) && !isnan(bd->t_off));
    FUZZ_CHECK(bd->motion.nkeys >= 0 && bd->motion.nkeys <= SIM_MAX_KEYS);
    for (k = 0; k < bd->motion.nkeys; ++k) {
        FUZZ_CHECK(isfinite(bd->motion.key[k].t) && bd->motion.key[k].t >= 0.0 &&
                   bd->motion.key[k].t <= 1e6);
        FUZZ_CHECK(within(bd->motion.key[k].d, 3, -REACH, REACH) &&
                   within(bd->motion.key[k].d + 3, 3, -TURN, TURN));
        if (k) FUZZ_CHECK(bd->motion.key[k - 1].t <= bd->motion.key[k].t); /* sorted */
    }
}

/* What an accepted scenario must look like. */
static void check_loaded(const sim_scenario *s)
{
    const hpfc_params *p = &s->params;
    int i;
    char err[256];
    FUZZ_CHECK(memchr(s->name, '\0', sizeof s->name) != NULL);
    FUZZ_CHECK(s->plant == SIM_PLANT_ODE || s->plant == SIM_PLANT_CVODE);
    FUZZ_CHECK((int)s->ref >= 0 && (int)s->ref < 16); /* one of the sim_ref_kind values */
    FUZZ_CHECK(isfinite(s->duration) && isfinite(s->plant_dt) && isfinite(s->bias_time));
    FUZZ_CHECK(finite_all(s->q0, HPFC_MAX_DOF));
    for (i = 0; i < arm.n; ++i) {
        const hpfc_joint *J = &arm.joint[i];
        FUZZ_CHECK(s->q0[i] >= J->lower && s->q0[i] <= J->upper);
        FUZZ_CHECK(isnan(s->soft_lower[i]) || (s->soft_lower[i] >= J->lower && s->soft_lower[i] <= J->upper));
        FUZZ_CHECK(isnan(s->soft_upper[i]) || (s->soft_upper[i] >= J->lower && s->soft_upper[i] <= J->upper));
    }
    FUZZ_CHECK(isfinite(p->Ts) && isfinite(p->Fz_ref) && finite_all(p->K_eq, 3) &&
               finite_all(p->W_eq, 3) && finite_all(p->q0, HPFC_MAX_DOF));
    FUZZ_CHECK(isfinite(s->ref_radius) && isfinite(s->ref_period) && isfinite(s->ref_phase));
    FUZZ_CHECK(finite_all(s->ref_center, 2) && within(s->ref_center, 2, -REACH, REACH));
    FUZZ_CHECK(!isinf(s->ref_yaw)); /* NaN means "initial" */
    FUZZ_CHECK(isfinite(s->ref_width) && isfinite(s->ref_height) && isfinite(s->ref_spacing) &&
               isfinite(s->ref_speed) && isfinite(s->ref_accel));
    FUZZ_CHECK(s->n_way >= 0 && s->n_way <= SIM_MAX_WAYPOINTS);
    for (i = 0; i < s->n_way; ++i) FUZZ_CHECK(within(s->way[i], 2, -REACH, REACH));
    check_body(s, &s->scene.target);
    FUZZ_CHECK(s->scene.nobst >= 0 && s->scene.nobst <= SIM_MAX_OBST);
    for (i = 0; i < s->scene.nobst; ++i) check_body(s, &s->scene.obst[i]);
    FUZZ_CHECK(isfinite(s->scene.tool_radius) && isfinite(s->scene.tool_length) &&
               isfinite(s->scene.tool_mass) && isfinite(s->scene.gravity) &&
               isfinite(s->scene.servo_tau) && isfinite(s->scene.dist_amp) &&
               isfinite(s->scene.dist_freq) && isfinite(s->scene.v_slip));
    FUZZ_CHECK(isfinite(s->sensor.rate_hz) && finite_all(s->sensor.bias, 6) &&
               finite_all(s->sensor.noise, 6) && finite_all(s->sensor.resolution, 6) &&
               finite_all(s->sensor.range, 6) && isfinite(s->sensor.wc_hz));
    FUZZ_CHECK(within(s->sensor.bias, 6, -1e4, 1e4) && within(s->sensor.range, 6, 0.0, 1e5));
    FUZZ_CHECK(s->n_obst_area >= 0 && s->n_obst_area <= SIM_MAX_OBST);
    for (i = 0; i < s->n_obst_area; ++i) {
        FUZZ_CHECK(finite_all(s->obst_area[i], 4) && near_origin(s, s->obst_area[i], 4));
        FUZZ_CHECK(s->obst_area[i][0] <= s->obst_area[i][2] &&
                   s->obst_area[i][1] <= s->obst_area[i][3]);
    }
    FUZZ_CHECK(s->payload_comp == 0 || s->payload_comp == 1);
    FUZZ_CHECK(isfinite(s->payload.mass) && within(s->payload.com, 3, -1.0, 1.0));
    FUZZ_CHECK(isfinite(s->Fz_stop) && isfinite(s->Fxy_stop));
    err[0] = '\0';
    i = sim_scenario_check(s, err, sizeof err);
    FUZZ_CHECK(i == 0 || (i == -1 && err[0] != '\0'));
}

/* ---- the file as --set assignments ---- */

typedef struct {
    char text[SET_MAX + 2];   /* "section.key=value" */
    char canon[96];           /* which fields it sets: "section.key" with aliases resolved */
} assign;

static assign as[MAX_ASSIGN];

static int known_section(const char *s)
{
    static const char *const names[] = {"run", "controller", "reference", "target", "plant",
                                        "sensor", "metrics", "safety", "payload", "mode",
                                        "joints"};
    size_t i;
    for (i = 0; i < sizeof names / sizeof names[0]; ++i)
        if (!strcmp(s, names[i])) return 1;
    return 0;
}

static char *trim(char *p)
{
    char *e;
    while (*p == ' ' || *p == '\t') ++p;
    e = p + strlen(p);
    while (e > p && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r' || e[-1] == '\n')) *--e = 0;
    return p;
}

/* The key lines of the file as assignments. Returns how many, or -1 when the file has
 * something --set cannot express (an [obstacle], a line the loader refuses for its
 * syntax alone, a NUL, an over-long line). */
static int to_assignments(const uint8_t *data, size_t size, int *n_out)
{
    char line[1100], sec[40] = "";
    size_t i = 0;
    int n = 0;
    *n_out = 0;
    /* the loader skips a byte order mark at the start of the file; --set never has one */
    if (size >= 3 && !memcmp(data, "\xEF\xBB\xBF", 3)) i = 3;
    while (i < size) {
        size_t k = 0;
        char *p, *eq, *hash, *key, *val, *dot;
        while (i < size && data[i] != '\n') {
            if (data[i] == 0u || k >= 1022) return -1;
            line[k++] = (char)data[i++];
        }
        if (i < size) ++i; /* the newline */
        line[k] = '\0';
        hash = strchr(line, '#');
        if (hash) *hash = '\0';
        p = trim(line);
        if (!*p) continue;
        if (*p == '[') {
            char *close = strchr(p, ']');
            if (!close || close[1] || close - p - 1 <= 0 || close - p - 1 >= 32) return -1;
            *close = '\0';
            snprintf(sec, sizeof sec, "%s", trim(p + 1));
            if (!known_section(sec)) return -1; /* [obstacle] too: --set cannot add one */
            continue;
        }
        eq = strchr(p, '=');
        if (!eq || !sec[0]) return -1;
        *eq = '\0';
        key = trim(p);
        val = trim(eq + 1);
        if (n == MAX_ASSIGN) return -1;
        if (strlen(sec) + strlen(key) + strlen(val) + 2 > SET_MAX) return -1;
        snprintf(as[n].text, sizeof as[n].text, "%s.%s=%s", sec, key, val);
        /* Aliases and sub-keys: K_eq.z is part of K_eq, q0.3 of q0, run.Ts is
         * controller.Ts, eq is eq_mode. */
        dot = strchr(key, '.');
        if (dot) *dot = '\0';
        if (!strcmp(sec, "run") && !strcmp(key, "Ts")) snprintf(as[n].canon, sizeof as[n].canon, "controller.Ts");
        else if (!strcmp(sec, "controller") && !strcmp(key, "eq")) snprintf(as[n].canon, sizeof as[n].canon, "controller.eq_mode");
        else if (!strcmp(sec, "controller") && !strcmp(key, "in")) snprintf(as[n].canon, sizeof as[n].canon, "controller.in_mode");
        else snprintf(as[n].canon, sizeof as[n].canon, "%.39s.%.50s", sec, key);
        ++n;
        *n_out = n;
    }
    return n;
}

/* Keys whose value is a word, not numbers; [controller] has the params reader's own
 * syntax (modes, a track mask that may be 0x hex), fuzzed by fuzz_params. */
static int numeric_key(const char *canon)
{
    static const char *const words[] = {"run.name", "run.plant", "reference.type",
                                        "reference.start", "reference.yaw",
                                        "reference.frame", "target.shape", "target.file",
                                        "obstacle.shape", "obstacle.file"};
    size_t i;
    if (!strncmp(canon, "controller.", 11)) return 0;
    for (i = 0; i < sizeof words / sizeof words[0]; ++i)
        if (!strcmp(canon, words[i])) return 0;
    return 1;
}

/* An accepted number list: decimal characters only, and no empty item between,
 * before or after its commas. */
static void check_number_text(const assign *x)
{
    const char *v = strchr(x->text, '=') + 1, *p;
    int seen = 0;
    if (!numeric_key(x->canon)) return;
    for (p = v; *p; ++p) {
        FUZZ_CHECK(strchr("0123456789+-.eE \t,", *p) != NULL);
        if (*p == ',') {
            FUZZ_CHECK(seen);
            seen = 0;
        } else if (*p != ' ' && *p != '\t') {
            seen = 1;
        }
    }
    FUZZ_CHECK(seen);
}

static int set_ok(sim_scenario *s, const char *text)
{
    char err[512];
    err[0] = '\0';
    if (sim_scenario_set(s, text, err, sizeof err) == 0) return 1;
    FUZZ_CHECK(err[0] != '\0');
    return 0;
}

/* Keys whose every assignment adds an item: several of them are all kept. */
static int appends(const char *canon)
{
    return !strcmp(canon, "reference.point") || !strcmp(canon, "metrics.obstacle_area") ||
           !strcmp(canon, "target.key");
}

/* 1 when every byte that t (one assignment over the defaults d) changed holds the same
 * in s. A scenario is 171 KB, mostly the shape pool; blocks where t equals d or s equals
 * t cannot break the rule, and memcmp skips them without the fuzzer's per-byte
 * comparison hooks (the byte loop over all of it was half of each input's time). */
#define KEEP_BLOCK 1024u
static int keeps(const unsigned char *ps, const unsigned char *pt, const unsigned char *pd,
                 size_t size)
{
    size_t i, j, len;
    for (i = 0; i < size; i += len) {
        len = size - i < KEEP_BLOCK ? size - i : KEEP_BLOCK;
        if (!memcmp(pt + i, pd + i, len) || !memcmp(ps + i, pt + i, len)) continue;
        for (j = i; j < i + len; ++j)
            if (pt[j] != pd[j] && ps[j] != pt[j]) return 0;
    }
    return 1;
}

/* run.q0 and the arm (robot.*) move the work frame, and with it every position other keys
 * place (docs/scenarios.md): those fields are both theirs and the placing keys'. So t, made
 * of one key over the defaults, is put in s's frame first, as the reader would: for run.q0
 * or robot.*, with s's work-frame offsets at t's own TCP; for a key that placed the target
 * (its offset differs from the default's), with t's offset at s's TCP. The comparison
 * then checks that s's positions are exactly its TCP plus the last offset given (they
 * depend on the last q0 only), and every other field as for any key. Obstacles do not
 * occur here ([obstacle] files are not turned into assignments); obstacle areas append. */
static void place_as(sim_scenario *to, const sim_scenario *from, int frame_key)
{
    int i, k;
    if (frame_key) {
        memcpy(to->target_w, from->target_w, sizeof to->target_w);
        memcpy(to->obst_w, from->obst_w, sizeof to->obst_w);
        memcpy(to->obst_area_w, from->obst_area_w, sizeof to->obst_area_w);
        for (i = 0; i < 3; ++i) {
            to->scene.target.center[i] = to->tcp0[i] + to->target_w[i];
            for (k = 0; k < to->scene.nobst && k < from->scene.nobst; ++k)
                to->scene.obst[k].center[i] = to->tcp0[i] + to->obst_w[k][i];
        }
        for (k = 0; k < to->n_obst_area && k < from->n_obst_area; ++k)
            for (i = 0; i < 4; ++i) to->obst_area[k][i] = to->tcp0[i % 2] + to->obst_area_w[k][i];
    } else if (memcmp(to->target_w, def.target_w, sizeof def.target_w) != 0) {
        for (i = 0; i < 3; ++i) to->scene.target.center[i] = from->tcp0[i] + to->target_w[i];
    }
}

static int moves_frame(const char *canon)
{
    return !strcmp(canon, "run.q0") || !strncmp(canon, "robot.", 6);
}

/* In the scenario s made of all n assignments, every key holds what its last assignment
 * alone makes of the defaults: no key changes another key's fields. */
static void check_last_wins(const sim_scenario *s, int n)
{
    const unsigned char *ps = (const unsigned char *)s, *pd = (const unsigned char *)&def;
    const unsigned char *pt = (const unsigned char *)&t;
    int k, j;
    for (k = 0; k < n; ++k) {
        for (j = k + 1; j < n; ++j)
            if (!strcmp(as[j].canon, as[k].canon)) break;
        if (j < n || appends(as[k].canon)) continue;
        memcpy(&t, &def, sizeof t);
        FUZZ_CHECK(set_ok(&t, as[k].text));
        place_as(&t, s, moves_frame(as[k].canon));
        if (!keeps(ps, pt, pd, sizeof t)) {
            fprintf(stderr, "contract violated: a key keeps its last value: '%s' is "
                    "undone by a later assignment to another key\n", as[k].text);
            abort();
        }
    }
}

/* Neighbouring assignments to different keys commute. */
static void check_commute(int n)
{
    int i;
    for (i = 0; i + 1 < n; ++i) {
        if (!strcmp(as[i].canon, as[i + 1].canon)) continue;
        memcpy(&a, &def, sizeof a);
        memcpy(&b, &def, sizeof b);
        if (!set_ok(&a, as[i].text) || !set_ok(&b, as[i + 1].text)) continue;
        FUZZ_CHECK(set_ok(&a, as[i + 1].text));
        FUZZ_CHECK(set_ok(&b, as[i].text));
        if (memcmp(&a, &b, sizeof a) != 0) {
            fprintf(stderr, "contract violated: assignments to different keys commute: "
                    "'%s' and '%s' do not\n", as[i].text, as[i + 1].text);
            abort();
        }
    }
}

/* 1 when an assignment names a file by a relative path (a part's file, a URDF): read
 * from a scenario file it is that file's neighbour, given by --set the working
 * directory's (docs/scenarios.md), so the two readings may differ by design. */
static int names_relative_file(int n)
{
    int k;
    for (k = 0; k < n; ++k) {
        const char *eq = strchr(as[k].text, '=');
        const char *dot = strchr(as[k].text, '.');
        size_t kl;
        if (eq == NULL || dot == NULL || dot > eq || eq[1] == '/') continue;
        kl = (size_t)(eq - dot - 1);
        if ((kl == 4 && !strncmp(dot + 1, "file", 4)) || (kl == 5 && !strncmp(dot + 1, "model", 5)))
            return 1;
    }
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[512];
    int rc, n = 0, k, all;
    setup();
    write_file(data, size);
    memcpy(&a, &def, sizeof a);
    err[0] = '\0';
    rc = sim_scenario_load(&a, path, err, sizeof err);
    FUZZ_CHECK(rc == 0 || rc == -1);
    if (memchr(data, '\0', size)) FUZZ_CHECK(rc == -1);
    if (rc == 0) check_loaded(&a);
    else FUZZ_CHECK(strncmp(err, path, strlen(path)) == 0 && err[strlen(path)] == ':');
    /* Every line as a --set string of its own (obstacleN.key, malformed ones): an
     * answer, and a message with every refusal. */
    {
        char line[SET_MAX + 40];
        size_t i = 0, lines = 0;
        while (i < size && lines < 16) {
            size_t m = 0;
            while (i < size && data[i] != '\n') {
                if (m < sizeof line - 1) line[m++] = (char)data[i];
                ++i;
            }
            ++i;
            line[m] = '\0';
            ++lines;
            memcpy(&b, &def, sizeof b);
            (void)set_ok(&b, line);
        }
    }
    if (to_assignments(data, size, &n) < 0) return 0;
    /* The file again, one --set at a time. */
    memcpy(&b, &def, sizeof b);
    all = 1;
    for (k = 0; k < n && all; ++k) all = set_ok(&b, as[k].text);
    if (!names_relative_file(n)) {
        FUZZ_CHECK(all == (rc == 0));
        if (rc == 0) {
            FUZZ_CHECK(memcmp(&a, &b, sizeof a) == 0);
            check_last_wins(&a, n);
            for (k = 0; k < n; ++k) check_number_text(&as[k]);
        }
    }
    check_commute(n);
    return 0;
}
