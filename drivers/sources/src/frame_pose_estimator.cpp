#include "radcal/sources/frame_pose_estimator.hpp"

#include <opencv2/imgproc.hpp>
#include <utility>

#include "radcal/fiducial/chessboard_tracker.hpp"

namespace radcal::sources {

namespace {

StampedPose ToStampedPose(Timestamp stamp, const geometry::SE3<double>& T_wc) {
  StampedPose pose;
  pose.stamp = stamp;
  pose.q_world_body = Eigen::Quaterniond(T_wc.R).normalized();
  pose.p_world_body = T_wc.t;
  return pose;
}

FrameOutcome FromFiducial(const fiducial::FiducialPose& fiducial_pose, Timestamp stamp) {
  if (!fiducial_pose.ok()) return {std::nullopt, fiducial::ToString(fiducial_pose.status)};
  StampedPose pose = ToStampedPose(stamp, fiducial_pose.T_wc);
  // Same layout as StampedPose::covariance: [left rotation error in w; position error in w].
  pose.covariance = fiducial_pose.covariance;
  return {pose, {}};
}

class ChessboardPoses final : public FramePoseEstimator {
 public:
  ChessboardPoses(const camera::CameraModel& camera, const fiducial::ChessboardOptions& options)
      : FramePoseEstimator(FramePoseMode::kChessboard),
        tracker_(fiducial::ChessboardPoseEstimator(camera, options)) {}

 private:
  FrameOutcome Estimate(const cv::Mat& gray, Timestamp stamp) override {
    return FromFiducial(tracker_.Track(gray), stamp);
  }
  fiducial::ChessboardTracker tracker_;
};

class AprilTagPoses final : public FramePoseEstimator {
 public:
  explicit AprilTagPoses(fiducial::AprilTagPoseEstimator detector)
      : FramePoseEstimator(FramePoseMode::kAprilTag), detector_(std::move(detector)) {}

 private:
  FrameOutcome Estimate(const cv::Mat& gray, Timestamp stamp) override {
    return FromFiducial(detector_.Estimate(gray), stamp);
  }
  fiducial::AprilTagPoseEstimator detector_;
};

class OdometryPoses final : public FramePoseEstimator {
 public:
  OdometryPoses(const camera::CameraModel& camera, const vo::VoOptions& options)
      : FramePoseEstimator(FramePoseMode::kVo), odometry_(camera, options) {}
  const vo::VisualOdometry* odometry() const override { return &odometry_; }

 private:
  FrameOutcome Estimate(const cv::Mat& gray, Timestamp stamp) override {
    const vo::VoFrameResult result = odometry_.ProcessFrame(gray, stamp);
    if (result.HasPose()) {
      StampedPose pose = ToStampedPose(result.stamp, *result.T_wc);
      pose.segment = static_cast<std::uint32_t>(result.segment_id);
      return {pose, {}};
    }
    const char* category = result.status == vo::VoFrameStatus::kLost       ? "lost_tracking"
                           : result.status == vo::VoFrameStatus::kRejected ? "rejected"
                                                                           : "initialising";
    return {std::nullopt, std::string(category) + ": " + vo::ToString(result.reason)};
  }
  vo::VisualOdometry odometry_;
};

}  // namespace

const char* ToString(FramePoseMode mode) {
  switch (mode) {
    case FramePoseMode::kVo:
      return "vo";
    case FramePoseMode::kChessboard:
      return "chessboard";
    case FramePoseMode::kAprilTag:
      return "apriltag";
  }
  return "?";
}

std::optional<cv::Mat> ToGray(const cv::Mat& image) {
  if (image.empty() || image.depth() != CV_8U) return std::nullopt;
  cv::Mat gray;
  switch (image.channels()) {
    case 1:
      return image;
    case 3:
      cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
      return gray;
    case 4:
      cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
      return gray;
    default:
      return std::nullopt;
  }
}

Result<std::unique_ptr<FramePoseEstimator>> FramePoseEstimator::Create(
    const camera::CameraModel& camera, const FramePoseOptions& options) {
  if (std::string why; !camera.IsValid(&why)) {
    return Error{ErrorCode::kInvalidArgument, "intrinsics: " + why};
  }
  switch (options.mode) {
    case FramePoseMode::kChessboard:
      if (std::string why; !options.chessboard.IsValid(&why)) {
        return Error{ErrorCode::kInvalidArgument, "chessboard: " + why};
      }
      return std::unique_ptr<FramePoseEstimator>(
          std::make_unique<ChessboardPoses>(camera, options.chessboard));
    case FramePoseMode::kAprilTag: {
      Result<fiducial::AprilTagPoseEstimator> created =
          fiducial::AprilTagPoseEstimator::Create(camera, options.apriltag);
      if (!created.ok()) return created.error();
      return std::unique_ptr<FramePoseEstimator>(
          std::make_unique<AprilTagPoses>(std::move(*created)));
    }
    case FramePoseMode::kVo:
      break;
  }
  return std::unique_ptr<FramePoseEstimator>(std::make_unique<OdometryPoses>(camera, options.vo));
}

FrameOutcome FramePoseEstimator::Process(const cv::Mat& image, Timestamp stamp) {
  const std::optional<cv::Mat> gray = ToGray(image);
  if (!gray) return {std::nullopt, "corrupt_frame"};
  return Estimate(*gray, stamp);
}

}  // namespace radcal::sources
