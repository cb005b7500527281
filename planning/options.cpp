#include "planning/options.hpp"

#include <limits>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <sstream>
#include <type_traits>

namespace rnsim {

const char* toString(OptionType type) {
  switch (type) {
    case OptionType::Number: return "number";
    case OptionType::Integer: return "integer";
    case OptionType::Bool: return "bool";
    case OptionType::Choice: return "choice";
    case OptionType::NumberList: return "list";
    case OptionType::Text: return "text";
  }
  return "?";
}

OptionValue OptionValue::ofNumber(double v) {
  OptionValue o;
  o.type = OptionType::Number;
  o.number = v;
  return o;
}
OptionValue OptionValue::ofInteger(long long v) {
  OptionValue o;
  o.type = OptionType::Integer;
  o.integer = v;
  return o;
}
OptionValue OptionValue::ofBool(bool v) {
  OptionValue o;
  o.type = OptionType::Bool;
  o.boolean = v;
  return o;
}
OptionValue OptionValue::ofChoice(std::string v) {
  OptionValue o;
  o.type = OptionType::Choice;
  o.text = std::move(v);
  return o;
}
OptionValue OptionValue::ofList(std::vector<double> v) {
  OptionValue o;
  o.type = OptionType::NumberList;
  o.list = std::move(v);
  return o;
}

OptionValue OptionValue::ofText(std::string v) {
  OptionValue o;
  o.type = OptionType::Text;
  o.text = std::move(v);
  return o;
}
OptionValue OptionValue::ofKeyword(std::string v) {
  OptionValue o;
  o.type = OptionType::Number;
  o.number = std::numeric_limits<double>::quiet_NaN();
  o.text = std::move(v);
  return o;
}

bool operator==(const OptionValue& a, const OptionValue& b) {
  if (a.type != b.type) return false;
  switch (a.type) {
    case OptionType::Number:
      return a.text == b.text && (!a.text.empty() || a.number == b.number);
    case OptionType::Text: return a.text == b.text;
    case OptionType::Integer: return a.integer == b.integer;
    case OptionType::Bool: return a.boolean == b.boolean;
    case OptionType::Choice: return a.text == b.text;
    case OptionType::NumberList: return a.list == b.list;
  }
  return false;
}

namespace {

// the shortest %g text that reads back to v, exponent without '+' and leading zeros ("1e-6")
std::string shortest(double v) {
  std::string best;
  char buf[40];
  for (int p = 1; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    if (std::strtod(buf, nullptr) != v) continue;
    std::string s = buf;
    const auto e = s.find('e');
    if (e != std::string::npos) {
      std::string mant = s.substr(0, e), exp = s.substr(e + 1);
      const bool neg = !exp.empty() && exp[0] == '-';
      if (!exp.empty() && (exp[0] == '-' || exp[0] == '+')) exp.erase(0, 1);
      exp.erase(0, std::min(exp.find_first_not_of('0'), exp.size() - 1));
      s = mant + "e" + (neg ? "-" : "") + exp;
    }
    if (best.empty() || s.size() < best.size()) best = s;
  }
  return best;
}

std::string joined(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

}  // namespace

std::string formatValue(const OptionValue& v) {
  switch (v.type) {
    case OptionType::Number: return v.text.empty() ? shortest(v.number) : v.text;
    case OptionType::Text: return v.text;
    case OptionType::Integer: return std::to_string(v.integer);
    case OptionType::Bool: return v.boolean ? "true" : "false";
    case OptionType::Choice: return v.text;
    case OptionType::NumberList: {
      std::string s;
      for (std::size_t i = 0; i < v.list.size(); ++i) s += (i ? "," : "") + shortest(v.list[i]);
      return s;
    }
  }
  return "";
}

bool OptionRange::contains(double v) const {
  if (min_open ? !(v > min) : !(v >= min)) return false;
  if (max_open ? !(v < max) : !(v <= max)) return false;
  return true;
}

std::string OptionRange::text() const {
  std::string s;
  const bool lo = std::isfinite(min), hi = std::isfinite(max);
  if (lo && hi)
    s = std::string(min_open ? "(" : "[") + shortest(min) + ", " + shortest(max) + (max_open ? ")" : "]");
  else if (lo)
    s = std::string(min_open ? "> " : ">= ") + shortest(min);
  else if (hi)
    s = std::string(max_open ? "< " : "<= ") + shortest(max);
  if (!note.empty()) s += (s.empty() ? "" : " ") + note;
  return s;
}

OptionRange atLeast(double min) {
  OptionRange r;
  r.min = min;
  return r;
}
OptionRange above(double min) {
  OptionRange r;
  r.min = min;
  r.min_open = true;
  return r;
}
OptionRange interval(double min, double max, bool max_open) {
  OptionRange r;
  r.min = min;
  r.max = max;
  r.max_open = max_open;
  return r;
}

std::string OptionInfo::cliName() const {
  std::string s = "--" + (cli.empty() ? name : cli);
  for (char& ch : s)
    if (ch == '_') ch = '-';
  return s;
}

std::string OptionInfo::typeText() const {
  if (type == OptionType::NumberList && length > 0) return "list of " + std::to_string(length) + " numbers";
  if (type == OptionType::Number && !keyword.empty()) return "number or " + keyword;
  return toString(type);
}

std::string OptionInfo::rangeText() const {
  switch (type) {
    case OptionType::Number:
      return keyword.empty() ? range.text() : range.text() + (range.text().empty() ? "" : ", or ") + keyword;
    case OptionType::Integer: return range.text();
    case OptionType::Text: return "";
    case OptionType::Bool: return "true, false";
    case OptionType::Choice: return joined(choices, ", ");
    case OptionType::NumberList: return length > 0 ? std::to_string(length) + " finite numbers" : "finite numbers";
  }
  return "";
}

std::string OptionInfo::helpText() const {
  std::string s = help + " (";
  if (has(kRequired))
    s += "required";
  else
    s += "default " + (default_text.empty() ? std::string("none") : default_text);
  const std::string r = rangeText();
  if (!r.empty() && type != OptionType::Bool) s += (type == OptionType::Choice ? "; one of " : "; ") + r;
  return s + ")";
}

std::string OptionInfo::label(const std::string& where) const {
  // "--max-steps" names max_steps: "--max-steps: max_steps: ..." would say it twice
  const bool named = where.find(name) != std::string::npos || where.find(cliName()) != std::string::npos ||
                     (!cli.empty() && where.find(cli) != std::string::npos);
  return named ? where : where + ": " + name;
}

std::vector<double> parseNumberList(const std::string& text, const std::string& where) {
  std::vector<double> out;
  std::string tok;
  // getline drops the empty token after a last comma: "0.1,0.2," would read as two values
  const auto last = text.find_last_not_of(" \t");
  if (last != std::string::npos && text[last] == ',')
    throw InputError(where + ": the list ends with a comma (a value missing after it?)");
  std::istringstream is(text);
  while (std::getline(is, tok, ',')) {
    const auto b = tok.find_first_not_of(" \t");
    const auto e = tok.find_last_not_of(" \t");
    tok = b == std::string::npos ? std::string() : tok.substr(b, e - b + 1);
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    // YAML's spellings of NaN and infinity (.nan, .inf, -.inf) as strtod's
    std::string lower;
    for (char ch : tok) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (lower == ".nan" || lower == ".inf" || lower == "+.inf" || lower == "-.inf")
      throw InputError(where + ": '" + tok + "' is not a finite number");
    if (tok.empty())
      throw InputError(where + (text.find(',') == std::string::npos
                                    ? std::string(": empty list")
                                    : ": value " + std::to_string(out.size() + 1) + " of the list is empty (two commas?)"));
    if (tok.empty() || *end != '\0')
      throw InputError(where + ": '" + tok + "' is not a number (expected a comma-separated list)");
    if (!std::isfinite(v)) throw InputError(where + ": '" + tok + "' is not a finite number");
    out.push_back(v);
  }
  if (out.empty()) throw InputError(where + ": empty list");
  return out;
}

OptionValue OptionInfo::parse(const std::string& v, const std::string& where) const {
  const std::string at = label(where);
  OptionValue out;
  if (type == OptionType::Number && !keyword.empty() && v == keyword) return OptionValue::ofKeyword(v);
  switch (type) {
    case OptionType::Text:
      if (text_check) text_check(v, at);
      out = OptionValue::ofText(v);
      break;
    case OptionType::Number:
    case OptionType::Integer: {
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0')
        throw InputError(at + ": '" + v + "' is not a number" + (keyword.empty() ? "" : " or " + keyword));
      if (!std::isfinite(x)) throw InputError(at + ": '" + v + "' is not finite");
      if (type == OptionType::Number) {
        out = OptionValue::ofNumber(x);
      } else {
        if (x != std::floor(x)) throw InputError(at + ": '" + v + "' is not a whole number");
        // beyond 2^53 doubles skip whole numbers, and beyond 2^63 the conversion is undefined
        if (std::abs(x) > 9e15)
          throw InputError(at + ": " + v + " is out of range" +
                           (range.text().empty() ? std::string() : " (must be " + range.text() + ", at most 9e15)"));
        out = OptionValue::ofInteger(static_cast<long long>(x));
      }
      break;
    }
    case OptionType::Bool:
      if (v == "true" || v == "1" || v == "yes" || v == "on")
        out = OptionValue::ofBool(true);
      else if (v == "false" || v == "0" || v == "no" || v == "off")
        out = OptionValue::ofBool(false);
      else
        throw InputError(at + ": '" + v + "' is not true or false");
      break;
    case OptionType::Choice: out = OptionValue::ofChoice(v); break;
    case OptionType::NumberList: out = OptionValue::ofList(parseNumberList(v, at)); break;
  }
  const std::string p = problem(out);
  if (!p.empty()) throw InputError(at + ": " + p);
  return out;
}

std::string OptionInfo::problem(const OptionValue& v) const {
  if (type == OptionType::Number && !keyword.empty() && v.text == keyword) return "";
  switch (type) {
    case OptionType::Text: return "";
    case OptionType::Number:
    case OptionType::Integer: {
      const double x = type == OptionType::Number ? v.number : static_cast<double>(v.integer);
      if (std::isfinite(x) && range.contains(x)) return "";
      const bool two_sided = std::isfinite(range.min) && std::isfinite(range.max);
      const std::string r = range.text();
      if (two_sided) return "must be in " + r;
      if (type == OptionType::Integer) return "must be " + r;
      return "must be a finite number" + (r.empty() ? "" : " " + r);
    }
    case OptionType::Bool: return "";
    case OptionType::Choice:
      for (const std::string& c : choices)
        if (c == v.text) return "";
      return "'" + v.text + "' is not one of " + joined(choices, ", ");
    case OptionType::NumberList:
      for (double x : v.list)
        if (!std::isfinite(x)) return "values must be finite";
      if (length > 0 && static_cast<int>(v.list.size()) != length)
        return "expected " + std::to_string(length) + " values, got " + std::to_string(v.list.size());
      return "";
  }
  return "";
}

// ---- the rows ----

namespace {

// an accessor of a config's field, for const and non-const configs alike
#define RNSIM_FIELD(field) [](auto& c) -> auto& { return c.field; }

template <class C>
OptionSpec<C> row(const char* name, OptionType type, const char* help) {
  OptionSpec<C> o;
  o.name = name;
  o.type = type;
  o.help = help;
  return o;
}

template <class C, class Ref>
OptionSpec<C> number(const char* name, Ref ref, OptionRange range, const char* help) {
  OptionSpec<C> o = row<C>(name, OptionType::Number, help);
  o.range = std::move(range);
  o.set = [ref](C& c, const OptionValue& v) { ref(c) = v.number; };
  o.get = [ref](const C& c) { return OptionValue::ofNumber(ref(c)); };
  return o;
}

template <class C, class Ref>
OptionSpec<C> integer(const char* name, Ref ref, OptionRange range, const char* help) {
  OptionSpec<C> o = row<C>(name, OptionType::Integer, help);
  o.range = std::move(range);
  o.set = [ref, name](C& c, const OptionValue& v) {
    using T = std::remove_reference_t<decltype(ref(c))>;
    // the range is checked on the long long; the field may be narrower (an int wraps silently)
    if (v.integer < static_cast<long long>(std::numeric_limits<T>::min()) ||
        v.integer > static_cast<long long>(std::numeric_limits<T>::max()))
      throw InputError(std::string(name) + ": " + std::to_string(v.integer) + " is out of range (at most " +
                       std::to_string(std::numeric_limits<T>::max()) + ")");
    ref(c) = static_cast<T>(v.integer);
  };
  o.get = [ref](const C& c) { return OptionValue::ofInteger(static_cast<long long>(ref(c))); };
  return o;
}

template <class C, class Ref>
OptionSpec<C> boolean(const char* name, Ref ref, const char* help) {
  OptionSpec<C> o = row<C>(name, OptionType::Bool, help);
  o.set = [ref](C& c, const OptionValue& v) { ref(c) = v.boolean; };
  o.get = [ref](const C& c) { return OptionValue::ofBool(ref(c)); };
  return o;
}

// a choice over an enum field: parse and print are the enum's own name table
template <class C, class Ref, class Parse, class Print>
OptionSpec<C> choice(const char* name, std::vector<std::string> choices, Ref ref, Parse parse,
                     Print print, const char* help) {
  OptionSpec<C> o = row<C>(name, OptionType::Choice, help);
  o.choices = std::move(choices);
  o.set = [ref, parse](C& c, const OptionValue& v) { ref(c) = parse(v.text); };
  o.get = [ref, print](const C& c) { return OptionValue::ofChoice(print(ref(c))); };
  return o;
}

template <class C, class Ref>
OptionSpec<C> list(const char* name, Ref ref, const char* help) {
  OptionSpec<C> o = row<C>(name, OptionType::NumberList, help);
  o.set = [ref](C& c, const OptionValue& v) { ref(c) = v.list; };
  o.get = [ref](const C& c) { return OptionValue::ofList(ref(c)); };
  return o;
}

// a fixed-size Eigen vector field
template <class C, int N, class Ref>
OptionSpec<C> vec(const char* name, Ref ref, const char* help) {
  OptionSpec<C> o = row<C>(name, OptionType::NumberList, help);
  o.length = N;
  o.set = [ref](C& c, const OptionValue& v) {
    for (int i = 0; i < N; ++i) ref(c)[i] = v.list[static_cast<std::size_t>(i)];
  };
  o.get = [ref](const C& c) {
    std::vector<double> out(N);
    for (int i = 0; i < N; ++i) out[static_cast<std::size_t>(i)] = ref(c)[i];
    return OptionValue::ofList(out);
  };
  return o;
}

template <class C>
OptionSpec<C> with(OptionSpec<C> o, unsigned flags, const char* default_text = nullptr) {
  o.flags |= flags;
  if (default_text) o.default_text = default_text;
  return o;
}

const auto parseMethodName = [](const std::string& s) { return parseMethod(s); };
const auto methodName = [](Method m) { return toString(m); };
const auto nonlinearName = [](NonlinearSolverKind k) { return toString(k); };
const auto linearName = [](LinearSolverKind k) { return toString(k); };

// the integrator rows both tables share, after their own integrator (method) row
template <class C>
void addIntegratorRows(std::vector<OptionSpec<C>>& t) {
  // a shooting plan integrates tighter whatever is given (docs/shooting.md, Tolerances)
  constexpr bool plan = std::is_same_v<C, PlanConfig>;
  t.push_back(number<C>("rtol", RNSIM_FIELD(integrator.rtol), interval(1e-15, 1.0, true),
                        plan ? "relative tolerance (CVODE, IDA); method shooting integrates at most 1e-12"
                             : "relative tolerance (CVODE, IDA)"));
  t.push_back(number<C>("atol", RNSIM_FIELD(integrator.atol), above(0.0),
                        plan ? "absolute tolerance (CVODE, IDA); method shooting integrates at most 1e-14"
                             : "absolute tolerance (CVODE, IDA)"));
  t.push_back(number<C>("dt", RNSIM_FIELD(integrator.dt), above(0.0), "step of rk4 and euler, s"));
  t.push_back(integer<C>("max_steps", RNSIM_FIELD(integrator.max_steps), atLeast(1.0),
                         "maximum steps per output interval (CVODE, IDA: internal steps; rk4, euler: steps of dt)"));
  OptionSpec<C> wall = number<C>("max_wall_seconds", RNSIM_FIELD(integrator.max_wall_seconds), interval(0.0, 1e9, false),
                                 "wall-clock budget of the run, s (tf auto: of its reference run and of the run each): "
                                 "once spent, the run ends as a numerical failure naming the time it reached "
                                 "(exit 1, nothing written); 0: none");
  t.push_back(wall);
  OptionRange order = interval(0.0, 12.0, false);
  order.note = "for adams, [0, 5] for bdf and ida";
  t.push_back(integer<C>("max_order", RNSIM_FIELD(integrator.max_order), order,
                         "maximum order (CVODE, IDA); 0: the solver's, 12 for adams, 5 for bdf and ida"));
  t.push_back(number<C>("initial_step", RNSIM_FIELD(integrator.initial_step), atLeast(0.0),
                        "first step, s (CVODE, IDA); 0: the solver's estimate"));
  t.push_back(number<C>("max_step", RNSIM_FIELD(integrator.max_step), atLeast(0.0),
                        "maximum step, s (CVODE, IDA); 0: unbounded"));
  t.push_back(with(choice<C>("nonlinear_solver", {"newton", "fixedpoint"}, RNSIM_FIELD(integrator.nonlinear),
                             [](const std::string& s) { return parseNonlinearSolver(s); }, nonlinearName,
                             "nonlinear solver of the implicit corrector (CVODE)"),
                   kDependsOnIntegrator, "newton for bdf and ida, fixedpoint otherwise"));
  OptionSpec<C> ncc = number<C>(
      "nonlinear_convergence_coef", RNSIM_FIELD(integrator.nonlinear_convergence_coef), atLeast(0.0),
      "nonlinear convergence coefficient (CVODE, IDA); 0: automatic, 1 for adams with fixedpoint, "
      "0.33 for ida, 0.1 otherwise; files record the coefficient used");
  ncc.written = [](const C& c) {
    return OptionValue::ofNumber(effectiveNonlinearConvergenceCoef(c.integrator));
  };
  t.push_back(ncc);
  t.push_back(choice<C>("linear_solver", {"dense", "klu"}, RNSIM_FIELD(integrator.linear_solver),
                        [](const std::string& s) { return parseLinearSolver(s); }, linearName,
                        "linear solver of the Newton iteration (ida: dense only)"));
  t.push_back(with(boolean<C>("projection", RNSIM_FIELD(integrator.projection),
                              "project the state onto |quaternion| = 1 after every step (bdf only)"),
                   kDependsOnIntegrator, "true for bdf, false otherwise"));
}

// rows without a default text take the value of a default-constructed config
template <class C>
std::vector<OptionSpec<C>> finished(std::vector<OptionSpec<C>> t) {
  const C defaults{};
  for (auto& o : t)
    if (o.default_text.empty() && !o.has(kRequired)) o.default_text = formatValue(o.get(defaults));
  // the units of the rows that have one, as their help states them (OptionInfo::unit)
  static const std::map<std::string, const char*> units = {
      {"q0", "rad|m"}, {"qf", "rad|m"}, {"q0_offset", "rad|m"}, {"goal_tol", "rad|m"}, {"tf", "s"},
      {"dt", "s"}, {"initial_step", "s"}, {"max_step", "s"}, {"sample_dt", "s"}, {"base_position", "m"},
      {"kp", "N m/rad"}, {"kd", "N m s/rad"}};
  for (auto& o : t)
    if (const auto it = units.find(o.name); it != units.end()) o.unit = it->second;
  return t;
}

std::vector<OptionSpec<PlanConfig>> makePlanOptions() {
  using C = PlanConfig;
  std::vector<OptionSpec<C>> t;
  t.push_back(choice<C>("method", {"rns", "shooting"}, RNSIM_FIELD(method),
                        [](const std::string& s) { return parsePlanMethod(s); },
                        [](PlanMethod m) { return std::string(toString(m)); },
                        "rns: the paper's RNS law, repeated up to max_segments (Extended RNS); shooting: one "
                        "reactionless segment whose drive (modes Legendre terms) is solved for the exact goal "
                        "with CVODES sensitivities"));
  t.push_back(integer<C>("modes", RNSIM_FIELD(modes), interval(0.0, 20.0, false),
                         "shooting: Legendre modes of the drive above the constant one (N (modes + 1) unknowns)"));
  t.push_back(integer<C>("max_iterations", RNSIM_FIELD(max_iterations), atLeast(1.0),
                         "shooting: Levenberg-Marquardt iterations, each one integration with sensitivities"));
  t.push_back(boolean<C>("shooting_adjoint", RNSIM_FIELD(shooting_adjoint), "shooting: the Jacobian by CVODES adjoints (0.5-0.7 x the cost of forward sensitivities "
                         "per plan); false: by forward sensitivities"));
  t.push_back(boolean<C>("shooting_limits", RNSIM_FIELD(shooting_limits),
                         "shooting: keep the solved path inside the joint position limits (residual rows for "
                         "samples beyond the limits less 0.05 rad); false: the goal rows only"));
  t.push_back(boolean<C>("shooting_scaling", RNSIM_FIELD(shooting_scaling),
                         "shooting: the trust region in unknowns scaled per Legendre mode (fewer iterations on "
                         "kuka7_base, goals lost on the paper model's Cartesian suite)"));
  t.push_back(choice<C>("shooting_start", {"direct", "rns"}, RNSIM_FIELD(shooting_start),
                        [](const std::string& s) { return parseShootingStart(s); },
                        [](ShootingStart m) { return std::string(toString(m)); },
                        "shooting: direct starts the drive from q0 with c_0 = qf - q0; rns runs Extended RNS "
                        "first (up to max_segments) and shoots from where it stopped (joint goals only; "
                        "measured worse, docs/shooting.md)"));
  OptionSpec<C> segs = integer<C>("shooting_segments", RNSIM_FIELD(shooting_segments), interval(1.0, 20.0, false),
                                  "shooting: reactionless segments in a row, each tf long with its own drive and "
                                  "ending at rest, solved together (S N (modes + 1) unknowns; joint goals only; the "
                                  "Jacobian by forward sensitivities for S > 1)");
  segs.cli = "segments";
  t.push_back(segs);
  OptionSpec<C> ee = row<C>(
      "ee_goal", OptionType::Text,
      "shooting: a Cartesian goal NAME=x,y,z[,qw,qx,qy,qz] of an end effector (m, unit quaternion w,x,y,z, frame "
      "to base: within 1e-6 of unit norm, normalised; files record the normalised value) in the base frame, instead of qf; once per end effector (YAML: a mapping of names to lists); "
      "without method, implies method shooting");
  ee.cli = "ee-goal";
  ee.flags |= kCliRepeated;
  ee.text_check = [](const std::string& v, const std::string& where) { parseEndEffectorGoals(v, where); };
  ee.set = [](C& c, const OptionValue& v) { c.ee_goals = parseEndEffectorGoals(v.text, "ee_goal"); };
  ee.get = [](const C& c) { return OptionValue::ofText(formatEndEffectorGoals(c.ee_goals)); };
  t.push_back(ee);
  t.push_back(choice<C>("ee_frame", {"base", "world"}, RNSIM_FIELD(ee_frame),
                        [](const std::string& s) { return parseEeFrame(s); },
                        [](EeFrame f) { return std::string(toString(f)); },
                        "frame of ee_goal: base, or world with the base starting at base_position, "
                        "base_quaternion (the base keeps its attitude and the system's centre of mass "
                        "stays put, so a world goal is one relative to the centre of mass)"));
  t.push_back(choice<C>("cartesian_path", {"line", "free"}, RNSIM_FIELD(cartesian_path),
                        [](const std::string& s) { return parseCartesianPath(s); },
                        [](CartesianPath p) { return std::string(toString(p)); },
                        "ee_goal: line moves the end effectors along straight lines (reactionless resolved "
                        "rates, theta' = P (J P)^+ v) and shoots only on what is left if the line stops short; "
                        "free solves the shooting alone (the path is not a line)"));
  t.push_back(number<C>("line_damping", RNSIM_FIELD(line_damping), atLeast(0.0),
                        "cartesian_path line: damped least squares where the smallest singular value of J P "
                        "is below this (m per rad; 0: never damped)"));
  t.push_back(number<C>("ee_tol", RNSIM_FIELD(ee_tol), above(0.0),
                        "Cartesian goal tolerance: distance, m, and orientation angle, rad, per end effector; at "
                        "least 1e-10"));
  t.push_back(boolean<C>("allow_reaction", RNSIM_FIELD(allow_reaction),
                         "when the reactionless plan ends short of its joint goal (stalled, max_segments, "
                         "out_of_reach, shooting_singular, max_iterations), finish with one unprojected "
                         "segment to qf (the base turns; its path: finish) and report that rotation "
                         "beside the direct move's; the plan then ends reached_with_reaction, exit 0"));
  t.push_back(choice<C>("finish", {"line", "optimal"}, RNSIM_FIELD(finish),
                        [](const std::string& s) { return parseFinishKind(s); },
                        [](FinishKind k) { return std::string(toString(k)); },
                        "allow_reaction: the finish's path; line: the straight joint-space line to qf; optimal: "
                        "that line bent by finish_modes polynomials per joint to the least int |w0|^2 "
                        "(Levenberg-Marquardt from the line, never above it)"));
  t.push_back(integer<C>("finish_modes", RNSIM_FIELD(finish_modes), interval(0.0, 10.0, false),
                         "finish optimal: polynomial bends per joint (N finish_modes unknowns; 0: the line)"));
  t.push_back(number<C>("finish_bend_weight", RNSIM_FIELD(finish_bend_weight), atLeast(0.0),
                        "finish optimal: the price of the bends' own joint rates, as a fraction of the line's "
                        "int |w0|^2 for a bend as fast as the line; smaller turns the base less along longer "
                        "detours off the line (0: no price)"));
  t.push_back(with(list<C>("q0", RNSIM_FIELD(q0), "start joint positions, rad (m for prismatic), in the order `inspect` prints"),
                   kRequired));
  t.push_back(with(list<C>("qf", RNSIM_FIELD(qf), "goal joint positions, same form"), kRequired));
  OptionRange tf_range = interval(1e-6, 1e9, false);
  tf_range.note = "s";
  OptionSpec<C> tf = number<C>("tf", RNSIM_FIELD(tf), tf_range,
                               "segment length, s; auto: the shortest that keeps every joint within its "
                               "velocity and effort limits, times 1 + tf_margin (files record the tf used; an "
                               "allow_reaction finish gets its own, by the same rule: finish_tf; sample_dt stays as "
                               "given, and plan warns when the tf chosen is under 10 sample_dt)");
  tf.keyword = "auto";
  tf.set = [](C& c, const OptionValue& v) {
    c.tf_auto = v.text == "auto";
    if (!c.tf_auto) c.tf = v.number;
  };
  tf.get = [](const C& c) { return c.tf_auto ? OptionValue::ofKeyword("auto") : OptionValue::ofNumber(c.tf); };
  tf.written = [](const C& c) { return OptionValue::ofNumber(c.tf); };
  t.push_back(tf);
  t.push_back(number<C>("tf_margin", RNSIM_FIELD(tf_margin), atLeast(0.0),
                        "with tf auto: the fraction added to the shortest tf within the limits"));
  t.push_back(integer<C>("max_segments", RNSIM_FIELD(max_segments), atLeast(1.0),
                         "maximum number of segments; 1: the paper's single RNS segment"));
  OptionSpec<C> goal_tol = row<C>("goal_tol", OptionType::Number,
                                  "goal tolerance, max-abs over joints, rad; auto: 1e-6 for method rns, "
                                  "1e-8 for shooting, which takes no less than 1e-10 (files record the value used)");
  goal_tol.range = above(0.0);
  goal_tol.keyword = "auto";
  goal_tol.set = [](C& c, const OptionValue& v) {
    if (v.text == "auto")
      c.goal_tol.reset();
    else
      c.goal_tol = v.number;
  };
  goal_tol.get = [](const C& c) {
    return c.goal_tol ? OptionValue::ofNumber(*c.goal_tol) : OptionValue::ofKeyword("auto");
  };
  goal_tol.written = [](const C& c) { return OptionValue::ofNumber(c.goalTolerance()); };
  t.push_back(goal_tol);
  t.push_back(number<C>("stall_tol", RNSIM_FIELD(stall_tol), atLeast(0.0),
                        "stop as stalled when a segment changes the max-abs goal error by less than this fraction"));
  t.push_back(choice<C>("rns", {"per-arm", "combined", "none"}, RNSIM_FIELD(rns),
                        [](const std::string& s) { return parseRnsMode(s); },
                        [](RnsMode m) { return std::string(toString(m)); },
                        "per-arm (the paper's case 2), combined (case 1) or none (the raw profile, unprojected)"));
  t.push_back(choice<C>("coupling", {"angular", "full"}, RNSIM_FIELD(coupling),
                        [](const std::string& s) { return parseCouplingKind(s); },
                        [](CouplingKind k) { return std::string(toString(k)); },
                        "angular: the base does not rotate; full: it neither rotates nor translates"));
  OptionSpec<C> arms = row<C>(
      "arms", OptionType::Text,
      "an RNS block of the user's: NAME=joint,joint,... or NAME=first..last (a chain); once per block "
      "(YAML: a mapping of names to lists); the joints in none are held still; default one block per "
      "subtree of the base");
  arms.cli = "arm";
  arms.flags |= kCliRepeated;
  arms.text_check = [](const std::string& v, const std::string& where) { parseArmDefinitions(v, where); };
  arms.set = [](C& c, const OptionValue& v) { c.arms = parseArmDefinitions(v.text, "arms"); };
  arms.get = [](const C& c) { return OptionValue::ofText(formatArmDefinitions(c.arms)); };
  t.push_back(arms);
  t.push_back(number<C>("limit_gain", RNSIM_FIELD(limit_gain), atLeast(0.0),
                        "gain of the null-space term that keeps joints off their position limits "
                        "(gradient projection of a limit potential); 0: off, the paper's method"));
  OptionRange band = interval(0.0, 1.0, false);
  band.min_open = true;
  t.push_back(number<C>("limit_band", RNSIM_FIELD(limit_band), band,
                        "the outer fraction of each joint's half-range where the limit term acts"));
  t.push_back(number<C>("damping_threshold", RNSIM_FIELD(damping_threshold), interval(0.0, 1.0, true),
                        "damped least squares below this sigma_min/sigma_max of the coupling"));
  t.push_back(number<C>("singular_stop", RNSIM_FIELD(singular_stop), interval(0.0, 1.0, true),
                        "stop as singular when sigma_min/sigma_max falls below this; 0 turns the event off"));
  OptionSpec<C> method = choice<C>(
      "integrator", {"adams", "bdf", "rk4", "euler", "ida"}, RNSIM_FIELD(integrator.method), parseMethodName,
      methodName,
      "adams, bdf (then nonlinear_solver newton and projection true unless given), rk4 or euler; "
      "ida is refused (the DAE form of `simulate` only)");
  method.set = [](C& c, const OptionValue& v) {
    c.integrator.method = parseMethod(v.text);
    if (c.integrator.method == Method::BDF) {
      c.integrator.nonlinear = NonlinearSolverKind::Newton;
      c.integrator.projection = true;
    }
  };
  t.push_back(method);
  addIntegratorRows(t);
  t.push_back(number<C>("sample_dt", RNSIM_FIELD(sample_dt), above(0.0), "output interval, s; every event is sampled too; as given with tf auto too"));
  t.push_back(integer<C>("max_samples", RNSIM_FIELD(max_samples), atLeast(1.0),
                         "refuse a run that could write more samples than this (max_segments tf / sample_dt, "
                         "plus the events), before it starts"));
  t.push_back(with(vec<C, 3>("base_position", RNSIM_FIELD(base.position), "initial base position x,y,z, m"),
                   kNoAttribute));
  t.push_back(with(vec<C, 4>("base_quaternion", RNSIM_FIELD(base.quaternion), "initial base attitude w,x,y,z (unit quaternion: within 1e-6 of unit norm, normalised; files record the normalised value)"),
                   kNoAttribute));
  return finished(std::move(t));
}

std::vector<OptionSpec<SimulateConfig>> makeSimulateOptions() {
  using C = SimulateConfig;
  std::vector<OptionSpec<C>> t;
  t.push_back(number<C>("kp", RNSIM_FIELD(kp), atLeast(0.0), "joint-space PD stiffness, N m/rad; 0 with kd 0: feedforward only"));
  t.push_back(number<C>("kd", RNSIM_FIELD(kd), atLeast(0.0), "joint-space PD damping, N m s/rad"));
  t.push_back(with(boolean<C>("feedforward", RNSIM_FIELD(feedforward),
                              "apply the inverse-dynamics feedforward torques of the plan"),
                   kCliNegatedFlag));
  t.push_back(with(list<C>("q0_offset", RNSIM_FIELD(initial_joint_offset),
                           "start the joints this far off the plan's first angles, rad or m (one per joint, or one per joint "
                           "that mimics none: a follower then moves by its multiplier times its leader's)"),
                   kNoAttribute));
  t.push_back(choice<C>("reference", {"plan-ode", "samples"}, RNSIM_FIELD(reference),
                        [](const std::string& s) { return parseReferenceKind(s); },
                        [](ReferenceKind k) { return std::string(toString(k)); },
                        "plan-ode: the plan's RNS law integrated alongside (smooth); samples: quintic "
                        "Hermite through the plan's samples (C2)"));
  OptionSpec<C> method = choice<C>(
      "integrator", {"auto", "adams", "bdf", "rk4", "euler", "ida"}, RNSIM_FIELD(integrator.method),
      parseMethodName, methodName,
      "auto: adams for feedforward only, bdf once kp or kd is set (high gains make the loop stiff); "
      "ida: the DAE form, momentum conservation as an algebraic equation");
  method.set = [](C& c, const OptionValue& v) {
    if (v.text == "auto") {
      c.integrator = c.automaticIntegrator();
      return;
    }
    IntegratorOptions& io = c.integrator;
    io.method = parseMethod(v.text);
    io.nonlinear = io.method == Method::BDF || io.method == Method::IDA ? NonlinearSolverKind::Newton
                                                                        : NonlinearSolverKind::FixedPoint;
    io.projection = io.method == Method::BDF;
  };
  t.push_back(with(method, kApplyDefault, "auto"));
  addIntegratorRows(t);
  // rtol auto: from the plan's goal tolerance (SimulateConfig::automaticRtol)
  for (OptionSpec<C>& o : t) {
    if (o.name != "rtol") continue;
    o.help = "relative tolerance (CVODE, IDA); auto: 1e-10, or 1e-4 x the plan's goal_tol when smaller "
             "(1e-12 for a shooting plan); files record the value used";
    o.keyword = "auto";
    o.set = [](C& c, const OptionValue& v) { c.integrator.rtol = v.text == "auto" ? 0.0 : v.number; };
    o.get = [](const C& c) {
      return c.integrator.rtol == 0.0 ? OptionValue::ofKeyword("auto") : OptionValue::ofNumber(c.integrator.rtol);
    };
  }
  // atol auto (an atol of -infinity): from the rtol used (SimulateConfig::automaticAtol)
  for (OptionSpec<C>& o : t) {
    if (o.name != "atol") continue;
    o.help = "absolute tolerance (CVODE, IDA); auto: 1e-12, or 1e-2 x rtol when smaller (1e-14 for a shooting "
             "plan); files record the value used";
    o.keyword = "auto";
    o.set = [](C& c, const OptionValue& v) {
      c.integrator.atol = v.text == "auto" ? -std::numeric_limits<double>::infinity() : v.number;
    };
    o.get = [](const C& c) {
      return SimulateConfig::atolIsAuto(c.integrator.atol) ? OptionValue::ofKeyword("auto") : OptionValue::ofNumber(c.integrator.atol);
    };
  }
  // linear_solver auto: by the model's size (SimulateConfig::automaticLinearSolver); files record
  // the solver used (the configuration is resolved before it is written)
  for (OptionSpec<C>& o : t) {
    if (o.name != "linear_solver") continue;
    o.choices = {"auto", "dense", "klu"};
    o.help = "linear solver of the Newton iteration; auto: dense, as fast as klu or faster at every "
             "size measured (28 to 448 joints, bench_stiff_scaling) (ida: dense only); files record "
             "the solver used";
    o.set = [](C& c, const OptionValue& v) {
      c.linear_solver_auto = v.text == "auto";
      if (!c.linear_solver_auto) c.integrator.linear_solver = parseLinearSolver(v.text);
    };
    o.get = [](const C& c) {
      return OptionValue::ofChoice(c.linear_solver_auto ? "auto" : toString(c.integrator.linear_solver));
    };
  }
  OptionSpec<C> mp = boolean<C>("momentum_projection", RNSIM_FIELD(momentum_projection),
                                "with projection, also project onto the initial momentum; files record "
                                "whether it was used");
  mp.written = [](const C& c) { return OptionValue::ofBool(c.momentum_projection && c.integrator.projection); };
  t.push_back(mp);
  return finished(std::move(t));
}

#undef RNSIM_FIELD

}  // namespace

const std::vector<OptionSpec<PlanConfig>>& planOptions() {
  static const std::vector<OptionSpec<PlanConfig>> table = makePlanOptions();
  return table;
}

const std::vector<OptionSpec<SimulateConfig>>& simulateOptions() {
  static const std::vector<OptionSpec<SimulateConfig>> table = makeSimulateOptions();
  return table;
}

}  // namespace rnsim
