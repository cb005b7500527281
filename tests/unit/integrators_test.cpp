// Unit tests of integrators/: every integrator against closed-form solutions, root finding, stop
// times, reset, projection, option validation, error propagation, the coloured finite-difference
// sparse Jacobian against an analytic one, and heap allocation in the stepping loop (none but
// SUNDIALS' dense difference-quotient Jacobian, counted with malloc). IDA is
// tested on an oscillator written as a semi-explicit index-1 DAE.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <iterator>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "engine/error.hpp"
#include "integrators/cvode_integrator.hpp"
#include "integrators/fixed_step_integrator.hpp"
#include "integrators/ida_integrator.hpp"
#include "integrators/integrator.hpp"
#include "tests/support/alloc_counter.hpp"

namespace rnsim {
namespace {

const double kPi = std::acos(-1.0);

// Heap allocations are counted with malloc (every malloc-family call, operator new included;
// tests/support/alloc_counter.hpp). The only ones in the stepping loops below are SUNDIALS' own:
// its dense difference-quotient Jacobians (cvLsDenseDQJac, idaLsDenseDQJac, used when the
// problem has no jacobian()) wrap each matrix column in a vector made by N_VCloneEmpty and freed
// at the end: 3 mallocs per Jacobian evaluation (N_VNewEmpty: the vector and its operation
// table; N_VCloneEmpty_Serial: the content), found by a gdb breakpoint on malloc inside the
// counted loop (bench/README.md, "Allocations, counted with malloc").
constexpr unsigned long kMallocsPerDqJacobian = 3;

// ---- test problems with closed-form solutions ----

// y' = -y: y = y0 exp(-t)
struct Decay : OdeProblem {
  int size() const override { return 1; }
  int rhs(double, const double* y, double* ydot) override {
    ydot[0] = -y[0];
    return 0;
  }
  bool jacobianPattern(std::vector<int>& colptr, std::vector<int>& rowind) const override {
    colptr = {0, 1};
    rowind = {0};
    return true;
  }
};

// x' = v, v' = -x, (x, v)(0) = (1, 0): x = cos t, v = -sin t. Roots: g0 = x (at pi/2 + k pi),
// g1 = v (at k pi) when nroots = 2.
struct Oscillator : OdeProblem {
  explicit Oscillator(int roots = 0) : nroots(roots) {}
  int size() const override { return 2; }
  int rhs(double, const double* y, double* ydot) override {
    ydot[0] = y[1];
    ydot[1] = -y[0];
    return 0;
  }
  int numRoots() const override { return nroots; }
  int roots(double, const double* y, double* g) override {
    g[0] = y[0];
    if (nroots > 1) g[1] = y[1];
    return 0;
  }
  // df0/dv in column 1, df1/dx in column 0 (no diagonal: the integrator adds it)
  bool jacobianPattern(std::vector<int>& colptr, std::vector<int>& rowind) const override {
    colptr = {0, 1, 2};
    rowind = {1, 0};
    return true;
  }
  int nroots;
};

// x' = -y, y' = x: (x, y) = (cos t, sin t) on the unit circle; projection as in SUNDIALS'
// cvParticle_dns.c: radial correction, error projected onto the tangent
struct Circle : OdeProblem {
  int size() const override { return 2; }
  int rhs(double, const double* y, double* ydot) override {
    ydot[0] = -y[1];
    ydot[1] = y[0];
    return 0;
  }
  bool hasProjection() const override { return true; }
  int project(double, const double* y, double* corr, double, double* err) override {
    const double r = std::hypot(y[0], y[1]);
    const double xp = y[0] / r, yp = y[1] / r;
    corr[0] = xp - y[0];
    corr[1] = yp - y[1];
    if (err) {
      const double ex = err[0] * yp * yp - err[1] * xp * yp;
      const double ey = -err[0] * xp * yp + err[1] * xp * xp;
      err[0] = ex;
      err[1] = ey;
    }
    return 0;
  }
};

// y' = L y, L = tridiag(1, -2, 1) (n x n, Dirichlet). y0_j = sin(pi (j+1) / (n+1)) is an
// eigenvector: y = exp(lambda t) y0 with lambda = -4 sin^2(pi / (2 (n+1))).
struct HeatChain : OdeProblem {
  enum class Jac { None, Sparse, Dense };
  explicit HeatChain(Jac j, int dim = 10) : jac(j), n(dim) {}
  int size() const override { return n; }
  int rhs(double, const double* y, double* ydot) override {
    for (int i = 0; i < n; ++i) {
      ydot[i] = -2.0 * y[i] + (i > 0 ? y[i - 1] : 0.0) + (i + 1 < n ? y[i + 1] : 0.0);
    }
    return 0;
  }
  // per column j: the diagonal first, then the neighbours (unsorted on purpose)
  bool jacobianPattern(std::vector<int>& colptr, std::vector<int>& rowind) const override {
    colptr = {0};
    rowind.clear();
    for (int j = 0; j < n; ++j) {
      rowind.push_back(j);
      if (j + 1 < n) rowind.push_back(j + 1);
      if (j > 0) rowind.push_back(j - 1);
      colptr.push_back(static_cast<int>(rowind.size()));
    }
    return true;
  }
  bool hasSparseJacobian() const override { return jac == Jac::Sparse; }
  int sparseJacobian(double, const double*, const double*, double* values) override {
    int k = 0;
    for (int j = 0; j < n; ++j) {
      values[k++] = -2.0;                // column j: diagonal
      if (j + 1 < n) values[k++] = 1.0;  // sub-diagonal
      if (j > 0) values[k++] = 1.0;      // super-diagonal
    }
    return 0;
  }
  bool hasJacobian() const override { return jac == Jac::Dense; }
  int jacobian(double, const double*, const double*, double* J) override {
    for (int j = 0; j < n; ++j) {
      J[j * n + j] = -2.0;
      if (j + 1 < n) J[j * n + j + 1] = 1.0;
      if (j > 0) J[j * n + j - 1] = 1.0;
    }
    return 0;
  }
  std::vector<double> initial() const {
    std::vector<double> y(n);
    for (int j = 0; j < n; ++j) y[j] = std::sin(kPi * (j + 1) / (n + 1));
    return y;
  }
  double lambda() const { return -4.0 * std::pow(std::sin(kPi / (2.0 * (n + 1))), 2); }
  Jac jac;
  int n;
};

// f_i = y_{i-1} - 2 y_i + y_{i+1} + y_i^2 y_{i+1}: a nonlinear tridiagonal Jacobian
//   J(i, i-1) = 1,  J(i, i) = -2 + 2 y_i y_{i+1},  J(i, i+1) = 1 + y_i^2
struct NonlinearChain : OdeProblem {
  explicit NonlinearChain(int dim) : n(dim) {}
  int size() const override { return n; }
  int rhs(double, const double* y, double* f) override {
    for (int i = 0; i < n; ++i) {
      const double left = i > 0 ? y[i - 1] : 0.0, right = i + 1 < n ? y[i + 1] : 0.0;
      f[i] = left - 2.0 * y[i] + right + y[i] * y[i] * right;
    }
    return 0;
  }
  double exact(const double* y, int i, int j) const {
    const double right = i + 1 < n ? y[i + 1] : 0.0;
    if (j == i - 1) return 1.0;
    if (j == i) return -2.0 + 2.0 * y[i] * right;
    if (j == i + 1) return 1.0 + y[i] * y[i];
    return 0.0;
  }
  int n;
};

// y' = -y that misbehaves once t > 0.5: mode 0 returns -1, 1 throws "boom", 2 returns +1 once
struct Faulty : Decay {
  explicit Faulty(int m) : mode(m) {}
  int rhs(double t, const double* y, double* ydot) override {
    if (t > 0.5) {
      if (mode == 0) return -1;
      if (mode == 1) throw std::runtime_error("boom");
      if (mode == 2 && !failed_once) {
        failed_once = true;
        return 1;
      }
    }
    return Decay::rhs(t, y, ydot);
  }
  int mode;
  bool failed_once = false;
};

// oscillator whose analytic dense Jacobian throws
struct ThrowingJacobian : Oscillator {
  bool hasJacobian() const override { return true; }
  int jacobian(double, const double*, const double*, double*) override {
    throw std::runtime_error("jacobian boom");
  }
};

// ---- helpers ----

IntegratorOptions adaptive(Method m, NonlinearSolverKind nls = NonlinearSolverKind::Newton,
                           LinearSolverKind ls = LinearSolverKind::Dense) {
  IntegratorOptions o;
  o.method = m;
  o.nonlinear = nls;
  o.linear_solver = ls;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  return o;
}

IntegratorOptions fixedStep(Method m, double dt) {
  IntegratorOptions o;
  o.method = m;
  o.dt = dt;
  return o;
}

// advancing to tout throws the problem's own std::runtime_error(message), unwrapped
void expectProblemException(Integrator& integ, double* y, double tout, const char* message) {
  double t = 0.0;
  try {
    integ.advance(tout, y, &t);
    ADD_FAILURE() << "no exception";
  } catch (const Error& e) {
    ADD_FAILURE() << "rnsim::Error instead of the problem's exception: " << e.what();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), message);
  }
}

// advancing to tout fails with a NumericalError whose message holds every one of `parts`, and
// the solver prints nothing on stderr
void expectSilentNumericalError(Integrator& integ, double* y, double tout,
                                std::initializer_list<const char*> parts) {
  double t = 0.0;
  ::testing::internal::CaptureStderr();
  try {
    integ.advance(tout, y, &t);
    ADD_FAILURE() << "no exception";
  } catch (const NumericalError& e) {
    const std::string what = e.what();
    for (const char* part : parts) EXPECT_NE(what.find(part), std::string::npos) << what;
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

// max-norm error of the oscillator at time T against (cos T, -sin T)
double oscillatorError(const IntegratorOptions& o, double T) {
  Oscillator p;
  auto integ = makeIntegrator(p, o);
  double y[2] = {1.0, 0.0}, t = 0.0;
  integ->reset(0.0, y);
  EXPECT_EQ(integ->advance(T, y, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(t, T);
  return std::max(std::abs(y[0] - std::cos(T)), std::abs(y[1] + std::sin(T)));
}

double decayError(const IntegratorOptions& o, double T) {
  Decay p;
  auto integ = makeIntegrator(p, o);
  double y = 1.0, t = 0.0;
  integ->reset(0.0, &y);
  EXPECT_EQ(integ->advance(T, &y, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(t, T);
  return std::abs(y - std::exp(-T));
}

// the message of the InputError thrown by makeIntegrator (empty when nothing is thrown)
std::string inputError(OdeProblem& p, const IntegratorOptions& o) {
  try {
    makeIntegrator(p, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// ---- CVODE configurations, each against the closed forms ----

struct AdaptiveCase {
  const char* name;
  Method method;
  NonlinearSolverKind nonlinear;
  LinearSolverKind linear;
  bool roots_at_outputs = true;  // false: CV_ONE_STEP, roots once per step, outputs interpolated
};

const AdaptiveCase kAdaptiveCases[] = {
    {"adams_newton_dense", Method::Adams, NonlinearSolverKind::Newton, LinearSolverKind::Dense},
    {"bdf_newton_dense", Method::BDF, NonlinearSolverKind::Newton, LinearSolverKind::Dense},
    {"bdf_newton_klu", Method::BDF, NonlinearSolverKind::Newton, LinearSolverKind::KLU},
    {"adams_fixedpoint", Method::Adams, NonlinearSolverKind::FixedPoint, LinearSolverKind::Dense},
    {"adams_newton_dense_stepwise", Method::Adams, NonlinearSolverKind::Newton, LinearSolverKind::Dense, false},
    {"bdf_newton_klu_stepwise", Method::BDF, NonlinearSolverKind::Newton, LinearSolverKind::KLU, false},
    {"adams_fixedpoint_stepwise", Method::Adams, NonlinearSolverKind::FixedPoint, LinearSolverKind::Dense, false},
};

class Cvode : public ::testing::TestWithParam<AdaptiveCase> {
 protected:
  IntegratorOptions opts() const {
    IntegratorOptions o = adaptive(GetParam().method, GetParam().nonlinear, GetParam().linear);
    o.roots_at_outputs = GetParam().roots_at_outputs;
    return o;
  }
};

INSTANTIATE_TEST_SUITE_P(Configs, Cvode, ::testing::ValuesIn(kAdaptiveCases),
                         [](const ::testing::TestParamInfo<AdaptiveCase>& info) {
                           return std::string(info.param.name);
                         });

TEST_P(Cvode, DecayMatchesExponential) {
  // rtol 1e-10 over ten time constants
  EXPECT_LT(decayError(opts(), 10.0), 1e-8);
}

TEST_P(Cvode, OscillatorMatchesCosSin) {
  // rtol 1e-10 over 1.6 periods
  EXPECT_LT(oscillatorError(opts(), 10.0), 1e-8);
}

TEST_P(Cvode, StatsReflectTheSolverSetUp) {
  Oscillator p;
  auto integ = makeIntegrator(p, opts());
  double y[2] = {1.0, 0.0}, t;
  integ->reset(0.0, y);
  integ->advance(10.0, y, &t);
  const IntegratorStats s = integ->stats();
  EXPECT_GT(s.steps, 10);
  EXPECT_GE(s.rhs_evals, s.steps);
  EXPECT_GT(s.nonlin_iters, 0);
  EXPECT_GT(s.last_step, 0.0);
  EXPECT_GE(s.current_time, 10.0);
  if (GetParam().nonlinear == NonlinearSolverKind::FixedPoint) {
    EXPECT_EQ(s.jac_evals, 0);  // no linear solver at all
    EXPECT_EQ(s.lin_setups, 0);
  } else {
    EXPECT_GT(s.jac_evals, 0);
    // difference-quotient Jacobian: dense costs n = 2 RHS calls, KLU 2 colour groups (full 2 x 2)
    EXPECT_EQ(s.rhs_evals_jac, 2 * s.jac_evals);
  }
}

TEST_P(Cvode, RootsOfCosineAreFoundInTurn) {
  Oscillator p(1);
  auto integ = makeIntegrator(p, opts());
  double y[2] = {1.0, 0.0}, t = 0.0;
  int flag = 0;
  integ->reset(0.0, y);

  // x = cos t falls through zero at pi/2
  ASSERT_EQ(integ->advance(10.0, y, &t), AdvanceStatus::RootFound);
  // the root to 1e-9; the state there to the solution's accuracy at rtol 1e-10 (as
  // OscillatorMatchesCosSin: the global error is several times rtol)
  EXPECT_NEAR(t, kPi / 2, 1e-9);
  EXPECT_NEAR(y[0], 0.0, 1e-9);
  EXPECT_NEAR(y[1], -1.0, 1e-8);
  integ->rootInfo(&flag);
  EXPECT_EQ(flag, -1);

  // continuing finds the next root, not the same one again: rising at 3 pi / 2
  ASSERT_EQ(integ->advance(10.0, y, &t), AdvanceStatus::RootFound);
  EXPECT_NEAR(t, 3 * kPi / 2, 1e-9);
  integ->rootInfo(&flag);
  EXPECT_EQ(flag, +1);

  // no root in (3 pi / 2, 7], the next one at 5 pi / 2 = 7.85
  ASSERT_EQ(integ->advance(7.0, y, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(t, 7.0);
  ASSERT_EQ(integ->advance(10.0, y, &t), AdvanceStatus::RootFound);
  EXPECT_NEAR(t, 5 * kPi / 2, 1e-9);
}

// g0 = cos t falls through 0 at pi/2 and rises at 3 pi/2; g1 = -sin t rises at pi and falls at
// 2 pi (the Oscillator with two root functions): the four events in order, then t = 7 reached
void expectFourRootsInOrder(Integrator& integ) {
  double y[2] = {1.0, 0.0}, t = 0.0;
  integ.reset(0.0, y);
  const double times[4] = {kPi / 2, kPi, 3 * kPi / 2, 2 * kPi};
  const int flags[4][2] = {{-1, 0}, {0, +1}, {+1, 0}, {0, -1}};
  for (int r = 0; r < 4; ++r) {
    ASSERT_EQ(integ.advance(7.0, y, &t), AdvanceStatus::RootFound) << "root " << r;
    EXPECT_NEAR(t, times[r], 1e-9) << "root " << r;
    int f[2];
    integ.rootInfo(f);
    EXPECT_EQ(f[0], flags[r][0]) << "root " << r;
    EXPECT_EQ(f[1], flags[r][1]) << "root " << r;
  }
  EXPECT_EQ(integ.advance(7.0, y, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(t, 7.0);
}

TEST_P(Cvode, TwoRootFunctionsFireSeparately) {
  Oscillator p(2);
  auto integ = makeIntegrator(p, opts());
  expectFourRootsInOrder(*integ);
  EXPECT_GT(integ->stats().root_evals, 0);
}

TEST_P(Cvode, StopTimeIsReachedExactlyAndThenCleared) {
  // reported as ReachedTime with t_reached == tstop < tout
  Decay p;
  auto integ = makeIntegrator(p, opts());
  double y = 1.0, t = 0.0;
  integ->reset(0.0, &y);
  integ->setStopTime(1.0);
  ASSERT_EQ(integ->advance(2.0, &y, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(t, 1.0);
  EXPECT_NEAR(y, std::exp(-1.0), 1e-8);
  EXPECT_LE(integ->stats().current_time, 1.0 + 1e-12);  // no step went past tstop
  // one-shot: the next call runs to tout
  ASSERT_EQ(integ->advance(2.0, &y, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(t, 2.0);
  EXPECT_NEAR(y, std::exp(-2.0), 1e-8);
}

TEST_P(Cvode, ResetRestartsAndStatsAccumulate) {
  Decay p;
  auto integ = makeIntegrator(p, opts());
  double y = 1.0, t = 0.0;
  integ->reset(0.0, &y);
  integ->advance(1.0, &y, &t);
  const IntegratorStats first = integ->stats();
  EXPECT_NEAR(y, std::exp(-1.0), 1e-8);

  // a stop time does not survive reset()
  integ->setStopTime(1.5);
  y = 2.0;
  integ->reset(0.0, &y);
  const IntegratorStats after_reset = integ->stats();
  EXPECT_EQ(after_reset.steps, first.steps);          // nothing new yet
  EXPECT_EQ(after_reset.jac_evals, first.jac_evals);  // and nothing counted twice
  EXPECT_EQ(after_reset.rhs_evals_jac, first.rhs_evals_jac);

  ASSERT_EQ(integ->advance(2.0, &y, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(t, 2.0);
  EXPECT_NEAR(y, 2.0 * std::exp(-2.0), 2e-8);
  const IntegratorStats second = integ->stats();
  EXPECT_GT(second.steps, first.steps);
  EXPECT_GT(second.rhs_evals, first.rhs_evals);
  // twice the span again: the totals more than double
  EXPECT_GE(second.steps, 2 * first.steps);
}

TEST_P(Cvode, RecoverableRhsFailureIsRetried) {
  Faulty p(2);
  auto integ = makeIntegrator(p, opts());
  double y = 1.0, t = 0.0;
  integ->reset(0.0, &y);
  ASSERT_EQ(integ->advance(2.0, &y, &t), AdvanceStatus::ReachedTime);
  EXPECT_TRUE(p.failed_once);
  EXPECT_NEAR(y, std::exp(-2.0), 1e-8);
}

TEST_P(Cvode, FatalRhsFailureIsNumericalError) {
  Faulty p(0);
  auto integ = makeIntegrator(p, opts());
  double y = 1.0;
  integ->reset(0.0, &y);
  expectSilentNumericalError(*integ, &y, 2.0, {"CVode: CV_", "at t = "});
}

TEST_P(Cvode, ExceptionFromRhsPropagates) {
  Faulty p(1);
  auto integ = makeIntegrator(p, opts());
  double y = 1.0;
  integ->reset(0.0, &y);
  expectProblemException(*integ, &y, 2.0, "boom");
}

// ---- CVODE specifics ----

// max_steps = 5 toward t = 100: CVODE's CV_TOO_MUCH_WORK with its own message, nothing on
// stderr, after exactly the five steps (also when roots are checked once per step, CV_ONE_STEP,
// where the wrapper counts the steps of one advance)
void expectTooMuchWorkAfterFiveSteps(bool roots_at_outputs) {
  Decay p;
  IntegratorOptions o = adaptive(Method::Adams);
  o.max_steps = 5;
  o.roots_at_outputs = roots_at_outputs;
  auto integ = makeIntegrator(p, o);
  double y = 1.0, t = 0.0;
  integ->reset(0.0, &y);
  ::testing::internal::CaptureStderr();
  try {
    integ->advance(100.0, &y, &t);
    ADD_FAILURE() << "no exception";
  } catch (const NumericalError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("CVode: CV_TOO_MUCH_WORK at t = ", 0), 0u) << what;
    EXPECT_NE(what.find("mxstep"), std::string::npos) << what;  // CVODE's own message
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(integ->stats().steps, 5);
}

TEST(CvodeErrors, TooMuchWorkNamesFlagAndCvodeMessageSilently) { expectTooMuchWorkAfterFiveSteps(true); }

TEST(CvodeErrors, TooMuchWorkOncePerStepToo) { expectTooMuchWorkAfterFiveSteps(false); }

// the roots (time, state, direction) and the step count of the Oscillator with two root
// functions from 0 to 7, with outputs every `every` (0: none), the first step sized for t = 7
struct RootRun {
  std::vector<double> t, x, v;
  std::vector<int> f0, f1;
  long steps = 0, root_evals = 0;
  double max_output_error = 0.0;
};
RootRun rootsWithOutputs(bool roots_at_outputs, double every) {
  Oscillator p(2);
  IntegratorOptions o = adaptive(Method::Adams, NonlinearSolverKind::FixedPoint);
  o.roots_at_outputs = roots_at_outputs;
  auto integ = makeIntegrator(p, o);
  double y[2] = {1.0, 0.0}, t = 0.0;
  integ->reset(0.0, y);
  integ->setHorizon(7.0);
  RootRun r;
  int k = 1;
  while (t < 7.0) {
    const double tout = every > 0.0 ? std::min(7.0, k * every) : 7.0;
    if (integ->advance(tout, y, &t) == AdvanceStatus::ReachedTime) {
      r.max_output_error = std::max({r.max_output_error, std::abs(y[0] - std::cos(t)), std::abs(y[1] + std::sin(t))});
      ++k;
      continue;
    }
    int f[2];
    integ->rootInfo(f);
    r.t.push_back(t);
    r.x.push_back(y[0]);
    r.v.push_back(y[1]);
    r.f0.push_back(f[0]);
    r.f1.push_back(f[1]);
  }
  r.steps = integ->stats().steps;
  r.root_evals = integ->stats().root_evals;
  return r;
}

TEST(CvodeStepwise, RootsAndStepsDoNotDependOnTheOutputTimes) {
  const RootRun none = rootsWithOutputs(false, 0.0), dense = rootsWithOutputs(false, 0.01);
  ASSERT_EQ(none.t.size(), 4u);
  // the same steps and the same roots to the bit, with no outputs or 700 of them
  EXPECT_EQ(dense.steps, none.steps);
  EXPECT_EQ(dense.root_evals, none.root_evals);
  EXPECT_EQ(dense.t, none.t);
  EXPECT_EQ(dense.x, none.x);
  EXPECT_EQ(dense.v, none.v);
  EXPECT_EQ(dense.f0, none.f0);
  EXPECT_EQ(dense.f1, none.f1);
  // the roots where they are, and the interpolated outputs on the solution (rtol 1e-10)
  const double times[4] = {kPi / 2, kPi, 3 * kPi / 2, 2 * kPi};
  for (int r = 0; r < 4; ++r) EXPECT_NEAR(none.t[r], times[r], 1e-9) << r;
  EXPECT_LT(dense.max_output_error, 1e-8);
  // CV_NORMAL evaluates the roots at every output time as well (and sizes its first step for the
  // first output, so its path differs by the integration error)
  const RootRun normal = rootsWithOutputs(true, 0.01);
  EXPECT_GT(normal.root_evals, dense.root_evals + 600);
  ASSERT_EQ(normal.t.size(), 4u);
  for (int r = 0; r < 4; ++r) EXPECT_NEAR(normal.t[r], times[r], 1e-9) << r;
}

// what a StepObserver is given
struct StepLog : StepObserver {
  std::vector<double> t, x, v;
  void stepEnd(double time, const double* y) override {
    t.push_back(time);
    x.push_back(y[0]);
    v.push_back(y[1]);
  }
};

// the oscillator (x, v) = (cos t, -sin t) with `roots` root functions, CVODE Adams stepwise
// (roots once per step), a StepLog watching, started at t = 0
struct LoggedOscillator {
  explicit LoggedOscillator(int roots) : p(roots) {
    options = adaptive(Method::Adams, NonlinearSolverKind::FixedPoint);
    options.roots_at_outputs = false;
    integ = makeIntegrator(p, options);
    integ->setStepObserver(&log);
    integ->reset(0.0, y);
  }
  Oscillator p;
  IntegratorOptions options;
  StepLog log;
  std::unique_ptr<Integrator> integ;
  double y[2] = {1.0, 0.0};
  double t = 0.0;
};

// two root functions, 0 to 7, outputs every `every` (0: none); the step ends checked against
// CVODE's own current time after every advance
StepLog stepEndsWithOutputs(double every) {
  LoggedOscillator run(2);
  auto& integ = run.integ;
  StepLog& log = run.log;
  double* y = run.y;
  double& t = run.t;
  integ->setHorizon(7.0);
  int k = 1, roots = 0;
  while (t < 7.0) {
    const double tout = every > 0.0 ? std::min(7.0, k * every) : 7.0;
    const AdvanceStatus st = integ->advance(tout, y, &t);
    const double tn = integ->stats().current_time;  // CVODE's step end (CVodeGetCurrentTime)
    // a root (x or v zero: a multiple of pi/2) inside the step, past the output
    const bool root_ahead = std::floor(tn / (kPi / 2)) > std::floor(t / (kPi / 2));
    if (!log.t.empty() && st == AdvanceStatus::ReachedTime && !root_ahead) {
      // an output inside the last step: its end has been reported
      EXPECT_EQ(log.t.back(), tn) << t;
    } else if (st == AdvanceStatus::ReachedTime) {
      // that step holds a root after the output: not reported yet
      if (!log.t.empty()) { EXPECT_LT(log.t.back(), t); }
    } else if (st == AdvanceStatus::RootFound) {
      // a root: the end of its step lies past it and is not reported yet
      ++roots;
      EXPECT_GT(integ->stats().current_time, t);
      if (!log.t.empty()) { EXPECT_LT(log.t.back(), t); }
    }
    if (st == AdvanceStatus::ReachedTime) ++k;
  }
  EXPECT_EQ(roots, 4);
  // every step once, in time order, on the solution (rtol 1e-10)
  EXPECT_EQ(static_cast<long>(log.t.size()), integ->stats().steps);
  for (std::size_t i = 0; i < log.t.size(); ++i) {
    if (i > 0) { EXPECT_GT(log.t[i], log.t[i - 1]) << i; }
    EXPECT_NEAR(log.x[i], std::cos(log.t[i]), 1e-8) << i;
    EXPECT_NEAR(log.v[i], -std::sin(log.t[i]), 1e-8) << i;
  }
  return log;
}

TEST(CvodeStepwise, TheStepObserverSeesEveryStepEndOnThePathOnce) {
  const StepLog none = stepEndsWithOutputs(0.0), dense = stepEndsWithOutputs(0.01);
  // the same step ends to the bit with no outputs or 700 of them
  EXPECT_EQ(none.t, dense.t);
  EXPECT_EQ(none.x, dense.x);
  EXPECT_EQ(none.v, dense.v);
}

TEST(CvodeStepwise, AStepEndPastARootWhereTheCallerStopsIsNeverReported) {
  LoggedOscillator run(1);
  auto& integ = run.integ;
  StepLog& log = run.log;
  double* y = run.y;
  double& t = run.t;
  ASSERT_EQ(integ->advance(3.0, y, &t), AdvanceStatus::RootFound);
  EXPECT_NEAR(t, kPi / 2, 1e-9);
  ASSERT_FALSE(log.t.empty());
  EXPECT_LT(log.t.back(), t);
  const long before = integ->stats().steps;
  EXPECT_EQ(static_cast<long>(log.t.size()), before - 1);  // the root's step is not reported
  // the caller restarts at the root (as the planner at an event), with a stop time
  integ->reset(t, y);
  integ->setStopTime(2.5);
  ASSERT_EQ(integ->advance(3.0, y, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(t, 2.5);
  // the steps after the restart, each once; the last one is the stop time's, with its state
  EXPECT_EQ(static_cast<long>(log.t.size()), integ->stats().steps - 1);
  EXPECT_EQ(log.t.back(), 2.5);
  EXPECT_EQ(log.x.back(), y[0]);
  EXPECT_EQ(log.v.back(), y[1]);
  for (std::size_t i = 1; i < log.t.size(); ++i) EXPECT_GT(log.t[i], log.t[i - 1]) << i;
  // CV_NORMAL mode does not show its steps; no observer is always accepted
  IntegratorOptions normal = run.options;
  normal.roots_at_outputs = true;
  auto n = makeIntegrator(run.p, normal);
  EXPECT_THROW(n->setStepObserver(&log), std::logic_error);
  EXPECT_NO_THROW(n->setStepObserver(nullptr));
}

TEST(CvodeStepwise, TheHorizonSizesTheFirstStepNotTheFirstOutput) {
  // CVODE bounds its first step by a tenth of the distance to the tout of its first call: the
  // first output (0.01 s) without a horizon, the horizon (10 s) with one. At rtol 1e-3 the
  // accuracy allows a first step of about 0.02 s, so the horizon's run passes 0.01 in fewer steps
  auto steps = [](bool horizon) {
    Decay p;
    IntegratorOptions o = adaptive(Method::Adams);
    o.rtol = 1e-3;
    o.atol = 1e-6;
    o.roots_at_outputs = false;
    auto integ = makeIntegrator(p, o);
    double y = 1.0, t = 0.0;
    integ->reset(0.0, &y);
    if (horizon) integ->setHorizon(10.0);
    integ->advance(0.01, &y, &t);
    EXPECT_EQ(t, 0.01);
    EXPECT_NEAR(y, std::exp(-0.01), 1e-3);  // rtol 1e-3
    return integ->stats().steps;
  };
  EXPECT_LT(steps(true), steps(false));
}

TEST(CvodeErrors, ExceptionFromJacobianPropagates) {
  ThrowingJacobian p;
  auto integ = makeIntegrator(p, adaptive(Method::BDF));
  double y[2] = {1.0, 0.0}, t = 0.0;
  integ->reset(0.0, y);
  try {
    integ->advance(1.0, y, &t);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "jacobian boom");
  }
}

TEST(CvodeErrors, AdvanceBeforeResetAndStopTimeBehind) {
  Decay p;
  auto integ = makeIntegrator(p, adaptive(Method::Adams));
  double y = 1.0, t = 0.0;
  EXPECT_THROW(integ->advance(1.0, &y, &t), InputError);
  integ->reset(0.0, &y);
  integ->advance(1.0, &y, &t);
  EXPECT_THROW(integ->setStopTime(0.5), InputError);
}

TEST(CvodeKlu, HeatChainWithEveryJacobianSource) {
  // coloured finite differences, analytic sparse, analytic dense gathered on the pattern
  for (HeatChain::Jac jac : {HeatChain::Jac::None, HeatChain::Jac::Sparse, HeatChain::Jac::Dense}) {
    HeatChain p(jac);
    auto integ = makeIntegrator(
        p, adaptive(Method::BDF, NonlinearSolverKind::Newton, LinearSolverKind::KLU));
    std::vector<double> y = p.initial(), y0 = y;
    double t = 0.0;
    integ->reset(0.0, y.data());
    ASSERT_EQ(integ->advance(5.0, y.data(), &t), AdvanceStatus::ReachedTime);
    double err = 0.0;
    for (int j = 0; j < p.n; ++j)
      err = std::max(err, std::abs(y[j] - std::exp(p.lambda() * 5.0) * y0[j]));
    EXPECT_LT(err, 1e-8) << "jacobian source " << static_cast<int>(jac);

    const IntegratorStats s = integ->stats();
    EXPECT_GT(s.jac_evals, 0);
    if (jac == HeatChain::Jac::None) {
      EXPECT_EQ(s.rhs_evals_jac, 3 * s.jac_evals);  // tridiagonal: 3 colour groups for n = 10
    } else {
      EXPECT_EQ(s.rhs_evals_jac, 0);
    }
  }
}

TEST(CvodeKlu, DenseAndKluAgree) {
  HeatChain p(HeatChain::Jac::None);
  std::vector<double> yd = p.initial(), yk = p.initial();
  double t;
  auto dense = makeIntegrator(p, adaptive(Method::BDF));
  auto klu =
      makeIntegrator(p, adaptive(Method::BDF, NonlinearSolverKind::Newton, LinearSolverKind::KLU));
  dense->reset(0.0, yd.data());
  klu->reset(0.0, yk.data());
  dense->advance(3.0, yd.data(), &t);
  klu->advance(3.0, yk.data(), &t);
  for (int j = 0; j < p.n; ++j) EXPECT_NEAR(yd[j], yk[j], 1e-9);
}

TEST(CvodeProjection, KeepsTheCircleRadius) {
  // loose tolerances over 16 periods; the stop time makes the output a (projected) step end
  auto run = [](bool projection, IntegratorStats* stats) {
    Circle p;
    IntegratorOptions o = adaptive(Method::BDF);
    o.rtol = 1e-4;
    o.atol = 1e-8;
    o.projection = projection;
    auto integ = makeIntegrator(p, o);
    double y[2] = {1.0, 0.0}, t = 0.0;
    integ->reset(0.0, y);
    integ->setStopTime(100.0);
    EXPECT_EQ(integ->advance(100.0, y, &t), AdvanceStatus::ReachedTime);
    EXPECT_EQ(t, 100.0);
    *stats = integ->stats();
    return std::abs(std::hypot(y[0], y[1]) - 1.0);
  };
  IntegratorStats with, without;
  const double drift_projected = run(true, &with);
  const double drift_free = run(false, &without);
  EXPECT_LT(drift_projected, 1e-12);
  EXPECT_GT(drift_free, 1e-6);  // BDF alone loses the invariant
  EXPECT_GT(with.proj_evals, 0);
  EXPECT_EQ(without.proj_evals, 0);
}

// ---- fixed-step methods ----

TEST(FixedStep, Rk4ConvergesAtFourthOrder) {
  // halving dt divides the error by 2^4
  const double e1 = oscillatorError(fixedStep(Method::RK4, 0.1), 10.0);
  const double e2 = oscillatorError(fixedStep(Method::RK4, 0.05), 10.0);
  EXPECT_LT(e2, 1e-5);
  EXPECT_NEAR(e1 / e2, 16.0, 2.0);
  const double d1 = decayError(fixedStep(Method::RK4, 0.1), 5.0);
  const double d2 = decayError(fixedStep(Method::RK4, 0.05), 5.0);
  EXPECT_NEAR(d1 / d2, 16.0, 2.0);
}

TEST(FixedStep, EulerConvergesAtFirstOrder) {
  const double e1 = decayError(fixedStep(Method::Euler, 1e-3), 5.0);
  const double e2 = decayError(fixedStep(Method::Euler, 5e-4), 5.0);
  EXPECT_LT(e2, 1e-4);
  EXPECT_NEAR(e1 / e2, 2.0, 0.1);
  const double o1 = oscillatorError(fixedStep(Method::Euler, 1e-3), 3.0);
  const double o2 = oscillatorError(fixedStep(Method::Euler, 5e-4), 3.0);
  EXPECT_NEAR(o1 / o2, 2.0, 0.1);
}

TEST(FixedStep, StepCountsAndHermiteOutput) {
  Oscillator p;
  auto integ = makeIntegrator(p, fixedStep(Method::RK4, 0.01));
  double y[2] = {1.0, 0.0}, t = 0.0;
  integ->reset(0.0, y);

  // tout inside a step: the step is taken, the output interpolated, the state kept at the step end
  ASSERT_EQ(integ->advance(0.123, y, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(t, 0.123);
  EXPECT_NEAR(y[0], std::cos(0.123), 1e-9);
  EXPECT_NEAR(y[1], -std::sin(0.123), 1e-9);
  IntegratorStats s = integ->stats();
  EXPECT_EQ(s.steps, 13);
  EXPECT_NEAR(s.current_time, 0.13, 1e-15);
  EXPECT_EQ(s.rhs_evals, 1 + 4 * 13);  // f(t0), then 4 per RK4 step

  // on the grid: exactly 100 steps to t = 1
  ASSERT_EQ(integ->advance(1.0, y, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(integ->stats().steps, 100);
  EXPECT_NEAR(y[0], std::cos(1.0), 1e-9);
}

TEST(FixedStep, AGridPointShortOfToutByRoundingReachesItWithinMaxSteps) {
  // 500000 * 1e-7 = 0.049999999999999996 and 150 * 0.001 < 3 * 0.05: the last of max_steps steps
  // lands within rounding of tout, which counts as reaching it
  ASSERT_LT(500000 * 1e-7, 0.05);
  ASSERT_LT(150 * 0.001, 3 * 0.05);
  for (Method m : {Method::RK4, Method::Euler}) {
    SCOPED_TRACE(toString(m));
    Decay p;
    IntegratorOptions o = fixedStep(m, 1e-7);
    o.max_steps = 500000;
    auto integ = makeIntegrator(p, o);
    double y = 1.0, t = 0.0;
    integ->reset(0.0, &y);
    ASSERT_EQ(integ->advance(0.05, &y, &t), AdvanceStatus::ReachedTime);
    EXPECT_EQ(t, 0.05);
    EXPECT_EQ(integ->stats().steps, 500000);
    EXPECT_NEAR(y, std::exp(-0.05), m == Method::RK4 ? 1e-12 : 1e-8);  // rounding over 500000 steps
    // the next interval: 1e6 * 1e-7 = 0.09999999999999999, 1.4e-17 short of 0.1 (more than 1e-10 dt)
    ASSERT_LT(1000000 * 1e-7, 0.1);
    ASSERT_EQ(integ->advance(0.1, &y, &t), AdvanceStatus::ReachedTime);
    EXPECT_EQ(t, 0.1);
    EXPECT_EQ(integ->stats().steps, 1000000);
    EXPECT_NEAR(y, std::exp(-0.1), m == Method::RK4 ? 1e-12 : 1e-8);

    // one step fewer than needed still fails
    o.max_steps = 499999;
    auto short_of = makeIntegrator(p, o);
    y = 1.0;
    short_of->reset(0.0, &y);
    EXPECT_THROW(short_of->advance(0.05, &y, &t), NumericalError);

    // output times k * 0.05, 50 steps of 0.001 each
    o = fixedStep(m, 0.001);
    o.max_steps = 50;
    auto sampled = makeIntegrator(p, o);
    y = 1.0;
    sampled->reset(0.0, &y);
    for (int k = 1; k <= 6; ++k) {
      const double tout = k * 0.05;
      ASSERT_EQ(sampled->advance(tout, &y, &t), AdvanceStatus::ReachedTime) << tout;
      EXPECT_EQ(t, tout);
      EXPECT_NEAR(y, std::exp(-tout), m == Method::RK4 ? 1e-12 : 1e-3);
    }
    EXPECT_EQ(sampled->stats().steps, 300);
  }
}

TEST(FixedStep, StopTimeShortensTheLastStep) {
  Decay p;
  auto integ = makeIntegrator(p, fixedStep(Method::RK4, 0.3));
  double y = 1.0, t = 0.0;
  integ->reset(0.0, &y);
  integ->setStopTime(1.0);
  ASSERT_EQ(integ->advance(2.0, &y, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(t, 1.0);
  IntegratorStats s = integ->stats();
  EXPECT_EQ(s.steps, 4);  // 0.3, 0.6, 0.9, then 0.1 to land on 1.0
  EXPECT_EQ(s.current_time, 1.0);
  EXPECT_NEAR(s.last_step, 0.1, 1e-15);
  EXPECT_NEAR(y, std::exp(-1.0), 1e-4);
  // cleared: the grid resumes from the stop time (1.3, 1.6, 1.9, 2.2)
  ASSERT_EQ(integ->advance(2.0, &y, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(t, 2.0);
  EXPECT_EQ(integ->stats().steps, 8);
  EXPECT_NEAR(integ->stats().current_time, 2.2, 1e-14);
  EXPECT_NEAR(y, std::exp(-2.0), 1e-4);
}

TEST(FixedStep, Rk4RootsOfCosine) {
  Oscillator p(1);
  auto integ = makeIntegrator(p, fixedStep(Method::RK4, 1e-3));
  double y[2] = {1.0, 0.0}, t = 0.0;
  int flag = 0;
  integ->reset(0.0, y);
  ASSERT_EQ(integ->advance(10.0, y, &t), AdvanceStatus::RootFound);
  EXPECT_NEAR(t, kPi / 2, 1e-9);
  EXPECT_NEAR(y[0], 0.0, 1e-9);
  integ->rootInfo(&flag);
  EXPECT_EQ(flag, -1);
  ASSERT_EQ(integ->advance(10.0, y, &t), AdvanceStatus::RootFound);
  EXPECT_NEAR(t, 3 * kPi / 2, 1e-9);
  integ->rootInfo(&flag);
  EXPECT_EQ(flag, +1);
  EXPECT_GT(integ->stats().root_evals, 0);
}

TEST(FixedStep, Rk4TwoRootFunctionsFireSeparately) {
  Oscillator p(2);
  auto integ = makeIntegrator(p, fixedStep(Method::RK4, 1e-3));
  expectFourRootsInOrder(*integ);
}

TEST(FixedStep, RootAfterToutInTheSameStepIsReportedNextCall) {
  // dt = 0.1: the step [1.5, 1.6] holds the root pi/2 = 1.5708 and the output time 1.55
  Oscillator p(1);
  auto integ = makeIntegrator(p, fixedStep(Method::RK4, 0.1));
  double y[2] = {1.0, 0.0}, t = 0.0;
  integ->reset(0.0, y);
  ASSERT_EQ(integ->advance(1.55, y, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(t, 1.55);
  EXPECT_NEAR(y[0], std::cos(1.55), 1e-5);  // RK4 at dt = 0.1
  ASSERT_EQ(integ->advance(3.0, y, &t), AdvanceStatus::RootFound);
  EXPECT_NEAR(t, kPi / 2, 1e-5);
}

TEST(FixedStep, TheStepObserverSeesTheStepsWithoutARoot) {
  // dt = 0.1: the step [1.5, 1.6] holds the root pi/2; the integration restarts there
  Oscillator p(1);
  auto integ = makeIntegrator(p, fixedStep(Method::RK4, 0.1));
  StepLog log;
  integ->setStepObserver(&log);
  double y[2] = {1.0, 0.0}, t = 0.0;
  integ->reset(0.0, y);
  ASSERT_EQ(integ->advance(3.0, y, &t), AdvanceStatus::RootFound);
  const double t_root = t;
  ASSERT_EQ(log.t.size(), 15u);  // 0.1 .. 1.5
  for (std::size_t i = 0; i < log.t.size(); ++i) {
    EXPECT_NEAR(log.t[i], 0.1 * static_cast<double>(i + 1), 1e-14) << i;
    EXPECT_NEAR(log.x[i], std::cos(log.t[i]), 1e-5) << i;  // RK4 at dt = 0.1
  }
  ASSERT_EQ(integ->advance(3.0, y, &t), AdvanceStatus::ReachedTime);
  // every step but the root's, the grid from the root on (its last step end past 3.0)
  EXPECT_EQ(static_cast<long>(log.t.size()), integ->stats().steps - 1);
  EXPECT_NEAR(log.t[15], t_root + 0.1, 1e-14);
  EXPECT_GE(log.t.back(), 3.0);
  EXPECT_EQ(log.t.back(), integ->stats().current_time);
}

TEST(FixedStep, ResetRestartsAndStatsAccumulate) {
  Decay p;
  auto integ = makeIntegrator(p, fixedStep(Method::RK4, 0.01));
  double y = 1.0, t = 0.0;
  integ->reset(0.0, &y);
  integ->advance(1.0, &y, &t);
  EXPECT_EQ(integ->stats().steps, 100);
  integ->setStopTime(1.5);
  y = 2.0;
  integ->reset(0.0, &y);  // clears the stop time
  ASSERT_EQ(integ->advance(2.0, &y, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(t, 2.0);
  EXPECT_NEAR(y, 2.0 * std::exp(-2.0), 1e-9);
  EXPECT_EQ(integ->stats().steps, 300);
  EXPECT_EQ(integ->stats().rhs_evals, (1 + 4 * 100) + (1 + 4 * 200));
}

TEST(FixedStep, RhsFailureAndExceptions) {
  for (Method m : {Method::RK4, Method::Euler}) {
    Faulty fails(0), throws(1), recoverable(2);
    double y = 1.0, t = 0.0;
    auto a = makeIntegrator(fails, fixedStep(m, 0.01));
    a->reset(0.0, &y);
    EXPECT_THROW(a->advance(1.0, &y, &t), NumericalError);
    EXPECT_THROW(a->advance(1.0, &y, &t), InputError);  // needs reset() after a failure

    // no step-size control: even a recoverable failure is fatal
    y = 1.0;
    auto c = makeIntegrator(recoverable, fixedStep(m, 0.01));
    c->reset(0.0, &y);
    EXPECT_THROW(c->advance(1.0, &y, &t), NumericalError);

    y = 1.0;
    auto b = makeIntegrator(throws, fixedStep(m, 0.01));
    b->reset(0.0, &y);
    try {
      b->advance(1.0, &y, &t);
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "boom");
    }
  }
}

// ---- options ----

TEST(Options, NamesRoundTrip) {
  for (Method m : {Method::Adams, Method::BDF, Method::RK4, Method::Euler, Method::IDA}) {
    EXPECT_EQ(parseMethod(toString(m)), m);
  }
  for (LinearSolverKind k : {LinearSolverKind::Dense, LinearSolverKind::KLU}) {
    EXPECT_EQ(parseLinearSolver(toString(k)), k);
  }
  for (NonlinearSolverKind k : {NonlinearSolverKind::Newton, NonlinearSolverKind::FixedPoint}) {
    EXPECT_EQ(parseNonlinearSolver(toString(k)), k);
  }
  try {
    parseMethod("rk45");
    ADD_FAILURE() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("adams|bdf|rk4|euler|ida"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rk45"), std::string::npos) << e.what();
  }
  try {
    parseLinearSolver("lu");
    ADD_FAILURE() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dense|klu"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parseNonlinearSolver("picard"), InputError);
}

// ---- the table of statistics fields ----

TEST(Stats, TableCoversEveryCounterAndDrivesSumsDifferencesAndText) {
  // every long member is listed once: a counter added to IntegratorStats but not to the table
  // changes the size below
  constexpr std::size_t kCounters = std::size(kIntegratorStatsFields);
  EXPECT_EQ(sizeof(IntegratorStats), kCounters * sizeof(long) + 2 * sizeof(double));
  IntegratorStats a, b;
  long k = 1;
  for (const IntegratorStatsField& f : kIntegratorStatsFields) {
    EXPECT_EQ(a.*f.member, 0) << f.name << " listed twice";
    a.*f.member = 100 * k;
    b.*f.member = k++;
  }
  a.last_step = 0.5;
  a.current_time = 2.0;
  const IntegratorStats d = a.since(b);
  IntegratorStats sum = b;
  sum += d;
  const std::string text = toString(a);
  k = 1;
  for (const IntegratorStatsField& f : kIntegratorStatsFields) {
    EXPECT_EQ(d.*f.member, 99 * k) << f.name;
    EXPECT_EQ(sum.*f.member, 100 * k) << f.name;
    const std::string entry = std::string(f.key) + "=" + std::to_string(100 * k++) + " ";
    EXPECT_NE(text.find(entry), std::string::npos) << entry << " in " << text;
    EXPECT_GT(std::strlen(f.help), 0u) << f.name;
  }
  EXPECT_EQ(sum.last_step, 0.5);
  EXPECT_EQ(sum.current_time, 2.0);
  EXPECT_EQ(text.substr(0, 8), "steps=10");
  EXPECT_NE(text.find(" last_step=0.5 t=2"), std::string::npos) << text;
}

TEST(Options, NonlinearConvergenceCoefficientIsAutomaticAndReachesCvode) {
  IntegratorOptions o = adaptive(Method::Adams);
  o.nonlinear = NonlinearSolverKind::FixedPoint;
  EXPECT_EQ(effectiveNonlinearConvergenceCoef(o), 1.0);  // PECE-like functional iteration
  o.nonlinear = NonlinearSolverKind::Newton;
  EXPECT_EQ(effectiveNonlinearConvergenceCoef(o), 0.1);  // CVODE's default
  o = adaptive(Method::BDF);
  EXPECT_EQ(effectiveNonlinearConvergenceCoef(o), 0.1);
  o.nonlinear_convergence_coef = 0.3;
  EXPECT_EQ(effectiveNonlinearConvergenceCoef(o), 0.3);
  // CVODE gets it: with the tight 0.1 the fixed-point iteration needs more iterations per step
  auto iterationsPerStep = [](double coef) {
    Oscillator p;
    IntegratorOptions a = adaptive(Method::Adams);
    a.nonlinear = NonlinearSolverKind::FixedPoint;
    a.nonlinear_convergence_coef = coef;
    auto integ = makeIntegrator(p, a);
    double y[2] = {1.0, 0.0}, t;
    integ->reset(0.0, y);
    integ->advance(10.0, y, &t);
    return double(integ->stats().nonlin_iters) / double(integ->stats().steps);
  };
  EXPECT_GT(iterationsPerStep(0.1), 1.3 * iterationsPerStep(1.0));
}

TEST(Options, BadValuesAreInputErrorsNamingTheOption) {
  Oscillator osc;
  Decay decay;
  Circle circle;
  struct NoPattern : OdeProblem {
    int size() const override { return 1; }
    int rhs(double, const double* y, double* f) override {
      f[0] = -y[0];
      return 0;
    }
  } no_pattern;

  IntegratorOptions o = adaptive(Method::Adams);
  o.rtol = -1.0;
  EXPECT_EQ(inputError(osc, o), "integrator option rtol: must be finite and > 0, got -1");
  o.rtol = 0.0;
  EXPECT_NE(inputError(osc, o).find("rtol"), std::string::npos);

  o = adaptive(Method::BDF);
  o.atol = -1e-3;
  EXPECT_NE(inputError(osc, o).find("option atol:"), std::string::npos);
  o = adaptive(Method::BDF);
  o.atol_vector = {1e-8};  // wrong size: SizeError, an InputError
  EXPECT_NE(inputError(osc, o).find("atol_vector: expected 2, got 1"), std::string::npos);
  o.atol_vector = {1e-8, -1.0};
  EXPECT_NE(inputError(osc, o).find("atol_vector"), std::string::npos);
  o = adaptive(Method::BDF);
  o.max_order = 6;
  EXPECT_NE(inputError(osc, o).find("max_order"), std::string::npos);
  o = adaptive(Method::Adams);
  o.max_order = 13;
  EXPECT_NE(inputError(osc, o).find("max_order"), std::string::npos);
  o = adaptive(Method::Adams);
  o.max_steps = 0;
  EXPECT_NE(inputError(osc, o).find("max_steps"), std::string::npos);
  o = adaptive(Method::Adams);
  o.max_step = -1.0;
  EXPECT_NE(inputError(osc, o).find("max_step:"), std::string::npos);
  o = adaptive(Method::Adams);
  o.nonlinear_convergence_coef = -0.1;
  EXPECT_NE(inputError(osc, o).find("nonlinear_convergence_coef"), std::string::npos);

  // projection: BDF only, and the problem must implement it
  o = adaptive(Method::Adams);
  o.projection = true;
  EXPECT_NE(inputError(circle, o).find("projection: needs method bdf"), std::string::npos);
  o.method = Method::RK4;
  EXPECT_NE(inputError(circle, o).find("projection"), std::string::npos);
  o.method = Method::BDF;
  EXPECT_NE(inputError(osc, o).find("projection"), std::string::npos);
  EXPECT_EQ(inputError(circle, o), "");

  // KLU needs a pattern and Newton
  o = adaptive(Method::BDF, NonlinearSolverKind::Newton, LinearSolverKind::KLU);
  EXPECT_NE(inputError(no_pattern, o).find("linear_solver"), std::string::npos);
  EXPECT_EQ(inputError(decay, o), "");
  o.nonlinear = NonlinearSolverKind::FixedPoint;
  EXPECT_NE(inputError(decay, o).find("linear_solver"), std::string::npos);

  // fixed step: dt > 0 and finite; tolerances are ignored
  IntegratorOptions f = fixedStep(Method::RK4, 0.0);
  EXPECT_EQ(inputError(osc, f), "integrator option dt: must be finite and > 0, got 0");
  f = fixedStep(Method::Euler, std::nan(""));
  EXPECT_NE(inputError(osc, f).find("option dt"), std::string::npos);
  f = fixedStep(Method::RK4, 0.1);
  f.rtol = -1.0;
  EXPECT_EQ(inputError(osc, f), "");
}

// ---- the coloured finite-difference sparse Jacobian ----

TEST(SparsePattern, NormalizedSortedWithDiagonal) {
  // column 0: rows {2, 0, 2}; column 1: {} ; column 2: {1}
  std::vector<int> index;
  const detail::CscPattern p = detail::normalizePattern(3, {0, 3, 3, 4}, {2, 0, 2, 1}, &index);
  EXPECT_EQ(p.colptr, (std::vector<int>{0, 2, 3, 5}));
  EXPECT_EQ(p.rowind, (std::vector<int>{0, 2, 1, 1, 2}));
  EXPECT_EQ(index, (std::vector<int>{1, 0, 1, 3}));
  EXPECT_THROW(detail::normalizePattern(3, {0, 1, 2}, {0, 1}), SizeError);
  EXPECT_THROW(detail::normalizePattern(2, {0, 1, 2}, {0, 2}), InputError);
  EXPECT_THROW(detail::normalizePattern(2, {0, 2, 1}, {0, 1}), InputError);
}

TEST(ColouredFdJacobian, MatchesAnalyticTridiagonal) {
  const int n = 9;
  NonlinearChain p(n);
  std::vector<int> colptr{0}, rowind;
  for (int j = 0; j < n; ++j) {
    for (int i = std::max(0, j - 1); i <= std::min(n - 1, j + 1); ++i) rowind.push_back(i);
    colptr.push_back(static_cast<int>(rowind.size()));
  }
  detail::ColouredFdJacobian fd(detail::normalizePattern(n, colptr, rowind));

  // three groups {0, 3, 6}, {1, 4, 7}, {2, 5, 8}: one RHS call each
  EXPECT_EQ(fd.numGroups(), 3);
  for (int j = 0; j < n; ++j) EXPECT_EQ(fd.groupOf(j), j % 3);

  std::vector<double> y(n), fy(n), ewt(n), values(fd.pattern().nnz());
  for (int j = 0; j < n; ++j) y[j] = 0.3 + 0.1 * j * std::cos(j);
  p.rhs(0.0, y.data(), fy.data());

  // without error weights, and with CVODE-style weights (rtol 1e-6, atol 1e-8)
  for (const double* w :
       {static_cast<const double*>(nullptr), static_cast<const double*>(ewt.data())}) {
    for (int j = 0; j < n; ++j) ewt[j] = 1.0 / (1e-6 * std::abs(y[j]) + 1e-8);
    const long before = fd.rhsEvals();
    ASSERT_EQ(fd.evaluate(p, 0.0, y.data(), fy.data(), w, 1e-9, values.data()), 0);
    EXPECT_EQ(fd.rhsEvals() - before, 3);
    double err = 0.0;
    for (int j = 0; j < n; ++j) {
      for (int k = fd.pattern().colptr[j]; k < fd.pattern().colptr[j + 1]; ++k) {
        err = std::max(err, std::abs(values[k] - p.exact(y.data(), fd.pattern().rowind[k], j)));
      }
    }
    EXPECT_LT(err, 1e-6) << (w ? "with ewt" : "without ewt");
    EXPECT_GT(err, 0.0);  // it is a difference quotient, not the analytic value
  }
}

// ---- IDA on a differential-algebraic problem ----

// the oscillator as a semi-explicit index-1 DAE: x' = v, v' = z, 0 = z + x (z algebraic, the
// "spring force"); x = cos t, v = -sin t, z = -cos t from (1, 0, -1). mode: 0 fatal residual
// failure after t = 0.5, 1 throws there, 2 fails recoverably once, -1 never fails
struct DaeOscillator : DaeProblem {
  explicit DaeOscillator(int m = -1) : mode(m) {}
  int size() const override { return 3; }
  int residual(double t, const double* y, const double* yp, double* r) override {
    ++calls;
    if (t > 0.5) {
      if (mode == 0) return -1;
      if (mode == 1) throw std::runtime_error("boom");
      if (mode == 2 && !failed_once) {
        failed_once = true;
        return 1;
      }
    }
    r[0] = yp[0] - y[1];
    r[1] = yp[1] - y[2];
    r[2] = y[2] + y[0];
    return 0;
  }
  void componentKinds(double* id) const override {
    id[0] = id[1] = 1.0;
    id[2] = 0.0;
  }
  int consistentDerivative(double, const double* y, double* yp) override {
    yp[0] = y[1];
    yp[1] = y[2];
    yp[2] = -y[1];  // z' = -x'
    return 0;
  }
  int mode;
  bool failed_once = false;
  long calls = 0;
};

IntegratorOptions idaOptions() { return adaptive(Method::IDA); }

// ---- the wall-clock budget ----

// spins for about 20 microseconds per evaluation: a run to t = 1e6 with steps of at most 1e-3
// would take hours
void spin() {
  const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(20);
  while (std::chrono::steady_clock::now() < until) {
  }
}
struct SlowOscillator : Oscillator {
  int rhs(double t, const double* y, double* ydot) override {
    spin();
    return Oscillator::rhs(t, y, ydot);
  }
};
struct SlowDaeOscillator : DaeOscillator {
  int residual(double t, const double* y, const double* yp, double* r) override {
    spin();
    return DaeOscillator::residual(t, y, yp, r);
  }
};

// advance(1e6) under a budget of 0.2 s: a NumericalError naming the budget and a time reached
// past 0, thrown soon after the budget (well before the run could end)
template <class Problem>
void expectBudgetStops(Problem& p, IntegratorOptions o, std::vector<double> y) {
  SCOPED_TRACE(toString(o.method));
  o.max_wall_seconds = 0.2;
  o.max_steps = 1000000000;
  o.max_step = 1e-3;
  o.dt = 1e-3;
  const auto start = std::chrono::steady_clock::now();
  auto integ = makeIntegrator(p, o);
  double t = 0.0;
  integ->reset(0.0, y.data());
  try {
    integ->advance(1e6, y.data(), &t);
    ADD_FAILURE() << "no exception";
  } catch (const NumericalError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("max_wall_seconds: the run's wall-clock budget of 0.2 s ran out at t = ", 0), 0u) << what;
    const double reached = std::strtod(what.c_str() + what.find("at t = ") + 7, nullptr);
    EXPECT_GT(reached, 0.0) << what;
    EXPECT_LT(reached, 1e6) << what;
  }
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GE(took, 0.2);
  EXPECT_LT(took, 5.0);
}

TEST(WallBudget, EveryMethodStopsSoonAfterItsBudgetNamingTheTimeReached) {
  for (const Method m : {Method::Adams, Method::BDF, Method::RK4, Method::Euler}) {
    SlowOscillator p;
    IntegratorOptions o = adaptive(m);
    o.method = m;
    expectBudgetStops(p, o, {1.0, 0.0});
  }
  SlowDaeOscillator dae;
  expectBudgetStops(dae, idaOptions(), {1.0, 0.0, -1.0});
}

TEST(WallBudget, OutsideItsRangeIsAnInputErrorNamingTheOption) {
  Decay p;
  for (const double bad : {-1.0, 2e9, std::nan("")}) {
    IntegratorOptions o = adaptive(Method::Adams);
    o.max_wall_seconds = bad;
    try {
      makeIntegrator(p, o);
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("max_wall_seconds"), std::string::npos) << e.what();
    }
  }
}


// one period of DaeOscillator from (1, 0, -1): cos, -sin and the algebraic equation at each
// half second; returns the time reached
double runOscillatorPeriod(Integrator& integ) {
  double y[3] = {1.0, 0.0, -1.0}, t = 0.0;
  integ.reset(0.0, y);
  for (double tout = 0.5; tout <= 2.0 * kPi + 1e-12; tout += 0.5) {
    EXPECT_EQ(integ.advance(tout, y, &t), AdvanceStatus::ReachedTime);
    EXPECT_EQ(t, tout);
    EXPECT_NEAR(y[0], std::cos(t), 1e-7) << t;
    EXPECT_NEAR(y[1], -std::sin(t), 1e-7) << t;
    EXPECT_LT(std::abs(y[2] + y[0]), 1e-9) << t;  // the algebraic equation
  }
  return t;
}

TEST(Ida, OscillatorMatchesCosSinAndKeepsTheConstraint) {
  DaeOscillator p;
  auto integ = makeIntegrator(p, idaOptions());
  const double t = runOscillatorPeriod(*integ);
  const IntegratorStats s = integ->stats();
  EXPECT_GT(s.steps, 10);
  EXPECT_GT(s.rhs_evals, s.steps);      // residual evaluations
  EXPECT_GT(s.jac_evals, 0);            // Newton with a difference-quotient Jacobian
  EXPECT_GT(s.rhs_evals_jac, 0);
  EXPECT_EQ(p.calls, s.rhs_evals + s.rhs_evals_jac);
  EXPECT_GT(s.nonlin_iters, 0);
  EXPECT_NEAR(s.current_time, t, std::abs(s.last_step) + 1e-12);
}

// the problem's Jacobian dF/dy + cj dF/dy' and its own factorisation (DaeProblem::jacobian,
// factorNewton, solveNewton): IDA uses them instead of its difference quotients
struct DaeOscillatorWithJacobian : DaeOscillator {
  bool hasJacobian() const override { return true; }
  int jacobian(double, double cj, const double*, const double*, const double*, double* J) override {
    ++jacobians;
    Eigen::Map<Eigen::Matrix3d> m(J);
    m << cj, -1.0, 0.0,  //
        0.0, cj, -1.0,   //
        1.0, 0.0, 1.0;
    return 0;
  }
  bool hasNewtonSolver() const override { return true; }
  int factorNewton(const double* J, double cj) override {
    ++factors;
    EXPECT_EQ(J[0], cj);  // the matrix the last jacobian() wrote, for its cj
    lu.compute(Eigen::Map<const Eigen::Matrix3d>(J));
    return 0;
  }
  int solveNewton(double* b) override {
    ++solves;
    Eigen::Map<Eigen::Vector3d> z(b);
    z = lu.solve(Eigen::Vector3d(z));
    return 0;
  }
  Eigen::PartialPivLU<Eigen::Matrix3d> lu;
  long jacobians = 0, factors = 0, solves = 0;
};

TEST(Ida, UsesTheProblemsJacobianAndNewtonSolver) {
  DaeOscillatorWithJacobian p;
  auto integ = makeIntegrator(p, idaOptions());
  runOscillatorPeriod(*integ);
  const IntegratorStats s = integ->stats();
  EXPECT_EQ(s.rhs_evals_jac, 0);  // no difference quotients
  EXPECT_EQ(p.calls, s.rhs_evals);
  EXPECT_EQ(s.jac_evals, p.jacobians);
  EXPECT_GT(p.jacobians, 0);
  EXPECT_EQ(p.factors, p.jacobians);
  EXPECT_GE(p.solves, s.nonlin_iters);
}

// DaeProblem::newtonJacobian's hint (CVODE's policy for a saved Jacobian): a problem that,
// whenever it may reuse, hands back a matrix with one column ten times too large (Newton then
// converges badly or not at all) still integrates accurately, because a fresh
// matrix follows the first step after a reset, every 51 steps, a convergence failure, and a
// request again at the same (t, cj)
struct DaeOscillatorReusingBadly : DaeOscillatorWithJacobian {
  int newtonJacobian(double t, double cj, const double* y, const double* yp, const double* r, double* J,
                     bool may_reuse) override {
    calls_.push_back({t, cj, may_reuse});
    jacobian(t, cj, y, yp, r, J);
    if (may_reuse)
      for (int i = 3; i < 6; ++i) J[i] *= 10.0;  // column 1 (J(0, 0) = cj stays, factorNewton checks it)
    return 0;
  }
  struct Call {
    double t, cj;
    bool may_reuse;
  };
  std::vector<Call> calls_;
};

TEST(Ida, OffersTheJacobianForReuseOnlyWhenCvodeWould) {
  DaeOscillatorReusingBadly p;
  auto integ = makeIntegrator(p, idaOptions());
  for (int run = 0; run < 2; ++run) {  // a reset asks for a fresh matrix again
    const std::size_t first = p.calls_.size();
    runOscillatorPeriod(*integ);
    ASSERT_GT(p.calls_.size(), first + 2);
    EXPECT_FALSE(p.calls_[first].may_reuse) << run;
  }
  long offered = 0, repeats = 0;
  for (std::size_t k = 0; k < p.calls_.size(); ++k) {
    offered += p.calls_[k].may_reuse;
    if (k > 0 && p.calls_[k].t == p.calls_[k - 1].t && p.calls_[k].cj == p.calls_[k - 1].cj) {
      ++repeats;
      EXPECT_FALSE(p.calls_[k].may_reuse) << k;  // the matrix just given failed
    }
  }
  EXPECT_GT(offered, 0);
  const IntegratorStats s = integ->stats();
  std::printf("%zu matrices, %ld offered for reuse, %ld asked again, %ld convergence failures, %ld steps\n",
              p.calls_.size(), offered, repeats, s.nonlin_conv_fails, s.steps);
}

TEST(Ida, TighterToleranceIsMoreAccurate) {
  double err[2];
  for (int k = 0; k < 2; ++k) {
    DaeOscillator p;
    IntegratorOptions o = idaOptions();
    o.rtol = k == 0 ? 1e-6 : 1e-10;
    o.atol = 1e-2 * o.rtol;
    auto integ = makeIntegrator(p, o);
    double y[3] = {1.0, 0.0, -1.0}, t = 0.0;
    integ->reset(0.0, y);
    integ->advance(10.0, y, &t);
    err[k] = std::max(std::abs(y[0] - std::cos(t)), std::abs(y[1] + std::sin(t)));
  }
  EXPECT_LT(err[1], 1e-7);
  EXPECT_GT(err[0], 100.0 * err[1]) << err[0] << " " << err[1];
}

TEST(Ida, StopTimeIsReachedExactlyAndThenCleared) {
  DaeOscillator p;
  auto integ = makeIntegrator(p, idaOptions());
  const double y0[3] = {1.0, 0.0, -1.0};
  double y[3] = {1.0, 0.0, -1.0}, t = 0.0;
  integ->reset(0.0, y);
  integ->setStopTime(1.0);
  ASSERT_EQ(integ->advance(2.0, y, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(t, 1.0);
  EXPECT_NEAR(y[0], std::cos(1.0), 1e-7);
  EXPECT_LE(integ->stats().current_time, 1.0 + 1e-12);  // no step went past tstop
  ASSERT_EQ(integ->advance(2.0, y, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(t, 2.0);
  EXPECT_NEAR(y[0], std::cos(2.0), 1e-7);
  // a stop time behind the internal time is an input error
  EXPECT_THROW(integ->setStopTime(0.5), InputError);
  // after a stop: an output just behind it, inside the last step, is interpolated
  integ->reset(0.0, y0);
  integ->setStopTime(1.0);
  ASSERT_EQ(integ->advance(2.0, y, &t), AdvanceStatus::ReachedTime);
  ASSERT_EQ(t, 1.0);
  const double h = integ->stats().last_step;
  ASSERT_GT(h, 1e-3);
  ASSERT_EQ(integ->advance(1.0 - 0.5 * h, y, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(t, 1.0 - 0.5 * h);
  EXPECT_NEAR(y[0], std::cos(t), 1e-7);
}

TEST(Ida, FailedResetLeavesTheCountersAlone) {
  struct NoStart : DaeOscillator {
    int consistentDerivative(double t, const double* y, double* yp) override {
      return fail ? -1 : DaeOscillator::consistentDerivative(t, y, yp);
    }
    bool fail = false;
  } p;
  auto integ = makeIntegrator(p, idaOptions());
  double y[3] = {1.0, 0.0, -1.0}, t = 0.0;
  integ->reset(0.0, y);
  integ->advance(1.0, y, &t);
  const IntegratorStats before = integ->stats();
  p.fail = true;
  EXPECT_THROW(integ->reset(0.0, y), NumericalError);
  EXPECT_THROW(integ->reset(0.0, y), NumericalError);
  EXPECT_EQ(integ->stats().steps, before.steps);
  EXPECT_EQ(integ->stats().rhs_evals, before.rhs_evals);
}

TEST(Ida, ResetRestartsAndStatsAccumulate) {
  DaeOscillator p;
  auto integ = makeIntegrator(p, idaOptions());
  double y[3] = {1.0, 0.0, -1.0}, t = 0.0;
  integ->reset(0.0, y);
  integ->advance(1.0, y, &t);
  const IntegratorStats first = integ->stats();
  integ->setStopTime(1.5);  // does not survive reset()
  double y2[3] = {2.0, 0.0, -2.0};
  integ->reset(0.0, y2);
  const IntegratorStats after_reset = integ->stats();
  EXPECT_EQ(after_reset.steps, first.steps);
  EXPECT_EQ(after_reset.jac_evals, first.jac_evals);  // nothing counted twice
  EXPECT_EQ(after_reset.rhs_evals_jac, first.rhs_evals_jac);
  ASSERT_EQ(integ->advance(2.0, y2, &t), AdvanceStatus::ReachedTime);
  EXPECT_EQ(t, 2.0);
  EXPECT_NEAR(y2[0], 2.0 * std::cos(2.0), 2e-7);
  const IntegratorStats second = integ->stats();
  EXPECT_GE(second.steps, 2 * first.steps);
  EXPECT_EQ(p.calls, second.rhs_evals + second.rhs_evals_jac);
}

TEST(Ida, ResidualFailuresAndExceptions) {
  {
    DaeOscillator p(2);  // recoverable once: retried with a smaller step
    auto integ = makeIntegrator(p, idaOptions());
    double y[3] = {1.0, 0.0, -1.0}, t = 0.0;
    integ->reset(0.0, y);
    ASSERT_EQ(integ->advance(2.0, y, &t), AdvanceStatus::ReachedTime);
    EXPECT_TRUE(p.failed_once);
    EXPECT_NEAR(y[0], std::cos(2.0), 1e-7);
  }
  {
    DaeOscillator p(0);  // fatal
    auto integ = makeIntegrator(p, idaOptions());
    double y[3] = {1.0, 0.0, -1.0};
    integ->reset(0.0, y);
    expectSilentNumericalError(*integ, y, 2.0, {"IDASolve: IDA_", "the residual returned -1"});
  }
  {
    DaeOscillator p(1);  // the problem's exception comes through unchanged
    auto integ = makeIntegrator(p, idaOptions());
    double y[3] = {1.0, 0.0, -1.0};
    integ->reset(0.0, y);
    expectProblemException(*integ, y, 2.0, "boom");
  }
}

TEST(Ida, OptionsOutsideWhatIdaDoesAreInputErrors) {
  DaeOscillator dae;
  auto expectBad = [&](IntegratorOptions o, const char* option) {
    try {
      makeIntegrator(dae, o);
      ADD_FAILURE() << "accepted: " << option;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(option), std::string::npos) << e.what();
    }
  };
  expectBad(adaptive(Method::BDF), "method");
  expectBad(adaptive(Method::IDA, NonlinearSolverKind::FixedPoint), "nonlinear");
  expectBad(adaptive(Method::IDA, NonlinearSolverKind::Newton, LinearSolverKind::KLU), "linear_solver");
  IntegratorOptions o = idaOptions();
  o.projection = true;
  expectBad(o, "projection");
  o = idaOptions();
  o.max_order = 6;
  expectBad(o, "max_order");
  o = idaOptions();
  o.rtol = 0.0;
  expectBad(o, "rtol");
  // and an ODE problem cannot take ida
  Decay ode;
  try {
    makeIntegrator(ode, idaOptions());
    ADD_FAILURE() << "ida accepted for an ODE";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("differential-algebraic"), std::string::npos) << e.what();
  }
  EXPECT_EQ(effectiveNonlinearConvergenceCoef(idaOptions()), 0.33);  // IDA's own default
}

TEST(Ida, AdvanceAllocatesOnlyInIdasDifferenceQuotientJacobian) {
  ASSERT_TRUE(bench::countsMalloc());
  DaeOscillator p;
  auto integ = makeIntegrator(p, idaOptions());
  double y[3] = {1.0, 0.0, -1.0}, t = 0.0;
  integ->reset(0.0, y);
  integ->advance(0.5, y, &t);
  const IntegratorStats before = integ->stats();
  const bench::AllocScope scope;
  for (double tout = 1.0; tout <= 8.0; tout += 0.5) integ->advance(tout, y, &t);
  const bench::AllocCount allocs = scope.sinceStart();
  const IntegratorStats run = integ->stats().since(before);
  // 15 advances: 16 Jacobians, 48 mallocs when measured (SUNDIALS 6.4.1); nothing else allocates
  EXPECT_GT(run.jac_evals, 0);
  EXPECT_EQ(allocs.operator_new, 0u);
  EXPECT_EQ(allocs.malloc, kMallocsPerDqJacobian * run.jac_evals) << run.jac_evals << " Jacobians";
}

// ---- no heap allocation in the stepping loop but SUNDIALS' dense difference quotient ----

TEST(NoAllocation, AdvanceAllocatesOnlyInCvodesDifferenceQuotientJacobian) {
  ASSERT_TRUE(bench::countsMalloc());
  {
    // the counter is live: it sees a malloc and an operator new
    const bench::AllocScope scope;
    void* volatile p = std::malloc(16);
    std::free(p);
    auto q = std::make_unique<std::vector<double>>(3);
    EXPECT_GE(scope.sinceStart().malloc, 3u);
    EXPECT_GE(scope.sinceStart().operator_new, 2u);
  }
  Oscillator osc(2);
  Circle circle;
  HeatChain heat(HeatChain::Jac::None);
  HeatChain heat_dense(HeatChain::Jac::Dense);
  struct Case {
    OdeProblem* problem;
    IntegratorOptions options;
    const char* name;
    bool dq_jacobian;  // CVODE's dense difference quotient: 3 mallocs per Jacobian
  };
  IntegratorOptions proj = adaptive(Method::BDF);
  proj.projection = true;
  const Case cases[] = {
      {&osc, fixedStep(Method::RK4, 1e-3), "rk4 with roots", false},
      {&osc, fixedStep(Method::Euler, 1e-3), "euler with roots", false},
      {&osc, adaptive(Method::Adams), "adams dense with roots", true},
      {&osc, adaptive(Method::Adams, NonlinearSolverKind::FixedPoint), "adams fixed point", false},
      {&heat, adaptive(Method::BDF, NonlinearSolverKind::Newton, LinearSolverKind::KLU),
       "bdf klu coloured", false},
      {&heat_dense, adaptive(Method::BDF), "bdf dense, the problem's Jacobian", false},
      {&circle, proj, "bdf projection", true},
  };
  for (const Case& c : cases) {
    auto integ = makeIntegrator(*c.problem, c.options);
    std::vector<double> y(c.problem->size(), 0.5);
    y[0] = 1.0;
    double t = 0.0;
    integ->reset(0.0, y.data());
    integ->advance(0.5, y.data(), &t);  // warm-up: KLU's symbolic analysis and the like
    const IntegratorStats before = integ->stats();
    const bench::AllocScope scope;
    for (double tout = 1.0; tout <= 8.0; tout += 0.5) {
      while (integ->advance(tout, y.data(), &t) == AdvanceStatus::RootFound) {
      }
    }
    const bench::AllocCount allocs = scope.sinceStart();
    const IntegratorStats run = integ->stats().since(before);
    EXPECT_EQ(allocs.operator_new, 0u) << c.name;
    // measured in 15 advances (SUNDIALS 6.4.1): adams dense 2 Jacobians (6 mallocs), bdf
    // projection 509 (1527 mallocs); every other case none
    if (c.dq_jacobian) {
      EXPECT_GT(run.jac_evals, 0) << c.name;
      EXPECT_EQ(allocs.malloc, kMallocsPerDqJacobian * run.jac_evals)
          << c.name << ": " << run.jac_evals << " Jacobians";
    } else {
      EXPECT_EQ(allocs.malloc, 0u) << c.name;
    }
  }
}

}  // namespace
}  // namespace rnsim
