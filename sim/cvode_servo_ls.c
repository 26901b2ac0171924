/* The CVODE plant's Newton system solved in closed form (see cvode_servo_ls.h). With
 * y = [q; qd] the matrix I - gamma J is [I, -gamma I; 0, (1 + gamma/tau) I]: block upper
 * triangular, so partial pivoting never swaps, L = I and U is the matrix itself, and the
 * dense LU's back substitution reduces to two operations per joint. They are the same
 * floating-point operations in the same order, so the solution is the dense solver's to
 * the bit (docs/sim-cvode.md, "CVODE"; tests/sim/test_cvode_servo_ls.c checks it). */
#include "cvode_servo_ls.h"

#include <math.h>
#include <stdlib.h>

#include <nvector/nvector_serial.h>

typedef struct {
    int n;
    double tau;
    double gamma_next;  /* from the linear-system function, for the next setup */
    double gamma;       /* of the last setup: what solve inverts */
    double diag;        /* 1 + gamma/tau, the velocity block's diagonal */
    sunindextype last_flag;
} servo_ls;

static servo_ls *content_of(SUNLinearSolver S)
{
    return (servo_ls *)S->content;
}

static SUNLinearSolver_Type ls_type(SUNLinearSolver S)
{
    (void)S;
    return SUNLINEARSOLVER_DIRECT;
}

static SUNLinearSolver_ID ls_id(SUNLinearSolver S)
{
    (void)S;
    return SUNLINEARSOLVER_CUSTOM;
}

static int ls_initialize(SUNLinearSolver S)
{
    content_of(S)->last_flag = SUNLS_SUCCESS;
    return SUNLS_SUCCESS;
}

/* The factorisation: the diagonal as the dense matrix held it (1.0 + gamma / tau). */
static int ls_setup(SUNLinearSolver S, SUNMatrix A)
{
    servo_ls *c = content_of(S);
    (void)A;
    c->gamma = c->gamma_next;
    c->diag = 1.0 + c->gamma / c->tau;
    /* the dense LU's zero-pivot failure; gamma > 0 and tau > 0 rule it out */
    c->last_flag = c->diag != 0.0 ? SUNLS_SUCCESS : (sunindextype)(c->n + 1);
    return c->last_flag == SUNLS_SUCCESS ? SUNLS_SUCCESS : SUNLS_LUFACT_FAIL;
}

/* Back substitution, velocity rows first: qd_i = b_i / diag, then q_i = b_i - (-gamma) qd_i
 * (the dense solve's subtractions of zero leave every other value as it is). */
static int ls_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype tol)
{
    servo_ls *c = content_of(S);
    const double *B = N_VGetArrayPointer(b);
    double *X = N_VGetArrayPointer(x);
    const double mg = -c->gamma;
    int i;
    (void)A;
    (void)tol;
    for (i = 0; i < c->n; ++i) {
        double v = B[c->n + i] / c->diag;
        X[i] = B[i] - mg * v;
        X[c->n + i] = v;
    }
    c->last_flag = SUNLS_SUCCESS;
    return SUNLS_SUCCESS;
}

static sunindextype ls_last_flag(SUNLinearSolver S)
{
    return content_of(S)->last_flag;
}

static int ls_free(SUNLinearSolver S)
{
    if (!S) return SUNLS_SUCCESS;
    free(S->content);
    S->content = NULL;
    SUNLinSolFreeEmpty(S);
    return SUNLS_SUCCESS;
}

SUNLinearSolver sim_cvode_servo_ls(int n, double tau, SUNContext ctx)
{
    SUNLinearSolver S;
    servo_ls *c;
    if (n < 1 || !(isfinite(tau) && tau > 0.0) || !ctx) return NULL;
    S = SUNLinSolNewEmpty(ctx);
    if (!S) return NULL;
    c = (servo_ls *)calloc(1, sizeof *c);
    if (!c) {
        SUNLinSolFreeEmpty(S);
        return NULL;
    }
    c->n = n;
    c->tau = tau;
    S->content = c;
    S->ops->gettype = ls_type;
    S->ops->getid = ls_id;
    S->ops->initialize = ls_initialize;
    S->ops->setup = ls_setup;
    S->ops->solve = ls_solve;
    S->ops->lastflag = ls_last_flag;
    S->ops->free = ls_free;
    return S;
}

void sim_cvode_servo_ls_gamma(SUNLinearSolver S, double gamma)
{
    if (S && S->content) content_of(S)->gamma_next = gamma;
}
