#include "radcal/geometry/se3.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <vector>

#include "geometry_test_support.hpp"

namespace radcal::geometry {
namespace {

using testing::Eps;
using testing::kPi;
using testing::MatrixNear;
using testing::Tol;
using testing::Value;

struct TwistSample {
  std::string name;
  Vector6<double> xi;  // [rho (m); phi (rad)]
};

// Every rotation sample paired with a metre-scale translation.
std::vector<TwistSample> TwistSamples() {
  std::vector<TwistSample> out;
  const auto rotations = testing::RotationSamples();
  for (std::size_t i = 0; i < rotations.size(); ++i) {
    Vector6<double> xi;
    xi << testing::TranslationFor(i), rotations[i].phi;
    out.push_back({rotations[i].name, xi});
  }
  return out;
}

template <typename T>
Vector6<T> Cast6(const Vector6<double>& xi) {
  return xi.cast<T>();
}

template <typename T>
class SE3Test : public ::testing::Test {};
TYPED_TEST_SUITE(SE3Test, testing::ScalarTypes);

// Translations reach ~3 m and are multiplied by rotations: absolute errors scale with |t|, so
// SE(3) tolerances are the SO(3) ones times 4.
template <typename T>
double TolSE3() {
  return 4.0 * Tol<T>();
}

TYPED_TEST(SE3Test, GroupOperations) {
  using T = TypeParam;
  const auto samples = TwistSamples();
  const Vector3<T> p = Vector3<double>(0.4, -2.0, 7.5).cast<T>();
  for (std::size_t i = 0; i + 1 < samples.size(); ++i) {
    SCOPED_TRACE(samples[i].name);
    const SE3<T> T_ab = ExpSE3(Cast6<T>(samples[i].xi));
    const SE3<T> T_bc = ExpSE3(Cast6<T>(samples[i + 1].xi));
    // Composition acts on points like the 4x4 product, and the inverse undoes it.
    const double tol = 4.0 * TolSE3<T>();  // |p| ~ 8 m
    EXPECT_TRUE(MatrixNear((T_ab * T_bc) * p, T_ab * (T_bc * p), tol));
    EXPECT_TRUE(MatrixNear((T_ab * T_bc).Matrix(), T_ab.Matrix() * T_bc.Matrix(), tol));
    const SE3<T> should_be_identity = T_ab * T_ab.Inverse();
    EXPECT_TRUE(MatrixNear(should_be_identity.R, Matrix3<T>::Identity(), TolSE3<T>()));
    EXPECT_TRUE(MatrixNear(should_be_identity.t, Vector3<T>::Zero(), TolSE3<T>()));
    EXPECT_TRUE(MatrixNear(T_ab.Inverse() * (T_ab * p), p, tol));
  }
  EXPECT_TRUE(MatrixNear(SE3<T>::Identity().Matrix(), Matrix4<T>::Identity(), 0.0));
  const SE3<double> T_d = ExpSE3<double>(samples.back().xi);
  EXPECT_TRUE(MatrixNear(T_d.Cast<T>().Matrix(), T_d.Matrix(), Tol<T>()));
}

TYPED_TEST(SE3Test, HatVee) {
  using T = TypeParam;
  for (const auto& s : TwistSamples()) {
    const Vector6<T> xi = Cast6<T>(s.xi);
    EXPECT_TRUE(MatrixNear(VeeSE3(HatSE3(xi)), xi, 0.0));
    // Hat(xi) acting on homogeneous [p; 1] is the velocity phi x p + rho.
    const Vector3<T> p = Vector3<double>(1.0, -2.0, 3.0).cast<T>();
    const Eigen::Matrix<T, 4, 1> ph(p.x(), p.y(), p.z(), T(1));
    const Vector3<T> v = (HatSE3(xi) * ph).template head<3>();
    EXPECT_TRUE(MatrixNear(v, Vector3<T>(xi.template tail<3>().cross(p) + xi.template head<3>()),
                           TolSE3<T>()));
  }
}

TYPED_TEST(SE3Test, LogInvertsExp) {
  using T = TypeParam;
  for (const auto& s : TwistSamples()) {
    SCOPED_TRACE(s.name);
    const SE3<T> pose = ExpSE3(Cast6<T>(s.xi));
    const Vector6<T> xi = LogSE3(pose);
    if (testing::LogIsUnique<T>(s.xi.tail<3>())) {
      // rho = J_l^{-1} t amplifies errors in t by |J_l^{-1}| <= ~pi^2/4 near pi.
      EXPECT_TRUE(MatrixNear(xi, s.xi, 4.0 * TolSE3<T>()));
    }
    const SE3<T> back = ExpSE3(xi);
    EXPECT_TRUE(MatrixNear(back.Matrix(), pose.Matrix(), 4.0 * TolSE3<T>()));
  }
}

TEST(SE3ExpTest, MatchesTheMatrixExponentialSeries) {
  // exp(Hat(xi)) = sum_k Hat(xi)^k / k!, summed to 40 terms: for |xi| < 4 the tail is below
  // 4^40 / 40! ~ 1e-24 and the largest term ~ 4^4 / 4! ~ 10, so the sum is good to ~1e-14.
  for (const auto& s : TwistSamples()) {
    SCOPED_TRACE(s.name);
    const Matrix4<double> X = HatSE3<double>(s.xi);
    Matrix4<double> term = Matrix4<double>::Identity();
    Matrix4<double> sum = Matrix4<double>::Identity();
    for (int k = 1; k < 40; ++k) {
      term = term * X / static_cast<double>(k);
      sum += term;
    }
    EXPECT_TRUE(MatrixNear(ExpSE3<double>(s.xi).Matrix(), sum, 1e-13));
  }
}

TYPED_TEST(SE3Test, AdjointMovesTwistsAcrossTheGroup) {
  using T = TypeParam;
  const auto samples = TwistSamples();
  for (std::size_t i = 0; i + 1 < samples.size(); ++i) {
    SCOPED_TRACE(samples[i].name);
    const SE3<T> pose = ExpSE3(Cast6<T>(samples[i].xi));
    // Keep the conjugated twist away from pi so that both sides are unambiguous.
    const Vector6<T> xi = T(0.5) * Cast6<T>(samples[i + 1].xi);
    const SE3<T> lhs = ExpSE3<T>(AdjointSE3(pose) * xi);
    const SE3<T> rhs = pose * ExpSE3(xi) * pose.Inverse();
    // Adj multiplies the rotation part by |t| ~ 3 m before Exp: 4x the plain tolerance.
    EXPECT_TRUE(MatrixNear(lhs.Matrix(), rhs.Matrix(), 4.0 * TolSE3<T>()));
  }
}

TYPED_TEST(SE3Test, JacobiansAreMutuallyConsistent) {
  using T = TypeParam;
  const Matrix6<T> I = Matrix6<T>::Identity();
  for (const auto& s : TwistSamples()) {
    SCOPED_TRACE(s.name);
    const Vector6<T> xi = Cast6<T>(s.xi);
    const Matrix6<T> J_l = LeftJacobianSE3(xi);
    const Matrix6<T> J_r = RightJacobianSE3(xi);
    // J_l(xi) = Adj(Exp(xi)) J_r(xi): the left and right perturbations differ by the adjoint.
    EXPECT_TRUE(MatrixNear(J_l, AdjointSE3(ExpSE3(xi)) * J_r, 4.0 * TolSE3<T>()));
    EXPECT_TRUE(MatrixNear(J_l * LeftJacobianInverseSE3(xi), I, 4.0 * TolSE3<T>()));
    EXPECT_TRUE(MatrixNear(J_r * RightJacobianInverseSE3(xi), I, 4.0 * TolSE3<T>()));
  }
}

// Central differences in double, step as in so3_test.cpp. The third derivatives of the
// translation part scale with |rho| (up to ~3 m here), raising the error bound of so3_test.cpp
// (~3e-10) by that factor; 1e-8 keeps a margin of ten over it.
constexpr double kStep = 1e-5;
constexpr double kFiniteDifferenceTol = 1e-8;

template <typename F>
Matrix6<double> CentralDifference(const F& f) {
  Matrix6<double> J;
  for (int k = 0; k < 6; ++k) {
    const Vector6<double> h = kStep * Vector6<double>::Unit(k);
    J.col(k) = (f(h) - f(-h)) / (2.0 * kStep);
  }
  return J;
}

TEST(SE3FiniteDifferenceTest, LeftAndRightJacobians) {
  for (const auto& s : TwistSamples()) {
    SCOPED_TRACE(s.name);
    const SE3<double> inv = ExpSE3<double>(s.xi).Inverse();
    const Matrix6<double> left = CentralDifference(
        [&](const Vector6<double>& d) { return LogSE3<double>(ExpSE3<double>(s.xi + d) * inv); });
    const Matrix6<double> right = CentralDifference(
        [&](const Vector6<double>& d) { return LogSE3<double>(inv * ExpSE3<double>(s.xi + d)); });
    EXPECT_TRUE(MatrixNear(LeftJacobianSE3<double>(s.xi), left, kFiniteDifferenceTol));
    EXPECT_TRUE(MatrixNear(RightJacobianSE3<double>(s.xi), right, kFiniteDifferenceTol));
  }
}

TEST(SE3FiniteDifferenceTest, InverseJacobiansAreTheDerivativesOfLog) {
  for (const auto& s : TwistSamples()) {
    if (s.xi.tail<3>().norm() > kPi - 1e-3) continue;  // Log jumps at pi
    SCOPED_TRACE(s.name);
    const SE3<double> pose = ExpSE3<double>(s.xi);
    const Matrix6<double> left = CentralDifference(
        [&](const Vector6<double>& d) { return LogSE3<double>(ExpSE3<double>(d) * pose); });
    const Matrix6<double> right = CentralDifference(
        [&](const Vector6<double>& d) { return LogSE3<double>(pose * ExpSE3<double>(d)); });
    EXPECT_TRUE(MatrixNear(LeftJacobianInverseSE3<double>(s.xi), left, kFiniteDifferenceTol));
    EXPECT_TRUE(MatrixNear(RightJacobianInverseSE3<double>(s.xi), right, kFiniteDifferenceTol));
  }
}

TEST(SE3JetTest, ExpDerivativeIsLeftJacobian) {
  // d Exp(xi) / d xi_k Exp(xi)^{-1} = HatSE3(J_l(xi) e_k); finite at theta = 0 and 1e-8.
  using Jet6 = ceres::Jet<double, 6>;
  for (const auto& s : TwistSamples()) {
    SCOPED_TRACE(s.name);
    Vector6<Jet6> xi;
    for (int k = 0; k < 6; ++k) xi(k) = Jet6(s.xi(k), k);
    const SE3<Jet6> pose = ExpSE3(xi);
    const Matrix4<Jet6> M = pose.Matrix();
    const Matrix4<double> M_inv = ExpSE3<double>(s.xi).Inverse().Matrix();
    Matrix6<double> from_jet;
    for (int k = 0; k < 6; ++k) {
      Matrix4<double> dM;
      for (int i = 0; i < 16; ++i) {
        ASSERT_TRUE(std::isfinite(M(i).a) && M(i).v.allFinite());
        dM(i) = M(i).v(k);
      }
      from_jet.col(k) = VeeSE3<double>(dM * M_inv);
    }
    // t = J_l(phi) rho: the Jet derivative of (theta - sin(theta)) / theta^3 loses ~eps / theta
    // = 2e-13 just above the series switch (theta = 1e-3), times |rho| <= 3 m.
    EXPECT_TRUE(MatrixNear(from_jet, LeftJacobianSE3<double>(s.xi), 1e-11));
  }
}

}  // namespace
}  // namespace radcal::geometry
