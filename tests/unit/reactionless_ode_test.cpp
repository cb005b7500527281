// The planner ODE's derived quantities: joint accelerations (analytic projector derivative)
// against a finite difference of the rate law along the flow, and the quintic Hermite reference
// trajectory against a polynomial it must reproduce exactly.
#include <gtest/gtest.h>

#include <iterator>
#include <set>

#include "engine/reactionless_ode.hpp"
#include "engine/error.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"
#include "engine/trajectory.hpp"
#include "tests/support/fixture.hpp"

namespace rnsim {
namespace {

// the shipped models and the test models with the rare block ranks: rank 0 (sliders through the
// centre of mass: theta' = zeta') and partial rank (planar arms: rank 1 of 3 rows)
std::vector<std::string> accelerationModels() {
  std::vector<std::string> m = test::shippedModels();
  m.push_back(test::sourcePath("tests/models/sliders_through_com.urdf"));
  m.push_back(test::sourcePath("tests/models/planar_arms.urdf"));
  m.push_back(test::sourcePath("tests/models/planar_arms_tilted.urdf"));  // the same, off the base axes
  return m;
}

// the RNS variants: per-arm angular, combined full, none, and the damped projection (a damping
// threshold of 0.9, so damped least squares is active at ordinary poses) per arm and combined
struct Variant {
  const char* name;
  RnsMode mode;
  CouplingKind coupling;
  double damping_threshold;
};
const Variant kVariants[] = {
    {"PerArmAngular", RnsMode::PerArm, CouplingKind::Angular, 1e-6},
    {"CombinedFull", RnsMode::Combined, CouplingKind::Full, 1e-6},
    {"None", RnsMode::None, CouplingKind::Angular, 1e-6},
    {"PerArmAngularDamped", RnsMode::PerArm, CouplingKind::Angular, 0.9},
    {"CombinedFullDamped", RnsMode::Combined, CouplingKind::Full, 0.9},
    {"CombinedAngularDamped", RnsMode::Combined, CouplingKind::Angular, 0.9},
    // above 1: damped wherever a full-rank block is watched (its ratio is at most 1), and where
    // a block of generic rank 1 (the planar arms') has |A| below twice its generic size
    {"PerArmAngularDampedEverywhere", RnsMode::PerArm, CouplingKind::Angular, 2.0},
    {"CombinedFullDampedEverywhere", RnsMode::Combined, CouplingKind::Full, 2.0},
};

class JointAccelerationEveryModel : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(JointAccelerationEveryModel, MatchesTotalDerivativeOfTheRates) {
  const Model model = test::loadModel(std::get<0>(GetParam()));
  const Variant& v = kVariants[std::get<1>(GetParam())];
  ReactionlessOptions o;
  o.rns.mode = v.mode;
  o.rns.coupling = v.coupling;
  o.rns.damping_threshold = v.damping_threshold;
  ReactionlessOde ode(model, o);
  // an independent look at the block ranks (which branch of jointAcceleration runs)
  Workspace ws(model);
  RnsWorkspace rws(model, o.rns);
  std::mt19937 rng(4);
  const int n = model.njoints;
  int checked = 0, damped = 0, still = 0, watched = 0;
  std::set<int> ranks;
  for (int trial = 0; trial < 10; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    VecX y(ode.size());
    y << s.base.position, s.base.quaternion, s.q;
    ode.setSegment(0.0, 5.0, s.q, s.q + s.qd);
    const double t = 0.5 + 4.0 * (trial + 0.5) / 10.0;  // inside the segment
    VecX qdd(n), f(ode.size());
    ode.jointAcceleration(t, y.data(), qdd);
    const RnsReport rep = ode.rates(t, y.data(), f.data());
    if (rep.damped) ++damped;
    if (v.mode != RnsMode::None) {
      forwardKinematics(model, ws, BasePose{}, s.q);
      computeCoupling(model, ws);
      factorCoupling(model, ws, rws);
      for (const auto& b : rws.blocks) {
        ranks.insert(b.rank >= b.size ? -1 : b.rank);
        if (b.generic_rank > 0 && b.rank == b.generic_rank && b.rank < b.size) ++watched;
      }
    }
    const VecX thd = f.tail(n);
    // g(e) = theta'(t + e, theta + e theta'): g'(0) is the total derivative (4-point stencil)
    const double h = 5e-3;  // the rates carry rounding noise: a large step with a 4th-order stencil
    VecX fd = VecX::Zero(n);
    const double w[4] = {1, -8, 8, -1}, k[4] = {-2, -1, 1, 2};
    for (int i = 0; i < 4; ++i) {
      VecX yk = y;
      yk.tail(n) += k[i] * h * thd;
      VecX fk(ode.size());
      ode.rates(t + k[i] * h, yk.data(), fk.data());
      fd += w[i] * fk.tail(n);
    }
    fd /= 12 * h;
    if (rep.empty_null_space) {
      // every block frozen: no joint moves, so none accelerates
      EXPECT_EQ(qdd.norm(), 0.0) << "trial " << trial;
      EXPECT_EQ(fd.norm(), 0.0) << "trial " << trial;
      ++still;
      continue;
    }
    if (fd.norm() < 1e-6) continue;
    ++checked;
    EXPECT_TRUE(test::isClose(qdd, fd, 1e-8 * fd.norm(), 0.0)) << "trial " << trial;
  }
  EXPECT_GT(checked + still, 5);
  // the damped variants exercise damped least squares where a block has full row rank (0.9), and
  // wherever a block is watched at its generic rank (above 1), below full row rank included: the
  // planar arms' blocks of rank 1 of 3 (angular) and 3 of 6 (full)
  if (v.damping_threshold > 0.5 && ranks.count(v.coupling == CouplingKind::Angular ? 3 : 6)) {
    EXPECT_GT(damped, 0);
  }
  if (v.damping_threshold > 1.0 && watched > 0) {
    EXPECT_GT(damped, 0);
  }
  if (v.damping_threshold < 0.5) {
    EXPECT_EQ(damped, 0);
  }
  std::string seen;
  for (int r : ranks) seen += (r < 0 ? std::string("frozen") : std::to_string(r)) + " ";
  RecordProperty("block_ranks", seen);
}

std::string accelerationParamName(const ::testing::TestParamInfo<std::tuple<std::string, int>>& info) {
  std::string m = std::get<0>(info.param);
  m = m.substr(m.find_last_of('/') + 1);
  m = m.substr(0, m.find('.'));
  return m + "_" + kVariants[std::get<1>(info.param)].name;
}

INSTANTIATE_TEST_SUITE_P(Models, JointAccelerationEveryModel,
                         ::testing::Combine(::testing::ValuesIn(accelerationModels()),
                                            ::testing::Range(0, static_cast<int>(std::size(kVariants)))),
                         accelerationParamName);

// the rare ranks are really there: rank 0 on the sliders, rank 1 of 3 on the planar arms, and a
// frozen block (full column rank) for the sliders under full coupling
TEST(JointAcceleration, TestModelsHaveTheRareBlockRanks) {
  auto ranks = [](const std::string& file, RnsMode mode, CouplingKind coupling) {
    const Model model = test::loadModel(test::sourcePath("tests/models/" + file));
    Workspace ws(model);
    RnsOptions o;
    o.mode = mode;
    o.coupling = coupling;
    RnsWorkspace rws(model, o);
    std::mt19937 rng(11);
    forwardKinematics(model, ws, BasePose{}, test::randomState(model, rng).q);
    computeCoupling(model, ws);
    factorCoupling(model, ws, rws);
    std::vector<int> r;
    for (const auto& b : rws.blocks) r.push_back(b.rank >= b.size ? -1 : b.rank);
    return r;
  };
  EXPECT_EQ(ranks("sliders_through_com.urdf", RnsMode::PerArm, CouplingKind::Angular), (std::vector<int>{0, 0}));
  EXPECT_EQ(ranks("sliders_through_com.urdf", RnsMode::Combined, CouplingKind::Angular), (std::vector<int>{0}));
  EXPECT_EQ(ranks("sliders_through_com.urdf", RnsMode::PerArm, CouplingKind::Full), (std::vector<int>{-1, -1}));
  EXPECT_EQ(ranks("planar_arms.urdf", RnsMode::PerArm, CouplingKind::Angular), (std::vector<int>{1, 1}));
  EXPECT_EQ(ranks("planar_arms.urdf", RnsMode::Combined, CouplingKind::Angular), (std::vector<int>{1}));
}

// Damped least squares at the default thresholds (damping below sigma_min/sigma_max = 1e-6, stop
// at 1e-7), approaching a singular pose of arm A (found by minimising the ratio of its angular
// coupling over its six joints, arm B fixed) along a line from a regular pose until the ratio is
// 9e-7 ... 1.2e-7. The ratio is taken from an SVD of the coupling block here; the integrated rates
// are checked against the damped map built from that SVD, the root function against the ratio,
// and theta'' against finite differences of the rates along the flow.
TEST(JointAcceleration, DampedAtTheDefaultThresholdsNearASingularPose) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  const int n = model.njoints;
  ReactionlessOptions o;  // the defaults
  ASSERT_EQ(o.rns.damping_threshold, 1e-6);
  ReactionlessOde ode(model, o);
  Workspace ws(model);
  std::vector<double> regular = {1.4915544246907966,  1.2976720841044962,  -1.1156266566830819,
                                 1.497121546395821,   -0.7917330711054924, -0.31025782151217207,
                                 -0.33626777921831685, 0.50923812134114144, 1.3066172181140407,
                                 1.038932755034522,   -0.56017946073376024, 0.073644488597209179};
  const VecX q_regular = Eigen::Map<const VecX>(regular.data(), n);
  VecX q_singular = q_regular;
  q_singular.head(6) << 0.35975838589309328, -0.28570427911199553, -1.1193606038729718,
      -2.8556163332147157e-13, -1.8245515497567459, 1.3048605533321336;
  auto blockSvd = [&](const VecX& qq) {
    forwardKinematics(model, ws, BasePose{}, qq);
    computeCoupling(model, ws);
    return Eigen::JacobiSVD<Eigen::MatrixXd>(ws.Ht_bm.leftCols(6), Eigen::ComputeThinV);
  };
  auto at = [&](double a) { return VecX(q_regular + a * (q_singular - q_regular)); };
  auto ratio = [&](double a) {
    const auto sv = blockSvd(at(a)).singularValues();
    return sv[2] / sv[0];
  };
  ASSERT_LT(ratio(1.0), 1e-12);
  ASSERT_GT(ratio(0.0), 1e-3);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VecX dir(n);
  for (int j = 0; j < n; ++j) dir[j] = u(rng);
  for (const double target : {9e-7, 5e-7, 2e-7, 1.2e-7}) {
    SCOPED_TRACE(target);
    double lo = 0.0, hi = 1.0;  // ratio(lo) > target > ratio(hi)
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (ratio(mid) > target ? lo : hi) = mid;
    }
    const VecX qq = at(lo);
    // a slow motion (the goal 1e-3 away): the rates bend on the scale of the distance to the
    // singularity, so the finite difference needs the motion to be slow there
    ode.setSegment(0.0, 1.0, qq, qq + 1e-3 * dir);
    const double t = 0.3;
    VecX y(ode.size()), f(ode.size());
    y << Vec3::Zero(), Vec4(1, 0, 0, 0), qq;
    const RnsReport rep = ode.rates(t, y.data(), f.data());
    EXPECT_TRUE(rep.damped);
    // the damped map from this SVD: theta' = zeta' - sum f_k v_k v_k^T zeta', f_k = s_k^2/(s_k^2 + l^2),
    // l^2 = (1e-6 s_max)^2 - s_min^2
    const auto svd = blockSvd(qq);
    const auto sv = svd.singularValues();
    const double l2 = std::pow(1e-6 * sv[0], 2) - sv[2] * sv[2];
    VecX zd(n);
    ode.desiredRates(t, qq, zd);
    VecX expected = zd.head(6);
    for (int k = 0; k < 3; ++k) {
      const VecX v = svd.matrixV().col(k);
      expected -= sv[k] * sv[k] / (sv[k] * sv[k] + l2) * v.dot(zd.head(6)) * v;
    }
    EXPECT_TRUE(test::isClose(f.segment(7, 6), expected, 1e-10 * expected.norm(), 0.0));
    // the root function sees the same ratio (it stops the plan at 1e-7)
    double g[ReactionlessOde::kNumRoots];
    ode.roots(t, y.data(), g);
    EXPECT_NEAR(g[ReactionlessOde::Singular] + o.singular_stop, target, 0.02 * target);
    // theta'' against the total derivative of the rates (4-point stencil along the flow)
    VecX qdd(n);
    ode.jointAcceleration(t, y.data(), qdd);
    const VecX thd = f.tail(n);
    const double h = 1e-2, w[4] = {1, -8, 8, -1}, k[4] = {-2, -1, 1, 2};
    VecX fd = VecX::Zero(n);
    for (int i = 0; i < 4; ++i) {
      VecX yk = y, fk(ode.size());
      yk.tail(n) += k[i] * h * thd;
      ode.rates(t + k[i] * h, yk.data(), fk.data());
      fd += w[i] * fk.tail(n);
    }
    fd /= 12 * h;
    EXPECT_TRUE(test::isClose(qdd, fd, 1e-6 * fd.norm(), 0.0));
  }
}

TEST(JointTrajectory, QuinticHermiteReproducesAQuinticExactly) {
  // p(t) = sum c_k t^k, k <= 5, sampled with its derivatives at uneven times
  const double c[6] = {0.3, -1.2, 0.7, 0.25, -0.4, 0.05};
  auto p = [&](double t, int d) {
    double v = 0;
    for (int k = d; k < 6; ++k) {
      double coef = c[k];
      for (int j = 0; j < d; ++j) coef *= (k - j);
      v += coef * std::pow(t, k - d);
    }
    return v;
  };
  std::vector<double> T = {0.0, 0.3, 0.35, 1.1, 2.0};
  std::vector<VecX> q, qd, qdd;
  for (double t : T) {
    q.push_back(VecX::Constant(2, p(t, 0)));
    qd.push_back(VecX::Constant(2, p(t, 1)));
    qdd.push_back(VecX::Constant(2, p(t, 2)));
  }
  const JointTrajectory traj(T, q, qd, qdd);
  VecX a(2), b(2), cc(2);
  for (double t = 0.0; t <= 2.0; t += 0.0137) {
    traj.evaluate(t, a, b, cc);
    EXPECT_NEAR(a[0], p(t, 0), 1e-12);
    EXPECT_NEAR(b[1], p(t, 1), 1e-11);
    EXPECT_NEAR(cc[0], p(t, 2), 1e-10);
  }
}

TEST(JointTrajectory, RejectsDecreasingTimes) {
  std::vector<VecX> v(3, VecX::Zero(1));
  EXPECT_THROW(JointTrajectory({0.0, 1.0, 0.5}, v, v, v), InputError);
}

}  // namespace
}  // namespace rnsim
