#include "experiments/simulate.hpp"

#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "engine/error.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"
#include "engine/urdf.hpp"
#include "experiments/cli_util.hpp"
#include "experiments/io/h5.hpp"
#include "experiments/plan_output.hpp"
#include "experiments/summary.hpp"
#include "planning/options.hpp"
#include "planning/unit_quaternion.hpp"

namespace rnsim {

namespace {

// |q| - 1 of a stored base quaternion: the planner integrates it to ~1e-12 (its projection or
// the quaternion gain); anything beyond the inputs' tolerance is not a rotation
constexpr double kQuaternionNormTol = kUnitQuaternionTol;
// two times of the plan that must agree (a sample at a segment's end), relative to max(1, |t|)
constexpr double kTimeTol = 1e-9;

bool sameTime(double a, double b) { return std::abs(a - b) <= kTimeTol * std::max({1.0, std::abs(a), std::abs(b)}); }

std::string shapeText(const std::vector<std::size_t>& d) {
  if (d.empty()) return "scalar";
  std::string s = "(";
  for (std::size_t k = 0; k < d.size(); ++k) s += (k ? ", " : "") + std::to_string(d[k]);
  return s + ")";
}

// the group of a sweep file that loc names, checked: the sweep kept that case
h5::Group openPlanGroup(const h5::File& f, const PlanLocation& loc) {
  if (loc.group.empty()) return f.openGroup("/");
  const std::string at = loc.file + ": " + loc.group + ": ";
  std::string format;
  if (f.hasAttribute("format") && f.attributeTypeClass("format") == h5::TypeClass::String)
    format = f.readAttributeString("format");
  if (format == "rnsim.trajectory")
    throw InputError(at + "a group path after ':' names the plan a sweep kept, and " + loc.file +
                     " is a plan or simulation file itself (give it without ':" + loc.group + "')");
  if (format != "rnsim.sweep")
    throw InputError(at + "not a sweep results file of rnsim (root attribute format " +
                     (format.empty() ? std::string("missing") : "'" + format + "'") +
                     "): FILE:/trajectories/I names a case a sweep kept with --keep-trajectories");
  const std::string kTrajectories = "/trajectories/";
  const std::string name = loc.group.rfind(kTrajectories, 0) == 0 ? loc.group.substr(kTrajectories.size()) : "";
  if (name.empty() || name.find('/') != std::string::npos)
    throw InputError(at + "not a case the sweep kept (a kept case is the group /trajectories/I)");
  const h5::ObjectKind kind = f.kindOf(loc.group);
  if (kind == h5::ObjectKind::Group) return f.openGroup(loc.group);
  if (kind != h5::ObjectKind::None) throw InputError(at + "is not a group (a kept case is the group /trajectories/I)");
  if (f.kindOf("trajectories") != h5::ObjectKind::Group) {
    std::string why = "run it with --keep-trajectories";
    if (f.hasAttribute("trajectories") && f.attributeTypeClass("trajectories") == h5::TypeClass::String)
      why = "the sweep is not complete: its plans are " + f.readAttributeString("trajectories");
    throw InputError(at + "the sweep kept no trajectories (" + why + ")");
  }
  std::vector<std::string> kept = f.openGroup("trajectories").childNames();
  // in case order (HDF5 lists names as text: 0, 1, 10, 100, 2): a shorter whole number is smaller
  const auto whole = [](const std::string& s) {
    return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
  };
  std::stable_sort(kept.begin(), kept.end(), [&](const std::string& a, const std::string& b) {
    if (whole(a) != whole(b)) return whole(a);
    return whole(a) && a.size() != b.size() ? a.size() < b.size() : a < b;
  });
  std::string list;
  for (std::size_t k = 0; k < kept.size() && k < 10; ++k) list += (k ? ", " : "") + kept[k];
  if (kept.size() > 10) list += ", ... (" + std::to_string(kept.size()) + " in all)";
  throw InputError(at + "case " + name + " was not kept (the sweep kept " + (kept.empty() ? std::string("none") : list) +
                   "; a case whose plan failed, exit_code 1 or 2, has none)");
}

// A plan file read value by value, each checked as it is read: presence, type, shape, finite
// values, and the /config options through the plan option table's own checks (the same as on
// the command line). Problems are InputError "FILE: /path: problem".
class PlanReader {
 public:
  explicit PlanReader(const std::string& path)
      : path_(path), location_(planLocation(path)), f_(h5::File::openReadOnly(location_.file)),
        root_(openPlanGroup(f_, location_)) {}

  /// The plan's root: the file's, or the group a sweep kept it in. Paths "/trajectory/time" of
  /// the readers below are relative to it (at()).
  const h5::Group& file() const { return root_; }
  static std::string at(const std::string& p) { return !p.empty() && p.front() == '/' ? p.substr(1) : p; }

  [[noreturn]] void bad(const std::string& where, const std::string& problem) const {
    throw InputError(path_ + ": " + where + ": " + problem);
  }

  /// True when the dataset exists; a group or other object under its name is refused.
  bool hasDataset(const std::string& p) const {
    const h5::ObjectKind k = root_.kindOf(at(p));
    if (k == h5::ObjectKind::None) return false;
    if (k != h5::ObjectKind::Dataset) bad(p, "is not a dataset");
    return true;
  }
  h5::Dataset dataset(const std::string& p) const {
    if (!hasDataset(p)) bad(p, "missing (a plan written by rnsim plan has it)");
    return root_.openDataset(at(p));
  }

  /// A numeric dataset of rank shape.size() whose dimensions are shape's, kAny matching any;
  /// every value finite. The shape read goes to *dims.
  static constexpr std::size_t kAny = static_cast<std::size_t>(-1);
  std::vector<double> numbers(const std::string& p, const std::vector<std::size_t>& shape, const std::string& shape_name,
                              std::vector<std::size_t>* dims = nullptr) const {
    const h5::Dataset d = dataset(p);
    const h5::TypeClass c = d.typeClass();
    if (c != h5::TypeClass::Float && c != h5::TypeClass::Integer)
      bad(p, std::string("is a dataset of ") + h5::toString(c) + " values, expected numbers");
    const std::vector<std::size_t> got = d.dims();
    bool fits = got.size() == shape.size();
    for (std::size_t k = 0; fits && k < got.size(); ++k) fits = shape[k] == kAny || shape[k] == got[k];
    if (!fits) bad(p, "has shape " + shapeText(got) + ", expected " + shape_name);
    std::vector<double> v = root_.readDoubles(at(p));
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i])) {
        std::string at = "element " + std::to_string(i);
        if (got.size() == 2 && got[1] > 0)
          at = "row " + std::to_string(i / got[1]) + ", column " + std::to_string(i % got[1]);
        bad(p, at + " is " + numberText(v[i]) + ", not a finite number");
      }
    if (dims) *dims = got;
    return v;
  }

  /// A 1-D string dataset (of n entries unless n is kAny).
  std::vector<std::string> strings(const std::string& p, std::size_t n = kAny) const {
    const h5::Dataset d = dataset(p);
    const h5::TypeClass c = d.typeClass();
    if (c != h5::TypeClass::String) bad(p, std::string("is a dataset of ") + h5::toString(c) + " values, expected strings");
    const std::vector<std::size_t> got = d.dims();
    if (got.size() != 1 || (n != kAny && got[0] != n))
      bad(p, "has shape " + shapeText(got) + ", expected (" + (n == kAny ? std::string("n") : std::to_string(n)) + ")");
    return root_.readStrings(at(p));
  }

  /// A scalar string dataset.
  std::string text(const std::string& p) const {
    const h5::Dataset d = dataset(p);
    if (d.typeClass() != h5::TypeClass::String) bad(p, "is not a string dataset");
    const std::vector<std::size_t> got = d.dims();
    if (!(got.empty() || (got.size() == 1 && got[0] == 1))) bad(p, "has shape " + shapeText(got) + ", expected scalar");
    return root_.readString(at(p));
  }

  // ---- attributes: `where` names them in messages ----

  /// A one-element attribute of numbers (an integer one too).
  double attributeNumber(const h5::Object& o, const std::string& name, const std::string& where) const {
    const h5::TypeClass c = o.attributeTypeClass(name);
    if (c != h5::TypeClass::Float && c != h5::TypeClass::Integer)
      bad(where, std::string("is a ") + h5::toString(c) + " attribute, expected a number");
    const std::vector<double> v = o.readAttributeDoubles(name);
    if (v.size() != 1) bad(where, "has " + std::to_string(v.size()) + " elements, expected 1");
    return v[0];
  }
  long long attributeInteger(const h5::Object& o, const std::string& name, const std::string& where) const {
    const h5::TypeClass c = o.attributeTypeClass(name);
    if (c != h5::TypeClass::Integer) bad(where, std::string("is a ") + h5::toString(c) + " attribute, expected an integer");
    const std::vector<std::size_t> d = o.attributeDims(name);
    if (!(d.empty() || (d.size() == 1 && d[0] == 1))) bad(where, "has shape " + shapeText(d) + ", expected scalar");
    return o.readAttributeInt(name);
  }
  std::string attributeText(const h5::Object& o, const std::string& name, const std::string& where) const {
    const h5::TypeClass c = o.attributeTypeClass(name);
    if (c != h5::TypeClass::String) bad(where, std::string("is a ") + h5::toString(c) + " attribute, expected a string");
    const std::vector<std::string> v = o.readAttributeStrings(name);
    if (v.size() != 1) bad(where, "has " + std::to_string(v.size()) + " elements, expected 1");
    return v[0];
  }
  std::vector<double> attributeNumbers(const h5::Object& o, const std::string& name, const std::string& where) const {
    const h5::TypeClass c = o.attributeTypeClass(name);
    if (c != h5::TypeClass::Float && c != h5::TypeClass::Integer)
      bad(where, std::string("is a ") + h5::toString(c) + " attribute, expected numbers");
    if (o.attributeDims(name).size() > 1) bad(where, "has shape " + shapeText(o.attributeDims(name)) + ", expected a list");
    return o.readAttributeDoubles(name);
  }

  /// A /config attribute as the plan option of the same name: read by the row's type, checked
  /// by the row (its range, finiteness, choices: the command line's checks).
  OptionValue option(const h5::Group& config, const std::string& name) const {
    const OptionSpec<PlanConfig>* o = findOption(planOptions(), name);
    if (o == nullptr) throw std::logic_error("readPlanFile: no plan option '" + name + "'");
    const std::string where = "/config/" + name;
    OptionValue v;
    switch (o->type) {
      case OptionType::Number: v = OptionValue::ofNumber(attributeNumber(config, name, where)); break;
      case OptionType::Integer: v = OptionValue::ofInteger(attributeInteger(config, name, where)); break;
      case OptionType::Choice: v = OptionValue::ofChoice(attributeText(config, name, where)); break;
      case OptionType::NumberList: v = OptionValue::ofList(attributeNumbers(config, name, where)); break;
      case OptionType::Text: {
        v = OptionValue::ofText(attributeText(config, name, where));
        if (o->text_check) o->text_check(v.text, path_ + ": " + where);
        break;
      }
      case OptionType::Bool: v = OptionValue::ofBool(attributeInteger(config, name, where) != 0); break;
    }
    const std::string problem = o->problem(v);
    if (!problem.empty()) bad(where, problem);
    return v;
  }

 private:
  std::string path_;
  PlanLocation location_;
  h5::File f_;
  h5::Group root_;
};

// HDF5 1.10 is not hardened against damaged files: some damage to its internal structures (a
// local heap's size, a string's heap reference in a dataset) makes it read out of bounds. A
// crash while the plan is read ends the process with one line and exit status 2, as for other
// damaged input, not with a segmentation fault: nothing has been written yet (simulate creates
// its output after reading the plan), and HDF5's state is past saving, so no exit handler runs
// (_exit). Global heaps, whose damage makes HDF5 loop forever, are checked before HDF5 reads
// them (h5::File::openReadOnly).
char g_crash_file[1024];
std::size_t g_crash_file_len = 0;

void writeAll(const char* s, std::size_t n) noexcept {
  while (n > 0) {
    const ssize_t w = ::write(2, s, n);
    if (w <= 0) return;
    s += w;
    n -= static_cast<std::size_t>(w);
  }
}

extern "C" void onReadCrash(int sig) {
  // async-signal-safe only: write(2) and _exit(2)
  static const char prefix[] = "rnsim: error: ";
  static const char middle[] = ": damaged HDF5 file: the HDF5 library crashed reading it (";
  static const char suffix[] = ")\n";
  const char* name = sig == SIGSEGV ? "SIGSEGV" : sig == SIGBUS ? "SIGBUS" : sig == SIGFPE ? "SIGFPE" : "SIGILL";
  writeAll(prefix, sizeof prefix - 1);
  writeAll(g_crash_file, g_crash_file_len);
  writeAll(middle, sizeof middle - 1);
  writeAll(name, std::strlen(name));
  writeAll(suffix, sizeof suffix - 1);
  ::_exit(2);
}

// the process's address space now, bytes (0 if unknown)
unsigned long long addressSpaceBytes() {
  unsigned long long pages = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%llu", &pages) != 1) pages = 0;
    std::fclose(f);
  }
  return pages * static_cast<unsigned long long>(::sysconf(_SC_PAGESIZE));
}

// While the plan is read, the address space may grow by at most 16 GiB (RLIMIT_AS, restored
// after): a damaged length of a variable-length string (HDF5 trusts the one stored beside the
// heap reference) made HDF5 allocate and clear 1.4e14 bytes, minutes of memset and tens of GB;
// with the limit the allocation fails at once and the read reports an error (one line, exit 2).
class ReadCrashGuard {
 public:
  explicit ReadCrashGuard(const std::string& path) {
    g_crash_file_len = std::min(path.size(), sizeof g_crash_file);
    std::memcpy(g_crash_file, path.data(), g_crash_file_len);
    struct sigaction sa {};
    sa.sa_handler = onReadCrash;
    sigemptyset(&sa.sa_mask);
    for (std::size_t k = 0; k < kSignals.size(); ++k) ::sigaction(kSignals[k], &sa, &old_[k]);
    const unsigned long long now = addressSpaceBytes();
    if (now > 0 && ::getrlimit(RLIMIT_AS, &old_limit_) == 0) {
      struct rlimit lowered = old_limit_;
      const rlim_t cap = static_cast<rlim_t>(now + (16ULL << 30));
      if (lowered.rlim_cur == RLIM_INFINITY || lowered.rlim_cur > cap) {
        lowered.rlim_cur = cap;
        limited_ = ::setrlimit(RLIMIT_AS, &lowered) == 0;
      }
    }
  }
  ~ReadCrashGuard() {
    if (limited_) ::setrlimit(RLIMIT_AS, &old_limit_);
    for (std::size_t k = 0; k < kSignals.size(); ++k) ::sigaction(kSignals[k], &old_[k], nullptr);
  }
  ReadCrashGuard(const ReadCrashGuard&) = delete;
  ReadCrashGuard& operator=(const ReadCrashGuard&) = delete;

 private:
  static constexpr std::array<int, 4> kSignals = {SIGSEGV, SIGBUS, SIGFPE, SIGILL};
  std::array<struct sigaction, 4> old_{};
  struct rlimit old_limit_ {};
  bool limited_ = false;
};

std::vector<VecX> rowsOf(const std::vector<double>& v, std::size_t T, std::size_t width) {
  std::vector<VecX> out(T, VecX(static_cast<Eigen::Index>(width)));
  for (std::size_t i = 0; i < T; ++i)
    for (std::size_t k = 0; k < width; ++k) out[i][static_cast<Eigen::Index>(k)] = v[i * width + k];
  return out;
}

}  // namespace

PlanLocation planLocation(const std::string& plan_path) {
  if (::access(plan_path.c_str(), F_OK) == 0) return {plan_path, ""};
  const std::size_t colon = plan_path.rfind(":/");
  if (colon == std::string::npos || colon == 0) return {plan_path, ""};
  return {plan_path.substr(0, colon), plan_path.substr(colon + 1)};
}

void checkPlanInput(const std::string& plan_path, const std::string& where) {
  const PlanLocation loc = planLocation(plan_path);
  if (loc.group.empty()) return cli::checkInputFile(plan_path, where, "plan file");
  try {
    cli::checkInputFile(loc.file, where, "plan file");
  } catch (const IoError&) {
    throw IoError(where + ": " + plan_path + ": cannot open the file " + loc.file +
                  " (FILE:/GROUP: the plan a sweep kept in group GROUP of FILE)");
  }
}

// ---- summaryJsonOfFile (experiments/summary.hpp): a result file's summary, read by PlanReader ----

namespace {

// the root attributes of a summary, each required unless `absent` gives its value in files
// written before it existed
struct SummaryValues {
  const PlanReader& r;
  const h5::Object& need(const h5::Object& o, const std::string& name, const std::string& where) const {
    if (!o.hasAttribute(name)) r.bad(where, "missing (a file written by rnsim has it)");
    return o;
  }
  double number(const std::string& name) const { return r.attributeNumber(need(r.file(), name, "/" + name), name, "/" + name); }
  long long integer(const std::string& name, std::optional<long long> absent = std::nullopt) const {
    if (absent && !r.file().hasAttribute(name)) return *absent;
    return r.attributeInteger(need(r.file(), name, "/" + name), name, "/" + name);
  }
  std::string text(const h5::Object& o, const std::string& name, const std::string& where) const {
    return r.attributeText(need(o, name, where), name, where);
  }
  std::string text(const std::string& name) const { return text(r.file(), name, "/" + name); }
  StopReason reason(const h5::Object& o, const std::string& name, const std::string& where) const {
    const std::string value = text(o, name, where);
    for (int k = 0; k <= static_cast<int>(StopReason::ReachedWithReaction); ++k)
      if (value == toString(static_cast<StopReason>(k))) return static_cast<StopReason>(k);
    r.bad(where, "'" + value + "' is not a stop reason of rnsim");
  }
  StopReason reason(const std::string& name) const { return reason(r.file(), name, "/" + name); }
  long long groupInteger(const h5::Group& g, const std::string& group, const std::string& name) const {
    const std::string where = "/" + group + "/" + name;
    return r.attributeInteger(need(g, name, where), name, where);
  }
  double groupNumber(const h5::Group& g, const std::string& group, const std::string& name) const {
    const std::string where = "/" + group + "/" + name;
    return r.attributeNumber(need(g, name, where), name, where);
  }
};

// what the two results share (writeSummaryAttributes), and the samples of /trajectory/time
template <class Result>
void readRunSummary(const SummaryValues& v, Result& r) {
  r.goal_reached = v.integer("goal_reached") != 0;
  r.stop_reason = v.reason("stop_reason");
  r.goal_error = v.number("goal_error");
  r.max_attitude_deviation = v.number("max_attitude_deviation");
  r.max_base_displacement = v.number("max_base_displacement");
  r.max_angular_momentum = v.number("max_angular_momentum");
  r.rhs_evaluations = v.integer("rhs_evaluations");
  r.stats.steps = v.integer("steps", 0);
  const std::vector<std::size_t> dims = v.r.dataset("/trajectory/time").dims();
  if (dims.size() != 1) v.r.bad("/trajectory/time", "has shape " + shapeText(dims) + ", expected (samples)");
  r.samples = static_cast<long>(dims[0]);
  r.wall_seconds = v.number("wall_seconds");
}

nlohmann::json planSummaryOfFile(const std::string& path, const SummaryValues& v) {
  PlanResult r;
  PlanConfig cfg;
  const h5::Group& f = v.r.file();
  readRunSummary(v, r);
  r.null_fraction = v.number("null_space_fraction");
  r.frozen_blocks = static_cast<int>(v.integer("frozen_blocks"));
  r.damped_rhs_evaluations = v.integer("damped_rhs_evaluations", 0);
  r.max_velocity_ratio = v.number("max_velocity_limit_ratio");
  r.max_effort_ratio = v.number("max_effort_limit_ratio");
  r.shortest_tf_within_limits = v.number("shortest_tf_within_limits");
  r.method = f.hasAttribute("method") ? parsePlanMethod(v.text("method")) : PlanMethod::Rns;
  cfg.tf_auto = v.integer("tf_auto", 0) != 0;
  r.tf = v.groupNumber(f.openGroup("config"), "config", "tf");  // the tf used
  const long long segments = v.integer("segments");
  for (const std::string& m : v.r.strings("/segments/rns_mode", static_cast<std::size_t>(segments)))
    r.segments.emplace_back().rns = parseRnsMode(m);
  if (f.hasAttribute("reaction_finish")) {
    ReactionReport& a = r.reaction;
    a.requested = true;
    a.applied = v.integer("reaction_finish") != 0;
    a.reactionless_reason = v.reason("reactionless_stop_reason");
    a.reactionless_goal_error = v.number("reactionless_goal_error");
    a.reactionless_max_attitude_deviation = v.number("reactionless_max_attitude_deviation");
    a.reaction_rotation = v.number("reaction_rotation");
    a.direct_move_rotation = v.number("direct_move_rotation");
    a.direct_move_max_attitude_deviation = v.number("direct_move_max_attitude_deviation");
    a.direct_move_goal_reached = v.integer("direct_move_goal_reached") != 0;
    if (f.kindOf("reaction") == h5::ObjectKind::Group) {  // the finish's path (files before it: none)
      const h5::Group g = f.openGroup("reaction");
      a.finish = parseFinishKind(v.r.attributeText(g, "finish", "/reaction attribute finish"));
      a.finish_modes = static_cast<int>(v.groupInteger(g, "reaction", "modes"));
      a.finish_cost_line = v.groupNumber(g, "reaction", "cost_line");
      a.finish_cost = v.groupNumber(g, "reaction", "cost");
      a.finish_rotation_line = v.groupNumber(g, "reaction", "rotation_line");
      a.finish_rotation = v.groupNumber(g, "reaction", "rotation");
      a.finish_iterations = static_cast<int>(v.groupInteger(g, "reaction", "iterations"));
      // the finish's length (files before it: the plan's tf, which it ran at)
      a.finish_tf = g.hasAttribute("tf") ? v.groupNumber(g, "reaction", "tf") : r.tf;
    }
  }
  if (r.method == PlanMethod::Shooting) {
    const h5::Group g = f.openGroup("shooting");
    ShootingReport& sh = r.shooting;
    sh.reason = v.reason(g, "reason", "/shooting/reason");
    sh.iterations = static_cast<int>(v.groupInteger(g, "shooting", "iterations"));
    sh.accepted = static_cast<int>(v.groupInteger(g, "shooting", "accepted_iterations"));
    sh.integrations = v.groupInteger(g, "shooting", "integrations");
    sh.rhs_evaluations = v.groupInteger(g, "shooting", "rhs_evaluations");
    sh.sensitivity_evaluations = v.groupInteger(g, "shooting", "sensitivity_evaluations");
    sh.residual = v.groupNumber(g, "shooting", "residual");
    sh.residuals = f.readDoubles("shooting/residuals");
    sh.jacobian_sigma_ratio = v.groupNumber(g, "shooting", "jacobian_sigma_ratio");
    if (g.hasAttribute("best_inside_limits"))
      sh.best_inside_limits = v.groupInteger(g, "shooting", "best_inside_limits") != 0;
    sh.coefficients.resize(0, v.groupInteger(g, "shooting", "modes") + 1);
    sh.jacobian_rank = static_cast<int>(v.groupInteger(g, "shooting", "jacobian_rank"));
    sh.residual_rows = static_cast<int>(v.groupInteger(g, "shooting", "residual_rows"));
    // the start and the segments (files before them: direct, one segment)
    if (g.hasAttribute("start")) sh.start = parseShootingStart(v.r.attributeText(g, "start", "/shooting attribute start"));
    if (g.hasAttribute("rns_segments")) sh.rns_segments = static_cast<int>(v.groupInteger(g, "shooting", "rns_segments"));
    const long long S = g.hasAttribute("shooting_segments") ? v.groupInteger(g, "shooting", "shooting_segments") : 1;
    if (S < 0 || S > 20) v.r.bad("/shooting", "shooting_segments " + std::to_string(S) + " is outside [0, 20]");
    sh.segment_coefficients.assign(static_cast<std::size_t>(S), MatX());
    if (g.hasAttribute("line_segments")) sh.line_segments = static_cast<int>(v.groupInteger(g, "shooting", "line_segments"));
    if (g.hasAttribute("line_reason")) {
      sh.line_reason = v.reason(g, "line_reason", "/shooting/line_reason");
      sh.line_error = v.groupNumber(g, "shooting", "line_error");
      sh.line_min_sigma = v.groupNumber(g, "shooting", "line_min_singular_value");
    }
  }
  if (f.hasAttribute("ee_goal_error")) {  // Cartesian goals: planSummaryJson asks only whether there were any
    r.ee_goal_error = v.number("ee_goal_error");
    cfg.ee_goals.emplace_back();
  }
  return planSummaryJson(path, r, cfg);
}

}  // namespace

nlohmann::json summaryJsonOfFile(const std::string& path) {
  const PlanReader reader(path);
  const SummaryValues v{reader};
  if (v.text("format") != "rnsim.trajectory") reader.bad("/format", "not a plan or simulation file of rnsim");
  if (!reader.hasDataset("/trajectory/joint_torque")) return planSummaryOfFile(path, v);
  SimulateResult r;
  readRunSummary(v, r);
  r.max_tracking_error = v.number("max_tracking_error");
  r.max_joint_torque = v.number("max_joint_torque");
  r.max_effort_limit_ratio = v.number("max_effort_limit_ratio");
  return simulateSummaryJson(path, r);
}

PlanFile readPlanFile(const std::string& path) {
  const ReadCrashGuard guard(path);
  PlanFile p;
  p.path = path;
  p.source = path;
  const PlanReader r(path);
  const h5::Group& f = r.file();
  // ---- what the file is ----
  if (!f.hasAttribute("format")) r.bad("root attribute format", "missing: not an rnsim trajectory file");
  const std::string format = r.attributeText(f, "format", "root attribute format");
  if (format != "rnsim.trajectory") r.bad("root attribute format", "'" + format + "' is not rnsim.trajectory");
  if (!f.hasAttribute("format_version")) r.bad("root attribute format_version", "missing");
  const long long version = r.attributeInteger(f, "format_version", "root attribute format_version");
  if (version != 1) r.bad("root attribute format_version", std::to_string(version) + " is not supported (expected 1)");
  if (f.hasAttribute("content")) {
    const std::string content = r.attributeText(f, "content", "root attribute content");
    std::string from;
    if (content == "simulation" && f.hasAttribute("plan_file") && f.attributeTypeClass("plan_file") == h5::TypeClass::String)
      from = " from " + r.attributeText(f, "plan_file", "root attribute plan_file");
    if (content == "simulation")
      throw InputError(path + ": a simulation file (root attribute content = \"simulation\", written by rnsim simulate" +
                       from + "), not a plan: rnsim simulate drives the plan file written by rnsim plan");
    r.bad("root attribute content", "'" + content + "': not a plan file (rnsim plan writes no content attribute)");
  }
  // ---- the model: its URDF, joints and locked joints ----
  p.urdf = r.text("/model/urdf");
  if (r.hasDataset("/model/edits")) {
    std::string edits;
    for (const std::string& e : r.strings("/model/edits")) edits += (edits.empty() ? "" : "; ") + e;
    r.bad("/model/edits", "the plan's model was changed after loading (" + edits +
                              "): simulate rebuilds the model from /model/urdf and cannot repeat that; "
                              "simulate it in the sweep (run: plan+simulate)");
  }
  if (r.hasDataset("/model/joint_names")) {
    p.joint_names = r.strings("/model/joint_names");
    std::set<std::string> seen;
    for (const std::string& n : p.joint_names)
      if (n.empty() || !seen.insert(n).second)
        r.bad("/model/joint_names", n.empty() ? "an empty joint name" : "joint '" + n + "' is listed twice");
  }
  // the joints locked at load; a file written before they were recorded has neither dataset
  const bool has_names = r.hasDataset("/model/locked_joint_names"), has_values = r.hasDataset("/model/locked_joint_values");
  if (has_names != has_values)
    throw InputError(path + ": /model/" + (has_names ? "locked_joint_values" : "locked_joint_names") +
                     " is missing (it comes with /model/" + (has_names ? "locked_joint_names" : "locked_joint_values") + ")");
  if (has_names) {
    const std::vector<std::string> names = r.strings("/model/locked_joint_names");
    const std::vector<double> values = r.numbers("/model/locked_joint_values", {names.size()},
                                                 "(" + std::to_string(names.size()) + "), one per /model/locked_joint_names");
    for (std::size_t k = 0; k < names.size(); ++k)
      if (!p.locked.emplace(names[k], values[k]).second)
        throw InputError(path + ": /model/locked_joint_names: joint '" + names[k] + "' is listed twice");
  }
  // ---- segments (before the samples: a plan of none has a single sample) ----
  const bool has_segments = f.kindOf("segments") == h5::ObjectKind::Group;
  std::size_t S = 0;
  if (has_segments) {
    std::vector<std::size_t> sd;
    p.segment_start = r.numbers("/segments/start_time", {PlanReader::kAny}, "(S)", &sd);
    S = sd[0];
    p.segment_end = r.numbers("/segments/end_time", {S}, "(" + std::to_string(S) + "), as /segments/start_time");
    if (f.hasAttribute("segments")) {
      const long long s = r.attributeInteger(f, "segments", "root attribute segments");
      if (s < 0 || static_cast<std::size_t>(s) != S)
        r.bad("root attribute segments", std::to_string(s) + ", but /segments/start_time has " + std::to_string(S) + " rows");
    }
    if (S == 0) {
      std::string why;
      if (f.hasAttribute("stop_reason") && f.attributeTypeClass("stop_reason") == h5::TypeClass::String)
        why = " (stop_reason \"" + r.attributeText(f, "stop_reason", "root attribute stop_reason") + "\")";
      throw InputError(path + ": a plan of 0 segments: the planner stopped at its first sample" + why +
                       ", so the plan holds no motion to simulate");
    }
    for (std::size_t k = 0; k < S; ++k) {
      if (!(p.segment_end[k] > p.segment_start[k]))
        r.bad("/segments/end_time", "segment " + std::to_string(k) + " ends at t = " + numberText(p.segment_end[k]) +
                                        ", not after its start_time " + numberText(p.segment_start[k]));
      if (k > 0 && !sameTime(p.segment_start[k], p.segment_end[k - 1]))
        r.bad("/segments/start_time", "segment " + std::to_string(k) + " starts at t = " + numberText(p.segment_start[k]) +
                                          ", not where segment " + std::to_string(k - 1) + " ended (" +
                                          numberText(p.segment_end[k - 1]) + ")");
    }
  }
  // ---- the samples ----
  std::vector<std::size_t> td;
  p.time = r.numbers("/trajectory/time", {PlanReader::kAny}, "(T)", &td);
  const std::size_t T = td[0];
  if (T < 2) r.bad("/trajectory/time", std::to_string(T) + " sample(s): a plan to simulate needs at least two");
  for (std::size_t i = 1; i < T; ++i)
    if (p.time[i] < p.time[i - 1])
      r.bad("/trajectory/time", "sample " + std::to_string(i) + " (t = " + numberText(p.time[i]) + ") comes before sample " +
                                    std::to_string(i - 1) + " (t = " + numberText(p.time[i - 1]) + "): times must not decrease");
  if (!(p.time.back() > p.time.front()))
    r.bad("/trajectory/time", "every sample is at t = " + numberText(p.time.front()) + ": the plan spans no time");
  if (has_segments) {
    if (!sameTime(p.time.front(), p.segment_start.front()))
      r.bad("/trajectory/time", "the first sample is at t = " + numberText(p.time.front()) + ", the first segment starts at " +
                                    numberText(p.segment_start.front()) + " (/segments/start_time)");
    if (!sameTime(p.time.back(), p.segment_end.back()))
      r.bad("/trajectory/time", "the last sample is at t = " + numberText(p.time.back()) + ", the last segment ends at " +
                                    numberText(p.segment_end.back()) + " (/segments/end_time)");
  }
  // N: the joints of /model/joint_names (files before it: joint_position's columns)
  std::vector<std::size_t> qd;
  if (p.joint_names.empty()) {
    r.numbers("/trajectory/joint_position", {T, PlanReader::kAny}, "(T, N) with T = " + std::to_string(T), &qd);
  }
  const std::size_t N = p.joint_names.empty() ? qd[1] : p.joint_names.size();
  const std::string tn = "(T, N) = (" + std::to_string(T) + ", " + std::to_string(N) + ")";
  auto rows = [&](const char* name, std::size_t width, const std::string& shape) {
    return rowsOf(r.numbers(name, {T, width}, shape), T, width);
  };
  p.q = rows("/trajectory/joint_position", N, tn + ", one column per /model/joint_names");
  p.qd = rows("/trajectory/joint_velocity", N, tn);
  p.qdd = rows("/trajectory/joint_acceleration", N, tn);
  const std::string t3 = "(T, 3) with T = " + std::to_string(T);
  const auto bp = rows("/trajectory/base_position", 3, t3);
  const auto bo = rows("/trajectory/base_orientation", 4, "(T, 4) with T = " + std::to_string(T));
  const auto bv = rows("/trajectory/base_linear_velocity", 3, t3);
  const auto bw = rows("/trajectory/base_angular_velocity", 3, t3);
  const auto lm = rows("/trajectory/linear_momentum", 3, t3);
  const auto am = rows("/trajectory/angular_momentum", 3, t3);
  for (std::size_t i = 0; i < T; ++i)
    if (std::abs(bo[i].norm() - 1.0) > kQuaternionNormTol)
      r.bad("/trajectory/base_orientation", "row " + std::to_string(i) + " has norm " + exactNumberText(bo[i].norm()) +
                                                ", not a unit quaternion (w, x, y, z) within " +
                                                numberText(kQuaternionNormTol));
  p.base0.position = bp[0];
  p.base0.quaternion = bo[0].normalized();
  p.twist0 << bv[0], bw[0];
  auto vec3s = [](const std::vector<VecX>& v) {
    std::vector<Vec3> out;
    out.reserve(v.size());
    for (const VecX& x : v) out.emplace_back(x.head<3>());
    return out;
  };
  p.base_position = vec3s(bp);
  p.base_linear_velocity = vec3s(bv);
  p.base_angular_velocity = vec3s(bw);
  p.linear_momentum = vec3s(lm);
  p.angular_momentum = vec3s(am);
  for (const VecX& x : bo) p.base_orientation.emplace_back(x.head<4>());
  // ---- the planner's set-up, when the file has it (rnsim plan writes it) ----
  const bool has_config = f.kindOf("config") == h5::ObjectKind::Group;
  if (has_config) {
    const h5::Group c = f.openGroup("config");
    if (c.hasAttribute("goal_tol")) p.goal_tol = r.option(c, "goal_tol").number;
    if (has_segments && c.hasAttribute("rns") && c.hasAttribute("coupling") && c.hasAttribute("tf") && c.hasAttribute("qf")) {
      p.planner.rns.mode = parseRnsMode(r.option(c, "rns").text);
      p.planner.rns.coupling = parseCouplingKind(r.option(c, "coupling").text);
      if (c.hasAttribute("damping_threshold")) p.planner.rns.damping_threshold = r.option(c, "damping_threshold").number;
      // the rest of the plan's law: the user's arms and the limit term (files before them: none)
      if (c.hasAttribute("arms")) p.arms = parseArmDefinitions(r.option(c, "arms").text, path + ": /config/arms");
      if (c.hasAttribute("limit_gain")) p.planner.limit_gain = r.option(c, "limit_gain").number;
      if (c.hasAttribute("limit_band")) p.planner.limit_band = r.option(c, "limit_band").number;
      p.tf = r.option(c, "tf").number;
      const std::vector<double> qf = r.option(c, "qf").list;
      if (qf.size() != N)
        r.bad("/config/qf", "expected " + std::to_string(N) + " values (one per joint of /model/joint_names), got " +
                                std::to_string(qf.size()));
      p.goal = Eigen::Map<const VecX>(qf.data(), static_cast<Eigen::Index>(qf.size()));
      const bool ee_goal = c.hasAttribute("ee_goal") && !r.option(c, "ee_goal").text.empty();
      // a shooting plan's law is its drive (/shooting/coefficients, (K+1, N))
      if (c.hasAttribute("method") && r.option(c, "method").text == "shooting") {
        std::vector<std::size_t> cd;
        const std::vector<double> cf =
            r.numbers("/shooting/coefficients", {PlanReader::kAny, N}, "(K+1, N) with N = " + std::to_string(N), &cd);
        if (cd[0] < 1) r.bad("/shooting/coefficients", "no mode: a shooting plan's drive has at least one");
        // shooting_start rns: the first rns_segments segments are Extended RNS's; then one drive
        // of K+1 rows per shooting segment (files before them: one segment, no RNS part)
        long long rns_segments = 0, shooting_segments = 1;
        if (f.kindOf("shooting") == h5::ObjectKind::Group) {
          const h5::Group sg = f.openGroup("shooting");
          if (sg.hasAttribute("rns_segments"))
            rns_segments = r.attributeInteger(sg, "rns_segments", "/shooting attribute rns_segments");
          if (sg.hasAttribute("shooting_segments"))
            shooting_segments = r.attributeInteger(sg, "shooting_segments", "/shooting attribute shooting_segments");
        }
        // (a plan stopped mid-motion, joint_limit or singular, ran fewer segments than it solved)
        if (rns_segments < 0 || shooting_segments < 0 || static_cast<std::size_t>(rns_segments) > S)
          r.bad("/shooting", "rns_segments " + std::to_string(rns_segments) + " and shooting_segments " +
                                 std::to_string(shooting_segments) + " do not fit the " + std::to_string(S) + " segments");
        if (shooting_segments > 0 && cd[0] % static_cast<std::size_t>(shooting_segments) != 0)
          r.bad("/shooting/coefficients", std::to_string(cd[0]) + " rows are not K+1 per each of the " +
                                              std::to_string(shooting_segments) + " shooting segments");
        const MatX all = Eigen::Map<const MatX>(cf.data(), static_cast<Eigen::Index>(N), static_cast<Eigen::Index>(cd[0]));
        if (!all.allFinite()) r.bad("/shooting/coefficients", "values must be finite");
        p.segment_coefficients.assign(static_cast<std::size_t>(rns_segments), MatX());
        // cartesian_path line: the first segment is the straight line toward /config/ee_goal
        long long line_segments = 0;
        if (f.kindOf("shooting") == h5::ObjectKind::Group) {
          const h5::Group sg = f.openGroup("shooting");
          if (sg.hasAttribute("line_segments"))
            line_segments = r.attributeInteger(sg, "line_segments", "/shooting attribute line_segments");
          if (line_segments < 0 || line_segments > 1 || (line_segments == 1 && (!ee_goal || rns_segments != 0)))
            r.bad("/shooting", "line_segments " + std::to_string(line_segments) +
                                   ": a straight-line segment is the first of a plan with Cartesian goals (/config/ee_goal)");
          if (line_segments == 1) {
            p.line_segment = 0;
            p.segment_coefficients.emplace_back();
            p.ee_goals = parseEndEffectorGoals(r.option(c, "ee_goal").text, path + ": /config/ee_goal");
            if (c.hasAttribute("ee_frame")) p.ee_frame = parseEeFrame(r.option(c, "ee_frame").text);
            if (c.hasAttribute("ee_tol")) p.line.ee_tol = r.option(c, "ee_tol").number;
            if (c.hasAttribute("line_damping")) p.line.damping = r.option(c, "line_damping").number;
            p.line.gain = sg.hasAttribute("line_gain") ? r.attributeNumber(sg, "line_gain", "/shooting attribute line_gain")
                                                       : kLineGain;
            if (!(p.line.gain >= 0.0 && std::isfinite(p.line.gain)) || !(p.line.damping >= 0.0 && std::isfinite(p.line.damping)) ||
                !(p.line.ee_tol > 0.0))
              r.bad("/shooting", "the straight line's gain, damping (>= 0) and ee_tol (> 0) must be finite");
          }
        }
        const Eigen::Index rows = shooting_segments > 0 ? static_cast<Eigen::Index>(cd[0]) / shooting_segments : 0;
        for (long long k = 0; k < shooting_segments; ++k) p.segment_coefficients.push_back(all.middleCols(k * rows, rows));
      }
      // a least-reaction finish (allow_reaction): the last segment runs unprojected
      if (f.hasAttribute("reaction_finish") && r.attributeInteger(f, "reaction_finish", "root attribute reaction_finish") != 0) {
        if (r.hasDataset("/segments/rns_mode") && r.strings("/segments/rns_mode", S).back() != "none")
          r.bad("/segments/rns_mode", "the last segment is the least-reaction finish (root attribute reaction_finish), "
                                      "but its mode is '" + r.strings("/segments/rns_mode", S).back() + "', not 'none'");
        p.finish_segment = static_cast<int>(S) - 1;
        // its length (/reaction attribute tf; files before it: /config/tf, which it ran at)
        p.finish_tf = p.tf;
        if (f.kindOf("reaction") == h5::ObjectKind::Group) {
          const h5::Group g = f.openGroup("reaction");
          if (g.hasAttribute("tf")) p.finish_tf = r.attributeNumber(g, "tf", "/reaction attribute tf");
          if (!(p.finish_tf > 0.0 && std::isfinite(p.finish_tf)))
            r.bad("/reaction", "attribute tf " + numberText(p.finish_tf) + " s: the finish's length must be positive and finite");
        }
        // finish optimal: its drive (/reaction/coefficients, (K+2, N)); none: the straight line
        if (r.hasDataset("/reaction/coefficients")) {
          std::vector<std::size_t> cd;
          const std::vector<double> cf =
              r.numbers("/reaction/coefficients", {PlanReader::kAny, N}, "(K+2, N) with N = " + std::to_string(N), &cd);
          if (cd[0] < 1) r.bad("/reaction/coefficients", "no mode: the finish's drive has at least one");
          p.finish_coefficients = Eigen::Map<const MatX>(cf.data(), static_cast<Eigen::Index>(N), static_cast<Eigen::Index>(cd[0]));
          if (!p.finish_coefficients.allFinite()) r.bad("/reaction/coefficients", "values must be finite");
        }
      }
      // /config/qf is the solve's, not a goal to check, only where no segment drives toward it:
      // Cartesian goals, every segment with its own drive, no RNS segments, no finish (an edited
      // file with ee_goal on any other plan keeps the check)
      // (the straight-line segment has no drive: it moves toward the Cartesian goals)
      p.cartesian_goal = ee_goal && p.finish_segment < 0 && p.segment_coefficients.size() >= S &&
                         std::all_of(p.segment_coefficients.begin() + (p.line_segment == 0 ? 1 : 0),
                                     p.segment_coefficients.begin() + static_cast<std::ptrdiff_t>(S),
                                     [](const MatX& drive) { return drive.size() > 0; });
      for (std::size_t k = 0; k < S; ++k) {
        const bool finish = static_cast<int>(k) == p.finish_segment;
        const double length = finish ? p.finish_tf : p.tf;
        if (p.segment_end[k] - p.segment_start[k] > length * (1.0 + kTimeTol))
          r.bad("/segments/end_time", "segment " + std::to_string(k) + " lasts " +
                                          numberText(p.segment_end[k] - p.segment_start[k]) + " s, longer than " +
                                          (finish ? "the finish's /reaction tf (" : "/config/tf (") + numberText(length) +
                                          " s)");
      }
      p.has_planner = true;
    }
  }
  return p;
}

namespace {

// a sample may end a hair beyond a limit (the joint-limit event's root tolerance)
constexpr double kLimitTol = 1e-6;
// the momentum the file records against the one its sample's state carries, relative to the
// size of the terms that make it up (both are the same sums, in another order and frame)
constexpr double kMomentumTol = 1e-6;

void checkSamplesAgainstModel(const PlanFile& plan, const Model& model) {
  const std::size_t T = plan.q.size(), n = static_cast<std::size_t>(model.njoints);
  if (plan.qd.size() != T || plan.base_orientation.size() != T || plan.base_linear_velocity.size() != T ||
      plan.base_angular_velocity.size() != T || plan.linear_momentum.size() != T || plan.angular_momentum.size() != T)
    return;  // not read from a file (a library caller's PlanFile): nothing to compare
  for (std::size_t i = 0; i < T; ++i)
    for (std::size_t j = 0; j < n && j < model.lower.size() && j < model.upper.size(); ++j) {
      const double v = plan.q[i][static_cast<Eigen::Index>(j)];
      if (v < model.lower[j] - kLimitTol || v > model.upper[j] + kLimitTol)
        throw InputError(plan.path + ": /trajectory/joint_position: row " + std::to_string(i) + ": joint '" +
                         model.joint_names[j] + "' = " + numberText(v) + " is outside its limits [" +
                         numberText(model.lower[j]) + ", " + numberText(model.upper[j]) + "]");
    }
  Workspace ws(model, /*mass_matrix=*/false);
  for (std::size_t i = 0; i < T; ++i) {
    BasePose base;  // momentum about the CoM does not depend on where the base is
    base.quaternion = plan.base_orientation[i].normalized();
    forwardKinematics(model, ws, base, plan.q[i]);
    computeCoupling(model, ws);
    Vec6 twist;
    twist << plan.base_linear_velocity[i], plan.base_angular_velocity[i];
    const Momentum h = computeMomentum(model, ws, twist, plan.qd[i]);
    const double scale = (ws.Hb.cwiseAbs() * twist.cwiseAbs() + ws.Hbm.cwiseAbs() * plan.qd[i].cwiseAbs()).maxCoeff() *
                         (1.0 + ws.g.norm());
    const double tol = kMomentumTol * scale + 1e-12 * (1.0 + model.total_mass);
    const double dp = (h.P - plan.linear_momentum[i]).cwiseAbs().maxCoeff();
    const double dl = (h.L_com - plan.angular_momentum[i]).cwiseAbs().maxCoeff();
    if (!(dp <= tol && dl <= tol)) {
      const bool linear = !(dp <= tol);
      const Vec3& file = linear ? plan.linear_momentum[i] : plan.angular_momentum[i];
      const Vec3& state = linear ? h.P : h.L_com;
      auto text = [](const Vec3& v) {
        return "(" + numberText(v[0]) + ", " + numberText(v[1]) + ", " + numberText(v[2]) + ")";
      };
      throw InputError(plan.path + ": /trajectory/" + (linear ? "linear_momentum" : "angular_momentum") + ": row " +
                       std::to_string(i) + " is " + text(file) + ", but the sample's base twist, joint rates and "
                       "pose carry " + text(state) + " (the file disagrees with itself)");
    }
  }
}

}  // namespace

Model modelOfPlan(const PlanFile& plan, const std::string& source) {
  UrdfOptions options;
  options.locked = plan.locked;
  Model model = parseUrdfString(plan.urdf, source, options);
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& n : v) s += (s.empty() ? "" : ",") + n;
    return s;
  };
  if (!plan.joint_names.empty() && model.joint_names != plan.joint_names)
    throw InputError(plan.path + ": the model rebuilt from /model/urdf" +
                     (plan.locked.empty() ? std::string() : " with its " + std::to_string(plan.locked.size()) + " locked joint(s)") +
                     " has the joints [" + list(model.joint_names) + "], the plan's /model/joint_names are [" +
                     list(plan.joint_names) + "]");
  const std::size_t n = static_cast<std::size_t>(model.njoints);
  if (!plan.q.empty() && static_cast<std::size_t>(plan.q.front().size()) != n)
    throw InputError(plan.path + ": /trajectory/joint_position has " + std::to_string(plan.q.front().size()) +
                     " columns, the model rebuilt from /model/urdf " + std::to_string(n) + " joints");
  // where the plan starts and where it goes, as the planner checked its q0 and qf: within the
  // model's position limits
  auto within = [&](const VecX& q, const std::string& where) {
    if (static_cast<std::size_t>(q.size()) != n) return;
    for (std::size_t j = 0; j < n && j < model.lower.size() && j < model.upper.size(); ++j) {
      const double v = q[static_cast<Eigen::Index>(j)];
      if (v < model.lower[j] || v > model.upper[j])
        throw InputError(plan.path + ": " + where + ": joint '" + model.joint_names[j] + "' = " + numberText(v) +
                         " is outside its limits [" + numberText(model.lower[j]) + ", " + numberText(model.upper[j]) + "]");
    }
  };
  if (!plan.q.empty()) within(plan.q.front(), "/trajectory/joint_position (the first sample)");
  if (plan.has_planner && !plan.cartesian_goal) within(plan.goal, "/config/qf");
  checkSamplesAgainstModel(plan, model);
  return model;
}

SimulationFileWriter::SimulationFileWriter(const std::string& path, const Model& model, long long samples)
    : n_(model.njoints),
      file_(h5::File::create(path)),
      trajectory_group_(file_.createGroup("trajectory")),
      rows_(trajectory_group_, model.joint_type, static_cast<int>(model.end_effectors.size()), samples),
      torque_(rows_.addJointSeries("joint_torque", JointQuantity::Effort)),
      tracking_(rows_.addJointSeries("tracking_error", JointQuantity::Position)),
      energy_(rows_.addSeries("kinetic_energy", {}, "J")) {}

void SimulationFileWriter::sample(double t, const VecX& y, const VecX& accel, const FreeFloatingSample& s) {
  // y = [r0, q0, theta, v0, w0, theta', ...] (FreeFloatingOde), accel = [v0'; w0'; theta'']
  TrajectorySample row;
  row.time = t;
  row.base_pose = y.data();
  row.joint_position = y.data() + 7;
  row.joint_velocity = y.data() + 13 + n_;
  row.joint_acceleration = accel.data() + 6;
  row.base_linear_velocity = y.segment<3>(7 + n_);
  row.base_angular_velocity = y.segment<3>(10 + n_);
  row.linear_momentum = s.linear_momentum;
  row.angular_momentum = s.angular_momentum;
  row.end_effector_position = &s.end_effector_position;
  row.end_effector_orientation = &s.end_effector_orientation;
  rows_.append(row);
  torque_.append(s.joint_torque.data());
  tracking_.append(s.tracking_error.data());
  energy_.append(&s.kinetic_energy);
}

std::string simulateConfigToYaml(const std::string& plan, const SimulateConfig& given, const std::string& out) {
  std::ostringstream os;
  // absolute paths, as configToYaml's; the values as asked (rtol auto as auto), q0_offset as
  // given (one per joint, or one per joint that mimics none), omitted when none was
  os << "plan: " << absolutePath(plan) << "\n";
  for (const auto& o : simulateOptions()) {
    const OptionValue v = o.get(given);
    if (v.type == OptionType::NumberList && v.list.empty()) continue;
    writeOptionYaml(os, o.name, v);
  }
  os << "out: " << absolutePath(out) << "\n";
  return os.str();
}

void SimulationFileWriter::finish(const Model& model, const PlanFile& plan, const SimulateConfig& given,
                                  const SimulateResult& r) {
  if (model.njoints != n_) throw std::logic_error("SimulationFileWriter::finish: model of another simulation");
  const SimulateConfig c = given.resolvedFor(plan);  // the values used (rtol auto resolved)
  h5::File& f = file_;
  rows_.finish();
  // ---- root: format and summary (the planner's names, plus tracking) ----
  writeFormatAttributes(f);
  f.setAttribute("content", "simulation");
  f.setAttribute("plan_file", plan.path);
  writeSummaryAttributes(f, r);
  f.setAttribute("segments", 1LL);
  f.setAttribute("max_tracking_error", r.max_tracking_error);
  f.setAttribute("max_joint_torque", r.max_joint_torque);
  f.setAttribute("max_effort_limit_ratio", r.max_effort_limit_ratio);
  f.setAttribute("units", "SI: m, rad, s, kg, N m; momentum kg m/s and kg m^2/s");
  writeModelGroup(f, model);
  {
    h5::Group g = f.createGroup("config");
    g.setAttribute("yaml", simulateConfigToYaml(plan.path, given, f.path()));
    g.setAttribute("plan", plan.path);
    writeOptionAttributes(g, simulateOptions(), c);  // the table's, but q0_offset: below
    // the offset each joint started at (followers filled in; zeros without one)
    std::vector<double> offset = initialJointOffset(model, c);
    if (offset.empty()) offset.assign(static_cast<std::size_t>(model.njoints), 0.0);
    g.setAttribute("q0_offset", offset);
    g.setAttribute("momentum_constraint", c.integrator.method == Method::IDA);
    g.setAttribute("goal_tol", plan.goal_tol);
  }
  {
    h5::Group g = f.createGroup("segments");
    g.writeDataset("start_time", &r.t_start, {1}, "s");
    g.writeDataset("end_time", &r.t_end, {1}, "s");
    writeSegmentStats(g, {r.stats});
  }
  f.commit();
}

void writeSimulationFile(const std::string& path, const Model& model, const PlanFile& plan,
                         const SimulateConfig& c, const SimulateResult& r) {
  if (r.time.size() != static_cast<std::size_t>(r.samples))
    throw std::logic_error("writeSimulationFile: the result's samples were streamed, not kept (use SimulationFileWriter)");
  SimulationFileWriter w(path, model, static_cast<long long>(r.time.size()));
  for (std::size_t i = 0; i < r.time.size(); ++i) w.sample(r.time[i], r.state[i], r.accel[i], r.sample[i]);
  w.finish(model, plan, c, r);
}

}  // namespace rnsim
