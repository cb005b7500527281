#pragma once
/// \file spatial.hpp
/// Small fixed-size types and 3-D helpers shared by the engine. Conventions: docs/conventions.md.
#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace rnsim {

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
/// A six-vector in rnsim's order, linear part first, as everywhere outside the recursive
/// Newton-Euler: twists [v; w], momenta [P; L], wrenches [force; moment], motion columns S.
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
/// Featherstone's order, angular part first, used only inside the recursive Newton-Euler
/// (DynamicsWorkspace, dynamics.cpp): motions [w; v], forces [moment; force], and the 6x6
/// spatial inertias acting on them. The name says the order; the type is Vec6 / Mat6.
using Vec6AngularFirst = Vec6;
using Mat6AngularFirst = Mat6;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;
using Mat3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;
using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Mat4X = Eigen::Matrix<double, 4, Eigen::Dynamic>;

/// A rigid placement: x_parent = R x_child + p.
struct Pose {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();
  /// Composition (this * other): the pose of a frame given in this frame's coordinates.
  Pose operator*(const Pose& o) const { return Pose{R * o.R, R * o.p + p}; }
  Vec3 act(const Vec3& x) const { return R * x + p; }
};

/// a x b written out (the momentum rates' loops: Eigen's cross product there went through the
/// stack and stalled on store forwarding). Same arithmetic as a.cross(b).
inline Vec3 crossOf(const Vec3& a, const Vec3& b) {
  return Vec3(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}

/// Cross-product matrix: skew(a) b = a x b.
inline Mat3 skew(const Vec3& a) {
  Mat3 S;
  S << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return S;
}

/// URDF roll-pitch-yaw (fixed axes x, y, z): R = Rz(yaw) Ry(pitch) Rx(roll).
inline Mat3 rotationFromRpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll, Vec3::UnitX()))
      .toRotationMatrix();
}

/// Rotation matrix of a unit quaternion stored (w, x, y, z). The quaternion is used as given
/// (callers keep it unit); R maps base coordinates to world coordinates.
inline Mat3 rotationFromQuaternion(const Vec4& q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
}

/// The unit quaternion (w, x, y, z) of a rotation matrix, with w >= 0 (of q and -q, the one with
/// the rotation angle in [0, pi]); inverse of rotationFromQuaternion.
inline Vec4 quaternionFromRotation(const Mat3& R) {
  const Eigen::Quaterniond q(R);
  const double sign = q.w() < 0.0 ? -1.0 : 1.0;
  return sign * Vec4(q.w(), q.x(), q.y(), q.z()).normalized();
}

/// Rotation angle (rad) of R, robust near 0 and pi.
inline double rotationAngle(const Mat3& R) {
  // atan2(|vee(R - R^T)|/2, (tr R - 1)/2) is accurate at small angles, unlike acos
  const Vec3 v(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * v.norm(), 0.5 * (R.trace() - 1.0));
}

/// Projection of a quaternion state onto |q| = 1 for CVODE's projection interface
/// (CVodeSetProjFn): writes corr (4) so that q + corr is unit; when err (4) is given, removes its
/// radial component (the tangent-space projection of the error estimate). Returns false when q
/// is zero.
inline bool projectUnitQuaternion(const double* q, double* corr, double* err) {
  const Eigen::Map<const Vec4> qv(q);
  const double n = qv.norm();
  if (!(n > 0.0)) return false;
  const Vec4 u = qv / n;
  Eigen::Map<Vec4> c(corr);
  c = u - qv;
  if (err) {
    Eigen::Map<Vec4> e(err);
    e -= u.dot(e) * u;
  }
  return true;
}

/// Cholesky factor of a symmetric positive definite 3 x 3 matrix, unrolled (Eigen's LLT runs
/// its generic loop for fixed 3 x 3): A = L L^T. compute() returns false when A is not
/// positive definite to working precision (then solve() must not be used).
struct Cholesky3 {
  double l00 = 1.0, l10 = 0.0, l20 = 0.0, l11 = 1.0, l21 = 0.0, l22 = 1.0;  // L, lower
  double i00 = 1.0, i11 = 1.0, i22 = 1.0;                                   // 1 / diagonal
  bool compute(const Mat3& A) {
    const double d0 = A(0, 0);
    if (!(d0 > 0.0)) return false;
    l00 = std::sqrt(d0);
    i00 = 1.0 / l00;
    l10 = A(1, 0) * i00;
    l20 = A(2, 0) * i00;
    const double d1 = A(1, 1) - l10 * l10;
    if (!(d1 > 0.0)) return false;
    l11 = std::sqrt(d1);
    i11 = 1.0 / l11;
    l21 = (A(2, 1) - l20 * l10) * i11;
    const double d2 = A(2, 2) - l20 * l20 - l21 * l21;
    if (!(d2 > 0.0)) return false;
    l22 = std::sqrt(d2);
    i22 = 1.0 / l22;
    return true;
  }
  /// x = A^{-1} b, in place.
  void solveInPlace(Vec3& x) const {
    // L y = b, then L^T x = y
    const double y0 = x[0] * i00;
    const double y1 = (x[1] - l10 * y0) * i11;
    const double y2 = (x[2] - l20 * y0 - l21 * y1) * i22;
    x[2] = y2 * i22;
    x[1] = (y1 - l21 * x[2]) * i11;
    x[0] = (y0 - l10 * x[1] - l20 * x[2]) * i00;
  }
};

/// Tolerance of the positive semi-definiteness check of a rotational inertia: principal moments
/// may be negative by up to 1e-9 of the largest one's magnitude or 1e-20 kg m^2, whichever is
/// larger (rounding in the file's numbers: e.g. an all-zero tensor written with ixz = 2.4e-35).
/// A tensor that passes is used as given.
inline double inertiaTolerance(const Vec3& principal_moments) {
  return std::max(1e-9 * principal_moments.cwiseAbs().maxCoeff(), 1e-20);
}

/// Rotational inertia about a point displaced by c from the centre of mass: m (|c|^2 I - c c^T).
inline Mat3 parallelAxis(double m, const Vec3& c) {
  return m * (c.squaredNorm() * Mat3::Identity() - c * c.transpose());
}

}  // namespace rnsim
