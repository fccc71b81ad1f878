#include "radcal/vo/two_view_initializer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>

#include "vo_test_support.hpp"

namespace radcal::vo {
namespace {

using testing::AngleBetweenRad;
using testing::CameraAt;
using testing::Normalised;
using testing::RotationErrorRad;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kFocalPx = 500.0;

struct TwoViewData {
  std::vector<Eigen::Vector2d> x_0, x_1;
  std::vector<Eigen::Vector3d> p_0;
  std::vector<bool> outlier;
};

// Camera 0 at the origin; camera 1 from T_10. Gaussian pixel noise and a fraction of gross
// outliers (the second view moved by 20-60 px).
TwoViewData MakeData(const geometry::SE3<double>& T_10, double noise_px, double outlier_fraction,
                     std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_px / kFocalPx);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  TwoViewData data;
  data.p_0 = testing::PointsAhead(200, 2.0, 2.0, 6.0, &rng);
  const geometry::SE3<double> T_00 = geometry::SE3<double>::Identity();
  for (const Eigen::Vector3d& p : data.p_0) {
    data.x_0.push_back(Normalised(T_00, p) + Eigen::Vector2d(noise(rng), noise(rng)));
    Eigen::Vector2d x_1 = Normalised(T_10, p) + Eigen::Vector2d(noise(rng), noise(rng));
    const bool outlier = unit(rng) < outlier_fraction;
    if (outlier) {
      const double angle = 2.0 * std::numbers::pi * unit(rng);
      x_1 +=
          (20.0 + 40.0 * unit(rng)) / kFocalPx * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    }
    data.x_1.push_back(x_1);
    data.outlier.push_back(outlier);
  }
  return data;
}

TwoViewOptions Options() {
  TwoViewOptions options;
  options.focal_px = kFocalPx;
  options.min_median_parallax_rad = 2.0 * kDeg;
  options.min_point_parallax_rad = 0.5 * kDeg;
  return options;
}

TEST(InitialiseTwoView, RecoversRelativePoseAndStructureUpToScale) {
  // 0.4 m sideways and forwards, 6 deg of rotation: 4-11 deg of parallax on points 2-6 m away.
  const geometry::SE3<double> T_10 = CameraAt({0.3, 0.05, 0.25}, {0.02, 0.1, -0.03});
  const TwoViewData data = MakeData(T_10, 0.3, 0.1, 11);
  TwoViewFailure failure = TwoViewFailure::kNone;
  const std::optional<TwoViewGeometry> result =
      InitialiseTwoView(data.x_0, data.x_1, Options(), &failure);
  ASSERT_TRUE(result.has_value()) << static_cast<int>(failure);
  // Bounds from 200 seeds of this set-up (0.3 px noise, 10 % outliers): the worst rotation error
  // was 0.18 deg and the worst translation direction 1.2 deg (a sideways baseline trades against
  // a rotation about the vertical), with at least 144 points kept.
  EXPECT_LT(RotationErrorRad(result->T_10.R, T_10.R), 0.3 * kDeg);
  EXPECT_LT(AngleBetweenRad(result->T_10.t, T_10.t), 2.0 * kDeg);
  EXPECT_NEAR(result->T_10.t.norm(), 1.0, 1e-12);
  EXPECT_GE(result->num_points, 120U);
  const double scale = T_10.t.norm();  // true length of the unit baseline
  std::size_t outliers_with_points = 0;
  std::vector<double> relative_errors;
  for (std::size_t i = 0; i < data.p_0.size(); ++i) {
    if (!result->p_0[i]) continue;
    if (data.outlier[i]) {
      ++outliers_with_points;
      continue;
    }
    relative_errors.push_back((scale * *result->p_0[i] - data.p_0[i]).norm() / data.p_0[i].z());
  }
  // Depth noise z sigma / (f b) is ~1 % at 6 m; a 1-2 deg error of the baseline direction bends
  // the structure by a few per cent more at the edges.
  std::sort(relative_errors.begin(), relative_errors.end());
  EXPECT_LT(relative_errors[relative_errors.size() / 2], 0.03);
  EXPECT_LT(relative_errors.back(), 0.15);
  EXPECT_EQ(outliers_with_points, 0U);
}

TEST(InitialiseTwoView, RejectsAPureRotation) {
  const geometry::SE3<double> T_10 = CameraAt(Eigen::Vector3d::Zero(), {0.03, 0.12, 0.02});
  const TwoViewData data = MakeData(T_10, 0.5, 0.0, 12);
  TwoViewFailure failure = TwoViewFailure::kNone;
  EXPECT_FALSE(InitialiseTwoView(data.x_0, data.x_1, Options(), &failure).has_value());
  EXPECT_TRUE(failure == TwoViewFailure::kLowParallax ||
              failure == TwoViewFailure::kEssentialFailed)
      << static_cast<int>(failure);
}

TEST(InitialiseTwoView, RejectsTooFewCorrespondences) {
  const geometry::SE3<double> T_10 = CameraAt({0.3, 0.0, 0.0}, Eigen::Vector3d::Zero());
  TwoViewData data = MakeData(T_10, 0.0, 0.0, 13);
  data.x_0.resize(20);
  data.x_1.resize(20);
  TwoViewFailure failure = TwoViewFailure::kNone;
  EXPECT_FALSE(InitialiseTwoView(data.x_0, data.x_1, Options(), &failure).has_value());
  EXPECT_EQ(failure, TwoViewFailure::kTooFewCorrespondences);
}

}  // namespace
}  // namespace radcal::vo
