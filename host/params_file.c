/* Parameters files and key=value assignments for the host tools (params_file.h). One
 * table maps every key to its hpfc_params field, so a new field needs one line here;
 * all parsing is into temporaries and committed only when the whole input is good. */
#include "params_file.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "csv.h"
#include "err_msg.h"
#include "input_file.h"

typedef enum {
    KT_REAL,    /* one double */
    KT_VEC3,    /* double[3], [z a b] */
    KT_QVEC,    /* double[HPFC_MAX_DOF], n used */
    KT_EQ,      /* hpfc_eq_mode by name */
    KT_IN,      /* hpfc_in_mode by name */
    KT_MASK     /* unsigned track_mask */
} key_type;

typedef struct {
    const char *name;
    key_type type;
    size_t off;
} key_desc;

#define KR(f) {#f, KT_REAL, offsetof(hpfc_params, f)}
#define KV(f) {#f, KT_VEC3, offsetof(hpfc_params, f)}

/* In the order of hpfc_params, so a reviewer can check it against params.h. */
static const key_desc keys[] = {
    KR(Ts), KR(wc_hz), KR(torque_scale),
    {"eq_mode", KT_EQ, offsetof(hpfc_params, eq_mode)},
    {"in_mode", KT_IN, offsetof(hpfc_params, in_mode)},
    KR(Fz_ref), KR(Fxy_max), KV(K_eq), KR(K_in), KR(u_plus), KV(W_eq), KR(W_in),
    KV(Ks_eq), KR(Ks_xy), KV(K_ss), KR(K_sp), KV(K_qc), KR(K_t), KV(K_st),
    KR(st_int_max), KR(st_sat), KR(Fxy_eps), KR(in_rate_floor), KR(ff_tilt), KR(bias_accel), KR(in_brake), KR(in_brake_max),
    {"track_mask", KT_MASK, offsetof(hpfc_params, track_mask)},
    KR(K_Tv), KR(K_Tp), KR(u_plus_T), KR(e_pos_max), KR(e_rot_max),
    KR(K_3v), KR(K_3p),
    {"q0", KT_QVEC, offsetof(hpfc_params, q0)},
    KR(pinv_rtol), KR(pinv_atol), KR(dls_eps), KR(dls_lambda), KR(dt_min_ratio), KR(dt_max_ratio), KR(q_margin),
    KR(qd_ratio),
    KR(F_contact_on), KR(F_contact_off), KR(t_contact_loss), KR(v_approach),
    KR(a_approach), KR(approach_max), KR(approach_align), KR(v_retract), KR(retract_dist),
    KR(jl_margin), KR(K_jl), KR(u_jl), KR(K_sj), KR(vel_ratio), KR(qdd_max), KR(v_tcp_max),
    KR(sup_enable), KR(sup_t_window), KR(sup_f_lo), KR(sup_f_hi), KR(sup_threshold),
    KR(sup_calm), KR(sup_t_hold), KR(sup_factor), KR(sup_scale_min), KR(sup_t_recover),
    KR(sup_t_stop), KR(sup_stop_index),
};

#define NKEYS (sizeof keys / sizeof keys[0])
/* Most list items any key takes, plus one so that "too many" is seen as such. */
#define LIST_MAX (PARAMS_LIST_MAX + 1)

static int is_blank(char c) { return c == ' ' || c == '\t'; }

/* Trims blanks at both ends of the NUL-terminated s in place and returns its start. */
static char *trim(char *s)
{
    char *e;
    while (is_blank(*s)) ++s;
    e = s + strlen(s);
    while (e > s && is_blank(e[-1])) --e;
    *e = '\0';
    return s;
}

static double *field_d(hpfc_params *p, size_t off)
{
    return (double *)(void *)((char *)p + off);
}

static const double *field_cd(const hpfc_params *p, size_t off)
{
    return (const double *)(const void *)((const char *)p + off);
}

/* Splits s in place into items separated by commas (or '|' if bar) and/or blanks.
 * 0 on success; -1 for an empty item (",," or a leading/trailing separator), with
 * *count its 1-based position; -2 for more than max items. */
static int split_list(char *s, char **tok, int max, int *count, int bar)
{
    char *p = s;
    *count = 0;
    while (is_blank(*p)) ++p;
    if (*p == '\0') return 0;
    for (;;) {
        char *start = p, *endtok, *q;
        char sep;
        while (*p != '\0' && !is_blank(*p) && *p != ',' && !(bar && *p == '|')) ++p;
        if (p == start) {
            ++*count;
            return -1;
        }
        if (*count >= max) return -2;
        tok[(*count)++] = start;
        endtok = p;
        q = p;
        while (is_blank(*q)) ++q;
        sep = *q;
        if (sep == ',' || (bar && sep == '|')) {
            ++q;
            while (is_blank(*q)) ++q;
            if (*q == '\0') {
                ++*count;
                return -1;
            }
        }
        *endtok = '\0';
        if (sep == '\0') return 0;
        p = q;
    }
}

int hpfc_params_parse_list(const char *value, double *out, int want, char *err,
                           size_t errlen)
{
    char buf[PARAMS_FILE_LINE_MAX];
    char *tok[LIST_MAX];
    int cnt = 0, i, r;
    if (value == NULL || out == NULL || want < 1 || want > PARAMS_LIST_MAX) {
        return host_fail(err, errlen, "internal error: bad list request");
    }
    if (strlen(value) >= sizeof buf) return host_fail(err, errlen, "value too long");
    strcpy(buf, value);
    r = split_list(buf, tok, LIST_MAX, &cnt, 0);
    if (r == -1) return host_fail(err, errlen, "empty item %d in the list '%s'", cnt, value);
    if (r == -2) {
        return host_fail(err, errlen, "expected %d number%s, got more than %d", want,
                         want == 1 ? "" : "s", LIST_MAX);
    }
    if (cnt != want) {
        return host_fail(err, errlen, "expected %d number%s, got %d", want, want == 1 ? "" : "s",
                         cnt);
    }
    for (i = 0; i < cnt; ++i) {
        csv_num_result nr = csv_parse_double(tok[i], &out[i]);
        if (nr != CSV_NUM_OK) {
            return host_fail(err, errlen, "'%s': %s", tok[i], csv_num_result_str(nr));
        }
    }
    return 0;
}

/* Parses exactly want numbers from value into out; messages start with the key. */
static int parse_numbers(const char *key, const char *value, double *out, int want,
                         char *err, size_t errlen)
{
    char msg[PARAMS_FILE_LINE_MAX + 64];
    if (hpfc_params_parse_list(value, out, want, msg, sizeof msg) == 0) return 0;
    return host_fail(err, errlen, "%s: %s", key, msg);
}

static int parse_mask(const char *key, char *value, unsigned *mask, char *err,
                      size_t errlen)
{
    static const char *const names[6] = {"x", "y", "z", "rx", "ry", "rz"};
    char *tok[8];
    int cnt = 0, i, j, r;
    unsigned m = 0;
    if (value[0] >= '0' && value[0] <= '9') {
        /* base 0 would read a leading 0 as octal; only decimal and 0x are meant. */
        int hex = value[0] == '0' && (value[1] == 'x' || value[1] == 'X');
        const char *digits = hex ? value + 2 : value;
        char *end = NULL;
        unsigned long v;
        if (*digits == '\0' || *digits == '+' || *digits == '-' || is_blank(*digits)) {
            return host_fail(err, errlen, "%s: '%s' is not a number", key, value);
        }
        errno = 0;
        v = strtoul(digits, &end, hex ? 16 : 10);
        if (*end != '\0') return host_fail(err, errlen, "%s: '%s' is not a number", key, value);
        if (errno == ERANGE || v > 0x3fUL) {
            return host_fail(err, errlen, "%s: %s is out of 0..63", key, value);
        }
        *mask = (unsigned)v;
        return 0;
    }
    {
        char text[PARAMS_FILE_LINE_MAX];
        snprintf(text, sizeof text, "%s", value);
        r = split_list(value, tok, 8, &cnt, 1);
        if (r == -1) return host_fail(err, errlen, "%s: empty item %d in the list '%s'", key, cnt,
                                      text);
        if (r == -2) return host_fail(err, errlen, "%s: too many items in the list '%s'", key,
                                      text);
    }
    if (cnt == 1 && strcmp(tok[0], "none") == 0) {
        *mask = 0;
        return 0;
    }
    for (i = 0; i < cnt; ++i) {
        for (j = 0; j < 6; ++j) {
            if (strcmp(tok[i], names[j]) == 0) break;
        }
        if (j == 6) {
            return host_fail(err, errlen,
                             "%s: unknown component '%s' (x, y, z, rx, ry, rz, or none alone)",
                             key, tok[i]);
        }
        m |= 1u << j;
    }
    *mask = m;
    return 0;
}

/* Resolves key (with an optional .sub) to its table entry and element: *sub is -1 for
 * the whole field, else the element index. */
static int find_key(const char *key, int n, int *kidx, int *sub, char *err,
                    size_t errlen)
{
    const char *dot = strchr(key, '.');
    size_t blen = dot ? (size_t)(dot - key) : strlen(key);
    size_t i;
    *sub = -1;
    for (i = 0; i < NKEYS; ++i) {
        if (strlen(keys[i].name) == blen && strncmp(keys[i].name, key, blen) == 0) break;
    }
    if (i == NKEYS) return host_fail(err, errlen, "unknown key '%s'", key);
    *kidx = (int)i;
    if (dot == NULL) return 0;
    dot++;
    if (keys[i].type == KT_VEC3) {
        if (strcmp(dot, "z") == 0) *sub = HPFC_CEQ_Z;
        else if (strcmp(dot, "a") == 0) *sub = HPFC_CEQ_A;
        else if (strcmp(dot, "b") == 0) *sub = HPFC_CEQ_B;
        else return host_fail(err, errlen, "unknown key '%s' (%s.z, %s.a or %s.b)", key,
                              keys[i].name, keys[i].name, keys[i].name);
        return 0;
    }
    if (keys[i].type == KT_QVEC) {
        /* One or two plain digits: HPFC_MAX_DOF is far below 100. */
        if (dot[0] >= '0' && dot[0] <= '9' &&
            (dot[1] == '\0' || (dot[1] >= '0' && dot[1] <= '9' && dot[2] == '\0'))) {
            int k = dot[0] - '0';
            if (dot[1] != '\0') k = 10 * k + (dot[1] - '0');
            if (k < n) {
                *sub = k;
                return 0;
            }
        }
        return host_fail(err, errlen, "unknown key '%s' (%s.0 .. %s.%d for %d joints)", key,
                         keys[i].name, keys[i].name, n - 1, n);
    }
    return host_fail(err, errlen, "unknown key '%s' (%s takes no .suffix)", key, keys[i].name);
}

static int set_kv(hpfc_params *p, int n, const char *key_in, const char *value_in,
                  int *kidx_out, int *sub_out, char *err, size_t errlen)
{
    char key[128];
    char value[PARAMS_FILE_LINE_MAX];
    char *k, *v;
    size_t klen;
    int kidx = 0, sub = -1;
    const key_desc *d;
    double nums[LIST_MAX];
    if (p == NULL || key_in == NULL || value_in == NULL) {
        return host_fail(err, errlen, "internal error: NULL argument");
    }
    if (n < 1 || n > HPFC_MAX_DOF) {
        return host_fail(err, errlen, "joint count %d outside 1..%d", n, HPFC_MAX_DOF);
    }
    /* The key's length without the blanks around it: a --set with leading blanks must
     * not fail where the same line in a file (trimmed first) is taken. */
    while (is_blank(*key_in)) ++key_in;
    klen = strlen(key_in);
    while (klen > 0 && is_blank(key_in[klen - 1])) --klen;
    if (klen >= sizeof key) return host_fail(err, errlen, "key too long");
    if (strlen(value_in) >= sizeof value) return host_fail(err, errlen, "value too long");
    memcpy(key, key_in, klen);
    key[klen] = '\0';
    strcpy(value, value_in);
    k = trim(key);
    v = trim(value);
    if (*k == '\0') return host_fail(err, errlen, "empty key");
    if (find_key(k, n, &kidx, &sub, err, errlen) != 0) return -1;
    if (*v == '\0') return host_fail(err, errlen, "%s: missing value", k);
    d = &keys[kidx];
    switch (d->type) {
    case KT_REAL:
        if (parse_numbers(k, v, nums, 1, err, errlen) != 0) return -1;
        *field_d(p, d->off) = nums[0];
        break;
    case KT_VEC3:
        if (parse_numbers(k, v, nums, sub < 0 ? 3 : 1, err, errlen) != 0) return -1;
        if (sub < 0) {
            memcpy(field_d(p, d->off), nums, 3 * sizeof nums[0]);
        } else {
            field_d(p, d->off)[sub] = nums[0];
        }
        break;
    case KT_QVEC:
        if (parse_numbers(k, v, nums, sub < 0 ? n : 1, err, errlen) != 0) return -1;
        if (sub < 0) {
            memcpy(field_d(p, d->off), nums, (size_t)n * sizeof nums[0]);
        } else {
            field_d(p, d->off)[sub] = nums[0];
        }
        break;
    case KT_EQ: {
        hpfc_eq_mode m;
        if (hpfc_eq_mode_parse(v, &m) != HPFC_OK) {
            return host_fail(err, errlen, "%s: unknown mode '%s' (sign, tanh, quasi-continuous, "
                             "twisting, super-twisting)", k, v);
        }
        p->eq_mode = m;
        break;
    }
    case KT_IN: {
        hpfc_in_mode m;
        if (hpfc_in_mode_parse(v, &m) != HPFC_OK) {
            return host_fail(err, errlen, "%s: unknown mode '%s' (pos, tanhp)", k, v);
        }
        p->in_mode = m;
        break;
    }
    case KT_MASK: {
        unsigned m = 0;
        if (parse_mask(k, v, &m, err, errlen) != 0) return -1;
        p->track_mask = m;
        break;
    }
    }
    if (kidx_out) *kidx_out = kidx;
    if (sub_out) *sub_out = sub;
    return 0;
}

int hpfc_params_set_kv(hpfc_params *p, int n, const char *key, const char *value,
                       char *err, size_t errlen)
{
    /* Every failure of set_kv happens before its single assignment, so p is unchanged
     * on error without a copy. */
    return set_kv(p, n, key, value, NULL, NULL, err, errlen);
}

int hpfc_params_set_assignment(hpfc_params *p, int n, const char *assignment,
                               char *err, size_t errlen)
{
    char buf[PARAMS_FILE_LINE_MAX];
    char *eq;
    if (assignment == NULL) return host_fail(err, errlen, "internal error: NULL argument");
    if (strlen(assignment) >= sizeof buf) return host_fail(err, errlen, "assignment too long");
    strcpy(buf, assignment);
    eq = strchr(buf, '=');
    if (eq == NULL) return host_fail(err, errlen, "'%s': expected key=value", assignment);
    *eq = '\0';
    return set_kv(p, n, buf, eq + 1, NULL, NULL, err, errlen);
}

int hpfc_params_file_read(FILE *fp, const char *name, hpfc_params *p, int n,
                          char *err, size_t errlen)
{
    char line[PARAMS_FILE_LINE_MAX];
    char msg[512];
    /* Line where each key (whole field, or one element) was set, to refuse a repeat: a
     * second value for the same key in one file is almost always an editing slip. */
    long seen[NKEYS][HPFC_MAX_DOF + 1];
    hpfc_params tmp;
    long lineno = 0;
    if (name == NULL) name = "(params)";
    if (fp == NULL || p == NULL) return host_fail(err, errlen, "%s: internal error: NULL", name);
    memset(seen, 0, sizeof seen);
    tmp = *p;
    for (;;) {
        char *s, *eq, *hash;
        int kidx = 0, sub = -1;
        csv_result r = csv_read_line(fp, line, sizeof line, NULL);
        if (r == CSV_EOF) break;
        ++lineno;
        if (r == CSV_E_LONG) {
            return host_fail(err, errlen, "%s:%ld: line longer than %d bytes", name, lineno,
                             PARAMS_FILE_LINE_MAX - 1);
        }
        if (r != CSV_OK) return host_fail(err, errlen, "%s:%ld: %s", name, lineno,
                                          csv_result_str(r));
        /* an editor's byte order mark, as the CSV reader takes it */
        s = lineno == 1 ? csv_skip_bom(line) : line;
        hash = strchr(s, '#');
        if (hash != NULL) *hash = '\0';
        s = trim(s);
        if (*s == '\0') continue;
        eq = strchr(s, '=');
        if (eq == NULL) {
            return host_fail(err, errlen, "%s:%ld: expected 'key = value', got '%s'", name,
                             lineno, s);
        }
        *eq = '\0';
        if (set_kv(&tmp, n, s, eq + 1, &kidx, &sub, msg, sizeof msg) != 0) {
            return host_fail(err, errlen, "%s:%ld: %s", name, lineno, msg);
        }
        if (seen[kidx][sub + 1] != 0) {
            return host_fail(err, errlen, "%s:%ld: '%s' already set at line %ld", name, lineno,
                             trim(s), seen[kidx][sub + 1]);
        }
        seen[kidx][sub + 1] = lineno;
    }
    *p = tmp;
    return 0;
}

int hpfc_params_file_load(const char *path, hpfc_params *p, int n, char *err,
                          size_t errlen)
{
    FILE *fp;
    int rc;
    if (path == NULL) return host_fail(err, errlen, "internal error: NULL path");
    fp = input_file_open(path, "r", err, errlen);
    if (fp == NULL) return -1;
    rc = hpfc_params_file_read(fp, path, p, n, err, errlen);
    fclose(fp);
    return rc;
}

int hpfc_params_file_check(const hpfc_params *p, int n, char *err, size_t errlen)
{
    const char *bad = NULL;
    size_t i;
    hpfc_status st = hpfc_params_validate(p, n, &bad);
    if (st == HPFC_OK) return 0;
    if (bad == NULL) return host_fail(err, errlen, "invalid parameters: %s", hpfc_status_str(st));
    for (i = 0; i < NKEYS; ++i) {
        if (strcmp(keys[i].name, bad) != 0) continue;
        if (keys[i].type == KT_REAL) {
            return host_fail(err, errlen, "invalid parameter %s = %.17g", bad,
                             *field_cd(p, keys[i].off));
        }
        if (keys[i].type == KT_VEC3) {
            const double *v = field_cd(p, keys[i].off);
            return host_fail(err, errlen, "invalid parameter %s = %.17g, %.17g, %.17g", bad,
                             v[0], v[1], v[2]);
        }
    }
    if (strcmp(bad, "n") == 0) return host_fail(err, errlen, "invalid joint count %d", n);
    return host_fail(err, errlen, "invalid parameter %s", bad);
}
