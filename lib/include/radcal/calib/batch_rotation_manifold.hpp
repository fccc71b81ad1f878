// RotationVectorQuaternionManifold: an Eigen quaternion [x y z w] whose tangent is the rotation
// vector of a LEFT perturbation, q <- Exp(d) q.
//
// ceres::EigenQuaternionManifold also perturbs on the left, but its tangent is half the rotation
// vector (q <- [cos|d|, sin|d| d/|d|] q rotates by 2|d|), so its covariance would be a quarter of
// the rotation-vector covariance. The calibration reports the covariance of R_cr in radians of
// rotation about camera axes (R_cr <- Exp(d) R_cr, d in c), hence this manifold for q_cr.
#pragma once

#include <ceres/autodiff_manifold.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "radcal/geometry/quaternion.hpp"

namespace radcal::calib {

struct RotationVectorQuaternionPlus {
  template <typename T>
  bool Plus(const T* x, const T* delta, T* x_plus_delta) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(x);
    const Eigen::Map<const geometry::Vector3<T>> d(delta);
    Eigen::Map<Eigen::Quaternion<T>> out(x_plus_delta);
    out = (geometry::ExpQuaternion<T>(geometry::Vector3<T>(d)) * q).normalized();
    return true;
  }
  template <typename T>
  bool Minus(const T* y, const T* x, T* y_minus_x) const {
    const Eigen::Map<const Eigen::Quaternion<T>> qy(y);
    const Eigen::Map<const Eigen::Quaternion<T>> qx(x);
    Eigen::Map<geometry::Vector3<T>> d(y_minus_x);
    d = geometry::LogQuaternion<T>(qy * qx.conjugate());
    return true;
  }
};

using RotationVectorQuaternionManifold =
    ceres::AutoDiffManifold<RotationVectorQuaternionPlus, 4, 3>;

}  // namespace radcal::calib
