#include "integrators/sensitivity_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <cvodes/cvodes.h>
#include <cvodes/cvodes_ls.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "engine/error.hpp"
#include "integrators/callback_guard.hpp"
#include "integrators/cvodes_setup.hpp"
#include "integrators/serial_kernels.hpp"
#include "integrators/sundials_common.hpp"
#include "integrators/sundials_compat.hpp"
#include "integrators/sundials_raii.hpp"

namespace rnsim {

SensitivityProblem::~SensitivityProblem() = default;

namespace {

using namespace sundials_raii;
using detail::FlagFamily;

struct CvodeFree {
  void operator()(void* mem) const noexcept { CVodeFree(&mem); }
};

// N_VCloneVectorArray's array, destroyed with its count
struct VectorArray {
  N_Vector* v = nullptr;
  int count = 0;
  VectorArray() = default;
  VectorArray(const VectorArray&) = delete;
  VectorArray& operator=(const VectorArray&) = delete;
  ~VectorArray() {
    if (v != nullptr) N_VDestroyVectorArray(v, count);
  }
};

double* data(N_Vector v) { return N_VGetArrayPointer(v); }

// Fused operations on arrays of serial vectors, the np sensitivities': without them CVODES loops
// over the single kernels, one call per vector (the Nordsieck prediction alone makes q (q + 1) / 2
// of those loops per step, each of np calls; N_VScaleAddMultiVectorArray also mallocs per call).
// Each does the arithmetic of the single kernels (integrators/serial_kernels.cpp, the stock
// ones' results), vector by vector, so the results are the same bits.
// z may be x or y (the prediction adds in place): the same index is read before it is written, so
// the loops are vectorised without the runtime alias check that would send them to scalar code
#if defined(__GNUC__) && !defined(__clang__)
#define RNSIM_ELEMENTWISE _Pragma("GCC ivdep")
#else
#define RNSIM_ELEMENTWISE
#endif

int linearSumVectorArray(int nvec, sunrealtype a, N_Vector* X, sunrealtype b, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  const sunindextype n = NV_LENGTH_S(X[0]);
  // a == b and a == -b round as a (x +- y); the rest (b or a = 1 included) as a x + b y
  const int kind = a == b ? 0 : (a == -b ? 1 : 2);
  for (int k = 0; k < nvec; ++k) {
    const sunrealtype* x = NV_DATA_S(X[k]);
    const sunrealtype* y = NV_DATA_S(Y[k]);
    sunrealtype* z = NV_DATA_S(Z[k]);
    if (kind == 0) {
      RNSIM_ELEMENTWISE
      for (sunindextype i = 0; i < n; ++i) z[i] = a * (x[i] + y[i]);
    } else if (kind == 1) {
      RNSIM_ELEMENTWISE
      for (sunindextype i = 0; i < n; ++i) z[i] = a * (x[i] - y[i]);
    } else {
      RNSIM_ELEMENTWISE
      for (sunindextype i = 0; i < n; ++i) z[i] = a * x[i] + b * y[i];
    }
  }
  return 0;
}

int scaleVectorArray(int nvec, sunrealtype* c, N_Vector* X, N_Vector* Z) {
  if (nvec < 1) return -1;
  const sunindextype n = NV_LENGTH_S(X[0]);
  for (int k = 0; k < nvec; ++k) {
    const sunrealtype* x = NV_DATA_S(X[k]);
    sunrealtype* z = NV_DATA_S(Z[k]);
    const sunrealtype ck = c[k];
    RNSIM_ELEMENTWISE
    for (sunindextype i = 0; i < n; ++i) z[i] = ck * x[i];
  }
  return 0;
}

int constVectorArray(int nvec, sunrealtype c, N_Vector* Z) {
  if (nvec < 1) return -1;
  const sunindextype n = NV_LENGTH_S(Z[0]);
  for (int k = 0; k < nvec; ++k) {
    sunrealtype* z = NV_DATA_S(Z[k]);
    for (sunindextype i = 0; i < n; ++i) z[i] = c;
  }
  return 0;
}

// sqrt(sum (x w)^2 / n) per vector, summed in index order
int wrmsNormVectorArray(int nvec, N_Vector* X, N_Vector* W, sunrealtype* norms) {
  if (nvec < 1) return -1;
  const sunindextype n = NV_LENGTH_S(X[0]);
  for (int k = 0; k < nvec; ++k) {
    const sunrealtype* x = NV_DATA_S(X[k]);
    const sunrealtype* w = NV_DATA_S(W[k]);
    sunrealtype sum = 0.0;
    for (sunindextype i = 0; i < n; ++i) {
      const sunrealtype p = x[i] * w[i];
      sum += p * p;
    }
    norms[k] = std::sqrt(sum / static_cast<sunrealtype>(n));
  }
  return 0;
}

// Z[j][k] = a_j X[k] + Y[j][k] (the single kernel's a x + y; for a = +-1 its a (x +- y) special
// case is the same bits: round to nearest is symmetric)
int scaleAddMultiVectorArray(int nvec, int nsum, sunrealtype* a, N_Vector* X, N_Vector** Y, N_Vector** Z) {
  if (nvec < 1 || nsum < 1) return -1;
  const sunindextype n = NV_LENGTH_S(X[0]);
  for (int k = 0; k < nvec; ++k) {
    const sunrealtype* x = NV_DATA_S(X[k]);
    for (int j = 0; j < nsum; ++j) {
      const sunrealtype* y = NV_DATA_S(Y[j][k]);
      sunrealtype* z = NV_DATA_S(Z[j][k]);
      const sunrealtype aj = a[j];
      RNSIM_ELEMENTWISE
      for (sunindextype i = 0; i < n; ++i) z[i] = aj * x[i] + y[i];
    }
  }
  return 0;
}

void installArrayKernels(N_Vector v) {
  N_Vector_Ops o = v->ops;
  o->nvlinearsumvectorarray = linearSumVectorArray;
  o->nvscalevectorarray = scaleVectorArray;
  o->nvconstvectorarray = constVectorArray;
  o->nvwrmsnormvectorarray = wrmsNormVectorArray;
  o->nvscaleaddmultivectorarray = scaleAddMultiVectorArray;
}

}  // namespace

struct SensitivityIntegrator::Impl {
  Impl(SensitivityProblem& p, const IntegratorOptions& o, bool sens_error_control);

  static int rhsAdapter(sunrealtype t, N_Vector y, N_Vector ydot, void* ud) noexcept {
    auto* s = static_cast<Impl*>(ud);
    return s->guard.run("rhs", t, [&] { return s->problem.rhs(t, data(y), data(ydot)); });
  }
  static int sensAdapter(int ns, sunrealtype t, N_Vector y, N_Vector ydot, N_Vector* yS, N_Vector* ySdot,
                         void* ud, N_Vector, N_Vector) noexcept {
    auto* s = static_cast<Impl*>(ud);
    return s->guard.run("sensitivity rhs", t, [&] {
      for (int i = 0; i < ns; ++i) {
        s->s_in[static_cast<std::size_t>(i)] = data(yS[i]);
        s->s_out[static_cast<std::size_t>(i)] = data(ySdot[i]);
      }
      ++s->sens_calls;
      return s->problem.sensitivityRhs(t, data(y), data(ydot), s->s_in.data(), s->s_out.data());
    });
  }

  void check(int flag, const char* function, FlagFamily family = FlagFamily::Solver) const {
    if (flag < 0) detail::checkFlag(detail::kCvodeApi, flag, function, family, log);
  }
  template <class T>
  T* checkPtr(T* p, const char* function) const {
    return detail::checkPtr(p, function, log);
  }
  IntegratorStats runStats() const;

  SensitivityProblem& problem;
  IntegratorOptions opt;
  int n, np;
  sundials_compat::MessageLog log;
  detail::CallbackGuard guard;
  ContextPtr ctx;
  VectorPtr y;
  VectorArray yS;
  std::unique_ptr<void, CvodeFree> mem;
  MatrixPtr A;
  LinSolPtr LS;
  NonlinSolPtr NLS, NLS_sens;
  std::vector<const double*> s_in;
  std::vector<double*> s_out;
  std::vector<double> abstol;  // the sensitivities' atol, one per parameter
  IntegratorStats totals;
  long sens_calls = 0;
  bool started = false;
};

SensitivityIntegrator::Impl::Impl(SensitivityProblem& p, const IntegratorOptions& o, bool sens_error_control)
    : problem(p), opt(o), n(p.size()), np(p.numParameters()), guard(o.max_wall_seconds) {
  if (opt.method != Method::Adams && opt.method != Method::BDF)
    throw InputError("SensitivityIntegrator: integrator must be adams or bdf (CVODES), got " + toString(opt.method));
  if (n < 1 || np < 1) throw InputError("SensitivityIntegrator: needs at least one state and one parameter");
  if (!(opt.rtol > 0.0) || !(opt.atol >= 0.0))
    throw InputError("SensitivityIntegrator: rtol must be > 0 and atol >= 0");
  s_in.assign(static_cast<std::size_t>(np), nullptr);
  s_out.assign(static_cast<std::size_t>(np), nullptr);
  SUNContext c = nullptr;
  check(sundials_compat::createContext(&c), "SUNContext_Create", FlagFamily::Other);
  ctx.reset(c);
  y.reset(checkPtr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
  if (opt.fast_vector_kernels && detail::installSerialKernels(y.get())) installArrayKernels(y.get());
  N_VConst(0.0, y.get());
  yS.v = checkPtr(N_VCloneVectorArray(np, y.get()), "N_VCloneVectorArray");
  yS.count = np;
  for (int i = 0; i < np; ++i) N_VConst(0.0, yS.v[i]);
  detail::createCvodes(*this, rhsAdapter, this);
  // sensitivities: staggered corrector (the state's converges first, then all sensitivities),
  // their tolerances the state's (used by the corrector's convergence test, and by the error test
  // when sens_error_control)
  check(CVodeSensInit(mem.get(), np, CV_STAGGERED, sensAdapter, yS.v), "CVodeSensInit");
  abstol.assign(static_cast<std::size_t>(np), opt.atol);
  check(CVodeSensSStolerances(mem.get(), opt.rtol, abstol.data()), "CVodeSensSStolerances");
  check(CVodeSetSensErrCon(mem.get(), sens_error_control ? SUNTRUE : SUNFALSE), "CVodeSetSensErrCon");
  if (opt.nonlinear == NonlinearSolverKind::FixedPoint) {
    // the sensitivities' own fixed-point solver (else CVODES would build a Newton one)
    NLS_sens.reset(checkPtr(SUNNonlinSol_FixedPointSens(np, y.get(), 0, ctx.get()), "SUNNonlinSol_FixedPointSens"));
    check(CVodeSetNonlinearSolverSensStg(mem.get(), NLS_sens.get()), "CVodeSetNonlinearSolverSensStg");
  }
}

IntegratorStats SensitivityIntegrator::Impl::runStats() const {
  IntegratorStats s;
  if (!started) return s;
  void* m = mem.get();
  long v = 0;
  check(CVodeGetNumSteps(m, &s.steps), "CVodeGetNumSteps");
  check(CVodeGetNumRhsEvals(m, &s.rhs_evals), "CVodeGetNumRhsEvals");
  check(CVodeGetNumErrTestFails(m, &s.err_test_fails), "CVodeGetNumErrTestFails");
  check(CVodeGetNumNonlinSolvIters(m, &s.nonlin_iters), "CVodeGetNumNonlinSolvIters");
  check(CVodeGetNumNonlinSolvConvFails(m, &s.nonlin_conv_fails), "CVodeGetNumNonlinSolvConvFails");
  check(CVodeGetSensNumNonlinSolvIters(m, &v), "CVodeGetSensNumNonlinSolvIters");
  s.nonlin_iters += v;
  check(CVodeGetSensNumNonlinSolvConvFails(m, &v), "CVodeGetSensNumNonlinSolvConvFails");
  s.nonlin_conv_fails += v;
  check(CVodeGetLastStep(m, &s.last_step), "CVodeGetLastStep");
  check(CVodeGetCurrentTime(m, &s.current_time), "CVodeGetCurrentTime");
  if (LS) {
    check(CVodeGetNumLinRhsEvals(m, &s.rhs_evals_jac), "CVodeGetNumLinRhsEvals", FlagFamily::LinearSolver);
    check(CVodeGetNumJacEvals(m, &s.jac_evals), "CVodeGetNumJacEvals", FlagFamily::LinearSolver);
    check(CVodeGetNumLinSolvSetups(m, &s.lin_setups), "CVodeGetNumLinSolvSetups");
  }
  return s;
}

SensitivityIntegrator::SensitivityIntegrator(SensitivityProblem& problem, const IntegratorOptions& options,
                                             bool sensitivity_error_control)
    : impl_(std::make_unique<Impl>(problem, options, sensitivity_error_control)) {}

SensitivityIntegrator::~SensitivityIntegrator() = default;

void SensitivityIntegrator::integrate(double t0, double t1, double* y0, double* S, int ns, const double* ts,
                                      double* ys, double* Ss) {
  Impl& s = *impl_;
  if (!std::isfinite(t0) || !std::isfinite(t1) || !(t1 != t0))
    throw InputError("SensitivityIntegrator::integrate: t0 and t1 must be finite and differ");
  // the counters of the last run, before CVodeReInit zeroes them
  s.totals += s.runStats();
  std::copy(y0, y0 + s.n, data(s.y.get()));
  for (int i = 0; i < s.np; ++i)
    std::copy(S + static_cast<std::ptrdiff_t>(i) * s.n, S + static_cast<std::ptrdiff_t>(i + 1) * s.n, data(s.yS.v[i]));
  s.log.clear();
  s.guard.clear();
  s.check(CVodeReInit(s.mem.get(), t0, s.y.get()), "CVodeReInit");
  s.check(CVodeSensReInit(s.mem.get(), CV_STAGGERED, s.yS.v), "CVodeSensReInit");
  s.check(CVodeSetStopTime(s.mem.get(), t1), "CVodeSetStopTime");
  s.started = true;
  sunrealtype t = t0;
  const std::ptrdiff_t n = s.n;
  for (int k = 0; k <= ns; ++k) {
    const double tout = k < ns ? ts[k] : t1;
    const int flag = CVode(s.mem.get(), tout, s.y.get(), &t, CV_NORMAL);
    s.guard.rethrowPending();
    if (flag < 0)
      detail::throwSolveFailure("CVode (sensitivities)", detail::flagName(detail::kCvodeApi, flag, FlagFamily::Solver),
                                t, s.log.error, s.guard, flag == CV_ILL_INPUT);
    s.check(CVodeGetSens(s.mem.get(), &t, s.yS.v), "CVodeGetSens");
    if (k == ns) break;
    std::copy(data(s.y.get()), data(s.y.get()) + n, ys + k * n);
    for (int i = 0; i < s.np; ++i)
      std::copy(data(s.yS.v[i]), data(s.yS.v[i]) + n, Ss + (static_cast<std::ptrdiff_t>(k) * s.np + i) * n);
  }
  std::copy(data(s.y.get()), data(s.y.get()) + s.n, y0);
  for (int i = 0; i < s.np; ++i)
    std::copy(data(s.yS.v[i]), data(s.yS.v[i]) + s.n, S + static_cast<std::ptrdiff_t>(i) * s.n);
}

IntegratorStats SensitivityIntegrator::stats() const {
  IntegratorStats s = impl_->totals;
  s += impl_->runStats();
  return s;
}

void SensitivityIntegrator::setMaxSteps(long max_steps) {
  if (max_steps < 1) throw InputError("SensitivityIntegrator::setMaxSteps: must be >= 1");
  impl_->check(CVodeSetMaxNumSteps(impl_->mem.get(), max_steps), "CVodeSetMaxNumSteps");
}

void SensitivityIntegrator::setTolerances(double rtol, double atol) {
  Impl& s = *impl_;
  if (!(rtol > 0.0) || !(atol >= 0.0)) throw InputError("SensitivityIntegrator::setTolerances: rtol must be > 0 and atol >= 0");
  s.opt.rtol = rtol;
  s.opt.atol = atol;
  std::fill(s.abstol.begin(), s.abstol.end(), atol);
  s.check(CVodeSStolerances(s.mem.get(), rtol, atol), "CVodeSStolerances");
  s.check(CVodeSensSStolerances(s.mem.get(), rtol, s.abstol.data()), "CVodeSensSStolerances");
}

long SensitivityIntegrator::sensitivityRhsCalls() const { return impl_->sens_calls; }

}  // namespace rnsim
