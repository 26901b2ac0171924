/* What hpfc_output reports of the limits (hpfc_output.limit_flags): joint position limits
 * as one-sided sliding-mode rows of level 1 (the same form as the lateral-force
 * inequality, eq. 13 and 25); joint velocity and acceleration limits and a TCP speed
 * bound kept by scaling the lower levels first. Both stages: src/limits_stage.h. */
#ifndef HPFC_JOINT_LIMITS_H
#define HPFC_JOINT_LIMITS_H

#ifdef __cplusplus
extern "C" {
#endif

/** Bits of hpfc_output.limit_flags. */
enum {
    HPFC_LIM_ROWS_FULL = 1 << 0,  /**< more joints in their limit zone than level 1 has
                                       rows left: the furthest in got rows */
    HPFC_LIM_SCALED_3 = 1 << 1,   /**< level 3's share was scaled down */
    HPFC_LIM_SCALED_2 = 1 << 2,   /**< level 2's share was scaled down (path slowed) */
    HPFC_LIM_LEVEL1 = 1 << 3,     /**< level 1 alone exceeded a limit: clamped per joint,
                                       the level-1 constraints are not met (hpfc_step then
                                       returns HPFC_E_LIMIT with a zero command) */
    HPFC_LIM_TCP_LEVEL1 = 1 << 4  /**< level 1 alone asks for more TCP speed than
                                       v_tcp_max: reported, not clamped */
};

#ifdef __cplusplus
}
#endif

#endif
