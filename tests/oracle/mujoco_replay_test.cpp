// MuJoCo replay of planned motions: the joint path written by the planner, replayed
// with the base twist from MuJoCo's own mass matrix (zero total momentum, M_bb nu_b = -M_bm qd),
// reproduces the planner's base trajectory: attitude fixed, translation as planned.
#include <gtest/gtest.h>

#include "engine/kinematics.hpp"
#include "planning/planner.hpp"
#include "planning/shooting.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/mujoco_oracle.hpp"
#include "tests/support/plan_replay.hpp"

namespace rnsim {
namespace {

class MujocoReplay : public ::testing::TestWithParam<std::tuple<std::string, RnsMode, CouplingKind>> {};

TEST_P(MujocoReplay, BaseMotionMatchesThePlan) {
  const auto [name, rns, coupling] = GetParam();
  const Model model = test::loadModel(name);
  test::MujocoOracle mj(test::sourcePath("models/" + name), model);
  PlanConfig cfg;
  std::mt19937 rng(31);
  cfg.q0 = test::randomJoints(model, rng);
  cfg.qf = test::randomJoints(model, rng);
  cfg.tf = 4.0;
  cfg.max_segments = 1;
  cfg.rns = rns;
  cfg.coupling = coupling;
  cfg.base.quaternion = test::randomQuaternion(rng);
  const PlanResult r = runPlan(model, cfg);
  ASSERT_GT(r.time.size(), 50u);
  const int n = model.njoints;
  auto twist = [&](const BasePose& b, const VecX& th, const VecX& thd) {
    mj.setPosition(b, th);
    const MatX H = mj.massMatrix();  // MuJoCo's M, mapped to [v0; w0; qd]
    return Vec6(H.topLeftCorner<6, 6>().ldlt().solve(-H.topRightCorner(6, n) * thd));
  };
  const test::ReplayError e = test::replayPlan(r, twist);
  EXPECT_LT(e.position, 1e-7);
  EXPECT_LT(e.attitude, 1e-9);
  // and the base really moved (angular coupling) or really did not (full)
  const double moved = (r.state.back().head<3>() - r.state.front().head<3>()).norm();
  if (coupling == CouplingKind::Angular) {
    EXPECT_GT(moved, 1e-5);
  } else {
    EXPECT_LT(moved, 1e-10);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Plans, MujocoReplay,
    ::testing::Values(std::make_tuple("paper_dual6dof.urdf", RnsMode::PerArm, CouplingKind::Angular),
                      std::make_tuple("paper_dual6dof.urdf", RnsMode::Combined, CouplingKind::Full),
                      std::make_tuple("kuka7_base.urdf", RnsMode::PerArm, CouplingKind::Angular),
                      std::make_tuple("tri_arm.urdf", RnsMode::Combined, CouplingKind::Angular)));

// shooting plans (planning/shooting.hpp) replayed the same way: a joint goal and a Cartesian goal
// (every end effector's position) that reactionless motion reaches (where a random polynomial
// drive from the start ends), solved, timed and sampled, leave the base attitude where it was
class MujocoReplayShooting : public ::testing::TestWithParam<std::tuple<std::string, bool>> {};

TEST_P(MujocoReplayShooting, TheBaseDoesNotTurn) {
  const auto [name, cartesian] = GetParam();
  const Model model = test::loadModel(name);
  test::MujocoOracle mj(test::sourcePath("models/" + name), model);
  const int n = model.njoints;
  std::mt19937 rng(41);
  PlanConfig cfg;
  cfg.q0 = test::randomJoints(model, rng, 0.3);
  cfg.qf = cfg.q0;
  cfg.method = PlanMethod::Shooting;
  cfg.tf = 4.0;
  cfg.base.quaternion = test::randomQuaternion(rng);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatX c(n, 3);  // a drive of three Legendre terms, the constant one within 0.6 rad, the others half
  for (Eigen::Index i = 0; i < c.size(); ++i) c.data()[i] = (i < n ? 0.6 : 0.3) * u(rng);
  const VecX target = shootingEndPoint(model, cfg, c);
  if (cartesian) {  // every end effector's base-frame position at the end of that drive
    Workspace ws(model);
    forwardKinematics(model, ws, BasePose{}, target);
    for (const int f : model.end_effectors) {
      EndEffectorGoal g;
      g.name = model.frames[static_cast<std::size_t>(f)].name;
      g.position = framePose(model, ws, f).p;
      cfg.ee_goals.push_back(g);
    }
    cfg.qf.clear();
  } else {
    cfg.qf.assign(target.data(), target.data() + n);
  }
  const PlanResult r = runPlan(model, cfg);
  ASSERT_TRUE(r.goal_reached) << toString(r.stop_reason);
  ASSERT_GT(r.time.size(), 50u);
  auto twist = [&](const BasePose& b, const VecX& th, const VecX& thd) {
    mj.setPosition(b, th);
    const MatX H = mj.massMatrix();
    return Vec6(H.topLeftCorner<6, 6>().ldlt().solve(-H.topRightCorner(6, n) * thd));
  };
  const test::ReplayError e = test::replayPlan(r, twist);
  // the replayed attitude is within e.attitude of the planned one, itself at rounding level: the
  // issue's 1e-11 rad (measured 2.4e-13 to 6.0e-13 rad; the RNS cases above assert 1e-9)
  EXPECT_LT(r.max_attitude_deviation, 1e-11);
  EXPECT_LT(e.position, 1e-7);
  EXPECT_LT(e.attitude, 1e-11);
  EXPECT_GT((r.state.back().tail(n) - r.state.front().tail(n)).cwiseAbs().maxCoeff(), 0.05);  // the joints moved
}

INSTANTIATE_TEST_SUITE_P(Plans, MujocoReplayShooting,
                         ::testing::Values(std::make_tuple("paper_dual6dof.urdf", false),
                                           std::make_tuple("paper_dual6dof.urdf", true),
                                           std::make_tuple("kuka7_base.urdf", false)));

// a plan finished with reaction (PlanConfig::allow_reaction): Extended RNS stalls on an
// arbitrary goal and the unprojected finish turns the base. MuJoCo's mass matrix gives the same
// rotation along the sampled joint path, so the reaction_rotation the plan reports is the
// physical one, from a random initial attitude
TEST(MujocoReplayAllowReaction, TheFinishTurnsTheBaseByTheReportedRotation) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  test::MujocoOracle mj(test::sourcePath("models/paper_dual6dof.urdf"), model);
  const int n = model.njoints;
  std::mt19937 rng(43);
  PlanConfig cfg;
  cfg.q0 = test::randomJoints(model, rng, 0.3);
  cfg.qf = test::randomJoints(model, rng, 0.3);
  cfg.tf = 4.0;
  cfg.base.quaternion = test::randomQuaternion(rng);
  cfg.allow_reaction = true;
  const PlanResult r = runPlan(model, cfg);
  ASSERT_EQ(r.stop_reason, StopReason::ReachedWithReaction) << toString(r.stop_reason);
  auto twist = [&](const BasePose& b, const VecX& th, const VecX& thd) {
    mj.setPosition(b, th);
    const MatX H = mj.massMatrix();
    return Vec6(H.topLeftCorner<6, 6>().ldlt().solve(-H.topRightCorner(6, n) * thd));
  };
  const test::ReplayError e = test::replayPlan(r, twist, 8);
  std::printf("[ measured ] MuJoCo replay: attitude %.3g rad off the plan's (which turns %.4g rad), position %.3g m\n",
              e.attitude, r.reaction.reaction_rotation, e.position);
  EXPECT_GT(r.reaction.reaction_rotation, 1e-3);
  EXPECT_LT(e.attitude, 1e-6 * r.reaction.reaction_rotation);
  EXPECT_LT(e.position, 1e-6);
}

}  // namespace
}  // namespace rnsim
