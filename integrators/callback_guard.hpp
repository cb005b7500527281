#pragma once
/// \file callback_guard.hpp
/// CallbackGuard, shared by the CVODE and IDA wrappers at the C boundary (private to integrators/):
/// user callbacks run inside run(), which keeps an exception for rethrowing once the solver has
/// returned and remembers the first fatal (< 0) status. After either, every later callback fails
/// at once: the solvers treat a failing callback as a convergence failure and would otherwise
/// retry with ever smaller steps. The rest of what the wrappers share (flag names, checks, the
/// reset / stop-time / advance bookkeeping) is in sundials_common.hpp.
#include <exception>
#include <sstream>
#include <string>
#include <utility>

#include "integrators/wall_budget.hpp"

namespace rnsim::detail {

class CallbackGuard {
 public:
  explicit CallbackGuard(double max_wall_seconds = 0.0) : budget_(max_wall_seconds) {}
  /// Calls fn() (returning a status) unless an earlier callback failed; exceptions are kept. Once
  /// the wall-clock budget has run out the callback fails with its NumericalError kept.
  template <class Fn>
  int run(const char* callback, double t, Fn&& fn) noexcept {
    if (pending_ || failed_in_ != nullptr) return -1;
    if (budget_.exhausted()) {
      pending_ = std::make_exception_ptr(budget_.error(t));
      return -1;
    }
    try {
      const int status = fn();
      if (status < 0 && failed_in_ == nullptr) {
        failed_in_ = callback;
        failed_status_ = status;
        failed_t_ = t;
      }
      return status;
    } catch (...) {
      pending_ = std::current_exception();
      return -1;
    }
  }
  /// Before a solve: forget earlier failures.
  void clear() noexcept {
    pending_ = nullptr;
    failed_in_ = nullptr;
  }
  /// After a solve: rethrows the kept exception, if any.
  void rethrowPending() {
    if (!pending_) return;
    std::exception_ptr e = std::move(pending_);
    pending_ = nullptr;
    std::rethrow_exception(e);
  }
  /// " (the rhs returned -1 at t = ...)" for the first fatal status, else "".
  std::string describe() const {
    if (failed_in_ == nullptr) return "";
    std::ostringstream os;
    os.precision(17);
    os << " (the " << failed_in_ << " returned " << failed_status_ << " at t = " << failed_t_ << ")";
    return os.str();
  }

 private:
  WallBudget budget_;
  std::exception_ptr pending_;
  const char* failed_in_ = nullptr;
  int failed_status_ = 0;
  double failed_t_ = 0.0;
};

}  // namespace rnsim::detail
