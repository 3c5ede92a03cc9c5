#pragma once
// Optimised kernels for SUNDIALS' serial N_Vector.
//
// Debian 12's SUNDIALS 6.4.1 packages are compiled without optimisation (-O0: every
// loop of nvector_serial.c keeps its index and sum in memory), and the hose model's
// CVODE integration spent about half of its time in those vector kernels (perf: 17 % of
// the whole in-process federation in N_VWSqrSumLocal_Serial alone). use_fast_serial_ops()
// replaces the operations table of a serial vector by the same kernels compiled with
// this project's flags. Each kernel performs exactly the arithmetic of SUNDIALS 6.4.1's
// serial implementation, in the same order and with the same special cases (e.g.
// N_VLinearSum's a == 1 / b == -1 branches), so results are bit-identical to the
// library's (the project builds with -ffp-contract=off, and reductions are not
// reassociated). The fused and vector-array operations stay disabled, as in the serial
// vector, so SUNDIALS' generic fallbacks (loops of these kernels) run unchanged.
//
// CVODE and the fixed-point solver clone their work vectors from the template vector
// (N_VClone copies the operations table), so calling this on the state vector before
// CVodeInit / SUNNonlinSol_FixedPoint covers every vector they use.
#include <sundials/sundials_nvector.h>

namespace aar::tanker {

/// Replace the operations of serial vector v by the optimised kernels (v must be a
/// SUNDIALS_NVEC_SERIAL vector; anything else is left alone and false returned).
bool use_fast_serial_ops(N_Vector v);

}  // namespace aar::tanker
