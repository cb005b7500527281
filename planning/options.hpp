#pragma once
/// \file options.hpp
/// The one table of options of the planner (PlanConfig) and of the torque-level simulation
/// (SimulateConfig): name, type, default, range, help and the accessors. Every front end reads it:
/// the `rnsim` CLI builds its plan and simulate options from it, the YAML reader accepts its keys,
/// the HDF5 /config writers iterate it, docs/cli.md is generated from it (`rnsim help-options
/// --markdown`), and PlanConfig::validate / SimulateConfig::validate check its ranges. A new
/// option is one row in planning/options.cpp.
///
/// Names use underscores ("max_segments"); the command line spells them with dashes
/// ("--max-segments"). Errors are one line "WHERE: problem", WHERE being the caller's ("--tf",
/// "run.yaml: key 'tf'"), followed by the option's name when WHERE does not contain it
/// ("--max-segments: max_segments: must be >= 1").
///
/// \code
///   SimulateConfig cfg;
///   applyOptions(simulateOptions(), cfg, {{"kp", {"100", "--kp"}}, {"integrator", {"bdf", "--integrator"}}});
///   for (const auto& o : simulateOptions()) std::cout << o.name << " = " << formatValue(o.get(cfg)) << "\n";
/// \endcode
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "engine/error.hpp"
#include "planning/planner.hpp"
#include "planning/simulation.hpp"

namespace rnsim {

enum class OptionType {
  Number,     ///< a finite double
  Integer,    ///< a whole number
  Bool,       ///< true/1/yes/on or false/0/no/off
  Choice,     ///< one of OptionInfo::choices
  NumberList,  ///< comma-separated finite doubles ("[a, b]" in YAML), OptionInfo::length of them if > 0
  Text         ///< free text in the row's own syntax (its setter parses it)
};
/// "number", "integer", "bool", "choice", "list", "text".
const char* toString(OptionType type);

/// A value of an option: the member of its type is meaningful.
struct OptionValue {
  OptionType type = OptionType::Number;
  double number = 0.0;
  long long integer = 0;
  bool boolean = false;
  std::string text;          ///< Choice, Text; Number: the row's keyword when given instead of a number
  std::vector<double> list;  ///< NumberList

  static OptionValue ofNumber(double v);
  static OptionValue ofInteger(long long v);
  static OptionValue ofBool(bool v);
  static OptionValue ofChoice(std::string v);
  static OptionValue ofList(std::vector<double> v);
  static OptionValue ofText(std::string v);
  /// a Number row's keyword ("auto") in place of a number
  static OptionValue ofKeyword(std::string v);
};
bool operator==(const OptionValue& a, const OptionValue& b);
inline bool operator!=(const OptionValue& a, const OptionValue& b) { return !(a == b); }

/// The value as the command line takes it back: the shortest text that reads back to the same
/// double ("1e-10", "0.05"), "true"/"false", the choice, "a,b,c" for lists.
std::string formatValue(const OptionValue& value);

/// A range of a Number or Integer: min/max (infinite: no bound), open or closed at each end, and
/// a note completing it ("for adams, [0, 5] for bdf and ida").
struct OptionRange {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;
  std::string note;

  bool contains(double v) const;
  /// "> 0", ">= 1", "[0, 1)", "[0, 12] for adams, ..."; "" for no bound.
  std::string text() const;
};
OptionRange atLeast(double min);                                  ///< [min, inf)
OptionRange above(double min);                                    ///< (min, inf)
OptionRange interval(double min, double max, bool max_open);      ///< [min, max] or [min, max)

/// Row flags.
enum OptionFlag : unsigned {
  kRequired = 1u,             ///< no default: the front end refuses a run without it (q0, qf)
  kNoAttribute = 2u,          ///< not written by writeOptionAttributes (it is in the YAML; the
                              ///< simulation file writes q0_offset itself, for every joint)
  kApplyDefault = 4u,         ///< applyOptions sets default_text when the value is not given
  kDependsOnIntegrator = 8u,  ///< the default follows the integrator (default_text describes it)
  kCliNegatedFlag = 16u,      ///< Bool with default true: the CLI has a flag --no-NAME instead
  kCliRepeated = 32u,         ///< Text of ';'-separated items: the CLI option is given once per item
};

/// What a row says about its option, independent of the config it sets.
struct OptionInfo {
  std::string name;          ///< "max_segments"
  OptionType type = OptionType::Number;
  std::string default_text;  ///< "20"; "" for kRequired and for an empty list
  OptionRange range;         ///< Number, Integer
  std::vector<std::string> choices;  ///< Choice
  int length = 0;            ///< NumberList: fixed length, 0 for any
  std::string keyword;       ///< Number: a word accepted instead of a number ("auto"), "" for none
  std::string cli;           ///< the command-line name when not the row's ("arm" for arms)
  std::string unit;          ///< of the value, for --help and docs/cli.md ("s", "rad|m": rad, m for
                             ///< prismatic joints; "N m/rad"); "" for none (counts, ratios, choices)
  /// Text: checks the syntax, throwing InputError "WHERE: problem"
  std::function<void(const std::string& text, const std::string& where)> text_check;
  std::string help;          ///< one sentence, without the default and range
  unsigned flags = 0;

  bool has(OptionFlag f) const { return (flags & f) != 0; }
  /// "--max-segments"
  std::string cliName() const;
  /// "number", "integer", "bool", "choice", "list of 3 numbers", "list", "text", "number or auto"
  std::string typeText() const;
  /// "> 0", "adams, bdf, ...", "true, false", "" (none)
  std::string rangeText() const;
  /// The help with its default and range, for --help.
  std::string helpText() const;
  /// Parses text into a value of the row's type and checks its range; throws InputError
  /// "WHERE: problem" (see the file comment).
  OptionValue parse(const std::string& text, const std::string& where) const;
  /// "" when value is acceptable, else the problem ("must be a finite number > 0").
  std::string problem(const OptionValue& value) const;
  /// WHERE, followed by ": name" unless WHERE contains the name.
  std::string label(const std::string& where) const;
};

/// One option over a config: the row and its accessors.
template <class Config>
struct OptionSpec : OptionInfo {
  std::function<void(Config&, const OptionValue&)> set;  ///< stores a parsed value
  std::function<OptionValue(const Config&)> get;         ///< the value set (round-trips with set)
  std::function<OptionValue(const Config&)> written;     ///< the value files record, when not get's

  /// parse + set.
  void setText(Config& c, const std::string& text, const std::string& where) const {
    set(c, parse(text, where));
  }
  /// The value the files (/config attributes, YAML) record.
  OptionValue fileValue(const Config& c) const { return written ? written(c) : get(c); }
};

/// The planner's options, in documentation order: q0, qf, tf, max_segments, goal_tol, stall_tol,
/// rns, coupling, damping_threshold, singular_stop, integrator (adams|bdf|rk4|euler; bdf also
/// sets nonlinear_solver newton and projection true), the integrator rows, sample_dt,
/// base_position, base_quaternion.
const std::vector<OptionSpec<PlanConfig>>& planOptions();

/// The simulation's options: kp, kd, feedforward, q0_offset (initial_joint_offset), reference,
/// integrator (auto|adams|bdf|rk4|euler|ida; auto is SimulateConfig::automaticIntegrator, the
/// others set the method's nonlinear_solver and projection), the integrator rows,
/// momentum_projection. The integrator rows (rtol, atol, dt, max_steps, max_order, initial_step,
/// max_step, nonlinear_solver, nonlinear_convergence_coef, linear_solver, projection) are the
/// same definition as the planner's.
const std::vector<OptionSpec<SimulateConfig>>& simulateOptions();

/// Parses "v1,v2,..." into finite doubles; throws InputError "WHERE: problem".
std::vector<double> parseNumberList(const std::string& text, const std::string& where);

template <class Config>
const OptionSpec<Config>* findOption(const std::vector<OptionSpec<Config>>& table, const std::string& name) {
  for (const auto& o : table)
    if (o.name == name) return &o;
  return nullptr;
}

/// A value as the user gave it, with where (for messages).
struct GivenValue {
  std::string text, where;
};
using GivenValues = std::map<std::string, GivenValue>;

/// Sets the given values in table order (the integrator's method before the options whose default
/// follows it), and the default of each kApplyDefault row not given. Throws InputError
/// "WHERE: unknown option 'name'" for a name not in the table, and parse's errors.
template <class Config>
void applyOptions(const std::vector<OptionSpec<Config>>& table, Config& c, const GivenValues& given) {
  for (const auto& [name, value] : given)
    if (!findOption(table, name)) throw InputError(value.where + ": unknown option '" + name + "'");
  for (const auto& o : table) {
    const auto it = given.find(o.name);
    if (it != given.end())
      o.setText(c, it->second.text, it->second.where);
    else if (o.has(kApplyDefault))
      o.setText(c, o.default_text, o.name + " (default)");
  }
}

/// Checks every value of c against the table (ranges, finiteness, list lengths); throws
/// InputError "name: problem" for the first bad one.
template <class Config>
void checkOptionRanges(const std::vector<OptionSpec<Config>>& table, const Config& c) {
  for (const auto& o : table) {
    const std::string p = o.problem(o.get(c));
    if (!p.empty()) throw InputError(o.name + ": " + p);
  }
}

}  // namespace rnsim
