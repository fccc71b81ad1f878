// EgoVelocityEstimator: the radar's own velocity from the Doppler of the static world.
//
// A static target seen at unit direction u (in r) has doppler = -u . v_r (docs/conventions.md;
// thesis eq. 5.2), so N static points give the linear system y = A v_r with y_i = -doppler_i and
// A's rows the u_i (eq. 5.3 planar, eq. 5.4 in 3-D). Real frames also hold moving objects and
// multipath ghosts (thesis 5.2, "Doppler phenomenology"), which a plain least-squares fit would
// follow. Per frame:
//
//  1. Gates. A point is used when it is finite, its range, azimuth and elevation are within the
//     options' limits and its SNR is at least min_snr_db (the SNR gate is skipped for a frame
//     whose SNR are all zero: it carries none). Fewer gated points than min_inliers:
//     too_few_points.
//  2. Zero velocity (reve): when more than half of the gated |doppler| (the upper median) are
//     below zero_velocity_threshold_mps the radar stands still. The moving-radar pipeline below
//     still runs; its fit v_hat (covariance P) is then replaced by v = 0 with covariance
//     P + v_hat v_hat^T, the mean square error of reporting 0, with sigma at least
//     zero_velocity_min_sigma_mps (a sensor at rest may report the zero bin exactly). Small at a
//     true standstill, honest when the radar creeps along a weakly observed axis. Status zero,
//     after the same acceptance gates as a moving frame.
//  3. RANSAC: d-point samples (d = 3, or 2 planar) drawn by a seeded generator, each solved
//     exactly; the sample whose velocity has the most inliers wins. Inside RANSAC one threshold
//     serves the frame, k sqrt(sigma_d^2 + sigma_angle^2 V^2), V the upper quartile of |doppler|
//     (a per-point threshold built from each hypothesis would let a wild hypothesis widen its own
//     band). The iteration count adapts to the best inlier ratio w seen so far:
//     log(1 - p) / log(1 - w^d) within [min, max] iterations.
//  4. Refinement: fit the inliers (least squares, or ODR: EgoVelocityFit), re-select the inliers
//     of the fit with a per-point threshold k sqrt(sigma_d^2 + v^T Sigma_u,i v) (angle noise
//     matters more the faster the radar moves, and for points seen across the motion), repeat
//     until the set is stable (at most refinement_iterations fits).
//  5. Acceptance: fewer than min_inliers inliers: too_few_inliers; inliers / gated below
//     min_inlier_ratio: low_inlier_ratio; the inliers' direction spread (smallest singular value
//     of A / sqrt(N)) below min_direction_spread: ill_conditioned. Otherwise ok, with the
//     covariance sigma^2 (A^T A)^-1, sigma^2 = e^T e / (N - d) (least squares; docs/conventions.md
//     on eq. 5.7), or the ODR's (J^T J)^-1 scaled by its chi^2 / (N - d).
//
// Doppler unwrapping (doppler_ambiguity_mps = v_max > 0). A radial speed beyond v_max is reported
// folded by a multiple of 2 v_max, so a static point's true Doppler is one of doppler + 2 k v_max,
// |k| <= max_unwrap_folds. The fold of every point is chosen to agree with a velocity model:
//   - inside RANSAC each sample's velocity is scored with each point folded to the hypothesis
//     nearest its prediction, so aliased static points count as inliers;
//   - the folds of the sample points are enumerated: every fold combination of the sample,
//     (2K + 1)^d hypotheses per sample. When the previous frame's estimate is recent (ok or
//     zero, at most prior_max_age from this frame, in either direction), a second RANSAC folds
//     each sample point to the hypothesis nearest the prior's prediction instead; the run with
//     more inliers wins (the prior's on a tie), whatever its status. So the prior breaks the
//     ambiguity of sparse frames, but a wrong prior cannot lock the folds of the frames after it;
//   - without a prior the RANSAC threshold uses V = v_max, with one the prior's speed;
//   - the refinement fits the unwrapped Dopplers of the inliers.
// The prior is used for nothing else: the result of a frame never depends on the frames before
// it when doppler_ambiguity_mps = 0.
//
// Determinism: the sample generator restarts from ransac_seed for every frame, so a result is a
// function of the options, the frame and (when unwrapping) the prior. No std::random_device, no
// standard distribution whose numbers differ between standard libraries.
//
// Known limit of unwrapping: with a +-60 deg field of view at 2.5 x v_max, a few fold patterns
// explain most of a sparse frame; with no recent prior the wrong one wins in about 1 % of the
// frames of a simulated car (tests/radar). Unwrapping costs about 10 x a plain frame.
//
// Cost: once the estimator and the caller's result have seen the largest frame, Estimate makes
// no allocation; a 64-point frame with 20 % outliers takes about 5 us of CPU
// (bench/ego_velocity_bench.cpp).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "radcal/core/radar_frame.hpp"
#include "radcal/core/time.hpp"
#include "radcal/radar/ego_velocity_options.hpp"
#include "radcal/radar/ego_velocity_result.hpp"

namespace radcal::radar {

namespace detail {

/// The gated points of the frame being estimated, as structure of arrays so that the RANSAC
/// scoring loop streams through them; kept from frame to frame so that it stops allocating.
struct EgoVelocityWorkspace {
  std::vector<std::uint32_t> index;  // index of the point in the frame
  std::vector<double> ux, uy, uz;    // unit direction in r (uz = 0 in planar mode)
  std::vector<double> y;             // -doppler as reported [m/s]
  // Direction noise: ga = sigma_az du/daz and ge = sigma_el du/del, so that a velocity v
  // spreads the Doppler residual of the point by (ga . v)^2 + (ge . v)^2 [m^2/s^2].
  std::vector<double> gax, gay, gaz, gex, gey, gez;
  std::vector<double> y_unwrapped;   // y with the fold chosen by the current model [m/s]
  std::vector<std::uint8_t> inlier;  // the current inlier set
  std::vector<std::uint8_t> candidate;
  std::vector<double> abs_y;  // |y|, reordered for its upper quartile

  std::size_t size() const { return index.size(); }
  void clear();
};

}  // namespace detail

class EgoVelocityEstimator {
 public:
  /// Asserts options.IsValid(nullptr); check it first for options from outside.
  explicit EgoVelocityEstimator(const EgoVelocityOptions& options);

  /// Estimates the frame's ego-velocity into *result, reusing its buffers.
  void Estimate(const RadarFrame& frame, EgoVelocityResult* result);

  /// The same, returning a fresh result (allocates its inlier mask).
  EgoVelocityResult Estimate(const RadarFrame& frame);

  /// Forgets the unwrapping prior (a new recording, a jump in time).
  void Reset() { prior_.reset(); }

  const EgoVelocityOptions& options() const { return options_; }

 private:
  struct Prior {
    Timestamp stamp;
    Eigen::Vector3d v_r_mps;
  };

  void Gate(const RadarFrame& frame, bool planar);
  template <int D>
  void EstimateIn(EgoVelocityResult* result);

  EgoVelocityOptions options_;
  detail::EgoVelocityWorkspace ws_;
  std::optional<Prior> prior_;
  /// The unwrapping attempt with the prior's folds, kept beside the caller's result.
  EgoVelocityResult prior_attempt_;
  Timestamp frame_stamp_;
};

}  // namespace radcal::radar
