#include "engine/workspace.hpp"

namespace rnsim {

Workspace::Workspace(const Model& m, bool mass_matrix)
    : R(m.nb, Mat3::Identity()),
      p(m.nb, Vec3::Zero()),
      c(m.nb, Vec3::Zero()),
      axis(m.njoints, Vec3::Zero()),
      S(m.njoints, Vec6::Zero()),
      mc(m.nb, 0.0),
      hc(m.nb, Vec3::Zero()),
      Ic(m.nb, Mat3::Zero()),
      F(m.njoints, Vec6::Zero()),
      Hbm(Mat6X::Zero(6, m.njoints)),
      Ht_bm(Mat3X::Zero(3, m.njoints)),
      Hbm_dot(Mat6X::Zero(6, m.njoints)),
      Ht_bm_dot(Mat3X::Zero(3, m.njoints)),
      hc_dot(m.nb, Vec3::Zero()),
      Ic_dot(m.nb, Mat3::Zero()),
      H(mass_matrix ? MatX::Zero(m.nv(), m.nv()) : MatX()),
      H_parent(m.parent),
      w(m.nb, Vec3::Zero()),
      vc(m.nb, Vec3::Zero()),
      tmp6x(Mat6X::Zero(6, m.njoints)) {}

bool Workspace::fits(const Model& m) const {
  return static_cast<int>(R.size()) == m.nb && static_cast<int>(S.size()) == m.njoints &&
         Hbm.cols() == m.njoints && (H.size() == 0 || (H.rows() == m.nv() && H.cols() == m.nv()));
}

}  // namespace rnsim
