#include "radcal/vo/feature_tracker.hpp"

#include <algorithm>
#include <cassert>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace radcal::vo {
namespace {

// Shi-Tomasi block and Sobel aperture (goodFeaturesToTrack's defaults).
constexpr int kCornerBlockSize = 3;
constexpr int kCornerSobelAperture = 3;

}  // namespace

FeatureTracker::FeatureTracker(const VoOptions& options) : options_(options) {
  assert(options.IsValid(nullptr));
}

void FeatureTracker::Track(const cv::Mat& image) {
  assert(image.type() == CV_8UC1);
  assert(image_.empty() || image.size() == image_.size());
  const cv::Size window(options_.klt_window_px, options_.klt_window_px);
  cv::buildOpticalFlowPyramid(image, next_pyramid_, window, options_.klt_pyramid_levels, true);
  if (!pixels_.empty()) {
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                    options_.klt_max_iterations, 0.01);
    forward_ = pixels_;  // initial guess: no motion
    cv::calcOpticalFlowPyrLK(pyramid_, next_pyramid_, pixels_, forward_, status_forward_, errors_,
                             window, options_.klt_pyramid_levels, criteria,
                             cv::OPTFLOW_USE_INITIAL_FLOW);
    backward_ = pixels_;  // the backward pass starts where the track began
    cv::calcOpticalFlowPyrLK(next_pyramid_, pyramid_, forward_, backward_, status_backward_,
                             errors_, window, options_.klt_pyramid_levels, criteria,
                             cv::OPTFLOW_USE_INITIAL_FLOW);
    const double max_sq = options_.forward_backward_max_px * options_.forward_backward_max_px;
    // A track whose window reaches past the image edge is fitted partly to the border extension.
    const auto margin = static_cast<float>(options_.klt_window_px / 2);
    const float max_x = static_cast<float>(image.cols - 1) - margin;
    const float max_y = static_cast<float>(image.rows - 1) - margin;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < pixels_.size(); ++i) {
      const cv::Point2f& p = forward_[i];
      const cv::Point2f d = backward_[i] - pixels_[i];
      const bool ok = status_forward_[i] != 0 && status_backward_[i] != 0 &&
                      static_cast<double>(d.dot(d)) <= max_sq && p.x >= margin && p.y >= margin &&
                      p.x <= max_x && p.y <= max_y;
      if (!ok) continue;
      ids_[kept] = ids_[i];
      pixels_[kept] = p;
      ++kept;
    }
    ids_.resize(kept);
    pixels_.resize(kept);
  }
  std::swap(pyramid_, next_pyramid_);
  image_ = pyramid_.front();
}

std::size_t FeatureTracker::Replenish() {
  if (image_.empty()) return 0;
  const int cols = options_.grid_cols;
  const int rows = options_.grid_rows;
  const int width = image_.cols;
  const int height = image_.rows;
  const auto cell_of = [&](const cv::Point2f& p) {
    const int cx = std::clamp(static_cast<int>(p.x) * cols / width, 0, cols - 1);
    const int cy = std::clamp(static_cast<int>(p.y) * rows / height, 0, rows - 1);
    return cy * cols + cx;
  };
  std::vector<std::vector<cv::Point2f>> occupants(static_cast<std::size_t>(cols * rows));
  for (const cv::Point2f& p : pixels_) occupants[static_cast<std::size_t>(cell_of(p))].push_back(p);
  if (std::all_of(occupants.begin(), occupants.end(), [](const auto& c) { return !c.empty(); })) {
    return 0;
  }

  cv::cornerMinEigenVal(image_, eigenvalues_, kCornerBlockSize, kCornerSobelAperture);
  double strongest = 0.0;
  cv::minMaxLoc(eigenvalues_, nullptr, &strongest);
  const double floor = std::max(options_.min_corner_response, options_.corner_quality * strongest);
  // Corners too close to the image edge cannot be tracked with a full KLT window.
  const int margin = options_.klt_window_px / 2;
  const double min_distance_sq = options_.corner_min_distance_px * options_.corner_min_distance_px;
  const cv::TermCriteria subpixel_criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10,
                                           0.03);
  refine_.resize(1);
  std::size_t added = 0;
  for (int cy = 0; cy < rows; ++cy) {
    for (int cx = 0; cx < cols; ++cx) {
      if (!occupants[static_cast<std::size_t>(cy * cols + cx)].empty()) continue;
      const int x0 = std::max(cx * width / cols, margin);
      const int y0 = std::max(cy * height / rows, margin);
      const int x1 = std::min((cx + 1) * width / cols, width - margin);
      const int y1 = std::min((cy + 1) * height / rows, height - margin);
      if (x1 <= x0 || y1 <= y0) continue;
      double best = 0.0;
      cv::Point best_at;
      cv::minMaxLoc(eigenvalues_(cv::Rect(x0, y0, x1 - x0, y1 - y0)), nullptr, &best, nullptr,
                    &best_at);
      if (best < floor) continue;
      cv::Point2f corner(static_cast<float>(x0 + best_at.x), static_cast<float>(y0 + best_at.y));
      // Sub-pixel position, so that KLT starts from where the corner really is; a corner refined
      // across its cell's border stays put, so the cell it fills is the cell it is counted in.
      refine_[0] = corner;
      cv::cornerSubPix(image_, refine_, cv::Size(3, 3), cv::Size(-1, -1), subpixel_criteria);
      if (cell_of(refine_[0]) == cy * cols + cx) corner = refine_[0];
      // Tracks in the neighbouring cells may sit just across the border.
      bool crowded = false;
      for (int ny = std::max(cy - 1, 0); ny <= std::min(cy + 1, rows - 1) && !crowded; ++ny) {
        for (int nx = std::max(cx - 1, 0); nx <= std::min(cx + 1, cols - 1) && !crowded; ++nx) {
          for (const cv::Point2f& p : occupants[static_cast<std::size_t>(ny * cols + nx)]) {
            const cv::Point2f d = p - corner;
            if (static_cast<double>(d.dot(d)) < min_distance_sq) {
              crowded = true;
              break;
            }
          }
        }
      }
      if (crowded) continue;
      occupants[static_cast<std::size_t>(cy * cols + cx)].push_back(corner);
      ids_.push_back(next_id_++);
      pixels_.push_back(corner);
      ++added;
    }
  }
  return added;
}

void FeatureTracker::Filter(const std::vector<bool>& keep) {
  assert(keep.size() == ids_.size());
  std::size_t kept = 0;
  for (std::size_t i = 0; i < ids_.size(); ++i) {
    if (!keep[i]) continue;
    ids_[kept] = ids_[i];
    pixels_[kept] = pixels_[i];
    ++kept;
  }
  ids_.resize(kept);
  pixels_.resize(kept);
}

void FeatureTracker::ClearTracks() {
  ids_.clear();
  pixels_.clear();
}

}  // namespace radcal::vo
