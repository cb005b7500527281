#include "experiments/plan_output.hpp"

#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <iomanip>
#include <limits>

#include "experiments/io/h5.hpp"

#ifndef RNSIM_VERSION
#define RNSIM_VERSION "0.0.0"
#endif

namespace rnsim {

const char* rnsimVersion() { return RNSIM_VERSION; }
// rnsimGitRevision() is generated at build time (cmake/git_revision.cmake)

namespace {

std::string list(const std::vector<double>& v) {
  std::ostringstream os;
  os << std::setprecision(17) << "[";
  for (std::size_t i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v[i];
  os << "]";
  return os.str();
}

}  // namespace

std::string maxOverJointsUnits(const std::vector<JointType>& types) {
  const std::string u = jointQuantityUnits(types, JointQuantity::Position);
  return u == "rad" || u == "m" ? u : "rad or m (a maximum over joints of both kinds)";
}

void writeModelGroup(h5::Group& parent, const Model& model) {
  h5::Group g = parent.createGroup("model");
  const std::size_t N = static_cast<std::size_t>(model.njoints);
  const std::vector<JointType>& types = model.joint_type;
  g.writeString("urdf", model.urdf_text).setAttribute("units", "none");
  // variations applied to the loaded model (a sweep's model.KEY), which the URDF text does not have
  if (!model.edits.empty()) g.writeDataset("edits", model.edits).setAttribute("units", "none");
  g.writeDataset("joint_names", model.joint_names).setAttribute("units", "none");
  std::vector<std::string> type_names;
  for (JointType t : types) type_names.push_back(toString(t));
  g.writeDataset("joint_types", type_names).setAttribute("units", "none");
  g.writeDataset("joint_units", jointUnits(types)).setAttribute("units", "none");
  // limits: +-inf where the URDF gives none (HDF5 stores IEEE doubles; h5py reads inf)
  // (a Model built by hand may leave a limit vector empty: no limits)
  const double inf = std::numeric_limits<double>::infinity();
  auto per_joint = [&](const char* name, const std::vector<double>& v, JointQuantity quantity, double none) {
    if (v.size() != N && !v.empty())
      throw std::logic_error(std::string("writeModelGroup: ") + name + " does not have one value per joint");
    const std::vector<double> values = v.empty() ? std::vector<double>(N, none) : v;
    h5::Dataset d = g.writeDataset(name, values.data(), {N});
    setJointUnits(d, types, quantity);
  };
  per_joint("lower_limit", model.lower, JointQuantity::Position, -inf);
  per_joint("upper_limit", model.upper, JointQuantity::Position, inf);
  per_joint("velocity_limit", model.velocity_limit, JointQuantity::Velocity, inf);
  per_joint("effort_limit", model.effort_limit, JointQuantity::Effort, inf);
  // mimic relations: q_j = multiplier_j q_leader + offset_j; leader "" (multiplier 1, offset 0)
  // for an independent joint. A Model built by hand may leave them empty: all independent.
  std::vector<std::string> leader(N);
  std::vector<double> multiplier(N, 1.0), offset(N, 0.0);
  bool mixed_kinds = false;  // a follower of another kind than its leader (m per rad, rad per m)
  if (!model.mimic_leader.empty()) {
    if (model.mimic_leader.size() != N || model.mimic_multiplier.size() != N || model.mimic_offset.size() != N)
      throw std::logic_error("writeModelGroup: mimic relations do not have one entry per joint");
    for (std::size_t j = 0; j < N; ++j) {
      const int l = model.mimic_leader[j];
      if (l < 0) continue;
      leader[j] = model.joint_names.at(static_cast<std::size_t>(l));
      multiplier[j] = model.mimic_multiplier[j];
      offset[j] = model.mimic_offset[j];
      mixed_kinds = mixed_kinds || ((types[j] == JointType::Prismatic) != (types[l] == JointType::Prismatic));
    }
  }
  g.writeDataset("mimic_leader", leader).setAttribute("units", "none");
  h5::Dataset m = g.writeDataset("mimic_multiplier", multiplier.data(), {N},
                                 mixed_kinds ? "joint's unit per its leader's unit, per joint_units" : "1");
  m.setAttribute("joint_units", jointUnits(types));
  per_joint("mimic_offset", offset, JointQuantity::Position, 0.0);
  // joints locked at load (UrdfOptions::locked): no longer joints of the model; their type is in
  // /model/urdf. Possibly none: datasets of length 0.
  std::vector<std::string> locked_names;
  std::vector<double> locked_values;
  for (const auto& [name, value] : model.locked) {
    locked_names.push_back(name);
    locked_values.push_back(value);
  }
  g.writeDataset("locked_joint_names", locked_names).setAttribute("units", "none");
  g.writeDataset("locked_joint_values", locked_values.data(), {locked_values.size()},
                 "rad or m, as the joint's type in /model/urdf (revolute, continuous: rad; prismatic: m)");
  std::vector<std::string> ee;
  for (int e : model.end_effectors) ee.push_back(model.frames[e].name);
  g.writeDataset("end_effector_names", ee).setAttribute("units", "none");
  std::vector<std::string> arms;
  for (const Arm& a : model.arms) arms.push_back(a.name);
  g.writeDataset("arm_names", arms).setAttribute("units", "none");
  g.setAttribute("name", model.name);
  g.setAttribute("source", model.source);
  g.setAttribute("total_mass", model.total_mass);
}

void writeFormatAttributes(h5::Group& f, const char* format) {
  f.setAttribute("format", format);
  f.setAttribute("format_version", 1LL);
  f.setAttribute("software", std::string("rnsim ") + rnsimVersion());
  f.setAttribute("software_version", rnsimVersion());
  f.setAttribute("git_revision", rnsimGitRevision());
}

void writeSegmentStats(h5::Group& g, const std::vector<IntegratorStats>& stats) {
  const std::size_t S = stats.size();
  std::vector<long long> v(S);
  for (const IntegratorStatsField& field : kIntegratorStatsFields) {
    for (std::size_t s = 0; s < S; ++s) v[s] = stats[s].*field.member;
    g.writeDataset(field.name, v.data(), {S}, "1").setAttribute("help", field.help);
  }
}

void writeOptionAttribute(h5::Group& g, const std::string& name, const OptionValue& v) {
  switch (v.type) {
    case OptionType::Number: g.setAttribute(name, v.number); break;
    case OptionType::Integer: g.setAttribute(name, static_cast<long long>(v.integer)); break;
    case OptionType::Bool: g.setAttribute(name, v.boolean); break;
    case OptionType::Choice:
    case OptionType::Text: g.setAttribute(name, v.text); break;
    case OptionType::NumberList: g.setAttribute(name, v.list); break;
  }
}

void writeOptionYaml(std::ostream& os, const std::string& name, const OptionValue& v) {
  os << std::setprecision(17) << name << ": ";
  switch (v.type) {
    case OptionType::Number:
      if (v.text.empty())
        os << v.number;
      else
        os << v.text;  // the keyword (auto)
      break;
    case OptionType::Integer: os << v.integer; break;
    case OptionType::Bool: os << (v.boolean ? "true" : "false"); break;
    case OptionType::Choice: os << v.text; break;
    case OptionType::Text: os << '"' << v.text << '"'; break;  // arms: names and , ; = ..
    case OptionType::NumberList: os << list(v.list); break;
  }
  os << "\n";
}

std::string absolutePath(const std::string& p) { return p.empty() ? p : std::filesystem::absolute(p).string(); }

std::string configToYaml(const PlanJob& job) {
  std::ostringstream os;
  // absolute paths: a configuration file's relative paths are relative to its own directory,
  // and this text may be saved anywhere
  os << "model: " << absolutePath(job.model) << "\n";
  os << "locked: \"" << formatLockedJoints(job.locked) << "\"\n";
  // the values as asked, so that the text replays the plan: get, not the attributes' fileValue
  // (tf auto as auto, not the tf chosen; goal_tol auto as auto), and no qf beside Cartesian goals
  // (the attribute's qf is where the solve ended; qf with ee_goal is refused). The other values
  // resolvedFor fills in replay as they are (q0 and qf for every joint, mimic followers too;
  // shooting_adjoint false for several shooting segments, which resolvedFor sets again).
  for (const auto& o : planOptions()) {
    if (o.name == "qf" && !job.plan.ee_goals.empty()) continue;
    writeOptionYaml(os, o.name, o.get(job.plan));
  }
  os << "out: " << absolutePath(job.out) << "\n";
  return os.str();
}

PlanFileWriter::PlanFileWriter(const std::string& path, const Model& model, long long samples, bool line)
    : joints_(model.njoints),
      file_(h5::File::create(path)), trajectory_group_(file_.createGroup("trajectory")),
      rows_(trajectory_group_, model.joint_type, static_cast<int>(model.end_effectors.size()), samples),
      sigma_(rows_.addSeries("coupling_min_singular_value", {}, "1")),
      event_(rows_.addSeries("sample_event", {}, "1", /*integers=*/true)) {
  trajectory_group_.setAttribute("sample_event_codes",
                                 "0 grid sample, 1 segment end, 2 goal reached, 3 singular, 4 joint limit");
  trajectory_group_.setAttribute("coupling_min_singular_value_definition",
                                 "min over RNS blocks of sigma_min / sigma_max of the coupling matrix");
  if (line) {
    line_sigma_ = &rows_.addSeries("line_min_singular_value", {}, "m/rad or 1");
    trajectory_group_.setAttribute("line_min_singular_value_definition",
                                   "smallest singular value of J P: the Cartesian goals' end-effector Jacobian "
                                   "(base at rest) times the reaction null-space projection; the straight-line "
                                   "law is damped where it is below /config/line_damping");
  }
}

void PlanFileWriter::sample(double t, const VecX& y, const ReactionlessSample& s, int event) {
  TrajectorySample row;
  row.time = t;
  row.base_pose = y.data();
  row.joint_position = y.data() + 7;
  row.joint_velocity = s.joint_velocity.data();
  row.joint_acceleration = s.joint_acceleration.data();
  row.base_linear_velocity = s.base_linear_velocity;
  row.base_angular_velocity = s.base_angular_velocity;
  row.linear_momentum = s.linear_momentum;
  row.angular_momentum = s.angular_momentum;
  row.end_effector_position = &s.end_effector_position;
  row.end_effector_orientation = &s.end_effector_orientation;
  rows_.append(row);
  sigma_.append(&s.sigma_ratio);
  const double code = event;
  event_.append(&code);
  if (line_sigma_) line_sigma_->append(&s.line_sigma_min);
}

namespace {

// /shooting: what the shooting solve did, and the drive it found (simulate's plan-ode reference
// integrates the same law from it)
void writeShootingGroup(h5::File& f, const Model& model, const PlanJob& job, const ShootingReport& sh) {
  h5::Group g = f.createGroup("shooting");
  g.setAttribute("reason", std::string(toString(sh.reason)));
  g.setAttribute("iterations", static_cast<long long>(sh.iterations));
  g.setAttribute("accepted_iterations", static_cast<long long>(sh.accepted));
  g.setAttribute("integrations", static_cast<long long>(sh.integrations));
  g.setAttribute("rhs_evaluations", static_cast<long long>(sh.rhs_evaluations));
  g.setAttribute("sensitivity_evaluations", static_cast<long long>(sh.sensitivity_evaluations));
  g.setAttribute("residual", sh.residual);
  g.setAttribute("jacobian_sigma_ratio", sh.jacobian_sigma_ratio);
  g.setAttribute("best_inside_limits", sh.best_inside_limits);
  g.setAttribute("modes", static_cast<long long>(sh.coefficients.cols() - 1));
  g.setAttribute("jacobian_rank", static_cast<long long>(sh.jacobian_rank));
  g.setAttribute("residual_rows", static_cast<long long>(sh.residual_rows));
  const std::string units = maxOverJointsUnits(model.joint_type);
  const bool cartesian = !job.plan.ee_goals.empty();
  g.writeDataset("residuals", sh.residuals.data(), {sh.residuals.size()}, cartesian ? "m or rad" : units)
      .setAttribute("help", cartesian ? "max over the Cartesian goals of the distance (m) or orientation angle (rad) at "
                                        "theta(1), at the start and after each accepted iteration"
                                      : "max-abs |theta(1) - goal| at the start and after each accepted iteration");
  g.setAttribute("start", std::string(toString(sh.start)));
  g.setAttribute("rns_segments", static_cast<long long>(sh.rns_segments));
  // cartesian_path line: the first segment is the straight line, the shooting's drives follow it
  g.setAttribute("line_segments", static_cast<long long>(sh.line_segments));
  if (sh.line_reason != StopReason::None) {
    g.setAttribute("line_reason", std::string(toString(sh.line_reason)));
    g.setAttribute("line_error", sh.line_error);
    g.setAttribute("line_min_singular_value", sh.line_min_sigma);
    g.setAttribute("line_gain", kLineGain);
  }
  g.setAttribute("shooting_segments", static_cast<long long>(sh.segment_coefficients.size()));
  // every shooting segment's drive, one after the other (none shot: the last, unused, one); Eigen's
  // N x (K+1) column-major storage is the (K+1, N) row-major dataset: row k is c_k
  MatX all = sh.coefficients;
  if (!sh.segment_coefficients.empty()) {
    all.resize(model.njoints, static_cast<Eigen::Index>(sh.segment_coefficients.size()) * sh.coefficients.cols());
    for (std::size_t k = 0; k < sh.segment_coefficients.size(); ++k)
      all.middleCols(static_cast<Eigen::Index>(k) * sh.coefficients.cols(), sh.coefficients.cols()) = sh.segment_coefficients[k];
  }
  h5::Dataset c = g.writeDataset("coefficients", all.data(),
                                 {static_cast<std::size_t>(all.cols()), static_cast<std::size_t>(model.njoints)});
  setJointUnits(c, model.joint_type, JointQuantity::Position);
  c.setAttribute("help", "row k: c_k of the drive zeta'(s) = 30 s^2 (1-s)^2 / tf sum_k c_k P_k(2s - 1), "
                         "P_k Legendre, s = (t - t_start) / tf; K+1 rows per shooting segment (attribute "
                         "shooting_segments), after the rns_segments Extended RNS segments");
}

// /reaction: the least-reaction finish's path (allow_reaction, applied), and its drive for
// simulate's plan-ode reference (finish optimal)
void writeFinishGroup(h5::File& f, const Model& model, const ReactionReport& a) {
  h5::Group g = f.createGroup("reaction");
  g.setAttribute("finish", std::string(toString(a.finish)));
  g.setAttribute("modes", static_cast<long long>(a.finish_modes));
  g.setAttribute("cost_line", a.finish_cost_line);
  g.setAttribute("cost", a.finish_cost);
  g.setAttribute("rotation_line", a.finish_rotation_line);
  g.setAttribute("rotation", a.finish_rotation);
  g.setAttribute("iterations", static_cast<long long>(a.finish_iterations));
  g.setAttribute("tf", a.finish_tf);
  g.setAttribute("help", "cost: int |w0|^2 ds over the finish by Gauss-Legendre quadrature (s = (t - t_start) / tf; "
                         "int |w0|^2 dt = cost / tf), rotation: int |w0| ds, rad; *_line: of the straight line; "
                         "tf: the finish's length, s (tf auto: chosen from its own path)");
  if (a.finish_coefficients.size() == 0) return;
  const MatX& C = a.finish_coefficients;
  h5::Dataset c = g.writeDataset("coefficients", C.data(),
                                 {static_cast<std::size_t>(C.cols()), static_cast<std::size_t>(model.njoints)});
  setJointUnits(c, model.joint_type, JointQuantity::Position);
  c.setAttribute("help", "row k: c_k of the finish's drive zeta'(s) = 30 s^2 (1-s)^2 / tf sum_k c_k P_k(2s - 1), "
                         "P_k Legendre, s = (t - t_start) / tf with tf the finish's (attribute tf of /reaction), unprojected "
                         "(the last segment)");
}

}  // namespace

void PlanFileWriter::finish(const Model& model, const PlanJob& job, const PlanResult& r) {
  const PlanConfig& c = job.plan;
  const std::size_t N = static_cast<std::size_t>(model.njoints);
  if (model.njoints != joints_ || c.qf.size() != N)
    throw std::logic_error("PlanFileWriter::finish: model or goal of another plan");
  h5::File& f = file_;
  rows_.finish();

  // ---- root: format and summary ----
  writeFormatAttributes(f);
  writeSummaryAttributes(f, r);
  f.setAttribute("goal_error_norm", r.goal_error_norm);
  f.setAttribute("null_space_fraction", r.null_fraction);
  f.setAttribute("segments", static_cast<long long>(r.segments.size()));
  f.setAttribute("min_coupling_singular_value_ratio", r.min_sigma_ratio);
  f.setAttribute("frozen_blocks", static_cast<long long>(r.frozen_blocks));
  f.setAttribute("damped_rhs_evaluations", static_cast<long long>(r.damped_rhs_evaluations));
  f.setAttribute("max_velocity_limit_ratio", r.max_velocity_ratio);
  f.setAttribute("max_effort_limit_ratio", r.max_effort_ratio);
  f.setAttribute("shortest_tf_within_limits", r.shortest_tf_within_limits);
  f.setAttribute("tf_auto", c.tf_auto);  // the tf used is /config/tf
  f.setAttribute("units", "SI: m, rad, s, kg; angles rad, momentum kg m/s and kg m^2/s");
  f.setAttribute("method", std::string(toString(r.method)));
  if (r.method == PlanMethod::Shooting) writeShootingGroup(f, model, job, r.shooting);
  if (!c.ee_goals.empty()) f.setAttribute("ee_goal_error", r.ee_goal_error);
  if (r.reaction.requested) {
    // allow_reaction: whether the last segment is the least-reaction finish, and the rotations
    const ReactionReport& a = r.reaction;
    f.setAttribute("reaction_finish", a.applied);
    f.setAttribute("reactionless_stop_reason", std::string(toString(a.reactionless_reason)));
    f.setAttribute("reactionless_goal_error", a.reactionless_goal_error);
    f.setAttribute("reactionless_max_attitude_deviation", a.reactionless_max_attitude_deviation);
    f.setAttribute("reaction_rotation", a.reaction_rotation);
    f.setAttribute("direct_move_rotation", a.direct_move_rotation);
    f.setAttribute("direct_move_max_attitude_deviation", a.direct_move_max_attitude_deviation);
    f.setAttribute("direct_move_goal_reached", a.direct_move_goal_reached);
    if (a.applied) writeFinishGroup(f, model, a);
  }

  writeModelGroup(f, model);
  // ---- config ----
  {
    h5::Group g = f.createGroup("config");
    g.setAttribute("yaml", configToYaml(job));
    g.setAttribute("model", job.model);
    g.setAttribute("locked", formatLockedJoints(job.locked));  // also in /model/locked_joint_*
    writeOptionAttributes(g, planOptions(), c);  // the table's, but base_position and base_quaternion
    g.setAttribute("config_file", job.config_file);
  }
  // ---- segments ----
  {
    h5::Group g = f.createGroup("segments");
    const std::size_t S = r.segments.size();
    std::vector<double> ts(S), te(S), es(S), ee(S), nf(S), qs(S * N), qe(S * N), qg(S * N);
    std::vector<IntegratorStats> stats(S);
    std::vector<std::string> ev(S), modes(S);
    for (std::size_t s = 0; s < S; ++s) {
      const SegmentRecord& sg = r.segments[s];
      ts[s] = sg.t_start;
      te[s] = sg.t_end;
      es[s] = sg.error_start;
      ee[s] = sg.error_end;
      nf[s] = sg.null_fraction;
      for (std::size_t j = 0; j < N; ++j) {
        qs[s * N + j] = sg.q_start[j];
        qe[s * N + j] = sg.q_end[j];
        qg[s * N + j] = c.qf[j];
      }
      stats[s] = sg.stats;
      ev[s] = toString(sg.end_event);
      modes[s] = toString(sg.rns);
    }
    g.writeDataset("start_time", ts.data(), {S}, "s");
    g.writeDataset("end_time", te.data(), {S}, "s");
    auto positions = [&](const char* name, const std::vector<double>& values) {
      h5::Dataset d = g.writeDataset(name, values.data(), {S, N});
      setJointUnits(d, model.joint_type, JointQuantity::Position);
    };
    positions("start_joint_position", qs);
    positions("goal_joint_position", qg);
    positions("end_joint_position", qe);
    const std::string error_units = maxOverJointsUnits(model.joint_type);
    g.writeDataset("start_goal_error", es.data(), {S}, error_units);
    g.writeDataset("end_goal_error", ee.data(), {S}, error_units);
    g.writeDataset("end_null_space_fraction", nf.data(), {S}, "1");
    g.writeDataset("end_event", ev).setAttribute("units", "none");
    g.writeDataset("rns_mode", modes).setAttribute("units", "none");
    writeSegmentStats(g, stats);
  }
  f.commit();
}

void writePlanFile(const std::string& path, const Model& model, const PlanJob& job,
                   const PlanResult& r) {
  if (r.time.size() != static_cast<std::size_t>(r.samples))
    throw std::logic_error("writePlanFile: the result's samples were streamed, not kept (use PlanFileWriter)");
  PlanFileWriter w(path, model, static_cast<long long>(r.time.size()), job.plan.recordsLineSigma());
  for (std::size_t i = 0; i < r.time.size(); ++i) w.sample(r.time[i], r.state[i], r.sample[i], r.sample_event[i]);
  w.finish(model, job, r);
}

}  // namespace rnsim
