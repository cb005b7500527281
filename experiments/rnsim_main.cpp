// rnsim: plan and inspect reactionless motion of free-floating multi-arm robots.
//
//   rnsim inspect --model FILE.urdf [--q v1,v2,...] [--json]
//   rnsim plan --model FILE.urdf --q0 LIST --qf LIST --tf SECONDS --out FILE.h5 [options]
//              [--config FILE.yaml]
//   rnsim simulate --plan PLAN.h5 --out SIM.h5 [--kp K --kd D] [integrator options]
//
// plan integrates the reactionless ODE (engine/reactionless_ode.hpp) segment by segment
// (experiments/planner.hpp), writes HDF5 layout version 1 (docs/hdf5-layout.md) and prints one
// JSON summary object on stdout.
//
// Exit status: 0 success (plan: goal reached); 3 plan finished without reaching the goal (file
// written, the summary says why); 2 bad input (one-line message on stderr, nothing written);
// 1 internal failure.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "engine/error.hpp"
#include "engine/urdf.hpp"
#include "experiments/cli_util.hpp"
#include "experiments/inspect.hpp"
#include "experiments/plan_config.hpp"
#include "experiments/plan_output.hpp"
#include "planning/planner.hpp"
#include "experiments/simulate.hpp"

namespace {

using namespace rnsim;

struct PlanArgs {
  std::string config;
  bool verbose = false;
  std::map<std::string, std::string> values;  // key -> text, for the options given
};

// the output directory must exist and be writable before any work is done
void checkOutputDirectory(const std::string& out) {
  const auto slash = out.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : out.substr(0, slash == 0 ? 1 : slash);
  if (access(dir.c_str(), W_OK) != 0)
    throw IoError("--out: " + out + ": directory '" + dir + "' does not exist or is not writable");
}

std::string dashed(std::string key) {
  for (char& ch : key)
    if (ch == '_') ch = '-';
  return key;
}

void addPlanOptions(CLI::App* plan, PlanArgs& a) {
  struct Opt {
    const char* key;
    const char* help;
  };
  static const Opt opts[] = {
      {"model", "URDF file; its root link is the free-floating base (required)"},
      {"q0", "start joint positions, comma-separated, rad, in the order `inspect` prints (required)"},
      {"qf", "goal joint positions, same form (required)"},
      {"tf", "segment length, s (default 10)"},
      {"out", "HDF5 output file (required); written under a temporary name, renamed when complete"},
      {"max_segments", "maximum number of segments; 1 = the paper's single RNS segment (default 20)"},
      {"goal_tol", "goal tolerance, max-abs over joints, rad (default 1e-6)"},
      {"stall_tol", "stop as stalled when a segment changes the max-abs goal error by less than this fraction (default 1e-3)"},
      {"rns", "per-arm (paper case 2) | combined (case 1) | none (raw profile, unprojected) (default per-arm)"},
      {"coupling", "angular (base does not rotate) | full (neither rotates nor translates) (default angular)"},
      {"damping_threshold", "damped least squares below this sigma_min/sigma_max of the coupling (default 1e-6)"},
      {"singular_stop", "stop as singular when sigma_min/sigma_max falls below this (default 1e-7; 0 turns the event off)"},
      {"integrator", "adams | bdf | rk4 | euler (default adams; see README for why)"},
      {"rtol", "relative tolerance, CVODE (default 1e-10)"},
      {"atol", "absolute tolerance, CVODE (default 1e-12)"},
      {"dt", "step of rk4/euler, s (default 0.01)"},
      {"max_steps", "CVODE maximum steps per output interval (default 500000)"},
      {"max_order", "CVODE maximum order, <= 12 for adams, <= 5 for bdf (default 0: CVODE's, 12 and 5)"},
      {"initial_step", "CVODE first step, s (default 0: CVODE's estimate)"},
      {"max_step", "CVODE maximum step, s (default 0: unbounded)"},
      {"nonlinear_solver", "fixedpoint | newton (default fixedpoint for adams, newton for bdf)"},
      {"nonlinear_convergence_coef", "CVODE's nonlinear convergence coefficient, > 0 (default 0: automatic, "
                                     "1 for adams with fixedpoint, 0.1 otherwise)"},
      {"linear_solver", "dense | klu, for the Newton iteration (default dense)"},
      {"projection", "true|false: project the quaternion onto |q| = 1 (CVODE, bdf only; default true for bdf)"},
      {"sample_dt", "output interval, s; every event is sampled too (default 0.05)"},
      {"base_position", "initial base position x,y,z, m (default 0,0,0)"},
      {"base_quaternion", "initial base attitude w,x,y,z (default 1,0,0,0)"},
  };
  for (const Opt& o : opts) {
    plan->add_option_function<std::string>(
        "--" + dashed(o.key), [&a, key = std::string(o.key)](const std::string& v) { a.values[key] = v; },
        o.help);
  }
  plan->add_option("--config", a.config,
                   "YAML file with the same keys (underscores, e.g. max_segments: 20; lists as "
                   "[a, b, ...]); command-line options win");
  plan->add_flag("--verbose", a.verbose, "print integrator statistics per segment on stderr");
}

// the fields the JSON summaries of `plan` and `simulate` share (PlanResult, SimulateResult)
template <class Result>
nlohmann::json runSummary(const std::string& out, const Result& r) {
  nlohmann::json j;
  j["out"] = out;
  j["goal_reached"] = r.goal_reached;
  j["stop_reason"] = toString(r.stop_reason);
  j["goal_error"] = r.goal_error;
  j["max_attitude_deviation"] = r.max_attitude_deviation;
  j["max_base_displacement"] = r.max_base_displacement;
  j["max_angular_momentum"] = r.max_angular_momentum;
  j["rhs_evaluations"] = r.rhs_evaluations;
  j["steps"] = r.stats.steps;
  j["samples"] = r.time.size();
  j["wall_seconds"] = r.wall_seconds;
  return j;
}

// one JSON object on stdout; the exit status: 0 goal reached, 3 finished without it
int printSummary(const nlohmann::json& j, bool goal_reached) {
  std::cout << std::setprecision(17) << j.dump() << "\n";
  return goal_reached ? 0 : 3;
}

int runPlanCommand(const PlanArgs& a) {
  PlanJob job;
  PlanConfig& cfg = job.plan;
  std::set<std::string> file_keys;
  if (!a.config.empty()) file_keys = applyYamlConfig(a.config, job);
  for (const auto& [key, value] : a.values) setConfigValue(job, key, value, "--" + dashed(key));
  if (job.model.empty()) throw InputError("--model: required (or 'model' in the config file)");
  if (job.out.empty()) throw InputError("--out: required (or 'out' in the config file)");
  if (cfg.q0.empty()) throw InputError("--q0: required (or 'q0' in the config file)");
  if (cfg.qf.empty()) throw InputError("--qf: required (or 'qf' in the config file)");
  const bool projection_given = a.values.count("projection") || file_keys.count("projection");
  if (cfg.integrator.method == Method::BDF && !projection_given) cfg.integrator.projection = true;
  const bool nonlinear_given = a.values.count("nonlinear_solver") || file_keys.count("nonlinear_solver");
  if (cfg.integrator.method == Method::BDF && !nonlinear_given)
    cfg.integrator.nonlinear = NonlinearSolverKind::Newton;
  checkOutputDirectory(job.out);
  const Model model = parseUrdfFile(job.model);
  for (const std::string& w : model.warnings) std::cerr << "warning: " << w << "\n";
  cfg.validate(model);
  const PlanResult r = runPlan(model, cfg);
  if (r.frozen_blocks > 0)
    std::cerr << "warning: " << r.frozen_blocks
              << " RNS block(s) have an empty reaction null space (as many coupling rows as "
                 "joints): their joints stay still\n";
  writePlanFile(job.out, model, job, r);
  if (a.verbose)
    for (std::size_t s = 0; s < r.segments.size(); ++s)
      std::cerr << "segment " << s << " [" << r.segments[s].t_start << ", " << r.segments[s].t_end
                << "] error " << r.segments[s].error_end << " (" << toString(r.segments[s].end_event) << "): "
                << toString(r.segments[s].stats) << "\n";
  nlohmann::json j = runSummary(job.out, r);
  j["null_space_fraction"] = r.null_fraction;
  j["segments"] = r.segments.size();
  j["frozen_blocks"] = r.frozen_blocks;
  return printSummary(j, r.goal_reached);
}

struct SimulateArgs {
  std::string plan, out, integrator, nonlinear, linear, projection, q0_offset, momentum_projection;
  std::string reference = "plan-ode";
  double kp = 0.0, kd = 0.0;
  double rtol = 1e-10, atol = 1e-12, dt = 1e-3, nonlinear_convergence_coef = 0.0;
  double initial_step = 0.0, max_step = 0.0;
  int max_order = 0;
  long max_steps = 500000;
  bool no_feedforward = false, verbose = false;
};

void addSimulateOptions(CLI::App* sim, SimulateArgs& a) {
  sim->add_option("--plan", a.plan, "plan file written by `rnsim plan` (required)");
  sim->add_option("--out", a.out, "HDF5 output file (required); temporary name, renamed when complete");
  sim->add_option("--kp", a.kp, "joint-space PD stiffness, N m/rad (default 0: feedforward only)");
  sim->add_option("--kd", a.kd, "joint-space PD damping, N m s/rad (default 0)");
  sim->add_flag("--no-feedforward", a.no_feedforward, "drop the inverse-dynamics feedforward torques");
  sim->add_option("--q0-offset", a.q0_offset, "start the joints this far off the plan, comma-separated rad (default none)");
  sim->add_option("--integrator", a.integrator,
                  "auto | bdf | adams | rk4 | euler | ida (default auto: adams for feedforward only, bdf "
                  "once --kp or --kd is set, since high gains make the loop stiff; ida: the DAE form, "
                  "momentum conservation as an algebraic equation)");
  sim->add_option("--rtol", a.rtol, "relative tolerance, CVODE and IDA (default 1e-10)");
  sim->add_option("--atol", a.atol, "absolute tolerance, CVODE and IDA (default 1e-12)");
  sim->add_option("--dt", a.dt, "step of rk4/euler, s (default 1e-3)");
  sim->add_option("--max-steps", a.max_steps, "CVODE/IDA maximum steps per output interval (default 500000)");
  sim->add_option("--max-order", a.max_order,
                  "CVODE/IDA maximum order, <= 12 for adams, <= 5 for bdf and ida (default 0: the solver's, "
                  "12 and 5)");
  sim->add_option("--initial-step", a.initial_step, "CVODE/IDA first step, s (default 0: the solver's estimate)");
  sim->add_option("--max-step", a.max_step, "CVODE/IDA maximum step, s (default 0: unbounded)");
  sim->add_option("--nonlinear-solver", a.nonlinear,
                  "newton | fixedpoint (default newton for bdf and ida, fixedpoint for adams)");
  sim->add_option("--nonlinear-convergence-coef", a.nonlinear_convergence_coef,
                  "the solver's nonlinear convergence coefficient, > 0 (default 0: automatic, 1 for adams "
                  "with fixedpoint, 0.33 for ida, 0.1 otherwise)");
  sim->add_option("--linear-solver", a.linear, "dense | klu (default dense; ida: dense only)");
  sim->add_option("--projection", a.projection, "true|false: quaternion projection (bdf only; default true for bdf)");
  sim->add_option("--momentum-projection", a.momentum_projection,
                  "true|false: with --projection, also project onto the initial momentum (default true)");
  sim->add_option("--reference", a.reference,
                  "plan-ode: integrate the plan's RNS law alongside as the reference (default; smooth) | "
                  "samples: quintic Hermite through the plan's samples (C2)");
  sim->add_flag("--verbose", a.verbose, "print integrator statistics on stderr");
}

int runSimulateCommand(const SimulateArgs& a) {
  SimulateConfig cfg;
  if (a.plan.empty()) throw InputError("--plan: required");
  if (a.out.empty()) throw InputError("--out: required");
  cfg.kp = a.kp;
  cfg.kd = a.kd;
  cfg.feedforward = !a.no_feedforward;
  try {
    cfg.reference = parseReferenceKind(a.reference);
  } catch (const InputError& e) {
    throw InputError(std::string("--reference: ") + e.what());
  }
  if (!a.q0_offset.empty()) cfg.initial_joint_offset = cli::parseList(a.q0_offset, "--q0-offset");
  cfg.validate();
  IntegratorOptions& io = cfg.integrator;
  if (a.integrator.empty() || a.integrator == "auto") {
    io = cfg.automaticIntegrator();
  } else {
    try {
      io.method = parseMethod(a.integrator);
    } catch (const InputError& e) {
      throw InputError(std::string("--integrator: ") + e.what() + " (or auto)");
    }
    io.nonlinear = io.method == Method::BDF || io.method == Method::IDA ? NonlinearSolverKind::Newton
                                                                        : NonlinearSolverKind::FixedPoint;
    io.projection = io.method == Method::BDF;
  }
  if (!a.nonlinear.empty()) io.nonlinear = parseNonlinearSolver(a.nonlinear);
  if (!a.linear.empty()) io.linear_solver = parseLinearSolver(a.linear);
  if (!a.projection.empty()) {
    io.projection = parseBool(a.projection, "--projection");
  }
  if (!a.momentum_projection.empty()) {
    cfg.momentum_projection = parseBool(a.momentum_projection, "--momentum-projection");
  }
  io.rtol = a.rtol;
  io.atol = a.atol;
  io.dt = a.dt;
  io.max_steps = a.max_steps;
  io.max_order = a.max_order;
  io.initial_step = a.initial_step;
  io.max_step = a.max_step;
  io.nonlinear_convergence_coef = a.nonlinear_convergence_coef;
  checkOutputDirectory(a.out);
  const PlanFile plan = readPlanFile(a.plan);
  const Model model = parseUrdfString(plan.urdf, a.plan + ":/model/urdf");
  SimulateResult r;
  try {
    r = runSimulation(model, plan, cfg);
  } catch (const InputError& e) {
    // the library names the plan "plan"; the user knows it by its file
    const std::string msg = e.what();
    if (msg.rfind("plan: ", 0) == 0) throw InputError(a.plan + ": " + msg.substr(6));
    throw;
  }
  writeSimulationFile(a.out, model, plan, cfg, r);
  if (a.verbose) std::cerr << "simulate: " << toString(r.stats) << "\n";
  nlohmann::json j = runSummary(a.out, r);
  j["max_tracking_error"] = r.max_tracking_error;
  j["max_joint_torque"] = r.max_joint_torque;
  return printSummary(j, r.goal_reached);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rnsim: reactionless motion of free-floating multi-arm robots"};
  app.require_subcommand(1);

  InspectOptions io;
  CLI::App* inspect = app.add_subcommand(
      "inspect",
      "Print a model's joint order, arms, total mass and centre of mass, and at one configuration "
      "the generalized inertia H (blocks H_b 6x6, H_bm 6xN, H_m NxN) and the coupling matrices "
      "Ht_b (3x3) and Ht_bm (3xN per arm) with singular values. The base sits at the origin with "
      "identity attitude, so world axes are base axes.");
  inspect->add_option("--model", io.model, "URDF file; its root link is the free-floating base")
      ->required();
  inspect->add_option("--q", io.q,
                      "joint positions, comma-separated, rad (m for prismatic), in the joint "
                      "order printed; default all zero. Negative values: --q=-0.5,0.2 or --q -0.5,0.2");
  inspect->add_flag("--json", io.json,
                    "print one JSON object: joints, joint_types, arms [{name, joints, "
                    "end_effectors, Ht_bm, Ht_bm_singular_values}], total_mass, center_of_mass, "
                    "H_b, H_bm, H_m, Ht_b, Ht_bm (row-major nested lists), warnings, conventions");

  PlanArgs pa;
  CLI::App* plan = app.add_subcommand(
      "plan",
      "Plan a reactionless maneuver q0 -> qf: the paper's RNS segment (max-segments 1) or Extended "
      "RNS, integrated as one ODE with events; writes HDF5 and prints a JSON summary. Exit 0 goal "
      "reached, 3 finished without reaching it (file written), 2 bad input, 1 internal failure.");
  addPlanOptions(plan, pa);

  SimulateArgs sa;
  CLI::App* simulate = app.add_subcommand(
      "simulate",
      "Drive a plan at torque level with the base free: feedforward joint torques from the "
      "free-floating inverse dynamics of the plan (joint accelerations from the plan file), "
      "optional joint-space PD tracking (--kp, --kd), the full second-order dynamics integrated "
      "with CVODE. Writes HDF5 (the plan layout plus joint_torque, tracking_error) and a JSON "
      "summary. Exit 0 when the final joint angles are within the plan's goal_tol of the plan's "
      "final angles, 3 otherwise (file written), 2 bad input, 1 internal failure.");
  addSimulateOptions(simulate, sa);

  std::vector<std::string> args = cli::joinNegativeValues(argc, argv);
  std::vector<const char*> cargs;
  for (const auto& s : args) cargs.push_back(s.c_str());
  try {
    app.parse(static_cast<int>(cargs.size()), cargs.data());
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "rnsim: " << e.what() << "\n";
    return 2;
  }
  try {
    if (*inspect) {
      runInspect(io, std::cout, std::cerr);
      return 0;
    }
    if (*simulate) return runSimulateCommand(sa);
    return runPlanCommand(pa);
  } catch (const InputError& e) {
    std::cerr << "rnsim: error: " << e.what() << "\n";
    return 2;
  } catch (const NumericalError& e) {
    // the integrator gave up (too much work, repeated convergence failures): not a bug, and not
    // bad input either; the message names the solver call, its flag and the time
    std::cerr << "rnsim: numerical failure: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "rnsim: internal error: " << e.what() << "\n";
    return 1;
  }
}
