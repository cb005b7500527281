#pragma once
/// \file wall_budget.hpp
/// WallBudget (private to integrators/): the wall-clock budget of IntegratorOptions::
/// max_wall_seconds, checked by the CVODE and IDA callbacks (callback_guard.hpp) and before every
/// step of the fixed-step methods.
#include <chrono>
#include <sstream>

#include "engine/error.hpp"

namespace rnsim::detail {

/// The wall-clock budget of IntegratorOptions::max_wall_seconds: a deadline set at construction,
/// read every 16th check (a clock read costs about as much as a small RHS term).
class WallBudget {
 public:
  explicit WallBudget(double seconds)
      : seconds_(seconds),
        active_(seconds > 0.0),
        deadline_(std::chrono::steady_clock::now() +
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                      std::chrono::duration<double>(active_ ? seconds : 0.0))) {}
  /// True once the budget has run out (sticky).
  bool exhausted() noexcept {
    if (!active_ || spent_) return spent_;
    if ((++checks_ & 15u) == 0 && std::chrono::steady_clock::now() >= deadline_) spent_ = true;
    return spent_;
  }
  /// The WallBudgetError (a NumericalError) of a spent budget, at time t of the integration.
  WallBudgetError error(double t) const {
    std::ostringstream os;
    os.precision(6);
    os << "max_wall_seconds: the run's wall-clock budget of " << seconds_ << " s ran out at t = " << t
       << " s (a problem that crawls is stiff or badly scaled, extreme gains say; raise max_wall_seconds, 0 for none)";
    return WallBudgetError(os.str());
  }

 private:
  double seconds_;
  bool active_;
  bool spent_ = false;
  unsigned checks_ = 0;
  std::chrono::steady_clock::time_point deadline_;
};

}  // namespace rnsim::detail
