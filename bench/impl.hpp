// The three Eigen controllers of the bench behind one opaque C-linkage interface, each
// compiled in its own translation unit (impl_*.cpp): Eigen's fixed-size instances take
// minutes to compile, so they build in parallel and only when conv.hpp changes.
#ifndef HPFC_BENCH_IMPL_HPP
#define HPFC_BENCH_IMPL_HPP

extern "C" {
#include "hpfc/hpfc.h"
}

// Declares new/reset/free/step for one implementation NAME; step is out of line and
// unmangled, so callgrind can toggle its collection on bench_step_NAME.
#define BENCH_IMPL_DECL(NAME)                                                          \
    extern "C" void *bench_new_##NAME(const hpfc_chain *chain, const hpfc_params *p); \
    extern "C" void bench_reset_##NAME(void *c);                                       \
    extern "C" void bench_free_##NAME(void *c);                                        \
    extern "C" hpfc_status bench_step_##NAME(void *c, const hpfc_input *in, double *qdd);

BENCH_IMPL_DECL(dyn)
BENCH_IMPL_DECL(fix)
BENCH_IMPL_DECL(pad)

// The definitions, for impl_NAME.cpp with its solver type.
#define BENCH_IMPL_DEF(NAME, SOLVER)                                                   \
    extern "C" void *bench_new_##NAME(const hpfc_chain *chain, const hpfc_params *p)  \
    {                                                                                  \
        return new conv::Ctrl<SOLVER>(*chain, *p);                                     \
    }                                                                                  \
    extern "C" void bench_reset_##NAME(void *c)                                        \
    {                                                                                  \
        static_cast<conv::Ctrl<SOLVER> *>(c)->reset();                                 \
    }                                                                                  \
    extern "C" void bench_free_##NAME(void *c)                                         \
    {                                                                                  \
        delete static_cast<conv::Ctrl<SOLVER> *>(c);                                   \
    }                                                                                  \
    extern "C" __attribute__((noinline)) hpfc_status bench_step_##NAME(               \
        void *c, const hpfc_input *in, double *qdd)                                    \
    {                                                                                  \
        return static_cast<conv::Ctrl<SOLVER> *>(c)->step(*in, qdd);                   \
    }

#endif
