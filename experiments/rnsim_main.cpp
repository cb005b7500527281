// rnsim: plan and inspect reactionless motion of free-floating multi-arm robots.
//
//   rnsim inspect --model FILE.urdf [--q v1,v2,...] [--json]
//   rnsim plan --model FILE.urdf --q0 LIST --qf LIST --tf SECONDS --out FILE.h5 [options]
//              [--config FILE.yaml]
//   rnsim simulate --plan PLAN.h5 --out SIM.h5 [--kp K --kd D] [integrator options]
//                  [--config FILE.yaml]
//   rnsim compose FILE.yaml --out FILE.urdf
//   rnsim --version | rnsim version
//
// plan integrates the reactionless ODE (engine/reactionless_ode.hpp) segment by segment
// (planning/planner.hpp), writes HDF5 layout version 1 (docs/hdf5-layout.md) and prints one
// JSON summary object on stdout. The options of plan and simulate are the rows of
// planning/options.hpp's tables; docs/cli.md is generated from them (rnsim help-options
// --markdown).
//
// Exit status: 0 success (plan: goal reached); 3 plan finished without reaching the goal (file
// written, the summary says why); 2 bad input (one-line message on stderr, nothing written);
// 1 internal failure. plan, simulate and compose refuse an output that is one of their inputs,
// and an existing output without --force; SIGTERM, SIGINT and SIGHUP remove the temporary file
// being written before the process dies of the signal (experiments/io/temp_files.hpp).
#include <sys/stat.h>
#include <unistd.h>
#include <dirent.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "engine/compose.hpp"
#include "engine/error.hpp"
#include "engine/urdf.hpp"
#include "experiments/cli_util.hpp"
#include "experiments/inspect.hpp"
#include "experiments/io/temp_files.hpp"
#include "experiments/plan_config.hpp"
#include "experiments/plan_output.hpp"
#include "planning/options.hpp"
#include "planning/planner.hpp"
#include "experiments/simulate.hpp"
#include "experiments/summary.hpp"
#include "experiments/sweep.hpp"
#ifdef RNSIM_HAVE_MPI
#include "experiments/sweep_mpi.hpp"
#endif

namespace {

using namespace rnsim;

// the front end's own options (files, output), beside the option tables of planning/options.hpp
struct FrontOption {
  const char* name;
  const char* type;
  const char* help;
  const char* default_text = "";  ///< docs/cli.md's default column
};
const FrontOption kInspectOptions[] = {
    {"model", "path", "URDF file, or a composition file (.yaml, .yml: arm URDFs mounted on a base, "
                      "docs/models.md); its root link is the free-floating base (required)"},
    {"q", "list", "joint positions, comma-separated, rad (m for prismatic), in the joint order printed; "
                  "default all zero; a joint outside its limits is evaluated with a warning on stderr "
                  "(plan refuses such a pose)"},
    {"json", "flag", "print one JSON object: joints, joint_types, joint_units (rad or m), joint_limits "
                     "[{lower, upper, velocity, effort}, null where none], mimic [{leader (null: independent), multiplier, offset}], locked {name: value}, arms [{name, joints, end_effectors, "
                     "Ht_bm, Ht_bm_singular_values, rns_block {angular, full: {rank, frozen}}}], total_mass, "
                     "center_of_mass, H_b, H_bm, H_m, Ht_b, Ht_bm (row-major nested lists), end_effectors [{name, position, "
                     "quaternion (w x y z), jacobian (6 x 6+N: [v; w] per [v0; w0; qd]), generalized_jacobian (6 x N: base "
                     "free, momentum zero)}], warnings, conventions"},
};
const FrontOption kPlanFrontOptions[] = {
    {"model", "path", "URDF file, or a composition file (.yaml, .yml: arm URDFs mounted on a base, "
                      "docs/models.md); its root link is the free-floating base (required, here or in "
                      "the config file)"},
    {"out", "path", "HDF5 output file (required, here or in the config file); written under a temporary "
                    "name, renamed when complete; never one of the inputs (the model, the config file)"},
    {"force", "flag", "replace the output file if it exists (YAML: force: true); without it an existing "
                      "output is refused"},
    {"lock", "JOINT=VALUE", "lock a joint at a value (rad, m for prismatic): it becomes a fixed joint, merged "
                            "into its parent body, and takes no part in the motion; once per joint (YAML: "
                            "locked: {joint: value}); its mimic followers are locked with it"},
    {"config", "path", "YAML file with the keys of this table and model, out, force (underscores, e.g. "
                       "max_segments: 20; lists as [a, b, ...]); relative paths in it are relative to its "
                       "directory; command-line options win"},
    {"verbose", "flag", "print integrator statistics per segment on stderr"},
};
const FrontOption kComposeOptions[] = {
    {"out", "path", "URDF output file (required); written under a temporary name, renamed when complete; "
                    "never one of the inputs (the composition file, the URDF files it names)"},
    {"force", "flag", "replace the output file if it exists; without it an existing output is refused"},
};
const FrontOption kSweepOptions[] = {
    {"out", "path", "HDF5 results file, one row per case (required unless --dry-run); written under a "
                    "temporary name, renamed when complete"},
    {"threads", "integer", "worker threads (default 0: every core); under mpirun with more than one rank, "
                           "per rank (default 0: one)", "0"},
    {"force", "flag", "replace the results file if it exists; without it an existing one is refused"},
    {"keep-trajectories", "flag", "also keep each case's plan: /trajectories/CASE in the plan file layout (written "
                                  "to OUT.trajectories/ while the sweep runs, copied into the results file at the end)"},
    {"dry-run", "flag", "print the number of cases and the first few as the plan options they expand to, "
                        "after checking every case; run nothing"},
    {"snapshot-seconds", "number", "rewrite the results file with the cases finished so far this often, s "
                                   "(default 10; > 0); finished cases are also in OUT.journal, from which the "
                                   "same command resumes after a kill", "10"},
};
const FrontOption kSimulateFrontOptions[] = {
    {"plan", "path", "plan file written by `rnsim plan`, or a case a sweep kept: SWEEP.h5:/trajectories/I (the "
                     "group after a colon; a path that names a file is that file) (required, here or in the config file)"},
    {"out", "path", "HDF5 output file (required, here or in the config file); written under a temporary "
                    "name, renamed when complete; never the plan file"},
    {"force", "flag", "replace the output file if it exists (YAML: force: true); without it an existing "
                      "output is refused"},
    {"config", "path", "YAML file with the keys of this table and plan, out, force (underscores, e.g. "
                       "q0_offset: [0.1, 0, ...]); relative paths in it are relative to its directory; "
                       "command-line options win"},
    {"verbose", "flag", "print integrator statistics on stderr"},
};

// the help of a --no-NAME flag (a bool option whose default is true): what it switches off
template <class Spec>
std::string negatedFlagHelp(const Spec& o) {
  return "sets " + o.name + " to false; " + o.name + " (default true): " + o.help;
}

template <std::size_t N>
std::string frontHelp(const FrontOption (&options)[N], const std::string& name) {
  for (const FrontOption& o : options)
    if (name == o.name) return o.help;
  throw std::logic_error("no front-end option " + name);
}

struct PlanArgs {
  std::string config;
  bool verbose = false;
  std::map<std::string, std::string> values;  // key -> text, for the options given
};


// a model file and, for a composition file, the URDF files it names: the inputs an output must
// not be
void addModelInputs(std::vector<cli::InputFile>& inputs, const std::string& model, const std::string& where) {
  inputs.push_back({where, model});
  if (isCompositionFile(model))
    for (const std::string& part : cli::compositionSources(model))
      inputs.push_back({"a URDF named by " + where + " " + model, part});
}

std::string dashed(std::string key) {
  for (char& ch : key)
    if (ch == '_') ch = '-';
  return key;
}

// the type and unit --help shows after an option of the table: "NUMBER s", "INT", "LIST rad|m"
std::string helpTypeName(const OptionInfo& o) {
  static const std::map<OptionType, const char*> type_names = {
      {OptionType::Number, "NUMBER"}, {OptionType::Integer, "INT"}, {OptionType::Bool, "BOOL"},
      {OptionType::Choice, "CHOICE"}, {OptionType::NumberList, "LIST"}, {OptionType::Text, "TEXT"}};
  std::string t = type_names.at(o.type);
  if (!o.keyword.empty()) t += "|" + o.keyword;
  if (!o.unit.empty()) t += " " + o.unit;
  return t;
}

// one command-line option per row of an option table; the values are kept as text for the table
template <class Config>
void addTableOptions(CLI::App* app, const std::vector<OptionSpec<Config>>& table,
                     std::map<std::string, std::string>& values) {
  for (const auto& o : table) {
    if (o.has(kCliRepeated)) {  // e.g. --arm left=a,b --arm right=c..d: the items joined by ';'
      app->add_option_function<std::vector<std::string>>(
             o.cliName(),
             [&values, key = o.name](const std::vector<std::string>& v) {
               std::string joined;
               for (const std::string& item : v) joined += (joined.empty() ? "" : ";") + item;
               values[key] = joined;
             },
             o.helpText())
          ->type_name("TEXT")
          ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
          ->allow_extra_args(false);
      continue;
    }
    if (o.has(kCliNegatedFlag)) {
      app->add_flag_function(
          "--no-" + dashed(o.name), [&values, key = o.name](std::int64_t) { values[key] = "false"; },
          negatedFlagHelp(o));
      continue;
    }
    // a bool given alone is true: --allow-reaction as --allow-reaction true ("--x=" is refused
    // before, as an empty value)
    const bool boolean = o.type == OptionType::Bool;
    CLI::Option* opt = app->add_option_function<std::string>(
        o.cliName(),
        [&values, key = o.name, boolean](const std::string& v) { values[key] = boolean && v.empty() ? "true" : v; },
        o.helpText());
    opt->type_name(boolean ? "[BOOL]" : helpTypeName(o));
    if (boolean) opt->expected(0, 1);
  }
}

// the command-line values for the table, named as given
GivenValues givenOnCommandLine(const std::map<std::string, std::string>& values) {
  GivenValues given;
  for (const auto& [key, value] : values) {
    // the name the user typed: --lock for locked, a row's own CLI name (--arm for arms)
    std::string where = "--" + dashed(key);
    if (key == "locked")
      where = "--lock";
    else if (const auto* o = findOption(planOptions(), key))
      where = o->cliName();
    if (value.empty()) throw InputError(where + ": empty value");  // e.g. --q0 ""
    given[key] = {value, where};
  }
  return given;
}

void addPlanOptions(CLI::App* plan, PlanArgs& a) {
  for (const char* key : {"model", "out"})
    plan->add_option_function<std::string>(
            "--" + std::string(key), [&a, key = std::string(key)](const std::string& v) { a.values[key] = v; },
            frontHelp(kPlanFrontOptions, key))
        ->type_name("PATH");
  plan->add_flag_function(
      "--force", [&a](std::int64_t) { a.values["force"] = "true"; }, frontHelp(kPlanFrontOptions, "force"));
  plan->add_option_function<std::vector<std::string>>(
         "--lock",
         [&a](const std::vector<std::string>& v) {
           std::string joined;
           for (const std::string& item : v) joined += (joined.empty() ? "" : ";") + item;
           a.values["locked"] = joined;
         },
         frontHelp(kPlanFrontOptions, "lock"))
      ->type_name("JOINT=VALUE")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);
  addTableOptions(plan, planOptions(), a.values);
  plan->add_option("--config", a.config, frontHelp(kPlanFrontOptions, "config"))->type_name("PATH");
  plan->add_flag("--verbose", a.verbose, frontHelp(kPlanFrontOptions, "verbose"));
}

// one JSON object on stdout; the exit status: 0 goal reached, 3 finished without it
int printSummary(const nlohmann::json& j, bool goal_reached) {
  std::cout << std::setprecision(17) << j.dump() << "\n";
  return goal_reached ? 0 : 3;
}

int runPlanCommand(const PlanArgs& a) {
  PlanJob job;
  PlanConfig& cfg = job.plan;
  // the file's values, then the command line's over them; set in the table's order
  GivenValues given;
  if (!a.config.empty()) {
    given = readYamlConfig(a.config);
    job.config_file = a.config;
  }
  for (auto& [key, value] : givenOnCommandLine(a.values)) given[key] = value;
  applyPlanValues(job, given);
  if (job.model.empty()) throw InputError("--model: required (or 'model' in the config file)");
  if (job.out.empty()) throw InputError("--out: required (or 'out' in the config file)");
  if (cfg.q0.empty()) throw InputError("--q0: required (or 'q0' in the config file)");
  if (!cfg.qf.empty() && !cfg.ee_goals.empty())
    throw InputError("--qf: give either --qf or --ee-goal (the joints then end where the solve puts them), not both");
  if (cfg.qf.empty() && cfg.ee_goals.empty())
    throw InputError("--qf: required (or 'qf' in the config file, or --ee-goal)");
  // the files: the model readable, the output none of the inputs and new (or --force)
  const std::string model_where = given.count("model") ? given.at("model").where : "--model";
  cli::checkInputFile(job.model, model_where, "model file");
  std::vector<cli::InputFile> inputs;
  addModelInputs(inputs, job.model, model_where);
  if (!a.config.empty()) inputs.push_back({"--config", a.config});
  cli::checkOutputFile(job.out, given.count("out") ? given.at("out").where : "--out", inputs, job.force);
  io::installSignalCleanup();  // from here on SIGTERM and SIGINT remove the temporary file
  const Model model = loadModelFile(job.model, UrdfOptions{job.locked});
  for (const std::string& w : model.warnings) std::cerr << "warning: " << w << "\n";
  cfg.validate(model);
  cfg = cfg.resolvedFor(model);  // q0, qf for every joint (mimic followers filled in)
  // the samples go to the file as they are produced; it appears under its name at finish()
  PlanFileWriter out(job.out, model, TrajectoryWriter::kStreamed, cfg.recordsLineSigma());
  const PlanResult r = runPlan(model, cfg, &out);
  for (const std::string& w : planWarnings(r, cfg, model)) std::cerr << "warning: " << w << "\n";
  cfg.tf = r.tf;  // the file records the segment length used (tf auto: the one chosen)
  // Cartesian goals: the joints' goal the file records is where the solve ended
  if (!cfg.ee_goals.empty() && r.shooting.end_joint_position.size() == model.njoints)
    cfg.qf.assign(r.shooting.end_joint_position.data(), r.shooting.end_joint_position.data() + model.njoints);
  out.finish(model, job, r);
  if (a.verbose)
    for (std::size_t s = 0; s < r.segments.size(); ++s)
      std::cerr << "segment " << s << " [" << r.segments[s].t_start << ", " << r.segments[s].t_end
                << "] error " << r.segments[s].error_end << " (" << toString(r.segments[s].end_event) << "): "
                << toString(r.segments[s].stats) << "\n";
  return printSummary(planSummaryJson(job.out, r, cfg), r.goal_reached);
}

struct SimulateArgs {
  std::string config;
  bool verbose = false;
  std::map<std::string, std::string> values;  // key -> text: plan, out, force and the table's options given
};

void addSimulateOptions(CLI::App* sim, SimulateArgs& a) {
  for (const char* key : {"plan", "out"})
    sim->add_option_function<std::string>(
            "--" + std::string(key), [&a, key = std::string(key)](const std::string& v) { a.values[key] = v; },
            frontHelp(kSimulateFrontOptions, key))
        ->type_name("PATH");
  sim->add_flag_function(
      "--force", [&a](std::int64_t) { a.values["force"] = "true"; }, frontHelp(kSimulateFrontOptions, "force"));
  sim->add_option("--config", a.config, frontHelp(kSimulateFrontOptions, "config"))->type_name("PATH");
  addTableOptions(sim, simulateOptions(), a.values);
  sim->add_flag("--verbose", a.verbose, frontHelp(kSimulateFrontOptions, "verbose"));
}

int runSimulateCommand(const SimulateArgs& a) {
  SimulateConfig cfg;
  // the file's values, then the command line's over them
  GivenValues given;
  if (!a.config.empty()) given = readYamlConfig(a.config, simulateConfigSchema());
  for (auto& [key, value] : givenOnCommandLine(a.values)) given[key] = value;
  GivenValue plan_given{"", "--plan"}, out_given{"", "--out"};
  for (auto [key, value] : {std::pair{"plan", &plan_given}, std::pair{"out", &out_given}})
    if (const auto it = given.find(key); it != given.end()) {
      *value = it->second;
      given.erase(it);
    }
  bool force = false;
  if (const auto it = given.find("force"); it != given.end()) {
    force = parseBoolText(it->second.text, it->second.where);
    given.erase(it);
  }
  if (plan_given.text.empty()) throw InputError("--plan: required (or 'plan' in the config file)");
  if (out_given.text.empty()) throw InputError("--out: required (or 'out' in the config file)");
  // in the table's order: kp and kd before the automatic integrator, the method before the
  // options whose default follows it
  applyOptions(simulateOptions(), cfg, given);
  cfg.validate();
  const std::string& plan_file = plan_given.text;
  const std::string& out_file = out_given.text;
  checkPlanInput(plan_file, plan_given.where);  // a plan file, or SWEEP.h5:/trajectories/I
  std::vector<cli::InputFile> inputs = {{plan_given.where, planLocation(plan_file).file}};
  if (!a.config.empty()) inputs.push_back({"--config", a.config});
  cli::checkOutputFile(out_file, out_given.where, inputs, force);
  io::installSignalCleanup();  // from here on SIGTERM and SIGINT remove the temporary file
  const PlanFile plan = readPlanFile(plan_file);
  const Model model = modelOfPlan(plan, plan_file + ":/model/urdf");  // with the plan's locked joints
  for (const std::string& w : simulateWarnings(model, plan, cfg, plan_file)) std::cerr << "warning: " << w << "\n";
  SimulationFileWriter out(out_file, model);
  const SimulateResult r = runSimulation(model, plan, cfg, &out);  // messages name the plan file
  out.finish(model, plan, cfg, r);  // as given (its /config/yaml), and the values used (rtol auto resolved)
  if (a.verbose) std::cerr << "simulate: " << toString(r.stats) << "\n";
  return printSummary(simulateSummaryJson(out_file, r), r.goal_reached);
}

// ---- compose ----

struct ComposeArgs {
  std::string file, out;
  bool force = false;
};

// text to path under a temporary name, renamed when complete; nothing is left when it fails
void writeTextFile(const std::string& path, const std::string& text) {
  const std::string temp = path + ".part-" + std::to_string(static_cast<long>(getpid()));
  io::registerTemporaryFile(temp);  // a signal from here on removes it
  std::ofstream f(temp, std::ios::binary);
  f << text;
  f.close();
  if (!f) {
    const std::string why = std::strerror(errno);
    std::remove(temp.c_str());
    io::unregisterTemporaryFile(temp);
    throw IoError("--out: " + path + ": cannot write the temporary file " + temp + ": " + why);
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(temp.c_str());
    io::unregisterTemporaryFile(temp);
    throw IoError("--out: " + path + ": cannot rename the temporary file " + temp + ": " + why);
  }
  io::unregisterTemporaryFile(temp);
}

int runComposeCommand(const ComposeArgs& a) {
  if (a.out.empty()) throw InputError("--out: required");
  std::vector<cli::InputFile> inputs = {{"the composition file", a.file}};
  for (const std::string& part : cli::compositionSources(a.file))
    inputs.push_back({"a URDF named by the composition file " + a.file, part});
  cli::checkOutputFile(a.out, "--out", inputs, a.force);
  io::installSignalCleanup();
  const std::string urdf = composeUrdf(a.file);
  // what is written must load as a model, as `inspect` and `plan` load the YAML file
  const Model model = parseUrdfString(urdf, a.file);
  for (const std::string& w : model.warnings) std::cerr << "warning: " << w << "\n";
  writeTextFile(a.out, urdf);
  nlohmann::json j;
  j["out"] = a.out;
  j["robot"] = model.name;
  j["joints"] = model.njoints;
  j["arms"] = model.arms.size();
  j["total_mass"] = model.total_mass;
  std::cout << std::setprecision(17) << j.dump() << "\n";
  return 0;
}

struct SweepArgs {
  std::string file;
  SweepOptions o;
  bool keep_trajectories = false;
};

// removes a folder of plain files (the trajectories of a sweep) and the folder; what cannot be
// removed stays (nothing fails)
void removeTree(const std::string& dir) {
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name != "." && name != "..") ::unlink((dir + "/" + name).c_str());
    }
    ::closedir(d);
  }
  ::rmdir(dir.c_str());
}

int runSweepCommand(const SweepArgs& a) {
  const SweepDefinition def = readSweepFile(a.file);
  PlanJob base;
  applyPlanValues(base, def.base);
  if (base.model.empty()) throw InputError(a.file + ": key 'base': 'model' is required");
  const std::string model_where = def.base.at("model").where;
  cli::checkInputFile(base.model, model_where, "model file");
  if (a.o.threads < 0 || a.o.threads > 1024) throw InputError("--threads: must be in [0, 1024] (0: every core)");
  if (!(a.o.snapshot_seconds > 0.0 && a.o.snapshot_seconds <= 1e9))
    throw InputError("--snapshot-seconds: must be in (0, 1e9] s");
  // a journal beside the output: the same command again resumes (the output is then the
  // sweep's own snapshot, replaced without --force); --force starts again
  const std::string journal_path = a.o.out + ".journal";
  const bool resume = !a.o.dry_run && !a.o.out.empty() && !a.o.force && access(journal_path.c_str(), F_OK) == 0;
  if (!a.o.dry_run) {
    if (a.o.out.empty()) throw InputError("--out: required (or --dry-run)");
    std::vector<cli::InputFile> inputs = {{"the sweep file", a.file}};
    addModelInputs(inputs, base.model, model_where);
    cli::checkOutputFile(a.o.out, "--out", inputs, a.o.force || resume);
  }
  const Model model = loadModelFile(base.model, UrdfOptions{base.locked});
  for (const std::string& w : model.warnings) std::cerr << "warning: " << w << "\n";
  const SweepCases cases(def, model);
  SweepOptions run = a.o;
  if (a.keep_trajectories) run.trajectories_dir = a.o.out + ".trajectories";  // MPI ranks > 0 write there too
  int ranks = 1;
  std::unique_ptr<SweepRemote> remote;  // rank 0's: the other MPI ranks
  const std::string identity = sweepIdentity(cases, base.model);  // the journal's (and every rank's) name of the sweep
#ifdef RNSIM_HAVE_MPI
  // under mpirun with more than one rank every rank has read and checked the files as above: rank
  // 0 goes on to run the sweep and write (remote), the others run the cases it hands them; their
  // identity must be rank 0's
  ranks = mpi::ranks();
  if (const int status = mpi::startSweepRanks(cases, model, identity, run, remote); status >= 0) return status;
#endif
  if (a.o.dry_run) {
    checkSweepCases(cases, model);  // every case checked as the run would, then the first few shown
    std::cout << cases.size() << " cases (combine " << (def.zip ? "zip" : "product") << ")\n";
    for (long long i = 0; i < std::min(cases.size(), 5LL); ++i) {
      std::cout << "case " << i << ":";
      for (const auto& [key, value] : cases.values(i)) std::cout << " --" << dashed(key) << " " << value.text;
      std::cout << "\n";
    }
    return 0;
  }
  io::installSignalCleanup();
  const auto t0 = std::chrono::steady_clock::now();
  // every case checked before anything is written (no journal for a sweep with a bad case)
  checkSweepCases(cases, model);
  run.cases_checked = true;
  if (a.o.force) ::unlink(journal_path.c_str());
  SweepJournal journal(journal_path, identity);
  // Ctrl-C: the running cases finish, the file is written, the journal kept. Not under mpirun with
  // more than one rank: mpirun forwards the signal to every rank and kills the job when one ends,
  // so rank 0 ends at once as before (its temporary file removed; the last snapshot and the
  // journal kept, from which the same command resumes)
  run.stop_on_signal = ranks == 1;
  if (a.keep_trajectories) {  // the cases' plan files (run.trajectories_dir), until the results file holds them
    if (a.o.force) removeTree(run.trajectories_dir);
    if (::mkdir(run.trajectories_dir.c_str(), 0755) != 0 && errno != EEXIST)
      throw IoError(run.trajectories_dir + ": cannot create the folder of the trajectories: " + std::strerror(errno));
  }
  std::vector<SweepRow> rows;
  long long ran = 0;  // by this command: the others came from the journal
  try {
    rows = runSweep(cases, model, run, &journal, [&](const std::vector<SweepRow>& done) {
      writeSweepFile(a.o.out, cases, done, /*complete=*/false, run.trajectories_dir);
    }, remote.get(), &ran);
  } catch (const SweepInterrupted& e) {
    std::cerr << "sweep: stopped by signal " << e.signal << ": " << e.finished_cases << " of " << cases.size()
              << " cases finished, in " << a.o.out << " (complete = false) and " << journal_path
              << "; the same command resumes\n";
    std::cout.flush();
    std::signal(e.signal, SIG_DFL);  // ends as the signal's default would, for the shell that sent it
    std::raise(e.signal);
    return 128 + e.signal;
  }
  SweepTiming timing;
  timing.cases_run = ran;
  timing.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  writeSweepFile(a.o.out, cases, rows, /*complete=*/true, run.trajectories_dir, &timing);
  journal.remove();  // the file holds every case now
  if (!run.trajectories_dir.empty()) removeTree(run.trajectories_dir);  // and every trajectory
  const double wall = timing.wall_seconds;
  nlohmann::json j;
  j["out"] = a.o.out;
  j["cases"] = rows.size();
  std::map<std::string, long long> reasons;
  long long reached = 0;
  for (const SweepRow& r : rows) {
    ++reasons[r.stop_reason];
    reached += r.goal_reached ? 1 : 0;
  }
  j["goal_reached"] = reached;
  j["cases_from_journal"] = static_cast<long long>(rows.size()) - ran;  // resumed: finished by an earlier run
  j["cases_run"] = ran;  // by this command
  j["ranks"] = ranks;  // MPI ranks (1: a threaded run)
  j["stop_reasons"] = reasons;
  j["wall_seconds"] = wall;
  j["cases_per_second"] = timing.casesPerSecond();  // of the cases run now, not those from the journal
  std::cout << std::setprecision(17) << j.dump() << "\n";
  return 0;
}

// ---- docs/cli.md ----

std::string cell(std::string text) {
  std::string out;
  for (char ch : text) {
    if (ch == '|') out += '\\';
    out += ch;
  }
  return out;
}

template <std::size_t N>
void frontRows(std::ostringstream& os, const FrontOption (&options)[N]) {
  for (const FrontOption& o : options)
    os << "| `--" << o.name << "` | " << o.type << " | " << (*o.default_text ? std::string(o.default_text) + " " : "")
       << "| | " << cell(o.help) << " |\n";
}

template <class Config>
void tableRows(std::ostringstream& os, const std::vector<OptionSpec<Config>>& table) {
  for (const auto& o : table) {
    const std::string name = o.has(kCliNegatedFlag) ? "--no-" + dashed(o.name) : o.cliName();
    const std::string type = o.typeText() + (o.unit.empty() ? "" : " (" + o.unit + ")");
    if (o.has(kCliNegatedFlag)) {  // e.g. --no-feedforward: the option's default is true
      os << "| `" << name << "` | flag | | | " << cell(negatedFlagHelp(o)) << " |\n";
      continue;
    }
    const std::string def = o.has(kRequired) ? "required" : o.default_text.empty() ? "none" : o.default_text;
    os << "| `" << name << "` | " << cell(type) << " | " << cell(def) << " | " << cell(o.rangeText()) << " | "
       << cell(o.help) << " |\n";
  }
}

const char* const kTableHead =
    "| option | type | default | range | help |\n|---|---|---|---|---|\n";

std::string optionsMarkdown() {
  std::ostringstream os;
  os << "# The rnsim command line\n\n"
        "<!-- Generated by `rnsim help-options --markdown` from the option tables (planning/options.cpp)\n"
        "     and the front end's own options (experiments/rnsim_main.cpp). Do not edit: the test\n"
        "     cli_docs_up_to_date fails when this file differs from the output. Regenerate with\n"
        "     build/rnsim help-options --markdown > docs/cli.md -->\n\n"
        "```\n"
        "rnsim inspect  --model FILE.urdf [--q LIST] [--json]\n"
        "rnsim plan     --model FILE.urdf --q0 LIST --qf LIST --out FILE.h5 [options] [--config FILE.yaml]\n"
        "rnsim simulate --plan PLAN.h5 --out SIM.h5 [options] [--config FILE.yaml]\n"
        "rnsim compose  FILE.yaml --out FILE.urdf\n"
        "rnsim sweep    FILE.yaml --out RESULTS.h5 [--threads N] [--dry-run] [options]\n"
        "rnsim --version        (or rnsim version: the versions of rnsim, its git revision, SUNDIALS,\n"
        "                        HDF5, Eigen, tinyxml2 and yaml-cpp)\n"
        "```\n\n"
        "Exit status: 0 success (plan: goal reached, also `reached_with_reaction` with\n"
        "--allow-reaction; simulate: the final joint angles within the plan's goal_tol of its final\n"
        "angles); 3 finished without reaching the goal (file written, the JSON summary on stdout says\n"
        "why); 2 bad input (one line on stderr naming the option or file and the problem, nothing\n"
        "written); 1 internal failure or the integrator giving up (one line on stderr).\n\n"
        "Lists are comma-separated; a value starting with a minus sign works in both spellings,\n"
        "`--q0=-0.5,0.2` and `--q0 -0.5,0.2`. Booleans: true/1/yes/on or false/0/no/off; a boolean\n"
        "option given alone is true (`--allow-reaction`). Numbers must\n"
        "be finite; each option's range is checked when it is given, and a bad value is reported as\n"
        "`--option: problem` (or `FILE: key 'name': problem` for the config file), followed by the\n"
        "option's name where the spelling differs (`--max-segments: max_segments: must be >= 1`).\n"
        "Checks that need the model (joint counts, limits, mimic joints) come after all options are\n"
        "read, from the command line or the config file alike, and name the field as the config file\n"
        "spells it (`qf: expected 12 joint values ...`). A list may not end with a comma.\n"
        "An empty value (`--q0=`) is an error of its own; an unknown command or option is named with\n"
        "the closest known one (`--max-segment`: did you mean `--max-segments`?). Defaults that\n"
        "follow the integrator are applied unless the option is given. The type column gives the\n"
        "unit in parentheses (`rad|m`: rad, m for prismatic joints); `--help` shows both.\n\n"
        "Results are never lost: plan, simulate and compose refuse an output that is one of their\n"
        "inputs (the same file, also through a symbolic or hard link) and an output that exists\n"
        "unless `--force` is given, before any work. The output is written under a temporary name\n"
        "(`OUT.part-PID-N`) and renamed when complete; SIGTERM, SIGINT and SIGHUP remove the\n"
        "temporary file and end the process with that signal. After `kill -9` a temporary file can\n"
        "remain, never a partial file under the output's name (docs/hdf5-layout.md says how to\n"
        "find them).\n\n";
  os << "## rnsim inspect\n\n" << kTableHead;
  frontRows(os, kInspectOptions);
  os << "\n## rnsim plan\n\n"
        "The config file (`--config`) takes the same keys with underscores (`max_segments: 20`, lists as\n"
        "`[a, b, ...]`) plus `model`, `out` and `force`; command-line options win. Relative paths in it\n"
        "(`model`, `out`) are relative to the config file's directory, so it works from any working\n"
        "directory; on the command line they are relative to the working directory. The plan file's\n"
        "/config group records every option but base_position and base_quaternion as an attribute of\n"
        "the same name, and the whole configuration as YAML (attribute yaml, with absolute paths;\n"
        "docs/hdf5-layout.md).\n\n"
     << kTableHead;
  frontRows(os, kPlanFrontOptions);
  tableRows(os, planOptions());
  os << "\n## rnsim simulate\n\n"
        "The config file (`--config`) takes the keys of this table with underscores plus `plan`, `out`\n"
        "and `force`, relative paths relative to its directory, as for plan; command-line options win.\n"
        "The simulation file's /config group records every option as an attribute of the same name\n"
        "(momentum_projection: whether it was used; q0_offset: the offset of every joint), plus plan,\n"
        "momentum_constraint and goal_tol, and the whole configuration as YAML (attribute yaml, with\n"
        "absolute paths), which `simulate --config` replays bit for bit.\n\n"
     << kTableHead;
  frontRows(os, kSimulateFrontOptions);
  tableRows(os, simulateOptions());
  os << "\n## rnsim compose\n\n"
        "Writes the one URDF a composition file describes: a base (a body given by mass and inertia\n"
        "or box size, or a base URDF) and arm URDFs mounted on it, every arm name prefixed (schema:\n"
        "docs/models.md). It is the text `inspect` and `plan` load when `--model` names the YAML\n"
        "file, checked as a model before it is written; a message about the model gives a line of\n"
        "this text. Prints a JSON summary (out, robot, joints, arms, total_mass).\n\n"
     << kTableHead << "| `FILE` | path | | | composition file (YAML; required, positional) |\n";
  frontRows(os, kComposeOptions);
  os << "\n## rnsim sweep\n\n"
        "Runs the cases of a sweep file (`base:` the options of plan as its config file takes them,\n"
        "`vary:` the axes, `combine`, `count`, `seed`, `run`, `outputs`; docs/sweeps.md) in process and writes one row\n"
        "per case to one HDF5 file; `mpirun -np R rnsim sweep ...` splits the cases over R MPI ranks\n"
        "(rank 0 writes). Prints a JSON summary (out, cases, goal_reached, stop_reasons, cases_from_journal,\n"
        "cases_run, ranks, wall_seconds, cases_per_second: of the cases_run, those run by this command).\n\n"
     << kTableHead << "| `FILE` | path | | | sweep file (YAML; required, positional) |\n";
  frontRows(os, kSweepOptions);
  return os.str();
}

// one line for a CLI11 parse error, in the form of every other bad input ("rnsim: error: --option:
// problem"); an unknown command or option is named with the closest known one ("rnsim: error:
// --max-segment: unknown option of rnsim plan; did you mean '--max-segments'?")
std::string parseErrorLine(const CLI::App& app, const std::vector<std::string>& args, const CLI::ParseError& e) {
  auto longNames = [](const CLI::App* a) {
    std::vector<std::string> names;
    for (const CLI::Option* o : a->get_options())
      for (const std::string& n : o->get_lnames()) names.push_back("--" + n);
    return names;
  };
  std::vector<std::string> commands;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App* a) { return !a->get_group().empty(); }))
    commands.push_back(sub->get_name());
  const CLI::App* scope = &app;
  std::string prefix = "rnsim";
  std::size_t i = 1;
  for (; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("-", 0) == 0) break;  // an option of the program itself
    CLI::App* sub = nullptr;
    try {
      sub = app.get_subcommand(a);
    } catch (const CLI::OptionNotFound&) {
      const std::string close = cli::closestName(a, commands);
      std::string line = "rnsim: error: " + a + ": unknown command";
      if (!close.empty()) line += "; did you mean '" + close + "'?";
      else {
        line += "; the commands are";
        for (std::size_t k = 0; k < commands.size(); ++k) line += (k ? ", " : " ") + commands[k];
      }
      return line;
    }
    scope = sub;
    prefix += " " + a;
    ++i;
    break;
  }
  std::vector<std::string> known = longNames(scope);
  known.push_back("--help");
  for (; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--") break;
    if (a.size() < 3 || a.compare(0, 2, "--") != 0) continue;
    const std::string name = a.substr(0, a.find('='));
    if (std::find(known.begin(), known.end(), name) != known.end()) continue;
    const std::string close = cli::closestName(name, known);
    return "rnsim: error: " + name + ": unknown option of " + prefix + (close.empty() ? "" : "; did you mean '" + close + "'?");
  }
  const std::string what = e.what();
  // CLI11: "Could not convert: --threads = abc"
  const std::string convert = "Could not convert: ";
  if (dynamic_cast<const CLI::ConversionError*>(&e) && what.rfind(convert, 0) == 0 && what.find(" = ") != std::string::npos) {
    const std::size_t eq = what.find(" = ");
    const std::string name = what.substr(convert.size(), eq - convert.size()), value = what.substr(eq + 3);
    std::string kind = "a valid value";
    for (const CLI::Option* o : scope->get_options())
      if (o->check_name(name)) {
        const std::string type = o->get_type_name();
        if (type.rfind("INT", 0) == 0) kind = "an integer";
        else if (type.rfind("NUMBER", 0) == 0) kind = "a number";
      }
    return "rnsim: error: " + name + ": '" + value + "' is not " + kind;
  }
  // CLI11: "The following argument was not expected: X" / "...arguments were not expected: X Y"
  // (in reverse order): listed in the order given
  if (dynamic_cast<const CLI::ExtrasError*>(&e) && what.find("expected: ") != std::string::npos) {
    std::istringstream words(what.substr(what.find("expected: ") + 10));
    std::vector<std::string> extras{std::istream_iterator<std::string>(words), std::istream_iterator<std::string>()};
    std::string listed;
    for (std::size_t k = 1; k < args.size(); ++k) {
      const auto at = std::find(extras.begin(), extras.end(), args[k]);
      if (at == extras.end()) continue;
      listed += (listed.empty() ? "" : " ") + args[k];
      extras.erase(at);
    }
    // stray numbers: most likely a list written with spaces
    const bool number = !listed.empty() && std::strchr("0123456789+-.", listed[0]) != nullptr;
    return "rnsim: error: unexpected argument" + std::string(listed.find(' ') != std::string::npos ? "s" : "") +
           " '" + listed + "' to " + prefix +
           (number ? " (a list is one argument, comma-separated without spaces: --q0=-0.5,0.2,...)" : "");
  }
  // CLI11: "--q0: At Most 1 required but received 2" (an option given twice)
  const std::string at_most = ": At Most 1 required but received ";
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) && what.find(at_most) != std::string::npos) {
    const std::string name = what.substr(0, what.find(at_most)), count = what.substr(what.find(at_most) + at_most.size());
    return "rnsim: error: " + name + " given " + (count == "2" ? std::string("twice") : count + " times") +
           " (each option once)";
  }
  // CLI11: "--model is required", "file is required" (the positional FILE)
  const std::string required = " is required";
  if (dynamic_cast<const CLI::RequiredError*>(&e) && what.size() > required.size() &&
      what.compare(what.size() - required.size(), required.size(), required) == 0) {
    const std::string name = what.substr(0, what.size() - required.size());
    if (name.rfind("--", 0) == 0) return "rnsim: error: " + name + ": required";
    if (name == "file") return "rnsim: error: FILE: required: the YAML file of " + prefix;
  }
  return "rnsim: error: " + what;
}

// a failed command: its one line on stderr and its exit status; under mpirun, before the ranks
// have agreed to run a sweep, every rank joins that agreement and rank 0 prints for all
int failed(int status, const std::string& line) {
#ifdef RNSIM_HAVE_MPI
  if (mpi::setupPending()) return mpi::agreeSetup(status, line);
#endif
  std::cerr << line << "\n";
  return status;
}

}  // namespace

int main(int argc, char** argv) {
#ifdef RNSIM_HAVE_MPI
  // started by mpirun / mpiexec only: MPI initialised, and ranks > 0 print nothing (rank 0 speaks)
  const mpi::Session mpi_session;
#endif
  CLI::App app{"rnsim: reactionless motion of free-floating multi-arm robots"};
  app.require_subcommand(1);

  InspectOptions io;
  CLI::App* inspect = app.add_subcommand(
      "inspect",
      "Print a model's joint order, arms, total mass and centre of mass, and at one configuration "
      "the generalized inertia H (blocks H_b 6x6, H_bm 6xN, H_m NxN) and the coupling matrices "
      "Ht_b (3x3) and Ht_bm (3xN per arm) with singular values. The base sits at the origin with "
      "identity attitude, so world axes are base axes.");
  inspect->add_option("--model", io.model, frontHelp(kInspectOptions, "model"))->required()->type_name("PATH");
  inspect->add_option("--q", io.q,
                      frontHelp(kInspectOptions, "q") +
                          ". Negative values: --q=-0.5,0.2 or --q -0.5,0.2")
      ->type_name("LIST rad|m");
  inspect->add_flag("--json", io.json, frontHelp(kInspectOptions, "json"));

  PlanArgs pa;
  CLI::App* plan = app.add_subcommand(
      "plan",
      "Plan a reactionless maneuver from q0 to a joint goal qf, or to Cartesian end-effector goals "
      "(--ee-goal): the paper's RNS segment (max-segments 1), Extended RNS, or shooting (--method "
      "shooting: a drive solved for the exact goal), integrated as one ODE with events; writes HDF5 "
      "and prints a JSON summary. Exit 0 goal reached, 3 finished without reaching it (file "
      "written), 2 bad input, 1 internal failure.");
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

  ComposeArgs ca;
  CLI::App* compose = app.add_subcommand(
      "compose",
      "Compose a model from a YAML file (a base body or base URDF, and arm URDFs with their mounts "
      "and name prefixes; docs/models.md) into one URDF file, the text `inspect` and `plan` load "
      "from that YAML file. Prints a JSON summary. Exit 0 written, 2 bad input (nothing "
      "written), 1 internal failure.");
  compose->add_option("file", ca.file, "composition file (YAML)")->required();
  compose->add_option("--out", ca.out, frontHelp(kComposeOptions, "out"))->type_name("PATH");
  compose->add_flag("--force", ca.force, frontHelp(kComposeOptions, "force"));

  SweepArgs wa;
  CLI::App* sweep = app.add_subcommand(
      "sweep",
      "Run many plans from one sweep file (base options, axes to vary, combined as a product or "
      "zipped; docs/sweeps.md) in process on worker threads (or, under mpirun, over MPI ranks), and write "
      "one row of results per case to one HDF5 file. Every case is checked before any runs. Exit 0 when every case ran (whatever "
      "its outcome: see the stop_reason column), 2 bad sweep file (nothing written), 1 internal failure.");
  sweep->add_option("file", wa.file, "sweep file (YAML)")->required();
  sweep->add_option("--out", wa.o.out, frontHelp(kSweepOptions, "out"))->type_name("PATH");
  sweep->add_option("--threads", wa.o.threads, frontHelp(kSweepOptions, "threads"))->type_name("INT");
  sweep->add_flag("--force", wa.o.force, frontHelp(kSweepOptions, "force"));
  sweep->add_flag("--dry-run", wa.o.dry_run, frontHelp(kSweepOptions, "dry-run"));
  sweep->add_flag("--keep-trajectories", wa.keep_trajectories, frontHelp(kSweepOptions, "keep-trajectories"));
  sweep->add_option("--snapshot-seconds", wa.o.snapshot_seconds, frontHelp(kSweepOptions, "snapshot-seconds"))
      ->type_name("NUMBER s");

  CLI::App* version = app.add_subcommand("version", "print the versions of rnsim and of its libraries (as --version)");
  app.set_version_flag("--version", [] { return cli::versionText(); },
                       "print the versions of rnsim, its git revision, and of SUNDIALS, HDF5, Eigen, "
                       "tinyxml2 and yaml-cpp, then exit");

  // maintainer's: docs/cli.md from the option tables (the test cli_docs_up_to_date diffs them)
  bool markdown = false;
  CLI::App* help_options = app.add_subcommand("help-options", "print every option of every command");
  help_options->group("");  // not listed in --help
  help_options->add_flag("--markdown", markdown, "as docs/cli.md (the only format)");

  std::vector<std::string> args = cli::joinNegativeValues(argc, argv);
  std::vector<const char*> cargs;
  for (const auto& s : args) cargs.push_back(s.c_str());
  if (args.size() == 1) {  // no command: the usage, as --help prints it, and the status of bad input
    app.name(args[0]);  // as parse names it for --help
    std::cerr << app.help();
    return 2;
  }
  try {
    cli::rejectEmptyValues(args);  // "--q0=": CLI11 would take the next argument as its value
    app.parse(static_cast<int>(cargs.size()), cargs.data());
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    std::cout << e.what();
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << parseErrorLine(app, args, e) << "\n";
    return 2;
  } catch (const InputError& e) {
    std::cerr << "rnsim: error: " << e.what() << "\n";
    return 2;
  }
#ifdef RNSIM_HAVE_MPI
  // under mpirun with more than one rank only sweep runs (its cases over the ranks)
  if (mpi::ranks() > 1 && !*sweep) {
    std::cerr << "rnsim " << app.get_subcommands().front()->get_name() << ": started by mpirun with "
              << mpi::ranks() << " ranks; only `rnsim sweep` runs across MPI ranks (run it without mpirun, or with -np 1)\n";
    return 2;
  }
#else
  // a build without MPI started as several ranks would run the same sweep once per rank, all
  // writing one output: refused (OMPI_COMM_WORLD_SIZE is set by OpenMPI's mpirun for each rank)
  if (const char* size = std::getenv("OMPI_COMM_WORLD_SIZE"); size && std::atoi(size) > 1) {
    std::cerr << "rnsim: started by mpirun with " << size << " ranks, but this rnsim is built without MPI "
              << "(cmake -DRNSIM_MPI=ON with libopenmpi-dev); run it without mpirun\n";
    return 2;
  }
#endif
  try {
    if (*version) {
      std::cout << cli::versionText();
      return 0;
    }
    if (*inspect) {
      runInspect(io, std::cout, std::cerr);
      return 0;
    }
    if (*simulate) return runSimulateCommand(sa);
    if (*compose) return runComposeCommand(ca);
    if (*sweep) return runSweepCommand(wa);
    if (*help_options) {
      std::cout << optionsMarkdown();
      return 0;
    }
    return runPlanCommand(pa);
  } catch (const InputError& e) {
    return failed(2, "rnsim: error: " + std::string(e.what()));
  } catch (const NumericalError& e) {
    // the integrator gave up (too much work, repeated convergence failures): not a bug, and not
    // bad input either; the message names the solver call, its flag and the time
    return failed(1, "rnsim: numerical failure: " + std::string(e.what()));
  } catch (const std::exception& e) {
    return failed(1, "rnsim: internal error: " + std::string(e.what()));
  }
}
