/* What a priority level of hpfc_step leaves in hpfc_output: its triangle, from which
 * hpfc_output_sv computes the level's singular values when a user wants them. The
 * recursion itself (docs/method.md sec. 5) is private: src/priority.h. */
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
    double K[HPFC_MAT_MAX][HPFC_MAT_MAX];
} hpfc_level_factor;

#ifdef __cplusplus
}
#endif

#endif
