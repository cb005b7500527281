#include "experiments/inspect.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <nlohmann/json.hpp>

#include "engine/compose.hpp"
#include "engine/crba.hpp"
#include "engine/error.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"
#include "engine/rns.hpp"
#include "engine/urdf.hpp"
#include "experiments/cli_util.hpp"
#include "planning/options.hpp"
#include "planning/planner.hpp"

namespace rnsim {

const char* const kConventions =
    "base twist [v0; w0]: v0 = world-frame velocity of the base-frame origin, w0 = world-frame "
    "angular velocity; generalized velocity [v0; w0; qd]; momentum [P; L] in world axes, L of "
    "H_b/H_bm about the base-frame origin, Ht_b/Ht_bm about the system centre of mass with P = 0; "
    "inspect evaluates at base position 0 and identity orientation, so world axes = base axes; "
    "quaternions (w, x, y, z) base to world; SI units";

namespace {

nlohmann::json rows(const Eigen::Ref<const MatX>& A) {
  nlohmann::json out = nlohmann::json::array();
  for (int r = 0; r < A.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < A.cols(); ++c) row.push_back(A(r, c));
    out.push_back(row);
  }
  return out;
}

// JSON has no infinity: an absent limit is null
nlohmann::json limitValue(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

const char* jointUnit(JointType t) { return t == JointType::Prismatic ? "m" : "rad"; }

// joint j's leader, -1 for an independent joint (or a model without mimic relations)
int mimicLeader(const Model& model, int j) {
  return static_cast<std::size_t>(j) < model.mimic_leader.size() ? model.mimic_leader[static_cast<std::size_t>(j)] : -1;
}

// a table cell: the number, or "none" where there is no limit
std::string cell(double v) {
  if (!std::isfinite(v)) return "none";
  std::ostringstream os;
  os << std::setprecision(6) << v;
  return os.str();
}

// each arm's coupling rank as the projection sees it (per-arm blocks), and whether the block is
// frozen (full column rank: no motion of the arm is reactionless). An arm whose joints all mimic
// joints of another arm has no block of its own: it moves with that arm (follows names it).
struct BlockRank {
  int rank = 0;
  bool frozen = false;
  std::string follows;  ///< non-empty: no block; the arm whose joints lead this arm's
};
std::vector<BlockRank> blockRanks(const Model& model, const Workspace& ws, CouplingKind kind) {
  RnsOptions o;
  o.mode = RnsMode::PerArm;
  o.coupling = kind;
  RnsWorkspace rws(model, o);
  factorCoupling(model, ws, rws);
  std::vector<BlockRank> out(model.arms.size());
  std::vector<bool> has_block(model.arms.size(), false);
  for (const auto& b : rws.blocks) {
    const int a = model.armOfJoint(b.first);
    if (a < 0) continue;
    out[static_cast<std::size_t>(a)] = {b.rank, b.rank >= b.size, ""};
    has_block[static_cast<std::size_t>(a)] = true;
  }
  for (std::size_t a = 0; a < model.arms.size(); ++a) {
    if (has_block[a]) continue;
    const int leader = model.mimic_leader[static_cast<std::size_t>(model.arms[a].first_joint)];
    const int la = leader >= 0 ? model.armOfJoint(leader) : -1;
    out[a].follows = la >= 0 ? model.arms[static_cast<std::size_t>(la)].name : "?";
  }
  return out;
}

void printMatrix(std::ostream& out, const std::string& title, const Eigen::Ref<const MatX>& A) {
  out << title << " (" << A.rows() << " x " << A.cols() << ")\n";
  const Eigen::IOFormat fmt(6, 0, "  ", "\n", "  ", "");
  out << std::setprecision(6) << A.format(fmt) << "\n";
}

}  // namespace

InspectData inspectModel(const Model& model, const Eigen::Ref<const VecX>& q) {
  RNSIM_CHECK_SIZE(q.size(), model.njoints, "inspect: q");
  const int n = model.njoints;
  Workspace ws(model);
  forwardKinematics(model, ws, BasePose{}, q);
  computeMassMatrix(model, ws);
  computeCoupling(model, ws);
  InspectData d;
  d.q = q;
  d.total_mass = ws.M;
  d.center_of_mass = ws.g;
  d.H_b = ws.Hb;
  d.H_bm = ws.Hbm;
  d.H_m = ws.H.bottomRightCorner(n, n);
  d.Ht_b = ws.Ht_b;
  d.Ht_bm = ws.Ht_bm;
  const CouplingKind kinds[] = {CouplingKind::Angular, CouplingKind::Full};
  const std::vector<BlockRank> ranks[] = {blockRanks(model, ws, kinds[0]), blockRanks(model, ws, kinds[1])};
  for (std::size_t ai = 0; ai < model.arms.size(); ++ai) {
    const Arm& a = model.arms[ai];
    InspectArm ia;
    ia.name = a.name;
    ia.joints.assign(model.joint_names.begin() + a.first_joint, model.joint_names.begin() + a.first_joint + a.num_joints);
    for (int e : a.end_effectors) ia.end_effectors.push_back(model.frames[model.end_effectors[e]].name);
    ia.Ht_bm = ws.Ht_bm.middleCols(a.first_joint, a.num_joints);
    Eigen::JacobiSVD<MatX> svd(ia.Ht_bm);
    ia.singular_values = svd.singularValues();
    for (int k = 0; k < 2; ++k) {
      const BlockRank& br = ranks[k][ai];
      ia.block[k] = {br.rank, br.frozen, br.follows};
    }
    d.arms.push_back(std::move(ia));
  }
  Mat6X J(6, 6 + n), Jstar(6, n);
  for (int f : model.end_effectors) {
    InspectEndEffector e;
    e.name = model.frames[f].name;
    const Pose pose = framePose(model, ws, f);
    e.position = pose.p;
    e.quaternion = quaternionFromRotation(pose.R);  // w >= 0, as in the files
    frameJacobian(model, ws, f, J);
    e.jacobian = J;
    generalizedJacobian(model, ws, f, J, Jstar);
    e.generalized_jacobian = Jstar;
    d.end_effectors.push_back(std::move(e));
  }
  return d;
}

std::vector<std::string> jointLimitWarnings(const Model& model, const Eigen::Ref<const VecX>& q,
                                            const std::string& where) {
  std::vector<std::string> out;
  for (int j = 0; j < model.njoints; ++j)
    if (q[j] < model.lower[j] || q[j] > model.upper[j]) {
      const char* unit = model.joint_type[j] == JointType::Prismatic ? " m" : " rad";
      out.push_back(where + ": joint '" + model.joint_names[j] + "' = " + numberText(q[j]) + unit +
                    " is outside its limits [" + numberText(model.lower[j]) + ", " + numberText(model.upper[j]) +
                    "]" + unit + " (plan refuses such a pose; inspect evaluates it)");
    }
  for (int j = 0; j < model.njoints; ++j) {
    const int l = model.mimic_leader[j];
    if (l < 0) continue;
    const double want = model.mimic_multiplier[j] * q[l] + model.mimic_offset[j];
    if (std::abs(q[j] - want) > kMimicRelTol * std::max(1.0, std::abs(want)))
      out.push_back(where + ": joint '" + model.joint_names[j] + "' = " + exactNumberText(q[j]) + " but it mimics '" +
                    model.joint_names[l] + "', which puts it at " + exactNumberText(want) +
                    " (plan refuses such a pose; inspect evaluates it)");
  }
  return out;
}

void runInspect(const InspectOptions& o, std::ostream& out, std::ostream& err) {
  const Model model = loadModelFile(o.model);
  for (const std::string& w : model.warnings) err << "warning: " << w << "\n";
  VecX q = VecX::Zero(model.njoints);
  if (!o.q.empty()) {
    // every joint, or the joints that mimic none (their followers filled in), as plan takes them
    const std::vector<double> v = jointValuesFor(model, parseNumberList(o.q, "--q"), "--q");
    q = Eigen::Map<const VecX>(v.data(), model.njoints);
    // inspect only evaluates: a pose outside the limits, or a follower off its leader, is shown,
    // with a warning (plan refuses it)
    for (const std::string& w : jointLimitWarnings(model, q, "--q")) err << "warning: " << w << "\n";
  }
  const InspectData d = inspectModel(model, q);
  const int n = model.njoints;
  const CouplingKind kinds[] = {CouplingKind::Angular, CouplingKind::Full};

  if (o.json) {
    nlohmann::json j;
    j["model"] = model.name;
    j["file"] = o.model;
    j["q"] = std::vector<double>(q.data(), q.data() + n);
    j["joints"] = model.joint_names;
    std::vector<std::string> types;
    std::vector<std::string> units;
    for (JointType t : model.joint_type) {
      types.push_back(toString(t));
      units.push_back(jointUnit(t));
    }
    j["joint_types"] = types;
    j["joint_units"] = units;  // of positions (rad or m); rates and limits per second, efforts N m or N
    nlohmann::json lim = nlohmann::json::array();
    for (int jj = 0; jj < n; ++jj)
      lim.push_back({{"lower", limitValue(model.lower[jj])},
                     {"upper", limitValue(model.upper[jj])},
                     {"velocity", limitValue(model.velocity_limit[jj])},
                     {"effort", limitValue(model.effort_limit[jj])}});
    j["joint_limits"] = lim;  // null: none given
    // mimic relations, q_j = multiplier q_leader + offset (leader null: an independent joint)
    nlohmann::json mimic = nlohmann::json::array();
    for (int jj = 0; jj < n; ++jj) {
      const int l = mimicLeader(model, jj);
      mimic.push_back({{"leader", l >= 0 ? nlohmann::json(model.joint_names[l]) : nlohmann::json()},
                       {"multiplier", l >= 0 ? model.mimic_multiplier[jj] : 1.0},
                       {"offset", l >= 0 ? model.mimic_offset[jj] : 0.0}});
    }
    j["mimic"] = mimic;
    nlohmann::json locked = nlohmann::json::object();  // joints fixed at load: name -> value
    for (const auto& [name, value] : model.locked) locked[name] = value;
    j["locked"] = locked;
    j["arms"] = nlohmann::json::array();
    for (const InspectArm& a : d.arms) {
      nlohmann::json ja;
      ja["name"] = a.name;
      ja["joints"] = a.joints;
      ja["end_effectors"] = a.end_effectors;
      ja["Ht_bm"] = rows(a.Ht_bm);
      ja["Ht_bm_singular_values"] = std::vector<double>(a.singular_values.data(), a.singular_values.data() + a.singular_values.size());
      // the arm as a per-arm RNS block: its rank and whether it is frozen, per coupling kind
      for (int k = 0; k < 2; ++k) {
        const InspectArm::Block& br = a.block[k];
        if (!br.follows.empty())  // no block of its own: its joints mimic another arm's
          ja["rns_block"][toString(kinds[k])] = {{"follows", br.follows}};
        else
          ja["rns_block"][toString(kinds[k])] = {{"rank", br.rank}, {"frozen", br.frozen}};
      }
      j["arms"].push_back(ja);
    }
    j["total_mass"] = d.total_mass;
    j["center_of_mass"] = {d.center_of_mass.x(), d.center_of_mass.y(), d.center_of_mass.z()};
    j["H_b"] = rows(d.H_b);
    j["H_bm"] = rows(d.H_bm);
    j["H_m"] = rows(d.H_m);
    j["Ht_b"] = rows(d.Ht_b);
    j["Ht_bm"] = rows(d.Ht_bm);
    // per end effector (model order): world pose, geometric and generalized Jacobians
    j["end_effectors"] = nlohmann::json::array();
    for (const InspectEndEffector& e : d.end_effectors)
      j["end_effectors"].push_back({{"name", e.name},
                                    {"position", {e.position.x(), e.position.y(), e.position.z()}},
                                    {"quaternion", {e.quaternion[0], e.quaternion[1], e.quaternion[2], e.quaternion[3]}},
                                    {"jacobian", rows(e.jacobian)},
                                    {"generalized_jacobian", rows(e.generalized_jacobian)}});
    j["warnings"] = model.warnings;
    j["conventions"] = kConventions;
    out << std::setprecision(17) << j.dump(2) << "\n";
    return;
  }

  out << "model        " << model.name << "  (" << o.model << ")\n";
  out << "total mass   " << std::setprecision(10) << d.total_mass << " kg\n";
  out << "centre of mass (base frame) " << d.center_of_mass.transpose() << " m\n";
  out << "bodies " << model.nb << ", joints " << n << ", arms " << model.arms.size() << "\n\n";
  // the joint table: columns as wide as their longest entry (no name is cut), names, types, arms
  // and units left-aligned, numbers right-aligned under their headings
  out << "joint order (depth first from the base, children in file order); lower, upper and q in\n"
         "the row's unit, velocity in unit/s, effort in N m (rad) or N (m); none: no limit:\n";
  std::size_t name_w = 5, arm_w = 3;  // "joint", "arm"
  for (const std::string& name : model.joint_names) name_w = std::max(name_w, name.size());
  for (const Arm& a : model.arms) arm_w = std::max(arm_w, a.name.size());
  struct Row {
    std::string lower, upper, q, velocity, effort;
  };
  std::vector<Row> table;
  std::size_t num_w = 8;  // "velocity"
  for (int jj = 0; jj < n; ++jj) {
    Row r{cell(model.lower[jj]), cell(model.upper[jj]), cell(q[jj]), cell(model.velocity_limit[jj]),
          cell(model.effort_limit[jj])};
    for (const std::string* c : {&r.lower, &r.upper, &r.q, &r.velocity, &r.effort}) num_w = std::max(num_w, c->size());
    table.push_back(r);
  }
  const int nw = static_cast<int>(name_w), aw = static_cast<int>(arm_w), uw = static_cast<int>(num_w);
  out << std::right << std::setw(5) << "#" << "  " << std::left << std::setw(nw) << "joint" << "  "
      << std::setw(10) << "type" << "  " << std::setw(aw) << "arm" << "  " << std::setw(4) << "unit"
      << std::right;
  for (const char* h : {"lower", "upper", "q", "velocity", "effort"}) out << "  " << std::setw(uw) << h;
  out << (model.hasMimicJoints() ? "  mimics" : "") << "\n";
  for (int jj = 0; jj < n; ++jj) {
    const Row& r = table[static_cast<std::size_t>(jj)];
    out << std::right << std::setw(5) << jj << "  " << std::left << std::setw(nw) << model.joint_names[jj]
        << "  " << std::setw(10) << toString(model.joint_type[jj]) << "  " << std::setw(aw)
        << model.arms[model.armOfJoint(jj)].name << "  " << std::setw(4) << jointUnit(model.joint_type[jj])
        << std::right;
    for (const std::string* c : {&r.lower, &r.upper, &r.q, &r.velocity, &r.effort}) out << "  " << std::setw(uw) << *c;
    if (const int l = mimicLeader(model, jj); l >= 0)
      out << "  " << cell(model.mimic_multiplier[jj]) << " * " << model.joint_names[l] << " + "
          << cell(model.mimic_offset[jj]);
    out << "\n";
  }
  if (!model.locked.empty()) {
    out << "locked at load (fixed, no longer joints; rad or m by the joint's type):";
    for (const auto& [name, value] : model.locked) out << " " << name << " = " << cell(value) << ";";
    out << "\n";
  }
  out << "\narms:\n";
  for (std::size_t ai = 0; ai < model.arms.size(); ++ai) {
    const Arm& a = model.arms[ai];
    out << "  " << a.name << ": joints " << a.first_joint << ".." << a.first_joint + a.num_joints - 1
        << "; end effectors";
    for (const std::string& e : d.arms[ai].end_effectors) out << " " << e;
    for (int k = 0; k < 2; ++k) {
      const InspectArm::Block& br = d.arms[ai].block[k];
      if (!br.follows.empty()) {  // once: the same for both coupling kinds
        if (k == 0) out << "; no RNS block: its joints mimic arm " << br.follows << "'s and move with it";
        continue;
      }
      out << "; " << toString(kinds[k]) << " coupling rank " << br.rank << (br.frozen ? " (frozen)" : "");
    }
    out << "\n";
  }
  out << "\nconventions: " << kConventions << "\n\n";
  printMatrix(out, "H_b", d.H_b);
  printMatrix(out, "H_bm", d.H_bm);
  printMatrix(out, "H_m", d.H_m);
  printMatrix(out, "Ht_b (system inertia about its CoM)", d.Ht_b);
  for (const InspectArm& a : d.arms) {
    printMatrix(out, "Ht_bm, arm " + a.name, a.Ht_bm);
    out << "  singular values: " << a.singular_values.transpose() << "\n";
  }
}

}  // namespace rnsim
