// The closed-form start of a calibration on a 60 s window (1200 radar frames, 1800 camera poses,
// unknown scale, perturbed mounting): the camera's smoothing-spline fit and the closed form with
// its time-offset search, timed apart. The radar frames go through the ego-velocity estimator
// once, outside the timed loops, as the pipeline does before either stage.
#include <benchmark/benchmark.h>

#include <cstddef>
#include <vector>

#include "radcal/calib/camera_velocity.hpp"
#include "radcal/calib/closed_form_calibration.hpp"
#include "radcal/radar/ego_velocity_estimator.hpp"
#include "radcal/sim/scenario.hpp"

namespace {

using radcal::calib::CameraVelocity;
using radcal::calib::ClosedFormRadarSample;

const radcal::sim::Scenario& SixtySecondWindow() {
  static const radcal::sim::Scenario scenario = [] {
    radcal::sim::ScenarioOptions options =
        radcal::sim::ScenarioOptions::ForProfile(radcal::sim::TrajectoryProfile::kHandheld, 28);
    options.metric = false;
    options.mounting.kind = radcal::sim::MountingKind::kPerturbed;
    options.max_abs_time_offset_s = 0.1;
    return radcal::sim::GenerateScenario(options);
  }();
  return scenario;
}

std::vector<ClosedFormRadarSample> EgoVelocities(const radcal::sim::Scenario& scenario) {
  radcal::radar::EgoVelocityEstimator estimator{radcal::radar::EgoVelocityOptions{}};
  radcal::radar::EgoVelocityResult ego;
  std::vector<ClosedFormRadarSample> samples;
  for (const radcal::RadarFrame& frame : scenario.radar_frames) {
    estimator.Estimate(frame, &ego);
    if (!radcal::radar::HasEstimate(ego.status) || ego.planar) continue;
    samples.push_back({frame.stamp, ego.v_r_mps, ego.covariance_v_r});
  }
  return samples;
}

void BM_CameraSplineFit60s(benchmark::State& state) {
  const radcal::sim::Scenario& scenario = SixtySecondWindow();
  for (auto _ : state) {
    radcal::Result<CameraVelocity> camera = CameraVelocity::Fit(scenario.camera_poses);
    if (!camera.ok()) state.SkipWithError("the spline fit failed");
    benchmark::DoNotOptimize(camera);
  }
}
BENCHMARK(BM_CameraSplineFit60s)->Unit(benchmark::kMillisecond);

void BM_ClosedForm60s(benchmark::State& state) {
  const radcal::sim::Scenario& scenario = SixtySecondWindow();
  const std::vector<ClosedFormRadarSample> samples = EgoVelocities(scenario);
  const radcal::Result<CameraVelocity> camera = CameraVelocity::Fit(scenario.camera_poses);
  if (!camera.ok()) {
    state.SkipWithError("the spline fit failed");
    return;
  }
  std::size_t tau_evaluations = 0;
  for (auto _ : state) {
    radcal::Result<radcal::calib::ClosedFormResult> result =
        radcal::calib::SolveClosedForm(*camera, samples);
    if (!result.ok()) {
      state.SkipWithError("the closed form failed");
      break;
    }
    tau_evaluations = result->cost_curve.size();
    benchmark::DoNotOptimize(result);
  }
  state.counters["tau_evaluations"] = static_cast<double>(tau_evaluations);
  state.counters["radar_frames"] = static_cast<double>(samples.size());
}
BENCHMARK(BM_ClosedForm60s)->Unit(benchmark::kMillisecond);

}  // namespace
