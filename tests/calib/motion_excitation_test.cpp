// MeasureMotionExcitation on the simulator's three motions, from the poses a calibration gets
// (checkerboard PnP at 0.4 px for handheld and agile, 1 mrad / 1 mm noise for the car): the car
// turns about one axis and travels along its nose, the others do neither.
#include "radcal/calib/motion_excitation.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "radcal/sim/scenario.hpp"

namespace radcal::calib {
namespace {

MotionExcitation Measure(sim::TrajectoryProfile profile, std::uint64_t seed) {
  sim::ScenarioOptions options = sim::ScenarioOptions::ForProfile(profile, seed);
  options.duration_s = 30.0;
  if (profile != sim::TrajectoryProfile::kVehicle) {
    options.metric = false;
    options.camera.source = sim::CameraPoseSource::kCheckerboardPnp;
    options.camera.board.corner_sigma_px = 0.4;
  } else {
    // Pose noise makes the spline's angular velocity wobble about every axis; the gate must not
    // take that for a second rotation axis.
    options.metric = true;
    options.camera.rotation_sigma_rad = 1e-3;
    options.camera.translation_sigma_m = 1e-3;
  }
  const sim::Scenario scenario = sim::GenerateScenario(options);
  const Result<CameraVelocity> camera = CameraVelocity::Fit(scenario.camera_poses);
  EXPECT_TRUE(camera.ok());
  const MotionExcitation e = MeasureMotionExcitation(*camera);
  std::printf("%s seed %llu: axis rates %.3f %.3f %.3f rad/s, direction spread %.4f %.4f %.4f\n",
              sim::ToString(profile), static_cast<unsigned long long>(seed), e.axis_rates_radps[0],
              e.axis_rates_radps[1], e.axis_rates_radps[2], e.direction_spread[0],
              e.direction_spread[1], e.direction_spread[2]);
  return e;
}

TEST(MotionExcitation, APlanarCarCannotShowTheExtrinsic) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const MotionExcitation e = Measure(sim::TrajectoryProfile::kVehicle, seed);
    EXPECT_FALSE(e.Sufficient());
    EXPECT_FALSE(e.rotates_about_two_axes);
    EXPECT_FALSE(e.direction_varies);
    EXPECT_NE(e.description.find("one axis only"), std::string::npos) << e.description;
    EXPECT_NEAR(e.direction_spread.sum(), 1.0, 1e-9);
  }
}

TEST(MotionExcitation, HandheldAndAgileMotionCan) {
  for (const sim::TrajectoryProfile profile :
       {sim::TrajectoryProfile::kHandheld, sim::TrajectoryProfile::kAgile}) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      const MotionExcitation e = Measure(profile, seed);
      EXPECT_TRUE(e.Sufficient()) << sim::ToString(profile) << " seed " << seed;
      EXPECT_TRUE(e.description.empty());
    }
  }
}

}  // namespace
}  // namespace radcal::calib
