#include "engine/free_floating_ode.hpp"

#include "engine/crba.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"

namespace rnsim {

FreeFloatingOde::FreeFloatingOde(const Model& model, JointReference& reference,
                                 const TrackingOptions& o)
    : model_(model),
      ref_(reference),
      options_(o),
      ws_(model),
      ws_ref_(model),
      dws_(model),
      dws_ref_(model),
      qr_(VecX::Zero(model.njoints)),
      qdr_(VecX::Zero(model.njoints)),
      qddr_(VecX::Zero(model.njoints)),
      tau_(VecX::Zero(model.njoints)),
      err_(VecX::Zero(model.njoints)) {}

void FreeFloatingOde::torques(double t, const double* y, Eigen::Ref<VecX> tau,
                              Eigen::Ref<VecX> error) {
  const int n = model_.njoints;
  Eigen::Map<const VecX> theta(y + 7, n), theta_dot(y + 13 + n, n);
  ref_.evaluate(t, y + 13 + 2 * n, qr_, qdr_, qddr_);
  tau.setZero();
  if (options_.feedforward) {
    // inverse dynamics of the reference with the base moving as the zero-momentum plan has it
    // (torques do not depend on the base pose: evaluated with the base at the origin)
    forwardKinematics(model_, ws_ref_, BasePose{}, qr_);
    computeCoupling(model_, ws_ref_);
    const Vec6 twist = zeroMomentumBaseTwist(model_, ws_ref_, qdr_);
    inverseDynamics(model_, ws_ref_, dws_ref_, twist, qdr_, qddr_);
    tau = dws_ref_.tau;
  }
  error = qr_ - theta;
  tau += options_.kp * error + options_.kd * (qdr_ - theta_dot);
}

void FreeFloatingOde::rates(double t, const double* y, double* ydot) {
  const int n = model_.njoints;
  torques(t, y, tau_, err_);
  const Eigen::Map<const Vec4> q(y + 3);
  const double qn2 = q.squaredNorm();
  BasePose base;
  base.position = Eigen::Map<const Vec3>(y);
  base.quaternion = q / std::sqrt(qn2);
  Eigen::Map<const VecX> theta(y + 7, n), theta_dot(y + 13 + n, n);
  Vec6 twist;
  twist << Eigen::Map<const Vec3>(y + 7 + n), Eigen::Map<const Vec3>(y + 10 + n);
  forwardKinematics(model_, ws_, base, theta);
  // articulated-body algorithm: O(N), faster than CRBA + Cholesky from 7 joints up and the same
  // nu' to 1e-12 (bench/bench_dynamics_scaling.cpp, tests/unit/dynamics_test.cpp)
  forwardDynamicsAba(model_, ws_, dws_, twist, theta_dot, tau_);
  // kinematic part: r0' = v0, q0' = 1/2 (0, w) (x) q0, theta' = theta_dot
  ydot[0] = twist[0];
  ydot[1] = twist[1];
  ydot[2] = twist[2];
  const Vec3 w = twist.tail<3>();
  Eigen::Map<Vec4> qd(ydot + 3);
  qd[0] = -0.5 * (w[0] * q[1] + w[1] * q[2] + w[2] * q[3]);
  qd[1] = 0.5 * (w[0] * q[0] + w[1] * q[3] - w[2] * q[2]);
  qd[2] = 0.5 * (w[1] * q[0] + w[2] * q[1] - w[0] * q[3]);
  qd[3] = 0.5 * (w[2] * q[0] + w[0] * q[2] - w[1] * q[1]);
  qd -= options_.quaternion_gain * (qn2 - 1.0) * q;
  Eigen::Map<VecX>(ydot + 7, n) = theta_dot;
  // dynamic part: [v0'; w0'; theta'']
  Eigen::Map<VecX>(ydot + 7 + n, 6 + n) = dws_.nu_dot;
  // the reference's own joint angles, when it carries them
  if (ref_.numStates() > 0) Eigen::Map<VecX>(ydot + 13 + 2 * n, n) = qdr_;
}

Vec6 FreeFloatingOde::momentumOf(const double* y) {
  const int n = model_.njoints;
  BasePose base;
  base.position = Eigen::Map<const Vec3>(y);
  base.quaternion = Eigen::Map<const Vec4>(y + 3).normalized();
  forwardKinematics(model_, ws_, base, Eigen::Map<const VecX>(y + 7, n));
  computeCoupling(model_, ws_);
  Vec6 twist;
  twist << Eigen::Map<const Vec3>(y + 7 + n), Eigen::Map<const Vec3>(y + 10 + n);
  Vec6 h = ws_.Hb * twist;
  h.noalias() += ws_.Hbm * Eigen::Map<const VecX>(y + 13 + n, n);
  // about a fixed world point (the world origin) so that h0 is a constant of the motion
  h.tail<3>() += ws_.r0.cross(h.head<3>());
  return h;
}

void FreeFloatingOde::setMomentumReference(const double* y) { h0_ = momentumOf(y); }

void FreeFloatingOde::momentumResidual(const double* y, double* r) {
  Eigen::Map<Vec6> out(r);
  out = momentumOf(y) - h0_;
}

void FreeFloatingOde::projectMomentum(const double* y, double* corr, double* err) {
  const int n = model_.njoints;
  const Vec6 dh = momentumOf(y) - h0_;
  // the constraint in [v0; w0] with L about the world origin: [P; L_O] = T (Hb nu_b + Hbm qd),
  // T = [[I, 0], [[r0]x, I]]; solve Hb d = T^{-1} dh for the base-twist correction
  Vec6 rhs = dh;
  rhs.tail<3>() -= ws_.r0.cross(dh.head<3>());
  Hb_ldlt_.compute(ws_.Hb);
  Eigen::Map<Vec6>(corr + 7 + n) = -Hb_ldlt_.solve(rhs);
  if (err) {
    // the linearised constraint (velocity part) applied to the error estimate
    Eigen::Map<Vec6> eb(err + 7 + n);
    Vec6 de = ws_.Hb * eb;
    de.noalias() += ws_.Hbm * Eigen::Map<const VecX>(err + 13 + n, n);
    eb -= Hb_ldlt_.solve(de);
  }
}

FreeFloatingSample FreeFloatingOde::makeSample() const {
  FreeFloatingSample s;
  s.joint_torque = VecX::Zero(model_.njoints);
  s.tracking_error = VecX::Zero(model_.njoints);
  s.end_effector_position = Mat3X::Zero(3, static_cast<int>(model_.end_effectors.size()));
  s.end_effector_orientation = Mat4X::Zero(4, static_cast<int>(model_.end_effectors.size()));
  return s;
}

void FreeFloatingOde::evaluate(double t, const double* y, FreeFloatingSample& s) {
  const int n = model_.njoints;
  torques(t, y, s.joint_torque, s.tracking_error);
  BasePose base;
  base.position = Eigen::Map<const Vec3>(y);
  base.quaternion = Eigen::Map<const Vec4>(y + 3).normalized();
  Eigen::Map<const VecX> theta(y + 7, n), theta_dot(y + 13 + n, n);
  Vec6 twist;
  twist << Eigen::Map<const Vec3>(y + 7 + n), Eigen::Map<const Vec3>(y + 10 + n);
  forwardKinematics(model_, ws_, base, theta);
  computeMassMatrix(model_, ws_);
  computeCoupling(model_, ws_);
  const Momentum h = computeMomentum(model_, ws_, twist, theta_dot);
  s.linear_momentum = h.P;
  s.angular_momentum = h.L_com;
  s.kinetic_energy = kineticEnergy(model_, ws_, twist, theta_dot);
  for (int e = 0; e < static_cast<int>(model_.end_effectors.size()); ++e) {
    const Pose pe = framePose(model_, ws_, model_.end_effectors[e]);
    s.end_effector_position.col(e) = pe.p;
    s.end_effector_orientation.col(e) = quaternionFromRotation(pe.R);
  }
}

}  // namespace rnsim
