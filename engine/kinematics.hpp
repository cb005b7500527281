#pragma once
/// \file kinematics.hpp
/// Forward kinematics, frame poses and geometric Jacobians of a free-floating tree.
#include "engine/workspace.hpp"

namespace rnsim {

/// Joint-frame motion of joint j at position qj: the pose of the child body in the joint frame
/// at q = 0 (rotation about the axis for revolute/continuous, translation along it for prismatic).
Pose jointMotion(const Model& model, int j, double qj);

/// Poses of every body, joint axes and motion subspaces, centres of mass and the system CoM.
/// \param base base pose (position world, quaternion w x y z, base to world; must be unit)
/// \param q    joint positions (njoints), in Model joint order
/// Results stored in ws.r0, ws.R0, ws.R, ws.p, ws.c, ws.axis, ws.S, ws.M, ws.g.
void forwardKinematics(const Model& model, Workspace& ws, const BasePose& base,
                       const Eigen::Ref<const VecX>& q);

/// forwardKinematics for bodies [first, last) alone (at least body first's whole subtree; their
/// parents outside the range are as forwardKinematics left them; InputError otherwise), with the same arithmetic: ws.R, ws.p, ws.c of those
/// bodies and ws.axis, ws.S of their joints. The totals ws.M, ws.g are not updated. For
/// difference quotients in one joint (FreeFloatingOde::jacobian). Allocates nothing.
void forwardKinematicsSubtree(const Model& model, Workspace& ws, const Eigen::Ref<const VecX>& q,
                              int first, int last);

/// Pose of frame f in world (position absolute, not rel. base). Needs forwardKinematics.
Pose framePose(const Model& model, const Workspace& ws, int f);

/// Geometric Jacobian of frame f: [v; w] = J [v0; w0; qd], with v the world velocity of the
/// frame origin, w the world angular velocity, v0 the world velocity of the base origin, w0 the
/// base angular velocity in world. Needs forwardKinematics.
/// \param J output (6 x nv); columns of joints not supporting f are zero.
void frameJacobian(const Model& model, const Workspace& ws, int f, Eigen::Ref<Mat6X> J);

/// d/dt of frameJacobian(f) along the joint rates qd with the base at rest: needs
/// forwardKinematics and computeBodyVelocities(model, ws, 0, qd) (ws.w, ws.vc; computeCouplingRate
/// leaves them so). Joint column j of a revolute joint, k x (x - p_j) over k, has the rate
/// k' x (x - p_j) + k x (x' - p_j') over k', with k' = w_parent x k; a prismatic one k' over 0; the
/// base columns' rate is -[x']x in the linear rows' angular block. Columns of joints not
/// supporting f are zero. Allocates nothing.
/// \param Jd output (6 x nv)
void frameJacobianRate(const Model& model, const Workspace& ws, int f, Eigen::Ref<Mat6X> Jd);

/// Angular velocity and CoM velocity of every body (world) by forward velocity propagation.
/// \param base_twist [v0; w0] (6), world; \param qd joint rates (njoints).
/// Needs forwardKinematics. Results stored in ws.w, ws.vc.
void computeBodyVelocities(const Model& model, Workspace& ws, const Vec6& base_twist,
                           const Eigen::Ref<const VecX>& qd);

}  // namespace rnsim
