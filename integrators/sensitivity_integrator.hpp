#pragma once
/// \file sensitivity_integrator.hpp
/// Forward sensitivities with SUNDIALS CVODES: y' = f(t, y; p) together with S = dy/dp,
///   S_i' = (df/dy) S_i + df/dp_i,   i = 0 .. np-1,
/// from t0 to t1 in one call, with the staggered corrector. The problem computes every S_i' at once, so
/// it can form df/dy once per call (n directional derivatives) and apply it to all np columns.
///
/// \code
///   SensitivityIntegrator integ(problem, options);          // Adams or BDF, fixed point or Newton
///   integ.integrate(0.0, 1.0, y.data(), S.data());          // y (n), S (n x np, column-major) in/out
/// \endcode
#include <memory>

#include "integrators/integrator.hpp"

namespace rnsim {

/// An ODE with parameters whose forward sensitivities are wanted.
class SensitivityProblem {
 public:
  virtual ~SensitivityProblem();
  virtual int size() const = 0;           ///< n
  virtual int numParameters() const = 0;  ///< np
  /// y' = f(t, y). Returns 0, > 0 for a recoverable failure, < 0 for a fatal one; may throw.
  virtual int rhs(double t, const double* y, double* ydot) = 0;
  /// Sdot[i] = (df/dy)(t, y) S[i] + df/dp_i(t, y) for every i < np (each of length n); ydot is
  /// f(t, y). Same return convention.
  virtual int sensitivityRhs(double t, const double* y, const double* ydot, const double* const* S,
                             double* const* Sdot) = 0;
};

class SensitivityIntegrator {
 public:
  /// options: method adams or bdf; nonlinear fixedpoint or newton (dense, difference-quotient
  /// Jacobian); rtol, atol (also the sensitivities' tolerances), max_steps, max_step,
  /// initial_step, max_order, max_wall_seconds, nonlinear_convergence_coef. InputError for others.
  /// sensitivity_error_control: the sensitivities in the error test too (CVodeSetSensErrCon),
  /// with the state's tolerances. Off, they follow the steps the state chooses: the choice when
  /// sensitivityRhs holds difference quotients, whose rounding noise (about 1e-8 relative) no error
  /// test at tight tolerances passes (the steps collapse).
  SensitivityIntegrator(SensitivityProblem& problem, const IntegratorOptions& options,
                        bool sensitivity_error_control = false);
  ~SensitivityIntegrator();
  SensitivityIntegrator(const SensitivityIntegrator&) = delete;
  SensitivityIntegrator& operator=(const SensitivityIntegrator&) = delete;

  /// Integrates from t0 to t1 (stops exactly at t1): y (n) and S (n x np, column-major) hold the
  /// start values on entry and the values at t1 on return. NumericalError when CVODES fails;
  /// rethrows the problem's exceptions. With ns samples at the times ts (ascending, strictly
  /// between t0 and t1), y and S there go to ys (n x ns) and Ss (n x np per sample), interpolated
  /// by CVODES (CVodeGetSens) on the way, without restarting.
  void integrate(double t0, double t1, double* y, double* S, int ns = 0, const double* ts = nullptr,
                 double* ys = nullptr, double* Ss = nullptr);

  /// The most internal steps one integrate() call may take (CVodeSetMaxNumSteps): past them it
  /// throws NumericalError (CV_TOO_MUCH_WORK).
  void setMaxSteps(long max_steps);

  /// The tolerances of the next integrate() calls, the state's and the sensitivities' (rtol > 0,
  /// atol >= 0; InputError otherwise).
  void setTolerances(double rtol, double atol);

  /// Totals over every integrate() call: steps, rhs_evals (f calls by the solver), error test
  /// failures, nonlinear iterations and failures (the state's and the sensitivities' together).
  IntegratorStats stats() const;
  /// sensitivityRhs calls, over every integrate() call.
  long sensitivityRhsCalls() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rnsim
