// Plan and simulation files written while the run goes (PlanFileWriter, SimulationFileWriter as
// the runs' sample sinks) hold exactly what the in-memory route writes (runPlan / runSimulation
// keeping every sample, then writePlanFile / writeSimulationFile): every /trajectory dataset,
// value for value, units and joint_units alike; the streamed run keeps no samples in memory; a
// run that fails leaves nothing under the output name.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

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

}  // namespace
}  // namespace rnsim
