// bench_shooting_adjoint: the shooting's end-point Jacobian dtheta(1)/dc on the paper model
// (12 joints, K = 3: 12 x 48) by CVODES forward sensitivities (SensitivityIntegrator, staggered,
// Adams with fixed-point correctors: what solveShooting uses) against the CVODES adjoint method
// (AdjointIntegrator: the state forward, 12 adjoint vectors backward from the identity with
// 12 x 48 quadratures). Interleaved, one drive after the other by both methods, CPU time of this
// thread; prints the medians, their ratio and the largest difference of the two Jacobians.
//   bench_shooting_adjoint [DRIVES [REPEATS]]   (default 20 random drives, 5 repeats each)
// RNSIM_BENCH_FORWARD=bdf: the forward sensitivities by BDF with dense Newton correctors instead;
// =errcon: with the sensitivities in the error test (CVodeSetSensErrCon).
// Run as: taskset -c 1 ./bench/bench_shooting_adjoint
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "bench/bench_stats.hpp"
#include "engine/urdf.hpp"
#include "integrators/adjoint_integrator.hpp"
#include "planning/shooting.hpp"
#include "planning/shooting_problem.hpp"

using namespace rnsim;

int main(int argc, char** argv) {
  const int drives = argc > 1 ? std::atoi(argv[1]) : 20;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 5;
  const std::string forward = std::getenv("RNSIM_BENCH_FORWARD") ? std::getenv("RNSIM_BENCH_FORWARD") : "";
  if (!forward.empty() && forward != "bdf" && forward != "errcon") {
    std::fprintf(stderr, "RNSIM_BENCH_FORWARD: bdf or errcon, got '%s'\n", forward.c_str());
    return 2;
  }
  const Model m = parseUrdfFile(std::string(RNSIM_SOURCE_DIR) + "/models/paper_dual6dof.urdf");
  const int n = m.njoints, K = 3, np = n * (K + 1);
  PlanConfig cfg;
  cfg.q0 = {0.0, 0.3, 0.5, 0.2, -0.3, 0.4, 0.0, 0.3, 0.5, 0.2, -0.3, 0.4};
  cfg.qf = cfg.q0;
  cfg.method = PlanMethod::Shooting;
  cfg.modes = K;
  cfg = cfg.resolvedFor(m);
  const VecX q0 = Eigen::Map<const VecX>(cfg.q0.data(), n);
  const MatX I = MatX::Identity(n, n);
  std::printf("paper_dual6dof, K = %d: dtheta(1)/dc is %d x %d; %d random drives (c_0 +-1 rad, the others +-0.5), "
              "%d repeats each, interleaved; forward: %s\n",
              K, n, np, drives, repeats,
              forward == "bdf" ? "bdf, newton" : (forward == "errcon" ? "adams, sensitivities in the error test" : "adams, fixed point"));
  std::printf("%-8s %8s %11s %11s %7s %14s %10s %10s\n", "rtol", "backward", "forward ms", "adjoint ms", "ratio",
              "max |G-S|/|S|", "fwd steps", "adj steps");
  for (const double rtol : {1e-12, 1e-10, 1e-8}) {
    for (const double factor : {1.0, 10.0}) {
      IntegratorOptions o = shootingIntegratorOptions(cfg.integrator);
      o.method = Method::Adams;
      o.nonlinear = NonlinearSolverKind::FixedPoint;
      o.projection = false;
      o.rtol = rtol;
      o.atol = rtol * 1e-2;
      IntegratorOptions of = o;  // the forward sensitivities' (RNSIM_BENCH_FORWARD)
      if (forward == "bdf") {
        of.method = Method::BDF;
        of.nonlinear = NonlinearSolverKind::Newton;
      }
      detail::ShootingProblem pf(m, cfg.reactionlessOptions(m), K, q0), pa(m, cfg.reactionlessOptions(m), K, q0);
      SensitivityIntegrator fwd(pf, of, forward == "errcon");
      AdjointIntegrator adj(pa, n, o, factor);
      std::mt19937 rng(11);
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      std::vector<double> tf, ta;
      double worst = 0.0;
      long fsteps = 0, asteps = 0;
      MatX S(n, np), G(n, np);
      for (int d = 0; d < drives; ++d) {
        MatX c(n, K + 1);
        for (int i = 0; i < c.size(); ++i) c.data()[i] = u(rng) * (i < n ? 1.0 : 0.5);
        pf.setCoefficients(c);
        pa.setCoefficients(c);
        for (int r = 0; r < repeats; ++r) {
          VecX th = q0;
          S.setZero();
          const long f0 = fwd.stats().steps;
          double t0 = bench::threadCpuMs();
          fwd.integrate(0.0, 1.0, th.data(), S.data());
          tf.push_back(bench::threadCpuMs() - t0);
          fsteps = fwd.stats().steps - f0;
          VecX tha = q0;
          t0 = bench::threadCpuMs();
          adj.integrate(0.0, 1.0, tha.data(), I.data(), G.data());
          ta.push_back(bench::threadCpuMs() - t0);
          asteps = adj.forwardSteps() + adj.backwardSteps();
        }
        worst = std::max(worst, (G - S).norm() / S.norm());
      }
      const double mf = bench::median(tf), ma = bench::median(ta);
      std::printf("%-8.0e %8.0f %11.3f %11.3f %7.2f %14.2e %10ld %10ld\n", rtol, factor, mf, ma, ma / mf, worst, fsteps,
                  asteps);
    }
  }
  std::printf("backward: the adjoint's tolerances over the forward run's; ratio: adjoint / forward CPU time per "
              "Jacobian (medians over drives and repeats); steps: the last drive's (adjoint: forward + backward)\n");
  return 0;
}
