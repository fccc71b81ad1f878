// Batch calibration cost and accuracy (Release, one thread).
//
//   BM_BatchCalibration/<residual>/<window s>/<points per frame>/<knot spacing ms>
// times one CalibrateBatch on a simulated handheld window (20 Hz radar, 30 Hz camera with 1 mrad /
// 1 mm pose noise, unknown scale) from the truth moved by 3 deg, 3 cm, 5 ms and 3 %; the counters
// are that run's errors and its reported stddev, so that knot spacings and residuals can be
// compared on accuracy as well as time. The scenario is generated outside the timed loop.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <tuple>

#include "radcal/calib/batch_calibrator.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/sim/random.hpp"
#include "radcal/sim/scenario.hpp"

namespace {

using radcal::calib::BatchCalibrationOptions;
using radcal::calib::CalibrationParameters;
using radcal::calib::CalibrationResult;
using radcal::calib::RadarResidualKind;

constexpr double kDeg = std::numbers::pi / 180.0;

const radcal::sim::Scenario& CachedScenario(radcal::sim::TrajectoryProfile profile, int window_s,
                                            int points, std::uint64_t seed) {
  static std::map<std::tuple<int, int, int, std::uint64_t>, radcal::sim::Scenario> cache;
  const auto key = std::make_tuple(static_cast<int>(profile), window_s, points, seed);
  auto it = cache.find(key);
  if (it == cache.end()) {
    radcal::sim::ScenarioOptions options = radcal::sim::ScenarioOptions::ForProfile(profile, seed);
    options.duration_s = window_s;
    options.metric = false;
    options.radar.max_points = static_cast<std::size_t>(points);
    options.camera.rotation_sigma_rad = 1e-3;
    options.camera.translation_sigma_m = 1e-3;
    it = cache.emplace(key, radcal::sim::GenerateScenario(options)).first;
  }
  return it->second;
}

CalibrationParameters Guess(const radcal::sim::Scenario& scenario) {
  CalibrationParameters guess;
  guess.T_cr = scenario.truth.T_cr;
  guess.T_cr.R =
      radcal::geometry::ExpSO3<double>(Eigen::Vector3d(3.0 * kDeg, 0.0, 0.0)) * guess.T_cr.R;
  guess.T_cr.t += Eigen::Vector3d(0.03, 0.0, 0.0);
  guess.time_offset_s = radcal::ToSeconds(scenario.truth.time_offset) + 0.005;
  guess.scale = scenario.truth.scale * 1.03;
  return guess;
}

void Report(benchmark::State& state, const radcal::sim::Scenario& scenario,
            const CalibrationResult& r) {
  const Eigen::Vector3d rot =
      radcal::geometry::LogSO3<double>(r.parameters.T_cr.R * scenario.truth.T_cr.R.transpose());
  state.counters["ok"] = r.ok() ? 1.0 : 0.0;
  state.counters["iterations"] = r.solver.iterations;
  state.counters["rot_err_deg"] = rot.norm() / kDeg;
  state.counters["t_err_mm"] = 1e3 * (r.parameters.T_cr.t - scenario.truth.T_cr.t).norm();
  state.counters["tau_err_ms"] =
      1e3 * std::abs(r.parameters.time_offset_s - radcal::ToSeconds(scenario.truth.time_offset));
  state.counters["scale_err_pct"] =
      100.0 * std::abs(r.parameters.scale / scenario.truth.scale - 1.0);
  if (r.has_covariance) {
    state.counters["tau_sd_ms"] = 1e3 * r.stddev[6];
    state.counters["t_sd_mm"] = 1e3 * r.stddev.segment<3>(3).norm();
  }
  state.counters["solve_s"] = r.solver.solve_time_s;
  state.counters["covariance_s"] = r.solver.covariance_time_s;
}

void BM_BatchCalibration(benchmark::State& state) {
  const auto kind = static_cast<RadarResidualKind>(state.range(0));
  const int window_s = static_cast<int>(state.range(1));
  const int points = static_cast<int>(state.range(2));
  const radcal::sim::Scenario& scenario =
      CachedScenario(radcal::sim::TrajectoryProfile::kHandheld, window_s, points, 1);
  BatchCalibrationOptions options;
  options.radar_residual = kind;
  options.knot_spacing = std::chrono::milliseconds(state.range(3));
  const CalibrationParameters guess = Guess(scenario);
  CalibrationResult result;
  for (auto _ : state) {
    result =
        radcal::calib::CalibrateBatch(scenario.radar_frames, scenario.camera_poses, guess, options);
    benchmark::DoNotOptimize(result);
  }
  Report(state, scenario, result);
}

void Arguments(benchmark::internal::Benchmark* b) {
  for (int kind : {0, 1}) {
    // The 60 s reference window at each knot spacing.
    for (int dt_ms : {50, 100, 150, 200}) b->Args({kind, 60, 64, dt_ms});
    // Growth with window length and with points per frame at the default spacing.
    for (int window_s : {15, 30, 120}) b->Args({kind, window_s, 64, 100});
    for (int points : {16, 32, 128}) b->Args({kind, 60, points, 100});
  }
}

BENCHMARK(BM_BatchCalibration)
    ->Apply(Arguments)
    ->ArgNames({"residual", "window_s", "points", "knot_ms"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

}  // namespace
