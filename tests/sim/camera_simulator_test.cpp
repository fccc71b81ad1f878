#include "radcal/sim/camera_simulator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <vector>

#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/sim/scenario.hpp"

namespace radcal::sim {
namespace {

geometry::SE3<double> PoseOf(const StampedPose& pose) {
  return {geometry::RotationMatrixFromQuaternion<double>(pose.q_world_body), pose.p_world_body};
}

/// The pose a perfect tracker reports, built from the radar truth: T_wc = T_ws T_sr T_cr^-1, in
/// camera units.
geometry::SE3<double> ExpectedPose(const Scenario& scenario, Timestamp stamp) {
  const geometry::SE3<double> T_sr = scenario.rig.RadarState(stamp).T_sx;
  geometry::SE3<double> T_wc = scenario.truth.T_ws * T_sr * scenario.truth.T_cr.Inverse();
  T_wc.t /= scenario.truth.scale;
  return T_wc;
}

TEST(CameraSimulatorTest, TruthPosesFollowRadarMountingAndScale) {
  for (const bool metric : {true, false}) {
    ScenarioOptions options = ScenarioOptions::ForProfile(TrajectoryProfile::kAgile, 31);
    options.metric = metric;
    options.duration_s = 10.0;
    const Scenario scenario = GenerateScenario(options);
    EXPECT_EQ(scenario.truth.scale == 1.0, metric);
    ASSERT_EQ(scenario.camera_poses.size(), 300u);
    for (std::size_t j = 0; j < scenario.camera_poses.size(); ++j) {
      const StampedPose& pose = scenario.camera_poses[j];
      EXPECT_EQ(pose.stamp,
                options.start + Duration((static_cast<std::int64_t>(j) * 2'000'000'000 + 30) / 60));
      const geometry::SE3<double> expected = ExpectedPose(scenario, pose.stamp);
      const geometry::SE3<double> actual = PoseOf(pose);
      EXPECT_LT(geometry::AngularDistanceDeg<double>(actual.R, expected.R), 1e-7);
      EXPECT_LT((actual.t - expected.t).norm(), 1e-9 * (1.0 + expected.t.norm()));
    }
  }
}

TEST(CameraSimulatorTest, WorldFrameIsRandomAndNotTheFirstPose) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    ScenarioOptions options = ScenarioOptions::ForProfile(TrajectoryProfile::kHandheld, seed);
    options.duration_s = 2.0;
    const Scenario scenario = GenerateScenario(options);
    const geometry::SE3<double>& T_ws = scenario.truth.T_ws;
    EXPECT_GT(geometry::AngularDistanceDeg<double>(T_ws.R, Eigen::Matrix3d::Identity()), 1.0);
    EXPECT_GT(T_ws.t.norm(), 0.1);
    // The scene frame is gravity aligned; the world must not be.
    EXPECT_LT((T_ws.R * Eigen::Vector3d::UnitZ()).z(), 0.9999);
    const geometry::SE3<double> first = PoseOf(scenario.camera_poses.front());
    EXPECT_GT(geometry::AngularDistanceDeg<double>(first.R, Eigen::Matrix3d::Identity()), 1.0);
    EXPECT_GT(first.t.norm(), 0.1);
  }
}

// Rotation noise Exp(n) R with n ~ N(0, s^2 I): Log(R_meas R_true^T) = n exactly. Translation noise
// is added in metres before dividing by the scale. Over 3 x 1800 samples the sample standard
// deviation has a relative standard error of 1 / sqrt(2 * 5400) = 1%; the bound is 5%.
TEST(CameraSimulatorTest, PoseNoiseHasConfiguredSpread) {
  ScenarioOptions options = ScenarioOptions::ForProfile(TrajectoryProfile::kHandheld, 32);
  options.metric = false;
  options.scale = 2.5;
  options.camera.rotation_sigma_rad = 0.01;
  options.camera.translation_sigma_m = 0.02;
  const Scenario scenario = GenerateScenario(options);
  double rot_sq = 0.0;
  double trans_sq = 0.0;
  for (const StampedPose& pose : scenario.camera_poses) {
    const geometry::SE3<double> expected = ExpectedPose(scenario, pose.stamp);
    const geometry::SE3<double> actual = PoseOf(pose);
    rot_sq += geometry::LogSO3<double>(actual.R * expected.R.transpose()).squaredNorm();
    trans_sq += ((actual.t - expected.t) * 2.5).squaredNorm();
  }
  const double n = 3.0 * static_cast<double>(scenario.camera_poses.size());
  EXPECT_NEAR(std::sqrt(rot_sq / n), 0.01, 0.05 * 0.01);
  EXPECT_NEAR(std::sqrt(trans_sq / n), 0.02, 0.05 * 0.02);
}

ScenarioOptions PnpOptions(TrajectoryProfile profile, std::uint64_t seed, double corner_sigma_px) {
  ScenarioOptions options = ScenarioOptions::ForProfile(profile, seed);
  options.camera.source = CameraPoseSource::kCheckerboardPnp;
  options.camera.board.corner_sigma_px = corner_sigma_px;
  return options;
}

class PnpProfileTest : public ::testing::TestWithParam<TrajectoryProfile> {};

// Noise-free corners: IPPE + LM converge to the exact pose (to ~1e-9 of the board distance).
TEST_P(PnpProfileTest, NoiselessPnpRecoversTruthAndTheBoardStaysInView) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    ScenarioOptions options = PnpOptions(GetParam(), seed, 0.0);
    options.metric = seed % 2 == 0;
    const Scenario scenario = GenerateScenario(options);
    const std::size_t instants = scenario.camera_poses.size() + scenario.camera_frames_without_pose;
    ASSERT_EQ(instants, 1800u);
    RecordProperty("visible_" + std::to_string(seed), std::to_string(scenario.camera_poses.size()));
    EXPECT_GT(static_cast<double>(scenario.camera_poses.size()),
              0.9 * static_cast<double>(instants))
        << "seed " << seed;
    for (const StampedPose& pose : scenario.camera_poses) {
      const geometry::SE3<double> expected = ExpectedPose(scenario, pose.stamp);
      const geometry::SE3<double> actual = PoseOf(pose);
      EXPECT_LT(geometry::AngularDistanceDeg<double>(actual.R, expected.R), 1e-6);
      EXPECT_LT((actual.t - expected.t).norm(), 1e-7);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(HandheldAndAgile, PnpProfileTest,
                         ::testing::Values(TrajectoryProfile::kHandheld, TrajectoryProfile::kAgile),
                         [](const ::testing::TestParamInfo<TrajectoryProfile>& param_info) {
                           return std::string(ToString(param_info.param));
                         });

// With pixel noise sigma, the first-order covariance of the PnP pose is sigma^2 (J^T J)^-1, J the
// Jacobian of the projected corners w.r.t. a left perturbation [dphi, dt] of T_cb. PnP is the
// maximum-likelihood estimate here, so e^T (J^T J) e / sigma^2 is chi-square with 6 degrees of
// freedom: mean 6, standard error sqrt(12 / N) = 0.08 over N ~ 1700 frames. The bounds allow
// 6 standard errors plus a little for the linearisation.
TEST(CameraSimulatorTest, PnpErrorsMatchPixelNoise) {
  const double sigma_px = 0.3;
  ScenarioOptions options = PnpOptions(TrajectoryProfile::kHandheld, 33, sigma_px);
  const Scenario scenario = GenerateScenario(options);
  const CheckerboardOptions& board = options.camera.board;
  const PinholeIntrinsics& k = options.camera.intrinsics;
  const std::vector<Eigen::Vector3d> corners = CheckerboardCorners(board, board.square_size_m);
  auto project = [&](const geometry::SE3<double>& T_cb) {
    Eigen::VectorXd uv(2 * static_cast<Eigen::Index>(corners.size()));
    for (std::size_t i = 0; i < corners.size(); ++i) {
      const Eigen::Vector3d p = T_cb * corners[i];
      uv[static_cast<Eigen::Index>(2 * i)] = k.fx_px * p.x() / p.z() + k.cx_px;
      uv[static_cast<Eigen::Index>(2 * i + 1)] = k.fy_px * p.y() / p.z() + k.cy_px;
    }
    return uv;
  };
  double nees_sum = 0.0;
  double reported_nees_sum = 0.0;
  double max_translation_error_m = 0.0;
  for (const StampedPose& pose : scenario.camera_poses) {
    // The covariance the pose carries (StampedPose convention, of T_wc) explains its own error.
    ASSERT_TRUE(pose.covariance.has_value());
    const geometry::SE3<double> T_wc = ExpectedPose(scenario, pose.stamp);
    Eigen::Matrix<double, 6, 1> e_wc;
    e_wc.head<3>() = geometry::LogSO3<double>(PoseOf(pose).R * T_wc.R.transpose());
    e_wc.tail<3>() = pose.p_world_body - T_wc.t;
    reported_nees_sum += e_wc.dot(pose.covariance->ldlt().solve(e_wc));

    const geometry::SE3<double> T_cb = ExpectedPose(scenario, pose.stamp).Inverse();
    const geometry::SE3<double> T_cb_est = PoseOf(pose).Inverse();
    Eigen::Matrix<double, Eigen::Dynamic, 6> J(2 * static_cast<Eigen::Index>(corners.size()), 6);
    const double h = 1e-6;
    for (int c = 0; c < 6; ++c) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      d[c] = h;
      auto perturbed = [&](double sign) {
        geometry::SE3<double> T = T_cb;
        T.R = geometry::ExpSO3<double>(sign * d.head<3>()) * T.R;
        T.t += sign * d.tail<3>();
        return project(T);
      };
      J.col(c) = (perturbed(1.0) - perturbed(-1.0)) / (2.0 * h);
    }
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = geometry::LogSO3<double>(T_cb_est.R * T_cb.R.transpose());
    e.tail<3>() = T_cb_est.t - T_cb.t;
    nees_sum += e.dot(J.transpose() * J * e) / (sigma_px * sigma_px);
    max_translation_error_m = std::max(max_translation_error_m, e.tail<3>().norm());
  }
  const double n = static_cast<double>(scenario.camera_poses.size());
  ASSERT_GT(n, 1500.0);
  RecordProperty("mean_nees", std::to_string(nees_sum / n));
  RecordProperty("max_translation_error_m", std::to_string(max_translation_error_m));
  EXPECT_NEAR(nees_sum / n, 6.0, 0.6);
  RecordProperty("mean_reported_nees", std::to_string(reported_nees_sum / n));
  EXPECT_NEAR(reported_nees_sum / n, 6.0, 0.6);
}

TEST(CameraSimulatorTest, PnpWithWrongSquareSizeGivesScaledPoses) {
  ScenarioOptions options = PnpOptions(TrajectoryProfile::kAgile, 34, 0.0);
  options.metric = false;
  options.scale = 0.4;
  options.duration_s = 5.0;
  const Scenario scenario = GenerateScenario(options);
  ASSERT_FALSE(scenario.camera_poses.empty());
  for (const StampedPose& pose : scenario.camera_poses) {
    const geometry::SE3<double> expected = ExpectedPose(scenario, pose.stamp);
    // Camera units are metres / 0.4: positions 2.5 times the metric ones in the board frame.
    EXPECT_LT((pose.p_world_body - expected.t).norm(), 1e-7);
    EXPECT_GT(pose.p_world_body.norm(), 2.5 * 2.0);
  }
}

TEST(CameraSimulatorTest, OptionsValidation) {
  CameraSimulatorOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.board.squares_x = 2;
  EXPECT_FALSE(options.IsValid(&error));
  options = CameraSimulatorOptions();
  options.intrinsics.fx_px = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  ScenarioOptions scenario = PnpOptions(TrajectoryProfile::kVehicle, 1, 0.1);
  EXPECT_FALSE(scenario.IsValid(&error));
  EXPECT_NE(error.find("checkerboard"), std::string::npos);
}

}  // namespace
}  // namespace radcal::sim
