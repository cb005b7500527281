// bench_shooting: the shooting method (planning/shooting.hpp) on the paper model and on
// models/kuka7_base.urdf, over seeded suites of goals:
//   reachable: the end points of random reactionless motions from the model's start (random
//              polynomial drives of 3 terms, constant term +-AMP rad, the others +-AMP/2);
//   arbitrary: +-1 rad around the start in every joint (clipped to the limits).
// Each goal is planned with runPlan (method shooting: the solve, then the timed, sampled plan, as
// `rnsim plan --method shooting` runs it, without the file), for modes K in {2, 3}. Prints per
// suite and K: success rate, median iterations and integrations, median and 95th percentile CPU ms
// per plan (this thread's), the largest goal error of the successes, the largest attitude
// deviation, and against the goal of a median <= 50 ms, whether it is met. The reachable suite at
// K = 3 runs twice, goal by goal interleaved: the Jacobian by forward sensitivities (the default)
// and by adjoints (PlanConfig::shooting_adjoint), with the ratio of their medians. Also the same
// suite planned by Extended RNS (20 segments) for the success rate it reaches. The cartesian suite
// (both ways, interleaved) asks for every end effector's position at the reachable goals.
//   bench_shooting [CASES [AMP [MAX_ITERATIONS]]]   (default 20 cases, AMP 1.0, the option's default)
// With RNSIM_BENCH_VERBOSE set, one line per unreached shooting goal; with RNSIM_BENCH_REACHABLE
// set, the reachable suites at K = 3 alone (the goal's row, for quick comparisons).
#include <cstdio>
#include <cstdlib>
#include <random>
#include <utility>
#include <string>

#include "bench/bench_stats.hpp"
#include "engine/kinematics.hpp"
#include "engine/urdf.hpp"
#include "planning/shooting.hpp"

using namespace rnsim;

namespace {

std::vector<double> g_start;  // the model's start configuration

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())));
  return v[i];
}

struct Row {
  int reached = 0, cases = 0;
  std::vector<double> cpu_ms, iterations, integrations;
  double worst_error = 0.0, worst_attitude = 0.0;
};

int g_max_iterations = 0;  // 0: PlanConfig's default
bool g_reachable_only = false;  // RNSIM_BENCH_REACHABLE: the reachable suites at K = 3 alone

// a goal: joint angles, or (Cartesian) the end effectors' positions at those angles
struct Goal {
  std::vector<double> joints;
  std::vector<EndEffectorGoal> ee;
};

void planInto(Row& row, const Model& m, const Goal& goal, PlanMethod method, int modes, bool adjoint) {
  PlanConfig c;
  c.q0 = g_start;
  if (goal.ee.empty())
    c.qf = goal.joints;
  else
    c.ee_goals = goal.ee;
  c.tf = 5.0;
  c.method = method;
  c.modes = modes;
  c.shooting_adjoint = adjoint;
  if (g_max_iterations > 0) c.max_iterations = g_max_iterations;
  const double t0 = bench::threadCpuMs();
  const PlanResult r = runPlan(m, c);
  row.cpu_ms.push_back(bench::threadCpuMs() - t0);
  ++row.cases;
  if (r.goal_reached) {
    ++row.reached;
    row.worst_error = std::max(row.worst_error, goal.ee.empty() ? r.goal_error : r.ee_goal_error);
  } else if (method == PlanMethod::Shooting && std::getenv("RNSIM_BENCH_VERBOSE"))
    std::printf("  not reached%s: case %d, %s, residual %.3g, iterations %d, sigma ratio %.3g\n",
                adjoint ? " (adjoint)" : "", row.cases - 1, toString(r.stop_reason), r.shooting.residual,
                r.shooting.iterations, r.shooting.jacobian_sigma_ratio);
  row.worst_attitude = std::max(row.worst_attitude, r.max_attitude_deviation);
  row.iterations.push_back(r.shooting.iterations);
  row.integrations.push_back(static_cast<double>(r.shooting.integrations));
}

Row runSuite(const Model& m, const std::vector<Goal>& goals, PlanMethod method, int modes) {
  Row row;
  for (const auto& g : goals) planInto(row, m, g, method, modes, false);
  return row;
}

// the same goals with the Jacobian by forward sensitivities and by adjoints, interleaved goal by goal
std::pair<Row, Row> runBoth(const Model& m, const std::vector<Goal>& goals, int modes) {
  Row fwd, adj;
  for (const auto& g : goals) {
    planInto(fwd, m, g, PlanMethod::Shooting, modes, false);
    planInto(adj, m, g, PlanMethod::Shooting, modes, true);
  }
  return {fwd, adj};
}

void print(const char* suite, const char* method, int modes, const Row& r) {
  std::printf("%-10s %-16s %2d  %4d/%-4d  %6.0f %6.0f  %9.1f %9.1f  %10.2e %10.2e\n", suite, method, modes, r.reached,
              r.cases, bench::median(r.iterations), bench::median(r.integrations), bench::median(r.cpu_ms),
              percentile(r.cpu_ms, 0.95), r.worst_error, r.worst_attitude);
}

// one model's suites; the median shooting plan of its reachable suite at K = 3
double runModel(const char* file, const std::vector<double>& start, int cases, double amp) {
  const Model m = parseUrdfFile(std::string(RNSIM_SOURCE_DIR) + "/models/" + file);
  g_start = start;
  const int n = m.njoints;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Goal> reachable, arbitrary, cartesian;
  Workspace ws(m, /*mass_matrix=*/false);
  PlanConfig probe;
  probe.q0 = probe.qf = start;
  probe.method = PlanMethod::Shooting;
  for (int k = 0; k < cases; ++k) {
    MatX C(n, 3);
    for (int i = 0; i < C.size(); ++i) C.data()[i] = u(rng) * amp * (i < n ? 1.0 : 0.5);
    const VecX goal = shootingEndPoint(m, probe, C);
    reachable.push_back({std::vector<double>(goal.data(), goal.data() + n), {}});
    std::vector<double> a(start);
    for (int j = 0; j < n; ++j) a[j] = std::clamp(a[j] + u(rng), m.lower[j], m.upper[j]);
    arbitrary.push_back({a, {}});
    // every end effector's position where the reachable goal's joints put it (base frame)
    forwardKinematics(m, ws, BasePose{}, goal);
    Goal cg;
    for (const int f : m.end_effectors) {
      EndEffectorGoal e;
      e.name = m.frames[f].name;
      e.position = framePose(m, ws, f).p;
      cg.ee.push_back(e);
    }
    cartesian.push_back(cg);
  }
  std::printf("%s: %d goals per suite, reachable drive amplitude %.2f rad, tf 5 s, rtol 1e-10 (shooting: 1e-12)\n", file, cases, amp);
  std::printf("%-10s %-16s %2s  %-9s  %6s %6s  %9s %9s  %10s %10s\n", "suite", "method", "K", "reached", "iters",
              "integ", "median ms", "p95 ms", "max error", "max att.");
  double median_reachable = 0.0;
  for (const auto& [name, goals] : {std::pair<const char*, const std::vector<Goal>&>{"reachable", reachable},
                                    {"arbitrary", arbitrary}}) {
    if (g_reachable_only && std::string(name) != "reachable") continue;
    for (int K : {2, 3}) {
      if (g_reachable_only && K != 3) continue;
      if (std::string(name) == "reachable" && K == 3) {
        const auto [fwd, adj] = runBoth(m, goals, K);
        print(name, "shooting", K, fwd);
        print(name, "shooting adjoint", K, adj);
        median_reachable = bench::median(fwd.cpu_ms);
        std::printf("%-10s adjoint / forward median CPU per plan: %.2f\n", name,
                    bench::median(adj.cpu_ms) / median_reachable);
      } else
        print(name, "shooting", K, runSuite(m, goals, PlanMethod::Shooting, K));
    }
    if (!g_reachable_only) print(name, "extended RNS", 0, runSuite(m, goals, PlanMethod::Rns, 0));
  }
  // the end effectors' positions at the reachable goals (K = 3), both Jacobians interleaved
  const auto [fwd, adj] = runBoth(m, cartesian, 3);
  print("cartesian", "shooting", 3, fwd);
  print("cartesian", "shooting adjoint", 3, adj);
  std::printf("%-10s adjoint / forward median CPU per plan: %.2f\n", "cartesian",
              bench::median(adj.cpu_ms) / bench::median(fwd.cpu_ms));
  return median_reachable;
}

}  // namespace

int main(int argc, char** argv) {
  const int cases = argc > 1 ? std::atoi(argv[1]) : 20;
  const double amp = argc > 2 ? std::atof(argv[2]) : 1.0;
  g_max_iterations = argc > 3 ? std::atoi(argv[3]) : 0;
  g_reachable_only = std::getenv("RNSIM_BENCH_REACHABLE") != nullptr;
  const double paper = runModel("paper_dual6dof.urdf", {0.0, 0.3, 0.5, 0.2, -0.3, 0.4, 0.0, 0.3, 0.5, 0.2, -0.3, 0.4},
                                cases, amp);
  const double kuka = runModel("kuka7_base.urdf", {0.2, 0.4, -0.2, -0.8, 0.1, 0.5, 0.0}, cases, amp);
  for (const auto& [name, median] : {std::pair<const char*, double>{"paper_dual6dof", paper}, {"kuka7_base", kuka}})
    std::printf("median shooting plan on the reachable suite of %s (K = 3): %.1f ms CPU   goal <= 50 ms: %s\n", name,
                median, median <= 50.0 ? "met" : "NOT met");
  return 0;
}
