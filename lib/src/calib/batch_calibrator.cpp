#include "radcal/calib/batch_calibrator.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "batch_problem.hpp"
#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/rotation_matrix_check.hpp"

namespace radcal::calib {
namespace {

using batch::BatchProblem;
using batch::Seconds;
using batch::SegmentProblem;
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// --- Validation ------------------------------------------------------------------------------

// An empty string when the options are valid and the guess is a usable start.
std::string CheckOptionsAndGuess(const CalibrationParameters& initial_guess,
                                 const BatchCalibrationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return "invalid options: " + error;
  const double window_s = options.time_offset_window_s;
  if (!geometry::IsRotationMatrix(initial_guess.T_cr.R) || !initial_guess.T_cr.t.allFinite()) {
    return "initial guess: T_cr must be finite with a rotation matrix";
  }
  if (!std::isfinite(initial_guess.time_offset_s) ||
      std::abs(initial_guess.time_offset_s) > window_s) {
    return "initial guess: time offset " + Seconds(initial_guess.time_offset_s) +
           " outside the window +-" + Seconds(window_s);
  }
  if (options.metric) return {};
  if (!(std::isfinite(initial_guess.scale) && initial_guess.scale > 0.0)) {
    return "initial guess: scale must be finite and > 0";
  }
  for (const SegmentScale& entry : initial_guess.segment_scales) {
    if (!(std::isfinite(entry.scale) && entry.scale > 0.0)) {
      return "initial guess: scale of segment " + std::to_string(entry.segment) +
             " must be finite and > 0";
    }
  }
  return {};
}

// An empty string when the segment can carry a spline of the requested spacing and window.
std::string CheckSegmentLength(const std::vector<StampedPose>& poses, const CameraSegment& run,
                               const BatchCalibrationOptions& options) {
  const std::size_t count = run.end - run.begin;
  if (count < 8) {
    return "camera poses: " + std::to_string(count) + " given, at least 8 needed";
  }
  const double span_s = ToSeconds(poses[run.end - 1].stamp - poses[run.begin].stamp);
  const double needed_s =
      4.0 * ToSeconds(options.knot_spacing) + 2.0 * options.time_offset_window_s;
  if (span_s < needed_s) {
    return "camera poses span " + Seconds(span_s) + ", at least " + Seconds(needed_s) +
           " (4 knot spacings plus twice the time-offset window) needed";
  }
  return {};
}

// The camera segments long enough for a spline, or the error that ends the calibration. A
// segment too short is dropped (and counted), not fatal, while another one remains; the only
// segment of a single-segment source is checked as the whole input.
struct KeptSegments {
  std::vector<CameraSegment> runs;
  std::string error;
};
KeptSegments KeepLongSegments(const std::vector<StampedPose>& camera_poses,
                              const BatchCalibrationOptions& options, DataCounts* counts) {
  if (camera_poses.size() < 8) {
    return {{},
            "camera poses: " + std::to_string(camera_poses.size()) + " given, at least 8 needed"};
  }
  Result<std::vector<CameraSegment>> split = SplitCameraSegments(camera_poses);
  if (!split.ok()) return {{}, split.error().message};
  const std::vector<CameraSegment>& runs = *split;
  counts->camera_segments_total = runs.size();
  KeptSegments kept;
  std::string first_dropped;
  for (const CameraSegment& run : runs) {
    std::string why = CheckSegmentLength(camera_poses, run, options);
    if (why.empty()) {
      kept.runs.push_back(run);
      continue;
    }
    if (runs.size() == 1) return {{}, std::move(why)};
    ++counts->camera_segments_dropped;
    counts->camera_poses_rejected += run.end - run.begin;
    if (first_dropped.empty()) first_dropped = "segment " + std::to_string(run.id) + ": " + why;
  }
  if (kept.runs.empty()) {
    kept.error = "no camera segment is long enough for a spline (" + first_dropped + ")";
  }
  counts->camera_segments_used = kept.runs.size();
  return kept;
}

// --- Results ---------------------------------------------------------------------------------

// The solution's values: R_cr, t_cr, tau and every kept segment's scale.
CalibrationParameters Solution(BatchProblem& problem) {
  CalibrationParameters parameters;
  Eigen::Map<Eigen::Quaterniond> q(problem.q_cr.data());
  q.normalize();
  parameters.T_cr.R = geometry::RotationMatrixFromQuaternion<double>(q);
  parameters.T_cr.t = Eigen::Vector3d(problem.t_cr[0], problem.t_cr[1], problem.t_cr[2]);
  parameters.time_offset_s = problem.tau;
  parameters.scale = *problem.segments.front().scale;
  for (const SegmentProblem& segment : problem.segments) {
    parameters.segment_scales.push_back({segment.run.id, *segment.scale});
  }
  return parameters;
}

void CopySolverSummary(const ceres::Solver::Summary& summary, SolverSummary* solver) {
  solver->usable = summary.IsSolutionUsable();
  solver->termination = ceres::TerminationTypeToString(summary.termination_type);
  solver->iterations = static_cast<int>(summary.iterations.size());
  solver->initial_cost = summary.initial_cost;
  solver->final_cost = summary.final_cost;
}

// "camera (0.02, -0.99, 0.05)", for messages.
std::string CameraDirection(const Eigen::Vector3d& a) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "camera (%.2f, %.2f, %.2f)", a.x(), a.y(), a.z());
  return buffer;
}

// The directions held at the prior, in words and as vectors, and the message naming them.
void ReportHeldDirections(const ExtrinsicPrior& held, CalibrationResult* result) {
  if (held.hold_rotation_about) {
    result->held_at_prior.push_back("rotation about " + CameraDirection(*held.hold_rotation_about));
    result->held_directions.push_back(
        {HeldDirection::Kind::kRotation, held.hold_rotation_about->normalized()});
  }
  if (held.hold_translation_along) {
    result->held_at_prior.push_back("translation along " +
                                    CameraDirection(*held.hold_translation_along));
    result->held_directions.push_back(
        {HeldDirection::Kind::kTranslation, held.hold_translation_along->normalized()});
  }
  std::string held_list;
  for (const std::string& direction : result->held_at_prior) {
    held_list += (held_list.empty() ? "" : " and ") + direction;
  }
  result->message = held_list + " taken from the prior: the motion does not show them";
}

// --- Verdict ---------------------------------------------------------------------------------

// Ok, or degenerate: a parameter the data do not identify, a rank-deficient covariance, or an
// offset at the edge of its window (the true one may lie outside).
void Judge(const BatchCalibrationOptions& options, CalibrationResult* result) {
  result->status = CalibrationStatus::kOk;
  if (!result->identifiability.identifiable) {
    result->status = CalibrationStatus::kDegenerate;
    result->message = result->identifiability.description;
    return;
  }
  if (!result->has_covariance) {
    result->status = CalibrationStatus::kDegenerate;
    result->message = "the covariance of the calibration is rank deficient";
    return;
  }
  const double window_s = options.time_offset_window_s;
  const double tau = result->parameters.time_offset_s;
  const double tau_sigma = result->stddev[6];
  if (std::abs(tau) > window_s - std::max(3.0 * tau_sigma, 1e-3 * window_s)) {
    result->status = CalibrationStatus::kDegenerate;
    result->message = "time offset " + Seconds(tau) + " at the edge of the search window +-" +
                      Seconds(window_s) + ": widen the window";
  }
}

CalibrationResult Failed(CalibrationResult result, std::string message) {
  result.status = CalibrationStatus::kFailed;
  result.message = std::move(message);
  return result;
}

}  // namespace

CalibrationResult CalibrateBatch(const std::vector<RadarFrame>& radar_frames,
                                 const std::vector<StampedPose>& camera_poses,
                                 const CalibrationParameters& initial_guess,
                                 const BatchCalibrationOptions& options) {
  const Clock::time_point t_start = Clock::now();
  CalibrationResult result;
  result.knot_spacing_s = ToSeconds(options.knot_spacing);
  result.radar_residual = ToString(options.radar_residual);
  result.counts.radar_frames_total = radar_frames.size();
  const auto finish = [t_start](CalibrationResult done) {
    done.solver.total_time_s = SecondsSince(t_start);
    return done;
  };

  // Inputs.
  if (std::string error = CheckOptionsAndGuess(initial_guess, options); !error.empty()) {
    return Failed(std::move(result), std::move(error));
  }
  KeptSegments kept = KeepLongSegments(camera_poses, options, &result.counts);
  if (!kept.error.empty()) return Failed(std::move(result), std::move(kept.error));
  if (radar_frames.size() < kMinRadarFrames) {
    return Failed(std::move(result), "radar: " + std::to_string(radar_frames.size()) +
                                         " frames given, at least " +
                                         std::to_string(kMinRadarFrames) + " needed");
  }

  // The camera spline of every segment, the radar's ego-velocities, and the segments they see.
  std::vector<SegmentProblem> segments;
  if (std::string error =
          batch::PrefitSegments(camera_poses, kept.runs, initial_guess, options, &segments);
      !error.empty()) {
    return Failed(std::move(result), std::move(error));
  }
  const batch::RadarEstimates estimates = batch::EstimateRadarVelocities(radar_frames, options);
  batch::DropSegmentsWithoutRadar(radar_frames, estimates,
                                  DurationFromSeconds(options.time_offset_window_s), &segments,
                                  &result.counts);

  // The joint problem.
  BatchProblem problem(options, initial_guess, std::move(segments));
  batch::AddCameraResiduals(camera_poses, &problem, &result.counts);
  batch::AddRadarResiduals(radar_frames, camera_poses, estimates, initial_guess, &problem,
                           &result.counts);
  if (problem.radar_blocks.size() < kMinRadarFrames) {
    return Failed(std::move(result),
                  "radar: " + std::to_string(problem.radar_blocks.size()) +
                      " frames with an ego-velocity estimate inside the camera poses' time span "
                      "(+- the time-offset window), at least " +
                      std::to_string(kMinRadarFrames) + " needed");
  }
  batch::AddExtrinsicPrior(&problem);

  // Solve.
  const Clock::time_point t_solve = Clock::now();
  const ceres::Solver::Summary summary = batch::Solve(&problem);
  result.solver.solve_time_s = SecondsSince(t_solve);
  CopySolverSummary(summary, &result.solver);
  result.parameters = Solution(problem);
  if (options.cancel_requested != nullptr && options.cancel_requested->load()) {
    result.solver.usable = false;
    return finish(Failed(std::move(result), "cancelled"));
  }
  if (!result.solver.usable) {
    return finish(
        Failed(std::move(result), "solver ended without a usable solution: " + summary.message));
  }

  // Statistics, identifiability and covariance at the solution.
  result.residuals = batch::ComputeResidualStatistics(problem);
  const std::vector<SegmentScale> estimated_scales =
      options.metric ? std::vector<SegmentScale>{} : result.parameters.segment_scales;
  result.parameter_names = {"rot_x", "rot_y", "rot_z", "t_x", "t_y", "t_z", "tau"};
  for (std::string& name : ScaleParameterNames(estimated_scales)) {
    result.parameter_names.push_back(std::move(name));
  }
  // The covariance's time includes the marginal information, most of its cost.
  const Clock::time_point t_covariance = Clock::now();
  const std::optional<Eigen::MatrixXd> information = batch::CalibrationInformation(&problem);
  if (!information) {
    return finish(Failed(std::move(result),
                         "the camera trajectory is not determined by the poses (singular spline "
                         "information)"));
  }
  result.identifiability =
      AnalyzeIdentifiability(*information, estimated_scales, options.identifiability);
  if (std::optional<batch::Covariance> covariance = batch::InvertInformation(*information)) {
    result.covariance = std::move(covariance->covariance);
    result.stddev = std::move(covariance->stddev);
    result.has_covariance = result.covariance.allFinite();
  }
  result.solver.covariance_time_s = SecondsSince(t_covariance);

  // Verdict.
  if (problem.held != nullptr) ReportHeldDirections(*problem.held, &result);
  Judge(options, &result);
  return finish(std::move(result));
}

}  // namespace radcal::calib
