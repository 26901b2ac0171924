/* The serial N_Vector operations CVODE calls, as plain loops (see cvode_nvector.h).
 * Each does what SUNDIALS 6.4.1's nvector_serial does for it: the same special cases
 * in the same order of tests, the same operations per element and the sums in index
 * order, so results are the library's to the bit (tests/sim/test_cvode_nvector.c
 * compares every one). They exist because Debian's build of the library is unoptimised:
 * its loops cost about 20 instructions per element (docs/sim-cvode.md, "CVODE"). */
#include "cvode_nvector.h"

#include <math.h>

/* y += a x, with the library's exact cases a = 1 and a = -1 */
static void axpy(double a, const double *x, double *y, sunindextype n)
{
    sunindextype i;
    if (a == 1.0) {
        for (i = 0; i < n; ++i) y[i] += x[i];
    } else if (a == -1.0) {
        for (i = 0; i < n; ++i) y[i] -= x[i];
    } else {
        for (i = 0; i < n; ++i) y[i] += a * x[i];
    }
}

/* z = a x + b y. The order of the cases is the library's: in-place forms first, then
 * the coefficient patterns, each with the expression it evaluates. */
static void op_linear_sum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z)
{
    const sunindextype n = NV_LENGTH_S(x);
    const double *X = NV_DATA_S(x), *Y = NV_DATA_S(y);
    double *Z = NV_DATA_S(z);
    sunindextype i;
    if (b == 1.0 && z == y) {
        axpy(a, X, Z, n);
    } else if (a == 1.0 && z == x) {
        axpy(b, Y, Z, n);
    } else if (a == 1.0 && b == 1.0) {
        for (i = 0; i < n; ++i) Z[i] = X[i] + Y[i];
    } else if (a == 1.0 && b == -1.0) {
        for (i = 0; i < n; ++i) Z[i] = X[i] - Y[i];
    } else if (a == -1.0 && b == 1.0) {
        for (i = 0; i < n; ++i) Z[i] = Y[i] - X[i];
    } else if (a == 1.0) {
        for (i = 0; i < n; ++i) Z[i] = b * Y[i] + X[i];
    } else if (b == 1.0) {
        for (i = 0; i < n; ++i) Z[i] = a * X[i] + Y[i];
    } else if (a == -1.0) {
        for (i = 0; i < n; ++i) Z[i] = b * Y[i] - X[i];
    } else if (b == -1.0) {
        for (i = 0; i < n; ++i) Z[i] = a * X[i] - Y[i];
    } else if (a == b) {
        for (i = 0; i < n; ++i) Z[i] = a * (X[i] + Y[i]);
    } else if (a == -b) {
        for (i = 0; i < n; ++i) Z[i] = a * (X[i] - Y[i]);
    } else {
        for (i = 0; i < n; ++i) Z[i] = a * X[i] + b * Y[i];
    }
}

static void op_const(sunrealtype c, N_Vector z)
{
    const sunindextype n = NV_LENGTH_S(z);
    double *Z = NV_DATA_S(z);
    sunindextype i;
    for (i = 0; i < n; ++i) Z[i] = c;
}

static void op_prod(N_Vector x, N_Vector y, N_Vector z)
{
    const sunindextype n = NV_LENGTH_S(x);
    const double *X = NV_DATA_S(x), *Y = NV_DATA_S(y);
    double *Z = NV_DATA_S(z);
    sunindextype i;
    for (i = 0; i < n; ++i) Z[i] = X[i] * Y[i];
}

static void op_div(N_Vector x, N_Vector y, N_Vector z)
{
    const sunindextype n = NV_LENGTH_S(x);
    const double *X = NV_DATA_S(x), *Y = NV_DATA_S(y);
    double *Z = NV_DATA_S(z);
    sunindextype i;
    for (i = 0; i < n; ++i) Z[i] = X[i] / Y[i];
}

/* z = c x: in place it multiplies whatever c is; otherwise c = 1 copies, c = -1 negates */
static void op_scale(sunrealtype c, N_Vector x, N_Vector z)
{
    const sunindextype n = NV_LENGTH_S(x);
    const double *X = NV_DATA_S(x);
    double *Z = NV_DATA_S(z);
    sunindextype i;
    if (z == x) {
        for (i = 0; i < n; ++i) Z[i] *= c;
    } else if (c == 1.0) {
        for (i = 0; i < n; ++i) Z[i] = X[i];
    } else if (c == -1.0) {
        for (i = 0; i < n; ++i) Z[i] = -X[i];
    } else {
        for (i = 0; i < n; ++i) Z[i] = c * X[i];
    }
}

static void op_abs(N_Vector x, N_Vector z)
{
    const sunindextype n = NV_LENGTH_S(x);
    const double *X = NV_DATA_S(x);
    double *Z = NV_DATA_S(z);
    sunindextype i;
    for (i = 0; i < n; ++i) Z[i] = fabs(X[i]);
}

static void op_inv(N_Vector x, N_Vector z)
{
    const sunindextype n = NV_LENGTH_S(x);
    const double *X = NV_DATA_S(x);
    double *Z = NV_DATA_S(z);
    sunindextype i;
    for (i = 0; i < n; ++i) Z[i] = 1.0 / X[i];
}

static void op_add_const(N_Vector x, sunrealtype b, N_Vector z)
{
    const sunindextype n = NV_LENGTH_S(x);
    const double *X = NV_DATA_S(x);
    double *Z = NV_DATA_S(z);
    sunindextype i;
    for (i = 0; i < n; ++i) Z[i] = X[i] + b;
}

static sunrealtype op_dot(N_Vector x, N_Vector y)
{
    const sunindextype n = NV_LENGTH_S(x);
    const double *X = NV_DATA_S(x), *Y = NV_DATA_S(y);
    double s = 0.0;
    sunindextype i;
    for (i = 0; i < n; ++i) s += X[i] * Y[i];
    return s;
}

static sunrealtype op_max_norm(N_Vector x)
{
    const sunindextype n = NV_LENGTH_S(x);
    const double *X = NV_DATA_S(x);
    double m = 0.0;
    sunindextype i;
    for (i = 0; i < n; ++i)
        if (fabs(X[i]) > m) m = fabs(X[i]);
    return m;
}

/* sum of (x w)^2 in index order */
static sunrealtype op_wsqr_sum(N_Vector x, N_Vector w)
{
    const sunindextype n = NV_LENGTH_S(x);
    const double *X = NV_DATA_S(x), *W = NV_DATA_S(w);
    double s = 0.0;
    sunindextype i;
    for (i = 0; i < n; ++i) {
        const double p = X[i] * W[i];
        s += p * p;
    }
    return s;
}

/* the library's square root: 0 for a sum that is not positive */
static double root_or_zero(double s)
{
    return s <= 0.0 ? 0.0 : sqrt(s);
}

static sunrealtype op_wrms_norm(N_Vector x, N_Vector w)
{
    return root_or_zero(op_wsqr_sum(x, w) / (double)NV_LENGTH_S(x));
}

static sunrealtype op_wl2_norm(N_Vector x, N_Vector w)
{
    return root_or_zero(op_wsqr_sum(x, w));
}

static sunrealtype op_min(N_Vector x)
{
    const sunindextype n = NV_LENGTH_S(x);
    const double *X = NV_DATA_S(x);
    double m = X[0];
    sunindextype i;
    for (i = 1; i < n; ++i)
        if (X[i] < m) m = X[i];
    return m;
}

static sunrealtype op_l1_norm(N_Vector x)
{
    const sunindextype n = NV_LENGTH_S(x);
    const double *X = NV_DATA_S(x);
    double s = 0.0;
    sunindextype i;
    for (i = 0; i < n; ++i) s += fabs(X[i]);
    return s;
}

int sim_cvode_nvector_ops(N_Vector v)
{
    if (!v || !v->ops || !v->ops->nvgetvectorid || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL)
        return -1;
    v->ops->nvlinearsum = op_linear_sum;
    v->ops->nvconst = op_const;
    v->ops->nvprod = op_prod;
    v->ops->nvdiv = op_div;
    v->ops->nvscale = op_scale;
    v->ops->nvabs = op_abs;
    v->ops->nvinv = op_inv;
    v->ops->nvaddconst = op_add_const;
    v->ops->nvdotprod = op_dot;
    v->ops->nvmaxnorm = op_max_norm;
    v->ops->nvwrmsnorm = op_wrms_norm;
    v->ops->nvwsqrsumlocal = op_wsqr_sum;
    v->ops->nvwl2norm = op_wl2_norm;
    v->ops->nvmin = op_min;
    v->ops->nvl1norm = op_l1_norm;
    return 0;
}
