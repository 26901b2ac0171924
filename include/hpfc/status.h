/* hpfc status codes: the value every library function returns. 0 is success; each
 * other value names one class of failure so the caller can act on it (stop, retry,
 * fix a configuration) without parsing text. */
#ifndef HPFC_STATUS_H
#define HPFC_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    HPFC_OK = 0,               /**< success */
    HPFC_E_NULL = 1,           /**< a required pointer argument was NULL */
    HPFC_E_DIM = 2,            /**< a dimension is outside 1..HPFC_MAT_MAX or does not match */
    HPFC_E_NONFINITE = 3,      /**< NaN or Inf in an input (state, wrench, reference, matrix) */
    HPFC_E_RANGE = 4,          /**< a finite input outside its valid range (e.g. dt <= 0) */
    HPFC_E_PARAM = 5,          /**< invalid parameters: see hpfc_params_validate() */
    HPFC_E_CHAIN = 6,          /**< invalid kinematic chain description */
    HPFC_E_RANK_LOSS = 7,      /**< active level-1 rows lost rank: constraints cannot be
                                    guaranteed, operation must stop (paper sec. 4.6.3) */
    HPFC_E_NO_CONVERGENCE = 8, /**< SVD did not converge within HPFC_SVD_MAX_SWEEPS */
    HPFC_E_NOT_INIT = 9,       /**< context used before a successful _init */
    HPFC_E_NOT_FOUND = 10,     /**< a name (robot model, option) is not known */
    HPFC_E_LIMIT = 11,         /**< level 1 alone needs more than the joints' acceleration
                                    or velocity limits or the TCP speed bound allow (near a
                                    singularity, or asked beyond reach): stop operation */
    HPFC_E_OSCILLATION = 12,   /**< the contact supervisor's index stayed above its
                                    threshold with the switching gain at its floor: the
                                    contact oscillates and lowering the gain did not
                                    settle it, stop operation (docs/supervisor.md) */
    HPFC_STATUS_COUNT = 13     /**< number of codes; not a status */
} hpfc_status;

/** Short constant English description of a status; never NULL, also for unknown values. */
const char *hpfc_status_str(hpfc_status s);

#ifdef __cplusplus
}
#endif

#endif
