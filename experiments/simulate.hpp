#pragma once
/// \file simulate.hpp
/// `rnsim simulate`'s files: the plan read back from HDF5 (from `rnsim plan`) as the planning
/// library's PlannedMotion, and the simulation written as trajectory layout version 1 plus
/// /trajectory/joint_torque and /trajectory/tracking_error (docs/hdf5-layout.md). The simulation
/// itself is planning/simulation.hpp.
#include <string>

#include "planning/simulation.hpp"

namespace rnsim {

/// The plan as read back from its file.
struct PlanFile : PlannedMotion {
  std::string path, urdf;
};

/// Reads a plan file; throws IoError / InputError naming the file and the missing or bad part.
PlanFile readPlanFile(const std::string& path);

/// Writes the result (temporary name, renamed when complete).
void writeSimulationFile(const std::string& path, const Model& model, const PlanFile& plan,
                         const SimulateConfig& config, const SimulateResult& result);

}  // namespace rnsim
