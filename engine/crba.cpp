#include "engine/crba.hpp"

#include <cassert>

#include "engine/error.hpp"

namespace rnsim {

namespace {

// two doubles, one per body: the vector operations are those of each lane alone (IEEE), so the
// same bits as the scalar code of computeCompositeInertia with the operations in its order
typedef double Lanes __attribute__((vector_size(16)));

// the inertias about the base origin of bodies i and i + 1, both with a full inertia tensor, at
// once: R I R^T + m (|c|^2 I - c c^T) in the order Eigen computes it for one body (the 3 x 3
// product R I: rows 0 and 1 (p0 + p1) + p2, row 2 p0 + (p1 + p2); the dot products q0 + (q1 + q2),
// |c|^2 (q0 + q1) + q2)
void fullInertiaPair(const Model& m, Workspace& ws, int i) {
  const int i2 = i + 1;
  const Mat3 &A = ws.R[i], &A2 = ws.R[i2], &J = m.inertia[i], &J2 = m.inertia[i2];
  Lanes R[3][3], I[3][3], RI[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      R[r][c] = Lanes{A(r, c), A2(r, c)};
      I[r][c] = Lanes{J(r, c), J2(r, c)};
    }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const Lanes p0 = R[r][0] * I[0][c], p1 = R[r][1] * I[1][c], p2 = R[r][2] * I[2][c];
      RI[r][c] = r < 2 ? (p0 + p1) + p2 : p0 + (p1 + p2);
    }
  const Lanes mi = {m.mass[i], m.mass[i2]};
  const Lanes cv[3] = {Lanes{ws.c[i][0], ws.c[i2][0]}, Lanes{ws.c[i][1], ws.c[i2][1]}, Lanes{ws.c[i][2], ws.c[i2][2]}};
  const Lanes c2 = (cv[0] * cv[0] + cv[1] * cv[1]) + cv[2] * cv[2];
  const Lanes zero = {0.0, 0.0};
  Mat3 &Ic = ws.Ic[i], &Ic2 = ws.Ic[i2];
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r <= c; ++r) {
      const Lanes d = RI[r][0] * R[c][0] + (RI[r][1] * R[c][1] + RI[r][2] * R[c][2]);
      const Lanes v = d + mi * ((r == c ? c2 : zero) - cv[r] * cv[c]);
      Ic(r, c) = v[0];
      Ic(c, r) = v[0];
      Ic2(r, c) = v[1];
      Ic2(c, r) = v[1];
    }
  for (const int b : {i, i2}) {
    ws.mc[b] = m.mass[b];
    ws.hc[b] = m.mass[b] * ws.c[b];
  }
}

// F = Ic S for the motion S = [v; w], T a double or Lanes
template <class T>
inline void momentumPerUnitRate(const T v[3], const T w[3], const T h[3], T mi, const T I[3][3], T f[6]) {
  f[0] = mi * v[0] - (h[1] * w[2] - h[2] * w[1]);
  f[1] = mi * v[1] - (h[2] * w[0] - h[0] * w[2]);
  f[2] = mi * v[2] - (h[0] * w[1] - h[1] * w[0]);
  f[3] = (h[1] * v[2] - h[2] * v[1]) + I[0][0] * w[0] + I[0][1] * w[1] + I[0][2] * w[2];
  f[4] = (h[2] * v[0] - h[0] * v[2]) + I[1][0] * w[0] + I[1][1] * w[1] + I[1][2] * w[2];
  f[5] = (h[0] * v[1] - h[1] * v[0]) + I[2][0] * w[0] + I[2][1] * w[1] + I[2][2] * w[2];
}

}  // namespace

void computeCompositeInertia(const Model& m, Workspace& ws) {
  assert(ws.fits(m));
  // each body alone: mass, first moment m c and inertia about the base origin, world axes
  for (int i = 0; i < m.nb; ++i) {
    if (i + 1 < m.nb && !m.inertia_is_diagonal[i] && !m.inertia_is_diagonal[i + 1]) {
      fullInertiaPair(m, ws, i);  // two at once
      ++i;
      continue;
    }
    const double mi = m.mass[i];
    const Vec3& ci = ws.c[i];
    ws.mc[i] = mi;
    ws.hc[i] = mi * ci;
    // R I R^T + m (|c|^2 I - c c^T), symmetric: the upper triangle, then mirrored. With the
    // inertia diagonal in body axes (the usual URDF) R I R^T = sum_k I_kk r_k r_k^T, r_k the
    // columns of R
    const Mat3& Ri = ws.R[i];
    const double c2 = ci.squaredNorm();
    Mat3& Ic = ws.Ic[i];
    if (m.inertia_is_diagonal[i]) {
      const Vec3& d = m.inertia_diagonal[i];
      const Vec3 s0 = d[0] * Ri.col(0), s1 = d[1] * Ri.col(1), s2 = d[2] * Ri.col(2);
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r <= c; ++r) {
          const double v = s0[r] * Ri(c, 0) + s1[r] * Ri(c, 1) + s2[r] * Ri(c, 2) +
                           mi * ((r == c ? c2 : 0.0) - ci[r] * ci[c]);
          Ic(r, c) = v;
          Ic(c, r) = v;
        }
    } else {
      Mat3 RI;
      RI.noalias() = Ri * m.inertia[i];
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r <= c; ++r) {
          const double v = RI.row(r).dot(Ri.row(c)) + mi * ((r == c ? c2 : 0.0) - ci[r] * ci[c]);
          Ic(r, c) = v;
          Ic(c, r) = v;
        }
    }
  }
  // accumulate children into parents, leaves first (all in one frame, so they simply add)
  for (int i = m.nb - 1; i > 0; --i) {
    const int pi = m.parent[i];
    ws.mc[pi] += ws.mc[i];
    ws.hc[pi] += ws.hc[i];
    ws.Ic[pi] += ws.Ic[i];
  }
  // composite momentum per unit joint rate: F = Ic S, Ic S = [m v - h x w; h x v + I w]
  // (written out: Eigen's cross products here went through the stack and stalled on store
  // forwarding)
  // (two joints at a time in two-double vectors, the same operations per lane)
  int j = 0;
  for (; j + 1 < m.njoints; j += 2) {
    Lanes v[3], w[3], h[3], I[3][3], f[6];
    for (int k = 0; k < 3; ++k) {
      v[k] = Lanes{ws.S[j][k], ws.S[j + 1][k]};
      w[k] = Lanes{ws.S[j][3 + k], ws.S[j + 1][3 + k]};
      h[k] = Lanes{ws.hc[j + 1][k], ws.hc[j + 2][k]};
      for (int c = 0; c < 3; ++c) I[k][c] = Lanes{ws.Ic[j + 1](k, c), ws.Ic[j + 2](k, c)};
    }
    momentumPerUnitRate(v, w, h, Lanes{ws.mc[j + 1], ws.mc[j + 2]}, I, f);
    for (int k = 0; k < 6; ++k) {
      ws.F[j][k] = f[k][0];
      ws.F[j + 1][k] = f[k][1];
    }
  }
  for (; j < m.njoints; ++j) {
    const int i = j + 1;
    double v[3], w[3], h[3], I[3][3];
    for (int k = 0; k < 3; ++k) {
      v[k] = ws.S[j][k];
      w[k] = ws.S[j][3 + k];
      h[k] = ws.hc[i][k];
      for (int c = 0; c < 3; ++c) I[k][c] = ws.Ic[i](k, c);
    }
    momentumPerUnitRate(v, w, h, ws.mc[i], I, ws.F[j].data());
  }
}

Mat6 compositeSpatialInertia(const Workspace& ws, int i) {
  Mat6 I6;
  const Mat3 hx = skew(ws.hc[i]);
  I6 << ws.mc[i] * Mat3::Identity(), -hx, hx, ws.Ic[i];
  return I6;
}

void computeMassMatrix(const Model& m, Workspace& ws) {
  RNSIM_CHECK_SIZE(ws.H.rows(), m.nv(), "mass matrix of the workspace (built without one?)");
  computeCompositeInertia(m, ws);
  const Mat3 hx = skew(ws.hc[0]);
  ws.Hb << ws.M * Mat3::Identity(), -hx, hx, ws.Ic[0];
  for (int j = 0; j < m.njoints; ++j) ws.Hbm.col(j) = ws.F[j];
  auto& H = ws.H;
  if (ws.H_parent != m.parent) {  // another tree: its zeros are elsewhere (same size: no allocation)
    H.setZero();
    ws.H_parent = m.parent;
  }
  H.topLeftCorner<6, 6>() = ws.Hb;
  H.topRightCorner(6, m.njoints) = ws.Hbm;
  H.bottomLeftCorner(m.njoints, 6) = ws.Hbm.transpose();
  // joint block: Hm(a, j) = S_a^T F_j for every ancestor joint a of joint j (and a = j). Only
  // those entries are written: the others (joints on different branches) are zero since H was
  // made or cleared for this tree (H_parent above) and are never written, so no N^2 clearing (it was 30% of the time at 448
  // joints, bench/bench_dynamics_scaling.cpp)
  for (int j = 0; j < m.njoints; ++j) {
    for (int i = j + 1; i > 0; i = m.parent[i]) {
      const int a = i - 1;
      const double h = ws.S[a].dot(ws.F[j]);
      H(6 + a, 6 + j) = h;
      H(6 + j, 6 + a) = h;
    }
  }
}

}  // namespace rnsim
