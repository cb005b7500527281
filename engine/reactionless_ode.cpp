#include "engine/reactionless_ode.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/SVD>

#include "engine/error.hpp"
#include "engine/goal_error.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"

namespace rnsim {

ReactionlessOde::ReactionlessOde(const Model& model, const ReactionlessOptions& options)
    : model_(model),
      options_(options),
      ws_(model),
      rws_(model, options.rns),
      dws_(model),
      tmp1_(VecX::Zero(model.njoints)),
      tmp2_(VecX::Zero(model.njoints)),
      zeta_dot_(VecX::Zero(model.njoints)),
      theta_dot_(VecX::Zero(model.njoints)),
      delta_(VecX::Zero(model.njoints)),
      goal_(VecX::Zero(model.njoints)),
      drive_(VecX::Zero(model.njoints)),
      limit_centre_(VecX::Zero(model.njoints)),
      limit_inner_(VecX::Zero(model.njoints)),
      limit_band_(VecX::Zero(model.njoints)),
      drive_rate_(VecX::Zero(model.njoints)),
      jacobian_blocks_(rws_.blocks.size()),
      inertia_world_(static_cast<std::size_t>(model.nb), Mat3::Zero()),
      jacobian_projector_(MatX::Zero(model.njoints + 6, model.njoints)),
      zdd_limit_(VecX::Zero(model.njoints)),
      kinematics_theta_(VecX::Zero(model.njoints)) {
  line_block_D_.resize(rws_.blocks.size());
  if (!(options.limit_gain >= 0.0) || !std::isfinite(options.limit_gain))
    throw InputError("limit_gain: must be a finite number >= 0");
  if (!(options.limit_band > 0.0 && options.limit_band <= 1.0))
    throw InputError("limit_band: must be in (0, 1]");
  for (int j = 0; j < model.njoints; ++j) {
    const double lo = model.lower[j], hi = model.upper[j];
    if (std::isfinite(lo) || std::isfinite(hi)) any_limit_ = true;
    if (options.limit_gain > 0.0 && std::isfinite(lo) && std::isfinite(hi) && hi > lo) {
      const double half = 0.5 * (hi - lo);
      limit_centre_[j] = 0.5 * (lo + hi);
      limit_band_[j] = options.limit_band * half;
      limit_inner_[j] = half - limit_band_[j];
    }
  }
}

namespace {
// Legendre polynomials at x: P_0 = 1, P_1 = x, (k+1) P_{k+1} = (2k+1) x P_k - k P_{k-1}, and their
// derivatives P'_{k+1} = P'_{k-1} + (2k+1) P_k; f(k, P_k, P'_k) for k = 0..K
template <class F>
void forEachLegendre(int K, double x, F f) {
  double p_prev = 0.0, p = 1.0, d_prev = 0.0, d = 0.0;
  for (int k = 0; k <= K; ++k) {
    f(k, p, d);
    const double p_next = ((2.0 * k + 1.0) * x * p - k * p_prev) / (k + 1.0);
    const double d_next = d_prev + (2.0 * k + 1.0) * p;
    p_prev = p;
    p = p_next;
    d_prev = d;
    d = d_next;
  }
}
}  // namespace

double ReactionlessOde::legendre(int k, double x) {
  double v = 0.0;
  forEachLegendre(k, x, [&](int i, double p, double) {
    if (i == k) v = p;
  });
  return v;
}

void ReactionlessOde::drive(double s, const Eigen::Ref<const VecX>& theta, Eigen::Ref<VecX> out) const {
  if (modes_ == 0) {
    out = delta_;
  } else {
    out.setZero();
    forEachLegendre(modes_ - 1, 2.0 * s - 1.0, [&](int k, double p, double) { out += p * coefficients_.col(k); });
  }
  subtractLimitTerm(theta, out);
}

void ReactionlessOde::holdingDrive(const Eigen::Ref<const VecX>& theta, Eigen::Ref<VecX> out) const {
  RNSIM_CHECK_SIZE(theta.size(), model_.njoints, "joint angles");
  out.setZero();
  subtractLimitTerm(theta, out);
  out = -out;
}

void ReactionlessOde::subtractLimitTerm(const Eigen::Ref<const VecX>& theta, Eigen::Ref<VecX> out) const {
  if (!(options_.limit_gain > 0.0)) return;
  // the gradient in the independent coordinates, T^T grad U: a follower's term goes to its
  // leader, times the multiplier (its own entry is not used: its rate follows the leader's)
  for (int j = 0; j < model_.njoints; ++j) {
    const double b = limit_band_[j];
    if (b == 0.0) continue;
    const double x = theta[j] - limit_centre_[j];
    const double excess = std::abs(x) - limit_inner_[j];
    if (!(excess > 0.0)) continue;
    const double term = options_.limit_gain * std::copysign(excess, x);  // k b rho_j
    const int l = model_.mimic_leader[j];
    if (l < 0)
      out[j] -= term;
    else
      out[l] -= model_.mimic_multiplier[j] * term;
  }
}

void ReactionlessOde::setSegment(double t_start, double tf, const Eigen::Ref<const VecX>& start,
                                 const Eigen::Ref<const VecX>& goal) {
  RNSIM_CHECK_SIZE(start.size(), model_.njoints, "segment start angles");
  RNSIM_CHECK_SIZE(goal.size(), model_.njoints, "goal angles");
  if (!(tf > 0.0)) throw InputError("tf: must be > 0");
  t_start_ = t_start;
  tf_ = tf;
  delta_ = goal - start;
  goal_ = goal;
  modes_ = 0;
  line_active_ = false;
}

void ReactionlessOde::setSegmentModes(double t_start, double tf, const Eigen::Ref<const MatX>& coefficients,
                                      const Eigen::Ref<const VecX>& goal) {
  RNSIM_CHECK_SIZE(coefficients.rows(), model_.njoints, "segment coefficients (rows)");
  RNSIM_CHECK_SIZE(goal.size(), model_.njoints, "goal angles");
  if (coefficients.cols() < 1) throw InputError("segment coefficients: at least one mode");
  if (!(tf > 0.0)) throw InputError("tf: must be > 0");
  if (!coefficients.allFinite()) throw InputError("segment coefficients: must be finite");
  t_start_ = t_start;
  tf_ = tf;
  goal_ = goal;
  coefficients_ = coefficients;
  modes_ = static_cast<int>(coefficients.cols());
  line_active_ = false;
}

void ReactionlessOde::setLineTargets(const std::vector<LineTarget>& targets) {
  int rows = 0;
  for (const LineTarget& t : targets) {
    if (t.frame < 0 || t.frame >= static_cast<int>(model_.frames.size()))
      throw InputError("line target: frame index " + std::to_string(t.frame) + " is not a frame of " + model_.source);
    rows += t.has_orientation ? 6 : 3;
  }
  if (rows > kMaxLineRows)
    throw InputError("ee_goal: " + std::to_string(rows) + " Cartesian rows (3 per position, 3 per orientation); the "
                     "straight-line law takes at most " + std::to_string(kMaxLineRows) +
                     " (cartesian_path free has no such bound)");
  const int n = model_.njoints;
  line_ = targets;
  line_rows_ = rows;
  line_active_ = false;
  line_J_.setZero(rows, n);
  line_JP_.setZero(rows, n);
  line_Jb_.setZero(n, rows);
  line_P_.setZero(n, n);
  line_frame_J_.setZero(6, model_.nv());
  line_gram_.setZero(rows, rows);
  line_V_.setZero(rows, rows);
  line_ev_.setZero(rows);
  line_v_.setZero(rows);
  line_y_.setZero(rows);
  line_tmp_.setZero(n);
  line_plus_.setZero(n);
  line_Jdot_.setZero(rows, n);
  line_Pdot_.setZero(n, n);
  for (LineVec* v : {&line_pull_, &line_vdot_, &line_xd_, &line_yv_, &line_rhs_, &line_u_}) v->setZero(rows);
  for (VecX* v : {&line_w_, &line_a_, &line_b_, &line_b2_, &line_c_}) v->setZero(n);
}

void ReactionlessOde::setSegmentLine(double t_start, double tf, const LineOptions& options) {
  if (line_rows_ == 0) throw InputError("setSegmentLine: no line targets (setLineTargets)");
  if (!(tf > 0.0)) throw InputError("tf: must be > 0");
  if (!(options.gain >= 0.0) || !std::isfinite(options.gain) || !(options.damping >= 0.0) ||
      !std::isfinite(options.damping) || !(options.ee_tol > 0.0))
    throw InputError("line segment: gain and damping must be finite and >= 0, ee_tol > 0");
  t_start_ = t_start;
  tf_ = tf;
  line_options_ = options;
  line_active_ = true;
  modes_ = 0;
}

double ReactionlessOde::lineError(const Eigen::Ref<const VecX>& theta) {
  RNSIM_CHECK_SIZE(theta.size(), model_.njoints, "joint angles");
  kinematicsAt(theta);
  double e = 0.0;
  for (const LineTarget& t : line_)
    e = std::max(e, frameGoalError(model_, ws_, t.frame, t.goal, t.has_orientation ? &t.R_goal : nullptr, t.com_relative));
  return e;
}

void ReactionlessOde::lineVelocity(double g, double G, const Eigen::Ref<const VecX>& theta) {
  (void)theta;  // ws_ holds its kinematics
  const int n = model_.njoints;
  const double k = line_options_.gain;
  int row = 0;
  for (const LineTarget& t : line_) {
    const Pose X = framePose(model_, ws_, t.frame);
    frameJacobian(model_, ws_, t.frame, line_frame_J_);
    line_J_.middleRows(row, 3) = line_frame_J_.block(0, 6, 3, n);
    Vec3 x = X.p;
    if (t.com_relative) {
      x -= ws_.g;
      line_J_.middleRows(row, 3) -= ws_.Hbm.topRows<3>() / ws_.M;  // dg/dtheta: the linear momentum per rate / M
    }
    const Vec3 d = t.goal - t.start;
    // the pull toward the line scaled by the profile too: the rates vanish at both ends (the
    // segment ends at rest wherever it ends), and the error off the line decays as exp(-k G)
    line_pull_.segment<3>(row) = t.start + G * d - x;
    line_v_.segment<3>(row) = (g / tf_) * (d + k * line_pull_.segment<3>(row));
    row += 3;
    if (!t.has_orientation) continue;
    line_J_.middleRows(row, 3) = line_frame_J_.block(3, 6, 3, n);
    const double a = t.rotation.norm();
    const Mat3 R_line = a > 0.0 ? Mat3(Eigen::AngleAxisd(G * a, t.rotation / a).toRotationMatrix() * t.R_start) : t.R_start;
    const Eigen::AngleAxisd e(Mat3(R_line * X.R.transpose()));
    line_pull_.segment<3>(row) = e.angle() * e.axis();
    line_v_.segment<3>(row) = (g / tf_) * (t.rotation + k * line_pull_.segment<3>(row));
    row += 3;
  }
}

void ReactionlessOde::lineProfile(double s, double& g, double& gs, double& G) {
  // the profile g(s) = 30 s^2 (1 - s)^2, its slope dg/ds and its integral G(s) = 10 s^3 - 15 s^4
  // + 6 s^5 (0, 0 and 0 or 1 outside the segment)
  g = 30.0 * s * s * (1.0 - s) * (1.0 - s);
  gs = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s);
  G = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
  if (s <= 0.0) g = gs = G = 0.0;
  if (s >= 1.0) {
    g = gs = 0.0;
    G = 1.0;
  }
}

void ReactionlessOde::lineRates(double s, const Eigen::Ref<const VecX>& theta, Eigen::Ref<VecX> out) {
  kinematicsAt(theta);
  double g = 0.0, gs = 0.0, G = 0.0;
  lineProfile(s, g, gs, G);
  // the projection at theta (factored by projecting nothing), applied from its factors: to J's
  // rows for B = J P, and to w for theta' = P w (no N x N projector)
  zeta_dot_.setZero();
  report_ = projectReactionNullSpace(model_, ws_, rws_, zeta_dot_, line_tmp_);
  lineProjectionFactors();
  lineVelocity(g, G, theta);
  lineProjectRows();
  line_gram_.noalias() = line_JP_ * line_JP_.transpose();
  // ascending: sigma_k^2. Three rows (one position goal): the closed form, a fraction of the
  // iterative solver's cost, accurate to about eps / (sigma_min / sigma_max)^2 relative in sigma_min^2
  if (line_rows_ == 3) {
    line_eig3_.computeDirect(Mat3(line_gram_));
    line_ev_ = line_eig3_.eigenvalues();
    line_V_ = line_eig3_.eigenvectors();
  } else {
    line_eig_.compute(line_gram_);
    line_ev_ = line_eig_.eigenvalues();
    line_V_ = line_eig_.eigenvectors();
  }
  const auto& ev = line_ev_;
  const auto& V = line_V_;
  line_sigma_min_ = std::sqrt(std::max(ev[0], 0.0));
  line_sigma_max_ = std::sqrt(std::max(ev[line_rows_ - 1], 0.0));
  // the damping, C^1 in sigma_min^2 where it switches on (lambda^2 and its slope 0 at sigma_min =
  // d): lambda^2 = (d^2 - sigma_min^2)^2 / d^2, d^2 at sigma_min = 0, and sigma^2 + lambda^2 >= 3/4 d^2
  const double d = line_options_.damping;
  const double gap = d * d - line_sigma_min_ * line_sigma_min_;
  const double lambda2 = line_sigma_min_ < d ? gap * gap / (d * d) : 0.0;
  line_lambda2_ = lambda2;
  line_damped_ = lambda2 > 0.0;
  // (J P)^+ v = (J P)^T (J P (J P)^T + lambda^2 I)^-1 v, in the eigenbasis of the Gram matrix
  line_y_.noalias() = V.transpose() * line_v_;
  for (int i = 0; i < line_rows_; ++i) {
    const double den = ev[i] + lambda2;
    line_y_[i] = den > 0.0 ? line_y_[i] / den : 0.0;
  }
  line_v_.noalias() = V * line_y_;
  line_tmp_.noalias() = line_JP_.transpose() * line_v_;
  lineProject(line_tmp_, out);
}

void ReactionlessOde::lineProjectionFactors() {
  // a damped block's P = I - sum_k f_k u_k u_k^T, u_k = Q U_k, f_k = s_k^2 / (s_k^2 + lambda^2)
  // (R = U S V^T): I - Q D Q^T with D = U F U^T (rank x rank), as projectorMatrix forms it
  if (options_.rns.mode == RnsMode::None) return;
  for (std::size_t i = 0; i < rws_.blocks.size(); ++i) {
    const RnsWorkspace::Block& b = rws_.blocks[i];
    if (!b.damped || b.rank >= b.size) continue;
    rws_.svd.compute(b.R.topRows(b.rank), Eigen::ComputeFullU);
    const auto& U = rws_.svd.matrixU();
    const auto& sv = rws_.svd.singularValues();
    auto& D = line_block_D_[i];
    D.setZero(b.rank, b.rank);
    for (int k = 0; k < b.rank; ++k) D.noalias() += (sv[k] * sv[k] / (sv[k] * sv[k] + b.lambda2)) * (U.col(k) * U.col(k).transpose());
  }
}

namespace {
void applyBlockProjection(const RnsWorkspace::Block& b, const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>* D,
                          double* t) {
  projectBlock(b, D ? D->data() : nullptr, D ? D->outerStride() : 0, t);  // engine/rns.hpp
}
}  // namespace

void ReactionlessOde::lineProjectRows() {
  // B = J P column block by column block: P's columns are those of the blocks' joints (a
  // follower's column and a still joint's are 0), and its block P_b is symmetric, so B's block is
  // (J T)_b P_b, J T the columns with each follower's added to its leader's (times the multiplier);
  // P_b applied to each row as the projection applies it to a vector (sweeps of I - Q Q^T, damped
  // I - Q D Q^T; identity with RnsMode::None or rank 0; 0 frozen)
  const bool none = options_.rns.mode == RnsMode::None;
  const int rows = line_rows_;
  line_JP_.setZero();
  for (std::size_t i = 0; i < rws_.blocks.size(); ++i) {
    const RnsWorkspace::Block& b = rws_.blocks[i];
    if (!none && b.rank >= b.size) continue;  // frozen
    // the block's rows of J T, one contiguous column of line_Jb_ (size x rows) per row of J
    auto JbT = line_Jb_.topLeftCorner(b.size, rows);
    for (int k = 0; k < b.size; ++k) JbT.row(k) = line_J_.col(b.joints[k]).transpose();
    for (const auto& f : b.followers) JbT.row(f.column) += f.multiplier * line_J_.col(f.joint).transpose();
    if (!none && b.rank > 0)
      for (int r = 0; r < rows; ++r) applyBlockProjection(b, b.damped ? &line_block_D_[i] : nullptr, JbT.col(r).data());
    for (int k = 0; k < b.size; ++k) line_JP_.col(b.joints[k]) = JbT.row(k).transpose();
  }
  for (const int j : rws_.still) line_JP_.col(j).setZero();
}

void ReactionlessOde::lineProject(const Eigen::Ref<const VecX>& w, Eigen::Ref<VecX> out) {
  // P w from the factors (lineProjectRows' P_b per block, followers their leader's rate times the
  // multiplier, still joints 0)
  const bool none = options_.rns.mode == RnsMode::None;
  out.setZero();
  for (std::size_t i = 0; i < rws_.blocks.size(); ++i) {
    RnsWorkspace::Block& b = rws_.blocks[i];
    auto z = b.work.col(0);
    if (!none && b.rank >= b.size) {
      z.setZero();
    } else {
      for (int k = 0; k < b.size; ++k) z[k] = w[b.joints[k]];
      if (!none && b.rank > 0) applyBlockProjection(b, b.damped ? &line_block_D_[i] : nullptr, z.data());
    }
    for (int k = 0; k < b.size; ++k) out[b.joints[k]] = z[k];
    for (const auto& f : b.followers) out[f.joint] = f.multiplier * z[f.column];
  }
  for (const int j : rws_.still) out[j] = 0.0;
}

void ReactionlessOde::lineSingularValues(const Eigen::Ref<const VecX>& theta, double& sigma_min, double& sigma_max) {
  if (line_rows_ == 0) throw InputError("lineSingularValues: no line targets (setLineTargets)");
  RNSIM_CHECK_SIZE(theta.size(), model_.njoints, "joint angles");
  const bool active = line_active_;
  line_active_ = false;  // the factorisation alone, whatever the segment
  lineRates(0.0, theta, line_plus_);
  line_active_ = active;
  // by an SVD of J P, not the Gram matrix's eigenvalues the rates use: those are accurate only to
  // about sqrt(eps) sigma_max in sigma, so a J P without full row rank showed sigma_min / sigma_max
  // near 1e-8, above the rank cut the planner asks about (called once per plan: it may allocate)
  const Eigen::JacobiSVD<MatX> svd(line_JP_);
  const VecX& sv = svd.singularValues();  // descending
  sigma_max = sv.size() > 0 ? sv[0] : 0.0;
  sigma_min = sv.size() >= line_rows_ ? sv[line_rows_ - 1] : 0.0;
}

double ReactionlessOde::lineSigmaMinAt(const Eigen::Ref<const VecX>& theta) {
  if (line_active_) return line_sigma_min_;  // jointRates has just evaluated it at theta
  lineRates(0.0, theta, line_plus_);
  return line_sigma_min_;
}

namespace {
// the inverse of the left Jacobian of SO(3) at the rotation vector e: e' = Jl(e)^-1 w for the
// rotation exp([e]) turning at the angular velocity w (world axes), Jl^-1 = I - [e]/2 + c [e]^2,
// c = (1 - (a/2) cot(a/2)) / a^2 (a = |e| <= pi; its series 1/12 + a^2/720 below 1e-2)
Mat3 leftJacobianInverse(const Vec3& e) {
  const double a = e.norm();
  const double c = a < 1e-2 ? 1.0 / 12.0 + a * a / 720.0 : (1.0 - 0.5 * a * std::cos(0.5 * a) / std::sin(0.5 * a)) / (a * a);
  const Mat3 E = skew(e);
  return Mat3(Mat3::Identity() - 0.5 * E + c * E * E);
}
}  // namespace

void ReactionlessOde::lineVelocityRate(double g, double gs, const Eigen::Ref<const VecX>& qd) {
  // v = g/tf (c + k pull) with c = x* - x_0 (or phi), so v' = gs/tf^2 (c + k pull) + g/tf k pull'
  // with pull' = g/tf c - x' for a position (x' = J theta') and, for an orientation's
  // e = rotvec(R_line R^T), e' = Jl(e)^-1 (g/tf phi - E w), E = exp([e]) and w = J theta' (the
  // angular velocity of E = R_line R^T is that of R_line less E w)
  const double k = line_options_.gain;
  line_xd_.noalias() = line_J_ * qd;
  int row = 0;
  for (const LineTarget& t : line_) {
    const Vec3 d = t.goal - t.start;
    const Vec3 pd = (g / tf_) * d - line_xd_.segment<3>(row);
    line_vdot_.segment<3>(row) = (gs / (tf_ * tf_)) * (d + k * line_pull_.segment<3>(row)) + (g / tf_) * k * pd;
    row += 3;
    if (!t.has_orientation) continue;
    const Vec3 e = line_pull_.segment<3>(row);
    const double a = e.norm();
    const Mat3 E = a > 0.0 ? Mat3(Eigen::AngleAxisd(a, e / a).toRotationMatrix()) : Mat3::Identity();
    const Vec3 wE = (g / tf_) * t.rotation - E * line_xd_.segment<3>(row);
    const Vec3 ed = leftJacobianInverse(e) * wE;
    line_vdot_.segment<3>(row) = (gs / (tf_ * tf_)) * (t.rotation + k * e) + (g / tf_) * k * ed;
    row += 3;
  }
}

void ReactionlessOde::lineAcceleration(double t, const Eigen::Ref<const VecX>& theta, Eigen::Ref<VecX> qdd) {
  // theta' = P w, w = B^T y, y = (B B^T + lambda^2 I)^-1 v, B = J P (jointRates has just
  // evaluated them at (t, theta): line_v_ holds y, line_tmp_ w). Its time derivative along the
  // solution, exact:
  //   theta'' = P' w + P w',  w' = B'^T y + B^T y',  B' = J' P + J P',
  //   y' = (B B^T + lambda^2 I)^-1 (v' - B' w - B B'^T y - (lambda^2)' y),
  // with J' and P' the rates of the end-effector Jacobian and of the projection along theta'
  // (frameJacobianRate, projectorRate: jointAcceleration's formulas, damped projections too),
  // v' that of the line's velocity with its pull (lineVelocityRate) and, damped,
  // (lambda^2)' = -2 (d^2 - sigma_min^2) / d^2 (sigma_min^2)', (sigma_min^2)' = 2 (B'^T u)^T (B^T u),
  // u the Gram matrix's eigenvector of sigma_min^2. lambda^2 is C^1 where the damping switches on,
  // so theta'' is continuous there
  (void)theta;  // ws_ and the line's factorisation hold theta
  const int n = model_.njoints;
  double g = 0.0, gs = 0.0, G = 0.0;
  lineProfile((t - t_start_) / tf_, g, gs, G);
  projectorMatrix(line_P_);  // P itself here (the rates apply it from its factors)
  line_yv_ = line_v_;    // y
  line_w_ = line_tmp_;   // w
  // the rates of the coupling (for P') and the bodies' velocities (for J'), base at rest
  computeCouplingRate(model_, ws_, theta_dot_);
  projectorRate(line_Pdot_);
  int row = 0;
  for (const LineTarget& tg : line_) {
    frameJacobianRate(model_, ws_, tg.frame, line_frame_J_);
    line_Jdot_.middleRows(row, 3) = line_frame_J_.block(0, 6, 3, n);
    if (tg.com_relative) line_Jdot_.middleRows(row, 3) -= ws_.Hbm_dot.topRows<3>() / ws_.M;
    row += 3;
    if (!tg.has_orientation) continue;
    line_Jdot_.middleRows(row, 3) = line_frame_J_.block(3, 6, 3, n);
    row += 3;
  }
  lineVelocityRate(g, gs, theta_dot_);
  // B'^T z = P'^T J^T z + P^T J'^T z into out (N), for z of the rows
  auto bdotT = [&](const LineVec& z, VecX& out) {
    line_b_.noalias() = line_J_.transpose() * z;
    out.noalias() = line_Pdot_.transpose() * line_b_;
    line_b_.noalias() = line_Jdot_.transpose() * z;
    out.noalias() += line_P_.transpose() * line_b_;
  };
  line_a_.noalias() = line_Pdot_ * line_w_;  // P' w
  bdotT(line_yv_, line_c_);                  // B'^T y
  // v' - B' w - B B'^T y, with B' w = J' theta' + J P' w
  line_rhs_ = line_vdot_;
  line_rhs_.noalias() -= line_Jdot_ * theta_dot_;
  line_rhs_.noalias() -= line_J_ * line_a_;
  line_rhs_.noalias() -= line_JP_ * line_c_;
  const auto& ev = line_ev_;
  const auto& V = line_V_;
  if (line_damped_) {
    // (lambda^2)' = -2 (d^2 - sigma_min^2) / d^2 (sigma_min^2)', (sigma_min^2)' = 2 (B'^T u)^T (B^T u)
    const double d2 = line_options_.damping * line_options_.damping;
    const double slope = 2.0 * (d2 - line_sigma_min_ * line_sigma_min_) / d2;
    line_u_ = V.col(0);
    bdotT(line_u_, line_b2_);
    line_b_.noalias() = line_JP_.transpose() * line_u_;
    line_rhs_ += slope * 2.0 * line_b2_.dot(line_b_) * line_yv_;  // - (lambda^2)' y
  }
  // y' in the Gram matrix's eigenbasis, as lineRates solves for y
  line_y_.noalias() = V.transpose() * line_rhs_;
  for (int i = 0; i < line_rows_; ++i) {
    const double den = ev[i] + line_lambda2_;
    line_y_[i] = den > 0.0 ? line_y_[i] / den : 0.0;
  }
  line_rhs_.noalias() = V * line_y_;  // y'
  line_c_.noalias() += line_JP_.transpose() * line_rhs_;  // w'
  qdd = line_a_;
  qdd.noalias() += line_P_ * line_c_;
}

void ReactionlessOde::driveRate(double s, Eigen::Ref<VecX> out) const {
  out.setZero();
  if (modes_ == 0) return;
  // d/dt sum_k c_k P_k(2s - 1) = (2 / tf) sum_k c_k P'_k(2s - 1)
  forEachLegendre(modes_ - 1, 2.0 * s - 1.0,
                  [&](int k, double, double d) { out += (2.0 * d / tf_) * coefficients_.col(k); });
}

void ReactionlessOde::desiredRates(double t, const Eigen::Ref<const VecX>& theta,
                                   Eigen::Ref<VecX> zeta_dot) const {
  // quartic velocity profile, zero rate and acceleration at both ends; integrates to delta
  // (without the limit term)
  if (line_active_) throw std::logic_error("ReactionlessOde::desiredRates: a straight-line segment has none");
  const double s = (t - t_start_) / tf_;
  const double g = (s <= 0.0 || s >= 1.0) ? 0.0 : 30.0 * s * s * (1.0 - s) * (1.0 - s) / tf_;
  drive(s, theta, zeta_dot);
  zeta_dot *= g;
}

void ReactionlessOde::kinematicsAt(const Eigen::Ref<const VecX>& theta) {
  // kinematics in base axes with the base at the origin: they depend on theta alone. Nothing
  // else writes what forwardKinematics and computeCoupling fill in (computeCouplingRate writes
  // the velocities and the *_dot fields only)
  const std::size_t bytes = sizeof(double) * static_cast<std::size_t>(model_.njoints);
  if (kinematics_valid_ && (bytes == 0 || std::memcmp(kinematics_theta_.data(), theta.data(), bytes) == 0)) return;
  kinematics_valid_ = false;  // stays so if forwardKinematics throws
  forwardKinematics(model_, ws_, BasePose{}, theta);
  computeCoupling(model_, ws_);
  kinematics_theta_ = theta;
  kinematics_valid_ = true;
}

void ReactionlessOde::jointRates(double t, const Eigen::Ref<const VecX>& theta) {
  if (line_active_) {
    lineRates((t - t_start_) / tf_, theta, theta_dot_);
    twist_b_ = zeroMomentumBaseTwist(model_, ws_, theta_dot_);
    return;
  }
  // kinematics in base axes with the base at the origin: the joint law ignores the base pose
  kinematicsAt(theta);
  const double s = (t - t_start_) / tf_;
  drive(s, theta, drive_);
  zeta_dot_ = ((s <= 0.0 || s >= 1.0) ? 0.0 : 30.0 * s * s * (1.0 - s) * (1.0 - s) / tf_) * drive_;
  report_ = projectReactionNullSpace(model_, ws_, rws_, zeta_dot_, theta_dot_);
  // base twist in base axes from zero total momentum
  twist_b_ = zeroMomentumBaseTwist(model_, ws_, theta_dot_);
}

RnsReport ReactionlessOde::project(const Eigen::Ref<const VecX>& theta, const Eigen::Ref<const VecX>& zeta_dot,
                                   Eigen::Ref<VecX> theta_dot) {
  RNSIM_CHECK_SIZE(theta.size(), model_.njoints, "joint angles");
  kinematicsAt(theta);
  return projectReactionNullSpace(model_, ws_, rws_, zeta_dot, theta_dot);
}

RnsReport ReactionlessOde::rates(double t, const double* y, double* ydot) {
  const int n = model_.njoints;
  Eigen::Map<const VecX> theta(y + 7, n);
  jointRates(t, theta);
  const Eigen::Map<const Vec4> q(y + 3);
  const double qn2 = q.squaredNorm();
  const Mat3 R = rotationFromQuaternion(q / std::sqrt(qn2));
  Eigen::Map<Vec3> r0_dot(ydot);
  r0_dot.noalias() = R * twist_b_.head<3>();
  // q' = 1/2 q (x) (0, w_B)
  const Vec3 w = twist_b_.tail<3>();
  Eigen::Map<Vec4> qd(ydot + 3);
  qd[0] = -0.5 * (q[1] * w[0] + q[2] * w[1] + q[3] * w[2]);
  qd[1] = 0.5 * (q[0] * w[0] + q[2] * w[2] - q[3] * w[1]);
  qd[2] = 0.5 * (q[0] * w[1] + q[3] * w[0] - q[1] * w[2]);
  qd[3] = 0.5 * (q[0] * w[2] + q[1] * w[1] - q[2] * w[0]);
  qd -= options_.quaternion_gain * (qn2 - 1.0) * q;
  Eigen::Map<VecX>(ydot + 7, n) = theta_dot_;
  return report_;
}

bool ReactionlessOde::roots(double t, const double* y, double* g, bool bounded) {
  const int n = model_.njoints;
  Eigen::Map<const VecX> theta(y + 7, n);
  g[SegmentEnd] = t - (t_start_ + tf_);
  // a polynomial drive (shooting) runs its whole segment: its end, not a passage near the goal
  // on the way (the rates are not zero there yet), is judged against the goal
  // a straight-line segment: every end effector within ee_tol
  g[GoalReached] = line_active_ ? lineError(theta) - line_options_.ee_tol
                   : modes_ > 0 ? 1.0
                                : (theta - goal_).cwiseAbs().maxCoeff() - options_.goal_tol;
  bool exact = true;
  if (options_.rns.mode == RnsMode::None || !(options_.singular_stop > 0.0)) {
    g[Singular] = 1.0;  // no projection, or the event switched off (singular_stop = 0)
  } else {
    kinematicsAt(theta);
    const double bound = bounded ? couplingSigmaRatioBound(model_, ws_, rws_) : 0.0;
    exact = !(bound > 2.0 * options_.singular_stop);
    g[Singular] = (exact ? couplingSigmaRatio(model_, ws_, rws_) : bound) - options_.singular_stop;
  }
  double margin = 1.0;
  if (any_limit_) {
    // the limits widened by kLimitEventSlack: a joint that starts exactly on its limit makes the
    // root function positive at the start instead of zero, where the integrator leaves it inactive
    // and so would miss that joint (and every other) leaving its limits
    margin = std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; ++j)
      margin = std::min({margin, theta[j] - model_.lower[j] + kLimitEventSlack * std::max(1.0, std::abs(model_.lower[j])),
                         model_.upper[j] - theta[j] + kLimitEventSlack * std::max(1.0, std::abs(model_.upper[j]))});
  }
  g[JointLimit] = margin;
  return exact;
}

ReactionlessSample ReactionlessOde::makeSample() const {
  ReactionlessSample s;
  s.joint_velocity = VecX::Zero(model_.njoints);
  s.joint_acceleration = VecX::Zero(model_.njoints);
  s.joint_torque = VecX::Zero(model_.njoints);
  s.end_effector_position = Mat3X::Zero(3, static_cast<int>(model_.end_effectors.size()));
  s.end_effector_orientation = Mat4X::Zero(4, static_cast<int>(model_.end_effectors.size()));
  return s;
}

void ReactionlessOde::jointAcceleration(double t, const double* y, Eigen::Ref<VecX> qdd,
                                        Eigen::Ref<VecX>* qd) {
  const int n = model_.njoints;
  Eigen::Map<const VecX> theta(y + 7, n);
  jointRates(t, theta);
  if (qd) *qd = theta_dot_;
  if (line_active_) {
    lineAcceleration(t, theta, qdd);
    return;
  }
  // zeta'' of the quartic profile: d/dt 30 s^2 (1-s)^2 / tf = 60 s (1-s)(1-2s) / tf^2
  const double s = (t - t_start_) / tf_;
  const double g2 = (s <= 0.0 || s >= 1.0) ? 0.0 : 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (tf_ * tf_);
  // zeta'' = g2 drive + g1 d(drive)/dt, the limit term's rate -k theta'_j where it is active
  // (it has a kink where a joint enters its band: theta'' steps there, theta' does not)
  const double g1 = (s <= 0.0 || s >= 1.0) ? 0.0 : 30.0 * s * s * (1.0 - s) * (1.0 - s) / tf_;
  // the limit term's rate, per independent joint: -k theta'_j where joint j is in its band, and
  // -k m_f theta'_f = -k m_f^2 theta'_j for each follower f of j in its band
  auto active = [&](int j) {
    return options_.limit_gain > 0.0 && limit_band_[j] > 0.0 &&
           std::abs(theta[j] - limit_centre_[j]) > limit_inner_[j];
  };
  // with polynomial modes (setSegmentModes) the drive also changes with s: + g1 d(drive)/dt
  if (modes_ > 0) driveRate(s, drive_rate_);
  auto zetaAcc = [&](int j) {
    double v = g2 * drive_[j];
    if (modes_ > 0) v += g1 * drive_rate_[j];
    if (active(j)) v -= g1 * options_.limit_gain * theta_dot_[j];
    return v;
  };
  zdd_limit_.setZero();
  if (options_.limit_gain > 0.0)
    for (int f = 0; f < n; ++f) {
      const int l = model_.mimic_leader[f];
      if (l >= 0 && active(f)) zdd_limit_[l] -= g1 * options_.limit_gain * model_.mimic_multiplier[f] * theta_dot_[f];
    }
  if (options_.rns.mode == RnsMode::None) {
    for (int j = 0; j < n; ++j) qdd[j] = zetaAcc(j) + zdd_limit_[j];
    // still joints stay, followers follow (as the rates do)
    for (const int j : rws_.still) qdd[j] = 0.0;
    for (int f = 0; f < n; ++f)
      if (model_.mimic_leader[f] >= 0) qdd[f] = model_.mimic_multiplier[f] * qdd[model_.mimic_leader[f]];
    return;
  }
  const bool angular = options_.rns.coupling == CouplingKind::Angular;
  // Adot = d/dt A(theta(t)) along theta', analytic (ws_ holds the kinematics and coupling at
  // theta from jointRates)
  computeCouplingRate(model_, ws_, theta_dot_);
  using ConstRef = Eigen::Ref<const Eigen::MatrixXd>;
  const ConstRef Adot = angular ? ConstRef(ws_.Ht_bm_dot) : ConstRef(ws_.Hbm_dot);
  const ConstRef A_all = angular ? ConstRef(ws_.Ht_bm) : ConstRef(ws_.Hbm);
  for (const int j : rws_.still) qdd[j] = 0.0;
  for (auto& b : rws_.blocks) {
    // the block's vectors, gathered (scratch columns 0 and 1 are the projection's; 6 and 7
    // exactAcceleration's, and 7 dampedAcceleration's)
    auto out = b.work.col(2), zdd = b.work.col(3), zd = b.work.col(4), td = b.work.col(5);
    for (int k = 0; k < b.size; ++k) {
      const int j = b.joints[k];
      zdd[k] = zetaAcc(j) + zdd_limit_[j];
      zd[k] = zeta_dot_[j];
      td[k] = theta_dot_[j];
    }
    if (b.rank >= b.size) {  // frozen block: theta' = 0 throughout
      out.setZero();
    } else if (b.rank == 0) {  // nothing to remove: theta' = zeta'
      out = zdd;
    } else if (b.damped) {
      const auto Ad = blockColumns(Adot, b, b.Adot);
      dampedAcceleration(b, blockColumns(A_all, b, b.A), Ad, zd, zdd, out);
    } else {
      exactAcceleration(b, blockColumns(Adot, b, b.Adot), zd, zdd, td, out);
    }
    for (int k = 0; k < b.size; ++k) qdd[b.joints[k]] = out[k];
    for (const auto& f : b.followers) qdd[f.joint] = f.multiplier * out[f.column];
  }
}

void ReactionlessOde::exactAcceleration(RnsWorkspace::Block& b, const Eigen::Ref<const Eigen::MatrixXd>& Ad,
                                        const Eigen::Ref<const VecX>& zd, const Eigen::Ref<const VecX>& zdd,
                                        const Eigen::Ref<const VecX>& td, Eigen::Ref<VecX> out) {
  auto t1 = b.work.col(6), t2 = b.work.col(7);
  const auto Q = b.Q.leftCols(b.rank);  // size x rank, orthonormal
  const auto R = b.R.topRows(b.rank);   // rank x rows, A^T = Q R
  rrt_.noalias() = R * R.transpose();
  rrt_ldlt_.compute(rrt_);
  // A^+ (Adot theta'), with A^+ x = Q (R R^T)^{-1} R x
  small1_.noalias() = Ad * td;
  small2_.noalias() = R * small1_;
  rrt_ldlt_.solveInPlace(small2_);
  t1.noalias() = Q * small2_;
  // P Adot^T A^+T zeta', with A^+T z = R^T (R R^T)^{-1} Q^T z
  small2_.noalias() = Q.transpose() * zd;
  rrt_ldlt_.solveInPlace(small2_);
  small1_.noalias() = R.transpose() * small2_;
  t2.noalias() = Ad.transpose() * small1_;
  // P zeta'' - both terms, the projector applied to the zeta'' and second terms
  out = zdd - t2;
  small2_.noalias() = Q.transpose() * out;
  out.noalias() -= Q * small2_;
  out -= t1;
}

void ReactionlessOde::projectorRate(Eigen::Ref<MatX> Pdot) {
  Pdot.setZero();
  if (options_.rns.mode == RnsMode::None) return;  // P is constant
  const bool angular = options_.rns.coupling == CouplingKind::Angular;
  using ConstRef = Eigen::Ref<const Eigen::MatrixXd>;
  const ConstRef Adot = angular ? ConstRef(ws_.Ht_bm_dot) : ConstRef(ws_.Hbm_dot);
  const ConstRef A_all = angular ? ConstRef(ws_.Ht_bm) : ConstRef(ws_.Hbm);
  for (auto& b : rws_.blocks) {
    if (b.rank >= b.size || b.rank == 0) continue;  // frozen (P = 0) or nothing removed (P = I)
    // column c of the block's Pdot is d/dt (P zeta') at zeta' = e_c, zeta'' = 0: the rates' own
    // derivative formulas (jointAcceleration), theta' = P e_c for the exact projection
    auto out = b.work.col(2), zdd = b.work.col(3), zd = b.work.col(4), td = b.work.col(5);
    zdd.setZero();
    const auto Ad = blockColumns(Adot, b, b.Adot);
    for (int c = 0; c < b.size; ++c) {
      zd.setZero();
      zd[c] = 1.0;
      if (b.damped) {
        dampedAcceleration(b, blockColumns(A_all, b, b.A), Ad, zd, zdd, out);
      } else {
        for (int r = 0; r < b.size; ++r) td[r] = line_P_(b.joints[r], b.joints[c]);
        exactAcceleration(b, Ad, zd, zdd, td, out);
      }
      for (int r = 0; r < b.size; ++r) Pdot(b.joints[r], b.joints[c]) = out[r];
    }
  }
  // followers: their leader's row times the multiplier (as projectorMatrix)
  for (const auto& b : rws_.blocks)
    for (const auto& f : b.followers) Pdot.row(f.joint) = f.multiplier * Pdot.row(b.joints[f.column]);
}

namespace {

// dA/dtheta_j into ws.Hbm_dot and ws.Ht_bm_dot: computeCouplingRate along the unit rate e_j
// (engine/momentum.cpp, its formulas), from the bodies e_j moves alone (joint j's subtree
// [i, subtree_end[i]), i = j + 1, turning about joint j's axis or sliding along it), with the
// bodies' inertias in world axes Iw = R I R^T given (once per theta, not per direction). The
// subtree's composite rates are summed inside it; every ancestor of i has the subtree's total, the
// other bodies none. Overwrites ws.w, ws.vc, ws.hc_dot, ws.Ic_dot of the subtree.
void couplingRateAlongJoint(const Model& m, Workspace& ws, int j, const std::vector<Mat3>& Iw) {
  const int i = j + 1, end = m.subtree_end[i];
  const Vec3 k = ws.axis[j];
  const bool prismatic = m.joint_type[j] == JointType::Prismatic;
  const Vec3 wj = prismatic ? Vec3::Zero() : k;  // the angular velocity of every body of the subtree
  for (int b = i; b < end; ++b) {
    ws.w[b] = wj;
    ws.vc[b] = prismatic ? k : crossOf(k, ws.c[b] - ws.p[i]);
    detail::bodyMomentRates(m, ws, b, Iw[b]);
  }
  for (int b = end - 1; b > i; --b) {
    const int pb = m.parent[b];
    ws.hc_dot[pb] += ws.hc_dot[b];
    ws.Ic_dot[pb] += ws.Ic_dot[b];
  }
  const Vec3 total_h = ws.hc_dot[i];
  const Mat3 total_I = ws.Ic_dot[i];
  const Vec3 gd = total_h / ws.M;
  for (int l = 0; l < m.njoints; ++l) {
    const int il = l + 1;
    const bool inside = il >= i && il < end;                 // moved by e_j
    const bool above = il < i && m.subtree_end[il] > i;      // an ancestor: carries the subtree
    const Vec3 Flin = ws.F[l].head<3>();
    if (!inside && !above) {  // nothing of its subtree moves: only the CoM's rate
      ws.Hbm_dot.col(l).setZero();
      ws.Ht_bm_dot.col(l) = -crossOf(gd, Flin);
      continue;
    }
    // the parent's angular velocity turns the axis (il's parent moves only inside, below i)
    const Vec3 kd = inside && il > i ? crossOf(wj, ws.axis[l]) : Vec3::Zero();
    const Vec3 pd = inside ? Vec3(ws.vc[il] - crossOf(wj, ws.c[il] - ws.p[il])) : Vec3::Zero();
    detail::couplingRateColumn(m, ws, l, kd, pd, inside ? ws.hc_dot[il] : total_h,
                               inside ? ws.Ic_dot[il] : total_I, gd);
  }
}

}  // namespace

void ReactionlessOde::projectorMatrix(Eigen::Ref<MatX> P) {
  P.setZero();
  if (options_.rns.mode == RnsMode::None) {
    P.setIdentity();
    for (const int j : rws_.still) P.row(j).setZero();
  } else {
    for (auto& b : rws_.blocks) {
      auto Pb = jacobian_projector_.topLeftCorner(b.size, b.size);
      Pb.setIdentity();
      if (b.rank >= b.size) {  // frozen
        Pb.setZero();
      } else if (b.damped) {  // I - sum_k s_k^2 / (s_k^2 + lambda^2) u_k u_k^T, u_k = Q U_k
        rws_.svd.compute(b.R.topRows(b.rank), Eigen::ComputeFullU);
        const auto& U = rws_.svd.matrixU();
        const auto& sv = rws_.svd.singularValues();
        auto u = b.work.col(7);
        for (int k = 0; k < b.rank; ++k) {
          small1_.noalias() = U.col(k);
          u.noalias() = b.Q.leftCols(b.rank) * small1_;
          Pb.noalias() -= (sv[k] * sv[k] / (sv[k] * sv[k] + b.lambda2)) * (u * u.transpose());
        }
      } else if (b.rank > 0) {  // (I - Q Q^T) per sweep, as projected (rns.cpp, projectSweeps)
        auto row = jacobian_projector_.block(b.size, 0, b.rank, b.size);
        const auto Q = b.Q.leftCols(b.rank);
        for (int sweep = 0; sweep < b.sweeps; ++sweep) {
          row.noalias() = Q.transpose() * Pb;
          Pb.noalias() -= Q * row;
        }
      }
      for (int r = 0; r < b.size; ++r)
        for (int c = 0; c < b.size; ++c) P(b.joints[r], b.joints[c]) = Pb(r, c);
    }
  }
  // followers: their leader's row times the multiplier
  for (const auto& b : rws_.blocks)
    for (const auto& f : b.followers) P.row(f.joint) = f.multiplier * P.row(b.joints[f.column]);
}

void ReactionlessOde::ratesJacobian(double t, const Eigen::Ref<const VecX>& theta, Eigen::Ref<MatX> J,
                                    MatX* P) {
  const int n = model_.njoints;
  RNSIM_CHECK_SIZE(theta.size(), n, "joint angles");
  RNSIM_CHECK_SIZE(J.rows(), n, "rates Jacobian (rows)");
  RNSIM_CHECK_SIZE(J.cols(), n, "rates Jacobian (columns)");
  if (P) RNSIM_CHECK_SIZE(P->rows() * P->cols(), n * n, "projector");
  if (line_active_) throw std::logic_error("ReactionlessOde::ratesJacobian: not for a straight-line segment");
  jointRates(t, theta);
  if (P) projectorMatrix(*P);
  J.setZero();
  // d zeta'/d theta_j: one entry, -k g at joint j (or k g m_j at its leader) where j is in its band
  const double s = (t - t_start_) / tf_;
  const double g1 = (s <= 0.0 || s >= 1.0) ? 0.0 : 30.0 * s * s * (1.0 - s) * (1.0 - s) / tf_;
  auto limitSlope = [&](int j, int& row) {
    row = model_.mimic_leader[j] < 0 ? j : model_.mimic_leader[j];
    if (!(options_.limit_gain > 0.0) || limit_band_[j] == 0.0 ||
        !(std::abs(theta[j] - limit_centre_[j]) - limit_inner_[j] > 0.0))
      return 0.0;
    return -g1 * options_.limit_gain * (row == j ? 1.0 : model_.mimic_multiplier[j]);
  };
  if (options_.rns.mode == RnsMode::None) {
    for (int j = 0; j < n; ++j) {
      int row = 0;
      const double slope = limitSlope(j, row);
      J(row, j) = slope;
    }
    for (const int j : rws_.still) J.row(j).setZero();
    for (int f = 0; f < n; ++f)
      if (model_.mimic_leader[f] >= 0) J.row(f) = model_.mimic_multiplier[f] * J.row(model_.mimic_leader[f]);
    return;
  }
  const bool angular = options_.rns.coupling == CouplingKind::Angular;
  using ConstRef = Eigen::Ref<const Eigen::MatrixXd>;
  const ConstRef A_all = angular ? ConstRef(ws_.Ht_bm) : ConstRef(ws_.Hbm);
  // per exact block: A^+ = Q X with X = (R R^T)^-1 R, and w = A^+T zeta' = X^T Q^T zeta'
  for (std::size_t i = 0; i < rws_.blocks.size(); ++i) {
    RnsWorkspace::Block& b = rws_.blocks[i];
    if (b.rank >= b.size || b.rank == 0 || b.damped) continue;
    const auto Q = b.Q.leftCols(b.rank);
    const auto R = b.R.topRows(b.rank);
    rrt_.noalias() = R * R.transpose();
    rrt_ldlt_.compute(rrt_);
    JacobianBlock& jb = jacobian_blocks_[i];
    jb.X = R;
    rrt_ldlt_.solveInPlace(jb.X);
    auto zd = b.work.col(4);
    for (int k = 0; k < b.size; ++k) zd[k] = zeta_dot_[b.joints[k]];
    small2_.noalias() = Q.transpose() * zd;
    jb.w.noalias() = jb.X.transpose() * small2_;
  }
  // the bodies' inertias in world axes, for every direction
  for (int b = 0; b < model_.nb; ++b) inertia_world_[b].noalias() = ws_.R[b] * model_.inertia[b] * ws_.R[b].transpose();
  for (int j = 0; j < n; ++j) {
    // dA/dtheta_j: the coupling's rate along the unit joint rate e_j
    couplingRateAlongJoint(model_, ws_, j, inertia_world_);
    const ConstRef dA_all = angular ? ConstRef(ws_.Ht_bm_dot) : ConstRef(ws_.Hbm_dot);
    int zrow = 0;
    const double zslope = limitSlope(j, zrow);
    for (std::size_t i = 0; i < rws_.blocks.size(); ++i) {
      RnsWorkspace::Block& b = rws_.blocks[i];
      auto out = b.work.col(2), zdd = b.work.col(3), zd = b.work.col(4), td = b.work.col(5);
      auto t1 = b.work.col(6), t2 = b.work.col(7);
      zdd.setZero();
      if (zslope != 0.0)
        for (int k = 0; k < b.size; ++k)
          if (b.joints[k] == zrow) zdd[k] = zslope;
      if (b.rank >= b.size) {  // frozen block: theta' = 0 wherever it is frozen
        out.setZero();
      } else if (b.rank == 0) {  // theta' = zeta'
        out = zdd;
      } else if (b.damped) {
        for (int k = 0; k < b.size; ++k) zd[k] = zeta_dot_[b.joints[k]];
        const auto dA = blockColumns(dA_all, b, b.Adot);
        dampedAcceleration(b, blockColumns(A_all, b, b.A), dA, zd, zdd, out);
      } else {
        // P dzeta - A^+ dA theta' - P dA^T A^+T zeta'
        const JacobianBlock& jb = jacobian_blocks_[i];
        const auto dA = blockColumns(dA_all, b, b.Adot);
        const auto Q = b.Q.leftCols(b.rank);
        for (int k = 0; k < b.size; ++k) td[k] = theta_dot_[b.joints[k]];
        small1_.noalias() = dA * td;
        small2_.noalias() = jb.X * small1_;
        t1.noalias() = Q * small2_;
        t2.noalias() = dA.transpose() * jb.w;
        out = zdd - t2;
        small2_.noalias() = Q.transpose() * out;
        out.noalias() -= Q * small2_;
        out -= t1;
      }
      for (int k = 0; k < b.size; ++k) J(b.joints[k], j) = out[k];
      for (const auto& f : b.followers) J(f.joint, j) = f.multiplier * out[f.column];
    }
  }
}

void ReactionlessOde::dampedAcceleration(RnsWorkspace::Block& b,
                                         const Eigen::Ref<const Eigen::MatrixXd>& A,
                                         const Eigen::Ref<const Eigen::MatrixXd>& Ad,
                                         const Eigen::Ref<const VecX>& zd,
                                         const Eigen::Ref<const VecX>& zdd, Eigen::Ref<VecX> out) {
  // A (rows x size) = V S (Q U)^T from A^T = Q R and R = U S V^T (rank = the generic rank when
  // damped), so M^-1 = V (S^2 + lambda^2)^-1 V^T is applied in the singular basis, well
  // conditioned (s_k^2 + lambda^2 >= (damping_threshold scale)^2). Below full row rank the
  // directions V leaves out (s = 0) are not divided: every M^-1 result is used through A^T (or
  // is in A's range), which is 0 on them
  const int r = b.rank;
  auto& svd = rws_.svd;
  svd.compute(b.R.topRows(r), Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto& U = svd.matrixU();
  const auto& V = svd.matrixV();
  const auto& s = svd.singularValues();
  const auto Q = b.Q.leftCols(r);
  // scratch: the block's last work column and two of the model-sized vectors
  auto u = b.work.col(7);
  auto minv = [&](Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>& v) {
    small3_.noalias() = V.transpose() * v;
    for (int k = 0; k < r; ++k) small3_[k] /= s[k] * s[k] + b.lambda2;
    v.noalias() = V * small3_;
  };
  // (lambda^2)' = 2 tau^2 s_max s_max' - 2 s_min s_min',  s_k' = v_k^T Adot u_k, u_k = Q U_k
  // (generic rank 1: lambda^2 = (tau sigma_scale)^2 - s_1^2, a constant scale)
  const double tau = rws_.options().damping_threshold;
  auto sdot = [&](int k) {
    small1_.noalias() = U.col(k);
    u.noalias() = Q * small1_;
    small2_.noalias() = Ad * u;
    return V.col(k).dot(small2_);
  };
  const double lambda2_dot =
      (b.generic_rank == 1 ? 0.0 : 2.0 * tau * tau * s[0] * sdot(0)) - 2.0 * s[r - 1] * sdot(r - 1);
  // x = M^-1 A zeta'
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> x = A * zd;  // fixed capacity: no heap
  minv(x);
  // y = Adot zeta' - Adot A^T x - A Adot^T x - (lambda^2)' x
  auto t1 = tmp1_.head(b.size), t2 = tmp2_.head(b.size);
  t1.noalias() = A.transpose() * x;   // A^T x
  t2.noalias() = Ad.transpose() * x;  // Adot^T x
  u = zd - t1;
  small1_.noalias() = Ad * u;
  small1_.noalias() -= A * t2;
  small1_ -= lambda2_dot * x;
  // the zeta'' term: M^-1 A zeta''
  small2_.noalias() = A * zdd;
  small2_ += small1_;
  minv(small2_);
  out = zdd - t2;
  out.noalias() -= A.transpose() * small2_;
}

void ReactionlessOde::evaluate(double t, const double* y, ReactionlessSample& s) {
  jointAcceleration(t, y, s.joint_acceleration);  // also evaluates the rates at (t, y)
  const Mat3 R = rateOutputs(y, s);
  const Eigen::Map<const Vec3> r0(y);
  for (int e = 0; e < static_cast<int>(model_.end_effectors.size()); ++e) {
    const Pose pe = framePose(model_, ws_, model_.end_effectors[e]);  // base axes
    s.end_effector_position.col(e) = r0 + R * pe.p;
    s.end_effector_orientation.col(e) = quaternionFromRotation(R * pe.R);
  }
  // exact singular values for the output (the projection only needed a bound)
  s.sigma_ratio = factorCoupling(model_, ws_, rws_);
  // the torques that drive this motion with the base free (no gravity: they do not depend on the
  // base pose, so the base-axes kinematics of jointRates serve)
  inverseDynamics(model_, ws_, dws_, twist_b_, theta_dot_, s.joint_acceleration);
  s.joint_torque = dws_.tau;
  s.line_sigma_min = line_rows_ > 0 ? lineSigmaMinAt(Eigen::Map<const VecX>(y + 7, model_.njoints)) : 0.0;
}

Mat3 ReactionlessOde::rateOutputs(const double* y, ReactionlessSample& s) const {
  const Eigen::Map<const Vec4> q(y + 3);
  const Mat3 R = rotationFromQuaternion(q / q.norm());
  s.joint_velocity = theta_dot_;
  s.base_linear_velocity = R * twist_b_.head<3>();
  s.base_angular_velocity = R * twist_b_.tail<3>();
  // momentum recomputed from the matrices (not assumed zero), rotated to world axes
  const Momentum h = computeMomentum(model_, ws_, twist_b_, theta_dot_);
  s.linear_momentum = R * h.P;
  s.angular_momentum = R * h.L_com;
  return R;
}

void ReactionlessOde::evaluateRates(double t, const double* y, ReactionlessSample& s) {
  jointRates(t, Eigen::Map<const VecX>(y + 7, model_.njoints));
  rateOutputs(y, s);
}

double ReactionlessOde::attitudeDeviation(const Vec4& q, const Vec4& q_ref) {
  const Mat3 R = rotationFromQuaternion(q / q.norm());
  const Mat3 Rref = rotationFromQuaternion(q_ref / q_ref.norm());
  return rotationAngle(R * Rref.transpose());
}

}  // namespace rnsim
