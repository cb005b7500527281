// Model variations (setBodyInertia, scaleBodyInertia, addPointMass, setJointPlacement) against an
// independent path to the same robot: the URDF text edited to say the same thing and parsed again
// (a payload as an extra fixed link, which the parser merges into its parent body; a mount offset
// as the joint's new <origin>). After every edit the mass matrix (composite rigid bodies) and the
// bias and inverse dynamics (recursive Newton-Euler) must describe the same model:
// RNEA(qdd) - RNEA(0) = H qdd.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <random>

#include "engine/crba.hpp"
#include "engine/dynamics.hpp"
#include "engine/error.hpp"
#include "engine/kinematics.hpp"
#include "engine/urdf.hpp"
#include "tests/support/fixture.hpp"

namespace rnsim {
namespace {

struct Evaluated {
  MatX H;
  VecX bias, rnea;  // c(q, nu) and H nu' + c for a random nu'
};

Evaluated evaluate(const Model& m, std::mt19937& rng_in) {
  std::mt19937 rng = rng_in;  // the same state for both models of a comparison
  const test::RandomState s = test::randomState(m, rng);
  Workspace ws(m);
  DynamicsWorkspace dws(m);
  forwardKinematics(m, ws, s.base, s.q);
  computeMassMatrix(m, ws);
  computeBias(m, ws, dws, s.twist, s.qd);
  Evaluated e;
  e.H = ws.H;
  e.bias = dws.bias;
  std::normal_distribution<double> n(0.0, 1.0);
  VecX qdd(m.njoints);
  for (int j = 0; j < m.njoints; ++j) qdd[j] = n(rng);
  // inverse dynamics with the base wrench that makes the base acceleration zero: [w; tau] = H
  // [0; qdd] + c, checked below through the joint torques and base wrench
  inverseDynamics(m, ws, dws, s.twist, s.qd, qdd);
  // free floating: H [a0; qdd] + c = [0; tau]
  e.rnea = VecX(m.nv());
  e.rnea << dws.base_acceleration, qdd;
  VecX tau(m.nv());
  tau << Vec6::Zero(), dws.tau;
  // store the residual of the equations of motion (CRBA + RNEA bias against RNEA)
  e.rnea = e.H * e.rnea + e.bias - tau;
  return e;
}

// the composite-rigid-body mass matrix and the Newton-Euler bias/inverse dynamics agree
void expectConsistent(const Model& m, std::mt19937& rng, const std::string& what) {
  const Evaluated e = evaluate(m, rng);
  EXPECT_LT(e.rnea.cwiseAbs().maxCoeff(), 1e-9 * (1.0 + e.H.cwiseAbs().maxCoeff())) << what;
}

// the URDF text with a fixed child link of `mass` at `offset` from link `parent`
std::string withPayload(std::string urdf, const std::string& parent, double mass, const Vec3& offset) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "<joint name=\"payload_joint\" type=\"fixed\"><parent link=\"%s\"/><child link=\"payload\"/>"
                "<origin xyz=\"%.17g %.17g %.17g\" rpy=\"0 0 0\"/></joint>"
                "<link name=\"payload\"><inertial><origin xyz=\"0 0 0\"/><mass value=\"%.17g\"/>"
                "<inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial></link>\n",
                parent.c_str(), offset[0], offset[1], offset[2], mass);
  urdf.insert(urdf.rfind("</robot>"), buf);
  return urdf;
}

// the URDF text with joint's <origin xyz rpy/> composed with delta (origin * delta): the joint's
// placement in its URDF parent link, whatever fixed links lie between that link and the body
std::string withOriginTimes(std::string urdf, const std::string& joint, const Pose& delta) {
  const std::size_t j = urdf.find("<joint name=\"" + joint + "\"");
  EXPECT_NE(j, std::string::npos);
  const std::size_t o = urdf.find("<origin", j), e = urdf.find("/>", o);
  EXPECT_LT(o, urdf.find("</joint>", j)) << "the test needs an explicit <origin> in " << joint;
  const std::string tag = urdf.substr(o, e - o);
  auto attr = [&](const char* name) {
    Vec3 v = Vec3::Zero();
    const std::size_t a = tag.find(std::string(name) + "=\"");
    if (a != std::string::npos)
      std::sscanf(tag.c_str() + a + std::strlen(name) + 2, "%lf %lf %lf", &v[0], &v[1], &v[2]);
    return v;
  };
  const Vec3 xyz = attr("xyz"), rpy = attr("rpy");
  const Pose now = Pose{rotationFromRpy(rpy[0], rpy[1], rpy[2]), xyz} * delta;
  // R = Rz(yaw) Ry(pitch) Rx(roll)
  const Mat3& R = now.R;
  const double pitch = std::asin(-R(2, 0)), roll = std::atan2(R(2, 1), R(2, 2)),
               yaw = std::atan2(R(1, 0), R(0, 0));
  char buf[256];
  std::snprintf(buf, sizeof buf, "<origin xyz=\"%.17g %.17g %.17g\" rpy=\"%.17g %.17g %.17g\"",
                now.p[0], now.p[1], now.p[2], roll, pitch, yaw);
  urdf.replace(o, e - o, buf);
  return urdf;
}

class ModelEdit : public ::testing::TestWithParam<std::string> {};

TEST_P(ModelEdit, PayloadEqualsAFixedLinkInTheUrdf) {
  Model m = test::loadModel(GetParam());
  const int ee = m.end_effectors.front();
  const std::string link = m.frames[ee].name;
  const Vec3 offset(0.05, -0.02, 0.11);
  const Model ref = parseUrdfString(withPayload(m.urdf_text, link, 7.5, offset));
  addPointMass(m, ee, 7.5, offset);
  EXPECT_NEAR(m.total_mass, ref.total_mass, 1e-12 * ref.total_mass);
  ASSERT_EQ(m.edits.size(), 1u);
  std::mt19937 rng(3);
  for (int k = 0; k < 3; ++k) {
    const Evaluated a = evaluate(m, rng), b = evaluate(ref, rng);
    EXPECT_TRUE(test::isClose(a.H, b.H, 1e-12, 1e-10));
    EXPECT_TRUE(test::isClose(a.bias, b.bias, 1e-10, 1e-9));
    expectConsistent(m, rng, "payload");
    rng.discard(100);
  }
}

TEST_P(ModelEdit, MountOffsetEqualsTheEditedOriginInTheUrdf) {
  Model m = test::loadModel(GetParam());
  const int j = m.arms.back().first_joint;
  const Pose delta{rotationFromRpy(0.1, -0.2, 0.3), Vec3(0.03, 0.01, -0.02)};
  const Model ref = parseUrdfString(withOriginTimes(m.urdf_text, m.joint_names[j], delta));
  setJointPlacement(m, j, m.joint_placement[j] * delta);
  // the edited placement is not a quarter-turn permutation: the general path must be used
  EXPECT_LT(m.placement_perm[j][0], 0);
  std::mt19937 rng(5);
  for (int k = 0; k < 3; ++k) {
    const Evaluated a = evaluate(m, rng), b = evaluate(ref, rng);
    EXPECT_TRUE(test::isClose(a.H, b.H, 1e-12, 1e-10));
    EXPECT_TRUE(test::isClose(a.bias, b.bias, 1e-10, 1e-9));
    expectConsistent(m, rng, "mount offset");
    rng.discard(100);
  }
}

TEST_P(ModelEdit, ScaledBaseChangesOnlyTheBaseBlockByTheBaseInertia) {
  // H is linear in the body inertias: scaling the base by s adds (s - 1) times the base's own
  // spatial inertia to the 6x6 base block and changes nothing else
  const Model m0 = test::loadModel(GetParam());
  Model m = m0;
  scaleBodyInertia(m, 0, 1.5);
  EXPECT_NEAR(m.total_mass, m0.total_mass + 0.5 * m0.mass[0], 1e-12 * m.total_mass);
  std::mt19937 rng(9);
  const Evaluated a = evaluate(m, rng), b = evaluate(m0, rng);
  // the base's spatial inertia about the base origin, world axes, from the base pose alone
  std::mt19937 r2(9);
  const test::RandomState s = test::randomState(m0, r2);
  const Mat3 R = rotationFromQuaternion(s.base.quaternion);
  const Vec3 c = R * m0.com[0];
  Mat6 Ib = Mat6::Zero();  // [P; L_o] = Ib [v0; w0] for the base alone
  Ib.topLeftCorner<3, 3>() = m0.mass[0] * Mat3::Identity();
  Ib.topRightCorner<3, 3>() = -m0.mass[0] * skew(c);
  Ib.bottomLeftCorner<3, 3>() = m0.mass[0] * skew(c);
  Ib.bottomRightCorner<3, 3>() = R * m0.inertia[0] * R.transpose() + parallelAxis(m0.mass[0], c);
  MatX expected = b.H;
  expected.topLeftCorner<6, 6>() += 0.5 * Ib;
  EXPECT_TRUE(test::isClose(a.H, expected, 1e-10, 1e-12));
  expectConsistent(m, rng, "scaled base");
}

TEST_P(ModelEdit, FullInertiaTensorOnADiagonalBodyKeepsMassMatrixAndBiasConsistent) {
  // the fast path of the composite inertia for diagonal tensors must not outlive the edit
  Model m = test::loadModel(GetParam());
  int body = -1;
  for (int i = 1; i < m.nb && body < 0; ++i)
    if (m.inertia_is_diagonal[i] && m.mass[i] > 0.0) body = i;
  if (body < 0) body = 1;
  Mat3 I = m.inertia[body];
  I(0, 1) = I(1, 0) = 0.2 * std::sqrt(I(0, 0) * I(1, 1));
  I(1, 2) = I(2, 1) = -0.1 * std::sqrt(I(1, 1) * I(2, 2));
  setBodyInertia(m, body, m.mass[body], m.com[body], I);
  EXPECT_FALSE(m.inertia_is_diagonal[body]);
  std::mt19937 rng(13);
  for (int k = 0; k < 3; ++k) {
    expectConsistent(m, rng, "full tensor");
    rng.discard(100);
  }
}

TEST_P(ModelEdit, BadValuesThrowAndLeaveTheModelUnchanged) {
  Model m = test::loadModel(GetParam());
  const Model before = m;
  EXPECT_THROW(setBodyInertia(m, 0, -1.0, Vec3::Zero(), Mat3::Identity()), ModelError);
  EXPECT_THROW(setBodyInertia(m, 0, 1.0, Vec3::Zero(), -Mat3::Identity()), ModelError);
  Mat3 asym = Mat3::Identity();
  asym(0, 1) = 0.5;
  EXPECT_THROW(setBodyInertia(m, 0, 1.0, Vec3::Zero(), asym), ModelError);
  EXPECT_THROW(setBodyInertia(m, m.nb, 1.0, Vec3::Zero(), Mat3::Identity()), ModelError);
  EXPECT_THROW(scaleBodyInertia(m, 0, 0.0), ModelError);
  EXPECT_THROW(addPointMass(m, -1, 1.0, Vec3::Zero()), ModelError);
  EXPECT_THROW(addPointMass(m, 0, std::nan(""), Vec3::Zero()), ModelError);
  Pose bad;
  bad.R(0, 0) = 2.0;
  EXPECT_THROW(setJointPlacement(m, 0, bad), ModelError);
  EXPECT_EQ(m.total_mass, before.total_mass);
  EXPECT_TRUE(m.edits.empty());
  for (int i = 0; i < m.nb; ++i) EXPECT_EQ(m.inertia[i], before.inertia[i]);
}

INSTANTIATE_TEST_SUITE_P(ShippedModels, ModelEdit, ::testing::ValuesIn(test::shippedModels()),
                         test::modelParamName);

}  // namespace
}  // namespace rnsim
