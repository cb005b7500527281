#include "tests/support/fixture.hpp"

#include <algorithm>
#include <cstdlib>
#include <sstream>

#include "engine/error.hpp"
#include "engine/urdf.hpp"

namespace rnsim::test {

std::string sourcePath(const std::string& relative) {
  const char* env = std::getenv("RNSIM_SOURCE_DIR");
  return std::string(env ? env : RNSIM_SOURCE_DIR) + "/" + relative;
}

Model loadModel(const std::string& name) {
  const std::string path = name.find('/') == std::string::npos ? sourcePath("models/" + name) : name;
  try {
    return parseUrdfFile(path);
  } catch (const Error& e) {
    ADD_FAILURE() << "cannot load " << path << ": " << e.what();
    throw;
  }
}

Model paperModelWithAntenna() {
  const Model plain = loadModel("paper_dual6dof.urdf");
  std::string urdf = plain.urdf_text;
  urdf.insert(urdf.rfind("</robot>"),
              "<joint name=\"antenna\" type=\"revolute\"><parent link=\"" + plain.body_names[0] +
                  "\"/><child link=\"antenna_link\"/><origin xyz=\"0 0 0.8\" rpy=\"0 0 0\"/>"
                  "<axis xyz=\"0 0 1\"/><limit lower=\"-3\" upper=\"3\" effort=\"10\" velocity=\"1\"/></joint>"
                  "<link name=\"antenna_link\"><inertial><origin xyz=\"0.2 0 0\"/><mass value=\"2\"/>"
                  "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\n");
  return parseUrdfString(urdf, "paper_dual6dof + antenna");
}

std::vector<std::string> shippedModels() {
  return {"paper_dual6dof.urdf", "kuka7_base.urdf", "tri_arm.urdf"};
}

std::string modelParamName(const ::testing::TestParamInfo<std::string>& info) {
  std::string n = info.param.substr(0, info.param.find('.'));
  std::replace(n.begin(), n.end(), '-', '_');
  return n;
}

double tolScale() {
  const char* env = std::getenv("RNSIM_TOL_SCALE");
  return env ? std::atof(env) : 1.0;
}

testing::AssertionResult isClose(const Eigen::Ref<const MatX>& a, const Eigen::Ref<const MatX>& b,
                                 double atol, double rtol) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return testing::AssertionFailure() << "size " << a.rows() << "x" << a.cols() << " vs "
                                       << b.rows() << "x" << b.cols();
  const double s = tolScale();
  double worst = -1.0;
  int wr = 0, wc = 0;
  for (int r = 0; r < a.rows(); ++r)
    for (int c = 0; c < a.cols(); ++c) {
      const double excess = std::abs(a(r, c) - b(r, c)) / (s * (atol + rtol * std::abs(b(r, c))));
      if (!(excess <= 1.0) && !(excess <= worst)) {
        worst = std::isnan(excess) ? 1e300 : excess;
        wr = r;
        wc = c;
      }
    }
  if (worst < 0.0) return testing::AssertionSuccess();
  return testing::AssertionFailure() << "entry (" << wr << "," << wc << "): " << a(wr, wc)
                                     << " vs " << b(wr, wc) << ", difference "
                                     << a(wr, wc) - b(wr, wc) << " exceeds atol " << atol
                                     << " + rtol " << rtol << " * |b| (scale " << s << ")";
}

std::vector<double> randomJoints(const Model& m, std::mt19937& rng, double fraction) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> q;
  for (int j = 0; j < m.njoints; ++j) {
    const double lo = std::max(m.lower[j], -0.8), hi = std::min(m.upper[j], 0.8);
    q.push_back(0.5 * (lo + hi) + 0.5 * fraction * (hi - lo) * u(rng));
  }
  return q;
}

Vec4 randomQuaternion(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec4 q(n(rng), n(rng), n(rng), n(rng));
  return q / q.norm();
}

RandomState randomState(const Model& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RandomState s;
  s.base.position = Vec3(u(rng), u(rng), u(rng)) * 2.0;
  s.base.quaternion = randomQuaternion(rng);
  s.q.resize(m.njoints);
  s.qd.resize(m.njoints);
  for (int j = 0; j < m.njoints; ++j) {
    const double lo = std::max(m.lower[j], -1.5707963267948966);
    const double hi = std::min(m.upper[j], 1.5707963267948966);
    s.q[j] = lo + (hi - lo) * 0.5 * (u(rng) + 1.0);
    s.qd[j] = u(rng);
  }
  for (int k = 0; k < 6; ++k) s.twist[k] = u(rng);
  return s;
}

}  // namespace rnsim::test
