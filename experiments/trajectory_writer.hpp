#pragma once
/// \file trajectory_writer.hpp
/// The one writer of the layout-v1 /trajectory block that plan and simulation files share
/// (docs/hdf5-layout.md), streamed: every sample is appended to the file's datasets as it is
/// produced, so memory does not depend on the number of samples (given the number in advance, it
/// buffers at most 1 MiB per dataset: h5::Group::createFixedRows). Plan and simulation writers add
/// their own series (coupling_min_singular_value and sample_event; joint_torque, tracking_error
/// and kinetic_energy) with addSeries and addJointSeries.
#include <memory>
#include <string>
#include <vector>

#include "engine/model.hpp"
#include "engine/spatial.hpp"
#include "experiments/io/h5.hpp"

namespace rnsim {

// ---- units of per-joint values (docs/hdf5-layout.md, "Units of joint values") ----

/// What a per-joint value is, for its units.
enum class JointQuantity {
  Position,      ///< rad or m
  Velocity,      ///< rad/s or m/s
  Acceleration,  ///< rad/s^2 or m/s^2
  Effort,        ///< N m or N
};

/// Per joint, the unit of its position: "rad" (revolute, continuous) or "m" (prismatic).
std::vector<std::string> jointUnits(const std::vector<JointType>& types);

/// The `units` attribute of a per-joint dataset: the quantity's unit when every joint is of one
/// kind ("rad", "rad/s", "rad/s^2", "N m" for revolute and continuous joints, and for a model
/// without joints; "m", "m/s", "m/s^2", "N" for prismatic ones), and with both kinds the two
/// units and where to look, e.g. "rad or m, per joint_units" or "N m or N, per joint_units (rad:
/// N m, m: N)".
std::string jointQuantityUnits(const std::vector<JointType>& types, JointQuantity quantity);

/// Sets a per-joint dataset's attributes `units` (jointQuantityUnits) and `joint_units`
/// (jointUnits: N strings, one per joint along its last axis).
void setJointUnits(h5::Dataset& dataset, const std::vector<JointType>& types, JointQuantity quantity);

/// One sample of the shared series; the references must live for the append call only.
struct TrajectorySample {
  double time = 0.0;
  const double* base_pose = nullptr;  ///< [r0 (3), q0 (4: w x y z)], world
  const double* joint_position = nullptr;      ///< (N), rad or m
  const double* joint_velocity = nullptr;      ///< (N), rad/s or m/s
  const double* joint_acceleration = nullptr;  ///< (N), rad/s^2 or m/s^2
  Vec3 base_linear_velocity = Vec3::Zero(), base_angular_velocity = Vec3::Zero();  ///< world
  Vec3 linear_momentum = Vec3::Zero(), angular_momentum = Vec3::Zero();            ///< world, L about the CoM
  const Mat3X* end_effector_position = nullptr;  ///< 3 x E, world
  const Mat4X* end_effector_orientation = nullptr;  ///< 4 x E, world, unit quaternion (w, x, y, z)
};

class TrajectoryWriter {
 public:
  /// One per-sample dataset, appended row by row; a series with no columns (the joints of a
  /// model without any) is written as (T, 0...) by finish().
  struct Series {
    std::string name, units;
    std::vector<std::size_t> row_dims;
    h5::AppendableDataset rows;
    bool empty = false;
    bool per_joint = false;  ///< one column per joint: carries joint_units
    JointQuantity quantity = JointQuantity::Position;  ///< with per_joint
    void append(const double* row) {
      if (!empty) rows.append(row);
    }
  };

  /// Creates the shared datasets of /trajectory in group for the joints of these types (N) and
  /// end effectors E: time (T), joint_position/velocity/acceleration (T, N; units and joint_units
  /// as setJointUnits), base_position (T, 3), base_orientation (T, 4), attitude_deviation and
  /// base_displacement (T: from the first sample's pose), base_linear/angular_velocity,
  /// linear/angular_momentum (T, 3), end_effector_position (T, E, 3),
  /// end_effector_orientation (T, E, 4).
  /// `rows`: the number of samples when it is known before the first (a run kept in memory):
  /// every series is then stored contiguous with exactly that many rows (h5::createFixedRows),
  /// and exactly that many must be appended; kStreamed (unknown) stores them chunked, growing.
  TrajectoryWriter(h5::Group& trajectory, const std::vector<JointType>& joint_types, int end_effectors,
                   long long rows = kStreamed);
  /// The number of rows is not known in advance: the series grow (chunked).
  static constexpr long long kStreamed = -1;
  // it refers to its group and hands out references to its series: not copied, not moved
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;

  /// Appends one row to every shared dataset. Allocates nothing (HDF5 itself allocates when it
  /// writes a chunk: experiments/io/h5.hpp).
  void append(const TrajectorySample& sample);

  /// A further per-sample dataset of shape (T, row_dims...), appended by the caller row by row.
  Series& addSeries(const std::string& name, const std::vector<std::size_t>& row_dims,
                    const std::string& units, bool integers = false);
  /// A further per-joint dataset (T, N) of that quantity, units and joint_units as setJointUnits.
  Series& addJointSeries(const std::string& name, JointQuantity quantity);
  std::size_t rows() const { return time_.rows.rows(); }

  /// Writes what cannot be appended (series with no columns, e.g. the joints of a model without
  /// any: (T, 0)); call once after the last sample, before the file is committed.
  void finish();

 private:
  h5::Group& group_;
  std::vector<JointType> joint_types_;
  int end_effectors_;
  long long fixed_rows_;  ///< rows of every series, or kStreamed
  Series make(const std::string& name, const std::vector<std::size_t>& row_dims,
              const std::string& units, bool integers = false);
  Series makeJoint(const std::string& name, JointQuantity quantity);
  Series time_, q_, qd_, qdd_, base_position_, base_orientation_, attitude_, displacement_, v_, w_, P_,
      L_, ee_, eeq_;
  std::vector<std::unique_ptr<Series>> extra_;
  bool have_first_ = false;
  Vec3 r_first_ = Vec3::Zero();
  Vec4 q_first_ = Vec4(1, 0, 0, 0);
  std::vector<double> ee_row_, eeq_row_;  ///< (E * 3), (E * 4) scratch
};

}  // namespace rnsim
