// SplineBasis: the polynomial basis of a uniform B-spline of order K (degree K - 1).
//
// On a uniform knot grid every segment looks the same once time is normalised to u in [0, 1), so
// the K basis functions that are non-zero on a segment are fixed polynomials in u. They are written
// as a K x K matrix M whose row j holds the coefficients (of 1, u, u^2, ..., u^(K-1)) of the weight
// of the j-th supporting control point (thesis eq. 2.35, Qin 1998):
//
//   p(u) = sum_j B_j(u) p_j,        B_j(u) = sum_n M(j, n) u^n.
//
// The cumulative form (thesis eq. 2.33-2.34) rewrites the same curve through the differences of
// consecutive control points, p(u) = p_0 + sum_{j>=1} lambda_j(u) (p_j - p_{j-1}), with
// lambda_j = sum_{s>=j} B_s. Only the cumulative form generalises to Lie groups (each difference
// becomes a relative rotation, see So3Spline), which is why both matrices are here. lambda_0 = 1
// always.
//
// Time derivatives come from differentiating the monomials: d^D/du^D u^n = n!/(n-D)! u^(n-D), and
// d/dt = (1/dt) d/du. The matrices are computed at compile time from the closed form; nothing is
// tabulated by hand.
#pragma once

#include <array>
#include <cstdint>

namespace radcal::spline {

namespace detail {

constexpr double Binomial(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  double r = 1.0;
  for (int i = 1; i <= k; ++i) r = r * static_cast<double>(n - k + i) / static_cast<double>(i);
  return r;
}
constexpr double Factorial(int n) {
  double r = 1.0;
  for (int i = 2; i <= n; ++i) r *= static_cast<double>(i);
  return r;
}
// Integer power with 0^0 = 1, which the closed form relies on.
constexpr double IntPow(int base, int exponent) {
  double r = 1.0;
  for (int i = 0; i < exponent; ++i) r *= static_cast<double>(base);
  return r;
}

}  // namespace detail

template <int K>
class SplineBasis {
  static_assert(K >= 2, "a B-spline needs at least order 2");

 public:
  using Matrix = std::array<std::array<double, K>, K>;

  static constexpr int kOrder = K;
  static constexpr int kDegree = K - 1;

  /// Row j: coefficients of the weight of control point j in 1, u, ..., u^(K-1) (thesis eq. 2.35).
  static constexpr Matrix kBlending = [] {
    Matrix m{};
    for (int j = 0; j < K; ++j) {
      for (int n = 0; n < K; ++n) {
        double sum = 0.0;
        for (int l = j; l < K; ++l) {
          const double sign = ((l - j) % 2 == 0) ? 1.0 : -1.0;
          sum += sign * detail::Binomial(K, l - j) * detail::IntPow(K - 1 - l, K - 1 - n);
        }
        m[j][n] = detail::Binomial(K - 1, n) * sum / detail::Factorial(K - 1);
      }
    }
    return m;
  }();

  /// Row j: coefficients of lambda_j = sum_{s >= j} B_s (thesis eq. 2.34); row 0 is the constant 1.
  static constexpr Matrix kCumulative = [] {
    Matrix m{};
    for (int j = 0; j < K; ++j) {
      for (int n = 0; n < K; ++n) {
        for (int s = j; s < K; ++s) m[j][n] += kBlending[s][n];
      }
    }
    return m;
  }();

  /// Row D: coefficient of u^(n-D) in the D-th derivative of u^n, that is n!/(n-D)! (0 for n < D).
  static constexpr Matrix kBaseCoefficients = [] {
    Matrix m{};
    for (int d = 0; d < K; ++d) {
      for (int n = d; n < K; ++n) {
        double c = 1.0;
        for (int i = 0; i < d; ++i) c *= static_cast<double>(n - i);
        m[d][n] = c;
      }
    }
    return m;
  }();

  /// Derivative-D weights of the K supporting control points at normalised time u, in units of
  /// 1/s^D for inv_dt_s = 1/dt (seconds). Cumulative selects lambda_j instead of B_j. D may be K or
  /// more: the result is then zero, which is the derivative inside a segment.
  /// T is double or ceres::Jet, so the derivative with respect to u (a time shift) flows through.
  template <int D, bool Cumulative, typename T>
  static void Weights(const T& u, double inv_dt_s, T* weights) {
    static_assert(D >= 0);
    const Matrix& m = Cumulative ? kCumulative : kBlending;
    if constexpr (D >= K) {
      for (int j = 0; j < K; ++j) weights[j] = T(0.0);
    } else {
      // Powers of u for the monomials that survive D derivatives; the scale carries d/dt = d/du /
      // dt.
      std::array<T, K - D> powers;
      powers[0] = T(1.0);
      for (int i = 1; i < K - D; ++i) powers[i] = powers[i - 1] * u;
      double scale = 1.0;
      for (int i = 0; i < D; ++i) scale *= inv_dt_s;
      for (int j = 0; j < K; ++j) {
        T sum = T(0.0);
        for (int n = D; n < K; ++n) {
          sum += (m[j][n] * kBaseCoefficients[D][n] * scale) * powers[n - D];
        }
        weights[j] = sum;
      }
    }
  }
};

}  // namespace radcal::spline
