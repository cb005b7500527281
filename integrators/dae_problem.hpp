#pragma once
/// \file dae_problem.hpp
/// The problem side of a DAE integrator (IDA): F(t, y, y') = 0 with y of fixed size n, each
/// component either differential (its derivative appears in F) or algebraic. Return codes as for
/// OdeProblem (CVODE's user-function contract): 0 success, > 0 recoverable (the integrator
/// retries with a smaller step), < 0 fatal. Callbacks are in the hot path: they must not
/// allocate; they may throw (the integrator rethrows once the solver has returned).
namespace rnsim {

/// An implicit differential-algebraic problem F(t, y, y') = 0, y in R^n, as seen by IdaIntegrator.
class DaeProblem {
 public:
  virtual ~DaeProblem() = default;

  /// The state dimension n (fixed for the life of the problem).
  virtual int size() const = 0;

  /// Evaluates the residual r = F(t, y, y') (dim n each).
  virtual int residual(double t, const double* y, const double* yp, double* r) = 0;

  /// Writes 1 for each differential and 0 for each algebraic component of y (IDASetId).
  virtual void componentKinds(double* id) const = 0;

  /// Writes a y' consistent with y at t (F(t, y, y') = 0, given a y whose algebraic components
  /// satisfy the constraints): the integrator starts from it, so the problem's own knowledge
  /// replaces IDACalcIC.
  virtual int consistentDerivative(double t, const double* y, double* yp) = 0;
};

}  // namespace rnsim
