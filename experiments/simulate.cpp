#include "experiments/simulate.hpp"

#include <cmath>
#include <stdexcept>

#include "engine/error.hpp"
#include "engine/urdf.hpp"
#include "experiments/io/h5.hpp"
#include "experiments/plan_output.hpp"

namespace rnsim {

PlanFile readPlanFile(const std::string& path) {
  PlanFile p;
  p.path = path;
  p.source = path;
  h5::File f = h5::File::openReadOnly(path);
  if (!f.hasAttribute("format") || f.readAttributeString("format") != "rnsim.trajectory")
    throw InputError(path + ": not an rnsim trajectory file (root attribute 'format')");
  if (f.readAttributeInt("format_version") != 1)
    throw InputError(path + ": format_version " + std::to_string(f.readAttributeInt("format_version")) +
                     " is not supported (expected 1)");
  p.urdf = f.readString("model/urdf");
  if (f.exists("model/joint_names")) p.joint_names = f.readStrings("model/joint_names");
  // the joints locked at load; a file written before they were recorded has neither dataset
  const bool has_names = f.exists("model/locked_joint_names"), has_values = f.exists("model/locked_joint_values");
  if (has_names != has_values)
    throw InputError(path + ": /model/" + (has_names ? "locked_joint_values" : "locked_joint_names") +
                     " is missing (it comes with /model/" + (has_names ? "locked_joint_names" : "locked_joint_values") + ")");
  if (has_names) {
    const std::vector<std::string> names = f.readStrings("model/locked_joint_names");
    const std::vector<double> values = f.readDoubles("model/locked_joint_values");
    if (names.size() != values.size())
      throw InputError(path + ": /model/locked_joint_names has " + std::to_string(names.size()) +
                       " entries, /model/locked_joint_values " + std::to_string(values.size()));
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (!std::isfinite(values[k]))
        throw InputError(path + ": /model/locked_joint_values: joint '" + names[k] + "' is locked at a non-finite value");
      if (!p.locked.emplace(names[k], values[k]).second)
        throw InputError(path + ": /model/locked_joint_names: joint '" + names[k] + "' is listed twice");
    }
  }
  std::vector<std::size_t> dims;
  p.time = f.readDoubles("trajectory/time", &dims);
  const std::size_t T = dims.at(0);
  auto rows = [&](const std::string& name, std::size_t width) {
    if (!f.exists(name))
      throw InputError(path + ": " + name + " is missing (a plan written by rnsim plan has it)");
    std::vector<std::size_t> d;
    const std::vector<double> v = f.readDoubles(name, &d);
    if (d.size() < 1 || d[0] != T || v.size() != T * width)
      throw InputError(path + ": " + name + " has the wrong shape");
    std::vector<VecX> out(T, VecX(width));
    for (std::size_t i = 0; i < T; ++i)
      for (std::size_t k = 0; k < width; ++k) {
        out[i][k] = v[i * width + k];
        if (!std::isfinite(out[i][k])) throw InputError(path + ": " + name + " contains a non-finite value");
      }
    return out;
  };
  std::vector<std::size_t> qd;
  f.readDoubles("trajectory/joint_position", &qd);
  const std::size_t N = qd.size() == 2 ? qd[1] : 0;
  p.q = rows("trajectory/joint_position", N);
  p.qd = rows("trajectory/joint_velocity", N);
  p.qdd = rows("trajectory/joint_acceleration", N);
  const auto bp = rows("trajectory/base_position", 3), bo = rows("trajectory/base_orientation", 4);
  const auto bv = rows("trajectory/base_linear_velocity", 3), bw = rows("trajectory/base_angular_velocity", 3);
  p.base0.position = bp[0];
  p.base0.quaternion = bo[0].normalized();
  p.twist0 << bv[0], bw[0];
  if (f.exists("config") && f.openGroup("config").hasAttribute("goal_tol"))
    p.goal_tol = f.openGroup("config").readAttributeDouble("goal_tol");
  // the planner's own set-up, when the file has it (rnsim plan writes it)
  if (f.exists("config") && f.exists("segments")) {
    h5::Group c = f.openGroup("config");
    if (c.hasAttribute("rns") && c.hasAttribute("coupling") && c.hasAttribute("tf") && c.hasAttribute("qf")) {
      p.planner.rns.mode = parseRnsMode(c.readAttributeString("rns"));
      p.planner.rns.coupling = parseCouplingKind(c.readAttributeString("coupling"));
      if (c.hasAttribute("damping_threshold"))
        p.planner.rns.damping_threshold = c.readAttributeDouble("damping_threshold");
      p.tf = c.readAttributeDouble("tf");
      const std::vector<double> qf = c.readAttributeDoubles("qf");
      p.goal = Eigen::Map<const VecX>(qf.data(), static_cast<Eigen::Index>(qf.size()));
      p.segment_start = f.readDoubles("segments/start_time");
      p.segment_end = f.readDoubles("segments/end_time");
      p.has_planner = p.goal.size() == static_cast<Eigen::Index>(N) && !p.segment_start.empty() &&
                      p.segment_start.size() == p.segment_end.size() && p.tf > 0.0;
    }
  }
  return p;
}

Model modelOfPlan(const PlanFile& plan, const std::string& source) {
  UrdfOptions options;
  options.locked = plan.locked;
  Model model = parseUrdfString(plan.urdf, source, options);
  if (!plan.joint_names.empty() && model.joint_names != plan.joint_names) {
    auto list = [](const std::vector<std::string>& v) {
      std::string s;
      for (const std::string& n : v) s += (s.empty() ? "" : ",") + n;
      return s;
    };
    throw InputError(plan.path + ": the model rebuilt from /model/urdf" +
                     (plan.locked.empty() ? std::string() : " with its " + std::to_string(plan.locked.size()) + " locked joint(s)") +
                     " has the joints [" + list(model.joint_names) + "], the plan's /model/joint_names are [" +
                     list(plan.joint_names) + "]");
  }
  return model;
}

SimulationFileWriter::SimulationFileWriter(const std::string& path, const Model& model)
    : n_(model.njoints),
      file_(h5::File::create(path)),
      trajectory_group_(file_.createGroup("trajectory")),
      rows_(trajectory_group_, model.joint_type, static_cast<int>(model.end_effectors.size())),
      torque_(rows_.addJointSeries("joint_torque", JointQuantity::Effort)),
      tracking_(rows_.addJointSeries("tracking_error", JointQuantity::Position)),
      energy_(rows_.addSeries("kinetic_energy", {}, "J")) {}

void SimulationFileWriter::sample(double t, const VecX& y, const VecX& accel, const FreeFloatingSample& s) {
  // y = [r0, q0, theta, v0, w0, theta', ...] (FreeFloatingOde), accel = [v0'; w0'; theta'']
  TrajectorySample row;
  row.time = t;
  row.base_pose = y.data();
  row.joint_position = y.data() + 7;
  row.joint_velocity = y.data() + 13 + n_;
  row.joint_acceleration = accel.data() + 6;
  row.base_linear_velocity = y.segment<3>(7 + n_);
  row.base_angular_velocity = y.segment<3>(10 + n_);
  row.linear_momentum = s.linear_momentum;
  row.angular_momentum = s.angular_momentum;
  row.end_effector_position = &s.end_effector_position;
  rows_.append(row);
  torque_.append(s.joint_torque.data());
  tracking_.append(s.tracking_error.data());
  energy_.append(&s.kinetic_energy);
}

void SimulationFileWriter::finish(const Model& model, const PlanFile& plan, const SimulateConfig& c,
                                  const SimulateResult& r) {
  if (model.njoints != n_) throw std::logic_error("SimulationFileWriter::finish: model of another simulation");
  h5::File& f = file_;
  rows_.finish();
  // ---- root: format and summary (the planner's names, plus tracking) ----
  writeFormatAttributes(f);
  f.setAttribute("content", "simulation");
  f.setAttribute("plan_file", plan.path);
  writeSummaryAttributes(f, r);
  f.setAttribute("segments", 1LL);
  f.setAttribute("max_tracking_error", r.max_tracking_error);
  f.setAttribute("max_joint_torque", r.max_joint_torque);
  f.setAttribute("max_effort_limit_ratio", r.max_effort_limit_ratio);
  f.setAttribute("units", "SI: m, rad, s, kg, N m; momentum kg m/s and kg m^2/s");
  writeModelGroup(f, model);
  {
    h5::Group g = f.createGroup("config");
    g.setAttribute("plan", plan.path);
    writeOptionAttributes(g, simulateOptions(), c);  // the table's, but q0_offset
    g.setAttribute("momentum_constraint", c.integrator.method == Method::IDA);
    g.setAttribute("goal_tol", plan.goal_tol);
  }
  {
    h5::Group g = f.createGroup("segments");
    g.writeDataset("start_time", &r.t_start, {1}, "s");
    g.writeDataset("end_time", &r.t_end, {1}, "s");
    writeSegmentStats(g, {r.stats});
  }
  f.commit();
}

void writeSimulationFile(const std::string& path, const Model& model, const PlanFile& plan,
                         const SimulateConfig& c, const SimulateResult& r) {
  if (r.time.size() != static_cast<std::size_t>(r.samples))
    throw std::logic_error("writeSimulationFile: the result's samples were streamed, not kept (use SimulationFileWriter)");
  SimulationFileWriter w(path, model);
  for (std::size_t i = 0; i < r.time.size(); ++i) w.sample(r.time[i], r.state[i], r.accel[i], r.sample[i]);
  w.finish(model, plan, c, r);
}

}  // namespace rnsim
