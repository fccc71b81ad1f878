// EgoVelocityOptions: every setting of the radar ego-velocity estimator, with its default and unit.
//
// The estimator (ego_velocity_estimator.hpp) turns one radar frame into the radar's velocity v_r
// w.r.t. the world, in r. Its settings fall into six groups, applied in this order:
//
//   gates          which detections are used at all: range, field of view, SNR;
//   model          3-D (vx, vy, vz) or planar (vx, vy) for radars without elevation;
//   noise          the per-detection noise that shapes the inlier test and the optional orthogonal
//                  distance regression; the reported covariance is scaled by the residuals actually
//                  observed, so these only need to be roughly right;
//   zero velocity  a standstill is detected before any fitting, as reve (Doer and Trommer) does;
//   RANSAC         minimal-sample consensus with an adaptive iteration count and a fixed seed;
//   acceptance     least inlier count, inlier ratio and direction spread before a frame is "ok";
//   unwrapping     Doppler de-aliasing when the sensor's unambiguous velocity v_max is known.
//
// The defaults gate nothing but the near field, assume a TI-class sensor (Doppler noise 0.05 m/s,
// angle noise about 1 deg) and accept what the thesis' data had: at least 15 inliers and an inlier
// ratio above 50 % (thesis 5.6; docs/conventions.md, "radar preprocessing").
#pragma once

#include <cstddef>
#include <cstdint>
#include <numbers>
#include <string>

#include "radcal/core/time.hpp"

namespace radcal::radar {

/// Which velocity components a frame determines.
enum class EgoVelocityModel {
  /// Planar when every gated point has z == 0 exactly (a sensor without elevation), else 3-D.
  kAuto,
  /// vx, vy, vz from 3-point samples.
  kSpatial,
  /// vx, vy from 2-point samples; z is ignored and vz is reported as 0 with a zero covariance
  /// row and column (not estimated, see EgoVelocityResult::planar).
  kPlanar,
};

/// How the inliers are fitted after RANSAC.
enum class EgoVelocityFit {
  /// Ordinary least squares on the Doppler residuals, thesis eq. 5.5-5.6; covariance
  /// sigma^2 (A^T A)^-1 with sigma^2 = e^T e / (N - d) (docs/conventions.md corrects eq. 5.7).
  kLeastSquares,
  /// Orthogonal distance regression: the maximum-likelihood fit when the directions are noisy
  /// too. A direction error du adds du . v_r to the Doppler residual, so the residual of point i
  /// has variance s_i(v) = sigma_d^2 + v^T Sigma_u,i v, which grows with speed and is largest for
  /// points seen across the motion. ODR minimises sum r_i^2 / s_i(v) (Gauss-Newton on the
  /// whitened residuals, starting from least squares); covariance (J^T J)^-1 chi^2 / (N - d).
  /// When it helps: when |v_r| x angle sigma is well above the Doppler sigma, least squares is
  /// attenuated by the noise in A (errors in variables). In the simulator, a car at 2-8 m/s with
  /// 3 deg of angle noise, least squares underestimates the forward speed by about 5 standard
  /// errors of the mean; ODR removes most of that bias sideways but overshoots forward and its
  /// mean NEES is higher (5.0 against 4.2). At walking speed, or with 1 deg of angle noise, the
  /// two agree within a small fraction of a standard deviation and least squares is cheaper, so
  /// it stays the default.
  kOrthogonalDistance,
};

struct EgoVelocityOptions {
  // --- gates --------------------------------------------------------------------------------
  /// Range limits [m]. The lower one drops the antenna-coupling returns of the near field and
  /// keeps the direction p / |p| well defined.
  double min_range_m = 0.3;
  double max_range_m = 1000.0;
  /// Field of view: azimuth = atan2(x, y) and elevation = asin(z / range) limits [rad]. The
  /// defaults (the whole sphere) gate nothing.
  double min_azimuth_rad = -std::numbers::pi;
  double max_azimuth_rad = std::numbers::pi;
  double min_elevation_rad = -0.5 * std::numbers::pi;
  double max_elevation_rad = 0.5 * std::numbers::pi;
  /// Points below this SNR are dropped [dB] (weak returns are often multipath, thesis 5.2). A
  /// frame whose SNR are all exactly zero carries no SNR (a CSV or bag without the field), and
  /// for it this gate is ignored. The default gates nothing a TI sensor reports.
  double min_snr_db = 0.0;

  // --- model ----------------------------------------------------------------------------------
  EgoVelocityModel model = EgoVelocityModel::kAuto;
  EgoVelocityFit fit = EgoVelocityFit::kLeastSquares;

  // --- noise ----------------------------------------------------------------------------------
  /// Standard deviation of one Doppler measurement [m/s].
  double doppler_sigma_mps = 0.05;
  /// Standard deviations of the measured azimuth and elevation [rad].
  double azimuth_sigma_rad = 0.02;
  double elevation_sigma_rad = 0.02;
  /// A point is an inlier of a velocity v when its Doppler residual is within this many sigma of
  /// its predicted spread sqrt(doppler_sigma^2 + v^T Sigma_u v): at 3, 99.7 % of the static
  /// points are kept, so the residual variance is underestimated by under 3 %.
  double inlier_threshold_sigmas = 3.0;

  // --- zero velocity ---------------------------------------------------------------------------
  /// A frame whose median |doppler| (over the gated points) is below this is a standstill [m/s].
  /// 0 disables the test.
  double zero_velocity_threshold_mps = 0.05;
  /// Least Doppler sigma assumed for the standstill covariance [m/s]: a sensor at rest may report
  /// the zero Doppler bin exactly, which would otherwise give a zero covariance.
  double zero_velocity_min_sigma_mps = 0.02;

  // --- RANSAC ---------------------------------------------------------------------------------
  /// Probability that at least one sample is outlier free, at the best inlier ratio seen so far;
  /// it sets the iteration count log(1 - p) / log(1 - w^d).
  double ransac_success_probability = 0.99;
  /// Bounds of the iteration count. The least count guards against an early lucky sample that
  /// makes the adaptive count too small; the largest bounds the time per frame.
  int ransac_min_iterations = 10;
  int ransac_max_iterations = 200;
  /// Seed of the sample generator. Every frame restarts it, so a frame's result does not depend
  /// on the frames before it (except through the unwrapping prior).
  std::uint64_t ransac_seed = 1;
  /// Most re-fits on the inliers of the previous fit until the inlier set stops changing.
  int refinement_iterations = 3;
  /// Most Gauss-Newton steps of the orthogonal distance regression.
  int odr_max_iterations = 8;

  // --- acceptance -----------------------------------------------------------------------------
  /// Least inlier count of an ok frame; also the least gated point count worth fitting.
  std::size_t min_inliers = 15;
  /// Least inliers / gated points of an ok frame.
  double min_inlier_ratio = 0.5;
  /// Least smallest singular value of A / sqrt(N), A the inliers' unit directions (rows): the RMS
  /// direction cosine along the worst observed axis. A TI sensor with +-20 deg of elevation
  /// spread gives about 0.1-0.2 on it; points along one line of sight give about the angle noise.
  double min_direction_spread = 0.04;

  // --- unwrapping -----------------------------------------------------------------------------
  /// The sensor's unambiguous radial velocity v_max [m/s]: Dopplers are reported wrapped into
  /// [-v_max, v_max). 0 (the default) trusts every Doppler as reported. When set, a static
  /// point's true Doppler is one of doppler + 2 k v_max, |k| <= max_unwrap_folds; see the
  /// estimator for how the fold is chosen.
  double doppler_ambiguity_mps = 0.0;
  int max_unwrap_folds = 1;
  /// The previous frame's estimate serves as the unwrapping prior while it is at most this old.
  Duration prior_max_age = std::chrono::milliseconds(250);

  /// Checks every value; on failure writes "ego_velocity.<field> ..." to *error (if not null).
  bool IsValid(std::string* error) const;

  /// Every setting, one "name = value" per line, for logs and reports.
  std::string Describe() const;
};

const char* ToString(EgoVelocityModel model);
const char* ToString(EgoVelocityFit fit);

}  // namespace radcal::radar
