/* URDF reader (host/urdf.h, docs/urdf.md): expat reads the XML into arrays of links and
 * joints, which are then checked as a tree; the chain base -> tip is taken from it, its
 * fixed joints folded, its moving links' inertials lumped, and the hpfc_chain built.
 * expat, not libxml2: a small streaming parser made for this, with line numbers in its
 * callbacks and errors; a URDF needs no DOM, XPath, validation or network access. */
#include "urdf.h"

#include <expat.h>

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hpfc/pose.h"
#include "input_file.h"

#if defined(__GNUC__)
#define URDF_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define URDF_PRINTF(f, a)
#endif

/* ------------------------------------------------------------------ the parsed file */

enum jtype { J_REVOLUTE, J_CONTINUOUS, J_PRISMATIC, J_FIXED, J_FLOATING, J_PLANAR };
static const char *const jtype_name[] = {"revolute", "continuous", "prismatic",
                                         "fixed",    "floating",   "planar"};

typedef struct {
    char *name;
    long line;
    int has_inertial, has_origin, has_mass, has_inertia;
    hpfc_urdf_inertial in;
    int parent;          /* index of the joint whose child this link is, or -1 */
    int first_child;     /* joint index, in document order; -1 */
    int last_child;
} u_link;

typedef struct {
    char *name;
    long line;
    int type;            /* enum jtype, or -1 before the type is read */
    char *parent_name, *child_name;
    int parent, child;   /* link indices, once resolved */
    int next_sibling;    /* next joint of the same parent link, or -1 */
    int has_origin, has_axis, has_limit, has_lower, has_upper, has_velocity, has_effort,
        has_accel;
    int mimic;           /* 1: has <mimic> */
    char *mimic_of;
    double xyz[3], rpy[3], axis[3];
    double lower, upper, velocity, effort, accel;
} u_joint;

/* The element an open element of the parse is (only the ones the reader reads). */
enum ctx { C_ROBOT, C_LINK, C_INERTIAL, C_JOINT, C_LEAF };
#define CTX_DEPTH 4

typedef struct {
    XML_Parser xp;
    int failed;
    char *err;
    size_t errlen;
    int depth;                /* open elements the reader tracks */
    int kind[CTX_DEPTH];
    long skip;                /* > 0: inside a skipped element, this many deep */
    int seen_robot;
    char robot_name[HPFC_URDF_NAME_MAX];
    u_link *link;
    int nlink, caplink;
    u_joint *joint;
    int njoint, capjoint;
    int oom;
} reader;

URDF_PRINTF(3, 4)
static void fail(reader *r, long line, const char *fmt, ...)
{
    va_list ap;
    size_t k = 0;
    if (r->failed) return;
    r->failed = 1;
    if (r->xp != NULL) XML_StopParser(r->xp, XML_FALSE);
    if (r->err == NULL || r->errlen == 0) return;
    r->err[0] = '\0';
    if (line > 0) {
        int w = snprintf(r->err, r->errlen, "line %ld: ", line);
        if (w < 0) return;
        k = (size_t)w < r->errlen ? (size_t)w : r->errlen - 1;
    }
    va_start(ap, fmt);
    (void)vsnprintf(r->err + k, r->errlen - k, fmt, ap);
    va_end(ap);
}

static void no_memory(reader *r)
{
    r->oom = 1;
    fail(r, 0, "out of memory");
}

static char *dup_str(reader *r, const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = (char *)malloc(n);
    if (d == NULL) {
        no_memory(r);
        return NULL;
    }
    memcpy(d, s, n);
    return d;
}

static long cur_line(reader *r)
{
    return (long)XML_GetCurrentLineNumber(r->xp);
}

static const char *attr(const char **atts, const char *name)
{
    int i;
    for (i = 0; atts[i] != NULL; i += 2)
        if (strcmp(atts[i], name) == 0) return atts[i + 1];
    return NULL;
}

/* dst (HPFC_URDF_NAME_MAX bytes) = src, cut to fit */
static void copy_name(char *dst, const char *src)
{
    size_t k = strlen(src);
    if (k >= HPFC_URDF_NAME_MAX) k = HPFC_URDF_NAME_MAX - 1;
    memcpy(dst, src, k);
    dst[k] = '\0';
}

/* ------------------------------------------------------------------ numbers */

static int is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

static int is_num_char(char c)
{
    return (c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.' || c == 'e' || c == 'E';
}

/* Exactly want whitespace-separated decimal numbers of s into v. what names the place
 * for the message: "joint 'j1': <origin xyz" and the like. */
static int parse_numbers(reader *r, long line, const char *what, const char *s, double *v,
                         int want)
{
    const char *p = s;
    int got = 0;
    for (;;) {
        const char *t, *e;
        char *end;
        double x;
        while (is_space(*p)) ++p;
        if (*p == '\0') break;
        t = p;
        while (*p != '\0' && !is_space(*p)) ++p;
        for (e = t; e < p; ++e)
            if (!is_num_char(*e)) {
                fail(r, line, "%s=\"%.60s\">: '%.*s' is not a decimal number", what, s,
                     (int)(p - t > 40 ? 40 : p - t), t);
                return -1;
            }
        errno = 0;
        x = strtod(t, &end);
        if (end != p) {
            fail(r, line, "%s=\"%.60s\">: '%.*s' is not a number", what, s,
                 (int)(p - t > 40 ? 40 : p - t), t);
            return -1;
        }
        if (!isfinite(x)) {
            fail(r, line, "%s=\"%.60s\">: '%.*s' is out of range", what, s,
                 (int)(p - t > 40 ? 40 : p - t), t);
            return -1;
        }
        if (got < want) v[got] = x;
        ++got;
    }
    if (got != want) {
        fail(r, line, "%s=\"%.60s\">: %d number%s, expected %d", what, s, got,
             got == 1 ? "" : "s", want);
        return -1;
    }
    return 0;
}

/* One number attribute: 0 and *v set, 1 when absent, -1 on a bad one. */
static int number_attr(reader *r, long line, const char *owner, const char *elem,
                       const char **atts, const char *name, double *v)
{
    char what[HPFC_URDF_NAME_MAX + 96];
    const char *s = attr(atts, name);
    if (s == NULL) return 1;
    (void)snprintf(what, sizeof what, "%s: <%s %s", owner, elem, name);
    return parse_numbers(r, line, what, s, v, 1);
}

/* ------------------------------------------------------------------ expat callbacks */

static u_link *cur_link(reader *r)
{
    return &r->link[r->nlink - 1];
}

static u_joint *cur_joint(reader *r)
{
    return &r->joint[r->njoint - 1];
}

static void owner_of_link(const u_link *l, char *buf, size_t n)
{
    (void)snprintf(buf, n, "link '%.*s'", HPFC_URDF_NAME_MAX, l->name);
}

static void owner_of_joint(const u_joint *j, char *buf, size_t n)
{
    (void)snprintf(buf, n, "joint '%.*s'", HPFC_URDF_NAME_MAX, j->name);
}

/* An origin's xyz and rpy (each optional, default 0). */
static void read_origin(reader *r, long line, const char *owner, const char **atts,
                        double xyz[3], double rpy[3])
{
    char what[HPFC_URDF_NAME_MAX + 64];
    const char *s;
    if ((s = attr(atts, "xyz")) != NULL) {
        (void)snprintf(what, sizeof what, "%s: <origin xyz", owner);
        if (parse_numbers(r, line, what, s, xyz, 3)) return;
    }
    if ((s = attr(atts, "rpy")) != NULL) {
        (void)snprintf(what, sizeof what, "%s: <origin rpy", owner);
        (void)parse_numbers(r, line, what, s, rpy, 3);
    }
}

static void start_link(reader *r, long line, const char **atts)
{
    const char *name = attr(atts, "name");
    u_link *l;
    if (name == NULL || name[0] == '\0') {
        fail(r, line, "a <link> without a name");
        return;
    }
    if (r->nlink == r->caplink) {
        int cap = r->caplink ? 2 * r->caplink : 16;
        u_link *n = (u_link *)realloc(r->link, (size_t)cap * sizeof *n);
        if (n == NULL) {
            no_memory(r);
            return;
        }
        r->link = n;
        r->caplink = cap;
    }
    l = &r->link[r->nlink];
    memset(l, 0, sizeof *l);
    l->parent = -1;
    l->first_child = l->last_child = -1;
    l->line = line;
    l->name = dup_str(r, name);
    if (l->name == NULL) return;
    ++r->nlink;
}

static void start_joint(reader *r, long line, const char **atts)
{
    const char *name = attr(atts, "name"), *type = attr(atts, "type");
    u_joint *j;
    int t;
    if (name == NULL || name[0] == '\0') {
        fail(r, line, "a <joint> without a name");
        return;
    }
    if (type == NULL) {
        fail(r, line, "joint '%.*s' has no type", HPFC_URDF_NAME_MAX, name);
        return;
    }
    for (t = 0; t < (int)(sizeof jtype_name / sizeof jtype_name[0]); ++t)
        if (strcmp(type, jtype_name[t]) == 0) break;
    if (t == (int)(sizeof jtype_name / sizeof jtype_name[0])) {
        fail(r, line, "joint '%.*s': unknown type '%.40s'", HPFC_URDF_NAME_MAX, name, type);
        return;
    }
    if (r->njoint == r->capjoint) {
        int cap = r->capjoint ? 2 * r->capjoint : 16;
        u_joint *n = (u_joint *)realloc(r->joint, (size_t)cap * sizeof *n);
        if (n == NULL) {
            no_memory(r);
            return;
        }
        r->joint = n;
        r->capjoint = cap;
    }
    j = &r->joint[r->njoint];
    memset(j, 0, sizeof *j);
    j->line = line;
    j->type = t;
    j->parent = j->child = -1;
    j->next_sibling = -1;
    j->axis[0] = 1.0; /* URDF's default axis */
    j->name = dup_str(r, name);
    if (j->name == NULL) return;
    ++r->njoint;
}

/* A second <origin>, <axis>, ... of one joint or inertial. */
static int once(reader *r, long line, const char *owner, const char *elem, int *flag)
{
    if (*flag) {
        fail(r, line, "%s: a second <%s>", owner, elem);
        return 0;
    }
    *flag = 1;
    return 1;
}

static void start_in_inertial(reader *r, long line, const char *name, const char **atts)
{
    u_link *l = cur_link(r);
    char owner[HPFC_URDF_NAME_MAX + 16];
    owner_of_link(l, owner, sizeof owner);
    if (strcmp(name, "origin") == 0) {
        if (once(r, line, owner, "origin", &l->has_origin))
            read_origin(r, line, owner, atts, l->in.xyz, l->in.rpy);
    } else if (strcmp(name, "mass") == 0) {
        if (once(r, line, owner, "mass", &l->has_mass)
            && number_attr(r, line, owner, "mass", atts, "value", &l->in.mass) == 1)
            fail(r, line, "%s: <mass> without a value", owner);
    } else if (strcmp(name, "inertia") == 0) {
        static const char *const nm[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
        double *dst[6];
        int k;
        dst[0] = &l->in.ixx;
        dst[1] = &l->in.ixy;
        dst[2] = &l->in.ixz;
        dst[3] = &l->in.iyy;
        dst[4] = &l->in.iyz;
        dst[5] = &l->in.izz;
        if (!once(r, line, owner, "inertia", &l->has_inertia)) return;
        for (k = 0; k < 6 && !r->failed; ++k)
            if (number_attr(r, line, owner, "inertia", atts, nm[k], dst[k]) == 1)
                fail(r, line, "%s: <inertia> without %s", owner, nm[k]);
    } else {
        r->skip = 1;
        return;
    }
}

static void start_in_joint(reader *r, long line, const char *name, const char **atts)
{
    u_joint *j = cur_joint(r);
    char owner[HPFC_URDF_NAME_MAX + 16];
    owner_of_joint(j, owner, sizeof owner);
    if (strcmp(name, "origin") == 0) {
        if (once(r, line, owner, "origin", &j->has_origin))
            read_origin(r, line, owner, atts, j->xyz, j->rpy);
    } else if (strcmp(name, "parent") == 0 || strcmp(name, "child") == 0) {
        const int is_parent = name[0] == 'p';
        const char *ln = attr(atts, "link");
        char **dst = is_parent ? &j->parent_name : &j->child_name;
        if (*dst != NULL) {
            fail(r, line, "%s: a second <%s>", owner, name);
            return;
        }
        if (ln == NULL || ln[0] == '\0') {
            fail(r, line, "%s: <%s> without a link", owner, name);
            return;
        }
        *dst = dup_str(r, ln);
    } else if (strcmp(name, "axis") == 0) {
        const char *s = attr(atts, "xyz");
        char what[HPFC_URDF_NAME_MAX + 32];
        if (!once(r, line, owner, "axis", &j->has_axis) || s == NULL) return;
        (void)snprintf(what, sizeof what, "%s: <axis xyz", owner);
        (void)parse_numbers(r, line, what, s, j->axis, 3);
    } else if (strcmp(name, "limit") == 0) {
        if (!once(r, line, owner, "limit", &j->has_limit)) return;
        j->has_lower = number_attr(r, line, owner, "limit", atts, "lower", &j->lower) == 0;
        if (r->failed) return;
        j->has_upper = number_attr(r, line, owner, "limit", atts, "upper", &j->upper) == 0;
        if (r->failed) return;
        j->has_velocity =
            number_attr(r, line, owner, "limit", atts, "velocity", &j->velocity) == 0;
        if (r->failed) return;
        j->has_effort = number_attr(r, line, owner, "limit", atts, "effort", &j->effort) == 0;
        if (r->failed) return;
        j->has_accel =
            number_attr(r, line, owner, "limit", atts, "acceleration", &j->accel) == 0;
    } else if (strcmp(name, "mimic") == 0) {
        const char *of = attr(atts, "joint");
        if (!once(r, line, owner, "mimic", &j->mimic)) return;
        j->mimic_of = dup_str(r, of != NULL ? of : "");
    } else {
        /* dynamics, calibration, safety_controller and anything else */
        r->skip = 1;
        return;
    }
}

static void XMLCALL on_start(void *ud, const XML_Char *name, const XML_Char **atts)
{
    reader *r = (reader *)ud;
    long line;
    int top;
    if (r->failed) return;
    line = cur_line(r);
    if (strncmp(name, "xacro:", 6) == 0) {
        fail(r, line, "<%.60s>: this is a xacro file; expand it first (xacro FILE > FILE.urdf)",
             name);
        return;
    }
    if (r->skip > 0) {
        ++r->skip;
        return;
    }
    if (r->depth == 0) {
        if (r->seen_robot || strcmp(name, "robot") != 0) {
            fail(r, line, "the root element is <%.60s>, not <robot>", name);
            return;
        }
        r->seen_robot = 1;
        {
            const char *rn = attr(atts, "name");
            if (rn != NULL) copy_name(r->robot_name, rn);
        }
        r->kind[r->depth++] = C_ROBOT;
        return;
    }
    top = r->kind[r->depth - 1];
    switch (top) {
    case C_ROBOT:
        if (strcmp(name, "link") == 0) {
            start_link(r, line, atts);
            if (!r->failed) r->kind[r->depth++] = C_LINK;
        } else if (strcmp(name, "joint") == 0) {
            start_joint(r, line, atts);
            if (!r->failed) r->kind[r->depth++] = C_JOINT;
        } else {
            /* material, transmission, gazebo, drake:..., anything else */
            r->skip = 1;
        }
        return;
    case C_LINK:
        if (strcmp(name, "inertial") == 0) {
            u_link *l = cur_link(r);
            char owner[HPFC_URDF_NAME_MAX + 16];
            owner_of_link(l, owner, sizeof owner);
            if (once(r, line, owner, "inertial", &l->has_inertial))
                r->kind[r->depth++] = C_INERTIAL;
        } else {
            r->skip = 1; /* visual, collision, anything else */
        }
        return;
    case C_INERTIAL:
        start_in_inertial(r, line, name, atts);
        if (!r->failed && r->skip == 0) r->kind[r->depth++] = C_LEAF;
        return;
    case C_JOINT:
        start_in_joint(r, line, name, atts);
        if (!r->failed && r->skip == 0) r->kind[r->depth++] = C_LEAF;
        return;
    default:
        r->skip = 1; /* inside <origin>, <limit>, ... */
        return;
    }
}

static void XMLCALL on_end(void *ud, const XML_Char *name)
{
    reader *r = (reader *)ud;
    (void)name;
    if (r->failed) return;
    if (r->skip > 0) {
        --r->skip;
        return;
    }
    if (r->depth == 0) return;
    switch (r->kind[--r->depth]) {
    case C_INERTIAL: {
        u_link *l = cur_link(r);
        if (!l->has_mass)
            fail(r, cur_line(r), "link '%.*s': <inertial> without <mass>", HPFC_URDF_NAME_MAX,
                 l->name);
        else if (!l->has_inertia)
            fail(r, cur_line(r), "link '%.*s': <inertial> without <inertia>",
                 HPFC_URDF_NAME_MAX, l->name);
        break;
    }
    case C_JOINT: {
        u_joint *j = cur_joint(r);
        if (j->parent_name == NULL)
            fail(r, j->line, "joint '%.*s' has no <parent>", HPFC_URDF_NAME_MAX, j->name);
        else if (j->child_name == NULL)
            fail(r, j->line, "joint '%.*s' has no <child>", HPFC_URDF_NAME_MAX, j->name);
        break;
    }
    default:
        break;
    }
}

static void reader_free(reader *r)
{
    int i;
    for (i = 0; i < r->nlink; ++i) free(r->link[i].name);
    for (i = 0; i < r->njoint; ++i) {
        free(r->joint[i].name);
        free(r->joint[i].parent_name);
        free(r->joint[i].child_name);
        free(r->joint[i].mimic_of);
    }
    free(r->link);
    free(r->joint);
    r->link = NULL;
    r->joint = NULL;
    r->nlink = r->njoint = 0;
}

/* The whole of xml through expat. */
static int read_xml(reader *r, const char *xml, size_t len)
{
    const size_t chunk = (size_t)1 << 30;
    size_t off = 0;
    r->xp = XML_ParserCreate(NULL);
    if (r->xp == NULL) {
        no_memory(r);
        return -1;
    }
    XML_SetUserData(r->xp, r);
    XML_SetElementHandler(r->xp, on_start, on_end);
    do {
        const size_t n = len - off > chunk ? chunk : len - off;
        const int last = off + n == len;
        if (XML_Parse(r->xp, xml + off, (int)n, last) != XML_STATUS_OK) {
            if (!r->failed)
                fail(r, (long)XML_GetCurrentLineNumber(r->xp), "malformed XML: %s",
                     XML_ErrorString(XML_GetErrorCode(r->xp)));
            break;
        }
        off += n;
    } while (off < len);
    XML_ParserFree(r->xp);
    r->xp = NULL;
    if (!r->failed && !r->seen_robot) fail(r, 0, "no <robot> element");
    return r->failed ? -1 : 0;
}

/* ------------------------------------------------------------------ the tree */

typedef struct {
    const char *name;
    int idx;
} name_ref;

static int cmp_ref(const void *a, const void *b)
{
    const name_ref *x = (const name_ref *)a, *y = (const name_ref *)b;
    int c = strcmp(x->name, y->name);
    return c != 0 ? c : (x->idx > y->idx) - (x->idx < y->idx);
}

static int find_ref(const name_ref *refs, int n, const char *name)
{
    int lo = 0, hi = n - 1;
    while (lo <= hi) {
        const int mid = lo + (hi - lo) / 2;
        const int c = strcmp(refs[mid].name, name);
        if (c == 0) {
            /* the first of equal names (there are none once duplicates are refused) */
            return refs[mid].idx;
        }
        if (c < 0)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return -1;
}

/* Links by name; a link or a joint defined twice is refused. */
static name_ref *index_names(reader *r)
{
    name_ref *refs;
    name_ref *jrefs;
    int i;
    const size_t nl = r->nlink > 0 ? (size_t)r->nlink : 1;
    const size_t nj = r->njoint > 0 ? (size_t)r->njoint : 1;
    refs = (name_ref *)malloc(nl * sizeof *refs);
    jrefs = (name_ref *)malloc(nj * sizeof *jrefs);
    if (refs == NULL || jrefs == NULL) {
        free(refs);
        free(jrefs);
        no_memory(r);
        return NULL;
    }
    for (i = 0; i < r->nlink; ++i) {
        refs[i].name = r->link[i].name;
        refs[i].idx = i;
    }
    qsort(refs, (size_t)r->nlink, sizeof *refs, cmp_ref);
    for (i = 1; i < r->nlink; ++i)
        if (strcmp(refs[i - 1].name, refs[i].name) == 0) {
            const u_link *a = &r->link[refs[i - 1].idx], *b = &r->link[refs[i].idx];
            fail(r, b->line, "link '%.*s' is defined twice (lines %ld and %ld)",
                 HPFC_URDF_NAME_MAX, b->name, a->line, b->line);
            break;
        }
    for (i = 0; i < r->njoint && !r->failed; ++i) {
        jrefs[i].name = r->joint[i].name;
        jrefs[i].idx = i;
    }
    if (!r->failed) {
        qsort(jrefs, (size_t)r->njoint, sizeof *jrefs, cmp_ref);
        for (i = 1; i < r->njoint; ++i)
            if (strcmp(jrefs[i - 1].name, jrefs[i].name) == 0) {
                const u_joint *a = &r->joint[jrefs[i - 1].idx], *b = &r->joint[jrefs[i].idx];
                fail(r, b->line, "joint '%.*s' is defined twice (lines %ld and %ld)",
                     HPFC_URDF_NAME_MAX, b->name, a->line, b->line);
                break;
            }
    }
    free(jrefs);
    if (r->failed) {
        free(refs);
        return NULL;
    }
    return refs;
}

/* Parent and child links of every joint, the child lists; one root, no loop. Returns
 * the root link, -1 on error. */
static int build_tree(reader *r, const name_ref *refs)
{
    int i, root = -1, nroot = 0, seen, top;
    int *stack;
    unsigned char *mark;
    for (i = 0; i < r->njoint; ++i) {
        u_joint *j = &r->joint[i];
        u_link *c;
        j->parent = find_ref(refs, r->nlink, j->parent_name);
        j->child = find_ref(refs, r->nlink, j->child_name);
        if (j->parent < 0) {
            /* Drake takes an undefined "world" for its world frame; a URDF does not */
            fail(r, j->line, "joint '%.*s': parent link '%.*s' does not exist%s",
                 HPFC_URDF_NAME_MAX, j->name, HPFC_URDF_NAME_MAX, j->parent_name,
                 strcmp(j->parent_name, "world") == 0
                     ? " (Drake's implicit world frame: add <link name=\"world\"/>)"
                     : "");
            return -1;
        }
        if (j->child < 0) {
            fail(r, j->line, "joint '%.*s': child link '%.*s' does not exist",
                 HPFC_URDF_NAME_MAX, j->name, HPFC_URDF_NAME_MAX, j->child_name);
            return -1;
        }
        if (j->parent == j->child) {
            fail(r, j->line, "joint '%.*s': link '%.*s' is its own parent (a loop)",
                 HPFC_URDF_NAME_MAX, j->name, HPFC_URDF_NAME_MAX, j->child_name);
            return -1;
        }
        c = &r->link[j->child];
        if (c->parent >= 0) {
            const u_joint *o = &r->joint[c->parent];
            fail(r, j->line,
                 "link '%.*s' has two parents: joint '%.*s' (line %ld) and joint '%.*s' "
                 "(line %ld); a URDF is a tree, without loops",
                 HPFC_URDF_NAME_MAX, c->name, HPFC_URDF_NAME_MAX, o->name, o->line,
                 HPFC_URDF_NAME_MAX, j->name, j->line);
            return -1;
        }
        c->parent = i;
        if (r->link[j->parent].last_child < 0)
            r->link[j->parent].first_child = i;
        else
            r->joint[r->link[j->parent].last_child].next_sibling = i;
        r->link[j->parent].last_child = i;
    }
    if (r->nlink == 0) {
        fail(r, 0, "no <link> in the file");
        return -1;
    }
    for (i = 0; i < r->nlink; ++i)
        if (r->link[i].parent < 0) {
            if (nroot == 1) {
                fail(r, r->link[i].line,
                     "two root links, '%.*s' (line %ld) and '%.*s' (line %ld): a URDF is one "
                     "tree",
                     HPFC_URDF_NAME_MAX, r->link[root].name, r->link[root].line,
                     HPFC_URDF_NAME_MAX, r->link[i].name, r->link[i].line);
                return -1;
            }
            root = i;
            ++nroot;
        }
    if (root < 0) {
        /* every link has a parent: some joints form a loop */
        const u_joint *j = &r->joint[r->link[0].parent];
        fail(r, j->line, "no root link: the joints form a loop (through joint '%.*s')",
             HPFC_URDF_NAME_MAX, j->name);
        return -1;
    }
    /* Every link must be reached from the root; one that is not hangs in a loop. */
    stack = (int *)malloc((size_t)r->nlink * sizeof *stack);
    mark = (unsigned char *)calloc((size_t)r->nlink, 1);
    if (stack == NULL || mark == NULL) {
        free(stack);
        free(mark);
        no_memory(r);
        return -1;
    }
    top = 0;
    stack[top++] = root;
    mark[root] = 1;
    seen = 1;
    while (top > 0) {
        const int l = stack[--top];
        int c;
        for (c = r->link[l].first_child; c >= 0; c = r->joint[c].next_sibling) {
            const int k = r->joint[c].child;
            if (!mark[k]) {
                mark[k] = 1;
                ++seen;
                stack[top++] = k;
            }
        }
    }
    if (seen < r->nlink) {
        int l = 0, step;
        while (mark[l]) ++l;
        /* up the parents as many steps as there are links: then inside the loop */
        for (step = 0; step < r->nlink; ++step) l = r->joint[r->link[l].parent].parent;
        {
            const u_joint *j = &r->joint[r->link[l].parent];
            fail(r, j->line, "joints form a loop through link '%.*s' (joint '%.*s')",
                 HPFC_URDF_NAME_MAX, r->link[l].name, HPFC_URDF_NAME_MAX, j->name);
        }
    }
    free(stack);
    free(mark);
    return r->failed ? -1 : root;
}

static int is_moving(const u_joint *j)
{
    return j->type == J_REVOLUTE || j->type == J_CONTINUOUS;
}

/* A joint a default chain may pass: revolute, continuous or fixed, not mimic. */
static int usable(const u_joint *j)
{
    return (is_moving(j) || j->type == J_FIXED) && !j->mimic;
}

/* The deepest leaf below base (most moving joints; ties: the first link in the file),
 * with the count of tied leaves in *ties. -1 on error. */
static int deepest_leaf(reader *r, int base, int *depth_out, int *ties, int *tie2)
{
    int *stack, *depth;
    int top = 0, best = -1, best_depth = -1;
    stack = (int *)malloc((size_t)r->nlink * sizeof *stack);
    depth = (int *)malloc((size_t)r->nlink * sizeof *depth);
    if (stack == NULL || depth == NULL) {
        free(stack);
        free(depth);
        no_memory(r);
        return -1;
    }
    *ties = 0;
    *tie2 = -1;
    depth[base] = 0;
    stack[top++] = base;
    while (top > 0) {
        const int l = stack[--top];
        int c, leaf = 1;
        for (c = r->link[l].first_child; c >= 0; c = r->joint[c].next_sibling) {
            const u_joint *j = &r->joint[c];
            if (!usable(j)) continue;
            leaf = 0;
            depth[j->child] = depth[l] + (is_moving(j) ? 1 : 0);
            stack[top++] = j->child;
        }
        if (!leaf) continue;
        if (depth[l] > best_depth) {
            best_depth = depth[l];
            best = l;
            *ties = 1;
            *tie2 = -1;
        } else if (depth[l] == best_depth) {
            ++*ties;
            if (l < best) {
                *tie2 = best;
                best = l;
            } else if (*tie2 < 0 || l < *tie2) {
                *tie2 = l;
            }
        }
    }
    free(stack);
    free(depth);
    *depth_out = best_depth;
    return best;
}

/* ------------------------------------------------------------------ rotations */

/* Yaw from the first column; pitch and roll from Rz(yaw)' R = Ry(pitch) Rx(roll), whose
 * entries are O(1): near pitch = +-pi/2, where yaw alone is ill-determined, roll takes
 * up yaw's error and the product is R again to round-off (urdf.h). */
void hpfc_urdf_rpy_of(const double R[3][3], double rpy[3])
{
    const double yaw = (R[0][0] == 0.0 && R[1][0] == 0.0) ? 0.0 : atan2(R[1][0], R[0][0]);
    const double cy = cos(yaw), sy = sin(yaw);
    const double m00 = cy * R[0][0] + sy * R[1][0];
    const double m11 = -sy * R[0][1] + cy * R[1][1];
    const double m12 = -sy * R[0][2] + cy * R[1][2];
    rpy[0] = atan2(-m12, m11);
    rpy[1] = atan2(-R[2][0], m00);
    rpy[2] = yaw;
}

static int pose_of(const double xyz[3], const double rpy[3], hpfc_pose *T)
{
    return hpfc_pose_from_xyz_rpy(xyz, rpy, T) == HPFC_OK ? 0 : -1;
}

/* ------------------------------------------------------------------ notes */

typedef struct {
    hpfc_urdf_arm *arm;
    int dropped;
} notes;

/* A note made of a head and a list of names, cut with ", ... (N more)" to fit. */
typedef struct {
    char buf[HPFC_URDF_NOTE_LEN];
    size_t len;
    int count, shown;
    int cut;
} note_list;

static void list_start(note_list *nl)
{
    nl->buf[0] = '\0';
    nl->len = 0;
    nl->count = nl->shown = 0;
    nl->cut = 0;
}

static void list_add(note_list *nl, const char *name)
{
    const size_t room = sizeof nl->buf - 24; /* for ", ... (NNNN more)" */
    const size_t need = strlen(name) + (nl->shown ? 2 : 0);
    ++nl->count;
    if (nl->cut || nl->len + need >= room) {
        nl->cut = 1;
        return;
    }
    if (nl->shown) {
        memcpy(nl->buf + nl->len, ", ", 2);
        nl->len += 2;
    }
    memcpy(nl->buf + nl->len, name, strlen(name));
    nl->len += strlen(name);
    nl->buf[nl->len] = '\0';
    ++nl->shown;
}

URDF_PRINTF(2, 3)
static void note_add(notes *ns, const char *fmt, ...)
{
    hpfc_urdf_arm *a = ns->arm;
    va_list ap;
    if (a->nnotes == HPFC_URDF_NOTES) {
        /* full: the last slot says how many were left out, itself among them */
        ns->dropped = ns->dropped ? ns->dropped + 1 : 2;
        (void)snprintf(a->note[HPFC_URDF_NOTES - 1], HPFC_URDF_NOTE_LEN,
                       "(%d more notes left out)", ns->dropped);
        return;
    }
    va_start(ap, fmt);
    (void)vsnprintf(a->note[a->nnotes], HPFC_URDF_NOTE_LEN, fmt, ap);
    va_end(ap);
    ++a->nnotes;
}

static void note_list_flush(notes *ns, const char *head, const note_list *nl)
{
    if (nl->count == 0) return;
    if (nl->shown < nl->count)
        note_add(ns, "%s%s, ... (%d more)", head, nl->buf, nl->count - nl->shown);
    else
        note_add(ns, "%s%s", head, nl->buf);
}

/* ------------------------------------------------------------------ inertials */

/* The inertial of moving link l with those of every link attached to it by fixed
 * joints only, in l's frame, into *out. Returns 1 when other links were lumped in, 0
 * when l's own inertial (or none) is all, -1 on error. The lumped links' names go to
 * lumped, l's to massless when no link has an inertial. */
static int lump(reader *r, int l, hpfc_urdf_inertial *out, note_list *lumped,
                note_list *massless)
{
    /* a stack of (link, pose of the link in l's frame) */
    typedef struct {
        int link;
        hpfc_pose T;
    } item;
    item *st;
    int nin = 0, other = 0, k, a, b;
    double m = 0.0, mc[3] = {0.0, 0.0, 0.0}, c[3];
    double I[3][3] = {{0.0}};
    /* first pass: masses and COMs; second: inertias about the common COM */
    int pass;
    st = (item *)malloc((size_t)r->nlink * sizeof *st);
    if (st == NULL) {
        no_memory(r);
        return -1;
    }
    for (pass = 0; pass < 2; ++pass) {
        int top = 0;
        st[top].link = l;
        hpfc_pose_identity(&st[top].T);
        ++top;
        while (top > 0) {
            const item it = st[--top];
            const u_link *L = &r->link[it.link];
            int cj;
            if (L->has_inertial) {
                double ck[3];
                hpfc_pose Tin, Tc;
                if (!(L->in.mass >= 0.0)) {
                    fail(r, L->line, "link '%.*s': negative mass %g", HPFC_URDF_NAME_MAX,
                         L->name, L->in.mass);
                    free(st);
                    return -1;
                }
                if (pose_of(L->in.xyz, L->in.rpy, &Tin)) {
                    fail(r, L->line, "link '%.*s': inertial origin not finite",
                         HPFC_URDF_NAME_MAX, L->name);
                    free(st);
                    return -1;
                }
                hpfc_pose_mul(&it.T, &Tin, &Tc);
                for (k = 0; k < 3; ++k) ck[k] = Tc.p[k];
                if (pass == 0) {
                    ++nin;
                    if (it.link != l) {
                        ++other;
                        list_add(lumped, L->name);
                    }
                    m += L->in.mass;
                    for (k = 0; k < 3; ++k) mc[k] += L->in.mass * ck[k];
                } else {
                    /* R Ic R' + m (|d|^2 E - d d'), d = ck - c */
                    double Ic[3][3], d[3], d2;
                    Ic[0][0] = L->in.ixx;
                    Ic[1][1] = L->in.iyy;
                    Ic[2][2] = L->in.izz;
                    Ic[0][1] = Ic[1][0] = L->in.ixy;
                    Ic[0][2] = Ic[2][0] = L->in.ixz;
                    Ic[1][2] = Ic[2][1] = L->in.iyz;
                    for (k = 0; k < 3; ++k) d[k] = ck[k] - c[k];
                    d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    for (a = 0; a < 3; ++a)
                        for (b = 0; b < 3; ++b) {
                            double s = 0.0;
                            int p, q;
                            for (p = 0; p < 3; ++p)
                                for (q = 0; q < 3; ++q) s += Tc.R[a][p] * Ic[p][q] * Tc.R[b][q];
                            I[a][b] += s + L->in.mass * ((a == b ? d2 : 0.0) - d[a] * d[b]);
                        }
                }
            }
            for (cj = L->first_child; cj >= 0; cj = r->joint[cj].next_sibling) {
                const u_joint *j = &r->joint[cj];
                hpfc_pose O;
                if (j->type != J_FIXED) continue;
                if (pose_of(j->xyz, j->rpy, &O)) {
                    fail(r, j->line, "joint '%.*s': origin not finite", HPFC_URDF_NAME_MAX,
                         j->name);
                    free(st);
                    return -1;
                }
                st[top].link = j->child;
                hpfc_pose_mul(&it.T, &O, &st[top].T);
                ++top;
            }
        }
        if (pass == 0) {
            if (nin == 0 || other == 0) break; /* nothing to lump */
            for (k = 0; k < 3; ++k) c[k] = m > 0.0 ? mc[k] / m : 0.0;
        }
    }
    free(st);
    if (nin == 0) {
        memset(out, 0, sizeof *out);
        list_add(massless, r->link[l].name);
        return 0;
    }
    if (other == 0) {
        *out = r->link[l].in; /* as written */
        return 0;
    }
    memset(out, 0, sizeof *out);
    out->mass = m;
    for (k = 0; k < 3; ++k) out->xyz[k] = c[k];
    out->ixx = I[0][0];
    out->iyy = I[1][1];
    out->izz = I[2][2];
    out->ixy = 0.5 * (I[0][1] + I[1][0]);
    out->ixz = 0.5 * (I[0][2] + I[2][0]);
    out->iyz = 0.5 * (I[1][2] + I[2][1]);
    {
        const double v[10] = {out->mass, out->xyz[0], out->xyz[1], out->xyz[2], out->ixx,
                              out->iyy,  out->izz,    out->ixy,    out->ixz,    out->iyz};
        for (k = 0; k < 10; ++k)
            if (!isfinite(v[k])) {
                fail(r, r->link[l].line, "link '%.*s': the lumped inertial is not finite",
                     HPFC_URDF_NAME_MAX, r->link[l].name);
                return -1;
            }
    }
    return 1;
}

/* ------------------------------------------------------------------ the chain */

static int name_fits(reader *r, long line, const char *what, const char *name)
{
    if (strlen(name) < HPFC_URDF_NAME_MAX) return 1;
    fail(r, line, "%s '%.40s...' is longer than %d bytes", what, name, HPFC_URDF_NAME_MAX - 1);
    return 0;
}


/* The joint limits of moving joint j into J, and its flags. */
static int joint_limits(reader *r, const u_joint *j, hpfc_joint *J, unsigned *flags)
{
    const int n = HPFC_URDF_NAME_MAX;
    if (j->type == J_REVOLUTE) {
        if (!j->has_limit) {
            fail(r, j->line, "joint '%.*s': a revolute joint needs <limit> (URDF)", n, j->name);
            return -1;
        }
        J->lower = j->has_lower ? j->lower : 0.0;
        J->upper = j->has_upper ? j->upper : 0.0;
        if (!(J->lower < J->upper)) {
            fail(r, j->line, "joint '%.*s': <limit lower=\"%g\" upper=\"%g\">: lower must be "
                 "below upper", n, j->name, J->lower, J->upper);
            return -1;
        }
    } else {
        J->lower = -HPFC_URDF_CONTINUOUS_LIMIT;
        J->upper = HPFC_URDF_CONTINUOUS_LIMIT;
        *flags |= HPFC_URDF_CONTINUOUS;
    }
    if (!j->has_limit || !j->has_velocity) {
        fail(r, j->line, "joint '%.*s': no velocity limit (<limit velocity>): the URDF and "
             "the controller need it", n, j->name);
        return -1;
    }
    if (!(j->velocity > 0.0)) {
        fail(r, j->line, "joint '%.*s': <limit velocity=\"%g\">: must be > 0", n, j->name,
             j->velocity);
        return -1;
    }
    J->vel_max = j->velocity;
    if (j->has_effort && j->effort < 0.0) {
        fail(r, j->line, "joint '%.*s': <limit effort=\"%g\">: negative", n, j->name, j->effort);
        return -1;
    }
    J->effort_max = j->has_effort ? j->effort : 0.0;
    if (!(J->effort_max > 0.0)) {
        J->effort_max = 0.0;
        *flags |= HPFC_URDF_EFFORT_UNKNOWN;
    }
    if (j->has_accel && j->accel < 0.0) {
        fail(r, j->line, "joint '%.*s': <limit acceleration=\"%g\">: negative", n, j->name,
             j->accel);
        return -1;
    }
    J->acc_max = j->has_accel ? j->accel : 0.0;
    return 0;
}

/* The axis of moving joint j, normalised (scaled first: no overflow in the squares). */
static int joint_axis(reader *r, const u_joint *j, double axis[3])
{
    double m = 0.0, s;
    int k;
    for (k = 0; k < 3; ++k)
        if (fabs(j->axis[k]) > m) m = fabs(j->axis[k]);
    if (!(m > 0.0)) {
        fail(r, j->line, "joint '%.*s': <axis xyz=\"0 0 0\">: a zero axis", HPFC_URDF_NAME_MAX,
             j->name);
        return -1;
    }
    for (k = 0; k < 3; ++k) axis[k] = j->axis[k] / m;
    s = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    for (k = 0; k < 3; ++k) axis[k] /= s;
    return 0;
}

static int build_arm(reader *r, int base, int tip, hpfc_urdf_arm *arm, notes *ns)
{
    hpfc_chain *ch = &arm->chain;
    int *path, np = 0, i, l, nmov = 0, nfold = 0;
    hpfc_pose T;
    const int n = HPFC_URDF_NAME_MAX;
    path = (int *)malloc((size_t)(r->njoint > 0 ? r->njoint : 1) * sizeof *path);
    if (path == NULL) {
        no_memory(r);
        return -1;
    }
    /* tip up to base */
    for (l = tip; l != base; l = r->joint[r->link[l].parent].parent) path[np++] = r->link[l].parent;
    /* base to tip */
    for (i = 0; i < np / 2; ++i) {
        const int t = path[i];
        path[i] = path[np - 1 - i];
        path[np - 1 - i] = t;
    }
    for (i = 0; i < np; ++i) {
        const u_joint *j = &r->joint[path[i]];
        if (!is_moving(j) && j->type != J_FIXED) {
            fail(r, j->line, "joint '%.*s' in the chain %.*s -> %.*s is %s: only revolute, "
                 "continuous and fixed joints can be in it", n, j->name, n,
                 r->link[base].name, n, r->link[tip].name, jtype_name[j->type]);
            goto out;
        }
        if (j->mimic && is_moving(j)) {
            fail(r, j->line, "joint '%.*s' in the chain %.*s -> %.*s mimics joint '%.*s': a "
                 "chain's joints move on their own", n, j->name, n, r->link[base].name, n,
                 r->link[tip].name, n, j->mimic_of);
            goto out;
        }
        if (is_moving(j)) ++nmov;
    }
    if (nmov > HPFC_MAX_DOF) {
        fail(r, 0, "the chain %.*s -> %.*s has %d moving joints, more than %d "
             "(HPFC_MAX_DOF): name a base or tip link", n, r->link[base].name, n,
             r->link[tip].name, nmov, HPFC_MAX_DOF);
        goto out;
    }
    if (nmov == 0) {
        fail(r, 0, "the chain %.*s -> %.*s has no revolute or continuous joint", n,
             r->link[base].name, n, r->link[tip].name);
        goto out;
    }
    if (!name_fits(r, r->link[base].line, "link name", r->link[base].name)
        || !name_fits(r, r->link[tip].line, "link name", r->link[tip].name))
        goto out;
    copy_name(arm->base, r->link[base].name);
    copy_name(arm->tip, r->link[tip].name);

    memset(ch, 0, sizeof *ch);
    ch->n = nmov;
    hpfc_pose_identity(&T);
    nmov = 0;
    for (i = 0; i < np && !r->failed; ++i) {
        const u_joint *j = &r->joint[path[i]];
        hpfc_pose O;
        if (pose_of(j->xyz, j->rpy, &O)) { /* not reached: the numbers are finite */
            fail(r, j->line, "joint '%.*s': origin not finite", n, j->name);
            break;
        }
        if (j->type == J_FIXED) {
            hpfc_pose P;
            hpfc_pose_mul(&T, &O, &P);
            T = P;
            ++nfold;
            continue;
        }
        {
            hpfc_joint *J = &ch->joint[nmov];
            const u_link *child = &r->link[j->child];
            if (!name_fits(r, j->line, "joint name", j->name)
                || !name_fits(r, child->line, "link name", child->name))
                break;
            copy_name(arm->joint_name[nmov], j->name);
            copy_name(arm->link_name[nmov], child->name);
            arm->joint_line[nmov] = j->line;
            if (joint_axis(r, j, J->axis) || joint_limits(r, j, J, &arm->flags[nmov])) break;
            if (nmov == 0) {
                /* the fixed joints before the first moving one: the base pose */
                ch->base = T;
                memcpy(J->xyz, j->xyz, sizeof J->xyz);
                memcpy(J->rpy, j->rpy, sizeof J->rpy);
            } else if (nfold > 0) {
                hpfc_pose P;
                hpfc_pose_mul(&T, &O, &P);
                memcpy(J->xyz, P.p, sizeof J->xyz);
                hpfc_urdf_rpy_of((const double(*)[3])P.R, J->rpy);
                arm->flags[nmov] |= HPFC_URDF_FOLDED;
            } else {
                memcpy(J->xyz, j->xyz, sizeof J->xyz);
                memcpy(J->rpy, j->rpy, sizeof J->rpy);
            }
            hpfc_pose_identity(&T);
            nfold = 0;
            ++nmov;
        }
    }
    if (r->failed) goto out;
    ch->flange = T; /* the fixed joints after the last moving one: to the tip's frame */
    hpfc_pose_identity(&ch->sensor);
    hpfc_pose_identity(&ch->tcp);
    if (hpfc_chain_init(ch) != HPFC_OK) {
        fail(r, 0, "the chain %.*s -> %.*s is refused by hpfc_chain_init (numbers too large?)",
             n, r->link[base].name, n, r->link[tip].name);
        goto out;
    }

    /* inertials, and the notes of what was chosen or left out */
    {
        note_list lumped, massless, cont, eff, off;
        char *on_chain = (char *)calloc((size_t)(r->njoint > 0 ? r->njoint : 1), 1);
        if (on_chain == NULL) {
            no_memory(r);
            goto out;
        }
        list_start(&lumped);
        list_start(&massless);
        list_start(&cont);
        list_start(&eff);
        list_start(&off);
        nmov = 0;
        for (i = 0; i < np; ++i) {
            const u_joint *j = &r->joint[path[i]];
            on_chain[path[i]] = 1;
            if (!is_moving(j)) continue;
            {
                const int rc = lump(r, j->child, &arm->inertial[nmov], &lumped, &massless);
                if (rc < 0) break;
                if (rc > 0) arm->flags[nmov] |= HPFC_URDF_LUMPED;
            }
            if (arm->flags[nmov] & HPFC_URDF_CONTINUOUS) list_add(&cont, j->name);
            if (arm->flags[nmov] & HPFC_URDF_EFFORT_UNKNOWN) list_add(&eff, j->name);
            ++nmov;
        }
        for (i = 0; i < r->njoint && !r->failed; ++i)
            if (!on_chain[i]) list_add(&off, r->joint[i].name);
        free(on_chain);
        if (r->failed) goto out;
        if (off.count > 0) {
            char head[64];
            (void)snprintf(head, sizeof head, "ignored %d joint%s off the chain: ", off.count,
                           off.count == 1 ? "" : "s");
            note_list_flush(ns, head, &off);
        }
        note_list_flush(ns, "continuous joints, limits taken as -2 pi .. 2 pi: ", &cont);
        note_list_flush(ns, "effort 0 or missing, unknown (effort_max 0): ", &eff);
        note_list_flush(ns, "links on fixed joints lumped into their moving link's inertial: ",
                        &lumped);
        note_list_flush(ns, "moving links without an inertial (mass 0): ", &massless);
    }
out:
    free(path);
    return r->failed ? -1 : 0;
}

/* ------------------------------------------------------------------ entry points */

int hpfc_urdf_parse(const char *xml, size_t len, const char *base, const char *tip,
                    hpfc_urdf_arm *arm, char *err, size_t errlen)
{
    reader rd;
    reader *r = &rd;
    name_ref *refs = NULL;
    notes ns;
    int root, b, t;
    if (err != NULL && errlen > 0) err[0] = '\0';
    if (arm == NULL) {
        if (err != NULL && errlen > 0) (void)snprintf(err, errlen, "no arm to fill (NULL)");
        return -1;
    }
    memset(arm, 0, sizeof *arm);
    memset(r, 0, sizeof *r);
    r->err = err;
    r->errlen = err != NULL ? errlen : 0;
    if (xml == NULL && len > 0) {
        fail(r, 0, "no input (NULL)");
        return -1;
    }
    ns.arm = arm;
    ns.dropped = 0;
    if (read_xml(r, xml != NULL ? xml : "", len)) goto out;
    refs = index_names(r);
    if (refs == NULL) goto out;
    root = build_tree(r, refs);
    if (root < 0) goto out;
    if (base != NULL) {
        b = find_ref(refs, r->nlink, base);
        if (b < 0) {
            fail(r, 0, "base link '%.*s' not found", HPFC_URDF_NAME_MAX, base);
            goto out;
        }
    } else {
        b = root;
        note_add(&ns, "no base link given: took the root link '%.*s'", HPFC_URDF_NAME_MAX,
                 r->link[b].name);
    }
    if (tip != NULL) {
        int l;
        t = find_ref(refs, r->nlink, tip);
        if (t < 0) {
            fail(r, 0, "tip link '%.*s' not found", HPFC_URDF_NAME_MAX, tip);
            goto out;
        }
        for (l = t; l != b && r->link[l].parent >= 0; l = r->joint[r->link[l].parent].parent) {
        }
        if (l != b) {
            fail(r, 0, "tip link '%.*s' is not below base link '%.*s'", HPFC_URDF_NAME_MAX, tip,
                 HPFC_URDF_NAME_MAX, r->link[b].name);
            goto out;
        }
    } else {
        int depth, ties, tie2;
        t = deepest_leaf(r, b, &depth, &ties, &tie2);
        if (t < 0) goto out;
        if (depth == 0) {
            fail(r, 0, "no revolute or continuous joint below link '%.*s' (prismatic, planar, "
                 "floating and mimic joints end a default chain): name the base and tip",
                 HPFC_URDF_NAME_MAX, r->link[b].name);
            goto out;
        }
        if (ties > 1)
            note_add(&ns, "no tip link given: took '%.*s', the deepest leaf below '%.*s' (%d "
                     "moving joints); %d leaves tie, the first in the file taken (next: '%.*s')",
                     HPFC_URDF_NAME_MAX / 2, r->link[t].name, HPFC_URDF_NAME_MAX / 2,
                     r->link[b].name, depth, ties, HPFC_URDF_NAME_MAX / 2, r->link[tie2].name);
        else
            note_add(&ns, "no tip link given: took '%.*s', the deepest leaf below '%.*s' (%d "
                     "moving joints)",
                     HPFC_URDF_NAME_MAX, r->link[t].name, HPFC_URDF_NAME_MAX, r->link[b].name,
                     depth);
    }
    if (build_arm(r, b, t, arm, &ns)) goto out;
    copy_name(arm->robot_name, r->robot_name);
out:
    free(refs);
    reader_free(r);
    if (r->failed) {
        memset(arm, 0, sizeof *arm);
        return -1;
    }
    return 0;
}

int hpfc_urdf_load(const char *path, const char *base, const char *tip, hpfc_urdf_arm *arm,
                   char *err, size_t errlen)
{
    FILE *fp;
    char *buf = NULL, msg[512];
    size_t len = 0, cap = 0;
    int rc;
    if (err != NULL && errlen > 0) err[0] = '\0';
    if (arm != NULL) memset(arm, 0, sizeof *arm);
    if (path == NULL) {
        if (err != NULL && errlen > 0) (void)snprintf(err, errlen, "no file name (NULL)");
        return -1;
    }
    fp = input_file_open(path, "rb", err, errlen);
    if (fp == NULL) return -1;
    for (;;) {
        size_t got;
        if (len > HPFC_URDF_FILE_MAX) {
            free(buf);
            (void)fclose(fp);
            if (err != NULL && errlen > 0)
                (void)snprintf(err, errlen, "%s: larger than %u MiB, not read",
                               path, (unsigned)(HPFC_URDF_FILE_MAX >> 20));
            return -1;
        }
        if (len == cap) {
            size_t ncap = cap ? 2 * cap : 65536;
            if (ncap > (size_t)HPFC_URDF_FILE_MAX + 1) ncap = (size_t)HPFC_URDF_FILE_MAX + 1;
            char *nb = ncap > cap ? (char *)realloc(buf, ncap) : NULL;
            if (nb == NULL) {
                free(buf);
                (void)fclose(fp);
                if (err != NULL && errlen > 0)
                    (void)snprintf(err, errlen, "%s: out of memory", path);
                return -1;
            }
            buf = nb;
            cap = ncap;
        }
        got = fread(buf + len, 1, cap - len, fp);
        len += got;
        if (got == 0) break;
    }
    if (ferror(fp)) {
        free(buf);
        (void)fclose(fp);
        if (err != NULL && errlen > 0) (void)snprintf(err, errlen, "%s: read error", path);
        return -1;
    }
    (void)fclose(fp);
    msg[0] = '\0';
    rc = hpfc_urdf_parse(buf, len, base, tip, arm, msg, sizeof msg);
    free(buf);
    if (rc != 0 && err != NULL && errlen > 0) (void)snprintf(err, errlen, "%s: %s", path, msg);
    return rc;
}
