// Fiducial egomotion per 640 x 480 frame: chessboard detection + PnP (target <= 15 ms), on one
// frame and tracked along a sequence, and AprilTag detection + PnP, on rendered frames, plus the
// cost of a frame without a target.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "radcal/fiducial/apriltag_pose_estimator.hpp"
#include "radcal/fiducial/chessboard_pose_estimator.hpp"
#include "radcal/fiducial/chessboard_tracker.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/render/render_scene.hpp"
#include "radcal/render/renderer.hpp"

namespace {

using namespace radcal;

camera::CameraModel BenchCamera() {
  camera::CameraModel camera;
  camera.width_px = 640;
  camera.height_px = 480;
  camera.fx_px = 500.0;
  camera.fy_px = 500.0;
  camera.cx_px = 319.5;
  camera.cy_px = 239.5;
  camera.distortion = camera::DistortionModel::kRadialTangential;
  camera.distortion_coefficients = {-0.12, 0.05, 4e-4, -3e-4, 0.0};
  return camera;
}

// 1.2 m from a 12 x 9 board of 6 cm squares, tilted and rolled, with 0.2 px of corner noise
// (50 gray levels of intensity noise).
geometry::SE3<double> BenchView(const Eigen::Vector3d& centre_w) {
  geometry::SE3<double> T_wc;
  T_wc.R = geometry::ExpSO3<double>(Eigen::Vector3d(0.25, -0.2, 0.3));
  T_wc.t = centre_w - T_wc.R * Eigen::Vector3d(0.0, 0.0, 1.2);
  return T_wc;
}

// A 12 x 9 board of 6 cm squares (11 x 8 inner corners), and the estimator options for it.
sim::CheckerboardOptions BenchBoard() {
  sim::CheckerboardOptions board;
  board.squares_x = 12;
  board.squares_y = 9;
  board.square_size_m = 0.06;
  return board;
}

fiducial::ChessboardOptions BenchBoardOptions() {
  fiducial::ChessboardOptions options;
  options.inner_corners_x = 11;
  options.inner_corners_y = 8;
  options.square_size_m = 0.06;
  return options;
}

void BM_ChessboardPose(benchmark::State& state) {
  const camera::CameraModel camera = BenchCamera();
  const sim::CheckerboardOptions board = BenchBoard();
  const fiducial::ChessboardPoseEstimator estimator(camera, BenchBoardOptions());
  render::RenderOptions render_options;
  render_options.noise_sigma_gray = 50.0;
  const cv::Mat image =
      render::RenderImage(render::CheckerboardScene(board, geometry::SE3<double>::Identity()),
                          camera, BenchView(Eigen::Vector3d(0.3, 0.21, 0.0)), render_options);
  for (auto _ : state) {
    const fiducial::FiducialPose pose = estimator.Estimate(image);
    if (!pose.ok()) state.SkipWithError(pose.message.c_str());
    benchmark::DoNotOptimize(pose.T_wc);
  }
}
BENCHMARK(BM_ChessboardPose)->Unit(benchmark::kMillisecond);

// The same board along a 30 Hz sequence (the camera sweeping 2 cm and 1 degree per frame, back
// and forth): ChessboardTracker searches near the last board only.
void BM_ChessboardTracked(benchmark::State& state) {
  const camera::CameraModel camera = BenchCamera();
  const sim::CheckerboardOptions board = BenchBoard();
  fiducial::ChessboardTracker tracker(
      fiducial::ChessboardPoseEstimator(camera, BenchBoardOptions()));
  render::RenderOptions render_options;
  render_options.noise_sigma_gray = 50.0;
  const render::RenderScene scene =
      render::CheckerboardScene(board, geometry::SE3<double>::Identity());
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 15; ++k) {
    geometry::SE3<double> T_wc = BenchView(Eigen::Vector3d(0.2 + 0.02 * k, 0.21, 0.0));
    T_wc.R = T_wc.R * geometry::ExpSO3<double>(Eigen::Vector3d(0.0, 0.0, 0.0175 * k));
    frames.push_back(render::RenderImage(scene, camera, T_wc, render_options));
  }
  std::size_t frame = 0;
  int step = 1;
  for (auto _ : state) {
    const fiducial::FiducialPose pose = tracker.Track(frames[frame]);
    if (!pose.ok()) state.SkipWithError(pose.message.c_str());
    benchmark::DoNotOptimize(pose.T_wc);
    if (frame + 1 == frames.size()) step = -1;
    if (frame == 0) step = 1;
    frame = static_cast<std::size_t>(static_cast<int>(frame) + step);
  }
  state.counters["whole_image_searches"] =
      static_cast<double>(tracker.counters().whole_image_searches);
}
BENCHMARK(BM_ChessboardTracked)->Unit(benchmark::kMillisecond);

// A frame with no board: what a sequence pays while the board is out of view.
void BM_ChessboardNotInView(benchmark::State& state) {
  const camera::CameraModel camera = BenchCamera();
  const fiducial::ChessboardPoseEstimator estimator(camera, fiducial::ChessboardOptions{});
  geometry::SE3<double> T_wc;
  T_wc.t = Eigen::Vector3d(3.0, 1.0, 1.5);
  T_wc.R << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  const cv::Mat image =
      render::RenderImage(render::TexturedRoomScene(6.0, 5.0, 3.0, 4), camera, T_wc, {});
  for (auto _ : state) benchmark::DoNotOptimize(estimator.Estimate(image).status);
}
BENCHMARK(BM_ChessboardNotInView)->Unit(benchmark::kMillisecond);

void BM_AprilTagPose(benchmark::State& state) {
  const camera::CameraModel camera = BenchCamera();
  fiducial::AprilTagOptions options;
  options.layout = fiducial::AprilTagLayout::Grid(4, 3, 0.12, 0.03);
  options.quad_decimate = static_cast<float>(state.range(0));
  Result<fiducial::AprilTagPoseEstimator> estimator =
      fiducial::AprilTagPoseEstimator::Create(camera, options);
  if (!estimator) {
    state.SkipWithError(estimator.error().message.c_str());
    return;
  }
  // The tags, each a plane with its upsampled image (as in the tests).
  render::RenderScene scene;
  for (const fiducial::AprilTagLayout::Tag& tag : options.layout.tags) {
    cv::Mat texture;
    cv::resize(estimator->family().Image(tag.id).value(), texture, cv::Size(), 16, 16,
               cv::INTER_NEAREST);
    render::TexturedPlane plane;
    const double width_m = tag.size_m * estimator->family().total_width_cells() /
                           static_cast<double>(estimator->family().border_width_cells());
    geometry::SE3<double> T_tag_plane;
    T_tag_plane.t = Eigen::Vector3d(-0.5 * width_m, -0.5 * width_m, 0.0);
    plane.T_w_plane = tag.T_layout_tag * T_tag_plane;
    plane.width_m = width_m;
    plane.height_m = width_m;
    plane.texture = texture;
    render::BuildTexturePyramid(&plane);
    scene.planes.push_back(std::move(plane));
  }
  render::RenderOptions render_options;
  render_options.noise_sigma_gray = 20.0;
  const cv::Mat image = render::RenderImage(
      scene, camera, BenchView(Eigen::Vector3d(0.285, 0.21, 0.0)), render_options);
  for (auto _ : state) {
    const fiducial::FiducialPose pose = estimator->Estimate(image);
    if (!pose.ok()) state.SkipWithError(pose.message.c_str());
    benchmark::DoNotOptimize(pose.T_wc);
  }
}
BENCHMARK(BM_AprilTagPose)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
