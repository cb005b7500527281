// bench_stiff: where BDF (and the KLU sparse solver) earn their keep. The torque-level
// simulation of a planned motion with joint-space PD tracking of rising stiffness kp (kd set for
// critical damping of a 1 kg m^2 joint, 2 sqrt(kp)): the closed loop's fastest modes grow like
// sqrt(kp / I_min), so explicit and Adams steps shrink while BDF's do not. For each kp and
// integrator: steps, RHS evaluations (those for difference-quotient Jacobians included), wall
// time, final tracking error, the largest angular momentum and base attitude deviation. Models:
// the paper's dual arm (N = 12, state and dense Jacobian 49 x 49: 13 + 2N plus the reference's
// own N angles) and tri_arm (N = 17, 64 x 64) with dense
// and KLU linear solvers, and IDA on the DAE form (momentum conservation as the algebraic equation
// of the base twist, no projection; with the structured Jacobian FreeFloatingOde::daeJacobian and
// with IDA's own difference quotients, "ida dq").
// Medians of repeated runs in one process: on a shared machine read the ratios.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "bench/stiff_plan.hpp"
#include "engine/error.hpp"
#include "engine/urdf.hpp"
#include "experiments/plan_config.hpp"
#include "experiments/plan_output.hpp"
#include "planning/planner.hpp"
#include "experiments/simulate.hpp"

using namespace rnsim;

namespace {

PlanFile makePlan(const Model& model, const std::string& model_path, const std::string& file) {
  PlanConfig cfg = bench::stiffPlanConfig(model, 5.0);
  cfg.integrator.rtol = 1e-12;
  cfg.integrator.atol = 1e-14;
  writePlanFile(file, model, PlanJob{model_path, file, "", cfg, {}}, runPlan(model, cfg));
  return readPlanFile(file);
}

}  // namespace

int main() {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // lines appear as they are measured
  const std::string src = RNSIM_SOURCE_DIR;
  struct Case {
    std::string name;
    bool klu_too;
  };
  for (const Case& c : {Case{"paper_dual6dof", false}, Case{"tri_arm", true}}) {
    const std::string path = src + "/models/" + c.name + ".urdf";
    const Model model = parseUrdfFile(path);
    const PlanFile plan = makePlan(model, path, "/tmp/rnsim_bench_stiff_" + c.name + ".h5");
    // the state: base pose, joints, base twist, joint rates (13 + 2N) and the reference's own
    // joint angles (N, the default plan-ode reference)
    std::printf("\n%s (N = %d, state %d), plan tf = 5 s, feedforward + PD, start 0.01 rad off the plan, rtol 1e-8\n\n",
                c.name.c_str(), model.njoints, 13 + 3 * model.njoints);
    std::printf("| kp [N m/rad] | integrator | steps | RHS evals | wall ms | final tracking error [rad] | max abs L [kg m^2/s] | max attitude [rad] |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    for (double kp : {0.0, 1e2, 1e4, 1e6}) {
      struct Variant {
        std::string name;
        Method m;
        NonlinearSolverKind nl;
        LinearSolverKind ls;
        bool dae_jacobian = true;
      };
      std::vector<Variant> vs = {{"adams", Method::Adams, NonlinearSolverKind::FixedPoint, LinearSolverKind::Dense},
                                 {"bdf dense", Method::BDF, NonlinearSolverKind::Newton, LinearSolverKind::Dense}};
      if (c.klu_too) vs.push_back({"bdf klu", Method::BDF, NonlinearSolverKind::Newton, LinearSolverKind::KLU});
      vs.push_back({"ida dense (DAE)", Method::IDA, NonlinearSolverKind::Newton, LinearSolverKind::Dense});
      vs.push_back({"ida dq (DAE)", Method::IDA, NonlinearSolverKind::Newton, LinearSolverKind::Dense, false});
      for (const Variant& v : vs) {
        SimulateConfig cfg;
        cfg.kp = kp;
        cfg.kd = 2.0 * std::sqrt(kp);
        cfg.initial_joint_offset.assign(model.njoints, 0.01);
        cfg.integrator.method = v.m;
        cfg.integrator.nonlinear = v.nl;
        cfg.linear_solver_auto = false;
        cfg.integrator.linear_solver = v.ls;
        cfg.integrator.projection = v.m == Method::BDF;
        cfg.dae_jacobian = v.dae_jacobian;
        cfg.integrator.rtol = 1e-8;
        cfg.integrator.atol = 1e-10;
        // a cap on the steps per output interval (0.05 s): stiff runs of explicit-type methods
        // are reported as not finished instead of running for minutes
        cfg.integrator.max_steps = 20000;
        std::vector<double> ms;
        SimulateResult r;
        bool finished = true;
        for (int rep = 0; rep < 3; ++rep) {
          const auto t0 = std::chrono::steady_clock::now();
          try {
            r = runSimulation(model, plan, cfg);
          } catch (const NumericalError& e) {
            finished = false;
          }
          ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
          if (!finished || ms.back() > 2000.0) break;
        }
        if (!finished) {
          std::printf("| %g | %s | > 20000 per 0.05 s | - | > %.0f | not finished | - | - |\n", kp, v.name.c_str(), ms.back());
          continue;
        }
        std::sort(ms.begin(), ms.end());
        std::printf("| %g | %s | %ld | %ld | %.1f | %.2e | %.1e | %.1e |\n", kp, v.name.c_str(), r.stats.steps,
                    r.rhs_evaluations, ms[ms.size() / 2], r.sample.back().tracking_error.cwiseAbs().maxCoeff(),
                    r.max_angular_momentum, r.max_attitude_deviation);
      }
    }
  }
  return 0;
}
