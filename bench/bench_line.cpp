// bench_line: the cost of one right-hand side of the straight-line Cartesian law
// (ReactionlessOde::setSegmentLine: theta' = P (J P)^+ v, docs/shooting.md), against the RNS law's
// right-hand side (setSegment) at the same states, in the same binary: ns per call (median over
// interleaved rounds), the ratio line / RNS, and heap allocations per call (goal: 0).
//
//   taskset -c 1 build/bench/bench_line [--rounds R]     timing
//   build/bench/bench_line --calls N --case K            only N line right-hand sides of case K
//     (for valgrind --tool=callgrind --toggle-collect='*lineRhs*': instructions per call)
//
// Cases: kuka7_base one position goal (3 rows); paper_dual6dof both arms' positions, per-arm
// (6 rows, damped: sigma_min(J P) < line_damping at these states); paper_dual6dof arm_a position
// and orientation, combined (6 rows).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench/bench_stats.hpp"
#include "engine/kinematics.hpp"
#include "engine/reactionless_ode.hpp"
#include "engine/urdf.hpp"
#include "planning/shooting.hpp"
#include "tests/support/alloc_counter.hpp"

using namespace rnsim;

namespace {

__attribute__((noinline)) void lineRhs(ReactionlessOde& ode, double t, const double* y, double* yd) {
  ode.rates(t, y, yd);
}
__attribute__((noinline)) void rnsRhs(ReactionlessOde& ode, double t, const double* y, double* yd) {
  ode.rates(t, y, yd);
}

struct Case {
  std::string name, model;
  std::vector<double> q0;
  std::vector<EndEffectorGoal> goals;
  RnsMode rns = RnsMode::PerArm;
};

EndEffectorGoal goal(const std::string& name, const Vec3& p) {
  EndEffectorGoal g;
  g.name = name;
  g.position = p;
  return g;
}

std::vector<Case> cases() {
  const std::vector<double> kuka_q0 = {0.2, 0.4, -0.2, -0.8, 0.1, 0.5, 0.0};
  const std::vector<double> paper_q0 = {0.0, 0.3, 0.5, 0.2, -0.3, 0.4, 0.0, 0.3, 0.5, 0.2, -0.3, 0.4};
  std::vector<Case> c;
  c.push_back({"kuka7_base, 1 position (3 rows)", "kuka7_base.urdf", kuka_q0,
               {goal("tool0", Vec3(0.7771467135033356, 0.5319129503793321, 1.174383995672233))}});
  c.push_back({"paper_dual6dof, 2 positions, per-arm, damped (6 rows)", "paper_dual6dof.urdf", paper_q0,
               {goal("arm_a_ee", Vec3(0.70, 1.30, -0.0176)), goal("arm_b_ee", Vec3(-0.70, -1.30, -0.0176))}});
  Case o{"paper_dual6dof, position and orientation, combined (6 rows)", "paper_dual6dof.urdf", paper_q0, {}, RnsMode::Combined};
  EndEffectorGoal g = goal("arm_a_ee", Vec3::Zero());
  g.has_orientation = true;
  o.goals = {g};
  c.push_back(o);
  return c;
}

struct Setup {
  Model model;
  std::unique_ptr<ReactionlessOde> line, rns;
  std::vector<VecX> states;
};

Setup build(const Case& c) {
  Setup s{parseUrdfFile(std::string(RNSIM_SOURCE_DIR) + "/models/" + c.model), nullptr, nullptr, {}};
  const int n = s.model.njoints;
  const VecX q0 = Eigen::Map<const VecX>(c.q0.data(), n);
  std::vector<EndEffectorGoal> goals = c.goals;
  Workspace ws(s.model, /*mass_matrix=*/false);
  forwardKinematics(s.model, ws, BasePose{}, q0);
  for (EndEffectorGoal& g : goals)
    if (g.has_orientation) {  // a small move and turn from where the frame is
      const Pose X = framePose(s.model, ws, endEffectorFrame(s.model, g.name));
      g.position = X.p + Vec3(0.03, -0.02, 0.01);
      g.quaternion = quaternionFromRotation(Mat3(Eigen::AngleAxisd(0.3, Vec3(0.2, 1.0, -0.4).normalized()).toRotationMatrix() * X.R));
    }
  ReactionlessOptions ro;
  ro.rns.mode = c.rns;
  s.line = std::make_unique<ReactionlessOde>(s.model, ro);
  s.rns = std::make_unique<ReactionlessOde>(s.model, ro);
  s.line->setLineTargets(lineTargets(s.model, goals, EeFrame::Base, BasePose{}, q0));
  s.line->setSegmentLine(0.0, 5.0, LineOptions{});
  s.rns->setSegment(0.0, 5.0, q0, VecX(q0 + VecX::Constant(n, 0.3)));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.02, 0.02);
  for (int k = 0; k < 64; ++k) {
    VecX y(s.line->size());
    y << Vec3::Zero(), Vec4(1.0, 0.0, 0.0, 0.0), q0;
    for (int j = 0; j < n; ++j) y[7 + j] += u(rng);
    s.states.push_back(y);
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 21, calls = 0, which = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--rounds")) rounds = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--calls")) calls = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--case")) which = std::atoi(argv[i + 1]);
  }
  const std::vector<Case> all = cases();
  if (calls > 0) {  // the line right-hand sides alone, for callgrind
    Setup s = build(all.at(static_cast<std::size_t>(which)));
    VecX yd(s.line->size());
    for (int i = 0; i < calls; ++i)
      lineRhs(*s.line, 1.0 + 1e-3 * i, s.states[static_cast<std::size_t>(i) % s.states.size()].data(), yd.data());
    std::printf("%d line right-hand sides, case %d: %.17g\n", calls, which, yd.norm());
    return 0;
  }
  std::printf("%-62s %10s %10s %8s %12s\n", "case", "line ns", "RNS ns", "ratio", "allocs/call");
  for (const Case& c : all) {
    Setup s = build(c);
    VecX yd(s.line->size());
    double checksum = 0.0;
    std::vector<double> line_ns, rns_ns;
    const int per = 200;
    for (int r = 0; r < rounds; ++r) {
      for (int v = 0; v < 2; ++v) {
        const double c0 = bench::threadCpuMs();
        for (int i = 0; i < per; ++i) {
          const VecX& y = s.states[static_cast<std::size_t>(i) % s.states.size()];
          const double t = 1.0 + 1e-3 * i;
          if (v == 0) lineRhs(*s.line, t, y.data(), yd.data());
          else rnsRhs(*s.rns, t, y.data(), yd.data());
          checksum += yd[7];
        }
        (v == 0 ? line_ns : rns_ns).push_back((bench::threadCpuMs() - c0) * 1e6 / per);
      }
    }
    const bench::AllocScope scope;
    for (int i = 0; i < 100; ++i) lineRhs(*s.line, 1.0 + 1e-3 * i, s.states[static_cast<std::size_t>(i) % 64].data(), yd.data());
    const auto a = scope.sinceStart();
    const double l = bench::median(line_ns), rr = bench::median(rns_ns);
    std::printf("%-62s %10.0f %10.0f %8.2f %12.2f\n", c.name.c_str(), l, rr, l / rr,
                static_cast<double>(a.malloc + a.operator_new) / 100.0);
    if (checksum == 12345.678) std::printf(" ");
  }
  return 0;
}
