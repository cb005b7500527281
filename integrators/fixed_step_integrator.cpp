#include "integrators/fixed_step_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "engine/error.hpp"
#include "engine/no_malloc.hpp"

namespace rnsim {

namespace {

// ---- tableaux (row-major a, strictly lower triangular) ----

// explicit Euler: y1 = y0 + h f(t0, y0)
constexpr int kEulerStages = 1;
constexpr double kEulerA[kEulerStages * kEulerStages] = {0.0};
constexpr double kEulerB[kEulerStages] = {1.0};
constexpr double kEulerC[kEulerStages] = {0.0};

// classical fourth-order Runge-Kutta (Kutta 1901; Hairer, Norsett & Wanner, Solving Ordinary
// Differential Equations I, 2nd ed., Table II.1.2, left)
constexpr int kRk4Stages = 4;
constexpr double kRk4A[kRk4Stages * kRk4Stages] = {
    0.0, 0.0, 0.0, 0.0,  // k1 = f(t, y)
    0.5, 0.0, 0.0, 0.0,  // k2 = f(t + h/2, y + h/2 k1)
    0.0, 0.5, 0.0, 0.0,  // k3 = f(t + h/2, y + h/2 k2)
    0.0, 0.0, 1.0, 0.0,  // k4 = f(t + h, y + h k3)
};
constexpr double kRk4B[kRk4Stages] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};
constexpr double kRk4C[kRk4Stages] = {0.0, 0.5, 0.5, 1.0};

constexpr detail::ButcherTableau kEuler{kEulerStages, kEulerA, kEulerB, kEulerC, "euler"};
constexpr detail::ButcherTableau kRk4{kRk4Stages, kRk4A, kRk4B, kRk4C, "rk4"};

// a stop time (or tout) closer than this fraction of dt to a grid point is that grid point
constexpr double kStopSnap = 1e-10;
// root location tolerance relative to the step
constexpr double kRootRelTol = 1e-14;

int sign(double v) { return (v > 0.0) - (v < 0.0); }


}  // namespace

const detail::ButcherTableau& detail::butcherTableau(Method method) {
  if (method == Method::RK4) return kRk4;
  if (method == Method::Euler) return kEuler;
  throw InputError("fixed-step integrator: method must be rk4 or euler, got " + toString(method));
}

FixedStepIntegrator::FixedStepIntegrator(OdeProblem& problem, const IntegratorOptions& options)
    : problem_(problem),
      opt_(options),
      tab_(detail::butcherTableau(options.method)),
      n_(problem.size()),
      nroots_(problem.numRoots()) {
  checkOptions(problem_, opt_);
  // every work array, once
  ya_.setZero(n_);
  fa_.setZero(n_);
  yb_.setZero(n_);
  fb_.setZero(n_);
  ytmp_.setZero(n_);
  k_.setZero(n_, tab_.stages);
  ga_.setZero(nroots_);
  gb_.setZero(nroots_);
  gc_.setZero(nroots_);
  sign_.assign(nroots_, 0);
  troot_.assign(nroots_, 0.0);
  pending_flags_.assign(nroots_, 0);
  fired_.assign(nroots_, 0);
}

// ---- problem calls ----

void FixedStepIntegrator::evalRhs(double t, const double* y, double* f) {
  ++stats_.rhs_evals;
  const int status = problem_.rhs(t, y, f);
  if (status != 0) {
    std::ostringstream os;
    os.precision(17);
    os << tab_.name << ": the RHS returned " << status << " at t = " << t
       << " (a fixed-step method cannot retry with a smaller step)";
    throw NumericalError(os.str());
  }
}

void FixedStepIntegrator::evalRoots(double t, const double* y, double* g) {
  ++stats_.root_evals;
  const int status = problem_.roots(t, y, g);
  if (status != 0) {
    std::ostringstream os;
    os.precision(17);
    os << tab_.name << ": the root function returned " << status << " at t = " << t;
    throw NumericalError(os.str());
  }
}

// ---- interface ----

void FixedStepIntegrator::reset(double t0, const double* y0) {
  if (!std::isfinite(t0)) throw InputError("FixedStepIntegrator::reset: t0 must be finite");
  started_ = false;
  // a zero-length step at t0
  ta_ = tb_ = t0;
  yb_ = Eigen::Map<const Eigen::VectorXd>(y0, n_);
  evalRhs(t0, yb_.data(), fb_.data());
  ya_ = yb_;
  fa_ = fb_;
  // root signs at t0 (a function that is zero at t0 takes the sign of its first nonzero value)
  if (nroots_ > 0) {
    evalRoots(t0, yb_.data(), gb_.data());
    ga_ = gb_;
    for (int i = 0; i < nroots_; ++i) sign_[i] = sign(gb_[i]);
  }
  std::fill(fired_.begin(), fired_.end(), 0);
  root_pending_ = false;
  stop_active_ = false;
  t_base_ = t0;
  k_steps_ = 0;
  stats_.current_time = t0;
  started_ = true;
}

void FixedStepIntegrator::setStopTime(double tstop) {
  if (std::isnan(tstop)) throw InputError("FixedStepIntegrator::setStopTime: tstop is NaN");
  if (std::isinf(tstop)) {
    stop_active_ = false;
    return;
  }
  if (started_ && tstop < tb_) {
    std::ostringstream os;
    os << "FixedStepIntegrator::setStopTime: tstop = " << tstop
       << " is behind the internal time t = " << tb_;
    throw InputError(os.str());
  }
  stop_active_ = true;
  tstop_ = tstop;
}

AdvanceStatus FixedStepIntegrator::advance(double tout, double* y, double* t_reached) {
  if (!started_) throw InputError("FixedStepIntegrator::advance: call reset() first");
  if (!std::isfinite(tout)) throw InputError("FixedStepIntegrator::advance: tout must be finite");
  if (tout < ta_) {
    std::ostringstream os;
    os << "FixedStepIntegrator::advance: tout = " << tout << " is before the current step [" << ta_
       << ", " << tb_ << "] (fixed-step integration runs forward only)";
    throw InputError(os.str());
  }
  try {
    return advanceImpl(tout, y, t_reached);
  } catch (...) {
    started_ = false;  // the step in progress is lost
    throw;
  }
}

AdvanceStatus FixedStepIntegrator::advanceImpl(double tout, double* y, double* t_reached) {
  Eigen::Map<Eigen::VectorXd> yout(y, n_);
  std::fill(fired_.begin(), fired_.end(), 0);
  for (long steps = 0;; ++steps) {
    // a root inside the last step comes first
    if (root_pending_ && t_root_ <= tout) {
      restartAtRoot();
      yout = yb_;
      *t_reached = tb_;
      return AdvanceStatus::RootFound;
    }
    // the stop time, once reached, is reported and cleared
    if (stop_active_ && tb_ == tstop_ && tout >= tstop_) {
      stop_active_ = false;
      yout = yb_;
      *t_reached = tstop_;
      return AdvanceStatus::ReachedTime;
    }
    // tout inside the last step, or past its end by rounding only (the grid point k dt a few ulp
    // short of a tout that is the same point; 1e-10 dt, or 8 ulp of tout when dt is tiny): interpolate (the internal state stays at tb_)
    const double rounding =
        std::max(kStopSnap * opt_.dt, 8.0 * std::numeric_limits<double>::epsilon() * std::abs(tout));
    if (tout <= tb_ || (tout - tb_ <= rounding && !(stop_active_ && tstop_ <= tout))) {
      if (tout == tb_) {
        yout = yb_;
      } else {
        interpolate(tout, y);
      }
      *t_reached = tout;
      return AdvanceStatus::ReachedTime;
    }
    if (steps >= opt_.max_steps) {
      std::ostringstream os;
      os.precision(17);
      os << tab_.name << ": max_steps = " << opt_.max_steps
         << " steps taken before reaching tout = " << tout << " (t = " << tb_ << ")";
      throw NumericalError(os.str());
    }
    if (budget_.exhausted()) throw budget_.error(tb_);
    step();
    // a step without a root: its end is on the path (outside step()'s no-allocation scope, which
    // is the integrator's own promise)
    if (observer_ != nullptr && !root_pending_) observer_->stepEnd(tb_, yb_.data());
  }
}

void FixedStepIntegrator::rootInfo(int* flags) const {
  std::copy(fired_.begin(), fired_.end(), flags);
}

// ---- stepping ----

void FixedStepIntegrator::step() {
  [[maybe_unused]] NoMallocScope no_malloc;
  // the end of the last step is the start of this one
  ta_ = tb_;
  ya_.swap(yb_);
  fa_.swap(fb_);
  ga_.swap(gb_);

  // next grid point, or the stop time if it comes first
  const double dt = opt_.dt;
  double t_next = t_base_ + static_cast<double>(k_steps_ + 1) * dt;
  const bool to_stop = stop_active_ && t_next >= tstop_ - kStopSnap * dt;
  if (to_stop) t_next = tstop_;
  const double h = t_next - ta_;

  // stages: k_0 = f(ta, ya) is known from the last step
  k_.col(0) = fa_;
  for (int i = 1; i < tab_.stages; ++i) {
    ytmp_ = ya_;
    for (int j = 0; j < i; ++j) {
      const double aij = tab_.a[i * tab_.stages + j];
      if (aij != 0.0) ytmp_.noalias() += (h * aij) * k_.col(j);
    }
    evalRhs(ta_ + tab_.c[i] * h, ytmp_.data(), k_.col(i).data());
  }

  // solution and derivative at the step end
  yb_ = ya_;
  for (int i = 0; i < tab_.stages; ++i) yb_.noalias() += (h * tab_.b[i]) * k_.col(i);
  tb_ = t_next;
  evalRhs(tb_, yb_.data(), fb_.data());

  ++stats_.steps;
  stats_.last_step = h;
  stats_.current_time = tb_;
  if (to_stop) {
    t_base_ = tstop_;
    k_steps_ = 0;
  } else {
    ++k_steps_;
  }
  if (nroots_ > 0) detectRoots();
}

void FixedStepIntegrator::interpolate(double t, double* out) const {
  [[maybe_unused]] NoMallocScope no_malloc;
  Eigen::Map<Eigen::VectorXd> y(out, n_);
  const double h = tb_ - ta_;
  if (h == 0.0) {
    y = yb_;
    return;
  }
  // cubic Hermite basis on s = (t - ta) / h
  const double s = (t - ta_) / h, s2 = s * s, s3 = s2 * s;
  const double h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
  const double h10 = s3 - 2.0 * s2 + s;
  const double h01 = -2.0 * s3 + 3.0 * s2;
  const double h11 = s3 - s2;
  y = h00 * ya_ + (h10 * h) * fa_ + h01 * yb_ + (h11 * h) * fb_;
}

// ---- roots ----

void FixedStepIntegrator::detectRoots() {
  evalRoots(tb_, yb_.data(), gb_.data());
  const double h = tb_ - ta_;
  const double tol =
      std::max(kRootRelTol * std::abs(h), 8.0 * std::numeric_limits<double>::epsilon() *
                                              std::max(std::abs(ta_), std::abs(tb_)));

  // components whose sign changed over the step, each located on the interpolant
  double t_first = std::numeric_limits<double>::infinity();
  bool any = false;
  for (int i = 0; i < nroots_; ++i) {
    pending_flags_[i] = 0;
    if (sign_[i] == 0 || sign(gb_[i]) == sign_[i]) continue;
    troot_[i] = locateRoot(i, tol);
    t_first = std::min(t_first, troot_[i]);
    pending_flags_[i] = -sign_[i];  // marked; confirmed below
    any = true;
  }
  if (!any) {
    // no event: adopt the sign of components that were zero so far
    for (int i = 0; i < nroots_; ++i) {
      if (sign_[i] == 0) sign_[i] = sign(gb_[i]);
    }
    return;
  }

  // the earliest root, together with every component within tol of it
  for (int i = 0; i < nroots_; ++i) {
    if (pending_flags_[i] != 0 && troot_[i] > t_first + tol) pending_flags_[i] = 0;
  }
  root_pending_ = true;
  t_root_ = t_first;
}

double FixedStepIntegrator::locateRoot(int i, double tol) {
  // bracket [a, b]: g_i has sign sign_[i] (or is zero, at a restart) at a and not at b
  double a = ta_, b = tb_;
  double fa = ga_[i], fb = gb_[i];
  if (fb == 0.0) return b;
  const int sa = sign_[i];
  if (sign(fa) != sa) fa = 0.0;  // no usable value at a: bisect until one is found
  int side = 0;                  // which end moved last: -1 = a, +1 = b
  int stalls = 0;
  double width = b - a;
  for (int it = 0; it < 200 && b - a > tol; ++it) {
    // Illinois regula falsi, bisection when the bracket does not shrink or fa is unusable
    double c = (fa != 0.0 && stalls < 2) ? b - fb * (b - a) / (fb - fa) : 0.5 * (a + b);
    c = std::min(std::max(c, a + 0.5 * tol), b - 0.5 * tol);
    interpolate(c, ytmp_.data());
    evalRoots(c, ytmp_.data(), gc_.data());
    const double fc = gc_[i];
    if (fc == 0.0) return c;
    if (sign(fc) == sa) {
      a = c;
      fa = fc;
      if (side == -1) fb *= 0.5;
      side = -1;
    } else {
      b = c;
      fb = fc;
      if (side == +1) fa *= 0.5;
      side = +1;
    }
    stalls = (b - a > 0.5 * width) ? stalls + 1 : 0;
    width = b - a;
  }
  return b;  // the end past the crossing
}

void FixedStepIntegrator::restartAtRoot() {
  // root state from the interpolant, then a zero-length step there
  interpolate(t_root_, ytmp_.data());
  ta_ = tb_ = t_root_;
  yb_ = ytmp_;
  ya_ = ytmp_;
  evalRhs(tb_, yb_.data(), fb_.data());
  fa_ = fb_;
  evalRoots(tb_, yb_.data(), gb_.data());
  for (int i = 0; i < nroots_; ++i) {
    if (pending_flags_[i] != 0) {
      // fired: the sign after the crossing; a value still on the old side (within tol) counts as 0
      sign_[i] = pending_flags_[i];
      if (sign(gb_[i]) == -sign_[i]) gb_[i] = 0.0;
    } else if (sign_[i] == 0) {
      sign_[i] = sign(gb_[i]);
    }
  }
  ga_ = gb_;
  std::copy(pending_flags_.begin(), pending_flags_.end(), fired_.begin());
  root_pending_ = false;
  t_base_ = t_root_;
  k_steps_ = 0;
  stats_.current_time = tb_;
}

}  // namespace rnsim
