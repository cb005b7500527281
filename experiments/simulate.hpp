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
};

/// Reads a plan file; throws IoError / InputError naming the file and the missing or bad part.
PlanFile readPlanFile(const std::string& path);

/// The plan's model rebuilt from its URDF text with its locked joints (parseUrdfString with
/// UrdfOptions{plan.locked}); source names it in messages. Throws ModelError from the parser, and
/// InputError naming the plan file when the rebuilt model's joints are not the file's
/// /model/joint_names.
Model modelOfPlan(const PlanFile& plan, const std::string& source);

/// Writes a simulation file while the simulation runs (a SimulationSampleSink: each sample is
/// appended to /trajectory as it is produced), the rest by finish(), as PlanFileWriter: temporary
/// name until finish() completes, removed when destroyed before.
class SimulationFileWriter : public SimulationSampleSink {
 public:
  SimulationFileWriter(const std::string& path, const Model& model);
  SimulationFileWriter(const SimulationFileWriter&) = delete;  // its series refer to its own members
  SimulationFileWriter& operator=(const SimulationFileWriter&) = delete;
  void sample(double t, const VecX& state, const VecX& accel, const FreeFloatingSample& sample) override;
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
