// ExcitationMonitor on simulated motion fed through a SlidingWindow: handheld and agile motion
// make it ready; a planar car (yaw only), a standstill, lost camera tracking and a radar with too
// few static points each keep it not ready, with the words a driver can act on.
#include "radcal/online/excitation_monitor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "window_test_support.hpp"

namespace radcal::online {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
using testing::CachedScenario;

bool Needs(const ExcitationReport& report, const std::string& words) {
  for (const std::string& phrase : report.needed) {
    if (phrase.find(words) != std::string::npos) return true;
  }
  return false;
}

ExcitationReport EvaluateAtEnd(const std::vector<RadarFrame>& frames,
                               const std::vector<StampedPose>& poses,
                               const ExcitationMonitorOptions& options = {}) {
  SlidingWindow window;
  testing::Feed(frames, poses, &window);
  const Timestamp now = window.end() + milliseconds(20);
  window.Trim(now);
  const ExcitationReport report = ExcitationMonitor(options).Evaluate(window, now);
  std::printf("%s\n", report.Describe().c_str());
  return report;
}

ExcitationReport EvaluateScenario(const sim::Scenario& scenario,
                                  const ExcitationMonitorOptions& options = {}) {
  return EvaluateAtEnd(scenario.radar_frames, scenario.camera_poses, options);
}

TEST(ExcitationMonitorTest, HandheldAndAgileMotionAreReady) {
  for (const sim::TrajectoryProfile profile :
       {sim::TrajectoryProfile::kHandheld, sim::TrajectoryProfile::kAgile}) {
    for (const std::uint64_t seed : {1, 2}) {
      const ExcitationReport report = EvaluateScenario(CachedScenario(profile, seed));
      EXPECT_TRUE(report.ready) << sim::ToString(profile) << " seed " << seed;
      EXPECT_TRUE(report.enough_data);
      EXPECT_TRUE(report.needed.empty());
      for (const GroupExcitation& g : report.groups) {
        EXPECT_TRUE(g.shown) << ToString(g.group);
        EXPECT_GE(g.measure, g.threshold) << ToString(g.group);
        EXPECT_TRUE(g.needed.empty());
      }
      EXPECT_NEAR(report.span_s, 60.0, 0.2);
      EXPECT_GT(report.camera_coverage, 0.99);
      EXPECT_GT(report.usable_radar_share, 0.9);
      EXPECT_NEAR(report.stretch_s, 60.0, 0.5);
      EXPECT_LT(report.standstill_s, 1.0);
      EXPECT_EQ(report.Describe().rfind("ready", 0), 0u) << report.Describe();
    }
  }
}

// A car on a plane turns about its yaw axis alone and travels along its nose: the lever arm
// along the yaw axis and the rotation about the direction of travel are unseen. Speed and its
// changes show the scale and the time offset.
TEST(ExcitationMonitorTest, APlanarCarIsNotReadyAndIsToldWhatToDo) {
  for (const std::uint64_t seed : {1, 2}) {
    const ExcitationReport report =
        EvaluateScenario(CachedScenario(sim::TrajectoryProfile::kVehicle, seed));
    EXPECT_FALSE(report.ready);
    EXPECT_TRUE(report.enough_data);
    EXPECT_FALSE(report.group(ParameterGroup::kTranslation).shown);
    EXPECT_FALSE(report.group(ParameterGroup::kRotation).shown);
    EXPECT_TRUE(report.group(ParameterGroup::kTimeOffset).shown);
    EXPECT_TRUE(report.group(ParameterGroup::kScale).shown);
    EXPECT_EQ(report.group(ParameterGroup::kTranslation).needed,
              "drive over a bump or pitch the rig");
    EXPECT_TRUE(Needs(report, "drive over a bump or pitch the rig"));
    EXPECT_TRUE(Needs(report, "move sideways or up and down"));
    EXPECT_EQ(report.needed.size(), 2u);
    const std::string line = report.Describe();
    EXPECT_EQ(line.rfind("not ready: ", 0), 0u) << line;
    EXPECT_NE(line.find("translation no"), std::string::npos) << line;
  }
}

// A rig that stands still for a minute: the radar reports zero velocity, the camera poses only
// their noise.
TEST(ExcitationMonitorTest, AStandstillIsNotReady) {
  const sim::Scenario& moving = CachedScenario(sim::TrajectoryProfile::kHandheld, 1);
  std::vector<RadarFrame> frames = moving.radar_frames;
  for (RadarFrame& frame : frames) {
    for (RadarPoint& p : frame.points) p.doppler_mps = 0.01f * std::sin(p.x_m * 37.0f);
  }
  std::vector<StampedPose> poses = moving.camera_poses;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    poses[i].q_world_body = moving.camera_poses.front().q_world_body;
    poses[i].p_world_body = moving.camera_poses.front().p_world_body +
                            1e-3 * Eigen::Vector3d(std::sin(1.3 * i), std::cos(2.1 * i), 0.0);
  }
  const ExcitationReport report = EvaluateAtEnd(frames, poses);
  EXPECT_FALSE(report.ready);
  EXPECT_FALSE(report.enough_data);
  EXPECT_GT(report.standstill_s, 59.0);
  EXPECT_LT(report.moving_s, 0.1);
  EXPECT_LT(report.rms_radar_speed_mps, 0.01);
  EXPECT_FALSE(report.group(ParameterGroup::kScale).shown);
  EXPECT_FALSE(report.group(ParameterGroup::kRotation).shown);
  EXPECT_FALSE(report.group(ParameterGroup::kTimeOffset).shown);
  EXPECT_FALSE(report.group(ParameterGroup::kTranslation).shown);
  EXPECT_TRUE(Needs(report, "keep moving"));
  EXPECT_TRUE(Needs(report, "move faster than a slow walk"));
  EXPECT_TRUE(Needs(report, "turn left and right and pitch the rig"));
  EXPECT_FALSE(Needs(report, "keep the camera tracking"));
}

// Tracking lost for half the window: the motion before and after is fine, but the poses cover
// too little of it.
TEST(ExcitationMonitorTest, LostCameraTrackingIsNotReady) {
  const sim::Scenario& scenario = CachedScenario(sim::TrajectoryProfile::kHandheld, 1);
  std::vector<StampedPose> poses;
  const Timestamp lost = scenario.camera_poses.front().stamp + seconds(10);
  const Timestamp found = lost + seconds(30);
  for (const StampedPose& p : scenario.camera_poses) {
    if (p.stamp < lost || p.stamp >= found) poses.push_back(p);
  }
  const ExcitationReport report = EvaluateAtEnd(scenario.radar_frames, poses);
  EXPECT_FALSE(report.ready);
  EXPECT_FALSE(report.enough_data);
  EXPECT_NEAR(report.camera_coverage, 0.5, 0.02);
  EXPECT_NEAR(report.stretch_s, 20.0, 0.5);
  EXPECT_TRUE(Needs(report, "keep the camera tracking"));
  // The motion itself shows everything.
  for (const GroupExcitation& g : report.groups) EXPECT_TRUE(g.shown) << ToString(g.group);
}

// Frames with only a handful of points give no ego-velocity.
TEST(ExcitationMonitorTest, TooFewStaticRadarPointsAreNotReady) {
  const sim::Scenario& scenario = CachedScenario(sim::TrajectoryProfile::kHandheld, 1);
  std::vector<RadarFrame> frames = scenario.radar_frames;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (i % 4 != 0) frames[i].points.resize(std::min<std::size_t>(frames[i].points.size(), 8));
  }
  const ExcitationReport report = EvaluateAtEnd(frames, scenario.camera_poses);
  EXPECT_FALSE(report.ready);
  EXPECT_NEAR(report.usable_radar_share, 0.25, 0.03);
  EXPECT_TRUE(Needs(report, "the radar sees too few static objects"));
  EXPECT_FALSE(Needs(report, "keep the camera tracking"));
}

// No radar, and a window still filling: each says so.
TEST(ExcitationMonitorTest, NoRadarAndAShortWindowAreNamed) {
  const sim::Scenario& scenario = CachedScenario(sim::TrajectoryProfile::kHandheld, 1);
  const std::vector<StampedPose> first(scenario.camera_poses.begin(),
                                       scenario.camera_poses.begin() + 150);
  const ExcitationReport report = EvaluateAtEnd({}, first);
  EXPECT_FALSE(report.ready);
  EXPECT_TRUE(Needs(report, "keep recording: 5 of 20 s"));
  EXPECT_TRUE(Needs(report, "no radar frames arrive"));
  EXPECT_FALSE(Needs(report, "move faster"));  // the speed is unknown, not low
  // Nothing at all: nothing shown, nothing divided by zero.
  const ExcitationReport empty = ExcitationMonitor().Evaluate(SlidingWindow(), Timestamp(0));
  EXPECT_FALSE(empty.ready);
  EXPECT_EQ(empty.span_s, 0.0);
  EXPECT_FALSE(empty.motion.has_value());
  EXPECT_TRUE(Needs(empty, "keep the camera tracking"));
}

// Metric egomotion: the scale is reported, not required.
TEST(ExcitationMonitorTest, AKnownScaleIsNotRequired) {
  const sim::Scenario& scenario = CachedScenario(sim::TrajectoryProfile::kHandheld, 1);
  ExcitationMonitorOptions options;
  options.scale_known = true;
  options.min_rms_speed_mps = 100.0;  // unreachable: the scale is not shown
  const ExcitationReport report = EvaluateScenario(scenario, options);
  EXPECT_FALSE(report.group(ParameterGroup::kScale).required);
  EXPECT_FALSE(report.group(ParameterGroup::kScale).shown);
  EXPECT_TRUE(report.group(ParameterGroup::kTranslation).shown);
  EXPECT_NE(report.Describe().find("scale not needed"), std::string::npos) << report.Describe();
}

TEST(ExcitationMonitorTest, OptionsAreValidated) {
  std::string error;
  EXPECT_TRUE(ExcitationMonitorOptions{}.IsValid(&error)) << error;
  ExcitationMonitorOptions options;
  options.min_camera_coverage = 1.5;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("min_camera_coverage"), std::string::npos);
  options = {};
  options.motion.sample_spacing = Duration(0);
  EXPECT_FALSE(options.IsValid(&error));
  options = {};
  options.min_rms_speed_mps = -1.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_STREQ(ToString(ParameterGroup::kTimeOffset), "time_offset");
}

}  // namespace
}  // namespace radcal::online
