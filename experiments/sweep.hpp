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
///   run:     plan (the only kind so far)
/// Every case is expanded and validated before any runs.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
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
};

struct SweepDefinition {
  std::string file;  ///< the sweep file
  std::string text;  ///< its text, as read (written into the results)
  GivenValues base;
  std::vector<SweepAxis> axes;
  bool zip = false;
  long long count = 0;   ///< random samples
  std::uint64_t seed = 1;
  std::string run = "plan";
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
  /// The values of case i: base with the varied keys set (deterministic in i).
  GivenValues values(long long i) const;
  /// The value of axis a in case i, as option text.
  std::string axisValue(std::size_t a, long long i) const;
  const SweepDefinition& definition() const { return def_; }

 private:
  // index of axis a's element in case i
  long long elementOf(std::size_t a, long long i) const;
  std::vector<double> draw(std::size_t a, long long k, const std::vector<double>& centre) const;

  SweepDefinition def_;  ///< a copy: the cases do not depend on the caller keeping it
  const Model& model_;
  long long size_ = 0;
  std::vector<long long> length_;  ///< per axis (random axes: count)
  std::vector<long long> stride_;  ///< product: per axis (random axes share one)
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
};

struct SweepOptions {
  std::string out;
  int threads = 0;    ///< 0: every core
  bool force = false;
  bool dry_run = false;
  double snapshot_seconds = 10.0;  ///< with a journal: the results file is rewritten this often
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
SweepRow runSweepCase(const SweepCases& cases, const Model& model, long long i, int worker);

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
/// With remote, cases are also handed to it (o.threads local workers besides).
std::vector<SweepRow> runSweep(const SweepCases& cases, const Model& model, const SweepOptions& o,
                               SweepJournal* journal = nullptr,
                               const std::function<void(const std::vector<SweepRow>&)>& snapshot = {},
                               SweepRemote* remote = nullptr);

/// Writes the results file (format rnsim.sweep, version 1): root attributes, the sweep text, and
/// /cases: one dataset per column (docs/sweeps.md), the rows given (in case order; a snapshot
/// holds the finished ones only: the root attribute complete says which). Temporary name,
/// renamed when complete.
void writeSweepFile(const std::string& path, const SweepCases& cases, const std::vector<SweepRow>& rows,
                    bool complete = true);

}  // namespace rnsim
