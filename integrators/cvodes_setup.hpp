#pragma once
/// \file cvodes_setup.hpp
/// The CVODES forward problem both sensitivity wrappers start from (SensitivityIntegrator,
/// AdjointIntegrator; private to integrators/, include from .cpp files only): the solver memory,
/// its error handler, the state's right-hand side, tolerances and optional inputs, and its
/// corrector (dense Newton with a difference-quotient Jacobian, or fixed point).
#include <cvodes/cvodes.h>
#include <cvodes/cvodes_ls.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "integrators/integrator.hpp"
#include "integrators/sundials_common.hpp"
#include "integrators/sundials_compat.hpp"

namespace rnsim::detail {

/// s: the wrapper's Impl, with members opt, n, ctx, y, mem, log, A, LS, NLS and check / checkPtr.
template <class Impl>
void createCvodes(Impl& s, CVRhsFn rhs, void* user_data) {
  const IntegratorOptions& opt = s.opt;
  s.mem.reset(s.checkPtr(CVodeCreate(opt.method == Method::BDF ? CV_BDF : CV_ADAMS, s.ctx.get()), "CVodeCreate"));
  void* mem = s.mem.get();
  s.check(sundials_compat::installErrorHandler(s.ctx.get(), mem, &s.log), "sundials_compat::installErrorHandler");
  s.check(CVodeInit(mem, rhs, 0.0, s.y.get()), "CVodeInit");
  s.check(CVodeSetUserData(mem, user_data), "CVodeSetUserData");
  s.check(CVodeSStolerances(mem, opt.rtol, opt.atol), "CVodeSStolerances");
  s.check(CVodeSetMaxNumSteps(mem, opt.max_steps), "CVodeSetMaxNumSteps");
  if (opt.max_step > 0.0) s.check(CVodeSetMaxStep(mem, opt.max_step), "CVodeSetMaxStep");
  if (opt.initial_step > 0.0) s.check(CVodeSetInitStep(mem, opt.initial_step), "CVodeSetInitStep");
  if (opt.max_order > 0) s.check(CVodeSetMaxOrd(mem, opt.max_order), "CVodeSetMaxOrd");
  s.check(CVodeSetNonlinConvCoef(mem, effectiveNonlinearConvergenceCoef(opt)), "CVodeSetNonlinConvCoef");
  // the state's corrector
  if (opt.nonlinear == NonlinearSolverKind::Newton) {
    s.A.reset(s.checkPtr(SUNDenseMatrix(s.n, s.n, s.ctx.get()), "SUNDenseMatrix"));
    s.LS.reset(s.checkPtr(SUNLinSol_Dense(s.y.get(), s.A.get(), s.ctx.get()), "SUNLinSol_Dense"));
    s.check(CVodeSetLinearSolver(mem, s.LS.get(), s.A.get()), "CVodeSetLinearSolver", FlagFamily::LinearSolver);
  } else {
    s.NLS.reset(s.checkPtr(SUNNonlinSol_FixedPoint(s.y.get(), 0, s.ctx.get()), "SUNNonlinSol_FixedPoint"));
    s.check(CVodeSetNonlinearSolver(mem, s.NLS.get()), "CVodeSetNonlinearSolver");
  }
}

}  // namespace rnsim::detail
