#pragma once
/// \file plan_replay.hpp
/// replayBase (replay.hpp) over the samples a plan kept: its times, joint positions and rates,
/// and base poses, read out of PlanResult once for every test that replays a plan.
#include <vector>

#include "planning/planner.hpp"
#include "tests/support/problems.hpp"
#include "tests/support/replay.hpp"

namespace rnsim::test {

inline ReplayError replayPlan(const PlanResult& r, const BaseTwistFn& twist, int substeps = 4) {
  std::vector<VecX> q, qd;
  std::vector<BasePose> base;
  for (std::size_t i = 0; i < r.time.size(); ++i) {
    const Eigen::Index n = r.state[i].size() - 7;
    q.push_back(r.state[i].tail(n));
    qd.push_back(r.sample[i].joint_velocity);
    base.push_back(BasePose{r.state[i].head<3>(), r.state[i].segment<4>(3)});
  }
  return replayBase(r.time, q, qd, base, twist, substeps);
}

/// replayPlan with the zero-momentum base twist from momentum summed over bodies
/// (zeroMomentumTwistBySum, problems.hpp)
inline ReplayError replayPlanBySum(const Model& model, const PlanResult& r) {
  Workspace ws(model);
  return replayPlan(r, [&](const BasePose& b, const VecX& th, const VecX& thd) {
    return zeroMomentumTwistBySum(model, ws, b, th, thd);
  });
}

}  // namespace rnsim::test
