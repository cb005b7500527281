#include "tests/support/mujoco_oracle.hpp"

#include <mujoco/mujoco.h>
#include <tinyxml2.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace rnsim::test {
namespace {

using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

constexpr const char* kWorldLink = "world";
constexpr const char* kFreeJoint = "rnsim_oracle_free_joint";
constexpr const char* kVfsName = "rnsim_oracle.urdf";

[[noreturn]] void fail(const std::string& what) { throw std::runtime_error("MujocoOracle: " + what); }

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot read " + path);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// full precision, so the rewrite loses nothing
std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string triple(const Vec3& v) { return num(v[0]) + " " + num(v[1]) + " " + num(v[2]); }

// "a b c" (missing attribute: def)
Vec3 readTriple(const tinyxml2::XMLElement* e, const char* attr, const Vec3& def) {
  const char* text = e ? e->Attribute(attr) : nullptr;
  if (!text) return def;
  std::istringstream is(text);
  Vec3 v;
  if (!(is >> v[0] >> v[1] >> v[2])) fail(std::string("bad '") + attr + "' value '" + text + "'");
  return v;
}

double readValue(const tinyxml2::XMLElement* e, const char* attr, double def) {
  double x = def;
  if (e && e->Attribute(attr) && e->QueryDoubleAttribute(attr, &x) != tinyxml2::XML_SUCCESS)
    fail(std::string("bad '") + attr + "' value '" + e->Attribute(attr) + "'");
  return x;
}

// URDF rpy (fixed axes x, y, z): R = Rz(yaw) Ry(pitch) Rx(roll)
Mat3 rpyToMatrix(const Vec3& rpy) {
  return (Eigen::AngleAxisd(rpy[2], Vec3::UnitZ()) * Eigen::AngleAxisd(rpy[1], Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy[0], Vec3::UnitX()))
      .toRotationMatrix();
}

// inverse of rpyToMatrix for a proper rotation; at gimbal lock (pitch = +-pi/2) roll is set to 0
// and yaw takes the whole rotation about z
Vec3 matrixToRpy(const Mat3& R) {
  const double cp = std::hypot(R(0, 0), R(1, 0));
  const double pitch = std::atan2(-R(2, 0), cp);
  double roll, yaw;
  if (cp > 1e-9) {
    roll = std::atan2(R(2, 1), R(2, 2));
    yaw = std::atan2(R(1, 0), R(0, 0));
  } else {
    roll = 0.0;
    yaw = std::atan2(-R(0, 1), R(1, 1));
  }
  const Vec3 rpy(roll, pitch, yaw);
  if (!((rpyToMatrix(rpy) - R).cwiseAbs().maxCoeff() < 1e-13))
    fail("rpy round trip failed for an inertial frame");
  return rpy;
}

// rewrites <inertial> as a diagonal tensor (descending eigenvalues) in a rotated frame, or removes
// it for a massless link
void rewriteInertial(tinyxml2::XMLElement* link) {
  tinyxml2::XMLElement* inertial = link->FirstChildElement("inertial");
  if (!inertial) return;
  const double mass = readValue(inertial->FirstChildElement("mass"), "value", 0.0);
  if (!(mass > 0.0)) {
    link->DeleteChild(inertial);
    return;
  }
  tinyxml2::XMLElement* origin = inertial->FirstChildElement("origin");
  tinyxml2::XMLElement* inertia = inertial->FirstChildElement("inertia");
  if (!inertia) fail(std::string("link '") + link->Attribute("name") + "': <inertial> without <inertia>");
  const Vec3 xyz = readTriple(origin, "xyz", Vec3::Zero());
  const Vec3 rpy = readTriple(origin, "rpy", Vec3::Zero());
  Mat3 I;
  I(0, 0) = readValue(inertia, "ixx", 0.0);
  I(1, 1) = readValue(inertia, "iyy", 0.0);
  I(2, 2) = readValue(inertia, "izz", 0.0);
  I(0, 1) = I(1, 0) = readValue(inertia, "ixy", 0.0);
  I(0, 2) = I(2, 0) = readValue(inertia, "ixz", 0.0);
  I(1, 2) = I(2, 1) = readValue(inertia, "iyz", 0.0);
  // the tensor in link axes, then its principal axes: I_link = V diag(lambda) V^T
  const Mat3 Ro = rpyToMatrix(rpy);
  const Mat3 I_link = Ro * I * Ro.transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(I_link);
  if (eig.info() != Eigen::Success) fail("inertia eigen-decomposition failed");
  // descending order (MuJoCo's), and a proper rotation (det +1)
  Mat3 V;
  Vec3 lambda;
  for (int k = 0; k < 3; ++k) {
    V.col(k) = eig.eigenvectors().col(2 - k);
    lambda[k] = eig.eigenvalues()[2 - k];
  }
  if (V.determinant() < 0.0) V.col(2) = -V.col(2);

  if (!origin) {
    origin = inertial->GetDocument()->NewElement("origin");
    inertial->InsertFirstChild(origin);
  }
  origin->SetAttribute("xyz", triple(xyz).c_str());
  origin->SetAttribute("rpy", triple(matrixToRpy(V)).c_str());
  inertia->SetAttribute("ixx", num(lambda[0]).c_str());
  inertia->SetAttribute("iyy", num(lambda[1]).c_str());
  inertia->SetAttribute("izz", num(lambda[2]).c_str());
  inertia->SetAttribute("ixy", "0");
  inertia->SetAttribute("ixz", "0");
  inertia->SetAttribute("iyz", "0");
}

// base orientation (base to world) from qpos, as MuJoCo uses it (normalised)
Mat3 baseRotation(const mjData* d, int qpos_adr) {
  double quat[4], mat[9];
  mju_copy4(quat, d->qpos + qpos_adr + 3);
  mju_normalize4(quat);
  mju_quat2Mat(mat, quat);
  return Eigen::Map<const RowMat3>(mat);
}

void removeChildren(tinyxml2::XMLElement* e, const char* name) {
  while (tinyxml2::XMLElement* c = e->FirstChildElement(name)) e->DeleteChild(c);
}

}  // namespace

std::string mujocoUrdf(const std::string& urdf_text, bool fuse_static) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(urdf_text.c_str(), urdf_text.size()) != tinyxml2::XML_SUCCESS)
    fail(std::string("bad XML: ") + doc.ErrorStr());
  tinyxml2::XMLElement* robot = doc.RootElement();
  if (!robot || std::strcmp(robot->Name(), "robot") != 0) fail("no <robot> element");
  if (robot->FirstChildElement("mujoco")) fail("the URDF already has a <mujoco> block");

  // links, children, the root
  std::set<std::string> links, children, joints;
  for (auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link"))
    links.insert(l->Attribute("name") ? l->Attribute("name") : "");
  for (auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    joints.insert(j->Attribute("name") ? j->Attribute("name") : "");
    const auto* c = j->FirstChildElement("child");
    if (c && c->Attribute("link")) children.insert(c->Attribute("link"));
  }
  if (links.count(kWorldLink)) fail("the URDF already has a link named 'world'");
  if (joints.count(kFreeJoint)) fail(std::string("the URDF already has a joint '") + kFreeJoint + "'");
  std::string root;
  for (const std::string& l : links)
    if (!children.count(l)) {
      if (!root.empty()) fail("more than one root link ('" + root + "', '" + l + "')");
      root = l;
    }
  if (root.empty()) fail("no root link");

  // inertia and geometry
  for (auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    removeChildren(l, "visual");
    removeChildren(l, "collision");
    rewriteInertial(l);
  }

  // compiler options, world link and the free joint, first in <robot>
  auto* mujoco = doc.NewElement("mujoco");
  auto* compiler = doc.NewElement("compiler");
  compiler->SetAttribute("angle", "radian");
  compiler->SetAttribute("fusestatic", fuse_static ? "true" : "false");
  compiler->SetAttribute("discardvisual", "true");
  compiler->SetAttribute("inertiafromgeom", "false");
  compiler->SetAttribute("balanceinertia", "false");
  mujoco->InsertEndChild(compiler);
  auto* world = doc.NewElement("link");
  world->SetAttribute("name", kWorldLink);
  auto* free = doc.NewElement("joint");
  free->SetAttribute("name", kFreeJoint);
  free->SetAttribute("type", "floating");
  free->InsertNewChildElement("parent")->SetAttribute("link", kWorldLink);
  free->InsertNewChildElement("child")->SetAttribute("link", root.c_str());
  robot->InsertFirstChild(mujoco);
  robot->InsertAfterChild(mujoco, world);
  robot->InsertAfterChild(world, free);

  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

void MujocoOracle::ModelDeleter::operator()(mjModel* m) const { mj_deleteModel(m); }
void MujocoOracle::DataDeleter::operator()(mjData* d) const { mj_deleteData(d); }

MujocoOracle::MujocoOracle(const std::string& urdf_path, const Model& model, bool fuse_static)
    : urdf_text_(mujocoUrdf(readFile(urdf_path), fuse_static)), nj_(model.njoints) {
  // load from memory through the virtual file system (2 MB struct: on the heap)
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), kVfsName, static_cast<int>(urdf_text_.size())) != 0)
    fail("cannot create the VFS file");
  const int file = mj_findFileVFS(vfs.get(), kVfsName);
  std::memcpy(vfs->filedata[file], urdf_text_.data(), urdf_text_.size());
  char error[1024] = "";
  m_.reset(mj_loadXML(kVfsName, vfs.get(), error, sizeof error));
  mj_deleteVFS(vfs.get());
  if (!m_) fail(urdf_path + ": MuJoCo rejects the model: " + error);
  warnings_ = error;
  d_.reset(mj_makeData(m_.get()));
  if (!d_) fail("mj_makeData failed");
  const mjModel* m = m_.get();

  // the base: a free joint on a child of the world, named like rnsim's base
  free_joint_ = mj_name2id(m, mjOBJ_JOINT, kFreeJoint);
  if (free_joint_ < 0 || m->jnt_type[free_joint_] != mjJNT_FREE) fail("no free joint");
  base_body_ = m->jnt_bodyid[free_joint_];
  if (m->body_parentid[base_body_] != 0) fail("the free joint is not on a child of the world");
  if (model.body_names.empty() || model.body_names[0] != mj_id2name(m, mjOBJ_BODY, base_body_))
    fail(std::string("MuJoCo's base body is '") + mj_id2name(m, mjOBJ_BODY, base_body_) + "'");
  free_qpos_ = m->jnt_qposadr[free_joint_];
  free_dof_ = m->jnt_dofadr[free_joint_];

  // joints by name; every one a single dof of the same kind
  if (m->njnt != 1 + model.njoints)
    fail("MuJoCo has " + std::to_string(m->njnt) + " joints, rnsim " + std::to_string(model.njoints) +
         " + the free joint");
  qpos_.resize(model.njoints);
  dof_.resize(model.njoints);
  for (int j = 0; j < model.njoints; ++j) {
    const std::string& name = model.joint_names[j];
    const int id = mj_name2id(m, mjOBJ_JOINT, name.c_str());
    if (id < 0) fail("joint '" + name + "' not in the MuJoCo model");
    const int expected = model.joint_type[j] == JointType::Prismatic ? mjJNT_SLIDE : mjJNT_HINGE;
    if (m->jnt_type[id] != expected) fail("joint '" + name + "' has another type in MuJoCo");
    qpos_[j] = m->jnt_qposadr[id];
    dof_[j] = m->jnt_dofadr[id];
  }
  M_.assign(static_cast<size_t>(m->nv) * m->nv, 0.0);
}

MujocoOracle::~MujocoOracle() = default;

int MujocoOracle::nq() const { return m_->nq; }
int MujocoOracle::nv() const { return m_->nv; }

int MujocoOracle::bodyId(const std::string& link_name) const {
  return mj_name2id(m_.get(), mjOBJ_BODY, link_name.c_str());
}

double MujocoOracle::totalMass() const { return mj_getTotalmass(m_.get()); }

void MujocoOracle::setPosition(const BasePose& base, const Eigen::Ref<const VecX>& q) {
  if (q.size() != nj_) fail("joint positions: expected " + std::to_string(nj_));
  double* qpos = d_->qpos;
  for (int k = 0; k < 3; ++k) qpos[free_qpos_ + k] = base.position[k];
  for (int k = 0; k < 4; ++k) qpos[free_qpos_ + 3 + k] = base.quaternion[k];
  for (int j = 0; j < nj_; ++j) qpos[qpos_[j]] = q[j];
  mj_kinematics(m_.get(), d_.get());
}

void MujocoOracle::setVelocity(const Vec6& twist, const Eigen::Ref<const VecX>& qd) {
  if (qd.size() != nj_) fail("joint rates: expected " + std::to_string(nj_));
  const Mat3 R0 = baseRotation(d_.get(), free_qpos_);
  const Vec3 w_body = R0.transpose() * twist.tail<3>();
  double* qvel = d_->qvel;
  for (int k = 0; k < 3; ++k) {
    qvel[free_dof_ + k] = twist[k];
    qvel[free_dof_ + 3 + k] = w_body[k];
  }
  for (int j = 0; j < nj_; ++j) qvel[dof_[j]] = qd[j];
}

BasePose MujocoOracle::basePose() const {
  BasePose base;
  for (int k = 0; k < 3; ++k) base.position[k] = d_->qpos[free_qpos_ + k];
  for (int k = 0; k < 4; ++k) base.quaternion[k] = d_->qpos[free_qpos_ + 3 + k];
  return base;
}

VecX MujocoOracle::jointPositions() const {
  VecX q(nj_);
  for (int j = 0; j < nj_; ++j) q[j] = d_->qpos[qpos_[j]];
  return q;
}

Vec6 MujocoOracle::baseTwist() const {
  const Mat3 R0 = baseRotation(d_.get(), free_qpos_);
  const Vec3 v0(d_->qvel[free_dof_], d_->qvel[free_dof_ + 1], d_->qvel[free_dof_ + 2]);
  const Vec3 w_body(d_->qvel[free_dof_ + 3], d_->qvel[free_dof_ + 4], d_->qvel[free_dof_ + 5]);
  Vec6 twist;
  twist << v0, R0 * w_body;
  return twist;
}

VecX MujocoOracle::jointRates() const {
  VecX qd(nj_);
  for (int j = 0; j < nj_; ++j) qd[j] = d_->qvel[dof_[j]];
  return qd;
}

MatX MujocoOracle::velocityMap() const {
  MatX T = MatX::Zero(m_->nv, 6 + nj_);
  T.block<3, 3>(free_dof_, 0).setIdentity();
  T.block<3, 3>(free_dof_ + 3, 3) = baseRotation(d_.get(), free_qpos_).transpose();
  for (int j = 0; j < nj_; ++j) T(dof_[j], 6 + j) = 1.0;
  return T;
}

MatX MujocoOracle::massMatrix() {
  const mjModel* m = m_.get();
  mj_fwdPosition(m, d_.get());
  mj_fullM(m, M_.data(), d_->qM);
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
      M(M_.data(), m->nv, m->nv);
  const MatX T = velocityMap();
  return T.transpose() * M * T;
}

void MujocoOracle::useRigidBodyDynamics() {
  mjModel* m = m_.get();
  mju_zero3(m->opt.gravity);
  m->opt.disableflags |= mjDSBL_CONSTRAINT | mjDSBL_PASSIVE;
}

void MujocoOracle::setAppliedForces(const Vec6& base_wrench, const Eigen::Ref<const VecX>& tau) {
  if (tau.size() != nj_) fail("joint torques: expected " + std::to_string(nj_));
  const Mat3 R0 = baseRotation(d_.get(), free_qpos_);
  const Vec3 n_body = R0.transpose() * base_wrench.tail<3>();
  mju_zero(d_->xfrc_applied, 6 * m_->nbody);
  mju_zero(d_->qfrc_applied, m_->nv);
  for (int k = 0; k < 3; ++k) {
    d_->qfrc_applied[free_dof_ + k] = base_wrench[k];
    d_->qfrc_applied[free_dof_ + 3 + k] = n_body[k];
  }
  for (int j = 0; j < nj_; ++j) d_->qfrc_applied[dof_[j]] = tau[j];
}

void MujocoOracle::setCartesianBaseWrench(const Vec6& base_wrench,
                                          const Eigen::Ref<const VecX>& tau) {
  if (tau.size() != nj_) fail("joint torques: expected " + std::to_string(nj_));
  mju_zero(d_->xfrc_applied, 6 * m_->nbody);
  mju_zero(d_->qfrc_applied, m_->nv);
  // moment about the base CoM: n_c = n_r0 + (r0 - c) x f
  const Vec3 r0(d_->qpos[free_qpos_], d_->qpos[free_qpos_ + 1], d_->qpos[free_qpos_ + 2]);
  const Vec3 c = Eigen::Map<const Vec3>(d_->xipos + 3 * base_body_);
  const Vec3 f = base_wrench.head<3>();
  const Vec3 n_c = base_wrench.tail<3>() + (r0 - c).cross(f);
  double* xfrc = d_->xfrc_applied + 6 * base_body_;
  for (int k = 0; k < 3; ++k) {
    xfrc[k] = f[k];
    xfrc[3 + k] = n_c[k];
  }
  for (int j = 0; j < nj_; ++j) d_->qfrc_applied[dof_[j]] = tau[j];
}

VecX MujocoOracle::forwardAcceleration() {
  mj_forward(m_.get(), d_.get());
  return Eigen::Map<const VecX>(d_->qacc, m_->nv);
}

VecX MujocoOracle::accelerationRnsim() const {
  const Mat3 R0 = baseRotation(d_.get(), free_qpos_);
  VecX nu_dot(6 + nj_);
  const Vec3 dw_body(d_->qacc[free_dof_ + 3], d_->qacc[free_dof_ + 4], d_->qacc[free_dof_ + 5]);
  for (int k = 0; k < 3; ++k) nu_dot[k] = d_->qacc[free_dof_ + k];
  nu_dot.segment<3>(3) = R0 * dw_body;
  for (int j = 0; j < nj_; ++j) nu_dot[6 + j] = d_->qacc[dof_[j]];
  return nu_dot;
}

}  // namespace rnsim::test
