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

// arm 1: shoulder (revolute), slide (prismatic), the long-named wrist (continuous: velocity and
// effort limits only); arm 2: elbow (revolute, the one tests lock), then tip (revolute without
// any <limit>: none of the four limits)
std::string robotUrdf(const std::string& shoulder_effort = "40") {
  return "<robot name='limits_bot'>"
         "<link name='base'><inertial><mass value='50'/><inertia ixx='5' ixy='0' ixz='0' iyy='6' iyz='0' izz='7'/></inertial></link>"
         "<joint name='shoulder' type='revolute'><parent link='base'/><child link='upper'/>"
         "<origin xyz='0.3 0 0'/><axis xyz='0 0 1'/>"
         "<limit lower='-1.5' upper='2' effort='" + shoulder_effort + "' velocity='1.25'/></joint>"
         "<link name='upper'>" + inertial(4, "0.2 0 0") + "</link>"
         "<joint name='slide' type='prismatic'><parent link='upper'/><child link='carriage'/>"
         "<origin xyz='0.4 0 0'/><axis xyz='1 0 0'/>"
         "<limit lower='-0.1' upper='0.25' effort='300' velocity='0.5'/></joint>"
         "<link name='carriage'>" + inertial(2, "0.05 0.02 0") + "</link>"
         "<joint name='" + kLongName + "' type='continuous'><parent link='carriage'/><child link='hand'/>"
         "<origin xyz='0.1 0 0'/><axis xyz='0 1 0'/><limit effort='5' velocity='3'/></joint>"
         "<link name='hand'>" + inertial(1, "0.05 0 0.03") + "</link>"
         "<joint name='elbow' type='revolute'><parent link='base'/><child link='other'/>"
         "<origin xyz='-0.3 0 0'/><axis xyz='0 0 1'/>"
         "<limit lower='-1' upper='1' effort='20' velocity='2'/></joint>"
         "<link name='other'>" + inertial(3, "-0.2 0 0") + "</link>"
         "<joint name='tip' type='revolute'><parent link='other'/><child link='tip_link'/>"
         "<origin xyz='-0.4 0 0'/><axis xyz='0 1 0'/></joint>"
         "<link name='tip_link'>" + inertial(1.5, "-0.1 0 0.02") + "</link>"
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

struct CmdResult {
  int status = -1;
  std::string out;
};
CmdResult runRnsim(const std::string& args) {
  const std::string cmd = std::string(RNSIM_BINARY_DIR) + "/rnsim " + args + " 2>&1";
  CmdResult r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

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
  const CmdResult r = runRnsim("simulate --plan " + old + " --out " + dir.file("sim_old.h5"));
  EXPECT_EQ(r.status, 0) << r.out;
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
  const CmdResult r = runRnsim("simulate --plan " + plan + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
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
  const CmdResult c = runRnsim("simulate --plan " + plan_path + " --out " + dir.file("cli.h5"));
  ASSERT_TRUE(c.status == 0 || c.status == 3) << c.out;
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
// nothing of their own (operator new: HDF5's chunk writes use malloc, h5_test counts those)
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
  TrajectorySample row;
  row.base_pose = pose.data();
  row.joint_position = pose.data() + 7;
  row.joint_velocity = rates.data();
  row.joint_acceleration = accel.data();
  row.end_effector_position = &ee;
  w.append(row);
  torque.append(rates.data());
  const bench::AllocScope scope;
  for (int i = 1; i < 20000; ++i) {
    row.time = 0.001 * i;
    w.append(row);
    torque.append(rates.data());
  }
  EXPECT_EQ(scope.sinceStart().operator_new, 0u);
  w.finish();
  f.commit();
  const h5::File r = h5::File::openReadOnly(dir.file("rows.h5"));
  EXPECT_EQ(r.openDataset("trajectory/joint_torque").dims(), (std::vector<std::size_t>{20000, 5}));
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

}  // namespace
}  // namespace rnsim
