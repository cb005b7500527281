#include "experiments/trajectory_writer.hpp"

#include <algorithm>

#include "engine/reactionless_ode.hpp"

namespace rnsim {

TrajectoryWriter::Series TrajectoryWriter::make(const std::string& name,
                                                const std::vector<std::size_t>& row_dims,
                                                const std::string& units, bool integers) {
  Series s;
  s.name = name;
  s.units = units;
  s.row_dims = row_dims;
  for (std::size_t d : row_dims) s.empty = s.empty || d == 0;
  if (!s.empty) {
    // chunks of about 32 KiB: few enough that HDF5's chunk index stays small over 10^6 samples,
    // small enough that a short plan's file does not grow
    std::size_t width = 1;
    for (std::size_t d : row_dims) width *= d;
    const std::size_t chunk_rows = std::clamp<std::size_t>(32768 / (8 * width), 64, 4096);
    s.rows = group_.createAppendable(name, row_dims, units, chunk_rows, integers);
  }
  return s;
}

TrajectoryWriter::TrajectoryWriter(h5::Group& g, int joints, int end_effectors)
    : group_(g), end_effectors_(end_effectors), ee_row_(3 * end_effectors, 0.0) {
  const std::size_t N = static_cast<std::size_t>(joints), E = static_cast<std::size_t>(end_effectors);
  time_ = make("time", {}, "s");
  q_ = make("joint_position", {N}, "rad");
  qd_ = make("joint_velocity", {N}, "rad/s");
  qdd_ = make("joint_acceleration", {N}, "rad/s^2");
  base_position_ = make("base_position", {3}, "m");
  base_orientation_ = make("base_orientation", {4}, "1");
  attitude_ = make("attitude_deviation", {}, "rad");
  displacement_ = make("base_displacement", {}, "m");
  v_ = make("base_linear_velocity", {3}, "m/s");
  w_ = make("base_angular_velocity", {3}, "rad/s");
  P_ = make("linear_momentum", {3}, "kg m/s");
  L_ = make("angular_momentum", {3}, "kg m^2/s");
  ee_ = make("end_effector_position", {E, 3}, "m");
}

void TrajectoryWriter::append(const TrajectorySample& s) {
  const Eigen::Map<const Vec3> r(s.base_pose);
  const Eigen::Map<const Vec4> q(s.base_pose + 3);
  if (!have_first_) {
    have_first_ = true;
    r_first_ = r;
    q_first_ = q.normalized();
  }
  time_.append(&s.time);
  q_.append(s.joint_position);
  qd_.append(s.joint_velocity);
  qdd_.append(s.joint_acceleration);
  base_position_.append(s.base_pose);
  base_orientation_.append(s.base_pose + 3);
  const double attitude = ReactionlessOde::attitudeDeviation(q.normalized(), q_first_);
  const double displacement = (r - r_first_).norm();
  attitude_.append(&attitude);
  displacement_.append(&displacement);
  v_.append(s.base_linear_velocity.data());
  w_.append(s.base_angular_velocity.data());
  P_.append(s.linear_momentum.data());
  L_.append(s.angular_momentum.data());
  // (E, 3): end effector e's x, y, z in a row
  for (int e = 0; e < end_effectors_; ++e)
    for (int k = 0; k < 3; ++k) ee_row_[3 * e + k] = (*s.end_effector_position)(k, e);
  ee_.append(ee_row_.data());
}

TrajectoryWriter::Series& TrajectoryWriter::addSeries(const std::string& name,
                                                   const std::vector<std::size_t>& row_dims,
                                                   const std::string& units, bool integers) {
  extra_.push_back(std::make_unique<Series>(make(name, row_dims, units, integers)));
  return *extra_.back();
}

void TrajectoryWriter::finish() {
  const std::size_t T = rows();
  auto write_empty = [&](const Series& s) {
    if (!s.empty) return;
    std::vector<std::size_t> dims = {T};
    dims.insert(dims.end(), s.row_dims.begin(), s.row_dims.end());
    group_.writeDataset(s.name, static_cast<const double*>(nullptr), dims, s.units);
  };
  for (const Series* s : {&q_, &qd_, &qdd_, &ee_}) write_empty(*s);
  for (const auto& s : extra_) write_empty(*s);
}

}  // namespace rnsim
