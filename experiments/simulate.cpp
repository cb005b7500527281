#include "experiments/simulate.hpp"

#include <cmath>

#include "engine/error.hpp"
#include "experiments/io/h5.hpp"
#include "experiments/plan_output.hpp"

namespace rnsim {

PlanFile readPlanFile(const std::string& path) {
  PlanFile p;
  p.path = path;
  h5::File f = h5::File::openReadOnly(path);
  if (!f.hasAttribute("format") || f.readAttributeString("format") != "rnsim.trajectory")
    throw InputError(path + ": not an rnsim trajectory file (root attribute 'format')");
  if (f.readAttributeInt("format_version") != 1)
    throw InputError(path + ": format_version " + std::to_string(f.readAttributeInt("format_version")) +
                     " is not supported (expected 1)");
  p.urdf = f.readString("model/urdf");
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

void writeSimulationFile(const std::string& path, const Model& model, const PlanFile& plan,
                         const SimulateConfig& c, const SimulateResult& r) {
  const std::size_t T = r.time.size(), N = static_cast<std::size_t>(model.nq);
  h5::File f = h5::File::create(path);
  // ---- root: format and summary (the planner's names, plus tracking) ----
  writeFormatAttributes(f);
  f.setAttribute("content", "simulation");
  f.setAttribute("plan_file", plan.path);
  writeSummaryAttributes(f, r);
  f.setAttribute("segments", 1LL);
  f.setAttribute("max_tracking_error", r.max_tracking_error);
  f.setAttribute("max_joint_torque", r.max_joint_torque);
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
    h5::Group g = f.createGroup("trajectory");
    auto rows = [&](const std::string& name, const std::string& units, auto get) {
      writeVectorRows(g, name, T, units, get);
    };
    const auto& st = r.state;
    const auto& sm = r.sample;
    writeScalarRows(g, "time", T, "s", [&](std::size_t i) { return r.time[i]; });
    rows("joint_position", "rad", [&](std::size_t i) { return st[i].segment(7, N); });
    rows("joint_velocity", "rad/s", [&](std::size_t i) { return st[i].segment(13 + N, N); });
    rows("joint_acceleration", "rad/s^2", [&](std::size_t i) { return r.accel[i].segment(6, N); });
    writeBasePoseRows(g, r.state);
    rows("base_linear_velocity", "m/s", [&](std::size_t i) { return st[i].segment(7 + N, 3); });
    rows("base_angular_velocity", "rad/s", [&](std::size_t i) { return st[i].segment(10 + N, 3); });
    rows("linear_momentum", "kg m/s", [&](std::size_t i) { return sm[i].linear_momentum; });
    rows("angular_momentum", "kg m^2/s", [&](std::size_t i) { return sm[i].angular_momentum; });
    std::vector<Mat3X> ee_pos;
    for (const auto& s : sm) ee_pos.push_back(s.end_effector_position);
    writeMatrixRows(g, "end_effector_position", ee_pos, "m");
    rows("joint_torque", "N m", [&](std::size_t i) { return sm[i].joint_torque; });
    rows("tracking_error", "rad", [&](std::size_t i) { return sm[i].tracking_error; });
    writeScalarRows(g, "kinetic_energy", T, "J", [&](std::size_t i) { return sm[i].kinetic_energy; });
  }
  {
    h5::Group g = f.createGroup("segments");
    const double ts = r.time.front(), te = r.time.back();
    g.writeDataset("start_time", &ts, {1}, "s");
    g.writeDataset("end_time", &te, {1}, "s");
    writeSegmentStats(g, {r.stats});
  }
  f.commit();
}

}  // namespace rnsim
