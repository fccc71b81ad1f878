// RadarSpanCostFunction: a radar residual evaluated on the camera spline at t + tau, where tau is
// an unknown that may move the evaluation across segments.
//
// A radar frame stamped t (radar clock) is compared with the camera trajectory at camera time
// t + tau. Because tau is free within [-window, window], the residual block is given the span of
// control points that covers t +- window (all segments that t + tau can reach), and at each
// evaluation CeresSplineHelper locates the segment of t + tau. Only the K = 4 control points of
// that segment influence the value; their Jacobians are computed by forward-mode automatic
// differentiation over just those 4 + 4 blocks and the calibration (a fixed Jet of 37
// derivatives: 4 x 4 quaternion, 4 x 3 position, q_cr 4, t_cr 3, tau 1, s 1), and the Jacobians
// of the other control points of the span are zero. The segment choice is piecewise constant in
// tau and the spline is C^2, so the residual is continuously differentiable in tau.
//
// Parameter blocks, n = span control points:
//   [0, n)        rotation control points q_wc,i  (Eigen quaternion, [x y z w])
//   [n, 2n)       position control points p_wc,i  (camera units)
//   2n            q_cr (Eigen quaternion, [x y z w]),  2n + 1: t_cr [m],
//   2n + 2        tau [s],  2n + 3: s.
// The Model is a small functor with
//   static constexpr int kNumResiduals;
//   template <typename T> bool operator()(const T* q_cr, const T* t_cr, const T* s,
//                                         const CameraMotion<T>& motion, T* residuals) const;
// It owns the measurement; the adapter owns the time layout.
#pragma once

#include <ceres/cost_function.h>
#include <ceres/jet.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cassert>
#include <cstring>
#include <utility>

#include "radcal/core/time.hpp"
#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/spline/ceres_spline_helper.hpp"

namespace radcal::calib {

/// The camera's motion at one instant, from the spline.
template <typename T>
struct CameraMotion {
  geometry::Matrix3<T> R_wc = geometry::Matrix3<T>::Identity();
  /// Body angular velocity of the camera, in c [rad/s].
  geometry::Vector3<T> omega_c = geometry::Vector3<T>::Zero();
  /// Velocity of the camera origin in the world, expressed in c [camera units / s].
  geometry::Vector3<T> v_c = geometry::Vector3<T>::Zero();
};

/// v_r = R_cr^T (s v_c + omega_c x t_cr): the radar's velocity w.r.t. the world, in r [m/s].
template <typename T>
geometry::Vector3<T> PredictRadarVelocity(const T* q_cr, const T* t_cr, const T* s,
                                          const CameraMotion<T>& motion) {
  const Eigen::Map<const Eigen::Quaternion<T>> q(q_cr);
  const geometry::Matrix3<T> R_cr = geometry::RotationMatrixFromQuaternion<T>(q);
  const Eigen::Map<const geometry::Vector3<T>> t(t_cr);
  return R_cr.transpose() * (s[0] * motion.v_c + motion.omega_c.cross(t));
}

namespace detail {
inline double ValueOf(double x) {
  return x;
}
template <int N>
double ValueOf(const ceres::Jet<double, N>& x) {
  return x.a;
}
}  // namespace detail

template <typename Model>
class RadarSpanCostFunction final : public ceres::CostFunction {
 public:
  static constexpr int kOrder = 4;
  static constexpr int kJetSize = kOrder * 4 + kOrder * 3 + 4 + 3 + 1 + 1;
  using Jet = ceres::Jet<double, kJetSize>;
  using Helper = spline::CeresSplineHelper<kOrder>;

  /// stamp: the radar stamp t; span: the control points covering t +- window.
  RadarSpanCostFunction(Model model, Timestamp stamp, const Helper& span)
      : model_(std::move(model)), stamp_(stamp), span_(span) {
    const int n = span_.num_knots();
    set_num_residuals(Model::kNumResiduals);
    for (int i = 0; i < n; ++i) mutable_parameter_block_sizes()->push_back(4);
    for (int i = 0; i < n; ++i) mutable_parameter_block_sizes()->push_back(3);
    for (int size : {4, 3, 1, 1}) mutable_parameter_block_sizes()->push_back(size);
  }

  const Model& model() const { return model_; }
  Timestamp stamp() const { return stamp_; }
  int num_knots() const { return span_.num_knots(); }

  /// The camera motion at t + tau for the current parameters (false outside the span).
  bool Motion(double const* const* parameters, CameraMotion<double>* motion) const {
    const int n = span_.num_knots();
    double u = 0.0;
    const int start = span_.Locate(stamp_, parameters[2 * n + 2][0], &u);
    if (start < 0) return false;
    EvaluateMotion<double>(parameters + start, parameters + n + start, u, motion);
    return true;
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int n = span_.num_knots();
    const double* q_cr = parameters[2 * n];
    const double* t_cr = parameters[2 * n + 1];
    const double* tau = parameters[2 * n + 2];
    const double* s = parameters[2 * n + 3];
    if (jacobians == nullptr) {
      CameraMotion<double> motion;
      if (!Motion(parameters, &motion)) return false;
      return model_(q_cr, t_cr, s, motion, residuals);
    }

    // Seed the derivatives of the supporting segment and the calibration.
    const Jet tau_jet(tau[0], kTauOffset);
    Jet u;
    const int start = span_.Locate(stamp_, tau_jet, &u);
    if (start < 0) return false;
    std::array<std::array<Jet, 4>, kOrder> rotation;
    std::array<std::array<Jet, 3>, kOrder> position;
    std::array<const Jet*, kOrder> rotation_ptr;
    std::array<const Jet*, kOrder> position_ptr;
    for (int j = 0; j < kOrder; ++j) {
      for (int k = 0; k < 4; ++k) rotation[j][k] = Jet(parameters[start + j][k], 4 * j + k);
      for (int k = 0; k < 3; ++k) {
        position[j][k] = Jet(parameters[n + start + j][k], kPositionOffset + 3 * j + k);
      }
      rotation_ptr[j] = rotation[j].data();
      position_ptr[j] = position[j].data();
    }
    std::array<Jet, 4> q_jet;
    std::array<Jet, 3> t_jet;
    for (int k = 0; k < 4; ++k) q_jet[k] = Jet(q_cr[k], kQcrOffset + k);
    for (int k = 0; k < 3; ++k) t_jet[k] = Jet(t_cr[k], kTcrOffset + k);
    const Jet s_jet(s[0], kScaleOffset);

    CameraMotion<Jet> motion;
    EvaluateMotion<Jet>(rotation_ptr.data(), position_ptr.data(), u, &motion);
    std::array<Jet, Model::kNumResiduals> r;
    if (!model_(q_jet.data(), t_jet.data(), &s_jet, motion, r.data())) return false;

    constexpr int m = Model::kNumResiduals;
    for (int i = 0; i < m; ++i) residuals[i] = r[i].a;
    auto fill = [&](int block, int size, int offset) {
      if (jacobians[block] == nullptr) return;
      for (int i = 0; i < m; ++i) {
        for (int k = 0; k < size; ++k) {
          jacobians[block][i * size + k] = offset < 0 ? 0.0 : r[i].v[offset + k];
        }
      }
    };
    for (int i = 0; i < n; ++i) {
      const bool active = i >= start && i < start + kOrder;
      fill(i, 4, active ? 4 * (i - start) : -1);
      fill(n + i, 3, active ? kPositionOffset + 3 * (i - start) : -1);
    }
    fill(2 * n, 4, kQcrOffset);
    fill(2 * n + 1, 3, kTcrOffset);
    fill(2 * n + 2, 1, kTauOffset);
    fill(2 * n + 3, 1, kScaleOffset);
    return true;
  }

 private:
  static constexpr int kPositionOffset = kOrder * 4;
  static constexpr int kQcrOffset = kPositionOffset + kOrder * 3;
  static constexpr int kTcrOffset = kQcrOffset + 4;
  static constexpr int kTauOffset = kTcrOffset + 3;
  static constexpr int kScaleOffset = kTauOffset + 1;

  template <typename T>
  void EvaluateMotion(T const* const* rotation, T const* const* position, const T& u,
                      CameraMotion<T>* motion) const {
    const double inv_dt = span_.grid().inv_dt_s();
    spline::So3Kinematics<T> kin;
    Helper::template EvaluateSo3Segment<1, T>(rotation, u, inv_dt, true, &kin);
    geometry::Vector3<T> v_w;
    Helper::template EvaluateVectorSegment<1, 3, T>(position, u, inv_dt, &v_w);
    motion->R_wc = kin.R_wb;
    motion->omega_c = kin.omega_b;
    motion->v_c = kin.R_wb.transpose() * v_w;
  }

  Model model_;
  Timestamp stamp_;
  Helper span_;
};

}  // namespace radcal::calib
