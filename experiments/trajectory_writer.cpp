#include "experiments/trajectory_writer.hpp"

#include <algorithm>
#include <mutex>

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
  s.integers = integers;
  s.owner = this;
  s.width = 1;
  for (std::size_t d : row_dims) s.width *= d;
  s.empty = s.width == 0;
  // a series made after the first row finds the held block shared out: every series spills
  if (!s.empty && prepared_) {
    spillAll();
    spill(s);
  }
  return s;
}

TrajectoryWriter::Series TrajectoryWriter::makeJoint(const std::string& name, JointQuantity quantity) {
  Series s = make(name, {joint_types_.size()}, jointQuantityUnits(joint_types_, quantity));
  s.per_joint = true;
  s.quantity = quantity;
  if (s.spilled) {
    h5::Dataset d = group_.openDataset(name);
    d.setAttribute("joint_units", jointUnits(joint_types_));
  }
  return s;
}

std::vector<TrajectoryWriter::Series*> TrajectoryWriter::all() {
  std::vector<Series*> out = {&time_, &q_, &qd_, &qdd_, &base_position_, &base_orientation_, &attitude_,
                              &displacement_, &v_, &w_, &P_, &L_, &ee_, &eeq_};
  for (const auto& s : extra_) out.push_back(s.get());
  return out;
}

namespace {
// The held rows' blocks (TrajectoryWriter::kHeldBytes each) of writers that have finished, kept
// for the next ones: a block made and freed for every file had the C library return its pages to
// the kernel and fault them in again for the next (about 200 page faults per paper plan file).
// As many blocks as writers ever alive at once (a sweep: one per worker thread); a writer may be
// made, used and destroyed on different threads. Never destroyed (a writer may outlive static
// destruction).
struct HeldPool {
  std::mutex mutex;
  std::vector<std::unique_ptr<double[]>> free;
};
HeldPool& heldPool() {
  static HeldPool* pool = new HeldPool;
  return *pool;
}
constexpr std::size_t kHeldDoubles = TrajectoryWriter::kHeldBytes / sizeof(double);
}  // namespace

TrajectoryWriter::~TrajectoryWriter() {
  if (!block_) return;
  HeldPool& pool = heldPool();
  try {
    const std::lock_guard<std::mutex> lock(pool.mutex);
    pool.free.push_back(std::move(block_));
  } catch (...) {  // no room to keep it: freed with this writer
  }
}

void TrajectoryWriter::prepare() {
  prepared_ = true;
  std::size_t width = 0;
  for (const Series* s : all()) width += s->width;
  const std::size_t fit = kHeldDoubles / std::max<std::size_t>(width, 1);
  // a known number of rows is held whole or not at all; an unknown one up to what fits
  const std::size_t capacity = fixed_rows_ >= 0 ? (static_cast<std::size_t>(fixed_rows_) <= fit
                                                       ? static_cast<std::size_t>(fixed_rows_) : 0)
                                                : fit;
  if (capacity == 0) {
    spillAll();
    return;
  }
  {
    HeldPool& pool = heldPool();
    const std::lock_guard<std::mutex> lock(pool.mutex);
    if (!pool.free.empty()) {
      block_ = std::move(pool.free.back());
      pool.free.pop_back();
    }
  }
  if (!block_) block_.reset(new double[kHeldDoubles]);  // left uninitialised: only the rows appended are written
  double* next = block_.get();
  for (Series* s : all()) {
    if (s->empty) continue;
    s->held_capacity = capacity;
    s->held = next;
    next += capacity * s->width;
  }
}

void TrajectoryWriter::spillAll() {
  spilled_ = true;
  for (Series* s : all())
    if (!s->empty) spill(*s);
}

void TrajectoryWriter::spill(Series& s) {
  if (s.spilled) return;
  // the units set by setJointUnits, as the held route writes them
  const std::string units = s.per_joint ? std::string() : s.units;
  if (fixed_rows_ >= 0) {
    s.rows = group_.createFixedRows(s.name, s.row_dims, static_cast<std::size_t>(fixed_rows_), units, s.integers);
  } else {
    // chunks of about 32 KiB: few enough that HDF5's chunk index stays small over 10^6 samples,
    // small enough that the file does not grow much past the held rows
    const std::size_t chunk_rows = std::clamp<std::size_t>(32768 / (8 * s.width), 64, 4096);
    s.rows = group_.createAppendable(s.name, s.row_dims, units, chunk_rows, s.integers);
  }
  if (s.per_joint) {
    h5::Dataset d = group_.openDataset(s.name);
    setJointUnits(d, joint_types_, s.quantity);
  }
  s.spilled = true;
  if (s.held_rows > 0) s.rows.appendRows(s.held, s.held_rows);
  s.held = nullptr;
  s.held_rows = s.held_capacity = 0;
}

void TrajectoryWriter::appendBeyondHeld(Series& s, const double* row) {
  if (s.written)
    throw IoError(group_.objectPath() + "/" + s.name + ": cannot append a row after the trajectory writer's finish()");
  if (!prepared_) prepare();
  if (!s.spilled && s.held_rows < s.held_capacity) return s.append(row);
  if (!s.spilled) {
    if (fixed_rows_ >= 0)
      throw IoError(group_.objectPath() + "/" + s.name + ": more rows than the " + std::to_string(fixed_rows_) +
                        " the trajectory writer was created with");
    // the held rows are full: every series goes to the file, this row and all later ones after it
    spillAll();
  }
  s.rows.append(row);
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
  std::vector<long long> whole;
  for (Series* s : all()) {
    if (s->spilled || s->written) continue;  // in the file already (committing flushes a spilled one's last rows)
    if (fixed_rows_ >= 0 && s->held_rows != static_cast<std::size_t>(fixed_rows_))
      throw IoError(group_.objectPath() + "/" + s->name + ": only " + std::to_string(s->held_rows) + " of its " +
                        std::to_string(fixed_rows_) + " rows were appended");
    std::vector<std::size_t> dims = {s->empty ? T : s->held_rows};
    dims.insert(dims.end(), s->row_dims.begin(), s->row_dims.end());
    const std::string units = s->per_joint ? std::string() : s->units;
    const std::size_t n = s->empty ? 0 : s->held_rows * s->width;
    h5::Dataset d;
    if (s->integers) {
      // whole numbers, stored as int64 as a spilled series stores them
      whole.assign(s->held, s->held + n);
      d = group_.writeDataset(s->name, whole.data(), dims, units);
    } else {
      d = group_.writeDataset(s->name, static_cast<const double*>(s->held), dims, units);
    }
    if (s->per_joint) setJointUnits(d, joint_types_, s->quantity);
    s->held = nullptr;
    s->held_capacity = 0;
    s->written = true;  // a second finish() writes nothing
  }
}

}  // namespace rnsim
