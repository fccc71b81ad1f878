// The whole offline calibration with no initial guess: closed form, then the batch problem.
#include "radcal/calib/calibration_pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "batch_test_support.hpp"

namespace radcal::calib {
namespace {

using sim::MountingKind;
using sim::TrajectoryProfile;
using testing::Error;
using testing::ExpectAccurate;
using testing::MakeScenarioOptions;
using testing::Truth;

constexpr double kDeg = std::numbers::pi / 180.0;

CalibrationOptions Options(bool metric) {
  CalibrationOptions options;
  options.batch.metric = metric;
  return options;
}

/// The pipeline's report on `scenario` with unknown scale, and its progress lines.
struct RunWithProgress {
  CalibrationReport report;
  std::vector<std::string> progress;
};

RunWithProgress CalibrateWithProgress(const sim::Scenario& scenario) {
  RunWithProgress run;
  CalibrationOptions options = Options(false);
  options.progress = [&run](std::string_view line) { run.progress.emplace_back(line); };
  run.report = Calibrate(scenario.radar_frames, scenario.camera_poses, options);
  return run;
}

TEST(CalibrationPipelineTest, BackwardFacingRadarWithUnknownScaleNeedsNoGuess) {
  sim::ScenarioOptions scenario_options =
      MakeScenarioOptions(TrajectoryProfile::kHandheld, 21, false);
  scenario_options.mounting.kind = MountingKind::kBackward;
  const sim::Scenario scenario = sim::GenerateScenario(scenario_options);
  const auto [report, progress] = CalibrateWithProgress(scenario);

  ASSERT_TRUE(report.closed_form.has_value()) << report.closed_form_error;
  EXPECT_EQ(report.initial_guess_source, InitialGuessSource::kClosedForm);
  ExpectAccurate(report.result, Truth(scenario), "");
  ASSERT_GE(progress.size(), 6u);
  EXPECT_NE(progress[0].find("Doppler noise"), std::string::npos);
  EXPECT_NE(progress[1].find("closed form"), std::string::npos);
  // Stage 4: the simulator's 10 % outliers are found and the batch solved without them.
  EXPECT_NE(progress[progress.size() - 2].find("static scene: "), std::string::npos);
  EXPECT_NE(progress.back().find("batch on the static scene: ok"), std::string::npos);
  EXPECT_GT(report.result.counts.detections_off_static_scene, 0u);
  EXPECT_NE(report.static_scene_message.find("removed"), std::string::npos);
  EXPECT_FALSE(report.static_scene_refused);
}

// A static-scene check that tolerates no unsupported detection refuses on the simulator's 10 %
// outliers: the report flags it, removes nothing and keeps stage 3's answer.
TEST(CalibrationPipelineTest, StaticSceneRefusalIsFlagged) {
  const sim::Scenario scenario =
      sim::GenerateScenario(MakeScenarioOptions(TrajectoryProfile::kHandheld, 22, true, 10.0));
  CalibrationOptions options = Options(true);
  options.static_scene.max_unsupported_fraction = 0.0;
  const CalibrationReport report = Calibrate(scenario.radar_frames, scenario.camera_poses, options);
  ASSERT_EQ(report.result.status, CalibrationStatus::kOk) << report.result.message;
  EXPECT_TRUE(report.static_scene_refused) << report.static_scene_message;
  EXPECT_NE(report.static_scene_message.find("nothing removed"), std::string::npos)
      << report.static_scene_message;
  EXPECT_EQ(report.result.counts.detections_off_static_scene, 0u);
}

// A radar three times noisier than the options assume (0.16 against 0.05 m/s): the pipeline
// measures the noise first, so the inlier bands and weights fit it and the covariance holds.
// With the measurement switched off the given sigma is used as it is.
TEST(CalibrationPipelineTest, MeasuresTheDopplerNoiseItWasNotTold) {
  sim::ScenarioOptions scenario_options =
      MakeScenarioOptions(TrajectoryProfile::kHandheld, 23, false);
  scenario_options.radar.doppler_sigma_mps = 0.16;
  const sim::Scenario scenario = sim::GenerateScenario(scenario_options);
  CalibrationOptions options = Options(false);
  ASSERT_EQ(options.batch.ego_velocity.doppler_sigma_mps, 0.05);

  const CalibrationReport report = Calibrate(scenario.radar_frames, scenario.camera_poses, options);
  ASSERT_TRUE(report.doppler_noise.has_value()) << report.doppler_noise_error;
  EXPECT_EQ(report.doppler_sigma_mps, report.doppler_noise->sigma_mps);
  EXPECT_GT(report.doppler_sigma_mps, 0.95 * 0.16);
  EXPECT_LT(report.doppler_sigma_mps, 1.1 * 0.16);
  ExpectAccurate(report.result, Truth(scenario), "measured Doppler noise", 0.16 / 0.05);

  options.estimate_doppler_noise = false;
  const CalibrationReport given = Calibrate(scenario.radar_frames, scenario.camera_poses, options);
  EXPECT_FALSE(given.doppler_noise.has_value());
  EXPECT_TRUE(given.doppler_noise_error.empty());
  EXPECT_EQ(given.doppler_sigma_mps, 0.05);
}

// Agile motion under 0.8 px of corner noise: the radar barely translates, so the closed form's
// rotation and scale are too uncertain for its start thresholds, but the motion turns about every
// axis and changes direction, so the batch runs from it and decides, and its answer holds within
// its covariance (absolute limits as for four times the default noise).
TEST(CalibrationPipelineTest, NoisyClosedFormOnExcitingMotionLetsTheBatchDecide) {
  sim::ScenarioOptions scenario_options = MakeScenarioOptions(TrajectoryProfile::kAgile, 2, false);
  scenario_options.camera.source = sim::CameraPoseSource::kCheckerboardPnp;
  scenario_options.camera.board.corner_sigma_px = 0.8;
  const sim::Scenario scenario = sim::GenerateScenario(scenario_options);
  const auto [report, progress] = CalibrateWithProgress(scenario);
  ASSERT_TRUE(report.closed_form.has_value()) << report.closed_form_error;
  EXPECT_EQ(report.closed_form->status, ClosedFormStatus::kDegenerate);
  EXPECT_EQ(report.initial_guess_source, InitialGuessSource::kClosedForm);
  EXPECT_TRUE(std::any_of(progress.begin(), progress.end(), [](const std::string& line) {
    return line.find("the motion can show the extrinsic") != std::string::npos;
  }));
  ExpectAccurate(report.result, Truth(scenario), "agile at 0.8 px", 4.0);
}

TEST(CalibrationPipelineTest, ArbitraryMountingMetricPoses) {
  sim::ScenarioOptions scenario_options = MakeScenarioOptions(TrajectoryProfile::kAgile, 22, true);
  scenario_options.mounting.kind = MountingKind::kArbitrary;
  const sim::Scenario scenario = sim::GenerateScenario(scenario_options);
  const CalibrationReport report =
      Calibrate(scenario.radar_frames, scenario.camera_poses, Options(true));
  ExpectAccurate(report.result, Truth(scenario), "");
  EXPECT_EQ(report.result.parameters.scale, 1.0);
}

// Outliers are 20 % of the detections (the simulator's default is 10 %): the robust losses keep
// them from pulling the answer.
TEST(CalibrationPipelineTest, TwentyPercentOutliersDoNotBiasTheResult) {
  sim::ScenarioOptions scenario_options =
      MakeScenarioOptions(TrajectoryProfile::kHandheld, 23, false);
  scenario_options.radar.outlier_fraction = 0.2;
  const sim::Scenario scenario = sim::GenerateScenario(scenario_options);
  const CalibrationReport report =
      Calibrate(scenario.radar_frames, scenario.camera_poses, Options(false));
  ExpectAccurate(report.result, Truth(scenario), "");
}

// Multipath ghosts alone, 20 % of every frame: a ghost looks like a static point seen from a radar
// at about half the speed, and those within the noise pass every robust loss, so without the
// static-scene check the scale is pulled low by several of its standard deviations (seeds 31-34,
// 30 s: scale error / stddev -3.1, -7.0, -6.4, -4.1 without it; 0.6, -1.6, 0.4, -1.4 with it).
// With it, the mean of the four errors in units of their stddev stays within 1.5, three standard
// deviations of that mean.
TEST(CalibrationPipelineTest, MultipathGhostsDoNotBiasTheScale) {
  double sum_z = 0.0;
  for (std::uint64_t seed = 31; seed <= 34; ++seed) {
    sim::ScenarioOptions scenario_options =
        MakeScenarioOptions(TrajectoryProfile::kHandheld, seed, false);
    scenario_options.radar.outlier_fraction = 0.2;
    scenario_options.radar.multipath_share = 1.0;
    const sim::Scenario scenario = sim::GenerateScenario(scenario_options);
    const CalibrationReport report =
        Calibrate(scenario.radar_frames, scenario.camera_poses, Options(false));
    ASSERT_EQ(report.result.status, CalibrationStatus::kOk) << report.result.message;
    ASSERT_TRUE(report.result.has_covariance);
    const double z =
        (report.result.parameters.scale - scenario.truth.scale) / report.result.stddev[7];
    std::printf("seed %d: scale error %.2f stddev; %s\n", static_cast<int>(seed), z,
                report.static_scene_message.c_str());
    sum_z += z;
  }
  EXPECT_LE(std::abs(sum_z / 4.0), 1.5);
}

// Planar driving leaves the radar height (and more) unobservable: without a prior the answer is
// `degenerate`, never a number dressed as a success; with the prior it converges, keeps the
// prior's values where the motion shows nothing (the lever arm along the yaw axis, camera y; the
// rotation about the direction of travel, camera z) and reports the prior's uncertainty there.
TEST(CalibrationPipelineTest, VehicleIsDegenerateWithoutPriorAndConvergesWithOne) {
  const sim::Scenario scenario =
      sim::GenerateScenario(MakeScenarioOptions(TrajectoryProfile::kVehicle, 24, true));
  const CalibrationReport without =
      Calibrate(scenario.radar_frames, scenario.camera_poses, Options(true));
  EXPECT_EQ(without.result.status, CalibrationStatus::kDegenerate) << without.result.message;
  EXPECT_FALSE(without.result.message.empty());

  CalibrationOptions options = Options(true);
  ExtrinsicPrior prior;
  prior.T_cr = geometry::SE3<double>{
      geometry::ExpSO3<double>(Eigen::Vector3d(0.0, 5.0 * kDeg, 10.0 * kDeg)) *
          scenario.truth.T_cr.R,
      scenario.truth.T_cr.t + Eigen::Vector3d(0.03, -0.02, 0.05)};
  options.batch.prior = prior;
  const CalibrationReport with = Calibrate(scenario.radar_frames, scenario.camera_poses, options);
  ASSERT_EQ(with.result.status, CalibrationStatus::kOk) << with.result.message;
  EXPECT_EQ(with.initial_guess_source, InitialGuessSource::kPrior);
  const Eigen::VectorXd e = Error(with.result, Truth(scenario), false);
  for (Eigen::Index i = 0; i < e.size(); ++i) {
    EXPECT_LE(std::abs(e[i]), 4.0 * with.result.stddev[i])
        << with.result.parameter_names[static_cast<std::size_t>(i)];
  }
  ASSERT_EQ(with.result.held_at_prior.size(), 2u) << with.result.message;
  // The prior's 10 deg about the direction of travel and its -2 cm along the yaw axis stay (to
  // the tilt of those axes in the camera frame), with the prior's 30 deg and 10 cm as stddev.
  EXPECT_NEAR(e[2], 10.0 * kDeg, 1.0 * kDeg);
  EXPECT_NEAR(with.result.stddev[2], prior.rotation_sigma_rad, 0.05 * prior.rotation_sigma_rad);
  EXPECT_NEAR(e[4], -0.02, 0.005);
  EXPECT_NEAR(with.result.stddev[4], prior.translation_sigma_m, 0.05 * prior.translation_sigma_m);
}

// On a minute of driving, a start that the pose noise's wobble had fitted (the closed form's)
// put the rotation about the direction of travel up to 160 deg off, and with it t_z, each
// claimed to a few of its reported stddev (30 of them: NEES in the thousands). From the prior,
// with what the motion cannot show held there, every parameter is within its uncertainty.
TEST(CalibrationPipelineTest, VehicleWithAPriorOnAMinuteIsWithinItsUncertainty) {
  for (const std::uint64_t seed : {5000u, 5003u}) {
    const sim::Scenario scenario =
        sim::GenerateScenario(MakeScenarioOptions(TrajectoryProfile::kVehicle, seed, true, 60.0));
    CalibrationOptions options = Options(true);
    ExtrinsicPrior prior;
    prior.T_cr = testing::Perturb(Truth(scenario), seed, 5.0 * kDeg, 0.03, 0.0, 0.0).T_cr;
    options.batch.prior = prior;
    const CalibrationReport report =
        Calibrate(scenario.radar_frames, scenario.camera_poses, options);
    ASSERT_EQ(report.result.status, CalibrationStatus::kOk) << report.result.message;
    const Eigen::VectorXd e = Error(report.result, Truth(scenario), false);
    for (Eigen::Index i = 0; i < e.size(); ++i) {
      EXPECT_LE(std::abs(e[i]), 4.0 * report.result.stddev[i])
          << "seed " << seed << " " << report.result.parameter_names[static_cast<std::size_t>(i)];
    }
  }
}

// On a minute of driving the closed form and the batch's information both look confident (the
// pose noise's wobble reads as excitation: 18 of 20 such windows came out `ok` before the motion
// was judged first), so the motion itself must say degenerate; a user's start changes nothing.
TEST(CalibrationPipelineTest, VehicleIsDegenerateOnMinuteLongWindowsAndWithAGuess) {
  for (const std::uint64_t seed : {5000u, 5001u, 5002u}) {
    const sim::Scenario scenario =
        sim::GenerateScenario(MakeScenarioOptions(TrajectoryProfile::kVehicle, seed, true, 60.0));
    const CalibrationReport plain =
        Calibrate(scenario.radar_frames, scenario.camera_poses, Options(true));
    EXPECT_EQ(plain.result.status, CalibrationStatus::kDegenerate) << "seed " << seed;
    EXPECT_NE(plain.result.message.find("turns about one axis only"), std::string::npos)
        << plain.result.message;
    CalibrationOptions guessed = Options(true);
    guessed.initial_guess = Truth(scenario);
    const CalibrationReport with_guess =
        Calibrate(scenario.radar_frames, scenario.camera_poses, guessed);
    EXPECT_EQ(with_guess.result.status, CalibrationStatus::kDegenerate) << "seed " << seed;
  }
}

TEST(CalibrationPipelineTest, AUserGuessReplacesTheClosedFormStart) {
  const sim::Scenario scenario =
      sim::GenerateScenario(MakeScenarioOptions(TrajectoryProfile::kHandheld, 25, true, 20.0));
  CalibrationOptions options = Options(true);
  options.initial_guess = testing::Perturb(Truth(scenario), 5, 2.0 * kDeg, 0.02, 0.004, 0.0);
  const CalibrationReport report = Calibrate(scenario.radar_frames, scenario.camera_poses, options);
  EXPECT_EQ(report.initial_guess_source, InitialGuessSource::kUser);
  ExpectAccurate(report.result, Truth(scenario), "");
}

TEST(CalibrationPipelineTest, TooLittleDataFailsWithAReasonAndNoNumber) {
  const sim::Scenario scenario =
      sim::GenerateScenario(MakeScenarioOptions(TrajectoryProfile::kHandheld, 26, true, 20.0));
  const std::vector<RadarFrame> few_frames(scenario.radar_frames.begin(),
                                           scenario.radar_frames.begin() + 5);
  const CalibrationReport report = Calibrate(few_frames, scenario.camera_poses, Options(true));
  EXPECT_EQ(report.result.status, CalibrationStatus::kFailed);
  EXPECT_FALSE(report.result.message.empty());
  EXPECT_FALSE(report.result.has_covariance);

  const CalibrationReport no_camera = Calibrate(scenario.radar_frames, {}, Options(true));
  EXPECT_EQ(no_camera.result.status, CalibrationStatus::kFailed);
  EXPECT_NE(no_camera.result.message.find("camera"), std::string::npos) << no_camera.result.message;
}

TEST(CalibrationPipelineTest, InvalidOptionsFail) {
  CalibrationOptions options;
  options.batch.time_offset_window_s = -1.0;
  const CalibrationReport report = Calibrate({}, {}, options);
  EXPECT_EQ(report.result.status, CalibrationStatus::kFailed);
  EXPECT_NE(report.result.message.find("options"), std::string::npos);
}

}  // namespace
}  // namespace radcal::calib
