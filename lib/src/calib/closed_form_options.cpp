#include "radcal/calib/closed_form_options.hpp"

#include <cmath>
#include <sstream>

#include "radcal/core/result.hpp"

namespace radcal::calib {

bool ClosedFormOptions::IsValid(std::string* error) const {
  if (!(std::isfinite(time_offset_window_s) && time_offset_window_s >= 0.0)) {
    return Fail(error, "closed_form.time_offset_window_s must be finite and >= 0");
  }
  if (time_offset_grid_step.count() <= 0) {
    return Fail(error, "closed_form.time_offset_grid_step must be positive");
  }
  if (time_offset_tolerance.count() <= 0) {
    return Fail(error, "closed_form.time_offset_tolerance must be positive");
  }
  if (!(velocity_sigma_floor_mps > 0.0 && std::isfinite(velocity_sigma_floor_mps))) {
    return Fail(error, "closed_form.velocity_sigma_floor_mps must be finite and positive");
  }
  if (!(huber_threshold > 0.0 && std::isfinite(huber_threshold))) {
    return Fail(error, "closed_form.huber_threshold must be finite and positive");
  }
  if (!(outlier_chi2 > 0.0 && std::isfinite(outlier_chi2))) {
    return Fail(error, "closed_form.outlier_chi2 must be finite and positive");
  }
  if (linear_iterations < 1) return Fail(error, "closed_form.linear_iterations must be >= 1");
  if (refinement_iterations < 1)
    return Fail(error, "closed_form.refinement_iterations must be >= 1");
  if (min_frames < 12)
    return Fail(error, "closed_form.min_frames must be >= 12 (the linear unknowns)");
  for (const double sigma : {max_rotation_sigma_rad, max_translation_sigma_m,
                             max_relative_scale_sigma, max_time_offset_sigma_s}) {
    if (!(sigma > 0.0 && std::isfinite(sigma))) {
      return Fail(error, "closed_form.max_*_sigma thresholds must be finite and positive");
    }
  }
  return true;
}

std::string ClosedFormOptions::Describe() const {
  std::ostringstream out;
  out << "time_offset_window_s = " << time_offset_window_s << '\n'
      << "time_offset_grid_step_s = " << ToSeconds(time_offset_grid_step) << '\n'
      << "time_offset_tolerance_s = " << ToSeconds(time_offset_tolerance) << '\n'
      << "metric = " << (metric ? "true" : "false") << '\n'
      << "velocity_sigma_floor_mps = " << velocity_sigma_floor_mps << '\n'
      << "huber_threshold = " << huber_threshold << '\n'
      << "outlier_chi2 = " << outlier_chi2 << '\n'
      << "linear_iterations = " << linear_iterations << '\n'
      << "refinement_iterations = " << refinement_iterations << '\n'
      << "min_frames = " << min_frames << '\n'
      << "max_rotation_sigma_rad = " << max_rotation_sigma_rad << '\n'
      << "max_translation_sigma_m = " << max_translation_sigma_m << '\n'
      << "max_relative_scale_sigma = " << max_relative_scale_sigma << '\n'
      << "max_time_offset_sigma_s = " << max_time_offset_sigma_s << '\n';
  return out.str();
}

}  // namespace radcal::calib
