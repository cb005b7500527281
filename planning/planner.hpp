#pragma once
/// \file planner.hpp
/// The paper's reactionless planner driven by an integrator: one ODE (engine/reactionless_ode.hpp)
/// over segments of length tf. With one segment it is the paper's single RNS segment; with more it
/// is Extended RNS: each segment restarts the quartic profile from where the last one stopped,
/// toward the same goal. The run stops at the goal (goal event), at a stall (relative decrease of
/// the max-abs goal error over a segment below stall_tol), at an algorithmic singularity or a joint
/// limit (events), with an empty null space, or after max_segments.
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "engine/reactionless_ode.hpp"
#include "planning/stop_reason.hpp"
#include "integrators/integrator.hpp"

namespace rnsim {


/// A user-defined RNS block: a name and its joints, each a joint name or a chain "first..last"
/// (the joints on the path from joint first down to joint last, both included).
struct ArmDefinition {
  std::string name;
  std::vector<std::string> joints;
};
bool operator==(const ArmDefinition& a, const ArmDefinition& b);

/// "left=j1,j2;right=a..b" (the option's text form) <-> definitions; parseArmDefinitions throws
/// InputError "WHERE: problem" for a malformed text or a name given twice.
std::vector<ArmDefinition> parseArmDefinitions(const std::string& text, const std::string& where);
std::string formatArmDefinitions(const std::vector<ArmDefinition>& arms);

/// How the plan reaches the goal.
enum class PlanMethod {
  Rns,       ///< "rns": the paper's RNS law, segments repeated (Extended RNS) up to max_segments
  Shooting,  ///< "shooting": one segment whose polynomial drive is solved for the exact goal (planning/shooting.hpp)
};
const char* toString(PlanMethod method);
/// Inverse of toString(PlanMethod); InputError listing "rns|shooting".
PlanMethod parsePlanMethod(const std::string& name);

/// The frame Cartesian goals are given in.
enum class EeFrame {
  Base,   ///< "base": the base frame (the base's pose does not matter)
  World,  ///< "world": the world frame, the base starting at PlanConfig::base
};
const char* toString(EeFrame frame);
EeFrame parseEeFrame(const std::string& name);

/// How Cartesian goals are reached (PlanConfig::cartesian_path).
enum class CartesianPath {
  Line,  ///< "line": reactionless resolved rates along the straight line first, shooting on what is left
  Free,  ///< "free": the shooting alone, from c_0 = (J P)^+ dx (the path is not a line)
};
const char* toString(CartesianPath path);
/// Inverse of toString(CartesianPath); InputError listing "line|free".
CartesianPath parseCartesianPath(const std::string& name);

/// k of the straight-line law's pull toward the line (LineOptions::gain): the error off the line
/// decays as exp(-k G(s)), G the line's progress from 0 to 1 (docs/shooting.md).
constexpr double kLineGain = 10.0;

/// Where the shooting's segments start (PlanConfig::shooting_start).
enum class ShootingStart {
  Direct,  ///< "direct": from q0, c_0 = goal - start (the first RNS segment)
  Rns,     ///< "rns": Extended RNS first (up to max_segments), the shooting from where it stopped
};
const char* toString(ShootingStart start);
/// Inverse of toString(ShootingStart); InputError listing "direct|rns".
ShootingStart parseShootingStart(const std::string& name);

/// The path of allow_reaction's finish (PlanConfig::finish).
enum class FinishKind {
  Line,     ///< "line": the straight joint-space line from where the plan stopped to qf
  Optimal,  ///< "optimal": that line bent by finish_modes polynomial modes to the least int |w0|^2 (planning/finish.hpp)
};
const char* toString(FinishKind kind);
/// Inverse of toString(FinishKind); InputError listing "line|optimal".
FinishKind parseFinishKind(const std::string& name);

/// A Cartesian goal of one end effector, in the base frame (or the world frame, PlanConfig::ee_frame):
/// where its frame's origin should end (m) and, optionally, its orientation (unit quaternion
/// w x y z, frame to base or to world).
struct EndEffectorGoal {
  std::string name;  ///< an end effector of the model (a leaf link, as `inspect` lists them)
  Vec3 position = Vec3::Zero();
  bool has_orientation = false;
  Vec4 quaternion = Vec4(1.0, 0.0, 0.0, 0.0);
};
bool operator==(const EndEffectorGoal& a, const EndEffectorGoal& b);

/// "NAME=x,y,z[,qw,qx,qy,qz];NAME=..." (the option's text form) <-> goals; parseEndEffectorGoals
/// throws InputError "WHERE: problem" for a malformed item, a non-unit quaternion or a name given
/// twice.
std::vector<EndEffectorGoal> parseEndEffectorGoals(const std::string& text, const std::string& where);
std::string formatEndEffectorGoals(const std::vector<EndEffectorGoal>& goals);

/// The planner's values: no files (the model and the output belong to the front end).
struct PlanConfig {
  PlanMethod method = PlanMethod::Rns;
  /// shooting: Legendre modes of the drive above the constant one (K; the unknowns are N (K + 1))
  int modes = 3;
  /// shooting: Levenberg-Marquardt iterations (each one integration with sensitivities)
  int max_iterations = 50;
  /// shooting: the Jacobian by CVODES adjoints (integrators/adjoint_integrator.hpp, the default:
  /// 0.5-0.7 x the cost of a plan by forward sensitivities, bench/bench_shooting.cpp); false:
  /// forward sensitivities
  bool shooting_adjoint = true;
  /// shooting: keep the path inside the joint position limits, by residual rows for the joint
  /// angles beyond the limits less 0.05 rad at 15 samples inside each segment and at its end
  /// (planning/shooting.cpp, docs/shooting.md); false: the goal rows only
  bool shooting_limits = true;
  /// shooting: the trust region in unknowns scaled per Legendre mode (Moré scaling; planning/shooting.cpp):
  /// fewer iterations on kuka7_base, goals lost on the paper model's Cartesian suite
  /// (docs/shooting.md), so off by default
  bool shooting_scaling = false;
  /// shooting: from q0 (direct), or from the end point of Extended RNS (rns); joint goals only
  ShootingStart shooting_start = ShootingStart::Direct;
  /// shooting: reactionless segments in a row, each with its own drive and ending at rest, solved
  /// together (S N (K + 1) unknowns); joint goals only; the Jacobian by
  /// forward sensitivities (the adjoint solve handles one segment)
  int shooting_segments = 1;
  /// Cartesian goals (method shooting only): the end effectors' end poses in the base frame
  /// instead of qf (qf may then be left empty: the joints end where the solve puts them)
  std::vector<EndEffectorGoal> ee_goals;
  double ee_tol = 1e-6;  ///< m for positions, rad for orientations
  EeFrame ee_frame = EeFrame::Base;  ///< the frame of ee_goals
  /// line: a straight-line resolved-rate segment first (ReactionlessOde::setSegmentLine), then
  /// shooting from where it stopped when it stopped short; free: the shooting alone
  CartesianPath cartesian_path = CartesianPath::Line;
  /// sigma_min(J P) below which the line's resolved rates are damped (LineOptions::damping)
  double line_damping = 1e-2;
  /// a shooting plan with Cartesian goals along the straight line (cartesian_path line)
  bool straightLine() const {
    return method == PlanMethod::Shooting && !ee_goals.empty() && cartesian_path == CartesianPath::Line;
  }
  /// the Cartesian goals' residual rows: 3 per position, 3 more per orientation
  int cartesianRows() const {
    int rows = 0;
    for (const EndEffectorGoal& g : ee_goals) rows += g.has_orientation ? 6 : 3;
    return rows;
  }
  /// a shooting plan with Cartesian goals of at most ReactionlessOde::kMaxLineRows rows, line or
  /// free: its samples record sigma_min(J P) (ReactionlessSample::line_sigma_min)
  bool recordsLineSigma() const {
    return method == PlanMethod::Shooting && !ee_goals.empty() && cartesianRows() <= ReactionlessOde::kMaxLineRows;
  }
  /// When the reactionless plan ends short of its joint goal (stalled, max_segments, out_of_reach,
  /// shooting_singular, max_iterations), append one unprojected segment (RnsMode::None, from
  /// where it stopped to qf along the path `finish` chooses) that completes the motion
  /// (docs/shooting.md); and compare with the direct move from q0 (ReactionReport). Joint goals
  /// only (not ee_goals).
  bool allow_reaction = false;
  /// allow_reaction: the finish's path, the straight line or the least-rotation one (planning/finish.hpp)
  FinishKind finish = FinishKind::Line;
  /// finish optimal: the polynomial bends per joint (K; 0 is the line)
  int finish_modes = 3;
  /// finish optimal: the price of the bends' joint rates (FinishOptions::bend_weight): smaller
  /// turns the base less along longer detours off the line
  double finish_bend_weight = 1e-2;
  /// start and goal joint positions: one per joint (N), or one per independent joint when the
  /// model has <mimic> joints (the followers' values then follow; resolvedFor fills them in)
  std::vector<double> q0, qf;
  double tf = 10.0;                   ///< segment length, s (with tf_auto: of the reference run)
  /// choose tf as the shortest that keeps every joint within its velocity and effort limits,
  /// times 1 + tf_margin (from a reference run: the path does not depend on tf)
  bool tf_auto = false;
  double tf_margin = 0.05;
  /// user-defined RNS blocks (empty: one per arm of the model); joints in none are held still
  std::vector<ArmDefinition> arms;
  double limit_gain = 0.0;            ///< gain of the null-space term that keeps joints off their limits (0: off)
  double limit_band = 0.2;            ///< fraction of each half-range, at its outer end, that repels
  int max_segments = 20;
  /// rad, max-abs over joints; not given: the method's default (goalTolerance())
  std::optional<double> goal_tol;
  /// goal_tol, or when not given 1e-6 for rns and 1e-8 for shooting
  double goalTolerance() const { return goal_tol.value_or(method == PlanMethod::Shooting ? 1e-8 : 1e-6); }
  double stall_tol = 1e-3;            ///< stop when |e_k - e_{k-1}| < stall_tol e_{k-1}
  RnsMode rns = RnsMode::PerArm;
  CouplingKind coupling = CouplingKind::Angular;
  double damping_threshold = 1e-6;    ///< sigma ratio below which the projection is damped
  double singular_stop = 1e-7;        ///< sigma ratio at which the run stops ("singular"); 0: off
  IntegratorOptions integrator = defaultIntegrator();  ///< method, rtol, atol, dt, ...

  /// CVODE Adams with fixed-point iteration: the planner ODE is not stiff (bench/README.md, "Why Adams with fixed-point iteration is the default").
  static IntegratorOptions defaultIntegrator() {
    IntegratorOptions o;
    o.method = Method::Adams;
    o.nonlinear = NonlinearSolverKind::FixedPoint;
    return o;
  }
  double sample_dt = 0.05;            ///< output interval, s (plus every event)
  long long max_samples = 1000000;    ///< refuse a run that could write more samples
  BasePose base;                      ///< initial base pose

  /// The planner ODE's options from these values (the quaternion gain for this integrator: 0
  /// when it projects onto |q| = 1), without user-defined arms.
  ReactionlessOptions reactionlessOptions() const;
  /// The same with the arms resolved against the model (joint indices); throws InputError
  /// "arms: 'NAME': problem" for an unknown joint, a broken chain, a joint in two blocks.
  ReactionlessOptions reactionlessOptions(const Model& model) const;

  /// A copy with q0 and qf given for every joint (the mimic followers' values filled in when only
  /// the independent joints were given). Throws InputError naming q0 or qf for a wrong count.
  PlanConfig resolvedFor(const Model& model) const;

  /// Checks every value, the integrator options included, against the model (sizes, ranges,
  /// finiteness, limits) before anything runs; throws InputError naming the field.
  void validate(const Model& model) const;
};

/// One segment of the run.
struct SegmentRecord {
  double t_start = 0.0, t_end = 0.0;
  VecX q_start, q_end;
  double error_start = 0.0, error_end = 0.0;  ///< max-abs goal error
  double null_fraction = 0.0;                 ///< |P(q_end) e| / |e|: 0 when e is in the row space
  StopReason end_event = StopReason::SegmentEnd;  ///< SegmentEnd, GoalReached, Singular, JointLimit
  /// the projection the segment ran with: the plan's, RnsMode::None for the least-reaction finish
  RnsMode rns = RnsMode::PerArm;
  IntegratorStats stats;
};

/// Receives a run's samples as they are produced, in time order (to stream them to a file, say).
/// With a sink, PlanResult's per-sample vectors stay empty, so memory does not grow with the
/// number of samples; the summary is the same either way (a sink that discards the samples saves
/// memory, not their evaluation: PlanOutputs::SummaryOnly does).
class PlanSampleSink {
 public:
  virtual ~PlanSampleSink() = default;
  /// state [r0, q0, theta]; event 0 for a grid sample, 1 + ReactionlessOde::Root for an event.
  /// May throw (e.g. IoError): the run stops and the exception reaches runPlan's caller.
  virtual void sample(double t, const VecX& state, const ReactionlessSample& sample, int event) = 0;
};

/// What the shooting method did (planning/shooting.hpp).
struct ShootingReport {
  MatX coefficients;                 ///< N x (K + 1): the drive's c_k, column k
  StopReason reason = StopReason::None;  ///< GoalReached, ShootingSingular or MaxIterations
  int iterations = 0;                ///< Levenberg-Marquardt trials (each one integration)
  int accepted = 0;                  ///< trials that lowered the residual
  long integrations = 0;             ///< integrations with sensitivities
  long rhs_evaluations = 0;          ///< right-hand sides, those of the difference quotients included
  long sensitivity_evaluations = 0;  ///< sensitivity right-hand sides (all columns at once; adjoint: backward ones)
  /// max-abs residual |theta(1) - goal| of the start and after each accepted iteration, rad
  std::vector<double> residuals;
  double residual = 0.0;             ///< the returned iterate's (the last accepted one, or see best_inside_limits)
  /// the last accepted iterate's path crossed a joint limit (a sample beyond it, or a root of the
  /// limit check between them): the returned drive, residual and rank are those of the best
  /// accepted iterate whose path stays inside, or (stays_at_start) of the drive that holds the
  /// start still, when no such iterate has a lower residual than the start's
  bool best_inside_limits = false;
  /// best_inside_limits by holding the start: the plan does not move (reason joint_limit, unless
  /// the start is within the goal tolerance, the rank is below the rows or a frozen joint's goal
  /// is left: docs/shooting.md)
  bool stays_at_start = false;
  /// best_inside_limits: the joint the last iterate's path crossed (the farthest beyond at the
  /// samples, else the first root between them) and whether its upper limit; -1: none
  int limit_joint = -1;
  bool limit_upper = false;
  /// the joints whose limit rows were active on the returned iterate's path, inside the limits
  /// (samples in the margin, docs/shooting.md): a solve that ends short of the goal may be held
  /// there by them (the summary warns, naming them and --shooting-limits)
  std::vector<int> margin_joints;
  /// the residual's rank as the shooting Jacobian sees it (singular values above 1e-9 of the
  /// largest), against its rows (joint goals: one per joint that mimics none; Cartesian: 3 per
  /// position, 3 per orientation goal); below the rows: shooting_singular / out_of_reach
  int jacobian_rank = 0, residual_rows = 0;
  VecX end_joint_position;  ///< theta(1) of the last accepted iterate (Cartesian goals: the joints' goal)
  /// every shooting segment's drive in order (coefficients: the last one's); with shooting_start
  /// rns the plan's first rns_segments segments are Extended RNS's, these follow them
  std::vector<MatX> segment_coefficients;
  int rns_segments = 0;
  ShootingStart start = ShootingStart::Direct;
  /// cartesian_path line: 1, the plan's first segment is the straight line (then the shooting's
  /// segment_coefficients, none when the line reached the goal); 0 otherwise
  int line_segments = 0;
  /// how the line ended: goal_reached (its event), max_segments (its end, short of the goals),
  /// joint_limit or singular (mid-motion); out_of_reach: J P had no full row rank at the start
  /// (sigma_min <= 1e-9 sigma_max); none: no line asked for. With line_segments 0 the line was
  /// not used (out_of_reach, stopped mid-motion, or the shooting from its end did not reach the
  /// goals): the plan is the shooting alone from q0
  StopReason line_reason = StopReason::None;
  double line_error = 0.0;      ///< the end effectors' error where the line segment ended (m, rad)
  /// line_reason joint_limit: the joint whose limit stopped the line, and whether its upper one
  int line_limit_joint = -1;
  bool line_limit_upper = false;
  /// min over the line segment's samples of sigma_min(J P) (NaN without samples: SummaryOnly)
  double line_min_sigma = 0.0;
  /// sigma_min / sigma_max of the shooting Jacobian (SVD) at the last accepted iterate: near 0,
  /// some goal direction is almost out of reach of this family of reactionless motions
  double jacobian_sigma_ratio = 0.0;
};

/// What allow_reaction did (PlanConfig::allow_reaction): the rotations of the combined plan
/// and of the direct joint-space move from q0 to qf, both integrated by the same free-floating
/// ODE (zero momentum: w0 = -Ht_b^-1 Ht_bm theta'), rad.
struct ReactionReport {
  bool requested = false;  ///< allow_reaction was on (the other members are then computed)
  bool applied = false;    ///< the reactionless plan ended short and the final segment ran
  /// why the reactionless part ended (its stop reason before the finish)
  StopReason reactionless_reason = StopReason::None;
  double reactionless_goal_error = 0.0;  ///< max-abs goal error the reactionless part left, rad
  /// the reactionless part's own right-hand sides and largest attitude deviation (PlanResult's
  /// then include the finish and the direct move)
  long reactionless_rhs_evaluations = 0;
  double reactionless_max_attitude_deviation = 0.0;
  /// rotation angle of the plan's end attitude against its start attitude (with the finish: what
  /// it turned the base by; without: the reactionless plan's, at rounding level)
  double reaction_rotation = 0.0;
  /// the direct move (RnsMode::None, one segment, q0 to qf): its end attitude against the start,
  /// and its largest attitude deviation on the way
  double direct_move_rotation = 0.0;
  double direct_move_max_attitude_deviation = 0.0;
  bool direct_move_goal_reached = false;
  long direct_move_rhs_evaluations = 0;  ///< also counted in PlanResult::rhs_evaluations
  /// the finish's path (PlanConfig::finish) and, with applied, its quadrature objective int |w0|^2 ds
  /// (s the profile variable; int |w0|^2 dt = that / tf) and int |w0| ds (rad) of the straight
  /// line and of the path run (the same for line), the Levenberg-Marquardt iterations (0 for line)
  FinishKind finish = FinishKind::Line;
  int finish_modes = 0;
  double finish_cost_line = 0.0, finish_cost = 0.0;
  double finish_rotation_line = 0.0, finish_rotation = 0.0;
  int finish_iterations = 0;
  /// applied: the finish segment's length, s. With tf auto chosen from the finish's own path by
  /// tf auto's rule (the shortest within the velocity and effort limits, from a finely sampled
  /// reference run, times 1 + tf_margin); with an explicit tf, the plan's tf
  double finish_tf = 0.0;
  /// finish optimal, applied: its drive (N x (finish_modes + 2), ReactionlessOde::setSegmentModes);
  /// empty for line (the constant drive toward qf)
  MatX finish_coefficients;
  /// applied, and the direct move turns the base less at the end than the plan with its finish
  /// (direct_move_rotation < reaction_rotation): the reactionless part saved nothing (`rnsim plan`
  /// warns; the summary's direct_move_turns_less)
  bool directMoveTurnsLess() const { return applied && direct_move_rotation < reaction_rotation; }
};

/// The sampled trajectory (unless streamed to a PlanSampleSink) and summary of a run.
struct PlanResult {
  PlanMethod method = PlanMethod::Rns;
  ShootingReport shooting;                   ///< method shooting only
  double tf = 0.0;                           ///< the segment length used (tf_auto: the one chosen)
  long samples = 0;                          ///< samples produced (kept here or streamed)
  std::vector<double> time;
  std::vector<VecX> state;                   ///< [r0, q0, theta] per sample
  std::vector<ReactionlessSample> sample;    ///< derived outputs per sample
  std::vector<int> sample_event;             ///< 0 grid sample, 1 + root index for an event
  std::vector<SegmentRecord> segments;
  StopReason stop_reason = StopReason::None;
  /// stop_reason joint_limit: the joint whose limit stopped the plan, and whether the upper one
  int limit_joint = -1;
  bool limit_upper = false;
  bool goal_reached = false;
  /// Cartesian goals: max over them of |p - p*| (m) and of the orientation error angle (rad) at the
  /// end; goal_reached then means ee_goal_error <= ee_tol
  double ee_goal_error = 0.0;
  double goal_error = 0.0;               ///< max-abs at the end, rad
  double goal_error_norm = 0.0;          ///< 2-norm at the end, rad
  double null_fraction = 0.0;            ///< |P e| / |e| at the end
  double max_attitude_deviation = 0.0;   ///< rad, from the state (quaternion)
  BasePose final_base;                   ///< the base pose at the last sample (world)
  ReactionReport reaction;               ///< allow_reaction only
  double max_base_displacement = 0.0;    ///< m, over the samples (as the attitude and |q| - 1)
  double final_base_displacement = 0.0;  ///< m
  /// kg m^2/s: max |L| about the centre of mass, over the rate points: the start, every step end
  /// of the integrator (StepObserver), every event and segment end; not the grid samples between
  /// (the same in every PlanOutputs mode: there the root function has just computed the
  /// kinematics of that state, while a grid sample is a new state)
  double max_angular_momentum = 0.0;
  double max_linear_momentum = 0.0;      ///< kg m/s, max |P| over the rate points (as max_angular_momentum)
  double max_quaternion_norm_error = 0.0;
  double min_sigma_ratio = 1.0;
  double min_line_sigma = std::numeric_limits<double>::infinity();  ///< min of the samples' line_sigma_min (line targets)
  int frozen_blocks = 0;                 ///< RNS blocks (arms) with an empty null space at q0: they stay still
  // the robot's own limits (joints whose URDF gives a positive, finite limit). The peak between
  // two points is missed, so the ratios are lower bounds of the true peaks (and the shortest tf
  // below too short) by as much as the points miss.
  /// max |theta'_j| / velocity_limit_j over the rate points (as max_angular_momentum: the step
  /// ends, the start, events and segment ends), in every mode and with tf_auto too (this run's)
  double max_velocity_ratio = 0.0;
  /// max |tau_j| / effort_limit_j (free-floating inverse dynamics) over the samples; a finer
  /// sample_dt tightens it (default 0.05 s at tf 5: up to 2e-3 relative, measured). With tf_auto
  /// the reference run's (2000 samples per segment), scaled to the tf used
  double max_effort_ratio = 0.0;
  /// The shortest segment length at which the same path keeps both ratios <= 1: rates scale as
  /// 1/tf and torques as 1/tf^2 (no gravity; the path does not depend on tf), so
  /// tf max(velocity ratio, sqrt(effort ratio)), the velocity ratio over the samples and the
  /// rate points (unlike max_velocity_ratio, the samples too), the effort ratio over the samples;
  /// with tf_auto the reference run's (2000 samples per segment). 0 when no joint has a limit or
  /// nothing moves.
  double shortest_tf_within_limits = 0.0;
  long rhs_evaluations = 0;              ///< every RHS call, including those for Jacobians
  /// of rhs_evaluations, those whose projection was damped (sigma ratio below damping_threshold,
  /// near a singularity): damped least squares is not exactly reactionless, the base turns there
  long damped_rhs_evaluations = 0;
  IntegratorStats stats;                 ///< totals
  double wall_seconds = 0.0;
};

/// Refuses a first integrator step of half a segment or more (InputError "FIELD: H s is not below
/// half SEGMENT_NAME (L s): ..."): such a step lands where the quartic profile is at rest again,
/// the error estimate there is zero and the step is accepted with the joints not moved.
void checkFirstStep(double initial_step, double segment_length, const std::string& field,
                    const std::string& segment_name);

/// What runPlan computes at each sample (every grid time t = k sample_dt and every event). In
/// both modes the rates and momentum are also evaluated at every step end of the integrator, for
/// the momentum and velocity maxima (PlanResult::max_angular_momentum).
enum class PlanOutputs {
  /// Every output of ReactionlessSample (ReactionlessOde::evaluate: rates, joint accelerations,
  /// base twist, momentum, end effectors, exact singular values, inverse-dynamics torques), given
  /// to the sink or kept in PlanResult, and the whole summary. A sink that discards the samples
  /// saves only the copies.
  Samples,
  /// Only what the summary needs: the state at every sample (the base maxima), the rates and
  /// momentum at the start, events and segment ends (ReactionlessOde::evaluateRates; line
  /// segments: at every sample, for min_line_sigma) and, as in Samples, at the step ends; nothing
  /// at a grid sample. No sample is kept or streamed (the sink must be null). Bit for bit as with
  /// Samples: the path, events, segments, stop reason, goal errors, null fractions, RHS
  /// evaluations, integrator statistics, max_attitude_deviation, max/final_base_displacement,
  /// max_angular_momentum, max_linear_momentum, max_quaternion_norm_error, max_velocity_ratio.
  /// Not computed (NaN): min_sigma_ratio, max_effort_ratio and shortest_tf_within_limits, which
  /// need the exact singular values, velocities and torques of every sample; with tf_auto the
  /// effort ratio and the shortest tf come from the reference run as always (it computes every
  /// output), and only min_sigma_ratio is NaN. `samples` still counts the samples. What a sweep
  /// case runs (bench/README.md, "Sampled against unsampled plans").
  SummaryOnly,
};

/// Runs the plan (no output files). Throws InputError for a bad configuration, NumericalError when
/// the integrator fails. Every sample (grid and events) is evaluated by `outputs`; with Samples
/// it goes to the sink, or into PlanResult without one. A sweep case (experiments/sweep.cpp)
/// needs only the summary (goal, stop reason, base and momentum maxima, RHS evaluations): it
/// runs with PlanOutputs::SummaryOnly and no sink. std::logic_error for SummaryOnly with a sink.
/// q given for every joint, or for the joints that mimic none (the <mimic> followers then filled
/// in from their leaders): q for every joint. Throws InputError "FIELD: expected N joint values
/// for MODEL (or M, one per joint that mimics none), got K" for any other count. With `change`
/// q is a change of the joints (simulate's q0_offset): a follower moves by multiplier times its
/// leader's change, without the mimic offset.
std::vector<double> jointValuesFor(const Model& model, const std::vector<double>& q, const std::string& field,
                                   bool change = false);

/// Where the <mimic> relation puts follower j given q's value of its leader:
/// multiplier q_leader + offset (change: q is a change of the joints, so multiplier q_leader).
double mimicValue(const Model& model, int j, const std::vector<double>& q, bool change = false);
/// The tolerance of offItsLeader, relative to max(1, |value|).
constexpr double kMimicRelTol = 1e-9;
/// Whether follower j's q[j] is off mimicValue beyond the tolerance every joint-value input is
/// checked with (kMimicRelTol, relative to max(1, |value|)).
bool offItsLeader(const Model& model, int j, const std::vector<double>& q, bool change = false);
/// "WANT), got GOT (off by D, more than 1e-9 max(1, |WANT|))": the end of the message refusing a
/// follower off its leader, both values in round-trip digits so that they differ.
std::string mimicMismatchText(double want, double got);

/// [lo, hi], a range of the joint `leader` (one that mimics none), cut to where each of its <mimic>
/// followers (q_f = multiplier q_leader + offset) stays inside the follower's limits.
void cutToFollowersLimits(const Model& model, int leader, double& lo, double& hi);

PlanResult runPlan(const Model& model, const PlanConfig& config, PlanSampleSink* sink = nullptr,
                   PlanOutputs outputs = PlanOutputs::Samples);

/// The integrator-facing problem: the reactionless ODE with its events and quaternion projection.
/// With bounded_roots its root function is ReactionlessOde::roots' bounded one (no eigenvalues
/// where a cheap bound puts the singular root safely above 0); boundedRootsMayDiffer() then says
/// whether the run may differ from one with exact roots: only when a bound was used and the
/// singular root was <= 0 somewhere (a root search compares values only across a sign change).
class ReactionlessProblem : public OdeProblem {
 public:
  explicit ReactionlessProblem(ReactionlessOde& ode, bool bounded_roots = false)
      : ode_(ode), bounded_roots_(bounded_roots) {}
  int size() const override { return ode_.size(); }
  int rhs(double t, const double* y, double* ydot) override;
  int numRoots() const override { return ReactionlessOde::kNumRoots; }
  int roots(double t, const double* y, double* g) override;
  bool hasProjection() const override { return true; }
  int project(double t, const double* y, double* corr, double eps_proj, double* err) override;
  bool jacobianPattern(std::vector<int>& colptr, std::vector<int>& rowind) const override;
  long rhsCalls() const { return rhs_calls_; }
  long dampedCalls() const { return damped_calls_; }  ///< of rhsCalls, those with a damped projection
  bool boundedRootsMayDiffer() const { return bound_used_ && singular_reached_; }

 private:
  ReactionlessOde& ode_;
  long rhs_calls_ = 0, damped_calls_ = 0;
  bool bounded_roots_ = false;
  bool bound_used_ = false;        // a root evaluation returned the bound
  bool singular_reached_ = false;  // an (exact) singular root <= 0
};

}  // namespace rnsim
