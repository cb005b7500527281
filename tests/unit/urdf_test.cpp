// URDF loading: the shipped models, the bad-input corpus (error class and message), and the
// messy-but-usable inputs that must load with a warning.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/error.hpp"
#include "engine/kinematics.hpp"
#include "engine/urdf.hpp"
#include "tests/support/fixture.hpp"

namespace rnsim {
namespace {

using ::testing::HasSubstr;

// a valid two-arm robot; each bad case edits one piece of it
std::string robot(const std::string& extra_links = "", const std::string& extra_joints = "",
                  const std::string& base_mass = "100", const std::string& axis = "0 0 1",
                  const std::string& j1_type = "revolute", const std::string& l1_inertia =
                      R"(ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.05")",
                  const std::string& j1_origin = "0.5 0 0") {
  return R"(<?xml version="1.0"?>
<robot name="t">
  <link name="base"><inertial><mass value=")" + base_mass +
         R"("/><inertia ixx="10" ixy="0" ixz="0" iyy="10" iyz="0" izz="10"/></inertial></link>
  <link name="l1"><inertial><origin xyz="0 0 0.2"/><mass value="2"/><inertia )" + l1_inertia +
         R"(/></inertial></link>
  <link name="l2"><inertial><origin xyz="0 0 0.2"/><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.05"/></inertial></link>
)" + extra_links + R"(
  <joint name="j1" type=")" + j1_type + R"("><parent link="base"/><child link="l1"/><origin xyz=")" +
         j1_origin + R"(" rpy="0 1.5707963267948966 0"/><axis xyz=")" + axis +
         R"("/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="base"/><child link="l2"/><origin xyz="-0.5 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
)" + extra_joints + "</robot>\n";
}

struct BadCase {
  const char* name;
  std::string text;
  const char* message;
};

std::vector<BadCase> badCases() {
  const std::string l3 = R"(<link name="l3"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>)";
  return {
      {"floating", robot(l3, R"(<joint name="jf" type="floating"><parent link="l1"/><child link="l3"/></joint>)"), "joint 'jf': joint type 'floating' is not supported"},
      {"planar", robot(l3, R"(<joint name="jp" type="planar"><parent link="l1"/><child link="l3"/></joint>)"), "joint type 'planar' is not supported"},
      {"unknown_type", robot("", "", "100", "0 0 1", "ball"), "joint 'j1': unknown joint type 'ball'"},
      {"two_roots", robot(l3), "2 root links ('base', 'l3')"},
      {"cycle", robot(l3, R"(<joint name="j3" type="fixed"><parent link="l1"/><child link="l3"/></joint><joint name="j4" type="fixed"><parent link="l3"/><child link="base"/></joint>)"), "cycle"},
      {"missing_link", robot("", R"(<joint name="j3" type="fixed"><parent link="l1"/><child link="nowhere"/></joint>)"), "joint 'j3': child link 'nowhere' is not defined"},
      {"missing_parent", robot(l3, R"(<joint name="j3" type="fixed"><parent link="ghost"/><child link="l3"/></joint>)"), "joint 'j3': parent link 'ghost' is not defined"},
      {"duplicate_link", robot(R"(<link name="l1"/>)"), "link 'l1' is defined twice"},
      {"duplicate_joint", robot(l3, R"(<joint name="j1" type="fixed"><parent link="l1"/><child link="l3"/></joint>)"), "joint 'j1' is defined twice"},
      {"two_parents", robot("", R"(<joint name="j3" type="fixed"><parent link="l1"/><child link="l2"/></joint>)"), "link 'l2' is the child of two joints, 'j2' and 'j3'"},
      {"zero_axis", robot("", "", "100", "0 0 0"), "joint 'j1': zero axis"},
      {"negative_mass", robot("", "", "-1"), "link 'base': negative mass"},
      {"nan_mass", robot("", "", "nan"), "link 'base' <mass value>: 'nan' is not a finite number"},
      {"xacro_include", robot(R"(<xacro:include filename="$(find arm)/arm.xacro"/>)"), "this is a xacro file ('<xacro:include>'): expand it with xacro first"},
      {"xacro_property", robot("", "", "${base_mass}"), "this is a xacro file ('${base_mass}'): expand it with xacro first"},
      {"inf_origin", robot("", "", "100", "0 0 1", "revolute", R"(ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.05")", "0.5 inf 0"), "joint 'j1' <origin xyz>: 'inf' is not a finite number"},
      {"garbage_number", robot("", "", "100", "0 0 x1"), "joint 'j1' <axis xyz>: 'x1' is not a number"},
      {"short_vector", robot("", "", "100", "0 1"), "joint 'j1' <axis xyz>: expected 3 numbers, got 2"},
      {"not_psd", robot("", "", "100", "0 0 1", "revolute", R"(ixx="0.1" ixy="0" ixz="0" iyy="-0.1" iyz="0" izz="0.05")"), "link 'l1': inertia is not positive semi-definite"},
      {"nan_inertia", robot("", "", "100", "0 0 1", "revolute", R"(ixx="0.1" ixy="NaN" ixz="0" iyy="0.1" iyz="0" izz="0.05")"), "link 'l1' <inertia ixy>: 'NaN' is not a finite number"},
      {"bad_limits", [] { std::string t = robot(); t.replace(t.find("lower=\"-3\" upper=\"3\""), 21, "lower=\"2\" upper=\"1\""); return t; }(), "joint 'j1': lower limit 2 is above upper limit 1"},
      {"xml_error", "<robot name='x'><link name='a'></robot>", "XML error"},
      {"not_urdf", "<sdf version='1.6'/>", "no <robot> element"},
      {"no_links", "<robot name='x'/>", "robot has no <link>"},
      {"zero_mass", R"(<robot name="z"><link name="base"/><link name="a"/><joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint></robot>)", "total mass is zero"},
      // point masses on one line: no inertia about that line, the base attitude is undefined
      {"singular_system_inertia", R"(<robot name="line"><link name="base"><inertial><mass value="10"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
        <link name="a"><inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
        <joint name="j" type="prismatic"><parent link="base"/><child link="a"/><origin xyz="1 0 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1"/></joint></robot>)", "the inertia of the whole system about its centre of mass is singular"},
  };
}

TEST(UrdfBadInput, EveryCaseThrowsModelErrorNamingTheProblem) {
  for (const BadCase& c : badCases()) {
    SCOPED_TRACE(c.name);
    try {
      parseUrdfString(c.text, std::string("bad/") + c.name + ".urdf");
      ADD_FAILURE() << c.name << ": no error";
    } catch (const ModelError& e) {
      const std::string what = e.what();
      EXPECT_THAT(what, HasSubstr(c.message));
      EXPECT_THAT(what, HasSubstr(std::string("bad/") + c.name + ".urdf"));  // names the file
      EXPECT_EQ(what.find('\n'), std::string::npos) << "message must be one line";
    }
  }
}

TEST(UrdfBadInput, UnreadableFile) {
  try {
    parseUrdfFile("/nonexistent/robot.urdf");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/robot.urdf: cannot open"));
  }
}

TEST(UrdfBadInput, ErrorsCarryLineNumbers) {
  try {
    parseUrdfString(robot("", "", "100", "0 0 0"), "f.urdf");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("f.urdf:7: joint 'j1': zero axis"));  // the <axis> line
  }
}

TEST(UrdfMessy, ValidRobotLoadsWithoutWarnings) {
  const Model m = parseUrdfString(robot());
  EXPECT_EQ(m.njoints, 2);
  EXPECT_TRUE(m.warnings.empty());
}

TEST(UrdfMessy, AMassWithoutInertiaIsAPointMassWithAWarning) {
  // urdfdom refuses <inertial> without <inertia>; rnsim loads it as the point mass it describes
  const std::string t = R"(<robot name="pm">
    <link name="base"><inertial><mass value="100"/><inertia ixx="10" ixy="0" ixz="0" iyy="10" iyz="0" izz="10"/></inertial></link>
    <link name="l1"><inertial><origin xyz="0.5 0 0"/><mass value="2"/></inertial></link>
    <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  </robot>)";
  const Model m = parseUrdfString(t, "pm.urdf");
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_THAT(m.warnings[0], HasSubstr("pm.urdf:3: link 'l1': <inertial> has a <mass> but no <inertia>"));
  EXPECT_DOUBLE_EQ(m.total_mass, 102.0);
  // the point mass: no rotational inertia about its CoM, which sits at the <inertial> origin
  EXPECT_EQ(m.inertia[1].norm(), 0.0);
  EXPECT_DOUBLE_EQ(m.com[1].x(), 0.5);
}

TEST(UrdfMessy, UsableOdditiesLoadWithWarnings) {
  const std::string t = R"(<robot name="messy">
    <link name="base"><inertial><mass value="100"/><inertia ixx="10" ixy="0" ixz="0" iyy="10" iyz="0" izz="10"/></inertial>
      <visual><geometry><mesh filename="package://nowhere/base.stl"/></geometry></visual></link>
    <link name="plate"><inertial><mass value="0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
    <link name="l1"><inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0.08"/></inertial></link>
    <link name="l2"><inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.001" iyy="0.08" izz="0.08"/></inertial></link>
    <link name="tool"/>
    <joint name="mount" type="fixed"><parent link="base"/><child link="plate"/><origin xyz="1 0 0" rpy="0 0 1.5708"/></joint>
    <joint name="j1" type="revolute"><parent link="plate"/><child link="l1"/><axis xyz="0 0 2"/></joint>
    <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/><mimic joint="j1"/></joint>
    <joint name="tool_joint" type="fixed"><parent link="l2"/><child link="tool"/><origin xyz="1 0 0"/></joint>
  </robot>)";
  const Model m = parseUrdfString(t, "messy.urdf");
  EXPECT_EQ(m.njoints, 2);
  EXPECT_EQ(m.nb, 3);
  EXPECT_DOUBLE_EQ(m.total_mass, 102.0);
  auto warned = [&](const std::string& s) {
    for (const auto& w : m.warnings)
      if (w.find(s) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(warned("link 'plate': zero mass but nonzero inertia"));
  EXPECT_TRUE(warned("link 'l1': principal moments violate the triangle inequality"));
  EXPECT_TRUE(warned("joint 'j1': axis of length 2"));
  EXPECT_TRUE(warned("joint 'j1': revolute joint without <limit>"));
  EXPECT_TRUE(warned("link 'l2' <inertia> lacks ixy"));
  // <mimic> without multiplier and offset: q_j2 = 1 q_j1 + 0
  EXPECT_EQ(m.mimic_leader[1], 0);
  EXPECT_EQ(m.mimic_leader[0], -1);
  EXPECT_EQ(m.mimic_multiplier[1], 1.0);
  EXPECT_EQ(m.mimic_offset[1], 0.0);
  // the massless tool link is the end effector, one metre beyond l2's origin
  ASSERT_EQ(m.end_effectors.size(), 1u);
  EXPECT_EQ(m.frames[m.end_effectors[0]].name, "tool");
  EXPECT_TRUE(test::isClose(m.frames[m.end_effectors[0]].placement.p, Vec3(1, 0, 0), 1e-15, 0));
  EXPECT_TRUE(std::isinf(m.upper[0]));
  EXPECT_TRUE(test::isClose(m.joint_axis[0], Vec3(0, 0, 1), 1e-15, 0));
}

// an inertia that is positive semi-definite to rounding loads (iCub writes all-zero tensors with
// ixz = 2.40741e-35); the tolerance is 1e-9 of the largest principal moment or 1e-20 kg m^2
// (inertiaTolerance); numbers in messages keep their significant digits (%g), not six decimals
TEST(UrdfMessy, InertiaPsdToRoundingLoadsAndMessagesKeepSignificantDigits) {
  const Model m = parseUrdfString(
      robot("", "", "100", "0 0 1", "revolute", R"(ixx="0" ixy="0" ixz="2.40741e-35" iyy="0" iyz="0" izz="0")"));
  EXPECT_EQ(m.njoints, 2);
  // a commented-out xacro line is not a xacro file
  EXPECT_NO_THROW(parseUrdfString(robot(R"(<!-- was: <xacro:include filename="arm.xacro"/> ${x} -->)")));
  EXPECT_NO_THROW(parseUrdfString(
      robot("", "", "100", "0 0 1", "revolute", R"(ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="-5e-16")")));
  try {
    parseUrdfString(robot("", "", "100", "0 0 1", "revolute", R"(ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="-3e-8")"));
    ADD_FAILURE() << "an inertia with a principal moment of -3e-8 kg m^2 loaded";
  } catch (const ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("principal moments -3e-08, 1e-07, 1e-07 kg m^2"));
    EXPECT_THAT(e.what(), ::testing::Not(HasSubstr("0.000000")));
  }
  const Model tri = parseUrdfString(
      robot("", "", "100", "0 0 1", "revolute", R"(ixx="1e-7" ixy="0" ixz="0" iyy="2e-7" iyz="0" izz="5e-7")"));
  ASSERT_FALSE(tri.warnings.empty());
  EXPECT_THAT(tri.warnings.front(), HasSubstr("(1e-07 + 2e-07 < 5e-07)"));
}

// a velocity or effort limit <= 0 (a mistake, or some exporters' "no limit") is kept as given,
// which every user treats as no limit, and warned about with the file, line and joint; a
// continuous joint's <limit> too
TEST(UrdfMessy, ANonPositiveVelocityOrEffortLimitIsNoLimitWithAWarning) {
  const std::string t = R"(<robot name="nl">
    <link name="base"><inertial><mass value="100"/><inertia ixx="10" ixy="0" ixz="0" iyy="10" iyz="0" izz="10"/></inertial></link>
    <link name="l1"><inertial><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
    <link name="l2"><inertial><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
    <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="-400" velocity="0"/></joint>
    <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/><axis xyz="0 0 1"/>
      <limit effort="10" velocity="-1"/></joint>
  </robot>)";
  const Model m = parseUrdfString(t, "nl.urdf");
  ASSERT_EQ(m.warnings.size(), 3u);
  EXPECT_THAT(m.warnings[0], HasSubstr("nl.urdf:6: joint 'j1': <limit velocity=\"0\">: not positive, treated as no velocity limit"));
  EXPECT_THAT(m.warnings[1], HasSubstr("nl.urdf:6: joint 'j1': <limit effort=\"-400\">: not positive, treated as no effort limit"));
  EXPECT_THAT(m.warnings[2], HasSubstr("nl.urdf:8: joint 'j2': <limit velocity=\"-1\">: not positive"));
  EXPECT_EQ(m.effort_limit[1], 10.0);  // a positive one stays a limit
  // the valid robot's positive limits warn of nothing (UrdfMessy.ValidRobotLoadsWithoutWarnings)
}

// a link without <inertial> that a moving joint carries is massless: said, naming the link; a
// frame on a fixed joint (a tool frame) is massless by intent and not reported; a joint that
// moves nothing is reported with what it prevents
TEST(UrdfMessy, LinksWithoutInertialAndJointsMovingNothingAreReported) {
  const std::string l3 = R"(<link name="l3"/><link name="tool"/>)";
  const Model m = parseUrdfString(robot(l3, R"(<joint name="j3" type="revolute"><parent link="l1"/><child link="l3"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint><joint name="tool_joint" type="fixed"><parent link="l2"/><child link="tool"/></joint>)"));
  auto warned = [&](const std::string& s) {
    for (const auto& w : m.warnings)
      if (w.find(s) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(warned("link 'l3' has no <inertial>: taken as massless"));
  EXPECT_FALSE(warned("link 'tool'"));
  EXPECT_TRUE(warned("joint 'j3' moves no mass or inertia (its joint-space inertia is zero): plans work, but `rnsim simulate` refuses the model"));
  EXPECT_EQ(jointsMovingNoInertia(m), std::vector<int>{m.jointIndex("j3")});
}

TEST(UrdfOrder, DepthFirstChildrenInFileOrder) {
  // joints listed out of tree order in the file: order follows the tree, siblings in file order
  const std::string t = R"(<robot name="order">
    <link name="base"><inertial><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
    <link name="a1"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
    <link name="a2"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
    <link name="b1"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
    <joint name="b_j1" type="continuous"><parent link="base"/><child link="b1"/><origin xyz="-1 0 0"/></joint>
    <joint name="a_j2" type="continuous"><parent link="a1"/><child link="a2"/><origin xyz="1 0 0"/></joint>
    <joint name="a_j1" type="continuous"><parent link="base"/><child link="a1"/><origin xyz="1 0 0"/></joint>
  </robot>)";
  const Model m = parseUrdfString(t);
  EXPECT_THAT(m.joint_names, ::testing::ElementsAre("b_j1", "a_j1", "a_j2"));
  ASSERT_EQ(m.arms.size(), 2u);
  EXPECT_EQ(m.arms[0].name, "b_j1");
  EXPECT_EQ(m.arms[1].name, "a");
  EXPECT_EQ(m.arms[1].first_joint, 1);
  EXPECT_EQ(m.arms[1].num_joints, 2);
}

TEST(PaperModel, MassJointOrderArmsAndZeroPose) {
  const Model m = test::loadModel("paper_dual6dof.urdf");
  EXPECT_NEAR(m.total_mass, 461.0, 1e-12);
  ASSERT_EQ(m.njoints, 12);
  for (int j = 0; j < 6; ++j) {
    EXPECT_EQ(m.joint_names[j], "arm_a_joint" + std::to_string(j + 1));
    EXPECT_EQ(m.joint_names[6 + j], "arm_b_joint" + std::to_string(j + 1));
  }
  ASSERT_EQ(m.arms.size(), 2u);
  EXPECT_EQ(m.arms[0].name, "arm_a");
  EXPECT_EQ(m.arms[1].name, "arm_b");
  EXPECT_EQ(m.arms[1].first_joint, 6);
  EXPECT_TRUE(m.warnings.empty()) << m.warnings.front();
  // zero pose (reference/paper-method-prototype.md section 1): tips at +-(1.74, 1.44, 0)
  Workspace ws(m);
  forwardKinematics(m, ws, BasePose{}, VecX::Zero(12));
  ASSERT_EQ(m.end_effectors.size(), 2u);
  EXPECT_TRUE(test::isClose(framePose(m, ws, m.end_effectors[0]).p, Vec3(1.74, 1.44, 0), 1e-12, 0));
  EXPECT_TRUE(test::isClose(framePose(m, ws, m.end_effectors[1]).p, Vec3(-1.74, -1.44, 0), 1e-12, 0));
  // joint axes of arm A: J1 along x_B, J2 J3 along z_B, J4 along y_B, J5 along z_B, J6 along y_B
  const Vec3 expected[6] = {Vec3::UnitX(), Vec3::UnitZ(), Vec3::UnitZ(), Vec3::UnitY(), Vec3::UnitZ(), Vec3::UnitY()};
  for (int j = 0; j < 6; ++j)
    EXPECT_NEAR(std::abs(ws.axis[j].dot(expected[j])), 1.0, 1e-12) << "joint " << j + 1;
}

}  // namespace
}  // namespace rnsim

namespace rnsim {
namespace {

// a serial chain of 50,000 links loads (the tree walk is iterative: a recursive one overflowed
// the stack near 2,000 joints under ASan) with the subtree ranges and total mass of a chain
TEST(UrdfLarge, AFiftyThousandLinkChainLoads) {
  const int n = 50000;
  std::string t = "<robot name=\"chain\"><link name=\"base\"><inertial><mass value=\"100\"/>"
                  "<inertia ixx=\"10\" ixy=\"0\" ixz=\"0\" iyy=\"10\" iyz=\"0\" izz=\"10\"/></inertial></link>";
  for (int k = 0; k < n; ++k) {
    const std::string l = "l" + std::to_string(k), parent = k ? "l" + std::to_string(k - 1) : "base";
    t += "<link name=\"" + l + "\"><inertial><mass value=\"0.5\"/><inertia ixx=\"1e-3\" ixy=\"0\" ixz=\"0\" "
         "iyy=\"1e-3\" iyz=\"0\" izz=\"1e-3\"/></inertial></link>";
    // every other joint fixed: merging along a long chain too
    t += "<joint name=\"j" + std::to_string(k) + "\" type=\"" + (k % 2 ? "fixed" : "revolute") + "\"><parent link=\"" +
         parent + "\"/><child link=\"" + l + "\"/><origin xyz=\"0 0 0.01\"/><axis xyz=\"1 0 0\"/>"
         "<limit lower=\"-1\" upper=\"1\"/></joint>";
  }
  t += "</robot>";
  const Model m = parseUrdfString(t, "chain");
  EXPECT_EQ(m.njoints, n / 2);
  EXPECT_DOUBLE_EQ(m.total_mass, 100.0 + 0.5 * n);
  for (int i = 0; i < m.nb; ++i) ASSERT_EQ(m.subtree_end[i], m.nb) << i;  // a chain: every subtree runs to the end
  EXPECT_EQ(m.frames.size(), static_cast<std::size_t>(n + 1));
  EXPECT_EQ(m.frames.back().name, "l" + std::to_string(n - 1));
}

}  // namespace
}  // namespace rnsim

namespace rnsim {
namespace {

// URDF text must be UTF-8 (its names go into the HDF5 files, whose strings are UTF-8): a Latin-1
// 'café' is refused when the model loads, naming the line, the byte and its column (characters
// before it + 1), not after a whole plan when /model/urdf is written; valid UTF-8 names load
// unchanged
TEST(UrdfText, NotUtf8IsRefusedNamingLineByteAndColumn) {
  const std::string inertial =
      "<inertial><mass value='1'/><inertia ixx='1' ixy='0' ixz='0' iyy='1' iyz='0' izz='1'/></inertial>";
  auto robot = [&](const std::string& name, const std::string& link) {
    return "<robot name='" + name + "'>\n  <link name='" + link + "'>" + inertial + "</link>\n</robot>\n";
  };
  struct Case {
    const char* what;
    std::string text, message;
  };
  const Case cases[] = {
      {"Latin-1 e acute in a link name", robot("r", "caf\xE9"), "t.urdf:2: not valid UTF-8 (byte 0xE9 at column 18)"},
      {"after a two-byte character", robot("r", "\xC3\xA9t\xE9"), "t.urdf:2: not valid UTF-8 (byte 0xE9 at column 17)"},
      {"in the robot name, line 1", robot("caf\xE9", "base"), "t.urdf:1: not valid UTF-8 (byte 0xE9 at column 17)"},
      {"a lone continuation byte", robot("r", "a\x80"), "t.urdf:2: not valid UTF-8 (byte 0x80 at column 16)"},
      {"an overlong '/'", robot("r", "\xC0\xAF"), "t.urdf:2: not valid UTF-8 (byte 0xC0 at column 15)"},
      {"a UTF-16 surrogate", robot("r", "\xED\xA0\x80"), "t.urdf:2: not valid UTF-8 (byte 0xED at column 15)"},
      {"beyond U+10FFFF", robot("r", "\xF4\x90\x80\x80"), "t.urdf:2: not valid UTF-8 (byte 0xF4 at column 15)"},
      {"cut off at the end", robot("r", "base") + "<!-- \xE2\x82", "t.urdf:4: not valid UTF-8 (byte 0xE2 at column 6)"},
      {"a NUL byte", robot("r", std::string("a\0b", 3)), "t.urdf:2: contains a NUL byte (at column 16)"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    try {
      parseUrdfString(c.text, "t.urdf");
      ADD_FAILURE() << "loaded";
    } catch (const ModelError& e) {
      EXPECT_EQ(std::string(e.what()), c.message);
    }
  }
  // UTF-8 of every length loads, the names as written
  const Model m = parseUrdfString(robot("caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x9A\x80", "b\xC3\xA4se"), "t.urdf");
  EXPECT_EQ(m.name, "caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x9A\x80");
  EXPECT_EQ(m.body_names[0], "b\xC3\xA4se");
}

}  // namespace
}  // namespace rnsim
