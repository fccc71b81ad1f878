#include "radcal/spline/pose_spline_fit.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "radcal/geometry/so3.hpp"
#include "spline_test_support.hpp"

namespace radcal::spline {
namespace {

using geometry::ExpSO3;
using geometry::LogSO3;
using testing::kDtNs;
using testing::kT0Ns;

template <typename OrderT>
class PoseSplineFitTest : public ::testing::Test {};
TYPED_TEST_SUITE(PoseSplineFitTest, testing::Orders);

constexpr std::int64_t kPosePeriodNs = 10'000'000;  // 100 Hz camera poses

// Poses sampled from a spline that lies on exactly the grid the fit will choose (t0 at the first
// pose, same dt, last pose inside the last segment): the fit must recover it, so the residuals
// are limited by the solver's convergence and by rounding only.
TYPED_TEST(PoseSplineFitTest, RecoversTheSplineThePosesWereSampledFrom) {
  constexpr int K = TypeParam::value;
  const int num_knots = 20;
  const auto truth_rotation = testing::RandomSo3Spline<K>(num_knots, 1);
  const auto truth_position = testing::RandomVectorSpline<3, K>(num_knots, 2);
  std::vector<StampedPose> poses;
  for (Timestamp t = truth_rotation.t0(); t < truth_rotation.end_time();
       t += Duration(kPosePeriodNs)) {
    StampedPose pose;
    pose.stamp = t;
    pose.q_world_body = Eigen::Quaterniond(truth_rotation.Evaluate(t));
    pose.p_world_body = truth_position.Value(t);
    poses.push_back(pose);
  }
  PoseSplineFitOptions options;
  options.dt = Duration(kDtNs);
  const auto fit = FitPoseSpline<K>(poses, options);
  ASSERT_TRUE(fit.ok()) << fit.error().ToString();
  EXPECT_EQ(fit->summary.num_knots, static_cast<std::size_t>(num_knots));
  EXPECT_EQ(fit->summary.num_poses, poses.size());
  EXPECT_EQ(fit->summary.num_regularized_segments, 0u);
  EXPECT_EQ(fit->rotation.t0(), truth_rotation.t0());
  EXPECT_LT(fit->summary.max_rotation_rad, 1e-9);
  EXPECT_LT(fit->summary.max_position_m, 1e-9);
  // Ten poses per segment determine every control point, so the control points themselves are
  // recovered, not just the curve at the samples.
  for (int i = 0; i < num_knots; ++i) {
    EXPECT_LT(LogSO3<double>(fit->rotation.knot(i).transpose() * truth_rotation.knot(i)).norm(),
              1e-8)
        << i;
    EXPECT_LT((fit->position.knot(i) - truth_position.knot(i)).norm(), 1e-8) << i;
  }
  // Between the samples as well.
  for (Timestamp t = truth_rotation.t0() + Duration(kPosePeriodNs / 2);
       t < truth_rotation.end_time(); t += Duration(kPosePeriodNs)) {
    EXPECT_LT(
        LogSO3<double>(fit->rotation.Evaluate(t).transpose() * truth_rotation.Evaluate(t)).norm(),
        1e-8);
    EXPECT_LT((fit->position.Value(t) - truth_position.Value(t)).norm(), 1e-8);
  }
}

// A smooth trajectory that is not a spline: orientation Exp(w(t)) with w(t) sinusoids of 0.5 Hz
// and 0.3 Hz, and a position of the same form. A least-squares spline of order K approximates a
// smooth f to O(dt^K |f^(K)|): for K = 4, dt = 50 ms and |f''''| <= 1 * pi^4 ~ 97 that is
// dt^4 |f''''| ~ 6e-4 times a small constant (5/384 for cubic interpolation), so residuals must
// stay below 1e-5. The bound used is dt^K max|f^(K)| / 48, which holds for both orders tested.
TYPED_TEST(PoseSplineFitTest, ReproducesSmoothTrajectoryToApproximationOrder) {
  constexpr int K = TypeParam::value;
  constexpr double kPi = 3.14159265358979323846;
  const double w1 = 2.0 * kPi * 0.5;
  const double w2 = 2.0 * kPi * 0.3;
  auto rotation_vector = [&](double t) {
    return Eigen::Vector3d(0.6 * std::sin(w1 * t), 0.4 * std::cos(w2 * t), 0.5 * std::sin(w2 * t));
  };
  auto position_at = [&](double t) {
    return Eigen::Vector3d(std::sin(w1 * t), 0.5 * std::cos(w2 * t), 0.2 * t);
  };
  std::vector<StampedPose> poses;
  for (int i = 0; i <= 400; ++i) {  // 4 s at 100 Hz
    const double t = i * 0.01;
    StampedPose pose;
    pose.stamp = Timestamp(kT0Ns + i * kPosePeriodNs);
    pose.q_world_body = Eigen::Quaterniond(ExpSO3<double>(rotation_vector(t)));
    pose.p_world_body = position_at(t);
    poses.push_back(pose);
  }
  PoseSplineFitOptions options;
  options.dt = std::chrono::milliseconds(50);
  const auto fit = FitPoseSpline<K>(poses, options);
  ASSERT_TRUE(fit.ok()) << fit.error().ToString();
  const double dt = 0.05;
  // max |f^(K)| of the sinusoids: amplitude * w1^K (w1 is the larger frequency).
  const double bound = std::pow(dt, K) * std::pow(w1, K) / 48.0;
  EXPECT_LT(fit->summary.max_position_m, bound);
  EXPECT_LT(fit->summary.max_rotation_rad, bound);
  EXPECT_LE(fit->summary.rms_position_m, fit->summary.max_position_m);
  EXPECT_GT(fit->summary.rms_position_m, 0.0);  // it is an approximation, not a copy
}

// A gap of five segments without poses gets the acceleration prior and stays well defined.
TYPED_TEST(PoseSplineFitTest, BridgesAGapWithTheAccelerationPrior) {
  constexpr int K = TypeParam::value;
  std::vector<StampedPose> poses;
  for (int i = 0; i <= 300; ++i) {
    if (i > 100 && i < 150) continue;  // 0.5 s without poses
    const double t = i * 0.01;
    StampedPose pose;
    pose.stamp = Timestamp(kT0Ns + i * kPosePeriodNs);
    pose.q_world_body = Eigen::Quaterniond(ExpSO3<double>(Eigen::Vector3d(0.2 * t, 0.1, -0.3 * t)));
    pose.p_world_body = Eigen::Vector3d(t, 2.0 * t, -t);
    poses.push_back(pose);
  }
  PoseSplineFitOptions options;
  options.dt = Duration(kDtNs);
  const auto fit = FitPoseSpline<K>(poses, options);
  ASSERT_TRUE(fit.ok()) << fit.error().ToString();
  EXPECT_GE(fit->summary.num_regularized_segments, 4u);
  // Constant angular and linear velocity has zero acceleration, so the prior does not fight the
  // data: the fit is exact (up to the solver) on both sides of the gap and inside it.
  EXPECT_LT(fit->summary.max_rotation_rad, 1e-7);
  EXPECT_LT(fit->summary.max_position_m, 1e-7);
  const Timestamp in_gap(kT0Ns + 125 * kPosePeriodNs);
  EXPECT_LT((fit->position.Value(in_gap) - Eigen::Vector3d(1.25, 2.5, -1.25)).norm(), 1e-6);
}

Error FitError(const std::vector<StampedPose>& poses, const PoseSplineFitOptions& options) {
  const auto fit = FitPoseSpline<4>(poses, options);
  EXPECT_FALSE(fit.ok());
  return fit.ok() ? Error{ErrorCode::kInvalidArgument, ""} : fit.error();
}

std::vector<StampedPose> StraightLine(int count, std::int64_t period_ns) {
  std::vector<StampedPose> poses(count);
  for (int i = 0; i < count; ++i) {
    poses[i].stamp = Timestamp(kT0Ns + i * period_ns);
    poses[i].p_world_body = Eigen::Vector3d(0.1 * i, 0.0, 0.0);
  }
  return poses;
}

TEST(PoseSplineFit, FailsClearlyOnUnusableInput) {
  PoseSplineFitOptions options;
  options.dt = Duration(kDtNs);

  const Error too_few = FitError(StraightLine(3, kDtNs), options);
  EXPECT_EQ(too_few.code, ErrorCode::kInvalidArgument);
  EXPECT_NE(too_few.message.find("3 poses"), std::string::npos) << too_few.message;

  const Error too_short = FitError(StraightLine(10, kDtNs / 20), options);  // 45 ms < 100 ms
  EXPECT_EQ(too_short.code, ErrorCode::kInvalidArgument);
  EXPECT_NE(too_short.message.find("shorter than one segment"), std::string::npos)
      << too_short.message;

  std::vector<StampedPose> unordered = StraightLine(20, kDtNs);
  unordered[7].stamp = unordered[6].stamp;
  const Error not_increasing = FitError(unordered, options);
  EXPECT_EQ(not_increasing.code, ErrorCode::kInvalidArgument);
  EXPECT_NE(not_increasing.message.find("pose 7"), std::string::npos) << not_increasing.message;

  PoseSplineFitOptions bad = options;
  bad.position_sigma_m = 0.0;
  const Error bad_option = FitError(StraightLine(20, kDtNs), bad);
  EXPECT_EQ(bad_option.code, ErrorCode::kInvalidArgument);
  EXPECT_NE(bad_option.message.find("position_sigma_m"), std::string::npos) << bad_option.message;
  std::string message;
  EXPECT_FALSE(bad.IsValid(&message));
  EXPECT_TRUE(options.IsValid(&message));
}

}  // namespace
}  // namespace radcal::spline
