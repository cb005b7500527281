#include "integrators/cvode_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <cvode/cvode_proj.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "engine/error.hpp"
#include "integrators/callback_guard.hpp"
#include "integrators/serial_kernels.hpp"
#include "integrators/sundials_compat.hpp"
#include "integrators/sundials_raii.hpp"

namespace rnsim {

// =================================================================================================
// coloured finite-difference sparse Jacobian
// =================================================================================================

namespace detail {

CscPattern normalizePattern(int n, const std::vector<int>& colptr, const std::vector<int>& rowind,
                            std::vector<int>* source_index) {
  // shape of the input
  RNSIM_CHECK_SIZE(colptr.size(), n + 1, "jacobian pattern colptr (n + 1)");
  if (colptr[0] != 0) {
    throw InputError("jacobian pattern: colptr[0] must be 0, got " + std::to_string(colptr[0]));
  }
  for (int j = 0; j < n; ++j) {
    if (colptr[j + 1] < colptr[j]) {
      throw InputError("jacobian pattern: colptr must be non-decreasing, colptr[" +
                       std::to_string(j + 1) + "] = " + std::to_string(colptr[j + 1]) + " < " +
                       std::to_string(colptr[j]));
    }
  }
  RNSIM_CHECK_SIZE(rowind.size(), colptr[n], "jacobian pattern rowind (colptr[n])");
  for (int j = 0; j < n; ++j) {
    for (int k = colptr[j]; k < colptr[j + 1]; ++k) {
      if (rowind[k] < 0 || rowind[k] >= n) {
        throw InputError("jacobian pattern: row " + std::to_string(rowind[k]) + " of column " +
                         std::to_string(j) + " outside [0, " + std::to_string(n) + ")");
      }
    }
  }

  // per column: rows plus the diagonal, sorted, without duplicates
  CscPattern p;
  p.n = n;
  p.colptr.assign(n + 1, 0);
  p.rowind.reserve(rowind.size() + n);
  std::vector<int> rows;
  for (int j = 0; j < n; ++j) {
    rows.assign(rowind.begin() + colptr[j], rowind.begin() + colptr[j + 1]);
    rows.push_back(j);
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    p.rowind.insert(p.rowind.end(), rows.begin(), rows.end());
    p.colptr[j + 1] = static_cast<int>(p.rowind.size());
  }

  // where each input entry went
  if (source_index) {
    source_index->assign(rowind.size(), -1);
    for (int j = 0; j < n; ++j) {
      const auto first = p.rowind.begin() + p.colptr[j];
      const auto last = p.rowind.begin() + p.colptr[j + 1];
      for (int k = colptr[j]; k < colptr[j + 1]; ++k) {
        (*source_index)[k] =
            static_cast<int>(std::lower_bound(first, last, rowind[k]) - p.rowind.begin());
      }
    }
  }
  return p;
}

ColouredFdJacobian::ColouredFdJacobian(CscPattern pattern) : pattern_(std::move(pattern)) {
  const int n = pattern_.n;
  RNSIM_CHECK_SIZE(pattern_.colptr.size(), n + 1, "ColouredFdJacobian pattern colptr");

  // greedy colouring: column j joins the first group none of whose rows it touches
  std::vector<std::vector<char>> row_taken;  // row_taken[g][i]: a column of group g has row i
  group_of_.assign(n, -1);
  for (int j = 0; j < n; ++j) {
    const int k0 = pattern_.colptr[j], k1 = pattern_.colptr[j + 1];
    int g = 0;
    for (; g < static_cast<int>(row_taken.size()); ++g) {
      bool disjoint = true;
      for (int k = k0; k < k1 && disjoint; ++k) disjoint = !row_taken[g][pattern_.rowind[k]];
      if (disjoint) break;
    }
    if (g == static_cast<int>(row_taken.size())) row_taken.emplace_back(n, 0);
    for (int k = k0; k < k1; ++k) row_taken[g][pattern_.rowind[k]] = 1;
    group_of_[j] = g;
  }

  // columns listed by group (counting sort)
  const int ngroups = static_cast<int>(row_taken.size());
  group_ptr_.assign(ngroups + 1, 0);
  for (int j = 0; j < n; ++j) ++group_ptr_[group_of_[j] + 1];
  for (int g = 0; g < ngroups; ++g) group_ptr_[g + 1] += group_ptr_[g];
  group_cols_.assign(n, 0);
  std::vector<int> cursor(group_ptr_.begin(), group_ptr_.end() - 1);
  for (int j = 0; j < n; ++j) group_cols_[cursor[group_of_[j]]++] = j;

  // work arrays
  ypert_.assign(n, 0.0);
  fpert_.assign(n, 0.0);
  inc_.assign(n, 0.0);
}

int ColouredFdJacobian::evaluate(OdeProblem& problem, double t, const double* y, const double* fy,
                                 const double* ewt, double min_inc, double* values) {
  const double srur = std::sqrt(std::numeric_limits<double>::epsilon());
  const int n = pattern_.n;
  std::copy(y, y + n, ypert_.begin());

  for (int g = 0; g < numGroups(); ++g) {
    // perturb every column of the group at once
    for (int c = group_ptr_[g]; c < group_ptr_[g + 1]; ++c) {
      const int j = group_cols_[c];
      double inc = ewt ? std::max(srur * std::abs(y[j]), min_inc / ewt[j])
                       : srur * std::max(std::abs(y[j]), 1.0);
      if (!(inc > 0.0) || !std::isfinite(inc)) inc = srur;
      ypert_[j] = y[j] + inc;
      inc_[j] = ypert_[j] - y[j];  // the increment actually represented
    }
    ++rhs_evals_;
    const int status = problem.rhs(t, ypert_.data(), fpert_.data());
    for (int c = group_ptr_[g]; c < group_ptr_[g + 1]; ++c)
      ypert_[group_cols_[c]] = y[group_cols_[c]];
    if (status != 0) return status;

    // difference quotients of the group's columns (their row sets are disjoint)
    for (int c = group_ptr_[g]; c < group_ptr_[g + 1]; ++c) {
      const int j = group_cols_[c];
      const double inv = 1.0 / inc_[j];
      for (int k = pattern_.colptr[j]; k < pattern_.colptr[j + 1]; ++k) {
        const int i = pattern_.rowind[k];
        values[k] = (fpert_[i] - fy[i]) * inv;
      }
    }
  }
  return 0;
}

}  // namespace detail

// =================================================================================================
// RAII owners and checks
// =================================================================================================

namespace {

struct CvodeFree {
  void operator()(void* mem) const noexcept { CVodeFree(&mem); }
};

using namespace sundials_raii;
using CvodePtr = std::unique_ptr<void, CvodeFree>;

// which family of return codes a function uses
enum class Flags { Cvode, LinearSolver, Other };

// name of a return flag (CVODE's name functions return malloc'd strings)
std::string flagName(int flag, Flags family) {
  char* name = nullptr;
  if (family == Flags::Cvode) name = CVodeGetReturnFlagName(flag);
  if (family == Flags::LinearSolver) name = CVodeGetLinReturnFlagName(flag);
  std::string result = name ? name : "flag " + std::to_string(flag);
  std::free(name);
  return result;
}

double* data(N_Vector v) { return N_VGetArrayPointer(v); }

}  // namespace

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
  void check(int flag, const char* function, Flags family = Flags::Cvode) const;
  template <class T>
  T* checkPtr(T* p, const char* function) const;
  // CVODE's counters of the current run (since the last CVodeReInit)
  IntegratorStats runStats() const;
  // sets up the Newton linear solver (dense or KLU)
  void setUpLinearSolver();

  OdeProblem& problem;
  const IntegratorOptions opt;
  const int n;
  const int nroots;
  sundials_compat::MessageLog log;
  detail::CallbackGuard guard;  // callbacks run through it (callback_guard.hpp)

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

  // ---- run state ----
  bool started = false;
  double t_last = 0.0;              // time of the state held in y
  bool stop_set = false;            // a finite stop time may be active
  bool clear_stop_pending = false;  // remove the stop time before the next CVode call
  bool counters_stale = false;      // linear solver and projection counters predate the last reset
  IntegratorStats base;             // totals of the runs before the last reset
  std::vector<int> root_flags;      // CVodeGetRootInfo of the last RootFound (nroots)
};

CvodeIntegrator::Impl::Impl(OdeProblem& p, const IntegratorOptions& o)
    : problem(p), opt(o), n(p.size()), nroots(p.numRoots()) {
  checkOptions(problem, opt);

  // context, state vector and solver memory
  SUNContext c = nullptr;
  check(sundials_compat::createContext(&c), "SUNContext_Create", Flags::Other);
  ctx.reset(c);
  y.reset(checkPtr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
  // optimised vector kernels (serial_kernels.hpp); CVODE's work vectors are clones of y
  if (opt.fast_vector_kernels) installSerialKernels(y.get());
  N_VConst(0.0, y.get());
  mem.reset(checkPtr(CVodeCreate(opt.method == Method::BDF ? CV_BDF : CV_ADAMS, ctx.get()),
                     "CVodeCreate"));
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
  if (nroots > 0) {
    root_flags.assign(nroots, 0);
    check(CVodeRootInit(mem.get(), nroots, rootAdapter), "CVodeRootInit");
  }
  if (opt.projection) check(CVodeSetProjFn(mem.get(), projAdapter), "CVodeSetProjFn");
}

void CvodeIntegrator::Impl::setUpLinearSolver() {
  if (opt.linear_solver == LinearSolverKind::Dense) {
    // dense: CVODE's difference quotient unless the problem has a Jacobian
    A.reset(checkPtr(SUNDenseMatrix(n, n, ctx.get()), "SUNDenseMatrix"));
    LS.reset(checkPtr(SUNLinSol_Dense(y.get(), A.get(), ctx.get()), "SUNLinSol_Dense"));
    check(CVodeSetLinearSolver(mem.get(), LS.get(), A.get()), "CVodeSetLinearSolver",
          Flags::LinearSolver);
    if (problem.hasJacobian()) {
      check(CVodeSetJacFn(mem.get(), denseJacAdapter), "CVodeSetJacFn", Flags::LinearSolver);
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
        Flags::LinearSolver);
  check(CVodeSetJacFn(mem.get(), sparseJacAdapter), "CVodeSetJacFn", Flags::LinearSolver);
}

void CvodeIntegrator::Impl::check(int flag, const char* function, Flags family) const {
  if (flag >= 0) return;
  std::string msg = std::string(function) + ": " + flagName(flag, family);
  if (log.error[0] != '\0') msg += ": " + std::string(log.error);
  throw NumericalError(msg);
}

template <class T>
T* CvodeIntegrator::Impl::checkPtr(T* p, const char* function) const {
  if (p == nullptr) {
    std::string msg = std::string(function) + ": returned NULL (out of memory or bad input)";
    if (log.error[0] != '\0') msg += ": " + std::string(log.error);
    throw NumericalError(msg);
  }
  return p;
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
  if (counters_stale) return s;
  if (LS) {
    check(CVodeGetNumLinRhsEvals(m, &s.rhs_evals_jac), "CVodeGetNumLinRhsEvals",
          Flags::LinearSolver);
    check(CVodeGetNumJacEvals(m, &s.jac_evals), "CVodeGetNumJacEvals", Flags::LinearSolver);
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
  if (!std::isfinite(t0)) throw InputError("CvodeIntegrator::reset: t0 must be finite");
  // fold the finished run into the totals: CVodeReInit zeroes CVODE's counters
  s.base += s.runStats();
  s.log.clear();
  std::copy(y0, y0 + s.n, data(s.y.get()));
  s.check(CVodeReInit(s.mem.get(), t0, s.y.get()), "CVodeReInit");
  if (s.nroots > 0) {
    s.check(CVodeRootInit(s.mem.get(), s.nroots, Impl::rootAdapter), "CVodeRootInit");
    std::fill(s.root_flags.begin(), s.root_flags.end(), 0);
  }
  // CVodeReInit keeps a stop time: remove it before the next step
  s.clear_stop_pending = s.stop_set;
  s.stop_set = false;
  s.counters_stale = s.started;
  s.started = true;
  s.t_last = t0;
}

void CvodeIntegrator::setStopTime(double tstop) {
  Impl& s = *impl_;
  if (std::isnan(tstop)) throw InputError("CvodeIntegrator::setStopTime: tstop is NaN");
  if (std::isinf(tstop)) {
    s.clear_stop_pending = s.clear_stop_pending || s.stop_set;
    s.stop_set = false;
    return;
  }
  // a stop time behind the internal solution is an input error, not a solver failure
  long nst = 0;
  s.check(CVodeGetNumSteps(s.mem.get(), &nst), "CVodeGetNumSteps");
  if (s.started && nst > 0) {
    sunrealtype tcur = 0.0, hlast = 0.0;
    s.check(CVodeGetCurrentTime(s.mem.get(), &tcur), "CVodeGetCurrentTime");
    s.check(CVodeGetLastStep(s.mem.get(), &hlast), "CVodeGetLastStep");
    detail::requireStopTimeAhead("CvodeIntegrator", tstop, tcur, hlast);
  }
  s.log.clear();
  s.check(CVodeSetStopTime(s.mem.get(), tstop), "CVodeSetStopTime");
  s.stop_set = true;
  s.clear_stop_pending = false;
}

AdvanceStatus CvodeIntegrator::advance(double tout, double* y, double* t_reached) {
  Impl& s = *impl_;
  if (!s.started) throw InputError("CvodeIntegrator::advance: call reset() first");
  if (!std::isfinite(tout)) throw InputError("CvodeIntegrator::advance: tout must be finite");
  std::fill(s.root_flags.begin(), s.root_flags.end(), 0);

  // nothing to integrate: y already holds the state at t_last
  if (tout == s.t_last) {
    std::copy(data(s.y.get()), data(s.y.get()) + s.n, y);
    *t_reached = s.t_last;
    return AdvanceStatus::ReachedTime;
  }
  s.log.clear();
  if (s.clear_stop_pending) {
    s.check(sundials_compat::clearStopTime(s.mem.get(), tout > s.t_last ? 1.0 : -1.0),
            "CVodeClearStopTime");
    s.clear_stop_pending = false;
  }

  // integrate; callbacks keep their exceptions in s.guard
  s.guard.clear();
  sunrealtype tret = s.t_last;
  const int flag = CVode(s.mem.get(), tout, s.y.get(), &tret, CV_NORMAL);
  if (s.counters_stale) {
    long nst = 0;
    CVodeGetNumSteps(s.mem.get(), &nst);
    s.counters_stale = nst == 0 && flag == CV_ILL_INPUT;
  }
  s.t_last = tret;
  s.guard.rethrowPending();
  // CV_ILL_INPUT: a stop time behind tout, zero error weights (atol = 0 at y_i = 0) and the like
  if (flag < 0) {
    detail::throwSolveFailure("CVode", flagName(flag, Flags::Cvode), tret, s.log.error, s.guard,
                              flag == CV_ILL_INPUT);
  }

  // output
  std::copy(data(s.y.get()), data(s.y.get()) + s.n, y);
  *t_reached = tret;
  if (flag == CV_ROOT_RETURN) {
    s.check(CVodeGetRootInfo(s.mem.get(), s.root_flags.data()), "CVodeGetRootInfo");
    return AdvanceStatus::RootFound;
  }
  if (flag == CV_TSTOP_RETURN) s.stop_set = false;  // CVODE disables a stop time once reached
  return AdvanceStatus::ReachedTime;
}

void CvodeIntegrator::rootInfo(int* flags) const {
  std::copy(impl_->root_flags.begin(), impl_->root_flags.end(), flags);
}

IntegratorStats CvodeIntegrator::stats() const {
  IntegratorStats s = impl_->base;
  s += impl_->runStats();
  if (impl_->fd) s.rhs_evals_jac += impl_->fd->rhsEvals();
  return s;
}

const IntegratorOptions& CvodeIntegrator::options() const { return impl_->opt; }

}  // namespace rnsim
