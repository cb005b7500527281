#pragma once
/// \file fd_jacobian.hpp
/// The sparse Jacobian that CVODE's KLU linear solver gets when the problem has no analytic one:
/// a checked, normalised CSC pattern and grouped (coloured) forward differences over it. CVODE has
/// no sparse difference quotient of its own; cvode_integrator.cpp calls this from its Jacobian
/// callback.
#include <vector>

#include "integrators/ode_problem.hpp"

namespace rnsim {

namespace detail {

/// A square sparsity pattern in compressed sparse column form.
struct CscPattern {
  int n = 0;                // matrix dimension
  std::vector<int> colptr;  // column pointers (n + 1), colptr[n] = nnz
  std::vector<int> rowind;  // row of each entry, sorted within each column (nnz)
  int nnz() const { return colptr.empty() ? 0 : colptr.back(); }
};

/// Checks a problem's pattern and returns it with rows sorted, duplicates merged and every
/// diagonal entry present (CVODE forms I - gamma J in place; a missing diagonal would make
/// SUNMatScaleAddI reallocate). Throws InputError (SizeError for wrong array sizes).
/// \param source_index if not null, receives for each input entry k the index of the same entry in
///                     the result (dim rowind.size())
CscPattern normalizePattern(int n, const std::vector<int>& colptr, const std::vector<int>& rowind,
                            std::vector<int>* source_index = nullptr);

/// Sparse Jacobian df/dy by grouped forward differences (Curtis, Powell & Reid, "On the estimation
/// of sparse Jacobian matrices", J. Inst. Maths Applics 13, 1974). Columns whose row sets are
/// disjoint form one group (greedy colouring in column order) and are perturbed together, so one
/// RHS call yields all of their columns:
///   J(i, j) = (f_i(t, y + sum_{k in group} inc_k e_k) - f_i(t, y)) / inc_j   for i in rows(j).
/// All work arrays are allocated by the constructor; evaluate() does not allocate.
class ColouredFdJacobian {
 public:
  explicit ColouredFdJacobian(CscPattern pattern);

  /// The pattern whose entry order evaluate() fills.
  const CscPattern& pattern() const { return pattern_; }
  /// Number of column groups = RHS calls per Jacobian.
  int numGroups() const { return static_cast<int>(group_ptr_.size()) - 1; }
  /// Group of column j.
  int groupOf(int j) const { return group_of_[j]; }

  /// Fills values (dim pattern().nnz(), CSC entry order) with the difference quotient at (t, y)
  /// given fy = f(t, y). Increment of column j, as CVODE's dense difference quotient:
  ///   inc_j = max(sqrt(eps) |y_j|, min_inc / ewt_j)   with the error weights ewt (dim n), or
  ///   inc_j = sqrt(eps) max(|y_j|, 1)                 when ewt is null.
  /// \return 0, or the first nonzero status returned by problem.rhs
  int evaluate(OdeProblem& problem, double t, const double* y, const double* fy, const double* ewt,
               double min_inc, double* values);

  /// RHS calls made by evaluate() so far.
  long rhsEvals() const { return rhs_evals_; }

 private:
  CscPattern pattern_;
  std::vector<int> group_of_;    // group of each column (n)
  std::vector<int> group_ptr_;   // group g owns group_cols_[group_ptr_[g], group_ptr_[g+1]) (ng+1)
  std::vector<int> group_cols_;  // columns ordered by group (n)
  std::vector<double> ypert_;    // perturbed state (n)
  std::vector<double> fpert_;    // f at the perturbed state (n)
  std::vector<double> inc_;      // increment of each column (n)
  long rhs_evals_ = 0;
};

}  // namespace detail

}  // namespace rnsim
