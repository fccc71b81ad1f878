#include "radcal/spline/spline_basis.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <type_traits>

namespace radcal::spline {
namespace {

// The cubic (order 4) uniform B-spline matrix, as printed by Qin 1998 and Sommer et al. 2020,
// with rows = control points and columns = powers of u.
TEST(SplineBasis, Order4MatchesTheTextbookMatrices) {
  constexpr double kBlending[4][4] = {{1, -3, 3, -1}, {4, 0, -6, 3}, {1, 3, 3, -3}, {0, 0, 0, 1}};
  constexpr double kCumulative[4][4] = {{6, 0, 0, 0}, {5, 3, -3, 1}, {1, 3, 3, -2}, {0, 0, 0, 1}};
  for (int j = 0; j < 4; ++j) {
    for (int n = 0; n < 4; ++n) {
      EXPECT_NEAR(SplineBasis<4>::kBlending[j][n], kBlending[j][n] / 6.0, 1e-15) << j << "," << n;
      EXPECT_NEAR(SplineBasis<4>::kCumulative[j][n], kCumulative[j][n] / 6.0, 1e-15)
          << j << "," << n;
    }
  }
}

TEST(SplineBasis, BaseCoefficientsAreFallingFactorials) {
  // Row d, column n: n! / (n - d)!  (the d-th derivative of u^n at u = 1).
  constexpr double kExpected[5][5] = {
      {1, 1, 1, 1, 1}, {0, 1, 2, 3, 4}, {0, 0, 2, 6, 12}, {0, 0, 0, 6, 24}, {0, 0, 0, 0, 24}};
  for (int d = 0; d < 5; ++d) {
    for (int n = 0; n < 5; ++n) EXPECT_EQ(SplineBasis<5>::kBaseCoefficients[d][n], kExpected[d][n]);
  }
}

template <typename OrderT>
class SplineBasisTyped : public ::testing::Test {};
template <int K>
struct Order {
  static constexpr int value = K;
};
using Orders = ::testing::Types<Order<4>, Order<5>, Order<6>>;
TYPED_TEST_SUITE(SplineBasisTyped, Orders);

// Partition of unity and non-negativity hold for every u in [0, 1]; the cumulative weight of
// knot 0 is 1 and the others decrease along the knots (they are tail sums of the B_j).
TYPED_TEST(SplineBasisTyped, WeightsArePartitionOfUnityAndCumulativeSums) {
  constexpr int K = TypeParam::value;
  for (int i = 0; i <= 100; ++i) {
    const double u = i / 100.0;
    std::array<double, K> b;
    std::array<double, K> lambda;
    SplineBasis<K>::template Weights<0, false>(u, 1.0, b.data());
    SplineBasis<K>::template Weights<0, true>(u, 1.0, lambda.data());
    double sum = 0.0;
    for (int j = 0; j < K; ++j) {
      EXPECT_GE(b[j], -1e-15);
      sum += b[j];
    }
    EXPECT_NEAR(sum, 1.0, 1e-14);
    EXPECT_NEAR(lambda[0], 1.0, 1e-14);
    for (int j = 0; j < K; ++j) {
      double tail = 0.0;
      for (int s = j; s < K; ++s) tail += b[s];
      EXPECT_NEAR(lambda[j], tail, 1e-14) << "u " << u << " j " << j;
    }
  }
}

// C^(K-2) continuity: the end of one segment (u = 1, control points s..s+K-1) equals the start of
// the next (u = 0, control points s+1..s+K), for the value and the first K-2 derivatives.
TYPED_TEST(SplineBasisTyped, SegmentsJoinWithKMinus2ContinuousDerivatives) {
  constexpr int K = TypeParam::value;
  auto check = [](auto derivative_tag) {
    constexpr int D = decltype(derivative_tag)::value;
    std::array<double, K> at_end;
    std::array<double, K> at_start;
    SplineBasis<K>::template Weights<D, false>(1.0, 1.0, at_end.data());
    SplineBasis<K>::template Weights<D, false>(0.0, 1.0, at_start.data());
    EXPECT_NEAR(at_end[0], 0.0, 1e-13) << "derivative " << D;
    for (int j = 1; j < K; ++j)
      EXPECT_NEAR(at_end[j], at_start[j - 1], 1e-13) << "derivative " << D;
    EXPECT_NEAR(at_start[K - 1], 0.0, 1e-13) << "derivative " << D;
  };
  check(std::integral_constant<int, 0>{});
  check(std::integral_constant<int, 1>{});
  check(std::integral_constant<int, K - 2>{});
}

// Derivative weights against central differences of the weights one order lower, including the
// scaling by 1/dt per derivative. The weights are polynomials of degree <= K-1 with coefficients
// below 10 / dt^D; with h = 1e-6 the truncation error is ~h^2 and the rounding ~1e-16/h, so 1e-7
// relative bounds both.
TYPED_TEST(SplineBasisTyped, DerivativeWeightsMatchCentralDifferences) {
  constexpr int K = TypeParam::value;
  constexpr double kInvDt = 1.0 / 0.05;
  constexpr double kH = 1e-6;  // in u
  auto check = [&](auto derivative_tag) {
    constexpr int D = decltype(derivative_tag)::value;
    for (double u : {0.1, 0.37, 0.5, 0.93}) {
      std::array<double, K> analytic, plus, minus;
      SplineBasis<K>::template Weights<D, false>(u, kInvDt, analytic.data());
      SplineBasis<K>::template Weights<D - 1, false>(u + kH, kInvDt, plus.data());
      SplineBasis<K>::template Weights<D - 1, false>(u - kH, kInvDt, minus.data());
      for (int j = 0; j < K; ++j) {
        const double numeric = (plus[j] - minus[j]) / (2.0 * kH) * kInvDt;
        EXPECT_NEAR(analytic[j], numeric, 1e-7 * (1.0 + std::abs(analytic[j])))
            << "D " << D << " u " << u << " j " << j;
      }
    }
  };
  check(std::integral_constant<int, 1>{});
  check(std::integral_constant<int, 2>{});
  check(std::integral_constant<int, K - 1>{});
}

TEST(SplineBasis, DerivativesBeyondTheDegreeAreZero) {
  std::array<double, 4> w;
  SplineBasis<4>::Weights<4, true>(0.3, 10.0, w.data());
  for (double x : w) EXPECT_EQ(x, 0.0);
}

}  // namespace
}  // namespace radcal::spline
