/* Unit tests of the hpfc_mat helpers: small cases with exact answers (integers, so
 * every product is exact in double), dimension and NULL errors, finiteness. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>

#include "hpfc/mat.h"

static void fill(hpfc_mat *M, int rows, int cols, const double *v)
{
    int i, j;
    assert_int_equal(hpfc_mat_zero(M, rows, cols), HPFC_OK);
    for (i = 0; i < rows; ++i)
        for (j = 0; j < cols; ++j) M->a[i][j] = v[i * cols + j];
}

static void test_zero_identity(void **state)
{
    hpfc_mat M;
    int i, j;
    (void)state;
    for (i = 0; i < HPFC_MAT_MAX; ++i)
        for (j = 0; j < HPFC_MAT_MAX; ++j) M.a[i][j] = 5.0;
    assert_int_equal(hpfc_mat_zero(&M, 2, 3), HPFC_OK);
    assert_int_equal(M.rows, 2);
    assert_int_equal(M.cols, 3);
    for (i = 0; i < HPFC_MAT_MAX; ++i) /* the whole storage, not only the used block */
        for (j = 0; j < HPFC_MAT_MAX; ++j) assert_true(M.a[i][j] == 0.0);
    assert_int_equal(hpfc_mat_zero(&M, 0, 0), HPFC_OK);
    assert_int_equal(hpfc_mat_zero(&M, HPFC_MAT_MAX, HPFC_MAT_MAX), HPFC_OK);

    assert_int_equal(hpfc_mat_identity(&M, 4), HPFC_OK);
    assert_int_equal(M.rows, 4);
    assert_int_equal(M.cols, 4);
    for (i = 0; i < HPFC_MAT_MAX; ++i)
        for (j = 0; j < HPFC_MAT_MAX; ++j)
            assert_true(M.a[i][j] == ((i == j && i < 4) ? 1.0 : 0.0));

    assert_int_equal(hpfc_mat_zero(&M, -1, 2), HPFC_E_DIM);
    assert_int_equal(hpfc_mat_zero(&M, 2, HPFC_MAT_MAX + 1), HPFC_E_DIM);
    assert_int_equal(hpfc_mat_identity(&M, HPFC_MAT_MAX + 1), HPFC_E_DIM);
    assert_int_equal(hpfc_mat_identity(&M, -1), HPFC_E_DIM);
    assert_int_equal(hpfc_mat_zero(NULL, 1, 1), HPFC_E_NULL);
    assert_int_equal(hpfc_mat_identity(NULL, 1), HPFC_E_NULL);
}

static void test_mul(void **state)
{
    static const double a[] = {1, 2, 3, 4, 5, 6};         /* 2 x 3 */
    static const double b[] = {7, 8, 9, 10, 11, 12};      /* 3 x 2 */
    static const double ab[] = {58, 64, 139, 154};        /* 2 x 2 */
    static const double ba[] = {39, 54, 69, 49, 68, 87, 59, 82, 105}; /* 3 x 3 */
    hpfc_mat A, B, C, I7, R;
    int i, j;
    (void)state;
    fill(&A, 2, 3, a);
    fill(&B, 3, 2, b);
    assert_int_equal(hpfc_mat_mul(&A, &B, &C), HPFC_OK);
    assert_int_equal(C.rows, 2);
    assert_int_equal(C.cols, 2);
    for (i = 0; i < 2; ++i)
        for (j = 0; j < 2; ++j) assert_true(C.a[i][j] == ab[i * 2 + j]);
    assert_int_equal(hpfc_mat_mul(&B, &A, &C), HPFC_OK);
    assert_int_equal(C.rows, 3);
    assert_int_equal(C.cols, 3);
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j) assert_true(C.a[i][j] == ba[i * 3 + j]);

    /* full size: I R = R for an integer R */
    assert_int_equal(hpfc_mat_identity(&I7, HPFC_MAT_MAX), HPFC_OK);
    assert_int_equal(hpfc_mat_zero(&R, HPFC_MAT_MAX, HPFC_MAT_MAX), HPFC_OK);
    for (i = 0; i < HPFC_MAT_MAX; ++i)
        for (j = 0; j < HPFC_MAT_MAX; ++j) R.a[i][j] = (double)(3 * i - 2 * j + 1);
    assert_int_equal(hpfc_mat_mul(&I7, &R, &C), HPFC_OK);
    for (i = 0; i < HPFC_MAT_MAX; ++i)
        for (j = 0; j < HPFC_MAT_MAX; ++j) assert_true(C.a[i][j] == R.a[i][j]);

    /* inner dimension 0: the product is the zero matrix of the outer dimensions */
    assert_int_equal(hpfc_mat_zero(&A, 2, 0), HPFC_OK);
    assert_int_equal(hpfc_mat_zero(&B, 0, 3), HPFC_OK);
    C.a[1][2] = 9.0;
    assert_int_equal(hpfc_mat_mul(&A, &B, &C), HPFC_OK);
    assert_int_equal(C.rows, 2);
    assert_int_equal(C.cols, 3);
    assert_true(C.a[1][2] == 0.0);

    fill(&A, 2, 3, a);
    assert_int_equal(hpfc_mat_mul(&A, &A, &C), HPFC_E_DIM); /* 2x3 * 2x3 */
    A.rows = HPFC_MAT_MAX + 1;
    assert_int_equal(hpfc_mat_mul(&A, &B, &C), HPFC_E_DIM);
    fill(&A, 2, 3, a);
    assert_int_equal(hpfc_mat_mul(NULL, &B, &C), HPFC_E_NULL);
    assert_int_equal(hpfc_mat_mul(&A, NULL, &C), HPFC_E_NULL);
    assert_int_equal(hpfc_mat_mul(&A, &B, NULL), HPFC_E_NULL);
    /* aliasing is refused rather than silently wrong */
    assert_int_equal(hpfc_mat_identity(&I7, 3), HPFC_OK);
    assert_int_equal(hpfc_mat_mul(&A, &I7, &A), HPFC_E_RANGE);
    assert_int_equal(hpfc_mat_mul(&I7, &I7, &I7), HPFC_E_RANGE);
}

static void test_transpose(void **state)
{
    static const double a[] = {1, 2, 3, 4, 5, 6, 7, 8}; /* 2 x 4 */
    hpfc_mat A, B;
    int i, j;
    (void)state;
    fill(&A, 2, 4, a);
    assert_int_equal(hpfc_mat_transpose(&A, &B), HPFC_OK);
    assert_int_equal(B.rows, 4);
    assert_int_equal(B.cols, 2);
    for (i = 0; i < 2; ++i)
        for (j = 0; j < 4; ++j) assert_true(B.a[j][i] == a[i * 4 + j]);
    assert_int_equal(hpfc_mat_transpose(&A, &A), HPFC_E_RANGE);
    assert_int_equal(hpfc_mat_transpose(NULL, &B), HPFC_E_NULL);
    assert_int_equal(hpfc_mat_transpose(&A, NULL), HPFC_E_NULL);
    A.cols = -2;
    assert_int_equal(hpfc_mat_transpose(&A, &B), HPFC_E_DIM);
}

static void test_mat_vec(void **state)
{
    static const double a[] = {1, 2, 3, 4, 5, 6}; /* 3 x 2 */
    double x[2] = {1.0, -2.0}, y[3] = {9.0, 9.0, 9.0};
    hpfc_mat A;
    (void)state;
    fill(&A, 3, 2, a);
    assert_int_equal(hpfc_mat_vec(&A, x, y), HPFC_OK);
    assert_true(y[0] == -3.0);
    assert_true(y[1] == -5.0);
    assert_true(y[2] == -7.0);
    assert_int_equal(hpfc_mat_vec(&A, x, x), HPFC_E_RANGE);
    assert_int_equal(hpfc_mat_vec(NULL, x, y), HPFC_E_NULL);
    assert_int_equal(hpfc_mat_vec(&A, NULL, y), HPFC_E_NULL);
    assert_int_equal(hpfc_mat_vec(&A, x, NULL), HPFC_E_NULL);
    A.rows = HPFC_MAT_MAX + 1;
    assert_int_equal(hpfc_mat_vec(&A, x, y), HPFC_E_DIM);
}

static void test_finite_max_abs(void **state)
{
    static const double a[] = {1, -7, 3, 4, 5, -6}; /* 2 x 3 */
    hpfc_mat A;
    (void)state;
    fill(&A, 2, 3, a);
    assert_int_equal(hpfc_mat_is_finite(&A), 1);
    assert_true(hpfc_mat_max_abs(&A) == 7.0);
    /* entries outside the used block are not looked at */
    A.a[5][5] = (double)NAN;
    A.a[2][0] = 1e300;
    assert_int_equal(hpfc_mat_is_finite(&A), 1);
    assert_true(hpfc_mat_max_abs(&A) == 7.0);

    A.a[1][2] = (double)INFINITY;
    assert_int_equal(hpfc_mat_is_finite(&A), 0);
    assert_true(isinf(hpfc_mat_max_abs(&A)));
    A.a[1][2] = -(double)INFINITY;
    assert_int_equal(hpfc_mat_is_finite(&A), 0);
    A.a[1][2] = (double)NAN;
    assert_int_equal(hpfc_mat_is_finite(&A), 0);
    assert_true(isnan(hpfc_mat_max_abs(&A)));
    A.a[1][2] = -6.0;
    A.a[0][0] = (double)NAN; /* first entry: must not be lost by later maxima */
    assert_true(isnan(hpfc_mat_max_abs(&A)));

    assert_int_equal(hpfc_mat_zero(&A, 0, 3), HPFC_OK);
    assert_int_equal(hpfc_mat_is_finite(&A), 1);
    assert_true(hpfc_mat_max_abs(&A) == 0.0);

    assert_int_equal(hpfc_mat_is_finite(NULL), 0);
    assert_true(isnan(hpfc_mat_max_abs(NULL)));
    A.rows = -1;
    assert_int_equal(hpfc_mat_is_finite(&A), 0);
    assert_true(isnan(hpfc_mat_max_abs(&A)));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_zero_identity),
        cmocka_unit_test(test_mul),
        cmocka_unit_test(test_transpose),
        cmocka_unit_test(test_mat_vec),
        cmocka_unit_test(test_finite_max_abs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
