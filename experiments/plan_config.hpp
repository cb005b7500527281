#pragma once
/// \file plan_config.hpp
/// Reading a PlanConfig from YAML (`rnsim plan --config FILE.yaml`); the keys are the long
/// command-line option names with '_' for '-' (docs/cli.md).
#include <set>
#include <string>
#include <vector>

#include "planning/planner.hpp"

namespace rnsim {

/// What `rnsim plan` runs: the planner's values and the files the front end reads and writes.
struct PlanJob {
  std::string model;        ///< URDF path
  std::string out;          ///< HDF5 output path
  std::string config_file;  ///< the YAML file the run came from, if any
  PlanConfig plan;
};

/// Applies the keys of a YAML mapping to config. Unknown keys, wrong types and unreadable files
/// throw InputError "FILE: key 'k': problem". Returns the keys the file set.
std::set<std::string> applyYamlConfig(const std::string& path, PlanJob& job);

/// Sets the key from a text value (shared by YAML and the command line); throws InputError
/// "WHERE: problem" (WHERE is e.g. "run.yaml: key 'tf'" or "--tf").
void setConfigValue(PlanJob& job, const std::string& key, const std::string& value,
                    const std::string& where);

/// true/1/yes/on or false/0/no/off; throws InputError "WHERE: 'v' is not true or false".
bool parseBool(const std::string& text, const std::string& where);

/// Every configuration key, in documentation order.
const std::vector<std::string>& configKeys();
bool isConfigKey(const std::string& key);

}  // namespace rnsim
