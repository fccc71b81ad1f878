// EstimateDopplerNoise on simulated recordings: it finds the simulator's Doppler noise from a
// start far below or above it, with the default 10 % of moving points and multipath ghosts, and
// says why when a recording cannot tell.
#include "radcal/radar/doppler_noise_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "radcal/sim/scenario.hpp"

namespace radcal::radar {
namespace {

std::vector<RadarFrame> Recording(double doppler_sigma_mps, std::uint64_t seed) {
  sim::ScenarioOptions options =
      sim::ScenarioOptions::ForProfile(sim::TrajectoryProfile::kHandheld, seed);
  options.duration_s = 20.0;
  options.radar.doppler_sigma_mps = doppler_sigma_mps;
  return sim::GenerateScenario(options).radar_frames;
}

struct NoiseCase {
  double true_sigma_mps;
  double configured_sigma_mps;
};

class DopplerNoiseTest : public ::testing::TestWithParam<NoiseCase> {};

// The simulator adds angle noise (0.01 rad azimuth, 0.02 rad elevation) on top of the Doppler
// noise; at the handheld speeds (~1 m/s) it adds ~0.02 m/s in quadrature, so the estimate may
// exceed the Doppler sigma by that much, and must not fall below it by more than the statistical
// spread of a median of some 10^4 residuals (~1.5 %) plus the 3-sigma band's cut (~0.3 %).
TEST_P(DopplerNoiseTest, FindsTheSimulatedNoiseFromAnyStart) {
  const NoiseCase c = GetParam();
  EgoVelocityOptions ego_velocity;
  ego_velocity.doppler_sigma_mps = c.configured_sigma_mps;
  const Result<DopplerNoiseEstimate> estimate =
      EstimateDopplerNoise(Recording(c.true_sigma_mps, 3), ego_velocity);
  ASSERT_TRUE(estimate.ok()) << estimate.error().ToString();
  const double angle_part_mps = 0.02;
  const double upper =
      std::sqrt(c.true_sigma_mps * c.true_sigma_mps + angle_part_mps * angle_part_mps);
  EXPECT_GE(estimate->sigma_mps, 0.95 * c.true_sigma_mps);
  EXPECT_LE(estimate->sigma_mps, 1.05 * upper);
  EXPECT_GE(estimate->residuals_used, 5000u);
  EXPECT_GE(estimate->frames_used, 200u);
  EXPECT_LE(estimate->iterations, DopplerNoiseOptions{}.max_iterations);
}

INSTANTIATE_TEST_SUITE_P(Starts, DopplerNoiseTest,
                         ::testing::Values(NoiseCase{0.16, 0.05}, NoiseCase{0.05, 0.05},
                                           NoiseCase{0.05, 0.5}, NoiseCase{0.4, 0.05}));

// A car at 2-8 m/s sees its static world across many lines of sight in azimuth: the spread's
// growth with the speed across them tells the simulator's azimuth noise (0.01 rad) and the Doppler
// noise without it. Its scatterers lie near the horizon, so the elevation noise (0.02 rad) barely
// widens the spread there: it is measured to within the error bound or not at all, never guessed.
// Walking pace tells neither angle.
TEST(DopplerNoise, MeasuresTheAngleNoiseOfAFastRecording) {
  sim::ScenarioOptions options =
      sim::ScenarioOptions::ForProfile(sim::TrajectoryProfile::kVehicle, 8);
  options.duration_s = 60.0;
  const sim::Scenario car = sim::GenerateScenario(options);
  const Result<DopplerNoiseEstimate> fast = EstimateDopplerNoise(car.radar_frames, {});
  ASSERT_TRUE(fast.ok()) << fast.error().ToString();
  std::printf("car: sigma %.4f m/s, Doppler alone %.4f m/s, azimuth %s, elevation %s\n",
              fast->sigma_mps, fast->doppler_only_sigma_mps,
              fast->azimuth_sigma_rad ? std::to_string(*fast->azimuth_sigma_rad).c_str() : "-",
              fast->elevation_sigma_rad ? std::to_string(*fast->elevation_sigma_rad).c_str() : "-");
  ASSERT_TRUE(fast->azimuth_sigma_rad.has_value());
  EXPECT_NEAR(*fast->azimuth_sigma_rad, options.radar.azimuth_sigma_rad, 0.002);
  if (fast->elevation_sigma_rad.has_value()) {
    EXPECT_NEAR(*fast->elevation_sigma_rad, options.radar.elevation_sigma_rad, 0.005);
  }
  EXPECT_NEAR(fast->doppler_only_sigma_mps, options.radar.doppler_sigma_mps, 0.003);
  EXPECT_GT(fast->sigma_mps, fast->doppler_only_sigma_mps);

  const Result<DopplerNoiseEstimate> slow = EstimateDopplerNoise(Recording(0.05, 3), {});
  ASSERT_TRUE(slow.ok()) << slow.error().ToString();
  EXPECT_FALSE(slow->azimuth_sigma_rad.has_value()) << *slow->azimuth_sigma_rad;
  EXPECT_FALSE(slow->elevation_sigma_rad.has_value()) << *slow->elevation_sigma_rad;
  EXPECT_NEAR(slow->doppler_only_sigma_mps, 0.05, 0.005);
}

TEST(DopplerNoise, TooLittleDataIsAnErrorThatSaysSo) {
  std::vector<RadarFrame> frames = Recording(0.1, 4);
  frames.resize(3);
  const Result<DopplerNoiseEstimate> estimate = EstimateDopplerNoise(frames, EgoVelocityOptions{});
  ASSERT_FALSE(estimate.ok());
  EXPECT_EQ(estimate.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(estimate.error().message.find("at least 200 needed"), std::string::npos)
      << estimate.error().message;
  EXPECT_FALSE(EstimateDopplerNoise({}, EgoVelocityOptions{}).ok());
}

TEST(DopplerNoise, InvalidOptionsAreRefused) {
  DopplerNoiseOptions options;
  options.start_sigma_mps = 0.0;
  const Result<DopplerNoiseEstimate> estimate =
      EstimateDopplerNoise(Recording(0.1, 5), EgoVelocityOptions{}, options);
  ASSERT_FALSE(estimate.ok());
  EXPECT_EQ(estimate.error().code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace radcal::radar
