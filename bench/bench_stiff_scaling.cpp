// bench_stiff_scaling: the stiff torque-level simulation of the issue "Torque-level simulation that
// scales with the number of arms" against the number of arms. Model: tests/support/many_arms (K
// identical 7-joint arms on a cube base), a one-segment 10 s RNS plan (sample_dt 0.05 s), then
// runSimulation with feedforward + PD kp 1e4 N m/rad, kd 200 N m s/rad, start 0.01 rad off the plan,
// the plan's own law as reference (the state is 13 + 3N), CVODE BDF + Newton + projection, rtol
// auto (1e-10), atol 1e-12: what `rnsim simulate --kp 1e4 --kd 200` runs. Per K and linear solver:
// thread CPU seconds of runSimulation (one run: these are seconds long), steps, RHS evaluations
// (all, Jacobians' included), Jacobian evaluations, linear solver setups, final tracking error.
// Solvers ida, ida-fresh and ida-dq run the DAE form instead (IDA, dense, no projection): ida with
// the structured Jacobian and block Newton solve (FreeFloatingOde::daeJacobian), reused across
// IDA's setups as CVODE would (DaeProblem::newtonJacobian); ida-fresh the same with a fresh one at
// every setup; ida-dq with IDA's own difference quotients and dense LU. For them the Jacobians
// column counts IDA's requests (one per setup), reused ones included. --repeat R runs each case
// R times, the solvers interleaved, and prints each solver's median CPU seconds and the ratio of
// each median to the first solver's.
//   bench_stiff_scaling [ARMS...] [--solvers dense,klu,auto,ida,ida-fresh,ida-dq] [--repeat R]
//   (default arms 4 8 16 32, solvers dense,klu,auto, R 1)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/bench_stats.hpp"
#include "bench/stiff_plan.hpp"
#include "engine/error.hpp"
#include "engine/urdf.hpp"
#include "planning/planner.hpp"
#include "planning/simulation.hpp"
#include "tests/support/many_arms.hpp"

using namespace rnsim;

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // lines appear as they are measured
  std::vector<int> arms;
  std::string solvers = "dense,klu,auto";
  int repeat = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--solvers" && i + 1 < argc) {
      solvers = argv[++i];
    } else if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else {
      arms.push_back(std::atoi(argv[i]));
    }
  }
  if (arms.empty()) arms = {4, 8, 16, 32};
  std::printf("| K | joints | state | solver | CPU s | steps | RHS evals | of them for Jacobians | Jacobians | lin. setups | final tracking error [rad] | max attitude [rad] |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (int K : arms) {
    const Model model = parseUrdfString(test::manyArmUrdf(K), "many_arms_" + std::to_string(K));
    const int n = model.njoints;
    const PlanConfig pc = bench::stiffPlanConfig(model, 10.0);
    const PlanConfig resolved = pc.resolvedFor(model);
    const PlannedMotion plan = plannedMotionOf(resolved, runPlan(model, resolved));
    std::vector<std::string> names;
    for (std::size_t b = 0; b <= solvers.size();) {
      const std::size_t e = std::min(solvers.find(',', b), solvers.size());
      if (e > b) names.push_back(solvers.substr(b, e - b));
      b = e + 1;
    }
    std::vector<std::vector<double>> cpus(names.size());
    for (int rep = 0; rep < repeat; ++rep) {
      for (std::size_t si = 0; si < names.size(); ++si) {
        const std::string& solver = names[si];
        SimulateConfig cfg;
        cfg.kp = 1e4;
        cfg.kd = 200.0;
        cfg.initial_joint_offset.assign(n, 0.01);
        cfg.integrator = cfg.automaticIntegrator();
        const bool ida = solver == "ida" || solver == "ida-dq" || solver == "ida-fresh";
        cfg.linear_solver_auto = solver == "auto";
        if (!cfg.linear_solver_auto) cfg.integrator.linear_solver = solver == "klu" ? LinearSolverKind::KLU : LinearSolverKind::Dense;
        if (ida) {
          cfg.integrator.method = Method::IDA;
          cfg.integrator.projection = false;
          cfg.dae_jacobian = solver != "ida-dq";
          cfg.dae_jacobian_reuse = solver != "ida-fresh";
        }
        const double c0 = bench::threadCpuMs();
        SimulateResult r;
        try {
          r = runSimulation(model, plan, cfg);
        } catch (const NumericalError& e) {
          std::printf("| %d | %d | %d | %s | failed: %s |\n", K, n, 13 + 3 * n, solver.c_str(), e.what());
          continue;
        }
        const double cpu = (bench::threadCpuMs() - c0) * 1e-3;
        cpus[si].push_back(cpu);
        std::printf("| %d | %d | %d | %s | %.2f | %ld | %ld | %ld | %ld | %ld | %.2e | %.1e |\n", K, n, 13 + 3 * n,
                    solver.c_str(), cpu, r.stats.steps, r.rhs_evaluations, r.stats.rhs_evals_jac, r.stats.jac_evals,
                    r.stats.lin_setups, r.sample.back().tracking_error.cwiseAbs().maxCoeff(), r.max_attitude_deviation);
      }
    }
    if (repeat < 2 || cpus.empty() || cpus[0].empty()) continue;
    const double first = bench::median(cpus[0]);
    for (std::size_t si = 0; si < names.size(); ++si) {
      if (cpus[si].empty()) continue;
      const double m = bench::median(cpus[si]);
      std::printf("K %d, %d joints: %s median %.3f CPU s of %zu runs, %.2fx %s's\n", K, n, names[si].c_str(), m,
                  cpus[si].size(), m / first, names[0].c_str());
    }
  }
  return 0;
}
