// The estimator's steady state makes no allocation: every global operator new of this test
// binary is counted (allocation_counter.cpp), and a window around Estimate calls must see none.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "radcal/radar/ego_velocity_estimator.hpp"
#include "radcal/sim/scenario.hpp"

namespace radcal::radar {
namespace {

TEST(EgoVelocityAllocationTest, SteadyStateDoesNotAllocate) {
  if (!AllocationCountingAvailable()) GTEST_SKIP() << "AddressSanitizer owns operator new";
  sim::ScenarioOptions scenario_options =
      sim::ScenarioOptions::ForProfile(sim::TrajectoryProfile::kHandheld, 5);
  scenario_options.duration_s = 5.0;
  scenario_options.radar.outlier_fraction = 0.2;
  const sim::Scenario scenario = sim::GenerateScenario(scenario_options);
  for (const bool unwrap : {false, true}) {
    EgoVelocityOptions options;
    if (unwrap) options.doppler_ambiguity_mps = 0.8;
    EgoVelocityEstimator estimator(options);
    EgoVelocityResult result;
    // Warm up on the largest frame so that every buffer reaches its final capacity.
    const RadarFrame* largest = &scenario.radar_frames.front();
    for (const RadarFrame& frame : scenario.radar_frames) {
      if (frame.points.size() > largest->points.size()) largest = &frame;
    }
    estimator.Estimate(*largest, &result);
    estimator.Estimate(*largest, &result);
    const long before = AllocationCount();
    std::size_t estimates = 0;
    for (const RadarFrame& frame : scenario.radar_frames) {
      estimator.Estimate(frame, &result);
      estimates += HasEstimate(result.status) ? 1U : 0U;
    }
    EXPECT_EQ(AllocationCount() - before, 0) << "unwrap " << unwrap;
    EXPECT_GT(estimates, scenario.radar_frames.size() / 2);
  }
}

}  // namespace
}  // namespace radcal::radar
