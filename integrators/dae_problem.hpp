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

  /// True when jacobian() is implemented (IDASetJacFn; else IDA's difference quotients).
  virtual bool hasJacobian() const { return false; }

  /// IDA's Newton matrix J = dF/dy + cj dF/dy' at (t, y, y'), r = F(t, y, y'), written in full.
  /// \param J_colmajor result, column-major n x n: J(i, j) at J_colmajor[j * n + i]
  /// \return 0 ok, > 0 recoverable, < 0 fatal
  virtual int jacobian(double /*t*/, double /*cj*/, const double* /*y*/, const double* /*yp*/,
                       const double* /*r*/, double* /*J_colmajor*/) {
    return -1;
  }

  /// jacobian() with IdaIntegrator's hint whether the last matrix may serve again. IDA asks for
  /// a matrix at every linear-solver setup (whenever cj moves by more than 25 %), whereas CVODE
  /// keeps its Jacobian and refreshes it only when stale; IdaIntegrator applies CVODE's policy:
  /// may_reuse is false at the first step after a reset, 51 steps after the last fresh matrix,
  /// after a nonlinear convergence failure, and when IDA asks again at the same (t, cj). Then the
  /// problem must evaluate the matrix afresh; otherwise it may return its last dF/dy with the
  /// cj dF/dy' term updated. Unlike CVODE, IDA (6.4) does not retry a failed Newton iteration with
  /// a fresh matrix inside the same step: a stale matrix that fails costs a convergence failure
  /// (h cut by 4), and the fresh matrix comes at the retry. Default: jacobian(), always fresh.
  virtual int newtonJacobian(double t, double cj, const double* y, const double* yp, const double* r,
                             double* J_colmajor, bool /*may_reuse*/) {
    return jacobian(t, cj, y, yp, r, J_colmajor);
  }

  /// True when the problem factors jacobian()'s matrix itself (factorNewton, solveNewton), as
  /// OdeProblem::hasNewtonSolver.
  virtual bool hasNewtonSolver() const { return false; }

  /// Factors J (column-major n x n, as the last jacobian() wrote it for cj; IDA keeps it
  /// unchanged until the next call).
  /// \return 0 ok, > 0 recoverable (singular), < 0 fatal
  virtual int factorNewton(const double* /*J_colmajor*/, double /*cj*/) { return -1; }

  /// Solves J z = b in place with the last factorNewton().
  /// \return 0 ok, > 0 recoverable, < 0 fatal
  virtual int solveNewton(double* /*b*/) { return -1; }
};

}  // namespace rnsim
