// VoOptions: every setting of the monocular visual odometry, with its unit and why it has its
// value.
//
// The odometry (visual_odometry.hpp) runs five stages on every frame, and each has its knobs here:
//   tracking        KLT on an image pyramid with a forward-backward check, features replenished in
//                   the cells of a grid that have none, so that the tracks stay spread over the
//                   image (PnP and the essential matrix are conditioned by spread, not by count);
//   initialisation  five-point essential matrix between a reference frame and the current one,
//                   attempted once the tracks have moved far enough, accepted only if the
//                   triangulated points show enough parallax (a rotation-only motion does not);
//   tracking pose   PnP RANSAC against triangulated map points, then Levenberg-Marquardt on the
//                   inliers; too few tracks, too few inliers or a failed PnP mean tracking is lost;
//   keyframes       a new keyframe when the tracks have moved far enough since the last one, when
//                   too many of its map points have been lost, or after a maximum number of frames;
//   mapping         two-view triangulation at every keyframe and a windowed bundle adjustment over
//                   the last keyframes.
// Pixel thresholds are in undistorted (ideal pinhole) pixels of the camera model's focal length.
#pragma once

#include <string>

namespace radcal::vo {

struct VoOptions {
  // --- Feature tracking -------------------------------------------------------------------------
  /// Replenishment grid: a cell without a live track gets one new corner. 16 x 12 cells of 40 px
  /// on a 640 x 480 image bound the track count at 192, enough for PnP and BA, and keep the KLT
  /// cost (linear in tracks) inside the frame budget.
  int grid_cols = 16;
  int grid_rows = 12;
  /// A new corner's Shi-Tomasi response must reach corner_quality times the image's strongest and
  /// the absolute floor min_corner_response (cv::cornerMinEigenVal units, 3x3 blocks), and lie
  /// corner_min_distance_px from every live track.
  double corner_quality = 0.01;
  double min_corner_response = 1e-3;
  double corner_min_distance_px = 10.0;
  /// KLT window [px], pyramid levels above the base and iterations per level. At level 2 (a
  /// quarter of the resolution) a 15 px window converges from ~28 px of motion at the base, about
  /// twice the fastest image motion of handheld rotation at 30 Hz (60 deg/s, 17 px at 500 px
  /// focal length). A 21 px window with 3 levels costs ~1.7x as much per track (measured, 640 x 480
  /// frames) for no accuracy that the tests can see.
  int klt_window_px = 15;
  int klt_pyramid_levels = 2;
  int klt_max_iterations = 20;
  /// A track survives if tracking back from the new frame lands within this of where it started.
  double forward_backward_max_px = 0.5;

  // --- Initialisation ---------------------------------------------------------------------------
  /// An essential matrix is tried once the median track displacement from the reference frame
  /// reaches this [px]; before that the translation is too small to be told from noise.
  double init_min_displacement_px = 20.0;
  /// Tracks the reference frame must keep; below this it is replaced by the current frame.
  int init_min_tracks = 60;
  /// Epipolar RANSAC threshold [px] and confidence.
  double essential_threshold_px = 1.0;
  double essential_confidence = 0.999;
  /// The initialisation is accepted with at least this many triangulated points whose median
  /// parallax angle reaches init_min_parallax_deg.
  int init_min_points = 50;
  double init_min_parallax_deg = 2.0;

  // --- Pose tracking ----------------------------------------------------------------------------
  /// Tracked map points below which tracking is declared lost (PnP needs 4, reliability more).
  int min_tracked_points = 20;
  /// PnP RANSAC inlier threshold [px], iterations, and the least inlier count to accept a pose.
  double pnp_threshold_px = 2.0;
  int pnp_ransac_iterations = 100;
  int min_pnp_inliers = 15;

  // --- Keyframes --------------------------------------------------------------------------------
  /// Median displacement of the tracks since the last keyframe [px] that calls for a new one.
  double keyframe_min_displacement_px = 15.0;
  /// A new keyframe when fewer than this fraction of the last keyframe's map points is tracked.
  double keyframe_min_tracked_fraction = 0.7;
  /// ... or after this many frames whatever the motion, so that a slow drift is still mapped.
  int keyframe_max_interval_frames = 10;

  // --- Mapping ----------------------------------------------------------------------------------
  /// New points need this parallax between their two rays [deg] and must reproject within
  /// triangulation_max_error_px in both views.
  double triangulation_min_parallax_deg = 1.0;
  double triangulation_max_error_px = 2.0;
  /// Keyframes in the bundle-adjustment window. The oldest two stay fixed: they hold the gauge
  /// (the world frame and the scale that the earlier windows established).
  int window_keyframes = 7;
  int ba_max_iterations = 10;
  /// Huber loss scale of the reprojection residual [px].
  double ba_huber_px = 1.0;
  /// After the adjustment, observations with a larger reprojection error [px] are removed.
  double ba_outlier_px = 3.0;

  bool IsValid(std::string* error) const;
};

}  // namespace radcal::vo
