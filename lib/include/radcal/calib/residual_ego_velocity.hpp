// EgoVelocityResidual: the thesis' radar residual (eq. 5.31), one per radar frame.
//
//   e = L^-1 (v_r,pred(t + tau) - v_r,meas),     Sigma_v = L L^T,
// where v_r,meas and Sigma_v are the frame's ego-velocity estimate and covariance (thesis eq.
// 5.5-5.7 with the inverse restored, docs/conventions.md) and v_r,pred = R_cr^T (s v_c + omega_c x
// t_cr) is what the camera spline predicts at camera time t + tau (residual_radar_span.hpp).
// Whitening by the frame's own covariance weights every frame by what its detections actually
// determined: a frame with few or badly spread points counts less. A planar estimate (no vz)
// whitens x and y only; its third residual is zero.
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "radcal/calib/residual_radar_span.hpp"
#include "radcal/core/time.hpp"
#include "radcal/radar/ego_velocity_result.hpp"

namespace radcal::calib {

struct EgoVelocityResidual {
  static constexpr int kNumResiduals = 3;

  Eigen::Vector3d v_r_mps;
  /// L^-1 of the covariance (rows: whitened components).
  Eigen::Matrix3d sqrt_information;

  template <typename T>
  bool operator()(const T* q_cr, const T* t_cr, const T* s, const CameraMotion<T>& motion,
                  T* residuals) const {
    const geometry::Vector3<T> v_pred = PredictRadarVelocity(q_cr, t_cr, s, motion);
    const geometry::Vector3<T> e = sqrt_information * (v_pred - v_r_mps.cast<T>());
    for (int i = 0; i < 3; ++i) residuals[i] = e[i];
    return true;
  }

  /// The whitening of an estimate; false if its covariance is not positive definite.
  static bool SqrtInformation(const radar::EgoVelocityResult& estimate, Eigen::Matrix3d* out) {
    const int d = estimate.planar ? 2 : 3;
    const Eigen::MatrixXd cov = estimate.covariance_v_r.topLeftCorner(d, d);
    const Eigen::LLT<Eigen::MatrixXd> llt(cov);
    if (llt.info() != Eigen::Success || !cov.allFinite()) return false;
    out->setZero();
    out->topLeftCorner(d, d) =
        llt.matrixL().solve(Eigen::MatrixXd::Identity(d, d));  // L^-1: e^T e = x^T Sigma^-1 x
    return out->allFinite();
  }

  /// The span adapter for a frame stamped `stamp`; nullptr if the covariance is unusable.
  static ceres::CostFunction* Create(const radar::EgoVelocityResult& estimate, Timestamp stamp,
                                     const spline::CeresSplineHelper<4>& span) {
    EgoVelocityResidual model;
    model.v_r_mps = estimate.v_r_mps;
    if (!SqrtInformation(estimate, &model.sqrt_information)) return nullptr;
    return new RadarSpanCostFunction<EgoVelocityResidual>(model, stamp, span);
  }
};

}  // namespace radcal::calib
