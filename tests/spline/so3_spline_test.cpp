#include "radcal/spline/so3_spline.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <array>
#include <functional>

#include "radcal/geometry/so3.hpp"
#include "spline_test_support.hpp"

namespace radcal::spline {
namespace {

using geometry::ExpSO3;
using geometry::Hat;
using geometry::LogSO3;
using testing::kDtNs;
using testing::kRelTol;
using testing::kStepNs;
using testing::kStepS;
using testing::QueryTimes;
using testing::RandomSo3Spline;
using testing::RelNear;

template <typename OrderT>
class So3SplineTest : public ::testing::Test {};
TYPED_TEST_SUITE(So3SplineTest, testing::Orders);

// Thesis eq. 2.37 written out from the control points themselves (not from the cached relative
// rotations): R_s prod_j Exp(lambda_j Log(R_{s+j-1}^T R_{s+j})).
TYPED_TEST(So3SplineTest, ValueEqualsProductFormula) {
  constexpr int K = TypeParam::value;
  const auto spline = RandomSo3Spline<K>(12, 1);
  for (Timestamp t : QueryTimes(spline.t0(), spline.end_time(), 50, 2)) {
    const SegmentPosition seg = spline.grid().Locate(t);
    std::array<double, K> lambda;
    SplineBasis<K>::template Weights<0, true>(seg.u, 1.0, lambda.data());
    Eigen::Matrix3d expected = spline.knot(seg.index);
    for (int j = 1; j < K; ++j) {
      const Eigen::Vector3d phi =
          LogSO3<double>(spline.knot(seg.index + j - 1).transpose() * spline.knot(seg.index + j));
      expected = expected * ExpSO3<double>(lambda[j] * phi);
    }
    EXPECT_TRUE(RelNear(spline.Evaluate(t), expected, 1e-13));
  }
}

// omega_b against Log(R(t-h)^T R(t+h)) / 2h, and R' = R Hat(omega_b) against the central
// difference of R itself.
TYPED_TEST(So3SplineTest, AngularVelocityMatchesRotationDifferences) {
  constexpr int K = TypeParam::value;
  const auto spline = RandomSo3Spline<K>(12, 3);
  for (Timestamp t : QueryTimes(spline.t0(), spline.end_time(), 50, 4)) {
    const Eigen::Matrix3d R_minus = spline.Evaluate(t - Duration(kStepNs));
    const Eigen::Matrix3d R_plus = spline.Evaluate(t + Duration(kStepNs));
    const Eigen::Vector3d omega = spline.AngularVelocity(t);
    const Eigen::Vector3d numeric = LogSO3<double>(R_minus.transpose() * R_plus) / (2.0 * kStepS);
    EXPECT_TRUE(RelNear(omega, numeric, kRelTol));
    const Eigen::Matrix3d R_dot = (R_plus - R_minus) / (2.0 * kStepS);
    EXPECT_TRUE(RelNear(Eigen::Matrix3d(spline.Evaluate(t) * Hat(omega)), R_dot, kRelTol));
  }
}

TYPED_TEST(So3SplineTest, AngularAccelerationAndJerkMatchCentralDifferences) {
  constexpr int K = TypeParam::value;
  const auto spline = RandomSo3Spline<K>(12, 5);
  for (Timestamp t : QueryTimes(spline.t0(), spline.end_time(), 50, 6)) {
    const Eigen::Vector3d alpha_numeric = (spline.AngularVelocity(t + Duration(kStepNs)) -
                                           spline.AngularVelocity(t - Duration(kStepNs))) /
                                          (2.0 * kStepS);
    EXPECT_TRUE(RelNear(spline.AngularAcceleration(t), alpha_numeric, kRelTol));
    const Eigen::Vector3d jerk_numeric = (spline.AngularAcceleration(t + Duration(kStepNs)) -
                                          spline.AngularAcceleration(t - Duration(kStepNs))) /
                                         (2.0 * kStepS);
    EXPECT_TRUE(RelNear(spline.AngularJerk(t), jerk_numeric, kRelTol));
  }
}

// The one-pass kinematics give exactly what the single-quantity calls give.
TYPED_TEST(So3SplineTest, KinematicsEqualsSeparateCalls) {
  constexpr int K = TypeParam::value;
  const auto spline = RandomSo3Spline<K>(9, 7);
  for (Timestamp t : QueryTimes(spline.t0(), spline.end_time(), 20, 8)) {
    const So3Kinematics<double> kin = spline.template Kinematics<3>(t);
    EXPECT_EQ(kin.R_wb, spline.Evaluate(t));
    EXPECT_EQ(kin.omega_b, spline.AngularVelocity(t));
    EXPECT_EQ(kin.alpha_b, spline.AngularAcceleration(t));
    EXPECT_EQ(kin.jerk_b, spline.AngularJerk(t));
  }
}

// Left perturbation of one control point, R_i <- Exp(psi) R_i, by +-eps along each axis.
template <int K>
Eigen::Matrix3d NumericJacobian(const So3Spline<K>& spline, std::size_t knot,
                                const std::function<Eigen::Vector3d(const So3Spline<K>&)>& f) {
  constexpr double kEps = 1e-6;
  Eigen::Matrix3d numeric;
  for (int c = 0; c < 3; ++c) {
    auto plus = spline;
    auto minus = spline;
    plus.SetKnot(knot, ExpSO3<double>(kEps * Eigen::Vector3d::Unit(c)) * spline.knot(knot));
    minus.SetKnot(knot, ExpSO3<double>(-kEps * Eigen::Vector3d::Unit(c)) * spline.knot(knot));
    numeric.col(c) = (f(plus) - f(minus)) / (2.0 * kEps);
  }
  return numeric;
}

template <int K>
void CheckJacobian(const So3Spline<K>& spline, Timestamp t,
                   const typename So3Spline<K>::Jacobian& J,
                   const std::function<Eigen::Vector3d(const So3Spline<K>&)>& f, const char* what) {
  EXPECT_EQ(J.start_idx, spline.grid().Locate(t).index);
  for (std::size_t i = 0; i < spline.num_knots(); ++i) {
    const bool supporting = i >= J.start_idx && i < J.start_idx + K;
    const Eigen::Matrix3d analytic =
        supporting ? J.d_d_knot[i - J.start_idx] : Eigen::Matrix3d::Zero();
    EXPECT_TRUE(RelNear(analytic, NumericJacobian<K>(spline, i, f), kRelTol))
        << what << ", knot " << i << " (start " << J.start_idx << ")";
  }
}

// Value: delta with Exp(delta) R(t) = R(t; perturbed), i.e. delta = Log(R_perturbed R^T).
TYPED_TEST(So3SplineTest, RotationJacobianMatchesLeftPerturbation) {
  constexpr int K = TypeParam::value;
  const auto spline = RandomSo3Spline<K>(9, 9);
  for (Timestamp t : QueryTimes(spline.t0(), spline.end_time(), 10, 10)) {
    typename So3Spline<K>::Jacobian J;
    const Eigen::Matrix3d R = spline.Evaluate(t, &J);
    EXPECT_EQ(R, spline.Evaluate(t)) << "a Jacobian request changed the value";
    CheckJacobian<K>(
        spline, t, J,
        [&](const So3Spline<K>& s) {
          return Eigen::Vector3d(LogSO3<double>(s.Evaluate(t) * R.transpose()));
        },
        "rotation");
  }
}

TYPED_TEST(So3SplineTest, AngularVelocityJacobianMatchesLeftPerturbation) {
  constexpr int K = TypeParam::value;
  const auto spline = RandomSo3Spline<K>(9, 11);
  for (Timestamp t : QueryTimes(spline.t0(), spline.end_time(), 10, 12)) {
    typename So3Spline<K>::Jacobian J;
    EXPECT_EQ(spline.AngularVelocity(t, &J), spline.AngularVelocity(t));
    CheckJacobian<K>(
        spline, t, J, [&](const So3Spline<K>& s) { return s.AngularVelocity(t); },
        "angular velocity");
  }
}

TYPED_TEST(So3SplineTest, AngularAccelerationJacobianMatchesLeftPerturbation) {
  constexpr int K = TypeParam::value;
  const auto spline = RandomSo3Spline<K>(9, 13);
  for (Timestamp t : QueryTimes(spline.t0(), spline.end_time(), 10, 14)) {
    typename So3Spline<K>::Jacobian J;
    EXPECT_EQ(spline.AngularAcceleration(t, &J), spline.AngularAcceleration(t));
    CheckJacobian<K>(
        spline, t, J, [&](const So3Spline<K>& s) { return s.AngularAcceleration(t); },
        "angular acceleration");
  }
}

// Identical control points (every relative rotation exactly zero) run the small-angle branches;
// the Jacobians must stay finite and correct there too.
TYPED_TEST(So3SplineTest, JacobiansAtRestMatchLeftPerturbation) {
  constexpr int K = TypeParam::value;
  So3Spline<K> spline{Timestamp(testing::kT0Ns), Duration(kDtNs)};
  const Eigen::Matrix3d R = ExpSO3<double>(Eigen::Vector3d(0.3, -1.2, 2.0));
  for (int i = 0; i < K + 2; ++i) spline.PushBack(R);
  for (Timestamp t : QueryTimes(spline.t0(), spline.end_time(), 5, 15)) {
    EXPECT_TRUE(RelNear(spline.Evaluate(t), R, 1e-15));
    EXPECT_TRUE(RelNear(spline.AngularVelocity(t), Eigen::Vector3d::Zero(), 1e-15));
    typename So3Spline<K>::Jacobian J;
    const Eigen::Matrix3d R_t = spline.Evaluate(t, &J);
    CheckJacobian<K>(
        spline, t, J,
        [&](const So3Spline<K>& s) {
          return Eigen::Vector3d(LogSO3<double>(s.Evaluate(t) * R_t.transpose()));
        },
        "rotation at rest");
    spline.AngularVelocity(t, &J);
    CheckJacobian<K>(
        spline, t, J, [&](const So3Spline<K>& s) { return s.AngularVelocity(t); },
        "angular velocity at rest");
    spline.AngularAcceleration(t, &J);
    CheckJacobian<K>(
        spline, t, J, [&](const So3Spline<K>& s) { return s.AngularAcceleration(t); },
        "angular acceleration at rest");
  }
}

// Time shift: d/dtau R(t + tau) in left form is the world-frame angular velocity R omega_b,
// d/dtau omega_b = alpha_b, d/dtau alpha_b = jerk_b.
TYPED_TEST(So3SplineTest, TimeShiftDerivativesMatchCentralDifferences) {
  constexpr int K = TypeParam::value;
  const auto spline = RandomSo3Spline<K>(10, 17);
  for (Timestamp t : QueryTimes(spline.t0(), spline.end_time(), 30, 18)) {
    const Timestamp t_plus = t + Duration(kStepNs);
    const Timestamp t_minus = t - Duration(kStepNs);
    Eigen::Vector3d d_rotation;
    const Eigen::Matrix3d R = spline.Evaluate(t, nullptr, &d_rotation);
    EXPECT_EQ(R, spline.Evaluate(t));
    const Eigen::Vector3d world_numeric =
        LogSO3<double>(spline.Evaluate(t_plus) * spline.Evaluate(t_minus).transpose()) /
        (2.0 * kStepS);
    EXPECT_TRUE(RelNear(d_rotation, world_numeric, kRelTol));

    Eigen::Vector3d d_omega;
    EXPECT_EQ(spline.AngularVelocity(t, nullptr, &d_omega), spline.AngularVelocity(t));
    const Eigen::Vector3d omega_numeric =
        (spline.AngularVelocity(t_plus) - spline.AngularVelocity(t_minus)) / (2.0 * kStepS);
    EXPECT_TRUE(RelNear(d_omega, omega_numeric, kRelTol));

    Eigen::Vector3d d_alpha;
    EXPECT_EQ(spline.AngularAcceleration(t, nullptr, &d_alpha), spline.AngularAcceleration(t));
    const Eigen::Vector3d alpha_numeric =
        (spline.AngularAcceleration(t_plus) - spline.AngularAcceleration(t_minus)) / (2.0 * kStepS);
    EXPECT_TRUE(RelNear(d_alpha, alpha_numeric, kRelTol));
  }
}

// Sliding the window changes only the ends: remaining control points, their cached relative
// rotations and every query they alone support stay bit-identical.
TYPED_TEST(So3SplineTest, SlidingWindowLeavesUntouchedPartBitIdentical) {
  constexpr int K = TypeParam::value;
  const auto original = RandomSo3Spline<K>(12, 19);
  auto window = original;
  window.PushBack(ExpSO3<double>(Eigen::Vector3d(0.1, 0.2, 0.3)) * original.knots().back());
  window.PopFront();
  window.PopFront();
  window.PopFront();
  EXPECT_EQ(window.t0(), original.t0() + 3 * Duration(kDtNs));
  ASSERT_EQ(window.num_knots(), original.num_knots() - 2);
  for (std::size_t i = 0; i + 1 < window.num_knots(); ++i) {
    EXPECT_EQ(window.knot(i), original.knot(i + 3)) << i;
    if (i + 2 < window.num_knots()) {
      EXPECT_EQ(window.relative_rotation(i), original.relative_rotation(i + 3)) << i;
    }
  }
  for (Timestamp t : QueryTimes(window.t0(), original.end_time(), 50, 20)) {
    const So3Kinematics<double> a = window.template Kinematics<3>(t);
    const So3Kinematics<double> b = original.template Kinematics<3>(t);
    EXPECT_EQ(a.R_wb, b.R_wb);
    EXPECT_EQ(a.omega_b, b.omega_b);
    EXPECT_EQ(a.alpha_b, b.alpha_b);
    EXPECT_EQ(a.jerk_b, b.jerk_b);
  }
  EXPECT_EQ(window.end_time(), original.end_time() + Duration(kDtNs));
  window.PopBack();
  EXPECT_EQ(window.end_time(), original.end_time());
}

// SetKnot refreshes the cached relative rotations: the result equals a spline built from scratch.
TYPED_TEST(So3SplineTest, SetKnotMatchesRebuiltSpline) {
  constexpr int K = TypeParam::value;
  auto spline = RandomSo3Spline<K>(10, 21);
  const Eigen::Matrix3d R_new = ExpSO3<double>(Eigen::Vector3d(-0.4, 0.9, 0.2)) * spline.knot(4);
  spline.SetKnot(4, R_new);
  So3Spline<K> rebuilt(spline.t0(), spline.dt());
  for (const Eigen::Matrix3d& R : spline.knots()) rebuilt.PushBack(R);
  for (Timestamp t : QueryTimes(spline.t0(), spline.end_time(), 30, 22)) {
    EXPECT_EQ(spline.template Kinematics<2>(t).R_wb, rebuilt.template Kinematics<2>(t).R_wb);
    EXPECT_EQ(spline.template Kinematics<2>(t).alpha_b, rebuilt.template Kinematics<2>(t).alpha_b);
  }
}

}  // namespace
}  // namespace radcal::spline
