/* Fuzz harness: parameters files and key=value assignments (host/params_file.c,
 * docs/replay.md). The input is a file's bytes, read for 7 joints and for 1 + size % 7.
 * Checked:
 * - a refused file leaves the parameters byte for byte as they were and says
 *   "NAME:LINE: ..." (all or nothing);
 * - an accepted file gives finite numbers, known modes and a track mask within 0..63,
 *   and writing every key back out (%.17g) and reading that gives the same parameters
 *   (encode(decode(x)) through the reader's own key table);
 * - one line read as a file and the same line given as --set KEY=VALUE agree: both
 *   refuse it, or both set the same values (a UTF-8 BOM that starts the file is not part
 *   of the line; --set never has one);
 * - an empty item is reported with the whole list: the message quotes the value;
 * - the final validation never crashes and names what it refuses. */
#include "fuzz.h"

#include <math.h>

#include "params_file.h"

/* Every double of hpfc_params, by name; the key table of params_file.c must take each. */
#define D1(f) {#f, offsetof(hpfc_params, f), 1}
#define D3(f) {#f, offsetof(hpfc_params, f), 3}
static const struct {
    const char *name;
    size_t off;
    int count;          /* 1, 3, or 0 for q0 (n values) */
} fields[] = {
    D1(Ts), D1(wc_hz), D1(torque_scale), D1(Fz_ref), D1(Fxy_max), D3(K_eq), D1(K_in),
    D1(u_plus), D3(W_eq), D1(W_in), D3(Ks_eq), D1(Ks_xy), D3(K_ss), D1(K_sp), D3(K_qc),
    D1(K_t), D3(K_st), D1(st_int_max), D1(Fxy_eps), D1(in_rate_floor), D1(K_Tv), D1(K_Tp),
    D1(u_plus_T), D1(e_pos_max), D1(e_rot_max), D1(K_3v), D1(K_3p),
    {"q0", offsetof(hpfc_params, q0), 0},
    D1(pinv_rtol), D1(pinv_atol), D1(dt_min_ratio), D1(dt_max_ratio), D1(q_margin),
    D1(qd_ratio), D1(st_sat),
};
#define NFIELDS (sizeof fields / sizeof fields[0])

static const double *dfield(const hpfc_params *p, size_t i)
{
    return (const double *)(const void *)((const char *)p + fields[i].off);
}

/* Values a field holds in the struct (q0: all HPFC_MAX_DOF). */
static int field_count(size_t i)
{
    return fields[i].count ? fields[i].count : HPFC_MAX_DOF;
}

/* The same values, field by field (bits, so -0 and 0 differ). */
static int same_params(const hpfc_params *a, const hpfc_params *b)
{
    size_t i;
    int k;
    if (a->eq_mode != b->eq_mode || a->in_mode != b->in_mode || a->track_mask != b->track_mask)
        return 0;
    for (i = 0; i < NFIELDS; ++i)
        for (k = 0; k < field_count(i); ++k)
            if (!fuzz_same_double(dfield(a, i)[k], dfield(b, i)[k])) return 0;
    return 1;
}

static FILE *open_mem(const void *data, size_t size)
{
    static const uint8_t none[1] = {0};
    FILE *fp = fmemopen(size ? (void *)(uintptr_t)data : (void *)(uintptr_t)none,
                        size ? size : 1, "r");
    FUZZ_CHECK(fp != NULL);
    if (!size) (void)fgetc(fp);
    return fp;
}

static int read_mem(const void *data, size_t size, hpfc_params *p, int n, char *err,
                    size_t errlen)
{
    FILE *fp = open_mem(data, size);
    int rc = hpfc_params_file_read(fp, "fuzz", p, n, err, errlen);
    fclose(fp);
    return rc;
}

static char out[16384];

/* Writes every key of p for n joints, as a user would. */
static size_t write_params(const hpfc_params *p, int n)
{
    size_t len = 0, i;
    int k;
#define PUT(...) (len += (size_t)snprintf(out + len, sizeof out - len, __VA_ARGS__))
    PUT("# written back by fuzz_params\n");
    PUT("eq_mode = %s\nin_mode = %s\n", hpfc_eq_mode_name(p->eq_mode),
        hpfc_in_mode_name(p->in_mode));
    PUT("track_mask = %u\n", p->track_mask);
    for (i = 0; i < NFIELDS; ++i) {
        const double *v = dfield(p, i);
        int c = fields[i].count ? fields[i].count : n;
        PUT("%s =", fields[i].name);
        for (k = 0; k < c; ++k) PUT("%s %.17g", k ? "," : "", v[k]);
        PUT("\n");
    }
#undef PUT
    FUZZ_CHECK(len < sizeof out);
    return len;
}

static void check_file(const uint8_t *data, size_t size, int n)
{
    hpfc_params def, p, back;
    char err[600];
    size_t i;
    int k, rc;
    hpfc_params_default(&def);
    memcpy(&p, &def, sizeof p);
    err[0] = '\0';
    rc = hpfc_params_file_read(NULL, "fuzz", &p, n, err, sizeof err);
    FUZZ_CHECK(rc == -1 && memcmp(&p, &def, sizeof p) == 0);
    rc = read_mem(data, size, &p, n, err, sizeof err);
    if (rc != 0) {
        FUZZ_CHECK(rc == -1);
        FUZZ_CHECK(memcmp(&p, &def, sizeof p) == 0); /* either every line or none */
        FUZZ_CHECK(strncmp(err, "fuzz:", 5) == 0 && strlen(err) > 6);
        return;
    }
    FUZZ_CHECK((unsigned)p.eq_mode < HPFC_EQ_MODE_COUNT && (unsigned)p.in_mode < HPFC_IN_MODE_COUNT);
    FUZZ_CHECK(p.track_mask <= 63u);
    for (i = 0; i < NFIELDS; ++i)
        for (k = 0; k < field_count(i); ++k) FUZZ_CHECK(isfinite(dfield(&p, i)[k]));
    /* q0 past n joints is not a key of this file: left at its default. */
    for (k = n; k < HPFC_MAX_DOF; ++k) FUZZ_CHECK(fuzz_same_double(p.q0[k], def.q0[k]));
    memcpy(&back, &def, sizeof back);
    FUZZ_CHECK(read_mem(out, write_params(&p, n), &back, n, err, sizeof err) == 0);
    FUZZ_CHECK(same_params(&back, &p));
    err[0] = '\0';
    rc = hpfc_params_file_check(&p, n, err, sizeof err);
    FUZZ_CHECK(rc == 0 || (rc == -1 && err[0] != '\0'));
}

/* A refusal for an empty item quotes the whole value, as it was given (trimmed): not
 * the list as the split had cut it. */
static void check_empty_item_message(const char *assignment, int rc, const char *err)
{
    const char *v = strchr(assignment, '=');
    char val[PARAMS_FILE_LINE_MAX];
    size_t l;
    /* the refusal itself, "empty item N in the list '...'", not a key that happens to
     * contain the words ("unknown key 'track_empty itemmask'", found by the fuzzer) */
    if (rc == 0 || v == NULL || strstr(err, "empty item") == NULL ||
        strstr(err, " in the list '") == NULL || strstr(err, "unknown key") != NULL)
        return;
    ++v;
    while (*v == ' ' || *v == '\t') ++v;
    l = strlen(v);
    while (l > 0 && (v[l - 1] == ' ' || v[l - 1] == '\t')) --l;
    if (l > 200) return; /* the message may be cut to err's size */
    memcpy(val, v, l);
    val[l] = '\0';
    FUZZ_CHECK(strstr(err, val) != NULL);
}

/* One line as a file and as --set: the same verdict and the same values. */
static void check_line(const char *line, size_t len, int n)
{
    hpfc_params def, a, b;
    char err[600];
    int ra, rb;
    size_t i;
    for (i = 0; i < len; ++i)
        if (line[i] == '#' || line[i] == '\r' || line[i] == '\0') return; /* file syntax only */
    if (len >= PARAMS_FILE_LINE_MAX - 1 || !memchr(line, '=', len)) return;
    hpfc_params_default(&def);
    memcpy(&a, &def, sizeof a);
    memcpy(&b, &def, sizeof b);
    {
        char buf[PARAMS_FILE_LINE_MAX];
        size_t skip = len >= 3 && !memcmp(line, "\xEF\xBB\xBF", 3) ? 3 : 0;
        memcpy(buf, line + skip, len - skip);
        buf[len - skip] = '\0';
        ra = hpfc_params_set_assignment(&a, n, buf, err, sizeof err);
        check_empty_item_message(buf, ra, err);
    }
    rb = read_mem(line, len, &b, n, err, sizeof err);
    FUZZ_CHECK(ra == rb);
    FUZZ_CHECK(same_params(&a, &b));
    if (ra != 0) FUZZ_CHECK(memcmp(&a, &def, sizeof a) == 0); /* unchanged on error */
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    int n2 = 1 + (int)(size % 7u);
    size_t start = 0, i, lines = 0;
    check_file(data, size, 7);
    if (n2 != 7) check_file(data, size, n2);
    for (i = 0; i <= size && lines < 32; ++i) {
        if (i == size || data[i] == '\n') {
            check_line((const char *)data + start, i - start, 7);
            check_line((const char *)data + start, i - start, n2);
            start = i + 1;
            ++lines;
        }
    }
    return 0;
}
