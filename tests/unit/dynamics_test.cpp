// Unit tests of engine/dynamics.cpp on every shipped model, each a separate piece of evidence:
//  - forward and inverse dynamics invert each other (with and without a base wrench);
//  - the bias c and the whole equation of motion against routes that use only H (crba, verified
//    against MuJoCo) and finite differences: the power identity nu^T c = 1/2 nu^T Hdot nu, the
//    momentum balance d/dt [P; L_O] = [f; n_O] for the base rows and Lagrange's equation
//    d/dt (H nu)_j - 1/2 nu^T (dH/dq_j) nu = tau_j for the joint rows;
//  - invariance under a translation of the whole system;
//  - a 100 s free motion integrated by CVODE conserves momentum and kinetic energy;
//  - no heap allocation (this binary counts operator new and malloc, tests/support/alloc_counter.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "tests/support/alloc_counter.hpp"
#include "engine/crba.hpp"
#include "engine/dynamics.hpp"
#include "engine/error.hpp"
#include "engine/free_floating_ode.hpp"
#include "engine/reactionless_ode.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"
#include "engine/urdf.hpp"
#include "integrators/integrator.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/problems.hpp"

namespace rnsim {
namespace {

using test::isClose;

constexpr int kStates = 20;
// forward(inverse(x)) = x: both are exact algorithms, round-off only
constexpr double kInverseTol = 1e-10;
// finite differences of H, central, step kFdStep: truncation ~ h^2, round-off ~ eps / h
constexpr double kFdStep = 1e-5;
constexpr double kFdTol = 1e-7;

VecX randomVector(int n, std::mt19937& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VecX x(n);
  for (int k = 0; k < n; ++k) x[k] = scale * u(rng);
  return x;
}

Vec6 randomWrench(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vec6 w;
  for (int k = 0; k < 6; ++k) w[k] = u(rng);
  return w;
}

class EveryModel : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { model = test::loadModel(GetParam()); }
  Model model;
  std::mt19937 rng{20250301};
};

// ---- forward and inverse dynamics invert each other ----

TEST_P(EveryModel, ForwardDynamicsInvertsInverseDynamics) {
  Workspace ws(model);
  DynamicsWorkspace dws(model);
  for (int trial = 0; trial < kStates; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    const VecX qdd = randomVector(model.njoints, rng);
    // free floating, then with a base wrench
    for (const Vec6& wrench : {Vec6::Zero().eval(), randomWrench(rng)}) {
      forwardKinematics(model, ws, s.base, s.q);
      inverseDynamics(model, ws, dws, s.twist, s.qd, qdd, wrench);
      VecX expected(model.nv());
      expected << dws.base_acceleration, qdd;
      const VecX tau = dws.tau;
      ASSERT_GT(tau.norm(), 0.0);
      forwardDynamics(model, ws, dws, s.twist, s.qd, tau, wrench);
      EXPECT_TRUE(isClose(dws.nu_dot, expected, kInverseTol * expected.norm(), kInverseTol))
          << "trial " << trial << ", wrench " << wrench.transpose();
    }
  }
}

// the articulated-body algorithm against the composite-rigid-body route (H from crba, verified
// against MuJoCo, and a Cholesky solve): the same nu' to round-off, and M^-1 by its factors
void expectAbaMatchesCrba(const Model& model, std::mt19937& rng, int states) {
  Workspace ws(model);
  DynamicsWorkspace dws(model);
  double worst = 0.0, worst_solve = 0.0;
  for (int trial = 0; trial < states; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    const VecX tau = randomVector(model.njoints, rng, 10.0);
    for (const Vec6& wrench : {Vec6::Zero().eval(), randomWrench(rng)}) {
      forwardKinematics(model, ws, s.base, s.q);
      forwardDynamics(model, ws, dws, s.twist, s.qd, tau, wrench);
      const VecX crba = dws.nu_dot;
      dws.nu_dot.setConstant(std::nan(""));
      forwardDynamicsAba(model, ws, dws, s.twist, s.qd, tau, wrench);
      ASSERT_TRUE(dws.nu_dot.allFinite());
      worst = std::max(worst, (dws.nu_dot - crba).norm() / crba.norm());
      // M^-1 [w; tau] on the ABA's factors (solveAbaInertia) against the Cholesky factor of H
      const VecX nu_dot = dws.nu_dot, tau2 = randomVector(model.njoints, rng, 10.0);
      const Vec6 wrench2 = randomWrench(rng);
      VecX rhs(model.nv()), out = VecX::Constant(model.nv(), std::nan(""));
      rhs << wrench2, tau2;
      const VecX expected = dws.H_llt.solve(rhs);
      solveAbaInertia(model, dws, tau2, wrench2, out);
      ASSERT_TRUE(out.allFinite());
      worst_solve = std::max(worst_solve, (out - expected).norm() / expected.norm());
      EXPECT_EQ(dws.nu_dot, nu_dot);  // kept
    }
  }
  EXPECT_LT(worst, 1e-12) << model.name;
  // two factorisations of H (the shipped models' random poses measured up to 1.5e-12)
  EXPECT_LT(worst_solve, 1e-11) << model.name;
}

TEST_P(EveryModel, ArticulatedBodyMatchesCompositeRigidBody) { expectAbaMatchesCrba(model, rng, kStates); }

TEST(ManyArms, ArticulatedBodyMatchesCompositeRigidBody) {
  std::mt19937 rng(3);
  for (const int arms : {1, 4, 16}) {
    const Model model = parseUrdfString(test::manyArmUrdf(arms), "many arms");
    ASSERT_EQ(model.njoints, 7 * arms);
    expectAbaMatchesCrba(model, rng, 5);
  }
}

// A URDF of revolute joints where link k + 1 hangs from link parent[k] (0: the base)
std::string treeUrdf(const std::vector<int>& parent) {
  std::string u = "<robot name=\"tree\"><link name=\"l0\"><inertial><mass value=\"50\"/>"
                  "<inertia ixx=\"5\" ixy=\"0\" ixz=\"0\" iyy=\"6\" iyz=\"0\" izz=\"7\"/></inertial></link>";
  for (size_t k = 0; k < parent.size(); ++k) {
    const std::string c = std::to_string(k + 1);
    u += "<joint name=\"j" + c + "\" type=\"revolute\"><parent link=\"l" + std::to_string(parent[k]) +
         "\"/><child link=\"l" + c + "\"/><origin xyz=\"0.3 0.1 0.2\" rpy=\"0.2 0 0.4\"/><axis xyz=\"0 " +
         (k % 2 ? "1 0" : "0 1") + "\"/><limit lower=\"-3\" upper=\"3\" effort=\"10\" velocity=\"1\"/></joint>"
         "<link name=\"l" + c + "\"><inertial><origin xyz=\"0.1 0 0.05\"/><mass value=\"2\"/><inertia ixx=\"0.1\" "
         "ixy=\"0.01\" ixz=\"0\" iyy=\"0.2\" iyz=\"0\" izz=\"0.15\"/></inertial></link>";
  }
  return u + "</robot>";
}

// computeMassMatrix writes only the entries of joints on one branch; a workspace used first for
// a chain, then for a tree with the same numbers of bodies and joints (branches where the chain
// had coupling), must give the tree's H, whose cross-branch entries are zero, not the chain's
TEST(MassMatrix, AWorkspaceReusedForAnotherTreeHoldsNoStaleEntries) {
  const Model chain = parseUrdfString(treeUrdf({0, 1, 2, 3}), "chain");
  const Model tree = parseUrdfString(treeUrdf({0, 0, 2, 0}), "tree");
  ASSERT_EQ(chain.nb, tree.nb);
  ASSERT_EQ(chain.njoints, tree.njoints);
  VecX q(4);
  q << 0.3, -0.7, 1.1, 0.4;
  Workspace reused(chain), fresh(tree);
  forwardKinematics(chain, reused, BasePose(), q);
  computeMassMatrix(chain, reused);
  ASSERT_GT(std::abs(reused.H(6 + 0, 6 + 1)), 1e-3);  // the chain couples joints 1 and 2
  ASSERT_TRUE(reused.fits(tree));
  forwardKinematics(tree, reused, BasePose(), q);
  computeMassMatrix(tree, reused);
  forwardKinematics(tree, fresh, BasePose(), q);
  computeMassMatrix(tree, fresh);
  EXPECT_EQ(fresh.H(6 + 0, 6 + 1), 0.0);  // joints 1 and 2 are on different branches of the tree
  EXPECT_EQ((reused.H - fresh.H).cwiseAbs().maxCoeff(), 0.0);
  // and back to the chain: its own H again, bit for bit
  Workspace chain_fresh(chain);
  forwardKinematics(chain, chain_fresh, BasePose(), q);
  computeMassMatrix(chain, chain_fresh);
  forwardKinematics(chain, reused, BasePose(), q);
  computeMassMatrix(chain, reused);
  EXPECT_EQ((reused.H - chain_fresh.H).cwiseAbs().maxCoeff(), 0.0);
}

// one arm's share of the ABA redone (forwardDynamicsAbaSubtree) after a change of one joint's
// angle, rate and torque against forward kinematics + ABA in full at the changed state; the
// factors stay those of the first state (solveAbaInertia on them is still H^-1 there)
void expectAbaSubtreeMatchesFull(const Model& model, std::mt19937& rng, int states) {
  Workspace ws(model), ws_full(model);
  DynamicsWorkspace dws(model), dws_full(model);
  std::uniform_real_distribution<double> d(-0.3, 0.3);
  double worst = 0.0;
  for (int trial = 0; trial < states; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    const VecX tau = randomVector(model.njoints, rng, 10.0);
    const Vec6 wrench = randomWrench(rng);
    forwardKinematics(model, ws, s.base, s.q);
    computeMassMatrix(model, ws);
    forwardDynamicsAba(model, ws, dws, s.twist, s.qd, tau, wrench);
    for (int k = 0; k < model.njoints; ++k) {
      int first = k + 1;
      while (model.parent[first] != 0) first = model.parent[first];
      int last = first + 1;
      while (last < model.nb) {
        int r = last;
        while (model.parent[r] != 0) r = model.parent[r];
        if (r != first) break;
        ++last;
      }
      VecX q = s.q, qd = s.qd, t = tau;
      q[k] += d(rng);
      qd[k] += d(rng);
      t[k] += 10.0 * d(rng);
      forwardKinematicsSubtree(model, ws, q, k + 1, last);
      forwardDynamicsAbaSubtree(model, ws, dws, s.twist, qd, t, first, last, wrench);
      forwardKinematics(model, ws_full, s.base, q);
      forwardDynamicsAba(model, ws_full, dws_full, s.twist, qd, t, wrench);
      worst = std::max(worst, (dws.nu_dot - dws_full.nu_dot).norm() / dws_full.nu_dot.norm());
      forwardKinematicsSubtree(model, ws, s.q, k + 1, last);  // back
    }
    VecX rhs(model.nv());
    rhs << wrench, tau;
    VecX out(model.nv());
    solveAbaInertia(model, dws, tau, wrench, out);
    const VecX expected = ws.H.llt().solve(rhs);
    EXPECT_LT((out - expected).norm(), 1e-12 * expected.norm()) << model.name;
  }
  EXPECT_LT(worst, 1e-14) << model.name;
}

TEST_P(EveryModel, ArticulatedBodySubtreeMatchesTheFullAlgorithm) {
  expectAbaSubtreeMatchesFull(model, rng, kStates);
}

TEST(ManyArms, ArticulatedBodySubtreeMatchesTheFullAlgorithm) {
  std::mt19937 rng(7);
  for (const int arms : {1, 3}) {
    const Model model = parseUrdfString(test::manyArmUrdf(arms), "many arms");
    expectAbaSubtreeMatchesFull(model, rng, 3);
  }
}

TEST(ManyArms, ArticulatedBodySubtreeRefusesARangeThatIsNotASubtreeOfTheBase) {
  const Model model = parseUrdfString(test::manyArmUrdf(2), "many arms");
  Workspace ws(model);
  DynamicsWorkspace dws(model);
  const VecX z = VecX::Zero(model.njoints);
  forwardKinematics(model, ws, BasePose{}, z);
  forwardDynamicsAba(model, ws, dws, Vec6::Zero(), z, z);
  EXPECT_THROW(forwardDynamicsAbaSubtree(model, ws, dws, Vec6::Zero(), z, z, 2, 8), InputError);
  // part of the first arm's subtree [1, 8) only: refused (its other bodies' forces would be stale)
  EXPECT_THROW(forwardDynamicsAbaSubtree(model, ws, dws, Vec6::Zero(), z, z, 1, 5), InputError);
  EXPECT_NO_THROW(forwardDynamicsAbaSubtree(model, ws, dws, Vec6::Zero(), z, z, 1, 8));
  EXPECT_THROW(forwardKinematicsSubtree(model, ws, z, 3, 5), InputError);  // body 3's subtree ends at 8
  EXPECT_NO_THROW(forwardKinematicsSubtree(model, ws, z, 3, 8));
}

// solveAbaInertia between a forwardDynamicsAba and a forwardDynamicsAbaSubtree changes nothing
// the subtree call reads: its nu' equals the one without the solve in between, bit for bit
TEST(ManyArms, SolveAbaInertiaLeavesTheArticulatedBodyStateAlone) {
  const Model model = parseUrdfString(test::manyArmUrdf(3), "many arms");
  std::mt19937 rng(9);
  const test::RandomState s = test::randomState(model, rng);
  const VecX tau = randomVector(model.njoints, rng, 10.0);
  VecX qd = s.qd, t = tau;
  qd[2] += 0.2;
  t[2] += 3.0;
  Workspace ws(model);
  DynamicsWorkspace plain(model), solved(model);
  forwardKinematics(model, ws, s.base, s.q);
  forwardDynamicsAba(model, ws, plain, s.twist, s.qd, tau);
  forwardDynamicsAbaSubtree(model, ws, plain, s.twist, qd, t, 1, model.subtree_end[1]);
  forwardDynamicsAba(model, ws, solved, s.twist, s.qd, tau);
  VecX out(model.nv());
  solveAbaInertia(model, solved, randomVector(model.njoints, rng, 10.0), randomWrench(rng), out);
  forwardDynamicsAbaSubtree(model, ws, solved, s.twist, qd, t, 1, model.subtree_end[1]);
  EXPECT_EQ((solved.nu_dot - plain.nu_dot).cwiseAbs().maxCoeff(), 0.0);
}

TEST_P(EveryModel, InverseDynamicsInvertsForwardDynamics) {
  Workspace ws(model);
  DynamicsWorkspace dws(model);
  for (int trial = 0; trial < kStates; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    const VecX tau = randomVector(model.njoints, rng);
    const Vec6 wrench = randomWrench(rng);
    forwardKinematics(model, ws, s.base, s.q);
    forwardDynamics(model, ws, dws, s.twist, s.qd, tau, wrench);
    const VecX nu_dot = dws.nu_dot;
    inverseDynamics(model, ws, dws, s.twist, s.qd, nu_dot.tail(model.njoints), wrench);
    EXPECT_TRUE(isClose(dws.tau, tau, kInverseTol * tau.norm(), kInverseTol)) << "trial " << trial;
    EXPECT_TRUE(isClose(dws.base_acceleration, nu_dot.head<6>(),
                        kInverseTol * nu_dot.norm(), kInverseTol))
        << "trial " << trial;
  }
}

// ---- the bias and the equations of motion against derivatives of H ----

// H at the state reached from (base, q) moving with nu for time t
const MatX& massMatrixAlong(const Model& m, Workspace& ws, const test::RandomState& s, double t) {
  const VecX q = s.q + t * s.qd;
  forwardKinematics(m, ws, test::integrateBase(s.base, s.twist, t), q);
  computeMassMatrix(m, ws);
  return ws.H;
}

// The generalized force that produces the acceleration nu_dot at state s, from H alone:
//   base rows: [P'; L_O' - r0 x P'] (momentum balance about the fixed world origin; [P; L_r0] are
//   the base rows of H nu, L_O = L_r0 + r0 x P),
//   joint rows: d/dt (H nu)_j - 1/2 nu^T (dH/dq_j) nu (Lagrange; q_j is a true coordinate),
// time derivatives by central differences along the motion (nu(t) = nu + t nu_dot).
VecX generalizedForceByDifferences(const Model& m, const test::RandomState& s,
                                   const VecX& nu_dot) {
  Workspace ws(m);
  const double h = kFdStep;
  VecX nu(m.nv());
  nu << s.twist, s.qd;
  // H nu and the momentum about the world origin at t = +-h
  VecX Hnu[2];
  Vec6 hO[2];
  for (int k = 0; k < 2; ++k) {
    const double t = k == 0 ? h : -h;
    const VecX nu_t = nu + t * nu_dot;
    Hnu[k] = massMatrixAlong(m, ws, s, t) * nu_t;
    const Vec3 P = Hnu[k].head<3>();
    hO[k] << P, Hnu[k].segment<3>(3) + ws.r0.cross(P);
  }
  const VecX dHnu = (Hnu[0] - Hnu[1]) / (2.0 * h);
  const Vec6 dhO = (hO[0] - hO[1]) / (2.0 * h);
  VecX Q(m.nv());
  Q.head<3>() = dhO.head<3>();
  Q.segment<3>(3) = dhO.tail<3>() - s.base.position.cross(dhO.head<3>());
  // dT/dq_j at fixed base pose and velocities
  for (int j = 0; j < m.njoints; ++j) {
    VecX q = s.q;
    q[j] += h;
    forwardKinematics(m, ws, s.base, q);
    computeMassMatrix(m, ws);
    const MatX Hp = ws.H;
    q[j] -= 2.0 * h;
    forwardKinematics(m, ws, s.base, q);
    computeMassMatrix(m, ws);
    const double dT = 0.5 * nu.dot((Hp - ws.H) * nu) / (2.0 * h);
    Q[6 + j] = dHnu[6 + j] - dT;
  }
  return Q;
}

TEST_P(EveryModel, BiasMatchesMomentumBalanceAndLagrange) {
  Workspace ws(model);
  DynamicsWorkspace dws(model);
  for (int trial = 0; trial < 5; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    forwardKinematics(model, ws, s.base, s.q);
    computeMassMatrix(model, ws);
    computeBias(model, ws, dws, s.twist, s.qd);
    const VecX Q = generalizedForceByDifferences(model, s, VecX::Zero(model.nv()));
    const double scale = ws.H.norm() * (s.twist.squaredNorm() + s.qd.squaredNorm());
    ASSERT_GT(dws.bias.norm(), 1e-3 * scale);
    EXPECT_TRUE(isClose(dws.bias, Q, kFdTol * scale, kFdTol)) << "trial " << trial;
  }
}

TEST_P(EveryModel, EquationsOfMotionMatchMomentumBalanceAndLagrange) {
  Workspace ws(model);
  DynamicsWorkspace dws(model);
  for (int trial = 0; trial < 5; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    const VecX tau = randomVector(model.njoints, rng);
    const Vec6 wrench = randomWrench(rng);
    forwardKinematics(model, ws, s.base, s.q);
    forwardDynamics(model, ws, dws, s.twist, s.qd, tau, wrench);
    const VecX Q = generalizedForceByDifferences(model, s, dws.nu_dot);
    VecX expected(model.nv());
    expected << wrench, tau;
    const double scale = ws.H.norm() * (s.twist.squaredNorm() + s.qd.squaredNorm() +
                                        dws.nu_dot.norm());
    EXPECT_TRUE(isClose(Q, expected, kFdTol * scale, kFdTol)) << "trial " << trial;
  }
}

// nu^T c = 1/2 nu^T Hdot nu: the power balance dT/dt = nu^T [w; tau] of H nu' + c = [w; tau]
TEST_P(EveryModel, BiasSatisfiesPowerIdentity) {
  Workspace ws(model), ws_fd(model);
  DynamicsWorkspace dws(model);
  const double h = 1e-6;
  for (int trial = 0; trial < kStates; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    VecX nu(model.nv());
    nu << s.twist, s.qd;
    forwardKinematics(model, ws, s.base, s.q);
    computeBias(model, ws, dws, s.twist, s.qd);
    const MatX Hp = massMatrixAlong(model, ws_fd, s, h);
    const MatX& Hm = massMatrixAlong(model, ws_fd, s, -h);
    const double half_nHdn = 0.5 * nu.dot((Hp - Hm) * nu) / (2.0 * h);
    const double power = nu.dot(dws.bias);
    const double scale = ws_fd.H.norm() * nu.squaredNorm() * nu.norm();
    ASSERT_GT(std::abs(power), 1e-4 * scale) << "trial " << trial;
    EXPECT_NEAR(power, half_nHdn, kFdTol * scale * test::tolScale()) << "trial " << trial;
  }
}

// moving the whole system by a constant offset changes nothing but r0. The recursion works at the
// base origin, so r0 must not enter at all (at the world origin the round-off would grow like
// |r0|^2: differences of 1e-9 relative in c were measured at this offset)
TEST_P(EveryModel, InvariantUnderTranslation) {
  Workspace ws(model);
  DynamicsWorkspace dws(model);
  const Vec3 offset(1000.0, -500.0, 250.0);
  for (int trial = 0; trial < kStates; ++trial) {
    test::RandomState s = test::randomState(model, rng);
    const VecX tau = randomVector(model.njoints, rng);
    const Vec6 wrench = randomWrench(rng);
    forwardKinematics(model, ws, s.base, s.q);
    forwardDynamics(model, ws, dws, s.twist, s.qd, tau, wrench);
    const VecX nu_dot = dws.nu_dot;
    computeBias(model, ws, dws, s.twist, s.qd);
    const VecX bias = dws.bias;
    s.base.position += offset;
    forwardKinematics(model, ws, s.base, s.q);
    forwardDynamics(model, ws, dws, s.twist, s.qd, tau, wrench);
    EXPECT_TRUE(isClose(dws.nu_dot, nu_dot, 1e-14 * nu_dot.norm(), 1e-14)) << "trial " << trial;
    EXPECT_TRUE(isClose(dws.bias, bias, 1e-14 * bias.norm(), 1e-14)) << "trial " << trial;
  }
}

TEST_P(EveryModel, WrongSizesThrow) {
  Workspace ws(model);
  DynamicsWorkspace dws(model);
  const test::RandomState s = test::randomState(model, rng);
  forwardKinematics(model, ws, s.base, s.q);
  const VecX short_q = VecX::Zero(model.njoints - 1);
  EXPECT_THROW(computeBias(model, ws, dws, s.twist, short_q), SizeError);
  EXPECT_THROW(inverseDynamics(model, ws, dws, s.twist, s.qd, short_q), SizeError);
  try {
    forwardDynamics(model, ws, dws, s.twist, s.qd, short_q);
    ADD_FAILURE() << "no SizeError";
  } catch (const SizeError& e) {
    EXPECT_EQ(std::string(e.what()), "joint torques: expected " + std::to_string(model.njoints) +
                                         ", got " + std::to_string(model.njoints - 1));
  }
}

// ---- no heap allocation ----

TEST_P(EveryModel, DynamicsAllocateNothing) {
  ASSERT_TRUE(bench::countsMalloc());
  Workspace ws(model);
  DynamicsWorkspace dws(model);
  const test::RandomState s = test::randomState(model, rng);
  const VecX tau = randomVector(model.njoints, rng);
  const VecX qdd = randomVector(model.njoints, rng);
  const Vec6 wrench = randomWrench(rng);
  forwardKinematics(model, ws, s.base, s.q);
  // the counter sees an Eigen allocation (so zero below means something)
  {
    const bench::AllocCount before = bench::allocCount();
    VecX probe = VecX::Constant(model.nv(), 1.0);
    volatile double sink = probe.sum();
    (void)sink;
    const bench::AllocCount after = bench::allocCount();
    EXPECT_GT(after.malloc + after.operator_new, before.malloc + before.operator_new);
  }
  // warm-up call, then measured calls
  forwardDynamics(model, ws, dws, s.twist, s.qd, tau, wrench);
  const bench::AllocCount before = bench::allocCount();
  for (int k = 0; k < 10; ++k) {
    forwardDynamics(model, ws, dws, s.twist, s.qd, tau, wrench);
    forwardDynamicsAba(model, ws, dws, s.twist, s.qd, tau, wrench);
    computeBias(model, ws, dws, s.twist, s.qd);
    inverseDynamics(model, ws, dws, s.twist, s.qd, qdd, wrench);
  }
  const bench::AllocCount after = bench::allocCount();
  EXPECT_EQ(after.operator_new - before.operator_new, 0u);
  EXPECT_EQ(after.malloc - before.malloc, 0u);
  EXPECT_TRUE(dws.nu_dot.allFinite());
}

// the planner's joint accelerations feed the simulation's right-hand side (the plan-ode
// reference): the coupling rate and the projector derivative allocate nothing either
TEST_P(EveryModel, PlannerJointAccelerationAllocatesNothing) {
  ASSERT_TRUE(bench::countsMalloc());
  // exact and damped projection (a damping threshold of 0.9 makes damped least squares active)
  for (const double damping : {1e-6, 0.9})
  for (const CouplingKind coupling : {CouplingKind::Angular, CouplingKind::Full}) {
    ReactionlessOptions o;
    o.rns.mode = coupling == CouplingKind::Full ? RnsMode::Combined : RnsMode::PerArm;
    o.rns.coupling = coupling;
    o.rns.damping_threshold = damping;
    ReactionlessOde ode(model, o);
    const test::RandomState s = test::randomState(model, rng);
    ode.setSegment(0.0, 5.0, s.q, s.q + s.qd);
    VecX y(ode.size()), qdd(model.njoints), qd(model.njoints);
    y << s.base.position, s.base.quaternion, s.q;
    Eigen::Ref<VecX> qd_ref(qd);
    ode.jointAcceleration(2.0, y.data(), qdd, &qd_ref);  // warm-up
    const bench::AllocCount before = bench::allocCount();
    for (int k = 0; k < 10; ++k) ode.jointAcceleration(2.0 + 0.1 * k, y.data(), qdd, &qd_ref);
    const bench::AllocCount after = bench::allocCount();
    EXPECT_EQ(after.operator_new - before.operator_new, 0u) << toString(coupling);
    EXPECT_EQ(after.malloc - before.malloc, 0u) << toString(coupling);
    EXPECT_TRUE(qdd.allFinite());
  }
}

// the torque-level simulation's right-hand side and the momentum residual of its DAE form (IDA)
TEST_P(EveryModel, FreeFloatingOdeAndDaeResidualAllocateNothing) {
  ASSERT_TRUE(bench::countsMalloc());
  struct Hold : JointReference {  // the reference: hold the start angles
    VecX q0;
    void evaluate(double, const double*, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd,
                  Eigen::Ref<VecX> qdd) override {
      q = q0;
      qd.setZero();
      qdd.setZero();
    }
  } hold;
  const test::RandomState s = test::randomState(model, rng);
  hold.q0 = s.q;
  TrackingOptions to;
  to.kp = 10.0;
  to.kd = 1.0;
  FreeFloatingOde ode(model, hold, to);
  VecX y(ode.size()), ydot(ode.size()), corr = VecX::Zero(ode.size()), err = VecX::Ones(ode.size());
  y << s.base.position, s.base.quaternion, s.q, s.twist, s.qd;
  ode.setMomentumReference(y.data());
  Vec6 r;
  ode.rates(0.0, y.data(), ydot.data());  // warm-up
  const bench::AllocCount before = bench::allocCount();
  for (int k = 0; k < 10; ++k) {
    ode.rates(0.1 * k, y.data(), ydot.data());
    ode.momentumResidual(y.data(), r.data());
    ode.projectMomentum(y.data(), corr.data(), err.data());
  }
  const bench::AllocCount after = bench::allocCount();
  EXPECT_EQ(after.operator_new - before.operator_new, 0u);
  EXPECT_EQ(after.malloc - before.malloc, 0u);
  EXPECT_TRUE(ydot.allFinite());
  // the residual is the momentum change: a base-twist change delta gives T Hb delta, T moving
  // the moment to the world origin (Hb from the coupling code at the same configuration)
  const Vec6 delta = randomWrench(rng);
  VecX y2 = y;
  y2.segment<6>(7 + model.njoints) += delta;
  ode.momentumResidual(y2.data(), r.data());
  Workspace ws(model);
  forwardKinematics(model, ws, s.base, s.q);
  computeCoupling(model, ws);
  const Vec6 d = ws.Hb * delta;
  Vec6 expected;
  expected << d.head<3>(), d.tail<3>() + s.base.position.cross(d.head<3>());
  EXPECT_LT((r - expected).norm(), 1e-10 * (1.0 + expected.norm())) << r.transpose() << "\n"
                                                                   << expected.transpose();
}

// ---- 100 s of free motion: momentum and energy conserved ----

// y = [r0 (3), q0 (4, w x y z), theta (N), v0 (3), w0 (3), qd (N)], zero torques and wrench:
//   r0' = v0,  q0' = 1/2 (0, w0) (x) q0 (w0 world: left multiplication),  theta' = qd,
//   [v0'; w0'; qdd] = forwardDynamics
// The quaternion's norm is a first integral of q0' (q0' is orthogonal to q0); the kinematics use
// the normalised q0.
class FreeMotion : public OdeProblem {
 public:
  explicit FreeMotion(const Model& m) : m_(m), ws_(m), dws_(m), zero_tau_(VecX::Zero(m.njoints)) {}
  int size() const override { return 13 + 2 * m_.njoints; }
  int rhs(double, const double* y, double* ydot) override {
    const int n = m_.njoints;
    BasePose base;
    base.position = Eigen::Map<const Vec3>(y);
    const Vec4 quat = Eigen::Map<const Vec4>(y + 3);
    base.quaternion = quat / quat.norm();
    const Eigen::Map<const VecX> theta(y + 7, n);
    const Vec6 twist = Eigen::Map<const Vec6>(y + 7 + n);
    const Eigen::Map<const VecX> qd(y + 13 + n, n);
    forwardKinematics(m_, ws_, base, theta);
    forwardDynamics(m_, ws_, dws_, twist, qd, zero_tau_);
    // r0' = v0
    Eigen::Map<Vec3> r0_dot(ydot);
    r0_dot = twist.head<3>();
    // q0' = 1/2 (0, w) (x) q0: w-part -1/2 w.v, vector part 1/2 (q_w w + w x v)
    const Vec3 w = twist.tail<3>();
    const Vec3 qv = quat.tail<3>();
    ydot[3] = -0.5 * w.dot(qv);
    Eigen::Map<Vec3>(ydot + 4) = 0.5 * (quat[0] * w + w.cross(qv));
    // theta' = qd, then the accelerations
    Eigen::Map<VecX>(ydot + 7, n) = qd;
    Eigen::Map<VecX>(ydot + 7 + n, 6 + n) = dws_.nu_dot;
    return 0;
  }

 private:
  const Model& m_;
  Workspace ws_;
  DynamicsWorkspace dws_;
  VecX zero_tau_;
};

struct Invariants {
  Vec3 P, L_origin, L_com;
  double T = 0.0;
};

// invariants of the state y through the engine (computeCoupling, computeMomentum, H)
Invariants invariantsOf(const Model& m, Workspace& ws, const VecX& y, test::RandomState& s) {
  const int n = m.njoints;
  s.base.position = y.head<3>();
  s.base.quaternion = y.segment<4>(3).normalized();
  s.q = y.segment(7, n);
  s.twist = y.segment<6>(7 + n);
  s.qd = y.tail(n);
  forwardKinematics(m, ws, s.base, s.q);
  computeCoupling(m, ws);
  computeMassMatrix(m, ws);
  const Momentum h = computeMomentum(m, ws, s.twist, s.qd);
  Invariants inv;
  inv.P = h.P;
  inv.L_origin = h.L_base + ws.r0.cross(h.P);
  inv.L_com = h.L_com;
  inv.T = kineticEnergy(m, ws, s.twist, s.qd);
  return inv;
}

constexpr double kVelocityScale = 0.1;

TEST_P(EveryModel, FreeMotionConservesMomentumAndEnergy) {
  const int n = model.njoints;
  FreeMotion problem(model);
  IntegratorOptions opt;
  opt.method = Method::Adams;
  opt.rtol = 1e-12;
  opt.atol = 1e-14;
  opt.max_steps = 2000000;
  auto integ = makeIntegrator(problem, opt);

  // a random initial state, velocities scaled by kVelocityScale (a time rescaling of the same
  // motion: with rates of order 1 light links (0.1 kg fingers of tri_arm) spin up to ~400 rad/s
  // and CVODE needs millions of steps)
  test::RandomState s = test::randomState(model, rng);
  s.twist *= kVelocityScale;
  s.qd *= kVelocityScale;
  VecX y(problem.size());
  y << s.base.position, s.base.quaternion, s.q, s.twist, s.qd;
  const VecX theta0 = s.q;
  Workspace ws(model);
  const Invariants inv0 = invariantsOf(model, ws, y, s);
  const double P_scale = std::sqrt(2.0 * model.total_mass * inv0.T);
  ASSERT_GT(inv0.T, 1e-2);
  ASSERT_GT(inv0.P.norm(), 1e-2 * P_scale);
  ASSERT_GT(inv0.L_com.norm(), 1e-3);

  // 100 s, invariants checked every second
  const double t_end = 100.0;
  double drift_P = 0.0, drift_Lo = 0.0, drift_Lc = 0.0, drift_T = 0.0, excursion = 0.0;
  integ->reset(0.0, y.data());
  for (int k = 1; k <= 100; ++k) {
    double t = 0.0;
    integ->advance(t_end * k / 100.0, y.data(), &t);
    ASSERT_TRUE(y.allFinite()) << "t = " << t;
    const Invariants inv = invariantsOf(model, ws, y, s);
    drift_P = std::max(drift_P, (inv.P - inv0.P).norm() / inv0.P.norm());
    drift_Lo = std::max(drift_Lo, (inv.L_origin - inv0.L_origin).norm() / inv0.L_origin.norm());
    drift_Lc = std::max(drift_Lc, (inv.L_com - inv0.L_com).norm() / inv0.L_com.norm());
    drift_T = std::max(drift_T, std::abs(inv.T - inv0.T) / inv0.T);
    excursion = std::max(excursion, (y.segment(7, n) - theta0).cwiseAbs().maxCoeff());
  }
  const IntegratorStats st = integ->stats();
  std::printf("[ drift    ] %s: 100 s, max relative drift P %.3g, L_origin %.3g, L_com %.3g, "
              "T %.3g; T0 %.4g J, |P0| %.4g, |L_com0| %.4g; max joint excursion %.3g rad; %s\n",
              GetParam().c_str(), drift_P, drift_Lo, drift_Lc, drift_T, inv0.T, inv0.P.norm(),
              inv0.L_com.norm(), excursion, toString(st).c_str());
  std::fflush(stdout);
  RecordProperty("drift_P", std::to_string(drift_P));
  RecordProperty("drift_L_origin", std::to_string(drift_Lo));
  RecordProperty("drift_L_com", std::to_string(drift_Lc));
  RecordProperty("drift_T", std::to_string(drift_T));
  RecordProperty("joint_excursion", std::to_string(excursion));

  // non-trivial motion
  EXPECT_GT(excursion, 0.1);
  // conserved to the integration accuracy
  const double tol = 1e-8 * test::tolScale();
  EXPECT_LT(drift_P, tol);
  EXPECT_LT(drift_Lo, tol);
  EXPECT_LT(drift_Lc, tol);
  EXPECT_LT(drift_T, tol);
  // the quaternion stays unit (no renormalisation in the state)
  EXPECT_NEAR(y.segment<4>(3).norm(), 1.0, 1e-9);

  // at the end: the engine's momentum against the sum over bodies
  const Invariants inv = invariantsOf(model, ws, y, s);
  EXPECT_GT(inv.T, 0.0);
  computeBodyVelocities(model, ws, s.twist, s.qd);
  Vec3 P_sum, L_sum;
  test::momentumBySum(model, ws, Vec3::Zero(), P_sum, L_sum);
  EXPECT_TRUE(isClose(P_sum, inv.P, 1e-12 * inv.P.norm(), 0.0));
  EXPECT_TRUE(isClose(L_sum, inv.L_origin, 1e-12 * inv.L_origin.norm(), 0.0));
  EXPECT_TRUE(isClose(L_sum, inv0.L_origin, tol * inv0.L_origin.norm(), 0.0));
  EXPECT_NEAR(test::kineticEnergyBySum(model, ws), inv0.T, tol * inv0.T);
}

INSTANTIATE_TEST_SUITE_P(ShippedModels, EveryModel, ::testing::ValuesIn(test::shippedModels()),
                         test::modelParamName);

}  // namespace
}  // namespace rnsim
