#include "radcal/geometry/quaternion.hpp"

#include <gtest/gtest.h>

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
Eigen::Matrix<T, 4, 1> Coeffs(const Eigen::Quaternion<T>& q) {
  return ToWxyz(q);
}

template <typename T>
class QuaternionTest : public ::testing::Test {};
TYPED_TEST_SUITE(QuaternionTest, testing::ScalarTypes);

TYPED_TEST(QuaternionTest, ExpAgreesWithExpSO3) {
  using T = TypeParam;
  for (const auto& s : RotationSamples()) {
    SCOPED_TRACE(s.name);
    const Eigen::Quaternion<T> q = ExpQuaternion(Cast<T>(s.phi));
    EXPECT_NEAR(Value(q.squaredNorm()), 1.0, Tol<T>());
    EXPECT_GE(Value(q.w()), -Tol<T>());  // theta <= pi gives w = cos(theta/2) >= 0
    EXPECT_TRUE(MatrixNear(RotationMatrixFromQuaternion(q), ExpSO3(Cast<T>(s.phi)), Tol<T>()));
  }
}

TYPED_TEST(QuaternionTest, LogInvertsExp) {
  using T = TypeParam;
  for (const auto& s : RotationSamples()) {
    SCOPED_TRACE(s.name);
    const Eigen::Quaternion<T> q = ExpQuaternion(Cast<T>(s.phi));
    const Vector3<T> phi = LogQuaternion(q);
    if (testing::LogIsUnique<T>(s.phi)) {
      EXPECT_TRUE(MatrixNear(phi, s.phi, Tol<T>()));
    } else {
      EXPECT_NEAR(Value(phi.norm()), kPi, Tol<T>());
      EXPECT_TRUE(MatrixNear(ExpSO3(phi), ExpSO3(Cast<T>(s.phi)), Tol<T>()));
    }
  }
}

TYPED_TEST(QuaternionTest, LogTakesTheShorterOfQAndMinusQ) {
  using T = TypeParam;
  for (const auto& s : RotationSamples()) {
    if (!testing::LogIsUnique<T>(s.phi)) continue;
    SCOPED_TRACE(s.name);
    const Eigen::Quaternion<T> q = ExpQuaternion(Cast<T>(s.phi));
    // -q has w <= 0 and read naively is the long way round, angle 2 pi - theta about -a.
    const Eigen::Quaternion<T> minus_q(-q.w(), -q.x(), -q.y(), -q.z());
    EXPECT_TRUE(MatrixNear(LogQuaternion(minus_q), s.phi, Tol<T>()));
  }
}

TYPED_TEST(QuaternionTest, LogIgnoresTheNorm) {
  using T = TypeParam;
  for (const auto& s : RotationSamples()) {
    if (!testing::LogIsUnique<T>(s.phi)) continue;
    SCOPED_TRACE(s.name);
    const Eigen::Quaternion<T> q = ExpQuaternion(Cast<T>(s.phi));
    const Eigen::Quaternion<T> scaled(T(3) * q.w(), T(3) * q.x(), T(3) * q.y(), T(3) * q.z());
    EXPECT_TRUE(MatrixNear(LogQuaternion(scaled), s.phi, Tol<T>()));
    EXPECT_TRUE(MatrixNear(RotationMatrixFromQuaternion(scaled), RotationMatrixFromQuaternion(q),
                           Tol<T>()));
  }
}

TYPED_TEST(QuaternionTest, MatrixRoundTripCoversEveryPivot) {
  using T = TypeParam;
  // Small angles pivot on w; half turns about x, y, z pivot on x, y, z (w near 0).
  for (const auto& s : RotationSamples()) {
    SCOPED_TRACE(s.name);
    const Eigen::Quaternion<T> q = ExpQuaternion(Cast<T>(s.phi));
    const Eigen::Quaternion<T> q_back =
        QuaternionFromRotationMatrix(RotationMatrixFromQuaternion(q));
    EXPECT_NEAR(Value(q_back.squaredNorm()), 1.0, Tol<T>());
    EXPECT_GE(Value(q_back.w()), 0.0);
    // Equal up to the double cover; at theta = pi, w = 0 and the sign is free.
    const T sign = q.coeffs().dot(q_back.coeffs()) < T(0) ? T(-1) : T(1);
    EXPECT_TRUE(MatrixNear(Coeffs(q_back) * sign, Coeffs(q), Tol<T>()));
  }
}

TYPED_TEST(QuaternionTest, MatrixConversionMatchesEigen) {
  using T = TypeParam;
  // Eigen's own conversions in double are an independent reference.
  for (const auto& s : RotationSamples()) {
    SCOPED_TRACE(s.name);
    const Eigen::Matrix3d R = ExpSO3<double>(s.phi);
    Eigen::Quaterniond expected(R);
    if (expected.w() < 0.0) expected.coeffs() = -expected.coeffs();
    const Eigen::Quaternion<T> q = QuaternionFromRotationMatrix<T>(R.cast<T>());
    const T sign = q.coeffs().dot(expected.coeffs().cast<T>()) < T(0) ? T(-1) : T(1);
    EXPECT_TRUE(MatrixNear(Coeffs(q) * sign, Coeffs(expected), Tol<T>()));
    EXPECT_TRUE(MatrixNear(RotationMatrixFromQuaternion(q), expected.toRotationMatrix(), Tol<T>()));
  }
}

TYPED_TEST(QuaternionTest, WxyzOrder) {
  using T = TypeParam;
  const Eigen::Matrix<T, 4, 1> wxyz(T(0.5), T(-0.5), T(0.5), T(0.5));
  const Eigen::Quaternion<T> q = FromWxyz(wxyz);
  EXPECT_EQ(Value(q.w()), 0.5);
  EXPECT_EQ(Value(q.x()), -0.5);
  EXPECT_EQ(Value(q.y()), 0.5);
  EXPECT_EQ(Value(q.z()), 0.5);
  EXPECT_TRUE(MatrixNear(ToWxyz(q), wxyz, 0.0));
}

// Jet derivatives of the quaternion maps: finite, and equal to the analytic ones, at theta = 0
// and 1e-8 and at the half turn where w = 0. Tolerance as in so3_test.cpp.
using testing::Jet3;
constexpr double kJetTol = 1e-12;

TEST(QuaternionJetTest, ExpAndLogDerivativesAtZero) {
  for (const double theta : {0.0, 1e-8}) {
    SCOPED_TRACE(theta);
    const Eigen::Vector3d phi0 = theta * Eigen::Vector3d(0.6, 0.0, -0.8);
    Vector3<Jet3> phi;
    for (int k = 0; k < 3; ++k) phi(k) = Jet3(phi0(k), k);
    const Eigen::Quaternion<Jet3> q = ExpQuaternion(phi);
    // dq/dphi at 0 is [0; I/2] (w first); at 1e-8 it differs by O(theta).
    Eigen::Matrix<double, 4, 3> dq;
    const Eigen::Matrix<Jet3, 4, 1> wxyz = ToWxyz(q);
    for (int r = 0; r < 4; ++r) {
      ASSERT_TRUE(std::isfinite(wxyz(r).a) && wxyz(r).v.allFinite());
      dq.row(r) = wxyz(r).v.transpose();
    }
    Eigen::Matrix<double, 4, 3> expected = Eigen::Matrix<double, 4, 3>::Zero();
    expected.bottomRows<3>() = 0.5 * Eigen::Matrix3d::Identity();
    EXPECT_TRUE(MatrixNear(dq, expected, 1e-7));  // O(theta) = 1e-8 away from the value at 0

    // Log(q(phi)) = phi, so its Jet derivative through both maps is the identity.
    const Vector3<Jet3> phi_back = LogQuaternion(q);
    Eigen::Matrix3d dphi;
    for (int r = 0; r < 3; ++r) {
      ASSERT_TRUE(std::isfinite(phi_back(r).a) && phi_back(r).v.allFinite());
      dphi.row(r) = phi_back(r).v.transpose();
    }
    EXPECT_TRUE(MatrixNear(dphi, Eigen::Matrix3d::Identity(), kJetTol));
  }
}

TEST(QuaternionJetTest, FromRotationMatrixIsDifferentiableAtHalfTurn) {
  // R(d) = Exp(d) R_pi, differentiated through ExpSO3 and Shepperd's x pivot. The derivative
  // must agree with that of the closed form q(d) = q(Exp(d)) * q_pi, which is
  // dq/dd = 0.5 [0 -d^T; d -Hat(d)] q_pi at d = 0 (left multiplication by [1, d/2]).
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 0.2, -0.3).normalized();
  const Eigen::Matrix3d R_pi = ExpSO3<double>(kPi * axis);
  Vector3<Jet3> d;
  for (int k = 0; k < 3; ++k) d(k) = Jet3(0.0, k);
  const Matrix3<Jet3> R = ExpSO3(d) * R_pi.cast<Jet3>();
  const Eigen::Quaternion<Jet3> q = QuaternionFromRotationMatrix(R);
  const Eigen::Matrix<Jet3, 4, 1> wxyz = ToWxyz(q);
  Eigen::Matrix<double, 4, 3> dq;
  for (int r = 0; r < 4; ++r) {
    ASSERT_TRUE(std::isfinite(wxyz(r).a) && wxyz(r).v.allFinite());
    dq.row(r) = wxyz(r).v.transpose();
  }
  const Eigen::Vector4d q_pi = testing::Values(wxyz);
  Eigen::Matrix<double, 4, 3> expected;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Quaterniond dk(0.0, 0.5 * Eigen::Vector3d::Unit(k).x(),
                                0.5 * Eigen::Vector3d::Unit(k).y(),
                                0.5 * Eigen::Vector3d::Unit(k).z());
    const Eigen::Quaterniond prod = dk * FromWxyz<double>(q_pi);
    expected.col(k) = ToWxyz(prod);
  }
  EXPECT_NEAR(q_pi(0), 0.0, 1e3 * Eps<double>());  // w ~ 0 at a half turn
  EXPECT_TRUE(MatrixNear(dq, expected, kJetTol));
}

}  // namespace
}  // namespace radcal::geometry
