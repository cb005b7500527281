#include "engine/kinematics.hpp"

#include <array>
#include <cassert>
#include <cmath>

#include "engine/error.hpp"
#include "engine/sincos.hpp"

namespace rnsim {

namespace {

// S = [p x k; k], written out: Eigen's cross product into a 6-vector went through the stack and
// stalled on store forwarding
inline void setRevoluteMotion(const Vec3& p, const Vec3& k, Vec6& S) {
  S[0] = p[1] * k[2] - p[2] * k[1];
  S[1] = p[2] * k[0] - p[0] * k[2];
  S[2] = p[0] * k[1] - p[1] * k[0];
  S[3] = k[0];
  S[4] = k[1];
  S[5] = k[2];
}

// the model's and workspace's arrays bodyKinematics reads and writes, as raw pointers held in
// locals: Eigen's vector stores may alias anything (__m128d is may_alias), so std::vector's data
// pointers read through m and ws were loaded again after every store
struct KinematicsArrays {
  KinematicsArrays(const Model& m, Workspace& ws)
      : parent(m.parent.data()), placement(m.joint_placement.data()), perm(m.placement_perm.data()),
        sign(m.placement_sign.data()), axis_index(m.joint_axis_index.data()), axis_sign(m.joint_axis_sign.data()),
        type(m.joint_type.data()), joint_axis(m.joint_axis.data()), com(m.com.data()), R(ws.R.data()),
        p(ws.p.data()), c(ws.c.data()), axis(ws.axis.data()), S(ws.S.data()) {}
  const int* parent;
  const Pose* placement;
  const std::array<int, 3>* perm;
  const std::array<double, 3>* sign;
  const int* axis_index;
  const double* axis_sign;
  const JointType* type;
  const Vec3* joint_axis;
  const Vec3* com;
  Mat3* R;
  Vec3* p;
  Vec3* c;
  Vec3* axis;
  Vec6* S;
};

// body i's pose, joint axis, motion subspace and CoM from its parent's pose and q[i - 1]
__attribute__((always_inline)) inline void bodyKinematics(const KinematicsArrays& k, const double* q, int i) {
  const int j = i - 1;
  const int pi = k.parent[i];
  const Pose& X = k.placement[j];
  const Mat3& Rp = k.R[pi];
  Mat3& Ri = k.R[i];
  Vec3& pos = k.p[i];
  Vec3& ax = k.axis[j];
  // joint frame at q = 0, world: R_parent X.R (column selection for quarter turns)
  Mat3 Rjoint;
  const std::array<int, 3> perm = k.perm[j];
  if (perm[0] >= 0) {
    const std::array<double, 3> sign = k.sign[j];
    for (int c = 0; c < 3; ++c) Rjoint.col(c) = sign[c] * Rp.col(perm[c]);
  } else {
    Rjoint.noalias() = Rp * X.R;
  }
  pos.noalias() = k.p[pi] + Rp * X.p;
  const int a = k.axis_index[j];
  if (a >= 0)
    ax = k.axis_sign[j] * Rjoint.col(a);
  else
    ax.noalias() = Rjoint * k.joint_axis[j];
  if (k.type[j] == JointType::Prismatic) {
    Ri = Rjoint;
    pos += ax * q[j];
    // moving the joint translates the subtree: [v; w] = [k; 0]
    k.S[j] << ax, Vec3::Zero();
  } else if (a >= 0) {
    // rotation about a coordinate axis a of the joint frame: mix the two other columns
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    double sn = 0.0, cs = 0.0;
    sinCos(q[j], sn, cs);
    sn *= k.axis_sign[j];
    Ri.col(a) = Rjoint.col(a);
    Ri.col(b) = cs * Rjoint.col(b) + sn * Rjoint.col(c);
    Ri.col(c) = cs * Rjoint.col(c) - sn * Rjoint.col(b);
    setRevoluteMotion(pos, ax, k.S[j]);
  } else {
    Ri.noalias() = Eigen::AngleAxisd(q[j], ax).toRotationMatrix() * Rjoint;
    // rotating about the axis through p_i: velocity of the point at the base origin is
    // k x (0 - p_i) = p_i x k
    setRevoluteMotion(pos, ax, k.S[j]);
  }
  k.c[i].noalias() = pos + Ri * k.com[i];
}

}  // namespace

Pose jointMotion(const Model& m, int j, double qj) {
  Pose X;
  const Vec3& k = m.joint_axis[j];
  if (m.joint_type[j] == JointType::Prismatic) {
    X.p = k * qj;
  } else {
    X.R = Eigen::AngleAxisd(qj, k).toRotationMatrix();
  }
  return X;
}

void forwardKinematics(const Model& m, Workspace& ws, const BasePose& base,
                       const Eigen::Ref<const VecX>& q) {
  assert(ws.fits(m));
  RNSIM_CHECK_SIZE(q.size(), m.njoints, "joint positions");
  // base
  ws.r0 = base.position;
  ws.R0 = rotationFromQuaternion(base.quaternion);
  ws.R[0] = ws.R0;
  ws.p[0].setZero();
  ws.c[0].noalias() = ws.R0 * m.com[0];
  ws.M = m.mass[0];
  ws.g = m.mass[0] * ws.c[0];
  // bodies in depth-first order: parent before child
  const KinematicsArrays k(m, ws);
  const double* qd = q.data();
  for (int i = 1; i < m.nb; ++i) bodyKinematics(k, qd, i);
  for (int i = 1; i < m.nb; ++i) {
    ws.M += m.mass[i];
    ws.g += m.mass[i] * ws.c[i];
  }
  ws.g /= ws.M;
}

void forwardKinematicsSubtree(const Model& m, Workspace& ws, const Eigen::Ref<const VecX>& q,
                              int first, int last) {
  assert(ws.fits(m));
  RNSIM_CHECK_SIZE(q.size(), m.njoints, "joint positions");
  if (first < 1 || first >= m.nb || last > m.nb || last < m.subtree_end[first])
    throw InputError("forwardKinematicsSubtree: bodies [" + std::to_string(first) + ", " + std::to_string(last) +
                     ") do not hold the whole subtree of body " + std::to_string(first));
  const KinematicsArrays k(m, ws);
  for (int i = first; i < last; ++i) bodyKinematics(k, q.data(), i);
}

Pose framePose(const Model& m, const Workspace& ws, int f) {
  const Frame& fr = m.frames[f];
  Pose X;
  X.R.noalias() = ws.R[fr.body] * fr.placement.R;
  X.p.noalias() = ws.r0 + ws.p[fr.body] + ws.R[fr.body] * fr.placement.p;
  return X;
}

void frameJacobian(const Model& m, const Workspace& ws, int f, Eigen::Ref<Mat6X> J) {
  RNSIM_CHECK_SIZE(J.cols(), m.nv(), "frame Jacobian columns");
  const Frame& fr = m.frames[f];
  const Vec3 x = ws.p[fr.body] + ws.R[fr.body] * fr.placement.p;  // frame origin, rel. base
  J.setZero();
  // base: v = v0 + w0 x x, w = w0
  J.block<3, 3>(0, 0).setIdentity();
  J.block<3, 3>(0, 3) = -skew(x);
  J.block<3, 3>(3, 3).setIdentity();
  // joints on the path from the frame's body to the base
  for (int i = fr.body; i > 0; i = m.parent[i]) {
    const int j = i - 1;
    const Vec3& k = ws.axis[j];
    if (m.joint_type[j] == JointType::Prismatic) {
      J.block<3, 1>(0, 6 + j) = k;
    } else {
      J.block<3, 1>(0, 6 + j) = k.cross(x - ws.p[i]);
      J.block<3, 1>(3, 6 + j) = k;
    }
  }
}

void frameJacobianRate(const Model& m, const Workspace& ws, int f, Eigen::Ref<Mat6X> Jd) {
  RNSIM_CHECK_SIZE(Jd.cols(), m.nv(), "frame Jacobian rate columns");
  const Frame& fr = m.frames[f];
  const int fb = fr.body;
  const Vec3 x = ws.p[fb] + ws.R[fb] * fr.placement.p;  // frame origin, rel. base
  // body origin velocities from the CoM velocities, and the frame origin's
  auto originVelocity = [&](int i) { return Vec3(ws.vc[i] - ws.w[i].cross(ws.c[i] - ws.p[i])); };
  const Vec3 xd = originVelocity(fb) + ws.w[fb].cross(x - ws.p[fb]);
  Jd.setZero();
  Jd.block<3, 3>(0, 3) = -skew(xd);
  for (int i = fb; i > 0; i = m.parent[i]) {
    const int j = i - 1;
    const Vec3& k = ws.axis[j];
    const Vec3 kd = ws.w[m.parent[i]].cross(k);  // the axis turns with the parent body
    if (m.joint_type[j] == JointType::Prismatic) {
      Jd.block<3, 1>(0, 6 + j) = kd;
    } else {
      Jd.block<3, 1>(0, 6 + j) = kd.cross(x - ws.p[i]) + k.cross(xd - originVelocity(i));
      Jd.block<3, 1>(3, 6 + j) = kd;
    }
  }
}

void computeBodyVelocities(const Model& m, Workspace& ws, const Vec6& base_twist,
                           const Eigen::Ref<const VecX>& qd) {
  assert(ws.fits(m));
  RNSIM_CHECK_SIZE(qd.size(), m.njoints, "joint rates");
  // velocity of each body's origin, propagated outward with the body angular velocity
  const Vec3 v0 = base_twist.head<3>();
  ws.w[0] = base_twist.tail<3>();
  Vec3 vo_parent;
  // body-origin velocities are kept in vc until the CoM offset is added at the end
  ws.vc[0] = v0;
  for (int i = 1; i < m.nb; ++i) {
    const int j = i - 1;
    const int pi = m.parent[i];
    const Vec3& k = ws.axis[j];
    vo_parent = ws.vc[pi] + ws.w[pi].cross(ws.p[i] - ws.p[pi]);
    if (m.joint_type[j] == JointType::Prismatic) {
      ws.w[i] = ws.w[pi];
      ws.vc[i] = vo_parent + k * qd[j];
    } else {
      ws.w[i] = ws.w[pi] + k * qd[j];
      ws.vc[i] = vo_parent;
    }
  }
  for (int i = 0; i < m.nb; ++i) ws.vc[i] += ws.w[i].cross(ws.c[i] - ws.p[i]);
}

}  // namespace rnsim
