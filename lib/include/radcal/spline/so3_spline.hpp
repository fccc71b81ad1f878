// So3Spline: a uniform cumulative B-spline of order K on SO(3), the orientation R_wb(t) of a body.
//
// The curve and its derivatives are those of So3Segment (thesis eq. 2.37-2.41): R(t) maps body
// vectors into the world, omega_b, alpha_b and jerk_b are the angular velocity, acceleration and
// jerk in the body frame, R' = R Hat(omega_b). The relative rotations phi_i = Log(R_i^T R_{i+1})
// depend only on the control points, so the spline keeps them next to the control points and
// updates them when a control point changes: a query then costs K - 1 exponentials and no
// logarithm.
//
// Perturbation convention (binding for the Jacobians below): control points and the evaluated
// rotation are perturbed on the LEFT, in the world frame, R <- Exp(psi) R, as in the thesis and in
// Ceres' (Eigen)QuaternionManifold. Hence, for a query at t supported by control points
// start_idx .. start_idx + K - 1,
//   Evaluate:             Exp(delta) R(t) = R(t; R_{start_idx+j} <- Exp(psi_j) R_{start_idx+j}),
//                         d_d_knot[j] = d delta / d psi_j;
//   AngularVelocity/...:  d_d_knot[j] = d omega_b / d psi_j (likewise alpha_b).
// Basalt, whose structure this follows, perturbs control points on the right; the derivation here
// (thesis eq. 2.42-2.49) is written for the left side and every block is checked against central
// differences in the tests.
//
// With D_j = J_r^{-1}(phi_j) R_j^T, the relative rotations respond to the control points as
// d phi_j / d psi_j = D_j and d phi_j / d psi_{j-1} = -D_j (eq. 2.46-2.47), and any quantity f
// gives d f / d psi_m = [m = 0] df/dpsi_0 + df/dphi_m D_m - df/dphi_{m+1} D_{m+1} (eq. 2.48-2.49).
//
// Time shift: for a quantity evaluated at t + tau, the derivative with respect to tau at tau = 0 is
//   for R:       R(t+tau) ~= Exp(tau omega_w) R(t), reported as the WORLD-frame angular velocity
//                omega_w = R(t) omega_b (the left-perturbation form of d/dtau R);
//   for omega_b: alpha_b;   for alpha_b: jerk_b.
//
// Sliding window: PushBack and PopFront change only the ends; the other control points and their
// cached relative rotations stay bit-identical.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <deque>

#include "radcal/core/time.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/spline/knot_grid.hpp"
#include "radcal/spline/so3_segment.hpp"
#include "radcal/spline/spline_basis.hpp"

namespace radcal::spline {

template <int K = 4>
class So3Spline {
  static_assert(K >= 4, "order >= 4 keeps angular acceleration continuous");

 public:
  static constexpr int kOrder = K;
  using Matrix3 = Eigen::Matrix3d;
  using Vector3 = Eigen::Vector3d;

  /// d_d_knot[j]: 3x3 Jacobian of the quantity w.r.t. the left perturbation of control point
  /// start_idx + j (see the header comment for what "the quantity" is for each call).
  struct Jacobian {
    std::size_t start_idx = 0;
    std::array<Matrix3, K> d_d_knot;
  };

  So3Spline(Timestamp t0, Duration dt) : grid_(t0, dt) {}

  const KnotGrid& grid() const { return grid_; }
  Timestamp t0() const { return grid_.t0(); }
  Duration dt() const { return grid_.dt(); }
  std::int64_t dt_ns() const { return grid_.dt_ns(); }
  /// End of the half-open domain [t0, end_time()); equal to t0 while there are fewer than K knots.
  Timestamp end_time() const { return grid_.KnotTime(num_segments()); }
  bool Contains(Timestamp t) const { return t >= t0() && t < end_time(); }

  std::size_t num_knots() const { return knots_.size(); }
  std::size_t num_segments() const { return knots_.size() >= K ? knots_.size() - K + 1 : 0; }
  const Matrix3& knot(std::size_t i) const { return knots_[i]; }
  const std::deque<Matrix3>& knots() const { return knots_; }
  /// Log(R_i^T R_{i+1}) for i = 0 .. num_knots() - 2, as used by the evaluation.
  const Vector3& relative_rotation(std::size_t i) const { return phi_[i]; }

  /// R must be a rotation matrix; the two cached relative rotations that touch it are refreshed.
  void SetKnot(std::size_t i, const Matrix3& R) {
    knots_[i] = R;
    if (i > 0) phi_[i - 1] = geometry::LogSO3<double>(knots_[i - 1].transpose() * R);
    if (i + 1 < knots_.size()) phi_[i] = geometry::LogSO3<double>(R.transpose() * knots_[i + 1]);
  }
  void PushBack(const Matrix3& R) {
    if (!knots_.empty()) phi_.push_back(geometry::LogSO3<double>(knots_.back().transpose() * R));
    knots_.push_back(R);
  }
  /// Removes the first control point and moves t0 one knot later; the others are untouched.
  void PopFront() {
    assert(!knots_.empty());
    knots_.pop_front();
    if (!phi_.empty()) phi_.pop_front();
    grid_.AdvanceOneKnot();
  }
  void PopBack() {
    assert(!knots_.empty());
    knots_.pop_back();
    if (!phi_.empty()) phi_.pop_back();
  }

  /// R_wb(t). J: left-perturbation Jacobians. d_dtau_w: world-frame angular velocity R omega_b.
  Matrix3 Evaluate(Timestamp t, Jacobian* J = nullptr, Vector3* d_dtau_w = nullptr) const {
    if (J != nullptr) ComputeJacobian(t, 0, J);
    if (d_dtau_w != nullptr) {
      const So3Kinematics<double> kin = Kinematics<1>(t, true);
      *d_dtau_w = kin.R_wb * kin.omega_b;
      return kin.R_wb;
    }
    return Kinematics<0>(t, true).R_wb;
  }

  /// Body angular velocity omega_b(t) in rad/s. d_dtau: alpha_b(t).
  Vector3 AngularVelocity(Timestamp t, Jacobian* J = nullptr, Vector3* d_dtau = nullptr) const {
    if (J != nullptr) ComputeJacobian(t, 1, J);
    if (d_dtau != nullptr) {
      const So3Kinematics<double> kin = Kinematics<2>(t, false);
      *d_dtau = kin.alpha_b;
      return kin.omega_b;
    }
    return Kinematics<1>(t, false).omega_b;
  }

  /// Body angular acceleration alpha_b(t) in rad/s^2. d_dtau: jerk_b(t).
  Vector3 AngularAcceleration(Timestamp t, Jacobian* J = nullptr, Vector3* d_dtau = nullptr) const {
    if (J != nullptr) ComputeJacobian(t, 2, J);
    if (d_dtau != nullptr) {
      const So3Kinematics<double> kin = Kinematics<3>(t, false);
      *d_dtau = kin.jerk_b;
      return kin.alpha_b;
    }
    return Kinematics<2>(t, false).alpha_b;
  }

  /// Body angular jerk in rad/s^3.
  Vector3 AngularJerk(Timestamp t) const { return Kinematics<3>(t, false).jerk_b; }

  /// R_wb, omega_b, alpha_b (and jerk_b if Derivatives == 3) in one pass over the segment.
  template <int Derivatives = 2>
  So3Kinematics<double> Kinematics(Timestamp t, bool with_rotation = true) const {
    assert(Contains(t));
    const SegmentPosition seg = grid_.Locate(t);
    std::array<Vector3, K - 1> phi;
    for (int j = 0; j < K - 1; ++j) phi[j] = phi_[seg.index + j];
    So3Kinematics<double> kin;
    EvaluateSo3Segment<K, Derivatives, double>(knots_[seg.index], phi, seg.u, grid_.inv_dt_s(),
                                               with_rotation, &kin);
    return kin;
  }

 private:
  // Jacobians of the quantity selected by `derivative` (0: R, 1: omega_b, 2: alpha_b). The value
  // itself always comes from EvaluateSo3Segment, so asking for a Jacobian never changes it. Follows
  // the recursion of So3Segment and carries d(quantity)/d(phi_j) along (forward mode over the K - 1
  // factors), then maps to the control points with eq. 2.48-2.49.
  void ComputeJacobian(Timestamp t, int derivative, Jacobian* J) const {
    using geometry::Hat;
    assert(Contains(t));
    const SegmentPosition seg = grid_.Locate(t);
    const std::size_t s = seg.index;
    const double inv_dt = grid_.inv_dt_s();
    std::array<double, K> lambda, dlambda, ddlambda;
    SplineBasis<K>::template Weights<0, true>(seg.u, inv_dt, lambda.data());
    SplineBasis<K>::template Weights<1, true>(seg.u, inv_dt, dlambda.data());
    SplineBasis<K>::template Weights<2, true>(seg.u, inv_dt, ddlambda.data());

    // Index j = 1 .. K-1 for the factors; entry 0 is unused so the code reads like the math.
    std::array<Matrix3, K> d_dphi;  // d(quantity) / d phi_j
    Matrix3 R = knots_[s];
    Vector3 omega = Vector3::Zero();
    Vector3 alpha = Vector3::Zero();
    std::array<Matrix3, K> d_omega_dphi;  // d omega_(m) / d phi_j, j <= m
    std::array<Matrix3, K> d_alpha_dphi;  // d alpha_(m) / d phi_j, j <= m
    const Matrix3 I = Matrix3::Identity();
    for (int m = 1; m < K; ++m) {
      const Vector3& phi_m = phi_[s + m - 1];
      const Vector3 k_phi = lambda[m] * phi_m;
      const Matrix3 A = geometry::ExpSO3<double>(k_phi);
      const Matrix3 At = A.transpose();
      if (derivative == 0) {
        // Exp(lambda (phi + d)) ~= Exp(lambda J_l(lambda phi) d) A, seen from the world through R.
        d_dphi[m] = lambda[m] * R * geometry::LeftJacobianSO3<double>(k_phi);
        R = (R * A).eval();
        continue;
      }
      const Vector3 v = dlambda[m] * phi_m;
      const Vector3 a = ddlambda[m] * phi_m;
      // d(A^T w)/d phi_m = lambda Hat(A^T w) J_r(lambda phi_m) for w independent of phi_m.
      const Matrix3 Jr_k = geometry::RightJacobianSO3<double>(k_phi);
      const Vector3 At_omega = At * omega;
      omega = At_omega + v;
      for (int j = 1; j < m; ++j) d_omega_dphi[j] = (At * d_omega_dphi[j]).eval();
      d_omega_dphi[m] = lambda[m] * Hat(At_omega) * Jr_k + dlambda[m] * I;
      if (derivative >= 2) {
        const Vector3 At_alpha = At * alpha;
        alpha = At_alpha + omega.cross(v) + a;
        const Matrix3 hat_v = Hat(v);
        for (int j = 1; j < m; ++j) {
          d_alpha_dphi[j] = (At * d_alpha_dphi[j] - hat_v * d_omega_dphi[j]).eval();
        }
        d_alpha_dphi[m] = -hat_v * d_omega_dphi[m] + dlambda[m] * Hat(omega) +
                          lambda[m] * Hat(At_alpha) * Jr_k + ddlambda[m] * I;
      }
    }
    if (derivative == 1) {
      for (int j = 1; j < K; ++j) d_dphi[j] = d_omega_dphi[j];
    } else if (derivative == 2) {
      for (int j = 1; j < K; ++j) d_dphi[j] = d_alpha_dphi[j];
    }

    // Eq. 2.46-2.49: phi_j = Log(R_{j-1}^T R_j) moves with psi_j through D_j, with psi_{j-1}
    // through -D_j; only the value depends on R_0 directly (delta = psi_0).
    J->start_idx = s;
    for (int m = 0; m < K; ++m) J->d_d_knot[m].setZero();
    if (derivative == 0) J->d_d_knot[0] = I;
    for (int j = 1; j < K; ++j) {
      const Matrix3 D =
          geometry::RightJacobianInverseSO3<double>(phi_[s + j - 1]) * knots_[s + j].transpose();
      const Matrix3 block = d_dphi[j] * D;
      J->d_d_knot[j] += block;
      J->d_d_knot[j - 1] -= block;
    }
  }

  KnotGrid grid_;
  std::deque<Matrix3> knots_;
  std::deque<Vector3> phi_;
};

}  // namespace radcal::spline
