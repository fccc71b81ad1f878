// StaticSceneCheck: which radar detections are a world point seen again from the calibrated
// trajectory, and which are not (multipath ghosts, moving objects).
//
// Why: a two-bounce multipath ghost (radar -> A -> B -> radar) is seen along B's line of sight at
// half the path length, with the Doppler -(u_A + u_B) . v_r / 2: it looks like a static point seen
// from a radar moving at about half the speed. The ghosts whose Doppler error is below the noise
// pass the ego-velocity inlier band and every robust loss, and pull the speed, hence the scale,
// low: with 10 % ghosts in the simulator the scale's RMSE was 3.1 x its Cramer-Rao bound, with 10 %
// moving objects 1.1 x. Their Doppler cannot tell them, their geometry can: a static scatterer
// keeps its world position from frame to frame, while a ghost appears beyond B, at a range set by
// A, and its apparent position moves as the radar moves.
//
// The test: the detections of every frame within +- support_window of frame k (same camera
// segment) are moved into frame k with the radar poses of the calibration,
// T_wr(t) = T_wc(t + tau) * T_cr with the camera position scaled by the segment's s. A frame
// supports a detection of frame k when one of its detections lands within the range and
// direction tolerances of it (both measurements noisy, plus the relative pose error); the
// detection stays when at least min_supporting_frames frames support it. Only the motion inside
// the window matters, so calibration errors count through the relative pose alone: 1 deg of
// R_cr moves a point by 1.7 cm per metre travelled in the window.
//
// What it cannot see: a ghost that persists while its two reflectors stay in view is caught
// only when the motion in the window moves its apparent position beyond the tolerances. The
// simulator draws a new pair of reflectors for every ghost of every frame, so it shows the
// test at its best. Frames without a camera pose around them, or with too few neighbours in
// their window, are kept unchecked.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "radcal/calib/calibration_parameters.hpp"
#include "radcal/core/radar_frame.hpp"
#include "radcal/core/stamped_pose.hpp"

namespace radcal::calib {

struct StaticSceneOptions {
  bool enabled = true;
  /// Frames within this time of frame k can support its detections [s].
  double support_window_s = 1.0;
  /// A detection stays with at least this many supporting frames. Measured on simulated rooms
  /// with 20 % ghosts (2.5 sigma, handheld / agile): 2 frames keep 14 / 16 % of the ghosts, 4 keep
  /// 5 / 5 % and drop 1.3 / 2.9 % of the static points, 6 keep 3 / 3 % and drop 2.6 / 5.3 %.
  std::size_t min_supporting_frames = 4;
  /// A frame with fewer neighbours (with a pose, same segment) in its window is not checked.
  std::size_t min_neighbour_frames = 10;
  /// Range noise of one detection [m] (TI radars at 4 GHz of chirp bandwidth resolve 3.75 cm).
  double range_sigma_m = 0.04;
  /// Error of the relative radar pose between two frames of a window [m]: camera pose noise and
  /// the calibration's error over the window's motion. It widens the direction tolerance of near
  /// points most: 5 cm at 2 m is 1.4 deg, more than the azimuth noise.
  double relative_pose_sigma_m = 0.02;
  /// Range and direction differences are accepted up to this many standard deviations. The
  /// tolerance is a tube around the point, and a dense scene puts some other scatterer in a wide
  /// tube: 3 sigma kept 9 % of the ghosts where 2.5 sigma kept 5 %.
  double tolerance_sigmas = 2.5;
  /// When more than this fraction of the checked detections has no support, the trajectory or
  /// the calibration does not explain the radar's geometry: nothing is removed, and the message
  /// says so.
  double max_unsupported_fraction = 0.3;

  bool IsValid(std::string* error) const;
};

struct StaticSceneResult {
  /// The input frames, without the unsupported detections when the check was applied.
  std::vector<RadarFrame> frames;
  std::size_t detections_checked = 0;
  std::size_t detections_unsupported = 0;
  /// In frames without a pose or with too few neighbours: kept as they are.
  std::size_t detections_unchecked = 0;
  /// True when the unsupported detections were removed from `frames`.
  bool applied = false;
  /// One line for a report: what was removed, or why nothing was.
  std::string message;
};

/// Checks every detection against the frames around it. `azimuth_sigma_rad` and
/// `elevation_sigma_rad` are the radar's angle noise (one detection). A frame's pose is
/// interpolated between the two camera poses around it (InterpolatePose) when they are at most
/// `max_camera_gap_s` apart: the batch's BatchCalibrationOptions::max_camera_gap_s, so that the
/// check and the solve agree on where the camera saw the motion. Never fails: frames and poses out
/// of time order are taken in time order; non-finite points, and frames without a usable pose
/// around them, are kept unchecked.
StaticSceneResult CheckStaticScene(const std::vector<RadarFrame>& frames,
                                   const std::vector<StampedPose>& camera_poses,
                                   const CalibrationParameters& calibration,
                                   double azimuth_sigma_rad, double elevation_sigma_rad,
                                   double max_camera_gap_s, const StaticSceneOptions& options);

}  // namespace radcal::calib
