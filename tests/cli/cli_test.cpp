// The rnsim command line as a user runs it: exit codes, one-line errors, nothing written on bad
// input, negative lists in both spellings, YAML config with command-line override, and the HDF5
// layout of a written plan (every dataset has units, no NaN anywhere).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>

#include "engine/error.hpp"
#include "experiments/io/h5.hpp"
#include "tests/support/cli_run.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/temp_dir.hpp"

namespace rnsim {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

using CmdResult = test::CliRun;

// one per test process, removed at exit (tests/support/temp_dir.hpp; RNSIM_KEEP_TMP keeps it)
std::string tmpDir() {
  static const test::TempDir dir("rnsim-cli-");
  return dir.path();
}

// every run under timeout(1): a hang fails its test (exit 137) instead of stopping the suite
CmdResult run(const std::string& args) { return test::runRnsim(args, "timeout -s KILL 120 "); }

bool exists(const std::string& path) { return access(path.c_str(), F_OK) == 0; }

// bad input as the CLI must treat it: exit status 2 and one line on stderr containing message;
// the result for the caller's further checks
CmdResult expectRejected(const std::string& args, const std::string& message) {
  const CmdResult r = run(args);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr(message));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  return r;
}

const std::string kModel = test::sourcePath("models/paper_dual6dof.urdf");
const std::string kQ0 = "0,0.3,0.5,0.2,-0.3,0.4,0,0.3,0.5,0.2,-0.3,0.4";
const std::string kQf = "0,0.3,0.5,0.3,-0.2,0.5,0,0.3,0.5,0.3,-0.2,0.5";

std::string planArgs(const std::string& out, const std::string& extra = "") {
  return "plan --model " + kModel + " --q0 " + kQ0 + " --qf " + kQf + " --tf 2 --out " + out +
         " " + extra;
}

// joint types, units, limits (null where the URDF gives none) and each arm's RNS block rank and
// whether it is frozen, on the model with a prismatic joint and a 3-joint arm (its 3 x 3 angular
// coupling has full rank: frozen)
TEST(CliInspect, JsonHasJointLimitsUnitsAndTheBlocks) {
  const CmdResult r = run("inspect --model " + test::sourcePath("models/tri_arm.urdf") + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const std::size_t n = j["joints"].size();
  ASSERT_EQ(j["joint_types"].size(), n);
  ASSERT_EQ(j["joint_units"].size(), n);
  ASSERT_EQ(j["joint_limits"].size(), n);
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_EQ(j["joint_units"][k], j["joint_types"][k] == "prismatic" ? "m" : "rad") << k;
    for (const char* key : {"lower", "upper", "velocity", "effort"})
      EXPECT_TRUE(j["joint_limits"][k].contains(key)) << k << key;
  }
  EXPECT_EQ(j["joint_types"][2], "prismatic");
  // the continuous wrist roll has no position limits
  bool any_unlimited = false;
  for (std::size_t k = 0; k < n; ++k) any_unlimited = any_unlimited || j["joint_limits"][k]["upper"].is_null();
  EXPECT_TRUE(any_unlimited);
  ASSERT_EQ(j["arms"].size(), 3u);
  EXPECT_EQ(j["arms"][0]["rns_block"]["angular"]["rank"], 3);
  EXPECT_EQ(j["arms"][0]["rns_block"]["angular"]["frozen"], true);   // 3 joints, rank 3
  EXPECT_EQ(j["arms"][2]["rns_block"]["angular"]["frozen"], false);  // 10 joints
}

// An arm whose joints all mimic another arm's has no RNS block of its own (its coupling columns
// are folded into the leader's block): inspect says so for that arm and still gives the leader
// arm its own block (it read the blocks by arm position, so this arm was shown another's block)
TEST(CliInspect, AnArmOfFollowersOnlySaysItMovesWithItsLeaderArm) {
  std::ifstream in(test::sourcePath("models/paper_dual6dof.urdf"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  for (int k = 1; k <= 6; ++k) {
    const std::string head = "<joint name=\"arm_b_joint" + std::to_string(k) + "\"";
    const std::size_t at = text.find("</joint>", text.find(head));
    ASSERT_NE(at, std::string::npos) << head;
    text.insert(at, "<mimic joint=\"arm_a_joint" + std::to_string(k) + "\"/>");
  }
  const std::string urdf = tmpDir() + "/mirrored.urdf";
  std::ofstream(urdf) << text;
  const CmdResult r = run("inspect --model " + urdf + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["arms"].size(), 2u);
  for (const char* kind : {"angular", "full"}) {
    EXPECT_EQ(j["arms"][1]["rns_block"][kind]["follows"], "arm_a") << kind;
    EXPECT_FALSE(j["arms"][1]["rns_block"][kind].contains("rank")) << kind;
  }
  // arm_a's block holds arm_b's columns folded in (multiplier 1): its rank is that of the sum of
  // the two arms' coupling columns, by an SVD here (the mirrored arms cancel in part at q = 0)
  Eigen::MatrixXd A(3, 6);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 6; ++c) A(r, c) = j["Ht_bm"][r][c].get<double>() + j["Ht_bm"][r][c + 6].get<double>();
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues();
  int rank = 0;
  for (int k = 0; k < sv.size(); ++k) rank += sv[k] > 1e-9 * sv[0] ? 1 : 0;
  EXPECT_EQ(j["arms"][0]["rns_block"]["angular"]["rank"], rank);
  EXPECT_EQ(j["arms"][0]["rns_block"]["angular"]["frozen"], false);
  const CmdResult t = run("inspect --model " + urdf);
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_THAT(t.out, HasSubstr("no RNS block: its joints mimic arm arm_a's and move with it"));
}

TEST(CliInspect, JsonHasTheDocumentedKeys) {
  const CmdResult r = run("inspect --model " + kModel + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"joints", "arms", "total_mass", "center_of_mass", "H_b", "H_bm", "H_m",
                        "Ht_b", "Ht_bm", "conventions"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["joints"].size(), 12u);
  EXPECT_EQ(j["arms"].size(), 2u);
  EXPECT_EQ(j["arms"][0]["joints"].size(), 6u);
  EXPECT_NEAR(j["total_mass"].get<double>(), 461.0, 1e-9);
  EXPECT_EQ(j["H_bm"].size(), 6u);
  EXPECT_EQ(j["H_bm"][0].size(), 12u);
  EXPECT_EQ(j["Ht_bm"].size(), 3u);
  EXPECT_THAT(j["conventions"].get<std::string>(), HasSubstr("base twist [v0; w0]"));
}

// inspect's end-effector quaternions follow the files' convention (docs/hdf5-layout.md: w >= 0):
// at a configuration where Eigen's quaternion of the arm_a_ee frame has w < 0, inspect gives the
// plan file's first row of /trajectory/end_effector_orientation (base at rest at identity there)
TEST(CliInspect, QuaternionsHaveWNonNegativeAndEqualThePlanFiles) {
  const std::string q0 = "-0.5,0.2,0.3,0.1,-0.2,0.3,0.1,0.2,0.4,0.1,-0.3,0.2";
  const std::string qf = "-0.3,0.1,0.5,0.2,-0.1,0.4,0.2,0.1,0.6,0.0,-0.2,0.3";
  const CmdResult r = run("inspect --model " + kModel + " --json --q=" + q0);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const std::string out = tmpDir() + "/quaternion_sign.h5";
  const CmdResult p = run("plan --model " + kModel + " --q0=" + q0 + " --qf=" + qf +
                          " --tf 2 --max-segments 1 --out " + out);
  ASSERT_TRUE(p.status == 0 || p.status == 3) << p.err;
  h5::File f = h5::File::openReadOnly(out);
  std::vector<std::size_t> dims;
  const std::vector<double> eeq = f.openGroup("trajectory").readDoubles("end_effector_orientation", &dims);
  ASSERT_EQ(dims.size(), 3u);
  ASSERT_EQ(dims[1], j["end_effectors"].size());
  ASSERT_EQ(dims[2], 4u);
  for (std::size_t e = 0; e < dims[1]; ++e) {
    const auto& q = j["end_effectors"][e]["quaternion"];
    EXPECT_GE(q[0].get<double>(), 0.0) << e;
    for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(q[k].get<double>(), eeq[4 * e + k], 1e-12) << e << " " << k;
  }
}

TEST(CliInspect, NegativeListsInBothSpellingsAgree) {
  const std::string q = "-0.5,0.2,0.1,0,0,0,0.3,-0.2,0,0,0,0";
  const CmdResult a = run("inspect --model " + kModel + " --json --q=" + q);
  const CmdResult b = run("inspect --model " + kModel + " --json --q " + q);
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(a.out)["q"][0].get<double>(), -0.5);
}

// a model with a mimic joint: inspect takes q as plan does, for every joint or for the joints that
// mimic none, and evaluates a follower off its leader with a warning (plan refuses it)
TEST(CliInspect, MimicJointsTakeTheIndependentJointsAndWarnOffTheirLeader) {
  const std::string model = test::sourcePath("tests/models/odd_two_arms.urdf");  // r_j4 = -0.5 r_j3 + 0.1
  const CmdResult six = run("inspect --model " + model + " --json --q 0,0,0.1,0,0,0.4");
  const CmdResult seven = run("inspect --model " + model + " --json --q 0,0,0.1,0,0,0.4,0");
  ASSERT_EQ(six.status, 0) << six.err;
  ASSERT_EQ(seven.status, 0) << seven.err;
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(six.out)["q"][6].get<double>(), -0.5 * 0.4 + 0.1);
  EXPECT_THAT(six.err, Not(HasSubstr("mimics")));
  EXPECT_THAT(seven.err, HasSubstr("--q: joint 'r_j4' = 0 but it mimics 'r_j3', which puts it at -0.1"));
  EXPECT_THAT(run("inspect --model " + model + " --q 0,0,0").err, HasSubstr("(or 6, one per joint that mimics none)"));
}

// --allow-reaction that cannot run says so on stderr (the plan's exit code and file as without it)
TEST(CliPlan, AFinishThatCannotRunIsWarnedAbout) {
  const std::string out = tmpDir() + "/frozen_finish.h5";
  // the default per-arm blocks of this model are both frozen (their couplings have full column rank)
  const CmdResult r = run("plan --model " + test::sourcePath("tests/models/odd_two_arms.urdf") +
                          " --q0 0,0,0,0,0,0 --qf 0.1,0.2,0.15,-0.1,0.1,0.1 --allow-reaction --out " + out);
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["stop_reason"], "empty_null_space");
  EXPECT_THAT(r.err, HasSubstr("warning: --allow-reaction: no finish after empty_null_space"));
}

// a plan stopped by a joint limit names the joint and its limit on stderr (and the option that
// steers the motion off the limits); it ends on the limit, so its end is a valid start
TEST(CliPlan, AStopAtAJointLimitNamesTheJointAndItsEndStartsTheNextPlan) {
  const std::string model = test::sourcePath("tests/models/odd_two_arms.urdf");
  const std::string out = tmpDir() + "/limit_stop.h5", next = tmpDir() + "/limit_next.h5";
  const CmdResult r = run("plan --model " + model + " --rns combined --q0=-2.5,0,0,0,0,0 --qf 0,0.2,0.15,-0.1,0.1,0.1 --out " + out);
  ASSERT_EQ(r.status, 3) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["stop_reason"], "joint_limit");
  EXPECT_THAT(r.err, HasSubstr("warning: the plan stopped at the upper limit of joint 'l_j3' (0.3 m) at t = "));
  EXPECT_THAT(r.err, HasSubstr("--limit-gain"));
  // the file's last sample: l_j3 on its limit (0.3 in the URDF), no joint beyond its limits
  h5::File f = h5::File::openReadOnly(out);
  std::vector<std::size_t> dims;
  const std::vector<double> q = f.openGroup("trajectory").readDoubles("joint_position", &dims);
  ASSERT_EQ(dims.size(), 2u);
  const std::vector<std::string> names = f.openGroup("model").readStrings("joint_names");
  const std::size_t n = dims[1], last = (dims[0] - 1) * n;
  const std::size_t j3 = static_cast<std::size_t>(std::find(names.begin(), names.end(), "l_j3") - names.begin());
  ASSERT_LT(j3, n);
  EXPECT_EQ(q[last + j3], 0.3);
  // its end as the next q0 (every joint: the follower where its leader puts it)
  std::string q0;
  for (std::size_t j = 0; j < n; ++j) q0 += (j ? "," : "") + exactNumberText(q[last + j]);
  const CmdResult again = run("plan --model " + model + " --rns combined --q0=" + q0 + " --qf " +
                              "0,0.2,0.15,-0.1,0.1,0.1 --limit-gain 10 --out " + next);
  EXPECT_NE(again.status, 2) << again.err;
}

TEST(CliPlan, AListEndingWithACommaIsRefused) {
  const std::string out = tmpDir() + "/comma.h5";
  expectRejected("plan --model " + kModel + " --q0 " + kQ0 + " --qf " + kQf + ", --out " + out,
                 "--qf: the list ends with a comma");
  EXPECT_FALSE(exists(out));
}

TEST(CliInspect, BadInputExitsTwoWithOneLine) {
  for (const std::string& args : std::vector<std::string>{
           "inspect --model /nonexistent.urdf", "inspect --model " + kModel + " --q 1,2",
        "inspect --model " + kModel + " --q 1,nan,0,0,0,0,0,0,0,0,0,0", "inspect", "inspect --bogus"}) {
    SCOPED_TRACE(args);
    const CmdResult r = run(args);
    EXPECT_EQ(r.status, 2);
    EXPECT_FALSE(r.err.empty());
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_THAT(run("inspect --model /nonexistent.urdf").err, HasSubstr("/nonexistent.urdf"));
  EXPECT_THAT(run("inspect --model " + kModel + " --q 1,2").err, HasSubstr("expected 12 joint values"));
}

TEST(CliPlan, WritesFileAndSummaryAndExitCodeSaysWhetherTheGoalWasReached) {
  const std::string out = tmpDir() + "/stalled.h5";
  const CmdResult r = run(planArgs(out, "--max-segments 3"));
  EXPECT_EQ(r.status, 3) << r.err;  // RNS does not reach this goal exactly
  ASSERT_TRUE(exists(out));
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["goal_reached"].get<bool>());
  EXPECT_THAT(j["stop_reason"].get<std::string>(), ::testing::AnyOf("stalled", "max_segments"));
  const std::string out2 = tmpDir() + "/reached.h5";
  const CmdResult r2 = run(planArgs(out2, "--rns none --goal-tol 1e-4"));
  EXPECT_EQ(r2.status, 0) << r2.err;
  EXPECT_TRUE(nlohmann::json::parse(r2.out)["goal_reached"].get<bool>());
}

// the damped projection (damped least squares, not exactly reactionless) is counted and warned
// about: with damping everywhere (threshold above every pose's sigma ratio) every right-hand side
// is damped and the base turns; by default (threshold 1e-6) none is and it does not
TEST(CliPlan, ADampedProjectionIsCountedAndWarnedAbout) {
  const std::string out = tmpDir() + "/damped.h5", plain = tmpDir() + "/undamped.h5";
  const CmdResult r = run(planArgs(out, "--max-segments 2 --damping-threshold 0.999 --singular-stop 0"));
  ASSERT_TRUE(r.status == 0 || r.status == 3) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["damped_rhs_evaluations"].get<long>(), j["rhs_evaluations"].get<long>());
  EXPECT_GT(j["max_attitude_deviation"].get<double>(), 1e-9);
  EXPECT_THAT(r.err, HasSubstr("warning: the projection was damped in "));
  const CmdResult d = run(planArgs(plain, "--max-segments 2"));
  const auto k = nlohmann::json::parse(d.out);
  EXPECT_EQ(k["damped_rhs_evaluations"].get<long>(), 0);
  EXPECT_LT(k["max_attitude_deviation"].get<double>(), 1e-9);
  EXPECT_THAT(d.err, Not(HasSubstr("damped")));
  // with the unprojected finish the warning quotes the reactionless part's counts, not the
  // finish's turn or the direct move's right-hand sides
  const std::string fin = tmpDir() + "/damped_finish.h5";
  const CmdResult f = run(planArgs(fin, "--max-segments 2 --damping-threshold 0.999 --singular-stop 0 --allow-reaction"));
  ASSERT_EQ(f.status, 0) << f.err;
  const auto a = nlohmann::json::parse(f.out);
  ASSERT_TRUE(a["reaction"]["finish"].get<bool>());
  const long damped = a["damped_rhs_evaluations"].get<long>();
  EXPECT_EQ(damped, j["damped_rhs_evaluations"].get<long>());  // the same reactionless part
  EXPECT_LT(damped, a["rhs_evaluations"].get<long>());         // the totals include the finish
  EXPECT_EQ(a["reaction"]["reactionless_max_attitude_deviation"].get<double>(),
            j["max_attitude_deviation"].get<double>());
  std::ostringstream said;
  said.precision(6);
  said << "damped in " << damped << " of " << damped << " right-hand sides";
  EXPECT_THAT(f.err, HasSubstr(said.str())) << f.err;
  EXPECT_THAT(f.err, HasSubstr("before the finish"));
}

// a shooting plan: its report in the summary and the file, and `simulate` follows its drive
TEST(CliPlan, ShootingReportsItsSolveAndSimulateFollowsItsDrive) {
  const std::string out = tmpDir() + "/shooting.h5", sim = tmpDir() + "/shooting_sim.h5";
  const CmdResult r = run(planArgs(out, "--method shooting --modes 1 --max-iterations 2"));
  EXPECT_EQ(r.status, 3) << r.err;  // this arbitrary goal is not reached in two iterations
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "shooting");
  EXPECT_EQ(j["stop_reason"], j["shooting"]["reason"]);
  EXPECT_LE(j["shooting"]["iterations"].get<int>(), 2);
  EXPECT_EQ(j["shooting"]["modes"].get<int>(), 1);
  EXPECT_EQ(j["shooting"]["residuals"].size(), j["shooting"]["accepted_iterations"].get<std::size_t>() + 1);
  EXPECT_LT(j["max_attitude_deviation"].get<double>(), 1e-11);
  h5::File f = h5::File::openReadOnly(out);
  EXPECT_EQ(f.readAttributeString("method"), "shooting");
  EXPECT_EQ(f.openGroup("shooting").readAttributeString("reason"), j["shooting"]["reason"].get<std::string>());
  // the torque-level simulation tracks the plan: feedforward of the same drive, end within 1e-5 of the plan's
  const CmdResult s = run("simulate --plan " + out + " --out " + sim + " --rtol 1e-12 --atol 1e-14");
  ASSERT_TRUE(s.status == 0 || s.status == 3) << s.err;
  const auto js = nlohmann::json::parse(s.out);
  EXPECT_LT(js["max_tracking_error"].get<double>(), 1e-6);
}

// --allow-reaction (alone: true): a shooting plan short of its goal is finished by an unprojected segment (exit
// 0, reached_with_reaction), its rotation reported beside the direct move's in the summary and the
// file, per-segment modes in both; simulate follows the finish (the base turns as the plan's)
TEST(CliPlan, AllowReactionFinishesReportsAndSimulateFollows) {
  const std::string out = tmpDir() + "/reaction.h5", sim = tmpDir() + "/reaction_sim.h5";
  const CmdResult r =
      run(planArgs(out, "--method shooting --modes 1 --max-iterations 2 --allow-reaction --finish optimal"));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["goal_reached"].get<bool>());
  EXPECT_EQ(j["stop_reason"], "reached_with_reaction");
  EXPECT_LE(j["goal_error"].get<double>(), 1e-8);
  EXPECT_TRUE(j["reaction"]["finish"].get<bool>());
  EXPECT_EQ(j["reaction"]["reactionless_stop_reason"], j["shooting"]["reason"]);
  EXPECT_EQ(j["segment_rns_modes"], nlohmann::json::array({"per-arm", "none"}));
  const double turned = j["reaction"]["reaction_rotation"].get<double>();
  const double direct = j["reaction"]["direct_move_rotation"].get<double>();
  EXPECT_GT(turned, 0.0);
  EXPECT_LT(turned, direct);
  EXPECT_FALSE(j["reaction"]["direct_move_turns_less"].get<bool>());
  EXPECT_EQ(j["reaction"]["finish_tf"].get<double>(), j["tf"].get<double>());  // an explicit tf: the plan's
  h5::File f = h5::File::openReadOnly(out);
  EXPECT_EQ(f.readAttributeString("stop_reason"), "reached_with_reaction");
  EXPECT_TRUE(f.readAttributeBool("reaction_finish"));
  EXPECT_EQ(f.readAttributeDouble("reaction_rotation"), turned);
  EXPECT_EQ(f.readAttributeDouble("direct_move_rotation"), direct);
  EXPECT_TRUE(f.openGroup("config").readAttributeBool("allow_reaction"));
  EXPECT_EQ(f.readStrings("segments/rns_mode"), (std::vector<std::string>{"per-arm", "none"}));
  // the finish's path (finish optimal): its report in both, its drive in the file
  EXPECT_EQ(j["reaction"]["finish_path"], "optimal");
  EXPECT_EQ(j["reaction"]["finish_modes"].get<int>(), 3);
  EXPECT_LT(j["reaction"]["finish_cost"].get<double>(), j["reaction"]["finish_cost_line"].get<double>());
  const h5::Group g = f.openGroup("reaction");
  EXPECT_EQ(g.readAttributeString("finish"), "optimal");
  EXPECT_EQ(g.readAttributeDouble("cost"), j["reaction"]["finish_cost"].get<double>());
  EXPECT_EQ(g.readAttributeInt("iterations"), j["reaction"]["finish_iterations"].get<int>());
  EXPECT_EQ(g.readAttributeDouble("tf"), j["reaction"]["finish_tf"].get<double>());
  std::vector<std::size_t> cdims;
  f.readDoubles("reaction/coefficients", &cdims);
  EXPECT_EQ(cdims, (std::vector<std::size_t>{5, 12}));
  const double planned_max = f.readAttributeDouble("max_attitude_deviation");
  // (PD gains: the finish's wrist motion makes the feedforward-only loop drift, allow_reaction_test)
  const CmdResult s = run("simulate --plan " + out + " --out " + sim + " --kp 100 --kd 20");
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_THAT(s.err, Not(HasSubstr("optimised finish")));  // gains given: no warning
  {  // feedforward only: warned, in one line naming the plan
    const std::string ff = tmpDir() + "/reaction_sim_ff.h5";
    const CmdResult w = run("simulate --plan " + out + " --out " + ff);
    EXPECT_THAT(w.err, HasSubstr("warning: " + out + ": the plan ends with an optimised finish"));
  }
  const auto js = nlohmann::json::parse(s.out);
  EXPECT_LT(js["max_tracking_error"].get<double>(), 1e-6);
  EXPECT_NEAR(js["max_attitude_deviation"].get<double>(), planned_max, 1e-6 * planned_max);
  // bad finish options: one line, exit 2, nothing written
  for (const char* bad : {"--finish curve", "--finish-modes 11", "--finish-modes -1", "--finish-bend-weight -1"}) {
    const std::string none = tmpDir() + "/reaction_bad.h5";
    expectRejected(planArgs(none, std::string("--allow-reaction ") + bad), "finish");
    EXPECT_FALSE(exists(none));
  }
  {  // tf auto: the finish timed on its own path (here the shooting's small residual: shorter than
     // the reactionless part's tf), in the summary and the file; simulate reads its length and
     // follows it (at the plan's tf its reference would end short of the goal at the plan's end: exit 3)
    const std::string ta = tmpDir() + "/reaction_auto.h5", tas = tmpDir() + "/reaction_auto_sim.h5";
    const CmdResult a = run("plan --model " + kModel + " --q0 " + kQ0 + " --qf " + kQf + " --tf auto --out " + ta +
                            " --method shooting --modes 1 --max-iterations 2 --allow-reaction --finish optimal");
    ASSERT_EQ(a.status, 0) << a.err;
    const auto ja = nlohmann::json::parse(a.out);
    const double finish_tf = ja["reaction"]["finish_tf"].get<double>();
    EXPECT_LT(finish_tf, 0.5 * ja["tf"].get<double>());
    EXPECT_LE(ja["max_velocity_limit_ratio"].get<double>(), 1.0);
    EXPECT_LE(ja["max_effort_limit_ratio"].get<double>(), 1.0);
    h5::File fa = h5::File::openReadOnly(ta);
    EXPECT_EQ(fa.openGroup("reaction").readAttributeDouble("tf"), finish_tf);
    const CmdResult sa = run("simulate --plan " + ta + " --out " + tas + " --kp 100 --kd 20");
    ASSERT_EQ(sa.status, 0) << sa.err;
    EXPECT_LT(nlohmann::json::parse(sa.out)["max_tracking_error"].get<double>(), 1e-6);
  }
  {  // the default finish is the straight line (replayed feedforward without a warning)
    const std::string dl = tmpDir() + "/reaction_default.h5", dls = tmpDir() + "/reaction_default_sim.h5";
    const CmdResult d = run(planArgs(dl, "--method shooting --modes 1 --max-iterations 2 --allow-reaction"));
    ASSERT_EQ(d.status, 0) << d.err;
    EXPECT_EQ(nlohmann::json::parse(d.out)["reaction"]["finish_path"], "line");
    const CmdResult ds = run("simulate --plan " + dl + " --out " + dls);
    EXPECT_EQ(ds.status, 0) << ds.err;
    EXPECT_THAT(ds.err, Not(HasSubstr("optimised finish")));
  }
  // without the option the same plan ends short (exit 3) and reports no reaction
  const std::string plain = tmpDir() + "/reaction_off.h5";
  const CmdResult p = run(planArgs(plain, "--method shooting --modes 1 --max-iterations 2"));
  EXPECT_EQ(p.status, 3) << p.err;
  EXPECT_FALSE(nlohmann::json::parse(p.out).contains("reaction"));
  EXPECT_FALSE(h5::File::openReadOnly(plain).hasAttribute("reaction_finish"));
  // Cartesian goals have no joint goal to complete: refused, nothing written
  const std::string ee = tmpDir() + "/reaction_ee.h5";
  expectRejected("plan --model " + kModel + " --q0 " + kQ0 +
                     " --method shooting --ee-goal arm_a_ee=0.70,1.30,-0.0176 --allow-reaction true --out " + ee,
                 "allow_reaction");
  EXPECT_FALSE(exists(ee));
}

// a Cartesian goal along the straight line (cartesian_path line, the default): reached by the
// line's goal event without shooting, its report in the summary and the file (the line's
// sigma_min(J P) per sample), and simulate (plan-ode: the line re-integrated from /config) ends
// within 1e-8 of the plan
TEST(CliPlan, CartesianLineReportsItsSegmentAndSimulateFollowsIt) {
  const std::string out = tmpDir() + "/line.h5", sim = tmpDir() + "/line_sim.h5";
  const CmdResult r = run("plan --model " + test::sourcePath("models/kuka7_base.urdf") +
                          " --q0=0.2,0.4,-0.2,-0.8,0.1,0.5,0.0 --tf 5 --method shooting"
                          " --ee-goal tool0=0.7771467135033356,0.5319129503793321,1.174383995672233 --out " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["shooting"]["line_segments"], 1);
  EXPECT_EQ(j["shooting"]["line"]["reason"], "goal_reached");
  EXPECT_EQ(j["shooting"]["iterations"], 0);
  EXPECT_LE(j["ee_goal_error"].get<double>(), 1e-6);
  h5::File f = h5::File::openReadOnly(out);
  EXPECT_EQ(f.openGroup("config").readAttributeString("cartesian_path"), "line");
  EXPECT_EQ(f.openGroup("shooting").readAttributeString("line_reason"), "goal_reached");
  const std::vector<double> sigma = f.readDoubles("trajectory/line_min_singular_value");
  EXPECT_EQ(sigma.size(), f.readDoubles("trajectory/time").size());
  EXPECT_NEAR(*std::min_element(sigma.begin(), sigma.end()),
              j["shooting"]["line"]["min_singular_value"].get<double>(), 1e-15);
  const CmdResult s = run("simulate --plan " + out + " --out " + sim);
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_LE(nlohmann::json::parse(s.out)["goal_error"].get<double>(), 1e-8);
}

// a converged shooting plan (goal_tol 1e-8; the README's Cartesian example at tf 20 s, the
// straight line then the shooting) simulated with the default options: rtol auto is then 1e-12
// and atol auto 1e-14, tight enough for the torque-level run to end within 1e-8 of the plan's end
// (exit 0; measured 6.9e-11 Adams, 9.4e-11 BDF, 1.1e-10 IDA; with atol 1e-12 IDA ended 8.6e-9
// off, docs/shooting.md); an RNS plan (goal_tol 1e-6) keeps 1e-10 and 1e-12, and a given atol is
// kept. Files record the tolerances used
TEST(CliSimulate, RtolAutoFollowsThePlansGoalTolerance) {
  const std::string out = tmpDir() + "/shot_reached.h5", sim = tmpDir() + "/shot_reached_sim.h5";
  const CmdResult r = run("plan --model " + kModel + " --q0 " + kQ0 +
                          " --method shooting --ee-goal arm_a_ee=0.70,1.30,-0.0176 --ee-goal arm_b_ee=-0.70,-1.30,-0.0176"
                          " --tf 20 --out " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(nlohmann::json::parse(r.out)["shooting"]["line_segments"].get<int>(), 1) << r.out;
  for (const char* integrator : {"auto", "bdf", "ida"}) {
    const CmdResult s = run("simulate --force --plan " + out + " --out " + sim + " --integrator " + integrator);
    EXPECT_EQ(s.status, 0) << integrator << ": " << s.out << s.err;
    EXPECT_LE(nlohmann::json::parse(s.out)["goal_error"].get<double>(), 1e-9) << integrator;
    const h5::File f = h5::File::openReadOnly(sim);
    const h5::Group c = f.openGroup("config");
    EXPECT_EQ(c.readAttributeDouble("rtol"), 1e-12) << integrator;
    EXPECT_EQ(c.readAttributeDouble("atol"), 1e-14) << integrator;
  }
  const std::string rns = tmpDir() + "/rns_for_rtol.h5", rns_sim = tmpDir() + "/rns_for_rtol_sim.h5";
  ASSERT_EQ(run(planArgs(rns, "--max-segments 1")).status, 3);
  ASSERT_TRUE(run("simulate --plan " + rns + " --out " + rns_sim).status != 2);
  EXPECT_EQ(h5::File::openReadOnly(rns_sim).openGroup("config").readAttributeDouble("rtol"), 1e-10);
  EXPECT_EQ(h5::File::openReadOnly(rns_sim).openGroup("config").readAttributeDouble("atol"), 1e-12);
  ASSERT_TRUE(run("simulate --force --plan " + out + " --out " + sim + " --atol 1e-13").status != 2);
  EXPECT_EQ(h5::File::openReadOnly(sim).openGroup("config").readAttributeDouble("atol"), 1e-13);
}

TEST(CliPlan, FileFollowsLayoutVersionOne) {
  const std::string out = tmpDir() + "/layout.h5";
  ASSERT_EQ(run(planArgs(out, "--max-segments 2 --sample-dt 0.1")).status, 3);
  h5::File f = h5::File::openReadOnly(out);
  EXPECT_EQ(f.readAttributeString("format"), "rnsim.trajectory");
  EXPECT_EQ(f.readAttributeInt("format_version"), 1);
  for (const char* a : {"goal_reached", "stop_reason", "goal_error", "segments", "max_attitude_deviation",
                        "max_base_displacement", "max_angular_momentum", "rhs_evaluations",
                        "wall_seconds", "software_version", "git_revision"})
    EXPECT_TRUE(f.hasAttribute(a)) << a;
  EXPECT_THAT(f.readString("model/urdf"), HasSubstr("<robot"));
  EXPECT_EQ(f.readStrings("model/joint_names").size(), 12u);
  EXPECT_TRUE(f.openGroup("config").hasAttribute("tf"));
  std::vector<std::size_t> dims;
  const std::vector<double> time = f.readDoubles("trajectory/time", &dims);
  const std::size_t T = dims[0];
  ASSERT_GT(T, 20u);
  // sampled every 0.1 s plus every event
  EXPECT_NEAR(time[1] - time[0], 0.1, 1e-12);
  const std::pair<const char*, std::vector<std::size_t>> shapes[] = {
      {"joint_position", {T, 12}}, {"joint_velocity", {T, 12}}, {"base_position", {T, 3}},
      {"base_orientation", {T, 4}}, {"base_linear_velocity", {T, 3}}, {"base_angular_velocity", {T, 3}},
      {"linear_momentum", {T, 3}}, {"angular_momentum", {T, 3}}, {"end_effector_position", {T, 2, 3}},
      {"end_effector_orientation", {T, 2, 4}},
      {"coupling_min_singular_value", {T}}, {"attitude_deviation", {T}}, {"base_displacement", {T}}};
  h5::Group traj = f.openGroup("trajectory");
  for (const auto& [name, shape] : shapes) {
    SCOPED_TRACE(name);
    const std::vector<double> v = traj.readDoubles(name, &dims);
    EXPECT_EQ(dims, shape);
    for (double x : v) ASSERT_TRUE(std::isfinite(x));
    EXPECT_FALSE(traj.openDataset(name).units().empty());
  }
  h5::Group seg = f.openGroup("segments");
  for (const char* name : {"start_time", "end_time", "start_joint_position", "goal_joint_position",
                           "end_joint_position", "steps", "rhs_evaluations", "jacobian_evaluations",
                           "error_test_failures", "nonlinear_convergence_failures"})
    EXPECT_TRUE(seg.exists(name)) << name;
}

TEST(CliPlan, BadInputExitsTwoAndWritesNothing) {
  const std::string out = tmpDir() + "/never.h5";
  const std::string yaml_bad_key = tmpDir() + "/bad_key.yaml";
  std::ofstream(yaml_bad_key) << "tf: 3\nmax_segmnets: 4\n";
  const std::string yaml_dash_key = tmpDir() + "/dash_key.yaml", yaml_far_key = tmpDir() + "/far_key.yaml";
  std::ofstream(yaml_dash_key) << "tf: 3\nmax-segments: 4\n";
  std::ofstream(yaml_far_key) << "tf: 3\nmaximum_segs: 4\n";
  const std::string yaml_bad_value = tmpDir() + "/bad_value.yaml";
  std::ofstream(yaml_bad_value) << "tf: fast\n";
  // a one-element list is not the value, for an option (tf, rns, force) or a path (out)
  const std::string yaml_list_tf = tmpDir() + "/list_tf.yaml", yaml_list_rns = tmpDir() + "/list_rns.yaml";
  const std::string yaml_list_force = tmpDir() + "/list_force.yaml", yaml_list_out = tmpDir() + "/list_out.yaml";
  std::ofstream(yaml_list_tf) << "tf: [5]\n";
  std::ofstream(yaml_list_rns) << "rns: [combined]\n";
  std::ofstream(yaml_list_force) << "force: [true]\n";
  std::ofstream(yaml_list_out) << "out: [x.h5]\n";
  const std::string yaml_twice = tmpDir() + "/twice.yaml", yaml_goal_twice = tmpDir() + "/goal_twice.yaml";
  std::ofstream(yaml_twice) << "rns: combined\ntf: 3\nrns: per-arm\n";  // yaml-cpp keeps both; one wins
  std::ofstream(yaml_goal_twice) << "ee_goal: {arm_a_ee: [0.7, 1.3, 0], arm_a_ee: [0.7, 1.2, 0]}\n";
  const std::string q11 = "0,0,0,0,0,0,0,0,0,0,0";
  const std::string base = "plan --model " + kModel + " --out " + out;
  struct Bad {
    std::string args, message;
  };
  const Bad cases[] = {
      {base + " --q0 " + q11 + " --qf " + kQf, "q0: expected 12 joint values"},
      {base + " --q0 " + kQ0 + " --qf " + q11 + ",0,0", "qf: expected 12 joint values"},
      {base + " --q0 0,nan,0,0,0,0,0,0,0,0,0,0 --qf " + kQf, "--q0: 'nan' is not a finite number"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --tf 0", "tf: must be in [1e-6, 1e9] s"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --tf -1", "tf: must be in [1e-6, 1e9] s"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --tf 1e-305", "tf: must be in [1e-6, 1e9] s"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --tf 1e308", "tf: must be in [1e-6, 1e9] s"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --sample-dt 1e-6", "sample_dt: the run could write 2e+08 samples"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --tf 1e6", "above max_samples 1000000"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --integrator rk4 --dt 50", "dt: 50 s is longer than the segment (tf 10 s)"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --integrator rk4 --dt 1e-9", "fixed steps"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --max-steps 1e19", "--max-steps: 1e19 is out of range (must be >= 1, at most 9e15)"},
      {"plan --model " + kModel + " --out " + tmpDir() + " --q0 " + kQ0 + " --qf " + kQf, "is a directory"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --rns sideways", "'sideways' is not one of per-arm, combined, none"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --coupling linear", "'linear' is not one of angular, full"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --method newton", "'newton' is not one of rns, shooting"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --method shooting --modes -1", "--modes: must be in [0, 20]"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --method shooting --max-iterations 0", "--max-iterations: must be >= 1"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --method shooting --goal-tol nan", "--goal-tol"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --method shooting --goal-tol 1e-11",
       "goal_tol: 1e-11 rad is below 1e-10, what the shooting's integrations (rtol 1e-12) can confirm"},
      {base + " --q0 " + kQ0 + " --method shooting --ee-goal arm_a_ee=1,2,3 --ee-tol 1e-12", "ee_tol: 1e-12 is below 1e-10"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --method shooting --segments 0", "--segments: must be in [1, 20]"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --method shooting --segments 21", "--segments: must be in [1, 20]"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --method shooting --segments 1.5", "--segments"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --segments 2", "shooting_segments: 2 shooting segments need method shooting"},
      {base + " --q0 " + kQ0 + " --method shooting --segments 2 --ee-goal arm_a_ee=1,2,3", "shooting_segments: 2 segments need a joint goal"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --method shooting --shooting-start middle", "'middle' is not one of direct, rns"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --shooting-start rns", "shooting_start: rns applies to method shooting"},
      {base + " --q0 " + kQ0 + " --method shooting --shooting-start rns --ee-goal arm_a_ee=1,2,3", "shooting_start: rns needs a joint goal"},
      {base + " --q0 " + kQ0 + " --method shooting --ee-goal hand=1,2,3", "ee_goal: 'hand' is not an end effector"},
      {base + " --q0 " + kQ0 + " --method shooting --ee-goal arm_a_ee=1,nan,3", "ee-goal"},
      {base + " --q0 " + kQ0 + " --method shooting --ee-goal arm_a_ee=1,2,3,1,1,0,0",
       "--ee-goal: end effector 'arm_a_ee': the orientation w,x,y,z has norm 1.4142135623730951 (|norm - 1| = 0.414214 > "
       "1e-06): not a unit quaternion"},
      {base + " --q0 " + kQ0 + " --method shooting --ee-goal arm_a_ee=1,2,3,0,0,0,1.001",
       "--ee-goal: end effector 'arm_a_ee': the orientation w,x,y,z has norm 1.001 (|norm - 1| = 0.001 > 1e-06): not a "
       "unit quaternion"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --base-quaternion 0.999,0,0,0",
       "base_quaternion: w,x,y,z has norm 0.999 (|norm - 1| = 0.001 > 1e-06): not a unit quaternion"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --base-quaternion 1,0,0,nan", "--base-quaternion: 'nan' is not a finite number"},
      {base + " --q0 " + kQ0 + " --method rns --ee-goal arm_a_ee=1,2,3", "Cartesian goals need method shooting"},
      {base + " --q0 " + kQ0 + " --method shooting --ee-goal arm_a_ee=1,2,3 --cartesian-path curved",
       "'curved' is not one of line, free"},
      {base + " --q0 " + kQ0 + " --method shooting --ee-goal arm_a_ee=1,2,3 --line-damping -1", "--line-damping"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --integrator rk45", "rk45"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --integrator ida", "integrator: ida integrates the DAE form of `rnsim simulate` only"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --rtol -1", "rtol"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --nonlinear-convergence-coef -1", "--nonlinear-convergence-coef"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --max-order 13", "--max-order: must be in [0, 12] for adams"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --initial-step -1", "--initial-step"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --tf 2 --initial-step 1", "initial_step: 1 s is not below half the segment length tf (2 s)"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --max-segments 0", "--max-segments: must be >= 1"},
      {base + " --q0 " + kQ0 + " --qf 9,0,0,0,0,0,0,0,0,0,0,0", "qf: joint 'arm_a_joint1' = 9 rad is outside its limits"},
      // one rounding above the limit pi: both printed so that they differ (the next double up
      // from 3.141592653589793 is 3.1415926535897936)
      {base + " --qf " + kQf + " --q0=3.1415926535897936" + kQ0.substr(1),
       "q0: joint 'arm_a_joint1' = 3.1415926535897936 rad is outside its limits [-3.141592653589793, 3.141592653589793] rad"},
      {"plan --model /nonexistent.urdf --out " + out + " --q0 " + kQ0 + " --qf " + kQf, "/nonexistent.urdf: cannot open"},
      {"plan --model " + kModel + " --out /nonexistent/dir/x.h5 --q0 " + kQ0 + " --qf " + kQf, "does not exist"},
      {base + " --qf " + kQf, "--q0: required"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --frobnicate 3", "frobnicate"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --config " + yaml_bad_key,
       "bad_key.yaml: unknown key 'max_segmnets' (did you mean 'max_segments'?)"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --config " + yaml_dash_key,
       "dash_key.yaml: unknown key 'max-segments' (YAML keys use underscores: 'max_segments')"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --config " + yaml_far_key, "far_key.yaml: unknown key 'maximum_segs'\n"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --config " + yaml_bad_value, "bad_value.yaml: key 'tf': 'fast' is not a number"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --config " + yaml_twice, "twice.yaml: key 'rns' is given twice"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --config " + yaml_list_tf, "list_tf.yaml: key 'tf': expected one value, got a list"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --config " + yaml_list_rns, "list_rns.yaml: key 'rns': expected one value, got a list"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --config " + yaml_list_force, "list_force.yaml: key 'force': expected one value, got a list"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --config " + yaml_list_out, "list_out.yaml: key 'out': expected one value, got a list"},
      {base + " --q0 " + kQ0 + " --config " + yaml_goal_twice, "goal_twice.yaml: key 'ee_goal': 'arm_a_ee' is given twice"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --config /nonexistent.yaml", "/nonexistent.yaml: cannot read"},
      // which joints move and how fast
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --arm x=arm_a_joint1,nosuch", "arms: 'x': no moving joint 'nosuch' in"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --arm x=arm_a_joint1 --arm y=arm_a_joint1",
       "arms: 'y': joint 'arm_a_joint1' is also in arm 'x'"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --arm x=arm_b_joint2..arm_a_joint6", "is not on the path from the base"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --arm arm_a_joint1", "--arm: 'arm_a_joint1' is not NAME=joint"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --lock nosuch=0", "locked joint 'nosuch': no such joint"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --lock arm_a_joint1=9", "locked joint 'arm_a_joint1': value 9 is outside its limits"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --lock arm_a_joint1=nan", "--lock: joint 'arm_a_joint1': 'nan' is not a finite number"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --lock arm_a_joint1", "--lock: 'arm_a_joint1' is not JOINT=VALUE"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --tf soon", "--tf: 'soon' is not a number or auto"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --limit-gain -1", "--limit-gain: must be a finite number >= 0"},
      {base + " --q0 " + kQ0 + " --qf " + kQf + " --limit-band 0", "--limit-band: must be in (0, 1]"},
  };
  for (const Bad& c : cases) {
    SCOPED_TRACE(c.args);
    const CmdResult r = expectRejected(c.args, c.message);
    EXPECT_TRUE(r.out.empty());
    EXPECT_FALSE(exists(out));
  }
  // and no temporary file is left in the directory
  EXPECT_EQ(system(("ls " + tmpDir() + " | grep -q part").c_str()) == 0, false);
}

// the attitude-deviation and displacement series against the written base pose, recomputed here
// with quaternion algebra (angle of conj(q_0) q), and against the summary's maxima
void expectBaseDeviationSeries(const std::string& path) {
  h5::File f = h5::File::openReadOnly(path);
  h5::Group traj = f.openGroup("trajectory");
  std::vector<std::size_t> dims;
  const std::vector<double> q = traj.readDoubles("base_orientation", &dims);
  const std::size_t T = dims[0];
  const std::vector<double> r = traj.readDoubles("base_position");
  const std::vector<double> att = traj.readDoubles("attitude_deviation", &dims);
  ASSERT_EQ(dims, (std::vector<std::size_t>{T}));
  const std::vector<double> disp = traj.readDoubles("base_displacement");
  EXPECT_EQ(traj.openDataset("attitude_deviation").units(), "rad");
  EXPECT_EQ(traj.openDataset("base_displacement").units(), "m");
  double max_att = 0.0, max_disp = 0.0;
  for (std::size_t i = 0; i < T; ++i) {
    const double* a = &q[0];
    const double* b = &q[4 * i];
    // w and vector part of conj(a) * b
    const double w = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    const double vx = a[0] * b[1] - b[0] * a[1] - (a[2] * b[3] - a[3] * b[2]);
    const double vy = a[0] * b[2] - b[0] * a[2] - (a[3] * b[1] - a[1] * b[3]);
    const double vz = a[0] * b[3] - b[0] * a[3] - (a[1] * b[2] - a[2] * b[1]);
    const double angle = 2.0 * std::atan2(std::sqrt(vx * vx + vy * vy + vz * vz), std::abs(w));
    EXPECT_NEAR(att[i], angle, 1e-12) << i;
    const double d = std::hypot(r[3 * i] - r[0], r[3 * i + 1] - r[1], r[3 * i + 2] - r[2]);
    EXPECT_NEAR(disp[i], d, 1e-12) << i;
    max_att = std::max(max_att, att[i]);
    max_disp = std::max(max_disp, disp[i]);
  }
  EXPECT_NEAR(max_att, f.readAttributeDouble("max_attitude_deviation"), 1e-12);
  EXPECT_NEAR(max_disp, f.readAttributeDouble("max_base_displacement"), 1e-12);
}

// what CLI11 itself refuses comes out as every other bad input does: "rnsim: error: --option:
// problem", one line, exit 2 (README, docs/cli.md)
TEST(Cli, ParseErrorsFollowTheErrorLineFormat) {
  const std::string sweep = "sweep " + tmpDir() + "/never.yaml --out " + tmpDir() + "/never.h5";
  expectRejected(sweep + " --threads abc", "rnsim: error: --threads: 'abc' is not an integer");
  expectRejected(sweep + " --snapshot-seconds x1", "rnsim: error: --snapshot-seconds: 'x1' is not a number");
  // a space-separated list: the stray values in the order given
  const CmdResult r = expectRejected("plan --model " + kModel + " --q0 -0.5 0.2 0.3,0.1 --qf " + kQf + " --out " +
                                         tmpDir() + "/never.h5",
                                     "rnsim: error: unexpected arguments '0.2 0.3,0.1' to rnsim plan (a list is one argument");
  EXPECT_EQ(r.err.rfind("rnsim: error: ", 0), 0u) << r.err;
  // an option given twice (or more): named, in words
  const std::string plan = "plan --model " + kModel + " --qf " + kQf + " --out " + tmpDir() + "/never.h5 --q0 " + kQ0;
  expectRejected(plan + " --q0 " + kQ0, "rnsim: error: --q0 given twice (each option once)\n");
  expectRejected(plan + " --q0 " + kQ0 + " --q0=" + kQ0, "rnsim: error: --q0 given 3 times (each option once)\n");
  expectRejected(sweep + " --threads 1 --threads 2", "rnsim: error: --threads given twice (each option once)\n");
  expectRejected("inspect", "rnsim: error: --model: required");
  expectRejected("sweep", "rnsim: error: FILE: required: the YAML file of rnsim sweep");
  const CmdResult c = expectRejected("compose a.yaml b.yaml", "rnsim: error: unexpected argument 'b.yaml' to rnsim compose");
  EXPECT_THAT(c.err, Not(HasSubstr("a list is one argument")));
  EXPECT_FALSE(exists(tmpDir() + "/never.h5"));
}

// no command at all: the usage, as --help prints it, with the status of bad input
TEST(Cli, NoArgumentsPrintsTheUsage) {
  const CmdResult none = run(""), help = run("--help");
  EXPECT_EQ(none.status, 2);
  ASSERT_EQ(help.status, 0);
  EXPECT_THAT(help.out, HasSubstr("plan"));
  EXPECT_EQ(none.err, help.out);
}

TEST(CliPlan, AttitudeDeviationAndDisplacementSeriesFollowTheBasePose) {
  // without projection the base turns and moves: the series have something to show
  const std::string out = tmpDir() + "/deviation.h5";
  ASSERT_EQ(run(planArgs(out, "--rns none --max-segments 1 --sample-dt 0.1")).status, 0);
  expectBaseDeviationSeries(out);
  h5::File f = h5::File::openReadOnly(out);
  EXPECT_GT(f.readAttributeDouble("max_attitude_deviation"), 1e-4);  // 4.6e-4 rad for this small move
}

// a quaternion copied at 8 digits (|norm - 1| = 1.7e-9) is accepted and normalised: the plan
// starts from q / |q| (unit to rounding) and equals the plan given q / |q| in 17 digits; for the
// base (rns) and an end effector's goal (shooting)
TEST(CliPlan, AQuaternionWithinTheToleranceIsNormalised) {
  const double h = 0.70710678, n = std::sqrt(2.0 * h * h);
  ASSERT_GT(std::abs(n - 1.0), 1.5e-9);  // beyond the old tolerances (1e-12 base, 1e-9 ee_goal)
  std::ostringstream unit;
  unit << std::setprecision(17) << h / n << "," << h / n;
  auto rows = [](const std::string& path, const char* name) {
    return h5::File::openReadOnly(path).openGroup("trajectory").readDoubles(name);
  };
  auto expectSame = [&](const std::string& a, const std::string& b) {
    for (const char* name : {"base_orientation", "base_position", "joint_position"}) {
      const std::vector<double> x = rows(a, name), y = rows(b, name);
      ASSERT_EQ(x.size(), y.size()) << name;
      for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(x[i], y[i], 1e-14) << name << " " << i;
    }
    const std::vector<double> q = rows(a, "base_orientation");
    EXPECT_NEAR(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]), 1.0, 1e-15);
  };
  const std::string b8 = tmpDir() + "/q8.h5", b17 = tmpDir() + "/q17.h5";
  const std::string rns = "--rns none --max-segments 1 --sample-dt 0.5 --base-quaternion ";
  ASSERT_EQ(run(planArgs(b8, rns + "0.70710678,0.70710678,0,0")).status, 0);
  ASSERT_EQ(run(planArgs(b17, rns + unit.str() + ",0,0")).status, 0);
  expectSame(b8, b17);
  const std::string e8 = tmpDir() + "/e8.h5", e17 = tmpDir() + "/e17.h5";
  const std::string shoot = "plan --model " + kModel + " --q0 " + kQ0 +
                            " --tf 2 --method shooting --modes 1 --max-iterations 1 --ee-goal arm_a_ee=0.5,0.5,0.5,";
  const CmdResult r8 = run(shoot + "0.70710678,0,0.70710678,0 --out " + e8);
  ASSERT_TRUE(exists(e8)) << r8.err;
  const CmdResult r17 = run(shoot + unit.str().replace(unit.str().find(','), 1, ",0,") + ",0 --out " + e17);
  ASSERT_TRUE(exists(e17)) << r17.err;
  EXPECT_EQ(r8.status, r17.status);
  expectSame(e8, e17);
}

TEST(CliPlan, ConfigFileWithCommandLineOverride) {
  const std::string yaml = tmpDir() + "/run.yaml";
  const std::string out = tmpDir() + "/from_yaml.h5";
  std::ofstream(yaml) << "model: " << kModel << "\nq0: [" << kQ0 << "]\nqf: [" << kQf
                      << "]\ntf: 3\nmax_segments: 1\nout: " << out << "\nrns: per-arm\n"
                      << "nonlinear_convergence_coef: 0.1\nmax_order: 7\n";
  const CmdResult r = run("plan --config " + yaml + " --tf 2.5");
  ASSERT_EQ(r.status, 3) << r.err;
  h5::File f = h5::File::openReadOnly(out);
  EXPECT_DOUBLE_EQ(f.openGroup("config").readAttributeDouble("tf"), 2.5);  // the command line wins
  EXPECT_EQ(f.openGroup("config").readAttributeInt("max_segments"), 1);   // the file's value
  EXPECT_EQ(f.openGroup("config").readAttributeDouble("nonlinear_convergence_coef"), 0.1);
  EXPECT_EQ(f.openGroup("config").readAttributeInt("max_order"), 7);
  const std::vector<double> t = f.readDoubles("trajectory/time");
  EXPECT_DOUBLE_EQ(t.back(), 2.5);
}

TEST(CliPlan, EveryIntegratorRuns) {
  for (const std::string m : {"adams", "bdf", "rk4", "euler"}) {
    SCOPED_TRACE(m);
    const std::string out = tmpDir() + "/int_" + m + ".h5";
    const CmdResult r = run(planArgs(out, "--max-segments 1 --integrator " + m + " --dt 0.01"));
    EXPECT_EQ(r.status, 3) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_LT(j["max_attitude_deviation"].get<double>(), 1e-14);
  }
  const std::string out = tmpDir() + "/int_klu.h5";
  const CmdResult r = run(planArgs(out, "--max-segments 1 --integrator bdf --linear-solver klu"));
  EXPECT_EQ(r.status, 3) << r.err;
}

}  // namespace
}  // namespace rnsim

namespace rnsim {
namespace {

TEST(CliSimulate, RunsAPlanAndWritesTorquesAndTrackingError) {
  const std::string plan = tmpDir() + "/for_sim.h5";
  ASSERT_EQ(run(planArgs(plan, "--max-segments 1 --sample-dt 0.02")).status, 3);
  const std::string out = tmpDir() + "/sim.h5";
  const CmdResult r = run("simulate --plan " + plan + " --out " + out + " --kp 100 --kd 20");
  ASSERT_EQ(r.status, 0) << r.err;  // tracks the plan's end point within its goal_tol
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_LT(j["max_tracking_error"].get<double>(), 1e-6);
  h5::File f = h5::File::openReadOnly(out);
  EXPECT_EQ(f.readAttributeString("format"), "rnsim.trajectory");
  std::vector<std::size_t> dims;
  f.readDoubles("trajectory/joint_torque", &dims);
  EXPECT_EQ(dims, (std::vector<std::size_t>{dims[0], 12}));
  EXPECT_EQ(f.openGroup("trajectory").openDataset("joint_torque").units(), "N m");
  f.readDoubles("trajectory/tracking_error", &dims);
  EXPECT_EQ(dims[1], 12u);
  EXPECT_DOUBLE_EQ(f.openGroup("config").readAttributeDouble("kp"), 100.0);
  expectBaseDeviationSeries(out);
}

TEST(CliSimulate, AutomaticIntegratorIsAdamsForFeedforwardAndBdfWithGains) {
  const std::string plan = tmpDir() + "/for_sim_auto.h5";
  ASSERT_EQ(run(planArgs(plan, "--max-segments 1 --sample-dt 0.05")).status, 3);
  struct Case {
    std::string extra, integrator, nonlinear;
    bool projection;
  };
  const Case cases[] = {
      {"", "adams", "fixedpoint", false},  // PECE-like coefficient 1 (below)
      {"--integrator auto", "adams", "fixedpoint", false},
      {"--kp 100 --kd 20", "bdf", "newton", true},
      {"--kd 5", "bdf", "newton", true},
      {"--integrator bdf", "bdf", "newton", true},
      {"--kp 100 --integrator adams", "adams", "fixedpoint", false},
      {"--integrator ida", "ida", "newton", false},  // the DAE form: no projection to make
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.extra);
    const std::string out = tmpDir() + "/sim_auto.h5";
    const CmdResult r = run("simulate --plan " + plan + " --out " + out + " " + c.extra);
    ASSERT_TRUE(r.status == 0 || r.status == 3) << r.err;
    h5::File f = h5::File::openReadOnly(out);
    h5::Group g = f.openGroup("config");
    EXPECT_EQ(g.readAttributeString("integrator"), c.integrator);
    EXPECT_EQ(g.readAttributeString("nonlinear_solver"), c.nonlinear);
    EXPECT_EQ(g.readAttributeBool("projection"), c.projection);
    // automatic nonlinear convergence coefficient: 1 for Adams / fixed point, IDA's 0.33, CVODE's
    // 0.1 else
    EXPECT_EQ(g.readAttributeDouble("nonlinear_convergence_coef"),
              c.integrator == "adams" ? 1.0 : (c.integrator == "ida" ? 0.33 : 0.1));
    EXPECT_EQ(g.readAttributeBool("momentum_constraint"), c.integrator == "ida");
    std::remove(out.c_str());
  }
}

TEST(CliSimulate, SolverFailureExitsOneWithOneLineAndWritesNothing) {
  const std::string plan = tmpDir() + "/for_sim_fail.h5";
  ASSERT_EQ(run(planArgs(plan, "--max-segments 1")).status, 3);
  const std::string out = tmpDir() + "/sim_fail.h5";
  for (const std::string m : {"bdf", "ida"}) {
    SCOPED_TRACE(m);
    const CmdResult r = run("simulate --plan " + plan + " --out " + out + " --integrator " + m + " --max-steps 3");
    EXPECT_EQ(r.status, 1);
    EXPECT_THAT(r.err, HasSubstr("rnsim: numerical failure: "));
    EXPECT_THAT(r.err, HasSubstr("TOO_MUCH_WORK"));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(exists(out));
  }
}

// extreme gains (kp 1e8 without damping: an oscillation of ~1e4 rad/s to resolve over the whole
// plan) crawl for many minutes; the wall-clock budget ends such a run as a numerical failure
// naming the time it reached, one line, nothing written (no temporary file either), soon after
// the budget; the plan takes the same option
TEST(CliSimulate, AWallClockBudgetEndsACrawlingSimulation) {
  const std::string plan = tmpDir() + "/for_sim_budget.h5";
  ASSERT_EQ(run(planArgs(plan, "--max-segments 1")).status, 3);
  const std::string out = tmpDir() + "/budget/sim.h5";
  ASSERT_EQ(system(("mkdir -p " + tmpDir() + "/budget").c_str()), 0);
  const auto start = std::chrono::steady_clock::now();
  const CmdResult r = run("simulate --plan " + plan + " --out " + out + " --kp 1e8 --max-wall-seconds 1");
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("rnsim: numerical failure: max_wall_seconds: the run's wall-clock budget of 1 s ran out at t = "));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_LT(took, 30.0);
  EXPECT_FALSE(exists(out));
  EXPECT_EQ(system(("test -z \"$(ls -A " + tmpDir() + "/budget)\"").c_str()), 0) << "a file was left behind";
  const CmdResult p = run(planArgs(tmpDir() + "/budget/plan.h5", "--max-wall-seconds 1e-9"));
  EXPECT_EQ(p.status, 1) << p.err;
  EXPECT_THAT(p.err, HasSubstr("wall-clock budget of 1e-09 s ran out at t = "));
  EXPECT_EQ(system(("test -z \"$(ls -A " + tmpDir() + "/budget)\"").c_str()), 0) << "a file was left behind";
}

// the budget ends a shooting plan as it ends the RNS plans (docs/cli.md: a numerical failure
// naming the time, exit 1, nothing written), not as a stalled solve: a far goal whose solve takes
// many iterations, with a budget of a small part of it
TEST(CliPlan, AWallClockBudgetEndsAShootingSolve) {
  const std::string dir = tmpDir() + "/budget_shoot";
  ASSERT_EQ(system(("mkdir -p " + dir).c_str()), 0);
  const std::string args = "plan --model " + kModel + " --q0 " + kQ0 +
                           " --qf 0.5,0.8,1,0.7,0.2,0.9,0.5,0.8,1,0.7,0.2,0.9 --tf 2 --method shooting"
                           " --max-iterations 1000 --out " + dir + "/p.h5 ";
  for (const char* budget : {"0.02", "1e-09"}) {
    const CmdResult r = run(args + "--max-wall-seconds " + budget);
    EXPECT_EQ(r.status, 1) << budget << ": " << r.out << r.err;
    EXPECT_THAT(r.err, HasSubstr(std::string("rnsim: numerical failure: max_wall_seconds: the run's wall-clock budget of ") +
                                 budget + " s ran out at "));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(system(("test -z \"$(ls -A " + dir + ")\"").c_str()), 0) << "a file was left behind";
  }
}

// an input path that is not a regular file is refused before it is opened: a FIFO would block
// the open until a writer came (a hang: every run is under timeout(1), whose kill is exit 137),
// /dev/zero would be read without end, a directory misleads
TEST(Cli, InputsThatAreNotRegularFilesAreRefusedAtOnce) {
  const std::string dir = tmpDir() + "/not_regular";
  const std::string fifo = dir + "/pipe";
  ASSERT_EQ(system(("mkdir -p " + dir + " && rm -f " + fifo + " && mkfifo " + fifo).c_str()), 0);
  // a configuration and a composition naming the FIFO as their model
  std::ofstream(dir + "/cfg.yaml") << "model: pipe\nq0: [" << kQ0 << "]\nqf: [" << kQf << "]\n";
  std::ofstream(dir + "/compose.yaml") << "base: {mass: 100, box: [1, 1, 1]}\n"
                                          "arms:\n  - {urdf: pipe, prefix: a_}\n";
  const std::string out = dir + "/out.h5";
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"plan --config " + fifo + " --out " + out, fifo + ": is a FIFO (named pipe), not a regular file"},
      {"plan --model " + fifo + " --q0 0 --qf 0 --out " + out, fifo + ": is a FIFO (named pipe), not a regular file"},
      {"plan --config " + dir + "/cfg.yaml --out " + out, "pipe: is a FIFO (named pipe), not a regular file"},
      {"inspect --model " + dir + "/compose.yaml", "pipe: is a FIFO (named pipe), not a regular file"},
      {"simulate --plan " + fifo + " --out " + out, fifo + ": is a FIFO (named pipe), not a regular file"},
      {"compose " + fifo + " --out " + dir + "/x.urdf", fifo + ": is a FIFO (named pipe), not a regular file"},
      {"inspect --model /dev/zero", "/dev/zero: is a device, not a regular file"},
      {"inspect --model " + dir, dir + ": is a directory, not a regular file"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    expectRejected(c.args, c.message);
  }
  EXPECT_FALSE(exists(out));
}

// rnsim sweep as a user runs it: --dry-run counts and shows the shipped sweep's cases, a small
// sweep writes its results file and a JSON summary, a bad sweep file is one line, exit 2, nothing
// written
TEST(CliSweep, DryRunRunAndBadFile) {
  const std::string shipped = test::sourcePath("experiments/sweeps/paper_random_pairs.yaml");
  const CmdResult d = run("sweep " + shipped + " --dry-run");
  ASSERT_EQ(d.status, 0) << d.err;
  EXPECT_EQ(d.out.rfind("8000 cases (combine product)\n", 0), 0u) << d.out;
  EXPECT_EQ(std::count(d.out.begin(), d.out.end(), '\n'), 6) << d.out;
  EXPECT_THAT(d.out, HasSubstr("case 4: --coupling angular --max-segments 1 --model "));
  const std::string dir = tmpDir() + "/sweep";
  ASSERT_EQ(system(("mkdir -p " + dir).c_str()), 0);
  std::ofstream(dir + "/small.yaml") << "base:\n  model: " << kModel << "\n  q0: [" << kQ0 << "]\n  qf: [" << kQf
                                     << "]\n  tf: 2\nvary:\n  max_segments: [1, 2, 3]\n";
  const std::string out = dir + "/small.h5";
  const CmdResult r = run("sweep " + dir + "/small.yaml --out " + out + " --threads 2");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["cases"], 3);
  EXPECT_EQ(j["out"], out);
  ASSERT_TRUE(exists(out));
  EXPECT_EQ(h5::File::openReadOnly(out).readAttributeString("format"), "rnsim.sweep");
  // a bad file, an existing output without --force, a bad thread count
  std::ofstream(dir + "/bad.yaml") << "base:\n  model: " << kModel << "\nvary:\n  tf: [1, -2]\n";
  expectRejected("sweep " + dir + "/bad.yaml --out " + dir + "/bad.h5", "bad.yaml: key 'base': 'q0' is required (or vary it)");
  EXPECT_FALSE(exists(dir + "/bad.h5"));
  // a bad case (found when every case is checked, before any runs): nothing written, no journal
  std::ofstream(dir + "/badcase.yaml") << "base:\n  model: " << kModel << "\n  q0: [" << kQ0 << "]\n  qf: [" << kQf
                                       << "]\nvary:\n  tf: [1, -2]\n";
  expectRejected("sweep " + dir + "/badcase.yaml --out " + dir + "/badcase.h5", "badcase.yaml: case 1: vary.tf");
  EXPECT_FALSE(exists(dir + "/badcase.h5"));
  EXPECT_FALSE(exists(dir + "/badcase.h5.journal"));
  expectRejected("sweep " + dir + "/small.yaml --out " + out, "exists: pass --force to replace it");
  expectRejected("sweep " + dir + "/small.yaml --out " + dir + "/t.h5 --threads -1", "--threads: must be in [0, 1024]");
  EXPECT_FALSE(exists(dir + "/t.h5"));
}

// --keep-trajectories: /trajectories/CASE is the plan `rnsim plan` writes for the case's options
// (its samples bitwise), the folder of the cases' plans is gone at the end; a row's maxima are
// the plan's summary bit for bit, with or without --keep-trajectories (full outputs or summary only)
TEST(CliSweep, KeepTrajectoriesHoldsEachCasesPlanAsPlanWritesIt) {
  const std::string dir = tmpDir() + "/sweep_keep";
  ASSERT_EQ(system(("mkdir -p " + dir).c_str()), 0);
  std::ofstream(dir + "/keep.yaml") << "base:\n  model: " << kModel << "\n  q0: [" << kQ0 << "]\n  qf: [" << kQf
                                    << "]\n  tf: 2\nvary:\n  max_segments: [1, 3]\n  rns: [per-arm, combined]\n";
  const std::string out = dir + "/keep.h5";
  const CmdResult r = run("sweep " + dir + "/keep.yaml --out " + out + " --threads 2 --keep-trajectories");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(exists(out + ".trajectories"));
  const h5::File f = h5::File::openReadOnly(out);
  const h5::Group t = f.openGroup("trajectories");
  EXPECT_EQ(t.childNames(), (std::vector<std::string>{"0", "1", "2", "3"}));
  const char* const options[] = {"--max-segments 1 --rns per-arm", "--max-segments 1 --rns combined",
                                 "--max-segments 3 --rns per-arm", "--max-segments 3 --rns combined"};
  for (int i = 0; i < 4; ++i) {
    SCOPED_TRACE(i);
    const std::string plan = dir + "/plan" + std::to_string(i) + ".h5";
    const CmdResult p = run(planArgs(plan, options[i]));
    ASSERT_EQ(p.status, 3) << p.err;
    const h5::File pf = h5::File::openReadOnly(plan);
    const h5::Group g = t.openGroup(std::to_string(i));
    EXPECT_EQ(g.readAttributeString("format"), "rnsim.trajectory");
    for (const char* d : {"trajectory/time", "trajectory/joint_position", "trajectory/joint_velocity",
                          "trajectory/base_position", "segments/end_time"})
      EXPECT_EQ(g.readDoubles(d), pf.readDoubles(d)) << d;
    EXPECT_EQ(g.readString("model/urdf"), pf.readString("model/urdf"));
    for (const char* m : {"max_angular_momentum", "max_attitude_deviation", "max_base_displacement"})
      EXPECT_EQ(f.readDoubles(std::string("cases/") + m)[static_cast<std::size_t>(i)], pf.readAttributeDouble(m)) << m;
  }
  const std::string bare = dir + "/bare.h5";
  ASSERT_EQ(run("sweep " + dir + "/keep.yaml --out " + bare + " --threads 2").status, 0);
  const h5::File b = h5::File::openReadOnly(bare);
  for (const char* m : {"max_angular_momentum", "max_attitude_deviation", "max_base_displacement", "goal_error"})
    EXPECT_EQ(b.readDoubles(std::string("cases/") + m), f.readDoubles(std::string("cases/") + m)) << m;
}

// a q0_offset that starts a joint outside its limits is simulated (the dynamics know no limits)
// and warned about, naming the joint, the start and the limits; one inside them warns of nothing
TEST(CliSimulate, AStartOffsetOutsideAJointsLimitsIsWarnedAbout) {
  const std::string plan = tmpDir() + "/for_sim_offset.h5", out = tmpDir() + "/sim_offset.h5";
  ASSERT_EQ(run(planArgs(plan, "--rns none --max-segments 1")).status, 0);
  const std::string sim = "simulate --plan " + plan + " --out " + out + " --force --kp 100 --kd 20 --q0-offset ";
  const CmdResult off = run(sim + "3.2,0,0,0,0,0,0,0,0,0,0,0");  // arm_a_joint1: 0 + 3.2 > pi
  EXPECT_NE(off.status, 2) << off.err;
  EXPECT_THAT(off.err, HasSubstr("warning: q0_offset: joint 'arm_a_joint1' starts at 3.2 rad (the plan's 0 + 3.2), "
                                 "outside its limits [-3.141592653589793, 3.141592653589793] rad"));
  const CmdResult in = run(sim + "0.01,0,0,0,0,0,0,0,0,0,0,0");
  EXPECT_NE(in.status, 2) << in.err;
  EXPECT_THAT(in.err, Not(HasSubstr("q0_offset")));
}

TEST(CliSimulate, BadInputExitsTwoAndWritesNothing) {
  const std::string plan = tmpDir() + "/for_sim_bad.h5";
  ASSERT_EQ(run(planArgs(plan, "--max-segments 1")).status, 3);
  const std::string text = tmpDir() + "/not_h5.h5";
  std::ofstream(text) << "hello\n";
  const std::string out = tmpDir() + "/sim_never.h5";
  struct Bad {
    std::string args, message;
  };
  const Bad cases[] = {
      {"simulate --plan /nonexistent.h5 --out " + out, "/nonexistent.h5"},
      {"simulate --plan " + text + " --out " + out, "not_h5.h5"},
      {"simulate --plan " + plan + " --out " + out + " --kp -1", "--kp: must be a finite number >= 0"},
      {"simulate --plan " + plan + " --out " + out + " --integrator leapfrog", "--integrator"},
      {"simulate --plan " + plan + " --out " + out + " --integrator ida --linear-solver klu",
       "linear_solver: ida is built with the dense linear solver only"},
      {"simulate --plan " + plan + " --out " + out + " --integrator ida --projection true",
       "projection: not used with ida"},
      {"simulate --plan " + plan + " --out " + out + " --initial-step 100",
       "initial_step: 100 s is not below half the plan's segment length"},
      {"simulate --plan " + plan + " --out " + out + " --nonlinear-convergence-coef -2", "--nonlinear-convergence-coef"},
      {"simulate --plan " + plan + " --out " + out + " --q0-offset 1,2", "q0_offset: expected 12 joint values"},
      {"simulate --plan " + plan, "--out: required"},
      {"simulate --plan " + plan + " --out /nonexistent/dir/s.h5", "does not exist"},
  };
  for (const Bad& c : cases) {
    SCOPED_TRACE(c.args);
    expectRejected(c.args, c.message);
    EXPECT_FALSE(exists(out));
  }
}

}  // namespace
}  // namespace rnsim

namespace rnsim {
namespace {

TEST(CliInspect, EveryKindOfBadUrdfExitsTwoWithOneLine) {
  const std::string base_link = R"(<link name="base"><inertial><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>)";
  const std::string arm_link = R"(<link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>)";
  auto robot = [&](const std::string& body) { return "<robot name='r'>" + body + "</robot>"; };
  const std::string rev = R"(<joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>)";
  struct Bad {
    const char* name;
    std::string text, message;
  };
  const Bad cases[] = {
      {"floating", robot(base_link + arm_link + R"(<joint name="j" type="floating"><parent link="base"/><child link="a"/></joint>)"), "joint type 'floating' is not supported"},
      {"two_roots", robot(base_link + arm_link), "2 root links"},
      {"cycle", robot(base_link + arm_link + rev + R"(<joint name="k" type="fixed"><parent link="a"/><child link="base"/></joint>)"), "cycle"},
      {"missing_link", robot(base_link + R"(<joint name="j" type="fixed"><parent link="base"/><child link="ghost"/></joint>)"), "child link 'ghost' is not defined"},
      {"duplicate", robot(base_link + base_link), "link 'base' is defined twice"},
      {"zero_axis", robot(base_link + arm_link + R"(<joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 0"/></joint>)"), "zero axis"},
      {"negative_mass", robot(R"(<link name="base"><inertial><mass value="-3"/></inertial></link>)"), "negative mass"},
      {"not_psd", robot(R"(<link name="base"><inertial><mass value="3"/><inertia ixx="1" ixy="0" ixz="0" iyy="-1" iyz="0" izz="1"/></inertial></link>)"), "not positive semi-definite"},
      {"nan", robot(R"(<link name="base"><inertial><mass value="NaN"/></inertial></link>)"), "not a finite number"},
      {"singular", robot(R"(<link name="base"><inertial><mass value="3"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>)"), "singular"},
  };
  for (const Bad& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = tmpDir() + "/bad_" + c.name + ".urdf";
    std::ofstream(path) << c.text;
    const CmdResult r = expectRejected("inspect --model " + path, c.message);
    EXPECT_THAT(r.err, HasSubstr(path));
  }
}

TEST(CliPlan, SameInputGivesBitIdenticalDatasets) {
  // every dataset of two runs is identical to the bit; only the wall_seconds attribute differs
  const std::string a = tmpDir() + "/same_a.h5", b = tmpDir() + "/same_b.h5";
  ASSERT_EQ(run(planArgs(a, "--max-segments 2")).status, 3);
  ASSERT_EQ(run(planArgs(b, "--max-segments 2")).status, 3);
  h5::File fa = h5::File::openReadOnly(a), fb = h5::File::openReadOnly(b);
  int compared = 0;
  for (const char* group : {"trajectory", "segments"}) {
    h5::Group ga = fa.openGroup(group), gb = fb.openGroup(group);
    for (const std::string& name : ga.childNames()) {
      if (name == "end_event" || name == "rns_mode") {  // strings
        EXPECT_EQ(ga.readStrings(name), gb.readStrings(name)) << name;
        continue;
      }
      const std::vector<double> va = ga.readDoubles(name), vb = gb.readDoubles(name);
      ASSERT_EQ(va.size(), vb.size()) << name;
      EXPECT_EQ(std::memcmp(va.data(), vb.data(), va.size() * sizeof(double)), 0) << name;
      ++compared;
    }
  }
  EXPECT_GT(compared, 20);
  EXPECT_EQ(fa.readAttributeDouble("goal_error"), fb.readAttributeDouble("goal_error"));
}

}  // namespace
// every option is checked before the run: a model whose reaction null space is empty (sliders
// under full coupling: every block frozen) stops a plan at its start with exit 3 and a file, but a
// bad integrator option is bad input all the same (exit 2, nothing written)
TEST(Cli, PlanChecksEveryOptionEvenWhenTheNullSpaceIsEmpty) {
  const std::string sliders = test::sourcePath("tests/models/sliders_through_com.urdf");
  const std::string out = tmpDir() + "/empty_null.h5";
  const std::string args = "plan --model " + sliders + " --q0 0,0 --qf 0.1,-0.1 --coupling full --out " + out;
  const std::pair<const char*, const char*> bad_options[] = {
      {" --rtol 0", "rtol"}, {" --rtol -1", "rtol"}, {" --max-steps 0", "--max-steps"}};
  for (const auto& [bad, name] : bad_options) {
    SCOPED_TRACE(bad);
    expectRejected(args + bad, name);
    EXPECT_FALSE(exists(out));
  }
  const CmdResult ok = run(args);
  EXPECT_EQ(ok.status, 3);
  EXPECT_THAT(ok.out, HasSubstr("\"stop_reason\":\"empty_null_space\""));
  EXPECT_TRUE(exists(out));
  std::remove(out.c_str());
}

}  // namespace rnsim

namespace rnsim {
namespace {

// ---- model composition: a YAML file wherever a URDF is taken, and `rnsim compose` ----

const std::string kComposed = test::sourcePath("models/examples/satellite_two_ur5.yaml");
const std::string kQ0Ur5 = "0,-1.0,1.2,-0.5,0.3,0.1,0,-1.0,1.2,-0.5,0.3,0.1";
const std::string kQfUr5 = "0.2,-0.8,1.0,-0.3,0.5,0.3,0.2,-0.8,1.0,-0.3,0.5,0.3";

// inspect, plan and simulate take the composition file; compose writes the URDF they load, and
// that file inspects as the YAML file does
TEST(CliCompose, YamlModelInspectsPlansAndSimulatesAndComposeWritesItsUrdf) {
  const CmdResult yaml = run("inspect --model " + kComposed + " --json");
  ASSERT_EQ(yaml.status, 0) << yaml.err;
  EXPECT_TRUE(yaml.err.empty()) << yaml.err;  // no warnings
  const auto jy = nlohmann::json::parse(yaml.out);
  EXPECT_EQ(jy["joints"].size(), 12u);
  EXPECT_EQ(jy["arms"].size(), 2u);
  EXPECT_EQ(jy["joints"][0], "left_shoulder_pan_joint");
  EXPECT_NEAR(jy["total_mass"].get<double>(), 241.9878, 1e-9);

  const std::string urdf = tmpDir() + "/satellite_two_ur5.urdf";
  const CmdResult c = run("compose " + kComposed + " --out " + urdf);
  ASSERT_EQ(c.status, 0) << c.err;
  const auto jc = nlohmann::json::parse(c.out);
  EXPECT_EQ(jc["joints"], 12);
  EXPECT_EQ(jc["out"], urdf);
  const CmdResult u = run("inspect --model " + urdf + " --json");
  ASSERT_EQ(u.status, 0) << u.err;
  auto ju = nlohmann::json::parse(u.out);
  for (const char* k : {"joints", "joint_limits", "total_mass", "center_of_mass", "H_b", "H_bm", "H_m", "Ht_bm"})
    EXPECT_EQ(ju[k], jy[k]) << k;
  EXPECT_THAT(run("compose " + kComposed + " --out " + tmpDir() + "/again.urdf").status, 0);
  std::ifstream a(urdf), b(tmpDir() + "/again.urdf");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(a), {}), std::string(std::istreambuf_iterator<char>(b), {}));

  // the plan file carries the composed URDF, so simulate needs nothing else
  const std::string plan = tmpDir() + "/composed_plan.h5";
  const CmdResult p = run("plan --model " + kComposed + " --q0 " + kQ0Ur5 + " --qf " + kQfUr5 +
                          " --tf 2 --max-segments 2 --out " + plan);
  ASSERT_TRUE(p.status == 0 || p.status == 3) << p.err;
  EXPECT_LT(nlohmann::json::parse(p.out)["max_attitude_deviation"].get<double>(), 1e-12);
  {
    h5::File f = h5::File::openReadOnly(plan);
    std::ifstream in(urdf);
    EXPECT_EQ(f.readString("model/urdf"), std::string(std::istreambuf_iterator<char>(in), {}));
    EXPECT_EQ(f.readStrings("model/joint_names").size(), 12u);
  }
  const std::string sim = tmpDir() + "/composed_sim.h5";
  const CmdResult s = run("simulate --plan " + plan + " --out " + sim + " --kp 100 --kd 20");
  EXPECT_EQ(s.status, 0) << s.err;
  EXPECT_TRUE(exists(sim));
}

TEST(CliCompose, BadCompositionExitsTwoWithOneLineAndWritesNothing) {
  const std::string arm = test::sourcePath("models/examples/ur5_like.urdf");
  const std::string body = "base: {name: sat, mass: 200, box: [1, 1, 1]}\n";
  auto armAt = [&](const std::string& prefix, const std::string& extra = "") {
    return "  - {urdf: " + arm + ", prefix: " + prefix + extra + "}\n";
  };
  struct Bad {
    const char* name;
    std::string yaml, message;
  };
  const Bad cases[] = {
      {"nan_mount", body + "arms:\n" + armAt("l_", ", mount: {xyz: [0, .nan, 0]}"),
       "key 'arms[0].mount.xyz': '.nan' is not a finite number"},
      {"unknown_parent", body + "arms:\n" + armAt("l_", ", parent_link: panel"),
       "key 'arms[0].parent_link': 'panel' is not a link of the base (sat)"},
      {"missing_arm", body + "arms:\n  - {urdf: nonexistent_arm.urdf}\n",
       "key 'arms[0].urdf': " + tmpDir() + "/nonexistent_arm.urdf: cannot open the model file"},
      {"collision", body + "arms:\n" + armAt("l_") + armAt("l_"),
       "key 'arms[1].prefix': link 'l_base_link' of arms[1] (" + arm +
           ") collides with link 'l_base_link' of arms[0] (" + arm + ")"},
      {"unknown_key", body + "arms:\n" + armAt("l_", ", mont: {xyz: [0, 0.5, 0]}"), "unknown key 'arms[0].mont'"},
      {"no_base", "base: {name: sat}\narms:\n" + armAt("l_"),
       "key 'base': neither a base body (mass with inertia or box) nor a base urdf"},
  };
  const std::string out = tmpDir() + "/never.urdf";
  const std::string h5 = tmpDir() + "/never_composed.h5";
  for (const Bad& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string yaml = tmpDir() + "/bad_" + c.name + ".yaml";
    std::ofstream(yaml) << c.yaml;
    for (const std::string& args :
         {"compose " + yaml + " --out " + out, "inspect --model " + yaml,
          "plan --model " + yaml + " --q0 " + kQ0Ur5 + " --qf " + kQfUr5 + " --out " + h5}) {
      SCOPED_TRACE(args);
      const CmdResult r = expectRejected(args, c.message);
      EXPECT_THAT(r.err, HasSubstr(yaml + ": "));
      EXPECT_TRUE(r.out.empty());
      EXPECT_FALSE(exists(out));
      EXPECT_FALSE(exists(h5));
    }
  }
  // the output directory is checked before any work; no --out, no work either
  expectRejected("compose " + kComposed + " --out /nonexistent/dir/x.urdf", "does not exist");
  expectRejected("compose " + kComposed, "--out: required");
  expectRejected("compose --out " + out, "file");
  EXPECT_FALSE(exists(out));
  EXPECT_EQ(system(("ls " + tmpDir() + " | grep -q part").c_str()) == 0, false);
}

}  // namespace
}  // namespace rnsim

namespace rnsim {
namespace {

// arms, locked joints and tf auto as a user gives them: on the command line and in YAML
// (mappings), recorded in the file's /config so that its YAML reruns the same plan, and a locked
// plan simulates (the simulation rebuilds the model with the plan's locks)
TEST(CliPlan, ArmsLocksAndTfAutoRoundTripThroughTheFile) {
  const std::string q11 = "0,0.3,0.5,0.2,-0.3,0.4,0,0.3,0.5,0.2,-0.3";
  const std::string f11 = "0,0.3,0.5,0.3,-0.2,0.5,0,0.3,0.5,0.2,-0.3";  // arm b stays
  const std::string out = tmpDir() + "/arms_locks.h5";
  const CmdResult a = run("plan --model " + kModel + " --q0 " + q11 + " --qf " + f11 + " --out " + out +
                          " --lock arm_b_joint6=0.4 --arm a=arm_a_joint1..arm_a_joint6 --tf auto --tf-margin 0.2 "
                          "--max-segments 2");
  ASSERT_TRUE(a.status == 0 || a.status == 3) << a.err;
  const nlohmann::json ja = nlohmann::json::parse(a.out);
  EXPECT_EQ(ja["tf_auto"], true);
  const double tf = ja["tf"];
  EXPECT_NEAR(ja["shortest_tf_within_limits"].get<double>() * 1.2, tf, 1e-12 * tf);
  std::string yaml;
  {
    h5::File f = h5::File::openReadOnly(out);
    h5::Group cfg = f.openGroup("config");
    EXPECT_EQ(cfg.readAttributeString("arms"), "a=arm_a_joint1..arm_a_joint6");
    EXPECT_EQ(cfg.readAttributeString("locked"), "arm_b_joint6=0.4");
    EXPECT_EQ(cfg.readAttributeDouble("tf"), tf);  // the tf used
    yaml = cfg.readAttributeString("yaml");
  }
  // the recorded YAML reruns the same plan (tf auto again, which chooses the same tf)
  const std::string yaml_file = tmpDir() + "/rerun.yaml", out2 = tmpDir() + "/rerun.h5";
  std::ofstream(yaml_file) << yaml;
  const CmdResult b = run("plan --config " + yaml_file + " --out " + out2);
  ASSERT_EQ(b.status, a.status) << b.err;
  const nlohmann::json jb = nlohmann::json::parse(b.out);
  EXPECT_EQ(jb["goal_error"], ja["goal_error"]);
  EXPECT_EQ(jb["tf"], ja["tf"]);
  // the same as YAML mappings
  const std::string yaml2 = tmpDir() + "/maps.yaml", out3 = tmpDir() + "/maps.h5";
  std::ofstream(yaml2) << "model: " << kModel << "\nq0: [" << q11 << "]\nqf: [" << f11 << "]\nout: " << out3
                       << "\nlocked: {arm_b_joint6: 0.4}\narms: {a: [arm_a_joint1..arm_a_joint6]}\ntf: "
                       << std::setprecision(17) << tf << "\nmax_segments: 2\n";
  const CmdResult c = run("plan --config " + yaml2);
  ASSERT_EQ(c.status, a.status) << c.err;
  EXPECT_EQ(nlohmann::json::parse(c.out)["goal_error"], ja["goal_error"]);
  // a locked plan simulates
  const CmdResult s = run("simulate --plan " + out + " --out " + tmpDir() + "/arms_locks_sim.h5");
  EXPECT_TRUE(s.status == 0 || s.status == 3) << s.err;
}

// --ee-goal without --method plans by shooting, the one method that takes Cartesian goals: the
// summary and the file are those of --method shooting (wall time aside), on the command line and
// in a config file; --method rns with it is refused with one line naming what to pass
TEST(CliPlan, EeGoalWithoutMethodPlansByShooting) {
  const std::string goal = " --ee-goal arm_a_ee=0.70,1.30,-0.0176 --tf 2";
  const std::string a = tmpDir() + "/ee_implied.h5", b = tmpDir() + "/ee_explicit.h5", c = tmpDir() + "/ee_yaml.h5";
  const CmdResult implied = run("plan --model " + kModel + " --q0 " + kQ0 + goal + " --out " + a);
  const CmdResult explicit_ = run("plan --model " + kModel + " --q0 " + kQ0 + goal + " --method shooting --out " + b);
  ASSERT_EQ(implied.status, 0) << implied.err;
  ASSERT_EQ(explicit_.status, 0) << explicit_.err;
  nlohmann::json ja = nlohmann::json::parse(implied.out), jb = nlohmann::json::parse(explicit_.out);
  EXPECT_EQ(ja["method"], "shooting");
  EXPECT_EQ(h5::File::openReadOnly(a).readAttributeString("method"), "shooting");
  EXPECT_EQ(h5::File::openReadOnly(a).openGroup("config").readAttributeString("method"), "shooting");
  for (nlohmann::json* j : {&ja, &jb}) {
    j->erase("out");
    j->erase("wall_seconds");
  }
  EXPECT_EQ(ja, jb);  // every value bit for bit (numbers that read back bitwise)
  const std::string yaml = tmpDir() + "/ee_implied.yaml";
  std::ofstream(yaml) << "model: " << kModel << "\nq0: [" << kQ0 << "]\ntf: 2\nee_goal: {arm_a_ee: [0.70, 1.30, -0.0176]}\n";
  const CmdResult y = run("plan --config " + yaml + " --out " + c);
  ASSERT_EQ(y.status, 0) << y.err;
  nlohmann::json jy = nlohmann::json::parse(y.out);
  jy.erase("out");
  jy.erase("wall_seconds");
  EXPECT_EQ(jy, jb);
  const CmdResult rns = run("plan --model " + kModel + " --q0 " + kQ0 + goal + " --method rns --out " + tmpDir() + "/ee_rns.h5");
  EXPECT_EQ(rns.status, 2);
  EXPECT_EQ(rns.err, "rnsim: error: ee_goal: Cartesian goals need method shooting (--method shooting)\n");
  EXPECT_FALSE(exists(tmpDir() + "/ee_rns.h5"));
}

// tf auto keeps sample_dt as given; when the tf it chooses is under 10 sample_dt (the paper
// model's light arms: about 0.03 s against 0.05 s) plan warns with the samples the plan has and
// the sample_dt that gives 100 per segment, and that sample_dt gives them at the same tf
TEST(CliPlan, TfAutoWarnsWhenItsTfLeavesFewSamples) {
  const std::string out = tmpDir() + "/tf_auto_few.h5", fine = tmpDir() + "/tf_auto_fine.h5";
  const auto autoArgs = [](const std::string& o, const std::string& extra) {
    return "plan --model " + kModel + " --q0 " + kQ0 + " --qf " + kQf + " --tf auto --out " + o + " " + extra;
  };
  const CmdResult r = run(autoArgs(out, ""));
  ASSERT_TRUE(r.status == 0 || r.status == 3) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const double tf = j["tf"];
  const long samples = j["samples"], segments = j["segments"];
  ASSERT_LT(tf, 10 * 0.05);
  EXPECT_THAT(r.err, HasSubstr("warning: tf auto chose tf "));
  EXPECT_THAT(r.err, HasSubstr("the plan has " + std::to_string(samples) + " samples over " + std::to_string(segments) +
                               " segment(s)"));
  EXPECT_EQ(h5::File::openReadOnly(out).readDoubles("trajectory/time").size(), static_cast<std::size_t>(samples));
  std::ostringstream dt;
  dt << std::setprecision(17) << tf / 100.0;
  const CmdResult f = run(autoArgs(fine, "--sample-dt " + dt.str()));
  ASSERT_EQ(f.status, r.status) << f.err;
  const nlohmann::json jf = nlohmann::json::parse(f.out);
  EXPECT_EQ(jf["tf"].get<double>(), tf);  // the same tf
  EXPECT_GE(jf["samples"].get<long>(), 100 * segments);
  EXPECT_THAT(f.err, Not(HasSubstr("tf auto chose")));
  // without tf auto no warning: the user chose both tf and sample_dt
  EXPECT_THAT(run(planArgs(tmpDir() + "/tf_given.h5", "--sample-dt 0.5")).err, Not(HasSubstr("tf auto chose")));
}

}  // namespace
}  // namespace rnsim

namespace rnsim {
namespace {

// every dataset and attribute of a file, by path ("/a/b" and "/a/b@attr"), as text that holds each
// double's bits (hexfloat: -0 and 0, every NaN payload differ)
void flatten(const h5::Group& g, std::map<std::string, std::string>& out);

std::string doublesText(const std::vector<double>& v) {
  std::ostringstream os;
  for (double x : v) os << std::hexfloat << x << " ";
  return os.str();
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += "[" + x + "]";
  return s;
}

template <class Object>
void flattenAttributes(const Object& o, const std::string& path, std::map<std::string, std::string>& out) {
  for (const std::string& a : o.attributeNames()) {
    const bool scalar = o.attributeDims(a).empty();
    std::string v;
    switch (o.attributeTypeClass(a)) {
      case h5::TypeClass::Float:
        v = doublesText(scalar ? std::vector<double>{o.readAttributeDouble(a)} : o.readAttributeDoubles(a));
        break;
      case h5::TypeClass::Integer: v = std::to_string(o.readAttributeInt(a)); break;
      case h5::TypeClass::String: v = scalar ? o.readAttributeString(a) : joined(o.readAttributeStrings(a)); break;
      case h5::TypeClass::Other: v = "other"; break;
    }
    out[path + "@" + a] = v;
  }
}

void flatten(const h5::Group& g, std::map<std::string, std::string>& out) {
  flattenAttributes(g, g.objectPath(), out);
  for (const std::string& name : g.childNames()) {
    const std::string path = g.objectPath() == "/" ? "/" + name : g.objectPath() + "/" + name;
    if (g.kindOf(name) == h5::ObjectKind::Group) {
      flatten(g.openGroup(name), out);
      continue;
    }
    const h5::Dataset d = g.openDataset(name);
    flattenAttributes(d, path, out);
    switch (d.typeClass()) {
      case h5::TypeClass::Float: out[path] = doublesText(g.readDoubles(name)); break;
      case h5::TypeClass::Integer: {
        std::ostringstream os;
        for (long long x : g.readInts(name)) os << x << " ";
        out[path] = os.str();
        break;
      }
      case h5::TypeClass::String: out[path] = d.dims().empty() ? g.readString(name) : joined(g.readStrings(name)); break;
      case h5::TypeClass::Other: out[path] = "other"; break;
    }
  }
}

std::map<std::string, std::string> flattened(const std::string& path) {
  std::map<std::string, std::string> m;
  flatten(h5::File::openReadOnly(path), m);
  return m;
}

// the entries of two flattened files, each the same in both; a, b name them in messages
void expectSameEntries(const std::map<std::string, std::string>& fa, const std::map<std::string, std::string>& fb,
                       const std::string& name, const std::string& a, const std::string& b) {
  for (const auto& [key, value] : fa) {
    const auto it = fb.find(key);
    if (it == fb.end())
      ADD_FAILURE() << name << ": " << key << " only in " << a;
    else
      EXPECT_EQ(value, it->second) << name << ": " << key;
  }
  for (const auto& [key, value] : fb)
    if (!fa.count(key)) ADD_FAILURE() << name << ": " << key << " only in " << b;
}

// docs/hdf5-layout.md: /config/yaml is the configuration `rnsim plan --config` accepts. Written out
// and planned again (to another out), it gives the same file: every dataset and attribute bit for
// bit, and the same summary, but for wall_seconds, the out path (in the YAML and the summary) and
// config_file (the replay's is the YAML). The YAML of the replay is the original's (out aside):
// what was asked, not what was derived -- a Cartesian goal without the qf the solve ended at, tf
// auto as auto (the finish of allow_reaction then timed on its own, as the original), a mimic
// model's q0 given for the independent joints. Returns the original's summary.
nlohmann::json expectYamlReplaysThePlan(const std::string& name, const std::string& args) {
  const std::string a = tmpDir() + "/replay_" + name + ".h5", b = tmpDir() + "/replay_" + name + "_again.h5";
  const std::string yaml_file = tmpDir() + "/replay_" + name + ".yaml";
  const CmdResult first = run("plan " + args + " --out " + a);
  EXPECT_TRUE(first.status == 0 || first.status == 3) << first.err;
  if (first.status != 0 && first.status != 3) return {};
  std::string yaml;
  {
    h5::File f = h5::File::openReadOnly(a);
    yaml = f.openGroup("config").readAttributeString("yaml");
  }
  std::ofstream(yaml_file) << yaml;
  const CmdResult again = run("plan --config " + yaml_file + " --out " + b);
  EXPECT_EQ(again.status, first.status) << again.err;
  if (again.status != first.status) return {};
  nlohmann::json ja = nlohmann::json::parse(first.out), jb = nlohmann::json::parse(again.out);
  EXPECT_EQ(ja["out"], a);
  EXPECT_EQ(jb["out"], b);
  const nlohmann::json summary = ja;
  for (nlohmann::json* j : {&ja, &jb}) {
    j->erase("out");
    j->erase("wall_seconds");
  }
  EXPECT_EQ(ja, jb) << name;
  std::map<std::string, std::string> fa = flattened(a), fb = flattened(b);
  EXPECT_GT(fa.size(), 100u);
  EXPECT_EQ(fa.at("/config@config_file"), "");
  EXPECT_EQ(fb.at("/config@config_file"), yaml_file);
  const std::string out_line = "out: " + a + "\n";
  EXPECT_NE(fa.at("/config@yaml").find(out_line), std::string::npos) << fa.at("/config@yaml");
  if (fa.at("/config@yaml").find(out_line) == std::string::npos) return summary;
  fa.at("/config@yaml").replace(fa.at("/config@yaml").find(out_line), out_line.size(), "out: " + b + "\n");
  for (const char* key : {"/@wall_seconds", "/config@config_file"}) {
    EXPECT_EQ(fa.erase(key), 1u) << key;
    EXPECT_EQ(fb.erase(key), 1u) << key;
  }
  expectSameEntries(fa, fb, name, "the original", "the replay");
  return summary;
}

TEST(CliPlan, TheRecordedYamlReplaysAJointGoalPlan) {
  expectYamlReplaysThePlan("joint", "--model " + kModel + " --q0 " + kQ0 + " --qf " + kQf + " --tf 2 --max-segments 3");
}

TEST(CliPlan, TheRecordedYamlReplaysACartesianGoalPlan) {
  const nlohmann::json j = expectYamlReplaysThePlan(
      "ee", "--model " + kModel + " --q0 " + kQ0 + " --ee-goal arm_a_ee=0.70,1.30,-0.0176 --tf 2");
  EXPECT_EQ(j["method"], "shooting");
}

// the finish of allow_reaction timed by tf auto on its own path: its tf is not the plan's, which a
// replay at the plan's tf would use
TEST(CliPlan, TheRecordedYamlReplaysATfAutoPlanWithAFinish) {
  const nlohmann::json j = expectYamlReplaysThePlan(
      "tf_auto", "--model " + kModel + " --q0 " + kQ0 + " --qf " + kQf +
                     " --tf auto --method shooting --modes 1 --max-iterations 2 --allow-reaction --finish optimal");
  ASSERT_TRUE(j["reaction"]["finish"].get<bool>());
  EXPECT_NE(j["reaction"]["finish_tf"].get<double>(), j["tf"].get<double>());
}

// q0 and qf for the joints that mimic none (r_j4 = -0.5 r_j3 + 0.1 filled in)
TEST(CliPlan, TheRecordedYamlReplaysAMimicModelPlan) {
  expectYamlReplaysThePlan("mimic", "--model " + test::sourcePath("tests/models/odd_two_arms.urdf") +
                                        " --q0 0,0,0.1,0,0,0.4 --qf 0.1,0.2,0.15,-0.1,0.1,0.3 --rns combined --tf 1");
}

}  // namespace
}  // namespace rnsim

namespace rnsim {
namespace {

// /config/yaml of a simulation file is the configuration `rnsim simulate --config` accepts:
// written out and simulated again (to another out), it gives the same file, every dataset and
// attribute bit for bit, but wall_seconds and the out line of the YAML. Returns the original's
// file as flattened.
std::map<std::string, std::string> expectYamlReplaysTheSimulation(const std::string& name, const std::string& plan,
                                                                  const std::string& args) {
  const std::string a = tmpDir() + "/sim_replay_" + name + ".h5", b = tmpDir() + "/sim_replay_" + name + "_again.h5";
  const std::string yaml_file = tmpDir() + "/sim_replay_" + name + ".yaml";
  const CmdResult first = run("simulate --plan " + plan + " --out " + a + " " + args);
  EXPECT_TRUE(first.status == 0 || first.status == 3) << first.err;
  if (first.status != 0 && first.status != 3) return {};
  std::ofstream(yaml_file) << h5::File::openReadOnly(a).openGroup("config").readAttributeString("yaml");
  const CmdResult again = run("simulate --config " + yaml_file + " --out " + b);
  EXPECT_EQ(again.status, first.status) << again.err;
  if (again.status != first.status) return {};
  nlohmann::json ja = nlohmann::json::parse(first.out), jb = nlohmann::json::parse(again.out);
  for (nlohmann::json* j : {&ja, &jb}) {
    j->erase("out");
    j->erase("wall_seconds");
  }
  EXPECT_EQ(ja, jb) << name;
  std::map<std::string, std::string> fa = flattened(a), fb = flattened(b);
  const std::map<std::string, std::string> original = fa;
  EXPECT_GT(fa.size(), 100u);
  const std::string out_line = "out: " + a + "\n";
  std::string& yaml = fa.at("/config@yaml");
  EXPECT_NE(yaml.find(out_line), std::string::npos) << yaml;
  if (yaml.find(out_line) == std::string::npos) return original;
  yaml.replace(yaml.find(out_line), out_line.size(), "out: " + b + "\n");
  EXPECT_EQ(fa.erase("/@wall_seconds"), 1u);
  EXPECT_EQ(fb.erase("/@wall_seconds"), 1u);
  expectSameEntries(fa, fb, name, "the original", "the replay");
  return original;
}

// the offset recorded is the one the run started at: the simulation's first joint position less
// the plan's (both files' own datasets), per joint
void expectOffsetIsTheStartsDifference(const std::string& plan, const std::string& sim, std::size_t joints) {
  const h5::File p = h5::File::openReadOnly(plan), s = h5::File::openReadOnly(sim);
  const std::vector<double> offset = s.openGroup("config").readAttributeDoubles("q0_offset");
  const std::vector<double> qp = p.readDoubles("trajectory/joint_position"), qs = s.readDoubles("trajectory/joint_position");
  ASSERT_EQ(offset.size(), joints);
  for (std::size_t j = 0; j < joints; ++j)
    EXPECT_NEAR(qs[j] - qp[j], offset[j], 4e-16 * std::max(1.0, std::abs(qp[j]) + std::abs(offset[j]))) << j;
}

TEST(CliSimulate, TheRecordedYamlReplaysASimulationWithAStartOffset) {
  const std::string plan = tmpDir() + "/sim_replay_plan.h5";
  ASSERT_EQ(run(planArgs(plan, "--max-segments 2")).status, 3);
  const auto f = expectYamlReplaysTheSimulation("offset", plan, "--kp 100 --kd 20 --q0-offset=-0.01,0.02,0,0,0,0,0,0,0,0,0,0.03");
  ASSERT_FALSE(f.empty());
  EXPECT_THAT(f.at("/config@yaml"), HasSubstr("q0_offset: [-0.01, 0.02, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.029999999999999999]\n"));
  EXPECT_THAT(f.at("/config@yaml"), HasSubstr("rtol: auto\n"));  // as asked; the attribute is the rtol used
  EXPECT_THAT(f.at("/config@yaml"), HasSubstr("plan: " + plan + "\n"));
  expectOffsetIsTheStartsDifference(plan, tmpDir() + "/sim_replay_offset.h5", 12);
  // no offset: zeros, and no q0_offset line in the YAML
  const auto g = expectYamlReplaysTheSimulation("no_offset", plan, "--reference samples");
  ASSERT_FALSE(g.empty());
  EXPECT_THAT(g.at("/config@yaml"), Not(HasSubstr("q0_offset")));
  EXPECT_EQ(h5::File::openReadOnly(tmpDir() + "/sim_replay_no_offset.h5").openGroup("config").readAttributeDoubles("q0_offset"),
            std::vector<double>(12, 0.0));
}

// a mimic model's offset given for the joints that mimic none (r_j4 = -0.5 r_j3 + 0.1): the YAML
// replays it as given, the attribute holds every joint's, the follower's its multiplier (the
// file's /model/mimic_multiplier) times its leader's
TEST(CliSimulate, TheRecordedYamlReplaysAMimicModelsStartOffset) {
  const std::string plan = tmpDir() + "/sim_replay_mimic_plan.h5";
  const CmdResult p = run("plan --model " + test::sourcePath("tests/models/odd_two_arms.urdf") +
                          " --q0 0,0,0.1,0,0,0.4 --qf 0.1,0.2,0.15,-0.1,0.1,0.3 --rns combined --tf 1 --out " + plan);
  ASSERT_TRUE(p.status == 0 || p.status == 3) << p.err;
  const auto f = expectYamlReplaysTheSimulation("mimic", plan, "--kp 50 --kd 10 --q0-offset 0.01,0.02,0.005,0.03,-0.02,0.04");
  ASSERT_FALSE(f.empty());
  EXPECT_THAT(f.at("/config@yaml"), HasSubstr("q0_offset: [0.01, 0.02, 0.0050000000000000001, 0.029999999999999999, "
                                              "-0.02, 0.040000000000000001]\n"));
  const std::string sim = tmpDir() + "/sim_replay_mimic.h5";
  const h5::File s = h5::File::openReadOnly(sim);
  const std::vector<std::string> names = s.readStrings("model/joint_names"), leaders = s.readStrings("model/mimic_leader");
  const std::vector<double> multiplier = s.readDoubles("model/mimic_multiplier");
  const std::vector<double> offset = s.openGroup("config").readAttributeDoubles("q0_offset");
  ASSERT_EQ(names.size(), 7u);
  int followers = 0;
  for (std::size_t j = 0; j < names.size(); ++j) {
    if (leaders[j].empty()) continue;
    ++followers;
    const std::size_t l = static_cast<std::size_t>(std::find(names.begin(), names.end(), leaders[j]) - names.begin());
    ASSERT_LT(l, names.size());
    EXPECT_NEAR(offset[j], multiplier[j] * offset[l], 1e-16) << names[j];
    EXPECT_NE(offset[j], 0.0);
  }
  EXPECT_EQ(followers, 1);
  expectOffsetIsTheStartsDifference(plan, sim, 7);
}

// SWEEP.h5:/trajectories/I simulates the plan a sweep kept as the plan file of `rnsim plan` for
// the case's options simulates (every dataset and attribute bit for bit, but the plan's name and
// wall_seconds, the model's source: PLAN:/model/urdf); from a config file's plan key too, relative to its directory
TEST(CliSimulate, AKeptCaseOfASweepSimulatesAsItsPlanFile) {
  const std::string dir = tmpDir() + "/sim_kept";
  ASSERT_EQ(system(("mkdir -p " + dir).c_str()), 0);
  std::ofstream(dir + "/keep.yaml") << "base:\n  model: " << kModel << "\n  q0: [" << kQ0 << "]\n  qf: [" << kQf
                                    << "]\n  tf: 2\nvary:\n  max_segments: [1, 2]\n";
  const std::string sweep = dir + "/keep.h5";
  ASSERT_EQ(run("sweep " + dir + "/keep.yaml --out " + sweep + " --threads 1 --keep-trajectories").status, 0);
  const std::string plan = dir + "/plan1.h5";
  ASSERT_EQ(run(planArgs(plan, "--max-segments 2")).status, 3);
  const std::string opts = " --kp 100 --kd 20 --q0-offset 0.01,0,0,0,0,0,0,0,0,0,0,0";
  const std::string from_sweep = dir + "/sim_sweep.h5", from_plan = dir + "/sim_plan.h5";
  const CmdResult a = run("simulate --plan " + sweep + ":/trajectories/1 --out " + from_sweep + opts);
  const CmdResult b = run("simulate --plan " + plan + " --out " + from_plan + opts);
  ASSERT_EQ(a.status, b.status) << a.err;
  ASSERT_TRUE(a.status == 0 || a.status == 3) << a.err;
  std::map<std::string, std::string> fa = flattened(from_sweep), fb = flattened(from_plan);
  EXPECT_EQ(fa.at("/@plan_file"), sweep + ":/trajectories/1");
  EXPECT_EQ(fa.at("/config@plan"), sweep + ":/trajectories/1");
  EXPECT_THAT(fa.at("/config@yaml"), HasSubstr("plan: " + sweep + ":/trajectories/1\n"));
  EXPECT_EQ(fa.at("/model@source"), sweep + ":/trajectories/1:/model/urdf");
  for (const char* key : {"/@wall_seconds", "/@plan_file", "/config@plan", "/config@yaml", "/model@source"}) {
    EXPECT_EQ(fa.erase(key), 1u) << key;
    EXPECT_EQ(fb.erase(key), 1u) << key;
  }
  EXPECT_GT(fa.size(), 100u);
  expectSameEntries(fa, fb, "kept case", "the sweep's", "the plan file's");
  // a config file's plan: relative to its directory
  std::ofstream(dir + "/sim.yaml") << "plan: keep.h5:/trajectories/1\nout: sim_yaml.h5\nkp: 100\nkd: 20\n"
                                   << "q0_offset: [0.01, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]\n";
  const CmdResult c = run("simulate --config " + dir + "/sim.yaml");
  ASSERT_EQ(c.status, a.status) << c.err;
  EXPECT_EQ(h5::File::openReadOnly(dir + "/sim_yaml.h5").readDoubles("trajectory/joint_torque"),
            h5::File::openReadOnly(from_sweep).readDoubles("trajectory/joint_torque"));
  // the sweep file is an input: not an output
  expectRejected("simulate --plan " + sweep + ":/trajectories/1 --out " + sweep + " --force", "keep.h5");
  EXPECT_TRUE(h5::File::openReadOnly(sweep).hasAttribute("complete"));
  // a plan file whose path has ":/" in it is that file
  ASSERT_EQ(system(("mkdir -p '" + dir + "/odd:'").c_str()), 0);
  ASSERT_EQ(system(("cp " + plan + " '" + dir + "/odd:/plan.h5'").c_str()), 0);
  const CmdResult d = run("simulate --plan '" + dir + "/odd:/plan.h5' --out " + dir + "/sim_odd.h5" + opts);
  ASSERT_EQ(d.status, b.status) << d.err;
  EXPECT_EQ(h5::File::openReadOnly(dir + "/sim_odd.h5").readDoubles("trajectory/joint_torque"),
            h5::File::openReadOnly(from_plan).readDoubles("trajectory/joint_torque"));
}

// a kept case that is not there: exit 2, one line naming the file, the group and the problem,
// nothing written
TEST(CliSimulate, AKeptCaseThatIsNotThereIsRefused) {
  const std::string dir = tmpDir() + "/sim_kept_bad";
  ASSERT_EQ(system(("mkdir -p " + dir).c_str()), 0);
  std::ofstream(dir + "/keep.yaml") << "base:\n  model: " << kModel << "\n  q0: [" << kQ0 << "]\n  qf: [" << kQf
                                    << "]\n  tf: 2\nvary:\n  max_segments: [1, 2]\n";
  const std::string kept = dir + "/keep.h5", bare = dir + "/bare.h5", plan = dir + "/plan.h5";
  ASSERT_EQ(run("sweep " + dir + "/keep.yaml --out " + kept + " --threads 1 --keep-trajectories").status, 0);
  ASSERT_EQ(run("sweep " + dir + "/keep.yaml --out " + bare + " --threads 1").status, 0);
  ASSERT_EQ(run(planArgs(plan, "--max-segments 1")).status, 3);
  const std::string out = dir + "/never.h5";
  const std::string sim = "simulate --out " + out + " --plan ";
  expectRejected(sim + kept + ":/trajectories/7",
                 kept + ": /trajectories/7: case 7 was not kept (the sweep kept 0, 1; a case whose plan failed");
  expectRejected(sim + bare + ":/trajectories/0",
                 bare + ": /trajectories/0: the sweep kept no trajectories (run it with --keep-trajectories)");
  // the list in case order, the first 10 of many (HDF5 lists the names as text: 0, 1, 10, 100, 101, ...)
  const std::string many = dir + "/many.h5";
  {
    h5::File f = h5::File::create(many);
    f.setAttribute("format", "rnsim.sweep");
    h5::Group t = f.createGroup("trajectories");
    for (int k : {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 100, 101}) t.createGroup(std::to_string(k));
    f.commit();
  }
  expectRejected(sim + many + ":/trajectories/12", many + ": /trajectories/12: case 12 was not kept (the sweep kept 0, 1, 2, "
                                                          "3, 4, 5, 6, 7, 8, 9, ... (14 in all); a case whose plan failed");
  for (const char* group : {"/cases", "/cases/goal_error", "/trajectories", "/trajectories/", "/trajectories/0/model"})
    expectRejected(sim + kept + ":" + group, kept + ": " + group + ": not a case the sweep kept (a kept case is the group "
                                                                   "/trajectories/I)");
  expectRejected(sim + plan + ":/trajectories/0", plan + ": /trajectories/0: a group path after ':' names the plan a "
                                                  "sweep kept, and " + plan + " is a plan or simulation file itself");
  std::ofstream(dir + "/text.h5") << "not hdf5\n";
  expectRejected(sim + dir + "/text.h5:/trajectories/0", dir + "/text.h5");
  expectRejected(sim + dir + "/nosuch.h5:/trajectories/0",
                 "--plan: " + dir + "/nosuch.h5:/trajectories/0: cannot open the file " + dir + "/nosuch.h5");
  EXPECT_FALSE(exists(out));
  EXPECT_EQ(system(("ls " + dir + " | grep -q part").c_str()) == 0, false);
}

// a varied base_quaternion's column is the attitude the case's plan used and recorded: its first
// /trajectory/base_orientation row, bit for bit (the value as written normalised)
TEST(CliSweep, ABaseQuaternionColumnIsTheNormalisedAttitudeThePlanUsed) {
  const std::string dir = tmpDir() + "/sweep_quaternion";
  ASSERT_EQ(system(("mkdir -p " + dir).c_str()), 0);
  std::ofstream(dir + "/q.yaml") << "base:\n  model: " << kModel << "\n  q0: [" << kQ0 << "]\n  qf: [" << kQf
                                 << "]\n  tf: 1\n  max_segments: 1\nvary:\n  base_quaternion: [[1, 0, 0, 0], "
                                    "[0.7071068, 0, 0, 0.7071068], [0.5, 0.5000002, 0.5, 0.5]]\n";
  const std::string out = dir + "/q.h5";
  ASSERT_EQ(run("sweep " + dir + "/q.yaml --out " + out + " --threads 1 --keep-trajectories").status, 0);
  const h5::File f = h5::File::openReadOnly(out);
  std::vector<std::size_t> dims;
  const std::vector<double> column = f.readDoubles("cases/base_quaternion", &dims);
  ASSERT_EQ(dims, (std::vector<std::size_t>{3, 4}));
  const double written[3][4] = {{1, 0, 0, 0}, {0.7071068, 0, 0, 0.7071068}, {0.5, 0.5000002, 0.5, 0.5}};
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    const std::vector<double> first = f.readDoubles("trajectories/" + std::to_string(i) + "/trajectory/base_orientation");
    double norm = 0.0, norm_written = 0.0;
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_EQ(column[4 * i + k], first[k]) << k;
      norm += column[4 * i + k] * column[4 * i + k];
      norm_written += written[i][k] * written[i][k];
    }
    EXPECT_NEAR(std::sqrt(norm), 1.0, 4e-16);
    for (std::size_t k = 0; k < 4; ++k)  // the direction as written
      EXPECT_NEAR(column[4 * i + k], written[i][k] / std::sqrt(norm_written), 2e-16) << k;
    if (i > 0) {
      EXPECT_NE(column[4 * i], written[i][0]);  // not the value as written
    }
  }
}

}  // namespace
}  // namespace rnsim
