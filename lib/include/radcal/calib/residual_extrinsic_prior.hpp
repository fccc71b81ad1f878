// ExtrinsicPriorResidual: the Gaussian extrinsic prior of thesis eq. 5.59.
//
//   e = Log(T_cr^-1 T_cr,prior) = [rho; phi] (SE(3) logarithm, translation part first),
//   residual = [rho / sigma_t; phi / sigma_theta]      (6 residuals)
// A hand-measured mount (the thesis uses sigma_t = 0.1 m per axis and sigma_theta = 30 deg) keeps
// directions that the motion does not excite (the vertical lever arm of a car) at the prior, and
// lets the data decide everything else.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/se3.hpp"

namespace radcal::calib {

struct ExtrinsicPriorResidual {
  geometry::SE3<double> T_cr_prior;
  double inv_sigma_t = 1.0;
  double inv_sigma_theta = 1.0;

  /// q_cr: Eigen quaternion [x y z w]; t_cr [m].
  template <typename T>
  bool operator()(const T* q_cr, const T* t_cr, T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(q_cr);
    const geometry::Matrix3<T> R_cr = geometry::RotationMatrixFromQuaternion<T>(q);
    const Eigen::Map<const geometry::Vector3<T>> t(t_cr);
    geometry::SE3<T> error;  // T_cr^-1 T_cr,prior
    error.R = R_cr.transpose() * T_cr_prior.R.cast<T>();
    error.t = R_cr.transpose() * (T_cr_prior.t.cast<T>() - t);
    const geometry::Vector6<T> xi = geometry::LogSE3<T>(error);
    for (int i = 0; i < 3; ++i) {
      residuals[i] = xi[i] * T(inv_sigma_t);
      residuals[3 + i] = xi[3 + i] * T(inv_sigma_theta);
    }
    return true;
  }

  static ceres::CostFunction* Create(const geometry::SE3<double>& T_cr_prior, double sigma_t_m,
                                     double sigma_theta_rad) {
    return new ceres::AutoDiffCostFunction<ExtrinsicPriorResidual, 6, 4, 3>(
        new ExtrinsicPriorResidual{T_cr_prior, 1.0 / sigma_t_m, 1.0 / sigma_theta_rad});
  }
};

}  // namespace radcal::calib
