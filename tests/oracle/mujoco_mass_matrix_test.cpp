// The mass matrix of every shipped model against MuJoCo's, an independent code: the same
// URDF file read by MuJoCo 2.2's own importer and compiler, MuJoCo's composite-rigid-body
// algorithm (mj_crb through mj_fwdPosition) in its own coordinates (free-joint angular velocity
// in the body frame, joints in its order), mapped to rnsim's nu = [v0; w0; qd] by
// H = T^T M T (tests/support/mujoco_oracle.hpp). Nothing of the rnsim loader or engine is used on
// the MuJoCo side except the joint names, to match columns.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstdio>

#include "engine/crba.hpp"
#include "engine/kinematics.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/mujoco_oracle.hpp"

namespace rnsim {
namespace {

using test::isClose;
using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

constexpr int kStates = 20;
constexpr double kTol = 1e-10;  // relative to |H|: both are CRBA to round-off

class EveryModel : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    model = test::loadModel(GetParam());
    oracle = std::make_unique<test::MujocoOracle>(test::sourcePath("models/" + GetParam()), model);
  }
  Model model;
  std::unique_ptr<test::MujocoOracle> oracle;
  std::mt19937 rng{20240611};
};

// the traps of MuJoCo's URDF import are avoided: the base is a free body, nothing is fused, no
// armature, the same mass, the joints found by name
TEST_P(EveryModel, MujocoSeesTheSameSystem) {
  const mjModel* m = oracle->mujocoModel();
  EXPECT_EQ(oracle->nq(), 7 + model.njoints);
  EXPECT_EQ(oracle->nv(), model.nv());
  EXPECT_EQ(m->jnt_qposadr[oracle->freeJoint()], 0);
  EXPECT_EQ(m->jnt_dofadr[oracle->freeJoint()], 0);
  EXPECT_STREQ(mj_id2name(m, mjOBJ_BODY, oracle->baseBody()), model.body_names[0].c_str());
  // every URDF link is a MuJoCo body (fusestatic="false"), plus the world
  EXPECT_EQ(m->nbody, 1 + static_cast<int>(model.frames.size()));
  for (const Frame& f : model.frames) EXPECT_GE(oracle->bodyId(f.name), 0) << f.name;
  for (int k = 0; k < m->nv; ++k) EXPECT_EQ(m->dof_armature[k], 0.0) << "dof " << k;
  EXPECT_NEAR(oracle->totalMass(), model.total_mass, 1e-12 * model.total_mass);
  EXPECT_TRUE(oracle->warnings().empty()) << oracle->warnings();
}

// MuJoCo's body poses and velocities from the mapped state agree with rnsim's: checks the state
// mapping (quaternion order, body-frame angular velocity, joint matching) on its own
TEST_P(EveryModel, StateMappingMatchesMujocoKinematics) {
  Workspace ws(model);
  const mjModel* m = oracle->mujocoModel();
  mjData* d = oracle->mujocoData();
  for (int trial = 0; trial < 5; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    forwardKinematics(model, ws, s.base, s.q);
    computeBodyVelocities(model, ws, s.twist, s.qd);
    oracle->setPosition(s.base, s.q);
    oracle->setVelocity(s.twist, s.qd);
    mj_fwdPosition(m, d);
    mj_fwdVelocity(m, d);
    // round trip of the state
    EXPECT_TRUE(isClose(oracle->baseTwist(), s.twist, 1e-14, 1e-14));
    EXPECT_TRUE(oracle->jointRates() == s.qd);
    EXPECT_TRUE(oracle->jointPositions() == s.q);
    for (int i = 0; i < model.nb; ++i) {
      const int b = oracle->bodyId(model.body_names[i]);
      ASSERT_GE(b, 0) << model.body_names[i];
      const Mat3 R = Eigen::Map<const RowMat3>(d->xmat + 9 * b);
      const Vec3 x = Eigen::Map<const Vec3>(d->xpos + 3 * b);
      EXPECT_TRUE(isClose(R, ws.R[i], 1e-12, 0.0)) << model.body_names[i];
      EXPECT_TRUE(isClose(x, ws.r0 + ws.p[i], 1e-12, 0.0)) << model.body_names[i];
      // [w; v] of the body-frame origin, world axes
      double vel[6];
      mj_objectVelocity(m, d, mjOBJ_XBODY, b, vel, 0);
      const Vec3 w = Eigen::Map<const Vec3>(vel), v = Eigen::Map<const Vec3>(vel + 3);
      const Vec3 v_origin = ws.vc[i] - ws.w[i].cross(ws.c[i] - ws.p[i]);
      EXPECT_TRUE(isClose(w, ws.w[i], 1e-12, 1e-12)) << model.body_names[i];
      EXPECT_TRUE(isClose(v, v_origin, 1e-12, 1e-12)) << model.body_names[i];
    }
  }
}

TEST_P(EveryModel, MassMatrixMatchesMujoco) {
  Workspace ws(model);
  double worst = 0.0;
  for (int trial = 0; trial < kStates; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    forwardKinematics(model, ws, s.base, s.q);
    computeMassMatrix(model, ws);
    oracle->setPosition(s.base, s.q);
    const MatX H_mj = oracle->massMatrix();
    const double scale = ws.H.norm();
    ASSERT_GT(scale, 0.0);
    EXPECT_TRUE(isClose(ws.H, H_mj, kTol * scale, kTol)) << "state " << trial;
    worst = std::max(worst, (ws.H - H_mj).cwiseAbs().maxCoeff() / scale);
  }
  // the margin, for the record
  std::printf("[ worst    ] %s: max |H_rnsim - H_mujoco| / |H| = %.3g over %d states\n",
              GetParam().c_str(), worst, kStates);
  RecordProperty("worst_relative_difference", std::to_string(worst));
}

INSTANTIATE_TEST_SUITE_P(ShippedModels, EveryModel, ::testing::ValuesIn(test::shippedModels()),
                         test::modelParamName);

}  // namespace
}  // namespace rnsim
