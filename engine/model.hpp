#pragma once
/// \file model.hpp
/// The constant description of a free-floating multi-arm robot: topology, fixed placements,
/// inertias, joint axes, names, arm partition and limits. Built once (by parseUrdfFile or
/// parseUrdfString in engine/urdf.hpp, or by hand through finalizeModel) and never changed by an
/// algorithm; every per-evaluation buffer lives in a Workspace. Conventions (frames, ordering):
/// docs/conventions.md.
#include <array>
#include <string>
#include <vector>

#include "engine/spatial.hpp"

namespace rnsim {

enum class JointType { Revolute, Continuous, Prismatic };

/// "revolute", "continuous" or "prismatic".
const char* toString(JointType type);

/// A named frame rigidly attached to a body: every URDF link becomes one (links joined by fixed
/// joints are merged into their parent body, their frames stay addressable).
struct Frame {
  std::string name;
  int body = 0;     ///< body the frame is fixed to
  Pose placement;   ///< frame in body coordinates
};

/// One arm: a subtree of bodies hanging from the base. Depth-first ordering makes its joints
/// (and bodies) contiguous: joints [first_joint, first_joint + num_joints).
struct Arm {
  std::string name;
  int first_joint = 0;
  int num_joints = 0;
  std::vector<int> end_effectors;  ///< indices into Model::end_effectors
};

struct Model {
  std::string name;         ///< URDF robot name
  std::string source;       ///< file it came from ("<string>" for text)
  std::string urdf_text;    ///< the text it was parsed from (written to results for provenance)

  // ---- sizes ----
  int nb = 1;  ///< bodies, the base (index 0) included; body i >= 1 is moved by joint i - 1
  int njoints = 0;  ///< one-DOF joints (= nb - 1); not MuJoCo/Pinocchio nq, which counts
                    ///< configuration coordinates (7 + njoints for a free base)
  int nv() const { return 6 + njoints; }  ///< generalized velocities: base twist (6) + joint rates

  // ---- topology (depth first from the base, children in file order) ----
  std::vector<int> parent;       ///< parent body of body i; -1 for the base              (nb)
  std::vector<int> subtree_end;  ///< bodies of i's subtree are [i, subtree_end[i])         (nb)
  std::vector<std::string> body_names;  ///< URDF link that starts the body                 (nb)

  // ---- joints: joint j moves body j + 1 ----
  std::vector<std::string> joint_names;  ///<                                               (njoints)
  std::vector<JointType> joint_type;     ///<                                               (njoints)
  std::vector<Pose> joint_placement;     ///< joint frame in parent-body frame at q = 0     (njoints)
  std::vector<Vec3> joint_axis;          ///< unit axis in the joint (= child body) frame   (njoints)
  std::vector<int> joint_axis_index;     ///< 0/1/2 when the axis is +-x/y/z exactly, else -1 (njoints)
  std::vector<double> joint_axis_sign;   ///< +1 or -1 with joint_axis_index >= 0             (njoints)
  /// joint_placement[j].R as a signed permutation, when it is one (rpy in multiples of pi/2,
  /// snapped to exact 0/+-1 when within 1e-12): column c is sign * e_perm; perm[0] = -1 otherwise
  std::vector<std::array<int, 3>> placement_perm;    ///<                                   (njoints)
  std::vector<std::array<double, 3>> placement_sign; ///<                                   (njoints)
  std::vector<double> lower, upper;      ///< position limits (rad or m; +-inf if none)    (njoints)
  std::vector<double> velocity_limit, effort_limit;  ///< +inf if none                     (njoints)
  /// <mimic> joints follow a leader, q_j = mimic_multiplier[j] q_leader + mimic_offset[j]; the
  /// reaction null space is taken over the independent joints (leader -1), a follower's rate
  /// following its leader's. Leaders are independent joints (chains are resolved at load).
  std::vector<int> mimic_leader;                     ///< -1: independent                  (njoints)
  std::vector<double> mimic_multiplier, mimic_offset;  ///< 1 and 0 for independent joints (njoints)
  /// joints locked when loading (UrdfOptions::locked), now fixed and merged: name and value
  std::vector<std::pair<std::string, double>> locked;

  // ---- inertia of each body, in its own frame (merged fixed links included) ----
  std::vector<double> mass;     ///< kg                                                    (nb)
  std::vector<Vec3> com;        ///< centre of mass, body frame, m                         (nb)
  std::vector<Mat3> inertia;    ///< rotational inertia about the CoM, body axes, kg m^2   (nb)
  std::vector<char> inertia_is_diagonal;  ///< off-diagonal entries exactly zero (finalizeModel) (nb)
  std::vector<Vec3> inertia_diagonal;     ///< diagonal of inertia (finalizeModel)         (nb)
  double total_mass = 0.0;

  // ---- named frames, end effectors, arms ----
  std::vector<Frame> frames;         ///< one per URDF link, in depth-first order
  std::vector<int> end_effectors;    ///< frames that are leaves of the URDF tree (base excluded)
  std::vector<Arm> arms;             ///< one per subtree of the base

  std::vector<std::string> warnings;  ///< oddities accepted while loading (one line each)
  /// variations applied after loading (setBodyInertia, ...; one line each): urdf_text describes
  /// the model before them
  std::vector<std::string> edits;

  /// Index of the joint with this name, or -1.
  int jointIndex(const std::string& joint_name) const;
  /// Index of the frame with this name, or -1.
  int frameIndex(const std::string& frame_name) const;
  /// Arm that joint j belongs to.
  int armOfJoint(int j) const;
  /// True when some joint mimics another.
  bool hasMimicJoints() const;
};

/// Completes a Model whose topology, joints and inertias are filled (nb, parent, joint_*, mass,
/// com, inertia, frames): derives njoints, subtree_end, total_mass, end effectors and arms, and checks
/// the depth-first ordering and that the base inertia of the whole system is not singular.
/// Throws ModelError naming the problem.
void finalizeModel(Model& model);

/// The joints whose subtree has neither mass nor rotational inertia: their joint-space inertia is
/// zero, so the mass matrix is singular and no torque can drive them (the planner is not
/// affected; the torque-level simulation refuses such a model).
std::vector<int> jointsMovingNoInertia(const Model& model);

// ---- changing a finalised Model ----
// Some fields are derived from others when the model is finalised (total_mass, the inertia and
// placement fast paths, arms, ...), and algorithms read either kind. Assigning a field of a
// finalised Model directly can leave the derived ones stale (the composite inertia would read a
// cached diagonal the recursive Newton-Euler does not), so model variations go through these
// functions: each validates the new values, changes the primary data and recomputes every derived
// field (finalizeModel), so every algorithm sees the same model. Each throws ModelError naming the
// body, frame or joint and the problem, and leaves the model unchanged when it throws.

/// Replaces body's mass (kg, > 0), centre of mass (body frame, m) and rotational inertia about
/// the centre of mass (body axes, kg m^2; symmetric, positive semi-definite).
void setBodyInertia(Model& model, int body, double mass, const Vec3& com, const Mat3& inertia);
/// Multiplies body's mass and rotational inertia by factor (> 0); the centre of mass stays.
void scaleBodyInertia(Model& model, int body, double factor);
/// Adds a point mass (kg, >= 0) at offset (m, in the frame's axes) from the origin of a frame (e.g.
/// an end effector: a payload), merged into the inertia of the frame's body.
void addPointMass(Model& model, int frame, double mass, const Vec3& offset);
/// Replaces joint's placement in its parent body (e.g. an arm's mount offset on the base). The
/// placement is in the parent BODY's frame: for a joint whose URDF parent is a fixed link merged
/// into that body, it is that link's frame placement (frames[f].placement) times the URDF origin.
void setJointPlacement(Model& model, int joint, const Pose& placement);
/// Replaces joint's position limits (rad or m; lower <= upper, +-inf for none).
void setJointLimits(Model& model, int joint, double lower, double upper);

}  // namespace rnsim
