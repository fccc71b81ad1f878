// SE(3): rigid-body transforms, their Lie algebra and its Jacobians.
//
// A transform T_ab = {R_ab, t_ab} maps points from frame b into frame a: p_a = R_ab p_b + t_ab, so
// T_ab * T_bc = T_ac and t_ab is the origin of b seen in a (thesis eq. 2.21; the extrinsic T_cr
// of docs/conventions.md is one of these). It is stored as a rotation matrix and a translation
// rather than a 4x4 matrix, so composing two of them costs two 3x3 products and nothing is wasted
// on the constant bottom row.
//
// Twists are xi = [rho; phi] with the TRANSLATION part first (Barfoot, Sophus). They relate to
// the group by
//   Exp(xi) = {Exp(phi), J_l(phi) rho},
//   T Exp(xi) T^{-1} = Exp(Adj(T) xi),
//   Exp(xi + d) ~= Exp(J_l(xi) d) Exp(xi) ~= Exp(xi) Exp(J_r(xi) d),
// with J_r(xi) = J_l(-xi). As for SO(3), the project perturbs transforms on the LEFT,
// T <- Exp(d) T. The 6x6 Jacobians are block upper triangular, [J(phi), Q; 0, J(phi)], where Q
// is Barfoot's coupling block (State Estimation for Robotics, eq. 7.86).
//
// Scalar-generic like so3.hpp (double, float, ceres::Jet) and allocation free.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "radcal/geometry/so3.hpp"

namespace radcal::geometry {

template <typename T>
using Vector6 = Eigen::Matrix<T, 6, 1>;
template <typename T>
using Matrix4 = Eigen::Matrix<T, 4, 4>;
template <typename T>
using Matrix6 = Eigen::Matrix<T, 6, 6>;

template <typename T>
struct SE3 {
  Matrix3<T> R = Matrix3<T>::Identity();
  Vector3<T> t = Vector3<T>::Zero();

  static SE3 Identity() { return SE3{}; }

  /// T_ab * T_bc = T_ac.
  SE3 operator*(const SE3& other) const { return SE3{R * other.R, R * other.t + t}; }

  /// T_ab * p_b = p_a.
  Vector3<T> operator*(const Vector3<T>& p) const { return R * p + t; }

  /// T_ab.Inverse() = T_ba.
  SE3 Inverse() const {
    const Matrix3<T> R_inv = R.transpose();
    return SE3{R_inv, -(R_inv * t)};
  }

  /// The homogeneous 4x4 matrix [R t; 0 1].
  Matrix4<T> Matrix() const {
    Matrix4<T> m = Matrix4<T>::Identity();
    m.template topLeftCorner<3, 3>() = R;
    m.template topRightCorner<3, 1>() = t;
    return m;
  }

  /// The same transform in another scalar, e.g. a measured pose lifted into a Jet residual.
  template <typename U>
  SE3<U> Cast() const {
    return SE3<U>{R.template cast<U>(), t.template cast<U>()};
  }
};

/// [rho; phi] -> [Hat(phi) rho; 0 0].
template <typename T>
inline Matrix4<T> HatSE3(const Vector6<T>& xi) {
  Matrix4<T> m = Matrix4<T>::Zero();
  m.template topLeftCorner<3, 3>() = Hat<T>(xi.template tail<3>());
  m.template topRightCorner<3, 1>() = xi.template head<3>();
  return m;
}

/// Inverse of HatSE3; the top-left block must be skew-symmetric.
template <typename T>
inline Vector6<T> VeeSE3(const Matrix4<T>& m) {
  Vector6<T> xi;
  xi.template head<3>() = m.template topRightCorner<3, 1>();
  xi.template tail<3>() = Vee<T>(m.template topLeftCorner<3, 3>());
  return xi;
}

template <typename T>
inline SE3<T> ExpSE3(const Vector6<T>& xi) {
  const Vector3<T> phi = xi.template tail<3>();
  return SE3<T>{ExpSO3<T>(phi), LeftJacobianSO3<T>(phi) * xi.template head<3>()};
}

/// Rotation part with angle in [0, pi], as LogSO3.
template <typename T>
inline Vector6<T> LogSE3(const SE3<T>& pose) {
  const Vector3<T> phi = LogSO3<T>(pose.R);
  Vector6<T> xi;
  xi.template head<3>() = LeftJacobianInverseSO3<T>(phi) * pose.t;
  xi.template tail<3>() = phi;
  return xi;
}

/// Adj(T) = [R, Hat(t) R; 0, R] for the [rho; phi] layout.
template <typename T>
inline Matrix6<T> AdjointSE3(const SE3<T>& pose) {
  Matrix6<T> adj;
  adj.template topLeftCorner<3, 3>() = pose.R;
  adj.template topRightCorner<3, 3>() = Hat<T>(pose.t) * pose.R;
  adj.template bottomLeftCorner<3, 3>().setZero();
  adj.template bottomRightCorner<3, 3>() = pose.R;
  return adj;
}

namespace detail {

// theta^2 below which the Q block uses its series. Larger than kSmallAngleSq because Q's
// closed-form coefficients cancel to fourth and fifth order in theta: the theta^5 coefficient
// loses ~3 eps / theta^4, which at theta = 0.1 still costs only ~7e-15 relative in Q, while the
// series kept below (through theta^6) truncates at ~1e-18 there.
inline constexpr double kSE3QSmallAngleSq = 1e-2;

// Barfoot's Q_l(rho, phi), the upper-right block of the SE(3) left Jacobian.
template <typename T>
inline Matrix3<T> LeftJacobianQBlockSE3(const Vector3<T>& rho, const Vector3<T>& phi) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = phi.squaredNorm();
  T c1;  // (theta - sin(theta)) / theta^3
  T c2;  // (theta^2 + 2 cos(theta) - 2) / (2 theta^4)
  T c3;  // (2 theta - 3 sin(theta) + theta cos(theta)) / (2 theta^5)
  if (theta2 < T(kSE3QSmallAngleSq)) {
    c1 = T(1.0 / 6.0) -
         theta2 * (T(1.0 / 120.0) - theta2 * (T(1.0 / 5040.0) - theta2 * T(1.0 / 362880.0)));
    c2 = T(1.0 / 24.0) -
         theta2 * (T(1.0 / 720.0) - theta2 * (T(1.0 / 40320.0) - theta2 * T(1.0 / 3628800.0)));
    c3 = T(1.0 / 120.0) -
         theta2 * (T(1.0 / 2520.0) - theta2 * (T(1.0 / 120960.0) - theta2 * T(1.0 / 9979200.0)));
  } else {
    const T theta = sqrt(theta2);
    const T sin_theta = sin(theta);
    const T half_sin = sin(T(0.5) * theta);
    const T one_minus_cos = T(2) * half_sin * half_sin;  // no cancellation at small theta
    const T theta4 = theta2 * theta2;
    c1 = (theta - sin_theta) / (theta2 * theta);
    c2 = (T(0.5) * theta2 - one_minus_cos) / theta4;
    c3 = (T(3) * (theta - sin_theta) - theta * one_minus_cos) / (T(2) * theta4 * theta);
  }
  const Matrix3<T> P = Hat(phi);
  const Matrix3<T> Rh = Hat(rho);
  const Matrix3<T> PR = P * Rh;
  const Matrix3<T> RP = Rh * P;
  const Matrix3<T> PRP = PR * P;
  const Matrix3<T> PPR = P * PR;
  const Matrix3<T> RPP = RP * P;
  return T(0.5) * Rh + c1 * (PR + RP + PRP) + c2 * (PPR + RPP - T(3) * PRP) +
         c3 * (PRP * P + P * PRP);
}

}  // namespace detail

/// J_l(xi) = [J_l(phi), Q_l(rho, phi); 0, J_l(phi)].
template <typename T>
inline Matrix6<T> LeftJacobianSE3(const Vector6<T>& xi) {
  const Vector3<T> rho = xi.template head<3>();
  const Vector3<T> phi = xi.template tail<3>();
  const Matrix3<T> J = LeftJacobianSO3<T>(phi);
  Matrix6<T> out;
  out.template topLeftCorner<3, 3>() = J;
  out.template topRightCorner<3, 3>() = detail::LeftJacobianQBlockSE3<T>(rho, phi);
  out.template bottomLeftCorner<3, 3>().setZero();
  out.template bottomRightCorner<3, 3>() = J;
  return out;
}

/// J_r(xi) = J_l(-xi).
template <typename T>
inline Matrix6<T> RightJacobianSE3(const Vector6<T>& xi) {
  return LeftJacobianSE3<T>(-xi);
}

/// J_l(xi)^{-1} = [J_l^{-1}, -J_l^{-1} Q_l J_l^{-1}; 0, J_l^{-1}], singular only at theta = 2 pi.
template <typename T>
inline Matrix6<T> LeftJacobianInverseSE3(const Vector6<T>& xi) {
  const Vector3<T> rho = xi.template head<3>();
  const Vector3<T> phi = xi.template tail<3>();
  const Matrix3<T> J_inv = LeftJacobianInverseSO3<T>(phi);
  Matrix6<T> out;
  out.template topLeftCorner<3, 3>() = J_inv;
  out.template topRightCorner<3, 3>() = -J_inv * detail::LeftJacobianQBlockSE3<T>(rho, phi) * J_inv;
  out.template bottomLeftCorner<3, 3>().setZero();
  out.template bottomRightCorner<3, 3>() = J_inv;
  return out;
}

/// J_r(xi)^{-1} = J_l(-xi)^{-1}.
template <typename T>
inline Matrix6<T> RightJacobianInverseSE3(const Vector6<T>& xi) {
  return LeftJacobianInverseSE3<T>(-xi);
}

}  // namespace radcal::geometry
