// Cartesian goals along the straight line (cartesian_path line, ReactionlessOde::setSegmentLine):
// the end effectors' path by independent forward kinematics of the samples, the goal event, the
// damped least squares near a singular J P with its smallest singular value against an independent
// SVD, the shooting finishing what the line left, the base by independent replay, the joint
// accelerations against differences of the sampled rates, and `simulate` following the plan.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/QR>
#include <Eigen/SVD>

#include "engine/error.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"
#include "engine/rns.hpp"
#include "engine/urdf.hpp"
#include "planning/shooting.hpp"
#include "planning/simulation.hpp"
#include "tests/support/alloc_counter.hpp"
#include "tests/support/branching_urdf.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/plan_replay.hpp"
#include "tests/support/problems.hpp"

namespace rnsim {
namespace {

const std::vector<double> kKukaStart = {0.2, 0.4, -0.2, -0.8, 0.1, 0.5, 0.0};
const std::vector<double> kPaperStart = {0.0, 0.3, 0.5, 0.2, -0.3, 0.4, 0.0, 0.3, 0.5, 0.2, -0.3, 0.4};

PlanConfig lineConfig(const std::vector<double>& q0) {
  PlanConfig c;
  c.q0 = q0;
  c.method = PlanMethod::Shooting;
  c.tf = 5.0;
  c.sample_dt = 0.01;
  return c;
}

EndEffectorGoal positionGoal(const std::string& name, const Vec3& p) {
  EndEffectorGoal g;
  g.name = name;
  g.position = p;
  return g;
}

// the frame's pose by forward kinematics of theta, base at `base` (the test's own evaluation of the
// samples, not the plan's end-effector outputs)
Pose poseAt(const Model& model, const BasePose& base, const VecX& theta, const std::string& name) {
  Workspace ws(model, /*mass_matrix=*/false);
  forwardKinematics(model, ws, base, theta);
  return framePose(model, ws, endEffectorFrame(model, name));
}

BasePose basePoseOf(const VecX& y) { return BasePose{y.head<3>(), y.segment<4>(3).normalized()}; }

// largest distance of the points from the segment a -> b, and whether their progress along it
// never goes back (beyond 1e-12 m)
struct LineFit {
  double off = 0.0;
  bool monotone = true;
  double first = 0.0, last = 0.0;  // progress of the first and last point, in units of |b - a|
};
LineFit fitLine(const std::vector<Vec3>& points, const Vec3& a, const Vec3& b) {
  const Vec3 u = (b - a).normalized();
  const double len = (b - a).norm();
  LineFit f;
  double prev = -1.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3 d = points[i] - a;
    const double along = d.dot(u);
    f.off = std::max(f.off, (d - along * u).norm());
    if (i > 0 && along < prev - 1e-12) f.monotone = false;
    prev = along;
    if (i == 0) f.first = along / len;
    f.last = along / len;
  }
  return f;
}

// sigma_min(J P) at theta, independently: J from the frame Jacobians, P = I - A_b^+ A_b per arm
// block (A_b the angular coupling's columns of the block, pseudo-inverse by complete orthogonal
// decomposition), joints in no block held (zero rows and columns)
double independentLineSigma(const Model& model, const std::vector<std::string>& names, const VecX& theta) {
  const int n = model.njoints;
  Workspace ws(model);
  forwardKinematics(model, ws, BasePose{}, theta);
  computeCoupling(model, ws);
  MatX J(3 * static_cast<int>(names.size()), n);
  Mat6X F(6, model.nv());
  for (std::size_t e = 0; e < names.size(); ++e) {
    frameJacobian(model, ws, endEffectorFrame(model, names[e]), F);
    J.middleRows(3 * static_cast<int>(e), 3) = F.block(0, 6, 3, n);
  }
  const RnsWorkspace blocks(model, PlanConfig{}.reactionlessOptions(model).rns);
  MatX P = MatX::Zero(n, n);
  for (const auto& b : blocks.blocks) {
    MatX A(3, b.size);
    for (int k = 0; k < b.size; ++k) A.col(k) = ws.Ht_bm.col(b.joints[static_cast<std::size_t>(k)]);
    const MatX Pb = MatX::Identity(b.size, b.size) - A.completeOrthogonalDecomposition().pseudoInverse() * A;
    for (int r = 0; r < b.size; ++r)
      for (int c = 0; c < b.size; ++c) P(b.joints[static_cast<std::size_t>(r)], b.joints[static_cast<std::size_t>(c)]) = Pb(r, c);
  }
  const Eigen::JacobiSVD<MatX> svd(J * P);
  return svd.singularValues()[svd.singularValues().size() - 1];
}

// independent replay of the base (momentum summed over bodies, integrated along the samples): the
// replayed attitude, the plan's plus the replay's difference from it, below 1e-11 rad
void expectReplayedAttitudeBelow(const Model& model, const PlanResult& r, double bound) {
  Workspace ws(model);
  auto twist = [&](const BasePose& b, const VecX& th, const VecX& thd) {
    return test::zeroMomentumTwistBySum(model, ws, b, th, thd);
  };
  const test::ReplayError e = test::replayPlan(r, twist);
  EXPECT_LT(r.max_attitude_deviation + e.attitude, bound);
  EXPECT_LT(e.position, 1e-7);
}

// theta'' of the samples against fourth-order central differences of the sampled rates (equal
// sample spacing, inside one segment), relative to the largest theta''
void expectAccelerationsMatchTheRates(const PlanResult& r, double rel) {
  double worst = 0.0, scale = 0.0;
  int checked = 0;
  for (std::size_t i = 2; i + 2 < r.time.size(); ++i) {
    const double h = r.time[i + 1] - r.time[i];
    bool even = true;
    for (int k = -2; k < 2; ++k) even = even && std::abs(r.time[i + k + 1] - r.time[i + k] - h) < 1e-9;
    if (!even || r.sample_event[i - 2] || r.sample_event[i - 1] || r.sample_event[i] || r.sample_event[i + 1] ||
        r.sample_event[i + 2])
      continue;
    const VecX fd = (-r.sample[i + 2].joint_velocity + 8.0 * r.sample[i + 1].joint_velocity -
                     8.0 * r.sample[i - 1].joint_velocity + r.sample[i - 2].joint_velocity) /
                    (12.0 * h);
    worst = std::max(worst, (fd - r.sample[i].joint_acceleration).cwiseAbs().maxCoeff());
    scale = std::max(scale, r.sample[i].joint_acceleration.cwiseAbs().maxCoeff());
    ++checked;
  }
  EXPECT_GT(checked, 100);
  EXPECT_LT(worst, rel * scale) << "worst " << worst << " of " << scale;
}

// the plan driven at torque level with its own law as the reference (plan-ode): it follows
void expectSimulationFollows(const Model& model, const PlanConfig& cfg, const PlanResult& r) {
  PlanConfig recorded = cfg.resolvedFor(model);
  recorded.qf.assign(r.shooting.end_joint_position.data(),
                     r.shooting.end_joint_position.data() + r.shooting.end_joint_position.size());
  const PlannedMotion plan = plannedMotionOf(recorded, r);
  ASSERT_EQ(plan.line_segment, 0);
  SimulateConfig sc;
  const SimulateResult s = runSimulation(model, plan, sc);
  EXPECT_LT(s.goal_error, 1e-8);
  EXPECT_LT(s.max_tracking_error, 1e-8);
  EXPECT_LT(s.max_attitude_deviation, 1e-9);
}

// a position goal of kuka7_base (goal 0 of experiments/suites/kuka7_cartesian.yaml, 3.6 cm away):
// the line reaches it, ended by the goal event, no shooting; every sample on the straight line
TEST(Line, APositionGoalIsReachedAlongTheStraightLineByTheGoalEvent) {
  const Model model = test::loadModel("kuka7_base.urdf");
  PlanConfig cfg = lineConfig(kKukaStart);
  cfg.ee_goals = {positionGoal("tool0", Vec3(0.7771467135033356, 0.5319129503793321, 1.174383995672233))};
  const PlanResult r = runPlan(model, cfg);
  ASSERT_EQ(r.stop_reason, StopReason::GoalReached) << toString(r.stop_reason);
  EXPECT_EQ(r.shooting.line_segments, 1);
  EXPECT_EQ(r.shooting.line_reason, StopReason::GoalReached);
  EXPECT_EQ(r.shooting.iterations, 0);  // no shooting
  ASSERT_EQ(r.segments.size(), 1u);
  EXPECT_EQ(r.segments[0].end_event, StopReason::GoalReached);
  EXPECT_LT(r.segments[0].t_end, cfg.tf);  // the event, before the line's end
  // the joints' goal is where they end (/config/qf): the segment's and the plan's errors against it
  EXPECT_EQ(r.goal_error, 0.0);
  EXPECT_EQ(r.segments[0].error_end, 0.0);
  EXPECT_GT(r.segments[0].error_start, 0.1);
  const VecX q0 = Eigen::Map<const VecX>(cfg.q0.data(), model.njoints);
  const Vec3 a = poseAt(model, BasePose{}, q0, "tool0").p, b = cfg.ee_goals[0].position;
  std::vector<Vec3> path, world;
  double sigma_error = 0.0;
  for (std::size_t i = 0; i < r.time.size(); ++i) {
    const VecX theta = r.state[i].tail(model.njoints);
    path.push_back(poseAt(model, BasePose{}, theta, "tool0").p);
    // the plan's world output is the same point carried by the base
    const Pose W = poseAt(model, basePoseOf(r.state[i]), theta, "tool0");
    EXPECT_LT((r.sample[i].end_effector_position.col(0) - W.p).norm(), 1e-12) << i;
    if (i % 50 == 0)
      sigma_error = std::max(sigma_error, std::abs(r.sample[i].line_sigma_min - independentLineSigma(model, {"tool0"}, theta)) /
                                              r.sample[i].line_sigma_min);
  }
  const LineFit fit = fitLine(path, a, b);
  EXPECT_LT(fit.off, 1e-9);  // measured 2.6e-13 m
  EXPECT_TRUE(fit.monotone);
  EXPECT_NEAR(fit.first, 0.0, 1e-12);
  EXPECT_NEAR(fit.last, 1.0, cfg.ee_tol / (b - a).norm() * 1.001);
  EXPECT_LE((path.back() - b).norm(), cfg.ee_tol);
  EXPECT_LE(r.ee_goal_error, cfg.ee_tol);
  EXPECT_LT(sigma_error, 1e-6);
  EXPECT_GT(r.shooting.line_min_sigma, cfg.line_damping);  // never damped on this goal
  // stopped by the event a little before the line's end: still moving, slowly
  double peak = 0.0;
  for (const ReactionlessSample& s : r.sample) peak = std::max(peak, s.joint_velocity.norm());
  EXPECT_GT(r.sample.back().joint_velocity.norm(), 0.0);
  EXPECT_LT(r.sample.back().joint_velocity.norm(), 0.01 * peak);
  EXPECT_GT(r.max_base_displacement, 1e-5);  // the base translates: the line is the base frame's
  expectReplayedAttitudeBelow(model, r, 1e-11);
  expectAccelerationsMatchTheRates(r, 1e-6);
  expectSimulationFollows(model, cfg, r);
}

// world-frame goals from a base off the origin and turned: the world positions the plan writes
// (the dataset end_effector_position) lie on the straight world line, though the base translates
TEST(Line, WorldGoalsMoveAlongTheStraightLineInTheWorld) {
  const Model model = test::loadModel("kuka7_base.urdf");
  std::mt19937 rng(5);
  PlanConfig cfg = lineConfig(kKukaStart);
  cfg.base.position = Vec3(0.4, -0.3, 0.2);
  cfg.base.quaternion = test::randomQuaternion(rng);
  cfg.ee_frame = EeFrame::World;
  const VecX q0 = Eigen::Map<const VecX>(cfg.q0.data(), model.njoints);
  // the displacement of the base-frame test's goal, in world axes
  const Vec3 shift = Vec3(0.7771467135033356, 0.5319129503793321, 1.174383995672233) - poseAt(model, BasePose{}, q0, "tool0").p;
  const Vec3 a = poseAt(model, cfg.base, q0, "tool0").p,
             b = a + rotationFromQuaternion(cfg.base.quaternion) * shift;
  cfg.ee_goals = {positionGoal("tool0", b)};
  const PlanResult r = runPlan(model, cfg);
  ASSERT_EQ(r.stop_reason, StopReason::GoalReached)
      << toString(r.stop_reason) << " line " << toString(r.shooting.line_reason) << " " << r.shooting.line_error << " "
      << r.shooting.line_min_sigma;
  EXPECT_EQ(r.shooting.line_reason, StopReason::GoalReached);
  std::vector<Vec3> world;
  for (std::size_t i = 0; i < r.time.size(); ++i) {
    world.push_back(r.sample[i].end_effector_position.col(0));
    const Pose W = poseAt(model, basePoseOf(r.state[i]), r.state[i].tail(model.njoints), "tool0");
    EXPECT_LT((world.back() - W.p).norm(), 1e-12) << i;
  }
  const LineFit fit = fitLine(world, a, b);
  EXPECT_LT(fit.off, 1e-9);
  EXPECT_TRUE(fit.monotone);
  EXPECT_LE((world.back() - b).norm(), cfg.ee_tol);
  EXPECT_GT(r.max_base_displacement, 1e-5);
  expectReplayedAttitudeBelow(model, r, 1e-11);
}

// the paper model at the tests' start, whose J P is nearly singular there (sigma_min 9.5e-5, below
// line_damping 1e-2): the line runs damped, ends at rest short of the goals (the README's Cartesian
// example, 7 cm), and the shooting finishes from there
TEST(Line, DampedNearASingularityTheLineStopsShortAndTheShootingFinishes) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = lineConfig(kPaperStart);
  cfg.tf = 10.0;
  cfg.sample_dt = 0.02;
  cfg.ee_goals = {positionGoal("arm_a_ee", Vec3(0.70, 1.30, -0.0176)), positionGoal("arm_b_ee", Vec3(-0.70, -1.30, -0.0176))};
  const PlanResult r = runPlan(model, cfg);
  ASSERT_EQ(r.stop_reason, StopReason::GoalReached) << toString(r.stop_reason);
  EXPECT_EQ(r.shooting.line_segments, 1);
  EXPECT_EQ(r.shooting.line_reason, StopReason::MaxSegments);  // the line's end, short of the goals
  EXPECT_GT(r.shooting.line_error, 10.0 * cfg.ee_tol);
  EXPECT_LT(r.shooting.line_min_sigma, cfg.line_damping);  // damped
  EXPECT_GT(r.shooting.iterations, 0);                      // the shooting ran
  ASSERT_EQ(r.segments.size(), 2u);
  EXPECT_EQ(r.segments[0].end_event, StopReason::SegmentEnd);
  // the recorded sigma_min(J P) against an independent SVD, at the start and at the line's end
  const std::vector<std::string> names = {"arm_a_ee", "arm_b_ee"};
  std::size_t line_end = 0;
  while (r.time[line_end] < r.segments[0].t_end - 1e-12) ++line_end;
  for (const std::size_t i : {std::size_t{0}, line_end}) {
    const double indep = independentLineSigma(model, names, r.state[i].tail(model.njoints));
    EXPECT_NEAR(r.sample[i].line_sigma_min, indep, 1e-6 * indep) << i;
  }
  EXPECT_NEAR(r.shooting.line_min_sigma, r.sample[0].line_sigma_min, 1e-15);
  // the line ends at rest: the shooting starts from rest without a jump
  EXPECT_LT(r.sample[line_end].joint_velocity.norm(), 1e-12);
  // the damped path stays near the line (within the line's own error), the goal by forward kinematics
  for (std::size_t e = 0; e < names.size(); ++e) {
    const VecX q0 = Eigen::Map<const VecX>(cfg.q0.data(), model.njoints);
    std::vector<Vec3> path;
    for (std::size_t i = 0; i <= line_end; ++i) path.push_back(poseAt(model, BasePose{}, r.state[i].tail(model.njoints), names[e]).p);
    const LineFit fit = fitLine(path, poseAt(model, BasePose{}, q0, names[e]).p, cfg.ee_goals[e].position);
    EXPECT_LT(fit.off, 2.0 * r.shooting.line_error) << names[e];
    const Vec3 end = poseAt(model, BasePose{}, r.state.back().tail(model.njoints), names[e]).p;
    EXPECT_LE((end - cfg.ee_goals[e].position).norm(), cfg.ee_tol) << names[e];
  }
  expectReplayedAttitudeBelow(model, r, 1e-11);
  expectAccelerationsMatchTheRates(r, 1e-5);
  expectSimulationFollows(model, cfg, r);
  // without damping the pseudo-inverse follows the line exactly and runs into a joint limit on
  // the way (the rates it asks for near the singularity): the line is not used, the plan is the
  // shooting alone from q0, as cartesian_path free plans it
  PlanConfig undamped = cfg;
  undamped.line_damping = 0.0;
  const PlanResult u = runPlan(model, undamped);
  EXPECT_EQ(u.shooting.line_segments, 0);
  EXPECT_EQ(u.shooting.line_reason, StopReason::JointLimit) << toString(u.shooting.line_reason);
  PlanConfig free = cfg;
  free.cartesian_path = CartesianPath::Free;
  const PlanResult fr = runPlan(model, free);
  EXPECT_EQ(u.stop_reason, fr.stop_reason);
  EXPECT_EQ(u.ee_goal_error, fr.ee_goal_error);
  EXPECT_EQ(u.samples, fr.samples);
}

// tf auto with the shooting's segment after the line: one tf for both, within the limits of
// both (chosen from the line alone, the paper example's shooting segment ran at 2.65 times its
// velocity limits). Checked on the samples against the model's limits
TEST(Line, TfAutoKeepsTheLineAndTheShootingSegmentWithinTheLimits) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = lineConfig(kPaperStart);
  cfg.tf_auto = true;
  cfg.sample_dt = 0.002;
  cfg.ee_goals = {positionGoal("arm_a_ee", Vec3(0.70, 1.30, -0.0176)), positionGoal("arm_b_ee", Vec3(-0.70, -1.30, -0.0176))};
  const PlanResult r = runPlan(model, cfg);
  ASSERT_EQ(r.stop_reason, StopReason::GoalReached) << toString(r.stop_reason);
  ASSERT_EQ(r.segments.size(), 2u);  // the line and the shooting's segment
  for (const SegmentRecord& g : r.segments) EXPECT_NEAR(g.t_end - g.t_start, r.tf, 1e-12 * r.tf);
  double sampled = 0.0;
  for (const ReactionlessSample& x : r.sample)
    for (int j = 0; j < model.njoints; ++j) sampled = std::max(sampled, std::abs(x.joint_velocity[j]) / model.velocity_limit[j]);
  EXPECT_LE(sampled, 1.0);
  EXPECT_GT(sampled, 0.9);  // tf is the shortest within the limits (with tf_margin), not longer
  EXPECT_LE(r.max_velocity_ratio, 1.0);
  EXPECT_LE(r.max_effort_ratio, 1.0);
  EXPECT_GE(r.max_velocity_ratio, sampled * (1.0 - 1e-3));  // at its own step ends: the same peak
  expectReplayedAttitudeBelow(model, r, 1e-11);
}

// tf auto takes the line's decisions (where it ends, short or not, at rest or not) from its finely
// sampled reference run instead of a summary-only run of its own: that holds because a line plan's
// steps, events and end do not depend on its samples or outputs. Checked on the whole plans, fixed
// tf: summary-only at 0.01 s against sampled at tf / 2000, for a line reaching its goal (kuka7), a
// damped line then the shooting (paper) and a line stopped at a joint limit (paper undamped: the
// shooting alone). Only the smallest sigma_min(J P), taken at the samples, may differ
TEST(Line, TheLinesPlanDoesNotDependOnItsSamples) {
  const Model kuka = test::loadModel("kuka7_base.urdf"), paper = test::loadModel("paper_dual6dof.urdf");
  struct Case {
    const Model* model;
    PlanConfig cfg;
    StopReason line;
  };
  std::vector<Case> cases;
  cases.push_back({&kuka, lineConfig(kKukaStart), StopReason::GoalReached});
  cases.back().cfg.ee_goals = {positionGoal("tool0", Vec3(0.7771467135033356, 0.5319129503793321, 1.174383995672233))};
  for (const double damping : {1e-2, 0.0}) {
    cases.push_back({&paper, lineConfig(kPaperStart), damping > 0.0 ? StopReason::MaxSegments : StopReason::JointLimit});
    cases.back().cfg.ee_goals = {positionGoal("arm_a_ee", Vec3(0.70, 1.30, -0.0176)),
                                 positionGoal("arm_b_ee", Vec3(-0.70, -1.30, -0.0176))};
    cases.back().cfg.line_damping = damping;
  }
  for (const Case& c : cases) {
    SCOPED_TRACE(c.model->source + " line " + toString(c.line));
    PlanConfig fine = c.cfg;
    fine.sample_dt = c.cfg.tf / 2000.0;
    const PlanResult a = runPlan(*c.model, c.cfg, nullptr, PlanOutputs::SummaryOnly), b = runPlan(*c.model, fine);
    EXPECT_EQ(a.shooting.line_reason, c.line) << toString(a.shooting.line_reason);
    EXPECT_EQ(a.shooting.line_reason, b.shooting.line_reason);
    EXPECT_EQ(a.stop_reason, StopReason::GoalReached) << toString(a.stop_reason);
    EXPECT_EQ(a.stop_reason, b.stop_reason);
    EXPECT_EQ(a.shooting.line_error, b.shooting.line_error);
    EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations);
    EXPECT_EQ(a.ee_goal_error, b.ee_goal_error);
    ASSERT_EQ(a.segments.size(), b.segments.size());
    for (std::size_t k = 0; k < a.segments.size(); ++k) {
      EXPECT_EQ(a.segments[k].t_end, b.segments[k].t_end) << k;
      EXPECT_TRUE((a.segments[k].q_end.array() == b.segments[k].q_end.array()).all()) << k;
    }
    EXPECT_TRUE((a.final_base.position.array() == b.final_base.position.array()).all());
    EXPECT_TRUE((a.final_base.quaternion.array() == b.final_base.quaternion.array()).all());
  }
}

// a goal whose line runs damped into a badly conditioned end (goal 35 of
// experiments/suites/kuka7_cartesian.yaml: sigma_min(J P) 2.5e-4 at the line's end), from which
// the shooting does not converge in 50 iterations: the line is not used, the plan is the shooting
// alone from q0 (which reaches it), and the report says where the line ended
TEST(Line, WhenTheShootingFromTheLinesEndFailsThePlanIsTheShootingAlone) {
  const Model model = test::loadModel("kuka7_base.urdf");
  PlanConfig cfg = lineConfig(kKukaStart);
  cfg.ee_goals = {positionGoal("tool0", Vec3(0.7727411946167947, 0.4560051285126687, 1.002303213132711))};
  const PlanResult r = runPlan(model, cfg);
  EXPECT_EQ(r.shooting.line_segments, 0);
  EXPECT_EQ(r.shooting.line_reason, StopReason::MaxSegments) << toString(r.shooting.line_reason);
  EXPECT_GT(r.shooting.line_error, cfg.ee_tol);
  EXPECT_LT(r.shooting.line_min_sigma, cfg.line_damping);
  PlanConfig free = cfg;
  free.cartesian_path = CartesianPath::Free;
  const PlanResult fr = runPlan(model, free);
  EXPECT_EQ(r.stop_reason, fr.stop_reason);
  EXPECT_EQ(r.ee_goal_error, fr.ee_goal_error);
  EXPECT_EQ(r.shooting.iterations, fr.shooting.iterations);
  EXPECT_GT(r.rhs_evaluations, fr.rhs_evaluations);  // the line and the failed shooting counted too
  EXPECT_TRUE(r.goal_reached) << toString(r.stop_reason);
  EXPECT_LE(r.ee_goal_error, cfg.ee_tol);
  EXPECT_LT(r.max_attitude_deviation, 1e-11);
}

// an orientation goal with the position: the rotation follows the shortest rotation (a slerp) in
// step with the position along its line. Reactionless motion of kuka7_base has 4 null-space
// directions for these 6 rows (no line: shooting alone, out_of_reach), so the law is checked
// unprojected (rns none, base-frame goals: the base turns); every sample by forward kinematics:
// the position on the line, the rotation from the start about phi's axis by the same fraction
TEST(Line, AnOrientationTurnsAlongTheShortestRotationInStepWithThePosition) {
  const Model model = test::loadModel("kuka7_base.urdf");
  PlanConfig cfg = lineConfig(kKukaStart);
  const VecX q0 = Eigen::Map<const VecX>(cfg.q0.data(), model.njoints);
  const Pose X0 = poseAt(model, BasePose{}, q0, "tool0");
  const Vec3 phi = 0.2 * Vec3(1.0, -2.0, 0.5).normalized();
  EndEffectorGoal g = positionGoal("tool0", X0.p + Vec3(0.02, 0.01, -0.01));
  g.has_orientation = true;
  g.quaternion = quaternionFromRotation(Mat3(Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix() * X0.R));
  cfg.ee_goals = {g};
  const PlanResult reactionless = runPlan(model, cfg);
  EXPECT_EQ(reactionless.shooting.line_reason, StopReason::OutOfReach);
  EXPECT_EQ(reactionless.shooting.line_segments, 0);
  cfg.rns = RnsMode::None;
  const PlanResult r = runPlan(model, cfg);
  ASSERT_EQ(r.stop_reason, StopReason::GoalReached) << toString(r.stop_reason);
  EXPECT_EQ(r.shooting.line_reason, StopReason::GoalReached);
  double off = 0.0, axis = 0.0, step = 0.0;
  const Vec3 d = g.position - X0.p;
  for (const VecX& y : r.state) {
    const Pose X = poseAt(model, BasePose{}, y.tail(model.njoints), "tool0");
    const double progress = (X.p - X0.p).dot(d) / d.squaredNorm();
    off = std::max(off, (X.p - X0.p - progress * d).norm());
    const Eigen::AngleAxisd turned(Mat3(X.R * X0.R.transpose()));
    const Vec3 rv = turned.angle() * turned.axis();
    axis = std::max(axis, rv.cross(phi.normalized()).norm());
    step = std::max(step, std::abs(rv.dot(phi.normalized()) / phi.norm() - progress));
  }
  EXPECT_LT(off, 1e-9);
  EXPECT_LT(axis, 1e-9);
  EXPECT_LT(step, 1e-7);
  EXPECT_LE(r.ee_goal_error, cfg.ee_tol);
}

// cartesian_path free: the shooting alone, as before the line (no line segment, one segment)
TEST(Line, FreePathIsTheShootingAlone) {
  const Model model = test::loadModel("kuka7_base.urdf");
  PlanConfig cfg = lineConfig(kKukaStart);
  cfg.ee_goals = {positionGoal("tool0", Vec3(0.7771467135033356, 0.5319129503793321, 1.174383995672233))};
  cfg.cartesian_path = CartesianPath::Free;
  const PlanResult r = runPlan(model, cfg);
  EXPECT_EQ(r.stop_reason, StopReason::GoalReached) << toString(r.stop_reason);
  EXPECT_EQ(r.shooting.line_segments, 0);
  EXPECT_GT(r.shooting.iterations, 0);
  ASSERT_EQ(r.segments.size(), 1u);
  EXPECT_NEAR(r.time.back(), cfg.tf, 1e-9);
  // its path is not the line
  const VecX q0 = Eigen::Map<const VecX>(cfg.q0.data(), model.njoints);
  std::vector<Vec3> path;
  for (const VecX& y : r.state) path.push_back(poseAt(model, BasePose{}, y.tail(model.njoints), "tool0").p);
  EXPECT_GT(fitLine(path, poseAt(model, BasePose{}, q0, "tool0").p, cfg.ee_goals[0].position).off, 1e-4);
}

// the line's right-hand side, joint accelerations and sample outputs allocate nothing once warm
// (the paper model, damped at its start: the damped branch too)
TEST(Line, TheLineLawAllocatesNothing) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = lineConfig(kPaperStart);
  cfg.ee_goals = {positionGoal("arm_a_ee", Vec3(0.70, 1.30, -0.0176)), positionGoal("arm_b_ee", Vec3(-0.70, -1.30, -0.0176))};
  const VecX q0 = Eigen::Map<const VecX>(cfg.q0.data(), model.njoints);
  ReactionlessOde ode(model, cfg.reactionlessOptions(model));
  ode.setLineTargets(lineTargets(model, cfg.ee_goals, cfg.ee_frame, cfg.base, q0));
  ode.setSegmentLine(0.0, cfg.tf, LineOptions{});
  VecX y(ode.size()), ydot(ode.size()), qdd(model.njoints);
  y << cfg.base.position, cfg.base.quaternion, q0;
  ReactionlessSample sample = ode.makeSample();
  ode.rates(1.0, y.data(), ydot.data());
  ode.evaluate(1.0, y.data(), sample);
  EXPECT_TRUE(ode.lastLineDamped());
  y.tail(model.njoints) += 0.01 * ydot.tail(model.njoints);
  const bench::AllocScope scope;
  ode.rates(1.3, y.data(), ydot.data());
  ode.jointAcceleration(1.3, y.data(), qdd);
  ode.evaluate(1.3, y.data(), sample);
  EXPECT_EQ(scope.sinceStart().malloc + scope.sinceStart().operator_new, 0u);
}

// frameJacobianRate against central differences of frameJacobian along the joint rates, base at
// rest, on a model with a prismatic joint, a mimic joint, a general axis and a fixed link
TEST(Line, TheFrameJacobianRateMatchesDifferencesOfTheJacobian) {
  const Model model = parseUrdfString(probe::branchingUrdf(), "branching");
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VecX theta(model.njoints), qd(model.njoints);
  for (int j = 0; j < model.njoints; ++j) theta[j] = 0.8 * u(rng), qd[j] = u(rng);
  for (int f = 0; f < model.njoints; ++f)
    if (model.mimic_leader[f] >= 0) qd[f] = model.mimic_multiplier[f] * qd[model.mimic_leader[f]];
  Workspace ws(model);
  Mat6X Jd(6, model.nv()), Jp(6, model.nv()), Jm(6, model.nv());
  const double h = 1e-5;
  int checked = 0;
  for (int f = 0; f < static_cast<int>(model.frames.size()); ++f) {
    forwardKinematics(model, ws, BasePose{}, theta + h * qd);
    frameJacobian(model, ws, f, Jp);
    forwardKinematics(model, ws, BasePose{}, theta - h * qd);
    frameJacobian(model, ws, f, Jm);
    forwardKinematics(model, ws, BasePose{}, theta);
    computeBodyVelocities(model, ws, Vec6::Zero(), qd);
    frameJacobianRate(model, ws, f, Jd);
    const Mat6X fd = (Jp - Jm) / (2.0 * h);
    if (fd.cwiseAbs().maxCoeff() == 0.0) {  // a frame on the base: nothing turns it
      EXPECT_EQ(Jd.cwiseAbs().maxCoeff(), 0.0) << model.frames[f].name;
      continue;
    }
    EXPECT_LT((fd - Jd).cwiseAbs().maxCoeff(), 1e-8 * fd.cwiseAbs().maxCoeff()) << model.frames[f].name;
    ++checked;
  }
  EXPECT_GT(checked, 3);
}

// one state of a line segment: the analytic theta'' against fourth-order central differences of
// the rates along the path integrated from it (RK4, 20 steps per difference step), relative to the
// largest theta''; every stencil point on the same branch (line damped or not, projection damped
// or not) as the state. Returns the relative error
struct LineBranch {
  bool line_damped = false, rns_damped = false;
};
double lineAccelerationError(ReactionlessOde& ode, double t, const VecX& y0, double h, LineBranch& branch,
                             bool same_branch = true) {
  const int n = ode.model().njoints;
  VecX ydot(ode.size());
  auto f = [&](double tt, const VecX& y) {
    ode.rates(tt, y.data(), ydot.data());
    return VecX(ydot);
  };
  auto integrate = [&](double dt) {  // from (t, y0) over dt
    VecX y = y0;
    const int steps = 20;
    const double k = dt / steps;
    for (int i = 0; i < steps; ++i) {
      const double ti = t + i * k;
      const VecX k1 = f(ti, y), k2 = f(ti + 0.5 * k, y + 0.5 * k * k1), k3 = f(ti + 0.5 * k, y + 0.5 * k * k2),
                 k4 = f(ti + k, y + k * k3);
      y += k / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    return y;
  };
  const RnsReport r0 = ode.rates(t, y0.data(), ydot.data());
  branch.line_damped = ode.lastLineDamped();
  branch.rns_damped = r0.damped;
  VecX fd = VecX::Zero(n);
  const double w[4] = {-1.0, 8.0, -8.0, 1.0}, at[4] = {2.0, 1.0, -1.0, -2.0};
  for (int k = 0; k < 4; ++k) {
    const VecX y = integrate(at[k] * h);
    const RnsReport r = ode.rates(t + at[k] * h, y.data(), ydot.data());
    if (same_branch) {
      EXPECT_EQ(ode.lastLineDamped(), branch.line_damped) << "stencil point " << k << " on another branch";
    }
    EXPECT_EQ(r.damped, branch.rns_damped) << "stencil point " << k << " on another branch";
    fd += w[k] / (12.0 * h) * ydot.tail(n);
  }
  VecX qdd(n);
  ode.jointAcceleration(t, y0.data(), qdd);
  EXPECT_GT(qdd.cwiseAbs().maxCoeff(), 0.0);
  return (qdd - fd).cwiseAbs().maxCoeff() / qdd.cwiseAbs().maxCoeff();
}

// the line's analytic theta'' on every branch: undamped (line_damping 0) and damped (line_damping
// 1: always); positions in the base frame and relative to the centre of mass (world goals), with
// an orientation; the per-arm, combined and no projection, the projection itself damped; a model
// with a prismatic and a mimic joint. Each state starts at the segment's start angles at s = 0.3,
// off the line (the pull active), and again along the path
TEST(Line, TheAnalyticAccelerationMatchesDifferencesOfTheIntegratedRates) {
  struct Case {
    std::string what;
    Model model;
    bool undamped = true;  // also undamped (J P of full row rank)
    std::vector<double> q0;
    std::vector<EndEffectorGoal> goals;
    EeFrame frame = EeFrame::Base;
    RnsMode rns = RnsMode::PerArm;
    double rns_damping = 1e-6;
  };
  auto withOrientation = [](const Model& m, const std::vector<double>& q0, const std::string& name, const Vec3& dp,
                            const Vec3& phi) {
    const Pose X0 = poseAt(m, BasePose{}, Eigen::Map<const VecX>(q0.data(), m.njoints), name);
    EndEffectorGoal g = positionGoal(name, X0.p + dp);
    g.has_orientation = true;
    g.quaternion = quaternionFromRotation(Mat3(Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix() * X0.R));
    return g;
  };
  const Model kuka = test::loadModel("kuka7_base.urdf"), paper = test::loadModel("paper_dual6dof.urdf");
  const Model branching = parseUrdfString(probe::branchingUrdf(), "branching");
  const Vec3 kuka_goal(0.7771467135033356, 0.5319129503793321, 1.174383995672233);
  const EndEffectorGoal paper_a = positionGoal("arm_a_ee", Vec3(0.70, 1.30, -0.0176)),
                        paper_b = positionGoal("arm_b_ee", Vec3(-0.70, -1.30, -0.0176));
  std::vector<double> branching_q0(static_cast<std::size_t>(branching.njoints), 0.3);
  std::vector<Case> cases;
  cases.push_back({"kuka7 position", kuka, true, kKukaStart, {positionGoal("tool0", kuka_goal)}});
  cases.push_back({"kuka7 world position", kuka, true, kKukaStart, {positionGoal("tool0", kuka_goal)}, EeFrame::World});
  cases.push_back({"kuka7 position and orientation, rns none", kuka, true, kKukaStart,
                   {withOrientation(kuka, kKukaStart, "tool0", Vec3(0.02, 0.01, -0.01), 0.4 * Vec3(1.0, -2.0, 0.5).normalized())},
                   EeFrame::Base, RnsMode::None});
  cases.push_back({"paper arm_a position and orientation, combined", paper, true, kPaperStart,
                   {withOrientation(paper, kPaperStart, "arm_a_ee", Vec3(0.03, -0.02, 0.01), 0.3 * Vec3(0.2, 1.0, -0.4).normalized())},
                   EeFrame::Base, RnsMode::Combined});
  cases.push_back({"paper both arms, per-arm", paper, true, kPaperStart, {paper_a, paper_b}});
  cases.push_back({"paper both arms, world, projection damped", paper, true, kPaperStart, {paper_a, paper_b}, EeFrame::World,
                   RnsMode::PerArm, 0.99});
  // a4a: below the prismatic joint, J P of full row rank; a4b: below the mimic joint, J P of rank 2
  // for its 3 rows (damped only: undamped its rates are those of a singular Gram matrix)
  for (const char* name : {"a4a", "a4b"}) {
    const Pose X0 = poseAt(branching, BasePose{}, Eigen::Map<const VecX>(branching_q0.data(), branching.njoints), name);
    Case c{std::string("branching ") + name + ", combined", branching, name == std::string("a4a"), branching_q0,
           {positionGoal(name, X0.p + Vec3(0.03, -0.02, 0.02))}};
    c.rns = RnsMode::Combined;
    cases.push_back(c);
  }
  int line_damped = 0, line_undamped = 0, rns_damped = 0;
  double worst = 0.0;
  for (const Case& c : cases) {
    for (const double damping : {0.0, 1.0}) {
      if (damping == 0.0 && !c.undamped) continue;
      SCOPED_TRACE(c.what + (damping > 0.0 ? ", line damped" : ", line undamped"));
      PlanConfig cfg = lineConfig(c.q0);
      cfg.rns = c.rns;
      cfg.damping_threshold = c.rns_damping;
      cfg.ee_frame = c.frame;
      cfg.ee_goals = c.goals;
      const VecX q0 = Eigen::Map<const VecX>(c.q0.data(), c.model.njoints);
      ReactionlessOde ode(c.model, cfg.reactionlessOptions(c.model));
      ode.setLineTargets(lineTargets(c.model, cfg.ee_goals, cfg.ee_frame, cfg.base, q0));
      LineOptions lo;
      lo.damping = damping;
      ode.setSegmentLine(0.0, cfg.tf, lo);
      VecX y(ode.size());
      y << cfg.base.position, cfg.base.quaternion, q0;
      // at s = 0.3 from the start angles (off the line), then at s = 0.6 from where that went.
      // The differences' truncation falls as h^4 (1e-2 tf: up to 4e-3, 5e-4 tf: up to 3e-8)
      const double h = 5e-4 * cfg.tf;
      for (const double s : {0.3, 0.6}) {
        LineBranch branch;
        const double e = lineAccelerationError(ode, s * cfg.tf, y, h, branch);
        EXPECT_LT(e, 1e-6) << "s " << s;
        worst = std::max(worst, e);
        EXPECT_EQ(branch.line_damped, damping > 0.0);
        (branch.line_damped ? line_damped : line_undamped) += 1;
        rns_damped += branch.rns_damped;
        EXPECT_EQ(branch.rns_damped, c.rns_damping > 0.5 && c.rns != RnsMode::None);
        // on along the path to the next state (RK4, 200 steps of 0.3 tf / 200)
        VecX ydot(ode.size());
        const double dt = 0.3 * cfg.tf / 200;
        for (int i = 0; i < 200; ++i) {
          const double ti = s * cfg.tf + i * dt;
          ode.rates(ti, y.data(), ydot.data());
          const VecX k1 = ydot;
          VecX yy = y + 0.5 * dt * k1;
          ode.rates(ti + 0.5 * dt, yy.data(), ydot.data());
          const VecX k2 = ydot;
          yy = y + 0.5 * dt * k2;
          ode.rates(ti + 0.5 * dt, yy.data(), ydot.data());
          const VecX k3 = ydot;
          yy = y + dt * k3;
          ode.rates(ti + dt, yy.data(), ydot.data());
          y += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + ydot);
        }
      }
    }
  }
  EXPECT_GT(line_damped, 0);
  EXPECT_GT(line_undamped, 0);
  EXPECT_GT(rns_damped, 0);
  std::printf("worst relative theta'' error %.2e over %d states\n", worst, line_damped + line_undamped);
}

// the rank test at the start: more Cartesian rows than null-space directions (a pose goal, 6 rows,
// for kuka7_base's 4 null-space directions) leave J P without full row rank. lineSingularValues'
// ratio is at rounding level there (an SVD), where the Gram matrix's eigenvalues the rates use
// give square roots of rounding, up to 3.7e-9 on these starts (a new user saw 6.8e-9), above the
// planner's 1e-9 cut: the line was tried. With full row rank (a position goal) both agree
TEST(Line, TheStartsRankTestSeesAJPWithoutFullRowRank) {
  const Model model = test::loadModel("kuka7_base.urdf");
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  double worst_deficient = 0.0, worst_gram = 0.0, worst_agree = 0.0;
  PlanConfig noisiest;  // the start whose Gram ratio is largest
  for (int trial = 0; trial < 20; ++trial) {
    PlanConfig cfg = lineConfig(kKukaStart);
    for (double& q : cfg.q0) q += u(rng);
    const VecX q0 = Eigen::Map<const VecX>(cfg.q0.data(), model.njoints);
    const Pose X0 = poseAt(model, BasePose{}, q0, "tool0");
    EndEffectorGoal pose = positionGoal("tool0", X0.p + Vec3(0.02, 0.01, -0.01));
    pose.has_orientation = true;
    pose.quaternion = quaternionFromRotation(X0.R);
    cfg.ee_goals = {pose};
    ReactionlessOde ode(model, cfg.reactionlessOptions(model));
    ode.setLineTargets(lineTargets(model, cfg.ee_goals, cfg.ee_frame, cfg.base, q0));
    double smin = 0.0, smax = 0.0;
    ode.lineSingularValues(q0, smin, smax);
    ASSERT_GT(smax, 0.0);
    worst_deficient = std::max(worst_deficient, smin / smax);
    if (ode.lastLineSigmaMin() / smax >= worst_gram) {
      worst_gram = ode.lastLineSigmaMin() / smax;  // the rates' (Gram) value at the same state
      noisiest = cfg;
    }
    ReactionlessOde full(model, cfg.reactionlessOptions(model));
    full.setLineTargets(lineTargets(model, {positionGoal("tool0", X0.p)}, cfg.ee_frame, cfg.base, q0));
    full.lineSingularValues(q0, smin, smax);
    worst_agree = std::max(worst_agree, std::abs(smin - full.lastLineSigmaMin()) / smin);
  }
  EXPECT_LT(worst_deficient, 1e-12);
  EXPECT_LT(worst_agree, 1e-8);
  std::printf("[ measured ] rank deficient: SVD sigma ratio up to %.2g (Gram %.2g); full rank: within %.2g\n",
              worst_deficient, worst_gram, worst_agree);
  // the plan from the noisiest start: no line, shooting alone, out_of_reach the reason
  noisiest.max_iterations = 2;
  const PlanResult r = runPlan(model, noisiest);
  EXPECT_EQ(r.shooting.line_reason, StopReason::OutOfReach);
  EXPECT_EQ(r.shooting.line_segments, 0);
}

// where sigma_min(J P) crosses the damping threshold d the damping switches on C^1
// (lambda^2 = (d^2 - sigma^2)^2 / d^2), so theta'' is continuous there: the analytic theta'' with d
// just above and just below sigma_min agree, and it matches differences of the integrated rates
// whose stencil straddles the crossing (with lambda^2 = d^2 - sigma^2 theta'' stepped there, by
// 6.06 against 8.14 on this state: docs/shooting.md)
TEST(Line, TheAccelerationIsContinuousWhereTheDampingSwitchesOn) {
  const Model model = test::loadModel("kuka7_base.urdf");
  PlanConfig cfg = lineConfig(kKukaStart);
  cfg.ee_goals = {positionGoal("tool0", Vec3(0.7771467135033356, 0.5319129503793321, 1.174383995672233))};
  const VecX q0 = Eigen::Map<const VecX>(cfg.q0.data(), model.njoints);
  ReactionlessOde ode(model, cfg.reactionlessOptions(model));
  ode.setLineTargets(lineTargets(model, cfg.ee_goals, cfg.ee_frame, cfg.base, q0));
  double smin = 0.0, smax = 0.0;
  ode.lineSingularValues(q0, smin, smax);
  VecX y(ode.size());
  y << cfg.base.position, cfg.base.quaternion, q0;
  const double t = 0.3 * cfg.tf;
  VecX qdd_above(model.njoints), qdd_below(model.njoints);
  for (const double f : {1.0 + 1e-6, 1.0 - 1e-6}) {
    LineOptions lo;
    lo.damping = f * smin;
    ode.setSegmentLine(0.0, cfg.tf, lo);
    ode.jointAcceleration(t, y.data(), f > 1.0 ? qdd_above : qdd_below);
    EXPECT_EQ(ode.lastLineDamped(), f > 1.0);
  }
  EXPECT_LT((qdd_above - qdd_below).norm(), 1e-5 * qdd_above.norm()) << qdd_above.norm() << " " << qdd_below.norm();
  // the crossing inside the stencil: sigma_min moves along the path, d is its value at t
  LineOptions lo;
  lo.damping = smin;
  ode.setSegmentLine(0.0, cfg.tf, lo);
  int damped = 0;
  VecX ydot(ode.size()), yd0(ode.size());
  ode.rates(t, y.data(), yd0.data());
  for (const double dt : {-1e-3, 1e-3}) {  // the rates' side of the crossing, a little before and after
    const VecX yy = y + dt * cfg.tf * yd0;
    ode.rates(t + dt * cfg.tf, yy.data(), ydot.data());
    damped += ode.lastLineDamped();
  }
  EXPECT_EQ(damped, 1);  // one side damped, the other not
  // lambda^2 is C^1, not C^2: the third derivative of theta steps at the crossing, so the
  // stencil's error there is first order in h (a h / 6 for a step a of it) and falls with h; a
  // step in theta'' would leave half of that step (some 15 % here) at any h
  LineBranch branch;
  const double e1 = lineAccelerationError(ode, t, y, 5e-4 * cfg.tf, branch, /*same_branch=*/false);
  const double e2 = lineAccelerationError(ode, t, y, 5e-5 * cfg.tf, branch, /*same_branch=*/false);
  std::printf("theta'' across the damping switch: |above - below| / |above| %.2e; against the differences %.2e "
              "(h 5e-4 tf), %.2e (h 5e-5 tf)\n",
              (qdd_above - qdd_below).norm() / qdd_above.norm(), e1, e2);
  EXPECT_LT(e2, 0.2 * e1);
  EXPECT_LT(e2, 1e-3);
}

TEST(Line, TheOptionsAreChecked) {
  const Model model = test::loadModel("kuka7_base.urdf");
  EXPECT_EQ(parseCartesianPath("line"), CartesianPath::Line);
  EXPECT_EQ(parseCartesianPath("free"), CartesianPath::Free);
  EXPECT_THROW(parseCartesianPath("curved"), InputError);
  PlanConfig cfg = lineConfig(kKukaStart);
  cfg.ee_goals = {positionGoal("tool0", Vec3(0.7, 0.5, 1.1))};
  cfg.line_damping = -1.0;
  EXPECT_THROW(cfg.validate(model), InputError);
}

}  // namespace
}  // namespace rnsim
