#pragma once
/// \file simulation.hpp
/// The torque-level driver: a planned joint path driven with the base free. Integrates
/// engine/free_floating_ode.hpp with feedforward torques (free-floating inverse dynamics of the
/// plan) and optional joint-space PD tracking, with CVODE (the ODE form) or IDA (the DAE form:
/// momentum conservation as the algebraic equation of the base twist). Values in, values out: the
/// front end reads the plan (experiments/simulate.hpp reads it from a plan file) and writes the
/// result.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "engine/free_floating_ode.hpp"
#include "integrators/integrator.hpp"
#include "planning/planner.hpp"
#include "planning/stop_reason.hpp"

namespace rnsim {

/// What the simulation tracks (JointReference of engine/free_floating_ode.hpp).
enum class ReferenceKind {
  PlanOde,  ///< "plan-ode": the plan's own RNS law integrated alongside (smooth, exact to the
            ///< tolerance; needs the planner's set-up and segment times)
  Samples,  ///< "samples": quintic Hermite through the plan's samples (C2; any joint path with
            ///< accelerations)
};
const char* toString(ReferenceKind kind);
/// "plan-ode" or "samples"; throws InputError naming the valid values.
ReferenceKind parseReferenceKind(const std::string& text);

struct SimulateConfig {
  double kp = 0.0, kd = 0.0;
  bool feedforward = true;
  std::vector<double> initial_joint_offset;  ///< start this far off the plan's first angles (N or empty)
  bool momentum_projection = true;  ///< with integrator.projection: also keep [P; L] at its initial value
  ReferenceKind reference = ReferenceKind::PlanOde;
  /// integrator.rtol 0 is "auto" (the default): resolvedFor picks it from the plan
  IntegratorOptions integrator = defaultIntegrator();
  /// linear_solver "auto" (the default): resolvedFor sets integrator.linear_solver by the model's
  /// size (automaticLinearSolver); false keeps integrator.linear_solver as given (clear it when
  /// setting that field directly)
  bool linear_solver_auto = true;
  /// ida: the structured Jacobian and block Newton solve (FreeFloatingOde::daeJacobian); false
  /// gives IDA's own difference quotients and dense LU (benchmarks compare the two)
  bool dae_jacobian = true;
  /// ida with dae_jacobian: reuse the last Jacobian, cj updated, when IdaIntegrator says CVODE
  /// would (DaeProblem::newtonJacobian); false evaluates one at every IDA linear-solver setup
  /// (benchmarks compare the two)
  bool dae_jacobian_reuse = true;

  /// The solver linear_solver auto picks for a model of `joints` joints: dense. The crossover to
  /// KLU was to be set from bench/bench_stiff_scaling.cpp, which measured none from 28 to 448
  /// joints: the dense Newton matrix, factored by block elimination
  /// (FreeFloatingOde::factorNewtonMatrix), was as fast as KLU up to 56 joints and faster above
  /// (0.63x at 112, 0.58x at 224, 0.52x at 448, the gap growing), so auto is dense at every size.
  LinearSolverKind automaticLinearSolver(int joints) const;

  /// rtol "auto": 1e-10, or 1e-4 x the plan's goal_tol when that is smaller (1e-12 for a shooting
  /// plan, goal_tol 1e-8: at rtol 1e-10 the torque-level run can end a few 1e-9 off the plan's
  /// end, too close to the tolerance to judge it). A given rtol is kept.
  static double automaticRtol(double plan_goal_tol);
  /// atol "auto" (integrator.atol -infinity, the default; resolvedFor replaces it): 1e-12, or
  /// 1e-2 rtol when smaller (1e-14 at a shooting plan's rtol 1e-12). At rtol 1e-12 an atol of
  /// 1e-12 set the error: the joint rates of the paper example's line at tf 20 s stay below
  /// 0.03 rad/s, so atol, not rtol |theta'|, bounded their local error, and IDA ended 8.6e-9 rad
  /// from the plan's end, 1.1e-10 with atol 1e-14 (docs/shooting.md). A given atol is kept.
  static double automaticAtol(double rtol);
  static bool atolIsAuto(double atol) { return std::isinf(atol) && atol < 0.0; }
  /// This configuration with "auto" values resolved for plan (what runSimulation runs and a file
  /// records): rtol, atol, and linear_solver (then linear_solver_auto false: files record the solver used).
  SimulateConfig resolvedFor(const struct PlannedMotion& plan) const;

  /// CVODE BDF with Newton, dense linear solver and quaternion projection: with tracking gains
  /// of 1e4 and up the closed loop is stiff. The fixed step dt of rk4/euler is 1e-3 s (the
  /// closed loop's time scale is shorter than the plan's).
  static IntegratorOptions defaultIntegrator() {
    IntegratorOptions o;
    o.dt = 1e-3;
    o.method = Method::BDF;
    o.nonlinear = NonlinearSolverKind::Newton;
    o.projection = true;
    o.rtol = 0.0;   // auto
    o.atol = -std::numeric_limits<double>::infinity();  // auto
    return o;
  }
  /// The integrator `rnsim simulate` picks when none is named ("auto"): CVODE Adams with
  /// fixed-point iteration for feedforward only (kp = kd = 0: the ODE is as smooth and non-stiff
  /// as the plan's, and Adams needs a third of BDF's RHS evaluations for 30x less error,
  /// bench/README.md), BDF as defaultIntegrator() as soon as a PD gain is set (high gains make
  /// the loop stiff: bench_stiff). Tolerances and limits are kept from `integrator`.
  IntegratorOptions automaticIntegrator() const;
  /// Checks every value against the option table's ranges (planning/options.hpp); throws
  /// InputError naming the field.
  void validate() const;
};

/// A planned joint path with what the torque-level simulation needs of it.
struct PlannedMotion {
  std::string source = "plan";  ///< what messages call it (the file it was read from, say)
  std::vector<double> time;
  std::vector<VecX> q, qd, qdd;
  BasePose base0;
  Vec6 twist0 = Vec6::Zero();  ///< [v0; w0] world at the first sample
  double goal_tol = 1e-6;
  // the planner's set-up, for ReferenceKind::PlanOde
  bool has_planner = false;
  ReactionlessOptions planner;
  std::vector<ArmDefinition> arms;  ///< the plan's user-defined RNS blocks (resolved against the model)
  double tf = 0.0;
  VecX goal;
  /// the drive of segment k of a shooting plan (N x (K+1), ReactionlessOde::setSegmentModes);
  /// empty, or k past the end: the RNS law's constant drive toward goal (Extended RNS segments
  /// of shooting_start rns, every segment of an rns plan)
  std::vector<MatX> segment_coefficients;
  std::vector<double> segment_start, segment_end;
  /// the plan's least-reaction finish (PlanConfig::allow_reaction): the index of its segment,
  /// which runs unprojected (RnsMode::None, no limit term) with finish_coefficients' drive;
  /// -1: none, every segment runs the plan's law
  int finish_segment = -1;
  /// the finish segment's length, s (ReactionReport::finish_tf: tf auto chooses it from the
  /// finish's own path); 0: tf
  double finish_tf = 0.0;
  double finishLength() const { return finish_tf > 0.0 ? finish_tf : tf; }
  /// the finish's drive (N x (K + 2), ReactionlessOde::setSegmentModes; finish optimal); empty:
  /// the constant drive toward goal (finish line)
  MatX finish_coefficients;
  /// a Cartesian plan's straight-line segment (cartesian_path line): its index, the first; -1:
  /// none. It runs ReactionlessOde::setSegmentLine toward ee_goals (in ee_frame) from the
  /// reference's joint angles at its start, base0 there, with `line`'s gain, damping and ee_tol
  int line_segment = -1;
  std::vector<EndEffectorGoal> ee_goals;
  EeFrame ee_frame = EeFrame::Base;
  LineOptions line;
};

/// The motion of a plan run in process, as simulate reads it from the run's plan file (the same
/// values: `rnsim plan` then `rnsim simulate` and this give the same simulation). config is the
/// run's configuration, resolved for the model (PlanConfig::resolvedFor); result must have kept its
/// samples (runPlan without a sink) and have at least one segment. Throws InputError otherwise.
PlannedMotion plannedMotionOf(const PlanConfig& config, const PlanResult& result, const std::string& source = "plan");

/// Receives a simulation's samples as they are produced, in time order (see PlanSampleSink).
class SimulationSampleSink {
 public:
  virtual ~SimulationSampleSink() = default;
  /// state as FreeFloatingOde's; accel [v0'; w0'; theta''].
  virtual void sample(double t, const VecX& state, const VecX& accel, const FreeFloatingSample& sample) = 0;
};

/// The sampled trajectory (unless streamed to a SimulationSampleSink) and summary.
struct SimulateResult {
  long samples = 0;         ///< samples produced (kept here or streamed)
  double t_start = 0.0, t_end = 0.0;  ///< the simulated span, s (first and last sample)
  std::vector<double> time;
  std::vector<VecX> state;  ///< [r0, q0, theta, v0, w0, theta', reference states] per sample (FreeFloatingOde)
  std::vector<VecX> accel;  ///< [v0'; w0'; theta''] per sample
  std::vector<FreeFloatingSample> sample;
  StopReason stop_reason = StopReason::Completed;
  bool goal_reached = false;     ///< final theta within the plan's goal_tol of its final theta
  double goal_error = 0.0;       ///< max-abs, against the plan's final joint positions
  double max_tracking_error = 0.0;  ///< rad or m (max-abs over samples and joints)
  double max_joint_torque = 0.0;    ///< N m or N (max-abs over samples and joints)
  /// max over samples and joints of |tau_j| / effort_limit_j, tau the applied torque (feedforward
  /// and PD) of the written samples, over the joints with a positive, finite effort limit (0 if
  /// none): above 1, the simulation applied more than the robot's URDF allows
  double max_effort_limit_ratio = 0.0;
  double max_attitude_deviation = 0.0, max_base_displacement = 0.0, final_base_displacement = 0.0;
  double max_angular_momentum = 0.0, max_linear_momentum = 0.0;
  double max_quaternion_norm_error = 0.0;
  double kinetic_energy_max = 0.0;
  long rhs_evaluations = 0;
  IntegratorStats stats;
  double wall_seconds = 0.0;
};

/// config.initial_joint_offset (q0_offset) for every joint of model (empty: none): one value per
/// joint that mimics none fills in the followers (multiplier x their leader's); a value per joint
/// must keep each follower's at multiplier x its leader's (the tolerance of plan's q0 check), else
/// InputError naming both joints.
std::vector<double> initialJointOffset(const Model& model, const SimulateConfig& config);

/// Runs the simulation of plan over its time span, sampled at the plan's sample times. Throws
/// InputError ("SOURCE: ..." for a plan that does not fit the model or the reference, SOURCE its
/// plan.source), NumericalError when the integrator fails.
SimulateResult runSimulation(const Model& model, const PlannedMotion& plan, const SimulateConfig& config,
                             SimulationSampleSink* sink = nullptr);

}  // namespace rnsim
