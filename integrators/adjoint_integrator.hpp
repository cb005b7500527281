#pragma once
/// \file adjoint_integrator.hpp
/// The end-point Jacobian dy(t1)/dp of y' = f(t, y; p), y(t0) independent of p, by the CVODES
/// adjoint method: y forward from t0 to t1 (checkpointed), then m adjoint vectors, the columns of
/// Lambda (n x m), backward from Lambda(t1) = L1 to t0,
///   Lambda' = -(df/dy)^T Lambda,
/// with the quadratures G(r, i) = integral_t0^t1 lambda_r^T df/dp_i dt, so G = L1^T dy(t1)/dp
/// (m x np). With L1 = I (m = n), G is dy(t1)/dp itself, as forward sensitivities give it
/// (integrators/sensitivity_integrator.hpp); with L1 = (dr/dy)^T, dr/dp of m outputs r(y(t1)).
/// One backward problem holds all m vectors (n m values) and all m np quadratures.
#include <memory>

#include "integrators/integrator.hpp"

namespace rnsim {

class AdjointProblem {
 public:
  virtual ~AdjointProblem();
  virtual int size() const = 0;           ///< n
  virtual int numParameters() const = 0;  ///< np
  /// y' = f(t, y). Returns 0, > 0 for a recoverable failure, < 0 for a fatal one; may throw.
  virtual int rhs(double t, const double* y, double* ydot) = 0;
  /// Lambda_dot = -(df/dy)(t, y)^T Lambda for m vectors (n x m, column-major). Same convention.
  virtual int adjointRhs(double t, const double* y, int m, const double* Lambda, double* Lambda_dot) = 0;
  /// q_dot(r, i) = -lambda_r^T df/dp_i (t, y) (m x np, column-major). Same convention.
  virtual int quadratureRhs(double t, const double* y, int m, const double* Lambda, double* q_dot) = 0;
};

class AdjointIntegrator {
 public:
  /// options: as SensitivityIntegrator's (adams or bdf, fixed point or newton; rtol and atol
  /// forward, backward_factor times them backward; the quadratures are not in the error test,
  /// they follow the adjoint's steps). m: the number of adjoint vectors. The forward solution is
  /// stored at every step and interpolated with polynomials of the method's order
  /// (CV_POLYNOMIAL), checkpoints every checkpoint_steps steps.
  /// backward_factor 10: at the shooting's rtol 1e-12 the backward run then takes about as many
  /// steps as the forward one (at 1 it took twice as many), and its Jacobian still agrees with
  /// the forward sensitivities' to 5e-11 (bench/bench_shooting_adjoint.cpp)
  AdjointIntegrator(AdjointProblem& problem, int m, const IntegratorOptions& options, double backward_factor = 10.0,
                    long checkpoint_steps = 1000);
  ~AdjointIntegrator();
  AdjointIntegrator(const AdjointIntegrator&) = delete;
  AdjointIntegrator& operator=(const AdjointIntegrator&) = delete;

  /// y (n): the start on entry, y(t1) on return. L1 (n x m): Lambda(t1). G (m x np, column-major):
  /// the quadratures on return. NumericalError when CVODES fails; rethrows the problem's exceptions.
  void integrate(double t0, double t1, double* y, const double* L1, double* G);
  /// integrate() in its two halves, for an L1 that depends on y(t1): forward() runs y from t0 to
  /// t1 (y in/out, as above), backward() then runs Lambda from L1 back to t0 into G.
  /// forward() with ns samples of y at the times ts (ascending, strictly between t0 and t1) into
  /// ys (n x ns), interpolated on the way.
  void forward(double t0, double t1, double* y, int ns = 0, const double* ts = nullptr, double* ys = nullptr);
  void backward(const double* L1, double* G);

  /// The tolerances of the next integrate() calls: rtol, atol forward, backward_factor times
  /// them backward.
  void setTolerances(double rtol, double atol);

  /// The most internal steps of the forward and of the backward run per integrate() call
  /// (past them NumericalError, CV_TOO_MUCH_WORK).
  void setMaxSteps(long max_steps);

  /// adjointRhs calls, over every integrate() call.
  long adjointRhsCalls() const;
  /// Steps of the last integrate(): forward and backward.
  long forwardSteps() const;
  long backwardSteps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rnsim
