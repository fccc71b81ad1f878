// Random: the one source of randomness in the simulator, reproducible bit for bit on any platform.
//
// A simulated scenario is a test fixture: the same seed must give the same radar frames and camera
// poses on every compiler and standard library, or a regression that shows up on one machine cannot
// be replayed on another. std::mt19937_64 is specified exactly by the standard, but the
// distributions (std::normal_distribution, std::uniform_real_distribution) are not, and libstdc++
// and libc++ give different numbers for the same engine state. So only the raw engine is used, and
// every distribution is written here: uniforms from the top 53 bits of one draw, Gaussians by the
// Box-Muller transform (two uniforms per sample, no cached second value, so the stream position
// never depends on how many Gaussians were drawn before), uniform rotations by Shoemake's method.
//
// Components of a scenario (trajectory, scene, radar, camera, ...) draw from their own stream,
// forked from the scenario seed by a fixed stream id. Changing, say, the outlier fraction therefore
// changes the radar points only, never the trajectory or the scene.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <random>

namespace radcal::sim {

class Random {
 public:
  explicit Random(std::uint64_t seed);

  /// An independent stream derived from this generator's seed and `stream_id` (SplitMix64 mixing),
  /// not from its current position: forking never advances this generator.
  Random Fork(std::uint64_t stream_id) const;

  /// Uniform in [0, 1), 53 random bits.
  double Uniform01();
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi);
  /// Log-uniform in [lo, hi), lo > 0: equal odds for every factor of two.
  double LogUniform(double lo, double hi);
  /// Zero-mean Gaussian with standard deviation sigma (Box-Muller). sigma == 0 still consumes
  /// draws, so switching a noise source off does not shift the rest of the stream.
  double Gaussian(double sigma);
  /// Three independent Gaussians.
  Eigen::Vector3d Gaussian3(double sigma);
  /// Uniform integer in [0, n), n > 0.
  std::size_t Index(std::size_t n);
  /// True with probability p.
  bool Bernoulli(double p);
  /// +1 or -1 with equal probability.
  double Sign();
  /// Uniformly distributed rotation matrix (Haar measure on SO(3)).
  Eigen::Matrix3d Rotation();
  /// Uniformly distributed unit vector: three Gaussians normalised (drawn again in the rare case
  /// that their norm is below 1e-6).
  Eigen::Vector3d UnitVector();

 private:
  std::uint64_t seed_;
  std::mt19937_64 engine_;
};

}  // namespace radcal::sim
