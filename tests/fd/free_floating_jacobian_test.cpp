// FreeFloatingOde::jacobian (the structured Jacobian of rnsim simulate's BDF Newton iteration)
// against central differences of rates() on every shipped model and 1 and 3 generated arms, stiff
// PD gains, the planner's own law as reference (its joint-angle states included); and it allocates
// nothing; the block elimination of the Newton matrix I - gamma J (factorNewtonMatrix) against a
// full LU; and the same for the DAE form's (IDA) Newton matrix (checkDae).
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "engine/free_floating_ode.hpp"
#include "engine/urdf.hpp"
#include "tests/support/branching_urdf.hpp"
#include "tests/support/alloc_counter.hpp"
#include "tests/support/fixture.hpp"

namespace rnsim {
namespace {

// the error of J against Jfd relative to the scale of the rows: max |J - Jfd| / max |Jfd| over the
// rows [first, first + count) (the Newton matrix I - gamma J sees errors against that scale)
double blockError(const MatX& J, const MatX& Jfd, int first, int count) {
  const double scale = std::max(Jfd.middleRows(first, count).cwiseAbs().maxCoeff(), 1.0);
  return (J - Jfd).middleRows(first, count).cwiseAbs().maxCoeff() / scale;
}

// FreeFloatingOde::daeJacobian (IDA's Newton matrix dF/dy + cj dF/dy' of the DAE form) against
// central differences of daeResidual in y and in y', per row block: the kinematic rows, the
// momentum constraint (closed form in every column: 1e-8), the joint accelerations, the
// reference's rates; and the block elimination
// of the ODE's Newton matrix (factorNewtonMatrix) applied to J / cj against a full LU
void checkDae(FreeFloatingOde& ode, double t, const VecX& y) {
  const int n = ode.model().njoints, sz = ode.size();
  VecX yd(sz);
  ode.rates(t, y.data(), yd.data());
  yd += 0.01 * VecX::Ones(sz);  // off the consistent y': the residual is not zero
  ode.setMomentumReference(VecX(y + 0.02 * VecX::Ones(sz)).data());
  for (double cj : {1e3, 2.0}) {
    MatX J(sz, sz), Jfd(sz, sz);
    ode.daeJacobian(t, y.data(), cj, J.data());
    VecX xp = y, xm = y, vp = yd, vm = yd, rp(sz), rm(sz);
    for (int j = 0; j < sz; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(y[j]));
      xp[j] = y[j] + h;
      xm[j] = y[j] - h;
      ode.daeResidual(t, xp.data(), yd.data(), rp.data());
      ode.daeResidual(t, xm.data(), yd.data(), rm.data());
      Jfd.col(j) = (rp - rm) / (2.0 * h);
      xp[j] = xm[j] = y[j];
      const double hv = 1e-6 * std::max(1.0, std::abs(yd[j]));
      vp[j] = yd[j] + hv;
      vm[j] = yd[j] - hv;
      ode.daeResidual(t, y.data(), vp.data(), rp.data());
      ode.daeResidual(t, y.data(), vm.data(), rm.data());
      Jfd.col(j) += cj * (rp - rm) / (2.0 * hv);
      vp[j] = vm[j] = yd[j];
    }
    EXPECT_LE(blockError(J, Jfd, 0, 7 + n), 1e-6 * test::tolScale()) << "cj " << cj;
    // the momentum rows are in closed form (no differences): they meet the differences' own
    // accuracy (about 1e-10 of the rows' scale at these increments), 1e-8
    EXPECT_LE(blockError(J, Jfd, 7 + n, 6), 1e-8 * test::tolScale()) << "cj " << cj;
    EXPECT_LE(blockError(J, Jfd, 13 + n, n), 1e-6 * test::tolScale()) << "cj " << cj;
    if (sz > 13 + 2 * n) {
      EXPECT_LE(blockError(J, Jfd, 13 + 2 * n, sz - 13 - 2 * n), 1e-6 * test::tolScale()) << "cj " << cj;
    }
    const MatX M = J / cj;
    const VecX b = VecX::Random(sz);
    VecX z = b;
    ode.factorNewtonMatrix(M.data());
    ode.solveNewtonMatrix(z.data());
    const VecX z_ref = J.fullPivLu().solve(b);
    EXPECT_LE((z / cj - z_ref).cwiseAbs().maxCoeff(), 1e-9 * z_ref.cwiseAbs().maxCoeff()) << "cj " << cj;
  }
}

void checkModel(const Model& model, std::mt19937& rng, double quaternion_gain) {
  const int n = model.njoints;
  const test::RandomState s = test::randomState(model, rng);
  const test::RandomState goal = test::randomState(model, rng);
  PlannerReference ref(model, ReactionlessOptions{});
  ref.setSegment(0.0, 5.0, s.q, goal.q);
  TrackingOptions to;
  to.kp = 1e4;
  to.kd = 200.0;
  to.quaternion_gain = quaternion_gain;
  FreeFloatingOde ode(model, ref, to);
  const int sz = ode.size();
  ASSERT_EQ(sz, 13 + 3 * n);
  VecX y(sz);
  // the reference's own angles near (not at) the joints, the quaternion slightly off the sphere
  y << s.base.position, 1.001 * s.base.quaternion, s.q, s.twist, s.qd, s.q + 0.05 * goal.qd;
  const double t = 1.3;
  MatX J(sz, sz), Jfd(sz, sz);
  ode.jacobian(t, y.data(), J.data());
  VecX yp = y, ym = y, fp(sz), fm(sz);
  for (int j = 0; j < sz; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(y[j]));
    yp[j] = y[j] + h;
    ym[j] = y[j] - h;
    ode.rates(t, yp.data(), fp.data());
    ode.rates(t, ym.data(), fm.data());
    Jfd.col(j) = (fp - fm) / (2.0 * h);
    yp[j] = ym[j] = y[j];
  }
  // the kinematic rows, the accelerations, the reference's rates
  EXPECT_LE(blockError(J, Jfd, 0, 7 + n), 1e-6 * test::tolScale()) << model.source;
  EXPECT_LE(blockError(J, Jfd, 7 + n, 6 + n), 1e-6 * test::tolScale()) << model.source;
  EXPECT_LE(blockError(J, Jfd, 13 + 2 * n, n), 1e-6 * test::tolScale()) << model.source;
  // the Newton matrix's block elimination against a full LU, for a small and a large gamma
  for (double gamma : {1e-4, 0.3}) {
    const MatX M = MatX::Identity(sz, sz) - gamma * J;
    const VecX b = VecX::Random(sz);
    VecX z = b;
    ode.factorNewtonMatrix(M.data());
    ode.solveNewtonMatrix(z.data());
    const VecX z_ref = M.fullPivLu().solve(b);
    // the two solutions agree to what M's conditioning allows: |dz|_2 / |z|_2 <= kappa_2 (eta + eta_ref),
    // eta = |M z - b|_2 / (|M|_2 |z|_2) each one's backward error (times sqrt(sz) for max-norms), or
    // 1e-9 where that is larger (tri_arm at gamma 0.3: kappa 1.3e10, the solutions 1.1e-9 apart;
    // the residual check below is the solver's own test)
    const Eigen::JacobiSVD<MatX> svd(M);
    const double s_max = svd.singularValues()(0), kappa = s_max / svd.singularValues()(sz - 1);
    const double eta = (M * z - b).norm() / (s_max * z.norm()), eta_ref = (M * z_ref - b).norm() / (s_max * z_ref.norm());
    const double agree = std::max(1e-9, kappa * (eta + eta_ref) * std::sqrt(static_cast<double>(sz)));
    EXPECT_LE((z - z_ref).cwiseAbs().maxCoeff(), agree * z_ref.cwiseAbs().maxCoeff()) << model.source << " gamma " << gamma;
    EXPECT_LE((M * z - b).cwiseAbs().maxCoeff(), 1e-9 * (M.cwiseAbs().maxCoeff() * z.cwiseAbs().maxCoeff()));
  }
  // the exact blocks are exact: r0' = v0, theta' = theta_dot, r0's columns zero
  for (int i = 0; i < 3; ++i) EXPECT_EQ(J(i, 7 + n + i), 1.0);
  for (int i = 0; i < n; ++i) EXPECT_EQ(J(7 + i, 13 + n + i), 1.0);
  EXPECT_EQ(J.leftCols(3).cwiseAbs().maxCoeff(), 0.0);
  // the reference's rows do not depend on the mechanical state (the sparsity pattern says so)
  EXPECT_EQ(J.bottomRows(n).leftCols(13 + 2 * n).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LE((Jfd.bottomRows(n).leftCols(13 + 2 * n)).cwiseAbs().maxCoeff(), 1e-6);
  checkDae(ode, t, y);
}

TEST(FreeFloatingJacobian, MatchesCentralDifferencesOnShippedModels) {
  std::mt19937 rng(13);
  for (const std::string& name : test::shippedModels()) {
    const Model model = test::loadModel(name);
    if (!jointsMovingNoInertia(model).empty()) continue;  // the simulation refuses these
    SCOPED_TRACE(name);
    checkModel(model, rng, 1.0);
  }
}

TEST(FreeFloatingJacobian, MatchesCentralDifferencesOnGeneratedArms) {
  std::mt19937 rng(7);
  for (int arms : {1, 3}) {
    const Model model = parseUrdfString(test::manyArmUrdf(arms), "many_arms_" + std::to_string(arms));
    SCOPED_TRACE(arms);
    checkModel(model, rng, 0.0);
  }
}

// an arm branching off a non-base link (a prismatic, a mimic, a general-axis joint), a
// joint below a fixed link, and the same model with two joints locked
TEST(FreeFloatingJacobian, MatchesCentralDifferencesOnABranchingArm) {
  std::mt19937 rng(5);
  checkModel(parseUrdfString(probe::branchingUrdf(), "branching"), rng, 1.0);
  UrdfOptions lo;
  lo.locked["B2"] = 0.4;
  lo.locked["A2"] = -0.3;  // A3b mimics A2: locked with it
  checkModel(parseUrdfString(probe::branchingUrdf(), "branching_locked", lo), rng, 0.0);
}

TEST(FreeFloatingJacobian, JacobianNewtonSolveAndDaeJacobianAllocateNothing) {
  ASSERT_TRUE(bench::countsMalloc());
  std::mt19937 rng(3);
  const Model model = parseUrdfString(test::manyArmUrdf(2), "many_arms_2");
  const test::RandomState s = test::randomState(model, rng);
  PlannerReference ref(model, ReactionlessOptions{});
  ref.setSegment(0.0, 5.0, s.q, s.q + s.qd);
  TrackingOptions to;
  to.kp = 1e4;
  to.kd = 200.0;
  FreeFloatingOde ode(model, ref, to);
  VecX y(ode.size());
  y << s.base.position, s.base.quaternion, s.q, s.twist, s.qd, s.q;
  MatX J(ode.size(), ode.size());
  ode.jacobian(0.5, y.data(), J.data());  // warm-up
  MatX M = MatX::Identity(ode.size(), ode.size()) - 0.01 * J;
  VecX b = VecX::Ones(ode.size());
  ode.factorNewtonMatrix(M.data());
  ode.solveNewtonMatrix(b.data());
  VecX r(ode.size());
  ode.daeJacobian(0.5, y.data(), 10.0, J.data());
  ode.daeResidual(0.5, y.data(), b.data(), r.data());
  const bench::AllocCount before = bench::allocCount();
  ode.jacobian(0.7, y.data(), J.data());
  ode.factorNewtonMatrix(M.data());
  ode.solveNewtonMatrix(b.data());
  ode.daeJacobian(0.7, y.data(), 10.0, J.data());
  ode.daeResidual(0.7, y.data(), b.data(), r.data());
  const bench::AllocCount after = bench::allocCount();
  EXPECT_EQ(after.operator_new - before.operator_new, 0u);
  EXPECT_EQ(after.malloc - before.malloc, 0u);
  EXPECT_TRUE(J.allFinite());
}

}  // namespace
}  // namespace rnsim
