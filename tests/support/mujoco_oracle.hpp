#pragma once
/// \file mujoco_oracle.hpp
/// MuJoCo (Debian libmujoco-dev 2.2.2) as an independent oracle (used by tests/oracle/): the
/// same URDF file loaded by MuJoCo's own importer, with a free base, state set and results read
/// in rnsim conventions (docs/conventions.md).
///
/// MuJoCo sees a rewritten copy of the URDF (mujocoUrdf below, handed over in memory through
/// MuJoCo's virtual file system), because its importer, as is, does not describe the same system:
///  - it fuses a joint-less root link into the world, so the free-floating base disappears; the
///    copy adds a link `world` and a `floating` joint world -> root, which MuJoCo compiles to a
///    free joint, and a <mujoco><compiler fusestatic="false" .../> block so that fixed-joint
///    links stay separate bodies (fusing re-diagonalises the merged inertia: 6e-10 relative error
///    in H for kuka7_base) and geometry never contributes inertia;
///  - it diagonalises full inertia tensors only to about 1e-8 relative (1.1e-8 in H for
///    kuka7_base, 8e-10 for tri_arm, against ~1e-15 with the rewrite); the copy writes every
///    inertia already diagonal, eigenvalues in descending order (MuJoCo's own order, so its
///    eigen-solver has nothing left to do) in a rotated inertial frame (eigenvectors as rpy,
///    composed with the original inertial rotation);
///  - <visual> and <collision> are dropped (no geometry needed, no mesh files to find); links of
///    zero mass lose their <inertial>. MuJoCo accepts massless bodies on fixed joints (only
///    moving bodies must have mass), so end-effector links stay, as bodies of mass 0.
///
/// MuJoCo 2.2's free joint: qpos = [position; quaternion w x y z] of the base frame (as rnsim),
/// qvel = [world linear velocity of the base-frame origin; BODY-frame angular velocity], so with
/// nu = [v0; w0; qd] (rnsim), qvel = T nu, T = diag(I3, R0^T, P) (P: rnsim joint j -> MuJoCo dof),
/// and H_rnsim = T^T M_mujoco T. Joints are matched by name.
#include <memory>
#include <string>
#include <vector>

#include "engine/model.hpp"
#include "engine/workspace.hpp"

struct mjModel_;
struct mjData_;

namespace rnsim::test {

/// The URDF text MuJoCo is given for `urdf_text` (see the file comment). Throws std::runtime_error
/// (bad XML, no unique root link, a name clash with the added `world` link or free joint).
/// \param fuse_static let MuJoCo fuse fixed-joint links into their parents (fusestatic="true"):
///        fewer bodies, as in rnsim, for timing; inertias of fused links are then re-diagonalised
///        by MuJoCo (~1e-9 relative), so the oracle tests keep the default, false.
std::string mujocoUrdf(const std::string& urdf_text, bool fuse_static = false);

class MujocoOracle {
 public:
  /// Loads the URDF file at `urdf_path` through MuJoCo (rewritten by mujocoUrdf) and matches
  /// its joints to `model.joint_names`. Throws std::runtime_error with MuJoCo's message if
  /// MuJoCo rejects the model, or if a joint of `model` is missing or not one-DOF.
  /// \param fuse_static see mujocoUrdf (bodies of fused links are then not found by bodyId).
  MujocoOracle(const std::string& urdf_path, const Model& model, bool fuse_static = false);
  ~MujocoOracle();
  MujocoOracle(const MujocoOracle&) = delete;
  MujocoOracle& operator=(const MujocoOracle&) = delete;

  // ---- sizes and names ----
  int nq() const;  ///< MuJoCo position coordinates (7 + rnsim njoints)
  int nv() const;  ///< MuJoCo velocity coordinates (6 + rnsim njoints)
  int freeJoint() const { return free_joint_; }      ///< MuJoCo id of the base's free joint
  int baseBody() const { return base_body_; }        ///< MuJoCo id of the base body
  int dofOfJoint(int j) const { return dof_[j]; }    ///< MuJoCo dof of rnsim joint j
  int qposOfJoint(int j) const { return qpos_[j]; }  ///< MuJoCo qpos index of rnsim joint j
  /// MuJoCo body id of a URDF link, or -1.
  int bodyId(const std::string& link_name) const;
  double totalMass() const;  ///< mj_getTotalmass, kg
  const std::string& warnings() const { return warnings_; }  ///< MuJoCo's load warning, if any
  const std::string& urdfText() const { return urdf_text_; } ///< the rewritten URDF MuJoCo read

  // ---- state, rnsim conventions ----
  /// Sets qpos from the base pose (position world, quaternion w x y z base to world) and joint
  /// positions (rnsim order), then runs mj_kinematics (so body poses are current).
  void setPosition(const BasePose& base, const Eigen::Ref<const VecX>& q);
  /// Sets qvel = T [twist; qd], twist = [v0; w0] world (needs the position set first).
  void setVelocity(const Vec6& twist, const Eigen::Ref<const VecX>& qd);
  BasePose basePose() const;   ///< from qpos
  VecX jointPositions() const; ///< from qpos, rnsim order
  Vec6 baseTwist() const;      ///< [v0; w0] world, from qvel (and the base orientation)
  VecX jointRates() const;     ///< from qvel, rnsim order

  /// T with qvel = T nu (nv x nv), at the current base orientation.
  MatX velocityMap() const;
  /// The mass matrix in rnsim conventions, T^T M T (nv x nv), M from mj_fwdPosition and mj_fullM
  /// at the current position.
  MatX massMatrix();

  // ---- dynamics (mj_forward), rnsim conventions ----
  /// Makes MuJoCo's equations of motion rnsim's (dynamics.hpp): opt.gravity = 0 and
  /// opt.disableflags |= mjDSBL_CONSTRAINT | mjDSBL_PASSIVE (no constraint solver, no joint
  /// springs, dampers or fluid forces), so qacc = M^{-1} (qfrc_applied + J^T xfrc_applied -
  /// qfrc_bias). Armature and frictionloss are not switched off: the caller checks they are 0.
  void useRigidBodyDynamics();
  /// Sets qfrc_applied from the base wrench [force; moment about the base origin] (world) and
  /// joint torques (rnsim order), by virtual power Q = T^T qfrc: qfrc = T^{-T} [wrench; tau] =
  /// [force; R0^T moment; tau on each joint's dof] (free joint: world force, body-frame torque
  /// about the body origin). Clears xfrc_applied. Needs the position set.
  void setAppliedForces(const Vec6& base_wrench, const Eigen::Ref<const VecX>& tau);
  /// The same base wrench through MuJoCo's Cartesian route instead: xfrc_applied of the base body
  /// = [force; moment about the base CoM (MuJoCo's xipos)], world, and qfrc_applied = tau on the
  /// joint dofs (zero on the free joint). Needs the position set (mj_kinematics: xipos).
  void setCartesianBaseWrench(const Vec6& base_wrench, const Eigen::Ref<const VecX>& tau);
  /// Runs mj_forward at the current qpos, qvel and applied forces and returns qacc (nv, MuJoCo
  /// order and coordinates).
  VecX forwardAcceleration();
  /// The last qacc in rnsim coordinates, nu' = T^{-1} qacc = [v0'; R0 d(w_body)/dt; qdd]
  /// (T's rate term vanishes: d/dt (R0^T w0) = R0^T w0' - R0^T [w0]x w0 = R0^T w0').
  VecX accelerationRnsim() const;

  // ---- raw access ----
  const mjModel_* mujocoModel() const { return m_.get(); }
  mjData_* mujocoData() { return d_.get(); }
  const mjData_* mujocoData() const { return d_.get(); }

 private:
  struct ModelDeleter { void operator()(mjModel_* m) const; };
  struct DataDeleter { void operator()(mjData_* d) const; };
  std::unique_ptr<mjModel_, ModelDeleter> m_;
  std::unique_ptr<mjData_, DataDeleter> d_;
  std::string urdf_text_, warnings_;
  int nj_ = 0;                 // rnsim joints
  int free_joint_ = -1, base_body_ = -1, free_qpos_ = 0, free_dof_ = 0;
  std::vector<int> qpos_, dof_;  // per rnsim joint
  std::vector<double> M_;        // mj_fullM output, row major (nv x nv)
};

}  // namespace rnsim::test
