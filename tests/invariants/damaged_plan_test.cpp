// `rnsim simulate` given a damaged or hand-edited plan file: a table of damaged copies of a real
// plan (a dataset deleted, a shape changed, NaN or Inf written, a zero quaternion, a simulation
// file given as the plan, a plan of 0 segments, a dataset whose header claims more than the file
// holds), each refused with exit status 2 and one line naming the dataset or attribute, nothing
// written; and a seeded mutation test: 200 copies of the plan, each with values replaced (NaN,
// Inf, 0, signs, huge and tiny numbers, single bit flips, strings) or a dataset or attribute
// deleted or cut short, none of which may make simulate exit 1 or crash (0, 2 or 3 only), and
// whose output files never hold a NaN. Also: a fixed-step simulation too long for its step, and a
// hand-made path of no duration, refused before they start. Also copies damaged byte by byte
// (below the HDF5 API), which must not crash or hang simulate. The copies are edited with HDF5's C
// API: rnsim's own layer never edits a file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "engine/error.hpp"
#include "planning/simulation.hpp"
#include "tests/support/cli_run.hpp"
#include "tests/support/fixture.hpp"
#include "tests/support/temp_dir.hpp"

namespace rnsim {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

using CmdResult = test::CliRun;

const test::TempDir& tmp() {
  static const test::TempDir dir("rnsim-damaged-");
  return dir;
}

// timeout_s > 0: under timeout(1), which kills a run that takes longer (the shell then reports
// 128 + the signal)
CmdResult run(const std::string& args, int timeout_s = 0) {
  return test::runRnsim(args, timeout_s > 0 ? "timeout -s KILL " + std::to_string(timeout_s) + " " : "");
}

bool exists(const std::string& path) { return std::filesystem::exists(path); }

const std::string kQ0 = "0,0.3,0.5,0.2,-0.3,0.4,0,0.3,0.5,0.2,-0.3,0.4";
const std::string kQf = "0,0.3,0.5,0.3,-0.2,0.5,0,0.3,0.5,0.3,-0.2,0.5";

// one real plan of two segments on the paper's model, written once per test process
const std::string& planFile() {
  static const std::string path = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // failures are checked, not printed
    const std::string p = tmp().file("plan.h5");
    const CmdResult r = run("plan --model " + test::sourcePath("models/paper_dual6dof.urdf") + " --q0 " + kQ0 +
                            " --qf " + kQf + " --tf 2 --max-segments 2 --sample-dt 0.1 --out " + p);
    EXPECT_EQ(r.status, 3) << r.err;  // stalls or ends at max_segments: not reached, file written
    return p;
  }();
  return path;
}

// ---- editing a copy with HDF5's C API ----

class Editor {
 public:
  explicit Editor(const std::string& path) : f_(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)) {
    EXPECT_GE(f_, 0) << path;
  }
  ~Editor() {
    if (f_ >= 0) H5Fclose(f_);
  }
  Editor(const Editor&) = delete;
  Editor& operator=(const Editor&) = delete;
  hid_t id() const { return f_; }

  void remove(const std::string& link) { EXPECT_GE(H5Ldelete(f_, link.c_str(), H5P_DEFAULT), 0) << link; }
  void removeAttribute(const std::string& object, const std::string& name) {
    EXPECT_GE(H5Adelete_by_name(f_, object.c_str(), name.c_str(), H5P_DEFAULT), 0) << object << " " << name;
  }
  // the numbers of a dataset, converted to double
  std::vector<double> read(const std::string& dataset) {
    const hid_t d = H5Dopen2(f_, dataset.c_str(), H5P_DEFAULT);
    const hid_t s = H5Dget_space(d);
    std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s)));
    if (!v.empty()) {
      EXPECT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
    }
    H5Sclose(s);
    H5Dclose(d);
    return v;
  }
  std::vector<hsize_t> dims(const std::string& dataset) {
    const hid_t d = H5Dopen2(f_, dataset.c_str(), H5P_DEFAULT);
    const hid_t s = H5Dget_space(d);
    std::vector<hsize_t> out(static_cast<std::size_t>(H5Sget_simple_extent_ndims(s)));
    if (!out.empty()) H5Sget_simple_extent_dims(s, out.data(), nullptr);
    H5Sclose(s);
    H5Dclose(d);
    return out;
  }
  // writes back numbers of the same count (converted to the dataset's own type); false when
  // HDF5 refuses the conversion
  bool write(const std::string& dataset, const std::vector<double>& v) {
    const hid_t d = H5Dopen2(f_, dataset.c_str(), H5P_DEFAULT);
    const bool ok = H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0;
    H5Dclose(d);
    H5Eclear2(H5E_DEFAULT);
    return ok;
  }
  void set(const std::string& dataset, std::size_t index, double value) {
    std::vector<double> v = read(dataset);
    ASSERT_LT(index, v.size()) << dataset;
    v[index] = value;
    EXPECT_TRUE(write(dataset, v)) << dataset;
  }
  // replaces a dataset by a float64 one of another shape and these values (no attributes)
  void replace(const std::string& dataset, const std::vector<hsize_t>& shape, const std::vector<double>& v) {
    remove(dataset);
    const hid_t s = shape.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr);
    const hid_t d = H5Dcreate2(f_, dataset.c_str(), H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(d, 0) << dataset;
    if (!v.empty()) {
      EXPECT_GE(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
    }
    H5Dclose(d);
    H5Sclose(s);
  }
  // replaces a dataset by a chunked one whose shape claims n elements, none written
  void replaceByUnwritten(const std::string& dataset, hsize_t n) {
    remove(dataset);
    const hsize_t maxdim = H5S_UNLIMITED, chunk = 4096;
    const hid_t s = H5Screate_simple(1, &n, &maxdim);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, 1, &chunk);
    const hid_t d = H5Dcreate2(f_, dataset.c_str(), H5T_IEEE_F64LE, s, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    EXPECT_GE(d, 0);
    H5Dclose(d);
    H5Pclose(dcpl);
    H5Sclose(s);
  }
  // replaces a dataset by a 1-D string dataset
  void replaceByStrings(const std::string& dataset, const std::vector<std::string>& strings) {
    remove(dataset);
    writeStrings(dataset, strings, false);
  }
  // replaces (or adds) an int64 scalar attribute
  void setIntegerAttribute(const std::string& object, const std::string& name, long long v) {
    deleteAttributeIfAny(object, name);
    const hid_t s = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate_by_name(f_, object.c_str(), name.c_str(), H5T_STD_I64LE, s, H5P_DEFAULT, H5P_DEFAULT,
                                      H5P_DEFAULT);
    EXPECT_GE(a, 0) << object << " " << name;
    EXPECT_GE(H5Awrite(a, H5T_NATIVE_LLONG, &v), 0);
    H5Aclose(a);
    H5Sclose(s);
  }
  // replaces (or adds) an attribute: a float64 scalar, a list, or a string
  void setAttribute(const std::string& object, const std::string& name, double v) {
    setNumbersAttribute(object, name, {v}, true);
  }
  void setAttribute(const std::string& object, const std::string& name, const std::vector<double>& v) {
    setNumbersAttribute(object, name, v, false);
  }
  void setAttribute(const std::string& object, const std::string& name, const std::string& text) {
    deleteAttributeIfAny(object, name);
    const hid_t t = stringType();
    const hid_t s = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate_by_name(f_, object.c_str(), name.c_str(), t, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(a, 0) << object << " " << name;
    const char* p = text.c_str();
    EXPECT_GE(H5Awrite(a, t, &p), 0);
    H5Aclose(a);
    H5Sclose(s);
    H5Tclose(t);
  }
  // the strings of a dataset; writes them back
  std::vector<std::string> readStrings(const std::string& dataset) {
    const hid_t d = H5Dopen2(f_, dataset.c_str(), H5P_DEFAULT);
    const hid_t s = H5Dget_space(d);
    const hid_t t = stringType();
    const hssize_t n = H5Sget_simple_extent_npoints(s);
    std::vector<char*> p(static_cast<std::size_t>(n), nullptr);
    std::vector<std::string> out;
    if (n > 0 && H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()) >= 0) {
      for (char* c : p) out.emplace_back(c ? c : "");
      H5Dvlen_reclaim(t, s, H5P_DEFAULT, p.data());
    }
    H5Tclose(t);
    H5Sclose(s);
    H5Dclose(d);
    return out;
  }
  void rewriteStrings(const std::string& dataset, const std::vector<std::string>& strings) {
    const hid_t d = H5Dopen2(f_, dataset.c_str(), H5P_DEFAULT);
    const hid_t s = H5Dget_space(d);
    const bool scalar = H5Sget_simple_extent_ndims(s) == 0;
    H5Sclose(s);
    H5Dclose(d);
    remove(dataset);
    writeStrings(dataset, strings, scalar);
  }

 private:
  static hid_t stringType() {
    const hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);
    return t;
  }
  void writeStrings(const std::string& dataset, const std::vector<std::string>& strings, bool scalar) {
    const hid_t t = stringType();
    const hsize_t n = strings.size();
    const hid_t s = scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr);
    const hid_t d = H5Dcreate2(f_, dataset.c_str(), t, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(d, 0) << dataset;
    std::vector<const char*> p;
    for (const std::string& x : strings) p.push_back(x.c_str());
    if (!p.empty()) {
      EXPECT_GE(H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), 0);
    }
    H5Dclose(d);
    H5Sclose(s);
    H5Tclose(t);
  }
  void deleteAttributeIfAny(const std::string& object, const std::string& name) {
    if (H5Aexists_by_name(f_, object.c_str(), name.c_str(), H5P_DEFAULT) > 0)
      H5Adelete_by_name(f_, object.c_str(), name.c_str(), H5P_DEFAULT);
  }
  void setNumbersAttribute(const std::string& object, const std::string& name, const std::vector<double>& v, bool scalar) {
    deleteAttributeIfAny(object, name);
    const hsize_t n = v.size();
    const hid_t s = scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr);
    const hid_t a = H5Acreate_by_name(f_, object.c_str(), name.c_str(), H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT,
                                      H5P_DEFAULT);
    EXPECT_GE(a, 0) << object << " " << name;
    EXPECT_GE(H5Awrite(a, H5T_NATIVE_DOUBLE, v.data()), 0);
    H5Aclose(a);
    H5Sclose(s);
  }

  hid_t f_;
};

std::string copyOfPlan(const std::string& name) {
  const std::string to = tmp().file(name);
  std::filesystem::copy_file(planFile(), to, std::filesystem::copy_options::overwrite_existing);
  return to;
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- the table ----

struct Damage {
  const char* name;
  std::function<void(Editor&)> edit;
  std::string message;  // what the one line must contain (after "PATH: ")
};

TEST(DamagedPlan, EachDamageIsRefusedWithOneLineNamingTheDataset) {
  const Damage cases[] = {
      {"no_time", [](Editor& e) { e.remove("/trajectory/time"); }, "/trajectory/time: missing"},
      {"no_urdf", [](Editor& e) { e.remove("/model/urdf"); }, "/model/urdf: missing"},
      {"no_velocity", [](Editor& e) { e.remove("/trajectory/joint_velocity"); }, "/trajectory/joint_velocity: missing"},
      // the one that was "internal error: vector::_M_range_check"
      {"scalar_time", [](Editor& e) { e.replace("/trajectory/time", {}, {0.0}); },
       "/trajectory/time: has shape scalar, expected (T)"},
      {"column_short",
       [](Editor& e) {
         const std::vector<hsize_t> d = e.dims("/trajectory/joint_position");
         e.replace("/trajectory/joint_position", {d[0], d[1] - 1}, std::vector<double>(d[0] * (d[1] - 1), 0.1));
       },
       "/trajectory/joint_position: has shape ("},
      {"row_short",
       [](Editor& e) {
         const std::vector<hsize_t> d = e.dims("/trajectory/base_position");
         e.replace("/trajectory/base_position", {d[0] - 1, 3}, std::vector<double>((d[0] - 1) * 3, 0.0));
       },
       "/trajectory/base_position: has shape ("},
      {"time_as_strings", [](Editor& e) { e.replaceByStrings("/trajectory/time", {"0", "1"}); },
       "/trajectory/time: is a dataset of string values, expected numbers"},
      {"nan_time", [](Editor& e) { e.set("/trajectory/time", 3, kNaN); }, "/trajectory/time: element 3 is nan"},
      {"inf_time", [](Editor& e) { e.set("/trajectory/time", 5, kInf); }, "/trajectory/time: element 5 is inf"},
      {"time_backwards", [](Editor& e) { e.set("/trajectory/time", 4, 0.01); }, "/trajectory/time: sample 4"},
      {"time_after_the_end",
       [](Editor& e) {
         std::vector<double> t = e.read("/trajectory/time");
         e.set("/trajectory/time", t.size() - 1, 1e9);
       },
       "/trajectory/time: the last sample is at t = 1e+09"},
      {"nan_position", [](Editor& e) { e.set("/trajectory/joint_position", 7, kNaN); },
       "/trajectory/joint_position: row 0, column 7 is nan"},
      {"inf_acceleration", [](Editor& e) { e.set("/trajectory/joint_acceleration", 30, -kInf); },
       "/trajectory/joint_acceleration: row 2, column 6 is -inf"},
      {"zero_quaternion",
       [](Editor& e) {
         for (std::size_t k = 0; k < 4; ++k) e.set("/trajectory/base_orientation", k, 0.0);
       },
       "/trajectory/base_orientation: row 0 has norm 0, not a unit quaternion"},
      {"long_quaternion", [](Editor& e) { e.set("/trajectory/base_orientation", 8, 2.0); },
       "/trajectory/base_orientation: row 2 has norm"},
      // a file that says its last segment is the unprojected finish (--allow-reaction) when that
      // segment's mode says it was reactionless: simulate's reference would integrate the wrong law
      {"reaction_finish_not_none", [](Editor& e) { e.setIntegerAttribute("/", "reaction_finish", 1); },
       "/segments/rns_mode: the last segment is the least-reaction finish (root attribute reaction_finish), but its "
       "mode is 'per-arm', not 'none'"},
      {"goal_tol_inf", [](Editor& e) { e.setAttribute("/config", "goal_tol", kInf); },
       "/config/goal_tol: must be a finite number > 0"},
      {"goal_tol_nan", [](Editor& e) { e.setAttribute("/config", "goal_tol", kNaN); },
       "/config/goal_tol: must be a finite number > 0"},
      {"goal_tol_text", [](Editor& e) { e.setAttribute("/config", "goal_tol", std::string("tight")); },
       "/config/goal_tol: is a string attribute, expected a number"},
      {"damping_nan", [](Editor& e) { e.setAttribute("/config", "damping_threshold", kNaN); },
       "/config/damping_threshold: must be in [0, 1)"},
      {"tf_zero", [](Editor& e) { e.setAttribute("/config", "tf", 0.0); }, "/config/tf: must be in [1e-6, 1e9] s"},
      {"rns_unknown", [](Editor& e) { e.setAttribute("/config", "rns", std::string("sideways")); },
       "/config/rns: 'sideways' is not one of per-arm, combined, none"},
      {"qf_short", [](Editor& e) { e.setAttribute("/config", "qf", std::vector<double>{0.1, 0.2}); },
       "/config/qf: expected 12 values"},
      {"qf_nan", [](Editor& e) { e.setAttribute("/config", "qf", std::vector<double>(12, kNaN)); },
       "/config/qf: values must be finite"},
      {"qf_outside_limits", [](Editor& e) { e.setAttribute("/config", "qf", std::vector<double>(12, 4.0)); },
       "/config/qf: joint 'arm_a_joint1' = 4 is outside its limits"},
      // an ee_goal written into an RNS plan (whose segments drive toward qf) keeps the check
      {"qf_outside_limits_with_ee_goal",
       [](Editor& e) {
         e.setAttribute("/config", "qf", std::vector<double>(12, 4.0));
         e.setAttribute("/config", "ee_goal", std::string("arm_a_ee=1,0,0.5"));
       },
       "/config/qf: joint 'arm_a_joint1' = 4 is outside its limits"},
      {"start_outside_limits", [](Editor& e) { e.set("/trajectory/joint_position", 0, -4.0); },
       "/trajectory/joint_position (the first sample): joint 'arm_a_joint1' = -4 is outside its limits"},
      {"segment_backwards", [](Editor& e) { e.set("/segments/end_time", 0, -1.0); }, "/segments/end_time: segment 0 ends"},
      {"segments_disagree", [](Editor& e) { e.setAttribute("/", "segments", 7.0); },
       "root attribute segments: is a floating-point attribute, expected an integer"},
      {"version_2", [](Editor& e) { e.removeAttribute("/", "format_version"); }, "root attribute format_version: missing"},
      {"not_rnsim", [](Editor& e) { e.setAttribute("/", "format", std::string("other.format")); },
       "root attribute format: 'other.format' is not rnsim.trajectory"},
      {"joint_named_twice",
       [](Editor& e) {
         std::vector<std::string> n = e.readStrings("/model/joint_names");
         n[1] = n[0];
         e.rewriteStrings("/model/joint_names", n);
       },
       "/model/joint_names: joint 'arm_a_joint1' is listed twice"},
      // a header that claims a billion samples the file does not hold: refused before any
      // allocation of what it claims
      {"time_claims_a_billion", [](Editor& e) { e.replaceByUnwritten("/trajectory/time", 1000000000); },
       "cannot read dataset /trajectory/time: its shape declares 1000000000 elements (8000000000 bytes) but the file holds 0 bytes"},
      {"urdf_of_a_joint_less_robot",
       [](Editor& e) {
         e.rewriteStrings("/model/urdf", {"<robot name='r'><link name='base'><inertial><mass value='1'/>"
                                          "<inertia ixx='1' ixy='0' ixz='0' iyy='1' iyz='0' izz='1'/></inertial></link></robot>"});
       },
       "the model rebuilt from /model/urdf has the joints []"},
  };
  const std::string out = tmp().file("sim_never.h5");
  for (const Damage& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = copyOfPlan(std::string(c.name) + ".h5");
    {
      Editor e(path);
      c.edit(e);
    }
    const CmdResult r = run("simulate --plan " + path + " --out " + out);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("rnsim: error: " + path + ": " + c.message));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(exists(out));
  }
}

TEST(DamagedPlan, ASimulationFileGivenAsThePlanSaysWhatItIs) {
  const std::string sim = tmp().file("a_simulation.h5");
  const CmdResult ok = run("simulate --plan " + planFile() + " --out " + sim);
  ASSERT_TRUE(ok.status == 0 || ok.status == 3) << ok.err;
  const std::string out = tmp().file("sim_of_sim.h5");
  for (const char* extra : {"", " --reference samples"}) {
    SCOPED_TRACE(extra);
    const CmdResult r = run("simulate --plan " + sim + " --out " + out + extra);
    EXPECT_EQ(r.status, 2);
    EXPECT_THAT(r.err, HasSubstr(sim + ": a simulation file (root attribute content = \"simulation\", written by rnsim "
                                 "simulate from " + planFile() + "), not a plan"));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_THAT(r.err, Not(HasSubstr("--reference")));
    EXPECT_FALSE(exists(out));
  }
}

TEST(DamagedPlan, APlanOfNoSegmentsSaysWhyItCannotBeSimulated) {
  // singular_stop above every sigma ratio of the start pose: the planner stops at t = 0
  const std::string plan = tmp().file("no_segments.h5");
  const CmdResult p = run("plan --model " + test::sourcePath("models/paper_dual6dof.urdf") + " --q0 " + kQ0 + " --qf " +
                          kQf + " --tf 2 --singular-stop 0.99 --out " + plan);
  ASSERT_EQ(p.status, 3) << p.err;
  const std::string out = tmp().file("sim_no_segments.h5");
  for (const char* extra : {"", " --reference samples", " --reference samples --initial-step 0.1"}) {
    SCOPED_TRACE(extra);
    const CmdResult r = run("simulate --plan " + plan + " --out " + out + extra);
    EXPECT_EQ(r.status, 2);
    EXPECT_THAT(r.err, HasSubstr(plan + ": a plan of 0 segments: the planner stopped at its first sample (stop_reason "
                                 "\"singular\"), so the plan holds no motion to simulate"));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(exists(out));
  }
}

TEST(DamagedPlan, AFixedStepSimulationTooLongForItsStepIsRefusedBeforeItStarts) {
  const std::string out = tmp().file("sim_rk4.h5");
  const CmdResult r = run("simulate --plan " + planFile() + " --out " + out + " --integrator rk4 --dt 1e-9");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("rnsim: error: dt: the simulation would take "));
  EXPECT_THAT(r.err, HasSubstr(" s / dt 1e-09 s), above 1e+09: raise dt or use adams, bdf or ida"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(exists(out));
}

// the library checks it too, for callers that build a PlannedMotion themselves
TEST(DamagedPlan, ASampledPathThatSpansNoTimeIsRefusedByTheSimulation) {
  const Model model = test::loadModel("paper_dual6dof.urdf");
  PlannedMotion plan;
  plan.source = "hand-made";
  plan.time = {1.0, 1.0};
  plan.q.assign(2, VecX::Constant(model.njoints, 0.1));
  plan.qd.assign(2, VecX::Zero(model.njoints));
  plan.qdd.assign(2, VecX::Zero(model.njoints));
  SimulateConfig cfg;
  cfg.reference = ReferenceKind::Samples;
  try {
    runSimulation(model, plan, cfg);
    ADD_FAILURE() << "simulated a path of no duration";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("hand-made: every sample is at t = 1: the plan spans no time"));
  }
  plan.time = {0.0, std::numeric_limits<double>::quiet_NaN()};
  EXPECT_THROW(runSimulation(model, plan, cfg), InputError);
}

// ---- the mutation test ----

struct Target {
  std::string object;     // absolute path of a dataset or group
  std::string attribute;  // "" for the dataset itself
  bool dataset = false;
  bool numeric = false;
  bool text = false;
};

herr_t collectAttribute(hid_t loc, const char* name, const H5A_info_t*, void* data) {
  auto* out = static_cast<std::pair<std::string, std::vector<Target>*>*>(data);
  Target t;
  t.object = out->first;
  t.attribute = name;
  const hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  const hid_t type = H5Aget_type(a);
  const H5T_class_t c = H5Tget_class(type);
  t.numeric = c == H5T_INTEGER || c == H5T_FLOAT;
  t.text = c == H5T_STRING && H5Tis_variable_str(type) > 0;
  H5Tclose(type);
  H5Aclose(a);
  out->second->push_back(t);
  return 0;
}

void collectAttributes(hid_t loc, const std::string& path, std::vector<Target>& out) {
  std::pair<std::string, std::vector<Target>*> data{path, &out};
  hsize_t idx = 0;
  H5Aiterate2(loc, H5_INDEX_NAME, H5_ITER_INC, &idx, collectAttribute, &data);
}

herr_t collectLink(hid_t file, const char* name, const H5L_info_t*, void* data) {
  auto* out = static_cast<std::vector<Target>*>(data);
  const std::string path = std::string("/") + name;
  const hid_t o = H5Oopen(file, name, H5P_DEFAULT);
  if (o < 0) return 0;
  if (H5Iget_type(o) == H5I_DATASET) {
    Target t;
    t.object = path;
    t.dataset = true;
    const hid_t type = H5Dget_type(o);
    const H5T_class_t c = H5Tget_class(type);
    t.numeric = c == H5T_INTEGER || c == H5T_FLOAT;
    t.text = c == H5T_STRING && H5Tis_variable_str(type) > 0;
    H5Tclose(type);
    out->push_back(t);
  }
  collectAttributes(o, path, *out);
  H5Oclose(o);
  return 0;
}

// what readPlanFile reads (the rest of the file is for other readers): mutated more often
bool readBySimulate(const Target& t) {
  static const std::vector<std::string> datasets = {
      "/trajectory/time", "/trajectory/joint_position", "/trajectory/joint_velocity",
      "/trajectory/joint_acceleration", "/trajectory/base_position", "/trajectory/base_orientation",
      "/trajectory/base_linear_velocity", "/trajectory/base_angular_velocity", "/segments/start_time",
      "/segments/end_time", "/model/urdf", "/model/joint_names", "/model/locked_joint_names",
      "/model/locked_joint_values"};
  static const std::vector<std::string> config = {"goal_tol", "rns", "coupling", "damping_threshold", "arms",
                                                  "limit_gain", "limit_band", "tf", "qf"};
  static const std::vector<std::string> root = {"format", "format_version", "segments", "content", "stop_reason"};
  auto in = [](const std::vector<std::string>& v, const std::string& x) { return std::find(v.begin(), v.end(), x) != v.end(); };
  if (t.dataset) return in(datasets, t.object);
  if (t.object == "/config") return in(config, t.attribute);
  if (t.object == "/") return in(root, t.attribute);
  return false;
}

std::vector<Target> targetsOf(const std::string& path) {
  std::vector<Target> out;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  collectAttributes(f, "/", out);
  H5Lvisit(f, H5_INDEX_NAME, H5_ITER_INC, collectLink, &out);
  H5Fclose(f);
  return out;
}

// a value to put in place of v
double mutatedValue(double v, std::mt19937& rng) {
  std::uniform_int_distribution<int> kind(0, 13);
  switch (kind(rng)) {
    case 0: return kNaN;
    case 1: return kInf;
    case 2: return -kInf;
    case 3: return 0.0;
    case 4: return -v;
    case 5: return v * (1.0 + 1e-6) + 1e-9;
    case 6: return v + 1.0;
    case 7: return 1e300;
    case 8: return -1e300;
    case 9: return 1e-300;
    case 10: return 4611686018427387904.0;  // 2^62
    case 11: return -1.0;
    default: {  // one bit of the double flipped
      std::uint64_t bits;
      std::memcpy(&bits, &v, sizeof bits);
      bits ^= std::uint64_t{1} << std::uniform_int_distribution<int>(0, 63)(rng);
      double out;
      std::memcpy(&out, &bits, sizeof out);
      return out;
    }
  }
}

std::vector<double> readNumbers(hid_t loc, const Target& t, std::vector<hsize_t>* dims) {
  const bool attr = !t.dataset;
  // attributes through their open object (H5Awrite of one opened by name fails in HDF5 1.10)
  const hid_t obj = H5Oopen(loc, t.object.c_str(), H5P_DEFAULT);
  const hid_t id = attr ? H5Aopen(obj, t.attribute.c_str(), H5P_DEFAULT) : H5Dopen2(loc, t.object.c_str(), H5P_DEFAULT);
  const hid_t s = attr ? H5Aget_space(id) : H5Dget_space(id);
  std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s)));
  dims->assign(static_cast<std::size_t>(H5Sget_simple_extent_ndims(s)), 0);
  if (!dims->empty()) H5Sget_simple_extent_dims(s, dims->data(), nullptr);
  if (!v.empty()) {
    if (attr)
      H5Aread(id, H5T_NATIVE_DOUBLE, v.data());
    else
      H5Dread(id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  }
  H5Sclose(s);
  attr ? H5Aclose(id) : H5Dclose(id);
  H5Oclose(obj);
  return v;
}

void writeNumbers(hid_t loc, const Target& t, const std::vector<double>& v) {
  const bool attr = !t.dataset;
  // attributes through their open object (H5Awrite of one opened by name fails in HDF5 1.10)
  const hid_t obj = H5Oopen(loc, t.object.c_str(), H5P_DEFAULT);
  const hid_t id = attr ? H5Aopen(obj, t.attribute.c_str(), H5P_DEFAULT) : H5Dopen2(loc, t.object.c_str(), H5P_DEFAULT);
  // a value the stored integer type cannot take is stored as HDF5 converts it (clipped)
  const herr_t st = attr ? H5Awrite(id, H5T_NATIVE_DOUBLE, v.data())
                          : H5Dwrite(id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  EXPECT_GE(st, 0) << t.object << " " << t.attribute;
  attr ? H5Aclose(id) : H5Dclose(id);
  H5Oclose(obj);
  H5Eclear2(H5E_DEFAULT);
}

std::vector<std::string> readTexts(hid_t loc, const Target& t) {
  const bool attr = !t.dataset;
  // attributes through their open object (H5Awrite of one opened by name fails in HDF5 1.10)
  const hid_t obj = H5Oopen(loc, t.object.c_str(), H5P_DEFAULT);
  const hid_t id = attr ? H5Aopen(obj, t.attribute.c_str(), H5P_DEFAULT) : H5Dopen2(loc, t.object.c_str(), H5P_DEFAULT);
  const hid_t s = attr ? H5Aget_space(id) : H5Dget_space(id);
  const hid_t type = attr ? H5Aget_type(id) : H5Dget_type(id);
  std::vector<char*> p(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s)), nullptr);
  std::vector<std::string> out;
  if (!p.empty() && (attr ? H5Aread(id, type, p.data()) : H5Dread(id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data())) >= 0) {
    for (char* c : p) out.emplace_back(c ? c : "");
    H5Dvlen_reclaim(type, s, H5P_DEFAULT, p.data());
  }
  H5Tclose(type);
  H5Sclose(s);
  attr ? H5Aclose(id) : H5Dclose(id);
  H5Oclose(obj);
  return out;
}

void writeTexts(hid_t loc, const Target& t, const std::vector<std::string>& v) {
  const bool attr = !t.dataset;
  // attributes through their open object (H5Awrite of one opened by name fails in HDF5 1.10)
  const hid_t obj = H5Oopen(loc, t.object.c_str(), H5P_DEFAULT);
  const hid_t id = attr ? H5Aopen(obj, t.attribute.c_str(), H5P_DEFAULT) : H5Dopen2(loc, t.object.c_str(), H5P_DEFAULT);
  const hid_t type = attr ? H5Aget_type(id) : H5Dget_type(id);
  std::vector<const char*> p;
  for (const std::string& s : v) p.push_back(s.c_str());
  const herr_t st = attr ? H5Awrite(id, type, p.data()) : H5Dwrite(id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data());
  EXPECT_GE(st, 0) << t.object << " " << t.attribute;
  H5Tclose(type);
  attr ? H5Aclose(id) : H5Dclose(id);
  H5Oclose(obj);
  H5Eclear2(H5E_DEFAULT);
}

// one mutation of t in the file at loc; returns what it did (for the failure message)
std::string mutate(hid_t loc, const Target& t, std::mt19937& rng) {
  const std::string name = t.object + (t.attribute.empty() ? "" : " attribute " + t.attribute);
  // an earlier mutation of this mutant may have deleted it (or its object)
  const bool object_there = t.object == "/" || (H5Lexists(loc, t.object.c_str(), H5P_DEFAULT) > 0 &&
                                                H5Oexists_by_name(loc, t.object.c_str(), H5P_DEFAULT) > 0);
  if (!object_there || (!t.dataset && H5Aexists_by_name(loc, t.object.c_str(), t.attribute.c_str(), H5P_DEFAULT) <= 0)) {
    H5Eclear2(H5E_DEFAULT);
    return name + ": gone already";
  }
  const int structural = std::uniform_int_distribution<int>(0, 9)(rng);
  if (structural == 0) {  // gone
    if (t.dataset)
      H5Ldelete(loc, t.object.c_str(), H5P_DEFAULT);
    else
      H5Adelete_by_name(loc, t.object.c_str(), t.attribute.c_str(), H5P_DEFAULT);
    return name + ": deleted";
  }
  if (t.numeric) {
    std::vector<hsize_t> dims;
    std::vector<double> v = readNumbers(loc, t, &dims);
    if (structural == 1 && t.dataset && !dims.empty() && dims[0] > 0) {  // the last row cut off
      const std::size_t row = v.size() / dims[0];
      v.resize(v.size() - row);
      dims[0] -= 1;
      H5Ldelete(loc, t.object.c_str(), H5P_DEFAULT);
      const hid_t s = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
      const hid_t d = H5Dcreate2(loc, t.object.c_str(), H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      if (!v.empty()) H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
      H5Dclose(d);
      H5Sclose(s);
      return name + ": last row cut off";
    }
    if (v.empty()) return name + ": empty, left alone";
    const std::size_t k = std::uniform_int_distribution<std::size_t>(0, v.size() - 1)(rng);
    const double before = v[k];
    v[k] = mutatedValue(v[k], rng);
    writeNumbers(loc, t, v);
    char text[160];
    std::snprintf(text, sizeof text, ": element %zu %.17g -> %.17g", k, before, v[k]);
    return name + text;
  }
  if (t.text) {
    std::vector<std::string> v = readTexts(loc, t);
    if (v.empty()) return name + ": empty, left alone";
    const std::size_t k = std::uniform_int_distribution<std::size_t>(0, v.size() - 1)(rng);
    std::string& s = v[k];
    switch (std::uniform_int_distribution<int>(0, 3)(rng)) {
      case 0: s.clear(); break;
      case 1: s = "x"; break;
      case 2: s += "\xff"; break;  // not UTF-8 any more
      default:
        if (!s.empty()) s[std::uniform_int_distribution<std::size_t>(0, s.size() - 1)(rng)] ^= 0x04;
        break;
    }
    writeTexts(loc, t, v);
    return name + ": string " + std::to_string(k) + " changed";
  }
  return name + ": neither numbers nor text, left alone";
}

// every number of every dataset and attribute of a file: none may be NaN
herr_t nanInAttribute(hid_t loc, const char* name, const H5A_info_t*, void* data) {
  const hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  const hid_t type = H5Aget_type(a);
  const H5T_class_t c = H5Tget_class(type);
  if (c == H5T_FLOAT || c == H5T_INTEGER) {
    const hid_t s = H5Aget_space(a);
    std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s)));
    if (!v.empty()) H5Aread(a, H5T_NATIVE_DOUBLE, v.data());
    for (double x : v)
      if (std::isnan(x)) static_cast<std::vector<std::string>*>(data)->push_back(std::string("attribute ") + name);
    H5Sclose(s);
  }
  H5Tclose(type);
  H5Aclose(a);
  return 0;
}
herr_t nanInObject(hid_t file, const char* name, const H5L_info_t*, void* data) {
  auto* found = static_cast<std::vector<std::string>*>(data);
  const hid_t o = H5Oopen(file, name, H5P_DEFAULT);
  if (H5Iget_type(o) == H5I_DATASET) {
    const hid_t type = H5Dget_type(o);
    const H5T_class_t c = H5Tget_class(type);
    if (c == H5T_FLOAT) {
      const hid_t s = H5Dget_space(o);
      std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s)));
      if (!v.empty()) H5Dread(o, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
      for (double x : v)
        if (std::isnan(x)) {
          found->push_back(std::string("/") + name);
          break;
        }
      H5Sclose(s);
    }
    H5Tclose(type);
  }
  hsize_t idx = 0;
  H5Aiterate2(o, H5_INDEX_NAME, H5_ITER_INC, &idx, nanInAttribute, data);
  H5Oclose(o);
  return 0;
}
std::vector<std::string> nanIn(const std::string& path) {
  std::vector<std::string> found;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return {"(cannot open " + path + ")"};
  hsize_t idx = 0;
  H5Aiterate2(f, H5_INDEX_NAME, H5_ITER_INC, &idx, nanInAttribute, &found);
  H5Lvisit(f, H5_INDEX_NAME, H5_ITER_INC, nanInObject, &found);
  H5Fclose(f);
  return found;
}

// simulate given a damaged plan keeps its contract: no signal (a crash, or the timeout's kill),
// exit 0, 2 or 3; exit 2 is one line with nothing written; a written file holds no NaN. Returns
// the exit status.
int simulateKeepsItsContract(const std::string& plan, const std::string& out, int timeout_s) {
  std::filesystem::remove(out);
  const CmdResult r = run("simulate --plan " + plan + " --out " + out, timeout_s);
  EXPECT_EQ(r.signal, 0) << r.err;
  EXPECT_TRUE(r.status == 0 || r.status == 2 || r.status == 3) << "exit " << r.status << ": " << r.err;
  if (r.status == 2) {
    std::string said = r.err;
#ifdef RNSIM_SANITIZE
    // AddressSanitizer's own line when a damaged header's absurd allocation returns NULL
    // (allocator_may_return_null, scripts/test-sanitize.sh) is not rnsim's
    said = std::regex_replace(said, std::regex("==[0-9]+==WARNING: AddressSanitizer failed to allocate[^\n]*\n"), "");
#endif
    EXPECT_EQ(std::count(said.begin(), said.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(exists(out));
  } else if (r.status == 0 || r.status == 3) {
    EXPECT_TRUE(exists(out));
    EXPECT_THAT(nanIn(out), ::testing::IsEmpty());
  }
  return r.status;
}

TEST(DamagedPlan, TwoHundredMutantsNeverExitOneCrashOrWriteNaN) {
  const std::vector<Target> targets = targetsOf(planFile());
  std::vector<Target> read;
  for (const Target& t : targets)
    if (readBySimulate(t)) read.push_back(t);
  ASSERT_GT(targets.size(), 50u);
  ASSERT_GE(read.size(), 25u);
  // deterministic: the seed and count are fixed (RNSIM_MUTATION_SEED and RNSIM_MUTANTS override
  // them, to explore)
  const char* seed = std::getenv("RNSIM_MUTATION_SEED");
  const char* count = std::getenv("RNSIM_MUTANTS");
  std::mt19937 rng(seed ? static_cast<unsigned>(std::strtoul(seed, nullptr, 10)) : 20240611u);
  const int mutants = count ? std::atoi(count) : 200;
  int refused = 0, simulated = 0;
  for (int m = 0; m < mutants; ++m) {
    const std::string path = tmp().file("mutant.h5");
    std::filesystem::copy_file(planFile(), path, std::filesystem::copy_options::overwrite_existing);
    std::string what;
    {
      const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
      ASSERT_GE(f, 0);
      const int n = std::uniform_int_distribution<int>(1, 3)(rng);
      for (int k = 0; k < n; ++k) {
        // three in four among what simulate reads, else anywhere in the file
        const std::vector<Target>& from = std::uniform_int_distribution<int>(0, 3)(rng) > 0 ? read : targets;
        const Target& t = from[std::uniform_int_distribution<std::size_t>(0, from.size() - 1)(rng)];
        what += (k ? "; " : "") + mutate(f, t, rng);
      }
      H5Fclose(f);
    }
    SCOPED_TRACE("mutant " + std::to_string(m) + ": " + what);
    const int status = simulateKeepsItsContract(path, tmp().file("mutant_sim.h5"), 0);
    if (status == 2) ++refused;
    if (status == 0 || status == 3) ++simulated;
  }
  std::printf("%d mutants refused (exit 2), %d simulated\n", refused, simulated);
  // both outcomes occur: the mutations reach what simulate checks and what it does not need
  EXPECT_GT(refused, mutants / 10);
  EXPECT_GT(simulated, mutants / 10);
}

// the bytes of the plan file, and where its first global heap collection starts (end: none)
std::vector<char> planBytes() {
  std::ifstream in(planFile(), std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}
std::vector<char>::iterator firstCollection(std::vector<char>& bytes) {
  const std::string sig("GCOL\x01\0\0\0", 8);
  return std::search(bytes.begin(), bytes.end(), sig.begin(), sig.end());
}

// Damage below the HDF5 API: bytes of the file overwritten at random (the superblock, object
// headers, B-trees, heaps, data). HDF5 1.10 trusts its own structures, so this reaches code that
// no check of datasets can: a damaged global heap made it loop forever, other damage made it read
// out of bounds. simulate must still answer 0, 2 or 3 within a bounded time (run under timeout(1):
// 124 is a hang), and an exit 2 is one line with nothing written.
TEST(DamagedPlan, ByteDamagedCopiesNeverCrashOrHang) {
  const std::vector<char> original = planBytes();
  ASSERT_GT(original.size(), 4096u);
  const char* count = std::getenv("RNSIM_MUTANTS");
  // 400: the binary before the global heap check and the crash guard hung on some and crashed on
  // two of these (mutants 325 and 378, exit 139)
  const int mutants = count ? std::atoi(count) : 400;
  std::mt19937 rng(20261217u);
  int refused = 0;
  for (int m = 0; m < mutants; ++m) {
    std::vector<char> bytes = original;
    const int n = std::uniform_int_distribution<int>(1, 8)(rng);
    std::string what;
    for (int k = 0; k < n; ++k) {
      // half of them within the first 4 KiB, where the superblock and the root group's headers are
      const std::size_t limit = std::uniform_int_distribution<int>(0, 1)(rng) ? 4096 : bytes.size();
      const std::size_t at = std::uniform_int_distribution<std::size_t>(0, limit - 1)(rng);
      bytes[at] = static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
      what += " " + std::to_string(at);
    }
    const std::string path = tmp().file("bytes.h5");
    {
      std::ofstream o(path, std::ios::binary | std::ios::trunc);
      o.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }
    SCOPED_TRACE("mutant " + std::to_string(m) + ", bytes at" + what);
    if (simulateKeepsItsContract(path, tmp().file("bytes_sim.h5"), /*timeout_s=*/60) == 2) ++refused;
  }
  EXPECT_GT(refused, mutants / 10);
}

// simulate given these bytes as its plan: exit 2 within the timeout, one line naming the damaged
// collection, nothing written
void expectGlobalHeapRefused(const std::vector<char>& bytes, const std::string& name) {
  const std::string path = tmp().file(name);
  {
    std::ofstream o(path, std::ios::binary | std::ios::trunc);
    o.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  const std::string out = tmp().file("gcol_sim.h5");
  std::filesystem::remove(out);
  const CmdResult r = run("simulate --plan " + path + " --out " + out, 60);
  EXPECT_EQ(r.signal, 0) << "killed: a hang";
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("damaged file: the global heap collection at byte"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(exists(out));
}

// The global heap (where variable-length strings live) is walked before HDF5 reads it: a
// collection whose size runs past the end of the file is refused by name, not looped over.
TEST(DamagedPlan, GlobalHeapSizeBeyondTheFileIsRefused) {
  std::vector<char> bytes = planBytes();
  const auto at = firstCollection(bytes);
  ASSERT_NE(at, bytes.end()) << "the plan file holds no global heap collection";
  // the collection's size: the 8 bytes after the signature (the file's size of lengths is 8)
  for (int k = 0; k < 8; ++k) *(at + 8 + k) = static_cast<char>(k == 6 ? 0x7f : 0);
  expectGlobalHeapRefused(bytes, "gcol.h5");
}

// A free-space entry of size 0 as the collection's first object: HDF5 1.10 steps over free space
// by its size, so it would loop forever here (no progress): refused before HDF5 reads it.
TEST(DamagedPlan, GlobalHeapFreeSpaceOfSizeZeroIsRefused) {
  std::vector<char> bytes = planBytes();
  const auto at = firstCollection(bytes);
  ASSERT_NE(at, bytes.end()) << "the plan file holds no global heap collection";
  // the first object, after the 16-byte collection header: index 0 (free space), size 0
  for (int k = 0; k < 16; ++k) *(at + 16 + k) = 0;
  expectGlobalHeapRefused(bytes, "gcol0.h5");
}

}  // namespace
}  // namespace rnsim
