// Cross-checks of the composite-rigid-body quantities against sums over bodies:
// kinetic energy, momentum, zero-momentum base twist, the Schur-complement coupling matrices and
// the generalized Jacobian, on every shipped model at random states.
#include <gtest/gtest.h>

#include "engine/crba.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"
#include "engine/urdf.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/problems.hpp"

namespace rnsim {
namespace {

using test::isClose;

class EveryModel : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { model = test::loadModel(GetParam()); }
  Model model;
  std::mt19937 rng{20261213};
};

TEST_P(EveryModel, KineticEnergyMatchesSumOverBodies) {
  Workspace ws(model);
  for (int trial = 0; trial < 50; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    forwardKinematics(model, ws, s.base, s.q);
    computeMassMatrix(model, ws);
    computeBodyVelocities(model, ws, s.twist, s.qd);
    const double T = kineticEnergy(model, ws, s.twist, s.qd);
    const double Tsum = test::kineticEnergyBySum(model, ws);
    ASSERT_GT(Tsum, 1e-3);  // non-trivial motion
    EXPECT_NEAR(T, Tsum, 1e-12 * Tsum * test::tolScale()) << "trial " << trial;
  }
}

TEST_P(EveryModel, MassMatrixSymmetricPositiveDefinite) {
  Workspace ws(model);
  for (int trial = 0; trial < 20; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    forwardKinematics(model, ws, s.base, s.q);
    computeMassMatrix(model, ws);
    EXPECT_TRUE(isClose(ws.H, ws.H.transpose(), 1e-13 * ws.H.norm(), 0.0));
    Eigen::SelfAdjointEigenSolver<MatX> es(ws.H);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << "trial " << trial;
  }
}

TEST_P(EveryModel, MomentumMatchesSumOverBodies) {
  Workspace ws(model);
  for (int trial = 0; trial < 50; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    forwardKinematics(model, ws, s.base, s.q);
    computeCoupling(model, ws);
    computeBodyVelocities(model, ws, s.twist, s.qd);
    const Momentum h = computeMomentum(model, ws, s.twist, s.qd);
    Vec3 P, Lb, Lc;
    test::momentumBySum(model, ws, ws.r0, P, Lb);
    test::momentumBySum(model, ws, ws.r0 + ws.g, P, Lc);
    const double scale = P.norm() + Lb.norm();
    ASSERT_GT(scale, 1e-3);
    EXPECT_TRUE(isClose(h.P, P, 1e-12 * scale, 1e-12));
    EXPECT_TRUE(isClose(h.L_base, Lb, 1e-12 * scale, 1e-12));
    EXPECT_TRUE(isClose(h.L_com, Lc, 1e-12 * scale, 1e-12));
  }
}

TEST_P(EveryModel, ZeroMomentumBaseTwistGivesZeroMomentumAndFixedCentreOfMass) {
  Workspace ws(model);
  for (int trial = 0; trial < 30; ++trial) {
    test::RandomState s = test::randomState(model, rng);
    forwardKinematics(model, ws, s.base, s.q);
    computeCoupling(model, ws);
    const Vec6 twist = zeroMomentumBaseTwist(model, ws, s.qd);
    computeBodyVelocities(model, ws, twist, s.qd);
    Vec3 P, L;
    test::momentumBySum(model, ws, ws.r0 + ws.g, P, L);
    // scale: the momentum the joints alone would carry with the base held
    computeBodyVelocities(model, ws, Vec6::Zero(), s.qd);
    Vec3 P0, L0;
    test::momentumBySum(model, ws, ws.r0 + ws.g, P0, L0);
    const double scale = P0.norm() + L0.norm();
    ASSERT_GT(scale, 1e-2);
    EXPECT_LT(P.norm(), 1e-12 * scale) << "trial " << trial;
    EXPECT_LT(L.norm(), 1e-12 * scale) << "trial " << trial;
    // the system CoM does not move: central difference of the CoM along the motion
    const double h = 1e-5;
    auto comAt = [&](double dt) {
      Workspace w2(model);
      forwardKinematics(model, w2, test::integrateBase(s.base, twist, dt), s.q + dt * s.qd);
      return Vec3(w2.r0 + w2.g);
    };
    const Vec3 vcom = (comAt(h) - comAt(-h)) / (2 * h);
    EXPECT_LT(vcom.norm(), 1e-8) << "trial " << trial;
  }
}

TEST_P(EveryModel, SchurComplementGivesAngularMomentumAboutCentreOfMass) {
  Workspace ws(model);
  for (int trial = 0; trial < 30; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    forwardKinematics(model, ws, s.base, s.q);
    computeCoupling(model, ws);
    // choose w0 and qd freely, then v0 so that P = 0:  M v0 - h x w0 + Hbm_v qd = 0
    const Vec3 w0 = s.twist.tail<3>();
    const Vec3 v0 = (ws.hc[0].cross(w0) - ws.Hbm.topRows<3>() * s.qd) / ws.M;
    Vec6 twist;
    twist << v0, w0;
    computeBodyVelocities(model, ws, twist, s.qd);
    Vec3 P, L;
    test::momentumBySum(model, ws, ws.r0 + ws.g, P, L);
    const Vec3 Lt = ws.Ht_b * w0 + ws.Ht_bm * s.qd;
    ASSERT_GT(L.norm(), 1e-3);
    EXPECT_LT(P.norm(), 1e-12 * L.norm());
    EXPECT_TRUE(isClose(Lt, L, 1e-12 * L.norm(), 1e-12));
    // per arm: the arm's columns of Ht_bm give that arm's share
    Vec3 sum = Vec3::Zero();
    for (const Arm& a : model.arms)
      sum += ws.Ht_bm.middleCols(a.first_joint, a.num_joints) *
             s.qd.segment(a.first_joint, a.num_joints);
    EXPECT_TRUE(isClose(sum, ws.Ht_bm * s.qd, 1e-13 * sum.norm(), 0.0));
  }
}

TEST_P(EveryModel, CouplingIndependentOfBasePositionAndRotatesWithBase) {
  Workspace ws(model), ref(model);
  for (int trial = 0; trial < 20; ++trial) {
    test::RandomState s = test::randomState(model, rng);
    BasePose home;  // origin, identity attitude
    forwardKinematics(model, ref, home, s.q);
    computeCoupling(model, ref);
    // translated base: identical
    BasePose moved = home;
    moved.position = s.base.position * 100.0;
    forwardKinematics(model, ws, moved, s.q);
    computeCoupling(model, ws);
    const double n = ref.Ht_bm.norm();
    EXPECT_TRUE(isClose(ws.Ht_bm, ref.Ht_bm, 1e-13 * n, 0.0));
    EXPECT_TRUE(isClose(ws.Ht_b, ref.Ht_b, 1e-13 * ref.Ht_b.norm(), 0.0));
    // rotated base: world-axis quantities rotate, Ht_bm' = R Ht_bm, Ht_b' = R Ht_b R^T
    forwardKinematics(model, ws, s.base, s.q);
    computeCoupling(model, ws);
    const Mat3 R = ws.R0;
    EXPECT_TRUE(isClose(ws.Ht_bm, R * ref.Ht_bm, 1e-12 * n, 0.0));
    EXPECT_TRUE(isClose(ws.Ht_b, R * ref.Ht_b * R.transpose(), 1e-12 * ref.Ht_b.norm(), 0.0));
  }
}

TEST_P(EveryModel, GeneralizedJacobianGivesEndEffectorVelocityWithFreeBase) {
  Workspace ws(model);
  Mat6X J(6, model.nv()), Jstar(6, model.njoints);
  ASSERT_FALSE(model.end_effectors.empty());
  for (int trial = 0; trial < 20; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    forwardKinematics(model, ws, s.base, s.q);
    computeCoupling(model, ws);
    const Vec6 twist = zeroMomentumBaseTwist(model, ws, s.qd);
    for (int f : model.end_effectors) {
      generalizedJacobian(model, ws, f, J, Jstar);
      VecX nu(model.nv());
      nu << twist, s.qd;
      const Vec6 v_full = J * nu;
      const Vec6 v_star = Jstar * s.qd;
      EXPECT_TRUE(isClose(v_star, v_full, 1e-12 * v_full.norm(), 0.0));
      // and the free base really changes it (the base moves): not equal to J_m qd
      const Vec6 v_fixed = J.rightCols(model.njoints) * s.qd;
      EXPECT_GT((v_fixed - v_full).norm(), 1e-6);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, EveryModel, ::testing::ValuesIn(test::shippedModels()),
                         test::modelParamName);

// Fixed-joint merging: a link split in two by a fixed joint equals one link whose inertia was
// combined by hand (parallel-axis theorem written out here, not the parser's code).
TEST(FixedJointMerging, ChangesNothingPhysical) {
  const char* split = R"(<robot name="split">
    <link name="base"><inertial><mass value="50"/><inertia ixx="4" ixy="0" ixz="0" iyy="5" iyz="0" izz="6"/></inertial></link>
    <link name="a"><inertial><origin xyz="0.2 0 0" rpy="0 0 0"/><mass value="3"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.25"/></inertial></link>
    <link name="b"><inertial><origin xyz="0 0.1 0" rpy="0 0 0"/><mass value="2"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.06"/></inertial></link>
    <link name="c"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
    <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    <joint name="fix" type="fixed"><parent link="a"/><child link="b"/><origin xyz="0.4 0 0" rpy="0 0 1.5707963267948966"/></joint>
    <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0 0.3 0"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  </robot>)";
  // by hand: link b's CoM in a's frame is (0.4, 0, 0) + Rz(90) (0, 0.1, 0) = (0.3, 0, 0);
  // b's inertia rotated by Rz(90) swaps ixx and iyy. Combined CoM: (3*0.2 + 2*0.3)/5 = 0.24.
  // About the combined CoM: a at dx = -0.04, b at dx = +0.06 (offsets along x only).
  const double m = 5.0, cx = 0.24;
  const double ixx = 0.1 + 0.04, iyy = 0.2 + 3 * 0.04 * 0.04 + 0.05 + 2 * 0.06 * 0.06;
  const double izz = 0.25 + 3 * 0.04 * 0.04 + 0.06 + 2 * 0.06 * 0.06;
  // j2's frame in a's frame: Trans(0.4,0,0) Rz(90) Trans(0,0.3,0) = Trans(0.1,0,0) Rz(90)
  char merged[2048];
  std::snprintf(merged, sizeof merged, R"(<robot name="merged">
    <link name="base"><inertial><mass value="50"/><inertia ixx="4" ixy="0" ixz="0" iyy="5" iyz="0" izz="6"/></inertial></link>
    <link name="a"><inertial><origin xyz="%.17g 0 0"/><mass value="%.17g"/><inertia ixx="%.17g" ixy="0" ixz="0" iyy="%.17g" iyz="0" izz="%.17g"/></inertial></link>
    <link name="c"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
    <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    <joint name="j2" type="revolute"><parent link="a"/><child link="c"/><origin xyz="0.1 0 0" rpy="0 0 1.5707963267948966"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  </robot>)", cx, m, ixx, iyy, izz);
  const Model A = parseUrdfString(split, "split");
  const Model B = parseUrdfString(merged, "merged");
  ASSERT_EQ(A.njoints, 2);
  ASSERT_EQ(B.njoints, 2);
  EXPECT_EQ(A.frames.size(), 4u);  // the merged link b stays addressable as a frame
  EXPECT_EQ(A.frames[A.frameIndex("b")].body, 1);
  Workspace wa(A), wb(B);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 10; ++trial) {
    const test::RandomState s = test::randomState(A, rng);
    forwardKinematics(A, wa, s.base, s.q);
    forwardKinematics(B, wb, s.base, s.q);
    computeMassMatrix(A, wa);
    computeMassMatrix(B, wb);
    EXPECT_TRUE(isClose(wa.H, wb.H, 1e-12 * wb.H.norm(), 0.0)) << "trial " << trial;
  }
}

}  // namespace
}  // namespace rnsim
