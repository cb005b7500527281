#pragma once
/// \file problems.hpp
/// Test problems and their invariants: quantities computed by summing over bodies,
/// a route independent of the composite-rigid-body algorithm under test.
#include "engine/model.hpp"
#include "engine/workspace.hpp"

namespace rnsim::test {

/// Sum over bodies of 1/2 m |v_c|^2 + 1/2 w^T (R I R^T) w, from ws.w and ws.vc
/// (computeBodyVelocities).
double kineticEnergyBySum(const Model& model, const Workspace& ws);

/// Sum over bodies of m v_c (P) and of R I R^T w + (c - x) x m v_c (L about the world point
/// x_world), from ws.w and ws.vc.
void momentumBySum(const Model& model, const Workspace& ws, const Vec3& x_world, Vec3& P, Vec3& L);

/// The base twist [v0; w0] (world) that makes the total momentum zero for joint rates qd, from
/// momentum summed over bodies (velocity propagation, not the composite-rigid-body code): the
/// 6x6 base map column by column, then the joint contribution. Runs forwardKinematics on ws.
Vec6 zeroMomentumTwistBySum(const Model& model, Workspace& ws, const BasePose& base,
                            const VecX& q, const VecX& qd);

/// The base pose after moving with constant world twist [v0; w0] for time dt (exact exponential
/// of the rotation; v0 is the velocity of the base origin).
BasePose integrateBase(const BasePose& base, const Vec6& twist, double dt);

/// World position of every body's centre of mass (after forwardKinematics).
std::vector<Vec3> comsWorld(const Model& model, const Workspace& ws);

}  // namespace rnsim::test
