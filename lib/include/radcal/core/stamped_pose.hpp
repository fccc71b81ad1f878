// StampedPose: a timed rigid-body pose T_world_body, the unit of camera egomotion (T_wc).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>

#include "radcal/core/time.hpp"

namespace radcal {

struct StampedPose {
  Timestamp stamp;
  /// Orientation of the body in the world: p_world = q_world_body * p_body + p_world_body.
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p_world_body = Eigen::Vector3d::Zero();
  /// Uncertainty of this pose when its source knows it (fiducial PnP, visual odometry), else
  /// empty and the consumer estimates a common noise level. Order [rotation; position]: the
  /// rotation error as a left perturbation in the world frame, R_wb = Exp(d_theta) R_wb_true
  /// [rad], then the position error p_wb - p_wb_true in the world frame [pose units].
  std::optional<Eigen::Matrix<double, 6, 6>> covariance;
  /// Poses of different segments have unrelated world frames and scales: monocular visual
  /// odometry starts a new segment at every re-initialisation. Sources with one consistent frame
  /// (fiducials, SLAM with loop closure, GNSS/INS) keep everything in segment 0.
  std::uint32_t segment = 0;
};

}  // namespace radcal
