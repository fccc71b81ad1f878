// Visual odometry cost per 640 x 480 frame on one core: the handheld camera trajectory of the
// simulator inside a textured room, rendered once outside the timed loop (10 s, 300 frames, 2 gray
// levels of noise, mild barrel distortion). Each iteration runs a fresh odometry over the whole
// sequence and times every frame, so the counters give the median and the tail per frame, keyframes
// (triangulation + windowed bundle adjustment + corner detection) included. OpenCV is held to one
// thread. Each frame is timed twice: wall clock (median_ms, what a live camera sees) and the
// thread's CPU time (median_cpu_ms, which other processes on a shared machine do not inflate).
// Target: median <= 10 ms per frame (Release).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <opencv2/core.hpp>
#include <vector>

#include "radcal/render/render_scene.hpp"
#include "radcal/render/renderer.hpp"
#include "radcal/sim/scenario.hpp"
#include "radcal/vo/visual_odometry.hpp"

namespace {

using radcal::Timestamp;

double ThreadCpuMs() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) * 1e3 + static_cast<double>(now.tv_nsec) * 1e-6;
}

struct Sequence {
  radcal::camera::CameraModel camera;
  std::vector<cv::Mat> frames;
  std::vector<Timestamp> stamps;
};

Sequence RenderHandheldSequence() {
  Sequence sequence;
  radcal::camera::CameraModel& camera = sequence.camera;
  camera.width_px = 640;
  camera.height_px = 480;
  camera.fx_px = 500.0;
  camera.fy_px = 500.0;
  camera.cx_px = 319.5;
  camera.cy_px = 239.5;
  camera.distortion = radcal::camera::DistortionModel::kRadialTangential;
  camera.distortion_coefficients = {-0.08, 0.01, 0.0005, -0.0003};
  radcal::sim::ScenarioOptions options =
      radcal::sim::ScenarioOptions::ForProfile(radcal::sim::TrajectoryProfile::kHandheld, 7);
  options.duration_s = 10.0;
  const radcal::sim::Scenario scenario = radcal::sim::GenerateScenario(options);
  const radcal::render::RenderScene room =
      radcal::render::TexturedRoomScene(scenario.scene.bounds_s, 7);
  radcal::render::RenderOptions render_options;
  render_options.supersampling = 2;
  render_options.noise_sigma_gray = 2.0;
  const radcal::render::Renderer renderer(camera, render_options.supersampling);
  for (const radcal::StampedPose& pose : scenario.camera_poses) {
    render_options.noise_seed = sequence.frames.size() + 1;
    sequence.frames.push_back(
        renderer.Render(room, scenario.rig.CameraState(pose.stamp).T_sx, render_options));
    sequence.stamps.push_back(pose.stamp);
  }
  return sequence;
}

void BM_VisualOdometryPerFrame640x480(benchmark::State& state) {
  cv::setNumThreads(1);
  const Sequence sequence = RenderHandheldSequence();
  std::vector<double> frame_ms;
  std::vector<double> frame_cpu_ms;
  std::size_t with_pose = 0;
  for (auto _ : state) {
    radcal::vo::VisualOdometry vo(sequence.camera, radcal::vo::VoOptions{});
    for (std::size_t i = 0; i < sequence.frames.size(); ++i) {
      const double cpu_start = ThreadCpuMs();
      const auto start = std::chrono::steady_clock::now();
      const radcal::vo::VoFrameResult result =
          vo.ProcessFrame(sequence.frames[i], sequence.stamps[i]);
      const auto stop = std::chrono::steady_clock::now();
      frame_cpu_ms.push_back(ThreadCpuMs() - cpu_start);
      benchmark::DoNotOptimize(result);
      frame_ms.push_back(std::chrono::duration<double, std::milli>(stop - start).count());
      with_pose += result.HasPose() ? 1 : 0;
    }
  }
  std::sort(frame_ms.begin(), frame_ms.end());
  std::sort(frame_cpu_ms.begin(), frame_cpu_ms.end());
  const auto quantile = [](const std::vector<double>& sorted, double q) {
    return sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))];
  };
  state.counters["median_ms"] = quantile(frame_ms, 0.5);
  state.counters["p90_ms"] = quantile(frame_ms, 0.9);
  state.counters["max_ms"] = frame_ms.back();
  state.counters["median_cpu_ms"] = quantile(frame_cpu_ms, 0.5);
  state.counters["p90_cpu_ms"] = quantile(frame_cpu_ms, 0.9);
  state.counters["pose_fraction"] =
      static_cast<double>(with_pose) / static_cast<double>(frame_ms.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(frame_ms.size()));
}
BENCHMARK(BM_VisualOdometryPerFrame640x480)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
