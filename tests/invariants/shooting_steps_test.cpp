// The shooting's step rule and its joint limits (planning/shooting.cpp, docs/shooting.md): goals of
// the shipped suites that the old rule missed in 50 iterations, the per-mode scaled trust region
// (shooting_scaling), and the limit rows that keep the solved path inside the joint limits
// (shooting_limits). Every reached goal is checked on the plan's own samples: the joint or
// end-effector goal by the last sample (forward kinematics), every sample against the limits, and
// the base by an independent replay (momentum summed over bodies).
#include <gtest/gtest.h>

#include <random>

#include "engine/kinematics.hpp"
#include "engine/model.hpp"
#include "planning/shooting.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/plan_replay.hpp"
#include "tests/support/problems.hpp"

namespace rnsim {
namespace {

const std::vector<double> kPaperStart = {0.0, 0.3, 0.5, 0.2, -0.3, 0.4, 0.0, 0.3, 0.5, 0.2, -0.3, 0.4};

PlanConfig shooting(const std::vector<double>& q0) {
  PlanConfig c;
  c.q0 = q0;
  c.qf = q0;
  c.method = PlanMethod::Shooting;
  c.tf = 5.0;
  return c;
}

// the base replayed from the samples: attitude within 1e-9 rad and position within 1e-7 m of the plan's
void expectReplayedReactionless(const Model& model, const PlanResult& r) {
  const test::ReplayError e = test::replayPlanBySum(model, r);
  EXPECT_LT(e.attitude, 1e-9);
  EXPECT_LT(e.position, 1e-7);
}

// the largest distance of any sample's joint beyond its limits (0 inside)
double beyondLimits(const Model& model, const PlanResult& r) {
  double worst = 0.0;
  for (const VecX& y : r.state)
    for (int j = 0; j < model.njoints; ++j) {
      const double q = y[7 + j];
      worst = std::max({worst, q - model.upper[j], model.lower[j] - q});
    }
  return worst;
}

// paper_reachable's case 158 (goal 58 of experiments/suites/paper_reachable.yaml): the old rule
// (a rejected step shrank the radius to a quarter of it) ended 1.2e-8 rad short after 50 iterations
TEST(ShootingSteps, PaperReachableCase158IsReachedWithinTheDefaultIterations) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = shooting(kPaperStart);
  cfg.qf = {-0.00012563495893544633, 0.30389784599462194, 0.35406170405221743, 0.4011492984568699,
            -0.15406006433159214,    -0.40618175814884533, -0.0001746864100463531, 0.30563928974262017,
            0.4032879212423168,      0.11411012576669102,  -0.5394324751976659,   1.006909655626874};
  for (const bool limits : {true, false}) {
    cfg.shooting_limits = limits;
    const PlanResult r = runPlan(model, cfg);
    EXPECT_EQ(r.stop_reason, StopReason::GoalReached) << toString(r.stop_reason) << " limits " << limits;
    EXPECT_LE(r.shooting.iterations, 50);
    const VecX end = r.state.back().tail(model.njoints);
    EXPECT_LE((end - Eigen::Map<const VecX>(cfg.qf.data(), model.njoints)).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_LT(r.max_attitude_deviation, 1e-11);
    expectReplayedReactionless(model, r);
    std::printf("[ measured ] limits %d: %d iterations\n", limits, r.shooting.iterations);
  }
}

// kuka7_cartesian's cases 18 and 72: 50 iterations of the unscaled radius crawl along the weakest
// direction (9e-4 m left); scaled per mode they are reached. The end effector checked by forward
// kinematics of the last sample
TEST(ShootingSteps, TheScaledTrustRegionReachesKukaCartesianCrawls) {
  const Model model = test::loadModel("kuka7_base.urdf");
  PlanConfig cfg = shooting({0.2, 0.4, -0.2, -0.8, 0.1, 0.5, 0.0});
  cfg.qf.clear();
  for (const Vec3& p : {Vec3(0.6586347801300929, 0.4823628567841052, 1.3902503533817614),
                       Vec3(0.7674420243604556, 0.5041768076717263, 1.2934375638147328)}) {
    EndEffectorGoal g;
    g.name = "tool0";
    g.position = p;
    cfg.ee_goals = {g};
    cfg.shooting_scaling = false;
    const PlanResult crawl = runPlan(model, cfg);
    EXPECT_FALSE(crawl.goal_reached);
    EXPECT_GT(crawl.ee_goal_error, 1e-5);
    cfg.shooting_scaling = true;
    const PlanResult r = runPlan(model, cfg);
    EXPECT_EQ(r.stop_reason, StopReason::GoalReached) << toString(r.stop_reason);
    Workspace ws(model);
    forwardKinematics(model, ws, BasePose{}, r.state.back().tail(model.njoints));
    EXPECT_LT((framePose(model, ws, endEffectorFrame(model, "tool0")).p - p).norm(), 1e-6);
    EXPECT_LE(beyondLimits(model, r), 0.0);
    EXPECT_LT(r.max_attitude_deviation, 1e-11);
    expectReplayedReactionless(model, r);
    std::printf("[ measured ] unscaled %.2g m after %d iterations; scaled: %d iterations\n", crawl.ee_goal_error,
                crawl.shooting.iterations, r.shooting.iterations);
  }
}

// Cartesian goals leave the joints free (12 joints, 6 rows): a joint that the unconstrained solve
// moves by more than 0.2 rad gets a limit halfway along that excursion. Without the limit rows the
// same solve's path crosses it and the timed plan stops there (joint_limit); with them the goal is
// reached along another path, every sample inside the limits
TEST(ShootingSteps, TheLimitRowsKeepTheSolvedPathInsideTheLimits) {
  Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = shooting(kPaperStart);
  cfg.qf.clear();
  cfg.shooting_limits = false;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatX c(model.njoints, 3);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < model.njoints; ++j) c(j, k) = (k == 0 ? 0.8 : 0.4) * u(rng);
  PlanConfig joint_cfg = shooting(kPaperStart);
  joint_cfg.modes = 2;
  const VecX target = shootingEndPoint(model, joint_cfg, c);
  Workspace ws(model);
  forwardKinematics(model, ws, BasePose{}, target);
  for (const std::string name : {"arm_a_ee", "arm_b_ee"}) {
    EndEffectorGoal g;
    g.name = name;
    g.position = framePose(model, ws, endEffectorFrame(model, name)).p;
    cfg.ee_goals.push_back(g);
  }
  const PlanResult free = runPlan(model, cfg);
  ASSERT_TRUE(free.goal_reached) << toString(free.stop_reason);
  // the joint the free path moves farthest from its start
  int joint = -1, side = 0;
  double excursion = 0.0;
  for (int j = 0; j < model.njoints; ++j)
    for (const VecX& y : free.state) {
      const double d = y[7 + j] - kPaperStart[static_cast<std::size_t>(j)];
      if (std::abs(d) > excursion) {
        excursion = std::abs(d);
        joint = j;
        side = d > 0.0 ? 1 : -1;
      }
    }
  ASSERT_GT(excursion, 0.2);
  const double start = kPaperStart[static_cast<std::size_t>(joint)];
  if (side > 0)
    setJointLimits(model, joint, model.lower[joint], start + 0.5 * excursion);
  else
    setJointLimits(model, joint, start - 0.5 * excursion, model.upper[joint]);
  std::printf("[ measured ] joint %d moves %.3f rad; its limit set at %.3f rad from the start\n", joint, excursion,
              0.5 * excursion);
  const PlanResult crossing = runPlan(model, cfg);
  EXPECT_EQ(crossing.stop_reason, StopReason::JointLimit) << toString(crossing.stop_reason);
  EXPECT_FALSE(crossing.goal_reached);
  cfg.shooting_limits = true;
  const PlanResult r = runPlan(model, cfg);
  EXPECT_EQ(r.stop_reason, StopReason::GoalReached) << toString(r.stop_reason);
  forwardKinematics(model, ws, BasePose{}, r.state.back().tail(model.njoints));
  for (const EndEffectorGoal& g : cfg.ee_goals)
    EXPECT_LT((framePose(model, ws, endEffectorFrame(model, g.name)).p - g.position).norm(), 1e-6) << g.name;
  EXPECT_LE(beyondLimits(model, r), 0.0);
  EXPECT_LT(r.max_attitude_deviation, 1e-11);
  expectReplayedReactionless(model, r);
  double nearest = 1e300;
  for (const VecX& y : r.state)
    nearest = std::min({nearest, model.upper[joint] - y[7 + joint], y[7 + joint] - model.lower[joint]});
  std::printf("[ measured ] with the limit rows: %d iterations, joint %d at least %.3f rad inside its limits\n",
              r.shooting.iterations, joint, nearest);
}

// A goal whose every path inside the limits is out of the solve's reach is not claimed: the paper
// model's Cartesian goal of docs/shooting.md whose unconstrained path crosses the +-pi limit
// (joint_limit, 0.069 m short). With the limit rows the path stays inside and the solve reports
// what it has left
TEST(ShootingSteps, AGoalBeyondTheLimitsIsReportedHonestly) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = shooting(kPaperStart);
  cfg.qf.clear();
  cfg.ee_goals = parseEndEffectorGoals("arm_a_ee=0.75,1.3,-0.0176;arm_b_ee=-0.75,-1.3,-0.0176", "ee_goal");
  cfg.cartesian_path = CartesianPath::Free;  // the shooting alone from q0 (the straight line reaches it: below)
  cfg.shooting_limits = false;
  const PlanResult crossing = runPlan(model, cfg);
  EXPECT_EQ(crossing.stop_reason, StopReason::JointLimit) << toString(crossing.stop_reason);
  EXPECT_EQ(crossing.shooting.reason, StopReason::GoalReached);  // the solve's path, across the limit
  cfg.shooting_limits = true;
  const PlanResult r = runPlan(model, cfg);
  EXPECT_FALSE(r.goal_reached);
  EXPECT_NE(r.stop_reason, StopReason::GoalReached);
  EXPECT_GT(r.ee_goal_error, cfg.ee_tol);
  EXPECT_LE(beyondLimits(model, r), 0.0);
  EXPECT_LT(r.max_attitude_deviation, 1e-11);
  std::printf("[ measured ] with the limit rows: %s, %.2g m left\n", toString(r.stop_reason), r.ee_goal_error);
  // the straight line first (the default), then the shooting from its end: a path inside the limits
  cfg.cartesian_path = CartesianPath::Line;
  const PlanResult line = runPlan(model, cfg);
  EXPECT_TRUE(line.goal_reached) << toString(line.stop_reason) << ", " << line.ee_goal_error << " m left";
  EXPECT_LE(endEffectorGoalError(model, cfg.ee_goals, line.state.back().tail(model.njoints)), cfg.ee_tol);  // last sample
  EXPECT_LE(beyondLimits(model, line), 0.0);
  EXPECT_LT(line.max_attitude_deviation, 1e-11);
}

}  // namespace
}  // namespace rnsim
