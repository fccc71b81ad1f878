// FramePoseEstimator: camera frames in, camera poses T_wc out, by targetless visual odometry or a
// fiducial, the one place where radcal turns images into egomotion (`radcal camera-poses` offline,
// radcald's frame sources live).
//
// Each frame ends in exactly one of two ways, a pose or a reason, so that a caller counts why
// frames gave none instead of filling the gap with a guess. The world and scale of the poses
// depend on the mode:
//   chessboard, apriltag  the target's frame, in metres (scale 1), all poses in segment 0, with
//                         the PnP covariance;
//   vo                    the camera frame of a segment's first keyframe, in the segment's own
//                         unknown scale; every re-initialisation after a loss of tracking starts a
//                         new segment.
// The estimator keeps its state from frame to frame (tracking, the odometry's map): one per
// stream of frames, fed in stamp order.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>

#include "radcal/camera/camera_model.hpp"
#include "radcal/core/result.hpp"
#include "radcal/core/stamped_pose.hpp"
#include "radcal/core/time.hpp"
#include "radcal/fiducial/apriltag_pose_estimator.hpp"
#include "radcal/fiducial/chessboard_pose_estimator.hpp"
#include "radcal/vo/visual_odometry.hpp"

namespace radcal::sources {

enum class FramePoseMode { kVo, kChessboard, kAprilTag };

/// "vo", "chessboard", "apriltag".
const char* ToString(FramePoseMode mode);

struct FramePoseOptions {
  FramePoseMode mode = FramePoseMode::kVo;
  fiducial::ChessboardOptions chessboard;  // kChessboard
  fiducial::AprilTagOptions apriltag;      // kAprilTag
  vo::VoOptions vo;                        // kVo
};

/// One frame's outcome: a pose, or the reason for its absence ("lost_tracking: ...",
/// "corrupt_frame", a fiducial status).
struct FrameOutcome {
  std::optional<StampedPose> pose;
  std::string reason;
};

/// 8-bit gray of an 8-bit 1, 3 (BGR) or 4 (BGRA) channel image; nullopt for anything else. The
/// odometry and the detectors work on intensity only.
std::optional<cv::Mat> ToGray(const cv::Mat& image);

class FramePoseEstimator {
 public:
  /// Errors: kInvalidArgument for intrinsics or options the mode's estimator refuses.
  static Result<std::unique_ptr<FramePoseEstimator>> Create(const camera::CameraModel& camera,
                                                            const FramePoseOptions& options);
  virtual ~FramePoseEstimator() = default;

  /// The pose of a frame (any 8-bit image with 1, 3 or 4 channels) taken at `stamp`.
  FrameOutcome Process(const cv::Mat& image, Timestamp stamp);

  FramePoseMode mode() const { return mode_; }
  /// The odometry, for its counters; null in the fiducial modes.
  virtual const vo::VisualOdometry* odometry() const { return nullptr; }

 protected:
  explicit FramePoseEstimator(FramePoseMode mode) : mode_(mode) {}
  virtual FrameOutcome Estimate(const cv::Mat& gray, Timestamp stamp) = 0;

 private:
  FramePoseMode mode_;
};

}  // namespace radcal::sources
