// Plans that end on the two rarer events, end to end: an algorithmic singularity (the coupling's
// sigma_min / sigma_max falling to singular_stop) and a joint reaching a position limit. Each plan
// is set up from an unconstrained run of the same motion (the threshold between the start's
// ratio and the path's smallest; the limit inside the path's overshoot of a joint), then checked:
// the stop reason, the event time against a bisection of the root function along an independent
// integration (classical RK4 written here, not the integrators under test), and the file.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <random>

#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"
#include "engine/reactionless_ode.hpp"
#include "engine/urdf.hpp"
#include "experiments/io/h5.hpp"
#include "experiments/plan_config.hpp"
#include "experiments/plan_output.hpp"
#include "planning/planner.hpp"
#include "tests/support/fixture.hpp"

namespace rnsim {
namespace {

PlanConfig firstSegmentPlan(const Model& model, std::uint32_t seed) {
  PlanConfig cfg;
  std::mt19937 rng(seed);
  cfg.q0 = test::randomJoints(model, rng);
  cfg.qf = test::randomJoints(model, rng);
  cfg.tf = 5.0;
  cfg.max_segments = 1;
  cfg.sample_dt = 0.02;
  cfg.integrator.rtol = 1e-12;
  cfg.integrator.atol = 1e-14;
  return cfg;
}

// theta(t) of the plan's first segment by classical RK4 on a fine grid, and in between by one RK4
// step from the grid point before t
class Rk4Path {
 public:
  Rk4Path(const Model& model, const PlanConfig& cfg, int steps)
      : ode_(model, cfg.reactionlessOptions()), h_(cfg.tf / steps) {
    const int n = model.njoints;
    VecX y(ode_.size());
    y << cfg.base.position, cfg.base.quaternion, Eigen::Map<const VecX>(cfg.q0.data(), n);
    ode_.setSegment(0.0, cfg.tf, y.tail(n), Eigen::Map<const VecX>(cfg.qf.data(), n));
    grid_.push_back(y);
    for (int k = 0; k < steps; ++k) grid_.push_back(step(k * h_, grid_.back(), h_));
  }
  VecX at(double t) {
    const int k = std::min(static_cast<int>(t / h_), static_cast<int>(grid_.size()) - 2);
    return step(k * h_, grid_[k], t - k * h_);
  }
  double root(double t, int which) {
    const VecX y = at(t);
    double g[ReactionlessOde::kNumRoots];
    ode_.roots(t, y.data(), g);
    return g[which];
  }

 private:
  VecX step(double t, const VecX& y, double h) {
    VecX k1(y.size()), k2(y.size()), k3(y.size()), k4(y.size());
    ode_.rates(t, y.data(), k1.data());
    VecX y2 = y + 0.5 * h * k1;
    ode_.rates(t + 0.5 * h, y2.data(), k2.data());
    VecX y3 = y + 0.5 * h * k2;
    ode_.rates(t + 0.5 * h, y3.data(), k3.data());
    VecX y4 = y + h * k3;
    ode_.rates(t + h, y4.data(), k4.data());
    return y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  ReactionlessOde ode_;
  double h_;
  std::vector<VecX> grid_;
};

// the first time in (0, t_hi] where the root function goes from positive to <= 0, by bisection
double firstRoot(Rk4Path& path, int which, double t_hi) {
  // bracket on a fine scan, then bisect
  const int scan = 2000;
  double a = 0.0;
  for (int k = 1; k <= scan; ++k) {
    const double t = t_hi * k / scan;
    if (path.root(t, which) <= 0.0) {
      double lo = a, hi = t;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (path.root(mid, which) > 0.0 ? lo : hi) = mid;
      }
      return 0.5 * (lo + hi);
    }
    a = t;
  }
  return -1.0;
}

// the file says the same: root stop_reason, the last sample flagged as the event, the segment's
// end event
void expectFileSays(const Model& model, const PlanConfig& cfg, const PlanResult& r, const char* reason,
                    int event_code) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("rnsim-events-" + std::to_string(::getpid()) + "-" + reason);
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "plan.h5").string();
  writePlanFile(path, model, PlanJob{model.source, path, "", cfg, {}}, r);
  {
    const h5::File f = h5::File::openReadOnly(path);
    EXPECT_EQ(f.readAttributeString("stop_reason"), reason);
    EXPECT_FALSE(f.readAttributeBool("goal_reached"));
    const std::vector<double> ev = f.readDoubles("trajectory/sample_event");
    ASSERT_FALSE(ev.empty());
    EXPECT_EQ(ev.back(), event_code);
    const std::vector<double> time = f.readDoubles("trajectory/time");
    EXPECT_DOUBLE_EQ(time.back(), r.time.back());
    EXPECT_EQ(f.readStrings("segments/end_event"), std::vector<std::string>{reason});
  }
  std::filesystem::remove_all(dir);
}

TEST(PlanEvents, StopsAtTheSingularityWhereTheSigmaRatioReachesTheThreshold) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = firstSegmentPlan(model, 41);
  cfg.singular_stop = 0.0;  // unconstrained: the path's ratio
  const PlanResult free_run = runPlan(model, cfg);
  const double start = free_run.sample.front().sigma_ratio;
  double lowest = start;
  for (const auto& s : free_run.sample) lowest = std::min(lowest, s.sigma_ratio);
  ASSERT_LT(lowest, 0.8 * start) << "the motion must pass closer to a singularity than it starts";
  cfg.singular_stop = 0.5 * (start + lowest);
  const PlanResult r = runPlan(model, cfg);
  EXPECT_EQ(r.stop_reason, StopReason::Singular);
  ASSERT_EQ(r.segments.size(), 1u);
  EXPECT_EQ(r.segments[0].end_event, StopReason::Singular);
  EXPECT_EQ(r.sample_event.back(), 1 + ReactionlessOde::Singular);
  const double t_event = r.time.back();
  EXPECT_GT(t_event, 0.0);
  EXPECT_LT(t_event, cfg.tf);
  // at the event the exact ratio is the threshold (the root uses Gram eigenvalues: 1e-6 relative)
  EXPECT_NEAR(r.sample.back().sigma_ratio, cfg.singular_stop, 1e-6 * cfg.singular_stop);
  Rk4Path path(model, cfg, 4000);
  const double t_bisect = firstRoot(path, ReactionlessOde::Singular, cfg.tf);
  EXPECT_NEAR(t_event, t_bisect, 1e-6);
  expectFileSays(model, cfg, r, "singular", 1 + ReactionlessOde::Singular);
}

// collects what a run streams
class Collect : public PlanSampleSink {
 public:
  void sample(double t, const VecX& state, const ReactionlessSample& s, int event) override {
    time.push_back(t);
    states.push_back(state);
    samples.push_back(s);
    events.push_back(event);
  }
  std::vector<double> time;
  std::vector<VecX> states;
  std::vector<ReactionlessSample> samples;
  std::vector<int> events;
};

// The planner bounds the singular root where it is safely positive and runs again with exact roots
// where the root reached 0 (ReactionlessProblem): a sink that already has the samples before the
// event gets each sample once, the same ones, bit for bit, as a run that keeps them. A case of a
// random sweep (combined blocks, singular_stop 0.02) whose singular root is bounded at the start
// and stops singular in its second segment.
TEST(PlanEvents, ASingularPlanGivesItsSinkEverySampleOnce) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg;
  cfg.q0 = {-1.4874400055448649, 0.7197545882277909, 1.1951093536300328,  -1.391956652923417,
            0.5670843562386008,  -1.4570714523107338, -0.5957391887060716, -0.009208169292475255,
            -0.12482707736165732, -1.1423810587645025, 0.8775966535456519, -0.4863301435586709};
  cfg.qf = {-1.459163741445698, -0.899838322344362,  -0.9474300803610799, -0.46464258503043143,
            -0.4830762595084188, -1.143068068648088, 0.9680103738433345,  1.3232490550864435,
            -0.05230595794479043, -0.9399993573319183, -1.02199087551916, -0.70479253418922};
  cfg.rns = RnsMode::Combined;
  cfg.singular_stop = 0.02;
  cfg.tf = 10.0;
  cfg.max_segments = 20;
  {  // the root is bounded at the start: the bounded run is not the exact one there, it runs again
    ReactionlessOde ode(model, cfg.reactionlessOptions(model));
    VecX y(ode.size());
    y << cfg.base.position, cfg.base.quaternion, Eigen::Map<const VecX>(cfg.q0.data(), model.njoints);
    ode.setSegment(0.0, cfg.tf, y.tail(model.njoints), Eigen::Map<const VecX>(cfg.qf.data(), model.njoints));
    double g[ReactionlessOde::kNumRoots], exact[ReactionlessOde::kNumRoots];
    ASSERT_FALSE(ode.roots(0.0, y.data(), g, /*bounded=*/true));
    EXPECT_TRUE(ode.roots(0.0, y.data(), exact));
    EXPECT_GT(g[ReactionlessOde::Singular], 0.0);
    EXPECT_LE(g[ReactionlessOde::Singular], exact[ReactionlessOde::Singular]);
    for (const int k : {ReactionlessOde::SegmentEnd, ReactionlessOde::GoalReached, ReactionlessOde::JointLimit})
      EXPECT_EQ(g[k], exact[k]);
  }
  const PlanResult r = runPlan(model, cfg);
  ASSERT_EQ(r.stop_reason, StopReason::Singular);
  ASSERT_GE(r.segments.size(), 2u);
  Collect sink;
  const PlanResult streamed = runPlan(model, cfg, &sink);
  EXPECT_EQ(streamed.stop_reason, StopReason::Singular);
  EXPECT_EQ(streamed.samples, r.samples);
  EXPECT_EQ(streamed.rhs_evaluations, r.rhs_evaluations);
  ASSERT_EQ(sink.time.size(), r.time.size());
  for (std::size_t i = 0; i < r.time.size(); ++i) {
    EXPECT_EQ(sink.time[i], r.time[i]) << i;
    EXPECT_EQ(sink.states[i], r.state[i]) << i;
    EXPECT_EQ(sink.samples[i].joint_velocity, r.sample[i].joint_velocity) << i;
    EXPECT_EQ(sink.samples[i].joint_torque, r.sample[i].joint_torque) << i;
    EXPECT_EQ(sink.events[i], r.sample_event[i]) << i;
  }
  // at the event the exact ratio is the threshold (the root's Gram eigenvalues: 1e-6 relative)
  EXPECT_EQ(r.sample_event.back(), 1 + ReactionlessOde::Singular);
  EXPECT_NEAR(r.sample.back().sigma_ratio, cfg.singular_stop, 1e-6 * cfg.singular_stop);
}

TEST(PlanEvents, StopsAtAJointLimitInsideThePathsOvershoot) {
  Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg = firstSegmentPlan(model, 43);
  const PlanResult free_run = runPlan(model, cfg);
  // the joint whose path overshoots both its start and its goal the most
  int joint = -1;
  double overshoot = 0.0;
  for (int j = 0; j < model.njoints; ++j) {
    double top = -1e300;
    for (const auto& y : free_run.state) top = std::max(top, y[7 + j]);
    const double over = top - std::max(cfg.q0[j], cfg.qf[j]);
    if (over > overshoot) {
      overshoot = over;
      joint = j;
    }
  }
  ASSERT_GE(joint, 0);
  ASSERT_GT(overshoot, 1e-3);
  const double upper = std::max(cfg.q0[joint], cfg.qf[joint]) + 0.5 * overshoot;
  setJointLimits(model, joint, model.lower[joint], upper);
  const PlanResult r = runPlan(model, cfg);
  EXPECT_EQ(r.stop_reason, StopReason::JointLimit);
  ASSERT_EQ(r.segments.size(), 1u);
  EXPECT_EQ(r.segments[0].end_event, StopReason::JointLimit);
  EXPECT_EQ(r.sample_event.back(), 1 + ReactionlessOde::JointLimit);
  // the joint stopped at its limit, every joint within its limits
  EXPECT_NEAR(r.state.back()[7 + joint], upper, 1e-9);
  for (const auto& y : r.state)
    for (int j = 0; j < model.njoints; ++j) EXPECT_LE(y[7 + j], model.upper[j] + 1e-9);
  // the end on the limit, not the event's slack beyond it: a valid start for the next plan
  EXPECT_LE(r.state.back()[7 + joint], upper);
  EXPECT_EQ(r.segments[0].q_end[joint], r.state.back()[7 + joint]);
  PlanConfig next = cfg;
  for (int j = 0; j < model.njoints; ++j) next.q0[static_cast<std::size_t>(j)] = r.state.back()[7 + j];
  EXPECT_NO_THROW(runPlan(model, next));
  Rk4Path path(model, cfg, 4000);
  const double t_bisect = firstRoot(path, ReactionlessOde::JointLimit, cfg.tf);
  EXPECT_NEAR(r.time.back(), t_bisect, 1e-6);
  expectFileSays(model, cfg, r, "joint_limit", 1 + ReactionlessOde::JointLimit);
}

// an antenna on the base (one revolute joint, its child's CoM off the axis) is an RNS block of its
// own whose 3 x 1 angular coupling has full column rank: it is frozen and stays still, and the
// arms plan as without it (it used to end every per-arm plan at t = 0 as "singular")
TEST(PlanEvents, AFrozenAntennaStaysStillAndDoesNotStopThePlan) {
  const Model plain = test::loadModel("paper_dual6dof.urdf");
  const Model model = test::paperModelWithAntenna();
  ASSERT_EQ(model.njoints, plain.njoints + 1);
  ASSERT_EQ(model.arms.size(), 3u);
  PlanConfig cfg = firstSegmentPlan(plain, 47);
  cfg.q0.push_back(0.3);
  cfg.qf.push_back(-0.4);  // the antenna is asked to move, but cannot without turning the base
  const PlanResult r = runPlan(model, cfg);
  EXPECT_EQ(r.frozen_blocks, 1);
  EXPECT_EQ(r.stop_reason, StopReason::MaxSegments);
  ASSERT_EQ(r.segments.size(), 1u);
  EXPECT_EQ(r.segments[0].end_event, StopReason::SegmentEnd);
  EXPECT_EQ(r.sample_event.back(), 1 + ReactionlessOde::SegmentEnd);
  EXPECT_GT(r.min_sigma_ratio, 1e-7);
  // the antenna stays where it started, the arms moved as far as without the antenna's block
  for (const auto& y : r.state) EXPECT_EQ(y[7 + plain.njoints], 0.3);
  EXPECT_GT((r.state.back().segment(7, plain.njoints) - r.state.front().segment(7, plain.njoints)).norm(), 0.1);
  EXPECT_LT(r.max_attitude_deviation, 1e-14);
}

// a run that ends at its start flags its one sample with that event, as a later event's sample is
TEST(PlanEvents, ARunEndingAtItsStartFlagsItsSample) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig at_goal = firstSegmentPlan(model, 53);
  at_goal.qf = at_goal.q0;
  const PlanResult a = runPlan(model, at_goal);
  EXPECT_EQ(a.stop_reason, StopReason::GoalReached);
  ASSERT_EQ(a.sample_event.size(), 1u);
  EXPECT_EQ(a.sample_event[0], 1 + ReactionlessOde::GoalReached);
  PlanConfig singular = firstSegmentPlan(model, 53);
  singular.singular_stop = 0.999;  // every pose is closer to a singularity than that
  const PlanResult b = runPlan(model, singular);
  EXPECT_EQ(b.stop_reason, StopReason::Singular);
  ASSERT_EQ(b.sample_event.size(), 1u);
  EXPECT_EQ(b.sample_event[0], 1 + ReactionlessOde::Singular);
  EXPECT_TRUE(b.segments.empty());
}

// the robot's velocity and effort limits: the summary's largest ratios scale as 1/tf and 1/tf^2
// (the path does not depend on tf), and the shortest tf within the limits it reports is where a
// brute-force scan over tf (sampled at the same fractions of the segment) first keeps both <= 1.
// The velocity ratio is taken at the step ends (and start, events, segment ends), the shortest
// tf's at those and at the samples: both ratios checked against the samples' own outputs too
TEST(PlanLimits, ShortestTfWithinLimitsAgreesWithABruteForceScan) {
  const Model model = test::loadModel("kuka7_base.urdf");
  auto plan = [&](double tf) {
    PlanConfig cfg;
    cfg.q0 = {0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3};
    cfg.qf = {0.7, -0.1, 0.7, -0.1, 0.7, -0.1, 0.7};
    cfg.tf = tf;
    cfg.max_segments = 1;
    cfg.sample_dt = tf / 400.0;
    cfg.integrator.rtol = 1e-12;
    cfg.integrator.atol = 1e-14;
    return runPlan(model, cfg);
  };
  // the samples' own largest ratios, from their outputs and the model's limits
  auto sampled = [&](const PlanResult& r, double& velocity, double& effort) {
    velocity = effort = 0.0;
    for (const ReactionlessSample& x : r.sample)
      for (int j = 0; j < model.njoints; ++j) {
        velocity = std::max(velocity, std::abs(x.joint_velocity[j]) / model.velocity_limit[j]);
        effort = std::max(effort, std::abs(x.joint_torque[j]) / model.effort_limit[j]);
      }
  };
  const PlanResult nominal = plan(2.0);
  ASSERT_GT(nominal.max_velocity_ratio, 0.0);
  ASSERT_GT(nominal.max_effort_ratio, 0.0);
  double velocity = 0.0, effort = 0.0;
  sampled(nominal, velocity, effort);
  EXPECT_EQ(nominal.max_effort_ratio, effort);
  EXPECT_NEAR(nominal.max_velocity_ratio, velocity, 1e-5 * velocity);  // the same peak at other points
  const double shortest = nominal.shortest_tf_within_limits;
  EXPECT_NEAR(shortest, 2.0 * std::max({velocity, nominal.max_velocity_ratio, std::sqrt(effort)}), 1e-12);
  double first_within = 0.0;
  for (int k = 0; k <= 60; ++k) {
    const double tf = shortest * (0.7 + 0.01 * k);
    const PlanResult r = plan(tf);
    EXPECT_NEAR(r.max_velocity_ratio * tf, nominal.max_velocity_ratio * 2.0, 1e-6 * nominal.max_velocity_ratio * 2.0);
    EXPECT_NEAR(r.max_effort_ratio * tf * tf, nominal.max_effort_ratio * 4.0, 1e-6 * nominal.max_effort_ratio * 4.0);
    double v = 0.0, e = 0.0;
    sampled(r, v, e);
    EXPECT_NEAR(v * tf, velocity * 2.0, 1e-6 * velocity * 2.0);
    if (first_within == 0.0 && std::max(v, r.max_velocity_ratio) <= 1.0 && r.max_effort_ratio <= 1.0) first_within = tf;
  }
  // the scan's first tf within the limits is the first scan point at or past the shortest tf
  EXPECT_GE(first_within, shortest * (1.0 - 1e-6));
  EXPECT_LT(first_within, shortest * 1.0100001);
}

// bad input is refused before anything else: a model whose null space is empty (every block
// frozen: sliders under full coupling) stops the plan at its start, yet a bad integrator option
// is reported first, not after a written "empty_null_space" file
TEST(PlanEvents, BadOptionsAreRefusedEvenWhenThePlanWouldStopAtTheStart) {
  const Model model = test::loadModel(test::sourcePath("tests/models/sliders_through_com.urdf"));
  PlanConfig cfg;
  cfg.q0 = {0.0, 0.0};
  cfg.qf = {0.1, -0.1};
  cfg.rns = RnsMode::PerArm;
  cfg.coupling = CouplingKind::Full;
  EXPECT_EQ(runPlan(model, cfg).stop_reason, StopReason::EmptyNullSpace);
  for (const double rtol : {0.0, -1.0}) {
    PlanConfig bad = cfg;
    bad.integrator.rtol = rtol;
    EXPECT_THROW(runPlan(model, bad), InputError) << rtol;
  }
  PlanConfig bad = cfg;
  bad.integrator.max_steps = 0;
  EXPECT_THROW(runPlan(model, bad), InputError);
}

}  // namespace
}  // namespace rnsim

namespace rnsim {
namespace {

// planar arms (all axes parallel): the angular coupling of each arm has rank 1 at every pose. The
// singularity watch compares the generic_rank-th singular value, so such an arm is not taken for
// singular at its start (it was: the plan stopped at t = 0 with 0 segments), and a pose where the
// rank drops below the generic rank still reads as ratio 0
TEST(PlanEvents, AStructurallyRankDeficientArmIsNotSingular) {
  const Model model = test::loadModel(test::sourcePath("tests/models/planar_arms.urdf"));
  RnsWorkspace rws(model, RnsOptions{});
  ASSERT_EQ(rws.blocks.size(), 2u);
  for (const auto& b : rws.blocks) EXPECT_EQ(b.generic_rank, 1);
  PlanConfig cfg;
  cfg.q0 = {0.1, 0.2, 0.3, 0.1, 0.2, 0.3};
  cfg.qf = {0.5, 0.1, 0.2, 0.3, 0.1, 0.0};
  cfg.tf = 3.0;
  const PlanResult r = runPlan(model, cfg);
  EXPECT_NE(r.stop_reason, StopReason::Singular);
  EXPECT_GE(r.segments.size(), 1u);
  EXPECT_GT(r.min_sigma_ratio, 1e-3);
  EXPECT_LT(r.max_angular_momentum, 1e-12);
  // the independent check of the ratio: a block of generic rank 1 compares |A| (an SVD of its
  // coupling columns) with its generic size sigma_scale
  Workspace ws(model);
  forwardKinematics(model, ws, BasePose{}, Eigen::Map<const VecX>(cfg.q0.data(), 6));
  computeCoupling(model, ws);
  double expected = 1.0;
  for (const auto& b : rws.blocks) {
    ASSERT_GT(b.sigma_scale, 0.0);
    const Eigen::MatrixXd A = ws.Ht_bm.middleCols(b.first, b.size);
    expected = std::min(expected, Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues()[0] / b.sigma_scale);
  }
  EXPECT_NEAR(couplingSigmaRatio(model, ws, rws), expected, 1e-9);
  EXPECT_NEAR(factorCoupling(model, ws, rws), expected, 1e-12);
}

// A block of generic rank 1 has one singularity, A -> 0 (the projector I - a a^T / |a|^2 turns
// ever faster there), which sigma_min / sigma_max (always 1) could never flag: the watch compares
// |A| with its generic size instead. With singular_stop between the ratio at the start and its
// smallest along the plan, the plan stops as singular where an independent SVD of the coupling
// puts the ratio at singular_stop.
TEST(PlanEvents, AGenericRankOneBlockStopsAsSingularWhereItsCouplingShrinks) {
  const Model model = test::loadModel(test::sourcePath("tests/models/planar_arms.urdf"));
  const RnsWorkspace rws(model, RnsOptions{});
  auto ratioAt = [&](const VecX& q) {
    Workspace ws(model);
    forwardKinematics(model, ws, BasePose{}, q);
    computeCoupling(model, ws);
    double r = std::numeric_limits<double>::infinity();
    for (const auto& b : rws.blocks) {
      const Eigen::MatrixXd A = ws.Ht_bm.middleCols(b.first, b.size);
      r = std::min(r, Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues()[0] / b.sigma_scale);
    }
    return r;
  };
  PlanConfig cfg;
  cfg.q0 = {0.1, 0.2, 0.3, 0.1, 0.2, 0.3};
  cfg.qf = {2.0, 2.2, 2.4, -1.5, -2.0, -2.4};
  cfg.tf = 3.0;
  cfg.max_segments = 1;
  cfg.singular_stop = 0.0;  // off: the ratio along the whole segment
  const PlanResult free = runPlan(model, cfg);
  ASSERT_FALSE(free.state.empty());
  const VecX q0 = Eigen::Map<const VecX>(cfg.q0.data(), 6);
  double lowest = ratioAt(q0);
  for (const VecX& y : free.state) lowest = std::min(lowest, ratioAt(y.tail(6)));
  const double start = ratioAt(q0);
  // (the ratio of a generic-rank-1 block may exceed 1; singular_stop is below 1)
  const double top = std::min(start, 0.999);
  ASSERT_LT(lowest, 0.9 * top) << "this path does not shrink the coupling: choose another goal";
  cfg.singular_stop = 0.5 * (lowest + top);
  const PlanResult r = runPlan(model, cfg);
  EXPECT_EQ(r.stop_reason, StopReason::Singular);
  ASSERT_FALSE(r.state.empty());
  EXPECT_NEAR(ratioAt(r.state.back().tail(6)), cfg.singular_stop, 1e-6);
}

// The same planar arms seen in other base axes: their structurally empty coupling directions
// are rounding, not exact zeros, there. The event's ratio (couplingSigmaRatio, from the Gram
// matrix's eigenvalues) must still see blocks of generic rank 1 of 3 (per arm, angular) and 3 of
// 6 (combined, full) and agree with an independent SVD of the coupling at every pose (it took
// them for frozen at one pose in eleven, where it read 1).
TEST(PlanEvents, TheRatioOfAPlanarArmOffTheBaseAxesMatchesAnSvdAtEveryPose) {
  const Model model = test::loadModel(test::sourcePath("tests/models/planar_arms_tilted.urdf"));
  struct Variant {
    RnsMode mode;
    CouplingKind coupling;
    int generic_rank;
  };
  for (const Variant v : {Variant{RnsMode::PerArm, CouplingKind::Angular, 1}, Variant{RnsMode::Combined, CouplingKind::Full, 3}}) {
    RnsOptions o;
    o.mode = v.mode;
    o.coupling = v.coupling;
    RnsWorkspace rws(model, o);
    for (const auto& b : rws.blocks) ASSERT_EQ(b.generic_rank, v.generic_rank);
    Workspace ws(model);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-2.5, 2.5);
    for (int pose = 0; pose < 300; ++pose) {
      VecX q(model.njoints);
      for (int j = 0; j < model.njoints; ++j) q[j] = u(rng);
      forwardKinematics(model, ws, BasePose{}, q);
      computeCoupling(model, ws);
      const Eigen::MatrixXd& all = v.coupling == CouplingKind::Angular ? Eigen::MatrixXd(ws.Ht_bm) : Eigen::MatrixXd(ws.Hbm);
      double expected = 1.0;
      for (const auto& b : rws.blocks) {
        const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(all.middleCols(b.first, b.size)).singularValues();
        expected = std::min(expected, v.generic_rank == 1 ? sv[0] / b.sigma_scale : sv[v.generic_rank - 1] / sv[0]);
      }
      EXPECT_NEAR(couplingSigmaRatio(model, ws, rws), expected, 1e-6 * expected) << "pose " << pose;
      EXPECT_NEAR(factorCoupling(model, ws, rws), expected, 1e-9 * expected) << "pose " << pose;
    }
  }
}

}  // namespace
}  // namespace rnsim

namespace rnsim {
namespace {

// a grid time a rounding error before a segment's end (tf 0.9, sample_dt 0.3: 3 x 0.3 is
// 0.8999999999999999) is that end, one sample: 7 samples for two segments, none closer than
// 1e-9 s, both ends segment_end events; with every integrator (rk4 steps too)
TEST(PlanEvents, AGridTimeAtRoundingBeforeASegmentEndIsThatEnd) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  for (const Method method : {Method::Adams, Method::RK4}) {
    PlanConfig cfg;
    cfg.q0 = {0, 0.3, 0.5, 0.2, -0.3, 0.4, 0, 0.3, 0.5, 0.2, -0.3, 0.4};
    cfg.qf = {0, 0.3, 0.5, 0.3, -0.2, 0.5, 0, 0.3, 0.5, 0.3, -0.2, 0.5};
    cfg.tf = 0.9;
    cfg.sample_dt = 0.3;
    cfg.max_segments = 2;
    cfg.integrator.method = method;
    cfg.integrator.dt = 0.01;
    const PlanResult r = runPlan(model, cfg);
    ASSERT_EQ(r.segments.size(), 2u) << toString(r.stop_reason);
    ASSERT_EQ(r.time.size(), 7u) << toString(method);
    for (std::size_t i = 1; i < r.time.size(); ++i) EXPECT_GT(r.time[i] - r.time[i - 1], 1e-9) << i;
    EXPECT_EQ(r.sample_event[3], 1 + ReactionlessOde::SegmentEnd);
    EXPECT_EQ(r.sample_event[6], 1 + ReactionlessOde::SegmentEnd);
    EXPECT_NEAR(r.time[3], 0.9, 1e-12);
  }
}

}  // namespace
}  // namespace rnsim
