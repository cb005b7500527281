#include "integrators/ida_integrator.hpp"

#include <algorithm>
#include <string>

#include <ida/ida.h>
#include <ida/ida_ls.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "engine/error.hpp"
#include "integrators/callback_guard.hpp"
#include "integrators/serial_kernels.hpp"
#include "integrators/sundials_common.hpp"
#include "integrators/sundials_compat.hpp"
#include "integrators/sundials_raii.hpp"

namespace rnsim {

namespace {

using namespace sundials_raii;

struct IdaFree {
  void operator()(void* mem) const noexcept { IDAFree(&mem); }
};
using IdaPtr = std::unique_ptr<void, IdaFree>;

using detail::FlagFamily;

// what the shared bookkeeping (sundials_common.hpp) calls
int clearIdaStopTime(void* mem, double direction) {
  return sundials_compat::clearIdaStopTime(mem, direction);
}
const detail::SolverApi kIdaApi = {
    "IdaIntegrator",
    "IDASolve",
    IDA_ILL_INPUT,
    IDA_TSTOP_RETURN,
    IDAGetReturnFlagName,
    IDAGetLinReturnFlagName,
    {IDAGetNumSteps, "IDAGetNumSteps"},
    {IDAGetCurrentTime, "IDAGetCurrentTime"},
    {IDAGetLastStep, "IDAGetLastStep"},
    {IDASetStopTime, "IDASetStopTime"},
    {clearIdaStopTime, "IDAClearStopTime"},
};

double* data(N_Vector v) { return N_VGetArrayPointer(v); }

}  // namespace

struct IdaIntegrator::Impl {
  Impl(DaeProblem& p, const IntegratorOptions& o);

  static int resAdapter(sunrealtype t, N_Vector y, N_Vector yp, N_Vector r, void* ud) noexcept;
  static int jacAdapter(sunrealtype t, sunrealtype cj, N_Vector y, N_Vector yp, N_Vector r,
                        SUNMatrix J, void* ud, N_Vector, N_Vector, N_Vector) noexcept;
  double last_t = 0.0, last_cj = 0.0;  // of the last Jacobian (for the problem's linear solver)
  // DaeProblem::newtonJacobian's hint: a last matrix since the reset, the step count at the last
  // fresh one and the convergence failures at the last call
  bool have_jacobian = false;
  long fresh_steps = 0, jacobian_conv_fails = 0;
  // the problem's factorNewton and solveNewton as a SUNDIALS direct solver
  // (newProblemDirectSolver): IDA writes J = dF/dy + cj dF/dy' with jacAdapter, then calls setup
  // and solve
  const detail::ProblemSolverHooks newton_hooks{
      this,
      [](void* o, double* J) {
        auto& s = *static_cast<Impl*>(o);
        return s.guard.run("linear solver setup", s.last_t,
                           [&] { return s.problem.factorNewton(J, s.last_cj); });
      },
      [](void* o, double* x) {
        auto& s = *static_cast<Impl*>(o);
        return s.guard.run("linear solve", s.last_t, [&] { return s.problem.solveNewton(x); });
      }};
  void check(int flag, const char* function, FlagFamily family = FlagFamily::Solver) const {
    run.check(flag, function, family);
  }
  template <class T>
  T* checkPtr(T* p, const char* function) const {
    return run.checkPtr(p, function);
  }
  IntegratorStats runStats() const;

  DaeProblem& problem;
  const IntegratorOptions opt;
  const int n;
  sundials_compat::MessageLog log;
  detail::CallbackGuard guard{opt.max_wall_seconds};  // the residual runs through it (callback_guard.hpp)
  detail::SolverRun run{kIdaApi, log, guard};  // reset / stop time / advance bookkeeping

  ContextPtr ctx;
  VectorPtr y, yp;  // state and derivative (n)
  VectorPtr id;     // 1 differential, 0 algebraic (n)
  VectorPtr atol;   // per-component absolute tolerance, when options.atol_vector is set
  MatrixPtr A;
  LinSolPtr LS;
  IdaPtr mem;
};

IdaIntegrator::Impl::Impl(DaeProblem& p, const IntegratorOptions& o)
    : problem(p), opt(o), n(p.size()) {
  checkOptions(problem, opt);
  SUNContext c = nullptr;
  check(sundials_compat::createContext(&c), "SUNContext_Create", FlagFamily::Other);
  ctx.reset(c);
  y.reset(checkPtr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
  if (opt.fast_vector_kernels) detail::installSerialKernels(y.get());
  yp.reset(checkPtr(N_VClone(y.get()), "N_VClone"));
  id.reset(checkPtr(N_VClone(y.get()), "N_VClone"));
  N_VConst(0.0, y.get());
  N_VConst(0.0, yp.get());
  problem.componentKinds(data(id.get()));

  mem.reset(checkPtr(IDACreate(ctx.get()), "IDACreate"));
  run.attach(mem.get());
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
  if (problem.hasJacobian() && problem.hasNewtonSolver()) {
    LS.reset(checkPtr(detail::newProblemDirectSolver(ctx.get(), &newton_hooks), "SUNLinSolNewEmpty"));
  } else {
    LS.reset(checkPtr(SUNLinSol_Dense(y.get(), A.get(), ctx.get()), "SUNLinSol_Dense"));
  }
  check(IDASetLinearSolver(mem.get(), LS.get(), A.get()), "IDASetLinearSolver",
        FlagFamily::LinearSolver);
  if (problem.hasJacobian())
    check(IDASetJacFn(mem.get(), jacAdapter), "IDASetJacFn", FlagFamily::LinearSolver);
}

int IdaIntegrator::Impl::jacAdapter(sunrealtype t, sunrealtype cj, N_Vector y, N_Vector yp,
                                    N_Vector r, SUNMatrix J, void* ud, N_Vector, N_Vector,
                                    N_Vector) noexcept {
  auto& s = *static_cast<Impl*>(ud);
  // CVODE's policy for its saved Jacobian (DaeProblem::newtonJacobian): fresh at the first step,
  // every 51 steps, after a convergence failure and when asked again at the same (t, cj)
  long steps = 0, conv_fails = 0;
  IDAGetNumSteps(s.mem.get(), &steps);
  IDAGetNumNonlinSolvConvFails(s.mem.get(), &conv_fails);
  const bool again = s.have_jacobian && t == s.last_t && cj == s.last_cj;
  const bool may_reuse = s.have_jacobian && steps > 0 && steps < s.fresh_steps + 51 &&
                         conv_fails == s.jacobian_conv_fails && !again;
  if (!may_reuse) s.fresh_steps = steps;
  s.have_jacobian = true;
  s.jacobian_conv_fails = conv_fails;
  s.last_t = t;
  s.last_cj = cj;
  return s.guard.run("Jacobian", t, [&] {
    return s.problem.newtonJacobian(t, cj, data(y), data(yp), data(r), SUNDenseMatrix_Data(J), may_reuse);
  });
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
  // IDAReInit zeroes the linear solver's counters only at the next IDASolve
  if (run.countersStale()) return s;
  check(IDAGetNumLinResEvals(m, &s.rhs_evals_jac), "IDAGetNumLinResEvals",
        FlagFamily::LinearSolver);
  check(IDAGetNumJacEvals(m, &s.jac_evals), "IDAGetNumJacEvals", FlagFamily::LinearSolver);
  return s;
}

IdaIntegrator::IdaIntegrator(DaeProblem& problem, const IntegratorOptions& options)
    : impl_(std::make_unique<Impl>(problem, options)) {}

IdaIntegrator::~IdaIntegrator() = default;

void IdaIntegrator::reset(double t0, const double* y0) {
  Impl& s = *impl_;
  s.run.requireFiniteStart(t0);
  s.log.clear();
  // y'(t0) first: a failure there leaves the integrator and its counters as they were
  const int status = s.problem.consistentDerivative(t0, y0, data(s.yp.get()));
  if (status != 0) {
    throw NumericalError("IdaIntegrator::reset: consistentDerivative returned " +
                         std::to_string(status) + " at t0");
  }
  std::copy(y0, y0 + s.n, data(s.y.get()));
  s.have_jacobian = false;
  s.run.foldRun(s.runStats());
  s.check(IDAReInit(s.mem.get(), t0, s.y.get(), s.yp.get()), "IDAReInit");
  s.run.restarted(t0);
}

void IdaIntegrator::setStopTime(double tstop) { impl_->run.setStopTime(tstop); }

AdvanceStatus IdaIntegrator::advance(double tout, double* y, double* t_reached) {
  Impl& s = *impl_;
  s.run.requireAdvance(tout);
  // tout == the time of the held state: nothing to integrate; else IDASolve, residual via guard
  if (tout != s.run.lastTime()) {
    s.run.solve(tout, [&](sunrealtype* tret) {
      return IDASolve(s.mem.get(), tout, tret, s.y.get(), s.yp.get(), IDA_NORMAL);
    });
  }
  std::copy(data(s.y.get()), data(s.y.get()) + s.n, y);
  *t_reached = s.run.lastTime();
  return AdvanceStatus::ReachedTime;
}

IntegratorStats IdaIntegrator::stats() const {
  IntegratorStats s = impl_->run.base();
  s += impl_->runStats();
  return s;
}

const IntegratorOptions& IdaIntegrator::options() const { return impl_->opt; }

}  // namespace rnsim
