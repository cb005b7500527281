// bench_plan_file: the cost of writing a plan file (issue: per-case cost of parameter sweeps).
//
// The paper plan (models/examples/paper_plan.yaml, as `rnsim plan --config` runs it) is planned
// once with its samples kept; then, in interleaved batches (so a drift of the shared machine hits
// every part alike), each batch times
//   plan   one runPlan of the same configuration (the plan's own computation, for the ratio),
//   empty  a file with only the root format attributes (create + commit: the fixed cost),
//   model  a file with the root attributes and /model (writeModelGroup),
//   file   the whole plan file (writePlanFile: /trajectory, root summary, /model, /config,
//          /segments), what a sweep's --keep-trajectories writes: the number of samples is
//          known, so /trajectory is contiguous,
//   stream the same file with the samples streamed (PlanFileWriter fed sample by sample, as
//          `rnsim plan` writes it while the plan runs: the number of samples not known; held
//          in memory and written contiguous, as file's, up to TrajectoryWriter::kHeldBytes),
// each file written --files times per batch (the batch's median is kept) to a tmpfs
// (/dev/shm, else /tmp; --dir=DIR for another). Prints the medians over the batches of the wall
// time and of this thread's CPU time (which other work on a shared core does not inflate), the
// ratio file / plan (median of the per-batch ratios) and whether the goal, <= 2 ms per file
// (wall), is met.
// --profile-files=K writes K plan files and exits (for perf record); with --profile-stream they are
// streamed through PlanFileWriter (as rnsim plan writes them) instead of writePlanFile.
// Run it pinned: taskset -c 1 ./bench/bench_plan_file (bench/README.md).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/compose.hpp"
#include "experiments/io/h5.hpp"
#include "experiments/plan_config.hpp"
#include "experiments/plan_output.hpp"
#include "planning/planner.hpp"
#include "bench/bench_stats.hpp"

using namespace rnsim;
using Clock = std::chrono::steady_clock;

namespace {

using rnsim::bench::median;
using rnsim::bench::threadCpuMs;

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }


struct Times {
  double wall = 0.0, cpu = 0.0;  // ms
};

// one call of f
template <class F>
Times timed(F&& f) {
  const auto t0 = Clock::now();
  const double c0 = threadCpuMs();
  f();
  return {msSince(t0), threadCpuMs() - c0};
}

// the medians over `files` writes of `write` (one file each)
template <class Write>
Times perFile(int files, Write&& write) {
  std::vector<double> wall, cpu;
  for (int k = 0; k < files; ++k) {
    const Times t = timed(write);
    wall.push_back(t.wall);
    cpu.push_back(t.cpu);
  }
  return {median(wall), median(cpu)};
}

struct Column {
  std::vector<double> wall, cpu;
  void add(const Times& t) {
    wall.push_back(t.wall);
    cpu.push_back(t.cpu);
  }
};

std::string defaultDir() {
  std::error_code ec;
  return std::filesystem::is_directory("/dev/shm", ec) && ::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
}

}  // namespace

int main(int argc, char** argv) {
  int batches = 15, files = 5, profile_files = 0;
  bool profile_stream = false;
  std::string dir = defaultDir();
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--batches=", 10) == 0) batches = std::max(1, std::atoi(argv[i] + 10));
    if (std::strncmp(argv[i], "--files=", 8) == 0) files = std::max(1, std::atoi(argv[i] + 8));
    if (std::strncmp(argv[i], "--profile-files=", 16) == 0) profile_files = std::max(1, std::atoi(argv[i] + 16));
    if (std::strncmp(argv[i], "--dir=", 6) == 0) dir = argv[i] + 6;
    if (std::strcmp(argv[i], "--profile-stream") == 0) profile_stream = true;
  }
  const std::string src = RNSIM_SOURCE_DIR;
  PlanJob job;
  applyYamlConfig(src + "/models/examples/paper_plan.yaml", job);
  const Model model = loadModelFile(job.model, UrdfOptions{job.locked});
  PlanConfig& cfg = job.plan;
  cfg.validate(model);
  cfg = cfg.resolvedFor(model);
  const std::string work = dir + "/bench_plan_file-" + std::to_string(static_cast<long>(::getpid()));
  std::filesystem::create_directories(work);
  job.out = work + "/plan.h5";

  PlanResult r = runPlan(model, cfg);  // samples kept in memory
  cfg.tf = r.tf;
  writePlanFile(job.out, model, job, r);  // warm-up (and the size printed below)
  const auto bytes = std::filesystem::file_size(job.out);
  auto writeStreamed = [&] {
    PlanFileWriter w(job.out, model);
    for (std::size_t i = 0; i < r.time.size(); ++i) w.sample(r.time[i], r.state[i], r.sample[i], r.sample_event[i]);
    w.finish(model, job, r);
  };
  if (profile_files > 0) {
    const auto t0 = Clock::now();
    for (int k = 0; k < profile_files; ++k) {
      if (profile_stream)
        writeStreamed();
      else
        writePlanFile(job.out, model, job, r);
    }
    std::printf("%d plan files (%s), %.3f ms/file\n", profile_files,
                profile_stream ? "streamed" : "writePlanFile", msSince(t0) / profile_files);
    std::filesystem::remove_all(work);
    return 0;
  }

  const std::string empty_path = work + "/empty.h5", model_path = work + "/model.h5";
  auto writeEmpty = [&] {
    h5::File f = h5::File::create(empty_path);
    writeFormatAttributes(f);
    f.commit();
  };
  auto writeModelOnly = [&] {
    h5::File f = h5::File::create(model_path);
    writeFormatAttributes(f);
    writeModelGroup(f, model);
    f.commit();
  };
  Column plan, empty, model_only, file, streamed;
  std::vector<double> ratio, cpu_ratio;
  for (int b = 0; b < batches; ++b) {
    PlanResult again;
    plan.add(timed([&] { again = runPlan(model, cfg); }));
    if (again.samples != r.samples) std::printf("warning: the plan gave another number of samples\n");
    empty.add(perFile(files, writeEmpty));
    model_only.add(perFile(files, writeModelOnly));
    file.add(perFile(files, [&] { writePlanFile(job.out, model, job, r); }));
    streamed.add(perFile(files, writeStreamed));
    ratio.push_back(file.wall.back() / plan.wall.back());
    cpu_ratio.push_back(file.cpu.back() / plan.cpu.back());
  }
  std::filesystem::remove_all(work);

  std::printf("paper plan (models/examples/paper_plan.yaml): N = %d joints, %ld samples, %zu segments, "
              "plan file %ju bytes, written to %s\n",
              model.njoints, r.samples, r.segments.size(), static_cast<std::uintmax_t>(bytes), dir.c_str());
  std::printf("medians of %d interleaved batches (each file written %d times per batch):\n", batches, files);
  std::printf("                                                        wall ms   CPU ms (this thread)\n");
  auto row = [](const char* what, const Column& c) {
    std::printf("  %-52s %9.3f %9.3f\n", what, median(c.wall), median(c.cpu));
  };
  row("plan   runPlan (samples kept)", plan);
  row("empty  file with the root format attributes only", empty);
  row("model  file with root attributes and /model", model_only);
  row("file   the whole plan file (writePlanFile)", file);
  row("stream the same, samples streamed (PlanFileWriter)", streamed);
  std::printf("ratio file / plan (median of the per-batch ratios): wall %.3f, CPU %.3f\n", median(ratio),
              median(cpu_ratio));
  const double ms = median(file.wall);
  std::printf("plan file written in %.3f ms   goal <= 2 ms: %s\n", ms, ms <= 2.0 ? "met" : "NOT met");
  return 0;
}
