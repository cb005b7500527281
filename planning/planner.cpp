#include "planning/planner.hpp"

#include <chrono>
#include <cmath>

#include "engine/error.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"
#include "planning/base_summary.hpp"
#include "planning/options.hpp"

namespace rnsim {

void checkFirstStep(double initial_step, double segment_length, const std::string& field,
                    const std::string& segment_name) {
  if (initial_step < 0.5 * segment_length) return;
  throw InputError(field + ": " + numberText(initial_step) + " s is not below half " + segment_name +
                   " (" + numberText(segment_length) + " s): the first step would skip the motion");
}

ReactionlessOptions PlanConfig::reactionlessOptions() const {
  ReactionlessOptions ro;
  ro.rns.mode = rns;
  ro.rns.coupling = coupling;
  ro.rns.damping_threshold = damping_threshold;
  ro.goal_tol = goal_tol;
  ro.singular_stop = singular_stop;
  ro.quaternion_gain = integrator.projection ? 0.0 : 1.0;
  return ro;
}

void PlanConfig::validate(const Model& m) const {
  if (static_cast<int>(q0.size()) != m.njoints)
    throw InputError("q0: expected " + std::to_string(m.njoints) + " joint values for " + m.source +
                     ", got " + std::to_string(q0.size()));
  if (static_cast<int>(qf.size()) != m.njoints)
    throw InputError("qf: expected " + std::to_string(m.njoints) + " joint values for " + m.source +
                     ", got " + std::to_string(qf.size()));
  // every value against the option table's range (planning/options.hpp)
  checkOptionRanges(planOptions(), *this);
  checkFirstStep(integrator.initial_step, tf, "initial_step", "the segment length tf");
  if (integrator.method == Method::IDA)
    throw InputError("integrator: ida integrates the DAE form of `rnsim simulate` only; the planner "
                     "ODE takes adams, bdf, rk4 or euler");
  if (!base.position.allFinite() || !base.quaternion.allFinite() ||
      std::abs(base.quaternion.norm() - 1.0) > 1e-12)
    throw InputError("base: position must be finite and the quaternion unit");
  for (int j = 0; j < m.njoints; ++j) {
    if (q0[j] < m.lower[j] || q0[j] > m.upper[j])
      throw InputError("q0: " + m.joint_names[j] + " = " + numberText(q0[j]) +
                       " is outside its limits");
    if (qf[j] < m.lower[j] || qf[j] > m.upper[j])
      throw InputError("qf: " + m.joint_names[j] + " = " + numberText(qf[j]) +
                       " is outside its limits");
  }
  // the integrator's own checks (tolerances, step limits, order, solvers) too, so that every
  // option is refused before anything runs, also when the run would stop at its start (at the
  // goal already, an empty null space, a singular start)
  ReactionlessOde ode(m, ReactionlessOptions{});
  ReactionlessProblem problem(ode);
  checkOptions(problem, integrator);
}

int ReactionlessProblem::rhs(double t, const double* y, double* ydot) {
  ++rhs_calls_;
  ode_.rates(t, y, ydot);
  for (int i = 0; i < ode_.size(); ++i)
    if (!std::isfinite(ydot[i])) return 1;  // recoverable: CVODE retries with a smaller step
  return 0;
}

int ReactionlessProblem::roots(double t, const double* y, double* g) {
  ode_.roots(t, y, g);
  return 0;
}

int ReactionlessProblem::project(double, const double* y, double* corr, double, double* err) {
  // unit quaternion: corr moves q onto the sphere; the error loses its radial component
  for (int i = 0; i < size(); ++i) corr[i] = 0.0;
  return projectUnitQuaternion(y + 3, corr + 3, err ? err + 3 : nullptr) ? 0 : -1;
}

bool ReactionlessProblem::jacobianPattern(std::vector<int>& colptr, std::vector<int>& rowind) const {
  // y = [r0 (3), q (4), theta (N)]: r0' and q' depend on q and theta; theta' on theta only
  const int n = size();
  colptr.assign(1, 0);
  rowind.clear();
  for (int c = 0; c < n; ++c) {
    if (c < 3) {
      rowind.push_back(c);  // nothing depends on r0; the diagonal keeps I - gamma J regular
    } else if (c < 7) {
      for (int r = 0; r < 7; ++r) rowind.push_back(r);
    } else {
      for (int r = 0; r < n; ++r) rowind.push_back(r);
    }
    colptr.push_back(static_cast<int>(rowind.size()));
  }
  return true;
}

namespace {

double maxAbsError(const Eigen::Ref<const VecX>& theta, const Eigen::Ref<const VecX>& goal) {
  return (theta - goal).cwiseAbs().maxCoeff();
}

}  // namespace

PlanResult runPlan(const Model& model, const PlanConfig& cfg, PlanSampleSink* sink) {
  cfg.validate(model);
  const auto wall0 = std::chrono::steady_clock::now();
  const int n = model.njoints;
  const ReactionlessOptions ro = cfg.reactionlessOptions();
  ReactionlessOde ode(model, ro);
  ReactionlessProblem problem(ode);

  const VecX goal = Eigen::Map<const VecX>(cfg.qf.data(), n);
  VecX y(ode.size());
  y << cfg.base.position, cfg.base.quaternion, Eigen::Map<const VecX>(cfg.q0.data(), n);
  const Vec3 r_start = cfg.base.position;
  const Vec4 q_start = cfg.base.quaternion;

  PlanResult res;
  ReactionlessSample s = ode.makeSample();  // reused: sampling allocates nothing per sample
  auto record = [&](double t, int event) {
    ode.evaluate(t, y.data(), s);
    ++res.samples;
    if (sink) {
      sink->sample(t, y, s, event);
    } else {
      res.time.push_back(t);
      res.state.push_back(y);
      res.sample.push_back(s);
      res.sample_event.push_back(event);
    }
    detail::addBaseSample(res, y, r_start, q_start, s.linear_momentum, s.angular_momentum);
    res.min_sigma_ratio = std::min(res.min_sigma_ratio, s.sigma_ratio);
    for (int j = 0; j < n; ++j) {
      const double v = model.velocity_limit[j], e = model.effort_limit[j];
      if (v > 0.0 && std::isfinite(v))
        res.max_velocity_ratio = std::max(res.max_velocity_ratio, std::abs(s.joint_velocity[j]) / v);
      if (e > 0.0 && std::isfinite(e))
        res.max_effort_ratio = std::max(res.max_effort_ratio, std::abs(s.joint_torque[j]) / e);
    }
  };
  // |P e| / |e| at the current joint angles (0 when the error lies in the row space)
  auto nullFraction = [&]() {
    const VecX e = goal - y.tail(n);
    if (e.norm() == 0.0 || cfg.rns == RnsMode::None) return 0.0;
    Workspace ws(model);
    RnsWorkspace rws(model, ro.rns);
    forwardKinematics(model, ws, BasePose{}, y.tail(n));
    computeCoupling(model, ws);
    VecX pe(n);
    projectReactionNullSpace(model, ws, rws, e, pe);
    return pe.norm() / e.norm();
  };

  // initial checks: at the goal already, an empty null space, a singular start
  // (the first sample carries the event that ends the run there, as a later event's sample does)
  ode.setSegment(0.0, cfg.tf, y.tail(n), goal);
  {
    double g[ReactionlessOde::kNumRoots];
    ode.roots(0.0, y.data(), g);
    VecX yd(ode.size());
    const RnsReport rep = ode.rates(0.5 * cfg.tf, y.data(), yd.data());
    res.frozen_blocks = rep.frozen_blocks;
    int event = 0;
    if (g[ReactionlessOde::GoalReached] <= 0.0) {
      res.stop_reason = StopReason::GoalReached;
      event = 1 + ReactionlessOde::GoalReached;
    } else if (rep.empty_null_space) {
      res.stop_reason = StopReason::EmptyNullSpace;
    } else if (g[ReactionlessOde::Singular] <= 0.0) {
      res.stop_reason = StopReason::Singular;
      event = 1 + ReactionlessOde::Singular;
    }
    record(0.0, event);
  }

  std::unique_ptr<Integrator> integ;
  if (res.stop_reason == StopReason::None) integ = makeIntegrator(problem, cfg.integrator);
  double t = 0.0;
  long grid = 1;  // next grid sample index: t = grid * sample_dt
  IntegratorStats before;
  for (int k = 0; k < cfg.max_segments && res.stop_reason == StopReason::None; ++k) {
    SegmentRecord seg;
    seg.t_start = t;
    seg.q_start = y.tail(n);
    seg.error_start = maxAbsError(y.tail(n), goal);
    ode.setSegment(t, cfg.tf, y.tail(n), goal);
    integ->reset(t, y.data());
    StopReason event = StopReason::None;
    while (event == StopReason::None) {
      const double tgrid = grid * cfg.sample_dt;
      double tr = t;
      const AdvanceStatus st = integ->advance(tgrid, y.data(), &tr);
      t = tr;
      if (st == AdvanceStatus::ReachedTime) {
        record(t, 0);
        ++grid;
        continue;
      }
      int flags[ReactionlessOde::kNumRoots];
      integ->rootInfo(flags);
      // a grid time within rounding of the event is the same sample
      if (std::abs(tgrid - t) <= 1e-9 * std::max(1.0, t)) ++grid;
      if (flags[ReactionlessOde::GoalReached] != 0) {
        event = StopReason::GoalReached;
        record(t, 1 + ReactionlessOde::GoalReached);
      } else if (flags[ReactionlessOde::Singular] < 0) {
        event = StopReason::Singular;
        record(t, 1 + ReactionlessOde::Singular);
      } else if (flags[ReactionlessOde::JointLimit] < 0) {
        event = StopReason::JointLimit;
        record(t, 1 + ReactionlessOde::JointLimit);
      } else if (flags[ReactionlessOde::SegmentEnd] != 0) {
        event = StopReason::SegmentEnd;
        record(t, 1 + ReactionlessOde::SegmentEnd);
      }
      // a root that turned back (e.g. the sigma ratio rising again) is not an event: go on
    }
    const IntegratorStats now = integ->stats();
    seg.stats = now.since(before);
    before = now;
    seg.t_end = t;
    seg.q_end = y.tail(n);
    seg.error_end = maxAbsError(y.tail(n), goal);
    seg.null_fraction = nullFraction();
    seg.end_event = event;
    res.segments.push_back(seg);
    if (event != StopReason::SegmentEnd) {
      res.stop_reason = event;
    } else if (seg.error_end <= cfg.goal_tol) {
      res.stop_reason = StopReason::GoalReached;
    } else if (std::abs(seg.error_start - seg.error_end) < cfg.stall_tol * seg.error_start) {
      res.stop_reason = StopReason::Stalled;
    }
  }
  if (res.stop_reason == StopReason::None) res.stop_reason = StopReason::MaxSegments;
  if (integ) res.stats = integ->stats();
  res.rhs_evaluations = problem.rhsCalls();
  res.goal_reached = res.stop_reason == StopReason::GoalReached;
  res.goal_error = maxAbsError(y.tail(n), goal);
  res.goal_error_norm = (y.tail(n) - goal).norm();
  res.null_fraction = nullFraction();
  res.final_base_displacement = (y.head<3>() - r_start).norm();
  res.shortest_tf_within_limits =
      cfg.tf * std::max(res.max_velocity_ratio, std::sqrt(res.max_effort_ratio));
  res.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace rnsim
