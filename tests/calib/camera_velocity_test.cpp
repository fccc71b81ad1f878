#include "radcal/calib/camera_velocity.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "radcal/sim/scenario.hpp"

namespace radcal::calib {
namespace {

using sim::Scenario;
using sim::ScenarioOptions;
using sim::TrajectoryProfile;

struct VelocityErrors {
  double rms_v_mps = 0.0;  // metric, after multiplying v_c by the true scale
  double rms_omega_radps = 0.0;
  double rms_speed_mps = 0.0;  // of the truth, for scale
  double rms_rate_radps = 0.0;
};

// Compares the fitted camera velocity with the simulator's analytic camera state at instants
// between the poses (every 7 ms, so most fall between two 33 ms camera frames).
VelocityErrors Compare(const CameraVelocity& camera, const Scenario& scenario) {
  VelocityErrors e;
  std::size_t n = 0;
  for (Timestamp t = camera.begin() + std::chrono::milliseconds(500);
       t < camera.end() - std::chrono::milliseconds(500); t += std::chrono::milliseconds(7)) {
    const std::optional<CameraVelocitySample> sample = camera.Evaluate(t);
    EXPECT_TRUE(sample.has_value());
    const sim::KinematicState truth = scenario.rig.CameraState(t);
    const Eigen::Vector3d v_c_truth = truth.VelocityInBody();
    e.rms_v_mps += (scenario.truth.scale * sample->v_c - v_c_truth).squaredNorm();
    e.rms_omega_radps += (sample->omega_c_radps - truth.omega_x_radps).squaredNorm();
    e.rms_speed_mps += v_c_truth.squaredNorm();
    e.rms_rate_radps += truth.omega_x_radps.squaredNorm();
    ++n;
  }
  const double count = static_cast<double>(n);
  e.rms_v_mps = std::sqrt(e.rms_v_mps / count);
  e.rms_omega_radps = std::sqrt(e.rms_omega_radps / count);
  e.rms_speed_mps = std::sqrt(e.rms_speed_mps / count);
  e.rms_rate_radps = std::sqrt(e.rms_rate_radps / count);
  return e;
}

ScenarioOptions Options(TrajectoryProfile profile, std::uint64_t seed) {
  ScenarioOptions options = ScenarioOptions::ForProfile(profile, seed);
  options.duration_s = 20.0;
  options.metric = false;
  return options;
}

// Noise-free poses: what is left is the spline's approximation error of the motion, which for
// a cubic spline falls as dt^3 (the velocity as dt^2 of the trajectory's third derivative):
// with 50 ms knots and motion below 2 Hz well under 1 % of the RMS speed and rate.
TEST(CameraVelocityTest, MatchesTheAnalyticMotionOfNoiseFreePoses) {
  for (const TrajectoryProfile profile :
       {TrajectoryProfile::kHandheld, TrajectoryProfile::kAgile}) {
    const Scenario scenario = sim::GenerateScenario(Options(profile, 11));
    const Result<CameraVelocity> camera = CameraVelocity::Fit(scenario.camera_poses);
    ASSERT_TRUE(camera.ok()) << camera.error().ToString();
    const VelocityErrors e = Compare(*camera, scenario);
    std::printf("[%s noise-free] v %.5f of %.3f m/s, omega %.5f of %.3f rad/s\n",
                sim::ToString(profile), e.rms_v_mps, e.rms_speed_mps, e.rms_omega_radps,
                e.rms_rate_radps);
    EXPECT_LT(e.rms_v_mps, 0.01 * e.rms_speed_mps);
    EXPECT_LT(e.rms_omega_radps, 0.01 * e.rms_rate_radps);
  }
}

// Noisy poses (1 mrad, 2 mm per pose at 30 Hz): differentiation amplifies the noise, and the
// knot spacing is the low-pass. A least-squares spline averages about rate x dt poses per knot, so
// the velocity noise falls roughly as sigma_p / (dt sqrt(rate dt)), i.e. as dt^-1.5: doubling dt
// from 50 to 100 ms must cut it by more than half (2^1.5 = 2.8 in theory) while the handheld
// motion (below 0.6 Hz) is still followed.
TEST(CameraVelocityTest, WiderKnotsSmoothNoisyPoses) {
  ScenarioOptions options = Options(TrajectoryProfile::kHandheld, 12);
  options.camera.rotation_sigma_rad = 0.001;
  options.camera.translation_sigma_m = 0.002;
  const Scenario scenario = sim::GenerateScenario(options);
  std::vector<VelocityErrors> errors;
  for (const int dt_ms : {50, 100}) {
    spline::PoseSplineFitOptions fit_options;
    fit_options.dt = std::chrono::milliseconds(dt_ms);
    const Result<CameraVelocity> camera = CameraVelocity::Fit(scenario.camera_poses, fit_options);
    ASSERT_TRUE(camera.ok()) << camera.error().ToString();
    errors.push_back(Compare(*camera, scenario));
    std::printf("[handheld noisy, dt %d ms] v %.4f of %.3f m/s, omega %.4f of %.3f rad/s\n", dt_ms,
                errors.back().rms_v_mps, errors.back().rms_speed_mps, errors.back().rms_omega_radps,
                errors.back().rms_rate_radps);
  }
  EXPECT_LT(errors[1].rms_v_mps, 0.5 * errors[0].rms_v_mps);
  EXPECT_LT(errors[1].rms_omega_radps, 0.5 * errors[0].rms_omega_radps);
  // With 100 ms knots the error is well below the handheld speed and rate (10 %).
  EXPECT_LT(errors[1].rms_v_mps, 0.1 * errors[1].rms_speed_mps);
  EXPECT_LT(errors[1].rms_omega_radps, 0.1 * errors[1].rms_rate_radps);
}

// The angular acceleration and dv_c/dt are the derivatives of what Evaluate returns, to the
// central-difference error (h^2 / 6 times the third derivative: on agile motion up to ~4e-3 at
// h = 1 ms, hence h = 0.1 ms).
TEST(CameraVelocityTest, DerivativesAreThoseOfTheVelocities) {
  const Scenario scenario = sim::GenerateScenario(Options(TrajectoryProfile::kAgile, 13));
  const Result<CameraVelocity> camera = CameraVelocity::Fit(scenario.camera_poses);
  ASSERT_TRUE(camera.ok());
  const Duration h = std::chrono::microseconds(100);
  for (Timestamp t = camera->begin() + std::chrono::seconds(1);
       t < camera->end() - std::chrono::seconds(1); t += std::chrono::milliseconds(311)) {
    const CameraVelocitySample s0 = *camera->Evaluate(t);
    const CameraVelocitySample sp = *camera->Evaluate(t + h);
    const CameraVelocitySample sm = *camera->Evaluate(t - h);
    const double two_h = 2.0 * ToSeconds(h);
    EXPECT_LT(((sp.v_c - sm.v_c) / two_h - s0.dv_c_dt).norm(), 1e-3 * (1.0 + s0.dv_c_dt.norm()));
    EXPECT_LT(((sp.omega_c_radps - sm.omega_c_radps) / two_h - s0.alpha_c_radps2).norm(),
              1e-3 * (1.0 + s0.alpha_c_radps2.norm()));
  }
}

TEST(CameraVelocityTest, OutsideTheDomainThereIsNoVelocity) {
  const Scenario scenario = sim::GenerateScenario(Options(TrajectoryProfile::kHandheld, 14));
  const Result<CameraVelocity> camera = CameraVelocity::Fit(scenario.camera_poses);
  ASSERT_TRUE(camera.ok());
  EXPECT_FALSE(camera->Evaluate(camera->begin() - Duration(1)).has_value());
  EXPECT_FALSE(camera->Evaluate(camera->end()).has_value());
  EXPECT_TRUE(camera->Evaluate(camera->begin()).has_value());
}

TEST(CameraVelocityTest, TooFewPosesIsAnError) {
  const Scenario scenario = sim::GenerateScenario(Options(TrajectoryProfile::kHandheld, 15));
  const std::vector<StampedPose> three(scenario.camera_poses.begin(),
                                       scenario.camera_poses.begin() + 3);
  const Result<CameraVelocity> camera = CameraVelocity::Fit(three);
  ASSERT_FALSE(camera.ok());
  EXPECT_EQ(camera.error().code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace radcal::calib
