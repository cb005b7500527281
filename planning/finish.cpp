#include "planning/finish.hpp"

#include <cmath>

#include <Eigen/Cholesky>

#include "engine/error.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"

namespace rnsim {

namespace {

// P_k(x) and P_k'(x) by the three-term recurrences
void legendreWithRate(int k, double x, double& p, double& dp) {
  double p0 = 1.0, p1 = x, d0 = 0.0, d1 = 1.0;
  if (k == 0) {
    p = 1.0;
    dp = 0.0;
    return;
  }
  for (int j = 1; j < k; ++j) {
    const double p2 = ((2 * j + 1) * x * p1 - j * p0) / (j + 1);
    const double d2 = d0 + (2 * j + 1) * p1;  // P'_{j+1} = P'_{j-1} + (2j + 1) P_j
    p0 = p1;
    p1 = p2;
    d0 = d1;
    d1 = d2;
  }
  p = p1;
  dp = d1;
}

double smoothstep(double s) { return s * s * s * (10.0 + s * (-15.0 + 6.0 * s)); }
double profile(double s) { return 30.0 * s * s * (1.0 - s) * (1.0 - s); }

}  // namespace

void gaussLegendre01(int M, std::vector<double>& s, std::vector<double>& w) {
  s.assign(static_cast<std::size_t>(M), 0.0);
  w.assign(static_cast<std::size_t>(M), 0.0);
  for (int i = 0; i < M; ++i) {
    double x = std::cos(M_PI * (i + 0.75) / (M + 0.5)), p = 0.0, dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      legendreWithRate(M, x, p, dp);
      const double dx = p / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    legendreWithRate(M, x, p, dp);
    s[static_cast<std::size_t>(i)] = 0.5 * (1.0 - x);  // increasing in i
    w[static_cast<std::size_t>(i)] = 1.0 / ((1.0 - x * x) * dp * dp);  // 2 / ((1 - x^2) P'^2), halved
  }
}

double FinishProblem::phi(int k, double s) {
  double p, dp;
  legendreWithRate(k, 2.0 * s - 1.0, p, dp);
  const double u = s * (1.0 - s);
  return u * u * u * p;
}

double FinishProblem::phiRate(int k, double s) {
  double p, dp;
  legendreWithRate(k, 2.0 * s - 1.0, p, dp);
  const double u = s * (1.0 - s);
  return 3.0 * u * u * (1.0 - 2.0 * s) * p + u * u * u * 2.0 * dp;
}

VecX FinishProblem::phiRateModes(int k) {
  // -3 x P_k + (1 - x^2) P_k' / 2 with x P_k = ((k+1) P_{k+1} + k P_{k-1}) / (2k+1) and
  // (1 - x^2) P_k' = k (k+1) / (2k+1) (P_{k-1} - P_{k+1}); over 30 (g = 30 u^2, phi_k' = u^2 (...))
  VecX a = VecX::Zero(k + 2);
  const double d = 30.0 * (2 * k + 1);
  a[k + 1] = -(k + 1) * (3.0 + 0.5 * k) / d;
  if (k >= 1) a[k - 1] = k * (0.5 * (k + 1) - 3.0) / d;
  return a;
}

FinishProblem::FinishProblem(const Model& model, const MatX& S, const VecX& theta_s, const VecX& theta_f,
                             const FinishOptions& options)
    : model_(model), S_(S), theta_s_(theta_s), e_(theta_f - theta_s), options_(options), n_(model.njoints),
      K_(options.modes), M_(options.nodes), ws_(model, false) {
  if (S.rows() != n_ || S.cols() != n_ || theta_s.size() != n_ || theta_f.size() != n_ || K_ < 0 || M_ < 1)
    throw InputError("finish: sizes do not fit the model's joints");
  gaussLegendre01(M_, s_, w_);
  theta_.resize(n_);
  rate_.resize(n_);
  tmp_.resize(n_);
  dz_.resize(n_);
  dr_.resize(n_);
  A_.resize(3, n_);
  D_.resize(3, n_);
  AS_.resize(3, n_);
  DS_.resize(3, n_);
  // the bends' price: bend_weight times the line's cost per the line's own int |S e g|^2 ds (10/7 |S e|^2)
  if (K_ > 0 && options.bend_weight > 0.0) {
    const double line_rates = (S_ * e_).squaredNorm() * 10.0 / 7.0;
    VecX r(3 * M_), zero = VecX::Zero(n_ * K_);
    mu_ = 0.0;
    residuals(zero, r);
    if (line_rates > 0.0) mu_ = options.bend_weight * r.squaredNorm() / line_rates;
  }
}

void FinishProblem::path(const VecX& b, double s, VecX& theta, VecX& rate) const {
  dz_ = e_ * smoothstep(s);
  dr_ = e_ * profile(s);
  for (int k = 0; k < K_; ++k) {
    dz_ += b.segment(k * n_, n_) * phi(k, s);
    dr_ += b.segment(k * n_, n_) * phiRate(k, s);
  }
  theta.noalias() = S_ * dz_;
  theta += theta_s_;
  rate.noalias() = S_ * dr_;
}

MatX FinishProblem::coefficients(const VecX& b) const {
  MatX C = MatX::Zero(n_, K_ + 2);
  C.col(0) = e_;
  for (int k = 0; k < K_; ++k) {
    const VecX a = phiRateModes(k);
    for (int j = 0; j <= k + 1; ++j)
      if (a[j] != 0.0) C.col(j) += a[j] * b.segment(k * n_, n_);
  }
  return C;
}

Vec3 FinishProblem::baseRate(const VecX& theta, const VecX& rate) {
  forwardKinematics(model_, ws_, BasePose{}, theta);
  computeCoupling(model_, ws_);
  return zeroMomentumBaseTwist(model_, ws_, rate).tail<3>();
}

void FinishProblem::residuals(const VecX& b, VecX& r, MatX* jac) {
  r.resize(rows());
  if (jac) jac->setZero(rows(), n_ * K_);
  // the bends' rates, sqrt(mu w_i) S sum_k b_k phi_k'(s_i) (n per node, after the 3 M rates)
  for (int i = 0; i < M_ && mu_ > 0.0; ++i) {
    const double s = s_[static_cast<std::size_t>(i)], sw = std::sqrt(mu_ * w_[static_cast<std::size_t>(i)]);
    dr_.setZero();
    for (int k = 0; k < K_; ++k) dr_ += b.segment(k * n_, n_) * phiRate(k, s);
    r.segment(3 * M_ + n_ * i, n_).noalias() = sw * S_ * dr_;
    if (jac)
      for (int k = 0; k < K_; ++k) jac->block(3 * M_ + n_ * i, k * n_, n_, n_) = (sw * phiRate(k, s)) * S_;
  }
  const double h = options_.fd_step;
  for (int i = 0; i < M_; ++i) {
    const double s = s_[static_cast<std::size_t>(i)], sw = std::sqrt(w_[static_cast<std::size_t>(i)]);
    path(b, s, theta_, rate_);  // (overwrites dr_)
    r.segment<3>(3 * i) = sw * baseRate(theta_, rate_);
    if (!jac || K_ == 0) continue;
    // A = d w0 / d theta' (linear in the rates), at theta_ (the kinematics of the line above)
    for (int j = 0; j < n_; ++j) {
      Vec3 c = ws_.Ht_bm.col(j);
      ws_.Ht_b_llt.solveInPlace(c);
      A_.col(j) = -c;
    }
    for (int j = 0; j < n_; ++j) {
      tmp_ = theta_;
      tmp_[j] += h;
      const Vec3 plus = baseRate(tmp_, rate_);
      tmp_[j] = theta_[j] - h;
      const Vec3 minus = baseRate(tmp_, rate_);
      D_.col(j) = (plus - minus) / (2.0 * h);
    }
    AS_.noalias() = A_ * S_;
    DS_.noalias() = D_ * S_;
    for (int k = 0; k < K_; ++k)
      jac->block(3 * i, k * n_, 3, n_) = sw * (phiRate(k, s) * AS_ + phi(k, s) * DS_);
  }
}

double FinishProblem::objective(const VecX& b) {
  VecX r;
  residuals(b, r);
  return r.squaredNorm();
}

double FinishProblem::cost(const VecX& b) {
  VecX r;
  residuals(b, r);
  return r.head(3 * M_).squaredNorm();
}

double FinishProblem::rotation(const VecX& b) {
  double sum = 0.0;
  for (int i = 0; i < M_; ++i) {
    path(b, s_[static_cast<std::size_t>(i)], theta_, rate_);
    sum += w_[static_cast<std::size_t>(i)] * baseRate(theta_, rate_).norm();
  }
  return sum;
}

VecX FinishProblem::gradient(const VecX& b) {
  VecX r;
  MatX J;
  residuals(b, r, &J);
  return 2.0 * J.transpose() * r;
}

bool FinishProblem::withinLimits(const VecX& b) const {
  VecX th(n_), rt(n_);
  // the limits less kLimitMargin, but never less than the line's own range (its end points)
  const VecX end = theta_s_ + S_ * e_;
  auto inside = [&](double s) {
    path(b, s, th, rt);
    for (int j = 0; j < n_; ++j) {
      const std::size_t u = static_cast<std::size_t>(j);
      const double lo = std::min(model_.lower[u] + kLimitMargin, std::min(theta_s_[j], end[j]));
      const double hi = std::max(model_.upper[u] - kLimitMargin, std::max(theta_s_[j], end[j]));
      if (th[j] < lo || th[j] > hi) return false;
    }
    return true;
  };
  const int P = 4 * M_;
  for (int i = 0; i <= P; ++i)
    if (!inside(static_cast<double>(i) / P)) return false;
  for (double s : s_)
    if (!inside(s)) return false;
  return true;
}

FinishPath FinishProblem::solve() {
  FinishPath out;
  const int U = n_ * K_;
  VecX b = VecX::Zero(U), r, r_try;
  MatX J;
  residuals(b, r, K_ > 0 ? &J : nullptr);
  double f = r.squaredNorm();
  out.cost_line = f;  // (b = 0: no bend)
  out.rotation_line = rotation(b);
  double lambda = 1e-3;
  bool fresh = true;  // J is the Jacobian at b
  for (int it = 0; it < options_.max_iterations && U > 0 && f > 0.0; ++it) {
    if (!fresh) residuals(b, r, &J);
    fresh = true;
    ++out.iterations;
    const MatX H = J.transpose() * J;
    const VecX g = J.transpose() * r;
    if (g.norm() <= 1e-14 * std::max(1.0, std::sqrt(f))) break;
    const double scale = std::max(H.diagonal().maxCoeff(), 1e-300);
    bool accepted = false;
    // a few damping levels per Jacobian: each trial costs one residual evaluation only
    for (int trial = 0; trial < 12 && !accepted; ++trial) {
      MatX Hd = H;
      for (int u = 0; u < U; ++u) Hd(u, u) += lambda * scale;  // uniform: a ball in b, not Marquardt's ellipsoid
      const VecX step = -Hd.ldlt().solve(g);
      if (!step.allFinite()) {
        lambda *= 10.0;
        continue;
      }
      const VecX b_try = b + step;
      residuals(b_try, r_try);
      const double f_try = r_try.squaredNorm();
      if (f_try < f && withinLimits(b_try)) {
        const double decrease = f - f_try;
        b = b_try;
        f = f_try;
        r.swap(r_try);
        accepted = true;
        ++out.accepted;
        lambda = std::max(lambda / 5.0, 1e-12);
        fresh = false;
        if (decrease <= 1e-10 * f) it = options_.max_iterations;  // converged
      } else {
        lambda *= 8.0;
      }
    }
    if (!accepted) break;  // no damping level lowers J: a (local) minimum
  }
  out.b = b;
  out.cost = r.head(3 * M_).squaredNorm();
  out.rotation = rotation(b);
  out.coefficients = coefficients(b);
  return out;
}

}  // namespace rnsim
