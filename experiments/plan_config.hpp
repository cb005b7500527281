#pragma once
/// \file plan_config.hpp
/// Reading a PlanConfig from YAML (`rnsim plan --config FILE.yaml`), and the options of
/// `rnsim simulate --config FILE.yaml` through the same reader; the keys are the long
/// command-line option names with '_' for '-' (docs/cli.md). Relative file paths in a
/// configuration file (model, out, plan) are relative to the file's directory.
#include <map>
#include <set>
#include <string>
#include <vector>

#include "planning/options.hpp"
#include "planning/planner.hpp"

namespace YAML {
class Node;
}

namespace rnsim {

/// What `rnsim plan` runs: the planner's values and the files the front end reads and writes.
struct PlanJob {
  std::string model;        ///< URDF path
  std::string out;          ///< HDF5 output path
  std::string config_file;  ///< the YAML file the run came from, if any
  PlanConfig plan;
  std::map<std::string, double> locked;  ///< joints locked at load (--lock, YAML locked:)
  bool force = false;  ///< replace an existing output file (--force, YAML force:); last, for aggregate initialisers
};

/// What a configuration file may hold.
struct ConfigSchema {
  std::vector<std::string> keys;       ///< every key accepted, in documentation order
  std::set<std::string> mapping_keys;  ///< keys whose value may be a mapping {name: value or list}
  std::set<std::string> path_keys;     ///< file paths: relative ones are taken from the file's directory
  std::set<std::string> scalar_keys;   ///< one value (a number, bool, choice or path): a list is refused
};
/// `rnsim plan --config`: model, out, force, locked, then planOptions()'s names; arms and locked
/// may be mappings; model and out are paths.
const ConfigSchema& planConfigSchema();
/// `rnsim simulate --config`: plan, out, force, then simulateOptions()'s names; plan and out are
/// paths.
const ConfigSchema& simulateConfigSchema();

/// The values of a YAML mapping (keys: schema.keys), each with where it came from ("FILE: key
/// 'k'"); lists as [a, b, ...], a mapping {name: [a, b] or value} as "name=a,b;..." for the
/// schema's mapping keys, a relative path of a path key prefixed with the file's directory.
/// Unknown keys, wrong shapes and unreadable files throw InputError / IoError
/// "FILE: key 'k': problem".
GivenValues readYamlConfig(const std::string& path, const ConfigSchema& schema);
/// readYamlConfig(path, planConfigSchema()).
GivenValues readYamlConfig(const std::string& path);
/// The values of one YAML mapping of a file (path, for messages and relative paths), as
/// readYamlConfig reads its top level; keys are named prefix + key in messages ("base.tf").
GivenValues readYamlMapping(const YAML::Node& map, const std::string& path, const std::string& prefix,
                            const ConfigSchema& schema);

/// A bool as the option table reads one (true/1/yes/on, false/0/no/off); throws InputError
/// "WHERE: problem".
bool parseBoolText(const std::string& text, const std::string& where);

/// "j1=0.5;j2=-1" -> {j1: 0.5, j2: -1}; throws InputError "WHERE: problem".
std::map<std::string, double> parseLockedJoints(const std::string& text, const std::string& where);
std::string formatLockedJoints(const std::map<std::string, double>& locked);

/// Sets model, out, force and locked, and the planner's values through planOptions() (in the table's order, so
/// that integrator bdf brings nonlinear_solver newton and projection true unless they are given);
/// ee_goal without method implies method shooting. Throws InputError "WHERE: problem" for a bad value.
void applyPlanValues(PlanJob& job, const GivenValues& given);

/// Cartesian goals are planned by shooting, the one method that takes them: ee_goal given without
/// method gets method shooting (applyPlanValues calls it; a front end applying planOptions() itself
/// calls it first).
void implyPlanMethod(GivenValues& given);

/// readYamlConfig + applyPlanValues; sets job.config_file. Returns the keys the file set.
std::set<std::string> applyYamlConfig(const std::string& path, PlanJob& job);

/// Every configuration key of a plan, in documentation order: planConfigSchema().keys.
const std::vector<std::string>& configKeys();

}  // namespace rnsim
