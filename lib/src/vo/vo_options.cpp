#include "radcal/vo/vo_options.hpp"

#include <cmath>
#include <string>

#include "radcal/core/result.hpp"

namespace radcal::vo {
namespace {

bool Positive(double value) {
  return std::isfinite(value) && value > 0.0;
}

}  // namespace

bool VoOptions::IsValid(std::string* error) const {
  if (grid_cols < 1 || grid_rows < 1)
    return Fail(error, "vo: grid_cols and grid_rows must be >= 1");
  if (!(corner_quality >= 0.0 && corner_quality < 1.0)) {
    return Fail(error, "vo: corner_quality must be in [0, 1)");
  }
  if (!(std::isfinite(min_corner_response) && min_corner_response >= 0.0)) {
    return Fail(error, "vo: min_corner_response must be finite and >= 0");
  }
  if (!(std::isfinite(corner_min_distance_px) && corner_min_distance_px >= 0.0)) {
    return Fail(error, "vo: corner_min_distance_px must be finite and >= 0");
  }
  if (klt_window_px < 5 || klt_window_px % 2 == 0) {
    return Fail(error, "vo: klt_window_px must be odd and >= 5");
  }
  if (klt_pyramid_levels < 0 || klt_max_iterations < 1) {
    return Fail(error, "vo: klt_pyramid_levels must be >= 0 and klt_max_iterations >= 1");
  }
  if (!Positive(forward_backward_max_px)) {
    return Fail(error, "vo: forward_backward_max_px must be > 0");
  }
  if (!Positive(init_min_displacement_px)) {
    return Fail(error, "vo: init_min_displacement_px must be > 0");
  }
  if (init_min_tracks < 8) return Fail(error, "vo: init_min_tracks must be >= 8");
  if (!Positive(essential_threshold_px)) {
    return Fail(error, "vo: essential_threshold_px must be > 0");
  }
  if (!(essential_confidence > 0.0 && essential_confidence < 1.0)) {
    return Fail(error, "vo: essential_confidence must be in (0, 1)");
  }
  if (init_min_points < 5) return Fail(error, "vo: init_min_points must be >= 5");
  if (!Positive(init_min_parallax_deg)) return Fail(error, "vo: init_min_parallax_deg must be > 0");
  if (min_tracked_points < 4) return Fail(error, "vo: min_tracked_points must be >= 4");
  if (!Positive(pnp_threshold_px)) return Fail(error, "vo: pnp_threshold_px must be > 0");
  if (pnp_ransac_iterations < 1) return Fail(error, "vo: pnp_ransac_iterations must be >= 1");
  if (min_pnp_inliers < 4) return Fail(error, "vo: min_pnp_inliers must be >= 4");
  if (!Positive(keyframe_min_displacement_px)) {
    return Fail(error, "vo: keyframe_min_displacement_px must be > 0");
  }
  if (!(keyframe_min_tracked_fraction >= 0.0 && keyframe_min_tracked_fraction <= 1.0)) {
    return Fail(error, "vo: keyframe_min_tracked_fraction must be in [0, 1]");
  }
  if (keyframe_max_interval_frames < 1) {
    return Fail(error, "vo: keyframe_max_interval_frames must be >= 1");
  }
  if (!(std::isfinite(triangulation_min_parallax_deg) && triangulation_min_parallax_deg >= 0.0)) {
    return Fail(error, "vo: triangulation_min_parallax_deg must be finite and >= 0");
  }
  if (!Positive(triangulation_max_error_px)) {
    return Fail(error, "vo: triangulation_max_error_px must be > 0");
  }
  if (window_keyframes < 3) return Fail(error, "vo: window_keyframes must be >= 3");
  if (ba_max_iterations < 1) return Fail(error, "vo: ba_max_iterations must be >= 1");
  if (!Positive(ba_huber_px) || !Positive(ba_outlier_px)) {
    return Fail(error, "vo: ba_huber_px and ba_outlier_px must be > 0");
  }
  return true;
}

}  // namespace radcal::vo
