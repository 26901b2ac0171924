/* hpfc_step on 6-joint arms (docs/method.md, "6-joint arms"): a UR5e-class and a KR 6
 * R900-class arm (tests/support/arms6.c) built from their published kinematics, each
 * claim checked against an oracle of its own, not against the step's own reading:
 *   - the chains against a standard DH product of the published tables, and their
 *     Jacobians against central differences; the URDF files against the C tables;
 *   - levels 1 and 2 rebuilt here from docs/method.md secs. 2.6 and 2.8 (the constraint
 *     functions from the wrench as given, the errors from the poses), solved exactly
 *     when level 2 tracks three components, with nothing left for level 3 and its whole
 *     request reported missed;
 *   - with two tracked components, level 3 acting exactly in the one direction left, a
 *     null vector of [A_1; A_2] computed here from 5 x 5 minors;
 *   - with the inequality or joint-limit rows in level 1, level 2 a least-squares
 *     solution over a null-space basis of A_1 computed here by elimination;
 *   - near a wrist singularity, the rank-loss status or a truncated level 2, decided
 *     where this file's own singular values of A_1 say, and no spike in the command. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hpfc/hpfc.h"
#include "arms6.h"
#include "rng.h"

#define PI 3.14159265358979323846
#define NJ 6

/* ------------------------------------------------------------------ small algebra */

static double dot(const double *a, const double *b, int n)
{
    double s = 0.0;
    int i;
    for (i = 0; i < n; ++i) s += a[i] * b[i];
    return s;
}

static double norm(const double *x, int n) { return sqrt(dot(x, x, n)); }

/* C = A B for 3 x 3 */
static void mul3(const double A[3][3], const double B[3][3], double C[3][3])
{
    int i, j, k;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j) {
            C[i][j] = 0.0;
            for (k = 0; k < 3; ++k) C[i][j] += A[i][k] * B[k][j];
        }
}

/* rotation vector of R (0 < angle < pi), the textbook formula */
static void rot_log(const double R[3][3], double w[3])
{
    double c = 0.5 * (R[0][0] + R[1][1] + R[2][2] - 1.0), th, f;
    if (c > 1.0) c = 1.0;
    if (c < -1.0) c = -1.0;
    th = acos(c);
    f = th < 1e-12 ? 0.5 : 0.5 * th / sin(th);
    w[0] = f * (R[2][1] - R[1][2]);
    w[1] = f * (R[0][2] - R[2][0]);
    w[2] = f * (R[1][0] - R[0][1]);
}

/* determinant of the k x k matrix M (row stride 8) by elimination, partial pivoting */
static double det(double M[8][8], int k)
{
    double d = 1.0;
    int i, j, r;
    for (i = 0; i < k; ++i) {
        int p = i;
        for (r = i + 1; r < k; ++r)
            if (fabs(M[r][i]) > fabs(M[p][i])) p = r;
        if (M[p][i] == 0.0) return 0.0;
        if (p != i) {
            for (j = 0; j < k; ++j) {
                const double t = M[i][j];
                M[i][j] = M[p][j];
                M[p][j] = t;
            }
            d = -d;
        }
        d *= M[i][i];
        for (r = i + 1; r < k; ++r) {
            const double f = M[r][i] / M[i][i];
            for (j = i; j < k; ++j) M[r][j] -= f * M[i][j];
        }
    }
    return d;
}

/* The null vector of a 5 x 6 matrix of rank 5: v_j = (-1)^j det(A without column j)
 * (the generalised cross product), normalised. */
static void null_5x6(const double A[5][NJ], double v[NJ])
{
    double M[8][8], nv;
    int j, r, c, cc;
    for (j = 0; j < NJ; ++j) {
        for (r = 0; r < 5; ++r)
            for (c = 0, cc = 0; c < NJ; ++c)
                if (c != j) M[r][cc++] = A[r][c];
        v[j] = (j % 2 ? -1.0 : 1.0) * det(M, 5);
    }
    nv = norm(v, NJ);
    for (j = 0; j < NJ; ++j) v[j] /= nv;
}

/* An orthonormal basis Z (rows) of the null space of the m x 6 matrix A (m < 6), by
 * reduction to row echelon form with complete pivoting and back substitution for each
 * free column, then Gram-Schmidt. Returns the dimension (6 - rank at tolerance tol). */
static int null_basis(const double A[][NJ], int m, double tol, double Z[NJ][NJ])
{
    double R[NJ][NJ];
    int piv[NJ], isp[NJ], rank = 0, i, j, k, l;
    for (i = 0; i < m; ++i)
        for (j = 0; j < NJ; ++j) R[i][j] = A[i][j];
    for (j = 0; j < NJ; ++j) isp[j] = 0;
    for (i = 0; i < m; ++i) {
        int br = -1, bc = -1;
        double best = tol;
        for (k = i; k < m; ++k)
            for (j = 0; j < NJ; ++j)
                if (!isp[j] && fabs(R[k][j]) > best) {
                    best = fabs(R[k][j]);
                    br = k;
                    bc = j;
                }
        if (br < 0) break;
        for (j = 0; j < NJ; ++j) {
            const double t = R[i][j];
            R[i][j] = R[br][j];
            R[br][j] = t;
        }
        piv[i] = bc;
        isp[bc] = 1;
        for (k = 0; k < m; ++k)
            if (k != i) {
                const double f = R[k][bc] / R[i][bc];
                for (j = 0; j < NJ; ++j) R[k][j] -= f * R[i][j];
            }
        ++rank;
    }
    l = 0;
    for (j = 0; j < NJ; ++j) {
        double z[NJ];
        if (isp[j]) continue;
        for (k = 0; k < NJ; ++k) z[k] = 0.0;
        z[j] = 1.0;
        for (i = 0; i < rank; ++i) z[piv[i]] = -R[i][j] / R[i][piv[i]];
        for (k = 0; k < l; ++k) {
            const double c = dot(Z[k], z, NJ);
            for (i = 0; i < NJ; ++i) z[i] -= c * Z[k][i];
        }
        {
            const double nz = norm(z, NJ);
            for (i = 0; i < NJ; ++i) Z[l][i] = z[i] / nz;
        }
        ++l;
    }
    return l;
}

/* Singular values of the 3 x n matrix A (descending): square roots of the eigenvalues
 * of the symmetric 3 x 3 A A', by the trigonometric solution of its characteristic
 * cubic. */
static void sv_3xn(const double A[3][NJ], int n, double s[3])
{
    double G[3][3], q, p1, p2, p, B[3][3], r, phi, e[3];
    int i, j;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j) G[i][j] = dot(A[i], A[j], n);
    p1 = G[0][1] * G[0][1] + G[0][2] * G[0][2] + G[1][2] * G[1][2];
    q = (G[0][0] + G[1][1] + G[2][2]) / 3.0;
    p2 = (G[0][0] - q) * (G[0][0] - q) + (G[1][1] - q) * (G[1][1] - q) +
         (G[2][2] - q) * (G[2][2] - q) + 2.0 * p1;
    p = sqrt(p2 / 6.0);
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j) B[i][j] = (G[i][j] - (i == j ? q : 0.0)) / p;
    r = 0.5 * (B[0][0] * (B[1][1] * B[2][2] - B[1][2] * B[2][1]) -
               B[0][1] * (B[1][0] * B[2][2] - B[1][2] * B[2][0]) +
               B[0][2] * (B[1][0] * B[2][1] - B[1][1] * B[2][0]));
    if (r <= -1.0) phi = PI / 3.0;
    else if (r >= 1.0) phi = 0.0;
    else phi = acos(r) / 3.0;
    e[0] = q + 2.0 * p * cos(phi);
    e[2] = q + 2.0 * p * cos(phi + 2.0 * PI / 3.0);
    e[1] = 3.0 * q - e[0] - e[2];
    for (i = 0; i < 3; ++i) s[i] = sqrt(fmax(e[i], 0.0));
}

/* ------------------------------------------------------------------ the arms */

/* The published DH tables, standard convention T_i = Rz(th_i) Tz(d_i) Tx(a_i) Rx(al_i),
 * th_i = s_i q_i + off_i (arms6.c says where each number comes from). */
typedef struct {
    double a, al, d, s, off;
} dh_row;

static const dh_row dh_tables[ARMS6_COUNT][NJ] = {
    {{0.0, PI / 2, 0.1625, 1, 0},
     {-0.425, 0.0, 0.0, 1, 0},
     {-0.3922, 0.0, 0.0, 1, 0},
     {0.0, PI / 2, 0.1333, 1, 0},
     {0.0, -PI / 2, 0.0997, 1, 0},
     {0.0, 0.0, 0.0996, 1, 0}},
    {{0.025, -PI / 2, 0.400, -1, 0},
     {0.455, 0.0, 0.0, 1, 0},
     {0.035, -PI / 2, 0.0, 1, -PI / 2},
     {0.0, PI / 2, 0.420, -1, 0},
     {0.0, -PI / 2, 0.0, 1, 0},
     {0.0, 0.0, 0.080, -1, PI}},
};

/* flange pose by the DH product: T <- T T_i, so p <- p + R p_i, R <- R R_i */
static void dh_fk(int which, const double *q, double R[3][3], double p[3])
{
    double Rc[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    int i, a, b;
    for (a = 0; a < 3; ++a) p[a] = 0.0;
    for (i = 0; i < NJ; ++i) {
        const dh_row *r = &dh_tables[which][i];
        const double th = r->s * q[i] + r->off;
        const double ct = cos(th), st = sin(th), ca = cos(r->al), sa = sin(r->al);
        const double Ri[3][3] = {{ct, -st * ca, st * sa}, {st, ct * ca, -ct * sa}, {0.0, sa, ca}};
        const double pi_[3] = {r->a * ct, r->a * st, r->d};
        double Rn[3][3];
        for (a = 0; a < 3; ++a)
            for (b = 0; b < 3; ++b) p[a] += Rc[a][b] * pi_[b];
        mul3((const double(*)[3])Rc, Ri, Rn);
        memcpy(Rc, Rn, sizeof Rn);
    }
    memcpy(R, Rc, sizeof Rc);
}

static void make_arm(int which, hpfc_chain *c, int with_tool)
{
    assert_int_equal(arms6_chain(which, c), HPFC_OK);
    if (with_tool) {
        /* an F/T sensor 30 mm thick and a 60 mm tool, axes parallel to the flange's */
        const double s_xyz[3] = {0.0, 0.0, 0.030}, t_xyz[3] = {0.0, 0.0, 0.060};
        const double zero[3] = {0.0, 0.0, 0.0};
        assert_int_equal(hpfc_chain_set_tool(c, s_xyz, zero, t_xyz, zero), HPFC_OK);
    }
}

static void random_q(rng_state *r, const hpfc_chain *c, double *q)
{
    int i;
    for (i = 0; i < c->n; ++i) q[i] = rng_range(r, c->joint[i].lower, c->joint[i].upper);
}

/* ------------------------------------------------------------------ 1. the tables */

/* Each chain's flange against the DH product of its published table, at random
 * postures over the whole joint ranges; the hand-computed q = 0 flange; J (the oracle of
 * every later level rebuild) against central differences of the FK, and Jn = R' J. */
static void test_chains_against_dh(void **st)
{
    int which;
    (void)st;
    for (which = 0; which < ARMS6_COUNT; ++which) {
        hpfc_chain c, ct;
        hpfc_kin k;
        rng_state r;
        double worst_p = 0.0, worst_R = 0.0, worst_J = 0.0, worst_Jn = 0.0;
        int t, i, a, b, j;
        make_arm(which, &c, 0);
        make_arm(which, &ct, 1);
        rng_seed(&r, 61 + (uint64_t)which);
        for (t = 0; t < 1000; ++t) {
            double q[HPFC_MAX_DOF] = {0}, R[3][3], p[3];
            random_q(&r, &c, q);
            assert_int_equal(hpfc_kin_eval(&c, q, &k), HPFC_OK);
            dh_fk(which, q, R, p);
            for (a = 0; a < 3; ++a) {
                worst_p = fmax(worst_p, fabs(k.flange.p[a] - p[a]));
                for (b = 0; b < 3; ++b) worst_R = fmax(worst_R, fabs(k.flange.R[a][b] - R[a][b]));
            }
            if (t >= 250) continue;
            /* with the tool: J by central differences, h = 1e-6 */
            assert_int_equal(hpfc_kin_eval(&ct, q, &k), HPFC_OK);
            for (j = 0; j < NJ; ++j) {
                double qp[HPFC_MAX_DOF], qm[HPFC_MAX_DOF], D[3][3], Rm_t[3][3], w[3];
                hpfc_pose Tp, Tm;
                const double h = 1e-6;
                memcpy(qp, q, sizeof qp);
                memcpy(qm, q, sizeof qm);
                qp[j] += h;
                qm[j] -= h;
                assert_int_equal(hpfc_kin_fk(&ct, qp, &Tp), HPFC_OK);
                assert_int_equal(hpfc_kin_fk(&ct, qm, &Tm), HPFC_OK);
                for (a = 0; a < 3; ++a)
                    for (b = 0; b < 3; ++b) Rm_t[a][b] = Tm.R[b][a];
                mul3((const double(*)[3])Tp.R, (const double(*)[3])Rm_t, D);
                rot_log((const double(*)[3])D, w);
                for (a = 0; a < 3; ++a) {
                    worst_J = fmax(worst_J, fabs(k.J[a][j] - (Tp.p[a] - Tm.p[a]) / (2.0 * h)));
                    worst_J = fmax(worst_J, fabs(k.J[3 + a][j] - w[a] / (2.0 * h)));
                }
                for (a = 0; a < 3; ++a) {
                    double v = 0.0, om = 0.0;
                    for (b = 0; b < 3; ++b) {
                        v += k.tcp.R[b][a] * k.J[b][j];
                        om += k.tcp.R[b][a] * k.J[3 + b][j];
                    }
                    worst_Jn = fmax(worst_Jn, fmax(fabs(k.Jn[a][j] - v), fabs(k.Jn[3 + a][j] - om)));
                }
            }
        }
        print_message("%s: flange vs DH of the published table, 1000 postures: worst |dp| %.2e m, "
                      "|dR| %.2e; |J-FD| %.2e, |Jn-R'J| %.2e (250 postures, with a tool)\n",
                      arms6_name(which), worst_p, worst_R, worst_J, worst_Jn);
        assert_true(worst_p <= 1e-12);
        assert_true(worst_R <= 1e-12);
        assert_true(worst_J <= 1e-7);
        assert_true(worst_Jn <= 1e-15);
        /* q = 0 by hand: UR5e x = a2 + a3, y = -(d4 + d6), z = d1 - d5; KR: stretched
         * forward, x = a1 + a2 + d4 + d6, z = d1 + a3, flange z along +x */
        {
            const double q0[HPFC_MAX_DOF] = {0};
            const double want[ARMS6_COUNT][3] = {{-0.425 - 0.3922, -(0.1333 + 0.0996), 0.1625 - 0.0997},
                                                 {0.025 + 0.455 + 0.420 + 0.080, 0.0, 0.400 + 0.035}};
            assert_int_equal(hpfc_kin_eval(&c, q0, &k), HPFC_OK);
            for (a = 0; a < 3; ++a) assert_true(fabs(k.flange.p[a] - want[which][a]) <= 1e-12);
            if (which == ARMS6_KR6) {
                assert_true(fabs(k.flange.R[0][2] - 1.0) <= 1e-12); /* z forward */
                assert_true(fabs(k.flange.R[2][0] + 1.0) <= 1e-12); /* x down */
            }
        }
        /* the home: flange straight down, inside the soft limits */
        {
            double qh[HPFC_MAX_DOF];
            assert_int_equal(arms6_home(which, qh), HPFC_OK);
            assert_int_equal(hpfc_kin_eval(&c, qh, &k), HPFC_OK);
            assert_true(k.flange.R[2][2] < -1.0 + 1e-12);
            for (i = 0; i < NJ; ++i)
                assert_true(qh[i] > c.joint[i].lower + 0.1 && qh[i] < c.joint[i].upper - 0.1);
        }
    }
    {
        hpfc_chain c;
        double q[HPFC_MAX_DOF];
        assert_int_equal(arms6_chain(ARMS6_COUNT, &c), HPFC_E_NOT_FOUND);
        assert_int_equal(arms6_home(-1, q), HPFC_E_NOT_FOUND);
        assert_null(arms6_name(2));
        assert_null(arms6_urdf(-1));
    }
}

/* ------------------------------------------------------------------ 2. the URDF files */

static char urdf_buf[32768];

/* The text of the first <tag ...> that starts in [b, e), NUL-terminated in out. */
static int tag_in(const char *b, const char *e, const char *tag, char *out, size_t cap)
{
    const char *s = strstr(b, tag), *t;
    size_t len;
    if (s == NULL || s >= e) return 0;
    t = strchr(s, '>');
    if (t == NULL) return 0;
    len = (size_t)(t - s);
    if (len + 1 > cap) return 0;
    memcpy(out, s, len);
    out[len] = '\0';
    return 1;
}

/* The count numbers of attribute attr (attr="a b c") of a tag's text; 1 on success. */
static int attr_nums(const char *tagtext, const char *attr, double *v, int count)
{
    char key[32];
    const char *s;
    char *end;
    int i;
    snprintf(key, sizeof key, " %s=\"", attr);
    s = strstr(tagtext, key);
    if (s == NULL) return 0;
    s += strlen(key);
    for (i = 0; i < count; ++i) {
        v[i] = strtod(s, &end);
        if (end == s) return 0;
        s = end;
    }
    return *s == '"';
}

/* Each revolute joint of the file, in order, against the chain's joint: origin xyz and
 * rpy, axis, and the limits, bit for bit (the same decimals parse to the same doubles);
 * the fixed joint to tool0 against the chain's flange. */
static void test_urdf_files_match_tables(void **st)
{
    int which;
    (void)st;
    for (which = 0; which < ARMS6_COUNT; ++which) {
        hpfc_chain c;
        FILE *f = fopen(arms6_urdf(which), "rb");
        size_t len;
        const char *s;
        char tagt[512], name[96];
        int revolute = 0, fixed = 0, k;
        make_arm(which, &c, 0);
        if (f == NULL) print_message("cannot open %s (the tests run from the repository root)\n",
                                     arms6_urdf(which));
        assert_non_null(f);
        len = fread(urdf_buf, 1, sizeof urdf_buf - 1, f);
        fclose(f);
        assert_true(len > 0 && len < sizeof urdf_buf - 1);
        urdf_buf[len] = '\0';
        snprintf(name, sizeof name, "<robot name=\"%s\"", arms6_name(which));
        assert_non_null(strstr(urdf_buf, name));
        for (s = strstr(urdf_buf, "<joint "); s != NULL; s = strstr(s + 1, "<joint ")) {
            const char *e = strstr(s, "</joint>");
            double xyz[3], rpy[3], v[1];
            int is_fixed;
            assert_non_null(e);
            assert_true(tag_in(s, e, "<joint ", tagt, sizeof tagt));
            is_fixed = strstr(tagt, " type=\"fixed\"") != NULL;
            assert_true(is_fixed || strstr(tagt, " type=\"revolute\"") != NULL);
            assert_true(tag_in(s, e, "<origin", tagt, sizeof tagt));
            assert_true(attr_nums(tagt, "xyz", xyz, 3) && attr_nums(tagt, "rpy", rpy, 3));
            if (is_fixed) {
                hpfc_pose T;
                int a, b;
                assert_true(tag_in(s, e, "<child", tagt, sizeof tagt));
                assert_non_null(strstr(tagt, "link=\"tool0\""));
                assert_int_equal(hpfc_pose_from_xyz_rpy(xyz, rpy, &T), HPFC_OK);
                for (a = 0; a < 3; ++a) {
                    assert_true(T.p[a] == c.flange.p[a]);
                    for (b = 0; b < 3; ++b) assert_true(T.R[a][b] == c.flange.R[a][b]);
                }
                ++fixed;
                continue;
            }
            assert_true(revolute < NJ);
            {
                const hpfc_joint *j = &c.joint[revolute];
                double ax[3];
                for (k = 0; k < 3; ++k) {
                    assert_true(xyz[k] == j->xyz[k]);
                    assert_true(rpy[k] == j->rpy[k]);
                }
                assert_true(tag_in(s, e, "<axis", tagt, sizeof tagt));
                assert_true(attr_nums(tagt, "xyz", ax, 3));
                for (k = 0; k < 3; ++k) assert_true(ax[k] == j->axis[k]);
                assert_true(tag_in(s, e, "<limit", tagt, sizeof tagt));
                assert_true(attr_nums(tagt, "lower", v, 1) && v[0] == j->lower);
                assert_true(attr_nums(tagt, "upper", v, 1) && v[0] == j->upper);
                assert_true(attr_nums(tagt, "velocity", v, 1) && v[0] == j->vel_max);
                assert_true(attr_nums(tagt, "effort", v, 1) && v[0] == j->effort_max);
            }
            ++revolute;
        }
        assert_int_equal(revolute, NJ);
        assert_int_equal(fixed, 1);
        print_message("%s: %d revolute joints and the tool0 joint equal to the C table\n",
                      arms6_urdf(which), revolute);
    }
}

/* ------------------------------------------------------------------ the level rebuild */

/* The paper's three levels alone (no joint-limit rows, no command scaling), filter off
 * so that the wrench the step sees is the one given: then docs/method.md secs. 2.6-2.9
 * describe the whole command. */
static void paper_params(hpfc_params *p, int which)
{
    hpfc_params_default(p);
    p->u_jl = 0.0;
    p->vel_ratio = 0.0;
    p->wc_hz = 0.0;
    assert_int_equal(arms6_home(which, p->q0), HPFC_OK);
}

static void set_motion(rng_state *r, const hpfc_chain *c, hpfc_input *in1, hpfc_input *in2);

/* Two periods of an in-contact state near q_base: the second has wrench rates. The
 * reference is the TCP a few mm and a few degrees away, moving, its twist and
 * acceleration given (so no backward difference enters b_2). */
static void contact_inputs(rng_state *r, const hpfc_chain *c, const double *q_base,
                           double spread, int lateral, hpfc_input *in1, hpfc_input *in2)
{
    int i;
    memset(in1, 0, sizeof *in1);
    for (i = 0; i < c->n; ++i) {
        in1->q[i] = q_base[i] + rng_range(r, -spread, spread);
        in1->qd[i] = rng_range(r, -0.2, 0.2);
    }
    in1->wrench[2] = rng_range(r, 10.0, 20.0);
    for (i = 3; i < 6; ++i) in1->wrench[i] = rng_range(r, -0.05, 0.05);
    if (lateral) { /* beyond Fxy_max = 20 N: the inequality row acts */
        const double a = rng_range(r, 0.0, 2.0 * PI), m = rng_range(r, 25.0, 35.0);
        in1->wrench[0] = m * cos(a);
        in1->wrench[1] = m * sin(a);
    } else { /* |Fxy| < 8.5 N: inactive even with its rate term */
        in1->wrench[0] = rng_range(r, -6.0, 6.0);
        in1->wrench[1] = rng_range(r, -6.0, 6.0);
    }
    in1->dt = 0.02;
    *in2 = *in1;
    for (i = 0; i < 3; ++i) in2->wrench[i] += rng_range(r, -0.3, 0.3);
    for (i = 3; i < 6; ++i) in2->wrench[i] += rng_range(r, -0.003, 0.003);
    set_motion(r, c, in1, in2);
}

/* The second period's joints one period on from the first's, and a reference near the
 * TCP there (the caller may have edited in1's q and qd). */
static void set_motion(rng_state *r, const hpfc_chain *c, hpfc_input *in1, hpfc_input *in2)
{
    hpfc_pose tcp;
    double w[3], Rw[3][3];
    int i;
    for (i = 0; i < c->n; ++i) {
        in2->q[i] = in1->q[i] + in1->qd[i] * in1->dt;
        in2->qd[i] = in1->qd[i];
    }
    assert_int_equal(hpfc_kin_fk(c, in2->q, &tcp), HPFC_OK);
    for (i = 0; i < 3; ++i) {
        w[i] = rng_range(r, -0.05, 0.05);
        tcp.p[i] += rng_range(r, -0.005, 0.005);
    }
    hpfc_rot_exp(w, Rw);
    mul3((const double(*)[3])Rw, (const double(*)[3])tcp.R, in1->ref.pose.R);
    memcpy(in1->ref.pose.p, tcp.p, sizeof tcp.p);
    for (i = 0; i < 6; ++i) {
        in1->ref.twist[i] = rng_range(r, -0.02, 0.02);
        in1->ref.accel[i] = rng_range(r, -0.05, 0.05);
    }
    in1->ref.flags = HPFC_REF_HAS_TWIST | HPFC_REF_HAS_ACCEL;
    in2->ref = in1->ref;
}

/* The three levels of the second period, from docs/method.md and the inputs alone (the
 * Jacobians from hpfc_kin_eval, checked above against finite differences). The
 * step's reported constraint functions and errors are compared, not used. */
typedef struct {
    int m1, m2;
    double A1[NJ][NJ], b1[NJ];  /* level 1: 3 equalities, the inequality, limit rows */
    double A2[NJ][NJ], b2[NJ];  /* level 2: the track_mask rows of J */
    double b3[NJ];              /* level 3, A_3 = I */
    double mismatch;            /* largest relative difference to the step's phi, err */
} levels6;

static double rel(double a, double b) { return fabs(a - b) / (1.0 + fabs(b)); }

static void rebuild(const hpfc_chain *c, const hpfc_params *p, const hpfc_input *in1,
                    const hpfc_input *in2, const hpfc_output *o1, const hpfc_output *o2,
                    levels6 *L)
{
    hpfc_kin k;
    double Jn[6][NJ], F[6], dF[6], sigma[3], dsig[3], phi, e[6], D[3][3], Rt[3][3];
    const double ts = p->torque_scale, dt = in2->dt;
    int i, j, a, rows = 3;
    (void)in1;
    memset(L, 0, sizeof *L);
    assert_int_equal(hpfc_kin_eval(c, in2->q, &k), HPFC_OK);
    for (j = 0; j < NJ; ++j)
        for (a = 0; a < 3; ++a) {
            Jn[a][j] = Jn[3 + a][j] = 0.0;
            for (i = 0; i < 3; ++i) {
                Jn[a][j] += k.tcp.R[i][a] * k.J[i][j];
                Jn[3 + a][j] += k.tcp.R[i][a] * k.J[3 + i][j];
            }
        }
    /* filter off: the wrench as given, to the last bits of F_prev + (F - F_prev) */
    for (i = 0; i < 6; ++i) {
        F[i] = o2->wrench_f[i];
        assert_true(fabs(F[i] - in2->wrench[i]) <= 1e-12 * (1.0 + fabs(in2->wrench[i])));
        dF[i] = (o2->wrench_f[i] - o1->wrench_f[i]) / dt;
    }
    sigma[0] = F[2] - p->Fz_ref;
    sigma[1] = ts * F[3];
    sigma[2] = ts * F[4];
    dsig[0] = dF[2];
    dsig[1] = ts * dF[3];
    dsig[2] = ts * dF[4];
    for (i = 0; i < 3; ++i) {
        double s = 0.0;
        phi = sigma[i] + p->K_eq[i] * dsig[i];
        L->mismatch = fmax(L->mismatch, rel(phi, o2->phi_eq[i]));
        if (p->eq_mode == HPFC_EQ_TANH) s = tanh(phi / p->K_ss[i]);
        else if (p->eq_mode == HPFC_EQ_SIGN) s = phi > 0.0 ? 1.0 : (phi < 0.0 ? -1.0 : 0.0);
        else fail_msg("rebuild: tanh and sign only");
        for (j = 0; j < NJ; ++j) L->A1[i][j] = p->K_eq[i] * Jn[2 + i][j];
        L->b1[i] = -(p->W_eq[i] / p->Ks_eq[i]) * p->u_plus * s;
        /* the tilt rows' feed-forward of the reference's angular acceleration about tool
         * x, y (docs/method.md sec. 2.6); the states are in contact */
        if (i > 0) {
            double dw = 0.0;
            assert_int_equal(o2->mode, HPFC_MODE_CONTACT);
            const double a_max = p->u_plus * p->W_eq[i] / (p->Ks_eq[i] * p->K_eq[i]);
            for (a = 0; a < 3; ++a) dw += k.tcp.R[a][i - 1] * in2->ref.accel[3 + a];
            dw = fmin(a_max, fmax(-a_max, p->ff_tilt * dw));
            L->b1[i] += p->K_eq[i] * dw;
        }
    }
    {
        const double fxy = hypot(F[0], F[1]);
        const double hx = F[0] / fxy, hy = F[1] / fxy;
        const double dfxy = fxy >= p->in_rate_floor ? hx * dF[0] + hy * dF[1] : 0.0;
        phi = fxy - p->Fxy_max + p->K_in * dfxy;
        L->mismatch = fmax(L->mismatch, rel(phi, o2->phi_in));
        if (phi >= 0.0) {
            const double s = p->in_mode == HPFC_IN_POS ? 1.0 : tanh(phi / p->K_sp);
            for (j = 0; j < NJ; ++j) L->A1[3][j] = p->K_in * (hx * Jn[0][j] + hy * Jn[1][j]);
            L->b1[3] = -(p->W_in / p->Ks_xy) * p->u_plus * s;
            rows = 4;
        }
        assert_int_equal(o2->in_active, phi >= 0.0);
    }
    /* joint-limit rows: the joints the step names (which ones get a row when there are
     * more than room is its choice, docs/joint-limits.md), each from its own phi */
    for (i = 0; i < NJ; ++i) {
        const hpfc_joint *jt = &c->joint[i];
        const double up = in2->q[i] - (jt->upper - p->jl_margin) + p->K_jl * in2->qd[i];
        const double lo = (jt->lower + p->jl_margin) - in2->q[i] - p->K_jl * in2->qd[i];
        const double ph = up >= lo ? up : lo, side = up >= lo ? 1.0 : -1.0;
        if (!(o2->jl_mask & (1u << i))) continue;
        assert_true(ph >= 0.0 && p->u_jl > 0.0);
        for (j = 0; j < NJ; ++j) L->A1[rows][j] = j == i ? side * p->K_jl : 0.0;
        L->b1[rows] = -p->u_jl * (p->in_mode == HPFC_IN_POS ? 1.0 : tanh(ph / p->K_sj));
        ++rows;
    }
    L->m1 = rows;
    /* level 2: e = [p_ref - p; log(R_ref R')], eq. 44 */
    for (i = 0; i < 3; ++i) e[i] = in2->ref.pose.p[i] - k.tcp.p[i];
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j) Rt[i][j] = k.tcp.R[j][i];
    mul3((const double(*)[3])in2->ref.pose.R, (const double(*)[3])Rt, D);
    rot_log((const double(*)[3])D, &e[3]);
    assert_true(norm(e, 3) < p->e_pos_max && norm(&e[3], 3) < p->e_rot_max); /* unsaturated */
    for (i = 0; i < 6; ++i) L->mismatch = fmax(L->mismatch, fabs(e[i] - o2->err[i]));
    rows = 0;
    for (i = 0; i < 6; ++i) {
        double de, sw;
        if (!(p->track_mask & (1u << i))) continue;
        for (j = 0; j < NJ; ++j) L->A2[rows][j] = k.J[i][j];
        de = in2->ref.twist[i] - dot(k.J[i], in2->qd, NJ);
        sw = de + (p->K_Tp / p->K_Tv) * e[i];
        L->b2[rows] = in2->ref.accel[i] + p->K_Tv * de + p->K_Tp * e[i] +
                      p->u_plus_T * (sw > 0.0 ? 1.0 : (sw < 0.0 ? -1.0 : 0.0));
        ++rows;
    }
    L->m2 = rows;
    for (i = 0; i < NJ; ++i) L->b3[i] = -p->K_3v * in2->qd[i] + p->K_3p * (p->q0[i] - in2->q[i]);
}

/* ||A x - b|| over m rows */
static double res_of(const double A[][NJ], const double *b, int m, const double *x)
{
    double s = 0.0;
    int i;
    for (i = 0; i < m; ++i) {
        const double r = dot(A[i], x, NJ) - b[i];
        s += r * r;
    }
    return sqrt(s);
}

static double dist3(const double *qdd, const double *b3)
{
    double d[NJ];
    int i;
    for (i = 0; i < NJ; ++i) d[i] = qdd[i] - b3[i];
    return norm(d, NJ);
}

static void two_steps(hpfc_ctrl *c, const hpfc_input *in1, const hpfc_input *in2,
                      hpfc_output *o1, hpfc_output *o2, hpfc_status want)
{
    assert_int_equal(hpfc_step(c, in1, o1), HPFC_OK);
    assert_int_equal(hpfc_step(c, in2, o2), want);
}

/* ------------------------------------------------------------------ 3. three components */

/* Generic in-contact states (Fz near its target, small tilt torques, the reference a few
 * mm away): with the default track_mask (x, y, rz) levels 1 and 2 have 3 + 3 = 6 rows
 * for 6 joints. Both are solved exactly, nothing is left for level 3, and the output
 * says so: rank3 = 0, res[2] = 0 (absent), res3 = ||qdd - b_3||, all of its request; the
 * command is bit for bit the one without a level 3 (K_3v = K_3p = 0). */
static void test_three_components_exact(void **st)
{
    int which;
    (void)st;
    for (which = 0; which < ARMS6_COUNT; ++which) {
        hpfc_chain c;
        hpfc_params p, p0;
        rng_state r;
        double home[HPFC_MAX_DOF], w1 = 0.0, w2 = 0.0, w3 = 0.0, wm = 0.0, min3 = 1e300;
        int t, i, n_ok = 0;
        make_arm(which, &c, 1);
        assert_int_equal(arms6_home(which, home), HPFC_OK);
        rng_seed(&r, 71 + (uint64_t)which);
        for (t = 0; t < 600; ++t) {
            hpfc_ctrl ctl, ctl0;
            hpfc_input in1, in2;
            hpfc_output o1, o2, q1, q2;
            levels6 L;
            paper_params(&p, which);
            p.eq_mode = t % 2 ? HPFC_EQ_SIGN : HPFC_EQ_TANH;
            p0 = p;
            p0.K_3v = p0.K_3p = 0.0;
            assert_int_equal(hpfc_init(&ctl, &c, &p, NULL), HPFC_OK);
            assert_int_equal(hpfc_init(&ctl0, &c, &p0, NULL), HPFC_OK);
            contact_inputs(&r, &c, home, 0.3, 0, &in1, &in2);
            two_steps(&ctl, &in1, &in2, &o1, &o2, HPFC_OK);
            two_steps(&ctl0, &in1, &in2, &q1, &q2, HPFC_OK);
            rebuild(&c, &p, &in1, &in2, &o1, &o2, &L);
            assert_int_equal(L.m1, 3);
            assert_int_equal(L.m2, 3);
            assert_int_equal(o2.rows1, 3);
            assert_int_equal(o2.rank1, 3);
            assert_int_equal(o2.rank2, 3);
            assert_int_equal(o2.rank3, 0);
            assert_true(o2.res[2] == 0.0);
            w1 = fmax(w1, res_of((const double(*)[NJ])L.A1, L.b1, 3, o2.qdd_c) / norm(L.b1, 3));
            w2 = fmax(w2, res_of((const double(*)[NJ])L.A2, L.b2, 3, o2.qdd_c) / norm(L.b2, 3));
            wm = fmax(wm, L.mismatch);
            /* level 3 got nothing: its whole request is reported missed */
            {
                const double full = dist3(o2.qdd_c, L.b3);
                w3 = fmax(w3, fabs(o2.res3 - full) / full);
                min3 = fmin(min3, full);
            }
            for (i = 0; i < HPFC_MAX_DOF; ++i) assert_true(o2.qdd_c[i] == q2.qdd_c[i]);
            /* without a level 3, b_3 = 0 and all it misses is qdd itself */
            assert_true(fabs(q2.res3 - norm(q2.qdd_c, NJ)) <= 1e-12 * norm(q2.qdd_c, NJ));
            ++n_ok;
        }
        print_message("%s, track x y rz, %d in-contact states: worst |A1 qdd - b1|/|b1| %.2e, "
                      "|A2 qdd - b2|/|b2| %.2e; rank3 0 and res3 = |qdd - b3| (>= %.3f rad/s^2) "
                      "to %.1e; phi, err as rebuilt to %.1e\n",
                      arms6_name(which), n_ok, w1, w2, min3, w3, wm);
        assert_true(w1 <= 1e-9);
        assert_true(w2 <= 1e-9);
        assert_true(w3 <= 1e-12);
        assert_true(min3 > 0.0);
        assert_true(wm <= 1e-9);
    }
}

/* The same states with the arm's own limits and joint-limit rows on (the defaults): the
 * step runs (HPFC_OK, or HPFC_E_LIMIT when level 1 alone exceeds a bound), level 3 still
 * gets nothing and says so, the command is finite and within qdd_max. */
static void test_three_components_defaults(void **st)
{
    int which;
    (void)st;
    for (which = 0; which < ARMS6_COUNT; ++which) {
        hpfc_chain c;
        hpfc_params p;
        rng_state r;
        double home[HPFC_MAX_DOF];
        int t, i, ok = 0, limit = 0, scaled = 0;
        make_arm(which, &c, 1);
        assert_int_equal(arms6_home(which, home), HPFC_OK);
        rng_seed(&r, 81 + (uint64_t)which);
        for (t = 0; t < 300; ++t) {
            hpfc_ctrl ctl;
            hpfc_input in1, in2;
            hpfc_output o1, o2;
            hpfc_status s2;
            hpfc_params_default(&p);
            assert_int_equal(hpfc_init(&ctl, &c, &p, NULL), HPFC_OK); /* Sawyer's q0: unused */
            contact_inputs(&r, &c, home, 0.25, 0, &in1, &in2);
            (void)hpfc_step(&ctl, &in1, &o1);
            s2 = hpfc_step(&ctl, &in2, &o2);
            assert_true(s2 == HPFC_OK || s2 == HPFC_E_LIMIT);
            if (s2 == HPFC_E_LIMIT) {
                ++limit;
                continue;
            }
            ++ok;
            if (o2.limit_flags & HPFC_LIM_SCALED_2) ++scaled;
            assert_int_equal(o2.rank3, 0);
            assert_true(o2.res3 > 0.0 && isfinite(o2.res3));
            for (i = 0; i < NJ; ++i) assert_true(fabs(o2.qdd_c[i]) <= p.qdd_max * (1.0 + 1e-12));
        }
        print_message("%s with the defaults: %d HPFC_OK (%d with level 2 scaled), %d HPFC_E_LIMIT\n",
                      arms6_name(which), ok, scaled, limit);
        assert_true(ok >= 270);
    }
}

/* ------------------------------------------------------------------ 4. two components */

/* track_mask x, y: 3 + 2 rows for 6 joints leave one direction, the null vector v of
 * [A_1; A_2] (computed here from its 5 x 5 minors). Level 3 acts there and only there:
 * the command differs from the one without a level 3 by v (v'(b_3 - qdd_2)), exactly its
 * request along v, so levels 1 and 2 stay exact and rank3 = 1. The home is then checked
 * against the soft limits, as for a 7-joint arm. */
static void test_two_components_level3(void **st)
{
    int which;
    (void)st;
    for (which = 0; which < ARMS6_COUNT; ++which) {
        hpfc_chain c;
        hpfc_params p, p0;
        rng_state r;
        double home[HPFC_MAX_DOF], w1 = 0.0, w2 = 0.0, wn = 0.0, wd = 0.0, wv = 0.0, w3 = 0.0;
        double act_min = 1e300;
        const char *bad = NULL;
        int t, i;
        make_arm(which, &c, 1);
        assert_int_equal(arms6_home(which, home), HPFC_OK);
        rng_seed(&r, 91 + (uint64_t)which);
        {
            hpfc_ctrl ctl;
            paper_params(&p, which);
            p.track_mask = HPFC_TRACK_X | HPFC_TRACK_Y;
            p.q0[0] = c.joint[0].upper; /* level 3 can run now: q0 must be inside */
            assert_int_equal(hpfc_init(&ctl, &c, &p, &bad), HPFC_E_PARAM);
            assert_string_equal(bad, "q0");
            p.track_mask = HPFC_TRACK_X | HPFC_TRACK_Y | HPFC_TRACK_RZ; /* 3 + 3 = 6: not used */
            assert_int_equal(hpfc_init(&ctl, &c, &p, &bad), HPFC_OK);
        }
        for (t = 0; t < 600; ++t) {
            hpfc_ctrl ctl, ctl0;
            hpfc_input in1, in2;
            hpfc_output o1, o2, q1, q2;
            levels6 L;
            double A[5][NJ], v[NJ], d[NJ], y[5], u[NJ], c3;
            paper_params(&p, which);
            p.eq_mode = t % 2 ? HPFC_EQ_SIGN : HPFC_EQ_TANH;
            p.track_mask = HPFC_TRACK_X | HPFC_TRACK_Y;
            p0 = p;
            p0.K_3v = p0.K_3p = 0.0;
            assert_int_equal(hpfc_init(&ctl, &c, &p, NULL), HPFC_OK);
            assert_int_equal(hpfc_init(&ctl0, &c, &p0, NULL), HPFC_OK);
            contact_inputs(&r, &c, home, 0.3, 0, &in1, &in2);
            two_steps(&ctl, &in1, &in2, &o1, &o2, HPFC_OK);
            two_steps(&ctl0, &in1, &in2, &q1, &q2, HPFC_OK);
            rebuild(&c, &p, &in1, &in2, &o1, &o2, &L);
            assert_int_equal(L.m2, 2);
            assert_int_equal(o2.rank1, 3);
            assert_int_equal(o2.rank2, 2);
            assert_int_equal(o2.rank3, 1);
            for (i = 0; i < 3; ++i) memcpy(A[i], L.A1[i], sizeof A[i]);
            for (i = 0; i < 2; ++i) memcpy(A[3 + i], L.A2[i], sizeof A[i]);
            null_5x6((const double(*)[NJ])A, v);
            for (i = 0; i < 5; ++i) y[i] = dot(A[i], v, NJ);
            wv = fmax(wv, norm(y, 5)); /* the oracle itself */
            w1 = fmax(w1, res_of((const double(*)[NJ])L.A1, L.b1, 3, o2.qdd_c) / norm(L.b1, 3));
            w2 = fmax(w2, res_of((const double(*)[NJ])L.A2, L.b2, 2, o2.qdd_c) / norm(L.b2, 2));
            /* what level 3 added lies in null([A_1; A_2]) ... */
            for (i = 0; i < NJ; ++i) d[i] = o2.qdd_c[i] - q2.qdd_c[i];
            for (i = 0; i < 5; ++i) y[i] = dot(A[i], d, NJ) / norm(A[i], NJ);
            wn = fmax(wn, norm(y, 5) / fmax(norm(d, NJ), 1e-300));
            /* ... and is all of its request along v: v (v'(b_3 - qdd_2)) */
            for (i = 0; i < NJ; ++i) u[i] = L.b3[i] - q2.qdd_c[i];
            c3 = dot(v, u, NJ);
            for (i = 0; i < NJ; ++i) u[i] = d[i] - c3 * v[i];
            wd = fmax(wd, norm(u, NJ) / (1.0 + fabs(c3)));
            act_min = fmin(act_min, norm(d, NJ) / (1e-300 + fabs(c3)));
            /* the residual: what is left of b_3 lies outside v */
            for (i = 0; i < NJ; ++i) u[i] = o2.qdd_c[i] - L.b3[i];
            w3 = fmax(w3, fabs(dot(v, u, NJ)) / norm(u, NJ));
            assert_true(fabs(o2.res3 - norm(u, NJ)) <= 1e-12 * norm(u, NJ));
            assert_true(o2.res[2] == o2.res3);
        }
        print_message("%s, track x y, 600 states: rank3 1; worst |A1 qdd - b1|/|b1| %.2e, "
                      "|A2 qdd - b2|/|b2| %.2e; level 3's share: leak into [A1; A2] %.2e, "
                      "off v (v'(b3 - qdd2)) %.2e, |d|/|v'(b3 - qdd2)| >= %.6f; v'(qdd - b3) "
                      "%.2e of |qdd - b3|; |[A1; A2] v| %.1e\n",
                      arms6_name(which), w1, w2, wn, wd, act_min, w3, wv);
        assert_true(wv <= 1e-12);
        assert_true(w1 <= 1e-9);
        assert_true(w2 <= 1e-9);
        assert_true(wn <= 1e-9);
        assert_true(wd <= 1e-9);
        assert_true(w3 <= 1e-9);
        assert_true(act_min > 1.0 - 1e-6);
    }
}

/* ------------------------------------------------------------------ 5. a fuller level 1 */

/* Level 2 as far as the rank left allows: with Z a basis of null(A_1) (computed here),
 * qdd - qdd_1 lies in its span, and the level-2 residual r = A_2 qdd - b_2 satisfies the
 * normal equations (A_2 Z')' r = 0: the least-squares solution over what level 1 left. */
static void check_level2_lsq(const levels6 *L, const double *qdd, double *worst_ne, int *dim)
{
    double Z[NJ][NJ], r[NJ], M[NJ][NJ], g;
    int i, l, f;
    f = null_basis((const double(*)[NJ])L->A1, L->m1, 1e-12, Z);
    *dim = f;
    for (i = 0; i < L->m2; ++i) r[i] = dot(L->A2[i], qdd, NJ) - L->b2[i];
    for (l = 0; l < f; ++l) {
        double mn = 0.0;
        g = 0.0;
        for (i = 0; i < L->m2; ++i) {
            M[i][l] = dot(L->A2[i], Z[l], NJ);
            g += M[i][l] * r[i];
            mn += M[i][l] * M[i][l];
        }
        *worst_ne = fmax(*worst_ne, fabs(g) / (sqrt(mn) * fmax(norm(r, L->m2), 1e-300) + 1e-300));
    }
}

/* The inequality active (4 level-1 rows) with three tracked components, and joint-limit
 * rows: level 1 exact; level 2 (3 rows, 2 free directions) a least-squares solution of
 * rank 2; nothing for level 3; every figure finite. Then a level 1 of 6 rows (the
 * inequality and the limit rows of two of the five joints in their zones, soft limits
 * 5 rad inside +-2 pi): square, exact, level 2 with nothing left (rank2 = 0, res[1] its
 * whole target), HPFC_LIM_ROWS_FULL. */
static void test_fuller_level1(void **st)
{
    int which;
    (void)st;
    for (which = 0; which < ARMS6_COUNT; ++which) {
        hpfc_chain c;
        hpfc_params p;
        rng_state r;
        double home[HPFC_MAX_DOF], w1 = 0.0, wne = 0.0, wjl1 = 0.0, wjl_ne = 0.0;
        int t, i, dim, n_in = 0, n_jl = 0;
        make_arm(which, &c, 1);
        assert_int_equal(arms6_home(which, home), HPFC_OK);
        rng_seed(&r, 101 + (uint64_t)which);
        for (t = 0; t < 400; ++t) {
            hpfc_ctrl ctl;
            hpfc_input in1, in2;
            hpfc_output o1, o2;
            levels6 L;
            paper_params(&p, which);
            p.eq_mode = t % 2 ? HPFC_EQ_SIGN : HPFC_EQ_TANH;
            p.in_mode = (t / 2) % 2 ? HPFC_IN_POS : HPFC_IN_TANHP;
            assert_int_equal(hpfc_init(&ctl, &c, &p, NULL), HPFC_OK);
            contact_inputs(&r, &c, home, 0.3, 1, &in1, &in2);
            two_steps(&ctl, &in1, &in2, &o1, &o2, HPFC_OK);
            rebuild(&c, &p, &in1, &in2, &o1, &o2, &L);
            if (!o2.in_active) continue; /* the rate term pulled phi_in below 0 */
            ++n_in;
            assert_int_equal(L.m1, 4);
            assert_int_equal(o2.rows1, 4);
            assert_int_equal(o2.rank1, 4);
            assert_int_equal(o2.rank2, 2);
            assert_int_equal(o2.rank3, 0);
            w1 = fmax(w1, res_of((const double(*)[NJ])L.A1, L.b1, 4, o2.qdd_c) / norm(L.b1, 4));
            check_level2_lsq(&L, o2.qdd_c, &wne, &dim);
            assert_int_equal(dim, 2);
            assert_true(fabs(o2.res[1] - res_of((const double(*)[NJ])L.A2, L.b2, 3, o2.qdd_c)) <=
                        1e-9 * (1.0 + o2.res[1]));
            assert_true(fabs(o2.res3 - dist3(o2.qdd_c, L.b3)) <= 1e-12 * o2.res3);
            for (i = 0; i < NJ; ++i) assert_true(isfinite(o2.qdd_c[i]));
        }
        /* one joint-limit row instead of the inequality: the last joint (UR wrist 3, KR
         * A6: a turn of the tool about its axis) past its soft upper limit, moving up */
        for (t = 0; t < 200; ++t) {
            hpfc_ctrl ctl;
            hpfc_input in1, in2;
            hpfc_output o1, o2;
            levels6 L;
            double qb[HPFC_MAX_DOF];
            paper_params(&p, which);
            p.u_jl = 1.0;
            assert_int_equal(hpfc_init(&ctl, &c, &p, NULL), HPFC_OK);
            memcpy(qb, home, sizeof qb);
            qb[5] = c.joint[5].upper - p.jl_margin + 0.04;
            contact_inputs(&r, &c, qb, 0.2, 0, &in1, &in2);
            in1.q[5] = qb[5] + rng_range(&r, -0.02, 0.02);
            in1.qd[5] = rng_range(&r, 0.05, 0.2);
            set_motion(&r, &c, &in1, &in2);
            two_steps(&ctl, &in1, &in2, &o1, &o2, HPFC_OK);
            rebuild(&c, &p, &in1, &in2, &o1, &o2, &L);
            ++n_jl;
            assert_int_equal(o2.jl_rows, 1);
            assert_true(o2.jl_mask == 1u << 5);
            assert_int_equal(o2.rows1, 4);
            assert_int_equal(o2.rank1, 4);
            assert_int_equal(o2.rank2, 2);
            assert_int_equal(o2.rank3, 0);
            wjl1 = fmax(wjl1, res_of((const double(*)[NJ])L.A1, L.b1, 4, o2.qdd_c) / norm(L.b1, 4));
            check_level2_lsq(&L, o2.qdd_c, &wjl_ne, &dim);
            assert_int_equal(dim, 2);
        }
        print_message("%s, track x y rz: inequality active in %d/400 states, limit row in %d: "
                      "worst |A1 qdd - b1|/|b1| %.2e / %.2e; level 2 rank 2, normal equations "
                      "over null(A1) to %.2e / %.2e\n",
                      arms6_name(which), n_in, n_jl, w1, wjl1, wne, wjl_ne);
        assert_true(n_in >= 300);
        assert_true(w1 <= 1e-9 && wjl1 <= 1e-9);
        assert_true(wne <= 1e-9 && wjl_ne <= 1e-9);
    }
    /* level 1 square: the inequality and two of the five joints in their zones */
    {
        hpfc_chain c;
        hpfc_params p;
        rng_state r;
        double home[HPFC_MAX_DOF], w1 = 0.0;
        int t, i, full = 0, lost = 0;
        make_arm(ARMS6_UR5E, &c, 1);
        assert_int_equal(arms6_home(ARMS6_UR5E, home), HPFC_OK);
        rng_seed(&r, 111);
        for (t = 0; t < 200; ++t) {
            hpfc_ctrl ctl;
            hpfc_input in1, in2;
            hpfc_output o1, o2;
            levels6 L;
            hpfc_status s2;
            double qb[HPFC_MAX_DOF];
            paper_params(&p, ARMS6_UR5E);
            p.u_jl = 1.0;
            p.jl_margin = 5.0; /* soft limits +-1.28 rad: joints 2-5 of the home are past */
            assert_int_equal(hpfc_init(&ctl, &c, &p, NULL), HPFC_OK);
            /* and wrist 3 furthest: it turns the tool about its own axis, so its column of
             * the force rows is zero and only its limit row can give level 1 a sixth rank */
            memcpy(qb, home, sizeof qb);
            qb[5] = c.joint[5].upper - p.jl_margin + 0.8;
            contact_inputs(&r, &c, qb, 0.1, 1, &in1, &in2);
            /* every joint moving into its nearer limit, so that no row is judged for
             * release (docs/method.md sec. 2.7): the square level is the one solved */
            for (i = 0; i < c.n; ++i) {
                const double up = in1.q[i] - (c.joint[i].upper - p.jl_margin);
                const double lo = (c.joint[i].lower + p.jl_margin) - in1.q[i];
                in1.qd[i] = (up >= lo ? 1.0 : -1.0) * rng_range(&r, 0.1, 0.2);
            }
            set_motion(&r, &c, &in1, &in2);
            (void)hpfc_step(&ctl, &in1, &o1);
            s2 = hpfc_step(&ctl, &in2, &o2);
            if (!o2.in_active) continue;
            assert_int_equal(o2.rows1, 6);
            assert_int_equal(o2.jl_rows, 2);
            assert_true(o2.jl_mask & (1u << 5));
            assert_true(o2.limit_flags & HPFC_LIM_ROWS_FULL);
            if (s2 == HPFC_E_RANK_LOSS) {
                /* six rows near-singular by the rule (s6/s1 below pinv_rtol, the values
                 * test_pinv checks against LAPACK): stopped, nothing commanded */
                double sv6[HPFC_MAT_MAX];
                assert_int_equal(hpfc_output_sv(&o2, 1, sv6), 6);
                assert_true(sv6[5] <= p.pinv_rtol * sv6[0]);
                assert_int_equal(o2.rank1, 5);
                for (i = 0; i < HPFC_MAX_DOF; ++i) assert_true(o2.qdd_c[i] == 0.0);
                ++lost;
                continue;
            }
            assert_int_equal(s2, HPFC_OK);
            ++full;
            rebuild(&c, &p, &in1, &in2, &o1, &o2, &L);
            assert_int_equal(L.m1, 6);
            assert_int_equal(o2.rank1, 6);
            assert_int_equal(o2.rank2, 0);
            assert_int_equal(o2.rank3, 0);
            w1 = fmax(w1, res_of((const double(*)[NJ])L.A1, L.b1, 6, o2.qdd_c) / norm(L.b1, 6));
            assert_true(fabs(o2.res[1] - res_of((const double(*)[NJ])L.A2, L.b2, 3, o2.qdd_c)) <=
                        1e-9 * (1.0 + o2.res[1]));
            assert_true(o2.res[1] > 0.0 && isfinite(o2.res3));
        }
        print_message("ur5e_class, level 1 of 6 rows: %d solved (worst |A1 qdd - b1|/|b1| %.2e, "
                      "rank2 0), %d rank losses (s6/s1 < pinv_rtol)\n", full, w1, lost);
        assert_true(full >= 100);
        assert_true(w1 <= 1e-9);
    }
}

/* ------------------------------------------------------------------ 6. singularities */

/* A constant in-contact input at q: Fz 1 N above its target, small tilt torques, a small
 * lateral force, the reference 5 mm and 2 degrees from the TCP, at rest. */
static void still_input(const hpfc_chain *c, const double *q, hpfc_input *in)
{
    const double w[3] = {0.02, -0.01, 0.03};
    double Rw[3][3];
    hpfc_pose tcp;
    memset(in, 0, sizeof *in);
    memcpy(in->q, q, sizeof in->q);
    in->wrench[0] = 2.0;
    in->wrench[1] = -1.0;
    in->wrench[2] = 16.0;
    in->wrench[3] = 0.01;
    in->wrench[4] = -0.008;
    assert_int_equal(hpfc_kin_fk(c, q, &tcp), HPFC_OK);
    hpfc_rot_exp(w, Rw);
    mul3((const double(*)[3])Rw, (const double(*)[3])tcp.R, in->ref.pose.R);
    in->ref.pose.p[0] = tcp.p[0] + 0.004;
    in->ref.pose.p[1] = tcp.p[1] - 0.003;
    in->ref.pose.p[2] = tcp.p[2] + 0.002;
    in->ref.flags = HPFC_REF_HAS_TWIST | HPFC_REF_HAS_ACCEL; /* zero: the reference rests */
    in->dt = 0.02;
}

/* This file's rank decisions at q (the rule of docs/method.md sec. 5 on singular values
 * computed here): level 1's kept count and s3/s1, and, when it is whole, level 2's. */
static void own_ranks(const hpfc_chain *c, const hpfc_params *p, const double *q, int *r1,
                      double *ratio1, int *r2, double *ratio2)
{
    hpfc_kin k;
    double A1[3][NJ], A2[3][NJ], Z[NJ][NJ], M[3][NJ], s[3], thr;
    const int rows[3] = {0, 1, 5};
    int i, j, l, a;
    assert_int_equal(hpfc_kin_eval(c, q, &k), HPFC_OK);
    memset(M, 0, sizeof M);
    for (i = 0; i < 3; ++i)
        for (j = 0; j < NJ; ++j) {
            /* rows z (linear), a, b (angular) of Jn = R' J, times K_eq */
            A1[i][j] = 0.0;
            for (a = 0; a < 3; ++a)
                A1[i][j] += i == 0 ? k.tcp.R[a][2] * k.J[a][j] : k.tcp.R[a][i - 1] * k.J[3 + a][j];
            A1[i][j] *= p->K_eq[i];
            A2[i][j] = k.J[rows[i]][j];
        }
    sv_3xn((const double(*)[NJ])A1, NJ, s);
    thr = fmax(p->pinv_rtol * s[0], p->pinv_atol);
    *r1 = (s[0] > thr) + (s[1] > thr) + (s[2] > thr);
    *ratio1 = s[2] / s[0];
    *r2 = -1;
    *ratio2 = 0.0;
    if (*r1 < 3) return;
    if (null_basis((const double(*)[NJ])A1, 3, 1e-12, Z) != 3) return;
    for (i = 0; i < 3; ++i)
        for (l = 0; l < 3; ++l) M[i][l] = dot(A2[i], Z[l], NJ);
    sv_3xn((const double(*)[NJ])M, 3, s);
    thr = fmax(p->pinv_rtol * s[0], p->pinv_atol);
    *r2 = (s[0] > thr) + (s[1] > thr) + (s[2] > thr);
    *ratio2 = s[2] / s[0];
}

typedef struct {
    int ok, lost, limit, skipped, trunc, full2;
    int first_lost, ok_after_lost;
    double far_norm, max_norm, max_abs_def, ratio_at_first_lost, ratio_last_ok;
    double s_first_lost, s_first_trunc, s_max_norm; /* where along the path (-1: never) */
} path_stats;

/* Along the path, q = q_path(s) for s = s_far, then s0 10^(-k/8) down to 1e-8, then 0:
 * q_base with joint `joint` set to s, or (joint < 0) s q_base. A controller with the
 * paper's levels alone and one with the defaults run the whole path, one period per
 * point. */
static void approach(const char *name, const hpfc_chain *c, const double *q_base, int joint,
                     double s_far, double s0, path_stats *ps)
{
    hpfc_ctrl cp, cd;
    hpfc_params pp, pd;
    int k, i, kmax;
    memset(ps, 0, sizeof *ps);
    ps->first_lost = -1;
    ps->s_first_lost = ps->s_first_trunc = -1.0;
    hpfc_params_default(&pp);
    pp.u_jl = 0.0;
    pp.vel_ratio = 0.0;
    hpfc_params_default(&pd);
    if (c->n == 7) { /* the Sawyer's own home; a 6-joint arm's is unused (3 + 3 rows) */
        assert_int_equal(hpfc_robot_home_by_name("sawyer", pp.q0), HPFC_OK);
        memcpy(pd.q0, pp.q0, sizeof pd.q0);
    }
    assert_int_equal(hpfc_init(&cp, c, &pp, NULL), HPFC_OK);
    assert_int_equal(hpfc_init(&cd, c, &pd, NULL), HPFC_OK);
    kmax = (int)lround(8.0 * log10(s0 / 1e-8));
    for (k = -1; k <= kmax + 1; ++k) {
        const double s = k < 0 ? s_far : (k <= kmax ? s0 * pow(10.0, -k / 8.0) : 0.0);
        double q[HPFC_MAX_DOF] = {0}, ratio1, ratio2, nq, mx = 0.0;
        hpfc_input in;
        hpfc_output op, od;
        hpfc_status sp, sd;
        int r1, r2, near_cut;
        for (i = 0; i < c->n; ++i) q[i] = joint < 0 ? s * q_base[i] : q_base[i];
        if (joint >= 0) q[joint] = s;
        still_input(c, q, &in);
        sp = hpfc_step(&cp, &in, &op);
        sd = hpfc_step(&cd, &in, &od);
        own_ranks(c, &pp, q, &r1, &ratio1, &r2, &ratio2);
        nq = norm(op.qdd_c, c->n);
        for (i = 0; i < c->n; ++i) {
            assert_true(isfinite(op.qdd_c[i]) && isfinite(od.qdd_c[i]));
            mx = fmax(mx, fabs(od.qdd_c[i]));
        }
        ps->max_abs_def = fmax(ps->max_abs_def, mx);
        assert_true(sd == HPFC_OK || sd == HPFC_E_LIMIT || sd == HPFC_E_RANK_LOSS);
        if (k < 0) {
            assert_int_equal(sp, HPFC_OK);
            ps->far_norm = nq;
            continue;
        }
        if (nq > ps->max_norm) {
            ps->max_norm = nq;
            ps->s_max_norm = s;
        }
        /* within 1e-6 of the cut-off the two computations may decide differently */
        near_cut = fabs(ratio1 / pp.pinv_rtol - 1.0) < 1e-6 ||
                   (r2 >= 0 && fabs(ratio2 / pp.pinv_rtol - 1.0) < 1e-6);
        if (near_cut) {
            ++ps->skipped;
            continue;
        }
        if (r1 < 3) {
            assert_int_equal(sp, HPFC_E_RANK_LOSS);
            assert_int_equal(op.rank1, r1);
            for (i = 0; i < HPFC_MAX_DOF; ++i) assert_true(op.qdd_c[i] == 0.0);
            assert_int_equal(op.rank3, 0);
            assert_true(op.res3 == 0.0); /* not reached */
            if (ps->first_lost < 0) {
                ps->first_lost = k;
                ps->ratio_at_first_lost = ratio1;
                ps->s_first_lost = s;
            }
            ++ps->lost;
        } else {
            assert_int_equal(sp, HPFC_OK);
            assert_int_equal(op.rank1, 3);
            assert_int_equal(op.rank2, r2);
            if (c->n == 6) {
                assert_int_equal(op.rank3, 0); /* 3 + 3 rows: level 3 never runs */
                assert_true(op.res3 > 0.0);
            }
            if (r2 < 3) {
                if (ps->trunc++ == 0) ps->s_first_trunc = s;
            } else {
                ++ps->full2;
            }
            if (ps->first_lost >= 0) ++ps->ok_after_lost;
            ps->ratio_last_ok = ratio1;
            ++ps->ok;
        }
        if (sd == HPFC_E_LIMIT) ++ps->limit;
        if (k % 8 == 0 || k == kmax + 1)
            print_message("  %s s=%-8.1e %-16s rank1 %d rank2 %d  s3/s1(A1) %.2e  "
                          "s3/s1(A2N1) %.2e  |qdd| %.3g (defaults: %s, max |qdd_i| %.3g)\n",
                          name, s, hpfc_status_str(sp), op.rank1, op.rank2, ratio1, ratio2, nq,
                          hpfc_status_str(sd), mx);
    }
    print_message("%s: %d OK (%d with level 2 truncated, from s = %.3g), %d rank losses (from "
                  "s = %.3g), %d skipped at the cut-off; |qdd| far %.3g, worst on the path "
                  "%.3g at s = %.3g (%.1fx); defaults: max |qdd_i| %.3g, %d limit stops\n",
                  name, ps->ok, ps->trunc, ps->s_first_trunc, ps->lost, ps->s_first_lost,
                  ps->skipped, ps->far_norm, ps->max_norm, ps->s_max_norm,
                  ps->max_norm / ps->far_norm, ps->max_abs_def, ps->limit);
    /* no spike: the rank rule inverts no singular value below pinv_rtol s_0 */
    assert_true(ps->max_norm <= ps->far_norm / pp.pinv_rtol);
    assert_true(ps->max_abs_def <= pd.qdd_max * (1.0 + 1e-12));
}

/* A UR5e-class arm approaching its wrist singularity (q5 = 0: joints 4 and 6 aligned)
 * loses level 1's rank as the Sawyer does near its stretched q = 0: HPFC_OK while
 * s3/s1(A_1) is above pinv_rtol, HPFC_E_RANK_LOSS and a zero command from there on to
 * q5 = 0, never a spike. The KR 6 R900 class at A5 = 0 keeps level 1 and truncates
 * level 2 instead, as the Sawyer does stretched with the wrist bent (docs/timing.md,
 * sing_l2): HPFC_OK throughout, rank2 3 then 2, level 3 given nothing. */
static void test_wrist_singularity(void **st)
{
    hpfc_chain c;
    double home[HPFC_MAX_DOF], qb[HPFC_MAX_DOF];
    const double tilt[6] = {0.2, 0.15, -0.2, 0.3, 0.0, 0.4};
    path_stats ur, kr, saw;
    int i;
    (void)st;

    make_arm(ARMS6_UR5E, &c, 1);
    assert_int_equal(arms6_home(ARMS6_UR5E, home), HPFC_OK);
    for (i = 0; i < HPFC_MAX_DOF; ++i) qb[i] = i < 6 ? home[i] + tilt[i] : 0.0;
    approach("ur5e_class q5", &c, qb, 4, 0.5, 0.1, &ur);
    assert_true(ur.ok >= 5 && ur.lost >= 40);
    assert_int_equal(ur.ok_after_lost, 0);
    assert_true(ur.ratio_at_first_lost < 0.01 && ur.ratio_last_ok > 0.01);

    make_arm(ARMS6_KR6, &c, 1);
    assert_int_equal(arms6_home(ARMS6_KR6, home), HPFC_OK);
    for (i = 0; i < HPFC_MAX_DOF; ++i) qb[i] = i < 6 ? home[i] + tilt[i] : 0.0;
    approach("kr6_class A5", &c, qb, 4, 0.5, 0.1, &kr);
    assert_int_equal(kr.lost, 0);
    assert_true(kr.full2 >= 2 && kr.trunc >= 40);

    /* the 7-joint reference: the Sawyer from the paper's home to stretched, q = s q0 */
    assert_int_equal(hpfc_robot_sawyer(&c), HPFC_OK);
    assert_int_equal(hpfc_robot_home_by_name("sawyer", qb), HPFC_OK);
    approach("sawyer s q0", &c, qb, -1, 1.0, 1.0, &saw);
    assert_true(saw.ok >= 1 && saw.lost >= 40);
    assert_int_equal(saw.ok_after_lost, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_chains_against_dh),
        cmocka_unit_test(test_urdf_files_match_tables),
        cmocka_unit_test(test_three_components_exact),
        cmocka_unit_test(test_three_components_defaults),
        cmocka_unit_test(test_two_components_level3),
        cmocka_unit_test(test_fuller_level1),
        cmocka_unit_test(test_wrist_singularity),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
