// Forward dynamics of every shipped model against MuJoCo's, an independent code: the same
// URDF read by MuJoCo 2.2's own importer (tests/support/mujoco_oracle.hpp), MuJoCo's recursive
// Newton-Euler bias (mj_rne), composite-rigid-body mass matrix and sparse LDL^T solve through
// mj_forward, with gravity, constraints and passive forces switched off so that MuJoCo integrates
// rnsim's equations H nu' + c = [w_ext; tau]. The state and forces are mapped to MuJoCo's
// coordinates (qvel = T nu, qfrc = T^{-T} [w_ext; tau]) and rnsim's nu' is compared with qacc
// through qacc = T nu' (d/dt (R0^T w0) = R0^T w0': T's rate term vanishes).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include "engine/dynamics.hpp"
#include "engine/kinematics.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/mujoco_oracle.hpp"

namespace rnsim {
namespace {

constexpr int kStates = 20;
// relative to |qacc|: both are exact recursive algorithms, round-off only
constexpr double kTol = 1e-9;

VecX randomVector(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VecX x(n);
  for (int k = 0; k < n; ++k) x[k] = u(rng);
  return x;
}

class EveryModel : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    model = test::loadModel(GetParam());
    oracle = std::make_unique<test::MujocoOracle>(test::sourcePath("models/" + GetParam()), model);
    oracle->useRigidBodyDynamics();
  }
  // max |a - b| / |b|
  static double relativeDifference(const VecX& a, const VecX& b) {
    return (a - b).cwiseAbs().maxCoeff() / b.norm();
  }
  Model model;
  std::unique_ptr<test::MujocoOracle> oracle;
  std::mt19937 rng{20250302};
};

// nothing in MuJoCo's model adds forces or inertia that rnsim does not have
TEST_P(EveryModel, MujocoHasOnlyRigidBodyDynamics) {
  const mjModel* m = oracle->mujocoModel();
  EXPECT_EQ(m->opt.gravity[0], 0.0);
  EXPECT_EQ(m->opt.gravity[1], 0.0);
  EXPECT_EQ(m->opt.gravity[2], 0.0);
  EXPECT_TRUE(m->opt.disableflags & mjDSBL_CONSTRAINT);
  EXPECT_TRUE(m->opt.disableflags & mjDSBL_PASSIVE);
  for (int k = 0; k < m->nv; ++k) {
    EXPECT_EQ(m->dof_damping[k], 0.0) << "dof " << k;
    EXPECT_EQ(m->dof_armature[k], 0.0) << "dof " << k;
    EXPECT_EQ(m->dof_frictionloss[k], 0.0) << "dof " << k;
  }
  for (int k = 0; k < m->njnt; ++k) EXPECT_EQ(m->jnt_stiffness[k], 0.0) << "joint " << k;
  EXPECT_EQ(m->nu, 0);  // no actuators
  EXPECT_EQ(m->neq, 0);
  // the free joint sits at the base-frame origin (its qvel is the velocity of that point)
  const int jf = oracle->freeJoint();
  for (int k = 0; k < 3; ++k) EXPECT_EQ(m->jnt_pos[3 * jf + k], 0.0);
}

// four cases per state, each compared relative to its own |qacc|: (a) the state's velocity and
// joint torques, (b) the same with a base wrench, (c) the velocity alone (the bias c against
// qfrc_bias), (d) at rest with the base wrench alone (the wrench mapping: in (b) the light links'
// accelerations, up to ~1e4 for tri_arm's fingers, would hide an error in the base rows)
TEST_P(EveryModel, ForwardDynamicsMatchesMujoco) {
  Workspace ws(model);
  DynamicsWorkspace dws(model);
  const char* names[4] = {"torques", "torques and wrench", "velocity only", "wrench only"};
  double worst[4] = {0.0, 0.0, 0.0, 0.0};
  for (int trial = 0; trial < kStates; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    const VecX tau = randomVector(model.njoints, rng);
    const Vec6 wrench = randomVector(6, rng);
    const VecX zero_q = VecX::Zero(model.njoints);
    const Vec6 zero6 = Vec6::Zero();
    forwardKinematics(model, ws, s.base, s.q);
    oracle->setPosition(s.base, s.q);
    const MatX T = oracle->velocityMap();
    const struct {
      const Vec6& twist;
      const VecX& qd;
      const VecX& tau;
      const Vec6& wrench;
    } cases[4] = {{s.twist, s.qd, tau, zero6},
                  {s.twist, s.qd, tau, wrench},
                  {s.twist, s.qd, zero_q, zero6},
                  {zero6, zero_q, zero_q, wrench}};
    for (int k = 0; k < 4; ++k) {
      const auto& c = cases[k];
      forwardDynamics(model, ws, dws, c.twist, c.qd, c.tau, c.wrench);
      oracle->setVelocity(c.twist, c.qd);
      oracle->setAppliedForces(c.wrench, c.tau);
      const VecX qacc = oracle->forwardAcceleration();
      const VecX mapped = T * dws.nu_dot;
      ASSERT_GT(qacc.norm(), 0.0) << names[k];
      EXPECT_TRUE(test::isClose(mapped, qacc, kTol * qacc.norm(), 0.0))
          << "state " << trial << ", " << names[k];
      EXPECT_TRUE(test::isClose(oracle->accelerationRnsim(), dws.nu_dot,
                                kTol * dws.nu_dot.norm(), 0.0))
          << "state " << trial << ", " << names[k];
      worst[k] = std::max(worst[k], relativeDifference(mapped, qacc));
    }
  }
  for (int k = 0; k < 4; ++k) {
    std::printf("[ worst    ] %s: max |T nu' - qacc| / |qacc| = %.3g (%s) over %d states\n",
                GetParam().c_str(), worst[k], names[k], kStates);
  }
  RecordProperty("worst_relative_difference",
                 std::to_string(*std::max_element(worst, worst + 4)));
}

// the free joint's generalized force, [world force; body-frame torque about the body origin],
// checked against MuJoCo's own Cartesian route (xfrc_applied at the base CoM, mapped by MuJoCo's
// Jacobian): both give the same qacc. At rest and without joint torques, so that qacc is the
// wrench's response alone.
TEST_P(EveryModel, BaseWrenchMappingMatchesCartesianRoute) {
  double worst = 0.0;
  const VecX tau = VecX::Zero(model.njoints);
  for (int trial = 0; trial < kStates; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    const Vec6 wrench = randomVector(6, rng);
    oracle->setPosition(s.base, s.q);
    oracle->setVelocity(Vec6::Zero(), tau);
    oracle->setAppliedForces(wrench, tau);
    const VecX qacc = oracle->forwardAcceleration();
    oracle->setCartesianBaseWrench(wrench, tau);
    const VecX qacc_x = oracle->forwardAcceleration();
    EXPECT_TRUE(test::isClose(qacc, qacc_x, kTol * qacc_x.norm(), 0.0)) << "state " << trial;
    worst = std::max(worst, relativeDifference(qacc, qacc_x));
  }
  std::printf("[ worst    ] %s: qfrc vs xfrc base wrench, max relative difference %.3g\n",
              GetParam().c_str(), worst);
}

INSTANTIATE_TEST_SUITE_P(ShippedModels, EveryModel, ::testing::ValuesIn(test::shippedModels()),
                         test::modelParamName);

}  // namespace
}  // namespace rnsim
