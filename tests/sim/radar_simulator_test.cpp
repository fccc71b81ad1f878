#include "radcal/sim/radar_simulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "radcal/sim/scenario.hpp"

namespace radcal::sim {
namespace {

Eigen::Vector3d PointVector(const RadarPoint& p) {
  return Eigen::Vector3f(p.x_m, p.y_m, p.z_m).cast<double>();
}

ScenarioOptions NoiselessOptions(TrajectoryProfile profile, std::uint64_t seed) {
  ScenarioOptions options = ScenarioOptions::ForProfile(profile, seed);
  RadarSimulatorOptions& radar = options.radar;
  radar.range_sigma_m = 0.0;
  radar.azimuth_sigma_rad = 0.0;
  radar.elevation_sigma_rad = 0.0;
  radar.doppler_sigma_mps = 0.0;
  return options;
}

class RadarProfileTest : public ::testing::TestWithParam<TrajectoryProfile> {};

// Without noise the only error is float storage: each of x, y, z and the Doppler carries a relative
// rounding error of at most 2^-24 = 6e-8, so |doppler + u . v_r| <= ~4 * 6e-8 * (1 + |v_r|).
TEST_P(RadarProfileTest, NoiselessStaticDopplerIsMinusUDotV) {
  ScenarioOptions options = NoiselessOptions(GetParam(), 21);
  options.duration_s = 20.0;
  options.radar.outlier_fraction = 0.2;
  const Scenario scenario = GenerateScenario(options);
  ASSERT_FALSE(scenario.radar_frames.empty());
  std::size_t n_static = 0;
  std::size_t n_moving = 0;
  for (std::size_t k = 0; k < scenario.radar_frames.size(); ++k) {
    const RadarFrame& frame = scenario.radar_frames[k];
    const RadarFrameTruth& truth = scenario.radar_truth[k];
    ASSERT_EQ(frame.points.size(), truth.labels.size());
    const double tolerance = 3e-7 * (1.0 + truth.v_r_mps.norm());
    for (std::size_t i = 0; i < frame.points.size(); ++i) {
      const Eigen::Vector3d u = PointVector(frame.points[i]).normalized();
      const double residual =
          static_cast<double>(frame.points[i].doppler_mps) + u.dot(truth.v_r_mps);
      if (truth.labels[i] == PointLabel::kStatic) {
        EXPECT_LT(std::abs(residual), tolerance) << "frame " << k << " point " << i;
        ++n_static;
      } else if (truth.labels[i] == PointLabel::kMovingObject) {
        // A moving object's own radial speed is at least the configured minimum.
        EXPECT_GT(std::abs(residual), options.radar.min_object_radial_speed_mps - tolerance);
        ++n_moving;
      }
    }
  }
  EXPECT_GT(n_static, 10 * scenario.radar_frames.size());
  EXPECT_GT(n_moving, 0u);
}

// Doppler noise sigma with exact angles: the residual is exactly the Doppler noise (plus float
// rounding, 1e-6 of sigma). Over N ~ 20000 residuals the sample mean has standard error sigma /
// sqrt(N) and the sample standard deviation sigma / sqrt(2 N); the bounds are five of them.
TEST_P(RadarProfileTest, StaticDopplerResidualHasConfiguredNoise) {
  ScenarioOptions options = NoiselessOptions(GetParam(), 22);
  options.duration_s = 30.0;
  options.radar.range_sigma_m = 0.05;
  options.radar.doppler_sigma_mps = 0.1;
  const Scenario scenario = GenerateScenario(options);
  std::vector<double> residuals;
  for (std::size_t k = 0; k < scenario.radar_frames.size(); ++k) {
    const RadarFrame& frame = scenario.radar_frames[k];
    for (std::size_t i = 0; i < frame.points.size(); ++i) {
      if (scenario.radar_truth[k].labels[i] != PointLabel::kStatic) continue;
      const Eigen::Vector3d u = PointVector(frame.points[i]).normalized();
      residuals.push_back(static_cast<double>(frame.points[i].doppler_mps) +
                          u.dot(scenario.radar_truth[k].v_r_mps));
    }
  }
  const auto n = static_cast<double>(residuals.size());
  ASSERT_GT(n, 10000.0);
  double mean = 0.0;
  for (const double r : residuals) mean += r;
  mean /= n;
  double var = 0.0;
  for (const double r : residuals) var += (r - mean) * (r - mean);
  const double sigma = std::sqrt(var / (n - 1.0));
  EXPECT_NEAR(mean, 0.0, 5.0 * 0.1 / std::sqrt(n));
  EXPECT_NEAR(sigma, 0.1, 5.0 * 0.1 / std::sqrt(2.0 * n));
}

TEST_P(RadarProfileTest, PointsRespectFieldOfViewBudgetAndSnrGate) {
  const ScenarioOptions options = ScenarioOptions::ForProfile(GetParam(), 23);
  const Scenario scenario = GenerateScenario(options);
  const RadarSimulatorOptions& radar = options.radar;
  std::vector<std::size_t> inliers;
  for (std::size_t k = 0; k < scenario.radar_frames.size(); ++k) {
    const RadarFrame& frame = scenario.radar_frames[k];
    EXPECT_LE(frame.points.size(), radar.max_points);
    EXPECT_EQ(frame.frame_number, k);
    inliers.push_back(scenario.radar_truth[k].CountStatic());
    for (std::size_t i = 0; i < frame.points.size(); ++i) {
      const RadarPoint& p = frame.points[i];
      if (scenario.radar_truth[k].labels[i] != PointLabel::kStatic) continue;
      const Eigen::Vector3d v = PointVector(p);
      // Angle noise (3 sigma) may push a point just past the limits.
      EXPECT_LE(std::abs(std::atan2(v.x(), v.y())),
                radar.max_azimuth_rad + 5.0 * radar.azimuth_sigma_rad);
      EXPECT_LE(std::abs(std::asin(v.z() / v.norm())),
                radar.max_elevation_rad + 5.0 * radar.elevation_sigma_rad);
      EXPECT_GE(p.snr_db, radar.min_snr_db);
      EXPECT_LT(p.snr_db, 80.0f);
      EXPECT_NEAR(p.noise_db, radar.noise_floor_db, 6.0 * radar.noise_sigma_db);
    }
    float last_range = 0.0f;
    for (const RadarPoint& p : frame.points) {
      const float range = std::sqrt(p.x_m * p.x_m + p.y_m * p.y_m + p.z_m * p.z_m);
      EXPECT_GE(range, last_range - 1e-4f) << "points are listed by increasing range";
      last_range = range;
    }
  }
  // The thesis' data had at least 15 static inliers per frame; the scenes are built to match.
  std::sort(inliers.begin(), inliers.end());
  EXPECT_GE(inliers[inliers.size() / 10], 15u);
}

INSTANTIATE_TEST_SUITE_P(AllProfiles, RadarProfileTest,
                         ::testing::Values(TrajectoryProfile::kHandheld, TrajectoryProfile::kAgile,
                                           TrajectoryProfile::kVehicle),
                         [](const ::testing::TestParamInfo<TrajectoryProfile>& param_info) {
                           return std::string(ToString(param_info.param));
                         });

TEST(RadarSimulatorTest, OutlierFractionAndShareAsConfigured) {
  ScenarioOptions options = ScenarioOptions::ForProfile(TrajectoryProfile::kHandheld, 24);
  options.radar.outlier_fraction = 0.3;
  options.radar.multipath_share = 0.4;
  const Scenario scenario = GenerateScenario(options);
  std::size_t total = 0;
  std::size_t outliers = 0;
  std::size_t multipath = 0;
  for (const RadarFrameTruth& truth : scenario.radar_truth) {
    const std::size_t n = truth.labels.size();
    const std::size_t n_out = n - truth.CountStatic();
    // round(f n) per frame.
    EXPECT_LE(std::abs(static_cast<double>(n_out) - 0.3 * static_cast<double>(n)), 0.5 + 1e-9);
    total += n;
    outliers += n_out;
    multipath += static_cast<std::size_t>(
        std::count(truth.labels.begin(), truth.labels.end(), PointLabel::kMultipath));
  }
  ASSERT_GT(total, 10000u);
  EXPECT_NEAR(static_cast<double>(outliers) / static_cast<double>(total), 0.3, 0.01);
  // round(share * n_out) per frame: within half a point per frame of the share.
  EXPECT_NEAR(
      static_cast<double>(multipath) / static_cast<double>(outliers), 0.4,
      0.5 * static_cast<double>(scenario.radar_truth.size()) / static_cast<double>(outliers));
}

TEST(RadarSimulatorTest, WrapDopplerIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(WrapDoppler(0.5, 2.0), 0.5);
  EXPECT_DOUBLE_EQ(WrapDoppler(2.5, 2.0), -1.5);
  EXPECT_DOUBLE_EQ(WrapDoppler(-2.5, 2.0), 1.5);
  EXPECT_DOUBLE_EQ(WrapDoppler(2.0, 2.0), -2.0);
  EXPECT_DOUBLE_EQ(WrapDoppler(-2.0, 2.0), -2.0);
  EXPECT_DOUBLE_EQ(WrapDoppler(9.0, 2.0), 1.0);
}

// Aliasing changes nothing but the Doppler, and the wrapped value differs from the true one by a
// whole number of 2 v_max (to float rounding).
TEST(RadarSimulatorTest, AliasingWrapsDopplerOnly) {
  ScenarioOptions options = ScenarioOptions::ForProfile(TrajectoryProfile::kVehicle, 25);
  options.duration_s = 20.0;
  const Scenario plain = GenerateScenario(options);
  const double v_max = 2.56;
  options.radar.doppler_ambiguity_mps = v_max;
  const Scenario aliased = GenerateScenario(options);
  ASSERT_EQ(plain.radar_frames.size(), aliased.radar_frames.size());
  std::size_t wrapped = 0;
  for (std::size_t k = 0; k < plain.radar_frames.size(); ++k) {
    const auto& a = plain.radar_frames[k].points;
    const auto& b = aliased.radar_frames[k].points;
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].x_m, b[i].x_m);
      EXPECT_EQ(a[i].snr_db, b[i].snr_db);
      EXPECT_GE(b[i].doppler_mps, -v_max);
      EXPECT_LT(b[i].doppler_mps, v_max);
      const double cycles =
          (static_cast<double>(a[i].doppler_mps) - static_cast<double>(b[i].doppler_mps)) /
          (2.0 * v_max);
      EXPECT_NEAR(cycles, std::round(cycles), 1e-5);
      if (std::round(cycles) != 0.0) ++wrapped;
    }
  }
  // A car at 2.5-6.5 m/s sees radial speeds above 2.56 m/s ahead.
  EXPECT_GT(wrapped, 100u);
}

TEST(RadarSimulatorTest, StampsCarryTimeOffsetAndJitter) {
  ScenarioOptions options = ScenarioOptions::ForProfile(TrajectoryProfile::kHandheld, 26);
  options.time_offset_s = -0.0314;
  const Scenario exact = GenerateScenario(options);
  for (std::size_t k = 0; k < exact.radar_frames.size(); ++k) {
    EXPECT_EQ(exact.radar_frames[k].stamp + exact.truth.time_offset,
              exact.radar_truth[k].t_camera_clock);
  }
  EXPECT_EQ(exact.truth.time_offset, Duration(-31'400'000));
  // 20 Hz frames: consecutive instants one period apart on the camera clock.
  EXPECT_EQ(exact.radar_truth[1].t_camera_clock - exact.radar_truth[0].t_camera_clock,
            Duration(50'000'000));

  options.radar.stamp_jitter_sigma_s = 0.001;
  const Scenario jittered = GenerateScenario(options);
  double sum_sq = 0.0;
  for (std::size_t k = 0; k < jittered.radar_frames.size(); ++k) {
    const double e = ToSeconds(jittered.radar_frames[k].stamp + jittered.truth.time_offset -
                               jittered.radar_truth[k].t_camera_clock);
    sum_sq += e * e;
  }
  const auto n = static_cast<double>(jittered.radar_frames.size());
  // The standard deviation of the jitter estimate is sigma / sqrt(2 n) (n = 1200): 2% of sigma.
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.001, 5.0 * 0.001 / std::sqrt(2.0 * n));
}

TEST(RadarSimulatorTest, OptionsValidation) {
  RadarSimulatorOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.outlier_fraction = 0.95;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("outlier_fraction"), std::string::npos);
  options = RadarSimulatorOptions();
  options.max_range_m = 0.1;
  EXPECT_FALSE(options.IsValid(&error));
  options = RadarSimulatorOptions();
  options.doppler_sigma_mps = -1.0;
  EXPECT_FALSE(options.IsValid(&error));
}

}  // namespace
}  // namespace radcal::sim
