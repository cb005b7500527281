// Torque-level closed-loop simulation of planned motions (rnsim simulate): feedforward torques
// from the free-floating inverse dynamics reproduce the planned motion with the base free, the
// base attitude stays put and momentum stays zero; PD tracking corrects a perturbed start; with
// no torques at all nothing moves.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/urdf.hpp"
#include "experiments/plan_output.hpp"
#include "planning/planner.hpp"
#include "experiments/simulate.hpp"
#include "experiments/plan_config.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/temp_dir.hpp"

namespace rnsim {
namespace {

PlanFile planFor(const Model& model, const std::string& name, double sample_dt, PlanResult* out = nullptr,
                 double damping_threshold = 1e-6) {
  PlanConfig cfg;
  cfg.damping_threshold = damping_threshold;
  std::mt19937 rng(17);
  cfg.q0 = test::randomJoints(model, rng);
  cfg.qf = test::randomJoints(model, rng);
  cfg.tf = 4.0;
  cfg.max_segments = 1;
  cfg.sample_dt = sample_dt;
  cfg.integrator.rtol = 1e-12;
  cfg.integrator.atol = 1e-14;
  const PlanResult r = runPlan(model, cfg);
  // the plan as simulate reads it back from a file
  const test::TempDir dir("rnsim-sim-");  // removed once the plan is read back
  const std::string path = dir.file("plan.h5");
  PlanJob job;
  job.model = name;
  job.out = path;
  job.plan = cfg;
  writePlanFile(path, model, job, r);
  if (out) *out = r;
  return readPlanFile(path);
}

class SimulateEveryModel : public ::testing::TestWithParam<std::string> {};

TEST_P(SimulateEveryModel, FeedforwardReproducesThePlanWithTheBaseFree) {
  const Model model = test::loadModel(GetParam());
  PlanResult plan_result;
  const PlanFile plan = planFor(model, GetParam(), 0.01, &plan_result);
  SimulateConfig cfg;
  cfg.integrator.rtol = 1e-12;
  cfg.integrator.atol = 1e-14;
  const SimulateResult r = runSimulation(model, plan, cfg);
  ASSERT_EQ(r.time.size(), plan.time.size());
  EXPECT_GT(r.max_joint_torque, 1e-3);           // the joints are really driven
  EXPECT_LT(r.max_tracking_error, 1e-7);         // and follow the plan without feedback
  EXPECT_LT(r.max_attitude_deviation, 1e-10);    // the base does not turn
  EXPECT_LT(r.max_angular_momentum, 1e-8);       // internal torques keep the momentum zero
  EXPECT_LT(r.max_linear_momentum, 1e-8);
  // the simulated base ends where the plan's base ends
  const Vec3 plan_end = plan_result.state.back().head<3>();
  EXPECT_LT((r.state.back().head<3>() - plan_end).norm(), 1e-8);
  EXPECT_TRUE(r.goal_reached);
  // feedforward only: the applied torques are the plan's inverse dynamics, so the largest
  // effort-limit ratio is the one the planner reported (computed there from its own samples)
  EXPECT_GT(plan_result.max_effort_ratio, 0.0);
  EXPECT_NEAR(r.max_effort_limit_ratio, plan_result.max_effort_ratio, 1e-6 * plan_result.max_effort_ratio);
  // the written accelerations are the simulated ones: with feedforward only they are the plan's
  // (its analytic joint accelerations, written by the planner), not the reference's rates
  double accel = 0.0;
  for (std::size_t i = 0; i < r.time.size(); ++i)
    accel = std::max(accel, (r.accel[i].segment(6, model.njoints) - plan.qdd[i]).cwiseAbs().maxCoeff());
  EXPECT_LT(accel, 1e-6);
  EXPECT_GT(plan.qdd.back().cwiseAbs().maxCoeff() + plan.qdd[plan.qdd.size() / 3].cwiseAbs().maxCoeff(), 1e-4);
}

TEST_P(SimulateEveryModel, DampedPlanIsTrackedAsWellAsAnUndampedOne) {
  // a damping threshold of 0.9 keeps damped least squares active along the whole plan; the
  // feedforward torques come from the plan's joint accelerations, so they are right only if
  // those are the derivative of the damped rates that were integrated
  const Model model = test::loadModel(GetParam());
  PlanResult damped_plan, exact_plan;
  const PlanFile damped = planFor(model, GetParam(), 0.02, &damped_plan, 0.9);
  const PlanFile exact = planFor(model, GetParam(), 0.02, &exact_plan, 1e-6);
  // the damped plan really differs: the base turns (damping trades reactionlessness for rates)
  EXPECT_GT(damped_plan.max_attitude_deviation, 1e3 * exact_plan.max_attitude_deviation + 1e-12);
  for (const ReferenceKind reference : {ReferenceKind::PlanOde, ReferenceKind::Samples}) {
    SimulateConfig cfg;
    cfg.reference = reference;
    cfg.integrator.rtol = 1e-12;
    cfg.integrator.atol = 1e-14;
    const SimulateResult a = runSimulation(model, exact, cfg);
    const SimulateResult b = runSimulation(model, damped, cfg);
    EXPECT_GT(b.max_joint_torque, 1e-3) << toString(reference);
    EXPECT_LT(a.max_tracking_error, 1e-7) << toString(reference);
    EXPECT_LT(b.max_tracking_error, 1e-7) << toString(reference);
    EXPECT_LT(b.max_tracking_error, 10.0 * a.max_tracking_error + 1e-9) << toString(reference);
    EXPECT_TRUE(b.goal_reached) << toString(reference);
  }
}

TEST_P(SimulateEveryModel, IdaDaeFormAgreesWithCvodeAndHoldsTheMomentumByItsConstraint) {
  // the DAE form (momentum conservation as the algebraic equation for the base twist) against the
  // ODE form integrated by CVODE BDF at a tighter tolerance
  const Model model = test::loadModel(GetParam());
  const PlanFile plan = planFor(model, GetParam(), 0.05);
  SimulateConfig ode_cfg;
  ode_cfg.integrator.rtol = 1e-12;
  ode_cfg.integrator.atol = 1e-14;
  const SimulateResult a = runSimulation(model, plan, ode_cfg);
  SimulateConfig dae_cfg;
  dae_cfg.integrator.method = Method::IDA;
  dae_cfg.integrator.projection = false;
  dae_cfg.integrator.rtol = 1e-10;
  dae_cfg.integrator.atol = 1e-12;
  const SimulateResult b = runSimulation(model, plan, dae_cfg);
  ASSERT_EQ(a.time.size(), b.time.size());
  const int n = model.njoints;
  double joints = 0.0, base = 0.0, twist = 0.0;
  for (std::size_t i = 0; i < a.time.size(); ++i) {
    joints = std::max(joints, (a.state[i].segment(7, n) - b.state[i].segment(7, n)).cwiseAbs().maxCoeff());
    base = std::max(base, (a.state[i].head<7>() - b.state[i].head<7>()).cwiseAbs().maxCoeff());
    twist = std::max(twist, (a.state[i].segment<6>(7 + n) - b.state[i].segment<6>(7 + n)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(joints, 1e-7);
  EXPECT_LT(base, 1e-8);
  EXPECT_LT(twist, 1e-8);
  // momentum from the samples' own computation (engine/momentum), not from the residual
  EXPECT_LT(b.max_angular_momentum, 1e-8);
  EXPECT_LT(b.max_linear_momentum, 1e-8);
  EXPECT_LT(b.max_attitude_deviation, 1e-9);
  EXPECT_LT(b.max_quaternion_norm_error, 1e-9);  // no projection: the gamma term holds |q0| = 1
  EXPECT_EQ(b.rhs_evaluations, b.stats.rhs_evals + b.stats.rhs_evals_jac);  // residuals counted
  std::printf("[ %s ] IDA vs BDF: joints %.1e, base %.1e, twist %.1e rad; IDA |L| %.1e |P| %.1e\n",
              GetParam().c_str(), joints, base, twist, b.max_angular_momentum, b.max_linear_momentum);
}

INSTANTIATE_TEST_SUITE_P(Models, SimulateEveryModel, ::testing::ValuesIn(test::shippedModels()),
                         test::modelParamName);

TEST(Simulate, PlannerOdeReferenceIsSmoothAndAgreesWithTheSamples) {
  // the two references describe the same path; the ODE one has no kinks at the samples, so at a
  // tight tolerance the simulation is both more accurate and cheaper
  const Model model = test::loadModel("paper_dual6dof.urdf");
  const PlanFile plan = planFor(model, "paper_dual6dof.urdf", 0.01);
  SimulateConfig cfg;
  cfg.integrator.method = Method::Adams;
  cfg.integrator.nonlinear = NonlinearSolverKind::FixedPoint;
  cfg.integrator.projection = false;
  cfg.integrator.rtol = 1e-12;
  cfg.integrator.atol = 1e-14;
  cfg.reference = ReferenceKind::Samples;
  const SimulateResult a = runSimulation(model, plan, cfg);
  cfg.reference = ReferenceKind::PlanOde;
  const SimulateResult b = runSimulation(model, plan, cfg);
  ASSERT_EQ(a.time.size(), b.time.size());
  for (std::size_t i = 0; i < a.time.size(); ++i)
    ASSERT_LT((a.state[i].segment(7, model.njoints) - b.state[i].segment(7, model.njoints)).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT(b.max_attitude_deviation, 1e-12);
  EXPECT_LT(b.max_attitude_deviation, a.max_attitude_deviation);
  EXPECT_LT(b.rhs_evaluations, a.rhs_evaluations);
}

TEST(Simulate, NoTorquesMeansNoMotion) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  const PlanFile plan = planFor(model, "paper_dual6dof.urdf", 0.05);
  SimulateConfig cfg;
  cfg.feedforward = false;
  const SimulateResult r = runSimulation(model, plan, cfg);
  const int n = model.njoints;
  EXPECT_LT((r.state.back().segment(7, n) - plan.q.front()).cwiseAbs().maxCoeff(), 1e-12);
  // the tracking error is the whole planned motion (the reference is integrated at rtol 1e-10)
  EXPECT_NEAR(r.max_tracking_error, (plan.q.back() - plan.q.front()).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_FALSE(r.goal_reached);
}

TEST(Simulate, StiffPdTrackingPullsAPerturbedStartOntoThePlan) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  const PlanFile plan = planFor(model, "paper_dual6dof.urdf", 0.05);
  SimulateConfig cfg;
  cfg.initial_joint_offset.assign(model.njoints, 0.01);  // start 0.01 rad off the plan
  cfg.kp = 1e4;
  cfg.kd = 200.0;
  const SimulateResult r = runSimulation(model, plan, cfg);
  EXPECT_NEAR(r.max_tracking_error, 0.01, 1e-9);  // the initial offset
  EXPECT_LT(r.sample.back().tracking_error.cwiseAbs().maxCoeff(), 1e-4);  // 100x smaller
  EXPECT_LT(r.max_angular_momentum, 1e-7);  // feedback torques are internal too
  EXPECT_GT(r.max_attitude_deviation, 1e-8);  // but the correction is not reactionless
}

TEST(Simulate, IdaHandlesTheStiffPdLoopLikeBdf) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  const PlanFile plan = planFor(model, "paper_dual6dof.urdf", 0.05);
  SimulateConfig cfg;
  cfg.initial_joint_offset.assign(model.njoints, 0.01);
  cfg.kp = 1e4;
  cfg.kd = 200.0;
  cfg.integrator.rtol = 1e-8;
  cfg.integrator.atol = 1e-10;
  const SimulateResult bdf = runSimulation(model, plan, cfg);
  cfg.integrator.method = Method::IDA;
  cfg.integrator.projection = false;
  const SimulateResult ida = runSimulation(model, plan, cfg);
  EXPECT_LT(ida.sample.back().tracking_error.cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((ida.state.back().segment(7, model.njoints) - bdf.state.back().segment(7, model.njoints)).cwiseAbs().maxCoeff(),
            1e-6);
  EXPECT_LT(ida.max_angular_momentum, 1e-7);
  // implicit like BDF: steps of the same order, not the stiff explicit-type step count
  EXPECT_LT(ida.stats.steps, 3 * bdf.stats.steps);
  std::printf("steps: BDF %ld, IDA %ld\n", bdf.stats.steps, ida.stats.steps);
  // the structured Jacobian (FreeFloatingOde::daeJacobian, block Newton solve) against IDA's own
  // difference quotients and dense LU: the same motion, no residuals spent on Jacobians
  cfg.dae_jacobian = false;
  const SimulateResult dq = runSimulation(model, plan, cfg);
  EXPECT_EQ(ida.stats.rhs_evals_jac, 0);
  EXPECT_GT(ida.stats.jac_evals, 0);
  EXPECT_GT(dq.stats.rhs_evals_jac, 0);
  EXPECT_LT((ida.state.back().head(13 + 2 * model.njoints) - dq.state.back().head(13 + 2 * model.njoints))
                .cwiseAbs()
                .maxCoeff(),
            1e-6);
  EXPECT_LT(dq.max_angular_momentum, 1e-7);
  std::printf("IDA residuals: structured Jacobian %ld, difference quotients %ld (%ld for Jacobians)\n",
              ida.rhs_evaluations, dq.rhs_evaluations, dq.stats.rhs_evals_jac);
  // the structured Jacobian evaluated at every IDA setup instead of reused as CVODE would
  // (DaeProblem::newtonJacobian): the same motion
  cfg.dae_jacobian = true;
  cfg.dae_jacobian_reuse = false;
  const SimulateResult fresh = runSimulation(model, plan, cfg);
  EXPECT_LT((ida.state.back().head(13 + 2 * model.njoints) - fresh.state.back().head(13 + 2 * model.njoints))
                .cwiseAbs()
                .maxCoeff(),
            1e-6);
  EXPECT_LT(fresh.max_angular_momentum, 1e-7);
  std::printf("IDA steps: Jacobian reused %ld, fresh at every setup %ld\n", ida.stats.steps, fresh.stats.steps);
}

// a plan handed to the library directly is checked as a file's would be: too few samples,
// mismatched series, an inconsistent planner set-up are refused ("plan: ..."), not read past
TEST(Simulate, RefusesAnInconsistentPlan) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  const int n = model.njoints;
  PlannedMotion good;
  good.time = {0.0, 1.0};
  good.q = good.qd = good.qdd = std::vector<VecX>(2, VecX::Zero(n));
  SimulateConfig samples;
  samples.reference = ReferenceKind::Samples;
  auto refused = [&](const PlannedMotion& p, const SimulateConfig& c) {
    try {
      runSimulation(model, p, c);
    } catch (const InputError& e) {
      return std::string(e.what()).rfind("plan: ", 0) == 0;
    }
    return false;
  };
  PlannedMotion one = good;
  one.time = {0.0};
  one.q = one.qd = one.qdd = std::vector<VecX>(1, VecX::Zero(n));
  EXPECT_TRUE(refused(one, samples));
  PlannedMotion short_rates = good;
  short_rates.qd.pop_back();
  EXPECT_TRUE(refused(short_rates, samples));
  PlannedMotion wrong_width = good;
  wrong_width.qdd[1] = VecX::Zero(n - 1);
  EXPECT_TRUE(refused(wrong_width, samples));
  PlannedMotion no_segments = good;
  no_segments.has_planner = true;
  no_segments.tf = 1.0;
  no_segments.goal = VecX::Zero(n);
  EXPECT_TRUE(refused(no_segments, SimulateConfig{}));  // plan-ode reference, segment times empty
}

// a joint that moves no mass or inertia makes the mass matrix singular: the simulation refuses the
// model up front, naming the joint (it used to fail in its first step as a numerical failure)
TEST(Simulate, RefusesAJointThatMovesNoInertia) {
  const Model plain = test::loadModel("paper_dual6dof.urdf");
  std::string urdf = plain.urdf_text;
  urdf.insert(urdf.rfind("</robot>"),
              "<joint name=\"empty_joint\" type=\"revolute\"><parent link=\"" + plain.body_names[0] +
                  "\"/><child link=\"empty_link\"/><axis xyz=\"0 0 1\"/>"
                  "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint><link name=\"empty_link\"/>\n");
  const Model model = parseUrdfString(urdf, "with_empty_joint.urdf");
  PlannedMotion plan;
  plan.time = {0.0, 1.0};
  plan.q = plan.qd = plan.qdd = std::vector<VecX>(2, VecX::Zero(model.njoints));
  SimulateConfig cfg;
  cfg.reference = ReferenceKind::Samples;
  try {
    runSimulation(model, plan, cfg);
    ADD_FAILURE() << "simulated a model with a joint that moves nothing";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("joint 'empty_joint' moves no mass or inertia"));
  }
}

}  // namespace
}  // namespace rnsim
