// Reaction null space projection: |A theta'| at rounding level relative to |A zeta'|, the
// projector properties (idempotent, theta' orthogonal to the row space), every variant and model.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>


#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"
#include "engine/rns.hpp"
#include "engine/urdf.hpp"
#include "engine/error.hpp"
#include "tests/support/fixture.hpp"

namespace rnsim {
namespace {

struct Variant {
  RnsMode mode;
  CouplingKind coupling;
};

class RnsEveryModel : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

const Variant kVariants[] = {{RnsMode::PerArm, CouplingKind::Angular},
                             {RnsMode::Combined, CouplingKind::Angular},
                             {RnsMode::PerArm, CouplingKind::Full},
                             {RnsMode::Combined, CouplingKind::Full}};

RnsOptions optionsOf(const Variant& v) {
  RnsOptions o;
  o.mode = v.mode;
  o.coupling = v.coupling;
  return o;
}

// the coupling rows that must vanish, for the joints of [first, first + size)
MatX couplingBlock(const Workspace& ws, CouplingKind k, int first, int size) {
  if (k == CouplingKind::Angular) return ws.Ht_bm.middleCols(first, size);
  return ws.Hbm.middleCols(first, size);
}

TEST_P(RnsEveryModel, ProjectedRatesAreReactionlessToRounding) {
  const Model model = test::loadModel(std::get<0>(GetParam()));
  const Variant v = kVariants[std::get<1>(GetParam())];
  Workspace ws(model);
  RnsWorkspace rws(model, optionsOf(v));
  std::mt19937 rng(3);
  VecX th(model.njoints), th2(model.njoints);
  int nonzero = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const test::RandomState s = test::randomState(model, rng);
    forwardKinematics(model, ws, s.base, s.q);
    computeCoupling(model, ws);
    const RnsReport rep = projectReactionNullSpace(model, ws, rws, s.qd, th);
    for (const auto& b : rws.blocks) {
      const MatX A = couplingBlock(ws, v.coupling, b.first, b.size);
      const double ref = (A * s.qd.segment(b.first, b.size)).norm();
      const double res = (A * th.segment(b.first, b.size)).norm();
      ASSERT_GT(ref, 1e-6);
      EXPECT_LT(res, 1e-14 * ref + 1e-15 * A.norm() * s.qd.norm()) << "trial " << trial;
      // the orthogonal projection onto the null space, independently: (I - A^+ A) zeta' by SVD
      // (whichever factorisation the block used: Cholesky QR or Gram-Schmidt)
      Eigen::JacobiSVD<MatX> svd(A, Eigen::ComputeFullV);
      const int rank = static_cast<int>((svd.singularValues().array() >
                                         1e-12 * svd.singularValues()[0]).count());
      const MatX V1 = svd.matrixV().leftCols(rank);
      const VecX zb = s.qd.segment(b.first, b.size);
      const VecX th_svd = zb - V1 * (V1.transpose() * zb);
      const double cond = svd.singularValues()[0] / svd.singularValues()[rank - 1];
      EXPECT_LT((th.segment(b.first, b.size) - th_svd).norm(), 1e-14 * cond * zb.norm())
          << "trial " << trial << ", condition number " << cond;
      if (b.rank >= b.size) {
        EXPECT_GT(rep.frozen_blocks, 0);
        EXPECT_EQ(th.segment(b.first, b.size).norm(), 0.0);
      }
    }
    // the whole system: base angular momentum stays zero -> zero-momentum twist has w0 = 0
    const Vec6 twist = zeroMomentumBaseTwist(model, ws, th);
    EXPECT_LT(twist.tail<3>().norm(), 1e-13 * (1.0 + s.qd.norm()));
    if (v.coupling == CouplingKind::Full) {
      EXPECT_LT(twist.head<3>().norm(), 1e-13 * (1.0 + s.qd.norm()));
    }
    // idempotent and minimal: projecting again changes nothing; theta' - zeta' is in the row space
    projectReactionNullSpace(model, ws, rws, th, th2);
    EXPECT_TRUE(test::isClose(th2, th, 1e-13 * s.qd.norm(), 0.0));
    EXPECT_NEAR((s.qd - th).dot(th), 0.0, 1e-12 * s.qd.squaredNorm());
    if (th.norm() > 1e-3 * s.qd.norm()) ++nonzero;
  }
  // a reactionless motion exists for every variant with enough joints
  bool any_free = false;
  for (const auto& b : rws.blocks) any_free |= b.size > b.rows;
  if (any_free) {
    EXPECT_GT(nonzero, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Models, RnsEveryModel,
                         ::testing::Combine(::testing::ValuesIn(test::shippedModels()),
                                            ::testing::Range(0, 4)));

// couplingSigmaRatioBound against the eigenvalue ratio it stands in for (couplingSigmaRatio) and
// against an SVD of each block: where it gives a bound (not 0) the bound is at most either ratio
// (to the stated 1e-3), and at least 1e-5; at random poses of the paper model it gives one mostly.
// Poses on a line into a singular pose of arm A of the paper model take the ratio through 1e-5.
class RatioBoundEveryModel : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(RatioBoundEveryModel, IsALowerBoundOfTheEigenvalueRatioAndOfAnSvd) {
  const std::string name = std::get<0>(GetParam());
  const Model model = test::loadModel(name.find('/') == std::string::npos ? name : test::sourcePath(name));
  const Variant v = kVariants[std::get<1>(GetParam())];
  Workspace ws(model);
  RnsWorkspace rws(model, optionsOf(v));
  std::mt19937 rng(11);
  int bounded = 0, trials = 0;
  auto check = [&](const VecX& q) {
    forwardKinematics(model, ws, BasePose{}, q);
    computeCoupling(model, ws);
    const double bound = couplingSigmaRatioBound(model, ws, rws);
    const double ratio = couplingSigmaRatio(model, ws, rws);
    ++trials;
    if (bound == 0.0) return;
    ++bounded;
    EXPECT_GE(bound, 1e-5);
    EXPECT_GE(ratio, (1.0 - 1e-3) * bound);
    double svd_ratio = 1.0;
    for (const auto& b : rws.blocks) {
      const MatX A = couplingBlock(ws, v.coupling, 0, model.njoints)(Eigen::all, b.joints);
      Eigen::JacobiSVD<MatX> svd(A);
      const auto sv = svd.singularValues();
      svd_ratio = std::min(svd_ratio, sv[b.rows - 1] / sv[0]);
    }
    EXPECT_GE(svd_ratio, (1.0 - 1e-3) * bound);
  };
  for (int trial = 0; trial < 200; ++trial) check(test::randomState(model, rng).q);
  if (name == "paper_dual6dof.urdf" && v.mode == RnsMode::PerArm &&
      v.coupling == CouplingKind::Angular) {
    EXPECT_GT(bounded, trials / 2) << "the bound stands in for the eigenvalues at most poses";
    // a line into a singular pose of arm A (reactionless_ode_test's DampedAtTheDefaultThresholds)
    VecX regular(12), singular(12);
    regular << 1.4915544246907966, 1.2976720841044962, -1.1156266566830819, 1.497121546395821,
        -0.7917330711054924, -0.31025782151217207, -0.33626777921831685, 0.50923812134114144,
        1.3066172181140407, 1.038932755034522, -0.56017946073376024, 0.073644488597209179;
    singular = regular;
    singular.head(6) << 0.35975838589309328, -0.28570427911199553, -1.1193606038729718,
        -2.8556163332147157e-13, -1.8245515497567459, 1.3048605533321336;
    const int before = bounded;
    for (int k = 0; k <= 1000; ++k) check(regular + (1.0 - std::pow(10.0, -k / 100.0)) * (singular - regular));
    EXPECT_GT(bounded, before) << "some poses on the line are bounded";
    EXPECT_LT(bounded - before, 1001) << "and some, near the singular pose, are not";
  }
  if (name.find("planar") != std::string::npos && v.coupling == CouplingKind::Angular) {
    EXPECT_EQ(bounded, 0) << "blocks below full generic rank get no bound";
  }
}

INSTANTIATE_TEST_SUITE_P(Models, RatioBoundEveryModel,
                         ::testing::Combine(::testing::Values("paper_dual6dof.urdf", "kuka7_base.urdf", "tri_arm.urdf",
                                                              "tests/models/planar_arms.urdf",
                                                              "tests/models/planar_arms_tilted.urdf"),
                                            ::testing::Range(0, 4)));

// a model whose inertias are tiny (the paper model's, times 1e-55 and 1e-56: the Gram entries of
// the coupling near subnormal numbers, where rounding is absolute): the bound is no bound there,
// so none is given and the root is exact (before the guard: bounds up to 17 times the ratio)
TEST(Rns, RatioBoundOfATinyModelIsNeverAboveTheRatio) {
  for (const double factor : {1e-55, 1e-56}) {
    Model model = test::loadModel("paper_dual6dof.urdf");
    for (int b = 0; b < model.nb; ++b) scaleBodyInertia(model, b, factor);
    for (const RnsMode mode : {RnsMode::PerArm, RnsMode::Combined}) {
      RnsOptions o;
      o.mode = mode;
      Workspace ws(model);
      RnsWorkspace rws(model, o);
      std::mt19937 rng(3);
      std::uniform_real_distribution<double> u(-1.5, 1.5);
      for (int t = 0; t < 3000; ++t) {
        VecX q(model.njoints);
        for (int j = 0; j < model.njoints; ++j) q[j] = u(rng);
        forwardKinematics(model, ws, BasePose{}, q);
        computeCoupling(model, ws);
        const double bound = couplingSigmaRatioBound(model, ws, rws);
        ASSERT_LE(bound, couplingSigmaRatio(model, ws, rws)) << "factor " << factor << ", pose " << t;
      }
    }
  }
}

TEST(Rns, EmptyNullSpaceIsReported) {
  // paper model, per arm, full coupling: 6 x 6 blocks, nothing can move
  const Model model = test::loadModel("paper_dual6dof.urdf");
  RnsOptions o;
  o.mode = RnsMode::PerArm;
  o.coupling = CouplingKind::Full;
  Workspace ws(model);
  RnsWorkspace rws(model, o);
  VecX q = VecX::Constant(model.njoints, 0.3), zd = VecX::Ones(model.njoints), th(model.njoints);
  forwardKinematics(model, ws, BasePose{}, q);
  computeCoupling(model, ws);
  const RnsReport rep = projectReactionNullSpace(model, ws, rws, zd, th);
  EXPECT_TRUE(rep.empty_null_space);
  EXPECT_LT(th.norm(), 1e-12);
}

TEST(Rns, NoneLeavesRatesAlone) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  RnsOptions o;
  o.mode = RnsMode::None;
  Workspace ws(model);
  RnsWorkspace rws(model, o);
  VecX zd = VecX::LinSpaced(model.njoints, -1, 1), th(model.njoints);
  forwardKinematics(model, ws, BasePose{}, VecX::Zero(model.njoints));
  computeCoupling(model, ws);
  projectReactionNullSpace(model, ws, rws, zd, th);
  EXPECT_EQ(th, zd);
}

TEST(Rns, SingularValuesMatchAnSvdOfTheCoupling) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  RnsOptions o;
  Workspace ws(model);
  RnsWorkspace rws(model, o);
  std::mt19937 rng(5);
  const test::RandomState s = test::randomState(model, rng);
  forwardKinematics(model, ws, s.base, s.q);
  computeCoupling(model, ws);
  factorCoupling(model, ws, rws);
  for (const auto& b : rws.blocks) {
    Eigen::JacobiSVD<MatX> svd(MatX(ws.Ht_bm.middleCols(b.first, b.size)));
    EXPECT_NEAR(b.sigma_max, svd.singularValues()[0], 1e-12 * b.sigma_max);
    EXPECT_NEAR(b.sigma_min, svd.singularValues()[2], 1e-9 * b.sigma_max);
  }
}

TEST(Rns, DampedNearSingularityStaysBounded) {
  // a threshold above the actual sigma ratio forces damping: rates stay finite and the coupling
  // residual is reduced though no longer at rounding level
  const Model model = test::loadModel("paper_dual6dof.urdf");
  RnsOptions o;
  o.damping_threshold = 0.5;
  Workspace ws(model);
  RnsWorkspace rws(model, o);
  std::mt19937 rng(9);
  const test::RandomState s = test::randomState(model, rng);
  forwardKinematics(model, ws, s.base, s.q);
  computeCoupling(model, ws);
  VecX th(model.njoints);
  const RnsReport rep = projectReactionNullSpace(model, ws, rws, s.qd, th);
  EXPECT_TRUE(rep.damped);
  EXPECT_TRUE(th.allFinite());
  EXPECT_LE(th.norm(), s.qd.norm() * (1 + 1e-12));
  EXPECT_LT((ws.Ht_bm * th).norm(), (ws.Ht_bm * s.qd).norm());
}

// the workspace carries the options it was laid out for (blocks per arm or combined, 3 or 6
// rows): a projection cannot be asked for options other than those; a workspace of another model
// is refused, not used
TEST(RnsWorkspace, OwnsItsOptionsAndRefusesAnotherModel) {
  const Model dual = test::loadModel("paper_dual6dof.urdf");
  const Model tri = test::loadModel("tri_arm.urdf");
  RnsOptions o;
  o.mode = RnsMode::PerArm;
  o.coupling = CouplingKind::Full;
  RnsWorkspace rws(dual, o);
  EXPECT_EQ(rws.options().coupling, CouplingKind::Full);
  ASSERT_EQ(rws.blocks.size(), 2u);
  EXPECT_EQ(rws.blocks[0].rows, 6);
  EXPECT_TRUE(rws.fits(dual));
  EXPECT_FALSE(rws.fits(tri));
  Workspace ws(tri);
  forwardKinematics(tri, ws, BasePose{}, VecX::Zero(tri.njoints));
  computeCoupling(tri, ws);
  VecX zd = VecX::Ones(tri.njoints), th(tri.njoints);
  EXPECT_THROW(projectReactionNullSpace(tri, ws, rws, zd, th), InputError);
  // combined: one block over all joints
  o.mode = RnsMode::Combined;
  RnsWorkspace comb(tri, o);
  EXPECT_TRUE(comb.fits(tri));
  EXPECT_FALSE(comb.fits(dual));
}

// the same joints with other mimic relations are another model: a workspace whose held-still
// joints include a follower of a moving joint (user blocks: arm_a moves, arm_b stays) does not fit
TEST(RnsWorkspace, RefusesTheSameJointsWithOtherMimicRelations) {
  const Model dual = test::loadModel("paper_dual6dof.urdf");
  std::ifstream in(test::sourcePath("models/paper_dual6dof.urdf"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::size_t at = text.find("</joint>", text.find("<joint name=\"arm_b_joint6\""));
  ASSERT_NE(at, std::string::npos);
  text.insert(at, "<mimic joint=\"arm_a_joint6\"/>");
  const Model mimic = parseUrdfString(text, "mimic");
  ASSERT_EQ(mimic.njoints, dual.njoints);
  RnsOptions o;
  o.blocks = {{0, 1, 2, 3, 4, 5}};  // arm_a; arm_b held still
  RnsWorkspace plain(dual, o);
  EXPECT_TRUE(plain.fits(dual));
  EXPECT_FALSE(plain.fits(mimic));  // arm_b_joint6 would be still while its leader moves
  RnsWorkspace folded(mimic, o);     // arm_b_joint6 a follower in arm_a's block
  EXPECT_TRUE(folded.fits(mimic));
  EXPECT_FALSE(folded.fits(dual));
}

}  // namespace
}  // namespace rnsim
