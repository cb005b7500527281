// bench_accuracy: work-precision of the integrators on the two problems rnsim integrates
// (issue: accuracy sweep), on the paper model (models/paper_dual6dof.urdf) and on
// models/kuka7_base.urdf.
//
//  (a) planner: the kinematic reactionless ODE (docs/conventions.md, "The planner ODE"), one RNS
//      segment (max_segments = 1, tf = 10 s), sampled every 0.01 s. Per point:
//        attitude_state   PlanResult::max_attitude_deviation, from the integrated quaternion
//                         (rounding level by construction: w0 is computed from projected rates);
//        attitude_replay  the written joint path replayed independently (tests/support/replay:
//                         cubic Hermite joint path, RK4 base pose, base twist from momentum
//                         summed over bodies), max angle between replayed and written attitude;
//        final_error      max-abs of the final joint angles against a reference run (Adams,
//                         rtol 1e-13, atol 1e-15, nonlinear convergence coefficient 0.1).
//                         One segment does not reach the goal by design, so the end point of
//                         the reference stands in for the goal.
//  (b) simulation: the torque-level free-floating dynamics (engine/free_floating_ode.hpp) driven
//      by the feedforward torques of the reference plan (kp = kd = 0), read back from an HDF5
//      plan file. Per point: attitude_state = SimulateResult::max_attitude_deviation, final_error
//      = SimulateResult::goal_error (against the plan's final joint angles).
//
// Integrators: CVODE BDF (Newton, dense, quaternion projection) and Adams (fixed-point, with
// rnsim's default nonlinear convergence coefficient 1 and with CVODE's 0.1) at
// rtol = 1e-4 .. 1e-13, atol = 1e-2 rtol; RK4 and explicit Euler at dt = 1e-1 .. 1e-4 s; for (b)
// also IDA on the DAE form (momentum conservation as an algebraic equation), same tolerances. Every
// point records RHS evaluations, steps and wall time (median of 3 runs, 1 run above 1 s).
//
// Writes OUT_DIR/accuracy.h5 and OUT_DIR/accuracy.md (also printed), then runs
// scripts/plot_accuracy.py OUT_DIR (work_precision.png) if /usr/bin/python3 has h5py.
//
// usage: bench_accuracy [OUT_DIR]      (default out/accuracy/)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "engine/error.hpp"
#include "engine/kinematics.hpp"
#include "engine/urdf.hpp"
#include "experiments/io/h5.hpp"
#include "experiments/plan_config.hpp"
#include "experiments/plan_output.hpp"
#include "planning/planner.hpp"
#include "experiments/simulate.hpp"
#include "tests/support/problems.hpp"
#include "tests/support/replay.hpp"
#include "bench/bench_stats.hpp"

using namespace rnsim;
using Clock = std::chrono::steady_clock;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::vector<double> kRtols = {1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13};
const std::vector<double> kSteps = {1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4};
const double kRepeatBelow = 1.0;      // s: points cheaper than this are run 3 times (median)
const double kSkipAbove = 10.0;       // s: fixed-step simulation points predicted above this are skipped
const double kReachGoal = 1e-10;      // rad: the attitude of the second goal check (replay / simulated)
const double kAttitudeGoal = 1e-12;   // rad: the torque-level goal at rtol 1e-12
const double kRounding = 1e-16;       // rad per step: the rounding floor of the attitude

struct MethodSpec {
  std::string key;    // HDF5 group name
  std::string label;  // table text
  Method method;
  bool cvode;
  double coef = 0.0;  // nonlinear convergence coefficient (0: rnsim's automatic choice)
  bool simulation_only = false;  // IDA: the DAE form of the torque-level simulation only
};

// Adams runs twice: with rnsim's automatic coefficient (1, PECE-like, the default) and with
// CVODE's own 0.1, the evidence for that default
const std::vector<MethodSpec> kMethods = {
    {"bdf", "CVODE BDF, Newton, dense, projection", Method::BDF, true},
    {"adams", "CVODE Adams, fixed-point (coefficient 1, default)", Method::Adams, true},
    {"adams_coef01", "CVODE Adams, fixed-point, coefficient 0.1", Method::Adams, true, 0.1},
    {"rk4", "RK4", Method::RK4, false},
    {"euler", "explicit Euler", Method::Euler, false},
    {"ida", "IDA, DAE form (momentum constraint), dense Newton", Method::IDA, true, 0.0, true},
};

std::size_t methodIndex(const std::string& key) {
  for (std::size_t k = 0; k < kMethods.size(); ++k)
    if (kMethods[k].key == key) return k;
  std::abort();
}

// one point of a sweep
struct Point {
  double tol = 0.0;  // rtol (CVODE) or dt (fixed step)
  double attitude_state = kNaN, attitude_replay = kNaN, final_error = kNaN;
  double momentum = kNaN;  // simulation: max |L| about the CoM over the samples, kg m^2/s
  long rhs = 0, steps = 0;
  double wall = kNaN;  // s, median of `runs`, output at every sample included
  int runs = 0;
  double wall_no_output = kNaN;  // s, the same problem sampled only at 0 and tf (planner only)
  long rhs_no_output = 0;        // its RHS evaluations (CVODE: the first step differs, see below)
  bool reference = false;        // the reference run itself (final_error 0 by definition)
  std::string status = "ok";  // ok, or why the point has no result
};

// the cheapest point found that brings a measure to kReachGoal, by bisection
struct Reach {
  bool found = false;
  double tol = kNaN, value = kNaN;  // rtol or dt; the measure there
  long rhs = 0;
  int runs = 0;                     // bisection runs made
  std::string note;                 // why nothing was found, if so
};

// what one run at a tolerance gives the search
struct ReachRun {
  double attitude = kNaN, final_error = kNaN;
  long rhs = 0;
};

// the two readings of "reaching 1e-10 rad": the attitude measure, and the final joint error
enum class ReachMeasure { Attitude, FinalError };

struct Sweep {
  std::string model, problem;  // e.g. paper_dual6dof, planner
  std::vector<std::vector<Point>> points;  // per method (kMethods order)
  std::vector<Reach> reach;                // attitude to 1e-10 rad, per method (Euler not searched)
  std::vector<Reach> reach_final;          // final joint error to 1e-10 rad, per method
  Point bdf_free_momentum;                 // simulation: BDF at rtol 1e-12 without momentum projection
  std::vector<std::string> notes;
  // the attitude measure of the goal checks: the independent replay for the planner, the
  // simulated base for the simulation
  double measure(const Point& p) const { return problem == "planner" ? p.attitude_replay : p.attitude_state; }
  double measure(const Point& p, ReachMeasure m) const {
    return m == ReachMeasure::Attitude ? measure(p) : p.final_error;
  }
};

// RHS evaluations needed to reach `goal`: the ladder brackets the first crossing (loosest point
// at or below the goal and the point before it), then `iterations` bisections in log(tol) narrow
// it; the cheapest point at or below the goal wins. `run` gives the measure and RHS count at a
// tolerance or step.
Reach cheapestToReach(const Sweep& s, std::size_t k, double goal, ReachMeasure which,
                      const std::function<ReachRun(double)>& run, int iterations = 6) {
  Reach r;
  const std::vector<Point>& pts = s.points[k];
  std::size_t i = 0;
  while (i < pts.size() && !(s.measure(pts[i], which) <= goal)) ++i;
  if (i == pts.size()) {
    r.note = "no point of the ladder reaches it";
    return r;
  }
  r.found = true;
  r.tol = pts[i].tol;
  r.value = s.measure(pts[i], which);
  r.rhs = pts[i].rhs;
  if (i == 0) {
    r.note = "the loosest point of the ladder already reaches it";
    return r;
  }
  double lo = pts[i - 1].tol, hi = pts[i].tol;  // lo misses, hi reaches
  for (int it = 0; it < iterations; ++it) {
    const double mid = std::sqrt(lo * hi);
    const ReachRun x = run(mid);
    const double v = which == ReachMeasure::Attitude ? x.attitude : x.final_error;
    ++r.runs;
    if (v <= goal) {
      hi = mid;
      if (x.rhs < r.rhs) {
        r.tol = mid;
        r.value = v;
        r.rhs = x.rhs;
      }
    } else {
      lo = mid;
    }
  }
  return r;
}

IntegratorOptions optionsFor(const MethodSpec& m, double tol) {
  IntegratorOptions o;
  o.method = m.method;
  if (m.cvode) {
    o.rtol = tol;
    o.atol = 1e-2 * tol;
  } else {
    o.dt = tol;
  }
  o.nonlinear = m.method == Method::BDF || m.method == Method::IDA ? NonlinearSolverKind::Newton
                                                                    : NonlinearSolverKind::FixedPoint;
  o.linear_solver = LinearSolverKind::Dense;
  o.projection = m.method == Method::BDF;
  o.nonlinear_convergence_coef = m.coef;
  return o;
}

using rnsim::bench::median;

// runs fn once, and twice more when it took less than kRepeatBelow; returns the median wall time
template <class Fn>
double timed(Fn&& fn, int* runs) {
  std::vector<double> w;
  for (int k = 0; k < 3; ++k) {
    const auto t0 = Clock::now();
    fn();
    w.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    if (w.front() > kRepeatBelow) break;
  }
  *runs = static_cast<int>(w.size());
  return median(w);
}

// base twist [v0; w0] with zero momentum, from momentum summed over bodies (velocity propagation,
// not the composite-rigid-body code of the planner), as in tests/invariants/reactionless_plan_test
test::BaseTwistFn sumOverBodiesTwist(const Model& model, Workspace& ws) {
  return [&model, &ws](const BasePose& b, const VecX& th, const VecX& thd) {
    return test::zeroMomentumTwistBySum(model, ws, b, th, thd);
  };
}

// max angle between the replayed and the written base attitude of a sampled plan
double replayAttitude(const Model& model, const PlanResult& r) {
  std::vector<VecX> q, qd;
  std::vector<BasePose> pose;
  for (std::size_t i = 0; i < r.time.size(); ++i) {
    q.push_back(r.state[i].tail(model.njoints));
    qd.push_back(r.sample[i].joint_velocity);
    pose.push_back(BasePose{r.state[i].head<3>(), r.state[i].segment<4>(3)});
  }
  Workspace ws(model);
  return test::replayBase(r.time, q, qd, pose, sumOverBodiesTwist(model, ws)).attitude;
}

// the same for a simulation: the simulated joint path replayed under zero momentum, against the
// simulated base. Small: the simulated base turns as momentum conservation dictates for the
// simulated joints (whatever their drift from the plan)
double replayAttitude(const Model& model, const SimulateResult& r) {
  const int n = model.njoints;
  std::vector<VecX> q, qd;
  std::vector<BasePose> pose;
  for (const VecX& y : r.state) {  // [r0, q0, theta, v0, w0, theta', reference states]
    q.push_back(y.segment(7, n));
    qd.push_back(y.segment(13 + n, n));
    pose.push_back(BasePose{y.head<3>(), y.segment<4>(3).normalized()});
  }
  Workspace ws(model);
  return test::replayBase(r.time, q, qd, pose, sumOverBodiesTwist(model, ws)).attitude;
}

std::string sci(double v, int digits = 1) {
  if (std::isnan(v)) return "–";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*e", digits, v);
  return buf;
}

std::string tolText(const MethodSpec& m, double tol) {
  char buf[32];
  std::snprintf(buf, sizeof buf, m.cvode ? "rtol %.0e" : "dt %.0e s", tol);
  return buf;
}

// ---- (a) the planner sweep ----
Sweep plannerSweep(const std::string& name, const Model& model, const PlanConfig& base,
                   const PlanResult& reference) {
  Sweep s{name, "planner", {}, {}, {}, {}, {}};
  const int n = model.njoints;
  const VecX qref = reference.state.back().tail(n);
  double worst_rhs_change = 0.0;  // relative, between the runs with and without output
  for (const MethodSpec& m : kMethods) {
    s.points.emplace_back();
    if (m.simulation_only) continue;  // no points: not a planner method
    for (double tol : m.cvode ? kRtols : kSteps) {
      Point p;
      p.tol = tol;
      PlanConfig cfg = base;
      cfg.integrator = optionsFor(m, tol);
      PlanResult r;
      try {
        p.wall = timed([&] { r = runPlan(model, cfg); }, &p.runs);
      } catch (const Error& e) {
        p.status = std::string("failed: ") + e.what();
        s.points.back().push_back(p);
        continue;
      }
      if (r.stop_reason != StopReason::MaxSegments) p.status = std::string("stopped: ") + toString(r.stop_reason);
      p.attitude_state = r.max_attitude_deviation;
      p.attitude_replay = replayAttitude(model, r);
      p.final_error = (r.state.back().tail(n) - qref).cwiseAbs().maxCoeff();
      p.rhs = r.rhs_evaluations;
      p.steps = r.stats.steps;
      p.reference = m.key == "adams_coef01" && tol == 1e-13;
      // the integration alone, output only at 0 and tf. The fixed-step methods take the same
      // steps; CVODE's first-step estimate depends on the first output time (0.01 s or tf), so
      // its step sequence differs slightly (identical when initial_step is set, checked)
      PlanConfig quiet = cfg;
      quiet.sample_dt = cfg.tf;
      PlanResult rq;
      int runs = 0;
      p.wall_no_output = timed([&] { rq = runPlan(model, quiet); }, &runs);
      p.rhs_no_output = rq.rhs_evaluations;
      worst_rhs_change = std::max(worst_rhs_change,
                                  std::abs(double(rq.rhs_evaluations - r.rhs_evaluations)) / double(r.rhs_evaluations));
      s.points.back().push_back(p);
    }
  }
  char buf[300];
  std::snprintf(buf, sizeof buf,
                "\"wall ms, no output\" is the same plan sampled only at 0 and tf. CVODE's first-step estimate "
                "depends on the first output time, so its RHS count there differs by up to %.0f %% "
                "(HDF5: rhs_evaluations_no_output).", 100.0 * worst_rhs_change);
  s.notes.push_back(buf);
  return s;
}

// ---- (b) the torque-level simulation sweep ----
Sweep simulationSweep(const std::string& name, const Model& model, const PlanFile& plan) {
  Sweep s{name, "simulation", {}, {}, {}, {}, {}};
  double slowest = 0.0;  // s, the slowest fixed-step point
  for (const MethodSpec& m : kMethods) {
    s.points.emplace_back();
    double last_wall = 0.0, last_dt = 0.0;
    for (double tol : m.cvode ? kRtols : kSteps) {
      Point p;
      p.tol = tol;
      // a fixed-step run costs about 1/dt: skip it when the last one predicts more than kSkipAbove
      if (!m.cvode && last_dt > 0.0 && last_wall * last_dt / tol > kSkipAbove) {
        p.status = "skipped";
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "%s at dt = %.0e s skipped: predicted %.0f s from %.1f s at dt = %.0e s",
                      m.label.c_str(), tol, last_wall * last_dt / tol, last_wall, last_dt);
        s.notes.push_back(buf);
        s.points.back().push_back(p);
        continue;
      }
      SimulateConfig cfg;
      cfg.kp = cfg.kd = 0.0;
      cfg.feedforward = true;
      cfg.integrator = optionsFor(m, tol);
      SimulateResult r;
      try {
        p.wall = timed([&] { r = runSimulation(model, plan, cfg); }, &p.runs);
      } catch (const Error& e) {
        p.status = std::string("failed: ") + e.what();
        s.points.back().push_back(p);
        continue;
      }
      last_wall = p.wall;
      last_dt = tol;
      if (!m.cvode) slowest = std::max(slowest, p.wall);
      p.attitude_state = r.max_attitude_deviation;
      p.attitude_replay = replayAttitude(model, r);
      p.final_error = r.goal_error;
      p.momentum = r.max_angular_momentum;
      p.rhs = r.rhs_evaluations;
      p.steps = r.stats.steps;
      s.points.back().push_back(p);
    }
  }
  if (s.notes.empty()) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "no fixed-step point was predicted above %.0f s, so none was skipped "
                  "(the slowest took %.1f s).", kSkipAbove, slowest);
    s.notes.push_back(buf);
  }
  return s;
}

// ---- output: markdown ----
std::string markdown(const Sweep& s) {
  std::ostringstream md;
  const bool plan = s.problem == "planner";
  md << "### " << s.model << ", " << (plan ? "(a) planner ODE" : "(b) torque-level simulation") << "\n\n";
  if (plan) {
    md << "| method | rtol / dt | attitude, replay (rad) | attitude, state (rad) | final error vs reference (rad) | RHS evals | steps | wall ms | wall ms, no output | runs |\n";
  } else {
    md << "| method | rtol / dt | attitude, simulated (rad) | simulated joints replayed vs simulated base (rad) | goal error vs plan (rad) | max abs L (kg m^2/s) | RHS evals | steps | wall ms | runs |\n";
  }
  md << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t k = 0; k < kMethods.size(); ++k)
    for (const Point& p : s.points[k]) {
      md << "| " << kMethods[k].label << " | " << tolText(kMethods[k], p.tol) << " | ";
      if (p.status == "skipped" || p.status.rfind("failed", 0) == 0) {
        md << p.status << " | | | | | | | |\n";
        continue;
      }
      if (plan) md << sci(p.attitude_replay) << " | ";
      md << sci(p.attitude_state) << " | ";
      if (!plan) md << sci(p.attitude_replay) << " | ";
      md << (p.reference ? "0 (the reference)" : sci(p.final_error)) << " | ";
      if (!plan) md << sci(p.momentum) << " | ";
      md << p.rhs << " | " << p.steps << " | ";
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.3g", 1e3 * p.wall);
      md << buf << " | ";
      if (plan) {
        std::snprintf(buf, sizeof buf, "%.3g", 1e3 * p.wall_no_output);
        md << buf << " | ";
      }
      md << p.runs << (p.status == "ok" ? "" : " (" + p.status + ")") << " |\n";
    }
  md << "\n";
  // the floor of each method: its smallest attitude deviation and where; and whether it reaches
  // the rounding floor, taken as 1e-16 rad per step (the loosest point at or below it)
  md << "Floors (smallest " << (plan ? "replay" : "simulated")
     << " attitude deviation) and the rounding floor, 1e-16 rad x steps:";
  for (std::size_t k = 0; k < kMethods.size(); ++k) {
    if (s.points[k].empty()) continue;
    const Point* best = nullptr;
    const Point* at_floor = nullptr;
    for (const Point& p : s.points[k]) {
      const double v = s.measure(p);
      if (std::isnan(v)) continue;
      if (!best || v < s.measure(*best)) best = &p;
      if (!at_floor && v <= kRounding * double(p.steps)) at_floor = &p;
    }
    md << "\n* " << kMethods[k].label << ": ";
    if (!best) {
      md << "no result";
      continue;
    }
    md << "smallest " << sci(s.measure(*best)) << " rad at " << tolText(kMethods[k], best->tol) << "; ";
    if (at_floor) {
      md << "at the rounding floor from " << tolText(kMethods[k], at_floor->tol) << " on ("
         << sci(s.measure(*at_floor)) << " rad <= 1e-16 x " << at_floor->steps << " steps)";
    } else {
      char ratio[32];
      std::snprintf(ratio, sizeof ratio, "%.3g", s.measure(*best) / (kRounding * double(best->steps)));
      md << "does not reach it: " << ratio << " x (1e-16 x " << best->steps << " steps) at its best point";
    }
  }
  md << "\n";
  for (const std::string& note : s.notes) md << "\nNote: " << note << "\n";
  md << "\n";
  return md.str();
}

// ---- output: HDF5 ----
void writeSweep(h5::File& f, const Sweep& s) {
  h5::Group g = f.createGroup(s.model + "/" + s.problem);
  const bool plan = s.problem == "planner";
  g.setAttribute("problem", plan ? "kinematic planner ODE, one RNS segment, tf = 10 s, sample_dt = 0.01 s"
                                 : "torque-level simulation of the reference plan, feedforward only (kp = kd = 0)");
  g.setAttribute("final_error_meaning",
                 plan ? "max-abs final joint angles vs the reference run (Adams, rtol 1e-13, atol 1e-15, "
                        "nonlinear convergence coefficient 0.1); "
                        "one segment does not reach the goal by design"
                      : "SimulateResult::goal_error: max-abs final joint angles vs the plan's final angles");
  g.setAttribute("attitude_state_meaning",
                 plan ? "PlanResult::max_attitude_deviation (integrated quaternion)"
                      : "SimulateResult::max_attitude_deviation (simulated quaternion)");
  g.setAttribute("attitude_replay_meaning",
                 plan ? "independent replay of the sampled joint path (tests/support/replay, sum-over-bodies base twist)"
                      : "the simulated joint path replayed the same way, against the simulated base attitude");
  for (std::size_t k = 0; k < kMethods.size(); ++k) {
    const MethodSpec& m = kMethods[k];
    if (s.points[k].empty()) continue;  // not run on this problem (IDA on the planner)
    h5::Group mg = g.createGroup(m.key);
    mg.setAttribute("method", m.label);
    if (m.cvode)
      mg.setAttribute("nonlinear_convergence_coef", effectiveNonlinearConvergenceCoef(optionsFor(m, 1e-8)));
    std::vector<double> tol, atol, att_s, att_r, fe, mom, wall, wall_q;
    std::vector<long long> rhs, rhs_q, steps, runs;
    std::vector<std::string> status;
    for (const Point& p : s.points[k]) {
      tol.push_back(p.tol);
      atol.push_back(1e-2 * p.tol);
      att_s.push_back(p.attitude_state);
      att_r.push_back(p.attitude_replay);
      fe.push_back(p.final_error);
      mom.push_back(p.momentum);
      wall.push_back(p.wall);
      wall_q.push_back(p.wall_no_output);
      rhs.push_back(p.rhs);
      rhs_q.push_back(p.rhs_no_output);
      steps.push_back(p.steps);
      runs.push_back(p.runs);
      status.push_back(p.status);
    }
    const std::vector<std::size_t> dims{tol.size()};
    if (m.cvode) {
      mg.writeDataset("rtol", tol.data(), dims, "1");
      mg.writeDataset("atol", atol.data(), dims, "state units (m, 1, rad, m/s, rad/s)");
    } else {
      mg.writeDataset("dt", tol.data(), dims, "s");
    }
    mg.writeDataset("attitude_state", att_s.data(), dims, "rad");
    mg.writeDataset("attitude_replay", att_r.data(), dims, "rad");
    mg.writeDataset("final_error", fe.data(), dims, "rad");
    if (!plan) mg.writeDataset("max_angular_momentum", mom.data(), dims, "kg m^2/s");
    mg.writeDataset("rhs_evaluations", rhs.data(), dims, "1");
    mg.writeDataset("steps", steps.data(), dims, "1");
    mg.writeDataset("wall_seconds", wall.data(), dims, "s")
        .setAttribute("meaning", "median wall time of the run, output at every plan sample included");
    if (plan)
      mg.writeDataset("wall_seconds_no_output", wall_q.data(), dims, "s")
          .setAttribute("meaning", "the same plan with output only at 0 and tf");
    if (plan) mg.writeDataset("rhs_evaluations_no_output", rhs_q.data(), dims, "1");
    mg.writeDataset("runs", runs.data(), dims, "1");
    mg.writeDataset("status", status).setAttribute("units", "none");
    // the cheapest points reaching 1e-10 rad (bisection between ladder points; NaN if none):
    // reach_* for the attitude measure, reach_final_* for the final joint error
    if (k < s.reach.size()) {
      mg.setAttribute("reach_goal_rad", kReachGoal);
      for (const auto& [prefix, r] : {std::pair<std::string, const Reach&>{"reach_", s.reach[k]},
                                      std::pair<std::string, const Reach&>{"reach_final_", s.reach_final[k]}}) {
        mg.setAttribute(prefix + (m.cvode ? "rtol" : "dt_s"), r.tol);
        mg.setAttribute(prefix + (prefix == "reach_" ? "attitude_rad" : "error_rad"), r.value);
        mg.setAttribute(prefix + "rhs_evaluations", r.found ? static_cast<long long>(r.rhs) : -1LL);
        mg.setAttribute(prefix + "note", r.note.empty() ? std::string("bisection") : r.note);
      }
    }
  }
}

// ---- goal checks ----

// the bisections of cheapestToReach for BDF, Adams and RK4, for both measures (Euler never
// gets near 1e-10)
void searchReach(Sweep& s, const std::function<ReachRun(const MethodSpec&, double)>& run) {
  for (std::size_t k = 0; k < kMethods.size(); ++k) {
    if (kMethods[k].method == Method::Euler || s.points[k].empty()) {
      Reach none;
      none.note = "not searched";
      s.reach.push_back(none);
      s.reach_final.push_back(none);
      continue;
    }
    auto at = [&](double tol) { return run(kMethods[k], tol); };
    s.reach.push_back(cheapestToReach(s, k, kReachGoal, ReachMeasure::Attitude, at));
    s.reach_final.push_back(cheapestToReach(s, k, kReachGoal, ReachMeasure::FinalError, at));
  }
}

// "[model] what: RHS evaluations to reach 1e-10 rad: CVODE n (...), RK4 n (...), ratio r"
std::string reachLine(const Sweep& s, const std::vector<Reach>& reach, const char* what) {
  const Reach& rk4 = reach[methodIndex("rk4")];
  const Reach* best = nullptr;
  std::string cv_name;
  for (std::size_t k = 0; k < kMethods.size(); ++k) {
    const Reach& r = reach[k];
    if (!kMethods[k].cvode || kMethods[k].method == Method::IDA || !r.found || (best && r.rhs >= best->rhs))
      continue;
    best = &r;
    cv_name = kMethods[k].key;
  }
  char buf[400];
  if (!best || !rk4.found) {
    std::snprintf(buf, sizeof buf, "[%s] %s: RHS evaluations to reach 1e-10 rad: %s%s  goal >= 5: NOT met\n",
                  s.model.c_str(), what, best ? "" : "no CVODE point reaches it. ",
                  rk4.found ? "" : "no RK4 point reaches it.");
  } else {
    const double ratio = double(rk4.rhs) / double(best->rhs);
    std::snprintf(buf, sizeof buf,
                  "[%s] %s: RHS evaluations to reach 1e-10 rad: CVODE %ld (%s rtol %.2e), RK4 %ld (dt %.3g s), "
                  "ratio %.1f  goal >= 5: %s\n",
                  s.model.c_str(), what, best->rhs, cv_name.c_str(), best->tol, rk4.rhs, rk4.tol, ratio,
                  ratio >= 5.0 ? "met" : "NOT met");
  }
  return buf;
}

std::string goalChecks(const std::vector<Sweep>& sweeps) {
  std::ostringstream out;
  char buf[400];
  for (const Sweep& s : sweeps) {
    if (s.problem == "simulation") {
      // the points at rtol 1e-12 of BDF (0), Adams with the default coefficient (1) and IDA (2)
      double x[3] = {kNaN, kNaN, kNaN};
      const std::size_t ks[3] = {methodIndex("bdf"), methodIndex("adams"), methodIndex("ida")};
      for (int k = 0; k < 3; ++k)
        for (const Point& p : s.points[ks[k]])
          if (std::abs(p.tol - 1e-12) < 1e-18) x[k] = p.attitude_state;
      // Adams is what `rnsim simulate` picks for feedforward only (--integrator auto)
      const Point& f = s.bdf_free_momentum;
      auto met = [](double v) { return v <= kAttitudeGoal ? "met" : "NOT met"; };
      std::snprintf(buf, sizeof buf,
                    "[%s] torque-level base attitude deviation at rtol 1e-12, goal <= 1e-12: Adams (the default "
                    "without gains) %s: %s; BDF %s: %s; BDF without momentum projection %s: %s (|L| drifts to %s); "
                    "IDA (DAE) %s: %s\n",
                    s.model.c_str(), sci(x[1]).c_str(), met(x[1]), sci(x[0]).c_str(), met(x[0]),
                    sci(f.attitude_state).c_str(), met(f.attitude_state), sci(f.momentum).c_str(),
                    sci(x[2]).c_str(), met(x[2]));
      out << buf;
    }
    // RHS evaluations to reach 1e-10 rad, CVODE (the cheapest of its variants) against RK4:
    // the attitude measure, and the final joint error
    const bool plan = s.problem == "planner";
    out << reachLine(s, s.reach, plan ? "(a) planner, replay attitude" : "(b) torque level, simulated attitude");
    out << reachLine(s, s.reach_final, plan ? "(a) planner, final joint error vs reference"
                                            : "(b) torque level, final joint error vs plan");
  }
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  const auto wall0 = Clock::now();
  const std::string src = RNSIM_SOURCE_DIR;
  const std::string out_dir = argc > 1 ? argv[1] : "out/accuracy/";
  std::filesystem::create_directories(out_dir);
  char tmpl[] = "/tmp/rnsim-accuracy-XXXXXX";
  const char* tmp = mkdtemp(tmpl);
  if (!tmp) {
    std::fprintf(stderr, "bench_accuracy: cannot create a temporary directory\n");
    return 1;
  }

  // ---- the two problems, per model ----
  struct Case {
    std::string name;
    std::string model;  // URDF path
    PlanConfig cfg;
  };
  std::vector<Case> cases;
  {
    // paper model: q0 and qf from the example configuration
    PlanJob c;
    applyYamlConfig(src + "/models/examples/paper_plan.yaml", c);
    cases.push_back({"paper_dual6dof", src + "/models/paper_dual6dof.urdf", c.plan});
    // kuka7: all joints 0.3 -> 0.3 + 0.4 (-1)^j (0.7, -0.1, 0.7, ...), well within the limits
    PlanConfig k;
    for (int j = 0; j < 7; ++j) {
      k.q0.push_back(0.3);
      k.qf.push_back(0.3 + 0.4 * (j % 2 == 0 ? 1.0 : -1.0));
    }
    cases.push_back({"kuka7_base", src + "/models/kuka7_base.urdf", k});
  }
  std::vector<Sweep> sweeps;
  for (Case& c : cases) {
    const Model model = parseUrdfFile(c.model);
    c.cfg.max_segments = 1;
    c.cfg.tf = 10.0;
    c.cfg.sample_dt = 0.01;  // the replay interpolates between samples: sample finely
    // the reference, which is also the tight plan the simulation follows
    PlanConfig ref_cfg = c.cfg;
    ref_cfg.integrator = PlanConfig::defaultIntegrator();  // Adams, fixed-point
    ref_cfg.integrator.rtol = 1e-13;
    ref_cfg.integrator.atol = 1e-15;
    ref_cfg.integrator.nonlinear_convergence_coef = 0.1;  // the tight iteration for the reference
    const PlanResult reference = runPlan(model, ref_cfg);
    std::fprintf(stderr, "%s: reference plan %s, %zu samples; planner sweep...\n", c.name.c_str(),
                 toString(reference.stop_reason), reference.time.size());
    sweeps.push_back(plannerSweep(c.name, model, c.cfg, reference));
    {
      // the replay attitude against the sample spacing: at 0.1 s the samples are RK4's own
      // steps (dt = 0.1 s); finer samples between them come from its cubic Hermite interpolant.
      // Adams' samples are CVODE's interpolant at every spacing
      std::string note = "replay attitude against the sample spacing 0.1 / 0.01 / 0.002 s:";
      for (const auto& [key, tol] : {std::pair<std::string, double>{"adams", 1e-9}, {"rk4", 0.1}}) {
        const MethodSpec& m = kMethods[methodIndex(key)];
        note += " " + m.label + " at " + tolText(m, tol) + ":";
        for (double sdt : {0.1, 0.01, 0.002}) {
          PlanConfig cfg = c.cfg;
          cfg.sample_dt = sdt;
          cfg.integrator = optionsFor(m, tol);
          note += " " + sci(replayAttitude(model, runPlan(model, cfg)));
        }
        note += " rad;";
      }
      note.back() = '.';
      sweeps.back().notes.push_back(note + " At 0.1 s the samples are RK4's own steps; finer ones come from its cubic "
                                    "Hermite interpolant between steps. Adams' path is equally consistent at every spacing.");
    }
    const VecX qref = reference.state.back().tail(model.njoints);
    searchReach(sweeps.back(), [&](const MethodSpec& m, double tol) {
      PlanConfig cfg = c.cfg;
      cfg.integrator = optionsFor(m, tol);
      const PlanResult r = runPlan(model, cfg);
      return ReachRun{replayAttitude(model, r), (r.state.back().tail(model.njoints) - qref).cwiseAbs().maxCoeff(),
                      r.rhs_evaluations};
    });
    // the plan through a file, as rnsim simulate reads it
    const std::string plan_path = std::string(tmp) + "/" + c.name + "_plan.h5";
    writePlanFile(plan_path, model, PlanJob{c.model, plan_path, "", ref_cfg, {}}, reference);
    const PlanFile plan = readPlanFile(plan_path);
    std::filesystem::remove(plan_path);
    std::fprintf(stderr, "%s: simulation sweep...\n", c.name.c_str());
    sweeps.push_back(simulationSweep(c.name, model, plan));
    {
      // BDF keeps the momentum at its initial value by projection (the default with BDF); the
      // same point without it, for the goal check
      SimulateConfig cfg;
      cfg.kp = cfg.kd = 0.0;
      cfg.integrator = optionsFor(kMethods[methodIndex("bdf")], 1e-12);
      cfg.momentum_projection = false;
      const SimulateResult r = runSimulation(model, plan, cfg);
      Point& p = sweeps.back().bdf_free_momentum;
      p.tol = 1e-12;
      p.attitude_state = r.max_attitude_deviation;
      p.attitude_replay = replayAttitude(model, r);
      p.final_error = r.goal_error;
      p.momentum = r.max_angular_momentum;  // the momentum it lets drift
      p.rhs = r.rhs_evaluations;
    }
    searchReach(sweeps.back(), [&](const MethodSpec& m, double tol) {
      SimulateConfig cfg;
      cfg.kp = cfg.kd = 0.0;
      cfg.integrator = optionsFor(m, tol);
      const SimulateResult r = runSimulation(model, plan, cfg);
      return ReachRun{r.max_attitude_deviation, r.goal_error, r.rhs_evaluations};
    });
  }
  std::filesystem::remove(tmp);

  // ---- HDF5 ----
  const std::string h5_path = (std::filesystem::path(out_dir) / "accuracy.h5").string();
  {
    h5::File f = h5::File::create(h5_path);
    f.setAttribute("format", "rnsim.accuracy");
    f.setAttribute("format_version", 1LL);
    f.setAttribute("software", std::string("rnsim ") + rnsimVersion());
    f.setAttribute("git_revision", rnsimGitRevision());
    f.setAttribute("program", "bench/bench_accuracy");
    for (const Sweep& s : sweeps) writeSweep(f, s);
    for (const Case& c : cases) {
      h5::Group g = f.openGroup(c.name);
      g.setAttribute("model", std::filesystem::path(c.model).filename().string());
      g.setAttribute("q0", c.cfg.q0);
      g.setAttribute("qf", c.cfg.qf);
      g.setAttribute("tf", c.cfg.tf);
      g.setAttribute("sample_dt", c.cfg.sample_dt);
    }
    f.commit();
  }

  // ---- markdown: tables, floors, goal checks ----
  std::ostringstream md;
  md << "# Integrator accuracy sweep (bench_accuracy)\n\n"
     << "git revision " << rnsimGitRevision() << ". One run on a shared machine: read the ratios.\n"
     << "CVODE: atol = 1e-2 rtol. Wall time: median of 3 runs, 1 run for points above 1 s; it\n"
     << "includes the output at every plan sample (1001 samples, 0.01 s).\n\n"
     << "* Start and goal: paper_dual6dof from models/examples/paper_plan.yaml; kuka7_base\n"
     << "  q0 = 0.3 for all joints, qf_j = 0.3 + 0.4 (-1)^j (j = 0..6).\n"
     << "* (a) planner ODE: one RNS segment, tf = 10 s, sampled every 0.01 s. \"replay\" is the\n"
     << "  independent replay of the sampled joint path (sum-over-bodies base twist); \"state\" is\n"
     << "  the integrated quaternion. A single segment does not reach the goal by design, so the\n"
     << "  final error is measured against the end point of the reference run (Adams, rtol 1e-13,\n"
     << "  atol 1e-15, nonlinear convergence coefficient 0.1).\n"
     << "* CVODE Adams runs with rnsim's default nonlinear convergence coefficient 1 (one\n"
     << "  correction per step, PECE) and with CVODE's own 0.1.\n"
     << "* (b) torque-level simulation of that reference plan (written to HDF5 and read back),\n"
     << "  feedforward only (kp = kd = 0); goal error against the plan's final joint angles.\n\n";
  for (const Sweep& s : sweeps) md << markdown(s);
  const std::string checks = goalChecks(sweeps);
  md << "## Goal checks\n\n```\n" << checks << "```\n";
  const double total = std::chrono::duration<double>(Clock::now() - wall0).count();
  char buf[100];
  std::snprintf(buf, sizeof buf, "\nTotal run time of the sweep: %.0f s\n", total);
  md << buf;
  std::fputs(md.str().c_str(), stdout);
  const std::string md_path = (std::filesystem::path(out_dir) / "accuracy.md").string();
  if (FILE* f = std::fopen(md_path.c_str(), "w")) {
    std::fputs(md.str().c_str(), f);
    std::fclose(f);
  } else {
    std::fprintf(stderr, "bench_accuracy: cannot write %s\n", md_path.c_str());
  }
  std::printf("wrote %s and %s\n", h5_path.c_str(), md_path.c_str());

  // ---- the figure, if the system Python has h5py ----
  std::fflush(stdout);  // our lines before the script's
  if (std::system("/usr/bin/python3 -c 'import h5py, matplotlib' >/dev/null 2>&1") == 0) {
    const std::string cmd = "/usr/bin/python3 '" + src + "/scripts/plot_accuracy.py' '" + out_dir + "'";
    if (std::system(cmd.c_str()) != 0)
      std::printf("plot_accuracy.py failed (ignored): %s\n", cmd.c_str());
  } else {
    std::printf("no /usr/bin/python3 with h5py and matplotlib: figure not drawn\n");
  }
  return 0;
}
