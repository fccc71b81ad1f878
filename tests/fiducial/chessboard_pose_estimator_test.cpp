// ChessboardPoseEstimator on rendered frames along the simulator's camera trajectory: accuracy
// and covariance consistency at ~0.2 px corner noise, the reasons for frames without a pose, and
// images that must be refused without a crash.
#include "radcal/fiducial/chessboard_pose_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "fiducial_test_support.hpp"
#include "radcal/render/renderer.hpp"
#include "rendered_sequence.hpp"

namespace radcal::fiducial {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// Intensity noise of 50 gray levels on the board's 215 levels of contrast gives corners that
// scatter by ~0.2 px per axis, the noise level of the thesis' simulation (measured below).
constexpr double kNoiseSigmaGray = 50.0;

struct SequenceStats {
  int frames_in_view = 0;
  int poses_in_view = 0;
  int frames_out_of_view = 0;
  int poses_out_of_view = 0;
  int wrong_reason = 0;
  double corner_sq_sum_px2 = 0.0;
  int corner_coordinates = 0;
  double nees_sum = 0.0;
  double rotation_sq_sum = 0.0;
  double translation_sq_sum = 0.0;
  double predicted_rotation_var_sum = 0.0;
  double predicted_translation_var_sum = 0.0;
};

SequenceStats RunSequence(const camera::CameraModel& camera, double noise_sigma_gray,
                          double duration_s, std::uint64_t seed) {
  const sim::CheckerboardOptions board = test::ChessboardTestBoard();
  const sim::Scenario scenario = test::AgileBoardScenario(board, duration_s, seed);
  const render::RenderScene scene =
      render::CheckerboardScene(board, geometry::SE3<double>::Identity());
  const ChessboardPoseEstimator estimator(camera, test::ChessboardOptionsFor(board));
  const render::Renderer renderer(camera, 3);
  const std::vector<Eigen::Vector3d> outline = test::BoardOutline(board);
  SequenceStats stats;
  const std::vector<geometry::SE3<double>> truth = test::TruePoses(scenario);
  for (std::size_t j = 0; j < truth.size(); ++j) {
    const geometry::SE3<double>& T_wc = truth[j];
    render::RenderOptions render_options;
    render_options.noise_sigma_gray = noise_sigma_gray;
    render_options.noise_seed = seed * 1000 + j;
    const cv::Mat image = renderer.Render(scene, T_wc, render_options);
    const FiducialPose pose = estimator.Estimate(image);
    // A board with an inner corner outside the image must not give a pose; one whose white border
    // is well inside must. Frames in between (the border cut, all corners seen) may go either
    // way and are left out of both counts.
    if (!test::AllInView(camera, T_wc, estimator.board_points_w(), 0.0)) {
      ++stats.frames_out_of_view;
      if (pose.ok()) ++stats.poses_out_of_view;
      if (pose.status != FiducialStatus::kNotFound) ++stats.wrong_reason;
      continue;
    }
    if (!test::AllInView(camera, T_wc, outline, 4.0)) continue;
    ++stats.frames_in_view;
    if (!pose.ok()) continue;
    ++stats.poses_in_view;
    std::vector<Eigen::Vector2d> corners_px;
    std::string message;
    EXPECT_EQ(estimator.DetectCorners(image, &corners_px, &message), FiducialStatus::kOk);
    const geometry::SE3<double> T_cw = T_wc.Inverse();
    for (std::size_t i = 0; i < corners_px.size(); ++i) {
      const Eigen::Vector2d uv = camera.Project(T_cw * estimator.board_points_w()[i]).value();
      stats.corner_sq_sum_px2 += (corners_px[i] - uv).squaredNorm();
      stats.corner_coordinates += 2;
    }
    const test::PoseErrorValues e = test::PoseError(pose.T_wc, T_wc);
    stats.nees_sum += test::Nees(pose, T_wc);
    stats.rotation_sq_sum += e.rotation_rad * e.rotation_rad;
    stats.translation_sq_sum += e.translation_m * e.translation_m;
    stats.predicted_rotation_var_sum += pose.covariance.topLeftCorner<3, 3>().trace();
    stats.predicted_translation_var_sum += pose.covariance.bottomRightCorner<3, 3>().trace();
  }
  return stats;
}

class ChessboardSequence : public ::testing::TestWithParam<camera::DistortionModel> {};

// 12 s at 10 Hz of the agile trajectory, rendered with the lens of the parameter.
//  - The corner noise is measured, not assumed: within [0.15, 0.3] px per axis.
//  - The covariance is consistent: over M poses the mean NEES of a correct covariance is 6 with a
//    standard deviation of sqrt(12 / M) (0.63 for the M >= 30 asserted); the bound [3.5, 8.5] is
//    four of them. A covariance off by a factor of two (mean NEES 3 or 12) fails it.
//  - The RMS errors match the covariance's prediction, sqrt(mean trace), to +-35 % (the RMS of
//    M >= 30 three-dimensional errors scatters by ~1 / sqrt(6 M) = 7.5 % relative).
//  - Every frame with the board well inside gives a pose; every frame whose board is cut off
//    gives none, with the reason not_found.
TEST_P(ChessboardSequence, PosesAreAccurateAndCovarianceIsConsistent) {
  const camera::CameraModel camera = test::TestCamera(GetParam());
  const SequenceStats s = RunSequence(camera, kNoiseSigmaGray, 12.0, 5);
  ASSERT_GT(s.poses_in_view, 30);
  EXPECT_EQ(s.poses_in_view, s.frames_in_view);
  EXPECT_GT(s.frames_out_of_view, 0) << "the trajectory should take the board out of view";
  EXPECT_EQ(s.poses_out_of_view, 0);
  EXPECT_EQ(s.wrong_reason, 0);

  const double corner_sigma_px = std::sqrt(s.corner_sq_sum_px2 / s.corner_coordinates);
  EXPECT_GT(corner_sigma_px, 0.15);
  EXPECT_LT(corner_sigma_px, 0.30);
  const double mean_nees = s.nees_sum / s.poses_in_view;
  EXPECT_GT(mean_nees, 3.5);
  EXPECT_LT(mean_nees, 8.5);
  const double rms_rotation = std::sqrt(s.rotation_sq_sum / s.poses_in_view);
  const double rms_translation = std::sqrt(s.translation_sq_sum / s.poses_in_view);
  const double predicted_rotation = std::sqrt(s.predicted_rotation_var_sum / s.poses_in_view);
  const double predicted_translation = std::sqrt(s.predicted_translation_var_sum / s.poses_in_view);
  EXPECT_NEAR(rms_rotation / predicted_rotation, 1.0, 0.35);
  EXPECT_NEAR(rms_translation / predicted_translation, 1.0, 0.35);
  RecordProperty("corner_sigma_px", std::to_string(corner_sigma_px));
  RecordProperty("mean_nees", std::to_string(mean_nees));
  RecordProperty("rms_rotation_deg", std::to_string(rms_rotation * kRadToDeg));
  RecordProperty("rms_translation_mm", std::to_string(rms_translation * 1e3));
}

INSTANTIATE_TEST_SUITE_P(Lenses, ChessboardSequence,
                         ::testing::Values(camera::DistortionModel::kNone,
                                           camera::DistortionModel::kRadialTangential,
                                           camera::DistortionModel::kEquidistant));

// The 2 mm / 0.1 degree target at 0.2 px corner noise. Pose precision from a plane is set by the
// board's angular size in pixels: on the 640 x 480, f = 500 px camera above, 0.2 px of corner
// noise gives ~0.15 degree and ~3 mm RMS (the covariance says so too), so the target needs more
// pixels across the same view: a 1280 x 960 camera with f = 1000 px.
TEST(ChessboardSequenceHighResolution, MeetsTwoMillimetresAndATenthOfADegree) {
  camera::CameraModel camera = test::TestCamera(camera::DistortionModel::kRadialTangential);
  camera.width_px *= 2;
  camera.height_px *= 2;
  camera.fx_px *= 2.0;
  camera.fy_px *= 2.0;
  camera.cx_px = 2.0 * camera.cx_px + 0.5;
  camera.cy_px = 2.0 * camera.cy_px + 0.5;
  const SequenceStats s = RunSequence(camera, kNoiseSigmaGray, 4.0, 9);
  ASSERT_GT(s.poses_in_view, 15);
  EXPECT_EQ(s.poses_in_view, s.frames_in_view);
  const double corner_sigma_px = std::sqrt(s.corner_sq_sum_px2 / s.corner_coordinates);
  EXPECT_GT(corner_sigma_px, 0.15);
  EXPECT_LT(corner_sigma_px, 0.30);
  const double rms_rotation_deg = std::sqrt(s.rotation_sq_sum / s.poses_in_view) * kRadToDeg;
  const double rms_translation_m = std::sqrt(s.translation_sq_sum / s.poses_in_view);
  EXPECT_LT(rms_rotation_deg, 0.1);
  EXPECT_LT(rms_translation_m, 2e-3);
  RecordProperty("corner_sigma_px", std::to_string(corner_sigma_px));
  RecordProperty("rms_rotation_deg", std::to_string(rms_rotation_deg));
  RecordProperty("rms_translation_mm", std::to_string(rms_translation_m * 1e3));
}

// Without noise what is left is the detector's and renderer's systematic error (~0.03 px).
TEST(ChessboardPoseEstimator, NoiseFreeFramesAreNearlyExact) {
  const camera::CameraModel camera = test::TestCamera(camera::DistortionModel::kEquidistant);
  const SequenceStats s = RunSequence(camera, 0.0, 3.0, 3);
  ASSERT_GT(s.poses_in_view, 20);
  EXPECT_LT(std::sqrt(s.corner_sq_sum_px2 / s.corner_coordinates), 0.06);
  EXPECT_LT(std::sqrt(s.rotation_sq_sum / s.poses_in_view) * kRadToDeg, 0.06);
  EXPECT_LT(std::sqrt(s.translation_sq_sum / s.poses_in_view), 1.5e-3);
}

// OpenCV may return the corners from any end of the grid; the board's handedness and square
// colours must give the same world frame whichever way up the camera is.
TEST(ChessboardPoseEstimator, OrientationIsUnambiguousUnderAnyRoll) {
  const camera::CameraModel camera = test::TestCamera(camera::DistortionModel::kNone);
  const sim::CheckerboardOptions board = test::ChessboardTestBoard();
  const render::RenderScene scene =
      render::CheckerboardScene(board, geometry::SE3<double>::Identity());
  const ChessboardPoseEstimator estimator(camera, test::ChessboardOptionsFor(board));
  const Eigen::Vector3d centre_w(0.5 * 10 * board.square_size_m, 0.5 * 7 * board.square_size_m,
                                 0.0);
  for (int quarter = 0; quarter < 8; ++quarter) {
    geometry::SE3<double> T_wc;
    T_wc.R = geometry::ExpSO3<double>(Eigen::Vector3d(0.2, -0.15, 0.0)) *
             geometry::ExpSO3<double>(Eigen::Vector3d(0.0, 0.0, quarter * std::numbers::pi / 4));
    T_wc.t = centre_w - T_wc.R * Eigen::Vector3d(0.0, 0.0, 1.1);
    const FiducialPose pose = estimator.Estimate(RenderImage(scene, camera, T_wc, {}));
    ASSERT_TRUE(pose.ok()) << "roll " << quarter * 45 << " deg: " << pose.message;
    EXPECT_LT(test::PoseError(pose.T_wc, T_wc).translation_m, 3e-3) << quarter * 45 << " deg";
  }
}

TEST(ChessboardPoseEstimator, NoBoardInViewIsNotFound) {
  const camera::CameraModel camera = test::TestCamera(camera::DistortionModel::kNone);
  const ChessboardPoseEstimator estimator(camera,
                                          test::ChessboardOptionsFor(test::ChessboardTestBoard()));
  // Textured walls: corners everywhere, but no chessboard.
  const render::RenderScene room = render::TexturedRoomScene(6.0, 5.0, 3.0, 4);
  geometry::SE3<double> T_wc;
  T_wc.t = Eigen::Vector3d(3.0, 1.0, 1.5);
  T_wc.R << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // looking along +y, image down = -z
  const FiducialPose pose = estimator.Estimate(RenderImage(room, camera, T_wc, {}));
  EXPECT_EQ(pose.status, FiducialStatus::kNotFound);
  EXPECT_NE(pose.message.find("11 x 8"), std::string::npos) << pose.message;
}

// Zeros, noise, the wrong size, the wrong type: refused with a reason, never a crash.
TEST(ChessboardPoseEstimator, GarbageImagesGiveNoPose) {
  const camera::CameraModel camera = test::TestCamera(camera::DistortionModel::kRadialTangential);
  const ChessboardPoseEstimator estimator(camera,
                                          test::ChessboardOptionsFor(test::ChessboardTestBoard()));
  cv::Mat noise(480, 640, CV_8UC1);
  cv::randu(noise, 0, 256);
  cv::Mat noise_bgr(480, 640, CV_8UC3);
  cv::randu(noise_bgr, 0, 256);
  EXPECT_EQ(estimator.Estimate(cv::Mat::zeros(480, 640, CV_8UC1)).status,
            FiducialStatus::kNotFound);
  EXPECT_EQ(estimator.Estimate(noise).status, FiducialStatus::kNotFound);
  EXPECT_EQ(estimator.Estimate(noise_bgr).status, FiducialStatus::kNotFound);
  const FiducialPose wrong_size = estimator.Estimate(cv::Mat::zeros(240, 320, CV_8UC1));
  EXPECT_EQ(wrong_size.status, FiducialStatus::kInvalidImage);
  EXPECT_NE(wrong_size.message.find("320 x 240"), std::string::npos) << wrong_size.message;
  EXPECT_EQ(estimator.Estimate(cv::Mat()).status, FiducialStatus::kInvalidImage);
  EXPECT_EQ(estimator.Estimate(cv::Mat::zeros(480, 640, CV_32FC1)).status,
            FiducialStatus::kInvalidImage);
  EXPECT_EQ(estimator.Estimate(cv::Mat::zeros(480, 640, CV_8UC2)).status,
            FiducialStatus::kInvalidImage);
}

TEST(ChessboardOptions, Validation) {
  std::string error;
  EXPECT_TRUE(ChessboardOptions{}.IsValid(&error)) << error;
  ChessboardOptions options;
  options.inner_corners_x = 11;
  options.inner_corners_y = 9;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("half turn"), std::string::npos) << error;
  options = ChessboardOptions{};
  options.inner_corners_y = 2;
  EXPECT_FALSE(options.IsValid(&error));
  options = ChessboardOptions{};
  options.square_size_m = -0.1;
  EXPECT_FALSE(options.IsValid(&error));
  options = ChessboardOptions{};
  options.pnp.min_points = 2;
  EXPECT_FALSE(options.IsValid(&error));
}

}  // namespace
}  // namespace radcal::fiducial
