// rnsim's serial N_Vector kernels against SUNDIALS' own serial kernels: bit-identical results for
// every replaced operation, including the special cases of the linear sum (a, b = +-1, a = +-b)
// and aliased outputs, as CVODE calls them.
#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <cmath>
#include <random>
#include <vector>

#include "integrators/serial_kernels.hpp"

namespace rnsim {
namespace {

constexpr int kN = 19;  // the planner state of the paper model, odd on purpose

struct Ctx {
  Ctx() { SUNContext_Create(nullptr, &ctx); }
  ~Ctx() { SUNContext_Free(&ctx); }
  SUNContext ctx = nullptr;
};

// a set of vectors with stock kernels and a copy with rnsim's kernels, same contents
struct Pair {
  Pair(SUNContext ctx, int count, std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (int k = 0; k < count; ++k) {
      N_Vector s = N_VNew_Serial(kN, ctx);
      N_Vector f = N_VNew_Serial(kN, ctx);
      EXPECT_TRUE(detail::installSerialKernels(f));
      for (int i = 0; i < kN; ++i) NV_Ith_S(s, i) = NV_Ith_S(f, i) = u(rng) * std::pow(10.0, u(rng));
      stock.push_back(s);
      fast.push_back(f);
    }
  }
  ~Pair() {
    for (N_Vector v : stock) N_VDestroy(v);
    for (N_Vector v : fast) N_VDestroy(v);
  }
  // bitwise equality of every vector of the set
  void expectSame(const char* what) const {
    for (size_t k = 0; k < stock.size(); ++k)
      EXPECT_EQ(std::memcmp(NV_DATA_S(stock[k]), NV_DATA_S(fast[k]), sizeof(double) * kN), 0)
          << what << ": vector " << k;
  }
  std::vector<N_Vector> stock, fast;
};

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(SerialKernels, InstallingReplacesTheOperationsAndRefusesOtherVectors) {
  Ctx c;
  N_Vector v = N_VNew_Serial(kN, c.ctx);
  N_Vector stock = N_VNew_Serial(kN, c.ctx);
  ASSERT_TRUE(detail::installSerialKernels(v));
  EXPECT_NE(v->ops->nvlinearsum, stock->ops->nvlinearsum);
  EXPECT_NE(v->ops->nvwrmsnorm, stock->ops->nvwrmsnorm);
  EXPECT_NE(v->ops->nvlinearcombination, nullptr);
  // CVODE's work vectors are clones: they must carry the kernels
  N_Vector w = N_VClone(v);
  EXPECT_EQ(w->ops->nvlinearsum, v->ops->nvlinearsum);
  EXPECT_EQ(w->ops->nvscaleaddmulti, v->ops->nvscaleaddmulti);
  EXPECT_FALSE(detail::installSerialKernels(nullptr));
  N_VDestroy(w);
  N_VDestroy(stock);
  N_VDestroy(v);
}

TEST(SerialKernels, LinearSumMatchesStockBitForBitInEveryCase) {
  Ctx c;
  std::mt19937 rng(11);
  const double third = 1.0 / 3.0;
  const std::vector<std::pair<double, double>> coeffs = {
      {1.0, 1.0},   {1.0, -1.0}, {-1.0, 1.0}, {-1.0, -1.0}, {1.0, 0.7}, {0.7, 1.0},
      {-1.0, 0.7},  {0.7, -1.0}, {third, third}, {third, -third}, {0.3, 0.7}, {0.0, 0.7}};
  for (const auto& [a, b] : coeffs)
    for (int alias = 0; alias < 3; ++alias) {  // z separate, z = x, z = y
      Pair p(c.ctx, 3, rng);
      auto run = [&](std::vector<N_Vector>& v) {
        N_Vector z = alias == 0 ? v[2] : alias == 1 ? v[0] : v[1];
        N_VLinearSum(a, v[0], b, v[1], z);
      };
      run(p.stock);
      run(p.fast);
      p.expectSame(("linear sum a = " + std::to_string(a) + ", b = " + std::to_string(b) +
                    ", alias " + std::to_string(alias)).c_str());
    }
}

TEST(SerialKernels, ElementwiseOperationsMatchStock) {
  Ctx c;
  std::mt19937 rng(12);
  using Op = std::function<void(std::vector<N_Vector>&)>;
  const std::vector<std::pair<const char*, Op>> ops = {
      {"const", [](auto& v) { N_VConst(0.25, v[1]); }},
      {"prod", [](auto& v) { N_VProd(v[0], v[1], v[2]); }},
      {"div", [](auto& v) { N_VDiv(v[0], v[1], v[2]); }},
      {"scale", [](auto& v) { N_VScale(0.3, v[0], v[2]); }},
      {"scale 1", [](auto& v) { N_VScale(1.0, v[0], v[2]); }},
      {"scale -1", [](auto& v) { N_VScale(-1.0, v[0], v[2]); }},
      {"scale in place", [](auto& v) { N_VScale(0.3, v[0], v[0]); }},
      {"abs", [](auto& v) { N_VAbs(v[0], v[2]); }},
      {"inv", [](auto& v) { N_VInv(v[0], v[2]); }},
      {"add const", [](auto& v) { N_VAddConst(v[0], 1.5, v[2]); }},
      {"compare", [](auto& v) { N_VCompare(1.0, v[0], v[2]); }},
  };
  for (const auto& [name, op] : ops) {
    Pair p(c.ctx, 3, rng);
    op(p.stock);
    op(p.fast);
    p.expectSame(name);
  }
}

TEST(SerialKernels, ReductionsMatchStock) {
  Ctx c;
  std::mt19937 rng(13);
  for (int trial = 0; trial < 20; ++trial) {
    Pair p(c.ctx, 2, rng);
    EXPECT_TRUE(sameBits(N_VWrmsNorm(p.stock[0], p.stock[1]), N_VWrmsNorm(p.fast[0], p.fast[1])));
    EXPECT_TRUE(sameBits(N_VWSqrSumLocal(p.stock[0], p.stock[1]), N_VWSqrSumLocal(p.fast[0], p.fast[1])));
    EXPECT_TRUE(sameBits(N_VDotProd(p.stock[0], p.stock[1]), N_VDotProd(p.fast[0], p.fast[1])));
    EXPECT_TRUE(sameBits(N_VMaxNorm(p.stock[0]), N_VMaxNorm(p.fast[0])));
    EXPECT_TRUE(sameBits(N_VMin(p.stock[0]), N_VMin(p.fast[0])));
  }
}

TEST(SerialKernels, FusedOperationsMatchStockFallbacks) {
  // a new serial vector has no fused operations: SUNDIALS then loops over scale and linear
  // sums. The fused kernels must give the same numbers.
  Ctx c;
  std::mt19937 rng(14);
  for (int nvec : {1, 2, 3, 6}) {
    for (int mode = 0; mode < 3; ++mode) {  // z separate; z = X[0], c0 = 1; z = X[0], c0 != 1
      Pair p(c.ctx, nvec + 1, rng);
      std::vector<double> coef(nvec);
      for (int k = 0; k < nvec; ++k) coef[k] = 0.1 * (k + 1) * (k % 2 ? -1.0 : 1.0);
      if (mode == 1) coef[0] = 1.0;
      auto run = [&](std::vector<N_Vector>& v) {
        N_Vector z = mode == 0 ? v[nvec] : v[0];
        N_VLinearCombination(nvec, coef.data(), v.data(), z);
      };
      run(p.stock);
      run(p.fast);
      p.expectSame(("linear combination of " + std::to_string(nvec) + ", mode " + std::to_string(mode)).c_str());
    }
    for (int inplace = 0; inplace < 2; ++inplace) {
      Pair p(c.ctx, 2 * nvec + 1, rng);
      std::vector<double> coef(nvec);
      for (int k = 0; k < nvec; ++k) coef[k] = k == 0 ? 1.0 : -0.37 * k;
      auto run = [&](std::vector<N_Vector>& v) {
        N_Vector* Y = v.data() + 1;
        N_Vector* Z = inplace ? Y : v.data() + 1 + nvec;
        N_VScaleAddMulti(nvec, coef.data(), v[0], Y, Z);
      };
      run(p.stock);
      run(p.fast);
      p.expectSame(("scale-add-multi of " + std::to_string(nvec)).c_str());
    }
  }
}

}  // namespace
}  // namespace rnsim
