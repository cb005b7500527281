#include "planning/shooting.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/SVD>

#include "engine/crba.hpp"
#include "engine/error.hpp"
#include "engine/goal_error.hpp"
#include "engine/kinematics.hpp"
#include "integrators/adjoint_integrator.hpp"
#include "integrators/sensitivity_integrator.hpp"
#include "planning/shooting_problem.hpp"

namespace rnsim {

using detail::EndPointOde;
using detail::ShootingProblem;

namespace {

// the integrator of the solve: the shooting's tolerances, adams unless bdf
IntegratorOptions shootingIntegrator(const PlanConfig& cfg) {
  IntegratorOptions o = shootingIntegratorOptions(cfg.integrator);
  if (o.method != Method::BDF) {
    o.method = Method::Adams;
    o.nonlinear = NonlinearSolverKind::FixedPoint;
  }
  o.projection = false;
  o.atol_vector.clear();
  return o;
}

}  // namespace

IntegratorOptions shootingIntegratorOptions(const IntegratorOptions& plan) {
  IntegratorOptions o = plan;
  o.rtol = std::min(o.rtol, 1e-12);
  o.atol = std::min(o.atol, 1e-14);
  for (double& a : o.atol_vector) a = std::min(a, 1e-14);
  return o;
}

namespace {

double maxAbs(const VecX& v) { return v.size() == 0 ? 0.0 : v.cwiseAbs().maxCoeff(); }

// What the end point must satisfy: residual rows r(theta(1)), their derivative dr/dtheta, and the
// error the tolerance applies to
class EndCondition {
 public:
  virtual ~EndCondition() = default;
  virtual int rows() const = 0;
  virtual void evaluate(const VecX& theta, VecX& r, MatX* dr) = 0;
  virtual double error(const VecX& r) const = 0;
};

// joint goal: r = theta_j - goal_j over the joints that mimic none (a follower's row would be a
// multiple of its leader's: a rank the motion cannot have) and that the projection lets move at
// the start (row j of P(q0) not zero: a frozen block's joints and those in no block stay still, so
// their rows would be zero rows of the Jacobian), max-abs. The joints left out keep their start
// (with angular coupling a frozen block's rank could drop at an isolated pose on the way, and its
// joints move a little there): unreachableError(theta) is how far their goals are from theta
class JointGoal final : public EndCondition {
 public:
  JointGoal(const Model& model, VecX goal, const MatX& P0) : goal_(std::move(goal)) {
    for (int j = 0; j < model.njoints; ++j) {
      if (model.mimic_leader[j] >= 0) continue;
      if (P0.row(j).cwiseAbs().maxCoeff() > 0.0)
        joints_.push_back(j);
      else
        left_out_.push_back(j);
    }
  }
  double unreachableError(const VecX& theta) const {
    double e = 0.0;
    for (const int j : left_out_) e = std::max(e, std::abs(goal_[j] - theta[j]));
    return e;
  }
  int rows() const override { return static_cast<int>(joints_.size()); }
  void evaluate(const VecX& theta, VecX& r, MatX* dr) override {
    const int m = rows();
    r.resize(m);
    if (dr) dr->setZero(m, theta.size());
    for (int i = 0; i < m; ++i) {
      const int j = joints_[static_cast<std::size_t>(i)];
      r[i] = theta[j] - goal_[j];
      if (dr) (*dr)(i, j) = 1.0;
    }
  }
  double error(const VecX& r) const override { return maxAbs(r); }

 private:
  VecX goal_;
  std::vector<int> joints_, left_out_;
};

// Cartesian goals in the base frame (kinematics with the base at the origin, as the planner ODE
// evaluates them): per goal 3 position rows p - p*, and 3 orientation rows, the rotation vector
// of R R*^T (base axes); dr/dtheta from the frame Jacobians (the angular rows exact at the goal).
// With com_relative, p is taken relative to the system's centre of mass g(theta), p - g - p*, and
// its rows' Jacobian less g's (F_lin / M: the linear momentum per unit joint rate with the base
// at rest): world goals (solveGoals)
class CartesianGoal final : public EndCondition {
 public:
  CartesianGoal(const Model& model, const std::vector<EndEffectorGoal>& goals, bool com_relative = false)
      : model_(model), ws_(model, /*mass_matrix=*/false), goals_(goals), J_(6, model.nv()),
        com_relative_(com_relative) {
    for (const EndEffectorGoal& g : goals_) {
      frames_.push_back(endEffectorFrame(model, g.name));
      rows_ += g.has_orientation ? 6 : 3;
    }
  }
  int rows() const override { return rows_; }
  void evaluate(const VecX& theta, VecX& r, MatX* dr) override {
    const int n = model_.njoints;
    forwardKinematics(model_, ws_, BasePose{}, theta);
    if (com_relative_ && dr) computeCompositeInertia(model_, ws_);
    r.resize(rows_);
    if (dr) dr->resize(rows_, n);
    int row = 0;
    for (std::size_t e = 0; e < goals_.size(); ++e) {
      const EndEffectorGoal& g = goals_[e];
      const Pose X = framePose(model_, ws_, frames_[e]);
      r.segment<3>(row) = X.p - g.position;
      if (com_relative_) r.segment<3>(row) -= ws_.g;
      if (dr) frameJacobian(model_, ws_, frames_[e], J_);
      if (dr) dr->middleRows(row, 3) = J_.block(0, 6, 3, n);
      if (dr && com_relative_)
        for (int j = 0; j < n; ++j) dr->block(row, j, 3, 1) -= ws_.F[j].head<3>() / ws_.M;
      row += 3;
      if (g.has_orientation) {
        const Eigen::AngleAxisd aa(Mat3(X.R * rotationFromQuaternion(g.quaternion).transpose()));
        r.segment<3>(row) = aa.angle() * aa.axis();
        if (dr) dr->middleRows(row, 3) = J_.block(3, 6, 3, n);
        row += 3;
      }
    }
  }
  // the largest position distance and orientation angle (m and rad)
  double error(const VecX& r) const override {
    double e = 0.0;
    for (int row = 0; row < rows_; row += 3) e = std::max(e, r.segment<3>(row).norm());
    return e;
  }

 private:
  const Model& model_;
  Workspace ws_;
  std::vector<EndEffectorGoal> goals_;
  std::vector<int> frames_;
  Mat6X J_;
  bool com_relative_ = false;
  int rows_ = 0;
};

// World-frame goals as the solve's: the base keeps its attitude R0 and, with the momentum zero
// from rest, the system's centre of mass stays at g_w (its world position at the start), so an
// end effector at base-frame p(theta) is at g_w + R0 (p(theta) - g(theta)) in the world: the goal
// p_w becomes p - g = R0^T (p_w - g_w) (CartesianGoal's com_relative), the orientation R_w
// becomes R0^T R_w. Base-frame goals are returned as given.
std::vector<EndEffectorGoal> solveGoals(const Model& model, const std::vector<EndEffectorGoal>& given, EeFrame frame,
                                        const BasePose& base, const Eigen::Ref<const VecX>& q0) {
  if (frame == EeFrame::Base) return given;
  const Mat3 R0 = rotationFromQuaternion(base.quaternion.normalized());
  Workspace ws(model, /*mass_matrix=*/false);
  forwardKinematics(model, ws, BasePose{base.position, base.quaternion.normalized()}, q0);
  const Vec3 g_world = base.position + ws.g;  // ws.g: from the base origin, world axes
  std::vector<EndEffectorGoal> goals = given;
  for (EndEffectorGoal& g : goals) {
    g.position = R0.transpose() * (g.position - g_world);
    if (g.has_orientation)
      g.quaternion = quaternionFromRotation(R0.transpose() * rotationFromQuaternion(g.quaternion));
  }
  return goals;
}

std::vector<EndEffectorGoal> solveGoals(const Model& model, const PlanConfig& cfg) {
  return solveGoals(model, cfg.ee_goals, cfg.ee_frame, cfg.base, Eigen::Map<const VecX>(cfg.q0.data(), model.njoints));
}

struct Shooter {
  // a joint whose path crosses a limit, and which one
  struct Crossing {
    int joint = -1;  // none
    bool upper = false;
  };
  Shooter(const Model& model, const PlanConfig& cfg)
      : n(model.njoints),
        np(model.njoints * (cfg.modes + 1) * cfg.shooting_segments),
        segments(cfg.shooting_segments),
        q0(Eigen::Map<const VecX>(cfg.q0.data(), model.njoints)),
        problem(model, cfg.reactionlessOptions(model), cfg.modes, Eigen::Map<const VecX>(cfg.qf.data(), model.njoints),
                cfg.shooting_segments),
        options(shootingIntegrator(cfg)),
        integ(problem, options),
        plain_ode(problem),
        plain(makeIntegrator(plain_ode, options)) {
    if (cfg.ee_goals.empty()) {
      MatX P0(n, n);
      problem.projector(q0, P0);
      auto goal = std::make_unique<JointGoal>(model, Eigen::Map<const VecX>(cfg.qf.data(), n), P0);
      joint_goal = goal.get();
      condition = std::move(goal);
    } else
      condition = std::make_unique<CartesianGoal>(model, solveGoals(model, cfg), cfg.ee_frame == EeFrame::World);
    // one adjoint vector per residual row: Lambda(1) = (dr/dtheta)^T gives dr/dc directly; one
    // segment only (several segments carry forward sensitivities across their ends)
    if (cfg.shooting_adjoint && cfg.shooting_segments == 1 && condition->rows() > 0)
      adjoint = std::make_unique<AdjointIntegrator>(problem, condition->rows(), options);
    // the joint limits along the path: the box shrunk by kLimitMargin (at most a tenth of a
    // short range, a slider's), never past the start or a joint goal (a goal near its limit keeps
    // its row at zero there)
    lo_box = VecX::Constant(n, -std::numeric_limits<double>::infinity());
    hi_box = -lo_box;
    if (cfg.shooting_limits)
      for (int j = 0; j < n; ++j) {
        if (!std::isfinite(model.lower[j]) && !std::isfinite(model.upper[j])) continue;
        const double a = cfg.ee_goals.empty() ? std::min(q0[j], cfg.qf[j]) : q0[j];
        const double b = cfg.ee_goals.empty() ? std::max(q0[j], cfg.qf[j]) : q0[j];
        const double margin = std::min(kLimitMargin, 0.1 * (model.upper[j] - model.lower[j]));
        lo_box[j] = std::min(model.lower[j] + margin, a);
        hi_box[j] = std::max(model.upper[j] - margin, b);
        lower.push_back(model.lower[j]);
        upper.push_back(model.upper[j]);
        limited.push_back(j);
      }
    limits = !limited.empty();
    if (limits) {
      limit_ode = std::make_unique<EndPointOde>(problem, limited, lower, upper);
      for (int i = 1; i <= kLimitSamples; ++i) ts.push_back(static_cast<double>(i) / (kLimitSamples + 1));
      Ys.resize(n, segments * (kLimitSamples + 1));
      Ss.resize(n, static_cast<Eigen::Index>(np) * segments * (kLimitSamples + 1));
      active.reserve(static_cast<std::size_t>(Ys.cols()) * limited.size());  // scanLimits allocates nothing
    }
  }

  // the samples' joint angles beyond the shrunk box: active rows (sample, joint, excess), and how
  // far the samples are beyond the limits themselves (crossing: the joint farthest beyond)
  void scanLimits() {
    active.clear();
    excess = 0.0;
    crossing = {};
    if (!limits) return;
    for (Eigen::Index k = 0; k < Ys.cols(); ++k)
      for (std::size_t l = 0; l < limited.size(); ++l) {
        const int j = limited[l];
        const double v = Ys(j, k);
        const double e = v > hi_box[j] ? v - hi_box[j] : (v < lo_box[j] ? v - lo_box[j] : 0.0);
        if (e != 0.0 || !std::isfinite(v)) active.push_back({static_cast<int>(k), j, std::isfinite(v) ? e : 1e300});
        if (v - upper[l] > excess || lower[l] - v > excess) crossing = {j, v - upper[l] > lower[l] - v};
        excess = std::max({excess, v - upper[l], lower[l] - v});
      }
  }
  int ns() const { return limits ? kLimitSamples : 0; }
  double* sampleY(int k) { return limits ? Ys.col(k * (kLimitSamples + 1)).data() : nullptr; }
  double* sampleS(int k) {
    return limits ? Ss.data() + static_cast<std::ptrdiff_t>(k) * (kLimitSamples + 1) * np * n : nullptr;
  }
  // the end of segment k as its last sample
  void endSample(int k, const VecX& theta, const MatX* S) {
    if (!limits) return;
    const int col = k * (kLimitSamples + 1) + kLimitSamples;
    Ys.col(col) = theta;
    if (S) std::copy(S->data(), S->data() + static_cast<std::ptrdiff_t>(n) * np, Ss.data() + static_cast<std::ptrdiff_t>(col) * np * n);
  }
  // r and G extended by the active limit rows (their Jacobian rows from the samples' sensitivities)
  void appendLimitRows(VecX& r, MatX* G) {
    if (active.empty()) return;
    const Eigen::Index m0 = r.size();
    r.conservativeResize(m0 + static_cast<Eigen::Index>(active.size()));
    if (G) G->conservativeResize(r.size(), np);
    for (std::size_t a = 0; a < active.size(); ++a) {
      r[m0 + static_cast<Eigen::Index>(a)] = active[a].e;
      if (G)
        for (int i = 0; i < np; ++i)
          (*G)(m0 + static_cast<Eigen::Index>(a), i) =
              Ss(active[a].joint, (static_cast<Eigen::Index>(active[a].sample) * np + i));
    }
  }

  // whether the path of drive c leaves the joint limits anywhere, checked as the timed plan's
  // joint-limit event checks it (a root of each joint's distance to its limits, widened by
  // kLimitEventSlack), at the solve's own tolerance; the samples alone miss a path that crosses
  // and returns between two of them. theta_end: the path's end from that integration; crossed: the
  // joint whose root fired first, and which limit
  bool crossesALimit(const MatX& c, VecX* theta_end = nullptr, Crossing* crossed = nullptr) {
    if (!limits) return false;
    IntegratorOptions o = options;
    o.rtol = tight_rtol;
    o.atol = tight_atol;
    std::unique_ptr<Integrator> check = makeIntegrator(*limit_ode, o);
    VecX theta = q0;
    for (int k = 0; k < segments; ++k) {
      driveSegment(c, k);
      check->reset(0.0, theta.data());
      check->setStopTime(1.0);
      double t = 0.0;
      ++integrations;
      try {
        if (check->advance(1.0, theta.data(), &t) == AdvanceStatus::RootFound) {
          if (crossed) {
            std::vector<int> flags(limited.size());
            check->rootInfo(flags.data());
            for (std::size_t l = 0; l < limited.size(); ++l)
              if (flags[l] != 0) {
                const int j = limited[l];
                *crossed = {j, upper[l] - theta[j] < theta[j] - lower[l]};
                break;
              }
          }
          return true;
        }
      } catch (const WallBudgetError&) {
        throw;
      } catch (const NumericalError&) {
        return true;  // a path the check cannot integrate (its step cap) is not claimed inside
      }
    }
    if (theta_end) *theta_end = theta;
    return false;
  }

  // the end-point-only integrations (the geodesic acceleration's) take at most max_steps too
  void capPlainSteps(long max_steps) {
    options.max_steps = max_steps;
    plain = makeIntegrator(plain_ode, options);
  }

  // the tolerances of the next integrations (both kinds): rtol, and atol in the same ratio to it
  // as the solve's own
  void setTolerance(double rtol) {
    if (rtol == current_rtol) return;
    current_rtol = rtol;
    options.rtol = rtol;
    options.atol = rtol * tight_atol / tight_rtol;
    integ.setTolerances(options.rtol, options.atol);
    if (adjoint) adjoint->setTolerances(options.rtol, options.atol);
    plain = makeIntegrator(plain_ode, options);
  }

  // segment k's drive of c: its share of the columns (several segments: one block each, in order;
  // one segment: all of them, shootingEndPoint's callers may give other modes than cfg's)
  void driveSegment(const MatX& c, int k) {
    problem.setActiveSegment(k);
    const Eigen::Index cols = c.cols() / segments;
    problem.setCoefficients(c.middleCols(k * cols, cols));
  }

  // theta(1; c) alone (several segments: at the end of the last, each starting where the last ended)
  VecX endPointOnly(const MatX& c) {
    VecX theta = q0;
    for (int k = 0; k < segments; ++k) {
      driveSegment(c, k);
      plain->reset(0.0, theta.data());
      plain->setStopTime(1.0);
      double t = 0.0;
      for (int i = 0; i < ns(); ++i) {
        plain->advance(ts[static_cast<std::size_t>(i)], theta.data(), &t);
        Ys.col(k * (kLimitSamples + 1) + i) = theta;
      }
      plain->advance(1.0, theta.data(), &t);
      endSample(k, theta, nullptr);
    }
    ++integrations;
    return theta;
  }

  // theta(1; c) and its Jacobian into S (N x np); several segments: S carried from each to the next
  VecX endPoint(const MatX& c, MatX& S) {
    VecX theta = q0;
    S.setZero(n, np);
    for (int k = 0; k < segments; ++k) {
      driveSegment(c, k);
      integ.integrate(0.0, 1.0, theta.data(), S.data(), ns(), ts.data(), sampleY(k), sampleS(k));
      endSample(k, theta, &S);
    }
    ++integrations;
    return theta;
  }

  // the adjoint method: theta(1; c), r there and dr/dc into G, from Lambda(1) = (dr/dtheta)^T
  VecX residualByAdjoints(const MatX& c, MatX& G, VecX& theta) {
    problem.setCoefficients(c);
    theta = q0;
    adjoint->forward(0.0, 1.0, theta.data(), ns(), ts.data(), sampleY(0));
    ++integrations;
    endSample(0, theta, nullptr);
    VecX r;
    scanLimits();
    if (!active.empty()) {
      // a limit row: its Jacobian from forward sensitivities at the samples, and so the end's
      theta = endPoint(c, S_);
      condition->evaluate(theta, r, &dr_);
      G.noalias() = dr_ * S_;
      scanLimits();
      return r;
    }
    condition->evaluate(theta, r, &dr_);
    lambda_end_ = dr_.transpose();
    G.resize(r.size(), np);
    adjoint->backward(lambda_end_.data(), G.data());
    return r;
  }
  long lastSteps() const { return adjoint ? adjoint->forwardSteps() : integ.stats().steps; }
  void setMaxSteps(long max_steps) {
    integ.setMaxSteps(max_steps);
    if (adjoint) adjoint->setMaxSteps(max_steps);
    capPlainSteps(max_steps);
  }

  // the residual at theta(1; c) and, with G, its Jacobian dr/dc = dr/dtheta S
  // (rows(): the end condition's), then the active limit rows: the samples' excess over the
  // shrunk box (scanLimits)
  VecX residual(const MatX& c, MatX* G, VecX* theta_end = nullptr) {
    VecX r;
    if (G && adjoint) {
      VecX theta;
      r = residualByAdjoints(c, *G, theta);
      if (theta_end) *theta_end = theta;
    } else if (G) {
      const VecX theta = endPoint(c, S_);
      condition->evaluate(theta, r, &dr_);
      G->noalias() = dr_ * S_;
      if (theta_end) *theta_end = theta;
      scanLimits();
    } else {
      const VecX theta = endPointOnly(c);
      condition->evaluate(theta, r, nullptr);
      if (theta_end) *theta_end = theta;
      scanLimits();
    }
    appendLimitRows(r, G);
    return r;
  }

  int n, np, segments;
  VecX q0;
  ShootingProblem problem;
  IntegratorOptions options;
  SensitivityIntegrator integ;
  EndPointOde plain_ode;
  std::unique_ptr<Integrator> plain;
  std::unique_ptr<EndPointOde> limit_ode;  // with the limits' root functions (crossesALimit)
  std::unique_ptr<EndCondition> condition;
  std::unique_ptr<AdjointIntegrator> adjoint;  // the Jacobian by adjoints instead of integ
  MatX S_, dr_, lambda_end_;
  double tight_rtol = options.rtol, tight_atol = options.atol;  // the solve's tolerances
  double current_rtol = options.rtol;
  long integrations = 0;
  const JointGoal* joint_goal = nullptr;  ///< joint goals: condition, with the joints left out
  // joint limits along the path (PlanConfig::shooting_limits): kLimitSamples samples inside each
  // segment and its end; the joints with limits, their limits and the shrunk box
  static constexpr int kLimitSamples = 15;
  static constexpr double kLimitMargin = 0.05;
  struct LimitRow {
    int sample, joint;
    double e;
  };
  bool limits = false;
  std::vector<double> ts, lower, upper;
  std::vector<int> limited;
  VecX lo_box, hi_box;
  MatX Ys, Ss;  // the samples' theta (n x samples) and sensitivities (n x np per sample)
  std::vector<LimitRow> active;
  double excess = 0.0;  // the samples' largest distance beyond a limit (0 inside)
  Crossing crossing;    // the joint of excess, beyond its upper or lower limit
};

}  // namespace

std::vector<LineTarget> lineTargets(const Model& model, const std::vector<EndEffectorGoal>& goals, EeFrame frame,
                                    const BasePose& base, const Eigen::Ref<const VecX>& q0) {
  const std::vector<EndEffectorGoal> solve = solveGoals(model, goals, frame, base, q0);
  Workspace ws(model, /*mass_matrix=*/false);
  forwardKinematics(model, ws, BasePose{}, q0);  // base axes, base at the origin: the joint law's frame
  std::vector<LineTarget> out;
  for (const EndEffectorGoal& g : solve) {
    LineTarget t;
    t.frame = endEffectorFrame(model, g.name);
    t.com_relative = frame == EeFrame::World;
    const Pose X = framePose(model, ws, t.frame);
    t.start = t.com_relative ? Vec3(X.p - ws.g) : X.p;
    t.goal = g.position;
    t.has_orientation = g.has_orientation;
    t.R_start = X.R;
    if (g.has_orientation) {
      t.R_goal = rotationFromQuaternion(g.quaternion.normalized());
      const Eigen::AngleAxisd aa(Mat3(t.R_goal * X.R.transpose()));  // the shortest rotation, angle in [0, pi]
      t.rotation = aa.angle() * aa.axis();
    }
    out.push_back(t);
  }
  return out;
}

int endEffectorFrame(const Model& model, const std::string& name) {
  std::string names;
  for (const int f : model.end_effectors) {
    if (model.frames[f].name == name) return f;
    names += (names.empty() ? "" : ", ") + model.frames[f].name;
  }
  throw InputError("ee_goal: '" + name + "' is not an end effector of " + model.source + " (it has: " + names + ")");
}

VecX shootingEndPoint(const Model& model, const PlanConfig& config, const MatX& coefficients, MatX* S) {
  const PlanConfig cfg = config.resolvedFor(model);
  Shooter sh(model, cfg);
  MatX local;
  return sh.endPoint(coefficients, S ? *S : local);
}

ShootingReport solveShooting(const Model& model, const PlanConfig& cfg, VecX* theta_end) {
  const auto wall0 = std::chrono::steady_clock::now();
  const double budget = cfg.integrator.max_wall_seconds;
  Shooter sh(model, cfg);
  // K + 1: the columns of the unknowns, every segment's K + 1 (cfg.modes + 1) one after the other
  const int n = sh.n, S = cfg.shooting_segments, K = S * (cfg.modes + 1) - 1;
  const bool cartesian = !cfg.ee_goals.empty();
  const double tol = cartesian ? cfg.ee_tol : cfg.goalTolerance();
  ShootingReport sol;
  sol.coefficients = MatX::Zero(n, K + 1);
  if (!cartesian) {
    // the first RNS segment; several segments: each the constant drive of 1 / S of the way
    for (int k = 0; k < S; ++k)
      sol.coefficients.col(k * (cfg.modes + 1)) = (Eigen::Map<const VecX>(cfg.qf.data(), n) - sh.q0) / S;
  } else {
    // reactionless resolved rate at the start: c_0 = (J P)^+ (-r), the drive whose projected first
    // step moves the end effectors straight toward their goals
    VecX r0;
    MatX J;
    sh.condition->evaluate(sh.q0, r0, &J);
    MatX P(n, n);
    sh.problem.projector(sh.q0, P);
    const MatX JP = J * P;
    sol.coefficients.col(0) = JP.completeOrthogonalDecomposition().solve(-r0);
    // a far target asks for a huge first drive: at most 1 rad per joint to start with (the trust
    // region grows from there)
    const double largest = maxAbs(sol.coefficients.col(0));
    if (largest > 1.0) sol.coefficients.col(0) /= largest;
  }
  const int m = sh.condition->rows();
  sol.residual_rows = m;
  if (m == 0) {
    // no joint can move (every RNS block frozen: joint goals then have no row): nothing to solve,
    // as the RNS method's empty_null_space (the timed run stops at its start)
    sol.residual = sh.joint_goal ? sh.joint_goal->unreachableError(sh.q0) : 0.0;
    sol.residuals = {sol.residual};
    sol.reason = sol.residual <= tol ? StopReason::GoalReached : StopReason::EmptyNullSpace;
    sol.coefficients = MatX::Zero(n, cfg.modes + 1);
    sol.segment_coefficients.assign(static_cast<std::size_t>(S), sol.coefficients);
    sol.end_joint_position = sh.q0;
    if (theta_end) *theta_end = sh.q0;
    return sol;
  }

  // The integrations' tolerance follows the residual: rtol = kRtolPerResidual x the residual,
  // between the solve's own (rtol <= 1e-12) and kLooseRtol. Far from the goal the end point and
  // its Jacobian are wanted only to a small fraction of the residual, and looser integrations take
  // fewer steps (measured with bench_shooting: bench/README.md). A residual at or below the goal
  // tolerance from a looser integration is integrated again at the solve's own before it counts
  const double tight = sh.tight_rtol;
  constexpr double kLooseRtol = 1e-8, kRtolPerResidual = 1e-4;
  auto rtolFor = [&](double res) { return std::clamp(kRtolPerResidual * res, tight, std::max(tight, kLooseRtol)); };

  MatX G, G_trial;
  VecX theta = sh.q0, theta_trial;
  sh.setTolerance(rtolFor(std::numeric_limits<double>::infinity()));
  VecX r = sh.residual(sol.coefficients, &G, &theta);
  double r_rtol = sh.current_rtol;  // the rtol r was integrated with
  double excess = sh.excess;        // how far r's path goes beyond a joint limit
  Shooter::Crossing crossing = sh.crossing;  // the joint that goes farthest beyond
  sol.residual = sh.condition->error(r.head(m));
  sol.residuals.push_back(sol.residual);
  // a candidate that needs far more steps than the start is wild (the trust region is too big):
  // it fails as CV_TOO_MUCH_WORK and is rejected instead of being followed to the end. The start
  // counted at the loosest tolerance: the solve's own takes up to 1e4^(1/order) times its steps
  const long cap = std::min(cfg.integrator.max_steps, std::max(2000L, 50 * sh.lastSteps()));
  sh.setMaxSteps(cap);

  // trust-region Levenberg-Marquardt with minimum-norm steps. With G G^T = U diag(lam) U^T and
  // b = U^T r, the step of damping mu is dc = -G^T U diag(1 / (lam + mu)) b, of length
  // |dc|^2 = sum lam_i b_i^2 / (lam_i + mu)^2, and the model's residual r + G dc has the
  // components mu b_i / (lam_i + mu); mu is 0 when the Gauss-Newton step fits in the radius,
  // else the one whose step has the radius' length
  // from the SVD of G (not the eigenvalues of G G^T, whose small ones are rounding at sigma
  // ratios below 1e-8): lam ascending, U's columns alike; the directions with sigma above
  // kSigmaCut sigma_max are the rank and the only ones stepped along
  constexpr double kSigmaCut = 1e-9;
  // With cfg.shooting_scaling the trust region is in scaled unknowns z = D c (Moré): D is one
  // value per mode k (its block of N columns of G, the goal rows: their RMS column norm), kept
  // nondecreasing, and at least kScaleFloor times the largest. The higher modes move the end point
  // only through the path's curvature (their first-order effect on a straight path cancels), so
  // their columns are short, and the unscaled radius lets them move only as far as the constant
  // mode: a crawl along the weakest direction (docs/shooting.md)
  constexpr double kScaleFloor = 0.1;
  const bool scaled = cfg.shooting_scaling;
  bool scale_init = false;
  VecX dscale = VecX::Ones(G.cols());
  MatX Gs;
  VecX lam;
  MatX U;
  Eigen::JacobiSVD<MatX> svd, svd_report;
  int mr = m;  // rows of r and G: the goal's m, then the active limit rows
  auto factor = [&]() {
    mr = static_cast<int>(G.rows());
    if (scaled) {
      for (Eigen::Index k = 0; k * n < G.cols(); ++k) {
        const double d = G.topRows(m).middleCols(k * n, n).norm() / std::sqrt(static_cast<double>(n));
        for (int j = 0; j < n; ++j) dscale[k * n + j] = std::max(scale_init ? dscale[k * n + j] : 0.0, d);
      }
      scale_init = true;
      const double floor = kScaleFloor * std::max(dscale.maxCoeff(), 1e-300);
      for (Eigen::Index j = 0; j < G.cols(); ++j) dscale[j] = std::max(dscale[j], floor);
      Gs = G * dscale.cwiseInverse().asDiagonal();
    } else
      Gs = G;
    // the full U (mr x mr): with fewer unknowns than rows (few modes, many Cartesian rows) the
    // singular values are min(mr, np) and the other directions have none
    svd.compute(Gs, Eigen::ComputeFullU);
    lam.resize(mr);
    U.resize(mr, mr);
    const VecX& sv = svd.singularValues();  // descending, min(mr, np) of them
    for (int i = 0; i < mr; ++i) {
      const int d = mr - 1 - i;  // descending index
      lam[i] = d < sv.size() ? sv[d] * sv[d] : 0.0;
      U.col(i) = svd.matrixU().col(d);
    }
    // the report (rank, sigma ratio): the goal rows' own Jacobian, unscaled
    const bool same = !scaled && mr == m;
    if (!same) svd_report.compute(G.topRows(m));
    const VecX& rv = same ? sv : svd_report.singularValues();
    const int k = static_cast<int>(rv.size());
    const double smax = k > 0 ? rv[0] : 0.0;
    sol.jacobian_sigma_ratio = smax > 0.0 && k == m ? rv[m - 1] / smax : 0.0;
    sol.jacobian_rank = 0;
    for (int i = 0; i < k; ++i) sol.jacobian_rank += smax > 0.0 && rv[i] > kSigmaCut * smax ? 1 : 0;
  };
  factor();
  // The iterates whose paths stay inside the joint limits (no sample beyond them). The limit
  // rows are a penalty, not a constraint: a solve that trades goal residual against them can end
  // on a path across a limit, which the timed run would stop at (joint_limit, mid-motion, often
  // farther from the goal than the start). Such a solve returns the best of these whose path,
  // checked between the samples too (Shooter::crossesALimit), stays inside
  struct Inside {
    MatX coefficients;
    VecX theta;
    double residual = std::numeric_limits<double>::infinity(), sigma_ratio = 0.0;
    int rank = 0;
  };
  std::vector<Inside> insides;
  // (reintegrated: the iterate integrated again at a tighter rtol replaces its own record, whatever
  // its residual, so that the one returned is the tightest integration's; it is dropped when the
  // tighter run puts a sample across a limit)
  auto keepIfInside = [&](bool reintegrated = false) {
    auto own = insides.end();
    if (reintegrated)
      own = std::find_if(insides.begin(), insides.end(),
                         [&](const Inside& i) { return i.coefficients == sol.coefficients; });
    if (excess > 0.0) {
      if (own != insides.end()) insides.erase(own);
      return;
    }
    if (own == insides.end()) own = insides.insert(insides.end(), Inside{});
    own->coefficients = sol.coefficients;
    own->theta = theta;
    own->residual = sol.residual;
    own->sigma_ratio = sol.jacobian_sigma_ratio;
    own->rank = sol.jacobian_rank;
  };
  keepIfInside();
  // the joints of the active limit rows of r's path, when it stays inside the limits (the margin's)
  std::vector<int> margin_joints;
  auto noteMargin = [&]() {
    margin_joints.clear();
    if (excess > 0.0) return;
    for (const auto& a : sh.active)
      if (std::find(margin_joints.begin(), margin_joints.end(), a.joint) == margin_joints.end())
        margin_joints.push_back(a.joint);
  };
  noteMargin();
  // the radius starts at the residual's size. Starting with the whole Gauss-Newton step took 4
  // iterations instead of 17 on bench_shooting's reachable goals, but lost 3 of the 100 goals of
  // experiments/suites/paper_reachable.yaml and 22 of paper_cartesian.yaml (far steps to paths
  // across joint limits); a radius 3 to 30 times larger lost 1 to 2 of paper_reachable's
  double radius = std::max(r.norm(), 1e-6);
  bool stuck = false;  // the trust region shrank to nothing, or G allows no step
  while (true) {
    // r and G again at the tolerance the residual now asks for, when the one they were integrated
    // with is more than 10 times looser (a step that lowered the residual by more than 10 times),
    // or at the solve's own when the goal looks reached: trials compared against an r with
    // errors near their own size would all be rejected. The goal counts as reached only with
    // every sample of the path inside the joint limits (limit rows inside the margin may be left)
    const bool reached = sol.residual <= tol && !(excess > 0.0);
    const double want = reached ? tight : rtolFor(sol.residual);
    if (want < (reached ? 1.0 : 0.1) * r_rtol && (reached || !stuck)) {
      sh.setTolerance(want);
      r = sh.residual(sol.coefficients, &G, &theta);
      excess = sh.excess;
      crossing = sh.crossing;
      r_rtol = want;
      sol.residual = sh.condition->error(r.head(m));
      sol.residuals.back() = sol.residual;
      factor();
      keepIfInside(/*reintegrated=*/true);
      noteMargin();
      continue;
    }
    if (reached || stuck || sol.iterations >= cfg.max_iterations) break;
    // the wall-clock budget covers the whole solve (its integrators are made anew and each
    // checks only its own run): spent, the plan ends as the integrators' budget error ends it
    if (budget > 0.0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count() >= budget) {
      std::ostringstream os;
      os << "max_wall_seconds: the run's wall-clock budget of " << budget << " s ran out at shooting iteration "
         << sol.iterations << " (residual " << sol.residual << "; raise max_wall_seconds, 0 for none)";
      throw WallBudgetError(os.str());
    }
    ++sol.iterations;
    sh.setTolerance(r_rtol);
    const double lmax = std::max(lam[mr - 1], 0.0);
    const double cut = kSigmaCut * kSigmaCut * lmax;  // directions G cannot move: no step along them
    const VecX b = U.transpose() * r;
    auto stepNorm = [&](double mu) {
      double s2 = 0.0;
      for (int i = 0; i < mr; ++i)
        if (lam[i] > cut) s2 += lam[i] * b[i] * b[i] / ((lam[i] + mu) * (lam[i] + mu));
      return std::sqrt(s2);
    };
    double mu = 0.0;
    if (stepNorm(0.0) > radius) {
      double lo = 0.0, hi = std::max(lmax, 1e-300);
      while (stepNorm(hi) > radius) hi *= 4.0;
      for (int it = 0; it < 100 && hi - lo > 1e-12 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        (stepNorm(mid) > radius ? lo : hi) = mid;
      }
      mu = hi;
    }
    VecX w(mr);
    double predicted2 = 0.0;  // |r + G dc|^2 of the linear model
    for (int i = 0; i < mr; ++i) {
      w[i] = lam[i] > cut ? b[i] / (lam[i] + mu) : 0.0;
      const double left = lam[i] > cut ? mu * w[i] : b[i];
      predicted2 += left * left;
    }
    const VecX dz = -(Gs.transpose() * (U * w));
    const double step = dz.norm();  // the radius' norm: of the scaled unknowns
    VecX dc = dz.cwiseQuotient(dscale);
    // geodesic acceleration (Transtrum and Sethna): the second directional derivative r_vv of
    // the residual along v = dc, from one more end point at c + h v, gives the correction
    // a = -G^+ r_vv (with the step's damping); the step becomes v + a / 2 when |a| is small
    // against |v|. It follows the curved valley that reachability through Lie brackets makes.
    // The goal rows only: the limit rows' kinks have no second derivative
    if (step > 0.0) {
      const double h = 0.1;
      try {
        const VecX rv = sh.residual(sol.coefficients + h * Eigen::Map<const MatX>(dc.data(), n, K + 1), nullptr);
        VecX rvv = VecX::Zero(mr);
        rvv.head(m) = (2.0 / h) * ((rv.head(m) - r.head(m)) / h - G.topRows(m) * dc);
        VecX wa = U.transpose() * rvv;
        for (int i = 0; i < mr; ++i) wa[i] = lam[i] > cut ? wa[i] / (lam[i] + mu) : 0.0;
        const VecX az = -(Gs.transpose() * (U * wa));
        if (az.allFinite() && 2.0 * az.norm() <= 0.75 * step) dc += 0.5 * az.cwiseQuotient(dscale);
      } catch (const WallBudgetError&) {
        throw;
      } catch (const NumericalError&) {
        // no acceleration for this step
      }
    }
    const MatX trial = sol.coefficients + Eigen::Map<const MatX>(dc.data(), n, K + 1);
    double rho = -1.0, excess_trial = 0.0;
    Shooter::Crossing crossing_trial;
    VecX r_trial;
    try {
      r_trial = sh.residual(trial, &G_trial, &theta_trial);
      excess_trial = sh.excess;
      crossing_trial = sh.crossing;
      const double r2 = r.squaredNorm(), decrease = r2 - predicted2;
      if (r_trial.allFinite() && decrease > 0.0) rho = (r2 - r_trial.squaredNorm()) / decrease;
    } catch (const WallBudgetError&) {
      throw;  // the run's budget ends the plan (exit 1, nothing written), no rejected step
    } catch (const NumericalError&) {
      rho = -1.0;  // a candidate the integrator could not follow within its steps: shrink
    }
    if (rho > 1e-4) {
      sol.coefficients = trial;
      r = r_trial;
      theta = theta_trial;
      excess = excess_trial;
      crossing = crossing_trial;
      r_rtol = sh.current_rtol;
      G.swap(G_trial);
      sol.residual = sh.condition->error(r.head(m));
      sol.residuals.push_back(sol.residual);
      ++sol.accepted;
      factor();
      keepIfInside();
      noteMargin();
    }
    // a poor step halves the radius. In a curved valley the doubled step after a good one is
    // rejected (rho far below 0): a quarter of it, the old rule, put the next step at half the
    // good one's length, and steps alternated accepted / rejected below it (paper_reachable's
    // case 158: 50 iterations short of the goal; with halving, 18: docs/shooting.md)
    if (rho < 0.25)
      radius = 0.5 * step;
    else if (rho > 0.75 && step > 0.99 * radius)
      radius *= 2.0;
    // no step lowers the residual: stop, after the check above (an r from a looser rtol that
    // looks reached is confirmed at the solve's own first)
    stuck = !(radius > 1e-14 * (1.0 + sol.coefficients.norm())) || step == 0.0;
  }
  // the last iterate's path crosses a joint limit (at a sample, or between them: a joint starting
  // on or near its limit can leave it before the first sample): the best one inside them is the
  // plan (the goal reached only across a limit is still reported as joint_limit), or staying at
  // the start when none inside does better
  if (!(excess > 0.0) && sh.crossesALimit(sol.coefficients, nullptr, &crossing))
    excess = std::numeric_limits<double>::min();
  const bool reached_across = sol.residual <= tol && excess > 0.0;
  bool stays = false;  // the plan holds q0
  if (excess > 0.0) {
    sol.limit_joint = crossing.joint;
    sol.limit_upper = crossing.upper;
    // staying at q0 (inside the limits: a valid start) is a candidate too: the drive that holds
    // q0 still (zero but for the limit term of limit_gain), its residual the start's
    VecX r_start;
    sh.condition->evaluate(sh.q0, r_start, nullptr);
    const double start_residual = sh.condition->error(r_start.head(m));
    std::stable_sort(insides.begin(), insides.end(),
                     [](const Inside& a, const Inside& b) { return a.residual < b.residual; });
    VecX end;
    bool found = false;
    for (const Inside& in : insides) {
      if (!(in.residual < start_residual)) break;  // staying put does at least as well
      if (in.coefficients == sol.coefficients || sh.crossesALimit(in.coefficients, &end)) continue;
      // its end and residual from that integration, at the solve's tolerance (its record may be
      // from a looser one)
      VecX r_end;
      sh.condition->evaluate(end, r_end, nullptr);
      const double res = sh.condition->error(r_end.head(m));
      if (!(res < start_residual)) continue;
      sol.coefficients = in.coefficients;
      theta = end;
      sol.residual = res;
      sol.jacobian_sigma_ratio = in.sigma_ratio;
      sol.jacobian_rank = in.rank;
      found = true;
      break;
    }
    if (!found) {
      // the drive that holds q0 (each segment's constant mode; zeta' is zero at q0): the path
      // stays at q0, so its end and residual are the start's. The rank and sigma ratio stay the
      // solve's last ones (the hold's own Jacobian would have only the null space's rank)
      sol.coefficients.setZero();
      VecX c0(n);
      sh.problem.holdingDrive(sh.q0, c0);
      for (int k = 0; k < S; ++k) sol.coefficients.col(k * (cfg.modes + 1)) = c0;
      theta = sh.q0;
      sol.residual = start_residual;
      stays = true;
    }
    sol.best_inside_limits = true;
    sol.stays_at_start = stays;
    excess = 0.0;
    margin_joints.clear();  // another path than the last iterate's
  }
  std::sort(margin_joints.begin(), margin_joints.end());
  sol.margin_joints = margin_joints;
  const double unreachable = sh.joint_goal ? sh.joint_goal->unreachableError(theta) : 0.0;
  if (unreachable > tol) {
    // the joints that cannot move were left out of the solve; their goal error stays
    sol.residual = std::max(sol.residual, unreachable);
    sol.reason = StopReason::OutOfReach;
  } else if (reached_across)
    sol.reason = StopReason::JointLimit;  // at the goal, by a path across a joint limit
  else if (sol.residual <= tol)
    sol.reason = StopReason::GoalReached;
  else if (cartesian && sol.jacobian_rank < m)
    sol.reason = StopReason::OutOfReach;
  else if (sol.jacobian_rank < m)
    sol.reason = StopReason::ShootingSingular;
  else if (stays)
    sol.reason = StopReason::JointLimit;  // holding q0: the paths that did better crossed a limit
  else if (stuck)
    sol.reason = StopReason::Stalled;  // no step lowers the residual, with iterations left
  else
    sol.reason = StopReason::MaxIterations;
  // each segment's drive, and the last one's as the coefficients
  for (int k = 0; k < S; ++k)
    sol.segment_coefficients.push_back(sol.coefficients.middleCols(k * (cfg.modes + 1), cfg.modes + 1));
  sol.coefficients = sol.segment_coefficients.back();
  sol.integrations = sh.integrations;
  sol.rhs_evaluations = sh.problem.rhsCalls();
  sol.sensitivity_evaluations = sh.adjoint ? sh.adjoint->adjointRhsCalls() : sh.integ.sensitivityRhsCalls();
  sol.end_joint_position = theta;
  if (theta_end) *theta_end = theta;
  return sol;
}

namespace {
// max over the goals of frameGoalError (engine/goal_error.hpp) with the base at base
double goalErrorAt(const Model& model, const std::vector<EndEffectorGoal>& goals, const VecX& theta, const BasePose& base) {
  Workspace ws(model, /*mass_matrix=*/false);
  forwardKinematics(model, ws, base, theta);
  double e = 0.0;
  for (const EndEffectorGoal& g : goals) {
    const Mat3 R = g.has_orientation ? rotationFromQuaternion(g.quaternion) : Mat3::Identity();
    e = std::max(e, frameGoalError(model, ws, endEffectorFrame(model, g.name), g.position, g.has_orientation ? &R : nullptr));
  }
  return e;
}
}  // namespace

double endEffectorGoalError(const Model& model, const std::vector<EndEffectorGoal>& goals, const VecX& theta) {
  return goalErrorAt(model, goals, theta, BasePose{});
}

double endEffectorGoalError(const Model& model, const PlanConfig& cfg, const VecX& theta, const BasePose& base) {
  if (cfg.ee_frame == EeFrame::Base) return endEffectorGoalError(model, cfg.ee_goals, theta);
  // world goals against the world poses (the base where it is, not where the solve assumed it)
  return goalErrorAt(model, cfg.ee_goals, theta, BasePose{base.position, base.quaternion.normalized()});
}

}  // namespace rnsim
