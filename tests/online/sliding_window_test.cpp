// SlidingWindow: trimming to the last W seconds on one time base, bounded memory under a high
// input rate, refusals counted per reason and per source, a snapshot that is exactly the window,
// the ego-velocity estimated once on arrival, and spline pieces restarted at camera segments and
// gaps.
#include "radcal/online/sliding_window.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "radcal/radar/ego_velocity_estimator.hpp"
#include "window_test_support.hpp"

namespace radcal::online {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

const Timestamp kStart(1'700'000'000'000'000'000);

// A frame of `n` static points seen by a radar moving at v_r (doppler = -u . v_r), spread over
// the field of view so that its ego-velocity is well determined.
RadarFrame StaticFrame(Timestamp stamp, const Eigen::Vector3d& v_r, int n = 24) {
  RadarFrame frame;
  frame.stamp = stamp;
  for (int i = 0; i < n; ++i) {
    const double azimuth = -0.9 + 1.8 * i / (n - 1);
    const double elevation = 0.3 * std::sin(2.7 * i);
    const double range = 3.0 + 0.25 * i;
    const Eigen::Vector3d u(std::sin(azimuth) * std::cos(elevation),
                            std::cos(azimuth) * std::cos(elevation), std::sin(elevation));
    RadarPoint p;
    p.x_m = static_cast<float>(range * u.x());
    p.y_m = static_cast<float>(range * u.y());
    p.z_m = static_cast<float>(range * u.z());
    p.doppler_mps = static_cast<float>(-u.dot(v_r) + 0.01 * std::sin(7.3 * i));
    p.snr_db = 20.0f;
    frame.points.push_back(p);
  }
  return frame;
}

StampedPose PoseAt(Timestamp stamp, double x, std::uint32_t segment = 0) {
  StampedPose pose;
  pose.stamp = stamp;
  pose.p_world_body = Eigen::Vector3d(x, 0.1 * x, 0.0);
  pose.q_world_body = Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * x, Eigen::Vector3d::UnitY()));
  pose.segment = segment;
  return pose;
}

TEST(SlidingWindowTest, KeepsTheLastWSecondsOfBothSources) {
  SlidingWindowOptions options;
  options.length = seconds(10);
  SlidingWindow window(options);
  const Eigen::Vector3d v_r(0.3, 1.0, 0.0);
  for (int k = 0; k < 600; ++k) {  // 30 s at 20 Hz radar, 40 Hz camera
    const Timestamp t = kStart + milliseconds(50 * k);
    EXPECT_EQ(window.AddRadarFrame(StaticFrame(t, v_r)), Admission::kAccepted);
    EXPECT_EQ(window.AddCameraPose(PoseAt(t + milliseconds(10), 0.05 * k)), Admission::kAccepted);
    EXPECT_EQ(window.AddCameraPose(PoseAt(t + milliseconds(35), 0.05 * k + 0.025)),
              Admission::kAccepted);
    EXPECT_GE(window.begin(), window.end() - options.length);
  }
  const Timestamp end = kStart + milliseconds(50 * 599 + 35);
  EXPECT_EQ(window.end(), end);
  EXPECT_GE(window.radar_frames().front().frame.stamp, end - options.length);
  EXPECT_GE(window.camera_poses().front().stamp, end - options.length);
  EXPECT_EQ(window.radar_frames().size(), 200u);
  // The cut, end - W, falls on a pose at +35 ms: it stays (stamps >= the cut are kept).
  EXPECT_EQ(window.camera_poses().size(), 401u);
  EXPECT_EQ(window.camera_poses().front().stamp, end - options.length);
  EXPECT_EQ(window.counters().radar.trimmed, 400u);
  EXPECT_EQ(window.counters().camera.trimmed, 799u);
  EXPECT_EQ(window.CountInWindow(radar::EgoVelocityStatus::kOk), 200u);
  // One piece of spline, trimmed to the window but for its support.
  ASSERT_EQ(window.spline_pieces().size(), 1u);
  const OnlinePoseSpline& piece = window.spline_pieces().front();
  EXPECT_LE(piece.begin(), window.begin());
  EXPECT_GT(piece.begin() + options.spline.dt, window.begin());

  // Trim with the daemon's clock: nothing but what is newer than now - W stays.
  window.Trim(end + seconds(9));
  EXPECT_EQ(window.begin(), end - seconds(1));
  EXPECT_EQ(window.end(), end);
  EXPECT_EQ(window.radar_frames().size(), 20u);
  EXPECT_EQ(window.camera_poses().size(), 41u);
  window.Trim(end + seconds(11));
  EXPECT_TRUE(window.empty());
  EXPECT_TRUE(window.spline_pieces().empty());
  EXPECT_EQ(window.CountInWindow(radar::EgoVelocityStatus::kOk), 0u);
  const WindowSnapshot snapshot = window.Snapshot();
  EXPECT_TRUE(snapshot.radar_frames.empty());
  EXPECT_TRUE(snapshot.camera_poses.empty());
}

// 1 kHz radar frames of 200 points and 2 kHz poses: the caps hold, and what they drop is counted.
TEST(SlidingWindowTest, MemoryStaysBoundedUnderAHighInputRate) {
  SlidingWindowOptions options;
  options.max_radar_frames = 300;
  options.max_points_per_frame = 32;
  options.max_camera_poses = 500;
  options.max_spline_pieces = 4;
  SlidingWindow window(options);
  const Eigen::Vector3d v_r(0.0, 0.8, 0.1);
  std::size_t max_knots = 0;
  for (int k = 0; k < 5000; ++k) {
    const Timestamp t = kStart + std::chrono::microseconds(1000 * k);
    ASSERT_EQ(window.AddRadarFrame(StaticFrame(t, v_r, 200)), Admission::kAccepted);
    // A new camera segment every 1000 poses.
    for (int j = 0; j < 2; ++j) {
      const Timestamp tp = t + std::chrono::microseconds(500 * j);
      ASSERT_EQ(window.AddCameraPose(PoseAt(tp, 1e-3 * k, static_cast<std::uint32_t>(k / 500))),
                Admission::kAccepted);
    }
    EXPECT_LE(window.radar_frames().size(), options.max_radar_frames);
    EXPECT_LE(window.camera_poses().size(), options.max_camera_poses);
    EXPECT_LE(window.spline_pieces().size(), options.max_spline_pieces);
    std::size_t knots = 0;
    for (const OnlinePoseSpline& piece : window.spline_pieces()) knots += piece.num_knots();
    max_knots = std::max(max_knots, knots);
  }
  const SlidingWindowCounters& c = window.counters();
  EXPECT_EQ(window.radar_frames().size(), options.max_radar_frames);
  EXPECT_EQ(c.radar.accepted, 5000u);
  EXPECT_EQ(c.radar.dropped_by_cap, 5000u - options.max_radar_frames);
  EXPECT_EQ(c.radar.trimmed, 0u);
  EXPECT_EQ(c.radar_points_dropped_by_cap, 5000u * (200 - 32));
  for (const WindowRadarFrame& f : window.radar_frames()) {
    EXPECT_EQ(f.frame.points.size(), 32u);
    EXPECT_EQ(f.ego_velocity.inlier_mask.size(), 32u);
  }
  EXPECT_EQ(c.camera.dropped_by_cap, 10000u - options.max_camera_poses);
  EXPECT_EQ(c.spline_pieces_started, 10u);
  EXPECT_EQ(c.spline_pieces_dropped_by_cap, 6u);
  // The spline takes one pose per 5 ms (min_pose_spacing): the rest are skipped, not solved.
  EXPECT_GT(c.poses_skipped_by_spline, 8000u);
  // Each piece spans 0.5 s here: at most 10 segments + the order's 3 + the extrapolated ones.
  EXPECT_LE(max_knots, options.max_spline_pieces * 16);
}

TEST(SlidingWindowTest, RefusesAndCountsBadMeasurementsPerSource) {
  SlidingWindow window;
  const Eigen::Vector3d v_r(0.5, 1.0, 0.0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  ASSERT_EQ(window.AddRadarFrame(StaticFrame(kStart, v_r)), Admission::kAccepted);
  // Radar: a non-finite value anywhere in a point refuses the frame.
  RadarFrame bad = StaticFrame(kStart + milliseconds(50), v_r);
  bad.points[3].doppler_mps = nan;
  EXPECT_EQ(window.AddRadarFrame(bad), Admission::kNonFinite);
  bad = StaticFrame(kStart + milliseconds(50), v_r);
  bad.points[7].z_m = std::numeric_limits<float>::infinity();
  EXPECT_EQ(window.AddRadarFrame(bad), Admission::kNonFinite);
  // Radar: the same stamp again, and one going backwards.
  EXPECT_EQ(window.AddRadarFrame(StaticFrame(kStart, v_r)), Admission::kOutOfOrder);
  EXPECT_EQ(window.AddRadarFrame(StaticFrame(kStart - milliseconds(1), v_r)),
            Admission::kOutOfOrder);
  // Camera: order is per source, so a pose older than the last radar frame is fine.
  ASSERT_EQ(window.AddCameraPose(PoseAt(kStart - milliseconds(20), 0.0)), Admission::kAccepted);
  StampedPose pose = PoseAt(kStart, 0.01);
  pose.p_world_body.y() = std::nan("");
  EXPECT_EQ(window.AddCameraPose(pose), Admission::kNonFinite);
  pose = PoseAt(kStart, 0.01);
  pose.q_world_body.w() = std::nan("");
  EXPECT_EQ(window.AddCameraPose(pose), Admission::kNonFinite);
  pose = PoseAt(kStart, 0.01);
  pose.covariance = Eigen::Matrix<double, 6, 6>::Identity();
  (*pose.covariance)(2, 4) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(window.AddCameraPose(pose), Admission::kNonFinite);
  pose = PoseAt(kStart, 0.01);
  pose.q_world_body.coeffs() *= 1.01;
  EXPECT_EQ(window.AddCameraPose(pose), Admission::kNonUnitQuaternion);
  pose.q_world_body.coeffs().setZero();
  EXPECT_EQ(window.AddCameraPose(pose), Admission::kNonUnitQuaternion);
  EXPECT_EQ(window.AddCameraPose(PoseAt(kStart - milliseconds(20), 0.0)), Admission::kOutOfOrder);
  EXPECT_EQ(window.AddCameraPose(PoseAt(kStart - milliseconds(30), 0.0)), Admission::kOutOfOrder);
  // A quaternion off unit length by rounding is taken as given.
  pose = PoseAt(kStart, 0.01);
  pose.q_world_body.coeffs() *= 1.0 + 1e-5;
  EXPECT_EQ(window.AddCameraPose(pose), Admission::kAccepted);
  EXPECT_EQ(window.camera_poses().back().q_world_body.coeffs(), pose.q_world_body.coeffs());

  const SlidingWindowCounters& c = window.counters();
  EXPECT_EQ(c.radar.accepted, 1u);
  EXPECT_EQ(c.radar.refused_non_finite, 2u);
  EXPECT_EQ(c.radar.refused_out_of_order, 2u);
  EXPECT_EQ(c.radar.refused(), 4u);
  EXPECT_EQ(c.camera.accepted, 2u);
  EXPECT_EQ(c.camera.refused_non_finite, 3u);
  EXPECT_EQ(c.camera.refused_non_unit_quaternion, 2u);
  EXPECT_EQ(c.camera.refused_out_of_order, 2u);
  EXPECT_EQ(window.radar_frames().size(), 1u);
  EXPECT_EQ(window.camera_poses().size(), 2u);
  EXPECT_NE(c.Describe().find("2 non-unit quaternion"), std::string::npos) << c.Describe();
  EXPECT_STREQ(ToString(Admission::kNonUnitQuaternion), "non_unit_quaternion");
}

// Once the daemon's clock is known (Trim), a stamp far ahead of it is refused instead of making
// every later measurement of its source out of order.
TEST(SlidingWindowTest, RefusesStampsFarAheadOfTheClock) {
  SlidingWindow window;
  const Eigen::Vector3d v_r(0.5, 1.0, 0.0);
  const Timestamp far = kStart + std::chrono::hours(24 * 365);
  // No clock yet: taken.
  EXPECT_EQ(window.AddRadarFrame(StaticFrame(kStart, v_r)), Admission::kAccepted);
  window.Trim(kStart + milliseconds(10));
  EXPECT_EQ(window.AddRadarFrame(StaticFrame(far, v_r)), Admission::kAheadOfClock);
  EXPECT_EQ(window.AddCameraPose(PoseAt(far, 0.0)), Admission::kAheadOfClock);
  EXPECT_EQ(window.AddRadarFrame(StaticFrame(kStart + milliseconds(50), v_r)),
            Admission::kAccepted);
  EXPECT_EQ(window.AddCameraPose(PoseAt(kStart + milliseconds(20), 0.0)), Admission::kAccepted);
  // Within max_ahead_of_clock of the clock: taken.
  const Timestamp soon = kStart + milliseconds(10) + window.options().max_ahead_of_clock;
  EXPECT_EQ(window.AddRadarFrame(StaticFrame(soon, v_r)), Admission::kAccepted);
  EXPECT_EQ(window.counters().radar.refused_ahead_of_clock, 1u);
  EXPECT_EQ(window.counters().camera.refused_ahead_of_clock, 1u);
  EXPECT_EQ(window.radar_frames().size(), 3u);
  EXPECT_STREQ(ToString(Admission::kAheadOfClock), "ahead_of_clock");
}

// The snapshot is exactly the window's measurements, in order, as calib::Calibrate takes them,
// and stays what it was while the window goes on.
TEST(SlidingWindowTest, SnapshotIsTheWindow) {
  const sim::Scenario& scenario = testing::CachedScenario(sim::TrajectoryProfile::kHandheld, 1);
  SlidingWindowOptions options;
  options.length = seconds(15);
  SlidingWindow window(options);
  const std::size_t frames_fed = scenario.radar_frames.size() / 2;
  const std::vector<RadarFrame> frames(scenario.radar_frames.begin(),
                                       scenario.radar_frames.begin() + frames_fed);
  std::vector<StampedPose> poses;
  for (const StampedPose& p : scenario.camera_poses) {
    if (p.stamp <= frames.back().stamp) poses.push_back(p);
  }
  testing::Feed(frames, poses, &window);
  const WindowSnapshot snapshot = window.Snapshot();

  const Timestamp end = std::max(frames.back().stamp, poses.back().stamp);
  const Timestamp cut = end - options.length;
  std::vector<RadarFrame> expected_frames;
  for (const RadarFrame& f : frames) {
    if (f.stamp >= cut) expected_frames.push_back(f);
  }
  std::vector<StampedPose> expected_poses;
  for (const StampedPose& p : poses) {
    if (p.stamp >= cut) expected_poses.push_back(p);
  }
  EXPECT_EQ(snapshot.radar_frames, expected_frames);
  ASSERT_EQ(snapshot.camera_poses.size(), expected_poses.size());
  for (std::size_t i = 0; i < expected_poses.size(); ++i) {
    EXPECT_EQ(snapshot.camera_poses[i].stamp, expected_poses[i].stamp);
    EXPECT_EQ(snapshot.camera_poses[i].q_world_body.coeffs(),
              expected_poses[i].q_world_body.coeffs());
    EXPECT_EQ(snapshot.camera_poses[i].p_world_body, expected_poses[i].p_world_body);
    EXPECT_EQ(snapshot.camera_poses[i].segment, expected_poses[i].segment);
  }
  EXPECT_EQ(snapshot.end, end);
  EXPECT_EQ(snapshot.begin, std::min(expected_frames.front().stamp, expected_poses.front().stamp));

  // A copy: the window moves on, the snapshot does not.
  (void)window.AddRadarFrame(scenario.radar_frames[frames_fed]);
  window.Trim(end + seconds(5));
  EXPECT_EQ(snapshot.radar_frames, expected_frames);
  EXPECT_LT(window.radar_frames().size(), expected_frames.size());
}

// Each frame's ego-velocity is the estimator's on that frame, in arrival order (the unwrapping
// prior makes order matter), computed when it arrived and kept.
TEST(SlidingWindowTest, EstimatesEachFramesEgoVelocityOnArrival) {
  sim::ScenarioOptions scenario_options =
      sim::ScenarioOptions::ForProfile(sim::TrajectoryProfile::kHandheld, 4);
  scenario_options.duration_s = 5.0;
  const sim::Scenario scenario = sim::GenerateScenario(scenario_options);
  SlidingWindowOptions options;
  SlidingWindow window(options);
  radar::EgoVelocityEstimator estimator(options.ego_velocity);
  for (const RadarFrame& frame : scenario.radar_frames) {
    ASSERT_EQ(window.AddRadarFrame(frame), Admission::kAccepted);
    const radar::EgoVelocityResult expected = estimator.Estimate(frame);
    const radar::EgoVelocityResult& kept = window.radar_frames().back().ego_velocity;
    EXPECT_EQ(kept.status, expected.status);
    EXPECT_EQ(kept.v_r_mps, expected.v_r_mps);
    EXPECT_EQ(kept.covariance_v_r, expected.covariance_v_r);
    EXPECT_EQ(kept.inlier_mask, expected.inlier_mask);
  }
  std::size_t ok = 0;
  for (std::size_t i = 0; i < scenario.radar_frames.size(); ++i) {
    const radar::EgoVelocityResult& r = window.radar_frames()[i].ego_velocity;
    if (r.status != radar::EgoVelocityStatus::kOk) continue;
    ++ok;
    EXPECT_LT((r.v_r_mps - scenario.radar_truth[i].v_r_mps).norm(), 0.1);
  }
  EXPECT_EQ(window.CountInWindow(radar::EgoVelocityStatus::kOk), ok);
  EXPECT_GT(ok, scenario.radar_frames.size() * 9 / 10);
}

// A new camera segment (a new world and scale) and a gap longer than max_pose_gap each start a
// new spline piece; shorter gaps do not.
TEST(SlidingWindowTest, RestartsTheSplineAtSegmentsAndGaps) {
  SlidingWindowOptions options;
  SlidingWindow window(options);
  Timestamp t = kStart;
  double x = 0.0;
  auto add = [&](int count, std::uint32_t segment) {
    for (int i = 0; i < count; ++i) {
      ASSERT_EQ(window.AddCameraPose(PoseAt(t, x, segment)), Admission::kAccepted);
      t += milliseconds(33);
      x += 0.03;
    }
  };
  add(60, 0);
  t += options.max_pose_gap - milliseconds(33);  // a gap of exactly max_pose_gap: same piece
  add(60, 0);
  EXPECT_EQ(window.spline_pieces().size(), 1u);
  t += options.max_pose_gap;  // longer: a new piece
  add(60, 0);
  add(60, 1);  // a new segment without a gap
  ASSERT_EQ(window.spline_pieces().size(), 3u);
  EXPECT_EQ(window.counters().spline_pieces_started, 3u);
  EXPECT_EQ(window.spline_pieces()[0].poses_added(), 120u);
  EXPECT_EQ(window.spline_pieces()[1].segment(), 0u);
  EXPECT_EQ(window.spline_pieces()[2].segment(), 1u);
  for (const OnlinePoseSpline& piece : window.spline_pieces()) {
    EXPECT_TRUE(piece.HasCurve());
    EXPECT_LE(piece.first_stamp(), piece.last_stamp());
  }
  EXPECT_LT(window.spline_pieces()[0].last_stamp(), window.spline_pieces()[1].first_stamp());
  // The oldest piece leaves with its last pose.
  window.Trim(window.spline_pieces()[0].last_stamp() + options.length + Duration(1));
  EXPECT_EQ(window.spline_pieces().size(), 2u);
}

TEST(SlidingWindowTest, OptionsAreValidatedAndPrintable) {
  std::string error;
  EXPECT_TRUE(SlidingWindowOptions{}.IsValid(&error)) << error;
  SlidingWindowOptions options;
  options.max_camera_poses = 0;
  EXPECT_FALSE(options.IsValid(&error));
  options = {};
  options.spline.free_knots = 2;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("window.spline.free_knots"), std::string::npos) << error;
  options = {};
  options.ego_velocity.min_inlier_ratio = 2.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("window.ego_velocity."), std::string::npos) << error;
  options = {};
  options.length = Duration(0);
  EXPECT_FALSE(options.IsValid(&error));
  const std::string text = SlidingWindowOptions{}.Describe();
  EXPECT_NE(text.find("length_s = 60"), std::string::npos) << text;
  EXPECT_NE(text.find("ego_velocity.min_inliers = 15"), std::string::npos) << text;
}

}  // namespace
}  // namespace radcal::online
