// Small spatial helpers against Eigen: the unrolled 3 x 3 Cholesky solve of the coupling
// (Cholesky3) on random SPD matrices, ill-conditioned ones included, and its refusal of matrices
// that are not positive definite.
#include <gtest/gtest.h>

#include <random>

#include "engine/spatial.hpp"

namespace rnsim {
namespace {

TEST(Cholesky3, SolvesLikeEigenOnRandomSpdMatrices) {
  std::mt19937 rng(21);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    // A = Q diag(l) Q^T with eigenvalues spread over up to 8 decades
    const Mat3 Q = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
    const double spread = std::pow(10.0, 8.0 * trial / 200.0);
    const Vec3 l(1.0, 1.0 + std::abs(n(rng)) * spread, spread);
    const Mat3 A = Q * l.asDiagonal() * Q.transpose();
    const Vec3 b(n(rng), n(rng), n(rng));
    Cholesky3 c;
    ASSERT_TRUE(c.compute(A)) << "trial " << trial;
    Vec3 x = b;
    c.solveInPlace(x);
    const Vec3 ref = A.llt().solve(b);
    const double cond = l.maxCoeff() / l.minCoeff();
    EXPECT_LT((x - ref).norm(), 1e-15 * cond * ref.norm() + 1e-300) << "trial " << trial;
    EXPECT_LT((A * x - b).norm(), 1e-14 * A.norm() * x.norm()) << "trial " << trial;
  }
}

TEST(Cholesky3, RefusesMatricesThatAreNotPositiveDefinite) {
  Cholesky3 c;
  EXPECT_FALSE(c.compute(Mat3::Zero()));
  EXPECT_FALSE(c.compute(Vec3(1.0, -1.0, 1.0).asDiagonal().toDenseMatrix()));
  EXPECT_FALSE(c.compute(Vec3(1.0, 1.0, 0.0).asDiagonal().toDenseMatrix()));
  Mat3 nan = Mat3::Identity();
  nan(1, 1) = std::nan("");
  EXPECT_FALSE(c.compute(nan));
  EXPECT_TRUE(c.compute(Mat3::Identity()));
}

}  // namespace
}  // namespace rnsim
