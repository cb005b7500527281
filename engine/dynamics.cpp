// Free-floating dynamics: recursive Newton-Euler in world coordinates, floating-base inverse
// dynamics and composite-rigid-body forward dynamics (engine/dynamics.hpp).
//
// Every spatial quantity of the recursion is a world-axis 6-vector [angular; linear] taken at one
// point X fixed in the world (Featherstone 2008 §2.4, Plücker coordinates of a single fixed
// frame), so that the quantities of different bodies simply add and no coordinate transform
// appears:
//   motion  V = [w; v_X]   (v_X: velocity of the body point that is at X)
//   force   F = [n_X; f]   (n_X: moment about X)
// X is the world point where the base origin is at this instant (not the world origin): every
// position is then ws.p, ws.c (rel. base), r0 never enters, and the result is exactly invariant
// under a translation of the system (at the world origin, round-off grows like |r0|^2: 1e-9
// relative in c at |r0| = 1e3 m). With X = r0 fixed and r0' = v0, in rnsim's nu = [v0; w0; qd]:
//   V_0 = [w0; v0 + w0 x (X - r0)]              = [w0; v0]
//   A_0 = [w0'; v0' + w0' x (X - r0) - w0 x v0]  = [w0'; v0' - w0 x v0]
//   Q_b = [f; n_X]   (virtual power: Q_b . [v0; w0] = F_0 . V_0)
// so the base rows of H nu' + c are the force and the moment about the base origin.
#include "engine/dynamics.hpp"

#include <cassert>

#include "engine/crba.hpp"
#include "engine/error.hpp"
#include "engine/no_malloc.hpp"

namespace rnsim {
namespace {


[[maybe_unused]] bool fits(const Model& m, const DynamicsWorkspace& dws) {
  return static_cast<int>(dws.V.size()) == m.nb && static_cast<int>(dws.A.size()) == m.nb &&
         static_cast<int>(dws.f.size()) == m.nb && static_cast<int>(dws.Ic.size()) == m.nb &&
         static_cast<int>(dws.s.size()) == m.njoints && dws.bias.size() == m.nv() &&
         dws.tau.size() == m.njoints && dws.nu_dot.size() == m.nv() && dws.rhs.size() == m.nv();
}

// spatial cross product of motion vectors, V x M = [w x m_w; w x m_v + v x m_w]
Vec6AngularFirst crossMotion(const Vec6AngularFirst& V, const Vec6AngularFirst& M) {
  const Vec3 w = V.head<3>(), v = V.tail<3>();
  const Vec3 mw = M.head<3>(), mv = M.tail<3>();
  Vec6 out;
  out << w.cross(mw), w.cross(mv) + v.cross(mw);
  return out;
}

// spatial cross product of a motion with a force vector, V x* F = [w x n + v x f; w x f]
Vec6AngularFirst crossForce(const Vec6AngularFirst& V, const Vec6AngularFirst& F) {
  const Vec3 w = V.head<3>(), v = V.tail<3>();
  const Vec3 n = F.head<3>(), f = F.tail<3>();
  Vec6 out;
  out << w.cross(n) + v.cross(f), w.cross(f);
  return out;
}

// spatial inertia of body i alone at X (the base origin), acting on [w; v_X]:
// [[Ic + m [c]x [c]x^T, m [c]x], [m [c]x^T, m 1]], c the CoM rel. base, Ic = R I R^T
void bodySpatialInertia(const Model& m, const Workspace& ws, int i, Mat6AngularFirst& I6) {
  const double mi = m.mass[i];
  const Vec3& c = ws.c[i];
  const Mat3 Icom = ws.R[i] * m.inertia[i] * ws.R[i].transpose();
  const Mat3 hx = skew(mi * c);
  I6.topLeftCorner<3, 3>() = Icom + parallelAxis(mi, c);
  I6.topRightCorner<3, 3>() = hx;
  I6.bottomLeftCorner<3, 3>() = -hx;
  I6.bottomRightCorner<3, 3>() = mi * Mat3::Identity();
}

// joint j's motion subspace at X: [0; k] (prismatic); [k; p x k] (revolute: rotation about the
// axis through p = ws.p[j + 1], rel. base, moves the body point at X with k x (0 - p) = p x k)
const Vec6AngularFirst& motionSubspace(const Model& m, const Workspace& ws, int j, Vec6AngularFirst& s) {
  const Vec3& k = ws.axis[j];
  if (m.joint_type[j] == JointType::Prismatic)
    s << Vec3::Zero(), k;
  else
    s << k, ws.p[j + 1].cross(k);
  return s;
}

// recursive Newton-Euler with a prescribed base motion (Featherstone 2008 §5.3, Table 5.1, all in
// world axes at X):
//   V_i = V_p + s qd,  A_i = A_p + s qdd + V_i x (s qd),  f_i = I_i A_i + V_i x* I_i V_i,
// then f_p += f_i and Ic_p += I_i leaves first. qdd == nullptr means qdd = 0.
// Results: dws.s, dws.V, dws.A, dws.f (transmitted by joint i - 1 into body i; f[0] is what must
// act on the base from outside), dws.Ic (composite).
void newtonEuler(const Model& m, const Workspace& ws, DynamicsWorkspace& dws, const Vec6AngularFirst& V0,
                 const Vec6AngularFirst& A0, const Eigen::Ref<const VecX>& qd, const double* qdd) {
  // base: the prescribed motion and its own inertia
  dws.V[0] = V0;
  dws.A[0] = A0;
  bodySpatialInertia(m, ws, 0, dws.Ic[0]);
  // bodies in depth-first order: velocity and acceleration from the parent
  for (int i = 1; i < m.nb; ++i) {
    const int j = i - 1;
    const int pi = m.parent[i];
    const Vec6AngularFirst& s = motionSubspace(m, ws, j, dws.s[j]);
    const Vec6AngularFirst vJ = s * qd[j];
    dws.V[i] = dws.V[pi] + vJ;
    dws.A[i] = dws.A[pi] + crossMotion(dws.V[i], vJ);
    if (qdd) dws.A[i] += s * qdd[j];
    bodySpatialInertia(m, ws, i, dws.Ic[i]);
  }
  // net force on each body: rate of change of its spatial momentum
  for (int i = 0; i < m.nb; ++i) {
    const Vec6AngularFirst h = dws.Ic[i] * dws.V[i];
    dws.f[i].noalias() = dws.Ic[i] * dws.A[i];
    dws.f[i] += crossForce(dws.V[i], h);
  }
  // leaves first: forces transmitted through the joints, composite inertias
  for (int i = m.nb - 1; i > 0; --i) {
    const int pi = m.parent[i];
    dws.f[pi] += dws.f[i];
    dws.Ic[pi] += dws.Ic[i];
  }
}

// base spatial velocity at X from the twist [v0; w0]: [w0; v0]
Vec6AngularFirst baseSpatialVelocity(const Vec6& base_twist) {
  Vec6AngularFirst V0;  // [w0; v0]
  V0 << base_twist.tail<3>(), base_twist.head<3>();
  return V0;
}

}  // namespace

DynamicsWorkspace::DynamicsWorkspace(const Model& m)
    : V(m.nb, Vec6::Zero()),
      A(m.nb, Vec6::Zero()),
      f(m.nb, Vec6::Zero()),
      s(m.njoints, Vec6::Zero()),
      Ic(m.nb, Mat6::Zero()),
      IA(m.nb, Mat6::Zero()),
      pA(m.nb, Vec6::Zero()),
      U(m.njoints, Vec6::Zero()),
      cJ(m.njoints, Vec6::Zero()),
      D(VecX::Zero(m.njoints)),
      u(VecX::Zero(m.njoints)),
      sub_V(m.nb, Vec6::Zero()),
      sub_pA(m.nb, Vec6::Zero()),
      sub_U(m.njoints, Vec6::Zero()),
      sub_cJ(m.njoints, Vec6::Zero()),
      sub_s(m.njoints, Vec6::Zero()),
      sub_IA(m.nb, Mat6::Zero()),
      sub_D(VecX::Zero(m.njoints)),
      sub_u(VecX::Zero(m.njoints)),
      inv_pA(m.nb, Vec6::Zero()),
      inv_A(m.nb, Vec6::Zero()),
      inv_u(VecX::Zero(m.njoints)),
      bias(VecX::Zero(m.nv())),
      tau(VecX::Zero(m.njoints)),
      nu_dot(VecX::Zero(m.nv())),
      H_llt(m.nv()),
      rhs(VecX::Zero(m.nv())) {}

void computeBias(const Model& m, const Workspace& ws, DynamicsWorkspace& dws,
                 const Vec6& base_twist, const Eigen::Ref<const VecX>& qd) {
  assert(ws.fits(m) && fits(m, dws));
  RNSIM_CHECK_SIZE(qd.size(), m.njoints, "joint rates");
  [[maybe_unused]] NoMallocScope guard;
  // nu' = 0: w0' = 0, v0' = 0, so the base spatial acceleration is [0; -w0 x v0]
  const Vec3 v0 = base_twist.head<3>(), w0 = base_twist.tail<3>();
  Vec6AngularFirst A0;
  A0 << Vec3::Zero(), -w0.cross(v0);
  newtonEuler(m, ws, dws, baseSpatialVelocity(base_twist), A0, qd, nullptr);
  // base rows: force and moment about the base origin (= X)
  dws.bias.head<3>() = dws.f[0].tail<3>();
  dws.bias.segment<3>(3) = dws.f[0].head<3>();
  // joint rows: projection of the transmitted force on the motion subspace
  for (int j = 0; j < m.njoints; ++j) dws.bias[6 + j] = dws.s[j].dot(dws.f[j + 1]);
}

void inverseDynamics(const Model& m, const Workspace& ws, DynamicsWorkspace& dws,
                     const Vec6& base_twist, const Eigen::Ref<const VecX>& qd,
                     const Eigen::Ref<const VecX>& qdd, const Vec6& base_wrench) {
  assert(ws.fits(m) && fits(m, dws));
  RNSIM_CHECK_SIZE(qd.size(), m.njoints, "joint rates");
  RNSIM_CHECK_SIZE(qdd.size(), m.njoints, "joint accelerations");
  [[maybe_unused]] NoMallocScope guard;
  // pass with zero base spatial acceleration: f_i(A_0) = f_i(0) + Ic_i A_0
  newtonEuler(m, ws, dws, baseSpatialVelocity(base_twist), Vec6::Zero(), qd, qdd.data());
  // the base wrench as a spatial force at X: [moment; force]
  Vec6 W;
  W << base_wrench.tail<3>(), base_wrench.head<3>();
  // base acceleration from Ic_0 A_0 = W - f_0(0) (Featherstone 2008 §9.5)
  const Eigen::LLT<Mat6> Ic0_llt(dws.Ic[0]);
  if (Ic0_llt.info() != Eigen::Success)
    throw NumericalError("inverseDynamics: the system's composite inertia is not positive "
                         "definite");
  const Vec6 A0 = Ic0_llt.solve(W - dws.f[0]);
  // every body's acceleration and transmitted force with the base acceleration added
  for (int i = 0; i < m.nb; ++i) {
    dws.A[i] += A0;
    dws.f[i].noalias() += dws.Ic[i] * A0;
  }
  // joint torques
  for (int j = 0; j < m.njoints; ++j) dws.tau[j] = dws.s[j].dot(dws.f[j + 1]);
  // back to [v0'; w0']: v0' = a_X + w0 x v0
  const Vec3 v0 = base_twist.head<3>(), w0 = base_twist.tail<3>();
  dws.base_acceleration << A0.tail<3>() + w0.cross(v0), A0.head<3>();
}

void forwardDynamics(const Model& m, Workspace& ws, DynamicsWorkspace& dws,
                     const Vec6& base_twist, const Eigen::Ref<const VecX>& qd,
                     const Eigen::Ref<const VecX>& tau, const Vec6& base_wrench) {
  assert(ws.fits(m) && fits(m, dws));
  RNSIM_CHECK_SIZE(tau.size(), m.njoints, "joint torques");
  [[maybe_unused]] NoMallocScope guard;
  // H and c at the current state
  computeMassMatrix(m, ws);
  computeBias(m, ws, dws, base_twist, qd);
  // right-hand side [w_ext; tau] - c
  dws.rhs.head<6>() = base_wrench - dws.bias.head<6>();
  dws.rhs.tail(m.njoints) = tau - dws.bias.tail(m.njoints);
  // H nu' = rhs by Cholesky, in the preallocated factor
  dws.H_llt.compute(ws.H);
  if (dws.H_llt.info() != Eigen::Success)
    throw NumericalError("forwardDynamics: the mass matrix is not positive definite");
  dws.nu_dot = dws.rhs;
  dws.H_llt.solveInPlace(dws.nu_dot);
}

namespace {

// the ABA's outward step of body i (joint j = i - 1): velocity V = V_p + s qd_j, velocity-product
// acceleration cJ = V x s qd_j, the body's own inertia IA
inline void abaOutwardBody(const Model& m, const Workspace& ws, int i, const Vec6AngularFirst& Vp, double qdj,
                           Vec6AngularFirst& s, Vec6AngularFirst& V, Vec6AngularFirst& cJ, Mat6AngularFirst& IA) {
  motionSubspace(m, ws, i - 1, s);
  const Vec6AngularFirst vJ = s * qdj;
  V = Vp + vJ;
  cJ = crossMotion(V, vJ);
  bodySpatialInertia(m, ws, i, IA);
}

// the ABA's inward step of joint j: U = IA s, D = s^T U, u = tau_j - s^T pA, then IA becomes
// Ia = IA - U U^T / D and pA += Ia cJ + U u / D (what the parent adds)
inline void abaInwardBody(int j, const Vec6AngularFirst& s, const Vec6AngularFirst& cJ, double tau_j,
                          Mat6AngularFirst& IA, Vec6AngularFirst& pA, Vec6AngularFirst& U, double& D_out,
                          double& u) {
  U.noalias() = IA * s;
  const double D = s.dot(U);
  if (!(D > 0.0))
    throw NumericalError("forwardDynamicsAba: joint " + std::to_string(j) +
                         " moves no mass (its articulated inertia is not positive)");
  D_out = D;
  u = tau_j - s.dot(pA);
  IA.noalias() -= (U / D) * U.transpose();  // Ia_i
  pA.noalias() += IA * cJ;
  pA += U * (u / D);
}

// the ABA's second outward step: qdd_j = (u - U^T (A_p + cJ)) / D, A = A_p + cJ + s qdd_j
inline double abaAcceleration(const Vec6AngularFirst& Ap, const Vec6AngularFirst& cJ, const Vec6AngularFirst& s,
                              const Vec6AngularFirst& U, double D, double u, Vec6AngularFirst& A) {
  const Vec6AngularFirst a = Ap + cJ;
  const double qdd = (u - U.dot(a)) / D;
  A = a + s * qdd;
  return qdd;
}

}  // namespace

void forwardDynamicsAba(const Model& m, const Workspace& ws, DynamicsWorkspace& dws,
                        const Vec6& base_twist, const Eigen::Ref<const VecX>& qd,
                        const Eigen::Ref<const VecX>& tau, const Vec6& base_wrench) {
  assert(ws.fits(m) && fits(m, dws));
  RNSIM_CHECK_SIZE(qd.size(), m.njoints, "joint rates");
  RNSIM_CHECK_SIZE(tau.size(), m.njoints, "joint torques");
  [[maybe_unused]] NoMallocScope guard;
  // outward: velocities, velocity-product accelerations, each body's own inertia and bias force
  dws.V[0] = baseSpatialVelocity(base_twist);
  bodySpatialInertia(m, ws, 0, dws.IA[0]);
  for (int i = 1; i < m.nb; ++i) {
    const int j = i - 1;
    abaOutwardBody(m, ws, i, dws.V[m.parent[i]], qd[j], dws.s[j], dws.V[i], dws.cJ[j], dws.IA[i]);
  }
  for (int i = 0; i < m.nb; ++i) {
    const Vec6AngularFirst h = dws.IA[i] * dws.V[i];
    dws.pA[i] = crossForce(dws.V[i], h);
  }
  // inward: articulated inertias and bias forces, leaves first
  for (int i = m.nb - 1; i > 0; --i) {
    const int j = i - 1, p = m.parent[i];
    abaInwardBody(j, dws.s[j], dws.cJ[j], tau[j], dws.IA[i], dws.pA[i], dws.U[j], dws.D[j], dws.u[j]);
    dws.IA[p] += dws.IA[i];
    dws.pA[p] += dws.pA[i];
  }
  // the base: IA_0 A_0 = W - pA_0
  Vec6AngularFirst W;
  W << base_wrench.tail<3>(), base_wrench.head<3>();
  const Eigen::LLT<Mat6> IA0_llt(dws.IA[0]);
  if (IA0_llt.info() != Eigen::Success)
    throw NumericalError("forwardDynamicsAba: the system's articulated inertia is not positive definite");
  dws.A[0] = IA0_llt.solve(W - dws.pA[0]);
  // outward: joint accelerations
  for (int i = 1; i < m.nb; ++i) {
    const int j = i - 1;
    dws.nu_dot[6 + j] = abaAcceleration(dws.A[m.parent[i]], dws.cJ[j], dws.s[j], dws.U[j], dws.D[j], dws.u[j], dws.A[i]);
  }
  const Vec3 v0 = base_twist.head<3>(), w0 = base_twist.tail<3>();
  dws.nu_dot.head<3>() = dws.A[0].tail<3>() + w0.cross(v0);
  dws.nu_dot.segment<3>(3) = dws.A[0].head<3>();
}

void forwardDynamicsAbaSubtree(const Model& m, const Workspace& ws, DynamicsWorkspace& dws,
                               const Vec6& base_twist, const Eigen::Ref<const VecX>& qd,
                               const Eigen::Ref<const VecX>& tau, int first, int last,
                               const Vec6& base_wrench) {
  assert(ws.fits(m) && fits(m, dws));
  RNSIM_CHECK_SIZE(qd.size(), m.njoints, "joint rates");
  RNSIM_CHECK_SIZE(tau.size(), m.njoints, "joint torques");
  if (first < 1 || first >= m.nb || m.parent[first] != 0 || last != m.subtree_end[first])
    throw InputError("forwardDynamicsAbaSubtree: bodies [" + std::to_string(first) + ", " +
                     std::to_string(last) + ") are not the whole subtree of a child of the base");
  [[maybe_unused]] NoMallocScope guard;
  // the subtree's bodies exactly as forwardDynamicsAba treats them, into dws.sub_*
  for (int i = first; i < last; ++i) {
    const int j = i - 1, p = m.parent[i];
    abaOutwardBody(m, ws, i, p < first ? dws.V[p] : dws.sub_V[p], qd[j], dws.sub_s[j], dws.sub_V[i],
                   dws.sub_cJ[j], dws.sub_IA[i]);
  }
  for (int i = first; i < last; ++i) {
    const Vec6AngularFirst h = dws.sub_IA[i] * dws.sub_V[i];
    dws.sub_pA[i] = crossForce(dws.sub_V[i], h);
  }
  for (int i = last - 1; i >= first; --i) {
    const int j = i - 1, p = m.parent[i];
    abaInwardBody(j, dws.sub_s[j], dws.sub_cJ[j], tau[j], dws.sub_IA[i], dws.sub_pA[i], dws.sub_U[j],
                  dws.sub_D[j], dws.sub_u[j]);
    if (p >= first) {  // the subtree's root adds to the base below
      dws.sub_IA[p] += dws.sub_IA[i];
      dws.sub_pA[p] += dws.sub_pA[i];
    }
  }
  // the base: its own inertia and bias, plus every child subtree's, in forwardDynamicsAba's order
  const Vec6AngularFirst V0 = baseSpatialVelocity(base_twist);
  Mat6AngularFirst IA0;
  bodySpatialInertia(m, ws, 0, IA0);
  Vec6AngularFirst pA0 = crossForce(V0, IA0 * V0);
  for (int i = m.nb - 1; i > 0; --i) {
    if (m.parent[i] != 0) continue;
    const bool in = i == first;
    IA0 += in ? dws.sub_IA[i] : dws.IA[i];
    pA0 += in ? dws.sub_pA[i] : dws.pA[i];
  }
  Vec6AngularFirst W;
  W << base_wrench.tail<3>(), base_wrench.head<3>();
  const Eigen::LLT<Mat6> IA0_llt(IA0);
  if (IA0_llt.info() != Eigen::Success)
    throw NumericalError("forwardDynamicsAba: the system's articulated inertia is not positive definite");
  dws.A[0] = IA0_llt.solve(W - pA0);
  for (int i = 1; i < m.nb; ++i) {
    const int j = i - 1;
    const Vec6AngularFirst& Ap = dws.A[m.parent[i]];
    dws.nu_dot[6 + j] = i >= first && i < last
        ? abaAcceleration(Ap, dws.sub_cJ[j], dws.sub_s[j], dws.sub_U[j], dws.sub_D[j], dws.sub_u[j], dws.A[i])
        : abaAcceleration(Ap, dws.cJ[j], dws.s[j], dws.U[j], dws.D[j], dws.u[j], dws.A[i]);
  }
  const Vec3 v0 = base_twist.head<3>(), w0 = base_twist.tail<3>();
  dws.nu_dot.head<3>() = dws.A[0].tail<3>() + w0.cross(v0);
  dws.nu_dot.segment<3>(3) = dws.A[0].head<3>();
}

void solveAbaInertia(const Model& m, DynamicsWorkspace& dws, const Eigen::Ref<const VecX>& tau,
                     const Vec6& base_wrench, Eigen::Ref<VecX> out) {
  RNSIM_CHECK_SIZE(tau.size(), m.njoints, "joint torques");
  RNSIM_CHECK_SIZE(out.size(), m.nv(), "accelerations");
  [[maybe_unused]] NoMallocScope guard;
  // forwardDynamicsAba with zero velocity (no bias forces, cJ = 0) on the stored factors: inward
  // pA_p += pA_i + U_i u_i / D_i, u_i = tau_i - s_i^T pA_i; IA_0 A_0 = W - pA_0; outward
  for (int i = 0; i < m.nb; ++i) dws.inv_pA[i].setZero();
  for (int i = m.nb - 1; i > 0; --i) {
    const int j = i - 1;
    dws.inv_u[j] = tau[j] - dws.s[j].dot(dws.inv_pA[i]);
    dws.inv_pA[i] += dws.U[j] * (dws.inv_u[j] / dws.D[j]);
    dws.inv_pA[m.parent[i]] += dws.inv_pA[i];
  }
  Vec6AngularFirst W;
  W << base_wrench.tail<3>(), base_wrench.head<3>();
  dws.inv_A[0] = Eigen::LLT<Mat6>(dws.IA[0]).solve(W - dws.inv_pA[0]);
  for (int i = 1; i < m.nb; ++i) {
    const int j = i - 1;
    const Vec6AngularFirst& a = dws.inv_A[m.parent[i]];
    const double qdd = (dws.inv_u[j] - dws.U[j].dot(a)) / dws.D[j];
    out[6 + j] = qdd;
    dws.inv_A[i] = a + dws.s[j] * qdd;
  }
  out.head<3>() = dws.inv_A[0].tail<3>();
  out.segment<3>(3) = dws.inv_A[0].head<3>();
}

}  // namespace rnsim
