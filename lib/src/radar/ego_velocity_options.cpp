#include "radcal/radar/ego_velocity_options.hpp"

#include <cmath>
#include <sstream>

#include "radcal/core/result.hpp"

namespace radcal::radar {
namespace {

bool FiniteNonNegative(double value) {
  return std::isfinite(value) && value >= 0.0;
}

}  // namespace

bool EgoVelocityOptions::IsValid(std::string* error) const {
  const double pi = std::numbers::pi;
  if (!(FiniteNonNegative(min_range_m) && max_range_m > min_range_m &&
        std::isfinite(max_range_m))) {
    return Fail(error, "ego_velocity range gate must satisfy 0 <= min_range_m < max_range_m");
  }
  if (!(min_azimuth_rad >= -pi && max_azimuth_rad <= pi && min_azimuth_rad < max_azimuth_rad)) {
    return Fail(error,
                "ego_velocity azimuth gate must satisfy -pi <= min_azimuth_rad < max_azimuth_rad "
                "<= pi");
  }
  if (!(min_elevation_rad >= -0.5 * pi && max_elevation_rad <= 0.5 * pi &&
        min_elevation_rad < max_elevation_rad)) {
    return Fail(error,
                "ego_velocity elevation gate must satisfy -pi/2 <= min_elevation_rad < "
                "max_elevation_rad <= pi/2");
  }
  if (!std::isfinite(min_snr_db)) return Fail(error, "ego_velocity.min_snr_db must be finite");
  if (!(doppler_sigma_mps > 0.0 && std::isfinite(doppler_sigma_mps))) {
    return Fail(error, "ego_velocity.doppler_sigma_mps must be finite and > 0");
  }
  if (!(FiniteNonNegative(azimuth_sigma_rad) && FiniteNonNegative(elevation_sigma_rad))) {
    return Fail(error, "ego_velocity angle sigmas must be finite and >= 0");
  }
  if (!(inlier_threshold_sigmas > 0.0 && std::isfinite(inlier_threshold_sigmas))) {
    return Fail(error, "ego_velocity.inlier_threshold_sigmas must be finite and > 0");
  }
  if (!FiniteNonNegative(zero_velocity_threshold_mps)) {
    return Fail(error, "ego_velocity.zero_velocity_threshold_mps must be finite and >= 0");
  }
  if (!(zero_velocity_min_sigma_mps > 0.0 && std::isfinite(zero_velocity_min_sigma_mps))) {
    return Fail(error, "ego_velocity.zero_velocity_min_sigma_mps must be finite and > 0");
  }
  if (!(ransac_success_probability > 0.0 && ransac_success_probability < 1.0)) {
    return Fail(error, "ego_velocity.ransac_success_probability must be in (0, 1)");
  }
  if (!(ransac_min_iterations >= 1 && ransac_max_iterations >= ransac_min_iterations &&
        ransac_max_iterations <= 100000)) {
    return Fail(error,
                "ego_velocity RANSAC iterations must satisfy 1 <= ransac_min_iterations <= "
                "ransac_max_iterations <= 100000");
  }
  if (!(refinement_iterations >= 1 && refinement_iterations <= 100)) {
    return Fail(error, "ego_velocity.refinement_iterations must be in [1, 100]");
  }
  if (!(odr_max_iterations >= 1 && odr_max_iterations <= 100)) {
    return Fail(error, "ego_velocity.odr_max_iterations must be in [1, 100]");
  }
  // N - d >= 1 residual degree of freedom even in 3-D, or sigma^2 = e^T e / (N - d) is undefined.
  if (min_inliers < 4) return Fail(error, "ego_velocity.min_inliers must be >= 4");
  if (!(min_inlier_ratio >= 0.0 && min_inlier_ratio <= 1.0)) {
    return Fail(error, "ego_velocity.min_inlier_ratio must be in [0, 1]");
  }
  if (!(min_direction_spread > 0.0 && min_direction_spread < 1.0)) {
    return Fail(error, "ego_velocity.min_direction_spread must be in (0, 1)");
  }
  if (!FiniteNonNegative(doppler_ambiguity_mps)) {
    return Fail(error,
                "ego_velocity.doppler_ambiguity_mps must be finite and >= 0 (0 disables "
                "unwrapping)");
  }
  if (!(max_unwrap_folds >= 1 && max_unwrap_folds <= 3)) {
    return Fail(error, "ego_velocity.max_unwrap_folds must be in [1, 3]");
  }
  if (prior_max_age.count() < 0) {
    return Fail(error, "ego_velocity.prior_max_age must be >= 0");
  }
  return true;
}

std::string EgoVelocityOptions::Describe() const {
  std::ostringstream out;
  out << "min_range_m = " << min_range_m << "\n"
      << "max_range_m = " << max_range_m << "\n"
      << "min_azimuth_rad = " << min_azimuth_rad << "\n"
      << "max_azimuth_rad = " << max_azimuth_rad << "\n"
      << "min_elevation_rad = " << min_elevation_rad << "\n"
      << "max_elevation_rad = " << max_elevation_rad << "\n"
      << "min_snr_db = " << min_snr_db << "\n"
      << "model = " << ToString(model) << "\n"
      << "fit = " << ToString(fit) << "\n"
      << "doppler_sigma_mps = " << doppler_sigma_mps << "\n"
      << "azimuth_sigma_rad = " << azimuth_sigma_rad << "\n"
      << "elevation_sigma_rad = " << elevation_sigma_rad << "\n"
      << "inlier_threshold_sigmas = " << inlier_threshold_sigmas << "\n"
      << "zero_velocity_threshold_mps = " << zero_velocity_threshold_mps << "\n"
      << "zero_velocity_min_sigma_mps = " << zero_velocity_min_sigma_mps << "\n"
      << "ransac_success_probability = " << ransac_success_probability << "\n"
      << "ransac_min_iterations = " << ransac_min_iterations << "\n"
      << "ransac_max_iterations = " << ransac_max_iterations << "\n"
      << "ransac_seed = " << ransac_seed << "\n"
      << "refinement_iterations = " << refinement_iterations << "\n"
      << "odr_max_iterations = " << odr_max_iterations << "\n"
      << "min_inliers = " << min_inliers << "\n"
      << "min_inlier_ratio = " << min_inlier_ratio << "\n"
      << "min_direction_spread = " << min_direction_spread << "\n"
      << "doppler_ambiguity_mps = " << doppler_ambiguity_mps << "\n"
      << "max_unwrap_folds = " << max_unwrap_folds << "\n"
      << "prior_max_age_s = " << ToSeconds(prior_max_age) << "\n";
  return out.str();
}

const char* ToString(EgoVelocityModel model) {
  switch (model) {
    case EgoVelocityModel::kAuto:
      return "auto";
    case EgoVelocityModel::kSpatial:
      return "spatial";
    case EgoVelocityModel::kPlanar:
      return "planar";
  }
  return "unknown";
}

const char* ToString(EgoVelocityFit fit) {
  switch (fit) {
    case EgoVelocityFit::kLeastSquares:
      return "least_squares";
    case EgoVelocityFit::kOrthogonalDistance:
      return "orthogonal_distance";
  }
  return "unknown";
}

}  // namespace radcal::radar
