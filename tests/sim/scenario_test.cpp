#include "radcal/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/so3.hpp"

namespace radcal::sim {
namespace {

bool SamePoses(const std::vector<StampedPose>& a, const std::vector<StampedPose>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].stamp != b[i].stamp || a[i].q_world_body.coeffs() != b[i].q_world_body.coeffs() ||
        a[i].p_world_body != b[i].p_world_body || a[i].covariance != b[i].covariance) {
      return false;
    }
  }
  return true;
}

bool SameTruth(const RadarFrameTruth& a, const RadarFrameTruth& b) {
  return a.t_camera_clock == b.t_camera_clock && a.v_r_mps == b.v_r_mps &&
         a.omega_r_radps == b.omega_r_radps && a.labels == b.labels;
}

bool SameScene(const Scene& a, const Scene& b) {
  if (a.scatterers.size() != b.scatterers.size() || a.bounds_s.min() != b.bounds_s.min() ||
      a.bounds_s.max() != b.bounds_s.max()) {
    return false;
  }
  for (std::size_t i = 0; i < a.scatterers.size(); ++i) {
    if (a.scatterers[i].p_s_m != b.scatterers[i].p_s_m ||
        a.scatterers[i].rcs_dbsm != b.scatterers[i].rcs_dbsm) {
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

// The generator cut into stretches that fit neither frame period (0.37 s against 50 ms and 33 ms)
// gives the whole scenario bit for bit, every frame in the stretch its measurement instant falls
// in, and nothing after the end.
TEST_P(ScenarioProfileTest, ChunksConcatenateToTheWholeScenario) {
  ScenarioOptions options = ScenarioOptions::ForProfile(GetParam(), 46);
  options.duration_s = 5.3;
  options.metric = false;
  options.radar.stamp_jitter_sigma_s = 0.0005;
  options.camera.rotation_sigma_rad = 0.002;
  options.camera.translation_sigma_m = 0.005;
  if (GetParam() == TrajectoryProfile::kHandheld) {
    options.camera.source = CameraPoseSource::kCheckerboardPnp;
  }
  const Scenario whole = GenerateScenario(options);

  ScenarioGenerator generator(options);
  EXPECT_EQ(generator.truth().T_cr.R, whole.truth.T_cr.R);
  EXPECT_EQ(generator.truth().T_ws.R, whole.truth.T_ws.R);
  EXPECT_EQ(generator.truth().T_ws.t, whole.truth.T_ws.t);
  EXPECT_TRUE(SameScene(generator.scene(), whole.scene));
  std::vector<RadarFrame> frames;
  std::vector<RadarFrameTruth> truths;
  std::vector<StampedPose> poses;
  std::size_t without_pose = 0;
  std::size_t chunks = 0;
  while (!generator.done()) {
    const double begin_s = generator.generated_until_s();
    const ScenarioChunk chunk = generator.GenerateUntil(begin_s + 0.37);
    ++chunks;
    EXPECT_EQ(chunk.begin_s, begin_s);
    EXPECT_EQ(chunk.end_s, std::min(begin_s + 0.37, options.duration_s));
    ASSERT_EQ(chunk.radar_frames.size(), chunk.radar_truth.size());
    const Timestamp begin = options.start + DurationFromSeconds(chunk.begin_s);
    const Timestamp end = options.start + DurationFromSeconds(chunk.end_s);
    // Instants in [begin_s, end_s) seconds, rounded to the nanosecond like the bounds.
    for (const RadarFrameTruth& truth : chunk.radar_truth) {
      EXPECT_GE(truth.t_camera_clock, begin);
      EXPECT_LE(truth.t_camera_clock, end);
    }
    for (const StampedPose& pose : chunk.camera_poses) {
      EXPECT_GE(pose.stamp, begin);
      EXPECT_LE(pose.stamp, end);
    }
    frames.insert(frames.end(), chunk.radar_frames.begin(), chunk.radar_frames.end());
    truths.insert(truths.end(), chunk.radar_truth.begin(), chunk.radar_truth.end());
    poses.insert(poses.end(), chunk.camera_poses.begin(), chunk.camera_poses.end());
    without_pose += chunk.camera_frames_without_pose;
  }
  EXPECT_EQ(chunks, 15u);
  EXPECT_EQ(generator.generated_until_s(), options.duration_s);
  EXPECT_EQ(frames, whole.radar_frames);
  ASSERT_EQ(truths.size(), whole.radar_truth.size());
  for (std::size_t k = 0; k < truths.size(); ++k) {
    EXPECT_TRUE(SameTruth(truths[k], whole.radar_truth[k])) << "frame " << k;
  }
  EXPECT_TRUE(SamePoses(poses, whole.camera_poses));
  EXPECT_EQ(without_pose, whole.camera_frames_without_pose);
  EXPECT_GT(whole.radar_frames.size(), 100u);
  EXPECT_GT(whole.camera_poses.size(), 100u);

  const ScenarioChunk after_end = generator.GenerateUntil(options.duration_s + 1.0);
  EXPECT_EQ(after_end.begin_s, options.duration_s);
  EXPECT_EQ(after_end.end_s, options.duration_s);
  EXPECT_TRUE(after_end.radar_frames.empty());
  EXPECT_TRUE(after_end.camera_poses.empty());
}

ScenarioOptions KnockOptions(TrajectoryProfile profile) {
  ScenarioOptions options = ScenarioOptions::ForProfile(profile, 47);
  options.duration_s = 6.0;
  options.radar.stamp_jitter_sigma_s = 0.0005;
  options.knock = MountingKnock{2.5, 10.0 * std::numbers::pi / 180.0, 0.05};
  return options;
}

// The knock draws from a stream of its own and the scene is built around the initial mounting's
// path, so up to the knock the scenario is the unknocked one bit for bit; the camera, which the
// knock does not move, is the same throughout.
TEST_P(ScenarioProfileTest, BeforeTheKnockEverythingIsTheUnknockedScenario) {
  const ScenarioOptions options = KnockOptions(GetParam());
  ScenarioOptions unknocked_options = options;
  unknocked_options.knock.reset();
  const Scenario knocked = GenerateScenario(options);
  const Scenario unknocked = GenerateScenario(unknocked_options);

  ASSERT_TRUE(knocked.truth.knock.has_value());
  EXPECT_FALSE(unknocked.truth.knock.has_value());
  const KnockedMounting& knock = *knocked.truth.knock;
  EXPECT_EQ(knock.t_camera_clock, options.start + std::chrono::milliseconds(2500));
  EXPECT_EQ(knocked.truth.T_cr.R, unknocked.truth.T_cr.R);
  EXPECT_EQ(knocked.truth.T_cr.t, unknocked.truth.T_cr.t);
  EXPECT_EQ(knocked.truth.time_offset, unknocked.truth.time_offset);
  EXPECT_EQ(knocked.truth.scale, unknocked.truth.scale);
  EXPECT_EQ(knocked.truth.T_ws.R, unknocked.truth.T_ws.R);
  EXPECT_TRUE(SameScene(knocked.scene, unknocked.scene));
  EXPECT_TRUE(SamePoses(knocked.camera_poses, unknocked.camera_poses));

  // The knock is what was asked for: 10 deg about a unit axis, 5 cm along a unit direction.
  EXPECT_NEAR(knock.axis_c.norm(), 1.0, 1e-15);
  EXPECT_NEAR(knock.direction_c.norm(), 1.0, 1e-15);
  EXPECT_NEAR(geometry::AngularDistanceDeg<double>(knock.T_cr_after.R, knocked.truth.T_cr.R), 10.0,
              1e-9);
  EXPECT_LT((geometry::LogSO3<double>(knock.T_cr_after.R * knocked.truth.T_cr.R.transpose()) -
             10.0 * std::numbers::pi / 180.0 * knock.axis_c)
                .norm(),
            1e-12);
  EXPECT_NEAR((knock.T_cr_after.t - knocked.truth.T_cr.t).norm(), 0.05, 1e-15);
  EXPECT_EQ(knocked.rig.T_cr_at(knock.t_camera_clock - Duration(1)).R, knocked.truth.T_cr.R);
  EXPECT_EQ(knocked.rig.T_cr_at(knock.t_camera_clock).R, knock.T_cr_after.R);

  ASSERT_EQ(knocked.radar_frames.size(), unknocked.radar_frames.size());
  std::size_t before = 0;
  std::size_t changed_after = 0;
  for (std::size_t k = 0; k < knocked.radar_frames.size(); ++k) {
    const bool same = knocked.radar_frames[k] == unknocked.radar_frames[k] &&
                      SameTruth(knocked.radar_truth[k], unknocked.radar_truth[k]);
    // The frame clock is the same whatever the mounting.
    EXPECT_EQ(knocked.radar_truth[k].t_camera_clock, unknocked.radar_truth[k].t_camera_clock);
    if (knocked.radar_truth[k].t_camera_clock < knock.t_camera_clock) {
      EXPECT_TRUE(same) << "frame " << k;
      ++before;
    } else {
      EXPECT_NE(knocked.radar_truth[k].v_r_mps, unknocked.radar_truth[k].v_r_mps) << "frame " << k;
      changed_after += same ? 0 : 1;
    }
  }
  EXPECT_EQ(before, 50u);  // 2.5 s at 20 Hz
  EXPECT_EQ(changed_after, knocked.radar_frames.size() - before);
}

// Noise-free radar: every static detection after the knock is a scene scatterer seen from the
// radar at T_sc T_cr_after, with the Doppler of that radar's velocity, and not one seen through the
// initial mounting (10 deg and 5 cm put it metres off a scatterer); before the knock the reverse.
// A float32 point 40 m away is exact to ~5e-6 m, so 1e-3 m separates a hit from a miss.
TEST_P(ScenarioProfileTest, AfterTheKnockStaticDetectionsSeeTheKnockedMounting) {
  ScenarioOptions options = KnockOptions(GetParam());
  options.radar.stamp_jitter_sigma_s = 0.0;
  options.radar.range_sigma_m = 0.0;
  options.radar.azimuth_sigma_rad = 0.0;
  options.radar.elevation_sigma_rad = 0.0;
  options.radar.doppler_sigma_mps = 0.0;
  const Scenario scenario = GenerateScenario(options);
  const KnockedMounting& knock = *scenario.truth.knock;
  auto nearest_scatterer_m = [&](const Eigen::Vector3d& p_s) {
    double best = std::numeric_limits<double>::infinity();
    for (const Scatterer& s : scenario.scene.scatterers)
      best = std::min(best, (s.p_s_m - p_s).norm());
    return best;
  };
  std::size_t hits_after = 0;
  std::size_t hits_before = 0;
  std::size_t misses_with_the_other_mounting = 0;
  std::size_t checked = 0;
  for (std::size_t k = 0; k < scenario.radar_frames.size(); k += 3) {
    const RadarFrame& frame = scenario.radar_frames[k];
    const RadarFrameTruth& truth = scenario.radar_truth[k];
    const bool after = truth.t_camera_clock >= knock.t_camera_clock;
    const geometry::SE3<double>& T_cr = after ? knock.T_cr_after : scenario.truth.T_cr;
    const geometry::SE3<double>& T_cr_other = after ? scenario.truth.T_cr : knock.T_cr_after;
    // The radar's velocity rebuilt from the camera's state through the mounting in force.
    const KinematicState camera = scenario.rig.CameraState(truth.t_camera_clock);
    const KinematicState radar = AttachedFrameState(camera, T_cr);
    EXPECT_LT((radar.VelocityInBody() - truth.v_r_mps).norm(), 1e-12) << "frame " << k;
    EXPECT_GT((AttachedFrameState(camera, T_cr_other).VelocityInBody() - truth.v_r_mps).norm(),
              1e-3)
        << "frame " << k;
    for (std::size_t i = 0; i < frame.points.size(); ++i) {
      if (truth.labels[i] != PointLabel::kStatic) continue;
      const RadarPoint& point = frame.points[i];
      const Eigen::Vector3d p_r = Eigen::Vector3f(point.x_m, point.y_m, point.z_m).cast<double>();
      EXPECT_NEAR(point.doppler_mps, -p_r.normalized().dot(truth.v_r_mps), 1e-5);
      const bool hit = nearest_scatterer_m(radar.T_sx * p_r) < 1e-3;
      (after ? hits_after : hits_before) += hit ? 1 : 0;
      const geometry::SE3<double> T_sr_other = camera.T_sx * T_cr_other;
      misses_with_the_other_mounting += nearest_scatterer_m(T_sr_other * p_r) > 1e-2 ? 1 : 0;
      ++checked;
    }
  }
  EXPECT_GT(checked, 500u);
  EXPECT_EQ(hits_before + hits_after, checked);
  EXPECT_GT(hits_after, checked / 3);
  EXPECT_GT(misses_with_the_other_mounting, checked * 95 / 100);
}

// A knock of 0 deg and 0 m is the identity: the whole scenario is the unknocked one, so nothing
// but the mounting depends on the knock's draws.
TEST(ScenarioTest, ANullKnockChangesNothing) {
  ScenarioOptions options = KnockOptions(TrajectoryProfile::kAgile);
  options.knock->rotation_rad = 0.0;
  options.knock->translation_m = 0.0;
  ScenarioOptions unknocked_options = options;
  unknocked_options.knock.reset();
  const Scenario knocked = GenerateScenario(options);
  const Scenario unknocked = GenerateScenario(unknocked_options);
  EXPECT_EQ(knocked.truth.knock->T_cr_after.R, unknocked.truth.T_cr.R);
  EXPECT_EQ(knocked.truth.knock->T_cr_after.t, unknocked.truth.T_cr.t);
  EXPECT_EQ(knocked.radar_frames, unknocked.radar_frames);
  ASSERT_EQ(knocked.radar_truth.size(), unknocked.radar_truth.size());
  for (std::size_t k = 0; k < knocked.radar_truth.size(); ++k) {
    EXPECT_TRUE(SameTruth(knocked.radar_truth[k], unknocked.radar_truth[k])) << "frame " << k;
  }
}

TEST(ScenarioTest, KnockValidation) {
  std::string error;
  ScenarioOptions options;
  options.duration_s = 10.0;
  options.knock = MountingKnock{9.5, 0.1, 0.02};
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.knock->at_s = 10.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("knock.at_s must lie inside the duration"), std::string::npos) << error;
  for (const double at_s : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    options.knock->at_s = at_s;
    EXPECT_FALSE(options.IsValid(&error)) << at_s;
    EXPECT_NE(error.find("knock.at_s must be finite and > 0"), std::string::npos) << error;
  }
  options.knock->at_s = 5.0;
  for (const double rotation_rad : {-0.01, 3.2}) {
    options.knock->rotation_rad = rotation_rad;
    EXPECT_FALSE(options.IsValid(&error)) << rotation_rad;
    EXPECT_NE(error.find("knock.rotation_rad must be in [0, pi]"), std::string::npos) << error;
  }
  options.knock->rotation_rad = 0.0;
  for (const double translation_m : {-0.01, 1.5, std::numeric_limits<double>::infinity()}) {
    options.knock->translation_m = translation_m;
    EXPECT_FALSE(options.IsValid(&error)) << translation_m;
    EXPECT_NE(error.find("knock.translation_m must be in [0, 1]"), std::string::npos) << error;
  }
  options.knock->translation_m = 0.0;
  EXPECT_TRUE(options.IsValid(&error)) << error;
}

// An hour of hand-held or agile motion: the room built around it is the room of its first five
// minutes to a few centimetres (the motion oscillates about its rest pose and does not drift), and
// every minute of it still rotates about three axes and translates along three directions (the
// smallest eigenvalue of the per-minute second moment of omega_r and v_r stays well above zero).
// The radar and camera rates are set to almost nothing: only the trajectory and the scene are
// under test. The vehicle's figure-eight is periodic (trajectory_test.cpp), so its lot cannot grow.
TEST(ScenarioTest, AnHourOfMotionStaysInItsRoomAndKeepsExcitingEveryAxis) {
  for (const TrajectoryProfile profile :
       {TrajectoryProfile::kHandheld, TrajectoryProfile::kAgile}) {
    ScenarioOptions options = ScenarioOptions::ForProfile(profile, 48);
    options.radar.rate_hz = 0.01;
    options.camera.rate_hz = 0.01;
    options.duration_s = 3600.0;
    const ScenarioGenerator hour(options);
    options.duration_s = 300.0;
    const ScenarioGenerator five_minutes(options);
    const Eigen::AlignedBox3d& room = hour.scene().bounds_s;
    const Eigen::AlignedBox3d& room_300s = five_minutes.scene().bounds_s;
    EXPECT_LT((room.sizes() - room_300s.sizes()).cwiseAbs().maxCoeff(), 0.1) << ToString(profile);
    double weakest_rotation_radps = std::numeric_limits<double>::infinity();
    double weakest_translation_mps = std::numeric_limits<double>::infinity();
    for (int minute = 0; minute < 60; ++minute) {
      Eigen::Matrix3d omega_moment = Eigen::Matrix3d::Zero();
      Eigen::Matrix3d v_moment = Eigen::Matrix3d::Zero();
      for (int i = 0; i < 600; ++i) {
        const double t_s = 60.0 * minute + 0.1 * i;
        const KinematicState radar =
            hour.rig().RadarState(options.start + DurationFromSeconds(t_s));
        ASSERT_TRUE(room.contains(radar.T_sx.t)) << ToString(profile) << " t = " << t_s;
        omega_moment += radar.omega_x_radps * radar.omega_x_radps.transpose() / 600.0;
        v_moment += radar.VelocityInBody() * radar.VelocityInBody().transpose() / 600.0;
      }
      weakest_rotation_radps = std::min(
          weakest_rotation_radps,
          std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(omega_moment).eigenvalues()[0]));
      weakest_translation_mps = std::min(
          weakest_translation_mps,
          std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(v_moment).eigenvalues()[0]));
    }
    RecordProperty(std::string(ToString(profile)) + "_weakest_rotation_radps",
                   std::to_string(weakest_rotation_radps));
    EXPECT_GT(weakest_rotation_radps, 0.02) << ToString(profile);
    EXPECT_GT(weakest_translation_mps, 0.05) << ToString(profile);
  }
}

}  // namespace
}  // namespace radcal::sim
