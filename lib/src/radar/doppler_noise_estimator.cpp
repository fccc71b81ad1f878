#include "radcal/radar/doppler_noise_estimator.hpp"

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "radcal/core/median.hpp"
#include "radcal/core/result.hpp"
#include "radcal/radar/direction_noise.hpp"
#include "radcal/radar/ego_velocity_estimator.hpp"

namespace radcal::radar {
namespace {

// 1 / Phi^-1(3/4): the MAD of a Gaussian times this is its sigma.
constexpr double kMadToSigma = 1.482602218505602;
constexpr double kConvergedRelativeChange = 0.02;

// E[r^2 | |r| <= 3 s] / s^2 for a Gaussian r: the inlier band's cut of the squared residuals.
constexpr double kBandCutOfVariance = 0.97334;

// One inlier's squared residual and the squared speeds across its line of sight that its angle
// errors turn into Doppler (direction_noise.hpp).
struct SpreadSample {
  double residual_sq;
  double across_azimuth_sq;
  double across_elevation_sq;
};

// Residuals u . v + doppler of the frame's inliers, appended to *residuals (absolute values) and
// *samples. Each is scaled by sqrt(N / (N - d)): a fit's residuals are smaller than the noise by
// that factor on average.
void AppendInlierResiduals(const RadarFrame& frame, const EgoVelocityResult& fit,
                           double doppler_ambiguity_mps, std::vector<double>* residuals,
                           std::vector<SpreadSample>* samples) {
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
    const DirectionGradients g = DirectionGradientsOf(u);
    const double across_azimuth = g.azimuth.dot(fit.v_r_mps);
    const double across_elevation = fit.planar ? 0.0 : g.elevation.dot(fit.v_r_mps);
    samples->push_back({dof_correction * dof_correction * residual * residual,
                        across_azimuth * across_azimuth, across_elevation * across_elevation});
  }
}

struct SpreadFit {
  Eigen::Vector3d variance = Eigen::Vector3d::Zero();  // sigma_d^2, sigma_az^2, sigma_el^2
  Eigen::Vector3d standard_error =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
};

// Weighted least squares of r^2 on [1, across_az^2, across_el^2]: r^2 of a Gaussian residual of
// spread s has variance 2 s^4, so the weights are 1 / s^4 at the current fit (three passes from
// sigma_d^2 = start_variance alone). An angle term that comes out negative, or that no sample
// excites, is dropped and the rest refitted. Corrected for the inlier band's cut.
SpreadFit FitSpread(const std::vector<SpreadSample>& samples, double start_variance) {
  SpreadFit fit;
  fit.variance = Eigen::Vector3d(start_variance, 0.0, 0.0);
  std::array<bool, 3> active = {true, true, true};
  for (int pass = 0; pass < 3; ++pass) {
    for (;;) {
      Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
      Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
      for (const SpreadSample& sample : samples) {
        const Eigen::Vector3d x(1.0, sample.across_azimuth_sq, sample.across_elevation_sq);
        const double predicted = std::max(fit.variance.dot(x), 1e-12);
        const double w = 1.0 / (predicted * predicted);
        normal += w * x * x.transpose();
        rhs += w * sample.residual_sq * x;
      }
      for (int k = 1; k < 3; ++k) {
        if (!(normal(k, k) > 1e-12 * normal(0, 0))) active[static_cast<std::size_t>(k)] = false;
      }
      for (int k = 0; k < 3; ++k) {
        if (active[static_cast<std::size_t>(k)]) continue;
        normal.row(k).setZero();
        normal.col(k).setZero();
        normal(k, k) = 1.0;
        rhs[k] = 0.0;
      }
      const Eigen::Matrix3d inverse = normal.inverse();
      const Eigen::Vector3d solution = inverse * rhs;
      Eigen::Index most_negative = 0;
      if (solution.tail<2>().minCoeff(&most_negative) < 0.0) {
        active[static_cast<std::size_t>(most_negative + 1)] = false;
        continue;
      }
      fit.variance = solution.cwiseMax(0.0);
      fit.variance[0] = std::max(fit.variance[0], 1e-12);
      for (int k = 0; k < 3; ++k) {
        fit.standard_error[k] = active[static_cast<std::size_t>(k)]
                                    ? std::sqrt(2.0 * inverse(k, k))
                                    : std::numeric_limits<double>::infinity();
      }
      break;
    }
  }
  fit.variance /= kBandCutOfVariance;
  fit.standard_error /= kBandCutOfVariance;
  return fit;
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
  std::vector<SpreadSample> samples;
  EgoVelocityResult fit;
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    EgoVelocityEstimator estimator(fit_options);
    residuals.clear();
    samples.clear();
    estimate.frames_used = 0;
    for (std::size_t i = 0; i < frames.size(); i += stride) {
      estimator.Estimate(frames[i], &fit);
      // A standstill's "fit" is v = 0 by decision, not a fit: its residuals say nothing of the
      // band the moving fits need.
      if (fit.status != EgoVelocityStatus::kOk) continue;
      ++estimate.frames_used;
      AppendInlierResiduals(frames[i], fit, ego_velocity.doppler_ambiguity_mps, &residuals,
                            &samples);
    }
    if (residuals.size() < options.min_residuals) {
      return Error{ErrorCode::kFailedPrecondition,
                   "Doppler noise: " + std::to_string(residuals.size()) +
                       " static-point residuals from " + std::to_string(estimate.frames_used) +
                       " moving frames, at least " + std::to_string(options.min_residuals) +
                       " needed"};
    }
    const double sigma = kMadToSigma * Median(residuals);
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
  // The split of the last fits' spread into Doppler and angle noise.
  const SpreadFit spread = FitSpread(samples, estimate.sigma_mps * estimate.sigma_mps);
  estimate.doppler_only_sigma_mps = std::sqrt(spread.variance[0]);
  if (spread.standard_error[1] <= kMaxAngleVarianceError) {
    estimate.azimuth_sigma_rad = std::sqrt(spread.variance[1]);
  }
  if (spread.standard_error[2] <= kMaxAngleVarianceError) {
    estimate.elevation_sigma_rad = std::sqrt(spread.variance[2]);
  }
  return estimate;
}

}  // namespace radcal::radar
