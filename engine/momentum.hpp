#pragma once
/// \file momentum.hpp
/// Momentum of the free-floating system and the paper's coupling ("tilde") matrices.
/// Paper: Moosavian, Daneshvar, Moradi (2011), eq. 3. Conventions: docs/conventions.md.
#include "engine/workspace.hpp"

namespace rnsim {

/// Base block Hb (6x6) and coupling Hbm (6 x njoints) of [P; L_o] = Hb [v0; w0] + Hbm qd, L_o about
/// the base origin, all world axes; and, with P = 0 eliminated (Schur complement),
///   Ht_b  = I_o - M [g]x^T [g]x          (system inertia about its CoM, 3x3)
///   Ht_bm = Hbm_w - [g]x Hbm_v            (angular momentum about the CoM per joint rate, 3 x njoints)
/// so that L_com = Ht_b w0 + Ht_bm qd whenever P = 0. Also factors Hb.
/// Needs forwardKinematics; calls computeCompositeInertia.
/// Results stored in ws.Hb, ws.Hbm, ws.Ht_b, ws.Ht_bm, ws.Ht_b_llt.
void computeCoupling(const Model& model, Workspace& ws);

/// Time derivatives of the coupling matrices along joint rates qd with the base at rest, i.e. the
/// directional derivatives dHbm/dtheta qd and dHt_bm/dtheta qd (world axes, same reference
/// points as computeCoupling). Column j, with S_j = [v; w] and F_j = [mc v - hc x w; hc x v + Ic w]:
///   d/dt F_lin = mc v' - hc' x w - hc x w',   d/dt F_ang = hc' x v + hc x v' + Ic' w + Ic w',
///   d/dt Ht_bm_j = d/dt F_ang - g' x F_lin - g x d/dt F_lin,   g' = hc'_0 / M,
/// with axis rate k' = w_parent x k, joint-origin velocity p', hc' = sum m c' and
/// Ic' = sum ([w]x R I R^T - R I R^T [w]x + m (2 c.c' 1 - c' c^T - c c'^T)) over the subtree.
/// Needs forwardKinematics and computeCoupling; overwrites the body velocities (ws.w, ws.vc)
/// with those of (base at rest, qd). Results in ws.Hbm_dot, ws.Ht_bm_dot. Allocates nothing.
void computeCouplingRate(const Model& model, Workspace& ws, const Eigen::Ref<const VecX>& qd);

namespace detail {

/// computeCouplingRate's two steps, shared with ReactionlessOde::ratesJacobian (which applies
/// them along unit joint rates). Body b alone, from its velocities ws.w[b] and ws.vc[b] and its
/// inertia in world axes Iw = R I R^T: ws.hc_dot[b] = m c' and
/// ws.Ic_dot[b] = [w]x Iw - Iw [w]x + m (2 c.c' 1 - c' c^T - c c'^T).
void bodyMomentRates(const Model& model, Workspace& ws, int b, const Mat3& Iw);

/// Column j of ws.Hbm_dot and ws.Ht_bm_dot from the rate kd of joint j's axis, the velocity pd of
/// its origin, the rates hd, Icd of its subtree's composite moment and inertia and the CoM's
/// rate gd (the formulas of computeCouplingRate).
void couplingRateColumn(const Model& model, Workspace& ws, int j, const Vec3& kd, const Vec3& pd,
                        const Vec3& hd, const Mat3& Icd, const Vec3& gd);

}  // namespace detail

/// Linear momentum P and angular momentum about the system CoM and about the base origin.
struct Momentum {
  Vec3 P = Vec3::Zero();       ///< kg m/s, world
  Vec3 L_com = Vec3::Zero();   ///< kg m^2/s, about the system CoM, world
  Vec3 L_base = Vec3::Zero();  ///< kg m^2/s, about the base origin, world
};

/// Momentum from [v0; w0] and qd through Hb and Hbm. Needs computeCoupling.
Momentum computeMomentum(const Model& model, const Workspace& ws, const Vec6& base_twist,
                         const Eigen::Ref<const VecX>& qd);

/// Kinetic energy 1/2 nu^T H nu (J). Needs computeMassMatrix.
double kineticEnergy(const Model& model, const Workspace& ws, const Vec6& base_twist,
                     const Eigen::Ref<const VecX>& qd);

/// The base twist [v0; w0] (world) that keeps total momentum zero for joint rates qd:
/// Hb [v0; w0] = -Hbm qd, solved through the Schur complement (P = 0 eliminates v0):
///   w0 = -Ht_b^{-1} Ht_bm qd,   v0 = g x w0 - Hbm_v qd / M.
/// Needs computeCoupling. Allocates nothing.
Vec6 zeroMomentumBaseTwist(const Model& model, const Workspace& ws,
                           const Eigen::Ref<const VecX>& qd);

/// Generalized Jacobian of frame f (Umetani & Yoshida 1989): world twist of the frame per unit
/// joint rate with the base free and total momentum zero, J* = J_m - J_b Hb^{-1} Hbm (6 x njoints).
/// Needs computeCoupling. \param Jframe scratch (6 x nv) \param Jstar output (6 x njoints).
void generalizedJacobian(const Model& model, const Workspace& ws, int f, Eigen::Ref<Mat6X> Jframe,
                         Eigen::Ref<Mat6X> Jstar);

}  // namespace rnsim
