#include "radcal/vo/pnp_pose.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>

#include "vo_test_support.hpp"

namespace radcal::vo {
namespace {

using testing::CameraAt;
using testing::Normalised;
using testing::RotationErrorRad;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kFocalPx = 500.0;

TEST(EstimatePosePnp, RecoversThePoseAndRejectsGrossOutliers) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.5 / kFocalPx);
  const std::vector<Eigen::Vector3d> p_w = testing::PointsAhead(150, 2.0, 2.0, 6.0, &rng);
  const geometry::SE3<double> T_cw = CameraAt({0.4, -0.1, 0.3}, {0.05, -0.1, 0.02});
  std::vector<Eigen::Vector2d> x_c;
  std::vector<bool> outlier;
  for (std::size_t i = 0; i < p_w.size(); ++i) {
    Eigen::Vector2d x = Normalised(T_cw, p_w[i]) + Eigen::Vector2d(noise(rng), noise(rng));
    outlier.push_back(i % 5 == 0);  // 20 % outliers, 15-25 px off
    if (outlier.back()) x += Eigen::Vector2d(15.0 + static_cast<double>(i % 10), -12.0) / kFocalPx;
    x_c.push_back(x);
  }
  PnpOptions options;
  options.focal_px = kFocalPx;
  const std::optional<PnpPose> pose = EstimatePosePnp(p_w, x_c, options);
  ASSERT_TRUE(pose.has_value());
  // 120 inliers with 0.5 px noise at 2-6 m over a ~60 deg field: position to ~1 cm, rotation to
  // a few hundredths of a degree.
  EXPECT_LT(RotationErrorRad(pose->T_cw.R, T_cw.R), 0.1 * kDeg);
  EXPECT_LT((pose->T_cw.Inverse().t - T_cw.Inverse().t).norm(), 0.02);
  for (const int i : pose->inliers) EXPECT_FALSE(outlier[static_cast<std::size_t>(i)]) << i;
  // Inliers lost are those whose noise exceeds the 2 px threshold: 4 sigma, i.e. almost none.
  EXPECT_GE(pose->inliers.size(), 115U);
  EXPECT_TRUE(std::is_sorted(pose->inliers.begin(), pose->inliers.end()));
  // RMS of a 2D residual with 0.5 px per axis after fitting 6 dof: ~0.5 sqrt(2) px.
  EXPECT_GT(pose->rms_px, 0.4);
  EXPECT_LT(pose->rms_px, 0.9);
}

TEST(EstimatePosePnp, FailsWithFewerThanFourPoints) {
  const std::vector<Eigen::Vector3d> p_w = {{0, 0, 2}, {1, 0, 3}, {0, 1, 4}};
  const std::vector<Eigen::Vector2d> x_c = {{0, 0}, {1.0 / 3.0, 0}, {0, 0.25}};
  EXPECT_FALSE(EstimatePosePnp(p_w, x_c, PnpOptions{}).has_value());
}

}  // namespace
}  // namespace radcal::vo
