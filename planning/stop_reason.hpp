#pragma once
/// \file stop_reason.hpp
/// How a plan, a segment or a simulation ended, with the one table of the names files and
/// summaries write.
namespace rnsim {

/// Why a run (or a segment) ended. Files and summaries write the names of toString.
enum class StopReason {
  None,            ///< still running (not written)
  GoalReached,     ///< "goal_reached": within goal_tol (event, or at a segment end)
  Stalled,         ///< "stalled": a segment changed the goal error by less than stall_tol
  MaxSegments,     ///< "max_segments"
  Singular,        ///< "singular": sigma_min / sigma_max of the coupling fell below singular_stop
  EmptyNullSpace,  ///< "empty_null_space": every RNS block frozen at the start
  JointLimit,      ///< "joint_limit": a joint reached a position limit
  SegmentEnd,      ///< "segment_end": a segment ran its full length (segment records only)
  Completed,       ///< "completed": a simulation ran over the plan's whole span
  ShootingSingular,  ///< "shooting_singular": the shooting Jacobian lost rank short of the goal
  MaxIterations,   ///< "max_iterations": the shooting ran its iterations short of the goal
  OutOfReach,      ///< "out_of_reach": a Cartesian goal reactionless motion does not reach (rank of J P)
  /// "reached_with_reaction": the reactionless plan ended short of the goal and, with
  /// allow_reaction, a final unprojected segment completed it (the goal is reached; the base turned)
  ReachedWithReaction,
};
const char* toString(StopReason reason);

}  // namespace rnsim
