// Invariants of integrated reactionless plans: along whole trajectories the coupling
// residual stays at rounding level, the base attitude is unchanged, the base translation equals
// its closed form, an independent replay of the joint path reproduces the base motion, segment
// switches and goal events are located exactly, and runs are reproducible.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <stdexcept>

#include "engine/crba.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"
#include "planning/planner.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/problems.hpp"
#include "tests/support/replay.hpp"

namespace rnsim {
namespace {

struct Case {
  std::string model;
  RnsMode rns;
  CouplingKind coupling;
};

std::string caseName(const ::testing::TestParamInfo<Case>& info) {
  std::string n = info.param.model.substr(0, info.param.model.find('.')) + "_" +
                  toString(info.param.rns) + "_" + toString(info.param.coupling);
  for (char& c : n)
    if (c == '-') c = '_';
  return n;
}

PlanConfig baseConfig(const Model& m, const Case& c, std::mt19937& rng) {
  PlanConfig cfg;
  cfg.q0 = test::randomJoints(m, rng);  // within the limits (prismatic joints are short)
  cfg.qf = test::randomJoints(m, rng);
  cfg.tf = 5.0;
  cfg.max_segments = 2;
  cfg.rns = c.rns;
  cfg.coupling = c.coupling;
  cfg.integrator.method = Method::Adams;
  cfg.integrator.rtol = 1e-10;
  cfg.integrator.atol = 1e-12;
  cfg.sample_dt = 0.05;
  cfg.base.position = Vec3(0.3, -0.2, 0.1);
  cfg.base.quaternion = test::randomQuaternion(rng);
  return cfg;
}

class PlanInvariants : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    model = test::loadModel(GetParam().model);
    std::mt19937 rng(11);
    cfg = baseConfig(model, GetParam(), rng);
    result = runPlan(model, cfg);
  }
  std::vector<VecX> jointPositions() const {
    std::vector<VecX> out;
    for (const auto& y : result.state) out.push_back(y.tail(model.njoints));
    return out;
  }
  std::vector<VecX> jointVelocities() const {
    std::vector<VecX> out;
    for (const auto& s : result.sample) out.push_back(s.joint_velocity);
    return out;
  }
  std::vector<BasePose> basePoses() const {
    std::vector<BasePose> out;
    for (const auto& y : result.state) out.push_back(BasePose{y.head<3>(), y.segment<4>(3)});
    return out;
  }
  Model model;
  PlanConfig cfg;
  PlanResult result;
};

TEST_P(PlanInvariants, CouplingResidualAtRoundingLevelAlongTrajectory) {
  ASSERT_GT(result.time.size(), 50u);
  ASSERT_NE(result.stop_reason, StopReason::EmptyNullSpace);
  Workspace ws(model);
  const int n = model.njoints;
  double worst = 0.0;
  double moved = 0.0;
  for (std::size_t i = 0; i < result.time.size(); ++i) {
    const VecX theta = result.state[i].tail(n);
    const VecX& thd = result.sample[i].joint_velocity;
    // the desired rates of the segment this sample belongs to
    const SegmentRecord* seg = &result.segments.front();
    for (const auto& s : result.segments)
      if (result.time[i] >= s.t_start) seg = &s;
    const double s = (result.time[i] - seg->t_start) / cfg.tf;
    const VecX zd = (Eigen::Map<const VecX>(cfg.qf.data(), n) - seg->q_start) *
                    (30.0 * s * s * (1 - s) * (1 - s) / cfg.tf);
    forwardKinematics(model, ws, BasePose{}, theta);
    computeCoupling(model, ws);
    for (const Arm& a : model.arms) {
      const bool whole = GetParam().rns == RnsMode::Combined;
      const int first = whole ? 0 : a.first_joint, size = whole ? n : a.num_joints;
      const MatX A = GetParam().coupling == CouplingKind::Angular ? MatX(ws.Ht_bm.middleCols(first, size))
                                                                  : MatX(ws.Hbm.middleCols(first, size));
      const double ref = (A * zd.segment(first, size)).norm();
      if (ref < 1e-9) continue;  // the ends of a segment, where the profile is zero
      worst = std::max(worst, (A * thd.segment(first, size)).norm() / ref);
      if (whole) break;
    }
    moved = std::max(moved, thd.norm());
  }
  EXPECT_GT(moved, 1e-3);  // the joints really move
  EXPECT_LT(worst, 1e-13);
}

TEST_P(PlanInvariants, BaseAttitudeUnchanged) {
  EXPECT_LE(result.max_attitude_deviation, 1e-14);
  // the norm is integrated like any component: held to the tolerance (rtol 1e-10), and pulled
  // back by the stabilising term; the attitude itself is what must stay at rounding level
  EXPECT_LE(result.max_quaternion_norm_error, 10 * cfg.integrator.rtol);
  EXPECT_LT(result.max_angular_momentum, 1e-12);
}

TEST_P(PlanInvariants, BaseTranslationEqualsClosedForm) {
  // the system CoM is fixed and the attitude constant: r0(t) = r0(0) - R (g(t) - g(0)), with g
  // the CoM relative to the base origin in base axes; checked to 1e-10 m, so integrate tightly
  cfg.integrator.rtol = 1e-12;
  cfg.integrator.atol = 1e-14;
  result = runPlan(model, cfg);
  Workspace ws(model);
  const int n = model.njoints;
  forwardKinematics(model, ws, BasePose{}, result.state.front().tail(n));
  const Vec3 g0 = ws.g;
  const Mat3 R = rotationFromQuaternion(cfg.base.quaternion);
  double worst = 0.0, largest = 0.0;
  for (std::size_t i = 0; i < result.time.size(); ++i) {
    forwardKinematics(model, ws, BasePose{}, result.state[i].tail(n));
    const Vec3 closed = cfg.base.position - R * (ws.g - g0);
    worst = std::max(worst, (result.state[i].head<3>() - closed).norm());
    largest = std::max(largest, (closed - cfg.base.position).norm());
  }
  EXPECT_LT(worst, 1e-10);
  if (GetParam().coupling == CouplingKind::Angular) {
    EXPECT_GT(largest, 1e-5) << "angular-only RNS should translate the base";
  } else {
    EXPECT_LT(largest, 1e-10) << "full RNS keeps the base in place";
  }
}

// Replays the written joint path and integrates the base motion with the base twist solved from
// momentum summed over bodies (velocity propagation, not the composite-rigid-body code).
TEST_P(PlanInvariants, IndependentReplayReproducesBaseMotion) {
  Workspace ws(model);
  auto baseTwist = [&](const BasePose& b, const VecX& th, const VecX& thd) {
    return test::zeroMomentumTwistBySum(model, ws, b, th, thd);
  };
  const test::ReplayError e = test::replayBase(result.time, jointPositions(), jointVelocities(),
                                               basePoses(), baseTwist);
  EXPECT_LT(e.position, 1e-7);
  EXPECT_LT(e.attitude, 1e-9);
}

TEST_P(PlanInvariants, SegmentSwitchesAtMultiplesOfTf) {
  ASSERT_FALSE(result.segments.empty());
  for (std::size_t k = 0; k < result.segments.size(); ++k) {
    const auto& s = result.segments[k];
    EXPECT_NEAR(s.t_start, k * cfg.tf, 1e-12);
    if (s.end_event == StopReason::SegmentEnd) {
      EXPECT_NEAR(s.t_end, (k + 1) * cfg.tf, 1e-12);
    }
  }
}

TEST_P(PlanInvariants, SegmentEndsDoNotDependOnTheTiming) {
  // theta' = P(theta) (theta_goal - theta_k) sigma'(t): the path is the solution of
  // d theta / d sigma = P(theta) (theta_goal - theta_k) for sigma from 0 to 1, whatever tf (and
  // whatever the profile sigma(t)); so is the base pose, a path integral of the joint motion
  for (double tf : {1.0, 25.0}) {
    SCOPED_TRACE(tf);
    PlanConfig other = cfg;
    other.tf = tf;
    const PlanResult r = runPlan(model, other);
    ASSERT_EQ(r.segments.size(), result.segments.size());
    for (std::size_t k = 0; k < r.segments.size(); ++k) {
      EXPECT_EQ(r.segments[k].end_event, result.segments[k].end_event);
      EXPECT_LT((r.segments[k].q_end - result.segments[k].q_end).cwiseAbs().maxCoeff(), 1e-8) << k;
    }
    EXPECT_LT((r.state.back().head<3>() - result.state.back().head<3>()).norm(), 1e-8);
    EXPECT_LT(ReactionlessOde::attitudeDeviation(r.state.back().segment<4>(3), result.state.back().segment<4>(3)), 1e-8);
    EXPECT_NEAR(r.time.back() / tf, result.time.back() / cfg.tf, 1e-9);  // the same fraction of the profile
  }
}

INSTANTIATE_TEST_SUITE_P(
    Plans, PlanInvariants,
    ::testing::Values(Case{"paper_dual6dof.urdf", RnsMode::PerArm, CouplingKind::Angular},
                      Case{"paper_dual6dof.urdf", RnsMode::Combined, CouplingKind::Angular},
                      Case{"paper_dual6dof.urdf", RnsMode::Combined, CouplingKind::Full},
                      Case{"kuka7_base.urdf", RnsMode::PerArm, CouplingKind::Angular},
                      Case{"kuka7_base.urdf", RnsMode::PerArm, CouplingKind::Full},
                      Case{"tri_arm.urdf", RnsMode::PerArm, CouplingKind::Angular},
                      Case{"tri_arm.urdf", RnsMode::Combined, CouplingKind::Full}),
    caseName);

TEST(Plan, UnprojectedProfileTurnsTheBaseAndReachesTheGoalAtTheGoalEvent) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  std::mt19937 rng(5);
  PlanConfig cfg = baseConfig(model, Case{"paper_dual6dof.urdf", RnsMode::None, CouplingKind::Angular}, rng);
  cfg.goal_tol = 1e-4;
  const PlanResult r = runPlan(model, cfg);
  EXPECT_EQ(r.stop_reason, StopReason::GoalReached);
  EXPECT_TRUE(r.goal_reached);
  EXPECT_GT(r.max_attitude_deviation, 1e-3);  // without the projection the base turns
  // the goal event is located at the tolerance, before the end of the segment
  ASSERT_EQ(r.segments.size(), 1u);
  EXPECT_EQ(r.segments[0].end_event, StopReason::GoalReached);
  EXPECT_LT(r.segments[0].t_end, cfg.tf);
  EXPECT_NEAR(r.goal_error, cfg.goalTolerance(), 1e-3 * cfg.goalTolerance());
}

// /trajectory/end_effector_orientation's samples: unit quaternions with w >= 0 whose change between
// close samples is the end effector's angular velocity from its geometric Jacobian and the base
// twist (a different code path: frameJacobian against framePose's rotations). Without the
// projection, so the base turns and its rotation is part of the end effector's.
TEST(Plan, EndEffectorOrientationsTurnAtTheJacobiansAngularVelocity) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  std::mt19937 rng(5);
  PlanConfig cfg = baseConfig(model, Case{"paper_dual6dof.urdf", RnsMode::None, CouplingKind::Angular}, rng);
  cfg.max_segments = 1;
  cfg.sample_dt = 0.002;
  const PlanResult r = runPlan(model, cfg);
  ASSERT_GT(r.max_attitude_deviation, 1e-3);
  const int n = model.njoints, E = static_cast<int>(model.end_effectors.size());
  ASSERT_EQ(E, 2);
  Workspace ws(model);
  Mat6X J(6, 6 + n);
  auto omega = [&](std::size_t i, int e) {
    const VecX& y = r.state[i];
    forwardKinematics(model, ws, BasePose{y.head<3>(), y.segment<4>(3)}, y.tail(n));
    frameJacobian(model, ws, model.end_effectors[e], J);
    VecX nu(6 + n);
    nu << r.sample[i].base_linear_velocity, r.sample[i].base_angular_velocity, r.sample[i].joint_velocity;
    return Vec3((J * nu).tail<3>());
  };
  double worst = 0.0, largest = 0.0;
  for (std::size_t i = 0; i + 1 < r.time.size(); i += 25) {
    const double dt = r.time[i + 1] - r.time[i];
    if (!(dt > 1e-4)) continue;  // an event sample right after a grid one
    for (int e = 0; e < E; ++e) {
      const Vec4 qa = r.sample[i].end_effector_orientation.col(e), qb = r.sample[i + 1].end_effector_orientation.col(e);
      EXPECT_NEAR(qa.norm(), 1.0, 1e-14);
      EXPECT_GE(qa[0], 0.0);
      const Eigen::AngleAxisd d(rotationFromQuaternion(qb) * rotationFromQuaternion(qa).transpose());
      const Vec3 fd = d.angle() * d.axis() / dt;
      const Vec3 w = 0.5 * (omega(i, e) + omega(i + 1, e));
      worst = std::max(worst, (fd - w).norm());
      largest = std::max(largest, w.norm());
    }
  }
  EXPECT_GT(largest, 1e-2);                 // the end effectors turn
  EXPECT_LT(worst, 1e-5 * largest) << worst;  // O(dt^2) of the central difference
}

TEST(Plan, ReachesAGoalAlongTheNullSpace) {
  // a small step along the reaction null space at q0: Extended RNS reaches it
  const Model model = test::loadModel("paper_dual6dof.urdf");
  std::mt19937 rng(8);
  PlanConfig cfg = baseConfig(model, Case{"paper_dual6dof.urdf", RnsMode::PerArm, CouplingKind::Angular}, rng);
  Workspace ws(model);
  const VecX q0 = Eigen::Map<const VecX>(cfg.q0.data(), model.njoints);
  forwardKinematics(model, ws, BasePose{}, q0);
  computeCoupling(model, ws);
  RnsOptions o;
  RnsWorkspace rws(model, o);
  VecX d = VecX::LinSpaced(model.njoints, -1, 1), pd(model.njoints);
  projectReactionNullSpace(model, ws, rws, d, pd);
  const VecX qf = q0 + 0.01 * pd / pd.cwiseAbs().maxCoeff();
  cfg.qf.assign(qf.data(), qf.data() + model.njoints);
  // the first segment leaves a second-order error (~1e-5 here) that further segments do not
  // remove (it lies mostly in the row space): the goal tolerance is set above it
  cfg.goal_tol = 1e-4;
  cfg.max_segments = 20;
  const PlanResult r = runPlan(model, cfg);
  EXPECT_EQ(r.stop_reason, StopReason::GoalReached);
  EXPECT_LE(r.goal_error, cfg.goalTolerance() * (1 + 1e-6));
  EXPECT_LE(r.max_attitude_deviation, 1e-14);
}

// the same samples, every state to the last bit, the same work
void expectBitIdentical(const PlanResult& a, const PlanResult& b) {
  ASSERT_EQ(a.time.size(), b.time.size());
  for (std::size_t i = 0; i < a.time.size(); ++i) {
    ASSERT_EQ(a.time[i], b.time[i]);
    ASSERT_TRUE((a.state[i].array() == b.state[i].array()).all()) << "sample " << i;
  }
  EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations);
  EXPECT_GT(a.rhs_evaluations, 0);
}

TEST(Plan, SameInputGivesBitIdenticalTrajectory) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  std::mt19937 rng(2);
  const PlanConfig cfg = baseConfig(model, Case{"paper_dual6dof.urdf", RnsMode::PerArm, CouplingKind::Angular}, rng);
  expectBitIdentical(runPlan(model, cfg), runPlan(model, cfg));
}

TEST(Plan, OptimisedVectorKernelsChangeNoBit) {
  // CVODE through rnsim's serial kernels (the default) and through SUNDIALS' own: the same
  // trajectory to the last bit, with Adams / fixed point and with BDF / Newton / projection
  const Model model = test::loadModel("paper_dual6dof.urdf");
  for (const Method method : {Method::Adams, Method::BDF}) {
    std::mt19937 rng(2);
    PlanConfig cfg = baseConfig(model, Case{"paper_dual6dof.urdf", RnsMode::PerArm, CouplingKind::Angular}, rng);
    cfg.integrator.method = method;
    cfg.integrator.nonlinear = method == Method::BDF ? NonlinearSolverKind::Newton : NonlinearSolverKind::FixedPoint;
    cfg.integrator.projection = method == Method::BDF;
    PlanConfig stock = cfg;
    stock.integrator.fast_vector_kernels = false;
    SCOPED_TRACE(method == Method::BDF ? "bdf" : "adams");
    expectBitIdentical(runPlan(model, cfg), runPlan(model, stock));
  }
}

class Discard : public PlanSampleSink {
 public:
  void sample(double, const VecX&, const ReactionlessSample&, int) override {}
};

// bit for bit, NaN equal to NaN
bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(Plan, SamplesAreThoseOfAFreshOdeAtTheSameState) {
  // the planner's ODE reuses its kinematics when the state is the same to the last bit (the root
  // function's at an output time): every output of every sample equals that of an ODE that has
  // evaluated nothing before
  const Model model = test::loadModel("paper_dual6dof.urdf");
  for (const Case& c : {Case{"", RnsMode::PerArm, CouplingKind::Angular}, Case{"", RnsMode::Combined, CouplingKind::Full}}) {
    std::mt19937 rng(5);
    PlanConfig cfg = baseConfig(model, c, rng);
    cfg.limit_gain = 0.5;
    const PlanResult r = runPlan(model, cfg);
    ASSERT_GT(r.time.size(), 10u);
    const ReactionlessOptions ro = cfg.reactionlessOptions(model);
    const VecX goal = Eigen::Map<const VecX>(cfg.qf.data(), model.njoints);
    for (std::size_t i = 0; i < r.time.size(); ++i) {
      std::size_t k = 0;
      while (k + 1 < r.segments.size() && r.time[i] > r.segments[k].t_end) ++k;
      ReactionlessOde fresh(model, ro);
      fresh.setSegment(r.segments[k].t_start, cfg.tf, r.segments[k].q_start, goal);
      ReactionlessSample s = fresh.makeSample();
      fresh.evaluate(r.time[i], r.state[i].data(), s);
      const ReactionlessSample& p = r.sample[i];
      auto same = [](const auto& a, const auto& b) {
        return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
      };
      ASSERT_TRUE(same(s.joint_velocity, p.joint_velocity) && same(s.joint_acceleration, p.joint_acceleration) &&
                  same(s.base_linear_velocity, p.base_linear_velocity) &&
                  same(s.base_angular_velocity, p.base_angular_velocity) && same(s.linear_momentum, p.linear_momentum) &&
                  same(s.angular_momentum, p.angular_momentum) && same(s.end_effector_position, p.end_effector_position) &&
                  same(s.end_effector_orientation, p.end_effector_orientation) &&
                  same(s.joint_torque, p.joint_torque) && sameBits(s.sigma_ratio, p.sigma_ratio))
          << toString(c.rns) << " " << toString(c.coupling) << ", sample " << i << " at t = " << r.time[i];
    }
  }
}

// the states an integrator reports as its step ends (StepObserver), row after row in y
struct StepStates : StepObserver {
  std::vector<double> t, y;
  int n = 0;
  void stepEnd(double time, const double* state) override {
    t.push_back(time);
    y.insert(y.end(), state, state + n);
  }
  VecX state(std::size_t i) const { return Eigen::Map<const VecX>(y.data() + i * static_cast<std::size_t>(n), n); }
};

// The summary's momentum and velocity maxima are those of the start, the integrator's step ends
// and the segment ends, not of the grid samples, in either output mode: checked against the
// plan's segments integrated here (the planner's ODE with exact roots, roots once per step),
// each of those points evaluated by a second ODE's full outputs (ReactionlessOde::evaluate)
TEST(Plan, RateMaximaAreThoseOfTheStepEndsTheStartAndTheSegmentEnds) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  const int n = model.njoints;
  for (const Method method : {Method::Adams, Method::RK4})
    for (const Case& c : {Case{"", RnsMode::PerArm, CouplingKind::Angular}, Case{"", RnsMode::Combined, CouplingKind::Full}}) {
      std::mt19937 rng(5);
      PlanConfig cfg = baseConfig(model, c, rng);
      cfg.max_segments = 3;
      cfg.integrator.method = method;
      cfg.integrator.dt = 0.02;
      SCOPED_TRACE(toString(method) + " " + toString(c.rns) + " " + toString(c.coupling));
      const PlanResult full = runPlan(model, cfg), summary = runPlan(model, cfg, nullptr, PlanOutputs::SummaryOnly);
      ASSERT_FALSE(full.segments.empty());
      ReactionlessOde ode(model, cfg.reactionlessOptions(model)), outputs(model, cfg.reactionlessOptions(model));
      ReactionlessProblem problem(ode);
      IntegratorOptions o = cfg.integrator;
      o.roots_at_outputs = false;
      auto integ = makeIntegrator(problem, o);
      StepStates steps;
      steps.n = ode.size();
      integ->setStepObserver(&steps);
      double L = 0.0, P = 0.0, V = 0.0;
      ReactionlessSample x = outputs.makeSample();
      auto fold = [&](double time, const VecX& state) {
        outputs.evaluate(time, state.data(), x);
        L = std::max(L, x.angular_momentum.norm());
        P = std::max(P, x.linear_momentum.norm());
        for (int j = 0; j < n; ++j) V = std::max(V, std::abs(x.joint_velocity[j]) / model.velocity_limit[j]);
      };
      const VecX goal = Eigen::Map<const VecX>(cfg.qf.data(), n);
      VecX y(ode.size());
      y << cfg.base.position, cfg.base.quaternion, Eigen::Map<const VecX>(cfg.q0.data(), n);
      double t = 0.0;
      outputs.setSegment(t, cfg.tf, y.tail(n), goal);
      fold(t, y);  // the start
      for (const SegmentRecord& seg : full.segments) {
        ASSERT_EQ(seg.end_event, StopReason::SegmentEnd);  // no event inside: each runs to its end
        ode.setSegment(t, cfg.tf, y.tail(n), goal);
        outputs.setSegment(t, cfg.tf, y.tail(n), goal);
        const std::size_t first = steps.t.size();
        integ->reset(t, y.data());
        integ->setHorizon(t + cfg.tf);
        integ->setStopTime(t + cfg.tf);
        while (integ->advance(t + cfg.tf, y.data(), &t) == AdvanceStatus::RootFound) {
        }  // a root that turned back: on to the end
        ASSERT_EQ(t, seg.t_end);
        ASSERT_TRUE((y.tail(n).array() == seg.q_end.array()).all());  // the plan's path, bit for bit
        ASSERT_GT(steps.t.size(), first + 10);
        for (std::size_t i = first; i < steps.t.size(); ++i) fold(steps.t[i], steps.state(i));
        fold(t, y);  // the segment's end
      }
      for (const PlanResult* r : {&full, &summary}) {
        EXPECT_TRUE(sameBits(r->max_angular_momentum, L)) << r->max_angular_momentum << " " << L;
        EXPECT_TRUE(sameBits(r->max_linear_momentum, P)) << r->max_linear_momentum << " " << P;
        EXPECT_TRUE(sameBits(r->max_velocity_ratio, V)) << r->max_velocity_ratio << " " << V;
      }
      // the grid samples are not among those points: their velocities are the full run's own, and
      // the shortest tf comes from them (and the torques)
      double sampled = 0.0, effort = 0.0;
      for (const ReactionlessSample& g : full.sample)
        for (int j = 0; j < n; ++j) {
          sampled = std::max(sampled, std::abs(g.joint_velocity[j]) / model.velocity_limit[j]);
          effort = std::max(effort, std::abs(g.joint_torque[j]) / model.effort_limit[j]);
        }
      // the grid samples are points inside the steps, not step ends (Adams' steps are adaptive;
      // RK4's fixed 0.02 s steps end on some grid times): the maxima above did not see them
      const std::set<double> ends(steps.t.begin(), steps.t.end());
      int grid = 0, inside = 0;
      for (std::size_t i = 0; i < full.time.size(); ++i)
        if (full.sample_event[i] == 0) {
          ++grid;
          inside += ends.count(full.time[i]) == 0;
        }
      EXPECT_GT(grid, 10);
      if (method == Method::Adams) {
        EXPECT_EQ(inside, grid);
      } else {
        EXPECT_LT(inside, grid);
      }
      EXPECT_NEAR(sampled, V, 1e-2 * V);  // the same peak, seen at other points
      EXPECT_TRUE(sameBits(full.max_effort_ratio, effort));
      EXPECT_TRUE(sameBits(full.shortest_tf_within_limits, cfg.tf * std::max({sampled, V, std::sqrt(effort)})));
    }
}

TEST(Plan, SummaryOnlyGivesTheSameSummaryBitForBit) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  for (const Case& c : {Case{"", RnsMode::PerArm, CouplingKind::Angular}, Case{"", RnsMode::Combined, CouplingKind::Full}}) {
    for (const bool tf_auto : {false, true})
    for (const bool at_goal : {false, true}) {  // at the goal: nothing moves, the reference's ratios are 0
      std::mt19937 rng(3);
      PlanConfig cfg = baseConfig(model, c, rng);
      cfg.tf_auto = tf_auto;
      if (at_goal) cfg.qf = cfg.q0;
      SCOPED_TRACE(std::string(toString(c.rns)) + " " + toString(c.coupling) + (tf_auto ? ", tf auto" : "") +
                   (at_goal ? ", at the goal" : ""));
      const PlanResult a = runPlan(model, cfg);
      const PlanResult b = runPlan(model, cfg, nullptr, PlanOutputs::SummaryOnly);
      EXPECT_TRUE(b.time.empty() && b.state.empty() && b.sample.empty() && b.sample_event.empty());
      EXPECT_EQ(a.samples, b.samples);
      EXPECT_EQ(a.stop_reason, b.stop_reason);
      EXPECT_EQ(a.segments.size(), b.segments.size());
      for (std::size_t k = 0; k < std::min(a.segments.size(), b.segments.size()); ++k) {
        EXPECT_TRUE(sameBits(a.segments[k].t_end, b.segments[k].t_end)) << k;
        EXPECT_TRUE((a.segments[k].q_end.array() == b.segments[k].q_end.array()).all()) << k;
        EXPECT_TRUE(sameBits(a.segments[k].null_fraction, b.segments[k].null_fraction)) << k;
      }
      for (const auto m : {&PlanResult::tf, &PlanResult::goal_error, &PlanResult::goal_error_norm, &PlanResult::null_fraction,
                           &PlanResult::max_attitude_deviation, &PlanResult::max_base_displacement,
                           &PlanResult::final_base_displacement, &PlanResult::max_angular_momentum,
                           &PlanResult::max_linear_momentum, &PlanResult::max_quaternion_norm_error,
                           &PlanResult::max_velocity_ratio})
        EXPECT_TRUE(sameBits(a.*m, b.*m)) << a.*m << " " << b.*m;
      EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations);
      EXPECT_EQ(a.stats.steps, b.stats.steps);
      EXPECT_TRUE(std::isnan(b.min_sigma_ratio));
      if (tf_auto) {  // from the reference run, which computes every output
        EXPECT_TRUE(sameBits(a.max_effort_ratio, b.max_effort_ratio));
        EXPECT_TRUE(sameBits(a.shortest_tf_within_limits, b.shortest_tf_within_limits));
      } else {
        EXPECT_TRUE(std::isnan(b.max_effort_ratio) && std::isnan(b.shortest_tf_within_limits));
      }
    }
  }
  Discard none;
  std::mt19937 rng(3);
  const PlanConfig cfg = baseConfig(model, Case{"", RnsMode::PerArm, CouplingKind::Angular}, rng);
  EXPECT_THROW(runPlan(model, cfg, &none, PlanOutputs::SummaryOnly), std::logic_error);
}

TEST(Plan, EmptyNullSpaceStopsAtOnce) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  std::mt19937 rng(2);
  PlanConfig cfg = baseConfig(model, Case{"paper_dual6dof.urdf", RnsMode::PerArm, CouplingKind::Full}, rng);
  const PlanResult r = runPlan(model, cfg);
  EXPECT_EQ(r.stop_reason, StopReason::EmptyNullSpace);
  EXPECT_FALSE(r.goal_reached);
}

TEST(Plan, ExtendedRnsStallsOnAnArbitraryGoalWithResidualInRowSpace) {
  // the prototype's finding, reproduced: the error settles where it lies in the row space of Ht
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg;
  std::mt19937 rng(24);
  std::uniform_real_distribution<double> u(-1.5707963267948966, 1.5707963267948966);
  for (int j = 0; j < model.njoints; ++j) {
    cfg.q0.push_back(u(rng));
    cfg.qf.push_back(u(rng));
  }
  cfg.max_segments = 60;
  const PlanResult r = runPlan(model, cfg);
  EXPECT_EQ(r.stop_reason, StopReason::Stalled);
  EXPECT_GT(r.goal_error, 0.1);
  EXPECT_LT(r.null_fraction, 0.1);  // mostly in the row space
  EXPECT_LE(r.max_attitude_deviation, 1e-14);
}

}  // namespace
}  // namespace rnsim
