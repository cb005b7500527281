/// \file h5_test.cpp
/// Tests of experiments/io/h5 (the HDF5 layer): round trips read back bit-exactly, an independent
/// reader (h5py, h5dump) sees the same file, temp-then-rename never exposes a partial file,
/// errors name the file and the object, and appending rows allocates nothing but HDF5's chunk
/// cache and chunk index (counted with malloc).
#include "experiments/io/h5.hpp"
#include "engine/utf8.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/alloc_counter.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using rnsim::IoError;
using rnsim::Utf8Problem;
using rnsim::utf8Problem;
using rnsim::h5::AppendableDataset;
using rnsim::h5::Dataset;
using rnsim::h5::File;
using rnsim::h5::Group;

/// Bit patterns of doubles, so that NaN payloads and -0.0 compare exactly.
std::vector<std::uint64_t> bits(const std::vector<double>& v) {
  std::vector<std::uint64_t> out(v.size());
  std::memcpy(out.data(), v.data(), v.size() * sizeof(double));
  return out;
}

double nanWithPayload() {
  const std::uint64_t b = 0x7FF800000000BEEFull;
  double d;
  std::memcpy(&d, &b, sizeof d);
  return d;
}

/// Doubles no reader may alter: NaN payload, infinities, -0, denormal, extremes, 0.1.
const std::vector<double> kSpecial = {nanWithPayload(),
                                      std::numeric_limits<double>::infinity(),
                                      -std::numeric_limits<double>::infinity(),
                                      -0.0,
                                      std::numeric_limits<double>::denorm_min(),
                                      std::numeric_limits<double>::max(),
                                      std::numeric_limits<double>::lowest(),
                                      0.1};

/// Row t of the appended (T x 4) trajectory: dyadic values, so any summation order is exact.
void trajectoryRow(int t, double* row) {
  for (int k = 0; k < 4; ++k) row[k] = 0.25 * t + 1000.0 * k;
}

/// Runs a shell command; returns its exit status and fills *out with its stdout.
int run(const std::string& cmd, std::string* out = nullptr) {
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return -1;
  std::string text;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) text.append(buf, n);
  const int status = ::pclose(p);
  if (out != nullptr) *out = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Each test gets its own empty directory, removed after it (RNSIM_KEEP_TMP keeps it).
class H5Test : public ::testing::Test {
 protected:
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  /// Names in the test directory, sorted.
  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

  const rnsim::test::TempDir tmp_{"rnsim_h5_test_"};
  const fs::path dir_{tmp_.path()};
};

/// The message of the IoError thrown by `fn`, or "" when none is thrown.
template <class Fn>
std::string ioErrorOf(Fn fn) {
  try {
    fn();
  } catch (const IoError& e) {
    return e.what();
  }
  return "";
}

// ---- the reference file used by the round-trip and independent-reader tests ----

const std::string kUtf8Name =
    "dual arm \xCE\x94q \xE2\x80\x94 r\xC3\xA9sum\xC3\xA9";  // Δq — résumé
const std::string kUrdf =
    "<?xml version=\"1.0\"?>\n<robot name=\"dual\">\n  <link name=\"base\"/>\n</robot>\n";
const std::vector<std::string> kJoints = {"joint_1", "\xCE\xB8_2", ""};
constexpr int kRows = 1000;

std::vector<double> iota(std::size_t n, double scale) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = scale * static_cast<double>(i) - 3.0;
  return v;
}

void writeReferenceFile(const std::string& path) {
  File f = File::create(path);
  // attributes of the root group
  f.setAttribute("pi", 3.141592653589793);
  f.setAttribute("big", 9007199254740993LL);  // 2^53 + 1: not a double
  f.setAttribute("negative", -7);
  f.setAttribute("count", std::size_t{42});
  f.setAttribute("flag", true);
  f.setAttribute("off", false);
  f.setAttribute("name", kUtf8Name);
  f.setAttribute("literal", "BDF");
  f.setAttribute("special", kSpecial);
  f.setAttribute("empty", std::vector<double>{});
  f.setAttribute("labels", std::vector<std::string>{"x", "y", "\xE2\x88\x82z"});
  f.setAttribute("no_labels", std::vector<std::string>{});

  // datasets of every rank
  Group traj = f.createGroup("trajectory");
  traj.writeDataset("special", kSpecial.data(), {kSpecial.size()}, "rad")
      .setAttribute("frame", "inertial");
  const std::vector<double> m2 = iota(12, 0.5), m3 = iota(30, 0.125);
  traj.writeDataset("m2", m2.data(), {3, 4}, "m");
  traj.writeDataset("m3", m3.data(), {2, 3, 5}, "1");
  const double scalar = 6.02214076e23;
  traj.writeDataset("scalar", &scalar, {});
  traj.writeDataset("empty", static_cast<const double*>(nullptr), {0, 3}, "s");

  // integers, strings
  const std::vector<int> ints = {INT_MIN, -1, 0, 1, 2, INT_MAX};
  const std::vector<long long> longs = {LLONG_MIN, -1, LLONG_MAX};
  f.writeDataset("ints", ints.data(), {2, 3});
  f.writeDataset("meta/longs", longs.data(), {3}, "count");  // intermediate group "meta"
  f.writeDataset("joints", kJoints);
  f.writeString("urdf", kUrdf);

  // the appendable trajectory, row by row
  AppendableDataset q = traj.createAppendable("q", {4}, "rad");
  double row[4];
  for (int t = 0; t < kRows; ++t) {
    trajectoryRow(t, row);
    q.append(row);
  }
  EXPECT_EQ(q.rows(), static_cast<std::size_t>(kRows));
  // scalar rows, a block at a time, with a tiny chunk to cross chunk boundaries
  AppendableDataset time = traj.createAppendable("time", {}, "s", 7);
  const std::vector<double> t = iota(25, 0.01);
  time.appendRows(t.data(), 10);
  time.appendRows(t.data() + 10, 15);
  EXPECT_EQ(time.rows(), 25u);
  f.commit();
}

// ---- round trip ----

TEST_F(H5Test, RoundTripReadsBackEverythingBitExactly) {
  const std::string path = file("out.h5");
  writeReferenceFile(path);
  const File f = File::openReadOnly(path);

  // scalar attributes
  EXPECT_EQ(f.readAttributeDouble("pi"), 3.141592653589793);
  EXPECT_EQ(f.readAttributeInt("big"), 9007199254740993LL);
  EXPECT_EQ(f.readAttributeInt("negative"), -7);
  EXPECT_EQ(f.readAttributeInt("count"), 42);
  EXPECT_TRUE(f.readAttributeBool("flag"));
  EXPECT_FALSE(f.readAttributeBool("off"));
  EXPECT_EQ(f.readAttributeInt("flag"), 1);
  EXPECT_EQ(f.readAttributeString("name"), kUtf8Name);
  EXPECT_EQ(f.readAttributeString("literal"), "BDF");
  // 1-D attributes
  EXPECT_EQ(bits(f.readAttributeDoubles("special")), bits(kSpecial));
  EXPECT_TRUE(f.readAttributeDoubles("empty").empty());
  EXPECT_EQ(f.readAttributeStrings("labels"),
            (std::vector<std::string>{"x", "y", "\xE2\x88\x82z"}));
  EXPECT_TRUE(f.readAttributeStrings("no_labels").empty());
  EXPECT_EQ(f.attributeNames(),
            (std::vector<std::string>{"big", "count", "empty", "flag", "labels", "literal", "name",
                                      "negative", "no_labels", "off", "pi", "special"}));

  // structure
  EXPECT_EQ(f.childNames(),
            (std::vector<std::string>{"ints", "joints", "meta", "trajectory", "urdf"}));
  const Group traj = f.openGroup("trajectory");
  EXPECT_EQ(traj.objectPath(), "/trajectory");
  EXPECT_EQ(traj.childNames(),
            (std::vector<std::string>{"empty", "m2", "m3", "q", "scalar", "special", "time"}));

  // doubles of every rank, with shapes and units
  std::vector<std::size_t> dims;
  EXPECT_EQ(bits(traj.readDoubles("special", &dims)), bits(kSpecial));
  EXPECT_EQ(dims, std::vector<std::size_t>{kSpecial.size()});
  EXPECT_EQ(traj.openDataset("special").units(), "rad");
  EXPECT_EQ(traj.openDataset("special").readAttributeString("frame"), "inertial");
  EXPECT_EQ(bits(traj.readDoubles("m2", &dims)), bits(iota(12, 0.5)));
  EXPECT_EQ(dims, (std::vector<std::size_t>{3, 4}));
  EXPECT_EQ(traj.openDataset("m2").units(), "m");
  EXPECT_EQ(bits(traj.readDoubles("m3", &dims)), bits(iota(30, 0.125)));
  EXPECT_EQ(dims, (std::vector<std::size_t>{2, 3, 5}));
  EXPECT_EQ(traj.openDataset("m3").units(), "1");
  EXPECT_EQ(traj.readDoubles("scalar", &dims), std::vector<double>{6.02214076e23});
  EXPECT_TRUE(dims.empty());
  EXPECT_EQ(traj.openDataset("scalar").units(), "");
  EXPECT_FALSE(traj.openDataset("scalar").hasAttribute("units"));
  EXPECT_TRUE(traj.readDoubles("empty", &dims).empty());
  EXPECT_EQ(dims, (std::vector<std::size_t>{0, 3}));

  // integers keep their extremes
  EXPECT_EQ(f.readInts("ints", &dims), (std::vector<long long>{INT_MIN, -1, 0, 1, 2, INT_MAX}));
  EXPECT_EQ(dims, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(f.readInts("/meta/longs", &dims), (std::vector<long long>{LLONG_MIN, -1, LLONG_MAX}));
  EXPECT_EQ(f.openDataset("meta/longs").units(), "count");

  // strings
  EXPECT_EQ(f.readStrings("joints"), kJoints);
  EXPECT_EQ(f.readString("urdf"), kUrdf);

  // the appended trajectory
  const std::vector<double> q = traj.readDoubles("q", &dims);
  EXPECT_EQ(dims, (std::vector<std::size_t>{kRows, 4}));
  ASSERT_EQ(q.size(), static_cast<std::size_t>(kRows) * 4);
  std::vector<double> expected(q.size());
  for (int t = 0; t < kRows; ++t) trajectoryRow(t, &expected[static_cast<std::size_t>(t) * 4]);
  EXPECT_EQ(bits(q), bits(expected));
  EXPECT_EQ(traj.openDataset("q").units(), "rad");
  EXPECT_EQ(traj.openDataset("q").dims(), (std::vector<std::size_t>{kRows, 4}));
  EXPECT_EQ(bits(traj.readDoubles("time", &dims)), bits(iota(25, 0.01)));
  EXPECT_EQ(dims, std::vector<std::size_t>{25});
}

TEST_F(H5Test, SetAttributeReplacesAnExistingOne) {
  const std::string path = file("replace.h5");
  {
    File f = File::create(path);
    f.setAttribute("status", "running");
    f.setAttribute("status", "done");
    f.setAttribute("steps", 3.5);
    f.setAttribute("steps", 12);  // the type changes too
    f.commit();
  }
  const File f = File::openReadOnly(path);
  EXPECT_EQ(f.readAttributeString("status"), "done");
  EXPECT_EQ(f.readAttributeInt("steps"), 12);
  EXPECT_EQ(f.attributeNames(), (std::vector<std::string>{"status", "steps"}));
}

TEST_F(H5Test, GroupsNestAndExistsAnswersWithoutThrowing) {
  const std::string path = file("groups.h5");
  {
    File f = File::create(path);
    Group b = f.createGroup("a/b");  // creates a, then b
    EXPECT_EQ(b.objectPath(), "/a/b");
    b.createGroup("c").setAttribute("depth", 3);
    const double x = 1;
    b.writeDataset("x", &x, {1});
    EXPECT_TRUE(f.exists("a"));
    EXPECT_TRUE(f.exists("a/b/c"));
    EXPECT_TRUE(f.exists("/a/b/x"));
    EXPECT_TRUE(b.exists("c"));
    EXPECT_FALSE(f.exists("nope"));
    EXPECT_FALSE(f.exists("nope/deeper/still"));  // missing intermediate: false, not an error
    EXPECT_FALSE(f.exists("a/b/x/under_a_dataset"));
    EXPECT_THROW(f.createGroup("a/b"), IoError);  // already exists
    f.commit();
  }
  const File f = File::openReadOnly(path);
  EXPECT_EQ(f.openGroup("a/b/c").readAttributeInt("depth"), 3);
  EXPECT_EQ(f.openGroup("a").openGroup("b").childNames(), (std::vector<std::string>{"c", "x"}));
}

// ---- independent readers ----

TEST_F(H5Test, H5pySeesTheSameShapesValuesAndStrings) {
  if (run("/usr/bin/python3 -c 'import h5py, numpy' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 cannot import h5py";
  const std::string path = file("out.h5");
  writeReferenceFile(path);

  // the reader prints key=value lines; strings as UTF-8 hex so the locale cannot interfere
  const std::string script = file("check.py");
  std::ofstream(script) << R"PY(
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], 'r')
def out(k, v): print(f"{k}={v}")
def hx(s): return s.encode('utf-8').hex()
q = f['trajectory/q']
out('q.shape', q.shape); out('q.maxshape', q.maxshape); out('q.chunks', q.chunks)
out('q.dtype', q.dtype); out('q.sum', repr(float(np.sum(q[...], dtype=np.float64))))
out('q.last', repr(q[-1].tolist()))
out('q.units', type(q.attrs['units']).__name__ + ':' + q.attrs['units'])
out('m3.shape', f['trajectory/m3'].shape)
out('m3.sum', repr(float(np.sum(f['trajectory/m3'][...]))))
out('scalar', repr(float(f['trajectory/scalar'][()])))
out('empty.shape', f['trajectory/empty'].shape)
sp = f['trajectory/special'][...]
out('special.bits', ','.join('%016x' % b for b in sp.view(np.uint64)))
out('ints', f['ints'].dtype.name + ':' + repr(f['ints'][...].tolist()))
out('longs', repr(f['meta/longs'][...].tolist()))
out('name', type(f.attrs['name']).__name__ + ':' + hx(f.attrs['name']))
out('labels', ','.join(type(s).__name__ + ':' + hx(s) for s in f.attrs['labels']))
out('flag', f.attrs['flag'].dtype.name + ':' + str(int(f.attrs['flag'])))
out('big', f.attrs['big'].dtype.name + ':' + str(int(f.attrs['big'])))
j = f['joints']
out('joints.encoding', h5py.check_string_dtype(j.dtype).encoding)
out('joints', ','.join(type(s).__name__ + ':' + hx(s) for s in j.asstr()[...]))
u = f['urdf'].asstr()[()]
out('urdf', type(u).__name__ + ':' + hx(u))
out('time.shape', f['trajectory/time'].shape); out('time.chunks', f['trajectory/time'].chunks)
)PY";
  std::string text;
  ASSERT_EQ(run("/usr/bin/python3 '" + script + "' '" + path + "' 2>&1", &text), 0) << text;
  std::map<std::string, std::string> got;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) got[line.substr(0, eq)] = line.substr(eq + 1);
  }
  const auto hex = [](const std::string& s) {
    std::string h;
    char b[3];
    for (unsigned char c : s) {
      std::snprintf(b, sizeof b, "%02x", c);
      h += b;
    }
    return h;
  };

  // the sum of the trajectory computed here, exactly (dyadic values)
  double sum = 0;
  double row[4];
  for (int t = 0; t < kRows; ++t) {
    trajectoryRow(t, row);
    for (double v : row) sum += v;
  }
  std::ostringstream sum_repr;
  sum_repr.precision(17);
  sum_repr << sum;
  EXPECT_EQ(got["q.shape"], "(1000, 4)");
  EXPECT_EQ(got["q.maxshape"], "(None, 4)");
  EXPECT_EQ(got["q.chunks"], "(256, 4)");
  EXPECT_EQ(got["q.dtype"], "float64");
  EXPECT_EQ(got["q.sum"], sum_repr.str() + ".0");  // python repr of an integral float
  EXPECT_EQ(got["q.last"], "[249.75, 1249.75, 2249.75, 3249.75]");
  EXPECT_EQ(got["q.units"], "str:rad");
  EXPECT_EQ(got["m3.shape"], "(2, 3, 5)");
  EXPECT_EQ(got["m3.sum"], "-35.625");  // sum_{i<30} (i/8 - 3) = 435/8 - 90
  EXPECT_EQ(got["scalar"], "6.02214076e+23");
  EXPECT_EQ(got["empty.shape"], "(0, 3)");
  std::string special_bits;
  for (std::uint64_t b : bits(kSpecial)) {
    char buf[20];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(b));
    special_bits += (special_bits.empty() ? "" : ",") + std::string(buf);
  }
  EXPECT_EQ(got["special.bits"], special_bits);
  EXPECT_EQ(got["ints"], "int64:[[-2147483648, -1, 0], [1, 2, 2147483647]]");
  EXPECT_EQ(got["longs"], "[-9223372036854775808, -1, 9223372036854775807]");
  EXPECT_EQ(got["name"], "str:" + hex(kUtf8Name));
  EXPECT_EQ(got["labels"], "str:" + hex("x") + ",str:" + hex("y") + ",str:" + hex("\xE2\x88\x82z"));
  EXPECT_EQ(got["flag"], "uint8:1");
  EXPECT_EQ(got["big"], "int64:9007199254740993");
  EXPECT_EQ(got["joints.encoding"], "utf-8");
  EXPECT_EQ(got["joints"], "str:" + hex(kJoints[0]) + ",str:" + hex(kJoints[1]) + ",str:");
  EXPECT_EQ(got["urdf"], "str:" + hex(kUrdf));
  EXPECT_EQ(got["time.shape"], "(25,)");
  EXPECT_EQ(got["time.chunks"], "(7,)");
}

TEST_F(H5Test, ReadsFilesWrittenByH5py) {
  if (run("/usr/bin/python3 -c 'import h5py, numpy' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 cannot import h5py";
  // other types than ours: fixed-length strings, float32, int16, h5py's own string attributes
  const std::string path = file("from_h5py.h5");
  const std::string script = file("write.py");
  std::ofstream(script) << R"PY(
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], 'w') as f:
    f.attrs['fixed'] = np.bytes_(b'abc')
    f.attrs['text'] = 'caf\u00e9'
    f.attrs['gains'] = np.array([0.5, 2.0], dtype=np.float32)
    f['f32'] = np.arange(6, dtype=np.float32).reshape(2, 3) / 4
    f['i16'] = np.array([-3, 7], dtype=np.int16)
    f['names'] = np.array([b'left', b'right_arm'], dtype='S9')
    f.create_group('plan/segment_0').attrs['duration'] = 1.5
)PY";
  std::string text;
  ASSERT_EQ(run("/usr/bin/python3 '" + script + "' '" + path + "' 2>&1", &text), 0) << text;
  const File f = File::openReadOnly(path);
  EXPECT_EQ(f.readAttributeString("fixed"), "abc");
  EXPECT_EQ(f.readAttributeString("text"), "caf\xC3\xA9");
  EXPECT_EQ(f.readAttributeDoubles("gains"), (std::vector<double>{0.5, 2.0}));
  std::vector<std::size_t> dims;
  EXPECT_EQ(f.readDoubles("f32", &dims), (std::vector<double>{0, 0.25, 0.5, 0.75, 1, 1.25}));
  EXPECT_EQ(dims, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(f.readInts("i16"), (std::vector<long long>{-3, 7}));
  EXPECT_EQ(f.readStrings("names"), (std::vector<std::string>{"left", "right_arm"}));
  EXPECT_EQ(f.openGroup("plan/segment_0").readAttributeDouble("duration"), 1.5);
}

TEST_F(H5Test, H5dumpReadsTheHeader) {
  if (run("command -v h5dump >/dev/null 2>&1") != 0) GTEST_SKIP() << "h5dump not installed";
  const std::string path = file("out.h5");
  writeReferenceFile(path);
  std::string text;
  ASSERT_EQ(run("h5dump -H '" + path + "' 2>&1", &text), 0) << text;
  EXPECT_NE(text.find("DATASET \"q\""), std::string::npos) << text;
  EXPECT_NE(text.find("( 1000, 4 ) / ( H5S_UNLIMITED, 4 )"), std::string::npos) << text;
  EXPECT_NE(text.find("CSET H5T_CSET_UTF8"), std::string::npos) << text;
}

// ---- temp-then-rename ----

TEST_F(H5Test, FinalPathAppearsOnlyAtCommit) {
  const std::string path = file("run.h5");
  File f = File::create(path);
  const double x[2] = {1, 2};
  f.writeDataset("x", x, {2});
  // while open: only the temporary file exists
  EXPECT_FALSE(fs::exists(path));
  const std::vector<std::string> during = listing();
  ASSERT_EQ(during.size(), 1u);
  EXPECT_EQ(during[0].rfind("run.h5.part-", 0), 0u) << during[0];
  f.commit();
  // after commit: only the final file
  EXPECT_TRUE(f.committed());
  EXPECT_EQ(listing(), std::vector<std::string>{"run.h5"});
  EXPECT_EQ(File::openReadOnly(path).readDoubles("x"), (std::vector<double>{1, 2}));
  EXPECT_THROW(f.commit(), IoError);  // only once
}

TEST_F(H5Test, FileDestroyedWithoutCommitLeavesNothing) {
  const std::string path = file("abandoned.h5");
  try {
    File f = File::create(path);
    AppendableDataset a = f.createAppendable("a", {3});
    const double row[3] = {1, 2, 3};
    for (int i = 0; i < 300; ++i) a.append(row);
    EXPECT_EQ(listing().size(), 1u);
    throw std::runtime_error("simulation failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_TRUE(listing().empty());
  // an early return without commit, too
  { File g = File::create(path); }
  EXPECT_TRUE(listing().empty());
}

TEST_F(H5Test, ExistingFileSurvivesAnAbandonedWrite) {
  const std::string path = file("result.h5");
  {
    File f = File::create(path);
    f.setAttribute("version", 1);
    f.commit();
  }
  const std::string before = slurp(path);
  try {
    File f = File::create(path);
    f.setAttribute("version", 2);
    EXPECT_EQ(File::openReadOnly(path).readAttributeInt("version"), 1);  // old file still there
    throw std::runtime_error("abandon");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(File::openReadOnly(path).readAttributeInt("version"), 1);
  EXPECT_EQ(slurp(path), before);
  EXPECT_EQ(listing(), std::vector<std::string>{"result.h5"});
  // a committed rewrite replaces it
  {
    File f = File::create(path);
    f.setAttribute("version", 2);
    f.commit();
  }
  EXPECT_EQ(File::openReadOnly(path).readAttributeInt("version"), 2);
  EXPECT_EQ(listing(), std::vector<std::string>{"result.h5"});
}

TEST_F(H5Test, FailedRenameLeavesNoTemporaryFile) {
  // the final path is a non-empty directory: everything works until the rename
  const std::string path = file("taken.h5");
  fs::create_directory(path);
  std::ofstream(file("taken.h5/keep")) << "x";
  {
    File f = File::create(path);
    f.setAttribute("x", 1.0);
    const std::string msg = ioErrorOf([&] { f.commit(); });
    EXPECT_EQ(msg.rfind(path + ": cannot rename temporary file ", 0), 0u) << msg;
    EXPECT_FALSE(f.committed());
  }
  EXPECT_EQ(listing(), std::vector<std::string>{"taken.h5"});
  EXPECT_TRUE(fs::exists(file("taken.h5/keep")));
}

// Objects are made with HDF5's default creation lists, which record each object's modification
// time (4 bytes, whole seconds, in its header): two runs more than a second apart give files of the
// same size whose bytes differ only there, at most 4 bytes per object.
TEST_F(H5Test, IdenticalRunsDifferOnlyInTheObjectTimes) {
  writeReferenceFile(file("a.h5"));
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  writeReferenceFile(file("b.h5"));
  const std::string a = slurp(file("a.h5")), b = slurp(file("b.h5"));
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differing += a[i] != b[i];
  // the objects of the file (groups and datasets, the root among them)
  const rnsim::h5::Handle fid(H5Fopen(file("a.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  std::size_t objects = 0;
  ASSERT_GE(H5Ovisit2(
                fid.get(), H5_INDEX_NAME, H5_ITER_NATIVE,
                [](hid_t, const char*, const H5O_info_t*, void* data) -> herr_t {
                  ++*static_cast<std::size_t*>(data);
                  return 0;
                },
                &objects, H5O_INFO_BASIC),
            0);
  EXPECT_GE(objects, 10u);
  EXPECT_GT(differing, 0u) << "no object time recorded";
  EXPECT_LE(differing, 4 * objects);
}

// ---- lifetime: objects outliving commit or their File are inert, never a crash ----

TEST_F(H5Test, ObjectsUsedAfterCommitThrowNamingTheFile) {
  const std::string path = file("life.h5");
  Group g;
  Dataset d;
  AppendableDataset a;
  {
    File f = File::create(path);
    g = f.createGroup("g");
    const double x = 1;
    d = g.writeDataset("x", &x, {});
    a = g.createAppendable("a", {2}, "m");
    const double row[2] = {5, 6};
    a.append(row);  // still buffered at commit
    f.commit();
    try {
      g.setAttribute("late", 1.0);
      ADD_FAILURE() << "no throw";
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("committed"), std::string::npos) << e.what();
    }
    EXPECT_THROW(a.append(row), IoError);
    EXPECT_THROW(d.dims(), IoError);
    EXPECT_THROW(f.createGroup("h"), IoError);
  }
  // the File is gone; these still exist and must be harmless
  EXPECT_THROW(g.openGroup("x"), IoError);
  EXPECT_THROW(a.flush(), IoError);
  EXPECT_EQ(a.rows(), 1u);
  const File r = File::openReadOnly(path);
  EXPECT_EQ(r.readDoubles("g/a"), (std::vector<double>{5, 6}));  // flushed by commit
  EXPECT_EQ(r.openDataset("g/a").units(), "m");
}

TEST_F(H5Test, GroupsOutlivingAnAbandonedFileAreHarmless) {
  const std::string path = file("outlive.h5");
  Group g;
  {
    File f = File::create(path);
    g = f.createGroup("g");
  }
  EXPECT_THROW(g.setAttribute("x", 1.0), IoError);
  EXPECT_TRUE(listing().empty());
  g = Group();  // destroying it after its file is fine
  EXPECT_THROW(g.childNames(), IoError);
}

TEST_F(H5Test, AppendableDestroyedBeforeCommitIsFlushed) {
  const std::string path = file("flush.h5");
  {
    File f = File::create(path);
    {
      AppendableDataset a = f.createAppendable("a", {2, 2}, "", 100);
      const double row[4] = {1, 2, 3, 4};
      for (int i = 0; i < 5; ++i) a.append(row);  // fewer rows than a chunk
    }
    f.commit();
  }
  std::vector<std::size_t> dims;
  const std::vector<double> v = File::openReadOnly(path).readDoubles("a", &dims);
  EXPECT_EQ(dims, (std::vector<std::size_t>{5, 2, 2}));
  ASSERT_EQ(v.size(), 20u);
  EXPECT_EQ(v[16], 1.0);
  EXPECT_EQ(v[19], 4.0);
}

TEST_F(H5Test, AppendableIntegersAreStoredAsIntegers) {
  const std::string path = file("ints.h5");
  {
    File f = File::create(path);
    AppendableDataset a = f.createAppendable("events", {}, "1", 4, /*integers=*/true);
    for (const double v : {0.0, 1.0, 3.0, 0.0, 4.0, -2.0}) a.append(&v);
    f.commit();
  }
  EXPECT_EQ(File::openReadOnly(path).readInts("events"), (std::vector<long long>{0, 1, 3, 0, 4, -2}));
  // stored as an integer type, not as doubles (h5py reads int64), seen through HDF5 itself
  const rnsim::h5::Handle fid(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  const rnsim::h5::Handle d(H5Dopen2(fid.get(), "events", H5P_DEFAULT));
  const rnsim::h5::Handle t(H5Dget_type(d.get()));
  EXPECT_EQ(H5Tget_class(t.get()), H5T_INTEGER);
  EXPECT_EQ(H5Tget_size(t.get()), 8u);
}

// createFixedRows: the rows appended read back exactly as through createAppendable, in the
// layout it promises (HDF5's own view: shape = maximum shape, contiguous whatever the size,
// no chunks), also when more rows than its buffer holds are written in pieces; appending too
// many rows or too few is an error that names the dataset, and nothing appears under the name.
TEST_F(H5Test, FixedRowsEqualTheAppendableRowsAndAreContiguous) {
  const std::string path = file("fixed.h5");
  // more scalar rows than one buffer holds: written in three pieces
  const std::size_t big_rows = 2 * (Group::kFixedRowsBufferBytes / sizeof(double)) + 5;
  std::vector<double> big(big_rows);
  for (std::size_t i = 0; i < big_rows; ++i) big[i] = 0.5 * static_cast<double>(i) - 7.0;
  {
    File f = File::create(path);
    AppendableDataset grown = f.createAppendable("grown", {4}, "rad");
    AppendableDataset fixed = f.createFixedRows("fixed", {4}, kRows, "rad");
    AppendableDataset small = f.createFixedRows("small", {2, 3}, 5, "m");
    AppendableDataset large = f.createFixedRows("large", {}, big_rows, "s");
    AppendableDataset ints = f.createFixedRows("ints", {}, 4, "1", /*integers=*/true);
    AppendableDataset none = f.createFixedRows("none", {3}, 0, "m");
    double row[6];
    for (int t = 0; t < kRows; ++t) {
      trajectoryRow(t, row);
      grown.append(row);
      fixed.append(row);
    }
    for (int t = 0; t < 5; ++t) {
      for (int k = 0; k < 6; ++k) row[k] = 10.0 * t + k;
      small.append(row);
    }
    large.appendRows(big.data(), 3);  // blocks that straddle the buffer's end
    large.appendRows(big.data() + 3, big_rows - 10);
    large.appendRows(big.data() + big_rows - 7, 7);
    for (const double v : {3.0, -1.0, 0.0, 4.0}) ints.append(&v);
    EXPECT_EQ(fixed.rows(), static_cast<std::size_t>(kRows));
    EXPECT_EQ(none.rows(), 0u);
    f.commit();
  }
  {
    const File f = File::openReadOnly(path);
    std::vector<std::size_t> dims, grown_dims;
    const std::vector<double> fixed = f.readDoubles("fixed", &dims);
    EXPECT_EQ(bits(fixed), bits(f.readDoubles("grown", &grown_dims)));
    EXPECT_EQ(dims, grown_dims);
    EXPECT_EQ(dims, (std::vector<std::size_t>{kRows, 4}));
    double row[4];
    trajectoryRow(kRows - 1, row);
    EXPECT_EQ(std::vector<double>(fixed.end() - 4, fixed.end()), std::vector<double>(row, row + 4));
    const std::vector<double> small = f.readDoubles("small", &dims);
    EXPECT_EQ(dims, (std::vector<std::size_t>{5, 2, 3}));
    ASSERT_EQ(small.size(), 30u);
    EXPECT_EQ(small[0], 0.0);
    EXPECT_EQ(small[29], 45.0);
    EXPECT_EQ(bits(f.readDoubles("large", &dims)), bits(big));
    EXPECT_EQ(dims, std::vector<std::size_t>{big_rows});
    EXPECT_EQ(f.readInts("ints"), (std::vector<long long>{3, -1, 0, 4}));
    EXPECT_EQ(f.readDoubles("none", &dims).size(), 0u);
    EXPECT_EQ(dims, (std::vector<std::size_t>{0, 3}));
    EXPECT_EQ(f.openDataset("fixed").units(), "rad");
  }
  // the layout, as HDF5 itself reports it (the file closed above: HDF5 opens it again with other
  // access properties)
  const rnsim::h5::Handle fid(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  auto layout = [&](const char* name, std::vector<hsize_t>* maxdims) {
    const rnsim::h5::Handle d(H5Dopen2(fid.get(), name, H5P_DEFAULT));
    const rnsim::h5::Handle dcpl(H5Dget_create_plist(d.get()));
    const rnsim::h5::Handle space(H5Dget_space(d.get()));
    std::vector<hsize_t> cur(3, 0);
    maxdims->assign(3, 0);
    H5Sget_simple_extent_dims(space.get(), cur.data(), maxdims->data());
    cur.resize(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space.get())));
    maxdims->resize(cur.size());
    EXPECT_EQ(*maxdims, cur) << name;  // not extendible
    return H5Pget_layout(dcpl.get());
  };
  std::vector<hsize_t> maxdims;
  EXPECT_EQ(layout("fixed", &maxdims), H5D_CONTIGUOUS);
  EXPECT_EQ(layout("large", &maxdims), H5D_CONTIGUOUS);
  EXPECT_EQ(layout("small", &maxdims), H5D_CONTIGUOUS);  // 240 bytes
  EXPECT_EQ(layout("ints", &maxdims), H5D_CONTIGUOUS);
  EXPECT_EQ(layout("none", &maxdims), H5D_CONTIGUOUS);
  {
    const rnsim::h5::Handle d(H5Dopen2(fid.get(), "grown", H5P_DEFAULT));
    const rnsim::h5::Handle dcpl(H5Dget_create_plist(d.get()));
    EXPECT_EQ(H5Pget_layout(dcpl.get()), H5D_CHUNKED);
  }
  // exactly the data: no unfilled chunk tail
  const rnsim::h5::Handle d(H5Dopen2(fid.get(), "fixed", H5P_DEFAULT));
  EXPECT_EQ(H5Dget_storage_size(d.get()), hsize_t{kRows} * 4 * sizeof(double));
}

TEST_F(H5Test, FixedRowsRefuseTooManyRowsAndTooFew) {
  const std::string path = file("fixed_rows.h5");
  {
    File f = File::create(path);
    AppendableDataset a = f.createFixedRows("trajectory/a", {2}, 3);
    const double row[6] = {1, 2, 3, 4, 5, 6};
    a.appendRows(row, 2);
    std::string msg = ioErrorOf([&] { a.appendRows(row, 2); });
    EXPECT_NE(msg.find("dataset /trajectory/a"), std::string::npos) << msg;
    EXPECT_NE(msg.find("more rows than the 3"), std::string::npos) << msg;
    EXPECT_EQ(a.rows(), 2u);  // the refused rows were not taken
    msg = ioErrorOf([&] { f.commit(); });  // 2 of 3 rows
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("only 2 of its 3 rows"), std::string::npos) << msg;
    a.append(row);
    msg = ioErrorOf([&] { a.append(row); });
    EXPECT_NE(msg.find("more rows than the 3"), std::string::npos) << msg;
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(listing().empty());
  // too few rows, and the dataset object destroyed before the commit: the commit still refuses
  {
    File f = File::create(path);
    {
      AppendableDataset a = f.createFixedRows("a", {}, 4);
      const double v = 1.0;
      a.append(&v);
    }
    const std::string msg = ioErrorOf([&] { f.commit(); });
    EXPECT_NE(msg.find("dataset /a: only 1 of its 4 rows"), std::string::npos) << msg;
  }
  EXPECT_FALSE(fs::exists(path));
}

// Appending, counted with malloc (tests/support/alloc_counter.hpp; bench/README.md, "Allocations,
// counted with malloc"): rnsim's code allocates nothing, HDF5 does, in H5Dwrite, and only while its
// chunk cache fills and when the chunk index grows. Found with a gdb breakpoint on malloc inside
// the counted loop; measured with HDF5 1.10.8 (Debian 12), 64-row chunks of 6 doubles:
//   - each new chunk: 2 mallocs, its 3 KiB buffer and its cache entry (H5FL_blk_malloc,
//     H5FL_reg_calloc under H5D__write), held by the 1 MiB default chunk cache. Once it holds
//     1 MiB / 3080 B = 340 chunks it evicts, the free lists hand the freed blocks back, and new
//     chunks cost nothing;
//   - once, on the first flushes: 39 (the chunk B-tree's root, free-list heads, selection
//     iterators);
//   - the chunk B-tree splits a node now and then: 3 mallocs each (H5B_insert -> H5B_create).
// First 10,000 appends to a new dataset: 351 mallocs (2 x 156 chunks + 39); 10,000 appends
// past 400 chunks: 12 (B-tree splits only).
TEST_F(H5Test, AppendAllocatesOnlyInHdf5sChunkCacheAndChunkIndex) {
  ASSERT_TRUE(rnsim::bench::countsMalloc());
  File f = File::create(file("alloc.h5"));
  const std::size_t chunk_rows = 64;
  AppendableDataset a = f.createAppendable("a", {6}, "rad", chunk_rows);
  double row[6] = {0, 1, 2, 3, 4, 5};
  // 10000 rows cross 156 chunk flushes (H5Dset_extent + H5Dwrite each)
  const unsigned long flushes = 10001 / chunk_rows;
  const rnsim::bench::AllocScope scope;
  for (int i = 0; i < 10000; ++i) {
    row[0] = i;
    a.append(row);
  }
  a.appendRows(row, 1);
  const rnsim::bench::AllocCount first = scope.sinceStart();
  EXPECT_EQ(first.operator_new, 0u) << "operator new calls while appending";
  EXPECT_LE(first.malloc, 2 * flushes + 40) << "first 10,000 appends (measured 351)";

  // past 400 chunks the cache is full: only the chunk index still allocates
  for (std::size_t i = 10001; i < 400 * chunk_rows; ++i) a.append(row);
  const rnsim::bench::AllocScope steady;
  for (int i = 0; i < 10000; ++i) {
    row[0] = i;
    a.append(row);
  }
  const rnsim::bench::AllocCount later = steady.sinceStart();
  EXPECT_EQ(later.operator_new, 0u) << "operator new calls while appending";
  EXPECT_LE(later.malloc, 16u) << "10,000 appends with a full chunk cache (measured 12)";
  f.commit();
  EXPECT_EQ(File::openReadOnly(file("alloc.h5")).openDataset("a").dims(),
            (std::vector<std::size_t>{400 * chunk_rows + 10000, 6}));
}

// ---- errors name the file and the object ----

TEST_F(H5Test, CreateInMissingDirectoryNamesThePath) {
  const std::string path = file("no/such/dir/out.h5");
  const std::string msg = ioErrorOf([&] { File::create(path); });
  EXPECT_EQ(msg.rfind(path + ": cannot create file", 0), 0u) << msg;
  EXPECT_NE(msg.find("No such file or directory"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

TEST_F(H5Test, OpeningATextFileNamesThePath) {
  const std::string path = file("notes.txt");
  std::ofstream(path) << "not an HDF5 file\n";
  const std::string msg = ioErrorOf([&] { File::openReadOnly(path); });
  EXPECT_EQ(msg.rfind(path + ": cannot open file", 0), 0u) << msg;
  EXPECT_NE(msg.find("signature"), std::string::npos) << msg;  // innermost HDF5 message
  const std::string missing = file("missing.h5");
  const std::string msg2 = ioErrorOf([&] { File::openReadOnly(missing); });
  EXPECT_EQ(msg2.rfind(missing + ": cannot open file", 0), 0u) << msg2;
}

TEST_F(H5Test, ReadingMissingObjectsNamesThem) {
  const std::string path = file("out.h5");
  {
    File f = File::create(path);
    f.createGroup("trajectory");
    const double x = 1;
    f.writeDataset("trajectory/x", &x, {});
    f.commit();
  }
  const File f = File::openReadOnly(path);
  std::string msg = ioErrorOf([&] { f.readDoubles("/trajectory/nope"); });
  EXPECT_EQ(msg.rfind(path + ": cannot open dataset /trajectory/nope: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("doesn't exist"), std::string::npos) << msg;
  msg = ioErrorOf([&] { f.openGroup("trajectory").readString("nope"); });
  EXPECT_NE(msg.find("/trajectory/nope"), std::string::npos) << msg;
  msg = ioErrorOf([&] { f.readAttributeDouble("nope"); });
  EXPECT_NE(msg.find("attribute nope of /"), std::string::npos) << msg;
  msg = ioErrorOf([&] { f.openGroup("missing_group"); });
  EXPECT_NE(msg.find("group /missing_group"), std::string::npos) << msg;
  // wrong kind of data
  msg = ioErrorOf([&] { f.readInts("trajectory/x"); });
  EXPECT_NE(msg.find("not an integer"), std::string::npos) << msg;
  msg = ioErrorOf([&] { f.readStrings("trajectory/x"); });
  EXPECT_NE(msg.find("not a string"), std::string::npos) << msg;
  // writing into a read-only file
  File rw = File::openReadOnly(path);
  msg = ioErrorOf([&] { rw.setAttribute("x", 1.0); });
  EXPECT_NE(msg.find("read-only"), std::string::npos) << msg;
  EXPECT_THROW(rw.commit(), IoError);
}

TEST_F(H5Test, WriteErrorsNameTheObject) {
  const std::string path = file("out.h5");
  File f = File::create(path);
  Group traj = f.createGroup("trajectory");
  const double t[3] = {0, 1, 2};
  traj.writeDataset("time", t, {3}, "s");
  std::string msg = ioErrorOf([&] { traj.writeDataset("time", t, {3}, "s"); });
  EXPECT_EQ(msg.rfind(path + ": cannot create dataset /trajectory/time: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("exists"), std::string::npos) << msg;
  // strings must be UTF-8 without NUL, so that every reader decodes them
  msg = ioErrorOf([&] { f.setAttribute("latin1", std::string("r\xE9sum\xE9")); });
  EXPECT_NE(msg.find("not valid UTF-8"), std::string::npos) << msg;
  msg = ioErrorOf([&] { f.writeString("nul", std::string("a\0b", 3)); });
  EXPECT_NE(msg.find("NUL"), std::string::npos) << msg;
  msg = ioErrorOf([&] { f.createAppendable("bad", {0}); });
  EXPECT_NE(msg.find("dataset /bad"), std::string::npos) << msg;
  // the failures above left the file usable
  f.commit();
  EXPECT_EQ(File::openReadOnly(path).readDoubles("trajectory/time"),
            (std::vector<double>{0, 1, 2}));
}

// utf8Problem (engine/utf8.hpp) skips ASCII eight bytes at a time: an offender is found at every
// offset, before, inside and after a word, and valid multibyte characters pass there too
TEST(Utf8, FindsTheFirstOffenderAtEveryOffset) {
  for (std::size_t len = 1; len <= 40; ++len) {
    for (std::size_t k = 0; k < len; ++k) {
      std::string s(len, 'a');
      s[k] = '\0';
      Utf8Problem bad = utf8Problem(s);
      EXPECT_EQ(bad.at, k) << len;
      EXPECT_TRUE(bad.nul);
      s[k] = '\xFF';  // never valid in UTF-8
      bad = utf8Problem(s);
      EXPECT_EQ(bad.at, k) << len;
      EXPECT_FALSE(bad.nul);
      s[k] = '\x80';  // a continuation byte without its lead
      EXPECT_EQ(utf8Problem(s).at, k) << len;
      s[k] = '\x7F';  // the largest ASCII byte
      EXPECT_FALSE(utf8Problem(s)) << len;
      // "é" (U+00E9) in place of byte k, then a NUL after it
      std::string t = s.substr(0, k) + "\xC3\xA9" + s.substr(k + 1);
      EXPECT_FALSE(utf8Problem(t)) << len << " " << k;
      t += std::string(k, 'b') + '\0';
      EXPECT_EQ(utf8Problem(t).at, t.size() - 1) << len << " " << k;
      // a lead byte cut off by the end of the text
      EXPECT_EQ(utf8Problem(s.substr(0, k) + "\xC3").at, k) << len;
    }
  }
}

TEST_F(H5Test, EmptyObjectsThrowInsteadOfCrashing) {
  File f;
  Group g;
  Dataset d;
  AppendableDataset a;
  EXPECT_THROW(f.commit(), IoError);
  EXPECT_THROW(g.createGroup("x"), IoError);
  EXPECT_THROW(d.dims(), IoError);
  const double row = 0;
  EXPECT_THROW(a.append(&row), IoError);
  EXPECT_EQ(f.path(), "");
  // a moved-from File is empty too, and the moved-to one still commits
  File g1 = File::create(file("moved.h5"));
  File g2 = std::move(g1);
  EXPECT_THROW(g1.commit(), IoError);  // NOLINT(bugprone-use-after-move)
  g2.commit();
  EXPECT_TRUE(fs::exists(file("moved.h5")));
}

}  // namespace
