// Which joints take part in the motion, and how fast: locked joints (against a hand-written URDF
// with the joint fixed at the same pose), <mimic> followers (the projection against an independent
// reduced-coordinate one: the coupling times the mimic map T, its null space by SVD), user-defined
// RNS blocks (the model's own arms named by the user give the same plan; a block across two
// subtrees against an SVD projection of its gathered columns; joints in no block stay still),
// tf auto (the chosen tf against a finely sampled rerun) and the limit-avoiding null-space term
// (still reactionless, theta'' against finite differences, the path independent of tf).
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <regex>

#include "engine/crba.hpp"
#include "engine/error.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"
#include "engine/reactionless_ode.hpp"
#include "engine/urdf.hpp"
#include "planning/planner.hpp"
#include "planning/simulation.hpp"
#include "tests/support/fixture.hpp"

namespace rnsim {
namespace {

std::string readText(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  EXPECT_NE(f, nullptr) << path;
  std::string s;
  char buf[4096];
  std::size_t n;
  while (f && (n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  if (f) std::fclose(f);
  return s;
}

std::string paperText() { return readText(test::sourcePath("models/paper_dual6dof.urdf")); }

// the text of <joint name="NAME" ...> ... </joint>
std::pair<std::size_t, std::size_t> jointElement(const std::string& t, const std::string& name) {
  const std::size_t b = t.find("<joint name=\"" + name + "\"");
  EXPECT_NE(b, std::string::npos) << name;
  const std::size_t e = t.find("</joint>", b) + 8;
  return {b, e};
}

MatX massMatrix(const Model& m, const VecX& q) {
  Workspace ws(m);
  forwardKinematics(m, ws, BasePose{}, q);
  computeMassMatrix(m, ws);
  return ws.H;
}

PlanConfig plan(std::vector<double> q0, std::vector<double> qf, double tf = 4.0) {
  PlanConfig c;
  c.q0 = std::move(q0);
  c.qf = std::move(qf);
  c.tf = tf;
  c.max_segments = 3;
  c.sample_dt = 0.1;
  c.integrator.rtol = 1e-11;
  c.integrator.atol = 1e-13;
  return c;
}

const std::vector<double> kQ0 = {0, 0.3, -0.2, 0.1, 0.2, 0, 0, -0.3, 0.2, 0.1, 0.2, 0};
const std::vector<double> kQf = {0.5, 0.6, 0.1, 0.3, -0.2, 0.4, -0.4, 0.2, -0.3, 0.5, 0.1, -0.2};

// ---- locked joints ----

TEST(LockedJoint, EqualsTheHandWrittenModelWithTheJointFixedAtItsValue) {
  const double v = 0.4;
  const Model locked = parseUrdfString(paperText(), "paper", UrdfOptions{{{"arm_b_joint3", v}}});
  // by hand: the joint becomes fixed, its origin times the rotation about its axis (z) by v
  std::string t = paperText();
  const auto [b, e] = jointElement(t, "arm_b_joint3");
  const std::string element = t.substr(b, e - b);
  const std::size_t rpy = element.find("rpy=\"");
  ASSERT_NE(rpy, std::string::npos);
  double r = 0, p = 0, y = 0;
  ASSERT_EQ(std::sscanf(element.c_str() + rpy + 5, "%lf %lf %lf", &r, &p, &y), 3);
  const Mat3 R = rotationFromRpy(r, p, y) * Eigen::AngleAxisd(v, Vec3::UnitZ()).toRotationMatrix();
  const Vec3 ypr = R.eulerAngles(2, 1, 0);  // R = Rz(yaw) Ry(pitch) Rx(roll), the URDF's rpy order
  std::string fixed = element;
  fixed.replace(fixed.find("type=\"revolute\""), 15, "type=\"fixed\"");
  const std::size_t q1 = fixed.find("rpy=\"") + 5, q2 = fixed.find('"', q1);
  char buf[200];
  std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g", ypr[2], ypr[1], ypr[0]);
  fixed.replace(q1, q2 - q1, buf);
  t.replace(b, e - b, fixed);
  const Model hand = parseUrdfString(t, "hand");
  ASSERT_EQ(locked.njoints, 11);
  ASSERT_EQ(hand.njoints, 11);
  EXPECT_EQ(locked.joint_names, hand.joint_names);
  ASSERT_EQ(locked.locked.size(), 1u);
  EXPECT_EQ(locked.locked[0].first, "arm_b_joint3");
  EXPECT_EQ(locked.locked[0].second, v);
  std::mt19937 rng(7);
  for (int k = 0; k < 4; ++k) {
    const VecX q = test::randomState(locked, rng).q;
    const MatX H = massMatrix(hand, q);
    EXPECT_TRUE(test::isClose(massMatrix(locked, q), H, 1e-12 * H.cwiseAbs().maxCoeff(), 0.0));
  }
  // the same plan to rounding at every sample, the segment ends included (each is a step end:
  // the planner stops its steps there, so no end is interpolated inside a step across the
  // quartic profile's kink, where it agreed only to 2e-9)
  std::vector<double> q0 = kQ0, qf = kQf;
  q0.erase(q0.begin() + 8);
  qf.erase(qf.begin() + 8);
  const PlanResult a = runPlan(locked, plan(q0, qf)), h = runPlan(hand, plan(q0, qf));
  ASSERT_EQ(a.state.size(), h.state.size());
  for (std::size_t i = 0; i < a.state.size(); ++i)
    ASSERT_TRUE(test::isClose(a.state[i], h.state[i], 1e-12, 0.0)) << "sample " << i;
  EXPECT_EQ(a.stop_reason, h.stop_reason);
}

TEST(LockedJoint, BadLocksNameTheJointAndTheProblem) {
  const std::string text = paperText();
  auto message = [&](const std::map<std::string, double>& locked) {
    try {
      parseUrdfString(text, "paper.urdf", UrdfOptions{locked});
    } catch (const ModelError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({{"nosuch", 0.0}}).find("paper.urdf: locked joint 'nosuch': no such joint"), std::string::npos);
  EXPECT_NE(message({{"arm_a_joint1", 4.0}}).find("locked joint 'arm_a_joint1': value 4 is outside its limits"),
            std::string::npos);
  EXPECT_NE(message({{"arm_a_joint1", std::nan("")}}).find("is not a finite number"), std::string::npos);
  EXPECT_NE(message({{"arm_a_ee_joint", 0.0}}).find("is a fixed joint already"), std::string::npos)
      << message({{"arm_a_ee_joint", 0.0}});
}

// ---- mimic joints ----

// paper_dual6dof with arm_b_joint6 following arm_b_joint5: q6 = -0.5 q5 + 0.1
std::string mimicText() {
  std::string t = paperText();
  const auto [b, e] = jointElement(t, "arm_b_joint6");
  t.insert(e - 8, "<mimic joint=\"arm_b_joint5\" multiplier=\"-0.5\" offset=\"0.1\"/>");
  return t;
}

TEST(MimicJoint, TheProjectionIsTheNullSpaceOfTheCouplingTimesTheMimicMap) {
  const Model m = parseUrdfString(mimicText(), "mimic");
  ASSERT_EQ(m.mimic_leader[11], 10);
  EXPECT_EQ(m.mimic_multiplier[11], -0.5);
  EXPECT_EQ(m.mimic_offset[11], 0.1);
  // T: 12 joints from 11 independent coordinates
  MatX T = MatX::Zero(12, 11);
  for (int j = 0; j < 11; ++j) T(j, j) = 1.0;
  T(11, 10) = -0.5;
  std::mt19937 rng(3);
  for (const CouplingKind kind : {CouplingKind::Angular, CouplingKind::Full}) {
    for (const RnsMode mode : {RnsMode::PerArm, RnsMode::Combined}) {
      RnsOptions o;
      o.mode = mode;
      o.coupling = kind;
      RnsWorkspace rws(m, o);
      Workspace ws(m);
      for (int k = 0; k < 3; ++k) {
        const test::RandomState s = test::randomState(m, rng);
        forwardKinematics(m, ws, BasePose{}, s.q);
        computeCoupling(m, ws);
        VecX th(12);
        projectReactionNullSpace(m, ws, rws, s.qd, th);
        // independent: per block, P = I - A^+ A of the reduced coupling by SVD
        const MatX A = (kind == CouplingKind::Angular ? MatX(ws.Ht_bm) : MatX(ws.Hbm)) * T;
        const VecX z = s.qd.head(11);
        VecX phi = z;
        auto project = [&](int first, int size) {
          const MatX Ab = A.middleCols(first, size);
          Eigen::JacobiSVD<MatX> svd(Ab, Eigen::ComputeFullV);
          const int rank = static_cast<int>((svd.singularValues().array() > 1e-12 * svd.singularValues()[0]).count());
          const MatX V = svd.matrixV().leftCols(rank);
          phi.segment(first, size) -= V * (V.transpose() * z.segment(first, size));
        };
        if (mode == RnsMode::PerArm) {
          project(0, 6);
          project(6, 5);
        } else {
          project(0, 11);
        }
        const VecX expected = T * phi;
        EXPECT_TRUE(test::isClose(th, expected, 1e-12 * z.norm(), 0.0)) << toString(mode) << " " << toString(kind);
        EXPECT_NEAR(th[11], -0.5 * th[10], 1e-15 * std::abs(th[10]) + 1e-300);
      }
    }
  }
}

TEST(MimicJoint, APlanKeepsTheFollowerOnItsLeaderAndTheBaseStill) {
  const Model m = parseUrdfString(mimicText(), "mimic");
  // the independent joints only: the follower's values are filled in
  std::vector<double> q0 = kQ0, qf = kQf;
  q0.pop_back();
  qf.pop_back();
  const PlanResult r = runPlan(m, plan(q0, qf));
  ASSERT_GT(r.state.size(), 10u);
  for (const VecX& y : r.state) {
    const VecX q = y.tail(12);
    EXPECT_NEAR(q[11], -0.5 * q[10] + 0.1, 1e-12);
  }
  EXPECT_LT(r.max_angular_momentum, 1e-10);
  EXPECT_LT(r.max_attitude_deviation, 1e-10);
  // a follower value off its relation is refused, naming the joint
  std::vector<double> bad = kQ0;
  bad[11] = 0.7;
  try {
    runPlan(m, plan(bad, kQf));
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("q0: joint 'arm_b_joint6' mimics 'arm_b_joint5'"), std::string::npos) << e.what();
  }
}

// a follower 3e-9 off its relation: the message's numbers read back to the relation's value and
// the value given (which agree to 6 digits), with the difference and the tolerance
TEST(MimicJoint, TheRefusalShowsValuesThatDifferAndTheTolerance) {
  const Model m = parseUrdfString(mimicText(), "mimic");
  std::vector<double> bad = kQ0;
  bad[10] = 0.123456789;
  const double want = -0.5 * bad[10] + 0.1;
  bad[11] = want + 3e-9;
  try {
    runPlan(m, plan(bad, kQf));
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    std::smatch g;
    ASSERT_TRUE(std::regex_search(msg, g, std::regex(R"(= (\S+)\), got (\S+) \(off by (\S+), more than 1e-09 max\(1, \|(\S+)\|\)\))")))
        << msg;
    EXPECT_NEAR(std::stod(g[1]), want, 1e-16);
    EXPECT_EQ(std::stod(g[2]), bad[11]);  // the value given, exactly
    EXPECT_NE(g[1].str(), g[2].str());
    EXPECT_NEAR(std::stod(g[3]), 3e-9, 1e-14);
    EXPECT_EQ(g[4].str(), g[1].str());
  }
  // the tolerance: 1e-9 relative to max(1, |value|) (a value 5.1 here: 4e-9 off is inside)
  std::vector<double> q = kQ0;
  q[10] = 0.123456789;
  for (const auto& [off, refused] : {std::pair{0.9e-9, false}, std::pair{1.1e-9, true}}) {
    q[11] = want + off;
    EXPECT_EQ(offItsLeader(m, 11, q), refused) << off;
  }
  q[10] = -10.0;
  for (const auto& [off, refused] : {std::pair{4e-9, false}, std::pair{6e-9, true}}) {
    q[11] = 5.1 + off;
    EXPECT_EQ(offItsLeader(m, 11, q), refused) << off;
  }
}

// simulate's q0_offset on a mimic model: given for the independent joints, the follower starts
// off by its multiplier times its leader's offset (no mimic offset: it is a change), the same
// run as the offset written out for every joint; a wrong count names both counts
TEST(MimicJoint, AStartOffsetForTheIndependentJointsMovesTheFollowerWithItsLeader) {
  const Model m = parseUrdfString(mimicText(), "mimic");
  std::vector<double> q0 = kQ0, qf = kQf;
  q0.pop_back();
  qf.pop_back();
  PlanConfig pc = plan(q0, qf);
  pc.max_segments = 1;
  const PlanResult r = runPlan(m, pc);
  const PlannedMotion motion = plannedMotionOf(pc.resolvedFor(m), r);
  SimulateConfig sc;
  sc.kp = 100.0;
  sc.kd = 20.0;
  std::vector<double> some(11, 0.0);
  some[10] = 0.02;  // the leader arm_b_joint5
  sc.initial_joint_offset = some;
  const SimulateResult a = runSimulation(m, motion, sc);
  std::vector<double> all = some;
  all.push_back(-0.5 * 0.02);
  sc.initial_joint_offset = all;
  const SimulateResult b = runSimulation(m, motion, sc);
  ASSERT_GT(a.state.size(), 2u);
  ASSERT_EQ(a.state.size(), b.state.size());
  const VecX q_start = a.state.front().segment(7, 12);
  EXPECT_DOUBLE_EQ(q_start[10] - r.state.front().tail(12)[10], 0.02);
  EXPECT_DOUBLE_EQ(q_start[11] - r.state.front().tail(12)[11], -0.01);
  for (std::size_t k = 0; k < a.state.size(); ++k) EXPECT_EQ(a.state[k], b.state[k]) << k;
  // one per joint with the follower's off multiplier x its leader's: refused, naming both, as plan
  // refuses such a q0 (here 1e-6 off the relation: beyond plan's 1e-9 tolerance)
  all.back() += 1e-6;
  sc.initial_joint_offset = all;
  try {
    runSimulation(m, motion, sc);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("q0_offset: joint 'arm_b_joint6' mimics 'arm_b_joint5' (its offset = -0.5 x the "
                                         "offset of 'arm_b_joint5' = -0.01), got -0.009999"),
              std::string::npos)
        << e.what();
  }
  all.back() = -0.5 * 0.02 + 1e-12;  // within the tolerance: accepted
  sc.initial_joint_offset = all;
  EXPECT_NO_THROW(initialJointOffset(m, sc));
  sc.initial_joint_offset = {0.1, 0.2};
  try {
    runSimulation(m, motion, sc);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("q0_offset: expected 12 joint values for mimic (or 11, one per joint that "
                                         "mimics none), got 2"),
              std::string::npos)
        << e.what();
  }
}

// a plan stopped at a mimic follower's limit (odd_two_arms with r_j4 = -0.5 r_j3 + 0.1 limited to
// [-0.2, 0.2]) ends on it with its leader where it puts it: the relation kept, every joint inside
// its limits, and the end (the joints that mimic none) a valid start for the next plan
TEST(MimicJoint, AStopAtAFollowersLimitEndsOnItWithItsLeader) {
  std::string text = readText(test::sourcePath("tests/models/odd_two_arms.urdf"));
  const std::string follower = "<limit lower=\"-2\" upper=\"2\" velocity=\"1.0\" effort=\"60\"/>\n    <mimic";
  const std::size_t at = text.find(follower);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, follower.size(), "<limit lower=\"-0.2\" upper=\"0.2\" velocity=\"1.0\" effort=\"60\"/>\n    <mimic");
  const Model m = parseUrdfString(text, "mimic_limited");
  PlanConfig cfg = plan({0, 0, 0.1, 0, 0, 0.6}, {1, -1, 0.2, 1, -1, 0.0});
  cfg.rns = RnsMode::Combined;
  cfg.max_segments = 1;
  const PlanResult r = runPlan(m, cfg);
  ASSERT_EQ(r.stop_reason, StopReason::JointLimit);
  const int f = m.njoints - 1, l = m.mimic_leader[f];
  ASSERT_GE(l, 0);
  EXPECT_EQ(r.limit_joint, f);
  EXPECT_TRUE(r.limit_upper);
  const VecX q = r.state.back().tail(m.njoints);
  EXPECT_EQ(q[f], 0.2);
  EXPECT_NEAR(q[f], -0.5 * q[l] + 0.1, 1e-15);
  for (int j = 0; j < m.njoints; ++j) {
    EXPECT_GE(q[j], m.lower[j]) << j;
    EXPECT_LE(q[j], m.upper[j]) << j;
  }
  std::vector<double> next;
  for (int j = 0; j < m.njoints; ++j)
    if (m.mimic_leader[j] < 0) next.push_back(q[j]);
  EXPECT_NO_THROW(runPlan(m, plan(next, {1, -1, 0.2, 1, -1, 0.0})));
}

// the leader range cutToFollowersLimits gives puts each follower inside its limits as every
// joint-value input computes it (multiplier x leader + offset, mimicValue), at both ends of the
// range, which stays within a few roundings of (limit - offset) / multiplier: the division alone
// can round so that the product lands one unit past the limit (then a plan's end on that limit,
// given as the joints that mimic none, was refused as q0)
TEST(MimicJoint, TheLeaderRangeKeepsItsFollowersInsideAfterRounding) {
  Model m = test::loadModel(test::sourcePath("tests/models/odd_two_arms.urdf"));
  const int f = m.njoints - 1, l = m.mimic_leader[f];
  ASSERT_GE(l, 0);
  std::mt19937_64 rng(16);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int rounded_past = 0;
  for (int i = 0; i < 2000; ++i) {
    const double k = (u(rng) < 0.0 ? -1.0 : 1.0) * std::exp(2.0 * u(rng)), off = 0.7 * u(rng);
    const double c = u(rng), w = 0.05 + std::abs(u(rng));
    m.mimic_multiplier[f] = k;
    m.mimic_offset[f] = off;
    m.lower[f] = c - w;
    m.upper[f] = c + w;
    double lo = -1e3, hi = 1e3;
    cutToFollowersLimits(m, l, lo, hi);
    ASSERT_LE(lo, hi);
    double exact_lo = (m.lower[f] - off) / k, exact_hi = (m.upper[f] - off) / k;
    if (k < 0.0) std::swap(exact_lo, exact_hi);
    for (const double a : {exact_lo, exact_hi}) {
      const double v = k * a + off;
      rounded_past += v < m.lower[f] || v > m.upper[f];
    }
    for (const double x : {lo, hi}) {
      std::vector<double> q(static_cast<std::size_t>(m.njoints), 0.0);
      q[static_cast<std::size_t>(l)] = x;
      const double v = mimicValue(m, f, q);
      EXPECT_GE(v, m.lower[f]) << "k " << k << " off " << off << " leader " << x;
      EXPECT_LE(v, m.upper[f]) << "k " << k << " off " << off << " leader " << x;
    }
    EXPECT_NEAR(lo, exact_lo, 1e-14 * std::max(1.0, std::abs(exact_lo)));
    EXPECT_NEAR(hi, exact_hi, 1e-14 * std::max(1.0, std::abs(exact_hi)));
  }
  EXPECT_GT(rounded_past, 0);  // the draws include bounds the division rounds past the limits
}

// the same at a plan's end: a follower of a follower (r_j5 -> r_j4 -> r_j3, so r_j5 = -1.5 r_j3 +
// 0.25 composed, limited to [-0.4, 0.4]) stops the plan on its lower limit, where -1.5 x the
// leader's (-0.4 - 0.25) / -1.5 + 0.25 rounds to -0.4000000000000001: the leader ends where the
// follower is inside, and the joints that mimic none are a valid start for the next plan
TEST(MimicJoint, AStopAtAChainedFollowersLimitIsAValidStart) {
  std::string text = readText(test::sourcePath("tests/models/odd_two_arms.urdf"));
  const std::size_t end = text.find("</robot>");
  ASSERT_NE(end, std::string::npos);
  text.insert(end,
              "  <link name=\"r_link5\"><inertial><origin xyz=\"0.05 0 0\"/><mass value=\"0.5\"/>\n"
              "    <inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.001\" iyz=\"0\"\n"
              "      izz=\"0.001\"/></inertial></link>\n"
              "  <joint name=\"r_j5\" type=\"revolute\"><parent link=\"r_link4\"/><child link=\"r_link5\"/>\n"
              "    <origin xyz=\"0.1 0 0\" rpy=\"0 0 0\"/><axis xyz=\"0 1 0\"/>\n"
              "    <limit lower=\"-0.4\" upper=\"0.4\" velocity=\"1.0\" effort=\"60\"/>\n"
              "    <mimic joint=\"r_j4\" multiplier=\"3\" offset=\"-0.05\"/></joint>\n");
  const Model m = parseUrdfString(text, "mimic_chain_limited");
  const int f = m.njoints - 1, l = m.mimic_leader[f];
  ASSERT_EQ(m.joint_names[f], "r_j5");
  ASSERT_EQ(m.joint_names[l], "r_j3");
  PlanConfig cfg;
  cfg.q0 = {-1.5164691829034138, -1.7737598203426619, 0.18721991923134546, 2.401850027304685, 1.3617421091171593,
            -0.08210629495384714};
  cfg.qf = {1.6307762590761055, -1.7337459760311071, 0.07555044340963614, -1.2422000839786864, -1.0378424297666617,
            0.3457486726638468};
  cfg.rns = RnsMode::Combined;
  cfg.max_segments = 3;
  const PlanResult r = runPlan(m, cfg);
  ASSERT_EQ(r.stop_reason, StopReason::JointLimit);
  EXPECT_EQ(r.limit_joint, f);
  EXPECT_FALSE(r.limit_upper);
  const VecX q = r.state.back().tail(m.njoints);
  EXPECT_NEAR(q[f], -0.4, 1e-15);
  std::vector<double> next;
  for (int j = 0; j < m.njoints; ++j)
    if (m.mimic_leader[j] < 0) next.push_back(q[j]);
  PlanConfig again = cfg;
  again.q0 = next;
  const std::vector<double> full = jointValuesFor(m, next, "q0");
  for (int j = 0; j < m.njoints; ++j) {
    EXPECT_GE(full[static_cast<std::size_t>(j)], m.lower[j]) << m.joint_names[j];
    EXPECT_LE(full[static_cast<std::size_t>(j)], m.upper[j]) << m.joint_names[j];
  }
  EXPECT_NO_THROW(again.resolvedFor(m).validate(m));
}

// theta'' of the reactionless ODE against the central difference of theta' along the flow
// (one RK4 step of +-h from (t, y)), for an ODE built from these options
void expectAccelerationMatchesFiniteDifferences(const Model& m, const ReactionlessOptions& o, const VecX& q0,
                                                const VecX& goal, double t) {
  ReactionlessOde ode(m, o);
  const int n = m.njoints;
  ode.setSegment(0.0, 2.0, q0, goal);
  // a state along the solution: integrate from 0 to t with fine RK4
  VecX y(ode.size());
  y << Vec3::Zero(), Vec4(1, 0, 0, 0), q0;
  auto f = [&](double tt, const VecX& yy) {
    VecX d(yy.size());
    ode.rates(tt, yy.data(), d.data());
    return d;
  };
  auto rk4 = [&](double tt, const VecX& yy, double h) {
    const VecX k1 = f(tt, yy), k2 = f(tt + h / 2, yy + h / 2 * k1), k3 = f(tt + h / 2, yy + h / 2 * k2),
               k4 = f(tt + h, yy + h * k3);
    return VecX(yy + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4));
  };
  const int steps = 400;
  for (int k = 0; k < steps; ++k) y = rk4(k * t / steps, y, t / steps);
  VecX qdd(n);
  ode.jointAcceleration(t, y.data(), qdd);
  const double h = 1e-4;
  const VecX plus = f(t + h, rk4(t, y, h)).tail(n), minus = f(t - h, rk4(t, y, -h)).tail(n);
  const VecX fd = (plus - minus) / (2 * h);
  EXPECT_TRUE(test::isClose(qdd, fd, 1e-6 * fd.norm(), 0.0));
}

TEST(MimicJoint, JointAccelerationMatchesFiniteDifferences) {
  const Model m = parseUrdfString(mimicText(), "mimic");
  VecX q0 = Eigen::Map<const VecX>(kQ0.data(), 12), qf = Eigen::Map<const VecX>(kQf.data(), 12);
  q0[11] = -0.5 * q0[10] + 0.1;
  qf[11] = -0.5 * qf[10] + 0.1;
  for (const RnsMode mode : {RnsMode::PerArm, RnsMode::Combined}) {
    ReactionlessOptions o;
    o.rns.mode = mode;
    expectAccelerationMatchesFiniteDifferences(m, o, q0, qf, 0.7);
  }
}

TEST(MimicJoint, BadRelationsAreRefusedAtLoad) {
  auto message = [&](const std::string& mimic) {
    std::string t = paperText();
    const auto [b, e] = jointElement(t, "arm_b_joint6");
    t.insert(e - 8, mimic);
    try {
      parseUrdfString(t, "m.urdf");
    } catch (const ModelError& err) {
      return std::string(err.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("<mimic joint=\"nosuch\"/>").find("<mimic joint='nosuch'>: no such joint"), std::string::npos);
  EXPECT_NE(message("<mimic joint=\"arm_b_joint6\"/>").find("cannot mimic itself"), std::string::npos);
  EXPECT_NE(message("<mimic joint=\"arm_b_ee_joint\"/>").find("the leader is a fixed joint"), std::string::npos)
      << message("<mimic joint=\"arm_b_ee_joint\"/>");
  EXPECT_NE(message("<mimic joint=\"arm_b_joint5\" multiplier=\"x\"/>").find("'x' is not a number"), std::string::npos);
  // a chain resolves to the independent leader, relations composed
  std::string t = mimicText();
  const auto [b, e] = jointElement(t, "arm_b_joint5");
  t.insert(e - 8, "<mimic joint=\"arm_b_joint4\" multiplier=\"2\" offset=\"0.3\"/>");
  const Model m = parseUrdfString(t, "chain");
  EXPECT_EQ(m.mimic_leader[11], 9);
  EXPECT_EQ(m.mimic_multiplier[11], -1.0);           // -0.5 * 2
  EXPECT_DOUBLE_EQ(m.mimic_offset[11], 0.1 - 0.15);  // 0.1 + -0.5 * 0.3
  // locking the leader locks its follower at the relation's value
  const Model lk = parseUrdfString(mimicText(), "m", UrdfOptions{{{"arm_b_joint5", 0.4}}});
  ASSERT_EQ(lk.locked.size(), 2u);
  EXPECT_EQ(lk.njoints, 10);
  EXPECT_DOUBLE_EQ(lk.locked[1].second, -0.5 * 0.4 + 0.1);
  EXPECT_THROW(parseUrdfString(mimicText(), "m", UrdfOptions{{{"arm_b_joint6", 0.4}}}), ModelError);
}

// ---- user-defined RNS blocks ----

TEST(UserArms, TheModelsOwnArmsNamedByTheUserGiveTheSamePlan) {
  const Model m = test::loadModel("paper_dual6dof.urdf");
  const PlanResult ref = runPlan(m, plan(kQ0, kQf));
  PlanConfig c = plan(kQ0, kQf);
  c.arms = parseArmDefinitions("a=arm_a_joint1..arm_a_joint6;b=arm_b_joint6,arm_b_joint1,arm_b_joint2,arm_b_joint3,arm_b_joint4,arm_b_joint5", "test");
  const PlanResult r = runPlan(m, c);
  ASSERT_EQ(r.state.size(), ref.state.size());
  EXPECT_TRUE(test::isClose(r.state.back(), ref.state.back(), 1e-14, 0.0));
  // one block of all joints, per arm, is the combined mode
  c.arms = parseArmDefinitions("all=arm_a_joint1..arm_a_joint6,arm_b_joint1..arm_b_joint6", "test");
  PlanConfig comb = plan(kQ0, kQf);
  comb.rns = RnsMode::Combined;
  const PlanResult x = runPlan(m, c), y = runPlan(m, comb);
  ASSERT_EQ(x.state.size(), y.state.size());
  EXPECT_TRUE(test::isClose(x.state.back(), y.state.back(), 1e-14, 0.0));
}

TEST(UserArms, ABlockAcrossTwoSubtreesProjectsItsGatheredColumnsAndTheRestStaysStill) {
  const Model m = test::loadModel("tri_arm.urdf");
  const int a1 = m.jointIndex("arm_a_joint1");
  std::vector<int> block = {a1};
  for (int k = 1; k <= 4; ++k) block.push_back(m.jointIndex("arm_b_joint" + std::to_string(k)));
  for (const CouplingKind kind : {CouplingKind::Angular, CouplingKind::Full}) {
    RnsOptions o;
    o.coupling = kind;
    o.blocks = {block};
    RnsWorkspace rws(m, o);
    ASSERT_EQ(rws.blocks.size(), 1u);
    EXPECT_FALSE(rws.blocks[0].contiguous);
    EXPECT_EQ(static_cast<int>(rws.still.size()), m.njoints - 5);
    Workspace ws(m);
    std::mt19937 rng(11);
    const test::RandomState s = test::randomState(m, rng);
    forwardKinematics(m, ws, BasePose{}, s.q);
    computeCoupling(m, ws);
    VecX th(m.njoints);
    projectReactionNullSpace(m, ws, rws, s.qd, th);
    const MatX all = kind == CouplingKind::Angular ? MatX(ws.Ht_bm) : MatX(ws.Hbm);
    MatX A(all.rows(), 5);
    VecX z(5);
    for (int k = 0; k < 5; ++k) {
      A.col(k) = all.col(block[k]);
      z[k] = s.qd[block[k]];
    }
    Eigen::JacobiSVD<MatX> svd(A, Eigen::ComputeFullV);
    const int rank = static_cast<int>((svd.singularValues().array() > 1e-12 * svd.singularValues()[0]).count());
    const MatX V = svd.matrixV().leftCols(rank);
    const VecX expected = z - V * (V.transpose() * z);
    for (int k = 0; k < 5; ++k) EXPECT_NEAR(th[block[k]], expected[k], 1e-12 * z.norm()) << k;
    for (const int j : rws.still) EXPECT_EQ(th[j], 0.0);
    // reactionless: the coupling of the whole motion vanishes
    EXPECT_LT((all * th).norm(), 1e-12 * all.norm() * z.norm());
  }
}

TEST(UserArms, BadArmsAreRefusedNamingTheArmAndTheJoint) {
  const Model m = test::loadModel("paper_dual6dof.urdf");
  auto message = [&](const std::string& arms, std::vector<double> qf = kQf) {
    PlanConfig c = plan(kQ0, std::move(qf));
    try {
      c.arms = parseArmDefinitions(arms, "--arm");
      c.validate(m);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("x=arm_a_joint1,nosuch").find("arms: 'x': no moving joint 'nosuch' in"), std::string::npos);
  EXPECT_NE(message("x=arm_a_joint1,arm_a_ee_joint").find("arms: 'x': no moving joint 'arm_a_ee_joint' in"),
            std::string::npos);  // a fixed joint
  {
    // a locked joint is named as locked, with its value
    const Model ml = parseUrdfString(paperText(), "paper", UrdfOptions{{{"arm_b_joint3", 0.4}}});
    PlanConfig c;
    c.arms = parseArmDefinitions("x=arm_b_joint2,arm_b_joint3", "--arm");
    try {
      static_cast<void>(c.reactionlessOptions(ml));
      ADD_FAILURE() << "a locked joint in an arm was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("arms: 'x': joint 'arm_b_joint3' is locked (at 0.4): a locked joint is fixed"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_NE(message("x=arm_a_joint1;y=arm_a_joint1").find("arms: 'y': joint 'arm_a_joint1' is also in arm 'x'"),
            std::string::npos);
  EXPECT_NE(message("x=arm_b_joint1..arm_a_joint6").find("is not on the path from the base"), std::string::npos);
  EXPECT_NE(message("x=arm_a_joint1;x=arm_a_joint2").find("arm 'x' is defined twice"), std::string::npos);
  EXPECT_NE(message("arm_a_joint1").find("is not NAME=joint"), std::string::npos);
  // a joint in no arm is held still: its goal must be its start
  EXPECT_NE(message("a=arm_a_joint1..arm_a_joint6").find("qf: joint 'arm_b_joint1' is in no arm"), std::string::npos);
  std::vector<double> qf = kQf;
  for (int j = 6; j < 12; ++j) qf[j] = kQ0[j];
  EXPECT_EQ(message("a=arm_a_joint1..arm_a_joint6", qf), "no error");
  PlanConfig c = plan(kQ0, qf);
  c.arms = parseArmDefinitions("a=arm_a_joint1..arm_a_joint6", "t");
  const PlanResult r = runPlan(m, c);
  for (const VecX& y : r.state)
    for (int j = 6; j < 12; ++j) EXPECT_EQ(y[7 + j], kQ0[j]);
}

// ---- tf auto ----

TEST(TfAuto, TheChosenTfPutsTheLargestRatioAtOneOverOnePlusTheMargin) {
  const Model model = test::loadModel("kuka7_base.urdf");
  PlanConfig c;
  c.q0 = {0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3};
  c.qf = {0.7, -0.1, 0.7, -0.1, 0.7, -0.1, 0.7};
  c.max_segments = 2;
  c.integrator.rtol = 1e-12;
  c.integrator.atol = 1e-14;
  c.tf_auto = true;
  c.tf_margin = 0.1;
  const PlanResult r = runPlan(model, c);
  ASSERT_GT(r.tf, 0.0);
  // an independent, finely sampled rerun at the chosen tf
  PlanConfig fixed = c;
  fixed.tf_auto = false;
  fixed.tf = r.tf;
  fixed.sample_dt = r.tf / 5000.0;
  const PlanResult x = runPlan(model, fixed);
  const double worst = std::max(x.max_velocity_ratio, std::sqrt(x.max_effort_ratio));
  EXPECT_NEAR(worst, 1.0 / 1.1, 1e-5);
  // the same from the rerun's samples themselves (max_velocity_ratio is its step ends')
  double sampled = 0.0;
  for (const ReactionlessSample& s : x.sample)
    for (int j = 0; j < model.njoints; ++j) sampled = std::max(sampled, std::abs(s.joint_velocity[j]) / model.velocity_limit[j]);
  EXPECT_NEAR(std::max(sampled, std::sqrt(x.max_effort_ratio)), 1.0 / 1.1, 1e-5);
  EXPECT_NEAR(r.max_velocity_ratio, x.max_velocity_ratio, 1e-5 * x.max_velocity_ratio);
  EXPECT_NEAR(r.max_effort_ratio, x.max_effort_ratio, 1e-5 * x.max_effort_ratio);
  // the same path (to the integrator's tolerance: the output grids differ)
  EXPECT_TRUE(test::isClose(r.state.back(), x.state.back(), 1e-10, 0.0));
  // without any velocity or effort limit there is nothing to choose tf from
  Model free = model;
  for (int j = 0; j < free.njoints; ++j) free.velocity_limit[j] = free.effort_limit[j] = INFINITY;
  EXPECT_THROW(runPlan(free, c), InputError);
}

// ---- the limit-avoiding term ----

TEST(LimitAvoidance, StaysReactionlessAndItsAccelerationMatchesFiniteDifferences) {
  Model m = test::loadModel("paper_dual6dof.urdf");
  // tight limits so that the term acts along the way
  for (int j = 0; j < m.njoints; ++j) setJointLimits(m, j, -0.8, 0.8);
  VecX q0 = Eigen::Map<const VecX>(kQ0.data(), 12), qf = Eigen::Map<const VecX>(kQf.data(), 12);
  q0[1] = 0.7;  // inside the outer 20 % of its half-range: the term is active from the start
  for (const RnsMode mode : {RnsMode::PerArm, RnsMode::Combined}) {
    ReactionlessOptions o;
    o.rns.mode = mode;
    o.limit_gain = 3.0;
    expectAccelerationMatchesFiniteDifferences(m, o, q0, qf, 0.6);
  }
  PlanConfig c = plan(std::vector<double>(q0.data(), q0.data() + 12), kQf);
  c.limit_gain = 3.0;
  const PlanResult r = runPlan(m, c);
  EXPECT_LT(r.max_angular_momentum, 1e-10);
  EXPECT_LT(r.max_attitude_deviation, 1e-10);
  // the term moved the joints: the path differs from the plan without it
  PlanConfig off = c;
  off.limit_gain = 0.0;
  EXPECT_GT((runPlan(m, off).state.back() - r.state.back()).norm(), 1e-3);
  // and, a function of theta times the same profile, it leaves the path independent of tf
  PlanConfig slow = c;
  slow.tf = 9.0;
  slow.sample_dt = 0.2;
  EXPECT_TRUE(test::isClose(runPlan(m, slow).state.back().tail(12), r.state.back().tail(12), 1e-8, 0.0));
}

}  // namespace
}  // namespace rnsim

namespace rnsim {
namespace {

// review fixes: a locked leader's files rebuild the model (the follower's recorded lock agrees
// with its leader), the limit term of a follower acts through its leader, and without projection
// joints in no arm stay still and followers follow
TEST(MimicJoint, LockingALeaderRoundTripsThroughTheRecordedLocks) {
  const Model m = parseUrdfString(mimicText(), "m", UrdfOptions{{{"arm_b_joint5", 0.4}}});
  ASSERT_EQ(m.locked.size(), 2u);
  const std::map<std::string, double> recorded(m.locked.begin(), m.locked.end());
  const Model again = parseUrdfString(mimicText(), "m", UrdfOptions{recorded});
  EXPECT_EQ(again.joint_names, m.joint_names);
  EXPECT_EQ(again.locked, m.locked);
  // a recorded follower value that disagrees is still refused
  std::map<std::string, double> bad = recorded;
  bad["arm_b_joint6"] += 0.1;
  EXPECT_THROW(parseUrdfString(mimicText(), "m", UrdfOptions{bad}), ModelError);
}

TEST(LimitAvoidance, AFollowerNearItsLimitIsPushedBackThroughItsLeader) {
  Model m = parseUrdfString(mimicText(), "mimic");
  for (int j = 0; j < m.njoints; ++j) setJointLimits(m, j, -1.0, 1.0);
  VecX q = VecX::Zero(12);
  q[10] = -1.7;               // leader: the follower q11 = -0.5 q10 + 0.1 = 0.95, in its band
  q[11] = -0.5 * q[10] + 0.1;
  ReactionlessOptions o;
  o.rns.mode = RnsMode::None;  // the raw drive, unprojected: its sign is the term's
  o.limit_gain = 5.0;
  Model wide = m;
  setJointLimits(wide, 10, -3.0, 3.0);  // the leader itself far from its limits
  ReactionlessOde ode(wide, o);
  ode.setSegment(0.0, 1.0, q, q);  // goal = start: only the limit term drives
  VecX y(ode.size()), f(ode.size());
  y << Vec3::Zero(), Vec4(1, 0, 0, 0), q;
  ode.rates(0.5, y.data(), f.data());
  const VecX qd = f.tail(12);
  EXPECT_LT(qd[11], 0.0);                   // the follower moves back from its upper limit
  EXPECT_NEAR(qd[11], -0.5 * qd[10], 1e-15);  // and follows its leader
}

TEST(UserArms, WithoutProjectionJointsInNoArmStayStill) {
  const Model m = parseUrdfString(mimicText(), "mimic");
  PlanConfig c = plan(kQ0, kQf);
  c.rns = RnsMode::None;
  c.arms = parseArmDefinitions("a=arm_a_joint1..arm_a_joint6", "t");
  std::vector<double> q0 = kQ0, qf = kQf;
  q0.pop_back();
  qf.pop_back();
  for (int j = 6; j < 11; ++j) qf[j] = q0[j];
  c.q0 = q0;
  c.qf = qf;
  const PlanResult r = runPlan(m, c);
  for (const VecX& y : r.state)
    for (int j = 6; j < 12; ++j) EXPECT_EQ(y[7 + j], r.state.front()[7 + j]) << j;
}

}  // namespace
}  // namespace rnsim
