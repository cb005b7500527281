// The robot's own description in plan and simulation files, checked against the literal values of
// this file's URDF (not against rnsim's parse of it): joint types and units, position, velocity
// and effort limits (+-inf where none), mimic relations, locked joints (also none: empty
// datasets); the units and joint_units attributes of every per-joint dataset; the locked joints
// read back so that `rnsim simulate` rebuilds the same model; a file without the new datasets
// (as older rnsim wrote them) still simulates; the simulation's largest effort-limit ratio
// against a recomputation from the file's own torque dataset; the inspect table with a
// 40-character joint name; and the trajectory writer allocating nothing per row.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/error.hpp"
#include "engine/urdf.hpp"
#include "experiments/inspect.hpp"
#include "experiments/io/h5.hpp"
#include "experiments/plan_config.hpp"
#include "experiments/plan_output.hpp"
#include "experiments/simulate.hpp"
#include "experiments/trajectory_writer.hpp"
#include "planning/planner.hpp"
#include "planning/simulation.hpp"
#include "tests/support/alloc_counter.hpp"
#include "tests/support/cli_run.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/temp_dir.hpp"

namespace rnsim {
namespace {

using ::testing::HasSubstr;

constexpr double kInf = std::numeric_limits<double>::infinity();
const std::string kLongName = "wrist_roll_joint_with_a_forty_chars_name";  // 40 characters

std::string inertial(double mass, const char* xyz = "0 0 0") {
  std::ostringstream os;
  os << "<inertial><origin xyz='" << xyz << "'/><mass value='" << mass
     << "'/><inertia ixx='0.05' ixy='0' ixz='0' iyy='0.06' iyz='0' izz='0.07'/></inertial>";
  return os.str();
}

// the robot's names (the UTF-8 variant: EveryModelStringRoundTripsExactly); tip_extra follows the
// tip's <axis> (its <limit>, a <mimic>)
struct RobotNames {
  std::string robot = "limits_bot", base = "base", shoulder = "shoulder", upper = "upper", slide = "slide",
              carriage = "carriage", wrist = kLongName, hand = "hand", elbow = "elbow", other = "other",
              tip = "tip", tip_link = "tip_link", tip_extra;
};

// arm 1: shoulder (revolute), slide (prismatic), the long-named wrist (continuous: velocity and
// effort limits only); arm 2: elbow (revolute, the one tests lock), then tip (revolute without
// any <limit>: none of the four limits)
std::string robotUrdf(const std::string& shoulder_effort = "40", const RobotNames& n = {}) {
  const auto joint = [](const std::string& name, const char* type, const std::string& parent,
                        const std::string& child, const char* xyz, const char* axis) {
    return "<joint name='" + name + "' type='" + type + "'><parent link='" + parent + "'/><child link='" + child +
           "'/><origin xyz='" + xyz + "'/><axis xyz='" + axis + "'/>";
  };
  return "<robot name='" + n.robot + "'>"
         "<link name='" + n.base + "'><inertial><mass value='50'/><inertia ixx='5' ixy='0' ixz='0' iyy='6' iyz='0' izz='7'/></inertial></link>" +
         joint(n.shoulder, "revolute", n.base, n.upper, "0.3 0 0", "0 0 1") +
         "<limit lower='-1.5' upper='2' effort='" + shoulder_effort + "' velocity='1.25'/></joint>"
         "<link name='" + n.upper + "'>" + inertial(4, "0.2 0 0") + "</link>" +
         joint(n.slide, "prismatic", n.upper, n.carriage, "0.4 0 0", "1 0 0") +
         "<limit lower='-0.1' upper='0.25' effort='300' velocity='0.5'/></joint>"
         "<link name='" + n.carriage + "'>" + inertial(2, "0.05 0.02 0") + "</link>" +
         joint(n.wrist, "continuous", n.carriage, n.hand, "0.1 0 0", "0 1 0") +
         "<limit effort='5' velocity='3'/></joint>"
         "<link name='" + n.hand + "'>" + inertial(1, "0.05 0 0.03") + "</link>" +
         joint(n.elbow, "revolute", n.base, n.other, "-0.3 0 0", "0 0 1") +
         "<limit lower='-1' upper='1' effort='20' velocity='2'/></joint>"
         "<link name='" + n.other + "'>" + inertial(3, "-0.2 0 0") + "</link>" +
         joint(n.tip, "revolute", n.other, n.tip_link, "-0.4 0 0", "0 1 0") + n.tip_extra + "</joint>"
         "<link name='" + n.tip_link + "'>" + inertial(1.5, "-0.1 0 0.02") + "</link>"
         "</robot>";
}

// the URDF's values, joint by joint, in joint order (depth first, children in file order)
struct JointRow {
  std::string name, type, unit;
  double lower, upper, velocity, effort;
};
const std::vector<JointRow> kJoints = {
    {"shoulder", "revolute", "rad", -1.5, 2.0, 1.25, 40.0},
    {"slide", "prismatic", "m", -0.1, 0.25, 0.5, 300.0},
    {kLongName, "continuous", "rad", -kInf, kInf, 3.0, 5.0},
    {"elbow", "revolute", "rad", -1.0, 1.0, 2.0, 20.0},
    {"tip", "revolute", "rad", -kInf, kInf, kInf, kInf},
};
std::vector<JointRow> without(const std::string& name) {
  std::vector<JointRow> v;
  for (const JointRow& r : kJoints)
    if (r.name != name) v.push_back(r);
  return v;
}

std::vector<std::string> column(const std::vector<JointRow>& rows, std::string JointRow::*field) {
  std::vector<std::string> v;
  for (const JointRow& r : rows) v.push_back(r.*field);
  return v;
}
std::vector<double> column(const std::vector<JointRow>& rows, double JointRow::*field) {
  std::vector<double> v;
  for (const JointRow& r : rows) v.push_back(r.*field);
  return v;
}

PlanConfig planConfig(int n) {
  PlanConfig cfg;
  cfg.q0.assign(n, 0.0);
  cfg.qf.assign(n, 0.0);
  // each joint a small move inside its limits (the slide in metres)
  const std::vector<double> moves = {0.3, 0.1, 0.5, -0.2};
  for (int j = 0; j < n; ++j) cfg.qf[j] = moves[static_cast<std::size_t>(j) % moves.size()];
  cfg.tf = 2.0;
  cfg.max_segments = 1;
  cfg.rns = RnsMode::None;  // every joint moves (no frozen block)
  cfg.sample_dt = 0.05;
  return cfg;
}

PlanJob planJob(const Model& model, const std::string& out, const PlanConfig& cfg) {
  PlanJob job;
  job.model = model.source;
  job.out = out;
  job.plan = cfg;
  return job;
}

// plans on model and writes the plan file; returns its path
std::string writePlan(const Model& model, const test::TempDir& dir, const std::string& name) {
  const std::string path = dir.file(name);
  const PlanConfig cfg = planConfig(model.njoints);
  writePlanFile(path, model, planJob(model, path, cfg), runPlan(model, cfg));
  return path;
}

// the datasets of /model as the URDF gives them, units and joint_units included
void expectModelGroup(const h5::File& f, const std::vector<JointRow>& rows) {
  SCOPED_TRACE(f.path());
  const h5::Group m = f.openGroup("model");
  const std::vector<std::string> units = column(rows, &JointRow::unit);
  EXPECT_EQ(m.readStrings("joint_names"), column(rows, &JointRow::name));
  EXPECT_EQ(m.readStrings("joint_types"), column(rows, &JointRow::type));
  EXPECT_EQ(m.readStrings("joint_units"), units);
  struct Limit {
    const char* name;
    double JointRow::*field;
    const char* units;
  };
  for (const Limit& l : {Limit{"lower_limit", &JointRow::lower, "rad or m, per joint_units"},
                         Limit{"upper_limit", &JointRow::upper, "rad or m, per joint_units"},
                         Limit{"velocity_limit", &JointRow::velocity, "rad/s or m/s, per joint_units"},
                         Limit{"effort_limit", &JointRow::effort, "N m or N, per joint_units (rad: N m, m: N)"}}) {
    SCOPED_TRACE(l.name);
    std::vector<std::size_t> dims;
    EXPECT_EQ(m.readDoubles(l.name, &dims), column(rows, l.field));  // +-inf compare equal
    EXPECT_EQ(dims, (std::vector<std::size_t>{rows.size()}));
    EXPECT_EQ(m.openDataset(l.name).units(), l.units);
    EXPECT_EQ(m.openDataset(l.name).readAttributeStrings("joint_units"), units);
  }
  // no <mimic> in this URDF: every joint independent
  EXPECT_EQ(m.readStrings("mimic_leader"), std::vector<std::string>(rows.size(), ""));
  EXPECT_EQ(m.readDoubles("mimic_multiplier"), std::vector<double>(rows.size(), 1.0));
  EXPECT_EQ(m.readDoubles("mimic_offset"), std::vector<double>(rows.size(), 0.0));
  EXPECT_EQ(m.openDataset("mimic_offset").units(), "rad or m, per joint_units");
}

// every per-joint dataset of a file carries joint_units (the joints' units) and the mixed-kind
// units text
void expectPerJointUnits(const h5::File& f, const std::vector<std::string>& units, bool simulation) {
  SCOPED_TRACE(f.path());
  struct Expect {
    const char* path;
    const char* units;
  };
  std::vector<Expect> expected = {{"trajectory/joint_position", "rad or m, per joint_units"},
                                  {"trajectory/joint_velocity", "rad/s or m/s, per joint_units"},
                                  {"trajectory/joint_acceleration", "rad/s^2 or m/s^2, per joint_units"}};
  if (simulation) {
    expected.push_back({"trajectory/joint_torque", "N m or N, per joint_units (rad: N m, m: N)"});
    expected.push_back({"trajectory/tracking_error", "rad or m, per joint_units"});
  } else {
    for (const char* s : {"segments/start_joint_position", "segments/goal_joint_position", "segments/end_joint_position"})
      expected.push_back({s, "rad or m, per joint_units"});
  }
  for (const Expect& e : expected) {
    SCOPED_TRACE(e.path);
    const h5::Dataset d = f.openDataset(e.path);
    EXPECT_EQ(d.units(), e.units);
    EXPECT_EQ(d.readAttributeStrings("joint_units"), units);
    EXPECT_EQ(d.dims().back(), units.size());
  }
}

TEST(ModelInFiles, PlanAndSimulationFilesHoldTheUrdfsTypesLimitsAndUnits) {
  const test::TempDir dir("rnsim-model-");
  const Model model = parseUrdfString(robotUrdf(), "limits_bot.urdf");
  ASSERT_EQ(model.joint_names, column(kJoints, &JointRow::name));
  const std::string plan_path = writePlan(model, dir, "plan.h5");
  const h5::File plan = h5::File::openReadOnly(plan_path);
  expectModelGroup(plan, kJoints);
  expectPerJointUnits(plan, column(kJoints, &JointRow::unit), false);
  // nothing locked: empty datasets, which read back as empty
  std::vector<std::size_t> dims;
  EXPECT_TRUE(plan.readStrings("model/locked_joint_names").empty());
  EXPECT_TRUE(plan.readDoubles("model/locked_joint_values", &dims).empty());
  EXPECT_EQ(dims, (std::vector<std::size_t>{0}));
  const PlanFile read = readPlanFile(plan_path);
  EXPECT_TRUE(read.locked.empty());
  EXPECT_EQ(read.joint_names, model.joint_names);

  const std::string sim_path = dir.file("sim.h5");
  SimulateConfig sim;
  sim.reference = ReferenceKind::Samples;
  writeSimulationFile(sim_path, model, read, sim, runSimulation(model, read, sim));
  const h5::File s = h5::File::openReadOnly(sim_path);
  expectModelGroup(s, kJoints);
  expectPerJointUnits(s, column(kJoints, &JointRow::unit), true);
}

// a model of one kind of joint keeps the plain unit ("rad", not the mixed text)
TEST(ModelInFiles, AModelOfOneJointKindHasThePlainUnit) {
  const test::TempDir dir("rnsim-model-");
  const Model model = test::loadModel("paper_dual6dof.urdf");
  const std::string path = dir.file("plan.h5");
  PlanConfig cfg;
  std::mt19937 rng(3);
  cfg.q0 = test::randomJoints(model, rng);
  cfg.qf = test::randomJoints(model, rng);
  cfg.tf = 1.0;
  cfg.max_segments = 1;
  writePlanFile(path, model, planJob(model, path, cfg), runPlan(model, cfg));
  const h5::File f = h5::File::openReadOnly(path);
  const std::vector<std::string> rad(12, "rad");
  for (const auto& [name, units] : std::vector<std::pair<std::string, std::string>>{
           {"trajectory/joint_position", "rad"}, {"trajectory/joint_velocity", "rad/s"},
           {"trajectory/joint_acceleration", "rad/s^2"}, {"segments/end_joint_position", "rad"},
           {"model/effort_limit", "N m"}, {"model/velocity_limit", "rad/s"}}) {
    EXPECT_EQ(f.openDataset(name).units(), units) << name;
    EXPECT_EQ(f.openDataset(name).readAttributeStrings("joint_units"), rad) << name;
  }
  EXPECT_EQ(f.openDataset("segments/end_goal_error").units(), "rad");
  EXPECT_EQ(f.openDataset("model/mimic_multiplier").units(), "1");
}

TEST(ModelInFiles, MimicRelationsAreWrittenByLeaderName) {
  // the mimic fields of a Model written as they are (the URDF parser's own <mimic> support is
  // tested in urdf_test): slide follows shoulder, metres per radian
  Model model = parseUrdfString(robotUrdf(), "limits_bot.urdf");
  model.mimic_leader = {-1, 0, -1, -1, 3};
  model.mimic_multiplier = {1.0, 0.05, 1.0, 1.0, -2.0};
  model.mimic_offset = {0.0, 0.01, 0.0, 0.0, 0.25};
  const test::TempDir dir("rnsim-model-");
  {
    h5::File f = h5::File::create(dir.file("model.h5"));
    writeModelGroup(f, model);
    f.commit();
  }
  const h5::File f = h5::File::openReadOnly(dir.file("model.h5"));
  EXPECT_EQ(f.readStrings("model/mimic_leader"), (std::vector<std::string>{"", "shoulder", "", "", "elbow"}));
  EXPECT_EQ(f.readDoubles("model/mimic_multiplier"), model.mimic_multiplier);
  EXPECT_EQ(f.readDoubles("model/mimic_offset"), model.mimic_offset);
  // the slide (m) follows a revolute joint (rad): the multiplier is not dimensionless
  EXPECT_EQ(f.openDataset("model/mimic_multiplier").units(), "joint's unit per its leader's unit, per joint_units");
}

// the locks as text (the summary and /config's locked attribute): each value in the fewest digits
// that read back to the same double, and read back exactly
TEST(ModelInFiles, LockedJointsAsTextAreShortAndReadBackExactly) {
  const std::map<std::string, double> locked = {
      {"a", 0.4}, {"b", 0.1 + 0.2}, {"c", -1e-300}, {"d", 3.0}, {"e", 2.9670597283903604}};
  const std::string text = formatLockedJoints(locked);
  EXPECT_EQ(text, "a=0.4;b=0.30000000000000004;c=-1e-300;d=3;e=2.9670597283903604");
  EXPECT_EQ(parseLockedJoints(text, "t"), locked);
}

TEST(ModelInFiles, LockedJointsAreWrittenReadBackAndRebuildTheSameModel) {
  const test::TempDir dir("rnsim-model-");
  UrdfOptions lock;
  lock.locked = {{"elbow", 0.4}};
  const Model model = parseUrdfString(robotUrdf(), "limits_bot.urdf", lock);
  const std::vector<JointRow> rows = without("elbow");
  ASSERT_EQ(model.joint_names, column(rows, &JointRow::name));
  const std::string plan_path = writePlan(model, dir, "locked.h5");
  const h5::File f = h5::File::openReadOnly(plan_path);
  expectModelGroup(f, rows);
  EXPECT_EQ(f.readStrings("model/locked_joint_names"), std::vector<std::string>{"elbow"});
  EXPECT_EQ(f.readDoubles("model/locked_joint_values"), std::vector<double>{0.4});
  const PlanFile plan = readPlanFile(plan_path);
  EXPECT_EQ(plan.locked, (std::map<std::string, double>{{"elbow", 0.4}}));
  // the rebuilt model is the planned one: same joints, same inertia of the merged base
  const Model rebuilt = modelOfPlan(plan, plan_path + ":/model/urdf");
  EXPECT_EQ(rebuilt.joint_names, model.joint_names);
  EXPECT_EQ(rebuilt.locked, model.locked);
  EXPECT_EQ(rebuilt.total_mass, model.total_mass);
  EXPECT_EQ(rebuilt.com[0], model.com[0]);
  EXPECT_EQ(rebuilt.inertia[0], model.inertia[0]);
  // and it simulates the plan: feedforward tracks it
  SimulateConfig sim;
  const SimulateResult r = runSimulation(rebuilt, plan, sim);
  EXPECT_LT(r.max_tracking_error, 1e-6);
}

// deletes these links from a copy of a file (HDF5's C API: rnsim's own layer never deletes)
std::string copyWithout(const std::string& from, const std::string& to, const std::vector<std::string>& links) {
  std::filesystem::copy_file(from, to, std::filesystem::copy_options::overwrite_existing);
  const hid_t f = H5Fopen(to.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  EXPECT_GE(f, 0);
  for (const std::string& l : links) EXPECT_GE(H5Ldelete(f, l.c_str(), H5P_DEFAULT), 0) << l;
  H5Fclose(f);
  return to;
}
const std::vector<std::string> kNewModelDatasets = {
    "/model/joint_types", "/model/joint_units", "/model/lower_limit", "/model/upper_limit",
    "/model/velocity_limit", "/model/effort_limit", "/model/mimic_leader", "/model/mimic_multiplier",
    "/model/mimic_offset", "/model/locked_joint_names", "/model/locked_joint_values"};

using test::runRnsim;

TEST(ModelInFiles, AFileWithoutTheNewDatasetsStillSimulates) {
  const test::TempDir dir("rnsim-model-");
  const Model model = parseUrdfString(robotUrdf(), "limits_bot.urdf");
  const std::string old = copyWithout(writePlan(model, dir, "new.h5"), dir.file("old.h5"), kNewModelDatasets);
  ASSERT_FALSE(h5::File::openReadOnly(old).exists("model/locked_joint_names"));
  const PlanFile plan = readPlanFile(old);
  EXPECT_TRUE(plan.locked.empty());
  const Model rebuilt = modelOfPlan(plan, old + ":/model/urdf");
  EXPECT_EQ(rebuilt.joint_names, model.joint_names);
  EXPECT_LT(runSimulation(rebuilt, plan, SimulateConfig{}).max_tracking_error, 1e-6);
  // and through the command line
  const test::CliRun r = runRnsim("simulate --plan " + old + " --out " + dir.file("sim_old.h5"));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir.file("sim_old.h5")));
}

// a plan of a locked model whose locked-joint datasets are gone would rebuild another model: it is
// refused, naming both joint lists, not simulated with the wrong joints
TEST(ModelInFiles, APlanWhoseRebuiltModelHasOtherJointsIsRefused) {
  const test::TempDir dir("rnsim-model-");
  UrdfOptions lock;
  lock.locked = {{"elbow", 0.4}};
  const Model model = parseUrdfString(robotUrdf(), "limits_bot.urdf", lock);
  const std::string path = copyWithout(writePlan(model, dir, "locked.h5"), dir.file("lost.h5"),
                                       {"/model/locked_joint_names", "/model/locked_joint_values"});
  const PlanFile plan = readPlanFile(path);
  try {
    modelOfPlan(plan, path + ":/model/urdf");
    ADD_FAILURE() << "rebuilt a model with other joints than the plan's";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("lost.h5: the model rebuilt from /model/urdf has the joints [shoulder,slide," +
                                    kLongName + ",elbow,tip], the plan's /model/joint_names are [shoulder,slide," +
                                    kLongName + ",tip]"));
  }
  // one of the pair without the other is a damaged file
  EXPECT_THROW(readPlanFile(copyWithout(dir.file("locked.h5"), dir.file("half.h5"), {"/model/locked_joint_values"})),
               InputError);
}

TEST(ModelInFiles, SimulateLocksTheJointsThePlanLocked) {
  // the command line: a plan of a locked model simulates (the model is rebuilt with the lock)
  const test::TempDir dir("rnsim-model-");
  UrdfOptions lock;
  lock.locked = {{"elbow", 0.4}};
  const Model model = parseUrdfString(robotUrdf(), "limits_bot.urdf", lock);
  const std::string plan = writePlan(model, dir, "locked.h5");
  const std::string out = dir.file("sim.h5");
  const test::CliRun r = runRnsim("simulate --plan " + plan + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  const h5::File f = h5::File::openReadOnly(out);
  EXPECT_EQ(f.readStrings("model/joint_names"), model.joint_names);
  EXPECT_EQ(f.readStrings("model/locked_joint_names"), std::vector<std::string>{"elbow"});
  EXPECT_EQ(f.readDoubles("model/locked_joint_values"), std::vector<double>{0.4});
}

// max over samples and joints of |tau| / effort limit, recomputed from the simulation file's own
// joint_torque dataset and this file's URDF limits, against the root attribute, the result and
// the command line's summary; a tiny limit on the shoulder makes the ratio large
TEST(ModelInFiles, SimulationReportsTheLargestEffortLimitRatio) {
  const test::TempDir dir("rnsim-model-");
  const Model model = parseUrdfString(robotUrdf("0.001"), "tiny_effort.urdf");
  const std::string plan_path = writePlan(model, dir, "plan.h5");
  const PlanFile plan = readPlanFile(plan_path);
  SimulateConfig sim;
  sim.kp = 50.0;  // the applied torque, feedback included
  sim.kd = 10.0;
  sim.initial_joint_offset = {0.01, 0.0, 0.0, 0.0, 0.0};
  const SimulateResult r = runSimulation(model, plan, sim);
  const std::string sim_path = dir.file("sim.h5");
  writeSimulationFile(sim_path, model, plan, sim, r);
  const h5::File f = h5::File::openReadOnly(sim_path);
  std::vector<std::size_t> dims;
  const std::vector<double> tau = f.readDoubles("trajectory/joint_torque", &dims);
  ASSERT_EQ(dims.size(), 2u);
  ASSERT_EQ(dims[1], 5u);
  // the URDF's effort limits: 0.001 (the shoulder), 300, 5, 20, none (the tip)
  const double limits[] = {0.001, 300.0, 5.0, 20.0, kInf};
  double expected = 0.0, shoulder = 0.0;
  for (std::size_t i = 0; i < dims[0]; ++i)
    for (std::size_t j = 0; j < 5; ++j) {
      if (std::isfinite(limits[j])) expected = std::max(expected, std::abs(tau[i * 5 + j]) / limits[j]);
      if (j == 0) shoulder = std::max(shoulder, std::abs(tau[i * 5 + j]) / limits[0]);
    }
  EXPECT_GT(expected, 1.0);            // the tiny limit is exceeded
  EXPECT_EQ(expected, shoulder);       // by the shoulder
  EXPECT_EQ(r.max_effort_limit_ratio, expected);
  EXPECT_EQ(f.readAttributeDouble("max_effort_limit_ratio"), expected);
  const test::CliRun c = runRnsim("simulate --plan " + plan_path + " --out " + dir.file("cli.h5"));
  ASSERT_TRUE(c.status == 0 || c.status == 3) << c.err;
  const nlohmann::json j = nlohmann::json::parse(c.out);
  const double cli_ratio = j.at("max_effort_limit_ratio").get<double>();
  EXPECT_EQ(cli_ratio, h5::File::openReadOnly(dir.file("cli.h5")).readAttributeDouble("max_effort_limit_ratio"));
  EXPECT_GT(cli_ratio, 1.0);
}

TEST(ModelInFiles, EffortLimitRatioIsZeroWithoutEffortLimits) {
  // the paper's model with every effort limit removed from its URDF
  const Model base = test::loadModel("paper_dual6dof.urdf");
  std::string urdf = base.urdf_text;
  for (std::size_t at = urdf.find("effort="); at != std::string::npos; at = urdf.find("effort=", at)) {
    const std::size_t q1 = urdf.find('"', at), q2 = urdf.find('"', q1 + 1);
    urdf.replace(at, q2 + 1 - at, "");
  }
  const Model model = parseUrdfString(urdf, "no_effort.urdf");
  for (double e : model.effort_limit) ASSERT_FALSE(std::isfinite(e));
  PlannedMotion plan;
  plan.time = {0.0, 0.5, 1.0};
  plan.q = plan.qd = plan.qdd = std::vector<VecX>(3, VecX::Zero(model.njoints));
  plan.qdd[1].setConstant(0.1);
  SimulateConfig sim;
  sim.reference = ReferenceKind::Samples;
  const SimulateResult r = runSimulation(model, plan, sim);
  EXPECT_GT(r.max_joint_torque, 0.0);
  EXPECT_EQ(r.max_effort_limit_ratio, 0.0);
}

// the inspect table: every column starts (left-aligned ones) or ends (numbers) where its
// heading does, whatever the name lengths; no name is cut; prismatic rows say m
TEST(ModelInFiles, InspectTableStaysAlignedWithALongJointName) {
  const test::TempDir dir("rnsim-model-");
  const std::string path = dir.file("limits_bot.urdf");
  std::ofstream(path) << robotUrdf();
  std::ostringstream out, err;
  runInspect(InspectOptions{path, "0.1,-0.05,0,0.2,0", false}, out, err);
  std::vector<std::string> lines;
  {
    std::istringstream is(out.str());
    for (std::string l; std::getline(is, l);) lines.push_back(l);
  }
  std::size_t h = 0;
  while (h < lines.size() && lines[h].find("  #  joint") == std::string::npos) ++h;
  ASSERT_LT(h + kJoints.size(), lines.size()) << out.str();
  const std::string& head = lines[h];
  auto start = [&](const std::string& word) {
    const std::size_t at = head.find(" " + word + " ");
    EXPECT_NE(at, std::string::npos) << word;
    return at + 1;
  };
  auto end = [&](const std::string& word) {
    const std::size_t at = head.find(" " + word + (word == "effort" ? "" : " "));
    EXPECT_NE(at, std::string::npos) << word;
    return at + 1 + word.size();
  };
  const std::size_t name_at = start("joint"), type_at = start("type"), arm_at = start("arm"),
                    unit_at = start("unit");
  const std::vector<std::string> q = {"0.1", "-0.05", "0", "0.2", "0"};
  auto text = [](double v) {
    if (!std::isfinite(v)) return std::string("none");
    std::ostringstream os;
    os << v;
    return os.str();
  };
  for (std::size_t j = 0; j < kJoints.size(); ++j) {
    const std::string& row = lines[h + 1 + j];
    const JointRow& J = kJoints[j];
    SCOPED_TRACE(row);
    // left-aligned: the whole entry at its heading's column, a space before it
    auto left = [&](std::size_t at, const std::string& v) {
      EXPECT_EQ(row.substr(at, v.size()), v);
      EXPECT_EQ(row[at - 1], ' ');
      EXPECT_EQ(row[at + v.size()], ' ');
    };
    left(name_at, J.name);
    left(type_at, J.type);
    left(unit_at, J.unit);
    EXPECT_EQ(row[arm_at - 1], ' ');
    EXPECT_NE(row[arm_at], ' ');
    // right-aligned numbers ending under their headings
    auto right = [&](const std::string& heading, const std::string& v) {
      const std::size_t e = end(heading);
      ASSERT_GE(e, v.size() + 1);
      EXPECT_EQ(row.substr(e - v.size(), v.size()), v) << heading;
      EXPECT_EQ(row[e - v.size() - 1], ' ') << heading;
      EXPECT_TRUE(e == row.size() || row[e] == ' ') << heading;
    };
    right("lower", text(J.lower));
    right("upper", text(J.upper));
    right("q", q[j]);
    right("velocity", text(J.velocity));
    right("effort", text(J.effort));
  }
  EXPECT_EQ(lines[h + 2].substr(unit_at, 2), "m ");  // the slide
}

TEST(ModelInFiles, InspectJsonHasMimicAndLocked) {
  const test::TempDir dir("rnsim-model-");
  const std::string path = dir.file("limits_bot.urdf");
  std::ofstream(path) << robotUrdf();
  std::ostringstream out, err;
  runInspect(InspectOptions{path, "", true}, out, err);
  const nlohmann::json j = nlohmann::json::parse(out.str());
  ASSERT_EQ(j.at("mimic").size(), kJoints.size());
  for (const nlohmann::json& m : j["mimic"]) {
    EXPECT_TRUE(m.at("leader").is_null());
    EXPECT_EQ(m.at("multiplier"), 1.0);
    EXPECT_EQ(m.at("offset"), 0.0);
  }
  EXPECT_TRUE(j.at("locked").is_object());
  EXPECT_TRUE(j["locked"].empty());
  EXPECT_EQ(j.at("joint_types"), nlohmann::json(column(kJoints, &JointRow::type)));
  EXPECT_EQ(j.at("joints")[2], kLongName);
}

// TrajectoryWriter::append, PlanFileWriter::sample and SimulationFileWriter::sample allocate
// nothing of their own (operator new: HDF5's chunk writes use malloc, h5_test counts those): not
// while the rows are held in memory, nor once they have spilled to the file; only the first row
// (the held rows' memory) and the one that spills (the datasets) allocate
TEST(ModelInFiles, StreamingWritersAllocateNothingPerRow) {
  const Model model = parseUrdfString(robotUrdf(), "limits_bot.urdf");
  const test::TempDir dir("rnsim-model-");
  h5::File f = h5::File::create(dir.file("rows.h5"));
  h5::Group g = f.createGroup("trajectory");
  TrajectoryWriter w(g, model.joint_type, static_cast<int>(model.end_effectors.size()));
  TrajectoryWriter::Series& torque = w.addJointSeries("joint_torque", JointQuantity::Effort);
  const int n = model.njoints;
  VecX pose(7 + n), rates = VecX::Constant(n, 0.1), accel = VecX::Constant(n, 0.2);
  pose.setZero();
  pose[3] = 1.0;
  Mat3X ee = Mat3X::Zero(3, static_cast<Eigen::Index>(model.end_effectors.size()));
  Mat4X eeq = Mat4X::Zero(4, static_cast<Eigen::Index>(model.end_effectors.size()));
  TrajectorySample row;
  row.base_pose = pose.data();
  row.joint_position = pose.data() + 7;
  row.joint_velocity = rates.data();
  row.joint_acceleration = accel.data();
  row.end_effector_position = &ee;
  row.end_effector_orientation = &eeq;
  auto append = [&](std::size_t i) {
    row.time = 0.001 * static_cast<double>(i);
    w.append(row);
    torque.append(rates.data());
  };
  append(0);
  const std::size_t held = w.heldCapacity();
  ASSERT_GT(held, 100u);
  const std::size_t total = 2 * held + 100;  // spills after `held` rows
  {
    const bench::AllocScope scope;
    for (std::size_t i = 1; i < held; ++i) append(i);
    EXPECT_EQ(scope.sinceStart().operator_new, 0u) << "held rows";
  }
  EXPECT_FALSE(w.spilled());
  append(held);
  EXPECT_TRUE(w.spilled());
  {
    const bench::AllocScope scope;
    for (std::size_t i = held + 1; i < total; ++i) append(i);
    EXPECT_EQ(scope.sinceStart().operator_new, 0u) << "rows after the spill";
  }
  w.finish();
  f.commit();
  const h5::File r = h5::File::openReadOnly(dir.file("rows.h5"));
  EXPECT_EQ(r.openDataset("trajectory/joint_torque").dims(), (std::vector<std::size_t>{total, 5}));
  EXPECT_EQ(r.readDoubles("trajectory/time").back(), 0.001 * static_cast<double>(total - 1));
  EXPECT_EQ(r.openDataset("trajectory/joint_torque").readAttributeStrings("joint_units"),
            column(kJoints, &JointRow::unit));
}

// a model without joints: the per-joint datasets are (T, 0) with an empty joint_units
TEST(ModelInFiles, NoJointsGiveEmptyJointUnits) {
  const Model model = parseUrdfString(
      "<robot name='lone'><link name='base'><inertial><mass value='5'/><inertia ixx='1' ixy='0' ixz='0' "
      "iyy='1' iyz='0' izz='1'/></inertial></link></robot>",
      "lone.urdf");
  ASSERT_EQ(model.njoints, 0);
  const test::TempDir dir("rnsim-model-");
  {
    h5::File f = h5::File::create(dir.file("empty.h5"));
    h5::Group g = f.createGroup("trajectory");
    TrajectoryWriter w(g, model.joint_type, 0);
    w.finish();
    writeModelGroup(f, model);
    f.commit();
  }
  const h5::File f = h5::File::openReadOnly(dir.file("empty.h5"));
  EXPECT_EQ(f.openDataset("trajectory/joint_position").dims(), (std::vector<std::size_t>{0, 0}));
  EXPECT_TRUE(f.openDataset("trajectory/joint_position").readAttributeStrings("joint_units").empty());
  EXPECT_EQ(f.openDataset("trajectory/joint_position").units(), "rad");
  EXPECT_TRUE(f.readDoubles("model/effort_limit").empty());
  EXPECT_TRUE(f.readStrings("model/mimic_leader").empty());
}


// ---- every string of /model, as written now, read back byte for byte ----

// 2-, 3- and 4-byte UTF-8 characters; the long name has 100 of each (900 bytes of 300 characters:
// a fixed-length or byte-counted store that cut it would split a character)
std::string longUtf8Name() {
  std::string s;
  for (int i = 0; i < 100; ++i) s += "\u00e4\u6f22\U0001F9BE";
  return s;
}

// robotUrdf's robot named in UTF-8: 'épaule' (revolute), '肘関節' (prismatic), the long name
// (continuous); 'Ω_2', then 'tête', which mimics 'Ω_2'; links and the robot too (end-effector
// names are the leaf links' names)
std::string utf8Urdf() {
  RobotNames n;
  n.robot = "robot_\u00fcn\u00efcode_\U0001F9BE";
  n.base = "b\u00e1sico";
  n.shoulder = "\u00e9paule";
  n.upper = "bras";
  n.slide = "\u8098\u95a2\u7bc0";
  n.carriage = "avant_bras";
  n.wrist = longUtf8Name();
  n.hand = "\U0001F9BE_main";
  n.elbow = "\u03a9_2";
  n.other = "autre";
  n.tip = "t\u00eate";
  n.tip_link = "bout_\U0001F9BE";
  n.tip_extra = "<limit lower='-1' upper='1' effort='20' velocity='2'/><mimic joint='\u03a9_2' multiplier='1' offset='0'/>";
  return robotUrdf("40", n);
}

// the type of a dataset or attribute: a string of variable length, UTF-8
void expectVariableLengthUtf8(hid_t type, const std::string& what) {
  EXPECT_EQ(H5Tget_class(type), H5T_STRING) << what;
  EXPECT_GT(H5Tis_variable_str(type), 0) << what;
  EXPECT_EQ(H5Tget_cset(type), H5T_CSET_UTF8) << what;
}

// every string dataset and string attribute of /model holds exactly what the model gave the
// writer, as variable-length UTF-8 (the layout h5py and MATLAB read, docs/hdf5-layout.md); the
// set of attributes is exactly the expected one, so none goes unchecked
void expectModelStringsRoundTrip(const std::string& path, const Model& model) {
  SCOPED_TRACE(path);
  const std::vector<JointType>& types = model.joint_type;
  const std::vector<std::string> units = jointUnits(types);
  std::vector<std::string> type_names, leaders, locked, ee, arms;
  for (JointType t : types) type_names.push_back(toString(t));
  for (std::size_t j = 0; j < model.joint_names.size(); ++j) {
    const int l = model.mimic_leader.empty() ? -1 : model.mimic_leader[j];
    leaders.push_back(l < 0 ? "" : model.joint_names[static_cast<std::size_t>(l)]);
  }
  for (const auto& [name, value] : model.locked) locked.push_back(name);
  for (int e : model.end_effectors) ee.push_back(model.frames[static_cast<std::size_t>(e)].name);
  for (const Arm& a : model.arms) arms.push_back(a.name);
  const std::map<std::string, std::vector<std::string>> strings = {
      {"joint_names", model.joint_names}, {"joint_types", type_names}, {"joint_units", units},
      {"mimic_leader", leaders},          {"locked_joint_names", locked}, {"end_effector_names", ee},
      {"arm_names", arms}};
  // the string attributes of each object of /model, by name (joint_units: one string per joint)
  using Attributes = std::map<std::string, std::vector<std::string>>;
  const auto per_joint = [&](JointQuantity q) {
    return Attributes{{"units", {jointQuantityUnits(types, q)}}, {"joint_units", units}};
  };
  std::map<std::string, Attributes> attributes = {
      {"", {{"name", {model.name}}, {"source", {model.source}}}},
      {"urdf", {{"units", {"none"}}}},
      {"lower_limit", per_joint(JointQuantity::Position)},
      {"upper_limit", per_joint(JointQuantity::Position)},
      {"velocity_limit", per_joint(JointQuantity::Velocity)},
      {"effort_limit", per_joint(JointQuantity::Effort)},
      {"mimic_offset", per_joint(JointQuantity::Position)},
      {"mimic_multiplier", {{"units", {"1"}}, {"joint_units", units}}},
      {"locked_joint_values", {{"units", {"rad or m, as the joint's type in /model/urdf (revolute, continuous: rad; prismatic: m)"}}}}};
  for (const auto& [name, values] : strings) attributes[name] = {{"units", {"none"}}};

  const h5::File f = h5::File::openReadOnly(path);
  const h5::Group m = f.openGroup("model");
  EXPECT_EQ(m.readString("urdf"), model.urdf_text);
  for (const auto& [name, values] : strings) {
    EXPECT_EQ(m.readStrings(name), values) << name;
    EXPECT_EQ(m.openDataset(name).dims(), std::vector<std::size_t>{values.size()}) << name;
  }
  // every dataset of /model is one of those above (a new one must be added here)
  std::vector<std::string> expected_children;
  for (const auto& [name, a] : attributes)
    if (!name.empty()) expected_children.push_back(name);
  EXPECT_EQ(m.childNames(), expected_children);
  // types, from the C API (rnsim's reader accepts fixed-length strings too)
  // opened a second time: with the close degree of rnsim's own reader (HDF5 refuses another)
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl);
  H5Pclose(fapl);
  ASSERT_GE(file, 0);
  for (const auto& [name, expected] : attributes) {
    const std::string object = name.empty() ? "/model" : "/model/" + name;
    SCOPED_TRACE(object);
    const h5::Dataset dataset = name.empty() ? h5::Dataset() : m.openDataset(name);
    const h5::Object& o = name.empty() ? static_cast<const h5::Object&>(m) : dataset;
    if (strings.count(name) || name == "urdf") {
      const hid_t d = H5Dopen2(file, object.c_str(), H5P_DEFAULT);
      const hid_t t = H5Dget_type(d);
      expectVariableLengthUtf8(t, object);
      H5Tclose(t);
      H5Dclose(d);
    }
    std::vector<std::string> string_attributes;
    for (const std::string& a : o.attributeNames())
      if (o.attributeTypeClass(a) == h5::TypeClass::String) string_attributes.push_back(a);
    std::vector<std::string> expected_names;
    for (const auto& [a, values] : expected) expected_names.push_back(a);
    EXPECT_EQ(string_attributes, expected_names);
    for (const auto& [a, values] : expected) {
      if (!o.hasAttribute(a)) continue;  // reported above
      EXPECT_EQ(o.readAttributeStrings(a), values) << a;
      const hid_t at = H5Aopen_by_name(file, object.c_str(), a.c_str(), H5P_DEFAULT, H5P_DEFAULT);
      const hid_t t = H5Aget_type(at);
      expectVariableLengthUtf8(t, object + " " + a);
      H5Tclose(t);
      H5Aclose(at);
    }
  }
  H5Fclose(file);
}

TEST(ModelInFiles, EveryModelStringRoundTripsExactly) {
  const test::TempDir dir("rnsim-model-");
  struct Case {
    const char* file;
    UrdfOptions options;
  };
  UrdfOptions lock;
  lock.locked = {{"\u00e9paule", 0.25}};
  for (const Case& c : {Case{"utf8.h5", UrdfOptions{}}, Case{"utf8_locked.h5", lock}}) {
    SCOPED_TRACE(c.file);
    const Model model = parseUrdfString(utf8Urdf(), "mod\u00e8le_\U0001F9BE.urdf", c.options);
    ASSERT_EQ(model.joint_names.size(), c.options.locked.empty() ? 5u : 4u);
    EXPECT_EQ(model.joint_names[c.options.locked.empty() ? 2 : 1], longUtf8Name());
    ASSERT_FALSE(model.mimic_leader.empty());
    EXPECT_EQ(model.locked.size(), c.options.locked.size());
    EXPECT_FALSE(model.end_effectors.empty());
    // planned as `rnsim plan` does (the follower's goal from its leader's)
    const std::string path = dir.file(c.file);
    PlanConfig cfg = planConfig(model.njoints);
    for (std::size_t j = 0; j < model.joint_type.size(); ++j)
      if (model.joint_type[j] == JointType::Prismatic) cfg.qf[j] = 0.1;  // within [-0.1, 0.25] m
    for (std::size_t j = 0; j < model.mimic_leader.size(); ++j)
      if (const int l = model.mimic_leader[j]; l >= 0) {  // multiplier 1, offset 0
        cfg.q0[j] = cfg.q0[static_cast<std::size_t>(l)];
        cfg.qf[j] = cfg.qf[static_cast<std::size_t>(l)];
      }
    cfg.validate(model);
    cfg = cfg.resolvedFor(model);
    writePlanFile(path, model, planJob(model, path, cfg), runPlan(model, cfg));
    expectModelStringsRoundTrip(path, model);
    // and simulate reads it: the same joints rebuilt from /model/urdf
    const PlanFile plan = readPlanFile(path);
    EXPECT_EQ(plan.joint_names, model.joint_names);
    EXPECT_EQ(modelOfPlan(plan, path + ":/model/urdf").joint_names, model.joint_names);
  }
  // a model without joints: every list empty
  const Model lone = parseUrdfString(
      "<robot name='lone'><link name='base'><inertial><mass value='5'/><inertia ixx='1' ixy='0' ixz='0' "
      "iyy='1' iyz='0' izz='1'/></inertial></link></robot>",
      "lone.urdf");
  ASSERT_EQ(lone.njoints, 0);
  {
    h5::File f = h5::File::create(dir.file("lone.h5"));
    writeModelGroup(f, lone);
    f.commit();
  }
  expectModelStringsRoundTrip(dir.file("lone.h5"), lone);
}

}  // namespace
}  // namespace rnsim
