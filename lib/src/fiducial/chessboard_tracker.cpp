#include "radcal/fiducial/chessboard_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace radcal::fiducial {
namespace {

Eigen::Vector2d Centroid(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) sum += p;
  return sum / static_cast<double>(points.size());
}

// The largest distance between neighbouring corners of the nx x ny grid (row-major, i fastest).
double LargestCornerSpacing(const std::vector<Eigen::Vector2d>& corners, int nx, int ny) {
  double spacing = 0.0;
  const auto at = [&](int i, int j) { return corners[static_cast<std::size_t>(j * nx + i)]; };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (i + 1 < nx) spacing = std::max(spacing, (at(i + 1, j) - at(i, j)).norm());
      if (j + 1 < ny) spacing = std::max(spacing, (at(i, j + 1) - at(i, j)).norm());
    }
  }
  return spacing;
}

}  // namespace

ChessboardTracker::ChessboardTracker(ChessboardPoseEstimator estimator)
    : estimator_(std::move(estimator)) {}

void ChessboardTracker::Reset() {
  last_corners_px_.clear();
  last_motion_px_.setZero();
}

std::optional<cv::Rect> ChessboardTracker::NextSearchRegion() const {
  if (last_corners_px_.empty()) return std::nullopt;
  Eigen::Vector2d low = last_corners_px_.front();
  Eigen::Vector2d high = low;
  for (const Eigen::Vector2d& p : last_corners_px_) {
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  }
  const ChessboardOptions& options = estimator_.options();
  const double margin_px = 1.5 * LargestCornerSpacing(last_corners_px_, options.inner_corners_x,
                                                      options.inner_corners_y) +
                           last_motion_px_.norm();
  low += last_motion_px_ - Eigen::Vector2d::Constant(margin_px);
  high += last_motion_px_ + Eigen::Vector2d::Constant(margin_px);
  const int x0 = static_cast<int>(std::floor(low.x()));
  const int y0 = static_cast<int>(std::floor(low.y()));
  const int x1 = static_cast<int>(std::ceil(high.x()));
  const int y1 = static_cast<int>(std::ceil(high.y()));
  return cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
}

FiducialPose ChessboardTracker::Track(const cv::Mat& image) {
  ++counters_.frames;
  std::vector<Eigen::Vector2d> corners_px;
  FiducialPose pose;
  pose.status = FiducialStatus::kNotFound;
  bool found = false;
  if (const std::optional<cv::Rect> region = NextSearchRegion()) {
    pose.status = estimator_.DetectCorners(image, &corners_px, &pose.message, &*region);
    found = pose.status == FiducialStatus::kOk;
    if (found) ++counters_.found_near_last;
  }
  // An invalid image stays invalid whatever region is searched.
  if (!found && pose.status != FiducialStatus::kInvalidImage) {
    ++counters_.whole_image_searches;
    pose.status = estimator_.DetectCorners(image, &corners_px, &pose.message);
    found = pose.status == FiducialStatus::kOk;
  }
  if (!found) {
    Reset();
    return pose;
  }
  last_motion_px_ = last_corners_px_.empty()
                        ? Eigen::Vector2d::Zero().eval()
                        : (Centroid(corners_px) - Centroid(last_corners_px_)).eval();
  last_corners_px_ = corners_px;
  pose = estimator_.Solve(corners_px);
  if (pose.ok()) ++counters_.poses;
  return pose;
}

}  // namespace radcal::fiducial
