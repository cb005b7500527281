#pragma once
/// \file fixed_step_integrator.hpp
/// Explicit fixed-step Runge-Kutta methods behind the Integrator interface: the classical
/// fourth-order method (RK4) and explicit Euler, each given by its Butcher tableau
///   k_i = f(t + c_i h, y + h sum_{j<i} a_ij k_j),   y(t + h) = y + h sum_i b_i k_i.
/// Steps are exactly options.dt on the grid t0 + k dt from the reset time; the last step before a
/// stop time is shortened to land on it. Output between grid points, and root location, use the
/// cubic Hermite interpolant of the step built from y and f at both ends (fourth-order accurate).
/// A root is a sign change of g over a step, located by the Illinois variant of regula falsi on the
/// interpolant to 1e-14 |h| (but no finer than a few ulps of t); the integration restarts from the
/// interpolated root state and the grid from the root time.
/// rtol, atol and the CVODE-only options are ignored. The RHS may not fail recoverably: a nonzero
/// return is a NumericalError (there is no step-size control to retry with).
#include <vector>

#include <Eigen/Core>

#include "integrators/integrator.hpp"
#include "integrators/ode_problem.hpp"
#include "integrators/wall_budget.hpp"

namespace rnsim {

namespace detail {

/// An explicit Runge-Kutta method: a (stages x stages, row-major, strictly lower), b, c (stages).
struct ButcherTableau {
  int stages;
  const double* a;
  const double* b;
  const double* c;
  const char* name;
};

/// The tableau of Method::RK4 or Method::Euler; throws InputError for other methods.
const ButcherTableau& butcherTableau(Method method);

}  // namespace detail

/// RK4 or explicit Euler with fixed step, roots and stop times. All work arrays are allocated by
/// the constructor; reset() and advance() do not allocate. After an exception from advance(), call
/// reset() before advancing again.
class FixedStepIntegrator final : public Integrator {
 public:
  /// Validates options (checkOptions, InputError); method must be RK4 or Euler. The problem must
  /// outlive the integrator.
  FixedStepIntegrator(OdeProblem& problem, const IntegratorOptions& options);

  void reset(double t0, const double* y0) override;
  void setStopTime(double tstop) override;
  AdvanceStatus advance(double tout, double* y, double* t_reached) override;
  void rootInfo(int* flags) const override;
  /// Every step with no root inside it reports its end (the stop time's too); a step in which a
  /// root is found is not reported (the integration restarts from the root).
  void setStepObserver(StepObserver* observer) override { observer_ = observer; }
  IntegratorStats stats() const override { return stats_; }
  const IntegratorOptions& options() const override { return opt_; }

 private:
  void step();                                    // one step from tb_, shifts b to a
  void detectRoots();                             // sign changes over [ta_, tb_]
  double locateRoot(int i, double tol);           // root of g_i on [ta_, tb_]
  void restartAtRoot();                           // continue from the pending root
  void interpolate(double t, double* out) const;  // Hermite interpolant on [ta_, tb_]
  void evalRhs(double t, const double* y, double* f);
  void evalRoots(double t, const double* y, double* g);
  AdvanceStatus advanceImpl(double tout, double* y, double* t_reached);

  OdeProblem& problem_;
  const IntegratorOptions opt_;
  detail::WallBudget budget_{opt_.max_wall_seconds};
  const detail::ButcherTableau& tab_;
  const int n_;
  const int nroots_;

  // ---- the last step [ta_, tb_] (state and derivative at both ends) ----
  double ta_ = 0.0, tb_ = 0.0;
  Eigen::VectorXd ya_, fa_, yb_, fb_;  // (n)
  Eigen::MatrixXd k_;                  // stage derivatives, one column per stage (n x stages)
  Eigen::VectorXd ytmp_;               // stage state and interpolated states (n)

  // ---- time grid and stop time ----
  double t_base_ = 0.0;  // grid origin: reset time, last root or last stop time
  long k_steps_ = 0;     // steps since t_base_
  bool stop_active_ = false;
  double tstop_ = 0.0;

  // ---- roots ----
  Eigen::VectorXd ga_, gb_, gc_;    // g at ta_, tb_ and at a trial time (nroots)
  std::vector<int> sign_;           // sign of g_i before the next crossing, 0 = unknown (nroots)
  std::vector<double> troot_;       // located root of each crossing component (nroots)
  std::vector<int> pending_flags_;  // directions of the pending root (nroots)
  std::vector<int> fired_;          // rootInfo of the last RootFound (nroots)
  bool root_pending_ = false;
  double t_root_ = 0.0;

  bool started_ = false;
  StepObserver* observer_ = nullptr;
  IntegratorStats stats_;
};

}  // namespace rnsim
