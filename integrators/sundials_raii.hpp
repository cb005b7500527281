#pragma once
/// \file sundials_raii.hpp
/// unique_ptr owners of the SUNDIALS objects the CVODE and IDA wrappers create (context, vectors,
/// matrices, linear and nonlinear solvers). Private to integrators/: include from .cpp files only.
#include <memory>
#include <type_traits>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>

namespace rnsim::detail::sundials_raii {

struct ContextFree {
  void operator()(SUNContext c) const noexcept { SUNContext_Free(&c); }
};
struct VectorFree {
  void operator()(N_Vector v) const noexcept { N_VDestroy(v); }
};
struct MatrixFree {
  void operator()(SUNMatrix A) const noexcept { SUNMatDestroy(A); }
};
struct LinSolFree {
  void operator()(SUNLinearSolver S) const noexcept { SUNLinSolFree(S); }
};
struct NonlinSolFree {
  void operator()(SUNNonlinearSolver S) const noexcept { SUNNonlinSolFree(S); }
};

using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextFree>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorFree>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixFree>;
using LinSolPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinSolFree>;
using NonlinSolPtr = std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NonlinSolFree>;

}  // namespace rnsim::detail::sundials_raii

namespace rnsim {
namespace sundials_raii = detail::sundials_raii;  // (an alias is no symbol: what is exported is detail)
}  // namespace rnsim
