#pragma once
/// \file inspect.hpp
/// `rnsim inspect`: a model's joints, arms, mass, and its momentum matrices at one configuration.
#include <ostream>
#include <string>
#include <vector>

#include "engine/model.hpp"
#include "engine/spatial.hpp"

namespace rnsim {

/// One arm as inspect reports it: its joints and end effectors, its columns of Ht_bm with their
/// singular values, and per coupling kind (angular, full) its per-arm RNS block.
struct InspectArm {
  std::string name;
  std::vector<std::string> joints, end_effectors;
  MatX Ht_bm;            ///< 3 x (the arm's joints)
  VecX singular_values;  ///< of Ht_bm
  struct Block {
    int rank = 0;
    bool frozen = false;  ///< full column rank: no motion of the arm is reactionless
    std::string follows;  ///< non-empty: no block of its own, its joints mimic this arm's
  } block[2];             ///< [0] angular, [1] full coupling
};

/// One end effector at the configuration: its world pose (base at the origin, identity
/// attitude), its geometric Jacobian [v; w] = J [v0; w0; qd] (6 x (6 + N)) and its generalized
/// Jacobian J* (6 x N: base free, total momentum zero).
struct InspectEndEffector {
  std::string name;
  Vec3 position = Vec3::Zero();
  Vec4 quaternion = Vec4(1, 0, 0, 0);  ///< w x y z, frame to world
  MatX jacobian, generalized_jacobian;
};

/// What `rnsim inspect` computes at q (every number the JSON prints; the text form prints them
/// too), the base at the origin with identity attitude.
struct InspectData {
  VecX q;
  double total_mass = 0.0;
  Vec3 center_of_mass = Vec3::Zero();  ///< base frame
  MatX H_b, H_bm, H_m, Ht_b, Ht_bm;
  std::vector<InspectArm> arms;
  std::vector<InspectEndEffector> end_effectors;
};

/// The quantities at q (N values; q outside the limits is evaluated). Throws SizeError for a
/// wrong length. Used by runInspect and by the Python binding (python/).
InspectData inspectModel(const Model& model, const Eigen::Ref<const VecX>& q);

/// One line per joint of q outside its limits ("WHERE: joint 'j' = v rad is outside its limits
/// [lo, hi] rad (...)"): the warnings runInspect prints (WHERE "--q") and the binding issues.
std::vector<std::string> jointLimitWarnings(const Model& model, const Eigen::Ref<const VecX>& q,
                                            const std::string& where);

struct InspectOptions {
  std::string model;       ///< URDF path
  std::string q;           ///< comma-separated joint positions (empty: zeros)
  bool json = false;       ///< one JSON object instead of text
};

/// Runs inspect, writing to out (text or JSON) and warnings to err. Throws InputError on bad
/// input (the caller maps it to exit status 2).
void runInspect(const InspectOptions& options, std::ostream& out, std::ostream& err);

/// The conventions string printed by inspect and stored in result files.
extern const char* const kConventions;

}  // namespace rnsim
