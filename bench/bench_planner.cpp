// bench_planner: the cost of the reactionless planner on the paper model (issue: planner).
//
//  1. one right-hand-side evaluation of the reactionless ODE (kinematics, coupling, RNS
//     projection per arm, zero-momentum base twist, quaternion rate): median time and heap
//     allocations per evaluation (goal: < 1 us, 0 allocations);
//  2. one whole Extended RNS plan (the arbitrary goal of models/examples/paper_plan.yaml, until it stalls), rtol 1e-10,
//     with CVODE Adams (fixed-point and Newton), CVODE BDF and fixed-step RK4 at the step that
//     reaches the same final accuracy as Adams; wall time (median of repetitions), RHS
//     evaluations, final error against a rtol 1e-13 reference; ratios to Adams
//     (goal: < 2 ms per plan on one core);
//  3. the per-case cost of a sweep (issue: sweeps): Extended RNS plans of --pairs random start/goal
//     pairs (+-1 rad around the middle of each joint's range, paper_plan.yaml's other values), in
//     interleaved batches of --batch cases each (so a drift of the shared machine hits every
//     variant alike): unsampled (sample_dt = tf), sampled every 0.05 s with a sink that discards
//     the samples (what a sweep case ran), sampled with PlanOutputs::SummaryOnly, and per batch
//     one write of the paper plan's file (writePlanFile, to /dev/shm or /tmp). Prints this
//     thread's CPU time per plan (other work on a shared core does not inflate it), plans per
//     CPU-second, the ratios sampled / unsampled (median of the per-batch ratios; goal <= 1.5)
//     and the file's write time (goal <= 2 ms). --sweep-only runs only this part.
// Medians come from repeated runs in this one process: on a shared machine read the ratios.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "tests/support/alloc_counter.hpp"
#include "engine/reactionless_ode.hpp"
#include "engine/urdf.hpp"
#include "experiments/plan_config.hpp"
#include "experiments/plan_output.hpp"
#include "planning/planner.hpp"
#include "bench/bench_stats.hpp"

using namespace rnsim;
using Clock = std::chrono::steady_clock;

namespace {

using rnsim::bench::median;
using rnsim::bench::threadCpuMs;

__attribute__((noinline)) void evalRates(ReactionlessOde& ode, double t, const double* y, double* yd) {
  ode.rates(t, y, yd);
}

class Discard : public PlanSampleSink {
 public:
  void sample(double, const VecX&, const ReactionlessSample&, int) override {}
};

// part 3: sampled against unsampled plans over random pairs, and the paper plan's file
int sweepCost(const Model& model, const PlanJob& paper, int pairs, int batch) {
  const int n = model.njoints;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<PlanConfig> cases(static_cast<std::size_t>(pairs), paper.plan);
  for (auto& c : cases)
    for (int j = 0; j < n; ++j) {
      const double mid = 0.5 * (model.lower[j] + model.upper[j]);
      c.q0[static_cast<std::size_t>(j)] = std::clamp(mid + u(rng), model.lower[j], model.upper[j]);
      c.qf[static_cast<std::size_t>(j)] = std::clamp(mid + u(rng), model.lower[j], model.upper[j]);
    }
  struct Variant {
    const char* name;
    double sample_dt;  // 0: tf
    PlanOutputs outputs;
    bool discard;
    std::vector<double> batch_ms;  // CPU ms per plan, per batch
    double total_ms = 0.0;
    long plans = 0;
  };
  std::vector<Variant> variants = {
      {"unsampled (sample_dt = tf), samples discarded", 0.0, PlanOutputs::Samples, true, {}},
      {"sampled every 0.05 s, samples discarded (sink)", 0.05, PlanOutputs::Samples, true, {}},
      {"sampled every 0.05 s, PlanOutputs::SummaryOnly", 0.05, PlanOutputs::SummaryOnly, false, {}},
  };
  // the paper plan's file, written once per batch
  std::error_code ec;
  const std::string dir = std::filesystem::is_directory("/dev/shm", ec) && ::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  const std::string work = dir + "/bench_planner-" + std::to_string(static_cast<long>(::getpid()));
  std::filesystem::create_directories(work);
  PlanJob job = paper;
  job.out = work + "/plan.h5";
  const PlanResult kept = runPlan(model, job.plan);
  job.plan.tf = kept.tf;
  writePlanFile(job.out, model, job, kept);  // warm-up
  std::vector<double> file_wall, file_cpu;
  std::vector<std::vector<double>> ratio(variants.size());
  Discard discard;
  double checksum = 0.0;
  for (int first = 0; first < pairs; first += batch) {
    const int last = std::min(pairs, first + batch);
    for (auto& v : variants) {
      const double c0 = threadCpuMs();
      for (int i = first; i < last; ++i) {
        PlanConfig c = cases[static_cast<std::size_t>(i)];
        c.sample_dt = v.sample_dt > 0.0 ? v.sample_dt : c.tf;
        const PlanResult r = runPlan(model, c, v.discard ? &discard : nullptr, v.outputs);
        checksum += r.max_angular_momentum;
      }
      const double ms = threadCpuMs() - c0;
      v.batch_ms.push_back(ms / (last - first));
      v.total_ms += ms;
      v.plans += last - first;
    }
    for (std::size_t k = 0; k < variants.size(); ++k)
      ratio[k].push_back(variants[k].batch_ms.back() / variants[0].batch_ms.back());
    const auto t0 = Clock::now();
    const double c0 = threadCpuMs();
    writePlanFile(job.out, model, job, kept);
    file_cpu.push_back(threadCpuMs() - c0);
    file_wall.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::filesystem::remove_all(work);
  std::printf("per-case cost, paper model, %d random pairs (+-1 rad around mid-range), Extended RNS as paper_plan.yaml,\n"
              "interleaved batches of %d cases (%zu batches); CPU time of this thread:\n\n",
              pairs, batch, variants[0].batch_ms.size());
  std::printf("| plan | CPU ms / plan (median of batches) | plans / CPU-s (all) | / unsampled (median of per-batch ratios) |\n");
  std::printf("|---|---|---|---|\n");
  for (std::size_t k = 0; k < variants.size(); ++k)
    std::printf("| %s | %.3f | %.0f | %.2f |\n", variants[k].name, median(variants[k].batch_ms),
                1e3 * variants[k].plans / variants[k].total_ms, median(ratio[k]));
  const double sampled = median(ratio[1]), summary = median(ratio[2]);
  std::printf("\nratio sampled / unsampled: %.2f with samples (sink), %.2f summary only   goal <= 1.5: %s\n", sampled,
              summary, sampled <= 1.5 ? "met" : summary <= 1.5 ? "met with SummaryOnly only" : "NOT met");
  std::printf("paper plan file (%ld samples, writePlanFile to %s), median of %zu: %.3f ms wall, %.3f ms CPU   goal <= 2 ms: %s\n",
              kept.samples, dir.c_str(), file_wall.size(), median(file_wall), median(file_cpu),
              median(file_wall) <= 2.0 ? "met" : "NOT met");
  return checksum >= 0.0 ? 0 : 1;
}

struct PlanRun {
  std::string name;
  PlanConfig cfg;
  double ms = 0.0;
  PlanResult result;
  double error = 0.0;  // final joint angles vs the reference, max-abs
};

}  // namespace

int main(int argc, char** argv) {
  int reps = 15;
  int profile_plans = 0;  // --profile-plans=K: run the default plan K times and exit (for perf)
  bool profile_summary = false;  // --profile-summary: those K plans sampled, PlanOutputs::SummaryOnly
  int pairs = 300, batch = 10;
  bool sweep_only = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--pairs=", 8) == 0) pairs = std::max(1, std::atoi(argv[i] + 8));
    if (std::strncmp(argv[i], "--batch=", 8) == 0) batch = std::max(1, std::atoi(argv[i] + 8));
    if (std::strcmp(argv[i], "--sweep-only") == 0) sweep_only = true;
    if (std::strncmp(argv[i], "--reps=", 7) == 0) reps = std::max(1, std::atoi(argv[i] + 7));
    if (std::strncmp(argv[i], "--profile-plans=", 16) == 0) profile_plans = std::max(1, std::atoi(argv[i] + 16));
    if (std::strcmp(argv[i], "--profile-summary") == 0) profile_summary = true;
  }
  const std::string src = RNSIM_SOURCE_DIR;
  const Model model = parseUrdfFile(src + "/models/paper_dual6dof.urdf");
  PlanJob job;
  applyYamlConfig(src + "/models/examples/paper_plan.yaml", job);
  if (sweep_only) return sweepCost(model, job, pairs, batch);
  PlanConfig base = job.plan;
  base.sample_dt = base.tf;  // measure the plan, not the output sampling
  if (profile_plans > 0) {
    long rhs = 0;
    const auto t0 = Clock::now();
    if (profile_summary) base.sample_dt = job.plan.sample_dt;
    const PlanOutputs outputs = profile_summary ? PlanOutputs::SummaryOnly : PlanOutputs::Samples;
    for (int k = 0; k < profile_plans; ++k) rhs += runPlan(model, base, nullptr, outputs).rhs_evaluations;
    std::printf("%d default plans, %ld RHS evaluations %.3f ms/plan\n", profile_plans, rhs, std::chrono::duration<double, std::milli>(Clock::now() - t0).count()/profile_plans);
    return 0;
  }

  // ---- 1. right-hand side ----
  ReactionlessOptions ro;
  ReactionlessOde ode(model, ro);
  const int n = model.njoints;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  const int kStates = 64;
  std::vector<VecX> states(kStates, VecX(ode.size()));
  for (auto& y : states) {
    y.setZero();
    y[3] = 1.0;
    for (int j = 0; j < n; ++j) y[7 + j] = u(rng);
  }
  ode.setSegment(0.0, 10.0, states[0].tail(n), states[1].tail(n));
  VecX yd(ode.size());
  const int kEvals = 20000;
  for (int i = 0; i < 2000; ++i) evalRates(ode, 5.0, states[i % kStates].data(), yd.data());  // warm up
  const bench::AllocCount a0 = bench::allocCount();
  for (int i = 0; i < kEvals; ++i) evalRates(ode, 5.0, states[i % kStates].data(), yd.data());
  const bench::AllocCount a1 = bench::allocCount();
  std::vector<double> rhs_ns;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    for (int i = 0; i < kEvals; ++i) evalRates(ode, 1.0 + 8.0 * i / kEvals, states[i % kStates].data(), yd.data());
    rhs_ns.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / kEvals);
  }
  const double allocs = double(a1.operator_new - a0.operator_new + a1.malloc - a0.malloc) / kEvals;
  std::printf("reactionless ODE right-hand side, paper model (N = %d), median of %d x %d: %.0f ns   goal < 1000 ns: %s\n",
              n, reps, kEvals, median(rhs_ns), median(rhs_ns) < 1000 ? "met" : "NOT met");
  std::printf("allocations per right-hand-side evaluation: %g\n\n", allocs);

  // ---- 2. whole plans ----
  PlanConfig ref = base;
  ref.integrator.rtol = 1e-13;
  ref.integrator.atol = 1e-15;
  ref.integrator.nonlinear = NonlinearSolverKind::FixedPoint;
  ref.integrator.nonlinear_convergence_coef = 0.1;  // the tight iteration for the reference
  const PlanResult reference = runPlan(model, ref);
  const VecX qref = reference.state.back().tail(n);

  std::vector<PlanRun> runs;
  auto add = [&](const std::string& name, Method m, NonlinearSolverKind nl, double dt) {
    PlanRun r;
    r.name = name;
    r.cfg = base;
    r.cfg.integrator.method = m;
    r.cfg.integrator.nonlinear = nl;
    r.cfg.integrator.projection = m == Method::BDF;
    if (dt > 0.0) r.cfg.integrator.dt = dt;  // the fixed step (0: the default, which CVODE ignores; 0 is refused)
    runs.push_back(r);
  };
  add("cvode adams, fixed-point", Method::Adams, NonlinearSolverKind::FixedPoint, 0.0);
  // rnsim's default coefficient for Adams / fixed point is 1 (PECE-like); CVODE's own is 0.1
  add("cvode adams, fixed-point, convergence coefficient 0.1", Method::Adams, NonlinearSolverKind::FixedPoint, 0.0);
  runs.back().cfg.integrator.nonlinear_convergence_coef = 0.1;
  add("cvode adams, newton", Method::Adams, NonlinearSolverKind::Newton, 0.0);
  add("cvode bdf, newton, projection", Method::BDF, NonlinearSolverKind::Newton, 0.0);
  add("cvode adams, fixed-point, no singularity event", Method::Adams, NonlinearSolverKind::FixedPoint, 0.0);
  runs.back().cfg.singular_stop = 0.0;
  // Debian's SUNDIALS is built without optimisation: the same default plan with its own serial
  // vector kernels instead of rnsim's (integrators/serial_kernels.hpp); the numbers are identical
  add("cvode adams, fixed-point, SUNDIALS' own vector kernels", Method::Adams, NonlinearSolverKind::FixedPoint, 0.0);
  runs.back().cfg.integrator.fast_vector_kernels = false;
  auto measure = [&](PlanRun& r) {
    std::vector<double> ms;
    for (int k = 0; k < reps; ++k) {
      const auto t0 = Clock::now();
      r.result = runPlan(model, r.cfg);
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    r.ms = median(ms);
    r.error = (r.result.state.back().tail(n) - qref).cwiseAbs().maxCoeff();
  };
  for (auto& r : runs) measure(r);
  // RK4: the largest step (from a ladder) whose final error is no worse than Adams'
  const double target = std::max(runs[0].error, 1e-14);
  PlanRun rk4;
  for (double dt : {0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001, 0.0005}) {
    PlanRun r;
    r.name = "rk4, dt = " + std::to_string(dt).substr(0, 6) + " s";
    r.cfg = base;
    r.cfg.integrator.method = Method::RK4;
    r.cfg.integrator.dt = dt;
    r.result = runPlan(model, r.cfg);
    r.error = (r.result.state.back().tail(n) - qref).cwiseAbs().maxCoeff();
    rk4 = r;
    if (r.error <= target) break;
  }
  measure(rk4);
  runs.push_back(rk4);

  std::printf("Extended RNS plan, paper model, arbitrary goal (models/examples/paper_plan.yaml), rtol 1e-10, atol 1e-12,\n");
  std::printf("reference rtol 1e-13 (%zu segments, %s); median of %d plans each\n\n", reference.segments.size(),
              toString(reference.stop_reason), reps);
  std::printf("| method | segments | stop | wall ms | RHS evals | steps | final error vs reference [rad] | time / adams | RHS / adams |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& r : runs)
    std::printf("| %s | %zu | %s | %.3f | %ld | %ld | %.2e | %.2f | %.2f |\n", r.name.c_str(),
                r.result.segments.size(), toString(r.result.stop_reason), r.ms, r.result.rhs_evaluations,
                r.result.stats.steps, r.error, r.ms / runs[0].ms,
                double(r.result.rhs_evaluations) / runs[0].result.rhs_evaluations);
  // the goal is for the plan as `rnsim plan` runs it by default (Adams, fixed point, every event)
  std::printf("\ndefault plan (cvode adams, fixed-point, all events): %.3f ms   goal < 2 ms: %s\n", runs[0].ms,
              runs[0].ms < 2.0 ? "met" : "NOT met");
  std::printf("\n");
  const int sweep = sweepCost(model, job, pairs, batch);
  return allocs == 0.0 && sweep == 0 ? 0 : 1;
}
