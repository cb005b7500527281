// Small spatial helpers against Eigen: the unrolled 3 x 3 Cholesky solve of the coupling
// (Cholesky3) on random SPD matrices, ill-conditioned ones included, and its refusal of matrices
// that are not positive definite. The kinematics' inline sinCos against long-double sinl / cosl.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "engine/sincos.hpp"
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

// |v - ref| in units in the last place of the double nearest ref
double ulpError(double v, long double ref) {
  const double r = static_cast<double>(ref);
  const double ulp = std::nextafter(std::abs(r), std::numeric_limits<double>::infinity()) - std::abs(r);
  return static_cast<double>(std::abs(static_cast<long double>(v) - ref) / ulp);
}

TEST(SinCos, BelowOneUlpAgainstLongDouble) {
  // random angles (joint ranges, large ones, tiny ones) and angles next to multiples of pi/4 and
  // pi/2, where the reduction cancels; the reference is x87 sinl / cosl (64-bit mantissa)
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> joint(-10.0, 10.0), large(-1e6, 1e6), tiny(-1e-3, 1e-3);
  std::vector<double> xs;
  for (int i = 0; i < 400000; ++i) xs.push_back(joint(rng));
  for (int i = 0; i < 100000; ++i) xs.push_back(large(rng));
  for (int i = 0; i < 100000; ++i) xs.push_back(tiny(rng));
  for (int k = -400; k <= 400; ++k) {
    const double x = k * 0.78539816339744830962;
    double lo = x, hi = x;
    for (int d = 0; d < 20; ++d) {
      xs.push_back(lo = std::nextafter(lo, -1e9));
      xs.push_back(hi = std::nextafter(hi, 1e9));
    }
    xs.push_back(x);
  }
  for (const double x : {0.0, -0.0, 1e-300, -1e-300, 0x1p-27, 0.78539816339744827900, 0.78539816339744839002,
                         3.0, -3.0, 1.5707963267948966, 0x1p19 * 1.57079632679489655800, 1e7, 1e300})
    xs.push_back(x);
  double worst = 0.0, worst_glibc = 0.0;
  long differ = 0;
  for (const double x : xs) {
    double s = 0.0, c = 0.0;
    sinCos(x, s, c);
    const long double rs = sinl(static_cast<long double>(x)), rc = cosl(static_cast<long double>(x));
    worst = std::max({worst, ulpError(s, rs), ulpError(c, rc)});
    worst_glibc = std::max({worst_glibc, ulpError(std::sin(x), rs), ulpError(std::cos(x), rc)});
    differ += (s != std::sin(x)) + (c != std::cos(x));
  }
  std::printf("[ measured ] sinCos: largest error %.3f ulp (glibc %.3f), %ld of %zu values differ from glibc's\n",
              worst, worst_glibc, differ, 2 * xs.size());
  EXPECT_LT(worst, 1.0);
}

TEST(SinCos, NonFiniteAndHugeAnglesAreGlibcs) {
  // outside the one-step reduction it is std::sin and std::cos themselves
  for (const double x : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                         -std::numeric_limits<double>::infinity(), 1e7, -3e12, 1e300}) {
    double s = 0.0, c = 0.0;
    sinCos(x, s, c);
    EXPECT_EQ(std::isnan(s), std::isnan(std::sin(x))) << x;
    EXPECT_EQ(std::isnan(c), std::isnan(std::cos(x))) << x;
    if (std::isfinite(x)) {
      EXPECT_EQ(s, std::sin(x)) << x;
      EXPECT_EQ(c, std::cos(x)) << x;
    }
  }
  // signed zero: sin(-0) = -0
  double s = 1.0, c = 0.0;
  sinCos(-0.0, s, c);
  EXPECT_TRUE(std::signbit(s));
  EXPECT_EQ(c, 1.0);
}

}  // namespace
}  // namespace rnsim
