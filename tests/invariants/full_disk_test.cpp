// A full disk while a result is written: rnsim must report it on one line (exit status 2 from
// the CLI), remove its temporary file, leave an older file of the same name as it was, and close
// every HDF5 identifier exactly once, children before the file; before, a failed H5Fclose left a
// half-freed identifier that HDF5's exit handler closed again (a segmentation fault after main
// returned). Two ways in:
// - in this process, through the h5 layer's fault hook (h5::testing::failWritesAfter: the k-th
//   low-level write and every later one fail with ENOSPC), for every k from 0 to the number of
//   writes the file needs: a file of groups, attributes, strings and appendable datasets, a plan
//   streamed by the plan writer and a simulation by the simulation writer. After each, HDF5 holds
//   no identifier at all, and this test executable exiting cleanly shows that its exit handler
//   found nothing half-closed;
// - the rnsim binary writing plans and simulations to a real full filesystem, a 64 KiB tmpfs
//   mounted for the test: needs root and permission to mount, skipped with a message otherwise.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "engine/urdf.hpp"
#include "experiments/io/h5.hpp"
#include "experiments/plan_config.hpp"
#include "experiments/plan_output.hpp"
#include "experiments/simulate.hpp"
#include "planning/planner.hpp"
#include "planning/simulation.hpp"
#include "tests/support/cli_run.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/temp_dir.hpp"

namespace rnsim {
namespace {

using ::testing::HasSubstr;

std::vector<std::string> filesIn(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string contentOf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// HDF5 identifiers of any file still open in this process
ssize_t openHdf5Objects() { return H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL); }

// turns the fault hook off whatever happens to the test
struct HookOff {
  ~HookOff() { h5::testing::failWritesAfter(-1); }
};

// Runs write(path) with the k-th write failing, for k = 0, 1, ... until a run succeeds. Each
// failing run must throw IoError saying "No space left on device" on one line, leave `old` (an
// older file under that name) as it was and no other file, and no HDF5 identifier open. Returns
// the number of failing runs.
long everyFailingWrite(const std::string& what, const std::function<void(const std::string&)>& write) {
  const test::TempDir dir("rnsim-full-");
  const std::string path = dir.file("result.h5");
  const std::string old = "an older result, which a failed write must leave alone\n";
  std::ofstream(path, std::ios::binary) << old;
  const HookOff off;
  long k = 0;
  for (;; ++k) {
    SCOPED_TRACE(what + ": the write after " + std::to_string(k) + " successful ones fails");
    h5::testing::failWritesAfter(k);
    bool failed = false;
    try {
      write(path);
    } catch (const IoError& e) {
      failed = true;
      const std::string msg = e.what();
      EXPECT_THAT(msg, HasSubstr(path + ": cannot "));
      EXPECT_THAT(msg, HasSubstr("No space left on device"));
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
    h5::testing::failWritesAfter(-1);
    EXPECT_EQ(openHdf5Objects(), 0);
    EXPECT_EQ(filesIn(dir.path()), std::vector<std::string>{"result.h5"});
    if (!failed) break;
    EXPECT_EQ(contentOf(path), old);
    if (k > 100000 || ::testing::Test::HasFailure()) {
      ADD_FAILURE() << "stopped at k = " << k;
      break;
    }
  }
  // the run without a failure wrote a readable file in its place
  EXPECT_NE(contentOf(path), old);
  EXPECT_NO_THROW(h5::File::openReadOnly(path));
  return k;
}

TEST(FullDisk, EveryFailedWriteOfAFileIsReportedAndLeavesNothing) {
  const long failures = everyFailingWrite("h5 file", [](const std::string& path) {
    h5::File f = h5::File::create(path);
    f.setAttribute("format", "test");
    h5::Group g = f.createGroup("a/b");
    for (int k = 0; k < 20; ++k) g.setAttribute("attr" + std::to_string(k), static_cast<double>(k));
    std::vector<double> big(20000, 0.5);
    g.writeDataset("big", big.data(), {big.size()}, "m");
    g.writeDataset("names", std::vector<std::string>{"one", "two", "three"});
    h5::AppendableDataset rows = f.createAppendable("trajectory/rows", {12}, "rad", 64);
    std::vector<double> row(12, 1.0);
    for (int i = 0; i < 1000; ++i) rows.append(row.data());
    f.commit();
  });
  EXPECT_GT(failures, 10);  // the write needs that many low-level writes: each one failed once
}

const std::string kModel = "models/paper_dual6dof.urdf";

PlanConfig smallPlan() {
  PlanConfig cfg;
  cfg.q0 = {0, 0.3, 0.5, 0.2, -0.3, 0.4, 0, 0.3, 0.5, 0.2, -0.3, 0.4};
  cfg.qf = {0, 0.3, 0.5, 0.3, -0.2, 0.5, 0, 0.3, 0.5, 0.3, -0.2, 0.5};
  cfg.tf = 2.0;
  cfg.max_segments = 1;
  cfg.sample_dt = 0.01;  // 201 samples: several chunks of each series
  return cfg;
}

TEST(FullDisk, EveryFailedWriteOfAStreamedPlanIsReportedAndLeavesNothing) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  const long failures = everyFailingWrite("plan", [&](const std::string& path) {
    PlanJob job;
    job.model = kModel;
    job.out = path;
    job.plan = smallPlan();
    PlanFileWriter out(path, model);
    const PlanResult r = runPlan(model, job.plan, &out);  // rows are written while it runs
    out.finish(model, job, r);
  });
  EXPECT_GT(failures, 10);
}

TEST(FullDisk, EveryFailedWriteOfAStreamedSimulationIsReportedAndLeavesNothing) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  const test::TempDir dir("rnsim-full-plan-");
  const std::string plan_path = dir.file("plan.h5");
  {
    PlanJob job;
    job.model = kModel;
    job.out = plan_path;
    job.plan = smallPlan();
    writePlanFile(plan_path, model, job, runPlan(model, job.plan));
  }
  const PlanFile plan = readPlanFile(plan_path);
  const Model rebuilt = modelOfPlan(plan, plan_path + ":/model/urdf");
  const long failures = everyFailingWrite("simulation", [&](const std::string& path) {
    SimulateConfig cfg;
    cfg.integrator = cfg.automaticIntegrator();
    SimulationFileWriter out(path, rebuilt);
    const SimulateResult r = runSimulation(rebuilt, plan, cfg, &out);
    out.finish(rebuilt, plan, cfg, r);
  });
  EXPECT_GT(failures, 10);
}

// ---- the binary on a real full filesystem ----

// a tmpfs of `size` mounted for the test's lifetime; mounted() false where that is not allowed
class SmallFilesystem {
 public:
  explicit SmallFilesystem(const std::string& size) : dir_("rnsim-tmpfs-") {
    const std::string options = "size=" + size;
    if (::geteuid() != 0) {
      why_ = "not root";
    } else if (::mount("tmpfs", dir_.path().c_str(), "tmpfs", 0, options.c_str()) != 0) {
      why_ = std::string("mount -t tmpfs -o ") + options + ": " + std::strerror(errno);
    } else {
      mounted_ = true;
    }
  }
  ~SmallFilesystem() {
    if (mounted_) ::umount2(dir_.path().c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  const std::string& why() const { return why_; }
  std::string file(const std::string& name) const { return dir_.file(name); }
  const std::string& path() const { return dir_.path(); }

 private:
  test::TempDir dir_;
  bool mounted_ = false;
  std::string why_;
};

TEST(FullDisk, PlanAndSimulateOnAFullFilesystemExitTwoWithOneLineAndLeaveNothing) {
  const SmallFilesystem fs("64k");
  if (!fs.mounted()) GTEST_SKIP() << "cannot mount a 64 KiB tmpfs here (" << fs.why() << "); the fault-hook tests above cover the error path";
  const test::TempDir work("rnsim-full-cli-");
  const std::string plan_args = "plan --model " + test::sourcePath(kModel) +
                                " --q0 0,0.3,0.5,0.2,-0.3,0.4,0,0.3,0.5,0.2,-0.3,0.4"
                                " --qf 0,0.3,0.5,0.3,-0.2,0.5,0,0.3,0.5,0.3,-0.2,0.5 --tf 2 --max-segments 1";
  // a plan that fits elsewhere, for simulate
  const std::string plan = work.file("plan.h5");
  const test::CliRun made = test::runRnsim(plan_args + " --out " + plan);
  ASSERT_EQ(made.status, 3) << made.err;
  struct Case {
    const char* name;
    std::string args;
  };
  const Case cases[] = {
      {"plan", plan_args + " --out " + fs.file("x.h5")},
      {"simulate", "simulate --plan " + plan + " --out " + fs.file("x.h5")},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    // nothing there: nothing left
    test::CliRun r = test::runRnsim(c.args);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("rnsim: error: " + fs.file("x.h5") + ": cannot "));
    EXPECT_THAT(r.err, HasSubstr("No space left on device"));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(filesIn(fs.path()).empty());
    // an older file under that name: left as it was
    std::ofstream(fs.file("x.h5")) << "older\n";
    r = test::runRnsim(c.args + " --force");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("No space left on device"));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(filesIn(fs.path()), std::vector<std::string>{"x.h5"});
    EXPECT_EQ(contentOf(fs.file("x.h5")), "older\n");
    std::filesystem::remove(fs.file("x.h5"));
  }
}

}  // namespace
}  // namespace rnsim
