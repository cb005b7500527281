#pragma once
/// \file rns.hpp
/// Reaction null space (RNS) projection (paper eqs. 5-7): joint rates that leave the base
/// undisturbed, theta' = (I - A^+ A) zeta', computed in O(N r^2) (r <= 6 rows per block) without
/// forming an N x N projector. A is, per block of joints,
///   angular coupling: Ht_bm columns (3 x n_b), so L about the CoM stays 0 and the base does not
///                     rotate; the base still translates (the CoM is fixed, not the base);
///   full coupling:    Hbm columns (6 x n_b), so P and L_o both stay 0: the base neither rotates
///                     nor translates (needs n_b > 6 joints for a non-empty null space).
/// Blocks: per arm ("case 2": every arm reactionless by itself) or all joints at once ("case 1":
/// one arm may cancel another's reaction). The arms are the model's (one per subtree of the base)
/// or the user's (RnsOptions::blocks: any sets of joints; joints in none are held still). A block
/// holds independent joints only: a <mimic> follower's coupling column is added, times its
/// multiplier, to its leader's (the coupling in the independent coordinates, A T), and its rate
/// follows the leader's.
/// The row space of A is orthonormalised by Cholesky QR of the small Gram matrix A A^T when the
/// block is well conditioned (a cheap bound says sigma_min / sigma_max >= 1e-4; the projection
/// then sweeps twice), and otherwise by classical Gram-Schmidt with reorthogonalisation (rank
/// revealing: rows dependent to rounding are dropped). Either way |A theta'| stays at rounding
/// level; the singular values of A come from the small triangular factor. Below a threshold on
/// sigma_min / sigma_max the projection is damped (damped least squares, Maciejewski-Klein).
/// A block whose coupling is rank deficient by structure (planar arms) is measured at its generic
/// rank: sigma_min is the generic_rank-th singular value, and a block of generic rank 1 compares
/// |A| with its size at generic poses (Block::sigmaRatio), so both are damped and watched too.
#include <string>
#include <vector>

#include "engine/workspace.hpp"

namespace rnsim {

enum class RnsMode { PerArm, Combined, None };
enum class CouplingKind { Angular, Full };

/// "per-arm", "combined", "none" / "angular", "full".
const char* toString(RnsMode mode);
const char* toString(CouplingKind kind);
/// Parses the names above; throws InputError naming the option and the valid values.
RnsMode parseRnsMode(const std::string& text);
CouplingKind parseCouplingKind(const std::string& text);

struct RnsOptions {
  RnsMode mode = RnsMode::PerArm;
  CouplingKind coupling = CouplingKind::Angular;
  double damping_threshold = 1e-6;  ///< damp when sigma_min / sigma_max falls below this
  /// User-defined blocks ("arms"): each a list of independent joints (indices), a joint in at most
  /// one; the joints in none (and their followers) are held still. Empty: the model's arms. With
  /// Combined, one block of their union.
  std::vector<std::vector<int>> blocks;
};

/// Per-evaluation buffers of the projection, and the options they were built for (the blocks
/// follow the mode, their row count the coupling kind): the functions below take the options
/// from here, so a workspace cannot be used with options it was not laid out for. Built from a
/// Model; allocates only here.
struct RnsWorkspace {
  RnsWorkspace(const Model& model, const RnsOptions& options);
  /// True when the blocks are those of this model (the arms, or all joints for Combined).
  bool fits(const Model& model) const;
  const RnsOptions& options() const { return options_; }

  struct Block {
    std::vector<int> joints;  ///< the independent joints of the block, in column order
    int first = 0, size = 0;  ///< joints.front(), joints.size()
    /// joints are [first, first + size) and none has a follower: the coupling's columns are read
    /// in place; otherwise they are gathered into A (followers folded in)
    bool contiguous = true;
    struct Follower {
      int joint = 0;          ///< the <mimic> joint
      int column = 0;         ///< its leader's position in joints
      double multiplier = 1.0;
    };
    std::vector<Follower> followers;
    Eigen::MatrixXd A, Adot;  ///< gathered coupling columns and their rate (rows x size), if !contiguous
    Eigen::MatrixXd work;     ///< per-block scratch vectors (size x 8)
    int rows = 0;             ///< 3 (angular) or 6 (full)
    Eigen::MatrixXd Q;        ///< orthonormal basis of the row space of A, columns  (size x rows)
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> R;  ///< A^T = Q R  (rank x rows)
    int rank = 0;
    /// the rank of A at generic poses (the largest over a few poses when the workspace is built):
    /// below rows for a structurally rank-deficient block (planar arms: angular coupling rank 1)
    int generic_rank = 0;
    /// singular values of A: sigma_min is the generic_rank-th (0 when the rank has dropped below
    /// generic_rank), so a structurally rank-deficient block is singular only where it loses more
    double sigma_max = 0.0, sigma_min = 0.0;
    /// generic rank 1 only: the largest sigma_max over the poses that found the generic rank. Such
    /// a block's only singularity is A -> 0 (the projector I - a a^T / |a|^2 turns ever faster),
    /// which sigma_min / sigma_max (always 1) cannot see: its ratio is sigma_max / sigma_scale
    double sigma_scale = 0.0;
    /// sigma_min / sigma_max, or sigma_max / sigma_scale for generic rank 1 (which may exceed 1):
    /// what the damping threshold and the singular event compare with (0 when the rank has dropped)
    double sigmaRatio() const {
      if (generic_rank == 1) return sigma_scale > 0.0 ? sigma_max / sigma_scale : 0.0;
      return sigma_max > 0.0 ? sigma_min / sigma_max : 0.0;
    }
    /// the scale damped least squares sets its damping by: sigma_scale for generic rank 1, else
    /// sigma_max (lambda^2 = (damping_threshold scale)^2 - sigma_min^2)
    double dampingScale() const { return generic_rank == 1 ? sigma_scale : sigma_max; }
    bool sigma_exact = true;  ///< false: sigma_max is the upper bound |R|_F, sigma_min a lower bound
    int sweeps = 1;           ///< projection sweeps Q needs: 1 (Gram-Schmidt), 2 (Cholesky QR)
    // set by the last projectReactionNullSpace: how this block's rates were formed
    bool damped = false;      ///< damped least squares: theta' = zeta' - A^T (A A^T + lambda2 I)^{-1} A zeta'
    double lambda2 = 0.0;     ///< the damping (dampingScale() damping_threshold)^2 - sigma_min^2, when damped
  };
  std::vector<Block> blocks;
  std::vector<int> still;  ///< joints held still: in no block (user blocks) and their followers
  Eigen::JacobiSVD<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>> svd;
  Eigen::SelfAdjointEigenSolver<Mat3> eig3;
  Eigen::SelfAdjointEigenSolver<Mat6> eig6;
  Eigen::Matrix<double, 6, 1> coeff;  ///< scratch: Q^T zeta'

 private:
  RnsOptions options_;
  int njoints_ = 0;
};

/// The block's coupling columns, from all columns (ws.Ht_bm or ws.Hbm, or their rates): a view
/// when the block is contiguous, else gathered into buffer (sized rows x size) with each
/// follower's column added to its leader's. Allocates nothing.
Eigen::Ref<const Eigen::MatrixXd> blockColumns(const Eigen::Ref<const Eigen::MatrixXd>& all,
                                               const RnsWorkspace::Block& b, Eigen::MatrixXd& buffer);

/// Outcome of one projection.
struct RnsReport {
  double min_sigma_ratio = 1.0;  ///< min over blocks of sigma_min / sigma_max: a lower bound, exact
                                 ///< where below the damping threshold (factorCoupling: exact)
  bool damped = false;           ///< damped least squares was used in some block
  int frozen_blocks = 0;          ///< blocks whose coupling has full column rank: theta' = 0 there
  bool empty_null_space = false;  ///< every block is frozen: no joint can move reactionlessly
};

/// Projects zeta' into the reaction null space: result in theta_dot (njoints).
/// Needs computeCoupling (ws.Ht_bm or ws.Hbm, in any one frame: the null space does not depend on
/// the frame). With RnsMode::None theta' = zeta' (no projection, for comparison).
/// Throws InputError when rws or ws does not fit the model.
RnsReport projectReactionNullSpace(const Model& model, const Workspace& ws, RnsWorkspace& rws, const Eigen::Ref<const VecX>& zeta_dot,
                                   Eigen::Ref<VecX> theta_dot);

/// Factorises the coupling blocks only (orthonormal bases and singular values), as used by
/// projectReactionNullSpace. Needs computeCoupling. Returns min over the watched blocks of
/// Block::sigmaRatio() (1 when none is watched). Frozen blocks (full column rank: their joints
/// stay still) and blocks of generic rank 0 (nothing to remove anywhere) are not watched: they
/// have no singularity that could end a plan, so an antenna or pan-tilt unit on the base does not
/// stop the arms. A block whose rank drops below its generic rank (to 0 included) has ratio 0.
/// With exact = false the singular values are computed only where the cheap lower bound
/// |det R| / |R|_F^r on the ratio falls below the damping threshold (elsewhere the block holds
/// the bounds), which is all the projection needs.
double factorCoupling(const Model& model, const Workspace& ws, RnsWorkspace& rws, bool exact = true);

/// t (the block's b.size rates) := P_b t from the block's factors: b.sweeps sweeps of
/// t -= Q (Q^T t), or with D (b.rank x b.rank, leading dimension ldd) the damped t -= Q D (Q^T t)
/// once. Plain loops, the size fixed at compile time for 6 and 7 joints; allocates nothing.
void projectBlock(const RnsWorkspace::Block& b, const double* D, Eigen::Index ldd, double* t);

/// min over the watched blocks of Block::sigmaRatio() (sigma_min the generic_rank-th singular
/// value; sigma_max / sigma_scale for generic rank 1), from the eigenvalues of the Gram
/// matrices A A^T (iterative, Eigen's SelfAdjointEigenSolver): cheaper than factorCoupling,
/// accurate to about eps / ratio^2 relative (some percent at a ratio of 1e-7), which suits an
/// event threshold. Needs computeCoupling. Allocates nothing. Throws InputError when rws or ws
/// does not fit the model.
double couplingSigmaRatio(const Model& model, const Workspace& ws, RnsWorkspace& rws);

/// A lower bound on what couplingSigmaRatio returns, without its eigenvalues: the smallest over the
/// blocks of sqrt(det A A^T) / |A|_F^rows (the bound the projection uses, sigma_min >= prod sigma /
/// sigma_max^(rows-1), sigma_max <= |A|_F; less what rounding could add to it), or 0 when it
/// gives none: a block below full generic rank or without joints to spare, or a bound under 1e-5.
/// At or above 1e-5 the rounding of both computations (about 50 eps / ratio^2 relative on the
/// squared ratio, 1e-4 there) stays far inside the margin, so couplingSigmaRatio returns at least
/// 0.999 times a nonzero bound. Allocates nothing. Throws InputError when rws or ws does not fit
/// the model.
double couplingSigmaRatioBound(const Model& model, const Workspace& ws, RnsWorkspace& rws);

}  // namespace rnsim
