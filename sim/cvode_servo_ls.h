/* The Newton system of the CVODE plant's joints, I - gamma J with the constant servo-lag
 * Jacobian J = [0 I; 0 -I/tau], solved in closed form as a SUNDIALS direct linear
 * solver: the operations the dense LU does on this matrix, without the zeros
 * (docs/sim-cvode.md, "CVODE"). */
#ifndef SIM_CVODE_SERVO_LS_H
#define SIM_CVODE_SERVO_LS_H

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

/** A solver for n joints (state length 2n) with the servo time constant tau > 0; NULL
 *  on a bad argument or out of memory. Free it with SUNLinSolFree. */
SUNLinearSolver sim_cvode_servo_ls(int n, double tau, SUNContext ctx);

/** The gamma of the next setup (CVODE's linear-system function passes it). */
void sim_cvode_servo_ls_gamma(SUNLinearSolver S, double gamma);

#endif
