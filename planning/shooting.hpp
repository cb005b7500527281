#pragma once
/// \file shooting.hpp
/// Exact joint goals by shooting (PlanConfig::method = shooting). One segment whose desired rates
/// are the quartic profile times a polynomial drive,
///   zeta'(s) = g(s) sum_{k=0..K} c_k P_k(2s - 1),   g(s) = 30 s^2 (1 - s)^2,  s in [0, 1],
/// c_k in R^N, P_k Legendre (ReactionlessOde::setSegmentModes). Every candidate is reactionless by
/// construction (theta' = P(theta) zeta'), so only its end point moves with c. Integrated in s
/// (dtheta/ds = P(theta) zeta'(s): autonomous of tf), the end point theta(1; c) is driven to the
/// goal by Levenberg-Marquardt with minimum-norm steps (c has N (K + 1) unknowns for N equations).
/// The Jacobian d theta(1) / dc comes from CVODES forward sensitivities
/// (integrators/sensitivity_integrator.hpp): df/dc is analytic, g(s) P_k(2s - 1) P(theta) e_j, and
/// (df/dtheta) S is one N x N difference-quotient Jacobian per sensitivity call applied to every
/// column. It starts from c_0 = goal - start, c_k = 0 (the first RNS segment).
#include <string>
#include <vector>

#include "planning/planner.hpp"

namespace rnsim {

/// The integrator options of the shooting, for the solve and for the timed plan alike: the
/// plan's, with rtol at most 1e-12 and atol at most 1e-14 (the default goal tolerance of 1e-8
/// rad is about the global error of rtol 1e-10 over a segment: the timed plan would miss it by
/// the difference of two integrations).
IntegratorOptions shootingIntegratorOptions(const IntegratorOptions& plan);

/// The smallest goal_tol (rad) and ee_tol (m, rad) a shooting plan accepts: 100 times the solve's
/// rtol of 1e-12. Below it the end point's integration error is near the tolerance itself, so a
/// goal "reached" in the solve may be missed by the timed plan.
constexpr double kShootingToleranceFloor = 1e-10;

/// Solves for the drive of one segment from cfg.q0 to cfg.qf (cfg resolved for the model: every
/// joint given) to cfg.goalTolerance(), with cfg.modes, cfg.max_iterations and the integrator's
/// rtol / atol. NumericalError when even the start cannot be integrated.
/// With cfg.shooting_segments S > 1, S segments in a row, each starting where the last ended, are
/// solved together: the unknowns are every segment's coefficients (N x S(K+1), segment after
/// segment), the sensitivities carried across the segments' ends, and each segment starts from
/// c_0 = (qf - q0) / S. The report's segment_coefficients holds each drive, coefficients the last.
/// With cfg.ee_goals, the end condition is the end effectors' poses in the base frame (to
/// cfg.ee_tol) instead of qf, and the start is the reactionless resolved rate c_0 = (J P)^+ dx.
/// World-frame goals (cfg.ee_frame) are solved as goals relative to the system's centre of mass,
/// which stays put, with the base's attitude fixed at cfg.base.
/// theta_end, when given, receives theta(1) of the last accepted iterate.
ShootingReport solveShooting(const Model& model, const PlanConfig& cfg, VecX* theta_end = nullptr);

/// The straight-line segment's targets (ReactionlessOde::setSegmentLine) of Cartesian goals in
/// frame, from joint angles q0 with the base at base: base-frame goals as given; world goals as
/// goals relative to the centre of mass (as solveShooting takes them). Their start is where the
/// end effectors are at q0.
std::vector<LineTarget> lineTargets(const Model& model, const std::vector<EndEffectorGoal>& goals, EeFrame frame,
                                    const BasePose& base, const Eigen::Ref<const VecX>& q0);

/// The frame index of the end effector called name; InputError "ee_goal: 'NAME' is not an end
/// effector of MODEL (it has: ...)".
int endEffectorFrame(const Model& model, const std::string& name);

/// max over the goals of |p - p*| (m) and of the orientation error angle (rad) at theta, the end
/// effectors' poses in the base frame.
double endEffectorGoalError(const Model& model, const std::vector<EndEffectorGoal>& goals, const VecX& theta);

/// The same for cfg.ee_goals in cfg.ee_frame: base-frame goals as above; world-frame goals
/// against the world poses with the base at `base` (where the plan's base ended).
double endEffectorGoalError(const Model& model, const PlanConfig& cfg, const VecX& theta, const BasePose& base);

/// The end point theta(1; C) and, when S is given, its Jacobian d theta(1) / d vec(C) (N x N(K+1),
/// column k N + j for c_k of joint j), integrated as solveShooting does. For tests and benchmarks.
/// With cfg.shooting_segments S > 1, C is N x S(K+1) and theta(1) the last segment's end.
VecX shootingEndPoint(const Model& model, const PlanConfig& cfg, const MatX& coefficients, MatX* S = nullptr);

}  // namespace rnsim
