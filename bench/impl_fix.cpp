// The conventional controller of conv.hpp with fixed-size matrices of exactly hpfc's
// task sizes (one instance per row count, picked at run time), in its own translation
// unit (see impl.hpp). Bench only, never in the library.
#include "conv.hpp"
#include "impl.hpp"

BENCH_IMPL_DEF(fix, conv::FixSolver)
