// Shared test vocabulary for the spline module: reproducible random trajectories, a matrix
// comparison that prints both matrices on failure, and the orders every spline test runs on.
//
// Tolerance model for the finite-difference checks. A central difference with step h of a smooth
// f has truncation error <= h^2/6 max|f'''| and rounding error ~ eps max|f| / h. The test
// trajectories have knot spacing dt = 0.1 s and relative rotations / control point steps of
// order 1, so the k-th time derivative is of order 1/dt^k; with h = 1e-5 s both errors stay below
// 1e-6 of the derivative's own scale, which is the bound the tests assert (relative to
// 1 + max|analytic|). For Jacobians with respect to control points, the step is 1e-6 rad or m on
// quantities of order 1/dt^k, giving the same relative bound.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <sstream>

#include "radcal/core/time.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/spline/so3_spline.hpp"
#include "radcal/spline/vector_spline.hpp"

namespace radcal::spline::testing {

template <int K>
struct Order {
  static constexpr int value = K;
};
using Orders = ::testing::Types<Order<4>, Order<5>>;

inline constexpr std::int64_t kDtNs = 100'000'000;                // 0.1 s
inline constexpr std::int64_t kT0Ns = 1'700'000'000'000'000'000;  // a Unix-epoch stamp
inline constexpr std::int64_t kStepNs = 10'000;                   // h = 1e-5 s for time differences
inline constexpr double kStepS = 1e-5;
inline constexpr double kRelTol = 1e-6;

/// Passes when max |a - b| <= tol * (1 + max|a|); on failure prints both matrices.
template <typename A, typename B>
::testing::AssertionResult RelNear(const Eigen::MatrixBase<A>& analytic,
                                   const Eigen::MatrixBase<B>& numeric, double tol) {
  const Eigen::MatrixXd a = analytic.template cast<double>();
  const Eigen::MatrixXd b = numeric.template cast<double>();
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "shape mismatch";
  }
  const double scale = 1.0 + a.cwiseAbs().maxCoeff();
  const double err = (a - b).cwiseAbs().maxCoeff();
  if (err <= tol * scale) return ::testing::AssertionSuccess();
  const Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", "\n", "  [", "]");
  std::ostringstream msg;
  msg << "max abs difference " << err << " > " << tol << " * " << scale << "\nanalytic:\n"
      << a.format(fmt) << "\nnumeric:\n"
      << b.format(fmt) << "\ndifference:\n"
      << (a - b).format(fmt);
  return ::testing::AssertionFailure() << msg.str();
}

/// Rotation control points: a random walk with steps of up to ~0.8 rad per knot, starting at a
/// random orientation, so every relative rotation is far from both 0 and pi.
template <int K>
So3Spline<K> RandomSo3Spline(int num_knots, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  auto random_vector = [&] { return Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng)); };
  So3Spline<K> spline{Timestamp(kT0Ns), Duration(kDtNs)};
  Eigen::Matrix3d R = geometry::ExpSO3<double>(3.0 * random_vector());
  for (int i = 0; i < num_knots; ++i) {
    spline.PushBack(R);
    R = R * geometry::ExpSO3<double>(0.45 * random_vector());
  }
  return spline;
}

template <int N, int K>
VectorSpline<N, K> RandomVectorSpline(int num_knots, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  VectorSpline<N, K> spline{Timestamp(kT0Ns), Duration(kDtNs)};
  for (int i = 0; i < num_knots; ++i) {
    Eigen::Matrix<double, N, 1> p;
    for (int d = 0; d < N; ++d) p(d) = uniform(rng);
    spline.PushBack(p);
  }
  return spline;
}

/// Query times spread over the domain, each at least 2 h away from a knot so that central
/// differences never straddle a segment boundary (where the highest derivative jumps).
inline std::vector<Timestamp> QueryTimes(Timestamp t0, Timestamp end, int count, unsigned seed) {
  std::mt19937 rng(seed);
  const std::int64_t span = end.ns() - t0.ns();
  std::uniform_int_distribution<std::int64_t> pick(0, span - 1);
  std::vector<Timestamp> times;
  while (static_cast<int>(times.size()) < count) {
    const std::int64_t offset = pick(rng);
    const std::int64_t in_segment = offset % kDtNs;
    if (in_segment < 2 * kStepNs || in_segment > kDtNs - 2 * kStepNs) continue;
    times.emplace_back(t0.ns() + offset);
  }
  return times;
}

}  // namespace radcal::spline::testing
