// The conventional controller of conv.hpp with Eigen::MatrixXd and JacobiSVD (thin U,
// V), in its own translation unit (see impl.hpp). Bench only, never in the library.
#include "conv.hpp"
#include "impl.hpp"

BENCH_IMPL_DEF(dyn, conv::DynSolver)
