// Rendering speed of a 640 x 480 frame on one core: the textured room of the simulator's size
// (pinhole and radtan cameras) and the chessboard, at the supersampling the tests use.
#include <benchmark/benchmark.h>

#include "radcal/geometry/so3.hpp"
#include "radcal/render/render_scene.hpp"
#include "radcal/render/renderer.hpp"

namespace {

using radcal::geometry::SE3;

radcal::camera::CameraModel Camera(bool distorted) {
  radcal::camera::CameraModel camera;
  camera.width_px = 640;
  camera.height_px = 480;
  camera.fx_px = 500.0;
  camera.fy_px = 500.0;
  camera.cx_px = 319.5;
  camera.cy_px = 239.5;
  if (distorted) {
    camera.distortion = radcal::camera::DistortionModel::kRadialTangential;
    camera.distortion_coefficients = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
  }
  return camera;
}

// A view across a 9 x 7 x 3 m room, looking slightly down into a corner (three to four planes in
// view, the expensive case for the per-tile culling).
SE3<double> RoomView() {
  SE3<double> T_wc;
  T_wc.R = radcal::geometry::ExpSO3<double>(Eigen::Vector3d(-1.3, 0.4, 0.5));
  T_wc.t = Eigen::Vector3d(2.5, 2.0, 1.5);
  return T_wc;
}

void BM_RenderRoom(benchmark::State& state) {
  const bool distorted = state.range(0) != 0;
  const int supersampling = static_cast<int>(state.range(1));
  const radcal::render::RenderScene room = radcal::render::TexturedRoomScene(9.0, 7.0, 3.0, 1);
  const radcal::render::Renderer renderer(Camera(distorted), supersampling);
  radcal::render::RenderOptions options;
  options.supersampling = supersampling;
  options.noise_sigma_gray = 1.0;
  for (auto _ : state) {
    cv::Mat image = renderer.Render(room, RoomView(), options);
    benchmark::DoNotOptimize(image.data);
  }
}
BENCHMARK(BM_RenderRoom)
    ->ArgNames({"distorted", "ss"})
    ->Args({0, 2})
    ->Args({1, 2})
    ->Args({0, 3})
    ->Unit(benchmark::kMillisecond);

void BM_RenderChessboard(benchmark::State& state) {
  radcal::sim::CheckerboardOptions board;
  SE3<double> T_w_board;
  T_w_board.R = radcal::geometry::ExpSO3<double>(Eigen::Vector3d(0.1, 0.3, 0.05));
  T_w_board.t = Eigen::Vector3d(-0.5, -0.4, 2.0);
  const radcal::render::RenderScene scene = radcal::render::CheckerboardScene(board, T_w_board);
  const radcal::render::Renderer renderer(Camera(false), 2);
  radcal::render::RenderOptions options;
  options.supersampling = 2;
  for (auto _ : state) {
    cv::Mat image = renderer.Render(scene, SE3<double>::Identity(), options);
    benchmark::DoNotOptimize(image.data);
  }
}
BENCHMARK(BM_RenderChessboard)->Unit(benchmark::kMillisecond);

}  // namespace
