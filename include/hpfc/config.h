/* hpfc build-time limits. Every array in the library is sized from these, so the
 * memory a controller needs is known at compile time; raise them here (or with -D)
 * and rebuild if a larger arm or task is ever needed. */
#ifndef HPFC_CONFIG_H
#define HPFC_CONFIG_H

/** Most joints of a supported serial arm. */
#ifndef HPFC_MAX_DOF
#define HPFC_MAX_DOF 7
#endif

/** Largest row or column count of any matrix the library forms: a twist has 6
 *  components and level 3 has one row per joint. */
#ifndef HPFC_MAT_MAX
#define HPFC_MAT_MAX 7
#endif

/** Upper bound on Jacobi sweeps in the SVD. One-sided Jacobi on matrices of at most
 *  HPFC_MAT_MAX columns converges to working precision in well under 15 sweeps; the
 *  bound only has to make the worst case finite and known. */
#ifndef HPFC_SVD_MAX_SWEEPS
#define HPFC_SVD_MAX_SWEEPS 30
#endif

/* C99 compile-time checks: a negative array size fails the build. */
#define HPFC_STATIC_ASSERT(cond, name) typedef char hpfc_static_assert_##name[(cond) ? 1 : -1]

HPFC_STATIC_ASSERT(HPFC_MAX_DOF >= 6, max_dof_at_least_6);
HPFC_STATIC_ASSERT(HPFC_MAT_MAX >= HPFC_MAX_DOF, mat_max_holds_dof);
HPFC_STATIC_ASSERT(HPFC_MAT_MAX >= 6, mat_max_holds_twist);

#endif
