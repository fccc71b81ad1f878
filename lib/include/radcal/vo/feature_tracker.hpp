// FeatureTracker: KLT feature tracks with a forward-backward check and grid replenishment.
//
// Tracks are followed from frame to frame with pyramidal Lucas-Kanade (cv::calcOpticalFlowPyrLK).
// LK converges to some local minimum even when the patch left the view or landed on a repeated
// texture, so every track is also followed back from the new frame to the old one and kept only if
// it returns to where it started (Kalal et al. 2010): a cheap test that catches most drift. Each
// frame's pyramid (with its derivatives) is built once and serves both directions and, as the
// previous frame, the next call.
//
// New corners are added only in the cells of a grid that hold no live track, at the strongest
// minimum-eigenvalue response (Shi-Tomasi) of the cell, so the tracks stay spread over the image.
// A cell whose best response is below an absolute floor gets nothing: a blank or occluded view
// yields no corners instead of noise. Track ids increase and are never reused.
//
// A track is kept only while its KLT window lies inside the image (the same margin that new corners
// keep): a window over the edge fits the border extension and biases the position.
//
// The tracker sees distorted pixels only; undistortion of the tracked points is the caller's job.
#pragma once

#include <cstddef>
#include <opencv2/core.hpp>
#include <vector>

#include "radcal/vo/vo_map.hpp"
#include "radcal/vo/vo_options.hpp"

namespace radcal::vo {

class FeatureTracker {
 public:
  /// Uses the tracking fields of `options`, which must be valid.
  explicit FeatureTracker(const VoOptions& options);

  /// Follows the live tracks from the previous image into `image` (CV_8UC1, the same size every
  /// call) and drops the tracks that fail. The first call only stores the image.
  void Track(const cv::Mat& image);

  /// Adds corners of the last tracked image in the grid cells without a track. Returns how many.
  std::size_t Replenish();

  /// Keeps track i iff keep[i]; keep.size() == size().
  void Filter(const std::vector<bool>& keep);

  /// Forgets every track (the image stays, so Replenish can start again from it).
  void ClearTracks();

  std::size_t size() const { return ids_.size(); }
  const std::vector<TrackId>& ids() const { return ids_; }
  const std::vector<cv::Point2f>& pixels() const { return pixels_; }

 private:
  VoOptions options_;
  std::vector<cv::Mat> pyramid_;  // of the last tracked image, with derivatives
  cv::Mat image_;                 // its base level
  std::vector<TrackId> ids_;
  std::vector<cv::Point2f> pixels_;
  TrackId next_id_ = 0;
  // Scratch buffers reused between frames.
  std::vector<cv::Mat> next_pyramid_;
  std::vector<cv::Point2f> forward_, backward_;
  std::vector<unsigned char> status_forward_, status_backward_;
  std::vector<float> errors_;
  cv::Mat eigenvalues_;
  std::vector<cv::Point2f> refine_;
};

}  // namespace radcal::vo
