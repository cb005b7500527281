// Loads a URDF, plans with rnsim::runPlan (Extended RNS, the values of the installed
// share/rnsim/models/examples/paper_plan.yaml) and prints the summary as one JSON line.
// Exit as rnsim plan: 0 goal reached, 3 not reached, 2 bad input, 1 the integrator gave up.
#include <cstdio>
#include <exception>
#include <string>

#include "engine/error.hpp"
#include "engine/urdf.hpp"
#include "planning/planner.hpp"

int main(int argc, char** argv) {
  const std::string model_path = argc > 1 ? argv[1] : RNSIM_CONSUMER_MODEL;
  try {
    const rnsim::Model model = rnsim::parseUrdfFile(model_path);
    rnsim::PlanConfig config;  // defaults: tf 10 s, per-arm RNS, CVODE Adams, rtol 1e-10
    config.q0 = {0.0, 0.3, 0.5, 0.2, -0.3, 0.4, 0.0, 0.3, 0.5, 0.2, -0.3, 0.4};
    config.qf = {0.4, -0.3, 1.2, -0.6, 0.5, 1.0, -0.3, 0.8, -0.2, 0.7, 0.4, -0.6};
    const rnsim::PlanResult r = rnsim::runPlan(model, config);
    std::printf("{\"stop_reason\":\"%s\",\"goal_reached\":%s,\"segments\":%zu,\"goal_error\":%.17g,"
                "\"max_attitude_deviation\":%.17g,\"max_base_displacement\":%.17g,"
                "\"rhs_evaluations\":%ld,\"samples\":%lld}\n",
                rnsim::toString(r.stop_reason), r.goal_reached ? "true" : "false", r.segments.size(),
                r.goal_error, r.max_attitude_deviation, r.max_base_displacement, r.rhs_evaluations,
                static_cast<long long>(r.samples));
    return r.goal_reached ? 0 : 3;
  } catch (const rnsim::InputError& e) {  // one line naming the file, field and problem
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
