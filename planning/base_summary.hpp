#pragma once
/// \file base_summary.hpp
/// The base-motion maxima that plan and simulation summaries share (PlanResult, SimulateResult):
/// attitude change, base displacement, momentum, quaternion norm error. Internal to planning/.
/// (A plan takes the state maxima over its samples and the momentum maxima where it evaluates the
/// rates anyway: planner.hpp, PlanResult.)
#include <algorithm>
#include <cmath>

#include "engine/reactionless_ode.hpp"
#include "engine/spatial.hpp"

namespace rnsim::detail {

/// The rotation of the initial attitude q_start, as ReactionlessOde::attitudeDeviation takes it
/// (computed once per run instead of at every sample).
inline Mat3 startRotation(const Vec4& q_start) { return rotationFromQuaternion(q_start / q_start.norm()); }

/// Folds one state into result's maxima of the base pose: state y starts with the base pose
/// [r0, q0]; r_start and R_start (startRotation) are the initial pose. The attitude is
/// ReactionlessOde::attitudeDeviation's, the same bits.
template <class Result>
void addStateSample(Result& result, const VecX& y, const Vec3& r_start, const Mat3& R_start) {
  const Vec4 q = y.segment<4>(3);
  const Mat3 R = rotationFromQuaternion(q / q.norm());
  result.max_attitude_deviation = std::max(result.max_attitude_deviation, rotationAngle(R * R_start.transpose()));
  result.max_base_displacement = std::max(result.max_base_displacement, (y.head<3>() - r_start).norm());
  result.max_quaternion_norm_error =
      std::max(result.max_quaternion_norm_error, std::abs(y.segment<4>(3).norm() - 1.0));
}

/// Folds a linear momentum P and an angular momentum L into result's maxima.
template <class Result>
void addMomentumSample(Result& result, const Vec3& P, const Vec3& L) {
  result.max_angular_momentum = std::max(result.max_angular_momentum, L.norm());
  result.max_linear_momentum = std::max(result.max_linear_momentum, P.norm());
}

/// Both: one sample's state and momentum.
template <class Result>
void addBaseSample(Result& result, const VecX& y, const Vec3& r_start, const Mat3& R_start,
                   const Vec3& P, const Vec3& L) {
  addStateSample(result, y, r_start, R_start);
  addMomentumSample(result, P, L);
}

}  // namespace rnsim::detail
