// SO(3): rotations as 3x3 matrices, their Lie algebra and its Jacobians.
//
// A rotation R in SO(3) is reached from its rotation vector phi in so(3) ~ R^3 (axis times angle
// theta = |phi|) by the exponential map, Exp(phi) = exp(Hat(phi)), and back by the logarithm, which
// returns the vector with theta in [0, pi]. Hat(a) is the skew matrix with Hat(a) b = a x b.
//
// Conventions (Barfoot 2024, Sola 2018, thesis section 2.1.3):
//   Exp(phi + d) ~= Exp(J_l(phi) d) Exp(phi) ~= Exp(phi) Exp(J_r(phi) d)        for small d,
//   Log(Exp(psi) Exp(phi)) ~= phi + J_l^{-1}(phi) psi,
//   Log(Exp(phi) Exp(psi)) ~= phi + J_r^{-1}(phi) psi                           (thesis eq. 2.44),
//   J_r(phi) = J_l(-phi) = J_l(phi)^T.
// The project perturbs rotations on the LEFT: R <- Exp(psi) R, with psi expressed in the frame
// that R maps into (thesis section 2.1.4, Ceres' QuaternionManifold). The Jacobians are still
// given for both sides because the B-spline recursions (thesis eq. 2.42-2.47) need the right ones.
//
// Everything is templated on the scalar T and is used with double, float and ceres::Jet. Math
// calls are unqualified after `using std::sin; ...` so that argument-dependent lookup finds the
// Jet overloads. Each function that divides by theta switches to a Taylor series in theta^2 below
// kSmallAngleSq. That branch is what keeps autodiff sound: sqrt(theta^2) has an infinite
// derivative at 0, while the series has the exact derivative there. The threshold trades the
// series' truncation error (below 1e-19 relative at theta^2 = 1e-6 with the terms kept) against the
// cancellation in the closed forms, whose derivatives lose about eps / theta (~2e-13 at
// theta = 1e-3).
//
// All functions are inline and allocate nothing: they sit inside spline evaluation.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace radcal::geometry {

template <typename T>
using Vector3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Matrix3 = Eigen::Matrix<T, 3, 3>;

namespace detail {
// theta^2 below which SO(3) functions use their Taylor series (see the header comment).
inline constexpr double kSmallAngleSq = 1e-6;
}  // namespace detail

/// Skew-symmetric matrix of v: Hat(a) * b = a.cross(b).
template <typename T>
inline Matrix3<T> Hat(const Vector3<T>& v) {
  Matrix3<T> m;
  m << T(0), -v.z(), v.y(),  //
      v.z(), T(0), -v.x(),   //
      -v.y(), v.x(), T(0);
  return m;
}

/// Inverse of Hat. Reads the three entries below/right of the diagonal; m must be skew-symmetric.
template <typename T>
inline Vector3<T> Vee(const Matrix3<T>& m) {
  return Vector3<T>(m(2, 1), m(0, 2), m(1, 0));
}

/// Exponential map (Rodrigues): R = cos(theta) I + sin(theta)/theta Hat(phi)
///                                  + (1 - cos(theta))/theta^2 phi phi^T.
template <typename T>
inline Matrix3<T> ExpSO3(const Vector3<T>& phi) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = phi.squaredNorm();
  T a;  // sin(theta) / theta
  T b;  // (1 - cos(theta)) / theta^2
  if (theta2 < T(detail::kSmallAngleSq)) {
    a = T(1) - theta2 * (T(1.0 / 6.0) - theta2 * T(1.0 / 120.0));
    b = T(0.5) - theta2 * (T(1.0 / 24.0) - theta2 * T(1.0 / 720.0));
  } else {
    // Half-angle forms: 1 - cos(theta) = 2 sin^2(theta/2) has no cancellation at small theta.
    const T theta = sqrt(theta2);
    const T s = sin(T(0.5) * theta);
    const T c = cos(T(0.5) * theta);
    a = T(2) * s * c / theta;
    b = T(2) * s * s / theta2;
  }
  const T cos_theta = T(1) - b * theta2;
  const T& x = phi.x();
  const T& y = phi.y();
  const T& z = phi.z();
  Matrix3<T> R;
  R(0, 0) = cos_theta + b * x * x;
  R(0, 1) = b * x * y - a * z;
  R(0, 2) = b * x * z + a * y;
  R(1, 0) = b * x * y + a * z;
  R(1, 1) = cos_theta + b * y * y;
  R(1, 2) = b * y * z - a * x;
  R(2, 0) = b * x * z - a * y;
  R(2, 1) = b * y * z + a * x;
  R(2, 2) = cos_theta + b * z * z;
  return R;
}

/// Logarithm: the rotation vector with angle in [0, pi]. At exactly pi both +-phi are valid and
/// either may be returned. R must be a rotation matrix (orthonormal to rounding).
///
/// Below 90 degrees the axis comes from the skew part (R - R^T)/2 = Hat(sin(theta) a), which is
/// well conditioned there. Beyond 90 degrees sin(theta) falls to zero at pi, so the axis comes
/// from the symmetric part (R + R^T)/2 = cos(theta) I + (1 - cos(theta)) a a^T instead, reading
/// its largest column, and the skew part gives sin(theta) along it. The angle is always an atan2 of
/// sin and cos, never an acos, so its derivative stays finite at 0 and pi.
template <typename T>
inline Vector3<T> LogSO3(const Matrix3<T>& R) {
  using std::atan2;
  using std::sqrt;
  const T cos_theta = T(0.5) * (R.trace() - T(1));
  const Vector3<T> w(T(0.5) * (R(2, 1) - R(1, 2)), T(0.5) * (R(0, 2) - R(2, 0)),
                     T(0.5) * (R(1, 0) - R(0, 1)));  // sin(theta) * axis
  if (cos_theta > T(0)) {
    const T s2 = w.squaredNorm();
    if (s2 < T(detail::kSmallAngleSq)) {
      // theta / sin(theta) = asin(s) / s = 1 + s^2/6 + 3 s^4/40 + ..., valid as theta < pi/2.
      return (T(1) + s2 * (T(1.0 / 6.0) + s2 * T(3.0 / 40.0))) * w;
    }
    const T s = sqrt(s2);
    return (atan2(s, cos_theta) / s) * w;
  }
  const Matrix3<T> S = T(0.5) * (R + R.transpose());
  int i = 0;
  if (S(1, 1) > S(i, i)) i = 1;
  if (S(2, 2) > S(i, i)) i = 2;
  Vector3<T> v = S.col(i);  // (1 - cos(theta)) a_i a, |a_i| >= 1/sqrt(3), so |v| >= 1/sqrt(3)
  v(i) -= cos_theta;
  const Vector3<T> axis = v / sqrt(v.squaredNorm());  // +-a
  // atan2 is odd in its first argument, so the sign of the axis cancels: (-theta)(-a) = theta a.
  return atan2(axis.dot(w), cos_theta) * axis;
}

/// Adjoint of SO(3): R Exp(phi) R^T = Exp(Adj(R) phi) with Adj(R) = R.
template <typename T>
inline Matrix3<T> AdjointSO3(const Matrix3<T>& R) {
  return R;
}

/// Left Jacobian (thesis eq. 2.24): J_l = I + (1 - cos(theta))/theta^2 Hat(phi)
///                                       + (theta - sin(theta))/theta^3 Hat(phi)^2.
template <typename T>
inline Matrix3<T> LeftJacobianSO3(const Vector3<T>& phi) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = phi.squaredNorm();
  T b;  // (1 - cos(theta)) / theta^2
  T c;  // (theta - sin(theta)) / theta^3
  if (theta2 < T(detail::kSmallAngleSq)) {
    b = T(0.5) - theta2 * (T(1.0 / 24.0) - theta2 * T(1.0 / 720.0));
    c = T(1.0 / 6.0) - theta2 * (T(1.0 / 120.0) - theta2 * T(1.0 / 5040.0));
  } else {
    const T theta = sqrt(theta2);
    const T s = sin(T(0.5) * theta);
    b = T(2) * s * s / theta2;
    c = (theta - T(2) * s * cos(T(0.5) * theta)) / (theta2 * theta);
  }
  // Hat(phi)^2 = phi phi^T - theta^2 I.
  Matrix3<T> J = c * (phi * phi.transpose()) + b * Hat(phi);
  J.diagonal().array() += T(1) - c * theta2;
  return J;
}

/// Right Jacobian (thesis eq. 2.25): J_r(phi) = J_l(-phi).
template <typename T>
inline Matrix3<T> RightJacobianSO3(const Vector3<T>& phi) {
  return LeftJacobianSO3<T>(-phi);
}

/// Inverse left Jacobian: J_l^{-1} = I - Hat(phi)/2
///                                  + (1 - (theta/2) cot(theta/2))/theta^2 Hat(phi)^2.
/// Singular only at theta = 2 pi, outside the range of LogSO3.
template <typename T>
inline Matrix3<T> LeftJacobianInverseSO3(const Vector3<T>& phi) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = phi.squaredNorm();
  T d;  // (1 - (theta/2) cot(theta/2)) / theta^2
  if (theta2 < T(detail::kSmallAngleSq)) {
    d = T(1.0 / 12.0) + theta2 * (T(1.0 / 720.0) + theta2 * T(1.0 / 30240.0));
  } else {
    const T theta = sqrt(theta2);
    const T half = T(0.5) * theta;
    d = (T(1) - half * cos(half) / sin(half)) / theta2;
  }
  Matrix3<T> J = d * (phi * phi.transpose()) - T(0.5) * Hat(phi);
  J.diagonal().array() += T(1) - d * theta2;
  return J;
}

/// Inverse right Jacobian (thesis eq. 2.45): J_r^{-1}(phi) = J_l^{-1}(-phi).
template <typename T>
inline Matrix3<T> RightJacobianInverseSO3(const Vector3<T>& phi) {
  return LeftJacobianInverseSO3<T>(-phi);
}

/// Geodesic distance |Log(R_a^T R_b)| in degrees, in [0, 180]; bi-invariant, so it is the same
/// for world-side and body-side differences. Meant for reporting errors: like any norm it has no
/// derivative at zero distance, so do not use it inside an autodiff residual.
template <typename T>
inline T AngularDistanceDeg(const Matrix3<T>& R_a, const Matrix3<T>& R_b) {
  using std::atan2;
  using std::sqrt;
  const Matrix3<T> R_ab = R_a.transpose() * R_b;
  const T cos_theta = T(0.5) * (R_ab.trace() - T(1));
  const T sin_theta = T(0.5) * sqrt((R_ab - R_ab.transpose()).squaredNorm() * T(0.5));
  return atan2(sin_theta, cos_theta) * T(180.0 / std::numbers::pi);
}

}  // namespace radcal::geometry
