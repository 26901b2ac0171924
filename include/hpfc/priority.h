/* Task-priority recursion (ALGORITHM.md section 2) with the null-space projector kept
 * as an orthonormal basis Q of the directions already used, N = I - Q Q'. The
 * projector facts (N symmetric idempotent, N_i = N_{i-1} - V_r V_r') make every
 * n x n product and the level-3 SVD unnecessary. */
#ifndef HPFC_PRIORITY_H
#define HPFC_PRIORITY_H

#include "hpfc/config.h"
#include "hpfc/mat.h"
#include "hpfc/svd.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    int n;                                  /**< joints */
    int k;                                  /**< directions used so far (rank of I - N) */
    double Q[HPFC_MAX_DOF][HPFC_MAX_DOF];   /**< Q[:, 0..k): orthonormal, spans range(I - N) */
} hpfc_nullspace;

/** N_0 = I for n joints. */
hpfc_status hpfc_nullspace_init(hpfc_nullspace *ns, int n);

/** y = N x (y may alias x). */
void hpfc_nullspace_project(const hpfc_nullspace *ns, const double *x, double *y);

/** The explicit n x n projector, for tests and diagnostics. */
hpfc_status hpfc_nullspace_matrix(const hpfc_nullspace *ns, hpfc_mat *N);

/** One priority level: with M = A N,
 *    qdd += pinv(M) (b - A qdd),   N -= V_r V_r'
 *  where V_r are M's right singular vectors kept by tol. A is m x n (n = ns->n).
 *  M_ws and svd_ws are caller scratch; svd_ws holds M's decomposition afterwards and
 *  *rank (may be NULL) the kept count. When A has more rows than N has free directions
 *  f = n - k, the decomposition is the thin one of rank <= f (svd_ws->k = f) and M_ws
 *  holds A Z, Z an orthonormal basis of range(N). qdd is untouched on error. */
hpfc_status hpfc_task_add(hpfc_nullspace *ns, const hpfc_mat *A, const double *b,
                          const hpfc_pinv_tol *tol, double *qdd, hpfc_mat *M_ws,
                          hpfc_svd *svd_ws, int *rank);

#ifdef __cplusplus
}
#endif

#endif
