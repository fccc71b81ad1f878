// CameraRotationResidual, CameraPositionResidual: the camera spline follows the camera's poses
// (thesis eq. 5.21-5.22, written for a spline of T_wc itself).
//
// A pose T_wc,meas stamped t (camera clock) lies on segment s of the spline at normalised time u;
// the four control points s .. s + 3 shape it:
//   rotation  Log(R_meas^T R_wc(t)) / sigma_r    (3 residuals, body-frame error [rad / rad])
//   position  (p_wc(t) - p_meas) / sigma_p       (3 residuals, camera units / camera units)
// The extrinsic does not appear: the camera poses alone determine the camera trajectory, and the
// radar residuals see the extrinsic through it. Robust (Huber) losses are attached by the caller.
// SplineAccelerationPrior weakly pulls the angular and linear acceleration at the middle of a
// segment towards zero; it is used only on segments that hold fewer than two poses (gaps), where
// some control points would otherwise be undetermined.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/spline/ceres_spline_helper.hpp"

namespace radcal::calib {

using CameraSplineHelper = spline::CeresSplineHelper<4>;

struct CameraRotationResidual {
  Eigen::Matrix3d R_wc_meas;
  double u = 0.0;
  double inv_dt_s = 0.0;
  double inv_sigma = 1.0;

  /// q0..q3: the segment's rotation control points (Eigen quaternions).
  template <typename T>
  bool operator()(const T* q0, const T* q1, const T* q2, const T* q3, T* residuals) const {
    const T* knots[4] = {q0, q1, q2, q3};
    spline::So3Kinematics<T> kin;
    CameraSplineHelper::EvaluateSo3Segment<0, T>(knots, T(u), inv_dt_s, true, &kin);
    const geometry::Vector3<T> e =
        geometry::LogSO3<T>(R_wc_meas.cast<T>().transpose() * kin.R_wb) * T(inv_sigma);
    for (int i = 0; i < 3; ++i) residuals[i] = e[i];
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Matrix3d& R_wc_meas, double u, double inv_dt_s,
                                     double sigma_rad) {
    return new ceres::AutoDiffCostFunction<CameraRotationResidual, 3, 4, 4, 4, 4>(
        new CameraRotationResidual{R_wc_meas, u, inv_dt_s, 1.0 / sigma_rad});
  }
};

struct CameraPositionResidual {
  Eigen::Vector3d p_wc_meas;
  double u = 0.0;
  double inv_dt_s = 0.0;
  double inv_sigma = 1.0;

  /// p0..p3: the segment's position control points (camera units).
  template <typename T>
  bool operator()(const T* p0, const T* p1, const T* p2, const T* p3, T* residuals) const {
    const T* knots[4] = {p0, p1, p2, p3};
    geometry::Vector3<T> p;
    CameraSplineHelper::EvaluateVectorSegment<0, 3, T>(knots, T(u), inv_dt_s, &p);
    const geometry::Vector3<T> e = (p - p_wc_meas.cast<T>()) * T(inv_sigma);
    for (int i = 0; i < 3; ++i) residuals[i] = e[i];
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& p_wc_meas, double u, double inv_dt_s,
                                     double sigma) {
    return new ceres::AutoDiffCostFunction<CameraPositionResidual, 3, 3, 3, 3, 3>(
        new CameraPositionResidual{p_wc_meas, u, inv_dt_s, 1.0 / sigma});
  }
};

/// A pose that carries its own covariance (StampedPose::covariance: fiducial PnP, visual
/// odometry) is compared as a whole, because PnP errors of rotation and position are strongly
/// correlated (a tilt of the board looks like a shift):
///   r = L^T [Log(R_wc(t) R_meas^T); p_wc(t) - p_meas],   L L^T = covariance^-1,
/// the rotation error taken as a left perturbation in the world frame, as the covariance is.
struct CameraPoseResidual {
  Eigen::Matrix3d R_wc_meas;
  Eigen::Vector3d p_wc_meas;
  double u = 0.0;
  double inv_dt_s = 0.0;
  Eigen::Matrix<double, 6, 6> sqrt_information;  // L^T

  /// q0..q3, p0..p3: the segment's rotation and position control points.
  template <typename T>
  bool operator()(const T* q0, const T* q1, const T* q2, const T* q3, const T* p0, const T* p1,
                  const T* p2, const T* p3, T* residuals) const {
    const T* q[4] = {q0, q1, q2, q3};
    const T* p[4] = {p0, p1, p2, p3};
    spline::So3Kinematics<T> kin;
    CameraSplineHelper::EvaluateSo3Segment<0, T>(q, T(u), inv_dt_s, true, &kin);
    geometry::Vector3<T> position;
    CameraSplineHelper::EvaluateVectorSegment<0, 3, T>(p, T(u), inv_dt_s, &position);
    Eigen::Matrix<T, 6, 1> e;
    e.template head<3>() = geometry::LogSO3<T>(kin.R_wb * R_wc_meas.cast<T>().transpose());
    e.template tail<3>() = position - p_wc_meas.cast<T>();
    const Eigen::Matrix<T, 6, 1> r = sqrt_information.cast<T>() * e;
    for (int i = 0; i < 6; ++i) residuals[i] = r[i];
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Matrix3d& R_wc_meas,
                                     const Eigen::Vector3d& p_wc_meas, double u, double inv_dt_s,
                                     const Eigen::Matrix<double, 6, 6>& sqrt_information) {
    return new ceres::AutoDiffCostFunction<CameraPoseResidual, 6, 4, 4, 4, 4, 3, 3, 3, 3>(
        new CameraPoseResidual{R_wc_meas, p_wc_meas, u, inv_dt_s, sqrt_information});
  }
};

struct SplineAccelerationPrior {
  double inv_dt_s = 0.0;
  double inv_sigma_angular = 1.0;  // 1 / (rad/s^2)
  double inv_sigma_linear = 1.0;   // 1 / (camera units/s^2)

  /// The segment's 4 rotation then 4 position control points.
  template <typename T>
  bool operator()(const T* q0, const T* q1, const T* q2, const T* q3, const T* p0, const T* p1,
                  const T* p2, const T* p3, T* residuals) const {
    const T* q[4] = {q0, q1, q2, q3};
    const T* p[4] = {p0, p1, p2, p3};
    spline::So3Kinematics<T> kin;
    CameraSplineHelper::EvaluateSo3Segment<2, T>(q, T(0.5), inv_dt_s, false, &kin);
    geometry::Vector3<T> a;
    CameraSplineHelper::EvaluateVectorSegment<2, 3, T>(p, T(0.5), inv_dt_s, &a);
    for (int i = 0; i < 3; ++i) {
      residuals[i] = kin.alpha_b[i] * T(inv_sigma_angular);
      residuals[3 + i] = a[i] * T(inv_sigma_linear);
    }
    return true;
  }

  static ceres::CostFunction* Create(double inv_dt_s, double sigma_angular_radps2,
                                     double sigma_linear) {
    return new ceres::AutoDiffCostFunction<SplineAccelerationPrior, 6, 4, 4, 4, 4, 3, 3, 3, 3>(
        new SplineAccelerationPrior{inv_dt_s, 1.0 / sigma_angular_radps2, 1.0 / sigma_linear});
  }
};

}  // namespace radcal::calib
