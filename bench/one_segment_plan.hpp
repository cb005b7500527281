#pragma once
/// \file one_segment_plan.hpp
/// The one-segment plan of bench_python.py's parts 2 and 3 for the C++ benchmarks of threads
/// (bench_threads, bench_model_lines): q0 = 0 to a seeded random goal in +-0.5 rad, tf 5,
/// max_segments 1, the other options at their defaults; validated and resolved for the model.
#include <random>
#include <string>

#include "planning/options.hpp"
#include "planning/planner.hpp"

namespace rnsim::bench {

inline PlanConfig oneSegmentPlan(const Model& model) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  GivenValues given{{"tf", {"5", "tf"}}, {"max_segments", {"1", "max_segments"}}};
  std::string q0, qf;
  for (int j = 0; j < model.njoints; ++j) {
    q0 += (j ? "," : "") + std::string("0");
    qf += (j ? "," : "") + std::to_string(u(rng));
  }
  given["q0"] = {q0, "q0"};
  given["qf"] = {qf, "qf"};
  PlanConfig plan;
  applyOptions(planOptions(), plan, given);
  plan.validate(model);
  return plan.resolvedFor(model);
}

}  // namespace rnsim::bench
