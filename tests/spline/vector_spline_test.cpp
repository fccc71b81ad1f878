#include "radcal/spline/vector_spline.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <array>
#include <type_traits>

#include "spline_test_support.hpp"

namespace radcal::spline {
namespace {

using testing::kDtNs;
using testing::kRelTol;
using testing::kStepNs;
using testing::kStepS;
using testing::QueryTimes;
using testing::RandomVectorSpline;
using testing::RelNear;

template <typename OrderT>
class VectorSplineTest : public ::testing::Test {};
TYPED_TEST_SUITE(VectorSplineTest, testing::Orders);

// The value is the cumulative form of thesis eq. 2.36, p_s + sum_j lambda_j (p_{s+j} - p_{s+j-1}),
// written out here independently of the spline's non-cumulative evaluation.
TYPED_TEST(VectorSplineTest, ValueEqualsCumulativeForm) {
  constexpr int K = TypeParam::value;
  const auto spline = RandomVectorSpline<3, K>(12, 1);
  for (Timestamp t : QueryTimes(spline.t0(), spline.end_time(), 50, 2)) {
    const SegmentPosition seg = spline.grid().Locate(t);
    std::array<double, K> lambda;
    SplineBasis<K>::template Weights<0, true>(seg.u, 1.0, lambda.data());
    Eigen::Vector3d expected = spline.knot(seg.index);
    for (int j = 1; j < K; ++j) {
      expected += lambda[j] * (spline.knot(seg.index + j) - spline.knot(seg.index + j - 1));
    }
    EXPECT_TRUE(RelNear(spline.Value(t), expected, 1e-14));
  }
}

// Each derivative D = 1 .. K-1 against a central difference of derivative D-1 in time.
TYPED_TEST(VectorSplineTest, DerivativesMatchCentralDifferencesInTime) {
  constexpr int K = TypeParam::value;
  const auto spline = RandomVectorSpline<3, K>(12, 3);
  auto check = [&](auto derivative_tag) {
    constexpr int D = decltype(derivative_tag)::value;
    for (Timestamp t : QueryTimes(spline.t0(), spline.end_time(), 50, 4)) {
      const Eigen::Vector3d numeric = (spline.template Evaluate<D - 1>(t + Duration(kStepNs)) -
                                       spline.template Evaluate<D - 1>(t - Duration(kStepNs))) /
                                      (2.0 * kStepS);
      EXPECT_TRUE(RelNear(spline.template Evaluate<D>(t), numeric, kRelTol)) << "D " << D;
    }
  };
  check(std::integral_constant<int, 1>{});
  check(std::integral_constant<int, 2>{});
  check(std::integral_constant<int, K - 1>{});
}

// The curve is linear in the control points: each Jacobian weight is the exact sensitivity to
// the corresponding control point, and control points outside the support do not matter.
TYPED_TEST(VectorSplineTest, JacobianWeightsMatchPerturbedControlPoints) {
  constexpr int K = TypeParam::value;
  const auto spline = RandomVectorSpline<3, K>(10, 5);
  constexpr double kEps = 1e-6;
  auto check = [&](auto derivative_tag) {
    constexpr int D = decltype(derivative_tag)::value;
    for (Timestamp t : QueryTimes(spline.t0(), spline.end_time(), 20, 6)) {
      typename VectorSpline<3, K>::Jacobian J;
      const Eigen::Vector3d value = spline.template Evaluate<D>(t, &J);
      EXPECT_EQ(value, spline.template Evaluate<D>(t)) << "a Jacobian request changed the value";
      EXPECT_EQ(J.start_idx, spline.grid().Locate(t).index);
      for (std::size_t i = 0; i < spline.num_knots(); ++i) {
        Eigen::Matrix3d numeric;
        for (int c = 0; c < 3; ++c) {
          auto plus = spline;
          auto minus = spline;
          plus.SetKnot(i, spline.knot(i) + kEps * Eigen::Vector3d::Unit(c));
          minus.SetKnot(i, spline.knot(i) - kEps * Eigen::Vector3d::Unit(c));
          numeric.col(c) =
              (plus.template Evaluate<D>(t) - minus.template Evaluate<D>(t)) / (2.0 * kEps);
        }
        const bool supporting = i >= J.start_idx && i < J.start_idx + K;
        const double weight = supporting ? J.weight[i - J.start_idx] : 0.0;
        EXPECT_TRUE(
            RelNear(Eigen::Matrix3d(weight * Eigen::Matrix3d::Identity()), numeric, kRelTol))
            << "D " << D << " knot " << i;
      }
    }
  };
  check(std::integral_constant<int, 0>{});
  check(std::integral_constant<int, 1>{});
  check(std::integral_constant<int, 2>{});
}

// d/dtau of the D-th derivative at t + tau is the (D+1)-th derivative, checked against a central
// difference in tau.
TYPED_TEST(VectorSplineTest, TimeShiftDerivativesMatchCentralDifferences) {
  constexpr int K = TypeParam::value;
  const auto spline = RandomVectorSpline<3, K>(10, 7);
  auto check = [&](auto derivative_tag) {
    constexpr int D = decltype(derivative_tag)::value;
    for (Timestamp t : QueryTimes(spline.t0(), spline.end_time(), 30, 8)) {
      Eigen::Vector3d d_dtau;
      const Eigen::Vector3d value = spline.template Evaluate<D>(t, nullptr, &d_dtau);
      EXPECT_EQ(value, spline.template Evaluate<D>(t));
      const Eigen::Vector3d numeric = (spline.template Evaluate<D>(t + Duration(kStepNs)) -
                                       spline.template Evaluate<D>(t - Duration(kStepNs))) /
                                      (2.0 * kStepS);
      EXPECT_TRUE(RelNear(d_dtau, numeric, kRelTol)) << "D " << D;
    }
  };
  check(std::integral_constant<int, 0>{});
  check(std::integral_constant<int, 1>{});
  check(std::integral_constant<int, K - 2>{});
}

TYPED_TEST(VectorSplineTest, DomainIsHalfOpenAndGrowsWithKnots) {
  constexpr int K = TypeParam::value;
  VectorSpline<3, K> spline{Timestamp(testing::kT0Ns), Duration(kDtNs)};
  for (int i = 0; i < K - 1; ++i) spline.PushBack(Eigen::Vector3d::Zero());
  EXPECT_EQ(spline.num_segments(), 0u);
  EXPECT_FALSE(spline.Contains(spline.t0()));
  spline.PushBack(Eigen::Vector3d::Zero());
  EXPECT_EQ(spline.num_segments(), 1u);
  EXPECT_EQ(spline.end_time(), spline.t0() + Duration(kDtNs));
  EXPECT_TRUE(spline.Contains(spline.t0()));
  EXPECT_TRUE(spline.Contains(spline.end_time() - Duration(1)));
  EXPECT_FALSE(spline.Contains(spline.end_time()));
  EXPECT_FALSE(spline.Contains(spline.t0() - Duration(1)));
}

// Sliding the window (append at the end, drop at the front) leaves the remaining control points
// and every query that they alone support bit-identical.
TYPED_TEST(VectorSplineTest, SlidingWindowLeavesUntouchedPartBitIdentical) {
  constexpr int K = TypeParam::value;
  const auto original = RandomVectorSpline<3, K>(12, 9);
  auto window = original;
  window.PushBack(Eigen::Vector3d(5.0, -4.0, 3.0));
  window.PopFront();
  window.PopFront();
  EXPECT_EQ(window.t0(), original.t0() + 2 * Duration(kDtNs));
  EXPECT_EQ(window.num_knots(), original.num_knots() - 1);
  for (std::size_t i = 0; i + 1 < window.num_knots(); ++i) {
    EXPECT_EQ(window.knot(i), original.knot(i + 2)) << i;
  }
  for (Timestamp t : QueryTimes(window.t0(), original.end_time(), 50, 10)) {
    EXPECT_EQ(window.Value(t), original.Value(t));
    EXPECT_EQ(window.FirstDerivative(t), original.FirstDerivative(t));
    EXPECT_EQ(window.SecondDerivative(t), original.SecondDerivative(t));
  }
  // The appended control point extends the domain by one segment.
  EXPECT_EQ(window.end_time(), original.end_time() + Duration(kDtNs));
}

// R^N with N != 3 works the same way.
TEST(VectorSpline, SixDimensionalSplineDerivative) {
  const auto spline = RandomVectorSpline<6, 4>(8, 11);
  for (Timestamp t : QueryTimes(spline.t0(), spline.end_time(), 20, 12)) {
    const Eigen::Matrix<double, 6, 1> numeric =
        (spline.Value(t + Duration(kStepNs)) - spline.Value(t - Duration(kStepNs))) /
        (2.0 * kStepS);
    EXPECT_TRUE(RelNear(spline.FirstDerivative(t), numeric, kRelTol));
  }
}

}  // namespace
}  // namespace radcal::spline
