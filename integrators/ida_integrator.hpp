#pragma once
/// \file ida_integrator.hpp
/// Integrator over SUNDIALS IDA (Hindmarsh et al., ACM TOMS 31(3), 2005): variable-order (1..5),
/// variable-step BDF for implicit differential-algebraic problems F(t, y, y') = 0 (DaeProblem),
/// Newton iteration on a dense matrix J = dF/dy + c_j dF/dy': the problem's (DaeProblem::jacobian,
/// factored by the problem when it hasNewtonSolver) or IDA's difference quotients and dense LU.
/// The initial y' comes from DaeProblem::consistentDerivative (no IDACalcIC); stop times as for
/// CVODE; no root finding. Every SUNDIALS object is owned by RAII and every call checked: a failure
/// is a NumericalError naming the function, IDA's return flag and its message (never printed).
/// Statistics: rhs_evals counts residual evaluations by the integrator proper, rhs_evals_jac those
/// of the difference-quotient Jacobian (none with the problem's Jacobian).
#include <memory>

#include "integrators/dae_problem.hpp"
#include "integrators/integrator.hpp"

namespace rnsim {

class IdaIntegrator final : public Integrator {
 public:
  /// Validates options (checkOptions(DaeProblem), InputError) and sets IDA up for problem, which
  /// must outlive the integrator.
  IdaIntegrator(DaeProblem& problem, const IntegratorOptions& options);
  ~IdaIntegrator() override;
  IdaIntegrator(const IdaIntegrator&) = delete;
  IdaIntegrator& operator=(const IdaIntegrator&) = delete;

  /// Restarts at (t0, y0) with y'(t0) from the problem's consistentDerivative.
  void reset(double t0, const double* y0) override;
  void setStopTime(double tstop) override;
  AdvanceStatus advance(double tout, double* y, double* t_reached) override;
  /// No root functions: nothing to write.
  void rootInfo(int*) const override {}
  IntegratorStats stats() const override;
  const IntegratorOptions& options() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rnsim
