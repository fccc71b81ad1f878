// Simulator cost: one minute of a handheld scenario (1200 radar frames, 1800 camera poses), with
// camera poses from the truth and from the checkerboard through the product's PnP. Other modules'
// tests generate scenarios of this size, so this is what a test pays for its data. Target
// (Release, one core): truth under 0.5 s, checkerboard PnP under 1 s.
#include <benchmark/benchmark.h>

#include "radcal/sim/scenario.hpp"

namespace {

using radcal::sim::CameraPoseSource;
using radcal::sim::ScenarioOptions;
using radcal::sim::TrajectoryProfile;

void Generate(benchmark::State& state, CameraPoseSource source) {
  ScenarioOptions options = ScenarioOptions::ForProfile(TrajectoryProfile::kHandheld, 45);
  options.duration_s = 60.0;
  options.camera.source = source;
  for (auto _ : state) {
    const radcal::sim::Scenario scenario = radcal::sim::GenerateScenario(options);
    benchmark::DoNotOptimize(scenario.radar_frames.data());
    state.counters["radar_frames"] = static_cast<double>(scenario.radar_frames.size());
  }
}

void BM_SixtySecondsFromTheTruth(benchmark::State& state) {
  Generate(state, CameraPoseSource::kTruth);
}
BENCHMARK(BM_SixtySecondsFromTheTruth)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_SixtySecondsThroughCheckerboardPnp(benchmark::State& state) {
  Generate(state, CameraPoseSource::kCheckerboardPnp);
}
BENCHMARK(BM_SixtySecondsThroughCheckerboardPnp)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
