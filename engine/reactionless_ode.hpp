#pragma once
/// \file reactionless_ode.hpp
/// The reactionless planner as one ODE (no integrator types here; the planner,
/// planning/planner.hpp, adapts it to an integrator).
///
/// State y = [r0 (3), q0 (4: w x y z), theta (N)]: base-frame origin in world (m), base attitude
/// (unit quaternion, base to world), joint positions. Right-hand side, per segment k with start
/// time t_k, length tf, start angles theta_k and goal theta_goal:
///   s      = (t - t_k) / tf
///   zeta'  = (theta_goal - theta_k - k b rho(theta)) 30 s^2 (1 - s)^2 / tf  (paper's quartic profile)
///   theta' = (I - A^+ A) zeta'                                          (rns.hpp)
///   [v0; w0]_B = -Hb^{-1} Hbm theta'      (zero total momentum, in base axes)
///   r0' = R(q0) v0_B,   q0' = 1/2 q0 (x) (0, w0_B) - gamma (|q0|^2 - 1) q0
/// The term k b rho(theta) (0 unless limit_gain k > 0) keeps joints away from their position
/// limits inside the null space: it is the gradient of the limit potential
/// U = sum_j k b_j^2 rho_j^2 / 2 with rho_j = sign(theta_j - c_j) max(0, |theta_j - c_j| - a_j) / b_j,
/// c_j the middle of joint j's range, b_j = limit_band times its half-range and a_j the half-range
/// minus b_j: rho_j is 0 in the middle of the range and reaches +-1 at a limit. Projected with
/// zeta' (gradient projection), it cannot disturb the base; being a function of theta times the
/// same profile, the path still does not depend on tf. Joints without both limits have none.
/// Kinematics are evaluated with the base at the origin in base axes, so the joint equations do
/// not depend on the base pose and the base pose is a pure quadrature. The last term keeps the
/// quaternion on the unit sphere for integrators without projection (it vanishes when |q0| = 1,
/// so it does not change the exact solution); with CVODE BDF the projection onto |q0| = 1 is
/// used instead (gamma = 0).
///
/// Root functions (events), sign changes located by the integrator:
///   g0 = t - (t_k + tf)                                  end of segment
///   g1 = max_j |theta_j - theta_goal_j| - goal_tol        goal reached (1 with setSegmentModes)
///   g2 = min_blocks sigma_min/sigma_max - singular_stop   algorithmic singularity
///   g3 = min_j min(theta_j - lower_j, upper_j - theta_j)  joint limit crossed
#include <vector>

#include <Eigen/Eigenvalues>

#include "engine/dynamics.hpp"
#include "engine/rns.hpp"
#include "engine/workspace.hpp"

namespace rnsim {

struct ReactionlessOptions {
  RnsOptions rns;
  double goal_tol = 1e-6;         ///< rad (m), max-abs over joints
  double singular_stop = 1e-7;    ///< stop when sigma_min / sigma_max falls below (0: no event)
  double quaternion_gain = 1.0;   ///< gamma, 1/s (0 when the integrator projects)
  double limit_gain = 0.0;        ///< k of the limit-avoiding term (0: off, the paper's method)
  double limit_band = 0.2;        ///< b_j / half-range: the outer fraction of each side that repels
};

/// Outputs derived from a state, in world axes (the layout of trajectory samples).
struct ReactionlessSample {
  VecX joint_velocity;            ///< (N)
  VecX joint_acceleration;        ///< (N), see ReactionlessOde::jointAcceleration
  Vec3 base_linear_velocity;      ///< of the base origin, world, m/s
  Vec3 base_angular_velocity;     ///< world, rad/s
  Vec3 linear_momentum;           ///< world, kg m/s
  Vec3 angular_momentum;          ///< about the system CoM, world, kg m^2/s
  Mat3X end_effector_position;    ///< world, m (3 x E)
  Mat4X end_effector_orientation; ///< world, unit quaternion (w, x, y, z), w >= 0 (4 x E)
  double sigma_ratio = 1.0;       ///< min over blocks of sigma_min / sigma_max
  /// the smallest singular value of J P (ReactionlessOde::setLineTargets' end effectors; 0 without
  /// line targets): near 0, the straight line asks for a motion the null space cannot give
  double line_sigma_min = 0.0;
  VecX joint_torque;              ///< (N) the free-floating inverse dynamics of the motion, N m or N
};

/// One end effector of a straight-line Cartesian segment (ReactionlessOde::setSegmentLine), in
/// base axes with the base at the origin (the frame of the joint law). x is the frame's origin p,
/// or p - g (g the system's centre of mass) with com_relative (world goals: the centre of mass
/// stays put, so p - g is fixed to the world up to the base's constant attitude).
struct LineTarget {
  int frame = -1;                  ///< Model::frames index
  bool com_relative = false;
  Vec3 start = Vec3::Zero();       ///< x at the segment's start
  Vec3 goal = Vec3::Zero();        ///< x at its end
  bool has_orientation = false;
  Mat3 R_start = Mat3::Identity();  ///< the frame's rotation at the start (frame to base)
  Mat3 R_goal = Mat3::Identity();
  /// phi, the shortest rotation from R_start to R_goal (R_goal = exp([phi]) R_start, |phi| <= pi)
  Vec3 rotation = Vec3::Zero();
};

/// The straight-line law's constants (ReactionlessOde::setSegmentLine).
struct LineOptions {
  double gain = 10.0;     ///< k of the pull toward the line, per unit of the line's progress G(s)
  double damping = 1e-2;  ///< d: sigma_min(J P) below which the solve is damped, lambda^2 = (d^2 - sigma_min^2)^2 / d^2
  double ee_tol = 1e-6;   ///< the goal event: every end effector within it (m, rad)
};

/// how far beyond a position limit (relative, at least 1 rad or m times this) the joint-limit event
/// fires: a joint that starts on its limit then still arms it (engine/reactionless_ode.cpp roots)
constexpr double kLimitEventSlack = 1e-12;

class ReactionlessOde {
 public:
  static constexpr int kNumRoots = 4;
  enum Root { SegmentEnd = 0, GoalReached = 1, Singular = 2, JointLimit = 3 };

  ReactionlessOde(const Model& model, const ReactionlessOptions& options);

  int size() const { return 7 + model_.njoints; }
  const Model& model() const { return model_; }
  /// The options it was built with (fixed: the projection's workspace is laid out for them).
  const ReactionlessOptions& options() const { return options_; }

  /// Starts segment k: zeta' drives theta_start -> goal over [t_start, t_start + tf].
  void setSegment(double t_start, double tf, const Eigen::Ref<const VecX>& theta_start,
                  const Eigen::Ref<const VecX>& goal);
  /// Starts a segment whose drive is a polynomial in the profile variable s = (t - t_start) / tf
  /// (the shooting method, planning/shooting.hpp): with C = coefficients (N x (K+1)),
  ///   zeta' = 30 s^2 (1 - s)^2 / tf (sum_{k=0..K} C.col(k) P_k(2s - 1) - k b rho(theta)),
  /// P_k the Legendre polynomials. K = 0 with C = goal - start is setSegment's drive. The goal
  /// (for the goal event) is `goal`; the path still does not depend on tf. setSegment goes back to
  /// the constant drive.
  void setSegmentModes(double t_start, double tf, const Eigen::Ref<const MatX>& coefficients,
                       const Eigen::Ref<const VecX>& goal);
  /// The drive's constant mode that holds theta still: k b rho(theta), the limit term at theta in
  /// the independent coordinates (zero without limit_gain). With C.col(0) = it and the other modes
  /// zero, zeta' is zero at theta (to rounding), so the segment stays there.
  void holdingDrive(const Eigen::Ref<const VecX>& theta, Eigen::Ref<VecX> out) const;
  /// The end effectors of Cartesian goals, for line_sigma_min of every sample (the targets' start
  /// and goal are used only by setSegmentLine's segments); empty: none. At most kMaxLineRows rows
  /// (3 per position, 3 per orientation), else InputError.
  void setLineTargets(const std::vector<LineTarget>& targets);
  static constexpr int kMaxLineRows = 24;
  /// Starts a straight-line Cartesian segment over [t_start, t_start + tf] toward the targets of
  /// setLineTargets (docs/shooting.md "Cartesian goals"): reactionless resolved rates
  ///   theta' = P (J P)^+ v,   v = g(s) / tf [(x* - x_0) + k (x_line(s) - x(theta))],
  ///   x_line(s) = x_0 + G(s) (x* - x_0),  g = 30 s^2 (1 - s)^2,  G = 10 s^3 - 15 s^4 + 6 s^5,
  /// per orientation the shortest rotation, omega = g(s) / tf [phi + k rotvec(R_line R^T)],
  /// R_line = exp(G(s) [phi]) R_start; J the end effectors' Jacobian (base at rest; less the centre
  /// of mass's for com_relative), P the projection, (J P)^+ by damped least squares where
  /// sigma_min(J P) < damping d (lambda^2 = (d^2 - sigma_min^2)^2 / d^2: C^1 where it switches on,
  /// so theta'' is continuous there). The pull toward the line is
  /// scaled by the profile: the rates vanish at both ends, and the error off the line decays as
  /// exp(-k G(s)). The goal root is the largest end-effector error less ee_tol. setSegment and
  /// setSegmentModes end it. The path does not depend on tf.
  void setSegmentLine(double t_start, double tf, const LineOptions& options);
  bool lineSegment() const { return line_active_; }
  /// max over the line targets of |x - x*| (m) and the angle of R R*^T (rad) at theta.
  double lineError(const Eigen::Ref<const VecX>& theta);
  double segmentEnd() const { return t_start_ + tf_; }
  double segmentLength() const { return tf_; }
  /// The Legendre polynomial P_k(x) (the three-term recurrence the drive uses).
  static double legendre(int k, double x);

  /// The desired rates zeta'(t, theta) of the current segment (N).
  void desiredRates(double t, const Eigen::Ref<const VecX>& theta, Eigen::Ref<VecX> zeta_dot) const;

  /// theta' = P(theta) zeta' for a given zeta' (N): the projection rates() applies to the
  /// desired rates, which is linear in zeta' (damped or not). Allocates nothing.
  RnsReport project(const Eigen::Ref<const VecX>& theta, const Eigen::Ref<const VecX>& zeta_dot,
                    Eigen::Ref<VecX> theta_dot);

  /// y' = f(t, y). Allocates nothing. Returns the projection report.
  RnsReport rates(double t, const double* y, double* ydot);

  /// Joint accelerations theta'' = d/dt theta'(t, theta(t)) along the solution at (t, y): the
  /// derivative of what rates() integrates, per block, with Adot the derivative of the coupling
  /// along theta' (computeCouplingRate, analytic):
  ///   exact projection P = I - A^+ A:  theta'' = P zeta'' - A^+ Adot theta' - P Adot^T A^+T zeta'
  ///   damped (M = A A^T + lambda^2 I, x = M^-1 A zeta', lambda^2 = (tau s_max)^2 - s_min^2, s_min
  ///   the generic_rank-th singular value; generic rank 1: lambda^2 = (tau sigma_scale)^2 - s_1^2):
  ///     theta'' = zeta'' - A^T M^-1 A zeta'' - Adot^T x
  ///               - A^T M^-1 (Adot zeta' - Adot A^T x - A Adot^T x - (lambda^2)' x)
  ///     with s_k' = v_k^T Adot u_k for the singular triplets (s_k, v_k, u_k) of A;
  ///   coupling of rank 0 (theta' = zeta'): theta'' = zeta'';  frozen block (theta' = 0): 0.
  /// theta' is continuous where a block crosses the damping threshold, theta'' is not: lambda^2
  /// has a kink there (zero on one side, (tau s_max)^2 - s_min^2 on the other), and each side gets
  /// its own exact derivative, so feedforward torques step at such a crossing.
  /// Used for the feedforward torques of the torque-level simulation and for the plan's
  /// /trajectory/joint_acceleration.
  /// \param qd when given, also receives theta' at (t, y).
  void jointAcceleration(double t, const double* y, Eigen::Ref<VecX> qdd, Eigen::Ref<VecX>* qd = nullptr);

  /// d theta'/d theta (N x N) of the joint rates at (t, theta), analytic: column j is the
  /// derivative along the unit direction e_j, jointAcceleration's formulas with Adot = dA/dtheta_j
  /// (computeCouplingRate's along e_j, from the bodies of joint j's subtree alone), theta' and
  /// zeta' at (t, theta), and zeta'' replaced by
  /// d zeta'/d theta_j (the limit term's -k g where joint j is in its band, at its leader times
  /// the multiplier for a follower; 0 without limit_gain): per block exact, damped (with the
  /// damping's own derivative), rank 0 (d zeta') or frozen (0); still joints 0, followers their
  /// leader's times the multiplier; RnsMode::None d zeta' alone. The shooting's sensitivity
  /// right-hand side (planning/shooting_problem.hpp). With P (N x N), also the projection
  /// theta' = P zeta' itself from the same factorisation (what project() applies: (I - Q Q^T) per
  /// sweep, damped, identity, 0; followers' rows their leader's times the multiplier, still rows
  /// and followers' columns 0). Allocates nothing.
  void ratesJacobian(double t, const Eigen::Ref<const VecX>& theta, Eigen::Ref<MatX> J, MatX* P = nullptr);

  /// The root functions g (kNumRoots) at (t, y). With bounded, g[Singular] is instead
  /// couplingSigmaRatioBound - singular_stop where that bound exceeds 2 singular_stop (no
  /// eigenvalues): positive, as the exact value is there, but not equal to it. Returns whether g
  /// is exact. (An integrator's root search uses a value only where it is compared with one of the
  /// other sign, so a run whose singular root stays positive is the same with either: runPlan
  /// takes the bounded roots, and runs again with exact ones where a bound was used and the
  /// singular root was <= 0 somewhere.)
  bool roots(double t, const double* y, double* g, bool bounded = false);

  /// World-frame outputs at (t, y) (allocates nothing once sample is sized by makeSample()).
  void evaluate(double t, const double* y, ReactionlessSample& sample);
  /// Only the outputs of the rates at (t, y): joint_velocity, base_linear_velocity,
  /// base_angular_velocity, linear_momentum and angular_momentum, bit for bit as evaluate() gives
  /// them; the other members of sample are left as they are. About a third of evaluate()'s cost
  /// (no joint accelerations, inverse dynamics, end effectors or singular values).
  void evaluateRates(double t, const double* y, ReactionlessSample& sample);
  ReactionlessSample makeSample() const;

  /// The smallest and largest singular values of J P at theta (setLineTargets' end effectors), by
  /// an SVD (accurate to rounding relative to the largest; allocates: not for the hot path).
  void lineSingularValues(const Eigen::Ref<const VecX>& theta, double& sigma_min, double& sigma_max);
  /// sigma_min(J P) and whether it was damped at the last line-segment rates (jointRates).
  double lastLineSigmaMin() const { return line_sigma_min_; }
  bool lastLineDamped() const { return line_damped_; }

  /// Base attitude (rotation angle from the attitude of q_ref, rad).
  static double attitudeDeviation(const Vec4& q, const Vec4& q_ref);

 private:
  void jointRates(double t, const Eigen::Ref<const VecX>& theta);  // fills ws_, theta_dot_, twist_b_
  // the line law's rates at (s, theta) into out, with sigma_min(J P); fills ws_ and rws_ at theta,
  // and leaves y = (B B^T + lambda^2 I)^-1 v in line_v_ and w = B^T y in line_tmp_ (B = J P)
  void lineRates(double s, const Eigen::Ref<const VecX>& theta, Eigen::Ref<VecX> out);
  // the profile g(s) = 30 s^2 (1 - s)^2, dg/ds and G(s) = 10 s^3 - 15 s^4 + 6 s^5 (0, 0 and 0 or 1
  // outside [0, 1])
  static void lineProfile(double s, double& g, double& gs, double& G);
  // J (rows x N), x_line - x (as v's rows: positions, rotation vectors) into line_pull_ and v into
  // line_v_ at theta for profile values g, G (kinematicsAt theta done)
  void lineVelocity(double g, double G, const Eigen::Ref<const VecX>& theta);
  // v' = d/dt v along theta' = qd into line_vdot_ (lineVelocity's J and pull at theta)
  void lineVelocityRate(double g, double gs, const Eigen::Ref<const VecX>& qd);
  // sigma_min(J P) at theta for the samples (kinematics and projection factored)
  double lineSigmaMinAt(const Eigen::Ref<const VecX>& theta);
  // theta'' of a line segment at (t, theta), analytic: d/dt of P (J P)^+ v along the solution
  // (jointRates at (t, theta) done)
  void lineAcceleration(double t, const Eigen::Ref<const VecX>& theta, Eigen::Ref<VecX> qdd);
  // the damped blocks' D of P_b = I - Q D Q^T at the last projection (lineProjectRows, lineProject)
  void lineProjectionFactors();
  // B = J P into line_JP_ from line_J_ and the projection's factors, without forming P
  void lineProjectRows();
  // P w into out from the projection's factors (w: N)
  void lineProject(const Eigen::Ref<const VecX>& w, Eigen::Ref<VecX> out);
  // P' (N x N), the rate of the projection projectorMatrix gives, along theta' (computeCouplingRate
  // along theta' done; line_P_ = P): per block column c the derivative of P zeta' at zeta' = e_c,
  // zeta'' = 0 (exactAcceleration, dampedAcceleration); frozen and rank-0 blocks and RnsMode::None 0
  void projectorRate(Eigen::Ref<MatX> Pdot);
  using LineMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxLineRows, kMaxLineRows>;
  using LineVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxLineRows, 1>;
  std::vector<LineTarget> line_;
  LineOptions line_options_;
  bool line_active_ = false, line_damped_ = false;
  int line_rows_ = 0;
  double line_sigma_min_ = 0.0, line_sigma_max_ = 0.0;
  MatX line_J_, line_JP_, line_P_;  // rows x N, rows x N, N x N (sized by setLineTargets; P: lineAcceleration's)
  MatX line_Jb_;                    // N x rows: a block's rows of J, transposed, then of J P (lineProjectRows)
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>> line_block_D_;  // per block
  Mat6X line_frame_J_;
  LineMat line_gram_;
  LineVec line_v_, line_y_;
  Eigen::SelfAdjointEigenSolver<LineMat> line_eig_;
  Eigen::SelfAdjointEigenSolver<Mat3> line_eig3_;  // three rows: the closed form
  LineMat line_V_;                                 // the Gram matrix's eigenvectors and eigenvalues
  LineVec line_ev_;
  VecX line_tmp_, line_plus_;
  // lineAcceleration's: J', P', and its vectors of the rows and of the joints
  double line_lambda2_ = 0.0;
  MatX line_Jdot_, line_Pdot_;
  LineVec line_pull_, line_vdot_, line_xd_, line_yv_, line_rhs_, line_u_;
  VecX line_w_, line_a_, line_b_, line_b2_, line_c_;
  // the rate outputs of a sample from jointRates' results at y (evaluate, evaluateRates); R(q0)
  Mat3 rateOutputs(const double* y, ReactionlessSample& sample) const;
  // forwardKinematics + computeCoupling at theta into ws_, unless ws_ holds them at a theta equal
  // to this one bit for bit (the same inputs give the same bits: the cache is exact). It pays
  // where several evaluations meet at one state: the shooting's projector columns after its
  // right-hand side (planning/shooting.cpp), a sample's outputs after its rates. Grid samples
  // interpolated inside a step (roots once per step) are new states and miss it.
  void kinematicsAt(const Eigen::Ref<const VecX>& theta);
  // theta'' of an exact block (see jointAcceleration), Adot its coupling rate's columns, zeta',
  // zeta'' and theta' gathered (zd, zdd, td); scratch: work columns 6 and 7
  void exactAcceleration(RnsWorkspace::Block& b, const Eigen::Ref<const Eigen::MatrixXd>& Ad,
                         const Eigen::Ref<const VecX>& zd, const Eigen::Ref<const VecX>& zdd,
                         const Eigen::Ref<const VecX>& td, Eigen::Ref<VecX> out);
  // theta'' of a damped block (see jointAcceleration), A and Adot its coupling columns
  void dampedAcceleration(RnsWorkspace::Block& b, const Eigen::Ref<const Eigen::MatrixXd>& A,
                          const Eigen::Ref<const Eigen::MatrixXd>& Ad, const Eigen::Ref<const VecX>& zd,
                          const Eigen::Ref<const VecX>& zdd, Eigen::Ref<VecX> out);

  const Model& model_;
  ReactionlessOptions options_;
  Workspace ws_;
  RnsWorkspace rws_;
  DynamicsWorkspace dws_;  // the sample's joint torques (evaluate)
  // scratch of jointAcceleration (no allocation in the simulation's right-hand side)
  VecX tmp1_, tmp2_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> rrt_;
  Eigen::LDLT<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>> rrt_ldlt_{6};
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> small1_, small2_, small3_;
  // the segment's drive theta_goal - theta_k - k b rho(theta) (zeta' = profile times drive) at
  // the last theta, and the limit term's data: centre c, inner half-width a, band b (b = 0: none)
  void drive(double s, const Eigen::Ref<const VecX>& theta, Eigen::Ref<VecX> out) const;
  // out -= k b rho(theta), the limit term in the independent coordinates (nothing without limit_gain)
  void subtractLimitTerm(const Eigen::Ref<const VecX>& theta, Eigen::Ref<VecX> out) const;
  // d/dt of the polynomial part of the drive at s (zero without modes)
  void driveRate(double s, Eigen::Ref<VecX> out) const;
  VecX zeta_dot_, theta_dot_, delta_, goal_, drive_, limit_centre_, limit_inner_, limit_band_;
  VecX drive_rate_;
  MatX coefficients_;  // setSegmentModes' C (N x modes_); modes_ = 0: the constant drive delta_
  int modes_ = 0;
  // ratesJacobian's per-block data of an exact projection: X = (R R^T)^-1 R (A^+ = Q X) and
  // w = A^+T zeta' (rank x rows and rows), and the bodies' inertias in world axes (R I R^T)
  struct JacobianBlock {
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> X;
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> w;
  };
  std::vector<JacobianBlock> jacobian_blocks_;
  std::vector<Mat3> inertia_world_;
  MatX jacobian_projector_;  // scratch of projectorMatrix: a block's P and up to six rows below it ((N + 6) x N)
  void projectorMatrix(Eigen::Ref<MatX> P);  // P of the projection jointRates has just factored
  VecX zdd_limit_;  // scratch of jointAcceleration: the followers' limit-term rates, at their leaders
  VecX kinematics_theta_;         // the theta of ws_'s kinematics and coupling (kinematicsAt)
  bool kinematics_valid_ = false;
  Vec6 twist_b_ = Vec6::Zero();
  RnsReport report_;
  double t_start_ = 0.0, tf_ = 1.0;
  bool any_limit_ = false;
};

}  // namespace rnsim
