// Unit quaternions as a second representation of SO(3).
//
// q = [w, x, y, z] = [cos(theta/2), sin(theta/2) a] represents the same rotation as
// Exp(theta a); q and -q are the same rotation (the double cover, thesis eq. 2.20). Storage
// follows Eigen::Quaternion (coeffs() is x, y, z, w in memory), but radcal PRINTS quaternions as
// [w, x, y, z] (docs/conventions.md) and TUM files store qx qy qz qw; ToWxyz/FromWxyz are the one
// place where the printed order is produced and read, so no caller indexes coeffs() by hand.
//
// The functions here share the singularity handling of so3.hpp: a Taylor branch in theta^2 (or
// |q_v|^2) where a closed form divides by a vanishing quantity, atan2 instead of acos, and
// Shepperd's largest-pivot choice so that every square root has an argument bounded away from
// zero. All of them therefore give finite, correct ceres::Jet derivatives everywhere.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "radcal/geometry/so3.hpp"

namespace radcal::geometry {

/// Quaternion of Exp(phi): [cos(theta/2), sin(theta/2)/theta phi].
template <typename T>
inline Eigen::Quaternion<T> ExpQuaternion(const Vector3<T>& phi) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = phi.squaredNorm();
  T w;
  T k;  // sin(theta/2) / theta
  if (theta2 < T(detail::kSmallAngleSq)) {
    w = T(1) - theta2 * (T(1.0 / 8.0) - theta2 * T(1.0 / 384.0));
    k = T(0.5) - theta2 * (T(1.0 / 48.0) - theta2 * T(1.0 / 3840.0));
  } else {
    const T theta = sqrt(theta2);
    w = cos(T(0.5) * theta);
    k = sin(T(0.5) * theta) / theta;
  }
  return Eigen::Quaternion<T>(w, k * phi.x(), k * phi.y(), k * phi.z());
}

/// Rotation vector of q with angle in [0, pi] (the shorter of q and -q). The result does not
/// depend on |q|, so a quaternion that has drifted off the unit sphere still gives its rotation.
template <typename T>
inline Vector3<T> LogQuaternion(const Eigen::Quaternion<T>& q) {
  using std::atan2;
  using std::sqrt;
  // Flip to the hemisphere w >= 0, where theta = 2 atan2(|v|, w) lies in [0, pi].
  const bool flip = q.w() < T(0);
  const T w = flip ? T(-q.w()) : q.w();
  const Vector3<T> v = flip ? Vector3<T>(-q.vec()) : Vector3<T>(q.vec());
  const T n2 = v.squaredNorm();
  if (n2 < T(detail::kSmallAngleSq) * w * w) {
    // 2 atan(n/w) / n = (2/w) (1 - (n/w)^2/3 + (n/w)^4/5 - ...).
    const T r2 = n2 / (w * w);
    return (T(2) / w * (T(1) - r2 * (T(1.0 / 3.0) - r2 * T(1.0 / 5.0)))) * v;
  }
  const T n = sqrt(n2);
  return (T(2) * atan2(n, w) / n) * v;
}

/// Quaternion of a rotation matrix (Shepperd 1978), returned with w >= 0 and unit norm.
/// Of the four candidates 4w^2 = 1 + tr, 4x^2 = 1 + 2 R00 - tr, ... it takes the square root of
/// the largest, which is >= 2/3 for any rotation, and reads the other three components from
/// off-diagonal sums and differences. A slightly non-orthonormal R gives a unit quaternion close
/// to its rotation.
template <typename T>
inline Eigen::Quaternion<T> QuaternionFromRotationMatrix(const Matrix3<T>& R) {
  using std::sqrt;
  const T trace = R.trace();
  int pivot = -1;  // -1: w, 0..2: x, y, z
  T largest = trace;
  for (int i = 0; i < 3; ++i) {
    if (R(i, i) > largest) {
      largest = R(i, i);
      pivot = i;
    }
  }
  T w;
  T x;
  T y;
  T z;
  if (pivot == -1) {
    const T s = T(2) * sqrt(T(1) + trace);  // 4 w
    w = T(0.25) * s;
    x = (R(2, 1) - R(1, 2)) / s;
    y = (R(0, 2) - R(2, 0)) / s;
    z = (R(1, 0) - R(0, 1)) / s;
  } else if (pivot == 0) {
    const T s = T(2) * sqrt(T(1) + R(0, 0) - R(1, 1) - R(2, 2));  // 4 x
    w = (R(2, 1) - R(1, 2)) / s;
    x = T(0.25) * s;
    y = (R(0, 1) + R(1, 0)) / s;
    z = (R(0, 2) + R(2, 0)) / s;
  } else if (pivot == 1) {
    const T s = T(2) * sqrt(T(1) - R(0, 0) + R(1, 1) - R(2, 2));  // 4 y
    w = (R(0, 2) - R(2, 0)) / s;
    x = (R(0, 1) + R(1, 0)) / s;
    y = T(0.25) * s;
    z = (R(1, 2) + R(2, 1)) / s;
  } else {
    const T s = T(2) * sqrt(T(1) - R(0, 0) - R(1, 1) + R(2, 2));  // 4 z
    w = (R(1, 0) - R(0, 1)) / s;
    x = (R(0, 2) + R(2, 0)) / s;
    y = (R(1, 2) + R(2, 1)) / s;
    z = T(0.25) * s;
  }
  if (w < T(0)) {
    w = -w;
    x = -x;
    y = -y;
    z = -z;
  }
  // The pivot component is >= 1/sqrt(6), so the norm is bounded away from zero.
  const T inv_norm = T(1) / sqrt(w * w + x * x + y * y + z * z);
  return Eigen::Quaternion<T>(w * inv_norm, x * inv_norm, y * inv_norm, z * inv_norm);
}

/// Rotation matrix of q (thesis eq. 2.20), divided by |q|^2 so that a non-unit quaternion gives
/// the rotation of q / |q| (as ceres::QuaternionToRotation does). q must be non-zero.
template <typename T>
inline Matrix3<T> RotationMatrixFromQuaternion(const Eigen::Quaternion<T>& q) {
  const T w = q.w();
  const T x = q.x();
  const T y = q.y();
  const T z = q.z();
  const T s = T(2) / (w * w + x * x + y * y + z * z);
  Matrix3<T> R;
  R(0, 0) = T(1) - s * (y * y + z * z);
  R(0, 1) = s * (x * y - w * z);
  R(0, 2) = s * (x * z + w * y);
  R(1, 0) = s * (x * y + w * z);
  R(1, 1) = T(1) - s * (x * x + z * z);
  R(1, 2) = s * (y * z - w * x);
  R(2, 0) = s * (x * z - w * y);
  R(2, 1) = s * (y * z + w * x);
  R(2, 2) = T(1) - s * (x * x + y * y);
  return R;
}

/// [w, x, y, z], the order in which radcal prints and stores quaternions.
template <typename T>
inline Eigen::Matrix<T, 4, 1> ToWxyz(const Eigen::Quaternion<T>& q) {
  return Eigen::Matrix<T, 4, 1>(q.w(), q.x(), q.y(), q.z());
}

/// Inverse of ToWxyz. Does not normalise.
template <typename T>
inline Eigen::Quaternion<T> FromWxyz(const Eigen::Matrix<T, 4, 1>& wxyz) {
  return Eigen::Quaternion<T>(wxyz(0), wxyz(1), wxyz(2), wxyz(3));
}

}  // namespace radcal::geometry
