#pragma once
/// \file goal_error.hpp
/// The one definition of the end-effector goal error: the line's goal event
/// (ReactionlessOde::lineError) and the planner's and the shooting's reports
/// (endEffectorGoalError, planning/shooting.hpp).
#include <algorithm>

#include "engine/kinematics.hpp"
#include "engine/spatial.hpp"

namespace rnsim {

/// How far frame f is from a goal pose: max(|x - p_goal|, angle of R R_goal^T) (m, rad; the angle
/// only with R_goal), x the frame's origin (framePose), or x - ws.g with com_relative (the system's
/// centre of mass, base at the origin). Needs forwardKinematics.
inline double frameGoalError(const Model& model, const Workspace& ws, int f, const Vec3& p_goal, const Mat3* R_goal,
                             bool com_relative = false) {
  const Pose X = framePose(model, ws, f);
  const Vec3 x = com_relative ? Vec3(X.p - ws.g) : X.p;
  double e = (x - p_goal).norm();
  if (R_goal) e = std::max(e, rotationAngle(X.R * R_goal->transpose()));
  return e;
}

}  // namespace rnsim
