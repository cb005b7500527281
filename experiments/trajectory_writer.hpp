#pragma once
/// \file trajectory_writer.hpp
/// The one writer of the layout-v1 /trajectory block that plan and simulation files share
/// (docs/hdf5-layout.md). The rows of a short run are held in memory, up to kHeldBytes for all
/// series together, and finish() writes each series as one contiguous dataset (compact up to
/// 8 KiB): the cheapest layout to write, and the same file whether the number of samples was known
/// in advance or not. A run that needs more rows spills: its series become datasets in the file
/// and every later row is appended to them (chunked and growing when the number of samples is not
/// known; contiguous of that size when it is: h5::Group::createFixedRows), so memory stays bounded
/// whatever the number of samples. Plan and simulation writers add their own series
/// (coupling_min_singular_value and sample_event; joint_torque, tracking_error and
/// kinetic_energy) with addSeries and addJointSeries.
#include <algorithm>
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
    h5::AppendableDataset rows;  ///< once spilled: the dataset in the file
    bool empty = false;
    bool per_joint = false;  ///< one column per joint: carries joint_units
    bool integers = false;   ///< stored as int64
    JointQuantity quantity = JointQuantity::Position;  ///< with per_joint
    std::size_t width = 0;   ///< doubles per row
    double* held = nullptr;  ///< rows held in memory (held_capacity of them), until spilled
    std::size_t held_rows = 0, held_capacity = 0;
    bool spilled = false;
    bool written = false;  ///< held rows written by finish()
    TrajectoryWriter* owner = nullptr;
    void append(const double* row) {
      if (empty) return;
      if (held_rows < held_capacity) {  // the common case: a copy, nothing else
        std::copy(row, row + width, held + held_rows * width);
        ++held_rows;
        return;
      }
      owner->appendBeyondHeld(*this, row);
    }
    /// Rows appended so far.
    std::size_t count() const { return spilled ? rows.rows() : held_rows; }
  };

  /// The memory for held rows, all series together (4 MiB: the paper plan's 801 samples take
  /// 0.5 MiB; at its 74 doubles per sample about 7000 samples are held before the series spill).
  /// A finished writer's block is kept for the next writer (a sweep's worker writes a file per
  /// case): as many blocks as writers alive at once; only the part a run fills is touched.
  static constexpr std::size_t kHeldBytes = std::size_t{4} << 20;

  /// Creates the shared datasets of /trajectory in group for the joints of these types (N) and
  /// end effectors E: time (T), joint_position/velocity/acceleration (T, N; units and joint_units
  /// as setJointUnits), base_position (T, 3), base_orientation (T, 4), attitude_deviation and
  /// base_displacement (T: from the first sample's pose), base_linear/angular_velocity,
  /// linear/angular_momentum (T, 3), end_effector_position (T, E, 3),
  /// end_effector_orientation (T, E, 4).
  /// `rows`: the number of samples when it is known before the first (a run kept in memory):
  /// exactly that many must be appended, and a run too long to be held is stored contiguous with
  /// exactly that many rows (h5::createFixedRows); kStreamed (unknown): a run too long to be
  /// held is stored chunked, growing.
  TrajectoryWriter(h5::Group& trajectory, const std::vector<JointType>& joint_types, int end_effectors,
                   long long rows = kStreamed);
  /// The number of rows is not known in advance: the series grow (chunked).
  static constexpr long long kStreamed = -1;
  // it refers to its group and hands out references to its series: not copied, not moved
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;
  /// Keeps the held rows' block for the next writer.
  ~TrajectoryWriter();

  /// Appends one row to every shared dataset. Allocates nothing but once: the held rows' memory
  /// at the first row, and the datasets when the rows spill (HDF5 itself allocates when it writes
  /// a chunk: experiments/io/h5.hpp).
  void append(const TrajectorySample& sample);

  /// A further per-sample dataset of shape (T, row_dims...), appended by the caller row by row.
  Series& addSeries(const std::string& name, const std::vector<std::size_t>& row_dims,
                    const std::string& units, bool integers = false);
  /// A further per-joint dataset (T, N) of that quantity, units and joint_units as setJointUnits.
  Series& addJointSeries(const std::string& name, JointQuantity quantity);
  std::size_t rows() const { return time_.count(); }
  /// True once the rows no longer fit in memory and go to the file as they come.
  bool spilled() const { return spilled_; }
  /// Rows held in memory before they spill (known after the first row).
  std::size_t heldCapacity() const { return time_.held_capacity; }

  /// Writes the held rows (one contiguous dataset per series) and what cannot be appended
  /// (series with no columns, e.g. the joints of a model without any: (T, 0)); call once after
  /// the last sample, before the file is committed. Throws IoError when the number of rows given
  /// at construction was not reached.
  void finish();
  /// The slow path of Series::append: the first row (allocates the held rows), a row beyond the
  /// held ones (spills every series into the file), a row of a spilled series.
  void appendBeyondHeld(Series& s, const double* row);

 private:
  h5::Group& group_;
  std::vector<JointType> joint_types_;
  int end_effectors_;
  long long fixed_rows_;  ///< rows of every series, or kStreamed
  Series make(const std::string& name, const std::vector<std::size_t>& row_dims,
              const std::string& units, bool integers = false);
  Series makeJoint(const std::string& name, JointQuantity quantity);
  /// Every series, shared ones first, in the order they were made.
  std::vector<Series*> all();
  /// At the first row: the held rows' memory, or (a known number too large to hold) the datasets.
  void prepare();
  /// Makes s a dataset in the file holding its held rows; later rows go there.
  void spill(Series& s);
  /// Every series still held goes to the file (spill), this one's later rows after them.
  void spillAll();
  bool prepared_ = false, spilled_ = false;
  std::unique_ptr<double[]> block_;  ///< the held rows' memory (kHeldBytes), from the pool of finished writers
  Series time_, q_, qd_, qdd_, base_position_, base_orientation_, attitude_, displacement_, v_, w_, P_,
      L_, ee_, eeq_;
  std::vector<std::unique_ptr<Series>> extra_;
  bool have_first_ = false;
  Vec3 r_first_ = Vec3::Zero();
  Vec4 q_first_ = Vec4(1, 0, 0, 0);
  std::vector<double> ee_row_, eeq_row_;  ///< (E * 3), (E * 4) scratch
};

}  // namespace rnsim
