#include "experiments/plan_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>

#include "engine/error.hpp"
#include "experiments/cli_util.hpp"

namespace rnsim {
namespace {

double number(const std::string& v, const std::string& where) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0') throw InputError(where + ": '" + v + "' is not a number");
  if (!std::isfinite(x)) throw InputError(where + ": '" + v + "' is not finite");
  return x;
}

long integer(const std::string& v, const std::string& where) {
  const double x = number(v, where);
  if (x != std::floor(x)) throw InputError(where + ": '" + v + "' is not a whole number");
  return static_cast<long>(x);
}

}  // namespace

bool parseBool(const std::string& v, const std::string& where) {
  if (v == "true" || v == "1" || v == "yes" || v == "on") return true;
  if (v == "false" || v == "0" || v == "no" || v == "off") return false;
  throw InputError(where + ": '" + v + "' is not true or false");
}

namespace {

}  // namespace

const std::vector<std::string>& configKeys() {
  static const std::vector<std::string> keys = {
      "model", "out", "q0", "qf", "tf", "max_segments", "goal_tol", "stall_tol", "rns",
      "coupling", "damping_threshold", "singular_stop", "integrator", "rtol", "atol", "dt",
      "max_steps", "max_order", "initial_step", "max_step", "nonlinear_solver", "nonlinear_convergence_coef", "linear_solver", "projection", "sample_dt", "base_position", "base_quaternion"};
  return keys;
}

bool isConfigKey(const std::string& key) {
  for (const auto& k : configKeys())
    if (k == key) return true;
  return false;
}

void setConfigValue(PlanJob& job, const std::string& key, const std::string& v,
                    const std::string& where) {
  PlanConfig& c = job.plan;
  auto wrap = [&](auto&& f) {
    try {
      f();
    } catch (const InputError& e) {
      const std::string msg = e.what();
      throw InputError(where + ": " + msg);
    }
  };
  if (key == "model") job.model = v;
  else if (key == "out") job.out = v;
  else if (key == "q0") c.q0 = cli::parseList(v, where);
  else if (key == "qf") c.qf = cli::parseList(v, where);
  else if (key == "tf") c.tf = number(v, where);
  else if (key == "max_segments") c.max_segments = static_cast<int>(integer(v, where));
  else if (key == "goal_tol") c.goal_tol = number(v, where);
  else if (key == "stall_tol") c.stall_tol = number(v, where);
  else if (key == "rns") wrap([&] { c.rns = parseRnsMode(v); });
  else if (key == "coupling") wrap([&] { c.coupling = parseCouplingKind(v); });
  else if (key == "damping_threshold") c.damping_threshold = number(v, where);
  else if (key == "singular_stop") c.singular_stop = number(v, where);
  else if (key == "integrator") wrap([&] { c.integrator.method = parseMethod(v); });
  else if (key == "rtol") c.integrator.rtol = number(v, where);
  else if (key == "atol") c.integrator.atol = number(v, where);
  else if (key == "dt") c.integrator.dt = number(v, where);
  else if (key == "max_steps") c.integrator.max_steps = integer(v, where);
  else if (key == "max_order") c.integrator.max_order = static_cast<int>(integer(v, where));
  else if (key == "initial_step") c.integrator.initial_step = number(v, where);
  else if (key == "max_step") c.integrator.max_step = number(v, where);
  else if (key == "nonlinear_solver") wrap([&] { c.integrator.nonlinear = parseNonlinearSolver(v); });
  else if (key == "nonlinear_convergence_coef") c.integrator.nonlinear_convergence_coef = number(v, where);
  else if (key == "linear_solver") wrap([&] { c.integrator.linear_solver = parseLinearSolver(v); });
  else if (key == "projection") c.integrator.projection = parseBool(v, where);
  else if (key == "sample_dt") c.sample_dt = number(v, where);
  else if (key == "base_position") {
    const auto p = cli::parseList(v, where);
    if (p.size() != 3) throw InputError(where + ": expected 3 values, got " + std::to_string(p.size()));
    c.base.position = Vec3(p[0], p[1], p[2]);
  } else if (key == "base_quaternion") {
    const auto q = cli::parseList(v, where);
    if (q.size() != 4)
      throw InputError(where + ": expected 4 values (w, x, y, z), got " + std::to_string(q.size()));
    c.base.quaternion = Vec4(q[0], q[1], q[2], q[3]);
  } else {
    throw InputError(where + ": unknown key '" + key + "'");  // where names the file for YAML
  }
}

std::set<std::string> applyYamlConfig(const std::string& path, PlanJob& c) {
  std::set<std::string> keys;
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw IoError(path + ": cannot read the configuration file");
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML error: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(path + ": expected a mapping of option names to values");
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
    if (!isConfigKey(key)) throw InputError(path + ": unknown key '" + key + "'");
    setConfigValue(c, key, text, path + ": key '" + key + "'");
    keys.insert(key);
  }
  c.config_file = path;
  // a relative model path in a config file is relative to the working directory (as on the
  // command line), documented in docs/cli.md
  return keys;
}

}  // namespace rnsim
