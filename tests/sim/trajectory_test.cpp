#include "radcal/sim/trajectory.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "radcal/core/median.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/sim/mounting.hpp"
#include "radcal/sim/sensor_rig.hpp"

namespace radcal::sim {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

SensorRig MakeRig(TrajectoryProfile profile, std::uint64_t seed) {
  Random rng(seed);
  TrajectoryOptions options;
  options.profile = profile;
  options.heading_rad = rng.Uniform(0.0, 6.0);
  MountingOptions mounting;
  return SensorRig(Trajectory::Generate(options, rng), DrawMounting(mounting, rng), Timestamp(0));
}

KinematicState RadarAt(const SensorRig& rig, double t_s) {
  return rig.RadarState(Timestamp(0) + DurationFromSeconds(t_s));
}

class TrajectoryProfileTest : public ::testing::TestWithParam<TrajectoryProfile> {};

// Central differences with h = 1e-4 s have truncation error h^2 / 6 |x'''| <= ~1e-7 for these
// signals (|x'''| < 1e3 in SI units even for the agile profile's rotation) and round-off
// eps |x| / h ~ 1e-10, so 1e-6 separates exact derivatives from wrong ones (a wrong sign or
// frame gives errors of order |x'|).
TEST_P(TrajectoryProfileTest, RadarDerivativesMatchCentralDifferences) {
  const SensorRig rig = MakeRig(GetParam(), 11);
  const double h = 1e-4;
  for (double t = 0.3; t < 40.0; t += 3.7) {
    const KinematicState x = RadarAt(rig, t);
    const KinematicState xm = RadarAt(rig, t - h);
    const KinematicState xp = RadarAt(rig, t + h);
    const Eigen::Vector3d v_fd = (xp.T_sx.t - xm.T_sx.t) / (2.0 * h);
    const Eigen::Vector3d a_fd = (xp.v_s_mps - xm.v_s_mps) / (2.0 * h);
    const Eigen::Vector3d omega_fd =
        geometry::LogSO3<double>(xm.T_sx.R.transpose() * xp.T_sx.R) / (2.0 * h);
    const Eigen::Vector3d alpha_fd = (xp.omega_x_radps - xm.omega_x_radps) / (2.0 * h);
    EXPECT_LT((x.v_s_mps - v_fd).norm(), 1e-6) << "t = " << t;
    EXPECT_LT((x.a_s_mps2 - a_fd).norm(), 1e-6) << "t = " << t;
    EXPECT_LT((x.omega_x_radps - omega_fd).norm(), 1e-6) << "t = " << t;
    EXPECT_LT((x.alpha_x_radps2 - alpha_fd).norm(), 1e-6) << "t = " << t;
  }
}

TEST_P(TrajectoryProfileTest, CameraAndRadarAreRigidlyLinkedByTcr) {
  const SensorRig rig = MakeRig(GetParam(), 12);
  for (double t = 0.0; t < 30.0; t += 1.3) {
    const Timestamp stamp = Timestamp(0) + DurationFromSeconds(t);
    const geometry::SE3<double> T_sc = rig.CameraState(stamp).T_sx;
    const geometry::SE3<double> T_sr = rig.RadarState(stamp).T_sx;
    const geometry::SE3<double> T_sc_from_radar = T_sr * rig.T_cr().Inverse();
    EXPECT_LT((T_sc.R - T_sc_from_radar.R).norm(), 1e-12);
    EXPECT_LT((T_sc.t - T_sc_from_radar.t).norm(), 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(AllProfiles, TrajectoryProfileTest,
                         ::testing::Values(TrajectoryProfile::kHandheld, TrajectoryProfile::kAgile,
                                           TrajectoryProfile::kVehicle),
                         [](const ::testing::TestParamInfo<TrajectoryProfile>& param_info) {
                           return std::string(ToString(param_info.param));
                         });

struct SpeedStats {
  double median_linear_mps;
  double median_angular_degps;
  double min_linear_mps;
  double max_linear_mps;
  double max_angular_degps;
  // Smallest / largest eigenvalue of the second moment of the velocity and angular velocity
  // directions: near zero when the motion misses an axis.
  double linear_spread;
  double angular_spread;
};

SpeedStats Measure(TrajectoryProfile profile, std::uint64_t seed) {
  const SensorRig rig = MakeRig(profile, seed);
  std::vector<double> linear;
  std::vector<double> angular;
  Eigen::Matrix3d m_v = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d m_w = Eigen::Matrix3d::Zero();
  for (double t = 0.0; t < 60.0; t += 0.01) {
    const KinematicState x = RadarAt(rig, t);
    const Eigen::Vector3d v_r = x.VelocityInBody();
    linear.push_back(v_r.norm());
    angular.push_back(x.omega_x_radps.norm() * kRadToDeg);
    m_v += v_r * v_r.transpose();
    m_w += x.omega_x_radps * x.omega_x_radps.transpose();
  }
  const Eigen::Vector3d ev_v = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m_v).eigenvalues();
  const Eigen::Vector3d ev_w = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m_w).eigenvalues();
  return {Median(linear),
          Median(angular),
          *std::min_element(linear.begin(), linear.end()),
          *std::max_element(linear.begin(), linear.end()),
          *std::max_element(angular.begin(), angular.end()),
          ev_v[0] / ev_v[2],
          ev_w[0] / ev_w[2]};
}

// The ranges are the ones the header documents for each profile.
TEST(TrajectoryTest, HandheldIsFasterAndTurnsSlowerThanAgile) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const SpeedStats handheld = Measure(TrajectoryProfile::kHandheld, seed);
    const SpeedStats agile = Measure(TrajectoryProfile::kAgile, seed);
    RecordProperty("handheld_" + std::to_string(seed),
                   std::to_string(handheld.median_linear_mps) + " m/s " +
                       std::to_string(handheld.median_angular_degps) + " deg/s");
    RecordProperty("agile_" + std::to_string(seed),
                   std::to_string(agile.median_linear_mps) + " m/s " +
                       std::to_string(agile.median_angular_degps) + " deg/s");
    EXPECT_GT(handheld.median_linear_mps, 1.25 * agile.median_linear_mps) << "seed " << seed;
    EXPECT_LT(3.0 * handheld.median_angular_degps, agile.median_angular_degps) << "seed " << seed;
    EXPECT_GT(handheld.median_linear_mps, 0.6);
    EXPECT_LT(handheld.median_linear_mps, 1.4);
    EXPECT_GT(handheld.median_angular_degps, 8.0);
    EXPECT_LT(handheld.median_angular_degps, 20.0);
    EXPECT_GT(agile.median_linear_mps, 0.35);
    EXPECT_LT(agile.median_linear_mps, 0.8);
    EXPECT_GT(agile.median_angular_degps, 50.0);
    EXPECT_LT(agile.median_angular_degps, 100.0);
    // Excitation about every axis and along every direction (thesis eq. 5.58).
    EXPECT_GT(handheld.linear_spread, 0.02);
    EXPECT_GT(handheld.angular_spread, 0.02);
    EXPECT_GT(agile.linear_spread, 0.02);
    EXPECT_GT(agile.angular_spread, 0.02);
  }
}

TEST(TrajectoryTest, VehicleDrivesAtCarSpeedsAndOnlyYaws) {
  for (std::uint64_t seed = 1; seed <= 16; ++seed) {
    const SpeedStats vehicle = Measure(TrajectoryProfile::kVehicle, seed);
    // The rig's speed lies in [2.16, 7.77] m/s (trajectory.cpp); the radar's lever arm (< 0.15 m)
    // times the yaw rate (< 0.8 rad/s) moves it by at most 0.12 m/s.
    EXPECT_GT(vehicle.min_linear_mps, 2.16 - 0.12) << "seed " << seed;
    EXPECT_LT(vehicle.max_linear_mps, 7.77 + 0.12) << "seed " << seed;
    EXPECT_LT(vehicle.max_angular_degps, 45.0) << "seed " << seed;
    // Rotation about one axis only: the angular-velocity moment has rank one; the eigen-solver
    // resolves the zero eigenvalues to ~1e-16 of the largest.
    EXPECT_LT(vehicle.angular_spread, 1e-12) << "seed " << seed;
  }
}

TEST(TrajectoryTest, VehicleIsPlanar) {
  const SensorRig rig = MakeRig(TrajectoryProfile::kVehicle, 3);
  const KinematicState first = RadarAt(rig, 0.0);
  const Eigen::Vector3d up_r0 = first.T_sx.R.transpose() * Eigen::Vector3d::UnitZ();
  for (double t = 0.0; t < 60.0; t += 0.05) {
    const KinematicState x = RadarAt(rig, t);
    EXPECT_NEAR(x.T_sx.t.z(), first.T_sx.t.z(), 1e-12);
    EXPECT_NEAR(x.v_s_mps.z(), 0.0, 1e-12);
    // Constant roll and pitch: the scene's up axis seen from the radar never moves.
    EXPECT_LT((x.T_sx.R.transpose() * Eigen::Vector3d::UnitZ() - up_r0).norm(), 1e-12);
    // Yaw only: the angular velocity is along up.
    EXPECT_LT(x.omega_x_radps.cross(up_r0).norm(), 1e-12);
  }
}

TEST(TrajectoryTest, ProfileNamesRoundTrip) {
  for (const TrajectoryProfile p :
       {TrajectoryProfile::kHandheld, TrajectoryProfile::kAgile, TrajectoryProfile::kVehicle}) {
    EXPECT_EQ(TrajectoryProfileFromString(ToString(p)), p);
  }
  EXPECT_FALSE(TrajectoryProfileFromString("boat").has_value());
}

}  // namespace
}  // namespace radcal::sim
