#include "radcal/online/chi_square.hpp"

#include <cassert>
#include <cmath>
#include <limits>

namespace radcal::online {
namespace {

constexpr int kMaxTerms = 500;
constexpr double kEpsilon = 1e-15;

// P(a, x) by the series e^-x x^a / Gamma(a + 1) sum_n x^n / ((a + 1) ... (a + n)), for x < a + 1.
double LowerGammaSeries(double a, double x) {
  double term = 1.0 / a;
  double sum = term;
  for (int n = 1; n < kMaxTerms; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * kEpsilon) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Q(a, x) = 1 - P(a, x) by its continued fraction (modified Lentz), for x >= a + 1.
double UpperGammaFraction(double a, double x) {
  constexpr double kTiny = std::numeric_limits<double>::min() / kEpsilon;
  double b = x + 1.0 - a;
  double c = 1.0 / kTiny;
  double d = 1.0 / b;
  double h = d;
  for (int n = 1; n < kMaxTerms; ++n) {
    const double an = -n * (n - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < kEpsilon) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

}  // namespace

double ChiSquareCdf(double x, int dof) {
  assert(dof >= 1);
  if (!(x > 0.0)) return 0.0;
  if (std::isinf(x)) return 1.0;
  const double a = 0.5 * dof;
  const double half = 0.5 * x;
  return half < a + 1.0 ? LowerGammaSeries(a, half) : 1.0 - UpperGammaFraction(a, half);
}

double ChiSquareQuantile(double p, int dof) {
  assert(dof >= 1 && p > 0.0 && p < 1.0);
  double low = 0.0;
  double high = static_cast<double>(dof) + 10.0;
  while (ChiSquareCdf(high, dof) < p) {
    low = high;
    high *= 2.0;
  }
  for (int i = 0; i < 200 && high - low > 1e-12 * high; ++i) {
    const double middle = 0.5 * (low + high);
    (ChiSquareCdf(middle, dof) < p ? low : high) = middle;
  }
  return 0.5 * (low + high);
}

}  // namespace radcal::online
