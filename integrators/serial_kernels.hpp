#pragma once
/// \file serial_kernels.hpp
/// Optimised replacements for the serial N_Vector operations CVODE calls in every step.
///
/// Why: Debian 12's SUNDIALS 6.4.1 packages are compiled without optimisation (the serial vector
/// kernels keep every loop variable on the stack), so for the planner's 19-element state
/// CVODE's own vector arithmetic cost about as much as the physics (bench/README.md,
/// "CVODE's vector kernels"). SUNDIALS lets a program supply its own operations through the
/// public N_Vector_Ops table; CVODE clones its work vectors from the one we give it, and clones
/// copy the table, so installing the kernels on that vector covers every vector CVODE uses.
///
/// Every kernel computes exactly what the stock serial kernel computes, operation for operation
/// (the same special cases, e.g. a (x + y) when a == b in linear sums, and the same summation
/// order in reductions), so results are bit-identical; tests/unit/serial_kernels_test.cpp
/// checks that against the stock kernels. Only the serial N_Vector is supported.
#include <nvector/nvector_serial.h>

namespace rnsim::detail {

/// Replaces the hot operations of a serial N_Vector (linear sum, scale, const, products,
/// weighted RMS norm, max norm, linear combination, scale-add-multi, ...) by the optimised
/// kernels. Returns false (and changes nothing) if v is not a serial vector.
bool installSerialKernels(N_Vector v);

}  // namespace rnsim::detail
