/* The CVODE plant's state vectors: SUNDIALS's serial N_Vector with its element-wise
 * operations replaced by the same arithmetic compiled with the project's flags
 * (docs/sim-cvode.md, "CVODE": Debian's SUNDIALS 6.4.1 is built without optimisation). */
#ifndef SIM_CVODE_NVECTOR_H
#define SIM_CVODE_NVECTOR_H

#include <nvector/nvector_serial.h>

/** Replaces the operations of serial vector v (and of every clone made of it after
 *  this call) by ones whose every result equals the library's to the bit: the same
 *  operations in the same order, including its special cases for coefficients of 1 and
 *  -1 and for aliased arguments. Fused and vector-array operations stay off, so CVODE
 *  builds them from these as before. Returns 0, or -1 if v is NULL or not serial. */
int sim_cvode_nvector_ops(N_Vector v);

#endif
