// Analytic kinematics against central finite differences taken on the manifold: the
// base pose is perturbed through its exponential, joints additively; tolerance ~ h^2. Also the
// time derivative of the couplings along the joint rates.
#include <gtest/gtest.h>

#include "engine/crba.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/problems.hpp"

namespace rnsim {
namespace {

using test::isClose;

constexpr double kStep = 1e-5;

// world angular velocity from two orientations 2h apart: vee(log(R+ R-^T)) / 2h
Vec3 angularRate(const Mat3& Rp, const Mat3& Rm, double h) {
  const Eigen::AngleAxisd aa(Mat3(Rp * Rm.transpose()));
  return aa.axis() * aa.angle() / (2 * h);
}

class EveryModel : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { model = test::loadModel(GetParam()); }
  // forward kinematics after moving for time t along (twist, qd) from s
  void moveTo(Workspace& ws, const test::RandomState& s, const Vec6& twist, const VecX& qd, double t) {
    forwardKinematics(model, ws, test::integrateBase(s.base, twist, t), s.q + t * qd);
  }
  // the two neighbours of a central difference: wp at +kStep, wm at -kStep along (twist, qd)
  void moveBothWays(Workspace& wp, Workspace& wm, const test::RandomState& s, const Vec6& twist,
                    const VecX& qd) {
    moveTo(wp, s, twist, qd, kStep);
    moveTo(wm, s, twist, qd, -kStep);
  }
  Model model;
  std::mt19937 rng{42};
};

TEST_P(EveryModel, FrameJacobianMatchesFiniteDifferences) {
  Workspace ws(model), wp(model), wm(model);
  Mat6X J(6, model.nv());
  for (int trial = 0; trial < 5; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    forwardKinematics(model, ws, s.base, s.q);
    for (int f = 0; f < static_cast<int>(model.frames.size()); ++f) {
      frameJacobian(model, ws, f, J);
      Mat6X Jfd(6, model.nv());
      for (int k = 0; k < model.nv(); ++k) {
        Vec6 twist = Vec6::Zero();
        VecX qd = VecX::Zero(model.njoints);
        if (k < 6) twist[k] = 1.0; else qd[k - 6] = 1.0;
        moveBothWays(wp, wm, s, twist, qd);
        const Pose Xp = framePose(model, wp, f), Xm = framePose(model, wm, f);
        Jfd.col(k) << (Xp.p - Xm.p) / (2 * kStep), angularRate(Xp.R, Xm.R, kStep);
      }
      EXPECT_TRUE(isClose(J, Jfd, 1e-7, 1e-7)) << "frame " << model.frames[f].name;
    }
  }
}

TEST_P(EveryModel, BodyVelocitiesMatchFiniteDifferences) {
  Workspace ws(model), wp(model), wm(model);
  for (int trial = 0; trial < 10; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    forwardKinematics(model, ws, s.base, s.q);
    computeBodyVelocities(model, ws, s.twist, s.qd);
    moveBothWays(wp, wm, s, s.twist, s.qd);
    for (int i = 0; i < model.nb; ++i) {
      const Vec3 vfd = ((wp.r0 + wp.c[i]) - (wm.r0 + wm.c[i])) / (2 * kStep);
      EXPECT_TRUE(isClose(ws.vc[i], vfd, 1e-7, 1e-7)) << "body " << model.body_names[i];
      EXPECT_TRUE(isClose(ws.w[i], angularRate(wp.R[i], wm.R[i], kStep), 1e-7, 1e-7))
          << "body " << model.body_names[i];
    }
  }
}

// P = d/dt (sum m c): the linear rows of [Hb Hbm] are the derivative of the first mass moment
TEST_P(EveryModel, LinearMomentumIsDerivativeOfMassMoment) {
  Workspace ws(model), wp(model), wm(model);
  for (int trial = 0; trial < 10; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    forwardKinematics(model, ws, s.base, s.q);
    computeCoupling(model, ws);
    const Momentum h = computeMomentum(model, ws, s.twist, s.qd);
    moveBothWays(wp, wm, s, s.twist, s.qd);
    const Vec3 Pfd = wp.M * ((wp.r0 + wp.g) - (wm.r0 + wm.g)) / (2 * kStep);
    EXPECT_TRUE(isClose(h.P, Pfd, 1e-6, 1e-7));
  }
}

// d/dt Hbm and d/dt Ht_bm along qd with the base at rest: central differences of the couplings
// (the planner's joint accelerations are built on these)
TEST_P(EveryModel, CouplingRateMatchesFiniteDifferences) {
  Workspace ws(model), wp(model), wm(model);
  for (int trial = 0; trial < 10; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    // the couplings at t = 0 (with their rate) and at t = +-kStep along qd, the base at rest
    for (Workspace* w : {&ws, &wp, &wm}) {
      moveTo(*w, s, Vec6::Zero(), s.qd, w == &ws ? 0.0 : w == &wp ? kStep : -kStep);
      computeCoupling(model, *w);
    }
    computeCouplingRate(model, ws, s.qd);
    const Mat6X Hfd = (wp.Hbm - wm.Hbm) / (2 * kStep);
    const Mat3X Tfd = (wp.Ht_bm - wm.Ht_bm) / (2 * kStep);
    EXPECT_TRUE(isClose(ws.Hbm_dot, Hfd, 1e-7 * Hfd.norm(), 1e-7)) << "trial " << trial;
    EXPECT_TRUE(isClose(ws.Ht_bm_dot, Tfd, 1e-7 * Tfd.norm(), 1e-7)) << "trial " << trial;
    EXPECT_GT(Tfd.norm(), 1e-3);  // the check has something to compare
  }
}

INSTANTIATE_TEST_SUITE_P(Models, EveryModel, ::testing::ValuesIn(test::shippedModels()),
                         test::modelParamName);

}  // namespace
}  // namespace rnsim
