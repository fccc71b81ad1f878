// ChessboardTracker: chessboard poses along an image sequence, searching near the last board.
//
// findChessboardCornersSB costs in proportion to the pixels it searches, and from one frame to the
// next a board moves little. So once the board has been found, the next frame is searched only in
// the last board's bounding box, moved by the last frame-to-frame motion of its centre and widened
// by 1.5 corner spacings (the white border and the outer squares the detector needs) plus that
// motion again (a margin for acceleration). When the board is not found there, the whole image is
// searched before the frame is given up, so tracking never loses a board that a single-frame
// search would find; it only costs more on that frame. Corners are refined on the whole image
// either way, so a tracked pose equals the single-frame pose of ChessboardPoseEstimator.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "radcal/fiducial/chessboard_pose_estimator.hpp"
#include "radcal/fiducial/fiducial_pose.hpp"

namespace radcal::fiducial {

struct ChessboardTrackerCounters {
  std::uint64_t frames = 0;
  /// Frames whose board was found in the region around the last one.
  std::uint64_t found_near_last = 0;
  /// Frames that needed a whole-image search (no board before, or not found near the last one).
  std::uint64_t whole_image_searches = 0;
  /// Frames with a pose.
  std::uint64_t poses = 0;
};

class ChessboardTracker {
 public:
  explicit ChessboardTracker(ChessboardPoseEstimator estimator);

  /// The pose in this frame (see ChessboardPoseEstimator::Estimate for the image contract).
  FiducialPose Track(const cv::Mat& image);

  /// Forget the last board: the next frame is searched whole (e.g. after a gap in the stream).
  void Reset();

  /// Where the next frame will be searched first; empty when it will be searched whole.
  std::optional<cv::Rect> NextSearchRegion() const;

  const ChessboardTrackerCounters& counters() const { return counters_; }
  const ChessboardPoseEstimator& estimator() const { return estimator_; }

 private:
  ChessboardPoseEstimator estimator_;
  ChessboardTrackerCounters counters_;
  /// Corners of the last frame, empty if it had no board.
  std::vector<Eigen::Vector2d> last_corners_px_;
  /// Motion of the corners' centroid from the frame before to the last one [px].
  Eigen::Vector2d last_motion_px_ = Eigen::Vector2d::Zero();
};

}  // namespace radcal::fiducial
