// bench_sweep: what the sweep machinery (expanding and checking the cases, handing them to a
// worker, the journal line per case, the final HDF5 table) costs against the plans themselves.
//
//   taskset -c 0 build/bench/bench_sweep [rounds]
//
// Two sweeps of the paper model, each run on one worker thread both ways, interleaved, medians of
// the rounds:
//   paper:   1000 random +-1 rad pairs, Extended RNS (20 segments), per arm: the plans of
//            experiments/sweeps/paper_random_pairs.yaml's most common kind
//   trivial: 2000 cases whose goal is their start (the plan stops at once): machinery only
// "direct" runs the same plans (summary only, as a sweep's) with runPlan in a loop over configurations made beforehand (no
// sweep: no checks, no journal, no table); "sweep" is runSweep with its journal, then
// writeSweepFile. Printed: cases per second both ways, and the machinery's share of the plans'
// time: on the paper sweep the time outside its cases against the sum of their own wall times
// (one run: robust to the machine's load), and the trivial sweep's per-case
// overhead against a paper plan's mean cost (goal: <= 5 %).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "bench/bench_stats.hpp"
#include "engine/urdf.hpp"
#include "experiments/plan_config.hpp"
#include "experiments/sweep.hpp"
#include "planning/planner.hpp"

namespace {

using namespace rnsim;
using Clock = std::chrono::steady_clock;

struct Sweep {
  std::string file;
  SweepDefinition def;
};

Sweep writeSweep(const std::string& dir, const std::string& name, const std::string& text) {
  Sweep s;
  s.file = dir + "/" + name + ".yaml";
  std::ofstream(s.file) << text;
  s.def = readSweepFile(s.file);
  return s;
}

double seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// the plans alone: runPlan over configurations made before the clock starts
double direct(const SweepCases& cases, const Model& model) {
  std::vector<PlanConfig> configs;
  for (long long i = 0; i < cases.size(); ++i) {
    PlanJob job;
    applyPlanValues(job, cases.values(i));
    configs.push_back(job.plan.resolvedFor(model));
  }
  const auto t0 = Clock::now();  // summary only, as a sweep case
  for (const PlanConfig& c : configs) static_cast<void>(runPlan(model, c, nullptr, PlanOutputs::SummaryOnly));
  return seconds(t0);
}

struct Swept {
  double total = 0.0;     ///< the whole sweep, s
  double in_cases = 0.0;  ///< the sum of the cases' own wall times (their rows), s
};

// the sweep: checks, one worker, the journal, the table
Swept swept(const SweepCases& cases, const Model& model, const std::string& out) {
  ::unlink((out + ".journal").c_str());
  const auto t0 = Clock::now();
  SweepJournal journal(out + ".journal", sweepIdentity(cases, RNSIM_SOURCE_DIR "/models/paper_dual6dof.urdf"));
  SweepOptions o;
  o.threads = 1;
  const std::vector<SweepRow> rows = runSweep(cases, model, o, &journal);
  writeSweepFile(out, cases, rows);
  journal.remove();
  Swept s;
  s.total = seconds(t0);
  for (const SweepRow& r : rows) s.in_cases += r.wall_seconds;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const int rounds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  char tmpl[] = "/tmp/rnsim-bench-sweep-XXXXXX";
  const std::string dir = ::mkdtemp(tmpl);
  const std::string model_path = RNSIM_SOURCE_DIR "/models/paper_dual6dof.urdf";
  const Model model = parseUrdfFile(model_path);
  const std::string q0 = "[0, 0.3, 0.5, 0.2, -0.3, 0.4, 0, 0.3, 0.5, 0.2, -0.3, 0.4]";
  const Sweep paper = writeSweep(dir, "paper",
                                 "base:\n  model: " + model_path + "\n  q0: " + q0 + "\n  qf: " + q0 +
                                     "\n  tf: 10\n  max_segments: 20\n  rns: per-arm\n"
                                     "vary:\n  q0: {uniform: {around: mid, half_width: 1.0}}\n"
                                     "  qf: {uniform: {around: mid, half_width: 1.0}}\ncount: 1000\nseed: 1\n");
  const Sweep trivial = writeSweep(dir, "trivial",
                                   "base:\n  model: " + model_path + "\n  q0: " + q0 + "\n  qf: " + q0 +
                                       "\nvary:\n  goal_tol: {uniform: [1e-6, 1e-3]}\ncount: 2000\n");
  const SweepCases pc(paper.def, model), tc(trivial.def, model);
  std::vector<double> pd, ps, td, ts, pshare;
  for (int r = 0; r < rounds; ++r) {  // interleaved: the machine's load falls on both alike
    pd.push_back(direct(pc, model));
    const Swept p = swept(pc, model, dir + "/paper.h5");
    ps.push_back(p.total);
    pshare.push_back((p.total - p.in_cases) / p.in_cases);  // within one run: robust to the load
    td.push_back(direct(tc, model));
    ts.push_back(swept(tc, model, dir + "/trivial.h5").total);
  }
  const double Pd = bench::median(pd), Ps = bench::median(ps), Td = bench::median(td), Ts = bench::median(ts);
  const double n_p = static_cast<double>(pc.size()), n_t = static_cast<double>(tc.size());
  std::printf("bench_sweep: one worker thread, medians of %d interleaved rounds\n", rounds);
  std::printf("%-8s %6s %14s %14s %12s\n", "sweep", "cases", "direct case/s", "sweep case/s", "sweep/direct");
  std::printf("%-8s %6.0f %14.1f %14.1f %12.3f\n", "paper", n_p, n_p / Pd, n_p / Ps, Ps / Pd);
  std::printf("%-8s %6.0f %14.1f %14.1f %12.3f\n", "trivial", n_t, n_t / Td, n_t / Ts, Ts / Td);
  const double overhead = (Ts - Td) / n_t;  // s per case, machinery only
  std::printf("machinery per case (trivial sweep): %.1f us = %.2f %% of a paper plan (%.2f ms)  [goal <= 5 %%]\n",
              overhead * 1e6, 100.0 * overhead / (Pd / n_p), 1e3 * Pd / n_p);
  std::printf("machinery share on the paper sweep, time outside the cases / time in them, same run: %.2f %%  [goal <= 5 %%]\n",
              100.0 * bench::median(pshare));
  std::printf("paper plans per second on this core: %.1f  [goal >= 400]\n", n_p / Ps);
  return 0;
}
