#include "planning/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <sstream>

#include "engine/error.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"
#include "planning/base_summary.hpp"
#include "planning/options.hpp"
#include "planning/finish.hpp"
#include "planning/shooting.hpp"
#include "planning/unit_quaternion.hpp"

namespace rnsim {

void checkFirstStep(double initial_step, double segment_length, const std::string& field,
                    const std::string& segment_name) {
  if (initial_step < 0.5 * segment_length) return;
  throw InputError(field + ": " + numberText(initial_step) + " s is not below half " + segment_name +
                   " (" + numberText(segment_length) + " s): the first step would skip the motion");
}

bool operator==(const ArmDefinition& a, const ArmDefinition& b) {
  return a.name == b.name && a.joints == b.joints;
}

namespace {

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string tok;
  std::istringstream is(s);
  while (std::getline(is, tok, sep)) out.push_back(trimmed(tok));
  if (!s.empty() && s.back() == sep) out.push_back("");
  return out;
}

}  // namespace

std::vector<ArmDefinition> parseArmDefinitions(const std::string& text, const std::string& where) {
  std::vector<ArmDefinition> arms;
  if (trimmed(text).empty()) return arms;
  for (const std::string& item : split(text, ';')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw InputError(where + ": '" + item + "' is not NAME=joint,joint,... or NAME=first..last");
    ArmDefinition a;
    a.name = trimmed(item.substr(0, eq));
    if (a.name.empty()) throw InputError(where + ": '" + item + "' has no arm name before '='");
    for (const auto& b : arms)
      if (b.name == a.name) throw InputError(where + ": arm '" + a.name + "' is defined twice");
    for (const std::string& j : split(item.substr(eq + 1), ',')) {
      if (j.empty()) throw InputError(where + ": arm '" + a.name + "': empty joint name");
      a.joints.push_back(j);
    }
    if (a.joints.empty()) throw InputError(where + ": arm '" + a.name + "' has no joints");
    arms.push_back(a);
  }
  return arms;
}

std::string formatArmDefinitions(const std::vector<ArmDefinition>& arms) {
  std::string s;
  for (std::size_t a = 0; a < arms.size(); ++a) {
    s += (a ? ";" : "") + arms[a].name + "=";
    for (std::size_t j = 0; j < arms[a].joints.size(); ++j) s += (j ? "," : "") + arms[a].joints[j];
  }
  return s;
}

bool operator==(const EndEffectorGoal& a, const EndEffectorGoal& b) {
  return a.name == b.name && a.position == b.position && a.has_orientation == b.has_orientation &&
         a.quaternion == b.quaternion;
}

std::vector<EndEffectorGoal> parseEndEffectorGoals(const std::string& text, const std::string& where) {
  std::vector<EndEffectorGoal> goals;
  if (trimmed(text).empty()) return goals;
  for (const std::string& item : split(text, ';')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw InputError(where + ": '" + item + "' is not NAME=x,y,z[,qw,qx,qy,qz]");
    EndEffectorGoal g;
    g.name = trimmed(item.substr(0, eq));
    if (g.name.empty()) throw InputError(where + ": '" + item + "' has no end-effector name before '='");
    for (const auto& o : goals)
      if (o.name == g.name) throw InputError(where + ": end effector '" + g.name + "' has two goals");
    const std::vector<double> v = parseNumberList(item.substr(eq + 1), where + ": end effector '" + g.name + "'");
    if (v.size() != 3 && v.size() != 7)
      throw InputError(where + ": end effector '" + g.name + "': expected x,y,z (m) or x,y,z,qw,qx,qy,qz, got " +
                       std::to_string(v.size()) + " values");
    g.position = Vec3(v[0], v[1], v[2]);
    if (v.size() == 7) {
      g.has_orientation = true;
      g.quaternion = unitQuaternion(Vec4(v[3], v[4], v[5], v[6]),
                                    where + ": end effector '" + g.name + "': the orientation w,x,y,z");
    }
    goals.push_back(g);
  }
  return goals;
}

std::string formatEndEffectorGoals(const std::vector<EndEffectorGoal>& goals) {
  std::string s;
  for (std::size_t k = 0; k < goals.size(); ++k) {
    const EndEffectorGoal& g = goals[k];
    s += (k ? ";" : "") + g.name + "=";
    std::vector<double> v = {g.position.x(), g.position.y(), g.position.z()};
    if (g.has_orientation) v.insert(v.end(), g.quaternion.data(), g.quaternion.data() + 4);
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + formatValue(OptionValue::ofNumber(v[i]));
  }
  return s;
}

namespace {

// the work a run may do, bounded before it starts: the samples it can write (the grid over every
// segment plus two events per segment and the first sample) and the steps of a fixed-step method
constexpr double kMaxFixedSteps = 1e9;

void checkRunSize(const PlanConfig& c, double tf) {
  // a shooting plan: its shooting segments after (shooting_start rns) up to max_segments of RNS
  const int segments = c.max_segments + (c.method == PlanMethod::Shooting ? c.shooting_segments : 0);
  const double span = static_cast<double>(segments) * tf;
  const double samples = std::floor(span / c.sample_dt) + 2.0 * segments + 1.0;
  if (samples > static_cast<double>(c.max_samples))
    throw InputError("sample_dt: the run could write " + numberText(samples) + " samples (segments " +
                     std::to_string(segments) + " x tf " + numberText(tf) + " s / sample_dt " +
                     numberText(c.sample_dt) + " s, plus events), above max_samples " +
                     std::to_string(c.max_samples) + ": raise sample_dt or max_samples");
  if (c.integrator.method == Method::RK4 || c.integrator.method == Method::Euler) {
    if (c.integrator.dt > tf)
      throw InputError("dt: " + numberText(c.integrator.dt) + " s is longer than the segment (tf " + numberText(tf) +
                       " s): the fixed step would skip the motion");
    if (span / c.integrator.dt > kMaxFixedSteps)
      throw InputError("dt: the run could take " + numberText(span / c.integrator.dt) + " fixed steps (max_segments x tf / dt), above " +
                       numberText(kMaxFixedSteps) + ": raise dt or use adams or bdf");
  }
}

// folds the rate maxima of a point where the rates were evaluated into r: the momentum and the
// velocity ratio
void addRateMaxima(PlanResult& r, const Model& model, const ReactionlessSample& x) {
  detail::addMomentumSample(r, x.linear_momentum, x.angular_momentum);
  for (int j = 0; j < model.njoints; ++j) {
    const double v = model.velocity_limit[j];
    if (v > 0.0 && std::isfinite(v)) r.max_velocity_ratio = std::max(r.max_velocity_ratio, std::abs(x.joint_velocity[j]) / v);
  }
}

// the planner problem's Jacobian pattern (ReactionlessProblem::jacobianPattern), n = 7 + N
bool reactionlessJacobianPattern(int n, std::vector<int>& colptr, std::vector<int>& rowind) {
  // y = [r0 (3), q (4), theta (N)]: r0' and q' depend on q and theta; theta' on theta only
  colptr.assign(1, 0);
  rowind.clear();
  for (int c = 0; c < n; ++c) {
    if (c < 3) {
      rowind.push_back(c);  // nothing depends on r0; the diagonal keeps I - gamma J regular
    } else if (c < 7) {
      for (int r = 0; r < 7; ++r) rowind.push_back(r);
    } else {
      for (int r = 0; r < n; ++r) rowind.push_back(r);
    }
    colptr.push_back(static_cast<int>(rowind.size()));
  }
  return true;
}

// the planner problem's shape, for checking integrator options without building its ODE
class ReactionlessShape : public OdeProblem {
 public:
  explicit ReactionlessShape(int n) : n_(n) {}
  int size() const override { return n_; }
  int rhs(double, const double*, double*) override {
    throw std::logic_error("ReactionlessShape: a shape has no right-hand side");
  }
  int numRoots() const override { return ReactionlessOde::kNumRoots; }
  bool hasProjection() const override { return true; }
  bool jacobianPattern(std::vector<int>& colptr, std::vector<int>& rowind) const override {
    return reactionlessJacobianPattern(n_, colptr, rowind);
  }

 private:
  int n_;
};

}  // namespace

ReactionlessOptions PlanConfig::reactionlessOptions() const {
  ReactionlessOptions ro;
  ro.rns.mode = rns;
  ro.rns.coupling = coupling;
  ro.rns.damping_threshold = damping_threshold;
  ro.goal_tol = goalTolerance();
  ro.singular_stop = singular_stop;
  ro.quaternion_gain = integrator.projection ? 0.0 : 1.0;
  ro.limit_gain = limit_gain;
  ro.limit_band = limit_band;
  return ro;
}

ReactionlessOptions PlanConfig::reactionlessOptions(const Model& m) const {
  ReactionlessOptions ro = reactionlessOptions();
  std::vector<int> owner(m.njoints, -1);
  for (std::size_t a = 0; a < arms.size(); ++a) {
    const std::string where = "arms: '" + arms[a].name + "'";
    std::vector<int> joints;
    auto index = [&](const std::string& name) {
      const int j = m.jointIndex(name);
      if (j < 0) {
        for (const auto& [locked, value] : m.locked)
          if (locked == name)
            throw InputError(where + ": joint '" + name + "' is locked (at " + numberText(value) +
                             "): a locked joint is fixed and cannot be in an arm");
        throw InputError(where + ": no moving joint '" + name + "' in " + m.source);
      }
      return j;
    };
    for (const std::string& item : arms[a].joints) {
      const auto dots = item.find("..");
      if (dots == std::string::npos) {
        joints.push_back(index(item));
        continue;
      }
      // a chain: the path from joint first down to joint last (body j + 1 is moved by joint j)
      const int first = index(trimmed(item.substr(0, dots))), last = index(trimmed(item.substr(dots + 2)));
      std::vector<int> path;
      int b = last + 1;
      while (b > 0 && b != first + 1) {
        path.push_back(b - 1);
        b = m.parent[b];
      }
      if (b != first + 1)
        throw InputError(where + ": '" + item + "': joint '" + m.joint_names[first] +
                         "' is not on the path from the base to joint '" + m.joint_names[last] + "'");
      path.push_back(first);
      joints.insert(joints.end(), path.rbegin(), path.rend());
    }
    std::vector<int> block;
    for (const int j : joints) {
      if (owner[j] == static_cast<int>(a)) continue;  // named twice in one arm
      if (owner[j] >= 0)
        throw InputError(where + ": joint '" + m.joint_names[j] + "' is also in arm '" + arms[owner[j]].name + "'");
      owner[j] = static_cast<int>(a);
      // a mimic follower follows its leader: it is not a column of the block
      if (m.mimic_leader[j] >= 0) {
        const int l = m.mimic_leader[j];
        if (std::find(joints.begin(), joints.end(), l) == joints.end())
          throw InputError(where + ": joint '" + m.joint_names[j] + "' mimics '" + m.joint_names[l] +
                           "', which is not in the arm: add it (the follower moves with its leader)");
        continue;
      }
      block.push_back(j);
    }
    std::sort(block.begin(), block.end());
    ro.rns.blocks.push_back(block);
  }
  return ro;
}

std::vector<double> jointValuesFor(const Model& m, const std::vector<double>& q, const std::string& field,
                                   bool change) {
  if (static_cast<int>(q.size()) == m.njoints) return q;
  int independent = 0;
  for (int j = 0; j < m.njoints; ++j) independent += m.mimic_leader[j] < 0 ? 1 : 0;
  if (independent < m.njoints && static_cast<int>(q.size()) == independent) {
    std::vector<double> full(m.njoints);
    for (int j = 0, k = 0; j < m.njoints; ++j)
      if (m.mimic_leader[j] < 0) full[j] = q[k++];
    for (int j = 0; j < m.njoints; ++j)
      if (m.mimic_leader[j] >= 0) full[j] = mimicValue(m, j, full, change);
    return full;
  }
  throw InputError(field + ": expected " + std::to_string(m.njoints) + " joint values for " + m.source +
                   (independent < m.njoints ? " (or " + std::to_string(independent) + ", one per joint that mimics none)"
                                            : std::string()) +
                   ", got " + std::to_string(q.size()));
}

double mimicValue(const Model& m, int j, const std::vector<double>& q, bool change) {
  return m.mimic_multiplier[j] * q[static_cast<std::size_t>(m.mimic_leader[j])] + (change ? 0.0 : m.mimic_offset[j]);
}

bool offItsLeader(const Model& m, int j, const std::vector<double>& q, bool change) {
  const double want = mimicValue(m, j, q, change);
  return std::abs(q[static_cast<std::size_t>(j)] - want) > kMimicRelTol * std::max(1.0, std::abs(want));
}

std::string mimicMismatchText(double want, double got) {
  return exactNumberText(want) + "), got " + exactNumberText(got) + " (off by " + numberText(std::abs(got - want)) +
         ", more than " + numberText(kMimicRelTol) + " max(1, |" + exactNumberText(want) + "|))";
}

void cutToFollowersLimits(const Model& m, int leader, double& lo, double& hi) {
  for (int f = 0; f < m.njoints; ++f) {
    if (m.mimic_leader[f] != leader || m.mimic_multiplier[f] == 0.0) continue;
    const double k = m.mimic_multiplier[f], off = m.mimic_offset[f];
    double a = (m.lower[f] - off) / k, b = (m.upper[f] - off) / k;  // +-inf without limits
    if (k < 0.0) std::swap(a, b);
    // the division rounds: k a + off, as every follower's value is computed, can land one unit
    // past the limit; the bound steps inward (1, 2, 4, ... units) until it is inside (k x + off
    // rounded is monotonic in x, so then is every leader value between the bounds)
    const auto outside = [&](double x) {
      const double v = k * x + off;
      return v < m.lower[f] || v > m.upper[f];
    };
    const auto inward = [&](double& x, double toward) {
      double step = std::abs(std::nextafter(x, toward) - x);
      for (int i = 0; i < 64 && std::isfinite(x) && outside(x); ++i, step *= 2.0) x += toward > x ? step : -step;
    };
    inward(a, b);
    inward(b, a);
    lo = std::max(lo, a);
    hi = std::min(hi, b);
  }
}

PlanConfig PlanConfig::resolvedFor(const Model& m) const {
  PlanConfig c = *this;
  c.q0 = jointValuesFor(m, c.q0, "q0");
  // Cartesian goals: the joints' goal is where the solve ends; until then the start stands in
  if (c.qf.empty() && !c.ee_goals.empty()) c.qf = c.q0;
  c.qf = jointValuesFor(m, c.qf, "qf");
  // quaternions within kUnitQuaternionTol of unit: the plan starts from (and files record) q / |q|
  c.base.quaternion = normalisedQuaternion(c.base.quaternion);
  for (EndEffectorGoal& g : c.ee_goals)
    if (g.has_orientation) g.quaternion = normalisedQuaternion(g.quaternion);
  // several shooting segments are solved with forward sensitivities (the adjoint solve handles
  // one): the files record what ran
  if (c.method == PlanMethod::Shooting && c.shooting_segments > 1) c.shooting_adjoint = false;
  return c;
}

void PlanConfig::validate(const Model& m) const {
  const PlanConfig c = resolvedFor(m);
  const std::vector<double>& q0 = c.q0;
  const std::vector<double>& qf = c.qf;
  // every value against the option table's range (planning/options.hpp)
  checkOptionRanges(planOptions(), *this);
  if (method == PlanMethod::Shooting && integrator.method != Method::Adams && integrator.method != Method::BDF)
    throw InputError("integrator: method shooting integrates with CVODES: adams or bdf, not " +
                     toString(integrator.method));
  if (method == PlanMethod::Shooting && goal_tol && *goal_tol < kShootingToleranceFloor)
    throw InputError("goal_tol: " + numberText(*goal_tol) + " rad is below " + numberText(kShootingToleranceFloor) +
                     ", what the shooting's integrations (rtol 1e-12) can confirm");
  if (method == PlanMethod::Shooting && !ee_goals.empty() && ee_tol < kShootingToleranceFloor)
    throw InputError("ee_tol: " + numberText(ee_tol) + " is below " + numberText(kShootingToleranceFloor) +
                     ", what the shooting's integrations (rtol 1e-12) can confirm");
  if (method != PlanMethod::Shooting && shooting_start != ShootingStart::Direct)
    throw InputError("shooting_start: rns applies to method shooting (--method shooting)");
  if (method != PlanMethod::Shooting && shooting_segments != 1)
    throw InputError("shooting_segments: " + std::to_string(shooting_segments) + " shooting segments need method shooting (--method shooting)");
  if (!ee_goals.empty() && shooting_start != ShootingStart::Direct)
    throw InputError("shooting_start: rns needs a joint goal (qf): Extended RNS has none with Cartesian goals (ee_goal)");
  if (!ee_goals.empty() && shooting_segments != 1)
    throw InputError("shooting_segments: " + std::to_string(shooting_segments) + " segments need a joint goal (qf): their waypoints "
                     "lie on the joint-space line, which Cartesian goals (ee_goal) do not give");
  if (allow_reaction && !ee_goals.empty())
    throw InputError("allow_reaction: needs a joint goal (qf); with Cartesian goals (ee_goal) the joints' goal "
                     "is not known, so there is nothing to complete");
  if (!ee_goals.empty()) {
    if (method != PlanMethod::Shooting)
      throw InputError("ee_goal: Cartesian goals need method shooting (--method shooting)");
    for (const EndEffectorGoal& g : ee_goals) {
      endEffectorFrame(m, g.name);
      if (!g.position.allFinite() || !g.quaternion.allFinite())
        throw InputError("ee_goal: end effector '" + g.name + "': values must be finite");
      if (g.has_orientation) unitQuaternion(g.quaternion, "ee_goal: end effector '" + g.name + "': the orientation w,x,y,z");
    }
  }
  if (straightLine() && cartesianRows() > ReactionlessOde::kMaxLineRows)
    throw InputError("cartesian_path: line takes at most " + std::to_string(ReactionlessOde::kMaxLineRows) +
                     " Cartesian rows (3 per position, 3 more per orientation), ee_goal has " +
                     std::to_string(cartesianRows()) + ": use cartesian_path free");
  if (ee_frame == EeFrame::World && ee_goals.empty())
    throw InputError("ee_frame: world applies to Cartesian goals (ee_goal); none is given");
  if (ee_frame == EeFrame::World && rns == RnsMode::None)
    throw InputError("ee_frame: world needs a reactionless plan (rns per_arm or combined): with rns none "
                     "the base turns");
  checkFirstStep(integrator.initial_step, tf, "initial_step", "the segment length tf");
  checkRunSize(*this, tf);
  if (integrator.method == Method::IDA)
    throw InputError("integrator: ida integrates the DAE form of `rnsim simulate` only; the planner "
                     "ODE takes adams, bdf, rk4 or euler");
  if (!base.position.allFinite()) throw InputError("base_position: must be finite");
  unitQuaternion(base.quaternion, "base_quaternion: w,x,y,z");
  // the value and the limits in digits enough to tell them apart (a value one rounding above a
  // limit of 2.9670597283903604 is not '2.96706')
  auto outside = [&](const char* key, int j, double v) {
    const char* unit = m.joint_type[j] == JointType::Prismatic ? " m" : " rad";
    return InputError(std::string(key) + ": joint '" + m.joint_names[j] + "' = " + exactNumberText(v) + unit +
                      " is outside its limits [" + exactNumberText(m.lower[j]) + ", " + exactNumberText(m.upper[j]) +
                      "]" + unit);
  };
  for (int j = 0; j < m.njoints; ++j) {
    if (q0[j] < m.lower[j] || q0[j] > m.upper[j]) throw outside("q0", j, q0[j]);
    if (qf[j] < m.lower[j] || qf[j] > m.upper[j]) throw outside("qf", j, qf[j]);
  }
  // mimic followers where their leaders put them
  for (int j = 0; j < m.njoints; ++j) {
    const int l = m.mimic_leader[j];
    if (l < 0) continue;
    for (const auto* q : {&q0, &qf}) {
      const double want = mimicValue(m, j, *q);
      if (offItsLeader(m, j, *q))
        throw InputError(std::string(q == &q0 ? "q0" : "qf") + ": joint '" + m.joint_names[j] + "' mimics '" +
                         m.joint_names[l] + "' (q = " + exactNumberText(m.mimic_multiplier[j]) + " q_" +
                         m.joint_names[l] + " + " + exactNumberText(m.mimic_offset[j]) + " = " +
                         mimicMismatchText(want, (*q)[j]) + "; or give only the joints that mimic none");
    }
  }
  // the arms resolve against the model; joints in none stay still, so their goal is their start
  // (the blocks built only for that check: building them finds the generic ranks, three
  // kinematics and exact factorisations)
  const ReactionlessOptions ro = reactionlessOptions(m);
  if (!arms.empty()) {
    const RnsWorkspace blocks(m, ro.rns);
    for (const int j : blocks.still)
      if (qf[j] != q0[j])
        throw InputError("qf: joint '" + m.joint_names[j] + "' is in no arm of 'arms' (it is held still): its goal " +
                         numberText(qf[j]) + " must equal its start " + numberText(q0[j]));
  }
  if (tf_auto) {
    // the table checks the keyword, not the reference run's tf
    if (!(tf >= 1e-6 && tf <= 1e9)) throw InputError("tf: the reference run's " + numberText(tf) + " s is outside [1e-6, 1e9] s");
    bool any = false;
    for (int j = 0; j < m.njoints; ++j)
      any = any || (m.velocity_limit[j] > 0.0 && std::isfinite(m.velocity_limit[j])) ||
            (m.effort_limit[j] > 0.0 && std::isfinite(m.effort_limit[j]));
    if (!any)
      throw InputError("tf: auto needs a velocity or effort limit, and no joint of " + m.source + " has one");
  }
  // the integrator's own checks (tolerances, step limits, order, solvers) too, so that every
  // option is refused before anything runs, also when the run would stop at its start (at the
  // goal already, an empty null space, a singular start); against the planner problem's shape,
  // without building its ODE (its workspaces and their generic ranks: a run builds its own)
  checkOptions(ReactionlessShape(7 + m.njoints), integrator);
}

int ReactionlessProblem::rhs(double t, const double* y, double* ydot) {
  ++rhs_calls_;
  if (ode_.rates(t, y, ydot).damped) ++damped_calls_;
  for (int i = 0; i < ode_.size(); ++i)
    if (!std::isfinite(ydot[i])) return 1;  // recoverable: CVODE retries with a smaller step
  return 0;
}

int ReactionlessProblem::roots(double t, const double* y, double* g) {
  if (!ode_.roots(t, y, g, bounded_roots_)) bound_used_ = true;
  if (!(g[ReactionlessOde::Singular] > 0.0)) singular_reached_ = true;
  return 0;
}

int ReactionlessProblem::project(double, const double* y, double* corr, double, double* err) {
  // unit quaternion: corr moves q onto the sphere; the error loses its radial component
  for (int i = 0; i < size(); ++i) corr[i] = 0.0;
  return projectUnitQuaternion(y + 3, corr + 3, err ? err + 3 : nullptr) ? 0 : -1;
}

bool ReactionlessProblem::jacobianPattern(std::vector<int>& colptr, std::vector<int>& rowind) const {
  return reactionlessJacobianPattern(size(), colptr, rowind);
}

namespace {

double maxAbsError(const Eigen::Ref<const VecX>& theta, const Eigen::Ref<const VecX>& goal) {
  return (theta - goal).cwiseAbs().maxCoeff();
}

}  // namespace

namespace {

// takes the samples of the reference run of tf auto and keeps none
class DiscardSamples : public PlanSampleSink {
 public:
  void sample(double, const VecX&, const ReactionlessSample&, int) override {}
};

// samples per segment of the reference run of tf auto: the peaks of the smooth rates and torques
// are then missed by about (pi / 2000)^2 / 2 ~ 1e-6 relative, well inside tf_margin
constexpr double kAutoReferenceSamples = 2000.0;

// modes: the shooting's drive (one segment, ReactionlessOde::setSegmentModes); nullptr: RNS.
// t0: the time the run starts at (grid samples at t0 + k sample_dt); reference: the base pose the
// attitude and displacement maxima are measured from (nullptr: cfg.base, where the run starts);
// skip_first: the first sample is not produced (it repeats the last one of the run this continues)
// line: the straight-line Cartesian segment of cfg.ee_goals (ReactionlessOde::setSegmentLine)
// instead of the RNS law (modes null). With cfg.ee_goals and cartesian_path line, every sample
// records sigma_min(J P) of the goals' end effectors (ReactionlessSample::line_sigma_min)
PlanResult runPlanFixed(const Model& model, const PlanConfig& cfg, PlanSampleSink* sink, PlanOutputs outputs,
                        const MatX* modes, double t0 = 0.0, const BasePose* reference = nullptr,
                        bool skip_first = false, bool line = false);

// allow_reaction: the direct move's comparison and, when r ended short of its joint goal, the
// final unprojected segment appended to r (its samples to the sink or into r)
void finishWithReaction(const Model& model, const PlanConfig& cfg, PlanSampleSink* sink, PlanOutputs outputs,
                        PlanResult& r);

// runPlan after validation, cfg resolved: a reference run first with tf auto
PlanResult runPlanTimed(const Model& model, const PlanConfig& cfg, PlanSampleSink* sink, PlanOutputs outputs,
                        const MatX* modes, bool line = false);

// tf auto's timed run of cfg from its reference run r0 (of ref: cfg at its given tf, finely sampled)
PlanResult timedFromReference(const Model& model, const PlanConfig& cfg, const PlanConfig& ref, const PlanResult& r0,
                              PlanSampleSink* sink, PlanOutputs outputs, const MatX* modes, bool line);

// the shooting's plan: the drives solved first (after the Extended RNS part, shooting_start rns),
// then timed and sampled, one segment each
PlanResult runShootingPlan(const Model& model, const PlanConfig& cfg, PlanSampleSink* sink, PlanOutputs outputs);

// the stop reasons at which a plan ends at rest, short of its goal (finishWithReaction's)
bool finishable(StopReason reason);

// f, a run that continued r from its last sample, appended to r
void appendRun(PlanResult& r, const PlanResult& f, PlanSampleSink* sink, PlanOutputs outputs);

}  // namespace

PlanResult runPlan(const Model& shared, const PlanConfig& given, PlanSampleSink* sink, PlanOutputs outputs) {
  // The plan reads a copy of the Model made here, on the planning thread: the caller's Model may
  // share cache lines with memory another thread writes. The thread that loaded it allocates its
  // own workspaces next to the Model's arrays (glibc reuses the loader's freed blocks), so when it
  // plans while another thread reads the same Model, every write to those workspaces takes the
  // Model's lines from the other core: up to 27 % more CPU per right-hand side; per plan a median
  // 5 % on the loader's core and 2-3 % on the other (bench/README.md, bench_threads and
  // bench_model_lines). The copy's neighbours
  // are this thread's blocks. It costs 0.6-2.5 us for the shipped models.
  const Model model(shared);
  if (outputs == PlanOutputs::SummaryOnly && sink != nullptr)
    throw std::logic_error("runPlan: PlanOutputs::SummaryOnly produces no samples for a sink");
  given.validate(model);
  const PlanConfig cfg = given.resolvedFor(model);
  PlanResult r = cfg.method == PlanMethod::Shooting ? runShootingPlan(model, cfg, sink, outputs)
                                                     : runPlanTimed(model, cfg, sink, outputs, nullptr);
  if (cfg.allow_reaction) finishWithReaction(model, cfg, sink, outputs, r);
  return r;
}

namespace {

// the singularity watch's root at the start (ReactionlessOde::roots): <= 0, the plan stops there
bool singularAtStart(const Model& model, const PlanConfig& cfg) {
  ReactionlessOde ode(model, cfg.reactionlessOptions(model));
  VecX y(ode.size());
  y << cfg.base.position, cfg.base.quaternion, Eigen::Map<const VecX>(cfg.q0.data(), model.njoints);
  double g[ReactionlessOde::kNumRoots];
  ode.roots(0.0, y.data(), g);
  return g[ReactionlessOde::Singular] <= 0.0;
}

// the tf that tf auto chose for run (run.tf): the first step within it, inside [1e-6, 1e9] s, and
// the run's samples within their limit
void checkAutoTf(const PlanConfig& run) {
  checkFirstStep(run.integrator.initial_step, run.tf, "initial_step", "the segment length tf (auto: " +
                                                                         numberText(run.tf) + " s)");
  if (!(run.tf >= 1e-6 && run.tf <= 1e9))
    throw InputError("tf: auto chose " + numberText(run.tf) + " s, outside [1e-6, 1e9] s");
  checkRunSize(run, run.tf);
}

// the plan ended at rest: a next segment can start from its end
bool endedAtRest(StopReason reason) {
  return reason == StopReason::GoalReached || reason == StopReason::Stalled || reason == StopReason::MaxSegments;
}

// Cartesian goals: the timed path's end poses decide the stop reason (the solve's reason when it
// ended short at rest)
void judgeCartesian(const Model& model, const PlanConfig& cfg, const ShootingReport& shot, PlanResult& r) {
  const VecX end = r.segments.empty() ? VecX(Eigen::Map<const VecX>(cfg.q0.data(), model.njoints))
                                      : VecX(r.segments.back().q_end);
  r.ee_goal_error = endEffectorGoalError(model, cfg, end, r.final_base);
  const bool reached = r.ee_goal_error <= cfg.ee_tol;
  if (reached && (r.stop_reason == StopReason::GoalReached || r.stop_reason == StopReason::Stalled ||
                  r.stop_reason == StopReason::MaxSegments))
    r.stop_reason = StopReason::GoalReached;
  else if (!reached && r.stop_reason != StopReason::JointLimit && r.stop_reason != StopReason::Singular)
    r.stop_reason = shot.reason == StopReason::GoalReached ? StopReason::Stalled : shot.reason;
  r.goal_reached = r.stop_reason == StopReason::GoalReached;
}

// sigma_min / sigma_max of J P at the start below which the line is not tried (rank deficient)
constexpr double kLineRankCut = 1e-9;

// cartesian_path line: the straight-line segment from q0 (ReactionlessOde::setSegmentLine), ending
// at its goal event; when it ends at rest short of the goals (the line's end at s = 1, off the
// goals: damped near a singularity of J P, or directions J P cannot move), the shooting solves the
// rest from there, as one more segment. A line stopped mid-motion (joint_limit, singular) ends the plan
PlanResult runLinePlan(const Model& model, const PlanConfig& cfg, const PlanConfig& run, PlanSampleSink* sink,
                       PlanOutputs outputs, std::chrono::steady_clock::time_point wall0) {
  const int n = model.njoints;
  const VecX q0 = Eigen::Map<const VecX>(cfg.q0.data(), n);
  // the shooting alone from q0 (cartesian_path free), the report saying why the line was not used
  // (line_segments 0): reason, where it ended, its smallest sigma_min(J P); extra_rhs the right-hand
  // sides spent on the line and on a shooting from its end that did not reach the goals; the joint
  // whose limit stopped the line (line_reason joint_limit)
  auto shootingAlone = [&](StopReason line_reason, double line_error, double line_sigma, long extra_rhs,
                           int limit_joint = -1, bool limit_upper = false) {
    PlanConfig free = cfg;
    free.cartesian_path = CartesianPath::Free;
    PlanResult r = runShootingPlan(model, free, sink, outputs);
    r.shooting.line_reason = line_reason;
    r.shooting.line_limit_joint = limit_joint;
    r.shooting.line_limit_upper = limit_upper;
    r.shooting.line_error = line_error;
    r.shooting.line_min_sigma = line_sigma;
    r.rhs_evaluations += extra_rhs;
    r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    return r;
  };
  {
    // J P without full row rank at the start (more Cartesian rows than the null space has
    // directions, or a singular start): no straight line can be followed
    ReactionlessOde ode(model, cfg.reactionlessOptions(model));
    ode.setLineTargets(lineTargets(model, cfg.ee_goals, cfg.ee_frame, cfg.base, q0));
    double smin = 0.0, smax = 0.0;
    ode.lineSingularValues(q0, smin, smax);
    if (!(smin > kLineRankCut * smax))
      return shootingAlone(StopReason::OutOfReach, endEffectorGoalError(model, cfg, q0, cfg.base), smin, 0);
  }
  // the line's path first, unsampled (it does not depend on tf or sample_dt), and the shooting from
  // its end when it ends short at rest: the plan is the line (and that shooting) only when it
  // reaches the goals. Otherwise (the line stopped mid-motion at a joint limit or singularity, or
  // the shooting from its end did not converge: a badly conditioned end near a singular J P) the
  // shooting alone from q0
  // With tf auto that first run is tf auto's finely sampled reference run of the line: the steps,
  // events and end of a run do not depend on its samples or outputs (runPlanFixedRoots: roots once
  // per step), so its end is the summary-only run's bit for bit and the line is integrated twice,
  // not three times. Only the smallest sigma_min(J P), taken at the samples, is that of other
  // samples: where the line is not used (the report's line_min_sigma) the summary-only run gives it
  PlanConfig probe_cfg = run;
  probe_cfg.tf_auto = false;
  DiscardSamples discard;
  PlanConfig ref = probe_cfg;  // tf auto's reference run (its tf, fine samples)
  ref.sample_dt = run.tf / kAutoReferenceSamples;
  const PlanResult probe =
      run.tf_auto ? runPlanFixed(model, ref, &discard, PlanOutputs::Samples, nullptr, 0.0, nullptr, false, /*line=*/true)
                  : runPlanFixed(model, probe_cfg, nullptr, PlanOutputs::SummaryOnly, nullptr, 0.0, nullptr, false,
                                 /*line=*/true);
  // the line's smallest sigma_min(J P) at the plan's own samples (summary-only), for the report of
  // a plan that does not use the line; with tf auto its right-hand sides come on top of the reference's
  long probe_rhs = probe.rhs_evaluations;
  auto probeSigma = [&]() {
    if (!run.tf_auto) return probe.min_line_sigma;
    const PlanResult p =
        runPlanFixed(model, probe_cfg, nullptr, PlanOutputs::SummaryOnly, nullptr, 0.0, nullptr, false, /*line=*/true);
    probe_rhs += p.rhs_evaluations;
    return p.min_line_sigma;
  };
  const VecX probe_end = probe.segments.empty() ? q0 : VecX(probe.segments.back().q_end);
  const double probe_error = endEffectorGoalError(model, cfg, probe_end, probe.final_base);
  ShootingReport shot;
  VecX theta_end;
  const bool shoot = probe_error > cfg.ee_tol;
  if (shoot) {
    if (!endedAtRest(probe.stop_reason) || probe.segments.empty()) {
      const double sigma = probeSigma();
      return shootingAlone(probe.stop_reason, probe_error, sigma, probe_rhs, probe.limit_joint, probe.limit_upper);
    }
    // the shooting on the Cartesian residual, from where the line ended (the base there too: world
    // goals keep their centre of mass)
    PlanConfig from = cfg;
    from.q0.assign(probe_end.data(), probe_end.data() + n);
    from.base = probe.final_base;
    shot = solveShooting(model, from, &theta_end);
    if (shot.reason != StopReason::GoalReached) {
      const double sigma = probeSigma();
      return shootingAlone(probe.stop_reason, probe_error, sigma, probe_rhs + shot.rhs_evaluations);
    }
  }
  // tf auto with a shooting segment after the line: one tf for both (simulate times every segment
  // with the plan's tf), the shortest within the limits of either, from finely sampled reference runs
  // of each (their paths do not depend on tf). The line alone would choose it from itself, and the
  // shooting's segment could then break the limits
  PlanConfig timed = run;
  long r_extra_rhs = 0;
  struct {
    double scale = 0.0, effort = 0.0, shortest = 0.0;
  } common;
  if (shoot && run.tf_auto) {
    const PlanResult& line_ref = probe;  // the line's reference run (above)
    PlanConfig piece_ref = ref;
    piece_ref.q0.assign(probe_end.data(), probe_end.data() + n);
    piece_ref.qf.assign(theta_end.data(), theta_end.data() + n);
    piece_ref.base = probe.final_base;
    const PlanResult shot_ref =
        runPlanFixed(model, piece_ref, &discard, PlanOutputs::Samples, &shot.segment_coefficients.front(), 0.0, &cfg.base);
    common.shortest = std::max(line_ref.shortest_tf_within_limits, shot_ref.shortest_tf_within_limits);
    timed.tf_auto = false;
    if (common.shortest > 0.0) {
      timed.tf = common.shortest * (1.0 + cfg.tf_margin);
      common.scale = ref.tf / timed.tf;
      common.effort = std::max(line_ref.max_effort_ratio, shot_ref.max_effort_ratio);
    }
    checkAutoTf(timed);
    r_extra_rhs = shot_ref.rhs_evaluations;
  }
  // the timed plan: the line, sampled, and the solved shooting from its end (the line alone with tf
  // auto: timed from its reference run, the probe)
  PlanResult r = !shoot && run.tf_auto ? timedFromReference(model, timed, ref, probe, sink, outputs, nullptr, true)
                                       : runPlanTimed(model, timed, sink, outputs, nullptr, /*line=*/true);
  r.rhs_evaluations += r_extra_rhs;
  const VecX end = r.segments.empty() ? q0 : VecX(r.segments.back().q_end);
  if (!shoot) {
    shot.coefficients = MatX::Zero(n, cfg.modes + 1);
    shot.end_joint_position = end;
    shot.reason = StopReason::GoalReached;
  }
  shot.line_segments = 1;
  shot.line_reason = r.stop_reason;
  shot.line_error = endEffectorGoalError(model, cfg, end, r.final_base);
  shot.line_min_sigma = r.min_line_sigma;
  if (!shoot) {
    shot.residual = shot.line_error;
    shot.residuals = {shot.line_error};
  }
  r.rhs_evaluations += probe_rhs;
  if (shoot && endedAtRest(r.stop_reason) && !r.segments.empty()) {
    PlanConfig piece = run;
    piece.q0.assign(end.data(), end.data() + n);
    piece.qf.assign(theta_end.data(), theta_end.data() + n);
    piece.base = r.final_base;
    piece.tf = r.tf;
    piece.tf_auto = false;
    const SegmentRecord& last = r.segments.back();
    const PlanResult f = runPlanFixed(model, piece, sink, outputs, &shot.segment_coefficients.front(), last.t_end,
                                      &cfg.base, /*skip_first=*/true);
    appendRun(r, f, sink, outputs);
    r.stop_reason = f.stop_reason;
    r.rhs_evaluations += shot.rhs_evaluations;
  }
  if (common.scale > 0.0) {  // the references' effort ratio at the tf used (torques as 1/tf^2)
    r.max_effort_ratio = common.effort * common.scale * common.scale;
    r.shortest_tf_within_limits = common.shortest;
  }
  r.method = PlanMethod::Shooting;
  // the line ran toward Cartesian goals, its joint "goal" a stand-in (q0): its errors, null
  // fraction and the plan's goal error against the joints' end instead (/config/qf, as the
  // shooting segments' are)
  const VecX joints_end = r.segments.empty() ? q0 : VecX(r.segments.back().q_end);
  if (!r.segments.empty()) {
    SegmentRecord& line_seg = r.segments.front();
    line_seg.error_start = (line_seg.q_start - joints_end).cwiseAbs().maxCoeff();
    line_seg.error_end = (line_seg.q_end - joints_end).cwiseAbs().maxCoeff();
    const VecX e = joints_end - line_seg.q_end;
    line_seg.null_fraction = 0.0;
    if (e.norm() > 0.0 && cfg.rns != RnsMode::None) {
      ReactionlessOde ode(model, cfg.reactionlessOptions(model));
      VecX projected(n);
      ode.project(line_seg.q_end, e, projected);
      line_seg.null_fraction = projected.norm() / e.norm();
    }
    if (r.segments.size() == 1) {
      r.goal_error = r.goal_error_norm = r.null_fraction = 0.0;
    }
  }
  judgeCartesian(model, cfg, shot, r);
  r.shooting = std::move(shot);
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

PlanResult runShootingPlan(const Model& model, const PlanConfig& cfg, PlanSampleSink* sink, PlanOutputs outputs) {
  const auto wall0 = std::chrono::steady_clock::now();
  const int n = model.njoints;
  const VecX q0 = Eigen::Map<const VecX>(cfg.q0.data(), n);
  PlanConfig run = cfg;
  run.max_segments = 1;
  run.integrator = shootingIntegratorOptions(cfg.integrator);  // as tight as the solve's
  // shooting_start rns: Extended RNS first, as the plan's first segments (at the shooting's
  // tolerances); the shooting starts where it stopped at rest short of the goal
  PlanResult r;
  bool after_rns = false;  // the plan starts with Extended RNS segments
  VecX a = q0;             // where the shooting starts
  if (cfg.shooting_start == ShootingStart::Rns) {
    PlanConfig rns = cfg;
    rns.method = PlanMethod::Rns;
    rns.goal_tol = cfg.goalTolerance();
    rns.integrator = run.integrator;
    rns.allow_reaction = false;
    r = runPlanTimed(model, rns, sink, outputs, nullptr);
    after_rns = true;
    if (r.goal_reached || !finishable(r.stop_reason) || r.segments.empty()) {
      // reached, or stopped mid-motion or at its start: nothing to shoot from
      r.method = PlanMethod::Shooting;
      r.shooting.start = ShootingStart::Rns;
      r.shooting.rns_segments = static_cast<int>(r.segments.size());
      r.shooting.coefficients = MatX::Zero(n, cfg.modes + 1);
      r.shooting.reason = r.stop_reason;
      r.shooting.residual = r.goal_error;
      r.shooting.residuals = {r.goal_error};
      r.shooting.end_joint_position = r.segments.empty() ? q0 : VecX(r.segments.back().q_end);
      r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      return r;
    }
    a = r.segments.back().q_end;
  }
  const bool cartesian = !cfg.ee_goals.empty();
  if (cartesian && cfg.cartesian_path == CartesianPath::Line) return runLinePlan(model, cfg, run, sink, outputs, wall0);
  VecX theta_end;
  ShootingReport shot;
  if (!after_rns && singularAtStart(model, cfg)) {
    // the timed plan stops at its first sample (singular_stop above the start's sigma ratio): no
    // solve for a path that would not run
    shot.coefficients = MatX::Zero(n, cfg.modes + 1);
    shot.segment_coefficients = {shot.coefficients};
    shot.reason = StopReason::Singular;
    theta_end = q0;
    shot.end_joint_position = theta_end;
    shot.residual = cfg.ee_goals.empty()
                        ? (Eigen::Map<const VecX>(cfg.qf.data(), n) - theta_end).cwiseAbs().maxCoeff()
                        : endEffectorGoalError(model, cfg, theta_end, cfg.base);
    shot.residuals = {shot.residual};
  } else {
    PlanConfig from = cfg;
    from.q0.assign(a.data(), a.data() + n);
    shot = solveShooting(model, from, &theta_end);
  }
  shot.start = cfg.shooting_start;
  shot.rns_segments = after_rns ? static_cast<int>(r.segments.size()) : 0;
  // Cartesian goals: the joints' goal is where the solved drive ends
  if (cartesian) run.qf.assign(theta_end.data(), theta_end.data() + theta_end.size());
  // the timed segments, each toward qf: the first one a plan of its own (tf auto chooses the tf
  // from it) unless it continues the RNS part; each next one from where the last ended, at that tf
  const int S = static_cast<int>(shot.segment_coefficients.size());
  for (int s = 0; s < S; ++s) {
    PlanConfig piece = run;
    if (s == 0 && !after_rns) {
      r = runPlanTimed(model, piece, sink, outputs, &shot.segment_coefficients[0]);
      continue;
    }
    if (!endedAtRest(r.stop_reason) || r.segments.empty()) break;  // stopped mid-motion: no next segment
    const SegmentRecord& last = r.segments.back();
    piece.q0.assign(last.q_end.data(), last.q_end.data() + n);
    piece.base = r.final_base;
    piece.tf = r.tf;
    piece.tf_auto = false;
    const PlanResult f = runPlanFixed(model, piece, sink, outputs, &shot.segment_coefficients[static_cast<std::size_t>(s)],
                                      last.t_end, &cfg.base, /*skip_first=*/true);
    appendRun(r, f, sink, outputs);
    r.stop_reason = f.stop_reason;
  }
  r.method = PlanMethod::Shooting;
  if (cartesian) {
    judgeCartesian(model, cfg, shot, r);
  } else if (!r.goal_reached && (r.stop_reason == StopReason::Stalled || r.stop_reason == StopReason::MaxSegments)) {
    // the timed path ended short: of the solve's reason, or (the solve reached the goal, the
    // timed integration of the same path did not, by its accuracy) stalled
    r.stop_reason = shot.reason == StopReason::GoalReached ? StopReason::Stalled : shot.reason;
  }
  r.rhs_evaluations += shot.rhs_evaluations;  // every right-hand side: the solve's too
  r.shooting = std::move(shot);
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

PlanResult runPlanTimed(const Model& model, const PlanConfig& cfg, PlanSampleSink* sink, PlanOutputs outputs,
                        const MatX* modes, bool line) {
  if (!cfg.tf_auto) return runPlanFixed(model, cfg, sink, outputs, modes, 0.0, nullptr, false, line);
  // the path does not depend on tf: one finely sampled reference run gives the ratios at any tf
  const auto wall0 = std::chrono::steady_clock::now();
  PlanConfig ref = cfg;
  ref.tf_auto = false;
  ref.sample_dt = cfg.tf / kAutoReferenceSamples;
  DiscardSamples discard;
  const PlanResult r0 = runPlanFixed(model, ref, &discard, PlanOutputs::Samples, modes, 0.0, nullptr, false, line);
  PlanResult r = timedFromReference(model, cfg, ref, r0, sink, outputs, modes, line);
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

PlanResult timedFromReference(const Model& model, const PlanConfig& cfg, const PlanConfig& ref, const PlanResult& r0,
                              PlanSampleSink* sink, PlanOutputs outputs, const MatX* modes, bool line) {
  const auto wall0 = std::chrono::steady_clock::now();
  PlanConfig run = cfg;
  run.tf_auto = false;
  if (r0.shortest_tf_within_limits > 0.0) run.tf = r0.shortest_tf_within_limits * (1.0 + cfg.tf_margin);
  checkAutoTf(run);
  PlanResult r = runPlanFixed(model, run, sink, outputs, modes, 0.0, nullptr, false, line);
  // the effort ratio of the finely sampled reference, scaled to the tf used (torques as 1/tf^2),
  // rather than that of this run's samples, which can be few at a short tf (and none summary
  // only); the velocity ratio is this run's own, from its step ends as without tf auto
  if (r0.shortest_tf_within_limits > 0.0) {
    const double scale = ref.tf / run.tf;
    r.max_effort_ratio = r0.max_effort_ratio * scale * scale;
    r.shortest_tf_within_limits = r0.shortest_tf_within_limits;
  } else if (outputs == PlanOutputs::SummaryOnly) {
    // nothing limited moved (at the goal, frozen, singular start): both ratios are 0 in the
    // reference as in a sampled run, and the summary-only run did not compute them (run.tf is ref.tf)
    r.max_effort_ratio = r0.max_effort_ratio;
    r.shortest_tf_within_limits = r0.shortest_tf_within_limits;
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

// how runPlanFixedRoots evaluates the singular root (ReactionlessProblem): bounded, or exact after
// a bounded run that may differ from an exact one, whose first `delivered` samples the sink has
struct RootMode {
  bool bounded = true;
  long delivered = 0;       ///< bounded: samples given to the sink; exact: samples not to give again
  bool may_differ = false;  ///< bounded: the run may differ from an exact one (however it ended)
};

// thrown by a bounded run that may differ from an exact one, before it gives the sink a sample
struct ExactRootsNeeded {};

PlanResult runPlanFixedRoots(const Model& model, const PlanConfig& cfg, PlanSampleSink* sink, PlanOutputs outputs,
                             const MatX* modes, double t0, const BasePose* reference, bool skip_first, bool line,
                             RootMode& mode);

PlanResult runPlanFixed(const Model& model, const PlanConfig& cfg, PlanSampleSink* sink, PlanOutputs outputs,
                        const MatX* modes, double t0, const BasePose* reference, bool skip_first, bool line) {
  // the singular root bounded where it is safely positive (no eigenvalues there), which gives the
  // run of exact roots as long as the singular root is positive (a root search compares values
  // only across a sign change). Where it is not (a singular event, or a root that turned back),
  // the run stops before its next sample and runs again with exact roots: its samples up to there
  // were those of the exact run, so the sink does not get them again
  const auto wall0 = std::chrono::steady_clock::now();
  RootMode mode;
  try {
    return runPlanFixedRoots(model, cfg, sink, outputs, modes, t0, reference, skip_first, line, mode);
  } catch (const ExactRootsNeeded&) {
  } catch (...) {
    if (!mode.may_differ) throw;  // the exact run would fail the same way
  }
  mode.bounded = false;
  PlanResult r = runPlanFixedRoots(model, cfg, sink, outputs, modes, t0, reference, skip_first, line, mode);
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

PlanResult runPlanFixedRoots(const Model& model, const PlanConfig& cfg, PlanSampleSink* sink, PlanOutputs outputs,
                             const MatX* modes, double t0, const BasePose* reference, bool skip_first, bool line,
                             RootMode& mode) {
  const auto wall0 = std::chrono::steady_clock::now();
  const int n = model.njoints;
  const ReactionlessOptions ro = cfg.reactionlessOptions(model);
  ReactionlessOde ode(model, ro);
  ReactionlessProblem problem(ode, mode.bounded);
  // mode.may_differ however the run ends, by an exception too
  struct MayDiffer {
    const ReactionlessProblem& problem;
    RootMode& mode;
    ~MayDiffer() {
      if (mode.bounded) mode.may_differ = problem.boundedRootsMayDiffer();
    }
  } report{problem, mode};
  long given = 0;  // samples for the sink so far (an exact run's first mode.delivered: the sink has them)
  if (cfg.recordsLineSigma())
    ode.setLineTargets(lineTargets(model, cfg.ee_goals, cfg.ee_frame, cfg.base,
                                   Eigen::Map<const VecX>(cfg.q0.data(), n)));
  LineOptions line_options;
  line_options.gain = kLineGain;
  line_options.damping = cfg.line_damping;
  line_options.ee_tol = cfg.ee_tol;

  const VecX goal = Eigen::Map<const VecX>(cfg.qf.data(), n);
  VecX y(ode.size());
  y << cfg.base.position, cfg.base.quaternion, Eigen::Map<const VecX>(cfg.q0.data(), n);
  const Vec3 r_start = reference ? reference->position : cfg.base.position;
  const Mat3 R_start = detail::startRotation(reference ? reference->quaternion : cfg.base.quaternion);

  PlanResult res;
  ReactionlessSample s = ode.makeSample();  // reused: sampling allocates nothing per sample
  const bool summary_only = outputs == PlanOutputs::SummaryOnly;
  // The rate maxima are taken at the integrator's step ends (below), the start, the events and
  // the segment ends, in every output mode: at a step end the root function has just computed
  // the kinematics and coupling of that very state (ReactionlessOde's cache), so its rates cost
  // the projection and the momentum, while a grid sample interpolated inside a step is a new
  // state (about one right-hand side). So a summary-only run evaluates nothing at a grid sample
  // and gives the same maxima as a full one. The full outputs' velocities at every sample also
  // go into shortest_tf_within_limits (with the torques), which tf auto's reference runs need.
  double sampled_velocity_ratio = 0.0;
  struct StepEnds final : StepObserver {
    StepEnds(const Model& m, ReactionlessOde& o, PlanResult& r) : model(m), ode(o), res(r), x(o.makeSample()) {}
    void stepEnd(double t, const double* state) override {
      ode.evaluateRates(t, state, x);
      addRateMaxima(res, model, x);
    }
    const Model& model;
    ReactionlessOde& ode;
    PlanResult& res;
    ReactionlessSample x;
  } step_ends(model, ode, res);
  bool first = true, skip = skip_first;
  auto record = [&](double t, int event) {
    if (mode.bounded && problem.boundedRootsMayDiffer()) throw ExactRootsNeeded{};
    const bool rates_point = first || event != 0;  // the start, an event or a segment end
    first = false;
    if (skip) {
      skip = false;
      return;
    }
    ++res.samples;
    if (summary_only) {
      // the rates where the summary takes them, and a line's sigma_min(J P) at every sample
      if (rates_point || line) ode.evaluateRates(t, y.data(), s);
      if (line) res.min_line_sigma = std::min(res.min_line_sigma, ode.lastLineSigmaMin());  // from the line's rates
    } else {
      ode.evaluate(t, y.data(), s);
      if (sink) {
        if (mode.bounded || given >= mode.delivered) sink->sample(t, y, s, event);
        ++given;
        if (mode.bounded) mode.delivered = given;
      } else {
        res.time.push_back(t);
        res.state.push_back(y);
        res.sample.push_back(s);
        res.sample_event.push_back(event);
      }
      res.min_sigma_ratio = std::min(res.min_sigma_ratio, s.sigma_ratio);
      res.min_line_sigma = std::min(res.min_line_sigma, s.line_sigma_min);
      for (int j = 0; j < n; ++j) {
        const double v = model.velocity_limit[j], e = model.effort_limit[j];
        if (v > 0.0 && std::isfinite(v))
          sampled_velocity_ratio = std::max(sampled_velocity_ratio, std::abs(s.joint_velocity[j]) / v);
        if (e > 0.0 && std::isfinite(e))
          res.max_effort_ratio = std::max(res.max_effort_ratio, std::abs(s.joint_torque[j]) / e);
      }
    }
    detail::addStateSample(res, y, r_start, R_start);
    if (rates_point) addRateMaxima(res, model, s);
  };
  // |P e| / |e| at the current joint angles (0 when the error lies in the row space), by the
  // ODE's own projection (its workspaces are those of the same model and options, and a
  // projection depends on its inputs alone: the same bits as fresh workspaces, without building
  // them, and their generic ranks, at every segment end)
  VecX error(n), projected(n);
  auto nullFraction = [&]() {
    error = goal - y.tail(n);
    if (error.norm() == 0.0 || cfg.rns == RnsMode::None) return 0.0;
    ode.project(y.tail(n), error, projected);
    return projected.norm() / error.norm();
  };

  // initial checks: at the goal already, an empty null space, a singular start
  // (the first sample carries the event that ends the run there, as a later event's sample does)
  auto startSegment = [&](double t_start) {
    if (modes)
      ode.setSegmentModes(t_start, cfg.tf, *modes, goal);
    else if (line)
      ode.setSegmentLine(t_start, cfg.tf, line_options);
    else
      ode.setSegment(t_start, cfg.tf, y.tail(n), goal);
  };
  startSegment(t0);
  {
    double g[ReactionlessOde::kNumRoots];
    ode.roots(t0, y.data(), g);
    VecX yd(ode.size());
    const RnsReport rep = ode.rates(t0 + 0.5 * cfg.tf, y.data(), yd.data());
    res.frozen_blocks = rep.frozen_blocks;
    int event = 0;
    // a drive (shooting) is judged at its end, where it also ends when nothing can move: the start
    if (g[ReactionlessOde::GoalReached] <= 0.0 ||
        (modes && rep.empty_null_space && maxAbsError(y.tail(n), goal) <= cfg.goalTolerance())) {
      res.stop_reason = StopReason::GoalReached;
      event = 1 + ReactionlessOde::GoalReached;
    } else if (rep.empty_null_space) {
      res.stop_reason = StopReason::EmptyNullSpace;
    } else if (g[ReactionlessOde::Singular] <= 0.0) {
      res.stop_reason = StopReason::Singular;
      event = 1 + ReactionlessOde::Singular;
    }
    record(t0, event);
  }

  // roots are checked once per step, not also at each grid time: the steps, the events and their
  // times are then those of any sample_dt (and of a summary-only run), the grid samples
  // interpolated within the steps
  IntegratorOptions stepping = cfg.integrator;
  stepping.roots_at_outputs = false;
  std::unique_ptr<Integrator> integ;
  if (res.stop_reason == StopReason::None) {
    integ = makeIntegrator(problem, stepping);
    integ->setStepObserver(&step_ends);  // the rate maxima at every step end
  }
  double t = t0;
  long grid = 1;  // next grid sample index: t = t0 + grid * sample_dt
  IntegratorStats before;
  for (int k = 0; k < cfg.max_segments && res.stop_reason == StopReason::None; ++k) {
    SegmentRecord seg;
    seg.t_start = t;
    seg.q_start = y.tail(n);
    seg.error_start = maxAbsError(y.tail(n), goal);
    startSegment(t);
    integ->reset(t, y.data());
    const double t_end = t + cfg.tf;
    integ->setHorizon(t_end);  // the first step sized for the segment, not the first sample
    // no step crosses the segment's end, where the quartic profile joins the next segment's (or
    // rest) with a jump in its higher derivatives: the end is a step end, not a point
    // interpolated inside a step across the kink
    integ->setStopTime(t_end);
    StopReason event = StopReason::None;
    while (event == StopReason::None) {
      double tgrid = t0 + grid * cfg.sample_dt;
      // a grid time within rounding before the segment's end is the end itself (one sample, not
      // two 1e-16 s apart)
      if (tgrid < t_end && t_end - tgrid <= 1e-9 * std::max(1.0, t_end)) tgrid = t_end;
      double tr = t;
      const AdvanceStatus st = integ->advance(tgrid, y.data(), &tr);
      t = tr;
      // a grid time within rounding of an event is the same sample
      const bool on_grid = std::abs(tgrid - t) <= 1e-9 * std::max(1.0, t);
      if (st == AdvanceStatus::ReachedTime && t == t_end) {  // the stop time: the segment's end
        if (on_grid) ++grid;
        event = StopReason::SegmentEnd;
        record(t, 1 + ReactionlessOde::SegmentEnd);
        break;
      }
      if (st == AdvanceStatus::ReachedTime) {
        record(t, 0);
        ++grid;
        continue;
      }
      int flags[ReactionlessOde::kNumRoots];
      integ->rootInfo(flags);
      if (on_grid) ++grid;
      if (flags[ReactionlessOde::GoalReached] != 0) {
        event = StopReason::GoalReached;
        record(t, 1 + ReactionlessOde::GoalReached);
      } else if (flags[ReactionlessOde::Singular] < 0) {
        event = StopReason::Singular;
        record(t, 1 + ReactionlessOde::Singular);
      } else if (flags[ReactionlessOde::JointLimit] < 0) {
        event = StopReason::JointLimit;
        // the joint nearest beyond its limits is the one that stopped it
        double nearest = std::numeric_limits<double>::infinity();
        for (int j = 0; j < n; ++j)
          for (const bool upper : {false, true}) {
            const double room = upper ? model.upper[j] - y[7 + j] : y[7 + j] - model.lower[j];
            if (room < nearest) {
              nearest = room;
              res.limit_joint = j;
              res.limit_upper = upper;
            }
          }
        // the event fires kLimitEventSlack beyond the limit: the end is put on it, so that it is
        // a valid start for the next plan (q0 outside the limits is refused); a leader within the
        // range that keeps its followers inside theirs, the followers where it puts them
        for (int j = 0; j < n; ++j) {
          if (model.mimic_leader[j] >= 0) continue;
          double lo = model.lower[j], hi = model.upper[j];
          cutToFollowersLimits(model, j, lo, hi);
          if (lo <= hi) y[7 + j] = std::clamp(y[7 + j], lo, hi);
        }
        for (int j = 0; j < n; ++j)  // (clamped too, a guard: cutToFollowersLimits keeps the product inside)
          if (model.mimic_leader[j] >= 0)
            y[7 + j] = std::clamp(model.mimic_multiplier[j] * y[7 + model.mimic_leader[j]] + model.mimic_offset[j],
                                  model.lower[j], model.upper[j]);
        record(t, 1 + ReactionlessOde::JointLimit);
      } else if (flags[ReactionlessOde::SegmentEnd] != 0) {
        event = StopReason::SegmentEnd;
        record(t, 1 + ReactionlessOde::SegmentEnd);
      }
      // a root that turned back (e.g. the sigma ratio rising again) is not an event: go on
    }
    const IntegratorStats now = integ->stats();
    seg.stats = now.since(before);
    before = now;
    seg.t_end = t;
    seg.q_end = y.tail(n);
    seg.error_end = maxAbsError(y.tail(n), goal);
    seg.null_fraction = nullFraction();
    seg.end_event = event;
    seg.rns = cfg.rns;
    res.segments.push_back(seg);
    if (event != StopReason::SegmentEnd) {
      res.stop_reason = event;
    } else if (line ? ode.lineError(y.tail(n)) <= cfg.ee_tol : seg.error_end <= cfg.goalTolerance()) {
      res.stop_reason = StopReason::GoalReached;
    } else if (!line && std::abs(seg.error_start - seg.error_end) < cfg.stall_tol * seg.error_start) {
      res.stop_reason = StopReason::Stalled;
    }
  }
  if (res.stop_reason == StopReason::None) res.stop_reason = StopReason::MaxSegments;
  if (integ) res.stats = integ->stats();
  res.rhs_evaluations = problem.rhsCalls();
  res.damped_rhs_evaluations = problem.dampedCalls();
  res.goal_reached = res.stop_reason == StopReason::GoalReached;
  res.goal_error = maxAbsError(y.tail(n), goal);
  res.goal_error_norm = (y.tail(n) - goal).norm();
  res.null_fraction = nullFraction();
  res.final_base_displacement = (y.head<3>() - r_start).norm();
  res.final_base = BasePose{y.head<3>(), y.segment<4>(3)};
  // from the torques of the samples and the velocities of every point that has them: the samples
  // and the rate points (the full outputs; NaN below without them)
  res.shortest_tf_within_limits =
      cfg.tf * std::max({sampled_velocity_ratio, res.max_velocity_ratio, std::sqrt(res.max_effort_ratio)});
  if (summary_only) {  // not computed (PlanOutputs::SummaryOnly)
    const double nan = std::numeric_limits<double>::quiet_NaN();
    res.min_sigma_ratio = res.max_effort_ratio = res.shortest_tf_within_limits = nan;
    if (!line) res.min_line_sigma = nan;
  }
  res.tf = cfg.tf;
  if (mode.bounded && problem.boundedRootsMayDiffer()) throw ExactRootsNeeded{};
  res.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

// the reasons a reactionless plan ends short of its goal that the least-reaction finish completes:
// those that end it at rest (a segment run to its end). Not the events that stop a path mid-motion
// (singular, joint_limit: the joints still move, and a finish from rest would jump their rates),
// nor a run that moved nothing (empty_null_space), nor bad input or a failed integration
// (exceptions: no result)
bool finishable(StopReason reason) {
  switch (reason) {
    case StopReason::Stalled:
    case StopReason::MaxSegments:
    case StopReason::OutOfReach:
    case StopReason::ShootingSingular:
    case StopReason::MaxIterations: return true;
    default: return false;
  }
}

// one unprojected segment (RnsMode::None: theta' = zeta', the quartic profile along the straight
// line to qf) from `from` with the base at `base`, its maxima measured from the plan's start
PlanConfig unprojectedMove(const PlanConfig& cfg, double tf, const VecX& from, const BasePose& base) {
  PlanConfig c = cfg;
  c.goal_tol = cfg.goalTolerance();  // the plan's (method rns would default to 1e-6)
  c.method = PlanMethod::Rns;
  c.rns = RnsMode::None;
  c.max_segments = 1;
  c.tf_auto = false;
  c.tf = tf;
  c.limit_gain = 0.0;  // unprojected, the limit term would bend the line off its goal
  c.allow_reaction = false;
  // as tight as the plan's own integration (the shooting's: shootingIntegratorOptions)
  if (cfg.method == PlanMethod::Shooting) c.integrator = shootingIntegratorOptions(cfg.integrator);
  c.q0.assign(from.data(), from.data() + from.size());
  c.base = base;
  return c;
}

// the larger / smaller of a and b, NaN when either is (a maximum not computed: PlanOutputs::SummaryOnly)
double maxOrNan(double a, double b) { return std::isnan(a) || std::isnan(b) ? a + b : std::max(a, b); }
double minOrNan(double a, double b) { return std::isnan(a) || std::isnan(b) ? a + b : std::min(a, b); }

// appends f, a run that continued r from its last sample (runPlanFixed's skip_first), to r: its
// samples (to the sink or into r), segments, end state and goal error, and the maxima over both
void appendRun(PlanResult& r, const PlanResult& f, PlanSampleSink* sink, PlanOutputs outputs) {
  r.samples += f.samples;
  r.limit_joint = f.limit_joint;  // the later run's stop is the plan's
  r.limit_upper = f.limit_upper;
  if (sink == nullptr && outputs == PlanOutputs::Samples) {
    r.time.insert(r.time.end(), f.time.begin(), f.time.end());
    r.state.insert(r.state.end(), f.state.begin(), f.state.end());
    r.sample.insert(r.sample.end(), f.sample.begin(), f.sample.end());
    r.sample_event.insert(r.sample_event.end(), f.sample_event.begin(), f.sample_event.end());
  }
  r.segments.insert(r.segments.end(), f.segments.begin(), f.segments.end());
  r.goal_reached = f.goal_reached;
  r.goal_error = f.goal_error;
  r.goal_error_norm = f.goal_error_norm;
  r.null_fraction = f.null_fraction;
  r.final_base = f.final_base;
  r.final_base_displacement = f.final_base_displacement;
  r.max_attitude_deviation = std::max(r.max_attitude_deviation, f.max_attitude_deviation);
  r.max_base_displacement = std::max(r.max_base_displacement, f.max_base_displacement);
  r.max_angular_momentum = std::max(r.max_angular_momentum, f.max_angular_momentum);
  r.max_linear_momentum = std::max(r.max_linear_momentum, f.max_linear_momentum);
  r.max_quaternion_norm_error = std::max(r.max_quaternion_norm_error, f.max_quaternion_norm_error);
  r.min_sigma_ratio = minOrNan(r.min_sigma_ratio, f.min_sigma_ratio);
  r.min_line_sigma = minOrNan(r.min_line_sigma, f.min_line_sigma);
  r.max_velocity_ratio = std::max(r.max_velocity_ratio, f.max_velocity_ratio);
  r.max_effort_ratio = maxOrNan(r.max_effort_ratio, f.max_effort_ratio);
  r.shortest_tf_within_limits = maxOrNan(r.shortest_tf_within_limits, f.shortest_tf_within_limits);
  r.rhs_evaluations += f.rhs_evaluations;
  r.stats += f.stats;
}

void finishWithReaction(const Model& model, const PlanConfig& cfg, PlanSampleSink* sink, PlanOutputs outputs,
                        PlanResult& r) {
  const auto wall0 = std::chrono::steady_clock::now();
  const int n = model.njoints;
  ReactionReport& rep = r.reaction;
  rep.requested = true;
  rep.reactionless_reason = r.stop_reason;
  rep.reactionless_goal_error = r.goal_error;
  rep.reactionless_rhs_evaluations = r.rhs_evaluations;
  rep.reactionless_max_attitude_deviation = r.max_attitude_deviation;
  // the direct move from the start, for comparison: summary only, nothing kept
  const VecX q0 = Eigen::Map<const VecX>(cfg.q0.data(), n);
  const PlanResult direct =
      runPlanFixed(model, unprojectedMove(cfg, r.tf, q0, cfg.base), nullptr, PlanOutputs::SummaryOnly, nullptr);
  rep.direct_move_rotation = ReactionlessOde::attitudeDeviation(direct.final_base.quaternion, cfg.base.quaternion);
  rep.direct_move_max_attitude_deviation = direct.max_attitude_deviation;
  rep.direct_move_goal_reached = direct.goal_reached;
  rep.direct_move_rhs_evaluations = direct.rhs_evaluations;
  r.rhs_evaluations += direct.rhs_evaluations;
  // finish optimal with no modes is the line (its goal event, no coefficients): reported as such
  rep.finish = cfg.finish == FinishKind::Optimal && cfg.finish_modes > 0 ? FinishKind::Optimal : FinishKind::Line;
  if (!r.goal_reached && cfg.ee_goals.empty() && finishable(r.stop_reason) && !r.segments.empty()) {
    const SegmentRecord& last = r.segments.back();
    PlanConfig move = unprojectedMove(cfg, r.tf, last.q_end, r.final_base);
    const VecX qf = Eigen::Map<const VecX>(cfg.qf.data(), n);
    // the path: the line (the constant drive, its goal event), or the least-rotation one
    // (planning/finish.hpp), a drive of finish_modes + 2 Legendre modes run to the segment's end
    {
      ReactionlessOde law(model, move.reactionlessOptions(model));
      MatX S(n, n);
      VecX unit = VecX::Zero(n), col(n);
      for (int j = 0; j < n; ++j) {  // the unprojected law's map: still joints, followers
        unit[j] = 1.0;
        law.project(last.q_end, unit, col);
        S.col(j) = col;
        unit[j] = 0.0;
      }
      FinishOptions fo;
      fo.modes = rep.finish == FinishKind::Optimal ? cfg.finish_modes : 0;
      fo.bend_weight = cfg.finish_bend_weight;
      FinishProblem problem(model, S, last.q_end, qf, fo);
      const FinishPath path = problem.solve();
      rep.finish_modes = fo.modes;
      rep.finish_cost_line = path.cost_line;
      rep.finish_cost = path.cost;
      rep.finish_rotation_line = path.rotation_line;
      rep.finish_rotation = path.rotation;
      rep.finish_iterations = path.iterations;
      if (rep.finish == FinishKind::Optimal) rep.finish_coefficients = path.coefficients;
    }
    const MatX* drive = rep.finish_coefficients.size() > 0 ? &rep.finish_coefficients : nullptr;
    // tf auto: the finish timed on its own path by tf auto's rule (runPlanTimed), from a finely
    // sampled reference run at the reference tf; the reactionless part's tf would run a longer
    // (bent) finish beyond the limits. An explicit tf: the plan's
    PlanResult f0;
    if (cfg.tf_auto) {
      PlanConfig ref = unprojectedMove(cfg, cfg.tf, last.q_end, r.final_base);
      ref.sample_dt = ref.tf / kAutoReferenceSamples;
      DiscardSamples discard;
      f0 = runPlanFixed(model, ref, &discard, PlanOutputs::Samples, drive, 0.0, &cfg.base);
      if (f0.shortest_tf_within_limits > 0.0) move.tf = f0.shortest_tf_within_limits * (1.0 + cfg.tf_margin);
      checkAutoTf(move);
      r.rhs_evaluations += f0.rhs_evaluations;
    }
    PlanResult f = runPlanFixed(model, move, sink, outputs, drive, last.t_end, &cfg.base, /*skip_first=*/true);
    if (cfg.tf_auto && f0.shortest_tf_within_limits > 0.0) {
      // as runPlanTimed: the reference's effort ratio scaled to the tf used (torques as 1/tf^2)
      const double scale = cfg.tf / move.tf;
      f.max_effort_ratio = f0.max_effort_ratio * scale * scale;
      f.shortest_tf_within_limits = f0.shortest_tf_within_limits;
    } else if (cfg.tf_auto && outputs == PlanOutputs::SummaryOnly) {
      f.max_effort_ratio = f0.max_effort_ratio;  // nothing limited moved (see runPlanTimed)
      f.shortest_tf_within_limits = f0.shortest_tf_within_limits;
    }
    rep.applied = true;
    rep.finish_tf = move.tf;
    // tf auto: the plan's shortest tf stays the reactionless part's (its tf is chosen from it)
    const double reactionless_shortest = r.shortest_tf_within_limits;
    appendRun(r, f, sink, outputs);
    if (cfg.tf_auto) r.shortest_tf_within_limits = reactionless_shortest;
    // not reached (a fixed-step integration missing the tolerance): the reactionless reason stays
    if (f.goal_reached) r.stop_reason = StopReason::ReachedWithReaction;
  }
  rep.reaction_rotation = ReactionlessOde::attitudeDeviation(r.final_base.quaternion, cfg.base.quaternion);
  r.wall_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
}

}  // namespace

const char* toString(PlanMethod m) {
  switch (m) {
    case PlanMethod::Rns: return "rns";
    case PlanMethod::Shooting: return "shooting";
  }
  return "?";
}

const char* toString(EeFrame f) {
  switch (f) {
    case EeFrame::Base: return "base";
    case EeFrame::World: return "world";
  }
  return "?";
}

EeFrame parseEeFrame(const std::string& name) {
  if (name == "base") return EeFrame::Base;
  if (name == "world") return EeFrame::World;
  throw InputError("ee_frame: '" + name + "' is not one of base|world");
}

const char* toString(CartesianPath p) {
  switch (p) {
    case CartesianPath::Line: return "line";
    case CartesianPath::Free: return "free";
  }
  return "?";
}

CartesianPath parseCartesianPath(const std::string& name) {
  if (name == "line") return CartesianPath::Line;
  if (name == "free") return CartesianPath::Free;
  throw InputError("cartesian_path: '" + name + "' is not one of line|free");
}

const char* toString(ShootingStart s) {
  switch (s) {
    case ShootingStart::Direct: return "direct";
    case ShootingStart::Rns: return "rns";
  }
  return "?";
}

ShootingStart parseShootingStart(const std::string& name) {
  if (name == "direct") return ShootingStart::Direct;
  if (name == "rns") return ShootingStart::Rns;
  throw InputError("shooting_start: '" + name + "' is not one of direct|rns");
}

const char* toString(FinishKind k) {
  switch (k) {
    case FinishKind::Line: return "line";
    case FinishKind::Optimal: return "optimal";
  }
  return "?";
}

FinishKind parseFinishKind(const std::string& name) {
  if (name == "line") return FinishKind::Line;
  if (name == "optimal") return FinishKind::Optimal;
  throw InputError("finish: '" + name + "' is not one of line|optimal");
}

PlanMethod parsePlanMethod(const std::string& name) {
  if (name == "rns") return PlanMethod::Rns;
  if (name == "shooting") return PlanMethod::Shooting;
  throw InputError("method: '" + name + "' is not one of rns|shooting");
}

}  // namespace rnsim
