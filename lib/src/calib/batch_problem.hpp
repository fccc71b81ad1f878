// The stages of CalibrateBatch (batch_calibrator.hpp) and the data they pass on.
//
//   batch_calibrator.cpp        validation, the order of the stages, the verdict
//   batch_problem.cpp           camera spline pre-fit per segment, radar ego-velocities, which
//                               segment owns each frame, the unknowns and the solve
//   batch_camera_residuals.cpp  the camera residuals and the gap prior
//   batch_radar_residuals.cpp   the radar residual of every usable frame (ego-velocity kind)
//   batch_doppler_residual.cpp  the Doppler residual of one frame
//   batch_statistics.cpp        residual statistics, marginal information, covariance
// The cost functors are templates instantiated where they are created; each residual file
// instantiates its own, so that no translation unit compiles them all.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "radcal/calib/batch_calibration_options.hpp"
#include "radcal/calib/batch_rotation_manifold.hpp"
#include "radcal/calib/calibration_parameters.hpp"
#include "radcal/calib/calibration_result.hpp"
#include "radcal/calib/camera_segment.hpp"
#include "radcal/calib/held_direction_manifold.hpp"
#include "radcal/core/radar_frame.hpp"
#include "radcal/core/stamped_pose.hpp"
#include "radcal/core/time.hpp"
#include "radcal/radar/ego_velocity_result.hpp"
#include "radcal/spline/ceres_spline_helper.hpp"
#include "radcal/spline/pose_spline_fit.hpp"

namespace radcal::calib::batch {

/// Seconds with four decimals, for messages.
std::string Seconds(double s);

// --- data between the stages ---------------------------------------------------------------

/// The unknowns of one scale segment: its spline's control points and its scale, with the fit
/// that started them and the pose noise its residuals estimated.
struct SegmentProblem {
  SegmentProblem(CameraSegment segment, spline::PoseSplineFit<4> segment_fit)
      : run(segment), fit(std::move(segment_fit)) {}

  CameraSegment run;
  spline::PoseSplineFit<4> fit;
  std::vector<std::array<double, 4>> rotation_knots;
  std::vector<std::array<double, 3>> position_knots;
  /// The scale's start, and its parameter block once the problem is built.
  double scale_start = 1.0;
  double* scale = nullptr;
  double rotation_sigma = 1.0;
  double position_sigma = 1.0;
  std::size_t radar_frames = 0;
};

/// Every radar frame's ego-velocity fit, in the order of the frames.
struct RadarEstimates {
  std::vector<radar::EgoVelocityResult> frames;
};

/// A radar residual block, kept for the statistics at the solution.
struct RadarBlock {
  const ceres::CostFunction* cost = nullptr;
  std::vector<double*> parameters;
  double* scale = nullptr;  // the scale of the frame's segment
};

/// A camera residual block and what turns its whitened residual back into errors: a common sigma
/// for the rotation-only and position-only blocks, the inverse square-root information for a
/// whole-pose block (rotation rows first).
struct CameraBlock {
  enum class Kind { kRotation, kPosition, kPose };
  const ceres::CostFunction* cost = nullptr;
  std::vector<double*> parameters;
  Kind kind = Kind::kRotation;
  double sigma = 1.0;
  Eigen::Matrix<double, 6, 6> unwhiten = Eigen::Matrix<double, 6, 6>::Identity();
};

/// The joint problem: the unknowns, the Ceres problem that holds them, and what its residuals
/// and parameterisations need to outlive. Its parameter blocks are its own members, so it neither
/// moves nor copies.
struct BatchProblem {
  /// The unknowns at the guess (the scales at each segment's start), every block in the problem.
  BatchProblem(const BatchCalibrationOptions& options, const CalibrationParameters& initial_guess,
               std::vector<SegmentProblem> kept);
  BatchProblem(const BatchProblem&) = delete;
  BatchProblem& operator=(const BatchProblem&) = delete;

  /// The calibration blocks in the order of CalibrationResult::parameter_names (the scales only
  /// when estimated), and every control point block.
  std::vector<double*> CalibrationBlocks(bool metric);
  std::vector<double*> KnotBlocks();

  const BatchCalibrationOptions& options;
  std::vector<SegmentProblem> segments;
  std::array<double, 4> q_cr{};
  std::array<double, 3> t_cr{};
  double tau = 0.0;
  /// One scale block per segment, in an array that does not move once the problem holds it.
  std::vector<double> scales;
  /// The prior when it holds a direction (ExtrinsicPrior::hold_*), else null.
  const ExtrinsicPrior* held = nullptr;

  ceres::EigenQuaternionManifold knot_manifold;
  RotationVectorQuaternionManifold extrinsic_manifold;
  std::optional<HeldAxisRotationManifold> held_rotation_manifold;
  std::optional<HeldDirectionTranslationManifold> held_translation_manifold;
  ceres::HuberLoss camera_rotation_loss;
  ceres::HuberLoss camera_position_loss;
  ceres::HuberLoss camera_pose_loss;
  ceres::HuberLoss ego_velocity_loss;

  std::vector<CameraBlock> camera_blocks;
  std::vector<RadarBlock> radar_blocks;
  ceres::Problem problem;
};

// --- batch_problem.cpp ---------------------------------------------------------------------

/// Fits every kept segment's spline to its poses and sets its pose noise and scale start; an
/// error message names the segment whose fit failed.
std::string PrefitSegments(const std::vector<StampedPose>& camera_poses,
                           const std::vector<CameraSegment>& kept_runs,
                           const CalibrationParameters& initial_guess,
                           const BatchCalibrationOptions& options,
                           std::vector<SegmentProblem>* segments);

/// The pre-fit's settings: the knot spacing and, when given, the camera noise of the options.
spline::PoseSplineFitOptions PrefitOptions(const BatchCalibrationOptions& options);

RadarEstimates EstimateRadarVelocities(const std::vector<RadarFrame>& radar_frames,
                                       const BatchCalibrationOptions& options);

/// The segment whose spline covers every camera time the frame can reach (its stamp +- the
/// window): the offset may move anywhere in the window, and a residual can only see one
/// segment's trajectory and scale. Null when none does.
SegmentProblem* OwnerOf(std::vector<SegmentProblem>& segments, const RadarFrame& frame,
                        Duration window);

/// Counts each segment's radar frames and, among several segments, drops (and counts) those
/// that no radar frame sees: nothing would determine their scale.
void DropSegmentsWithoutRadar(const std::vector<RadarFrame>& radar_frames,
                              const RadarEstimates& estimates, Duration window,
                              std::vector<SegmentProblem>* segments, DataCounts* counts);

/// The extrinsic prior's residual, when the options have one.
void AddExtrinsicPrior(BatchProblem* batch);

/// Levenberg-Marquardt on the problem, stopped early by options.cancel_requested.
ceres::Solver::Summary Solve(BatchProblem* batch);

// --- batch_camera_residuals.cpp ------------------------------------------------------------

/// The camera residuals of every segment's poses inside its spline, and the acceleration prior
/// on the spline segments that hold too few of them.
void AddCameraResiduals(const std::vector<StampedPose>& camera_poses, BatchProblem* batch,
                        DataCounts* counts);

// --- batch_radar_residuals.cpp -------------------------------------------------------------

/// The radar residual of every frame with an estimate that one segment owns and whose camera
/// time (at the offset's start) the camera saw.
void AddRadarResiduals(const std::vector<RadarFrame>& radar_frames,
                       const std::vector<StampedPose>& camera_poses,
                       const RadarEstimates& estimates, const CalibrationParameters& initial_guess,
                       BatchProblem* batch, DataCounts* counts);

// --- batch_doppler_residual.cpp ------------------------------------------------------------

/// The Doppler residual of one frame over `span`, whitened by the ego-velocity options' Doppler
/// sigma, or null when fewer than 4 of its detections are usable; *used: the detections it holds.
ceres::CostFunction* CreateDopplerCost(const RadarFrame& frame,
                                       const radar::EgoVelocityResult& estimate,
                                       const BatchCalibrationOptions& options,
                                       const spline::CeresSplineHelper<4>& span, std::size_t* used);

// --- batch_statistics.cpp ------------------------------------------------------------------

/// The residuals at the solution, radar and camera.
ResidualStatistics ComputeResidualStatistics(const BatchProblem& batch);

/// Marginal information of the calibration blocks: H_cc - H_ck H_kk^-1 H_kc from the Jacobian at
/// the solution (tangent space, robust loss applied), with the held directions put back
/// (WithHeldDirections); nullopt if the trajectory block is singular.
std::optional<Eigen::MatrixXd> CalibrationInformation(BatchProblem* batch);

/// The inverse of the information, when its rank is full (a reciprocal condition number above
/// 1e-14, as ceres::Covariance judges by default).
struct Covariance {
  Eigen::MatrixXd covariance;
  Eigen::VectorXd stddev;
};
std::optional<Covariance> InvertInformation(const Eigen::MatrixXd& information);

}  // namespace radcal::calib::batch
