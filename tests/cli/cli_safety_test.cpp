// "Never lose a result, never hang on input", the command line's side, as a user meets it:
// - an output that is one of the inputs is refused (the same path, a symbolic link, a hard link),
//   with and without --force; an existing output is refused without --force, replaced with it;
// - SIGTERM and SIGINT at random moments of a long `rnsim plan` (and `rnsim simulate`) leave no
//   OUT.part-* file, and the process dies of the signal; SIGKILL may leave OUT.part-* files, but
//   the output path is always absent or a complete HDF5 file;
// - `rnsim --version` / `rnsim version`, "did you mean" for misspelt commands and options,
//   types and units in --help;
// - `rnsim simulate --config`, config paths relative to the config file's directory;
// - "--q0=" is an error of its own, `inspect --q` outside the limits warns.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sundials/sundials_config.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <tinyxml2.h>
#include <unistd.h>

#include <Eigen/Core>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

#include "experiments/io/h5.hpp"
#include "tests/support/cli_run.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/temp_dir.hpp"

extern char** environ;

namespace rnsim {
namespace {

// a resumed sweep's rate counts the cases it ran, not those it took from the journal: the JSON
// summary's cases_run and cases_per_second = cases_run / wall_seconds, and the complete file's
// root attributes the same
void expectRateOfTheCasesRun(const test::CliRun& run, const std::string& file, long from_journal, long cases) {
  const nlohmann::json j = nlohmann::json::parse(run.out);
  // the progress line (stderr is no terminal: a plain line, the last one final) counts them too
  const std::string ran = std::to_string(cases - from_journal);
  EXPECT_THAT(run.err, ::testing::HasSubstr("sweep: " + ran + "/" + ran + " cases, "));
  EXPECT_EQ(j.at("cases_from_journal").get<long>(), from_journal);
  EXPECT_EQ(j.at("cases_run").get<long>(), cases - from_journal);
  const double wall = j.at("wall_seconds").get<double>();
  ASSERT_GT(wall, 0.0);
  EXPECT_DOUBLE_EQ(j.at("cases_per_second").get<double>(), static_cast<double>(cases - from_journal) / wall);
  const rnsim::h5::File f = rnsim::h5::File::openReadOnly(file);
  EXPECT_EQ(f.readAttributeInt("cases_run"), cases - from_journal);
  EXPECT_EQ(f.readAttributeDouble("cases_per_second"), j.at("cases_per_second").get<double>());
  EXPECT_EQ(f.readAttributeDouble("wall_seconds"), wall);
}

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

std::string binary() { return test::rnsimBinary(); }

std::string tmpDir() {
  static const test::TempDir dir("rnsim-cli-safety-");
  return dir.path();
}

using CmdResult = test::CliRun;

// runs `rnsim ARGS` through the shell, in the directory cwd when given
CmdResult run(const std::string& args, const std::string& cwd = "") {
  return test::runRnsim(args, cwd.empty() ? "" : "cd '" + cwd + "' && ");
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

CmdResult expectRejected(const std::string& args, const std::string& message, const std::string& cwd = "") {
  const CmdResult r = run(args, cwd);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(message));
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  return r;
}

bool exists(const std::string& path) {
  struct stat st;
  return lstat(path.c_str(), &st) == 0;
}

std::string contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::vector<std::string> partFiles(const std::string& dir) {
  std::vector<std::string> parts;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".part-") != std::string::npos) parts.push_back(e.path().string());
  return parts;
}

const std::string kModel = test::sourcePath("models/paper_dual6dof.urdf");
const std::string kQ0 = "0,0.3,0.5,0.2,-0.3,0.4,0,0.3,0.5,0.2,-0.3,0.4";
const std::string kQf = "0,0.3,0.5,0.3,-0.2,0.5,0,0.3,0.5,0.3,-0.2,0.5";

std::string planArgs(const std::string& model, const std::string& out, const std::string& extra = "") {
  return "plan --model " + model + " --q0 " + kQ0 + " --qf " + kQf + " --tf 1 --max-segments 1 --out " + out +
         " " + extra;
}

// a short plan at path, for the simulate cases
std::string writePlan(const std::string& path) {
  const CmdResult r = run(planArgs(kModel, path, "--sample-dt 0.05"));
  EXPECT_EQ(r.status, 3) << r.err;
  return path;
}

// ---- 1. an output that is an input, an existing output ----

TEST(CliSafety, SimulateRefusesItsPlanAsTheOutputThroughAnyName) {
  const std::string dir = tmpDir() + "/same_plan";
  fs::create_directories(dir);
  const std::string plan = writePlan(dir + "/p.h5");
  const std::string before = contents(plan);
  fs::create_symlink("p.h5", dir + "/symlink.h5");
  fs::create_hard_link(plan, dir + "/hardlink.h5");
  fs::create_directories(dir + "/sub");
  struct Case {
    std::string plan, out;
  };
  const Case cases[] = {
      {plan, plan},                          // the same path
      {plan, dir + "/sub/../p.h5"},          // another spelling
      {plan, dir + "/symlink.h5"},           // the output a symbolic link to the plan
      {dir + "/symlink.h5", plan},           // the plan given through a symbolic link
      {plan, dir + "/hardlink.h5"},          // a hard link
  };
  for (const Case& c : cases)
    for (const char* force : {"", " --force"}) {
      SCOPED_TRACE(c.plan + " -> " + c.out + force);
      const CmdResult r = expectRejected("simulate --plan " + c.plan + " --out " + c.out + force,
                                         "--out: " + c.out + " is the same file as the input " + c.plan + " (--plan)");
      EXPECT_EQ(contents(plan), before);  // the plan is untouched
      EXPECT_TRUE(partFiles(dir).empty());
    }
  // the same command relative to the working directory
  expectRejected("simulate --plan p.h5 --out ./p.h5 --force", "is the same file as the input p.h5", dir);
  EXPECT_EQ(contents(plan), before);
  // another output is fine
  EXPECT_EQ(run("simulate --plan " + plan + " --out " + dir + "/sim.h5").status, 0);
}

TEST(CliSafety, PlanRefusesTheModelOrTheConfigFileAsTheOutput) {
  const std::string dir = tmpDir() + "/same_model";
  fs::create_directories(dir);
  const std::string model = dir + "/robot.urdf";
  fs::copy_file(kModel, model);
  const std::string model_text = contents(model);
  expectRejected(planArgs(model, model, "--force"), "--out: " + model + " is the same file as the input " + model + " (--model)");
  EXPECT_EQ(contents(model), model_text);
  // the config file, named as its own out: (relative to its directory)
  const std::string yaml = dir + "/run.yaml";
  std::ofstream(yaml) << "model: robot.urdf\nq0: [" << kQ0 << "]\nqf: [" << kQf << "]\ntf: 1\nmax_segments: 1\n"
                      << "out: run.yaml\nforce: true\n";
  const std::string yaml_text = contents(yaml);
  expectRejected("plan --config " + yaml, yaml + ": key 'out': " + yaml + " is the same file as the input " + yaml +
                                              " (--config)");
  EXPECT_EQ(contents(yaml), yaml_text);
  // the model through a hard link of the output
  fs::create_hard_link(model, dir + "/robot_link.h5");
  expectRejected(planArgs(model, dir + "/robot_link.h5", "--force"), "is the same file as the input " + model);
  EXPECT_EQ(contents(model), model_text);
  EXPECT_TRUE(partFiles(dir).empty());
}

TEST(CliSafety, ComposeRefusesItsCompositionFileAndTheUrdfFilesItNames) {
  const std::string dir = tmpDir() + "/same_compose";
  fs::create_directories(dir);
  fs::copy_file(test::sourcePath("models/examples/satellite_two_ur5.yaml"), dir + "/sat.yaml");
  fs::copy_file(test::sourcePath("models/examples/ur5_like.urdf"), dir + "/ur5_like.urdf");
  const std::string yaml_text = contents(dir + "/sat.yaml"), arm_text = contents(dir + "/ur5_like.urdf");
  expectRejected("compose " + dir + "/sat.yaml --out " + dir + "/sat.yaml --force",
                 "is the same file as the input " + dir + "/sat.yaml (the composition file)");
  expectRejected("compose " + dir + "/sat.yaml --out " + dir + "/ur5_like.urdf --force",
                 "is the same file as the input " + dir + "/ur5_like.urdf (a URDF named by the composition file");
  // plan with the composition as its model: its arm URDF is an input too
  expectRejected("plan --model " + dir + "/sat.yaml --q0 0,0,0,0,0,0,0,0,0,0,0,0 --qf 0,0,0,0,0,0,0,0,0,0,0,0.1 --out " +
                     dir + "/ur5_like.urdf --force",
                 "is the same file as the input " + dir + "/ur5_like.urdf (a URDF named by --model");
  EXPECT_EQ(contents(dir + "/sat.yaml"), yaml_text);
  EXPECT_EQ(contents(dir + "/ur5_like.urdf"), arm_text);
  EXPECT_TRUE(partFiles(dir).empty());
}

TEST(CliSafety, AnExistingOutputIsRefusedWithoutForceAndReplacedWithIt) {
  const std::string dir = tmpDir() + "/existing";
  fs::create_directories(dir);
  const std::string out = dir + "/plan.h5";
  ASSERT_EQ(run(planArgs(kModel, out)).status, 3);
  const std::string first = contents(out);
  // plan: refused, the file untouched; then replaced with --force (sampled every 0.1 s this time)
  expectRejected(planArgs(kModel, out, "--sample-dt 0.1"), "--out: " + out + " exists: pass --force to replace it");
  EXPECT_EQ(contents(out), first);
  ASSERT_EQ(run(planArgs(kModel, out, "--sample-dt 0.1 --force")).status, 3);
  EXPECT_EQ(h5::File::openReadOnly(out).openGroup("config").readAttributeDouble("sample_dt"), 0.1);
  // force in the config file, and the config's out named in the message
  const std::string yaml = dir + "/run.yaml";
  std::ofstream(yaml) << "model: " << kModel << "\nq0: [" << kQ0 << "]\nqf: [" << kQf
                      << "]\ntf: 3\nmax_segments: 1\nout: plan.h5\n";
  expectRejected("plan --config " + yaml, yaml + ": key 'out': " + out + " exists: pass --force");
  std::ofstream(yaml, std::ios::app) << "force: yes\n";
  ASSERT_EQ(run("plan --config " + yaml).status, 3);
  EXPECT_EQ(h5::File::openReadOnly(out).openGroup("config").readAttributeDouble("tf"), 3.0);
  expectRejected("plan --config " + yaml + " --force maybe", "maybe");  // a flag takes no value
  // simulate
  const std::string sim = dir + "/sim.h5";
  ASSERT_EQ(run("simulate --plan " + out + " --out " + sim).status, 0);
  const std::string sim_first = contents(sim);
  expectRejected("simulate --plan " + out + " --out " + sim + " --kp 10", "--out: " + sim + " exists: pass --force");
  EXPECT_EQ(contents(sim), sim_first);
  ASSERT_EQ(run("simulate --plan " + out + " --out " + sim + " --kp 10 --force").status, 0);
  EXPECT_EQ(h5::File::openReadOnly(sim).openGroup("config").readAttributeDouble("kp"), 10.0);
  // compose
  const std::string urdf = dir + "/robot.urdf";
  std::ofstream(urdf) << "not yet a robot\n";
  const std::string composed = test::sourcePath("models/examples/satellite_two_ur5.yaml");
  expectRejected("compose " + composed + " --out " + urdf, "--out: " + urdf + " exists: pass --force");
  EXPECT_EQ(contents(urdf), "not yet a robot\n");
  ASSERT_EQ(run("compose " + composed + " --out " + urdf + " --force").status, 0);
  EXPECT_THAT(contents(urdf), HasSubstr("<robot"));
  // a dangling symbolic link is something under that name too
  fs::create_symlink(dir + "/nowhere.h5", dir + "/dangling.h5");
  expectRejected(planArgs(kModel, dir + "/dangling.h5"), "dangling.h5 exists: pass --force");
  EXPECT_TRUE(partFiles(dir).empty());
}

// ---- 2. signals ----

// starts rnsim with args, stdout and stderr to /dev/null, the signals at their default action
pid_t spawnRnsim(const std::vector<std::string>& args) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t defaults, none;
  sigemptyset(&defaults);
  for (int s : {SIGTERM, SIGINT, SIGHUP}) sigaddset(&defaults, s);
  sigemptyset(&none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  const std::string bin = binary();
  std::vector<char*> argv = {const_cast<char*>(bin.c_str())};
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, bin.c_str(), &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  EXPECT_EQ(rc, 0) << std::strerror(rc);
  return pid;
}

using Clock = std::chrono::steady_clock;

// a complete result file: it opens, has its root summary (written last) and a time series
void expectComplete(const std::string& path) {
  try {
    h5::File f = h5::File::openReadOnly(path);
    EXPECT_TRUE(f.hasAttribute("goal_reached"));
    const std::vector<double> t = f.readDoubles("trajectory/time");
    EXPECT_GT(t.size(), 1u);
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << " is not a complete result file: " << e.what();
  }
}

struct KillCounts {
  int runs = 0;
  int killed = 0;           // died of the signal
  int killed_mid_write = 0;  // ... after its temporary file had been seen
  int finished = 0;         // exited before the signal came
  int leftovers = 0;        // runs that left OUT.part-* files (SIGKILL only)
};

// n runs of args writing out in dir, each sent sig at a random moment: half of them at a moment
// in [0, 1.1 full] after the start, half at a moment in [0, 0.9 full] after the temporary file
// appeared
void killAtRandomMoments(const std::vector<std::string>& args, const std::string& dir, const std::string& out,
                         int sig, int n, double full, std::mt19937& rng, KillCounts& counts) {
  for (int k = 0; k < n; ++k) {
    SCOPED_TRACE("signal " + std::to_string(sig) + ", run " + std::to_string(k));
    for (const std::string& p : partFiles(dir)) fs::remove(p);
    fs::remove(out);
    const bool after_part = k % 2 == 1;
    const double delay = std::uniform_real_distribution<double>(0.0, after_part ? 0.9 * full : 1.1 * full)(rng);
    const pid_t pid = spawnRnsim(args);
    ASSERT_GT(pid, 0);
    int status = 0;
    bool reaped = false, saw_part = false;
    if (after_part) {
      const auto deadline = Clock::now() + std::chrono::seconds(10);
      while (!(saw_part = !partFiles(dir).empty()) && Clock::now() < deadline) {
        if (waitpid(pid, &status, WNOHANG) == pid) {
          reaped = true;
          break;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
    }
    if (!reaped) {
      std::this_thread::sleep_for(std::chrono::duration<double>(delay));
      kill(pid, sig);
      ASSERT_EQ(waitpid(pid, &status, 0), pid);
    }
    ++counts.runs;
    if (WIFSIGNALED(status)) {
      EXPECT_EQ(WTERMSIG(status), sig);  // the exit status says: killed by that signal
      ++counts.killed;
      if (saw_part) ++counts.killed_mid_write;
    } else {
      ASSERT_TRUE(WIFEXITED(status));
      EXPECT_TRUE(WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 3) << WEXITSTATUS(status);
      EXPECT_TRUE(exists(out));
      ++counts.finished;
    }
    // never a partial file under the final name
    if (exists(out)) expectComplete(out);
    const std::vector<std::string> parts = partFiles(dir);
    if (sig == SIGKILL)
      counts.leftovers += parts.empty() ? 0 : 1;
    else
      EXPECT_TRUE(parts.empty()) << parts.front();
  }
}

// the time of a whole run, the shortest of three (the first is slower: cold caches), and a check
// that it completes
double timeOneRun(const std::vector<std::string>& args, const std::string& out) {
  double shortest = 1e9;
  for (int k = 0; k < 3; ++k) {
    const auto t0 = Clock::now();
    const pid_t pid = spawnRnsim(args);
    int status = 0;
    EXPECT_EQ(waitpid(pid, &status, 0), pid);
    shortest = std::min(shortest, std::chrono::duration<double>(Clock::now() - t0).count());
    EXPECT_TRUE(WIFEXITED(status) && (WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 3));
    expectComplete(out);
  }
  return shortest;
}

// a long plan (20 segments of 400 s sampled every 0.05 s, about a second here) killed 20 times
// with SIGTERM, 4 with SIGINT and 20 with SIGKILL at random moments, seeded
TEST(CliSafety, SignalsAtRandomMomentsNeverLeaveAPartialPlan) {
  const std::string dir = tmpDir() + "/signals_plan";
  fs::create_directories(dir);
  const std::string out = dir + "/long.h5";
  const std::vector<std::string> args = {"plan", "--model", kModel, "--q0", kQ0, "--qf", kQf,
                                         "--max-segments", "20", "--tf", "400", "--sample-dt", "0.05",
                                         "--out", out, "--force"};
  const double full = timeOneRun(args, out);
  std::mt19937 rng(20240611);
  KillCounts term, intr, killed;
  killAtRandomMoments(args, dir, out, SIGTERM, 20, full, rng, term);
  killAtRandomMoments(args, dir, out, SIGINT, 4, full, rng, intr);
  killAtRandomMoments(args, dir, out, SIGKILL, 20, full, rng, killed);
  // the moments did fall while the file was being written: SIGTERM found a temporary file to
  // remove, and SIGKILL (which cannot be caught) left some behind
  std::printf("plan, %.2f s a run: SIGTERM %d killed (%d while writing), %d finished; SIGINT %d (%d), %d; "
              "SIGKILL %d killed, %d finished, %d left OUT.part-*\n",
              full, term.killed, term.killed_mid_write, term.finished, intr.killed, intr.killed_mid_write,
              intr.finished, killed.killed, killed.finished, killed.leftovers);
  EXPECT_GE(term.killed_mid_write, 5) << term.killed << " killed, " << term.finished << " finished";
  EXPECT_GE(intr.killed_mid_write, 1);
  EXPECT_GE(killed.leftovers, 3) << killed.killed << " killed, " << killed.finished << " finished";
  for (const std::string& p : partFiles(dir)) fs::remove(p);
}

// the same for simulate, 10 times each (a run is shorter, so is the budget)
TEST(CliSafety, SignalsAtRandomMomentsNeverLeaveAPartialSimulation) {
  const std::string dir = tmpDir() + "/signals_sim";
  fs::create_directories(dir);
  const std::string plan = tmpDir() + "/signals_sim_plan.h5";
  ASSERT_EQ(run("plan --model " + kModel + " --q0 " + kQ0 + " --qf " + kQf +
                " --max-segments 1 --tf 100 --sample-dt 0.05 --out " + plan)
                .status,
            3);
  const std::string out = dir + "/sim.h5";
  const std::vector<std::string> args = {"simulate", "--plan", plan, "--out", out, "--force"};
  const double full = timeOneRun(args, out);
  std::mt19937 rng(7);
  KillCounts term, killed;
  killAtRandomMoments(args, dir, out, SIGTERM, 10, full, rng, term);
  killAtRandomMoments(args, dir, out, SIGKILL, 10, full, rng, killed);
  std::printf("simulate, %.2f s a run: SIGTERM %d killed (%d while writing), %d finished; SIGKILL %d killed, "
              "%d finished, %d left OUT.part-*\n",
              full, term.killed, term.killed_mid_write, term.finished, killed.killed, killed.finished, killed.leftovers);
  EXPECT_GE(term.killed_mid_write, 2) << term.killed << " killed, " << term.finished << " finished";
  EXPECT_GE(killed.leftovers, 1) << killed.killed << " killed, " << killed.finished << " finished";
  for (const std::string& p : partFiles(dir)) fs::remove(p);
}

// ---- 3. version, suggestions ----

TEST(CliSafety, VersionNamesTheRevisionAndTheLibraries) {
  const CmdResult a = run("--version"), b = run("version");
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_TRUE(a.err.empty()) << a.err;
  // the version and revision the binary writes into its files
  const std::string plan = writePlan(tmpDir() + "/version_plan.h5");
  h5::File f = h5::File::openReadOnly(plan);
  std::istringstream is(a.out);
  std::string line;
  std::getline(is, line);
  EXPECT_EQ(line, "rnsim " + f.readAttributeString("software_version") + " (git " +
                      f.readAttributeString("git_revision") + ")");
  // the libraries, from the version macros this test sees
  std::ostringstream expected;
  expected << "SUNDIALS " << SUNDIALS_VERSION << "\n"
           << "HDF5 " << H5_VERS_MAJOR << "." << H5_VERS_MINOR << "." << H5_VERS_RELEASE << "\n"
           << "Eigen " << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "." << EIGEN_MINOR_VERSION << "\n"
           << "tinyxml2 " << TINYXML2_MAJOR_VERSION << "." << TINYXML2_MINOR_VERSION << "."
           << TINYXML2_PATCH_VERSION << "\n";
  std::string rest(std::istreambuf_iterator<char>(is), {});
  EXPECT_EQ(rest.substr(0, expected.str().size()), expected.str());
  EXPECT_TRUE(std::regex_match(rest.substr(expected.str().size()), std::regex("yaml-cpp [0-9]+\\.[0-9]+\\.[0-9]+\n")))
      << rest;
}

TEST(CliSafety, UnknownCommandsAndOptionsGetTheClosestName) {
  const std::string plan = "plan --model " + kModel + " --q0 " + kQ0 + " --qf " + kQf + " --out " + tmpDir() + "/x.h5";
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {plan + " --max-segment 3", "rnsim: error: --max-segment: unknown option of rnsim plan; did you mean '--max-segments'?"},
      {plan + " --smaple-dt=0.1", "rnsim: error: --smaple-dt: unknown option of rnsim plan; did you mean '--sample-dt'?"},
      {plan + " --qo 1", "rnsim: error: --qo: unknown option of rnsim plan; did you mean '--q0'?"},
      {"simulate --plan p.h5 --out s.h5 --kpp 3", "rnsim: error: --kpp: unknown option of rnsim simulate; did you mean '--kp'?"},
      {"inspect --model " + kModel + " --jsn", "rnsim: error: --jsn: unknown option of rnsim inspect; did you mean '--json'?"},
      {"compose x.yaml --out y.urdf --froce", "rnsim: error: --froce: unknown option of rnsim compose; did you mean '--force'?"},
      {"plna --model " + kModel, "rnsim: error: plna: unknown command; did you mean 'plan'?"},
      {"simulat --plan p.h5", "rnsim: error: simulat: unknown command; did you mean 'simulate'?"},
      {"--verison", "rnsim: error: --verison: unknown option of rnsim; did you mean '--version'?"},
      // nothing close: named, no guess
      {plan + " --frobnicate 3", "rnsim: error: --frobnicate: unknown option of rnsim plan"},
      {"launch", "rnsim: error: launch: unknown command; the commands are inspect, plan, simulate, compose, sweep, version"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const CmdResult r = expectRejected(c.args, c.message);
    if (c.message.find("did you mean") == std::string::npos) {
      EXPECT_THAT(r.err, Not(HasSubstr("did you mean")));
    }
  }
  EXPECT_FALSE(exists(tmpDir() + "/x.h5"));
}

// ---- 4. --help shows each option's type and unit ----

TEST(CliSafety, HelpShowsTypesAndUnits) {
  const CmdResult p = run("plan --help"), s = run("simulate --help"), i = run("inspect --help");
  ASSERT_EQ(p.status, 0);
  ASSERT_EQ(s.status, 0);
  ASSERT_EQ(i.status, 0);
  auto shows = [](const std::string& help, const std::string& option, const std::string& type) {
    EXPECT_TRUE(std::regex_search(help, std::regex("\n  " + option + " " + type + "  ")))
        << option << " " << type << " not in\n" << help;
  };
  shows(p.out, "--tf", "NUMBER\\|auto s");
  shows(p.out, "--sample-dt", "NUMBER s");
  shows(p.out, "--max-segments", "INT");
  shows(p.out, "--q0", "LIST rad\\|m");
  shows(p.out, "--base-position", "LIST m");
  shows(p.out, "--rns", "CHOICE");
  shows(p.out, "--model", "PATH");
  shows(s.out, "--kp", "NUMBER N m/rad");
  shows(s.out, "--kd", "NUMBER N m s/rad");
  shows(s.out, "--q0-offset", "LIST rad\\|m");
  shows(s.out, "--config", "PATH");
  shows(s.out, "--force", "");
  // and docs/cli.md's type column (generated from the same rows)
  const std::string md = run("help-options --markdown").out;
  EXPECT_THAT(md, HasSubstr("| `--sample-dt` | number (s) |"));
  EXPECT_THAT(md, HasSubstr("| `--kp` | number (N m/rad) |"));
  EXPECT_THAT(md, HasSubstr("| `--max-segments` | integer |"));
  EXPECT_THAT(md, HasSubstr("| `--q0` | list (rad\\|m) |"));  // the '|' escaped in the table
}

// ---- 5, 6. simulate --config; config paths relative to the config file ----

TEST(CliSafety, SimulateTakesAConfigFileWithPathsRelativeToIt) {
  const std::string dir = tmpDir() + "/sim_config";
  fs::create_directories(dir + "/elsewhere");
  writePlan(dir + "/p.h5");
  const std::string yaml = dir + "/sim.yaml";
  std::ofstream(yaml) << "plan: p.h5\nout: s.h5\nkp: 100\nkd: 20\nintegrator: bdf\nfeedforward: true\n";
  // run from another directory: plan and out are found next to the config file
  const CmdResult r = run("simulate --config " + yaml + " --kd 30", dir + "/elsewhere");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["out"], dir + "/s.h5");
  {
    h5::File f = h5::File::openReadOnly(dir + "/s.h5");
    h5::Group g = f.openGroup("config");
    EXPECT_EQ(g.readAttributeDouble("kp"), 100.0);  // the file's
    EXPECT_EQ(g.readAttributeDouble("kd"), 30.0);   // the command line wins
    EXPECT_EQ(g.readAttributeString("integrator"), "bdf");
  }
  EXPECT_FALSE(exists(dir + "/elsewhere/s.h5"));
  // the command line's --out is relative to the working directory
  ASSERT_EQ(run("simulate --config " + yaml + " --out here.h5", dir + "/elsewhere").status, 0);
  EXPECT_TRUE(exists(dir + "/elsewhere/here.h5"));
  // bad keys and values name the file; a missing plan names the key and the path
  const std::string bad = dir + "/bad.yaml";
  std::ofstream(bad) << "plan: p.h5\nout: s2.h5\nkpp: 3\n";
  expectRejected("simulate --config " + bad, bad + ": unknown key 'kpp'");
  std::ofstream(bad) << "plan: p.h5\nout: s2.h5\nkp: -1\n";
  expectRejected("simulate --config " + bad, bad + ": key 'kp': must be a finite number >= 0");
  std::ofstream(bad) << "plan: missing.h5\nout: s2.h5\n";
  expectRejected("simulate --config " + bad, bad + ": key 'plan': " + dir + "/missing.h5: cannot open the plan file");
  std::ofstream(bad) << "out: s2.h5\n";
  expectRejected("simulate --config " + bad, "--plan: required (or 'plan' in the config file)");
  EXPECT_FALSE(exists(dir + "/s2.h5"));
}

TEST(CliSafety, PlanConfigPathsAreRelativeToTheConfigFile) {
  // the shipped example, from another working directory
  const std::string dir = tmpDir() + "/plan_config";
  fs::create_directories(dir + "/cfg");
  const CmdResult r = run("plan --config " + test::sourcePath("models/examples/paper_plan.yaml") +
                              " --out x.h5 --max-segments 1 --tf 1",
                          dir);
  ASSERT_EQ(r.status, 3) << r.err;
  EXPECT_TRUE(exists(dir + "/x.h5"));  // --out on the command line: the working directory
  // model: and out: in a config file: its directory
  fs::copy_file(kModel, dir + "/cfg/robot.urdf");
  const std::string yaml = dir + "/cfg/run.yaml";
  std::ofstream(yaml) << "model: robot.urdf\nq0: [" << kQ0 << "]\nqf: [" << kQf
                      << "]\ntf: 1\nmax_segments: 1\nout: result.h5\n";
  ASSERT_EQ(run("plan --config cfg/run.yaml", dir).status, 3);
  EXPECT_TRUE(exists(dir + "/cfg/result.h5"));
  EXPECT_FALSE(exists(dir + "/result.h5"));
  {
    // the recorded YAML names absolute paths, so that it reruns from anywhere
    h5::File f = h5::File::openReadOnly(dir + "/cfg/result.h5");
    const std::string recorded = f.openGroup("config").readAttributeString("yaml");
    EXPECT_THAT(recorded, HasSubstr("model: " + dir + "/cfg/robot.urdf\n"));
    EXPECT_THAT(recorded, HasSubstr("out: " + dir + "/cfg/result.h5\n"));
  }
  // a missing model names the config file and the key
  std::ofstream(yaml) << "model: nosuch.urdf\nq0: [" << kQ0 << "]\nqf: [" << kQf << "]\nout: never.h5\n";
  expectRejected("plan --config cfg/run.yaml", "cfg/run.yaml: key 'model': cfg/nosuch.urdf: cannot open the model file",
                 dir);
  expectRejected(planArgs(dir + "/nosuch.urdf", dir + "/never.h5"),
                 "--model: " + dir + "/nosuch.urdf: cannot open the model file");
  EXPECT_FALSE(exists(dir + "/cfg/never.h5"));
  EXPECT_FALSE(exists(dir + "/never.h5"));
}

// ---- 7. empty values; inspect outside the limits ----

TEST(CliSafety, AnEmptyValueIsItsOwnError) {
  const std::string out = tmpDir() + "/empty.h5";
  const std::string tail = " --out " + out;
  expectRejected("plan --model " + kModel + " --q0= --qf " + kQf + tail, "--q0: empty value");
  expectRejected("plan --model " + kModel + " --q0 " + kQ0 + " --qf=" + tail, "--qf: empty value");
  expectRejected("plan --model " + kModel + " --q0 '' --qf " + kQf + tail, "--q0: empty value");
  expectRejected("plan --model " + kModel + " --q0 " + kQ0 + " --qf " + kQf + " --tf=" + tail, "--tf: empty value");
  expectRejected("inspect --model " + kModel + " --q=", "--q: empty value");
  expectRejected("simulate --plan p.h5 --out= --kp 1", "--out: empty value");
  EXPECT_FALSE(exists(out));
}

TEST(CliSafety, InspectWarnsAboutAPoseOutsideTheLimitsAndEvaluatesIt) {
  const CmdResult j = run("inspect --model " + kModel + " --json");
  ASSERT_EQ(j.status, 0) << j.err;
  const auto limits = nlohmann::json::parse(j.out)["joint_limits"];
  const double lower = limits[1]["lower"], upper = limits[1]["upper"];
  const std::string q = "0," + std::to_string(upper + 0.5) + ",0,0,0,0,0,0,0,0,0,0";
  const CmdResult r = run("inspect --model " + kModel + " --json --q " + q);
  ASSERT_EQ(r.status, 0) << r.err;
  std::ostringstream lim;
  lim << "[" << lower << ", " << upper << "] rad";
  EXPECT_THAT(r.err, HasSubstr("warning: --q: joint 'arm_a_joint2' = "));
  EXPECT_THAT(r.err, HasSubstr("is outside its limits " + lim.str()));
  EXPECT_EQ(lines(r.err), 1) << r.err;  // one joint outside: one line
  EXPECT_NEAR(nlohmann::json::parse(r.out)["q"][1].get<double>(), upper + 0.5, 1e-6);  // evaluated
  // within the limits: no warning; plan refuses the same pose
  EXPECT_TRUE(run("inspect --model " + kModel + " --json").err.empty());
  expectRejected("plan --model " + kModel + " --q0 " + q + " --qf " + kQf + " --out " + tmpDir() + "/lim.h5",
                 "q0: joint 'arm_a_joint2' = ");
}

// a 500-case sweep killed with SIGKILL at least 20 times at random moments, resumed each time by
// the same command: between kills the results file is absent or a whole file whose rows equal
// those of an uninterrupted run; at the end every case is there once and equal to that run
// (wall_seconds and worker aside), and the journal is gone. A journal of another sweep is refused.
TEST(CliSafety, ASweepKilledTwentyTimesResumesToTheUninterruptedTable) {
  const std::string dir = tmpDir() + "/sweep_resume";
  fs::create_directories(dir);
  const std::string sweep = dir + "/sweep.yaml";
  auto writeSweep = [&](int count) {
    std::ofstream(sweep) << "base:\n  model: " << kModel << "\n  q0: [" << kQ0 << "]\n  tf: 2\n"
                         << "vary:\n  max_segments: [1, 3]\n  qf: {uniform: {around: q0, half_width: 0.5}}\n"
                         << "count: " << count << "\n";
  };
  writeSweep(250);
  const std::string ref = dir + "/ref.h5", out = dir + "/out.h5";
  auto sweepArgs = [&](const std::string& o) {
    return std::vector<std::string>{"sweep", sweep, "--out", o, "--threads", "2", "--snapshot-seconds", "0.05"};
  };
  auto runToEnd = [&](const std::vector<std::string>& args) {
    const pid_t pid = spawnRnsim(args);
    int status = 0;
    EXPECT_EQ(waitpid(pid, &status, 0), pid);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(runToEnd(sweepArgs(ref)), 0);
  // the kills fall within the time of a whole run here (start-up included), so that on a slow or
  // loaded machine they still meet the cases and the snapshots
  const double full_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const char* const columns[] = {"case", "exit_code", "goal_reached", "goal_error", "segments",
                                 "max_attitude_deviation", "max_base_displacement", "max_angular_momentum",
                                 "rhs_evaluations", "max_segments", "qf"};
  std::map<std::string, std::vector<double>> want;
  {
    const h5::File f = h5::File::openReadOnly(ref);
    for (const char* c : columns) want[c] = f.openGroup("cases").readDoubles(c);
    EXPECT_EQ(f.openGroup("cases").readDoubles("case").size(), 500u);
  }
  // the rows a file holds equal the reference's rows of the same cases
  auto expectRowsOfReference = [&](const std::string& path) -> std::size_t {
    const h5::File f = h5::File::openReadOnly(path);
    const h5::Group g = f.openGroup("cases");
    const std::vector<double> cases = g.readDoubles("case");
    for (const char* c : columns) {
      const std::vector<double> got = g.readDoubles(c);
      const std::size_t width = got.size() / std::max<std::size_t>(cases.size(), 1);
      if (got.size() != cases.size() * width) {
        ADD_FAILURE() << c << ": " << got.size() << " values for " << cases.size() << " cases";
        return 0;
      }
      for (std::size_t r = 0; r < cases.size(); ++r)
        for (std::size_t k = 0; k < width; ++k)
          if (got[r * width + k] != want[c][static_cast<std::size_t>(cases[r]) * width + k]) {
            ADD_FAILURE() << path << ": " << c << " of case " << cases[r] << " differs from the uninterrupted run";
            return 0;
          }
    }
    return cases.size();
  };
  std::mt19937 rng(20261217);
  int kills = 0, attempts = 0;
  std::size_t snapshots_seen = 0;
  while ((kills < 20 || snapshots_seen == 0) && attempts < 120) {
    ++attempts;
    const pid_t pid = spawnRnsim(sweepArgs(out));
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(
        std::uniform_real_distribution<double>(0.02, 0.6)(rng) * full_ms));
    kill(pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    if (WIFSIGNALED(status)) ++kills;
    if (WIFEXITED(status)) {  // it finished first: start again from nothing
      ASSERT_EQ(WEXITSTATUS(status), 0);
      fs::remove(out);
      continue;
    }
    if (exists(out)) {
      const std::size_t rows = expectRowsOfReference(out);
      if (h5::File::openReadOnly(out).readAttributeBool("complete")) {
        // killed after its final file was written (before it removed the journal and exited):
        // every case is there; start again from nothing
        EXPECT_EQ(rows, 500u);
        fs::remove(out);
        fs::remove(out + ".journal");
        continue;
      }
      snapshots_seen += rows > 0 ? 1 : 0;
    }
  }
  EXPECT_GE(kills, 20);
  EXPECT_GT(snapshots_seen, 0u) << "no kill fell after a snapshot";
  // the last run continues where the others stopped: it takes their cases from the journal
  {
    std::ifstream j(out + ".journal");
    const std::string text((std::istreambuf_iterator<char>(j)), {});
    const long lines = static_cast<long>(std::count(text.begin(), text.end(), '\n'));
    ASSERT_GT(lines, 1) << "the journal holds no case";
    std::string args;
    for (const std::string& a : sweepArgs(out)) args += " " + a;
    const CmdResult last = run(args);
    EXPECT_EQ(last.status, 0) << last.err;
    EXPECT_THAT(last.out, HasSubstr("\"cases_from_journal\":" + std::to_string(lines - 1) + ","));  // header aside
    expectRateOfTheCasesRun(last, out, lines - 1, 500);
  }
  EXPECT_EQ(expectRowsOfReference(out), 500u);
  EXPECT_TRUE(h5::File::openReadOnly(out).readAttributeBool("complete"));
  EXPECT_FALSE(exists(out + ".journal"));
  for (const std::string& p : partFiles(dir)) fs::remove(p);
  // a journal left by another sweep definition (here: the same file with another count) is
  // refused, not mixed in; so is a file that is no journal; --force starts again
  const std::string other = dir + "/other.h5";
  writeSweep(251);
  std::ofstream(other + ".journal") << "rnsim.sweep.journal 2 0123456789abcdef cases 500\n";  // another sweep's
  auto refusal = [&](const std::string& message) {
    const CmdResult r = run("sweep " + sweep + " --out " + other);
    EXPECT_EQ(r.status, 2);
    EXPECT_THAT(r.err, HasSubstr(message));
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_FALSE(exists(other));
  };
  refusal("other.h5.journal: the journal of another sweep (its file, model or number of cases differ)");
  std::ofstream(other + ".journal") << "hello\n";
  refusal("other.h5.journal: not an rnsim sweep journal");
  // a journal of the format before the summary columns (its rows lack them): refused, not rerun in silence
  std::ofstream(other + ".journal") << "rnsim.sweep.journal 1 0123456789abcdef cases 500\n";
  refusal("other.h5.journal: the journal of an older rnsim (journal format 1");
  std::vector<std::string> forced = sweepArgs(other);
  forced.push_back("--force");
  EXPECT_EQ(runToEnd(forced), 0);
  EXPECT_FALSE(exists(other + ".journal"));
}

// Ctrl-C (SIGINT, as a terminal sends it) or SIGTERM (a batch system's) stops a sweep cleanly: no
// case starts any more, the running ones finish, and before the process ends of the signal the
// results file holds every case the journal holds (complete = false); the same command resumes
// and ends with the uninterrupted run's table. With --keep-trajectories the cases' plans survive
// the stop too.
TEST(CliSafety, CtrlCStopsASweepWithEveryFinishedCaseInTheFile) {
  const std::string dir = tmpDir() + "/sweep_sigint";
  fs::create_directories(dir);
  const std::string sweep = dir + "/sweep.yaml";
  std::ofstream(sweep) << "base:\n  model: " << kModel << "\n  q0: [" << kQ0 << "]\n  tf: 2\n"
                       << "vary:\n  max_segments: [1, 3]\n  qf: {uniform: {around: q0, half_width: 0.5}}\n"
                       << "count: 400\n";
  const std::string ref = dir + "/ref.h5";
  ASSERT_EQ(run("sweep " + sweep + " --out " + ref + " --threads 2").status, 0);
  const std::vector<double> want = h5::File::openReadOnly(ref).openGroup("cases").readDoubles("goal_error");
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig);
    const std::string out = dir + "/out" + std::to_string(sig) + ".h5";
    const pid_t pid = spawnRnsim({"sweep", sweep, "--out", out, "--threads", "2", "--keep-trajectories"});
    // the signal once some cases are in the journal (and long before the 10 s snapshot)
    for (int k = 0; k < 2000; ++k) {
      std::ifstream j(out + ".journal");
      const std::string text((std::istreambuf_iterator<char>(j)), {});
      if (std::count(text.begin(), text.end(), '\n') > 10) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    kill(pid, sig);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    if (WIFEXITED(status)) {  // it finished before the signal came (a very fast machine)
      EXPECT_EQ(WEXITSTATUS(status), 0);
      continue;
    }
    ASSERT_TRUE(WIFSIGNALED(status));
    EXPECT_EQ(WTERMSIG(status), sig);  // ends as the signal's default would, for the shell
    ASSERT_TRUE(exists(out)) << "no results file after the signal";
    std::ifstream j(out + ".journal");
    const std::string text((std::istreambuf_iterator<char>(j)), {});
    const long journalled = static_cast<long>(std::count(text.begin(), text.end(), '\n')) - 1;
    {
      const h5::File f = h5::File::openReadOnly(out);
      EXPECT_FALSE(f.readAttributeBool("complete"));
      const std::vector<double> cases = f.openGroup("cases").readDoubles("case");
      const std::vector<double> got = f.openGroup("cases").readDoubles("goal_error");
      EXPECT_EQ(static_cast<long>(cases.size()), journalled);  // every finished case is in the file
      EXPECT_LT(cases.size(), 800u);
      for (std::size_t r = 0; r < cases.size(); ++r) EXPECT_EQ(got[r], want[static_cast<std::size_t>(cases[r])]);
    }
    const CmdResult again = run("sweep " + sweep + " --out " + out + " --threads 2 --keep-trajectories");
    ASSERT_EQ(again.status, 0) << again.err;
    EXPECT_THAT(again.out, HasSubstr("\"cases_from_journal\":" + std::to_string(journalled) + ","));
    expectRateOfTheCasesRun(again, out, journalled, 800);
    const h5::File f = h5::File::openReadOnly(out);
    EXPECT_TRUE(f.readAttributeBool("complete"));
    EXPECT_EQ(f.openGroup("cases").readDoubles("goal_error"), want);
    EXPECT_EQ(f.openGroup("trajectories").childNames().size(), 800u);
    EXPECT_FALSE(exists(out + ".journal"));
    EXPECT_FALSE(exists(out + ".trajectories"));
  }
  EXPECT_TRUE(partFiles(dir).empty());
}

}  // namespace
}  // namespace rnsim
