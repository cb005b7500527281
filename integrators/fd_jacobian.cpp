#include "integrators/fd_jacobian.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "engine/error.hpp"

namespace rnsim::detail {

CscPattern normalizePattern(int n, const std::vector<int>& colptr, const std::vector<int>& rowind,
                            std::vector<int>* source_index) {
  // shape of the input
  RNSIM_CHECK_SIZE(colptr.size(), n + 1, "jacobian pattern colptr (n + 1)");
  if (colptr[0] != 0) {
    throw InputError("jacobian pattern: colptr[0] must be 0, got " + std::to_string(colptr[0]));
  }
  for (int j = 0; j < n; ++j) {
    if (colptr[j + 1] < colptr[j]) {
      throw InputError("jacobian pattern: colptr must be non-decreasing, colptr[" +
                       std::to_string(j + 1) + "] = " + std::to_string(colptr[j + 1]) + " < " +
                       std::to_string(colptr[j]));
    }
  }
  RNSIM_CHECK_SIZE(rowind.size(), colptr[n], "jacobian pattern rowind (colptr[n])");
  for (int j = 0; j < n; ++j) {
    for (int k = colptr[j]; k < colptr[j + 1]; ++k) {
      if (rowind[k] < 0 || rowind[k] >= n) {
        throw InputError("jacobian pattern: row " + std::to_string(rowind[k]) + " of column " +
                         std::to_string(j) + " outside [0, " + std::to_string(n) + ")");
      }
    }
  }

  // per column: rows plus the diagonal, sorted, without duplicates
  CscPattern p;
  p.n = n;
  p.colptr.assign(n + 1, 0);
  p.rowind.reserve(rowind.size() + n);
  std::vector<int> rows;
  for (int j = 0; j < n; ++j) {
    rows.assign(rowind.begin() + colptr[j], rowind.begin() + colptr[j + 1]);
    rows.push_back(j);
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    p.rowind.insert(p.rowind.end(), rows.begin(), rows.end());
    p.colptr[j + 1] = static_cast<int>(p.rowind.size());
  }

  // where each input entry went
  if (source_index) {
    source_index->assign(rowind.size(), -1);
    for (int j = 0; j < n; ++j) {
      const auto first = p.rowind.begin() + p.colptr[j];
      const auto last = p.rowind.begin() + p.colptr[j + 1];
      for (int k = colptr[j]; k < colptr[j + 1]; ++k) {
        (*source_index)[k] =
            static_cast<int>(std::lower_bound(first, last, rowind[k]) - p.rowind.begin());
      }
    }
  }
  return p;
}

ColouredFdJacobian::ColouredFdJacobian(CscPattern pattern) : pattern_(std::move(pattern)) {
  const int n = pattern_.n;
  RNSIM_CHECK_SIZE(pattern_.colptr.size(), n + 1, "ColouredFdJacobian pattern colptr");

  // greedy colouring: column j joins the first group none of whose rows it touches
  std::vector<std::vector<char>> row_taken;  // row_taken[g][i]: a column of group g has row i
  group_of_.assign(n, -1);
  for (int j = 0; j < n; ++j) {
    const int k0 = pattern_.colptr[j], k1 = pattern_.colptr[j + 1];
    int g = 0;
    for (; g < static_cast<int>(row_taken.size()); ++g) {
      bool disjoint = true;
      for (int k = k0; k < k1 && disjoint; ++k) disjoint = !row_taken[g][pattern_.rowind[k]];
      if (disjoint) break;
    }
    if (g == static_cast<int>(row_taken.size())) row_taken.emplace_back(n, 0);
    for (int k = k0; k < k1; ++k) row_taken[g][pattern_.rowind[k]] = 1;
    group_of_[j] = g;
  }

  // columns listed by group (counting sort)
  const int ngroups = static_cast<int>(row_taken.size());
  group_ptr_.assign(ngroups + 1, 0);
  for (int j = 0; j < n; ++j) ++group_ptr_[group_of_[j] + 1];
  for (int g = 0; g < ngroups; ++g) group_ptr_[g + 1] += group_ptr_[g];
  group_cols_.assign(n, 0);
  std::vector<int> cursor(group_ptr_.begin(), group_ptr_.end() - 1);
  for (int j = 0; j < n; ++j) group_cols_[cursor[group_of_[j]]++] = j;

  // work arrays
  ypert_.assign(n, 0.0);
  fpert_.assign(n, 0.0);
  inc_.assign(n, 0.0);
}

int ColouredFdJacobian::evaluate(OdeProblem& problem, double t, const double* y, const double* fy,
                                 const double* ewt, double min_inc, double* values) {
  const double srur = std::sqrt(std::numeric_limits<double>::epsilon());
  const int n = pattern_.n;
  std::copy(y, y + n, ypert_.begin());

  for (int g = 0; g < numGroups(); ++g) {
    // perturb every column of the group at once
    for (int c = group_ptr_[g]; c < group_ptr_[g + 1]; ++c) {
      const int j = group_cols_[c];
      double inc = ewt ? std::max(srur * std::abs(y[j]), min_inc / ewt[j])
                       : srur * std::max(std::abs(y[j]), 1.0);
      if (!(inc > 0.0) || !std::isfinite(inc)) inc = srur;
      ypert_[j] = y[j] + inc;
      inc_[j] = ypert_[j] - y[j];  // the increment actually represented
    }
    ++rhs_evals_;
    const int status = problem.rhs(t, ypert_.data(), fpert_.data());
    for (int c = group_ptr_[g]; c < group_ptr_[g + 1]; ++c)
      ypert_[group_cols_[c]] = y[group_cols_[c]];
    if (status != 0) return status;

    // difference quotients of the group's columns (their row sets are disjoint)
    for (int c = group_ptr_[g]; c < group_ptr_[g + 1]; ++c) {
      const int j = group_cols_[c];
      const double inv = 1.0 / inc_[j];
      for (int k = pattern_.colptr[j]; k < pattern_.colptr[j + 1]; ++k) {
        const int i = pattern_.rowind[k];
        values[k] = (fpert_[i] - fy[i]) * inv;
      }
    }
  }
  return 0;
}

}  // namespace rnsim::detail
