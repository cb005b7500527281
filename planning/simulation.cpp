#include "planning/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "engine/error.hpp"
#include "engine/reactionless_ode.hpp"
#include "planning/base_summary.hpp"
#include "planning/options.hpp"
#include "planning/planner.hpp"
#include "planning/shooting.hpp"

namespace rnsim {

IntegratorOptions SimulateConfig::automaticIntegrator() const {
  IntegratorOptions o = integrator;
  if (kp == 0.0 && kd == 0.0) {
    o.method = Method::Adams;
    o.nonlinear = NonlinearSolverKind::FixedPoint;
    o.projection = false;
  } else {
    const IntegratorOptions d = defaultIntegrator();
    o.method = d.method;
    o.nonlinear = d.nonlinear;
    o.projection = d.projection;
  }
  return o;
}

const char* toString(ReferenceKind kind) {
  return kind == ReferenceKind::PlanOde ? "plan-ode" : "samples";
}

ReferenceKind parseReferenceKind(const std::string& text) {
  if (text == "plan-ode") return ReferenceKind::PlanOde;
  if (text == "samples") return ReferenceKind::Samples;
  throw InputError("'" + text + "' is not one of plan-ode, samples");
}

double SimulateConfig::automaticRtol(double plan_goal_tol) {
  return std::max(1e-15, std::min(1e-10, 1e-4 * plan_goal_tol));
}

double SimulateConfig::automaticAtol(double rtol) { return std::min(1e-12, 1e-2 * rtol); }

LinearSolverKind SimulateConfig::automaticLinearSolver(int /*joints*/) const {
  return LinearSolverKind::Dense;  // no crossover measured (see the declaration)
}

SimulateConfig SimulateConfig::resolvedFor(const PlannedMotion& plan) const {
  SimulateConfig c = *this;
  if (c.integrator.rtol == 0.0) c.integrator.rtol = automaticRtol(plan.goal_tol);
  if (atolIsAuto(c.integrator.atol)) c.integrator.atol = automaticAtol(c.integrator.rtol);
  if (c.linear_solver_auto) {
    c.integrator.linear_solver = automaticLinearSolver(plan.q.empty() ? 0 : static_cast<int>(plan.q.front().size()));
    c.linear_solver_auto = false;
  }
  return c;
}

void SimulateConfig::validate() const {
  checkOptionRanges(simulateOptions(), *this);  // planning/options.hpp
}

namespace {

// the most steps a fixed-step simulation may take (the planner's bound too)
constexpr double kMaxSimulationFixedSteps = 1e9;

// a SUNDIALS callback's status for its n outputs v: 0, or 1 (recoverable: the integrator retries
// with a smaller step) when any is not finite
int finiteStatus(const double* v, long n) { return Eigen::Map<const VecX>(v, n).allFinite() ? 0 : 1; }

// the integrator-facing problem: the free-floating ODE with quaternion projection
class SimulationProblem : public OdeProblem {
 public:
  SimulationProblem(FreeFloatingOde& ode, bool momentum) : ode_(ode), momentum_(momentum) {}
  int size() const override { return ode_.size(); }
  int rhs(double t, const double* y, double* ydot) override {
    ++calls;
    ode_.rates(t, y, ydot);
    return finiteStatus(ydot, size());
  }
  bool hasProjection() const override { return true; }
  int project(double, const double* y, double* corr, double, double* err) override {
    for (int i = 0; i < size(); ++i) corr[i] = 0.0;
    if (!projectUnitQuaternion(y + 3, corr + 3, err ? err + 3 : nullptr)) return -1;
    if (momentum_) ode_.projectMomentum(y, corr, err);
    return 0;
  }
  // the structured Jacobian (FreeFloatingOde::jacobian): exact kinematic rows, differences of
  // the dynamics alone, far cheaper than CVODE's column-by-column RHS quotients
  bool hasJacobian() const override { return true; }
  int jacobian(double t, const double* y, const double*, double* J) override {
    ++jacobians;
    ode_.jacobian(t, y, J);
    return finiteStatus(J, static_cast<long>(size()) * size());
  }
  // the dense Newton matrix by block elimination (FreeFloatingOde::factorNewtonMatrix)
  bool hasNewtonSolver() const override { return true; }
  int factorNewton(const double* M) override {
    ode_.factorNewtonMatrix(M);
    return 0;
  }
  int solveNewton(double* b) override {
    ode_.solveNewtonMatrix(b);
    return finiteStatus(b, size());
  }
  bool jacobianPattern(std::vector<int>& colptr, std::vector<int>& rowind) const override {
    // y = [r0 (3), q (4), theta (N), v0 (3), w0 (3), theta' (N), x (reference, R)]: the
    // accelerations (rows 7+N .. 12+2N) depend on everything but r0 (the inverse mass matrix
    // couples every joint through the base: no sparsity there); r0' on v0; q' on q and w0;
    // theta' on theta'; the reference's rates x' on x alone (so KLU's block triangular form
    // splits x off)
    const int n = ode_.model().njoints, sz = size(), acc = 7 + n, xs = 13 + 2 * n;
    colptr.assign(1, 0);
    rowind.clear();
    for (int c = 0; c < sz; ++c) {
      if (c >= 3 && c < 7)
        for (int r = 3; r < 7; ++r) rowind.push_back(r);
      if (c >= acc && c < acc + 3)
        for (int r = 0; r < 3; ++r) rowind.push_back(r);
      if (c >= acc + 3 && c < acc + 6)
        for (int r = 3; r < 7; ++r) rowind.push_back(r);
      if (c >= acc + 6 && c < xs)
        rowind.push_back(7 + (c - acc - 6));
      if (c >= 3)
        for (int r = acc; r < xs; ++r) rowind.push_back(r);
      if (c >= xs)
        for (int r = xs; r < sz; ++r) rowind.push_back(r);
      colptr.push_back(static_cast<int>(rowind.size()));
    }
    return true;
  }
  long jacobians = 0;
  long calls = 0;

 private:
  FreeFloatingOde& ode_;
  bool momentum_;
};

// the DAE form for IDA (engine/free_floating_ode.hpp): y' - f = 0 except the base-twist rows,
// which are the momentum constraint (the base twist is algebraic)
class SimulationDae : public DaeProblem {
 public:
  SimulationDae(FreeFloatingOde& ode, bool structured, bool reuse)
      : ode_(ode),
        structured_(structured),
        reuse_(reuse),
        newton_(MatX::Zero(ode.size(), ode.size())),
        saved_J_(structured ? MatX::Zero(ode.size(), ode.size()) : MatX()) {}
  int size() const override { return ode_.size(); }
  int residual(double t, const double* y, const double* yp, double* r) override {
    ++calls;
    ode_.daeResidual(t, y, yp, r);
    return finiteStatus(r, size());
  }
  void componentKinds(double* id) const override {
    const int n = ode_.model().njoints;
    for (int i = 0; i < size(); ++i) id[i] = i >= 7 + n && i < 13 + n ? 0.0 : 1.0;
  }
  int consistentDerivative(double t, const double* y, double* yp) override {
    ode_.rates(t, y, yp);
    return 0;
  }
  // the structured Jacobian (FreeFloatingOde::daeJacobian) instead of IDA's difference quotients
  bool hasJacobian() const override { return structured_; }
  int jacobian(double t, double cj, const double* y, const double* yp, const double* r, double* J) override {
    return newtonJacobian(t, cj, y, yp, r, J, false);
  }
  // CVODE's reuse for IDA (DaeProblem::newtonJacobian): when the last matrix may serve, only its
  // cj I in the differential rows moves (the momentum rows have no cj); 224 joints: a copy of
  // 4 MB instead of an 18 ms Jacobian
  int newtonJacobian(double t, double cj, const double* y, const double*, const double*, double* J,
                     bool may_reuse) override {
    const int sz = size(), mr = 7 + ode_.model().njoints;
    Eigen::Map<MatX> m(J, sz, sz);
    if (may_reuse && reuse_ && saved_) {
      m = saved_J_;
      for (int i = 0; i < sz; ++i)
        if (i < mr || i >= mr + 6) m(i, i) += cj - saved_cj_;
      return 0;
    }
    ++jacobians;
    ode_.daeJacobian(t, y, cj, J);
    const int status = finiteStatus(J, static_cast<long>(sz) * sz);
    saved_J_ = m;
    saved_cj_ = cj;
    saved_ = status == 0;
    return status;
  }
  // J / cj has the block structure of the ODE's I - gamma J (gamma = 1 / cj; the momentum rows
  // sit in the dynamic block D, which the Schur complement takes whole): the same elimination
  bool hasNewtonSolver() const override { return structured_; }
  int factorNewton(const double* J, double cj) override {
    cj_ = cj;
    newton_ = Eigen::Map<const MatX>(J, size(), size()) / cj;
    ode_.factorNewtonMatrix(newton_.data());
    return 0;
  }
  int solveNewton(double* b) override {
    Eigen::Map<VecX> z(b, size());
    z /= cj_;
    ode_.solveNewtonMatrix(b);
    return finiteStatus(b, size());
  }
  long jacobians = 0;
  long calls = 0;

 private:
  FreeFloatingOde& ode_;
  bool structured_, reuse_;
  MatX newton_;  // J / cj, factored
  double cj_ = 1.0;
  MatX saved_J_;  // the last fresh daeJacobian, for its cj
  double saved_cj_ = 0.0;
  bool saved_ = false;
};

}  // namespace

namespace {

// the unprojected law of a least-reaction finish: theta' = zeta', no limit term
ReactionlessOptions finishLaw(ReactionlessOptions law) {
  law.rns.mode = RnsMode::None;
  law.limit_gain = 0.0;
  return law;
}

// the plan's law segment by segment: the reactionless one (the shooting's drive, or RNS's
// toward the goal from theta), and the unprojected one for a least-reaction finish
class SegmentLawReference : public JointReference {
 public:
  SegmentLawReference(const Model& model, const ReactionlessOptions& law)
      : planned_(model, law), finish_(model, finishLaw(law)), active_(&planned_) {}
  int numStates() const override { return planned_.numStates(); }
  void evaluate(double t, const double* x, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd, Eigen::Ref<VecX> qdd) override {
    active_->evaluate(t, x, q, qd, qdd);
  }
  /// Starts segment k of plan at t_start from the reference's joint angles theta.
  void start(const PlannedMotion& plan, std::size_t k, double t_start, const Eigen::Ref<const VecX>& theta) {
    if (plan.line_segment >= 0 && k == static_cast<std::size_t>(plan.line_segment)) {
      active_ = &planned_;
      planned_.setSegmentLine(t_start, plan.tf, line_targets_, plan.line);
      return;
    }
    if (plan.finish_segment >= 0 && k == static_cast<std::size_t>(plan.finish_segment)) {
      active_ = &finish_;
      if (plan.finish_coefficients.size() > 0)
        finish_.setSegmentModes(t_start, plan.finishLength(), plan.finish_coefficients, plan.goal);
      else
        finish_.setSegment(t_start, plan.finishLength(), theta, plan.goal);
      return;
    }
    active_ = &planned_;
    if (k < plan.segment_coefficients.size() && plan.segment_coefficients[k].size() > 0)
      planned_.setSegmentModes(t_start, plan.tf, plan.segment_coefficients[k], plan.goal);
    else
      planned_.setSegment(t_start, plan.tf, theta, plan.goal);
  }

 private:
  PlannerReference planned_, finish_;
  PlannerReference* active_;

 public:
  std::vector<LineTarget> line_targets_;  ///< the line segment's (plan.line_segment)
};

}  // namespace

PlannedMotion plannedMotionOf(const PlanConfig& config, const PlanResult& r, const std::string& source) {
  const std::size_t T = r.time.size();
  if (T == 0 || r.state.size() != T || r.sample.size() != T || r.segments.empty())
    throw InputError(source + ": the plan kept no samples or ran no segment: nothing to simulate");
  PlannedMotion p;
  p.source = source;
  p.time = r.time;
  const int n = static_cast<int>(r.state.front().size()) - 7;
  p.q.reserve(T);
  p.qd.reserve(T);
  p.qdd.reserve(T);
  for (std::size_t i = 0; i < T; ++i) {
    p.q.emplace_back(r.state[i].tail(n));
    p.qd.emplace_back(r.sample[i].joint_velocity);
    p.qdd.emplace_back(r.sample[i].joint_acceleration);
  }
  p.base0.position = r.state.front().head<3>();
  p.base0.quaternion = r.state.front().segment<4>(3).normalized();
  p.twist0 << r.sample.front().base_linear_velocity, r.sample.front().base_angular_velocity;
  p.goal_tol = config.goalTolerance();
  // the law as simulate reads it from a plan file's /config (experiments/simulate.cpp)
  p.planner.rns.mode = config.rns;
  p.planner.rns.coupling = config.coupling;
  p.planner.rns.damping_threshold = config.damping_threshold;
  p.planner.limit_gain = config.limit_gain;
  p.planner.limit_band = config.limit_band;
  p.arms = config.arms;
  p.tf = r.tf;
  p.goal = Eigen::Map<const VecX>(config.qf.data(), static_cast<Eigen::Index>(config.qf.size()));
  if (r.method == PlanMethod::Shooting) {
    p.segment_coefficients.assign(static_cast<std::size_t>(r.shooting.rns_segments), MatX());
    p.segment_coefficients.insert(p.segment_coefficients.end(), r.shooting.segment_coefficients.begin(),
                                  r.shooting.segment_coefficients.end());
  }
  if (r.reaction.applied) {
    p.finish_segment = static_cast<int>(r.segments.size()) - 1;
    p.finish_coefficients = r.reaction.finish_coefficients;
    p.finish_tf = r.reaction.finish_tf;
  }
  if (r.method == PlanMethod::Shooting && r.shooting.line_segments > 0) {
    // the line first, then the shooting's drives (none when the line reached the goal)
    p.line_segment = 0;
    p.segment_coefficients.insert(p.segment_coefficients.begin(), MatX());
    p.ee_goals = config.ee_goals;
    p.ee_frame = config.ee_frame;
    p.line.gain = kLineGain;
    p.line.damping = config.line_damping;
    p.line.ee_tol = config.ee_tol;
  }
  for (const SegmentRecord& s : r.segments) {
    p.segment_start.push_back(s.t_start);
    p.segment_end.push_back(s.t_end);
  }
  p.has_planner = true;
  return p;
}

std::vector<double> initialJointOffset(const Model& m, const SimulateConfig& cfg) {
  if (cfg.initial_joint_offset.empty()) return {};
  const std::vector<double> offset = jointValuesFor(m, cfg.initial_joint_offset, "q0_offset", true);
  for (int j = 0; j < m.njoints; ++j) {
    const int l = m.mimic_leader[j];
    if (l < 0) continue;
    const double want = mimicValue(m, j, offset, /*change=*/true);
    if (offItsLeader(m, j, offset, /*change=*/true))
      throw InputError("q0_offset: joint '" + m.joint_names[j] + "' mimics '" + m.joint_names[l] + "' (its offset = " +
                       exactNumberText(m.mimic_multiplier[j]) + " x the offset of '" + m.joint_names[l] + "' = " +
                       mimicMismatchText(want, offset[j]) + "; or give only the joints that mimic none");
  }
  return offset;
}

SimulateResult runSimulation(const Model& shared, const PlannedMotion& plan, const SimulateConfig& given,
                             SimulationSampleSink* sink) {
  const auto wall0 = std::chrono::steady_clock::now();
  // a copy made on the simulating thread, as runPlan's (planning/planner.cpp: the caller's Model
  // may share cache lines with memory another thread writes)
  const Model model(shared);
  const int n = model.njoints;
  given.validate();
  const SimulateConfig cfg = given.resolvedFor(plan);
  const std::vector<double> offset = initialJointOffset(model, cfg);
  // the torque-level dynamics need a positive definite mass matrix: refused up front, not as a
  // failed factorisation in the first step
  const std::vector<int> no_inertia = jointsMovingNoInertia(model);
  if (!no_inertia.empty())
    throw InputError(model.source + ": joint '" + model.joint_names[no_inertia.front()] +
                     "' moves no mass or inertia: the torque-level simulation needs every joint to "
                     "carry inertia (the mass matrix is singular)");
  if (plan.q.empty() || static_cast<int>(plan.q.front().size()) != n)
    throw InputError(plan.source + ": joint_position has " +
                     std::to_string(plan.q.empty() ? 0 : plan.q.front().size()) +
                     " columns, the model " + std::to_string(n) + " joints");
  // the plan's own consistency (a file reader checks it too; a library caller may not have)
  const std::size_t T = plan.time.size();
  if (T < 2 || plan.q.size() != T || plan.qd.size() != T || plan.qdd.size() != T)
    throw InputError(plan.source + ": needs at least two samples, with positions, rates and accelerations for each");
  for (std::size_t i = 0; i < T; ++i)
    if (plan.qd[i].size() != n || plan.qdd[i].size() != n || plan.q[i].size() != n)
      throw InputError(plan.source + ": sample " + std::to_string(i) + " does not have " + std::to_string(n) + " joints");
  for (std::size_t i = 0; i < T; ++i)
    if (!std::isfinite(plan.time[i]) || (i > 0 && plan.time[i] < plan.time[i - 1]))
      throw InputError(plan.source + ": sample " + std::to_string(i) + " is at t = " + numberText(plan.time[i]) +
                       ": sample times must be finite and must not decrease");
  const double span = plan.time.back() - plan.time.front();
  if (!(span > 0.0))
    throw InputError(plan.source + ": every sample is at t = " + numberText(plan.time.front()) +
                     ": the plan spans no time, so there is no motion to simulate");
  // a fixed-step method's work is bounded before it starts, as the planner's
  if ((cfg.integrator.method == Method::RK4 || cfg.integrator.method == Method::Euler) &&
      span / cfg.integrator.dt > kMaxSimulationFixedSteps)
    throw InputError("dt: the simulation would take " + numberText(span / cfg.integrator.dt) + " fixed steps (the plan's " +
                     numberText(span) + " s / dt " + numberText(cfg.integrator.dt) + " s), above " +
                     numberText(kMaxSimulationFixedSteps) + ": raise dt or use adams, bdf or ida");
  const bool ode_reference = cfg.reference == ReferenceKind::PlanOde;
  if (ode_reference && plan.has_planner &&
      (plan.goal.size() != n || plan.segment_start.empty() ||
       plan.segment_start.size() != plan.segment_end.size() || !(plan.tf > 0.0) ||
       plan.finish_segment >= static_cast<int>(plan.segment_start.size()) || !(plan.finish_tf >= 0.0) ||
       (plan.finish_coefficients.size() > 0 && plan.finish_coefficients.rows() != n)))
    throw InputError(plan.source + ": the planner set-up is inconsistent (goal size, segment times, tf)");
  if (ode_reference && !plan.has_planner)
    throw InputError(plan.source + ": no planner set-up (/config rns, coupling, tf, qf and /segments) "
                     "for --reference plan-ode; use --reference samples");
  // as for the planner: a first step over a whole segment would skip the motion
  checkFirstStep(cfg.integrator.initial_step,
                 ode_reference ? (plan.finish_segment >= 0 ? std::min(plan.tf, plan.finishLength()) : plan.tf)
                               : plan.time.back() - plan.time.front(),
                 "initial_step",
                 "the plan's segment length");
  SampledReference sampled(JointTrajectory(plan.time, plan.q, plan.qd, plan.qdd));
  ReactionlessOptions law = plan.planner;
  if (!plan.arms.empty()) {
    PlanConfig arms;
    arms.arms = plan.arms;
    law.rns.blocks = arms.reactionlessOptions(model).rns.blocks;
  }
  SegmentLawReference planned(model, law);
  if (ode_reference && plan.line_segment >= 0) {
    if (plan.line_segment != 0 || plan.ee_goals.empty() || !plan.has_planner)
      throw InputError(plan.source + ": the straight-line segment must be the first, with its Cartesian goals");
    planned.line_targets_ = lineTargets(model, plan.ee_goals, plan.ee_frame, plan.base0, plan.q.front());
  }
  JointReference& ref = ode_reference ? static_cast<JointReference&>(planned) : sampled;
  TrackingOptions to;
  to.kp = cfg.kp;
  to.kd = cfg.kd;
  to.feedforward = cfg.feedforward;
  to.quaternion_gain = cfg.integrator.projection ? 0.0 : 1.0;
  FreeFloatingOde ode(model, ref, to);
  SimulationProblem problem(ode, cfg.momentum_projection && cfg.integrator.projection);
  const bool use_dae = cfg.integrator.method == Method::IDA;
  SimulationDae dae(ode, use_dae && cfg.dae_jacobian, cfg.dae_jacobian_reuse);  // (a saved Jacobian only for IDA)
  VecX y(ode.size()), ydot(ode.size());
  y.head(13 + 2 * n) << plan.base0.position, plan.base0.quaternion, plan.q.front(), plan.twist0,
      plan.qd.front();
  if (ode_reference) y.tail(n) = plan.q.front();  // the reference's own joint angles
  if (!offset.empty()) y.segment(7, n) += Eigen::Map<const VecX>(offset.data(), n);
  SimulateResult res;
  const Vec3 r_start = plan.base0.position;
  const Mat3 R_start = detail::startRotation(plan.base0.quaternion);
  FreeFloatingSample s = ode.makeSample();  // reused: sampling allocates nothing per sample
  VecX accel(6 + n);
  auto record = [&](double t) {
    ode.evaluate(t, y.data(), s);
    ode.rates(t, y.data(), ydot.data());
    accel = ydot.segment(7 + n, 6 + n);  // [v0'; w0'; theta''], not the reference's rates
    if (res.samples++ == 0) res.t_start = t;
    res.t_end = t;
    if (sink) {
      sink->sample(t, y, accel, s);
    } else {
      res.time.push_back(t);
      res.state.push_back(y);
      res.accel.push_back(accel);
      res.sample.push_back(s);
    }
    detail::addBaseSample(res, y, r_start, R_start, s.linear_momentum, s.angular_momentum);
    res.max_tracking_error = std::max(res.max_tracking_error, s.tracking_error.cwiseAbs().maxCoeff());
    res.max_joint_torque = std::max(res.max_joint_torque, s.joint_torque.cwiseAbs().maxCoeff());
    for (int j = 0; j < std::min(n, static_cast<int>(model.effort_limit.size())); ++j) {
      const double e = model.effort_limit[static_cast<std::size_t>(j)];
      if (e > 0.0 && std::isfinite(e))
        res.max_effort_limit_ratio = std::max(res.max_effort_limit_ratio, std::abs(s.joint_torque[j]) / e);
    }
    res.kinetic_energy_max = std::max(res.kinetic_energy_max, s.kinetic_energy);
  };
  double t = plan.time.front();
  // segments: one for a sampled reference; the plan's own for the ODE reference, restarting the
  // integrator at each switch (the quartic profile restarts there, with a kink in its jerk)
  std::vector<double> seg_start = {plan.time.front()}, seg_end = {plan.time.back()};
  if (ode_reference) {
    seg_start = plan.segment_start;
    seg_end = plan.segment_end;
    planned.start(plan, 0, seg_start[0], y.tail(n));
  }
  ode.setMomentumReference(y.data());
  record(t);
  std::unique_ptr<Integrator> integ =
      use_dae ? makeIntegrator(dae, cfg.integrator) : makeIntegrator(problem, cfg.integrator);
  std::size_t i = 1;
  for (std::size_t k = 0; k < seg_start.size(); ++k) {
    if (k > 0 && ode_reference) planned.start(plan, k, seg_start[k], y.tail(n));
    integ->reset(t, y.data());
    integ->setStopTime(seg_end[k]);
    for (; i < plan.time.size() && plan.time[i] <= seg_end[k] + 1e-12 * std::max(1.0, seg_end[k]); ++i) {
      if (plan.time[i] - t <= 1e-12 * std::max(1.0, std::abs(t))) continue;  // an event sampled twice
      double tr = t;
      integ->advance(std::min(plan.time[i], seg_end[k]), y.data(), &tr);
      t = tr;
      record(t);
    }
  }
  res.stats = integ->stats();
  res.rhs_evaluations = use_dae ? dae.calls : problem.calls;
  res.goal_error = (y.segment(7, n) - plan.q.back()).cwiseAbs().maxCoeff();
  res.goal_reached = res.goal_error <= plan.goal_tol;
  res.final_base_displacement = (y.head<3>() - r_start).norm();
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace rnsim
