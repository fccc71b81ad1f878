// The Doppler noise that a detection's direction error causes.
//
// A static point at unit direction u (radar frame) has Doppler -u . v_r. The radar measures u
// through its azimuth = atan2(x, y) and elevation = asin(z / range) (the angles of
// radar_simulator.hpp); an error of either moves u along du/daz or du/del, and with it the
// Doppler residual by du . v_r. So the residual's variance grows with the speed across the line
// of sight:
//   s^2(u, v_r) = sigma_d^2 + sigma_az^2 (v_r . du/daz)^2 + sigma_el^2 (v_r . du/del)^2.
// At walking speed the angle terms are a few percent of sigma_d^2; on a car at 2-8 m/s with
// 1 deg of elevation noise they are several times it.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace radcal::radar {

struct DirectionGradients {
  Eigen::Vector3d azimuth = Eigen::Vector3d::Zero();    // du / d azimuth
  Eigen::Vector3d elevation = Eigen::Vector3d::Zero();  // du / d elevation
};

/// For a unit direction u: du/daz = (uy, -ux, 0), du/del = (-ux uz / h, -uy uz / h, h) with
/// h = cos(elevation). At the zenith the azimuth is undefined and so is du/del: both are zero
/// there, and the point's angle noise is ignored.
inline DirectionGradients DirectionGradientsOf(const Eigen::Vector3d& u) {
  DirectionGradients g;
  g.azimuth = Eigen::Vector3d(u.y(), -u.x(), 0.0);
  const double h = std::sqrt(u.x() * u.x() + u.y() * u.y());
  if (h > 1e-9) g.elevation = Eigen::Vector3d(-u.x() * u.z() / h, -u.y() * u.z() / h, h);
  return g;
}

/// Noise of one detection: Doppler [m/s], azimuth and elevation [rad].
struct DetectionNoise {
  double doppler_sigma_mps = 0.05;
  double azimuth_sigma_rad = 0.0;
  double elevation_sigma_rad = 0.0;
};

/// A measured direction corrected for the mean of its noise. On the sphere the noise does not
/// average out: E[u_measured] = u + (sigma_az^2 d2u/daz2 + sigma_el^2 d2u/del2) / 2 to second
/// order, with d2u/daz2 = -(ux, uy, 0) and d2u/del2 = -u, a shrinking that a fit takes for a
/// faster velocity (6 m/s with 2 deg of elevation noise: 6 mm/s). This undoes it to that order.
inline Eigen::Vector3d MeanCorrectedDirection(const Eigen::Vector3d& u_measured,
                                              const DetectionNoise& noise) {
  const double var_az = noise.azimuth_sigma_rad * noise.azimuth_sigma_rad;
  const double var_el = noise.elevation_sigma_rad * noise.elevation_sigma_rad;
  return u_measured + 0.5 * (var_az * Eigen::Vector3d(u_measured.x(), u_measured.y(), 0.0) +
                             var_el * u_measured);
}

/// The covariance of the measured direction u that its angle noise causes (to first order):
/// Sigma_u = sigma_az^2 du/daz du/daz^T + sigma_el^2 du/del du/del^T.
inline Eigen::Matrix3d DirectionCovariance(const Eigen::Vector3d& u, const DetectionNoise& noise) {
  const DirectionGradients g = DirectionGradientsOf(u);
  return noise.azimuth_sigma_rad * noise.azimuth_sigma_rad * g.azimuth * g.azimuth.transpose() +
         noise.elevation_sigma_rad * noise.elevation_sigma_rad * g.elevation *
             g.elevation.transpose();
}

/// s^2(u, v_r) of the header, sigma_d^2 + v_r^T Sigma_u v_r [m^2/s^2].
inline double DopplerResidualVariance(const Eigen::Vector3d& u, const Eigen::Vector3d& v_r,
                                      const DetectionNoise& noise) {
  return noise.doppler_sigma_mps * noise.doppler_sigma_mps +
         v_r.dot(DirectionCovariance(u, noise) * v_r);
}

}  // namespace radcal::radar
