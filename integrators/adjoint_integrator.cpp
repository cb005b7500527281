#include "integrators/adjoint_integrator.hpp"

#include <algorithm>
#include <cmath>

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

AdjointProblem::~AdjointProblem() = default;

namespace {

using namespace sundials_raii;
using detail::FlagFamily;

struct CvodeFree {
  void operator()(void* mem) const noexcept { CVodeFree(&mem); }
};

double* data(N_Vector v) { return N_VGetArrayPointer(v); }

}  // namespace

struct AdjointIntegrator::Impl {
  Impl(AdjointProblem& p, int m, const IntegratorOptions& o, double backward_factor, long checkpoint_steps);

  static int rhsAdapter(sunrealtype t, N_Vector y, N_Vector ydot, void* ud) noexcept {
    auto* s = static_cast<Impl*>(ud);
    return s->guard.run("rhs", t, [&] { return s->problem.rhs(t, data(y), data(ydot)); });
  }
  static int adjointAdapter(sunrealtype t, N_Vector y, N_Vector yB, N_Vector yBdot, void* ud) noexcept {
    auto* s = static_cast<Impl*>(ud);
    ++s->adjoint_calls;
    return s->guard.run("adjoint rhs", t,
                        [&] { return s->problem.adjointRhs(t, data(y), s->m, data(yB), data(yBdot)); });
  }
  static int quadratureAdapter(sunrealtype t, N_Vector y, N_Vector yB, N_Vector qBdot, void* ud) noexcept {
    auto* s = static_cast<Impl*>(ud);
    return s->guard.run("quadrature rhs", t,
                        [&] { return s->problem.quadratureRhs(t, data(y), s->m, data(yB), data(qBdot)); });
  }

  void check(int flag, const char* function, FlagFamily family = FlagFamily::Solver) const {
    if (flag < 0) detail::checkFlag(detail::kCvodeApi, flag, function, family, log);
  }
  template <class T>
  T* checkPtr(T* p, const char* function) const {
    return detail::checkPtr(p, function, log);
  }
  [[noreturn]] void fail(const char* solve, int flag, double t) {
    guard.rethrowPending();
    detail::throwSolveFailure(solve, detail::flagName(detail::kCvodeApi, flag, FlagFamily::Solver), t, log.error,
                              guard, flag == CV_ILL_INPUT);
  }
  void setupBackward(double t1);

  AdjointProblem& problem;
  IntegratorOptions opt;
  int n, np, m;
  double backward_factor;
  sundials_compat::MessageLog log;
  detail::CallbackGuard guard;
  ContextPtr ctx;
  VectorPtr y, yB, qB;
  std::unique_ptr<void, CvodeFree> mem;
  MatrixPtr A, AB;
  LinSolPtr LS, LSB;
  NonlinSolPtr NLS, NLSB;
  int which = -1;  // the backward problem, once created
  double t0 = 0.0, t1 = 0.0;  // the last forward run's
  bool forward_done = false;  // a forward run that backward() has not used yet
  long adjoint_calls = 0;
  bool started = false;
};

AdjointIntegrator::Impl::Impl(AdjointProblem& p, int m_, const IntegratorOptions& o, double backward_factor_,
                              long checkpoint_steps)
    : problem(p),
      opt(o),
      n(p.size()),
      np(p.numParameters()),
      m(m_),
      backward_factor(backward_factor_),
      guard(o.max_wall_seconds) {
  if (opt.method != Method::Adams && opt.method != Method::BDF)
    throw InputError("AdjointIntegrator: integrator must be adams or bdf (CVODES), got " + toString(opt.method));
  if (n < 1 || np < 1 || m < 1)
    throw InputError("AdjointIntegrator: needs at least one state, one parameter and one adjoint vector");
  if (!(opt.rtol > 0.0) || !(opt.atol >= 0.0)) throw InputError("AdjointIntegrator: rtol must be > 0 and atol >= 0");
  if (checkpoint_steps < 1) throw InputError("AdjointIntegrator: checkpoint_steps must be >= 1");
  if (!(backward_factor > 0.0)) throw InputError("AdjointIntegrator: backward_factor must be > 0");
  SUNContext c = nullptr;
  check(sundials_compat::createContext(&c), "SUNContext_Create", FlagFamily::Other);
  ctx.reset(c);
  y.reset(checkPtr(N_VNew_Serial(n, ctx.get()), "N_VNew_Serial"));
  yB.reset(checkPtr(N_VNew_Serial(static_cast<sunindextype>(n) * m, ctx.get()), "N_VNew_Serial"));
  qB.reset(checkPtr(N_VNew_Serial(static_cast<sunindextype>(m) * np, ctx.get()), "N_VNew_Serial"));
  if (opt.fast_vector_kernels) {
    detail::installSerialKernels(y.get());
    detail::installSerialKernels(yB.get());
    detail::installSerialKernels(qB.get());
  }
  N_VConst(0.0, y.get());
  N_VConst(0.0, yB.get());
  N_VConst(0.0, qB.get());
  detail::createCvodes(*this, rhsAdapter, this);
  // the forward solution at every step, interpolated with the method's polynomials (cubic
  // Hermite between Adams' long high-order steps would limit the adjoint to about 1e-7)
  check(CVodeAdjInit(mem.get(), checkpoint_steps, CV_POLYNOMIAL), "CVodeAdjInit");
}

// the backward problem at its first use (CVodeInitB needs the forward run's end)
void AdjointIntegrator::Impl::setupBackward(double t1) {
  void* cm = mem.get();
  if (which >= 0) {
    check(CVodeReInitB(cm, which, t1, yB.get()), "CVodeReInitB");
    check(CVodeQuadReInitB(cm, which, qB.get()), "CVodeQuadReInitB");
    return;
  }
  const int lmm = opt.method == Method::BDF ? CV_BDF : CV_ADAMS;
  check(CVodeCreateB(cm, lmm, &which), "CVodeCreateB");
  check(CVodeInitB(cm, which, adjointAdapter, t1, yB.get()), "CVodeInitB");
  check(CVodeSetUserDataB(cm, which, this), "CVodeSetUserDataB");
  check(CVodeSStolerancesB(cm, which, backward_factor * opt.rtol, backward_factor * opt.atol), "CVodeSStolerancesB");
  check(CVodeSetMaxNumStepsB(cm, which, opt.max_steps), "CVodeSetMaxNumStepsB");
  if (opt.max_step > 0.0) check(CVodeSetMaxStepB(cm, which, opt.max_step), "CVodeSetMaxStepB");
  if (opt.max_order > 0) check(CVodeSetMaxOrdB(cm, which, opt.max_order), "CVodeSetMaxOrdB");
  if (opt.nonlinear == NonlinearSolverKind::Newton) {
    const sunindextype nb = static_cast<sunindextype>(n) * m;
    AB.reset(checkPtr(SUNDenseMatrix(nb, nb, ctx.get()), "SUNDenseMatrix"));
    LSB.reset(checkPtr(SUNLinSol_Dense(yB.get(), AB.get(), ctx.get()), "SUNLinSol_Dense"));
    check(CVodeSetLinearSolverB(cm, which, LSB.get(), AB.get()), "CVodeSetLinearSolverB", FlagFamily::LinearSolver);
  } else {
    NLSB.reset(checkPtr(SUNNonlinSol_FixedPoint(yB.get(), 0, ctx.get()), "SUNNonlinSol_FixedPoint"));
    check(CVodeSetNonlinearSolverB(cm, which, NLSB.get()), "CVodeSetNonlinearSolverB");
  }
  // the quadratures follow the adjoint's steps (not in the error test)
  check(CVodeQuadInitB(cm, which, quadratureAdapter, qB.get()), "CVodeQuadInitB");
  check(CVodeSetQuadErrConB(cm, which, SUNFALSE), "CVodeSetQuadErrConB");
}

AdjointIntegrator::AdjointIntegrator(AdjointProblem& problem, int m, const IntegratorOptions& options,
                                     double backward_factor, long checkpoint_steps)
    : impl_(std::make_unique<Impl>(problem, m, options, backward_factor, checkpoint_steps)) {}

AdjointIntegrator::~AdjointIntegrator() = default;

void AdjointIntegrator::integrate(double t0, double t1, double* y, const double* L1, double* G) {
  forward(t0, t1, y);
  backward(L1, G);
}

void AdjointIntegrator::forward(double t0, double t1, double* y0, int ns, const double* ts, double* ys) {
  Impl& s = *impl_;
  if (!std::isfinite(t0) || !std::isfinite(t1) || !(t1 != t0))
    throw InputError("AdjointIntegrator::forward: t0 and t1 must be finite and differ");
  s.forward_done = false;
  std::copy(y0, y0 + s.n, data(s.y.get()));
  s.log.clear();
  s.guard.clear();
  s.check(CVodeReInit(s.mem.get(), t0, s.y.get()), "CVodeReInit");
  if (s.started) s.check(CVodeAdjReInit(s.mem.get()), "CVodeAdjReInit");
  s.check(CVodeSetStopTime(s.mem.get(), t1), "CVodeSetStopTime");
  s.started = true;
  sunrealtype t = t0;
  int ncheck = 0;
  for (int k = 0; k <= ns; ++k) {
    const double tout = k < ns ? ts[k] : t1;
    const int flag = CVodeF(s.mem.get(), tout, s.y.get(), &t, CV_NORMAL, &ncheck);
    s.guard.rethrowPending();
    if (flag < 0) s.fail("CVodeF", flag, t);
    if (k < ns) std::copy(data(s.y.get()), data(s.y.get()) + s.n, ys + static_cast<std::ptrdiff_t>(k) * s.n);
  }
  std::copy(data(s.y.get()), data(s.y.get()) + s.n, y0);
  s.t0 = t0;
  s.t1 = t1;
  s.forward_done = true;
}

void AdjointIntegrator::backward(const double* L1, double* G) {
  Impl& s = *impl_;
  if (!s.forward_done) throw InputError("AdjointIntegrator::backward: no forward run to go back along");
  s.forward_done = false;
  // backward from Lambda(t1) = L1, the quadratures from 0
  std::copy(L1, L1 + static_cast<std::ptrdiff_t>(s.n) * s.m, data(s.yB.get()));
  N_VConst(0.0, s.qB.get());
  s.guard.clear();
  s.log.clear();
  s.setupBackward(s.t1);
  const int flag = CVodeB(s.mem.get(), s.t0, CV_NORMAL);
  s.guard.rethrowPending();
  if (flag < 0) s.fail("CVodeB", flag, s.t0);
  sunrealtype t = s.t0;
  s.check(CVodeGetQuadB(s.mem.get(), s.which, &t, s.qB.get()), "CVodeGetQuadB");
  std::copy(data(s.qB.get()), data(s.qB.get()) + static_cast<std::ptrdiff_t>(s.m) * s.np, G);
}

void AdjointIntegrator::setTolerances(double rtol, double atol) {
  Impl& s = *impl_;
  if (!(rtol > 0.0) || !(atol >= 0.0)) throw InputError("AdjointIntegrator::setTolerances: rtol must be > 0 and atol >= 0");
  s.opt.rtol = rtol;
  s.opt.atol = atol;
  s.check(CVodeSStolerances(s.mem.get(), rtol, atol), "CVodeSStolerances");
  if (s.which >= 0)
    s.check(CVodeSStolerancesB(s.mem.get(), s.which, s.backward_factor * rtol, s.backward_factor * atol),
            "CVodeSStolerancesB");
}

void AdjointIntegrator::setMaxSteps(long max_steps) {
  Impl& s = *impl_;
  if (max_steps < 1) throw InputError("AdjointIntegrator::setMaxSteps: must be >= 1");
  s.opt.max_steps = max_steps;
  s.check(CVodeSetMaxNumSteps(s.mem.get(), max_steps), "CVodeSetMaxNumSteps");
  if (s.which >= 0) s.check(CVodeSetMaxNumStepsB(s.mem.get(), s.which, max_steps), "CVodeSetMaxNumStepsB");
}

long AdjointIntegrator::adjointRhsCalls() const { return impl_->adjoint_calls; }

long AdjointIntegrator::forwardSteps() const {
  long v = 0;
  if (impl_->started) impl_->check(CVodeGetNumSteps(impl_->mem.get(), &v), "CVodeGetNumSteps");
  return v;
}

long AdjointIntegrator::backwardSteps() const {
  long v = 0;
  if (impl_->which >= 0)
    impl_->check(CVodeGetNumSteps(CVodeGetAdjCVodeBmem(impl_->mem.get(), impl_->which), &v), "CVodeGetNumSteps");
  return v;
}

}  // namespace rnsim
