// The option table of the planner and the simulation (planning/options.hpp): unique names,
// defaults that parse and lie in their range and agree with the config structs, out-of-range and
// wrong-type values refused with a message naming the option, set/get round trips, the integrator
// rows' dependent defaults, and the library-level validate() going through the same ranges.
#include "planning/options.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include "tests/support/fixture.hpp"

namespace rnsim {
namespace {

using ::testing::HasSubstr;

// the InputError message of f, "" when it does not throw
template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// a value of the row's type, in range, different from the default where possible
OptionValue sampleValue(const OptionInfo& o, int variant) {
  switch (o.type) {
    case OptionType::Number: {
      const OptionRange& r = o.range;
      if (std::isfinite(r.min) && std::isfinite(r.max)) return OptionValue::ofNumber(r.min + (r.max - r.min) * (variant ? 0.25 : 0.625));
      if (std::isfinite(r.min)) return OptionValue::ofNumber(r.min + (variant ? 0.1 : 3.75));
      return OptionValue::ofNumber(variant ? -2.5 : 1.0 / 3.0);
    }
    case OptionType::Integer: return OptionValue::ofInteger(static_cast<long long>(o.range.min) + (variant ? 1 : 3));
    case OptionType::Bool: return OptionValue::ofBool(variant != 0);
    case OptionType::Choice: return OptionValue::ofChoice(o.choices.back());
    case OptionType::Text:
      // each Text row's own syntax: Cartesian goals, or RNS blocks
      if (std::string(o.name) == "ee_goal")
        return OptionValue::ofText(variant ? "left=0.1,0.2,0.3;right=1,0,0,1,0,0,0" : "a=1,2,3");
      return OptionValue::ofText(variant ? "left=j1,j2;right=j3..j4" : "a=b");
    case OptionType::NumberList: {
      std::vector<double> v(o.length > 0 ? static_cast<std::size_t>(o.length) : 5u);
      for (std::size_t i = 0; i < v.size(); ++i) v[i] = (variant ? 0.1 : -0.7) * static_cast<double>(i + 1);
      return OptionValue::ofList(v);
    }
  }
  return {};
}

template <class Config>
void expectTableIsSound(const std::vector<OptionSpec<Config>>& table) {
  std::set<std::string> names, cli;
  const Config defaults{};
  for (const OptionSpec<Config>& o : table) {
    SCOPED_TRACE(o.name);
    EXPECT_TRUE(names.insert(o.name).second) << "duplicate name";
    EXPECT_TRUE(cli.insert(o.cliName()).second) << "duplicate command-line name";
    EXPECT_FALSE(o.help.empty());
    EXPECT_TRUE(o.set && o.get);
    if (o.type == OptionType::Choice) {
      EXPECT_FALSE(o.choices.empty());
    }
    // the default: parses, lies in its range and is what a default-constructed config holds
    if (o.has(kRequired)) {
      EXPECT_TRUE(o.default_text.empty());
    } else if (o.has(kDependsOnIntegrator)) {
      EXPECT_FALSE(o.default_text.empty());  // a description, e.g. "true for bdf, false otherwise"
    } else if (o.default_text.empty()) {
      // an empty list or text: none
      EXPECT_TRUE(o.type == OptionType::NumberList || o.type == OptionType::Text);
      EXPECT_TRUE(o.get(defaults).list.empty() && o.get(defaults).text.empty());
    } else {
      OptionValue v;
      EXPECT_NO_THROW(v = o.parse(o.default_text, "default")) << o.default_text;
      EXPECT_EQ(o.problem(v), "");
      if (!o.has(kApplyDefault)) {
        EXPECT_EQ(v, o.get(defaults)) << o.default_text << " vs " << formatValue(o.get(defaults));
      }
    }
    // set then get round-trips, and the formatted value parses back to the same value
    for (int variant = 0; variant < 2; ++variant) {
      const OptionValue v = sampleValue(o, variant);
      ASSERT_EQ(o.problem(v), "") << formatValue(v);
      Config c;
      o.set(c, v);
      if (!(o.type == OptionType::Choice && v.text == "auto")) {
        EXPECT_EQ(o.get(c), v) << formatValue(v);
      }
      EXPECT_EQ(o.parse(formatValue(v), "text"), v) << formatValue(v);
      Config d;
      o.setText(d, formatValue(v), "text");
      EXPECT_EQ(o.get(d), o.get(c));
    }
    // a Number row's keyword (tf auto) is accepted and round-trips
    if (!o.keyword.empty()) {
      const OptionValue k = o.parse(o.keyword, o.cliName());
      EXPECT_EQ(formatValue(k), o.keyword);
      Config c;
      o.set(c, k);
      EXPECT_EQ(o.get(c), k);
      EXPECT_EQ(o.problem(o.get(c)), "");
    }
    // every choice is accepted, anything else refused naming the option
    for (const std::string& ch : o.choices) EXPECT_NO_THROW(o.parse(ch, o.cliName()));
    // wrong types are refused with the option's name in the message
    const char* bad = o.type == OptionType::NumberList ? "1,x" : "x-not-a-value";
    const std::string msg = errorOf([&] { o.parse(bad, o.cliName()); });
    EXPECT_THAT(msg, HasSubstr(o.cliName())) << msg;  // as given
    // below the range's lower bound: refused, naming the option
    if ((o.type == OptionType::Number || o.type == OptionType::Integer) && std::isfinite(o.range.min)) {
      const double low = o.range.min_open ? o.range.min : o.range.min - 1.0;
      const std::string text = o.type == OptionType::Integer ? std::to_string(static_cast<long long>(low)) : formatValue(OptionValue::ofNumber(low));
      const std::string e = errorOf([&] { o.parse(text, o.cliName()); });
      EXPECT_THAT(e, HasSubstr(o.cliName())) << text;
      EXPECT_THAT(e, HasSubstr("must be")) << e;
      // and the library-level check of a config holding it
      Config c;
      o.set(c, o.type == OptionType::Integer ? OptionValue::ofInteger(static_cast<long long>(low)) : OptionValue::ofNumber(low));
      EXPECT_THAT(errorOf([&] { checkOptionRanges(table, c); }), HasSubstr(o.name + ": must be"));
    }
    if (o.type == OptionType::Number) {
      EXPECT_THAT(errorOf([&] { o.parse("inf", "where"); }), HasSubstr("is not finite"));
      Config c;
      o.set(c, OptionValue::ofNumber(std::nan("")));
      EXPECT_THAT(errorOf([&] { checkOptionRanges(table, c); }), HasSubstr(o.name + ": must be"));
    }
  }
  // a default-constructed config passes the table's own checks
  EXPECT_EQ(errorOf([&] { checkOptionRanges(table, defaults); }), "");
}

TEST(Options, PlanTableIsSound) { expectTableIsSound(planOptions()); }
TEST(Options, SimulateTableIsSound) { expectTableIsSound(simulateOptions()); }

TEST(Options, MessagesNameTheOptionAsGivenAndByName) {
  const auto& p = planOptions();
  EXPECT_EQ(errorOf([&] { findOption(p, "tf")->parse("0", "--tf"); }), "--tf: must be in [1e-6, 1e9] s");
  EXPECT_EQ(errorOf([&] { findOption(p, "max_segments")->parse("0", "--max-segments"); }),
            "--max-segments: must be >= 1");  // the name once, as given
  EXPECT_EQ(errorOf([&] { findOption(p, "max_segments")->parse("2.5", "run.yaml: key 'max_segments'"); }),
            "run.yaml: key 'max_segments': '2.5' is not a whole number");
  EXPECT_EQ(errorOf([&] { findOption(p, "rtol")->parse("1", "--rtol"); }), "--rtol: must be in [1e-15, 1)");
  EXPECT_EQ(errorOf([&] { findOption(p, "rns")->parse("sideways", "--rns"); }),
            "--rns: 'sideways' is not one of per-arm, combined, none");
  EXPECT_EQ(errorOf([&] { findOption(p, "projection")->parse("maybe", "--projection"); }),
            "--projection: 'maybe' is not true or false");
  EXPECT_EQ(errorOf([&] { findOption(p, "base_position")->parse("1,2", "--base-position"); }),
            "--base-position: expected 3 values, got 2");
  EXPECT_EQ(errorOf([&] { findOption(p, "q0")->parse("0,nan", "--q0"); }), "--q0: 'nan' is not a finite number");
  EXPECT_EQ(errorOf([&] { findOption(p, "max_order")->parse("13", "--max-order"); }),
            "--max-order: must be in [0, 12] for adams, [0, 5] for bdf and ida");
  EXPECT_EQ(errorOf([&] { findOption(simulateOptions(), "kp")->parse("-1", "--kp"); }),
            "--kp: must be a finite number >= 0");
  // the tolerances the tests and benchmarks use stay valid
  EXPECT_NO_THROW(findOption(p, "rtol")->parse("1e-13", "--rtol"));
  EXPECT_NO_THROW(findOption(p, "atol")->parse("1e-15", "--atol"));
  // atol 0 is refused before any work: CVODE and IDA need every error weight positive (an atol of
  // 0 failed at the first step with CV_ILL_INPUT wherever a state component is 0)
  EXPECT_EQ(errorOf([&] { findOption(p, "atol")->parse("0", "--atol"); }), "--atol: must be a finite number > 0");
  EXPECT_EQ(errorOf([&] { findOption(simulateOptions(), "atol")->parse("0", "--atol"); }),
            "--atol: must be a finite number > 0");
}

// an integer beyond the field's type is refused, not wrapped (5e9 into max_segments, an int,
// became 705032704)
// lists: a last comma is a value missing, not an empty tail; YAML's .nan and .inf are not finite
TEST(Options, ListsEndingWithACommaAndYamlNonFiniteSpellingsAreRefused) {
  EXPECT_EQ(parseNumberList(" 0.1, -0.2 ", "--qf"), (std::vector<double>{0.1, -0.2}));
  EXPECT_THAT(errorOf([] { parseNumberList("0.1,0.2,", "--qf"); }), HasSubstr("--qf: the list ends with a comma"));
  EXPECT_THAT(errorOf([] { parseNumberList("0.1,0.2, ", "--qf"); }), HasSubstr("--qf: the list ends with a comma"));
  EXPECT_EQ(errorOf([] { parseNumberList(",0.1", "--qf"); }), "--qf: value 1 of the list is empty (two commas?)");
  EXPECT_EQ(errorOf([] { parseNumberList("0.1,,0.2", "--qf"); }), "--qf: value 2 of the list is empty (two commas?)");
  EXPECT_EQ(errorOf([] { parseNumberList(" ", "--qf"); }), "--qf: empty list");
  for (const char* bad : {".nan", ".NaN", ".inf", "-.inf", "+.Inf", "nan", "inf"})
    EXPECT_THAT(errorOf([&] { parseNumberList(std::string("0.1,") + bad, "q0"); }), HasSubstr("is not a finite number"))
        << bad;
}

TEST(Options, IntegersBeyondTheFieldTypeAreRefused) {
  PlanConfig c;
  EXPECT_THAT(errorOf([&] { applyOptions(planOptions(), c, {{"max_segments", {"5000000000", "--max-segments"}}}); }),
              ::testing::HasSubstr("max_segments: 5000000000 is out of range"));
  EXPECT_EQ(c.max_segments, PlanConfig{}.max_segments);
  applyOptions(planOptions(), c, {{"max_segments", {"2000000000", "--max-segments"}}});
  EXPECT_EQ(c.max_segments, 2000000000);
}

TEST(Options, IntegratorRowsAreOneDefinitionInBothTables) {
  for (const char* name : {"dt", "max_steps", "max_order", "initial_step", "max_step",
                           "nonlinear_solver", "nonlinear_convergence_coef", "projection"}) {
    SCOPED_TRACE(name);
    const auto* a = findOption(planOptions(), name);
    const auto* b = findOption(simulateOptions(), name);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->help, b->help);
    EXPECT_EQ(a->rangeText(), b->rangeText());
    EXPECT_EQ(a->type, b->type);
  }
  // simulate's rtol is the plan's row with the keyword auto (SimulateConfig::automaticRtol)
  EXPECT_EQ(findOption(planOptions(), "rtol")->rangeText() + ", or auto", findOption(simulateOptions(), "rtol")->rangeText());
  EXPECT_EQ(findOption(simulateOptions(), "rtol")->default_text, "auto");
  // and its atol the plan's row with the keyword auto (SimulateConfig::automaticAtol)
  EXPECT_EQ(findOption(planOptions(), "atol")->rangeText() + ", or auto", findOption(simulateOptions(), "atol")->rangeText());
  EXPECT_EQ(findOption(simulateOptions(), "atol")->default_text, "auto");
  EXPECT_EQ(findOption(planOptions(), "atol")->default_text, "1e-12");
  // simulate's linear_solver is the plan's choices with auto first, its default
  // (SimulateConfig::automaticLinearSolver)
  EXPECT_EQ("auto, " + findOption(planOptions(), "linear_solver")->rangeText(),
            findOption(simulateOptions(), "linear_solver")->rangeText());
  EXPECT_EQ(findOption(simulateOptions(), "linear_solver")->default_text, "auto");
  EXPECT_EQ(findOption(planOptions(), "linear_solver")->default_text, "dense");
  EXPECT_EQ(findOption(planOptions(), "dt")->default_text, "0.01");
  EXPECT_EQ(findOption(simulateOptions(), "dt")->default_text, "0.001");
  // the front end's paths are not planner options
  for (const char* name : {"model", "out", "config", "plan"}) {
    EXPECT_EQ(findOption(planOptions(), name), nullptr);
    EXPECT_EQ(findOption(simulateOptions(), name), nullptr);
  }
}

TEST(Options, BdfBringsNewtonAndProjectionUnlessGiven) {
  PlanConfig c;
  applyOptions(planOptions(), c, {{"integrator", {"bdf", "--integrator"}}});
  EXPECT_EQ(c.integrator.method, Method::BDF);
  EXPECT_EQ(c.integrator.nonlinear, NonlinearSolverKind::Newton);
  EXPECT_TRUE(c.integrator.projection);
  // given values win whatever the order they were given in (table order applies)
  PlanConfig d;
  applyOptions(planOptions(), d,
               {{"projection", {"false", "--projection"}}, {"integrator", {"bdf", "run.yaml: key 'integrator'"}}});
  EXPECT_FALSE(d.integrator.projection);
  EXPECT_EQ(d.integrator.nonlinear, NonlinearSolverKind::Newton);
  PlanConfig e;
  applyOptions(planOptions(), e, {{"integrator", {"rk4", "--integrator"}}});
  EXPECT_FALSE(e.integrator.projection);
  EXPECT_EQ(errorOf([&] { applyOptions(planOptions(), e, {{"tff", {"1", "--tff"}}}); }),
            "--tff: unknown option 'tff'");
}

TEST(Options, SimulateIntegratorIsAutomaticUnlessGiven) {
  SimulateConfig ff;
  applyOptions(simulateOptions(), ff, {{"rtol", {"1e-8", "--rtol"}}});
  EXPECT_EQ(ff.integrator.method, Method::Adams);
  EXPECT_EQ(ff.integrator.nonlinear, NonlinearSolverKind::FixedPoint);
  EXPECT_FALSE(ff.integrator.projection);
  EXPECT_EQ(ff.integrator.rtol, 1e-8);
  SimulateConfig pd;
  applyOptions(simulateOptions(), pd, {{"kd", {"5", "--kd"}}});
  EXPECT_EQ(pd.integrator.method, Method::BDF);
  EXPECT_TRUE(pd.integrator.projection);
  SimulateConfig ida;
  applyOptions(simulateOptions(), ida, {{"integrator", {"ida", "--integrator"}}});
  EXPECT_EQ(ida.integrator.method, Method::IDA);
  EXPECT_EQ(ida.integrator.nonlinear, NonlinearSolverKind::Newton);
  EXPECT_FALSE(ida.integrator.projection);
  SimulateConfig nf;
  applyOptions(simulateOptions(), nf, {{"feedforward", {"false", "--no-feedforward"}}, {"q0_offset", {"0.1,-0.2", "--q0-offset"}}});
  EXPECT_FALSE(nf.feedforward);
  EXPECT_EQ(nf.initial_joint_offset, (std::vector<double>{0.1, -0.2}));
}

TEST(Options, FilesRecordTheValuesUsed) {
  SimulateConfig c;
  c.integrator.projection = false;
  const auto* mp = findOption(simulateOptions(), "momentum_projection");
  EXPECT_TRUE(mp->get(c).boolean);
  EXPECT_FALSE(mp->fileValue(c).boolean);  // no projection at all: no momentum projection either
  PlanConfig p;  // adams with fixedpoint, coefficient 0: automatic, 1
  const auto* ncc = findOption(planOptions(), "nonlinear_convergence_coef");
  EXPECT_EQ(ncc->get(p).number, 0.0);
  EXPECT_EQ(ncc->fileValue(p).number, effectiveNonlinearConvergenceCoef(p.integrator));
  EXPECT_EQ(ncc->fileValue(p).number, 1.0);
}

TEST(Options, ValidateChecksTheTableRanges) {
  const Model model = test::loadModel(test::sourcePath("models/paper_dual6dof.urdf"));
  PlanConfig c;
  c.q0.assign(static_cast<std::size_t>(model.njoints), 0.1);
  c.qf.assign(static_cast<std::size_t>(model.njoints), 0.2);
  EXPECT_EQ(errorOf([&] { c.validate(model); }), "");
  PlanConfig bad = c;
  bad.goal_tol = 0.0;
  EXPECT_EQ(errorOf([&] { bad.validate(model); }), "goal_tol: must be a finite number > 0");
  bad = c;
  bad.integrator.max_steps = 0;
  EXPECT_EQ(errorOf([&] { bad.validate(model); }), "max_steps: must be >= 1");
  bad = c;
  bad.base.position.x() = std::nan("");
  EXPECT_EQ(errorOf([&] { bad.validate(model); }), "base_position: values must be finite");
  SimulateConfig s;
  EXPECT_EQ(errorOf([&] { s.validate(); }), "");
  s.kd = -1.0;
  EXPECT_EQ(errorOf([&] { s.validate(); }), "kd: must be a finite number >= 0");
  s.kd = 0.0;
  s.integrator.rtol = 0.0;  // auto
  EXPECT_EQ(errorOf([&] { s.validate(); }), "");
  s.integrator.rtol = 1.0;
  EXPECT_THAT(errorOf([&] { s.validate(); }), ::testing::StartsWith("rtol: must be in [1e-15, 1)"));
}


// exactNumberText against the definition it replaced: a stream at precision 1, 2, ... 16 until
// the text reads back, else at 17
std::string exactNumberTextByStreams(double v) {
  for (int digits = 1; digits < 17; ++digits) {
    std::ostringstream os;
    os.precision(digits);
    os << v;
    if (std::strtod(os.str().c_str(), nullptr) == v) return os.str();
  }
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

TEST(NumberText, ExactTextIsTheShortestStreamTextThatReadsBack) {
  std::vector<double> values = {0.0, -0.0, 1.0, -1.0, 0.1, 0.4, 1e-6, 1e-12, 2.9670597283903604, 100.0, 1e21,
                                123456789012345680.0, 5e-324, std::numeric_limits<double>::min(),
                                std::numeric_limits<double>::max(), std::numeric_limits<double>::infinity(),
                                -std::numeric_limits<double>::infinity(), std::nan("")};
  for (int e = -1074; e <= 1023; e += 7) {  // powers of two and their neighbours (uneven gaps)
    const double p = std::ldexp(1.0, e);
    values.insert(values.end(), {p, std::nextafter(p, 0.0), std::nextafter(p, 1e308)});
  }
  std::mt19937_64 rng(5);
  for (int k = 0; k < 20000; ++k) {  // random bit patterns, and random values of a sweep's size
    std::uint64_t bits = rng();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    values.push_back(v);
    values.push_back(std::uniform_real_distribution<double>(-3.0, 3.0)(rng));
    values.push_back(std::round(std::uniform_real_distribution<double>(-1e6, 1e6)(rng)) / 1000.0);
  }
  for (const double v : values) ASSERT_EQ(exactNumberText(v), exactNumberTextByStreams(v)) << exactNumberTextByStreams(v);
}

}  // namespace
}  // namespace rnsim
