#include "radcal/calib/batch_calibration_options.hpp"

#include <Eigen/LU>
#include <cmath>
#include <string>

#include "radcal/core/result.hpp"
#include "radcal/geometry/rotation_matrix_check.hpp"

namespace radcal::calib {
namespace {

bool PositiveFinite(double x) {
  return std::isfinite(x) && x > 0.0;
}

bool NonNegativeFinite(double x) {
  return std::isfinite(x) && x >= 0.0;
}

}  // namespace

const char* ToString(RadarResidualKind kind) {
  switch (kind) {
    case RadarResidualKind::kEgoVelocity:
      return "ego_velocity";
    case RadarResidualKind::kDoppler:
      return "doppler";
  }
  return "doppler";
}

bool BatchCalibrationOptions::IsValid(std::string* error) const {
  if (knot_spacing.count() <= 0) return Fail(error, "knot_spacing must be > 0");
  if (!PositiveFinite(time_offset_window_s)) {
    return Fail(error, "time_offset_window_s must be finite and > 0");
  }
  if (!PositiveFinite(max_camera_gap_s)) {
    return Fail(error, "max_camera_gap_s must be finite and > 0");
  }
  std::string inner;
  if (!ego_velocity.IsValid(&inner)) return Fail(error, "ego_velocity." + inner);
  if (!PositiveFinite(ego_velocity_huber_sigmas)) {
    return Fail(error, "ego_velocity_huber_sigmas must be finite and > 0");
  }
  if (!PositiveFinite(doppler_cauchy_sigmas)) {
    return Fail(error, "doppler_cauchy_sigmas must be finite and > 0");
  }
  if (!NonNegativeFinite(camera_rotation_sigma_rad)) {
    return Fail(error, "camera_rotation_sigma_rad must be finite and >= 0 (0: estimated)");
  }
  if (!NonNegativeFinite(camera_position_sigma)) {
    return Fail(error, "camera_position_sigma must be finite and >= 0 (0: estimated)");
  }
  if (!PositiveFinite(camera_rotation_sigma_floor_rad)) {
    return Fail(error, "camera_rotation_sigma_floor_rad must be finite and > 0");
  }
  if (!PositiveFinite(camera_position_sigma_floor)) {
    return Fail(error, "camera_position_sigma_floor must be finite and > 0");
  }
  if (!PositiveFinite(camera_huber_sigmas)) {
    return Fail(error, "camera_huber_sigmas must be finite and > 0");
  }
  if (prior) {
    if (!PositiveFinite(prior->translation_sigma_m)) {
      return Fail(error, "prior.translation_sigma_m must be finite and > 0");
    }
    if (!PositiveFinite(prior->rotation_sigma_rad)) {
      return Fail(error, "prior.rotation_sigma_rad must be finite and > 0");
    }
    const Eigen::Matrix3d& R = prior->T_cr.R;
    if (!geometry::IsRotationMatrix(R) || !prior->T_cr.t.allFinite()) {
      return Fail(error, "prior.T_cr must be finite with a rotation matrix");
    }
    for (const std::optional<Eigen::Vector3d>& held :
         {prior->hold_rotation_about, prior->hold_translation_along}) {
      if (held && !(held->allFinite() && std::abs(held->norm() - 1.0) < 1e-6)) {
        return Fail(error, "prior: a held direction must be a finite unit vector");
      }
    }
  }
  if (max_iterations < 0) return Fail(error, "max_iterations must be >= 0");
  if (num_threads < 1) return Fail(error, "num_threads must be >= 1");
  if (!identifiability.IsValid(&inner)) return Fail(error, inner);
  return true;
}

}  // namespace radcal::calib
