#pragma once
/// \file free_floating_ode.hpp
/// The torque-level closed-loop simulation of a planned motion as one ODE (no integrator types
/// here; experiments/simulate.cpp adapts it). The full second-order free-floating dynamics
/// (dynamics.hpp), driven by joint torques
///   tau = tau_ff(t) + kp (theta_r - theta) + kd (theta_r' - theta')
/// with tau_ff the free-floating inverse dynamics of the reference (theta_r, theta_r', theta_r'')
/// at zero momentum (the plan's own base motion), and optional joint-space PD tracking.
///
/// State y = [r0 (3), q0 (4: w x y z), theta (N), v0 (3), w0 (3), theta' (N), x_ref] (13 + 2N
/// + reference states):
///   r0' = v0,   q0' = 1/2 (0, w0) (x) q0 - gamma (|q0|^2 - 1) q0   (w0 in world axes)
///   theta'' and [v0'; w0'] from forwardDynamicsAba with tau (the articulated-body algorithm).
/// The gamma term keeps the quaternion on the unit sphere for integrators without projection
/// (it vanishes when |q0| = 1); with CVODE BDF the projection is used instead.
///
/// DAE form (for IDA, experiments/simulate.cpp): the same rows y' - f(t, y) = 0 for every component
/// but the base twist, whose six rows are the momentum constraint [P; L_O](y) - h0 = 0
/// (momentumResidual) instead of the base's equations of motion. The base twist is then an
/// algebraic variable (the constraint is solvable for it: dh/dnu_b = T Hb, Hb positive definite),
/// so the system is semi-explicit of index 1, and momentum conservation holds at every step to the
/// Newton iteration's accuracy rather than through the integration of the base acceleration.
#include "engine/dynamics.hpp"
#include "engine/reactionless_ode.hpp"
#include "engine/trajectory.hpp"
#include "engine/workspace.hpp"

namespace rnsim {

/// Where the reference joint motion (theta_r, theta_r', theta_r'') comes from. A reference may
/// carry ODE states x of its own, appended to the simulation state and integrated with it
/// (x' = theta_r'), so that the reference is as smooth and accurate as the integration.
class JointReference {
 public:
  virtual ~JointReference() = default;
  /// Extra states (0, or N when the reference integrates its own joint angles).
  virtual int numStates() const { return 0; }
  /// The reference at t, given its states x (numStates() values). Allocates nothing.
  virtual void evaluate(double t, const double* x, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd,
                        Eigen::Ref<VecX> qdd) = 0;
};

/// Samples (t, theta, theta', theta'') joined by quintic Hermite pieces: C2, so the jerk has a
/// kink at every sample, which multistep integrators at tight tolerances pay for.
class SampledReference : public JointReference {
 public:
  explicit SampledReference(JointTrajectory trajectory) : traj_(std::move(trajectory)) {}
  void evaluate(double t, const double*, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd,
                Eigen::Ref<VecX> qdd) override {
    traj_.evaluate(t, q, qd, qdd);
  }

 private:
  JointTrajectory traj_;
};

/// The planner's own reactionless ODE integrated alongside the simulation: theta_r' is the RNS
/// law of the current segment and theta_r'' its exact derivative (ReactionlessOde::
/// jointAcceleration), smooth within each segment.
class PlannerReference : public JointReference {
 public:
  PlannerReference(const Model& model, const ReactionlessOptions& options)
      : ode_(model, options), y_(VecX::Zero(7 + model.njoints)) {
    y_[3] = 1.0;
  }
  int numStates() const override { return static_cast<int>(y_.size()) - 7; }
  /// Starts segment k: zeta' drives theta_start -> goal over [t_start, t_start + tf].
  void setSegment(double t_start, double tf, const Eigen::Ref<const VecX>& theta_start,
                  const Eigen::Ref<const VecX>& goal) {
    ode_.setSegment(t_start, tf, theta_start, goal);
  }
  /// Starts a shooting plan's segment: its polynomial drive (ReactionlessOde::setSegmentModes).
  void setSegmentModes(double t_start, double tf, const Eigen::Ref<const MatX>& coefficients,
                       const Eigen::Ref<const VecX>& goal) {
    ode_.setSegmentModes(t_start, tf, coefficients, goal);
  }
  /// Starts a plan's straight-line Cartesian segment (ReactionlessOde::setSegmentLine) toward
  /// targets, whose start is the segment's.
  void setSegmentLine(double t_start, double tf, const std::vector<LineTarget>& targets, const LineOptions& options) {
    ode_.setLineTargets(targets);
    ode_.setSegmentLine(t_start, tf, options);
  }
  void evaluate(double t, const double* x, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd,
                Eigen::Ref<VecX> qdd) override {
    y_.tail(numStates()) = Eigen::Map<const VecX>(x, numStates());
    ode_.jointAcceleration(t, y_.data(), qdd, &qd);
    q = y_.tail(numStates());
  }

 private:
  ReactionlessOde ode_;
  VecX y_;  // [r0, q0, theta]: the base part is unused by the joint law
};

struct TrackingOptions {
  double kp = 0.0;              ///< N m / rad
  double kd = 0.0;              ///< N m s / rad
  bool feedforward = true;      ///< add tau_ff
  double quaternion_gain = 1.0; ///< gamma, 1/s (0 when the integrator projects)
};

/// Outputs derived from a state (world axes).
struct FreeFloatingSample {
  VecX joint_torque;            ///< (N)
  VecX tracking_error;          ///< theta_r - theta (N)
  Vec3 linear_momentum = Vec3::Zero();   ///< kg m/s
  Vec3 angular_momentum = Vec3::Zero();  ///< about the system CoM, kg m^2/s
  double kinetic_energy = 0.0;           ///< J
  Mat3X end_effector_position;           ///< (3 x E)
  Mat4X end_effector_orientation;        ///< (4 x E), unit quaternion (w, x, y, z), w >= 0
};

class FreeFloatingOde {
 public:
  FreeFloatingOde(const Model& model, JointReference& reference, const TrackingOptions& o);

  /// 13 + 2N, plus the reference's own states (at the end of y).
  int size() const { return 13 + 2 * model_.njoints + ref_.numStates(); }
  const Model& model() const { return model_; }
  TrackingOptions& options() { return options_; }

  /// y' = f(t, y). Allocates nothing.
  void rates(double t, const double* y, double* ydot);

  /// The Jacobian J = df/dy of rates() at (t, y), column-major size() x size() (J(i, j) at
  /// J[j * size() + i]), written in full. Exact blocks: the kinematic rows (r0' = v0, q0' from w0
  /// and q0, theta' = theta_dot) and the zero columns of r0 (the dynamics are translation
  /// invariant). The rows of nu' = [v0'; w0'; theta''] by differences of the dynamics alone: the
  /// torques are evaluated once and shifted exactly by -+kp h in the theta columns, whose base
  /// pose and joint columns run forward kinematics + ABA twice (central differences); the base
  /// twist and joint rate columns run ABA once on the velocity-dependent part (forward
  /// differences of ABA(nu + h e_j, torque -kd h e_j) - ABA(nu, 0), the configuration kept).
  /// A joint's columns redo only its arm (the base's child subtree that holds it:
  /// forwardKinematicsSubtree, forwardDynamicsAbaSubtree) on the factors at y, the same nu' as in
  /// full: O(arm) 6 x 6 algebra per column instead of O(N).
  /// Only the reference-state columns evaluate the reference and the feedforward again (forward
  /// differences of the torques, mapped by M^-1 on the ABA's factors: solveAbaInertia), which
  /// also gives the reference's own rows. Increments
  /// eps^(1/3) max(|y_j|, 1) (central), sqrt(eps) max(|y_j|, 1) (forward). Allocates nothing.
  void jacobian(double t, const double* y, double* J);
  /// Factors the Newton matrix M = I - gamma J of an implicit integrator (dense, column-major
  /// size() x size()), J as jacobian() writes it: its kinematic rows K = [r0, q0, theta] are
  /// identity but for q0's 4 x 4 block and couple only to v0, w0 and theta_dot; the reference's
  /// rows X couple to X alone. So z_X comes from the LU of M_XX (R x R, R the reference's states),
  /// z_K = M_KK^-1 (b_K - M_KD z_D), and z_D from the LU of the (6 + N) Schur complement
  /// M_DD - M_DK M_KK^-1 M_KD, formed in O(N^2): two LUs of about N instead of one of 13 + 3N
  /// (27x fewer flops at 224 joints). Allocates nothing.
  void factorNewtonMatrix(const double* M);
  /// Solves M z = b in place with the last factorNewtonMatrix(M) (M must be unchanged since).
  void solveNewtonMatrix(double* b);

  /// The residual of the DAE form (IDA): r = y' - f(t, y) but for the base-twist rows
  /// (7+N .. 12+N), which are momentumResidual(y). Allocates nothing.
  void daeResidual(double t, const double* y, const double* yp, double* r);
  /// IDA's Newton matrix dF/dy + cj dF/dy' of daeResidual at (t, y), column-major size() x size(),
  /// written in full: cj I - jacobian() in the differential rows; the momentum rows d h / dy
  /// exact in every column: T Hb, T Hbm in the base twist and joint rate columns (h is linear in
  /// the velocities), and in closed form in the r0, q0 and theta columns (moving joint j turns its
  /// subtree: S_j x* h_sub - I_sub (S_j x V_parent), h_sub and I_sub the subtree's momentum and
  /// composite inertia; the base orientation likewise for the whole system), O(N) in all.
  /// Allocates nothing.
  void daeJacobian(double t, const double* y, double cj, double* J);

  /// Dynamics evaluations (forwardDynamicsAba) made by jacobian() so far.
  long jacobianDynamicsCalls() const { return jac_aba_calls_; }

  /// The joint torques at (t, y) and the tracking error (N each). Allocates nothing.
  void torques(double t, const double* y, Eigen::Ref<VecX> tau, Eigen::Ref<VecX> error);

  /// Projection onto the momentum manifold [P; L] = h0 (the initial momentum; free-floating
  /// dynamics conserve it exactly): corrects only the base twist, d nu_b = -Hb^{-1} (h(y) - h0),
  /// and applies the same (oblique) projection to the error vector err when given (CVODE's
  /// projection interface). Writes the base-twist rows of corr (indices 7+N .. 12+N).
  void projectMomentum(const double* y, double* corr, double* err);
  /// Sets h0 from state y.
  void setMomentumReference(const double* y);
  /// The momentum constraint of the DAE form (IDA): r = [P; L_O](y) - h0 (6), momentum about the
  /// world origin, zero along every exact motion. Allocates nothing.
  void momentumResidual(const double* y, double* r);

  FreeFloatingSample makeSample() const;
  void evaluate(double t, const double* y, FreeFloatingSample& sample);

 private:
  const Model& model_;
  JointReference& ref_;
  TrackingOptions options_;
  Workspace ws_, ws_ref_;
  DynamicsWorkspace dws_, dws_ref_;
  VecX qr_, qdr_, qddr_, tau_, err_;
  // jacobian(): the state perturbed, the torques, reference rates and nu' at y, and scratch
  VecX jy_, jtau0_, jtau_, jqdr0_, jnu0_, jerr_;
  VecX dae_f_;  // daeResidual(): f(t, y)
  long jac_aba_calls_ = 0;
  // factorNewtonMatrix(): M, q0's block inverse, M_KK^-1 M_KD's blocks (r0 x v0, q0 x w0, the
  // diagonal of theta x theta_dot), the LUs of the Schur complement and of M_XX, scratch
  const double* newton_M_ = nullptr;
  Eigen::Matrix4d newton_Aq_inv_ = Eigen::Matrix4d::Identity();
  Eigen::Matrix3d newton_Tr_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 4, 3> newton_Tq_ = Eigen::Matrix<double, 4, 3>::Zero();
  VecX newton_Tth_;
  MatX newton_S_, newton_X_;
  Eigen::PartialPivLU<MatX> newton_S_lu_, newton_X_lu_;
  VecX newton_zX_, newton_rD_, newton_cK_;
  // per joint: the bodies [first, last) of its arm (the child subtree of the base that holds it)
  std::vector<int> arm_first_, arm_last_;
  // daeJacobian(): per body, its spatial velocity and its subtree's sum of F_k theta_dot_k
  std::vector<Vec6> mom_V_, mom_G_;
  Vec6 h0_ = Vec6::Zero();
  Eigen::LDLT<Mat6> Hb_ldlt_;
  // momentum [P; L_o] of state y (world), with ws_ left at y's configuration
  Vec6 momentumOf(const double* y);
};

}  // namespace rnsim
