// The manifolds that hold R_cr or t_cr along one direction: Ceres' manifold invariants (Plus and
// Minus inverse to each other, their Jacobians right) at points of the held submanifold, and that
// a step never moves along the held direction.
#include "radcal/calib/held_direction_manifold.hpp"

#include <ceres/manifold_test_utils.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/so3.hpp"

namespace radcal::calib {
namespace {

// EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD names ceres' matchers and ceres::Vector unqualified.
using namespace ceres;  // NOLINT(build/namespaces)

TEST(HeldDirectionManifoldTest, PlaneBasisIsOrthonormalAndOrthogonalToTheAxis) {
  const std::vector<Eigen::Vector3d> axes = {
      Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
      Eigen::Vector3d(0.3, -0.8, 0.52).normalized(), Eigen::Vector3d(-1.0, 1e-9, 0.0)};
  for (const Eigen::Vector3d& axis : axes) {
    const Eigen::Matrix<double, 3, 2> basis = OrthogonalPlaneBasis(axis);
    EXPECT_LE((basis.transpose() * basis - Eigen::Matrix2d::Identity()).norm(), 1e-12);
    EXPECT_LE((basis.transpose() * axis).norm(), 1e-12);
  }
}

TEST(HeldDirectionManifoldTest, RotationInvariantsHoldAndTheAxisIsNotTurned) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, 0.1, 1.0).normalized();
  const HeldAxisRotationManifold manifold(new HeldAxisRotationPlus{OrthogonalPlaneBasis(axis)});
  const Eigen::Quaterniond q(geometry::ExpSO3<double>(Eigen::Vector3d(0.4, -1.1, 2.0)));
  const Eigen::Vector2d delta(0.3, -0.2);
  const Vector x = q.coeffs();
  Vector y(4);
  ASSERT_TRUE(manifold.Plus(x.data(), Eigen::Vector2d(-0.1, 0.25).data(), y.data()));
  const Vector delta_x = delta;
  EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta_x, y, 1e-9);

  Eigen::Vector4d stepped;
  ASSERT_TRUE(manifold.Plus(x.data(), delta.data(), stepped.data()));
  const Eigen::Vector3d turn = geometry::LogSO3<double>(
      Eigen::Quaterniond(stepped).toRotationMatrix() * q.toRotationMatrix().transpose());
  EXPECT_NEAR(turn.dot(axis), 0.0, 1e-12);
  EXPECT_NEAR(turn.norm(), delta.norm(), 1e-12);
}

TEST(HeldDirectionManifoldTest, TranslationInvariantsHoldAndTheDirectionIsNotMoved) {
  const Eigen::Vector3d direction = Eigen::Vector3d(0.05, -1.0, 0.1).normalized();
  const HeldDirectionTranslationManifold manifold(
      new HeldDirectionTranslationPlus{OrthogonalPlaneBasis(direction)});
  const Vector x = Eigen::Vector3d(0.1, -0.2, 0.3);
  const Eigen::Vector2d delta(0.03, 0.07);
  Vector y(3);
  ASSERT_TRUE(manifold.Plus(x.data(), Eigen::Vector2d(-0.2, 0.1).data(), y.data()));
  const Vector delta_x = delta;
  EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta_x, y, 1e-12);

  Eigen::Vector3d stepped;
  ASSERT_TRUE(manifold.Plus(x.data(), delta.data(), stepped.data()));
  EXPECT_NEAR((stepped - x).dot(direction), 0.0, 1e-15);
  EXPECT_NEAR((stepped - x).norm(), delta.norm(), 1e-15);
}

}  // namespace
}  // namespace radcal::calib
