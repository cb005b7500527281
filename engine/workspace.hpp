#pragma once
/// \file workspace.hpp
/// Per-evaluation buffers for one Model, each field documented with the stage that fills it, its
/// frame and its shape. The constructor is the only place that allocates; every algorithm takes
/// (const Model&, Workspace&) and writes its results here.
/// Frames: "world" is the inertial frame; positions marked "rel. base" are world-axis vectors
/// measured from the base-frame origin r0 (so they do not depend on where the base is).
#include <vector>

#include "engine/model.hpp"

namespace rnsim {

/// Base pose: position of the base-frame origin in world (m) and unit quaternion (w, x, y, z),
/// base to world.
struct BasePose {
  Vec3 position = Vec3::Zero();
  Vec4 quaternion = Vec4(1.0, 0.0, 0.0, 0.0);
};

struct Workspace {
  /// \param mass_matrix false leaves H empty (an N^2 buffer: 80 GB at 100,000 joints) for the
  /// uses that never form it (kinematics, coupling, composite inertia)
  explicit Workspace(const Model& model, bool mass_matrix = true);
  /// True when the buffers have the sizes of this model (H may be empty, see the constructor).
  bool fits(const Model& model) const;

  // ---- position-dependent (forwardKinematics) ----
  Vec3 r0 = Vec3::Zero();        ///< base origin, world                                     (3)
  Mat3 R0 = Mat3::Identity();    ///< base orientation, base to world                        (3x3)
  std::vector<Mat3> R;           ///< body orientation, body to world                        (nb)
  std::vector<Vec3> p;           ///< body origin (= joint origin), rel. base                (nb)
  std::vector<Vec3> c;           ///< body centre of mass, rel. base                         (nb)
  std::vector<Vec3> axis;        ///< joint axis, world                                      (njoints)
  std::vector<Vec6> S;           ///< joint motion subspace [v at base origin; w] (linear first), world (njoints)
  double M = 0.0;                ///< total mass, kg
  Vec3 g = Vec3::Zero();         ///< system centre of mass, rel. base                       (3)

  // ---- composite inertia (computeCompositeInertia) ----
  // subtree of body i as one rigid body: mass, first mass moment about the base origin and
  // rotational inertia about the base origin, world axes
  std::vector<double> mc;        ///< subtree mass                                           (nb)
  std::vector<Vec3> hc;          ///< sum m c, rel. base                                     (nb)
  std::vector<Mat3> Ic;          ///< sum (R I R^T + m[c]x^T[c]x), about base origin         (nb)
  std::vector<Vec6> F;           ///< composite momentum per unit rate of joint j: Ic_j S_j  (njoints)

  // ---- coupling (computeCoupling): [P; L_o] = Hb [v0; w0] + Hbm qd ----
  Mat6 Hb = Mat6::Zero();        ///< base block, about the base origin, world               (6x6)
  Mat6X Hbm;                     ///< base-joint coupling                                    (6 x njoints)
  Mat3 Ht_b = Mat3::Zero();      ///< system inertia about its CoM (Schur complement)        (3x3)
  Mat3X Ht_bm;                   ///< angular momentum about the CoM per unit joint rate     (3 x njoints)

  // ---- coupling rate (computeCouplingRate): d/dt along qd, base at rest ----
  Mat6X Hbm_dot;                 ///< d/dt Hbm                                               (6 x njoints)
  Mat3X Ht_bm_dot;               ///< d/dt Ht_bm                                             (3 x njoints)
  std::vector<Vec3> hc_dot;      ///< d/dt hc (subtree linear momentum), world               (nb)
  std::vector<Mat3> Ic_dot;      ///< d/dt Ic, about the base origin, world                  (nb)

  // ---- mass matrix (computeMassMatrix) ----
  MatX H;                        ///< generalized inertia [[Hb, Hbm]; [Hbm^T, Hm]]   (nv x nv, or empty)
  /// the parent array whose zero pattern H holds: entries of joints on different branches are
  /// never written, so a workspace reused for a model of the same sizes but another tree has
  /// computeMassMatrix clear H once                                                       (nb)
  std::vector<int> H_parent;

  // ---- velocity-dependent (computeBodyVelocities) ----
  std::vector<Vec3> w;           ///< body angular velocity, world                           (nb)
  std::vector<Vec3> vc;          ///< body CoM velocity, world                               (nb)

  // ---- scratch ----
  Cholesky3 Ht_b_llt;            ///< factor of Ht_b (computeCoupling)
  Mat6X tmp6x;                   ///<                                                        (6 x njoints)
};

}  // namespace rnsim
