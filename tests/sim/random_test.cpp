#include "radcal/sim/random.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <vector>

namespace radcal::sim {
namespace {

TEST(RandomTest, SameSeedSameStreamDifferentSeedDifferent) {
  Random a(42);
  Random b(42);
  Random c(43);
  bool any_difference = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.Gaussian(1.0);
    EXPECT_EQ(x, b.Gaussian(1.0));
    any_difference = any_difference || x != c.Gaussian(1.0);
  }
  EXPECT_TRUE(any_difference);
}

TEST(RandomTest, ForkDoesNotAdvanceAndGivesDistinctStreams) {
  Random root(7);
  Random f1 = root.Fork(1);
  Random f1_again = root.Fork(1);
  Random f2 = root.Fork(2);
  EXPECT_EQ(f1.Uniform01(), f1_again.Uniform01());
  EXPECT_NE(root.Fork(1).Uniform01(), f2.Uniform01());
  Random fresh(7);
  EXPECT_EQ(root.Uniform01(), fresh.Uniform01());
}

// Moments of 200000 draws: the standard error of the mean is sigma / sqrt(N) = 0.0022 sigma and of
// the variance sqrt(2 / N) = 0.0032; the bounds are about five standard errors.
TEST(RandomTest, GaussianAndUniformMoments) {
  Random rng(3);
  const int n = 200000;
  double sum = 0.0;
  double sum_sq = 0.0;
  double u_sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double g = rng.Gaussian(2.0);
    sum += g;
    sum_sq += g * g;
    const double u = rng.Uniform(-1.0, 3.0);
    ASSERT_GE(u, -1.0);
    ASSERT_LT(u, 3.0);
    u_sum += u;
  }
  EXPECT_NEAR(sum / n, 0.0, 5.0 * 2.0 / std::sqrt(n));
  EXPECT_NEAR(sum_sq / n / 4.0, 1.0, 5.0 * std::sqrt(2.0 / n));
  // Uniform(-1, 3): mean 1, standard deviation 4 / sqrt(12).
  EXPECT_NEAR(u_sum / n, 1.0, 5.0 * 4.0 / std::sqrt(12.0 * n));
}

TEST(RandomTest, RotationsAreProperAndUniform) {
  Random rng(5);
  Eigen::Matrix3d mean = Eigen::Matrix3d::Zero();
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix3d R = rng.Rotation();
    ASSERT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    ASSERT_NEAR(R.determinant(), 1.0, 1e-12);
    mean += R;
  }
  // Haar-distributed rotations average to zero; each entry has variance 1/3.
  EXPECT_LT((mean / n).cwiseAbs().maxCoeff(), 5.0 * std::sqrt(1.0 / 3.0 / n));
}

TEST(RandomTest, UnitVectorsAreUnitAndUniform) {
  Random rng(6);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d moment = Eigen::Matrix3d::Zero();
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d u = rng.UnitVector();
    ASSERT_NEAR(u.norm(), 1.0, 1e-15);
    mean += u;
    moment += u * u.transpose();
  }
  // Uniform on the sphere: mean 0, second moment I / 3; each component has variance 1/3 and its
  // square variance 1/5 - 1/9 = 4/45.
  EXPECT_LT((mean / n).cwiseAbs().maxCoeff(), 5.0 * std::sqrt(1.0 / 3.0 / n));
  EXPECT_LT((moment / n - Eigen::Matrix3d::Identity() / 3.0).cwiseAbs().maxCoeff(),
            5.0 * std::sqrt(4.0 / 45.0 / n));
}

}  // namespace
}  // namespace radcal::sim
