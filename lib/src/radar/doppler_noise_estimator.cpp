#include "radcal/radar/doppler_noise_estimator.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "radcal/radar/ego_velocity_estimator.hpp"

namespace radcal::radar {
namespace {

// 1 / Phi^-1(3/4): the MAD of a Gaussian times this is its sigma.
constexpr double kMadToSigma = 1.482602218505602;
constexpr double kConvergedRelativeChange = 0.02;

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

// Residuals u . v + doppler of the frame's inliers, appended to *residuals. Each is scaled by
// sqrt(N / (N - d)): a fit's residuals are smaller than the noise by that factor on average.
void AppendInlierResiduals(const RadarFrame& frame, const EgoVelocityResult& fit,
                           double doppler_ambiguity_mps, std::vector<double>* residuals) {
  const int d = fit.planar ? 2 : 3;
  if (fit.inlier_count <= static_cast<std::size_t>(d)) return;
  const double n = static_cast<double>(fit.inlier_count);
  const double dof_correction = std::sqrt(n / (n - d));
  for (std::size_t k = 0; k < frame.points.size() && k < fit.inlier_mask.size(); ++k) {
    if (!fit.inlier_mask[k]) continue;
    const RadarPoint& p = frame.points[k];
    Eigen::Vector3d u(static_cast<double>(p.x_m), static_cast<double>(p.y_m),
                      fit.planar ? 0.0 : static_cast<double>(p.z_m));
    const double norm = u.norm();
    if (!(norm > 0.0)) continue;
    u /= norm;
    double residual = u.dot(fit.v_r_mps) + static_cast<double>(p.doppler_mps);
    if (doppler_ambiguity_mps > 0.0) {
      const double period = 2.0 * doppler_ambiguity_mps;
      residual -= period * std::round(residual / period);
    }
    residuals->push_back(dof_correction * std::abs(residual));
  }
}

}  // namespace

bool DopplerNoiseOptions::IsValid(std::string* error) const {
  if (!(start_sigma_mps > 0.0) || !std::isfinite(start_sigma_mps)) {
    return Fail(error, "doppler_noise.start_sigma_mps must be finite and > 0");
  }
  if (max_frames < 1) return Fail(error, "doppler_noise.max_frames must be >= 1");
  if (min_residuals < 10) return Fail(error, "doppler_noise.min_residuals must be >= 10");
  if (max_iterations < 1) return Fail(error, "doppler_noise.max_iterations must be >= 1");
  return true;
}

Result<DopplerNoiseEstimate> EstimateDopplerNoise(std::span<const RadarFrame> frames,
                                                  const EgoVelocityOptions& ego_velocity,
                                                  const DopplerNoiseOptions& options) {
  std::string error;
  if (!options.IsValid(&error) || !ego_velocity.IsValid(&error)) {
    return Error{ErrorCode::kInvalidArgument, error};
  }
  // Every stride-th frame, so the sample spans the whole recording.
  const std::size_t stride = std::max<std::size_t>(1, frames.size() / options.max_frames);
  EgoVelocityOptions fit_options = ego_velocity;
  fit_options.doppler_sigma_mps = std::max(ego_velocity.doppler_sigma_mps, options.start_sigma_mps);
  DopplerNoiseEstimate estimate;
  std::vector<double> residuals;
  EgoVelocityResult fit;
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    EgoVelocityEstimator estimator(fit_options);
    residuals.clear();
    estimate.frames_used = 0;
    for (std::size_t i = 0; i < frames.size(); i += stride) {
      estimator.Estimate(frames[i], &fit);
      // A standstill's "fit" is v = 0 by decision, not a fit: its residuals say nothing of the
      // band the moving fits need.
      if (fit.status != EgoVelocityStatus::kOk) continue;
      ++estimate.frames_used;
      AppendInlierResiduals(frames[i], fit, ego_velocity.doppler_ambiguity_mps, &residuals);
    }
    if (residuals.size() < options.min_residuals) {
      return Error{ErrorCode::kFailedPrecondition,
                   "Doppler noise: " + std::to_string(residuals.size()) +
                       " static-point residuals from " + std::to_string(estimate.frames_used) +
                       " moving frames, at least " + std::to_string(options.min_residuals) +
                       " needed"};
    }
    const auto middle = residuals.begin() + static_cast<std::ptrdiff_t>(residuals.size() / 2);
    std::nth_element(residuals.begin(), middle, residuals.end());
    const double sigma = kMadToSigma * *middle;
    const double previous = fit_options.doppler_sigma_mps;
    estimate.sigma_mps = sigma;
    estimate.residuals_used = residuals.size();
    estimate.iterations = iteration;
    if (!(sigma > 0.0)) {
      return Error{ErrorCode::kFailedPrecondition,
                   "Doppler noise: the static points fit exactly (Doppler quantised coarser than "
                   "its noise?); set the Doppler sigma instead"};
    }
    fit_options.doppler_sigma_mps = sigma;
    if (std::abs(sigma - previous) <= kConvergedRelativeChange * previous) break;
  }
  return estimate;
}

}  // namespace radcal::radar
