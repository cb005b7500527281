#include "experiments/summary.hpp"

#include <sstream>

#include "engine/error.hpp"

namespace rnsim {

namespace {

// planWarnings: tf auto chose a segment shorter than this many sample_dt
constexpr double kFewSamplesPerSegment = 10.0;

// "the lower limit of joint 'NAME' (VALUE m)" (rad for a revolute joint)
std::string jointLimitText(const Model& model, int j, bool upper) {
  std::ostringstream w;
  w << "the " << (upper ? "upper" : "lower") << " limit of joint '" << model.joint_names[j] << "' ("
    << (upper ? model.upper[j] : model.lower[j]) << (model.joint_type[j] == JointType::Prismatic ? " m" : " rad")
    << ")";
  return w.str();
}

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
                     {"direct_move_goal_reached", a.direct_move_goal_reached},
                     {"direct_move_turns_less", a.directMoveTurnsLess()}};
    if (a.applied) {  // the finish's path: int |w0|^2 ds and int |w0| ds of it and of the straight line
      j["reaction"]["finish_path"] = toString(a.finish);
      j["reaction"]["finish_modes"] = a.finish_modes;
      j["reaction"]["finish_cost_line"] = a.finish_cost_line;
      j["reaction"]["finish_cost"] = a.finish_cost;
      j["reaction"]["finish_rotation_line"] = a.finish_rotation_line;
      j["reaction"]["finish_rotation"] = a.finish_rotation;
      j["reaction"]["finish_iterations"] = a.finish_iterations;
      j["reaction"]["finish_tf"] = a.finish_tf;
    }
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
                     {"best_inside_limits", sh.best_inside_limits},
                     {"jacobian_sigma_ratio", sh.jacobian_sigma_ratio},
                     {"modes", sh.coefficients.cols() - 1},
                     {"start", toString(sh.start)},
                     {"rns_segments", sh.rns_segments},
                     {"segments", sh.segment_coefficients.size()},
                     {"jacobian_rank", sh.jacobian_rank},
                     {"residual_rows", sh.residual_rows}};
    if (!cfg.ee_goals.empty()) {
      j["ee_goal_error"] = r.ee_goal_error;
      j["shooting"]["line_segments"] = sh.line_segments;
      if (sh.line_reason != StopReason::None)
        j["shooting"]["line"] = {{"reason", toString(sh.line_reason)},
                                 {"error", sh.line_error},
                                 {"min_singular_value", sh.line_min_sigma}};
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

std::vector<std::string> simulateWarnings(const Model& model, const PlannedMotion& plan, const SimulateConfig& cfg,
                                          const std::string& where) {
  std::vector<std::string> out;
  // q0_offset (refused here when it breaks a mimic relation, before any warning): a start outside
  // a joint's limits is simulated (the dynamics know no limits) but is not a start the plan could have
  const std::vector<double> offset = initialJointOffset(model, cfg);
  if (!offset.empty() && !plan.q.empty() && static_cast<int>(plan.q.front().size()) == model.njoints)
    for (int j = 0; j < model.njoints; ++j) {
      const double q = plan.q.front()[j] + offset[j];
      if (q < model.lower[j] || q > model.upper[j]) {
        const char* unit = model.joint_type[j] == JointType::Prismatic ? " m" : " rad";
        out.push_back("q0_offset: joint '" + model.joint_names[j] + "' starts at " + exactNumberText(q) + unit +
                      " (the plan's " + exactNumberText(plan.q.front()[j]) + " + " + exactNumberText(offset[j]) +
                      "), outside its limits [" + exactNumberText(model.lower[j]) + ", " +
                      exactNumberText(model.upper[j]) + "]" + unit);
      }
    }
  // an optimised finish is no longer a near-straight motion: its open loop amplifies the
  // integration's errors (docs/shooting.md), so a feedforward-only check of it can miss the goal
  if (plan.finish_coefficients.size() > 0 && cfg.kp == 0.0 && cfg.kd == 0.0)
    out.push_back(where + ": the plan ends with an optimised finish (finish optimal), which feedforward torques alone "
                          "track poorly (the open loop amplifies small errors); set the tracking gains kp and kd to track it");
  return out;
}

std::vector<std::string> planWarnings(const PlanResult& r, const PlanConfig& cfg, const Model& model) {
  std::vector<std::string> out;
  // which joint stopped the plan, and the option that steers the null-space motion off the limits
  if (r.stop_reason == StopReason::JointLimit && r.limit_joint >= 0 && r.limit_joint < model.njoints) {
    std::ostringstream w;
    w << "the plan stopped at " << jointLimitText(model, r.limit_joint, r.limit_upper)
      << " at t = " << (r.segments.empty() ? 0.0 : r.segments.back().t_end) << " s";
    if (!(cfg.limit_gain > 0.0))
      w << "; --limit-gain adds a null-space motion away from the limits (limit_gain, docs/cli.md)";
    out.push_back(w.str());
  }
  // the shooting's solved path crossed a limit (the timed plan, inside the limits, had no event)
  const ShootingReport& sh = r.shooting;
  // a solve that ended short of the goal with limit rows active on its path inside the limits:
  // the margin may hold a goal that is reachable inside the limits (docs/shooting.md)
  if (r.method == PlanMethod::Shooting && !r.goal_reached && !sh.margin_joints.empty() && sh.reason != StopReason::GoalReached) {
    std::string names;
    for (int j : sh.margin_joints)
      if (j >= 0 && j < model.njoints) names += (names.empty() ? "'" : ", '") + model.joint_names[j] + "'";
    out.push_back("the shooting ended short of the goal (" + std::string(toString(sh.reason)) +
                  ") with its path in the joint-limit margin of " + names +
                  " (0.05 rad or a tenth of the range inside the limits): the margin may hold it; "
                  "--shooting-limits=false solves without the margin's rows (the timed plan still stops at a limit)");
  }
  if (r.method == PlanMethod::Shooting && r.limit_joint < 0 && sh.best_inside_limits && sh.limit_joint >= 0 &&
      sh.limit_joint < model.njoints) {
    const std::string limit = jointLimitText(model, sh.limit_joint, sh.limit_upper);
    if (sh.stays_at_start)
      out.push_back("the plan holds its start: the shooting's last path crossed " + limit +
                    ", and no path it found inside the limits ends nearer the goal than the start (best_inside_limits)");
    else if (r.stop_reason == StopReason::JointLimit)
      out.push_back("the shooting reached the goal only along a path across " + limit +
                    ": the plan is the best path it found inside the limits (best_inside_limits)");
  }
  if (r.method == PlanMethod::Shooting && sh.line_segments == 0 && sh.line_reason == StopReason::JointLimit &&
      sh.line_limit_joint >= 0 && sh.line_limit_joint < model.njoints)
    out.push_back("the straight line stopped at " + jointLimitText(model, sh.line_limit_joint, sh.line_limit_upper) +
                  ": the plan is the shooting alone from q0 (line_segments 0)");
  if (r.frozen_blocks > 0) {
    std::ostringstream w;
    w << r.frozen_blocks
      << " RNS block(s) have an empty reaction null space (their coupling has full column "
         "rank: no motion of their joints is reactionless): their joints stay still"
      << (r.reaction.applied ? " in the reactionless part (the unprojected finish moves them)" : "");
    out.push_back(w.str());
  }
  // the damping happened in the reactionless part: its own counts, not the finish's
  const bool finished = r.reaction.applied;
  if (r.damped_rhs_evaluations > 0) {
    std::ostringstream w;
    w << "the projection was damped in " << r.damped_rhs_evaluations << " of "
      << (finished ? r.reaction.reactionless_rhs_evaluations : r.rhs_evaluations)
      << " right-hand sides (near a singularity: sigma ratio below "
      << "damping_threshold " << cfg.damping_threshold
      << "), where the motion is not reactionless: the base turned up to "
      << (finished ? r.reaction.reactionless_max_attitude_deviation : r.max_attitude_deviation) << " rad"
      << (finished ? " before the finish" : "");
    out.push_back(w.str());
  }
  // tf auto can choose a segment much shorter than sample_dt (a light, fast robot: tf 0.03 s
  // against the default 0.05 s): the trajectory is then the segment ends and events alone
  if (cfg.tf_auto && r.tf < kFewSamplesPerSegment * cfg.sample_dt) {
    std::ostringstream w;
    w << "tf auto chose tf " << r.tf << " s, shorter than " << kFewSamplesPerSegment << " sample_dt ("
      << cfg.sample_dt << " s): the plan has " << r.samples << " samples over " << r.segments.size()
      << " segment(s), mostly segment ends and events; for 100 samples per segment set sample_dt to "
      << r.tf / 100.0 << " s (tf auto then chooses the same tf)";
    out.push_back(w.str());
  }
  // asked for a finish that cannot run: the plan stopped mid-motion (a finish from rest would jump
  // the joint rates) or nothing moved (docs/shooting.md "When it runs")
  if (cfg.allow_reaction && !r.reaction.applied && !r.goal_reached &&
      (r.stop_reason == StopReason::JointLimit || r.stop_reason == StopReason::Singular ||
       r.stop_reason == StopReason::EmptyNullSpace))
    out.push_back("--allow-reaction: no finish after " + std::string(toString(r.stop_reason)) +
                  (r.stop_reason == StopReason::EmptyNullSpace
                       ? " (every RNS block is frozen: nothing reactionless moved; the whole move with reaction is --rns none)"
                   : r.shooting.stays_at_start
                       ? " (the plan holds its start: the solved paths crossed a joint limit; the whole move with reaction is --rns none)"
                       : " (the plan stopped mid-motion, and a finish from rest would jump the joint rates)"));
  if (r.reaction.directMoveTurnsLess()) {
    std::ostringstream w;
    w << "the direct joint-space move (--rns none) would turn the base less (" << r.reaction.direct_move_rotation
      << " rad) than this plan with its finish (" << r.reaction.reaction_rotation
      << " rad): the reactionless part saved nothing on this goal";
    out.push_back(w.str());
  }
  return out;
}

}  // namespace rnsim
