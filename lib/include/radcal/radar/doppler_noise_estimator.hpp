// EstimateDopplerNoise: the Doppler noise of a recording, measured from its static world.
//
// The ego-velocity estimator keeps a point as static when its Doppler residual is within
// k sqrt(sigma_d^2 + v^T Sigma_u v) of the fit, so sigma_d (EgoVelocityOptions::doppler_sigma_mps)
// must be the radar's real Doppler noise. Set too small, the inlier band cuts off the tails of the
// static points' noise: every frame's residual spread, and with it each covariance the
// calibration weights by, comes out too small, and the estimate is biased towards the RANSAC fits
// (measured: at a true 0.16 m/s and the default 0.05 m/s the calibration's NEES was 60 against 8).
// The noise depends on the radar, its chirp configuration and the scene, so it is measured:
//   1. start from max(doppler_sigma_mps, start_sigma_mps), generous on purpose: a wide band lets
//      in some moving points, but the spread below is robust to them;
//   2. fit every sampled frame with the current sigma and pool the Doppler residuals of the
//      inliers (u . v + doppler; folded into +-v_max when unwrapping);
//   3. sigma <- 1.4826 median |residual| (the MAD of a Gaussian), which a band of 3 sigma barely
//      shrinks (by under 1 %), so the next fit's band fits the noise; repeat until sigma changes by
//      under 2 % or max_iterations.
// The result also holds the angle noise's part of the spread (sqrt(v^T Sigma_u v) at a typical
// speed); it is not subtracted, so a fast recording reports a little more than the Doppler noise
// alone, which errs on the safe side (a slightly wider band).
//
// The angle noise itself is measured from how the spread grows with speed across the line of
// sight (direction_noise.hpp): the squared residuals of the last fits are regressed on
// [1, (v . du/daz)^2, (v . du/del)^2] (weighted least squares, coefficients >= 0, corrected for the
// band's cut), giving sigma_d^2, sigma_az^2 and sigma_el^2. Only a recording that moves fast
// across enough lines of sight tells them (a car does, walking pace hardly): an angle whose
// variance has a standard error above kMaxAngleVarianceError is reported as not measured.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>

#include "radcal/core/radar_frame.hpp"
#include "radcal/core/result.hpp"
#include "radcal/radar/ego_velocity_options.hpp"

namespace radcal::radar {

struct DopplerNoiseOptions {
  /// The first band is at least this wide, in sigma [m/s].
  double start_sigma_mps = 0.25;
  /// Frames used, spread evenly over the recording (the estimate needs far fewer than a window).
  std::size_t max_frames = 300;
  /// Least number of pooled residuals for an estimate.
  std::size_t min_residuals = 200;
  int max_iterations = 6;

  bool IsValid(std::string* error) const;
};

/// The largest standard error of a measured angle variance [rad^2]: (0.01 rad)^2.
inline constexpr double kMaxAngleVarianceError = 1e-4;

struct DopplerNoiseEstimate {
  /// Robust spread of the static points' Doppler residuals [m/s].
  double sigma_mps = 0.0;
  /// The regression of the header: the Doppler noise without the angle noise's part [m/s], and
  /// the angle noise [rad] where measured (nullopt: the recording does not tell it).
  double doppler_only_sigma_mps = 0.0;
  std::optional<double> azimuth_sigma_rad;
  std::optional<double> elevation_sigma_rad;
  std::size_t frames_used = 0;
  std::size_t residuals_used = 0;
  int iterations = 0;
};

/// kInvalidArgument for invalid options, kFailedPrecondition when fewer than min_residuals
/// residuals come from frames with an estimate (too few frames, or no motion).
Result<DopplerNoiseEstimate> EstimateDopplerNoise(std::span<const RadarFrame> frames,
                                                  const EgoVelocityOptions& ego_velocity,
                                                  const DopplerNoiseOptions& options = {});

}  // namespace radcal::radar
