// The shooting's sensitivity right-hand side (planning/shooting_problem.hpp): the analytic
// d theta'/d theta (ReactionlessOde::ratesJacobian) against central differences of the rates in
// every branch of the projection, the analytic sensitivities against central differences of
// whole integrations and against the forward-difference path, and the sensitivity integrator's
// fused vector kernels bit for bit against CVODES' own loops.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <random>

#include "engine/error.hpp"
#include "engine/reactionless_ode.hpp"
#include "integrators/adjoint_integrator.hpp"
#include "engine/urdf.hpp"
#include "planning/shooting.hpp"
#include "planning/shooting_problem.hpp"
#include "tests/support/alloc_counter.hpp"
#include "tests/support/fixture.hpp"

namespace rnsim {
namespace {

const std::vector<double> kStart = {0.0, 0.3, 0.5, 0.2, -0.3, 0.4, 0.0, 0.3, 0.5, 0.2, -0.3, 0.4};

// the paper model with arm_a_joint6 following arm_a_joint5 (multiplier -0.7): a block with a
// follower, whose coupling columns are gathered
Model paperModelWithMimic() {
  std::ifstream in(test::sourcePath("models/paper_dual6dof.urdf"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::size_t at = text.find("</joint>", text.find("<joint name=\"arm_a_joint6\""));
  EXPECT_NE(at, std::string::npos);
  text.insert(at, "<mimic joint=\"arm_a_joint5\" multiplier=\"-0.7\" offset=\"0.1\"/>");
  return parseUrdfString(text, "paper+mimic");
}

// the paper model with arm_a_joint3 prismatic (sliding along its axis, limits +-0.5 m): a
// prismatic joint in the middle of a chain, with revolute joints below it (tri_arm's prismatic
// joint is a leaf)
Model paperModelWithPrismatic() {
  std::ifstream in(test::sourcePath("models/paper_dual6dof.urdf"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::size_t at = text.find("<joint name=\"arm_a_joint3\" type=\"revolute\">");
  EXPECT_NE(at, std::string::npos);
  text.replace(at, std::string("<joint name=\"arm_a_joint3\" type=\"revolute\">").size(),
               "<joint name=\"arm_a_joint3\" type=\"prismatic\">");
  const std::size_t lim = text.find("<limit", at);
  const std::size_t lim_end = text.find("/>", lim);
  text.replace(lim, lim_end + 2 - lim, "<limit lower=\"-0.5\" upper=\"0.5\" effort=\"1000\" velocity=\"1\"/>");
  return parseUrdfString(text, "paper+prismatic");
}

MatX randomCoefficients(int n, int modes, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatX c(n, modes + 1);
  for (int k = 0; k <= modes; ++k)
    for (int j = 0; j < n; ++j) c(j, k) = (k == 0 ? 1.0 : 0.5) * u(rng);
  return c;
}

struct Case {
  const char* name;
  RnsMode mode;
  CouplingKind coupling;
  double damping_threshold;
  double limit_gain;
  int model;  // 0 paper, 1 paper with antenna (a frozen block), 2 paper with a mimic joint, 3 tri_arm,
              // 4 paper with a prismatic joint mid-chain
};

Model caseModel(int which) {
  switch (which) {
    case 1: return test::paperModelWithAntenna();
    case 2: return paperModelWithMimic();
    case 3: return test::loadModel("tri_arm.urdf");
    case 4: return paperModelWithPrismatic();
    default: return test::loadModel("paper_dual6dof.urdf");
  }
}

// the joint angles of a case: random, with some joints deep in the limit band (|theta| > 2.6 of
// the inner half-width 0.8 pi = 2.51) when the limit term is on, followers on their leaders
VecX caseAngles(const Model& m, bool in_band, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VecX th(m.njoints);
  for (int j = 0; j < m.njoints; ++j) th[j] = 1.2 * u(rng);
  if (in_band)
    for (int j = 0; j < m.njoints; j += 3) th[j] = std::copysign(2.75, u(rng));
  for (int j = 0; j < m.njoints; ++j)
    if (m.mimic_leader[j] >= 0) th[j] = m.mimic_multiplier[j] * th[m.mimic_leader[j]] + m.mimic_offset[j];
  return th;
}

class RatesJacobian : public ::testing::TestWithParam<Case> {};

// every column against (f(theta + h e_j) - f(theta - h e_j)) / 2h of the rates themselves
TEST_P(RatesJacobian, MatchesCentralDifferencesOfTheRates) {
  const Case c = GetParam();
  const Model m = caseModel(c.model);
  const int n = m.njoints;
  ReactionlessOptions o;
  o.rns.mode = c.mode;
  o.rns.coupling = c.coupling;
  o.rns.damping_threshold = c.damping_threshold;
  o.limit_gain = c.limit_gain;
  ReactionlessOde ode(m, o);
  std::mt19937 rng(5);
  bool damped = false, frozen = false;
  double worst = 0.0;
  for (int trial = 0; trial < 3; ++trial) {
    ode.setSegmentModes(0.0, 1.0, randomCoefficients(n, 2, rng), VecX::Zero(n));
    const VecX th = caseAngles(m, c.limit_gain > 0.0, rng);
    const double s = 0.23 + 0.2 * trial;
    VecX y = VecX::Zero(7 + n), yd(7 + n);
    y[3] = 1.0;
    y.tail(n) = th;
    const RnsReport rep = ode.rates(s, y.data(), yd.data());
    damped = damped || rep.damped;
    frozen = frozen || rep.frozen_blocks > 0;
    MatX J(n, n), P(n, n), Pcols(n, n);
    ode.ratesJacobian(s, th, J, &P);
    // the projector from the same factorisation against project() column by column
    for (int j = 0; j < n; ++j) ode.project(th, VecX::Unit(n, j), Pcols.col(j));
    EXPECT_LT((P - Pcols).norm(), 1e-14 * std::max(1.0, Pcols.norm())) << c.name;
    MatX fd(n, n);
    const double h = 1e-6;
    for (int j = 0; j < n; ++j) {
      VecX yp = y, ym = y, fp(7 + n), fm(7 + n);
      yp[7 + j] += h;
      ym[7 + j] -= h;
      ode.rates(s, yp.data(), fp.data());
      ode.rates(s, ym.data(), fm.data());
      fd.col(j) = (fp.tail(n) - fm.tail(n)) / (2.0 * h);
    }
    ASSERT_GT(fd.norm(), 1e-3);
    worst = std::max(worst, (J - fd).norm() / fd.norm());
  }
  std::printf("[ measured ] %s: |J - central difference| / |J| = %.3g\n", c.name, worst);
  EXPECT_LT(worst, 1e-6);
  // the branch the case is about was taken
  if (c.damping_threshold > 0.1) {
    EXPECT_TRUE(damped);
  }
  if (c.model == 1) {
    EXPECT_TRUE(frozen);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Branches, RatesJacobian,
    ::testing::Values(Case{"per-arm angular", RnsMode::PerArm, CouplingKind::Angular, 1e-6, 0.0, 0},
                      Case{"combined angular", RnsMode::Combined, CouplingKind::Angular, 1e-6, 0.0, 0},
                      Case{"combined full", RnsMode::Combined, CouplingKind::Full, 1e-6, 0.0, 0},
                      Case{"per-arm angular damped", RnsMode::PerArm, CouplingKind::Angular, 0.9, 0.0, 0},
                      Case{"combined full damped", RnsMode::Combined, CouplingKind::Full, 0.9, 0.0, 0},
                      Case{"frozen antenna block", RnsMode::PerArm, CouplingKind::Angular, 1e-6, 0.0, 1},
                      Case{"mimic follower", RnsMode::PerArm, CouplingKind::Angular, 1e-6, 0.0, 2},
                      Case{"mimic follower, limit term", RnsMode::PerArm, CouplingKind::Angular, 1e-6, 0.7, 2},
                      Case{"limit term", RnsMode::PerArm, CouplingKind::Angular, 1e-6, 0.7, 0},
                      Case{"limit term damped", RnsMode::Combined, CouplingKind::Angular, 0.9, 0.7, 0},
                      Case{"no projection, limit term", RnsMode::None, CouplingKind::Angular, 1e-6, 0.7, 2},
                      Case{"tri_arm per-arm", RnsMode::PerArm, CouplingKind::Angular, 1e-6, 0.0, 3},
                      Case{"prismatic mid-chain per-arm", RnsMode::PerArm, CouplingKind::Angular, 1e-6, 0.0, 4},
                      Case{"prismatic mid-chain combined full", RnsMode::Combined, CouplingKind::Full, 1e-6, 0.0, 4}),
    [](const ::testing::TestParamInfo<Case>& info) {
      std::string s = info.param.name;
      for (char& ch : s)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return s;
    });

// user blocks that are not contiguous (gathered columns), one joint held still
TEST(RatesJacobian, UserBlocksAndStillJoints) {
  const Model m = test::loadModel("paper_dual6dof.urdf");
  const int n = m.njoints;
  ReactionlessOptions o;
  o.rns.blocks = {{0, 2, 4, 7, 9}, {1, 3, 5, 6, 8, 10}};  // joint 11 held still
  ReactionlessOde ode(m, o);
  std::mt19937 rng(9);
  ode.setSegmentModes(0.0, 1.0, randomCoefficients(n, 1, rng), VecX::Zero(n));
  const VecX th = caseAngles(m, false, rng);
  VecX y = VecX::Zero(7 + n), fp(7 + n), fm(7 + n);
  y[3] = 1.0;
  y.tail(n) = th;
  MatX J(n, n), fd(n, n);
  ode.ratesJacobian(0.4, th, J);
  for (int j = 0; j < n; ++j) {
    VecX yp = y, ym = y;
    yp[7 + j] += 1e-6;
    ym[7 + j] -= 1e-6;
    ode.rates(0.4, yp.data(), fp.data());
    ode.rates(0.4, ym.data(), fm.data());
    fd.col(j) = (fp.tail(n) - fm.tail(n)) / 2e-6;
  }
  EXPECT_LT((J - fd).norm(), 1e-6 * fd.norm());
  EXPECT_EQ(J.row(11).norm(), 0.0);
  // the projector from the same factorisation, its still row included, against project()
  MatX P(n, n), Pcols(n, n);
  ode.ratesJacobian(0.4, th, J, &P);
  for (int j = 0; j < n; ++j) ode.project(th, VecX::Unit(n, j), Pcols.col(j));
  EXPECT_LT((P - Pcols).norm(), 1e-14 * std::max(1.0, Pcols.norm()));
  EXPECT_EQ(P.row(11).norm(), 0.0);
  // allocates nothing, once warm
  const bench::AllocScope scope;
  ode.ratesJacobian(0.41, th, J, &P);
  EXPECT_EQ(scope.sinceStart().malloc + scope.sinceStart().operator_new, 0u);
}

// a shooting integration with its sensitivities: the end point and S (N x N(K+1))
struct Integration {
  VecX theta;
  MatX S;
  IntegratorStats stats;
  long sensitivity_calls = 0;
};

Integration integrate(const Model& m, const PlanConfig& cfg, const MatX& c,
                      detail::ShootingProblem::StateJacobian method, bool fast_kernels = true) {
  const int n = m.njoints;
  IntegratorOptions o = shootingIntegratorOptions(cfg.integrator);
  o.method = Method::Adams;
  o.nonlinear = NonlinearSolverKind::FixedPoint;
  o.projection = false;
  o.fast_vector_kernels = fast_kernels;
  detail::ShootingProblem p(m, cfg.reactionlessOptions(m), cfg.modes, Eigen::Map<const VecX>(cfg.qf.data(), n));
  p.setStateJacobian(method);
  SensitivityIntegrator integ(p, o);
  p.setCoefficients(c);
  Integration r;
  r.theta = Eigen::Map<const VecX>(cfg.q0.data(), n);
  r.S = MatX::Zero(n, n * (cfg.modes + 1));
  integ.integrate(0.0, 1.0, r.theta.data(), r.S.data());
  r.stats = integ.stats();
  r.sensitivity_calls = integ.sensitivityRhsCalls();
  return r;
}

PlanConfig config(const Model& m, int modes, double limit_gain) {
  PlanConfig c;
  c.q0 = kStart;
  c.qf = kStart;
  c.method = PlanMethod::Shooting;
  c.modes = modes;
  c.limit_gain = limit_gain;
  return c.resolvedFor(m);
}

// the analytic sensitivities against central differences of whole integrations (h = 1e-4), with
// the limit term on and the drive reaching into the band (c_0 up to 2.4 rad)
TEST(ShootingSensitivity, AnalyticMatchesCentralDifferencesOfWholeIntegrations) {
  const Model m = test::loadModel("paper_dual6dof.urdf");
  for (const double gain : {0.0, 0.8}) {
    const PlanConfig cfg = config(m, 2, gain);
    std::mt19937 rng(3);
    MatX c = randomCoefficients(m.njoints, cfg.modes, rng);
    if (gain > 0.0) c.col(0) *= 2.4;
    const Integration a = integrate(m, cfg, c, detail::ShootingProblem::StateJacobian::Analytic);
    const Integration f = integrate(m, cfg, c, detail::ShootingProblem::StateJacobian::ForwardDifferences);
    const double h = 1e-4;
    double worst = 0.0, worst_fd = 0.0;
    for (int i = 0; i < a.S.cols(); ++i) {
      MatX cp = c, cm = c;
      cp.data()[i] += h;
      cm.data()[i] -= h;
      const VecX cd = (shootingEndPoint(m, cfg, cp) - shootingEndPoint(m, cfg, cm)) / (2.0 * h);
      worst = std::max(worst, (a.S.col(i) - cd).norm() / a.S.norm());
      worst_fd = std::max(worst_fd, (f.S.col(i) - cd).norm() / f.S.norm());
    }
    std::printf("[ measured ] limit_gain %.1f: max |S_i - central difference| / |S|: analytic %.3g, "
                "forward differences %.3g; sensitivity calls %ld vs %ld\n",
                gain, worst, worst_fd, a.sensitivity_calls, f.sensitivity_calls);
    EXPECT_LT(worst, 1e-6);
    EXPECT_LT((a.S - f.S).norm(), 1e-6 * f.S.norm());
    // the same path: the end points agree to the integration's tolerance
    EXPECT_LT((a.theta - f.theta).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// the adjoint method's end-point Jacobian (CVODES adjoint, integrators/adjoint_integrator.hpp:
// 12 adjoint vectors backward from the identity, 12 (K + 1) quadratures each) against the
// forward sensitivities' and against central differences of whole integrations, with the limit
// term off and on, at the solve's tolerances
TEST(ShootingSensitivity, AdjointJacobianMatchesTheForwardSensitivities) {
  const Model m = test::loadModel("paper_dual6dof.urdf");
  const int n = m.njoints;
  for (const double gain : {0.0, 0.8}) {
    const PlanConfig cfg = config(m, 3, gain);
    std::mt19937 rng(5);
    MatX c = randomCoefficients(n, cfg.modes, rng);
    if (gain > 0.0) c.col(0) *= 2.4;
    const Integration fwd = integrate(m, cfg, c, detail::ShootingProblem::StateJacobian::Analytic);

    IntegratorOptions o = shootingIntegratorOptions(cfg.integrator);
    o.method = Method::Adams;
    o.nonlinear = NonlinearSolverKind::FixedPoint;
    o.projection = false;
    detail::ShootingProblem p(m, cfg.reactionlessOptions(m), cfg.modes, Eigen::Map<const VecX>(cfg.qf.data(), n));
    AdjointIntegrator adj(p, n, o);
    p.setCoefficients(c);
    VecX theta = Eigen::Map<const VecX>(cfg.q0.data(), n);
    const MatX I = MatX::Identity(n, n);
    MatX G(n, n * (cfg.modes + 1));
    adj.integrate(0.0, 1.0, theta.data(), I.data(), G.data());

    double worst = 0.0, worst_cd = 0.0;
    const double h = 1e-4;
    for (int i = 0; i < G.cols(); ++i) {
      worst = std::max(worst, (G.col(i) - fwd.S.col(i)).norm() / fwd.S.norm());
      if (i % 7 != 0) continue;  // central differences on every 7th column (2 integrations each)
      MatX cp = c, cm = c;
      cp.data()[i] += h;
      cm.data()[i] -= h;
      const VecX cd = (shootingEndPoint(m, cfg, cp) - shootingEndPoint(m, cfg, cm)) / (2.0 * h);
      worst_cd = std::max(worst_cd, (G.col(i) - cd).norm() / fwd.S.norm());
    }
    std::printf("[ measured ] limit_gain %.1f: max |G_i - S_i| / |S| %.3g, max |G_i - central difference| / |S| "
                "%.3g; steps forward %ld, backward %ld\n",
                gain, worst, worst_cd, adj.forwardSteps(), adj.backwardSteps());
    EXPECT_LT(worst, 1e-6);
    EXPECT_LT(worst_cd, 1e-6);
    EXPECT_GT(G.norm(), 0.1);
    // the forward pass is the same path as the sensitivities' state
    EXPECT_LT((theta - fwd.theta).cwiseAbs().maxCoeff(), 1e-9);

    // m = 5 outputs r = L1^T theta(1) (forward, then backward from L1, on an integrator of its
    // own): G5 = L1^T S
    const MatX L1 = MatX::Random(n, 5);
    AdjointIntegrator adj5(p, 5, o);
    VecX theta5 = Eigen::Map<const VecX>(cfg.q0.data(), n);
    adj5.forward(0.0, 1.0, theta5.data());
    MatX G5(5, G.cols());
    adj5.backward(L1.data(), G5.data());
    const MatX expected = L1.transpose() * fwd.S;
    EXPECT_LT((G5 - expected).norm(), 1e-6 * expected.norm());
    EXPECT_THROW(adj5.backward(L1.data(), G5.data()), InputError);  // one backward per forward run

    // a second run on the same integrator (CVodeAdjReInit, CVodeReInitB) gives the same bits
    VecX theta2 = Eigen::Map<const VecX>(cfg.q0.data(), n);
    MatX G2(G.rows(), G.cols());
    adj.integrate(0.0, 1.0, theta2.data(), I.data(), G2.data());
    EXPECT_TRUE((G2.array() == G.array()).all());
    EXPECT_TRUE((theta2.array() == theta.array()).all());
  }
}

// the fused vector-array kernels give CVODES' own loops' bits
TEST(ShootingSensitivity, FusedVectorKernelsGiveTheStockBits) {
  const Model m = test::loadModel("paper_dual6dof.urdf");
  const PlanConfig cfg = config(m, 3, 0.0);
  std::mt19937 rng(4);
  const MatX c = randomCoefficients(m.njoints, cfg.modes, rng);
  const Integration fast = integrate(m, cfg, c, detail::ShootingProblem::StateJacobian::Analytic, true);
  const Integration stock = integrate(m, cfg, c, detail::ShootingProblem::StateJacobian::Analytic, false);
  EXPECT_EQ(fast.stats.steps, stock.stats.steps);
  EXPECT_TRUE((fast.theta.array() == stock.theta.array()).all());
  EXPECT_TRUE((fast.S.array() == stock.S.array()).all());
  EXPECT_GT(fast.S.norm(), 0.1);
}

}  // namespace
}  // namespace rnsim
