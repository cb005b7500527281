// Model composition (engine/compose.hpp): the shipped satellite with two UR5-like arms against
// the same robot written by hand as one URDF (tests/models/satellite_two_ur5_equivalent.urdf):
// joint order, mass matrices, mass, centre of mass and a plan agree to rounding. Then what the
// schema offers (inertia tensor, base URDF, parent links, mimic references, the mount joint's
// name) and the bad inputs the command-line test does not cover, each with its one-line message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "engine/compose.hpp"
#include "engine/crba.hpp"
#include "engine/error.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"
#include "engine/urdf.hpp"
#include "planning/planner.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/temp_dir.hpp"

namespace rnsim {
namespace {

using ::testing::HasSubstr;

const std::string kYaml = test::sourcePath("models/examples/satellite_two_ur5.yaml");
const std::string kEquivalent = test::sourcePath("tests/models/satellite_two_ur5_equivalent.urdf");

// one scratch directory per test process
const test::TempDir& scratch() {
  static const test::TempDir dir("rnsim-compose-");
  return dir;
}

std::string write(const std::string& name, const std::string& text) {
  const std::string path = scratch().file(name);
  std::ofstream(path) << text;
  return path;
}

// a two-link arm with a base link of its own; its names carry no prefix
const char* const kSmallArm = R"(<?xml version="1.0"?>
<robot name="small">
  <link name="root"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l1"><inertial><origin xyz="0 0 0.1"/><mass value="2"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename="package://small/l1.stl"/></geometry></visual></link>
  <link name="l2"><inertial><origin xyz="0 0 0.1"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="root"/><child link="l1"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="1"/><mimic joint="j1" multiplier="0.5"/></joint>
  <transmission name="t1"><joint name="j1"/></transmission>
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
</robot>
)";

std::string composeText(const std::string& yaml) {
  write("small.urdf", kSmallArm);
  return composeUrdf(write("robot.yaml", yaml));
}

class SatelliteTwoUr5 : public ::testing::Test {
 protected:
  void SetUp() override {
    composed = loadModelFile(kYaml);
    by_hand = parseUrdfFile(kEquivalent);
  }
  Model composed, by_hand;
};

TEST_F(SatelliteTwoUr5, SameJointsBodiesAndFramesAsTheHandWrittenUrdf) {
  EXPECT_EQ(composed.njoints, 12);
  EXPECT_EQ(composed.joint_names, by_hand.joint_names);
  EXPECT_EQ(composed.joint_names.front(), "left_shoulder_pan_joint");
  EXPECT_EQ(composed.joint_names.back(), "right_wrist_3_joint");
  EXPECT_EQ(composed.body_names, by_hand.body_names);
  EXPECT_EQ(composed.parent, by_hand.parent);
  ASSERT_EQ(composed.frames.size(), by_hand.frames.size());
  for (std::size_t f = 0; f < composed.frames.size(); ++f) EXPECT_EQ(composed.frames[f].name, by_hand.frames[f].name);
  EXPECT_EQ(composed.arms.size(), 2u);
  EXPECT_EQ(composed.lower, by_hand.lower);
  EXPECT_EQ(composed.upper, by_hand.upper);
  EXPECT_EQ(composed.velocity_limit, by_hand.velocity_limit);
  EXPECT_EQ(composed.effort_limit, by_hand.effort_limit);
  // the composition's own record: the YAML file as the source, the composed URDF as the text
  EXPECT_EQ(composed.source, kYaml);
  EXPECT_EQ(composed.urdf_text, composeUrdf(kYaml));
  EXPECT_EQ(composed.name, "satellite_two_ur5");
  EXPECT_TRUE(composed.warnings.empty()) << composed.warnings.front();
}

TEST_F(SatelliteTwoUr5, MassMatricesMassAndCentreOfMassAgree) {
  EXPECT_NEAR(composed.total_mass, 241.9878, 1e-12);
  EXPECT_NEAR(composed.total_mass, by_hand.total_mass, 1e-12);
  std::mt19937 rng(7);
  Workspace wa(composed), wb(by_hand);
  for (int k = 0; k < 5; ++k) {
    SCOPED_TRACE(k);
    const test::RandomState s = test::randomState(composed, rng);
    for (auto [model, ws] : {std::pair(&composed, &wa), std::pair(&by_hand, &wb)}) {
      forwardKinematics(*model, *ws, s.base, s.q);
      computeMassMatrix(*model, *ws);
      computeCoupling(*model, *ws);
    }
    EXPECT_TRUE(test::isClose(wa.H, wb.H, 1e-12, 0.0));
    EXPECT_NEAR(wa.M, wb.M, 1e-12);
    EXPECT_TRUE(test::isClose(wa.g, wb.g, 1e-12, 0.0));
    EXPECT_TRUE(test::isClose(wa.Ht_bm, wb.Ht_bm, 1e-12, 0.0));
  }
}

TEST_F(SatelliteTwoUr5, ShortPlanGivesTheSameResult) {
  std::mt19937 rng(3);
  PlanConfig cfg;
  cfg.q0 = test::randomJoints(composed, rng);
  cfg.qf = test::randomJoints(composed, rng);
  cfg.tf = 2.0;
  cfg.max_segments = 2;
  cfg.integrator.method = Method::Adams;
  cfg.integrator.rtol = 1e-10;
  cfg.integrator.atol = 1e-12;
  cfg.sample_dt = 0.1;
  const PlanResult a = runPlan(composed, cfg);
  const PlanResult b = runPlan(by_hand, cfg);
  ASSERT_EQ(a.time.size(), b.time.size());
  ASSERT_GT(a.time.size(), 20u);
  for (std::size_t i = 0; i < a.time.size(); ++i) {
    ASSERT_NEAR(a.time[i], b.time[i], 1e-12) << i;
    ASSERT_TRUE(test::isClose(a.state[i], b.state[i], 1e-12, 0.0)) << i;
  }
  EXPECT_EQ(a.segments.size(), b.segments.size());
  EXPECT_EQ(a.stop_reason, b.stop_reason);
  EXPECT_NEAR(a.goal_error, b.goal_error, 1e-12);
  EXPECT_NEAR(a.max_base_displacement, b.max_base_displacement, 1e-12);
  EXPECT_LT(a.max_attitude_deviation, 1e-12);  // reactionless: the base does not turn
}

// the arm alone: the shipped UR5-like file is a URDF of its own (floating on its base_link)
TEST(Ur5Like, LoadsAsItsOwnRobot) {
  const Model m = parseUrdfFile(test::sourcePath("models/examples/ur5_like.urdf"));
  EXPECT_EQ(m.njoints, 6);
  EXPECT_NEAR(m.total_mass, 20.9939, 1e-12);
  EXPECT_TRUE(m.warnings.empty());
  EXPECT_EQ(m.joint_names[2], "elbow_joint");
}

TEST(Compose, NamesArePrefixedReferencesFollowAndGeometryIsDropped) {
  const std::string urdf = composeText(
      "base: {name: bus, mass: 50, inertia: {ixx: 4, iyy: 5, izz: 6, ixy: 0.1}, com: [0.01, 0, 0]}\n"
      "arms:\n"
      "  - {urdf: small.urdf, prefix: a_, mount: {xyz: [0.5, 0, 0], rpy: [0, 1.5707963267948966, 0]}}\n"
      "  - {urdf: small.urdf, prefix: b_, mount: {xyz: [-0.5, 0, 0], joint: b_on_bus}}\n");
  for (const char* s : {"name=\"a_root\"", "name=\"b_l2\"", "link=\"a_l1\"", "<mimic joint=\"a_j1\"",
                        "<mimic joint=\"b_j1\"", "name=\"a_mount_joint\"", "name=\"b_on_bus\"",
                        "xyz=\"0.5 0 0\"", "rpy=\"0 1.5707963267948966 0\"", "ixy=\"0.10000000000000001\""})
    EXPECT_THAT(urdf, HasSubstr(s));
  for (const char* s : {"<visual", "mesh", "<transmission", "<material"})
    EXPECT_THAT(urdf, ::testing::Not(HasSubstr(s)));
  const Model m = parseUrdfString(urdf);
  EXPECT_EQ(m.joint_names, (std::vector<std::string>{"a_j1", "a_j2", "b_j1", "b_j2"}));
  EXPECT_EQ(m.body_names[0], "bus");
  EXPECT_NEAR(m.total_mass, 50 + 2 * 4, 1e-12);
  // the arm root (1 kg) is merged into the base at its mount
  EXPECT_NEAR(m.mass[0], 52, 1e-12);
  EXPECT_EQ(m.name, "robot");  // the YAML file's stem without a name key
}

TEST(Compose, BaseUrdfWithArmsOnAnyOfItsLinks) {
  // the base is itself a URDF: a bus with a boom on a fixed joint; an arm on each
  write("bus.urdf", R"(<robot name="bus">
  <link name="bus"><inertial><mass value="100"/><inertia ixx="10" ixy="0" ixz="0" iyy="10" iyz="0" izz="10"/></inertial>
    <collision><geometry><box size="1 1 1"/></geometry></collision></link>
  <link name="boom"><inertial><origin xyz="0 0 0.5"/><mass value="5"/><inertia ixx="0.4" ixy="0" ixz="0" iyy="0.4" iyz="0" izz="0.01"/></inertial></link>
  <joint name="boom_joint" type="fixed"><parent link="bus"/><child link="boom"/><origin xyz="0 0 0.5"/></joint>
</robot>)");
  const std::string urdf = composeText(
      "name: bus_and_two\n"
      "base: {urdf: bus.urdf}\n"
      "arms:\n"
      "  - {urdf: small.urdf, prefix: p_}\n"
      "  - {urdf: small.urdf, prefix: q_, parent_link: boom, mount: {xyz: [0, 0, 1]}}\n");
  EXPECT_THAT(urdf, ::testing::Not(HasSubstr("<collision")));
  const Model m = parseUrdfString(urdf);
  EXPECT_EQ(m.name, "bus_and_two");
  EXPECT_EQ(m.njoints, 4);
  EXPECT_NEAR(m.total_mass, 105 + 2 * 4, 1e-12);
  // q_'s root hangs 1 m above the boom frame, which is 0.5 m above the bus frame
  Workspace ws(m);
  forwardKinematics(m, ws, BasePose{}, VecX::Zero(m.njoints));
  EXPECT_NEAR(framePose(m, ws, m.frameIndex("q_root")).p.z(), 1.5, 1e-15);
  EXPECT_NEAR(framePose(m, ws, m.frameIndex("p_root")).p.z(), 0.0, 1e-15);
}

TEST(Compose, LoadModelFileDispatchesOnTheExtension) {
  EXPECT_TRUE(isCompositionFile("a/b.yaml"));
  EXPECT_TRUE(isCompositionFile("B.YML"));
  EXPECT_FALSE(isCompositionFile("robot.urdf"));
  EXPECT_FALSE(isCompositionFile("yaml"));
  const Model m = loadModelFile(test::sourcePath("models/paper_dual6dof.urdf"));
  EXPECT_EQ(m.njoints, 12);
}

TEST(Compose, BadInputIsOneLineNamingTheFileAndKey) {
  write("small.urdf", kSmallArm);
  write("two_roots.urdf", "<robot name='r'><link name='a'/><link name='b'/></robot>");
  write("xacro.urdf", "<robot name='r'><link name='a'><inertial><mass value='${m}'/></inertial></link></robot>");
  write("broken.urdf", "<robot name='r'><link name='a'></robot>");
  const std::string arm = "arms: [{urdf: small.urdf}]\n";
  const std::string body = "base: {mass: 10, box: [1, 1, 1]}\n";
  struct Bad {
    std::string yaml, message;
  };
  const Bad cases[] = {
      {body + "arms: []\n", "key 'arms': expected a list of arms"},
      {body, "key 'arms': required"},
      {arm, "key 'base': required"},
      {"base: {mass: 10, box: [1, 1, 1], inertia: {ixx: 1, iyy: 1, izz: 1}}\n" + arm, "key 'base': give inertia or box, not both"},
      {"base: {mass: 10}\n" + arm, "key 'base': needs inertia"},
      {"base: {box: [1, 1, 1]}\n" + arm, "key 'base.mass': required"},
      {"base: {mass: -1, box: [1, 1, 1]}\n" + arm, "key 'base.mass': must be > 0"},
      {"base: {mass: 10, box: [1, 1]}\n" + arm, "key 'base.box': expected a list of 3 numbers, got 2"},
      {"base: {mass: 10, box: [1, -1, 1]}\n" + arm, "key 'base.box': sizes must be >= 0"},
      {"base: {mass: 10, inertia: {ixx: 1, iyy: 1}}\n" + arm, "key 'base.inertia.izz': required"},
      {"base: {mass: 10, inertia: {ixx: 1, iyy: 1, izz: 1, iyx: 0}}\n" + arm, "unknown key 'base.inertia.iyx'"},
      {"base: {mass: ten, box: [1, 1, 1]}\n" + arm, "key 'base.mass': 'ten' is not a number"},
      {"base: {mass: 10, box: [1, 1, 1], mass: 20}\n" + arm, "key 'base.mass' is given twice"},
      {"base: {urdf: small.urdf, mass: 3}\n" + arm, "key 'base': a base body (mass, inertia, box, com) or a base urdf, not both"},
      {body + "arms: [{prefix: x_}]\n", "key 'arms[0].urdf': required"},
      {body + "arms: [{urdf: two_roots.urdf}]\n", "key 'arms[0].urdf': " + scratch().file("two_roots.urdf") + ": 2 root links ('a', 'b')"},
      {body + "arms: [{urdf: xacro.urdf}]\n", "xacro.urdf:1: this is a xacro file"},
      {body + "arms: [{urdf: broken.urdf}]\n", "key 'arms[0].urdf': " + scratch().file("broken.urdf") + ":1: XML error"},
      {body + "arms: [{urdf: small.urdf, mount: {xyz: [0, 0, .inf]}}]\n", "key 'arms[0].mount.xyz': '.inf' is not a finite number"},
      {body + "arms: [{urdf: small.urdf, mount: {rpy: 0}}]\n", "key 'arms[0].mount.rpy': expected a list of 3 numbers"},
      {body + "arms: [{urdf: small.urdf, prefix: x_, mount: {joint: x_j1}}]\n",
       "key 'arms[0].prefix': joint 'x_j1' of arms[0] (its mount joint) collides with joint 'x_j1' of arms[0] (" +
           scratch().file("small.urdf") + ")"},
      {"base: {name: x_l1, mass: 10, box: [1, 1, 1]}\narms: [{urdf: small.urdf, prefix: x_}]\n",
       "key 'arms[0].prefix': link 'x_l1' of arms[0] (" + scratch().file("small.urdf") +
           ") collides with link 'x_l1' of the base"},
      {"arms: [\n", "robot.yaml:2: YAML error"},
      {"- 1\n- 2\n", "robot.yaml: expected a mapping with keys base and arms"},
  };
  for (const Bad& c : cases) {
    SCOPED_TRACE(c.yaml);
    const std::string path = write("robot.yaml", c.yaml);
    try {
      composeUrdf(path);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_THAT(what, HasSubstr(c.message));
      EXPECT_EQ(what.rfind(path, 0), 0u) << what;  // starts with the composition file
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace rnsim
