#include "experiments/sweep.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <exception>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "engine/error.hpp"
#include "engine/file_kind.hpp"
#include "engine/yaml_key.hpp"
#include "experiments/cli_util.hpp"
#include "experiments/io/h5.hpp"
#include "experiments/plan_output.hpp"
#include "experiments/summary.hpp"
#include "planning/planner.hpp"
#include "planning/simulation.hpp"
#include "planning/unit_quaternion.hpp"

namespace rnsim {

namespace {

const char* const kSweepKeys[] = {"base", "vary", "combine", "count", "seed", "run", "outputs", "simulate"};

// the model variations a sweep can vary (model.KEY; mount_offset.ARM)
bool isModelVariation(const std::string& key) {
  return key == "model.base_mass_scale" || key == "model.payload_mass" ||
         (key.rfind("model.mount_offset.", 0) == 0 && key.size() > std::string("model.mount_offset.").size());
}
bool isMountOffset(const std::string& key) { return key.rfind("model.mount_offset.", 0) == 0; }

// the most cases of one sweep: rows are kept in memory (about 150 bytes each) and every case is
// checked before any runs
constexpr long long kMaxCases = 10000000;

// keys of base that are not varied: the files and what belongs to the whole sweep
bool mayVary(const std::string& key) { return key != "model" && key != "out" && key != "force" && key != "locked"; }

std::string listText(const std::vector<double>& v) {
  std::string s;
  for (std::size_t k = 0; k < v.size(); ++k) s += (k ? "," : "") + exactNumberText(v[k]);
  return s;
}

// a scalar, or a list of scalars as "a,b,c" (the option text of a list)
std::string valueText(const YAML::Node& n, const std::string& where) {
  if (n.IsScalar()) return n.Scalar();
  if (n.IsSequence()) {
    std::string s;
    for (std::size_t i = 0; i < n.size(); ++i) {
      if (!n[i].IsScalar()) throw InputError(where + ": expected a value or a list of values");
      s += (i ? "," : "") + n[i].Scalar();
    }
    return s;
  }
  throw InputError(where + ": expected a value or a list of values");
}

// a value of vary.ee_goal given as a mapping {NAME: [x, y, z, ...], ...}: the option's text
// "NAME=x,y,z;NAME=..."
std::string endEffectorGoalText(const YAML::Node& n, const std::string& where) {
  std::string s;
  for (const auto& kv : n) {
    const std::string name = kv.first.IsScalar() ? kv.first.Scalar() : "";
    const std::string v = valueText(kv.second, where + ": '" + name + "'");
    if (name.empty() || name.find_first_of("=;") != std::string::npos || v.find(';') != std::string::npos)
      throw InputError(where + ": expected end-effector names mapped to [x, y, z] or [x, y, z, qw, qx, qy, qz]");
    s += (s.empty() ? "" : ";") + name + "=" + v;
  }
  return s;
}

double numberOf(const YAML::Node& n, const std::string& where) {
  if (!n.IsScalar()) throw InputError(where + ": expected a number");
  const std::string t = n.Scalar();
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || *end != '\0' || !std::isfinite(v)) throw InputError(where + ": '" + t + "' is not a finite number");
  return v;
}

std::vector<double> numbersOf(const YAML::Node& n, const std::string& where) {
  if (!n.IsSequence()) throw InputError(where + ": expected a list of numbers");
  std::vector<double> v;
  for (std::size_t i = 0; i < n.size(); ++i) v.push_back(numberOf(n[i], where));
  return v;
}

long long countOf(const YAML::Node& n, const std::string& where) {
  const double v = numberOf(n, where);
  if (!(v >= 1 && v <= 1e9) || v != std::floor(v)) throw InputError(where + ": must be a whole number in [1, 1e9]");
  return static_cast<long long>(v);
}

SweepAxis readAxis(const std::string& key, const YAML::Node& n, const std::string& file) {
  const std::string where = file + ": vary." + key;
  SweepAxis a;
  a.key = key;
  if (n.IsSequence()) {
    if (n.size() == 0) throw InputError(where + ": the axis has no values");
    for (std::size_t i = 0; i < n.size(); ++i)
      a.values.push_back(key == "ee_goal" && n[i].IsMap() ? endEffectorGoalText(n[i], where) : valueText(n[i], where));
    return a;
  }
  if (isMountOffset(key)) throw InputError(where + ": expected a list of offsets [x, y, z] (m)");
  if (!n.IsMap() || n.size() != 1)
    throw InputError(where + ": expected a list of values, {linspace: [start, stop, count]}, "
                             "{logspace: [start, stop, count]} or {uniform: ...}");
  const std::string kind = yamlKeyText(n.begin()->first, file);
  const YAML::Node v = n.begin()->second;  // a handle (the iterator's pair is a temporary)
  if (kind == "linspace" || kind == "logspace") {
    a.kind = kind == "linspace" ? SweepAxis::Kind::Linspace : SweepAxis::Kind::Logspace;
    if (a.vector()) throw InputError(where + ": " + kind + " spaces a number; give q0 and qf as lists or uniform");
    if (!v.IsSequence() || v.size() != 3) throw InputError(where + "." + kind + ": expected [start, stop, count]");
    a.start = numberOf(v[0], where + "." + kind);
    a.stop = numberOf(v[1], where + "." + kind);
    a.count = countOf(v[2], where + "." + kind + " count");
    if (a.kind == SweepAxis::Kind::Logspace && !(a.start > 0.0 && a.stop > 0.0))
      throw InputError(where + ".logspace: start and stop must be > 0");
    return a;
  }
  if (kind != "uniform")
    throw InputError(where + ": unknown axis kind '" + kind + "' (list, linspace, logspace, uniform)");
  a.kind = SweepAxis::Kind::Uniform;
  const std::string uw = where + ".uniform";
  if (!a.vector()) {
    const std::vector<double> lh = numbersOf(v, uw);
    if (lh.size() != 2 || !(lh[0] < lh[1])) throw InputError(uw + ": expected [low, high] with low < high");
    a.start = lh[0];
    a.stop = lh[1];
    return a;
  }
  if (v.IsScalar() && v.Scalar() == "limits") {
    a.within_limits = true;
    return a;
  }
  if (!v.IsMap()) throw InputError(uw + ": expected limits, {low: [..], high: [..]} or {around: ..., half_width: a}");
  for (const auto& kv : v) {
    const std::string k = yamlKeyText(kv.first, file);
    if (k != "low" && k != "high" && k != "around" && k != "half_width")
      throw InputError(uw + ": unknown key '" + k + "' (low, high, around, half_width)");
  }
  if (v["low"] || v["high"]) {
    if (!v["low"] || !v["high"] || v["around"] || v["half_width"])
      throw InputError(uw + ": give low and high, or around and half_width");
    a.low = numbersOf(v["low"], uw + ".low");
    a.high = numbersOf(v["high"], uw + ".high");
    if (a.low.size() != a.high.size()) throw InputError(uw + ": low and high differ in length");
    for (std::size_t j = 0; j < a.low.size(); ++j)
      if (!(a.low[j] <= a.high[j])) throw InputError(uw + ": low[" + std::to_string(j) + "] is above high");
    return a;
  }
  if (!v["around"] || !v["half_width"]) throw InputError(uw + ": give low and high, or around and half_width");
  a.half_width = numberOf(v["half_width"], uw + ".half_width");
  if (!(a.half_width >= 0.0)) throw InputError(uw + ".half_width: must be >= 0");
  const YAML::Node& c = v["around"];
  if (c.IsScalar() && c.Scalar() == "mid") {
    a.around_mid = true;
  } else if (c.IsScalar() && (c.Scalar() == "q0" || c.Scalar() == "qf")) {
    if (c.Scalar() == key) throw InputError(uw + ".around: " + key + " cannot be around itself");
    a.relative_to = c.Scalar();
  } else {
    a.around = numbersOf(c, uw + ".around");
  }
  return a;
}

std::uint32_t crc32(const std::string& s) {
  std::uint32_t c = 0xffffffffu;
  for (const unsigned char ch : s) {
    c ^= ch;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}

// FNV-1a, 64 bits, from the offset basis kFnvBasis or an earlier hash
constexpr std::uint64_t kFnvBasis = 0xcbf29ce484222325ull;
std::uint64_t fnv1a(std::uint64_t h, const std::string& s) {
  for (const unsigned char ch : s) {
    h ^= ch;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string hex(std::uint64_t v, int digits) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%0*llx", digits, static_cast<unsigned long long>(v));
  return buf;
}

// SplitMix64: a well-mixed 64-bit value from (seed, axis, sample), so that a sample does not
// depend on the order in which cases run
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

}  // namespace

SweepDefinition readSweepFile(const std::string& path) {
  SweepDefinition d;
  d.file = path;
  requireRegularFile<IoError>(path);
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path + ": cannot read the sweep file");
    std::ostringstream ss;
    ss << in.rdbuf();
    d.text = ss.str();
  }
  YAML::Node loaded;
  try {
    loaded = YAML::Load(d.text);
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML error: " + e.msg);
  }
  const YAML::Node& root = loaded;  // const: operator[] looks up, it does not insert
  if (!root.IsMap()) throw InputError(path + ": expected a mapping (base, vary, combine, count, seed, run)");
  std::set<std::string> top;
  for (const auto& kv : root) {
    const std::string k = yamlKeyText(kv.first, path);
    if (std::find(std::begin(kSweepKeys), std::end(kSweepKeys), k) == std::end(kSweepKeys))
      throw InputError(path + ": unknown key '" + k + "' (base, vary, combine, count, seed, run, outputs, simulate)");
    if (!top.insert(k).second) throw InputError(path + ": key '" + k + "' is given twice");
  }
  if (!root["base"] || !root["base"].IsMap()) throw InputError(path + ": key 'base': expected the options of plan");
  d.base = readYamlMapping(root["base"], path, "base.", planConfigSchema());
  for (const char* key : {"out", "force"})
    if (d.base.count(key))
      throw InputError(path + ": key 'base." + key + "': the results file is the command's: give --" + key);
  if (root["combine"]) {
    const std::string c = root["combine"].IsScalar() ? root["combine"].Scalar() : "";
    if (c != "product" && c != "zip") throw InputError(path + ": key 'combine': must be product or zip");
    d.zip = c == "zip";
  }
  if (root["run"]) {
    const std::string r = root["run"].IsScalar() ? root["run"].Scalar() : "";
    if (r != "plan" && r != "plan+simulate") throw InputError(path + ": key 'run': must be plan or plan+simulate");
    d.simulate = r == "plan+simulate";
  }
  if (root["outputs"]) {
    const std::string o = root["outputs"].IsScalar() ? root["outputs"].Scalar() : "";
    if (o != "summary" && o != "samples") throw InputError(path + ": key 'outputs': must be summary or samples");
    d.samples = o == "samples";
  }
  if (root["simulate"]) {
    if (!d.simulate) throw InputError(path + ": key 'simulate': only with run: plan+simulate");
    if (!root["simulate"].IsMap()) throw InputError(path + ": key 'simulate': expected the options of simulate");
    d.simulate_base = readYamlMapping(root["simulate"], path, "simulate.", simulateConfigSchema());
    for (const char* key : {"plan", "out", "force"})
      if (d.simulate_base.count(key))
        throw InputError(path + ": key 'simulate." + key + "': the sweep simulates its own plans and writes one results file");
  }
  if (root["seed"]) {
    const double s = numberOf(root["seed"], path + ": key 'seed'");
    if (!(s >= 0 && s < 9e15) || s != std::floor(s)) throw InputError(path + ": key 'seed': must be a whole number >= 0");
    d.seed = static_cast<std::uint64_t>(s);
  }
  if (root["count"]) d.count = countOf(root["count"], path + ": key 'count'");
  const YAML::Node& vary = root["vary"];
  if (vary) {
    if (!vary.IsMap()) throw InputError(path + ": key 'vary': expected a mapping of option names to axes");
    for (const auto& kv : vary) {
      const std::string key = yamlKeyText(kv.first, path);
      for (const SweepAxis& a : d.axes)
        if (a.key == key) throw InputError(path + ": vary." + key + ": is given twice");
      if (key.rfind("model.", 0) == 0) {
        if (!isModelVariation(key))
          throw InputError(path + ": vary." + key + ": no such model variation (model.base_mass_scale, "
                                  "model.payload_mass, model.mount_offset.ARM)");
      } else if (key.rfind("simulate.", 0) == 0) {
        const std::string name = key.substr(9);
        if (!d.simulate) throw InputError(path + ": vary." + key + ": simulate options vary only with run: plan+simulate");
        if (!findOption(simulateOptions(), name)) {
          std::vector<std::string> names;
          for (const auto& o : simulateOptions()) names.push_back(o.name);
          throw InputError(path + ": vary." + key + ": no such option of simulate" + cli::keySuggestion(name, names));
        }
      } else {
        const auto& keys = planConfigSchema().keys;
        if (std::find(keys.begin(), keys.end(), key) == keys.end())
          throw InputError(path + ": vary." + key + ": no such option of plan" + cli::keySuggestion(key, keys));
        if (!mayVary(key)) throw InputError(path + ": vary." + key + ": is the same for the whole sweep (set it in base)");
      }
      d.axes.push_back(readAxis(key, kv.second, path));
    }
  }
  for (const char* key : {"q0", "qf"}) {
    bool varied = false;
    for (const SweepAxis& a : d.axes) varied = varied || a.key == key;
    // Cartesian goals (ee_goal, method shooting) stand in for qf
    if (std::string(key) == "qf" && sweepHasEndEffectorGoals(d)) continue;
    if (!varied && !d.base.count(key))
      throw InputError(path + ": key 'base': '" + key + "' is required (or vary it)");
  }
  bool any_random = false;
  for (const SweepAxis& a : d.axes) any_random = any_random || a.random();
  if (any_random && d.count == 0) throw InputError(path + ": key 'count': required with a uniform axis (how many samples)");
  if (!any_random && d.count > 0) throw InputError(path + ": key 'count': only for uniform axes");
  // an axis around another key: that key must be set (base) or varied before it
  for (std::size_t a = 0; a < d.axes.size(); ++a) {
    const std::string& r = d.axes[a].relative_to;
    if (r.empty()) continue;
    bool before = false;
    for (std::size_t b = 0; b < a; ++b) before = before || d.axes[b].key == r;
    if (!before && !d.base.count(r))
      throw InputError(path + ": vary." + d.axes[a].key + ".uniform.around: " + r + " is neither in base nor varied before");
  }
  return d;
}

namespace {
// base gives key the value, or an axis varies it through that value
bool givesValue(const SweepDefinition& d, const std::string& key, const std::string& value) {
  const auto b = d.base.find(key);
  if (b != d.base.end() && b->second.text == value) return true;
  for (const SweepAxis& a : d.axes)
    if (a.key == key && std::find(a.values.begin(), a.values.end(), value) != a.values.end()) return true;
  return false;
}
}  // namespace

// Cartesian goals imply method shooting (applyPlanValues), the only one that takes them
bool sweepShoots(const SweepDefinition& d) { return givesValue(d, "method", "shooting") || sweepHasEndEffectorGoals(d); }

bool sweepEvaluatesSamples(const SweepDefinition& d) { return d.samples || d.simulate; }

bool sweepAllowsReaction(const SweepDefinition& d) { return givesValue(d, "allow_reaction", "true"); }

bool sweepHasEndEffectorGoals(const SweepDefinition& d) {
  if (d.base.count("ee_goal")) return true;
  for (const SweepAxis& a : d.axes)
    if (a.key == "ee_goal") return true;
  return false;
}

double SweepCases::perJoint(const std::vector<double>& v, int j) const {
  return static_cast<int>(v.size()) == model_.njoints ? v[static_cast<std::size_t>(j)]
                                                       : v[static_cast<std::size_t>(independent_[static_cast<std::size_t>(j)])];
}

SweepCases::SweepCases(const SweepDefinition& def, const Model& model) : def_(def), model_(model) {
  const std::size_t A = def.axes.size();
  length_.assign(A, 1);
  stride_.assign(A, 0);
  const int n = model.njoints;
  independent_.assign(static_cast<std::size_t>(n), -1);
  for (int j = 0; j < n; ++j)
    if (model.mimic_leader[j] < 0) independent_[static_cast<std::size_t>(j)] = independent_count_++;
  for (std::size_t a = 0; a < A; ++a) {
    const SweepAxis& x = def.axes[a];
    const std::string where = def.file + ": vary." + x.key;
    length_[a] = x.kind == SweepAxis::Kind::List ? static_cast<long long>(x.values.size())
                 : x.random()                    ? def.count
                                                 : x.count;
    if (isMountOffset(x.key)) {
      const std::string arm = x.key.substr(std::string("model.mount_offset.").size());
      bool found = false;
      std::string names;
      for (const Arm& m : model.arms) {
        found = found || m.name == arm;
        names += (names.empty() ? "" : ", ") + m.name;
      }
      if (!found) throw InputError(where + ": the model has no arm '" + arm + "' (its arms: " + names + ")");
    }
    if (!x.random() || !x.vector()) continue;
    // the boxes of q0 / qf samples, checked against the joint limits; on a mimic model the joints
    // that mimic none are drawn and their followers follow, so a leader's box is cut to where its
    // followers stay inside their limits
    auto box = [&](int j, double lo, double hi) {
      const bool inside = lo >= model.lower[j] && hi <= model.upper[j];
      if (!inside)
        throw InputError(where + ".uniform: joint '" + model.joint_names[j] + "': [" + numberText(lo) + ", " +
                         numberText(hi) + "] leaves its limits [" + numberText(model.lower[j]) + ", " +
                         numberText(model.upper[j]) + "]");
      double a = lo, b = hi;
      cutToFollowersLimits(model, j, a, b);
      if (!(a <= b))
        throw InputError(where + ".uniform: joint '" + model.joint_names[j] + "': no value in [" + numberText(lo) +
                         ", " + numberText(hi) + "] keeps the joints that mimic it inside their limits");
    };
    auto sized = [&](const std::vector<double>& v, const char* what) {
      const int k = static_cast<int>(v.size());
      if (k != n && (independent_count_ == n || k != independent_count_))
        throw InputError(where + ".uniform." + what + ": expected " + std::to_string(n) + " joint values" +
                         (independent_count_ < n
                              ? " (or " + std::to_string(independent_count_) + ", one per joint that mimics none)"
                              : std::string()) +
                         ", got " + std::to_string(k));
    };
    const auto follower = [&](int j) { return model.mimic_leader[j] >= 0; };
    if (x.within_limits) {
      for (int j = 0; j < n; ++j) {
        if (follower(j)) continue;
        if (!std::isfinite(model.lower[j]) || !std::isfinite(model.upper[j]))
          throw InputError(where + ".uniform: joint '" + model.joint_names[j] + "' has no limits: give a box");
        box(j, model.lower[j], model.upper[j]);
      }
    } else if (!x.low.empty()) {
      sized(x.low, "low");
      sized(x.high, "high");
      for (int j = 0; j < n; ++j)
        if (!follower(j)) box(j, perJoint(x.low, j), perJoint(x.high, j));
      // one value per joint: a follower's box is not drawn from (its leader's is), so one that
      // does not hold where the leader's box puts the follower would be ignored: refused
      if (static_cast<int>(x.low.size()) == n && independent_count_ < n)
        for (int j = 0; j < n; ++j) {
          if (!follower(j)) continue;
          const int l = model.mimic_leader[j];
          double a = x.low[l], b = x.high[l];
          cutToFollowersLimits(model, l, a, b);
          const double k = model.mimic_multiplier[j], off = model.mimic_offset[j];
          const double fa = std::min(k * a + off, k * b + off), fb = std::max(k * a + off, k * b + off);
          const double slack = 1e-12 * std::max({1.0, std::abs(fa), std::abs(fb)});
          if (fa < x.low[j] - slack || fb > x.high[j] + slack)
            throw InputError(where + ".uniform: joint '" + model.joint_names[j] + "' follows its leader '" +
                             model.joint_names[l] + "' (q = " + numberText(k) + " q_" + model.joint_names[l] + " + " +
                             numberText(off) + "), which puts it in [" + numberText(fa) + ", " + numberText(fb) +
                             "], not inside its box [" + numberText(x.low[j]) + ", " + numberText(x.high[j]) +
                             "]: box the leader");
        }
    } else if (x.relative_to.empty()) {
      if (!x.around_mid) sized(x.around, "around");
      // one centre per joint: a follower's is not drawn around (its leader's is), so it must be
      // where its leader's centre puts it, as a q0 given for every joint is checked
      if (!x.around_mid && static_cast<int>(x.around.size()) == n && independent_count_ < n)
        for (int j = 0; j < n; ++j)
          if (follower(j) && offItsLeader(model, j, x.around)) {
            const int l = model.mimic_leader[j];
            throw InputError(where + ".uniform.around: joint '" + model.joint_names[j] + "' mimics '" +
                             model.joint_names[l] + "' (its centre = " + numberText(model.mimic_multiplier[j]) +
                             " x the centre of '" + model.joint_names[l] + "' + " + numberText(model.mimic_offset[j]) +
                             " = " + mimicMismatchText(mimicValue(model, j, x.around), x.around[static_cast<std::size_t>(j)]) +
                             "; or give only the joints that mimic none");
          }
      for (int j = 0; j < n; ++j) {
        if (follower(j)) continue;
        if (x.around_mid && (!std::isfinite(model.lower[j]) || !std::isfinite(model.upper[j])))
          throw InputError(where + ".uniform.around: joint '" + model.joint_names[j] + "' has no limits, so no mid");
        const double c = x.around_mid ? 0.5 * (model.lower[j] + model.upper[j]) : perJoint(x.around, j);
        box(j, c - x.half_width, c + x.half_width);
      }
    }
  }
  if (def.zip) {
    size_ = A == 0 ? 1 : length_[0];
    if (size_ > kMaxCases)
      throw InputError(def.file + ": the sweep has more than " + std::to_string(kMaxCases) +
                       " cases (each keeps a row in memory): split it");
    for (std::size_t a = 0; a < A; ++a)
      if (length_[a] != size_)
        throw InputError(def.file + ": combine zip: vary." + def.axes[a].key + " has " + std::to_string(length_[a]) +
                         " values, vary." + def.axes[0].key + " " + std::to_string(size_));
    return;
  }
  // product: the first axis slowest; the random axes together as one factor of count samples,
  // at the place of the first of them
  std::vector<std::size_t> factors;  // one axis per factor (the first random axis for the random group)
  bool random_placed = false;
  for (std::size_t a = 0; a < A; ++a) {
    if (def.axes[a].random()) {
      if (random_placed) continue;
      random_placed = true;
    }
    factors.push_back(a);
  }
  long long stride = 1;
  for (auto it = factors.rbegin(); it != factors.rend(); ++it) {
    stride_[*it] = stride;
    if (stride > kMaxCases / std::max(1LL, length_[*it]))
      throw InputError(def.file + ": the sweep has more than " + std::to_string(kMaxCases) +
                       " cases (each keeps a row in memory): split it");
    stride *= length_[*it];
  }
  // every random axis has the stride of the first (they draw the same sample index)
  for (std::size_t a = 0, first = A; a < A; ++a)
    if (def.axes[a].random()) {
      if (first == A) first = a;
      stride_[a] = stride_[first];
    }
  size_ = stride;
}

long long SweepCases::elementOf(std::size_t a, long long i) const {
  if (def_.zip) return i;
  return (i / stride_[a]) % length_[a];
}

std::vector<double> SweepCases::draw(std::size_t a, long long k, const std::vector<double>& centre) const {
  const SweepAxis& x = def_.axes[a];
  const int n = x.vector() ? model_.njoints : 1;
  std::vector<double> v(static_cast<std::size_t>(n));
  // the axis by its key (not its place in vary: adding an axis changes no other's samples)
  std::uint64_t state = mix(def_.seed ^ mix(fnv1a(kFnvBasis, x.key) ^ mix(static_cast<std::uint64_t>(k))));
  auto uniform01 = [&] {
    state = mix(state);
    return static_cast<double>(state >> 11) * 0x1.0p-53;  // [0, 1)
  };
  for (int j = 0; j < n; ++j) {
    double lo = x.start, hi = x.stop;
    if (x.vector()) {
      if (model_.mimic_leader[j] >= 0) continue;  // a follower: from its leader, below
      if (x.within_limits) {
        lo = model_.lower[j];
        hi = model_.upper[j];
      } else if (!x.low.empty()) {
        lo = perJoint(x.low, j);
        hi = perJoint(x.high, j);
      } else {
        const double c = !x.relative_to.empty() ? centre[static_cast<std::size_t>(j)]
                         : x.around_mid         ? 0.5 * (model_.lower[j] + model_.upper[j])
                                                : perJoint(x.around, j);
        lo = c - x.half_width;
        hi = c + x.half_width;
        if (!x.relative_to.empty()) {  // kept inside the limits
          lo = std::max(lo, model_.lower[j]);
          hi = std::min(hi, model_.upper[j]);
        }
      }
      cutToFollowersLimits(model_, j, lo, hi);
    }
    v[static_cast<std::size_t>(j)] = lo + (hi - lo) * uniform01();
  }
  if (x.vector())
    for (int j = 0; j < n; ++j)
      if (model_.mimic_leader[j] >= 0) {
        const int l = model_.mimic_leader[j];
        v[static_cast<std::size_t>(j)] =
            model_.mimic_multiplier[j] * v[static_cast<std::size_t>(l)] + model_.mimic_offset[j];
      }
  return v;
}

std::string SweepCases::axisValue(std::size_t a, long long i) const {
  const SweepAxis& x = def_.axes[a];
  const long long e = elementOf(a, i);
  switch (x.kind) {
    case SweepAxis::Kind::List: return x.values[static_cast<std::size_t>(e)];
    case SweepAxis::Kind::Linspace:  // the ends exactly as given
      if (x.count == 1 || e == 0) return exactNumberText(x.start);
      if (e == x.count - 1) return exactNumberText(x.stop);
      return exactNumberText(x.start + (x.stop - x.start) * static_cast<double>(e) / (x.count - 1));
    case SweepAxis::Kind::Logspace:
      if (x.count == 1 || e == 0) return exactNumberText(x.start);
      if (e == x.count - 1) return exactNumberText(x.stop);
      return exactNumberText(x.start * std::pow(x.stop / x.start, static_cast<double>(e) / (x.count - 1)));
    case SweepAxis::Kind::Uniform: {
      std::vector<double> centre;
      if (!x.relative_to.empty()) {
        // the case's value of the key it is around: varied before it, or base's
        std::string text;
        for (std::size_t b = 0; b < a; ++b)
          if (def_.axes[b].key == x.relative_to) text = axisValue(b, i);
        if (text.empty()) text = def_.base.at(x.relative_to).text;
        centre = parseNumberList(text, x.relative_to);
        if (static_cast<int>(centre.size()) != model_.njoints &&
            (independent_count_ == model_.njoints || static_cast<int>(centre.size()) != independent_count_))
          throw InputError(def_.file + ": vary." + x.key + ".uniform.around: " + x.relative_to + " has " +
                           std::to_string(centre.size()) + " values, the model " + std::to_string(model_.njoints) +
                           " joints");
        centre = jointValuesFor(model_, centre, x.relative_to);
      }
      const std::vector<double> v = draw(a, e, centre);
      return x.vector() ? listText(v) : exactNumberText(v[0]);
    }
  }
  return "";
}

GivenValues SweepCases::values(long long i) const {
  GivenValues g = def_.base;
  for (std::size_t a = 0; a < def_.axes.size(); ++a) {
    const SweepAxis& x = def_.axes[a];
    if (x.modelKey() || x.simulateKey()) continue;
    g[x.key] = {axisValue(a, i), def_.file + ": case " + std::to_string(i) + ": vary." + x.key};
  }
  return g;
}

GivenValues SweepCases::simulateValues(long long i) const {
  GivenValues g = def_.simulate_base;
  for (std::size_t a = 0; a < def_.axes.size(); ++a) {
    const SweepAxis& x = def_.axes[a];
    if (x.simulateKey()) g[x.key.substr(9)] = {axisValue(a, i), def_.file + ": case " + std::to_string(i) + ": vary." + x.key};
  }
  return g;
}

bool SweepCases::variesModel() const {
  for (const SweepAxis& x : def_.axes)
    if (x.modelKey()) return true;
  return false;
}

Model SweepCases::modelOf(long long i) const {
  Model m = model_;
  for (std::size_t a = 0; a < def_.axes.size(); ++a) {
    const SweepAxis& x = def_.axes[a];
    if (!x.modelKey()) continue;
    const std::string where = def_.file + ": case " + std::to_string(i) + ": vary." + x.key;
    const std::vector<double> v = parseNumberList(axisValue(a, i), where);
    try {
      if (isMountOffset(x.key)) {
        if (v.size() != 3) throw InputError(where + ": expected an offset [x, y, z] (m), got " + std::to_string(v.size()) + " values");
        const std::string arm = x.key.substr(std::string("model.mount_offset.").size());
        // (the identity variations change nothing, so the case's model is the loaded one)
        if (v[0] == 0.0 && v[1] == 0.0 && v[2] == 0.0) continue;
        int joint = -1;  // found first: each edit finalises the model again (its arms replaced)
        for (const Arm& r : m.arms)
          if (r.name == arm) joint = r.first_joint;
        if (joint >= 0) {
          Pose p = m.joint_placement[static_cast<std::size_t>(joint)];
          p.p += Vec3(v[0], v[1], v[2]);
          setJointPlacement(m, joint, p);
        }
        continue;
      }
      if (v.size() != 1) throw InputError(where + ": expected one number, got " + std::to_string(v.size()));
      if (x.key == "model.base_mass_scale") {
        if (!(v[0] > 0.0)) throw InputError(where + ": the scale must be > 0, got " + exactNumberText(v[0]));
        if (v[0] != 1.0) scaleBodyInertia(m, 0, v[0]);
      } else {  // model.payload_mass
        if (!(v[0] >= 0.0)) throw InputError(where + ": the payload must be >= 0 kg, got " + exactNumberText(v[0]));
        const std::vector<int> ends = m.end_effectors;  // (each addition finalises the model again)
        if (v[0] != 0.0)
          for (const int f : ends) addPointMass(m, f, v[0], Vec3::Zero());
      }
    } catch (const ModelError& e) {
      throw InputError(where + ": " + e.what());
    }
  }
  return m;
}

namespace {

// the columns taken from the plan's JSON summary as it is (filled by fillFromSummary, journalled
// and written by the same table); the older columns before them are filled from the PlanResult
// (their values on failure follow the rules of docs/sweeps.md), and listed in sweepSummaryColumns
enum class ColumnGroup { Always, Samples, Shooting, Cartesian, Reaction };
struct SummaryColumn {
  const char* column;
  const char* key;  // JSON pointer into planSummaryJson
  ColumnGroup group;
  const char* units;
  double SweepRow::*real;
  long long SweepRow::*integer;
  std::string SweepRow::*text;
};
constexpr double SweepRow::*kNoReal = nullptr;
constexpr long long SweepRow::*kNoInteger = nullptr;
constexpr std::string SweepRow::*kNoText = nullptr;
SummaryColumn realColumn(const char* c, const char* k, ColumnGroup g, const char* u, double SweepRow::*m) {
  return {c, k, g, u, m, kNoInteger, kNoText};
}
SummaryColumn integerColumn(const char* c, const char* k, ColumnGroup g, long long SweepRow::*m) {
  return {c, k, g, "1", kNoReal, m, kNoText};
}
SummaryColumn textColumn(const char* c, const char* k, ColumnGroup g, std::string SweepRow::*m) {
  return {c, k, g, "none", kNoReal, kNoInteger, m};
}
const std::vector<SummaryColumn>& summaryColumns() {
  using G = ColumnGroup;
  using R = SweepRow;
  static const std::vector<SummaryColumn> t = {
      realColumn("max_velocity_limit_ratio", "/max_velocity_limit_ratio", G::Always, "1", &R::max_velocity_limit_ratio),
      realColumn("tf_used", "/tf", G::Always, "s", &R::tf_used),
      integerColumn("steps", "/steps", G::Always, &R::steps),
      integerColumn("samples", "/samples", G::Always, &R::samples),
      realColumn("null_space_fraction", "/null_space_fraction", G::Always, "1", &R::null_space_fraction),
      integerColumn("frozen_blocks", "/frozen_blocks", G::Always, &R::frozen_blocks),
      integerColumn("damped_rhs_evaluations", "/damped_rhs_evaluations", G::Always, &R::damped_rhs_evaluations),
      realColumn("max_effort_limit_ratio", "/max_effort_limit_ratio", G::Samples, "1", &R::max_effort_limit_ratio),
      realColumn("shortest_tf_within_limits", "/shortest_tf_within_limits", G::Samples, "s", &R::shortest_tf_within_limits),
      integerColumn("shooting_accepted_iterations", "/shooting/accepted_iterations", G::Shooting, &R::shooting_accepted_iterations),
      integerColumn("shooting_integrations", "/shooting/integrations", G::Shooting, &R::shooting_integrations),
      integerColumn("shooting_rhs_evaluations", "/shooting/rhs_evaluations", G::Shooting, &R::shooting_rhs_evaluations),
      integerColumn("shooting_sensitivity_evaluations", "/shooting/sensitivity_evaluations", G::Shooting,
              &R::shooting_sensitivity_evaluations),
      integerColumn("shooting_modes", "/shooting/modes", G::Shooting, &R::shooting_modes),
      integerColumn("shooting_rns_segments", "/shooting/rns_segments", G::Shooting, &R::shooting_rns_segments),
      integerColumn("shooting_segments_used", "/shooting/segments", G::Shooting, &R::shooting_segments),
      integerColumn("shooting_residual_rows", "/shooting/residual_rows", G::Shooting, &R::shooting_residual_rows),
      integerColumn("shooting_best_inside_limits", "/shooting/best_inside_limits", G::Shooting,
                    &R::shooting_best_inside_limits),
      integerColumn("shooting_line_segments", "/shooting/line_segments", G::Cartesian, &R::shooting_line_segments),
      textColumn("shooting_line_reason", "/shooting/line/reason", G::Cartesian, &R::shooting_line_reason),
      realColumn("shooting_line_error", "/shooting/line/error", G::Cartesian, "m|rad, max over the end effectors' distances and angles",
           &R::shooting_line_error),
      realColumn("shooting_line_min_singular_value", "/shooting/line/min_singular_value", G::Cartesian, "m/rad or 1",
           &R::shooting_line_min_singular_value),
      realColumn("reactionless_max_attitude_deviation", "/reaction/reactionless_max_attitude_deviation", G::Reaction, "rad",
           &R::reactionless_max_attitude_deviation),
      realColumn("direct_move_max_attitude_deviation", "/reaction/direct_move_max_attitude_deviation", G::Reaction, "rad",
           &R::direct_move_max_attitude_deviation),
      integerColumn("direct_move_goal_reached", "/reaction/direct_move_goal_reached", G::Reaction, &R::direct_move_goal_reached),
      integerColumn("direct_move_turns_less", "/reaction/direct_move_turns_less", G::Reaction, &R::direct_move_turns_less),
      textColumn("finish_path", "/reaction/finish_path", G::Reaction, &R::finish_path),
      integerColumn("finish_modes_used", "/reaction/finish_modes", G::Reaction, &R::finish_modes),
      realColumn("finish_cost_line", "/reaction/finish_cost_line", G::Reaction, "rad^2", &R::finish_cost_line),
      realColumn("finish_cost", "/reaction/finish_cost", G::Reaction, "rad^2", &R::finish_cost),
      realColumn("finish_rotation_line", "/reaction/finish_rotation_line", G::Reaction, "rad", &R::finish_rotation_line),
      realColumn("finish_rotation", "/reaction/finish_rotation", G::Reaction, "rad", &R::finish_rotation),
      integerColumn("finish_iterations", "/reaction/finish_iterations", G::Reaction, &R::finish_iterations),
      realColumn("finish_tf", "/reaction/finish_tf", G::Reaction, "s", &R::finish_tf),
  };
  return t;
}

const char* whenText(ColumnGroup g) {
  switch (g) {
    case ColumnGroup::Always: return "always";
    case ColumnGroup::Samples: return "outputs: samples";
    case ColumnGroup::Shooting: return "method shooting";
    case ColumnGroup::Cartesian: return "ee_goal";
    case ColumnGroup::Reaction: return "allow_reaction";
  }
  return "";
}

// the row has the group's columns
bool rowHas(const SweepRow& r, ColumnGroup g) {
  switch (g) {
    case ColumnGroup::Always: return true;
    case ColumnGroup::Samples: return r.sampled_columns;
    case ColumnGroup::Shooting: return r.shooting_columns;
    case ColumnGroup::Cartesian: return r.ee_goal_column;
    case ColumnGroup::Reaction: return r.reaction_columns;
  }
  return false;
}

// the table has the group's columns
bool sweepHas(const SweepDefinition& d, ColumnGroup g) {
  switch (g) {
    case ColumnGroup::Always: return true;
    case ColumnGroup::Samples: return sweepEvaluatesSamples(d);
    case ColumnGroup::Shooting: return sweepShoots(d);
    case ColumnGroup::Cartesian: return sweepHasEndEffectorGoals(d);
    case ColumnGroup::Reaction: return sweepAllowsReaction(d);
  }
  return false;
}

// the row's table columns from the plan's summary: the value as `rnsim plan` prints it, 0 or
// not_run where the summary has none (a case without the finish, a failed plan: an empty summary)
void fillFromSummary(SweepRow& row, const nlohmann::json& s) {
  for (const SummaryColumn& c : summaryColumns()) {
    if (!rowHas(row, c.group)) continue;
    const nlohmann::json::json_pointer p(c.key);
    const nlohmann::json* v = s.contains(p) && !s.at(p).is_null() ? &s.at(p) : nullptr;
    if (c.text)
      row.*c.text = v ? v->get<std::string>() : "not_run";
    else if (c.integer)
      row.*c.integer = !v ? 0 : v->is_boolean() ? (v->get<bool>() ? 1 : 0) : v->get<long long>();
    else
      row.*c.real = v ? v->get<double>() : 0.0;
  }
}

// a sink that keeps nothing: outputs samples evaluates every sample for the summary alone
struct DiscardSamples final : PlanSampleSink {
  void sample(double, const VecX&, const ReactionlessSample&, int) override {}
};

}  // namespace

const std::vector<SweepSummaryColumn>& sweepSummaryColumns() {
  static const std::vector<SweepSummaryColumn> t = [] {
    // the columns runCase fills from the PlanResult, then those of the table
    std::vector<SweepSummaryColumn> v = {
        {"goal_reached", "/goal_reached", "always"},
        {"stop_reason", "/stop_reason", "always"},
        {"goal_error", "/goal_error", "always"},
        {"segments", "/segments", "always"},
        {"max_attitude_deviation", "/max_attitude_deviation", "always"},
        {"max_base_displacement", "/max_base_displacement", "always"},
        {"max_angular_momentum", "/max_angular_momentum", "always"},
        {"rhs_evaluations", "/rhs_evaluations", "always"},
        {"shooting_reason", "/shooting/reason", "method shooting"},
        {"shooting_iterations", "/shooting/iterations", "method shooting"},
        {"shooting_residual", "/shooting/residual", "method shooting"},
        {"shooting_jacobian_sigma_ratio", "/shooting/jacobian_sigma_ratio", "method shooting"},
        {"shooting_jacobian_rank", "/shooting/jacobian_rank", "method shooting"},
        {"ee_goal_error", "/ee_goal_error", "ee_goal"},
        {"reaction_finish", "/reaction/finish", "allow_reaction"},
        {"reactionless_stop_reason", "/reaction/reactionless_stop_reason", "allow_reaction"},
        {"reactionless_goal_error", "/reaction/reactionless_goal_error", "allow_reaction"},
        {"reaction_rotation", "/reaction/reaction_rotation", "allow_reaction"},
        {"direct_move_rotation", "/reaction/direct_move_rotation", "allow_reaction"}};
    for (const SummaryColumn& c : summaryColumns()) v.push_back({c.column, c.key, whenText(c.group)});
    return v;
  }();
  return t;
}

namespace {

// the plan configuration of case i, checked as `rnsim plan` checks its options
// (validate false: checked before, by checkSweepCases; runPlan checks again, cheap since validate
// builds no ODE: a whole trivial plan, its check included, takes 24 us on the paper model,
// bench_sweep's trivial sweep run directly)
PlanJob caseJob(const SweepCases& cases, const Model& model, long long i, bool validate = true) {
  PlanJob job;
  applyPlanValues(job, cases.values(i));
  if (validate) job.plan.validate(model);
  job.plan = job.plan.resolvedFor(model);
  return job;
}
PlanConfig caseConfig(const SweepCases& cases, const Model& model, long long i) {
  return caseJob(cases, model, i).plan;
}

// HDF5 files are written one at a time (the library serialises its calls anyway, and the
// temporary-file slots of experiments/io/temp_files.hpp are for one writer): the snapshots and
// the trajectories of --keep-trajectories
std::mutex& fileLock() {
  static std::mutex m;
  return m;
}

// the simulate configuration of case i, checked as `rnsim simulate` checks its options
SimulateConfig caseSimulateConfig(const SweepCases& cases, long long i) {
  SimulateConfig c;
  applyOptions(simulateOptions(), c, cases.simulateValues(i));
  c.validate();
  return c;
}

// the torque-level simulation of a finished plan, into the row's sim_ fields: a failure is the
// row's (sim_exit_code 1 or 2), never the sweep's
void simulateCase(const Model& model, const PlanConfig& cfg, const PlanResult& plan, const SimulateConfig& sim,
                  SweepRow& row) {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const PlannedMotion motion = plannedMotionOf(cfg, plan, "case " + std::to_string(row.index) + " plan");
    const SimulateResult r = runSimulation(model, motion, sim, nullptr);
    row.sim_exit_code = r.goal_reached ? 0 : 3;
    row.sim_stop_reason = toString(r.stop_reason);
    row.sim_goal_error = r.goal_error;
    row.sim_max_tracking_error = r.max_tracking_error;
    row.sim_max_joint_torque = r.max_joint_torque;
    row.sim_max_effort_limit_ratio = r.max_effort_limit_ratio;
    row.sim_max_attitude_deviation = r.max_attitude_deviation;
    row.sim_max_base_displacement = r.max_base_displacement;
    row.sim_max_angular_momentum = r.max_angular_momentum;
    row.sim_rhs_evaluations = r.rhs_evaluations;
  } catch (const NumericalError& e) {
    row.sim_exit_code = 1;
    row.sim_stop_reason = "numerical_failure";
    row.sim_error = e.what();
  } catch (const InputError& e) {
    row.sim_exit_code = 2;
    row.sim_stop_reason = "bad_input";
    row.sim_error = e.what();
  }
  row.sim_wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// the first SIGINT, SIGTERM or SIGHUP of a sweep: recorded here (the main thread stops the
// sweep), and the handlers before it are back for a second one
volatile std::sig_atomic_t g_stop_signal = 0;
struct sigaction g_previous[3];
constexpr int kStopSignals[3] = {SIGINT, SIGTERM, SIGHUP};

extern "C" void onStopSignal(int sig) {
  g_stop_signal = sig;
  for (int k = 0; k < 3; ++k) ::sigaction(kStopSignals[k], &g_previous[k], nullptr);
}

// installs onStopSignal while it lives (a signal the process ignores stays ignored)
class StopOnSignal {
 public:
  explicit StopOnSignal(bool on) : on_(on) {
    if (!on_) return;
    g_stop_signal = 0;
    for (int k = 0; k < 3; ++k) {
      ::sigaction(kStopSignals[k], nullptr, &g_previous[k]);
      if (g_previous[k].sa_handler == SIG_IGN) continue;
      struct sigaction sa {};
      sa.sa_handler = onStopSignal;
      sigemptyset(&sa.sa_mask);
      ::sigaction(kStopSignals[k], &sa, nullptr);
    }
  }
  ~StopOnSignal() {
    if (!on_) return;
    for (int k = 0; k < 3; ++k)
      if (g_previous[k].sa_handler != SIG_IGN) ::sigaction(kStopSignals[k], &g_previous[k], nullptr);
  }
  int signal() const { return g_stop_signal; }

 private:
  bool on_;
};

// progress on stderr: a bar redrawn in place on a terminal, a plain line every 5 s otherwise
class Progress {
 public:
  explicit Progress(long long total) : total_(total), tty_(isatty(2) != 0), start_(clock::now()), last_(start_) {}
  void update(long long done, bool final = false) {
    const auto now = clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (!final && since < (tty_ ? 0.2 : 5.0)) return;
    last_ = now;
    const double t = std::chrono::duration<double>(now - start_).count();
    const double rate = t > 0.0 ? static_cast<double>(done) / t : 0.0;
    const double eta = rate > 0.0 ? static_cast<double>(total_ - done) / rate : 0.0;
    std::ostringstream os;
    os.precision(3);
    if (tty_) {
      const int width = 30, filled = total_ > 0 ? static_cast<int>(width * done / total_) : width;
      os << "\r[" << std::string(static_cast<std::size_t>(filled), '#') << std::string(static_cast<std::size_t>(width - filled), ' ')
         << "] " << done << "/" << total_ << "  " << rate << " cases/s  ETA " << eta << " s " << (final ? "\n" : "");
    } else {
      os << "sweep: " << done << "/" << total_ << " cases, " << rate << " cases/s, ETA " << eta << " s\n";
    }
    std::cerr << os.str() << std::flush;
  }

 private:
  using clock = std::chrono::steady_clock;
  long long total_;
  bool tty_;
  clock::time_point start_, last_;
};

}  // namespace

std::string sweepTrajectoryPath(const std::string& dir, long long i) { return dir + "/case-" + std::to_string(i) + ".h5"; }

namespace {

SweepRow runCase(const SweepCases& cases, const Model& shared, long long i, int worker,
                 const std::string& trajectory_path, bool checked) {
  SweepRow row;
  row.index = i;
  row.worker = worker;
  row.simulated = cases.definition().simulate;
  if (row.simulated) row.sim_stop_reason = "not_run";
  row.shooting_columns = sweepShoots(cases.definition());
  row.ee_goal_column = sweepHasEndEffectorGoals(cases.definition());
  row.shooting_reason = "not_run";
  row.reaction_columns = sweepAllowsReaction(cases.definition());
  row.reactionless_stop_reason = "not_run";
  row.sampled_columns = sweepEvaluatesSamples(cases.definition());
  bool shoots = false, reacts = false;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    // the case's own model when it varies one (a copy: the shared model stays read-only)
    Model varied;
    if (cases.variesModel()) varied = cases.modelOf(i);
    const Model& model = cases.variesModel() ? varied : shared;
    const PlanJob job = caseJob(cases, model, i, !checked);
    const PlanConfig& cfg = job.plan;
    shoots = cfg.method == PlanMethod::Shooting;
    reacts = cfg.allow_reaction;
    SimulateConfig sim;
    if (row.simulated) sim = caseSimulateConfig(cases, i);
    // simulated or kept: the samples are kept in memory (bounded by max_samples, as a plan's)
    const bool keep = !trajectory_path.empty();
    // outputs samples: every sample evaluated (the effort ratio), none kept; otherwise the
    // summary only: the row's other values bit for bit as a sampled run's, without evaluating
    // every output at every sample (planning/planner.hpp, PlanOutputs)
    DiscardSamples discard;
    const bool kept = row.simulated || keep;
    const PlanResult r = runPlan(model, cfg, kept || !row.sampled_columns ? nullptr : &discard,
                                 kept || row.sampled_columns ? PlanOutputs::Samples : PlanOutputs::SummaryOnly);
    if (keep) {
      const std::lock_guard<std::mutex> g(fileLock());
      writePlanFile(trajectory_path, model, job, r);
    }
    row.goal_reached = r.goal_reached;
    row.exit_code = r.goal_reached ? 0 : 3;
    row.stop_reason = toString(r.stop_reason);
    row.goal_error = r.goal_error;
    row.max_attitude_deviation = r.max_attitude_deviation;
    row.max_base_displacement = r.max_base_displacement;
    row.max_angular_momentum = r.max_angular_momentum;
    row.segments = static_cast<long long>(r.segments.size());
    row.rhs_evaluations = r.rhs_evaluations;
    if (shoots) {
      const ShootingReport& sh = r.shooting;
      row.shooting_reason = toString(sh.reason);
      row.shooting_iterations = sh.iterations;
      row.shooting_jacobian_rank = sh.jacobian_rank;
      row.shooting_residual = sh.residual;
      row.shooting_jacobian_sigma_ratio = sh.jacobian_sigma_ratio;
    }
    if (!cfg.ee_goals.empty()) row.ee_goal_error = r.ee_goal_error;
    if (r.reaction.requested) {
      const ReactionReport& a = r.reaction;
      row.reaction_finish = a.applied ? 1 : 0;
      row.reactionless_stop_reason = toString(a.reactionless_reason);
      row.reactionless_goal_error = a.reactionless_goal_error;
      row.reaction_rotation = a.reaction_rotation;
      row.direct_move_rotation = a.direct_move_rotation;
    }
    fillFromSummary(row, planSummaryJson("", r, cfg));
    if (row.simulated) simulateCase(model, cfg, r, sim, row);
  } catch (const NumericalError& e) {
    row.exit_code = 1;
    row.stop_reason = "numerical_failure";
    row.error = e.what();
  } catch (const InputError& e) {  // found by the run itself (tf auto: the tf it chooses)
    row.exit_code = 2;
    row.stop_reason = "bad_input";
    row.error = e.what();
  }
  if (row.exit_code == 1 || row.exit_code == 2) {  // the plan failed: the solve's report is its failure
    if (shoots) row.shooting_reason = row.stop_reason;
    row.shooting_iterations = row.shooting_jacobian_rank = 0;
    row.shooting_residual = row.shooting_jacobian_sigma_ratio = row.ee_goal_error = 0.0;
    if (reacts) row.reactionless_stop_reason = row.stop_reason;
    row.reaction_finish = 0;
    row.reactionless_goal_error = row.reaction_rotation = row.direct_move_rotation = 0.0;
    fillFromSummary(row, nlohmann::json::object());  // 0 and not_run
  }
  row.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return row;
}

}  // namespace

SweepRow runSweepCase(const SweepCases& cases, const Model& model, long long i, int worker,
                      const std::string& trajectory_path) {
  return runCase(cases, model, i, worker, trajectory_path, /*checked=*/false);
}

void checkSweepCases(const SweepCases& cases, const Model& model) {
  for (long long i = 0; i < cases.size(); ++i) {
    try {
      if (cases.variesModel()) {
        const Model varied = cases.modelOf(i);
        static_cast<void>(caseConfig(cases, varied, i));
      } else {
        static_cast<void>(caseConfig(cases, model, i));
      }
      if (cases.definition().simulate) static_cast<void>(caseSimulateConfig(cases, i));
    } catch (const InputError& e) {
      const std::string what = e.what();
      const std::string prefix = cases.definition().file + ": case " + std::to_string(i);
      throw InputError(what.rfind(cases.definition().file, 0) == 0 ? what : prefix + ": " + what);
    }
  }
}

std::vector<SweepRow> runSweep(const SweepCases& cases, const Model& model, const SweepOptions& o,
                               SweepJournal* journal,
                               const std::function<void(const std::vector<SweepRow>&)>& snapshot,
                               SweepRemote* remote, long long* cases_run) {
  const long long N = cases.size();
  if (!o.cases_checked) checkSweepCases(cases, model);
  std::vector<SweepRow> rows(static_cast<std::size_t>(N));
  // finished[i]: row i is final (set with release by its worker, read with acquire by the
  // snapshots); the journal's rows are finished from the start
  std::vector<std::atomic<char>> finished(static_cast<std::size_t>(N));
  for (auto& f : finished) f.store(0, std::memory_order_relaxed);
  long long recovered = 0;
  if (journal)
    for (const SweepRow& r : journal->recovered())
      if (r.index >= 0 && r.index < N && !finished[static_cast<std::size_t>(r.index)].load() &&
          (o.trajectories_dir.empty() || !(r.exit_code == 0 || r.exit_code == 3) ||  // a plan that ran has its file
           ::access(sweepTrajectoryPath(o.trajectories_dir, r.index).c_str(), R_OK) == 0)) {
        rows[static_cast<std::size_t>(r.index)] = r;
        finished[static_cast<std::size_t>(r.index)].store(1, std::memory_order_release);
        ++recovered;
      }
  std::vector<long long> todo;
  for (long long i = 0; i < N; ++i)
    if (!finished[static_cast<std::size_t>(i)].load(std::memory_order_relaxed)) todo.push_back(i);
  const long long T = static_cast<long long>(todo.size());
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  int threads = static_cast<int>(std::min<long long>(o.threads > 0 ? o.threads : hw, std::max(1LL, T)));
#ifdef RNSIM_CHECK_MALLOC
  // the allocation check toggles Eigen's process-wide flag (NoMallocScope): one worker only
  threads = 1;
#endif
  // workers pull indices into todo from one counter and write their own rows: no lock while a
  // case runs (the journal's append takes one per finished case); they share the read-only
  // model and definition. An exception other than a case's own failure stops the sweep.
  std::atomic<long long> next{0}, done{0};
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  std::mutex failure_lock;
  // a finished row: journalled, kept, counted (a local worker's or one from remote)
  auto finish = [&](SweepRow&& row) {
    const long long i = row.index;
    if (i < 0 || i >= N || finished[static_cast<std::size_t>(i)].load(std::memory_order_acquire))
      throw std::logic_error("sweep: a row for case " + std::to_string(i) + " that is not outstanding");
    if (journal) journal->append(row);
    rows[static_cast<std::size_t>(i)] = std::move(row);
    finished[static_cast<std::size_t>(i)].store(1, std::memory_order_release);
    done.fetch_add(1);
  };
  auto take = [&]() -> long long {
    if (stop.load()) return -1;
    const long long k = next.fetch_add(1);
    return k < T ? todo[static_cast<std::size_t>(k)] : -1;
  };
  auto work = [&](int worker) {
    try {
      for (long long i; (i = take()) >= 0;)
        finish(runCase(cases, model, i, worker,
                       o.trajectories_dir.empty() ? "" : sweepTrajectoryPath(o.trajectories_dir, i),
                       /*checked=*/true));  // checkSweepCases above
    } catch (...) {
      const std::lock_guard<std::mutex> g(failure_lock);
      if (!failure) failure = std::current_exception();
      stop = true;
    }
  };
  auto finishedRows = [&] {
    std::vector<SweepRow> out;
    for (long long i = 0; i < N; ++i)
      if (finished[static_cast<std::size_t>(i)].load(std::memory_order_acquire)) out.push_back(rows[static_cast<std::size_t>(i)]);
    return out;
  };
  if (recovered > 0) std::cerr << "sweep: " << recovered << " of " << N << " cases from the journal, " << T << " to run\n";
  Progress progress(T);
  std::vector<std::thread> pool;
  // the workers are joined on every way out (a thread that cannot start, an exception here)
  struct Joiner {
    std::vector<std::thread>& pool;
    std::atomic<bool>& stop;
    ~Joiner() {
      stop = true;
      for (std::thread& t : pool)
        if (t.joinable()) t.join();
    }
  } joiner{pool, stop};
  for (int w = 0; w < threads && T > 0; ++w) pool.emplace_back(work, w);
  // this thread: progress, the snapshots of the results file, and the remote cases
  const StopOnSignal signals(o.stop_on_signal);
  auto last_snapshot = std::chrono::steady_clock::now();
  while (done.load() < T && !stop.load()) {
    if (signals.signal() != 0) {
      // no case starts any more; the running ones finish (a second signal ends the process)
      const int sig = signals.signal();
      std::cerr << "\nsweep: stopping on signal " << sig << ": waiting for the running cases (again to stop at once)\n";
      stop = true;
      for (std::thread& t : pool) t.join();
      if (remote) remote->stop();
      const std::vector<SweepRow> kept = finishedRows();
      if (snapshot) snapshot(kept);
      throw SweepInterrupted(sig, static_cast<long long>(kept.size()));
    }
    if (remote) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      try {
        remote->poll(take, finish);
      } catch (...) {
        const std::lock_guard<std::mutex> g(failure_lock);
        if (!failure) failure = std::current_exception();
        stop = true;
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    progress.update(done.load());
    if (snapshot && std::chrono::duration<double>(std::chrono::steady_clock::now() - last_snapshot).count() >= o.snapshot_seconds) {
      snapshot(finishedRows());
      last_snapshot = std::chrono::steady_clock::now();
    }
  }
  for (std::thread& t : pool) t.join();
  if (remote) remote->stop();
  if (failure) std::rethrow_exception(failure);
  progress.update(done.load(), true);
  if (cases_run) *cases_run = done.load();
  return rows;
}

// ---- the journal ----

namespace {

// the shooting columns of a row, by name (the journal's fields and the table's columns)
struct ShootingInteger {
  const char* name;
  long long SweepRow::*member;
};
struct ShootingDouble {
  const char* name;
  double SweepRow::*member;
};
constexpr ShootingInteger kShootingIntegers[] = {{"shooting_iterations", &SweepRow::shooting_iterations},
                                                 {"shooting_jacobian_rank", &SweepRow::shooting_jacobian_rank}};
constexpr ShootingDouble kShootingDoubles[] = {{"shooting_residual", &SweepRow::shooting_residual},
                                               {"shooting_jacobian_sigma_ratio", &SweepRow::shooting_jacobian_sigma_ratio}};
constexpr ShootingDouble kReactionDoubles[] = {{"reactionless_goal_error", &SweepRow::reactionless_goal_error},
                                               {"reaction_rotation", &SweepRow::reaction_rotation},
                                               {"direct_move_rotation", &SweepRow::direct_move_rotation}};

nlohmann::json rowJson(const SweepRow& r) {
  nlohmann::json j = {{"case", r.index},
          {"exit_code", r.exit_code},
          {"stop_reason", r.stop_reason},
          {"error", r.error},
          {"goal_reached", r.goal_reached},
          {"goal_error", r.goal_error},
          {"max_attitude_deviation", r.max_attitude_deviation},
          {"max_base_displacement", r.max_base_displacement},
          {"max_angular_momentum", r.max_angular_momentum},
          {"wall_seconds", r.wall_seconds},
          {"segments", r.segments},
          {"rhs_evaluations", r.rhs_evaluations},
          {"worker", r.worker}};
  if (r.simulated) {
    j["sim_exit_code"] = r.sim_exit_code;
    j["sim_stop_reason"] = r.sim_stop_reason;
    j["sim_error"] = r.sim_error;
    j["sim_goal_error"] = r.sim_goal_error;
    j["sim_max_tracking_error"] = r.sim_max_tracking_error;
    j["sim_max_joint_torque"] = r.sim_max_joint_torque;
    j["sim_max_effort_limit_ratio"] = r.sim_max_effort_limit_ratio;
    j["sim_max_attitude_deviation"] = r.sim_max_attitude_deviation;
    j["sim_max_base_displacement"] = r.sim_max_base_displacement;
    j["sim_max_angular_momentum"] = r.sim_max_angular_momentum;
    j["sim_wall_seconds"] = r.sim_wall_seconds;
    j["sim_rhs_evaluations"] = r.sim_rhs_evaluations;
  }
  if (r.shooting_columns) {
    j["shooting_reason"] = r.shooting_reason;
    for (const ShootingInteger& c : kShootingIntegers) j[c.name] = r.*c.member;
    for (const ShootingDouble& c : kShootingDoubles) j[c.name] = r.*c.member;
  }
  if (r.ee_goal_column) j["ee_goal_error"] = r.ee_goal_error;
  if (r.reaction_columns) {
    j["reaction_finish"] = r.reaction_finish;
    j["reactionless_stop_reason"] = r.reactionless_stop_reason;
    for (const ShootingDouble& c : kReactionDoubles) j[c.name] = r.*c.member;
  }
  for (const SummaryColumn& c : summaryColumns()) {
    if (!rowHas(r, c.group)) continue;
    if (c.text) j[c.column] = r.*c.text;
    else if (c.integer) j[c.column] = r.*c.integer;
    else j[c.column] = r.*c.real;
  }
  return j;
}

SweepRow rowOf(const nlohmann::json& j) {
  SweepRow r;
  r.index = j.at("case").get<long long>();
  r.exit_code = j.at("exit_code").get<int>();
  r.stop_reason = j.at("stop_reason").get<std::string>();
  r.error = j.at("error").get<std::string>();
  r.goal_reached = j.at("goal_reached").get<bool>();
  r.goal_error = j.at("goal_error").get<double>();
  r.max_attitude_deviation = j.at("max_attitude_deviation").get<double>();
  r.max_base_displacement = j.at("max_base_displacement").get<double>();
  r.max_angular_momentum = j.at("max_angular_momentum").get<double>();
  r.wall_seconds = j.at("wall_seconds").get<double>();
  r.segments = j.at("segments").get<long long>();
  r.rhs_evaluations = j.at("rhs_evaluations").get<long long>();
  r.worker = j.at("worker").get<int>();
  if (j.contains("sim_exit_code")) {
    r.simulated = true;
    r.sim_exit_code = j.at("sim_exit_code").get<int>();
    r.sim_stop_reason = j.at("sim_stop_reason").get<std::string>();
    r.sim_error = j.at("sim_error").get<std::string>();
    r.sim_goal_error = j.at("sim_goal_error").get<double>();
    r.sim_max_tracking_error = j.at("sim_max_tracking_error").get<double>();
    r.sim_max_joint_torque = j.at("sim_max_joint_torque").get<double>();
    r.sim_max_effort_limit_ratio = j.at("sim_max_effort_limit_ratio").get<double>();
    r.sim_max_attitude_deviation = j.at("sim_max_attitude_deviation").get<double>();
    r.sim_max_base_displacement = j.at("sim_max_base_displacement").get<double>();
    r.sim_max_angular_momentum = j.at("sim_max_angular_momentum").get<double>();
    r.sim_wall_seconds = j.at("sim_wall_seconds").get<double>();
    r.sim_rhs_evaluations = j.at("sim_rhs_evaluations").get<long long>();
  }
  if (j.contains("shooting_reason")) {
    r.shooting_columns = true;
    r.shooting_reason = j.at("shooting_reason").get<std::string>();
    for (const ShootingInteger& c : kShootingIntegers) r.*c.member = j.at(c.name).get<long long>();
    for (const ShootingDouble& c : kShootingDoubles) r.*c.member = j.at(c.name).get<double>();
  }
  if (j.contains("ee_goal_error")) {
    r.ee_goal_column = true;
    r.ee_goal_error = j.at("ee_goal_error").get<double>();
  }
  if (j.contains("reaction_finish")) {
    r.reaction_columns = true;
    r.reaction_finish = j.at("reaction_finish").get<long long>();
    r.reactionless_stop_reason = j.at("reactionless_stop_reason").get<std::string>();
    for (const ShootingDouble& c : kReactionDoubles) r.*c.member = j.at(c.name).get<double>();
  }
  r.sampled_columns = j.contains("max_effort_limit_ratio");
  for (const SummaryColumn& c : summaryColumns()) {
    if (!rowHas(r, c.group)) continue;
    if (c.text) r.*c.text = j.at(c.column).get<std::string>();
    else if (c.integer) r.*c.integer = j.at(c.column).get<long long>();
    else r.*c.real = j.at(c.column).get<double>();
  }
  return r;
}

// version 2: the rows hold the columns of summaryColumns (version 1's rows lack them)
const char kJournalMagic[] = "rnsim.sweep.journal 2 ";
const char kJournalMagicBefore[] = "rnsim.sweep.journal 1 ";

// all of text to fd (false with errno set when a write fails)
bool writeAll(int fd, const std::string& text) {
  for (std::size_t put = 0; put < text.size();) {
    const ssize_t w = ::write(fd, text.data() + put, text.size() - put);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    put += static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

std::string sweepRowText(const SweepRow& row) { return rowJson(row).dump(); }
SweepRow sweepRowFromText(const std::string& text) { return rowOf(nlohmann::json::parse(text)); }

struct SweepJournal::Lock {
  std::mutex m;
};

std::string sweepIdentity(const SweepCases& cases, const std::string& model_path) {
  std::uint64_t h = fnv1a(kFnvBasis, cases.definition().text);
  std::ifstream in(model_path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  h = fnv1a(h, "\n--model--\n" + ss.str() + "\n--cases--\n" + std::to_string(cases.size()));
  return hex(h, 16) + " cases " + std::to_string(cases.size());
}

SweepJournal::SweepJournal(const std::string& path, const std::string& id)
    : path_(path), lock_(std::make_unique<Lock>()) {
  const std::string header = std::string(kJournalMagic) + id + "\n";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw IoError(path + ": cannot open the journal: " + std::strerror(errno));
  // from here a failure closes the journal before it throws (the destructor does not run)
  auto fail = [&](const auto& error) {
    ::close(fd_);
    fd_ = -1;
    throw error;
  };
  std::string text;
  {
    char buf[65536];
    for (ssize_t n; (n = ::read(fd_, buf, sizeof buf)) != 0;) {
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) break;
      text.append(buf, static_cast<std::size_t>(n));
    }
  }
  if (!text.empty() && text.rfind(kJournalMagicBefore, 0) == 0)
    fail(InputError(path + ": the journal of an older rnsim (journal format 1, whose rows lack columns this rnsim "
                           "writes): finish that sweep with the rnsim that started it, or remove the journal "
                           "(or pass --force) to start again"));
  if (!text.empty() && text.rfind(kJournalMagic, 0) != 0)
    fail(InputError(path + ": not an rnsim sweep journal: remove it or give another --out"));
  if (!text.empty() && text.compare(0, header.size(), header) != 0)
    fail(InputError(path + ": the journal of another sweep (its file, model or number of cases differ): "
                           "remove it (or pass --force) to start again, or give another --out"));
  std::size_t keep = text.empty() ? 0 : header.size();  // the bytes up to the last valid line
  std::vector<char> seen;
  for (std::size_t at = keep; at < text.size();) {
    const std::size_t nl = text.find('\n', at);
    if (nl == std::string::npos) break;  // cut by a kill: dropped
    const std::string line = text.substr(at, nl - at);
    at = nl + 1;
    const std::size_t sp = line.rfind(' ');
    if (sp == std::string::npos || line.size() - sp - 1 != 8) continue;
    const std::string body = line.substr(0, sp);
    if (hex(crc32(body), 8) != line.substr(sp + 1)) continue;  // damaged: dropped
    try {
      const SweepRow r = sweepRowFromText(body);
      if (r.index < 0 || r.index >= kMaxCases) continue;  // no sweep has more cases
      if (static_cast<std::size_t>(r.index) >= seen.size()) seen.resize(static_cast<std::size_t>(r.index) + 1, 0);
      if (!seen[static_cast<std::size_t>(r.index)]) recovered_.push_back(r);
      seen[static_cast<std::size_t>(r.index)] = 1;
      keep = at;
    } catch (const std::exception&) {
      continue;
    }
  }
  // appended lines start after the last valid one (a cut line would swallow the next)
  if (text.size() != keep && ::ftruncate(fd_, static_cast<off_t>(keep)) != 0)
    fail(IoError(path + ": cannot cut the journal's damaged end: " + std::strerror(errno)));
  if (::lseek(fd_, static_cast<off_t>(keep), SEEK_SET) < 0 || (text.empty() && !writeAll(fd_, header)))
    fail(IoError(path + ": cannot write the journal: " + std::strerror(errno)));
}

SweepJournal::~SweepJournal() {
  if (fd_ >= 0) ::close(fd_);
}

void SweepJournal::append(const SweepRow& row) {
  const std::string body = sweepRowText(row);
  const std::string line = body + " " + hex(crc32(body), 8) + "\n";
  const std::lock_guard<std::mutex> g(lock_->m);
  if (!writeAll(fd_, line)) throw IoError(path_ + ": cannot write the journal: " + std::strerror(errno));
}

void SweepJournal::remove() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(path_.c_str());
}

void writeSweepFile(const std::string& path, const SweepCases& cases, const std::vector<SweepRow>& rows,
                    bool complete, const std::string& trajectories_dir, const SweepTiming* timing) {
  const SweepDefinition& def = cases.definition();
  const std::lock_guard<std::mutex> lock(fileLock());
  h5::File f = h5::File::create(path);
  writeFormatAttributes(f, "rnsim.sweep");
  f.setAttribute("sweep_file", def.file);
  f.setAttribute("cases", static_cast<long long>(cases.size()));
  f.setAttribute("cases_done", static_cast<long long>(rows.size()));
  f.setAttribute("complete", complete);
  if (timing) {  // the command that completed it: its cases and time
    f.setAttribute("wall_seconds", timing->wall_seconds);
    f.setAttribute("cases_run", timing->cases_run);
    f.setAttribute("cases_per_second", timing->casesPerSecond());
  }
  f.writeString("sweep", def.text).setAttribute("units", "none");
  // the joints' names and units, for the per-joint columns (q0, qf, ...)
  writeModelGroup(f, cases.model());
  if (!trajectories_dir.empty()) {
    if (complete) {
      h5::Group t = f.createGroup("trajectories");
      for (const SweepRow& r : rows)  // a case whose plan failed (exit 1 or 2) has none
        if (r.exit_code == 0 || r.exit_code == 3)
          t.copyGroup(h5::File::openReadOnly(sweepTrajectoryPath(trajectories_dir, r.index)), std::to_string(r.index));
    } else {
      f.setAttribute("trajectories", "in " + trajectories_dir + " until the sweep is complete");
    }
  }
  h5::Group g = f.createGroup("cases");
  const std::size_t N = rows.size();
  auto doubles = [&](const char* name, double SweepRow::*m, const char* units) {
    std::vector<double> v(N);
    for (std::size_t i = 0; i < N; ++i) v[i] = rows[i].*m;
    g.writeDataset(name, v.data(), {N}, units);
  };
  auto integers = [&](const char* name, auto get, const char* units) {
    std::vector<long long> v(N);
    for (std::size_t i = 0; i < N; ++i) v[i] = get(rows[i]);
    g.writeDataset(name, v.data(), {N}, units);
  };
  auto texts = [&](const char* name, std::string SweepRow::*m) {
    std::vector<std::string> v(N);
    for (std::size_t i = 0; i < N; ++i) v[i] = rows[i].*m;
    g.writeDataset(name, v).setAttribute("units", "none");
  };
  integers("case", [](const SweepRow& r) { return r.index; }, "1");
  integers("exit_code", [](const SweepRow& r) { return static_cast<long long>(r.exit_code); }, "1");
  integers("goal_reached", [](const SweepRow& r) { return r.goal_reached ? 1LL : 0LL; }, "1");
  texts("stop_reason", &SweepRow::stop_reason);
  texts("error", &SweepRow::error);
  doubles("goal_error", &SweepRow::goal_error, "rad|m, max-abs over joints");
  integers("segments", [](const SweepRow& r) { return r.segments; }, "1");
  doubles("max_attitude_deviation", &SweepRow::max_attitude_deviation, "rad");
  doubles("max_base_displacement", &SweepRow::max_base_displacement, "m");
  doubles("max_angular_momentum", &SweepRow::max_angular_momentum, "kg m^2/s");
  integers("rhs_evaluations", [](const SweepRow& r) { return r.rhs_evaluations; }, "1");
  doubles("wall_seconds", &SweepRow::wall_seconds, "s");
  integers("worker", [](const SweepRow& r) { return static_cast<long long>(r.worker); }, "1");
  // the further values of the plan's summary, by group (summaryColumns)
  auto summaryGroup = [&](ColumnGroup group) {
    if (!sweepHas(def, group)) return;
    for (const SummaryColumn& c : summaryColumns()) {
      if (c.group != group) continue;
      if (c.text) texts(c.column, c.text);
      else if (c.integer) integers(c.column, [&c](const SweepRow& r) { return r.*c.integer; }, c.units);
      else doubles(c.column, c.real, c.units);
    }
  };
  summaryGroup(ColumnGroup::Always);
  summaryGroup(ColumnGroup::Samples);
  if (def.simulate) {  // the torque-level simulation of each plan
    integers("sim_exit_code", [](const SweepRow& r) { return static_cast<long long>(r.sim_exit_code); }, "1");
    texts("sim_stop_reason", &SweepRow::sim_stop_reason);
    texts("sim_error", &SweepRow::sim_error);
    doubles("sim_goal_error", &SweepRow::sim_goal_error, "rad|m, max-abs over joints");
    doubles("sim_max_tracking_error", &SweepRow::sim_max_tracking_error, "rad|m, max-abs over joints");
    doubles("sim_max_joint_torque", &SweepRow::sim_max_joint_torque, "N m|N, max-abs over joints");
    doubles("sim_max_effort_limit_ratio", &SweepRow::sim_max_effort_limit_ratio, "1");
    doubles("sim_max_attitude_deviation", &SweepRow::sim_max_attitude_deviation, "rad");
    doubles("sim_max_base_displacement", &SweepRow::sim_max_base_displacement, "m");
    doubles("sim_max_angular_momentum", &SweepRow::sim_max_angular_momentum, "kg m^2/s");
    integers("sim_rhs_evaluations", [](const SweepRow& r) { return r.sim_rhs_evaluations; }, "1");
    doubles("sim_wall_seconds", &SweepRow::sim_wall_seconds, "s");
  }
  const bool cartesian = sweepHasEndEffectorGoals(def);
  if (sweepShoots(def)) {  // the shooting solve of each case (docs/sweeps.md)
    texts("shooting_reason", &SweepRow::shooting_reason);
    integers("shooting_iterations", [](const SweepRow& r) { return r.shooting_iterations; }, "1");
    doubles("shooting_residual", &SweepRow::shooting_residual,
            cartesian ? "m|rad, max over the end effectors' distances and angles" : "rad|m, max-abs over joints");
    doubles("shooting_jacobian_sigma_ratio", &SweepRow::shooting_jacobian_sigma_ratio, "1");
    integers("shooting_jacobian_rank", [](const SweepRow& r) { return r.shooting_jacobian_rank; }, "1");
  }
  summaryGroup(ColumnGroup::Shooting);
  if (cartesian) doubles("ee_goal_error", &SweepRow::ee_goal_error, "m|rad, max over the end effectors' distances and angles");
  summaryGroup(ColumnGroup::Cartesian);
  if (sweepAllowsReaction(def)) {  // the least-reaction finish of each case (docs/shooting.md)
    integers("reaction_finish", [](const SweepRow& r) { return r.reaction_finish; }, "1");
    texts("reactionless_stop_reason", &SweepRow::reactionless_stop_reason);
    doubles("reactionless_goal_error", &SweepRow::reactionless_goal_error, "rad|m, max-abs over joints");
    doubles("reaction_rotation", &SweepRow::reaction_rotation, "rad");
    doubles("direct_move_rotation", &SweepRow::direct_move_rotation, "rad");
  }
  summaryGroup(ColumnGroup::Reaction);
  // the varied parameters, one column each: numbers as float64 (lists as (cases, N)), choices
  // and texts as strings
  for (std::size_t a = 0; a < def.axes.size(); ++a) {
    const std::string& key = def.axes[a].key;
    // the option's type and unit: of plan, of simulate (simulate.KEY) or of the model variation
    OptionType type = OptionType::Text;
    std::string unit = "none";
    auto from = [&](const auto* o) {
      if (!o) return;
      type = o->type;
      unit = o->unit.empty() ? "1" : o->unit;
    };
    if (def.axes[a].modelKey()) {
      type = isMountOffset(key) ? OptionType::NumberList : OptionType::Number;
      unit = key == "model.base_mass_scale" ? "1" : key == "model.payload_mass" ? "kg" : "m";
    } else if (def.axes[a].simulateKey()) {
      from(findOption(simulateOptions(), key.substr(9)));
    } else {
      from(findOption(planOptions(), key));
    }
    const bool numeric = type == OptionType::Number || type == OptionType::Integer || type == OptionType::NumberList;
    std::vector<std::string> text(N);
    for (std::size_t i = 0; i < N; ++i) text[i] = cases.axisValue(a, rows[i].index);
    const std::string& units = unit;
    // a value that is a keyword ("auto" for tf) or lists of different lengths: a string column
    std::size_t width = 0;
    bool numbers = true;
    for (std::size_t i = 0; i < N && numeric && numbers; ++i) {
      try {
        const std::size_t w = parseNumberList(text[i], key).size();
        if (i == 0) width = w;
        numbers = w == width;
      } catch (const InputError&) {
        numbers = false;
      }
    }
    if (!numeric || !numbers) {
      g.writeDataset(key, text).setAttribute("units", "none");
      continue;
    }
    std::vector<double> v;
    for (std::size_t i = 0; i < N; ++i) {
      std::vector<double> x = parseNumberList(text[i], key);
      // the attitude the plan used and its file records (its first base_orientation row): the
      // value normalised (a value beyond the tolerance was refused with its case: kept as written)
      if (key == "base_quaternion" && x.size() == 4) {
        const Vec4 q(x[0], x[1], x[2], x[3]);
        if (q.allFinite() && std::abs(q.norm() - 1.0) <= kUnitQuaternionTol) {
          const Vec4 u = normalisedQuaternion(q);
          x.assign(u.data(), u.data() + 4);
        }
      }
      v.insert(v.end(), x.begin(), x.end());
    }
    if (type == OptionType::Integer) {  // counts stay integers (int64)
      std::vector<long long> n(v.begin(), v.end());
      g.writeDataset(key, n.data(), {N}, units);
      continue;
    }
    const bool list = type == OptionType::NumberList;
    g.writeDataset(key, v.data(), list ? std::vector<std::size_t>{N, width} : std::vector<std::size_t>{N}, units);
  }
  f.commit();
}

}  // namespace rnsim
