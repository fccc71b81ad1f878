#include "radcal/vo/visual_odometry.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "radcal/core/median.hpp"
#include "radcal/vo/pnp_pose.hpp"
#include "radcal/vo/triangulation.hpp"
#include "radcal/vo/two_view_initializer.hpp"
#include "radcal/vo/window_bundle_adjuster.hpp"

namespace radcal::vo {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

VoFrameReason ToReason(TwoViewFailure failure) {
  switch (failure) {
    case TwoViewFailure::kTooFewCorrespondences:
      return VoFrameReason::kTooFewFeatures;
    case TwoViewFailure::kLowParallax:
      return VoFrameReason::kLowParallax;
    case TwoViewFailure::kEssentialFailed:
    case TwoViewFailure::kNone:
      break;
  }
  return VoFrameReason::kEssentialFailed;
}

}  // namespace

VisualOdometry::VisualOdometry(const camera::CameraModel& camera, const VoOptions& options)
    : camera_(camera),
      options_(options),
      focal_px_(std::sqrt(camera.fx_px * camera.fy_px)),
      tracker_(options) {
  assert(camera.IsValid(nullptr));
  assert(options.IsValid(nullptr));
}

VoFrameResult VisualOdometry::ProcessFrame(const cv::Mat& image, Timestamp stamp) {
  ++counters_.frames;
  if (const std::optional<VoFrameReason> rejected = CheckFrame(image, stamp)) {
    ++counters_.frames_rejected;
    VoFrameResult result;
    result.stamp = stamp;
    result.status = VoFrameStatus::kRejected;
    result.reason = *rejected;
    return result;
  }
  last_stamp_ = stamp;
  tracker_.Track(image);
  UndistortTracks();
  VoFrameResult result = state_ == State::kInitialising ? Initialise(stamp) : TrackPose(stamp);
  result.quality.tracked_features = tracker_.size();
  if (result.HasPose()) ++counters_.frames_tracked;
  if (result.status == VoFrameStatus::kInitialising) ++counters_.frames_initialising;
  return result;
}

std::optional<VoFrameReason> VisualOdometry::CheckFrame(const cv::Mat& image,
                                                        Timestamp stamp) const {
  if (image.empty()) return VoFrameReason::kEmptyFrame;
  if (image.type() != CV_8UC1) return VoFrameReason::kWrongType;
  if (image.cols != camera_.width_px || image.rows != camera_.height_px) {
    return VoFrameReason::kWrongSize;
  }
  double lowest = 0.0;
  double highest = 0.0;
  cv::minMaxLoc(image, &lowest, &highest);
  if (lowest == highest) return VoFrameReason::kConstantFrame;
  if (last_stamp_ && stamp <= *last_stamp_) return VoFrameReason::kNonMonotonicTime;
  return std::nullopt;
}

void VisualOdometry::UndistortTracks() {
  camera_.UndistortPoints(tracker_.pixels(), &normalised_cv_);
  std::vector<bool> keep(normalised_cv_.size());
  bool all = true;
  for (std::size_t i = 0; i < normalised_cv_.size(); ++i) {
    keep[i] = std::isfinite(normalised_cv_[i].x) && std::isfinite(normalised_cv_[i].y);
    all = all && keep[i];
  }
  if (!all) {
    tracker_.Filter(keep);
    std::erase_if(normalised_cv_,
                  [](const cv::Point2f& x) { return !(std::isfinite(x.x) && std::isfinite(x.y)); });
  }
  normalised_.resize(normalised_cv_.size());
  for (std::size_t i = 0; i < normalised_cv_.size(); ++i) {
    normalised_[i] = Eigen::Vector2d(static_cast<double>(normalised_cv_[i].x),
                                     static_cast<double>(normalised_cv_[i].y));
  }
}

VoFrameResult VisualOdometry::NoPose(Timestamp stamp, VoFrameStatus status, VoFrameReason reason) {
  VoFrameResult result;
  result.stamp = stamp;
  result.status = status;
  result.reason = reason;
  return result;
}

void VisualOdometry::StartReference(Timestamp stamp) {
  tracker_.Replenish();
  UndistortTracks();
  reference_.clear();
  for (std::size_t i = 0; i < tracker_.size(); ++i) reference_[tracker_.ids()[i]] = normalised_[i];
  reference_stamp_ = stamp;
}

double VisualOdometry::MedianDisplacementPx(
    const std::unordered_map<TrackId, Eigen::Vector2d>& reference) const {
  std::vector<double> displacement;
  displacement.reserve(tracker_.size());
  for (std::size_t i = 0; i < tracker_.size(); ++i) {
    const auto it = reference.find(tracker_.ids()[i]);
    if (it != reference.end()) displacement.push_back((normalised_[i] - it->second).norm());
  }
  return focal_px_ * Median(std::move(displacement));
}

VoFrameResult VisualOdometry::Initialise(Timestamp stamp) {
  const auto min_tracks = static_cast<std::size_t>(options_.init_min_tracks);
  std::vector<Eigen::Vector2d> x_0;
  std::vector<Eigen::Vector2d> x_1;
  std::vector<TrackId> ids;
  for (std::size_t i = 0; i < tracker_.size(); ++i) {
    const auto it = reference_.find(tracker_.ids()[i]);
    if (it == reference_.end()) continue;
    x_0.push_back(it->second);
    x_1.push_back(normalised_[i]);
    ids.push_back(tracker_.ids()[i]);
  }
  if (ids.size() < min_tracks) {
    // No reference yet, or it lost too many tracks: this frame becomes the reference.
    StartReference(stamp);
    const bool enough = reference_.size() >= min_tracks;
    if (!enough) reference_.clear();
    return NoPose(stamp, VoFrameStatus::kInitialising,
                  enough ? VoFrameReason::kReferenceFrame : VoFrameReason::kTooFewFeatures);
  }
  if (MedianDisplacementPx(reference_) < options_.init_min_displacement_px) {
    return NoPose(stamp, VoFrameStatus::kInitialising, VoFrameReason::kInsufficientMotion);
  }
  TwoViewOptions two_view;
  two_view.focal_px = focal_px_;
  two_view.essential_threshold_px = options_.essential_threshold_px;
  two_view.essential_confidence = options_.essential_confidence;
  two_view.min_points = options_.init_min_points;
  two_view.min_median_parallax_rad = options_.init_min_parallax_deg * kRadPerDeg;
  two_view.min_point_parallax_rad = options_.triangulation_min_parallax_deg * kRadPerDeg;
  two_view.max_point_error_px = options_.triangulation_max_error_px;
  TwoViewFailure failure = TwoViewFailure::kNone;
  const std::optional<TwoViewGeometry> geometry = InitialiseTwoView(x_0, x_1, two_view, &failure);
  if (!geometry) return NoPose(stamp, VoFrameStatus::kInitialising, ToReason(failure));

  // The segment's world frame is the reference camera; its scale puts the two keyframes one unit
  // apart.
  map_.Clear();
  Keyframe first;
  first.stamp = reference_stamp_;
  first.observations = reference_;
  map_.keyframes.push_back(std::move(first));
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (geometry->p_0[i]) map_.points[ids[i]].p_w = *geometry->p_0[i];
  }
  T_cw_ = geometry->T_10;
  reference_.clear();
  state_ = State::kTracking;
  segment_id_ = static_cast<int>(counters_.segments++);
  VoFrameResult result;
  result.stamp = stamp;
  result.status = VoFrameStatus::kTracking;
  result.segment_id = segment_id_;
  InsertKeyframe(stamp, &result);
  return result;
}

VoFrameResult VisualOdometry::Lost(Timestamp stamp, VoFrameReason reason) {
  ++counters_.tracking_losses;
  state_ = State::kInitialising;
  map_.Clear();
  // The frame that lost tracking is often still a good image: it becomes the new reference.
  StartReference(stamp);
  if (reference_.size() < static_cast<std::size_t>(options_.init_min_tracks)) reference_.clear();
  return NoPose(stamp, VoFrameStatus::kLost, reason);
}

VoFrameResult VisualOdometry::TrackPose(Timestamp stamp) {
  std::vector<Eigen::Vector3d> p_w;
  std::vector<Eigen::Vector2d> x_c;
  std::vector<std::size_t> track_index;
  for (std::size_t i = 0; i < tracker_.size(); ++i) {
    const auto point = map_.points.find(tracker_.ids()[i]);
    if (point == map_.points.end()) continue;
    p_w.push_back(point->second.p_w);
    x_c.push_back(normalised_[i]);
    track_index.push_back(i);
  }
  if (p_w.size() < static_cast<std::size_t>(options_.min_tracked_points)) {
    return Lost(stamp, VoFrameReason::kTooFewTracks);
  }
  PnpOptions pnp_options;
  pnp_options.focal_px = focal_px_;
  pnp_options.threshold_px = options_.pnp_threshold_px;
  pnp_options.ransac_iterations = options_.pnp_ransac_iterations;
  const std::optional<PnpPose> pnp = EstimatePosePnp(p_w, x_c, pnp_options);
  if (!pnp) return Lost(stamp, VoFrameReason::kPnpFailed);
  if (pnp->inliers.size() < static_cast<std::size_t>(options_.min_pnp_inliers)) {
    return Lost(stamp, VoFrameReason::kTooFewInliers);
  }
  // Tracks whose map point the pose does not explain have drifted (or their point is wrong):
  // both are better dropped than kept for the next frame.
  std::vector<bool> keep(tracker_.size(), true);
  for (const std::size_t i : track_index) keep[i] = false;
  for (const int inlier : pnp->inliers) keep[track_index[static_cast<std::size_t>(inlier)]] = true;
  tracker_.Filter(keep);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < keep.size(); ++i) {
    if (keep[i]) normalised_[kept++] = normalised_[i];
  }
  normalised_.resize(kept);

  T_cw_ = pnp->T_cw;
  ++frames_since_keyframe_;
  VoFrameResult result;
  result.stamp = stamp;
  result.status = VoFrameStatus::kTracking;
  result.segment_id = segment_id_;
  result.quality.tracked_map_points = pnp->inliers.size();
  result.quality.inliers = pnp->inliers.size();
  result.quality.reprojection_rms_px = pnp->rms_px;
  if (NeedKeyframe(pnp->inliers.size())) {
    InsertKeyframe(stamp, &result);
  } else {
    result.T_wc = T_cw_.Inverse();
  }
  return result;
}

bool VisualOdometry::NeedKeyframe(std::size_t tracked_points) const {
  if (frames_since_keyframe_ >= options_.keyframe_max_interval_frames) return true;
  if (static_cast<double>(tracked_points) <
      options_.keyframe_min_tracked_fraction * static_cast<double>(keyframe_tracked_points_)) {
    return true;
  }
  return MedianDisplacementPx(map_.keyframes.back().observations) >=
         options_.keyframe_min_displacement_px;
}

void VisualOdometry::InsertKeyframe(Timestamp stamp, VoFrameResult* result) {
  Keyframe keyframe;
  keyframe.stamp = stamp;
  keyframe.T_cw = T_cw_;
  for (std::size_t i = 0; i < tracker_.size(); ++i) {
    keyframe.observations[tracker_.ids()[i]] = normalised_[i];
  }
  map_.keyframes.push_back(std::move(keyframe));
  while (map_.keyframes.size() > static_cast<std::size_t>(options_.window_keyframes)) {
    map_.PopOldestKeyframe();
  }
  TriangulateNewPoints();

  WindowBundleAdjustmentOptions ba;
  ba.focal_px = focal_px_;
  ba.max_iterations = options_.ba_max_iterations;
  ba.huber_px = options_.ba_huber_px;
  ba.outlier_px = options_.ba_outlier_px;
  if (const std::optional<WindowBundleAdjustmentSummary> summary = AdjustWindow(ba, &map_)) {
    T_cw_ = map_.keyframes.back().T_cw;
    result->quality.inliers = summary->observations - summary->removed_observations;
    result->quality.reprojection_rms_px = summary->rms_px;
  }
  result->T_wc = T_cw_.Inverse();
  result->keyframe = true;

  // New corners join the keyframe, so that the next keyframes can triangulate them from here.
  tracker_.Replenish();
  UndistortTracks();
  Keyframe& newest = map_.keyframes.back();
  for (std::size_t i = 0; i < tracker_.size(); ++i) {
    newest.observations[tracker_.ids()[i]] = normalised_[i];
  }
  std::size_t tracked_points = 0;
  for (const TrackId id : tracker_.ids()) tracked_points += map_.points.contains(id) ? 1 : 0;
  result->quality.tracked_map_points = tracked_points;
  keyframe_tracked_points_ = tracked_points;
  frames_since_keyframe_ = 0;
  ++counters_.keyframes;
}

void VisualOdometry::TriangulateNewPoints() {
  const Keyframe& newest = map_.keyframes.back();
  const TriangulationGate gate{options_.triangulation_min_parallax_deg * kRadPerDeg,
                               options_.triangulation_max_error_px / focal_px_};
  for (const auto& [id, x_newest] : newest.observations) {
    if (map_.points.contains(id)) continue;
    // The oldest keyframe that saw the track gives the longest baseline.
    for (std::size_t k = 0; k + 1 < map_.keyframes.size(); ++k) {
      const auto anchor = map_.keyframes[k].observations.find(id);
      if (anchor == map_.keyframes[k].observations.end()) continue;
      const std::optional<TriangulatedPoint> point =
          TriangulatePoint(map_.keyframes[k].T_cw, anchor->second, newest.T_cw, x_newest, gate);
      if (point) map_.points[id].p_w = point->p_w;
      break;
    }
  }
}

}  // namespace radcal::vo
