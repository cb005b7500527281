// MuJoCo replay of planned motions: the joint path written by the planner, replayed
// with the base twist from MuJoCo's own mass matrix (zero total momentum, M_bb nu_b = -M_bm qd),
// reproduces the planner's base trajectory: attitude fixed, translation as planned.
#include <gtest/gtest.h>

#include "planning/planner.hpp"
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

}  // namespace
}  // namespace rnsim
