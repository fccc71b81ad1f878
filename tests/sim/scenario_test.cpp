#include "radcal/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <ctime>

#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/so3.hpp"

namespace radcal::sim {
namespace {

bool SamePoses(const std::vector<StampedPose>& a, const std::vector<StampedPose>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].stamp != b[i].stamp || a[i].q_world_body.coeffs() != b[i].q_world_body.coeffs() ||
        a[i].p_world_body != b[i].p_world_body) {
      return false;
    }
  }
  return true;
}

class ScenarioProfileTest : public ::testing::TestWithParam<TrajectoryProfile> {};

TEST_P(ScenarioProfileTest, SameSeedIsBitIdenticalDifferentSeedDiffers) {
  ScenarioOptions options = ScenarioOptions::ForProfile(GetParam(), 41);
  options.duration_s = 20.0;
  options.metric = false;
  options.radar.stamp_jitter_sigma_s = 0.0005;
  options.camera.rotation_sigma_rad = 0.002;
  options.camera.translation_sigma_m = 0.005;
  const Scenario a = GenerateScenario(options);
  const Scenario b = GenerateScenario(options);
  EXPECT_EQ(a.radar_frames, b.radar_frames);
  ASSERT_EQ(a.radar_truth.size(), b.radar_truth.size());
  for (std::size_t k = 0; k < a.radar_truth.size(); ++k) {
    EXPECT_EQ(a.radar_truth[k].labels, b.radar_truth[k].labels);
    EXPECT_EQ(a.radar_truth[k].v_r_mps, b.radar_truth[k].v_r_mps);
    EXPECT_EQ(a.radar_truth[k].t_camera_clock, b.radar_truth[k].t_camera_clock);
  }
  EXPECT_TRUE(SamePoses(a.camera_poses, b.camera_poses));
  EXPECT_EQ(a.truth.T_cr.R, b.truth.T_cr.R);
  EXPECT_EQ(a.truth.T_cr.t, b.truth.T_cr.t);
  EXPECT_EQ(a.truth.time_offset, b.truth.time_offset);
  EXPECT_EQ(a.truth.scale, b.truth.scale);
  EXPECT_EQ(a.scene.scatterers.size(), b.scene.scatterers.size());

  options.seed = 42;
  const Scenario c = GenerateScenario(options);
  EXPECT_NE(a.radar_frames, c.radar_frames);
  EXPECT_FALSE(SamePoses(a.camera_poses, c.camera_poses));
  EXPECT_NE(a.truth.T_cr.t, c.truth.T_cr.t);
  EXPECT_NE(a.truth.time_offset, c.truth.time_offset);
  EXPECT_NE(a.truth.scale, c.truth.scale);
}

// The radar stays inside the room (or the lot) with the clearance the scene promises, to the 1 mm
// by which the path may stray between the 20 ms samples the scene is built around.
TEST_P(ScenarioProfileTest, RadarStaysInsideTheScene) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Scenario scenario = GenerateScenario(ScenarioOptions::ForProfile(GetParam(), seed));
    const Eigen::AlignedBox3d& box = scenario.scene.bounds_s;
    const double clearance = GetParam() == TrajectoryProfile::kVehicle
                                 ? scenario.options.parking_lot.margin_m
                                 : scenario.options.room.clearance_m;
    for (std::size_t k = 0; k < scenario.radar_truth.size(); k += 7) {
      const Eigen::Vector3d p =
          scenario.rig.RadarState(scenario.radar_truth[k].t_camera_clock).T_sx.t;
      for (int i = 0; i < 2; ++i) {
        EXPECT_GE(p[i] - box.min()[i], clearance - 1e-3);
        EXPECT_GE(box.max()[i] - p[i], clearance - 1e-3);
      }
      EXPECT_GT(p.z(), box.min().z());
      EXPECT_LT(p.z(), box.max().z());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllProfiles, ScenarioProfileTest,
                         ::testing::Values(TrajectoryProfile::kHandheld, TrajectoryProfile::kAgile,
                                           TrajectoryProfile::kVehicle),
                         [](const ::testing::TestParamInfo<TrajectoryProfile>& param_info) {
                           return std::string(ToString(param_info.param));
                         });

/// Metric radar pose from an output camera pose: T_wr = (R_wc, s p_wc) T_cr.
geometry::SE3<double> RadarFromCamera(const StampedPose& pose, const ScenarioTruth& truth) {
  const geometry::SE3<double> T_wc{
      geometry::RotationMatrixFromQuaternion<double>(pose.q_world_body),
      truth.scale * pose.p_world_body};
  return T_wc * truth.T_cr;
}

// End to end, as a calibrator sees the data: the radar velocity rebuilt from the camera poses alone
// (differentiated at radar stamp + tau, through the scale and T_cr) explains every static Doppler.
// Camera poses at 1 kHz, three around the instant: quadratic interpolation of the position and
// first-order interpolation of the rotation leave errors of order h^2 |jerk| + h^2 |omega|^2 |v|
// ~ 1e-5 m/s. A sign error in tau (60 ms at |a| ~ 1 m/s^2) or a wrong scale would leave 1e-2 or
// more.
TEST(ScenarioTest, DopplerAgreesWithCameraMotionThroughTauScaleAndTcr) {
  ScenarioOptions options = ScenarioOptions::ForProfile(TrajectoryProfile::kAgile, 43);
  options.duration_s = 8.0;
  options.metric = false;
  options.time_offset_s = 0.03;
  options.camera.rate_hz = 1000.0;
  options.radar.doppler_sigma_mps = 0.0;
  options.radar.range_sigma_m = 0.0;
  options.radar.azimuth_sigma_rad = 0.0;
  options.radar.elevation_sigma_rad = 0.0;
  const Scenario scenario = GenerateScenario(options);
  const double h = 1e-3;
  std::size_t checked = 0;
  for (std::size_t k = 0; k < scenario.radar_frames.size(); ++k) {
    const RadarFrame& frame = scenario.radar_frames[k];
    const Timestamp t = frame.stamp + scenario.truth.time_offset;
    const double t_s = ToSeconds(t - options.start);
    const auto j = static_cast<std::size_t>(std::lround(t_s / h));
    if (j < 1 || j + 1 >= scenario.camera_poses.size()) continue;
    const geometry::SE3<double> Tm = RadarFromCamera(scenario.camera_poses[j - 1], scenario.truth);
    const geometry::SE3<double> T0 = RadarFromCamera(scenario.camera_poses[j], scenario.truth);
    const geometry::SE3<double> Tp = RadarFromCamera(scenario.camera_poses[j + 1], scenario.truth);
    const double dt = ToSeconds(t - scenario.camera_poses[j].stamp);
    const Eigen::Vector3d v_w =
        (Tp.t - Tm.t) / (2.0 * h) + (Tp.t - 2.0 * T0.t + Tm.t) / (h * h) * dt;
    const Eigen::Vector3d omega_r = geometry::LogSO3<double>(Tm.R.transpose() * Tp.R) / (2.0 * h);
    const Eigen::Matrix3d R_wr = T0.R * geometry::ExpSO3<double>(omega_r * dt);
    const Eigen::Vector3d v_r = R_wr.transpose() * v_w;
    EXPECT_LT((v_r - scenario.radar_truth[k].v_r_mps).norm(), 1e-4) << "frame " << k;
    for (std::size_t i = 0; i < frame.points.size(); ++i) {
      if (scenario.radar_truth[k].labels[i] != PointLabel::kStatic) continue;
      const RadarPoint& p = frame.points[i];
      const Eigen::Vector3d u = Eigen::Vector3f(p.x_m, p.y_m, p.z_m).cast<double>().normalized();
      EXPECT_LT(std::abs(static_cast<double>(p.doppler_mps) + u.dot(v_r)), 1e-4)
          << "frame " << k << " point " << i;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000u);
}

TEST(ScenarioTest, TruthMountingKinds) {
  ScenarioOptions options = ScenarioOptions::ForProfile(TrajectoryProfile::kHandheld, 44);
  options.duration_s = 1.0;
  options.mounting.kind = MountingKind::kNominal;
  const Scenario nominal = GenerateScenario(options);
  EXPECT_EQ(nominal.truth.T_cr.R, NominalMounting().R);
  // Nominal: the radar boresight is the optical axis.
  EXPECT_LT((nominal.truth.T_cr.R * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitZ()).norm(),
            1e-15);

  options.mounting.kind = MountingKind::kBackward;
  const Scenario backward = GenerateScenario(options);
  EXPECT_LT((backward.truth.T_cr.R * Eigen::Vector3d::UnitY()).z(), -0.99);

  options.mounting.kind = MountingKind::kGiven;
  options.mounting.given_T_cr.R = geometry::ExpSO3<double>(Eigen::Vector3d(0.1, -0.2, 0.3));
  options.mounting.given_T_cr.t = Eigen::Vector3d(0.3, -0.1, 0.05);
  const Scenario given = GenerateScenario(options);
  EXPECT_EQ(given.truth.T_cr.R, options.mounting.given_T_cr.R);
  EXPECT_EQ(given.truth.T_cr.t, options.mounting.given_T_cr.t);

  options.mounting.kind = MountingKind::kPerturbed;
  const Scenario perturbed = GenerateScenario(options);
  const double angle =
      geometry::AngularDistanceDeg<double>(perturbed.truth.T_cr.R, NominalMounting().R);
  EXPECT_GT(angle, 0.0);
  EXPECT_LE(angle, 5.0 + 1e-9);
}

TEST(ScenarioTest, OptionsValidation) {
  std::string error;
  for (const TrajectoryProfile p :
       {TrajectoryProfile::kHandheld, TrajectoryProfile::kAgile, TrajectoryProfile::kVehicle}) {
    EXPECT_TRUE(ScenarioOptions::ForProfile(p, 1).IsValid(&error)) << error;
  }
  ScenarioOptions options;
  options.duration_s = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("duration_s"), std::string::npos);
  options = ScenarioOptions();
  options.metric = false;
  options.scale = -1.0;
  EXPECT_FALSE(options.IsValid(&error));
  options = ScenarioOptions();
  options.radar.outlier_fraction = 2.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("radar.outlier_fraction"), std::string::npos);
  options = ScenarioOptions();
  options.mounting.kind = MountingKind::kGiven;
  options.mounting.given_T_cr.R = 2.0 * Eigen::Matrix3d::Identity();
  EXPECT_FALSE(options.IsValid(&error));
}

/// CPU time of the calling thread [s]: unlike wall time it does not grow when other processes load
/// the machine.
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Keeps generation cheap enough to run inside other modules' tests. The budget is for an optimised,
// uninstrumented build; sanitizers slow code several-fold.
TEST(ScenarioTest, SixtySecondsGenerateWellUnderASecond) {
  for (const bool pnp : {false, true}) {
    ScenarioOptions options = ScenarioOptions::ForProfile(TrajectoryProfile::kHandheld, 45);
    if (pnp) options.camera.source = CameraPoseSource::kCheckerboardPnp;
    const double begin = ThreadCpuSeconds();
    const Scenario scenario = GenerateScenario(options);
    const double seconds = ThreadCpuSeconds() - begin;
    RecordProperty(pnp ? "pnp_seconds" : "truth_seconds", std::to_string(seconds));
    EXPECT_EQ(scenario.radar_frames.size(), 1200u);
#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__)
    EXPECT_LT(seconds, pnp ? 1.0 : 0.5);
#endif
  }
}

}  // namespace
}  // namespace radcal::sim
