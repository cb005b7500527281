#pragma once
/// \file plan_output.hpp
/// Writes a plan to HDF5, trajectory layout version 1 (docs/hdf5-layout.md).
#include <string>

#include "experiments/io/h5.hpp"
#include "experiments/plan_config.hpp"
#include "planning/options.hpp"
#include "planning/planner.hpp"

namespace rnsim {

/// The run's configuration as YAML text (the keys of `rnsim plan --config`).
std::string configToYaml(const PlanJob& job);

/// Writes the whole file under a temporary name and renames it to path when complete.
/// Throws IoError naming the path on failure (nothing is left under path then).
void writePlanFile(const std::string& path, const Model& model, const PlanJob& job,
                   const PlanResult& result);

/// The /model group shared by plan and simulation files: the URDF text, joint, end-effector and
/// arm names, model name, source and total mass.
void writeModelGroup(h5::Group& parent, const Model& model);

/// The root attributes that name the layout and the software: format ("rnsim.trajectory"),
/// format_version (1), software, software_version, git_revision.
void writeFormatAttributes(h5::Group& root);

/// The summary attributes plan and simulation files share (a PlanResult or SimulateResult):
/// goal_reached, stop_reason, goal_error, max_attitude_deviation, max_base_displacement,
/// final_base_displacement, max_angular_momentum, max_linear_momentum,
/// max_quaternion_norm_error, rhs_evaluations, wall_seconds.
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
  root.setAttribute("wall_seconds", r.wall_seconds);
}

/// The /segments integrator statistics, one (S) dataset each: steps, rhs_evaluations,
/// rhs_evaluations_jacobian, jacobian_evaluations, error_test_failures, nonlinear_iterations,
/// nonlinear_convergence_failures, projection_evaluations.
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

/// Writes a (T, width) dataset from one vector per sample: row i is get(i) (anything an
/// Eigen::VectorXd can be built from; width from row 0). For outputs, not hot paths.
template <class Get>
void writeVectorRows(h5::Group& g, const std::string& name, std::size_t rows,
                     const std::string& units, Get&& get) {
  const std::size_t width = rows ? static_cast<std::size_t>(VecX(get(0)).size()) : 0;
  h5::writeRows(g, name, rows, width, {rows, width}, units, [&](std::size_t i, double* o) {
    const VecX v = get(i);
    for (std::size_t k = 0; k < width; ++k) o[k] = v[static_cast<Eigen::Index>(k)];
  });
}

/// Writes a (T) dataset from one number per sample, get(i).
template <class Get>
void writeScalarRows(h5::Group& g, const std::string& name, std::size_t rows,
                     const std::string& units, Get&& get) {
  h5::writeRows(g, name, rows, 1, {rows}, units, [&](std::size_t i, double* o) { o[0] = get(i); });
}

/// Writes a (T, C, R) dataset from one R x C matrix per sample (e.g. end-effector positions,
/// 3 x E per sample, as (T, E, 3)).
inline void writeMatrixRows(h5::Group& g, const std::string& name, const std::vector<Mat3X>& m,
                            const std::string& units) {
  const std::size_t T = m.size(), C = T ? static_cast<std::size_t>(m[0].cols()) : 0;
  h5::writeRows(g, name, T, 3 * C, {T, C, 3}, units, [&](std::size_t i, double* o) {
    for (std::size_t c = 0; c < C; ++c)
      for (int k = 0; k < 3; ++k) o[c * 3 + k] = m[i](k, static_cast<Eigen::Index>(c));
  });
}

/// The base-pose series of /trajectory from states whose first 7 entries are the base pose
/// [r0, q0 (w x y z)]: base_position (T, 3, m), base_orientation (T, 4), attitude_deviation (T,
/// rad: rotation angle from the attitude at the first sample) and base_displacement (T, m:
/// |r0 - r0 at the first sample|).
void writeBasePoseRows(h5::Group& g, const std::vector<VecX>& state);

/// Software version, and the git revision of the source tree at build time ("-dirty" when tracked
/// files had uncommitted changes, "unknown" outside a git checkout).
const char* rnsimVersion();
const char* rnsimGitRevision();

}  // namespace rnsim
