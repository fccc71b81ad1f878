// Ego-velocity cost per radar frame: 64 points with 20 % outliers (half multipath ghosts, half
// moving objects), the budget of a TI sensor's point list, from a simulated handheld scenario.
// The frames are generated once, outside the timed loop, and cycled through so that one lucky
// frame does not flatter the number. The result object is reused, as a streaming caller does, so
// the timed loop makes no allocation. Target: median <= 20 us on one core (Release).
#include <benchmark/benchmark.h>

#include <cstddef>
#include <vector>

#include "radcal/radar/ego_velocity_estimator.hpp"
#include "radcal/sim/scenario.hpp"

namespace {

using radcal::RadarFrame;
using radcal::radar::EgoVelocityEstimator;
using radcal::radar::EgoVelocityFit;
using radcal::radar::EgoVelocityOptions;
using radcal::radar::EgoVelocityResult;

std::vector<RadarFrame> SixtyFourPointFrames() {
  radcal::sim::ScenarioOptions options =
      radcal::sim::ScenarioOptions::ForProfile(radcal::sim::TrajectoryProfile::kHandheld, 3);
  options.duration_s = 30.0;
  options.radar.outlier_fraction = 0.2;
  options.radar.max_points = 64;
  std::vector<RadarFrame> frames;
  for (RadarFrame& frame : radcal::sim::GenerateScenario(options).radar_frames) {
    if (frame.points.size() == 64) frames.push_back(std::move(frame));
  }
  return frames;
}

void Run(benchmark::State& state, const EgoVelocityOptions& options) {
  const std::vector<RadarFrame> frames = SixtyFourPointFrames();
  if (frames.empty()) {
    state.SkipWithError("no 64-point frames");
    return;
  }
  EgoVelocityEstimator estimator(options);
  EgoVelocityResult result;
  std::size_t k = 0;
  for (auto _ : state) {
    estimator.Estimate(frames[k], &result);
    benchmark::DoNotOptimize(result.v_r_mps.data());
    k = k + 1 == frames.size() ? 0 : k + 1;
  }
  state.counters["frames"] = static_cast<double>(frames.size());
}

void BM_EgoVelocityLeastSquares64(benchmark::State& state) {
  Run(state, EgoVelocityOptions{});
}
BENCHMARK(BM_EgoVelocityLeastSquares64)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_EgoVelocityOrthogonalDistance64(benchmark::State& state) {
  EgoVelocityOptions options;
  options.fit = EgoVelocityFit::kOrthogonalDistance;
  Run(state, options);
}
BENCHMARK(BM_EgoVelocityOrthogonalDistance64)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_EgoVelocityUnwrapping64(benchmark::State& state) {
  // v_max above every Doppler of the scenario: the cost of unwrapping without its failures.
  EgoVelocityOptions options;
  options.doppler_ambiguity_mps = 5.0;
  Run(state, options);
}
BENCHMARK(BM_EgoVelocityUnwrapping64)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
