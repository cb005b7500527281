// bench_dynamics_scaling: free-floating forward dynamics against the number of arms, three ways in
// one binary, interleaved:
//   (a) CRBA + dense Cholesky (forwardDynamics: H, the bias by Newton-Euler, H nu' = rhs),
//   (b) the articulated-body algorithm (forwardDynamicsAba, O(N)),
//   (c) MuJoCo 2.2 mj_forward on the same model (its URDF through tests/support/mujoco_oracle,
//       free base, rigid-body dynamics only, fusestatic), the baseline of the issue;
// and the dense mass matrix (forwardKinematics + computeMassMatrix, what inspect uses) against
// MuJoCo's (mj_kinematics + mj_comPos + mj_crb, as bench_coupling), and the planner's right-hand
// side (ReactionlessOde::rates, RNS law with the default options) against MuJoCo's mass matrix.
// Models: tests/support/many_arms (K identical 7-joint arms on a cube base, full inertias),
// K = 1, 2, 4, ..., 64 (7 to 448 joints), generated in memory (MuJoCo reads a temporary file).
// Each call takes the next of 16 random states (forwardKinematics included in (a) and (b)).
// Per K: R interleaved repetitions of a batch of B calls each, medians of the per-call time;
// printed: microseconds per call, (b)/(a), (b)/(c), and the slopes of log cost against log joints
// fitted from K = 4 to 64. Thread CPU time, so another process on the core does not count.
//   bench_dynamics_scaling [MAX_ARMS [REPETITIONS]]   (default 64, 9)
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

#include "bench/bench_stats.hpp"
#include "engine/crba.hpp"
#include "engine/dynamics.hpp"
#include "engine/reactionless_ode.hpp"
#include "engine/kinematics.hpp"
#include "engine/urdf.hpp"
#include "tests/support/many_arms.hpp"
#include "tests/support/mujoco_oracle.hpp"

#define RNSIM_NOINLINE __attribute__((noinline))

namespace rnsim {
namespace {

struct State {
  BasePose base;
  VecX q, qd, tau;
  Vec6 twist;
};

RNSIM_NOINLINE void crba(const Model& m, Workspace& ws, DynamicsWorkspace& dws, const State& s) {
  forwardKinematics(m, ws, s.base, s.q);
  forwardDynamics(m, ws, dws, s.twist, s.qd, s.tau);
}

RNSIM_NOINLINE void aba(const Model& m, Workspace& ws, DynamicsWorkspace& dws, const State& s) {
  forwardKinematics(m, ws, s.base, s.q);
  forwardDynamicsAba(m, ws, dws, s.twist, s.qd, s.tau);
}

RNSIM_NOINLINE void mujocoForward(const mjModel* m, mjData* d, const double* qpos, const double* qvel,
                                  const double* qfrc) {
  mju_copy(d->qpos, qpos, m->nq);
  mju_copy(d->qvel, qvel, m->nv);
  mju_copy(d->qfrc_applied, qfrc, m->nv);
  mj_forward(m, d);
}

RNSIM_NOINLINE void massMatrix(const Model& m, Workspace& ws, const State& s) {
  forwardKinematics(m, ws, s.base, s.q);
  computeMassMatrix(m, ws);
}

RNSIM_NOINLINE void mujocoMassMatrix(const mjModel* m, mjData* d, const double* qpos) {
  mju_copy(d->qpos, qpos, m->nq);
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_crb(m, d);
}

RNSIM_NOINLINE void plannerRates(ReactionlessOde& ode, const double* y, double* ydot) { ode.rates(2.0, y, ydot); }

double slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += std::log(x[i]) / x.size(), my += std::log(y[i]) / y.size();
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (std::log(x[i]) - mx) * (std::log(y[i]) - my);
    sxx += (std::log(x[i]) - mx) * (std::log(x[i]) - mx);
  }
  return sxy / sxx;
}

}  // namespace
}  // namespace rnsim

int main(int argc, char** argv) {
  using namespace rnsim;
  const int max_arms = argc > 1 ? std::atoi(argv[1]) : 64;
  const int reps = argc > 2 ? std::atoi(argv[2]) : 9;
  constexpr int kStates = 16;
  std::printf("free-floating forward dynamics, K arms x 7 joints on a cube base; us per call (median of %d "
              "interleaved batches, thread CPU time)\n", reps);
  std::printf("%5s %7s %12s %12s %12s %9s %9s %10s %10s %10s %8s %9s\n", "K", "joints", "CRBA+Chol", "ABA", "mj_forward",
              "ABA/CRBA", "ABA/mj", "H", "mj_crb", "planner", "H/mjH", "plan/mjH");
  std::vector<double> joints, t_crba, t_aba, t_mj, t_h, t_mjh, t_plan;
  for (int K = 1; K <= max_arms; K *= 2) {
    const std::string urdf = test::manyArmUrdf(K);
    const Model model = parseUrdfString(urdf, "many arms");
    const std::string path = "/tmp/rnsim_bench_many_arms_" + std::to_string(getpid()) + "_" + std::to_string(K) + ".urdf";
    { std::ofstream(path) << urdf; }
    test::MujocoOracle mj(path, model, /*fuse_static=*/true);
    std::remove(path.c_str());
    mj.useRigidBodyDynamics();
    const int n = model.njoints;
    Workspace ws(model);
    DynamicsWorkspace dws(model);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<State> states(kStates);
    std::vector<std::vector<double>> qpos(kStates), qvel(kStates), qfrc(kStates);
    const mjModel* mm = mj.mujocoModel();
    mjData* md = mj.mujocoData();
    double agree = 0.0;
    for (int k = 0; k < kStates; ++k) {
      State& s = states[k];
      s.base.position = Vec3(u(rng), u(rng), u(rng));
      s.base.quaternion = Vec4(u(rng), u(rng), u(rng), u(rng)).normalized();
      s.q = VecX(n), s.qd = VecX(n), s.tau = VecX(n);
      for (int j = 0; j < n; ++j) s.q[j] = 1.5 * u(rng), s.qd[j] = 0.5 * u(rng), s.tau[j] = 5.0 * u(rng);
      s.twist << 0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng), 0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng);
      mj.setPosition(s.base, s.q);
      mj.setVelocity(s.twist, s.qd);
      mj.setAppliedForces(Vec6::Zero(), s.tau);
      qpos[k].assign(md->qpos, md->qpos + mm->nq);
      qvel[k].assign(md->qvel, md->qvel + mm->nv);
      qfrc[k].assign(md->qfrc_applied, md->qfrc_applied + mm->nv);
      // the three agree (a check that the same system is timed)
      aba(model, ws, dws, s);
      const VecX nu_aba = dws.nu_dot;
      mj.forwardAcceleration();
      agree = std::max(agree, (mj.accelerationRnsim() - nu_aba).norm() / nu_aba.norm());
    }
    ReactionlessOde planner(model, ReactionlessOptions{});
    planner.setSegment(0.0, 5.0, states[0].q, states[1].q);
    std::vector<VecX> ys(kStates, VecX(planner.size()));
    for (int k = 0; k < kStates; ++k) ys[k] << states[k].base.position, states[k].base.quaternion, states[k].q;
    VecX ydot(planner.size());
    const int batch = std::max(4, 6000 / n);
    std::vector<double> a, b, c, d, e, f;
    int next = 0;
    for (int r = 0; r < reps; ++r) {
      double t0 = bench::threadCpuMs();
      for (int i = 0; i < batch; ++i) crba(model, ws, dws, states[(next + i) % kStates]);
      a.push_back(1e3 * (bench::threadCpuMs() - t0) / batch);
      t0 = bench::threadCpuMs();
      for (int i = 0; i < batch; ++i) aba(model, ws, dws, states[(next + i) % kStates]);
      b.push_back(1e3 * (bench::threadCpuMs() - t0) / batch);
      t0 = bench::threadCpuMs();
      for (int i = 0; i < batch; ++i) {
        const int k = (next + i) % kStates;
        mujocoForward(mm, md, qpos[k].data(), qvel[k].data(), qfrc[k].data());
      }
      c.push_back(1e3 * (bench::threadCpuMs() - t0) / batch);
      t0 = bench::threadCpuMs();
      for (int i = 0; i < batch; ++i) massMatrix(model, ws, states[(next + i) % kStates]);
      d.push_back(1e3 * (bench::threadCpuMs() - t0) / batch);
      t0 = bench::threadCpuMs();
      for (int i = 0; i < batch; ++i) mujocoMassMatrix(mm, md, qpos[(next + i) % kStates].data());
      e.push_back(1e3 * (bench::threadCpuMs() - t0) / batch);
      t0 = bench::threadCpuMs();
      for (int i = 0; i < batch; ++i) plannerRates(planner, ys[(next + i) % kStates].data(), ydot.data());
      f.push_back(1e3 * (bench::threadCpuMs() - t0) / batch);
      next += batch;
    }
    const double ma = bench::median(a), mb = bench::median(b), mc = bench::median(c);
    const double mdh = bench::median(d), me = bench::median(e), mf = bench::median(f);
    std::printf("%5d %7d %12.2f %12.2f %12.2f %9.2f %9.2f %10.2f %10.2f %10.2f %8.2f %9.2f   (ABA vs MuJoCo nu': %.1e)\n",
                K, n, ma, mb, mc, mb / ma, mb / mc, mdh, me, mf, mdh / me, mf / me, agree);
    if (K >= 4) {
      joints.push_back(n);
      t_crba.push_back(ma);
      t_aba.push_back(mb);
      t_mj.push_back(mc);
      t_h.push_back(mdh);
      t_mjh.push_back(me);
      t_plan.push_back(mf);
    }
  }
  if (joints.size() >= 2)
    std::printf("slope of log cost vs log joints, K = 4..%d: CRBA+Chol %.2f, ABA %.2f (goal <= 1.1), mj_forward %.2f\n",
                max_arms, rnsim::slope(joints, t_crba), rnsim::slope(joints, t_aba), rnsim::slope(joints, t_mj));
  if (joints.size() >= 2)
    std::printf("slope, K = 4..%d: mass matrix H %.2f, mj_crb %.2f, planner RHS %.2f\n", max_arms,
                rnsim::slope(joints, t_h), rnsim::slope(joints, t_mjh), rnsim::slope(joints, t_plan));
  return 0;
}
