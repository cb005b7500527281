#include "integrators/sundials_common.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>

#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "engine/error.hpp"

namespace rnsim::detail {

// ---- the problem's own Newton solver ----

SUNLinearSolver newProblemDirectSolver(SUNContext ctx, const ProblemSolverHooks* hooks) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return nullptr;
  S->content = const_cast<ProblemSolverHooks*>(hooks);
  S->ops->gettype = [](SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; };
  S->ops->getid = [](SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; };
  S->ops->setup = [](SUNLinearSolver LS, SUNMatrix M) -> int {
    const auto& h = *static_cast<const ProblemSolverHooks*>(LS->content);
    return h.setup(h.owner, SUNDenseMatrix_Data(M));
  };
  S->ops->solve = [](SUNLinearSolver LS, SUNMatrix, N_Vector x, N_Vector b, sunrealtype) -> int {
    const auto& h = *static_cast<const ProblemSolverHooks*>(LS->content);
    N_VScale(1.0, b, x);
    return h.solve(h.owner, N_VGetArrayPointer(x));
  };
  S->ops->free = [](SUNLinearSolver LS) -> int {
    LS->content = nullptr;  // the hooks are not the solver's to free
    SUNLinSolFreeEmpty(LS);
    return 0;
  };
  return S;
}

// ---- flags and checks ----

std::string flagName(const SolverApi& api, int flag, FlagFamily family) {
  // the solvers' name functions return malloc'd strings
  char* name = nullptr;
  if (family == FlagFamily::Solver) name = api.flag_name(flag);
  if (family == FlagFamily::LinearSolver) name = api.lin_flag_name(flag);
  std::string result = name ? name : "flag " + std::to_string(flag);
  std::free(name);
  return result;
}

void checkFlag(const SolverApi& api, int flag, const char* function, FlagFamily family,
               const sundials_compat::MessageLog& log) {
  if (flag >= 0) return;
  std::string msg = std::string(function) + ": " + flagName(api, flag, family);
  if (log.error[0] != '\0') msg += ": " + std::string(log.error);
  throw NumericalError(msg);
}

void throwNullResult(const char* function, const sundials_compat::MessageLog& log) {
  std::string msg = std::string(function) + ": returned NULL (out of memory or bad input)";
  if (log.error[0] != '\0') msg += ": " + std::string(log.error);
  throw NumericalError(msg);
}

void requireStopTimeAhead(const char* who, double tstop, double tcur, double hlast) {
  if ((tstop - tcur) * hlast >= 0.0) return;
  std::ostringstream os;
  os << who << "::setStopTime: tstop = " << tstop << " is behind the internal time t = " << tcur;
  throw InputError(os.str());
}

void throwSolveFailure(const char* solve, const std::string& flag, double t, const char* message,
                       const CallbackGuard& guard, bool illegal_input) {
  std::ostringstream os;
  os.precision(17);
  os << solve << ": " << flag << " at t = " << t;
  if (message[0] != '\0') os << " : " << message;
  os << guard.describe();
  if (illegal_input) throw InputError(os.str());
  throw NumericalError(os.str());
}

// ---- run state ----

void SolverRun::requireFiniteStart(double t0) const {
  if (!std::isfinite(t0)) {
    throw InputError(std::string(api_.wrapper) + "::reset: t0 must be finite");
  }
}

void SolverRun::restarted(double t0) {
  clear_stop_pending_ = stop_set_;
  stop_set_ = false;
  counters_stale_ = started_;
  started_ = true;
  t_last_ = t0;
}

void SolverRun::setStopTime(double tstop) {
  if (std::isnan(tstop)) {
    throw InputError(std::string(api_.wrapper) + "::setStopTime: tstop is NaN");
  }
  if (std::isinf(tstop)) {
    clear_stop_pending_ = clear_stop_pending_ || stop_set_;
    stop_set_ = false;
    return;
  }
  // a stop time behind the internal solution is an input error, not a solver failure
  long nst = 0;
  check(api_.get_num_steps.fn(mem_, &nst), api_.get_num_steps.name);
  if (started_ && nst > 0) {
    sunrealtype tcur = 0.0, hlast = 0.0;
    check(api_.get_current_time.fn(mem_, &tcur), api_.get_current_time.name);
    check(api_.get_last_step.fn(mem_, &hlast), api_.get_last_step.name);
    requireStopTimeAhead(api_.wrapper, tstop, tcur, hlast);
  }
  log_.clear();
  check(api_.set_stop_time.fn(mem_, tstop), api_.set_stop_time.name);
  stop_set_ = true;
  clear_stop_pending_ = false;
}

void SolverRun::requireAdvance(double tout) const {
  if (!started_) throw InputError(std::string(api_.wrapper) + "::advance: call reset() first");
  if (!std::isfinite(tout)) {
    throw InputError(std::string(api_.wrapper) + "::advance: tout must be finite");
  }
}

}  // namespace rnsim::detail
