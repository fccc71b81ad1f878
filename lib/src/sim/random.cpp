#include "radcal/sim/random.hpp"

#include <Eigen/Geometry>
#include <cassert>
#include <cmath>
#include <numbers>

namespace radcal::sim {
namespace {

// SplitMix64 finaliser (Steele, Lea, Flood 2014): decorrelates nearby seeds and stream ids.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

}  // namespace

Random::Random(std::uint64_t seed) : seed_(seed), engine_(Mix(seed)) {}

Random Random::Fork(std::uint64_t stream_id) const {
  return Random(Mix(seed_) ^ Mix(~stream_id));
}

double Random::Uniform01() {
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double Random::Uniform(double lo, double hi) {
  return lo + (hi - lo) * Uniform01();
}

double Random::LogUniform(double lo, double hi) {
  assert(lo > 0.0 && hi >= lo);
  return lo * std::exp(std::log(hi / lo) * Uniform01());
}

double Random::Gaussian(double sigma) {
  // u1 in (0, 1] so that the logarithm is finite.
  const double u1 = static_cast<double>((engine_() >> 11) + 1) * 0x1.0p-53;
  const double u2 = Uniform01();
  return sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

Eigen::Vector3d Random::Gaussian3(double sigma) {
  const double x = Gaussian(sigma);
  const double y = Gaussian(sigma);
  const double z = Gaussian(sigma);
  return {x, y, z};
}

std::size_t Random::Index(std::size_t n) {
  assert(n > 0);
  const auto i = static_cast<std::size_t>(Uniform01() * static_cast<double>(n));
  return i < n ? i : n - 1;
}

bool Random::Bernoulli(double p) {
  return Uniform01() < p;
}

double Random::Sign() {
  return Uniform01() < 0.5 ? -1.0 : 1.0;
}

Eigen::Matrix3d Random::Rotation() {
  // Shoemake, "Uniform random rotations", Graphics Gems III (1992).
  const double u1 = Uniform01();
  const double u2 = Uniform01();
  const double u3 = Uniform01();
  const double a = std::sqrt(1.0 - u1);
  const double b = std::sqrt(u1);
  const double two_pi = 2.0 * std::numbers::pi;
  const Eigen::Quaterniond q(b * std::cos(two_pi * u3), a * std::sin(two_pi * u2),
                             a * std::cos(two_pi * u2), b * std::sin(two_pi * u3));
  return q.normalized().toRotationMatrix();
}

Eigen::Vector3d Random::UnitVector() {
  for (;;) {
    const Eigen::Vector3d g = Gaussian3(1.0);
    const double n = g.norm();
    if (n > 1e-6) return g / n;
  }
}

}  // namespace radcal::sim
