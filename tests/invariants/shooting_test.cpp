// The shooting method (planning/shooting.hpp): CVODES sensitivities against central differences
// of whole integrations, the polynomial drive against the constant one and against finite
// differences of its rates, exact and reactionless goals by independent replay, and an honest
// report when the goal is out of reach.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <tuple>

#include "engine/error.hpp"
#include "engine/kinematics.hpp"
#include "experiments/summary.hpp"
#include "planning/shooting.hpp"
#include "planning/simulation.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/problems.hpp"
#include "tests/support/plan_replay.hpp"

namespace rnsim {
namespace {

const std::vector<double> kStart = {0.0, 0.3, 0.5, 0.2, -0.3, 0.4, 0.0, 0.3, 0.5, 0.2, -0.3, 0.4};

PlanConfig shootingConfig(int modes) {
  PlanConfig c;
  c.q0 = kStart;
  c.qf = kStart;
  c.method = PlanMethod::Shooting;
  c.modes = modes;
  c.tf = 5.0;
  return c;
}

// random drive coefficients (N x (modes + 1)): the constant one of size `amplitude`, the others half
MatX randomCoefficients(int n, int modes, double amplitude, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatX c(n, modes + 1);
  for (int k = 0; k <= modes; ++k)
    for (int j = 0; j < n; ++j) c(j, k) = amplitude * (k == 0 ? 1.0 : 0.5) * u(rng);
  return c;
}

// segments: shooting_segments, the sensitivities carried across the segments' ends (the columns of
// segment 1 then change only through (df/dtheta) S in segment 2)
class ShootingSensitivities : public ::testing::TestWithParam<int> {};

TEST_P(ShootingSensitivities, MatchCentralDifferencesOfWholeIntegrations) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = shootingConfig(2);
  cfg.integrator.rtol = 1e-12;
  cfg.integrator.atol = 1e-14;
  cfg.shooting_segments = GetParam();
  std::mt19937 rng(3);
  MatX c(model.njoints, 0);
  for (int k = 0; k < cfg.shooting_segments; ++k) {
    const MatX one = randomCoefficients(model.njoints, cfg.modes, 0.6, rng);
    c.conservativeResize(Eigen::NoChange, c.cols() + one.cols());
    c.rightCols(one.cols()) = one;
  }
  MatX S;
  shootingEndPoint(model, cfg, c, &S);
  ASSERT_EQ(S.rows(), model.njoints);
  ASSERT_EQ(S.cols(), model.njoints * (cfg.modes + 1) * cfg.shooting_segments);
  const double h = 1e-4;
  double worst = 0.0;
  for (int i = 0; i < S.cols(); ++i) {
    MatX cp = c, cm = c;
    cp.data()[i] += h;
    cm.data()[i] -= h;
    const VecX fd = (shootingEndPoint(model, cfg, cp) - shootingEndPoint(model, cfg, cm)) / (2.0 * h);
    worst = std::max(worst, (S.col(i) - fd).norm() / S.norm());
  }
  std::printf("[ measured ] max |S_i - central difference| / |S| = %.3g\n", worst);
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(S.norm(), 0.1);
}

INSTANTIATE_TEST_SUITE_P(Segments, ShootingSensitivities, ::testing::Values(1, 2));

// K = 0 with c_0 = goal - start is the RNS segment: the shooting's first residual is the single
// RNS segment's end error (the one integrated in s, the other in t)
TEST(Shooting, TheConstantDriveIsTheRnsSegment) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig rns;
  rns.q0 = kStart;
  rns.qf = {0.4, -0.3, 1.2, -0.6, 0.5, 1.0, -0.3, 0.8, -0.2, 0.7, 0.4, -0.6};
  rns.max_segments = 1;
  rns.tf = 7.0;
  const PlanResult r = runPlan(model, rns);
  PlanConfig sh = rns;
  sh.method = PlanMethod::Shooting;
  sh.modes = 0;
  MatX c(model.njoints, 1);
  for (int j = 0; j < model.njoints; ++j) c(j, 0) = rns.qf[j] - rns.q0[j];
  const VecX end = shootingEndPoint(model, sh, c);
  const VecX rns_end = r.state.back().tail(model.njoints);
  EXPECT_LT((end - rns_end).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_GT(r.goal_error, 0.1);  // and it is a real motion, short of the goal
}

// theta'' of a polynomial drive (jointAcceleration's d(drive)/dt term) against a central
// difference of theta' along the solution
TEST(Shooting, JointAccelerationOfThePolynomialDriveMatchesFiniteDifferences) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  std::mt19937 rng(5);
  for (const RnsMode mode : {RnsMode::PerArm, RnsMode::None}) {
    PlanConfig cfg = shootingConfig(3);
    cfg.rns = mode;
    ReactionlessOde ode(model, cfg.reactionlessOptions(model));
    const MatX c = randomCoefficients(model.njoints, 3, 0.8, rng);
    const double tf = 3.0;
    ode.setSegmentModes(1.0, tf, c, Eigen::Map<const VecX>(kStart.data(), model.njoints));
    VecX y(ode.size()), yd(ode.size()), yp(ode.size()), ym(ode.size()), qdd(model.njoints);
    y << 0, 0, 0, 1, 0, 0, 0, Eigen::Map<const VecX>(kStart.data(), model.njoints);
    for (const double s : {0.2, 0.55, 0.9}) {
      const double t = 1.0 + s * tf, h = 1e-5;
      ode.rates(t, y.data(), yd.data());
      ode.jointAcceleration(t, y.data(), qdd);
      VecX a = y + h * yd, b = y - h * yd;
      ode.rates(t + h, a.data(), yp.data());
      ode.rates(t - h, b.data(), ym.data());
      const VecX fd = (yp.tail(model.njoints) - ym.tail(model.njoints)) / (2.0 * h);
      EXPECT_LT((qdd - fd).norm(), 1e-6 * std::max(1.0, fd.norm())) << "s = " << s;
      EXPECT_GT(fd.norm(), 1e-3);
    }
  }
}

// the drive's basis against the closed forms P_0 = 1, P_1 = x, P_2 = (3x^2 - 1)/2,
// P_3 = (5x^3 - 3x)/2, P_4 = (35x^4 - 30x^2 + 3)/8, and their orthogonality on [-1, 1]
TEST(Shooting, LegendrePolynomialsAreTheClosedForms) {
  for (const double x : {-1.0, -0.7, -0.1, 0.0, 0.35, 0.9, 1.0}) {
    EXPECT_DOUBLE_EQ(ReactionlessOde::legendre(0, x), 1.0);
    EXPECT_DOUBLE_EQ(ReactionlessOde::legendre(1, x), x);
    EXPECT_NEAR(ReactionlessOde::legendre(2, x), (3 * x * x - 1) / 2, 1e-15);
    EXPECT_NEAR(ReactionlessOde::legendre(3, x), (5 * x * x * x - 3 * x) / 2, 1e-15);
    EXPECT_NEAR(ReactionlessOde::legendre(4, x), (35 * x * x * x * x - 30 * x * x + 3) / 8, 1e-15);
  }
  // integral of P_i P_j over [-1, 1] by the midpoint rule: 2 / (2i + 1) on the diagonal, 0 off it
  const int M = 20000;
  for (int i = 0; i <= 5; ++i)
    for (int j = 0; j <= 5; ++j) {
      double sum = 0.0;
      for (int k = 0; k < M; ++k) {
        const double x = -1.0 + (k + 0.5) * 2.0 / M;
        sum += ReactionlessOde::legendre(i, x) * ReactionlessOde::legendre(j, x) * 2.0 / M;
      }
      EXPECT_NEAR(sum, i == j ? 2.0 / (2 * i + 1) : 0.0, 1e-6) << i << " " << j;
    }
}

// independent replay: momentum summed over bodies, the base integrated along the samples, within
// 1e-9 rad and 1e-7 m of the plan's base
void expectReplayedReactionless(const Model& model, const PlanResult& r) {
  const test::ReplayError e = test::replayPlanBySum(model, r);
  EXPECT_LT(e.attitude, 1e-9);
  EXPECT_LT(e.position, 1e-7);
}

// seed, and the Jacobian by adjoints (PlanConfig::shooting_adjoint) instead of forward sensitivities
class ReachableGoal : public ::testing::TestWithParam<std::tuple<int, bool>> {};

// a goal that reactionless motion reaches (the end point of a random polynomial drive): reached to
// 1e-8 rad, the base attitude at rounding level in the plan and in an independent replay
TEST_P(ReachableGoal, IsReachedExactlyWithoutTurningTheBase) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  std::mt19937 rng(std::get<0>(GetParam()));
  PlanConfig cfg = shootingConfig(3);
  const VecX goal = shootingEndPoint(model, cfg, randomCoefficients(model.njoints, 2, 1.0, rng));
  cfg.qf.assign(goal.data(), goal.data() + goal.size());
  cfg.shooting_adjoint = std::get<1>(GetParam());
  const PlanResult r = runPlan(model, cfg);
  EXPECT_GT(r.shooting.sensitivity_evaluations, 0);
  EXPECT_EQ(r.method, PlanMethod::Shooting);
  EXPECT_EQ(r.stop_reason, StopReason::GoalReached) << toString(r.stop_reason);
  EXPECT_TRUE(r.goal_reached);
  EXPECT_LE(r.goal_error, 1e-8);
  EXPECT_EQ(r.shooting.reason, StopReason::GoalReached);
  EXPECT_LE(r.shooting.residual, 1e-8);
  EXPECT_EQ(r.shooting.residuals.size(), static_cast<std::size_t>(r.shooting.accepted + 1));
  EXPECT_LT(r.max_attitude_deviation, 1e-11);
  EXPECT_GT(r.max_base_displacement, 1e-5);  // angular coupling: the base translates
  // the segment runs its whole length and ends at rest (no goal event on the way)
  EXPECT_NEAR(r.time.back(), cfg.tf, 1e-9);
  EXPECT_LT(r.sample.back().joint_velocity.norm(), 1e-9);
  expectReplayedReactionless(model, r);
}

INSTANTIATE_TEST_SUITE_P(Seeds, ReachableGoal, ::testing::Combine(::testing::Values(11, 12, 13), ::testing::Bool()));

// a solve whose trust region shrinks to nothing before its iterations run out says so: stalled,
// not max_iterations (an arbitrary goal of experiments/suites/paper_arbitrary.yaml, case 150.
// With a rejected step's radius a quarter of it no step lowered the residual after 48 of 50
// iterations; with half of it, the rule now, after 290, so 400 are allowed here)
TEST(Shooting, ASolveWithNoStepLeftStopsStalledBeforeItsIterationsRunOut) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = shootingConfig(3);
  cfg.q0 = {0.0, 0.3, 0.5, 0.2, -0.3, 0.4, 0.0, 0.3, 0.5, 0.2, -0.3, 0.4};
  cfg.qf = {0.8007544474110164, -0.27394104821385734, 0.3762577060407828, 0.9946725401456085,
            0.559186910011336,  1.3722652038497776,   -0.4393592826381634, 1.132311981872235,
            1.2978132130412554, -0.39586085656016023, -0.924307755801671, -0.39733238809537574};
  cfg.max_iterations = 400;
  const PlanResult r = runPlan(model, cfg);
  EXPECT_FALSE(r.goal_reached);
  EXPECT_LT(r.shooting.iterations, cfg.max_iterations);
  EXPECT_EQ(r.shooting.jacobian_rank, model.njoints);
  EXPECT_EQ(r.shooting.reason, StopReason::Stalled) << toString(r.shooting.reason);
  EXPECT_GT(r.shooting.residual, cfg.goalTolerance());
}

// at the smallest goal tolerance shooting accepts (kShootingToleranceFloor), a goal the solve
// claims is one the timed plan reaches: its error is measured on the timed plan's last sample,
// an integration separate from the solve's
TEST(Shooting, AtTheToleranceFloorTheTimedPlanConfirmsTheGoal) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  for (const int seed : {21, 22, 23}) {
    std::mt19937 rng(seed);
    PlanConfig cfg = shootingConfig(3);
    const VecX goal = shootingEndPoint(model, cfg, randomCoefficients(model.njoints, 2, 1.0, rng));
    cfg.qf.assign(goal.data(), goal.data() + goal.size());
    cfg.goal_tol = kShootingToleranceFloor;
    const PlanResult r = runPlan(model, cfg);
    EXPECT_EQ(r.stop_reason, StopReason::GoalReached) << "seed " << seed << ": " << toString(r.stop_reason);
    EXPECT_LE(r.shooting.residual, kShootingToleranceFloor) << "seed " << seed;
    const VecX end = r.state.back().tail(model.njoints);  // [r0, q0, theta]
    EXPECT_LE((end - goal).cwiseAbs().maxCoeff(), kShootingToleranceFloor) << "seed " << seed;
  }
  PlanConfig below = shootingConfig(3);
  below.goal_tol = 0.5 * kShootingToleranceFloor;
  below.qf = below.q0;
  EXPECT_THROW(below.validate(model), InputError);
}

// shootingConfig(3) toward a reachable goal: the end point of a random drive (seed)
PlanConfig reachableGoalConfig(const Model& model, int seed, VecX& goal) {
  std::mt19937 rng(seed);
  PlanConfig cfg = shootingConfig(3);
  goal = shootingEndPoint(model, cfg, randomCoefficients(model.njoints, 2, 1.0, rng));
  cfg.qf.assign(goal.data(), goal.data() + goal.size());
  return cfg;
}

// the samples of r at time t (within 1e-9 s): every one there (a segment's end and the next one's start
// are one sample)
std::vector<std::size_t> samplesAt(const PlanResult& r, double t) {
  std::vector<std::size_t> at;
  for (std::size_t i = 0; i < r.time.size(); ++i)
    if (std::abs(r.time[i] - t) <= 1e-9) at.push_back(i);
  return at;
}

// the plan replayed independently (momentum summed over bodies, the base integrated along the
// samples) and simulated at torque level with the plan-ode reference (each segment's own law)
void expectReactionlessAndSimulated(const Model& model, const PlanConfig& cfg, const PlanResult& r) {
  expectReplayedReactionless(model, r);
  SimulateConfig sc;
  sc.integrator.rtol = 1e-12;
  sc.integrator.atol = 1e-14;
  const SimulateResult sim = runSimulation(model, plannedMotionOf(cfg.resolvedFor(model), r), sc);
  EXPECT_LT(sim.max_tracking_error, 1e-7);
  EXPECT_TRUE(sim.goal_reached);  // within goal_tol of the plan's end
}

// two shooting segments (shooting_segments 2): the goal reached to 1e-8 rad by the last sample,
// the base attitude at rounding level by independent replay, both segments with their own drive,
// the joints at rest where they meet
TEST(Shooting, TwoSegmentsReachAReachableGoalAtRestBetween) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  VecX goal;
  PlanConfig cfg = reachableGoalConfig(model, 11, goal);
  cfg.shooting_segments = 2;
  EXPECT_TRUE(cfg.shooting_adjoint);  // the default, but two segments run forward sensitivities:
  EXPECT_FALSE(cfg.resolvedFor(model).shooting_adjoint);  // what the files record
  const PlanResult r = runPlan(model, cfg);
  EXPECT_EQ(r.stop_reason, StopReason::GoalReached) << toString(r.stop_reason);
  EXPECT_TRUE(r.goal_reached);
  const VecX end = r.state.back().tail(model.njoints);
  EXPECT_LE((end - goal).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_NEAR(r.goal_error, (end - goal).cwiseAbs().maxCoeff(), 1e-15);
  ASSERT_EQ(r.segments.size(), 2u);
  ASSERT_EQ(r.shooting.segment_coefficients.size(), 2u);
  EXPECT_EQ(r.shooting.rns_segments, 0);
  EXPECT_GT((r.shooting.segment_coefficients[0] - r.shooting.segment_coefficients[1]).norm(), 1e-6);
  EXPECT_NEAR(r.segments[0].t_end, cfg.tf, 1e-9);
  EXPECT_NEAR(r.segments[1].t_end, 2.0 * cfg.tf, 1e-9);
  EXPECT_EQ(r.segments[0].q_end, r.segments[1].q_start);
  // at rest where the segments meet (one sample there) and at the end
  const std::vector<std::size_t> mid = samplesAt(r, cfg.tf);
  ASSERT_EQ(mid.size(), 1u);
  EXPECT_LT(r.sample[mid[0]].joint_velocity.norm(), 1e-9);
  EXPECT_LT(r.sample.back().joint_velocity.norm(), 1e-9);
  // and moving in between, in both segments
  EXPECT_GT(r.sample[samplesAt(r, 0.5 * cfg.tf).at(0)].joint_velocity.norm(), 1e-3);
  EXPECT_GT(r.sample[samplesAt(r, 1.5 * cfg.tf).at(0)].joint_velocity.norm(), 1e-3);
  EXPECT_LT(r.max_attitude_deviation, 1e-11);
  expectReactionlessAndSimulated(model, cfg, r);
  // simulated with the first drive in both segments, the plan-ode reference leaves the plan
  PlannedMotion wrong = plannedMotionOf(cfg.resolvedFor(model), r);
  ASSERT_EQ(wrong.segment_coefficients.size(), 2u);
  wrong.segment_coefficients[1] = wrong.segment_coefficients[0];
  EXPECT_GT(runSimulation(model, wrong, SimulateConfig{}).goal_error, 1e-3);
}

// shooting_start rns: the plan's first segments are Extended RNS's (the rns plan's own, at the
// shooting's tolerances), then one shooting segment from where it stalled. The error RNS leaves
// lies in the coupling's row space, which the projection cancels: the shooting's first drive,
// c_0 = qf - a, hardly moves, and the goal is not reached (docs/shooting.md: 0 of 10 suite goals).
// Reported honestly, and still without turning the base
TEST(Shooting, StartingFromExtendedRnsShootsFromWhereItStopped) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  VecX goal;
  PlanConfig cfg = reachableGoalConfig(model, 12, goal);
  cfg.shooting_start = ShootingStart::Rns;
  const PlanResult r = runPlan(model, cfg);
  PlanConfig rns = cfg;
  rns.method = PlanMethod::Rns;
  rns.shooting_start = ShootingStart::Direct;
  rns.goal_tol = cfg.goalTolerance();
  rns.integrator = shootingIntegratorOptions(cfg.integrator);
  const PlanResult alone = runPlan(model, rns);
  ASSERT_FALSE(alone.goal_reached);
  ASSERT_EQ(r.shooting.rns_segments, static_cast<int>(alone.segments.size()));
  ASSERT_EQ(r.segments.size(), alone.segments.size() + 1);
  for (std::size_t k = 0; k < alone.segments.size(); ++k) EXPECT_EQ(r.segments[k].q_end, alone.segments[k].q_end) << k;
  EXPECT_EQ(r.segments.back().q_start, alone.segments.back().q_end);
  EXPECT_EQ(r.shooting.start, ShootingStart::Rns);
  ASSERT_EQ(r.shooting.segment_coefficients.size(), 1u);
  // not reached, and not claimed
  EXPECT_FALSE(r.goal_reached);
  EXPECT_TRUE(r.stop_reason == StopReason::ShootingSingular || r.stop_reason == StopReason::MaxIterations ||
              r.stop_reason == StopReason::Stalled)
      << toString(r.stop_reason);
  EXPECT_EQ(r.shooting.reason, r.stop_reason);
  const VecX end = r.state.back().tail(model.njoints);
  EXPECT_NEAR(r.goal_error, (end - goal).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_GT(r.goal_error, cfg.goalTolerance());
  EXPECT_NEAR(r.shooting.residual, r.goal_error, 1e-7);
  EXPECT_LT(r.sample.back().joint_velocity.norm(), 1e-9);
  EXPECT_LT(r.max_attitude_deviation, 1e-11);
  expectReactionlessAndSimulated(model, cfg, r);
}

// an arbitrary goal with a poor drive family and few iterations: no success claimed, the reason
// given, the residual reported, and still no base rotation
TEST(Shooting, AnArbitraryGoalIsReportedHonestly) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = shootingConfig(0);
  cfg.qf = {0.4, -0.3, 1.2, -0.6, 0.5, 1.0, -0.3, 0.8, -0.2, 0.7, 0.4, -0.6};
  cfg.max_iterations = 3;
  const PlanResult r = runPlan(model, cfg);
  EXPECT_FALSE(r.goal_reached);
  EXPECT_GT(r.goal_error, cfg.goalTolerance());
  EXPECT_TRUE(r.stop_reason == StopReason::MaxIterations || r.stop_reason == StopReason::ShootingSingular)
      << toString(r.stop_reason);
  EXPECT_EQ(r.shooting.reason, r.stop_reason);
  EXPECT_LE(r.shooting.iterations, 3);
  // the reported residual is the timed path's end error, to integration accuracy
  EXPECT_NEAR(r.shooting.residual, r.goal_error, 1e-7);
  EXPECT_LT(r.max_attitude_deviation, 1e-11);
}

// A solve whose last iterate's path crosses a joint limit (here a slider that starts at its
// lower limit, or just above it) returns the best iterate inside the limits: the timed plan runs
// to its end instead of stopping at the limit mid-motion, farther from the goal than it started.
// Just above the limit, the iterates' paths dip below it and come back between the solve's limit
// samples (by 3.5e-6 m within the first of 16): such an iterate does not count as inside either
TEST(Shooting, ASolveEndingAcrossALimitReturnsTheBestPathInsideTheLimits) {
  const Model model = test::loadModel(test::sourcePath("tests/models/odd_two_arms.urdf"));
  for (const double slider : {0.0, 1e-13, 1e-8, 3e-6}) {
    SCOPED_TRACE("slider starting at " + std::to_string(slider));
    PlanConfig cfg;
    cfg.method = PlanMethod::Shooting;
    cfg.rns = RnsMode::Combined;
    cfg.q0 = {0, 0, slider, 0, 0, 0};  // the joints that mimic none; the slider l_j3 at or near its lower limit 0
    cfg.qf = {0.1, 0.2, 0.15, -0.1, 0.1, 0.1};
    cfg.tf = 10.0;
    const PlanConfig full = cfg.resolvedFor(model);
    const PlanResult r = runPlan(model, cfg);
    double start_error = 0.0;
    for (int j = 0; j < model.njoints; ++j) start_error = std::max(start_error, std::abs(full.qf[j] - full.q0[j]));
    ASSERT_TRUE(r.shooting.best_inside_limits) << toString(r.stop_reason);
    EXPECT_NE(r.stop_reason, StopReason::JointLimit);
    EXPECT_FALSE(r.goal_reached);
    EXPECT_LE(r.goal_error, start_error);
    // the reported residual is the written plan's end error, to integration accuracy
    EXPECT_NEAR(r.shooting.residual, r.goal_error, 1e-7);
    // it is one of the accepted iterates (its residual integrated again at the solve's tolerance)
    double nearest = 1e300;
    for (const double x : r.shooting.residuals) nearest = std::min(nearest, std::abs(x - r.shooting.residual));
    EXPECT_LT(nearest, 1e-7);
    // every sample inside the limits, by the samples themselves, the slider included
    const int off = static_cast<int>(r.state.front().size()) - model.njoints;
    for (const VecX& x : r.state)
      for (int j = 0; j < model.njoints; ++j) {
        EXPECT_GE(x[off + j], model.lower[j] - 1e-9) << model.joint_names[j];
        EXPECT_LE(x[off + j], model.upper[j] + 1e-9) << model.joint_names[j];
      }
    EXPECT_LT(r.max_attitude_deviation, 1e-11);
  }
}

// nothing can move (the default per-arm blocks of odd_two_arms are both frozen: their couplings
// have full column rank): the shooting stops as the RNS method does, empty_null_space at the
// start, the base and joints still (it crashed in the SVD of a solve with no residual rows)
TEST(Shooting, NothingThatCanMoveStopsAsTheRnsMethodDoes) {
  const Model model = test::loadModel(test::sourcePath("tests/models/odd_two_arms.urdf"));
  PlanConfig cfg;
  cfg.q0 = {0, 0, 0.1, 0, 0, 0};
  cfg.qf = {0.1, 0, 0.1, 0, 0, 0};
  cfg.tf = 10.0;
  const PlanResult rns = runPlan(model, cfg);
  ASSERT_EQ(rns.stop_reason, StopReason::EmptyNullSpace);
  for (const int segments : {1, 2}) {
    cfg.method = PlanMethod::Shooting;
    cfg.shooting_segments = segments;
    const PlanResult r = runPlan(model, cfg);
    EXPECT_EQ(r.stop_reason, StopReason::EmptyNullSpace) << toString(r.stop_reason);
    EXPECT_EQ(r.shooting.reason, StopReason::EmptyNullSpace);
    EXPECT_EQ(r.goal_error, rns.goal_error);
    EXPECT_EQ(r.shooting.residual, r.goal_error);
    for (const VecX& y : r.state) EXPECT_EQ(y.tail(model.njoints), r.state.front().tail(model.njoints));
    EXPECT_EQ(r.max_attitude_deviation, 0.0);
  }
}

// nothing can move and the start is the goal (within goal_tol): the shooting ends goal_reached at
// its start as the RNS method does (it ended empty_null_space, exit 3, its solve saying
// goal_reached), 1 and 2 segments
TEST(Shooting, NothingThatCanMoveAtTheGoalIsThereAsTheRnsMethodSays) {
  const Model model = test::loadModel(test::sourcePath("tests/models/odd_two_arms.urdf"));
  PlanConfig cfg;
  cfg.q0 = {0, 0, 0.1, 0, 0, 0};
  cfg.qf = {0, 0, 0.1, 0, 0, 0.5e-8};
  cfg.tf = 10.0;
  cfg.goal_tol = 1e-8;
  const PlanResult rns = runPlan(model, cfg);
  ASSERT_EQ(rns.stop_reason, StopReason::GoalReached);
  ASSERT_TRUE(rns.goal_reached);
  for (const int segments : {1, 2}) {
    cfg.method = PlanMethod::Shooting;
    cfg.shooting_segments = segments;
    const PlanResult r = runPlan(model, cfg);
    EXPECT_EQ(r.stop_reason, StopReason::GoalReached) << toString(r.stop_reason);
    EXPECT_TRUE(r.goal_reached);
    EXPECT_EQ(r.shooting.reason, StopReason::GoalReached);
    EXPECT_EQ(r.goal_error, rns.goal_error);
    EXPECT_EQ(r.state.size(), 1u);
  }
  cfg.qf[5] = 2e-8;  // just beyond goal_tol: still nothing to do but stop
  const PlanResult r = runPlan(model, cfg);
  EXPECT_EQ(r.stop_reason, StopReason::EmptyNullSpace) << toString(r.stop_reason);
  EXPECT_FALSE(r.goal_reached);
}

// a start the singularity watch already stops (singular_stop above the start's sigma ratio): the
// plan ends at its first sample as `singular`, without spending the solve's iterations on a path
// that would not run (it used to run all of them, about 90 s, before stopping there)
TEST(Shooting, ASingularStartStopsBeforeTheSolve) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = shootingConfig(3);
  cfg.qf = {0.4, -0.3, 1.2, -0.6, 0.5, 1.0, -0.3, 0.8, -0.2, 0.7, 0.4, -0.6};
  cfg.singular_stop = 0.999;  // every pose is closer to a singularity than that
  const PlanResult r = runPlan(model, cfg);
  EXPECT_EQ(r.stop_reason, StopReason::Singular) << toString(r.stop_reason);
  EXPECT_EQ(r.shooting.reason, StopReason::Singular);
  EXPECT_EQ(r.shooting.iterations, 0);
  EXPECT_EQ(r.shooting.integrations, 0);
  ASSERT_FALSE(r.sample_event.empty());
  EXPECT_EQ(r.sample_event.front(), 1 + ReactionlessOde::Singular);
  EXPECT_FALSE(r.goal_reached);
  // the reported residual is the start's goal error
  const VecX q0 = Eigen::Map<const VecX>(cfg.q0.data(), model.njoints);
  const VecX qf = Eigen::Map<const VecX>(cfg.qf.data(), model.njoints);
  EXPECT_EQ(r.shooting.residual, (qf - q0).cwiseAbs().maxCoeff());
  EXPECT_NEAR(r.goal_error, r.shooting.residual, 1e-15);
}

// a frozen block (an antenna whose coupling has full column rank: it cannot move reactionlessly)
// is left out of the residual, so the Jacobian keeps full rank over the joints that can move: the
// arms reach their goal exactly; the antenna asked to move is reported out_of_reach with its error
TEST(Shooting, AFrozenBlockIsLeftOutOfTheSolveAndReportedOutOfReach) {
  const Model model = test::paperModelWithAntenna();
  const Model plain = test::loadModel("paper_dual6dof.urdf");
  const int na = plain.njoints;
  std::mt19937 rng(21);
  PlanConfig cfg = shootingConfig(3);
  cfg.q0.push_back(0.3);
  cfg.qf.push_back(0.3);
  // the arms' goal: where a random drive of this model ends (the antenna's drive does nothing)
  const VecX drive_end = shootingEndPoint(model, cfg, randomCoefficients(model.njoints, 3, 0.6, rng));
  ASSERT_EQ(drive_end[na], 0.3);
  const VecX arm_goal = drive_end.head(na);
  cfg.qf.assign(drive_end.data(), drive_end.data() + model.njoints);  // the antenna stays: reachable
  const PlanResult still = runPlan(model, cfg);
  EXPECT_EQ(still.stop_reason, StopReason::GoalReached) << toString(still.stop_reason);
  EXPECT_EQ(still.shooting.residual_rows, na);
  EXPECT_EQ(still.shooting.jacobian_rank, na);
  EXPECT_LE(still.goal_error, 1e-8);
  EXPECT_EQ(still.frozen_blocks, 1);

  cfg.qf.back() = -0.4;  // the antenna is asked to move 0.7 rad
  const PlanResult r = runPlan(model, cfg);
  EXPECT_EQ(r.stop_reason, StopReason::OutOfReach) << toString(r.stop_reason);
  EXPECT_EQ(r.shooting.reason, StopReason::OutOfReach);
  EXPECT_FALSE(r.goal_reached);
  EXPECT_NEAR(r.shooting.residual, 0.7, 1e-15);
  EXPECT_NEAR(r.goal_error, 0.7, 1e-15);
  // the arms still end at their goals, the antenna where it started, the base unturned
  const VecX end = r.state.back().tail(model.njoints);
  EXPECT_LE((end.head(na) - arm_goal).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_EQ(end[na], 0.3);
  EXPECT_LT(r.max_attitude_deviation, 1e-11);
}

// base-frame pose of an end effector at theta (forward kinematics with the base at the origin)
Pose endEffectorPose(const Model& model, const std::string& name, const VecX& theta) {
  Workspace ws(model);
  forwardKinematics(model, ws, BasePose{}, theta);
  return framePose(model, ws, endEffectorFrame(model, name));
}

// Cartesian goals that a reactionless motion reaches (the end effectors' poses at the end of a
// random polynomial drive): reached to ee_tol by forward kinematics of the plan's last sample, the
// base attitude at rounding level
TEST(Shooting, ReachableCartesianGoalsAreReached) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  std::mt19937 rng(21);
  PlanConfig cfg = shootingConfig(3);
  const VecX target = shootingEndPoint(model, cfg, randomCoefficients(model.njoints, 2, 0.8, rng));
  for (const bool orientation : {false, true}) {
    cfg.ee_goals.clear();
    for (const std::string name : {"arm_a_ee", "arm_b_ee"}) {
      const Pose X = endEffectorPose(model, name, target);
      EndEffectorGoal g;
      g.name = name;
      g.position = X.p;
      if (orientation && name == "arm_a_ee") {
        const Eigen::Quaterniond q(X.R);
        g.has_orientation = true;
        g.quaternion = Vec4(q.w(), q.x(), q.y(), q.z());
      }
      cfg.ee_goals.push_back(g);
    }
    cfg.qf.clear();  // no joint goal: the joints end where the solve puts them
    cfg.max_iterations = orientation ? 80 : 30;
    for (const bool adjoint : {false, true}) {
      cfg.shooting_adjoint = adjoint;
      const PlanResult r = runPlan(model, cfg);
      EXPECT_EQ(r.stop_reason, StopReason::GoalReached)
          << toString(r.stop_reason) << " orientation " << orientation << " adjoint " << adjoint;
      EXPECT_LE(r.ee_goal_error, cfg.ee_tol);
      const VecX end = r.state.back().tail(model.njoints);
      for (const EndEffectorGoal& g : cfg.ee_goals) {
        const Pose X = endEffectorPose(model, g.name, end);
        EXPECT_LT((X.p - g.position).norm(), 1e-6) << g.name;
        if (g.has_orientation) {
          const Eigen::AngleAxisd e(Mat3(X.R * rotationFromQuaternion(g.quaternion).transpose()));
          EXPECT_LT(std::abs(e.angle()), 1e-6) << g.name;
        }
      }
      EXPECT_LT(r.max_attitude_deviation, 1e-11);
    }
  }
}

// world-frame Cartesian goals (ee_frame world): the end effectors' world poses where a joint-goal
// shooting plan ended, from a base off the origin and turned; planned from the same start as
// world goals, they are reached where the base really ends (forward kinematics of the last
// sample with its base pose), though the base translated on the way (so a base-frame reading of
// the same numbers would be far off)
TEST(Shooting, WorldFrameCartesianGoalsAreReachedWhereTheBaseEnds) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  const int n = model.njoints;
  std::mt19937 rng(23);
  PlanConfig joint = shootingConfig(3);
  joint.base.position = Vec3(0.4, -0.3, 0.2);
  joint.base.quaternion = test::randomQuaternion(rng);
  const VecX target = shootingEndPoint(model, joint, randomCoefficients(n, 2, 0.8, rng));
  joint.qf.assign(target.data(), target.data() + n);
  const PlanResult rj = runPlan(model, joint);
  ASSERT_TRUE(rj.goal_reached) << toString(rj.stop_reason);
  auto worldPose = [&](const BasePose& base, const VecX& theta, const std::string& name) {
    Workspace ws(model);
    forwardKinematics(model, ws, base, theta);
    return framePose(model, ws, endEffectorFrame(model, name));
  };
  for (const bool orientation : {false, true}) {
    PlanConfig cfg = shootingConfig(3);
    cfg.base = joint.base;
    cfg.ee_frame = EeFrame::World;
    cfg.qf.clear();
    cfg.max_iterations = orientation ? 80 : 30;
    for (const std::string name : {"arm_a_ee", "arm_b_ee"}) {
      const Pose X = worldPose(rj.final_base, target, name);
      EndEffectorGoal g;
      g.name = name;
      g.position = X.p;
      if (orientation && name == "arm_a_ee") {
        g.has_orientation = true;
        g.quaternion = quaternionFromRotation(X.R);
      }
      cfg.ee_goals.push_back(g);
    }
    const PlanResult r = runPlan(model, cfg);
    EXPECT_EQ(r.stop_reason, StopReason::GoalReached) << toString(r.stop_reason) << " orientation " << orientation;
    EXPECT_LE(r.ee_goal_error, cfg.ee_tol);
    const VecX& y = r.state.back();
    const BasePose end_base{y.head<3>(), y.segment<4>(3)};
    EXPECT_GT((end_base.position - cfg.base.position).norm(), 1e-3);  // the base translated
    for (const EndEffectorGoal& g : cfg.ee_goals) {
      const Pose X = worldPose(end_base, y.tail(n), g.name);
      EXPECT_LT((X.p - g.position).norm(), 1e-6) << g.name;
      EXPECT_GT((endEffectorPose(model, g.name, y.tail(n)).p - g.position).norm(), 0.1);  // not base-frame
      if (g.has_orientation) {
        EXPECT_LT(rotationAngle(X.R * rotationFromQuaternion(g.quaternion).transpose()), 1e-6);
      }
    }
    EXPECT_LT(r.max_attitude_deviation, 1e-11);
  }
  PlanConfig bad = shootingConfig(3);
  bad.ee_frame = EeFrame::World;
  EXPECT_THROW(bad.validate(model), InputError);  // no Cartesian goal
  bad.ee_goals = parseEndEffectorGoals("arm_a_ee=0.5,0.5,0.5", "ee_goal");
  bad.qf.clear();
  bad.rns = RnsMode::None;
  EXPECT_THROW(bad.validate(model), InputError);  // the base turns
}

// a target far outside the arm's reach: no success claimed, the reason and the error reported
TEST(Shooting, AnUnreachableCartesianGoalIsReportedHonestly) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = shootingConfig(1);
  cfg.qf.clear();
  cfg.max_iterations = 8;
  EndEffectorGoal g;
  g.name = "arm_a_ee";
  g.position = Vec3(20.0, 0.0, 0.0);
  cfg.ee_goals = {g};
  const PlanResult r = runPlan(model, cfg);
  EXPECT_FALSE(r.goal_reached);
  EXPECT_NE(r.stop_reason, StopReason::GoalReached);
  EXPECT_GT(r.ee_goal_error, 10.0);
  EXPECT_LT(r.max_attitude_deviation, 1e-11);
}

// more residual rows than unknowns (three poses, 18 rows, against K = 0 on tri_arm's 17
// joints): the solve reports it, rank below the rows, and does not crash
TEST(Shooting, MoreCartesianRowsThanUnknownsIsReported) {
  const Model model = test::loadModel("tri_arm.urdf");
  PlanConfig cfg;
  cfg.q0.assign(static_cast<std::size_t>(model.njoints), 0.1);
  cfg.method = PlanMethod::Shooting;
  cfg.modes = 0;  // 17 unknowns
  cfg.max_iterations = 2;
  cfg.tf = 3.0;
  const VecX q0 = Eigen::Map<const VecX>(cfg.q0.data(), model.njoints);
  for (const std::string name : {"arm_a_tool", "arm_b_camera", "arm_c_tcp"}) {
    const Pose X = endEffectorPose(model, name, q0);
    EndEffectorGoal g;
    g.name = name;
    g.position = X.p + Vec3(0.01, 0.0, 0.0);
    g.has_orientation = true;
    const Eigen::Quaterniond q(Mat3(Eigen::AngleAxisd(0.1, Vec3::UnitZ()) * X.R));
    g.quaternion = Vec4(q.w(), q.x(), q.y(), q.z());
    cfg.ee_goals.push_back(g);
  }
  const PlanResult r = runPlan(model, cfg);
  EXPECT_EQ(r.shooting.residual_rows, 18);
  EXPECT_LT(r.shooting.jacobian_rank, 18);
  EXPECT_FALSE(r.goal_reached);
  EXPECT_EQ(r.shooting.reason, StopReason::OutOfReach) << toString(r.shooting.reason);
  // the plan's own reason: the solve's, or an event of the timed path that came first
  EXPECT_TRUE(r.stop_reason == StopReason::OutOfReach || r.stop_reason == StopReason::JointLimit)
      << toString(r.stop_reason);
  EXPECT_TRUE(std::isfinite(r.ee_goal_error));
  EXPECT_LT(r.max_attitude_deviation, 1e-11);
}

TEST(Shooting, CartesianGoalsAreCheckedBeforeAnythingRuns) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  EXPECT_THROW(parseEndEffectorGoals("arm_a_ee=1,2", "ee_goal"), InputError);
  EXPECT_THROW(parseEndEffectorGoals("arm_a_ee=1,2,3,1,1,0,0", "ee_goal"), InputError);  // not unit
  EXPECT_THROW(parseEndEffectorGoals("arm_a_ee=1,2,3;arm_a_ee=1,2,3", "ee_goal"), InputError);
  const std::vector<EndEffectorGoal> goals = parseEndEffectorGoals("arm_a_ee=1,2,3;arm_b_ee=0,0,1,0,1,0,0", "ee_goal");
  EXPECT_EQ(parseEndEffectorGoals(formatEndEffectorGoals(goals), "ee_goal"), goals);
  PlanConfig cfg = shootingConfig(1);
  cfg.ee_goals = parseEndEffectorGoals("nope=1,2,3", "ee_goal");
  EXPECT_THROW(cfg.validate(model), InputError);
  cfg.ee_goals = goals;
  cfg.method = PlanMethod::Rns;
  EXPECT_THROW(cfg.validate(model), InputError);  // Cartesian goals need the shooting
}

// odd_two_arms (combined projection) from zero: its slider l_j3 starts on its lower limit 0
struct SliderOnItsLimit {
  Model model = test::loadModel(test::sourcePath("tests/models/odd_two_arms.urdf"));
  int slider = static_cast<int>(std::find(model.joint_names.begin(), model.joint_names.end(), "l_j3") -
                                model.joint_names.begin());
  PlanConfig config(const std::vector<double>& qf, double limit_gain) const {
    PlanConfig cfg;
    cfg.method = PlanMethod::Shooting;
    cfg.rns = RnsMode::Combined;
    cfg.q0 = {0, 0, 0, 0, 0, 0};  // the joints that mimic none
    cfg.qf = qf;
    cfg.tf = 10.0;
    cfg.limit_gain = limit_gain;
    return cfg;
  }
  std::string warnings(const PlanResult& r, const PlanConfig& cfg) const {
    std::string all;
    for (const std::string& w : planWarnings(r, cfg, model)) all += w + "\n";
    return all;
  }
  // every sample's joints inside their limits
  void expectInside(const PlanResult& r) const {
    for (const VecX& x : r.state)
      for (int j = 0; j < model.njoints; ++j) {
        EXPECT_GE(x.tail(model.njoints)[j], model.lower[j] - 1e-9) << model.joint_names[j];
        EXPECT_LE(x.tail(model.njoints)[j], model.upper[j] + 1e-9) << model.joint_names[j];
      }
  }
};

// Goals whose solves end on paths across the slider's limit. Holding the start is a candidate of
// the best path inside the limits, so no plan ends farther from the goal than its start. Before,
// the first goal returned an inside iterate 0.367 from the goal (0.343 with limit_gain 30) against
// 0.297 at the start, and the last one, with no accepted iterate inside, stopped at the limit at
// t = 1.31 s, 0.649 from the goal against 0.369 at the start (measured with rnsim plan)
TEST(Shooting, AStartOnALimitNeverEndsFartherFromTheGoalThanHoldingIt) {
  const SliderOnItsLimit f;
  const int n = f.model.njoints;
  const std::vector<std::vector<double>> goals = {{0.274, -0.297, 0.235, 0.192, 0.232, 0.144},
                                                  {0.091, 0.173, 0.028, -0.283, 0.201, -0.04},
                                                  {-0.232, -0.228, 0.162, 0.298, -0.169, 0.369}};
  int held = 0, moved = 0;
  for (const std::vector<double>& goal : goals)
    for (const double gain : {0.0, 30.0}) {
      SCOPED_TRACE("goal " + std::to_string(&goal - goals.data()) + ", limit_gain " + std::to_string(gain));
      const PlanConfig cfg = f.config(goal, gain);
      const PlanConfig full = cfg.resolvedFor(f.model);
      const VecX q0 = Eigen::Map<const VecX>(full.q0.data(), n), qf = Eigen::Map<const VecX>(full.qf.data(), n);
      const PlanResult r = runPlan(f.model, cfg);
      const double start_error = (qf - q0).cwiseAbs().maxCoeff();
      const double end_error = (r.state.back().tail(n) - qf).cwiseAbs().maxCoeff();
      EXPECT_LE(end_error, start_error + 1e-9);
      EXPECT_FALSE(r.goal_reached);
      ASSERT_TRUE(r.shooting.best_inside_limits);
      EXPECT_EQ(r.shooting.limit_joint, f.slider);  // the one joint on a limit, its lower one
      EXPECT_FALSE(r.shooting.limit_upper);
      EXPECT_EQ(r.limit_joint, -1);  // no event of the timed run: its path stays inside
      f.expectInside(r);
      const std::string warnings = f.warnings(r, cfg);
      if (r.shooting.stays_at_start) {
        ++held;
        for (const VecX& x : r.state) EXPECT_EQ(x.tail(n), q0);  // not moved at all
        EXPECT_EQ(r.max_attitude_deviation, 0.0);
        EXPECT_EQ(r.goal_error, start_error);
        EXPECT_EQ(r.shooting.residual, start_error);  // the follower's error is half its leader's
        EXPECT_EQ(r.shooting.reason, StopReason::JointLimit);
        EXPECT_EQ(r.stop_reason, StopReason::JointLimit);
        EXPECT_NE(warnings.find("the plan holds its start"), std::string::npos) << warnings;
        EXPECT_NE(warnings.find("the lower limit of joint 'l_j3' (0 m)"), std::string::npos) << warnings;
        if (gain > 0.0) {
          // the slider is in the limit term's band: the zero drive would move it, the returned one holds it
          EXPECT_NE(r.shooting.coefficients(f.slider, 0), 0.0);
          const VecX zero_end = shootingEndPoint(f.model, full, MatX::Zero(n, cfg.modes + 1));
          EXPECT_GT(zero_end[f.slider] - q0[f.slider], 1e-6);
        } else {
          EXPECT_EQ(r.shooting.coefficients.norm(), 0.0);
        }
      } else {
        ++moved;
        EXPECT_LT(end_error, start_error);
        EXPECT_NEAR(r.shooting.residual, r.goal_error, 1e-7);
        EXPECT_EQ(warnings.find("holds its start"), std::string::npos) << warnings;
        EXPECT_LT(r.max_attitude_deviation, 1e-11);
      }
    }
  EXPECT_GT(held, 0);
  EXPECT_GT(moved, 0);
}

// A solve that reaches the goal only along a path across the slider's limit (between the samples
// or at them) is reported joint_limit, and the warning names the joint it crossed (the timed plan,
// the best path inside the limits, has no limit event that would name it)
TEST(Shooting, AGoalReachedOnlyAcrossALimitNamesTheJoint) {
  const SliderOnItsLimit f;
  const int n = f.model.njoints;
  const PlanConfig cfg = f.config({-0.243, 0.205, 0.157, 0.354, -0.124, -0.116}, 0.0);
  const PlanConfig full = cfg.resolvedFor(f.model);
  const VecX q0 = Eigen::Map<const VecX>(full.q0.data(), n), qf = Eigen::Map<const VecX>(full.qf.data(), n);
  const PlanResult r = runPlan(f.model, cfg);
  // the solve got to the goal
  EXPECT_LE(*std::min_element(r.shooting.residuals.begin(), r.shooting.residuals.end()), cfg.goalTolerance());
  EXPECT_FALSE(r.goal_reached);
  EXPECT_EQ(r.stop_reason, StopReason::JointLimit);
  EXPECT_EQ(r.shooting.reason, StopReason::JointLimit);
  EXPECT_TRUE(r.shooting.best_inside_limits);
  EXPECT_FALSE(r.shooting.stays_at_start);
  EXPECT_EQ(r.limit_joint, -1);
  EXPECT_EQ(r.shooting.limit_joint, f.slider);
  EXPECT_FALSE(r.shooting.limit_upper);
  EXPECT_LT((r.state.back().tail(n) - qf).cwiseAbs().maxCoeff(), (qf - q0).cwiseAbs().maxCoeff());
  f.expectInside(r);
  const std::string warnings = f.warnings(r, cfg);
  EXPECT_NE(warnings.find("reached the goal only along a path across the lower limit of joint 'l_j3' (0 m)"),
            std::string::npos)
      << warnings;
}

// The straight line toward a Cartesian goal that pulls the tool back along the slider stops at the
// slider's limit at once: the report and the warning name the joint (line_limit_joint), and the
// shooting alone from q0, whose paths cross the same limit, holds the start
TEST(Shooting, ALineStoppedAtALimitNamesTheJoint) {
  const SliderOnItsLimit f;
  const int n = f.model.njoints;
  PlanConfig cfg = f.config({0, 0, 0, 0, 0, 0}, 0.0);
  const PlanConfig full = cfg.resolvedFor(f.model);  // the follower's start too
  const VecX q0 = Eigen::Map<const VecX>(full.q0.data(), n);
  VecX moved = q0;
  moved[f.slider] = 0.01;
  const Vec3 p0 = endEffectorPose(f.model, "l_tool", q0).p;
  const Vec3 axis = (endEffectorPose(f.model, "l_tool", moved).p - p0) / 0.01;  // the slider moves the tool along it
  EndEffectorGoal g;
  g.name = "l_tool";
  g.position = p0 - 0.05 * axis;
  cfg.ee_goals = {g};
  cfg.qf.clear();
  const PlanResult r = runPlan(f.model, cfg);
  EXPECT_EQ(r.shooting.line_segments, 0);
  EXPECT_EQ(r.shooting.line_reason, StopReason::JointLimit);
  EXPECT_EQ(r.shooting.line_limit_joint, f.slider);
  EXPECT_FALSE(r.shooting.line_limit_upper);
  EXPECT_FALSE(r.goal_reached);
  EXPECT_LE(r.ee_goal_error, 0.05 * axis.norm() + 1e-9);  // no farther than the start
  f.expectInside(r);
  const std::string warnings = f.warnings(r, cfg);
  EXPECT_NE(warnings.find("the straight line stopped at the lower limit of joint 'l_j3' (0 m)"), std::string::npos)
      << warnings;
}

TEST(Shooting, GoalToleranceDefaultsByMethod) {
  PlanConfig c;
  EXPECT_EQ(c.goalTolerance(), 1e-6);
  c.method = PlanMethod::Shooting;
  EXPECT_EQ(c.goalTolerance(), 1e-8);
  c.goal_tol = 1e-5;
  EXPECT_EQ(c.goalTolerance(), 1e-5);
}

}  // namespace
}  // namespace rnsim
