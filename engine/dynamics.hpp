#pragma once
/// \file dynamics.hpp
/// Free-floating dynamics in rnsim's coordinates nu = [v0; w0; qd] (docs/conventions.md): no
/// gravity, optional constant external wrench on the base. Equations of motion
///   H(q) nu' + c(q, nu) = [w_ext; tau]
/// with H the generalized inertia (crba.hpp), c the Coriolis/centrifugal bias, w_ext = [force;
/// moment about the base origin] in world axes, tau the joint torques (N m, or N for prismatic).
/// nu' = [v0'; w0'; qdd]: v0' is the derivative of the world velocity of the base origin.
#include "engine/workspace.hpp"

namespace rnsim {

/// Per-evaluation buffers of the dynamics algorithms (built from a Model; allocates only here).
struct DynamicsWorkspace {
  explicit DynamicsWorkspace(const Model& model);
  // ---- recursive Newton-Euler (computeBias, inverseDynamics) ----
  // spatial vectors [angular; linear] in world axes, taken at the world point where the base
  // origin is at this instant (a fixed point, so the recursion is translation invariant): a
  // motion [w; v] with v the velocity of the body point there, a force [moment about it; force]
  std::vector<Vec6AngularFirst> V;   ///< body spatial velocity [w; v]                (nb)
  std::vector<Vec6AngularFirst> A;   ///< body spatial acceleration                   (nb)
  std::vector<Vec6AngularFirst> f;   ///< spatial force [moment; force] transmitted by joint i - 1 into body i (f[0]: the
                         ///< force needed on the base from outside)                  (nb)
  std::vector<Vec6AngularFirst> s;   ///< joint motion subspace [k; p x k] (revolute), [0; k] (njoints)
  std::vector<Mat6AngularFirst> Ic;  ///< composite spatial inertia of the subtree of body i (nb)
  // ---- articulated-body algorithm (forwardDynamicsAba) ----
  std::vector<Mat6AngularFirst> IA;  ///< articulated inertia of the subtree of body i      (nb)
  std::vector<Vec6AngularFirst> pA;  ///< articulated bias force of the subtree of body i   (nb)
  std::vector<Vec6AngularFirst> U;   ///< IA_i s_i                                          (njoints)
  std::vector<Vec6AngularFirst> cJ;  ///< velocity-product acceleration V_i x s_i qd_i      (njoints)
  VecX D, u;                         ///< s_i^T U_i and tau_i - s_i^T pA_i                  (njoints)
  // ---- forwardDynamicsAbaSubtree: the subtree's own V, cJ, IA, pA, U, D, u (indexed as above) ----
  std::vector<Vec6AngularFirst> sub_V, sub_pA, sub_U, sub_cJ, sub_s;
  std::vector<Mat6AngularFirst> sub_IA;
  VecX sub_D, sub_u;
  // ---- solveAbaInertia: its own passes' pA, A, u, so the ABA's state above stays intact ----
  std::vector<Vec6AngularFirst> inv_pA, inv_A;
  VecX inv_u;
  // ---- results ----
  VecX bias;             ///< c(q, nu)                                                 (nv)
  VecX tau;              ///< joint torques (inverseDynamics)                          (njoints)
  Vec6 base_acceleration = Vec6::Zero();  ///< [v0'; w0'], linear first (inverseDynamics)
  VecX nu_dot;           ///< [v0'; w0'; qdd] (forwardDynamics)                        (nv)
  // ---- scratch ----
  Eigen::LLT<MatX> H_llt;  ///< factor of H (forwardDynamics)                          (nv x nv)
  VecX rhs;                ///<                                                        (nv)
};

/// Coriolis/centrifugal bias c(q, nu): the generalized force when nu' = 0, by recursive
/// Newton-Euler (Featherstone 2008, §5.3, in world coordinates):
///   V_i = V_p + s_i qd_i,  A_i = A_p + V_i x (s_i qd_i),  f_i = I_i A_i + V_i x* I_i V_i,
///   c_j = s_j^T sum_{subtree} f,  c_b = [force; moment about the base origin] on the base,
/// with the base spatial acceleration [w0'; v0' - w0 x v0] = [0; -w0 x v0]. Power identity:
/// nu^T c = 1/2 nu^T Hdot nu.
/// Needs forwardKinematics. Allocates nothing.
/// \param base_twist [v0; w0] world (6); \param qd joint rates (N).
/// Result stored in dws.bias (nv); also fills dws.s, dws.V, dws.A, dws.f, dws.Ic.
void computeBias(const Model& model, const Workspace& ws, DynamicsWorkspace& dws,
                 const Vec6& base_twist, const Eigen::Ref<const VecX>& qd);

/// Free-floating inverse dynamics (Featherstone 2008, §9.5): for joint accelerations qdd with the
/// given wrench on the base (zero: free floating), the base acceleration [v0'; w0'] and the joint
/// torques. One Newton-Euler pass with zero base spatial acceleration gives f_i(0); then
///   Ic_0 A_0 = W - f_0(0),   tau_j = s_j^T (f_{j+1}(0) + Ic_{j+1} A_0),   w0' = A_0,w,
///   v0' = A_0,v + w0 x v0,
/// Ic the composite spatial inertias, W the base wrench as a spatial force. Equivalently
/// H [v0'; w0'; qdd] + c = [base_wrench; tau]. Needs forwardKinematics. Allocates nothing.
/// \param base_twist [v0; w0] world (6); \param qd joint rates (N); \param qdd (N)
/// \param base_wrench [force; moment about the base origin], world (6)
/// Results stored in dws.base_acceleration (6), dws.tau (N); dws.A, dws.f include A_0.
void inverseDynamics(const Model& model, const Workspace& ws, DynamicsWorkspace& dws,
                     const Vec6& base_twist, const Eigen::Ref<const VecX>& qd,
                     const Eigen::Ref<const VecX>& qdd, const Vec6& base_wrench = Vec6::Zero());

/// Free-floating forward dynamics by the composite-rigid-body method and a Cholesky solve:
/// H nu' = [w_ext; tau] - c, O(N^3). The reference route (H is cross-checked against MuJoCo); the
/// simulation uses forwardDynamicsAba below, the same nu' to 1e-12 and faster at every size
/// measured (0.67x at 7 joints, 0.03x at 448: bench/bench_dynamics_scaling.cpp).
/// Needs forwardKinematics; calls computeMassMatrix (ws.H) and computeBias (dws.bias).
/// \param base_twist [v0; w0] world (6); \param qd joint rates (N); \param tau joint torques (N)
/// \param base_wrench [force; moment about the base origin], world (6)
/// Result stored in dws.nu_dot = [v0'; w0'; qdd] (nv); dws.rhs = [base_wrench; tau] - c.
/// Throws NumericalError if H is not positive definite. Allocates nothing.
void forwardDynamics(const Model& model, Workspace& ws, DynamicsWorkspace& dws,
                     const Vec6& base_twist, const Eigen::Ref<const VecX>& qd,
                     const Eigen::Ref<const VecX>& tau, const Vec6& base_wrench = Vec6::Zero());

/// The same nu' by the articulated-body algorithm with a floating base (Featherstone 2008,
/// §7.3 and §9.2), O(N), without forming H: in the world-axis coordinates at X of computeBias,
///   outward:  V_i = V_p + s_i qd_i,  c_i = V_i x s_i qd_i,  IA_i = I_i,  pA_i = V_i x* I_i V_i;
///   inward:   U_i = IA_i s_i,  D_i = s_i^T U_i,  u_i = tau_i - s_i^T pA_i,
///             IA_p += IA_i - U_i U_i^T / D_i,  pA_p += pA_i + Ia_i c_i + U_i u_i / D_i;
///   base:     IA_0 A_0 = W - pA_0 (W the base wrench as a spatial force at X);
///   outward:  qdd_i = (u_i - U_i^T (A_p + c_i)) / D_i,  A_i = A_p + c_i + s_i qdd_i;
/// then v0' = A_0,v + w0 x v0, w0' = A_0,w. Needs forwardKinematics; leaves ws.H untouched.
/// Result stored in dws.nu_dot (nv). Throws NumericalError if a D_i or IA_0 is not positive.
/// Allocates nothing.
void forwardDynamicsAba(const Model& model, const Workspace& ws, DynamicsWorkspace& dws,
                        const Vec6& base_twist, const Eigen::Ref<const VecX>& qd,
                        const Eigen::Ref<const VecX>& tau, const Vec6& base_wrench = Vec6::Zero());

/// forwardDynamicsAba after a change in one subtree of the base alone: the bodies [first, last)
/// are the whole subtree of body first, a child of the base, and only their configuration (their
/// forwardKinematics: forwardKinematicsSubtree), their joint rates qd and torques tau differ from
/// the last forwardDynamicsAba in dws (same base twist and wrench; the other entries of qd and tau
/// are not read). Redoes that subtree's articulated inertias and bias forces, re-sums the base's
/// from the other subtrees' stored ones and runs the outward pass over every joint, in the same
/// arithmetic as forwardDynamicsAba (the same nu' to rounding). The stored factors stay the last
/// forwardDynamicsAba's (the subtree's are kept in dws.sub_*); writes dws.A and dws.nu_dot.
/// O(subtree) in 6 x 6 algebra plus O(N) in 6-vectors. Allocates nothing.
void forwardDynamicsAbaSubtree(const Model& model, const Workspace& ws, DynamicsWorkspace& dws,
                               const Vec6& base_twist, const Eigen::Ref<const VecX>& qd,
                               const Eigen::Ref<const VecX>& tau, int first, int last,
                               const Vec6& base_wrench = Vec6::Zero());

/// M^-1 [base_wrench; tau] by the factors the last forwardDynamicsAba left in dws (U, D, the base's
/// articulated inertia: they depend on the configuration alone), for that call's configuration:
/// the change of its nu' when the generalized force changes by [base_wrench; tau] (nu' is affine
/// in it). Two O(N) passes of 6-vectors, no 6 x 6 products: several times cheaper than
/// forwardDynamicsAba. Writes only dws.inv_* (the ABA's own state, and so a later
/// forwardDynamicsAbaSubtree, are unaffected). Allocates nothing.
/// \param tau (N); \param base_wrench [force; moment about the base origin], world (6)
/// \param out [v0'; w0'; qdd] (nv)
void solveAbaInertia(const Model& model, DynamicsWorkspace& dws, const Eigen::Ref<const VecX>& tau,
                     const Vec6& base_wrench, Eigen::Ref<VecX> out);

}  // namespace rnsim
