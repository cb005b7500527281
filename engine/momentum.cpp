#include "engine/momentum.hpp"

#include <cassert>

#include "engine/crba.hpp"
#include "engine/error.hpp"
#include "engine/kinematics.hpp"

namespace rnsim {

void computeCoupling(const Model& m, Workspace& ws) {
  computeCompositeInertia(m, ws);
  // base block about the base origin
  const Mat3 hx = skew(ws.hc[0]);
  ws.Hb << ws.M * Mat3::Identity(), -hx, hx, ws.Ic[0];
  for (int j = 0; j < m.njoints; ++j) ws.Hbm.col(j) = ws.F[j];
  // Schur complement of the linear block: eliminate v0 through P = 0, i.e. take the angular
  // momentum about the system centre of mass g: L_g = L_o - g x P, column by column
  ws.Ht_b = ws.Ic[0] - parallelAxis(ws.M, ws.g);
  // (scalar code: Eigen's cross product here went through the stack and stalled on store
  // forwarding, a third of this function's time)
  const double gx = ws.g[0], gy = ws.g[1], gz = ws.g[2];
  for (int j = 0; j < m.njoints; ++j) {
    const double* f = ws.F[j].data();
    double* h = ws.Ht_bm.col(j).data();
    h[0] = f[3] - (gy * f[2] - gz * f[1]);
    h[1] = f[4] - (gz * f[0] - gx * f[2]);
    h[2] = f[5] - (gx * f[1] - gy * f[0]);
  }
  if (!ws.Ht_b_llt.compute(ws.Ht_b))
    throw NumericalError("the inertia of the whole system about its centre of mass is not positive definite");
}

namespace detail {

void bodyMomentRates(const Model& m, Workspace& ws, int b, const Mat3& Iw) {
  const double mb = m.mass[b];
  const Vec3& c = ws.c[b];
  const Vec3& cd = ws.vc[b];
  ws.hc_dot[b] = mb * cd;
  const Mat3 wx = skew(ws.w[b]);
  Mat3& J = ws.Ic_dot[b];
  J.noalias() = wx * Iw;
  J.noalias() -= Iw * wx;
  J += mb * (2.0 * c.dot(cd) * Mat3::Identity() - cd * c.transpose() - c * cd.transpose());
}

void couplingRateColumn(const Model& m, Workspace& ws, int j, const Vec3& kd, const Vec3& pd,
                        const Vec3& hd, const Mat3& Icd, const Vec3& gd) {
  const int i = j + 1;
  const Vec3& k = ws.axis[j];
  Vec3 v, w, vd, wd;
  if (m.joint_type[j] == JointType::Prismatic) {
    v = k;
    w.setZero();
    vd = kd;
    wd.setZero();
  } else {  // v = p x k, p the joint origin
    v = crossOf(ws.p[i], k);
    w = k;
    vd = crossOf(pd, k) + crossOf(ws.p[i], kd);
    wd = kd;
  }
  const Vec3& h = ws.hc[i];
  const Vec3 Flin = ws.F[j].head<3>();
  const Vec3 Fdl = ws.mc[i] * vd - crossOf(hd, w) - crossOf(h, wd);
  const Vec3 Fda = crossOf(hd, v) + crossOf(h, vd) + Icd * w + ws.Ic[i] * wd;
  ws.Hbm_dot.col(j) << Fdl, Fda;
  ws.Ht_bm_dot.col(j) = Fda - crossOf(gd, Flin) - crossOf(ws.g, Fdl);
}

}  // namespace detail

void computeCouplingRate(const Model& m, Workspace& ws, const Eigen::Ref<const VecX>& qd) {
  RNSIM_CHECK_SIZE(qd.size(), m.njoints, "joint rates");
  computeBodyVelocities(m, ws, Vec6::Zero(), qd);
  // each body alone: d/dt of its first mass moment and of its inertia about the base origin
  for (int i = 0; i < m.nb; ++i) {
    Mat3 Iw;  // R I R^T, world
    Iw.noalias() = ws.R[i] * m.inertia[i] * ws.R[i].transpose();
    detail::bodyMomentRates(m, ws, i, Iw);
  }
  // composite: children into parents, leaves first
  for (int i = m.nb - 1; i > 0; --i) {
    const int pi = m.parent[i];
    ws.hc_dot[pi] += ws.hc_dot[i];
    ws.Ic_dot[pi] += ws.Ic_dot[i];
  }
  const Vec3 gd = ws.hc_dot[0] / ws.M;
  for (int j = 0; j < m.njoints; ++j) {
    const int i = j + 1;
    const Vec3 kd = crossOf(ws.w[m.parent[i]], ws.axis[j]);  // the axis turns with the parent body
    // the joint origin's velocity is body i's origin velocity
    const Vec3 pd = ws.vc[i] - crossOf(ws.w[i], ws.c[i] - ws.p[i]);
    detail::couplingRateColumn(m, ws, j, kd, pd, ws.hc_dot[i], ws.Ic_dot[i], gd);
  }
}

Momentum computeMomentum(const Model& m, const Workspace& ws, const Vec6& base_twist,
                         const Eigen::Ref<const VecX>& qd) {
  RNSIM_CHECK_SIZE(qd.size(), m.njoints, "joint rates");
  Vec6 h = ws.Hb * base_twist;
  h.noalias() += ws.Hbm * qd;
  Momentum mom;
  mom.P = h.head<3>();
  mom.L_base = h.tail<3>();
  mom.L_com = mom.L_base - ws.g.cross(mom.P);
  return mom;
}

double kineticEnergy(const Model& m, const Workspace& ws, const Vec6& base_twist,
                     const Eigen::Ref<const VecX>& qd) {
  RNSIM_CHECK_SIZE(qd.size(), m.njoints, "joint rates");
  const int n = m.njoints;
  double T = base_twist.dot(ws.H.topLeftCorner<6, 6>() * base_twist);
  T += 2.0 * base_twist.dot(ws.H.topRightCorner(6, n) * qd);
  T += qd.dot(ws.H.bottomRightCorner(n, n) * qd);
  return 0.5 * T;
}

Vec6 zeroMomentumBaseTwist(const Model& m, const Workspace& ws,
                           const Eigen::Ref<const VecX>& qd) {
  RNSIM_CHECK_SIZE(qd.size(), m.njoints, "joint rates");
  // -Ht_bm qd and the linear momentum of the joint rates Hbm_P qd in one pass: six independent sums
  double a0 = 0.0, a1 = 0.0, a2 = 0.0, p0 = 0.0, p1 = 0.0, p2 = 0.0;
  const double* ht = ws.Ht_bm.data();
  const double* hb = ws.Hbm.data();
  for (int j = 0; j < m.njoints; ++j) {
    const double r = qd[j];
    a0 += ht[3 * j] * r;
    a1 += ht[3 * j + 1] * r;
    a2 += ht[3 * j + 2] * r;
    p0 += hb[6 * j] * r;
    p1 += hb[6 * j + 1] * r;
    p2 += hb[6 * j + 2] * r;
  }
  Vec3 w0(-a0, -a1, -a2);
  ws.Ht_b_llt.solveInPlace(w0);
  const Vec3 hv(p0, p1, p2);
  Vec6 twist;
  twist << ws.g.cross(w0) - hv / ws.M, w0;
  return twist;
}

void generalizedJacobian(const Model& m, const Workspace& ws, int f, Eigen::Ref<Mat6X> Jframe,
                         Eigen::Ref<Mat6X> Jstar) {
  RNSIM_CHECK_SIZE(Jstar.cols(), m.njoints, "generalized Jacobian columns");
  frameJacobian(m, ws, f, Jframe);
  // J* = J_m - J_b Hb^{-1} Hbm, column by column: the base twist of a unit joint rate
  Jstar = Jframe.rightCols(m.njoints);
  VecX e = VecX::Zero(m.njoints);
  for (int j = 0; j < m.njoints; ++j) {
    e[j] = 1.0;
    Jstar.col(j).noalias() += Jframe.leftCols<6>() * zeroMomentumBaseTwist(m, ws, e);
    e[j] = 0.0;
  }
}

}  // namespace rnsim
