// The static-scene check on simulated frames whose every point is labelled: static scatterers
// stay, multipath ghosts and moving objects go; a calibration that does not explain the radar's
// geometry removes nothing; frames without poses are kept unchecked.
#include "radcal/calib/static_scene_check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <string>

#include "batch_test_support.hpp"
#include "radcal/calib/batch_calibration_options.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/sim/scenario.hpp"

namespace radcal::calib {
namespace {

using sim::PointLabel;
using sim::TrajectoryProfile;
using testing::MakeScenarioOptions;
using testing::Truth;

constexpr double kDeg = std::numbers::pi / 180.0;

sim::Scenario Scene(double outlier_fraction, double multipath_share, std::uint64_t seed) {
  sim::ScenarioOptions options = MakeScenarioOptions(TrajectoryProfile::kHandheld, seed, false);
  options.radar.outlier_fraction = outlier_fraction;
  options.radar.multipath_share = multipath_share;
  return sim::GenerateScenario(options);
}

StaticSceneResult Check(const sim::Scenario& scenario, const CalibrationParameters& calibration,
                        const std::vector<StampedPose>& poses) {
  const sim::RadarSimulatorOptions& radar = scenario.options.radar;
  return CheckStaticScene(scenario.radar_frames, poses, calibration, radar.azimuth_sigma_rad,
                          radar.elevation_sigma_rad, BatchCalibrationOptions{}.max_camera_gap_s,
                          StaticSceneOptions{});
}

/// Per label: how many points there were, and how many of them the check kept.
struct Kept {
  std::map<PointLabel, std::size_t> total, kept;
  double Fraction(PointLabel label) const {
    return static_cast<double>(kept.at(label)) / static_cast<double>(total.at(label));
  }
};

/// The check keeps the order of a frame's points, so its output is a subsequence of the input.
Kept CountKept(const sim::Scenario& scenario, const StaticSceneResult& result) {
  Kept counts;
  for (PointLabel label :
       {PointLabel::kStatic, PointLabel::kMovingObject, PointLabel::kMultipath}) {
    counts.total[label] = counts.kept[label] = 0;
  }
  for (std::size_t k = 0; k < scenario.radar_frames.size(); ++k) {
    const std::vector<RadarPoint>& in = scenario.radar_frames[k].points;
    const std::vector<RadarPoint>& out = result.frames[k].points;
    std::size_t next = 0;
    for (std::size_t i = 0; i < in.size(); ++i) {
      const PointLabel label = scenario.radar_truth[k].labels[i];
      ++counts.total[label];
      if (next < out.size() && out[next] == in[i]) {
        ++counts.kept[label];
        ++next;
      }
    }
    EXPECT_EQ(next, out.size()) << "frame " << k << " gained points";
  }
  return counts;
}

TEST(StaticSceneCheckTest, KeepsStaticScatterersAndRemovesMultipathGhosts) {
  const sim::Scenario scenario = Scene(0.2, 1.0, 3);
  const StaticSceneResult result = Check(scenario, Truth(scenario), scenario.camera_poses);
  ASSERT_TRUE(result.applied) << result.message;
  const Kept kept = CountKept(scenario, result);
  std::printf("static kept %.3f of %zu, ghosts kept %.3f of %zu; %s\n",
              kept.Fraction(PointLabel::kStatic), kept.total.at(PointLabel::kStatic),
              kept.Fraction(PointLabel::kMultipath), kept.total.at(PointLabel::kMultipath),
              result.message.c_str());
  ASSERT_GT(kept.total.at(PointLabel::kMultipath), 1000u);
  EXPECT_GE(kept.Fraction(PointLabel::kStatic), 0.97);
  EXPECT_LE(kept.Fraction(PointLabel::kMultipath), 0.08);
  EXPECT_EQ(result.detections_checked + result.detections_unchecked,
            kept.total.at(PointLabel::kStatic) + kept.total.at(PointLabel::kMultipath));
}

TEST(StaticSceneCheckTest, RemovesMovingObjects) {
  const sim::Scenario scenario = Scene(0.2, 0.0, 4);
  const StaticSceneResult result = Check(scenario, Truth(scenario), scenario.camera_poses);
  ASSERT_TRUE(result.applied) << result.message;
  const Kept kept = CountKept(scenario, result);
  ASSERT_GT(kept.total.at(PointLabel::kMovingObject), 1000u);
  EXPECT_GE(kept.Fraction(PointLabel::kStatic), 0.97);
  EXPECT_LE(kept.Fraction(PointLabel::kMovingObject), 0.05);
}

// Only the motion inside the one-second window counts: a start from a closed form (1 deg, 2 cm,
// 2 ms, 1 % off) keeps and removes what the truth does, to a fraction of a percent.
TEST(StaticSceneCheckTest, ToleratesACalibrationAFewStandardDeviationsOff) {
  const sim::Scenario scenario = Scene(0.2, 1.0, 5);
  const CalibrationParameters off =
      testing::Perturb(Truth(scenario), 105, 1.0 * kDeg, 0.02, 0.002, 0.01);
  const StaticSceneResult at_truth = Check(scenario, Truth(scenario), scenario.camera_poses);
  const StaticSceneResult result = Check(scenario, off, scenario.camera_poses);
  ASSERT_TRUE(result.applied) << result.message;
  const Kept truth_kept = CountKept(scenario, at_truth);
  const Kept kept = CountKept(scenario, result);
  EXPECT_NEAR(kept.Fraction(PointLabel::kStatic), truth_kept.Fraction(PointLabel::kStatic), 0.005);
  EXPECT_NEAR(kept.Fraction(PointLabel::kMultipath), truth_kept.Fraction(PointLabel::kMultipath),
              0.005);
  EXPECT_GE(kept.Fraction(PointLabel::kStatic), 0.97);
  EXPECT_LE(kept.Fraction(PointLabel::kMultipath), 0.10);
}

// A radar rotated by 90 deg from the truth moves its points off their world positions: more than
// the allowed 30 % of the detections lack support, which says the calibration (or the pairing of
// the data) is wrong, and nothing is removed.
TEST(StaticSceneCheckTest, RemovesNothingWhenTheCalibrationDoesNotExplainTheGeometry) {
  const sim::Scenario scenario = Scene(0.1, 0.5, 6);
  CalibrationParameters wrong = Truth(scenario);
  wrong.T_cr.R =
      geometry::ExpSO3<double>(Eigen::Vector3d(0.0, 0.5 * std::numbers::pi, 0.0)) * wrong.T_cr.R;
  const StaticSceneResult result = Check(scenario, wrong, scenario.camera_poses);
  EXPECT_FALSE(result.applied);
  EXPECT_GT(static_cast<double>(result.detections_unsupported),
            StaticSceneOptions{}.max_unsupported_fraction *
                static_cast<double>(result.detections_checked));
  EXPECT_NE(result.message.find("nothing removed"), std::string::npos) << result.message;
  EXPECT_TRUE(result.frames == scenario.radar_frames);
}

// Poses for the first half of the window only: the second half's detections are kept unchecked,
// the first half's ghosts still go.
TEST(StaticSceneCheckTest, FramesWithoutCameraPosesAreKeptUnchecked) {
  const sim::Scenario scenario = Scene(0.2, 1.0, 7);
  const Timestamp middle = scenario.radar_frames[scenario.radar_frames.size() / 2].stamp;
  std::vector<StampedPose> first_half;
  for (const StampedPose& pose : scenario.camera_poses) {
    if (pose.stamp < middle) first_half.push_back(pose);
  }
  const StaticSceneResult result = Check(scenario, Truth(scenario), first_half);
  ASSERT_TRUE(result.applied) << result.message;
  std::size_t second_half_points = 0;
  for (std::size_t k = 0; k < scenario.radar_frames.size(); ++k) {
    if (scenario.radar_frames[k].stamp + scenario.truth.time_offset <= middle) continue;
    EXPECT_TRUE(result.frames[k] == scenario.radar_frames[k]) << "frame " << k;
    second_half_points += scenario.radar_frames[k].points.size();
  }
  EXPECT_GE(result.detections_unchecked, second_half_points);
  EXPECT_GT(result.detections_unsupported, 0u);
}

// Poses in reverse order check as in time order; a NaN detection is kept, unchecked.
TEST(StaticSceneCheckTest, TakesPosesInTimeOrderAndKeepsNonFinitePoints) {
  sim::Scenario scenario = Scene(0.2, 1.0, 8);
  const StaticSceneResult in_order = Check(scenario, Truth(scenario), scenario.camera_poses);
  std::vector<StampedPose> reversed(scenario.camera_poses.rbegin(), scenario.camera_poses.rend());
  const StaticSceneResult from_reversed = Check(scenario, Truth(scenario), reversed);
  EXPECT_TRUE(from_reversed.frames == in_order.frames);
  EXPECT_EQ(from_reversed.detections_unsupported, in_order.detections_unsupported);

  RadarPoint& broken = scenario.radar_frames[300].points.front();
  broken.x_m = std::nanf("");
  const StaticSceneResult with_nan = Check(scenario, Truth(scenario), scenario.camera_poses);
  EXPECT_EQ(with_nan.detections_unchecked, in_order.detections_unchecked + 1);
  ASSERT_FALSE(with_nan.frames[300].points.empty());
  EXPECT_TRUE(std::isnan(with_nan.frames[300].points.front().x_m));
}

TEST(StaticSceneCheckTest, RejectsInvalidOptions) {
  std::string why;
  StaticSceneOptions options;
  EXPECT_TRUE(options.IsValid(&why)) << why;
  options.min_neighbour_frames = 1;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("min_neighbour_frames"), std::string::npos) << why;
  options = StaticSceneOptions{};
  options.range_sigma_m = std::nan("");
  EXPECT_FALSE(options.IsValid(&why));
  options = StaticSceneOptions{};
  options.max_unsupported_fraction = 1.5;
  EXPECT_FALSE(options.IsValid(&why));
}

}  // namespace
}  // namespace radcal::calib
