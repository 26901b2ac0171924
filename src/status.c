/* Text for hpfc_status values, for logs and error messages of the layers above. */
#include "hpfc/status.h"

const char *hpfc_status_str(hpfc_status s)
{
    switch (s) {
    case HPFC_OK: return "ok";
    case HPFC_E_NULL: return "required pointer is NULL";
    case HPFC_E_DIM: return "dimension out of range or mismatched";
    case HPFC_E_NONFINITE: return "non-finite value (NaN or Inf) in input";
    case HPFC_E_RANGE: return "input value out of its valid range";
    case HPFC_E_PARAM: return "invalid controller parameters";
    case HPFC_E_CHAIN: return "invalid kinematic chain description";
    case HPFC_E_RANK_LOSS: return "level-1 force constraints lost rank: stop operation";
    case HPFC_E_NO_CONVERGENCE: return "SVD did not converge within the sweep bound";
    case HPFC_E_NOT_INIT: return "context not initialised";
    case HPFC_E_NOT_FOUND: return "name not found";
    case HPFC_E_LIMIT: return "level-1 constraints need more than the joint or TCP limits allow: stop operation";
    case HPFC_E_OSCILLATION: return "contact oscillation the supervisor cannot settle by lowering the switching gain: stop operation";
    case HPFC_STATUS_COUNT: break;
    }
    return "unknown status";
}
