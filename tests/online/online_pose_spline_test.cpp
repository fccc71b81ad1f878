// OnlinePoseSpline against the simulator's analytic camera motion and against the batch fit
// (FitPoseSpline) on the same poses; trimming leaves the rest of the curve bit-identical; the
// work per pose stays bounded whatever the pose rate and however long the stream.
#include "radcal/online/online_pose_spline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "radcal/calib/camera_velocity.hpp"
#include "radcal/spline/pose_spline_fit.hpp"
#include "window_test_support.hpp"

namespace radcal::online {
namespace {

using std::chrono::milliseconds;
using testing::CachedScenario;

OnlinePoseSpline FitOnline(const std::vector<StampedPose>& poses,
                           const OnlinePoseSplineOptions& options = {}) {
  OnlinePoseSpline spline(poses.front(), options);
  for (std::size_t i = 1; i < poses.size(); ++i) spline.AddPose(poses[i]);
  return spline;
}

struct Errors {
  double v = 0.0;      // RMS |s v_c - v_true| [m/s]
  double omega = 0.0;  // RMS |omega_c - omega_true| [rad/s]
};

// RMS differences between two velocity sources over [begin, end), every 7 ms (most instants
// fall between two 33 ms camera frames).
template <typename A, typename B>
Errors Compare(const A& a, const B& b, Timestamp begin, Timestamp end) {
  Errors e;
  int n = 0;
  for (Timestamp t = begin; t < end; t += milliseconds(7)) {
    const std::optional<calib::CameraVelocitySample> sa = a(t);
    const std::optional<calib::CameraVelocitySample> sb = b(t);
    EXPECT_TRUE(sa && sb);
    if (!sa || !sb) continue;
    e.v += (sa->v_c - sb->v_c).squaredNorm();
    e.omega += (sa->omega_c_radps - sb->omega_c_radps).squaredNorm();
    ++n;
  }
  e.v = std::sqrt(e.v / n);
  e.omega = std::sqrt(e.omega / n);
  return e;
}

struct Sources {
  const sim::Scenario& scenario;
  // Truth, batch fit, online fit, all as metric camera velocities.
  auto Truth() const {
    return [this](Timestamp t) -> std::optional<calib::CameraVelocitySample> {
      const sim::KinematicState state = scenario.rig.CameraState(t);
      calib::CameraVelocitySample s;
      s.v_c = state.VelocityInBody();
      s.omega_c_radps = state.omega_x_radps;
      return s;
    };
  }
  template <typename Curve>
  auto Metric(const Curve& curve) const {
    return [this, &curve](Timestamp t) -> std::optional<calib::CameraVelocitySample> {
      std::optional<calib::CameraVelocitySample> s = curve.Evaluate(t);
      if (s) s->v_c *= scenario.truth.scale;
      return s;
    };
  }
};

// The fixed-lag fit is as accurate as the batch fit on the same noisy poses: against the truth
// within 2 % of the batch fit's error, and the two curves within 5 % of that error of each other.
TEST(OnlinePoseSplineTest, MatchesTruthAndTheBatchFitOnHandheldMotion) {
  for (const auto& [profile, seed] : {std::pair(sim::TrajectoryProfile::kHandheld, 1),
                                      std::pair(sim::TrajectoryProfile::kAgile, 2)}) {
    const sim::Scenario& scenario = CachedScenario(profile, seed);
    const OnlinePoseSplineOptions options;
    const OnlinePoseSpline online = FitOnline(scenario.camera_poses, options);
    ASSERT_TRUE(online.HasCurve());
    const Result<calib::CameraVelocity> batch =
        calib::CameraVelocity::Fit(scenario.camera_poses, options.BatchEquivalent());
    ASSERT_TRUE(batch.ok()) << batch.error().ToString();
    EXPECT_EQ(online.begin(), batch->begin());

    const Sources sources{scenario};
    const Timestamp begin = online.begin() + milliseconds(500);
    const Timestamp end = online.end() - milliseconds(500);
    const Errors online_error = Compare(sources.Metric(online), sources.Truth(), begin, end);
    const Errors batch_error = Compare(sources.Metric(*batch), sources.Truth(), begin, end);
    const Errors between = Compare(sources.Metric(online), sources.Metric(*batch), begin, end);
    std::printf(
        "[%s] v error online %.4f batch %.4f between %.4f m/s; omega error online %.4f "
        "batch %.4f between %.4f rad/s\n",
        sim::ToString(profile), online_error.v, batch_error.v, between.v, online_error.omega,
        batch_error.omega, between.omega);
    EXPECT_LT(online_error.v, 1.02 * batch_error.v);
    EXPECT_LT(online_error.omega, 1.02 * batch_error.omega);
    EXPECT_LT(between.v, 0.05 * batch_error.v);
    EXPECT_LT(between.omega, 0.05 * batch_error.omega);
  }
}

// Noise-free poses: what is left is the approximation error of a cubic spline with 50 ms knots,
// well under 1 % of the RMS speed and rate, as for the batch fit (tests/calib).
TEST(OnlinePoseSplineTest, FollowsNoiseFreeMotion) {
  sim::ScenarioOptions options =
      sim::ScenarioOptions::ForProfile(sim::TrajectoryProfile::kHandheld, 3);
  options.duration_s = 20.0;
  const sim::Scenario scenario = sim::GenerateScenario(options);
  const OnlinePoseSpline online = FitOnline(scenario.camera_poses);
  const Sources sources{scenario};
  const Timestamp begin = online.begin() + milliseconds(500);
  const Timestamp end = online.end() - milliseconds(500);
  const Errors e = Compare(sources.Metric(online), sources.Truth(), begin, end);
  calib::CameraVelocitySample zero;
  const auto none = [&zero](Timestamp) -> std::optional<calib::CameraVelocitySample> {
    return zero;
  };
  const Errors size = Compare(sources.Truth(), none, begin, end);
  std::printf("noise-free: v %.5f of %.3f m/s, omega %.5f of %.3f rad/s\n", e.v, size.v, e.omega,
              size.omega);
  EXPECT_LT(e.v, 0.01 * size.v);
  EXPECT_LT(e.omega, 0.01 * size.omega);
}

// PopFront drops the control points before the cut and nothing else: every value on the rest of
// the domain is bit for bit what it was.
TEST(OnlinePoseSplineTest, TrimmingKeepsTheRestBitIdentical) {
  const sim::Scenario& scenario = CachedScenario(sim::TrajectoryProfile::kHandheld, 1);
  const std::vector<StampedPose> poses(scenario.camera_poses.begin(),
                                       scenario.camera_poses.begin() + 300);
  const OnlinePoseSpline full = FitOnline(poses);
  OnlinePoseSpline trimmed = full;
  const Timestamp cut = full.begin() + milliseconds(4321);
  trimmed.TrimBefore(cut);
  EXPECT_LT(trimmed.num_knots(), full.num_knots());
  EXPECT_LE(trimmed.begin(), cut);
  EXPECT_GT(trimmed.begin() + full.rotation().dt(), cut);
  EXPECT_EQ(trimmed.end(), full.end());
  EXPECT_FALSE(trimmed.Contains(trimmed.begin() - Duration(1)));
  int compared = 0;
  for (Timestamp t = trimmed.begin(); t < trimmed.end(); t += milliseconds(3)) {
    const std::optional<calib::CameraVelocitySample> a = full.Evaluate(t);
    const std::optional<calib::CameraVelocitySample> b = trimmed.Evaluate(t);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->v_c, b->v_c);
    EXPECT_EQ(a->omega_c_radps, b->omega_c_radps);
    EXPECT_EQ(a->dv_c_dt, b->dv_c_dt);
    EXPECT_EQ(full.rotation().Evaluate(t), trimmed.rotation().Evaluate(t));
    EXPECT_EQ(full.position().Value(t), trimmed.position().Value(t));
    ++compared;
  }
  EXPECT_GT(compared, 1000);
  // More poses after trimming extend the curve as they would have without it.
  OnlinePoseSpline full_next = full;
  for (std::size_t i = 300; i < 320; ++i) {
    full_next.AddPose(scenario.camera_poses[i]);
    trimmed.AddPose(scenario.camera_poses[i]);
  }
  for (Timestamp t = trimmed.begin(); t < trimmed.end(); t += milliseconds(11)) {
    EXPECT_EQ(full_next.Evaluate(t)->v_c, trimmed.Evaluate(t)->v_c);
  }
}

// Work per pose: the local problem holds the poses of at most free_knots + 3 segments, thinned to
// min_pose_spacing, and never grows with the stream; with trimming to 60 s the control points stay
// bounded too. A 1 kHz pose stream from the analytic motion checks the thinning.
TEST(OnlinePoseSplineTest, WorkPerPoseAndSizeStayBounded) {
  const sim::Scenario& scenario = CachedScenario(sim::TrajectoryProfile::kHandheld, 2);
  for (const auto& [rate_hz, duration_s] : {std::pair(30.0, 59.0), std::pair(1000.0, 12.0)}) {
    OnlinePoseSplineOptions options;
    const double dt_s = ToSeconds(options.dt);
    const Duration window = std::chrono::seconds(5);
    std::vector<StampedPose> poses;
    for (double t_s = 0.0; t_s < duration_s; t_s += 1.0 / rate_hz) {
      const Timestamp t = scenario.rig.start() + DurationFromSeconds(t_s);
      const sim::KinematicState state = scenario.rig.CameraState(t);
      StampedPose pose;
      pose.stamp = t;
      pose.q_world_body = Eigen::Quaterniond(state.T_sx.R);
      pose.p_world_body = state.T_sx.t;
      poses.push_back(pose);
    }
    OnlinePoseSpline spline(poses.front(), options);
    std::size_t max_poses = 0;
    std::size_t max_recent = 0;
    std::size_t max_free = 0;
    std::size_t max_knots = 0;
    for (std::size_t i = 1; i < poses.size(); ++i) {
      spline.AddPose(poses[i]);
      spline.TrimBefore(poses[i].stamp - window);
      max_poses = std::max(max_poses, spline.last_work().poses);
      max_recent = std::max(max_recent, spline.num_recent_poses());
      max_free = std::max(max_free, spline.last_work().free_knots);
      max_knots = std::max(max_knots, spline.num_knots());
    }
    const double poses_per_segment =
        std::min(rate_hz, 1.0 / ToSeconds(options.min_pose_spacing)) * dt_s;
    const double bound = (options.free_knots + 3) * poses_per_segment + 2;
    std::printf(
        "%.0f Hz: at most %zu poses in a solve (bound %.0f), %zu kept, %zu free, %zu "
        "knots; %zu of %zu poses used\n",
        rate_hz, max_poses, bound, max_recent, max_free, max_knots, spline.poses_used(),
        spline.poses_added());
    EXPECT_LE(static_cast<double>(max_poses), bound);
    EXPECT_LE(static_cast<double>(max_recent), bound);
    EXPECT_EQ(max_free, static_cast<std::size_t>(options.free_knots));
    EXPECT_LE(max_knots, static_cast<std::size_t>(ToSeconds(window) / dt_s) + 4 +
                             static_cast<std::size_t>(options.free_knots));
    EXPECT_GE(max_knots, static_cast<std::size_t>(ToSeconds(window) / dt_s));
  }
}

// Until the batch fit's minimum (4 poses over one segment) there is no curve, then there is.
TEST(OnlinePoseSplineTest, HasACurveOnceFourPosesSpanASegment) {
  StampedPose pose;
  pose.stamp = Timestamp(1'000'000'000);
  OnlinePoseSpline spline(pose, {});
  EXPECT_FALSE(spline.HasCurve());
  EXPECT_FALSE(spline.Evaluate(pose.stamp).has_value());
  for (int i = 1; i <= 3; ++i) {
    pose.stamp += milliseconds(10);
    pose.p_world_body.x() += 0.01;
    spline.AddPose(pose);
    EXPECT_FALSE(spline.HasCurve());
  }
  pose.stamp += milliseconds(30);
  pose.p_world_body.x() += 0.03;
  spline.AddPose(pose);
  ASSERT_TRUE(spline.HasCurve());
  const std::optional<calib::CameraVelocitySample> s =
      spline.Evaluate(Timestamp(1'000'000'000) + milliseconds(30));
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->v_c.x(), 1.0, 1e-3);  // 1 m/s along x, no rotation
  EXPECT_NEAR(s->omega_c_radps.norm(), 0.0, 1e-9);
}

TEST(OnlinePoseSplineTest, OptionsAreValidated) {
  std::string error;
  EXPECT_TRUE(OnlinePoseSplineOptions{}.IsValid(&error)) << error;
  OnlinePoseSplineOptions options;
  options.free_knots = 4;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("free_knots"), std::string::npos);
  options = {};
  options.min_pose_spacing = options.dt;
  EXPECT_FALSE(options.IsValid(&error));
  options = {};
  options.position_sigma_m = std::nan("");
  EXPECT_FALSE(options.IsValid(&error));
}

}  // namespace
}  // namespace radcal::online
