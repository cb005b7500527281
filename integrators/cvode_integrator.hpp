#pragma once
/// \file cvode_integrator.hpp
/// Integrator over SUNDIALS CVODE (Hindmarsh et al., ACM TOMS 31(3), 2005): variable-order,
/// variable-step Adams-Moulton (non-stiff) or BDF (stiff) with
///   - Newton iteration on a dense matrix (SUNLinSol_Dense, difference-quotient Jacobian unless the
///     problem has one) or on a CSC sparse matrix (SUNLinSol_KLU, Jacobian analytic or by coloured
///     finite differences over the declared pattern), or fixed-point iteration;
///   - root finding (CVodeRootInit), stop times (CVodeSetStopTime) and projection onto a constraint
///     manifold (CVodeSetProjFn, BDF only).
/// Every SUNDIALS object is owned by RAII; every SUNDIALS call is checked and a failure is thrown
/// as NumericalError naming the function, the CVODE return flag and CVODE's message (which is
/// never printed to stderr). SUNDIALS headers stay out of this header.
#include <memory>
#include <vector>

#include "integrators/fd_jacobian.hpp"  // detail::CscPattern, ColouredFdJacobian (KLU)
#include "integrators/integrator.hpp"
#include "integrators/ode_problem.hpp"

namespace rnsim {

/// CVODE behind the Integrator interface. Construction creates and configures every SUNDIALS object
/// (with a zero initial state); reset() supplies the initial condition through CVodeReInit.
class CvodeIntegrator final : public Integrator {
 public:
  /// Validates options (checkOptions, InputError) and sets CVODE up for problem, which must outlive
  /// the integrator.
  CvodeIntegrator(OdeProblem& problem, const IntegratorOptions& options);
  ~CvodeIntegrator() override;
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  void reset(double t0, const double* y0) override;
  void setStopTime(double tstop) override;
  void setHorizon(double t) override;
  /// Only with options.roots_at_outputs false (std::logic_error otherwise): each CV_ONE_STEP call
  /// that returns a step's end tn (CV_SUCCESS, y = y_n, at the step's end or, after a root inside
  /// the step, once the rest of it was searched) or the stop time (CV_TSTOP_RETURN) reports it.
  void setStepObserver(StepObserver* observer) override;
  AdvanceStatus advance(double tout, double* y, double* t_reached) override;
  void rootInfo(int* flags) const override;
  IntegratorStats stats() const override;
  const IntegratorOptions& options() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rnsim
