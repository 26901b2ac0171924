/* Unit tests of src/pose.c: URDF rpy against explicit Rz Ry Rx products, exp against the
 * matrix power series, exp/log round trips (random, and within 1e-9 of 0 and of pi),
 * inverse and composition with aliasing. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "hpfc/pose.h"
#include "rng.h"

#define PI 3.14159265358979323846

/* hpfc_rot_log takes const double[3][3]; ISO C before C23 needs this cast to pass a
 * non-const array to it (gcc -Wpedantic: "pointers to arrays with different qualifiers"). */
#define CR(m) ((const double(*)[3])(m))

/* Deterministic stream from tests/support/rng.h, seeded once in main(). */
static rng_state tp_rng;

static double tp_uniform(double lo, double hi)
{
    return rng_range(&tp_rng, lo, hi);
}

/* Unit vector, uniform on the sphere (rejection from the cube). */
static void tp_unit(double a[3])
{
    double n2;
    do {
        a[0] = tp_uniform(-1.0, 1.0);
        a[1] = tp_uniform(-1.0, 1.0);
        a[2] = tp_uniform(-1.0, 1.0);
        n2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
    } while (n2 > 1.0 || n2 < 1e-4);
    n2 = sqrt(n2);
    a[0] /= n2;
    a[1] /= n2;
    a[2] /= n2;
}

#define ASSERT_NEAR(a, b, tol)                                                         \
    do {                                                                               \
        const double a_ = (a), b_ = (b);                                               \
        if (!(fabs(a_ - b_) <= (tol))) {                                               \
            print_message("%s:%d: |%s - %s| = |%.17g - %.17g| = %.3g > %.3g\n",       \
                          __FILE__, __LINE__, #a, #b, a_, b_, fabs(a_ - b_), (tol));   \
            fail();                                                                    \
        }                                                                              \
    } while (0)

static void mat_mul3(double A[3][3], double B[3][3], double C[3][3])
{
    int i, j, k;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            C[i][j] = 0.0;
            for (k = 0; k < 3; ++k) {
                C[i][j] += A[i][k] * B[k][j];
            }
        }
    }
}

static double mat_diff3(double A[3][3], double B[3][3])
{
    double m = 0.0;
    int i, j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            const double d = fabs(A[i][j] - B[i][j]);
            m = d > m ? d : m;
        }
    }
    return m;
}

static double pose_diff(hpfc_pose *A, hpfc_pose *B)
{
    double m = mat_diff3(A->R, B->R);
    int i;
    for (i = 0; i < 3; ++i) {
        const double d = fabs(A->p[i] - B->p[i]);
        m = d > m ? d : m;
    }
    return m;
}

static void rot_x(double t, double R[3][3])
{
    const double c = cos(t), s = sin(t);
    double M[3][3] = {{1.0, 0.0, 0.0}, {0.0, c, -s}, {0.0, s, c}};
    memcpy(R, M, sizeof M);
}

static void rot_y(double t, double R[3][3])
{
    const double c = cos(t), s = sin(t);
    double M[3][3] = {{c, 0.0, s}, {0.0, 1.0, 0.0}, {-s, 0.0, c}};
    memcpy(R, M, sizeof M);
}

static void rot_z(double t, double R[3][3])
{
    const double c = cos(t), s = sin(t);
    double M[3][3] = {{c, -s, 0.0}, {s, c, 0.0}, {0.0, 0.0, 1.0}};
    memcpy(R, M, sizeof M);
}

/* Independent oracle for exp: the power series sum_k [w]x^k / k!, 40 terms (for |w| <= pi
 * the last term is below 1e-28 and the largest about 5, so round-off stays ~1e-15). */
static void exp_series(const double w[3], double R[3][3])
{
    double K[3][3] = {{0.0, -w[2], w[1]}, {w[2], 0.0, -w[0]}, {-w[1], w[0], 0.0}};
    double term[3][3] = {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}};
    double next[3][3];
    int i, j, k;
    memcpy(R, term, sizeof term);
    for (k = 1; k <= 40; ++k) {
        mat_mul3(term, K, next);
        for (i = 0; i < 3; ++i) {
            for (j = 0; j < 3; ++j) {
                term[i][j] = next[i][j] / (double)k;
                R[i][j] += term[i][j];
            }
        }
    }
}

static double norm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

static void random_pose(hpfc_pose *T)
{
    double xyz[3], rpy[3];
    int i;
    for (i = 0; i < 3; ++i) {
        xyz[i] = tp_uniform(-2.0, 2.0);
        rpy[i] = tp_uniform(-PI, PI);
    }
    assert_int_equal(hpfc_pose_from_xyz_rpy(xyz, rpy, T), HPFC_OK);
}

static void test_identity(void **state)
{
    hpfc_pose T;
    double I[3][3] = {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}};
    (void)state;
    memset(&T, 0x55, sizeof T);
    hpfc_pose_identity(&T);
    assert_true(mat_diff3(T.R, I) == 0.0);
    assert_true(T.p[0] == 0.0 && T.p[1] == 0.0 && T.p[2] == 0.0);
}

static void test_rpy_matches_explicit_product(void **state)
{
    int n;
    double worst = 0.0;
    (void)state;
    for (n = 0; n < 500; ++n) {
        double rpy[3], xyz[3], Rx[3][3], Ry[3][3], Rz[3][3], T1[3][3], Rref[3][3], R[3][3];
        hpfc_pose T;
        double d;
        int i;
        for (i = 0; i < 3; ++i) {
            rpy[i] = tp_uniform(-2.0 * PI, 2.0 * PI);
            xyz[i] = tp_uniform(-1.0, 1.0);
        }
        rot_x(rpy[0], Rx);
        rot_y(rpy[1], Ry);
        rot_z(rpy[2], Rz);
        mat_mul3(Ry, Rx, T1);
        mat_mul3(Rz, T1, Rref);
        hpfc_rot_rpy(rpy, R);
        d = mat_diff3(R, Rref);
        worst = d > worst ? d : worst;
        assert_true(d <= 1e-15);
        assert_int_equal(hpfc_pose_from_xyz_rpy(xyz, rpy, &T), HPFC_OK);
        assert_true(mat_diff3(T.R, Rref) <= 1e-15);
        for (i = 0; i < 3; ++i) {
            assert_true(T.p[i] == xyz[i]);
        }
    }
    /* Single-axis cases pin the sign convention: roll about x, pitch about y, yaw about z. */
    {
        const double r[3] = {PI / 2.0, 0.0, 0.0}, p[3] = {0.0, PI / 2.0, 0.0},
                     y[3] = {0.0, 0.0, PI / 2.0};
        double R[3][3];
        hpfc_rot_rpy(r, R); /* y axis -> z */
        ASSERT_NEAR(R[2][1], 1.0, 1e-15);
        hpfc_rot_rpy(p, R); /* z axis -> x */
        ASSERT_NEAR(R[0][2], 1.0, 1e-15);
        hpfc_rot_rpy(y, R); /* x axis -> y */
        ASSERT_NEAR(R[1][0], 1.0, 1e-15);
    }
    print_message("rpy vs Rz Ry Rx: worst %.3g over 500\n", worst);
}

static void test_from_xyz_rpy_errors(void **state)
{
    const double ok[3] = {0.1, 0.2, 0.3};
    double bad[3] = {0.0, 0.0, 0.0};
    hpfc_pose T;
    (void)state;
    bad[1] = NAN;
    assert_int_equal(hpfc_pose_from_xyz_rpy(bad, ok, &T), HPFC_E_NONFINITE);
    assert_int_equal(hpfc_pose_from_xyz_rpy(ok, bad, &T), HPFC_E_NONFINITE);
    bad[1] = INFINITY;
    assert_int_equal(hpfc_pose_from_xyz_rpy(ok, bad, &T), HPFC_E_NONFINITE);
    assert_int_equal(hpfc_pose_from_xyz_rpy(NULL, ok, &T), HPFC_E_NULL);
    assert_int_equal(hpfc_pose_from_xyz_rpy(ok, NULL, &T), HPFC_E_NULL);
    assert_int_equal(hpfc_pose_from_xyz_rpy(ok, ok, NULL), HPFC_E_NULL);
}

static void test_exp_matches_series(void **state)
{
    int n;
    double worst = 0.0;
    (void)state;
    for (n = 0; n < 500; ++n) {
        double a[3], w[3], R[3][3], Rs[3][3], RtR[3][3], Rt[3][3];
        double I[3][3] = {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}};
        /* Angles spread over [0, 2 pi], a tenth of them tiny. The series is evaluated at
         * the equivalent angle in [-pi, pi] (its round-off grows like e^|w|). */
        const double t = (n % 10 == 0) ? tp_uniform(0.0, 1e-4) : tp_uniform(0.0, 2.0 * PI);
        const double ts = t > PI ? t - 2.0 * PI : t;
        double ws[3];
        double d;
        int i, j;
        tp_unit(a);
        for (i = 0; i < 3; ++i) {
            w[i] = t * a[i];
            ws[i] = ts * a[i];
        }
        hpfc_rot_exp(w, R);
        exp_series(ws, Rs);
        d = mat_diff3(R, Rs);
        worst = d > worst ? d : worst;
        assert_true(d <= 1e-14);
        for (i = 0; i < 3; ++i) {
            for (j = 0; j < 3; ++j) {
                Rt[i][j] = R[j][i];
            }
        }
        mat_mul3(Rt, R, RtR);
        assert_true(mat_diff3(RtR, I) <= 1e-15);
    }
    {
        const double z[3] = {0.0, 0.0, 0.0};
        double I[3][3] = {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}};
        double R[3][3];
        hpfc_rot_exp(z, R);
        assert_true(mat_diff3(R, I) == 0.0);
    }
    print_message("exp vs power series: worst %.3g over 500\n", worst);
}

/* log(exp(w)) = w for |w| < pi, including |w| within 1e-9 of 0 and of pi. */
static void check_round_trip(double t, double *worst_abs)
{
    double a[3], w[3], v[3], R[3][3];
    int i;
    tp_unit(a);
    for (i = 0; i < 3; ++i) {
        w[i] = t * a[i];
    }
    hpfc_rot_exp(w, R);
    hpfc_rot_log(CR(R), v);
    assert_true(norm3(v) <= PI);
    for (i = 0; i < 3; ++i) {
        const double d = fabs(v[i] - w[i]);
        /* Relative bound near 0 (the map is then ~identity), absolute otherwise. */
        const double tol = t < 1e-3 ? 1e-15 * t + 1e-300 : 1e-12;
        if (t >= 1e-3) {
            *worst_abs = d > *worst_abs ? d : *worst_abs;
        }
        if (!(d <= tol)) {
            print_message("round trip t=%.17g comp %d: w %.17g log %.17g\n", t, i, w[i],
                          v[i]);
        }
        assert_true(d <= tol);
    }
}

static void test_exp_log_round_trip(void **state)
{
    int n;
    double worst = 0.0;
    (void)state;
    for (n = 0; n < 2000; ++n) {
        check_round_trip(tp_uniform(0.0, PI - 1e-6), &worst);
    }
    for (n = 0; n < 500; ++n) {
        check_round_trip(tp_uniform(0.0, 1e-9), &worst);             /* near 0 */
        check_round_trip(PI - tp_uniform(1e-12, 1e-9), &worst);      /* near pi */
        check_round_trip(PI - tp_uniform(1e-9, 1e-6), &worst);
        check_round_trip(PI / 2.0 + tp_uniform(-1e-9, 1e-9), &worst); /* branch switch */
    }
    check_round_trip(1e-300, &worst);
    print_message("log(exp(w)) vs w: worst %.3g (|w| >= 1e-3)\n", worst);
}

static void test_log_at_zero_and_pi(void **state)
{
    double I[3][3] = {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}};
    double w[3], R[3][3], a[3];
    int n, i;
    (void)state;
    hpfc_rot_log(CR(I), w);
    assert_true(w[0] == 0.0 && w[1] == 0.0 && w[2] == 0.0);
    /* Exactly pi (either sign of the axis is right) and beyond pi: |log| <= pi and
     * exp(log R) = R. */
    for (n = 0; n < 500; ++n) {
        double v[3], R2[3][3];
        const double t = (n % 2 == 0) ? PI : tp_uniform(PI, 2.0 * PI);
        tp_unit(a);
        for (i = 0; i < 3; ++i) {
            w[i] = t * a[i];
        }
        hpfc_rot_exp(w, R);
        hpfc_rot_log(CR(R), v);
        assert_true(norm3(v) <= PI);
        hpfc_rot_exp(v, R2);
        assert_true(mat_diff3(R, R2) <= 1e-14);
        if (n % 2 == 0) {
            /* v = +-w */
            const double dot = v[0] * a[0] + v[1] * a[1] + v[2] * a[2];
            ASSERT_NEAR(fabs(dot), PI, 1e-12);
        }
    }
    /* Exact half turns about the coordinate axes: diag(1,-1,-1) etc. */
    {
        double Rx[3][3] = {{1.0, 0.0, 0.0}, {0.0, -1.0, 0.0}, {0.0, 0.0, -1.0}};
        double Ry[3][3] = {{-1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, -1.0}};
        double Rz[3][3] = {{-1.0, 0.0, 0.0}, {0.0, -1.0, 0.0}, {0.0, 0.0, 1.0}};
        hpfc_rot_log(CR(Rx), w);
        ASSERT_NEAR(fabs(w[0]), PI, 1e-14); /* clamp: pi (1 - 8 eps) */
        ASSERT_NEAR(w[1], 0.0, 1e-15);
        ASSERT_NEAR(w[2], 0.0, 1e-15);
        hpfc_rot_log(CR(Ry), w);
        ASSERT_NEAR(fabs(w[1]), PI, 1e-14); /* clamp: pi (1 - 8 eps) */
        ASSERT_NEAR(w[0], 0.0, 1e-15);
        hpfc_rot_log(CR(Rz), w);
        ASSERT_NEAR(fabs(w[2]), PI, 1e-14); /* clamp: pi (1 - 8 eps) */
        ASSERT_NEAR(w[1], 0.0, 1e-15);
    }
}

static void test_log_of_rpy(void **state)
{
    int n;
    (void)state;
    for (n = 0; n < 500; ++n) {
        double rpy[3], R[3][3], R2[3][3], w[3];
        int i;
        for (i = 0; i < 3; ++i) {
            rpy[i] = tp_uniform(-PI, PI);
        }
        hpfc_rot_rpy(rpy, R);
        hpfc_rot_log(CR(R), w);
        assert_true(norm3(w) <= PI);
        hpfc_rot_exp(w, R2);
        assert_true(mat_diff3(R, R2) <= 1e-14);
    }
}

static void test_inverse(void **state)
{
    int n;
    double worst = 0.0;
    (void)state;
    for (n = 0; n < 500; ++n) {
        hpfc_pose T, Ti, P, Q, I, A;
        double d;
        hpfc_pose_identity(&I);
        random_pose(&T);
        hpfc_pose_inv(&T, &Ti);
        hpfc_pose_mul(&Ti, &T, &P);
        hpfc_pose_mul(&T, &Ti, &Q);
        d = pose_diff(&P, &I);
        worst = d > worst ? d : worst;
        assert_true(d <= 1e-14);
        assert_true(pose_diff(&Q, &I) <= 1e-14);
        /* in place */
        A = T;
        hpfc_pose_inv(&A, &A);
        assert_true(memcmp(&A, &Ti, sizeof A) == 0);
    }
    print_message("inv(T) T vs I: worst %.3g over 500\n", worst);
}

static void test_mul_aliasing_and_values(void **state)
{
    int n;
    (void)state;
    for (n = 0; n < 200; ++n) {
        hpfc_pose A, B, C, X;
        double p[3];
        int i, j;
        random_pose(&A);
        random_pose(&B);
        hpfc_pose_mul(&A, &B, &C);
        /* Values: C p = A (B p) for a random point, and C.R = A.R B.R. */
        {
            double Rab[3][3], bp[3], cp[3], ap[3];
            mat_mul3(A.R, B.R, Rab);
            assert_true(mat_diff3(C.R, Rab) <= 1e-15);
            for (i = 0; i < 3; ++i) {
                p[i] = tp_uniform(-1.0, 1.0);
            }
            for (i = 0; i < 3; ++i) {
                bp[i] = B.p[i];
                cp[i] = C.p[i];
                for (j = 0; j < 3; ++j) {
                    bp[i] += B.R[i][j] * p[j];
                    cp[i] += C.R[i][j] * p[j];
                }
            }
            for (i = 0; i < 3; ++i) {
                ap[i] = A.p[i];
                for (j = 0; j < 3; ++j) {
                    ap[i] += A.R[i][j] * bp[j];
                }
                ASSERT_NEAR(ap[i], cp[i], 1e-14);
            }
        }
        /* C aliases A, then B, then both. */
        X = A;
        hpfc_pose_mul(&X, &B, &X);
        assert_true(memcmp(&X, &C, sizeof X) == 0);
        X = B;
        hpfc_pose_mul(&A, &X, &X);
        assert_true(memcmp(&X, &C, sizeof X) == 0);
        {
            hpfc_pose AA;
            hpfc_pose_mul(&A, &A, &AA);
            X = A;
            hpfc_pose_mul(&X, &X, &X);
            assert_true(memcmp(&X, &AA, sizeof X) == 0);
        }
    }
}

static void test_is_finite(void **state)
{
    hpfc_pose T;
    (void)state;
    hpfc_pose_identity(&T);
    assert_int_equal(hpfc_pose_is_finite(&T), 1);
    T.R[2][1] = NAN;
    assert_int_equal(hpfc_pose_is_finite(&T), 0);
    hpfc_pose_identity(&T);
    T.p[2] = -INFINITY;
    assert_int_equal(hpfc_pose_is_finite(&T), 0);
    assert_int_equal(hpfc_pose_is_finite(NULL), 0);
}

/* Proper rotations pass; reflections, scalings, shears and non-finite entries do not. */
static void test_rot_is_proper(void **st)
{
    rng_state r;
    double R[3][3], w[3];
    int k, i, j;
    (void)st;
    rng_seed(&r, 11);
    for (k = 0; k < 1000; ++k) {
        for (i = 0; i < 3; ++i) w[i] = rng_range(&r, -3.0, 3.0);
        hpfc_rot_exp(w, R);
        assert_true(hpfc_rot_is_proper((const double(*)[3])R, 1e-12));
        /* a mirror in one column: still orthonormal */
        j = k % 3;
        for (i = 0; i < 3; ++i) R[i][j] = -R[i][j];
        assert_false(hpfc_rot_is_proper((const double(*)[3])R, 1e-6));
        for (i = 0; i < 3; ++i) R[i][j] = -R[i][j];
        R[k % 3][(k / 3) % 3] += 1e-3;
        assert_false(hpfc_rot_is_proper((const double(*)[3])R, 1e-6));
        assert_true(hpfc_rot_is_proper((const double(*)[3])R, 1e-2));
    }
    memset(R, 0, sizeof R);
    R[0][0] = R[1][1] = 1.0;
    R[2][2] = -1.0;
    assert_false(hpfc_rot_is_proper((const double(*)[3])R, 0.5)); /* det -1 */
    R[2][2] = NAN;
    assert_false(hpfc_rot_is_proper((const double(*)[3])R, 1e6));
    R[2][2] = INFINITY;
    assert_false(hpfc_rot_is_proper((const double(*)[3])R, 1e6));
    assert_false(hpfc_rot_is_proper(NULL, 1.0));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_identity),
        cmocka_unit_test(test_rpy_matches_explicit_product),
        cmocka_unit_test(test_from_xyz_rpy_errors),
        cmocka_unit_test(test_exp_matches_series),
        cmocka_unit_test(test_exp_log_round_trip),
        cmocka_unit_test(test_log_at_zero_and_pi),
        cmocka_unit_test(test_log_of_rpy),
        cmocka_unit_test(test_inverse),
        cmocka_unit_test(test_mul_aliasing_and_values),
        cmocka_unit_test(test_is_finite),
        cmocka_unit_test(test_rot_is_proper),
    };
    rng_seed(&tp_rng, 0x706F7365u);
    return cmocka_run_group_tests(tests, NULL, NULL);
}
