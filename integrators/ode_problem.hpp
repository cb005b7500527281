#pragma once
/// \file ode_problem.hpp
/// The problem side of an integrator: y' = f(t, y) with y of fixed size n, optional root functions
/// g(t, y) (events), an optional projection onto a constraint manifold and an optional Jacobian
/// df/dy. The return codes follow CVODE's user-function contract: 0 is success, > 0 is
/// recoverable (an adaptive integrator retries with a smaller step), < 0 is fatal.
///
/// Every callback is in the hot path: implementations must not allocate. They may throw; the
/// integrator catches the exception at the C boundary, keeps it and rethrows it once the solver has
/// returned.
#include <vector>

namespace rnsim {

/// An initial value problem y' = f(t, y), y in R^n, as seen by an Integrator.
class OdeProblem {
 public:
  virtual ~OdeProblem() = default;

  /// The state dimension n (fixed for the life of the problem).
  virtual int size() const = 0;

  /// Evaluates ydot = f(t, y).
  /// \param y    state (dim n)
  /// \param ydot result (dim n)
  /// \return 0 ok, > 0 recoverable, < 0 fatal
  virtual int rhs(double t, const double* y, double* ydot) = 0;

  /// Number of root functions (events); 0 when the problem has none.
  virtual int numRoots() const { return 0; }

  /// Evaluates the root functions g(t, y); a root is a sign change of any component.
  /// \param g result (dim numRoots())
  /// \return 0 ok, nonzero fatal
  virtual int roots(double /*t*/, const double* /*y*/, double* /*g*/) { return 0; }

  /// True when project() is implemented (used by IntegratorOptions::projection, BDF only).
  virtual bool hasProjection() const { return false; }

  /// Projection onto the constraint manifold c(y) = 0 (CVodeSetProjFn). Given the candidate
  /// solution y, writes the correction corr so that y + corr satisfies the constraint to eps_proj.
  /// When err is not null it holds the local error estimate and must be replaced by its projection
  /// onto the tangent space of the manifold at y + corr (CVODE user guide, "Projection").
  /// \param y    candidate solution (dim n)
  /// \param corr correction, written (dim n)
  /// \param err  error estimate, projected in place (dim n), or nullptr
  /// \return 0 ok, > 0 recoverable, < 0 fatal
  virtual int project(double /*t*/, const double* /*y*/, double* /*corr*/, double /*eps_proj*/,
                      double* /*err*/) {
    return -1;
  }

  /// True when jacobian() is implemented.
  virtual bool hasJacobian() const { return false; }

  /// Dense analytic Jacobian J = df/dy at (t, y), fy = f(t, y); J is zeroed before the call.
  /// \param J_colmajor result, column-major n x n: J(i, j) at J_colmajor[j * n + i]
  /// \return 0 ok, > 0 recoverable, < 0 fatal
  virtual int jacobian(double /*t*/, const double* /*y*/, const double* /*fy*/,
                       double* /*J_colmajor*/) {
    return -1;
  }

  /// True when the problem factors the Newton matrix of the dense linear solver itself
  /// (factorNewton, solveNewton): it knows the block structure of its jacobian(). CVODE still forms
  /// M = I - gamma J from jacobian(); only the factorisation and the solves are the problem's.
  virtual bool hasNewtonSolver() const { return false; }

  /// Factors M = I - gamma J (column-major n x n; CVODE keeps it unchanged until the next call).
  /// \return 0 ok, > 0 recoverable (singular: CVODE retries with a smaller step), < 0 fatal
  virtual int factorNewton(const double* /*M_colmajor*/) { return -1; }

  /// Solves M z = b in place with the last factorNewton().
  /// \return 0 ok, > 0 recoverable, < 0 fatal
  virtual int solveNewton(double* /*b*/) { return -1; }

  /// Sparsity pattern of df/dy in compressed sparse column form, declared once (used by the KLU
  /// linear solver). Rows need not be sorted and the diagonal need not be listed: the integrator
  /// sorts the rows and adds the diagonal, which I - gamma J needs.
  /// \param colptr column pointers, written (dim n + 1), colptr[0] = 0, colptr[n] = nnz
  /// \param rowind row index of each entry, written (dim nnz)
  /// \return false when the problem declares no pattern
  virtual bool jacobianPattern(std::vector<int>& /*colptr*/, std::vector<int>& /*rowind*/) const {
    return false;
  }

  /// True when sparseJacobian() is implemented.
  virtual bool hasSparseJacobian() const { return false; }

  /// Sparse analytic Jacobian for the KLU solver: writes the values of df/dy in the entry order of
  /// jacobianPattern() (entry k is row rowind[k] of the column that contains k).
  /// \param values result (dim nnz of jacobianPattern())
  /// \return 0 ok, > 0 recoverable, < 0 fatal
  virtual int sparseJacobian(double /*t*/, const double* /*y*/, const double* /*fy*/,
                             double* /*values*/) {
    return -1;
  }
};

}  // namespace rnsim
