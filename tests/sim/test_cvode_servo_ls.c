/* The closed-form Newton solver of the CVODE plant (sim/cvode_servo_ls.c) against the
 * oracle it replaces, SUNDIALS's dense LU (SUNLinSol_Dense) on the matrix
 * I - gamma [0 I; 0 -I/tau] written out in full: for 1 to 7 joints, gamma from 1e-7 to
 * 1e-1 s, tau from 1 ms to 1 s and random right-hand sides, both solutions must be
 * equal to the bit (bound: 0 ulp, the same operations in the same order), in place
 * (x = b) as well; bad arguments are refused. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "cvode_servo_ls.h"
#include "prng.h"

#define N_TRIALS 400

/* The dense matrix as the plant wrote it before the closed form (docs/sim-cvode.md). */
static void fill_newton(SUNMatrix A, int n, double gamma, double tau)
{
    int i;
    SUNMatZero(A);
    for (i = 0; i < n; ++i) {
        SM_ELEMENT_D(A, i, i) = 1.0;
        SM_ELEMENT_D(A, i, n + i) = -gamma;
        SM_ELEMENT_D(A, n + i, n + i) = 1.0 + gamma / tau;
    }
}

static void test_equals_dense_lu(void **st)
{
    SUNContext ctx;
    unsigned long long seed = 18;
    int n, trial, mismatches = 0, compared = 0;
    (void)st;
    assert_int_equal(SUNContext_Create(NULL, &ctx), 0);
    for (n = 1; n <= 7; ++n) {
        const sunindextype N = (sunindextype)(2 * n);
        N_Vector b = N_VNew_Serial(N, ctx), xd = N_VNew_Serial(N, ctx);
        N_Vector xs = N_VNew_Serial(N, ctx), xi = N_VNew_Serial(N, ctx);
        SUNMatrix A = SUNDenseMatrix(N, N, ctx);
        SUNLinearSolver dense = SUNLinSol_Dense(b, A, ctx);
        assert_non_null(b);
        assert_non_null(xd);
        assert_non_null(xs);
        assert_non_null(xi);
        assert_non_null(A);
        assert_non_null(dense);
        for (trial = 0; trial < N_TRIALS; ++trial) {
            /* log-uniform gamma and tau over the ranges CVODE and the scenarios use */
            const double gamma = pow(10.0, -7.0 + 6.0 * hpfc_prng_uniform(&seed));
            const double tau = pow(10.0, -3.0 + 3.0 * hpfc_prng_uniform(&seed));
            SUNLinearSolver S = sim_cvode_servo_ls(n, tau, ctx);
            double *B = N_VGetArrayPointer(b), *XD = N_VGetArrayPointer(xd);
            double *XS = N_VGetArrayPointer(xs), *XI = N_VGetArrayPointer(xi);
            int i;
            assert_non_null(S);
            assert_int_equal(SUNLinSolGetType(S), SUNLINEARSOLVER_DIRECT);
            assert_int_equal(SUNLinSolInitialize(S), SUNLS_SUCCESS);
            for (i = 0; i < 2 * n; ++i) B[i] = 1e-3 * hpfc_prng_normal(&seed);
            fill_newton(A, n, gamma, tau);
            assert_int_equal(SUNLinSolSetup(dense, A), SUNLS_SUCCESS);
            assert_int_equal(SUNLinSolSolve(dense, A, xd, b, 0.0), SUNLS_SUCCESS);
            sim_cvode_servo_ls_gamma(S, gamma);
            assert_int_equal(SUNLinSolSetup(S, A), SUNLS_SUCCESS);
            assert_int_equal(SUNLinSolSolve(S, A, xs, b, 0.0), SUNLS_SUCCESS);
            for (i = 0; i < 2 * n; ++i) XI[i] = B[i];
            assert_int_equal(SUNLinSolSolve(S, A, xi, xi, 0.0), SUNLS_SUCCESS);
            for (i = 0; i < 2 * n; ++i) {
                compared++;
                if (memcmp(&XS[i], &XD[i], sizeof XD[i]) || memcmp(&XI[i], &XD[i], sizeof XD[i]))
                    mismatches++;
            }
            assert_int_equal(SUNLinSolLastFlag(S), SUNLS_SUCCESS);
            SUNLinSolFree(S);
        }
        SUNLinSolFree(dense);
        SUNMatDestroy(A);
        N_VDestroy(b);
        N_VDestroy(xd);
        N_VDestroy(xs);
        N_VDestroy(xi);
    }
    printf("servo Newton solve vs dense LU: %d of %d values differ\n", mismatches, compared);
    assert_int_equal(mismatches, 0);
    SUNContext_Free(&ctx);
}

static void test_bad_arguments(void **st)
{
    SUNContext ctx;
    (void)st;
    assert_int_equal(SUNContext_Create(NULL, &ctx), 0);
    assert_null(sim_cvode_servo_ls(0, 0.01, ctx));
    assert_null(sim_cvode_servo_ls(3, 0.0, ctx));
    assert_null(sim_cvode_servo_ls(3, -0.01, ctx));
    assert_null(sim_cvode_servo_ls(3, NAN, ctx));
    assert_null(sim_cvode_servo_ls(3, INFINITY, ctx));
    assert_null(sim_cvode_servo_ls(3, 0.01, NULL));
    sim_cvode_servo_ls_gamma(NULL, 1.0); /* no solver: nothing happens */
    SUNContext_Free(&ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_equals_dense_lu),
        cmocka_unit_test(test_bad_arguments),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
