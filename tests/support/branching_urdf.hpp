#pragma once
// Test models: an arm branching off a non-base link, a prismatic, a mimic, a general-axis joint,
// a fixed link with a joint below it, and a chain of the same size (found by a probe review).
#include <string>

namespace rnsim::probe {

inline std::string inertial(double m, const char* com) {
  return std::string("<inertial><origin xyz=\"") + com + "\" rpy=\"0 0 0\"/><mass value=\"" + std::to_string(m) +
         "\"/><inertia ixx=\"0.05\" ixy=\"0.004\" ixz=\"-0.003\" iyy=\"0.06\" iyz=\"0.002\" izz=\"0.04\"/></inertial>";
}
inline std::string joint(const std::string& name, const char* type, const std::string& parent, const std::string& child,
                  const char* xyz, const char* rpy, const char* axis, const std::string& extra = "") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" + child +
         "\"/><origin xyz=\"" + xyz + "\" rpy=\"" + rpy + "\"/><axis xyz=\"" + axis +
         "\"/><limit lower=\"-2\" upper=\"2\" effort=\"100\" velocity=\"2\"/>" + extra + "</joint>\n";
}
inline std::string link(const std::string& name, double m, const char* com) {
  return "<link name=\"" + name + "\">" + inertial(m, com) + "</link>\n";
}

// base -> A1 -> A2 -> {A3a -> A4a (prismatic), A3b (mimic of A2) -> A4b}; base -> B1 (general axis)
// -> B2 (locked) -> B3; base -> C1 (fixed) -> C2 (revolute off the fixed link)
inline std::string branchingUrdf() {
  std::string u = "<robot name=\"branching\">" + link("base", 300.0, "0.01 0.02 -0.01");
  u += joint("A1", "revolute", "base", "a1", "0.4 0 0", "0 1.5707963267948966 0", "0 0 1") + link("a1", 4.0, "0 0.02 0.1");
  u += joint("A2", "revolute", "a1", "a2", "0 0 0.3", "0.3 0 0", "0 1 0") + link("a2", 3.0, "0.01 0 0.12");
  u += joint("A3a", "revolute", "a2", "a3a", "0 0.1 0.25", "0 0 0.7", "1 0 0") + link("a3a", 2.0, "0 0.03 0.1");
  u += joint("A4a", "prismatic", "a3a", "a4a", "0 0 0.2", "0 0 0", "0 0 1") + link("a4a", 1.0, "0.02 0 0.05");
  u += joint("A3b", "revolute", "a2", "a3b", "0 -0.1 0.25", "0 0.4 0", "0 0 1", "<mimic joint=\"A2\" multiplier=\"-0.5\" offset=\"0.1\"/>") +
       link("a3b", 2.0, "0 -0.03 0.1");
  u += joint("A4b", "revolute", "a3b", "a4b", "0 0 0.2", "0 0 0", "0.6 0.8 0") + link("a4b", 1.5, "0.01 0.01 0.05");
  u += joint("B1", "revolute", "base", "b1", "-0.4 0.1 0", "0.2 -0.3 2.9", "0.267261 0.534522 0.801784") +
       link("b1", 4.0, "0 0.02 0.1");
  u += joint("B2", "revolute", "b1", "b2", "0 0 0.3", "0 0 0", "0 1 0") + link("b2", 3.0, "0.01 0 0.12");
  u += joint("B3", "revolute", "b2", "b3", "0 0 0.25", "0 0 0", "1 0 0") + link("b3", 2.0, "0 0.01 0.1");
  u += "<joint name=\"C0\" type=\"fixed\"><parent link=\"base\"/><child link=\"c1\"/><origin xyz=\"0 0.5 0\" rpy=\"0 0 0\"/></joint>\n" +
       link("c1", 1.0, "0 0 0.05");
  u += joint("C2", "continuous", "c1", "c2", "0 0 0.1", "0 0 0", "0 0 1") + link("c2", 1.0, "0.05 0 0.01");
  return u + "</robot>\n";
}

// a chain of n revolute joints
inline std::string chainUrdf(int n) {
  std::string u = "<robot name=\"chain\">" + link("base", 300.0, "0.01 0.02 -0.01");
  std::string parent = "base";
  for (int j = 0; j < n; ++j) {
    const std::string l = "l" + std::to_string(j);
    u += joint("j" + std::to_string(j), "revolute", parent, l, "0 0 0.2", "0.1 0.2 0", j % 2 ? "0 1 0" : "1 0 0") + link(l, 2.0, "0 0.01 0.1");
    parent = l;
  }
  return u + "</robot>\n";
}

}  // namespace rnsim::probe
