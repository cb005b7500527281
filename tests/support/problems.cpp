#include "tests/support/problems.hpp"

#include "engine/kinematics.hpp"

namespace rnsim::test {

double kineticEnergyBySum(const Model& m, const Workspace& ws) {
  double T = 0.0;
  for (int i = 0; i < m.nb; ++i) {
    const Mat3 Iw = ws.R[i] * m.inertia[i] * ws.R[i].transpose();
    T += 0.5 * m.mass[i] * ws.vc[i].squaredNorm() + 0.5 * ws.w[i].dot(Iw * ws.w[i]);
  }
  return T;
}

void momentumBySum(const Model& m, const Workspace& ws, const Vec3& x, Vec3& P, Vec3& L) {
  P.setZero();
  L.setZero();
  for (int i = 0; i < m.nb; ++i) {
    const Mat3 Iw = ws.R[i] * m.inertia[i] * ws.R[i].transpose();
    const Vec3 c = ws.r0 + ws.c[i];
    P += m.mass[i] * ws.vc[i];
    L += Iw * ws.w[i] + (c - x).cross(m.mass[i] * ws.vc[i]);
  }
}

Vec6 zeroMomentumTwistBySum(const Model& model, Workspace& ws, const BasePose& base,
                            const VecX& q, const VecX& qd) {
  const int n = model.njoints;
  forwardKinematics(model, ws, base, q);
  Mat6 A;
  Vec3 P, L;
  for (int k = 0; k < 6; ++k) {
    Vec6 e = Vec6::Zero();
    e[k] = 1.0;
    computeBodyVelocities(model, ws, e, VecX::Zero(n));
    momentumBySum(model, ws, ws.r0, P, L);
    A.col(k) << P, L;
  }
  computeBodyVelocities(model, ws, Vec6::Zero(), qd);
  momentumBySum(model, ws, ws.r0, P, L);
  Vec6 h;
  h << P, L;
  return Vec6(A.partialPivLu().solve(-h));
}

BasePose integrateBase(const BasePose& b, const Vec6& twist, double dt) {
  BasePose out;
  out.position = b.position + dt * twist.head<3>();
  const Vec3 w = twist.tail<3>();
  const double angle = w.norm() * dt;
  Eigen::Quaterniond q0(b.quaternion[0], b.quaternion[1], b.quaternion[2], b.quaternion[3]);
  Eigen::Quaterniond dq = angle != 0.0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, w.normalized()))
                                      : Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond q = dq * q0;  // world angular velocity: left multiplication
  out.quaternion = Vec4(q.w(), q.x(), q.y(), q.z());
  return out;
}

std::vector<Vec3> comsWorld(const Model& m, const Workspace& ws) {
  std::vector<Vec3> out(m.nb);
  for (int i = 0; i < m.nb; ++i) out[i] = ws.r0 + ws.c[i];
  return out;
}

}  // namespace rnsim::test
