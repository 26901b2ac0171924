/* Compiler hints of the real-time path, private: full unrolling of the short fixed-width
 * loops and forced inlining of helpers instantiated once per compile-time width (GCC's -O2
 * keeps both rolled or out of line, and at these sizes the control costs as much as the
 * arithmetic), and the one rare branch that must stay out of its caller's frame. Hints
 * only: any C99 compiler builds the same code without them, and a build for size (-Os,
 * a flash-tight target) goes without the first two. */
#ifndef HPFC_SRC_INLINE_H
#define HPFC_SRC_INLINE_H

#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 8 && !defined(__OPTIMIZE_SIZE__)
#define HPFC_UNROLL _Pragma("GCC unroll 16")
#else
#define HPFC_UNROLL
#endif

#if defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define HPFC_INLINE static inline __attribute__((always_inline))
#else
#define HPFC_INLINE static inline
#endif

/* A rarely taken branch kept out of its caller's frame (the stack bound, docs/timing.md) */
#if defined(__GNUC__)
#define HPFC_NOINLINE __attribute__((noinline))
#else
#define HPFC_NOINLINE
#endif

#endif
