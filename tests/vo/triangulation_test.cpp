#include "radcal/vo/triangulation.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "vo_test_support.hpp"

namespace radcal::vo {
namespace {

using testing::CameraAt;
using testing::Normalised;

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(TriangulatePoint, RecoversExactPointsFromExactRays) {
  std::mt19937 rng(3);
  const geometry::SE3<double> T_aw = CameraAt({0.1, -0.2, 0.0}, {0.02, -0.05, 0.01});
  const geometry::SE3<double> T_bw = CameraAt({0.6, 0.0, 0.1}, {-0.03, 0.08, 0.02});
  const TriangulationGate gate{0.5 * kDeg, 1e-6};
  for (const Eigen::Vector3d& p_w : testing::PointsAhead(100, 1.5, 2.0, 6.0, &rng)) {
    const std::optional<TriangulatedPoint> point =
        TriangulatePoint(T_aw, Normalised(T_aw, p_w), T_bw, Normalised(T_bw, p_w), gate);
    ASSERT_TRUE(point.has_value());
    // The DLT is exact for exact rays; what remains is round-off of a 4x4 SVD (~1e-15 relative
    // at depths of a few units, amplified by the ray angle's conditioning).
    EXPECT_LT((point->p_w - p_w).norm(), 1e-9);
    EXPECT_GT(point->parallax_rad, 0.5 * kDeg);
  }
}

TEST(TriangulatePoint, RejectsPointsBehindACamera) {
  const geometry::SE3<double> T_aw = CameraAt({0.0, 0.0, 0.0}, Eigen::Vector3d::Zero());
  const geometry::SE3<double> T_bw = CameraAt({1.0, 0.0, 0.0}, Eigen::Vector3d::Zero());
  // Rays that diverge forwards meet behind both cameras.
  const Eigen::Vector2d x_a(-0.1, 0.0);
  const Eigen::Vector2d x_b(0.1, 0.0);
  EXPECT_FALSE(TriangulatePoint(T_aw, x_a, T_bw, x_b, TriangulationGate{0.0, 1.0}).has_value());
}

TEST(TriangulatePoint, RejectsLowParallaxAndLargeReprojectionError) {
  const geometry::SE3<double> T_aw = CameraAt({0.0, 0.0, 0.0}, Eigen::Vector3d::Zero());
  const geometry::SE3<double> T_bw = CameraAt({0.05, 0.0, 0.0}, Eigen::Vector3d::Zero());
  const Eigen::Vector3d p_w(0.2, 0.1, 10.0);  // baseline 5 cm at 10 m: 0.29 deg of parallax
  const Eigen::Vector2d x_a = Normalised(T_aw, p_w);
  const Eigen::Vector2d x_b = Normalised(T_bw, p_w);
  EXPECT_TRUE(TriangulatePoint(T_aw, x_a, T_bw, x_b, TriangulationGate{0.2 * kDeg, 1e-6}));
  EXPECT_FALSE(TriangulatePoint(T_aw, x_a, T_bw, x_b, TriangulationGate{0.4 * kDeg, 1e-6}));
  // A vertical offset cannot be explained by a horizontal baseline: the error stays in the
  // reprojection, about half the offset in each view.
  const Eigen::Vector2d x_b_off = x_b + Eigen::Vector2d(0.0, 0.01);
  EXPECT_FALSE(TriangulatePoint(T_aw, x_a, T_bw, x_b_off, TriangulationGate{0.0, 0.002}));
  EXPECT_TRUE(TriangulatePoint(T_aw, x_a, T_bw, x_b_off, TriangulationGate{0.0, 0.006}));
}

TEST(ProjectNormalised, IsNulloptBehindTheCamera) {
  const geometry::SE3<double> T_cw = geometry::SE3<double>::Identity();
  EXPECT_FALSE(ProjectNormalised(T_cw, Eigen::Vector3d(0.0, 0.0, -1.0)).has_value());
  const std::optional<Eigen::Vector2d> x = ProjectNormalised(T_cw, Eigen::Vector3d(1.0, 2.0, 4.0));
  ASSERT_TRUE(x.has_value());
  EXPECT_DOUBLE_EQ(x->x(), 0.25);
  EXPECT_DOUBLE_EQ(x->y(), 0.5);
}

}  // namespace
}  // namespace radcal::vo
