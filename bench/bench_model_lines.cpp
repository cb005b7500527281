// bench_model_lines: why two threads evaluating the planner's right-hand side over ONE const Model
// slow each other while threads with a Model each do not (bench/README.md, "Python binding",
// threads). The executable replaces malloc (glibc's __libc_* underneath) to see where blocks go:
//  1. which of the Model's arrays share a 64-byte cache line with a block that a planning
//     thread allocated for its ReactionlessOde (its workspaces, written every evaluation), for
//     the calling thread (which loaded the Model) and a started thread;
//  2. CPU time per evaluation on two threads at once / alone on the same CPU (medians over
//     rounds, as bench_threads) for four arrangements: the calling thread and a started one over
//     the shared Model; two started threads over it; each its own copy; and the calling thread
//     and a started one over one shared copy whose every block is on cache lines of its own
//     (64-byte aligned, padded), read by both. Slowdown in the first only, gone in the last:
//     false sharing (lines the threads share without sharing data), not the reading of shared data.
//     Then whole one-segment plans (runPlan, which plans on its own copy of the Model) on the
//     calling and a started thread, and on two started threads: the same when the calling thread
//     no longer matters;
//  3. what runPlan's copy of the Model (planning/planner.cpp) costs: copying and destroying one,
//     per shipped model, on CPU 1 (median of 21 runs of 2000).
//     taskset -c 0,1 build/bench/bench_model_lines [--rounds=9]
#include <malloc.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench_stats.hpp"
#include "bench/one_segment_plan.hpp"
#include "engine/reactionless_ode.hpp"
#include "engine/urdf.hpp"

extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_memalign(std::size_t, std::size_t);

namespace {

struct Block {
  std::uintptr_t at;
  std::size_t bytes;
};
thread_local std::vector<Block>* recording = nullptr;  // this thread's allocations go here
thread_local bool isolating = false;                   // this thread's blocks on lines of their own

}  // namespace

// operator new, Eigen's aligned_malloc and the containers all come here; calloc, realloc and the
// aligned forms stay glibc's (not used by what is recorded or isolated)
extern "C" void* malloc(std::size_t n) {
  void* p = isolating ? __libc_memalign(64, (n + 63) / 64 * 64) : __libc_malloc(n);
  if (recording && p) {
    std::vector<Block>* r = recording;
    recording = nullptr;  // the log's own growth is not recorded
    r->push_back({reinterpret_cast<std::uintptr_t>(p), malloc_usable_size(p)});
    recording = r;
  }
  return p;
}

using namespace rnsim;
using rnsim::bench::median;
using rnsim::bench::threadCpuMs;

namespace {

void pinTo(int cpu) { rnsim::bench::pinThreadTo(cpu, "bench_model_lines"); }

struct Array {
  std::string name;
  Block used;  // the bytes the array holds
};
template <class V>
void add(std::vector<Array>& a, const char* name, const V& v) {
  if (!v.empty())
    a.push_back({name, {reinterpret_cast<std::uintptr_t>(v.data()), v.size() * sizeof(typename V::value_type)}});
}
// the Model's arrays the right-hand side reads (and the ones beside them)
std::vector<Array> arrays(const Model& m) {
  std::vector<Array> a;
  add(a, "parent", m.parent);
  add(a, "subtree_end", m.subtree_end);
  add(a, "joint_type", m.joint_type);
  add(a, "joint_placement", m.joint_placement);
  add(a, "joint_axis", m.joint_axis);
  add(a, "joint_axis_index", m.joint_axis_index);
  add(a, "joint_axis_sign", m.joint_axis_sign);
  add(a, "placement_perm", m.placement_perm);
  add(a, "placement_sign", m.placement_sign);
  add(a, "lower", m.lower);
  add(a, "upper", m.upper);
  add(a, "mimic_leader", m.mimic_leader);
  add(a, "mimic_multiplier", m.mimic_multiplier);
  add(a, "mimic_offset", m.mimic_offset);
  add(a, "mass", m.mass);
  add(a, "com", m.com);
  add(a, "inertia", m.inertia);
  add(a, "inertia_is_diagonal", m.inertia_is_diagonal);
  add(a, "inertia_diagonal", m.inertia_diagonal);
  add(a, "frames", m.frames);
  add(a, "end_effectors", m.end_effectors);
  add(a, "arms", m.arms);
  return a;
}

// one thread's right-hand side over `model` (as bench_threads' "planner RHS"), and the blocks its
// construction allocated
struct Rhs {
  std::unique_ptr<ReactionlessOde> ode;
  std::vector<VecX> states;
  VecX yd;
  std::vector<Block> blocks;
  Rhs(const Model& model) {
    recording = &blocks;
    ode = std::make_unique<ReactionlessOde>(model, ReactionlessOptions{});
    const int n = model.njoints;
    states.assign(64, VecX::Zero(ode->size()));
    std::mt19937 r(1);
    std::uniform_real_distribution<double> w(-1.5, 1.5);
    for (VecX& y : states) {
      y[3] = 1.0;
      for (int j = 0; j < n; ++j) y[7 + j] = w(r);
    }
    ode->setSegment(0.0, 10.0, states[0].tail(n), states[1].tail(n));
    yd.resize(ode->size());
    recording = nullptr;
  }
  double run(int k) {
    for (int i = 0; i < k; ++i) ode->rates(5.0, states[i % 64].data(), yd.data());
    return yd[0];
  }
};

// prints the Model's arrays that share a line with one of `blocks` (allocated by `who`)
int printShared(const std::vector<Array>& model, const std::vector<Block>& blocks, const char* who) {
  int shared = 0;
  for (const Array& a : model) {
    const std::uintptr_t a0 = a.used.at / 64, a1 = (a.used.at + a.used.bytes - 1) / 64;
    for (const Block& b : blocks) {
      const std::uintptr_t b0 = b.at / 64, b1 = (b.at + b.bytes - 1) / 64;
      if (b0 <= a1 && a0 <= b1) {
        std::printf("  Model::%s (%zu bytes) shares a cache line with a %zu-byte block of the ODE of %s\n",
                    a.name.c_str(), a.used.bytes, b.bytes, who);
        ++shared;
      }
    }
  }
  return shared;
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 9;
  for (int i = 1; i < argc; ++i)
    if (std::strncmp(argv[i], "--rounds=", 9) == 0) rounds = std::max(1, std::atoi(argv[i] + 9));
  const Model model = parseUrdfFile(std::string(RNSIM_SOURCE_DIR) + "/models/paper_dual6dof.urdf");
  isolating = true;
  const auto isolated = std::make_unique<const Model>(model);
  isolating = false;

  // 1. the lines, as the first pair of the first arrangement lays them out
  {
    pinTo(0);
    Rhs mine(model);
    std::vector<Block> theirs;
    std::thread([&] {
      pinTo(1);
      theirs = Rhs(model).blocks;  // freed at the end: its blocks are not reused by this thread
    }).join();
    std::printf("the Model's arrays on a cache line with a block of a planning thread's ODE "
                "(paper_dual6dof; the calling thread loaded the Model):\n");
    const int n0 = printShared(arrays(model), mine.blocks, "the calling thread");
    const int n1 = printShared(arrays(model), theirs, "a started thread");
    std::printf("  %d with the calling thread's, %d with the started thread's\n", n0, n1);
  }

  // 2. the arrangements: the RHS, then whole plans (runPlan, which plans on its own copy)
  struct Arrangement {
    const char* name;
    bool calling;     // the calling thread is one of the pair (else two started threads)
    bool own_copy;    // each thread copies the Model (on its thread) and reads its copy
    const Model* m;   // else the Model both read
    bool plans;       // runPlan (SummaryOnly) instead of the RHS
  };
  const Arrangement arrangements[] = {
      {"calling + started thread, the Model shared", true, false, &model, false},
      {"two started threads, the Model shared", false, false, &model, false},
      {"calling + started thread, a copy each", true, true, nullptr, false},
      {"calling + started thread, one copy on lines of its own, shared", true, false, isolated.get(), false},
      {"plans: calling + started thread, the Model shared", true, false, &model, true},
      {"plans: two started threads, the Model shared", false, false, &model, true},
  };
  const PlanConfig plan = rnsim::bench::oneSegmentPlan(model);
  // one thread's work over m: `units` evaluations (about 40 ms) or plans (about 35 ms)
  const auto work = [&plan](const Model& m, bool plans) -> std::function<void(int)> {
    if (plans)
      return [&m, &plan](int k) {
        for (int i = 0; i < k; ++i) static_cast<void>(runPlan(m, plan, nullptr, PlanOutputs::SummaryOnly));
      };
    auto rhs = std::make_shared<Rhs>(m);
    return [rhs](int k) { rhs->run(k); };
  };
  std::printf("\nCPU time on two threads at once / alone on the same CPU (medians of %d rounds; a run: 36000 "
              "evaluations of the RHS, or 20 one-segment plans):\n", rounds);
  for (const Arrangement& a : arrangements) {
    const int units = a.plans ? 20 : 36000;
    std::vector<double> ratio[2];
    for (int r = 0; r < rounds; ++r) {
      double alone[2], pair[2];
      for (int cpu = 0; cpu < 2; ++cpu) {
        pinTo(cpu);
        const auto run = work(model, a.plans);
        run(1);
        const double c0 = threadCpuMs();
        run(units);
        alone[cpu] = threadCpuMs() - c0;
      }
      std::atomic<int> ready{0};
      auto body = [&](int cpu) {
        pinTo(cpu);
        const std::unique_ptr<const Model> own(a.own_copy ? new Model(model) : nullptr);
        const auto run = work(a.own_copy ? *own : *a.m, a.plans);
        run(1);
        ready++;
        while (ready.load() < 2) {
        }
        const double c0 = threadCpuMs();
        run(units);
        pair[cpu] = threadCpuMs() - c0;
      };
      std::thread other(body, 1);
      if (a.calling) {
        body(0);
      } else {
        std::thread([&] { body(0); }).join();
      }
      other.join();
      for (int cpu = 0; cpu < 2; ++cpu) ratio[cpu].push_back(pair[cpu] / alone[cpu]);
    }
    std::printf("  %-66s CPU 0 %.3f  CPU 1 %.3f\n", a.name, median(ratio[0]), median(ratio[1]));
  }

  // 3. the copy
  pinTo(1);
  std::printf("\nrunPlan's copy of the Model, made and destroyed (median of 21 runs of 2000, CPU 1):\n");
  for (const char* name : {"paper_dual6dof", "kuka7_base", "tri_arm"}) {
    const Model m = parseUrdfFile(std::string(RNSIM_SOURCE_DIR) + "/models/" + name + ".urdf");
    std::vector<double> us;
    double sink = 0.0;
    for (int r = 0; r < 21; ++r) {
      const double c0 = threadCpuMs();
      for (int i = 0; i < 2000; ++i) {
        const Model copy(m);
        sink += copy.mass.back();
      }
      us.push_back((threadCpuMs() - c0) * 1e3 / 2000);
    }
    std::printf("  %-16s %6.2f us (%d joints, urdf_text %zu bytes)%s\n", name, median(us), m.njoints, m.urdf_text.size(),
                sink > 0.0 ? "" : " ");
  }
  rnsim::bench::printLoadAverage();
  return 0;
}
