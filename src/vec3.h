/* Small 3-vector helpers of the core's private code (not public API): one home for the
 * cross product that the kinematics' bias acceleration and the payload's moment use. */
#ifndef HPFC_SRC_VEC3_H
#define HPFC_SRC_VEC3_H

/** c = a x b; c must not overlap a or b. */
static inline void hpfc_cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

#endif
