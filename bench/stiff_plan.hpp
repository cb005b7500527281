#pragma once
/// \file stiff_plan.hpp
/// The plan set-up of the stiff-simulation benchmarks (bench_stiff, bench_stiff_scaling).
#include <algorithm>
#include <cmath>

#include "planning/planner.hpp"

namespace rnsim::bench {

/// One RNS segment of tf seconds between start and goal angles spread over the middle 30% of each
/// joint's range (clipped to +-0.8 rad), sampled every 0.05 s.
inline PlanConfig stiffPlanConfig(const Model& model, double tf) {
  PlanConfig cfg;
  for (int j = 0; j < model.njoints; ++j) {
    const double lo = std::max(model.lower[j], -0.8), hi = std::min(model.upper[j], 0.8);
    const double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
    cfg.q0.push_back(mid + 0.3 * half * std::sin(1.0 + j));
    cfg.qf.push_back(mid + 0.3 * half * std::cos(2.0 + j));
  }
  cfg.tf = tf;
  cfg.max_segments = 1;
  cfg.sample_dt = 0.05;
  return cfg;
}

}  // namespace rnsim::bench
