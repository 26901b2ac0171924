// The conventional controller of conv.hpp with fixed-size matrices as the paper writes
// the tasks (A_1 4 x 7 with its pos() row, A_2 = S J 6 x 7, A_3 = I 7 x 7), in its own
// translation unit (see impl.hpp). Bench only, never in the library.
#include "conv.hpp"
#include "impl.hpp"

BENCH_IMPL_DEF(pad, conv::PadSolver)
