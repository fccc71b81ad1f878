// The radar residuals of the batch problem. The ego-velocity kind's RadarSpanCostFunction is
// instantiated here, the Doppler kind's in batch_doppler_residual.cpp.
#include <algorithm>
#include <iterator>
#include <vector>

#include "batch_problem.hpp"
#include "radcal/calib/residual_ego_velocity.hpp"

namespace radcal::calib::batch {
namespace {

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

void Reject(const RadarFrame& frame, DataCounts* counts) {
  ++counts->radar_frames_rejected;
  counts->detections_rejected += frame.points.size();
}

}  // namespace

void AddRadarResiduals(const std::vector<RadarFrame>& radar_frames,
                       const std::vector<StampedPose>& camera_poses,
                       const RadarEstimates& estimates, const CalibrationParameters& initial_guess,
                       BatchProblem* batch, DataCounts* counts) {
  const BatchCalibrationOptions& options = batch->options;
  const Duration window = DurationFromSeconds(options.time_offset_window_s);
  const Duration tau_start = DurationFromSeconds(initial_guess.time_offset_s);
  const Duration max_camera_gap = DurationFromSeconds(options.max_camera_gap_s);
  const Timestamp first_begin = batch->segments.front().fit.rotation.t0();
  const Timestamp last_end = batch->segments.back().fit.rotation.end_time();
  batch->radar_blocks.reserve(radar_frames.size());
  for (std::size_t k = 0; k < radar_frames.size(); ++k) {
    const RadarFrame& frame = radar_frames[k];
    const radar::EgoVelocityResult& estimate = estimates.frames[k];
    SegmentProblem* owner = OwnerOf(batch->segments, frame, window);
    if (!radar::HasEstimate(estimate.status) || owner == nullptr) {
      if (radar::HasEstimate(estimate.status) && frame.stamp >= first_begin &&
          frame.stamp < last_end) {
        ++counts->radar_frames_between_segments;
      }
      Reject(frame, counts);
      continue;
    }
    if (!CameraSeesTime(camera_poses, owner->run, frame.stamp + tau_start, max_camera_gap)) {
      ++counts->radar_frames_in_camera_gaps;
      Reject(frame, counts);
      continue;
    }
    // The control points that cover the frame's stamp +- the window.
    const spline::KnotGrid& grid = owner->fit.rotation.grid();
    const std::size_t seg_lo = grid.Locate(frame.stamp - window).index;
    const std::size_t seg_hi = grid.Locate(frame.stamp + window).index;
    const int span_knots = static_cast<int>(seg_hi - seg_lo) + 4;
    const spline::CeresSplineHelper<4> span(grid.KnotTime(seg_lo), options.knot_spacing,
                                            span_knots);
    ceres::CostFunction* cost = nullptr;
    ceres::LossFunction* loss = nullptr;
    std::size_t used = 0;
    if (options.radar_residual == RadarResidualKind::kEgoVelocity) {
      cost = EgoVelocityResidual::Create(estimate, frame.stamp, span);
      loss = &batch->ego_velocity_loss;
      used = estimate.inlier_count;
    } else {
      cost = CreateDopplerCost(frame, estimate, options, span, &used);
    }
    if (cost == nullptr) {
      Reject(frame, counts);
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
    block.parameters.insert(block.parameters.end(),
                            {batch->q_cr.data(), batch->t_cr.data(), &batch->tau, block.scale});
    batch->problem.AddResidualBlock(cost, loss, block.parameters);
    batch->radar_blocks.push_back(std::move(block));
    ++counts->radar_frames_used;
    counts->detections_used += used;
    counts->detections_rejected += frame.points.size() - used;
  }
}

}  // namespace radcal::calib::batch
