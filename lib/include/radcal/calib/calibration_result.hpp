// CalibrationResult: everything a batch calibration reports, and whether it may be used.
//
// Status is the verdict: ok (the solver produced a usable solution AND the window identifies
// every parameter, see identifiability.hpp), degenerate (the solver finished but some direction
// of the parameters is not determined by the data: the numbers are shown for diagnosis, never as
// a calibration), failed (invalid input or options, too little data, or a solver without a
// usable solution; the message says which). The covariance is the marginal covariance of the
// calibration parameters (the inverse of their information with the trajectory marginalised
// out), in the order of parameter_names:
//   rot_x, rot_y, rot_z  rotation vector d of R_cr <- Exp(d) R_cr, camera frame [rad]
//   t_x, t_y, t_z        t_cr [m]
//   tau                  time offset [s]
//   scale                (only when the scale was estimated, from a single camera segment)
//   scale_<id>, ...      (instead of `scale` when several segments were kept: one per segment, in
//                        time order, named by StampedPose::segment; parameters.segment_scales)
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "radcal/calib/calibration_parameters.hpp"
#include "radcal/calib/identifiability.hpp"

namespace radcal::calib {

enum class CalibrationStatus { kOk, kDegenerate, kFailed };

/// "ok", "degenerate", "failed".
const char* ToString(CalibrationStatus status);

/// Residuals at the solution.
struct ResidualStatistics {
  /// Radar: root mean square of the whitened residual per scalar (about 1 when the noise model
  /// is right), and of the raw residual: m/s of ego-velocity per component, or m/s of Doppler per
  /// detection.
  double radar_whitened_rms = 0.0;
  double radar_rms_mps = 0.0;
  /// Doppler residual only: detections beyond 3 sigma, down-weighted by the robust loss.
  std::size_t radar_detections_beyond_3_sigma = 0;
  /// Camera: geodesic rotation error [rad] and position error [camera units], root mean square.
  double camera_rotation_rms_rad = 0.0;
  double camera_position_rms = 0.0;
};

struct DataCounts {
  std::size_t radar_frames_total = 0;
  std::size_t radar_frames_used = 0;
  /// No ego-velocity estimate, too few detections, or t +- window not inside one camera
  /// segment's spline.
  std::size_t radar_frames_rejected = 0;
  /// Of the rejected: frames with an estimate whose t +- window falls between the segments (in a
  /// gap, or across the boundary of two), within the span of the first and last segment kept.
  std::size_t radar_frames_between_segments = 0;
  /// Of the rejected: frames whose camera time falls in a gap between camera poses longer than
  /// BatchCalibrationOptions::max_camera_gap_s, inside a segment.
  std::size_t radar_frames_in_camera_gaps = 0;
  /// Detections of the used frames in the radar residuals, and those left out (outliers of the
  /// frame's ego-velocity fit and gated points).
  std::size_t detections_used = 0;
  std::size_t detections_rejected = 0;
  /// Of the rejected: detections the pipeline's static-scene check found no world point for
  /// (static_scene_check.hpp); 0 from CalibrateBatch alone.
  std::size_t detections_off_static_scene = 0;
  std::size_t camera_poses_used = 0;
  /// Outside the spline's domain, or in a dropped segment.
  std::size_t camera_poses_rejected = 0;
  /// Scale segments (StampedPose::segment) given, kept, and dropped: too short for a spline
  /// (fewer than 8 poses or less than 4 knot spacings plus twice the window), or, with other
  /// segments left, seen by no radar frame.
  std::size_t camera_segments_total = 0;
  std::size_t camera_segments_used = 0;
  std::size_t camera_segments_dropped = 0;
};

struct SolverSummary {
  bool usable = false;
  std::string termination;  // ceres::TerminationTypeToString
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  /// Wall time of the whole calibration: pre-fit, solve, covariance, identifiability [s].
  double total_time_s = 0.0;
  double solve_time_s = 0.0;
  double covariance_time_s = 0.0;
};

/// A direction held at the prior, as numbers (held_at_prior says the same in words).
struct HeldDirection {
  enum class Kind { kRotation, kTranslation };
  Kind kind = Kind::kRotation;
  /// Unit vector in the camera frame: the axis a of R_cr <- Exp(angle a) R_cr, or the direction
  /// along which t_cr is held.
  Eigen::Vector3d direction_c = Eigen::Vector3d::UnitZ();
};

struct CalibrationResult {
  CalibrationStatus status = CalibrationStatus::kFailed;
  /// Why the status is not ok, or what to watch (an offset near the edge of the window, ...).
  std::string message;
  CalibrationParameters parameters;
  std::vector<std::string> parameter_names;
  Eigen::MatrixXd covariance;
  Eigen::VectorXd stddev;
  bool has_covariance = false;
  /// The directions held at the prior (ExtrinsicPrior::hold_*), in words: "rotation about camera
  /// (0.01, 0.00, 1.00)", "translation along camera (0.00, -1.00, 0.02)". Their estimate is the
  /// prior's and their variance the prior's.
  std::vector<std::string> held_at_prior;
  /// The same directions as unit vectors, in the same order.
  std::vector<HeldDirection> held_directions;
  Identifiability identifiability;
  ResidualStatistics residuals;
  DataCounts counts;
  SolverSummary solver;
  /// The knot spacing and radar residual that were used.
  double knot_spacing_s = 0.0;
  std::string radar_residual;

  bool ok() const { return status == CalibrationStatus::kOk; }
};

}  // namespace radcal::calib
