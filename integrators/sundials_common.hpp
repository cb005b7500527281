#pragma once
/// \file sundials_common.hpp
/// What the CVODE and IDA wrappers share beyond the callback guard (private to integrators/:
/// include from .cpp files only):
///   - SolverApi: the few solver functions the shared code calls, with their names, one constant
///     table per solver (kCvodeApi in cvode_integrator.cpp, kIdaApi in ida_integrator.cpp);
///   - flagName / checkFlag / checkPtr: a return flag's name and the NumericalError that names the
///     call, the flag and the solver's message;
///   - SolverRun: the reset / setStopTime / advance bookkeeping (started, time of the held state,
///     one-shot stop time, counters that predate the last reset, totals of earlier runs), so a fix
///     there reaches both wrappers;
///   - newProblemDirectSolver: a SUNDIALS direct linear solver whose setup and solve are the
///     problem's (OdeProblem / DaeProblem::factorNewton, solveNewton).
#include <string>

#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_types.h>

#include "integrators/callback_guard.hpp"
#include "integrators/integrator.hpp"
#include "integrators/sundials_compat.hpp"

namespace rnsim::detail {

/// The problem's factorisation of the dense Newton matrix, for newProblemDirectSolver: setup gets
/// the matrix's data (column-major), solve x (= b on entry) to overwrite with the solution.
struct ProblemSolverHooks {
  void* owner;                          ///< passed to both (the wrapper's Impl)
  int (*setup)(void* owner, double* M);
  int (*solve)(void* owner, double* x);
};

/// A SUNDIALS direct linear solver (SUNLINEARSOLVER_CUSTOM) running hooks (which must outlive
/// it): the integrator forms the dense Newton matrix and calls setup with it, then solve for each
/// Newton iteration; the rescaling for a changed gamma / cj stays the integrator's. Null when
/// SUNDIALS cannot allocate it.
SUNLinearSolver newProblemDirectSolver(SUNContext ctx, const ProblemSolverHooks* hooks);

/// Which family of return codes a SUNDIALS function uses.
enum class FlagFamily {
  Solver,        ///< CV_* / IDA_* (CVodeGetReturnFlagName, IDAGetReturnFlagName)
  LinearSolver,  ///< CVLS_* / IDALS_* (CVodeGetLinReturnFlagName, IDAGetLinReturnFlagName)
  Other          ///< anything else (context creation): named "flag <n>"
};

/// A solver function together with the name its failures are reported under.
template <class Fn>
struct NamedCall {
  Fn fn;
  const char* name;
};

/// The solver-specific calls and constants the shared code needs (CVODE or IDA).
struct SolverApi {
  const char* wrapper;  ///< "CvodeIntegrator": prefix of the InputError messages
  const char* solve;    ///< "CVode" / "IDASolve": the solve call's name in failure messages
  int ill_input;        ///< CV_ILL_INPUT / IDA_ILL_INPUT: a failure that is the caller's input
  int tstop_return;     ///< CV_TSTOP_RETURN / IDA_TSTOP_RETURN
  char* (*flag_name)(long);      ///< malloc'd name of a solver flag
  char* (*lin_flag_name)(long);  ///< malloc'd name of a linear-solver flag
  NamedCall<int (*)(void*, long*)> get_num_steps;
  NamedCall<int (*)(void*, sunrealtype*)> get_current_time;
  NamedCall<int (*)(void*, sunrealtype*)> get_last_step;
  NamedCall<int (*)(void*, sunrealtype)> set_stop_time;
  /// removes the stop time (sundials_compat: moved to direction * inf on 6.x)
  NamedCall<int (*)(void*, double)> clear_stop_time;
};

/// CVODE's table (cvode_integrator.cpp), for every wrapper of CVODE(S) memory.
extern const SolverApi kCvodeApi;

/// Name of a return flag, e.g. "CV_CONV_FAILURE"; "flag <n>" when the family has no name for it.
std::string flagName(const SolverApi& api, int flag, FlagFamily family);

/// Throws NumericalError "function: FLAG_NAME[: solver's message]" when flag < 0.
void checkFlag(const SolverApi& api, int flag, const char* function, FlagFamily family,
               const sundials_compat::MessageLog& log);

/// Throws NumericalError "function: returned NULL (...)[: solver's message]".
[[noreturn]] void throwNullResult(const char* function, const sundials_compat::MessageLog& log);

/// p, or NumericalError naming function when a constructor returned NULL.
template <class T>
T* checkPtr(T* p, const char* function, const sundials_compat::MessageLog& log) {
  if (p == nullptr) throwNullResult(function, log);
  return p;
}

/// Throws InputError when tstop lies behind the internal time tcur (steps of sign hlast).
void requireStopTimeAhead(const char* who, double tstop, double tcur, double hlast);

/// "CVode: CV_CONV_FAILURE at t = ... : message (the rhs returned ...)"; an InputError when the
/// solver called the input illegal (a stop time behind tout and the like), else NumericalError.
[[noreturn]] void throwSolveFailure(const char* solve, const std::string& flag, double t,
                                    const char* message, const CallbackGuard& guard,
                                    bool illegal_input);

/// The run state of one CVODE or IDA wrapper and the steps of reset / setStopTime / advance that
/// do not depend on the solver. The wrapper owns the log, the guard and the solver memory; they
/// must outlive this object (members of the same Impl).
class SolverRun {
 public:
  SolverRun(const SolverApi& api, sundials_compat::MessageLog& log, CallbackGuard& guard)
      : api_(api), log_(log), guard_(guard) {}

  /// The solver memory, once created.
  void attach(void* mem) { mem_ = mem; }

  /// checkFlag with this solver's names and log.
  void check(int flag, const char* function, FlagFamily family = FlagFamily::Solver) const {
    if (flag < 0) checkFlag(api_, flag, function, family, log_);
  }
  template <class T>
  T* checkPtr(T* p, const char* function) const {
    return detail::checkPtr(p, function, log_);
  }

  // ---- reset ----
  /// InputError "<wrapper>::reset: t0 must be finite".
  void requireFiniteStart(double t0) const;
  /// Folds the counters of the finished run into the totals (before the solver's ReInit).
  void foldRun(const IntegratorStats& run) { base_ += run; }
  /// After the solver's ReInit at t0: the stop time, which ReInit keeps, is removed before the next
  /// step; the linear-solver counters are stale until then (ReInit zeroes them only at the next
  /// solve).
  void restarted(double t0);

  // ---- setStopTime ----
  /// NaN: InputError; +-inf: removes the stop time; else checks it lies ahead of the internal
  /// time and sets it (one-shot: cleared once advance() returned at it).
  void setStopTime(double tstop);

  // ---- advance ----
  /// InputError before the first reset or for a non-finite tout.
  void requireAdvance(double tout) const;
  /// Integrates toward tout by step(sunrealtype* tret) (the solver's solve call, returning its
  /// flag) after removing a pending stop time; rethrows a callback's exception, throws for a
  /// failed solve and returns the (non-negative) flag. lastTime() is then the time reached.
  /// Call only when tout != lastTime().
  template <class Step>
  int solve(double tout, Step&& step) {
    log_.clear();
    if (clear_stop_pending_) {
      check(api_.clear_stop_time.fn(mem_, tout > t_last_ ? 1.0 : -1.0), api_.clear_stop_time.name);
      clear_stop_pending_ = false;
    }
    guard_.clear();
    sunrealtype tret = t_last_;
    const int flag = step(&tret);
    if (counters_stale_) {
      long nst = 0;
      api_.get_num_steps.fn(mem_, &nst);
      counters_stale_ = nst == 0 && flag == api_.ill_input;
    }
    t_last_ = tret;
    guard_.rethrowPending();
    // ill input: a stop time behind tout, zero error weights (atol = 0 at y_i = 0) and the like
    if (flag < 0) {
      throwSolveFailure(api_.solve, flagName(api_, flag, FlagFamily::Solver), tret, log_.error,
                        guard_, flag == api_.ill_input);
    }
    if (flag == api_.tstop_return) stop_set_ = false;  // the solver disables a reached stop time
    return flag;
  }

  // ---- state ----
  bool started() const { return started_; }
  /// Time of the state the wrapper holds (the last output, or t0).
  double lastTime() const { return t_last_; }
  /// The wrapper now holds the state at t (an interpolated output, a root found earlier).
  void setHeldTime(double t) { t_last_ = t; }
  /// The linear-solver (and projection) counters still belong to the run before the last reset.
  bool countersStale() const { return counters_stale_; }
  /// Totals of the runs before the last reset.
  const IntegratorStats& base() const { return base_; }

 private:
  const SolverApi& api_;
  sundials_compat::MessageLog& log_;
  CallbackGuard& guard_;
  void* mem_ = nullptr;

  bool started_ = false;
  double t_last_ = 0.0;              // time of the state held in y
  bool stop_set_ = false;            // a finite stop time may be active
  bool clear_stop_pending_ = false;  // remove the stop time before the next solve
  bool counters_stale_ = false;      // linear solver and projection counters predate the reset
  IntegratorStats base_;             // totals of the runs before the last reset
};

}  // namespace rnsim::detail
