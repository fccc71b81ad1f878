// Shared test vocabulary for the geometry module: the scalar types every group test runs on, the
// named singular samples, conversion of any scalar to double for comparison, and a matrix
// comparison that prints both matrices when it fails.
#pragma once

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace radcal::geometry::testing {

using Jet3 = ceres::Jet<double, 3>;
using ScalarTypes = ::testing::Types<double, float, Jet3>;

inline constexpr double kPi = std::numbers::pi;

/// Unit roundoff of the scalar that carries the value (a Jet's value is a double).
template <typename T>
constexpr double Eps() {
  if constexpr (std::is_same_v<T, float>) {
    return static_cast<double>(std::numeric_limits<float>::epsilon());
  } else {
    return std::numeric_limits<double>::epsilon();
  }
}

// Tolerance model for the typed tests. Every output entry is a short chain of about ten roundings
// on O(1) quantities (angles up to pi, unit quaternions, metre-scale translations), so its
// absolute error is a small multiple of eps; 64 eps leaves room for that chain and for the
// comparison's own arithmetic. float gets the same formula with its own eps (1.2e-7 instead of
// 2.2e-16), which is why its tolerances are ~5e8 times looser: the algorithms are the same, the
// roundoff is not.
template <typename T>
double Tol() {
  return 64.0 * Eps<T>();
}

template <typename T>
Eigen::Matrix<T, 3, 1> Cast(const Eigen::Vector3d& v) {
  return v.cast<T>();
}

inline double Value(double x) {
  return x;
}
inline double Value(float x) {
  return static_cast<double>(x);
}
template <int N>
double Value(const ceres::Jet<double, N>& x) {
  return x.a;
}

template <typename Derived>
Eigen::MatrixXd Values(const Eigen::MatrixBase<Derived>& m) {
  Eigen::MatrixXd out(m.rows(), m.cols());
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) out(r, c) = Value(m(r, c));
  }
  return out;
}

/// Passes when max |a - b| <= tol; on failure prints both matrices and their difference.
template <typename A, typename B>
::testing::AssertionResult MatrixNear(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                      double tol) {
  const Eigen::MatrixXd da = Values(a);
  const Eigen::MatrixXd db = Values(b);
  if (da.rows() != db.rows() || da.cols() != db.cols()) {
    return ::testing::AssertionFailure() << "shape mismatch";
  }
  const double err = (da - db).cwiseAbs().maxCoeff();
  if (err <= tol) return ::testing::AssertionSuccess();
  const Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", "\n", "  [", "]");
  std::ostringstream msg;
  msg << "max abs difference " << err << " > tolerance " << tol << "\nfirst:\n"
      << da.format(fmt) << "\nsecond:\n"
      << db.format(fmt) << "\ndifference:\n"
      << (da - db).format(fmt);
  return ::testing::AssertionFailure() << msg.str();
}

/// A named rotation vector. Names say which singular regime the sample probes.
struct Sample {
  std::string name;
  Eigen::Vector3d phi;
};

/// theta = 0, 1e-8, 1e-5, pi - 1e-6 and pi along the coordinate axes and one oblique axis, the
/// two sides of the series switch (theta^2 = 1e-6) and of the SE(3) Q-block switch
/// (theta^2 = 1e-2), and random rotations with theta uniform in (0, pi).
inline std::vector<Sample> RotationSamples() {
  const std::vector<std::pair<std::string, Eigen::Vector3d>> axes = {
      {"x", Eigen::Vector3d::UnitX()},
      {"y", Eigen::Vector3d::UnitY()},
      {"z", Eigen::Vector3d::UnitZ()},
      {"oblique", Eigen::Vector3d(0.3, -0.5, 0.8).normalized()}};
  const std::vector<std::pair<std::string, double>> angles = {{"theta=0", 0.0},
                                                              {"theta=1e-8", 1e-8},
                                                              {"theta=1e-5", 1e-5},
                                                              {"theta=0.999e-3", 0.999e-3},
                                                              {"theta=1.001e-3", 1.001e-3},
                                                              {"theta=0.0999", 0.0999},
                                                              {"theta=0.1001", 0.1001},
                                                              {"theta=pi-1e-6", kPi - 1e-6},
                                                              {"theta=pi", kPi}};
  std::vector<Sample> samples;
  for (const auto& [angle_name, theta] : angles) {
    for (const auto& [axis_name, axis] : axes) {
      samples.push_back({angle_name + " axis=" + axis_name, theta * axis});
    }
  }
  std::mt19937 rng(20250101);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, kPi);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d axis =
        Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    samples.push_back({"random " + std::to_string(i), uniform(rng) * axis});
  }
  return samples;
}

/// True for samples on which Log has a unique answer that a round trip must reproduce exactly:
/// at theta = pi both +-phi are valid, and in float a vector at pi - 1e-6 may round past pi.
template <typename T>
bool LogIsUnique(const Eigen::Vector3d& phi) {
  return phi.norm() < kPi - 1e3 * Eps<T>();
}

/// A translation to pair with a rotation sample, metres; deterministic per sample index.
inline Eigen::Vector3d TranslationFor(std::size_t index) {
  const double k = static_cast<double>(index);
  return Eigen::Vector3d(std::sin(1.3 * k) * 2.0, std::cos(0.7 * k) - 0.5, 0.25 * k - 1.0);
}

}  // namespace radcal::geometry::testing
