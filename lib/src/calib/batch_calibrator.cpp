#include "radcal/calib/batch_calibrator.hpp"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "radcal/calib/batch_rotation_manifold.hpp"
#include "radcal/calib/camera_segment.hpp"
#include "radcal/calib/held_direction_manifold.hpp"
#include "radcal/calib/residual_camera_pose.hpp"
#include "radcal/calib/residual_doppler.hpp"
#include "radcal/calib/residual_ego_velocity.hpp"
#include "radcal/calib/residual_extrinsic_prior.hpp"
#include "radcal/calib/residual_radar_span.hpp"
#include "radcal/geometry/quaternion.hpp"
#include "radcal/radar/ego_velocity_estimator.hpp"
#include "radcal/spline/pose_spline_fit.hpp"

namespace radcal::calib {
namespace {

// Ends a solve at its next iteration once the caller's flag is set (a daemon shutting down).
class CancellationCallback final : public ceres::IterationCallback {
 public:
  explicit CancellationCallback(const std::atomic<bool>* cancel) : cancel_(cancel) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return cancel_ != nullptr && cancel_->load() ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
  }

 private:
  const std::atomic<bool>* cancel_;
};

using Clock = std::chrono::steady_clock;

// Below this ratio of the smallest to the largest eigenvalue the information is treated as rank
// deficient (ceres::Covariance::Options::min_reciprocal_condition_number's default).
constexpr double kMinReciprocalConditionNumber = 1e-14;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

CalibrationResult Failed(CalibrationResult result, std::string message) {
  result.status = CalibrationStatus::kFailed;
  result.message = std::move(message);
  return result;
}

// Seconds with four decimals, for messages.
std::string Seconds(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.4f s", s);
  return buffer;
}

bool IsRotation(const Eigen::Matrix3d& R) {
  return R.allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
         R.determinant() > 0.0;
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

// sigma from the residuals of a least-squares fit: rms^2 = d sigma^2 (1 - params / rows) for d
// components per pose; the floor covers poses that the spline fits exactly.
double SigmaFromFit(double rms, std::size_t poses, std::size_t knots, double floor) {
  const double rows = 3.0 * static_cast<double>(poses);
  const double params = 3.0 * static_cast<double>(knots);
  if (rows <= params) return floor;
  return std::max(floor, rms / std::sqrt(3.0 * (1.0 - params / rows)));
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

// True if camera time `t` lies between two poses of the segment at most `max_gap` apart (or on
// a pose).
bool CameraSeesTime(const std::vector<StampedPose>& poses, const CameraSegment& run, Timestamp t,
                    Duration max_gap) {
  const auto begin = poses.begin() + static_cast<std::ptrdiff_t>(run.begin);
  const auto end = poses.begin() + static_cast<std::ptrdiff_t>(run.end);
  const auto next = std::lower_bound(
      begin, end, t, [](const StampedPose& pose, Timestamp time) { return pose.stamp < time; });
  if (next == end) return false;
  if (next->stamp == t) return true;
  if (next == begin) return false;
  return next->stamp - std::prev(next)->stamp <= max_gap;
}

// The radar residual blocks of the problem, kept for the statistics at the solution.
struct RadarBlock {
  const ceres::CostFunction* cost = nullptr;
  std::vector<double*> parameters;
  double* scale = nullptr;  // the scale of the frame's segment
};

// The unknowns of one scale segment: its spline's control points and its scale, with the fit that
// started them and the pose noise its residuals estimated.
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

// A camera residual block and what turns its whitened residual back into errors: a common sigma
// for the rotation-only and position-only blocks, the inverse square-root information for a
// whole-pose block (rotation rows first).
struct CameraBlock {
  enum class Kind { kRotation, kPosition, kPose };
  const ceres::CostFunction* cost = nullptr;
  std::vector<double*> parameters;
  Kind kind = Kind::kRotation;
  double sigma = 1.0;
  Eigen::Matrix<double, 6, 6> unwhiten = Eigen::Matrix<double, 6, 6>::Identity();
};

// L^T with L L^T = (covariance + floor)^-1 for a pose's own covariance, or nothing when the
// covariance is not usable (not finite, not positive definite). The floors keep a pose that
// claims near-perfect accuracy from outweighing everything else, as they do for the common sigma.
std::optional<Eigen::Matrix<double, 6, 6>> PoseSqrtInformation(
    const Eigen::Matrix<double, 6, 6>& covariance, const BatchCalibrationOptions& options) {
  if (!covariance.allFinite()) return std::nullopt;
  Eigen::Matrix<double, 6, 6> floored = 0.5 * (covariance + covariance.transpose());
  floored.diagonal().head<3>().array() +=
      options.camera_rotation_sigma_floor_rad * options.camera_rotation_sigma_floor_rad;
  floored.diagonal().tail<3>().array() +=
      options.camera_position_sigma_floor * options.camera_position_sigma_floor;
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> covariance_llt(floored);
  if (covariance_llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::Matrix<double, 6, 6> information =
      covariance_llt.solve(Eigen::Matrix<double, 6, 6>::Identity());
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> information_llt(information);
  if (information_llt.info() != Eigen::Success) return std::nullopt;
  return Eigen::Matrix<double, 6, 6>(information_llt.matrixU());
}

// Marginal information of the calibration blocks: H_cc - H_ck H_kk^-1 H_kc from the Jacobian at
// the solution (tangent space, robust loss applied). False if the trajectory block is singular.
bool MarginalInformation(ceres::Problem& problem, const std::vector<double*>& knot_blocks,
                         const std::vector<double*>& calib_blocks, Eigen::MatrixXd* information) {
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = knot_blocks;
  evaluate.parameter_blocks.insert(evaluate.parameter_blocks.end(), calib_blocks.begin(),
                                   calib_blocks.end());
  evaluate.num_threads = 1;
  ceres::CRSMatrix crs;
  if (!problem.Evaluate(evaluate, nullptr, nullptr, nullptr, &crs)) return false;
  int calib_size = 0;
  for (double* block : calib_blocks) calib_size += problem.ParameterBlockTangentSize(block);
  const int knot_size = crs.num_cols - calib_size;

  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(crs.values.size());
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[static_cast<std::size_t>(r)];
         k < crs.rows[static_cast<std::size_t>(r) + 1]; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      triplets.emplace_back(r, crs.cols[kk], crs.values[kk]);
    }
  }
  Eigen::SparseMatrix<double> J(crs.num_rows, crs.num_cols);
  J.setFromTriplets(triplets.begin(), triplets.end());
  // Not .pruned(): that switches Eigen to its pruning product, which took 0.3 s of a 60 s window's
  // 1 s; the explicit zeros the conservative product keeps cost the factorisation nothing.
  const Eigen::SparseMatrix<double> H = J.transpose() * J;
  const Eigen::SparseMatrix<double> H_kk = H.topLeftCorner(knot_size, knot_size);
  const Eigen::MatrixXd H_kc = Eigen::MatrixXd(H.topRightCorner(knot_size, calib_size));
  const Eigen::MatrixXd H_cc = Eigen::MatrixXd(H.bottomRightCorner(calib_size, calib_size));
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(H_kk);
  if (ldlt.info() != Eigen::Success) return false;
  const Eigen::MatrixXd X = ldlt.solve(H_kc);
  if (ldlt.info() != Eigen::Success || !X.allFinite()) return false;
  *information = H_cc - H_kc.transpose() * X;
  *information = (0.5 * (*information + information->transpose())).eval();
  return true;
}

// The information of the calibration blocks, solved with the held directions of `prior` left out
// of their tangents (held_direction_manifold.hpp), in the coordinates of parameter_names: the free
// part through the bases of the held planes, and each held direction with the prior's information
// alone. What the data seemed to say along a held direction, and its coupling to the rest, is
// dropped: it is the fit of the noise that holding the direction avoids.
Eigen::MatrixXd WithHeldDirections(const Eigen::MatrixXd& reduced, const ExtrinsicPrior& prior) {
  const Eigen::Index rotation = prior.hold_rotation_about ? 2 : 3;
  const Eigen::Index translation = prior.hold_translation_along ? 2 : 3;
  const Eigen::Index rest = reduced.rows() - rotation - translation;
  Eigen::MatrixXd basis = Eigen::MatrixXd::Zero(6 + rest, reduced.rows());
  if (prior.hold_rotation_about) {
    basis.block<3, 2>(0, 0) = OrthogonalPlaneBasis(*prior.hold_rotation_about);
  } else {
    basis.block<3, 3>(0, 0).setIdentity();
  }
  if (prior.hold_translation_along) {
    basis.block<3, 2>(3, rotation) = OrthogonalPlaneBasis(*prior.hold_translation_along);
  } else {
    basis.block<3, 3>(3, rotation).setIdentity();
  }
  basis.bottomRightCorner(rest, rest).setIdentity();
  Eigen::MatrixXd full = basis * reduced * basis.transpose();
  if (const auto& a = prior.hold_rotation_about) {
    full.block<3, 3>(0, 0) +=
        *a * a->transpose() / (prior.rotation_sigma_rad * prior.rotation_sigma_rad);
  }
  if (const auto& a = prior.hold_translation_along) {
    full.block<3, 3>(3, 3) +=
        *a * a->transpose() / (prior.translation_sigma_m * prior.translation_sigma_m);
  }
  return full;
}

// "camera (0.02, -0.99, 0.05)", for messages.
std::string CameraDirection(const Eigen::Vector3d& a) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "camera (%.2f, %.2f, %.2f)", a.x(), a.y(), a.z());
  return buffer;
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

  // --- Inputs -----------------------------------------------------------------------------
  std::string error;
  if (!options.IsValid(&error)) return Failed(std::move(result), "invalid options: " + error);
  const double window_s = options.time_offset_window_s;
  if (!IsRotation(initial_guess.T_cr.R) || !initial_guess.T_cr.t.allFinite()) {
    return Failed(std::move(result), "initial guess: T_cr must be finite with a rotation matrix");
  }
  if (!std::isfinite(initial_guess.time_offset_s) ||
      std::abs(initial_guess.time_offset_s) > window_s) {
    return Failed(std::move(result), "initial guess: time offset " +
                                         Seconds(initial_guess.time_offset_s) +
                                         " outside the window +-" + Seconds(window_s));
  }
  if (!options.metric && !(std::isfinite(initial_guess.scale) && initial_guess.scale > 0.0)) {
    return Failed(std::move(result), "initial guess: scale must be finite and > 0");
  }
  for (const SegmentScale& entry : initial_guess.segment_scales) {
    if (!options.metric && !(std::isfinite(entry.scale) && entry.scale > 0.0)) {
      return Failed(std::move(result), "initial guess: scale of segment " +
                                           std::to_string(entry.segment) +
                                           " must be finite and > 0");
    }
  }
  if (camera_poses.size() < 8) {
    return Failed(std::move(result), "camera poses: " + std::to_string(camera_poses.size()) +
                                         " given, at least 8 needed");
  }
  Result<std::vector<CameraSegment>> split = SplitCameraSegments(camera_poses);
  if (!split.ok()) return Failed(std::move(result), split.error().message);
  const std::vector<CameraSegment>& runs = *split;
  result.counts.camera_segments_total = runs.size();
  // A segment too short for a spline is dropped, not fatal, while another one remains; the only
  // segment of a single-segment source is checked as the whole input always was.
  std::vector<CameraSegment> kept_runs;
  std::string first_dropped;
  for (const CameraSegment& run : runs) {
    std::string why = CheckSegmentLength(camera_poses, run, options);
    if (why.empty()) {
      kept_runs.push_back(run);
      continue;
    }
    if (runs.size() == 1) return Failed(std::move(result), why);
    ++result.counts.camera_segments_dropped;
    result.counts.camera_poses_rejected += run.end - run.begin;
    if (first_dropped.empty()) first_dropped = "segment " + std::to_string(run.id) + ": " + why;
  }
  if (kept_runs.empty()) {
    return Failed(std::move(result),
                  "no camera segment is long enough for a spline (" + first_dropped + ")");
  }
  result.counts.camera_segments_used = kept_runs.size();
  if (radar_frames.size() < kMinRadarFrames) {
    return Failed(std::move(result), "radar: " + std::to_string(radar_frames.size()) +
                                         " frames given, at least " +
                                         std::to_string(kMinRadarFrames) + " needed");
  }

  // --- Camera spline pre-fit, one per segment ---------------------------------------------------
  spline::PoseSplineFitOptions fit_options;
  fit_options.dt = options.knot_spacing;
  if (options.camera_rotation_sigma_rad > 0.0) {
    fit_options.rotation_sigma_rad = options.camera_rotation_sigma_rad;
  }
  if (options.camera_position_sigma > 0.0) {
    fit_options.position_sigma_m = options.camera_position_sigma;
  }
  std::vector<SegmentProblem> segments;
  segments.reserve(kept_runs.size());
  for (const CameraSegment& run : kept_runs) {
    const std::vector<StampedPose> poses = run.Poses(camera_poses);
    Result<spline::PoseSplineFit<4>> fit = spline::FitPoseSpline<4>(poses, fit_options);
    if (!fit.ok()) {
      const std::string which =
          kept_runs.size() == 1 ? std::string() : " of segment " + std::to_string(run.id);
      return Failed(std::move(result),
                    "camera spline pre-fit" + which + ": " + fit.error().message);
    }
    SegmentProblem& segment = segments.emplace_back(run, std::move(*fit));
    const std::size_t num_knots = segment.fit.rotation.num_knots();
    // Each segment has its own units (and a tracker's noise may differ between its segments).
    segment.rotation_sigma = options.camera_rotation_sigma_rad > 0.0
                                 ? options.camera_rotation_sigma_rad
                                 : SigmaFromFit(segment.fit.summary.rms_rotation_rad, poses.size(),
                                                num_knots, options.camera_rotation_sigma_floor_rad);
    segment.position_sigma = options.camera_position_sigma > 0.0
                                 ? options.camera_position_sigma
                                 : SigmaFromFit(segment.fit.summary.rms_position_m, poses.size(),
                                                num_knots, options.camera_position_sigma_floor);
    segment.rotation_knots.resize(num_knots);
    segment.position_knots.resize(num_knots);
    for (std::size_t i = 0; i < num_knots; ++i) {
      const Eigen::Quaterniond q =
          geometry::QuaternionFromRotationMatrix<double>(segment.fit.rotation.knot(i));
      std::copy(q.coeffs().data(), q.coeffs().data() + 4, segment.rotation_knots[i].data());
      const Eigen::Vector3d& p = segment.fit.position.knot(i);
      std::copy(p.data(), p.data() + 3, segment.position_knots[i].data());
    }
    segment.scale_start =
        options.metric ? 1.0 : initial_guess.ScaleOf(segment.run.id).value_or(initial_guess.scale);
  }

  // --- Radar ego-velocity, and which segment each frame belongs to ---------------------------
  radar::EgoVelocityEstimator estimator(options.ego_velocity);
  std::vector<radar::EgoVelocityResult> estimates(radar_frames.size());
  std::vector<double> frame_sigmas;
  for (std::size_t k = 0; k < radar_frames.size(); ++k) {
    estimator.Estimate(radar_frames[k], &estimates[k]);
    if (estimates[k].status == radar::EgoVelocityStatus::kOk) {
      frame_sigmas.push_back(estimates[k].residual_sigma_mps);
    }
  }
  const double doppler_sigma = options.doppler_sigma_mps > 0.0
                                   ? options.doppler_sigma_mps
                                   : std::max(Median(frame_sigmas), 1e-3);

  const Duration window = DurationFromSeconds(window_s);
  // The segment whose spline covers every camera time a frame can reach: the offset may move
  // anywhere in the window, and a residual can only see one segment's trajectory and scale.
  const auto owner_of = [&segments, window](const RadarFrame& frame) -> SegmentProblem* {
    const Timestamp lo = frame.stamp - window;
    const Timestamp hi = frame.stamp + window;
    for (SegmentProblem& segment : segments) {
      if (!(lo < segment.fit.rotation.t0()) && hi < segment.fit.rotation.end_time()) {
        return &segment;
      }
    }
    return nullptr;
  };
  for (std::size_t k = 0; k < radar_frames.size(); ++k) {
    if (!radar::HasEstimate(estimates[k].status)) continue;
    if (SegmentProblem* owner = owner_of(radar_frames[k])) ++owner->radar_frames;
  }
  // A segment that no radar frame sees has a scale nothing determines: dropped, while another
  // segment has frames (a single segment goes on to the radar check below, which names the cause).
  const auto without_radar = [](const SegmentProblem& segment) {
    return segment.radar_frames == 0;
  };
  if (segments.size() > 1 && !std::all_of(segments.begin(), segments.end(), without_radar)) {
    for (const SegmentProblem& segment : segments) {
      if (!without_radar(segment)) continue;
      ++result.counts.camera_segments_dropped;
      result.counts.camera_poses_rejected += segment.run.end - segment.run.begin;
    }
    segments.erase(std::remove_if(segments.begin(), segments.end(), without_radar), segments.end());
    result.counts.camera_segments_used = segments.size();
  }

  // --- Parameters ---------------------------------------------------------------------------
  std::array<double, 4> q_cr;
  {
    const Eigen::Quaterniond q =
        geometry::QuaternionFromRotationMatrix<double>(initial_guess.T_cr.R);
    std::copy(q.coeffs().data(), q.coeffs().data() + 4, q_cr.data());
  }
  std::array<double, 3> t_cr = {initial_guess.T_cr.t.x(), initial_guess.T_cr.t.y(),
                                initial_guess.T_cr.t.z()};
  double tau = initial_guess.time_offset_s;
  // One scale block per segment, in an array that does not move once the problem holds it.
  std::vector<double> scales;
  scales.reserve(segments.size());
  for (SegmentProblem& segment : segments)
    segment.scale = &scales.emplace_back(segment.scale_start);

  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::EigenQuaternionManifold knot_manifold;
  RotationVectorQuaternionManifold extrinsic_manifold;
  // Directions only the prior determines keep their start (ExtrinsicPrior::hold_*).
  const ExtrinsicPrior* held =
      options.prior && (options.prior->hold_rotation_about || options.prior->hold_translation_along)
          ? &*options.prior
          : nullptr;
  std::optional<HeldAxisRotationManifold> held_rotation_manifold;
  std::optional<HeldDirectionTranslationManifold> held_translation_manifold;
  if (held != nullptr && held->hold_rotation_about) {
    held_rotation_manifold.emplace(
        new HeldAxisRotationPlus{OrthogonalPlaneBasis(*held->hold_rotation_about)});
  }
  if (held != nullptr && held->hold_translation_along) {
    held_translation_manifold.emplace(
        new HeldDirectionTranslationPlus{OrthogonalPlaneBasis(*held->hold_translation_along)});
  }
  ceres::HuberLoss camera_rotation_loss(options.camera_huber_sigmas);
  ceres::HuberLoss camera_position_loss(options.camera_huber_sigmas);
  // A whole-pose block has 6 whitened components: 1.25 x the threshold of the 3-component blocks
  // cuts the same tail of its chi-square (3 sigmas: 2.9 % of inliers for 3 and for 6 components).
  ceres::HuberLoss camera_pose_loss(1.25 * options.camera_huber_sigmas);
  ceres::HuberLoss ego_velocity_loss(options.ego_velocity_huber_sigmas);

  for (SegmentProblem& segment : segments) {
    for (std::size_t i = 0; i < segment.rotation_knots.size(); ++i) {
      problem.AddParameterBlock(segment.rotation_knots[i].data(), 4, &knot_manifold);
      problem.AddParameterBlock(segment.position_knots[i].data(), 3);
    }
  }
  problem.AddParameterBlock(q_cr.data(), 4,
                            held_rotation_manifold
                                ? static_cast<ceres::Manifold*>(&*held_rotation_manifold)
                                : &extrinsic_manifold);
  if (held_translation_manifold) {
    problem.AddParameterBlock(t_cr.data(), 3, &*held_translation_manifold);
  } else {
    problem.AddParameterBlock(t_cr.data(), 3);
  }
  problem.AddParameterBlock(&tau, 1);
  problem.SetParameterLowerBound(&tau, 0, -window_s);
  problem.SetParameterUpperBound(&tau, 0, window_s);
  for (SegmentProblem& segment : segments) {
    problem.AddParameterBlock(segment.scale, 1);
    if (options.metric) {
      problem.SetParameterBlockConstant(segment.scale);
    } else {
      problem.SetParameterLowerBound(segment.scale, 0, 1e-3 * segment.scale_start);
    }
  }

  // --- Camera residuals ---------------------------------------------------------------------
  std::vector<CameraBlock> camera_blocks;
  camera_blocks.reserve(2 * camera_poses.size());
  for (SegmentProblem& segment : segments) {
    const spline::So3Spline<4>& rotation_fit = segment.fit.rotation;
    const spline::KnotGrid& grid = rotation_fit.grid();
    const double inv_dt = grid.inv_dt_s();
    const std::size_t num_spline_segments = rotation_fit.num_segments();
    std::vector<int> poses_per_spline_segment(num_spline_segments, 0);
    for (std::size_t i = segment.run.begin; i < segment.run.end; ++i) {
      const StampedPose& pose = camera_poses[i];
      if (!rotation_fit.Contains(pose.stamp)) {
        ++result.counts.camera_poses_rejected;
        continue;
      }
      const spline::SegmentPosition seg = grid.Locate(pose.stamp);
      ++poses_per_spline_segment[seg.index];
      std::vector<double*> q_blocks, p_blocks;
      for (std::size_t j = 0; j < 4; ++j) {
        q_blocks.push_back(segment.rotation_knots[seg.index + j].data());
        p_blocks.push_back(segment.position_knots[seg.index + j].data());
      }
      const Eigen::Matrix3d R_wc_meas = pose.q_world_body.normalized().toRotationMatrix();
      const std::optional<Eigen::Matrix<double, 6, 6>> sqrt_information =
          pose.covariance ? PoseSqrtInformation(*pose.covariance, options) : std::nullopt;
      if (sqrt_information) {
        std::vector<double*> blocks = q_blocks;
        blocks.insert(blocks.end(), p_blocks.begin(), p_blocks.end());
        ceres::CostFunction* pose_cost = CameraPoseResidual::Create(
            R_wc_meas, pose.p_world_body, seg.u, inv_dt, *sqrt_information);
        problem.AddResidualBlock(pose_cost, &camera_pose_loss, blocks);
        camera_blocks.push_back(
            {pose_cost, blocks, CameraBlock::Kind::kPose, 1.0, sqrt_information->inverse()});
      } else {
        ceres::CostFunction* rotation_cost =
            CameraRotationResidual::Create(R_wc_meas, seg.u, inv_dt, segment.rotation_sigma);
        ceres::CostFunction* position_cost = CameraPositionResidual::Create(
            pose.p_world_body, seg.u, inv_dt, segment.position_sigma);
        problem.AddResidualBlock(rotation_cost, &camera_rotation_loss, q_blocks);
        problem.AddResidualBlock(position_cost, &camera_position_loss, p_blocks);
        camera_blocks.push_back({rotation_cost, q_blocks, CameraBlock::Kind::kRotation,
                                 segment.rotation_sigma, Eigen::Matrix<double, 6, 6>::Identity()});
        camera_blocks.push_back({position_cost, p_blocks, CameraBlock::Kind::kPosition,
                                 segment.position_sigma, Eigen::Matrix<double, 6, 6>::Identity()});
      }
      ++result.counts.camera_poses_used;
    }
    // Camera gaps: the same weak acceleration prior as the pre-fit, on the same spline segments.
    for (std::size_t s = 0; s < num_spline_segments; ++s) {
      if (poses_per_spline_segment[s] >= fit_options.min_poses_per_segment) continue;
      std::vector<double*> blocks;
      for (std::size_t j = 0; j < 4; ++j) blocks.push_back(segment.rotation_knots[s + j].data());
      for (std::size_t j = 0; j < 4; ++j) blocks.push_back(segment.position_knots[s + j].data());
      problem.AddResidualBlock(
          SplineAccelerationPrior::Create(inv_dt, fit_options.angular_acceleration_sigma_radps2,
                                          fit_options.linear_acceleration_sigma_mps2),
          nullptr, blocks);
    }
  }

  // --- Radar residuals ----------------------------------------------------------------------
  const Duration tau_start = DurationFromSeconds(initial_guess.time_offset_s);
  const Duration max_camera_gap = DurationFromSeconds(options.max_camera_gap_s);
  const Timestamp first_begin = segments.front().fit.rotation.t0();
  const Timestamp last_end = segments.back().fit.rotation.end_time();
  std::vector<RadarBlock> radar_blocks;
  radar_blocks.reserve(radar_frames.size());
  for (std::size_t k = 0; k < radar_frames.size(); ++k) {
    const RadarFrame& frame = radar_frames[k];
    const radar::EgoVelocityResult& estimate = estimates[k];
    const Timestamp lo = frame.stamp - window;
    const Timestamp hi = frame.stamp + window;
    SegmentProblem* owner = owner_of(frame);
    if (!radar::HasEstimate(estimate.status) || owner == nullptr) {
      if (radar::HasEstimate(estimate.status) && frame.stamp >= first_begin &&
          frame.stamp < last_end) {
        ++result.counts.radar_frames_between_segments;
      }
      ++result.counts.radar_frames_rejected;
      result.counts.detections_rejected += frame.points.size();
      continue;
    }
    if (!CameraSeesTime(camera_poses, owner->run, frame.stamp + tau_start, max_camera_gap)) {
      ++result.counts.radar_frames_in_camera_gaps;
      ++result.counts.radar_frames_rejected;
      result.counts.detections_rejected += frame.points.size();
      continue;
    }
    const spline::KnotGrid& grid = owner->fit.rotation.grid();
    const std::size_t seg_lo = grid.Locate(lo).index;
    const std::size_t seg_hi = grid.Locate(hi).index;
    const int span_knots = static_cast<int>(seg_hi - seg_lo) + 4;
    const spline::CeresSplineHelper<4> span(grid.KnotTime(seg_lo), options.knot_spacing,
                                            span_knots);
    ceres::CostFunction* cost = nullptr;
    ceres::LossFunction* loss = nullptr;
    std::size_t used = 0;
    if (options.radar_residual == RadarResidualKind::kEgoVelocity) {
      cost = EgoVelocityResidual::Create(estimate, frame.stamp, span);
      loss = &ego_velocity_loss;
      used = estimate.inlier_count;
    } else {
      DopplerResidual model;
      model.sigma_mps = doppler_sigma;
      model.cauchy_sigmas = options.doppler_cauchy_sigmas;
      for (std::size_t i = 0; i < frame.points.size(); ++i) {
        const RadarPoint& p = frame.points[i];
        const Eigen::Vector3d xyz(static_cast<double>(p.x_m), static_cast<double>(p.y_m),
                                  static_cast<double>(p.z_m));
        const double range = xyz.norm();
        if (options.doppler_use_inliers_only && estimate.inlier_mask[i] == 0) continue;
        if (!xyz.allFinite() || !std::isfinite(p.doppler_mps) || range < 1e-3) continue;
        model.directions.push_back(xyz / range);
        model.doppler_mps.push_back(static_cast<double>(p.doppler_mps));
      }
      used = model.size();
      // The angle noise of the ego-velocity options; a planar frame has no elevation to be wrong.
      model.CorrectForAngleNoise({0.0, options.ego_velocity.azimuth_sigma_rad,
                                  estimate.planar ? 0.0 : options.ego_velocity.elevation_sigma_rad},
                                 estimate.v_r_mps);
      if (used >= 4) cost = DopplerResidual::Create(std::move(model), frame.stamp, span);
    }
    if (cost == nullptr) {
      ++result.counts.radar_frames_rejected;
      result.counts.detections_rejected += frame.points.size();
      continue;
    }
    RadarBlock block;
    block.cost = cost;
    block.scale = owner->scale;
    for (int j = 0; j < span_knots; ++j) {
      block.parameters.push_back(
          owner->rotation_knots[seg_lo + static_cast<std::size_t>(j)].data());
    }
    for (int j = 0; j < span_knots; ++j) {
      block.parameters.push_back(
          owner->position_knots[seg_lo + static_cast<std::size_t>(j)].data());
    }
    block.parameters.insert(block.parameters.end(), {q_cr.data(), t_cr.data(), &tau, block.scale});
    problem.AddResidualBlock(cost, loss, block.parameters);
    radar_blocks.push_back(std::move(block));
    ++result.counts.radar_frames_used;
    result.counts.detections_used += used;
    result.counts.detections_rejected += frame.points.size() - used;
  }
  if (radar_blocks.size() < kMinRadarFrames) {
    return Failed(std::move(result),
                  "radar: " + std::to_string(radar_blocks.size()) +
                      " frames with an ego-velocity estimate inside the camera poses' time span "
                      "(+- the time-offset window), at least " +
                      std::to_string(kMinRadarFrames) + " needed");
  }

  if (options.prior) {
    problem.AddResidualBlock(
        ExtrinsicPriorResidual::Create(options.prior->T_cr, options.prior->translation_sigma_m,
                                       options.prior->rotation_sigma_rad),
        nullptr, q_cr.data(), t_cr.data());
  }

  // --- Solve --------------------------------------------------------------------------------
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.num_threads = options.num_threads;
  // A relative cost decrease below 1e-7 ends the solve. The cost of a window is about half its
  // number of whitened residuals (~5e4 for 60 s), so what is left to gain is below ~0.005: a step
  // of at most ~0.1 standard deviation in any parameter. 1e-9 took two more iterations (0.2 s of
  // a 60 s window) that moved the answer by 2 % of its stddev.
  solver_options.function_tolerance = 1e-7;
  solver_options.parameter_tolerance = 1e-10;
  solver_options.logging_type = ceres::SILENT;
  // The bounds on tau and s are enforced by projection; the projected line search that Ceres
  // would add for bounded problems doubles the Jacobian evaluations without a better step.
  solver_options.max_num_line_search_step_size_iterations = 0;
  CancellationCallback cancellation(options.cancel_requested);
  if (options.cancel_requested != nullptr) solver_options.callbacks.push_back(&cancellation);
  ceres::Solver::Summary summary;
  const Clock::time_point t_solve = Clock::now();
  ceres::Solve(solver_options, &problem, &summary);
  result.solver.solve_time_s = SecondsSince(t_solve);
  result.solver.usable = summary.IsSolutionUsable();
  result.solver.termination = ceres::TerminationTypeToString(summary.termination_type);
  result.solver.iterations = static_cast<int>(summary.iterations.size());
  result.solver.initial_cost = summary.initial_cost;
  result.solver.final_cost = summary.final_cost;

  {
    Eigen::Map<Eigen::Quaterniond> q(q_cr.data());
    q.normalize();
    result.parameters.T_cr.R = geometry::RotationMatrixFromQuaternion<double>(q);
    result.parameters.T_cr.t = Eigen::Vector3d(t_cr[0], t_cr[1], t_cr[2]);
    result.parameters.time_offset_s = tau;
    result.parameters.scale = *segments.front().scale;
    for (const SegmentProblem& segment : segments) {
      result.parameters.segment_scales.push_back({segment.run.id, *segment.scale});
    }
  }
  if (options.cancel_requested != nullptr && options.cancel_requested->load()) {
    result.solver.usable = false;
    result.solver.total_time_s = SecondsSince(t_start);
    return Failed(std::move(result), "cancelled");
  }
  if (!result.solver.usable) {
    result.solver.total_time_s = SecondsSince(t_start);
    return Failed(std::move(result), "solver ended without a usable solution: " + summary.message);
  }

  // --- Residual statistics ------------------------------------------------------------------
  {
    double whitened_sq = 0.0, raw_sq = 0.0;
    std::size_t whitened_n = 0, raw_n = 0;
    for (const RadarBlock& block : radar_blocks) {
      CameraMotion<double> motion;
      if (options.radar_residual == RadarResidualKind::kEgoVelocity) {
        const auto* cost =
            static_cast<const RadarSpanCostFunction<EgoVelocityResidual>*>(block.cost);
        if (!cost->Motion(block.parameters.data(), &motion)) continue;
        const Eigen::Vector3d e =
            PredictRadarVelocity(q_cr.data(), t_cr.data(), block.scale, motion) -
            cost->model().v_r_mps;
        const Eigen::Vector3d w = cost->model().sqrt_information * e;
        whitened_sq += w.squaredNorm();
        whitened_n += 3;
        raw_sq += e.squaredNorm();
        raw_n += 3;
      } else {
        const auto* cost = static_cast<const RadarSpanCostFunction<DopplerResidual>*>(block.cost);
        if (!cost->Motion(block.parameters.data(), &motion)) continue;
        const DopplerResidual& model = cost->model();
        const Eigen::VectorXd e =
            model.RawResiduals(PredictRadarVelocity(q_cr.data(), t_cr.data(), block.scale, motion));
        raw_sq += e.squaredNorm();
        raw_n += static_cast<std::size_t>(e.size());
        whitened_sq += e.squaredNorm() / (model.sigma_mps * model.sigma_mps);
        whitened_n += static_cast<std::size_t>(e.size());
        result.residuals.radar_detections_beyond_3_sigma +=
            static_cast<std::size_t>((e.array().abs() > 3.0 * model.sigma_mps).count());
      }
    }
    if (whitened_n > 0) {
      result.residuals.radar_whitened_rms =
          std::sqrt(whitened_sq / static_cast<double>(whitened_n));
    }
    if (raw_n > 0) result.residuals.radar_rms_mps = std::sqrt(raw_sq / static_cast<double>(raw_n));
    double rotation_sq = 0.0, position_sq = 0.0;
    std::size_t rotation_n = 0, position_n = 0;
    for (const CameraBlock& block : camera_blocks) {
      Eigen::Matrix<double, 6, 1> r = Eigen::Matrix<double, 6, 1>::Zero();
      if (!block.cost->Evaluate(block.parameters.data(), r.data(), nullptr)) continue;
      switch (block.kind) {
        case CameraBlock::Kind::kRotation:
          rotation_sq += r.head<3>().squaredNorm() * block.sigma * block.sigma;
          ++rotation_n;
          break;
        case CameraBlock::Kind::kPosition:
          position_sq += r.head<3>().squaredNorm() * block.sigma * block.sigma;
          ++position_n;
          break;
        case CameraBlock::Kind::kPose: {
          const Eigen::Matrix<double, 6, 1> e = block.unwhiten * r;
          rotation_sq += e.head<3>().squaredNorm();
          position_sq += e.tail<3>().squaredNorm();
          ++rotation_n;
          ++position_n;
          break;
        }
      }
    }
    if (rotation_n > 0) {
      result.residuals.camera_rotation_rms_rad =
          std::sqrt(rotation_sq / static_cast<double>(rotation_n));
    }
    if (position_n > 0) {
      result.residuals.camera_position_rms =
          std::sqrt(position_sq / static_cast<double>(position_n));
    }
  }

  // --- Identifiability and covariance -------------------------------------------------------
  std::vector<double*> knot_blocks;
  for (SegmentProblem& segment : segments) {
    for (auto& q : segment.rotation_knots) knot_blocks.push_back(q.data());
    for (auto& p : segment.position_knots) knot_blocks.push_back(p.data());
  }
  std::vector<double*> calib_blocks = {q_cr.data(), t_cr.data(), &tau};
  std::vector<SegmentScale> estimated_scales;
  if (!options.metric) {
    for (SegmentProblem& segment : segments) calib_blocks.push_back(segment.scale);
    estimated_scales = result.parameters.segment_scales;
  }
  result.parameter_names = {"rot_x", "rot_y", "rot_z", "t_x", "t_y", "t_z", "tau"};
  for (std::string& name : ScaleParameterNames(estimated_scales)) {
    result.parameter_names.push_back(std::move(name));
  }

  // The covariance's time includes the marginal information, most of its cost.
  const Clock::time_point t_covariance = Clock::now();
  Eigen::MatrixXd information;
  if (!MarginalInformation(problem, knot_blocks, calib_blocks, &information)) {
    result.solver.total_time_s = SecondsSince(t_start);
    return Failed(std::move(result),
                  "the camera trajectory is not determined by the poses (singular spline "
                  "information)");
  }
  if (held != nullptr) information = WithHeldDirections(information, *held);
  result.identifiability =
      AnalyzeIdentifiability(information, estimated_scales, options.identifiability);

  // The marginal covariance of the calibration blocks is the inverse of their marginal
  // information (the Schur complement above is exactly the inverse of the calibration block of
  // (J^T J)^-1), so it costs one small dense inverse instead of a second factorisation of the
  // whole problem as ceres::Covariance would do. Rank is judged as ceres::Covariance does by
  // default: reciprocal condition number above 1e-14.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(information);
  const double largest = eigen.eigenvalues().maxCoeff();
  if (eigen.info() == Eigen::Success && largest > 0.0 &&
      eigen.eigenvalues().minCoeff() > kMinReciprocalConditionNumber * largest) {
    result.covariance = eigen.eigenvectors() * eigen.eigenvalues().cwiseInverse().asDiagonal() *
                        eigen.eigenvectors().transpose();
    result.covariance = (0.5 * (result.covariance + result.covariance.transpose())).eval();
    result.stddev = result.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
    result.has_covariance = result.covariance.allFinite();
  }
  result.solver.covariance_time_s = SecondsSince(t_covariance);

  // --- Verdict ------------------------------------------------------------------------------
  result.status = CalibrationStatus::kOk;
  if (held != nullptr) {
    if (held->hold_rotation_about) {
      result.held_at_prior.push_back("rotation about " +
                                     CameraDirection(*held->hold_rotation_about));
      result.held_directions.push_back(
          {HeldDirection::Kind::kRotation, held->hold_rotation_about->normalized()});
    }
    if (held->hold_translation_along) {
      result.held_at_prior.push_back("translation along " +
                                     CameraDirection(*held->hold_translation_along));
      result.held_directions.push_back(
          {HeldDirection::Kind::kTranslation, held->hold_translation_along->normalized()});
    }
    std::string held_list;
    for (const std::string& direction : result.held_at_prior) {
      held_list += (held_list.empty() ? "" : " and ") + direction;
    }
    result.message = held_list + " taken from the prior: the motion does not show them";
  }
  if (!result.identifiability.identifiable) {
    result.status = CalibrationStatus::kDegenerate;
    result.message = result.identifiability.description;
  } else if (!result.has_covariance) {
    result.status = CalibrationStatus::kDegenerate;
    result.message = "the covariance of the calibration is rank deficient";
  } else {
    const double tau_sigma = result.stddev[6];
    if (std::abs(tau) > window_s - std::max(3.0 * tau_sigma, 1e-3 * window_s)) {
      result.status = CalibrationStatus::kDegenerate;
      result.message = "time offset " + Seconds(tau) + " at the edge of the search window +-" +
                       Seconds(window_s) + ": widen the window";
    }
  }
  result.solver.total_time_s = SecondsSince(t_start);
  return result;
}

}  // namespace radcal::calib
