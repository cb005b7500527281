// The least-reaction finish (PlanConfig::allow_reaction): a reactionless plan that ends short of
// its joint goal gets one unprojected segment to the goal. Checked: the goal is reached; the base
// rotation the plan reports is the one an independent replay of its joint path integrates
// (momentum summed over bodies, the base quaternion integrated along the samples); momentum stays
// zero at every sample (summed over bodies); the reactionless part is the plan without the option
// bit for bit; the reported direct move is the plan `--rns none` gives; the torque-level
// simulation follows the finish with its own law.
#include <gtest/gtest.h>

#include <random>

#include "engine/error.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"
#include "planning/shooting.hpp"
#include "planning/simulation.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/plan_replay.hpp"
#include "tests/support/problems.hpp"

namespace rnsim {
namespace {

const std::vector<double> kStart = {0.0, 0.3, 0.5, 0.2, -0.3, 0.4, 0.0, 0.3, 0.5, 0.2, -0.3, 0.4};
// the arbitrary goal of shooting_test and the README's table: Extended RNS stalls 0.78 rad short
const std::vector<double> kGoal = {0.4, -0.3, 1.2, -0.6, 0.5, 1.0, -0.3, 0.8, -0.2, 0.7, 0.4, -0.6};

PlanConfig rnsConfig() {
  PlanConfig c;
  c.q0 = kStart;
  c.qf = kGoal;
  c.tf = 5.0;
  return c;
}

PlanConfig shootingConfig() {
  PlanConfig c = rnsConfig();
  c.method = PlanMethod::Shooting;
  c.modes = 0;
  c.max_iterations = 3;  // short of the goal: max_iterations (or shooting_singular)
  return c;
}

double maxAbs(const VecX& v) { return v.cwiseAbs().maxCoeff(); }

// largest |P| and |L| (about the CoM) over the samples, summed over bodies from each sample's
// base pose, base twist and joint rates
std::pair<double, double> maxMomentumBySum(const Model& model, const PlanResult& r) {
  Workspace ws(model);
  double P_max = 0.0, L_max = 0.0;
  const int n = model.njoints;
  for (std::size_t i = 0; i < r.time.size(); ++i) {
    BasePose base{r.state[i].head<3>(), r.state[i].segment<4>(3).normalized()};
    forwardKinematics(model, ws, base, r.state[i].tail(n));
    computeCoupling(model, ws);
    Vec6 twist;
    twist << r.sample[i].base_linear_velocity, r.sample[i].base_angular_velocity;
    computeBodyVelocities(model, ws, twist, r.sample[i].joint_velocity);
    Vec3 P, L;
    test::momentumBySum(model, ws, ws.r0 + ws.g, P, L);
    P_max = std::max(P_max, P.norm());
    L_max = std::max(L_max, L.norm());
  }
  return {P_max, L_max};
}

// everything a finished plan must satisfy, whatever the method
void checkFinishedPlan(const Model& model, const PlanConfig& cfg, const PlanResult& r, const PlanResult& plain) {
  const int n = model.njoints;
  const VecX qf = Eigen::Map<const VecX>(cfg.qf.data(), n);
  // the reactionless plan alone ended short, for a reason the finish completes
  ASSERT_FALSE(plain.goal_reached);
  EXPECT_TRUE(r.reaction.requested);
  EXPECT_TRUE(r.reaction.applied);
  EXPECT_EQ(r.reaction.reactionless_reason, plain.stop_reason) << toString(plain.stop_reason);
  EXPECT_EQ(r.reaction.reactionless_goal_error, plain.goal_error);
  EXPECT_GT(plain.goal_error, 10.0 * cfg.goalTolerance());
  // the goal is reached, by the last sample's joints
  EXPECT_EQ(r.stop_reason, StopReason::ReachedWithReaction) << toString(r.stop_reason);
  EXPECT_TRUE(r.goal_reached);
  EXPECT_LE(maxAbs(r.state.back().tail(n) - qf), cfg.goalTolerance());
  EXPECT_EQ(r.goal_error, maxAbs(r.state.back().tail(n) - qf));
  // one segment more than the reactionless plan, unprojected, continuing where it stopped
  ASSERT_EQ(r.segments.size(), plain.segments.size() + 1);
  for (std::size_t k = 0; k < plain.segments.size(); ++k) EXPECT_EQ(r.segments[k].rns, cfg.rns);
  const SegmentRecord& fin = r.segments.back();
  EXPECT_EQ(fin.rns, RnsMode::None);
  EXPECT_EQ(fin.q_start, plain.segments.back().q_end);
  EXPECT_EQ(fin.t_start, plain.segments.back().t_end);
  // an explicit tf: the finish runs at the plan's (tf auto times it on its own: AllowReactionTfAuto)
  if (!cfg.tf_auto) {
    EXPECT_EQ(r.reaction.finish_tf, r.tf);
  }
  EXPECT_LE(fin.t_end - fin.t_start, r.reaction.finish_tf * (1.0 + 1e-12));
  // the reactionless part is the plan without the option, bit for bit
  ASSERT_GT(r.time.size(), plain.time.size());
  for (std::size_t i = 0; i < plain.time.size(); ++i) {
    ASSERT_EQ(r.time[i], plain.time[i]) << i;
    ASSERT_EQ(r.state[i], plain.state[i]) << i;
    ASSERT_EQ(r.sample_event[i], plain.sample_event[i]) << i;
  }
  EXPECT_GT(r.time[plain.time.size()], plain.time.back());  // the finish's samples follow, none twice
  EXPECT_LT(plain.max_attitude_deviation, 1e-11);
  // the reported rotation: the end attitude against the start, and the base did turn
  const double end_rotation = ReactionlessOde::attitudeDeviation(r.state.back().segment<4>(3), cfg.base.quaternion);
  EXPECT_EQ(r.reaction.reaction_rotation, end_rotation);
  EXPECT_GT(r.reaction.reaction_rotation, 1e3 * plain.max_attitude_deviation + 1e-12);
  EXPECT_GE(r.max_attitude_deviation, r.reaction.reaction_rotation);
  // independent replay of the whole joint path: the attitudes the plan reports are the ones
  // momentum conservation gives (w0 = -Ht_b^-1 Ht_bm theta', from sums over bodies)
  Workspace ws(model);
  auto twist = [&](const BasePose& b, const VecX& th, const VecX& thd) {
    return test::zeroMomentumTwistBySum(model, ws, b, th, thd);
  };
  const test::ReplayError e = test::replayPlan(r, twist, 8);
  std::printf("[ measured ] replay vs plan: attitude %.3g rad, position %.3g m (plan rotation %.4g rad)\n",
              e.attitude, e.position, r.reaction.reaction_rotation);
  EXPECT_LT(e.attitude, 1e-6 * r.reaction.reaction_rotation + 1e-9);
  EXPECT_LT(e.position, 1e-6);
  // momentum stays zero, linear and angular, at every sample (summed over bodies)
  const auto [P, L] = maxMomentumBySum(model, r);
  EXPECT_LT(P, 1e-9);
  EXPECT_LT(L, 1e-9);
  // the direct move from the start is the plan `--rns none` gives
  PlanConfig direct = cfg;
  direct.method = PlanMethod::Rns;
  direct.rns = RnsMode::None;
  direct.max_segments = 1;
  direct.allow_reaction = false;
  direct.goal_tol = cfg.goalTolerance();
  if (cfg.method == PlanMethod::Shooting) direct.integrator = shootingIntegratorOptions(cfg.integrator);
  const PlanResult d = runPlan(model, direct);
  EXPECT_TRUE(d.goal_reached);
  EXPECT_EQ(r.reaction.direct_move_goal_reached, d.goal_reached);
  EXPECT_NEAR(r.reaction.direct_move_rotation,
              ReactionlessOde::attitudeDeviation(d.state.back().segment<4>(3), cfg.base.quaternion), 1e-14);
  EXPECT_NEAR(r.reaction.direct_move_max_attitude_deviation, d.max_attitude_deviation, 1e-14);
  std::printf("[ measured ] reactionless part left %.4g rad; finish turned the base %.4g rad (max %.4g); "
              "direct move %.4g rad (max %.4g)\n",
              plain.goal_error, r.reaction.reaction_rotation, r.max_attitude_deviation, r.reaction.direct_move_rotation,
              r.reaction.direct_move_max_attitude_deviation);
}

// the plan of cfg without the option, and with it (cfg.allow_reaction is set)
std::pair<PlanResult, PlanResult> plainAndFinished(const Model& model, PlanConfig& cfg) {
  cfg.allow_reaction = false;
  PlanResult plain = runPlan(model, cfg);
  cfg.allow_reaction = true;
  return {std::move(plain), runPlan(model, cfg)};
}

TEST(AllowReaction, AnExtendedRnsStallIsFinishedWithTheReplayedRotation) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = rnsConfig();
  const auto [plain, r] = plainAndFinished(model, cfg);
  EXPECT_TRUE(plain.stop_reason == StopReason::Stalled || plain.stop_reason == StopReason::MaxSegments)
      << toString(plain.stop_reason);
  // on this arbitrary goal nothing is saved (printed above; docs/shooting.md says why): no
  // comparison is asserted
  checkFinishedPlan(model, cfg, r, plain);
}

// every shipped model, Extended RNS (per arm and combined) from a random start toward a random
// goal, from a random initial attitude: finished, reached, the rotation the replayed one
class AllowReactionEveryModel : public ::testing::TestWithParam<std::tuple<std::string, RnsMode>> {};

TEST_P(AllowReactionEveryModel, ExtendedRnsIsFinished) {
  const auto [name, rns] = GetParam();
  const Model model = test::loadModel(name);
  std::mt19937 rng(29);
  PlanConfig cfg;
  cfg.q0 = test::randomJoints(model, rng, 0.3);
  cfg.qf = test::randomJoints(model, rng, 0.3);
  cfg.tf = 4.0;
  cfg.rns = rns;
  cfg.base.quaternion = test::randomQuaternion(rng);
  const auto [plain, r] = plainAndFinished(model, cfg);
  ASSERT_TRUE(plain.stop_reason == StopReason::Stalled || plain.stop_reason == StopReason::MaxSegments)
      << toString(plain.stop_reason);
  checkFinishedPlan(model, cfg, r, plain);
}

INSTANTIATE_TEST_SUITE_P(Models, AllowReactionEveryModel,
                         ::testing::Values(std::make_tuple("paper_dual6dof.urdf", RnsMode::Combined),
                                           std::make_tuple("kuka7_base.urdf", RnsMode::PerArm),
                                           std::make_tuple("tri_arm.urdf", RnsMode::PerArm),
                                           std::make_tuple("tri_arm.urdf", RnsMode::Combined)));

TEST(AllowReaction, AShootingPlanShortOfTheGoalIsFinished) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = shootingConfig();
  const auto [plain, r] = plainAndFinished(model, cfg);
  EXPECT_TRUE(plain.stop_reason == StopReason::MaxIterations || plain.stop_reason == StopReason::ShootingSingular)
      << toString(plain.stop_reason);
  EXPECT_EQ(r.shooting.reason, plain.shooting.reason);
  checkFinishedPlan(model, cfg, r, plain);
}

// a goal reactionless motion reaches (the end of a random drive), with too few iterations to
// get there: the finish has only the shooting's residual left to move, so it turns the base far
// less than the direct move, which moves the whole row-space part of goal - start
TEST(AllowReaction, NearAReachableGoalTheFinishTurnsTheBaseFarLessThanTheDirectMove) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PlanConfig cfg = shootingConfig();
  cfg.qf = kStart;
  cfg.modes = 3;
  MatX c(model.njoints, 3);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < model.njoints; ++j) c(j, k) = (k == 0 ? 1.0 : 0.5) * u(rng);
  const VecX goal = shootingEndPoint(model, cfg, c);
  cfg.qf.assign(goal.data(), goal.data() + goal.size());
  cfg.max_iterations = 2;
  const auto [plain, r] = plainAndFinished(model, cfg);
  checkFinishedPlan(model, cfg, r, plain);
  EXPECT_LT(r.reaction.reaction_rotation, 0.5 * r.reaction.direct_move_rotation);
  EXPECT_LT(r.max_attitude_deviation, 0.5 * r.reaction.direct_move_max_attitude_deviation);
}

// a frozen block (an antenna that cannot move reactionlessly) asked to move: the shooting ends
// out_of_reach with the arms at their goal, and the finish moves the antenna (and what is left of
// the arms) unprojected
TEST(AllowReaction, AFrozenBlockOutOfReachIsMovedByTheFinish) {
  const Model model = test::paperModelWithAntenna();
  PlanConfig cfg = shootingConfig();
  cfg.modes = 3;
  cfg.max_iterations = 50;
  cfg.qf = kStart;  // the arms stay: reachable
  cfg.q0.push_back(0.3);
  cfg.qf.push_back(-0.4);  // the antenna is asked to move 0.7 rad
  const auto [plain, r] = plainAndFinished(model, cfg);
  EXPECT_EQ(plain.stop_reason, StopReason::OutOfReach) << toString(plain.stop_reason);
  EXPECT_EQ(plain.state.back()[7 + model.njoints - 1], 0.3);  // the reactionless part left it
  checkFinishedPlan(model, cfg, r, plain);
  EXPECT_NEAR(r.state.back()[7 + model.njoints - 1], -0.4, cfg.goalTolerance());
}

// a goal reached without reaction: nothing is appended, the stop reason stays goal_reached, and
// the comparison is still reported (the plan's rotation at rounding level)
TEST(AllowReaction, AReachedGoalIsLeftAlone) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = rnsConfig();
  cfg.qf = kStart;
  cfg.qf[1] += 0.05;
  cfg.rns = RnsMode::None;  // reaches it: the direct move itself
  cfg.allow_reaction = true;
  const PlanResult r = runPlan(model, cfg);
  EXPECT_EQ(r.stop_reason, StopReason::GoalReached);
  EXPECT_TRUE(r.reaction.requested);
  EXPECT_FALSE(r.reaction.applied);
  EXPECT_EQ(r.segments.size(), 1u);
  EXPECT_EQ(r.reaction.reaction_rotation, r.reaction.direct_move_rotation);  // the same move
  EXPECT_GT(r.reaction.direct_move_rotation, 1e-6);
}

// the sweep's summary-only run gives the same summary as the sampled one
TEST(AllowReaction, SummaryOnlyGivesTheSameSummary) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = rnsConfig();
  cfg.max_segments = 3;
  cfg.allow_reaction = true;
  const PlanResult a = runPlan(model, cfg);
  const PlanResult b = runPlan(model, cfg, nullptr, PlanOutputs::SummaryOnly);
  ASSERT_TRUE(a.reaction.applied);
  EXPECT_EQ(a.stop_reason, b.stop_reason);
  EXPECT_EQ(a.goal_error, b.goal_error);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.reaction.reaction_rotation, b.reaction.reaction_rotation);
  EXPECT_EQ(a.reaction.direct_move_rotation, b.reaction.direct_move_rotation);
  EXPECT_EQ(a.max_attitude_deviation, b.max_attitude_deviation);
  EXPECT_EQ(a.max_angular_momentum, b.max_angular_momentum);
  EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations);
  EXPECT_TRUE(std::isnan(b.min_sigma_ratio));
}

// the torque-level simulation follows the plan through its finish: the plan-ode reference runs
// the finish segment unprojected (its own law: the straight line, or the optimal finish's drive),
// so the simulated base turns as the plan's does. The optimal finish's faster wrist motion makes
// the feedforward-only loop drift (measured: 5e-5 rad at its end, 2e-12 with these gains): PD gains
class AllowReactionSimulation : public ::testing::TestWithParam<FinishKind> {};

// the arbitrary goal, 3 Extended RNS segments then the finish of this kind, tight tolerances
PlanConfig finishConfig(FinishKind kind) {
  PlanConfig cfg = rnsConfig();
  cfg.max_segments = 3;
  cfg.allow_reaction = true;
  cfg.finish = kind;
  cfg.integrator.rtol = 1e-12;
  cfg.integrator.atol = 1e-14;
  return cfg;
}

// the simulation at tight tolerances, feedforward only or with PD gains
SimulateConfig tightSimulation(bool gains) {
  SimulateConfig sc;
  sc.integrator.rtol = 1e-12;
  sc.integrator.atol = 1e-14;
  if (gains) {
    sc.kp = 100.0;
    sc.kd = 20.0;
  }
  return sc;
}

TEST_P(AllowReactionSimulation, SimulationFollowsTheFinish) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  const PlanConfig cfg = finishConfig(GetParam());
  const PlanResult r = runPlan(model, cfg);
  ASSERT_TRUE(r.reaction.applied);
  const PlannedMotion plan = plannedMotionOf(cfg.resolvedFor(model), r);
  EXPECT_EQ(plan.finish_segment, static_cast<int>(r.segments.size()) - 1);
  EXPECT_EQ(plan.finish_coefficients.size() > 0, GetParam() == FinishKind::Optimal);
  const SimulateConfig sc = tightSimulation(GetParam() == FinishKind::Optimal);
  const SimulateResult s = runSimulation(model, plan, sc);
  ASSERT_EQ(s.time.size(), r.time.size());
  EXPECT_LT(s.max_tracking_error, 1e-7);
  EXPECT_TRUE(s.goal_reached);
  double attitude = 0.0;
  for (std::size_t i = 0; i < s.time.size(); ++i)
    attitude = std::max(attitude, ReactionlessOde::attitudeDeviation(s.state[i].segment<4>(3), r.state[i].segment<4>(3)));
  std::printf("[ measured ] simulated vs planned attitude: %.3g rad (plan turns %.4g rad)\n", attitude,
              r.reaction.reaction_rotation);
  EXPECT_LT(attitude, 1e-8);
  EXPECT_LT(s.max_angular_momentum, 1e-8);
  // the same plan simulated as if its finish were reactionless drifts off it: the law matters
  PlannedMotion wrong = plan;
  wrong.finish_segment = -1;
  const SimulateResult w = runSimulation(model, wrong, sc);
  EXPECT_GT(w.goal_error, 1e-3);
  if (GetParam() == FinishKind::Optimal) {  // and the optimal finish run as the straight line: the goal, another turn
    PlannedMotion line = plan;
    line.finish_coefficients.resize(0, 0);
    const SimulateResult l = runSimulation(model, line, sc);
    EXPECT_GT(ReactionlessOde::attitudeDeviation(l.state.back().segment<4>(3), r.state.back().segment<4>(3)), 1e-3);
  }
}

INSTANTIATE_TEST_SUITE_P(Finish, AllowReactionSimulation, ::testing::Values(FinishKind::Line, FinishKind::Optimal),
                         [](const ::testing::TestParamInfo<FinishKind>& i) { return std::string(toString(i.param)); });

// tf auto times the finish on its own path, by tf auto's rule: the reactionless part's tf would run
// the optimal finish's longer, bent path beyond the velocity and effort limits (ratios 1.40 and
// 6.1 on this goal, docs/shooting.md). Checked from the samples: over the finish every joint rate
// and torque is within the model's limits, and the largest of them is at 1 / (1 + tf_margin) of
// its limit (the shortest such tf, not a slower one); the summary's ratios are within 1 too; and
// the simulation runs the finish at its own length (at the plan's tf it drifts off)
class AllowReactionTfAuto : public ::testing::TestWithParam<FinishKind> {};

TEST_P(AllowReactionTfAuto, TheFinishIsTimedWithinTheLimits) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = finishConfig(GetParam());
  cfg.tf_auto = true;
  cfg.sample_dt = 0.002;  // some 500 samples over the finish: the peaks within 1e-5 or so
  const PlanResult r = runPlan(model, cfg);
  ASSERT_TRUE(r.reaction.applied);
  ASSERT_EQ(r.stop_reason, StopReason::ReachedWithReaction) << toString(r.stop_reason);
  const SegmentRecord& fin = r.segments.back();
  const int n = model.njoints;
  double velocity = 0.0, effort = 0.0;  // the finish's largest ratios, over its samples
  std::size_t count = 0;
  for (std::size_t i = 0; i < r.time.size(); ++i) {
    if (r.time[i] <= fin.t_start) continue;
    ++count;
    for (int j = 0; j < n; ++j) {
      velocity = std::max(velocity, std::abs(r.sample[i].joint_velocity[j]) / model.velocity_limit[j]);
      effort = std::max(effort, std::abs(r.sample[i].joint_torque[j]) / model.effort_limit[j]);
    }
  }
  ASSERT_GT(count, 200u);
  const double peak = std::max(velocity, std::sqrt(effort));  // rates as 1/tf, torques as 1/tf^2
  std::printf("[ measured ] %s finish: tf %.4g s (reactionless part %.4g s), velocity ratio %.4g, effort "
              "ratio %.4g over its samples; summary %.4g, %.4g\n",
              toString(GetParam()), r.reaction.finish_tf, r.tf, velocity, effort, r.max_velocity_ratio,
              r.max_effort_ratio);
  EXPECT_LE(velocity, 1.0);
  EXPECT_LE(effort, 1.0);
  EXPECT_NEAR(peak, 1.0 / (1.0 + cfg.tf_margin), 1e-3);
  EXPECT_LE(r.max_velocity_ratio, 1.0);
  EXPECT_LE(r.max_effort_ratio, 1.0);
  EXPECT_LE(fin.t_end - fin.t_start, r.reaction.finish_tf * (1.0 + 1e-12));
  // the sweep's summary-only run times it the same
  const PlanResult b = runPlan(model, cfg, nullptr, PlanOutputs::SummaryOnly);
  EXPECT_EQ(b.reaction.finish_tf, r.reaction.finish_tf);
  EXPECT_EQ(b.max_effort_ratio, r.max_effort_ratio);
  EXPECT_EQ(b.max_velocity_ratio, r.max_velocity_ratio);
  EXPECT_EQ(b.shortest_tf_within_limits, r.shortest_tf_within_limits);
  EXPECT_EQ(b.reaction.reaction_rotation, r.reaction.reaction_rotation);
  if (GetParam() == FinishKind::Optimal) {
    EXPECT_EQ(fin.t_end - fin.t_start, r.reaction.finish_tf);  // run to its end
    EXPECT_GT(r.reaction.finish_tf, 2.0 * r.tf);               // the bent path needs the longer time
  }
  // the simulation runs the finish at its own length (PD gains: see AllowReactionSimulation)
  const PlannedMotion plan = plannedMotionOf(cfg.resolvedFor(model), r);
  EXPECT_EQ(plan.finish_tf, r.reaction.finish_tf);
  const SimulateConfig sc = tightSimulation(true);
  // off the plan's samples (the reference drives the loop: tracking it is not following the plan)
  auto offPlan = [&](const SimulateResult& sim) {
    double d = 0.0;
    for (std::size_t i = 0; i < r.time.size(); ++i) d = std::max(d, maxAbs(sim.state[i].tail(n) - r.state[i].tail(n)));
    return d;
  };
  const SimulateResult s = runSimulation(model, plan, sc);
  ASSERT_EQ(s.time.size(), r.time.size());
  EXPECT_LT(offPlan(s), 1e-7);
  EXPECT_TRUE(s.goal_reached);
  PlannedMotion wrong = plan;
  wrong.finish_tf = 0.0;  // at the plan's tf
  const SimulateResult w = runSimulation(model, wrong, sc);
  ASSERT_EQ(w.time.size(), r.time.size());
  EXPECT_GT(offPlan(w), 1e-2);
}

INSTANTIATE_TEST_SUITE_P(Finish, AllowReactionTfAuto, ::testing::Values(FinishKind::Line, FinishKind::Optimal),
                         [](const ::testing::TestParamInfo<FinishKind>& i) { return std::string(toString(i.param)); });

TEST(AllowReaction, CartesianGoalsAreRefused) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = shootingConfig();
  cfg.qf.clear();
  cfg.ee_goals = parseEndEffectorGoals("arm_a_ee=0.7,1.3,-0.0176", "ee_goal");
  cfg.allow_reaction = true;
  try {
    runPlan(model, cfg);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("allow_reaction"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rnsim
