// Calibration reports built directly, as calib::Calibrate would return them for one window, and
// windows drawn from a Gaussian around a true mounting: the inputs of the online decisions
// without running a solver.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "radcal/calib/calibration_pipeline.hpp"
#include "radcal/core/time.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/online/calibration_estimate.hpp"

namespace radcal::online::testing {

inline constexpr double kDeg = std::numbers::pi / 180.0;

/// A mounting: R_cr, t_cr, tau.
struct Mounting {
  Eigen::Matrix3d R_cr = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_cr = Eigen::Vector3d::Zero();
  double tau_s = 0.0;
};

/// A radar looking forward, 10 cm beside and 5 cm below the camera, 12 ms late.
inline Mounting NominalMounting() {
  Mounting m;
  // radar x right, y boresight, z up -> camera x right, y down, z forward.
  m.R_cr << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  m.R_cr = geometry::ExpSO3<double>(Eigen::Vector3d(0.01, -0.02, 0.015)) * m.R_cr;
  m.t_cr = Eigen::Vector3d(0.10, 0.05, 0.02);
  m.tau_s = 0.012;
  return m;
}

/// `m` moved by `delta` in the tangent (R <- Exp(rot) R).
inline Mounting Moved(const Mounting& m, const Tangent& delta) {
  Mounting out = m;
  out.R_cr = geometry::ExpSO3<double>(Eigen::Vector3d(delta.head<3>())) * m.R_cr;
  out.t_cr += delta.segment<3>(3);
  out.tau_s += delta[6];
  return out;
}

/// Diagonal covariance with per-group standard deviations.
inline TangentMatrix DiagonalCovariance(double rotation_rad, double translation_m, double tau_s) {
  Tangent sigma;
  sigma << rotation_rad, rotation_rad, rotation_rad, translation_m, translation_m, translation_m,
      tau_s;
  return sigma.cwiseAbs2().asDiagonal();
}

/// A typical good window: 0.1 deg, 5 mm, 0.5 ms, with some correlation between rotation and
/// translation as a real window has.
inline TangentMatrix WindowCovariance() {
  TangentMatrix P = DiagonalCovariance(0.1 * kDeg, 0.005, 0.0005);
  const double c = 0.3 * (0.1 * kDeg) * 0.005;
  P(0, 4) = P(4, 0) = c;
  P(1, 3) = P(3, 1) = -c;
  return P;
}

/// An ok report of mounting `m` with covariance `P` (7 x 7), whitened radar RMS `rms` and, when
/// `scale_variance` > 0, an estimated scale.
inline calib::CalibrationReport MakeReport(const Mounting& m, const TangentMatrix& P,
                                           double rms = 1.0, double scale = 1.0,
                                           double scale_variance = 0.0) {
  calib::CalibrationReport report;
  calib::CalibrationResult& r = report.result;
  r.status = calib::CalibrationStatus::kOk;
  r.parameters.T_cr.R = m.R_cr;
  r.parameters.T_cr.t = m.t_cr;
  r.parameters.time_offset_s = m.tau_s;
  r.parameters.scale = scale;
  r.parameter_names = {"rot_x", "rot_y", "rot_z", "t_x", "t_y", "t_z", "tau"};
  if (scale_variance > 0.0) {
    r.parameter_names.push_back("scale");
    r.parameters.segment_scales = {{0, scale}};
    r.covariance = Eigen::MatrixXd::Zero(8, 8);
    r.covariance.topLeftCorner<7, 7>() = P;
    r.covariance(7, 7) = scale_variance;
  } else {
    r.covariance = P;
  }
  r.stddev = r.covariance.diagonal().cwiseSqrt();
  r.has_covariance = true;
  r.residuals.radar_whitened_rms = rms;
  r.identifiability.identifiable = true;
  report.static_scene_message = "12 of 4000 checked detections have no static world point, removed";
  return report;
}

/// `report` with `held` directions held at a prior: their covariance replaced by the prior's
/// variance and no correlation (as the batch reports them), the estimate moved along them to the
/// prior's (wrong) value by `offset` in the tangent.
inline calib::CalibrationReport WithHeld(calib::CalibrationReport report,
                                         const std::vector<calib::HeldDirection>& held,
                                         double prior_sigma_rotation_rad,
                                         double prior_sigma_translation_m, double offset) {
  calib::CalibrationResult& r = report.result;
  Eigen::MatrixXd P = r.covariance;
  for (const calib::HeldDirection& h : held) {
    const bool rotation = h.kind == calib::HeldDirection::Kind::kRotation;
    Eigen::VectorXd a = Eigen::VectorXd::Zero(P.rows());
    a.segment<3>(rotation ? 0 : 3) = h.direction_c.normalized();
    const Eigen::MatrixXd projector =
        Eigen::MatrixXd::Identity(P.rows(), P.rows()) - a * a.transpose();
    const double sigma = rotation ? prior_sigma_rotation_rad : prior_sigma_translation_m;
    P = projector * P * projector + sigma * sigma * a * a.transpose();
    if (rotation) {
      r.parameters.T_cr.R =
          geometry::ExpSO3<double>(Eigen::Vector3d(offset * h.direction_c.normalized())) *
          r.parameters.T_cr.R;
      r.held_at_prior.push_back("rotation about camera (...)");
    } else {
      r.parameters.T_cr.t += offset * h.direction_c.normalized();
      r.held_at_prior.push_back("translation along camera (...)");
    }
  }
  r.covariance = P;
  r.stddev = P.diagonal().cwiseSqrt();
  r.held_directions = held;
  return report;
}

/// Draws window estimates of a mounting with covariance P.
class WindowSampler {
 public:
  WindowSampler(const TangentMatrix& P, std::uint64_t seed) : L_(P.llt().matrixL()), rng_(seed) {}

  /// `truth` moved by a draw from N(0, P).
  Mounting Draw(const Mounting& truth) {
    Tangent z;
    for (int i = 0; i < kTangentSize; ++i) z[i] = normal_(rng_);
    return Moved(truth, L_ * z);
  }

 private:
  TangentMatrix L_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

/// Window i of 60 s windows back to back: [60 i, 60 (i + 1)] s.
inline Timestamp WindowBegin(int i) {
  return Timestamp(std::int64_t{60'000'000'000} * i);
}
inline Timestamp WindowEnd(int i) {
  return Timestamp(std::int64_t{60'000'000'000} * (i + 1));
}

/// The estimate of window i of `report`.
inline CalibrationEstimate EstimateOf(const calib::CalibrationReport& report, int i) {
  return EstimateFromReport(report, WindowBegin(i), WindowEnd(i)).value();
}

}  // namespace radcal::online::testing
