// The Doppler spread that angle noise causes: the gradients are the derivatives of the direction
// with respect to the radar's azimuth and elevation, and the variance formula matches a Monte Carlo
// of the angle errors.
#include "radcal/radar/direction_noise.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <random>

namespace radcal::radar {
namespace {

// The radar's angles (radar_simulator.hpp): azimuth = atan2(x, y), elevation = asin(z).
Eigen::Vector3d Direction(double azimuth, double elevation) {
  return {std::cos(elevation) * std::sin(azimuth), std::cos(elevation) * std::cos(azimuth),
          std::sin(elevation)};
}

TEST(DirectionNoiseTest, GradientsAreTheDerivativesOfTheDirection) {
  const double h = 1e-6;
  for (const auto& [azimuth, elevation] :
       {std::pair{0.3, -0.2}, std::pair{-1.0, 0.35}, std::pair{2.5, 0.0}, std::pair{0.0, -1.2}}) {
    const DirectionGradients g = DirectionGradientsOf(Direction(azimuth, elevation));
    const Eigen::Vector3d d_azimuth =
        (Direction(azimuth + h, elevation) - Direction(azimuth - h, elevation)) / (2.0 * h);
    const Eigen::Vector3d d_elevation =
        (Direction(azimuth, elevation + h) - Direction(azimuth, elevation - h)) / (2.0 * h);
    EXPECT_LE((g.azimuth - d_azimuth).norm(), 1e-8) << azimuth << " " << elevation;
    EXPECT_LE((g.elevation - d_elevation).norm(), 1e-8) << azimuth << " " << elevation;
  }
  // At the zenith the azimuth is undefined: no angle noise is modelled there.
  const DirectionGradients zenith = DirectionGradientsOf(Eigen::Vector3d::UnitZ());
  EXPECT_EQ(zenith.elevation, Eigen::Vector3d::Zero());
}

TEST(DirectionNoiseTest, VarianceMatchesAMonteCarloOfTheAngleErrors) {
  const DetectionNoise noise{0.05, 0.02, 0.03};
  const Eigen::Vector3d v_r(0.4, 6.0, -0.3);  // a car: fast along the boresight
  std::mt19937 rng(3);
  std::normal_distribution<double> gaussian(0.0, 1.0);
  for (const auto& [azimuth, elevation] : {std::pair{0.8, -0.25}, std::pair{-1.0, 0.3}}) {
    const Eigen::Vector3d u = Direction(azimuth, elevation);
    // The residual d + u_measured . v_r of a static point whose angles and Doppler are noisy.
    constexpr int kSamples = 200000;
    double sum_sq = 0.0;
    for (int i = 0; i < kSamples; ++i) {
      const Eigen::Vector3d measured =
          Direction(azimuth + noise.azimuth_sigma_rad * gaussian(rng),
                    elevation + noise.elevation_sigma_rad * gaussian(rng));
      const double doppler = -u.dot(v_r) + noise.doppler_sigma_mps * gaussian(rng);
      const double residual = doppler + measured.dot(v_r);
      sum_sq += residual * residual;
    }
    const double expected = DopplerResidualVariance(u, v_r, noise);
    // Seen across the motion, the angle part exceeds the Doppler part: without it the formula
    // fails.
    EXPECT_GT(expected, 2.0 * noise.doppler_sigma_mps * noise.doppler_sigma_mps);
    // 200000 samples: the relative standard error of the variance is about 0.3 %.
    EXPECT_NEAR(sum_sq / kSamples, expected, 0.02 * expected) << azimuth << " " << elevation;
  }
}

}  // namespace
}  // namespace radcal::radar
