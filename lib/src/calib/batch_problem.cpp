#include "batch_problem.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "radcal/calib/residual_extrinsic_prior.hpp"
#include "radcal/geometry/quaternion.hpp"
#include "radcal/radar/ego_velocity_estimator.hpp"

namespace radcal::calib::batch {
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

// sigma from the residuals of a least-squares fit: rms^2 = d sigma^2 (1 - params / rows) for d
// components per pose; the floor covers poses that the spline fits exactly.
double SigmaFromFit(double rms, std::size_t poses, std::size_t knots, double floor) {
  const double rows = 3.0 * static_cast<double>(poses);
  const double params = 3.0 * static_cast<double>(knots);
  if (rows <= params) return floor;
  return std::max(floor, rms / std::sqrt(3.0 * (1.0 - params / rows)));
}

ceres::Problem::Options ProblemOptions() {
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return problem_options;
}

}  // namespace

std::string Seconds(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.4f s", s);
  return buffer;
}

spline::PoseSplineFitOptions PrefitOptions(const BatchCalibrationOptions& options) {
  spline::PoseSplineFitOptions fit_options;
  fit_options.dt = options.knot_spacing;
  if (options.camera_rotation_sigma_rad > 0.0) {
    fit_options.rotation_sigma_rad = options.camera_rotation_sigma_rad;
  }
  if (options.camera_position_sigma > 0.0) {
    fit_options.position_sigma_m = options.camera_position_sigma;
  }
  return fit_options;
}

std::string PrefitSegments(const std::vector<StampedPose>& camera_poses,
                           const std::vector<CameraSegment>& kept_runs,
                           const CalibrationParameters& initial_guess,
                           const BatchCalibrationOptions& options,
                           std::vector<SegmentProblem>* segments) {
  const spline::PoseSplineFitOptions fit_options = PrefitOptions(options);
  segments->reserve(kept_runs.size());
  for (const CameraSegment& run : kept_runs) {
    const std::vector<StampedPose> poses = run.Poses(camera_poses);
    Result<spline::PoseSplineFit<4>> fit = spline::FitPoseSpline<4>(poses, fit_options);
    if (!fit.ok()) {
      const std::string which =
          kept_runs.size() == 1 ? std::string() : " of segment " + std::to_string(run.id);
      return "camera spline pre-fit" + which + ": " + fit.error().message;
    }
    SegmentProblem& segment = segments->emplace_back(run, std::move(*fit));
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
  return {};
}

RadarEstimates EstimateRadarVelocities(const std::vector<RadarFrame>& radar_frames,
                                       const BatchCalibrationOptions& options) {
  radar::EgoVelocityEstimator estimator(options.ego_velocity);
  RadarEstimates estimates;
  estimates.frames.resize(radar_frames.size());
  for (std::size_t k = 0; k < radar_frames.size(); ++k) {
    estimator.Estimate(radar_frames[k], &estimates.frames[k]);
  }
  return estimates;
}

SegmentProblem* OwnerOf(std::vector<SegmentProblem>& segments, const RadarFrame& frame,
                        Duration window) {
  const Timestamp lo = frame.stamp - window;
  const Timestamp hi = frame.stamp + window;
  for (SegmentProblem& segment : segments) {
    if (!(lo < segment.fit.rotation.t0()) && hi < segment.fit.rotation.end_time()) {
      return &segment;
    }
  }
  return nullptr;
}

void DropSegmentsWithoutRadar(const std::vector<RadarFrame>& radar_frames,
                              const RadarEstimates& estimates, Duration window,
                              std::vector<SegmentProblem>* segments, DataCounts* counts) {
  for (std::size_t k = 0; k < radar_frames.size(); ++k) {
    if (!radar::HasEstimate(estimates.frames[k].status)) continue;
    if (SegmentProblem* owner = OwnerOf(*segments, radar_frames[k], window)) ++owner->radar_frames;
  }
  // A single segment goes on to the radar check of AddRadarResiduals' caller, which names the
  // cause; several are dropped only while another one has frames.
  const auto without_radar = [](const SegmentProblem& segment) {
    return segment.radar_frames == 0;
  };
  if (segments->size() < 2 || std::all_of(segments->begin(), segments->end(), without_radar)) {
    return;
  }
  for (const SegmentProblem& segment : *segments) {
    if (!without_radar(segment)) continue;
    ++counts->camera_segments_dropped;
    counts->camera_poses_rejected += segment.run.end - segment.run.begin;
  }
  segments->erase(std::remove_if(segments->begin(), segments->end(), without_radar),
                  segments->end());
  counts->camera_segments_used = segments->size();
}

BatchProblem::BatchProblem(const BatchCalibrationOptions& batch_options,
                           const CalibrationParameters& initial_guess,
                           std::vector<SegmentProblem> kept)
    : options(batch_options),
      segments(std::move(kept)),
      camera_rotation_loss(batch_options.camera_huber_sigmas),
      camera_position_loss(batch_options.camera_huber_sigmas),
      // A whole-pose block has 6 whitened components: 1.25 x the threshold of the 3-component
      // blocks cuts the same tail of its chi-square (3 sigmas: 2.9 % of inliers for 3 and for 6
      // components).
      camera_pose_loss(1.25 * batch_options.camera_huber_sigmas),
      ego_velocity_loss(batch_options.ego_velocity_huber_sigmas),
      problem(ProblemOptions()) {
  const Eigen::Quaterniond q = geometry::QuaternionFromRotationMatrix<double>(initial_guess.T_cr.R);
  std::copy(q.coeffs().data(), q.coeffs().data() + 4, q_cr.data());
  t_cr = {initial_guess.T_cr.t.x(), initial_guess.T_cr.t.y(), initial_guess.T_cr.t.z()};
  tau = initial_guess.time_offset_s;
  scales.reserve(segments.size());
  for (SegmentProblem& segment : segments)
    segment.scale = &scales.emplace_back(segment.scale_start);

  // Directions only the prior determines keep their start (ExtrinsicPrior::hold_*).
  if (options.prior &&
      (options.prior->hold_rotation_about || options.prior->hold_translation_along)) {
    held = &*options.prior;
  }
  if (held != nullptr && held->hold_rotation_about) {
    held_rotation_manifold.emplace(
        new HeldAxisRotationPlus{OrthogonalPlaneBasis(*held->hold_rotation_about)});
  }
  if (held != nullptr && held->hold_translation_along) {
    held_translation_manifold.emplace(
        new HeldDirectionTranslationPlus{OrthogonalPlaneBasis(*held->hold_translation_along)});
  }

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
  const double window_s = options.time_offset_window_s;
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
}

std::vector<double*> BatchProblem::CalibrationBlocks(bool metric) {
  std::vector<double*> blocks = {q_cr.data(), t_cr.data(), &tau};
  if (!metric) {
    for (SegmentProblem& segment : segments) blocks.push_back(segment.scale);
  }
  return blocks;
}

std::vector<double*> BatchProblem::KnotBlocks() {
  std::vector<double*> blocks;
  for (SegmentProblem& segment : segments) {
    for (auto& q : segment.rotation_knots) blocks.push_back(q.data());
    for (auto& p : segment.position_knots) blocks.push_back(p.data());
  }
  return blocks;
}

void AddExtrinsicPrior(BatchProblem* batch) {
  const std::optional<ExtrinsicPrior>& prior = batch->options.prior;
  if (!prior) return;
  batch->problem.AddResidualBlock(
      ExtrinsicPriorResidual::Create(prior->T_cr, prior->translation_sigma_m,
                                     prior->rotation_sigma_rad),
      nullptr, batch->q_cr.data(), batch->t_cr.data());
}

ceres::Solver::Summary Solve(BatchProblem* batch) {
  const BatchCalibrationOptions& options = batch->options;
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
  ceres::Solve(solver_options, &batch->problem, &summary);
  return summary;
}

}  // namespace radcal::calib::batch
