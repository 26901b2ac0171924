/* Task-priority recursion (paper eqs. 5-7; docs/method.md sec. 5), steps 7-9 of hpfc_step,
 * private to the library and its tests. The projector is kept as an orthonormal basis Z
 * of its range, N = Z' Z, instead of as an n x n matrix. A level decomposes only its task in free coordinates, C = A Z' (m x f, f = n - k free
 * directions), reduced by Householder reflections to a p x p triangle (p = min(m, f))
 * whose singular values come from one-sided Jacobi rotations (in hpfc_step only when a
 * condition bound cannot settle the rank alone); every n x n product, every
 * re-orthogonalisation and the level-3 SVD are unnecessary. */
#ifndef HPFC_SRC_PRIORITY_H
#define HPFC_SRC_PRIORITY_H

#include "hpfc/config.h"
#include "hpfc/mat.h"
#include "hpfc/priority.h"
#include "hpfc/svd.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Damped least squares for a level (docs/method.md sec. 2.8): when the smallest kept
 *  singular value s_min of M = A N falls below eps, every kept direction's gain 1/s
 *  becomes s / (s^2 + lambda^2), lambda^2 = lambda_max^2 (1 - (s_min / eps)^2).
 *  lambda_max = 0 is the undamped level. */
typedef struct {
    double eps;         /**< s_min below which the damping starts (units of M) */
    double lambda_max;  /**< damping at s_min = 0 */
} hpfc_level_damping;

/** N_0 = I for n joints. */
hpfc_status hpfc_nullspace_init(hpfc_nullspace *ns, int n);

/** y = N x (y may alias x). */
void hpfc_nullspace_project(const hpfc_nullspace *ns, const double *x, double *y);

/** The explicit n x n projector, for tests and diagnostics. */
hpfc_status hpfc_nullspace_matrix(const hpfc_nullspace *ns, hpfc_mat *N);

/** One priority level: with M = A N,
 *    qdd += pinv(M) (b - A qdd),   N -= V_r V_r'
 *  where V_r are M's right singular vectors kept by tol. A is m x n (n = ns->n).
 *  svd_ws receives m, n, k = min(m, f) (f = n - k free directions before the level),
 *  M's singular values s[0..k) that can be non-zero (descending) and the sweeps; its U
 *  and V are not formed (rows = cols = 0). M_ws is not used (source compatibility; it
 *  must not be NULL). *rank (may be NULL) is the kept count. HPFC_E_NONFINITE on
 *  NaN/Inf in A, HPFC_E_NO_CONVERGENCE when the sweep bound is reached; qdd and ns are
 *  untouched on every error. */
hpfc_status hpfc_task_add(hpfc_nullspace *ns, const hpfc_mat *A, const double *b,
                          const hpfc_pinv_tol *tol, double *qdd, const hpfc_mat *M_ws,
                          hpfc_svd *svd_ws, int *rank);

/** hpfc_level_add flags. */
enum {
    /** The level is wanted whole or not at all: when it keeps fewer than its m rows,
     *  *rank says so and qdd and ns are left untouched (the caller stops; hpfc_step's
     *  level 1, whose rank loss is HPFC_E_RANK_LOSS). */
    HPFC_LEVEL_WHOLE = 1u
};

/** As hpfc_task_add, but the singular values are computed only when the rank rule
 *  needs them: a level whose full rank a condition bound proves (||T||_F ||T^-1||_F, or
 *  near the cut-off the Gram matrices' ||T'T||_F ||T^-T T^-1||_F) keeps all its rows
 *  without them, and svd_ws->k is then 0; so does a level wanted whole
 *  (HPFC_LEVEL_WHOLE) whose sweeps Gershgorin's discs prove full rank before they end.
 *  The decision is the same as hpfc_task_add's. fac (may be NULL) receives the level's
 *  triangle, for hpfc_level_values. flags: HPFC_LEVEL_* or 0. This is what hpfc_step
 *  uses. */
hpfc_status hpfc_level_add(hpfc_nullspace *ns, const hpfc_mat *A, const double *b,
                           const hpfc_pinv_tol *tol, double *qdd, hpfc_svd *svd_ws,
                           int *rank, hpfc_level_factor *fac, unsigned flags);

/** hpfc_level_add with damped least squares (damp may be NULL: none, which is
 *  hpfc_level_add). A wide level that a condition bound proves above damp->eps takes the
 *  undamped path unchanged. */
hpfc_status hpfc_level_add_damped(hpfc_nullspace *ns, const hpfc_mat *A, const double *b,
                                  const hpfc_pinv_tol *tol, const hpfc_level_damping *damp,
                                  double *qdd, hpfc_svd *svd_ws, int *rank,
                                  hpfc_level_factor *fac, unsigned flags);

/** M's singular values from a level's factor, descending, into s (zero beyond p):
 *  bit for bit what hpfc_task_add reports for the same level. Returns p (0 for no
 *  level), or -1 on a NULL or invalid factor or when the sweep bound is reached. */
int hpfc_level_values(const hpfc_level_factor *fac, double s[HPFC_MAT_MAX]);

#ifdef __cplusplus
}
#endif

#endif
