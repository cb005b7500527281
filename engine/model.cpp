#include "engine/model.hpp"

#include <algorithm>
#include <cmath>

#include "engine/crba.hpp"
#include "engine/error.hpp"
#include "engine/kinematics.hpp"
#include "engine/workspace.hpp"

namespace rnsim {

const char* toString(JointType type) {
  switch (type) {
    case JointType::Revolute: return "revolute";
    case JointType::Continuous: return "continuous";
    case JointType::Prismatic: return "prismatic";
  }
  return "?";
}

int Model::jointIndex(const std::string& n) const {
  auto it = std::find(joint_names.begin(), joint_names.end(), n);
  return it == joint_names.end() ? -1 : static_cast<int>(it - joint_names.begin());
}

int Model::frameIndex(const std::string& n) const {
  for (std::size_t f = 0; f < frames.size(); ++f)
    if (frames[f].name == n) return static_cast<int>(f);
  return -1;
}

int Model::armOfJoint(int j) const {
  for (std::size_t a = 0; a < arms.size(); ++a)
    if (j >= arms[a].first_joint && j < arms[a].first_joint + arms[a].num_joints)
      return static_cast<int>(a);
  return -1;
}

bool Model::hasMimicJoints() const {
  for (int l : mimic_leader)
    if (l >= 0) return true;
  return false;
}

namespace {

// name of an arm from its joints: their common prefix cut back to the last separator
// ("arm_a_joint1".."arm_a_joint6" -> "arm_a"); "arm<k>" when nothing sensible is shared
std::string armName(const std::vector<std::string>& names, int first, int n, int index) {
  std::string prefix = names[first];
  for (int j = first + 1; j < first + n; ++j) {
    std::size_t k = 0;
    while (k < prefix.size() && k < names[j].size() && prefix[k] == names[j][k]) ++k;
    prefix.resize(k);
  }
  if (n > 1) {
    const std::size_t cut = prefix.find_last_of("_-/.");
    prefix = cut == std::string::npos ? std::string() : prefix.substr(0, cut);
  }
  while (!prefix.empty() && std::string("_-/.").find(prefix.back()) != std::string::npos)
    prefix.pop_back();
  return prefix.empty() ? "arm" + std::to_string(index) : prefix;
}

}  // namespace

void finalizeModel(Model& m) {
  const std::string where = m.source.empty() ? std::string("<model>") : m.source;
  m.njoints = m.nb - 1;
  if (static_cast<int>(m.parent.size()) != m.nb || m.parent[0] != -1)
    throw ModelError(where + ": body 0 must be the base (parent -1)");
  for (int i = 1; i < m.nb; ++i)
    if (m.parent[i] < 0 || m.parent[i] >= i)
      throw ModelError(where + ": bodies are not in depth-first order (body " +
                       std::to_string(i) + ")");
  // depth-first order (every subtree contiguous): the ancestors of body k - 1, as a stack, must
  // hold k's parent; then the subtree of i ends after its last descendant (one reverse pass)
  {
    std::vector<int> path = {0};
    for (int k = 1; k < m.nb; ++k) {
      while (!path.empty() && path.back() != m.parent[k]) path.pop_back();
      if (path.empty())
        throw ModelError(where + ": bodies are not in depth-first order (body " + std::to_string(k) + ")");
      path.push_back(k);
    }
  }
  m.subtree_end.resize(m.nb);
  for (int i = 0; i < m.nb; ++i) m.subtree_end[i] = i + 1;
  for (int i = m.nb - 1; i >= 1; --i)
    m.subtree_end[m.parent[i]] = std::max(m.subtree_end[m.parent[i]], m.subtree_end[i]);
  m.total_mass = 0.0;
  for (double mi : m.mass) m.total_mass += mi;
  // mimic relations: none unless given; leaders are independent joints
  if (m.mimic_leader.empty()) {
    m.mimic_leader.assign(m.njoints, -1);
    m.mimic_multiplier.assign(m.njoints, 1.0);
    m.mimic_offset.assign(m.njoints, 0.0);
  }
  if (static_cast<int>(m.mimic_leader.size()) != m.njoints ||
      static_cast<int>(m.mimic_multiplier.size()) != m.njoints ||
      static_cast<int>(m.mimic_offset.size()) != m.njoints)
    throw ModelError(where + ": mimic relations do not have one entry per joint");
  for (int j = 0; j < m.njoints; ++j) {
    const int l = m.mimic_leader[j];
    if (l < 0) continue;
    if (l >= m.njoints || l == j || m.mimic_leader[l] >= 0)
      throw ModelError(where + ": joint '" + m.joint_names[j] +
                       "' mimics a joint that is not an independent joint of the model");
    if (!std::isfinite(m.mimic_multiplier[j]) || !std::isfinite(m.mimic_offset[j]))
      throw ModelError(where + ": joint '" + m.joint_names[j] + "': mimic multiplier and offset must be finite");
  }
  // quarter-turn placements (rpy in multiples of pi/2) become exact signed permutations, which
  // forwardKinematics applies by selecting columns (the snap changes entries by < 1e-12)
  m.placement_perm.assign(m.njoints, {-1, -1, -1});
  m.placement_sign.assign(m.njoints, {1.0, 1.0, 1.0});
  for (int j = 0; j < m.njoints; ++j) {
    Mat3& R = m.joint_placement[j].R;
    std::array<int, 3> perm{-1, -1, -1};
    std::array<double, 3> sign{1.0, 1.0, 1.0};
    bool ok = true;
    for (int c = 0; c < 3 && ok; ++c) {
      int hits = 0;
      for (int r = 0; r < 3; ++r) {
        if (std::abs(std::abs(R(r, c)) - 1.0) < 1e-12) {
          perm[c] = r;
          sign[c] = R(r, c) > 0 ? 1.0 : -1.0;
          ++hits;
        } else if (std::abs(R(r, c)) > 1e-12) {
          ok = false;
        }
      }
      ok = ok && hits == 1;
    }
    if (!ok) continue;
    for (int c = 0; c < 3; ++c) {
      R.col(c).setZero();
      R(perm[c], c) = sign[c];
    }
    m.placement_perm[j] = perm;
    m.placement_sign[j] = sign;
  }
  // coordinate axes get a cheaper joint rotation in forwardKinematics
  m.joint_axis_index.assign(m.njoints, -1);
  m.joint_axis_sign.assign(m.njoints, 1.0);
  for (int j = 0; j < m.njoints; ++j)
    for (int a = 0; a < 3; ++a)
      if (std::abs(m.joint_axis[j][a]) == 1.0 && m.joint_axis[j][(a + 1) % 3] == 0.0 &&
          m.joint_axis[j][(a + 2) % 3] == 0.0) {
        m.joint_axis_index[j] = a;
        m.joint_axis_sign[j] = m.joint_axis[j][a];
      }
  // inertias diagonal in body axes get a cheaper rotation in computeCompositeInertia
  m.inertia_is_diagonal.assign(m.nb, 0);
  m.inertia_diagonal.assign(m.nb, Vec3::Zero());
  for (int i = 0; i < m.nb; ++i) {
    const Mat3& I = m.inertia[i];
    m.inertia_is_diagonal[i] = I(0, 1) == 0.0 && I(0, 2) == 0.0 && I(1, 2) == 0.0 &&
                               I(1, 0) == 0.0 && I(2, 0) == 0.0 && I(2, 1) == 0.0;
    m.inertia_diagonal[i] = I.diagonal();
  }

  // frames and end effectors: a hand-built model without frames gets one per body, and its
  // end effectors are the terminal bodies (the URDF parser names leaf links instead)
  if (m.frames.empty())
    for (int i = 0; i < m.nb; ++i) m.frames.push_back(Frame{m.body_names[i], i, Pose{}});
  if (m.end_effectors.empty())
    for (std::size_t f = 0; f < m.frames.size(); ++f) {
      const int b = m.frames[f].body;
      if (b > 0 && m.subtree_end[b] == b + 1) m.end_effectors.push_back(static_cast<int>(f));
    }
  // arms: one per child body of the base
  m.arms.clear();
  for (int i = 1; i < m.nb; ++i) {
    if (m.parent[i] != 0) continue;
    Arm arm;
    arm.first_joint = i - 1;
    arm.num_joints = m.subtree_end[i] - i;
    arm.name = armName(m.joint_names, arm.first_joint, arm.num_joints,
                       static_cast<int>(m.arms.size()));
    for (std::size_t e = 0; e < m.end_effectors.size(); ++e) {
      const int b = m.frames[m.end_effectors[e]].body;
      if (b >= i && b < m.subtree_end[i]) arm.end_effectors.push_back(static_cast<int>(e));
    }
    m.arms.push_back(arm);
  }
  // arm names must be unique to be addressable
  for (std::size_t a = 0; a < m.arms.size(); ++a)
    for (std::size_t b = 0; b < a; ++b)
      if (m.arms[a].name == m.arms[b].name) m.arms[a].name += "_" + std::to_string(a);

  // the base inertia of the whole system must be invertible (Hb positive definite)
  if (!(m.total_mass > 0.0))
    throw ModelError(where + ": total mass is zero: a free-floating system needs mass");
  Workspace ws(m, /*mass_matrix=*/false);
  forwardKinematics(m, ws, BasePose{}, VecX::Zero(m.njoints));
  computeCompositeInertia(m, ws);
  Eigen::SelfAdjointEigenSolver<Mat3> es(ws.Ic[0] - parallelAxis(ws.M, ws.g));
  const double lmax = es.eigenvalues().maxCoeff();
  if (!(es.eigenvalues().minCoeff() > 1e-12 * std::max(lmax, 1e-300)))
    throw ModelError(where + ": the inertia of the whole system about its centre of mass is "
                     "singular (eigenvalues " + numberText(es.eigenvalues()[0]) + ", " +
                     numberText(es.eigenvalues()[1]) + ", " +
                     numberText(es.eigenvalues()[2]) + " kg m^2): the base attitude "
                     "cannot be simulated");
}

std::vector<int> jointsMovingNoInertia(const Model& m) {
  // the subtree sums in one reverse pass (children come after their parent)
  std::vector<double> mass(m.mass), inertia(m.nb);
  for (int i = 0; i < m.nb; ++i) inertia[i] = m.inertia[i].trace();
  for (int i = m.nb - 1; i >= 1; --i) {
    mass[m.parent[i]] += mass[i];
    inertia[m.parent[i]] += inertia[i];
  }
  std::vector<int> out;
  for (int i = 1; i < m.nb; ++i)
    if (mass[i] == 0.0 && inertia[i] == 0.0) out.push_back(i - 1);
  return out;
}

namespace {

// applies edit to a copy, finalises it (which validates) and only then replaces the model, so a
// failed edit leaves the model as it was
template <class Edit>
void editModel(Model& m, const std::string& what, Edit&& edit) {
  Model copy = m;
  edit(copy);
  finalizeModel(copy);
  copy.edits.push_back(what);
  m = std::move(copy);
}

std::string modelName(const Model& m) { return m.source.empty() ? std::string("<model>") : m.source; }

void checkBody(const Model& m, int body, const char* what) {
  if (body < 0 || body >= m.nb)
    throw ModelError(modelName(m) + ": " + what + ": body " + std::to_string(body) + " does not exist (" +
                     std::to_string(m.nb) + " bodies)");
}

}  // namespace

namespace {

// setBodyInertia, recorded in model.edits as `what`
void replaceBodyInertia(Model& m, int body, double mass, const Vec3& com, const Mat3& inertia,
                        const std::string& what) {
  const std::string where = modelName(m) + ": body '" + m.body_names[body] + "'";
  if (!(mass > 0.0) || !std::isfinite(mass))
    throw ModelError(where + ": mass " + numberText(mass) + " is not a finite number > 0");
  if (!com.allFinite()) throw ModelError(where + ": centre of mass is not finite");
  if (!inertia.allFinite() || (inertia - inertia.transpose()).cwiseAbs().maxCoeff() >
                                  1e-12 * std::max(inertia.cwiseAbs().maxCoeff(), 1e-300))
    throw ModelError(where + ": inertia is not a finite symmetric matrix");
  const Mat3 sym = 0.5 * (inertia + inertia.transpose());
  Eigen::SelfAdjointEigenSolver<Mat3> es(sym, Eigen::EigenvaluesOnly);
  if (es.eigenvalues().minCoeff() < -inertiaTolerance(es.eigenvalues()))
    throw ModelError(where + ": inertia is not positive semi-definite (principal moments " +
                     numberText(es.eigenvalues()[0]) + ", " + numberText(es.eigenvalues()[1]) + ", " +
                     numberText(es.eigenvalues()[2]) + ")");
  editModel(m, what, [&](Model& c) {
    c.mass[body] = mass;
    c.com[body] = com;
    c.inertia[body] = sym;
  });
}

}  // namespace

void setBodyInertia(Model& m, int body, double mass, const Vec3& com, const Mat3& inertia) {
  checkBody(m, body, "setBodyInertia");
  replaceBodyInertia(m, body, mass, com, inertia,
                     "setBodyInertia " + m.body_names[body] + ": mass " + numberText(mass));
}

void scaleBodyInertia(Model& m, int body, double factor) {
  checkBody(m, body, "scaleBodyInertia");
  if (!(factor > 0.0) || !std::isfinite(factor))
    throw ModelError(modelName(m) + ": body '" + m.body_names[body] + "': scale factor " +
                     numberText(factor) + " is not a finite number > 0");
  replaceBodyInertia(m, body, factor * m.mass[body], m.com[body], factor * m.inertia[body],
                     "scaleBodyInertia " + m.body_names[body] + ": factor " + numberText(factor));
}

void addPointMass(Model& m, int frame, double mass, const Vec3& offset) {
  if (frame < 0 || frame >= static_cast<int>(m.frames.size()))
    throw ModelError(modelName(m) + ": addPointMass: frame " + std::to_string(frame) + " does not exist");
  const Frame& f = m.frames[frame];
  const std::string where = modelName(m) + ": frame '" + f.name + "'";
  if (!(mass >= 0.0) || !std::isfinite(mass))
    throw ModelError(where + ": point mass " + numberText(mass) + " is not a finite number >= 0");
  if (!offset.allFinite()) throw ModelError(where + ": point mass offset is not finite");
  const int b = f.body;
  const Vec3 p = f.placement.p + f.placement.R * offset;  // the point, body frame
  const double m0 = m.mass[b], m1 = m0 + mass;
  const Vec3 c1 = (m0 * m.com[b] + mass * p) / m1;
  // both parts' inertia about the new centre of mass (parallel axis)
  const Mat3 I1 = m.inertia[b] + parallelAxis(m0, m.com[b] - c1) + parallelAxis(mass, p - c1);
  replaceBodyInertia(m, b, m1, c1, I1,
                     "addPointMass " + f.name + ": mass " + numberText(mass) + " at (" + numberText(offset[0]) +
                         ", " + numberText(offset[1]) + ", " + numberText(offset[2]) + ") m");
}

void setJointPlacement(Model& m, int joint, const Pose& placement) {
  if (joint < 0 || joint >= m.njoints)
    throw ModelError(modelName(m) + ": setJointPlacement: joint " + std::to_string(joint) + " does not exist");
  const std::string where = modelName(m) + ": joint '" + m.joint_names[joint] + "'";
  if (!placement.p.allFinite() || !placement.R.allFinite() ||
      !((placement.R.transpose() * placement.R - Mat3::Identity()).cwiseAbs().maxCoeff() < 1e-12) ||
      !(placement.R.determinant() > 0.0))
    throw ModelError(where + ": placement must be finite with a proper rotation (orthonormal, det +1)");
  editModel(m, "setJointPlacement " + m.joint_names[joint], [&](Model& c) { c.joint_placement[joint] = placement; });
}

void setJointLimits(Model& m, int joint, double lower, double upper) {
  if (joint < 0 || joint >= m.njoints)
    throw ModelError(modelName(m) + ": setJointLimits: joint " + std::to_string(joint) + " does not exist");
  if (std::isnan(lower) || std::isnan(upper) || !(lower <= upper))
    throw ModelError(modelName(m) + ": joint '" + m.joint_names[joint] + "': limits [" + numberText(lower) +
                     ", " + numberText(upper) + "] are not an interval");
  editModel(m, "setJointLimits " + m.joint_names[joint], [&](Model& c) {
    c.lower[joint] = lower;
    c.upper[joint] = upper;
  });
}

}  // namespace rnsim
