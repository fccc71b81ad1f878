// Manifolds that hold R_cr or t_cr fixed along one direction: the directions a window's motion
// cannot show, which only the extrinsic prior determines (ExtrinsicPrior::hold_*).
//
// Letting the solver move along such a direction fits it to noise: on a car that drives on a plane
// the spline through noisy poses wobbles about every axis, the rotation about the direction of
// travel follows that wobble up to 50 deg away from the truth, and the information at the solution
// claims a few degrees. Held, the direction keeps the prior's value and the prior's variance.
//
// Both tangents are the coordinates in an orthonormal basis B (3 x 2) of the plane orthogonal to
// the held unit vector a, so that the covariance of the free part maps back to the usual 3-vector
// coordinates by B (batch_calibrator.cpp):
//   rotation     q <- Exp(B d) q   (the left perturbation of RotationVectorQuaternionPlus)
//   translation  t <- t + B d
#pragma once

#include <ceres/autodiff_manifold.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "radcal/geometry/quaternion.hpp"

namespace radcal::calib {

/// An orthonormal basis of the plane orthogonal to the unit vector `axis`.
inline Eigen::Matrix<double, 3, 2> OrthogonalPlaneBasis(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d a = axis.normalized();
  // The coordinate axis least aligned with a keeps the cross product well conditioned.
  Eigen::Index least = 0;
  a.cwiseAbs().minCoeff(&least);
  const Eigen::Vector3d first = a.cross(Eigen::Vector3d::Unit(least)).normalized();
  Eigen::Matrix<double, 3, 2> basis;
  basis.col(0) = first;
  basis.col(1) = a.cross(first);
  return basis;
}

struct HeldAxisRotationPlus {
  Eigen::Matrix<double, 3, 2> basis;

  template <typename T>
  bool Plus(const T* x, const T* delta, T* x_plus_delta) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(x);
    const geometry::Vector3<T> d = basis.cast<T>() * Eigen::Matrix<T, 2, 1>(delta[0], delta[1]);
    Eigen::Map<Eigen::Quaternion<T>> out(x_plus_delta);
    out = (geometry::ExpQuaternion<T>(d) * q).normalized();
    return true;
  }
  template <typename T>
  bool Minus(const T* y, const T* x, T* y_minus_x) const {
    const Eigen::Map<const Eigen::Quaternion<T>> qy(y);
    const Eigen::Map<const Eigen::Quaternion<T>> qx(x);
    const geometry::Vector3<T> d = geometry::LogQuaternion<T>(qy * qx.conjugate());
    Eigen::Map<Eigen::Matrix<T, 2, 1>> out(y_minus_x);
    out = basis.transpose().cast<T>() * d;
    return true;
  }
};

struct HeldDirectionTranslationPlus {
  Eigen::Matrix<double, 3, 2> basis;

  template <typename T>
  bool Plus(const T* x, const T* delta, T* x_plus_delta) const {
    Eigen::Map<geometry::Vector3<T>> out(x_plus_delta);
    out = Eigen::Map<const geometry::Vector3<T>>(x) +
          basis.cast<T>() * Eigen::Matrix<T, 2, 1>(delta[0], delta[1]);
    return true;
  }
  template <typename T>
  bool Minus(const T* y, const T* x, T* y_minus_x) const {
    Eigen::Map<Eigen::Matrix<T, 2, 1>> out(y_minus_x);
    out = basis.transpose().cast<T>() *
          (Eigen::Map<const geometry::Vector3<T>>(y) - Eigen::Map<const geometry::Vector3<T>>(x));
    return true;
  }
};

using HeldAxisRotationManifold = ceres::AutoDiffManifold<HeldAxisRotationPlus, 4, 2>;
using HeldDirectionTranslationManifold =
    ceres::AutoDiffManifold<HeldDirectionTranslationPlus, 3, 2>;

}  // namespace radcal::calib
