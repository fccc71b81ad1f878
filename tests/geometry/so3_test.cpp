#include "radcal/geometry/so3.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "geometry_test_support.hpp"

namespace radcal::geometry {
namespace {

using testing::Cast;
using testing::Eps;
using testing::kPi;
using testing::MatrixNear;
using testing::RotationSamples;
using testing::Tol;
using testing::Value;

template <typename T>
class SO3Test : public ::testing::Test {};
TYPED_TEST_SUITE(SO3Test, testing::ScalarTypes);

TYPED_TEST(SO3Test, HatIsCrossProductAndVeeInvertsIt) {
  using T = TypeParam;
  const Vector3<T> a = Cast<T>(Eigen::Vector3d(0.3, -1.2, 2.5));
  const Vector3<T> b = Cast<T>(Eigen::Vector3d(-0.7, 0.4, 1.1));
  EXPECT_TRUE(MatrixNear(Hat(a) * b, a.cross(b), Tol<T>()));
  EXPECT_TRUE(MatrixNear(Hat(a).transpose(), -Hat(a), 0.0));
  EXPECT_TRUE(MatrixNear(Vee(Hat(a)), a, 0.0));
}

TYPED_TEST(SO3Test, ExpIsARotation) {
  using T = TypeParam;
  for (const auto& s : RotationSamples()) {
    SCOPED_TRACE(s.name);
    const Matrix3<T> R = ExpSO3(Cast<T>(s.phi));
    EXPECT_TRUE(MatrixNear(R.transpose() * R, Matrix3<T>::Identity(), Tol<T>()));
    EXPECT_NEAR(Value(R.determinant()), 1.0, Tol<T>());
    // The rotation axis is a fixed point: R phi = phi.
    EXPECT_TRUE(MatrixNear(R * Cast<T>(s.phi), Cast<T>(s.phi), Tol<T>()));
  }
}

TYPED_TEST(SO3Test, ExpMatchesRodriguesAtFiniteAngles) {
  using T = TypeParam;
  // Independent reference: Eigen's angle-axis conversion in double.
  for (const auto& s : RotationSamples()) {
    if (s.phi.norm() == 0.0) continue;
    SCOPED_TRACE(s.name);
    const Eigen::Matrix3d expected = Eigen::AngleAxisd(s.phi.norm(), s.phi.normalized()).matrix();
    EXPECT_TRUE(MatrixNear(ExpSO3(Cast<T>(s.phi)), expected, Tol<T>()));
  }
}

TYPED_TEST(SO3Test, LogInvertsExp) {
  using T = TypeParam;
  for (const auto& s : RotationSamples()) {
    SCOPED_TRACE(s.name);
    const Matrix3<T> R = ExpSO3(Cast<T>(s.phi));
    const Vector3<T> phi = LogSO3(R);
    EXPECT_LE(Value(phi.squaredNorm()), (kPi + Tol<T>()) * (kPi + Tol<T>()));
    if (testing::LogIsUnique<T>(s.phi)) {
      EXPECT_TRUE(MatrixNear(phi, s.phi, Tol<T>()));
    } else {
      // At pi, -phi is as good an answer as phi: compare the rotations instead.
      EXPECT_TRUE(MatrixNear(ExpSO3(phi), R, Tol<T>()));
    }
  }
}

TYPED_TEST(SO3Test, LogOfExactHalfTurn) {
  using T = TypeParam;
  // R = 2 a a^T - I is a rotation by exactly pi with no rounding in its skew part (it is zero).
  for (const Eigen::Vector3d& axis_d :
       {Eigen::Vector3d::UnitX().eval(), Eigen::Vector3d::UnitY().eval(),
        Eigen::Vector3d::UnitZ().eval(), Eigen::Vector3d(1.0, 2.0, -2.0).normalized().eval()}) {
    const Vector3<T> axis = Cast<T>(axis_d);
    const Matrix3<T> R = T(2) * axis * axis.transpose() - Matrix3<T>::Identity();
    const Vector3<T> phi = LogSO3(R);
    EXPECT_NEAR(Value(phi.norm()), kPi, Tol<T>());
    EXPECT_NEAR(std::abs(Value(phi.normalized().dot(axis))), 1.0, Tol<T>());
  }
}

TYPED_TEST(SO3Test, AdjointConjugates) {
  using T = TypeParam;
  const Matrix3<T> R = ExpSO3(Cast<T>(Eigen::Vector3d(0.4, -1.1, 0.6)));
  const Vector3<T> phi = Cast<T>(Eigen::Vector3d(-0.2, 0.3, 0.5));
  EXPECT_TRUE(
      MatrixNear(R * ExpSO3(phi) * R.transpose(), ExpSO3<T>(AdjointSO3(R) * phi), Tol<T>()));
}

TYPED_TEST(SO3Test, JacobiansAreMutuallyConsistent) {
  using T = TypeParam;
  const Matrix3<T> I = Matrix3<T>::Identity();
  for (const auto& s : RotationSamples()) {
    SCOPED_TRACE(s.name);
    const Vector3<T> phi = Cast<T>(s.phi);
    const Matrix3<T> J_l = LeftJacobianSO3(phi);
    const Matrix3<T> J_r = RightJacobianSO3(phi);
    EXPECT_TRUE(MatrixNear(J_r, J_l.transpose(), Tol<T>()));
    EXPECT_TRUE(MatrixNear(J_l, ExpSO3(phi) * J_r, Tol<T>()));
    EXPECT_TRUE(MatrixNear(J_l * LeftJacobianInverseSO3(phi), I, Tol<T>()));
    EXPECT_TRUE(MatrixNear(J_r * RightJacobianInverseSO3(phi), I, Tol<T>()));
  }
}

TYPED_TEST(SO3Test, JacobiansMatchThesisClosedForms) {
  using T = TypeParam;
  // Thesis eq. 2.24, 2.25 and 2.45 written in axis-angle form, evaluated in double away from 0
  // where they are well conditioned: an independent implementation of the same matrices.
  for (const auto& s : RotationSamples()) {
    const double theta = s.phi.norm();
    if (theta < 1e-3) continue;
    SCOPED_TRACE(s.name);
    const Eigen::Vector3d a = s.phi / theta;
    const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d aaT = a * a.transpose();
    const double sinc = std::sin(theta) / theta;
    const double cosc = (1.0 - std::cos(theta)) / theta;
    const Eigen::Matrix3d J_l = sinc * I + (1.0 - sinc) * aaT + cosc * Hat<double>(a);
    const Eigen::Matrix3d J_r = sinc * I + (1.0 - sinc) * aaT - cosc * Hat<double>(a);
    const double hc = 0.5 * theta / std::tan(0.5 * theta);
    const Eigen::Matrix3d J_r_inv = hc * I + (1.0 - hc) * aaT + 0.5 * theta * Hat<double>(a);
    // The reference divides by theta, which costs eps / theta at the smallest sample (1e-3).
    const double tol = Tol<T>() + 1e3 * Eps<double>();
    EXPECT_TRUE(MatrixNear(LeftJacobianSO3(Cast<T>(s.phi)), J_l, tol));
    EXPECT_TRUE(MatrixNear(RightJacobianSO3(Cast<T>(s.phi)), J_r, tol));
    EXPECT_TRUE(MatrixNear(RightJacobianInverseSO3(Cast<T>(s.phi)), J_r_inv, tol));
  }
}

TYPED_TEST(SO3Test, AngularDistanceDeg) {
  using T = TypeParam;
  const Matrix3<T> R_a = ExpSO3(Cast<T>(Eigen::Vector3d(0.5, -0.2, 0.9)));
  for (const auto& s : RotationSamples()) {
    SCOPED_TRACE(s.name);
    const Matrix3<T> d = ExpSO3(Cast<T>(s.phi));
    const double expected_deg = s.phi.norm() * 180.0 / kPi;
    // Both world-side and body-side differences give the same distance (bi-invariance).
    // Degrees scale radian errors by 57.3.
    const double tol = 57.3 * Tol<T>();
    EXPECT_NEAR(Value(AngularDistanceDeg<T>(R_a, R_a * d)), expected_deg, tol);
    EXPECT_NEAR(Value(AngularDistanceDeg<T>(R_a, d * R_a)), expected_deg, tol);
    EXPECT_NEAR(Value(AngularDistanceDeg<T>(d * R_a, R_a)), expected_deg, tol);
  }
}

// ---------------------------------------------------------------------------------------------
// Finite differences, in double. A central difference with step h has truncation error
// h^2/6 |f'''| ~ 2e-11 |f'''| and rounding error ~eps |f| / h ~ 2e-11 |f|; with |f| <= pi and
// |f'''| up to ~10 near pi the sum stays below ~3e-10, so 1e-9 still separates a correct Jacobian
// from any wrong formula (whose error is O(theta^2) or larger).

constexpr double kStep = 1e-5;
constexpr double kFiniteDifferenceTol = 1e-9;

// Column k of d/dd f(phi + d) by central differences.
template <typename F>
Eigen::Matrix3d CentralDifference(const F& f) {
  Eigen::Matrix3d J;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d h = kStep * Eigen::Vector3d::Unit(k);
    J.col(k) = (f(h) - f(-h)) / (2.0 * kStep);
  }
  return J;
}

TEST(SO3FiniteDifferenceTest, LeftJacobian) {
  // Exp(phi + d) Exp(phi)^T ~= Exp(J_l(phi) d).
  for (const auto& s : RotationSamples()) {
    SCOPED_TRACE(s.name);
    const Eigen::Matrix3d R_inv = ExpSO3<double>(s.phi).transpose();
    const Eigen::Matrix3d numeric = CentralDifference([&](const Eigen::Vector3d& d) {
      return LogSO3<double>(ExpSO3<double>(s.phi + d) * R_inv);
    });
    EXPECT_TRUE(MatrixNear(LeftJacobianSO3<double>(s.phi), numeric, kFiniteDifferenceTol));
  }
}

TEST(SO3FiniteDifferenceTest, RightJacobian) {
  // Exp(phi)^T Exp(phi + d) ~= Exp(J_r(phi) d).
  for (const auto& s : RotationSamples()) {
    SCOPED_TRACE(s.name);
    const Eigen::Matrix3d R_inv = ExpSO3<double>(s.phi).transpose();
    const Eigen::Matrix3d numeric = CentralDifference([&](const Eigen::Vector3d& d) {
      return LogSO3<double>(R_inv * ExpSO3<double>(s.phi + d));
    });
    EXPECT_TRUE(MatrixNear(RightJacobianSO3<double>(s.phi), numeric, kFiniteDifferenceTol));
  }
}

TEST(SO3FiniteDifferenceTest, InverseJacobiansAreTheDerivativesOfLog) {
  // Log(Exp(d) R) ~= phi + J_l^{-1} d and Log(R Exp(d)) ~= phi + J_r^{-1} d. Log jumps from pi a
  // to -pi a, so the samples within a step of pi have no two-sided derivative and are skipped.
  for (const auto& s : RotationSamples()) {
    if (s.phi.norm() > kPi - 1e-3) continue;
    SCOPED_TRACE(s.name);
    const Eigen::Matrix3d R = ExpSO3<double>(s.phi);
    const Eigen::Matrix3d left = CentralDifference(
        [&](const Eigen::Vector3d& d) { return LogSO3<double>(ExpSO3<double>(d) * R); });
    const Eigen::Matrix3d right = CentralDifference(
        [&](const Eigen::Vector3d& d) { return LogSO3<double>(R * ExpSO3<double>(d)); });
    EXPECT_TRUE(MatrixNear(LeftJacobianInverseSO3<double>(s.phi), left, kFiniteDifferenceTol));
    EXPECT_TRUE(MatrixNear(RightJacobianInverseSO3<double>(s.phi), right, kFiniteDifferenceTol));
  }
}

// ---------------------------------------------------------------------------------------------
// Automatic differentiation. The spline's autodiff residuals differentiate ExpSO3 and LogSO3
// with ceres::Jet; these tests check that the Jet derivatives are finite and equal to the
// analytic Jacobians, in particular at theta = 0 and 1e-8 where sqrt(theta^2) would give
// inf or NaN. Above the series switch (theta = 1e-3) a closed form whose numerator cancels, such
// as (theta - sin(theta)) / theta^3, loses up to ~eps / theta = 2e-13 in its Jet derivative;
// ExpSO3 and LogSO3 use half-angle forms and lose less. Hence 1e-12.

using testing::Jet3;
constexpr double kJetTol = 1e-12;

template <int N>
bool AllFinite(const Eigen::Matrix<ceres::Jet<double, N>, 3, 3>& m) {
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(m(i).a) || !m(i).v.allFinite()) return false;
  }
  return true;
}

// phi + d as a Jet whose three infinitesimal parts are d.
Vector3<Jet3> Seed(const Eigen::Vector3d& phi) {
  Vector3<Jet3> out;
  for (int k = 0; k < 3; ++k) out(k) = Jet3(phi(k), k);
  return out;
}

TEST(SO3JetTest, ExpDerivativeIsLeftJacobian) {
  for (const auto& s : RotationSamples()) {
    SCOPED_TRACE(s.name);
    const Matrix3<Jet3> R = ExpSO3<Jet3>(Seed(s.phi));
    ASSERT_TRUE(AllFinite(R));
    const Eigen::Matrix3d R_value = testing::Values(R);
    // dR/dphi_k R^T = Hat(J_l(phi) e_k).
    Eigen::Matrix3d from_jet;
    for (int k = 0; k < 3; ++k) {
      Eigen::Matrix3d dR;
      for (int i = 0; i < 9; ++i) dR(i) = R(i).v(k);
      const Eigen::Matrix3d omega_hat = dR * R_value.transpose();
      EXPECT_TRUE(MatrixNear(omega_hat, -omega_hat.transpose(), kJetTol));
      from_jet.col(k) = Vee<double>(omega_hat);
    }
    EXPECT_TRUE(MatrixNear(from_jet, LeftJacobianSO3<double>(s.phi), kJetTol));
  }
}

TEST(SO3JetTest, LogDerivativeIsInverseLeftJacobian) {
  // Seeding R(d) = (I + Hat(d)) R is exact to first order for the left perturbation Exp(d) R, so
  // the Jet derivative of Log must be J_l^{-1}(phi). At exactly pi Log is discontinuous and has
  // no derivative, so that sample is skipped; pi - 1e-6 is kept.
  for (const auto& s : RotationSamples()) {
    if (s.phi.norm() == kPi) continue;
    SCOPED_TRACE(s.name);
    const Matrix3<Jet3> R = ((Matrix3<Jet3>::Identity() + Hat(Seed(Eigen::Vector3d::Zero()))) *
                             ExpSO3<double>(s.phi).cast<Jet3>())
                                .eval();
    const Vector3<Jet3> phi = LogSO3(R);
    Eigen::Matrix3d from_jet;
    for (int r = 0; r < 3; ++r) {
      ASSERT_TRUE(std::isfinite(phi(r).a) && phi(r).v.allFinite());
      from_jet.row(r) = phi(r).v.transpose();
    }
    EXPECT_TRUE(MatrixNear(testing::Values(phi), s.phi, 1e3 * Eps<double>()));
    EXPECT_TRUE(MatrixNear(from_jet, LeftJacobianInverseSO3<double>(s.phi), kJetTol));
  }
}

TEST(SO3JetTest, JacobiansHaveFiniteDerivativesAtZero) {
  // The spline differentiates J_r and J_r^{-1} too (eq. 2.46); their Jets must not blow up at 0.
  for (const double theta : {0.0, 1e-8}) {
    const Vector3<Jet3> phi = Seed(theta * Eigen::Vector3d(0.6, 0.0, -0.8));
    EXPECT_TRUE(AllFinite(LeftJacobianSO3(phi)));
    EXPECT_TRUE(AllFinite(RightJacobianSO3(phi)));
    EXPECT_TRUE(AllFinite(LeftJacobianInverseSO3(phi)));
    EXPECT_TRUE(AllFinite(RightJacobianInverseSO3(phi)));
    // d J_l / d phi_k at 0 is Hat(e_k) / 2.
    if (theta == 0.0) {
      const Matrix3<Jet3> J = LeftJacobianSO3(phi);
      for (int k = 0; k < 3; ++k) {
        Eigen::Matrix3d dJ;
        for (int i = 0; i < 9; ++i) dJ(i) = J(i).v(k);
        EXPECT_TRUE(MatrixNear(dJ, 0.5 * Hat<double>(Eigen::Vector3d::Unit(k)), kJetTol));
      }
    }
  }
}

}  // namespace
}  // namespace radcal::geometry
