// ChessboardPoseEstimator: metric camera egomotion from a chessboard in view.
//
// The board defines the world: its first inner corner is the origin, x runs along the columns,
// y along the rows and z into the board, and corner (i, j) sits at (i s, j s, 0) for the square
// size s, exactly as sim::CheckerboardCorners and OpenCV's object points lay them out. Per frame:
//   1. cv::findChessboardCornersSB finds all inner corners or none, so a board cut off by the
//      image border is not found rather than half found. It is robust to noise and blur where the
//      classic quad-based detector slows down by two orders of magnitude, but on 640 x 480 frames
//      it costs ~30 ms and its corners carry a systematic error of 0.05-0.13 px (measured on
//      rendered boards). So it runs first on the image downsampled by two (four times fewer
//      pixels; boards whose squares are under ~12 px fall back to the full image), and
//      cv::cornerSubPix then refines every corner on the full image, with a window scaled to the
//      corner spacing. On noise-free renders that leaves 0.03 px.
//   2. The order is fixed. OpenCV returns the corners row by row but may start at any of the
//      grid's four ends (opencv/opencv#22083). A board seen from its front keeps its handedness in
//      the image, so a mirrored order is flipped; the half turn is then told by the colour of the
//      squares, which is why the board must have one odd and one even count of inner corners (a
//      board with both even or both odd looks the same after a half turn, and its pose would jump
//      by 180 degrees between frames). The square between the first four inner corners is black
//      by default, as on OpenCV's pattern.png.
//   3. PnpSolver: IPPE on undistorted points, Levenberg-Marquardt in pixels, covariance.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "radcal/camera/camera_model.hpp"
#include "radcal/fiducial/fiducial_pose.hpp"
#include "radcal/fiducial/pnp_solver.hpp"

namespace radcal::fiducial {

struct ChessboardOptions {
  /// Inner corners along the board's x (columns) and y (rows), at least 3 each, one odd and one
  /// even (see above). A board of 10 x 7 squares has 9 x 6 inner corners.
  int inner_corners_x = 9;
  int inner_corners_y = 6;
  /// Edge of one square [m].
  double square_size_m = 0.1;
  /// True if the square between inner corners (0,0), (1,0), (0,1), (1,1) is black.
  bool origin_square_black = true;
  /// Detect on the image downsampled by two first (see above); false: full resolution only.
  bool coarse_to_fine = true;
  /// cv::CALIB_CB_EXHAUSTIVE: search harder for a board (fewer misses under clutter, slower).
  bool exhaustive = false;
  /// The squares' mean intensities must differ by this much to tell black from white [gray].
  double min_square_contrast_gray = 20.0;
  PnpOptions pnp;

  bool IsValid(std::string* error) const;
};

class ChessboardPoseEstimator {
 public:
  /// Asserts options.IsValid(nullptr) and camera.IsValid(nullptr).
  ChessboardPoseEstimator(const camera::CameraModel& camera, const ChessboardOptions& options);

  /// The inner corners in the board frame, i fastest [m].
  const std::vector<Eigen::Vector3d>& board_points_w() const { return board_points_w_; }
  const ChessboardOptions& options() const { return options_; }

  /// The inner corners [px] in the order of board_points_w(). Returns kOk, kInvalidImage or
  /// kNotFound; on failure *message says why and *corners_px is empty. With a `search_region`
  /// (clipped to the image) the board is searched only there, which costs in proportion to its
  /// area; the corners are still refined on the whole image, so they are the same as a whole-image
  /// search would give whenever the board lies inside the region with its white border.
  FiducialStatus DetectCorners(const cv::Mat& image, std::vector<Eigen::Vector2d>* corners_px,
                               std::string* message, const cv::Rect* search_region = nullptr) const;

  /// The pose of the camera in the board frame. `image` is 8-bit gray, BGR or BGRA of the camera
  /// model's size; anything else is invalid_image, never a crash.
  FiducialPose Estimate(const cv::Mat& image, const cv::Rect* search_region = nullptr) const;

  /// The pose from given corners (the order of board_points_w()).
  FiducialPose Solve(const std::vector<Eigen::Vector2d>& corners_px) const {
    return solver_.Solve(board_points_w_, corners_px);
  }

 private:
  ChessboardOptions options_;
  PnpSolver solver_;
  std::vector<Eigen::Vector3d> board_points_w_;
};

}  // namespace radcal::fiducial
