#pragma once
/// \file finish.hpp
/// The least-reaction finish of allow_reaction (docs/shooting.md "Finishing with reaction"): a joint
/// path from theta_s to theta_f, unprojected, that turns the base as little as its family allows.
///
/// The path, in the profile variable s in [0, 1], reaches the goal by construction:
///   theta(s) = theta_s + S (e p(s) + sum_{k<K} b_k phi_k(s)),   e = theta_f - theta_s,
///   p = 10 s^3 - 15 s^4 + 6 s^5 (p' = g = 30 s^2 (1 - s)^2, the quartic rate profile),
///   phi_k = s^3 (1 - s)^3 P_k(2s - 1)  (zero value, rate and acceleration at both ends),
/// b_k in R^N, S the unprojected law's constant map (identity but joints in no block held still
/// and <mimic> followers following their leaders: ReactionlessOde::project with RnsMode::None).
/// b = 0 is the straight line. phi_k' = g (-3 x P_k(x) + (1 - x^2) P_k'(x) / 2) / 30, x = 2s - 1,
/// a polynomial of degree k + 1 times g: the path is a setSegmentModes drive of K + 2 modes.
///
/// The objective is the squared base rate over the path, J(b) = int_0^1 |w0(s)|^2 ds with
/// w0 = -Ht_b^-1 Ht_bm dtheta/ds (zero momentum; in time, int |w0|^2 dt = J / tf), by Gauss-Legendre
/// quadrature; it bounds the base's end rotation and largest deviation from above (both are at most
/// int |w0| ds <= sqrt(J)). Minimised with a small price on the bends' joint rates
/// (FinishOptions::bend_weight) by Levenberg-Marquardt on the residuals sqrt(w_i) w0(s_i) (and the
/// bends' rates), from b = 0, accepting only steps that lower that sum and keep every joint inside
/// its position limits (kLimitMargin): J is never above the straight line's.
#include "engine/model.hpp"
#include "engine/workspace.hpp"

namespace rnsim {

struct FinishOptions {
  int modes = 3;            ///< K, the bends (0: the straight line)
  int nodes = 24;           ///< Gauss-Legendre nodes (finish_test: 5e-7 relative on the docs' goal at K = 3)
  int max_iterations = 40;  ///< Levenberg-Marquardt iterations (each one Jacobian)
  double fd_step = 1e-5;    ///< central differences of w0 in theta (rad)
  /// the price of the bends' own joint rates: the objective adds mu int |S sum_k b_k phi_k'|^2 ds,
  /// mu = bend_weight J(0) / int |S e g|^2 ds (a bend as fast as the line itself costs bend_weight
  /// times the line's rotation cost), so that joints that barely turn the base (wrist rolls) do not
  /// swing far for a small gain
  double bend_weight = 1e-2;
};

/// the solve keeps every joint this far inside its position limits (rad or m), or within the
/// straight line's own range where that comes closer
constexpr double kLimitMargin = 0.05;

/// The solved finish.
struct FinishPath {
  MatX coefficients;         ///< the drive, N x (K + 2): ReactionlessOde::setSegmentModes' C
  VecX b;                    ///< the bends, N K (b[k N + j]: joint j, mode k)
  double cost_line = 0.0;    ///< J of the straight line (b = 0), rad^2 (per unit s)
  double cost = 0.0;         ///< J of the solution (without the bends' price)
  double rotation_line = 0.0;  ///< int |w0| ds of the straight line, rad (quadrature)
  double rotation = 0.0;       ///< int |w0| ds of the solution
  int iterations = 0;        ///< Levenberg-Marquardt iterations (Jacobians)
  int accepted = 0;          ///< steps accepted
};

/// The finish's quadrature objective and its Levenberg-Marquardt solve. The residuals allocate
/// nothing once their outputs are sized; the solve allocates per iteration.
class FinishProblem {
 public:
  /// S: N x N (see the file's comment). Throws InputError on sizes that do not fit.
  FinishProblem(const Model& model, const MatX& S, const VecX& theta_s, const VecX& theta_f,
                const FinishOptions& options);
  int unknowns() const { return n_ * K_; }
  int nodes() const { return M_; }
  /// the residual rows: 3 per node for w0, then (with bends priced) N per node for the bends
  int rows() const { return mu_ > 0.0 ? (3 + n_) * M_ : 3 * M_; }
  /// J(b) by the quadrature.
  double cost(const VecX& b);
  /// what the solve minimises, |r|^2: J(b) plus the bends' price
  double objective(const VecX& b);
  /// int |w0| ds by the quadrature.
  double rotation(const VecX& b);
  /// the residuals r (rows()) of the objective |r|^2, and with jac their Jacobian (rows() x N K):
  ///   dr_i/db_kj = sqrt(w_i) (A S e_j phi_k'(s_i) + D_i S e_j phi_k(s_i))   (w0 rows),
  /// A = d w0/d theta', D_i = d w0/d theta at fixed theta' (central differences); the bends' rows
  /// sqrt(mu w_i) S sum_k b_k phi_k'(s_i) are linear in b
  void residuals(const VecX& b, VecX& r, MatX* jac = nullptr);
  /// the gradient of J, 2 jac^T r
  VecX gradient(const VecX& b);
  /// theta(s) and dtheta/ds for b
  void path(const VecX& b, double s, VecX& theta, VecX& theta_s) const;
  /// the setSegmentModes drive of b (N x (K + 2))
  MatX coefficients(const VecX& b) const;
  /// whether theta(s) stays within the model's position limits at 4 M + 1 even points and the nodes
  bool withinLimits(const VecX& b) const;
  /// minimises J from b = 0
  FinishPath solve();

  /// phi_k(s) and phi_k'(s)
  static double phi(int k, double s);
  static double phiRate(int k, double s);
  /// the Legendre coefficients a_j (j <= k + 1) of phi_k'(s) / g(s), x = 2s - 1
  static VecX phiRateModes(int k);

 private:
  // w0 at (theta, theta') (kinematics and coupling at theta into ws_)
  Vec3 baseRate(const VecX& theta, const VecX& rate);
  const Model& model_;
  MatX S_;
  VecX theta_s_, e_;
  FinishOptions options_;
  int n_, K_, M_;
  double mu_ = 0.0;  // the bends' price (FinishOptions::bend_weight)
  std::vector<double> s_, w_;  // nodes on [0, 1] and weights
  Workspace ws_;
  VecX theta_, rate_, tmp_;
  mutable VecX dz_, dr_;  // path's scratch
  Mat3X A_, D_, AS_, DS_;
};

/// Gauss-Legendre nodes and weights on [0, 1] (M points, exact for polynomials of degree 2M - 1).
void gaussLegendre01(int M, std::vector<double>& s, std::vector<double>& w);

}  // namespace rnsim
