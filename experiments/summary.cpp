#include "experiments/summary.hpp"

namespace rnsim {

namespace {

// the fields the JSON summaries of `plan` and `simulate` share (PlanResult, SimulateResult)
template <class Result>
nlohmann::json runSummary(const std::string& out, const Result& r) {
  nlohmann::json j;
  j["out"] = out;
  j["goal_reached"] = r.goal_reached;
  j["stop_reason"] = toString(r.stop_reason);
  j["goal_error"] = r.goal_error;
  j["max_attitude_deviation"] = r.max_attitude_deviation;
  j["max_base_displacement"] = r.max_base_displacement;
  j["max_angular_momentum"] = r.max_angular_momentum;
  j["rhs_evaluations"] = r.rhs_evaluations;
  j["steps"] = r.stats.steps;
  j["samples"] = r.samples;
  j["wall_seconds"] = r.wall_seconds;
  return j;
}

}  // namespace

nlohmann::json planSummaryJson(const std::string& out, const PlanResult& r, const PlanConfig& cfg) {
  nlohmann::json j = runSummary(out, r);
  j["null_space_fraction"] = r.null_fraction;
  j["segments"] = r.segments.size();
  j["frozen_blocks"] = r.frozen_blocks;
  j["damped_rhs_evaluations"] = r.damped_rhs_evaluations;
  j["max_velocity_limit_ratio"] = r.max_velocity_ratio;
  j["max_effort_limit_ratio"] = r.max_effort_ratio;
  j["shortest_tf_within_limits"] = r.shortest_tf_within_limits;
  j["tf"] = r.tf;
  j["tf_auto"] = cfg.tf_auto;
  j["method"] = toString(r.method);
  std::vector<std::string> modes;
  for (const SegmentRecord& s : r.segments) modes.push_back(toString(s.rns));
  j["segment_rns_modes"] = modes;
  if (r.reaction.requested) {
    const ReactionReport& a = r.reaction;
    j["reaction"] = {{"finish", a.applied},
                     {"reactionless_stop_reason", toString(a.reactionless_reason)},
                     {"reactionless_goal_error", a.reactionless_goal_error},
                     {"reactionless_max_attitude_deviation", a.reactionless_max_attitude_deviation},
                     {"reaction_rotation", a.reaction_rotation},
                     {"direct_move_rotation", a.direct_move_rotation},
                     {"direct_move_max_attitude_deviation", a.direct_move_max_attitude_deviation},
                     {"direct_move_goal_reached", a.direct_move_goal_reached}};
  }
  if (r.method == PlanMethod::Shooting) {
    const ShootingReport& sh = r.shooting;
    j["shooting"] = {{"reason", toString(sh.reason)},
                     {"iterations", sh.iterations},
                     {"accepted_iterations", sh.accepted},
                     {"integrations", sh.integrations},
                     {"rhs_evaluations", sh.rhs_evaluations},
                     {"sensitivity_evaluations", sh.sensitivity_evaluations},
                     {"residual", sh.residual},
                     {"residuals", sh.residuals},
                     {"jacobian_sigma_ratio", sh.jacobian_sigma_ratio},
                     {"modes", sh.coefficients.cols() - 1},
                     {"start", toString(sh.start)},
                     {"rns_segments", sh.rns_segments},
                     {"segments", sh.segment_coefficients.size()}};
    if (!cfg.ee_goals.empty()) {
      j["ee_goal_error"] = r.ee_goal_error;
      j["shooting"]["jacobian_rank"] = sh.jacobian_rank;
      j["shooting"]["residual_rows"] = sh.residual_rows;
    }
  }
  return j;
}

nlohmann::json simulateSummaryJson(const std::string& out, const SimulateResult& r) {
  nlohmann::json j = runSummary(out, r);
  j["max_tracking_error"] = r.max_tracking_error;
  j["max_joint_torque"] = r.max_joint_torque;
  j["max_effort_limit_ratio"] = r.max_effort_limit_ratio;
  return j;
}

}  // namespace rnsim
