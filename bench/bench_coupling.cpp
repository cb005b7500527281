// bench_coupling: the cost of one evaluation of the paper's coupling matrices against MuJoCo's
// mass matrix for the same model, in the same binary (a fair baseline).
//
//   (a) rnsim forwardKinematics + computeCoupling: Hb, Hbm, Ht_b, Ht_bm (and the LLT of Hb);
//   (b) rnsim forwardKinematics + computeMassMatrix: the full H (nv x nv), for reference;
//   (c) MuJoCo 2.2 mj_kinematics + mj_comPos + mj_crb: the mass matrix in MuJoCo's sparse form
//       (d->qM), and (c') the same followed by mj_fullM (dense nv x nv).
//
// The model is models/paper_dual6dof.urdf (12 joints + free base, 13 bodies). MuJoCo reads the
// same URDF through tests/support/mujoco_oracle (free base added, as it must be for the same
// system); here with fusestatic="true", so that its two massless end-effector links are fused
// and it has the same 13 bodies as rnsim. Model, Workspace, mjData and a set of random states are
// built outside the timed region; each evaluation takes the next state (for MuJoCo: copies it
// into d->qpos, the state reset).
//
// After the Google Benchmark runs, the program measures the medians itself (R repetitions of B
// evaluations each, (a) and (c) interleaved) and prints the ratio (a)/(c), goal <= 1.0, then counts
// heap allocations over 10000 evaluations of each (alloc_counter.hpp). Exit status 1 if (a) or
// (b) allocates.
//
// Options (before Google Benchmark's own --benchmark_* flags):
//   --rnsim_check_allocations   only the allocation count (fast; used by CTest)
//   --rnsim_skip_gbench         skip the Google Benchmark runs, keep medians and allocations
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "tests/support/alloc_counter.hpp"
#include "engine/crba.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"
#include "engine/reactionless_ode.hpp"
#include "engine/urdf.hpp"
#include "tests/support/mujoco_oracle.hpp"

#define RNSIM_NOINLINE __attribute__((noinline))

namespace rnsim::bench {
namespace {

constexpr int kStates = 64;            // random states cycled through
constexpr int kAllocEvaluations = 10000;
constexpr int kRepetitions = 15;       // manual medians
constexpr int kBatch = 20000;          // evaluations per repetition

const std::string kModelPath = std::string(RNSIM_SOURCE_DIR) + "/models/paper_dual6dof.urdf";

// ---- the code under test, behind noinline wrappers ----

RNSIM_NOINLINE void rnsimCoupling(const Model& m, Workspace& ws, const BasePose& base,
                                  const VecX& q) {
  forwardKinematics(m, ws, base, q);
  computeCoupling(m, ws);
}

RNSIM_NOINLINE void rnsimMassMatrix(const Model& m, Workspace& ws, const BasePose& base,
                                    const VecX& q) {
  forwardKinematics(m, ws, base, q);
  computeMassMatrix(m, ws);
}

RNSIM_NOINLINE void reactionlessRates(ReactionlessOde& ode, const double* y, double* ydot) {
  ode.rates(5.0, y, ydot);
}

RNSIM_NOINLINE void mujocoMassMatrix(const mjModel* m, mjData* d, const double* qpos) {
  mju_copy(d->qpos, qpos, m->nq);  // state reset
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_crb(m, d);
}

RNSIM_NOINLINE void mujocoMassMatrixDense(const mjModel* m, mjData* d, const double* qpos,
                                          double* M) {
  mujocoMassMatrix(m, d, qpos);
  mj_fullM(m, M, d->qM);
}

// ---- the set-up, outside every timed region ----

struct State {
  BasePose base;
  VecX q;
};

struct Problem {
  Model model;
  Workspace ws;
  test::MujocoOracle mujoco;
  std::vector<State> states;
  std::vector<double> qpos;  // the same states as MuJoCo qpos                   (kStates x njoints)
  std::vector<double> M;     // mj_fullM output                                   (nv x nv)
  ReactionlessOde ode;       // the planner ODE (per-arm angular RNS, a 10 s segment)
  std::vector<VecX> y;       // ODE states [r0, q0, theta] of the same states      (kStates)
  VecX ydot;

  Problem()
      : model(parseUrdfFile(kModelPath)),
        ws(model),
        mujoco(kModelPath, model, /*fuse_static=*/true),
        ode(model, ReactionlessOptions{}) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::normal_distribution<double> n(0.0, 1.0);
    const int nq_mj = mujoco.nq();
    qpos.resize(static_cast<size_t>(kStates) * nq_mj);
    for (int k = 0; k < kStates; ++k) {
      State s;
      s.base.position = Vec3(u(rng), u(rng), u(rng));
      s.base.quaternion = Vec4(n(rng), n(rng), n(rng), n(rng)).normalized();
      s.q.resize(model.njoints);
      for (int j = 0; j < model.njoints; ++j) {
        const double lo = std::max(model.lower[j], -1.5707963267948966);
        const double hi = std::min(model.upper[j], 1.5707963267948966);
        s.q[j] = lo + (hi - lo) * 0.5 * (u(rng) + 1.0);
      }
      mujoco.setPosition(s.base, s.q);
      std::memcpy(&qpos[static_cast<size_t>(k) * nq_mj], mujoco.mujocoData()->qpos,
                  sizeof(double) * nq_mj);
      VecX yk(7 + model.njoints);
      yk << s.base.position, s.base.quaternion, s.q;
      y.push_back(yk);
      states.push_back(std::move(s));
    }
    ode.setSegment(0.0, 10.0, states[0].q, states[1].q);
    ydot = VecX::Zero(7 + model.njoints);
    M.assign(static_cast<size_t>(mujoco.nv()) * mujoco.nv(), 0.0);
    // warm-up: touch every buffer once
    for (int k = 0; k < kStates; ++k) {
      evalCoupling(k);
      evalMassMatrix(k);
      evalMujoco(k);
      evalMujocoDense(k);
      evalRates(k);
    }
  }

  const mjModel* mjm() const { return mujoco.mujocoModel(); }
  mjData* mjd() { return mujoco.mujocoData(); }
  const double* qposOf(int k) const { return &qpos[static_cast<size_t>(k) * mjm()->nq]; }

  void evalRates(int k) {
    reactionlessRates(ode, y[k].data(), ydot.data());
    benchmark::DoNotOptimize(ydot.data());
    benchmark::ClobberMemory();
  }
  void evalCoupling(int k) {
    rnsimCoupling(model, ws, states[k].base, states[k].q);
    benchmark::DoNotOptimize(ws.Ht_bm.data());
    benchmark::ClobberMemory();
  }
  void evalMassMatrix(int k) {
    rnsimMassMatrix(model, ws, states[k].base, states[k].q);
    benchmark::DoNotOptimize(ws.H.data());
    benchmark::ClobberMemory();
  }
  void evalMujoco(int k) {
    mujocoMassMatrix(mjm(), mjd(), qposOf(k));
    benchmark::DoNotOptimize(mjd()->qM);
    benchmark::ClobberMemory();
  }
  void evalMujocoDense(int k) {
    mujocoMassMatrixDense(mjm(), mjd(), qposOf(k), M.data());
    benchmark::DoNotOptimize(M.data());
    benchmark::ClobberMemory();
  }
};

// ---- Google Benchmark ----

class ModelFixture : public benchmark::Fixture {
 public:
  void SetUp(const benchmark::State&) override { s = std::make_unique<Problem>(); }
  void TearDown(const benchmark::State&) override { s.reset(); }
  std::unique_ptr<Problem> s;
};

#define RNSIM_BENCH(NAME, EVAL)                              \
  BENCHMARK_DEFINE_F(ModelFixture, NAME)(benchmark::State & st) { \
    int k = 0;                                               \
    for (auto _ : st) {                                      \
      s->EVAL(k);                                            \
      k = (k + 1) % kStates;                                 \
    }                                                        \
  }                                                          \
  BENCHMARK_REGISTER_F(ModelFixture, NAME)                   \
      ->Unit(benchmark::kNanosecond)                         \
      ->Repetitions(10)                                      \
      ->ReportAggregatesOnly(true)

RNSIM_BENCH(RnsimCoupling, evalCoupling);
RNSIM_BENCH(RnsimMassMatrix, evalMassMatrix);
RNSIM_BENCH(MujocoMassMatrixSparse, evalMujoco);
RNSIM_BENCH(MujocoMassMatrixDense, evalMujocoDense);
RNSIM_BENCH(ReactionlessRhs, evalRates);

// ---- medians, measured here so the ratio is printed by the program itself ----

template <class Eval>
double nsPerEvaluation(Eval&& eval) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < kBatch; ++i) eval(i % kStates);
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::nano>(t1 - t0).count() / kBatch;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void printMedians(Problem& s) {
  std::vector<double> a, b, c, cd, rh;
  // one discarded round as warm-up, then the four interleaved, so drifts hit all alike
  for (int r = -1; r < kRepetitions; ++r) {
    const double ta = nsPerEvaluation([&](int k) { s.evalCoupling(k); });
    const double tb = nsPerEvaluation([&](int k) { s.evalMassMatrix(k); });
    const double tc = nsPerEvaluation([&](int k) { s.evalMujoco(k); });
    const double td = nsPerEvaluation([&](int k) { s.evalMujocoDense(k); });
    const double tr = nsPerEvaluation([&](int k) { s.evalRates(k); });
    if (r < 0) continue;
    rh.push_back(tr);
    a.push_back(ta);
    b.push_back(tb);
    c.push_back(tc);
    cd.push_back(td);
  }
  const double ma = median(a), mb = median(b), mc = median(c), md = median(cd), mr = median(rh);
  std::printf("\nmodel %s: nv = %d, %d bodies (rnsim), %d bodies (MuJoCo, world included)\n",
              s.model.name.c_str(), s.model.nv(), s.model.nb, s.mjm()->nbody);
  std::printf("median time per evaluation (%d repetitions of %d evaluations, %d states):\n",
              kRepetitions, kBatch, kStates);
  std::printf("  (a)  rnsim forwardKinematics + computeCoupling      %9.1f ns\n", ma);
  std::printf("  (b)  rnsim forwardKinematics + computeMassMatrix    %9.1f ns\n", mb);
  std::printf("  (c)  MuJoCo mj_kinematics + mj_comPos + mj_crb      %9.1f ns\n", mc);
  std::printf("  (c') MuJoCo (c) + mj_fullM                          %9.1f ns\n", md);
  std::printf("  (d)  rnsim reactionless ODE right-hand side         %9.1f ns\n", mr);
  const double ratio = ma / mc;
  std::printf("ratio rnsim coupling / MuJoCo mass matrix (median of %d): %.2f   goal <= 1.0: %s\n",
              kRepetitions, ratio, ratio <= 1.0 ? "met" : "NOT met");
  std::printf("ratio rnsim mass matrix / MuJoCo mass matrix (median of %d): %.2f\n", kRepetitions,
              mb / mc);
  std::printf("ratio rnsim planner RHS / MuJoCo mass matrix (median of %d): %.2f   goal <= 0.5 "
              "(and < 1 us): %s\n",
              kRepetitions, mr / mc, mr / mc <= 0.5 && mr < 1000.0 ? "met" : "NOT met");
}

// ---- heap allocations per evaluation ----

template <class Eval>
AllocCount allocationsOver(Eval&& eval) {
  const AllocCount before = allocCount();
  for (int i = 0; i < kAllocEvaluations; ++i) eval(i % kStates);
  const AllocCount after = allocCount();
  return {after.operator_new - before.operator_new, after.malloc - before.malloc};
}

// the counters are live: an Eigen dynamic vector (malloc) and a new-expression are both seen,
// so a count of 0 below is evidence, not a counter that never fires
bool countersWork() {
  const AllocCount before = allocCount();
  {
    VecX v = VecX::Zero(64);
    benchmark::DoNotOptimize(v.data());
    auto p = std::make_unique<double[]>(64);
    benchmark::DoNotOptimize(p.get());
    benchmark::ClobberMemory();
  }
  const AllocCount after = allocCount();
  const bool ok = after.operator_new > before.operator_new &&
                  (!countsMalloc() || after.malloc >= before.malloc + 2);
  std::printf("\nallocation counters self-check (an Eigen VectorXd and a new[]): operator new +%lu, "
              "malloc +%lu: %s\n",
              after.operator_new - before.operator_new, after.malloc - before.malloc,
              ok ? "live" : "NOT COUNTING");
  return ok;
}

// returns true when rnsim allocates nothing
bool printAllocations(Problem& s) {
  if (!countersWork()) return false;
  const AllocCount a = allocationsOver([&](int k) { s.evalCoupling(k); });
  const AllocCount b = allocationsOver([&](int k) { s.evalMassMatrix(k); });
  const AllocCount c = allocationsOver([&](int k) { s.evalMujoco(k); });
  const AllocCount d = allocationsOver([&](int k) { s.evalMujocoDense(k); });
  const AllocCount e = allocationsOver([&](int k) { s.evalRates(k); });
  auto perEval = [](unsigned long n) { return static_cast<double>(n) / kAllocEvaluations; };
  const char* malloc_note = countsMalloc() ? "" : " (malloc not counted on this libc)";
  std::printf("heap allocations over %d evaluations (operator new; malloc family%s):\n",
              kAllocEvaluations, malloc_note);
  std::printf("  (a)  rnsim coupling        %lu; %lu\n", a.operator_new, a.malloc);
  std::printf("  (b)  rnsim mass matrix     %lu; %lu\n", b.operator_new, b.malloc);
  std::printf("  (c)  MuJoCo mass matrix    %lu; %lu   (for information)\n", c.operator_new,
              c.malloc);
  std::printf("  (c') MuJoCo + mj_fullM     %lu; %lu   (for information)\n", d.operator_new,
              d.malloc);
  std::printf("  (d)  rnsim planner RHS      %lu; %lu\n", e.operator_new, e.malloc);
  std::printf("allocations per evaluation: %g\n", perEval(a.operator_new + a.malloc));
  return a.operator_new + a.malloc + b.operator_new + b.malloc + e.operator_new + e.malloc == 0;
}

}  // namespace
}  // namespace rnsim::bench

int main(int argc, char** argv) {
  using namespace rnsim::bench;
  bool only_allocations = false, skip_gbench = false;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--rnsim_check_allocations") == 0) {
      only_allocations = true;
    } else if (std::strcmp(argv[i], "--rnsim_skip_gbench") == 0) {
      skip_gbench = true;
    } else {
      args.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 2;

  if (!only_allocations && !skip_gbench) benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();

  Problem s;
  if (!only_allocations) printMedians(s);
  const bool none = printAllocations(s);
  if (!none) std::printf("FAIL: rnsim allocates on the heap in the evaluation loop\n");
  return none ? 0 : 1;
}
