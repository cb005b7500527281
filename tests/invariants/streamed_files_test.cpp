// Plan and simulation files written while the run goes (PlanFileWriter, SimulationFileWriter as
// the runs' sample sinks) hold exactly what the in-memory route writes (runPlan / runSimulation
// keeping every sample, then writePlanFile / writeSimulationFile): every /trajectory dataset,
// value for value, units and joint_units alike; the streamed run keeps no samples in memory; a
// run that fails leaves nothing under the output name. The trajectory writer holds a short run's
// rows in memory and spills a long one to the file: the same values either way, whether the
// number of rows is known in advance or not, in the layout it promises.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "engine/error.hpp"
#include "experiments/io/h5.hpp"
#include "experiments/plan_config.hpp"
#include "experiments/plan_output.hpp"
#include "experiments/simulate.hpp"
#include "planning/planner.hpp"
#include "planning/simulation.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/temp_dir.hpp"

namespace rnsim {
namespace {

PlanConfig planConfig(const Model& model) {
  PlanConfig cfg;
  std::mt19937 rng(5);
  cfg.q0 = test::randomJoints(model, rng);
  cfg.qf = test::randomJoints(model, rng);
  cfg.tf = 3.0;
  cfg.max_segments = 2;
  cfg.sample_dt = 0.01;
  return cfg;
}

// every dataset of /trajectory in a equals the one in b (shape and values)
void expectSameTrajectory(const std::string& a, const std::string& b) {
  const h5::File fa = h5::File::openReadOnly(a), fb = h5::File::openReadOnly(b);
  const h5::Group ga = fa.openGroup("trajectory"), gb = fb.openGroup("trajectory");
  const std::vector<std::string> names = ga.childNames();
  EXPECT_EQ(names, gb.childNames());
  EXPECT_GE(names.size(), 15u);
  for (const std::string& name : names) {
    std::vector<std::size_t> da, db;
    const std::vector<double> va = ga.readDoubles(name, &da), vb = gb.readDoubles(name, &db);
    EXPECT_EQ(da, db) << name;
    EXPECT_EQ(va, vb) << name;
    EXPECT_EQ(ga.openDataset(name).units(), gb.openDataset(name).units()) << name;
    // a per-joint dataset carries its joints' units, in both routes
    const bool per_joint = da.size() == 2 && da[1] == fa.readStrings("model/joint_names").size() &&
                           name.rfind("joint_", 0) == 0;
    EXPECT_EQ(ga.openDataset(name).hasAttribute("joint_units"), per_joint || name == "tracking_error") << name;
    if (ga.openDataset(name).hasAttribute("joint_units")) {
      EXPECT_EQ(ga.openDataset(name).readAttributeStrings("joint_units"),
                gb.openDataset(name).readAttributeStrings("joint_units")) << name;
      EXPECT_EQ(ga.openDataset(name).readAttributeStrings("joint_units"), fa.readStrings("model/joint_units")) << name;
    }
  }
  EXPECT_EQ(fa.readAttributeString("stop_reason"), fb.readAttributeString("stop_reason"));
  EXPECT_EQ(fa.readDoubles("segments/end_time"), fb.readDoubles("segments/end_time"));
}

class StreamedFiles : public ::testing::TestWithParam<std::string> {};

TEST_P(StreamedFiles, PlanAndSimulationEqualTheInMemoryRoute) {
  const Model model = test::loadModel(GetParam());
  const test::TempDir dir("rnsim-stream-");
  const PlanConfig cfg = planConfig(model);
  PlanJob job;
  job.model = model.source;
  job.plan = cfg;
  const std::string kept = dir.path() + "/kept.h5", streamed = dir.path() + "/streamed.h5";
  const PlanResult in_memory = runPlan(model, cfg);
  writePlanFile(kept, model, job, in_memory);
  {
    PlanFileWriter w(streamed, model);
    const PlanResult r = runPlan(model, cfg, &w);
    EXPECT_TRUE(r.time.empty() && r.state.empty() && r.sample.empty() && r.sample_event.empty());
    EXPECT_EQ(r.samples, in_memory.samples);
    EXPECT_EQ(r.goal_error, in_memory.goal_error);
    w.finish(model, job, r);
  }
  expectSameTrajectory(kept, streamed);
  EXPECT_EQ(h5::File::openReadOnly(streamed).readInts("trajectory/sample_event").size(),
            static_cast<std::size_t>(in_memory.samples));

  const PlanFile plan = readPlanFile(streamed);
  SimulateConfig sim;
  const std::string sim_kept = dir.path() + "/sim_kept.h5", sim_streamed = dir.path() + "/sim_streamed.h5";
  writeSimulationFile(sim_kept, model, plan, sim, runSimulation(model, plan, sim));
  {
    SimulationFileWriter w(sim_streamed, model);
    const SimulateResult r = runSimulation(model, plan, sim, &w);
    EXPECT_TRUE(r.time.empty() && r.state.empty() && r.sample.empty());
    EXPECT_EQ(r.samples, static_cast<long>(plan.time.size()));
    w.finish(model, plan, sim, r);
  }
  expectSameTrajectory(sim_kept, sim_streamed);
}

INSTANTIATE_TEST_SUITE_P(ShippedModels, StreamedFiles, ::testing::ValuesIn(test::shippedModels()),
                         test::modelParamName);

TEST(StreamedFiles, AFailedRunLeavesNothingUnderTheName) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  const test::TempDir dir("rnsim-stream-");
  const std::string out = dir.path() + "/failed.h5";
  PlanConfig cfg = planConfig(model);
  cfg.integrator.max_steps = 3;  // CVODE gives up in the first output interval
  cfg.sample_dt = 1.0;
  {
    PlanFileWriter w(out, model);
    EXPECT_THROW(runPlan(model, cfg, &w), NumericalError);
  }
  EXPECT_FALSE(std::filesystem::exists(out));
  // nor a temporary file
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    ADD_FAILURE() << "left behind: " << e.path();
}

// HDF5's own view of a dataset's layout (H5D_COMPACT, H5D_CONTIGUOUS, H5D_CHUNKED)
H5D_layout_t layoutOf(const std::string& path, const std::string& dataset) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
  const hid_t dcpl = H5Dget_create_plist(d);
  const H5D_layout_t layout = H5Pget_layout(dcpl);
  H5Pclose(dcpl);
  H5Dclose(d);
  H5Fclose(f);
  return layout;
}

// Writes `rows` rows (rows < 0: until the writer spills, then 37 more) of known values through a
// TrajectoryWriter told the number of rows (`known`) or not; returns the number written.
long writeRows(const std::string& path, const Model& model, long rows, bool known, bool* spilled) {
  h5::File f = h5::File::create(path);
  h5::Group g = f.createGroup("trajectory");
  const int n = model.njoints;
  const auto E = static_cast<Eigen::Index>(model.end_effectors.size());
  TrajectoryWriter w(g, model.joint_type, static_cast<int>(E), known ? rows : TrajectoryWriter::kStreamed);
  TrajectoryWriter::Series& torque = w.addJointSeries("joint_torque", JointQuantity::Effort);
  TrajectoryWriter::Series& event = w.addSeries("event", {}, "1", /*integers=*/true);
  VecX pose = VecX::Zero(7 + n), rates(n), accel(n), effort(n);
  Mat3X ee(3, E);
  Mat4X eeq(4, E);
  long i = 0, after_spill = -1;
  for (; rows >= 0 ? i < rows : after_spill < 37; ++i) {
    // dyadic values: exact in binary, so equality below is exact
    for (int j = 0; j < n; ++j) {
      pose[7 + j] = i + j / 8.0;
      rates[j] = -i - j / 4.0;
      accel[j] = 0.5 * i + j;
      effort[j] = 2.0 * i - j;
    }
    pose.head<3>() << i, 2.0 * i, -0.25 * i;
    pose.segment<4>(3) << 1, 0, 0, 0;
    for (Eigen::Index e = 0; e < E; ++e) {
      ee.col(e) << i + e, 0.5, -1.0 * e;
      eeq.col(e) << 1, 0, 0, 0.125 * e;
    }
    TrajectorySample row;
    row.time = 0.5 * i;
    row.base_pose = pose.data();
    row.joint_position = pose.data() + 7;
    row.joint_velocity = rates.data();
    row.joint_acceleration = accel.data();
    row.base_linear_velocity = Vec3(i, 0, 1);
    row.angular_momentum = Vec3(0, -i, 0.5);
    row.end_effector_position = &ee;
    row.end_effector_orientation = &eeq;
    w.append(row);
    torque.append(effort.data());
    const double code = i % 5;
    event.append(&code);
    if (w.spilled()) ++after_spill;
  }
  *spilled = w.spilled();
  w.finish();
  f.commit();
  return i;
}

TEST(TrajectoryWriter, HeldAndSpilledRowsAreTheSameValuesInThePromisedLayout) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  const test::TempDir dir("rnsim-held-");
  const int n = model.njoints;
  bool spilled = true;
  // long: more rows than are held (the number found by the streamed writer itself)
  const long T = writeRows(dir.file("long_streamed.h5"), model, -1, false, &spilled);
  EXPECT_TRUE(spilled);
  EXPECT_EQ(writeRows(dir.file("long_known.h5"), model, T, true, &spilled), T);
  EXPECT_TRUE(spilled);
  for (const bool known : {false, true}) {
    EXPECT_EQ(writeRows(dir.file(known ? "short_known.h5" : "short_streamed.h5"), model, 50, known, &spilled), 50);
    EXPECT_FALSE(spilled);
  }
  for (const char* name : {"short_streamed.h5", "short_known.h5", "long_streamed.h5", "long_known.h5"}) {
    SCOPED_TRACE(name);
    const std::string path = dir.file(name);
    const long rows = std::string(name).rfind("short", 0) == 0 ? 50 : T;
    // held rows: one contiguous dataset written whole; spilled ones: chunked when the number was
    // not known, contiguous when it was
    EXPECT_EQ(layoutOf(path, "trajectory/joint_position"),
              std::string(name) == "long_streamed.h5" ? H5D_CHUNKED : H5D_CONTIGUOUS);
    const h5::File f = h5::File::openReadOnly(path);
    std::vector<std::size_t> dims;
    const std::vector<double> time = f.readDoubles("trajectory/time", &dims);
    ASSERT_EQ(dims, (std::vector<std::size_t>{static_cast<std::size_t>(rows)}));
    const std::vector<double> q = f.readDoubles("trajectory/joint_position", &dims);
    ASSERT_EQ(dims, (std::vector<std::size_t>{static_cast<std::size_t>(rows), static_cast<std::size_t>(n)}));
    const std::vector<double> torque = f.readDoubles("trajectory/joint_torque", &dims);
    ASSERT_EQ(dims, (std::vector<std::size_t>{static_cast<std::size_t>(rows), static_cast<std::size_t>(n)}));
    const std::vector<long long> event = f.readInts("trajectory/event");
    ASSERT_EQ(event.size(), static_cast<std::size_t>(rows));
    const std::vector<double> ee = f.readDoubles("trajectory/end_effector_position", &dims);
    ASSERT_EQ(dims[2], 3u);
    long wrong = 0;
    for (long i = 0; i < rows; ++i) {
      wrong += time[i] != 0.5 * i;
      wrong += event[i] != i % 5;
      for (int j = 0; j < n; ++j) {
        wrong += q[i * n + j] != i + j / 8.0;
        wrong += torque[i * n + j] != 2.0 * i - j;
      }
      for (std::size_t e = 0; e < dims[1]; ++e) wrong += ee[(i * dims[1] + e) * 3] != static_cast<double>(i + e);
    }
    EXPECT_EQ(wrong, 0);
    EXPECT_EQ(f.openDataset("trajectory/joint_torque").units(), "N m");
    EXPECT_EQ(f.openDataset("trajectory/joint_torque").readAttributeStrings("joint_units"),
              f.openDataset("trajectory/joint_position").readAttributeStrings("joint_units"));
    EXPECT_EQ(f.openDataset("trajectory/joint_position").readAttributeStrings("joint_units").size(),
              static_cast<std::size_t>(n));
    EXPECT_EQ(f.openDataset("trajectory/event").typeClass(), h5::TypeClass::Integer);
  }
  // every dataset and attribute of the short files alike, and of the long ones
  for (const auto& [a, b] : {std::pair{"short_streamed.h5", "short_known.h5"}, std::pair{"long_streamed.h5", "long_known.h5"}}) {
    const h5::File fa = h5::File::openReadOnly(dir.file(a)), fb = h5::File::openReadOnly(dir.file(b));
    const h5::Group ga = fa.openGroup("trajectory"), gb = fb.openGroup("trajectory");
    ASSERT_EQ(ga.childNames(), gb.childNames());
    EXPECT_EQ(ga.childNames().size(), 16u);
    for (const std::string& name : ga.childNames()) {
      std::vector<std::size_t> da, db;
      EXPECT_EQ(ga.readDoubles(name, &da), gb.readDoubles(name, &db)) << a << " " << name;
      EXPECT_EQ(da, db) << name;
      EXPECT_EQ(ga.openDataset(name).attributeNames(), gb.openDataset(name).attributeNames()) << name;
      EXPECT_EQ(ga.openDataset(name).units(), gb.openDataset(name).units()) << name;
    }
  }
}

}  // namespace
}  // namespace rnsim
