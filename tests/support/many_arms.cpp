#include "tests/support/many_arms.hpp"

#include <cmath>
#include <sstream>

namespace rnsim::test {

std::string manyArmUrdf(int arms) {
  std::ostringstream u;
  u.precision(17);
  auto inertial = [&](double mass, const char* com, double a, double b, double c) {
    u << "<inertial><origin xyz=\"" << com << "\" rpy=\"0 0 0\"/><mass value=\"" << mass << "\"/><inertia ixx=\"" << a
      << "\" ixy=\"" << 0.1 * a << "\" ixz=\"" << -0.05 * b << "\" iyy=\"" << b << "\" iyz=\"" << 0.08 * c << "\" izz=\"" << c
      << "\"/></inertial>";
  };
  u << "<robot name=\"many_arms_" << arms << "\"><link name=\"base\">";
  inertial(500.0, "0.01 -0.02 0.015", 80.0, 90.0, 100.0);
  u << "</link>\n";
  for (int a = 0; a < arms; ++a) {
    const double yaw = 2.0 * 3.141592653589793 * a / arms, z = 0.4 * ((a % 3) - 1);
    const std::string p = "a" + std::to_string(a) + "_";
    std::string parent = "base";
    for (int j = 0; j < 7; ++j) {
      const std::string link = p + "l" + std::to_string(j);
      u << "<joint name=\"" << p << "j" << j << "\" type=\"revolute\"><parent link=\"" << parent << "\"/><child link=\""
        << link << "\"/>";
      if (j == 0)
        u << "<origin xyz=\"" << 0.5 * std::cos(yaw) << " " << 0.5 * std::sin(yaw) << " " << z << "\" rpy=\"0 1.5707963267948966 "
          << yaw << "\"/>";
      else
        u << "<origin xyz=\"0 0 " << (j % 2 ? 0.32 : 0.28) << "\" rpy=\"0 0 0\"/>";
      u << "<axis xyz=\"" << (j % 2 ? "0 1 0" : "0 0 1") << "\"/><limit lower=\"-3\" upper=\"3\" effort=\"100\" velocity=\"2\"/></joint>";
      u << "<link name=\"" << link << "\">";
      inertial(6.0 - 0.6 * j, j % 2 ? "0.02 0.01 0.14" : "-0.01 0.03 0.12", 0.08 - 0.007 * j, 0.07 - 0.006 * j, 0.03 - 0.002 * j);
      u << "</link>\n";
      parent = link;
    }
  }
  u << "</robot>\n";
  return u.str();
}

}  // namespace rnsim::test
