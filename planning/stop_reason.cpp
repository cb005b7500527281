#include "planning/stop_reason.hpp"

namespace rnsim {

const char* toString(StopReason r) {
  switch (r) {
    case StopReason::None: return "none";
    case StopReason::GoalReached: return "goal_reached";
    case StopReason::Stalled: return "stalled";
    case StopReason::MaxSegments: return "max_segments";
    case StopReason::Singular: return "singular";
    case StopReason::EmptyNullSpace: return "empty_null_space";
    case StopReason::JointLimit: return "joint_limit";
    case StopReason::SegmentEnd: return "segment_end";
    case StopReason::Completed: return "completed";
    case StopReason::ShootingSingular: return "shooting_singular";
    case StopReason::MaxIterations: return "max_iterations";
    case StopReason::OutOfReach: return "out_of_reach";
    case StopReason::ReachedWithReaction: return "reached_with_reaction";
  }
  return "?";
}

}  // namespace rnsim
