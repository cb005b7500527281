#include "integrators/cvode_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include <cvodes/cvodes.h>
#include <cvodes/cvodes_ls.h>
#include <cvodes/cvodes_proj.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "engine/error.hpp"
#include "integrators/callback_guard.hpp"
#include "integrators/fd_jacobian.hpp"
#include "integrators/serial_kernels.hpp"
#include "integrators/sundials_common.hpp"
#include "integrators/sundials_compat.hpp"
#include "integrators/sundials_raii.hpp"

namespace rnsim {

// =================================================================================================
// RAII owners and checks
// =================================================================================================

namespace {

struct CvodeFree {
  void operator()(void* mem) const noexcept { CVodeFree(&mem); }
};

using namespace sundials_raii;
using CvodePtr = std::unique_ptr<void, CvodeFree>;

using detail::FlagFamily;

double* data(N_Vector v) { return N_VGetArrayPointer(v); }

// The dense-matrix operations CVODE's linear solver interface runs at every Newton setup (zero
// before a Jacobian, copy to and from the saved Jacobian, M = I + c J), compiled here: Debian 12's
// SUNDIALS is built without optimisation (as for serial_kernels.hpp), and at a few hundred states
// these O(n^2) passes cost more than a structured factorisation. The same arithmetic, element by
// element, so the results are identical. Set on the dense Newton matrix and on its clones.
void optimiseDenseOps(SUNMatrix A);

int denseZero(SUNMatrix A) {
  std::fill_n(SUNDenseMatrix_Data(A), SUNDenseMatrix_LData(A), 0.0);
  return SUNMAT_SUCCESS;
}

int denseCopy(SUNMatrix A, SUNMatrix B) {
  if (SUNDenseMatrix_LData(A) != SUNDenseMatrix_LData(B)) return SUNMAT_ILL_INPUT;
  std::copy_n(SUNDenseMatrix_Data(A), SUNDenseMatrix_LData(A), SUNDenseMatrix_Data(B));
  return SUNMAT_SUCCESS;
}

int denseScaleAddI(sunrealtype c, SUNMatrix A) {
  const sunindextype rows = SUNDenseMatrix_Rows(A), cols = SUNDenseMatrix_Columns(A);
  double* a = SUNDenseMatrix_Data(A);
  for (sunindextype j = 0; j < cols; ++j) {
    double* col = a + j * rows;
    for (sunindextype i = 0; i < rows; ++i) col[i] *= c;
    if (j < rows) col[j] += 1.0;
  }
  return SUNMAT_SUCCESS;
}

SUNMatrix denseClone(SUNMatrix A) {
  SUNMatrix B = SUNDenseMatrix(SUNDenseMatrix_Rows(A), SUNDenseMatrix_Columns(A), A->sunctx);
  if (B) optimiseDenseOps(B);
  return B;
}

void optimiseDenseOps(SUNMatrix A) {
  A->ops->zero = denseZero;
  A->ops->copy = denseCopy;
  A->ops->scaleaddi = denseScaleAddI;
  A->ops->clone = denseClone;
}

}  // namespace

namespace detail {
// what the shared bookkeeping (sundials_common.hpp) calls
static int clearCvodeStopTime(void* mem, double direction) {
  return sundials_compat::clearStopTime(mem, direction);
}
const SolverApi kCvodeApi = {
    "CvodeIntegrator",
    "CVode",
    CV_ILL_INPUT,
    CV_TSTOP_RETURN,
    CVodeGetReturnFlagName,
    CVodeGetLinReturnFlagName,
    {CVodeGetNumSteps, "CVodeGetNumSteps"},
    {CVodeGetCurrentTime, "CVodeGetCurrentTime"},
    {CVodeGetLastStep, "CVodeGetLastStep"},
    {CVodeSetStopTime, "CVodeSetStopTime"},
    {clearCvodeStopTime, "CVodeClearStopTime"},
};

}  // namespace detail

// =================================================================================================
// the integrator
// =================================================================================================

struct CvodeIntegrator::Impl {
  Impl(OdeProblem& p, const IntegratorOptions& o);

  // ---- C callbacks: thin, noexcept, non-allocating; exceptions are kept and rethrown ----
  static int rhsAdapter(sunrealtype t, N_Vector y, N_Vector ydot, void* ud) noexcept;
  static int rootAdapter(sunrealtype t, N_Vector y, sunrealtype* g, void* ud) noexcept;
  static int projAdapter(sunrealtype t, N_Vector y, N_Vector corr, sunrealtype eps, N_Vector err,
                         void* ud) noexcept;
  static int denseJacAdapter(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* ud,
                             N_Vector, N_Vector, N_Vector) noexcept;
  static int sparseJacAdapter(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* ud,
                              N_Vector, N_Vector, N_Vector) noexcept;
  int sparseJacobian(double t, N_Vector y, N_Vector fy, SUNMatrix J);

  // throws NumericalError naming function, the flag and CVODE's message when flag < 0
  void check(int flag, const char* function, FlagFamily family = FlagFamily::Solver) const {
    run.check(flag, function, family);
  }
  template <class T>
  T* checkPtr(T* p, const char* function) const {
    return run.checkPtr(p, function);
  }
  // CVODE's counters of the current run (since the last CVodeReInit)
  IntegratorStats runStats() const;
  // sets up the Newton linear solver (dense or KLU)
  void setUpLinearSolver();
  // the problem's factorNewton and solveNewton as a SUNDIALS direct solver
  // (newProblemDirectSolver): CVODE forms M = I - gamma J in A, then calls setup and solve
  const detail::ProblemSolverHooks newton_hooks{
      this,
      [](void* o, double* M) {
        auto& s = *static_cast<Impl*>(o);
        return s.guard.run("linear solver setup", s.last_t, [&] { return s.problem.factorNewton(M); });
      },
      [](void* o, double* x) {
        auto& s = *static_cast<Impl*>(o);
        return s.guard.run("linear solve", s.last_t, [&] { return s.problem.solveNewton(x); });
      }};
  double last_t = 0.0;  // the time of the last Jacobian (messages of the problem's linear solver)

  OdeProblem& problem;
  const IntegratorOptions opt;
  const int n;
  const int nroots;
  sundials_compat::MessageLog log;
  detail::CallbackGuard guard{opt.max_wall_seconds};  // callbacks run through it (callback_guard.hpp)
  detail::SolverRun run{detail::kCvodeApi, log, guard};  // reset / stop time / advance bookkeeping

  // ---- SUNDIALS objects, destroyed in reverse order: cvode_mem first, the context last ----
  ContextPtr ctx;
  VectorPtr y;     // initial condition and output of CVode (n)
  VectorPtr atol;  // per-component absolute tolerance (n), when options.atol_vector is set
  VectorPtr ewt;   // error weights for the coloured difference quotient (n)
  MatrixPtr A;     // Newton matrix: dense n x n or CSC with pattern.nnz() entries
  LinSolPtr LS;
  NonlinSolPtr NLS;  // fixed-point solver (Newton is CVODE's own default)
  CvodePtr mem;

  // ---- sparse Jacobian (KLU) ----
  enum class SparseSource { Analytic, DenseAnalytic, Coloured };
  SparseSource sparse_source = SparseSource::Coloured;
  detail::CscPattern pattern;                      // normalised problem pattern
  std::unique_ptr<detail::ColouredFdJacobian> fd;  // when the problem has no Jacobian
  std::vector<int> source_index;                   // problem entry -> pattern entry
  std::vector<double> problem_values;              // problem's sparse Jacobian values
  std::vector<double> dense_jac;                   // problem's dense Jacobian (n * n)

  std::vector<int> root_flags;  // CVodeGetRootInfo of the last RootFound (nroots)

  // ---- roots once per step (options.roots_at_outputs false): CV_ONE_STEP, outputs from the
  // interpolant; a root or stop time CVODE returned past the requested output is held until an
  // advance reaches it ----
  AdvanceStatus advanceStepwise(double tout, double* yout);
  VectorPtr y_held;             // the state at t_held (n)
  std::vector<int> held_flags;  // CVodeGetRootInfo of the held root (nroots)
  double t_held = 0.0;
  bool held = false;            // a root or the stop time is waiting at t_held
  bool held_root = false;       // it is a root (else the stop time)
  bool stepped = false;         // CVODE has stepped since the last reset (the interpolant exists)
  bool rest_unchecked = false;  // a root was returned: CVODE has not yet searched the rest of its step
  double direction = 1.0;       // of the integration since the last reset
  double horizon = 0.0;         // setHorizon's time (NaN: none), CVODE's tout in one-step mode
  StepObserver* observer = nullptr;  // setStepObserver's: sees each returned step end
};

CvodeIntegrator::Impl::Impl(OdeProblem& p, const IntegratorOptions& o)
    : problem(p), opt(o), n(p.size()), nroots(p.numRoots()) {
  checkOptions(problem, opt);

  // context, state vector and solver memory
  SUNContext c = nullptr;
  check(sundials_compat::createContext(&c), "SUNContext_Create", FlagFamily::Other);
  ctx.reset(c);
  y.reset(checkPtr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
  // optimised vector kernels (serial_kernels.hpp); CVODE's work vectors are clones of y
  if (opt.fast_vector_kernels) detail::installSerialKernels(y.get());
  N_VConst(0.0, y.get());
  mem.reset(checkPtr(CVodeCreate(opt.method == Method::BDF ? CV_BDF : CV_ADAMS, ctx.get()),
                     "CVodeCreate"));
  run.attach(mem.get());
  check(sundials_compat::installErrorHandler(ctx.get(), mem.get(), &log),
        "sundials_compat::installErrorHandler");
  check(CVodeInit(mem.get(), rhsAdapter, 0.0, y.get()), "CVodeInit");
  check(CVodeSetUserData(mem.get(), this), "CVodeSetUserData");

  // tolerances
  if (opt.atol_vector.empty()) {
    check(CVodeSStolerances(mem.get(), opt.rtol, opt.atol), "CVodeSStolerances");
  } else {
    atol.reset(checkPtr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
    std::copy(opt.atol_vector.begin(), opt.atol_vector.end(), data(atol.get()));
    check(CVodeSVtolerances(mem.get(), opt.rtol, atol.get()), "CVodeSVtolerances");
  }

  // step controls (0 = CVODE default)
  check(CVodeSetMaxNumSteps(mem.get(), opt.max_steps), "CVodeSetMaxNumSteps");
  if (opt.max_step > 0.0) check(CVodeSetMaxStep(mem.get(), opt.max_step), "CVodeSetMaxStep");
  if (opt.initial_step > 0.0)
    check(CVodeSetInitStep(mem.get(), opt.initial_step), "CVodeSetInitStep");
  if (opt.max_order > 0) check(CVodeSetMaxOrd(mem.get(), opt.max_order), "CVodeSetMaxOrd");

  // nonlinear solver: CVODE's own Newton with our linear solver, or fixed point
  check(CVodeSetNonlinConvCoef(mem.get(), effectiveNonlinearConvergenceCoef(opt)),
        "CVodeSetNonlinConvCoef");
  if (opt.nonlinear == NonlinearSolverKind::Newton) {
    setUpLinearSolver();
  } else {
    NLS.reset(checkPtr(SUNNonlinSol_FixedPoint(y.get(), 0, ctx.get()), "SUNNonlinSol_FixedPoint"));
    check(CVodeSetNonlinearSolver(mem.get(), NLS.get()), "CVodeSetNonlinearSolver");
  }

  // events and projection
  if (!opt.roots_at_outputs) y_held.reset(checkPtr(N_VClone(y.get()), "N_VClone"));
  if (nroots > 0) {
    root_flags.assign(nroots, 0);
    held_flags.assign(nroots, 0);
    check(CVodeRootInit(mem.get(), nroots, rootAdapter), "CVodeRootInit");
  }
  if (opt.projection) check(CVodeSetProjFn(mem.get(), projAdapter), "CVodeSetProjFn");
}

void CvodeIntegrator::Impl::setUpLinearSolver() {
  if (opt.linear_solver == LinearSolverKind::Dense) {
    // dense: CVODE's difference quotient unless the problem has a Jacobian
    A.reset(checkPtr(SUNDenseMatrix(n, n, ctx.get()), "SUNDenseMatrix"));
    optimiseDenseOps(A.get());
    if (problem.hasJacobian() && problem.hasNewtonSolver()) {
      // the problem factors M = I - gamma J itself (it knows the block structure of its J)
      LS.reset(checkPtr(detail::newProblemDirectSolver(ctx.get(), &newton_hooks), "SUNLinSolNewEmpty"));
    } else {
      LS.reset(checkPtr(SUNLinSol_Dense(y.get(), A.get(), ctx.get()), "SUNLinSol_Dense"));
    }
    check(CVodeSetLinearSolver(mem.get(), LS.get(), A.get()), "CVodeSetLinearSolver",
          FlagFamily::LinearSolver);
    if (problem.hasJacobian()) {
      check(CVodeSetJacFn(mem.get(), denseJacAdapter), "CVodeSetJacFn", FlagFamily::LinearSolver);
    }
    return;
  }

  // KLU: the pattern is declared once; CVODE has no sparse difference quotient, so we supply one
  std::vector<int> colptr, rowind;
  if (!problem.jacobianPattern(colptr, rowind)) {
    throw InputError("integrator option linear_solver: klu needs a Jacobian sparsity pattern");
  }
  if (problem.hasSparseJacobian()) {
    sparse_source = SparseSource::Analytic;
    pattern = detail::normalizePattern(n, colptr, rowind, &source_index);
    problem_values.assign(rowind.size(), 0.0);
  } else if (problem.hasJacobian()) {
    sparse_source = SparseSource::DenseAnalytic;
    pattern = detail::normalizePattern(n, colptr, rowind);
    dense_jac.assign(static_cast<size_t>(n) * n, 0.0);
  } else {
    sparse_source = SparseSource::Coloured;
    pattern = detail::normalizePattern(n, colptr, rowind);
    fd = std::make_unique<detail::ColouredFdJacobian>(pattern);
    ewt.reset(checkPtr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
  }
  A.reset(checkPtr(SUNSparseMatrix(n, n, pattern.nnz(), CSC_MAT, ctx.get()), "SUNSparseMatrix"));
  LS.reset(checkPtr(SUNLinSol_KLU(y.get(), A.get(), ctx.get()), "SUNLinSol_KLU"));
  check(CVodeSetLinearSolver(mem.get(), LS.get(), A.get()), "CVodeSetLinearSolver",
        FlagFamily::LinearSolver);
  check(CVodeSetJacFn(mem.get(), sparseJacAdapter), "CVodeSetJacFn", FlagFamily::LinearSolver);
}

// ---- callbacks (through the guard: exceptions kept, a fatal status makes the rest fail) ----

int CvodeIntegrator::Impl::rhsAdapter(sunrealtype t, N_Vector y, N_Vector ydot, void* ud) noexcept {
  auto& s = *static_cast<Impl*>(ud);
  return s.guard.run("rhs", t, [&] { return s.problem.rhs(t, data(y), data(ydot)); });
}

int CvodeIntegrator::Impl::rootAdapter(sunrealtype t, N_Vector y, sunrealtype* g,
                                       void* ud) noexcept {
  auto& s = *static_cast<Impl*>(ud);
  return s.guard.run("root function", t, [&] { return s.problem.roots(t, data(y), g); });
}

int CvodeIntegrator::Impl::projAdapter(sunrealtype t, N_Vector y, N_Vector corr, sunrealtype eps,
                                       N_Vector err, void* ud) noexcept {
  auto& s = *static_cast<Impl*>(ud);
  return s.guard.run("projection", t, [&] {
    return s.problem.project(t, data(y), data(corr), eps, err ? data(err) : nullptr);
  });
}

int CvodeIntegrator::Impl::denseJacAdapter(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J,
                                           void* ud, N_Vector, N_Vector, N_Vector) noexcept {
  auto& s = *static_cast<Impl*>(ud);
  return s.guard.run("jacobian", t, [&] {
    // SUNDenseMatrix storage is column-major and contiguous
    s.last_t = t;
    double* Jd = SUNDenseMatrix_Data(J);
    std::fill(Jd, Jd + static_cast<size_t>(s.n) * s.n, 0.0);
    return s.problem.jacobian(t, data(y), data(fy), Jd);
  });
}

int CvodeIntegrator::Impl::sparseJacAdapter(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J,
                                            void* ud, N_Vector, N_Vector, N_Vector) noexcept {
  auto& s = *static_cast<Impl*>(ud);
  return s.guard.run("jacobian", t, [&] { return s.sparseJacobian(t, y, fy, J); });
}

int CvodeIntegrator::Impl::sparseJacobian(double t, N_Vector y, N_Vector fy, SUNMatrix J) {
  // the pattern, declared once, copied into J column by column (CVODE zeroes the index arrays)
  sunindextype* colptr = SUNSparseMatrix_IndexPointers(J);
  sunindextype* rowind = SUNSparseMatrix_IndexValues(J);
  double* values = SUNSparseMatrix_Data(J);
  for (int j = 0; j <= n; ++j) colptr[j] = pattern.colptr[j];
  for (int k = 0; k < pattern.nnz(); ++k) rowind[k] = pattern.rowind[k];

  switch (sparse_source) {
    case SparseSource::Analytic: {
      // problem's entries scattered into the normalised pattern (added diagonal stays zero)
      const int status = problem.sparseJacobian(t, data(y), data(fy), problem_values.data());
      if (status != 0) return status;
      std::fill(values, values + pattern.nnz(), 0.0);
      for (size_t k = 0; k < problem_values.size(); ++k)
        values[source_index[k]] += problem_values[k];
      return 0;
    }
    case SparseSource::DenseAnalytic: {
      // dense Jacobian gathered on the pattern
      std::fill(dense_jac.begin(), dense_jac.end(), 0.0);
      const int status = problem.jacobian(t, data(y), data(fy), dense_jac.data());
      if (status != 0) return status;
      for (int j = 0; j < n; ++j) {
        for (int k = pattern.colptr[j]; k < pattern.colptr[j + 1]; ++k) {
          values[k] = dense_jac[static_cast<size_t>(j) * n + pattern.rowind[k]];
        }
      }
      return 0;
    }
    case SparseSource::Coloured: {
      // increments as CVODE's dense difference quotient: min_inc = 1000 |h| uround n ||fy||_wrms
      if (CVodeGetErrWeights(mem.get(), ewt.get()) != CV_SUCCESS) return -1;
      sunrealtype h = 0.0;
      if (CVodeGetCurrentStep(mem.get(), &h) != CV_SUCCESS) return -1;
      const double fnorm = N_VWrmsNorm(fy, ewt.get());
      const double uround = std::numeric_limits<double>::epsilon();
      const double min_inc = fnorm != 0.0 ? 1000.0 * std::abs(h) * uround * n * fnorm : 1.0;
      return fd->evaluate(problem, t, data(y), data(fy), data(ewt.get()), min_inc, values);
    }
  }
  return -1;
}

// ---- statistics ----

IntegratorStats CvodeIntegrator::Impl::runStats() const {
  IntegratorStats s;
  void* m = mem.get();
  check(CVodeGetNumSteps(m, &s.steps), "CVodeGetNumSteps");
  check(CVodeGetNumRhsEvals(m, &s.rhs_evals), "CVodeGetNumRhsEvals");
  check(CVodeGetNumLinSolvSetups(m, &s.lin_setups), "CVodeGetNumLinSolvSetups");
  check(CVodeGetNumErrTestFails(m, &s.err_test_fails), "CVodeGetNumErrTestFails");
  check(CVodeGetNumNonlinSolvIters(m, &s.nonlin_iters), "CVodeGetNumNonlinSolvIters");
  check(CVodeGetNumNonlinSolvConvFails(m, &s.nonlin_conv_fails), "CVodeGetNumNonlinSolvConvFails");
  check(CVodeGetNumGEvals(m, &s.root_evals), "CVodeGetNumGEvals");
  check(CVodeGetLastStep(m, &s.last_step), "CVodeGetLastStep");
  check(CVodeGetCurrentTime(m, &s.current_time), "CVodeGetCurrentTime");
  // CVodeReInit zeroes these only at the next CVode call: until then they belong to the last run
  if (run.countersStale()) return s;
  if (LS) {
    check(CVodeGetNumLinRhsEvals(m, &s.rhs_evals_jac), "CVodeGetNumLinRhsEvals",
          FlagFamily::LinearSolver);
    check(CVodeGetNumJacEvals(m, &s.jac_evals), "CVodeGetNumJacEvals", FlagFamily::LinearSolver);
  }
  if (opt.projection) {
    check(CVodeGetNumProjEvals(m, &s.proj_evals), "CVodeGetNumProjEvals");
    check(CVodeGetNumProjFails(m, &s.proj_fails), "CVodeGetNumProjFails");
  }
  return s;
}

// ---- public interface ----

CvodeIntegrator::CvodeIntegrator(OdeProblem& problem, const IntegratorOptions& options)
    : impl_(std::make_unique<Impl>(problem, options)) {}

CvodeIntegrator::~CvodeIntegrator() = default;

void CvodeIntegrator::reset(double t0, const double* y0) {
  Impl& s = *impl_;
  s.run.requireFiniteStart(t0);
  // fold the finished run into the totals: CVodeReInit zeroes CVODE's counters
  s.run.foldRun(s.runStats());
  s.log.clear();
  std::copy(y0, y0 + s.n, data(s.y.get()));
  s.check(CVodeReInit(s.mem.get(), t0, s.y.get()), "CVodeReInit");
  if (s.nroots > 0) {
    s.check(CVodeRootInit(s.mem.get(), s.nroots, Impl::rootAdapter), "CVodeRootInit");
    std::fill(s.root_flags.begin(), s.root_flags.end(), 0);
  }
  s.run.restarted(t0);
  s.held = s.stepped = s.rest_unchecked = false;
  s.horizon = std::numeric_limits<double>::quiet_NaN();
}

void CvodeIntegrator::setHorizon(double t) { impl_->horizon = t; }

void CvodeIntegrator::setStepObserver(StepObserver* observer) {
  if (observer != nullptr && impl_->opt.roots_at_outputs)
    throw std::logic_error("CvodeIntegrator::setStepObserver: the steps are reported with roots_at_outputs false "
                           "(CV_ONE_STEP) only");
  impl_->observer = observer;
}

void CvodeIntegrator::setStopTime(double tstop) { impl_->run.setStopTime(tstop); }

AdvanceStatus CvodeIntegrator::advance(double tout, double* y, double* t_reached) {
  Impl& s = *impl_;
  s.run.requireAdvance(tout);
  std::fill(s.root_flags.begin(), s.root_flags.end(), 0);

  // tout == the time of the held state: nothing to integrate; else CVode, callbacks through guard
  int flag = CV_SUCCESS;
  if (!s.opt.roots_at_outputs && tout != s.run.lastTime()) {
    const AdvanceStatus status = s.advanceStepwise(tout, y);
    *t_reached = s.run.lastTime();
    return status;
  }
  if (tout != s.run.lastTime()) {
    flag = s.run.solve(tout, [&](sunrealtype* tret) {
      return CVode(s.mem.get(), tout, s.y.get(), tret, CV_NORMAL);
    });
  }

  // output
  std::copy(data(s.y.get()), data(s.y.get()) + s.n, y);
  *t_reached = s.run.lastTime();
  if (flag == CV_ROOT_RETURN) {
    s.check(CVodeGetRootInfo(s.mem.get(), s.root_flags.data()), "CVodeGetRootInfo");
    return AdvanceStatus::RootFound;
  }
  return AdvanceStatus::ReachedTime;
}

AdvanceStatus CvodeIntegrator::Impl::advanceStepwise(double tout, double* yout) {
  auto output = [&](N_Vector v, double t) {
    std::copy(data(v), data(v) + n, yout);
    run.setHeldTime(t);
  };
  long steps = 0;  // of this call, against max_steps as CV_NORMAL counts them
  for (;;) {
    // a root or the stop time found in the last step comes first once tout is at or past it
    if (held && (tout - t_held) * direction >= 0.0) {
      held = false;
      output(y_held.get(), t_held);
      if (!held_root) return AdvanceStatus::ReachedTime;
      std::copy(held_flags.begin(), held_flags.end(), root_flags.begin());
      rest_unchecked = true;
      return AdvanceStatus::RootFound;
    }
    // tout inside the last step (and before any held root): interpolated, CVODE stays at tn
    if (stepped && !rest_unchecked) {
      sunrealtype tn = 0.0;
      check(CVodeGetCurrentTime(mem.get(), &tn), "CVodeGetCurrentTime");
      if ((tout - tn) * direction <= 0.0) {
        check(CVodeGetDky(mem.get(), tout, 0, y.get()), "CVodeGetDky");
        output(y.get(), tout);
        return AdvanceStatus::ReachedTime;
      }
      if (steps >= opt.max_steps) {
        std::ostringstream os;
        os.precision(17);
        os << "At t = " << tn << ", mxstep steps taken before reaching tout.";
        detail::throwSolveFailure("CVode", "CV_TOO_MUCH_WORK", tn, os.str().c_str(), guard, false);
      }
    }
    if (!stepped) direction = tout >= run.lastTime() ? 1.0 : -1.0;
    // one step (or, after a returned root, the search of the rest of its step: no new step). In
    // one-step mode CVODE uses its tout only at the first step after a reset, for the direction
    // and the first step's size: the horizon, when one lies ahead in the same direction
    const bool toward_horizon = std::isfinite(horizon) && (horizon - run.lastTime()) * direction > 0.0;
    const double target = toward_horizon ? horizon : tout;
    long nst0 = 0, nst1 = 0;
    check(CVodeGetNumSteps(mem.get(), &nst0), "CVodeGetNumSteps");
    const int flag = run.solve(tout, [&](sunrealtype* tret) {
      return CVode(mem.get(), target, y.get(), tret, CV_ONE_STEP);
    });
    check(CVodeGetNumSteps(mem.get(), &nst1), "CVodeGetNumSteps");
    steps += nst1 >= nst0 ? nst1 - nst0 : nst1;  // ReInit zeroes the count at the first step
    stepped = true;
    rest_unchecked = false;
    if (flag == CV_ROOT_RETURN || flag == CV_TSTOP_RETURN) {
      held = true;
      held_root = flag == CV_ROOT_RETURN;
      t_held = run.lastTime();
      N_VScale(1.0, y.get(), y_held.get());
      if (held_root) check(CVodeGetRootInfo(mem.get(), held_flags.data()), "CVodeGetRootInfo");
    }
    // a step's end with no root before it (CV_SUCCESS returns tn and y_n: after a new step, or
    // after a root once the rest of its step was searched) or the stop time; a step whose end
    // lies past a root is reported only by that later call
    if (observer != nullptr && flag != CV_ROOT_RETURN) observer->stepEnd(run.lastTime(), data(y.get()));
  }
}

void CvodeIntegrator::rootInfo(int* flags) const {
  std::copy(impl_->root_flags.begin(), impl_->root_flags.end(), flags);
}

IntegratorStats CvodeIntegrator::stats() const {
  IntegratorStats s = impl_->run.base();
  s += impl_->runStats();
  if (impl_->fd) s.rhs_evals_jac += impl_->fd->rhsEvals();
  return s;
}

const IntegratorOptions& CvodeIntegrator::options() const { return impl_->opt; }

}  // namespace rnsim
