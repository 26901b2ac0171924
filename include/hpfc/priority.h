/* What a priority level of hpfc_step leaves in hpfc_output (its triangle, from which
 * hpfc_output_sv computes the level's singular values when a user wants them) and the
 * null-space basis it keeps in hpfc_work. The recursion itself (docs/method.md sec. 5)
 * is private: src/priority.h. */
#ifndef HPFC_PRIORITY_H
#define HPFC_PRIORITY_H

#include "hpfc/config.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A level's p x p triangle T (p = min(m, f)), kept so that M's singular values can be
 *  computed when someone wants them rather than in every period: they are T's times
 *  unscale. Stored as K = T' (rows of K = columns of T). */
typedef struct {
    int p;                                  /**< 0: no level (or it failed) */
    double fc;                              /**< ||T||_F^2 */
    double unscale;                         /**< power of two: s(M) = unscale s(T) */
    int acc;                                /**< 1: the level's values come from the sweeps
                                                 that carry the rotations (a level that may
                                                 keep fewer rows or be damped), 0: from the
                                                 value-only ones; hpfc_output_sv repeats
                                                 the same to the last bit */
    double K[HPFC_MAT_MAX][HPFC_MAT_MAX];   /**< rows and columns 0..p-1; the rest is not
                                                 written (hpfc_step does not clear it) */
} hpfc_level_factor;

/** How hpfc_nullspace holds N. */
enum {
    HPFC_NS_IDENTITY = 0,   /**< N = I (k = 0); Z unused */
    HPFC_NS_BASIS = 1       /**< N = Z' Z */
};

/** The null-space projector of the levels solved so far, N = Z' Z, as an orthonormal
 *  basis Z of its range: scratch of hpfc_step, held in hpfc_work (caller-owned) rather
 *  than on the stack of the real-time path (docs/timing.md). */
typedef struct {
    int n;                                  /**< joints */
    int k;                                  /**< directions used so far (rank of I - N) */
    int form;                               /**< HPFC_NS_* */
    double Z[HPFC_MAX_DOF][HPFC_MAX_DOF];   /**< HPFC_NS_BASIS: rows 0..n-k-1 orthonormal,
                                                 span range(N), zero beyond entry n */
} hpfc_nullspace;

#ifdef __cplusplus
}
#endif

#endif
