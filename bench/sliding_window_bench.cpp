// Cost per measurement of the online calibration's sliding window: AddRadarFrame (64 points,
// ego-velocity estimated on arrival, trimming) and AddCameraPose (local spline solve, trimming),
// alone and interleaved as a 20 Hz radar and a 30 Hz camera deliver them; and the once-a-second
// work of the daemon on a full 60 s window: the excitation monitor and a snapshot. The data are a
// simulated 60 s handheld scenario, generated once outside the timed loops and replayed lap after
// lap with the stamps moved on (each lap a new camera segment), after a first lap that fills the
// window, so the timed loops run at the steady state: window full, trimming every measurement.
#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "radcal/online/excitation_monitor.hpp"
#include "radcal/online/sliding_window.hpp"
#include "radcal/sim/scenario.hpp"

namespace {

using radcal::Duration;
using radcal::RadarFrame;
using radcal::StampedPose;
using radcal::online::ExcitationMonitor;
using radcal::online::SlidingWindow;

const radcal::sim::Scenario& Handheld() {
  static const radcal::sim::Scenario scenario = [] {
    radcal::sim::ScenarioOptions options =
        radcal::sim::ScenarioOptions::ForProfile(radcal::sim::TrajectoryProfile::kHandheld, 3);
    options.metric = false;
    options.camera.rotation_sigma_rad = 1e-3;
    options.camera.translation_sigma_m = 2e-3;
    return radcal::sim::GenerateScenario(options);
  }();
  return scenario;
}

// One measurement of the replayed stream: a radar frame or a camera pose, in stamp order.
class Stream {
 public:
  explicit Stream(const radcal::sim::Scenario& scenario, bool radar, bool camera)
      : scenario_(scenario), radar_(radar), camera_(camera) {}

  void FeedOne(SlidingWindow* window) {
    const std::vector<RadarFrame>& frames = scenario_.radar_frames;
    const std::vector<StampedPose>& poses = scenario_.camera_poses;
    if ((!radar_ || i_ == frames.size()) && (!camera_ || j_ == poses.size())) NextLap();
    const bool take_radar = radar_ && i_ < frames.size() &&
                            (!camera_ || j_ == poses.size() || frames[i_].stamp <= poses[j_].stamp);
    if (take_radar) {
      RadarFrame frame = frames[i_++];
      frame.stamp += offset_;
      benchmark::DoNotOptimize(window->AddRadarFrame(std::move(frame)));
    } else {
      StampedPose pose = poses[j_++];
      pose.stamp += offset_;
      pose.segment = lap_;
      benchmark::DoNotOptimize(window->AddCameraPose(pose));
    }
  }

  std::size_t lap_size() const {
    return (radar_ ? scenario_.radar_frames.size() : 0) +
           (camera_ ? scenario_.camera_poses.size() : 0);
  }

 private:
  void NextLap() {
    i_ = 0;
    j_ = 0;
    ++lap_;
    offset_ += radcal::DurationFromSeconds(scenario_.options.duration_s + 1.0);
  }

  const radcal::sim::Scenario& scenario_;
  bool radar_;
  bool camera_;
  std::size_t i_ = 0;
  std::size_t j_ = 0;
  std::uint32_t lap_ = 0;
  Duration offset_{0};
};

void RunStream(benchmark::State& state, bool radar, bool camera) {
  SlidingWindow window;
  Stream stream(Handheld(), radar, camera);
  for (std::size_t k = 0; k < stream.lap_size(); ++k) stream.FeedOne(&window);  // fill
  for (auto _ : state) stream.FeedOne(&window);
  state.counters["frames"] = static_cast<double>(window.radar_frames().size());
  state.counters["poses"] = static_cast<double>(window.camera_poses().size());
}

void BM_WindowAddRadarFrame(benchmark::State& state) {
  RunStream(state, true, false);
}
BENCHMARK(BM_WindowAddRadarFrame)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_WindowAddCameraPose(benchmark::State& state) {
  RunStream(state, false, true);
}
BENCHMARK(BM_WindowAddCameraPose)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

// Per measurement of the interleaved stream (20 frames + 30 poses per second).
void BM_WindowAddMeasurement(benchmark::State& state) {
  RunStream(state, true, true);
}
BENCHMARK(BM_WindowAddMeasurement)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

// A full 60 s window, as the daemon sees it once a second.
SlidingWindow FullWindow() {
  SlidingWindow window;
  Stream stream(Handheld(), true, true);
  for (std::size_t k = 0; k < stream.lap_size(); ++k) stream.FeedOne(&window);
  return window;
}

void BM_ExcitationMonitorEvaluate(benchmark::State& state) {
  const SlidingWindow window = FullWindow();
  const ExcitationMonitor monitor;
  for (auto _ : state) {
    benchmark::DoNotOptimize(monitor.Evaluate(window, window.end()).ready);
  }
}
BENCHMARK(BM_ExcitationMonitorEvaluate)->Unit(benchmark::kMillisecond);

void BM_WindowSnapshot(benchmark::State& state) {
  const SlidingWindow window = FullWindow();
  for (auto _ : state) benchmark::DoNotOptimize(window.Snapshot().radar_frames.data());
}
BENCHMARK(BM_WindowSnapshot)->Unit(benchmark::kMillisecond);

}  // namespace
