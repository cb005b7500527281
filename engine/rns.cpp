#include "engine/rns.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/error.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"

namespace rnsim {

const char* toString(RnsMode mode) {
  switch (mode) {
    case RnsMode::PerArm: return "per-arm";
    case RnsMode::Combined: return "combined";
    case RnsMode::None: return "none";
  }
  return "?";
}

const char* toString(CouplingKind kind) {
  return kind == CouplingKind::Angular ? "angular" : "full";
}

RnsMode parseRnsMode(const std::string& s) {
  if (s == "per-arm") return RnsMode::PerArm;
  if (s == "combined") return RnsMode::Combined;
  if (s == "none") return RnsMode::None;
  throw InputError("rns: '" + s + "' is not one of per-arm, combined, none");
}

CouplingKind parseCouplingKind(const std::string& s) {
  if (s == "angular") return CouplingKind::Angular;
  if (s == "full") return CouplingKind::Full;
  throw InputError("coupling: '" + s + "' is not one of angular, full");
}

namespace {

// the joint lists of the blocks: the user's, or the independent joints of each arm; Combined takes
// their union as one block. Throws InputError for user blocks that do not fit the model.
std::vector<std::vector<int>> blockJoints(const Model& m, const RnsOptions& o) {
  std::vector<std::vector<int>> lists;
  if (!o.blocks.empty()) {
    std::vector<int> owner(m.njoints, -1);
    for (std::size_t k = 0; k < o.blocks.size(); ++k) {
      if (o.blocks[k].empty()) throw InputError("RNS block " + std::to_string(k) + ": has no joints");
      for (const int j : o.blocks[k]) {
        if (j < 0 || j >= m.njoints)
          throw InputError("RNS block " + std::to_string(k) + ": joint " + std::to_string(j) + " does not exist");
        if (m.mimic_leader[j] >= 0)
          throw InputError("RNS block " + std::to_string(k) + ": joint '" + m.joint_names[j] + "' mimics '" +
                           m.joint_names[m.mimic_leader[j]] + "' and follows it: name the leader instead");
        if (owner[j] >= 0)
          throw InputError("RNS block " + std::to_string(k) + ": joint '" + m.joint_names[j] +
                           "' is already in block " + std::to_string(owner[j]));
        owner[j] = static_cast<int>(k);
      }
    }
    lists = o.blocks;
  } else {
    for (const Arm& a : m.arms) {
      std::vector<int> l;
      for (int j = a.first_joint; j < a.first_joint + a.num_joints; ++j)
        if (m.mimic_leader[j] < 0) l.push_back(j);
      if (!l.empty()) lists.push_back(l);
    }
  }
  if (o.mode == RnsMode::Combined) {
    std::vector<int> all;
    for (const auto& l : lists) all.insert(all.end(), l.begin(), l.end());
    std::sort(all.begin(), all.end());
    lists.assign(1, all);
    if (all.empty()) lists.clear();
  }
  return lists;
}

}  // namespace

RnsWorkspace::RnsWorkspace(const Model& m, const RnsOptions& o) : svd(6, 6), options_(o), njoints_(m.njoints) {
  if (static_cast<int>(m.mimic_leader.size()) != m.njoints)
    throw InputError("RNS workspace: the model is not finalised (no mimic relations)");
  const int rows = o.coupling == CouplingKind::Angular ? 3 : 6;
  std::vector<int> in_block(m.njoints, -1);
  for (const auto& l : blockJoints(m, o)) {
    Block b;
    b.joints = l;
    b.first = l.front();
    b.size = static_cast<int>(l.size());
    b.rows = rows;
    for (int k = 0; k < b.size; ++k) {
      in_block[l[k]] = static_cast<int>(blocks.size());
      if (l[k] != b.first + k) b.contiguous = false;
    }
    for (int j = 0; j < m.njoints; ++j) {
      const int leader = m.mimic_leader[j];
      if (leader < 0) continue;
      const auto it = std::find(l.begin(), l.end(), leader);
      if (it == l.end()) continue;
      b.followers.push_back({j, static_cast<int>(it - l.begin()), m.mimic_multiplier[j]});
      in_block[j] = static_cast<int>(blocks.size());
    }
    if (!b.followers.empty()) b.contiguous = false;
    b.Q = Eigen::MatrixXd::Zero(b.size, rows);
    b.R.setZero(rows, rows);
    if (!b.contiguous) {
      b.A = Eigen::MatrixXd::Zero(rows, b.size);
      b.Adot = Eigen::MatrixXd::Zero(rows, b.size);
    }
    b.work = Eigen::MatrixXd::Zero(b.size, 8);
    blocks.push_back(std::move(b));
  }
  for (int j = 0; j < m.njoints; ++j)
    if (in_block[j] < 0) still.push_back(j);
  // the generic rank of each block: the largest over a few poses spread over the joint ranges
  // (deterministic), so that a block whose coupling is rank deficient by structure is not taken
  // for singular everywhere
  for (Block& b : blocks) b.generic_rank = std::min(b.rows, b.size);
  if (blocks.empty() || o.mode == RnsMode::None) return;
  std::vector<int> rank(blocks.size(), 0);
  std::vector<double> scale(blocks.size(), 0.0);
  Workspace ws(m, /*mass_matrix=*/false);
  VecX q(m.njoints);
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < m.njoints; ++j) {
      const double lo = std::isfinite(m.lower[j]) ? m.lower[j] : -3.0, hi = std::isfinite(m.upper[j]) ? m.upper[j] : 3.0;
      q[j] = lo + (hi - lo) * (0.5 + 0.4 * std::sin(1.3 * j + 2.1 * k + 0.4));
    }
    for (int j = 0; j < m.njoints; ++j)
      if (m.mimic_leader[j] >= 0) q[j] = m.mimic_multiplier[j] * q[m.mimic_leader[j]] + m.mimic_offset[j];
    forwardKinematics(m, ws, BasePose{}, q);
    computeCoupling(m, ws);
    factorCoupling(m, ws, *this);
    for (std::size_t i = 0; i < blocks.size(); ++i) {
      rank[i] = std::max(rank[i], blocks[i].rank);
      scale[i] = std::max(scale[i], blocks[i].sigma_max);  // exact: factorCoupling's default
    }
  }
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    blocks[i].generic_rank = rank[i];
    blocks[i].sigma_scale = rank[i] == 1 ? scale[i] : 0.0;
  }
}

bool RnsWorkspace::fits(const Model& m) const {
  if (m.njoints != njoints_ || static_cast<int>(m.mimic_leader.size()) != m.njoints) return false;
  const int rows = options_.coupling == CouplingKind::Angular ? 3 : 6;
  for (const Block& b : blocks) {
    if (b.rows != rows) return false;
    for (const int j : b.joints)
      if (m.mimic_leader[j] >= 0) return false;
    for (const Block::Follower& f : b.followers)
      if (m.mimic_leader[f.joint] != b.joints[f.column]) return false;
  }
  // every joint accounted for once (in a block, as a block's follower, or still), and a still
  // follower's leader still too: another model's mimic relations do not fit
  std::size_t accounted = still.size();
  for (const Block& b : blocks) accounted += b.joints.size() + b.followers.size();
  if (accounted != static_cast<std::size_t>(m.njoints)) return false;
  // (a search, not a table: fits runs in every projection, which allocates nothing)
  for (const int j : still)
    if (m.mimic_leader[j] >= 0 && std::find(still.begin(), still.end(), m.mimic_leader[j]) == still.end()) return false;
  // the model's arms (user blocks are checked against the model when built)
  // (the arms, one per subtree of the base, are disjoint and the blocks follow them in order: each
  // block's arm is looked for from the previous block's, so K arms cost O(K), not O(K) per block)
  if (options_.blocks.empty() && options_.mode != RnsMode::Combined) {
    if (blocks.size() > m.arms.size()) return false;
    std::size_t hint = 0;
    for (const Block& b : blocks) {
      auto holds = [&](std::size_t a) {
        return b.first >= m.arms[a].first_joint && b.first < m.arms[a].first_joint + m.arms[a].num_joints;
      };
      while (hint < m.arms.size() && !holds(hint)) ++hint;
      const int a = hint < m.arms.size() ? static_cast<int>(hint) : m.armOfJoint(b.first);
      if (a < 0 || b.joints.back() >= m.arms[a].first_joint + m.arms[a].num_joints) return false;
      hint = static_cast<std::size_t>(a);
    }
  }
  return true;
}

Eigen::Ref<const Eigen::MatrixXd> blockColumns(const Eigen::Ref<const Eigen::MatrixXd>& all,
                                               const RnsWorkspace::Block& b, Eigen::MatrixXd& buffer) {
  if (b.contiguous) return all.middleCols(b.first, b.size);
  for (int k = 0; k < b.size; ++k) buffer.col(k) = all.col(b.joints[k]);
  for (const auto& f : b.followers) buffer.col(f.column) += f.multiplier * all.col(f.joint);
  return buffer;
}

namespace {

// the workspaces must be those of this model (the blocks index the coupling's columns)
void checkFits(const Model& m, const Workspace& ws, const RnsWorkspace& rws) {
  if (!rws.fits(m)) throw InputError("RNS workspace: built for another model");
  if (!ws.fits(m)) throw InputError("workspace: built for another model");
}

// rank cutoff of a block: a row (singular value) at or below kRankDrop |A|_F is dependent, its
// direction already removed (the Gram-Schmidt of factorBlock and the rank of couplingSigmaRatio)
constexpr double kRankDrop = 64.0 * std::numeric_limits<double>::epsilon();

// below this cheap bound on sigma_min / sigma_max the Cholesky fast path hands over to
// Gram-Schmidt: above it kappa(A) <= 1e4, so the Gram matrix loses at most eps kappa^2 ~ 2e-8
// and the two projection sweeps leave (eps kappa^2)^2 ~ 5e-16 relative. (The paper model's
// per-arm couplings have kappa ~ 1e2 ... 1e3 over random poses, bounds ~ 1e-4 ... 2e-2.)
constexpr double kCholeskyMinRatio = 1e-4;

// one block with Rows rows of full row rank, well conditioned: Cholesky QR. G = A A^T = R^T R
// (R upper triangular), Q = A^T R^{-1}. Q is orthonormal to about eps kappa^2, which is why the
// projection then sweeps twice. Returns false (and leaves the block to Gram-Schmidt) when the
// Gram matrix is not safely positive definite or the block is not well conditioned.
// the Cholesky factor R (upper triangular) of the Gram matrix A A^T of a block's n columns a (Rows
// rows, N = n when known at compile time: the loops unroll, the same operations in the same order,
// so the same bits), |A|_F and det = prod R_kk / |A|_F^Rows: a lower bound on sigma_min / sigma_max
// (sigma_min >= |det A| / sigma_max^(Rows-1), sigma_max <= |A|_F). False when the Gram matrix is
// not safely positive definite.
template <int Rows, int N = Eigen::Dynamic>
bool choleskyOfGram(const double* a, Eigen::Index lda, int n, double (&R)[Rows][Rows], double& fro,
                    double& det) {
  if (N != Eigen::Dynamic) n = N;
  if (n < Rows) return false;
  double G[Rows][Rows] = {};
  for (int c = 0; c < n; ++c) {
    const double* ac = a + c * lda;
    for (int k = 0; k < Rows; ++k)
      for (int l = k; l < Rows; ++l) G[k][l] += ac[k] * ac[l];
  }
  double trace = 0.0;
  for (int k = 0; k < Rows; ++k) trace += G[k][k];
  if (!(trace > 0.0)) return false;
  det = 1.0;
  fro = std::sqrt(trace);
  for (int k = 0; k < Rows; ++k) {
    double d = G[k][k];
    for (int i = 0; i < k; ++i) d -= R[i][k] * R[i][k];
    if (!(d > 1e-12 * trace)) return false;
    R[k][k] = std::sqrt(d);
    det *= R[k][k] / fro;
    const double inv = 1.0 / R[k][k];
    for (int l = k + 1; l < Rows; ++l) {
      double v = G[k][l];
      for (int i = 0; i < k; ++i) v -= R[i][k] * R[i][l];
      R[k][l] = v * inv;
    }
  }
  return true;
}

template <int Rows, int N = Eigen::Dynamic>
bool factorBlockCholeskySized(const double* a, Eigen::Index lda, RnsWorkspace::Block& b,
                              double exact_below) {
  // N: the block's size when known at compile time (choleskyOfGram)
  const int n = N == Eigen::Dynamic ? b.size : N;
  double R[Rows][Rows] = {};
  double fro = 0.0, det = 0.0;  // det: the cheap lower bound on sigma_min / sigma_max
  if (!choleskyOfGram<Rows, N>(a, lda, n, R, fro, det)) return false;
  if (!(det >= kCholeskyMinRatio) || !(det >= exact_below)) return false;
  // Q row c solves q R = a_c^T (forward substitution with R^T)
  double* Q = b.Q.data();
  const Eigen::Index ldq = b.Q.outerStride();
  for (int c = 0; c < n; ++c) {
    const double* ac = a + c * lda;
    for (int k = 0; k < Rows; ++k) {
      double v = ac[k];
      for (int i = 0; i < k; ++i) v -= R[i][k] * Q[c + i * ldq];
      Q[c + k * ldq] = v / R[k][k];
    }
  }
  for (int k = 0; k < Rows; ++k)
    for (int l = 0; l < Rows; ++l) b.R(k, l) = R[k][l];
  b.rank = Rows;
  b.sweeps = 2;
  b.sigma_max = fro;
  b.sigma_min = det * fro;
  b.sigma_exact = false;
  return true;
}

// Cholesky QR of a block, its size known at compile time where it is an arm's usual 6 or 7 joints
template <int Rows>
bool factorBlockCholesky(const double* a, Eigen::Index lda, RnsWorkspace::Block& b, double exact_below) {
  if (b.size == 7) return factorBlockCholeskySized<Rows, 7>(a, lda, b, exact_below);
  if (b.size == 6) return factorBlockCholeskySized<Rows, 6>(a, lda, b, exact_below);
  return factorBlockCholeskySized<Rows>(a, lda, b, exact_below);
}

// th -= Q (Q^T th), sweeps times, in place on the block's n rates t (N: n when known at compile
// time: the rates stay in registers). Q^T th is rank independent sums, not the one chain of
// dependent sums of modified Gram-Schmidt's sweeps (I - q_r q_r^T) ... (I - q_1 q_1^T), which was
// latency bound; with Q orthonormal (to rounding, or to eps kappa^2 and then two sweeps) the two
// are the same projection. With D (rank x rank, leading dimension ldd): the damped projection
// th -= Q D (Q^T th), once
template <int N = Eigen::Dynamic>
void projectSweeps(const RnsWorkspace::Block& b, double* t, const double* D = nullptr, Eigen::Index ldd = 0) {
  const int n = N == Eigen::Dynamic ? b.size : N;
  constexpr int kLocal = N == Eigen::Dynamic ? 1 : N;
  double local[kLocal];
  double* x = t;
  if (N != Eigen::Dynamic) {
    for (int c = 0; c < n; ++c) local[c] = t[c];
    x = local;
  }
  const double* q = b.Q.data();
  const Eigen::Index ldq = b.Q.outerStride();
  for (int sweep = 0; sweep < (D ? 1 : b.sweeps); ++sweep) {
    double d[6], dd[6];
    for (int k = 0; k < b.rank; ++k) {
      const double* qk = q + k * ldq;
      double s = 0.0;
      for (int c = 0; c < n; ++c) s += qk[c] * x[c];
      d[k] = s;
    }
    const double* coef = d;
    if (D) {
      for (int k = 0; k < b.rank; ++k) {
        double s = 0.0;
        for (int l = 0; l < b.rank; ++l) s += D[k + l * ldd] * d[l];
        dd[k] = s;
      }
      coef = dd;
    }
    for (int k = 0; k < b.rank; ++k) {
      const double* qk = q + k * ldq;
      for (int c = 0; c < n; ++c) x[c] -= coef[k] * qk[c];
    }
  }
  if (N != Eigen::Dynamic)
    for (int c = 0; c < n; ++c) t[c] = local[c];
}

// one block: Gram-Schmidt twice on the rows of A (= columns of A^T), dropping dependent rows
void factorBlock(const Eigen::Ref<const Eigen::MatrixXd>& A, RnsWorkspace::Block& b,
                 RnsWorkspace& rws, double exact_below) {
  // raw loops: the blocks are tiny (3 or 6 rows of a few joints) and this is the hot path
  const int n = b.size;
  const double* a = A.data();
  const Eigen::Index lda = A.outerStride();
  double anorm2 = 0.0;
  for (int c = 0; c < n; ++c)
    for (int r = 0; r < b.rows; ++r) anorm2 += a[r + c * lda] * a[r + c * lda];
  const double drop = kRankDrop * std::sqrt(anorm2);
  b.rank = 0;
  b.sweeps = 1;
  b.R.setZero(b.rows, b.rows);
  for (int r = 0; r < b.rows; ++r) {
    double* q = b.Q.col(b.rank).data();
    double before2 = 0.0;
    for (int c = 0; c < n; ++c) {
      q[c] = a[r + c * lda];
      before2 += q[c] * q[c];
    }
    // classical Gram-Schmidt, repeated when the row lost most of its length to the earlier
    // directions (Kahan-Parlett "twice is enough": then Q is orthonormal to rounding)
    double nq2 = before2;
    for (int pass = 0; pass < 2 && b.rank > 0; ++pass) {
      for (int k = 0; k < b.rank; ++k) {
        const double* qk = b.Q.col(k).data();
        double d = 0.0;
        for (int c = 0; c < n; ++c) d += qk[c] * q[c];
        b.R(k, r) += d;
        for (int c = 0; c < n; ++c) q[c] -= d * qk[c];
      }
      const double prev2 = nq2;
      nq2 = 0.0;
      for (int c = 0; c < n; ++c) nq2 += q[c] * q[c];
      if (nq2 > 0.5 * prev2) break;
    }
    const double nq = std::sqrt(nq2);
    if (nq <= drop) continue;  // dependent row: its direction is already removed
    const double inv = 1.0 / nq;
    for (int c = 0; c < n; ++c) q[c] *= inv;
    b.R(b.rank, r) = nq;
    ++b.rank;
  }
  // singular values of A from the rank x rows factor (A^T = Q R, Q orthonormal)
  if (b.rank == 0) {
    b.sigma_max = b.sigma_min = 0.0;
    return;
  }
  if (b.rank == b.rows) {
    // a cheap lower bound on sigma_min / sigma_max of the triangular factor:
    // sigma_min >= |det R| / sigma_max^(r-1) and sigma_max <= |R|_F
    const double fro = b.R.topRows(b.rank).norm();
    double det = 1.0;
    for (int k = 0; k < b.rank; ++k) det *= b.R(k, k) / fro;
    if (std::abs(det) >= exact_below) {
      b.sigma_max = fro;
      b.sigma_min = std::abs(det) * fro;
      b.sigma_exact = false;
      return;
    }
  }
  b.sigma_exact = true;
  // the SVD of the small factor: sigma_min to about eps sigma_max absolute. (The closed-form
  // eigenvalues of the 3x3 Gram matrix, used here before, lost sigma_min entirely near the
  // damping threshold: at a ratio of 1e-6 they gave 3.8e-6 or 0.)
  rws.svd.compute(b.R.topRows(b.rank));
  const auto& sv = rws.svd.singularValues();
  b.sigma_max = sv[0];
  const int g = std::max(b.generic_rank, 1);
  b.sigma_min = b.rank < g ? 0.0 : sv[g - 1];
}

// factorCoupling after its callers' checkFits (the projection checks once, not twice)
double factorBlocks(const Workspace& ws, RnsWorkspace& rws, bool exact) {
  const RnsOptions& o = rws.options();
  // exact singular values always, or only where the cheap bound is below the damping threshold
  const double exact_below = exact ? std::numeric_limits<double>::infinity() : o.damping_threshold;
  double ratio = 1.0;
  for (auto& b : rws.blocks) {
    if (o.coupling == CouplingKind::Angular) {
      const auto A = blockColumns(ws.Ht_bm, b, b.A);
      if (!factorBlockCholesky<3>(A.data(), A.outerStride(), b, exact_below))
        factorBlock(A, b, rws, exact_below);
    } else {
      const auto A = blockColumns(ws.Hbm, b, b.A);
      if (!factorBlockCholesky<6>(A.data(), A.outerStride(), b, exact_below))
        factorBlock(A, b, rws, exact_below);
    }
    // a frozen block (full column rank: it stays still) or one with nothing to remove at any
    // pose (generic rank 0: theta' = zeta') has no singularity to watch
    if (b.rank >= b.size || b.generic_rank == 0) continue;
    ratio = std::min(ratio, b.sigmaRatio());
  }
  return ratio;
}

}  // namespace

void projectBlock(const RnsWorkspace::Block& b, const double* D, Eigen::Index ldd, double* t) {
  if (b.size == 7)
    projectSweeps<7>(b, t, D, ldd);
  else if (b.size == 6)
    projectSweeps<6>(b, t, D, ldd);
  else
    projectSweeps(b, t, D, ldd);
}

double factorCoupling(const Model& m, const Workspace& ws, RnsWorkspace& rws, bool exact) {
  checkFits(m, ws, rws);
  return factorBlocks(ws, rws, exact);
}

double couplingSigmaRatio(const Model& m, const Workspace& ws, RnsWorkspace& rws) {
  checkFits(m, ws, rws);
  const RnsOptions& o = rws.options();
  double ratio = 1.0;
  for (auto& b : rws.blocks) {
    // eigenvalues ascending, rows of them
    const double* lam = nullptr;
    if (o.coupling == CouplingKind::Angular) {
      const auto A = blockColumns(ws.Ht_bm, b, b.A);
      Mat3 G;
      G.noalias() = A * A.transpose();
      // iterative (QR) eigenvalues: the closed form (computeDirect) loses the small eigenvalue
      // near singular poses (negative at a ratio of 1e-6, a false "singular" event)
      rws.eig3.compute(G, Eigen::EigenvaluesOnly);
      lam = rws.eig3.eigenvalues().data();
    } else {
      const auto A = blockColumns(ws.Hbm, b, b.A);
      Mat6 G;
      G.noalias() = A * A.transpose();
      rws.eig6.compute(G, Eigen::EigenvaluesOnly);
      lam = rws.eig6.eigenvalues().data();
    }
    // the rank as the projection's Gram-Schmidt sees it: singular values above 64 eps |A|_F
    double trace = 0.0;
    for (int k = 0; k < b.rows; ++k) trace += lam[k];
    int rank = 0;
    for (int k = 0; k < b.rows; ++k)
      if (lam[k] > kRankDrop * kRankDrop * trace) ++rank;
    // never above the generic rank: an eigenvalue of A A^T carries rounding of about eps trace,
    // far above the cutoff, so a structurally empty direction that is not exactly zero in these
    // axes (a planar arm off the base's xy-plane) would count, and the block read as frozen
    rank = std::min(rank, b.generic_rank);
    // a frozen block (it stays still) or one with nothing to remove anywhere: no singularity
    if (rank >= b.size || b.generic_rank == 0) continue;
    // the generic_rank-th singular value, 0 when the rank has dropped below it; for generic rank
    // 1 the largest against its generic size
    const int g = b.generic_rank;
    const double lmin = rank < g ? 0.0 : lam[b.rows - g], lmax = std::max(lam[b.rows - 1], 0.0);
    double r = 0.0;
    if (g == 1)
      r = b.sigma_scale > 0.0 ? std::sqrt(lmax) / b.sigma_scale : 0.0;
    else
      r = lmax > 0.0 ? std::sqrt(std::max(lmin, 0.0) / lmax) : 0.0;
    ratio = std::min(ratio, r);
  }
  return ratio;
}

namespace {

// the smallest bound couplingSigmaRatioBound gives (below it, rounding could take the eigenvalues'
// ratio under the bound: see rns.hpp)
constexpr double kRatioBoundMin = 1e-5;

// the smallest Gram trace (|A|_F^2) of a block whose bound is given (0 below it: the exact ratio).
// The rounding margins are relative (to tr^3 for 3 rows, to the Gram entries for the Cholesky
// route), which fails near subnormal numbers, where rounding is absolute: the paper model with every
// mass and inertia times 1e-56 gave bounds up to 17 times the true ratio. With tr >= 1e-80, tr^3 and
// the Gram entries that matter stay normal
constexpr double kRatioBoundMinTrace = 1e-80;

// a block's ratio bound sqrt(det G) / tr(G)^(Rows/2) (0: none), G = A A^T: for 6 rows from
// choleskyOfGram (prod R_kk = sqrt(det G)); for 3 rows with the determinant in closed form (one
// square root and one division, not a factorisation's chain of them), lowered by what rounding can
// add to det G / tr^3: the cofactor sum errs by at most about 5 eps times the sum of its products'
// magnitudes (<= 6 tr^3 for a positive semidefinite G), and the Gram matrix's own rounding (at most
// 6 eps sqrt(g_ii g_jj) per entry) moves det G by at most |adj G|_F |E|_F <= 11 eps tr^3: 128 eps
// covers both
template <int Rows>
double blockRatioBound(const Eigen::Ref<const Eigen::MatrixXd>& A, int n) {
  if (Rows == 3) {
    if (n < 3) return 0.0;
    double g00 = 0.0, g01 = 0.0, g02 = 0.0, g11 = 0.0, g12 = 0.0, g22 = 0.0;
    for (int c = 0; c < n; ++c) {
      const double* a = A.data() + c * A.outerStride();
      g00 += a[0] * a[0];
      g01 += a[0] * a[1];
      g02 += a[0] * a[2];
      g11 += a[1] * a[1];
      g12 += a[1] * a[2];
      g22 += a[2] * a[2];
    }
    const double tr = g00 + g11 + g22;
    if (!(tr >= kRatioBoundMinTrace)) return 0.0;
    const double det = g00 * (g11 * g22 - g12 * g12) - g01 * (g01 * g22 - g12 * g02) + g02 * (g01 * g12 - g11 * g02);
    const double b2 = det / (tr * tr * tr) - 128.0 * std::numeric_limits<double>::epsilon();
    return b2 > 0.0 ? std::sqrt(b2) : 0.0;
  }
  double R[Rows][Rows] = {};
  double fro = 0.0, det = 0.0;
  const bool ok = n == 7   ? choleskyOfGram<Rows, 7>(A.data(), A.outerStride(), n, R, fro, det)
                  : n == 6 ? choleskyOfGram<Rows, 6>(A.data(), A.outerStride(), n, R, fro, det)
                           : choleskyOfGram<Rows>(A.data(), A.outerStride(), n, R, fro, det);
  return ok && fro * fro >= kRatioBoundMinTrace ? det : 0.0;
}

}  // namespace

double couplingSigmaRatioBound(const Model& m, const Workspace& ws, RnsWorkspace& rws) {
  checkFits(m, ws, rws);
  const bool angular = rws.options().coupling == CouplingKind::Angular;
  double bound = 1.0;
  for (auto& b : rws.blocks) {
    // only blocks of full generic rank with joints to spare: couplingSigmaRatio watches them
    // wherever their rank is full (never frozen: rank rows < size), with ratio sqrt(lmin / lmax)
    if (b.generic_rank != b.rows || b.size <= b.rows) return 0.0;
    const double d = angular ? blockRatioBound<3>(blockColumns(ws.Ht_bm, b, b.A), b.size)
                             : blockRatioBound<6>(blockColumns(ws.Hbm, b, b.A), b.size);
    if (!(d >= kRatioBoundMin)) return 0.0;
    bound = std::min(bound, d);
  }
  return bound;
}

RnsReport projectReactionNullSpace(const Model& m, const Workspace& ws, RnsWorkspace& rws,
                                   const Eigen::Ref<const VecX>& zeta_dot,
                                   Eigen::Ref<VecX> theta_dot) {
  const RnsOptions& o = rws.options();
  checkFits(m, ws, rws);
  RNSIM_CHECK_SIZE(zeta_dot.size(), m.njoints, "desired joint rates");
  RNSIM_CHECK_SIZE(theta_dot.size(), m.njoints, "projected joint rates");
  RnsReport rep;
  theta_dot = zeta_dot;
  if (o.mode == RnsMode::None) {
    // no projection, but the joints in no block stay still and followers follow their leaders
    for (const int j : rws.still) theta_dot[j] = 0.0;
    for (const auto& b : rws.blocks)
      for (const auto& f : b.followers) theta_dot[f.joint] = f.multiplier * zeta_dot[b.joints[f.column]];
    return rep;
  }
  rep.min_sigma_ratio = factorBlocks(ws, rws, /*exact=*/false);
  for (const int j : rws.still) theta_dot[j] = 0.0;
  // a block's rates out of t: gathered back when not contiguous, and its followers'
  auto finish = [&](const RnsWorkspace::Block& b, const double* t) {
    if (!b.contiguous)
      for (int k = 0; k < b.size; ++k) theta_dot[b.joints[k]] = t[k];
    for (const auto& f : b.followers) theta_dot[f.joint] = f.multiplier * t[f.column];
  };
  auto sweep = [](const RnsWorkspace::Block& b, double* t) { projectBlock(b, nullptr, 0, t); };
  for (auto& b : rws.blocks) {
    // z: the block's desired rates; t: its projected rates, in place when the block is contiguous
    auto z = b.work.col(0);
    for (int k = 0; k < b.size; ++k) z[k] = zeta_dot[b.joints[k]];
    double* t = b.contiguous ? theta_dot.data() + b.first : b.work.col(1).data();
    Eigen::Map<VecX> th(t, b.size);
    th = z;
    b.damped = false;
    b.lambda2 = 0.0;
    if (b.rank >= b.size) {
      // the coupling has full column rank: no joint motion of this block is reactionless
      ++rep.frozen_blocks;
      th.setZero();
    } else if (b.generic_rank > 0 && b.rank == b.generic_rank && b.sigmaRatio() < o.damping_threshold) {
      // damped least squares: remove u_k u_k^T with weight s_k^2 / (s_k^2 + lambda^2), u_k the
      // left singular vectors of A^T = Q R = (Q U) S V^T (at the block's generic rank, which is
      // below its rows for a structurally rank-deficient block: the rest of the rows are empty)
      rep.damped = true;
      rws.svd.compute(b.R.topRows(b.rank), Eigen::ComputeFullU);
      const auto& U = rws.svd.matrixU();
      const auto& s = rws.svd.singularValues();
      // the damping from these singular values, the ones jointAcceleration differentiates
      b.sigma_max = s[0];
      b.sigma_min = s[b.rank - 1];
      const double eps = o.damping_threshold * b.dampingScale();
      const double lambda2 = std::max(0.0, eps * eps - b.sigma_min * b.sigma_min);
      b.damped = true;
      b.lambda2 = lambda2;
      for (int k = 0; k < b.rank; ++k) {
        // u = Q U_k (size n_b); coefficient u^T z
        double c = 0.0;
        for (int i = 0; i < b.rank; ++i) c += U(i, k) * b.Q.col(i).dot(z);
        const double f = s[k] * s[k] / (s[k] * s[k] + lambda2);
        for (int i = 0; i < b.rank; ++i) th -= (f * c * U(i, k)) * b.Q.col(i);
      }
    } else {
      // exact projection: th -= Q (Q^T th). With Q from Gram-Schmidt (orthonormal to rounding)
      // one sweep leaves |A th| at rounding level; with Q from Cholesky QR (orthonormal to
      // eps kappa^2) the second sweep squares the residual away
      sweep(b, t);
    }
    finish(b, t);
  }
  rep.empty_null_space = !rws.blocks.empty() && rep.frozen_blocks == static_cast<int>(rws.blocks.size());
  return rep;
}

}  // namespace rnsim
