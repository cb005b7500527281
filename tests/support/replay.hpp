#pragma once
/// \file replay.hpp
/// Independent replay of a sampled joint path: the joint angles between samples come
/// from cubic Hermite interpolation of the written positions and rates, and the base pose is
/// integrated by RK4 with a base twist supplied by the caller (its own momentum code: sums over
/// bodies, or MuJoCo's mass matrix).
#include <functional>
#include <vector>

#include "engine/workspace.hpp"

namespace rnsim::test {

/// Base twist [v0; w0] (world) for base pose, joint angles and joint rates.
using BaseTwistFn = std::function<Vec6(const BasePose&, const VecX&, const VecX&)>;

struct ReplayError {
  double position = 0.0;  ///< max |r0_replay - r0_file| over the samples, m
  double attitude = 0.0;  ///< max rotation angle between the two attitudes, rad
};

/// Replays samples (time, joint position, joint rate) from base pose base0 with `substeps` RK4
/// steps per sample interval, comparing with the base poses at the samples.
ReplayError replayBase(const std::vector<double>& time, const std::vector<VecX>& joint_position,
                       const std::vector<VecX>& joint_velocity,
                       const std::vector<BasePose>& base_pose, const BaseTwistFn& twist,
                       int substeps = 4);

}  // namespace rnsim::test
