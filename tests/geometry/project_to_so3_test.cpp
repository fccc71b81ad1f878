#include "radcal/geometry/project_to_so3.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "geometry_test_support.hpp"

namespace radcal::geometry {
namespace {

using testing::MatrixNear;
using testing::Tol;
using testing::Value;

template <typename T>
class ProjectToSO3Test : public ::testing::Test {};
// The SVD is for plain floating point; Jets are not differentiated through it.
using FloatingTypes = ::testing::Types<double, float>;
TYPED_TEST_SUITE(ProjectToSO3Test, FloatingTypes);

template <typename T>
Matrix3<T> SomeRotation() {
  return ExpSO3<T>(Vector3<double>(0.7, -1.9, 0.4).cast<T>());
}

TYPED_TEST(ProjectToSO3Test, RotationIsAFixedPoint) {
  using T = TypeParam;
  for (const auto& s : testing::RotationSamples()) {
    SCOPED_TRACE(s.name);
    const Matrix3<T> R = ExpSO3<T>(s.phi.cast<T>());
    const auto projected = ProjectToSO3(R);
    ASSERT_TRUE(projected.has_value());
    EXPECT_TRUE(MatrixNear(*projected, R, Tol<T>()));
  }
}

TYPED_TEST(ProjectToSO3Test, RecoversScaledRotationAndItsScale) {
  using T = TypeParam;
  const Matrix3<T> R = SomeRotation<T>();
  const T scale(0.37);  // e.g. A = R_cr / s in the closed-form initialisation
  const auto projected = ProjectToSO3<T>(scale * R);
  ASSERT_TRUE(projected.has_value());
  EXPECT_TRUE(MatrixNear(*projected, R, Tol<T>()));
  EXPECT_NEAR(Value((projected->transpose() * (scale * R)).trace() / T(3)), 0.37, Tol<T>());
}

TYPED_TEST(ProjectToSO3Test, NoisyMatrixGivesTheNearestRotation) {
  using T = TypeParam;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  const Matrix3<T> R = SomeRotation<T>();
  for (int trial = 0; trial < 20; ++trial) {
    Matrix3<T> M = R;
    for (int i = 0; i < 9; ++i) M(i) += T(noise(rng));
    const auto projected = ProjectToSO3(M);
    ASSERT_TRUE(projected.has_value());
    const Matrix3<T>& P = *projected;
    EXPECT_TRUE(MatrixNear(P.transpose() * P, Matrix3<T>::Identity(), Tol<T>()));
    EXPECT_NEAR(Value(P.determinant()), 1.0, Tol<T>());
    // Local optimality: no small rotation of P is closer to M. The Frobenius distance grows
    // quadratically (~|d|^2 = 1e-6) away from the optimum, far above float roundoff on |M - P|^2.
    const T best = (M - P).squaredNorm();
    for (int k = 0; k < 3; ++k) {
      for (const double sign : {-1.0, 1.0}) {
        const Vector3<T> d = (sign * 1e-3 * Eigen::Vector3d::Unit(k)).cast<T>();
        EXPECT_GT(Value((M - ExpSO3(d) * P).squaredNorm()), Value(best));
      }
    }
  }
}

TYPED_TEST(ProjectToSO3Test, ReflectionIsTurnedIntoARotation) {
  using T = TypeParam;
  // M = R diag(1, 1, -1) has det -1; the nearest rotation flips the smallest singular direction.
  Matrix3<T> M = SomeRotation<T>();
  M.col(2) *= T(-1);
  M.col(2) *= T(0.5);  // make the third direction the smallest, so the answer is unique
  const auto projected = ProjectToSO3(M);
  ASSERT_TRUE(projected.has_value());
  EXPECT_NEAR(Value(projected->determinant()), 1.0, Tol<T>());
  Matrix3<T> expected = SomeRotation<T>();
  EXPECT_TRUE(MatrixNear(*projected, expected, Tol<T>()));
}

TYPED_TEST(ProjectToSO3Test, RankDeficientOrNonFiniteFails) {
  using T = TypeParam;
  EXPECT_FALSE(ProjectToSO3<T>(Matrix3<T>::Zero()).has_value());
  const Vector3<T> u = Vector3<double>(1.0, 2.0, 3.0).cast<T>();
  const Vector3<T> v = Vector3<double>(-1.0, 0.5, 2.0).cast<T>();
  EXPECT_FALSE(ProjectToSO3<T>(u * v.transpose()).has_value());  // rank 1
  Matrix3<T> nan_matrix = SomeRotation<T>();
  nan_matrix(1, 2) = std::numeric_limits<T>::quiet_NaN();
  EXPECT_FALSE(ProjectToSO3(nan_matrix).has_value());
  // Rank 2 still has a unique nearest rotation.
  Matrix3<T> rank2 = SomeRotation<T>();
  rank2.col(2).setZero();
  ASSERT_TRUE(ProjectToSO3(rank2).has_value());
  EXPECT_TRUE(MatrixNear(*ProjectToSO3(rank2), SomeRotation<T>(), Tol<T>()));
}

}  // namespace
}  // namespace radcal::geometry
