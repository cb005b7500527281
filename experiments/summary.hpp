#pragma once
/// \file summary.hpp
/// The JSON summaries `rnsim plan` and `rnsim simulate` print on stdout (one object each), built
/// here so that the Python binding (python/) returns the same keys and values.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "planning/planner.hpp"
#include "planning/simulation.hpp"

namespace rnsim {

/// `rnsim plan`'s summary of a run of cfg (the configuration it ran with, resolved) written to
/// out: out, goal_reached, stop_reason, goal_error, max_attitude_deviation, max_base_displacement,
/// max_angular_momentum, rhs_evaluations, steps, samples, wall_seconds, null_space_fraction,
/// segments, frozen_blocks, max_velocity_limit_ratio, max_effort_limit_ratio,
/// shortest_tf_within_limits, tf, tf_auto, method, and for shooting the object shooting (with
/// ee_goal_error and the line's report for Cartesian goals).
nlohmann::json planSummaryJson(const std::string& out, const PlanResult& r, const PlanConfig& cfg);

/// `rnsim simulate`'s summary: the shared fields above up to wall_seconds, then
/// max_tracking_error, max_joint_torque, max_effort_limit_ratio.
nlohmann::json simulateSummaryJson(const std::string& out, const SimulateResult& r);

/// The warnings `rnsim plan` prints on stderr after a run of cfg (each after "warning: "), which
/// the Python binding issues as rnsim.RnsimWarning: RNS blocks frozen, the projection damped
/// near a singularity, a least-reaction finish that turned the base more than the direct move,
/// tf auto choosing a segment shorter than 10 sample_dt (few samples), a stop at a joint limit
/// (naming the joint, model's).
std::vector<std::string> planWarnings(const PlanResult& r, const PlanConfig& cfg, const Model& model);

/// The warnings of a simulation before it runs, the same for `rnsim simulate` (stderr) and the
/// Python binding (rnsim.RnsimWarning): a plan with an optimised finish driven by feedforward
/// torques alone. `where` names the plan (its file).
std::vector<std::string> simulateWarnings(const Model& model, const PlannedMotion& plan, const SimulateConfig& cfg,
                                          const std::string& where);

/// The summary `rnsim plan` or `rnsim simulate` printed for the run a plan or simulation file
/// holds (out: path), rebuilt from the file (root attributes, /config/tf, /segments/rns_mode,
/// /shooting, the samples of /trajectory/time) and passed through the functions above: the same
/// keys, and the same values (wall_seconds is the run's, as the file records it). Files written
/// before the root attributes steps and tf_auto existed give 0 and false for them. Throws
/// InputError "FILE: /where: problem" for a missing or mistyped attribute or dataset. (Defined in
/// simulate.cpp, beside the plan file's reader it uses.)
nlohmann::json summaryJsonOfFile(const std::string& path);

}  // namespace rnsim
