#include "integrators/ida_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include <ida/ida.h>
#include <ida/ida_ls.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "engine/error.hpp"
#include "integrators/callback_guard.hpp"
#include "integrators/serial_kernels.hpp"
#include "integrators/sundials_compat.hpp"
#include "integrators/sundials_raii.hpp"

namespace rnsim {

namespace {

using namespace sundials_raii;

struct IdaFree {
  void operator()(void* mem) const noexcept { IDAFree(&mem); }
};
using IdaPtr = std::unique_ptr<void, IdaFree>;

enum class Flags { Ida, LinearSolver, Other };

// name of a return flag (IDA's name functions return malloc'd strings)
std::string flagName(int flag, Flags family) {
  char* name = nullptr;
  if (family == Flags::Ida) name = IDAGetReturnFlagName(flag);
  if (family == Flags::LinearSolver) name = IDAGetLinReturnFlagName(flag);
  std::string result = name ? name : "flag " + std::to_string(flag);
  std::free(name);
  return result;
}

double* data(N_Vector v) { return N_VGetArrayPointer(v); }

}  // namespace

struct IdaIntegrator::Impl {
  Impl(DaeProblem& p, const IntegratorOptions& o);

  static int resAdapter(sunrealtype t, N_Vector y, N_Vector yp, N_Vector r, void* ud) noexcept;
  void check(int flag, const char* function, Flags family = Flags::Ida) const;
  template <class T>
  T* checkPtr(T* p, const char* function) const;
  IntegratorStats runStats() const;

  DaeProblem& problem;
  const IntegratorOptions opt;
  const int n;
  sundials_compat::MessageLog log;
  detail::CallbackGuard guard;  // the residual runs through it (callback_guard.hpp)

  ContextPtr ctx;
  VectorPtr y, yp;  // state and derivative (n)
  VectorPtr id;     // 1 differential, 0 algebraic (n)
  VectorPtr atol;   // per-component absolute tolerance, when options.atol_vector is set
  MatrixPtr A;
  LinSolPtr LS;
  IdaPtr mem;

  bool started = false;
  double t_last = 0.0;
  bool stop_set = false, clear_stop_pending = false;
  // the linear solver counters predate the last reset: IDAReInit zeroes the integrator's
  // counters, the linear solver's only at the next IDASolve
  bool counters_stale = false;
  IntegratorStats base;         // totals of the runs before the last reset
};

IdaIntegrator::Impl::Impl(DaeProblem& p, const IntegratorOptions& o)
    : problem(p), opt(o), n(p.size()) {
  checkOptions(problem, opt);
  SUNContext c = nullptr;
  check(sundials_compat::createContext(&c), "SUNContext_Create", Flags::Other);
  ctx.reset(c);
  y.reset(checkPtr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
  if (opt.fast_vector_kernels) installSerialKernels(y.get());
  yp.reset(checkPtr(N_VClone(y.get()), "N_VClone"));
  id.reset(checkPtr(N_VClone(y.get()), "N_VClone"));
  N_VConst(0.0, y.get());
  N_VConst(0.0, yp.get());
  problem.componentKinds(data(id.get()));

  mem.reset(checkPtr(IDACreate(ctx.get()), "IDACreate"));
  check(sundials_compat::installIdaErrorHandler(ctx.get(), mem.get(), &log),
        "sundials_compat::installIdaErrorHandler");
  check(IDAInit(mem.get(), resAdapter, 0.0, y.get(), yp.get()), "IDAInit");
  check(IDASetUserData(mem.get(), this), "IDASetUserData");
  check(IDASetId(mem.get(), id.get()), "IDASetId");
  if (opt.atol_vector.empty()) {
    check(IDASStolerances(mem.get(), opt.rtol, opt.atol), "IDASStolerances");
  } else {
    atol.reset(checkPtr(N_VClone(y.get()), "N_VClone"));
    std::copy(opt.atol_vector.begin(), opt.atol_vector.end(), data(atol.get()));
    check(IDASVtolerances(mem.get(), opt.rtol, atol.get()), "IDASVtolerances");
  }
  check(IDASetMaxNumSteps(mem.get(), opt.max_steps), "IDASetMaxNumSteps");
  if (opt.max_step > 0.0) check(IDASetMaxStep(mem.get(), opt.max_step), "IDASetMaxStep");
  if (opt.initial_step > 0.0) check(IDASetInitStep(mem.get(), opt.initial_step), "IDASetInitStep");
  if (opt.max_order > 0) check(IDASetMaxOrd(mem.get(), opt.max_order), "IDASetMaxOrd");
  check(IDASetNonlinConvCoef(mem.get(), effectiveNonlinearConvergenceCoef(opt)),
        "IDASetNonlinConvCoef");
  A.reset(checkPtr(SUNDenseMatrix(n, n, ctx.get()), "SUNDenseMatrix"));
  LS.reset(checkPtr(SUNLinSol_Dense(y.get(), A.get(), ctx.get()), "SUNLinSol_Dense"));
  check(IDASetLinearSolver(mem.get(), LS.get(), A.get()), "IDASetLinearSolver",
        Flags::LinearSolver);
}

void IdaIntegrator::Impl::check(int flag, const char* function, Flags family) const {
  if (flag >= 0) return;
  std::string msg = std::string(function) + ": " + flagName(flag, family);
  if (log.error[0] != '\0') msg += ": " + std::string(log.error);
  throw NumericalError(msg);
}

template <class T>
T* IdaIntegrator::Impl::checkPtr(T* p, const char* function) const {
  if (p == nullptr) throw NumericalError(std::string(function) + ": returned NULL (out of memory)");
  return p;
}

int IdaIntegrator::Impl::resAdapter(sunrealtype t, N_Vector y, N_Vector yp, N_Vector r,
                                    void* ud) noexcept {
  auto& s = *static_cast<Impl*>(ud);
  return s.guard.run("residual", t,
                     [&] { return s.problem.residual(t, data(y), data(yp), data(r)); });
}

IntegratorStats IdaIntegrator::Impl::runStats() const {
  IntegratorStats s;
  void* m = mem.get();
  check(IDAGetNumSteps(m, &s.steps), "IDAGetNumSteps");
  check(IDAGetNumResEvals(m, &s.rhs_evals), "IDAGetNumResEvals");
  check(IDAGetNumLinSolvSetups(m, &s.lin_setups), "IDAGetNumLinSolvSetups");
  check(IDAGetNumErrTestFails(m, &s.err_test_fails), "IDAGetNumErrTestFails");
  check(IDAGetNumNonlinSolvIters(m, &s.nonlin_iters), "IDAGetNumNonlinSolvIters");
  check(IDAGetNumNonlinSolvConvFails(m, &s.nonlin_conv_fails), "IDAGetNumNonlinSolvConvFails");
  check(IDAGetLastStep(m, &s.last_step), "IDAGetLastStep");
  check(IDAGetCurrentTime(m, &s.current_time), "IDAGetCurrentTime");
  if (counters_stale) return s;
  check(IDAGetNumLinResEvals(m, &s.rhs_evals_jac), "IDAGetNumLinResEvals", Flags::LinearSolver);
  check(IDAGetNumJacEvals(m, &s.jac_evals), "IDAGetNumJacEvals", Flags::LinearSolver);
  return s;
}

IdaIntegrator::IdaIntegrator(DaeProblem& problem, const IntegratorOptions& options)
    : impl_(std::make_unique<Impl>(problem, options)) {}

IdaIntegrator::~IdaIntegrator() = default;

void IdaIntegrator::reset(double t0, const double* y0) {
  Impl& s = *impl_;
  if (!std::isfinite(t0)) throw InputError("IdaIntegrator::reset: t0 must be finite");
  s.log.clear();
  // y'(t0) first: a failure there leaves the integrator and its counters as they were
  const int status = s.problem.consistentDerivative(t0, y0, data(s.yp.get()));
  if (status != 0) {
    throw NumericalError("IdaIntegrator::reset: consistentDerivative returned " +
                         std::to_string(status) + " at t0");
  }
  std::copy(y0, y0 + s.n, data(s.y.get()));
  s.base += s.runStats();
  s.check(IDAReInit(s.mem.get(), t0, s.y.get(), s.yp.get()), "IDAReInit");
  s.clear_stop_pending = s.stop_set;
  s.stop_set = false;
  s.counters_stale = s.started;
  s.started = true;
  s.t_last = t0;
}

void IdaIntegrator::setStopTime(double tstop) {
  Impl& s = *impl_;
  if (std::isnan(tstop)) throw InputError("IdaIntegrator::setStopTime: tstop is NaN");
  if (std::isinf(tstop)) {
    s.clear_stop_pending = s.clear_stop_pending || s.stop_set;
    s.stop_set = false;
    return;
  }
  long nst = 0;
  s.check(IDAGetNumSteps(s.mem.get(), &nst), "IDAGetNumSteps");
  if (s.started && nst > 0) {
    sunrealtype tcur = 0.0, hlast = 0.0;
    s.check(IDAGetCurrentTime(s.mem.get(), &tcur), "IDAGetCurrentTime");
    s.check(IDAGetLastStep(s.mem.get(), &hlast), "IDAGetLastStep");
    detail::requireStopTimeAhead("IdaIntegrator", tstop, tcur, hlast);
  }
  s.log.clear();
  s.check(IDASetStopTime(s.mem.get(), tstop), "IDASetStopTime");
  s.stop_set = true;
  s.clear_stop_pending = false;
}

AdvanceStatus IdaIntegrator::advance(double tout, double* y, double* t_reached) {
  Impl& s = *impl_;
  if (!s.started) throw InputError("IdaIntegrator::advance: call reset() first");
  if (!std::isfinite(tout)) throw InputError("IdaIntegrator::advance: tout must be finite");
  if (tout == s.t_last) {
    std::copy(data(s.y.get()), data(s.y.get()) + s.n, y);
    *t_reached = s.t_last;
    return AdvanceStatus::ReachedTime;
  }
  s.log.clear();
  if (s.clear_stop_pending) {
    s.check(sundials_compat::clearIdaStopTime(s.mem.get(), tout > s.t_last ? 1.0 : -1.0),
            "IDAClearStopTime");
    s.clear_stop_pending = false;
  }
  s.guard.clear();
  sunrealtype tret = s.t_last;
  const int flag = IDASolve(s.mem.get(), tout, &tret, s.y.get(), s.yp.get(), IDA_NORMAL);
  if (s.counters_stale) {
    long nst = 0;
    IDAGetNumSteps(s.mem.get(), &nst);
    s.counters_stale = nst == 0 && flag == IDA_ILL_INPUT;
  }
  s.t_last = tret;
  s.guard.rethrowPending();
  if (flag < 0) {
    detail::throwSolveFailure("IDASolve", flagName(flag, Flags::Ida), tret, s.log.error, s.guard,
                              flag == IDA_ILL_INPUT);
  }
  std::copy(data(s.y.get()), data(s.y.get()) + s.n, y);
  *t_reached = tret;
  if (flag == IDA_TSTOP_RETURN) s.stop_set = false;  // IDA disables a stop time once reached
  return AdvanceStatus::ReachedTime;
}

IntegratorStats IdaIntegrator::stats() const {
  IntegratorStats s = impl_->base;
  s += impl_->runStats();
  return s;
}

const IntegratorOptions& IdaIntegrator::options() const { return impl_->opt; }

}  // namespace rnsim
