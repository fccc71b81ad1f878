#include "radcal/fiducial/chessboard_pose_estimator.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "gray_image.hpp"
#include "radcal/core/result.hpp"

namespace radcal::fiducial {
namespace {

// Mean gray level of the 3 x 3 pixels around `at`, clipped to the image.
double MeanAround(const cv::Mat& gray, const Eigen::Vector2d& at) {
  const int u0 = static_cast<int>(std::lround(at.x()));
  const int v0 = static_cast<int>(std::lround(at.y()));
  double sum = 0.0;
  int count = 0;
  for (int v = std::max(v0 - 1, 0); v <= std::min(v0 + 1, gray.rows - 1); ++v) {
    for (int u = std::max(u0 - 1, 0); u <= std::min(u0 + 1, gray.cols - 1); ++u) {
      sum += gray.at<std::uint8_t>(v, u);
      ++count;
    }
  }
  return count > 0 ? sum / count : 0.0;
}

}  // namespace

bool ChessboardOptions::IsValid(std::string* error) const {
  if (inner_corners_x < 3 || inner_corners_y < 3) {
    return Fail(error, "chessboard needs at least 3 x 3 inner corners");
  }
  if ((inner_corners_x + inner_corners_y) % 2 == 0) {
    return Fail(error, "chessboard with " + std::to_string(inner_corners_x) + " x " +
                           std::to_string(inner_corners_y) +
                           " inner corners looks the same after a half turn; use one odd and "
                           "one even count (e.g. 9 x 6)");
  }
  if (!(square_size_m > 0.0) || !std::isfinite(square_size_m)) {
    return Fail(error, "chessboard square_size_m must be finite and > 0");
  }
  if (!(min_square_contrast_gray > 0.0) || !(min_square_contrast_gray < 255.0)) {
    return Fail(error, "chessboard min_square_contrast_gray must be in (0, 255)");
  }
  return pnp.IsValid(error);
}

ChessboardPoseEstimator::ChessboardPoseEstimator(const camera::CameraModel& camera,
                                                 const ChessboardOptions& options)
    : options_(options), solver_(camera, options.pnp) {
  assert(options_.IsValid(nullptr));
  board_points_w_.reserve(static_cast<std::size_t>(options_.inner_corners_x) *
                          static_cast<std::size_t>(options_.inner_corners_y));
  for (int j = 0; j < options_.inner_corners_y; ++j) {
    for (int i = 0; i < options_.inner_corners_x; ++i) {
      board_points_w_.emplace_back(i * options_.square_size_m, j * options_.square_size_m, 0.0);
    }
  }
}

FiducialStatus ChessboardPoseEstimator::DetectCorners(const cv::Mat& image,
                                                      std::vector<Eigen::Vector2d>* corners_px,
                                                      std::string* message,
                                                      const cv::Rect* search_region) const {
  corners_px->clear();
  cv::Mat gray;
  if (!detail::ToGrayImage(image, solver_.camera(), &gray, message)) {
    return FiducialStatus::kInvalidImage;
  }
  const int nx = options_.inner_corners_x;
  const int ny = options_.inner_corners_y;
  int flags = cv::CALIB_CB_NORMALIZE_IMAGE;
  if (options_.exhaustive) flags |= cv::CALIB_CB_EXHAUSTIVE;
  const cv::Size pattern(nx, ny);
  const cv::Rect region =
      search_region ? (*search_region & cv::Rect(0, 0, gray.cols, gray.rows)) : cv::Rect();
  const cv::Mat searched = search_region ? gray(region) : gray;
  std::vector<cv::Point2f> found;
  bool detected = false;
  if (!searched.empty() && options_.coarse_to_fine) {
    cv::Mat half;
    cv::pyrDown(searched, half);
    detected = cv::findChessboardCornersSB(half, pattern, found, flags);
    // pyrDown's output pixel i is centred on input pixel 2 i.
    for (cv::Point2f& p : found) p *= 2.0f;
  }
  if (!searched.empty() && !detected) {
    detected = cv::findChessboardCornersSB(searched, pattern, found, flags);
  }
  if (!detected || found.size() != board_points_w_.size()) {
    *message = "no chessboard with " + std::to_string(nx) + " x " + std::to_string(ny) +
               " inner corners fully in view";
    if (search_region) message->append(" of the search region");
    return FiducialStatus::kNotFound;
  }
  const cv::Point2f origin(static_cast<float>(region.x), static_cast<float>(region.y));
  for (cv::Point2f& p : found) p += origin;
  // The refinement window must stay inside the four squares around a corner: a third of the
  // smallest spacing of neighbouring corners, between 2 and 8 px (half-widths).
  float spacing_px = std::numeric_limits<float>::max();
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const cv::Point2f& p = found[static_cast<std::size_t>(j * nx + i)];
      if (i + 1 < nx)
        spacing_px = std::min(
            spacing_px,
            static_cast<float>(cv::norm(found[static_cast<std::size_t>(j * nx + i + 1)] - p)));
      if (j + 1 < ny)
        spacing_px = std::min(
            spacing_px,
            static_cast<float>(cv::norm(found[static_cast<std::size_t>((j + 1) * nx + i)] - p)));
    }
  }
  const int window_px = std::clamp(static_cast<int>(spacing_px / 3.0f), 2, 8);
  cv::cornerSubPix(gray, found, cv::Size(window_px, window_px), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 1e-3));
  std::vector<Eigen::Vector2d> grid(found.size());
  for (std::size_t k = 0; k < found.size(); ++k) grid[k] = Eigen::Vector2d(found[k].x, found[k].y);
  const auto at = [&](int i, int j) -> Eigen::Vector2d& {
    return grid[static_cast<std::size_t>(j * nx + i)];
  };

  // Handedness: seen from its front, the board's x (along a row) and y (down the rows) keep the
  // image's orientation (x right, y down), so their 2-D cross product is positive. A negative one
  // is a mirrored order: flip the rows.
  const Eigen::Vector2d ex = at(nx - 1, 0) - at(0, 0);
  const Eigen::Vector2d ey = at(0, ny - 1) - at(0, 0);
  if (ex.x() * ey.y() - ex.y() * ey.x() < 0.0) {
    for (int j = 0; j < ny / 2; ++j) {
      for (int i = 0; i < nx; ++i) std::swap(at(i, j), at(i, ny - 1 - j));
    }
  }

  // Half turn: the squares whose first corner (i, j) has i + j even share the origin square's
  // colour. Compare their mean gray level with the others'.
  double even_sum = 0.0;
  double odd_sum = 0.0;
  int even_count = 0;
  int odd_count = 0;
  for (int j = 0; j + 1 < ny; ++j) {
    for (int i = 0; i + 1 < nx; ++i) {
      const Eigen::Vector2d centre =
          0.25 * (at(i, j) + at(i + 1, j) + at(i, j + 1) + at(i + 1, j + 1));
      const double mean = MeanAround(gray, centre);
      if ((i + j) % 2 == 0) {
        even_sum += mean;
        ++even_count;
      } else {
        odd_sum += mean;
        ++odd_count;
      }
    }
  }
  const double even_mean = even_sum / even_count;
  const double odd_mean = odd_sum / odd_count;
  if (std::abs(even_mean - odd_mean) < options_.min_square_contrast_gray) {
    *message = "chessboard found, but its black and white squares differ by only " +
               std::to_string(std::abs(even_mean - odd_mean)) +
               " gray levels, so its orientation is unknown";
    return FiducialStatus::kNotFound;
  }
  const bool even_is_dark = even_mean < odd_mean;
  if (even_is_dark != options_.origin_square_black) std::reverse(grid.begin(), grid.end());
  *corners_px = std::move(grid);
  return FiducialStatus::kOk;
}

FiducialPose ChessboardPoseEstimator::Estimate(const cv::Mat& image,
                                               const cv::Rect* search_region) const {
  std::vector<Eigen::Vector2d> corners_px;
  FiducialPose pose;
  pose.status = DetectCorners(image, &corners_px, &pose.message, search_region);
  if (pose.status != FiducialStatus::kOk) return pose;
  return Solve(corners_px);
}

}  // namespace radcal::fiducial
