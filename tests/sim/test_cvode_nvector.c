/* The CVODE plant's vector operations (sim/cvode_nvector.c) against the oracle they
 * replace, SUNDIALS's own serial functions (N_VLinearSum_Serial and the rest, called
 * directly): for lengths 1 to 17, coefficients covering every special case of the
 * library (1, -1, 0, a = b, a = -b, others) and every aliasing of the arguments, each
 * result must be equal to the bit (bound: 0 differing values); clones keep the
 * operations; a vector that is not serial is refused. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <sundials/sundials_context.h>

#include "cvode_nvector.h"
#include "prng.h"

static const int LENGTHS[] = {1, 2, 3, 7, 14, 17};
static const double COEF[] = {1.0, -1.0, 0.0, 0.5, -0.5, 2.5, -3.25e-4, 1e3};
#define NCOEF ((int)(sizeof COEF / sizeof COEF[0]))

typedef struct {
    SUNContext ctx;
    unsigned long long seed;
    long compared, differ;
} fixture;

static void fill(N_Vector v, unsigned long long *seed)
{
    double *d = NV_DATA_S(v);
    sunindextype i;
    for (i = 0; i < NV_LENGTH_S(v); ++i) d[i] = hpfc_prng_normal(seed) * pow(10.0, 4.0 * hpfc_prng_uniform(seed) - 2.0);
}

static void copy(N_Vector from, N_Vector to)
{
    memcpy(NV_DATA_S(to), NV_DATA_S(from), (size_t)NV_LENGTH_S(from) * sizeof(double));
}

static void same_vec(fixture *f, N_Vector a, N_Vector b)
{
    sunindextype i;
    for (i = 0; i < NV_LENGTH_S(a); ++i) {
        f->compared++;
        if (memcmp(&NV_DATA_S(a)[i], &NV_DATA_S(b)[i], sizeof(double))) f->differ++;
    }
}

static void same_num(fixture *f, double a, double b)
{
    f->compared++;
    if (memcmp(&a, &b, sizeof a)) f->differ++;
}

/* x, y, z: the library's vectors; X, Y, Z: the same values in vectors with the new ops */
typedef struct {
    N_Vector x, y, z, X, Y, Z;
} six;

static void sync(six *v)
{
    copy(v->x, v->X);
    copy(v->y, v->Y);
    copy(v->z, v->Z);
}

static void check_linear_sum(fixture *f, six *v, double a, double b)
{
    int alias;
    /* 0: z apart, 1: z = x, 2: z = y, 3: x = y apart from z, 4: x = y = z */
    for (alias = 0; alias < 5; ++alias) {
        N_Vector x = v->x, y = alias >= 3 ? v->x : v->y;
        N_Vector z = alias == 1 || alias == 4 ? v->x : alias == 2 ? v->y : v->z;
        N_Vector X = v->X, Y = alias >= 3 ? v->X : v->Y;
        N_Vector Z = alias == 1 || alias == 4 ? v->X : alias == 2 ? v->Y : v->Z;
        fill(v->x, &f->seed);
        fill(v->y, &f->seed);
        fill(v->z, &f->seed);
        sync(v);
        N_VLinearSum_Serial(a, x, b, y, z);
        N_VLinearSum(a, X, b, Y, Z);
        same_vec(f, v->x, v->X);
        same_vec(f, v->y, v->Y);
        same_vec(f, v->z, v->Z);
    }
}

static void check_unary(fixture *f, six *v, double c)
{
    int inplace;
    for (inplace = 0; inplace < 2; ++inplace) {
        N_Vector z = inplace ? v->x : v->z, Z = inplace ? v->X : v->Z;
        fill(v->x, &f->seed);
        fill(v->z, &f->seed);
        sync(v);
        N_VScale_Serial(c, v->x, z);
        N_VScale(c, v->X, Z);
        same_vec(f, z, Z);
        sync(v);
        N_VAbs_Serial(v->x, z);
        N_VAbs(v->X, Z);
        same_vec(f, z, Z);
        sync(v);
        N_VInv_Serial(v->x, z);
        N_VInv(v->X, Z);
        same_vec(f, z, Z);
        sync(v);
        N_VAddConst_Serial(v->x, c, z);
        N_VAddConst(v->X, c, Z);
        same_vec(f, z, Z);
        sync(v);
        N_VConst_Serial(c, z);
        N_VConst(c, Z);
        same_vec(f, z, Z);
        fill(v->y, &f->seed);
        sync(v);
        N_VProd_Serial(v->x, v->y, z);
        N_VProd(v->X, v->Y, Z);
        same_vec(f, z, Z);
        sync(v);
        N_VDiv_Serial(v->x, v->y, z);
        N_VDiv(v->X, v->Y, Z);
        same_vec(f, z, Z);
    }
}

static void check_reductions(fixture *f, six *v)
{
    fill(v->x, &f->seed);
    fill(v->y, &f->seed);
    sync(v);
    same_num(f, N_VDotProd_Serial(v->x, v->y), N_VDotProd(v->X, v->Y));
    same_num(f, N_VMaxNorm_Serial(v->x), N_VMaxNorm(v->X));
    same_num(f, N_VWrmsNorm_Serial(v->x, v->y), N_VWrmsNorm(v->X, v->Y));
    same_num(f, N_VWSqrSumLocal_Serial(v->x, v->y), N_VWSqrSumLocal(v->X, v->Y));
    same_num(f, N_VWL2Norm_Serial(v->x, v->y), N_VWL2Norm(v->X, v->Y));
    same_num(f, N_VMin_Serial(v->x), N_VMin(v->X));
    same_num(f, N_VL1Norm_Serial(v->x), N_VL1Norm(v->X));
}

static void test_equals_library(void **st)
{
    fixture f;
    int li, i, j;
    (void)st;
    memset(&f, 0, sizeof f);
    f.seed = 2026;
    assert_int_equal(SUNContext_Create(NULL, &f.ctx), 0);
    for (li = 0; li < (int)(sizeof LENGTHS / sizeof LENGTHS[0]); ++li) {
        const sunindextype n = LENGTHS[li];
        six v;
        N_Vector proto = N_VNew_Serial(n, f.ctx);
        assert_non_null(proto);
        assert_int_equal(sim_cvode_nvector_ops(proto), 0);
        v.x = N_VNew_Serial(n, f.ctx);
        v.y = N_VNew_Serial(n, f.ctx);
        v.z = N_VNew_Serial(n, f.ctx);
        /* CVODE's vectors are clones: they must carry the new operations */
        v.X = N_VClone(proto);
        v.Y = N_VClone(proto);
        v.Z = N_VClone(proto);
        assert_true(v.X->ops->nvlinearsum == proto->ops->nvlinearsum);
        assert_true(v.X->ops->nvlinearsum != v.x->ops->nvlinearsum);
        for (i = 0; i < NCOEF; ++i) {
            for (j = 0; j < NCOEF; ++j) check_linear_sum(&f, &v, COEF[i], COEF[j]);
            check_linear_sum(&f, &v, COEF[i], -COEF[i]);   /* a = -b */
            check_unary(&f, &v, COEF[i]);
        }
        for (i = 0; i < 50; ++i) {
            const double a = hpfc_prng_normal(&f.seed), b = hpfc_prng_normal(&f.seed);
            check_linear_sum(&f, &v, a, b);
            check_reductions(&f, &v);
        }
        N_VDestroy(proto);
        N_VDestroy(v.x);
        N_VDestroy(v.y);
        N_VDestroy(v.z);
        N_VDestroy(v.X);
        N_VDestroy(v.Y);
        N_VDestroy(v.Z);
    }
    printf("vector operations vs the library's: %ld of %ld values differ\n", f.differ, f.compared);
    assert_true(f.compared > 50000);
    assert_int_equal(f.differ, 0);
    SUNContext_Free(&f.ctx);
}

static void test_refuses(void **st)
{
    SUNContext ctx;
    N_Vector e;
    (void)st;
    assert_int_equal(SUNContext_Create(NULL, &ctx), 0);
    e = N_VNewEmpty(ctx);   /* no implementation: not a serial vector */
    assert_non_null(e);
    assert_int_equal(sim_cvode_nvector_ops(NULL), -1);
    assert_int_equal(sim_cvode_nvector_ops(e), -1);
    N_VFreeEmpty(e);
    SUNContext_Free(&ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_equals_library),
        cmocka_unit_test(test_refuses),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
