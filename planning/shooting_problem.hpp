#pragma once
/// \file shooting_problem.hpp
/// The shooting's ODE with its forward sensitivities (planning internal: solveShooting's, not a
/// public API), with its forward sensitivities and the adjoint method's right-hand sides. In s in
/// [0, 1] (one segment with tf = 1):
///   theta' = f(s, theta; c) = P(theta) zeta'(s; c),   zeta'(s; c) = g(s) sum_k c_k P_k(2s - 1),
///   S_i' = (df/dtheta) S_i + g(s) P_k(2s - 1) P(theta) e_j,   i = k N + j.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "engine/reactionless_ode.hpp"
#include "integrators/adjoint_integrator.hpp"
#include "integrators/ode_problem.hpp"
#include "integrators/sensitivity_integrator.hpp"

namespace rnsim::detail {

// dtheta/ds = P(theta) zeta'(s; c) on s in [0, 1] (the segment with tf = 1), with the forward
// sensitivities to c: S_i' = (df/dtheta) S_i + g(s) P_k(2s - 1) P(theta) e_j, i = k N + j
class ShootingProblem final : public SensitivityProblem, public AdjointProblem {
 public:
  ShootingProblem(const Model& model, const ReactionlessOptions& options, int modes, const VecX& goal, int segments = 1)
      : ode_(model, options),
        n_(model.njoints),
        modes_(modes),
        segments_(segments),
        goal_(goal),
        y_(VecX::Zero(7 + model.njoints)),
        ydot_(VecX::Zero(7 + model.njoints)),
        f0_(VecX::Zero(model.njoints)),
        unit_(VecX::Zero(model.njoints)),
        column_(VecX::Zero(model.njoints)),
        pert_(VecX::Zero(model.njoints)),
        J_(MatX::Zero(model.njoints, model.njoints)),
        P_(MatX::Zero(model.njoints, model.njoints)),
        jacobian_theta_(VecX::Zero(model.njoints)) {
    y_[3] = 1.0;  // the base at rest at the origin: the joint law ignores the base pose
  }

  /// df/dtheta analytic (ReactionlessOde::ratesJacobian, the default) or by forward differences
  /// (N more right-hand sides per sensitivity call; the reference the tests compare with)
  enum class StateJacobian { Analytic, ForwardDifferences };
  void setStateJacobian(StateJacobian method) {
    state_jacobian_ = method;
    jacobian_valid_ = false;
  }

  void setCoefficients(const MatX& c) {
    ode_.setSegmentModes(0.0, 1.0, c, goal_);
    jacobian_valid_ = false;
  }

  /// Several segments solved together (the constructor's segments, PlanConfig::shooting_segments):
  /// the parameters are every segment's coefficients, segment after segment, and the one
  /// integrated now (active, with setCoefficients' c its own) drives only its block; the other
  /// columns of S follow (df/dtheta) S alone, carried from one segment's integration to the next
  void setActiveSegment(int segment) { active_ = segment; }

  /// the constant drive that holds theta still (ReactionlessOde::holdingDrive)
  void holdingDrive(const Eigen::Ref<const VecX>& theta, Eigen::Ref<VecX> out) const { ode_.holdingDrive(theta, out); }

  /// P(theta), column by column (the projection is linear in zeta')
  void projector(const Eigen::Ref<const VecX>& theta, MatX& P) {
    for (int j = 0; j < n_; ++j) {
      unit_.setZero();
      unit_[j] = 1.0;
      ode_.project(theta, unit_, P.col(j));
    }
  }

  int size() const override { return n_; }
  int numParameters() const override { return segments_ * n_ * (modes_ + 1); }
  long rhsCalls() const { return rhs_calls_; }

  int rhs(double s, const double* theta, double* theta_dot) override {
    evaluate(s, theta, theta_dot);
    return 0;
  }

  int sensitivityRhs(double s, const double* theta, const double* theta_dot, const double* const* S,
                     double* const* Sdot) override {
    jacobianAt(s, theta, theta_dot);
    const int block = n_ * (modes_ + 1);
    for (int i = 0; i < segments_ * block; ++i) {
      if (i / block == active_) continue;
      Eigen::Map<VecX>(Sdot[i], n_).noalias() = J_ * Eigen::Map<const VecX>(S[i], n_);
    }
    for (int k = 0; k <= modes_; ++k) {
      const double w = modeWeight(k, s);
      for (int j = 0; j < n_; ++j) {
        const int i = active_ * block + k * n_ + j;
        Eigen::Map<VecX> out(Sdot[i], n_);
        out.noalias() = J_ * Eigen::Map<const VecX>(S[i], n_);
        out += w * P_.col(j);
      }
    }
    return 0;
  }

  // the adjoint method (integrators/adjoint_integrator.hpp): Lambda' = -(df/dtheta)^T Lambda,
  // and the quadratures' integrand -lambda_r^T g(s) P_k(2s - 1) P(theta) e_j, i.e. the block k
  // of -g(s) P_k(2s - 1) Lambda^T P(theta) (m x N), i = k N + j
  int adjointRhs(double s, const double* theta, int m, const double* Lambda, double* Lambda_dot) override {
    jacobianAt(s, theta, nullptr);
    Eigen::Map<MatX>(Lambda_dot, n_, m).noalias() = -J_.transpose() * Eigen::Map<const MatX>(Lambda, n_, m);
    return 0;
  }
  int quadratureRhs(double s, const double* theta, int m, const double* Lambda, double* q_dot) override {
    jacobianAt(s, theta, nullptr);
    if (lambda_p_.rows() != m) lambda_p_.resize(m, n_);  // once: m is the same on every call
    lambda_p_.noalias() = Eigen::Map<const MatX>(Lambda, n_, m).transpose() * P_;
    for (int k = 0; k <= modes_; ++k)
      Eigen::Map<MatX>(q_dot + static_cast<std::ptrdiff_t>(k) * m * n_, m, n_) = -modeWeight(k, s) * lambda_p_;
    return 0;
  }

 private:
  // g(s) P_k(2s - 1)
  double modeWeight(int k, double s) const {
    const double g = (s <= 0.0 || s >= 1.0) ? 0.0 : 30.0 * s * s * (1.0 - s) * (1.0 - s);
    return g * ReactionlessOde::legendre(k, 2.0 * s - 1.0);
  }

  // J_ = df/dtheta and P_ = P(theta) at (s, theta) (theta_dot: f there, or null). The staggered
  // corrector calls again at the same (s, theta) with other S, and the adjoint's quadratures at
  // the adjoint's (s, theta): J and P are the same bits, kept from the last call
  void jacobianAt(double s, const double* theta, const double* theta_dot) {
    const Eigen::Map<const VecX> th(theta, n_);
    if (jacobian_valid_ && s == jacobian_s_ && th == jacobian_theta_) return;
    computeJacobian(s, th, theta_dot);
    jacobian_valid_ = true;
    jacobian_s_ = s;
    jacobian_theta_ = th;
  }

  void computeJacobian(double s, const Eigen::Map<const VecX>& th, const double* theta_dot) {
    if (state_jacobian_ == StateJacobian::Analytic) {
      ode_.ratesJacobian(s, th, J_, &P_);  // P from the same factorisation
      return;
    }
    projector(th, P_);  // at theta's kinematics, which the right-hand side has just evaluated
    // df/dtheta by forward differences, one column per joint
    if (theta_dot)
      f0_ = Eigen::Map<const VecX>(theta_dot, n_);
    else
      evaluate(s, th.data(), f0_.data());
    VecX& pert = pert_;
    pert = th;
    for (int j = 0; j < n_; ++j) {
      const double h = 1.4901161193847656e-8 * std::max(1.0, std::abs(th[j]));  // sqrt(eps) scaled
      pert[j] = th[j] + h;
      const double step = pert[j] - th[j];  // the increment as represented
      evaluate(s, pert.data(), column_.data());
      J_.col(j) = (column_ - f0_) / step;
      pert[j] = th[j];
    }
  }

  void evaluate(double s, const double* theta, double* theta_dot) {
    y_.tail(n_) = Eigen::Map<const VecX>(theta, n_);
    ode_.rates(s, y_.data(), ydot_.data());
    Eigen::Map<VecX>(theta_dot, n_) = ydot_.tail(n_);
    ++rhs_calls_;
  }

  ReactionlessOde ode_;
  int n_, modes_;
  int segments_ = 1, active_ = 0;  // the constructor's segments, setActiveSegment
  VecX goal_, y_, ydot_, f0_, unit_, column_, pert_;
  MatX J_, P_, lambda_p_;
  VecX jacobian_theta_;  // the (s, theta) of J_ and P_ when jacobian_valid_
  double jacobian_s_ = 0.0;
  bool jacobian_valid_ = false;
  StateJacobian state_jacobian_ = StateJacobian::Analytic;
  long rhs_calls_ = 0;
};

// the same ODE without sensitivities (the end point alone, for the geodesic acceleration); with
// limits, one root function per limited joint: its distance to the nearer limit widened by
// kLimitEventSlack, as the timed plan's joint-limit event (engine/reactionless_ode.cpp), so that
// a path between the solve's limit samples is checked as the timed run will check it
class EndPointOde final : public OdeProblem {
 public:
  explicit EndPointOde(ShootingProblem& p) : p_(p) {}
  EndPointOde(ShootingProblem& p, std::vector<int> joints, std::vector<double> lower, std::vector<double> upper)
      : p_(p), joints_(std::move(joints)), lower_(std::move(lower)), upper_(std::move(upper)) {}
  int size() const override { return p_.size(); }
  int rhs(double t, const double* y, double* ydot) override { return p_.rhs(t, y, ydot); }
  int numRoots() const override { return static_cast<int>(joints_.size()); }
  int roots(double /*t*/, const double* y, double* g) override {
    for (std::size_t l = 0; l < joints_.size(); ++l) {
      const double v = y[joints_[l]];
      g[l] = std::min(v - lower_[l] + kLimitEventSlack * std::max(1.0, std::abs(lower_[l])),
                      upper_[l] - v + kLimitEventSlack * std::max(1.0, std::abs(upper_[l])));
    }
    return 0;
  }

 private:
  ShootingProblem& p_;
  std::vector<int> joints_;
  std::vector<double> lower_, upper_;
};

}  // namespace rnsim::detail
