#include "experiments/plan_config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdlib>
#include <iomanip>
#include <sstream>

#include "engine/error.hpp"
#include "engine/yaml_key.hpp"
#include "engine/file_kind.hpp"
#include "experiments/cli_util.hpp"

namespace rnsim {

namespace {

// the options whose value is one number, bool or choice (a YAML list is refused for them)
template <class Options>
void addScalarKeys(const Options& options, ConfigSchema& schema) {
  for (const auto& o : options) {
    if (o.type != OptionType::NumberList && o.type != OptionType::Text) schema.scalar_keys.insert(o.name);
  }
}

}  // namespace

const ConfigSchema& planConfigSchema() {
  static const ConfigSchema schema = [] {
    ConfigSchema s;
    s.keys = {"model", "out", "force", "locked"};
    for (const auto& o : planOptions()) s.keys.push_back(o.name);
    s.mapping_keys = {"arms", "locked", "ee_goal"};  // arms: {name: [joint, ...] or "first..last"}; locked: {joint: value}
    s.path_keys = {"model", "out"};
    s.scalar_keys = {"model", "out", "force"};
    addScalarKeys(planOptions(), s);
    return s;
  }();
  return schema;
}

const ConfigSchema& simulateConfigSchema() {
  static const ConfigSchema schema = [] {
    ConfigSchema s;
    s.keys = {"plan", "out", "force"};
    for (const auto& o : simulateOptions()) s.keys.push_back(o.name);
    s.path_keys = {"plan", "out"};
    s.scalar_keys = {"plan", "out", "force"};
    addScalarKeys(simulateOptions(), s);
    return s;
  }();
  return schema;
}

const std::vector<std::string>& configKeys() { return planConfigSchema().keys; }

bool parseBoolText(const std::string& text, const std::string& where) {
  OptionInfo o;
  o.name = "force";
  o.type = OptionType::Bool;
  return o.parse(text, where).boolean;
}

std::map<std::string, double> parseLockedJoints(const std::string& text, const std::string& where) {
  std::map<std::string, double> out;
  std::string item;
  std::istringstream is(text);
  while (std::getline(is, item, ';')) {
    const auto eq = item.find('=');
    std::string name = eq == std::string::npos ? "" : item.substr(0, eq);
    name.erase(0, name.find_first_not_of(" \t"));
    name.erase(name.find_last_not_of(" \t") + 1);
    if (name.empty()) throw InputError(where + ": '" + item + "' is not JOINT=VALUE");
    if (out.count(name)) throw InputError(where + ": joint '" + name + "' is locked twice");
    const std::vector<double> v = parseNumberList(item.substr(eq + 1), where + ": joint '" + name + "'");
    if (v.size() != 1) throw InputError(where + ": joint '" + name + "': expected one value");
    out[name] = v[0];
  }
  return out;
}

std::string formatLockedJoints(const std::map<std::string, double>& locked) {
  // each value in the fewest digits that read back to the same double (0.4, not
  // 0.40000000000000002): the text is shown to users and read back by simulate
  std::string out;
  for (const auto& [name, value] : locked) out += (out.empty() ? "" : ";") + name + "=" + exactNumberText(value);
  return out;
}

void applyPlanValues(PlanJob& job, const GivenValues& given) {
  GivenValues plan = given;
  if (const auto it = plan.find("locked"); it != plan.end()) {
    job.locked = parseLockedJoints(it->second.text, it->second.where);
    plan.erase(it);
  }
  for (const char* key : {"model", "out"}) {
    const auto it = plan.find(key);
    if (it == plan.end()) continue;
    (std::string(key) == "model" ? job.model : job.out) = it->second.text;
    plan.erase(it);
  }
  if (const auto it = plan.find("force"); it != plan.end()) {
    job.force = parseBoolText(it->second.text, it->second.where);
    plan.erase(it);
  }
  implyPlanMethod(plan);
  applyOptions(planOptions(), job.plan, plan);
}

void implyPlanMethod(GivenValues& given) {
  // a method given is kept (rns with ee_goal is refused by PlanConfig::validate)
  if (const auto it = given.find("ee_goal"); it != given.end() && !given.count("method"))
    given["method"] = {"shooting", it->second.where};
}

GivenValues readYamlConfig(const std::string& path) { return readYamlConfig(path, planConfigSchema()); }

GivenValues readYamlConfig(const std::string& path, const ConfigSchema& schema) {
  YAML::Node root;
  requireRegularFile<IoError>(path);
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw IoError(path + ": cannot read the configuration file");
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML error: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(path + ": expected a mapping of option names to values");
  return readYamlMapping(root, path, "", schema);
}

GivenValues readYamlMapping(const YAML::Node& root, const std::string& path, const std::string& prefix,
                            const ConfigSchema& schema) {
  GivenValues given;
  const std::vector<std::string>& keys = schema.keys;
  // YAML leaves a key given twice to the reader (yaml-cpp keeps both, a lookup finds one): refused
  std::set<std::string> seen;
  for (const auto& kv : root) {
    const std::string key_name = yamlKeyText(kv.first, path);
    const std::string key = prefix + key_name;  // as messages name it
    if (!seen.insert(key_name).second) throw InputError(path + ": key '" + key + "' is given twice");
    const YAML::Node& val = kv.second;
    std::string text;
    if (val.IsMap() && schema.mapping_keys.count(key_name)) {
      std::set<std::string> names;
      for (const auto& item : val) {
        const std::string name = yamlKeyText(item.first, path);
        if (!names.insert(name).second) throw InputError(path + ": key '" + key + "': '" + name + "' is given twice");
        std::string v;
        if (item.second.IsSequence()) {
          for (std::size_t i = 0; i < item.second.size(); ++i) {
            if (!item.second[i].IsScalar())
              throw InputError(path + ": key '" + key + "': '" + name + "': expected a list of names");
            v += (i ? "," : "") + item.second[i].as<std::string>();
          }
        } else if (item.second.IsScalar()) {
          v = item.second.as<std::string>();
        } else {
          throw InputError(path + ": key '" + key + "': '" + name + "': expected a value or a list");
        }
        if (v.find(';') != std::string::npos || name.find_first_of("=;") != std::string::npos)
          throw InputError(path + ": key '" + key + "': '" + name + "': names and values must not contain '=' or ';'");
        text += (text.empty() ? "" : ";") + name + "=" + v;
      }
    } else if (val.IsSequence()) {
      // [5] is not 5: a list for a one-value key is a mistake in the file
      if (schema.scalar_keys.count(key_name))
        throw InputError(path + ": key '" + key + "': expected one value, got a list");
      for (std::size_t i = 0; i < val.size(); ++i) {
        if (!val[i].IsScalar()) throw InputError(path + ": key '" + key + "': expected a list of numbers");
        text += (i ? "," : "") + val[i].as<std::string>();
      }
    } else if (val.IsScalar()) {
      text = val.as<std::string>();
    } else {
      throw InputError(path + ": key '" + key + "': expected a value or a list");
    }
    if (std::find(keys.begin(), keys.end(), key_name) == keys.end())
      throw InputError(path + ": unknown key '" + key + "'" + cli::keySuggestion(key_name, keys));
    // a relative path in the file is relative to the file's directory (docs/cli.md), so that the
    // file works from any working directory
    if (schema.path_keys.count(key_name)) text = cli::relativeToFileOf(path, text);
    given[key_name] = {text, path + ": key '" + key + "'"};
  }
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
