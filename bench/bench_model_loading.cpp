// Model loading against the length of a chain: parseUrdfString (XML, the iterative tree walk,
// fixed-joint merging, finalizeModel) on serial chains of 1,000 to 100,000 moving joints, and as
// the baseline in the same run tinyxml2's parse of the same text alone. Prints the medians, the
// time per joint and the ratios: loading is linear when the time per joint stays flat (ratio
// to the 1,000-joint chain near 1) and XML parsing is a fixed share of it.
//
//   build/bench/bench_model_loading            (about 10 s)
#include <tinyxml2.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/urdf.hpp"
#include "bench/bench_stats.hpp"

namespace {

// a serial chain: base, then n links on revolute joints, every tenth joint followed by a fixed
// tool-style link (so fixed-joint merging is exercised too)
std::string chain(int n) {
  std::string t = "<robot name=\"chain\">\n<link name=\"base\"><inertial><mass value=\"100\"/>"
                  "<inertia ixx=\"10\" ixy=\"0\" ixz=\"0\" iyy=\"10\" iyz=\"0\" izz=\"10\"/></inertial></link>\n";
  std::string parent = "base";
  for (int k = 0; k < n; ++k) {
    const std::string l = "l" + std::to_string(k);
    t += "<link name=\"" + l + "\"><inertial><origin xyz=\"0 0 0.05\"/><mass value=\"0.1\"/>"
         "<inertia ixx=\"1e-4\" ixy=\"0\" ixz=\"0\" iyy=\"1e-4\" iyz=\"0\" izz=\"1e-4\"/></inertial></link>\n";
    t += "<joint name=\"j" + std::to_string(k) + "\" type=\"revolute\"><parent link=\"" + parent +
         "\"/><child link=\"" + l + "\"/><origin xyz=\"0 0 0.1\" rpy=\"0 0.1 0\"/><axis xyz=\"" +
         (k % 2 ? "0 1 0" : "1 0 0") + "\"/><limit lower=\"-3\" upper=\"3\" effort=\"10\" velocity=\"1\"/></joint>\n";
    parent = l;
    if (k % 10 == 9) {
      const std::string f = "f" + std::to_string(k);
      t += "<link name=\"" + f + "\"><inertial><mass value=\"0.01\"/><inertia ixx=\"1e-6\" ixy=\"0\" ixz=\"0\" "
           "iyy=\"1e-6\" iyz=\"0\" izz=\"1e-6\"/></inertial></link>\n<joint name=\"fx" + std::to_string(k) +
           "\" type=\"fixed\"><parent link=\"" + parent + "\"/><child link=\"" + f + "\"/><origin xyz=\"0 0 0.02\"/></joint>\n";
      parent = f;
    }
  }
  return t + "</robot>\n";
}

template <class F>
double seconds(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

using rnsim::bench::median;

}  // namespace

int main() {
  const std::vector<int> sizes = {1000, 10000, 100000};
  std::printf("%8s %12s %12s %14s %12s %10s\n", "joints", "load (s)", "xml (s)", "load/joint (us)",
              "vs 1000", "load/xml");
  double per_joint_1000 = 0.0;
  for (const int n : sizes) {
    const std::string text = chain(n);
    std::vector<double> load, xml;
    const int reps = n >= 100000 ? 3 : 7;
    for (int r = 0; r < reps; ++r) {  // interleaved: the baseline and the load alternate
      xml.push_back(seconds([&] {
        tinyxml2::XMLDocument doc;
        doc.Parse(text.c_str(), text.size());
      }));
      load.push_back(seconds([&] {
        const rnsim::Model m = rnsim::parseUrdfString(text, "chain");
        if (m.njoints != n) std::abort();
      }));
    }
    const double tl = median(load), tx = median(xml), pj = tl / n;
    if (n == sizes.front()) per_joint_1000 = pj;
    std::printf("%8d %12.4f %12.4f %14.3f %12.2f %10.2f\n", n, tl, tx, 1e6 * pj, pj / per_joint_1000, tl / tx);
  }
  return 0;
}
