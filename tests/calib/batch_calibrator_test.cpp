// End-to-end tests of CalibrateBatch on simulated data: accuracy against the truth and against the
// reported covariance, both radar residuals, metric and unknown scale, outliers, the degenerate
// vehicle with and without the thesis' prior, and the failures of malformed inputs.
//
// Every run starts from the truth moved by 3 deg, 3 cm, 5 ms and 3 % (what the closed-form
// initialisation delivers and better), on 30 s windows of the simulator's default sensors plus
// camera pose noise of 1 mrad and 1 mm.
#include "radcal/calib/batch_calibrator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <tuple>

#include "batch_test_support.hpp"
#include "radcal/calib/camera_velocity.hpp"
#include "radcal/calib/held_direction_manifold.hpp"
#include "radcal/calib/motion_excitation.hpp"

namespace radcal::calib {
namespace {

using sim::TrajectoryProfile;
using testing::Error;
using testing::MakeScenarioOptions;
using testing::Perturb;
using testing::Truth;

constexpr double kDeg = std::numbers::pi / 180.0;

using testing::kMaxRotationErrorRad;
using testing::kMaxScaleErrorFraction;
using testing::kMaxTimeOffsetErrorS;
using testing::kMaxTranslationErrorM;

struct CalibrationRun {
  CalibrationResult result;
  CalibrationParameters truth;
};

CalibrationRun Calibrate(const sim::ScenarioOptions& scenario_options,
                         const BatchCalibrationOptions& options, std::uint64_t seed) {
  const sim::Scenario scenario = sim::GenerateScenario(scenario_options);
  const CalibrationParameters truth = Truth(scenario);
  const CalibrationParameters guess = Perturb(truth, seed + 1000, 3.0 * kDeg, 0.03, 0.005, 0.03);
  return {CalibrateBatch(scenario.radar_frames, scenario.camera_poses, guess, options), truth};
}

BatchCalibrationOptions Options(bool metric, RadarResidualKind kind) {
  BatchCalibrationOptions options;
  options.metric = metric;
  options.radar_residual = kind;
  return options;
}

// testing::ExpectAccurate, and the errors printed for the log.
void ExpectAccurate(const CalibrationRun& run, const std::string& label) {
  testing::ExpectAccurate(run.result, run.truth, label);
  const CalibrationResult& r = run.result;
  if (!r.has_covariance) return;
  const bool with_scale = r.parameter_names.size() == 8;
  const Eigen::VectorXd e = Error(r, run.truth, with_scale);
  std::printf("%s: rot %.3f deg, t %.1f mm, tau %.2f ms%s; %d iterations, %.2f s\n", label.c_str(),
              e.head<3>().norm() / kDeg, 1e3 * e.segment<3>(3).norm(), 1e3 * e[6],
              with_scale
                  ? (", scale " + std::to_string(100.0 * e[7] / run.truth.scale) + " %").c_str()
                  : "",
              r.solver.iterations, r.solver.total_time_s);
}

using AccuracyParam = std::tuple<TrajectoryProfile, bool, RadarResidualKind>;

class BatchAccuracyTest : public ::testing::TestWithParam<AccuracyParam> {};

TEST_P(BatchAccuracyTest, RecoversTheTruthWithinItsCovarianceAndTheLimits) {
  const auto [profile, metric, kind] = GetParam();
  const CalibrationRun run =
      Calibrate(MakeScenarioOptions(profile, 7, metric), Options(metric, kind), 7);
  const std::string label =
      std::string(sim::ToString(profile)) + (metric ? " metric " : " scale ") + ToString(kind);
  ExpectAccurate(run, label);
  const CalibrationResult& r = run.result;
  EXPECT_EQ(r.radar_residual, ToString(kind));
  EXPECT_TRUE(r.solver.usable);
  EXPECT_TRUE(r.identifiability.identifiable);
  EXPECT_EQ(r.parameter_names.size(), metric ? 7u : 8u);
  if (metric) {
    EXPECT_EQ(r.parameters.scale, 1.0);
  }
  // Whitened radar residuals near 1 say the noise model is right (the Doppler sigma is estimated
  // from the frames; an ego-velocity covariance from few points scatters around its truth).
  EXPECT_GT(r.residuals.radar_whitened_rms, 0.6);
  EXPECT_LT(r.residuals.radar_whitened_rms, 1.3);
  EXPECT_GT(r.counts.radar_frames_used, 0.9 * static_cast<double>(r.counts.radar_frames_total));
  EXPECT_EQ(r.counts.camera_poses_rejected, 0u);
}

INSTANTIATE_TEST_SUITE_P(ProfilesScalesResiduals, BatchAccuracyTest,
                         ::testing::Combine(::testing::Values(TrajectoryProfile::kHandheld,
                                                              TrajectoryProfile::kAgile),
                                            ::testing::Bool(),
                                            ::testing::Values(RadarResidualKind::kEgoVelocity,
                                                              RadarResidualKind::kDoppler)));

// Mean NEES over six seeds: for a consistent covariance the sum of the six NEES is chi^2 with
// 6 x 8 = 48 degrees of freedom, inside [25.0, 76.0] with probability 99 % (0.5 % and 99.5 %
// quantiles), i.e. a mean NEES in [4.2, 12.7].
// The sum of the NEES of six Doppler-residual calibrations, seeds 1..6, with unknown scale.
template <typename ScenarioForSeed>
double SumOfNeesOverSixSeeds(const ScenarioForSeed& scenario_for_seed) {
  double sum = 0.0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const CalibrationRun run =
        Calibrate(scenario_for_seed(seed), Options(false, RadarResidualKind::kDoppler), seed);
    EXPECT_TRUE(run.result.has_covariance) << run.result.message;
    if (!run.result.has_covariance) return std::nan("");
    const Eigen::VectorXd e = Error(run.result, run.truth, true);
    const double nees = e.dot(run.result.covariance.ldlt().solve(e));
    std::printf("seed %d: NEES %.2f\n", static_cast<int>(seed), nees);
    sum += nees;
  }
  std::printf("mean NEES %.2f (dimension 8)\n", sum / 6.0);
  return sum;
}

TEST(BatchCalibratorTest, CovarianceIsConsistentOverSeedsHandheldDoppler) {
  const double sum = SumOfNeesOverSixSeeds([](std::uint64_t seed) {
    return MakeScenarioOptions(TrajectoryProfile::kHandheld, seed, false);
  });
  EXPECT_GE(sum, 25.0);
  EXPECT_LE(sum, 76.0);
}

// Checkerboard PnP poses carry their own covariance, whose rotation-translation correlation is
// strong; weighting each pose by it keeps the covariance consistent on agile motion at high
// corner noise, where one common sigma per pose gave a mean NEES of 12 to 17. Same chi-square
// bounds as above. Without outliers: a multipath ghost whose Doppler error is below the noise
// passes every robust loss and biases the scale slightly (docs/accuracy.md), which is not what this
// test is about.
TEST(BatchCalibratorTest, CovarianceIsConsistentWithPnpPoseCovariancesAgile) {
  const double sum = SumOfNeesOverSixSeeds([](std::uint64_t seed) {
    sim::ScenarioOptions options = MakeScenarioOptions(TrajectoryProfile::kAgile, 40 + seed, false);
    options.camera.source = sim::CameraPoseSource::kCheckerboardPnp;
    options.camera.board.corner_sigma_px = 0.4;
    options.radar.outlier_fraction = 0.0;
    return options;
  });
  EXPECT_GE(sum, 25.0);
  EXPECT_LE(sum, 76.0);
}

// 20 % outliers per frame (moving objects and multipath ghosts): still unbiased, through the
// ego-velocity inliers and, without them, through the Doppler residual's robust loss alone.
TEST(BatchCalibratorTest, TwentyPercentOutliersDoNotBias) {
  sim::ScenarioOptions scenario = MakeScenarioOptions(TrajectoryProfile::kHandheld, 5, false);
  scenario.radar.outlier_fraction = 0.2;
  ExpectAccurate(Calibrate(scenario, Options(false, RadarResidualKind::kEgoVelocity), 5),
                 "20 % outliers ego_velocity");
  ExpectAccurate(Calibrate(scenario, Options(false, RadarResidualKind::kDoppler), 5),
                 "20 % outliers doppler");
  BatchCalibrationOptions all_points = Options(false, RadarResidualKind::kDoppler);
  all_points.doppler_use_inliers_only = false;
  // Without the inlier selection the robust loss alone keeps the error inside the absolute limits,
  // but multipath ghosts, whose Doppler is a blend of two static directions, pull the scale by
  // several of its (small) standard deviations: the covariance bound is not asserted here.
  const CalibrationRun run = Calibrate(scenario, all_points, 5);
  ASSERT_EQ(run.result.status, CalibrationStatus::kOk) << run.result.message;
  const Eigen::VectorXd e = Error(run.result, run.truth, true);
  EXPECT_LE(e.head<3>().norm(), kMaxRotationErrorRad);
  EXPECT_LE(e.segment<3>(3).norm(), kMaxTranslationErrorM);
  EXPECT_LE(std::abs(e[6]), kMaxTimeOffsetErrorS);
  EXPECT_LE(std::abs(e[7]) / run.truth.scale, kMaxScaleErrorFraction);
  EXPECT_GT(run.result.residuals.radar_detections_beyond_3_sigma,
            run.result.counts.detections_used / 10);
}

// The camera loses the board for 2 s (no poses from 10 s to 12 s): the radar frames whose camera
// time falls in the gap are left out and counted, the rest calibrates as before. A 10 Hz camera's
// regular 100 ms spacing is not a gap.
TEST(BatchCalibratorTest, RadarFramesInACameraGapAreLeftOut) {
  const sim::ScenarioOptions scenario_options =
      MakeScenarioOptions(TrajectoryProfile::kHandheld, 8, false);
  const sim::Scenario scenario = sim::GenerateScenario(scenario_options);
  const CalibrationParameters truth = Truth(scenario);
  const CalibrationParameters guess = Perturb(truth, 1008, 3.0 * kDeg, 0.03, 0.005, 0.03);
  const BatchCalibrationOptions options = Options(false, RadarResidualKind::kDoppler);

  const Timestamp gap_begin = scenario.rig.start() + DurationFromSeconds(10.0);
  const Timestamp gap_end = scenario.rig.start() + DurationFromSeconds(12.0);
  std::vector<StampedPose> with_gap;
  for (const StampedPose& pose : scenario.camera_poses) {
    if (pose.stamp < gap_begin || pose.stamp >= gap_end) with_gap.push_back(pose);
  }
  const CalibrationResult r = CalibrateBatch(scenario.radar_frames, with_gap, guess, options);
  // Camera time t + tau in [10 s, 12 s) plus one camera period on either side: 2 s of 20 Hz frames.
  EXPECT_NEAR(static_cast<double>(r.counts.radar_frames_in_camera_gaps), 2.0 * 20.0, 3.0);
  ExpectAccurate({r, truth}, "2 s camera gap");

  const CalibrationResult full =
      CalibrateBatch(scenario.radar_frames, scenario.camera_poses, guess, options);
  EXPECT_EQ(full.counts.radar_frames_in_camera_gaps, 0u);
  std::vector<StampedPose> ten_hz;
  for (std::size_t i = 0; i < scenario.camera_poses.size(); i += 3) {
    ten_hz.push_back(scenario.camera_poses[i]);
  }
  EXPECT_EQ(CalibrateBatch(scenario.radar_frames, ten_hz, guess, options)
                .counts.radar_frames_in_camera_gaps,
            0u);
}

// A car that only yaws on a plane cannot see the lever arm along its yaw axis (camera y): without
// a prior the window is degenerate and says so; with the thesis' prior (10 cm, 30 deg) it is
// usable, and that axis carries the prior's uncertainty. Exact camera poses: pose noise makes the
// spline's angular velocity wobble about the other axes, which the information counts as
// excitation (with 1 mrad of noise, t_y looks determined to about 7 cm).
TEST(BatchCalibratorTest, VehicleIsDegenerateWithoutPriorAndUsableWithIt) {
  sim::ScenarioOptions scenario = MakeScenarioOptions(TrajectoryProfile::kVehicle, 2, true);
  scenario.camera.rotation_sigma_rad = 0.0;
  scenario.camera.translation_sigma_m = 0.0;
  BatchCalibrationOptions options = Options(true, RadarResidualKind::kDoppler);
  const CalibrationRun plain = Calibrate(scenario, options, 2);
  ASSERT_NE(plain.result.status, CalibrationStatus::kFailed) << plain.result.message;
  std::printf("vehicle without prior: %s, smallest normalised singular value %.3g: %s\n",
              ToString(plain.result.status), plain.result.identifiability.smallest_singular_value,
              plain.result.identifiability.description.c_str());
  EXPECT_EQ(plain.result.status, CalibrationStatus::kDegenerate);
  EXPECT_FALSE(plain.result.ok());
  EXPECT_FALSE(plain.result.identifiability.identifiable);
  EXPECT_NE(plain.result.message.find("translation along camera y is weakly excited"),
            std::string::npos)
      << plain.result.message;
  EXPECT_NE(plain.result.message.find("rotate about camera x or z"), std::string::npos);

  ExtrinsicPrior prior;
  prior.T_cr = Perturb(plain.truth, 99, 5.0 * kDeg, 0.05, 0.0, 0.0).T_cr;  // a hand measurement
  options.prior = prior;
  const CalibrationRun with_prior = Calibrate(scenario, options, 2);
  const CalibrationResult& r = with_prior.result;
  ASSERT_EQ(r.status, CalibrationStatus::kOk) << r.message;
  const Eigen::VectorXd e = Error(r, with_prior.truth, false);
  for (Eigen::Index i = 0; i < e.size(); ++i) EXPECT_LE(std::abs(e[i]), 4.0 * r.stddev[i]) << i;
  // The vertical lever arm is known only through the prior: its stddev is the prior's 10 cm
  // (the data add nothing along it), far above the other axes.
  EXPECT_GT(r.stddev[4], 0.09);
  EXPECT_LE(r.stddev[4], 0.1 + 1e-9);
  EXPECT_GT(r.stddev[4], 5.0 * std::max(r.stddev[3], r.stddev[5]));
}

// Directions held at the prior, those the motion of a car cannot show (motion_excitation.hpp, as
// the pipeline picks them): the solve moves R_cr and t_cr only across them, the covariance gives
// them the prior's variance and no correlation, across them the truth is within the reported
// uncertainty, and the result names them. The rotation is held to second order: steps across the
// axis compose into a turn about it of at most half the square of the distance moved.
TEST(BatchCalibratorTest, HeldDirectionsKeepThePriorsValueAndVariance) {
  const sim::Scenario scenario =
      sim::GenerateScenario(MakeScenarioOptions(TrajectoryProfile::kVehicle, 3, true));
  const CalibrationParameters truth = Truth(scenario);
  const Result<CameraVelocity> camera = CameraVelocity::Fit(scenario.camera_poses);
  ASSERT_TRUE(camera.ok());
  const MotionExcitation excitation = MeasureMotionExcitation(*camera);
  ASSERT_FALSE(excitation.rotates_about_two_axes);
  ASSERT_FALSE(excitation.direction_varies);
  const Eigen::Vector3d about = excitation.principal_travel_direction;
  const Eigen::Vector3d along = excitation.principal_rotation_axis;
  ExtrinsicPrior prior;
  prior.T_cr = Perturb(truth, 98, 5.0 * kDeg, 0.05, 0.0, 0.0).T_cr;
  prior.hold_rotation_about = about;
  prior.hold_translation_along = along;
  BatchCalibrationOptions options = Options(true, RadarResidualKind::kDoppler);
  options.prior = prior;
  CalibrationParameters start = truth;
  start.T_cr = prior.T_cr;
  const CalibrationResult r =
      CalibrateBatch(scenario.radar_frames, scenario.camera_poses, start, options);
  ASSERT_EQ(r.status, CalibrationStatus::kOk) << r.message;

  const Eigen::Vector3d turned =
      geometry::LogSO3<double>(r.parameters.T_cr.R * prior.T_cr.R.transpose());
  const Eigen::Vector3d moved = r.parameters.T_cr.t - prior.T_cr.t;
  EXPECT_GT(turned.norm(), 1e-3);  // the free directions did move
  EXPECT_LE(std::abs(turned.dot(about)), 0.5 * turned.squaredNorm() + 1e-12);
  EXPECT_GT(moved.norm(), 1e-3);
  EXPECT_NEAR(moved.dot(along), 0.0, 1e-12);

  // Covariance times a held direction: the prior's variance along it, nothing elsewhere.
  const double var_r = prior.rotation_sigma_rad * prior.rotation_sigma_rad;
  const double var_t = prior.translation_sigma_m * prior.translation_sigma_m;
  const Eigen::VectorXd rotation_column = r.covariance.leftCols<3>() * about;
  const Eigen::VectorXd translation_column = r.covariance.middleCols<3>(3) * along;
  EXPECT_LE((rotation_column.head<3>() - var_r * about).norm(), 1e-9 * var_r);
  EXPECT_LE(rotation_column.tail(rotation_column.size() - 3).norm(), 1e-9 * var_r);
  EXPECT_LE((translation_column.segment<3>(3) - var_t * along).norm(), 1e-9 * var_t);
  EXPECT_LE(translation_column.head<3>().norm() +
                translation_column.tail(translation_column.size() - 6).norm(),
            1e-9 * var_t);

  // Across the held directions the truth is within the reported uncertainty.
  const Eigen::VectorXd e = Error(r, truth, false);
  const auto expect_within = [&](const Eigen::Matrix<double, 3, 2>& plane, Eigen::Index at) {
    const Eigen::Vector2d error = plane.transpose() * e.segment<3>(at);
    const Eigen::Matrix2d covariance = plane.transpose() * r.covariance.block<3, 3>(at, at) * plane;
    for (int i = 0; i < 2; ++i) {
      EXPECT_LE(std::abs(error[i]), 4.0 * std::sqrt(covariance(i, i))) << at << " " << i;
    }
  };
  expect_within(OrthogonalPlaneBasis(about), 0);
  expect_within(OrthogonalPlaneBasis(along), 3);
  EXPECT_LE(std::abs(e[6]), 4.0 * r.stddev[6]);
  ASSERT_EQ(r.held_at_prior.size(), 2u);
  EXPECT_EQ(r.held_at_prior[0].rfind("rotation about camera (", 0), 0u) << r.held_at_prior[0];
  EXPECT_EQ(r.held_at_prior[1].rfind("translation along camera (", 0), 0u) << r.held_at_prior[1];
  ASSERT_EQ(r.held_directions.size(), 2u);
  EXPECT_EQ(r.held_directions[0].kind, HeldDirection::Kind::kRotation);
  EXPECT_LE((r.held_directions[0].direction_c - about.normalized()).norm(), 1e-12);
  EXPECT_EQ(r.held_directions[1].kind, HeldDirection::Kind::kTranslation);
  EXPECT_LE((r.held_directions[1].direction_c - along.normalized()).norm(), 1e-12);
  EXPECT_NE(r.message.find("taken from the prior"), std::string::npos) << r.message;
}

TEST(BatchCalibratorTest, OffsetBeyondTheWindowIsFlagged) {
  sim::ScenarioOptions scenario = MakeScenarioOptions(TrajectoryProfile::kHandheld, 4, true);
  scenario.time_offset_s = 0.3;
  const sim::Scenario sc = sim::GenerateScenario(scenario);
  CalibrationParameters guess = Truth(sc);
  guess.time_offset_s = 0.24;
  const CalibrationResult r = CalibrateBatch(sc.radar_frames, sc.camera_poses, guess,
                                             Options(true, RadarResidualKind::kEgoVelocity));
  EXPECT_EQ(r.status, CalibrationStatus::kDegenerate) << r.message;
  EXPECT_NE(r.message.find("edge of the search window"), std::string::npos) << r.message;
}

class BatchFailureTest : public ::testing::Test {
 protected:
  BatchFailureTest()
      : scenario_(
            sim::GenerateScenario(MakeScenarioOptions(TrajectoryProfile::kHandheld, 6, true, 8.0))),
        guess_(Truth(scenario_)) {}
  void ExpectFailed(const CalibrationResult& r, const std::string& fragment) {
    EXPECT_EQ(r.status, CalibrationStatus::kFailed);
    EXPECT_NE(r.message.find(fragment), std::string::npos) << r.message;
    EXPECT_FALSE(r.has_covariance);
  }
  sim::Scenario scenario_;
  CalibrationParameters guess_;
};

TEST_F(BatchFailureTest, MalformedCameraPoses) {
  std::vector<StampedPose> few(scenario_.camera_poses.begin(), scenario_.camera_poses.begin() + 5);
  ExpectFailed(CalibrateBatch(scenario_.radar_frames, few, guess_), "at least 8 needed");
  std::vector<StampedPose> unordered = scenario_.camera_poses;
  std::swap(unordered[10], unordered[11]);
  ExpectFailed(CalibrateBatch(scenario_.radar_frames, unordered, guess_),
               "camera pose 11: stamps must increase strictly");
  std::vector<StampedPose> nan = scenario_.camera_poses;
  nan[3].p_world_body.x() = std::nan("");
  ExpectFailed(CalibrateBatch(scenario_.radar_frames, nan, guess_), "camera pose 3: non-finite");
  // 20 poses at 30 Hz span 0.63 s: less than 4 x 0.1 s + 2 x 0.25 s.
  std::vector<StampedPose> short_span(scenario_.camera_poses.begin(),
                                      scenario_.camera_poses.begin() + 20);
  ExpectFailed(CalibrateBatch(scenario_.radar_frames, short_span, guess_), "at least 0.9000 s");
}

TEST_F(BatchFailureTest, MalformedGuessOptionsAndRadar) {
  CalibrationParameters bad = guess_;
  bad.T_cr.R(0, 0) = 2.0;
  ExpectFailed(CalibrateBatch(scenario_.radar_frames, scenario_.camera_poses, bad),
               "rotation matrix");
  bad = guess_;
  bad.time_offset_s = 0.4;
  ExpectFailed(CalibrateBatch(scenario_.radar_frames, scenario_.camera_poses, bad),
               "outside the window");
  bad = guess_;
  bad.scale = -1.0;
  ExpectFailed(CalibrateBatch(scenario_.radar_frames, scenario_.camera_poses, bad),
               "scale must be finite and > 0");
  BatchCalibrationOptions options;
  options.time_offset_window_s = 0.0;
  ExpectFailed(CalibrateBatch(scenario_.radar_frames, scenario_.camera_poses, guess_, options),
               "invalid options: time_offset_window_s");
  std::vector<RadarFrame> few(scenario_.radar_frames.begin(), scenario_.radar_frames.begin() + 10);
  ExpectFailed(CalibrateBatch(few, scenario_.camera_poses, guess_), "at least 20 needed");
  // Frames without detections give no ego-velocity: nothing to calibrate with.
  std::vector<RadarFrame> empty = scenario_.radar_frames;
  for (RadarFrame& frame : empty) frame.points.clear();
  const CalibrationResult r = CalibrateBatch(empty, scenario_.camera_poses, guess_);
  ExpectFailed(r, "0 frames with an ego-velocity estimate");
  EXPECT_EQ(r.counts.radar_frames_rejected, empty.size());
}

}  // namespace
}  // namespace radcal::calib
