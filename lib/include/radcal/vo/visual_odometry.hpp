// VisualOdometry: frame-by-frame targetless monocular odometry, T_wc up to one scale per segment.
//
// Push a grey image with its stamp, get a VoFrameResult: a pose, or the reason there is none. The
// pipeline per frame:
//   1. reject unusable frames (empty, wrong size or type, constant, stamp not increasing): they
//      are counted and skipped, the state is untouched, so a corrupt frame costs one frame;
//   2. follow the feature tracks with KLT (FeatureTracker) and undistort the tracked POINTS
//      through the camera model (never the image);
//   3. initialising: once the tracks moved far enough from the reference frame, a five-point
//      essential matrix with a parallax check (two_view_initializer.hpp) creates the first two
//      keyframes and the map, and a new segment begins;
//      tracking: PnP RANSAC + LM against the map points (pnp_pose.hpp); too few tracks or inliers,
//      or a failed PnP, is a loss of tracking: the map is dropped and the next frame starts a new
//      initialisation (whose segment gets a new id, since its scale is unrelated to the last);
//   4. keyframe when the tracks moved far enough, too many map points were lost, or after a
//      maximum interval: triangulate new points from the oldest window keyframe that saw them,
//      bundle-adjust the window (window_bundle_adjuster.hpp), replenish corners in empty cells.
// Everything runs in the calling thread; one instance per camera, not thread safe.
#pragma once

#include <cstddef>
#include <opencv2/core.hpp>
#include <optional>
#include <unordered_map>
#include <vector>

#include "radcal/camera/camera_model.hpp"
#include "radcal/core/time.hpp"
#include "radcal/vo/feature_tracker.hpp"
#include "radcal/vo/vo_frame_result.hpp"
#include "radcal/vo/vo_map.hpp"
#include "radcal/vo/vo_options.hpp"

namespace radcal::vo {

/// What happened so far, for logs and summaries.
struct VoCounters {
  std::size_t frames = 0;           // every ProcessFrame call
  std::size_t frames_rejected = 0;  // kRejected results
  std::size_t frames_tracked = 0;   // results with a pose
  std::size_t frames_initialising = 0;
  std::size_t tracking_losses = 0;  // kLost results
  std::size_t segments = 0;         // successful (re)initialisations
  std::size_t keyframes = 0;
};

class VisualOdometry {
 public:
  /// camera.IsValid() and options.IsValid() must hold (check them first for outside input).
  VisualOdometry(const camera::CameraModel& camera, const VoOptions& options);

  VoFrameResult ProcessFrame(const cv::Mat& image, Timestamp stamp);

  const VoCounters& counters() const { return counters_; }
  const VoOptions& options() const { return options_; }

 private:
  enum class State { kInitialising, kTracking };

  std::optional<VoFrameReason> CheckFrame(const cv::Mat& image, Timestamp stamp) const;
  void UndistortTracks();
  VoFrameResult Initialise(Timestamp stamp);
  VoFrameResult TrackPose(Timestamp stamp);
  VoFrameResult Lost(Timestamp stamp, VoFrameReason reason);
  void StartReference(Timestamp stamp);
  bool NeedKeyframe(std::size_t tracked_points) const;
  void InsertKeyframe(Timestamp stamp, VoFrameResult* result);
  void TriangulateNewPoints();
  double MedianDisplacementPx(const std::unordered_map<TrackId, Eigen::Vector2d>& reference) const;
  static VoFrameResult NoPose(Timestamp stamp, VoFrameStatus status, VoFrameReason reason);

  camera::CameraModel camera_;
  VoOptions options_;
  double focal_px_ = 0.0;
  FeatureTracker tracker_;
  std::vector<cv::Point2f> normalised_cv_;
  std::vector<Eigen::Vector2d> normalised_;  // of tracker_'s tracks, NaN where undistortion failed

  State state_ = State::kInitialising;
  std::optional<Timestamp> last_stamp_;
  // Initialising: the reference frame's normalised observations.
  std::unordered_map<TrackId, Eigen::Vector2d> reference_;
  Timestamp reference_stamp_;
  // Tracking.
  VoMap map_;
  geometry::SE3<double> T_cw_;  // of the last tracked frame
  int frames_since_keyframe_ = 0;
  std::size_t keyframe_tracked_points_ = 0;
  int segment_id_ = -1;
  VoCounters counters_;
};

}  // namespace radcal::vo
