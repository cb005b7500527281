#include "experiments/plan_config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>

#include "engine/error.hpp"

namespace rnsim {

const std::vector<std::string>& configKeys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k = {"model", "out"};
    for (const auto& o : planOptions()) k.push_back(o.name);
    return k;
  }();
  return keys;
}

void applyPlanValues(PlanJob& job, const GivenValues& given) {
  GivenValues plan = given;
  for (const char* key : {"model", "out"}) {
    const auto it = plan.find(key);
    if (it == plan.end()) continue;
    (std::string(key) == "model" ? job.model : job.out) = it->second.text;
    plan.erase(it);
  }
  applyOptions(planOptions(), job.plan, plan);
}

GivenValues readYamlConfig(const std::string& path) {
  GivenValues given;
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw IoError(path + ": cannot read the configuration file");
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML error: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(path + ": expected a mapping of option names to values");
  const std::vector<std::string>& keys = configKeys();
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& val = kv.second;
    std::string text;
    if (val.IsSequence()) {
      for (std::size_t i = 0; i < val.size(); ++i) {
        if (!val[i].IsScalar()) throw InputError(path + ": key '" + key + "': expected a list of numbers");
        text += (i ? "," : "") + val[i].as<std::string>();
      }
    } else if (val.IsScalar()) {
      text = val.as<std::string>();
    } else {
      throw InputError(path + ": key '" + key + "': expected a value or a list");
    }
    if (std::find(keys.begin(), keys.end(), key) == keys.end())
      throw InputError(path + ": unknown key '" + key + "'");
    given[key] = {text, path + ": key '" + key + "'"};
  }
  // a relative model path in a config file is relative to the working directory (as on the
  // command line), documented in docs/cli.md
  return given;
}

std::set<std::string> applyYamlConfig(const std::string& path, PlanJob& job) {
  const GivenValues given = readYamlConfig(path);
  applyPlanValues(job, given);
  job.config_file = path;
  std::set<std::string> keys;
  for (const auto& kv : given) keys.insert(kv.first);
  return keys;
}

}  // namespace rnsim
