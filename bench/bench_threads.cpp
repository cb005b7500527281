// bench_threads: does work cost more CPU per unit when both cores run it at once? (bench/README.md,
// "Python binding", threads). For each kernel, in interleaved rounds: a fixed amount of work on
// one thread pinned to CPU 0, the same on one thread pinned to CPU 1 (the other core idle), then
// on two threads at once, one per CPU, started together. Prints per kernel the median over
// rounds of (CPU time per unit on the pair's thread) / (CPU time per unit alone on the same CPU),
// how much of the pair's run both threads overlapped, and the steal time the kernel reported
// (/proc/stat) per second of each phase. Kernels:
//   matmul   dense 48 x 48 Eigen products into preallocated storage (no allocation, no memory
//            traffic beyond L1/L2): pure arithmetic, the machine's own ratio;
//   stream   summing a 64 MB array (beyond L2, through the shared L3 and memory);
//   rhs      the planner's right-hand side (ReactionlessOde::rates on 64 states, no allocation),
//            on the shared Model and on a Model copied per thread (an ODE built by the caller
//            on a Model the loading thread also plans with: runPlan avoids this by planning on
//            its own copy; bench_model_lines shows why);
//   plan     the one-segment plan of bench_python.py (paper model, tf 5, max_segments 1,
//            sample_dt 0.05), samples kept in the PlanResult (what rnsim.plan does);
//   summary  the same plan, PlanOutputs::SummaryOnly (what a sweep case does).
//     taskset -c 0,1 build/bench/bench_threads [--rounds=15] [--ms=40]
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench_stats.hpp"
#include "bench/one_segment_plan.hpp"
#include "engine/reactionless_ode.hpp"
#include "engine/urdf.hpp"

using namespace rnsim;
using Clock = std::chrono::steady_clock;
using rnsim::bench::median;
using rnsim::bench::threadCpuMs;

namespace {

void pinTo(int cpu) { rnsim::bench::pinThreadTo(cpu, "bench_threads"); }

// the steal time of both CPUs, s (/proc/stat's 8th value, USER_HZ ticks)
double stealSeconds() {
  std::ifstream f("/proc/stat");
  std::string cpu;
  double v[8] = {};
  f >> cpu;
  for (double& x : v) f >> x;
  return v[7] / static_cast<double>(sysconf(_SC_CLK_TCK));
}

// a kernel: per-thread state made by `make` (outside the timing), then `run(units)`
struct Kernel {
  const char* name;
  const char* unit;
  std::function<std::function<double(int)>()> make;  // the returned callable runs `units` units
  int units = 1;                                      // per run, set from --ms
};

struct Run {
  double cpu_ms_per_unit, start, end;  // start and end: wall s
};

Run timed(const std::function<double(int)>& work, int units, Clock::time_point origin) {
  const double w0 = std::chrono::duration<double>(Clock::now() - origin).count();
  const double c0 = threadCpuMs();
  volatile double sink = work(units);
  (void)sink;
  const double c = threadCpuMs() - c0;
  return {c / units, w0, std::chrono::duration<double>(Clock::now() - origin).count()};
}

// the planner's RHS on 64 states, no allocation: on `model` itself (shared by the threads) or on
// this thread's copy of it
std::function<double(int)> rhsKernel(const Model& model, bool own_copy) {
  auto own = std::make_shared<Model>(own_copy ? model : Model{});
  const Model& m = own_copy ? *own : model;
  const int n = m.njoints;
  auto ode = std::make_shared<ReactionlessOde>(m, ReactionlessOptions{});
  auto states = std::make_shared<std::vector<VecX>>(64, VecX::Zero(ode->size()));
  std::mt19937 r(1);
  std::uniform_real_distribution<double> w(-1.5, 1.5);
  for (VecX& y : *states) {
    y[3] = 1.0;
    for (int j = 0; j < n; ++j) y[7 + j] = w(r);
  }
  ode->setSegment(0.0, 10.0, (*states)[0].tail(n), (*states)[1].tail(n));
  auto yd = std::make_shared<VecX>(ode->size());
  return [own, ode, states, yd](int k) {
    for (int i = 0; i < k; ++i) ode->rates(5.0, (*states)[i % 64].data(), yd->data());
    return (*yd)[0];
  };
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 15;
  double ms = 40.0;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--rounds=", 9) == 0) rounds = std::max(1, std::atoi(argv[i] + 9));
    if (std::strncmp(argv[i], "--ms=", 5) == 0) ms = std::max(1.0, std::atof(argv[i] + 5));
  }
  const Model model = parseUrdfFile(std::string(RNSIM_SOURCE_DIR) + "/models/paper_dual6dof.urdf");
  const PlanConfig plan = rnsim::bench::oneSegmentPlan(model);

  std::vector<Kernel> kernels = {
      {"matmul 48x48", "product",
       [] {
         auto A = std::make_shared<Eigen::MatrixXd>(Eigen::MatrixXd::Random(48, 48));
         auto C = std::make_shared<Eigen::MatrixXd>(48, 48);
         return std::function<double(int)>([A, C](int k) {
           for (int i = 0; i < k; ++i) {
             C->noalias() = *A * *A;
             (*A)(0, 0) = 1e-3 * (*C)(1, 1);
           }
           return (*C)(0, 0);
         });
       }},
      {"stream 64 MB", "pass",
       [] {
         auto v = std::make_shared<std::vector<double>>(std::size_t(8) << 20, 1.0);
         return std::function<double(int)>([v](int k) {
           double s = 0.0;
           for (int i = 0; i < k; ++i) s += std::accumulate(v->begin(), v->end(), 0.0);
           return s;
         });
       }},
      {"planner RHS", "evaluation", [&model] { return rhsKernel(model, false); }},
      {"RHS, own Model copy", "evaluation", [&model] { return rhsKernel(model, true); }},
      {"plan, samples kept", "plan",
       [&model, &plan] {
         return std::function<double(int)>([&model, &plan](int k) {
           double s = 0.0;
           for (int i = 0; i < k; ++i) s += static_cast<double>(runPlan(model, plan).samples);
           return s;
         });
       }},
      {"plan, SummaryOnly", "plan",
       [&model, &plan] {
         return std::function<double(int)>([&model, &plan](int k) {
           double s = 0.0;
           for (int i = 0; i < k; ++i) s += static_cast<double>(runPlan(model, plan, nullptr, PlanOutputs::SummaryOnly).samples);
           return s;
         });
       }},
  };
  // units per run: about --ms of CPU on one thread
  pinTo(1);
  for (Kernel& k : kernels) {
    const auto work = k.make();
    work(1);
    const double c0 = threadCpuMs();
    int done = 0;
    while (threadCpuMs() - c0 < 0.25 * ms) {
      work(1);
      ++done;
    }
    k.units = std::max(1, static_cast<int>(ms / ((threadCpuMs() - c0) / done)));
  }

  struct Stats {
    std::vector<double> ratio[2], overlap, alone_ms;
    double steal_alone = 0, wall_alone = 0, steal_pair = 0, wall_pair = 0;
  };
  std::vector<Stats> stats(kernels.size());
  const Clock::time_point origin = Clock::now();
  for (int r = 0; r < rounds; ++r) {
    for (std::size_t ki = 0; ki < kernels.size(); ++ki) {
      const Kernel& k = kernels[ki];
      Stats& s = stats[ki];
      double alone[2];
      double st0 = stealSeconds();
      const double w0 = std::chrono::duration<double>(Clock::now() - origin).count();
      for (int cpu = 0; cpu < 2; ++cpu) {
        pinTo(cpu);
        const auto work = k.make();
        alone[cpu] = timed(work, k.units, origin).cpu_ms_per_unit;
      }
      s.steal_alone += stealSeconds() - st0;
      s.wall_alone += std::chrono::duration<double>(Clock::now() - origin).count() - w0;
      s.alone_ms.push_back(0.5 * (alone[0] + alone[1]));
      // the pair: CPU 0 on this thread, CPU 1 on a started one, released together
      Run pair[2];
      std::atomic<int> ready{0};
      auto body = [&](int cpu) {
        pinTo(cpu);
        const auto work = k.make();
        ready++;
        while (ready.load() < 2) {
        }
        pair[cpu] = timed(work, k.units, origin);
      };
      st0 = stealSeconds();
      const double p0 = std::chrono::duration<double>(Clock::now() - origin).count();
      std::thread other(body, 1);
      body(0);
      other.join();
      s.steal_pair += stealSeconds() - st0;
      s.wall_pair += std::chrono::duration<double>(Clock::now() - origin).count() - p0;
      for (int cpu = 0; cpu < 2; ++cpu) s.ratio[cpu].push_back(pair[cpu].cpu_ms_per_unit / alone[cpu]);
      const double both = std::min(pair[0].end, pair[1].end) - std::max(pair[0].start, pair[1].start);
      s.overlap.push_back(both / std::max(pair[0].end - pair[0].start, pair[1].end - pair[1].start));
    }
  }
  std::printf("CPU time per unit on two threads at once / alone on the same CPU (medians of %d rounds, about %.0f ms "
              "of work per thread per run); steal: /proc/stat steal seconds per wall second of the phase\n",
              rounds, ms);
  std::printf("%-20s %14s %10s %10s %8s %12s %12s\n", "kernel", "alone ms/unit", "CPU 0", "CPU 1", "overlap",
              "steal alone", "steal pair");
  for (std::size_t ki = 0; ki < kernels.size(); ++ki) {
    const Stats& s = stats[ki];
    std::printf("%-20s %14.5f %10.3f %10.3f %8.2f %12.3f %12.3f\n", kernels[ki].name, median(s.alone_ms),
                median(s.ratio[0]), median(s.ratio[1]), median(s.overlap), s.steal_alone / s.wall_alone,
                s.steal_pair / s.wall_pair);
  }
  rnsim::bench::printLoadAverage();
  return 0;
}
