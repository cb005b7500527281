#pragma once
/// \file simulate.hpp
/// `rnsim simulate`'s files: the plan read back from HDF5 (from `rnsim plan`) as the planning
/// library's PlannedMotion, and the simulation written as trajectory layout version 1 plus
/// /trajectory/joint_torque and /trajectory/tracking_error (docs/hdf5-layout.md). The simulation
/// itself is planning/simulation.hpp.
#include <map>
#include <string>
#include <vector>

#include "engine/model.hpp"
#include "experiments/io/h5.hpp"
#include "experiments/trajectory_writer.hpp"
#include "planning/simulation.hpp"

namespace rnsim {

/// The plan as read back from its file.
struct PlanFile : PlannedMotion {
  std::string path, urdf;
  /// the joints the plan's model had locked at load (/model/locked_joint_names and
  /// locked_joint_values; none in files written before they existed), rad or m
  std::map<std::string, double> locked;
  /// /model/joint_names (empty when the file has none): the joints the rebuilt model must have
  std::vector<std::string> joint_names;
  /// every sample's base state and momentum (/trajectory/base_*, linear_momentum,
  /// angular_momentum, world axes), which modelOfPlan checks against the model
  std::vector<Vec3> base_position, base_linear_velocity, base_angular_velocity, linear_momentum, angular_momentum;
  std::vector<Vec4> base_orientation;
  /// the plan had Cartesian goals (/config/ee_goal) and every segment its own drive (no RNS
  /// segment, no finish): its /config/qf is where the shooting solve put the joints, not a goal
  /// the user gave or one a segment drives toward, and may lie outside the limits (the timed
  /// plan then stops at the limit, joint_limit)
  bool cartesian_goal = false;
};

/// Where a plan is: a plan file, or a group of a sweep's results file that holds one (the case a
/// sweep kept with --keep-trajectories, "SWEEP.h5:/trajectories/I": the group's path after a
/// colon). The text names a file as a whole when that file exists (a path with ":/" in it), else
/// it is split at its last ":/".
struct PlanLocation {
  std::string file;
  std::string group;  ///< "/trajectories/I"; "" for a plan file (its root)
};
PlanLocation planLocation(const std::string& plan_path);

/// The plan's file must be readable before any work (cli::checkInputFile): throws IoError
/// "WHERE: PATH: cannot open the plan file" (for FILE:/GROUP naming FILE too).
void checkPlanInput(const std::string& plan_path, const std::string& where);

/// Reads a plan file (or the plan a sweep kept: PlanLocation; its messages name
/// "SWEEP.h5:/trajectories/I") and checks everything simulate takes from it: every dataset and attribute
/// read must be there with its type and shape (N joints from /model/joint_names, else from
/// /trajectory/joint_position), hold finite values, times that do not decrease and lie within
/// the segments, unit base quaternions, a data size the file holds, and /config values that pass
/// the plan option table's checks (as on the command line). A simulation file or a plan of 0
/// segments is refused saying so. Throws IoError / InputError "FILE: /dataset: problem".
PlanFile readPlanFile(const std::string& path);

/// The plan's model rebuilt from its URDF text with its locked joints (parseUrdfString with
/// UrdfOptions{plan.locked}); source names it in messages. Throws ModelError from the parser, and
/// InputError naming the plan file when the rebuilt model's joints are not the file's
/// /model/joint_names, when the plan's first sample or goal (/config/qf; not for Cartesian goals,
/// PlanFile::cartesian_goal) lies outside the joint limits, when a sample lies more than 1e-6 beyond them, or when a sample's state (base
/// orientation and twist, joint positions and rates) does not carry the momentum the file
/// records for it (the plan recomputed it from that same state: an edited rate or momentum).
Model modelOfPlan(const PlanFile& plan, const std::string& source);

/// Writes a simulation file while the simulation runs (a SimulationSampleSink: each sample is
/// appended to /trajectory as it is produced, held or spilled as PlanFileWriter's), the rest by
/// finish(), as PlanFileWriter: temporary
/// name until finish() completes, removed when destroyed before.
class SimulationFileWriter : public SimulationSampleSink {
 public:
  /// `samples`: as PlanFileWriter's (known: contiguous /trajectory datasets of that size).
  SimulationFileWriter(const std::string& path, const Model& model, long long samples = TrajectoryWriter::kStreamed);
  SimulationFileWriter(const SimulationFileWriter&) = delete;  // its series refer to its own members
  SimulationFileWriter& operator=(const SimulationFileWriter&) = delete;
  void sample(double t, const VecX& state, const VecX& accel, const FreeFloatingSample& sample) override;
  /// `config` as given (rtol auto as auto: /config/yaml records it so, the attributes the values
  /// used, SimulateConfig::resolvedFor).
  void finish(const Model& model, const PlanFile& plan, const SimulateConfig& config,
              const SimulateResult& result);

 private:
  int n_;
  h5::File file_;
  h5::Group trajectory_group_;
  TrajectoryWriter rows_;
  TrajectoryWriter::Series &torque_, &tracking_, &energy_;
};

/// Writes a result whose samples were kept in memory, through SimulationFileWriter.
void writeSimulationFile(const std::string& path, const Model& model, const PlanFile& plan,
                         const SimulateConfig& config, const SimulateResult& result);

}  // namespace rnsim
