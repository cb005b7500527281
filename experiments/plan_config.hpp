#pragma once
/// \file plan_config.hpp
/// Reading a PlanConfig from YAML (`rnsim plan --config FILE.yaml`); the keys are the long
/// command-line option names with '_' for '-' (docs/cli.md).
#include <map>
#include <set>
#include <string>
#include <vector>

#include "planning/options.hpp"
#include "planning/planner.hpp"

namespace rnsim {

/// What `rnsim plan` runs: the planner's values and the files the front end reads and writes.
struct PlanJob {
  std::string model;        ///< URDF path
  std::string out;          ///< HDF5 output path
  std::string config_file;  ///< the YAML file the run came from, if any
  PlanConfig plan;
  std::map<std::string, double> locked;  ///< joints locked at load (--lock, YAML locked:)
};

/// The values of a YAML mapping (keys: planOptions() and model, out), each with where it came
/// from ("FILE: key 'k'"); lists as [a, b, ...]. Unknown keys, wrong shapes and unreadable files
/// throw InputError / IoError "FILE: key 'k': problem".
GivenValues readYamlConfig(const std::string& path);

/// "j1=0.5;j2=-1" -> {j1: 0.5, j2: -1}; throws InputError "WHERE: problem".
std::map<std::string, double> parseLockedJoints(const std::string& text, const std::string& where);
std::string formatLockedJoints(const std::map<std::string, double>& locked);

/// Sets model, out and locked, and the planner's values through planOptions() (in the table's order, so
/// that integrator bdf brings nonlinear_solver newton and projection true unless they are given).
/// Throws InputError "WHERE: problem" for a bad value.
void applyPlanValues(PlanJob& job, const GivenValues& given);

/// readYamlConfig + applyPlanValues; sets job.config_file. Returns the keys the file set.
std::set<std::string> applyYamlConfig(const std::string& path, PlanJob& job);

/// Every configuration key, in documentation order: model, out, locked, then planOptions()'s names.
const std::vector<std::string>& configKeys();

}  // namespace rnsim
