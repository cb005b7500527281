#pragma once
/// \file base_summary.hpp
/// The base-motion maxima that plan and simulation summaries share (PlanResult, SimulateResult):
/// attitude change, base displacement, momentum, quaternion norm error. Internal to planning/.
#include <algorithm>
#include <cmath>

#include "engine/reactionless_ode.hpp"

namespace rnsim::detail {

/// Folds one sample into result's maxima: state y starts with the base pose [r0, q0]; r_start and
/// q_start are the initial pose; P and L the sample's linear and angular momentum.
template <class Result>
void addBaseSample(Result& result, const VecX& y, const Vec3& r_start, const Vec4& q_start,
                   const Vec3& P, const Vec3& L) {
  result.max_attitude_deviation =
      std::max(result.max_attitude_deviation, ReactionlessOde::attitudeDeviation(y.segment<4>(3), q_start));
  result.max_base_displacement = std::max(result.max_base_displacement, (y.head<3>() - r_start).norm());
  result.max_angular_momentum = std::max(result.max_angular_momentum, L.norm());
  result.max_linear_momentum = std::max(result.max_linear_momentum, P.norm());
  result.max_quaternion_norm_error =
      std::max(result.max_quaternion_norm_error, std::abs(y.segment<4>(3).norm() - 1.0));
}

}  // namespace rnsim::detail
