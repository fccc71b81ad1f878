// Shared fixtures of the vo tests: random scenes of points, camera poses, and trajectory scoring.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "radcal/geometry/se3.hpp"
#include "radcal/geometry/so3.hpp"

namespace radcal::vo::testing {

/// Points uniformly in a box [-w, w] x [-h, h] x [near, far] in front of the identity camera.
inline std::vector<Eigen::Vector3d> PointsAhead(std::size_t n, double half_width, double near,
                                                double far, std::mt19937* rng) {
  std::uniform_real_distribution<double> lateral(-half_width, half_width);
  std::uniform_real_distribution<double> depth(near, far);
  std::vector<Eigen::Vector3d> points(n);
  for (Eigen::Vector3d& p : points) p = Eigen::Vector3d(lateral(*rng), lateral(*rng), depth(*rng));
  return points;
}

/// T_cw of a camera at centre c_w with rotation vector phi (R_wc = Exp(phi)).
inline geometry::SE3<double> CameraAt(const Eigen::Vector3d& c_w, const Eigen::Vector3d& phi) {
  geometry::SE3<double> T_wc{geometry::ExpSO3<double>(phi), c_w};
  return T_wc.Inverse();
}

inline Eigen::Vector2d Normalised(const geometry::SE3<double>& T_cw, const Eigen::Vector3d& p_w) {
  const Eigen::Vector3d p_c = T_cw * p_w;
  return p_c.head<2>() / p_c.z();
}

inline double RotationErrorRad(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b) {
  return geometry::LogSO3<double>(R_a.transpose() * R_b).norm();
}

inline double AngleBetweenRad(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

/// Similarity that maps estimated positions onto true ones (Umeyama), and the residual RMS.
struct Sim3Alignment {
  Eigen::Matrix4d T_true_est = Eigen::Matrix4d::Identity();
  double scale = 1.0;
  double ate_rms = 0.0;
};

inline Sim3Alignment AlignSim3(const std::vector<Eigen::Vector3d>& estimated,
                               const std::vector<Eigen::Vector3d>& truth) {
  Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(estimated.size()));
  Eigen::Matrix3Xd dst(3, static_cast<Eigen::Index>(truth.size()));
  for (std::size_t i = 0; i < estimated.size(); ++i) {
    src.col(static_cast<Eigen::Index>(i)) = estimated[i];
    dst.col(static_cast<Eigen::Index>(i)) = truth[i];
  }
  Sim3Alignment out;
  out.T_true_est = Eigen::umeyama(src, dst, true);
  out.scale = out.T_true_est.topLeftCorner<3, 3>().col(0).norm();
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < estimated.size(); ++i) {
    const Eigen::Vector3d aligned =
        out.T_true_est.topLeftCorner<3, 3>() * estimated[i] + out.T_true_est.topRightCorner<3, 1>();
    sum_sq += (aligned - truth[i]).squaredNorm();
  }
  out.ate_rms = std::sqrt(sum_sq / static_cast<double>(estimated.size()));
  return out;
}

}  // namespace radcal::vo::testing
