#pragma once
/// \file sweep.hpp
/// `rnsim sweep SWEEP.yaml`: many plans from one definition, run in process on worker threads,
/// one row of results per case in one HDF5 file (docs/sweeps.md).
///
/// A sweep file holds
///   base:    the options of `plan` exactly as `plan --config` takes them (the same reader and
///            validator; relative paths from the sweep file's folder)
///   vary:    axes, each a key of base with: a list of values; {linspace: [start, stop, count]};
///            {logspace: [start, stop, count]} (values, spaced geometrically); or uniform random
///            samples: {uniform: [low, high]} for a number, and for q0 / qf {uniform: limits}
///            (within the joint limits), {uniform: {low: [..], high: [..]}},
///            {uniform: {around: mid | [..], half_width: a}} (a box inside the limits) or
///            {uniform: {around: q0, half_width: a}} (qf = q0 + uniform(-a, a), kept inside the
///            limits)
///   combine: product (default: every combination, the first axis slowest) or zip (the axes side
///            by side, all of one length)
///   count:   the number of random samples (every random axis draws count of them; with product
///            they vary together, as one axis)
///   seed:    of the random samples (default 1): a sample depends on the seed, its axis' key and
///            its index among the samples only, not on the order the cases run in or on the
///            other axes
///   run:     plan (default) or plan+simulate: each plan is then simulated at torque level with
///            the options of the block
///   outputs: summary (default) or samples: each case evaluates every sample as `rnsim plan` does
///            (joint torques too), for the columns max_effort_limit_ratio and
///            shortest_tf_within_limits
///   simulate: the options of `simulate` exactly as `simulate --config` takes them (not plan, out,
///            force); its keys vary as simulate.KEY
/// Besides the keys of base, vary takes model variations, applied to the loaded Model (not to the
/// URDF text): model.base_mass_scale (the base body's mass and rotational inertia times this),
/// model.payload_mass (kg, a point mass at the origin of every end effector's frame) and
/// model.mount_offset.ARM ([x, y, z] m, added to the position of arm ARM's first joint on the
/// base, base axes).
/// Every case is expanded and validated before any runs.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/model.hpp"
#include "experiments/plan_config.hpp"
#include "planning/options.hpp"

namespace rnsim {

struct SweepAxis {
  enum class Kind { List, Linspace, Logspace, Uniform };
  std::string key;   ///< the option it varies ("tf", "q0")
  Kind kind = Kind::List;
  std::vector<std::string> values;  ///< List: the values as option text ("1,2,3" for a list)
  double start = 0.0, stop = 0.0;   ///< Linspace, Logspace; Uniform of a number: low, high
  long long count = 0;              ///< Linspace, Logspace: the number of values
  // Uniform of q0 / qf: a box [low, high] per joint, or around another key (relative_to)
  bool within_limits = false;         ///< {uniform: limits}
  std::vector<double> low, high;      ///< {low, high} or around a fixed centre (resolved)
  bool around_mid = false;            ///< around: mid (the middle of each joint's limits)
  std::vector<double> around;         ///< around: [..]
  std::string relative_to;            ///< around: q0 (qf only)
  double half_width = 0.0;
  bool random() const { return kind == Kind::Uniform; }
  bool vector() const { return key == "q0" || key == "qf"; }
  /// a model variation (model.KEY), a simulate option (simulate.KEY) or a plan option
  bool modelKey() const { return key.rfind("model.", 0) == 0; }
  bool simulateKey() const { return key.rfind("simulate.", 0) == 0; }
};

struct SweepDefinition {
  std::string file;  ///< the sweep file
  std::string text;  ///< its text, as read (written into the results)
  GivenValues base;
  std::vector<SweepAxis> axes;
  bool zip = false;
  long long count = 0;   ///< random samples
  std::uint64_t seed = 1;
  bool simulate = false;   ///< run: plan+simulate
  /// outputs: samples: every case evaluates each sample as `rnsim plan` does (torques too), for
  /// the effort ratio; summary (default): only what the other columns need
  bool samples = false;
  GivenValues simulate_base;  ///< the simulate: block
};

/// Reads and checks a sweep file (keys, shapes, axis kinds; not yet against the model); throws
/// InputError "FILE: key 'k': problem" and IoError for an unreadable file.
SweepDefinition readSweepFile(const std::string& path);

/// The cases of a definition over its model: their number, and case i as plan values.
class SweepCases {
 public:
  /// Checks the axes against the model (lengths, random boxes inside the joint limits); throws
  /// InputError "FILE: vary.KEY: problem". The model is kept by reference: it must outlive the
  /// cases.
  SweepCases(const SweepDefinition& def, const Model& model);
  long long size() const { return size_; }
  /// The plan values of case i: base with the varied keys set (deterministic in i).
  GivenValues values(long long i) const;
  /// The simulate values of case i: the simulate block with the varied simulate.KEY set.
  GivenValues simulateValues(long long i) const;
  /// True when an axis varies the model (model.KEY).
  bool variesModel() const;
  /// The model of case i: the shared one with the case's variations applied. Throws InputError
  /// "FILE: case I: vary.model.KEY: problem" for a variation the model refuses.
  Model modelOf(long long i) const;
  /// The value of axis a in case i, as option text.
  std::string axisValue(std::size_t a, long long i) const;
  const SweepDefinition& definition() const { return def_; }
  /// The model the cases were expanded for (before any model.KEY variation).
  const Model& model() const { return model_; }

 private:
  // index of axis a's element in case i
  long long elementOf(std::size_t a, long long i) const;
  std::vector<double> draw(std::size_t a, long long k, const std::vector<double>& centre) const;
  // a q0 / qf box's value for joint j: given for every joint, or (mimic models) for the joints
  // that mimic none
  double perJoint(const std::vector<double>& v, int j) const;

  SweepDefinition def_;  ///< a copy: the cases do not depend on the caller keeping it
  const Model& model_;
  long long size_ = 0;
  std::vector<long long> length_;  ///< per axis (random axes: count)
  std::vector<long long> stride_;  ///< product: per axis (random axes share one)
  std::vector<int> independent_;   ///< per joint: its place among the joints that mimic none (-1: a follower)
  int independent_count_ = 0;
};

/// One case's outcome: what the summary of `rnsim plan` gives, and how it ended.
struct SweepRow {
  long long index = 0;
  int exit_code = 0;          ///< as `rnsim plan` would: 0 goal reached, 3 not, 1 numerical failure,
                              ///< 2 a value the run itself refused (tf auto: the tf it chose)
  std::string stop_reason;    ///< the plan's, "numerical_failure" or "bad_input"
  std::string error;          ///< the failure's message, "" otherwise
  bool goal_reached = false;
  double goal_error = 0.0, max_attitude_deviation = 0.0, max_base_displacement = 0.0;
  double max_angular_momentum = 0.0, wall_seconds = 0.0;
  long long segments = 0, rhs_evaluations = 0;
  int worker = -1;
  // run: plan+simulate: the torque-level simulation of the plan (sim_exit_code -1 and zeros when
  // the plan failed, so there was nothing to simulate)
  bool simulated = false;        ///< the sweep simulates (these fields are columns)
  int sim_exit_code = -1;        ///< as `rnsim simulate` would: 0 goal reached, 3 not, 1 numerical failure, 2 refused
  std::string sim_stop_reason;   ///< completed, numerical_failure, bad_input, not_run
  std::string sim_error;
  double sim_goal_error = 0.0, sim_max_tracking_error = 0.0, sim_max_joint_torque = 0.0;
  double sim_max_effort_limit_ratio = 0.0, sim_max_attitude_deviation = 0.0, sim_max_base_displacement = 0.0;
  double sim_max_angular_momentum = 0.0, sim_wall_seconds = 0.0;
  long long sim_rhs_evaluations = 0;
  // method shooting (sweepShoots: base or an axis gives it): the solve's report. A case of method
  // rns has shooting_reason "not_run", one whose plan failed its stop_reason (numerical_failure,
  // bad_input), both with zeros in the numbers
  bool shooting_columns = false;  ///< the sweep can shoot (these fields are columns)
  std::string shooting_reason;    ///< goal_reached, max_iterations, shooting_singular, out_of_reach, ...
  long long shooting_iterations = 0, shooting_jacobian_rank = 0;
  double shooting_residual = 0.0, shooting_jacobian_sigma_ratio = 0.0;
  // Cartesian goals (sweepHasEndEffectorGoals): the end effectors' error at the plan's end, m or
  // rad (0 when the plan failed)
  bool ee_goal_column = false;
  double ee_goal_error = 0.0;
  // --allow-reaction (sweepAllowsReaction: base or an axis turns it on): PlanResult::reaction. A
  // case without it, or whose plan failed, has reactionless_stop_reason "not_run" or its
  // stop_reason, and zeros
  bool reaction_columns = false;          ///< the sweep can finish with reaction (these fields are columns)
  long long reaction_finish = 0;          ///< 1: the unprojected finish ran
  std::string reactionless_stop_reason;   ///< why the reactionless part ended
  double reactionless_goal_error = 0.0;   ///< what it left, rad|m
  double reaction_rotation = 0.0;         ///< the plan's end attitude against its start, rad
  double direct_move_rotation = 0.0;      ///< the direct move's (rns none, q0 to qf), rad
  // the further values of the plan's JSON summary (sweepSummaryColumns: filled from
  // planSummaryJson, so equal to `rnsim plan`'s; 0 or "not_run" where the summary has no value)
  double max_velocity_limit_ratio = 0.0, tf_used = 0.0, null_space_fraction = 0.0;
  long long steps = 0, samples = 0, frozen_blocks = 0, damped_rhs_evaluations = 0;
  bool sampled_columns = false;  ///< the sweep evaluates every sample (sweepEvaluatesSamples): these are columns
  double max_effort_limit_ratio = 0.0, shortest_tf_within_limits = 0.0;
  long long shooting_accepted_iterations = 0, shooting_integrations = 0, shooting_rhs_evaluations = 0;
  long long shooting_sensitivity_evaluations = 0, shooting_modes = 0, shooting_rns_segments = 0, shooting_segments = 0;
  long long shooting_residual_rows = 0, shooting_best_inside_limits = 0;
  long long shooting_line_segments = 0;  // Cartesian goals
  std::string shooting_line_reason = "not_run";
  double shooting_line_error = 0.0, shooting_line_min_singular_value = 0.0;
  double reactionless_max_attitude_deviation = 0.0, direct_move_max_attitude_deviation = 0.0;  // allow_reaction
  long long direct_move_goal_reached = 0, direct_move_turns_less = 0, finish_modes = 0, finish_iterations = 0;
  std::string finish_path = "not_run";
  double finish_cost_line = 0.0, finish_cost = 0.0, finish_rotation_line = 0.0, finish_rotation = 0.0, finish_tf = 0.0;
};

/// A column of the sweep table that is a value of the plan's JSON summary (planSummaryJson):
/// its name, the summary key (a JSON pointer, "/reaction/finish_cost"), and when the table has
/// it ("always", "outputs: samples", "method shooting", "ee_goal", "allow_reaction").
/// docs/hdf5-layout.md maps every summary key to its column (checked by sweep_test).
struct SweepSummaryColumn {
  const char* column;
  const char* key;
  const char* when;
};
/// Every column of the table taken from the plan's summary, in the table's order.
const std::vector<SweepSummaryColumn>& sweepSummaryColumns();

/// The sweep can run method shooting (base.method or a value of vary.method is shooting): its
/// table has the shooting_* columns.
bool sweepShoots(const SweepDefinition& d);
/// The sweep's goals are Cartesian (ee_goal in base or varied): its table has ee_goal_error.
bool sweepHasEndEffectorGoals(const SweepDefinition& d);
/// True when the sweep's base or one of its axes turns allow_reaction on.
bool sweepAllowsReaction(const SweepDefinition& definition);
/// The sweep's cases evaluate every sample as `rnsim plan` does (outputs: samples, or run:
/// plan+simulate): its table has max_effort_limit_ratio and shortest_tf_within_limits.
bool sweepEvaluatesSamples(const SweepDefinition& d);

struct SweepOptions {
  std::string out;
  int threads = 0;    ///< 0: every core
  bool force = false;
  bool dry_run = false;
  double snapshot_seconds = 10.0;  ///< with a journal: the results file is rewritten this often
  /// SIGINT, SIGTERM and SIGHUP stop the sweep cleanly (SweepInterrupted); a second one ends the
  /// process as before (the temporary-file cleanup of experiments/io/temp_files.hpp)
  bool stop_on_signal = false;
  /// --keep-trajectories: each case's plan is written to DIR/case-I.h5 (plan file layout, written
  /// whole before its row is journalled; a journalled case without its file runs again; a case whose plan failed has none), and the
  /// complete results file copies them into /trajectories/I. Empty: no trajectories.
  std::string trajectories_dir;
  /// the caller ran checkSweepCases already (runSweep checks every case first otherwise)
  bool cases_checked = false;
};

/// Thrown by runSweep when a signal stopped it (SweepOptions::stop_on_signal): no case was being
/// started any more, the running ones finished and were journalled, and the last snapshot holds
/// every finished case. signal is the one that stopped it.
struct SweepInterrupted : std::runtime_error {
  SweepInterrupted(int sig, long long finished)
      : std::runtime_error("interrupted"), signal(sig), finished_cases(finished) {}
  int signal;
  long long finished_cases;
};

/// The journal of a sweep, OUT.journal beside the results file: an append-only text file, a
/// header line naming the sweep (a digest of its text, its model file and its case count), then
/// one line per finished case: the row as JSON (numbers that read back bitwise) and a CRC-32 of
/// it. A line cut by kill -9 or damaged fails its CRC and is dropped: that case runs again.
class SweepJournal {
 public:
  /// Opens (or creates) the journal at path for the sweep whose identity is `id`; throws
  /// InputError "PATH: the journal of another sweep ..." when its header names another sweep.
  SweepJournal(const std::string& path, const std::string& id);
  ~SweepJournal();
  SweepJournal(const SweepJournal&) = delete;
  SweepJournal& operator=(const SweepJournal&) = delete;
  /// The rows the journal held when opened (valid lines only, first of each case).
  const std::vector<SweepRow>& recovered() const { return recovered_; }
  /// Appends one row (thread-safe: one write(2) of the whole line under a lock).
  void append(const SweepRow& row);
  /// Removes the journal (the results file is complete).
  void remove();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::vector<SweepRow> recovered_;
  struct Lock;
  std::unique_ptr<Lock> lock_;
};

/// Runs case i (its configuration checked first): a row whatever the outcome (a case's own
/// numerical failure or a value its run refuses is a row, with exit_code 1 or 2). Thread-safe
/// over a shared read-only model and cases; worker is recorded in the row.
/// With trajectory_path, the plan is also written there (plan file layout).
SweepRow runSweepCase(const SweepCases& cases, const Model& model, long long i, int worker,
                      const std::string& trajectory_path = "");
/// DIR/case-I.h5: the file of case i's plan with --keep-trajectories.
std::string sweepTrajectoryPath(const std::string& dir, long long i);

/// A row as one line of text (JSON whose numbers read back bitwise) and back; sweepRowFromText
/// throws std::exception for a text that is not a row. The journal's lines and MPI's messages.
std::string sweepRowText(const SweepRow& row);
SweepRow sweepRowFromText(const std::string& text);

/// Cases run elsewhere (MPI ranks): runSweep's main thread calls poll() every millisecond while
/// the sweep runs. poll hands out case indices with take() (-1: none left) and delivers rows with
/// finish(row) (journalled and counted as a local worker's). outstanding() is the number of cases
/// taken and not finished: runSweep ends when none are left to take and none are outstanding,
/// then calls stop(). A rank lost throws from poll (the sweep stops; the journal keeps what
/// finished).
class SweepRemote {
 public:
  virtual ~SweepRemote() = default;
  virtual void poll(const std::function<long long()>& take, const std::function<void(SweepRow&&)>& finish) = 0;
  virtual long long outstanding() const = 0;
  virtual void stop() = 0;
};

/// Checks every case as `rnsim plan` checks its options; throws InputError "FILE: case I: ..."
/// for the first bad one.
void checkSweepCases(const SweepCases& cases, const Model& model);

/// The identity of a sweep for its journal: a digest of the sweep file's text, of its model
/// file's bytes and of the number of cases.
std::string sweepIdentity(const SweepCases& cases, const std::string& model_path);

/// Runs every case not already in `done` (threads: one worker each, pulling case indices; the
/// model is loaded once and shared read-only: runPlan builds its own workspaces and integrator),
/// appending each finished row to the journal (if any) and calling snapshot(rows so far) every
/// o.snapshot_seconds from the main thread. Progress on stderr. Returns the rows in case order.
/// With remote, cases are also handed to it (o.threads local workers besides). cases_run (if
/// given) receives the number of cases this call ran (the others came from the journal).
std::vector<SweepRow> runSweep(const SweepCases& cases, const Model& model, const SweepOptions& o,
                               SweepJournal* journal = nullptr,
                               const std::function<void(const std::vector<SweepRow>&)>& snapshot = {},
                               SweepRemote* remote = nullptr, long long* cases_run = nullptr);

/// How long the command that completed a sweep ran, for the complete results file's root
/// attributes wall_seconds, cases_run and cases_per_second (cases_run / wall_seconds: the cases
/// that command ran, not those a resumed sweep took from its journal).
struct SweepTiming {
  double wall_seconds = 0.0;
  long long cases_run = 0;
  double casesPerSecond() const { return wall_seconds > 0.0 ? static_cast<double>(cases_run) / wall_seconds : 0.0; }
};

/// Writes the results file (format rnsim.sweep, version 1): root attributes, the sweep text, and
/// /cases: one dataset per column (docs/sweeps.md), the rows given (in case order; a snapshot
/// holds the finished ones only: the root attribute complete says which). Temporary name,
/// renamed when complete.
/// With trajectories_dir (and complete), /trajectories/I holds a copy of each case's plan file
/// (sweepTrajectoryPath), in the plan layout (docs/hdf5-layout.md); a snapshot holds none (root
/// attribute trajectories says where they are until the end).
/// With timing, the root attributes wall_seconds, cases_run and cases_per_second.
void writeSweepFile(const std::string& path, const SweepCases& cases, const std::vector<SweepRow>& rows,
                    bool complete = true, const std::string& trajectories_dir = "", const SweepTiming* timing = nullptr);

}  // namespace rnsim
