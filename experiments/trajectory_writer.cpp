#include "experiments/trajectory_writer.hpp"

#include <algorithm>

#include "engine/reactionless_ode.hpp"

namespace rnsim {

std::vector<std::string> jointUnits(const std::vector<JointType>& types) {
  std::vector<std::string> out;
  out.reserve(types.size());
  for (JointType t : types) out.push_back(t == JointType::Prismatic ? "m" : "rad");
  return out;
}

std::string jointQuantityUnits(const std::vector<JointType>& types, JointQuantity quantity) {
  bool rotational = false, prismatic = false;
  for (JointType t : types) (t == JointType::Prismatic ? prismatic : rotational) = true;
  struct Units {
    const char *rad, *m;
  };
  const Units u = quantity == JointQuantity::Position       ? Units{"rad", "m"}
                  : quantity == JointQuantity::Velocity     ? Units{"rad/s", "m/s"}
                  : quantity == JointQuantity::Acceleration ? Units{"rad/s^2", "m/s^2"}
                                                            : Units{"N m", "N"};
  if (!(rotational && prismatic)) return prismatic ? u.m : u.rad;
  std::string text = std::string(u.rad) + " or " + u.m + ", per joint_units";
  if (quantity == JointQuantity::Effort) text += " (rad: N m, m: N)";
  return text;
}

void setJointUnits(h5::Dataset& d, const std::vector<JointType>& types, JointQuantity quantity) {
  d.setAttribute("units", jointQuantityUnits(types, quantity));
  d.setAttribute("joint_units", jointUnits(types));
}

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
    s.rows = fixed_rows_ >= 0
                 ? group_.createFixedRows(name, row_dims, static_cast<std::size_t>(fixed_rows_), units, integers)
                 : group_.createAppendable(name, row_dims, units, chunk_rows, integers);
  }
  return s;
}

TrajectoryWriter::Series TrajectoryWriter::makeJoint(const std::string& name, JointQuantity quantity) {
  Series s = make(name, {joint_types_.size()}, jointQuantityUnits(joint_types_, quantity));
  s.per_joint = true;
  s.quantity = quantity;
  if (!s.empty) {
    h5::Dataset d = group_.openDataset(name);
    setJointUnits(d, joint_types_, quantity);
  }
  return s;
}

TrajectoryWriter::TrajectoryWriter(h5::Group& g, const std::vector<JointType>& joint_types, int end_effectors,
                                   long long rows)
    : group_(g), joint_types_(joint_types), end_effectors_(end_effectors), fixed_rows_(rows),
      ee_row_(3 * end_effectors, 0.0),
      eeq_row_(4 * end_effectors, 0.0) {
  const std::size_t E = static_cast<std::size_t>(end_effectors);
  time_ = make("time", {}, "s");
  q_ = makeJoint("joint_position", JointQuantity::Position);
  qd_ = makeJoint("joint_velocity", JointQuantity::Velocity);
  qdd_ = makeJoint("joint_acceleration", JointQuantity::Acceleration);
  base_position_ = make("base_position", {3}, "m");
  base_orientation_ = make("base_orientation", {4}, "1");
  attitude_ = make("attitude_deviation", {}, "rad");
  displacement_ = make("base_displacement", {}, "m");
  v_ = make("base_linear_velocity", {3}, "m/s");
  w_ = make("base_angular_velocity", {3}, "rad/s");
  P_ = make("linear_momentum", {3}, "kg m/s");
  L_ = make("angular_momentum", {3}, "kg m^2/s");
  ee_ = make("end_effector_position", {E, 3}, "m");
  eeq_ = make("end_effector_orientation", {E, 4}, "1");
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
  // (E, 4): end effector e's w, x, y, z in a row
  for (int e = 0; e < end_effectors_; ++e)
    for (int k = 0; k < 4; ++k) eeq_row_[4 * e + k] = (*s.end_effector_orientation)(k, e);
  eeq_.append(eeq_row_.data());
}

TrajectoryWriter::Series& TrajectoryWriter::addSeries(const std::string& name,
                                                   const std::vector<std::size_t>& row_dims,
                                                   const std::string& units, bool integers) {
  extra_.push_back(std::make_unique<Series>(make(name, row_dims, units, integers)));
  return *extra_.back();
}

TrajectoryWriter::Series& TrajectoryWriter::addJointSeries(const std::string& name, JointQuantity quantity) {
  extra_.push_back(std::make_unique<Series>(makeJoint(name, quantity)));
  return *extra_.back();
}

void TrajectoryWriter::finish() {
  const std::size_t T = rows();
  auto write_empty = [&](const Series& s) {
    if (!s.empty) return;
    std::vector<std::size_t> dims = {T};
    dims.insert(dims.end(), s.row_dims.begin(), s.row_dims.end());
    h5::Dataset d = group_.writeDataset(s.name, static_cast<const double*>(nullptr), dims, s.units);
    if (s.per_joint) setJointUnits(d, joint_types_, s.quantity);
  };
  for (const Series* s : {&q_, &qd_, &qdd_, &ee_}) write_empty(*s);
  for (const auto& s : extra_) write_empty(*s);
}

}  // namespace rnsim
