#include "engine/free_floating_ode.hpp"

#include <algorithm>
#include <cmath>

#include "engine/crba.hpp"
#include "engine/error.hpp"
#include "engine/kinematics.hpp"
#include "engine/momentum.hpp"

namespace rnsim {

FreeFloatingOde::FreeFloatingOde(const Model& model, JointReference& reference,
                                 const TrackingOptions& o)
    : model_(model),
      ref_(reference),
      options_(o),
      ws_(model),
      ws_ref_(model),
      dws_(model),
      dws_ref_(model),
      qr_(VecX::Zero(model.njoints)),
      qdr_(VecX::Zero(model.njoints)),
      qddr_(VecX::Zero(model.njoints)),
      tau_(VecX::Zero(model.njoints)),
      err_(VecX::Zero(model.njoints)),
      jy_(VecX::Zero(size())),
      jtau0_(VecX::Zero(model.njoints)),
      jtau_(VecX::Zero(model.njoints)),
      jqdr0_(VecX::Zero(model.njoints)),
      jnu0_(VecX::Zero(6 + model.njoints)),
      jerr_(VecX::Zero(model.njoints)),
      dae_f_(VecX::Zero(size())),
      newton_Tth_(VecX::Zero(model.njoints)),
      newton_S_(MatX::Zero(6 + model.njoints, 6 + model.njoints)),
      newton_X_(MatX::Zero(reference.numStates(), reference.numStates())),
      newton_S_lu_(6 + model.njoints),
      newton_X_lu_(reference.numStates()),
      newton_zX_(VecX::Zero(reference.numStates())),
      newton_rD_(VecX::Zero(6 + model.njoints)),
      newton_cK_(VecX::Zero(7 + model.njoints)),
      arm_first_(model.njoints, 0),
      arm_last_(model.njoints, 0),
      mom_V_(model.nb, Vec6::Zero()),
      mom_G_(model.nb, Vec6::Zero()) {
  // bodies are in depth-first order (parent before child): a child of the base and its subtree
  // are a contiguous range [first, last), last = the model's subtree_end of first
  for (int i = 1; i < model.nb; ++i) {
    const int p = model.parent[i];
    arm_first_[i - 1] = p == 0 ? i : arm_first_[p - 1];
    arm_last_[i - 1] = model.subtree_end[arm_first_[i - 1]];
  }
  for (int i = 1; i < model.nb; ++i)
    for (int k = arm_first_[i - 1]; k < arm_last_[i - 1]; ++k)
      if (arm_first_[k - 1] != arm_first_[i - 1])
        throw InputError("FreeFloatingOde: the bodies of model " + model.name + " are not in depth-first order");
}

void FreeFloatingOde::torques(double t, const double* y, Eigen::Ref<VecX> tau,
                              Eigen::Ref<VecX> error) {
  const int n = model_.njoints;
  Eigen::Map<const VecX> theta(y + 7, n), theta_dot(y + 13 + n, n);
  ref_.evaluate(t, y + 13 + 2 * n, qr_, qdr_, qddr_);
  tau.setZero();
  if (options_.feedforward) {
    // inverse dynamics of the reference with the base moving as the zero-momentum plan has it
    // (torques do not depend on the base pose: evaluated with the base at the origin)
    forwardKinematics(model_, ws_ref_, BasePose{}, qr_);
    computeCoupling(model_, ws_ref_);
    const Vec6 twist = zeroMomentumBaseTwist(model_, ws_ref_, qdr_);
    inverseDynamics(model_, ws_ref_, dws_ref_, twist, qdr_, qddr_);
    tau = dws_ref_.tau;
  }
  error = qr_ - theta;
  tau += options_.kp * error + options_.kd * (qdr_ - theta_dot);
}

void FreeFloatingOde::rates(double t, const double* y, double* ydot) {
  const int n = model_.njoints;
  torques(t, y, tau_, err_);
  const Eigen::Map<const Vec4> q(y + 3);
  const double qn2 = q.squaredNorm();
  BasePose base;
  base.position = Eigen::Map<const Vec3>(y);
  base.quaternion = q / std::sqrt(qn2);
  Eigen::Map<const VecX> theta(y + 7, n), theta_dot(y + 13 + n, n);
  Vec6 twist;
  twist << Eigen::Map<const Vec3>(y + 7 + n), Eigen::Map<const Vec3>(y + 10 + n);
  forwardKinematics(model_, ws_, base, theta);
  // articulated-body algorithm: O(N), faster than CRBA + Cholesky from 7 joints up and the same
  // nu' to 1e-12 (bench/bench_dynamics_scaling.cpp, tests/unit/dynamics_test.cpp)
  forwardDynamicsAba(model_, ws_, dws_, twist, theta_dot, tau_);
  // kinematic part: r0' = v0, q0' = 1/2 (0, w) (x) q0, theta' = theta_dot
  ydot[0] = twist[0];
  ydot[1] = twist[1];
  ydot[2] = twist[2];
  const Vec3 w = twist.tail<3>();
  Eigen::Map<Vec4> qd(ydot + 3);
  qd[0] = -0.5 * (w[0] * q[1] + w[1] * q[2] + w[2] * q[3]);
  qd[1] = 0.5 * (w[0] * q[0] + w[1] * q[3] - w[2] * q[2]);
  qd[2] = 0.5 * (w[1] * q[0] + w[2] * q[1] - w[0] * q[3]);
  qd[3] = 0.5 * (w[2] * q[0] + w[0] * q[2] - w[1] * q[1]);
  qd -= options_.quaternion_gain * (qn2 - 1.0) * q;
  Eigen::Map<VecX>(ydot + 7, n) = theta_dot;
  // dynamic part: [v0'; w0'; theta'']
  Eigen::Map<VecX>(ydot + 7 + n, 6 + n) = dws_.nu_dot;
  // the reference's own joint angles, when it carries them
  if (ref_.numStates() > 0) Eigen::Map<VecX>(ydot + 13 + 2 * n, n) = qdr_;
}

namespace {

// the increment of a forward difference in y_j
double fdStep(double yj) { return 1.4901161193847656e-8 * std::max(std::abs(yj), 1.0); }
// the half-increment of a central difference: eps^(1/3) max(|y_j|, 1) balances rounding
// (eps |f| / h) and truncation (h^2 |f_yyy|)
double centralStep(double yj) { return 6.0554544523933395e-6 * std::max(std::abs(yj), 1.0); }
// G(q) of q' = 1/2 (0, w) (x) q = 1/2 G(q) w (w in world axes, q = (w, x, y, z)); G^T G = |q|^2 I
Eigen::Matrix<double, 4, 3> quaternionRateMatrix(const Vec4& q) {
  Eigen::Matrix<double, 4, 3> G;
  G << -q[1], -q[2], -q[3],  //
      q[0], q[3], -q[2],     //
      -q[3], q[0], q[1],     //
      q[2], -q[1], q[0];
  return G;
}

}  // namespace

void FreeFloatingOde::jacobian(double t, const double* y, double* J) {
  const int n = model_.njoints, sz = size(), nr = ref_.numStates();
  const int th = 7, v0 = 7 + n, w0 = 10 + n, thd = 13 + n, xs = 13 + 2 * n;
  auto at = [&](int i, int j) -> double& { return J[static_cast<std::size_t>(j) * sz + i]; };
  std::fill(J, J + static_cast<std::size_t>(sz) * sz, 0.0);
  const Eigen::Map<const Vec4> q(y + 3);
  Eigen::Map<const VecX> theta(y + th, n), theta_dot(y + thd, n);
  Vec6 twist;
  twist << Eigen::Map<const Vec3>(y + v0), Eigen::Map<const Vec3>(y + w0);
  // ---- exact kinematic rows ----
  for (int i = 0; i < 3; ++i) at(i, v0 + i) = 1.0;
  const Vec3 w = twist.tail<3>();
  const double qn2 = q.squaredNorm(), g = options_.quaternion_gain;
  // q' = 1/2 Omega(w) q - g (|q|^2 - 1) q: d/dq = 1/2 Omega(w) - g ((|q|^2 - 1) I + 2 q q^T)
  Eigen::Matrix4d Om;
  Om << 0, -w[0], -w[1], -w[2],  //
      w[0], 0, -w[2], w[1],      //
      w[1], w[2], 0, -w[0],      //
      w[2], -w[1], w[0], 0;
  const Eigen::Matrix4d dq = 0.5 * Om - g * ((qn2 - 1.0) * Eigen::Matrix4d::Identity() + 2.0 * q * q.transpose());
  // d/dw = 1/2 G(q)
  const Eigen::Matrix<double, 4, 3> G = quaternionRateMatrix(q);
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 4; ++k) at(3 + i, 3 + k) = dq(i, k);
    for (int k = 0; k < 3; ++k) at(3 + i, w0 + k) = 0.5 * G(i, k);
  }
  for (int i = 0; i < n; ++i) at(th + i, thd + i) = 1.0;
  // ---- nu' rows by differences of the dynamics (FK + ABA), torques shifted exactly ----
  torques(t, y, jtau0_, jerr_);
  jqdr0_ = qdr_;
  BasePose base;
  base.position = Eigen::Map<const Vec3>(y);
  base.quaternion = q / std::sqrt(qn2);
  // central differences (forward ones lose up to 1e-6 of the block's scale to rounding: the PD
  // torques make nu' large); the torques shift exactly with theta and theta_dot
  auto column = [&](int j, double dy) {
    jac_aba_calls_ += 2;
    for (int i = 0; i < 6 + n; ++i) at(v0 + i, j) = (jnu0_[i] - dws_.nu_dot[i]) / dy;
  };
  // base orientation (the torques do not depend on the base pose; r0's columns are zero): every
  // body moves, forward kinematics + ABA in full
  jy_ = Eigen::Map<const VecX>(y, sz);
  for (int j = 3; j < th; ++j) {
    const double h = centralStep(y[j]), yp = y[j] + h, ym = y[j] - h;
    for (const double yj : {yp, ym}) {
      jy_[j] = yj;
      BasePose b = base;
      b.quaternion = jy_.segment<4>(3).normalized();
      forwardKinematics(model_, ws_, b, theta);
      forwardDynamicsAba(model_, ws_, dws_, twist, theta_dot, jtau0_);
      if (yj == yp) jnu0_ = dws_.nu_dot;  // f(y + h e_j), then f(y - h e_j)
    }
    column(j, yp - ym);
    jy_[j] = y[j];
  }
  // joint angles: only the joint's arm (the base's child subtree that holds it) changes, so its
  // subtree's kinematics and the arm's share of the ABA are redone on the factors at y
  // (forwardDynamicsAbaSubtree: the same nu' as in full); the torque shifts by -kp h
  forwardKinematics(model_, ws_, base, theta);
  forwardDynamicsAba(model_, ws_, dws_, twist, theta_dot, jtau0_);
  jtau_ = jtau0_;
  for (int k = 0; k < n; ++k) {
    const int j = th + k, first = arm_first_[k], last = arm_last_[k];
    const double h = centralStep(y[j]), yp = y[j] + h, ym = y[j] - h;
    for (const double yj : {yp, ym}) {
      jy_[j] = yj;
      forwardKinematicsSubtree(model_, ws_, jy_.segment(th, n), k + 1, last);
      jtau_[k] = jtau0_[k] - options_.kp * (yj - y[j]);
      forwardDynamicsAbaSubtree(model_, ws_, dws_, twist, theta_dot, jtau_, first, last);
      if (yj == yp) jnu0_ = dws_.nu_dot;
    }
    column(j, yp - ym);
    jy_[j] = y[j];
    jtau_[k] = jtau0_[k];
    forwardKinematicsSubtree(model_, ws_, theta, k + 1, last);  // back to y's
  }
  // velocities at y's configuration, by forward differences of the velocity-dependent part alone:
  // nu' = M^-1 ([0; tau] - c(nu)) with tau's velocity dependence -kd theta_dot exact, so the
  // difference of ABA(nu + h e_j, -kd h e_j) and ABA(nu, 0) is free of the large PD torques'
  // rounding (one ABA per column: a joint rate's on its arm alone, as above)
  jtau_.setZero();
  forwardDynamicsAba(model_, ws_, dws_, twist, theta_dot, jtau_);
  jnu0_ = dws_.nu_dot;
  ++jac_aba_calls_;
  auto velocity = [&](int j, double dh) {
    ++jac_aba_calls_;
    for (int i = 0; i < 6 + n; ++i) at(v0 + i, j) = (dws_.nu_dot[i] - jnu0_[i]) / dh;
    jy_[j] = y[j];
  };
  for (int k = 0; k < n; ++k) {
    const int j = thd + k;
    const double yp = y[j] + fdStep(y[j]), dh = yp - y[j];
    jy_[j] = yp;
    jtau_[k] = -options_.kd * dh;
    forwardDynamicsAbaSubtree(model_, ws_, dws_, twist, jy_.segment(thd, n), jtau_, arm_first_[k], arm_last_[k]);
    jtau_[k] = 0.0;
    velocity(j, dh);
  }
  // the base twist's columns last (a full ABA each: the factors stay those of y's configuration)
  for (int j = v0; j < thd; ++j) {
    const double yp = y[j] + fdStep(y[j]), dh = yp - y[j];
    jy_[j] = yp;
    Vec6 tw;
    tw << jy_.segment<3>(v0), jy_.segment<3>(w0);
    forwardDynamicsAba(model_, ws_, dws_, tw, theta_dot, jtau_);
    velocity(j, dh);
  }
  // the reference's states: through the torques (forward differences: the reference's law is
  // the planner's, evaluated once per column), and the reference's own rows (x' = theta_r')
  for (int j = xs; j < xs + nr; ++j) {
    const double h = fdStep(y[j]);
    jy_[j] = y[j] + h;
    const double dh = jy_[j] - y[j];
    torques(t, jy_.data(), jtau_, jerr_);
    // nu' is affine in the torques: its change is M^-1 [0; d tau], on the factors of the last
    // ABA (at y's configuration: the velocity columns')
    jtau_ -= jtau0_;
    solveAbaInertia(model_, dws_, jtau_, Vec6::Zero(), jnu0_);
    for (int i = 0; i < 6 + n; ++i) at(v0 + i, j) = jnu0_[i] / dh;
    for (int i = 0; i < nr; ++i) at(xs + i, j) = (qdr_[i] - jqdr0_[i]) / dh;
    jy_[j] = y[j];
  }
}

void FreeFloatingOde::daeResidual(double t, const double* y, const double* yp, double* r) {
  const int sz = size();
  rates(t, y, dae_f_.data());
  for (int i = 0; i < sz; ++i) r[i] = yp[i] - dae_f_[i];
  momentumResidual(y, r + 7 + model_.njoints);
}

namespace {

// spatial algebra in rnsim's order (linear part first), all vectors about the base origin, world
// axes: the motion cross product a x b, the force cross product a x* f, and a composite inertia
// (mass m, first moment hm = m c, rotational inertia Ic about the origin) applied to a motion
Vec6 motionCross(const Vec6& a, const Vec6& b) {
  Vec6 r;
  const Vec3 av = a.head<3>(), aw = a.tail<3>(), bv = b.head<3>(), bw = b.tail<3>();
  r << crossOf(aw, bv) + crossOf(av, bw), crossOf(aw, bw);
  return r;
}
Vec6 forceCross(const Vec6& a, const Vec6& f) {
  Vec6 r;
  const Vec3 av = a.head<3>(), aw = a.tail<3>(), fp = f.head<3>(), fl = f.tail<3>();
  r << crossOf(aw, fp), crossOf(aw, fl) + crossOf(av, fp);
  return r;
}
Vec6 inertiaTimes(double m, const Vec3& hm, const Mat3& Ic, const Vec6& a) {
  Vec6 r;
  const Vec3 av = a.head<3>(), aw = a.tail<3>();
  r << m * av - crossOf(hm, aw), crossOf(hm, av) + Ic * aw;
  return r;
}

}  // namespace

void FreeFloatingOde::daeJacobian(double t, const double* y, double cj, double* J) {
  const int n = model_.njoints, sz = size(), mr = 7 + n, nb = model_.nb;
  jacobian(t, y, J);
  Eigen::Map<MatX> m(J, sz, sz);
  m *= -1.0;
  m.diagonal().array() += cj;
  // the momentum rows: h = T(r0) h_o, h_o = Hb nu_b + Hbm theta_dot about the base origin,
  // T = [[I, 0], [[r0]x, I]]; exact in every column (h is linear in the velocities; its
  // configuration derivative in closed form below)
  m.middleRows(mr, 6).setZero();
  const Vec6 h = momentumOf(y);  // ws_ at y's configuration: S, F, Hb, Hbm, composite inertias, r0
  const Vec3 P = h.head<3>();
  auto put = [&](int j, const Vec6& c) {  // column j of the rows: T c
    const Vec3 top = c.head<3>();
    for (int i = 0; i < 3; ++i) m(mr + i, j) = top[i];
    const Vec3 bottom = c.tail<3>() + ws_.r0.cross(top);
    for (int i = 0; i < 3; ++i) m(mr + 3 + i, j) = bottom[i];
  };
  // r0 (the velocities held, h_o does not depend on it): d(r0 x P) = e_a x P
  for (int a = 0; a < 3; ++a) {
    const Vec3 d = Vec3::Unit(a).cross(P);
    for (int i = 0; i < 3; ++i) m(mr + 3 + i, a) = d[i];
  }
  // a displacement s of a body's subtree (its joint's motion S_j, or the base's rotation) with the
  // velocities held moves every inertia (dI = s x* I - I s x) and every motion column below it
  // (dS_k = s x S_k), so a body's spatial velocity V_b changes by s x (V_b - V_p), V_p that of
  // the subtree's parent, and the subtree's momentum by s x* h_sub - I_sub (s x V_p), with
  // h_sub = I_sub V_p + sum over the subtree's joints of F_k theta_dot_k (F_k = I_k S_k)
  Eigen::Map<const VecX> theta_dot(y + 13 + n, n);
  mom_V_[0] << Eigen::Map<const Vec3>(y + 7 + n), Eigen::Map<const Vec3>(y + 10 + n);
  for (int i = 1; i < nb; ++i) {
    mom_V_[i] = mom_V_[model_.parent[i]] + ws_.S[i - 1] * theta_dot[i - 1];
    mom_G_[i] = ws_.F[i - 1] * theta_dot[i - 1];
  }
  for (int i = nb - 1; i > 1; --i)
    if (model_.parent[i] > 0) mom_G_[model_.parent[i]] += mom_G_[i];
  for (int i = 1; i < nb; ++i) {
    const Vec6& s = ws_.S[i - 1];
    const Vec6& Vp = mom_V_[model_.parent[i]];
    const Vec6 hsub = inertiaTimes(ws_.mc[i], ws_.hc[i], ws_.Ic[i], Vp) + mom_G_[i];
    put(7 + (i - 1), forceCross(s, hsub) - inertiaTimes(ws_.mc[i], ws_.hc[i], ws_.Ic[i], motionCross(s, Vp)));
  }
  // the base orientation: the whole system turns about the base origin, s = [0; e_a] (world
  // axes), V_p the base twist itself (held); a quaternion change dq turns it by
  // 2 G(q)^T dq / |q|^2 (q is normalised: the radial part does nothing)
  const Vec6 ho = h - (Vec6() << Vec3::Zero(), ws_.r0.cross(P)).finished();
  Eigen::Matrix<double, 6, 3> dphi;
  for (int a = 0; a < 3; ++a) {
    Vec6 s = Vec6::Zero();
    s[3 + a] = 1.0;
    dphi.col(a) = forceCross(s, ho) - ws_.Hb * motionCross(s, mom_V_[0]);
  }
  const Eigen::Map<const Vec4> q(y + 3);
  const Eigen::Matrix<double, 6, 4> dq = dphi * quaternionRateMatrix(q).transpose() * (2.0 / q.squaredNorm());
  for (int k = 0; k < 4; ++k) put(3 + k, dq.col(k));
  // the velocities: T Hb, T Hbm
  for (int k = 0; k < 6; ++k) put(mr + k, ws_.Hb.col(k));
  for (int k = 0; k < n; ++k) put(13 + n + k, ws_.Hbm.col(k));
}

void FreeFloatingOde::factorNewtonMatrix(const double* M) {
  const int n = model_.njoints, sz = size(), nr = ref_.numStates();
  const int nd = 6 + n, v0 = 7 + n, xs = 13 + 2 * n;
  const Eigen::Map<const MatX> m(M, sz, sz);
  newton_M_ = M;
  newton_Aq_inv_ = m.block<4, 4>(3, 3).inverse();
  newton_Tr_ = m.block<3, 3>(0, v0);
  newton_Tq_.noalias() = newton_Aq_inv_ * m.block<4, 3>(3, v0 + 3);
  for (int i = 0; i < n; ++i) newton_Tth_[i] = m(7 + i, v0 + 6 + i);
  // Schur complement S = M_DD - M_DK T, T = M_KK^-1 M_KD nonzero in the columns v0, w0, theta_dot
  newton_S_ = m.block(v0, v0, nd, nd);
  newton_S_.leftCols<3>().noalias() -= m.block(v0, 0, nd, 3) * newton_Tr_;
  newton_S_.middleCols<3>(3).noalias() -= m.block(v0, 3, nd, 4) * newton_Tq_;
  for (int i = 0; i < n; ++i) newton_S_.col(6 + i) -= newton_Tth_[i] * m.col(7 + i).segment(v0, nd);
  newton_S_lu_.compute(newton_S_);
  if (nr > 0) {
    newton_X_ = m.block(xs, xs, nr, nr);
    newton_X_lu_.compute(newton_X_);
  }
}

void FreeFloatingOde::solveNewtonMatrix(double* b) {
  const int n = model_.njoints, sz = size(), nr = ref_.numStates();
  const int nd = 6 + n, nk = 7 + n, v0 = 7 + n, xs = 13 + 2 * n;
  const Eigen::Map<const MatX> m(newton_M_, sz, sz);
  Eigen::Map<VecX> z(b, sz);
  if (nr > 0) newton_zX_ = newton_X_lu_.solve(z.segment(xs, nr));
  // c_K = M_KK^-1 b_K
  newton_cK_ = z.head(nk);
  newton_cK_.segment<4>(3) = newton_Aq_inv_ * z.segment<4>(3);
  newton_rD_ = z.segment(v0, nd);
  newton_rD_.noalias() -= m.block(v0, 0, nd, nk) * newton_cK_;
  if (nr > 0) newton_rD_.noalias() -= m.block(v0, xs, nd, nr) * newton_zX_;
  z.segment(v0, nd) = newton_S_lu_.solve(newton_rD_);
  // z_K = c_K - T z_D
  z.head<3>() = newton_cK_.head<3>() - newton_Tr_ * z.segment<3>(v0);
  z.segment<4>(3) = newton_cK_.segment<4>(3) - newton_Tq_ * z.segment<3>(v0 + 3);
  for (int i = 0; i < n; ++i) z[7 + i] = newton_cK_[7 + i] - newton_Tth_[i] * z[v0 + 6 + i];
  if (nr > 0) z.segment(xs, nr) = newton_zX_;
}

Vec6 FreeFloatingOde::momentumOf(const double* y) {
  const int n = model_.njoints;
  BasePose base;
  base.position = Eigen::Map<const Vec3>(y);
  base.quaternion = Eigen::Map<const Vec4>(y + 3).normalized();
  forwardKinematics(model_, ws_, base, Eigen::Map<const VecX>(y + 7, n));
  computeCoupling(model_, ws_);
  Vec6 twist;
  twist << Eigen::Map<const Vec3>(y + 7 + n), Eigen::Map<const Vec3>(y + 10 + n);
  Vec6 h = ws_.Hb * twist;
  h.noalias() += ws_.Hbm * Eigen::Map<const VecX>(y + 13 + n, n);
  // about a fixed world point (the world origin) so that h0 is a constant of the motion
  h.tail<3>() += ws_.r0.cross(h.head<3>());
  return h;
}

void FreeFloatingOde::setMomentumReference(const double* y) { h0_ = momentumOf(y); }

void FreeFloatingOde::momentumResidual(const double* y, double* r) {
  Eigen::Map<Vec6> out(r);
  out = momentumOf(y) - h0_;
}

void FreeFloatingOde::projectMomentum(const double* y, double* corr, double* err) {
  const int n = model_.njoints;
  const Vec6 dh = momentumOf(y) - h0_;
  // the constraint in [v0; w0] with L about the world origin: [P; L_O] = T (Hb nu_b + Hbm qd),
  // T = [[I, 0], [[r0]x, I]]; solve Hb d = T^{-1} dh for the base-twist correction
  Vec6 rhs = dh;
  rhs.tail<3>() -= ws_.r0.cross(dh.head<3>());
  Hb_ldlt_.compute(ws_.Hb);
  Eigen::Map<Vec6>(corr + 7 + n) = -Hb_ldlt_.solve(rhs);
  if (err) {
    // the linearised constraint (velocity part) applied to the error estimate
    Eigen::Map<Vec6> eb(err + 7 + n);
    Vec6 de = ws_.Hb * eb;
    de.noalias() += ws_.Hbm * Eigen::Map<const VecX>(err + 13 + n, n);
    eb -= Hb_ldlt_.solve(de);
  }
}

FreeFloatingSample FreeFloatingOde::makeSample() const {
  FreeFloatingSample s;
  s.joint_torque = VecX::Zero(model_.njoints);
  s.tracking_error = VecX::Zero(model_.njoints);
  s.end_effector_position = Mat3X::Zero(3, static_cast<int>(model_.end_effectors.size()));
  s.end_effector_orientation = Mat4X::Zero(4, static_cast<int>(model_.end_effectors.size()));
  return s;
}

void FreeFloatingOde::evaluate(double t, const double* y, FreeFloatingSample& s) {
  const int n = model_.njoints;
  torques(t, y, s.joint_torque, s.tracking_error);
  BasePose base;
  base.position = Eigen::Map<const Vec3>(y);
  base.quaternion = Eigen::Map<const Vec4>(y + 3).normalized();
  Eigen::Map<const VecX> theta(y + 7, n), theta_dot(y + 13 + n, n);
  Vec6 twist;
  twist << Eigen::Map<const Vec3>(y + 7 + n), Eigen::Map<const Vec3>(y + 10 + n);
  forwardKinematics(model_, ws_, base, theta);
  computeMassMatrix(model_, ws_);
  computeCoupling(model_, ws_);
  const Momentum h = computeMomentum(model_, ws_, twist, theta_dot);
  s.linear_momentum = h.P;
  s.angular_momentum = h.L_com;
  s.kinetic_energy = kineticEnergy(model_, ws_, twist, theta_dot);
  for (int e = 0; e < static_cast<int>(model_.end_effectors.size()); ++e) {
    const Pose pe = framePose(model_, ws_, model_.end_effectors[e]);
    s.end_effector_position.col(e) = pe.p;
    s.end_effector_orientation.col(e) = quaternionFromRotation(pe.R);
  }
}

}  // namespace rnsim
