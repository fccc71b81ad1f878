// DopplerResidual: the tightly coupled radar residual, every detection of one frame in one block.
//
// A static detection at unit direction u_i (in r) with Doppler d_i satisfies d_i = -u_i . v_r,
// so its whitened residual is r_i = (d_i + u_i . v_r(t + tau)) / sigma_d, and the frame costs
//   C = sum_i rho(r_i^2),   rho(x) = c^2 log(1 + x / c^2)     (Cauchy, c in sigmas),
// which down-weights detections that the static world does not explain (moving objects, multipath
// ghosts) per detection, not per frame.
//
// The directions are measured too, and their error biases least squares at speed (errors in
// variables): an angle error du adds du . v_r to the residual (radar/direction_noise.hpp), so
// E[e_i(v)^2] holds v^T Sigma_i v besides the error of v, a term that shrinks the fitted velocity
// along the noisy directions. On a car at 2-8 m/s with 1 deg of elevation noise that made the
// forward lever arm 1.6 of its stddev off on average. The cost is therefore the corrected least
// squares one, C - v^T S v + v0^T S v0 with S = sum_i w_i Sigma_i / sigma_d^2 (w_i the robust
// weight of detection i at the frame's own ego-velocity v0, the offset keeping the cost near its
// uncorrected value): its expectation is least at the true velocity. Dividing each residual by its
// spread at v instead (orthogonal distance) also removed the car's bias, but pulled every fit
// towards larger speeds, since a larger speed widens every spread (handheld scale RMSE 1.25 x its
// bound against 0.85).
//
// The robust loss lives inside the residual: each
// detection contributes the robustified residual f_i = sign(r_i) sqrt(rho(r_i^2)), f_i^2 =
// rho(r_i^2).
//
// One frame holds tens of detections, but they depend on the parameters only through v_r (3
// numbers). Handing Ceres all N rows would make each of them a dense row over every control point
// of the span: the normal equations would cost N times those of a 3-row residual. Instead the
// block returns 4 numbers. With M = diag(f_i'(r_i)) U / sigma_d (N x 3, U the stacked u_i^T: the
// Jacobian of f with respect to v_r) and an orthonormal basis Q of its range, M = Q R,
//   y = Q^T f (3 residuals),   z = |f - Q Q^T f| (1 residual),
// and the block reports the Jacobian of y with Q held fixed (Q^T M dv/dx = R dv/dx) and zero for
// z. Ceres uses a residual block only through its cost, J^T r and J^T J, and all three equal those
// of the N rows: y^T y + z^2 = f^T f for any orthonormal Q; J^T [y; z] = (dv/dx)^T M^T Q Q^T f =
// (dv/dx)^T M^T f (the exact gradient, as Q Q^T M = M); J^T J = (dv/dx)^T M^T M (dv/dx) (the
// N-row Gauss-Newton matrix). The reported Jacobian is not the derivative of y and z themselves
// (Q moves with the parameters); it does not need to be. The spline is evaluated once per frame,
// and Q is recomputed at every evaluation, from the current residuals, so the compression follows
// the robust weights. With the angle correction the same holds for the corrected cost: R^T R =
// M^T M - S, y = R^-T (M^T f - S v), z^2 = the corrected cost - y^T y.
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

#include "radcal/calib/residual_radar_span.hpp"
#include "radcal/core/radar_frame.hpp"
#include "radcal/core/time.hpp"
#include "radcal/radar/direction_noise.hpp"

namespace radcal::calib {

/// f(r) = sign(r) c sqrt(log(1 + r^2 / c^2)) and its derivative f'(r) (both finite at r = 0).
template <typename T>
T CauchyRobustResidual(const T& r, double c) {
  using std::log;
  using std::sqrt;
  const T x = r * r / (c * c);
  // sqrt(log(1 + x) / x) = 1 - x/4 + O(x^2): avoids 0/0 (and a NaN derivative) at r = 0.
  if (detail::ValueOf(x) < 1e-8) return r * (T(1.0) - T(0.25) * x);
  return r * sqrt(log(T(1.0) + x) / x);
}
inline double CauchyRobustDerivative(double r, double c) {
  const double x = r * r / (c * c);
  if (x < 1e-8) return 1.0 - 0.75 * x;
  // d/dr [r g(x)] with g = sqrt(log(1 + x) / x): g + 2 x g'(x), g' = (x / (1 + x) - L) / (2 x^2 g).
  const double L = std::log1p(x);
  const double g = std::sqrt(L / x);
  return g + (x / (1.0 + x) - L) / (x * g);
}

struct DopplerResidual {
  static constexpr int kNumResiduals = 4;

  /// Unit directions u_i in r and their Dopplers [m/s] (positive = range increasing).
  std::vector<Eigen::Vector3d> directions;
  std::vector<double> doppler_mps;
  double sigma_mps = 0.05;
  double cauchy_sigmas = 2.0;
  /// The angle-noise correction S and its offset v0^T S v0 (see the header); zero: least squares
  /// with exact directions. Set by CorrectForAngleNoise.
  Eigen::Matrix3d angle_correction = Eigen::Matrix3d::Zero();
  double angle_correction_offset = 0.0;

  std::size_t size() const { return directions.size(); }

  /// Corrects for the angle noise of `noise` (its Doppler sigma is not used; sigma_mps whitens) at
  /// the frame's ego-velocity v0: the directions for their noise's mean
  /// (radar::MeanCorrectedDirection), the cost for its spread (S, see the header). Nothing changes
  /// when S would take more than half of the frame's information in some direction: too few
  /// detections for that much angle noise.
  void CorrectForAngleNoise(const radar::DetectionNoise& noise, const Eigen::Vector3d& v0) {
    std::vector<Eigen::Vector3d> corrected(directions.size());
    Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
    Eigen::Matrix3d correction = Eigen::Matrix3d::Zero();
    const double inv_var = 1.0 / (sigma_mps * sigma_mps);
    for (std::size_t k = 0; k < size(); ++k) {
      const Eigen::Vector3d& u = corrected[k] = radar::MeanCorrectedDirection(directions[k], noise);
      const double r = (doppler_mps[k] + u.dot(v0)) / sigma_mps;
      const double derivative = CauchyRobustDerivative(r, cauchy_sigmas);
      information += derivative * derivative * inv_var * u * u.transpose();
      // The angle noise enters the gradient through psi(r) = f f' (the Cauchy influence), so its
      // expected share is psi'(r) Sigma_i v / sigma^2, psi' = (1 - x) / (1 + x)^2 with
      // x = r^2 / c^2; beyond the Cauchy scale (psi' < 0) a detection hardly moves the fit and
      // gets no correction.
      const double x = r * r / (cauchy_sigmas * cauchy_sigmas);
      const double w = std::max(0.0, (1.0 - x) / ((1.0 + x) * (1.0 + x))) * inv_var;
      correction += w * radar::DirectionCovariance(u, noise);
    }
    const Eigen::Matrix3d kept = information - 2.0 * correction;
    const double floor = 1e-12 * std::max(information.norm(), 1e-300);
    if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(kept).eigenvalues().minCoeff() < -floor) {
      return;
    }
    directions = std::move(corrected);
    angle_correction = correction;
    angle_correction_offset = v0.dot(correction * v0);
  }

  /// Raw residuals d_i + u_i . v_r [m/s].
  Eigen::VectorXd RawResiduals(const Eigen::Vector3d& v_r) const {
    Eigen::VectorXd e(static_cast<Eigen::Index>(size()));
    for (std::size_t i = 0; i < size(); ++i) {
      e[static_cast<Eigen::Index>(i)] = doppler_mps[i] + directions[i].dot(v_r);
    }
    return e;
  }

  template <typename T>
  bool operator()(const T* q_cr, const T* t_cr, const T* s, const CameraMotion<T>& motion,
                  T* residuals) const {
    const geometry::Vector3<T> v_r = PredictRadarVelocity(q_cr, t_cr, s, motion);
    Eigen::Vector3d v_value;
    for (int k = 0; k < 3; ++k) v_value[k] = detail::ValueOf(v_r[k]);
    // Everything per detection is plain double: f depends on the parameters only through v_r, so
    // the block's derivative is R dv_r/dx, applied once below. Only M^T M, M^T f and f^T f are
    // needed: with M^T M = V L V^T, R = L^1/2 V^T and Q = M V L^-1/2 (the thin QR up to a
    // rotation of its basis, which changes neither cost, gradient nor Gauss-Newton matrix),
    // y = L^-1/2 V^T M^T f and z^2 = f^T f - y^T y. Directions the frame does not see (L = 0, a
    // radar without elevation) get no residual.
    Eigen::Matrix3d MtM = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Mtf = Eigen::Vector3d::Zero();
    double ftf = 0.0;
    const double inv_sigma = 1.0 / sigma_mps;
    for (std::size_t k = 0; k < size(); ++k) {
      const double r = (doppler_mps[k] + directions[k].dot(v_value)) * inv_sigma;
      const double f = CauchyRobustResidual(r, cauchy_sigmas);
      const Eigen::Vector3d m =
          (CauchyRobustDerivative(r, cauchy_sigmas) * inv_sigma) * directions[k];
      MtM += m * m.transpose();
      Mtf += f * m;
      ftf += f * f;
    }
    // The corrected cost, its half gradient and its Gauss-Newton matrix (see the header).
    const double cost = ftf - v_value.dot(angle_correction * v_value) + angle_correction_offset;
    const Eigen::Vector3d gradient = Mtf - angle_correction * v_value;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(MtM - angle_correction);
    const double floor = 1e-12 * std::max(eig.eigenvalues().maxCoeff(), 1e-300);
    Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
    Eigen::Vector3d y = Eigen::Vector3d::Zero();
    for (int j = 0; j < 3; ++j) {
      const double lambda = eig.eigenvalues()[j];
      if (!(lambda > floor)) continue;
      const Eigen::Vector3d v = eig.eigenvectors().col(j);
      R.row(j) = std::sqrt(lambda) * v.transpose();
      y[j] = v.dot(gradient) / std::sqrt(lambda);
    }
    for (int j = 0; j < 3; ++j) {
      T value(y[j]);
      for (int k = 0; k < 3; ++k) value += R(j, k) * (v_r[k] - T(v_value[k]));
      residuals[j] = value;
    }
    residuals[3] = T(std::sqrt(std::max(cost - y.squaredNorm(), 0.0)));
    return true;
  }

  /// The span adapter for one frame; asserts at least 4 detections (3 would leave z = 0).
  static ceres::CostFunction* Create(DopplerResidual model, Timestamp stamp,
                                     const spline::CeresSplineHelper<4>& span) {
    assert(model.size() >= 4 && model.directions.size() == model.doppler_mps.size());
    return new RadarSpanCostFunction<DopplerResidual>(std::move(model), stamp, span);
  }
};

}  // namespace radcal::calib
