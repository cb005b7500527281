// The least-rotation finish of allow_reaction (planning/finish.hpp): its path reaches the goal by
// construction and is the drive the plan runs; the objective's gradient against central
// differences of the quadrature objective; the solve never above the straight line and, on the
// arbitrary goal of docs/shooting.md, below it; the executed segment's integrated int |w0|^2 dt and
// end rotation against the quadrature's prediction; finish line keeps the straight line.
#include <gtest/gtest.h>

#include <random>

#include "engine/reactionless_ode.hpp"
#include "planning/finish.hpp"
#include "planning/planner.hpp"
#include "tests/support/alloc_counter.hpp"
#include "tests/support/fixture.hpp"

namespace rnsim {
namespace {

const std::vector<double> kStart = {0.0, 0.3, 0.5, 0.2, -0.3, 0.4, 0.0, 0.3, 0.5, 0.2, -0.3, 0.4};
// the arbitrary goal of docs/shooting.md's table: Extended RNS stalls 0.78 rad short
const std::vector<double> kGoal = {0.4, -0.3, 1.2, -0.6, 0.5, 1.0, -0.3, 0.8, -0.2, 0.7, 0.4, -0.6};

VecX vec(const std::vector<double>& v) { return Eigen::Map<const VecX>(v.data(), static_cast<Eigen::Index>(v.size())); }

VecX randomBends(int size, double scale, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  VecX b(size);
  for (int i = 0; i < size; ++i) b[i] = u(rng);
  return b;
}

// the finish from kStart to kGoal on model (unprojected: S = I) with K modes
FinishProblem docsProblem(const Model& model, int modes) {
  FinishOptions o;
  o.modes = modes;
  return FinishProblem(model, MatX::Identity(model.njoints, model.njoints), vec(kStart), vec(kGoal), o);
}

// phi_k' is the derivative of phi_k, and the drive of coefficients(b) (what setSegmentModes
// integrates) is dtheta/ds of path(b): the same path, ending at the goal at rest
TEST(Finish, ThePathIsTheDriveAndEndsAtTheGoalAtRest) {
  for (int k = 0; k < 6; ++k)
    for (double s : {0.0, 0.13, 0.5, 0.77, 1.0}) {
      const double h = 1e-6, fd = (FinishProblem::phi(k, s + h) - FinishProblem::phi(k, s - h)) / (2 * h);
      EXPECT_NEAR(FinishProblem::phiRate(k, s), fd, 1e-9) << k << " " << s;
    }
  const Model model = test::loadModel("paper_dual6dof.urdf");
  const int n = model.njoints;
  FinishProblem p = docsProblem(model, 4);
  const VecX b = randomBends(p.unknowns(), 0.5, 3);
  const MatX C = p.coefficients(b);
  ASSERT_EQ(C.cols(), 4 + 2);
  VecX th(n), rate(n);
  for (double s : {0.05, 0.3, 0.61, 0.92}) {
    p.path(b, s, th, rate);
    VecX drive = VecX::Zero(n);
    for (int j = 0; j < C.cols(); ++j) drive += C.col(j) * ReactionlessOde::legendre(j, 2 * s - 1);
    EXPECT_LT((30 * s * s * (1 - s) * (1 - s) * drive - rate).cwiseAbs().maxCoeff(), 1e-13) << s;
    // and the rate is the derivative of the position
    VecX a(n), b2(n), r2(n);
    p.path(b, s + 1e-6, a, r2);
    p.path(b, s - 1e-6, b2, r2);
    EXPECT_LT(((a - b2) / 2e-6 - rate).cwiseAbs().maxCoeff(), 1e-8) << s;
  }
  p.path(b, 1.0, th, rate);
  EXPECT_LT((th - vec(kGoal)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(rate.cwiseAbs().maxCoeff(), 0.0);
  p.path(b, 0.0, th, rate);
  EXPECT_EQ(th, vec(kStart));
}

// the gradient (2 J^T r, J by the analytic rate term and central differences of w0 in theta)
// against central differences of the quadrature objective itself, at a bent path
TEST(Finish, TheGradientIsTheObjectivesDerivative) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  FinishProblem p = docsProblem(model, 3);
  const VecX b = randomBends(p.unknowns(), 0.3, 7);
  const VecX g = p.gradient(b);
  double worst = 0.0;
  for (int u = 0; u < p.unknowns(); ++u) {
    const double h = 1e-5;
    VecX bp = b, bm = b;
    bp[u] += h;
    bm[u] -= h;
    const double fd = (p.objective(bp) - p.objective(bm)) / (2 * h);
    worst = std::max(worst, std::abs(fd - g[u]));
  }
  std::printf("[ measured ] gradient vs central differences: max error %.3g (|g| %.3g)\n", worst, g.norm());
  EXPECT_LT(worst, 1e-6 * g.cwiseAbs().maxCoeff());
  // the bends are priced: the objective is above the rotation cost alone at b != 0, equal at 0
  EXPECT_GT(p.objective(b), p.cost(b));
  const VecX zero = VecX::Zero(p.unknowns());
  EXPECT_EQ(p.objective(zero), p.cost(zero));
}

// the residuals and their Jacobian (the solve's inner loop) allocate nothing once their outputs are sized
TEST(Finish, TheResidualsAllocateNothing) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  FinishProblem p = docsProblem(model, 3);
  const VecX b = randomBends(p.unknowns(), 0.3, 5);
  VecX r;
  MatX J;
  p.residuals(b, r, &J);
  ASSERT_EQ(r.size(), p.rows());
  const bench::AllocScope scope;
  p.residuals(b, r, &J);
  p.residuals(b, r);
  EXPECT_EQ(scope.sinceStart().malloc + scope.sinceStart().operator_new, 0u);
}

// the plan with the optimal finish on the arbitrary goal: its cost below the line's, the goal
// reached, and the executed segment's int |w0|^2 dt (trapezoid over fine samples of the
// integrated base rate) the quadrature's prediction / tf; the end rotation at most int |w0| ds
TEST(Finish, TheOptimalFinishTurnsTheBaseLessThanTheLineAsPredicted) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  const int n = model.njoints;
  PlanConfig cfg;
  cfg.q0 = kStart;
  cfg.qf = kGoal;
  cfg.tf = 5.0;
  cfg.allow_reaction = true;
  cfg.finish = FinishKind::Optimal;
  cfg.sample_dt = cfg.tf / 4000;
  cfg.integrator.rtol = 1e-11;
  cfg.integrator.atol = 1e-13;
  const PlanResult r = runPlan(model, cfg);
  const ReactionReport& a = r.reaction;
  ASSERT_TRUE(a.applied);
  EXPECT_EQ(r.stop_reason, StopReason::ReachedWithReaction);
  EXPECT_LE(r.goal_error, cfg.goalTolerance());
  EXPECT_EQ(a.finish, FinishKind::Optimal);
  EXPECT_EQ(a.finish_coefficients.cols(), cfg.finish_modes + 2);
  EXPECT_LT(a.finish_cost, a.finish_cost_line);
  EXPECT_GT(a.finish_iterations, 0);
  // the executed finish: samples from its start time on
  const double t0 = r.segments.back().t_start;
  double integral = 0.0;
  for (std::size_t i = 1; i < r.time.size(); ++i)
    if (r.time[i - 1] >= t0)
      integral += 0.5 * (r.time[i] - r.time[i - 1]) *
                  (r.sample[i].base_angular_velocity.squaredNorm() + r.sample[i - 1].base_angular_velocity.squaredNorm());
  const double predicted = a.finish_cost / r.tf;
  std::printf("[ measured ] finish int |w0|^2 dt: integrated %.10g, quadrature %.10g (line %.6g); end rotation %.5g "
              "(line's int |w0| ds %.5g, this path's %.5g), direct move %.5g\n",
              integral, predicted, a.finish_cost_line / r.tf, a.reaction_rotation, a.finish_rotation_line,
              a.finish_rotation, a.direct_move_rotation);
  EXPECT_NEAR(integral, predicted, 1e-5 * predicted);  // the quadrature's accuracy (below)
  // the base's net turn over the finish is at most the angle it swept (the reactionless part adds ~1e-18)
  EXPECT_LE(a.reaction_rotation, a.finish_rotation * (1 + 1e-6) + 1e-12);
  // the quadrature resolves the solved path: twice the nodes, the same cost
  MatX S = MatX::Identity(n, n);
  FinishOptions o;
  o.modes = cfg.finish_modes;
  const VecX qs = r.segments.back().q_start;
  FinishProblem p(model, S, qs, vec(kGoal), o);
  o.nodes = 2 * p.nodes();
  FinishProblem fine(model, S, qs, vec(kGoal), o);
  const FinishPath sol = p.solve();
  EXPECT_EQ(sol.cost, a.finish_cost);  // the plan's solve, from the same start
  const double fine_cost = fine.cost(sol.b);
  std::printf("[ measured ] quadrature %d nodes %.12g, %d nodes %.12g, integrated x tf %.12g\n", p.nodes(), sol.cost,
              fine.nodes(), fine_cost, integral * r.tf);
  EXPECT_NEAR(fine_cost, sol.cost, 1e-5 * sol.cost);
  // the integrated segment agrees with the finer quadrature to the integration's accuracy
  EXPECT_NEAR(integral * r.tf, fine_cost, 1e-7 * fine_cost);
}

// finish line: the straight line of before (the constant drive, ended by the goal event), its
// quadrature cost reported, nothing solved
TEST(Finish, FinishLineKeepsTheStraightLine) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlanConfig cfg;
  cfg.q0 = kStart;
  cfg.qf = kGoal;
  cfg.tf = 5.0;
  cfg.allow_reaction = true;
  cfg.finish = FinishKind::Line;
  const PlanResult r = runPlan(model, cfg);
  const ReactionReport& a = r.reaction;
  ASSERT_TRUE(a.applied);
  EXPECT_EQ(a.finish_coefficients.size(), 0);
  EXPECT_EQ(a.finish_iterations, 0);
  EXPECT_EQ(a.finish_cost, a.finish_cost_line);
  EXPECT_GT(a.finish_cost, 0.0);
  EXPECT_EQ(r.segments.back().end_event, StopReason::GoalReached);
  cfg.finish = FinishKind::Optimal;
  const PlanResult o = runPlan(model, cfg);
  EXPECT_EQ(o.reaction.finish_cost_line, a.finish_cost_line);  // the same line, from the same point
  EXPECT_LT(o.reaction.finish_cost, a.finish_cost);
}

}  // namespace
}  // namespace rnsim
