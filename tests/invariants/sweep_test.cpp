// `rnsim sweep`: the expansion of every axis kind (values, counts, order), random samples inside
// their boxes and independent of the order cases run in, the validation of sweep files (one
// InputError naming the file and the key per kind of mistake), rows that equal the plan run on
// its own, the same rows with 1 and 2 threads, and the results file as documented.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "engine/compose.hpp"
#include "engine/error.hpp"
#include "experiments/io/h5.hpp"
#include "engine/urdf.hpp"
#include "experiments/plan_output.hpp"
#include "experiments/simulate.hpp"
#include "experiments/sweep.hpp"
#include "planning/options.hpp"
#include "planning/simulation.hpp"
#include "planning/planner.hpp"
#include <nlohmann/json.hpp>

#include "tests/support/cli_run.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/temp_dir.hpp"

namespace rnsim {
namespace {

using ::testing::HasSubstr;

const test::TempDir& tmp() {
  static const test::TempDir dir("rnsim-sweep-");
  return dir;
}

const std::string kBase =
    "base:\n"
    "  model: " + test::sourcePath("models/paper_dual6dof.urdf") + "\n"
    "  q0: [0, 0.3, 0.5, 0.2, -0.3, 0.4, 0, 0.3, 0.5, 0.2, -0.3, 0.4]\n"
    "  qf: [0, 0.3, 0.5, 0.3, -0.2, 0.5, 0, 0.3, 0.5, 0.3, -0.2, 0.5]\n"
    "  tf: 2\n"
    "  max_segments: 1\n";

std::string write(const std::string& name, const std::string& text) {
  const std::string path = tmp().file(name);
  std::ofstream(path) << text;
  return path;
}

const Model& paper() {
  static const Model m = test::loadModel("paper_dual6dof.urdf");
  return m;
}

std::vector<double> numbers(const std::string& text) { return parseNumberList(text, "t"); }

std::vector<SweepRow> runOnTwoThreads(const SweepCases& c) {
  SweepOptions o;
  o.threads = 2;
  return runSweep(c, paper(), o);
}

TEST(SweepExpansion, ListLinspaceAndLogspaceInProductOrderFirstAxisSlowest) {
  const SweepDefinition d = readSweepFile(write("grid.yaml", kBase +
                                                                  "vary:\n"
                                                                  "  rns: [per-arm, combined]\n"
                                                                  "  tf: {linspace: [1, 4, 4]}\n"
                                                                  "  rtol: {logspace: [1e-12, 1e-6, 3]}\n"));
  const SweepCases c(d, paper());
  ASSERT_EQ(c.size(), 2 * 4 * 3);
  // case i = ((rns * 4) + tf) * 3 + rtol
  for (long long i = 0; i < c.size(); ++i) {
    const long long r = i / 12, t = (i / 3) % 4, k = i % 3;
    const GivenValues g = c.values(i);
    EXPECT_EQ(g.at("rns").text, r == 0 ? "per-arm" : "combined") << i;
    EXPECT_DOUBLE_EQ(numbers(g.at("tf").text)[0], 1.0 + t) << i;
    EXPECT_NEAR(std::log10(numbers(g.at("rtol").text)[0]), -12.0 + 3.0 * k, 1e-12) << i;
    EXPECT_EQ(g.at("max_segments").text, "1");  // base kept
  }
}

TEST(SweepExpansion, ZipPairsTheAxesAndRandomAxesShareTheirSampleAcrossTheOthers) {
  const SweepDefinition z = readSweepFile(write("zip.yaml", kBase +
                                                                "vary:\n"
                                                                "  tf: [1, 2, 3]\n"
                                                                "  goal_tol: [1e-3, 1e-4, 1e-5]\n"
                                                                "combine: zip\n"));
  const SweepCases cz(z, paper());
  ASSERT_EQ(cz.size(), 3);
  EXPECT_EQ(cz.values(2).at("tf").text, "3");
  EXPECT_EQ(cz.values(2).at("goal_tol").text, "1e-5");
  // product with a random group: the same pair for every value of the other axes
  const SweepDefinition d = readSweepFile(write("pairs.yaml", kBase +
                                                                  "vary:\n"
                                                                  "  max_segments: [1, 20]\n"
                                                                  "  q0: {uniform: {around: mid, half_width: 1}}\n"
                                                                  "  qf: {uniform: {around: q0, half_width: 0.5}}\n"
                                                                  "count: 50\nseed: 7\n"));
  const SweepCases c(d, paper());
  ASSERT_EQ(c.size(), 100);
  std::set<std::string> distinct;
  for (long long k = 0; k < 50; ++k) {
    const GivenValues a = c.values(k), b = c.values(50 + k);
    EXPECT_EQ(a.at("max_segments").text, "1");
    EXPECT_EQ(b.at("max_segments").text, "20");
    EXPECT_EQ(a.at("q0").text, b.at("q0").text) << k;
    EXPECT_EQ(a.at("qf").text, b.at("qf").text) << k;
    distinct.insert(a.at("q0").text);
    const std::vector<double> q0 = numbers(a.at("q0").text), qf = numbers(a.at("qf").text);
    ASSERT_EQ(q0.size(), 12u);
    for (int j = 0; j < 12; ++j) {
      const double mid = 0.5 * (paper().lower[j] + paper().upper[j]);
      EXPECT_LE(std::abs(q0[j] - mid), 1.0);
      EXPECT_LE(std::abs(qf[j] - q0[j]), 0.5);
      EXPECT_GE(qf[j], paper().lower[j]);
      EXPECT_LE(qf[j], paper().upper[j]);
    }
  }
  EXPECT_EQ(distinct.size(), 50u);
  // deterministic: a second reading of the file gives the same samples; another seed others
  const SweepCases again(readSweepFile(d.file), paper());
  EXPECT_EQ(again.values(17).at("q0").text, c.values(17).at("q0").text);
  SweepDefinition other = d;
  other.seed = 8;
  EXPECT_NE(SweepCases(other, paper()).values(17).at("q0").text, c.values(17).at("q0").text);
}

TEST(SweepExpansion, UniformSamplesFillTheirBoxes) {
  // an independent look at the distribution: means and ranges of 4000 samples of [0.5, 2]
  const SweepDefinition d = readSweepFile(write("u.yaml", kBase + "vary:\n  tf: {uniform: [0.5, 2]}\ncount: 4000\n"));
  const SweepCases c(d, paper());
  double lo = 1e9, hi = -1e9, sum = 0;
  for (long long i = 0; i < c.size(); ++i) {
    const double v = numbers(c.values(i).at("tf").text)[0];
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    sum += v;
  }
  EXPECT_GE(lo, 0.5);
  EXPECT_LT(hi, 2.0);
  EXPECT_LT(lo, 0.51);
  EXPECT_GT(hi, 1.99);
  EXPECT_NEAR(sum / c.size(), 1.25, 0.03);  // 4 standard errors (0.43 / sqrt(4000) = 0.007)
}

// a mimic model (the paper's arm_b_joint6 = 2 arm_b_joint5 + 0.1): random q0 and qf draw the
// joints that mimic none, the follower follows, and the leader's samples are cut to where the
// follower stays inside its limits, [(-pi - 0.1) / 2, (pi - 0.1) / 2]; boxes take one value per
// joint that mimics none; a box no leader value of which keeps the follower inside is refused
TEST(SweepExpansion, RandomJointValuesOnAMimicModelKeepTheFollowersOnTheirLeadersAndInsideTheirLimits) {
  std::ifstream in(test::sourcePath("models/paper_dual6dof.urdf"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t b = text.find("<joint name=\"arm_b_joint6\"");
  ASSERT_NE(b, std::string::npos);
  text.insert(text.find("</joint>", b), "<mimic joint=\"arm_b_joint5\" multiplier=\"2\" offset=\"0.1\"/>");
  const std::string urdf = write("mimic.urdf", text);
  const Model model = parseUrdfFile(urdf);
  const double pi = 3.141592653589793;
  const std::string base = "base:\n  model: " + urdf + "\n  tf: 2\n  max_segments: 1\n  q0: [0, 0.3, 0.5, 0.2, -0.3, 0.4, 0, 0.3, 0.5, 0.2, -0.3]\n  qf: [0, 0.3, 0.5, 0.3, -0.2, 0.5, 0, 0.3, 0.5, 0.3, -0.2]\n";
  const SweepCases c(readSweepFile(write("mimic.yaml", base +
                                                          "vary:\n  q0: {uniform: limits}\n"
                                                          "  qf: {uniform: {around: q0, half_width: 0.5}}\ncount: 400\n")),
                     model);
  double lo = 1e9, hi = -1e9;
  for (long long i = 0; i < c.size(); ++i)
    for (const char* key : {"q0", "qf"}) {
      const std::vector<double> q = numbers(c.values(i).at(key).text);
      ASSERT_EQ(q.size(), 12u);
      EXPECT_EQ(q[11], 2.0 * q[10] + 0.1) << key << " " << i;
      for (int j = 0; j < 12; ++j) {
        EXPECT_GE(q[j], model.lower[j]) << key << " " << i << " " << j;
        EXPECT_LE(q[j], model.upper[j]) << key << " " << i << " " << j;
      }
      if (std::string(key) == "q0") {
        lo = std::min(lo, q[10]);
        hi = std::max(hi, q[10]);
      }
    }
  // the leader's samples fill the cut range, not its own limits [-pi, pi]
  EXPECT_GE(lo, (-pi - 0.1) / 2);
  EXPECT_LE(hi, (pi - 0.1) / 2);
  EXPECT_LT(lo, (-pi - 0.1) / 2 + 0.05);
  EXPECT_GT(hi, (pi - 0.1) / 2 - 0.05);
  // the cases run as plans (none refused as bad input)
  SweepOptions o;
  o.threads = 2;
  const SweepCases few(readSweepFile(write("mimic_few.yaml", base + "vary:\n  qf: {uniform: {around: q0, half_width: 0.3}}\ncount: 4\n")),
                       model);
  for (const SweepRow& r : runSweep(few, model, o)) EXPECT_NE(r.stop_reason, "bad_input") << r.error;
  // a box for the 11 joints that mimic none
  const SweepCases boxed(
      readSweepFile(write("mimic_box.yaml", base + "vary:\n  q0: {uniform: {low: [-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, "
                                                  "-1], high: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0.2]}}\ncount: 50\n")),
      model);
  for (long long i = 0; i < boxed.size(); ++i) {
    const std::vector<double> q = numbers(boxed.values(i).at("q0").text);
    EXPECT_GE(q[10], -1.0);
    EXPECT_LE(q[10], 0.2);
    EXPECT_EQ(q[11], 2.0 * q[10] + 0.1);
  }
  // a box for all 12 joints: the follower's holds where the leader's (cut to its limits) puts it,
  // [2 (-1) + 0.1, 2 (0.2) + 0.1]: accepted, drawn from the leader's
  const std::string all12 = "vary:\n  q0: {uniform: {low: [-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, %LO], "
                            "high: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0.2, %HI]}}\ncount: 50\n";
  const auto with = [&](const std::string& lo, const std::string& hi) {
    std::string t = all12;
    t.replace(t.find("%LO"), 3, lo);
    t.replace(t.find("%HI"), 3, hi);
    return base + t;
  };
  const SweepCases boxed12(readSweepFile(write("mimic_box12.yaml", with("-1.9", "0.5"))), model);
  for (long long i = 0; i < boxed12.size(); ++i) {
    const std::vector<double> q = numbers(boxed12.values(i).at("q0").text);
    EXPECT_EQ(q[11], 2.0 * q[10] + 0.1);
    EXPECT_GE(q[11], -1.9);
    EXPECT_LE(q[11], 0.5);
  }
  // a follower's box narrower than that would be ignored: refused, naming the joint and its leader
  for (const auto& [lo, hi] : {std::pair{"1", "1.1"}, std::pair{"-1.8", "0.5"}, std::pair{"-1.9", "0.4"}}) {
    const std::string path = write("mimic_box12_bad.yaml", with(lo, hi));
    try {
      const SweepCases cs(readSweepFile(path), model);
      ADD_FAILURE() << "accepted " << lo << " " << hi;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(path + ": vary.q0.uniform: joint 'arm_b_joint6' follows its leader 'arm_b_joint5' "
                                             "(q = 2 q_arm_b_joint5 + 0.1), which puts it in [-1.9, 0.5], not inside its box [" +
                                             std::string(lo) + ", " + hi + "]: box the leader"));
    }
  }
  // centres for all 12 joints: the follower's must be where its leader's puts it (2 c + 0.1), as a
  // q0 for every joint is checked; on the relation, the follower follows its leader's draw
  const std::string around12 = "vary:\n  q0: {uniform: {around: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.3, %C], "
                               "half_width: 0.2}}\ncount: 20\n";
  const auto centred = [&](const std::string& c) {
    std::string t = around12;
    t.replace(t.find("%C"), 2, c);
    return base + t;
  };
  const SweepCases centred_ok(readSweepFile(write("mimic_around_ok.yaml", centred("0.7"))), model);
  for (long long i = 0; i < centred_ok.size(); ++i) {
    const std::vector<double> q = numbers(centred_ok.values(i).at("q0").text);
    EXPECT_GE(q[10], 0.1);
    EXPECT_LE(q[10], 0.5);
    EXPECT_EQ(q[11], 2.0 * q[10] + 0.1);
  }
  for (const char* c : {"0", "0.71", "0.7000001"}) {
    const std::string path = write("mimic_around_bad.yaml", centred(c));
    try {
      const SweepCases cs(readSweepFile(path), model);
      ADD_FAILURE() << "accepted centre " << c;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(path + ": vary.q0.uniform.around: joint 'arm_b_joint6' mimics 'arm_b_joint5' "
                                             "(its centre = 2 x the centre of 'arm_b_joint5' + 0.1 = 0.7"));
      EXPECT_THAT(e.what(), HasSubstr(std::string("got ") + c));
      EXPECT_THAT(e.what(), HasSubstr("; or give only the joints that mimic none"));
    }
  }
  // no value of the leader in [2, 3] keeps the follower inside [-pi, pi]
  const std::string bad = write("mimic_bad.yaml", base + "vary:\n  q0: {uniform: {low: [-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, "
                                                          "2], high: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 3]}}\ncount: 5\n");
  try {
    const SweepCases cs(readSweepFile(bad), model);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(bad + ": vary.q0.uniform: joint 'arm_b_joint5': no value in [2, 3] keeps the joints "
                                          "that mimic it inside their limits"));
  }
}

// each kind of mistake: InputError naming the file and the key, before anything runs
TEST(SweepValidation, EveryKindOfMistakeNamesTheFileAndTheKey) {
  struct Case {
    std::string text, message;
  };
  const Case cases[] = {
      {kBase + "varry: {tf: [1]}\n", "unknown key 'varry'"},
      {kBase + "vary: {tf: [1]}\ncombine: cross\n", "key 'combine': must be product or zip"},
      {kBase + "vary: {nosuch: [1, 2]}\n", "vary.nosuch: no such option of plan"},
      {kBase + "vary: {tf: []}\n", "vary.tf: the axis has no values"},
      {kBase + "vary: {tf: [1, 2], goal_tol: [1e-3]}\ncombine: zip\n", "combine zip: vary.goal_tol has 1 values, vary.tf 2"},
      {kBase + "vary: {q0: {uniform: {around: mid, half_width: 4}}}\ncount: 3\n", "vary.q0.uniform: joint 'arm_a_joint1': [-4, 4] leaves its limits"},
      {kBase + "vary: {q0: {uniform: limits}}\n", "key 'count': required with a uniform axis"},
      {kBase + "vary: {tf: {linspace: [1, 2]}}\n", "vary.tf.linspace: expected [start, stop, count]"},
      {kBase + "vary: {tf: {linspace: [1, 2, 0]}}\n", "vary.tf.linspace count: must be a whole number in [1, 1e9]"},
      {kBase + "vary: {tf: {gauss: [1, 2]}}\n", "vary.tf: unknown axis kind 'gauss'"},
      {kBase + "vary: {model: [a.urdf]}\n", "vary.model: is the same for the whole sweep"},
      {"base:\n  tff: 2\n", "unknown key 'base.tff' (did you mean 'tf'?)"},
      {kBase + "  max-segments: 2\n", "unknown key 'base.max-segments' (YAML keys use underscores: 'max_segments')"},
      {kBase + "vary: {tff: [1, 2]}\n", "vary.tff: no such option of plan (did you mean 'tf'?)"},
      {kBase + "vary: {qf: {uniform: {around: qf, half_width: 1}}}\ncount: 2\n", "cannot be around itself"},
      {kBase + "vary:\n  tf: [1, 2]\n  tf: [3, 4]\n", "vary.tf: is given twice"},
      {kBase + "seed: 1\nseed: 2\n", "key 'seed' is given twice"},
      {kBase + "  tf: 3\n", "key 'base.tf' is given twice"},
      {"base:\n  tf: [5]\n", "key 'base.tf': expected one value, got a list"},
      {kBase + "run: plan+simulate\nsimulate:\n  kp: [100]\n", "key 'simulate.kp': expected one value, got a list"},
      {kBase + "  out: x.h5\n", "key 'base.out': the results file is the command's: give --out"},
      {kBase + "vary:\n  ? [a]\n  : [1, 2]\n", "a key must be a name, not a list or a mapping"},
      {kBase + "vary: {tf: {[linspace]: [1, 2, 3]}}\n", "a key must be a name, not a list or a mapping"},
      {kBase + "vary: {tf: {linspace: [1, 2, 10000]}, goal_tol: {linspace: [1e-6, 1e-3, 10000]}}\n",
       "more than 10000000 cases"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const std::string path = write("bad.yaml", c.text);
    try {
      const SweepDefinition d = readSweepFile(path);
      const SweepCases cs(d, paper());
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(path));
      EXPECT_THAT(e.what(), HasSubstr(c.message));
    }
  }
  // a value the plan refuses is found before the run, naming the case
  const SweepDefinition d = readSweepFile(write("badvalue.yaml", kBase + "vary: {tf: [2, -1]}\n"));
  const SweepCases cs(d, paper());
  SweepOptions o;
  o.threads = 1;
  try {
    runSweep(cs, paper(), o);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("case 1: vary.tf"));
  }
}

TEST(SweepRun, RowsEqualThePlansRunAloneWhateverTheThreadCount) {
  const SweepDefinition d = readSweepFile(write("run.yaml", kBase +
                                                                "vary:\n"
                                                                "  rns: [per-arm, combined]\n"
                                                                "  q0: {uniform: {around: mid, half_width: 0.8}}\n"
                                                                "  qf: {uniform: {around: mid, half_width: 0.8}}\n"
                                                                "count: 6\n"));
  const SweepCases c(d, paper());
  SweepOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const std::vector<SweepRow> a = runSweep(c, paper(), one), b = runSweep(c, paper(), two);
  ASSERT_EQ(a.size(), 12u);
  ASSERT_EQ(b.size(), 12u);
  std::set<int> workers;
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(a[i].index, static_cast<long long>(i));
    EXPECT_EQ(a[i].stop_reason, b[i].stop_reason);
    EXPECT_EQ(a[i].goal_error, b[i].goal_error);  // bitwise
    EXPECT_EQ(a[i].max_base_displacement, b[i].max_base_displacement);
    EXPECT_EQ(a[i].rhs_evaluations, b[i].rhs_evaluations);
    workers.insert(b[i].worker);
    // the same plan run on its own, from the same values
    PlanJob job;
    applyPlanValues(job, c.values(static_cast<long long>(i)));
    const PlanResult r = runPlan(paper(), job.plan.resolvedFor(paper()));
    EXPECT_EQ(a[i].goal_error, r.goal_error);
    EXPECT_EQ(a[i].segments, static_cast<long long>(r.segments.size()));
    EXPECT_EQ(a[i].max_attitude_deviation, r.max_attitude_deviation);
    EXPECT_EQ(a[i].stop_reason, toString(r.stop_reason));
    // the row (summary only) has the full run's momentum maximum, bitwise: both at the same points
    EXPECT_EQ(a[i].max_angular_momentum, r.max_angular_momentum);
    EXPECT_LT(a[i].max_angular_momentum, 1e-10);  // reactionless
  }
  EXPECT_LE(workers.size(), 2u);  // (on a loaded machine one worker may take every case)
}

// a shooting case whose wall-clock budget runs out is the row of an RNS case's budget: a
// numerical failure, exit code 1, the budget's message (not a stalled solve, exit code 3)
TEST(SweepRun, AShootingCasesBudgetIsANumericalFailureRow) {
  const std::string base =
      "base:\n  model: " + test::sourcePath("models/paper_dual6dof.urdf") +
      "\n  q0: [0, 0.3, 0.5, 0.2, -0.3, 0.4, 0, 0.3, 0.5, 0.2, -0.3, 0.4]\n"
      "  qf: [0.5, 0.8, 1, 0.7, 0.2, 0.9, 0.5, 0.8, 1, 0.7, 0.2, 0.9]\n  tf: 2\n  method: shooting\n"
      "  max_iterations: 1000\n";
  const SweepDefinition d = readSweepFile(write("shoot_budget.yaml", base + "vary:\n  max_wall_seconds: [1e-09, 0.02]\n"));
  const SweepCases c(d, paper());
  const std::vector<SweepRow> rows = runOnTwoThreads(c);
  ASSERT_EQ(rows.size(), 2u);
  for (const SweepRow& row : rows) {
    EXPECT_EQ(row.exit_code, 1) << row.stop_reason;
    EXPECT_EQ(row.stop_reason, "numerical_failure");
    EXPECT_THAT(row.error, HasSubstr("max_wall_seconds: the run's wall-clock budget of ")) << row.error;
  }
}

// a case that fails numerically is a row with its reason and message, not a failed sweep; a
// keyword value (tf auto) is a string column; linspace and logspace end exactly at stop; a
// sample depends on its axis' key, not on the axes before it
TEST(SweepRun, FailuresAreRowsKeywordsAreTextAndEndsAreExact) {
  const SweepDefinition d = readSweepFile(write("fail.yaml", kBase +
                                                                 "vary:\n"
                                                                 "  max_steps: [1, 500000]\n"
                                                                 "  tf: [auto, 2]\n"));
  const SweepCases c(d, paper());
  const std::vector<SweepRow> rows = runOnTwoThreads(c);
  ASSERT_EQ(rows.size(), 4u);
  for (int i = 0; i < 2; ++i) {  // max_steps 1
    EXPECT_EQ(rows[i].exit_code, 1) << i;
    EXPECT_EQ(rows[i].stop_reason, "numerical_failure") << i;
    EXPECT_THAT(rows[i].error, HasSubstr("CV_TOO_MUCH_WORK")) << i;
  }
  for (int i = 2; i < 4; ++i) EXPECT_NE(rows[i].stop_reason, "numerical_failure") << rows[i].error;
  const std::string out = tmp().file("fail.h5");
  writeSweepFile(out, c, rows);
  const h5::File f = h5::File::openReadOnly(out);
  const h5::Group g = f.openGroup("cases");
  EXPECT_EQ(g.readStrings("tf"), (std::vector<std::string>{"auto", "2", "auto", "2"}));
  EXPECT_EQ(g.readStrings("stop_reason")[0], "numerical_failure");
  // ends
  const SweepCases ends(readSweepFile(write("ends.yaml", kBase +
                                                             "vary:\n"
                                                             "  max_wall_seconds: {logspace: [0.7, 1e9, 3]}\n"
                                                             "  goal_tol: {linspace: [1e-7, 0.3, 7]}\n")),
                        paper());
  EXPECT_EQ(numbers(ends.values(20).at("max_wall_seconds").text)[0], 1e9);
  EXPECT_EQ(numbers(ends.values(20).at("goal_tol").text)[0], 0.3);
  checkSweepCases(ends, paper());  // 1e9 is inside max_wall_seconds' range
  // an axis added before q0 leaves q0's samples as they were
  const std::string pairs = "  q0: {uniform: {around: mid, half_width: 1}}\ncount: 5\n";
  const SweepCases alone(readSweepFile(write("alone.yaml", kBase + "vary:\n" + pairs)), paper());
  const SweepCases after(readSweepFile(write("after.yaml", kBase + "vary:\n  goal_tol: [1e-6]\n" + pairs)), paper());
  for (long long k = 0; k < 5; ++k) EXPECT_EQ(alone.values(k).at("q0").text, after.values(k).at("q0").text) << k;
}

TEST(SweepFile, HoldsOneColumnPerResultAndPerVariedKeyWithUnits) {
  const SweepDefinition d = readSweepFile(write("file.yaml", kBase +
                                                                 "vary:\n"
                                                                 "  max_segments: [1, 3]\n"
                                                                 "  rns: [per-arm, combined]\n"
                                                                 "  qf: {uniform: {around: q0, half_width: 0.3}}\n"
                                                                 "count: 2\n"));
  const SweepCases c(d, paper());
  const std::vector<SweepRow> rows = runOnTwoThreads(c);
  const std::string out = tmp().file("results.h5");
  writeSweepFile(out, c, rows);
  const h5::File f = h5::File::openReadOnly(out);
  EXPECT_EQ(f.readAttributeString("format"), "rnsim.sweep");
  EXPECT_EQ(f.readAttributeInt("format_version"), 1);
  EXPECT_THAT(f.readString("sweep"), HasSubstr("half_width: 0.3"));
  const h5::Group g = f.openGroup("cases");
  for (const char* k : {"case", "exit_code", "goal_reached", "stop_reason", "error", "goal_error", "segments",
                        "max_attitude_deviation", "max_base_displacement", "max_angular_momentum",
                        "rhs_evaluations", "wall_seconds", "worker", "max_segments", "rns", "qf"}) {
    ASSERT_TRUE(g.exists(k)) << k;
    EXPECT_FALSE(g.openDataset(k).units().empty()) << k;
  }
  std::vector<std::size_t> dims;
  const std::vector<double> qf = g.readDoubles("qf", &dims);
  EXPECT_EQ(dims, (std::vector<std::size_t>{8, 12}));
  EXPECT_EQ(g.readInts("max_segments"), (std::vector<long long>{1, 1, 1, 1, 3, 3, 3, 3}));
  EXPECT_EQ(g.readStrings("rns"), (std::vector<std::string>{"per-arm", "per-arm", "combined", "combined",
                                                             "per-arm", "per-arm", "combined", "combined"}));
  const std::vector<double> ge = g.readDoubles("goal_error");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(ge[i], rows[i].goal_error);
    const std::vector<double> want = numbers(c.values(static_cast<long long>(i)).at("qf").text);
    for (std::size_t j = 0; j < 12; ++j) EXPECT_EQ(qf[i * 12 + j], want[j]);
  }
}

// the model variations, applied to the loaded model, give the plan of a URDF edited by hand to
// the same robot (the parser's merging of fixed links, not the variation functions): base mass
// and inertia doubled, 5 kg at each end effector (a fixed link with a point mass), arm A mounted
// 0.05 m further out, 0.02 m aside and 0.1 m up
TEST(SweepModelVariations, EqualThePlanOfTheSameRobotWrittenAsUrdf) {
  std::string urdf;
  {
    std::ifstream in(test::sourcePath("models/paper_dual6dof.urdf"));
    urdf.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto edit = [&](const std::string& from, const std::string& to) {
    const std::size_t at = urdf.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    urdf.replace(at, from.size(), to);
  };
  edit("<mass value=\"300\"/>\n      <inertia ixx=\"76.5\" ixy=\"0\" ixz=\"0\" iyy=\"68.5\" iyz=\"0\" izz=\"32.5\"/>",
       "<mass value=\"600\"/>\n      <inertia ixx=\"153\" ixy=\"0\" ixz=\"0\" iyy=\"137\" iyz=\"0\" izz=\"65\"/>");
  for (const char* arm : {"arm_a", "arm_b"})
    edit(std::string("<link name=\"") + arm + "_ee\"/>",
         std::string("<link name=\"") + arm +
             "_ee\"><inertial><mass value=\"5\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/>"
             "</inertial></link>");
  edit("<origin xyz=\"0.35 0 0\" rpy=\"1.5707963267948966 0 1.5707963267948966\"/>",
       "<origin xyz=\"0.4 -0.02 0.1\" rpy=\"1.5707963267948966 0 1.5707963267948966\"/>");
  const std::string edited = write("edited.urdf", urdf);
  const std::string vary =
      "vary:\n"
      "  rns: [per-arm, combined]\n"
      "  model.base_mass_scale: [1, 2]\n"
      "  model.payload_mass: [0, 5]\n"
      "  model.mount_offset.arm_a: [[0, 0, 0], [0.05, -0.02, 0.1]]\n";
  std::string base = kBase;  // with max_segments 3
  base.replace(base.find("max_segments: 1"), 15, "max_segments: 3");
  const SweepDefinition d = readSweepFile(write("model.yaml", base + vary));
  const SweepCases c(d, paper());
  ASSERT_EQ(c.size(), 16);
  ASSERT_TRUE(c.variesModel());
  const Model hand = parseUrdfFile(edited);
  EXPECT_NEAR(c.modelOf(7).total_mass, hand.total_mass, 1e-12);
  EXPECT_NEAR(c.modelOf(7).total_mass, paper().total_mass + 300 + 10, 1e-9);
  SweepOptions o;
  o.threads = 2;
  const std::vector<SweepRow> rows = runSweep(c, paper(), o);
  for (const long long i : {7LL, 15LL}) {  // every variation on, per arm and combined
    SCOPED_TRACE(i);
    PlanJob job;
    applyPlanValues(job, c.values(i));
    const PlanResult r = runPlan(hand, job.plan.resolvedFor(hand));
    const SweepRow& w = rows[static_cast<std::size_t>(i)];
    EXPECT_EQ(w.stop_reason, toString(r.stop_reason));
    EXPECT_EQ(w.segments, static_cast<long long>(r.segments.size()));
    EXPECT_NEAR(w.goal_error, r.goal_error, 1e-9 * std::max(1.0, r.goal_error));
    EXPECT_NEAR(w.max_base_displacement, r.max_base_displacement, 1e-9 * r.max_base_displacement);
    EXPECT_LT(w.max_angular_momentum, 1e-9);  // reactionless on the varied robot too
  }
  // and each variation changes the plan (it reached the model)
  for (const long long i : {1LL, 2LL, 4LL})
    EXPECT_NE(rows[static_cast<std::size_t>(i)].max_base_displacement, rows[0].max_base_displacement) << i;
  // the columns: numbers with units, the offset as (cases, 3)
  const std::string out = tmp().file("model.h5");
  writeSweepFile(out, c, rows);
  const h5::File file = h5::File::openReadOnly(out);
  const h5::Group g = file.openGroup("cases");
  EXPECT_EQ(g.openDataset("model.payload_mass").units(), "kg");
  std::vector<std::size_t> dims;
  const std::vector<double> off = g.readDoubles("model.mount_offset.arm_a", &dims);
  EXPECT_EQ(dims, (std::vector<std::size_t>{16, 3}));
  EXPECT_EQ(off[3 * 1 + 0], 0.05);
  EXPECT_EQ(g.readDoubles("model.base_mass_scale")[4], 2.0);
}

TEST(SweepModelVariations, BadVariationsAreRefusedNamingTheKey) {
  struct Case {
    std::string vary, message;
  };
  const Case cases[] = {
      {"  model.base_mass: [2]\n", "vary.model.base_mass: no such model variation"},
      {"  model.mount_offset.arm_c: [[0, 0, 0]]\n", "vary.model.mount_offset.arm_c: the model has no arm 'arm_c' (its arms: arm_a, arm_b)"},
      {"  model.mount_offset.arm_a: {linspace: [0, 1, 3]}\n", "vary.model.mount_offset.arm_a: expected a list of offsets"},
      {"  model.mount_offset.arm_a: [[0, 0]]\n", "case 0: vary.model.mount_offset.arm_a: expected an offset [x, y, z]"},
      {"  model.base_mass_scale: [1, 0]\n", "case 1: vary.model.base_mass_scale: the scale must be > 0"},
      {"  model.payload_mass: [-1]\n", "case 0: vary.model.payload_mass: the payload must be >= 0 kg"},
      {"  simulate.kp: [1]\n", "vary.simulate.kp: simulate options vary only with run: plan+simulate"},
  };
  // read, expanded and every case checked, as the sweep does before it runs anything
  auto expectRefused = [](const std::string& text, const std::string& message) {
    SCOPED_TRACE(text);
    const std::string path = write("badvariation.yaml", text);
    try {
      const SweepDefinition d = readSweepFile(path);
      const SweepCases cs(d, paper());
      checkSweepCases(cs, paper());
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(path));
      EXPECT_THAT(e.what(), HasSubstr(message));
    }
  };
  for (const Case& k : cases) expectRefused(kBase + "vary:\n" + k.vary, k.message);
  for (const auto& [text, message] : std::vector<std::pair<std::string, std::string>>{
           {kBase + "simulate: {kp: 1}\n", "key 'simulate': only with run: plan+simulate"},
           {kBase + "run: plan+simulate\nsimulate: {plan: a.h5}\n", "key 'simulate.plan': the sweep simulates its own plans"},
           {kBase + "run: plan+simulate\nsimulate: {kpp: 1}\n", "key 'simulate.kpp'"},
           {kBase + "run: simulate\n", "key 'run': must be plan or plan+simulate"},
           {kBase + "run: plan+simulate\nvary: {simulate.nosuch: [1]}\n", "vary.simulate.nosuch: no such option of simulate"},
           {kBase + "run: plan+simulate\nvary: {simulate.kpp: [1]}\n", "vary.simulate.kpp: no such option of simulate (did you mean 'kp'?)"},
           {kBase + "run: plan+simulate\nsimulate: {kp: -1}\n", "key 'simulate.kp': must be a finite number >= 0"},
           {kBase + "run: plan+simulate\nvary: {simulate.kp: [1, -1]}\n", "case 1: vary.simulate.kp"}})
    expectRefused(text, message);
}

// run: plan+simulate gives, per case, the simulation `rnsim simulate` computes from the case's
// plan file (written, read back and its model rebuilt from the file: the files' path, not the
// sweep's in-memory one), bitwise
TEST(SweepPlanSimulate, EqualsSimulatingThePlanFile) {
  const SweepDefinition d = readSweepFile(write("sim.yaml", kBase +
                                                                "run: plan+simulate\n"
                                                                "simulate:\n"
                                                                "  reference: samples\n"
                                                                "vary:\n"
                                                                "  rns: [per-arm, combined]\n"
                                                                "  simulate.kp: [0, 400]\n"
                                                                "  simulate.kd: [0, 40]\n"
                                                                "combine: zip\n"));
  const SweepCases c(d, paper());
  ASSERT_EQ(c.size(), 2);
  SweepOptions o;
  o.threads = 2;
  const std::vector<SweepRow> rows = runSweep(c, paper(), o);
  for (long long i = 0; i < c.size(); ++i) {
    SCOPED_TRACE(i);
    const SweepRow& w = rows[static_cast<std::size_t>(i)];
    ASSERT_TRUE(w.simulated);
    ASSERT_EQ(w.sim_exit_code == 0 || w.sim_exit_code == 3, true) << w.sim_error;
    PlanJob job;
    applyPlanValues(job, c.values(i));
    const PlanConfig cfg = job.plan.resolvedFor(paper());
    const PlanResult r = runPlan(paper(), cfg);
    const std::string plan_path = tmp().file("case-plan-" + std::to_string(i) + ".h5");
    job.plan = cfg;
    writePlanFile(plan_path, paper(), job, r);
    const PlanFile plan = readPlanFile(plan_path);
    const Model m = modelOfPlan(plan, plan_path);
    SimulateConfig sc;
    applyOptions(simulateOptions(), sc, c.simulateValues(i));
    EXPECT_EQ(sc.kp, i == 0 ? 0.0 : 400.0);
    const SimulateResult s = runSimulation(m, plan, sc);
    EXPECT_EQ(w.sim_goal_error, s.goal_error);  // bitwise
    EXPECT_EQ(w.sim_max_tracking_error, s.max_tracking_error);
    EXPECT_EQ(w.sim_max_joint_torque, s.max_joint_torque);
    EXPECT_EQ(w.sim_max_attitude_deviation, s.max_attitude_deviation);
    EXPECT_EQ(w.sim_max_base_displacement, s.max_base_displacement);
    EXPECT_EQ(w.sim_rhs_evaluations, s.rhs_evaluations);
    EXPECT_EQ(w.sim_stop_reason, toString(s.stop_reason));
    EXPECT_LT(w.sim_max_attitude_deviation, 1e-6);  // the plan's reactionless motion, driven by torques
  }
  // the row reads back from its text (the journal) with the simulation's fields
  const SweepRow back = sweepRowFromText(sweepRowText(rows[1]));
  EXPECT_TRUE(back.simulated);
  EXPECT_EQ(back.sim_goal_error, rows[1].sim_goal_error);
  EXPECT_EQ(back.sim_rhs_evaluations, rows[1].sim_rhs_evaluations);
  const std::string out = tmp().file("sim.h5");
  writeSweepFile(out, c, rows);
  const h5::File file = h5::File::openReadOnly(out);
  const h5::Group g = file.openGroup("cases");
  for (const char* k : {"sim_exit_code", "sim_stop_reason", "sim_goal_error", "sim_max_tracking_error",
                        "sim_max_joint_torque", "sim_max_attitude_deviation", "sim_rhs_evaluations", "simulate.kp"})
    EXPECT_TRUE(g.exists(k)) << k;
  EXPECT_EQ(g.readDoubles("simulate.kp"), (std::vector<double>{0, 400}));
}

// method shooting in a sweep: the shooting_* columns (and ee_goal_error for Cartesian goals) of a
// case equal what `rnsim plan --method shooting` prints for the same plan (the binary, its JSON
// summary: numbers that read back bitwise); a case of method rns has shooting_reason not_run and
// zeros; the columns survive the journal's text
const std::string kQ0 = "0,0.3,0.5,0.2,-0.3,0.4,0,0.3,0.5,0.2,-0.3,0.4";

nlohmann::json planSummary(const std::string& args) {
  const test::CliRun c = test::runRnsim("plan --model " + test::sourcePath("models/paper_dual6dof.urdf") +
                                        " --q0 " + kQ0 + " --tf 2 --method shooting --force --out " +
                                        tmp().file("plan-shooting.h5") + " " + args);
  EXPECT_TRUE(c.status == 0 || c.status == 3) << c.err;
  return nlohmann::json::parse(c.out);
}

void expectShootingColumnsOf(const h5::Group& g, std::size_t i, const nlohmann::json& j) {
  const nlohmann::json& sh = j.at("shooting");
  EXPECT_EQ(g.readStrings("shooting_reason")[i], sh.at("reason").get<std::string>());
  EXPECT_EQ(g.readInts("shooting_iterations")[i], sh.at("iterations").get<long long>());
  EXPECT_EQ(g.readDoubles("shooting_residual")[i], sh.at("residual").get<double>());  // bitwise
  EXPECT_EQ(g.readDoubles("shooting_jacobian_sigma_ratio")[i], sh.at("jacobian_sigma_ratio").get<double>());
  EXPECT_EQ(g.readStrings("stop_reason")[i], j.at("stop_reason").get<std::string>());
  EXPECT_EQ(g.readInts("goal_reached")[i], j.at("goal_reached").get<bool>() ? 1 : 0);
  EXPECT_EQ(g.readDoubles("goal_error")[i], j.at("goal_error").get<double>());
  EXPECT_EQ(g.readDoubles("max_attitude_deviation")[i], j.at("max_attitude_deviation").get<double>());
  EXPECT_EQ(g.readInts("rhs_evaluations")[i], j.at("rhs_evaluations").get<long long>());
}

TEST(SweepShooting, ColumnsEqualThePlanCommandsSummary) {
  const SweepDefinition d = readSweepFile(write("shoot.yaml", kBase +
                                                                  "vary:\n"
                                                                  "  method: [rns, shooting]\n"
                                                                  "  max_steps: [500000, 1]\n"));
  EXPECT_TRUE(sweepShoots(d));
  EXPECT_FALSE(sweepHasEndEffectorGoals(d));
  const SweepCases c(d, paper());
  ASSERT_EQ(c.size(), 4);
  const std::vector<SweepRow> rows = runOnTwoThreads(c);
  const std::string out = tmp().file("shoot.h5");
  writeSweepFile(out, c, rows);
  const h5::File f = h5::File::openReadOnly(out);
  const h5::Group g = f.openGroup("cases");
  for (const char* k : {"shooting_reason", "shooting_iterations", "shooting_residual", "shooting_jacobian_sigma_ratio",
                        "shooting_jacobian_rank"})
    ASSERT_TRUE(g.exists(k)) << k;
  EXPECT_FALSE(g.exists("ee_goal_error"));  // joint goals
  // case 2: method shooting, as the plan command runs it
  const nlohmann::json j = planSummary("--qf 0,0.3,0.5,0.3,-0.2,0.5,0,0.3,0.5,0.3,-0.2,0.5 --max-segments 1");
  expectShootingColumnsOf(g, 2, j);
  EXPECT_GT(g.readInts("shooting_iterations")[2], 0);
  EXPECT_EQ(g.readInts("shooting_jacobian_rank")[2], rows[2].shooting_jacobian_rank);
  // method rns (cases 0, 1): not_run and zeros, whatever the plan did; case 3 failed (max_steps 1)
  for (const std::size_t i : {std::size_t{0}, std::size_t{1}}) {
    EXPECT_EQ(g.readStrings("shooting_reason")[i], "not_run") << i;
    EXPECT_EQ(g.readInts("shooting_iterations")[i], 0) << i;
    EXPECT_EQ(g.readDoubles("shooting_residual")[i], 0.0) << i;
  }
  EXPECT_EQ(rows[1].stop_reason, "numerical_failure");
  EXPECT_EQ(rows[3].stop_reason, "numerical_failure");
  EXPECT_EQ(g.readStrings("shooting_reason")[3], "numerical_failure");
  // the journal's text keeps the columns
  const SweepRow back = sweepRowFromText(sweepRowText(rows[2]));
  EXPECT_TRUE(back.shooting_columns);
  EXPECT_FALSE(back.ee_goal_column);
  EXPECT_EQ(back.shooting_reason, rows[2].shooting_reason);
  EXPECT_EQ(back.shooting_iterations, rows[2].shooting_iterations);
  EXPECT_EQ(back.shooting_residual, rows[2].shooting_residual);
  EXPECT_EQ(back.shooting_jacobian_sigma_ratio, rows[2].shooting_jacobian_sigma_ratio);
  EXPECT_EQ(back.shooting_jacobian_rank, rows[2].shooting_jacobian_rank);
  // a sweep without shooting has none of these columns
  const SweepCases rns(readSweepFile(write("rns.yaml", kBase)), paper());
  const std::string plain = tmp().file("rns.h5");
  writeSweepFile(plain, rns, runOnTwoThreads(rns));
  EXPECT_FALSE(h5::File::openReadOnly(plain).openGroup("cases").exists("shooting_reason"));
  EXPECT_FALSE(sweepRowFromText(sweepRowText(runSweepCase(rns, paper(), 0, 0))).shooting_columns);
}

// Cartesian goals varied (a mapping per value, or the option's text): ee_goal_error and the
// shooting columns equal `rnsim plan --ee-goal ...`; the goals need no qf
// --allow-reaction in a sweep: its report as columns, equal to `rnsim plan --allow-reaction`'s
// summary bit for bit; cases without it not_run and zeros; the journal keeps them
TEST(SweepReaction, ColumnsEqualThePlanCommandsSummary) {
  const SweepDefinition d = readSweepFile(write("react.yaml", kBase + "vary:\n  allow_reaction: [false, true]\n"));
  EXPECT_TRUE(sweepAllowsReaction(d));
  const SweepCases c(d, paper());
  ASSERT_EQ(c.size(), 2);
  const std::vector<SweepRow> rows = runOnTwoThreads(c);
  const std::string out = tmp().file("react.h5");
  writeSweepFile(out, c, rows);
  const h5::File f = h5::File::openReadOnly(out);
  const h5::Group g = f.openGroup("cases");
  const test::CliRun run = test::runRnsim("plan --model " + test::sourcePath("models/paper_dual6dof.urdf") + " --q0 " +
                                          kQ0 + " --qf 0,0.3,0.5,0.3,-0.2,0.5,0,0.3,0.5,0.3,-0.2,0.5 --tf 2 --max-segments 1"
                                          " --allow-reaction --force --out " + tmp().file("plan-react.h5"));
  ASSERT_EQ(run.status, 0) << run.err;  // reached, with the finish
  const nlohmann::json j = nlohmann::json::parse(run.out);
  const nlohmann::json& a = j.at("reaction");
  ASSERT_TRUE(a.at("finish").get<bool>());
  EXPECT_EQ(g.readStrings("stop_reason")[1], j.at("stop_reason").get<std::string>());
  EXPECT_EQ(g.readStrings("stop_reason")[1], "reached_with_reaction");
  EXPECT_EQ(g.readInts("goal_reached")[1], 1);
  EXPECT_EQ(g.readInts("reaction_finish")[1], 1);
  EXPECT_EQ(g.readStrings("reactionless_stop_reason")[1], a.at("reactionless_stop_reason").get<std::string>());
  EXPECT_EQ(g.readDoubles("reactionless_goal_error")[1], a.at("reactionless_goal_error").get<double>());  // bitwise
  EXPECT_EQ(g.readDoubles("reaction_rotation")[1], a.at("reaction_rotation").get<double>());
  EXPECT_EQ(g.readDoubles("direct_move_rotation")[1], a.at("direct_move_rotation").get<double>());
  EXPECT_GT(g.readDoubles("reaction_rotation")[1], 1e-9);  // the finish turned the base
  // without the option: the reactionless plan, not_run and zeros
  EXPECT_EQ(g.readStrings("reactionless_stop_reason")[0], "not_run");
  EXPECT_EQ(g.readInts("reaction_finish")[0], 0);
  EXPECT_EQ(g.readDoubles("reaction_rotation")[0], 0.0);
  EXPECT_NE(g.readStrings("stop_reason")[0], "reached_with_reaction");
  const SweepRow back = sweepRowFromText(sweepRowText(rows[1]));
  EXPECT_TRUE(back.reaction_columns);
  EXPECT_EQ(back.reaction_finish, 1);
  EXPECT_EQ(back.reactionless_stop_reason, rows[1].reactionless_stop_reason);
  EXPECT_EQ(back.reaction_rotation, rows[1].reaction_rotation);
  EXPECT_EQ(back.direct_move_rotation, rows[1].direct_move_rotation);
  EXPECT_EQ(back.reactionless_goal_error, rows[1].reactionless_goal_error);
  // a sweep without the option has none of these columns
  const SweepCases plain(readSweepFile(write("noreact.yaml", kBase)), paper());
  const std::string none = tmp().file("noreact.h5");
  writeSweepFile(none, plain, runOnTwoThreads(plain));
  EXPECT_FALSE(h5::File::openReadOnly(none).openGroup("cases").exists("reaction_rotation"));
}

TEST(SweepShooting, CartesianGoalsVaryAndEqualThePlanCommandsSummary) {
  const std::string a = "arm_a_ee=0.7,1.3,-0.0176", b = "arm_b_ee=-0.7,-1.3,-0.0176";
  const SweepDefinition d = readSweepFile(write("ee.yaml", "base:\n"
                                                             "  model: " + test::sourcePath("models/paper_dual6dof.urdf") + "\n"
                                                             "  q0: [" + kQ0 + "]\n"
                                                             "  tf: 2\n"
                                                             "  method: shooting\n"
                                                             "vary:\n"
                                                             "  ee_goal:\n"
                                                             "    - {arm_a_ee: [0.7, 1.3, -0.0176], arm_b_ee: [-0.7, -1.3, -0.0176]}\n"
                                                             "    - \"" + a + "\"\n"));
  EXPECT_TRUE(sweepShoots(d));
  EXPECT_TRUE(sweepHasEndEffectorGoals(d));
  const SweepCases c(d, paper());
  ASSERT_EQ(c.size(), 2);
  EXPECT_EQ(c.values(0).at("ee_goal").text, a + ";" + b);
  const std::vector<SweepRow> rows = runOnTwoThreads(c);
  const std::string out = tmp().file("ee.h5");
  writeSweepFile(out, c, rows);
  const h5::File f = h5::File::openReadOnly(out);
  const h5::Group g = f.openGroup("cases");
  EXPECT_EQ(g.readStrings("ee_goal"), (std::vector<std::string>{a + ";" + b, a}));
  for (std::size_t i = 0; i < 2; ++i) {
    SCOPED_TRACE(i);
    const nlohmann::json j = planSummary("--ee-goal " + a + (i == 0 ? " --ee-goal " + b : std::string()));
    expectShootingColumnsOf(g, i, j);
    EXPECT_EQ(g.readDoubles("ee_goal_error")[i], j.at("ee_goal_error").get<double>());
    EXPECT_EQ(g.readInts("shooting_jacobian_rank")[i], j.at("shooting").at("jacobian_rank").get<long long>());
    EXPECT_EQ(j.at("goal_reached").get<bool>(), j.at("ee_goal_error").get<double>() <= 1e-6);
  }
  EXPECT_EQ(g.readInts("goal_reached")[0], 1);  // docs/shooting.md's example
  const SweepRow back = sweepRowFromText(sweepRowText(rows[0]));
  EXPECT_TRUE(back.ee_goal_column);
  EXPECT_EQ(back.ee_goal_error, rows[0].ee_goal_error);
  // a mapping value that is not names to lists: one line naming the key
  try {
    readSweepFile(write("ee-bad.yaml", "base:\n  model: " + test::sourcePath("models/paper_dual6dof.urdf") +
                                           "\n  q0: [" + kQ0 + "]\n  method: shooting\nvary:\n  ee_goal:\n"
                                           "    - {arm_a_ee: {x: 1}}\n"));
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("ee-bad.yaml: vary.ee_goal"));
  }
}

// the shipped goal suites (experiments/suites/, docs/results.md): every case is valid, and the
// first cases of each suite meet the goals (a 3-case version of the suites; the whole
// suites take minutes: scripts/suite_table.py --run)
TEST(SweepSuites, TheFirstCasesOfEachShippedSuiteMeetTheGoals) {
  for (const std::string model : {"paper", "kuka7"}) {
    for (const std::string suite : {"reachable", "cartesian", "arbitrary"}) {
      SCOPED_TRACE(model + "_" + suite);
      const SweepDefinition d = readSweepFile(test::sourcePath("experiments/suites/" + model + "_" + suite + ".yaml"));
      const Model m = test::loadModel(model == "paper" ? "paper_dual6dof.urdf" : "kuka7_base.urdf");
      const SweepCases c(d, m);
      checkSweepCases(c, m);
      ASSERT_EQ(c.size(), suite == "cartesian" ? 100 : 200);
      const long long first = suite == "cartesian" ? 0 : 100;  // the shooting cases (method rns first)
      const int count = suite == "arbitrary" ? (model == "paper" ? 1 : 2) : 3;  // 50 iterations, 1-2 s each
      for (long long i = first; i < first + count; ++i) {
        SCOPED_TRACE(i);
        const SweepRow r = runSweepCase(c, m, i, 0);
        EXPECT_EQ(c.values(i).at("method").text, "shooting");
        EXPECT_LT(r.max_attitude_deviation, 1e-11);
        if (suite == "reachable") {
          EXPECT_TRUE(r.goal_reached) << r.stop_reason;
          EXPECT_LE(r.goal_error, 1e-8);
        } else if (suite == "cartesian") {
          EXPECT_TRUE(r.goal_reached) << r.stop_reason;
          EXPECT_LE(r.ee_goal_error, 1e-6);
        } else {  // honest: reached exactly when within the tolerance, and a reason otherwise
          EXPECT_EQ(r.goal_reached, r.goal_error <= 1e-8) << r.goal_error;
          EXPECT_EQ(r.goal_reached, r.stop_reason == "goal_reached") << r.stop_reason;
        }
      }
    }
  }
}


// ---- the plan's summary in the sweep table and in the plan file ----

// one plan of the paper model (q0 kQ0, tf 2): run by `rnsim plan` and as the one case of a sweep
struct OnePlan {
  std::string name;
  std::vector<std::pair<std::string, std::string>> options;  // plan keys and values (true: a flag)
  std::string sweep_keys;                                    // top-level keys of the sweep file
};

const std::string kGoal = "0,0.3,0.5,0.3,-0.2,0.5,0,0.3,0.5,0.3,-0.2,0.5";

const std::vector<OnePlan>& onePlans() {
  static const std::vector<OnePlan> p = {
      {"rns", {{"qf", kGoal}, {"max_segments", "1"}}, "outputs: samples\n"},
      {"shooting", {{"qf", kGoal}, {"method", "shooting"}}, ""},
      {"cartesian", {{"ee_goal", "arm_a_ee=0.7,1.3,-0.0176"}}, ""},  // method shooting implied
      {"reaction-line", {{"qf", kGoal}, {"max_segments", "1"}, {"allow_reaction", "true"}}, ""},
      {"reaction-optimal", {{"qf", kGoal}, {"max_segments", "1"}, {"allow_reaction", "true"}, {"finish", "optimal"}}, ""},
  };
  return p;
}

struct PlanAndRow {
  nlohmann::json summary;  ///< rnsim plan's
  std::string plan_file;   ///< what it wrote
  std::string sweep_file;  ///< the sweep of the same plan: one row
};

const PlanAndRow& planAndRow(const OnePlan& p) {
  static std::map<std::string, PlanAndRow> done;
  if (const auto it = done.find(p.name); it != done.end()) return it->second;
  PlanAndRow r;
  r.plan_file = tmp().file("one-" + p.name + ".h5");
  std::string args = "plan --model " + test::sourcePath("models/paper_dual6dof.urdf") + " --q0 " + kQ0 +
                     " --tf 2 --force --out " + r.plan_file;
  std::string yaml = "base:\n  model: " + test::sourcePath("models/paper_dual6dof.urdf") + "\n  q0: [" + kQ0 +
                     "]\n  tf: 2\n";
  for (const auto& [key, value] : p.options) {
    std::string dashed = key;
    std::replace(dashed.begin(), dashed.end(), '_', '-');
    args += " --" + dashed + (value == "true" ? "" : " " + value);
    yaml += "  " + key + ": " +
            (key == "qf" ? "[" + value + "]" : key == "ee_goal" ? "{arm_a_ee: [0.7, 1.3, -0.0176]}" : value) + "\n";
  }
  const test::CliRun c = test::runRnsim(args);
  EXPECT_TRUE(c.status == 0 || c.status == 3) << args << "\n" << c.err;
  r.summary = nlohmann::json::parse(c.out);
  const SweepCases cases(readSweepFile(write("one-" + p.name + ".yaml", yaml + p.sweep_keys)), paper());
  EXPECT_EQ(cases.size(), 1);
  r.sweep_file = tmp().file("one-" + p.name + "-sweep.h5");
  writeSweepFile(r.sweep_file, cases, runOnTwoThreads(cases));
  return done.emplace(p.name, r).first->second;
}

// the summary's value at key as the sweep table holds it: bools as 1 / 0, and 0 or not_run where
// the summary has none
void expectColumnIsSummary(const h5::Group& g, const std::string& column, const nlohmann::json& s,
                           const std::string& key) {
  SCOPED_TRACE(column + " <- " + key);
  const nlohmann::json::json_pointer p(key);
  const nlohmann::json* v = s.contains(p) ? &s.at(p) : nullptr;
  switch (g.openDataset(column).typeClass()) {
    case h5::TypeClass::String:
      EXPECT_EQ(g.readStrings(column).at(0), v ? v->get<std::string>() : "not_run");
      break;
    case h5::TypeClass::Integer:
      EXPECT_EQ(g.readInts(column).at(0), !v ? 0 : v->is_boolean() ? (v->get<bool>() ? 1 : 0) : v->get<long long>());
      break;
    default:
      ASSERT_TRUE(!v || v->is_number()) << *v;
      EXPECT_EQ(g.readDoubles(column).at(0), v ? v->get<double>() : 0.0);  // bitwise
  }
}

// every column taken from the summary equals what `rnsim plan` prints for the same plan, bit for
// bit (numbers that read back bitwise); each is in the table of some sweep, and in every one when
// "always"; none is named as a plan option (a varied key's column has the option's name)
TEST(SweepSummary, EveryColumnEqualsThePlanCommandsSummary) {
  std::set<std::string> seen;
  for (const OnePlan& p : onePlans()) {
    SCOPED_TRACE(p.name);
    const PlanAndRow& r = planAndRow(p);
    const h5::File f = h5::File::openReadOnly(r.sweep_file);
    const h5::Group g = f.openGroup("cases");
    for (const SweepSummaryColumn& c : sweepSummaryColumns()) {
      if (std::string(c.when) == "always") {
        EXPECT_TRUE(g.exists(c.column)) << c.column;
      }
      if (!g.exists(c.column)) continue;
      seen.insert(c.column);
      expectColumnIsSummary(g, c.column, r.summary, c.key);
    }
  }
  for (const SweepSummaryColumn& c : sweepSummaryColumns()) {
    EXPECT_TRUE(seen.count(c.column)) << c.column << ": in none of the sweeps";
    EXPECT_EQ(findOption(planOptions(), c.column), nullptr) << c.column << " is a plan option's name";
  }
  // the values are the plan's, not zeros: the ratios, the finish's path and costs
  const auto cases = [](int k) {  // the file stays open while its group is
    struct Open {
      h5::File f;
      h5::Group g;
    };
    h5::File f = h5::File::openReadOnly(planAndRow(onePlans()[static_cast<std::size_t>(k)]).sweep_file);
    h5::Group g = f.openGroup("cases");
    return Open{std::move(f), std::move(g)};
  };
  const auto rns_file = cases(0);
  const h5::Group& rns = rns_file.g;
  EXPECT_GT(rns.readDoubles("max_velocity_limit_ratio")[0], 0.0);
  EXPECT_GT(rns.readDoubles("max_effort_limit_ratio")[0], 0.0);  // outputs: samples
  EXPECT_EQ(rns.readDoubles("tf_used")[0], 2.0);
  const auto opt_file = cases(4);
  const h5::Group& opt = opt_file.g;
  EXPECT_EQ(opt.readStrings("finish_path")[0], "optimal");
  EXPECT_GT(opt.readDoubles("finish_cost")[0], 0.0);
  EXPECT_LE(opt.readDoubles("finish_cost")[0], opt.readDoubles("finish_cost_line")[0]);  // never above the line's
  EXPECT_EQ(cases(3).g.readStrings("finish_path")[0], "line");
  const auto ee_file = cases(2);
  const h5::Group& ee = ee_file.g;
  EXPECT_EQ(ee.readStrings("shooting_reason")[0], "goal_reached");  // ee_goal alone: method shooting
  // without outputs: samples the effort ratio is no column (a summary-only case does not compute it)
  EXPECT_FALSE(cases(1).g.exists("max_effort_limit_ratio"));
}

// the journal's text keeps every summary column, and a journal of the format before them is
// refused with one line
TEST(SweepSummary, TheJournalKeepsTheColumnsAndRefusesTheFormatBeforeThem) {
  for (const OnePlan& p : {onePlans()[0], onePlans()[2], onePlans()[4]}) {
    SCOPED_TRACE(p.name);
    const PlanAndRow& r = planAndRow(p);  // writes the sweep file too (run alone, this test needs it)
    const SweepCases c(readSweepFile(tmp().file("one-" + p.name + ".yaml")), paper());
    const SweepRow row = runSweepCase(c, paper(), 0, 0);
    const std::string text = sweepRowText(row);
    EXPECT_EQ(sweepRowText(sweepRowFromText(text)), text);
    const h5::File f = h5::File::openReadOnly(r.sweep_file);
    const h5::Group g = f.openGroup("cases");
    for (const SweepSummaryColumn& col : sweepSummaryColumns()) {
      if (g.exists(col.column)) {
        EXPECT_TRUE(nlohmann::json::parse(text).contains(col.column)) << col.column;
      }
    }
  }
  const std::string old = tmp().file("old.journal");
  std::ofstream(old) << "rnsim.sweep.journal 1 0123456789abcdef cases 1\n";
  try {
    SweepJournal j(old, "0123456789abcdef cases 1");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("old.journal: the journal of an older rnsim (journal format 1"));
  }
}

// where each key of the plan's JSON summary is in the plan file and in the sweep table
// (docs/hdf5-layout.md, "The summary, the file and the sweep table", generated from this table
// and sweepSummaryColumns: RNSIM_WRITE_DOCS=1 build/tests/sweep_test --gtest_filter='SummaryKeys.*'
// rewrites it)
struct KeyPlace {
  const char* key;        ///< JSON pointer into the summary
  const char* object;     ///< the plan file's group ("/", "/config", ...) or dataset
  const char* attribute;  ///< its attribute; "" : object is a dataset
  const char* sweep;      ///< where no column holds it: what the sweep table has instead
};
const KeyPlace kKeyPlaces[] = {
    {"/out", "", "", "the results file (`--out`)"},
    {"/goal_reached", "/", "goal_reached", ""},
    {"/stop_reason", "/", "stop_reason", ""},
    {"/goal_error", "/", "goal_error", ""},
    {"/max_attitude_deviation", "/", "max_attitude_deviation", ""},
    {"/max_base_displacement", "/", "max_base_displacement", ""},
    {"/max_angular_momentum", "/", "max_angular_momentum", ""},
    {"/rhs_evaluations", "/", "rhs_evaluations", ""},
    {"/steps", "/", "steps", ""},
    {"/samples", "/trajectory/time", "", ""},
    {"/wall_seconds", "/", "wall_seconds", "`wall_seconds`: the case's own, its simulation included"},
    {"/null_space_fraction", "/", "null_space_fraction", ""},
    {"/segments", "/", "segments", ""},
    {"/frozen_blocks", "/", "frozen_blocks", ""},
    {"/damped_rhs_evaluations", "/", "damped_rhs_evaluations", ""},
    {"/max_velocity_limit_ratio", "/", "max_velocity_limit_ratio", ""},
    {"/max_effort_limit_ratio", "/", "max_effort_limit_ratio", ""},
    {"/shortest_tf_within_limits", "/", "shortest_tf_within_limits", ""},
    {"/tf", "/config", "tf", ""},
    {"/tf_auto", "/", "tf_auto", "the `tf` column reads `auto` when tf is varied"},
    {"/method", "/", "method", "the `method` column when method is varied"},
    {"/segment_rns_modes", "/segments/rns_mode", "", "none (a list per case; `reaction_finish` says whether the last is the finish)"},
    {"/ee_goal_error", "/", "ee_goal_error", ""},
    {"/reaction/finish", "/", "reaction_finish", ""},
    {"/reaction/reactionless_stop_reason", "/", "reactionless_stop_reason", ""},
    {"/reaction/reactionless_goal_error", "/", "reactionless_goal_error", ""},
    {"/reaction/reactionless_max_attitude_deviation", "/", "reactionless_max_attitude_deviation", ""},
    {"/reaction/reaction_rotation", "/", "reaction_rotation", ""},
    {"/reaction/direct_move_rotation", "/", "direct_move_rotation", ""},
    {"/reaction/direct_move_max_attitude_deviation", "/", "direct_move_max_attitude_deviation", ""},
    {"/reaction/direct_move_goal_reached", "/", "direct_move_goal_reached", ""},
    {"/reaction/finish_path", "/reaction", "finish", ""},
    {"/reaction/finish_modes", "/reaction", "modes", ""},
    {"/reaction/finish_cost_line", "/reaction", "cost_line", ""},
    {"/reaction/finish_cost", "/reaction", "cost", ""},
    {"/reaction/finish_rotation_line", "/reaction", "rotation_line", ""},
    {"/reaction/finish_rotation", "/reaction", "rotation", ""},
    {"/reaction/finish_iterations", "/reaction", "iterations", ""},
    {"/reaction/finish_tf", "/reaction", "tf", ""},
    {"/reaction/direct_move_turns_less", "", "", ""},  // in the file: direct_move_rotation < reaction_rotation
    {"/shooting/reason", "/shooting", "reason", ""},
    {"/shooting/iterations", "/shooting", "iterations", ""},
    {"/shooting/accepted_iterations", "/shooting", "accepted_iterations", ""},
    {"/shooting/integrations", "/shooting", "integrations", ""},
    {"/shooting/rhs_evaluations", "/shooting", "rhs_evaluations", ""},
    {"/shooting/sensitivity_evaluations", "/shooting", "sensitivity_evaluations", ""},
    {"/shooting/residual", "/shooting", "residual", ""},
    {"/shooting/best_inside_limits", "/shooting", "best_inside_limits", ""},
    {"/shooting/residuals", "/shooting/residuals", "", "none (a list per case)"},
    {"/shooting/jacobian_sigma_ratio", "/shooting", "jacobian_sigma_ratio", ""},
    {"/shooting/modes", "/shooting", "modes", ""},
    {"/shooting/start", "/shooting", "start", "the `shooting_start` column when it is varied"},
    {"/shooting/rns_segments", "/shooting", "rns_segments", ""},
    {"/shooting/segments", "/shooting", "shooting_segments", ""},
    {"/shooting/jacobian_rank", "/shooting", "jacobian_rank", ""},
    {"/shooting/residual_rows", "/shooting", "residual_rows", ""},
    {"/shooting/line_segments", "/shooting", "line_segments", ""},
    {"/shooting/line/reason", "/shooting", "line_reason", ""},
    {"/shooting/line/error", "/shooting", "line_error", ""},
    {"/shooting/line/min_singular_value", "/shooting", "line_min_singular_value", ""},
};

// the leaves of a JSON object as JSON pointers (a list is a leaf)
void leaves(const nlohmann::json& j, const std::string& at, std::set<std::string>& out) {
  if (!j.is_object()) {
    out.insert(at);
    return;
  }
  for (const auto& [k, v] : j.items()) leaves(v, at + "/" + k, out);
}

std::string keyText(const std::string& pointer) {  // "/reaction/finish_cost" -> reaction.finish_cost
  std::string s = pointer.substr(1);
  std::replace(s.begin(), s.end(), '/', '.');
  return s;
}

std::string summaryKeysMarkdown() {
  std::string md = "| summary key | plan file | sweep column (when the table has it) |\n|---|---|---|\n";
  for (const KeyPlace& k : kKeyPlaces) {
    const std::string object = k.object, attribute = k.attribute;
    std::string file = object.empty() ? "none"
                       : attribute.empty() ? "`" + object + "`" + (object == "/trajectory/time" ? " (its length)" : "")
                       : (object == "/" ? "root" : "`" + object + "`") + " attribute `" + attribute + "`";
    std::string column = k.sweep;
    for (const SweepSummaryColumn& c : sweepSummaryColumns())
      if (c.key == std::string(k.key))
        column = "`" + std::string(c.column) + "`" + (std::string(c.when) == "always" ? "" : " (" + std::string(c.when) + ")");
    md += "| `" + keyText(k.key) + "` | " + file + " | " + column + " |\n";
  }
  return md;
}

// every key of the summaries of the five plans is in kKeyPlaces and every one there in some
// summary; its place in the plan file exists; a column of the sweep table names a key there;
// docs/hdf5-layout.md holds the table generated from both
TEST(SummaryKeys, EveryKeyHasItsPlaceInThePlanFileAndTheSweepTableAsDocumented) {
  std::set<std::string> all, listed;
  for (const KeyPlace& k : kKeyPlaces) EXPECT_TRUE(listed.insert(k.key).second) << k.key << " twice";
  for (const OnePlan& p : onePlans()) {
    SCOPED_TRACE(p.name);
    const PlanAndRow& r = planAndRow(p);
    std::set<std::string> keys;
    leaves(r.summary, "", keys);
    const h5::File f = h5::File::openReadOnly(r.plan_file);
    for (const std::string& key : keys) {
      all.insert(key);
      const KeyPlace* place = nullptr;
      for (const KeyPlace& k : kKeyPlaces)
        if (k.key == key) place = &k;
      ASSERT_NE(place, nullptr) << key << ": a summary key missing from kKeyPlaces";
      const std::string object = place->object, attribute = place->attribute;
      if (object.empty()) continue;
      if (attribute.empty()) {  // a dataset
        const std::size_t slash = object.rfind('/');
        EXPECT_EQ(f.openGroup(object.substr(1, slash - 1)).kindOf(object.substr(slash + 1)), h5::ObjectKind::Dataset) << object;
      } else {
        EXPECT_TRUE(object == "/" ? f.hasAttribute(attribute) : f.openGroup(object.substr(1)).hasAttribute(attribute))
            << object << " " << attribute;
      }
    }
  }
  for (const std::string& k : listed) EXPECT_TRUE(all.count(k)) << k << ": in none of the summaries";
  for (const SweepSummaryColumn& c : sweepSummaryColumns()) EXPECT_TRUE(listed.count(c.key)) << c.column << " <- " << c.key;
  // the documentation's table
  const std::string doc = test::sourcePath("docs/hdf5-layout.md");
  std::ifstream in(doc);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string begin = "<!-- generated by sweep_test (SummaryKeys) begin -->\n", end = "<!-- generated by sweep_test (SummaryKeys) end -->";
  const std::size_t b = text.find(begin), e = text.find(end);
  ASSERT_NE(b, std::string::npos) << doc << ": no " << begin;
  ASSERT_NE(e, std::string::npos) << doc << ": no " << end;
  const std::string expected = summaryKeysMarkdown();
  if (std::getenv("RNSIM_WRITE_DOCS")) {
    text.replace(b + begin.size(), e - b - begin.size(), expected);
    std::ofstream(doc) << text;
  } else {
    EXPECT_EQ(text.substr(b + begin.size(), e - b - begin.size()), expected)
        << "regenerate: RNSIM_WRITE_DOCS=1 build/tests/sweep_test --gtest_filter='SummaryKeys.*'";
  }
}

}  // namespace
}  // namespace rnsim
