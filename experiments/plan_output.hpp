#pragma once
/// \file plan_output.hpp
/// Writes a plan to HDF5, trajectory layout version 1 (docs/hdf5-layout.md).
#include <string>
#include <ostream>

#include "experiments/io/h5.hpp"
#include "experiments/trajectory_writer.hpp"
#include "experiments/plan_config.hpp"
#include "planning/options.hpp"
#include "planning/planner.hpp"

namespace rnsim {

/// The run's configuration as YAML text (the keys of `rnsim plan --config`); model and out as
/// absolute paths (relative ones are relative to the working directory of the run).
std::string configToYaml(const PlanJob& job);
/// One line "name: value\n" of such a YAML text, the value as the config file takes it (numbers
/// in 17 digits, a Number's keyword as it is, lists as [a, b], Text quoted).
void writeOptionYaml(std::ostream& os, const std::string& name, const OptionValue& value);
/// p made absolute against the working directory ("" stays "").
std::string absolutePath(const std::string& p);

/// Writes a plan file while the plan runs: each sample is appended to /trajectory as runPlan
/// produces it (a PlanSampleSink: held in memory up to TrajectoryWriter::kHeldBytes, then
/// spilled to the file, so memory does not grow with the number of samples), the rest (summary,
/// model, config, segments) by finish(). The file is written under a temporary name and
/// appears under path only when finish() completes; destroyed before that (an error, a failed run)
/// the temporary file is removed and nothing is left under path. Throws IoError naming the path.
class PlanFileWriter : public PlanSampleSink {
 public:
  /// `samples`: how many samples will come, when known before the first (writePlanFile: a run
  /// too long to hold is then written contiguous, of exactly that size); by default unknown (a
  /// run too long to hold spills into chunked datasets that grow).
  /// `line`: the plan's samples record sigma_min(J P) (PlanConfig::recordsLineSigma: Cartesian
  /// goals): they go to /trajectory/line_min_singular_value.
  PlanFileWriter(const std::string& path, const Model& model, long long samples = TrajectoryWriter::kStreamed,
                 bool line = false);
  PlanFileWriter(const PlanFileWriter&) = delete;  // its series refer to its own members
  PlanFileWriter& operator=(const PlanFileWriter&) = delete;
  void sample(double t, const VecX& state, const ReactionlessSample& sample, int event) override;
  /// model and job must be those the plan ran with (same joints as the constructor's model).
  void finish(const Model& model, const PlanJob& job, const PlanResult& result);

 private:
  int joints_;
  h5::File file_;
  h5::Group trajectory_group_;
  TrajectoryWriter rows_;
  TrajectoryWriter::Series& sigma_;
  TrajectoryWriter::Series& event_;
  TrajectoryWriter::Series* line_sigma_ = nullptr;
};

/// Writes a plan whose samples were kept in memory (runPlan without a sink), through
/// PlanFileWriter.
void writePlanFile(const std::string& path, const Model& model, const PlanJob& job,
                   const PlanResult& result);

/// The /model group shared by plan and simulation files: the URDF text, joint names, types and
/// units, position, velocity and effort limits (+-inf where none), mimic relations (leader name or
/// "", multiplier, offset), the joints locked at load (names, values; possibly none),
/// end-effector and arm names, model name, source and total mass (docs/hdf5-layout.md).
void writeModelGroup(h5::Group& parent, const Model& model);

/// The units of a maximum over joints of their position errors (goal_error): "rad" or "m" when
/// every joint is of one kind, else a text saying it mixes both.
std::string maxOverJointsUnits(const std::vector<JointType>& types);

/// The root attributes that name the layout and the software: format ("rnsim.trajectory" for
/// plan and simulation files, "rnsim.sweep" for sweep results), format_version (1), software,
/// software_version, git_revision.
void writeFormatAttributes(h5::Group& root, const char* format = "rnsim.trajectory");

/// The summary attributes plan and simulation files share (a PlanResult or SimulateResult):
/// goal_reached, stop_reason, goal_error, max_attitude_deviation, max_base_displacement,
/// final_base_displacement, max_angular_momentum, max_linear_momentum,
/// max_quaternion_norm_error, rhs_evaluations, steps, wall_seconds.
template <class Result>
void writeSummaryAttributes(h5::Group& root, const Result& r) {
  root.setAttribute("goal_reached", r.goal_reached);
  root.setAttribute("stop_reason", toString(r.stop_reason));
  root.setAttribute("goal_error", r.goal_error);
  root.setAttribute("max_attitude_deviation", r.max_attitude_deviation);
  root.setAttribute("max_base_displacement", r.max_base_displacement);
  root.setAttribute("final_base_displacement", r.final_base_displacement);
  root.setAttribute("max_angular_momentum", r.max_angular_momentum);
  root.setAttribute("max_linear_momentum", r.max_linear_momentum);
  root.setAttribute("max_quaternion_norm_error", r.max_quaternion_norm_error);
  root.setAttribute("rhs_evaluations", static_cast<long long>(r.rhs_evaluations));
  root.setAttribute("steps", static_cast<long long>(r.stats.steps));
  root.setAttribute("wall_seconds", r.wall_seconds);
}

/// The /segments integrator statistics, one (S) int dataset per counter of IntegratorStats
/// (kIntegratorStatsFields: its file name, and its help text as the attribute "help").
void writeSegmentStats(h5::Group& segments, const std::vector<IntegratorStats>& stats);

/// One /config attribute per row of an option table (planOptions(), simulateOptions()) but the
/// kNoAttribute ones, named as the row, with the value the files record (OptionSpec::fileValue):
/// Number as double, Integer as int64, Bool as bool, Choice as string, NumberList as a double
/// array.
void writeOptionAttribute(h5::Group& config, const std::string& name, const OptionValue& value);
template <class Config>
void writeOptionAttributes(h5::Group& config, const std::vector<OptionSpec<Config>>& table, const Config& c) {
  for (const auto& o : table)
    if (!o.has(kNoAttribute)) writeOptionAttribute(config, o.name, o.fileValue(c));
}

/// Software version, and the git revision of the source tree at build time ("-dirty" when tracked
/// files had uncommitted changes, "unknown" outside a git checkout).
const char* rnsimVersion();
const char* rnsimGitRevision();

}  // namespace rnsim
